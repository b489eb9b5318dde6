#!/usr/bin/env bash
# The streaming observer against the batch one (docs/PERFORMANCE.md, "The
# live observer"): `mbkf observe --follow` fed a file on standard input
# against `mbkf observe` on the same file (whole processes, farm-bench
# --vs, the ratio pair by pair), and the peak memory of `--follow` over a
# ten-minute and a one-hour synthetic stream (flat: the same peak).
#
#   scripts/bench-live.sh [target/release/mbkf]
set -euo pipefail
cd "$(dirname "$0")/.."
bin="$(realpath "${1:-target/release/mbkf}")"
[ -x "$bin" ] || { echo "bench-live: no executable $bin (cargo build --release)" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
scenario=examples/readings/rig.json
python3 -c 'import json; s=json.load(open("examples/readings/rig.json")); s["methods"]=["errorEKF"]; print(json.dumps(s))' > "$tmp/one.json"

# 120 s of readings at every step, with the truth: the batch run and the
# stream do the same steps.
python3 -c 'import json; s=json.load(open("examples/readings/rig.json")); s.update(duration=120, methods=["errorEKF"]); print(json.dumps(s))' > "$tmp/run.json"
"$bin" run "$tmp/run.json" --readings-out "$tmp/r.csv" > /dev/null
echo "== 120 s at dt = 5 ms (24,000 steps), errorEKF: --follow (A) against observe (B)"
farm-bench -n 5 --timeout 600 \
  --vs "sh -c 'exec $bin observe $tmp/one.json --readings $tmp/r.csv > /dev/null 2>&1'" \
  -- sh -c "exec '$bin' observe '$tmp/one.json' --readings - --follow < '$tmp/r.csv' > /dev/null 2>&1"

# A synthetic stream of `seconds` s at 200 Hz (an encoder and a gyroscope
# on a slow swing), piped into --follow; its peak memory (KiB).
stream() {
  python3 -c '
import math, sys
n = int(float(sys.argv[1]) / 0.005)
out = sys.stdout
out.write("t,reading.0,reading.1\n")
for k in range(1, n + 1):
    t = k * 0.005
    out.write("%.4f,%.6f,%.6f\n" % (t, 0.5 * math.sin(t), 0.3 * math.cos(t)))
' "$1"
}
for seconds in 600 3600; do
  stream "$seconds" > "$tmp/s.csv"
  /usr/bin/time -f "%M" -o "$tmp/rss" "$bin" observe "$tmp/one.json" --readings - --follow \
    < "$tmp/s.csv" > /dev/null 2> "$tmp/err"
  echo "== --follow over a $seconds s stream: peak RSS $(cat "$tmp/rss") KiB"
  grep -o 'rows over [^;]*' "$tmp/err"
done
