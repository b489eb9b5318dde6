#!/usr/bin/env bash
# Bounded fuzz smoke test: the property/fuzz tests of tests/fuzz.rs with
# many more cases than `cargo test` runs, each campaign stopping after
# FUZZ_SECONDS (about a minute in all on two cores). `timeout` catches a
# hang. Prints how the inputs ended; the last line is cargo test's summary.
# Longer campaigns: see docs/RELIABILITY.md.
set -euo pipefail
cd "$(dirname "$0")/.."

cases="${PROPTEST_CASES:-100000}"
seconds="${FUZZ_SECONDS:-9}"
limit="${FUZZ_TIMEOUT:-600}"

# Build first, so that the time limit counts the tests only.
cargo test --test fuzz --no-run --quiet

export PROPTEST_CASES="$cases" FUZZ_SECONDS="$seconds" RUST_BACKTRACE=0
timeout --signal=INT --kill-after=10 "$limit" \
  cargo test --quiet --test fuzz -- --nocapture --test-threads=2 2>&1 \
  | grep -v '^$'
