--- scripts/bootstrap.lua - lets a script of this checkout find rivals when it
-- is not installed: adds the checkout's lua/ and build/ (or $RIVALS_BUILD)
-- to package.path and package.cpath.  Scripts run it with
--   dofile(here .. "/<relative path>/scripts/bootstrap.lua")
-- and an installed rivals (luarocks) is used as it is.
if pcall(require, "rivals") then return end
local root = (debug.getinfo(1, "S").source:match("^@(.*)/[^/]*$") or ".") .. "/.."
package.path = root .. "/lua/?.lua;" .. root .. "/lua/?/init.lua;" .. package.path
package.cpath = (os.getenv("RIVALS_BUILD") or (root .. "/build")) .. "/?.so;" .. package.cpath
