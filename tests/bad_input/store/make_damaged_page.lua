-- make_damaged_page.lua N — setup of the store cases: pseudo-random bytes
-- (fixed seed, the same every run) over page N of fo.sqlite; the page size
-- is read from the file header (bytes 17-18, big-endian; 1 means 65536).
local n = assert(tonumber(arg[1]), "page number")
local f = assert(io.open("fo.sqlite", "r+b"))
local header = f:read(100)
local size = header:byte(17) * 256 + header:byte(18)
if size == 1 then size = 65536 end
math.randomseed(n)
local bytes = {}
for i = 1, size do bytes[i] = string.char(math.random(0, 255)) end
assert(f:seek("set", (n - 1) * size))
assert(f:write(table.concat(bytes)))
f:close()
