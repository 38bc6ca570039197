-- General finite Markov games from Lua (DESIGN §2): values against a
-- brute-force iteration written here, terminal mass, strategies, and every
-- error path of rivals.markov.

local rivals = require("rivals")
local abs = math.abs

-- exact value of a 2 x 2 game: saddle point or the mixed closed form
local function value2(q)
   local a, b, c, d = q[1][1], q[1][2], q[2][1], q[2][2]
   local lower = math.max(math.min(a, b), math.min(c, d))
   local upper = math.min(math.max(a, c), math.max(b, d))
   if lower == upper then return lower end
   return (a * d - b * c) / (a + d - b - c)
end

local function random_game(rng, n)
   local R, T = {}, {}
   for s = 1, n do
      R[s], T[s] = {}, {}
      for a = 1, 2 do
         R[s][a], T[s][a] = {}, {}
         for b = 1, 2 do
            R[s][a][b] = rng:uniform() * 2 - 1
            local succ, left = {}, 1
            for _ = 1, 1 + math.floor(rng:uniform() * 3) do
               local p = left * rng:uniform()
               succ[#succ + 1] = { 1 + math.floor(rng:uniform() * n), p }
               left = left - p
            end
            T[s][a][b] = succ
         end
      end
   end
   return R, T
end

local function brute(R, T, n, gamma)
   local V = {}
   for s = 1, n do V[s] = 0 end
   for _ = 1, 20000 do
      local W, d = {}, 0
      for s = 1, n do
         local q = {}
         for a = 1, 2 do
            q[a] = {}
            for b = 1, 2 do
               local acc = 0
               for _, e in ipairs(T[s][a][b]) do acc = acc + e[2] * V[e[1]] end
               q[a][b] = R[s][a][b] + gamma * acc
            end
         end
         W[s] = value2(q)
         d = math.max(d, abs(W[s] - V[s]))
      end
      V = W
      if d < 1e-14 then break end
   end
   return V
end

describe("rivals.markov", function()
   it("matches a brute-force value iteration on random games", function()
      local rng = rivals.rng(99)
      for trial = 1, 20 do
         local n = 2 + trial % 5
         local gamma = ({ 0.5, 0.9, 0.95 })[trial % 3 + 1]
         local R, T = random_game(rng, n)
         local g = rivals.markov {
            states = n, actions = { 2, 2 }, discount = gamma,
            transition = function(s, a, b) return T[s][a][b] end,
            reward = function(s, a, b) return R[s][a][b] end,
         }
         local ref = brute(R, T, n, gamma)
         for _, opts in ipairs({ {}, { scheme = "vi" }, { solver = "glpk" }, { gauss_seidel = true } }) do
            opts.tolerance = 1e-12
            opts.max_sweeps = 100000
            local m = g:train(opts)
            assert.is_true(m:info().converged)
            for s = 1, n do
               assert.is_true(abs(m:value(s) - ref[s]) < 1e-9, ("trial %d state %d"):format(trial, s))
            end
            local v, pA, pB = m:strategy(1)
            assert.are.equal(2, #pA); assert.are.equal(2, #pB)
            assert.is_true(abs(v - m:value(1)) < 1e-9)
         end
      end
   end)

   it("ends the game with the missing probability mass", function()
      -- matching pennies once, then a state paying 1 forever, reached w.p. 1/2
      local g = rivals.markov {
         states = 2, actions = { 2, 2 }, discount = 0.8,
         transition = function(s) if s == 1 then return { { 2, 0.5 } } end return { { 2, 1 } } end,
         reward = function(s, a, b) if s == 2 then return 1 end return a == b and 1 or -1 end,
      }
      local m = g:train { tolerance = 1e-13 }
      assert.is_true(abs(m:value(2) - 5) < 1e-10)
      assert.is_true(abs(m:value(1) - 0.8 * 0.5 * 5) < 1e-10)
      local _, pA, pB = m:strategy(1)
      assert.is_true(abs(pA[1] - 0.5) < 1e-12 and abs(pB[2] - 0.5) < 1e-12)
      -- no successors at all: the game ends after the reward
      local one = rivals.markov { states = 1, actions = { 1, 1 }, transition = function() return {} end,
                                  reward = function() return 3 end }
      assert.are.equal(3, one:train():value(1))
   end)

   it("rejects bad games with what and where", function()
      local function err(def)
         local ok, e = pcall(rivals.markov, def)
         assert.is_false(ok)
         return e
      end
      local function base(t)
         local d = { states = 3, actions = { 2, 2 }, discount = 0.9,
                     transition = function() return { { 1, 1 } } end, reward = function() return 0 end }
         for k, v in pairs(t) do d[k] = v end
         return d
      end
      assert.matches("expected a table", err(7))
      assert.matches("field 'states' must be an integer >= 1 %(got 0%)", err(base { states = 0 }))
      assert.matches("field 'states' must be an integer", err(base { states = 1.5 }))
      assert.matches("field 'actions' must be { na, nb }", err(base { actions = { 2 } }))
      assert.matches("field 'actions' must be { na, nb } with integers in %[1, 1024%] %(got { 0, 2 }%)", err(base { actions = { 0, 2 } }))
      assert.matches("field 'discount' must be a number in %[0, 1%) %(got 1.5%)", err(base { discount = 1.5 }))
      assert.matches("field 'transition' must be a function", err(base { transition = {} }))
      assert.matches("field 'reward' must be a function", err(base { reward = 1 }))
      assert.matches("unknown field \"rewards\"", err(base { rewards = 1 }))
      assert.matches("transition%(1, 1, 1%): successor 1 has state 4, out of range 1..3",
                     err(base { transition = function() return { { 4, 1 } } end }))
      assert.matches("transition%(1, 1, 1%): successor 1 has state 0, out of range",
                     err(base { transition = function() return { { 0, 1 } } end }))
      assert.matches("successor 2 has probability %-0.2 %(must be a number >= 0%)",
                     err(base { transition = function() return { { 1, 0.5 }, { 2, -0.2 } } end }))
      assert.matches("probability nan",
                     err(base { transition = function() return { { 1, 0 / 0 } } end }))
      assert.matches("transition%(2, 1, 2%): probabilities sum to 1.1[%d]*, more than 1",
                     err(base { transition = function(s, a, b)
                        if s == 2 and b == 2 then return { { 1, 0.6 }, { 2, 0.5 } } end
                        return { { 1, 1 } } end }))
      assert.matches("transition%(1, 1, 1%) returned number %(a list of {state, probability} is needed%)",
                     err(base { transition = function() return 1 end }))
      assert.matches("successor 1 must be a table", err(base { transition = function() return { 3 } end }))
      assert.matches("reward%(1, 1, 1%) returned nil", err(base { reward = function() end }))
      assert.matches("reward%(1, 1, 1%) returned inf", err(base { reward = function() return 1 / 0 end }))
      assert.matches("reward%(3, 2, 1%) raised an error: .*bad state",
                     err(base { reward = function(s, a, b) if s == 3 and a == 2 then error("bad state") end return 0 end }))
      assert.matches("transition%(1, 1, 1%) raised an error: .*nope",
                     err(base { transition = function() error("nope") end }))
   end)

   it("solves Littman's soccer, whose values are antisymmetric under the mirror image", function()
      local root = os.getenv("RIVALS_ROOT") or "."
      local soccer = assert(loadfile(root .. "/examples/soccer.lua"))("--lib")
      local g = soccer.game(0.9)
      local m = g:train { tolerance = 1e-11 }
      local glpk = g:train { tolerance = 1e-11, solver = "glpk" }
      local mixed = 0
      for s = 1, #soccer.states do
         local v = m:value(s)
         assert.is_true(v >= -1 and v <= 1)
         assert.is_true(abs(v + m:value(soccer.mirror(s))) < 1e-9, "state " .. s)
         assert.is_true(abs(v - glpk:value(s)) < 1e-9)
         local _, pA = m:strategy(s)
         if math.max(table.unpack(pA)) < 0.99 then mixed = mixed + 1 end
      end
      assert.is_true(mixed > 0) -- some states call for mixing
   end)

   it("rejects bad states and options", function()
      local g = rivals.markov { states = 2, actions = { 1, 1 }, transition = function() return {} end,
                                reward = function() return 1 end }
      local m = g:train()
      assert.has_error(function() m:value(3) end, "rivals.markov: state 3 is out of range 1..2")
      assert.has_error(function() m:strategy(0) end, "rivals.markov: state 0 is out of range 1..2")
      local ok, e = pcall(g.train, g, { solver = "x" })
      assert.is_false(ok)
      assert.matches("field 'solver' must be \"fast\" or \"glpk\"", e)
      ok, e = pcall(g.train, g, { nonsense = 1 })
      assert.is_false(ok)
      assert.matches("unknown field \"nonsense\"", e)
   end)
end)
