#!/usr/bin/env bash
# The validation run of issue 28 (docs/validation.md, "Calibrated paper powders and their Table-4
# prediction"): calibrate the four paper powders against Table 3 of Faqih et al. 2006 (flow-index
# ratios, anchored on Fast-Flo's preset; the dilation in stage 2), then predict their hoppers.
#
#   scenarios/studies/validation/run_paper_powders.sh [RESULTS_DIR]     (default /work/val-results/paper-powders)
#
# Resumable: every step is one vgdr command with its own --resume (sweep, calibrate, and hopper-matrix
# since 2026-12-24: a binary older than that leaves no staging folder, so its hopper step starts again),
# and a step whose finished output folder exists is done; finished steps are
# skipped, so the same command continues an interrupted run. Everything runs under nice -n 19 with the
# run farm's 2 local jobs. The body is one function, read whole before it starts, so editing this file
# does not disturb a running driver.
#
# Steps, in the order that gives the most informative results first:
#   (a) anchor: Fast-Flo's preset (K = paper 45 x 2/15 = 6 at 3 mm) at the default scale, 4 speeds x 3 seeds
#       (seeds 101-103, none of the calibrations' 1-3, so Fast-Flo's own calibration is a recovery test)
#   (b) targets: FI_target = FI_anchor x FI_paper(powder) / FI_paper(Fast-Flo), Table 3's dilation
#   (c) stage 1, per powder: calibrate K alone (the preset's friction) to the flow-index target
#   (d) hopper-matrix --material-file on the calibrated preset (15 cells incl. Table 4's 7, 3 seeds)
#   (e) the collected table (paper / presets / calibrated), after every hopper step
#   then the four calibrated powders in one map, and stage 2: K and mu_pp with the dilation target
#   (its design's mu_s_pp = 0.3 column is stage 1's runs, copied by --reuse-runs instead of run again).
set -euo pipefail

main() {
  local repo
  repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)
  local res=${1:-/work/val-results/paper-powders}
  res=$(realpath -m "$res")
  case "$res/" in
    "$repo"/*) echo "run_paper_powders.sh: the results folder $res is inside the repository $repo; give one outside" >&2
               exit 2 ;;
  esac
  local vgdr=${VGDR:-$repo/build/vgdr}
  [[ -x $vgdr ]] || { echo "run_paper_powders.sh: no vgdr executable at $vgdr (build it, or set VGDR)" >&2; exit 2; }
  local py=${PYTHON:-/usr/bin/python3}
  local tool=$repo/scenarios/studies/validation/paper_powders.py
  local materials=$repo/scenarios/materials
  local table3=$repo/scenarios/studies/validation/paper_table3_dilation.csv
  mkdir -p "$res/scenarios"

  # Fixed choices of this study (docs/validation.md states them):
  local anchor=fast_flo_lactose
  local powders=(regular_lactose fast_flo_lactose avicel_ph101 avicel_ph102)   # most informative first
  local speeds_rpm=5,10,15,20
  local seeds=3                      # per design point and speed, and per hopper cell
  local anchor_seed=101              # anchor seeds 101, 102, 103
  local k_range=4:24                 # vgdr K at 3 mm: the presets' 6-10.67 and the targets' 2x above them
  # Stage 2's mu_s_pp design (0.3, 0.45, 0.6): from the glass-bead value 0.3, the least friction accepted
  # for a powder and the presets' value, up; the dilation falls as mu_s_pp rises (docs/validation.md,
  # "Friction calibration against the paper's dilation") and every preset is below Table 3 at 0.3, so
  # the fit is expected at the low end and the design's resolution is spent there, not up to 0.9.
  local mu_range=0.3:0.6
  local jobs=2                       # the run farm's local jobs (2 cores)
  local angles_deg=35,45,55,65,75
  local orifices_in=0.5,0.75,1.0
  # Every bed run: no VTK frames (not used, they cost disk), a checkpoint every 5 s simulated so a
  # killed run continues instead of starting again.
  local run_set=(--set output.vtk_interval_s=0 --set output.checkpoint_interval_s=5)

  log() { printf '%s %s\n' "$(date -u +%Y-%m-%dT%H:%M:%SZ)" "$*"; }

  # study OUT CMD...: runs CMD --out OUT unless OUT exists (done); with --resume where a partial folder is.
  study() {
    local out=$1; shift
    if [[ -e $out ]]; then log "done already: $out"; return 0; fi
    local partial
    partial="$(dirname "$out")/.$(basename "$out").partial"
    local resume=()
    [[ -d $partial ]] && resume=(--resume)
    mkdir -p "$(dirname "$out")"
    log "start: $* ${resume[*]} --out $out"
    local t0=$SECONDS
    nice -n 19 "$@" "${resume[@]}" --out "$out"
    log "finished in $((SECONDS - t0)) s: $out"
  }

  # The scenarios: the default drum with each powder's preset, written once (calibrate's --resume
  # checks the scenario text, so a later change of scenarios/default.toml must not reach a running study).
  local p
  for p in "${powders[@]}"; do
    local sc=$res/scenarios/$p.toml
    if [[ ! -e $sc ]]; then
      grep -q '^preset = "avicel_ph101"$' "$repo/scenarios/default.toml" ||
        { echo "run_paper_powders.sh: scenarios/default.toml no longer has the line preset = \"avicel_ph101\"" >&2; exit 2; }
      sed "s/^preset = \"avicel_ph101\"$/preset = \"$p\"/" "$repo/scenarios/default.toml" > "$sc.tmp"
      mv "$sc.tmp" "$sc"
    fi
  done

  log "driver start: results $res, vgdr $vgdr ($("$vgdr" --version 2>/dev/null | head -1)), repo commit $(git -C "$repo" rev-parse --short HEAD)"

  # (a) the anchor
  study "$res/anchor" "$vgdr" sweep "$res/scenarios/$anchor.toml" --rpm "$speeds_rpm" --seeds "$seeds" \
    --set "run.seed=$anchor_seed" "${run_set[@]}" --jobs "$jobs" --quiet

  # (b) the targets
  if [[ ! -e $res/targets.json ]]; then
    "$py" "$tool" targets --anchor-sweep "$res/anchor/sweep.json" --anchor "$anchor" --materials-dir "$materials" \
      --dilation "$table3" --out "$res/targets.json"
    log "targets written: $res/targets.json"
  fi

  table() {
    "$py" "$tool" table --results "$res" --materials-dir "$materials" --preset-cells "$repo/docs/figures/hopper-matrix/cells.csv" \
      --stage1-cells "$repo/docs/figures/calibrated-paper-powders-stage1/cells.csv" \
      --stage1-table "$repo/docs/figures/calibrated-paper-powders-stage1/table.md" \
      --out "$res/table.md" && log "table updated: $res/table.md"
  }

  # hoppers STAGE POWDER: the calibrated preset with the paper's regimes appended (for the comparison
  # only; the fit never saw them), then the hopper matrix.
  hoppers() {
    local stage=$1 powder=$2
    local dir=$res/hoppers-$stage/$powder
    mkdir -p "$dir"
    if [[ ! -e $dir/$powder.toml ]]; then
      "$py" "$tool" hopper-material --calibrated "$res/calibrate-$stage/$powder/calibrated_material.toml" \
        --preset "$materials/$powder.toml" --out "$dir/$powder.toml"
    fi
    study "$dir/matrix" "$vgdr" hopper-matrix --material-file "$dir/$powder.toml" --angles "$angles_deg" \
      --orifices-in "$orifices_in" --seeds "$seeds" --jobs "$jobs" --quiet
  }

  # map_of_four STAGE: the four calibrated powders of a stage in one Table-4 map (their cells run again:
  # the same runs as the single-powder matrices', cell for cell)
  map_of_four() {
    local stage=$1 p files=()
    for p in "${powders[@]}"; do files+=("$res/hoppers-$stage/$p/$p.toml"); done
    study "$res/hoppers-$stage/all/matrix" "$vgdr" hopper-matrix --material-file "$(IFS=,; echo "${files[*]}")" \
      --angles "$angles_deg" --orifices-in "$orifices_in" --seeds "$seeds" --jobs "$jobs" --quiet
    table
  }

  # (c)-(e) stage 1: K alone (STAGE1=0 skips it: stage 2 then runs its own mu_s_pp = 0.3 column)
  if [[ ${STAGE1:-1} != 0 ]]; then
    for p in "${powders[@]}"; do
      local fi_arg
      fi_arg=$("$py" "$tool" target-arg --targets "$res/targets.json" --powder "$p" --quantity flow_index)
      study "$res/calibrate-K/$p" "$vgdr" calibrate "$res/scenarios/$p.toml" --target-flow-index "$fi_arg" \
        --k-range "$k_range" --seeds "$seeds" "${run_set[@]}" --jobs "$jobs" --quiet
      hoppers K "$p"
      table
    done
    map_of_four K
  fi

  # stage 2: K and mu_pp against the flow index and Table 3's dilation
  for p in "${powders[@]}"; do
    local fi_arg dil_arg
    fi_arg=$("$py" "$tool" target-arg --targets "$res/targets.json" --powder "$p" --quantity flow_index)
    dil_arg=$("$py" "$tool" target-arg --targets "$res/targets.json" --powder "$p" --quantity dilation_percent)
    local reuse=()   # the design's mu_s_pp = 0.3 column is stage 1's first batch, where stage 1 ran here
    [[ -d $res/calibrate-K/$p ]] && reuse=(--reuse-runs "$res/calibrate-K/$p")
    # PH102's preset is PH101's but for K, names and paper values, and every design run sets K: its
    # first batch is PH101's, run for run (calibrate checks the settings and each run's K, friction,
    # speed and seed); only the refined points differ.
    [[ $p == avicel_ph102 && -d $res/calibrate-K-mu/avicel_ph101 ]] &&
      reuse+=(--reuse-runs "$res/calibrate-K-mu/avicel_ph101")
    study "$res/calibrate-K-mu/$p" "$vgdr" calibrate "$res/scenarios/$p.toml" --target-flow-index "$fi_arg" \
      --target-dilation-percent "$dil_arg" --fit mu_pp --k-range "$k_range" --mu-range "$mu_range" --seeds "$seeds" \
      "${run_set[@]}" "${reuse[@]}" --jobs "$jobs" --quiet
    hoppers K-mu "$p"
    table
  done
  map_of_four K-mu
  log "driver finished: every step done"
}

main "$@"
exit
