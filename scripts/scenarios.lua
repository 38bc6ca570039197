--- scripts/scenarios.lua - the paper's scenarios, reproduced and measured:
-- 100 seeded random starts per case (distances 5-15 m, random headings) on
-- the paper's grid, printed as a Markdown table.
--
--   lua5.4 scripts/scenarios.lua [--runs N] [--out DIR] [--quick]
--
-- Models are cached in DIR/cache (default out/scenarios/cache).  Capture
-- radius 0.5 m.  Cases: chase 1 on 1 (capture within 30 s), one JOY against
-- 1/2/4/8 SLOW (all caught within 120 s, target switches), 1/2/4 SLOW
-- chasers against one MARCH (within 60 s), spring with one breaker and four
-- keepers (distance error over time), and a shoot duel (hits, winner).

local here = debug.getinfo(1, "S").source:match("^@(.*)/[^/]*$") or "."
if not pcall(require, "rivals") then dofile(here .. "/bootstrap.lua") end -- this checkout's rivals
local rivals = require("rivals")
local C = dofile(here .. "/games/common.lua")
local fmt = string.format

local opts = C.args(arg, { out = "out/scenarios" })
local runs = opts.runs or 100
local grid = opts.quick and { radius = 20, nx = 20, ny = 20, ntheta = 18 } or C.GRID
local CAPTURE = 0.5
local models = {}
local function model(kind, a, b, extra)
   local key = kind .. a .. b
   if not models[key] then
      local sa, sb = C.set(a, opts), C.set(b, opts)
      local m, how = C.model(kind, sa, sb, { grid = grid, cache = opts.cache, no_cache = opts.no_cache, d = extra })
      io.stderr:write(fmt("%s %s vs %s: %s\n", kind, a, b, how))
      models[key] = m
   end
   return models[key]
end

-- na chasers and nb evaders from seed: team A near the origin (within
-- 1.5 m), team B 5-15 m away in random directions; random headings.
local function starts(seed, na, nb)
   local rng = rivals.rng(seed)
   local A, B = {}, C.ring(rng, nb, 5, 15)
   for i = 1, na do
      local r = na == 1 and 0 or 1.5 * rng:uniform()
      local a = 2 * math.pi * rng:uniform()
      A[i] = { x = r * math.cos(a), y = r * math.sin(a), phi = 2 * math.pi * rng:uniform() - math.pi }
   end
   return A, B
end

local function chars(A, B, sa, sb)
   local t = {}
   for _, p in ipairs(A) do t[#t + 1] = { team = "A", set = sa, x = p.x, y = p.y, phi = p.phi } end
   for _, p in ipairs(B) do t[#t + 1] = { team = "B", set = sb, x = p.x, y = p.y, phi = p.phi } end
   return t
end

local rows = {}
local function row(...) rows[#rows + 1] = fmt(...) end
local function pct(k, n) return fmt("%d %%", math.floor(100 * k / n + 0.5)) end
local function med(t) local m = C.median(t); return m and fmt("%.1f s", m) or "-" end

-- chase, 1 on 1 (the first set chases the second)
row("| case | runs | result | median time | notes |")
row("| --- | --- | --- | --- | --- |")
for _, c in ipairs({ { "HOP", "JOY" }, { "JOY", "HOP" }, { "JOY", "SLOW" }, { "SLOW", "MARCH" } }) do
   local m = model("chase", c[1], c[2])
   local caught, times = 0, {}
   for seed = 1, runs do
      local A, B = starts(seed, 1, 1)
      local sc = rivals.scene{ model = m, seed = seed, capture_radius = CAPTURE, fps = 0, characters = chars(A, B, c[1], c[2]) }
      sc:run(30)
      local ev = sc:events()[1]
      if ev and ev.time <= 30 then caught, times[#times + 1] = caught + 1, ev.time end
   end
   row("| chase %s chases %s, 1 on 1 | %d | caught within 30 s: %s | %s | |", c[1], c[2], runs, pct(caught, runs), med(times))
end

-- team chase: one JOY against n SLOW
do
   local m = model("chase", "JOY", "SLOW")
   for _, n in ipairs({ 1, 2, 4, 8 }) do
      local done, times, switches, first = 0, {}, 0, {}
      for seed = 1, runs do
         local A, B = starts(seed, 1, n)
         local sc = rivals.scene{ model = m, seed = seed, capture_radius = CAPTURE, fps = 0, radius = 10, characters = chars(A, B, "JOY", "SLOW") }
         sc:run(120)
         if sc:over() then done, times[#times + 1] = done + 1, sc:time() end
         local ev = sc:events()[1]
         if ev then first[#first + 1] = ev.time end
         switches = switches + sc:character(1).switches
      end
      row("| team chase, 1 JOY vs %d SLOW | %d | all caught within 120 s: %s | %s (first capture %s) | chaser switches target %.1f times per run |",
          n, runs, pct(done, runs), med(times), med(first), switches / runs)
   end
end

-- team chase: n chasers against one evader (SLOW vs MARCH as in the paper;
-- MARCH vs MARCH, equal speeds, shows the team effect where one chaser alone
-- cannot close in)
for _, pair in ipairs({ { "SLOW", "MARCH" }, { "MARCH", "MARCH" } }) do
   local sa, sb = pair[1], pair[2]
   local m = model("chase", sa, sb)
   for _, n in ipairs({ 1, 2, 4 }) do
      local caught, times = 0, {}
      for seed = 1, runs do
         local A, B = starts(seed, n, 1)
         local sc = rivals.scene{ model = m, seed = seed, capture_radius = CAPTURE, fps = 0, radius = 10, characters = chars(A, B, sa, sb) }
         sc:run(60)
         local ev = sc:events()[1]
         if ev and ev.time <= 60 then caught, times[#times + 1] = caught + 1, ev.time end
      end
      row("| team chase, %d %s vs 1 %s | %d | caught within 60 s: %s | %s | |", n, sa, sb, runs, pct(caught, runs), med(times))
   end
end

-- spring: one MARCH breaker, four JOY keepers, d = 3 m
do
   local d = 3
   local m = model("spring", "MARCH", "JOY", d)
   local at = { 0, 5, 10, 20, 30 }
   local sum = {}
   for seed = 1, runs do
      local A, B = starts(seed, 1, 4)
      local sc = rivals.scene{ model = m, seed = seed, fps = 1, characters = chars(A, B, "MARCH", "JOY") }
      sc:run(30)
      local fa = sc:frames(1)
      for i = 2, 5 do
         local fb = sc:frames(i)
         for k, t in ipairs(at) do
            local a, b = fa[t + 1], fb[t + 1]
            sum[k] = (sum[k] or 0) + math.abs(math.sqrt((b[1] - a[1]) ^ 2 + (b[2] - a[2]) ^ 2) - d)
         end
      end
   end
   local parts = {}
   for k, t in ipairs(at) do parts[#parts + 1] = fmt("%d s: %.2f m", t, sum[k] / (4 * runs)) end
   row("| spring d = %d m, 1 MARCH breaker vs 4 JOY keepers | %d | mean keeping error \\|\\|p\\| - d\\| | %s | |", d, runs, table.concat(parts, ", "))
end

-- shoot duel
do
   local m = model("shoot", "MARCH", "MARCH")
   local shots, hits, wins = 0, 0, { A = 0, B = 0, none = 0 }
   local times = {}
   for seed = 1, runs do
      local A, B = starts(seed, 1, 1)
      local sc = rivals.scene{ model = m, seed = seed, fps = 0, fire_interval = 1.5, bullet_speed = 8,
                               bullet_range = 12, hit_radius = 0.3, characters = chars(A, B, "MARCH", "MARCH") }
      sc:run(40)
      for _, e in ipairs(sc:events()) do
         if e.type == "fired" then shots = shots + 1 elseif e.type == "hit" then hits = hits + 1 end
      end
      local w = sc:winner() or "none"
      wins[w] = wins[w] + 1
      if w ~= "none" then times[#times + 1] = sc:time() end
   end
   row("| shoot duel, MARCH vs MARCH (40 s) | %d | hit rate %s of %d shots; A wins %s, B wins %s, nobody %s | %s | |",
       runs, pct(hits, math.max(shots, 1)), shots, pct(wins.A, runs), pct(wins.B, runs), pct(wins.none, runs), med(times))
end

print(table.concat(rows, "\n"))
