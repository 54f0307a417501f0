#!/usr/bin/env bash
# Builds the frame-decoder fuzzer with clang in build-fuzz and runs it for N seconds
# (default 30) from a seed corpus written by the encoder. Exits non-zero on a crash.
#   tools/fuzz.sh [seconds]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
seconds=${1:-30}
build="$here/build-fuzz"
jobs=${FUZZ_JOBS:-2}

cmake -S "$here" -B "$build" -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Debug \
    -DBELTNAV_FUZZ=ON -DBELTNAV_BUILD_GUI=OFF -DBELTNAV_BUILD_BENCH=OFF >/dev/null
cmake --build "$build" --target fuzz_frame_decoder -j "$jobs"
fuzzer="$build/tests/fuzz/fuzz_frame_decoder"

seeds="$build/fuzz-seeds"
corpus="$build/fuzz-corpus"
artifacts="$build/fuzz-artifacts"
rm -rf "$seeds"
mkdir -p "$seeds" "$corpus" "$artifacts"
BELTNAV_FUZZ_WRITE_SEEDS="$seeds" "$fuzzer"

export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
# libFuzzer exits non-zero when it finds a crash, a leak or a sanitizer report; the input
# that caused it is left in $artifacts.
"$fuzzer" -max_total_time="$seconds" -max_len=2048 -print_final_stats=1 \
    -artifact_prefix="$artifacts/" "$corpus" "$seeds"
echo "fuzz: ${seconds} s without a crash"
