--- rivals.svg - pictures people look at: a top-down plot of a scene in the
-- style of the paper's figures, and value-function slices (heatmaps of V
-- over x, y at a fixed theta), as SVG or PNG.
--
--   local svg = require("rivals.svg")
--   svg.scene(data, "chase.svg", { title = "JOY chases SLOW" })  -- data = scene:data()
--   svg.value_slice(model, "v.svg", { theta = 0 })               -- axes, colour scale
--   svg.value_png(model, "v.png", { theta = 0, size = 400 })      -- pixels + colour bar
--
-- Scene plots: each trajectory is a curve in its team's colour with a small
-- ball at every decision, a hollow circle and heading tick at the start, a
-- filled one at the end; bullets are a large ball where they stopped with a
-- trail of small ones; hits are marked by a black star, captures by a ring.
-- All functions return true, or nil and a message when the file cannot be
-- written (written to a temporary file, then renamed).
local M = {}

local fmt, concat = string.format, table.concat
local cos, sin, floor, max, min = math.cos, math.sin, math.floor, math.max, math.min

M.colours = { A = "#d62728", B = "#1f77b4" }

local function esc(s)
   return (tostring(s):gsub("[&<>\"']", { ["&"] = "&amp;", ["<"] = "&lt;", [">"] = "&gt;",
                                          ['"'] = "&quot;", ["'"] = "&apos;" }))
end
M.escape = esc

local function n2(v) return fmt("%.2f", v) end

-- A "nice" grid spacing for a span of metres: about 6 to 12 lines.
local function nice_step(span)
   local steps = { 0.5, 1, 2, 5, 10, 20, 50, 100, 200, 500, 1000 }
   for _, s in ipairs(steps) do
      if span / s <= 12 then return s end
   end
   return 2000
end

local function write(path, parts)
   return require("rivals.json").write_text(path, concat(parts))
end

-- ------------------------------------------------------------- scenes

--- Plots a scene's data (scene:data()) to an SVG file.  opts: width (px,
-- default 900), title, colours = { A =, B = }, bullets (default true).
function M.scene(data, path, opts)
   opts = opts or {}
   if type(data) ~= "table" or type(data.characters) ~= "table" then
      error("svg.scene: data must be a scene's data (scene:data())", 2)
   end
   local colours = opts.colours or M.colours
   local speed = (data.options and data.options.bullet_speed) or 10
   local bullets = data.bullets or {}
   -- bounds over every frame, decision and bullet
   local x0, y0, x1, y1 = math.huge, math.huge, -math.huge, -math.huge
   local function grow(x, y)
      x0, y0, x1, y1 = min(x0, x), min(y0, y), max(x1, x), max(y1, y)
   end
   for _, ch in ipairs(data.characters) do
      grow(ch.start.x, ch.start.y)
      for _, f in ipairs(ch.frames or {}) do grow(f[1], f[2]) end
      for _, d in ipairs(ch.decisions or {}) do grow(d.x, d.y) end
   end
   local function bullet_end(b)
      local l = speed * (b.t1 - b.t0)
      return b.x0 + l * cos(b.phi), b.y0 + l * sin(b.phi)
   end
   if opts.bullets ~= false then
      for _, b in ipairs(bullets) do
         grow(b.x0, b.y0)
         grow(bullet_end(b))
      end
   end
   if x1 - x0 < 4 then x0, x1 = (x0 + x1) / 2 - 2, (x0 + x1) / 2 + 2 end
   if y1 - y0 < 4 then y0, y1 = (y0 + y1) / 2 - 2, (y0 + y1) / 2 + 2 end
   local pad = 0.05 * max(x1 - x0, y1 - y0) + 0.5
   x0, y0, x1, y1 = x0 - pad, y0 - pad, x1 + pad, y1 + pad
   local width = opts.width or 900
   local left, right, top, bottom = 60, 20, 50, 66
   local s = (width - left - right) / (x1 - x0)
   local height = floor((y1 - y0) * s + top + bottom + 0.5)
   local function X(x) return left + (x - x0) * s end
   local function Y(y) return top + (y1 - y) * s end

   local o = {}
   local function add(...) o[#o + 1] = fmt(...) end
   add('<?xml version="1.0" encoding="UTF-8"?>\n')
   add('<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" viewBox="0 0 %d %d" font-family="sans-serif">\n',
       width, height, width, height)
   add('<rect x="0" y="0" width="%d" height="%d" fill="white"/>\n', width, height)
   add('<text x="%d" y="28" font-size="18">%s</text>\n', left, esc(opts.title or data.name or "scene"))
   -- metre grid with labels
   local step = nice_step(max(x1 - x0, y1 - y0))
   add('<g stroke="#e4e4e4" stroke-width="1">\n')
   for gx = math.ceil(x0 / step) * step, x1, step do add('<line x1="%s" y1="%s" x2="%s" y2="%s"/>\n', n2(X(gx)), n2(Y(y0)), n2(X(gx)), n2(Y(y1))) end
   for gy = math.ceil(y0 / step) * step, y1, step do add('<line x1="%s" y1="%s" x2="%s" y2="%s"/>\n', n2(X(x0)), n2(Y(gy)), n2(X(x1)), n2(Y(gy))) end
   add('</g>\n<g font-size="11" fill="#555">\n')
   for gx = math.ceil(x0 / step) * step, x1, step do add('<text x="%s" y="%s" text-anchor="middle">%g</text>\n', n2(X(gx)), n2(Y(y0) + 16), gx) end
   for gy = math.ceil(y0 / step) * step, y1, step do add('<text x="%s" y="%s" text-anchor="end">%g</text>\n', n2(X(x0) - 5), n2(Y(gy) + 4), gy) end
   add('<text x="%s" y="%s" text-anchor="middle">x (m)</text>\n', n2((X(x0) + X(x1)) / 2), n2(Y(y0) + 34))
   add('</g>\n')
   add('<rect x="%s" y="%s" width="%s" height="%s" fill="none" stroke="#999"/>\n', n2(X(x0)), n2(Y(y1)), n2(X(x1) - X(x0)), n2(Y(y0) - Y(y1)))

   -- trajectories
   for _, ch in ipairs(data.characters) do
      local col = colours[ch.team] or "#444"
      local fr = ch.frames or {}
      local pts = {}
      if #fr >= 2 then
         for k, f in ipairs(fr) do pts[k] = n2(X(f[1])) .. "," .. n2(Y(f[2])) end
      else
         for k, d in ipairs(ch.decisions or {}) do pts[k] = n2(X(d.x)) .. "," .. n2(Y(d.y)) end
         pts[#pts + 1] = n2(X(ch.x)) .. "," .. n2(Y(ch.y))
      end
      if #pts >= 2 then
         add('<polyline fill="none" stroke="%s" stroke-width="1.8" stroke-opacity="0.85" points="%s"/>\n', col, concat(pts, " "))
      end
      add('<g fill="%s">\n', col)
      for _, d in ipairs(ch.decisions or {}) do add('<circle cx="%s" cy="%s" r="2.6"/>\n', n2(X(d.x)), n2(Y(d.y))) end
      add('</g>\n')
      local function pose_mark(x, y, phi, filled)
         add('<circle cx="%s" cy="%s" r="5.5" fill="%s" stroke="%s" stroke-width="1.6"/>\n', n2(X(x)), n2(Y(y)), filled and col or "white", col)
         add('<line x1="%s" y1="%s" x2="%s" y2="%s" stroke="%s" stroke-width="2"/>\n', n2(X(x)), n2(Y(y)),
             n2(X(x) + 13 * cos(phi)), n2(Y(y) - 13 * sin(phi)), col)
      end
      pose_mark(ch.start.x, ch.start.y, ch.start.phi, false)
      local last = fr[#fr]
      if last then pose_mark(last[1], last[2], last[3], true) else pose_mark(ch.x, ch.y, ch.phi, true) end
   end

   -- bullets: trail of small balls every 0.1 s, a large ball where it stopped
   if opts.bullets ~= false then
      for _, b in ipairs(bullets) do
         local shooter = data.characters[b.shooter]
         local col = colours[shooter and shooter.team] or "#444"
         add('<g fill="%s" fill-opacity="0.55">\n', col)
         local t = 0.1
         while t < b.t1 - b.t0 do
            local l = speed * t
            add('<circle cx="%s" cy="%s" r="1.3"/>\n', n2(X(b.x0 + l * cos(b.phi))), n2(Y(b.y0 + l * sin(b.phi))))
            t = t + 0.1
         end
         local ex, ey = bullet_end(b)
         add('</g>\n<circle cx="%s" cy="%s" r="4" fill="%s" stroke="black" stroke-width="0.8"/>\n', n2(X(ex)), n2(Y(ey)), col)
      end
   end

   -- hits (star) and captures (ring)
   for _, e in ipairs(data.events or {}) do
      local cx, cy = X(e.x), Y(e.y)
      if e.type == "hit" then
         local pts = {}
         for k = 0, 9 do
            local r = k % 2 == 0 and 10 or 4
            local a = -math.pi / 2 + k * math.pi / 5
            pts[#pts + 1] = n2(cx + r * cos(a)) .. "," .. n2(cy + r * sin(a))
         end
         add('<polygon points="%s" fill="black" fill-opacity="0.8"><title>hit at %.2f s</title></polygon>\n', concat(pts, " "), e.time)
      elseif e.type == "caught" then
         add('<circle cx="%s" cy="%s" r="10" fill="none" stroke="black" stroke-width="2"><title>caught at %.2f s</title></circle>\n', n2(cx), n2(cy), e.time)
         add('<circle cx="%s" cy="%s" r="14" fill="none" stroke="black" stroke-width="1"/>\n', n2(cx), n2(cy))
      end
   end

   -- legend
   local teams = {}
   for _, ch in ipairs(data.characters) do
      teams[ch.team] = teams[ch.team] or {}
      teams[ch.team][ch.set] = (teams[ch.team][ch.set] or 0) + 1
   end
   local lx, ly = width - right - 230, 14
   add('<g font-size="12">\n')
   for _, t in ipairs({ "A", "B" }) do
      if teams[t] then
         local parts = {}
         for set, n in pairs(teams[t]) do parts[#parts + 1] = fmt("%d %s", n, set) end
         table.sort(parts)
         add('<line x1="%d" y1="%d" x2="%d" y2="%d" stroke="%s" stroke-width="3"/>\n', lx, ly + 6, lx + 22, ly + 6, colours[t] or "#444")
         add('<text x="%d" y="%d">team %s: %s</text>\n', lx + 28, ly + 10, t, esc(concat(parts, ", ")))
         ly = ly + 16
      end
   end
   add('</g>\n')
   add('<text x="%d" y="%d" font-size="11" fill="#555">%s</text>\n', left, height - 8,
       esc(fmt("t = %.2f s; balls: decisions; hollow: start; filled: end; star: hit; ring: caught", data.time or 0)))
   add('</svg>\n')
   return write(path, o)
end

-- ------------------------------------------------------ value slices

-- viridis, sampled at 9 points
local VIRIDIS = { { 68, 1, 84 }, { 71, 44, 122 }, { 59, 81, 139 }, { 44, 113, 142 }, { 33, 144, 141 },
                  { 39, 173, 129 }, { 92, 200, 99 }, { 170, 220, 50 }, { 253, 231, 37 } }

--- The colour of t in [0, 1] (viridis): r, g, b in 0..255.
function M.colour(t)
   if t ~= t then t = 0 end
   t = max(0, min(1, t)) * (#VIRIDIS - 1)
   local k = min(floor(t), #VIRIDIS - 2)
   local f = t - k
   local a, b = VIRIDIS[k + 1], VIRIDIS[k + 2]
   return floor(a[1] + f * (b[1] - a[1]) + 0.5), floor(a[2] + f * (b[2] - a[2]) + 0.5),
          floor(a[3] + f * (b[3] - a[3]) + 0.5)
end

local function check_model(model, where)
   if type(model) ~= "userdata" or type(model.value) ~= "function" then
      error(where .. ": expected a trained model (got " .. tostring(model) .. ")", 3)
   end
end

-- V sampled at n x n points over [-r, r]^2 (cell centres of an n x n raster):
-- rows from y = +r (top) down; returns the rows, lo, hi.
local function sample(model, theta, nx, ny, r)
   local rows, lo, hi = {}, math.huge, -math.huge
   for j = 1, ny do
      local y = r - (j - 0.5) * 2 * r / ny
      local row = {}
      for i = 1, nx do
         local x = -r + (i - 0.5) * 2 * r / nx
         local v = model:value(x, y, theta)
         row[i] = v
         if v < lo then lo = v end
         if v > hi then hi = v end
      end
      rows[j] = row
   end
   if hi <= lo then hi = lo + 1 end
   return rows, lo, hi
end

--- An SVG heatmap of V(x, y, theta) for a fixed theta, with axes in metres,
-- a colour bar and A drawn at the origin facing +x.  opts: theta (radians,
-- default 0), samples (per axis, default twice the grid's, at most 100),
-- radius (default the grid's), title, size (plot side in px, default 480).
function M.value_slice(model, path, opts)
   check_model(model, "svg.value_slice")
   opts = opts or {}
   local def = model:def()
   local r = opts.radius or def.grid.radius
   local theta = opts.theta or 0
   local n = opts.samples or min(100, 2 * max(def.grid.nx, def.grid.ny))
   local rows, lo, hi = sample(model, theta, n, n, r)
   local size, left, top = opts.size or 480, 70, 50
   local bar_x = left + size + 30
   local width, height = bar_x + 90, top + size + 60
   local cell = size / n
   local o = {}
   local function add(...) o[#o + 1] = fmt(...) end
   add('<?xml version="1.0" encoding="UTF-8"?>\n')
   add('<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" viewBox="0 0 %d %d" font-family="sans-serif">\n',
       width, height, width, height)
   add('<rect x="0" y="0" width="%d" height="%d" fill="white"/>\n', width, height)
   local title = opts.title or fmt("%s: V(x, y, θ = %g°)", def.name or "game", math.floor(math.deg(theta) * 100 + 0.5) / 100)
   add('<text x="%d" y="30" font-size="17">%s</text>\n', left, esc(title))
   add('<g shape-rendering="crispEdges">\n')
   for j = 1, n do
      for i = 1, n do
         local cr, cg, cb = M.colour((rows[j][i] - lo) / (hi - lo))
         add('<rect x="%s" y="%s" width="%s" height="%s" fill="#%02x%02x%02x"/>\n',
             n2(left + (i - 1) * cell), n2(top + (j - 1) * cell), n2(cell + 0.05), n2(cell + 0.05), cr, cg, cb)
      end
   end
   add('</g>\n')
   add('<rect x="%d" y="%d" width="%d" height="%d" fill="none" stroke="black"/>\n', left, top, size, size)
   -- axes: ticks every nice step
   local step = nice_step(2 * r)
   add('<g font-size="11" fill="black" stroke="none">\n')
   local t = math.ceil(-r / step) * step
   while t <= r + 1e-9 do
      local px = left + (t + r) / (2 * r) * size
      local py = top + (r - t) / (2 * r) * size
      add('<line x1="%s" y1="%d" x2="%s" y2="%d" stroke="black"/>\n', n2(px), top + size, n2(px), top + size + 5)
      add('<text x="%s" y="%d" text-anchor="middle">%g</text>\n', n2(px), top + size + 18, t)
      add('<line x1="%d" y1="%s" x2="%d" y2="%s" stroke="black"/>\n', left - 5, n2(py), left, n2(py))
      add('<text x="%d" y="%s" text-anchor="end">%g</text>\n', left - 8, n2(py + 4), t)
      t = t + step
   end
   add('<text x="%s" y="%d" text-anchor="middle" font-size="13">x (m), A forward</text>\n', n2(left + size / 2), top + size + 38)
   add('<text x="%d" y="%s" text-anchor="middle" font-size="13" transform="rotate(-90 %d %s)">y (m), A left</text>\n',
       left - 45, n2(top + size / 2), left - 45, n2(top + size / 2))
   add('</g>\n')
   -- A at the origin, facing +x
   local ox, oy = left + size / 2, top + size / 2
   add('<polygon points="%s,%s %s,%s %s,%s" fill="white" stroke="black"/>\n', n2(ox + 10), n2(oy), n2(ox - 6), n2(oy - 6), n2(ox - 6), n2(oy + 6))
   -- colour bar
   add('<g shape-rendering="crispEdges">\n')
   local nb = 64
   for k = 1, nb do
      local cr, cg, cb = M.colour((nb - k + 0.5) / nb)
      add('<rect x="%d" y="%s" width="20" height="%s" fill="#%02x%02x%02x"/>\n', bar_x, n2(top + (k - 1) * size / nb), n2(size / nb + 0.05), cr, cg, cb)
   end
   add('</g>\n<rect x="%d" y="%d" width="20" height="%d" fill="none" stroke="black"/>\n', bar_x, top, size)
   add('<g font-size="11">\n')
   for k = 0, 4 do
      local v = lo + (hi - lo) * k / 4
      local py = top + size - size * k / 4
      add('<line x1="%d" y1="%s" x2="%d" y2="%s" stroke="black"/>\n', bar_x + 20, n2(py), bar_x + 25, n2(py))
      add('<text x="%d" y="%s">%.3g</text>\n', bar_x + 28, n2(py + 4), v)
   end
   add('<text x="%d" y="%d">V</text>\n</g>\n', bar_x + 4, top - 8)
   add('</svg>\n')
   return write(path, o)
end

--- A PNG heatmap of V(x, y, theta): size x size pixels (default 400) of V,
-- then a colour bar (top = the highest V).  opts: theta, radius, size.
-- Returns true, lo, hi (the colour range), or nil and a message.
function M.value_png(model, path, opts)
   check_model(model, "svg.value_png")
   opts = opts or {}
   local def = model:def()
   local r = opts.radius or def.grid.radius
   local size = opts.size or 400
   if math.type(size) ~= "integer" or size < 8 or size > 4096 then
      error("svg.value_png: opts.size must be an integer in 8..4096", 2)
   end
   local rows, lo, hi = sample(model, opts.theta or 0, size, size, r)
   local gap, bar = 12, 24
   local w = size + gap + bar
   local px = {}
   local white = "\255\255\255"
   local mid = size // 2
   for j = 1, size do
      local line = {}
      for i = 1, size do
         -- A's position (the origin): a small white cross
         if (j == mid or j == mid + 1) and math.abs(i - mid) <= 4 or (i == mid or i == mid + 1) and math.abs(j - mid) <= 4 then
            line[i] = white
         else
            line[i] = string.char(M.colour((rows[j][i] - lo) / (hi - lo)))
         end
      end
      for _ = 1, gap do line[#line + 1] = white end
      local cb = string.char(M.colour((size - j + 0.5) / size))
      for _ = 1, bar do line[#line + 1] = cb end
      px[j] = concat(line)
   end
   local ok, err = require("rivals.core").png_write(path, w, size, 3, concat(px))
   if not ok then return nil, err end
   return true, lo, hi
end

return M
