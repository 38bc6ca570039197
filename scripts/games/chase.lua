--- scripts/games/chase.lua - the paper's chase game: JOY chases SLOW.
--
--   lua5.4 scripts/games/chase.lua [--out DIR] [--seed N] [--quick]
--
-- Trains chase JOY vs SLOW on the paper's grid (radius 20 m, 40 x 40 x 36,
-- discount 0.9) or loads it from DIR/cache, then writes into DIR (default
-- out/chase): a 1-on-1 scene and a 1-vs-4 team scene, each as JSON, an SVG
-- plot and (when the action sets come from clips) one BVH per character, and
-- value-function slices at theta = 0 and 180 degrees (SVG and PNG).
-- --quick uses a coarse grid (for a fast look; not the paper's).

local here = debug.getinfo(1, "S").source:match("^@(.*)/[^/]*$") or "."
if not pcall(require, "rivals") then dofile(here .. "/../bootstrap.lua") end -- this checkout's rivals
local rivals = require("rivals")
local C = dofile(here .. "/common.lua")
local fmt = string.format

local opts = C.args(arg, { out = "out/chase" })
local out = C.mkdir(opts.out)
local grid = opts.quick and { radius = 20, nx = 20, ny = 20, ntheta = 18 } or C.GRID

local JOY, joy_src = C.set("JOY", opts)
local SLOW, slow_src = C.set("SLOW", opts)
print(fmt("JOY: %s\nSLOW: %s", joy_src, slow_src))
local model, how = C.model("chase", JOY, SLOW, { grid = grid, cache = opts.cache, no_cache = opts.no_cache })
print(fmt("chase JOY vs SLOW on %dx%dx%d: %s", grid.nx, grid.ny, grid.ntheta, how))

-- the learned strategies: a few fixed states, then states where both mix
print("values and optimal mixed strategies (A = JOY chases, B = SLOW flees):")
C.print_strategies(model, { { 5, 0, 0 }, { 0, 5, math.pi }, { -4, 2, math.pi / 2 }, { 12, -9, 1 } })
local mixed = C.mixed_states(model, 3, 0.9)
print(fmt("states where both players mix (no action above 0.9): %d shown", #mixed))
C.print_strategies(model, mixed)

local seed = opts.seed or 1
local capture = 0.5

-- 1 on 1: the evader starts 8 m away, to the chaser's left-front
local duel = rivals.scene{
   name = "chase 1 on 1", model = model, seed = seed, capture_radius = capture,
   characters = {
      { team = "A", set = "JOY", x = 0, y = 0, phi = 0, name = "joy" },
      { team = "B", set = "SLOW", x = 6, y = 5.3, phi = 0.8, name = "slow" },
   },
}
duel:run(30)
local ev = duel:events()
print(fmt("1 on 1: %s at %.2f s", ev[1] and "caught" or "not caught", ev[1] and ev[1].time or duel:time()))
C.write_scene(duel, out, "chase_1v1", "chase: JOY (red) chases SLOW (blue)")

-- 1 vs 4: one JOY chaser, four SLOW evaders around it
local starts = { { 7, 4, 2.0 }, { -6, 6, 1.0 }, { -3, -8, -2.5 }, { 9, -5, -0.5 } }
local chars = { { team = "A", set = "JOY", x = 0, y = 0, phi = 0, name = "joy" } }
for i, s in ipairs(starts) do
   chars[#chars + 1] = { team = "B", set = "SLOW", x = s[1], y = s[2], phi = s[3], name = "slow" .. i }
end
local team = rivals.scene{ name = "chase 1 vs 4", model = model, seed = seed, capture_radius = capture,
                          radius = 10, characters = chars }
team:run(90)
for _, e in ipairs(team:events()) do
   if e.type == "caught" then print(fmt("1 vs 4: %s caught at %.2f s", team:character(e.who).name, e.time)) end
end
print(fmt("1 vs 4: %s after %.1f s; the chaser switched target %d times",
          team:over() and "all caught" or "not all caught", team:time(), team:character(1).switches))
C.write_scene(team, out, "chase_1v4", "chase: one JOY (red) against four SLOW (blue)")

-- value slices (paper figure 2 style)
local svg = require("rivals.svg")
for _, deg in ipairs({ 0, 180 }) do
   local base = fmt("%s/value_theta%d", out, deg)
   assert(svg.value_slice(model, base .. ".svg", { theta = math.rad(deg) }))
   assert(svg.value_png(model, base .. ".png", { theta = math.rad(deg) }))
   print("  wrote " .. base .. ".svg, " .. base .. ".png")
end
