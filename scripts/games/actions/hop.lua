--- HOP: two-footed forward hops, about 0.85 m per hop, one hop per segment.
--
-- Source: CMU trial 01_01 "forward jumps, turn around", file
-- cmu_01_01_forward_jumps_turn_around.bvh of the mocap folder (RIVALS_MOCAP,
-- default ../shared/mocap; see docs/mocap.md).  Its synthetic T-pose in frame
-- 1 is skipped.  The straight segment is the best-looping window of a
-- straight forward jump in the first run of jumps (frames 300..900; later the
-- subject turns around), about 1.1 s, resampled to the game's 1 s.  The
-- subject turns about 95 degrees in one jump when turning around, so the
-- variants turn -90, -45, 0, +45 and +90 degrees.  (83_46 "medium hop forward"
-- is a single hop from standing and loops worse.)  Without the mocap folder:
-- procedural hops with the measured length (and a note).

local here = debug.getinfo(1, "S").source:match("^@(.*)/[^/]*$") or "."
if not pcall(require, "rivals") then dofile(here .. "/../../bootstrap.lua") end -- this checkout's rivals
local rivals = require("rivals")
local clip = require("rivals.clip")

local opts = select("#", ...) > 0 and type((...)) == "table" and (...) or {}
local deg = math.rad
local duration = opts.duration or 1

local base, info = clip.base_segment{
   capture = "cmu_01_01_forward_jumps_turn_around.bvh",
   search = { first = 300, last = 900, min_speed = 0.5, tolerance = 0.15 },
   duration = duration,
   procedural = { style = "hop", speed = 0.85, step_rate = 1 }, -- measured from 01_01
   mocap = opts.mocap,
   quiet = opts.quiet,
}

local set = rivals.actionset{
   name = "HOP",
   duration = duration,
   { name = "right90", clip = base, turn = deg(-90), duration = duration },
   { name = "right45", clip = base, turn = deg(-45), duration = duration },
   { name = "straight", clip = base, turn = 0, duration = duration },
   { name = "left45", clip = base, turn = deg(45), duration = duration },
   { name = "left90", clip = base, turn = deg(90), duration = duration },
}
set.source, set.procedural = info.source, info.procedural
return set
