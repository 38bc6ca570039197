--- actions_table.lua: the paper's four action sets (HOP, JOY, SLOW, MARCH,
-- scripts/games/actions/*.lua) as built from the captures: each segment's
-- (dx, dy, dtheta) in metres and degrees, its duration and its loop error
-- (RMS distance of the joints between its last and first poses, each in its
-- own ground frame).
--
--   lua5.4 scripts/actions_table.lua [--mocap DIR] [--markdown] [--duration S]
--
-- Without a mocap folder (RIVALS_MOCAP, --mocap, or ../shared/mocap next to
-- the repository) the sets are procedural and the table says so.

local here = debug.getinfo(1, "S").source:match("^@(.*)/[^/]*$") or "."
if not pcall(require, "rivals") then dofile(here .. "/bootstrap.lua") end -- this checkout's rivals
require("rivals")

local opts, markdown = { quiet = true }, false
local i = 1
while i <= #arg do
   local a = arg[i]
   if a == "--mocap" then opts.mocap = arg[i + 1]; i = i + 1
   elseif a == "--markdown" then markdown = true
   elseif a == "--duration" then opts.duration = tonumber(arg[i + 1]); i = i + 1
   elseif a == "-h" or a == "--help" then
      print("usage: lua5.4 scripts/actions_table.lua [--mocap DIR] [--markdown] [--duration S]")
      os.exit(0)
   else
      io.stderr:write("actions_table: unknown argument ", a, "\n")
      os.exit(2)
   end
   i = i + 1
end

local fmt = string.format
local out = {}
local function say(...) out[#out + 1] = fmt(...) end

if markdown then
   say("| set | action | dx (m) | dy (m) | dθ (°) | duration (s) | loop error (m) | source |")
   say("| --- | --- | ---: | ---: | ---: | ---: | ---: | --- |")
end
for _, name in ipairs({ "hop", "joy", "slow", "march" }) do
   local chunk = assert(loadfile(here .. "/games/actions/" .. name .. ".lua"))
   local set = chunk(opts)
   if not markdown then
      say("%s  (%s)", set.name, set.source or "numbers")
      say("  %-10s %8s %8s %9s %10s %11s", "action", "dx m", "dy m", "dθ deg", "duration s", "loop err m")
   end
   for k, a in ipairs(set.actions) do
      if markdown then
         say("| %s | %s | %.3f | %.3f | %.1f | %.3f | %.3f | %s |", k == 1 and set.name or "", a.name,
             a.dx, a.dy, math.deg(a.dtheta), a.duration, a.loop_error or 0, k == 1 and set.source or "")
      else
         say("  %-10s %8.3f %8.3f %9.1f %10.3f %11.3f", a.name, a.dx, a.dy, math.deg(a.dtheta),
             a.duration, a.loop_error or 0)
      end
   end
end
print(table.concat(out, "\n"))
