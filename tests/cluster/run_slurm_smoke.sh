#!/usr/bin/env bash
# The ctest entry of the localhost Slurm test (tests/CMakeLists.txt, test slurm_localhost_sbatch):
# starts the one-node cluster of slurm_localhost.sh in a new private folder, runs sbatch_smoke.sh, and
# stops the cluster whatever happened (EXIT trap; SIGTERM and SIGINT end the script through it at once,
# ending the smoke test and its job too).
# The folder is removed after a pass and kept, with the daemons' logs and the job's output, after a
# failure.
# Usage: run_slurm_smoke.sh VGDR_BINARY
# Exit status: sbatch_smoke.sh's (0 passed, 1 failed, 2 usage); 1 when the cluster does not start or
# stop; 77 (ctest's SKIP_RETURN_CODE) where Slurm or Open MPI is not installed or the user is not root.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
[ $# -eq 1 ] || { echo "usage: $0 VGDR_BINARY" >&2; exit 2; }

missing=()
for tool in slurmctld slurmd sbatch srun scontrol sinfo squeue scancel mpirun mpicxx; do
  command -v "$tool" >/dev/null || missing+=("$tool")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "SKIP: not installed: ${missing[*]} (.ci/install-deps installs slurm-wlm, munge, openmpi-bin, libopenmpi-dev, libpmix-dev)"
  exit 77
fi
if [ "$(id -u)" -ne 0 ]; then
  echo "SKIP: the localhost Slurm cluster runs slurmd, which starts the jobs, as root; run the test as root"
  exit 77
fi

VGDR_SLURM_DIR="$(mktemp -d "${TMPDIR:-/tmp}/vgdr-slurm.XXXXXX")"
export VGDR_SLURM_DIR
smoke_pid=""
cleanup() {
  local rc=$?
  trap - EXIT
  if [ -n "$smoke_pid" ] && kill -0 "$smoke_pid" 2>/dev/null; then kill -TERM "$smoke_pid" 2>/dev/null || true; fi
  "$here/slurm_localhost.sh" stop || rc=1
  if [ "$rc" -eq 0 ]; then
    rm -rf "$VGDR_SLURM_DIR"
  else
    echo "run_slurm_smoke: failed (exit $rc); the cluster's folder is kept: $VGDR_SLURM_DIR" >&2
  fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 143' TERM
trap 'exit 130' INT

"$here/slurm_localhost.sh" start
# In the background, so that SIGTERM runs the traps at once instead of after the smoke test.
"$here/sbatch_smoke.sh" "$1" &
smoke_pid=$!
wait "$smoke_pid"
