-- class: sid.method.output_error
-- expect: field 'prior.cov' must be a 2 × 2 table of tables
-- The covariance is checked after prior.mean was read into a buffer: the
-- error must free it (a leak the sanitizer pass reports).
sid.method.output_error { prior = { names = { "Cma", "Cmq" }, mean = { -0.17, -0.02 }, cov = { { 1, 0 } } } }
