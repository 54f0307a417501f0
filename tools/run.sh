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
    if [ -z "${DISPLAY:-}${WAYLAND_DISPLAY:-}${QT_QPA_PLATFORM:-}" ]; then
        # No screen (ssh, a server): run the same workstation offscreen for a few seconds,
        # replaying the example rectangle walk unless told otherwise, and save its window, so
        # the first run still shows everything working.
        shot="$here/build/beltnav-headless.png"
        args=("$@")
        if [ ${#args[@]} -eq 0 ] && [ -f build/examples/walk-rectangle.bnrec ]; then
            args=(--replay build/examples/walk-rectangle.bnrec)
        fi
        echo "tools/run.sh: no display; running the workstation offscreen for 15 s" \
             "(${args[*]:-on the virtual module}); its window goes to $shot" >&2
        QT_QPA_PLATFORM=offscreen exec build/app/beltnav --screenshot "$shot" --quit-after 15 \
            "${args[@]}"
    fi
    exec build/app/beltnav "$@"
fi
exec build/app/beltnav-demo "$@"
