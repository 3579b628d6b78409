#!/bin/bash
# Time two builds of graphrl side by side on the same machine (usage: --help).
set -u
usage() {
  cat <<'TEXT'
usage: benchmarks/side_by_side.sh BASE_GRAPHRL NOW_GRAPHRL [ROUNDS] [OVERRIDES...]

Time two builds of graphrl side by side, so both see the same machine: in each round one
run of BASE is pinned to one core and runs of NOW go back to back on the other core for as
long as it runs (the cores swap every round). A machine whose speed drifts within minutes
moves both alike; the ratio is BASE's time over the median of NOW's runs in that round.
Needs two cores, taskset and /usr/bin/time.

  BASE_GRAPHRL, NOW_GRAPHRL  the two builds' `graphrl` executables
  ROUNDS                     rounds (default 4)
  OVERRIDES                  `graphrl train` overrides of every run (default task=puddle);
                             the oracle they need is computed (or read from its cache)
                             first, by each build, so no round pays for it

e.g. benchmarks/side_by_side.sh /tmp/base/.venv/bin/graphrl .venv/bin/graphrl 4 task=puddle
TEXT
}
case "${1:-}" in -h | --help) usage; exit 0 ;; esac
if [ $# -lt 2 ]; then usage >&2; exit 2; fi
base=$1; now=$2; rounds=${3:-4}; shift $(( $# < 3 ? $# : 3 ))
over=("$@"); [ ${#over[@]} -eq 0 ] && over=(task=puddle)
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for build in "$base" "$now"; do
  if ! "$build" oracle "${over[@]}" hydra.run.dir="$out/oracle" >"$out/oracle.log" 2>&1; then
    echo "error: $build oracle ${over[*]} failed:" >&2; cat "$out/oracle.log" >&2; exit 1
  fi
done
failed() {  # a run's time file says so when the run exited non-zero
  if grep -q "exited with non-zero status" "$1"; then
    echo "error: a run of $2 failed (run it alone: $2 train ${over[*]})" >&2; exit 1
  fi
}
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
    failed "$out/now_${i}_$j" "$now"
  done
  wait $bp
  failed "$out/base_$i" "$base"
  python3 - "$out" "$i" <<'PY'
import glob, statistics, sys
out, i = sys.argv[1], sys.argv[2]
base = float(open(f"{out}/base_{i}").read().split()[-1])
now = [float(open(f).read().split()[-1]) for f in sorted(glob.glob(f"{out}/now_{i}_*"))]
med = statistics.median(now)
print(f"round {i}: base {base:.1f} s, now {len(now)} runs median {med:.2f} s, ratio {base / med:.2f}x")
PY
done
