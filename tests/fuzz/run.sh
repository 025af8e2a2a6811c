#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (build-fuzz/) and runs each briefly: the
# regressions first (files that once crashed must not), then SECONDS of fuzzing from the seed
# corpus (a copy: new inputs are not written into the repository). Crashes fail the run;
# out-of-memory inside GDAL's open of absurd headers is ignored (tests/fuzz/README.md).
#   tests/fuzz/run.sh [SECONDS]     (default 15 per target)
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds=${1:-15}
cmake -S . -B build-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DTERRALUX_FUZZ=ON -DTERRALUX_WERROR=OFF -DTERRALUX_BUILD_TESTS=OFF -DTERRALUX_BUILD_BENCH=OFF \
  -DCMAKE_UNITY_BUILD=ON -DCMAKE_UNITY_BUILD_BATCH_SIZE=8 >/dev/null  # as tests/run.sh's sanitizer build
cmake --build build-fuzz -j"$(nproc)" --target fuzz_request fuzz_edit fuzz_raster
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for target in request edit raster; do
  bin=build-fuzz/tests/fuzz/fuzz_$target
  for f in tests/fuzz/regressions/$target-*; do
    [ -e "$f" ] && "$bin" "$f" >/dev/null 2>&1 || { [ -e "$f" ] && { echo "fuzz: $f crashes again"; exit 1; }; }
  done
  cp -r "tests/fuzz/corpus/$target" "$work/$target"
  rc=0
  (cd "$work" && "$OLDPWD/$bin" -fork=1 -ignore_ooms=1 -rss_limit_mb=2048 \
     -max_total_time="$seconds" "$work/$target" > "$work/$target.log" 2>&1) || rc=$?
  # In fork mode libFuzzer can still end with its out-of-memory code (71) after ignoring a
  # job's OOM; that is the ignored case only when no crash, leak or timeout was written.
  artifacts=$(cd "$work" && ls crash-* leak-* timeout-* 2>/dev/null || true)
  if [ "$rc" -ne 0 ] && { [ "$rc" -ne 71 ] || [ -n "$artifacts" ]; }; then
    tail -40 "$work/$target.log"
    for a in $artifacts; do echo "fuzz: input $a:"; base64 "$work/$a" | head -20; done
    echo "fuzz: fuzz_$target found a crash (libFuzzer exit $rc)"
    exit 1
  fi
  last=$(grep '^#[0-9]*: cov' "$work/$target.log" | tail -1)
  runs=${last%%:*}
  ooms=$(echo "$last" | sed 's/.*oom\/timeout\/crash: \([0-9]*\)\/.*/\1/')
  echo "fuzz: fuzz_$target: ${runs#\#} executions, $ooms out-of-memory in GDAL ignored, no crash"
done
