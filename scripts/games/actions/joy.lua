--- JOY: a happy, bouncy walk at about 1.6 m/s, the paper's fastest set.
--
-- Source: CMU trial 142_08 "Happy" (stylized walks), file
-- cmu_142_08_happy_walk.bvh of the mocap folder (RIVALS_MOCAP, default
-- ../shared/mocap next to the repository; see docs/mocap.md for where the
-- CMU captures come from).  The subject stands for about 2 s, then walks: the
-- straight segment is the best-looping gait cycle of the walk (about 1.1 s,
-- resampled to the game's 1 s), and the five actions are path-edited
-- variants of it turning -60, -30, 0, +30 and +60 degrees (a walk at this speed
-- turns about 65 degrees per second in the shared turning captures 69_26 and
-- 16_20).  Without the mocap folder the set falls back to a procedural walk
-- with the measured speed and says so on stderr (set.source tells too).
--
-- Use: local JOY = dofile("scripts/games/actions/joy.lua")
--      or loadfile(...)({ mocap = "/path/to/mocap", duration = 1 })

local here = debug.getinfo(1, "S").source:match("^@(.*)/[^/]*$") or "."
if not pcall(require, "rivals") then dofile(here .. "/../../bootstrap.lua") end -- this checkout's rivals
local rivals = require("rivals")
local clip = require("rivals.clip")

local opts = select("#", ...) > 0 and type((...)) == "table" and (...) or {}
local deg = math.rad
local duration = opts.duration or 1

local base, info = clip.base_segment{
   capture = "cmu_142_08_happy_walk.bvh",
   search = { first = 250, min_speed = 1.0, tolerance = 0.15 }, -- the walk, not the standing
   duration = duration,
   procedural = { style = "walk", speed = 1.65, step_rate = 2 }, -- measured from 142_08
   mocap = opts.mocap,
   quiet = opts.quiet,
}

local set = rivals.actionset{
   name = "JOY",
   duration = duration,
   { name = "right60", clip = base, turn = deg(-60), duration = duration },
   { name = "right30", clip = base, turn = deg(-30), duration = duration },
   { name = "straight", clip = base, turn = 0, duration = duration },
   { name = "left30", clip = base, turn = deg(30), duration = duration },
   { name = "left60", clip = base, turn = deg(60), duration = duration },
}
set.source, set.procedural = info.source, info.procedural
return set
