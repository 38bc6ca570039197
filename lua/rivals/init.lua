--- rivals: learn how characters compete, and animate them doing it.
--
-- The public Lua API of DESIGN §2: matrix games, general finite Markov games,
-- action sets, pose games, training, models and model files.  The C core
-- (rivals.core) does the work; this file checks what designers write and
-- says what is wrong and where.
--
--   local rivals = require("rivals")
--   local v, pA, pB = rivals.solve_matrix(R)
--   local JOY  = rivals.actionset{ name = "JOY", { name = "straight", dx = 1.2, dy = 0, dtheta = 0 }, ... }
--   local game = rivals.game{ name = "chase", a = JOY, b = SLOW, grid = {...}, discount = 0.9,
--                             reward = function(s, s2, a, b) return ... end }
--   local model = game:train{ tolerance = 1e-6, max_sweeps = 1000 }
--   model:value(x, y, theta); local v, pA, pB = model:strategy(x, y, theta)
--   model:save("chase.rvm"); local m = rivals.load("chase.rvm")
--
-- The reward function is called once per (cell, a, b) before training, with
-- s = {x=, y=, theta=} (a cell centre; a new table per cell), s2 the exact
-- successor (one table reused between calls: copy its fields to keep them)
-- and a, b the two action tables (name, dx, dy, dtheta, index, set).

local core = require("rivals.core")

local M = { version = core.version, core = core }

local floor, huge, pi = math.floor, math.huge, math.pi
local fmt = string.format

-- ---------------------------------------------------------------- checks

local function is_int(v) return math.type(v) == "integer" or (type(v) == "number" and v == floor(v) and v > -huge and v < huge) end
local function is_finite(v) return type(v) == "number" and v == v and v > -huge and v < huge end
local function show(v)
   if type(v) == "string" then return fmt("%q", v) end
   if type(v) == "number" and v ~= v then return "nan" end
   if type(v) == "number" or type(v) == "boolean" or v == nil then return tostring(v) end
   return type(v)
end

local function fail(where, msg, ...) error(where .. ": " .. fmt(msg, ...), 0) end

local function check_fields(t, allowed, where, skip_array)
   for k in pairs(t) do
      if not (skip_array and math.type(k) == "integer") and not allowed[k] then
         local names = {}
         for n in pairs(allowed) do names[#names + 1] = n end
         table.sort(names)
         fail(where, "unknown field %s (known: %s)", show(k), table.concat(names, ", "))
      end
   end
end

-- label: the field's name in messages (default key), e.g. "grid.nx"
local function opt_number(t, key, where, dflt, lo, hi, lo_open, hi_open, label)
   local v = t[key]
   label = label or key
   if v == nil then return dflt end
   if not is_finite(v) then fail(where, "field '%s' must be a finite number (got %s)", label, show(v)) end
   if lo and (v < lo or (lo_open and v == lo)) or hi and (v > hi or (hi_open and v == hi)) then
      fail(where, "field '%s' must be in %s%s, %s%s (got %s)", label, lo_open and "(" or "[",
           lo and tostring(lo) or "-inf", hi and tostring(hi) or "inf", hi_open and ")" or "]", show(v))
   end
   return v
end

local function opt_int(t, key, where, dflt, lo, hi, label)
   local v = t[key]
   label = label or key
   if v == nil then return dflt end
   if not is_int(v) or (lo and v < lo) or (hi and v > hi) then
      if hi then
         fail(where, "field '%s' must be an integer in [%d, %d] (got %s)", label, lo, hi, show(v))
      end
      fail(where, "field '%s' must be an integer >= %d (got %s)", label, lo, show(v))
   end
   return math.tointeger(v)
end

-- The discount of a game: default 0.9, in [0, 1).
local function check_discount(v, where)
   if v == nil then return 0.9 end
   if not is_finite(v) or v < 0 or v >= 1 then
      fail(where, "field 'discount' must be a number in [0, 1) (got %s)", show(v))
   end
   return v
end

M._check = { fail = fail, fields = check_fields, number = opt_number, int = opt_int, show = show }

-- ---------------------------------------------------------- matrix games

--- Value and both optimal mixed strategies of the zero-sum game R[a][b]
-- (rows: the maximizer).  opts.solver = "fast" (default) or "glpk".
function M.solve_matrix(R, opts)
   return core.solve_matrix(R, opts)
end

function M.exploitability(R, pA, pB, v)
   return core.exploitability(R, pA, pB, v)
end

-- ------------------------------------------------------------------ RNG

--- A seeded generator: rng:uniform(), rng:pick(p) -> 1-based index.
function M.rng(seed)
   if seed ~= nil and not is_int(seed) then fail("rivals.rng", "seed must be an integer (got %s)", show(seed)) end
   return core.rng(seed and math.tointeger(seed) or 0)
end

-- ---------------------------------------------------------- action sets

local ActionSet = {}
ActionSet.__index = ActionSet

local function is_actionset(v) return getmetatable(v) == ActionSet end
M.is_actionset = is_actionset

local action_fields = { name = true, dx = true, dy = true, dtheta = true, clip = true, turn = true,
                        first = true, last = true, file = true, duration = true, fps = true, mocap = true,
                        window = true, note = true }

--- An action set: a name and 1..64 actions, each { name =, dx =, dy =, dtheta = }
-- (metres, metres, radians: the last frame's pose in the first frame) or
-- { name =, clip = ..., turn = ... } (deltas from a motion clip).
function M.actionset(def)
   local where = "rivals.actionset"
   if type(def) ~= "table" then fail(where, "expected a table (got %s)", show(def)) end
   check_fields(def, { name = true, duration = true }, where, true)
   local name = def.name
   if name == nil then name = "set" end
   if type(name) ~= "string" or name == "" then fail(where, "field 'name' must be a non-empty string (got %s)", show(name)) end
   where = fmt("rivals.actionset '%s'", name)
   local set_duration = opt_number(def, "duration", where, nil, 0, nil, true)
   local n = #def
   if n < 1 then fail(where, "needs at least one action (got none)") end
   if n > 64 then fail(where, "has %d actions; at most 64 are supported", n) end
   for k in pairs(def) do
      if math.type(k) == "integer" and (k < 1 or k > n) then fail(where, "action index %d is outside 1..%d", k, n) end
   end
   local set = setmetatable({ name = name, actions = {} }, ActionSet)
   local seen = {}
   local duration = set_duration
   for i = 1, n do
      local a = def[i]
      local w = fmt("%s action %d", where, i)
      if type(a) ~= "table" then fail(w, "must be a table (got %s)", show(a)) end
      local aname = a.name
      if aname == nil then aname = tostring(i) end
      if type(aname) ~= "string" or aname == "" then fail(w, "field 'name' must be a non-empty string (got %s)", show(aname)) end
      w = fmt("%s action %d ('%s')", where, i, aname)
      if seen[aname] then fail(w, "name '%s' is already used by action %d", aname, seen[aname]) end
      seen[aname] = i
      check_fields(a, action_fields, w)
      local act = { name = aname, index = i, set = name }
      if a.clip ~= nil then
         local r = require("rivals.clip").resolve_action(a, w)
         act.dx, act.dy, act.dtheta, act.duration = r.dx, r.dy, r.dtheta, r.duration
         act.clip, act.loop_error, act.turn = r.clip, r.loop_error, a.turn
      else
         if a.turn ~= nil then fail(w, "field 'turn' needs a clip") end
         for _, k in ipairs({ "dx", "dy", "dtheta" }) do
            local v = a[k]
            if not is_finite(v) then fail(w, "field '%s' must be a finite number (got %s)", k, show(v)) end
            act[k] = v
         end
         act.duration = opt_number(a, "duration", w, nil, 0, nil, true)
      end
      if act.duration and not duration then duration = act.duration end
      set.actions[i] = act
      set[i] = act
   end
   set.duration = duration or 1
   for i = 1, n do
      local act = set.actions[i]
      if not act.clip and not act.duration then act.duration = set.duration end
   end
   return set
end

function ActionSet:size() return #self.actions end
function ActionSet:names()
   local t = {}
   for i, a in ipairs(self.actions) do t[i] = a.name end
   return t
end
function ActionSet:find(name)
   for _, a in ipairs(self.actions) do if a.name == name then return a end end
   return nil
end
function ActionSet:__tostring() return fmt("rivals.actionset '%s' (%d actions)", self.name, #self.actions) end

-- The set as the core sees it, with every segment at one duration.
local function core_set(set, duration, where)
   local moves, retimed = {}, {}
   for i, a in ipairs(set.actions) do
      moves[i] = { name = a.name, dx = a.dx, dy = a.dy, dtheta = a.dtheta }
      local d = a.duration or set.duration
      if math.abs(d - duration) > 1e-9 * duration then
         local w = fmt("%s: action set '%s' action %d ('%s')", where, set.name, i, a.name)
         if not a.clip then
            fail(w, "lasts %g s but the game's segments last %g s (number-only actions cannot be retimed)", d, duration)
         end
         retimed[i] = require("rivals.clip").retime(a.clip, duration, w)
      end
   end
   return { name = set.name, duration = duration, moves = moves }, retimed
end

-- ---------------------------------------------------------------- rewards

--- The paper's rewards, computed in C (fast to compile, available to loaded
-- models without their script).
M.rewards = {
   chase = { builtin = "chase", param = 0 },
   spring = function(d)
      if not is_finite(d) or d < 0 then fail("rivals.rewards.spring", "d must be a finite number >= 0 (got %s)", show(d)) end
      return { builtin = "spring", param = d }
   end,
   shoot = function(opts)
      opts = opts or {}
      local m = opt_number(opts, "min_distance", "rivals.rewards.shoot", 0.5, 0, nil, true)
      return { builtin = "shoot", param = m }
   end,
}

-- ------------------------------------------------------------ pose games

local Game = {}
Game.__index = Game

local game_fields = { name = true, a = true, b = true, grid = true, discount = true, reward = true,
                      transition = true, duration = true, memory_limit = true }

--- A pose game (DESIGN §1): A's and B's action sets, a reward for A, a grid,
-- a discount.  See the file header for the reward's arguments.
function M.game(def)
   local where = "rivals.game"
   if type(def) ~= "table" then fail(where, "expected a table (got %s)", show(def)) end
   local name = def.name
   if name == nil then name = "game" end
   if type(name) ~= "string" or name == "" then fail(where, "field 'name' must be a non-empty string (got %s)", show(name)) end
   where = fmt("rivals.game '%s'", name)
   check_fields(def, game_fields, where)
   local sets = {}
   for _, side in ipairs({ "a", "b" }) do
      local s = def[side]
      if type(s) == "table" and not is_actionset(s) then s = M.actionset(s) end
      if not is_actionset(s) then fail(where, "field '%s' must be an action set (got %s)", side, show(s)) end
      sets[side] = s
   end
   local grid = def.grid
   if grid == nil then grid = { radius = 20, nx = 40, ny = 40, ntheta = 36 } end
   if type(grid) ~= "table" then fail(where, "field 'grid' must be a table (got %s)", show(grid)) end
   check_fields(grid, { radius = true, nx = true, ny = true, ntheta = true }, where .. ": grid")
   local g = {
      radius = opt_number(grid, "radius", where, 20, 0, nil, true, nil, "grid.radius"),
      nx = opt_int(grid, "nx", where, 40, 2, 65536, "grid.nx"),
      ny = opt_int(grid, "ny", where, 40, 2, 65536, "grid.ny"),
      ntheta = opt_int(grid, "ntheta", where, 36, 1, 65536, "grid.ntheta"),
   }
   if grid.radius == nil or grid.nx == nil or grid.ny == nil or grid.ntheta == nil then
      for _, k in ipairs({ "radius", "nx", "ny", "ntheta" }) do
         if grid[k] == nil then fail(where, "field 'grid.%s' is missing", k) end
      end
   end
   local discount = check_discount(def.discount, where)
   local reward = def.reward
   local builtin, param
   if type(reward) == "table" and type(reward.builtin) == "string" then
      builtin, param = reward.builtin, reward.param
   elseif type(reward) ~= "function" then
      fail(where, "field 'reward' must be a function(s, s2, a, b) or one of rivals.rewards (got %s)", show(reward))
   end
   local transition = def.transition or "exact"
   if transition ~= "exact" and transition ~= "paper" then
      fail(where, "field 'transition' must be \"exact\" or \"paper\" (got %s)", show(transition))
   end
   local duration = opt_number(def, "duration", where, nil, 0, nil, true) or sets.a.duration
   local memory_limit = opt_number(def, "memory_limit", where, nil, 0)
   local ca, ra = core_set(sets.a, duration, where)
   local cb, rb = core_set(sets.b, duration, where)
   local cdef = { name = name, grid = g, a = ca, b = cb, discount = discount, transition = transition,
                  builtin = builtin, builtin_param = param, memory_limit = memory_limit }
   -- refuse a game whose tables would not fit before anything is allocated
   local ok, err = pcall(core.posegame_estimate, cdef)
   if not ok then error(err, 0) end
   local self = setmetatable({ name = name, a = sets.a, b = sets.b, grid = g, discount = discount,
                               reward = reward, transition = transition, duration = duration,
                               clips = { a = ra, b = rb }, _def = cdef, _bytes = err }, Game)
   return self
end

--- Bytes the game's tables will take.
function Game:memory() return self._bytes end

--- Compiles the reward table (once); returns the seconds it took.
function Game:compile()
   if self._pg then return self._compile_seconds end
   local pg = core.posegame(self._def)
   local secs
   if type(self.reward) == "function" then
      secs = pg:compile(self.reward, self.a.actions, self.b.actions)
   else
      secs = pg:compile(nil)
   end
   self._pg, self._compile_seconds = pg, secs
   return secs
end

local train_fields = { tolerance = true, max_sweeps = true, progress = true, solver = true, threads = true,
                       scheme = true, gauss_seidel = true, eval_sweeps = true }

local Model -- model methods added below

--- Trains the game: options tolerance (1e-6), max_sweeps (1000), progress
-- (true or a function(info) that may return false to stop), solver ("fast"
-- or "glpk"), threads (0 = every core), scheme ("pi" or "vi"),
-- gauss_seidel (false), eval_sweeps (50).
function Game:train(opts)
   local where = fmt("rivals.game '%s': train", self.name)
   opts = opts or {}
   if type(opts) ~= "table" then fail(where, "options must be a table (got %s)", show(opts)) end
   check_fields(opts, train_fields, where)
   opt_number(opts, "tolerance", where, nil, 0)
   opt_int(opts, "max_sweeps", where, nil, 1)
   opt_int(opts, "threads", where, nil, 0, 1024)
   opt_int(opts, "eval_sweeps", where, nil, 0)
   if opts.solver ~= nil and opts.solver ~= "fast" and opts.solver ~= "glpk" then
      fail(where, "field 'solver' must be \"fast\" or \"glpk\" (got %s)", show(opts.solver))
   end
   if opts.scheme ~= nil and opts.scheme ~= "pi" and opts.scheme ~= "vi" then
      fail(where, "field 'scheme' must be \"pi\" or \"vi\" (got %s)", show(opts.scheme))
   end
   if opts.progress ~= nil and type(opts.progress) ~= "boolean" and type(opts.progress) ~= "function" then
      fail(where, "field 'progress' must be true, false or a function (got %s)", show(opts.progress))
   end
   if opts.gauss_seidel ~= nil and type(opts.gauss_seidel) ~= "boolean" then
      fail(where, "field 'gauss_seidel' must be a boolean (got %s)", show(opts.gauss_seidel))
   end
   self:compile()
   local m = self._pg:train(opts)
   Model.bind(m, self.a, self.b)
   return m
end

function Game:__tostring()
   return fmt("rivals.game '%s' (%s vs %s, %dx%dx%d)", self.name, self.a.name, self.b.name,
              self.grid.nx, self.grid.ny, self.grid.ntheta)
end

-- ---------------------------------------------------------------- models

-- Methods of the model userdata (C: value, strategy, info, def, cell_values,
-- save, set_reward, close) extended here.  A model remembers its action sets.
Model = core.classes["rivals.model"]
local model_sets = setmetatable({}, { __mode = "k" })

--- Gives the model the action sets it was trained with (for example sets
-- whose actions carry clips, after rivals.load).  They must match the model's
-- sets: names, sizes, action names and deltas (within 1e-9).
function Model.bind(m, a, b)
   local d = m:def()
   for _, pair in ipairs({ { "a", a, d.a }, { "b", b, d.b } }) do
      local side, set, cs = pair[1], pair[2], pair[3]
      local where = "model:bind"
      if not is_actionset(set) then fail(where, "set %s must be an action set (got %s)", side, show(set)) end
      if set.name ~= cs.name or #set.actions ~= #cs.moves then
         fail(where, "set %s is '%s' with %d actions; the model's is '%s' with %d", side, set.name, #set.actions,
              cs.name, #cs.moves)
      end
      for i, mv in ipairs(cs.moves) do
         local act = set.actions[i]
         if act.name ~= mv.name or math.abs(act.dx - mv.dx) > 1e-9 or math.abs(act.dy - mv.dy) > 1e-9
            or math.abs(act.dtheta - mv.dtheta) > 1e-9 then
            fail(where, "set %s action %d ('%s') differs from the model's ('%s')", side, i, act.name, mv.name)
         end
      end
   end
   model_sets[m] = { a = a, b = b }
   return m
end

local function sets_of(m)
   local s = model_sets[m]
   if not s then
      local d = m:def()
      local function mk(cs)
         local t = { name = cs.name, duration = cs.duration }
         for i, mv in ipairs(cs.moves) do t[i] = { name = mv.name, dx = mv.dx, dy = mv.dy, dtheta = mv.dtheta } end
         return M.actionset(t)
      end
      s = { a = mk(d.a), b = mk(d.b) }
      model_sets[m] = s
   end
   return s
end

--- The model's action sets: A's and B's.
function Model.actionsets(m)
   local s = sets_of(m)
   return s.a, s.b
end

--- Samples both players' actions at a continuous state from their optimal
-- mixed strategies: returns A's action, B's action (tables), v, pA, pB.
function Model.sample(m, x, y, theta, rng)
   if type(rng) ~= "userdata" then fail("model:sample", "needs a generator from rivals.rng(seed) (got %s)", show(rng)) end
   local v, pA, pB = m:strategy(x, y, theta)
   local s = sets_of(m)
   return s.a.actions[rng:pick(pA)], s.b.actions[rng:pick(pB)], v, pA, pB
end

--- The grid, as { radius, nx, ny, ntheta }.
function Model.grid(m) return m:def().grid end

--- Loads a model file; returns the model, or nil and a message.  Options:
-- reward, the reward function, for games whose reward is not builtin
-- (otherwise runtime strategies interpolate the stored reward table); a and
-- b, the action sets the model was trained with (see model:bind).
function M.load(path, opts)
   if type(path) ~= "string" then fail("rivals.load", "path must be a string (got %s)", show(path)) end
   if opts ~= nil and type(opts) ~= "table" then fail("rivals.load", "opts must be a table (got %s)", show(opts)) end
   if opts then check_fields(opts, { reward = true, a = true, b = true }, "rivals.load") end
   local m, err = core.load(path)
   if not m then return nil, err end
   if opts and (opts.a or opts.b) then Model.bind(m, opts.a, opts.b) end
   if opts and opts.reward ~= nil then
      if type(opts.reward) ~= "function" then fail("rivals.load", "opts.reward must be a function (got %s)", show(opts.reward)) end
      local a, b = Model.actionsets(m)
      m:set_reward(opts.reward, a.actions, b.actions)
   end
   return m
end

-- ------------------------------------------------- general Markov games

local Markov = {}
Markov.__index = Markov

--- Any finite zero-sum Markov game (DESIGN §2): states 1..n, actions {na, nb},
-- transition(s, a, b) -> { {s2, p}, ... } (mass missing from 1 ends the game),
-- reward(s, a, b) -> expected reward of A, discount in [0, 1).
function M.markov(def)
   local where = "rivals.markov"
   if type(def) ~= "table" then fail(where, "expected a table (got %s)", show(def)) end
   check_fields(def, { states = true, actions = true, transition = true, reward = true, discount = true, name = true }, where)
   local n = def.states
   if not is_int(n) or n < 1 or n > 2147483647 then fail(where, "field 'states' must be an integer >= 1 (got %s)", show(n)) end
   local act = def.actions
   if type(act) ~= "table" or not is_int(act[1]) or not is_int(act[2]) or act[1] < 1 or act[2] < 1
      or act[1] > 1024 or act[2] > 1024 then
      fail(where, "field 'actions' must be { na, nb } with integers in [1, 1024] (got %s)",
           type(act) == "table" and fmt("{ %s, %s }", show(act[1]), show(act[2])) or show(act))
   end
   local discount = check_discount(def.discount, where)
   if type(def.transition) ~= "function" then fail(where, "field 'transition' must be a function(s, a, b) (got %s)", show(def.transition)) end
   if type(def.reward) ~= "function" then fail(where, "field 'reward' must be a function(s, a, b) (got %s)", show(def.reward)) end
   local g = core.markov(math.tointeger(n), math.tointeger(act[1]), math.tointeger(act[2]), discount,
                         def.transition, def.reward, where)
   return setmetatable({ states = n, actions = { act[1], act[2] }, discount = discount, _g = g }, Markov)
end

function Markov:train(opts)
   local where = "rivals.markov: train"
   opts = opts or {}
   if type(opts) ~= "table" then fail(where, "options must be a table (got %s)", show(opts)) end
   check_fields(opts, train_fields, where)
   return self._g:train(opts)
end

-- ------------------------------------------------------ pose helpers

--- B's world pose in A's frame: pair_state({x=,y=,phi=}, {x=,y=,phi=}) -> {x=,y=,theta=}.
M.pair_state = core.pair_state
--- The exact transition: transition(s, a, b) with a, b = {dx=,dy=,dtheta=}.
M.transition = core.transition
--- World pose after a move: compose({x=,y=,phi=}, {dx=,dy=,dtheta=}).
M.compose = core.compose

-- ------------------------------------------------------- other parts

--- A scene of competing characters (lua/rivals/scene.lua).
function M.scene(def) return require("rivals.scene").new(def) end

setmetatable(M, {
   __index = function(t, k)
      -- submodules on first use: rivals.clip, rivals.svg, rivals.json, ...
      if type(k) == "string" and k:match("^[%a_]+$") then
         local name = "rivals." .. k
         if package.searchpath(name, package.path) then
            local mod = require(name)
            rawset(t, k, mod)
            return mod
         end
      end
      return nil
   end,
})

M.pi = pi
return M
