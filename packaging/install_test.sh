#!/usr/bin/env bash
# The packaging test: builds the Debian package with CPack, installs it with dpkg, runs the three
# programs from /usr/bin, checks the installed desktop files, and removes the package again,
# also when a step fails. Exit 77 (CTest SKIP_RETURN_CODE) when it cannot run here.
#   install_test.sh BUILD_DIR WORK_DIR VERSION APP_ID PNG_CHECK
set -euo pipefail
build=$1 work=$2 version=$3 app_id=$4 png_check=$5
source=$(cd "$(dirname "$0")/.." && pwd)
pkg=beltnav
skip() { echo "SKIP: $*"; exit 77; }
# dpkg's state of the package: not-installed (or empty), installed, unpacked, half-configured...
state() { dpkg-query -W -f='${db:Status-Status}' "$pkg" 2>/dev/null || true; }
fail() { echo "FAIL: $*" >&2; exit 1; }
step() { echo "== $*"; }

[ "$(id -u)" -eq 0 ] || skip "installs a package with dpkg: run as root (CI does)"
for tool in dpkg dpkg-deb dpkg-query cpack timeout; do
    command -v "$tool" >/dev/null || skip "$tool is not available"
done
# Never replace or remove a beltnav someone installed on purpose.
case "$(state)" in
    "" | not-installed | config-files) ;;
    *) skip "a $pkg package is already installed ($(dpkg-query -W -f='${Version}' "$pkg")):" \
        "remove it first (dpkg -r $pkg)" ;;
esac

rm -rf "$work"
mkdir -p "$work/cpack" "$work/home" "$work/run"
chmod 700 "$work/run"

step "cpack -G DEB"
started=$SECONDS
cpack -G DEB --config "$build/CPackConfig.cmake" -B "$work/cpack" >"$work/cpack.log" 2>&1 ||
    { cat "$work/cpack.log"; fail "cpack failed"; }
arch=$(dpkg --print-architecture)
deb="$work/cpack/${pkg}_${version}_${arch}.deb"
[ -f "$deb" ] || { ls -l "$work/cpack"; fail "no $deb"; }
echo "built $(basename "$deb"): $(du -k "$deb" | cut -f1) KiB in $((SECONDS - started)) s"

step "control fields"
dpkg-deb -f "$deb" Package Version Architecture Section Maintainer Depends Installed-Size
[ "$(dpkg-deb -f "$deb" Version)" = "$version" ] || fail "package version is not $version"
depends=$(dpkg-deb -f "$deb" Depends)
# Computed by dpkg-shlibdeps from the binaries: at least libc, the C++ runtime and Qt.
depends_names=$(sed 's/ *([^)]*)//g; s/ *| */\n/g; s/, */\n/g' <<<"$depends")
for lib in libc6 libstdc++6 libqt6core6 libqt6widgets6 libqt6serialport6; do
    grep -qxF "$lib" <<<"$depends_names" || fail "Depends lacks $lib: $depends"
done

step "package contents"
dpkg-deb -c "$deb" | awk '{print $6}' | sed 's|^\./|/|' >"$work/contents.txt"
expect=(
    /usr/bin/beltnav /usr/bin/beltnav-cli /usr/bin/beltnav-sim
    "/usr/share/applications/$app_id.desktop" "/usr/share/metainfo/$app_id.metainfo.xml"
    "/usr/share/icons/hicolor/scalable/apps/$app_id.svg"
    /usr/share/doc/beltnav/copyright /usr/share/doc/beltnav/changelog.gz
    /usr/share/doc/beltnav/README.Debian /usr/share/doc/beltnav/examples/README.md
    /usr/share/man/man1/beltnav.1.gz /usr/share/man/man1/beltnav-cli.1.gz
    /usr/share/man/man1/beltnav-sim.1.gz
    /usr/share/beltnav/examples/floor-plan-courtyard.svg
    /usr/share/beltnav/examples/real-walk-ha001-test5.csv
    /usr/share/beltnav/examples/real-walk-ha001-test5.truth.json
)
for size in 16 22 24 32 48 64 128 256 512; do
    expect+=("/usr/share/icons/hicolor/${size}x${size}/apps/$app_id.png")
done
# The examples generated at build time (resources/CMakeLists.examples.cmake) and the user guide
# go in when they exist.
for f in "$build"/examples/*; do
    if [ -f "$f" ]; then expect+=("/usr/share/beltnav/examples/$(basename "$f")"); fi
done
if [ -f "$source/docs/user-guide.md" ]; then expect+=(/usr/share/doc/beltnav/user-guide.md); fi
for f in "${expect[@]}"; do
    grep -qx "$f" "$work/contents.txt" || fail "package lacks $f"
done
# Every file under /usr (a stray absolute install path or the build tree would show here).
if grep -v '^/usr' "$work/contents.txt" | grep -vx '/' | grep -q .; then
    grep -v '^/usr' "$work/contents.txt"
    fail "files outside /usr"
fi

# lintian, Debian's package checker, down to its informational and pedantic tags: the package
# is clean at every level, so any tag fails (experimental ones are printed only).
if command -v lintian >/dev/null; then
    step "lintian --display-info --pedantic"
    lintian --display-info --pedantic --tag-display-limit 0 "$deb" >"$work/lintian.txt" 2>&1 ||
        true
    cat "$work/lintian.txt"
    if grep -Eq '^[EWIP]: ' "$work/lintian.txt"; then fail "lintian tags the package"; fi
    echo "lintian: no error, warning, info or pedantic tag"
else
    echo "== lintian not installed (Debian package lintian): package checks skipped"
fi

step "dpkg -i"
cleanup() {
    local rc=$?
    if [ -n "$(state)" ] && [ "$(state)" != not-installed ]; then
        echo "== dpkg --purge $pkg (cleanup)"
        dpkg --purge "$pkg" >/dev/null || echo "cleanup: dpkg --purge $pkg failed" >&2
    fi
    exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM
started=$SECONDS
dpkg -i "$deb" || fail "dpkg -i failed"
echo "installed in $((SECONDS - started)) s"
dpkg-query -W -f='${Status} ${Version}\n' "$pkg"

# Run the installed programs as a user would, with no trace of this build: a fresh home (the
# workstation writes its settings there), no library path, the standard PATH.
user_env=(env -i PATH=/usr/bin:/bin HOME="$work/home" XDG_RUNTIME_DIR="$work/run" LANG=C.UTF-8
    QT_QPA_PLATFORM=offscreen)
run() { "${user_env[@]}" "$@"; }

step "/usr/bin/beltnav-cli --version"
out=$(run timeout 30 /usr/bin/beltnav-cli --version)
echo "$out"
[ "$out" = "beltnav-cli $version" ] || fail "unexpected version line"

step "beltnav-cli simulate line + track"
cd "$work"
run timeout 120 /usr/bin/beltnav-cli simulate line --seed 3 --out walk.bnrec --truth walk.truth.json
run timeout 120 /usr/bin/beltnav-cli track walk.bnrec --json walk.result.json
run timeout 120 /usr/bin/beltnav-cli evaluate walk.result.json walk.truth.json --json walk.eval.json
grep -Eq '"step_count": *[1-9][0-9]*' walk.result.json || fail "track found no steps"
echo "track: $(grep -Eo '"step_count": *[0-9]+' walk.result.json)," \
    "$(grep -Eo '"distance_m": *[0-9.]+' walk.result.json | head -1) (line: 14.7 m)"

step "beltnav-cli track on the installed real-walk example"
run timeout 120 /usr/bin/beltnav-cli track /usr/share/beltnav/examples/real-walk-ha001-test5.csv \
    --json real.result.json
grep -Eq '"step_count": *[1-9][0-9]*' real.result.json || fail "no steps in the real example"

step "/usr/bin/beltnav-sim prints its pty"
# In the background straight from env (which execs timeout), so the kill reaches it.
"${user_env[@]}" timeout 30 /usr/bin/beltnav-sim --scenario still >sim.out 2>sim.err &
sim_pid=$!
for _ in $(seq 50); do
    [ -s sim.out ] && break
    sleep 0.1
done
pty=$(head -n1 sim.out)
kill "$sim_pid" 2>/dev/null || true
wait "$sim_pid" 2>/dev/null || true
case "$pty" in
    /dev/pts/*) echo "pty: $pty" ;;
    *) cat sim.out sim.err; fail "beltnav-sim printed no pty path" ;;
esac

step "/usr/bin/beltnav --screenshot (offscreen)"
run timeout 60 /usr/bin/beltnav --screenshot "$work/screenshot.png" --quit-after 3
"$png_check" "$work/screenshot.png" 800 500 || fail "the screenshot is not a real picture"
example=/usr/share/beltnav/examples/walk-rectangle.bnrec
if [ -f "$example" ]; then
    step "/usr/bin/beltnav replays the installed $(basename "$example")"
    run timeout 60 /usr/bin/beltnav --replay "$example" --page walk \
        --screenshot "$work/replay.png" --quit-after 4
    "$png_check" "$work/replay.png" 800 500 || fail "the replay screenshot is not a real picture"
fi

step "installed desktop entry and metainfo"
if command -v desktop-file-validate >/dev/null; then
    desktop-file-validate "/usr/share/applications/$app_id.desktop"
fi
if command -v appstreamcli >/dev/null; then
    appstreamcli validate --no-net "/usr/share/metainfo/$app_id.metainfo.xml"
fi

step "dpkg -r"
dpkg -r "$pkg" >/dev/null
case "$(state)" in
    "" | not-installed) ;;
    *) fail "$pkg is '$(state)' after dpkg -r" ;;
esac
trap - EXIT
for f in "${expect[@]}" /usr/share/beltnav /usr/share/doc/beltnav; do
    [ ! -e "$f" ] || fail "$f is still there after dpkg -r"
done
echo "removed; nothing of $pkg left"
