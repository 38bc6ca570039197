-- Pose games from Lua: action sets, games, training, models, sampling, and
-- every documented error path.  A tiny game is checked against a brute-force
-- value iteration written here (its own transition, interpolation and
-- support-enumeration matrix solver), independent of the C core.

local rivals = require("rivals")

local pi, sqrt, cos, sin, floor, abs = math.pi, math.sqrt, math.cos, math.sin, math.floor, math.abs

-- ------------------------------------------------------------ brute force

local function wrap(a) a = a % (2 * pi); if a >= 2 * pi then a = 0 end; return a end

local function transition(s, a, b)
   local c, sn = cos(s.theta), sin(s.theta)
   local u = s.x + c * b.dx - sn * b.dy - a.dx
   local v = s.y + sn * b.dx + c * b.dy - a.dy
   local ca, sa = cos(a.dtheta), sin(a.dtheta)
   return { x = ca * u + sa * v, y = -sa * u + ca * v, theta = wrap(s.theta + b.dtheta - a.dtheta) }
end

local function centre(g, i, j, k)
   local hx, hy = 2 * g.radius / g.nx, 2 * g.radius / g.ny
   return { x = -g.radius + (i + 0.5) * hx, y = -g.radius + (j + 0.5) * hy, theta = k * 2 * pi / g.ntheta }
end

local function axis(x, r, n)
   local h = 2 * r / n
   local u = (x + r) / h - 0.5
   if u < 0 then u = 0 end
   if u >= n - 1 then return n - 1, n - 1, 0 end
   local i = floor(u)
   return i, i + 1, u - i
end

local function interp(g, V, s)
   local i0, i1, tx = axis(s.x, g.radius, g.nx)
   local j0, j1, ty = axis(s.y, g.radius, g.ny)
   local u = wrap(s.theta) / (2 * pi / g.ntheta)
   local k0 = floor(u); if k0 >= g.ntheta then k0 = g.ntheta - 1 end
   local tt = u - k0
   local k1 = (k0 + 1) % g.ntheta
   local function at(i, j, k) return V[(k * g.ny + j) * g.nx + i + 1] end
   local v = 0
   for _, ci in ipairs({ { i0, 1 - tx }, { i1, tx } }) do
      for _, cj in ipairs({ { j0, 1 - ty }, { j1, ty } }) do
         for _, ck in ipairs({ { k0, 1 - tt }, { k1, tt } }) do
            local w = ci[2] * cj[2] * ck[2]
            if w ~= 0 then v = v + w * at(ci[1], cj[1], ck[1]) end
         end
      end
   end
   return v
end

-- value of a small matrix game by enumerating equal-size supports
local function solve_linear(A, b)
   local n = #b
   for c = 1, n do
      local p = c
      for r = c + 1, n do if abs(A[r][c]) > abs(A[p][c]) then p = r end end
      if abs(A[p][c]) < 1e-12 then return nil end
      A[c], A[p] = A[p], A[c]; b[c], b[p] = b[p], b[c]
      for r = 1, n do
         if r ~= c then
            local f = A[r][c] / A[c][c]
            for j = 1, n do A[r][j] = A[r][j] - f * A[c][j] end
            b[r] = b[r] - f * b[c]
         end
      end
   end
   for c = 1, n do b[c] = b[c] / A[c][c] end
   return b
end

local function subsets(n)
   local out = {}
   for mask = 1, (1 << n) - 1 do
      local s = {}
      for i = 1, n do if mask & (1 << (i - 1)) ~= 0 then s[#s + 1] = i end end
      out[#out + 1] = s
   end
   return out
end

local function brute_value(Q)
   local n, m = #Q, #Q[1]
   for _, I in ipairs(subsets(n)) do
      for _, J in ipairs(subsets(m)) do
         if #I == #J then
            local k = #I
            local A, B, b1, b2 = {}, {}, {}, {}
            for r = 1, k + 1 do
               A[r], B[r] = {}, {}
               for c = 1, k + 1 do
                  if r <= k and c <= k then
                     A[r][c] = Q[I[c]][J[r]]; B[r][c] = Q[I[r]][J[c]]
                  elseif r <= k then
                     A[r][c] = -1; B[r][c] = -1
                  else
                     A[r][c] = c <= k and 1 or 0; B[r][c] = c <= k and 1 or 0
                  end
               end
               b1[r] = r == k + 1 and 1 or 0; b2[r] = b1[r]
            end
            local x, y = solve_linear(A, b1), solve_linear(B, b2)
            if x and y then
               local v, ok = x[k + 1], true
               local px, py = {}, {}
               for i = 1, n do px[i] = 0 end
               for j = 1, m do py[j] = 0 end
               for c = 1, k do
                  if x[c] < -1e-12 or y[c] < -1e-12 then ok = false end
                  px[I[c]] = x[c]; py[J[c]] = y[c]
               end
               for j = 1, m do
                  local s = 0
                  for i = 1, n do s = s + px[i] * Q[i][j] end
                  if s < v - 1e-10 then ok = false end
               end
               for i = 1, n do
                  local s = 0
                  for j = 1, m do s = s + py[j] * Q[i][j] end
                  if s > v + 1e-10 then ok = false end
               end
               if ok then return v end
            end
         end
      end
   end
   error("no equilibrium found")
end

local function chase(s, s2) return sqrt(s.x * s.x + s.y * s.y) - sqrt(s2.x * s2.x + s2.y * s2.y) end

-- ---------------------------------------------------------------- fixtures

local function arc(speed, turn)
   if turn == 0 then return speed, 0, 0 end
   return speed * sin(turn) / turn, speed * (1 - cos(turn)) / turn, turn
end

local function set(name, speed, turns)
   local def = { name = name }
   for i, t in ipairs(turns) do
      local dx, dy, dth = arc(speed, t)
      def[i] = { name = ({ "left", "straight", "right", "back" })[i] or tostring(i), dx = dx, dy = dy, dtheta = dth }
   end
   return rivals.actionset(def)
end

local FAST = set("FAST", 1.4, { 0.6, 0, -0.6 })
local SLOWS = set("SLOWS", 0.5, { 0.9, -0.4 })
local tiny_grid = { radius = 3, nx = 4, ny = 5, ntheta = 4 }

describe("rivals.actionset", function()
   it("keeps names, deltas and order", function()
      assert.are.equal("FAST", FAST.name)
      assert.are.equal(3, FAST:size())
      assert.are.same({ "left", "straight", "right" }, FAST:names())
      assert.are.equal(FAST.actions[2], FAST:find("straight"))
      assert.are.equal(1.4, FAST.actions[2].dx)
      assert.are.equal(2, FAST.actions[2].index)
      assert.are.equal("FAST", FAST.actions[2].set)
      assert.are.equal(1, FAST.duration)
   end)
   it("rejects bad action sets with what and where", function()
      local function err(def) local ok, e = pcall(rivals.actionset, def); assert.is_false(ok); return e end
      assert.matches("expected a table", err(3))
      assert.matches("needs at least one action", err({ name = "X" }))
      assert.matches("field 'name' must be a non%-empty string", err({ name = 5, { dx = 0, dy = 0, dtheta = 0 } }))
      assert.matches("'X' action 1 %('a'%): field 'dx' must be a finite number %(got nil%)",
                     err({ name = "X", { name = "a", dy = 0, dtheta = 0 } }))
      assert.matches("field 'dtheta' must be a finite number %(got nan%)",
                     err({ name = "X", { name = "a", dx = 0, dy = 0, dtheta = 0 / 0 } }))
      assert.matches("action 2 %('a'%): name 'a' is already used by action 1",
                     err({ name = "X", { name = "a", dx = 0, dy = 0, dtheta = 0 }, { name = "a", dx = 0, dy = 0, dtheta = 0 } }))
      assert.matches("action 1: must be a table", err({ name = "X", 5 }))
      assert.matches("unknown field \"colour\"", err({ name = "X", colour = 1, { dx = 0, dy = 0, dtheta = 0 } }))
      assert.matches("unknown field \"spin\"", err({ name = "X", { dx = 0, dy = 0, dtheta = 0, spin = 1 } }))
      assert.matches("'turn' needs a clip", err({ name = "X", { dx = 0, dy = 0, dtheta = 0, turn = 1 } }))
      local many = { name = "M" }
      for i = 1, 65 do many[i] = { dx = 0, dy = 0, dtheta = 0 } end
      assert.matches("has 65 actions; at most 64", err(many))
      assert.matches("field 'duration' must be in", err({ name = "X", duration = 0, { dx = 0, dy = 0, dtheta = 0 } }))
   end)
end)

describe("rivals.game", function()
   local calls = 0
   local game = rivals.game {
      name = "tiny", a = FAST, b = SLOWS, grid = tiny_grid, discount = 0.8,
      reward = function(s, s2, a, b)
         calls = calls + 1
         assert(type(a.name) == "string" and type(b.name) == "string")
         return chase(s, s2)
      end,
   }

   it("matches a brute-force value iteration", function()
      local model = game:train { tolerance = 1e-12, max_sweeps = 5000 }
      local g = tiny_grid
      local n = g.nx * g.ny * g.ntheta
      assert.are.equal(n * 3 * 2, calls) -- the reward was compiled once per (cell, a, b)
      local V = {}
      for c = 1, n do V[c] = 0 end
      for _ = 1, 3000 do
         local W, d = {}, 0
         for k = 0, g.ntheta - 1 do
            for j = 0, g.ny - 1 do
               for i = 0, g.nx - 1 do
                  local s = centre(g, i, j, k)
                  local Q = {}
                  for a = 1, 3 do
                     Q[a] = {}
                     for b = 1, 2 do
                        local s2 = transition(s, FAST.actions[a], SLOWS.actions[b])
                        Q[a][b] = chase(s, s2) + 0.8 * interp(g, V, s2)
                     end
                  end
                  local c = (k * g.ny + j) * g.nx + i + 1
                  W[c] = brute_value(Q)
                  d = math.max(d, abs(W[c] - V[c]))
               end
            end
         end
         V = W
         if d < 1e-13 then break end
      end
      local cv = model:cell_values()
      for c = 1, n do assert.is_true(abs(cv[c] - V[c]) < 1e-8, "cell " .. c) end
      -- and the interpolated value at a continuous state
      local s = { x = 0.3, y = -1.1, theta = 2.0 }
      assert.is_true(abs(model:value(s.x, s.y, s.theta) - interp(g, V, s)) < 1e-8)
      -- training again reuses the compiled table
      game:train { tolerance = 1e-3 }
      assert.are.equal(n * 3 * 2, calls)
   end)

   it("gives optimal mixed strategies at continuous states", function()
      local model = game:train { tolerance = 1e-10 }
      for _, s in ipairs({ { 1, 0, 0 }, { -0.5, 2, 1 }, { 2.9, -2.9, 6 }, { 0, 0, 3.1 } }) do
         local v, pA, pB, Q = model:strategy(s[1], s[2], s[3])
         assert.are.equal(3, #pA); assert.are.equal(2, #pB)
         local sa, sb = 0, 0
         for _, p in ipairs(pA) do assert.is_true(p >= 0); sa = sa + p end
         for _, p in ipairs(pB) do assert.is_true(p >= 0); sb = sb + p end
         assert.is_true(abs(sa - 1) < 1e-12 and abs(sb - 1) < 1e-12)
         -- Q is R(s,a,b) + discount * V(T(s,a,b)) with the Lua reward
         local st = { x = s[1], y = s[2], theta = s[3] }
         for a = 1, 3 do
            for b = 1, 2 do
               local s2 = transition(st, FAST.actions[a], SLOWS.actions[b])
               local q = chase(st, s2) + 0.8 * model:value(s2.x, s2.y, s2.theta)
               assert.is_true(abs(Q[a][b] - q) < 1e-9)
            end
         end
         assert.is_true(abs(v - brute_value(Q)) < 1e-9)
         -- neither player can gain by deviating
         for b = 1, 2 do
            local r = 0
            for a = 1, 3 do r = r + pA[a] * Q[a][b] end
            assert.is_true(r >= v - 1e-9)
         end
         for a = 1, 3 do
            local r = 0
            for b = 1, 2 do r = r + pB[b] * Q[a][b] end
            assert.is_true(r <= v + 1e-9)
         end
      end
   end)

   it("samples actions with a seeded generator, the same for the same seed", function()
      local model = game:train { tolerance = 1e-8 }
      local function run(seed)
         local rng, out = rivals.rng(seed), {}
         for i = 1, 50 do
            local a, b = model:sample(0.5, 1.5, i * 0.1, rng)
            out[#out + 1] = a.name .. "/" .. b.name
         end
         return table.concat(out, " ")
      end
      assert.are.equal(run(7), run(7))
      local rng = rivals.rng(1)
      local a, b, v, pA = model:sample(1, 1, 1, rng)
      assert.are.equal("FAST", a.set); assert.are.equal("SLOWS", b.set)
      assert.are.equal(v, (model:strategy(1, 1, 1)))
      assert.are.equal(3, #pA)
      assert.has_error(function() model:sample(1, 1, 1) end, "model:sample: needs a generator from rivals.rng(seed) (got nil)")
   end)

   it("reports training info", function()
      local model = game:train { tolerance = 1e-9, threads = 1 }
      local info = model:info()
      assert.is_true(info.converged)
      assert.is_true(info.residual <= 1e-9)
      assert.is_true(info.sweeps >= 1)
      assert.are.equal(1, info.threads)
      assert.are.equal("fast", info.solver)
      assert.are.equal("pi", info.scheme)
      assert.is_true(info.compile_seconds > 0)
      assert.is_true(info.train_seconds > 0)
      assert.is_number(info.seconds_per_sweep)
      assert.are.equal(info.sweeps * 4 * 5 * 4, info.lp.solves)
      local vi = game:train { tolerance = 1e-9, scheme = "vi", solver = "glpk" }
      assert.are.equal("glpk", vi:info().solver)
      assert.are.equal("vi", vi:info().scheme)
      assert.are.equal(0, vi:info().eval_sweeps)
      assert.is_true(abs(vi:value(1, 1, 1) - model:value(1, 1, 1)) < 1e-7)
      local stopped = game:train { tolerance = 0, max_sweeps = 3, scheme = "vi" }
      assert.is_false(stopped:info().converged)
      assert.are.equal(3, stopped:info().sweeps)
   end)

   it("calls a progress function after every sweep, which can stop training", function()
      local seen = {}
      local model = game:train { tolerance = 1e-9, progress = function(i) seen[#seen + 1] = i.sweeps end }
      assert.are.equal(model:info().sweeps, seen[#seen])
      assert.has_error(function()
         game:train { tolerance = 0, scheme = "vi", progress = function(i) return i.sweeps < 2 end }
      end)
      local ok, e = pcall(game.train, game, { progress = function() error("oops") end })
      assert.is_false(ok)
      assert.matches("progress function failed: .*oops", e)
   end)

   it("uses the paper's builtin rewards", function()
      local g1 = rivals.game { name = "b", a = FAST, b = SLOWS, grid = tiny_grid, discount = 0.8, reward = rivals.rewards.chase }
      local g2 = rivals.game { name = "l", a = FAST, b = SLOWS, grid = tiny_grid, discount = 0.8, reward = chase }
      local m1, m2 = g1:train { tolerance = 1e-10 }, g2:train { tolerance = 1e-10 }
      assert.is_true(abs(m1:value(1, 2, 3) - m2:value(1, 2, 3)) < 1e-9)
      local v1 = m1:strategy(0.4, 0.2, 1)
      local v2 = m2:strategy(0.4, 0.2, 1)
      assert.is_true(abs(v1 - v2) < 1e-9)
      local d = 2
      local gs = rivals.game { a = FAST, b = SLOWS, grid = tiny_grid, reward = rivals.rewards.spring(d) }
      local gl = rivals.game { a = FAST, b = SLOWS, grid = tiny_grid, reward = function(s, s2)
         return abs(sqrt(s2.x ^ 2 + s2.y ^ 2) - d) - abs(sqrt(s.x ^ 2 + s.y ^ 2) - d) end }
      assert.is_true(abs(gs:train():value(0, 1, 0) - gl:train():value(0, 1, 0)) < 1e-9)
      local shoot = rivals.game { a = FAST, b = SLOWS, grid = tiny_grid, reward = rivals.rewards.shoot() }
      assert.is_number(shoot:train():value(1, 0, 0))
   end)

   it("offers the paper's eq. 9 transition only when asked", function()
      local exact = rivals.game { a = FAST, b = SLOWS, grid = tiny_grid, reward = chase }
      local paper = rivals.game { a = FAST, b = SLOWS, grid = tiny_grid, reward = chase, transition = "paper" }
      assert.are.equal("exact", exact:train():def().transition)
      assert.are.equal("paper", paper:train():def().transition)
      assert.is_true(abs(exact:train():value(1, 1, 1) - paper:train():value(1, 1, 1)) > 1e-6)
   end)

   it("rejects bad games with what and where", function()
      local function err(def)
         local ok, e = pcall(rivals.game, def)
         assert.is_false(ok)
         return e
      end
      local base = function(t)
         local d = { name = "g", a = FAST, b = SLOWS, grid = { radius = 3, nx = 4, ny = 4, ntheta = 4 }, discount = 0.9, reward = chase }
         for k, v in pairs(t) do d[k] = v end
         return d
      end
      assert.matches("expected a table", err(nil))
      assert.matches("rivals.game 'g': field 'grid.nx' must be an integer in %[2, 65536%] %(got %-3%)",
                     err(base { grid = { radius = 3, nx = -3, ny = 4, ntheta = 4 } }))
      assert.matches("field 'grid.ny' must be an integer", err(base { grid = { radius = 3, nx = 4, ny = 2.5, ntheta = 4 } }))
      assert.matches("field 'grid.ntheta' is missing", err(base { grid = { radius = 3, nx = 4, ny = 4 } }))
      assert.matches("field 'grid.radius' must be in %(0", err(base { grid = { radius = 0, nx = 4, ny = 4, ntheta = 4 } }))
      assert.matches("grid: unknown field \"nz\"", err(base { grid = { radius = 1, nx = 4, ny = 4, ntheta = 4, nz = 3 } }))
      assert.matches("field 'discount' must be a number in %[0, 1%) %(got 1%)", err(base { discount = 1 }))
      assert.matches("field 'discount' must be a number in %[0, 1%) %(got %-0.5%)", err(base { discount = -0.5 }))
      assert.matches("field 'discount' must be a number", err(base { discount = "0.9" }))
      assert.matches("field 'a' must be an action set %(got 3%)", err(base { a = 3 }))
      assert.matches("field 'reward' must be a function", err(base { reward = 3 }))
      assert.matches("field 'transition' must be \"exact\" or \"paper\"", err(base { transition = "eq9" }))
      assert.matches("unknown field \"rewrd\"", err(base { rewrd = chase }))
      -- tables that would not fit are refused before allocating, with their size
      local big = err(base { grid = { radius = 20, nx = 1000, ny = 1000, ntheta = 360 } })
      assert.matches("rivals.game 'g': OutOfMemory: grid 1000 x 1000 x 360 with 3 x 2 actions needs [%d.]+ GB for its tables, more than the", big)
      assert.matches("exceeds the limit of 2000000000 cells", err(base { grid = { radius = 20, nx = 4000, ny = 4000, ntheta = 720 } }))
      assert.matches("allowed", err(base { memory_limit = 1000, grid = { radius = 3, nx = 40, ny = 40, ntheta = 36 } }))
      -- segments of one game share one duration
      local slow2 = rivals.actionset { name = "S2", duration = 1.5, { dx = 1, dy = 0, dtheta = 0 } }
      assert.matches("action set 'S2' action 1 %('1'%): lasts 1.5 s but the game's segments last 1 s",
                     err(base { b = slow2 }))
   end)

   it("names the state and actions when the reward fails", function()
      local function train_err(reward)
         local g = rivals.game { name = "bad", a = FAST, b = SLOWS, grid = tiny_grid, reward = reward }
         local ok, e = pcall(g.train, g)
         assert.is_false(ok)
         return e
      end
      local e = train_err(function(s, s2, a, b) if a.name == "right" and b.name == "straight" then return 0 / 0 end return 1 end)
      assert.matches("rivals.game 'bad': reward %(.-game_spec.lua:%d+%) returned nan at state %(x=.-, y=.-, theta=.-%), actions FAST.right/SLOWS.straight", e)
      e = train_err(function() return nil end)
      assert.matches("reward %(.-%) failed at state %(x=%-2.25, y=%-2.4, theta=0%), actions FAST.left/SLOWS.left: reward returned nil %(a number is needed%)", e)
      e = train_err(function() return math.huge end)
      assert.matches("returned inf", e)
      e = train_err(function(s) if s.x > 0 then error("kaboom") end return 0 end)
      assert.matches("reward raised an error: .-game_spec.lua:%d+: kaboom", e)
      assert.matches("actions FAST.left/SLOWS.left", e)
      e = train_err(function() return "1" end)
      assert.matches("returned string", e)
   end)

   it("rejects bad training options", function()
      local function err(opts)
         local ok, e = pcall(game.train, game, opts)
         assert.is_false(ok)
         return e
      end
      assert.matches("train: field 'tolerance' must be in %[0", err({ tolerance = -1 }))
      assert.matches("field 'tolerance' must be a finite number", err({ tolerance = "x" }))
      assert.matches("field 'max_sweeps' must be an integer >= 1 %(got 0%)", err({ max_sweeps = 0 }))
      assert.matches("field 'threads' must be an integer in %[0, 1024%]", err({ threads = -1 }))
      assert.matches("field 'solver' must be \"fast\" or \"glpk\" %(got \"cplex\"%)", err({ solver = "cplex" }))
      assert.matches("field 'scheme' must be \"pi\" or \"vi\"", err({ scheme = "newton" }))
      assert.matches("field 'progress' must be true, false or a function", err({ progress = 3 }))
      assert.matches("field 'gauss_seidel' must be a boolean", err({ gauss_seidel = 1 }))
      assert.matches("unknown field \"tol\"", err({ tol = 1 }))
      assert.matches("options must be a table", err(5))
   end)
end)

describe("pose helpers", function()
   it("compose world poses and the pair state as the transition says", function()
      local rng = rivals.rng(5)
      for _ = 1, 200 do
         local A = { x = rng:uniform() * 10, y = rng:uniform() * 10, phi = rng:uniform() * 6 }
         local B = { x = rng:uniform() * 10, y = rng:uniform() * 10, phi = rng:uniform() * 6 }
         local a = { dx = rng:uniform(), dy = rng:uniform() - 0.5, dtheta = rng:uniform() - 0.5 }
         local b = { dx = rng:uniform(), dy = rng:uniform() - 0.5, dtheta = rng:uniform() - 0.5 }
         local s = rivals.pair_state(A, B)
         local s2 = rivals.transition(s, a, b)
         local w = rivals.pair_state(rivals.compose(A, a), rivals.compose(B, b))
         assert.is_true(abs(s2.x - w.x) < 1e-9 and abs(s2.y - w.y) < 1e-9)
         assert.is_true(abs((s2.theta - w.theta + pi) % (2 * pi) - pi) < 1e-12)
         local mine = transition(s, a, b)
         assert.is_true(abs(mine.x - s2.x) < 1e-12 and abs(mine.y - s2.y) < 1e-12)
      end
   end)
end)
