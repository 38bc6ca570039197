-- rivals.clip from Lua: loading (and failing to), clip fields, cutting,
-- turning, loop windows, procedural clips, action tables that name clips
-- (every form and every error), retiming for a game, animation out, and the
-- four action-set scripts with and without the captures.  Specs that need the
-- real clips print a SKIP line and stay pending when RIVALS_MOCAP is missing.

local rivals = require("rivals")
local clip = require("rivals.clip")

local abs, rad, deg = math.abs, math.rad, math.deg
local root = os.getenv("RIVALS_ROOT")
   or (debug.getinfo(1, "S").source:match("^@(.*)/tests/spec/[^/]*$") or ".")
local mocap = os.getenv("RIVALS_MOCAP")
local function have(name)
   if not mocap or mocap == "" then return false end
   local f = io.open(mocap .. "/" .. name)
   if f then f:close() return true end
   return false
end
local function skip(what)
   print("SKIP clip_spec: " .. what .. ": RIVALS_MOCAP is empty or missing")
   pending(what .. " (no captures)")
end

local function tmpname()
   local p = os.tmpname()
   os.remove(p)
   return p .. ".bvh"
end

local SMALL = [[
HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
  End Site
  {
    OFFSET 0 1 0
  }
}
MOTION
Frames: 3
Frame Time: 0.5
0 0 0 0 0 0
0 0 10 0 0 0
0 0 20 0 90 0
]]

describe("rivals.clip.load", function()
   it("returns nil, message, class for a missing file", function()
      local c, msg, class = clip.load("/nonexistent/x.bvh")
      assert.is_nil(c)
      assert.matches("/nonexistent/x.bvh: cannot open", msg, 1, true)
      assert.equal("IOError", class)
   end)

   it("returns nil, message with file and line for malformed text", function()
      local c, msg, class = clip.parse(SMALL:gsub("0 0 10 0 0 0", "0 0 10 0 0"), "bad.bvh")
      assert.is_nil(c)
      assert.matches("bad.bvh:15: frame 2 has 5 values, expected 6", msg, 1, true)
      assert.equal("BadFile", class)
      c, msg = clip.parse(SMALL:gsub("0 0 10 0 0 0", "0 0 ten 0 0 0"), "bad.bvh")
      assert.matches("expected a number, found 'ten'", msg, 1, true)
   end)

   it("raises on misuse", function()
      assert.has_error(function() clip.load(42) end, "rivals.clip.load: expected a file name (got number)")
      assert.has_error(function() clip.load("x.bvh", { up = "w" }) end)
      assert.has_error(function() clip.load("x.bvh", { up = "y", forward = "y" }) end)
      assert.has_error(function() clip.load("x.bvh", { scale = -1 }) end)
   end)

   it("gives frame count, frame rate, joint names and the root path", function()
      local c = assert(clip.parse(SMALL, "small", { smooth = 0, scale = 0.1 }))
      assert.equal(3, c.frame_count)
      assert.equal(2, c.frame_rate)
      assert.equal(1, c.duration)
      assert.same({ "Hips" }, c.joint_names)
      local path = c:root_path()
      assert.equal(3, #path)
      -- CMU axes: ground x = file z (forward), 0.1 m per unit
      assert.near(2, path[3].x, 1e-12)
      assert.near(rad(90), path[3].phi, 1e-12)
      local dx, dy, dth = clip.deltas(c)
      assert.near(2, dx, 1e-12)
      assert.near(0, dy, 1e-12)
      assert.near(rad(90), dth, 1e-12)
      -- Z up, facing -Y: the same numbers mean another motion
      local z = assert(clip.parse(SMALL, "small", { smooth = 0, scale = 0.1, up = "z", forward = "-y" }))
      assert.near(0, select(1, z:deltas()), 1e-12)
   end)

   it("reads a real capture, skipping its synthetic T-pose", function()
      if not have("cmu_02_01_walk.bvh") then return skip("real capture") end
      local c = assert(clip.load(mocap .. "/cmu_02_01_walk.bvh"))
      assert.equal(343, c.frame_count)
      assert.is_true(c.tpose_skipped)
      assert.equal(31, c.joint_count)
      assert.equal("Hips", c.joint_names[1])
      assert.near(120, c.frame_rate, 0.01)
      local dx = clip.deltas(c)
      assert.is_true(dx > 3) -- about 1.2 m/s for 2.85 s
   end)
end)

describe("clips", function()
   local walk = clip.procedural{ style = "walk", speed = 1.2, duration = 2 }

   it("cut frames from 1, inclusive", function()
      local s = clip.cut(walk, 11, 131)
      assert.equal(121, s.frame_count)
      assert.same(walk:frame(11), s:frame(1))
      assert.has_error(function() clip.cut(walk, 0, 10) end, "rivals.clip: cut: frame 0 is outside 1..241")
      assert.has_error(function() clip.cut(walk, 20, 10) end)
   end)

   it("turn to the requested heading", function()
      for _, t in ipairs({ -90, -30, 0, 45, 120 }) do
         local v = clip.turn(clip.cut(walk, 1, 121), rad(t))
         local _, _, dth = v:deltas()
         assert.near(t, deg(dth), 0.5)
      end
      assert.has_error(function() clip.turn(walk, 0 / 0) end)
      assert.has_error(function() clip.turn("walk", 1) end, "rivals.clip.turn: expected a clip (got string)")
   end)

   it("find loop windows, best first", function()
      local w = clip.cycles(walk, { duration = 1, max = 3 })
      assert.is_true(#w >= 2)
      assert.is_true(w[1].score <= w[2].score)
      assert.near(1, w[1].duration, 0.02)
      assert.is_true(w[1].error < 1e-3)
      assert.has_error(function() clip.cycles(walk, { duration = -1 }) end)
   end)

   it("save and read back the same data", function()
      local p = tmpname()
      assert.is_true(clip.save(walk, p))
      local back = assert(clip.load(p))
      assert.equal(walk.frame_count, back.frame_count)
      assert.same(walk:frame(100), back:frame(100))
      os.remove(p)
      local ok, msg = clip.save(walk, "/nonexistent/dir/x.bvh")
      assert.is_nil(ok)
      assert.matches("cannot", msg)
   end)

   it("close once, and are unusable afterwards", function()
      local c = clip.procedural{}
      c:close()
      c:close()
      assert.has_error(function() return c.frame_count end, "rivals.clip: the clip is closed")
      do
         local d <close> = clip.procedural{}
         assert.equal(121, d.frame_count)
      end
   end)

   it("procedural clips check their options", function()
      assert.has_error(function() clip.procedural{ style = "run" } end)
      assert.has_error(function() clip.procedural{ speed = -1 } end)
      local h = clip.procedural{ style = "hop", speed = 0.8, turn = rad(30) }
      assert.equal(31, h.joint_count)
      local _, _, dth = h:deltas()
      assert.near(30, deg(dth), 1e-9)
   end)
end)

describe("clips as actions", function()
   local base = clip.procedural{ style = "walk", speed = 1.5, duration = 1 }

   it("resolve a clip object with a turn", function()
      local r = clip.resolve_action({ name = "left", clip = base, turn = rad(30) }, "here")
      assert.near(30, deg(r.dtheta), 1e-9)
      assert.near(1, r.duration, 1e-9)
      assert.is_true(clip.is_clip(r.clip))
      assert.near(0, r.loop_error, 1e-6)
      assert.is_true(r.dx > 1.3 and r.dy > 0.3)
   end)

   it("resolve a file and a frame window, found in the mocap folder", function()
      if not have("cmu_142_08_happy_walk.bvh") then return skip("resolve a capture") end
      local r = clip.resolve_action({ name = "a", clip = { file = "cmu_142_08_happy_walk.bvh", first = 458, last = 591 } }, "w")
      assert.near(133 / 120, r.duration, 1e-3)
      assert.is_true(r.dx > 1.5 and r.loop_error < 0.05)
      local b = clip.resolve_action({ name = "b", clip = mocap .. "/cmu_142_08_happy_walk.bvh", first = 250,
                                      window = "best", duration = 1 }, "w")
      assert.near(1, b.duration, 1e-3)
      assert.is_true(b.first >= 250 and b.loop_error < 0.05)
   end)

   it("say what is wrong and where", function()
      local where = "rivals.actionset 'JOY' action 2 ('left')"
      assert.has_error(function() clip.resolve_action({ clip = base, dx = 1 }, where) end,
         where .. ": gives both a clip and field 'dx': the deltas come from the clip")
      assert.has_error(function() clip.resolve_action({ clip = 3 }, where) end,
         where .. ": field 'clip' must be a clip, a file name or { file =, first =, last = } (got number)")
      assert.has_error(function() clip.resolve_action({ clip = { first = 1 } }, where) end)
      assert.has_error(function() clip.resolve_action({ clip = "/nonexistent/a.bvh" }, where) end,
         where .. ": cannot find the capture '/nonexistent/a.bvh'")
      assert.has_error(function() clip.resolve_action({ clip = base, first = 0 }, where) end,
         where .. ": field 'first' = 0 is outside the clip's frames 1..121")
      assert.has_error(function() clip.resolve_action({ clip = base, first = 50, last = 50 }, where) end)
      assert.has_error(function() clip.resolve_action({ clip = base, turn = "left" }, where) end)
      assert.has_error(function() clip.resolve_action({ clip = base, duration = 2 }, where) end,
         where .. ": the clip lasts 1.000 s but the segments must last 2.000 s: more than 20 % apart, "
         .. "so it is not resampled (cut a window of about 2.000 s instead)")
      local p = tmpname()
      local f = io.open(p, "w"); f:write((SMALL:gsub("Frames: 3", "Frames: 4"))); f:close()
      local ok, msg = pcall(clip.resolve_action, { clip = p }, where)
      assert.is_false(ok)
      assert.truthy(msg:find(where .. ": " .. p .. ":17: expected 4 frames, found 3", 1, true))
      os.remove(p)
   end)

   it("retime within 20 % and refuse beyond", function()
      local r = clip.retime(base, 1.1, "g")
      assert.near(1.1, r.duration, 1e-9)
      assert.same({ select(1, base:deltas()) }, { select(1, r:deltas()) })
      assert.near(0.85, clip.retime(base, 0.85, "g").duration, 1e-9)
      assert.has_error(function() clip.retime(base, 0.5, "chase: JOY action 1") end,
         "chase: JOY action 1: the clip lasts 1.000 s but the segments must last 0.500 s: more than 20 % apart, "
         .. "so it is not resampled (cut a window of about 0.500 s instead)")
   end)

   it("give rivals.actionset its deltas", function()
      local set = rivals.actionset{ name = "T",
         { name = "right", clip = base, turn = rad(-30) },
         { name = "straight", clip = base, turn = 0 },
      }
      assert.near(-30, deg(set.actions[1].dtheta), 1e-9)
      assert.near(0, set.actions[2].dtheta, 1e-12)
      assert.near(1.5, set.actions[2].dx, 1e-9)
      assert.is_true(clip.is_clip(set.actions[1].clip))
   end)
end)

describe("animation out", function()
   local straight = clip.procedural{ style = "walk", speed = 1.2 }
   local left = clip.turn(straight, rad(45))

   it("writes one BVH whose segments start at the given poses", function()
      local segs, pose = {}, { x = 1, y = 2, phi = 0.5 }
      for i = 1, 5 do
         local c = (i % 2 == 0) and left or straight
         segs[i] = { clip = c, start = { x = pose.x, y = pose.y, phi = pose.phi } }
         local dx, dy, dth = c:deltas()
         local m = rivals.compose(pose, { dx = dx, dy = dy, dtheta = dth })
         pose = { x = m.x, y = m.y, phi = m.phi or m.theta }
      end
      local p = tmpname()
      local frames = assert(clip.write_animation(p, segs))
      assert.equal(5 * 120 + 1, frames)
      local back = assert(clip.load(p, { smooth = 0 }))
      assert.equal(frames, back.frame_count)
      local anim, starts = clip.animation(segs)
      for i, s in ipairs(segs) do
         local x, y, phi = back:root(starts[i])
         assert.near(s.start.x, x, 0.01)
         assert.near(s.start.y, y, 0.01)
         assert.near(0, math.atan(math.sin(phi - s.start.phi), math.cos(phi - s.start.phi)), rad(0.5))
         local gx, gy = anim:ground(starts[i])
         assert.near(s.start.x, gx, 1e-9)
         assert.near(s.start.y, gy, 1e-9)
      end
      os.remove(p)
   end)

   it("says what is wrong with the segments", function()
      assert.has_error(function() clip.write_animation("/tmp/x.bvh", {}) end,
         "rivals.clip.write_animation: needs at least one segment")
      assert.has_error(function() clip.write_animation("/tmp/x.bvh", { { clip = 1, start = {} } }) end,
         "rivals.clip.write_animation: segment 1: field 'clip' must be a clip")
      assert.has_error(function() clip.write_animation("/tmp/x.bvh", { { clip = straight } }) end)
      assert.has_error(function()
         clip.animation({ { clip = straight, start = { x = 0, y = 0, phi = 0 } } }, { blend = -1 })
      end)
      local ok, msg = clip.write_animation("/nonexistent/dir/a.bvh", { { clip = straight, start = { x = 0, y = 0, phi = 0 } } })
      assert.is_nil(ok)
      assert.matches("cannot", msg)
   end)
end)

describe("the paper's action sets", function()
   local turns = { hop = 90, joy = 60, slow = 90, march = 40 }
   local function build(name, opts)
      local chunk = assert(loadfile(root .. "/scripts/games/actions/" .. name .. ".lua"))
      return chunk(opts)
   end

   for name, range in pairs(turns) do
      it(name .. " without captures is procedural and says so", function()
         local set = build(name, { mocap = "/nonexistent", quiet = true })
         assert.equal(5, #set.actions)
         assert.is_true(set.procedural)
         assert.matches("procedural", set.source)
         assert.near(-range, deg(set.actions[1].dtheta), 1e-6)
         assert.near(range, deg(set.actions[5].dtheta), 1e-6)
         for _, a in ipairs(set.actions) do assert.near(1, a.duration, 1e-9) end
      end)

      it(name .. " from the captures", function()
         if not mocap or mocap == "" then return skip(name .. " from the captures") end
         local set = build(name, { quiet = true })
         assert.is_false(set.procedural)
         assert.matches("^cmu_", set.source)
         assert.equal(name:upper(), set.name)
         for i, a in ipairs(set.actions) do
            assert.near(1, a.duration, 1e-4)
            assert.near(-range + (i - 1) * range / 2, deg(a.dtheta), 0.5)
            assert.is_true(a.loop_error < 0.12)
            assert.is_true(a.dx > 0.2)
         end
      end)
   end

   it("are printed as a table by scripts/actions_table.lua", function()
      local f = assert(io.popen("lua5.4 " .. root .. "/scripts/actions_table.lua --mocap /nonexistent 2>&1"))
      local out = f:read("a")
      f:close()
      for _, n in ipairs({ "HOP", "JOY", "SLOW", "MARCH" }) do assert.matches(n, out, 1, true) end
      assert.matches("straight", out)
   end)
end)
