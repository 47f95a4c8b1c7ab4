#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan, build folder build-fuzz/) and runs one of them.
#   bash tests/fuzz/run.sh TARGET SECONDS [libFuzzer flags...]
# TARGET: recording | stl | scenario. It starts from the seed corpus tests/fuzz/corpus/TARGET plus the
# kept findings tests/data/fuzz/TARGET, adds what it learns to build-fuzz/corpus/TARGET, writes a
# crashing input to build-fuzz/findings/TARGET/ and exits non-zero. The log is
# build-fuzz/logs/TARGET.log; its last lines give the executions (#N) and coverage (cov: ft:).
# Environment: VGDR_FUZZ_BUILD (folder, default build-fuzz), VGDR_FUZZ_JOBS (build jobs, default 2).
set -euo pipefail
cd "$(dirname "$0")/../.."
target="${1:?usage: run.sh recording|stl|scenario SECONDS}"
seconds="${2:?usage: run.sh TARGET SECONDS}"
shift 2
case "$target" in recording|stl|scenario) ;; *) echo "run.sh: unknown target '$target'" >&2; exit 2 ;; esac
build="${VGDR_FUZZ_BUILD:-build-fuzz}"
if [ ! -f "$build/CMakeCache.txt" ]; then
  CXX=clang++ cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVGDR_FUZZ=ON \
    -DVGDR_BUILD_TESTS=OFF -DVGDR_BUILD_BENCH=OFF >/dev/null
fi
cmake --build "$build" -j"${VGDR_FUZZ_JOBS:-2}" --target "fuzz_$target" >/dev/null
corpus="$build/corpus/$target"
mkdir -p "$corpus" "$build/findings/$target" "$build/logs"
seeds=(tests/fuzz/corpus/"$target")
[ -d "tests/data/fuzz/$target" ] && seeds+=("tests/data/fuzz/$target")
# Dictionaries of the formats' words help the fuzzer past the keyword checks.
dict=()
[ -f "tests/fuzz/$target.dict" ] && dict=(-dict="tests/fuzz/$target.dict")
log="$build/logs/$target.log"
status=0
"$build/tests/fuzz/fuzz_$target" "$corpus" "${seeds[@]}" "${dict[@]}" -max_total_time="$seconds" -max_len=16384 \
  -timeout=10 -rss_limit_mb=4096 -print_final_stats=1 -artifact_prefix="$build/findings/$target/" "$@" \
  >"$log" 2>&1 || status=$?
grep -E '^#[0-9]+[[:space:]]+(INITED|DONE)|^stat::number_of_executed_units|ERROR|SUMMARY|Test unit written' "$log" || true
exit "$status"
