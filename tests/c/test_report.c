/*
** test_report.c — the report engine (stdlib/report.h) and SHA-256
** (stdlib/sha256.h): FIPS 180 vectors, numbers with uncertainty, the HTML
** (well formed, self-contained, safe Markdown, blocks in order, the stamp)
** and the Markdown output with its SVG files.
*/
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "plot.h"
#include "report.h"
#include "sha256.h"
#include "unit.h"
#include "xmlcheck.h"

static void test_sha256(void) {
  char hex[65];
  /* FIPS 180-2 appendix B and the NIST examples */
  dsl_sha256_hex("abc", 3, hex);
  CHECK(strcmp(hex, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad") == 0);
  dsl_sha256_hex("", 0, hex);
  CHECK(strcmp(hex, "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855") == 0);
  const char *two = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
  dsl_sha256_hex(two, strlen(two), hex);
  CHECK(strcmp(hex, "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1") == 0);
  const char *four = "abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmnhijklmnoijklmnopjklmnopqklmnopqrlmnopqrsmnopqrstnopqrstu";
  dsl_sha256_hex(four, strlen(four), hex);
  CHECK(strcmp(hex, "cf5b16a778af8380036ce59e7b0492370b249b11e8f07a51afac45037afee9d1") == 0);
  /* one million 'a', fed in uneven pieces to exercise the block buffer */
  dsl_sha256 c;
  dsl_sha256_init(&c);
  char a[997];
  memset(a, 'a', sizeof a);
  size_t left = 1000000;
  while (left) {
    size_t n = left < sizeof a ? left : sizeof a;
    dsl_sha256_update(&c, a, n);
    left -= n;
  }
  unsigned char d[32];
  dsl_sha256_final(&c, d);
  for (int i = 0; i < 32; i++) snprintf(hex + 2 * i, 3, "%02x", d[i]);
  CHECK(strcmp(hex, "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0") == 0);
  /* 55, 56 and 64 bytes: the padding edge cases */
  char m[64];
  memset(m, 'a', sizeof m);
  dsl_sha256_hex(m, 55, hex);
  CHECK(strcmp(hex, "9f4390f8d30c2dd92ec9f095b65e2b9ae9b0a925a5258e241c9f1e910f734318") == 0);
  dsl_sha256_hex(m, 56, hex);
  CHECK(strcmp(hex, "b35439a4ac6f0948b6d6f9e3c6af0f5f590ce20f1bde7090ef7970686ec6738a") == 0);
  dsl_sha256_hex(m, 64, hex);
  CHECK(strcmp(hex, "ffe054fe7ae0cb6dc65c3af9b61d5209f439851db43d0ba5997337df154668eb") == 0);
}

static void test_numbers(void) {
  char buf[128];
  rpt_format_uncertain(-0.025034, 0.00041, buf, sizeof buf);
  CHECK(strcmp(buf, "-0.02503 \u00b1 0.00041") == 0);
  rpt_format_uncertain(1.2345, 0.5, buf, sizeof buf);
  CHECK(strcmp(buf, "1.23 \u00b1 0.50") == 0);
  rpt_format_uncertain(12345.6, 230, buf, sizeof buf);
  CHECK(strcmp(buf, "12350 \u00b1 230") == 0);
  rpt_format_uncertain(-0.0004, 0.012, buf, sizeof buf);
  CHECK(strcmp(buf, "0.000 \u00b1 0.012") == 0); /* no "-0.000" */
  rpt_format_uncertain(2.5034e-9, 4.1e-11, buf, sizeof buf);
  CHECK(strcmp(buf, "(2.503 \u00b1 0.041)\u00d710\u207b\u2079") == 0);
  /* issue 15: fixed notation with the uncertainty's digits, not (-1.200041 ± 0.000025)×10⁻¹ */
  rpt_format_uncertain(-0.1200041, 0.0000025, buf, sizeof buf);
  CHECK(strcmp(buf, "-0.1200041 \u00b1 0.0000025") == 0);
  rpt_format_uncertain(0.0012, 0.0000031, buf, sizeof buf);
  CHECK(strcmp(buf, "0.0012000 \u00b1 0.0000031") == 0);
  /* engineering notation outside [1e-3, 1e6): powers of ten in steps of 3 */
  rpt_format_uncertain(1.23456e-5, 2.1e-7, buf, sizeof buf);
  CHECK(strcmp(buf, "(12.35 \u00b1 0.21)\u00d710\u207b\u2076") == 0);
  rpt_format_uncertain(4.5678e7, 1.2e5, buf, sizeof buf);
  CHECK(strcmp(buf, "(45.68 \u00b1 0.12)\u00d710\u2076") == 0);
  rpt_format_uncertain(0.17, 0, buf, sizeof buf);
  CHECK(strcmp(buf, "0.17 \u00b1 0") == 0);
  rpt_format_uncertain(0.17, NAN, buf, sizeof buf);
  CHECK(strcmp(buf, "0.17") == 0);
  rpt_format_number(250, buf, sizeof buf);
  CHECK(strcmp(buf, "250") == 0);
  rpt_format_number(-0.0250341234, buf, sizeof buf);
  CHECK(strcmp(buf, "-0.02503") == 0);
  rpt_format_number(-0.17, buf, sizeof buf);
  CHECK(strcmp(buf, "-0.17") == 0);
  rpt_format_number(12345.67, buf, sizeof buf);
  CHECK(strcmp(buf, "12346") == 0);
  rpt_format_number(3.37281e-06, buf, sizeof buf);
  CHECK(strcmp(buf, "3.373e-06") == 0);
  rpt_format_number(NAN, buf, sizeof buf);
  CHECK(strcmp(buf, "NaN") == 0);
}

static char *slurp(const char *path) {
  FILE *f = fopen(path, "rb");
  if (!f) return NULL;
  fseek(f, 0, SEEK_END);
  long n = ftell(f);
  fseek(f, 0, SEEK_SET);
  char *s = malloc((size_t)n + 1);
  if (s && fread(s, 1, (size_t)n, f) != (size_t)n) n = 0;
  if (s) s[n] = '\0';
  fclose(f);
  return s;
}

static void test_report(const char *dir) {
  setenv("SOURCE_DATE_EPOCH", "1786000000", 1);
  rpt_report *r = rpt_new("Study <1> & \"two\"");
  ds_error err = { 0 };
  CHECK(r != NULL);
  CHECK_OK(rpt_text(r, "## Setup\n\nThe *capsule* swings. <script>alert(1)</script> [x](javascript:alert(1))", &err), err);
  CHECK_OK(rpt_code(r, "local x = 10*deg -- ten degrees\nprint(\"a<b\", [[long]])\n", "lua", 0, &err), err);
  CHECK_OK(rpt_output(r, "a<b\tlong\n", &err), err);
  plot_figure *f = plot_new("Fig & one", 0, 0);
  double x[3] = { 0, 1, 2 }, y[3] = { 1, 4, 9 };
  plot_line(f, 0, x, y, 3, "y");
  ds_buf svg;
  ds_buf_init(&svg);
  CHECK_OK(plot_svg(f, 1, &svg, &err), err);
  CHECK_OK(rpt_figure(r, svg.data, "A line & a caption", &err), err);
  CHECK_OK(rpt_figure(r, svg.data, NULL, &err), err);
  ds_buf_free(&svg);
  plot_free(f);
  const char *hdr[3] = { "parameter", "estimate", "n" };
  rpt_cell cells[6] = { { RPT_CELL_TEXT, "Cmq|x", 0, 0 }, { RPT_CELL_UNCERTAIN, NULL, -0.025034, 0.00041 },
                        { RPT_CELL_NUMBER, NULL, 250, 0 },   { RPT_CELL_TEXT, "Cma", 0, 0 },
                        { RPT_CELL_UNCERTAIN, NULL, -0.17, 0.0021 }, { RPT_CELL_EMPTY, NULL, 0, 0 } };
  CHECK_OK(rpt_table(r, hdr, 3, cells, 2, "Estimates", &err), err);
  CHECK_OK(rpt_error(r, "study.lua:3: boom", &err), err);
  CHECK_OK(rpt_code(r, "print('later')", "lua", RPT_CODE_NOT_RUN, &err), err);
  CHECK_OK(rpt_stamp_seed(r, "campaign", "2026", &err), err);
  CHECK_OK(rpt_stamp_seed(r, "campaign", "2027", &err), err); /* last one wins */
  CHECK_OK(rpt_stamp_note(r, "runs", "250", &err), err);
  CHECK_OK(rpt_stamp_script_text(r, "study.lua", "abc", 3, &err), err);
  CHECK(strcmp(rpt_script_hash(r), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad") == 0);
  CHECK(rpt_block_count(r) == 8);
  CHECK(rpt_figure_count(r) == 2);

  CHECK(rpt_figure(r, "<p>no</p>", NULL, &err) == DS_EINVAL);
  CHECK(strstr(err.message, "not SVG") != NULL);
  CHECK(rpt_table(r, hdr, 0, cells, 0, NULL, &err) == DS_EINVAL);
  CHECK(rpt_stamp_script(r, "/nonexistent/study.lua", &err) == DS_EIO);
  CHECK(strstr(err.message, "/nonexistent/study.lua") != NULL);

  ds_buf b;
  ds_buf_init(&b);
  CHECK_OK(rpt_render_html(r, &b, &err), err);
  const char *h = b.data;
  char why[200] = "";
  int ok = xml_check(strstr(h, "<html"), 1, why, sizeof why);
  CHECK(ok);
  if (!ok) fprintf(stderr, "report HTML: %s\n", why);
  CHECK(strstr(h, "<title>Study &lt;1&gt; &amp; &quot;two&quot;</title>") != NULL);
  CHECK(strstr(h, "Content-Security-Policy") != NULL);
  CHECK(strstr(h, "<script") == NULL);           /* raw HTML dropped by cmark's safe mode */
  CHECK(strstr(h, "javascript:") == NULL);
  CHECK(strstr(h, "<em>capsule</em>") != NULL);
  /* no URL but the SVG namespace (an identifier, never fetched) */
  CHECK(count_of(h, "https://") == 0);
  CHECK(count_of(h, "http://") == count_of(h, "http://www.w3.org/2000/svg"));
  CHECK(count_of(h, "<svg") == 2);
  CHECK(count_of(h, "<?xml") == 0);              /* the declaration is dropped when inlining */
  CHECK(strstr(h, "<b>Figure 1.</b> A line &amp; a caption") != NULL);
  CHECK(strstr(h, "<b>Figure 2.</b></figcaption>") != NULL);
  CHECK(strstr(h, "<span class=\"kw\">local</span>") != NULL);
  CHECK(strstr(h, "<span class=\"com\">-- ten degrees</span>") != NULL);
  CHECK(strstr(h, "<span class=\"str\">&quot;a&lt;b&quot;</span>") != NULL);
  CHECK(strstr(h, "-0.02503 \u00b1 0.00041") != NULL);
  CHECK(strstr(h, "<td>Cmq|x</td>") != NULL);
  CHECK(strstr(h, "pre class=\"error\"") != NULL);
  CHECK(strstr(h, "pre class=\"code not-run\"") != NULL);
  CHECK(strstr(h, "2026-08-06 07:06:40 UTC") != NULL); /* SOURCE_DATE_EPOCH */
  CHECK(strstr(h, "campaign = 2027") != NULL && strstr(h, "campaign = 2026") == NULL);
  CHECK(strstr(h, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad") != NULL);
  CHECK(strstr(h, "Lua 5.4") != NULL && strstr(h, "SUNDIALS") != NULL && strstr(h, "cmark") != NULL);
  CHECK(strstr(h, "(git ") != NULL);
  /* blocks in order */
  const char *p1 = strstr(h, "Setup"), *p2 = strstr(h, "pre class=\"code\""), *p3 = strstr(h, "pre class=\"output\""),
             *p4 = strstr(h, "<figure"), *p5 = strstr(h, "<table class=\"data\""), *p6 = strstr(h, "pre class=\"error\""),
             *p7 = strstr(h, "Reproducibility");
  CHECK(p1 && p2 && p3 && p4 && p5 && p6 && p7 && p1 < p2 && p2 < p3 && p3 < p4 && p4 < p5 && p5 < p6 && p6 < p7);
  ds_buf_free(&b);

  char path[1200];
  snprintf(path, sizeof path, "%s/engine.html", dir);
  CHECK_OK(rpt_save(r, path, &err), err);
  char *disk = slurp(path);
  CHECK(disk && strncmp(disk, "<!DOCTYPE html>", 15) == 0);
  free(disk);

  snprintf(path, sizeof path, "%s/engine.md", dir);
  CHECK_OK(rpt_save(r, path, &err), err);
  char *md = slurp(path);
  /* the title is text, not markup: entities for <, > and & (issue 14 item 5) */
  CHECK(md && strncmp(md, "# Study &lt;1&gt; &amp; \"two\"", 29) == 0);
  CHECK(md && strstr(md, "![Figure 1](engine-fig1.svg)\n\n**Figure 1.** A line &amp; a caption") != NULL);
  CHECK(md && strstr(md, "```lua\nlocal x = 10*deg") != NULL);
  CHECK(md && strstr(md, "| Cmq\\|x | -0.02503 \u00b1 0.00041 | 250 |") != NULL);
  CHECK(md && strstr(md, "## Reproducibility") != NULL);
  free(md);
  snprintf(path, sizeof path, "%s/engine-fig2.svg", dir);
  char *fig = slurp(path);
  CHECK(fig && strncmp(fig, "<?xml", 5) == 0 && strstr(fig, "</svg>"));
  if (fig) CHECK(xml_check(fig, 0, why, sizeof why));
  free(fig);

  snprintf(path, sizeof path, "%s/engine.pdf", dir);
  CHECK(rpt_save(r, path, &err) == DS_EINVAL);
  CHECK(strstr(err.message, ".html") != NULL);
  CHECK(rpt_save(r, "/nonexistent-dir/x.html", &err) == DS_EIO);

  /* a code block holding a fence gets a longer one */
  rpt_report *r2 = rpt_new(NULL);
  CHECK(strcmp(rpt_title(r2), "dynstab report") == 0);
  CHECK_OK(rpt_code(r2, "s = [[\n```\n]]", "lua", 0, &err), err);
  ds_buf_init(&b);
  CHECK_OK(rpt_render_markdown(r2, "x", &b, &err), err);
  CHECK(strstr(b.data, "````lua\n") != NULL);
  ds_buf_free(&b);
  rpt_free(r2);
  rpt_free(r);
}

int main(void) {
  const char *bin = getenv("DYNSTAB_BINARY_DIR");
  char dir[1024], parent[1100];
  snprintf(parent, sizeof parent, "%s/test-work", bin ? bin : ".");
  snprintf(dir, sizeof dir, "%s/test-work/report", bin ? bin : ".");
  mkdir(parent, 0777);
  mkdir(dir, 0777);
  test_sha256();
  test_numbers();
  test_report(dir);
  return unit_done();
}
