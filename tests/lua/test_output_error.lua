-- sid.output_error and sid.method.output_error from Lua, on a free decay
-- written in closed form (the linear pitch model without friction is a
-- damped oscillator: α = e^(−ζωt)(A cos ω_d t + B sin ω_d t)), so the data do
-- not come from the integrator being tested.
local check = require("check")

local d = 8 * inch
local S = math.pi * d * d / 4
local V, rho, I = 60, 1.2, 2.2e-3
local qbar = 0.5 * rho * V * V
local K = qbar * S * d
local Cma, Cmq = -0.17, -0.025
local w2 = -K * Cma / I                       -- ω²
local two_zw = -K * Cmq * d / (2 * V) / I     -- 2ζω
local sigma = two_zw / 2
local wd = math.sqrt(w2 - sigma * sigma)
local a0 = 12 * deg

local function decay(n, rate)
  local t, alpha = {}, {}
  for i = 1, n do
    local ti = (i - 1) / rate
    t[i] = ti
    -- α(0) = a0, α̇(0) = 0
    alpha[i] = math.exp(-sigma * ti) * (a0 * math.cos(wd * ti) + a0 * sigma / wd * math.sin(wd * ti))
  end
  return data.new { t = t, alpha = alpha, units = { t = "s", alpha = "rad" },
                    meta = { facility = "pitch", velocity = V, qbar = qbar, diameter = d, area = S,
                             pivot_inertia = I, ["truth.Cma"] = Cma, ["truth.Cmq"] = Cmq } }
end

local ds = decay(1501, 500)

-- noise-free: the truth to 1e-6
local fit, rep = sid.output_error(ds, { estimate = { "Cma", "Cmq", "alpha0", "alpha_dot0" },
                                        start = { Cma = -0.2, Cmq = 0 }, fix = { Cm0 = 0 },
                                        rtol = 1e-10, atol = 1e-13 })
print(fit)
check.near(fit.Cma.value, Cma, 1e-6)
check.near(fit.Cmq.value, Cmq, 1e-6)
check.near(fit.alpha0.value, a0, 1e-6)
check.near(fit.Cmq.truth, Cmq, 0)
check.ok(fit.converged)
check.ok(fit.Cmq.crb >= 0 and fit.Cmq.std_error == fit.Cmq.crb)
check.ok(type(rep.cost_history) == "table" and #rep.cost_history >= 2)
check.ok(rep.status:find("Ipopt") ~= nil)
check.ok(rep.iterations >= 1 and rep.simulations >= 1)

-- bounds hold; names are checked
local b = sid.output_error(ds, { bounds = { Cmq = { -0.01, 1 } }, start = { Cmq = 0.5 } })
check.near(b.Cmq.value, -0.01, 1e-6)
check.raises(function() sid.output_error(ds, { estimate = { "Cnr" } }) end, "no parameter 'Cnr'")
check.raises(function() sid.output_error(ds, { bogus = 1 }) end, "bogus")
check.raises(function() sid.output_error(ds, { bounds = { Cmq = { 1, -1 } } }) end, "lo < hi")
check.raises(function() sid.output_error(ds, { estimate = { "Cmq" }, fix = { Cmq = 0 } }) end,
                    "both estimated and fixed")

-- a prior adds its information (noise-free data outweigh even a tight
-- prior, but the bound can only shrink and the estimate moves toward it)
local p = sid.output_error(ds, { prior = { Cmq = { -0.03, 1e-9 } } })
check.ok(p.Cmq.crb <= 1e-9)
check.ok(p.Cmq.value < Cmq)
-- the same prior as names, mean and covariance (the other reader, whose
-- mean is held in a buffer while the names and rows are checked): the same
-- cost, so the same estimate up to the fit's convergence, which stops far
-- inside the prior's 1e-9 (a hundredth of it is asked)
local pc = sid.output_error(ds, { prior = { names = { "Cmq" }, mean = { -0.03 }, cov = { { 1e-18 } } } })
print(string.format("prior as cov: %.17g, as pair: %.17g", pc.Cmq.value, p.Cmq.value))
check.near(pc.Cmq.value, p.Cmq.value, 0, 1e-11)
check.ok(pc.Cmq.crb <= 1e-9)
check.raises(function() sid.output_error(ds, { prior = { names = { "Cmq" }, mean = { -0.03 }, cov = { 1e-18 } } }) end,
             "row 1 must have 1 numbers")

-- two runs jointly: per-run initial states named by run
local ds2 = decay(1001, 500)
local j = sid.output_error({ ds, ds2 }, { rtol = 1e-10, atol = 1e-13 })
check.near(j.Cma.value, Cma, 1e-6)
check.ok(j.alpha0_run1 ~= nil and j.alpha0_run2 ~= nil)

-- the campaign spec applies to a data set like the function
local m = sid.method.output_error { rtol = 1e-10, atol = 1e-13 }
print(m)
local e = m:apply(ds)
check.near(e.Cmq.value, Cmq, 1e-6)

check.done()
