#!/usr/bin/env bash
# Fuzz stage of .ci/run: builds the libFuzzer harnesses of fuzz/ with clang-14 (LABELMESH_FUZZ=ON:
# -fsanitize=fuzzer,address,undefined; ITK, built with gcc, links as is) in build-fuzz, then runs
# each for a bounded number of inputs from its committed seed corpus fuzz/corpus/<harness>/
# (copied to a scratch folder, so the committed seeds stay small). The seed is fixed, so runs
# stay close to each other (not identical: address layout and timing still steer libFuzzer), and
# every input a run found is committed to fuzz/corpus/ as a seed, so CI replays it each time
# (run with another LABELMESH_FUZZ_SEED, or more LABELMESH_FUZZ_RUNS, to look further). A crash leaves crash-* files in
# build-fuzz/fuzz-artifacts/ and fails the stage; turn each into a test in
# tests/io/fuzz_regression_test.cpp.
#   LABELMESH_FUZZ_RUNS     inputs per harness (default 20000, about 5-15 s each here)
#   LABELMESH_FUZZ_SEED     libFuzzer's -seed (default 1)
#   LABELMESH_FUZZ_SECONDS  time cap per harness (default 60)
#   LABELMESH_FUZZERS       harness names to run (default: all seven)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${LABELMESH_FUZZ_SECONDS:-60}"
runs="${LABELMESH_FUZZ_RUNS:-20000}"
seed="${LABELMESH_FUZZ_SEED:-1}"
fuzzers=(${LABELMESH_FUZZERS:-nifti nrrd seg_nrrd metaimage label_table config contacts})
start=$(date +%s)
cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g" \
  -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
  -DLABELMESH_FUZZ=ON -DLABELMESH_BUILD_TESTS=OFF -DLABELMESH_BUILD_BENCH=OFF \
  ${CMAKE_CXX_COMPILER_LAUNCHER:+-DCMAKE_CXX_COMPILER_LAUNCHER=$CMAKE_CXX_COMPILER_LAUNCHER}
targets=()
for f in "${fuzzers[@]}"; do targets+=("fuzz_$f"); done
cmake --build build-fuzz -j"${LABELMESH_JOBS:-2}" --target "${targets[@]}"
built=$(date +%s)
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$(pwd)/scripts/sanitizers/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$(pwd)/scripts/sanitizers/ubsan.supp"
artifacts="$(pwd)/build-fuzz/fuzz-artifacts"
mkdir -p "$artifacts"
status=0
for f in "${fuzzers[@]}"; do
  work="$(pwd)/build-fuzz/fuzz-work/$f"
  rm -rf "$work" && mkdir -p "$work"
  cp fuzz/corpus/"$f"/* "$work"/
  mkdir -p "$work.tmp"
  t0=$(date +%s)
  if ! TMPDIR="$work.tmp" build-fuzz/fuzz/fuzz_"$f" -seed="$seed" -runs="$runs" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
      -malloc_limit_mb=1024 -print_final_stats=1 -artifact_prefix="$artifacts/$f-" \
      "$work" fuzz/corpus/"$f" > "build-fuzz/fuzz-$f.log" 2>&1; then
    echo "fuzz: $f FAILED (see build-fuzz/fuzz-$f.log, inputs in $artifacts)"
    tail -40 "build-fuzz/fuzz-$f.log"
    status=1
  fi
  rm -rf "$work.tmp"
  done_runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "build-fuzz/fuzz-$f.log" | grep -o '[0-9]*$' || echo "?")
  echo "fuzz: $f $(( $(date +%s) - t0 )) s, $done_runs inputs"
done
echo "fuzzers: build $((built - start)) s, runs $(( $(date +%s) - built )) s"
exit $status
