-- vst_free_flight_oe.lua — Monte Carlo of the 6DOF output error on
-- segments (sid.free_flight_oe) over the VST study's runs
-- (scripts/vst_free_flight.lua: same capsule, truth, facility, seed and run
-- indices, so run i here is run i there), beside the one-cutoff chain on
-- the same records. Output error costs seconds to minutes of CPU per fit,
-- so the runs can be split over processes and the per-run lines merged:
--
--   dynstab scripts/vst_free_flight_oe.lua [first] [count] [runs.csv]
--   dynstab scripts/vst_free_flight_oe.lua --summary a.csv b.csv ...
--
-- writes one CSV line per run (run, method, parameter, value, bound,
-- converged, cpu_s) and prints the summary of its own runs (with
-- --summary: of the runs in the CSV files, merged): per parameter
-- truth, mean, std, bias, bias/SE, ±2σ coverage with the colour-corrected
-- bound and with the Cramér–Rao bound, scatter over rms bound. Fits that
-- do not converge are counted and their reasons printed, never used.
-- Under the test harness (DYNSTAB_TEST=1) one run of 4 s.

local quick = os.getenv("DYNSTAB_TEST") == "1"
local merge = arg and arg[1] == "--summary"
local first = tonumber(arg and arg[1]) or 0
local count = tonumber(arg and arg[2]) or (quick and 1 or 20)
local csv_path = arg and arg[3]
local seed = 2026

local capsule = model.body { name = "Stardust 8-in (VST)", diameter = 8 * inch, mass = 0.45 * kg,
                             inertia = { Ixx = 1.8e-3, Iyy = 1.2e-3, Izz = 1.3e-3 }, cg = { -0.29 * 8 * inch, 0, 0 } }
local truth = aero.linear { CA = 1.05, CNa = 0.1, Cma = -0.003 / deg, Cmq = -0.125, CYb = 0.15,
                            Cnb = 0.003 / deg, Cnr = -0.125, Clp = -0.01 }
local truth_of = { Cma = -0.003 / deg, Cmq = -0.125, Cnb = 0.003 / deg, Cnr = -0.125 }
local params = { "Cma", "Cmq", "Cnb", "Cnr" }
local vst = facility.vst { pose = "least_squares", duration = (quick and 4 or 10) * sec, sample_rate = 100 * Hz }

local rows = {}   -- rows[method][param] = { {value, bound, crb}, ... }
local function put(method, p, v, b, c)
  rows[method] = rows[method] or {}
  rows[method][p] = rows[method][p] or {}
  table.insert(rows[method][p], { v, b, c })
end
local lines = { "run,method,parameter,value,bound,crb,converged,cpu_s" }
-- the CSV so far, rewritten after every run (temp file + rename: a study
-- stopped early leaves its finished runs, never a partial line)
local function save_csv()
  if not csv_path then return end
  local tmp = csv_path .. ".tmp"
  local f = assert(io.open(tmp, "w"))
  f:write(table.concat(lines, "\n"), "\n")
  f:close()
  assert(os.rename(tmp, csv_path))
end
local failed, reasons, cpu_oe, iters = 0, {}, 0, 0
if merge then
  -- the per-run lines of earlier runs of this script, merged
  local seen, fits = {}, {}
  count = 0
  for a = 2, #arg do
    local f = assert(io.open(arg[a]))
    for line in f:lines() do
      local run, method, p, v, b, c, conv, cpu = line:match("^(%d+),(%a+),(%w*),([^,]*),([^,]*),([^,]*),(%a+),([^,]*)$")
      if run then
        run = tonumber(run)
        if method == "oe" and not fits[run] then
          fits[run] = true
          count = count + 1
          cpu_oe = cpu_oe + tonumber(cpu)
          if conv ~= "true" then failed = failed + 1; reasons[#reasons + 1] = string.format("run %d", run) end
        end
        if p ~= "" and not seen[run .. method .. p] then
          seen[run .. method .. p] = true
          put(method, p, tonumber(v), tonumber(b), tonumber(c))
        end
      end
    end
    f:close()
  end
  first = 0
end
for i = first, merge and -1 or first + count - 1 do
  local ds = vst:run { body = capsule, aero = truth, seed = seed, run_index = i }
  local coeffs = sid.free_flight(ds, { cutoff = "highest" })
  local fm, fn = sid.regression(coeffs, "Cm ~ 1 + alpha + qhat"), sid.regression(coeffs, "Cn ~ 1 + beta + rhat")
  for _, p in ipairs(params) do
    local e = (p == "Cma" or p == "Cmq") and fm[p] or fn[p]
    local b = e.std_error_colored
    if not (b and b == b and b > 0) then b = e.std_error end
    put("chain", p, e.value, b, e.std_error)
    lines[#lines + 1] = string.format("%d,chain,%s,%.10g,%.6g,%.6g,true,0", i, p, e.value, b, e.std_error)
  end
  local t0 = os.clock()
  local ok, fit, rep = pcall(sid.free_flight_oe, ds, { segments = 7, max_iterations = 40, max_relaxations = 3 })
  local cpu = os.clock() - t0
  cpu_oe = cpu_oe + cpu
  if ok and fit.converged then
    iters = iters + rep.iterations
    for _, p in ipairs(params) do
      put("oe", p, fit[p].value, fit[p].std_error_colored, fit[p].crb)
      lines[#lines + 1] = string.format("%d,oe,%s,%.10g,%.6g,%.6g,true,%.2f", i, p, fit[p].value, fit[p].std_error_colored,
                                        fit[p].crb, cpu)
    end
  else
    failed = failed + 1
    local why = ok and tostring(fit.message) or tostring(fit)
    reasons[#reasons + 1] = string.format("run %d: %s", i, why:sub(1, 240))
    lines[#lines + 1] = string.format("%d,oe,,,,,false,%.2f", i, cpu)
  end
  print(string.format("run %d: output error %s, %.1f s CPU%s", i, ok and fit.converged and "converged" or "FAILED", cpu,
        ok and fit.converged and string.format(" (Cmq %.5f ± %.5f, Cnr %.5f ± %.5f)", fit.Cmq.value,
          fit.Cmq.std_error_colored, fit.Cnr.value, fit.Cnr.std_error_colored) or ""))
  io.stdout:flush()
  save_csv()
end


local function summary(method, p)
  local r = rows[method] and rows[method][p] or {}
  local n, m = #r, 0
  for _, x in ipairs(r) do m = m + x[1] end
  m = m / math.max(n, 1)
  local s2, cov, covc, b2 = 0, 0, 0, 0
  local tv = truth_of[p]
  for _, x in ipairs(r) do
    s2 = s2 + (x[1] - m) ^ 2
    if math.abs(x[1] - tv) <= 2 * x[2] then cov = cov + 1 end
    if math.abs(x[1] - tv) <= 2 * x[3] then covc = covc + 1 end
    b2 = b2 + x[2] ^ 2
  end
  local std = n > 1 and math.sqrt(s2 / (n - 1)) or 0 / 0
  return n, m, std, 100 * (m - tv) / math.abs(tv), (m - tv) / (std / math.sqrt(n)), 100 * cov / n, 100 * covc / n,
         std / math.sqrt(b2 / n)
end
print(string.format("\n%s: output error converged %d of %d, %.1f s CPU per fit%s",
                    merge and "merged runs" or string.format("runs %d..%d", first, first + count - 1), count - failed, count,
                    cpu_oe / math.max(count, 1),
                    merge and "" or string.format(", %.1f Ipopt iterations", iters / math.max(count - failed, 1))))
print(string.format("%-6s %5s %4s %10s %9s %8s %8s %8s %8s %7s", "method", "param", "n", "mean", "std", "bias %", "bias/SE",
                    "cover", "coverCRB", "std/σ"))
for _, method in ipairs { "oe", "chain" } do
  for _, p in ipairs(params) do
    local n, m, std, bp, bse, cov, covc, ratio = summary(method, p)
    print(string.format("%-6s %5s %4d %10.5f %9.5f %7.2f%% %8.2f %7.1f%% %7.1f%% %7.2f", method, p, n, m, std, bp, bse, cov,
                        covc, ratio))
  end
end
for _, r in ipairs(reasons) do print("  not converged: " .. r) end
-- Under the harness: the path ran end to end, one CSV line per run,
-- method and parameter (a failed fit: one line); the statistics need the
-- full study (docs/free_flight.md quotes them).
if quick then assert(#lines == 1 + 4 * count + 4 * (count - failed) + failed, "one CSV line per run, method and parameter") end
