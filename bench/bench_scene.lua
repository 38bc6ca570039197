--- bench/bench_scene.lua - how fast scenes run: the cost of one decision
-- (opponent choice plus strategy) per character on the paper's grid, and a
-- 1,000-character team chase (500 JOY vs 500 SLOW) against real time on one
-- core.  Prints figures; checks nothing.
--
--   lua5.4 bench/bench_scene.lua [--seconds S] [--n N]

local here = debug.getinfo(1, "S").source:match("^@(.*)/[^/]*$") or "."
if not pcall(require, "rivals") then dofile(here .. "/../scripts/bootstrap.lua") end -- this checkout's rivals
local rivals = require("rivals")
local C = dofile(here .. "/../scripts/games/common.lua")
local fmt = string.format

local seconds, n = 60, 500
local i = 1
while arg and i <= #arg do
   if arg[i] == "--seconds" then seconds = tonumber(arg[i + 1]); i = i + 1
   elseif arg[i] == "--n" then n = math.tointeger(tonumber(arg[i + 1])); i = i + 1
   else error("unknown option " .. arg[i] .. " (use --seconds S, --n N)", 0) end
   i = i + 1
end

local JOY, SLOW = C.set("JOY", { quiet = true }), C.set("SLOW", { quiet = true })
local model = C.game("chase", JOY, SLOW):train{ tolerance = 1e-6 }
print(fmt("chase JOY vs SLOW, paper grid %dx%dx%d, trained", C.GRID.nx, C.GRID.ny, C.GRID.ntheta))

local function crowd(nA, nB, side, seed)
   local rng = rivals.rng(seed)
   local t = {}
   for k = 1, nA + nB do
      t[k] = { team = k <= nA and "A" or "B", set = k <= nA and "JOY" or "SLOW",
               x = side * (rng:uniform() - 0.5), y = side * (rng:uniform() - 0.5),
               phi = 2 * math.pi * rng:uniform() - math.pi }
   end
   return t
end

local function clock() return os.clock() end

-- 1. decision cost: many characters, no capture, no frames: the scene's own
-- timer around the decision rounds (opponent search, V of every candidate,
-- one matrix game per pair, sampling)
for _, case in ipairs({ { 1, 1, 10 }, { 10, 10, 30 }, { n, n, 100 } }) do
   local sc = rivals.scene{ model = model, seed = 1, fps = 0, radius = 10, characters = crowd(case[1], case[2], case[3], 7) }
   sc:run(20)
   local st = sc:stats()
   print(fmt("decision cost, %d vs %d in %d m x %d m: %.2f us per character per decision (%d decisions, %d solves)",
             case[1], case[2], case[3], case[3], 1e6 * st.decision_seconds / st.decisions, st.decisions, st.solves))
end

-- 2. a 500 vs 500 team chase with capture, against real time
for _, fps in ipairs({ 0, 30 }) do
   local sc = rivals.scene{ model = model, seed = 1, fps = fps, radius = 10, capture_radius = 0.5,
                            characters = crowd(n, n, 100, 11) }
   local t0 = clock()
   sc:run(seconds)
   local wall = clock() - t0
   local caught = 0
   for _, e in ipairs(sc:events()) do if e.type == "caught" then caught = caught + 1 end end
   local st = sc:stats()
   print(fmt("team chase %d vs %d, %g s simulated (frames at %d fps): %.3f s of CPU, %.1fx faster than real time; %d caught; decisions %.3f s, simulation %.3f s",
             n, n, sc:time(), fps, wall, sc:time() / wall, caught, st.decision_seconds, st.sim_seconds))
end
