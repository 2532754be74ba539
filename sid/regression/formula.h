/*
** formula.h — the Wilkinson(-Rogers) model formula of equation-error
** regression, "Cm ~ 1 + alpha + qhat + alpha:qhat + I(alpha^2)": a response
** channel and a list of terms, each term the product of its factors, each
** factor a channel or an arithmetic expression of channels.
**
** Grammar (R's conventions where they apply):
**   formula := response '~' rhs
**   rhs     := ['-'] item { ('+' | '-') item }
**   item    := '1' | '0' | factor { (':' | '*') factor }
**   factor  := name | 'I(' expr ')' | func '(' expr ')' | '(' expr ')'
**   expr    := arithmetic on names and numbers: + - * / ^, parentheses,
**              functions sin cos tan exp log sqrt abs
** The intercept is in the model unless removed by '0', '- 1' or '-1'.
** a*b expands to a + b + a:b; '- term' removes a term.
**
** Each term has a label (canonical text: "1", "alpha", "alpha:qhat",
** "I(alpha^2)") and a parameter name in aerospace style: the response name
** plus the short name of each factor (alpha→a, beta→b, phat→p, qhat→q,
** rhat→r, alpha_dot→adot, others as written; "1" → 0; a power of names in
** I() → short names with the exponent: I(alpha^2) → Cma2, I(alpha*qhat) →
** Cmaq). Anything else is named response + "_" + label (Cm_sin(alpha)).
** Two terms with the same parameter name are an error.
*/
#ifndef SID_FORMULA_H
#define SID_FORMULA_H

#include <stddef.h>
#include "dataset.h"
#include "ds_status.h"

#define SID_FORMULA_MAX_TERMS 48

typedef struct sid_formula sid_formula;

/* Parses text; NULL on failure with err naming the column and what was
** expected ("formula 'Cm ~ 1 + ': column 10: expected a term, found end"). */
sid_formula *sid_formula_parse(const char *text, ds_error *err);
void sid_formula_free(sid_formula *f);
sid_formula *sid_formula_copy(const sid_formula *f);

const char *sid_formula_text(const sid_formula *f);       /* as given */
const char *sid_formula_response(const sid_formula *f);   /* "Cm" */
size_t sid_formula_nterms(const sid_formula *f);          /* intercept included */
int sid_formula_has_intercept(const sid_formula *f);
int sid_formula_term_is_intercept(const sid_formula *f, size_t i);
const char *sid_formula_term_label(const sid_formula *f, size_t i);
const char *sid_formula_param_name(const sid_formula *f, size_t i);

/* The short name of a regressor channel (alpha → a, qhat → q, ...). */
const char *sid_short_name(const char *channel);

/* Values of term i (all ones for the intercept) / of the response on the
** ds->nsamples samples of ds into out. DS_ENOTFOUND names a missing
** channel; a non-finite value (log of a negative, ...) is DS_ERANGE naming
** the sample. */
ds_status sid_formula_eval_term(const sid_formula *f, size_t i, const ds_dataset *ds, double *out,
                                ds_error *err);
ds_status sid_formula_eval_response(const sid_formula *f, const ds_dataset *ds, double *out,
                                    ds_error *err);

#endif
