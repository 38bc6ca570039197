--- rivals.clip: motion clips (BVH), their root motion on the ground, loop
-- windows, turning variants, procedural clips, action deltas and animation
-- out.  Built on rivals.core (csrc/lua_clip.c); the math is in docs/mocap.md.
--
--   local clip = require("rivals.clip")
--   local take = assert(clip.load("cmu_02_01_walk.bvh"))   -- nil, message on failure
--   take.frame_count, take.frame_rate, take.duration, take.joint_names
--   take:root_path()          -- { {x=, y=, phi=}, ... } one ground pose per frame
--   local w = clip.cycles(take, { duration = 1 })[1]        -- best loop window
--   local seg = clip.cut(take, w.first, w.last)             -- frames from 1, inclusive
--   local left = clip.turn(seg, math.rad(30))               -- path-edited variant
--   local dx, dy, dtheta = clip.deltas(left)                -- metres, radians
--   clip.save(left, "left.bvh")
--   local walk = clip.procedural{ style = "walk", speed = 1.2, step_rate = 2, turn = 0 }
--
-- Ground frames follow DESIGN §1: +x forward, +y left, counter-clockwise.
-- load() options: up ("y"), forward (the T-pose's facing axis, "z"), scale
-- (metres per unit, 0.056444 for CMU), smooth (heading smoothing window in
-- seconds; default one gait cycle, 0 = the raw heading), smooth_path (smooth
-- the path's position too, for single-step segments), tpose (true, false or
-- "auto": skip a synthetic T-pose in frame 1; default "auto").
--
-- Animation out (the scene's BVH):
--
--   clip.write_animation(path, segments, opts) -> frames | nil, message
--   clip.animation(segments, opts) -> clip, starts   (the same, in memory)
--
-- segments = { { clip = <clip>, start = { x =, y =, phi = } }, ... } in time
-- order, one per decision of the character.  Each segment is placed so that
-- its first frame's ground pose equals start; the last frame of a segment and
-- the first of the next are the same instant (the earlier one is dropped), so
-- a character that plays segments of n frames each gets (n - 1) * #segments + 1
-- frames.  Seams are blended over opts.blend seconds (default 0.2): the root
-- stays on the placed path, the joint rotations ease from the previous
-- segment's last pose into the new one as quaternions.  The file plays at the
-- clips' frame rate (all segments need the same rate and skeleton) and is
-- written atomically.  starts[i] is the output frame (from 1) where segment i
-- begins; out:root_path() gives every frame's ground pose.

local core = require("rivals.core")
local C = core.clip

local M = {}
local fmt = string.format

local function fail(where, msg, ...) error(where .. ": " .. fmt(msg, ...), 0) end

local function is_clip(v) return C.is_clip(v) end
M.is_clip = is_clip

local function check_clip(v, where)
   if not is_clip(v) then
      fail(where, "expected a clip (got %s)", type(v) == "userdata" and "a closed clip or other userdata" or type(v))
   end
   return v
end

-- ------------------------------------------------------------ the folder

local function exists(path)
   local f = io.open(path, "r")
   if f then f:close() return true end
   return false
end

local function dirname(p) return p:match("^(.*)/[^/]*$") or "." end

--- The repository this file belongs to (when run from a checkout), or nil.
local function repo_root()
   local src = debug.getinfo(1, "S").source
   if src:sub(1, 1) ~= "@" then return nil end
   local root = dirname(dirname(dirname(src:sub(2)))) -- lua/rivals/clip.lua -> repo
   if exists(root .. "/csrc/rivals.h") then return root end
   return nil
end

--- The folder of captured clips: `dir` if given, else $RIVALS_MOCAP, else
-- ../shared/mocap next to the repository when it exists; nil if none.
function M.mocap_dir(dir)
   if dir ~= nil then
      if type(dir) ~= "string" or dir == "" then fail("rivals.clip.mocap_dir", "expected a folder name (got %s)", type(dir)) end
      return dir
   end
   local env = os.getenv("RIVALS_MOCAP")
   if env and env ~= "" then return env end
   local root = repo_root()
   if root and exists(root .. "/../shared/mocap") then return root .. "/../shared/mocap" end
   return nil
end

--- The path of a capture in the mocap folder, or nil if it is not there.
function M.capture(name, dir)
   local d = M.mocap_dir(dir)
   if not d then return nil end
   local p = d .. "/" .. name
   if exists(p) then return p end
   return nil
end

-- ------------------------------------------------------------ the basics

--- Reads a BVH file: clip, or nil, message, class on failure.
function M.load(path, opts)
   if type(path) ~= "string" then fail("rivals.clip.load", "expected a file name (got %s)", type(path)) end
   if opts ~= nil and type(opts) ~= "table" then fail("rivals.clip.load", "options must be a table (got %s)", type(opts)) end
   return C.load(path, opts)
end

--- Reads BVH text: clip, or nil, message, class.
function M.parse(text, name, opts)
   if type(text) ~= "string" then fail("rivals.clip.parse", "expected BVH text (got %s)", type(text)) end
   return C.parse(text, name, opts)
end

--- A procedural CMU-compatible clip: { style = "walk"|"hop"|"march",
-- speed = m/s, step_rate = steps (hops) per second, turn = radians over the
-- clip, duration = s (1), fps = 120, loop = true (whole gait cycles) }.
function M.procedural(opts) return C.procedural(opts) end

--- Loop windows of about opts.duration seconds (default 1), best first:
-- { { first =, last =, duration =, error =, score =, dx =, dy =, dtheta = }, ... }.
-- opts: duration, tolerance (0.2: lengths within +-20 %), min_speed (0.2 m/s,
-- to skip standing), window (0.05 s: frames around the ends compared too),
-- separation (0.25 s between starts), first, last (frames to search), max (10).
function M.cycles(c, opts)
   check_clip(c, "rivals.clip.cycles")
   return c:cycles(opts)
end

--- Frames first..last (from 1, inclusive) as a new clip.
function M.cut(c, first, last)
   check_clip(c, "rivals.clip.cut")
   return c:cut(first, last)
end

--- A path-edited variant whose total heading change is `radians`.
function M.turn(c, radians)
   check_clip(c, "rivals.clip.turn")
   if type(radians) ~= "number" or radians ~= radians or radians == math.huge or radians == -math.huge then
      fail("rivals.clip.turn", "the turn must be a finite number of radians (got %s)", tostring(radians))
   end
   return c:turn(radians)
end

--- The segment's displacement: dx, dy (metres), dtheta (radians).
function M.deltas(c)
   check_clip(c, "rivals.clip.deltas")
   return c:deltas()
end

--- Writes a clip as BVH (atomically): true, or nil, message.
-- opts.decimals: fixed decimals (default: exact values).
function M.save(c, path, opts)
   check_clip(c, "rivals.clip.save")
   if type(path) ~= "string" then fail("rivals.clip.save", "expected a file name (got %s)", type(path)) end
   return c:save(path, opts)
end

function M.animation(segments, opts) return C.animation(segments, opts) end
function M.write_animation(path, segments, opts) return C.write_animation(path, segments, opts) end

-- ------------------------------------------------ clips as game actions

local MAX_RETIME = 0.2

--- The clip played over `duration` seconds (all segments of a game share one
-- duration): resampled when within +-20 % of its own, else an error.
function M.retime(c, duration, where)
   where = where or "rivals.clip.retime"
   check_clip(c, where)
   if type(duration) ~= "number" or not (duration > 0) or duration == math.huge then
      fail(where, "the duration must be a number > 0 (got %s)", tostring(duration))
   end
   local d = c.duration
   if math.abs(d / duration - 1) > MAX_RETIME + 1e-9 then
      fail(where, "the clip lasts %.3f s but the segments must last %.3f s: more than 20 %% apart, "
           .. "so it is not resampled (cut a window of about %.3f s instead)", d, duration, duration)
   end
   return c:retime(duration)
end

local load_keys = { up = true, forward = true, scale = true, smooth = true, tpose = true, smooth_path = true }

local function resolve_file(file, mocap, where)
   if type(file) ~= "string" or file == "" then fail(where, "field 'file' must be a file name (got %s)", type(file)) end
   if exists(file) then return file end
   if not file:match("^/") then
      local d = M.mocap_dir(mocap)
      if d and exists(d .. "/" .. file) then return d .. "/" .. file end
      if not d then
         fail(where, "cannot find the capture '%s' (no mocap folder: set RIVALS_MOCAP or the field 'mocap')", file)
      end
      fail(where, "cannot find the capture '%s' (looked in . and %s)", file, d)
   end
   fail(where, "cannot find the capture '%s'", file)
end

local function frame_field(t, key, where, n)
   local v = t[key]
   if v == nil then return nil end
   if math.type(v) ~= "integer" and not (type(v) == "number" and v == math.floor(v)) then
      fail(where, "field '%s' must be a frame number (got %s)", key, tostring(v))
   end
   v = math.tointeger(v)
   if v < 1 or v > n then fail(where, "field '%s' = %d is outside the clip's frames 1..%d", key, v, n) end
   return v
end

--- Resolves an action table that names a clip (rivals.actionset calls this):
-- spec.clip is a clip, a file name (found as given or in the mocap folder),
-- or { file =, first =, last =, window =, mocap =, fps =, <load options> };
-- first / last / window / fps / mocap / duration may also sit in spec itself.
-- window = "best" picks the best loop window of about `duration` seconds
-- (default 1) inside first..last.  duration retimes the segment (+-20 %);
-- turn = radians makes the path-edited variant with that total turn.
-- Returns { dx =, dy =, dtheta =, duration =, clip =, loop_error = }.
function M.resolve_action(spec, where)
   where = where or "rivals.clip.resolve_action"
   if type(spec) ~= "table" then fail(where, "expected an action table (got %s)", type(spec)) end
   for _, k in ipairs({ "dx", "dy", "dtheta" }) do
      if spec[k] ~= nil then fail(where, "gives both a clip and field '%s': the deltas come from the clip", k) end
   end
   local src, t = spec.clip, {}
   if type(src) == "table" then
      t = src
      src = t.file
      if src == nil then fail(where, "field 'clip' is a table without 'file' (expected { file =, first =, last = })") end
   end
   local function get(k)
      if t[k] ~= nil then return t[k] end
      return spec[k]
   end
   local c
   if is_clip(src) then
      c = src
   elseif type(src) == "string" then
      local path = resolve_file(src, get("mocap"), where)
      local opts = {}
      for k in pairs(load_keys) do opts[k] = get(k) end
      local msg
      c, msg = C.load(path, opts)
      if not c then fail(where, "%s", msg) end
   elseif type(src) == "userdata" then
      fail(where, "field 'clip' is a closed clip")
   else
      fail(where, "field 'clip' must be a clip, a file name or { file =, first =, last = } (got %s)", type(src))
   end
   local n = c.frame_count
   local first, last = frame_field(t, "first", where, n) or frame_field(spec, "first", where, n),
                       frame_field(t, "last", where, n) or frame_field(spec, "last", where, n)
   local duration = get("duration")
   if duration ~= nil and (type(duration) ~= "number" or not (duration > 0) or duration == math.huge) then
      fail(where, "field 'duration' must be a number > 0 (got %s)", tostring(duration))
   end
   local window = get("window")
   if window ~= nil then
      if window == "best" then
         local w = c:cycles({ duration = duration or 1, first = first, last = last, max = 1 })[1]
         if not w then
            fail(where, "no loop window of about %g s in frames %d..%d of the clip", duration or 1, first or 1, last or n)
         end
         first, last = w.first, w.last
      elseif type(window) == "table" and #window == 2 then
         first = frame_field({ first = window[1] }, "first", where, n)
         last = frame_field({ last = window[2] }, "last", where, n)
      else
         fail(where, "field 'window' must be \"best\" or { first, last } (got %s)", type(window))
      end
   end
   first, last = first or 1, last or n
   if last <= first then fail(where, "the window %d..%d needs at least 2 frames", first, last) end
   if first ~= 1 or last ~= n then c = c:cut(first, last) end
   local fps = get("fps")
   if fps ~= nil then
      if type(fps) ~= "number" or not (fps > 0) or fps == math.huge then fail(where, "field 'fps' must be a number > 0 (got %s)", tostring(fps)) end
      if math.abs(fps - c.frame_rate) > 1e-6 * fps then c = c:resample(fps) end
   end
   if duration ~= nil and math.abs(duration - c.duration) > 1e-9 * duration then
      c = M.retime(c, duration, where)
   end
   local turn = spec.turn
   if turn ~= nil then
      if type(turn) ~= "number" or turn ~= turn or turn == math.huge or turn == -math.huge then
         fail(where, "field 'turn' must be a finite number of radians (got %s)", tostring(turn))
      end
      c = c:turn(turn)
   end
   local dx, dy, dtheta = c:deltas()
   return { dx = dx, dy = dy, dtheta = dtheta, duration = c.duration, clip = c,
            loop_error = c:loop_error(), first = first, last = last }
end

--- The straight segment an action set's turning variants are edited from:
-- the best loop window of a capture in the mocap folder, or, when the folder
-- or the file is missing, a procedural clip (and a note on stderr unless
-- def.quiet).  def = { capture = "cmu_....bvh", load = { <load options> },
-- window = { first, last }
-- (else the best loop window), search = { first =, last =, min_speed =,
-- tolerance = } (cycles() options), duration = 1, mocap = folder,
-- procedural = { style =, speed =, step_rate = } }.
-- Returns clip, info = { source =, procedural = bool, file =, first =, last =,
-- loop_error = }.
function M.base_segment(def)
   local where = "rivals.clip.base_segment"
   if type(def) ~= "table" then fail(where, "expected a table (got %s)", type(def)) end
   local duration = def.duration or 1
   local path = def.capture and M.capture(def.capture, def.mocap)
   if path then
      local take, msg = M.load(path, def.load)
      if not take then fail(where, "%s", msg) end
      local first, last
      if def.window then
         first, last = def.window[1], def.window[2]
      else
         local s = {}
         for k, v in pairs(def.search or {}) do s[k] = v end
         s.duration, s.max = duration, 1
         local w = take:cycles(s)[1]
         if not w then fail(where, "no loop window of about %g s in %s", duration, path) end
         first, last = w.first, w.last
      end
      local seg = take:cut(first, last)
      take:close()
      return seg, { source = fmt("%s frames %d..%d (%.3f s)", def.capture, first, last, seg.duration),
                    procedural = false,
                    file = path, first = first, last = last, loop_error = seg:loop_error() }
   end
   local p = {}
   for k, v in pairs(def.procedural or {}) do p[k] = v end
   p.duration = duration
   local seg = M.procedural(p)
   local dir = M.mocap_dir(def.mocap)
   local why = not def.capture and "no capture named"
               or not dir and "no mocap folder: set RIVALS_MOCAP"
               or not exists(dir) and fmt("no mocap folder %s", dir)
               or fmt("not in %s", dir)
   local source = fmt("procedural %s at %.2f m/s (%s: %s)", p.style or "walk", p.speed or 1.2,
                      def.capture or "-", why)
   if not def.quiet then io.stderr:write("rivals.clip: ", source, "\n") end
   return seg, { source = source, procedural = true, loop_error = seg:loop_error() }
end

return M
