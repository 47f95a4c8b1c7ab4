#!/usr/bin/env bash
# Side-by-side DEM rotating-drum benchmark: vgdr vs LIGGGHTS 3.8 vs LAMMPS (Debian packages).
# Same drum (R = 45 mm, axis y, gravity -z, 15 rpm), same 2 mm spheres, same Hooke + tangential
# history law, dt = 1e-5 s, skin 0.5 mm. Beds are settled and spun up once (cached in $WORK), then
# ROUNDS interleaved rounds of CONFIGS are timed; ratios are taken within a round only (the VM's
# speed drifts by up to 1.8x within an hour). Usage:
#   bench/peers/compare_drum.sh                      # defaults below
#   ROUNDS=1 CASES=3600 bench/peers/compare_drum.sh  # quick
# Everything is an environment variable:
ROUNDS=${ROUNDS:-3}
CASES=${CASES:-"3600 20000"}                  # particle counts; drum length L below
WORK=${WORK:-/tmp/vgdr-peers}                 # cached beds, logs, results.tsv
STEPS_3600=${STEPS_3600:-20000}               # timed steps per run, per case (STEPS_<N>)
STEPS_20000=${STEPS_20000:-10000}
STEPS_DEFAULT=${STEPS_DEFAULT:-10000}
SETTLE_STEPS=${SETTLE_STEPS:-30000}           # preparation (not timed): settle without rotation,
SPIN_STEPS=${SPIN_STEPS:-30000}               # then spin up at 15 rpm; per case: SETTLE_STEPS_<N>
SETTLE_STEPS_20000=${SETTLE_STEPS_20000:-15000}   # (the 20k lattice starts lower: 15k steps settle it)
SPIN_STEPS_20000=${SPIN_STEPS_20000:-15000}
CONFIGS=${CONFIGS:-"vgdr-1t liggghts-1r lammps-1r vgdr-2t liggghts-2r"}  # order = run order; lammps-2r also known
MPIRUN=${MPIRUN:-"mpirun --allow-run-as-root"}
#
# ---- vgdr: the one piece that depends on bench/bench_dem.cpp ---------------------------------------
# bench_dem registers BM_Drum/<N>/<threads>/<variant 0|1|2> (real Bullet-BVH mesh walls; 0 paper drum,
# 1 cohesive, 2 peer-matched material) and
# BM_DrumAnalytic/... (analytic cylinder); its counter "particle_steps/s" is the throughput.
# VGDR_BENCH: the binary ("auto": newest of build*/bench/bench_dem, build*/bench_dem).
# VGDR_FILTER: benchmark regex, {N} and {T} substituted (default: mesh walls, no cohesion, the
# material matched to the peer decks: e = 0.6, mu = 0.5 on particles and on every wall; '.../0' is
# vgdr's paper drum with frictionless end caps, the default before 2026-12-14).
# VGDR_CMD is eval'ed with N, T, FILTER, JSON set and must write Google Benchmark JSON to $JSON.
# VGDR_COUNTER: regex for the counter (first matching numeric field per entry; median over entries).
VGDR_BENCH=${VGDR_BENCH:-auto}
VGDR_FILTER=${VGDR_FILTER:-'^BM_Drum/{N}/{T}/2(/|$)'}
VGDR_CMD=${VGDR_CMD:-'OMP_NUM_THREADS=$T "$VGDR_BENCH" --benchmark_filter="$FILTER" --benchmark_out="$JSON" --benchmark_out_format=json --benchmark_format=console'}
VGDR_COUNTER=${VGDR_COUNTER:-'particle.?steps'}
# -----------------------------------------------------------------------------------------------------
set -euo pipefail
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
TOOLS="python3 $HERE/drum_tools.py"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl_vader_single_copy_mechanism=none

drum_length_m() {  # drum length for N particles at ~40 % fill
  case "$1" in
    3600) echo 0.010 ;;
    20000) echo 0.055 ;;
    *) python3 -c "print('%.4f' % (0.010 * $1 / 3600))" ;;
  esac
}
steps_for() { local v="STEPS_$1"; echo "${!v:-$STEPS_DEFAULT}"; }
settle_for() { local v="SETTLE_STEPS_$1"; echo "${!v:-$SETTLE_STEPS}"; }
spin_for() { local v="SPIN_STEPS_$1"; echo "${!v:-$SPIN_STEPS}"; }

install_peers() {
  command -v liggghts >/dev/null && command -v lmp >/dev/null && command -v /usr/bin/time >/dev/null && return 0
  local SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  echo "# installing liggghts lammps time (apt-get)"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get install -y -qq liggghts lammps openmpi-bin time >/dev/null ||
    { $SUDO apt-get update -qq && $SUDO apt-get install -y -qq liggghts lammps openmpi-bin time >/dev/null; }
}

find_vgdr_bench() {
  [ "$VGDR_BENCH" != auto ] && { echo "$VGDR_BENCH"; return; }
  ls -t "$ROOT"/build*/bench/bench_dem "$ROOT"/build*/bench_dem 2>/dev/null | head -n 1 || true
}

prepare_case() {  # $1 = N: data file, STL, settled + spun-up restarts for both peers (cached)
  local N=$1 L dir stamp settle spin
  L=$(drum_length_m "$N"); settle=$(settle_for "$N"); spin=$(spin_for "$N")
  dir="$WORK/n$N"
  mkdir -p "$dir"
  $TOOLS stl --length "$L" --out "$dir/drum.stl.new" >/dev/null
  $TOOLS data --n "$N" --length "$L" --out "$dir/bed.data.new" >/dev/null
  stamp=$(cat "$HERE"/liggghts_prep.in "$HERE"/lammps_prep.in "$dir/drum.stl.new" "$dir/bed.data.new" | md5sum | cut -c1-12)
  stamp="$stamp-$settle-$spin"
  if [ -f "$dir/stamp" ] && [ "$(cat "$dir/stamp")" = "$stamp" ] && [ -f "$dir/liggghts.restart" ] && [ -f "$dir/lammps.restart" ]; then
    rm -f "$dir/drum.stl.new" "$dir/bed.data.new"
    echo "# n$N: cached beds in $dir (verification: $dir/verify.txt)"
    return
  fi
  rm -f "$dir"/*.restart "$dir/stamp"
  mv "$dir/drum.stl.new" "$dir/drum.stl"; mv "$dir/bed.data.new" "$dir/bed.data"
  echo "# n$N: preparing beds (L = $L m, settle $settle + spin $spin steps, both peers in parallel)"
  rm -f "$dir"/*.restart "$dir/stamp"
  (cd "$dir" && liggghts -in "$HERE/liggghts_prep.in" -log liggghts_prep.log -echo none -screen liggghts_prep.screen \
     -var data bed.data -var stl drum.stl -var restart liggghts.restart -var dump liggghts_bed.dump \
     -var settle "$settle" -var spin "$spin") &
  local p1=$!
  (cd "$dir" && lmp -in "$HERE/lammps_prep.in" -log lammps_prep.log -echo none -screen lammps_prep.screen \
     -var data bed.data -var L "$L" -var restart lammps.restart -var dump lammps_bed.dump \
     -var settle "$settle" -var spin "$spin") &
  local p2=$!
  local failed=0
  wait $p1 || failed=1
  wait $p2 || failed=1
  [ $failed -eq 0 ] || { echo "# n$N: preparation failed, see $dir/*_prep.screen" >&2; exit 1; }
  {
    for code in liggghts lammps; do
      echo "## $code n$N: settled bed (before rotation)"
      $TOOLS fill "$dir/${code}_bed.dump" --length "$L"
      echo "## $code n$N: thermo of the preparation (omega_bed/w = <z vx - x vz>/<x^2+z^2> / (2 pi/4 s))"
      $TOOLS spin "$dir/${code}_prep.log"
    done
  } | tee "$dir/verify.txt"
  echo "$stamp" > "$dir/stamp"
}

prepare_vgdr() {  # one untimed run per case so that bench_dem's own bed cache ($TMPDIR) exists
  local N=$1 T=1 bin FILTER JSON
  bin=$(find_vgdr_bench)
  [ -n "$bin" ] && [ -x "$bin" ] || return 0
  JSON="$WORK/n$N/vgdr_warm.json"
  FILTER=${VGDR_FILTER//\{N\}/$N}; FILTER=${FILTER//\{T\}/$T}
  echo "# n$N: vgdr warm-up run (prepares bench_dem's cached bed if missing)"
  (export N T JSON FILTER VGDR_BENCH="$bin"; bash -c "$VGDR_CMD" > "$WORK/n$N/vgdr_warm.log" 2>&1) ||
    echo "# n$N: vgdr warm-up failed, see $WORK/n$N/vgdr_warm.log" >&2
}

# run one config; appends "case round config psteps_per_s rss_kB loop_s cpu_s wall_s cores" to results.tsv
run_config() {
  local N=$1 round=$2 cfg=$3 L dir steps log out ps rss="nan" secs="nan" cpu="nan" wall="nan" cores=1
  L=$(drum_length_m "$N"); dir="$WORK/n$N"; steps=$(steps_for "$N")
  log="$dir/r${round}_$cfg.log"; out="$dir/r${round}_$cfg.time"
  case "$cfg" in
    liggghts-1r|liggghts-2r|lammps-1r|lammps-2r)
      local np exe launcher=""
      np=${cfg##*-}; np=${np%r}
      [ "$np" -gt 1 ] && launcher="$MPIRUN -np $np"
      if [ "${cfg%%-*}" = liggghts ]; then
        exe="liggghts -in $HERE/liggghts_run.in -var restart liggghts.restart -var stl drum.stl -var px $np"
      else
        exe="lmp -in $HERE/lammps_run.in -var restart lammps.restart -var L $L"
      fi
      (cd "$dir" && /usr/bin/time -v -o "$out" $launcher $exe -var steps "$steps" -log "$log" -echo none -screen "${log%.log}.screen" > "${log%.log}.stdout") ||
        { echo "# $cfg failed, see $log" >&2; return 0; }
      read -r ps secs _ < <($TOOLS loop "$log")
      read -r rss cpu wall < <($TOOLS rss "$out")
      [ "$np" -eq 1 ] || rss="nan"   # GNU time's peak RSS is one process's, not the sum of the ranks
      cores=$np
      ;;
    vgdr-1t|vgdr-2t)
      local T bin FILTER JSON="$dir/r${round}_$cfg.json"
      T=${cfg##*-}; T=${T%t}
      bin=$(find_vgdr_bench)
      if [ -z "$bin" ] || [ ! -x "$bin" ]; then
        echo "# $cfg skipped: no vgdr bench binary (build bench_dem or set VGDR_BENCH)" >&2; return 0
      fi
      FILTER=${VGDR_FILTER//\{N\}/$N}; FILTER=${FILTER//\{T\}/$T}
      (export N T JSON FILTER VGDR_BENCH="$bin"; /usr/bin/time -v -o "$out" bash -c "$VGDR_CMD" > "$log" 2>&1) ||
        { echo "# $cfg failed, see $log" >&2; return 0; }
      ps=$($TOOLS vgdr "$JSON" --counter "$VGDR_COUNTER") || { echo "# $cfg: no counter, see $JSON" >&2; return 0; }
      read -r rss cpu wall < <($TOOLS rss "$out")
      cores=$T
      ;;
    *) echo "unknown config $cfg" >&2; return 1 ;;
  esac
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$N" "$round" "$cfg" "$ps" "$rss" "$secs" "$cpu" "$wall" "$cores" >> "$WORK/results.tsv"
  printf '# n%-6s round %s %-12s %8.3f M particle-steps/s\n' "$N" "$round" "$cfg" "$(python3 -c "print($ps/1e6)")"
}

main() {
  install_peers
  mkdir -p "$WORK"
  echo "# vgdr bench: $(find_vgdr_bench || true)   work: $WORK   $(nproc) cpus, load: $(cut -d' ' -f1-3 /proc/loadavg)"
  for N in $CASES; do prepare_case "$N"; prepare_vgdr "$N"; done
  [ -f "$WORK/results.tsv" ] && mv "$WORK/results.tsv" "$WORK/results.$(date +%s).tsv"
  printf 'case\tround\tconfig\tparticle_steps_per_s\tpeak_rss_kB\tloop_s\tcpu_s\twall_s\tcores\n' > "$WORK/results.tsv"
  for N in $CASES; do
    for round in $(seq 1 "$ROUNDS"); do
      for cfg in $CONFIGS; do run_config "$N" "$round" "$cfg"; done
    done
  done
  echo "# load after: $(cut -d' ' -f1-3 /proc/loadavg)"
  $TOOLS table "$WORK/results.tsv" | tee "$WORK/summary.txt"
}
main "$@"
