#!/usr/bin/env bash
# Runs every test of mbkf: formatting and lints, the native library and CLI
# tests (with the doctests of README.md and docs/), cargo doc, the wasm
# build, the wasm tests under Node, the npm package (publish dry-run,
# tarball, esbuild bundle in Chromium) and the plain wasm-pack targets, the
# playground in headless Chromium, and a bounded fuzz smoke test.
# Installs what it needs first (scripts/setup.sh, idempotent).
set -euo pipefail
cd "$(dirname "$0")/.."

# Each stage's heading says how long the stages before it took (seconds since
# the start), so a CI log shows where the time goes.
stage() { printf '\n\033[1m== %s\033[0m (at %ds)\n' "$*" "$SECONDS"; }

stage "setup"
./scripts/setup.sh

stage "format and lints"
cargo fmt --check
cargo clippy --all-targets --quiet -- -D warnings
cargo clippy --lib --target wasm32-unknown-unknown --quiet -- -D warnings
node_modules/.bin/biome ci  # the page's JS and browser tests: format and lint (biome.json)

stage "native tests (and the Rust snippets of README.md and docs/ as doctests)"
cargo test --quiet

stage "API documentation without warnings"
RUSTDOCFLAGS=-Dwarnings cargo doc --no-deps --quiet

stage "wasm under Node and the npm package"
./scripts/test-wasm.sh

stage "playground in headless Chromium"
./scripts/build-site.sh
node --test tests/browser/

if [ -x scripts/fuzz-smoke.sh ]; then
  stage "fuzz smoke test"
  ./scripts/fuzz-smoke.sh
fi

stage "all tests passed"
