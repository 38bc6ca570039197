-- Model files from Lua: model:save and rivals.load round trips (values,
-- strategies, action sets, training info), rewards kept for games whose
-- reward is a Lua function, and nil, message for every bad file.

local rivals = require("rivals")
local abs, sqrt = math.abs, math.sqrt

local dir = os.tmpname()
os.remove(dir)
assert(os.execute("mkdir -p '" .. dir .. "'"))
local function path(name) return dir .. "/" .. name end

local function read(p)
   local f = assert(io.open(p, "rb"))
   local s = f:read("a")
   f:close()
   return s
end
local function write(p, s)
   local f = assert(io.open(p, "wb"))
   f:write(s)
   f:close()
end

local A = rivals.actionset { name = "JOY",
   { name = "left", dx = 1.3, dy = 0.4, dtheta = 0.5 },
   { name = "straight", dx = 1.5, dy = 0, dtheta = 0 },
   { name = "right", dx = 1.3, dy = -0.4, dtheta = -0.5 } }
local B = rivals.actionset { name = "SLOW",
   { name = "left", dx = 0.4, dy = 0.1, dtheta = 0.7 },
   { name = "right", dx = 0.4, dy = -0.1, dtheta = -0.7 } }
local grid = { radius = 6, nx = 8, ny = 7, ntheta = 6 }
local function chase(s, s2) return sqrt(s.x ^ 2 + s.y ^ 2) - sqrt(s2.x ^ 2 + s2.y ^ 2) end

describe("model files", function()
   local game = rivals.game { name = "chase", a = A, b = B, grid = grid, discount = 0.85, reward = chase }
   local model = game:train { tolerance = 1e-9 }

   it("round-trip everything needed to use the model without the script", function()
      assert.is_true(model:save(path("chase.rvm")))
      local m = assert(rivals.load(path("chase.rvm")))
      local d, d0 = m:def(), model:def()
      assert.is_true(d0.has_reward_function)
      d0.has_reward_function = false
      assert.are.same(d0, d)
      assert.are.equal("chase", d.name)
      assert.are.same({ radius = 6, nx = 8, ny = 7, ntheta = 6 }, d.grid)
      assert.are.equal(0.85, d.discount)
      assert.are.equal("JOY", d.a.name)
      assert.are.equal("straight", d.a.moves[2].name)
      assert.are.equal(1.5, d.a.moves[2].dx)
      assert.are.equal(-0.7, d.b.moves[2].dtheta)
      assert.is_true(d.has_rewards)
      assert.is_false(d.has_reward_function)
      assert.are.same(model:cell_values(), m:cell_values())
      local i, i0 = m:info(), model:info()
      assert.are.equal(i0.sweeps, i.sweeps)
      assert.are.equal(i0.residual, i.residual)
      assert.are.equal(i0.compile_seconds, i.compile_seconds)
      assert.is_true(i.converged)
      -- values everywhere; strategies at cell centres equal the live model's
      -- (the loaded one interpolates the stored rewards between centres)
      assert.are.equal(model:value(1.1, -2.3, 4), m:value(1.1, -2.3, 4))
      local cx, cy = -6 + 1.5 * 12 / 8, -6 + 2.5 * 12 / 7
      local v0, pa0, pb0 = model:strategy(cx, cy, 2 * math.pi / 6)
      local v1, pa1, pb1 = m:strategy(cx, cy, 2 * math.pi / 6)
      assert.is_true(abs(v0 - v1) < 1e-12)
      for k = 1, 3 do assert.is_true(abs(pa0[k] - pa1[k]) < 1e-9) end
      for k = 1, 2 do assert.is_true(abs(pb0[k] - pb1[k]) < 1e-9) end
      -- the action sets come back as action sets
      local sa, sb = m:actionsets()
      assert.are.equal("JOY", sa.name)
      assert.are.same({ "left", "right" }, sb:names())
      local a, b = m:sample(1, 1, 1, rivals.rng(3))
      assert.are.equal("JOY", a.set); assert.are.equal("SLOW", b.set)
   end)

   it("takes the action sets it was trained with, and refuses others", function()
      local m = assert(rivals.load(path("chase.rvm"), { a = A, b = B }))
      local sa, sb = m:actionsets()
      assert.are.equal(A, sa); assert.are.equal(B, sb)
      local other = rivals.actionset { name = "JOY", { name = "left", dx = 1, dy = 0, dtheta = 0 } }
      local ok, e = pcall(rivals.load, path("chase.rvm"), { a = other, b = B })
      assert.is_false(ok)
      assert.matches("model:bind: set a is 'JOY' with 1 actions; the model's is 'JOY' with 3", e)
      local moved = rivals.actionset { name = "SLOW",
         { name = "left", dx = 0.4, dy = 0.1, dtheta = 0.7 }, { name = "right", dx = 0.5, dy = -0.1, dtheta = -0.7 } }
      ok, e = pcall(rivals.load, path("chase.rvm"), { a = A, b = moved })
      assert.is_false(ok)
      assert.matches("set b action 2 %('right'%) differs from the model's", e)
      ok, e = pcall(rivals.load, path("chase.rvm"), { sets = 1 })
      assert.is_false(ok)
      assert.matches("unknown field \"sets\"", e)
   end)

   it("reattaches a reward function on load for exact runtime strategies", function()
      assert.is_true(model:save(path("nor.rvm"), false))
      local bare = assert(rivals.load(path("nor.rvm")))
      assert.is_false(bare:def().has_rewards)
      local ok, e = pcall(bare.strategy, bare, 1, 1, 1)
      assert.is_false(ok)
      assert.matches("has no reward", e)
      local m = assert(rivals.load(path("nor.rvm"), { reward = chase }))
      local v0, pa0 = model:strategy(1.234, -0.5, 3)
      local v1, pa1 = m:strategy(1.234, -0.5, 3)
      assert.is_true(abs(v0 - v1) < 1e-12)
      assert.are.same(pa0, pa1)
      assert.has_error(function() rivals.load(path("nor.rvm"), { reward = 3 }) end,
                       "rivals.load: opts.reward must be a function (got 3)")
   end)

   it("keeps builtin rewards without a table", function()
      local g = rivals.game { name = "spring", a = A, b = B, grid = grid, reward = rivals.rewards.spring(3) }
      local m0 = g:train()
      assert.is_true(m0:save(path("spring.rvm")))
      local m = assert(rivals.load(path("spring.rvm")))
      assert.are.equal("spring", m:def().builtin)
      assert.are.equal(3, m:def().builtin_param)
      assert.is_false(m:def().has_rewards)
      assert.are.equal((m0:strategy(2.2, 1.1, 0.3)), (m:strategy(2.2, 1.1, 0.3)))
      -- and the file is small: no reward table
      assert.is_true(#read(path("spring.rvm")) < #read(path("chase.rvm")))
   end)

   it("returns nil and a message for missing, foreign, truncated and corrupted files", function()
      local m, e = rivals.load(path("nothing.rvm"))
      assert.is_nil(m)
      assert.matches("cannot open '.-nothing.rvm'", e)
      write(path("foreign.rvm"), "HIERARCHY\nROOT Hips\n{\n")
      m, e = rivals.load(path("foreign.rvm"))
      assert.is_nil(m)
      assert.matches("is not a rivals model file", e)
      local good = read(path("chase.rvm"))
      for _, n in ipairs({ 0, 10, 47, 48, 60, #good // 2, #good - 1 }) do
         write(path("cut.rvm"), good:sub(1, n))
         m, e = rivals.load(path("cut.rvm"))
         assert.is_nil(m, "truncated to " .. n)
         assert.is_string(e)
      end
      for _, at in ipairs({ 9, 20, 33, 45, 49, #good // 3, #good - 3 }) do
         local b = good:byte(at)
         write(path("bad.rvm"), good:sub(1, at - 1) .. string.char(b ~ 0x10) .. good:sub(at + 1))
         m, e = rivals.load(path("bad.rvm"))
         assert.is_nil(m, "byte " .. at)
         assert.matches("not a valid model file", e)
      end
      m, e = rivals.load(dir)
      assert.is_nil(m)
      assert.matches("not a regular file", e)
      assert.has_error(function() rivals.load(3) end, "rivals.load: path must be a string (got 3)")
   end)

   it("never leaves a half-written file", function()
      local ok, e = model:save(path("no/such/dir/m.rvm"))
      assert.is_nil(ok)
      assert.matches("cannot write", e)
      -- an existing file is replaced whole
      write(path("over.rvm"), "old")
      assert.is_true(model:save(path("over.rvm")))
      assert.is_truthy(rivals.load(path("over.rvm")))
      local names = io.popen("ls '" .. dir .. "'"):read("a")
      assert.is_nil(names:find("tmp%-"))
   end)
end)
