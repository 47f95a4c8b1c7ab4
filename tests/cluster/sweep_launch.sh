# shellcheck shell=bash disable=SC2034
# The launch command of `vgdr sweep` inside the jobs of sbatch_smoke.sh and requeue_check.sh (sourced
# by both; VGDR_SWEEP_LAUNCH overrides it): the MPI run farm over the job's tasks (issue #27).
sweep_launch_default="mpirun"
sweep_launch="${VGDR_SWEEP_LAUNCH:-$sweep_launch_default}"
