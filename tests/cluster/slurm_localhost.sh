#!/usr/bin/env bash
# A one-node Slurm cluster on localhost, for tests/cluster/sbatch_smoke.sh and for trying the sbatch
# scripts of docs/cluster.md by hand: munged, slurmctld and slurmd of Debian's slurm-wlm and munge,
# run by the calling user (root; no systemd, no cgroups needed) from a private state folder that holds
# everything they write (slurm.conf, munge key and socket, state, spool, pid files, logs).
#
# Usage: slurm_localhost.sh start|stop|status
#   start   writes slurm.conf (the node's CPUs and RealMemory as `slurmd -C` reads them), starts the
#           daemons and waits until the node is idle; does nothing when the cluster already runs
#   stop    cancels every job, ends the daemons and every process left from the cluster's jobs, and
#           removes the runtime files (slurm.conf and log/ stay for reading); does nothing when stopped
#   status  the daemons and sinfo; exit 0 when the node is up, 3 when the cluster is not running
# Environment:
#   VGDR_SLURM_DIR   the state folder (default /tmp/vgdr-slurm-<user>). Keep its path short: munge's and
#                    slurmd's sockets live in it and a socket path has at most 107 bytes.
#   VGDR_SLURM_AUTH  munge (the default when munged is installed) or none (auth/none, cred/none)
# The ports are the first free pair from 16817/16818. Use the cluster with
#   export SLURM_CONF=$VGDR_SLURM_DIR/slurm.conf   (start prints the line), then sinfo, sbatch, srun.
# Exit status: 0 done, 1 failed (the daemons' log tails are printed), 2 usage, 3 (status) not running.
set -euo pipefail

dir="${VGDR_SLURM_DIR:-/tmp/vgdr-slurm-$(id -un)}"
conf="$dir/slurm.conf"
export SLURM_CONF="$conf"
# Every daemon gets this variable (and only the daemons: the caller's environment does not have it),
# so that stop and status find exactly this cluster's processes, slurmstepd included.
marker="VGDR_SLURM_DAEMON_OF=$dir"
regex_quote() { printf '%s' "$1" | sed 's/[][\\.*^$]/\\&/g'; }
marker_pattern=$(regex_quote "$marker")
conf_pattern=$(regex_quote "SLURM_CONF=$conf")
start_timeout_s=30
job_end_timeout_s=30
term_timeout_s=15
first_port=16817
last_port=16999
poll_s=0.2

log() { echo "slurm_localhost: $*" >&2; }

# The ids of the processes whose environment (/proc/PID/environ, NUL-separated entries) has, for
# every basic regular expression given, an entry that it matches whole; one id per line.
pids_with_env() {
  local files=(/proc/[0-9]*/environ) pattern
  for pattern in "$@"; do
    [ ${#files[@]} -gt 0 ] || break
    mapfile -t files < <(grep -lzx -- "$pattern" "${files[@]}" 2>/dev/null || true)
  done
  local f
  for f in "${files[@]}"; do f=${f#/proc/}; echo "${f%/environ}"; done
}

# The ids of the running processes of this cluster: its daemons (marker) and what its jobs left
# behind (SLURM_CONF of this cluster and a SLURM_JOB_ID), never this script or its callers.
cluster_pids() {
  local self_chain=" $$ " p=$$
  while [ "$p" -gt 1 ] 2>/dev/null; do
    p=$(awk '/^PPid:/ {print $2}' "/proc/$p/status" 2>/dev/null || echo 1)
    self_chain+="$p "
  done
  local pid
  for pid in $( (pids_with_env "$marker_pattern"; pids_with_env "$conf_pattern" 'SLURM_JOB_ID=.*') | sort -u); do
    case "$self_chain" in *" $pid "*) continue ;; esac
    echo "$pid"
  done
}

pid_alive() { [ -n "${1:-}" ] && kill -0 "$1" 2>/dev/null; }
pid_from() { if [ -s "$1" ]; then cat "$1"; fi; }

# Waits until the command "$@" succeeds or $1 seconds pass; the status says which.
wait_for() {
  local timeout_s=$1; shift
  local deadline=$((SECONDS + timeout_s))
  until "$@"; do
    [ "$SECONDS" -ge "$deadline" ] && return 1
    sleep "$poll_s"
  done
}

port_busy() { (: < "/dev/tcp/127.0.0.1/$1") 2>/dev/null; }

# The first pair of free TCP ports (slurmctld, slurmd) from first_port on.
free_port_pair() {
  local p
  for ((p = first_port; p < last_port; p += 2)); do
    if ! port_busy "$p" && ! port_busy "$((p + 1))"; then echo "$p $((p + 1))"; return 0; fi
  done
  log "no free port pair in $first_port-$last_port"; return 1
}

auth_kind() {
  local want="${VGDR_SLURM_AUTH:-}"
  if [ -z "$want" ]; then
    if command -v munged >/dev/null && command -v munge >/dev/null; then want=munge; else want=none; fi
  fi
  case "$want" in munge|none) echo "$want" ;; *) log "VGDR_SLURM_AUTH = $want must be munge or none"; exit 2 ;; esac
}

# The hardware line of `slurmd -C` (CPUs, Boards, SocketsPerBoard, CoresPerSocket, ThreadsPerCore,
# RealMemory [MiB]) without its NodeName.
node_hardware() {
  local line
  line=$(slurmd -C 2>/dev/null | grep '^NodeName=' | head -n1) || true
  [ -n "$line" ] || { log "slurmd -C did not report the node's hardware"; return 1; }
  echo "${line#NodeName=* }"
}

write_conf() {
  local auth=$1 ctld_port=$2 slurmd_port=$3 hardware=$4 user
  user=$(id -un)
  local auth_lines="AuthType=auth/none
CredType=cred/none"
  if [ "$auth" = munge ]; then
    auth_lines="AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge/munge.socket"
  fi
  cat > "$conf.tmp" <<EOF
# Written by tests/cluster/slurm_localhost.sh start; a one-node cluster on localhost.
ClusterName=vgdrlocal
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=$user
SlurmdUser=$user
$auth_lines
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SwitchType=switch/none
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$dir/log/jobcomp.log
MailProg=/bin/true
ReturnToService=2
NodeName=localhost NodeHostname=localhost NodeAddr=127.0.0.1 $hardware State=UNKNOWN
PartitionName=local Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
  mv "$conf.tmp" "$conf"
}

start_munge() {
  local m="$dir/munge"
  mkdir -p "$m"
  chmod 755 "$dir" "$m"  # munged wants the socket's folder open to all (execute)
  if [ ! -s "$m/munge.key" ]; then
    (umask 077; dd if=/dev/urandom of="$m/munge.key.tmp" bs=1024 count=1 status=none)
    mv "$m/munge.key.tmp" "$m/munge.key"
  fi
  chmod 600 "$m/munge.key"
  env "$marker" munged --key-file="$m/munge.key" --socket="$m/munge.socket" --pid-file="$m/munged.pid" \
    --log-file="$dir/log/munged.log" --seed-file="$m/munged.seed"
  munge -S "$m/munge.socket" -n | unmunge -S "$m/munge.socket" >/dev/null
}

node_state() { sinfo -h -n localhost -o %T 2>/dev/null | head -n1; }
node_idle() { [ "$(node_state)" = idle ]; }
ctld_up() { scontrol ping 2>/dev/null | grep -q ' is UP'; }
daemons_running() {
  pid_alive "$(pid_from "$dir/slurmctld.pid")" && pid_alive "$(pid_from "$dir/slurmd.pid")"
}

show_logs() {
  local f
  for f in "$dir"/log/*.log; do
    [ -s "$f" ] || continue
    echo "--- tail of $f" >&2
    tail -n 20 "$f" >&2
  done
}

do_start() {
  if daemons_running && ctld_up; then
    log "already running ($conf); node $(node_state)"
    echo "export SLURM_CONF=$conf"
    return 0
  fi
  do_stop quiet
  local auth ports hardware
  auth=$(auth_kind)
  ports=$(free_port_pair)
  hardware=$(node_hardware)
  mkdir -p "$dir/state" "$dir/spool" "$dir/log"
  write_conf "$auth" "${ports% *}" "${ports#* }" "$hardware"
  if [ "$auth" = munge ]; then
    start_munge || { log "munged did not start"; show_logs; do_stop quiet; return 1; }
  fi
  env "$marker" slurmctld || { log "slurmctld did not start"; show_logs; do_stop quiet; return 1; }
  if ! wait_for "$start_timeout_s" ctld_up; then
    log "slurmctld did not answer within $start_timeout_s s"; show_logs; do_stop quiet; return 1
  fi
  env "$marker" slurmd -N localhost || { log "slurmd did not start"; show_logs; do_stop quiet; return 1; }
  if ! wait_for "$start_timeout_s" node_idle; then
    log "the node is '$(node_state)', not idle, after $start_timeout_s s"; show_logs; do_stop quiet; return 1
  fi
  log "up: ${auth} auth, ports ${ports/ //}, node localhost ($hardware) idle"
  echo "export SLURM_CONF=$conf"
}

no_cluster_pids() { [ -z "$(cluster_pids)" ]; }
no_jobs() { [ -z "$(squeue -h -o %i 2>/dev/null)" ]; }

do_stop() {
  local quiet=${1:-}
  if pid_alive "$(pid_from "$dir/slurmctld.pid")" && ctld_up; then
    local jobs
    jobs=$(squeue -h -o %i 2>/dev/null || true)
    if [ -n "$jobs" ]; then
      # shellcheck disable=SC2086
      scancel $jobs 2>/dev/null || true
      wait_for "$job_end_timeout_s" no_jobs || log "jobs still listed after $job_end_timeout_s s: $(squeue -h -o %i | tr '\n' ' ')"
    fi
  fi
  local pids
  pids=$(cluster_pids)
  if [ -n "$pids" ]; then
    # shellcheck disable=SC2086
    kill -TERM $pids 2>/dev/null || true
    if ! wait_for "$term_timeout_s" no_cluster_pids; then
      pids=$(cluster_pids)
      log "still running after SIGTERM, sent SIGKILL: $pids"
      # shellcheck disable=SC2086
      if [ -n "$pids" ]; then kill -KILL $pids 2>/dev/null || true; fi
      wait_for "$term_timeout_s" no_cluster_pids || { log "could not end: $(cluster_pids)"; return 1; }
    fi
  fi
  rm -rf "$dir/state" "$dir/spool" "$dir/munge/munge.socket" "$dir/munge/munge.socket.lock" \
    "$dir/munge/munged.pid" "$dir/slurmctld.pid" "$dir/slurmd.pid"
  [ -n "$quiet" ] || log "stopped ($dir)"
}

do_status() {
  local name pidfile pid
  for name in munged slurmctld slurmd; do
    pidfile="$dir/$name.pid"
    [ "$name" = munged ] && pidfile="$dir/munge/munged.pid"
    pid=$(pid_from "$pidfile")
    if pid_alive "$pid"; then echo "$name: running (pid $pid)"; else echo "$name: not running"; fi
  done
  if daemons_running && ctld_up; then
    sinfo
    echo "export SLURM_CONF=$conf"
    return 0
  fi
  return 3
}

case "${1:-}" in
  start) do_start ;;
  stop) do_stop ;;
  status) do_status ;;
  *) echo "usage: $0 start|stop|status   (state folder: \$VGDR_SLURM_DIR, now $dir)" >&2; exit 2 ;;
esac
