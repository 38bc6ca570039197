-- The animation BVH opened by Blender's own BVH importer (headless), when a
-- `blender` is on the PATH (Debian's package works; a SKIP line otherwise):
-- 31 bones, every frame, the clip frame rate, and the hips at each segment
-- start where the scene put the character.

local rivals = require("rivals")
local clip = require("rivals.clip")

local function has_blender()
   local f = io.popen("command -v blender 2>/dev/null")
   local out = f:read("a")
   f:close()
   return out:match("%S") ~= nil
end

-- Blender 3.4's importer opens files with mode "rU", which Python 3.11 refuses.
local SCRIPT = [[
import builtins, sys
_open = builtins.open
builtins.open = lambda f, mode="r", *a, **k: _open(f, mode.replace("U", ""), *a, **k)
import bpy
path, frames = sys.argv[-2], [int(x) for x in sys.argv[-1].split(",")]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_anim.bvh(filepath=path, axis_forward="-Z", axis_up="Y", global_scale=0.056444,
                        update_scene_fps=True, update_scene_duration=True)
ob = [o for o in bpy.data.objects if o.type == "ARMATURE"][0]
lo, hi = ob.animation_data.action.frame_range
print("RESULT bones %d frames %d fps %g" % (len(ob.data.bones), hi - lo + 1,
      bpy.context.scene.render.fps / bpy.context.scene.render.fps_base))
for f in frames:
    bpy.context.scene.frame_set(f)
    t = (ob.matrix_world @ ob.pose.bones["Hips"].matrix).translation
    print("RESULT frame %d %.6f %.6f" % (f, t.x, t.y))
]]

describe("animation BVH in Blender", function()
   it("imports with every bone and frame, segments where the scene put them", function()
      if not has_blender() then
         print("SKIP clip_blender_spec: no blender on the PATH")
         return pending("no blender")
      end
      local straight = clip.procedural{ style = "walk", speed = 1.3 }
      local left = clip.turn(straight, math.rad(40))
      local segs, pose = {}, { x = 0.5, y = -1, phi = 0.3 }
      for i = 1, 4 do
         local c = i % 2 == 0 and left or straight
         segs[i] = { clip = c, start = { x = pose.x, y = pose.y, phi = pose.phi } }
         local dx, dy, dth = c:deltas()
         local m = rivals.compose(pose, { dx = dx, dy = dy, dtheta = dth })
         pose = { x = m.x, y = m.y, phi = m.phi or m.theta }
      end
      local base = os.tmpname()
      local bvh, py = base .. ".bvh", base .. ".py"
      local frames = assert(clip.write_animation(bvh, segs))
      local _, starts = clip.animation(segs)
      local f = assert(io.open(py, "w"))
      f:write(SCRIPT)
      f:close()
      local p = io.popen(string.format("blender -b --factory-startup --python %s -- %s %s 2>&1", py, bvh,
                                       table.concat(starts, ",")))
      local out = p:read("a")
      p:close()
      os.remove(bvh); os.remove(py); os.remove(base)
      local bones, nframes, fps = out:match("RESULT bones (%d+) frames (%d+) fps ([%d%.]+)")
      assert.is_not_nil(bones, out)
      assert.equal(31, tonumber(bones))
      assert.equal(frames, tonumber(nframes))
      assert.near(120, tonumber(fps), 1e-6)
      local i = 0
      for fr, bx, by in out:gmatch("RESULT frame (%d+) (%S+) (%S+)") do
         i = i + 1
         -- the importer's axes: Blender x = our y (left), Blender y = -our x (forward)
         assert.near(segs[i].start.y, tonumber(bx), 0.01)
         assert.near(-segs[i].start.x, tonumber(by), 0.01)
      end
      assert.equal(#segs, i)
   end)
end)
