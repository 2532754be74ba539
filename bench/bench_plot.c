/*
** bench_plot.c — cost of the plotting and report engines on the sizes a
** study produces: a 10,000-sample time history (one and three channels,
** two panels), a 250-value histogram, a 41 x 41 response surface, and a
** report with all of them rendered to HTML. Prints ms per render and the
** SVG size. Built, never run by ctest (bench/run.sh runs it).
*/
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "plot.h"
#include "report.h"

static double now_ms(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

/* Renders f `reps` times; prints the mean time and the size. */
static void time_render(const char *what, const plot_figure *f, int reps) {
  ds_buf b;
  ds_error err = { 0 };
  size_t size = 0;
  double t0 = now_ms();
  for (int k = 0; k < reps; k++) {
    ds_buf_init(&b);
    if (plot_svg(f, 0, &b, &err) != DS_OK) {
      fprintf(stderr, "%s: %s\n", what, err.message);
      exit(1);
    }
    size = b.len;
    ds_buf_free(&b);
  }
  double ms = (now_ms() - t0) / reps;
  printf("%-44s %8.3f ms  %8zu bytes\n", what, ms, size);
}

int main(void) {
  enum { N = 10000 };
  double *t = malloc(N * sizeof *t), *a = malloc(N * sizeof *a), *c = malloc(N * sizeof *c),
         *q = malloc(N * sizeof *q);
  for (int i = 0; i < N; i++) {
    t[i] = i * 1e-3;
    a[i] = 0.17 * sin(2 * M_PI * 2 * t[i]) + 0.003 * sin(i * 12.9898);
    c[i] = -0.03 * sin(2 * M_PI * 2 * t[i] + 0.3);
    q[i] = 2.1 * cos(2 * M_PI * 2 * t[i]);
  }
  ds_error err = { 0 };
  plot_channel one[1] = { { "alpha", a } };
  plot_figure *f1 = plot_new("one channel", 0, 0);
  plot_time_history(f1, t, N, one, 1, NULL, 0, &err);
  time_render("time history, 10,000 samples, 1 channel", f1, 50);

  plot_channel two[2] = { { "alpha", a }, { "Cm", c } }, p2[1] = { { "q", q } };
  plot_figure *f3 = plot_new("three channels", 0, 560);
  plot_time_history(f3, t, N, two, 2, p2, 1, &err);
  time_render("time history, 10,000 samples, 3 ch, 2 panels", f3, 50);

  double v[250];
  for (int i = 0; i < 250; i++) v[i] = -0.025 + 0.002 * sin(i * 12.9898) * cos(i * 78.233);
  plot_figure *fh = plot_new("histogram", 0, 0);
  plot_hist_opts o = { 0, -0.025, 1, 0 };
  plot_histogram(fh, v, 250, &o, NULL, NULL, &err);
  time_render("histogram, 250 values, normal fit", fh, 200);

  enum { G = 41 };
  double gx[G], gy[G], z[G * G];
  for (int i = 0; i < G; i++) {
    gx[i] = i / (G - 1.0);
    gy[i] = 1 + 2 * i / (G - 1.0);
  }
  for (int j = 0; j < G; j++)
    for (int i = 0; i < G; i++) z[j * G + i] = (gx[i] - 0.5) * (gx[i] - 0.5) - 0.1 * gx[i] * gy[j];
  plot_figure *fs = plot_new("surface", 0, 480);
  plot_surface(fs, gx, G, gy, G, z, "Cmq", 8, NULL, NULL, 0, &err);
  time_render("response surface, 41 x 41, 8 contours", fs, 50);

  rpt_report *r = rpt_new("bench");
  const plot_figure *figs[4] = { f1, f3, fh, fs };
  for (int k = 0; k < 4; k++) {
    ds_buf b;
    ds_buf_init(&b);
    plot_svg(figs[k], 0, &b, &err);
    rpt_figure(r, b.data, "figure", &err);
    ds_buf_free(&b);
  }
  rpt_text(r, "Some **prose** with a [link](#figure-1).", &err);
  double t0 = now_ms();
  size_t size = 0;
  for (int k = 0; k < 50; k++) {
    ds_buf b;
    ds_buf_init(&b);
    rpt_render_html(r, &b, &err);
    size = b.len;
    ds_buf_free(&b);
  }
  printf("%-44s %8.3f ms  %8zu bytes\n", "report HTML with the 4 figures", (now_ms() - t0) / 50, size);
  rpt_free(r);
  plot_free(f1);
  plot_free(f3);
  plot_free(fh);
  plot_free(fs);
  free(t);
  free(a);
  free(c);
  free(q);
  return 0;
}
