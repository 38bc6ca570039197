--- rivals.json - a JSON writer for scene data, and a small strict reader (for
-- tests and for reading back what the writer wrote).
--
--   local json = require("rivals.json")
--   local text = json.encode(value [, { indent = 2 }])
--   local ok, err = json.write(path, value [, opts])  -- atomic: temp file + rename
--   local value = json.decode(text)                   -- raises on bad JSON
--   json.null                                         -- decoded null
--
-- Tables with keys 1..n (and no others) are arrays, other tables objects with
-- string keys, written in sorted order so that the same data gives the same
-- bytes.  An empty table is an array unless json.object(t) marks it.  Numbers
-- are written so that they read back exactly; NaN and infinities are errors
-- (JSON has no such numbers), as are cycles and keys that are not strings.
local M = {}

local fmt, concat, sort = string.format, table.concat, table.sort
local mtype, huge = math.type, math.huge

M.null = setmetatable({}, { __tostring = function() return "json.null" end })
local object_mark = setmetatable({}, { __mode = "k" })

--- Marks t to be written as an object even when empty.
function M.object(t)
   object_mark[t] = true
   return t
end

local escapes = { ['"'] = '\\"', ["\\"] = "\\\\", ["\b"] = "\\b", ["\f"] = "\\f",
                  ["\n"] = "\\n", ["\r"] = "\\r", ["\t"] = "\\t" }

local function quote(s)
   return '"' .. s:gsub('[%c"\\]', function(c)
      return escapes[c] or fmt("\\u%04x", c:byte())
   end) .. '"'
end

local function number(v, path)
   if mtype(v) == "integer" then return fmt("%d", v) end
   if v ~= v or v == huge or v == -huge then
      error(fmt("json.encode: %s is %s, which JSON cannot hold", path, tostring(v)), 0)
   end
   if v == math.floor(v) and v >= -2^53 and v <= 2^53 then return fmt("%d", v) end
   local s = fmt("%.15g", v)
   if tonumber(s) ~= v then s = fmt("%.17g", v) end
   return s
end

local function is_array(t)
   local n = #t
   if n == 0 then return next(t) == nil and not object_mark[t] end
   local count = 0
   for k in pairs(t) do
      if mtype(k) ~= "integer" or k < 1 or k > n then return false end
      count = count + 1
   end
   return count == n
end

local function encode(v, out, path, seen, indent, depth)
   local tv = type(v)
   if v == nil or v == M.null then
      out[#out + 1] = "null"
   elseif tv == "boolean" then
      out[#out + 1] = v and "true" or "false"
   elseif tv == "number" then
      out[#out + 1] = number(v, path)
   elseif tv == "string" then
      out[#out + 1] = quote(v)
   elseif tv == "table" then
      if seen[v] then error(fmt("json.encode: %s refers to itself (a cycle)", path), 0) end
      seen[v] = true
      local nl, pad, pad_in = "", "", ""
      if indent then
         nl = "\n"
         pad = (" "):rep(indent * depth)
         pad_in = (" "):rep(indent * (depth + 1))
      end
      if is_array(v) then
         if #v == 0 then
            out[#out + 1] = "[]"
         else
            out[#out + 1] = "[" .. nl
            for i = 1, #v do
               if i > 1 then out[#out + 1] = "," .. nl end
               out[#out + 1] = pad_in
               encode(v[i], out, path .. "[" .. i .. "]", seen, indent, depth + 1)
            end
            out[#out + 1] = nl .. pad .. "]"
         end
      else
         local keys = {}
         for k in pairs(v) do
            if type(k) ~= "string" then
               error(fmt("json.encode: %s has a key of type %s (object keys must be strings)", path, type(k)), 0)
            end
            keys[#keys + 1] = k
         end
         sort(keys)
         if #keys == 0 then
            out[#out + 1] = "{}"
         else
            out[#out + 1] = "{" .. nl
            for i, k in ipairs(keys) do
               if i > 1 then out[#out + 1] = "," .. nl end
               out[#out + 1] = pad_in .. quote(k) .. (indent and ": " or ":")
               encode(v[k], out, path .. "." .. k, seen, indent, depth + 1)
            end
            out[#out + 1] = nl .. pad .. "}"
         end
      end
      seen[v] = nil
   else
      error(fmt("json.encode: %s is a %s, which JSON cannot hold", path, tv), 0)
   end
end

--- Encodes a value as JSON text.  opts.indent: spaces per level (pretty).
function M.encode(v, opts)
   local indent = opts and opts.indent
   if indent ~= nil and (mtype(indent) ~= "integer" or indent < 0) then
      error("json.encode: opts.indent must be an integer >= 0", 2)
   end
   local out = {}
   encode(v, out, "value", {}, indent, 0)
   return concat(out)
end

--- Writes text to path atomically (a temporary file next to it, renamed, by
-- the core's one atomic writer): true, or nil and a message.
function M.write_text(path, text)
   if type(path) ~= "string" or path == "" then error("write: path must be a non-empty string", 2) end
   return require("rivals.core").write_file(path, text)
end

--- Encodes v and writes it to path (atomically): true, or nil and a message.
function M.write(path, v, opts)
   return M.write_text(path, M.encode(v, opts) .. "\n")
end

-- ------------------------------------------------------------- reader

local function where(s, i)
   local line, col = 1, 1
   for k = 1, i - 1 do
      if s:byte(k) == 10 then line, col = line + 1, 1 else col = col + 1 end
   end
   return fmt("line %d column %d", line, col)
end

local function fail(s, i, msg) error(fmt("json.decode: %s at %s", msg, where(s, i)), 0) end

local function skip(s, i)
   return s:find("[^ \t\r\n]", i) or #s + 1
end

local function utf8_of(cp) return utf8.char(cp) end

local decode_value

local function decode_string(s, i)
   -- s:sub(i, i) == '"'
   local out, j = {}, i + 1
   while true do
      local c = s:byte(j)
      if not c then fail(s, i, "unterminated string") end
      if c == 34 then return concat(out), j + 1 end
      if c < 32 then fail(s, j, "control character in a string") end
      if c == 92 then
         local e = s:sub(j + 1, j + 1)
         local simple = { ['"'] = '"', ["\\"] = "\\", ["/"] = "/", b = "\b", f = "\f", n = "\n", r = "\r", t = "\t" }
         if simple[e] then
            out[#out + 1] = simple[e]
            j = j + 2
         elseif e == "u" then
            local hex = s:sub(j + 2, j + 5)
            if not hex:match("^%x%x%x%x$") then fail(s, j, "bad \\u escape") end
            local cp = tonumber(hex, 16)
            j = j + 6
            if cp >= 0xD800 and cp <= 0xDBFF then
               local lo = s:match("^\\u(%x%x%x%x)", j)
               local lv = lo and tonumber(lo, 16)
               if not lv or lv < 0xDC00 or lv > 0xDFFF then fail(s, j, "unpaired surrogate") end
               cp = 0x10000 + (cp - 0xD800) * 0x400 + (lv - 0xDC00)
               j = j + 6
            elseif cp >= 0xDC00 and cp <= 0xDFFF then
               fail(s, j - 6, "unpaired surrogate")
            end
            out[#out + 1] = utf8_of(cp)
         else
            fail(s, j, "bad escape")
         end
      else
         local k = s:find('["\\%c]', j) or #s + 1
         out[#out + 1] = s:sub(j, k - 1)
         j = k
      end
   end
end

function decode_value(s, i, depth)
   if depth > 500 then fail(s, i, "nesting too deep") end
   i = skip(s, i)
   local c = s:sub(i, i)
   if c == "{" then
      local t = M.object({})
      i = skip(s, i + 1)
      if s:sub(i, i) == "}" then return t, i + 1 end
      while true do
         if s:sub(i, i) ~= '"' then fail(s, i, "expected a string key") end
         local k
         k, i = decode_string(s, i)
         i = skip(s, i)
         if s:sub(i, i) ~= ":" then fail(s, i, "expected ':'") end
         t[k], i = decode_value(s, i + 1, depth + 1)
         i = skip(s, i)
         local d = s:sub(i, i)
         if d == "}" then return t, i + 1 end
         if d ~= "," then fail(s, i, "expected ',' or '}'") end
         i = skip(s, i + 1)
      end
   elseif c == "[" then
      local t, n = {}, 0
      i = skip(s, i + 1)
      if s:sub(i, i) == "]" then return t, i + 1 end
      while true do
         n = n + 1
         t[n], i = decode_value(s, i, depth + 1)
         i = skip(s, i)
         local d = s:sub(i, i)
         if d == "]" then return t, i + 1 end
         if d ~= "," then fail(s, i, "expected ',' or ']'") end
         i = i + 1
      end
   elseif c == '"' then
      return decode_string(s, i)
   elseif c == "t" and s:sub(i, i + 3) == "true" then
      return true, i + 4
   elseif c == "f" and s:sub(i, i + 4) == "false" then
      return false, i + 5
   elseif c == "n" and s:sub(i, i + 3) == "null" then
      return M.null, i + 4
   else
      -- -? (0 | [1-9][0-9]*) (. [0-9]+)? ([eE] [+-]? [0-9]+)?
      local j = i
      if s:sub(j, j) == "-" then j = j + 1 end
      local int = s:match("^0", j) or s:match("^[1-9]%d*", j)
      if not int then fail(s, i, "unexpected " .. (c == "" and "end of text" or fmt("%q", c))) end
      j = j + #int
      local isfloat = false
      if s:sub(j, j) == "." then
         local frac = s:match("^%d+", j + 1)
         if not frac then fail(s, j, "expected digits after '.'") end
         j, isfloat = j + 1 + #frac, true
      end
      if s:match("^[eE]", j) then
         local ex = s:match("^[eE][-+]?%d+", j)
         if not ex then fail(s, j, "bad exponent") end
         j, isfloat = j + #ex, true
      end
      local num = s:sub(i, j - 1)
      local v = tonumber(num)
      if not isfloat then v = math.tointeger(v) or v end
      return v, j
   end
end

--- Decodes JSON text; raises "json.decode: <what> at line L column C".
function M.decode(s)
   if type(s) ~= "string" then error("json.decode: expected a string", 2) end
   local v, i = decode_value(s, 1, 0)
   i = skip(s, i)
   if i <= #s then fail(s, i, "trailing text") end
   return v
end

--- Reads and decodes a JSON file: the value, or nil and a message.
function M.read(path)
   local f, err = io.open(path, "rb")
   if not f then return nil, err end
   local text = f:read("a")
   f:close()
   local ok, v = pcall(M.decode, text)
   if not ok then return nil, fmt("%s: %s", path, v) end
   return v
end

return M
