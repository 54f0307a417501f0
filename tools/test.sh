#!/usr/bin/env bash
# Installs what is missing, builds beltnav with its tests and runs every test headless.
#   tools/test.sh              release build in build/
#   tools/test.sh --sanitize   ASan+UBSan build of the tests in build-sanitize/
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
bash tools/deps.sh
build=build
extra=()
if [ "${1:-}" = "--sanitize" ]; then
    build=build-sanitize
    extra=(-DBELTNAV_SANITIZE=ON -DBELTNAV_BUILD_BENCH=OFF -DCMAKE_BUILD_TYPE=Debug)
    export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
    export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$here/tools/lsan.supp}
    export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
fi
export QT_QPA_PLATFORM=offscreen
jobs=$(nproc)
cmake -S . -B "$build" -G Ninja -DBELTNAV_WERROR=ON "${extra[@]}"
cmake --build "$build" -j "$jobs"
ctest --test-dir "$build" --output-on-failure -j "$jobs"
