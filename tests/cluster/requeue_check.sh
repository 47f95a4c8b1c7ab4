#!/usr/bin/env bash
# A manual check (about 5 min, too long for the test suite) of the time-limit recipe of
# docs/cluster.md on a running Slurm cluster (the localhost one of slurm_localhost.sh): a job with
# --signal=B:USR1@270 --time=5 --requeue runs `vgdr sweep` of the tiny scenario (one 20 s record,
# checkpoints every 0.5 simulated s); USR1 reaches the batch script about 30 s in, the script requeues
# the job, Slurm ends the sweep and starts the job again (after Slurm's own delay for a requeued job,
# about 2.5 min here), and the script continues the sweep with --resume. Checked: the job COMPLETED with
# exit code 0 after one restart, and its record.csv is byte-identical to that of the same sweep run
# uninterrupted outside Slurm (run here meanwhile).
# Usage: requeue_check.sh VGDR_BINARY
# Environment: SLURM_CONF (default $VGDR_SLURM_DIR/slurm.conf); VGDR_SWEEP_LAUNCH (sweep_launch.sh).
# Exit status: 0 passed, 1 failed (the job's output is printed), 2 usage.
set -euo pipefail

here="$(cd "$(dirname "$0")" && pwd)"
source_dir="$(cd "$here/../.." && pwd)"
scenario="$source_dir/tests/data/tiny_gdr.toml"
sweep_args=(--rpm 15 --set run.record_duration_s=20 --set output.checkpoint_interval_s=0.5
            --set output.vtk_interval_s=0)
job_time_limit_min=5
signal_before_limit_s=270
finish_timeout_s=900
poll_s=2
# shellcheck source-path=SCRIPTDIR source=sweep_launch.sh
source "$here/sweep_launch.sh"

fail() { echo "requeue_check: FAIL: $*" >&2; exit 1; }

[ $# -eq 1 ] || { echo "usage: $0 VGDR_BINARY" >&2; exit 2; }
vgdr="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
[ -x "$vgdr" ] || fail "VGDR_BINARY = $1 must be an executable file"
export SLURM_CONF="${SLURM_CONF:-${VGDR_SLURM_DIR:-/tmp/vgdr-slurm-$(id -un)}/slurm.conf}"
scontrol ping 2>/dev/null | grep -q ' is UP' || fail "slurmctld of $SLURM_CONF does not answer (scontrol ping)"
work="$(mktemp -d "$(dirname "$SLURM_CONF")/requeue.XXXXXX")"

# The job script of docs/cluster.md, but only its first start requeues (USR1 is ignored after the
# restart), so that the check ends after one requeue.
cat > "$work/job.sh" <<EOF
#!/usr/bin/env bash
#SBATCH --job-name=vgdr-requeue-check
#SBATCH --nodes=1
#SBATCH --ntasks=2
#SBATCH --time=$job_time_limit_min
#SBATCH --signal=B:USR1@$signal_before_limit_s
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=$work/job.out
set -euo pipefail
out="$work/sweep"
if [ "\$(id -u)" -eq 0 ]; then export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1; fi
echo "start \$(date +%T), restart \${SLURM_RESTART_COUNT:-0}"
resume=()
[ -d "\$(dirname "\$out")/.\$(basename "\$out").partial" ] && resume=(--resume)
if [ \${#resume[@]} -eq 0 ] && [ -e "\$out" ]; then echo "\$out is finished; nothing to do"; exit 0; fi
if [ "\${SLURM_RESTART_COUNT:-0}" -eq 0 ]; then
  trap 'echo "USR1 at \$(date +%T): requeueing job \$SLURM_JOB_ID"; scontrol requeue "\$SLURM_JOB_ID"' USR1
else
  trap '' USR1
fi
$sweep_launch "$vgdr" sweep "$scenario" ${sweep_args[*]} --out "\$out" --quiet "\${resume[@]}" &
wait \$!
echo "sweep ended \$(date +%T)"
EOF

job_id=$(cd "$work" && sbatch --parsable job.sh)
job_id=${job_id%%;*}
echo "requeue_check: job $job_id submitted ($work/job.sh, sweep launched with: $sweep_launch)"
"$vgdr" sweep "$scenario" "${sweep_args[@]}" --out "$work/straight" --quiet > "$work/straight.log" 2>&1 ||
  fail "the uninterrupted sweep failed: $(tail -n 5 "$work/straight.log")"

job_field() { scontrol show job "$job_id" | grep -o "$1=[^ ]*" | head -n1 | cut -d= -f2; }
deadline=$((SECONDS + finish_timeout_s))
until case "$(job_field JobState)" in COMPLETED|FAILED|CANCELLED|TIMEOUT|NODE_FAIL|OUT_OF_MEMORY) true ;; *) false ;; esac; do
  [ "$SECONDS" -lt "$deadline" ] || { scancel "$job_id"; fail "job $job_id not finished after $finish_timeout_s s"; }
  sleep "$poll_s"
done
show() { echo "--- $work/job.out" >&2; cat "$work/job.out" >&2; }
[ "$(job_field JobState)" = COMPLETED ] || { show; fail "job $job_id: JobState=$(job_field JobState)"; }
[ "$(job_field ExitCode)" = 0:0 ] || { show; fail "job $job_id: ExitCode=$(job_field ExitCode)"; }
[ "$(job_field Restarts)" = 1 ] || { show; fail "job $job_id: Restarts=$(job_field Restarts), not 1"; }
grep -q "requeueing job $job_id" "$work/job.out" || { show; fail "no requeue in $work/job.out"; }
resumed=("$work"/sweep/*_rpm15.0_seed*/record.csv)
straight=("$work"/straight/*_rpm15.0_seed*/record.csv)
cmp "${resumed[0]}" "${straight[0]}" || { show; fail "the requeued sweep's record differs from the uninterrupted one"; }
echo "requeue_check: job $job_id requeued once by USR1, resumed and COMPLETED; record.csv identical to the"
echo "requeue_check: uninterrupted sweep's ($work)"
