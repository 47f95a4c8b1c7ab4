#!/usr/bin/env bash
# Alternated A/B of bench_dem builds for multi-threaded cases (ab_pinned.sh pins one thread per core,
# which a two-thread benchmark cannot): each round runs every binary once in turn on the whole machine
# and prints its real and CPU time per iteration (ms). Compare within a round; keep other jobs off the
# cores while it runs.
#   bench/ab_alternate.sh '^BM_Drum/(3600|20000)/2/3/' ROUNDS OLD_BENCH NEW_BENCH [MORE...]
#   MIN_TIME_S=2 (environment) sets --benchmark_min_time.
set -euo pipefail
FILTER=$1 ROUNDS=$2
shift 2
for r in $(seq 1 "$ROUNDS"); do
  for b in "$@"; do
    "$b" --benchmark_filter="$FILTER" --benchmark_min_time="${MIN_TIME_S:-2}" --benchmark_format=json 2>/dev/null |
      python3 -c "
import json, sys
for x in json.load(sys.stdin)['benchmarks']:
    print('round %s  %-24s %-34s real %8.2f  cpu %8.2f' % ('$r', sys.argv[1], x['name'], x['real_time'], x['cpu_time']))" "$(basename "$(dirname "$(dirname "$b")")")/$(basename "$b")"
  done
done
