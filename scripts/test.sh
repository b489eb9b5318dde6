#!/usr/bin/env bash
# Runs every test of mbkf: formatting and lints, the native library and CLI
# tests, the wasm build, the wasm tests under Node and the npm package, the
# playground in headless Chromium, and a bounded fuzz smoke test.
# Installs what it needs first (scripts/setup.sh, idempotent).
set -euo pipefail
cd "$(dirname "$0")/.."

stage() { printf '\n\033[1m== %s\033[0m\n' "$*"; }

stage "setup"
./scripts/setup.sh

stage "format and lints"
cargo fmt --check
cargo clippy --all-targets --quiet -- -D warnings
cargo clippy --lib --target wasm32-unknown-unknown --quiet -- -D warnings
node_modules/.bin/biome ci  # the page's JS and browser tests: format and lint (biome.json)

stage "native tests"
cargo test --quiet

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
