--- SLOW: a slow walk at about 0.5 m/s.
--
-- Source: CMU trial 91_10 (slow walk, straight), file cmu_91_10_slow_walk.bvh
-- of the mocap folder (RIVALS_MOCAP, default ../shared/mocap; see
-- docs/mocap.md).  This walker's full gait cycle lasts about 2.2 s, twice the
-- game's 1 s segments, and retiming is limited to +-20 %: so the straight
-- segment is one step (the best-matching window of about 1.1 s, resampled to
-- 1 s).  A step ends on the mirror image of its first pose; the window is
-- taken where the legs pass each other, so the loop error stays a few cm and
-- the 0.2 s seam blend of the animation hides it.  A step also carries the
-- pelvis from one foot to the other, so the path is the walk's smoothed line
-- (smooth_path), not the swaying root: "straight" goes straight, and the root
-- sways about it.  Slow walkers turn on the
-- spot easily: the variants turn -90, -45, 0, +45 and +90 degrees.  Without
-- the mocap folder: a procedural walk with the measured speed (and a note).

local here = debug.getinfo(1, "S").source:match("^@(.*)/[^/]*$") or "."
if not pcall(require, "rivals") then dofile(here .. "/../../bootstrap.lua") end -- this checkout's rivals
local rivals = require("rivals")
local clip = require("rivals.clip")

local opts = select("#", ...) > 0 and type((...)) == "table" and (...) or {}
local deg = math.rad
local duration = opts.duration or 1

local base, info = clip.base_segment{
   capture = "cmu_91_10_slow_walk.bvh",
   load = { smooth_path = true }, -- a step's root shifts sideways: follow the walk's line
   search = { first = 140, last = 500, min_speed = 0.3, tolerance = 0.15 }, -- away from the ends
   duration = duration,
   procedural = { style = "walk", speed = 0.5, step_rate = 2 }, -- measured from 91_10
   mocap = opts.mocap,
   quiet = opts.quiet,
}

local set = rivals.actionset{
   name = "SLOW",
   duration = duration,
   { name = "right90", clip = base, turn = deg(-90), duration = duration },
   { name = "right45", clip = base, turn = deg(-45), duration = duration },
   { name = "straight", clip = base, turn = 0, duration = duration },
   { name = "left45", clip = base, turn = deg(45), duration = duration },
   { name = "left90", clip = base, turn = deg(90), duration = duration },
}
set.source, set.procedural = info.source, info.procedural
return set
