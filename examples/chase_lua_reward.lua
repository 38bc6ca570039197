--- examples/chase_lua_reward.lua - the paper's chase game with its reward
-- written in Lua, trained to 1e-6, with the figures a designer looks at:
-- the reward compile, the sweeps, seconds per sweep and the training time.
--
--   /usr/bin/time -v lua5.4 examples/chase_lua_reward.lua [--glpk] [--vi]
--
-- JOY and SLOW come from scripts/games/actions (captured clips, or their
-- procedural stand-ins when the captures are not there).

local here = debug.getinfo(1, "S").source:match("^@(.*)/[^/]*$") or "."
if not pcall(require, "rivals") then dofile(here .. "/../scripts/bootstrap.lua") end -- this checkout's rivals
local rivals = require("rivals")

local opts = { tolerance = 1e-6, progress = true }
for _, a in ipairs(arg) do
   if a == "--glpk" then opts.solver = "glpk"
   elseif a == "--vi" then opts.scheme = "vi"
   else error("unknown option " .. a .. " (use --glpk, --vi)", 0) end
end

local actions = here .. "/../scripts/games/actions/"
local JOY = assert(loadfile(actions .. "joy.lua"))({ quiet = true })
local SLOW = assert(loadfile(actions .. "slow.lua"))({ quiet = true })

-- A's reward: how much closer A got to B (DESIGN §1, CHASE).  Keep it to
-- arithmetic on the fields: it runs once per (cell, a, b), 1.44 million times.
local sqrt = math.sqrt
local function chase(s, s2)
   return sqrt(s.x * s.x + s.y * s.y) - sqrt(s2.x * s2.x + s2.y * s2.y)
end

local game = rivals.game {
   name = "chase", a = JOY, b = SLOW, discount = 0.9, reward = chase,
   grid = { radius = 20, nx = 40, ny = 40, ntheta = 36 },
}
local model = game:train(opts)
local i = model:info()
print(("reward table: %d evaluations compiled in %.3f s (%.1f million per second)"):format(
   40 * 40 * 36 * 25, i.compile_seconds, 40 * 40 * 36 * 25 / i.compile_seconds / 1e6))
print(("training (%s solver, %s): %d sweeps (+%d evaluation sweeps), %.2f ms per sweep, %.3f s in all, residual %.1e, %s"):format(
   i.solver, i.scheme, i.sweeps, i.eval_sweeps, 1e3 * i.seconds_per_sweep, i.train_seconds, i.residual,
   i.converged and "converged" or "not converged"))
local v, pA, pB = model:strategy(0.5, 0.5, 0)
print(("V(0.5, 0.5, 0) = %.4f; JOY mixes %s; SLOW mixes %s"):format(v,
   table.concat((function() local t = {} for k, p in ipairs(pA) do t[k] = ("%.3f"):format(p) end return t end)(), " "),
   table.concat((function() local t = {} for k, p in ipairs(pB) do t[k] = ("%.3f"):format(p) end return t end)(), " ")))
