#!/usr/bin/env bash
# Fuzzes the service: builds the libFuzzer targets of benchmarks/fuzz with clang, AddressSanitizer
# and UndefinedBehaviorSanitizer in a build directory of its own, writes each target's seed corpus,
# runs libFuzzer for a fixed time and prints its final statistics. Targets: `requests`
# (fuzz_requests: request decoding and validation, the JSON readers; issue 7 §3) and `service`
# (fuzz_service: every RPC through the planning engine; issue 21); `all` runs each in turn.
# Exits non-zero on any finding: a crash, a sanitizer report, an unexpected exception or status, a hang.
#
# Usage: benchmarks/fuzz/run_fuzz.sh [requests|service|all] [SECONDS] [LIBFUZZER_FLAG...]
#        (target defaults to requests, SECONDS to 60, per target)
# Environment: DECANT_FUZZ_BUILD_DIR (default <source>/build-fuzz), JOBS (build jobs, default 2),
#              FUZZ_CXX (default clang++), FUZZ_CXX_FLAGS (default -O1 -g1 -DNDEBUG),
#              FUZZ_FRESH=1 (start from the seeds alone, not the corpus earlier runs accumulated:
#              a bounded run, as CI's), DECANT_FUZZ_REPORT_ONLY=DIR (fuzz_service: log distinct
#              findings to DIR instead of stopping at the first).
set -euo pipefail

targets=(fuzz_requests)
case ${1:-} in
  requests) shift ;;
  service) targets=(fuzz_service); shift ;;
  all) targets=(fuzz_requests fuzz_service); shift ;;
esac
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

# Only the fuzz targets and the libraries they link are built; tests, benchmarks and examples are off.
mkdir -p "$build"
# -O1 -g1 rather than RelWithDebInfo's -O2 -g, as CI's sanitizer suite: line tables are all a report
# needs, and the build, which CI's bounded fuzzing step pays in full, takes about half the time
# (both targets 404 s against about 730 s, on 2 cores shared with other builds).
cmake -S "$src" -B "$build" -DCMAKE_CXX_COMPILER="${FUZZ_CXX:-clang++}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=${FUZZ_CXX_FLAGS:--O1 -g1 -DNDEBUG}" \
  -DDECANT_FUZZ=ON -DDECANT_SANITIZE=ON -DDECANT_BUILD_TESTS=OFF -DDECANT_BUILD_BENCHMARKS=OFF \
  -DDECANT_BUILD_EXAMPLES=OFF -DBUILD_SHARED_LIBS=OFF "${launcher[@]}" >"$build/configure.log" 2>&1 ||
  { cat "$build/configure.log"; exit 2; }
build_start=$(date +%s)
cmake --build "$build" --target "${targets[@]}" -j "$jobs"
echo "built ${targets[*]} in $(( $(date +%s) - build_start )) s"

# Runs one target; returns non-zero on a finding.
fuzz() {
  local target=$1
  shift
  local bin=$build/bin/$target
  local work=$build/fuzz/$target
  rm -rf "$work/seeds" "$work/artifacts"
  if [[ ${FUZZ_FRESH:-0} == 1 ]]; then rm -rf "$work/corpus"; fi
  mkdir -p "$work/corpus" "$work/artifacts"
  "$bin" -write_seeds="$work/seeds"
  # The minimised reproducers of earlier findings run first among the seeds: each is a regression.
  local reproducers=$src/benchmarks/fuzz/reproducers/$target
  if [[ -d $reproducers ]]; then cp "$reproducers"/*.input "$reproducers"/*.request "$work/seeds/" 2>/dev/null || true; fi

  local log=$work/fuzz.log
  echo "fuzzing $target for ${seconds} s (log: $log)"
  local status=0 start
  start=$(date +%s)
  # One process (the machine's cores are shared); -timeout catches hangs, -rss_limit_mb memory
  # blow-ups. A smaller quarantine than ASan's 256 MB keeps the process's memory, which
  # -rss_limit_mb watches, flat.
  ASAN_OPTIONS=abort_on_error=1:detect_leaks=1:allocator_may_return_null=0:quarantine_size_mb=64 \
  UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
    "$bin" "$work/corpus" "$work/seeds" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -max_len=65536 -print_final_stats=1 -artifact_prefix="$work/artifacts/" "$@" >"$log" 2>&1 || status=$?

  echo "  $target ran $(( $(date +%s) - start )) s"
  grep -E "INITED|DONE" "$log" | sed 's/^/  /'
  grep -E "^stat::" "$log" | sed 's/^/  /'
  local findings
  findings=$(find "$work/artifacts" -type f | wc -l)
  if [[ $status -ne 0 || $findings -ne 0 ]] || grep -qE "ERROR: (Address|Leak|Undefined)Sanitizer|runtime error:|FINDING" "$log"; then
    echo "FUZZING $target FOUND A PROBLEM (libFuzzer status $status, $findings artifact(s) in $work/artifacts):"
    grep -nE "ERROR:|runtime error:|FINDING|SUMMARY" "$log" | head -20
    tail -40 "$log"
    return 1
  fi
  if [[ $target == fuzz_service && -n ${DECANT_FUZZ_REPORT_ONLY:-} && -s $DECANT_FUZZ_REPORT_ONLY/findings.log ]]; then
    echo "FUZZING $target REPORTED FINDINGS (inputs in $DECANT_FUZZ_REPORT_ONLY):"
    cut -f1,3 "$DECANT_FUZZ_REPORT_ONLY/findings.log" | cut -c1-300
    return 1
  fi
  echo "  $target clean: no crash, sanitizer report, unexpected exception or status, or hang in ${seconds} s"
}

failed=0
for target in "${targets[@]}"; do
  fuzz "$target" "$@" || failed=1
done
exit $failed
