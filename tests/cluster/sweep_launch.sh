# shellcheck shell=bash disable=SC2034
# The launch command of `vgdr sweep` inside the jobs of sbatch_smoke.sh and requeue_check.sh (sourced
# by both; VGDR_SWEEP_LAUNCH overrides it). Until the MPI run farm (issue #27) is merged, `vgdr sweep`
# is not an MPI program: under mpirun every rank would run the same sweep into one folder, so it runs
# as one task. When the farm is in, switch this line to: sweep_launch_default="mpirun"
sweep_launch_default="srun -n 1"
sweep_launch="${VGDR_SWEEP_LAUNCH:-$sweep_launch_default}"
