/*
** formula.c — parser and evaluator of regression formulas (formula.h).
**
** A recursive-descent parser builds a small expression tree per factor; the
** formula keeps, per term, the list of its factors. Evaluation is vectorised
** over the samples of a data set (one pass per tree node), since a term is
** evaluated once per fit, never per sample in an inner loop.
*/
#include "formula.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_FACTORS 8
#define LABEL_MAX 128

typedef enum { N_NUM, N_VAR, N_NEG, N_ADD, N_SUB, N_MUL, N_DIV, N_POW, N_FUNC } node_kind;

typedef struct node {
  node_kind kind;
  double num;
  char name[DS_NAME_MAX];   /* variable or function name */
  struct node *a, *b;
} node;

typedef struct term {
  size_t nfactors;          /* 0: intercept */
  node *factor[MAX_FACTORS];
  char label[LABEL_MAX];
  char param[LABEL_MAX];
} term;

struct sid_formula {
  char *text;
  char response[DS_NAME_MAX];
  int intercept;
  size_t nterms;            /* excluding the intercept */
  term terms[SID_FORMULA_MAX_TERMS];
  char intercept_param[LABEL_MAX];
};

/* ------------------------------------------------------------ tree utils */

static void node_free(node *n) {
  if (!n) return;
  node_free(n->a);
  node_free(n->b);
  free(n);
}

static node *node_copy(const node *n) {
  if (!n) return NULL;
  node *c = malloc(sizeof *c);
  if (!c) return NULL;
  *c = *n;
  c->a = node_copy(n->a);
  c->b = node_copy(n->b);
  if ((n->a && !c->a) || (n->b && !c->b)) {
    node_free(c);
    return NULL;
  }
  return c;
}

static void term_free(term *t) {
  for (size_t i = 0; i < t->nfactors; i++) node_free(t->factor[i]);
  t->nfactors = 0;
}

static int prec(node_kind k) {
  switch (k) {
  case N_ADD: case N_SUB: return 1;
  case N_MUL: case N_DIV: return 2;
  case N_NEG: return 3;
  case N_POW: return 4;
  default: return 5;
  }
}

/* Canonical text: no spaces, parentheses only where precedence needs them. */
static void print_node(const node *n, char *buf, size_t size, size_t *used) {
#define PUT(...) (*used += (size_t)snprintf(buf + (*used < size ? *used : size), *used < size ? size - *used : 0, __VA_ARGS__))
  switch (n->kind) {
  case N_NUM: PUT("%.15g", n->num); break;
  case N_VAR: PUT("%s", n->name); break;
  case N_FUNC:
    PUT("%s(", n->name);
    print_node(n->a, buf, size, used);
    PUT(")");
    break;
  case N_NEG: {
    PUT("-");
    int par = prec(n->a->kind) < prec(N_NEG);
    if (par) PUT("(");
    print_node(n->a, buf, size, used);
    if (par) PUT(")");
    break;
  }
  default: {
    const char *op = n->kind == N_ADD ? "+" : n->kind == N_SUB ? "-" : n->kind == N_MUL ? "*" : n->kind == N_DIV ? "/" : "^";
    int p = prec(n->kind);
    /* left-associative except ^ (right-associative) */
    int lpar = n->kind == N_POW ? prec(n->a->kind) <= p : prec(n->a->kind) < p;
    /* a-(b-c) and a/(b*c) need their parentheses, a+(b+c) and a^(b^c) do not */
    int rpar = (n->kind == N_SUB || n->kind == N_DIV) ? prec(n->b->kind) <= p : prec(n->b->kind) < p;
    if (lpar) PUT("(");
    print_node(n->a, buf, size, used);
    if (lpar) PUT(")");
    PUT("%s", op);
    if (rpar) PUT("(");
    print_node(n->b, buf, size, used);
    if (rpar) PUT(")");
    break;
  }
  }
#undef PUT
}

/* ---------------------------------------------------------------- parser */

typedef struct parser {
  const char *text;
  const char *p;
  ds_error *err;
  int failed;
} parser;

static void skip_space(parser *ps) {
  while (*ps->p && isspace((unsigned char)*ps->p)) ps->p++;
}

static void describe_here(parser *ps, char *buf, size_t size) {
  skip_space(ps);
  if (!*ps->p) {
    snprintf(buf, size, "the end");
    return;
  }
  size_t n = 0;
  while (ps->p[n] && !isspace((unsigned char)ps->p[n]) && n < 12) n++;
  snprintf(buf, size, "'%.*s'", (int)(n ? n : 1), ps->p);
}

static void *syntax(parser *ps, const char *expected) {
  if (ps->failed) return NULL;
  char found[32];
  describe_here(ps, found, sizeof found);
  ds_fail(ps->err, DS_EINVAL, "formula '%s': column %d: expected %s, found %s", ps->text,
          (int)(ps->p - ps->text) + 1, expected, found);
  ps->failed = 1;
  return NULL;
}

static int accept(parser *ps, char c) {
  skip_space(ps);
  if (*ps->p == c) {
    ps->p++;
    return 1;
  }
  return 0;
}

static int read_name(parser *ps, char *out) {
  skip_space(ps);
  const char *s = ps->p;
  if (!(isalpha((unsigned char)*s) || *s == '_')) return 0;
  size_t n = 0;
  while (isalnum((unsigned char)s[n]) || s[n] == '_' || s[n] == '.') n++;
  if (n >= DS_NAME_MAX) {
    syntax(ps, "a name shorter than 64 characters");
    return 0;
  }
  memcpy(out, s, n);
  out[n] = 0;
  ps->p += n;
  return 1;
}

static node *new_node(parser *ps, node_kind k, node *a, node *b) {
  node *n = calloc(1, sizeof *n);
  if (!n) {
    node_free(a);
    node_free(b);
    if (!ps->failed) ds_fail(ps->err, DS_ENOMEM, "out of memory parsing a formula");
    ps->failed = 1;
    return NULL;
  }
  n->kind = k;
  n->a = a;
  n->b = b;
  return n;
}

static const char *const functions[] = { "sin", "cos", "tan", "exp", "log", "sqrt", "abs", NULL };

static node *parse_expr(parser *ps);

static node *parse_primary(parser *ps) {
  skip_space(ps);
  if (accept(ps, '(')) {
    node *e = parse_expr(ps);
    if (!e) return NULL;
    if (!accept(ps, ')')) {
      node_free(e);
      return syntax(ps, "')'");
    }
    return e;
  }
  if (isdigit((unsigned char)*ps->p) || *ps->p == '.') {
    char *end;
    double v = strtod(ps->p, &end);
    if (end == ps->p) return syntax(ps, "a number");
    ps->p = end;
    node *n = new_node(ps, N_NUM, NULL, NULL);
    if (n) n->num = v;
    return n;
  }
  char name[DS_NAME_MAX];
  const char *start = ps->p;
  if (!read_name(ps, name)) return ps->failed ? NULL : syntax(ps, "a channel name, a number or '('");
  if (accept(ps, '(')) {
    int known = strcmp(name, "I") == 0;
    for (int i = 0; functions[i] && !known; i++) known = strcmp(name, functions[i]) == 0;
    if (!known) {
      ps->p = start;
      return syntax(ps, "a function (I, sin, cos, tan, exp, log, sqrt, abs)");
    }
    node *e = parse_expr(ps);
    if (!e) return NULL;
    if (!accept(ps, ')')) {
      node_free(e);
      return syntax(ps, "')'");
    }
    if (strcmp(name, "I") == 0) return e;   /* I() only protects arithmetic */
    node *n = new_node(ps, N_FUNC, e, NULL);
    if (n) snprintf(n->name, sizeof n->name, "%s", name);
    return n;
  }
  node *n = new_node(ps, N_VAR, NULL, NULL);
  if (n) snprintf(n->name, sizeof n->name, "%s", name);
  return n;
}

static node *parse_unary(parser *ps);

static node *parse_power(parser *ps) {
  node *base = parse_primary(ps);
  if (!base) return NULL;
  if (accept(ps, '^')) {
    node *ex = parse_unary(ps);   /* right-associative: a^b^c = a^(b^c) */
    if (!ex) {
      node_free(base);
      return NULL;
    }
    return new_node(ps, N_POW, base, ex);
  }
  return base;
}

static node *parse_unary(parser *ps) {
  if (accept(ps, '-')) {
    node *a = parse_unary(ps);
    return a ? new_node(ps, N_NEG, a, NULL) : NULL;
  }
  accept(ps, '+');
  return parse_power(ps);
}

static node *parse_mul(parser *ps) {
  node *a = parse_unary(ps);
  while (a) {
    node_kind k;
    if (accept(ps, '*')) k = N_MUL;
    else if (accept(ps, '/')) k = N_DIV;
    else break;
    node *b = parse_unary(ps);
    if (!b) {
      node_free(a);
      return NULL;
    }
    a = new_node(ps, k, a, b);
  }
  return a;
}

static node *parse_expr(parser *ps) {
  node *a = parse_mul(ps);
  while (a) {
    node_kind k;
    if (accept(ps, '+')) k = N_ADD;
    else if (accept(ps, '-')) k = N_SUB;
    else break;
    node *b = parse_mul(ps);
    if (!b) {
      node_free(a);
      return NULL;
    }
    a = new_node(ps, k, a, b);
  }
  return a;
}

/* A factor of a formula term: a name, I(expr), func(expr) or (expr). Outside
** I() the operators + - * : belong to the formula, so only these forms. */
static node *parse_factor(parser *ps) {
  skip_space(ps);
  if (*ps->p == '(') return parse_primary(ps);
  const char *start = ps->p;
  char name[DS_NAME_MAX];
  if (!read_name(ps, name)) return ps->failed ? NULL : syntax(ps, "a term (a channel name, 1, 0 or I(...))");
  skip_space(ps);
  if (*ps->p == '(') {
    ps->p = start;
    return parse_primary(ps);
  }
  if (*ps->p == '^') {
    ps->p = start;
    return syntax(ps, "a term; write powers inside I(), as in I(alpha^2)");
  }
  node *n = new_node(ps, N_VAR, NULL, NULL);
  if (n) snprintf(n->name, sizeof n->name, "%s", name);
  return n;
}

/* ----------------------------------------------------------------- names */

const char *sid_short_name(const char *channel) {
  static const char *const map[][2] = {
    { "alpha", "a" }, { "beta", "b" }, { "phat", "p" }, { "qhat", "q" }, { "rhat", "r" },
    { "alpha_dot", "adot" }, { "beta_dot", "bdot" }, { NULL, NULL },
  };
  for (int i = 0; map[i][0]; i++)
    if (strcmp(channel, map[i][0]) == 0) return map[i][1];
  return channel;
}

/* 1 when name is letters and digits only (Cm, qhat, de), which parameter
** names may run together. */
static int plain_word(const char *name) {
  for (const char *c = name; *c; c++)
    if (!isalnum((unsigned char)*c)) return 0;
  return 1;
}

/* Collects a monomial (product of names to positive integer powers);
** returns 0 when the tree is not one. */
typedef struct mono {
  size_t n;
  char name[MAX_FACTORS][DS_NAME_MAX];
  int power[MAX_FACTORS];
} mono;

static int mono_add(mono *m, const char *name, int power) {
  for (size_t i = 0; i < m->n; i++)
    if (strcmp(m->name[i], name) == 0) {
      m->power[i] += power;
      return 1;
    }
  if (m->n == MAX_FACTORS) return 0;
  snprintf(m->name[m->n], DS_NAME_MAX, "%s", name);
  m->power[m->n++] = power;
  return 1;
}

static int collect_mono(const node *n, mono *m, int power) {
  switch (n->kind) {
  case N_VAR: return mono_add(m, n->name, power);
  case N_MUL: return collect_mono(n->a, m, power) && collect_mono(n->b, m, power);
  case N_POW:
    if (n->b->kind == N_NUM && n->b->num >= 1 && n->b->num <= 9 && n->b->num == floor(n->b->num))
      return collect_mono(n->a, m, power * (int)n->b->num);
    return 0;
  default: return 0;
  }
}

static void name_term(sid_formula *f, term *t) {
  size_t used = 0;
  t->label[0] = 0;
  for (size_t i = 0; i < t->nfactors; i++) {
    if (i) used += (size_t)snprintf(t->label + used, used < LABEL_MAX ? LABEL_MAX - used : 0, ":");
    node *fa = t->factor[i];
    if (fa->kind == N_VAR || fa->kind == N_FUNC) {
      print_node(fa, t->label, LABEL_MAX, &used);
    } else {
      used += (size_t)snprintf(t->label + used, used < LABEL_MAX ? LABEL_MAX - used : 0, "I(");
      print_node(fa, t->label, LABEL_MAX, &used);
      used += (size_t)snprintf(t->label + used, used < LABEL_MAX ? LABEL_MAX - used : 0, ")");
    }
  }
  /* parameter name: monomial in every factor → short names with powers */
  mono m = { 0 };
  int ok = 1;
  for (size_t i = 0; i < t->nfactors && ok; i++) ok = collect_mono(t->factor[i], &m, 1);
  if (ok) {
    /* Run together ("Cmaq2") only when every part is one plain word; a
    ** response or channel with '_' or '.' in it would run into the next
    ** part unreadably ("Cm_measalpha_smooth"), so then the parts are
    ** joined by '_' and powers written with '^' ("Cm_meas_alpha_smooth^2"). */
    int compact = plain_word(f->response);
    for (size_t i = 0; i < m.n && compact; i++) compact = plain_word(sid_short_name(m.name[i]));
    used = (size_t)snprintf(t->param, LABEL_MAX, "%s", f->response);
    for (size_t i = 0; i < m.n; i++) {
      used += (size_t)snprintf(t->param + used, used < LABEL_MAX ? LABEL_MAX - used : 0, "%s%s", compact ? "" : "_",
                               sid_short_name(m.name[i]));
      if (m.power[i] > 1)
        used += (size_t)snprintf(t->param + used, used < LABEL_MAX ? LABEL_MAX - used : 0, "%s%d", compact ? "" : "^",
                                 m.power[i]);
    }
  } else {
    snprintf(t->param, LABEL_MAX, "%.63s_%.63s", f->response, t->label);
  }
}

/* ------------------------------------------------------------ formula */

static int same_label(const term *a, const term *b) { return strcmp(a->label, b->label) == 0; }

static int add_term(sid_formula *f, term *t, parser *ps) {
  name_term(f, t);
  for (size_t i = 0; i < f->nterms; i++)
    if (same_label(&f->terms[i], t)) {   /* R: a repeated term is kept once */
      term_free(t);
      return 1;
    }
  if (f->nterms == SID_FORMULA_MAX_TERMS - 1) {
    term_free(t);
    ds_fail(ps->err, DS_EINVAL, "formula '%s': more than %d terms", ps->text, SID_FORMULA_MAX_TERMS - 1);
    ps->failed = 1;
    return 0;
  }
  f->terms[f->nterms++] = *t;
  return 1;
}

static void remove_term(sid_formula *f, const term *t) {
  for (size_t i = 0; i < f->nterms; i++)
    if (same_label(&f->terms[i], t)) {
      term_free(&f->terms[i]);
      memmove(&f->terms[i], &f->terms[i + 1], (f->nterms - i - 1) * sizeof *f->terms);
      f->nterms--;
      return;
    }
}

/* item := '1' | '0' | factor { (':'|'*') factor }; '*' expands. Appends the
** terms of the item to out (up to 2^k - 1 of them for k starred groups). */
static int parse_item(parser *ps, sid_formula *f, int sign) {
  skip_space(ps);
  if ((ps->p[0] == '1' || ps->p[0] == '0') && !isalnum((unsigned char)ps->p[1]) && ps->p[1] != '.') {
    int one = ps->p[0] == '1';
    ps->p++;
    /* "+1" keeps, "-1" and "+0" remove the intercept; "-0" keeps it */
    f->intercept = (one == (sign > 0));
    return 1;
  }
  /* groups separated by '*', each group a ':' product */
  term groups[MAX_FACTORS];
  size_t ngroups = 0;
  memset(groups, 0, sizeof groups);
  for (;;) {
    term *g = &groups[ngroups++];
    for (;;) {
      node *fa = parse_factor(ps);
      if (!fa) goto fail;
      if (g->nfactors == MAX_FACTORS) {
        node_free(fa);
        syntax(ps, "at most 8 factors in a term");
        goto fail;
      }
      g->factor[g->nfactors++] = fa;
      if (!accept(ps, ':')) break;
    }
    if (!accept(ps, '*')) break;
    if (ngroups == MAX_FACTORS) {
      syntax(ps, "at most 8 groups joined by '*'");
      goto fail;
    }
  }
  /* every non-empty subset of the groups, in order of size then position */
  for (size_t size = 1; size <= ngroups; size++) {
    for (unsigned mask = 1; mask < (1u << ngroups); mask++) {
      if ((size_t)__builtin_popcount(mask) != size) continue;
      term t;
      memset(&t, 0, sizeof t);
      for (size_t g = 0; g < ngroups; g++) {
        if (!(mask & (1u << g))) continue;
        for (size_t k = 0; k < groups[g].nfactors; k++) {
          if (t.nfactors == MAX_FACTORS) {
            term_free(&t);
            syntax(ps, "at most 8 factors in an expanded term");
            goto fail;
          }
          t.factor[t.nfactors] = node_copy(groups[g].factor[k]);
          if (!t.factor[t.nfactors++]) {
            term_free(&t);
            ds_fail(ps->err, DS_ENOMEM, "out of memory parsing a formula");
            ps->failed = 1;
            goto fail;
          }
        }
      }
      if (sign > 0) {
        if (!add_term(f, &t, ps)) goto fail;
      } else {
        name_term(f, &t);
        remove_term(f, &t);
        term_free(&t);
      }
    }
  }
  for (size_t g = 0; g < ngroups; g++) term_free(&groups[g]);
  return 1;
fail:
  for (size_t g = 0; g < ngroups; g++) term_free(&groups[g]);
  return 0;
}

sid_formula *sid_formula_parse(const char *text, ds_error *err) {
  if (!text) {
    ds_fail(err, DS_EINVAL, "formula is missing");
    return NULL;
  }
  sid_formula *f = calloc(1, sizeof *f);
  if (!f || !(f->text = strdup(text))) {
    free(f);
    ds_fail(err, DS_ENOMEM, "out of memory parsing a formula");
    return NULL;
  }
  parser ps = { .text = text, .p = text, .err = err };
  f->intercept = 1;
  if (!read_name(&ps, f->response)) {
    if (!ps.failed) syntax(&ps, "the response channel name (as in 'Cm ~ 1 + alpha')");
    goto fail;
  }
  if (!accept(&ps, '~')) {
    syntax(&ps, "'~' after the response name");
    goto fail;
  }
  int sign = accept(&ps, '-') ? -1 : 1;
  for (;;) {
    if (!parse_item(&ps, f, sign)) goto fail;
    if (accept(&ps, '+')) sign = 1;
    else if (accept(&ps, '-')) sign = -1;
    else break;
  }
  skip_space(&ps);
  if (*ps.p) {
    syntax(&ps, "'+', '-', ':' or '*' between terms");
    goto fail;
  }
  if (!f->intercept && f->nterms == 0) {
    ds_fail(err, DS_EINVAL, "formula '%s' has no terms", text);
    goto fail;
  }
  snprintf(f->intercept_param, LABEL_MAX, plain_word(f->response) ? "%s0" : "%s_0", f->response);
  /* two terms that would carry the same parameter name would be ambiguous */
  for (size_t i = 0; i < f->nterms; i++) {
    if (f->intercept && strcmp(f->terms[i].param, f->intercept_param) == 0) {
      ds_fail(err, DS_EINVAL, "formula '%s': term '%s' would be named %s, like the intercept; rename the channel",
              text, f->terms[i].label, f->intercept_param);
      goto fail;
    }
    for (size_t j = 0; j < i; j++)
      if (strcmp(f->terms[i].param, f->terms[j].param) == 0) {
        ds_fail(err, DS_EINVAL, "formula '%s': terms '%s' and '%s' would both be named %s", text,
                f->terms[j].label, f->terms[i].label, f->terms[i].param);
        goto fail;
      }
  }
  return f;
fail:
  sid_formula_free(f);
  return NULL;
}

void sid_formula_free(sid_formula *f) {
  if (!f) return;
  for (size_t i = 0; i < f->nterms; i++) term_free(&f->terms[i]);
  free(f->text);
  free(f);
}

sid_formula *sid_formula_copy(const sid_formula *f) {
  ds_error err;
  return sid_formula_parse(f->text, &err);
}

const char *sid_formula_text(const sid_formula *f) { return f->text; }
const char *sid_formula_response(const sid_formula *f) { return f->response; }
size_t sid_formula_nterms(const sid_formula *f) { return f->nterms + (f->intercept ? 1 : 0); }
int sid_formula_has_intercept(const sid_formula *f) { return f->intercept; }
int sid_formula_term_is_intercept(const sid_formula *f, size_t i) { return f->intercept && i == 0; }

static const term *term_at(const sid_formula *f, size_t i) {
  return &f->terms[f->intercept ? i - 1 : i];
}

const char *sid_formula_term_label(const sid_formula *f, size_t i) {
  if (sid_formula_term_is_intercept(f, i)) return "1";
  return i < sid_formula_nterms(f) ? term_at(f, i)->label : NULL;
}

const char *sid_formula_param_name(const sid_formula *f, size_t i) {
  if (sid_formula_term_is_intercept(f, i)) return f->intercept_param;
  return i < sid_formula_nterms(f) ? term_at(f, i)->param : NULL;
}

/* ------------------------------------------------------------ evaluation */

static ds_status eval_node(const node *n, const ds_dataset *ds, double *out, ds_error *err) {
  size_t N = ds->nsamples;
  switch (n->kind) {
  case N_NUM:
    for (size_t i = 0; i < N; i++) out[i] = n->num;
    return DS_OK;
  case N_VAR: {
    const double *v = ds_dataset_values(ds, n->name, err);
    if (!v) return DS_ENOTFOUND;
    memcpy(out, v, N * sizeof *out);
    return DS_OK;
  }
  case N_NEG:
  case N_FUNC: {
    ds_status st = eval_node(n->a, ds, out, err);
    if (st) return st;
    if (n->kind == N_NEG) {
      for (size_t i = 0; i < N; i++) out[i] = -out[i];
      return DS_OK;
    }
    double (*fn)(double) = NULL;
    if (!strcmp(n->name, "sin")) fn = sin;
    else if (!strcmp(n->name, "cos")) fn = cos;
    else if (!strcmp(n->name, "tan")) fn = tan;
    else if (!strcmp(n->name, "exp")) fn = exp;
    else if (!strcmp(n->name, "log")) fn = log;
    else if (!strcmp(n->name, "sqrt")) fn = sqrt;
    else fn = fabs;
    for (size_t i = 0; i < N; i++) out[i] = fn(out[i]);
    return DS_OK;
  }
  default: {
    ds_status st = eval_node(n->a, ds, out, err);
    if (st) return st;
    double *b = malloc((N ? N : 1) * sizeof *b);
    if (!b) return ds_fail(err, DS_ENOMEM, "out of memory evaluating a formula");
    st = eval_node(n->b, ds, b, err);
    if (!st) {
      switch (n->kind) {
      case N_ADD: for (size_t i = 0; i < N; i++) out[i] += b[i]; break;
      case N_SUB: for (size_t i = 0; i < N; i++) out[i] -= b[i]; break;
      case N_MUL: for (size_t i = 0; i < N; i++) out[i] *= b[i]; break;
      case N_DIV: for (size_t i = 0; i < N; i++) out[i] /= b[i]; break;
      default:
        /* integer powers by multiplication: exact and fast for the squares
        ** and cubes that nonlinear aerodynamic models use */
        if (n->b->kind == N_NUM && n->b->num == 2) {
          for (size_t i = 0; i < N; i++) out[i] *= out[i];
        } else if (n->b->kind == N_NUM && n->b->num == 3) {
          for (size_t i = 0; i < N; i++) out[i] = out[i] * out[i] * out[i];
        } else {
          for (size_t i = 0; i < N; i++) out[i] = pow(out[i], b[i]);
        }
      }
    }
    free(b);
    return st;
  }
  }
}

static ds_status check_finite(const char *what, const double *v, const ds_dataset *ds, ds_error *err) {
  /* v·0 is 0 for a finite v and NaN for an infinite or NaN one: a sum of
  ** them, two samples at a time in vector registers, says whether any
  ** sample is bad, and only then the samples are searched one by one for
  ** the first */
  typedef double v2d __attribute__((vector_size(16)));
  v2d acc = { 0, 0 };
  size_t k = 0;
  for (; k + 2 <= ds->nsamples; k += 2) {
    v2d x;
    memcpy(&x, v + k, sizeof x);
    acc += x * 0.0;
  }
  double any = acc[0] + acc[1];
  for (; k < ds->nsamples; k++) any += v[k] * 0.0;
  if (any == 0) return DS_OK;
  for (size_t i = 0; i < ds->nsamples; i++)
    if (!isfinite(v[i])) {
      const ds_channel *t = ds_dataset_find(ds, "t");
      const char *bad = isnan(v[i]) ? "NaN (not a number)" : v[i] > 0 ? "+infinity" : "-infinity";
      if (t)
        return ds_fail(err, DS_ERANGE, "%s is %s at sample %zu (t = %g s)", what, bad, i + 1, t->values[i]);
      return ds_fail(err, DS_ERANGE, "%s is %s at sample %zu", what, bad, i + 1);
    }
  return DS_OK;
}

ds_status sid_formula_eval_term(const sid_formula *f, size_t i, const ds_dataset *ds, double *out,
                                ds_error *err) {
  size_t N = ds->nsamples;
  if (i >= sid_formula_nterms(f)) return ds_fail(err, DS_EINVAL, "formula term %zu does not exist", i);
  if (sid_formula_term_is_intercept(f, i)) {
    for (size_t k = 0; k < N; k++) out[k] = 1.0;
    return DS_OK;
  }
  const term *t = term_at(f, i);
  ds_status st = eval_node(t->factor[0], ds, out, err);
  if (st) return st;
  if (t->nfactors > 1) {
    double *tmp = malloc((N ? N : 1) * sizeof *tmp);
    if (!tmp) return ds_fail(err, DS_ENOMEM, "out of memory evaluating a formula");
    for (size_t k = 1; k < t->nfactors && !st; k++) {
      st = eval_node(t->factor[k], ds, tmp, err);
      for (size_t j = 0; !st && j < N; j++) out[j] *= tmp[j];
    }
    free(tmp);
    if (st) return st;
  }
  char what[LABEL_MAX + 16];
  snprintf(what, sizeof what, "term '%s'", t->label);
  return check_finite(what, out, ds, err);
}

ds_status sid_formula_eval_response(const sid_formula *f, const ds_dataset *ds, double *out,
                                    ds_error *err) {
  const double *v = ds_dataset_values(ds, f->response, err);
  if (!v) return DS_ENOTFOUND;
  memcpy(out, v, ds->nsamples * sizeof *out);
  char what[DS_NAME_MAX + 16];
  snprintf(what, sizeof what, "response '%s'", f->response);
  return check_finite(what, out, ds, err);
}
