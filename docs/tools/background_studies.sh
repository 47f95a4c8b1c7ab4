#!/usr/bin/env bash
# Starts (or continues) the long studies as idle-priority background jobs on a shared machine: issue 28's
# validation run (run_paper_powders.sh) and issue 31's filter study (run_filter_seeds.sh, its default-scale
# step and its paper-scale slice as two processes). Each is started only if the process in its pid file
# is not alive, so running this again is harmless; every study resumes from its own staging folders.
#
#   docs/tools/background_studies.sh start|freeze|thaw|status
#
# Environment: VAL (1 starts issue 28's driver too; default 0: that study finished on 2026-12-25 at 14:05,
# docs/validation.md, and its driver would only find every step done, or, on a machine without its
# restored results, start it all again), VGDR (a copy of the binary the studies keep: replacing build/vgdr
# must not change a study half-way; default /work/study-bin/vgdr), VAL_RES (default
# /work/val-results/paper-powders), FILT_RES
# (default /work/filter-results), LOGS (default /work/study-logs), STAGE1 (passed to the validation
# driver; default 0 here: stage 1 is finished and written up, docs/validation.md, and its run folders were
# lost with the machine of 2026-12-24, so the restarted study runs stage 2 alone). Linux cgroup v1 with
# the cpu and freezer controllers (as root): the group bg is idle (cpu.idle = 1: it gets only the CPU that
# everything else leaves), and inside it the three jobs share that in the proportion of their
# cpu.shares (below); without cgroups they run under nice 19 only.
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
vgdr=${VGDR:-/work/study-bin/vgdr}
val_res=${VAL_RES:-/work/val-results/paper-powders}
filt_res=${FILT_RES:-/work/filter-results}
logs=${LOGS:-/work/study-logs}
cg_cpu=/sys/fs/cgroup/cpu/bg
cg_frz=/sys/fs/cgroup/freezer/bg
# With VAL=1 issue 28 first (four-fifths of what the session leaves), issue 31's two steps beside it;
# without it those two share what the session leaves equally. SHARES_VAL / SHARES_FILT / SHARES_SLICE override.
declare -A shares=([val]=${SHARES_VAL:-4096} [filt]=${SHARES_FILT:-512} [slice]=${SHARES_SLICE:-512})

cgroups() {
  [[ -d /sys/fs/cgroup/cpu && -w /sys/fs/cgroup/cpu ]] || return 0
  local j
  mkdir -p "$cg_cpu" 2>/dev/null || return 0
  # The parent idle too: else the group as a whole competes with the session's own work at full weight.
  [[ -e $cg_cpu/cpu.idle ]] && echo 1 > "$cg_cpu/cpu.idle"
  for j in "${!shares[@]}"; do
    mkdir -p "$cg_cpu/$j" "$cg_frz/$j" 2>/dev/null || return 0
    # inside the idle parent the jobs keep ordinary weights (an idle group's shares cannot be set)
    [[ -e $cg_cpu/$j/cpu.idle ]] && echo 0 > "$cg_cpu/$j/cpu.idle"
    echo "${shares[$j]}" > "$cg_cpu/$j/cpu.shares"
  done
}

alive() { [[ -s $logs/$1.pid ]] && kill -0 "$(cat "$logs/$1.pid")" 2>/dev/null; }

# launch JOB CMD...: a new session whose processes all live in the job's cgroups.
launch() {
  local job=$1; shift
  if alive "$job"; then echo "$job: running (pid $(cat "$logs/$job.pid"))"; return 0; fi
  setsid bash -c '
    for f in "$0/tasks" "$1/tasks"; do [[ -w $f ]] && echo $$ > "$f"; done
    shift; exec "$@"' "$cg_cpu/$job" "$cg_frz/$job" "$@" >> "$logs/$job.log" 2>&1 < /dev/null &
  echo $! > "$logs/$job.pid"
  echo "$job: started (pid $!, log $logs/$job.log)"
}

freezer() {
  local j
  mkdir -p "$cg_cpu" 2>/dev/null || return 0
  # The parent idle too: else the group as a whole competes with the session's own work at full weight.
  [[ -e $cg_cpu/cpu.idle ]] && echo 1 > "$cg_cpu/cpu.idle"
  for j in "${!shares[@]}"; do
    [[ -w $cg_frz/$j/freezer.state ]] && echo "$1" > "$cg_frz/$j/freezer.state"
  done
  return 0
}

case ${1:-start} in
  start)
    [[ -x $vgdr ]] || { echo "background_studies.sh: no binary at $vgdr (copy build/vgdr there)" >&2; exit 2; }
    mkdir -p "$logs"; cgroups
    if [[ ${VAL:-0} == 1 ]]; then
      launch val env VGDR="$vgdr" STAGE1="${STAGE1:-0}" bash "$repo/scenarios/studies/validation/run_paper_powders.sh" "$val_res"
    else
      echo "val: not started (issue 28's study has finished; VAL=1 starts its driver)"
    fi
    launch filt env VGDR="$vgdr" SLICE=0 bash "$repo/scenarios/studies/filter/run_filter_seeds.sh" "$filt_res"
    launch slice env VGDR="$vgdr" DEFAULT_SCALE=0 bash "$repo/scenarios/studies/filter/run_filter_seeds.sh" "$filt_res" ;;
  freeze) freezer FROZEN ;;
  thaw) freezer THAWED ;;
  status)
    for j in val filt slice; do if alive "$j"; then echo "$j: running"; else echo "$j: not running"; fi; done ;;
  *) echo "usage: background_studies.sh start|freeze|thaw|status" >&2; exit 2 ;;
esac
