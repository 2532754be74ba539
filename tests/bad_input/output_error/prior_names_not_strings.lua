-- class: sid.method.output_error
-- expect: field 'prior.names' must hold parameter names
-- A name that is not a string, found while prior.mean is held in a buffer.
sid.method.output_error { prior = { names = { "Cma", 3 }, mean = { -0.17, -0.02 }, cov = { { 1, 0 }, { 0, 1 } } } }
