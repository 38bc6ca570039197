--- MARCH: a marching walk at about 1.2 m/s.
--
-- Source: CMU trial 138_08 "Marching", file cmu_138_08_marching.bvh of the
-- mocap folder (RIVALS_MOCAP, default ../shared/mocap; see docs/mocap.md).
-- The march starts in the first frame; the straight segment is its
-- best-looping gait cycle (about 1.1 s, resampled to the game's 1 s).
-- Marchers turn stiffly: the variants turn -40, -20, 0, +20 and +40 degrees.
-- (One leg joint's Euler angles flip in the source; rotations are handled as
-- matrices and quaternions, so the flip does no harm.)  Without the mocap
-- folder: a procedural march with the measured speed (and a note).

local here = debug.getinfo(1, "S").source:match("^@(.*)/[^/]*$") or "."
if not pcall(require, "rivals") then dofile(here .. "/../../bootstrap.lua") end -- this checkout's rivals
local rivals = require("rivals")
local clip = require("rivals.clip")

local opts = select("#", ...) > 0 and type((...)) == "table" and (...) or {}
local deg = math.rad
local duration = opts.duration or 1

local base, info = clip.base_segment{
   capture = "cmu_138_08_marching.bvh",
   search = { min_speed = 0.8, tolerance = 0.15 },
   duration = duration,
   procedural = { style = "march", speed = 1.15, step_rate = 2 }, -- measured from 138_08
   mocap = opts.mocap,
   quiet = opts.quiet,
}

local set = rivals.actionset{
   name = "MARCH",
   duration = duration,
   { name = "right40", clip = base, turn = deg(-40), duration = duration },
   { name = "right20", clip = base, turn = deg(-20), duration = duration },
   { name = "straight", clip = base, turn = 0, duration = duration },
   { name = "left20", clip = base, turn = deg(20), duration = duration },
   { name = "left40", clip = base, turn = deg(40), duration = duration },
}
set.source, set.procedural = info.source, info.procedural
return set
