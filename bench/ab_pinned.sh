#!/usr/bin/env bash
# Interleaved A/B of two bench_dem builds on this 2-core VM, whose cores differ in speed and drift by
# up to ±20 % within minutes: A and B run at the same time pinned to different cores, then swapped;
# the ratio of a pair is the geometric mean of the two B/A ratios, and the script prints the geometric
# mean over the pairs. One benchmark (a filter matching one entry) per call.
#   bench/ab_pinned.sh OLD_BENCH NEW_BENCH '^BM_Drum/20000/1/0' [PAIRS=2] [MIN_TIME_S=4]
set -euo pipefail
A=$1 B=$2 FILTER=$3 PAIRS=${4:-2} MIN_TIME=${5:-4}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
rate() { grep -o 'particle_steps/s=[0-9.]*M' "$1" | head -n 1 | sed 's/.*=//; s/M$//'; }
run() { OMP_NUM_THREADS=1 taskset -c "$1" "$2" --benchmark_filter="$FILTER" --benchmark_min_time="$MIN_TIME" >"$3" 2>&1; }
ratios=()
for p in $(seq 1 "$PAIRS"); do
  run 0 "$A" "$TMP/a0" & run 1 "$B" "$TMP/b1" & wait
  run 1 "$A" "$TMP/a1" & run 0 "$B" "$TMP/b0" & wait
  a0=$(rate "$TMP/a0") a1=$(rate "$TMP/a1") b0=$(rate "$TMP/b0") b1=$(rate "$TMP/b1")
  r=$(python3 -c "print('%.4f' % ((($b1 / $a0) * ($b0 / $a1)) ** 0.5))")
  echo "pair $p: A ${a0}M (core 0) ${a1}M (core 1), B ${b1}M (core 1) ${b0}M (core 0): B/A $r"
  ratios+=("$r")
done
python3 -c "import math, sys; v = [float(x) for x in sys.argv[1:]]; print('geometric mean B/A %.4f over %d pairs' % (math.exp(sum(map(math.log, v)) / len(v)), len(v)))" "${ratios[@]}"
