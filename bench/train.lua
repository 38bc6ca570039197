--- bench/train.lua - training benchmark (issue 3): for each case, the Lua
-- reward compile, the sweeps, seconds per sweep, total training time, peak
-- memory, and the ratio against the GLPK path measured in the same run.
--
--   lua5.4 bench/train.lua [--quick] [--case NAME] [--threads N]
--
-- Cases: paper (40x40x36, 5x5, discount 0.9), paper99 (discount 0.99), big
-- (120x120x72 = 1,036,800 cells), nine (9x9 actions on the paper grid).
-- Each case runs in its own process so that its peak memory (VmHWM) is its
-- own.  The GLPK path is plain value iteration with GLPK for every state's LP
-- (the reference); where it would take minutes (paper99, big, nine) it runs
-- a few sweeps and the total is its measured seconds per sweep times the
-- sweeps plain value iteration needs (the same iterates as the fast solver's
-- plain value iteration, which runs to the end).  --quick skips the GLPK runs
-- beyond 12 sweeps and the big case.

local here = debug.getinfo(1, "S").source:match("^@(.*)/[^/]*$") or "."
if not pcall(require, "rivals") then dofile(here .. "/../scripts/bootstrap.lua") end -- this checkout's rivals
local rivals = require("rivals")
local fmt = string.format
local sqrt, sin, cos, rad = math.sqrt, math.sin, math.cos, math.rad

local args = {}
do
   local i = 1
   while arg[i] do
      local a = arg[i]
      if a == "--quick" then args.quick = true
      elseif a == "--case" then args.case = arg[i + 1]; i = i + 1
      elseif a == "--threads" then args.threads = tonumber(arg[i + 1]); i = i + 1
      elseif a == "--child" then args.child = true
      else error("unknown argument " .. a) end
      i = i + 1
   end
end

local CASES = {
   { name = "paper", title = "paper chase 40x40x36, 5x5, γ 0.9", grid = { 40, 40, 36 }, n = 5, discount = 0.9 },
   { name = "paper99", title = "same at γ 0.99", grid = { 40, 40, 36 }, n = 5, discount = 0.99 },
   { name = "big", title = "120x120x72 (1,036,800 cells), 5x5", grid = { 120, 120, 72 }, n = 5, discount = 0.9 },
   { name = "nine", title = "paper grid, 9x9 actions", grid = { 40, 40, 36 }, n = 9, discount = 0.9 },
}

-- arcs with the speeds and turn ranges of the captured JOY and SLOW sets
local function set(name, speed, maxturn, n)
   local def = { name = name }
   for i = 1, n do
      local t = rad(maxturn) * (-1 + 2 * (i - 1) / (n - 1))
      local dx, dy = speed, 0
      if t ~= 0 then dx, dy = speed * sin(t) / t, speed * (1 - cos(t)) / t end
      def[i] = { name = fmt("turn%+d", math.floor(math.deg(t) + 0.5)), dx = dx, dy = dy, dtheta = t }
   end
   return rivals.actionset(def)
end

local function chase(s, s2) return sqrt(s.x * s.x + s.y * s.y) - sqrt(s2.x * s2.x + s2.y * s2.y) end

local function peak_kb()
   local f = io.open("/proc/self/status")
   if not f then return nil end
   local s = f:read("a")
   f:close()
   return tonumber(s:match("VmHWM:%s+(%d+)"))
end

local function maxdiff(m1, m2)
   local a, b = m1:cell_values(), m2:cell_values()
   local d = 0
   for i = 1, #a do d = math.max(d, math.abs(a[i] - b[i])) end
   return d
end

local function run_case(c)
   local A, B = set("JOY", 1.65, 60, c.n), set("SLOW", 0.52, 90, c.n)
   local grid = { radius = 20, nx = c.grid[1], ny = c.grid[2], ntheta = c.grid[3] }
   local cells = grid.nx * grid.ny * grid.ntheta
   local game = rivals.game { name = "chase", a = A, b = B, grid = grid, discount = c.discount, reward = chase }
   local compile = game:compile()
   local evals = cells * c.n * c.n
   local opts = { tolerance = 1e-6, max_sweeps = 100000, threads = args.threads }
   local fast = game:train(opts)
   local peak = peak_kb()
   local fi = fast:info()
   local r = { name = c.name, compile = compile, rate = evals / compile, sweeps = fi.sweeps, evals = fi.eval_sweeps,
               sps = fi.lp_seconds / fi.sweeps, eps = fi.eval_sweeps > 0 and fi.eval_seconds / fi.eval_sweeps or 0,
               train = fi.train_seconds, setup = fi.setup_seconds, peak = peak, threads = fi.threads,
               fallbacks = fi.fallbacks }
   -- plain value iteration with the fast solver: the iterates the GLPK path repeats
   local vi = game:train { tolerance = 1e-6, max_sweeps = 100000, scheme = "vi", threads = args.threads }
   local vinfo = vi:info()
   r.vi_sweeps, r.vi_train = vinfo.sweeps, vinfo.train_seconds
   -- a tight reference for the error of each answer
   local ref = game:train { tolerance = 1e-11, max_sweeps = 100000, threads = args.threads }
   r.err_fast, r.err_vi = maxdiff(fast, ref), maxdiff(vi, ref)
   -- the GLPK path
   local full = c.name == "paper" and not args.quick
   local g = game:train { tolerance = 1e-6, max_sweeps = full and 100000 or 12, scheme = "vi", solver = "glpk",
                          threads = args.threads }
   local gi = g:info()
   r.glpk_sps = gi.lp_seconds / gi.sweeps
   if full then
      r.glpk_train, r.glpk_measured = gi.train_seconds, true
      r.same_scheme_diff = maxdiff(g, vi)
      r.err_glpk = maxdiff(g, ref)
   else
      r.glpk_train, r.glpk_measured = r.glpk_sps * vinfo.sweeps, false
      local vi12 = game:train { tolerance = 1e-6, max_sweeps = 12, scheme = "vi", threads = args.threads }
      r.same_scheme_diff = maxdiff(g, vi12)
   end
   r.ratio = r.glpk_train / r.train
   return r
end

local function serialize(r)
   local t = {}
   for k, v in pairs(r) do t[#t + 1] = fmt("%s=%s", k, type(v) == "string" and fmt("%q", v) or tostring(v)) end
   return "return {" .. table.concat(t, ",") .. "}"
end

if args.child then
   for _, c in ipairs(CASES) do
      if c.name == args.case then
         io.write(serialize(run_case(c)), "\n")
         os.exit(0)
      end
   end
   error("unknown case " .. tostring(args.case))
end

-- the parent: one process per case
local self = debug.getinfo(1, "S").source:gsub("^@", "")
local results = {}
for _, c in ipairs(CASES) do
   if (not args.case or args.case == c.name) and not (args.quick and c.name == "big") then
      io.stderr:write(fmt("bench: %s ...\n", c.title))
      local cmd = fmt("%q %q --child --case %s%s", arg[-1] or "lua5.4", self, c.name,
                      args.threads and (" --threads " .. args.threads) or "")
      local p = assert(io.popen(cmd))
      local out = p:read("a")
      assert(p:close(), "case " .. c.name .. " failed")
      local r = load(out:match("return %b{}"))()
      r.title = c.title
      results[#results + 1] = r
   end
end

print("| case | reward compile (Lua) | sweeps (+ eval) | s per sweep (eval) | training | peak memory | GLPK path | ratio |")
print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
for _, r in ipairs(results) do
   print(fmt("| %s | %.2f s (%.1f M/s) | %d (+%d) | %.4f (%.5f) | %.3f s | %.0f MB | %.1f s%s | %.0fx |",
             r.title, r.compile, r.rate / 1e6, r.sweeps, r.evals, r.sps, r.eps, r.train, (r.peak or 0) / 1024,
             r.glpk_train, r.glpk_measured and "" or " (est.)", r.ratio))
end
print()
for _, r in ipairs(results) do
   print(fmt("%s: %d threads; stencils %.3f s; safeguard fallbacks %d; plain VI %d sweeps %.3f s; GLPK %.4f s/sweep%s",
             r.name, r.threads, r.setup, r.fallbacks, r.vi_sweeps, r.vi_train, r.glpk_sps,
             r.glpk_measured and "" or fmt(" (measured over 12 sweeps, times the %d sweeps of plain VI)", r.vi_sweeps)))
   print(fmt("   max |V - V*| (V* at tolerance 1e-11): fast default %.2e, plain VI %.2e%s; fast VI vs GLPK VI %.2e",
             r.err_fast, r.err_vi, r.err_glpk and fmt(", GLPK VI %.2e", r.err_glpk) or "", r.same_scheme_diff))
end
