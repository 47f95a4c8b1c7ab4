#!/usr/bin/env bash
# The run farm's overhead: the same sweep with `mpirun -np 2` and with `--jobs 2` on this machine,
# interleaved (A B A B ...), wall time of each (docs/cluster.md, Scaling). Nothing else should run.
# Usage: bench/farm/mpi_vs_jobs.sh VGDR_BINARY [ROUNDS] [SCENARIO]
set -euo pipefail
vgdr="$1"
rounds="${2:-2}"
scenario="${3:-$(cd "$(dirname "$0")/../.." && pwd)/tests/data/tiny_gdr.toml}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
args=(sweep "$scenario" --rpm 10,15,20,30 --threads-per-run 1 --quiet --set output.vtk_interval_s=0
      --set run.record_duration_s=4)
wall() { local t0; t0=$(date +%s.%N); "$@" > /dev/null; awk -v a="$(date +%s.%N)" -v b="$t0" 'BEGIN { printf "%.2f", a - b }'; }
echo "round,mpirun_np2_s,jobs2_s"
for r in $(seq 1 "$rounds"); do
  a=$(wall mpirun -np 2 "$vgdr" "${args[@]}" --out "$work/mpi$r")
  b=$(wall "$vgdr" "${args[@]}" --jobs 2 --out "$work/jobs$r")
  for f in "$work/jobs$r"/*/record.csv; do cmp -s "$f" "$work/mpi$r/${f#"$work/jobs$r/"}" || echo "records differ: $f" >&2; done
  echo "$r,$a,$b"
done
