#!/usr/bin/env bash
# Regenerates docs/accuracy.md: the paper's experiments on virtual walkers and the real walkers
# (bench/accuracy/accuracy_main.cpp, fixed seeds), with the speed figures of tools/track_speed.sh
# appended unless --no-speed.
#   tools/accuracy.sh [--no-speed] [BUILD_DIR]     (default BUILD_DIR: build-accuracy)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
speed=1
if [ "${1:-}" = "--no-speed" ]; then speed=0; shift; fi
build=${1:-$here/build-accuracy}
if [ ! -f "$build/CMakeCache.txt" ]; then
    cmake -S "$here" -B "$build" -G Ninja -DBELTNAV_BUILD_GUI=OFF -DCMAKE_BUILD_TYPE=Release
fi
cmake --build "$build" --target beltnav-accuracy beltnav-cli -j"${JOBS:-2}"
tmp=$(mktemp)
"$build/app/beltnav-accuracy" "$tmp" > /dev/null
findings="$here/bench/accuracy/findings.md"
{
    cat "$tmp"
    if [ -f "$findings" ]; then echo; cat "$findings"; fi
    if [ "$speed" = 1 ]; then echo; bash "$here/tools/track_speed.sh" "$build"; fi
} > "$here/docs/accuracy.md"
rm -f "$tmp"
echo "wrote $here/docs/accuracy.md"
