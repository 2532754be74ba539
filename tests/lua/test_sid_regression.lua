-- sid.regression and the estimate object: names, regressor aliases,
-- noise-free recovery, several data sets, printing, argument errors.
local check = require("check")

local function make(n, phase)
  local t, a, q, de, cm = {}, {}, {}, {}, {}
  for i = 1, n do
    local ti = (i - 1) * 0.01
    t[i] = ti
    a[i] = 0.1 * math.sin(2 * ti + phase) + 0.03 * math.sin(7.3 * ti)
    q[i] = 0.01 * math.cos(3.1 * ti + phase)
    de[i] = (i // 40) % 2 == 0 and 0.02 or -0.02
    cm[i] = 0.01 - 0.17 * a[i] - 0.9 * q[i] + 0.3 * a[i] * q[i] + 1.5 * a[i]^2 - 0.4 * de[i]
  end
  return data.new { t = t, alpha = a, qhat = q, de = de, Cm = cm,
                    meta = { ["truth.Cma"] = -0.17, ["truth.Cmq"] = -0.9 } }
end

local ds = make(500, 0)
local fit = sid.regression(ds, "Cm ~ 1 + alpha + qhat + alpha:qhat + I(alpha^2) + de")
local want = { Cm0 = 0.01, Cma = -0.17, Cmq = -0.9, Cmaq = 0.3, Cma2 = 1.5, Cmde = -0.4 }
for name, v in pairs(want) do check.near(fit[name].value, v, 1e-10, 0, name) end
check.eq(fit.alpha.name, "Cma", "fit.alpha is Cma")
check.eq(fit.qhat.value, fit.Cmq.value, "regressor alias qhat")
check.eq(fit["alpha:qhat"].name, "Cmaq", "alias alpha:qhat")
check.eq(fit["I(alpha^2)"].name, "Cma2", "alias I(alpha^2)")
check.eq(fit.Cma.truth, -0.17, "truth from metadata")
check.near(fit.Cma.error, 0, 0, 1e-10, "error = value - truth")
check.eq(fit.Cm0.truth, nil, "unknown truth is nil")
check.ok(fit.Cmq.std_error >= 0 and fit.Cmq.std_error_colored >= 0, "bounds present")
check.near(fit.r2, 1, 0, 1e-12, "r2")
check.ok(fit.fit_error < 1e-12, "fit_error")
check.eq(#fit, 6, "#fit")
check.eq(fit[2].name, "Cma", "fit[2]")
check.eq(fit.nsamples, 500, "nsamples")
check.eq(fit.method, "regression", "method")
local names = fit:params()
check.eq(table.concat(names, ","), "Cm0,Cma,Cmq,Cmaq,Cma2,Cmde", "params order")
local c = fit:correlation()
check.eq(c[1][1], 1, "correlation diagonal")
check.eq(c[2][3], c[3][2], "correlation symmetric")
check.eq(c.names[2], "Cma", "correlation names")
local s = tostring(fit)
print(s)
check.ok(s:find("parameter", 1, true) and s:find("Cmaq", 1, true) and s:find("truth", 1, true), "tostring table")
check.ok(fit:totable()[3].name == "Cmq", "totable")

-- multi-part channel names are joined by '_' (issue 15: "Cm_measalpha_smooth"),
-- plain ones still run together; the values are the same fit's
do
  local t, a, q, cm = ds:channel("t"):totable(), ds:channel("alpha"):totable(), ds:channel("qhat"):totable(), {}
  for i = 1, #t do cm[i] = 0.01 - 0.17 * a[i] - 0.9 * q[i] + 1.5 * a[i]^2 end
  local d = data.new { t = t, alpha_smooth = a, qhat = q, Cm_meas = cm, alpha = a }
  local f = sid.regression(d, "Cm_meas ~ 1 + alpha_smooth + qhat + I(alpha_smooth^2)")
  check.eq(table.concat(f:params(), ","), "Cm_meas_0,Cm_meas_alpha_smooth,Cm_meas_q,Cm_meas_alpha_smooth^2",
           "readable names")
  check.near(f.Cm_meas_alpha_smooth.value, -0.17, 1e-10, 0, "Cm_meas_alpha_smooth")
  check.near(f["Cm_meas_alpha_smooth^2"].value, 1.5, 1e-10, 0, "power")
  check.eq(f.alpha_smooth.name, "Cm_meas_alpha_smooth", "regressor alias")
  local g = sid.regression(d, "Cm_meas ~ alpha + qhat")
  check.eq(table.concat(g:params(), ","), "Cm_meas_0,Cm_meas_a,Cm_meas_q", "short names after a multi-part response")
end

-- several runs estimated together
local ds2 = make(300, 1.0)
local fit2 = sid.regression({ ds, ds2 }, "Cm ~ alpha + qhat + alpha:qhat + I(alpha^2) + de")
check.eq(fit2.nsamples, 800, "stacked samples")
check.near(fit2.Cmq.value, -0.9, 1e-10, 0, "stacked Cmq")

-- options
local fit3 = sid.regression(ds, "Cm ~ alpha + qhat + alpha:qhat + I(alpha^2) + de", { colored = false, solver = "svd" })
check.eq(fit3.Cmq.std_error_colored, nil, "no colour correction asked")
check.near(fit3.Cmde.value, -0.4, 1e-10, 0, "svd")

-- errors name the function, the formula column, the channel
check.raises(function() sid.regression(ds, "Cm ~ 1 +") end, "sid.regression", "column 9", "expected a term")
check.raises(function() sid.regression(ds, "Cm ~ beta") end, "sid.regression", "no channel 'beta'")
check.raises(function() sid.regression(42, "Cm ~ alpha") end, "sid.regression", "must be a data set")
check.raises(function() sid.regression({ ds, 3 }, "Cm ~ alpha") end, "element 2", "must be a data set")
check.raises(function() sid.regression(ds, "Cm ~ alpha", { colour = true }) end, "unknown field 'colour'", "colored")
check.raises(function() sid.regression(ds, "Cm ~ alpha", { solver = "lu" }) end, "sid.regression", "solver")

-- stepwise on the Twin Otter data: the classical model, its trace
local to = data.load(os.getenv("DYNSTAB_REFERENCE_DIR") .. "/twin-otter/twin_otter_lon_018.csv")
local sw, trace = sid.stepwise(to, "Cm ~ 1 + alpha + qhat + de + I(alpha^2) + alpha:de", { quiet = true })
check.eq(table.concat(sw:params(), ","), "Cm0,Cma,Cmq,Cmde", "stepwise selection")
check.eq(sw.method, "stepwise", "stepwise method")
check.eq(sw.model, "Cm ~ 1 + alpha + qhat + de", "selected model")
check.ok(trace:find("add qhat", 1, true) and trace:find("selected:", 1, true), "trace text")
check.ok(sw.Cmq.std_error_colored > sw.Cmq.std_error, "twin otter: coloured residuals widen the bound")
check.raises(function() sid.stepwise(to, "Cm ~ alpha", { f_in = 2, f_out = 3 }) end, "f_out (3) must not exceed f_in (2)")

-- the same estimator as a spec, applied as a campaign worker would
local m = sid.method.regression("Cm ~ 1 + alpha + qhat + alpha:qhat + I(alpha^2) + de")
check.ok(tostring(m):find("regression", 1, true), "method prints")
local fm = m:apply(ds)
check.near(fm.Cmq.value, -0.9, 1e-10, 0, "method apply")
check.eq(fm.Cmq.truth, -0.9, "method fills truth")
check.raises(function() sid.method.regression("Cm ~ ~") end, "sid.method.regression", "column 6")
check.raises(function() sid.method.regression("Cm ~ alpha", { solver = 3 }) end, "sid.method.regression", "solver")
check.done()
