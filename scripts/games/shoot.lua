--- scripts/games/shoot.lua - the paper's shoot game: A is rewarded for
-- aiming at B while B faces away (DESIGN §1, Rewards: SHOOT); in the scene
-- every character fires along its facing.
--
--   lua5.4 scripts/games/shoot.lua [--out DIR] [--seed N] [--quick]
--
-- Trains shoot MARCH vs MARCH on the paper's grid (or loads it from
-- DIR/cache) and writes into DIR (default out/shoot): a duel and a 3-vs-3
-- fight (JSON, SVG with bullets and hits, BVH when the sets come from clips)
-- and value slices.  Bullets: 8 m/s, 12 m range, hit radius 0.3 m, one shot
-- per character every 1.5 s; the scene ends when one team is down.

local here = debug.getinfo(1, "S").source:match("^@(.*)/[^/]*$") or "."
if not pcall(require, "rivals") then dofile(here .. "/../bootstrap.lua") end -- this checkout's rivals
local rivals = require("rivals")
local C = dofile(here .. "/common.lua")
local fmt = string.format

local opts = C.args(arg, { out = "out/shoot" })
local out = C.mkdir(opts.out)
local grid = opts.quick and { radius = 20, nx = 20, ny = 20, ntheta = 18 } or C.GRID

local MARCH, src = C.set("MARCH", opts)
print("MARCH: " .. src)
local model, how = C.model("shoot", MARCH, MARCH, { grid = grid, cache = opts.cache, no_cache = opts.no_cache })
print(fmt("shoot MARCH vs MARCH on %dx%dx%d: %s", grid.nx, grid.ny, grid.ntheta, how))
local seed = opts.seed or 1
C.SHOOTING = { fire_interval = 1.5, bullet_speed = 8, bullet_range = 12, hit_radius = 0.3 }

local function scene(name, chars)
   local def = { name = name, model = model, seed = seed, characters = chars }
   for k, v in pairs(C.SHOOTING) do def[k] = v end
   return rivals.scene(def)
end

local function report(sc, label)
   local fired, hits = 0, 0
   for _, e in ipairs(sc:events()) do
      if e.type == "fired" then fired = fired + 1 elseif e.type == "hit" then
         hits = hits + 1
         print(fmt("  %s: %s hit %s at %.2f s", label, sc:character(e.other).name, sc:character(e.who).name, e.time))
      end
   end
   print(fmt("%s: %d shots, %d hits; %s after %.1f s", label, fired, hits,
             sc:winner() and ("team " .. sc:winner() .. " wins") or "no winner", sc:time()))
end

local duel = scene("shoot duel", {
   { team = "A", set = "MARCH", x = 0, y = 0, phi = 0.5, name = "red" },
   { team = "B", set = "MARCH", x = 9, y = 3, phi = 2.0, name = "blue" },
})
duel:run(40)
report(duel, "duel")
C.write_scene(duel, out, "shoot_duel", "shoot: a duel, MARCH (red) vs MARCH (blue)")

local chars = {}
for i = 1, 3 do
   chars[#chars + 1] = { team = "A", set = "MARCH", x = -6, y = (i - 2) * 4, phi = 0, name = "red" .. i }
   chars[#chars + 1] = { team = "B", set = "MARCH", x = 6, y = (i - 2) * 4 + 1, phi = math.pi, name = "blue" .. i }
end
local fight = scene("shoot 3 vs 3", chars)
fight:run(60)
report(fight, "3 vs 3")
C.write_scene(fight, out, "shoot_3v3", "shoot: three against three")

local svg = require("rivals.svg")
local base = out .. "/value_theta180"
assert(svg.value_slice(model, base .. ".svg", { theta = math.pi }))
assert(svg.value_png(model, base .. ".png", { theta = math.pi }))
print("  wrote " .. base .. ".svg, " .. base .. ".png")
