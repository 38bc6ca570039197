-- Scenes from Lua: determinism by seed, segment composition, strategies
-- equal to model:strategy at the recorded pair states, the team rule against
-- a brute-force search with model:value, bullets and captures against the
-- geometry, the choose_opponent hook, the output files (XML-checked SVG, a
-- PNG with valid chunks, JSON that reads back), and every error path.

local rivals = require("rivals")
local json = require("rivals.json")
local svg = require("rivals.svg")
local core = require("rivals.core")

local pi, cos, sin, abs, sqrt = math.pi, math.cos, math.sin, math.abs, math.sqrt

-- ------------------------------------------------------------ fixtures

local function arcset(name, speed, turns)
   local t = { name = name }
   for i, deg in ipairs(turns) do
      local th = math.rad(deg)
      local dx, dy = speed, 0
      if th ~= 0 then dx, dy = speed * sin(th) / th, speed * (1 - cos(th)) / th end
      t[i] = { name = "t" .. deg, dx = dx, dy = dy, dtheta = th }
   end
   return rivals.actionset(t)
end

local FAST = arcset("FAST", 1.5, { 0, 30, -30, 60, -60 })
local SLOW = arcset("SLOW", 0.5, { 0, 40, -40 })
local GRID = { radius = 12, nx = 16, ny = 16, ntheta = 12 }
local chase = rivals.game{ name = "chase", a = FAST, b = SLOW, grid = GRID, discount = 0.8,
                           reward = rivals.rewards.chase }:train{ tolerance = 1e-8 }
local STILL = rivals.actionset{ name = "STILL", { name = "still", dx = 0, dy = 0, dtheta = 0 } }
local still = rivals.game{ name = "still", a = STILL, b = STILL, grid = { radius = 5, nx = 4, ny = 4, ntheta = 4 },
                           discount = 0.5, reward = rivals.rewards.chase }:train{}

local function crowd(seed, na, nb, side)
   local rng = rivals.rng(seed)
   local t = {}
   for k = 1, na + nb do
      t[k] = { team = k <= na and "A" or "B", set = k <= na and "FAST" or "SLOW",
               x = side * (rng:uniform() - 0.5), y = side * (rng:uniform() - 0.5), phi = 2 * pi * rng:uniform() - pi }
   end
   return t
end

local function team_scene(seed, radius, extra)
   local def = { model = chase, seed = seed, radius = radius or 6, characters = crowd(99, 6, 9, 24) }
   for k, v in pairs(extra or {}) do def[k] = v end
   return rivals.scene(def)
end

local function tmpdir()
   local d = os.tmpname()
   os.remove(d)
   assert(os.execute("mkdir -p " .. d))
   return d
end

local function deep_equal(a, b)
   if type(a) ~= type(b) then return false end
   if type(a) ~= "table" then return a == b end
   for k, v in pairs(a) do if not deep_equal(v, b[k]) then return false end end
   for k in pairs(b) do if a[k] == nil then return false end end
   return true
end

local function pair_state(A, B)
   local dx, dy, c, s = B.x - A.x, B.y - A.y, cos(A.phi), sin(A.phi)
   local th = (B.phi - A.phi) % (2 * pi)
   return { x = c * dx + s * dy, y = -s * dx + c * dy, theta = th }
end

-- ------------------------------------------------------------ scenes

describe("rivals.scene", function()
   it("gives the same scene for the same seed, bit for bit, and another for another seed", function()
      local a, b, c = team_scene(5), team_scene(5), team_scene(6)
      a:run(15); b:run(15); c:run(15)
      local da, db, dc = a:data(), b:data(), c:data()
      assert.is_true(deep_equal(da, db))
      assert.are.equal(json.encode(da), json.encode(db))
      assert.is_false(deep_equal(da.characters, dc.characters))
      assert.are.equal(15, a:time())
      assert.are.equal(15 * 30 + 1, #a:frames(1))
   end)

   it("places every character at each decision where its chosen segments compose to", function()
      local sc = team_scene(7)
      sc:run(12)
      local sets = { FAST = FAST, SLOW = SLOW }
      local worst = 0
      for i = 1, sc:count() do
         local ch = sc:character(i)
         local ds = sc:decisions(i)
         assert.are.equal(12, #ds)
         assert.are.equal(ch.start.x, ds[1].x)
         assert.are.equal(ch.start.y, ds[1].y)
         for k = 1, #ds - 1 do
            local m = sets[ch.set].actions[ds[k].action]
            local w = core.compose({ x = ds[k].x, y = ds[k].y, phi = ds[k].phi }, m)
            assert.are.equal(w.x, ds[k + 1].x)
            assert.are.equal(w.y, ds[k + 1].y)
            assert.are.equal(w.phi, ds[k + 1].phi)
            -- and an independent composition agrees
            local c, s = cos(ds[k].phi), sin(ds[k].phi)
            local x = ds[k].x + c * m.dx - s * m.dy
            worst = math.max(worst, abs(x - ds[k + 1].x))
         end
         -- the recorded frame at each decision time is the decision pose
         local fr = sc:frames(i)
         for k = 1, #ds do
            local f = fr[(k - 1) * 30 + 1]
            assert.is_true(abs(f[1] - ds[k].x) < 1e-9 and abs(f[2] - ds[k].y) < 1e-9)
         end
      end
      assert.is_true(worst < 1e-12)
   end)

   it("uses model:strategy at the pair state (A's frame) for both teams", function()
      local sc = team_scene(8)
      sc:run(10)
      local n = 0
      for i = 1, sc:count() do
         local ch = sc:character(i)
         for k, d in ipairs(sc:decisions(i)) do
            local o = sc:decisions(d.opponent)[k]
            local me = { x = d.x, y = d.y, phi = d.phi }
            local op = { x = o.x, y = o.y, phi = o.phi }
            local s = ch.team == "A" and core.pair_state(me, op) or core.pair_state(op, me)
            assert.are.equal(s.x, d.state.x)
            assert.are.equal(s.y, d.state.y)
            assert.are.equal(s.theta, d.state.theta)
            local v, pA, pB = chase:strategy(s.x, s.y, s.theta)
            assert.are.equal(v, d.value)
            assert.are.same(ch.team == "A" and pA or pB, d.strategy)
            assert.is_true(d.strategy[d.action] > 0)
            n = n + 1
         end
      end
      assert.are.equal(15 * 10, n)
   end)

   it("picks the max-V opponent for team A and the min-V one for team B within radius, else the nearest", function()
      local radius = 6
      local sc = team_scene(9, radius)
      sc:run(10)
      local nearest = 0
      for k = 1, 10 do
         for i = 1, sc:count() do
            local ch = sc:character(i)
            local d = sc:decisions(i)[k]
            local best, bv, bd, inrange = nil, nil, nil, 0
            local near, nd = nil, math.huge
            for j = 1, sc:count() do
               local cj = sc:character(j)
               if cj.team ~= ch.team then
                  local dj = sc:decisions(j)[k]
                  local dist = sqrt((dj.x - d.x) ^ 2 + (dj.y - d.y) ^ 2)
                  if dist < nd then near, nd = j, dist end
                  if dist <= radius then
                     inrange = inrange + 1
                     local A = ch.team == "A" and d or dj
                     local B = ch.team == "A" and dj or d
                     local s = pair_state(A, B)
                     local v = chase:value(s.x, s.y, s.theta)
                     local better = not best or (ch.team == "A" and v > bv + 1e-9) or (ch.team == "B" and v < bv - 1e-9)
                        or (abs(v - bv) <= 1e-9 and dist < bd)
                     if better then best, bv, bd = j, v, dist end
                  end
               end
            end
            if inrange == 0 then best, nearest = near, nearest + 1 end
            assert.are.equal(best, d.opponent)
         end
      end
      assert.is_true(nearest > 0, "the nearest-opponent fallback was never exercised")
   end)

   it("lets choose_opponent replace the team rule, per team or for both", function()
      local calls = 0
      local sc = team_scene(3, 50, { choose_opponent = {
         A = function(me, cands, scene)
            calls = calls + 1
            assert.are.equal("A", me.team)
            assert.is_true(#cands >= 1 and cands[1].value >= cands[#cands].value)
            assert.are.equal(sc_ref, scene)
            return 15 -- always the last character (team B)
         end,
         B = function() return nil end } })
      sc_ref = sc
      sc:run(3)
      local plain = team_scene(3, 50)
      plain:run(3)
      for i = 1, sc:count() do
         for k, d in ipairs(sc:decisions(i)) do
            if i <= 6 then assert.are.equal(15, d.opponent)
            else assert.are.equal(plain:decisions(i)[k].opponent ~= nil, true) end
         end
      end
      assert.are.equal(6 * 3, calls)
      -- a function for both teams receives candidates best first
      local seen = {}
      local sc2 = team_scene(3, 50, { choose_opponent = function(me, cands)
         seen[me.team] = true
         return cands[#cands].id
      end })
      sc2:run(1)
      assert.is_true(seen.A and seen.B)
   end)

   it("stops a caught evader, which is then no longer an opponent", function()
      local sc = rivals.scene{ model = chase, seed = 1, capture_radius = 0.6, characters = {
         { team = "A", set = "FAST", x = 0, y = 0, phi = 0 },
         { team = "B", set = "SLOW", x = 3, y = 0.5, phi = 0 },
         { team = "B", set = "SLOW", x = -4, y = 2, phi = 1 } } }
      sc:run(60)
      local caught = {}
      for _, e in ipairs(sc:events()) do
         assert.are.equal("caught", e.type)
         caught[#caught + 1] = e
         assert.are.equal("caught", sc:character(e.who).status)
         assert.are.equal(e.time, sc:character(e.who).stop_time)
         -- the chaser never picks a caught evader again
         for _, d in ipairs(sc:decisions(1)) do
            if d.time > e.time + 1e-9 then assert.are_not.equal(e.who, d.opponent) end
         end
         -- the caught character stands still from then on
         local fr = sc:frames(e.who)
         local k = math.ceil(e.time * 30) + 1
         if k <= #fr then assert.are.same(fr[k], fr[#fr]) end
      end
      assert.are.equal(2, #caught)
      assert.is_true(sc:over())
      assert.are.equal("A", sc:winner())
      assert.is_false(sc:step())
   end)

   it("hits exactly when the bullet's line passes within hit_radius of a root, within range", function()
      local function duel(tx, ty, tphi, range)
         local sc = rivals.scene{ model = still, seed = 1, fire_interval = 1, bullet_speed = 10,
                                  bullet_range = range or 15, hit_radius = 0.4, characters = {
            { team = "A", set = "STILL", x = 0, y = 0, phi = 0 },
            { team = "B", set = "STILL", x = tx, y = ty, phi = tphi or 0 } } }
         sc:run(3)
         local hits = {}
         for _, e in ipairs(sc:events()) do if e.type == "hit" then hits[#hits + 1] = e end end
         return sc, hits
      end
      for _, d in ipairs({ 0, 0.25, 0.399, -0.399 }) do
         local sc, hits = duel(6, d)
         assert.are.equal(1, #hits)
         local t = 1 + (6 - sqrt(0.16 - d * d)) / 10
         assert.is_true(abs(hits[1].time - t) < 1e-9)
         assert.are.equal(2, hits[1].who)
         assert.are.equal(1, hits[1].other)
         assert.are.equal("hit", sc:character(2).status)
         assert.are.equal("A", sc:winner())
         local b = sc:bullets()[hits[1].bullet]
         assert.are.equal(2, b.target)
         assert.are.equal(1, b.t0)
      end
      for _, d in ipairs({ 0.401, -0.5, 2 }) do
         local sc, hits = duel(6, d)
         assert.are.equal(0, #hits)
         assert.are.equal(6, #sc:bullets()) -- both fire at 1, 2 and 3 s
      end
      assert.are.equal(1, #select(2, duel(15.35, 0)))
      assert.are.equal(0, #select(2, duel(15.45, 0)))
      assert.are.equal(0, #select(2, duel(-3, 0, pi)))
      -- the target shoots back when it faces the shooter: both fire at 1 s,
      -- both bullets fly 5.6 m, and both hit at the same instant
      local sc, hits = duel(6, 0, pi)
      assert.are.equal(2, #hits)
      assert.are.equal(hits[1].time, hits[2].time)
      assert.is_nil(sc:winner())
      assert.is_true(sc:over())
   end)

   it("writes JSON that reads back, an XML-valid SVG plot and value slices, and a valid PNG", function()
      local dir = tmpdir()
      local sc = rivals.scene{ model = still, seed = 2, fire_interval = 1, characters = {
         { team = "A", set = "STILL", x = 0, y = 0, phi = 0.2, name = "a & <b>" },
         { team = "B", set = "STILL", x = 5, y = 1, phi = 3 } } }
      sc:run(4)
      assert.is_true(sc:write_json(dir .. "/s.json"))
      local d = assert(json.read(dir .. "/s.json"))
      assert.are.equal(2, #d.characters)
      assert.are.equal("a & <b>", d.characters[1].name)
      assert.are.equal(#sc:frames(1), #d.characters[1].frames)
      assert.are.equal(#sc:events(), #d.events)
      assert.are.equal("fired", d.events[1].type)

      local team = team_scene(4, 6, { capture_radius = 0.5 })
      team:run(20)
      for _, case in ipairs({ { sc, "s.svg" }, { team, "t.svg" } }) do
         assert.is_true(case[1]:write_svg(dir .. "/" .. case[2], { title = "a <title> & more" }))
      end
      assert.is_true(svg.value_slice(chase, dir .. "/v.svg", { theta = 1 }))
      local ok, lo, hi = svg.value_png(chase, dir .. "/v.png", { theta = 1, size = 64 })
      assert.is_true(ok and lo < hi)

      -- a small XML checker: balanced tags, quoted unique attributes, known entities
      local function check_xml(text)
         local i, stack, root = 1, {}, nil
         local function bad(msg) error(msg .. " at byte " .. i) end
         if text:sub(1, 5) == "<?xml" then i = assert(text:find("?>", 1, true)) + 2 end
         while i <= #text do
            local lt = text:find("<", i, true)
            local chunk = text:sub(i, (lt or #text + 1) - 1)
            for ent in chunk:gmatch("&([^;]*);") do
               if not (ent == "amp" or ent == "lt" or ent == "gt" or ent == "quot" or ent == "apos" or ent:match("^#%d+$")) then bad("entity &" .. ent .. ";") end
            end
            if chunk:find("&[^;]*$") or chunk:find("&[^%w#]") then bad("stray &") end
            if #stack == 0 and chunk:find("%S") then bad("text outside the root") end
            if not lt then break end
            local gt = text:find(">", lt, true) or bad("unclosed tag")
            local tag = text:sub(lt + 1, gt - 1)
            if tag:sub(1, 1) == "/" then
               local name = tag:sub(2)
               if stack[#stack] ~= name then bad("</" .. name .. "> closes <" .. tostring(stack[#stack]) .. ">") end
               stack[#stack] = nil
            else
               local selfclose = tag:sub(-1) == "/"
               if selfclose then tag = tag:sub(1, -2) end
               local name, rest = tag:match("^([%a_][%w_:%-%.]*)(.*)$")
               if not name then bad("bad tag name") end
               local seen = {}
               local rest2 = rest:gsub('%s+([%a_][%w_:%-%.]*)="([^"<]*)"', function(k, v)
                  if seen[k] then bad("duplicate attribute " .. k) end
                  seen[k] = true
                  for ent in v:gmatch("&([^;]*);") do
                     if not (ent == "amp" or ent == "lt" or ent == "gt" or ent == "quot" or ent == "apos") then bad("entity") end
                  end
                  return ""
               end)
               if rest2:find("%S") then bad("bad attributes in <" .. name .. ">: " .. rest2) end
               if not root then root = name; assert.are.equal("http://www.w3.org/2000/svg", seen.xmlns and rest:match('xmlns="([^"]*)"'))
               elseif #stack == 0 then bad("second root") end
               if not selfclose then stack[#stack + 1] = name end
            end
            i = gt + 1
         end
         if #stack > 0 then bad("unclosed <" .. stack[#stack] .. ">") end
         return root
      end
      for _, f in ipairs({ "s.svg", "t.svg", "v.svg" }) do
         local fh = assert(io.open(dir .. "/" .. f, "rb"))
         local text = fh:read("a")
         fh:close()
         assert.are.equal("svg", check_xml(text))
         assert.is_truthy(text:find("<polyline", 1, true) or f == "v.svg")
      end
      assert.has_error(function() check_xml("<svg><g></svg>") end)
      assert.has_error(function() check_xml('<svg a="1" a="2"/>') end)
      assert.has_error(function() check_xml("<svg>&nope;</svg>") end)

      -- PNG: signature, IHDR, CRCs of every chunk, a zlib stream in IDAT
      local crc_table = {}
      for n = 0, 255 do
         local c = n
         for _ = 1, 8 do c = (c & 1) == 1 and (0xEDB88320 ~ (c >> 1)) or (c >> 1) end
         crc_table[n] = c
      end
      local function crc32(s)
         local c = 0xFFFFFFFF
         for k = 1, #s do c = crc_table[(c ~ s:byte(k)) & 0xFF] ~ (c >> 8) end
         return c ~ 0xFFFFFFFF
      end
      local fh = assert(io.open(dir .. "/v.png", "rb"))
      local png = fh:read("a")
      fh:close()
      assert.are.equal("\137PNG\r\n\26\n", png:sub(1, 8))
      local at, chunks, idat = 9, {}, {}
      while at <= #png do
         local len = string.unpack(">I4", png, at)
         local typ = png:sub(at + 4, at + 7)
         local body = png:sub(at + 8, at + 7 + len)
         assert.are.equal(crc32(typ .. body), (string.unpack(">I4", png, at + 8 + len)))
         chunks[#chunks + 1] = typ
         if typ == "IHDR" then
            local w, h, depth, ctype = string.unpack(">I4I4BB", body)
            assert.are.equal(64 + 12 + 24, w)
            assert.are.equal(64, h)
            assert.are.equal(8, depth)
            assert.are.equal(2, ctype)
         elseif typ == "IDAT" then idat[#idat + 1] = body end
         at = at + 12 + len
      end
      assert.are.same({ "IHDR", "IDAT", "IEND" }, chunks)
      local z = table.concat(idat)
      local cmf, flg = z:byte(1), z:byte(2)
      assert.are.equal(8, cmf & 0x0F)
      assert.are.equal(0, (cmf * 256 + flg) % 31)
      os.execute("rm -rf " .. dir)
   end)

   it("writes one BVH per character whose root is at every decision pose, cut where it stopped", function()
      local clip = require("rivals.clip")
      local walk = clip.procedural{ style = "walk", speed = 1.2, step_rate = 2, duration = 1 }
      local W = rivals.actionset{ name = "W", { name = "straight", clip = walk },
                                  { name = "left", clip = walk, turn = math.rad(30) },
                                  { name = "right", clip = walk, turn = math.rad(-30) } }
      local m = rivals.game{ name = "walk", a = W, b = W, grid = { radius = 8, nx = 8, ny = 8, ntheta = 8 },
                             discount = 0.5, reward = rivals.rewards.chase }:train{}
      local sc = rivals.scene{ model = m, seed = 4, capture_radius = 0.5, characters = {
         { team = "A", set = "W", x = 0, y = 0, phi = 0, name = "chaser" },
         { team = "B", set = "W", x = 2.5, y = 0.3, phi = 0, name = "evader" } } }
      sc:run(6)
      assert.are.equal(120, math.floor(sc:data().fps + 0.5)) -- frames at the clip rate
      local dir = tmpdir()
      local paths = assert(sc:write_bvh(dir))
      assert.are.equal(2, #paths)
      for i, path in ipairs(paths) do
         local c = assert(clip.load(path))
         local ds = sc:decisions(i)
         local ch = sc:character(i)
         local t_end = ch.stop_time or sc:time()
         local want = ds[#ds].time + math.min(1, t_end - ds[#ds].time)
         assert.is_true(abs(c.frame_count - (math.floor(want * 120 + 0.5) + 1)) <= 1, path)
         for _, d in ipairs(ds) do
            -- (the heading read back from a BVH is smoothed over the gait, so
            -- only the position is compared here)
            local x, y = c:ground(math.floor(d.time * 120 + 0.5) + 1)
            assert.is_true(sqrt((x - d.x) ^ 2 + (y - d.y) ^ 2) < 0.01, path)
         end
      end
      -- number-only actions have no clip
      local plain = team_scene(1)
      plain:run(1)
      local ok, err = plain:write_bvh(dir)
      assert.is_nil(ok)
      assert.is_truthy(err:find("no clip", 1, true))
      os.execute("rm -rf " .. dir)
   end)

   it("returns nil and a message when a file cannot be written, leaving nothing behind", function()
      local dir = tmpdir()
      local sc = team_scene(1)
      sc:run(1)
      local bad = dir .. "/missing/x"
      for _, call in ipairs({
         function() return sc:write_json(bad .. ".json") end,
         function() return sc:write_svg(bad .. ".svg") end,
         function() return svg.value_slice(chase, bad .. ".svg") end,
         function() return svg.value_png(chase, bad .. ".png", { size = 16 }) end,
         function() return core.png_write(bad .. ".png", 1, 1, 3, "abc") end }) do
         local ok, msg = call()
         assert.is_nil(ok)
         assert.is_truthy(tostring(msg):find("missing", 1, true))
      end
      local p = io.popen("ls -A " .. dir)
      assert.are.equal("", p:read("a"))
      p:close()
      os.execute("rm -rf " .. dir)
   end)

   it("raises clear errors for every bad definition", function()
      local ok_chars = { { team = "A", set = "FAST", x = 0, y = 0 }, { team = "B", set = "SLOW", x = 3, y = 0 } }
      local function with(t)
         local def = { model = chase, characters = ok_chars }
         for k, v in pairs(t) do def[k] = v end
         return def
      end
      local cases = {
         { 42, "expected a table" },
         { with{ bogus = 1 }, "unknown field 'bogus'" },
         { with{ seed = 1.5 }, "field 'seed' must be an integer" },
         { { characters = ok_chars }, "needs a model" },
         { with{ model = 3 }, "field 'model' must be a trained model" },
         { with{ models = { chase, "x" } }, "models[2] must be a trained model" },
         { with{ pairings = { { model = chase, a = 3 } } }, "pairings[1].a must be a set name" },
         { with{ characters = {} }, "field 'characters' must be a non-empty list" },
         { with{ characters = { 5 } }, "characters[1] must be a table" },
         { with{ characters = { { team = "C", set = "FAST", x = 0, y = 0 } } }, 'characters[1].team must be "A" or "B" (got "C")' },
         { with{ characters = { ok_chars[1], { team = "B", set = "HOP", x = 0, y = 0 } } }, "characters[2].set 'HOP' is not a set of any model (known: FAST, SLOW)" },
         { with{ characters = { ok_chars[1], { team = "B", set = 7, x = 0, y = 0 } } }, "characters[2].set must be a set name or an action set" },
         { with{ characters = { ok_chars[1], { team = "B", set = "SLOW", x = 0 / 0, y = 0 } } }, "characters[2].x must be a finite number" },
         { with{ characters = { ok_chars[1], { team = "B", set = "SLOW", x = 0, y = 0, hat = 1 } } }, "characters[2] has an unknown field 'hat'" },
         { with{ characters = { ok_chars[1] } }, "both teams need at least one character (team A: 1, team B: 0)" },
         { with{ characters = { { team = "A", set = "SLOW", x = 0, y = 0 }, ok_chars[2] } }, "no model governs SLOW vs SLOW" },
         { with{ radius = -1 }, "field 'radius' must be > 0" },
         { with{ capture_radius = 1 / 0 }, "field 'capture_radius' must be a finite number" },
         { with{ fps = 5000 }, "field 'fps' must be at most 1000" },
         { with{ substep = 20 }, "field 'substep' must be in" },
         { with{ hit_radius = 0 }, "field 'hit_radius' must be > 0" },
         { with{ paths = "yes" }, "field 'paths' must be a boolean" },
         { with{ choose_opponent = 3 }, "field 'choose_opponent' must be a function" },
         { with{ choose_opponent = { C = print } }, "choose_opponent has an unknown key" },
         { with{ choose_opponent = { A = 1 } }, "choose_opponent.A must be a function" },
         { { models = { chase, still }, characters = { { team = "A", set = "STILL", x = 0, y = 0 }, ok_chars[2] } }, "no model governs STILL vs SLOW" },
      }
      for _, c in ipairs(cases) do
         local ok, err = pcall(rivals.scene, c[1])
         assert.is_false(ok)
         assert.is_truthy(tostring(err):find("rivals.scene: ", 1, true), tostring(err))
         assert.is_truthy(tostring(err):find(c[2], 1, true), "expected '" .. c[2] .. "' in: " .. tostring(err))
      end
      -- a model whose set name clashes with different moves
      local FAST2 = arcset("FAST", 1.4, { 0, 30, -30, 60, -60 })
      local other = rivals.game{ name = "c2", a = FAST2, b = SLOW, grid = GRID, discount = 0.8, reward = rivals.rewards.chase }:train{}
      local ok, err = pcall(rivals.scene, { models = { chase, other }, characters = ok_chars })
      assert.is_false(ok)
      assert.is_truthy(tostring(err):find("models[2] (FAST vs SLOW)", 1, true), err)
   end)

   it("turns errors in choose_opponent into Lua errors, leaving the scene as it was", function()
      local base = { model = chase, characters = { { team = "A", set = "FAST", x = 0, y = 0 }, { team = "B", set = "SLOW", x = 3, y = 0 } } }
      local function with_chooser(f)
         local def = {}
         for k, v in pairs(base) do def[k] = v end
         def.choose_opponent = f
         return rivals.scene(def)
      end
      for _, c in ipairs({
         { function() return 1 end, "not an active opponent" },   -- itself/own team
         { function() return 9 end, "must return a character index or nil (got 9)" },
         { function() return "x" end, "must return a character index or nil (got string)" },
         { function() error("boom") end, "boom" },
      }) do
         local sc = with_chooser(c[1])
         local ok, err = pcall(sc.step, sc)
         assert.is_false(ok)
         assert.is_truthy(tostring(err):find(c[2], 1, true), tostring(err))
         assert.are.equal(0, sc:time())
         assert.are.equal(0, #sc:decisions(1))
      end
      local sc
      sc = with_chooser(function() sc:step() end)
      local ok, err = pcall(sc.step, sc)
      assert.is_false(ok)
      assert.is_truthy(tostring(err):find("inside its own callbacks", 1, true), tostring(err))
      local plain = rivals.scene(base)
      assert.has_error(function() plain:run(-1) end, "scene:run: seconds must be a finite number >= 0 (got -1)")
      assert.has_error(function() plain:character(3) end)
      assert.has_error(function() core.png_write("/tmp/x.png", 2, 2, 3, "short") end)
   end)
end)

describe("rivals.json", function()
   it("round-trips values and writes the same bytes for the same data", function()
      local v = { a = 1, b = { 1, 2.5, -3e-7, 'q"\n\1' }, c = json.object({}), d = {}, e = true, f = json.null, g = 0.1, h = 1 / 3 }
      local s = json.encode(v)
      assert.are.equal(s, json.encode(json.decode(s)))
      assert.are.equal(1 / 3, json.decode(s).h)
      assert.are.equal(s, json.encode(json.decode(json.encode(v, { indent = 2 }))))
      assert.are.equal("é😀", json.decode('"\\u00e9\\ud83d\\ude00"'))
   end)
   it("rejects what JSON cannot hold, and bad JSON, saying where", function()
      assert.has_error(function() json.encode({ 0 / 0 }) end)
      assert.has_error(function() json.encode({ [true] = 1 }) end)
      local t = {}; t.t = t
      assert.has_error(function() json.encode(t) end)
      for _, bad in ipairs({ "[1,]", '{"a" 1}', "01", "1.", "[1 2]", '"\\x"', "nul", "[1]x", "" }) do
         local ok, err = pcall(json.decode, bad)
         assert.is_false(ok)
         assert.is_truthy(err:find("line 1 column", 1, true), err)
      end
   end)
end)
