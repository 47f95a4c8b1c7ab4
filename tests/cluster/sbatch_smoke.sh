#!/usr/bin/env bash
# Submits, with `sbatch --wait`, one job of 2 tasks on a running Slurm cluster (the localhost one of
# tests/cluster/slurm_localhost.sh) and checks what it did:
#   1. `mpirun` of a small MPI program (mpi_rank_report.cpp, compiled here with mpicxx): 2 ranks, the
#      rank sum agreed through MPI_Allreduce (Open MPI's own launch inside the allocation);
#   2. `srun --mpi=pmix -n 2` of the same program (Slurm's PMIx launch);
#   3. `vgdr sweep tests/data/tiny_gdr.toml --rpm 15,20 --out OUT --quiet` under the launch command of
#      sweep_launch.sh (VGDR_SWEEP_LAUNCH overrides it): the job's state must be COMPLETED with exit
#      code 0 and OUT must hold sweep.json and the two runs' summary.json.
# Usage: sbatch_smoke.sh VGDR_BINARY
# Environment: SLURM_CONF (default $VGDR_SLURM_DIR/slurm.conf, the folder as slurm_localhost.sh has it);
#   VGDR_SMOKE_DIR the work folder (default: a new folder in the cluster's folder; kept for reading).
# Exit status: 0 all checks passed, 1 a check failed (the job's output is printed), 2 usage.
set -euo pipefail

here="$(cd "$(dirname "$0")" && pwd)"
source_dir="$(cd "$here/../.." && pwd)"
scenario="$source_dir/tests/data/tiny_gdr.toml"
tasks=2
job_time_limit_min=3
# sbatch --wait gives up a little after the job's own limit, so that a cluster that stopped answering
# ends this script (and its caller's trap) before ctest's timeout does.
sbatch_timeout_s=$((job_time_limit_min * 60 + 30))

# The sweep's launch command (srun -n 1 until the run farm is merged; the line to switch is there).
# shellcheck source-path=SCRIPTDIR source=sweep_launch.sh
source "$here/sweep_launch.sh"

fail() { echo "sbatch_smoke: FAIL: $*" >&2; exit 1; }

[ $# -eq 1 ] || { echo "usage: $0 VGDR_BINARY" >&2; exit 2; }
vgdr="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
[ -x "$vgdr" ] || fail "VGDR_BINARY = $1 must be an executable file"
export SLURM_CONF="${SLURM_CONF:-${VGDR_SLURM_DIR:-/tmp/vgdr-slurm-$(id -un)}/slurm.conf}"
[ -f "$SLURM_CONF" ] || fail "SLURM_CONF = $SLURM_CONF must be a slurm.conf (start the cluster first)"
scontrol ping | grep -q ' is UP' || fail "slurmctld of $SLURM_CONF does not answer (scontrol ping)"

work="${VGDR_SMOKE_DIR:-$(mktemp -d "$(dirname "$SLURM_CONF")/smoke.XXXXXX")}"
mkdir -p "$work"
# OMPI_SKIP_MPICXX: without Open MPI's deprecated C++ bindings, whose header g++ 12 warns about.
mpicxx -std=c++20 -O1 -Wall -Wextra -Wpedantic -DOMPI_SKIP_MPICXX=1 -o "$work/mpi_rank_report" "$here/mpi_rank_report.cpp" ||
  fail "mpicxx could not build mpi_rank_report.cpp"

cat > "$work/job.sh" <<EOF
#!/usr/bin/env bash
#SBATCH --job-name=vgdr-smoke
#SBATCH --nodes=1
#SBATCH --ntasks=$tasks
#SBATCH --time=$job_time_limit_min
#SBATCH --output=$work/job.out
# Each step is run and its exit status recorded; the job fails when one of them fails.
if [ "\$(id -u)" -eq 0 ]; then export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1; fi
status=0
step() {
  local name=\$1; shift
  echo "== \$name: \$*"
  "\$@" > "$work/\$name.txt" 2>&1
  local rc=\$?
  cat "$work/\$name.txt"
  echo "== \$name: exit \$rc"
  [ \$rc -eq 0 ] || status=1
}
step mpirun mpirun -np \$SLURM_NTASKS "$work/mpi_rank_report"
step srun_pmix srun --mpi=pmix -n \$SLURM_NTASKS "$work/mpi_rank_report"
step sweep $sweep_launch "$vgdr" sweep "$scenario" --rpm 15,20 --out "$work/sweep" --quiet
exit \$status
EOF

echo "sbatch_smoke: submitting $work/job.sh (sweep launched with: $sweep_launch)"
# sbatch in the background, so that SIGTERM (the caller's trap) ends it at once, not after the job.
(cd "$work" && exec timeout "$sbatch_timeout_s" sbatch --wait --parsable job.sh) > "$work/sbatch.out" &
sbatch_pid=$!
trap 'kill -TERM "$sbatch_pid" 2>/dev/null; exit 143' TERM
trap 'kill -TERM "$sbatch_pid" 2>/dev/null; exit 130' INT
sbatch_rc=0
wait "$sbatch_pid" || sbatch_rc=$?
trap - TERM INT
job_id=$(head -n1 "$work/sbatch.out")
show_job_output() { echo "--- $work/job.out" >&2; cat "$work/job.out" >&2 2>/dev/null || true; }
[ -n "$job_id" ] || fail "sbatch did not submit the job (exit $sbatch_rc)"
job_id=${job_id%%;*}
[ "$sbatch_rc" -eq 0 ] || { show_job_output; fail "sbatch --wait: exit $sbatch_rc for job $job_id"; }

job_info=$(scontrol show job "$job_id")
grep -q 'JobState=COMPLETED ' <<<"$job_info" || { show_job_output; fail "job $job_id: $(grep -o 'JobState=[^ ]*' <<<"$job_info")"; }
grep -q 'ExitCode=0:0' <<<"$job_info" || { show_job_output; fail "job $job_id: $(grep -o 'ExitCode=[^ ]*' <<<"$job_info")"; }

# Both ranks of an MPI launch reported, each agreeing on the rank sum of 2 ranks (1).
check_mpi_step() {
  local file="$work/$1.txt" r
  for r in 0 1; do
    grep -q "^rank $r of $tasks on .*, rank sum 1 (expected 1)\$" "$file" ||
      { show_job_output; fail "$1: no line 'rank $r of $tasks ... rank sum 1' in $file"; }
  done
}
check_mpi_step mpirun
check_mpi_step srun_pmix

[ -s "$work/sweep/sweep.json" ] || { show_job_output; fail "no sweep.json in $work/sweep"; }
for rpm in 15.0 20.0; do
  runs=("$work"/sweep/*_rpm"$rpm"_seed*/summary.json)
  [ -s "${runs[0]}" ] || { show_job_output; fail "no run of $rpm rpm (summary.json) in $work/sweep"; }
done

# The sweep ran as the MPI run farm over the job's tasks (unless VGDR_SWEEP_LAUNCH chose otherwise).
if [ "$sweep_launch" = mpirun ]; then
  grep -q "\"farm\": \"$tasks MPI ranks on 1 host\"" "$work/sweep/sweep.json" ||
    { show_job_output; fail "the sweep did not run on $tasks MPI ranks: $(grep '"farm"' "$work/sweep/sweep.json")"; }
  for rank in 0 1; do
    grep -qh "started on rank $rank " "$work"/sweep/*.log ||
      { show_job_output; fail "no run of the sweep started on rank $rank"; }
  done
fi

echo "sbatch_smoke: job $job_id COMPLETED, exit 0: mpirun (2 ranks), srun --mpi=pmix (2 ranks) and the sweep"
echo "sbatch_smoke: ($sweep_launch) into $work/sweep passed"
