#!/usr/bin/env bash
# The fixed-interval smoother's cost against its filter's, as ratios
# measured in one run (docs/PERFORMANCE.md, "The smoother"): for each
# preset and paper sensor set, `mbkf run --smooth --json` with every
# method (those without a smoother are filtered only and left out of
# the table); a run's ratio is the backward pass's wall time
# (`smoothed.seconds`) over the forward pass's (`observerSeconds`) on the
# same readings. The table gives, per method and set, the median ratio of
# the repeats and their range.
#
#   scripts/bench-smoother.sh [--repeat N] [--duration S]
set -euo pipefail
cd "$(dirname "$0")/.."

repeat=5
duration=180
while [ $# -gt 0 ]; do
  case $1 in
    --repeat) repeat=$2; shift 2 ;;
    --duration) duration=$2; shift 2 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done

cargo build --release --quiet
bin=target/release/mbkf
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for mechanism in four-bar five-bar; do
  for sensors in encoder gyro-crank gyro-coupler accelerometers; do
    for r in $(seq "$repeat"); do
      "$bin" run --mechanism "$mechanism" --sensors "$sensors" --method all \
        --duration "$duration" --smooth --json >"$out/$mechanism.$sensors.$r.json"
    done
  done
done
echo "load: $(cut -d' ' -f1-3 /proc/loadavg); $repeat runs of $duration s per set"
node - "$out" <<'JS'
const fs = require("node:fs");
const dir = process.argv[2];
const rows = new Map();
for (const f of fs.readdirSync(dir)) {
  const [mechanism, sensors] = f.split(".");
  const r = JSON.parse(fs.readFileSync(`${dir}/${f}`, "utf8"));
  for (const m of r.methods) {
    if (!m.smoothed) continue;
    const key = `${mechanism} | ${sensors} | ${m.method}`;
    if (!rows.has(key)) rows.set(key, []);
    rows.get(key).push(m.smoothed.seconds / m.observerSeconds);
  }
}
console.log("| mechanism | sensors | method | backward / forward (median) | range |");
console.log("| --- | --- | --- | --- | --- |");
let worst = 0;
for (const [key, v] of rows) {
  v.sort((a, b) => a - b);
  const median = v[Math.floor(v.length / 2)];
  worst = Math.max(worst, median);
  console.log(`| ${key} | ${median.toFixed(2)} | ${v[0].toFixed(2)}-${v[v.length - 1].toFixed(2)} |`);
}
console.log(`\nlargest median ratio: ${worst.toFixed(2)} (target: at most 1)`);
JS
