#!/usr/bin/env bash
# The conventional command, as a new user types it: a plain
# `wasm-pack build --release --target T` for nodejs, web and bundler (no
# script, whatever wasm-opt is on PATH: Cargo.toml's wasm-pack profiles
# turn it off), then each package loaded and run on a short scenario
# (tests/npm/wasm-pack-targets.mjs). The cargo build is the one
# scripts/build-pkg.sh makes, so only wasm-bindgen runs again per target.
set -euo pipefail
cd "$(dirname "$0")/.."
say() { printf '\033[1mtest-wasm-pack:\033[0m %s\n' "$*" >&2; }
out=target/wasm-pack-test
rm -rf "$out"
for t in nodejs web bundler; do
  say "wasm-pack build --release --target $t"
  wasm-pack --log-level warn build --release --target "$t" --out-dir "$out/$t"
done
node tests/npm/wasm-pack-targets.mjs "$out"
