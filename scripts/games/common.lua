--- scripts/games/common.lua - what the game scripts (chase, spring, shoot)
-- and the scenarios share: command-line options, the four action sets, the
-- paper's games, training with a model cache, random starts.  Loaded with
-- dofile by scripts that have already put rivals on package.path.
--
-- The action sets come from scripts/games/actions/{hop,joy,slow,march}.lua
-- (built from motion capture) when those exist; otherwise from number-only
-- sets with the speeds and turns measured from the shared CMU clips:
-- JOY ~1.5 m/s, SLOW ~0.45 m/s, MARCH ~1.1 m/s, HOP ~0.9 m per 1 s hop.
local rivals = require("rivals")

local C = {}
local fmt = string.format

C.dir = (debug.getinfo(1, "S").source:gsub("^@", ""):match("^(.*)/[^/]*$")) or "."

--- The paper's grid and discount.
C.GRID = { radius = 20, nx = 40, ny = 40, ntheta = 36 }
C.DISCOUNT = 0.9

--- Parses --out DIR, --cache DIR, --mocap DIR, --seed N, --quick, --runs N
-- and --no-cache; unknown options raise.
function C.args(argv, defaults)
   local o = {}
   for k, v in pairs(defaults or {}) do o[k] = v end
   local i = 1
   while argv and i <= #argv do
      local a = argv[i]
      local key = a:match("^%-%-([%w%-]+)$")
      if key == "quick" then o.quick = true
      elseif key == "no-cache" then o.no_cache = true
      elseif key == "out" or key == "cache" or key == "mocap" or key == "seed" or key == "runs" then
         local v = argv[i + 1]
         if not v then error(fmt("option --%s needs a value", key), 0) end
         o[key] = (key == "seed" or key == "runs") and math.tointeger(tonumber(v)) or v
         if o[key] == nil then error(fmt("option --%s needs an integer (got %s)", key, v), 0) end
         i = i + 1
      else
         error(fmt("unknown option %s (use --out DIR, --cache DIR, --mocap DIR, --seed N, --runs N, --quick, --no-cache)", a), 0)
      end
      i = i + 1
   end
   o.out = o.out or "out"
   o.cache = o.cache or (o.out .. "/cache")
   return o
end

function C.mkdir(path)
   local ok = os.execute("mkdir -p '" .. path:gsub("'", "'\\''") .. "'")
   if not ok then error("cannot create folder " .. path, 0) end
   return path
end

-- ------------------------------------------------------------ action sets

-- A segment walking an arc of length `speed` (1 s) that turns by deg.
local function arc(speed, deg)
   local th = math.rad(deg)
   if th == 0 then return speed, 0, 0 end
   return speed * math.sin(th) / th, speed * (1 - math.cos(th)) / th, th
end

local FALLBACK = {
   JOY = { speed = 1.5, turns = { 0, 30, -30, 60, -60 } },
   SLOW = { speed = 0.45, turns = { 0, 30, -30, 60, -60 } },
   MARCH = { speed = 1.1, turns = { 0, 30, -30, 60, -60 } },
   HOP = { speed = 0.9, turns = { 0, 45, -45, 90, -90 } },
}

--- The number-only set `name` (JOY, SLOW, MARCH or HOP).
function C.fallback_set(name)
   local f = FALLBACK[name]
   local t = { name = name, duration = 1 }
   for i, deg in ipairs(f.turns) do
      local dx, dy, dth = arc(f.speed, deg)
      local label = deg == 0 and "straight" or fmt("%s%d", deg > 0 and "left" or "right", math.abs(deg))
      t[i] = { name = label, dx = dx, dy = dy, dtheta = dth }
   end
   return rivals.actionset(t)
end

local cache_sets = {}

--- The action set `name`: from scripts/games/actions/<name>.lua when it loads,
-- else the number-only fallback.  Returns the set and where it came from.
function C.set(name, opts)
   if cache_sets[name] then return cache_sets[name].set, cache_sets[name].source end
   local file = fmt("%s/actions/%s.lua", C.dir, name:lower())
   local set, source
   local chunk = loadfile(file)
   if chunk then
      local ok, v = pcall(chunk, { mocap = opts and opts.mocap })
      if ok and type(v) == "function" then ok, v = pcall(v, { mocap = opts and opts.mocap }) end
      if ok and rivals.is_actionset(v) then
         set, source = v, "clips (" .. file .. ")"
      elseif ok and type(v) == "table" and rivals.is_actionset(v[name] or v.set) then
         set, source = v[name] or v.set, "clips (" .. file .. ")"
      elseif not ok then
         io.stderr:write(fmt("note: %s failed (%s); using number-only %s\n", file, tostring(v), name))
      end
   end
   if not set then set, source = C.fallback_set(name), "number-only (speeds measured from the CMU clips)" end
   cache_sets[name] = { set = set, source = source }
   return set, source
end

-- ------------------------------------------------------------- games

--- The paper's games: kind = "chase" | "spring" | "shoot".
function C.game(kind, a, b, opts)
   opts = opts or {}
   local reward
   if kind == "chase" then reward = rivals.rewards.chase
   elseif kind == "spring" then reward = rivals.rewards.spring(opts.d or 3)
   elseif kind == "shoot" then reward = rivals.rewards.shoot()
   else error("unknown game " .. tostring(kind), 2) end
   local grid = opts.grid or C.GRID
   return rivals.game{ name = fmt("%s_%s_%s", kind, a.name, b.name), a = a, b = b, grid = grid,
                       discount = opts.discount or C.DISCOUNT, reward = reward }, grid
end

-- Does the cached model fit the game (sets, grid, discount, reward)?
local function fits(m, a, b, grid, discount, kind, param)
   local d = m:def()
   if d.discount ~= discount then return false end
   for _, k in ipairs({ "radius", "nx", "ny", "ntheta" }) do
      if d.grid[k] ~= grid[k] then return false end
   end
   if d.builtin ~= kind then return false end
   if param and math.abs((d.builtin_param or 0) - param) > 1e-12 then return false end
   for _, pair in ipairs({ { d.a, a }, { d.b, b } }) do
      local cs, set = pair[1], pair[2]
      if cs.name ~= set.name or #cs.moves ~= #set.actions then return false end
      for i, mv in ipairs(cs.moves) do
         local act = set.actions[i]
         if math.abs(mv.dx - act.dx) > 1e-9 or math.abs(mv.dy - act.dy) > 1e-9 or math.abs(mv.dtheta - act.dtheta) > 1e-9 then
            return false
         end
      end
   end
   return true
end

--- A trained model of the game, from the cache folder when a fitting file
-- is there (else trained and saved).  Returns the model and how it came.
function C.model(kind, a, b, opts)
   opts = opts or {}
   local grid = opts.grid or C.GRID
   local discount = opts.discount or C.DISCOUNT
   local param = kind == "spring" and (opts.d or 3) or (kind == "shoot" and 0.5 or nil)
   local tag = fmt("%s_%s_%s_%dx%dx%d%s", kind, a.name, b.name, grid.nx, grid.ny, grid.ntheta,
                   kind == "spring" and fmt("_d%g", opts.d or 3) or "")
   local path = opts.cache and fmt("%s/%s.rvm", opts.cache, tag)
   if path and not opts.no_cache then
      local m = rivals.load(path)
      if m and fits(m, a, b, grid, discount, kind, param) then
         m:bind(a, b) -- the sets with their clips, for root paths and BVH
         return m, "loaded " .. path
      end
   end
   local game = C.game(kind, a, b, { grid = grid, discount = discount, d = opts.d })
   local m = game:train{ tolerance = opts.tolerance or 1e-6 }
   if path then
      C.mkdir(opts.cache)
      local ok, err = m:save(path)
      if not ok then io.stderr:write("note: model not cached: " .. tostring(err) .. "\n") end
   end
   local info = m:info()
   return m, fmt("trained in %.2f s (%d sweeps, residual %.1e)", info.train_seconds + (info.compile_seconds or 0), info.sweeps, info.residual)
end

-- ------------------------------------------------------- strategies

local function probs(set, p)
   local t = {}
   for i, a in ipairs(set.actions) do t[i] = fmt("%s %.3f", a.name, p[i]) end
   return table.concat(t, ", ")
end

--- Prints V and both mixed strategies (eq. 10, 11) at each state {x, y, theta}.
function C.print_strategies(model, states)
   local A, B = model:actionsets()
   for _, s in ipairs(states) do
      local v, pA, pB = model:strategy(s[1], s[2], s[3])
      print(fmt("  s = (x %6.2f m, y %6.2f m, theta %4.0f deg)  V = %7.4f", s[1], s[2], math.deg(s[3]), v))
      print(fmt("      %s: %s", A.name, probs(A, pA)))
      print(fmt("      %s: %s", B.name, probs(B, pB)))
   end
end

--- Up to n states (cell centres, scanned in a fixed order) where both
-- players' optimal strategies are mixed: no action above `pmax`.
function C.mixed_states(model, n, pmax)
   local g, out = model:grid(), {}
   local hx, hy = 2 * g.radius / g.nx, 2 * g.radius / g.ny
   for k = 0, g.ntheta - 1, 3 do
      for j = 0, g.ny - 1, 2 do
         for i = 0, g.nx - 1, 2 do
            local x, y, th = -g.radius + (i + 0.5) * hx, -g.radius + (j + 0.5) * hy, k * 2 * math.pi / g.ntheta
            local _, pA, pB = model:strategy(x, y, th)
            if math.max(table.unpack(pA)) < pmax and math.max(table.unpack(pB)) < pmax then
               out[#out + 1] = { x, y, th }
               if #out >= n then return out end
            end
         end
      end
   end
   return out
end

-- ------------------------------------------------------------ starts

--- A random start: `n` characters at distance dmin..dmax (default 5-15 m)
-- from the origin in random directions, with random headings.
function C.ring(rng, n, dmin, dmax)
   local t = {}
   for i = 1, n do
      local d = (dmin or 5) + ((dmax or 15) - (dmin or 5)) * rng:uniform()
      local a = 2 * math.pi * rng:uniform()
      t[i] = { x = d * math.cos(a), y = d * math.sin(a), phi = 2 * math.pi * rng:uniform() - math.pi }
   end
   return t
end

function C.median(t)
   if #t == 0 then return nil end
   local s = {}
   for i, v in ipairs(t) do s[i] = v end
   table.sort(s)
   local n = #s
   if n % 2 == 1 then return s[(n + 1) // 2] end
   return 0.5 * (s[n // 2] + s[n // 2 + 1])
end

--- Writes a scene's JSON and SVG (and BVH when its actions carry clips) into
-- dir under `name`; prints what it wrote.
function C.write_scene(sc, dir, name, title)
   local out = {}
   local ok, err = sc:write_json(fmt("%s/%s.json", dir, name))
   if not ok then error(err, 0) end
   out[#out + 1] = fmt("%s/%s.json", dir, name)
   ok, err = sc:write_svg(fmt("%s/%s.svg", dir, name), { title = title })
   if not ok then error(err, 0) end
   out[#out + 1] = fmt("%s/%s.svg", dir, name)
   local bdir = C.mkdir(fmt("%s/%s_bvh", dir, name))
   local paths, berr = sc:write_bvh(bdir)
   if paths then
      for _, p in ipairs(paths) do out[#out + 1] = p end
   else
      os.remove(bdir)
      out[#out + 1] = "(no BVH: " .. tostring(berr) .. ")"
   end
   for _, p in ipairs(out) do print("  wrote " .. p) end
end

return C
