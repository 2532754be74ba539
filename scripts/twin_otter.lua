-- twin_otter.lua — equation-error identification on real flight data.
--
-- NASA Glenn Twin Otter, a longitudinal manoeuvre (SIDPAC's demonstration
-- data, tests/reference/twin-otter): load the CSV, look at the noise in
-- the measured angle of attack, fit the classical pitching-moment and
-- Z-force models, and let stepwise regression choose from a larger pool.
-- The residuals are coloured, so compare the conventional bounds with the
-- colour-corrected ones. Runs in a fraction of a second (no shrinking under
-- DYNSTAB_TEST).
-- the repository's copy of the data, found from this script's own path
local here = debug.getinfo(1, "S").source:match("^@(.*)/[^/]*$") or "."
local dir = os.getenv("DYNSTAB_REFERENCE_DIR") or (here .. "/../tests/reference")
local ds = data.load(dir .. "/twin-otter/twin_otter_lon_018.csv")
print(ds)

-- Fourier smoothing: the cutoff the Wiener filter picks and the noise level
local _, info = sid.smooth(ds, { "alpha", "qhat" })
for _, name in ipairs { "alpha", "qhat" } do
  local i = info[name]
  print(string.format("%-5s cutoff %.2f Hz, noise %.3g, alpha_dot error from retained noise %.3g",
                      name, i.cutoff_hz, i.noise_std, i.sigma_dot))
end

for _, f in ipairs { "Cm ~ 1 + alpha + qhat + de", "CZ ~ 1 + alpha + qhat + de" } do
  local fit = sid.regression(ds, f)
  print(fit)
  for _, p in ipairs(fit:params()) do
    io.write(string.format("  %s: colour-corrected / conventional = %.2f\n", p,
                           fit[p].std_error_colored / fit[p].std_error))
  end
end

local fit = sid.stepwise(ds, "Cm ~ 1 + alpha + qhat + de + I(alpha^2) + alpha:de + I(de^2)")
print(fit)
