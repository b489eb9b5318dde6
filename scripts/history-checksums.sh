#!/usr/bin/env bash
# Checksums of every history a set of runs writes (`mbkf run --history`:
# every series at every step): the two presets with each of the paper's
# sensor sets, every method, and every other preset likewise, plus the example scenarios and the recorded
# readings example (`mbkf observe`). Two builds that print the same lines
# compute the same numbers, bit for bit, so this is the check that a
# refactoring kept every result:
#
#   scripts/history-checksums.sh OLD/mbkf > old.txt
#   scripts/history-checksums.sh target/release/mbkf > new.txt
#   diff old.txt new.txt
#
# MBKF (or the first argument) is the binary; default target/release/mbkf.
# METHODS (default all) is the --method list: a build with more methods
# is compared with an older one on the older one's list.
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${1:-${MBKF:-target/release/mbkf}}"
[ -x "$bin" ] || { echo "history-checksums: no executable $bin (cargo build --release)" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
methods="${METHODS:-all}"

sum() { sha256sum "$1" | cut -c1-16; }

# Every preset (the schema's list) with each named set; a set a preset
# cannot take (no coupler to put a gyroscope on) prints its refusal's sum.
presets=$("$bin" schema | python3 -c 'import json,sys; print(" ".join(json.load(sys.stdin)["$defs"]["Mechanism"]["oneOf"][0]["enum"]))')
for mechanism in $presets; do
  for sensors in encoder gyro-crank gyro-coupler accelerometers; do
    if "$bin" run --mechanism "$mechanism" --sensors "$sensors" --method "$methods" \
      --history "$tmp/h.csv" > /dev/null 2> "$tmp/err"; then
      echo "$(sum "$tmp/h.csv") $mechanism $sensors"
    else
      # A method that fails stops the run (CEKF untuned on a preset's
      # other sets): its message's sum, then the rest without it.
      echo "$(sum "$tmp/err") $mechanism $sensors (refused)"
      rest=$("$bin" run --help | grep -oE '^ +A method \([^)]*\)' | grep -oE '[A-Za-z_]+' \
        | grep -vxE 'A|method|CEKF|CEKF_TR' | paste -sd, -)
      [ "$methods" = all ] || rest=$(echo "$methods" | tr , '\n' | grep -vxE 'CEKF|CEKF_TR' | paste -sd, -)
      if "$bin" run --mechanism "$mechanism" --sensors "$sensors" --method "$rest" \
        --history "$tmp/h.csv" > /dev/null 2>&1; then
        echo "$(sum "$tmp/h.csv") $mechanism $sensors (without CEKF, CEKF_TR)"
      fi
    fi
  done
done
for scenario in examples/scenarios/*.json; do
  "$bin" run "$scenario" --method "$methods" --history "$tmp/h.csv" > /dev/null
  echo "$(sum "$tmp/h.csv") $scenario"
done
"$bin" observe examples/readings/four-bar-friction.json \
  --readings examples/readings/four-bar-friction.csv --history "$tmp/h.csv" > /dev/null
echo "$(sum "$tmp/h.csv") examples/readings/four-bar-friction"
