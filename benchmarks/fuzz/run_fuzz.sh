#!/usr/bin/env bash
# Fuzzes request decoding and validation (issue 7 §3): builds benchmarks/fuzz/fuzz_requests with
# clang, libFuzzer, AddressSanitizer and UndefinedBehaviorSanitizer in a build directory of its own,
# writes the seed corpus, runs libFuzzer for a fixed time and prints its final statistics.
# Exits non-zero on any finding: a crash, a sanitizer report, an unexpected exception, a hang.
#
# Usage: benchmarks/fuzz/run_fuzz.sh [SECONDS] [LIBFUZZER_FLAG...]    (SECONDS defaults to 60)
# Environment: DECANT_FUZZ_BUILD_DIR (default <source>/build-fuzz), JOBS (build jobs, default 2),
#              FUZZ_CXX (default clang++).
set -euo pipefail

seconds=60
if [[ $# -gt 0 && $1 =~ ^[0-9]+$ ]]; then
  seconds=$1
  shift
fi
src=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
build=${DECANT_FUZZ_BUILD_DIR:-$src/build-fuzz}
jobs=${JOBS:-2}
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi

# Only the fuzz target and the libraries it links are built; tests, benchmarks and examples are off.
mkdir -p "$build"
cmake -S "$src" -B "$build" -DCMAKE_CXX_COMPILER="${FUZZ_CXX:-clang++}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DDECANT_FUZZ=ON -DDECANT_SANITIZE=ON -DDECANT_BUILD_TESTS=OFF -DDECANT_BUILD_BENCHMARKS=OFF \
  -DDECANT_BUILD_EXAMPLES=OFF -DBUILD_SHARED_LIBS=OFF "${launcher[@]}" >"$build/configure.log" 2>&1 ||
  { cat "$build/configure.log"; exit 2; }
cmake --build "$build" --target fuzz_requests -j "$jobs"

bin=$build/bin/fuzz_requests
work=$build/fuzz
rm -rf "$work/seeds" "$work/artifacts"
mkdir -p "$work/corpus" "$work/artifacts"
"$bin" -write_seeds="$work/seeds"

log=$work/fuzz.log
echo "fuzzing for ${seconds} s (log: $log)"
status=0
# One process (the machine's cores are shared); -timeout catches hangs, -rss_limit_mb memory blow-ups.
# A smaller quarantine than ASan's 256 MB keeps the process's memory, which -rss_limit_mb watches, flat.
ASAN_OPTIONS=abort_on_error=1:detect_leaks=1:allocator_may_return_null=0:quarantine_size_mb=64 \
UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
  "$bin" "$work/corpus" "$work/seeds" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
  -max_len=65536 -print_final_stats=1 -artifact_prefix="$work/artifacts/" "$@" >"$log" 2>&1 || status=$?

grep -E "INITED|DONE" "$log" | sed 's/^/  /'
grep -E "^stat::" "$log" | sed 's/^/  /'
findings=$(find "$work/artifacts" -type f | wc -l)
if [[ $status -ne 0 || $findings -ne 0 ]] || grep -qE "ERROR: (Address|Leak|Undefined)Sanitizer|runtime error:|FINDING" "$log"; then
  echo "FUZZING FOUND A PROBLEM (libFuzzer status $status, $findings artifact(s) in $work/artifacts):"
  grep -nE "ERROR:|runtime error:|FINDING|SUMMARY" "$log" | head -20
  tail -40 "$log"
  exit 1
fi
echo "clean: no crash, sanitizer report, unexpected exception or hang in ${seconds} s"
