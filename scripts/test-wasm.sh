#!/usr/bin/env bash
# The WebAssembly tests: the wasm-bindgen tests under Node (tests/wasm.rs,
# against the native fixture of tests/wasm_fixture.rs), then the npm
# package (scripts/build-pkg.sh into pkg/, given as an absolute path) and
# its tarball test (tests/npm/test.sh: npm publish --dry-run, npm pack,
# install into an empty project, a plain Node script, tsc --noEmit, an
# esbuild bundle in headless Chromium), then the plain wasm-pack command
# for the three targets (scripts/test-wasm-pack.sh).
#
#   scripts/test-wasm.sh            everything
#   MBKF_SKIP_PKG=1 scripts/test-wasm.sh   the wasm-bindgen tests only
#
# The wasm-bindgen tests run through cargo with wasm-bindgen-test-runner
# (what `wasm-pack test --node -- --test wasm` runs), so that only
# tests/wasm.rs is built for wasm32.
set -euo pipefail
cd "$(dirname "$0")/.."
say() { printf '\033[1mtest-wasm:\033[0m %s\n' "$*" >&2; }

pin=$(sed -n 's/^wasm-bindgen = "=\([0-9.]*\)".*/\1/p' Cargo.toml)
have=$(wasm-bindgen-test-runner --version 2>/dev/null | awk '{print $2}')
[ "$have" = "$pin" ] || { say "wasm-bindgen-test-runner ${have:-missing} != $pin: run scripts/setup.sh"; exit 1; }

say "native fixture (tests/wasm_fixture.rs)"
cargo test --test wasm_fixture

say "wasm-bindgen tests under Node (tests/wasm.rs)"
CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUNNER=wasm-bindgen-test-runner \
  cargo test --target wasm32-unknown-unknown --test wasm

if [ "${MBKF_SKIP_PKG:-}" = 1 ]; then
  say "MBKF_SKIP_PKG=1: not building the npm package"
  exit 0
fi
say "npm package (scripts/build-pkg.sh)"
scripts/build-pkg.sh "$PWD/pkg"
say "npm tarball test (tests/npm/test.sh)"
tests/npm/test.sh pkg
say "plain wasm-pack, three targets (scripts/test-wasm-pack.sh)"
scripts/test-wasm-pack.sh
say "passed"
