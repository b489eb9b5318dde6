#!/usr/bin/env bash
# Observer speed of an older commit against the working tree, measured in one
# run on the same machine (the machines are shared and noisy: the ratio is
# the figure that counts, docs/PERFORMANCE.md).
#
#   scripts/bench-compare.sh [BASE_COMMIT] [options]
#     BASE_COMMIT        default 2b31a2e
#     --duration S       simulated seconds per run (default 180)
#     --repeat N         runs per binary, interleaved; best of N (default 3)
#     --sensors LIST     comma-separated sensor sets (default encoder)
#     --mechanisms LIST  default four-bar,five-bar
#
# Builds BASE_COMMIT in a temporary git worktree (removed after the build;
# the binary is kept under target/bench-compare/, so a second comparison
# does not rebuild) and the working tree (release), then runs
# `mbkf run --json` with both binaries alternately and prints, per
# mechanism, sensor set and method, the observer steps/s of each
# (observerSeconds: the observer loop alone) and new/base.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

base=2b31a2e
duration=180
repeat=3
sensors=encoder
mechanisms=four-bar,five-bar
if [ $# -gt 0 ] && [[ $1 != --* ]]; then base=$1; shift; fi
while [ $# -gt 0 ]; do
  case $1 in
    --duration) duration=$2; shift 2 ;;
    --repeat) repeat=$2; shift 2 ;;
    --sensors) sensors=$2; shift 2 ;;
    --mechanisms) mechanisms=$2; shift 2 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done

sha=$(git rev-parse --short "$base^{commit}")
work="$root/target/bench-compare"
mkdir -p "$work"
old="$work/target-$sha/release/mbkf"
# A commit never changes: its binary, once built, is reused. The temporary
# worktree is removed again so that the repository lists no extra worktree.
if [ ! -x "$old" ]; then
  tree="$work/src-$sha"
  [ -d "$tree" ] || git worktree add --detach "$tree" "$sha" >/dev/null
  echo "building base $sha ..." >&2
  cargo build --release --quiet --bin mbkf --manifest-path "$tree/Cargo.toml" \
    --target-dir "$work/target-$sha"
  git worktree remove --force "$tree"
fi
echo "building the working tree ..." >&2
cargo build --release --quiet --bin mbkf
new="$root/target/release/mbkf"

warmup=$(python3 -c "print(min(20.0, $duration / 2))")
out="$work/runs-$$.jsonl"
: >"$out"
IFS=, read -ra mechs <<<"$mechanisms"
IFS=, read -ra sets <<<"$sensors"
for ((r = 1; r <= repeat; r++)); do
  for m in "${mechs[@]}"; do
    for s in "${sets[@]}"; do
      for side in base new; do
        bin=$old; [ $side = new ] && bin=$new
        echo "run $r/$repeat: $side $m $s" >&2
        "$bin" run --json --mechanism "$m" --sensors "$s" --method all \
          --duration "$duration" --warmup "$warmup" |
          python3 -c "import json,sys; d=json.load(sys.stdin); print(json.dumps({'side':'$side','mechanism':'$m','sensors':'$s','dt':d['scenario']['dt'],'methods':[[x['method'],x['observerSeconds']] for x in d['methods']]}))" >>"$out"
      done
    done
  done
done

python3 - "$out" "$sha" "$duration" "$(nproc)" "$(cut -d' ' -f1-3 /proc/loadavg)" <<'EOF'
import json, sys
path, sha, duration, cores, load = sys.argv[1:]
best, dt = {}, None
for line in open(path):
    d = json.loads(line)
    dt = d["dt"]
    for method, seconds in d["methods"]:
        key = (d["mechanism"], d["sensors"], method, d["side"])
        best[key] = min(best.get(key, float("inf")), seconds)
# observerSeconds times the observer loop over duration/dt steps.
steps = round(float(duration) / dt)
print(f"observer steps/s, best of the runs ({steps} steps each; base {sha}; "
      f"{cores} cores, load {load} at the end)")
print(f"{'mechanism':<10} {'sensors':<15} {'method':<13} {'base':>10} {'new':>10} {'new/base':>9}")
for mech, sens, method in sorted({k[:3] for k in best}):
    b = best.get((mech, sens, method, "base"))
    n = best.get((mech, sens, method, "new"))
    if b is None or n is None:
        continue
    print(f"{mech:<10} {sens:<15} {method:<13} {steps / b:>10.0f} {steps / n:>10.0f} {b / n:>9.2f}")
EOF
