--- scripts/games/spring.lua - the paper's spring game: A tries to break away
-- from distance d, B keeps it (DESIGN §1, Rewards: SPRING).
--
--   lua5.4 scripts/games/spring.lua [--out DIR] [--seed N] [--quick]
--
-- Trains spring MARCH (breaker) vs JOY (keeper) with d = 3 m on the paper's
-- grid (or loads it from DIR/cache) and writes into DIR (default out/spring):
-- a 1-on-1 scene and a 1-breaker-vs-4-keepers scene (JSON, SVG, BVH when the
-- sets come from clips), value slices, and the keepers' distance error.

local here = debug.getinfo(1, "S").source:match("^@(.*)/[^/]*$") or "."
if not pcall(require, "rivals") then dofile(here .. "/../bootstrap.lua") end -- this checkout's rivals
local rivals = require("rivals")
local C = dofile(here .. "/common.lua")
local fmt = string.format

local opts = C.args(arg, { out = "out/spring" })
local out = C.mkdir(opts.out)
local grid = opts.quick and { radius = 20, nx = 20, ny = 20, ntheta = 18 } or C.GRID
local d = 3

local MARCH, msrc = C.set("MARCH", opts)
local JOY, jsrc = C.set("JOY", opts)
print(fmt("MARCH: %s\nJOY: %s", msrc, jsrc))
local model, how = C.model("spring", MARCH, JOY, { grid = grid, d = d, cache = opts.cache, no_cache = opts.no_cache })
print(fmt("spring MARCH vs JOY (d = %g m) on %dx%dx%d: %s", d, grid.nx, grid.ny, grid.ntheta, how))
local seed = opts.seed or 1

-- The keepers' mean | |p| - d | over the recorded frames, per second.
local function keeping_error(sc)
   local fr = { sc:frames(1) }
   local n, fps = sc:count(), 30
   local A = sc:frames(1)
   local sum, cnt = {}, {}
   for i = 2, n do
      local B = sc:frames(i)
      for k = 1, #A do
         local sec = (k - 1) // fps
         local e = math.abs(math.sqrt((B[k][1] - A[k][1]) ^ 2 + (B[k][2] - A[k][2]) ^ 2) - d)
         sum[sec] = (sum[sec] or 0) + e
         cnt[sec] = (cnt[sec] or 0) + 1
      end
   end
   local t = {}
   for sec = 0, #A // fps - 1 do t[#t + 1] = sum[sec] / cnt[sec] end
   return t, fr
end

local duel = rivals.scene{
   name = "spring 1 on 1", model = model, seed = seed,
   characters = {
      { team = "A", set = "MARCH", x = 0, y = 0, phi = 0, name = "breaker" },
      { team = "B", set = "JOY", x = -2, y = 2, phi = 0.3, name = "keeper" },
   },
}
duel:run(30)
C.write_scene(duel, out, "spring_1v1", fmt("spring (d = %g m): MARCH breaks (red), JOY keeps (blue)", d))

local chars = { { team = "A", set = "MARCH", x = 0, y = 0, phi = 0, name = "breaker" } }
for i, s in ipairs({ { 3, 0, 0 }, { 0, 3, 1.5 }, { -3, 0, 3.1 }, { 0, -3, -1.5 } }) do
   chars[#chars + 1] = { team = "B", set = "JOY", x = s[1], y = s[2], phi = s[3], name = "keeper" .. i }
end
local team = rivals.scene{ name = "spring 1 vs 4", model = model, seed = seed, characters = chars }
team:run(30)
C.write_scene(team, out, "spring_1v4", fmt("spring (d = %g m): one MARCH breaker, four JOY keepers", d))
local err = keeping_error(team)
local line = {}
for s = 1, #err, 5 do line[#line + 1] = fmt("%ds: %.2f m", s - 1, err[s]) end
print("1 vs 4 keepers' mean distance error: " .. table.concat(line, ", "))

local svg = require("rivals.svg")
local base = out .. "/value_theta0"
assert(svg.value_slice(model, base .. ".svg", { theta = 0 }))
assert(svg.value_png(model, base .. ".png", { theta = 0 }))
print("  wrote " .. base .. ".svg, " .. base .. ".png")
