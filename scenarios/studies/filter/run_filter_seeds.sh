#!/usr/bin/env bash
# The filter study of issue 31 (docs/filter-study.md, "The study over presets, speeds and seeds"):
# the four cohesive presets and both controls (glass beads, empty drum) at 5, 10, 15, 20 and 30 rpm,
# 3 seeds each, 100 s records at the default scale; then the paper-scale slice at 15 rpm for one preset
# (avicel_ph101, one seed), so the scale dependence of the verdict is visible.
#
#   scenarios/studies/filter/run_filter_seeds.sh [RESULTS_DIR]      (default /work/filter-results)
#
# Resumable: each step is one `vgdr filter-study` whose staging folder ".<name>.partial" keeps its
# finished runs and the checkpoints of the others; a step whose results folder exists is done. Run the
# same command again to continue. The report of the runs finished so far, while it runs: the step's
# `vgdr filter-study` command line (driver.log) plus --report-finished DIR (docs/filter-study.md). Environment: VGDR (the binary; default build/vgdr), JOBS (runs at
# once, default 2), SEEDS (default 3), SLICE=0 to skip the paper-scale step, DEFAULT_SCALE=0 to skip the
# default-scale step (so the two can run as two processes at once; never two on the same step: the
# step's lock refuses the second). The paper-scale run checkpoints every simulated second (≈ 6 CPU-min),
# so an interrupted session loses little of its ≈ 10 CPU-h. The body is one function,
# read whole before it starts, so editing this file does not disturb a running driver.
set -euo pipefail

main() {
  local repo
  repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)
  local res=${1:-/work/filter-results}
  res=$(realpath -m "$res")
  case "$res/" in
    "$repo"/*) echo "run_filter_seeds.sh: the results folder $res is inside the repository $repo; give one outside" >&2
               exit 2 ;;
  esac
  local vgdr=${VGDR:-$repo/build/vgdr}
  [[ -x $vgdr ]] || { echo "run_filter_seeds.sh: no vgdr executable at $vgdr (build it, or set VGDR)" >&2; exit 2; }
  local jobs=${JOBS:-2} seeds=${SEEDS:-3}
  mkdir -p "$res"
  log() { printf '%s %s\n' "$(date -u +%Y-%m-%dT%H:%M:%SZ)" "$*"; }
  # One filter-study step: skipped when its results folder exists, resumed when its staging folder does.
  step() {
    local name=$1; shift
    local out=$res/$name
    if [[ -d $out ]]; then log "done already: $out"; return 0; fi
    local resume=()
    [[ -d $res/.$name.partial ]] && resume=(--resume)
    log "start: $vgdr filter-study $* ${resume[*]} --out $out"
    nice -n 19 "$vgdr" filter-study "$@" "${resume[@]}" --out "$out"
    log "finished: $out"
  }
  log "driver start: results $res, vgdr $vgdr ($("$vgdr" --version 2>/dev/null | head -1))"
  if [[ ${DEFAULT_SCALE:-1} != 0 ]]; then
    step default-scale "$repo/scenarios/filter_study_100s.toml" \
      --materials regular_lactose,fast_flo_lactose,avicel_ph101,avicel_ph102 --rpm 5,10,15,20,30 \
      --seeds "$seeds" --threads-per-run 1 --jobs "$jobs" --quiet
  fi
  if [[ ${SLICE:-1} != 0 ]]; then
    step paper-scale-slice "$repo/scenarios/full_scale_slice.toml" --materials avicel_ph101 --rpm 15 --no-controls \
      --threads-per-run 1 --jobs 1 --quiet --set run.record_duration_s=100 --set output.checkpoint_interval_s=1
  fi
  log "every step asked for has finished (default scale: $res/default-scale/seeds.md, slice: $res/paper-scale-slice/seeds.md)"
}

main "$@"
exit
