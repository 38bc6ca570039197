--- rivals.scene - characters compete in a scene driven by trained models
-- (DESIGN §1: runtime strategies, teams, shooting scenes).  The engine is the
-- C core's (csrc/scene.c); this module checks the definition, builds the core
-- scene and writes its outputs (JSON, SVG plots, BVH through rivals.clip).
--
--   local sc = rivals.scene{
--      seed = 1,                      -- the scene's generator (same seed, same scene)
--      model = m,                     -- or models = { m1, m2, ... }: each model governs
--                                     -- team-A members of its A set facing team-B
--                                     -- members of its B set (pairings by set name)
--      pairings = { { a = "JOY", b = "SLOW", model = m } },  -- the same, explicitly
--      characters = {
--         { team = "A", set = "JOY", x = 0, y = 0, phi = 0, name = "chaser" },
--         { team = "B", set = SLOW, x = 6, y = 2, phi = 1.2 },  -- set: a name or an actionset
--      },
--      radius = 10,           -- team rule: opponents within radius (m); default 10
--      capture_radius = 0.5,  -- chase: a team-A member this close catches a team-B one
--      fire_interval = 1,     -- shooting: every character fires along its facing (s)
--      bullet_speed = 10, bullet_range = 15, hit_radius = 0.4,
--      fps = 30,              -- recorded root frames per second (0: none); default:
--                             -- the clips' frame rate, or 30 for number-only actions
--      substep = 1/60,        -- longest simulation sub-step for hits and captures (s)
--      paths = true,          -- follow clip root paths where actions have clips
--      choose_opponent = function(me, candidates, scene) return id or nil end,
--                             -- or { A = fn, B = fn }: replaces the team rule
--   }
--
-- Team A is player A of its models (the maximizer: the chaser, the breaker,
-- the shooter of the shoot game), team B player B.  At every segment boundary
-- each character chooses its opponent (team A: the highest V among opponents
-- within radius, team B: the lowest; nobody in range: the nearest), solves the
-- pair's matrix game at the continuous pair state (in the team-A member's
-- frame) and samples its action from its own optimal strategy.
--
-- choose_opponent(me, candidates, scene): me = { id, team, set, x, y, phi },
-- candidates = { { id, value, distance, state = { x, y, theta } }, ... } best
-- first by the default rule (the opponents within radius, else the nearest).
-- Return the id of any active opponent, or nil for the default choice.
--
-- Methods: sc:step() (one segment boundary; true while the scene goes on),
-- sc:run(seconds), sc:time(), sc:over(), sc:winner(), sc:count(),
-- sc:character(i), sc:characters(), sc:decisions(i), sc:events(),
-- sc:bullets(), sc:frames(i), sc:stats(), sc:data(opts), sc:write_json(path),
-- sc:write_svg(path, opts), sc:write_bvh(dir, opts).  Indices are 1-based.
-- Writing returns true (or a list of paths) or nil and a message.
local M = {}

local fmt = string.format
local core = require("rivals.core")

local Scene = {}
Scene.__index = Scene

local function show(v)
   if type(v) == "string" then return fmt("%q", v) end
   return tostring(v)
end

local function fail(msg, ...) error("rivals.scene: " .. fmt(msg, ...), 0) end

local function is_finite(v) return type(v) == "number" and v == v and v > -math.huge and v < math.huge end

local function is_model(v)
   return type(v) == "userdata" and getmetatable(v) ~= nil and getmetatable(v).__name == "rivals.model"
end

local top_fields = { seed = true, model = true, models = true, pairings = true, characters = true,
                     radius = true, capture_radius = true, fire_interval = true, bullet_speed = true,
                     bullet_range = true, hit_radius = true, fps = true, substep = true, paths = true,
                     choose_opponent = true, name = true }
local char_fields = { team = true, set = true, x = true, y = true, phi = true, name = true }

local function number_field(def, key, lo, lo_open, allow_inf)
   local v = def[key]
   if v == nil then return nil end
   if type(v) ~= "number" or v ~= v or (not allow_inf and not is_finite(v)) then
      fail("field '%s' must be a %snumber (got %s)", key, allow_inf and "" or "finite ", show(v))
   end
   if lo and (v < lo or (lo_open and v == lo)) then
      fail("field '%s' must be %s %g (got %s)", key, lo_open and ">" or ">=", lo, show(v))
   end
   return v
end

-- The root path of a clip action: its ground track as local poses in the
-- first frame's frame (x forward, y left), uniform in time over the segment.
local function clip_path(act)
   local c = act and act.clip
   if not c then return nil end
   local ok, path = pcall(function() return c:root_path() end)
   if not ok or type(path) ~= "table" or #path < 2 then return nil end
   local p0 = path[1]
   local cs, sn = math.cos(p0.phi), math.sin(p0.phi)
   local out = {}
   for k, p in ipairs(path) do
      local dx, dy = p.x - p0.x, p.y - p0.y
      out[k] = { x = cs * dx + sn * dy, y = -sn * dx + cs * dy, theta = p.phi - p0.phi }
   end
   return out
end

-- The clip frame rate of a set's actions, if they carry clips.
local function clip_rate(aset)
   for _, act in ipairs(aset and aset.actions or {}) do
      local c = act.clip
      if c then
         local ok, r = pcall(function() return c.frame_rate end)
         if ok and type(r) == "number" and r > 0 then return r end
      end
   end
   return nil
end

--- Builds a scene from its definition (see the module header).
function M.new(def)
   if type(def) ~= "table" then fail("expected a table (got %s)", show(def)) end
   for k in pairs(def) do
      if not top_fields[k] then fail("unknown field '%s'", tostring(k)) end
   end
   local seed = def.seed
   if seed == nil then seed = 1 end
   if math.type(seed) ~= "integer" then
      if type(seed) == "number" and seed == math.floor(seed) and is_finite(seed) and math.abs(seed) < 2^63 then
         seed = math.tointeger(seed)
      else
         fail("field 'seed' must be an integer (got %s)", show(seed))
      end
   end
   local opts = {
      seed = seed,
      radius = number_field(def, "radius", 0, true, true),
      capture_radius = number_field(def, "capture_radius", 0),
      fire_interval = number_field(def, "fire_interval", 0),
      bullet_speed = number_field(def, "bullet_speed", 0, true),
      bullet_range = number_field(def, "bullet_range", 0, true),
      hit_radius = number_field(def, "hit_radius", 0, true),
      fps = number_field(def, "fps", 0),
      substep = number_field(def, "substep", 0, true),
   }
   if opts.fps and opts.fps > 1000 then fail("field 'fps' must be at most 1000 (got %s)", show(opts.fps)) end
   if opts.substep and (opts.substep < 1e-4 or opts.substep > 10) then
      fail("field 'substep' must be in [1e-4, 10] s (got %s)", show(opts.substep))
   end
   if def.paths ~= nil and type(def.paths) ~= "boolean" then
      fail("field 'paths' must be a boolean (got %s)", show(def.paths))
   end
   if def.name ~= nil and type(def.name) ~= "string" then
      fail("field 'name' must be a string (got %s)", show(def.name))
   end

   -- pairings: from model / models / pairings
   local pairings = {}
   if def.model ~= nil then
      if not is_model(def.model) then fail("field 'model' must be a trained model (got %s)", show(def.model)) end
      pairings[#pairings + 1] = { model = def.model, where = "model" }
   end
   if def.models ~= nil then
      if type(def.models) ~= "table" then fail("field 'models' must be a list of models (got %s)", show(def.models)) end
      for i, m in ipairs(def.models) do
         if not is_model(m) then fail("models[%d] must be a trained model (got %s)", i, show(m)) end
         pairings[#pairings + 1] = { model = m, where = fmt("models[%d]", i) }
      end
   end
   if def.pairings ~= nil then
      if type(def.pairings) ~= "table" then fail("field 'pairings' must be a list (got %s)", show(def.pairings)) end
      for i, p in ipairs(def.pairings) do
         local w = fmt("pairings[%d]", i)
         if type(p) ~= "table" then fail("%s must be a table (got %s)", w, show(p)) end
         if not is_model(p.model) then fail("%s.model must be a trained model (got %s)", w, show(p.model)) end
         for _, k in ipairs({ "a", "b" }) do
            if p[k] ~= nil and type(p[k]) ~= "string" then
               fail("%s.%s must be a set name (got %s)", w, k, show(p[k]))
            end
         end
         pairings[#pairings + 1] = { model = p.model, a = p.a, b = p.b, where = w }
      end
   end
   if #pairings == 0 then fail("needs a model (fields 'model', 'models' or 'pairings')") end

   -- frames come at the clip rate when the actions carry clips
   if opts.fps == nil then
      for _, p in ipairs(pairings) do
         if type(p.model.actionsets) == "function" then
            local sa, sb = p.model:actionsets()
            opts.fps = opts.fps or clip_rate(sa) or clip_rate(sb)
         end
      end
      if opts.fps and opts.fps > 1000 then opts.fps = nil end
   end
   local c = core.scene_new(opts)
   local self = setmetatable({ _c = c, _sets = {}, _set_index = {}, _names = {}, _models = {},
                               name = def.name or "scene", _opts = opts }, Scene)
   local use_paths = def.paths ~= false

   local function add_set(name, cs, aset)
      if self._set_index[name] then return self._set_index[name] end
      local k = c:add_set(name, cs.moves, cs.duration or 1)
      self._set_index[name] = k
      local entry = { name = name, duration = cs.duration or 1, actions = {} }
      for i, mv in ipairs(cs.moves) do
         local act = aset and aset.actions and aset.actions[i]
         entry.actions[i] = { name = mv.name or tostring(i), dx = mv.dx, dy = mv.dy, dtheta = mv.dtheta,
                              clip = act and act.clip }
         if use_paths then
            local path = clip_path(act)
            if path then c:set_path(k, i, path) end
         end
      end
      self._sets[k] = entry
      return k
   end

   for _, p in ipairs(pairings) do
      local d = p.model:def()
      local sa, sb
      if type(p.model.actionsets) == "function" then sa, sb = p.model:actionsets() end
      local na, nb = p.a or d.a.name, p.b or d.b.name
      local ia, ib = add_set(na, d.a, sa), add_set(nb, d.b, sb)
      local ok, err = pcall(c.add_model, c, ia, ib, p.model)
      if not ok then fail("%s (%s vs %s): %s", p.where, na, nb, tostring(err):gsub("^rivals%.scene: ", "")) end
      self._models[#self._models + 1] = p.model
   end

   -- characters
   if type(def.characters) ~= "table" or #def.characters == 0 then
      fail("field 'characters' must be a non-empty list (got %s)", show(def.characters))
   end
   local count = { A = 0, B = 0 }
   for i, ch in ipairs(def.characters) do
      local w = fmt("characters[%d]", i)
      if type(ch) ~= "table" then fail("%s must be a table (got %s)", w, show(ch)) end
      for k in pairs(ch) do
         if not char_fields[k] then fail("%s has an unknown field '%s'", w, tostring(k)) end
      end
      if ch.team ~= "A" and ch.team ~= "B" then fail('%s.team must be "A" or "B" (got %s)', w, show(ch.team)) end
      local setname = ch.set
      if type(setname) == "table" and type(setname.name) == "string" then setname = setname.name end
      if type(setname) ~= "string" then fail("%s.set must be a set name or an action set (got %s)", w, show(ch.set)) end
      local k = self._set_index[setname]
      if not k then
         local known = {}
         for n in pairs(self._set_index) do known[#known + 1] = n end
         table.sort(known)
         fail("%s.set '%s' is not a set of any model (known: %s)", w, setname, table.concat(known, ", "))
      end
      for _, f in ipairs({ "x", "y", "phi" }) do
         local v = ch[f]
         if v == nil and f == "phi" then v = 0 end
         if not is_finite(v) then fail("%s.%s must be a finite number (got %s)", w, f, show(ch[f])) end
      end
      if ch.name ~= nil and type(ch.name) ~= "string" then fail("%s.name must be a string (got %s)", w, show(ch.name)) end
      count[ch.team] = count[ch.team] + 1
      local id = c:add_character(ch.team, k, ch.x, ch.y, ch.phi or 0)
      self._names[id] = ch.name or fmt("%s%d", ch.team, count[ch.team])
   end
   if count.A == 0 or count.B == 0 then
      fail("both teams need at least one character (team A: %d, team B: %d)", count.A, count.B)
   end
   -- every pair of sets that can meet needs a model
   local seen = {}
   for i, ch in ipairs(def.characters) do
      for j, ch2 in ipairs(def.characters) do
         if ch.team == "A" and ch2.team == "B" then
            local a = self._sets[self._set_index[type(ch.set) == "table" and ch.set.name or ch.set]].name
            local b = self._sets[self._set_index[type(ch2.set) == "table" and ch2.set.name or ch2.set]].name
            local key = a .. "\0" .. b
            if not seen[key] then
               seen[key] = true
               local found = false
               for _, p in ipairs(pairings) do
                  local d = p.model:def()
                  if (p.a or d.a.name) == a and (p.b or d.b.name) == b then found = true end
               end
               if not found then
                  fail("characters[%d] (team A, set '%s') can face characters[%d] (team B, set '%s') but no model governs %s vs %s",
                       i, a, j, b, a, b)
               end
            end
         end
      end
   end

   -- the team rule's replacement
   local chooser = def.choose_opponent
   if chooser ~= nil then
      local fa, fb
      if type(chooser) == "function" then
         fa, fb = chooser, chooser
      elseif type(chooser) == "table" then
         for k in pairs(chooser) do
            if k ~= "A" and k ~= "B" then fail("choose_opponent has an unknown key %s (use A and B)", show(k)) end
         end
         fa, fb = chooser.A, chooser.B
         for k, f in pairs({ A = fa, B = fb }) do
            if type(f) ~= "function" then fail("choose_opponent.%s must be a function (got %s)", k, show(f)) end
         end
      else
         fail("field 'choose_opponent' must be a function or { A = fn, B = fn } (got %s)", show(chooser))
      end
      c:set_chooser(function(me, cands)
         local f = me.team == "A" and fa or fb
         if not f then return nil end
         me.name = self._names[me.id]
         return f(me, cands, self)
      end)
   end
   return self
end

--- Advances to the next segment boundary; true while the scene goes on.
function Scene:step() return self._c:step() end

--- Runs for seconds more (whole segments: stops at the first boundary at or
-- after that time, or when a team is down); true while the scene goes on.
function Scene:run(seconds)
   if not is_finite(seconds) or seconds < 0 then
      error(fmt("scene:run: seconds must be a finite number >= 0 (got %s)", show(seconds)), 2)
   end
   return self._c:run_until(self._c:time() + seconds)
end

function Scene:time() return self._c:time() end
function Scene:over() return self._c:over() end
function Scene:count() return self._c:count() end
function Scene:stats() return self._c:stats() end
function Scene:events() return self._c:events() end
function Scene:bullets() return self._c:bullets() end
function Scene:frames(i) return self._c:frames(i) end
function Scene:decisions(i) return self._c:decisions(i) end
function Scene:close() self._c:close() end
Scene.__close = Scene.close

--- Character i: { id, name, team, set, status ("active", "caught", "hit"),
-- stop_time, x, y, phi (now), start = { x, y, phi }, opponent, switches,
-- decisions }.
function Scene:character(i)
   local ch = self._c:character(i)
   ch.name = self._names[i]
   return ch
end

function Scene:characters()
   local t = {}
   for i = 1, self._c:count() do t[i] = self:character(i) end
   return t
end

--- The team still standing when the other is down ("A" or "B"), else nil.
function Scene:winner()
   local up = { A = 0, B = 0 }
   for i = 1, self._c:count() do
      local ch = self._c:character(i)
      if ch.status == "active" then up[ch.team] = up[ch.team] + 1 end
   end
   if up.A > 0 and up.B == 0 then return "A" end
   if up.B > 0 and up.A == 0 then return "B" end
   return nil
end

local function round(v, p)
   if not p then return v end
   local s = 10 ^ p
   return math.floor(v * s + 0.5) / s
end

--- Everything the scene did, as plain tables (what write_json writes):
-- { name, time, over, winner, fps, options, sets, characters = { { ...,
-- decisions, frames = { {x, y, phi}, ... } } }, bullets, events }.
-- opts.precision: decimals kept in frames (default all); opts.frames = false
-- leaves frames out.
function Scene:data(opts)
   opts = opts or {}
   local p = opts.precision
   local d = { name = self.name, time = self:time(), over = self:over(), winner = self:winner(),
               fps = self._opts.fps or 30, options = {}, sets = {}, characters = {},
               bullets = self:bullets(), events = self:events() }
   for k, v in pairs(self._opts) do d.options[k] = v end
   for k, s in ipairs(self._sets) do
      local acts = {}
      for i, a in ipairs(s.actions) do acts[i] = { name = a.name, dx = a.dx, dy = a.dy, dtheta = a.dtheta } end
      d.sets[k] = { name = s.name, duration = s.duration, actions = acts }
   end
   for i = 1, self:count() do
      local ch = self:character(i)
      ch.decisions = self:decisions(i)
      for _, dec in ipairs(ch.decisions) do
         dec.action_name = self._sets[self._set_index[ch.set]].actions[dec.action].name
      end
      if opts.frames ~= false then
         local fr = self:frames(i)
         if p then
            for _, f in ipairs(fr) do f[1], f[2], f[3] = round(f[1], p), round(f[2], p), round(f[3], p) end
         end
         ch.frames = fr
      end
      d.characters[i] = ch
   end
   return d
end

--- Writes the scene's data as JSON: true or nil, message.
function Scene:write_json(path, opts)
   local json = require("rivals.json")
   opts = opts or {}
   return json.write(path, self:data{ precision = opts.precision or 4, frames = opts.frames }, { indent = opts.indent })
end

--- Writes the top-down SVG plot (rivals.svg.scene): true or nil, message.
function Scene:write_svg(path, opts)
   return require("rivals.svg").scene(self:data{ precision = 3 }, path, opts)
end

--- Writes one BVH per character into dir through rivals.clip.write_animation
-- (every action must carry a clip): a list of paths, or nil and a message.
function Scene:write_bvh(dir, opts)
   local ok, clip = pcall(require, "rivals.clip")
   if not ok or type(clip) ~= "table" or type(clip.write_animation) ~= "function" then
      return nil, "BVH output needs rivals.clip.write_animation"
   end
   local paths = {}
   for i = 1, self:count() do
      local ch = self:character(i)
      local set = self._sets[self._set_index[ch.set]]
      local segs = {}
      local decs = self:decisions(i)
      -- the last segment ends where the character stopped, or with the scene
      local t_end = ch.stop_time or self:time()
      for k, dec in ipairs(decs) do
         local act = set.actions[dec.action]
         if not act.clip then
            return nil, fmt("set '%s' action '%s' has no clip: no BVH for number-only actions", set.name, act.name)
         end
         local c = act.clip
         if k == #decs and t_end < dec.time + set.duration - 1e-9 then
            local nf = math.floor((t_end - dec.time) * c.frame_rate + 0.5) + 1
            if nf < 2 then nf = 2 end
            if nf < c.frame_count then c = c:cut(1, nf) end
         end
         segs[k] = { clip = c, start = { x = dec.x, y = dec.y, phi = dec.phi } }
      end
      local name = (ch.name or ("c" .. i)):gsub("[^%w_%-]", "_")
      local path = fmt("%s/%s.bvh", dir, name)
      local wok, err = clip.write_animation(path, segs, opts)
      if not wok then return nil, err end
      paths[#paths + 1] = path
   end
   return paths
end

return M
