-- oe_poor_starts.lua — issue 13 item 3's measurement on the facility:
-- default-noise facility.tdt_fto records, each fitted by sid.output_error
-- (tare in the fit, every default) from a poor start drawn uniformly in the
-- model's default box (Cma in [-3, 0], Cmq in [-5, 5]). Prints, per fit,
-- the start, whether it converged, whether it is right (Cma within 0.01,
-- Cmq within 4 standard errors of the truth) and its CPU time, then the
-- totals: right answers, wrong answers reported converged (must be 0),
-- honest non-convergence, errors, CPU time.
--   dynstab bench/oe_poor_starts.lua [runs=100] [first seed=1]
local capsule = model.body { name = "Stardust 8-in", diameter = 8*inch, mass = 0.953*kg,
  inertia = { Ixx = 2.9e-3, Iyy = 2.2e-3, Izz = 2.2e-3 }, cg = { -0.30*8*inch, 0, 0 } }
local truth = aero.linear { CA = 1.05, CNa = -0.1, Cm0 = 0, Cma = -0.17, Cmq = -0.025 }
local fto = facility.tdt_fto { }
local N = tonumber(arg and arg[1]) or 100
local first = tonumber(arg[2]) or 1
local extra = arg[3] and load("return " .. arg[3])() or {}
local nright, nwrong, nhonest, nerr, cpu = 0, 0, 0, 0, 0
local s = 12345
local function u() s = (s * 1103515245 + 12345) % 2147483648; return s / 2147483648 end
for seed = first, first + N - 1 do
  s = seed * 7919
  u(); u()
  local cma0, cmq0 = -3 * u(), -5 + 10 * u()
  local ds = fto:run { body = capsule, aero = truth, seed = seed }
  local opts = { start = { Cma = cma0, Cmq = cmq0 } }
  for k, v in pairs(extra) do opts[k] = v end
  local t0 = os.clock()
  local ok, fit, rep = pcall(sid.output_error, ds, opts)
  local dt = os.clock() - t0
  cpu = cpu + dt
  if not ok then nerr = nerr + 1; print(seed, string.format("start %.3f %.3f", cma0, cmq0), "ERR", fit, dt) else
  local right = math.abs(fit.Cmq.value + 0.025) < 4 * math.max(fit.Cmq.std_error, 1e-12) and math.abs(fit.Cma.value + 0.17) < 0.01
  print(string.format("%d start %.3f %.3f conv=%s right=%s Cma=%.4f±%.3g Cmq=%.4f±%.3g  %.2fs it=%d", seed, cma0, cmq0, tostring(fit.converged), tostring(right), fit.Cma.value, fit.Cma.crb, fit.Cmq.value, fit.Cmq.crb, dt, rep.iterations))
  if fit.converged and right then nright = nright + 1 end
  if fit.converged and not right then nwrong = nwrong + 1; print("   WRONG:", fit.message) end
  if not fit.converged then nhonest = nhonest + 1; print("   ", fit.message) end
  end
end
print(string.format("%d fits: right %d (%.1f %%), wrong but converged %d, honestly not converged %d, errors %d; " ..
                    "%.1f s CPU, %.2f s a fit", N, nright, 100 * nright / N, nwrong, nhonest, nerr, cpu, cpu / N))
