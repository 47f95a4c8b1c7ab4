#!/usr/bin/env bash
# Side-by-side DEM rotating-drum benchmark: vgdr vs LIGGGHTS 3.8 vs LAMMPS (Debian packages).
# Same drum (R = 45 mm, axis y, gravity -z, 15 rpm), same 2 mm spheres, same Hooke + tangential
# history law, dt = 1e-5 s, skin 0.5 mm. Beds are settled and spun up once per deck family (cached
# in $WORK), then ROUNDS interleaved rounds of CONFIGS are timed; ratios are taken within a round
# only (the VM's speed drifts by up to 1.8x within an hour). After the timed run of round 1 each
# peer config runs a short untimed check (CHECK_STEPS) that counts pair and wall contacts per
# particle and the bed's rotation; vgdr's counts come from bench_dem's counters. Usage:
#   bench/peers/compare_drum.sh                      # defaults below
#   ROUNDS=1 CASES=3600 bench/peers/compare_drum.sh  # quick
#
# Two problems, each with its own vgdr variant and its own peer decks:
#   plane  frictionless end caps (the paper's drum): vgdr BM_Drum/<N>/<T>/3; LIGGGHTS mantle STL without
#          caps + `fix wall/gran ... primitive yplane` planes of a frictionless wall type
#          (liggghts_plane_*.in), LAMMPS rotating region cylinder with open ends + `fix wall/gran
#          yplane` with friction 0 (lammps_plane_*.in)
#   mcap   end caps with friction (mu 0.5 on every wall): vgdr BM_Drum/<N>/<T>/2; LIGGGHTS closed STL
#          with meshed caps (liggghts_*.in), LAMMPS closed region cylinder (lammps_*.in)
# Configs (<np> = 1 or 2 MPI ranks, <T> = 1 or 2 threads):
#   vgdr-<T>t (plane)          vgdr-mcap-<T>t (mcap)
#   liggghts-plane-<np>r       the mantle turns (fix move/mesh), LIGGGHTS defaults otherwise
#   liggghts-plane-c6-<np>r    mesh curvature 6 deg: the 5 deg facet edges of the mantle are not edges
#   liggghts-plane-fast-<np>r  c6 + neigh_modify every 10 check yes
#   liggghts-plane-sv-<np>r    the mantle stays put, its surface moves (surface_ang_vel): NOT the same
#                              dynamics (the bed turns slower, see docs/performance.md); the table's
#                              rotation check rejects it, kept to show that
#   lammps-plane-<np>r         (plane)
#   liggghts-<np>r, lammps-<np>r   (mcap; the decks before 2026-12-23)
# Everything is an environment variable:
set -euo pipefail
ROUNDS=${ROUNDS:-3}
CASES=${CASES:-"3600 20000"}                  # particle counts; drum length L below
WORK=${WORK:-/tmp/vgdr-peers}                 # cached beds, logs, results.tsv, contacts.tsv
STEPS_3600=${STEPS_3600:-20000}               # timed steps per run, per case (STEPS_<N>)
STEPS_20000=${STEPS_20000:-10000}
STEPS_DEFAULT=${STEPS_DEFAULT:-10000}
SETTLE_STEPS=${SETTLE_STEPS:-30000}           # preparation (not timed): settle without rotation,
SPIN_STEPS=${SPIN_STEPS:-30000}               # then spin up at 15 rpm; per case: SETTLE_STEPS_<N>
SETTLE_STEPS_20000=${SETTLE_STEPS_20000:-15000}   # (the 20k lattice starts lower: 15k steps settle it)
SPIN_STEPS_20000=${SPIN_STEPS_20000:-15000}
CHECK_STEPS=${CHECK_STEPS:-2000}              # untimed contact/rotation check per peer config (0: none)
CHECK_EVERY=${CHECK_EVERY:-500}               # thermo interval of the check (rows averaged)
CONFIGS=${CONFIGS:-"vgdr-1t liggghts-plane-1r liggghts-plane-c6-1r liggghts-plane-fast-1r lammps-plane-1r vgdr-2t liggghts-plane-2r liggghts-plane-c6-2r liggghts-plane-fast-2r lammps-plane-2r"}
MPIRUN=${MPIRUN:-"mpirun --allow-run-as-root"}
#
# ---- vgdr: the one piece that depends on bench/bench_dem.cpp ---------------------------------------
# bench_dem registers BM_Drum/<N>/<threads>/<variant 0|1|2|3> (real Bullet-BVH mesh walls; 0 paper
# drum, 1 cohesive, 2 peer-matched material with friction on every wall, 3 peer-matched material
# with frictionless end caps) and BM_DrumAnalytic/... (analytic cylinder); its counter
# "particle_steps/s" is the throughput, "coordination" and "wall_contacts/particle_step" the work.
# VGDR_BENCH: the binary ("auto": newest of build*/bench/bench_dem, build*/bench_dem).
# VGDR_FILTER (vgdr-<T>t, problem plane) and VGDR_FILTER_MCAP (vgdr-mcap-<T>t, problem mcap):
# benchmark regexes, {N} and {T} substituted.
# VGDR_CMD is eval'ed with N, T, FILTER, JSON set and must write Google Benchmark JSON to $JSON.
# VGDR_COUNTER: regex for the counter (first matching numeric field per entry; median over entries).
VGDR_BENCH=${VGDR_BENCH:-auto}
VGDR_FILTER=${VGDR_FILTER:-'^BM_Drum/{N}/{T}/3(/|$)'}
VGDR_FILTER_MCAP=${VGDR_FILTER_MCAP:-'^BM_Drum/{N}/{T}/2(/|$)'}
VGDR_CMD=${VGDR_CMD:-'OMP_NUM_THREADS=$T "$VGDR_BENCH" --benchmark_filter="$FILTER" --benchmark_out="$JSON" --benchmark_out_format=json --benchmark_format=console'}
VGDR_COUNTER=${VGDR_COUNTER:-'particle.?steps'}
# -----------------------------------------------------------------------------------------------------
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

# config name -> "code family problem np_or_threads extra-deck-vars"; family names the prepared bed
parse_config() {
  local cfg=$1 n=${1##*-} rest=${1%-*}
  case "$cfg" in
    vgdr-[12]t) echo "vgdr vgdr plane ${n%t}" ;;
    vgdr-mcap-[12]t) echo "vgdr vgdr mcap ${n%t}" ;;
    liggghts-[12]r) echo "liggghts liggghts mcap ${n%r}" ;;
    lammps-[12]r) echo "lammps lammps mcap ${n%r}" ;;
    lammps-plane-[12]r) echo "lammps lammps_plane plane ${n%r}" ;;
    liggghts-plane-*[12]r)
      local extra
      case "$rest" in
        liggghts-plane) extra="" ;;
        liggghts-plane-sv) extra="-var sv 1" ;;
        liggghts-plane-c6) extra="-var curv 6" ;;
        liggghts-plane-fast) extra="-var curv 6 -var every 10" ;;
        *) return 1 ;;
      esac
      echo "liggghts liggghts_plane plane ${n%r} $extra" ;;
    *) return 1 ;;
  esac
}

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

# geometry and data files of a family (written by drum_tools.py in prepare_case)
family_stl() { case "$1" in liggghts) echo drum.stl ;; liggghts_plane) echo mantle.stl ;; *) echo "" ;; esac; }
family_data() { [ "$1" = liggghts_plane ] && echo bed2.data || echo bed.data; }
family_prep() { echo "$HERE/${1}_prep.in"; }

# the preparation of one family in $dir (background-able); writes <family>.restart and _prep logs
prep_family() {
  local fam=$1 dir=$2 L=$3 settle=$4 spin=$5 exe
  case "$fam" in
    liggghts|liggghts_plane) exe="liggghts -var stl $(family_stl "$fam")" ;;
    lammps|lammps_plane) exe="lmp" ;;
  esac
  (cd "$dir" && $exe -in "$(family_prep "$fam")" -log "${fam}_prep.log" -echo none -screen "${fam}_prep.screen" \
     -var data "$(family_data "$fam")" -var L "$L" -var restart "$fam.restart.new" -var dump "${fam}_bed.dump" \
     -var settle "$settle" -var spin "$spin") && mv "$dir/$fam.restart.new" "$dir/$fam.restart"
}

families_needed() {  # peer families used by CONFIGS, in order, once each
  local cfg spec seen=" "
  for cfg in $CONFIGS; do
    spec=$(parse_config "$cfg") || { echo "unknown config $cfg" >&2; exit 1; }
    set -- $spec
    [ "$1" = vgdr ] && continue
    case "$seen" in *" $2 "*) ;; *) seen="$seen$2 "; echo "$2" ;; esac
  done
}

prepare_case() {  # $1 = N: data files, STLs, settled + spun-up restarts of every family needed (cached)
  local N=$1 L dir settle spin fam stamp todo=() pids=()
  L=$(drum_length_m "$N"); settle=$(settle_for "$N"); spin=$(spin_for "$N")
  dir="$WORK/n$N"
  mkdir -p "$dir"
  $TOOLS stl --length "$L" --out "$dir/drum.stl" >/dev/null
  $TOOLS stl --length "$L" --no-caps --out "$dir/mantle.stl" >/dev/null
  $TOOLS data --n "$N" --length "$L" --out "$dir/bed.data" >/dev/null
  $TOOLS data --n "$N" --length "$L" --types 2 --out "$dir/bed2.data" >/dev/null
  for fam in $(families_needed); do
    local inputs=("$(family_prep "$fam")" "$dir/$(family_data "$fam")")
    [ -z "$(family_stl "$fam")" ] || inputs+=("$dir/$(family_stl "$fam")")
    stamp=$(cat "${inputs[@]}" | md5sum | cut -c1-12)-$settle-$spin
    if [ -f "$dir/$fam.stamp" ] && [ "$(cat "$dir/$fam.stamp")" = "$stamp" ] && [ -f "$dir/$fam.restart" ]; then
      echo "# n$N $fam: cached bed (verification: $dir/verify_$fam.txt)"
      continue
    fi
    rm -f "$dir/$fam.restart" "$dir/$fam.stamp"
    echo "$stamp" > "$dir/$fam.stamp.new"
    todo+=("$fam")
  done
  [ ${#todo[@]} -gt 0 ] || return 0
  echo "# n$N: preparing ${todo[*]} (L = $L m, settle $settle + spin $spin steps, two at a time)"
  local i failed=0
  for ((i = 0; i < ${#todo[@]}; i += 2)); do
    pids=()
    for fam in "${todo[@]:i:2}"; do prep_family "$fam" "$dir" "$L" "$settle" "$spin" & pids+=($!); done
    for p in "${pids[@]}"; do wait "$p" || failed=1; done
  done
  [ $failed -eq 0 ] || { echo "# n$N: preparation failed, see $dir/*_prep.screen" >&2; exit 1; }
  for fam in "${todo[@]}"; do
    {
      echo "## $fam n$N: settled bed (before rotation)"
      $TOOLS fill "$dir/${fam}_bed.dump" --length "$L"
      echo "## $fam n$N: thermo of the preparation (omega_bed/w = <z vx - x vz>/<x^2+z^2> / (2 pi/4 s))"
      $TOOLS spin "$dir/${fam}_prep.log"
    } | tee "$dir/verify_$fam.txt"
    mv "$dir/$fam.stamp.new" "$dir/$fam.stamp"
  done
}

vgdr_filter() {  # $1 problem, $2 N, $3 T
  local f
  [ "$1" = mcap ] && f=$VGDR_FILTER_MCAP || f=$VGDR_FILTER
  f=${f//\{N\}/$2}; echo "${f//\{T\}/$3}"
}

prepare_vgdr() {  # one untimed run per case so that bench_dem's own bed cache ($TMPDIR) exists
  local N=$1 T=1 bin FILTER JSON problem=plane
  bin=$(find_vgdr_bench)
  [ -n "$bin" ] && [ -x "$bin" ] || return 0
  case " $CONFIGS " in *" vgdr-"[12]t" "*) ;; *" vgdr-mcap-"*) problem=mcap ;; *) return 0 ;; esac
  JSON="$WORK/n$N/vgdr_warm.json"
  FILTER=$(vgdr_filter "$problem" "$N" "$T")
  echo "# n$N: vgdr warm-up run (prepares bench_dem's cached bed if missing)"
  (export N T JSON FILTER VGDR_BENCH="$bin"; bash -c "$VGDR_CMD" > "$WORK/n$N/vgdr_warm.log" 2>&1) ||
    echo "# n$N: vgdr warm-up failed, see $WORK/n$N/vgdr_warm.log" >&2
}

# peer deck command (without launcher, steps and log options) of a config
peer_exe() {  # $1 code $2 family $3 np $4 L, rest: extra vars
  local code=$1 fam=$2 np=$3 L=$4; shift 4
  local deck="$HERE/${fam}_run.in"
  if [ "$code" = liggghts ]; then
    echo "liggghts -in $deck -var restart $fam.restart -var stl $(family_stl "$fam") -var L $L -var px $np $*"
  else
    echo "lmp -in $deck -var restart $fam.restart -var L $L -var px $np $*"
  fi
}

# run one config; appends "case round config psteps_per_s rss_kB loop_s cpu_s wall_s cores problem" to
# results.tsv and, for round 1 (peers: from the check run), "case config problem pair wall omega" to
# contacts.tsv
run_config() {
  local N=$1 round=$2 cfg=$3 L dir steps log out ps rss="nan" secs="nan" cpu="nan" wall="nan" cores=1 spec
  local code fam problem np extra
  spec=$(parse_config "$cfg") || { echo "unknown config $cfg" >&2; return 1; }
  read -r code fam problem np extra <<< "$spec"
  L=$(drum_length_m "$N"); dir="$WORK/n$N"; steps=$(steps_for "$N")
  log="$dir/r${round}_$cfg.log"; out="$dir/r${round}_$cfg.time"
  if [ "$code" = vgdr ]; then
    local T=$np bin FILTER JSON="$dir/r${round}_$cfg.json"
    bin=$(find_vgdr_bench)
    if [ -z "$bin" ] || [ ! -x "$bin" ]; then
      echo "# $cfg skipped: no vgdr bench binary (build bench_dem or set VGDR_BENCH)" >&2; return 0
    fi
    FILTER=$(vgdr_filter "$problem" "$N" "$T")
    (export N T JSON FILTER VGDR_BENCH="$bin"; /usr/bin/time -v -o "$out" bash -c "$VGDR_CMD" > "$log" 2>&1) ||
      { echo "# $cfg failed, see $log" >&2; return 0; }
    ps=$($TOOLS vgdr "$JSON" --counter "$VGDR_COUNTER") || { echo "# $cfg: no counter, see $JSON" >&2; return 0; }
    read -r rss cpu wall < <($TOOLS rss "$out")
    cores=$T
    if [ "$round" -eq 1 ]; then
      printf '%s\t%s\t%s\t%s\n' "$N" "$cfg" "$problem" "$($TOOLS contacts "$JSON" | tr ' ' '\t')" >> "$WORK/contacts.tsv"
    fi
  else
    local exe launcher=""
    [ "$np" -gt 1 ] && launcher="$MPIRUN -np $np"
    exe=$(peer_exe "$code" "$fam" "$np" "$L" $extra)
    (cd "$dir" && /usr/bin/time -v -o "$out" $launcher $exe -var steps "$steps" -log "$log" -echo none -screen "${log%.log}.screen" > "${log%.log}.stdout") ||
      { echo "# $cfg failed, see $log" >&2; return 0; }
    read -r ps secs _ < <($TOOLS loop "$log")
    read -r rss cpu wall < <($TOOLS rss "$out")
    [ "$np" -eq 1 ] || rss="nan"   # GNU time's peak RSS is one process's, not the sum of the ranks
    cores=$np
    if [ "$round" -eq 1 ] && [ "$CHECK_STEPS" -gt 0 ]; then  # contact counts do not depend on the ranks: 1 rank
      local clog="$dir/check_$cfg.log"
      exe=$(peer_exe "$code" "$fam" 1 "$L" $extra)
      if (cd "$dir" && $exe -var check 1 -var steps "$CHECK_STEPS" -var nthermo "$CHECK_EVERY" -log "$clog" -echo none \
            -screen "${clog%.log}.screen" > "${clog%.log}.stdout"); then
        printf '%s\t%s\t%s\t%s\n' "$N" "$cfg" "$problem" "$($TOOLS contacts "$clog" | tr ' ' '\t')" >> "$WORK/contacts.tsv"
      else
        echo "# $cfg: check run failed, see $clog" >&2
      fi
    fi
  fi
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$N" "$round" "$cfg" "$ps" "$rss" "$secs" "$cpu" "$wall" "$cores" "$problem" >> "$WORK/results.tsv"
  printf '# n%-6s round %s %-24s %8.3f M particle-steps/s\n' "$N" "$round" "$cfg" "$(python3 -c "print($ps/1e6)")"
}

main() {
  install_peers
  mkdir -p "$WORK"
  echo "# vgdr bench: $(find_vgdr_bench || true)   work: $WORK   $(nproc) cpus, load: $(cut -d' ' -f1-3 /proc/loadavg)"
  local N cfg round stamp
  for cfg in $CONFIGS; do parse_config "$cfg" >/dev/null || { echo "unknown config $cfg" >&2; exit 1; }; done
  for N in $CASES; do prepare_case "$N"; prepare_vgdr "$N"; done
  stamp=$(date +%s)
  for f in results contacts; do [ -f "$WORK/$f.tsv" ] && mv "$WORK/$f.tsv" "$WORK/$f.$stamp.tsv"; done
  printf 'case\tround\tconfig\tparticle_steps_per_s\tpeak_rss_kB\tloop_s\tcpu_s\twall_s\tcores\tproblem\n' > "$WORK/results.tsv"
  printf 'case\tconfig\tproblem\tpair_contacts_per_particle\twall_contacts_per_particle\tomega_bed_over_omega\tatoms_min\n' > "$WORK/contacts.tsv"
  for N in $CASES; do
    for round in $(seq 1 "$ROUNDS"); do
      for cfg in $CONFIGS; do run_config "$N" "$round" "$cfg"; done
    done
  done
  echo "# load after: $(cut -d' ' -f1-3 /proc/loadavg)"
  $TOOLS table "$WORK/results.tsv" --contacts "$WORK/contacts.tsv" | tee "$WORK/summary.txt"
}
main "$@"
