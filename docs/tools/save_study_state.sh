#!/usr/bin/env bash
# What a session runs before it stops while the long studies are under way (docs/study-state/README.md):
# issue 31's report of the runs finished so far (`vgdr filter-study ... --report-finished`, which runs
# nothing and writes into the study's staging folder only each finished run's filter_evaluation.json, what
# the study keeps of a run in place of its record), then the snapshots of issue 28's results tree, of
# issue 31's (its request and finished runs' summary.json and filter_evaluation.json: the study resumes
# from it on a new machine) and of that report into docs/study-state/, to be committed. Each part is
# skipped, with a line saying so, when its study has not started or has finished nothing yet.
#
#   docs/tools/save_study_state.sh          (environment: VGDR, VAL_RES, FILT_RES as background_studies.sh)
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
vgdr=${VGDR:-$repo/build/vgdr}
val_root=$(dirname "${VAL_RES:-/work/val-results/paper-powders}")
filt_res=${FILT_RES:-/work/filter-results}
py=${PYTHON:-/usr/bin/python3}
snap=$repo/docs/tools/study_snapshot.py
state=$repo/docs/study-state

# progress.md: per study folder (the folder of a sweep, calibration, hopper matrix or filter study:
# the one holding its *_request.json, finished or staging) its finished runs, so that the state is
# readable in the repository itself.
progress() {
  local root=$1 req d n
  while IFS= read -r req; do
    d=$(dirname "$req")
    n=$(find "$d" -mindepth 2 -maxdepth 3 -name summary.json -not -path '*.tmp-*' | wc -l)
    echo "| ${d#"$root"/} | $n |"
  done < <(find "$root" -name '*_request.json' -not -path '*/so-far/*' | sort)
}
{
  echo "# Progress of the long studies at $(date -u +%Y-%m-%dT%H:%MZ) (written by docs/tools/save_study_state.sh)"
  echo
  echo "| folder | finished runs |"
  echo "|---|---|"
  [[ -d $val_root ]] && progress "$val_root"
  [[ -d $filt_res ]] && progress "$filt_res"
} > "$state/.progress.md.tmp" && mv "$state/.progress.md.tmp" "$state/progress.md"

if [[ -d $val_root ]]; then
  "$py" "$snap" save --root "$val_root" --out "$state/$(basename "$val_root").tar.xz"
else
  echo "save_study_state.sh: no $val_root: issue 28's study has not started here"
fi

staging=$filt_res/.default-scale.partial
if [[ -d $filt_res/default-scale ]] || compgen -G "$staging/runs/*/summary.json" > /dev/null; then
  report=$filt_res/so-far
  rm -rf "$report"
  # The study's own request (docs/filter-study.md, "The report of the runs finished so far").
  "$vgdr" filter-study "$repo/scenarios/filter_study_100s.toml" \
    --materials regular_lactose,fast_flo_lactose,avicel_ph101,avicel_ph102 --rpm 5,10,15,20,30 --seeds 3 \
    --threads-per-run 1 --jobs 2 --quiet --out "$filt_res/default-scale" --report-finished "$report"
  # the report's PNGs are left out: its .dat and .gp files remake them (gnuplot FILE.gp)
  "$py" "$snap" save --root "$report" --out "$state/filter-so-far.tar.xz" --exclude-suffix .png
  "$py" "$snap" save --root "$filt_res" --out "$state/filter-results.tar.xz" --exclude-dir so-far
else
  echo "save_study_state.sh: no finished run in $staging yet: no filter-study report to keep"
fi
