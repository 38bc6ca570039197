--- examples/soccer.lua - Littman's soccer (ICML 1994) as a general finite
-- Markov game: rivals.markov with 760 states and 5 x 5 actions.
--
--   lua5.4 examples/soccer.lua
--
-- A 4 x 5 field; A and B stand on different cells and one of them has the
-- ball.  Each picks N, S, E, W or stand; the two moves happen in random
-- order (1/2 each).  A move onto the other player's cell does not happen,
-- and if the mover had the ball it goes to the player standing there.  A
-- carrying the ball off the left edge in the two middle rows scores (+1), B
-- off the right edge scores (-1); a goal ends the game, so V is A's
-- discounted chance of scoring first minus B's.  Any other move off the
-- field is a stand.  Littman's version restarts after a goal; here the
-- missing probability mass ends the game (DESIGN §2).
--
-- loadfile("examples/soccer.lua")("--lib") returns the game's definition
-- helpers instead of running it.

local here = debug.getinfo(1, "S").source:match("^@(.*)/[^/]*$") or "."
if not pcall(require, "rivals") then dofile(here .. "/../scripts/bootstrap.lua") end -- this checkout's rivals
local rivals = require("rivals")

local ROWS, COLS = 4, 5
local MOVES = { { -1, 0, "N" }, { 1, 0, "S" }, { 0, 1, "E" }, { 0, -1, "W" }, { 0, 0, "stand" } }

-- states 1..760: A's cell, B's cell (different), who has the ball
local states, index = {}, {}
for a = 0, ROWS * COLS - 1 do
   for b = 0, ROWS * COLS - 1 do
      if a ~= b then
         for ball = 1, 2 do
            states[#states + 1] = { a = a, b = b, ball = ball }
            index[(a * 20 + b) * 2 + ball] = #states
         end
      end
   end
end
local function id(a, b, ball) return index[(a * 20 + b) * 2 + ball] end

-- one player's move: returns the new state or a goal (+1 A, -1 B)
local function step(st, who, move)
   local me, other = who == 1 and st.a or st.b, who == 1 and st.b or st.a
   local r, c = me // COLS, me % COLS
   local nr, nc = r + MOVES[move][1], c + MOVES[move][2]
   local has = st.ball == who
   if nc < 0 or nc >= COLS or nr < 0 or nr >= ROWS then
      if has and (nr == 1 or nr == 2) and nr == r then
         if who == 1 and nc < 0 then return nil, 1 end
         if who == 2 and nc >= COLS then return nil, -1 end
      end
      return st, 0
   end
   local target = nr * COLS + nc
   if target == other then
      if has then return { a = st.a, b = st.b, ball = 3 - who }, 0 end
      return st, 0
   end
   if who == 1 then return { a = target, b = st.b, ball = st.ball }, 0 end
   return { a = st.a, b = target, ball = st.ball }, 0
end

-- both orders; successors and the expected reward
local function outcome(s, ma, mb)
   local succ, reward = {}, 0
   for _, order in ipairs({ { 1, 2 }, { 2, 1 } }) do
      local st, r = states[s], 0
      for _, who in ipairs(order) do
         st, r = step(st, who, who == 1 and ma or mb)
         if not st then break end
      end
      if st then
         local k = id(st.a, st.b, st.ball)
         succ[k] = (succ[k] or 0) + 0.5
      else
         reward = reward + 0.5 * r
      end
   end
   local list = {}
   for k, p in pairs(succ) do list[#list + 1] = { k, p } end
   table.sort(list, function(x, y) return x[1] < y[1] end)
   return list, reward
end

local function game(discount)
   return rivals.markov {
      states = #states, actions = { 5, 5 }, discount = discount or 0.9,
      transition = function(s, a, b) return (outcome(s, a, b)) end,
      reward = function(s, a, b) return select(2, outcome(s, a, b)) end,
   }
end

-- the mirror image: left-right flipped, players and ball swapped
local function mirror(s)
   local st = states[s]
   local function flip(cell) return (cell // COLS) * COLS + (COLS - 1 - cell % COLS) end
   return id(flip(st.b), flip(st.a), 3 - st.ball)
end

local lib = { game = game, states = states, id = id, mirror = mirror, moves = MOVES, cols = COLS }
if ... == "--lib" then return lib end

-- run: train, print the start positions (Littman: A at row 1 col 3, B at row 2 col 1)
local g = game(0.9)
local m = g:train { tolerance = 1e-10, progress = false }
local info = m:info()
print(("soccer: %d states, 5 x 5 actions; %d sweeps (+%d evaluation), residual %.1e, %.3f s"):format(
   #states, info.sweeps, info.eval_sweeps, info.residual, info.train_seconds))
local mixed = 0
for s = 1, #states do
   local _, pA, pB = m:strategy(s)
   if math.max(table.unpack(pA)) < 0.999 or math.max(table.unpack(pB)) < 0.999 then mixed = mixed + 1 end
end
print(("%d of %d states call for a mixed strategy"):format(mixed, #states))
for _, ball in ipairs({ 1, 2 }) do
   local s = id(1 * COLS + 3, 2 * COLS + 1, ball)
   local v, pA, pB = m:strategy(s)
   local function show(p)
      local t = {}
      for i, x in ipairs(p) do t[i] = ("%s %.3f"):format(MOVES[i][3], x) end
      return table.concat(t, ", ")
   end
   print(("start, %s has the ball: V = %+.4f"):format(ball == 1 and "A" or "B", v))
   print("  A: " .. show(pA))
   print("  B: " .. show(pB))
end
