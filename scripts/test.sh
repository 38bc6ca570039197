#!/bin/sh
# scripts/test.sh - sets up (Debian packages, build) and runs every test: the
# C unit tests and the busted specs, through ctest, ending with its summary.
#   scripts/test.sh            the tests on the release build (build/)
#   scripts/test.sh --asan     the same on an AddressSanitizer/UBSan build (build-asan/)
#   scripts/test.sh --valgrind the C tests and the busted specs under valgrind (build/)
#   scripts/test.sh --all      all three
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
mode=${1:-plain}
export RIVALS_MOCAP="${RIVALS_MOCAP:-$( [ -d "$root/../shared/mocap" ] && cd "$root/../shared/mocap" && pwd || true)}"

plain() {
    RIVALS_BUILD="$root/build" "$root/scripts/setup.sh"
    ctest --test-dir "$root/build" --output-on-failure -j "$(nproc)"
}
asan() {
    RIVALS_BUILD="$root/build-asan" RIVALS_CMAKE_ARGS="-DRIVALS_SANITIZE=ON -DCMAKE_BUILD_TYPE=Debug" \
        "$root/scripts/setup.sh"
    ctest --test-dir "$root/build-asan" --output-on-failure -j "$(nproc)"
}
grind() {
    RIVALS_VALGRIND=1 RIVALS_BUILD="$root/build" "$root/scripts/setup.sh"
    # valgrind wraps every C test and busted spec; an error or a leak fails
    # it.  Not the tests of other programs (the LuaRocks build, Blender).
    ctest --test-dir "$root/build" --output-on-failure -j "$(nproc)" -E '^(rockspec|lua.clip_blender_spec)$' \
        -T memcheck --overwrite MemoryCheckCommand=/usr/bin/valgrind \
        --overwrite "MemoryCheckSuppressionFile=$root/tests/valgrind.supp" \
        --overwrite "MemoryCheckCommandOptions=--leak-check=full --errors-for-leak-kinds=definite,indirect --error-exitcode=1"
}
case "$mode" in
    plain) plain ;;
    --asan) asan ;;
    --valgrind) grind ;;
    --all) plain && asan && grind ;;
    *) echo "usage: scripts/test.sh [--asan|--valgrind|--all]" >&2; exit 2 ;;
esac
