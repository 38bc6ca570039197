#!/bin/sh
# scripts/setup.sh - installs the Debian packages rivals needs, when missing,
# then configures and builds it in build/ (or $RIVALS_BUILD).  Used by
# scripts/main.sh and scripts/test.sh; safe to run again.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
build=${RIVALS_BUILD:-$root/build}

# build tools, Lua 5.4 (interpreter and headers), GLPK, zlib, busted
pkgs="cmake make gcc libc6-dev lua5.4 liblua5.4-dev libglpk-dev zlib1g-dev lua-busted luarocks"
[ "${RIVALS_VALGRIND:-0}" = 1 ] && pkgs="$pkgs valgrind"
missing=""
for p in $pkgs; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
    echo "rivals: installing Debian packages:$missing"
    sudo=""
    [ "$(id -u)" -ne 0 ] && sudo="sudo"
    $sudo env DEBIAN_FRONTEND=noninteractive apt-get update -q
    $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends $missing
fi

cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release ${RIVALS_CMAKE_ARGS:-} >/dev/null
cmake --build "$build" -j "$(nproc)"
