#!/usr/bin/env bash
# Installs the Debian 12 packages beltnav needs to build, test and run, skipping what is there.
# Must run as root (or with sudo available). Only Debian packages are used.
set -euo pipefail
packages=(
    build-essential cmake ninja-build pkg-config git
    qt6-base-dev qt6-base-dev-tools qt6-serialport-dev qt6-svg-dev libqt6svg6
    libqcustomplot-dev libqcustomplot2.1-qt6 libeigen3-dev libgl-dev
    libbenchmark-dev clang libclang-rt-14-dev clang-format
    desktop-file-utils appstream groff-base fonts-dejavu-core file dpkg-dev lintian
)
missing=()
for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
    echo "beltnav: installing ${missing[*]}" >&2
    sudo_cmd=()
    [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
    export DEBIAN_FRONTEND=noninteractive
    "${sudo_cmd[@]}" apt-get update -qq
    "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
