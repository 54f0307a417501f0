#!/usr/bin/env bash
# Refreshes docs/images/ from the pictures the widgets_user_guide test makes (the guide's
# screenshots are never drawn by hand). Usage: tools/user_guide_images.sh [BUILD_DIR]
# (default build, the folder tools/run.sh builds in); runs the test first unless --no-run is
# given.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
run=1
build="$root/build"
for arg in "$@"; do
    case "$arg" in
        --no-run) run=0 ;;
        *) build="$(cd "$arg" && pwd)" ;;
    esac
done
if [[ $run == 1 ]]; then
    cmake --build "$build" --target widgets_user_guide
    (cd "$build" && ctest -R '^widgets_user_guide$' --output-on-failure)
fi
src="$build/test-output/user-guide"
dst="$root/docs/images"
shopt -s nullglob
pngs=("$src"/*.png)
if (( ${#pngs[@]} == 0 )); then
    echo "user_guide_images.sh: no pictures in $src (run the widgets_user_guide test)" >&2
    exit 1
fi
mkdir -p "$dst"
# Only the pictures the guide shows; the test fails if it shows one the run did not make.
for png in "${pngs[@]}"; do
    name="$(basename "$png")"
    if grep -q "images/$name" "$root/docs/user-guide.md"; then
        cp "$png" "$dst/$name"
        echo "docs/images/$name"
    fi
done
