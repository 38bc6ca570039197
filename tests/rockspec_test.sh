#!/bin/sh
# tests/rockspec_test.sh LUAROCKS LUA - builds the rock into a fresh tree and
# checks that require("rivals") works from it (and nothing from the source).
set -eu
luarocks=$1 lua=$2
tree=$(mktemp -d /tmp/rivals-rock-XXXXXX)
work=$(mktemp -d /tmp/rivals-src-XXXXXX)
trap 'rm -rf "$tree" "$work"' EXIT
# build from a copy, so the test never writes into the source tree
tar --exclude='./build*' --exclude='./.git' -cf - . | (cd "$work" && tar -xf -)
cd "$work"
"$luarocks" --lua-version 5.4 make rockspec/rivals-scm-1.rockspec --tree "$tree" >"$tree.log" 2>&1 || {
    cat "$tree.log"; rm -f "$tree.log"; exit 1; }
rm -f "$tree.log"
cd /
eval "$("$luarocks" --lua-version 5.4 path --tree "$tree")"
TREE="$tree" "$lua" -e '
local rivals = require("rivals")
assert(package.searchpath("rivals", package.path):find(os.getenv("TREE"), 1, true), "rivals not from the tree")
local v = rivals.solve_matrix({ { 0, 1, -1 }, { -1, 0, 1 }, { 1, -1, 0 } })
assert(math.abs(v) < 1e-12)
print("rock ok: " .. rivals.version)' 
