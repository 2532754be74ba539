/*
** test_plot.c — the plotting engine (stdlib/plot.h): nice ticks, number and
** text escaping, clipping and decimation, and the structure of every figure
** kind's SVG (well formed, axes, tick labels, axis labels, title, legend,
** series present). Each figure is also written to
** $DYNSTAB_BINARY_DIR/test-work/plot/ so a person can look at it, and is
** checked with xmllint when it is installed.
*/
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "plot.h"
#include "unit.h"
#include "xmlcheck.h"

static char outdir[1024];

static void save_and_lint(const plot_figure *f, const char *name) {
  char path[1200];
  snprintf(path, sizeof path, "%s/%s.svg", outdir, name);
  ds_error err = { 0 };
  CHECK_OK(plot_save(f, path, &err), err);
  if (system("command -v xmllint >/dev/null 2>&1") == 0) {
    char cmd[1400];
    snprintf(cmd, sizeof cmd, "xmllint --noout '%s'", path);
    int rc = system(cmd);
    CHECK(rc == 0);
    if (rc != 0) fprintf(stderr, "xmllint rejects %s\n", path);
  }
}

/* Renders f and checks what every figure must have. Returns the SVG
** (caller frees) for further checks. */
static char *render(const plot_figure *f, const char *name) {
  ds_buf b;
  ds_buf_init(&b);
  ds_error err = { 0 };
  CHECK_OK(plot_svg(f, 0, &b, &err), err);
  if (!b.data) return NULL;
  char why[200] = "";
  int ok = xml_check(b.data, 0, why, sizeof why);
  CHECK(ok);
  if (!ok) fprintf(stderr, "%s: not well formed: %s\n", name, why);
  CHECK(strncmp(b.data, "<svg xmlns=\"http://www.w3.org/2000/svg\"", 39) == 0);
  CHECK(strstr(b.data, "viewBox=") != NULL);
  CHECK(strstr(b.data, "class=\"axis x\"") != NULL);
  CHECK(strstr(b.data, "class=\"axis y\"") != NULL);
  CHECK(count_of(b.data, "class=\"tick\"") >= 4);
  CHECK(strstr(b.data, "nan") == NULL && strstr(b.data, "inf") == NULL);
  CHECK(strstr(b.data, "href") == NULL); /* self-contained: nothing to fetch */
  CHECK(strstr(b.data, " id=") == NULL); /* inlinable many times in one page */
  save_and_lint(f, name);
  return b.data;
}

static void test_ticks(void) {
  plot_ticks t;
  plot_nice_ticks(0, 10, 6, 1, &t);
  CHECK(t.n == 6);
  CHECK_NEAR(t.v[0], 0, 0, 1e-15);
  CHECK_NEAR(t.v[5], 10, 0, 1e-15);
  char buf[64];
  plot_tick_label(&t, t.v[1], buf, sizeof buf);
  CHECK(strcmp(buf, "2") == 0);

  plot_nice_ticks(-0.0312, 0.0287, 6, 1, &t); /* loose: range widens to ticks */
  CHECK(t.lo <= -0.0312 && t.hi >= 0.0287);
  CHECK_NEAR(t.v[1] - t.v[0], 0.01, 1e-12, 0); /* 0.0599 / 5 = 0.012 rounds to 0.01 */
  plot_tick_label(&t, 0.0, buf, sizeof buf);
  CHECK(strcmp(buf, "0.00") == 0); /* never "-0.00" */
  plot_tick_label(&t, -0.02, buf, sizeof buf);
  CHECK(strcmp(buf, "-0.02") == 0);

  plot_nice_ticks(0.13, 9.7, 6, 0, &t); /* tight: ticks inside the range */
  CHECK(t.lo == 0.13 && t.hi == 9.7);
  CHECK(t.v[0] >= 0.13 && t.v[t.n - 1] <= 9.7);

  plot_nice_ticks(2.5e-5, 9.1e-5, 6, 1, &t); /* small: shared exponent */
  CHECK(t.exponent == -4); /* ticks 2e-5 .. 1e-4 read 0.2 .. 1.0 x 10^-4 */
  plot_tick_label(&t, 4e-5, buf, sizeof buf);
  CHECK(strcmp(buf, "0.4") == 0);

  plot_nice_ticks(123456, 654321, 6, 1, &t);
  CHECK(t.exponent == 5);

  plot_nice_ticks(3, 3, 6, 1, &t); /* degenerate range is widened */
  CHECK(t.lo < 3 && t.hi > 3 && t.n >= 2);

  plot_log_ticks(0.003, 420, &t);
  CHECK_NEAR(t.lo, 1e-3, 1e-12, 0);
  CHECK_NEAR(t.hi, 1e3, 1e-12, 0);
  CHECK(t.n == 7);
  plot_log_ticks(1e-12, 1e12, &t); /* 24 decades: a stride keeps it readable */
  CHECK(t.n <= 9);
}

static void test_escaping(void) {
  ds_buf b;
  ds_buf_init(&b);
  plot_buf_xml(&b, "a<b & \"c\" 'd' >\x01");
  CHECK(strcmp(b.data, "a&lt;b &amp; &quot;c&quot; &#39;d&#39; &gt;") == 0);
  ds_buf_free(&b);
  ds_buf_init(&b);
  plot_buf_coord(&b, -0.04);
  ds_buf_puts(&b, ",");
  plot_buf_coord(&b, 12.25);
  ds_buf_puts(&b, ",");
  plot_buf_coord(&b, NAN);
  ds_buf_puts(&b, ",");
  plot_buf_coord(&b, -3.0);
  CHECK(strcmp(b.data, "0,12.3,0,-3") == 0 || strcmp(b.data, "0,12.2,0,-3") == 0);
  ds_buf_free(&b);

  plot_figure *f = plot_new("Cm & <Cmq> \"test\"", 0, 0);
  double x[3] = { 0, 1, 2 }, y[3] = { 1, NAN, 3 };
  plot_line(f, 0, x, y, 3, "a<b");
  plot_set_xlabel(f, 0, "x & y");
  char *svg = render(f, "escaping");
  CHECK(svg && strstr(svg, "Cm &amp; &lt;Cmq&gt; &quot;test&quot;"));
  CHECK(svg && strstr(svg, ">a&lt;b</text>"));
  free(svg);
  plot_free(f);
}

static void test_time(void) {
  enum { N = 10000 };
  double *t = malloc(N * sizeof *t), *a = malloc(N * sizeof *a), *c = malloc(N * sizeof *c),
         *q = malloc(N * sizeof *q);
  for (int i = 0; i < N; i++) {
    t[i] = i * 1e-3;
    a[i] = 0.17 * sin(2 * M_PI * 2 * t[i]) * exp(-0.1 * t[i]) + 0.002 * sin(937.0 * i);
    c[i] = -0.03 * sin(2 * M_PI * 2 * t[i] + 0.3);
    q[i] = 2.1 * cos(2 * M_PI * 2 * t[i]);
  }
  plot_channel ch[2] = { { "alpha", a }, { "Cm", c } }, ch2[1] = { { "q", q } };
  plot_figure *f = plot_new("Forced oscillation, 10 s at 1 kHz", 0, 0);
  ds_error err = { 0 };
  CHECK_OK(plot_time_history(f, t, N, ch, 2, ch2, 1, &err), err);
  CHECK(plot_panel_count(f) == 2);
  char *svg = render(f, "time");
  CHECK(svg && count_of(svg, "class=\"series line\"") == 3);
  CHECK(svg && strstr(svg, ">alpha</text>") && strstr(svg, ">Cm</text>") && strstr(svg, ">q</text>"));
  CHECK(svg && strstr(svg, "class=\"xlabel\"") && strstr(svg, ">t [s]</text>"));
  CHECK(svg && count_of(svg, "class=\"legend\"") == 2);
  CHECK(svg && count_of(svg, "class=\"xlabel\"") == 1); /* shared time axis: one label */
  CHECK(svg && strstr(svg, ">Forced oscillation, 10 s at 1 kHz</text>"));
  /* M4 decimation: 3 x 10,000 samples come out far smaller than 3 x 10,000 points */
  CHECK(svg && strlen(svg) < 150000);
  free(svg);
  plot_free(f);

  /* no samples / no channels are errors */
  f = plot_new(NULL, 0, 0);
  CHECK(plot_time_history(f, t, 0, ch, 1, NULL, 0, &err) == DS_EINVAL);
  CHECK(plot_time_history(f, t, N, ch, 0, NULL, 0, &err) == DS_EINVAL);
  plot_free(f);
  free(t);
  free(a);
  free(c);
  free(q);
}

static void test_smoothing_and_spectrum(void) {
  enum { N = 400 };
  double t[N], m[N], s[N], fr[N], pw[N];
  for (int i = 0; i < N; i++) {
    t[i] = i * 0.01;
    s[i] = sin(2 * M_PI * 0.5 * t[i]);
    m[i] = s[i] + 0.05 * sin(91.0 * i);
    fr[i] = i * 0.25;
    pw[i] = 1.0 / (1 + pow(fr[i] / 3.0, 4)) + 1e-6;
  }
  pw[0] = 0; /* zero power is skipped on the log axis */
  plot_figure *f = plot_new("Smoothing of alpha", 0, 520);
  ds_error err = { 0 };
  CHECK_OK(plot_smoothing(f, t, m, s, N, "alpha", &err), err);
  char *svg = render(f, "smoothing");
  CHECK(svg && strstr(svg, ">measured</text>") && strstr(svg, ">smoothed</text>"));
  CHECK(svg && strstr(svg, ">alpha - smoothed</text>"));
  CHECK(svg && count_of(svg, "class=\"panel\"") == 2);
  free(svg);
  plot_free(f);

  f = plot_new("Spectrum", 0, 0);
  CHECK_OK(plot_spectrum(f, fr, pw, N, 7.5, &err), err);
  svg = render(f, "spectrum");
  CHECK(svg && strstr(svg, "class=\"series vline\""));
  CHECK(svg && strstr(svg, "Wiener cutoff 7.5 Hz"));
  CHECK(svg && strstr(svg, ">10<tspan")); /* decade labels */
  free(svg);
  plot_free(f);

  f = plot_new(NULL, 0, 0);
  double zero[3] = { 0, 0, -1 };
  CHECK(plot_spectrum(f, fr, zero, 3, NAN, &err) == DS_EINVAL);
  CHECK(strstr(err.message, "positive") != NULL);
  plot_free(f);
}

static void test_histogram(void) {
  enum { N = 250 };
  double v[N];
  /* deterministic, roughly normal: sum of 12 uniforms from an LCG */
  unsigned long long st = 2026;
  for (int i = 0; i < N; i++) {
    double sum = 0;
    for (int k = 0; k < 12; k++) {
      st = st * 6364136223846793005ULL + 1442695040888963407ULL;
      sum += (double)(st >> 11) / 9007199254740992.0;
    }
    v[i] = -0.025 + 0.002 * (sum - 6);
  }
  plot_figure *f = plot_new("Cmq estimates", 0, 0);
  plot_hist_opts o = { 0, -0.025, 1, 0 };
  double mean, sd;
  ds_error err = { 0 };
  CHECK_OK(plot_histogram(f, v, N, &o, &mean, &sd, &err), err);
  plot_set_xlabel(f, 0, "Cmq");
  CHECK_NEAR(mean, -0.025, 0, 0.0005);
  CHECK_NEAR(sd, 0.002, 0.25, 0);
  char *svg = render(f, "histogram");
  CHECK(svg && strstr(svg, "class=\"series rects\""));
  CHECK(svg && strstr(svg, "class=\"series vline\""));
  CHECK(svg && strstr(svg, "truth = -0.025"));
  CHECK(svg && strstr(svg, "normal fit (mean"));
  CHECK(svg && strstr(svg, ">count</text>") && strstr(svg, ">Cmq</text>"));
  /* Freedman-Diaconis for 250 values gives ~10-20 bins */
  int bins = svg ? count_of(strstr(svg, "class=\"series rects\""), "<rect") : 0;
  CHECK(bins >= 5 && bins <= 40);
  free(svg);
  plot_free(f);

  /* failed runs (NaN) are left out and counted in the legend */
  f = plot_new(NULL, 0, 0);
  double some[4] = { 1, NAN, 2, INFINITY };
  CHECK_OK(plot_histogram(f, some, 4, &o, &mean, NULL, &err), err);
  CHECK_NEAR(mean, 1.5, 1e-15, 0);
  svg = render(f, "histogram_nan");
  CHECK(svg && strstr(svg, "estimates (n = 2; 2 not finite, left out)"));
  free(svg);
  plot_free(f);
  f = plot_new(NULL, 0, 0);
  double none[2] = { NAN, NAN };
  CHECK(plot_histogram(f, none, 2, &o, NULL, NULL, &err) == DS_EINVAL);
  CHECK(strstr(err.message, "none of the 2 values is finite") != NULL);
  plot_free(f);

  /* identical values: one bin, no crash, no normal curve (sd = 0) */
  f = plot_new(NULL, 0, 0);
  double same[4] = { 2, 2, 2, 2 };
  plot_hist_opts o2 = { 0, NAN, 1, 1 };
  CHECK_OK(plot_histogram(f, same, 4, &o2, &mean, &sd, &err), err);
  CHECK(sd == 0);
  free(render(f, "histogram_constant"));
  plot_free(f);
}

static void test_scatter_bars_pareto(void) {
  double x[12], y[12];
  for (int i = 0; i < 12; i++) {
    x[i] = i * 1.0;
    y[i] = -0.025 + 0.0004 * i + 0.0003 * sin(i * 7.0);
  }
  plot_figure *f = plot_new("Cmq against mean alpha", 0, 0);
  ds_error err = { 0 };
  CHECK_OK(plot_scatter(f, x, y, 12, "estimate", 1, 0, -0.025, "truth", 1, &err), err);
  plot_set_xlabel(f, 0, "mean alpha [deg]");
  plot_set_ylabel(f, 0, "Cmq");
  char *svg = render(f, "scatter");
  CHECK(svg && count_of(svg, "<circle") >= 12 + 1);
  CHECK(svg && strstr(svg, "class=\"series hline\""));
  CHECK(svg && strstr(svg, "least squares: y ="));
  free(svg);
  plot_free(f);

  const char *cats[5] = { "balance", "q", "turbulence", "blade_pass", "camera" };
  const char *sers[2] = { "Cma", "Cmq" };
  double vals[10] = { 0.1, 0.4, 0.2, 0.05, 0.3, 0.5, 0.9, -0.3, 0.1, 0.2 };
  double hw[10] = { 0.01, 0.03, 0.02, 0.01, 0.02, 0.04, 0.05, 0.02, 0.01, 0.02 };
  f = plot_new("Sensitivity of the estimates to each noise source", 0, 0);
  CHECK_OK(plot_bars(f, cats, 5, sers, 2, vals, hw, &err), err);
  plot_set_ylabel(f, 0, "std / std at nominal");
  svg = render(f, "bars");
  CHECK(svg && count_of(svg, "class=\"series rects\"") == 2);
  CHECK(svg && count_of(svg, "class=\"series errorbars\"") == 2);
  CHECK(svg && strstr(svg, ">turbulence</text>") && strstr(svg, ">Cmq</text>"));
  CHECK(svg && strstr(svg, "class=\"series hline\"")); /* negative bar: zero line */
  free(svg);
  plot_free(f);

  const char *eff[6] = { "A", "B", "AB", "C", "AC", "BC" };
  double ev[6] = { 0.8, -2.4, 0.1, 1.3, -0.05, 0.4 };
  f = plot_new("Effects on Cmq", 0, 0);
  CHECK_OK(plot_pareto(f, eff, ev, 6, 0.9, 1, &err), err);
  svg = render(f, "pareto");
  CHECK(svg && strstr(svg, "class=\"axis y2\""));
  CHECK(svg && strstr(svg, ">cumulative %</text>"));
  CHECK(svg && strstr(svg, "significance 0.9"));
  /* sorted: B (2.4) first, then C, A, BC, AB, AC */
  const char *pb = svg ? strstr(svg, ">B</text>") : NULL, *pc = svg ? strstr(svg, ">C</text>") : NULL;
  const char *pa = svg ? strstr(svg, ">A</text>") : NULL;
  CHECK(pb && pc && pa && pb < pc && pc < pa);
  free(svg);
  plot_free(f);
}

static void test_surface(void) {
  enum { NX = 30, NY = 25 };
  double x[NX], y[NY], z[NX * NY];
  for (int i = 0; i < NX; i++) x[i] = i * 10.0 / (NX - 1);
  for (int j = 0; j < NY; j++) y[j] = 1 + j * 2.0 / (NY - 1);
  for (int j = 0; j < NY; j++)
    for (int i = 0; i < NX; i++) z[j * NX + i] = -0.025 + 0.001 * (x[i] - 5) * (x[i] - 5) / 25 - 0.002 * (y[j] - 2) * (x[i] - 5) / 5;
  double px[9] = { 0, 10, 0, 10, 5, 5, 5, -2.07, 12.07 }, py[9] = { 1, 1, 3, 3, 2, 2, 2, 2, 2 };
  plot_figure *f = plot_new("Response surface of Cmq", 0, 460);
  ds_error err = { 0 };
  CHECK_OK(plot_surface(f, x, NX, y, NY, z, "Cmq", 8, px, py, 9, &err), err);
  plot_set_xlabel(f, 0, "mean alpha [deg]");
  plot_set_ylabel(f, 0, "frequency [Hz]");
  char *svg = render(f, "surface");
  CHECK(svg && strstr(svg, "class=\"series heatmap\""));
  CHECK(svg && strstr(svg, "class=\"contour\""));
  CHECK(svg && strstr(svg, "class=\"colorbar\""));
  CHECK(svg && strstr(svg, ">design points</text>"));
  /* 7 of the 9 points lie on the grid; the axial ones outside are clipped */
  const char *pts = svg ? strstr(svg, "class=\"series points\"") : NULL;
  CHECK(pts && count_of(pts, "<circle") >= 7);
  free(svg);
  plot_free(f);

  f = plot_new(NULL, 0, 0);
  double xbad[3] = { 0, 2, 1 };
  CHECK(plot_surface(f, xbad, 3, y, 2, z, NULL, 5, NULL, NULL, 0, &err) == DS_EINVAL);
  CHECK(strstr(err.message, "must increase") != NULL);
  plot_free(f);
}

static void test_generic(void) {
  /* clipping to fixed limits, log axes, all the markers, errors */
  plot_figure *f = plot_new("Generic", 500, 320);
  double x[5] = { -5, 0, 5, 10, 15 }, y[5] = { 1, 10, 100, 1000, 1e4 };
  plot_series *s = plot_line(f, 0, x, y, 5, "line");
  CHECK(s != NULL);
  plot_series *p = plot_points(f, 0, x, y, 5, "points");
  if (p) p->marker = PLOT_DIAMOND;
  plot_set_xlim(f, 0, 0, 10);
  plot_set_ylog(f, 0, 1);
  char *svg = render(f, "generic");
  /* 5 points, x = -5 and 15 outside the limits: 3 markers drawn */
  const char *pts = svg ? strstr(svg, "class=\"series points\"") : NULL;
  CHECK(pts && count_of(pts, "<path") == 3 + 1 /* legend swatch */);
  free(svg);
  plot_free(f);

  f = plot_new(NULL, 0, 0);
  double neg[2] = { -1, -2 };
  plot_line(f, 0, x, neg, 2, NULL);
  plot_set_ylog(f, 0, 1);
  ds_buf b;
  ds_buf_init(&b);
  ds_error err = { 0 };
  CHECK(plot_svg(f, 0, &b, &err) == DS_EINVAL);
  CHECK(strstr(err.message, "log y axis needs a positive value") != NULL);
  ds_buf_free(&b);
  plot_free(f);

  f = plot_new(NULL, 100, 60);
  plot_add_panel(f, 1);
  plot_add_panel(f, 1);
  CHECK(plot_add_panel(f, 1) == -1);
  plot_line(f, 0, x, y, 5, "a");
  ds_buf_init(&b);
  CHECK(plot_svg(f, 0, &b, &err) == DS_EINVAL); /* too small */
  ds_buf_free(&b);
  CHECK(plot_line(f, 7, x, y, 5, "bad panel") == NULL);
  ds_buf_init(&b);
  CHECK(plot_svg(f, 0, &b, &err) == DS_ENOMEM);
  ds_buf_free(&b);
  plot_free(f);

  /* an empty figure still renders its axes */
  f = plot_new("empty", 0, 0);
  free(render(f, "empty"));
  plot_free(f);

  /* writing into a missing folder fails with the path in the message */
  f = plot_new(NULL, 0, 0);
  CHECK(plot_save(f, "/nonexistent-dir/x.svg", &err) == DS_EIO);
  CHECK(strstr(err.message, "/nonexistent-dir/x.svg") != NULL);
  plot_free(f);
}

int main(void) {
  const char *bin = getenv("DYNSTAB_BINARY_DIR");
  snprintf(outdir, sizeof outdir, "%s/test-work/plot", bin ? bin : ".");
  char parent[1100];
  snprintf(parent, sizeof parent, "%s/test-work", bin ? bin : ".");
  mkdir(parent, 0777);
  mkdir(outdir, 0777);
  test_ticks();
  test_escaping();
  test_time();
  test_smoothing_and_spectrum();
  test_histogram();
  test_scatter_bars_pareto();
  test_surface();
  test_generic();
  return unit_done();
}
