-- class: sid.method.output_error
-- expect: field 'prior.Cmq' must be { mean, sigma } with sigma > 0
sid.method.output_error { prior = { Cmq = { -0.02, 0 } } }
