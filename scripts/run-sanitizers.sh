#!/usr/bin/env bash
# Sanitizer stage of .ci/run: builds everything with AddressSanitizer + UndefinedBehaviorSanitizer
# (gcc, -O1 -g, LABELMESH_SANITIZE=ON, benchmarks off) in build-asan and runs the ctest suite in
# it. Any sanitizer report fails the test that triggered it (halt_on_error). Suppressions for
# third-party code live in scripts/sanitizers/ (see the comments there).
#   LABELMESH_ASAN_TESTS  ctest -R regex to run a subset (default: the whole suite)
#   LABELMESH_ASAN_EXCLUDE  ctest -E regex of tests to leave out (default: none)
#   LABELMESH_JOBS        parallel build/test jobs (default 2)
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${LABELMESH_JOBS:-2}"
here="$(pwd)/scripts/sanitizers"
start=$(date +%s)
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g" \
  -DLABELMESH_SANITIZE=ON -DLABELMESH_BUILD_BENCH=OFF ${CMAKE_CXX_COMPILER_LAUNCHER:+-DCMAKE_CXX_COMPILER_LAUNCHER=$CMAKE_CXX_COMPILER_LAUNCHER}
cmake --build build-asan -j"$jobs"
built=$(date +%s)
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:halt_on_error=1:detect_stack_use_after_return=0:strict_string_checks=1"
export LSAN_OPTIONS="suppressions=$here/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$here/ubsan.supp"
args=(--test-dir build-asan --output-on-failure -j"$jobs")
[ -n "${LABELMESH_ASAN_TESTS:-}" ] && args+=(-R "$LABELMESH_ASAN_TESTS")
[ -n "${LABELMESH_ASAN_EXCLUDE:-}" ] && args+=(-E "$LABELMESH_ASAN_EXCLUDE")
ctest "${args[@]}"
end=$(date +%s)
echo "sanitizers: build $((built - start)) s, tests $((end - built)) s"
