#!/usr/bin/env bash
# Installs what is missing, builds beltnav and runs the workstation (the virtual belt module
# when no hardware is attached). Extra arguments go to the program.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
bash tools/deps.sh
cmake -S . -B build -G Ninja >/dev/null
cmake --build build -j "$(nproc)"
if [ -x build/app/beltnav ]; then
    exec build/app/beltnav "$@"
fi
exec build/app/beltnav-demo "$@"
