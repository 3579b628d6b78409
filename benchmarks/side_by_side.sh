#!/bin/bash
# Time two builds of graphrl side by side, so both see the same machine: in each round one
# run of BASE is pinned to one core and runs of NOW go back to back on the other core for as
# long as it runs (the cores swap every round). A machine whose speed drifts within minutes
# moves both alike; the ratio is BASE's time over the median of NOW's runs in that round.
#   benchmarks/side_by_side.sh BASE_GRAPHRL NOW_GRAPHRL [ROUNDS] [OVERRIDES...]
# e.g. benchmarks/side_by_side.sh /tmp/base/.venv/bin/graphrl .venv/bin/graphrl 4 task=puddle
set -u
base=$1; now=$2; rounds=${3:-4}; shift $(( $# < 3 ? $# : 3 ))
over=("$@"); [ ${#over[@]} -eq 0 ] && over=(task=puddle)
out=$(mktemp -d)
for i in $(seq "$rounds"); do
  cb=$(( i % 2 )); cn=$(( 1 - cb ))
  /usr/bin/time -f "%e" -o "$out/base_$i" taskset -c $cb "$base" train "${over[@]}" \
    progress=false hydra.run.dir="$out/b$i" >/dev/null 2>&1 &
  bp=$!
  j=0
  while kill -0 $bp 2>/dev/null; do
    j=$((j + 1))
    /usr/bin/time -f "%e" -o "$out/now_${i}_$j" taskset -c $cn "$now" train "${over[@]}" \
      progress=false hydra.run.dir="$out/n${i}_$j" >/dev/null 2>&1
  done
  wait $bp
  python3 - "$out" "$i" <<'PY'
import glob, statistics, sys
out, i = sys.argv[1], sys.argv[2]
base = float(open(f"{out}/base_{i}").read().split()[-1])
now = [float(open(f).read().split()[-1]) for f in sorted(glob.glob(f"{out}/now_{i}_*"))]
med = statistics.median(now)
print(f"round {i}: base {base:.1f} s, now {len(now)} runs median {med:.2f} s, ratio {base / med:.2f}x")
PY
done
rm -rf "$out"
