#!/usr/bin/env bash
# The example rig's recorded stream (docs/READINGS.md, "An example rig:
# an encoder and a gyroscope on a microcontroller"): the rig's scenario
# simulated on a grid ten times finer (dt = 0.5 ms, a reading every step,
# `mbkf run --readings-out`), then one row per reading of a
# microcontroller's clock: about 100 Hz, each time up to ±30 % of the
# scenario's 5 ms step off its nominal time, the value taken at that time,
# about 2 % of each sensor's readings missing, with the truth of the crank
# at the step the reading is applied to (for the RMSE).
#
#   scripts/make-rig-example.sh [target/release/mbkf] > examples/readings/rig-jittered.csv
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${1:-target/release/mbkf}"
[ -x "$bin" ] || { echo "make-rig-example: no executable $bin (cargo build --release)" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
python3 -c 'import json,sys; s=json.load(open("examples/readings/rig.json")); s.update(dt=0.0005, sampleEvery=1, methods=["errorEKF"]); print(json.dumps(s))' > "$tmp/fine.json"
"$bin" run "$tmp/fine.json" --readings-out "$tmp/fine.csv" > /dev/null
python3 - "$tmp/fine.csv" <<'PY'
import random, sys
rows = open(sys.argv[1]).read().split("\n")[1:]
rows = [r.split(",") for r in rows if r]
rng = random.Random(1)
fine, coarse = 0.0005, 0.005
g7 = lambda v: "" if v == "" else "%.7g" % float(v)
print("t,encoder 0,gyro coupler,gt.crank.position,gt.crank.velocity")
for i in range(1, int(round(float(rows[-1][0]) / 0.01))):
    at = 20 * i + rng.randint(-3, 3)          # fine steps: ±1.5 ms = ±30 % of dt
    k = round(at * fine / coarse)             # the step it is applied at
    if at > len(rows) or 10 * k > len(rows):
        break
    taken, truth = rows[at - 1], rows[10 * k - 1]
    cells = [g7(v) if rng.random() > 0.02 else "" for v in taken[1:3]]
    print(",".join(["%.4f" % (at * fine)] + cells + [g7(truth[3]), g7(truth[4])]))
PY
