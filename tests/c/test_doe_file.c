/*
** test_doe_file.c — checks of stdlib/doe_file.h: a design with responses
** survives save -> load exactly and a second save is byte-identical; a CSV
** from another tool (no sidecar) is read with inferred factors; malformed
** CSV and JSON are reported with file, line and column.
*/
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "doe.h"
#include "doe_file.h"
#include "unit.h"

static char *slurp(const char *path) {
  FILE *fp = fopen(path, "rb");
  if (!fp) return NULL;
  fseek(fp, 0, SEEK_END);
  long n = ftell(fp);
  fseek(fp, 0, SEEK_SET);
  char *s = malloc((size_t)n + 1);
  s[fread(s, 1, (size_t)n, fp)] = '\0';
  fclose(fp);
  return s;
}

static void spit(const char *path, const char *text) {
  FILE *fp = fopen(path, "wb");
  fputs(text, fp);
  fclose(fp);
}

static void test_round_trip(void) {
  doe_factor f[3];
  memset(f, 0, sizeof f);
  strcpy(f[0].name, "mean_alpha"), strcpy(f[0].unit, "deg"), f[0].low = 0, f[0].high = 10 * M_PI / 180;
  strcpy(f[1].name, "frequency"), strcpy(f[1].unit, "Hz"), f[1].low = 1, f[1].high = 3;
  strcpy(f[2].name, "velocity"), f[2].low = 20.1, f[2].high = 60.7;
  doe_common c;
  doe_common_defaults(&c);
  c.seed = 2026;
  c.center = 3;
  doe_ccd_options o = { DOE_ALPHA_ROTATABLE, 0, 0, NULL, 0, 0, 0 };
  doe_design *d = NULL, *e = NULL;
  ds_error err;
  CHECK_OK(doe_central_composite(f, 3, &o, &c, &d, &err), err);
  double *y = malloc(d->n * sizeof *y);
  for (size_t r = 0; r < d->n; r++) y[r] = r == 4 ? NAN : sin((double)r) / 3.0;
  CHECK_OK(doe_add_response(d, "Cmq", y, &err), err);
  CHECK_OK(doe_file_save(d, "rt_design.csv", &err), err);
  int had = 0;
  CHECK_OK(doe_file_load("rt_design.csv", NULL, 0, &e, &had, &err), err);
  CHECK(had == 1);
  if (e) {
    CHECK(e->n == d->n && e->k == 3 && e->type == DOE_CENTRAL_COMPOSITE && e->seed == 2026 && e->alpha == d->alpha);
    CHECK(memcmp(e->x, d->x, d->n * 3 * sizeof(double)) == 0);
    CHECK(memcmp(e->run_order, d->run_order, d->n * sizeof(int)) == 0);
    CHECK(memcmp(e->std_order, d->std_order, d->n * sizeof(int)) == 0);
    CHECK(memcmp(e->pt_type, d->pt_type, d->n * sizeof(int)) == 0);
    CHECK(strcmp(e->factors[0].unit, "deg") == 0 && e->factors[0].high == d->factors[0].high);
    CHECK(e->nresp == 1 && strcmp(e->resp_name[0], "Cmq") == 0);
    int same = 1;
    for (size_t r = 0; r < d->n; r++)
      same &= r == 4 ? isnan(e->resp[r]) : e->resp[r] == y[r];
    CHECK(same);
    double maxc = 0;
    for (size_t i = 0; i < d->n * 3; i++) maxc = fmax(maxc, fabs(e->coded[i] - d->coded[i]));
    CHECK(maxc < 1e-14);
    CHECK_OK(doe_file_save(e, "rt_design2.csv", &err), err);
    char *a = slurp("rt_design.csv"), *b = slurp("rt_design2.csv");
    char *aj = slurp("rt_design.csv.json"), *bj = slurp("rt_design2.csv.json");
    CHECK(a && b && strcmp(a, b) == 0);
    CHECK(aj && bj && strcmp(aj, bj) == 0);
    const char *h = "run_order,std_order,block,pt_type,mean_alpha,frequency,velocity,Cmq\n";
    CHECK(strncmp(a, h, strlen(h)) == 0);
    CHECK(strstr(aj, "\"generators\"") && strstr(aj, "\"alpha\"") && strstr(aj, "\"seed\":\t2026"));
    /* the in-memory form is what save writes */
    char *csv = NULL, *json = NULL;
    CHECK_OK(doe_file_format(e, &csv, &json, &err), err);
    CHECK(csv && json && strcmp(csv, a) == 0 && strcmp(json, aj) == 0);
    free(csv), free(json);
    free(a), free(b), free(aj), free(bj);
  }
  doe_free(d), doe_free(e), free(y);
}

static void test_foreign(void) {
  /* as written by another tool: CRLF, a quoted header, spaces, no sidecar */
  spit("foreign.csv", "run_order,std_order,block,pt_type,\"temp\",press,yield\r\n"
                      "1,3,1,1,150,2.5, 61.2\r\n2,1,1,1,100,2.5,55\r\n3,2,1,1,150,1.0,\r\n4,4,1,0,125,1.75,58.1\r\n");
  remove("foreign.csv.json");
  const char *resp[] = { "yield" };
  doe_design *d = NULL;
  ds_error err;
  int had = 1;
  CHECK_OK(doe_file_load("foreign.csv", resp, 1, &d, &had, &err), err);
  CHECK(had == 0);
  if (d) {
    CHECK(d->k == 2 && d->n == 4 && d->nresp == 1 && d->type == DOE_EXTERNAL);
    CHECK(strcmp(d->factors[0].name, "temp") == 0 && d->factors[0].low == 100 && d->factors[0].high == 150);
    CHECK(d->coded[0] == 1.0 && d->coded[1] == 1.0 && d->coded[3 * 2] == 0.0 && d->coded[3 * 2 + 1] == 0.0);
    CHECK(d->resp[0] == 61.2 && isnan(d->resp[2]) && d->pt_type[3] == 0 && d->std_order[0] == 3);
  }
  doe_free(d);
  /* without the responses option every column is a factor: then the empty cell is an error */
  CHECK(doe_file_load("foreign.csv", NULL, 0, &d, NULL, &err) == DS_EPARSE);
  printf("%s\n", err.message);
  CHECK(strstr(err.message, "foreign.csv:4:") && strstr(err.message, "column 'yield'"));
}

static void expect_parse_error(const char *csv, const char *json, const char *want1, const char *want2) {
  spit("bad.csv", csv);
  if (json) spit("bad.csv.json", json);
  else remove("bad.csv.json");
  doe_design *d = NULL;
  ds_error err;
  ds_status st = doe_file_load("bad.csv", NULL, 0, &d, NULL, &err);
  CHECK(st == DS_EPARSE && d == NULL);
  if (st == DS_EPARSE) {
    printf("bad file: %s\n", err.message);
    CHECK(strstr(err.message, want1) != NULL);
    CHECK(!want2 || strstr(err.message, want2) != NULL);
  }
  doe_free(d);
}

static void test_bad_files(void) {
  const char *hdr = "run_order,std_order,block,pt_type,a,b\n";
  char buf[512];
  expect_parse_error("run,std_order,block,pt_type,a\n1,1,1,1,2\n", NULL, "bad.csv:1:1: expected column 'run_order'", "got 'run,std_order");
  expect_parse_error("run_order,std_order,block,pt_type\n1,1,1,1\n", NULL, "bad.csv:1:34:", "at least one factor");
  snprintf(buf, sizeof buf, "%s1,1,1,1,0,1\n2,2,1,1,1,x7\n", hdr);
  expect_parse_error(buf, NULL, "bad.csv:3:11: expected a finite number", "column 'b', got 'x7'");
  snprintf(buf, sizeof buf, "%s1,1,1,1,0,1\n2,2,1,1,1\n", hdr);
  expect_parse_error(buf, NULL, "bad.csv:3:10: expected 6 fields as in the header, found 5", NULL);
  snprintf(buf, sizeof buf, "%s1,1,1,1,0,1\n2,2.5,1,1,1,0\n", hdr);
  expect_parse_error(buf, NULL, "bad.csv:3:3: expected an integer in column 'std_order'", "got '2.5'");
  snprintf(buf, sizeof buf, "%s1,1,1,1,0,1\n2,2,1,1,0,0\n", hdr);
  expect_parse_error(buf, NULL, "factor column 'a' is constant", NULL);
  snprintf(buf, sizeof buf, "%s1,1,1,1,0,1\n", hdr);
  expect_parse_error(buf, "{\n  \"format\": \"dynstab-design\",\n  \"factors\": [ {\"name\": \"a\", \"low\": 0 \"high\": 1} ]\n}\n",
                     "bad.csv.json:3:", "malformed JSON");
  expect_parse_error(buf, "{\"format\": \"dynstab-design\", \"factors\": [{\"name\": \"a\", \"low\": 0, \"high\": 1}, {\"name\": \"c\", \"low\": 0, \"high\": 1}]}",
                     "sidecar bad.csv.json names factor 'c'", NULL);
  expect_parse_error(buf, "{\"format\": \"dynstab-design\", \"factors\": [{\"name\": \"a\", \"low\": 1, \"high\": 0}]}",
                     "factor 'a': expected finite numbers \"low\" < \"high\"", NULL);
  expect_parse_error("run_order,std_order,block,pt_type,Mean Alpha\n1,1,1,1,0\n", NULL, "bad.csv:1:35:", "got 'Mean Alpha'");
  doe_design *d = NULL;
  ds_error err;
  CHECK(doe_file_load("no_such_design.csv", NULL, 0, &d, NULL, &err) == DS_EIO && strstr(err.message, "no_such_design.csv"));
}

int main(void) {
  test_round_trip();
  test_foreign();
  test_bad_files();
  return unit_done();
}
