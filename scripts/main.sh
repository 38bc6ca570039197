#!/bin/sh
# scripts/main.sh - sets up (Debian packages, build) and runs the main job:
# trains the paper's chase game (JOY vs SLOW, 40x40x36 grid) and synthesizes
# scenes from it (a 1-on-1 chase and a 1-vs-4 team chase) as SVG plots, JSON
# and BVH animation, in out/chase/ (or the folder given as $1).
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$root/out/chase}
"$root/scripts/setup.sh"
export RIVALS_BUILD="${RIVALS_BUILD:-$root/build}"
export RIVALS_MOCAP="${RIVALS_MOCAP:-$( [ -d "$root/../shared/mocap" ] && cd "$root/../shared/mocap" && pwd || true)}"
exec lua5.4 "$root/scripts/games/chase.lua" --out "$out"
