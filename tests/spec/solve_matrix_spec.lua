-- solve_matrix_spec.lua - rivals.solve_matrix and rivals.exploitability:
-- known games with exact answers, random games checked by optimality with
-- an exploitability computed here (not by the module), both solvers, and
-- every error path.

local rivals = require("rivals")

local SOLVERS = { "fast", "glpk" }

local function max_abs(R)
   local s = 0
   for _, row in ipairs(R) do
      for _, a in ipairs(row) do s = math.max(s, math.abs(a)) end
   end
   return s
end

-- ex = v - min_b sum_a pA[a] R[a][b],  ey = max_a sum_b R[a][b] pB[b] - v
local function exploit(R, pA, pB, v)
   local n, m = #R, #R[1]
   local lo, hi = math.huge, -math.huge
   for b = 1, m do
      local s = 0
      for a = 1, n do s = s + pA[a] * R[a][b] end
      lo = math.min(lo, s)
   end
   for a = 1, n do
      local s = 0
      for b = 1, m do s = s + R[a][b] * pB[b] end
      hi = math.max(hi, s)
   end
   return v - lo, hi - v
end

local function assert_distribution(p, len)
   assert.are.equal(len, #p)
   local s = 0
   for i = 1, len do
      assert.is_true(p[i] >= 0 and p[i] <= 1, "p[" .. i .. "] = " .. tostring(p[i]))
      s = s + p[i]
   end
   assert.is_true(math.abs(s - 1) <= 1e-12, "sum = " .. s)
end

local function assert_optimal(R, v, pA, pB)
   assert_distribution(pA, #R)
   assert_distribution(pB, #R[1])
   local ex, ey = exploit(R, pA, pB, v)
   local tol = 1e-9 * max_abs(R)
   assert.is_true(ex <= tol and ey <= tol, ("exploitable: ex %g, ey %g"):format(ex, ey))
end

local function assert_near(expected, got, tol, what)
   assert.is_true(math.abs(expected - got) <= tol,
                  ("%s: expected %.17g, got %.17g"):format(what or "value", expected, got))
end

local function assert_vector(expected, got, tol, what)
   assert.are.equal(#expected, #got)
   for i = 1, #expected do assert_near(expected[i], got[i], tol, what .. "[" .. i .. "]") end
end

local known = {
   { name = "rock-paper-scissors", R = { { 0, -1, 1 }, { 1, 0, -1 }, { -1, 1, 0 } },
     v = 0, pA = { 1 / 3, 1 / 3, 1 / 3 }, pB = { 1 / 3, 1 / 3, 1 / 3 } },
   { name = "matching pennies", R = { { 1, -1 }, { -1, 1 } },
     v = 0, pA = { 0.5, 0.5 }, pB = { 0.5, 0.5 } },
   { name = "biased rock-paper-scissors",
     R = { { 0, -.25, .5 }, { .25, 0, -.05 }, { -.5, .05, 0 } },
     v = 0, pA = { 1 / 16, 10 / 16, 5 / 16 }, pB = { 1 / 16, 10 / 16, 5 / 16 } },
   { name = "a pure game", R = { { 2, 1, 5 }, { -3, -4, -2 } },
     v = 1, pA = { 1, 0 }, pB = { 0, 1, 0 } },
   { name = "a 4 x 3 game of value 1/9",
     R = { { 0, 1, -1 }, { -1, 0, 1 }, { 1, -1, 0 }, { 1, -1, 1 } }, v = 1 / 9 },
   { name = "1 x 1", R = { { -2.5 } }, v = -2.5, pA = { 1 }, pB = { 1 } },
   { name = "1 x 3", R = { { 3, -1, 2 } }, v = -1, pA = { 1 }, pB = { 0, 1, 0 } },
   { name = "3 x 1", R = { { 3 }, { -1 }, { 2 } }, v = 3, pA = { 1, 0, 0 }, pB = { 1 } },
   { name = "integer entries", R = { { 3, -1 }, { -2, 4 } },
     v = 1, pA = { 0.6, 0.4 }, pB = { 0.5, 0.5 } },
}

describe("rivals.solve_matrix", function()
   for _, solver in ipairs(SOLVERS) do
      describe("with solver " .. solver, function()
         for _, g in ipairs(known) do
            it("solves " .. g.name, function()
               local v, pA, pB = rivals.solve_matrix(g.R, { solver = solver })
               assert_near(g.v, v, 1e-12)
               assert_optimal(g.R, v, pA, pB)
               if g.pA then assert_vector(g.pA, pA, 1e-12, "pA") end
               if g.pB then assert_vector(g.pB, pB, 1e-12, "pB") end
            end)
         end

         it("solves random games optimally", function()
            math.randomseed(1234)
            for t = 1, 400 do
               local n, m = math.random(1, 12), math.random(1, 12)
               local R = {}
               for a = 1, n do
                  R[a] = {}
                  for b = 1, m do
                     -- every third game has small integer entries (ties)
                     R[a][b] = t % 3 == 0 and math.random(-2, 2) or (2 * math.random() - 1) * 10
                  end
               end
               local v, pA, pB = rivals.solve_matrix(R, { solver = solver })
               assert_optimal(R, v, pA, pB)
            end
         end)
      end)
   end

   it("uses the fast solver by default and both solvers agree", function()
      math.randomseed(99)
      for _ = 1, 200 do
         local n, m = math.random(1, 9), math.random(1, 9)
         local R = {}
         for a = 1, n do
            R[a] = {}
            for b = 1, m do R[a][b] = math.random(-3, 3) + 0.5 * math.random() end
         end
         local v1 = rivals.solve_matrix(R)
         local v2 = rivals.solve_matrix(R, {})
         local v3 = rivals.solve_matrix(R, { solver = "glpk" })
         assert.are.equal(v1, v2)
         assert_near(v3, v1, 1e-9 * max_abs(R))
      end
   end)

   it("solves games up to 1024 actions a side", function()
      local R = {}
      for a = 1, 1024 do R[a] = { a % 7 - 3 } end
      local v, pA, pB = rivals.solve_matrix(R)
      assert.are.equal(3, v)
      assert_optimal(R, v, pA, pB)
      local big = {}
      math.randomseed(5)
      for a = 1, 40 do
         big[a] = {}
         for b = 1, 40 do big[a][b] = math.random() end
      end
      for _, solver in ipairs(SOLVERS) do
         local v2, qA, qB = rivals.solve_matrix(big, { solver = solver })
         assert_optimal(big, v2, qA, qB)
      end
   end)

   describe("rejects bad input", function()
      local function fails(pattern, ...)
         local ok, msg = pcall(rivals.solve_matrix, ...)
         assert.is_false(ok)
         assert.is_truthy(msg:find(pattern, 1, true), "message: " .. tostring(msg))
      end

      it("R that is not a table of rows", function()
         fails("rivals.solve_matrix: R must be a non-empty table of rows (got number)", 3)
         fails("rivals.solve_matrix: R must be a non-empty table of rows (got nil)")
         fails("rivals.solve_matrix: R must be a non-empty table of rows (got an empty table)", {})
         fails("rivals.solve_matrix: R[1] must be a table of numbers (got number)", { 1, 2 })
         fails("rivals.solve_matrix: R[2] must be a table of numbers (got string)", { { 1 }, "x" })
      end)

      it("empty and ragged rows", function()
         fails("rivals.solve_matrix: row 1 is empty", { {} })
         fails("rivals.solve_matrix: row 3 has 2 entries, row 1 has 3",
               { { 1, 2, 3 }, { 4, 5, 6 }, { 7, 8 } })
         fails("rivals.solve_matrix: row 2 has 1 entry, row 1 has 2", { { 1, 2 }, { 3 } })
      end)

      it("entries that are not finite numbers", function()
         fails("rivals.solve_matrix: R[2][3] must be a finite number (got nan)",
               { { 1, 2, 3 }, { 4, 5, 0 / 0 } })
         fails("rivals.solve_matrix: R[1][1] must be a finite number (got inf)", { { math.huge } })
         fails("rivals.solve_matrix: R[1][2] must be a finite number (got -inf)",
               { { 1, -math.huge } })
         fails("rivals.solve_matrix: R[1][2] must be a finite number (got string)", { { 1, "2" } })
         fails("rivals.solve_matrix: R[2][1] must be a finite number (got boolean)",
               { { 1 }, { true } })
      end)

      it("games that are too large", function()
         local R = {}
         for a = 1, 1025 do R[a] = { 0 } end
         fails("rivals.solve_matrix: a game of 1025 x 1 is too large (at most 1024 x 1024)", R)
         local row = {}
         for b = 1, 2000 do row[b] = 0 end
         fails("rivals.solve_matrix: a game of 1 x 2000 is too large", { row })
      end)

      it("bad options", function()
         fails("rivals.solve_matrix: options must be a table (got string)", { { 1 } }, "glpk")
         fails([[rivals.solve_matrix: field 'solver' must be "fast" or "glpk" (got "simplex")]],
               { { 1 } }, { solver = "simplex" })
         fails("rivals.solve_matrix: field 'solver' must be a string (got number)", { { 1 } },
               { solver = 1 })
      end)
   end)
end)

describe("rivals.exploitability", function()
   local R = { { 1, -1 }, { -1, 1 } }

   it("is what each opponent gains by deviating", function()
      local ex, ey = rivals.exploitability(R, { 1, 0 }, { 0.5, 0.5 }, 0)
      assert.are.equal(1, ex)
      assert.are.equal(0, ey)
      ex, ey = rivals.exploitability(R, { 0.5, 0.5 }, { 0.5, 0.5 }, 0.25)
      assert.are.equal(0.25, ex)
      assert.are.equal(-0.25, ey)
   end)

   it("agrees with a computation in Lua on solved games", function()
      math.randomseed(7)
      for _ = 1, 50 do
         local n, m = math.random(1, 6), math.random(1, 6)
         local G = {}
         for a = 1, n do
            G[a] = {}
            for b = 1, m do G[a][b] = math.random() - 0.5 end
         end
         local v, pA, pB = rivals.solve_matrix(G)
         local ex, ey = rivals.exploitability(G, pA, pB, v)
         local lx, ly = exploit(G, pA, pB, v)
         assert_near(lx, ex, 1e-14, "ex")
         assert_near(ly, ey, 1e-14, "ey")
      end
   end)

   it("rejects bad input", function()
      local function fails(pattern, ...)
         local ok, msg = pcall(rivals.exploitability, ...)
         assert.is_false(ok)
         assert.is_truthy(msg:find(pattern, 1, true), "message: " .. tostring(msg))
      end
      fails("rivals.exploitability: R must be a non-empty table of rows (got nil)")
      fails("rivals.exploitability: pA must be a table of 2 numbers (got nil)", R)
      fails("rivals.exploitability: pA has 3 entries, R needs 2", R, { 1, 0, 0 }, { 1, 0 }, 0)
      fails("rivals.exploitability: pB has 1 entry, R needs 2", R, { 1, 0 }, { 1 }, 0)
      fails("rivals.exploitability: pB[2] must be a finite number (got nan)", R, { 1, 0 },
            { 1, 0 / 0 }, 0)
      fails("rivals.exploitability: v must be a finite number (got inf)", R, { 1, 0 }, { 1, 0 },
            math.huge)
      fails("number expected, got string", R, { 1, 0 }, { 1, 0 }, "x")
   end)
end)
