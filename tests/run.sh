#!/usr/bin/env bash
# Sets up this machine and runs every test twice: an optimised build, and a build with
# AddressSanitizer and UndefinedBehaviorSanitizer. The README's test command and .ci/run.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)

bash deploy/install-deps.sh

echo "== optimised build (RelWithDebInfo) =="
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake --build build -j"$jobs"
ctest --test-dir build --output-on-failure -j"$jobs"

echo "== sanitizer build (address, undefined) =="
# A unity build (8 sources a unit): each test file parses gRPC's and GoogleTest's headers
# once a unit, not once a file; the sanitizer build compiles in half the CPU time (555 s
# against 1190 s). The optimised build stays one unit a file, so that a missing #include
# still fails CI.
cmake -S . -B build-sanitize -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTERRALUX_SANITIZE=ON \
  -DTERRALUX_BUILD_BENCH=OFF -DCMAKE_UNITY_BUILD=ON -DCMAKE_UNITY_BUILD_BATCH_SIZE=8
cmake --build build-sanitize -j"$jobs"
# GDAL and OpenEXR keep process-lifetime caches that LeakSanitizer reports as leaks.
ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir build-sanitize --output-on-failure -j"$jobs"

echo "== fuzzing (clang, libFuzzer: a short run of each target) =="
bash tests/fuzz/run.sh 15
