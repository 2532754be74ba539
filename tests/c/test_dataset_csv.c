/*
** test_dataset_csv.c — CSV round trip (bit-exact), metadata, every
** malformed-file path with its line:column message, atomic saving, and
** reading the Twin Otter reference file.
*/
#include <dirent.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <unistd.h>

#include "dataset.h"
#include "dataset_csv.h"
#include "rng.h"
#include "unit.h"

static ds_dataset *sample_set(size_t n) {
  ds_dataset *ds = ds_dataset_new(n);
  double *t = ds_dataset_add(ds, "t", "s", NULL);
  double *a = ds_dataset_add(ds, "alpha", "rad", NULL);
  double *c = ds_dataset_add(ds, "Cm", "", NULL);
  double *w = ds_dataset_add(ds, "wild", "m/s^2", NULL);
  ds_rng r;
  ds_rng_init(&r, 3, 0, 9);
  for (size_t i = 0; i < n; i++) {
    t[i] = 0.001 * (double)i + 1e-9 * ds_rng_uniform(&r); /* not round numbers */
    a[i] = ds_rng_normal(&r) * 0.1;
    c[i] = ds_rng_normal(&r) * 1e-300;                     /* tiny and subnormal-adjacent */
    w[i] = (i % 3 == 0 ? -1 : 1) * ds_rng_uniform(&r) * 1e300;
  }
  c[0] = 5e-324; /* the smallest subnormal */
  c[1] = -0.0;
  ds_dataset_set_text(ds, "facility", "TDT \"forced\" oscillation\\n,=");
  ds_dataset_set_text(ds, "looks_like_a_number", "42");
  ds_dataset_set_number(ds, "truth.Cmq", -0.025);
  ds_dataset_set_number(ds, "truth.Cma", 1.0 / 3.0);
  return ds;
}

static void test_round_trip(void) {
  ds_dataset *ds = sample_set(2000);
  ds_error err;
  const char *path = "roundtrip.csv";
  CHECK_OK(ds_csv_save(ds, path, NULL, &err), err);
  ds_dataset *back = ds_csv_load(path, NULL, &err);
  CHECK(back != NULL);
  if (!back) {
    fprintf(stderr, "%s\n", err.message);
    ds_dataset_free(ds);
    return;
  }
  CHECK(back->nsamples == ds->nsamples && back->nchannels == ds->nchannels);
  int exact = 1;
  for (size_t k = 0; k < ds->nchannels; k++) {
    CHECK(strcmp(back->channels[k].name, ds->channels[k].name) == 0);
    CHECK(strcmp(back->channels[k].unit, ds->channels[k].unit) == 0);
    /* bit-exact: compare the representations, which also tells -0 from 0 */
    exact &= memcmp(back->channels[k].values, ds->channels[k].values, ds->nsamples * sizeof(double)) == 0;
  }
  CHECK(exact);
  CHECK(signbit(ds_dataset_find(back, "Cm")->values[1]));
  double v;
  CHECK(ds_dataset_get_number(back, "truth.Cma", &v) && memcmp(&v, &(double){ 1.0 / 3.0 }, sizeof v) == 0);
  CHECK(ds_dataset_get_number(back, "truth.Cmq", &v) && v == -0.025);
  const char *fac = ds_dataset_get_text(back, "facility");
  CHECK(fac && strcmp(fac, "TDT \"forced\" oscillation\\n,=") == 0);
  const char *num = ds_dataset_get_text(back, "looks_like_a_number");
  CHECK(num && strcmp(num, "42") == 0);  /* text stays text */
  /* tab-separated */
  ds_csv_options o;
  ds_csv_defaults(&o);
  o.delimiter = '\t';
  CHECK_OK(ds_csv_save(ds, "roundtrip.tsv", &o, &err), err);
  ds_dataset *tsv = ds_csv_load("roundtrip.tsv", &o, &err);
  CHECK(tsv && memcmp(tsv->channels[3].values, ds->channels[3].values, ds->nsamples * sizeof(double)) == 0);
  ds_dataset_free(tsv);
  ds_dataset_free(back);
  ds_dataset_free(ds);
  remove(path);
  remove("roundtrip.tsv");
}

static void test_reading_details(void) {
  ds_error err;
  const char *text =
    "# a comment line\r\n"
    "# some prose = not a key\r\n"
    "#facility=VST\r\n"
    "# run = 17\r\n"
    "\r\n"
    " t [ s ] , alpha[deg],  Cm\r\n"
    "0, 1.5e0 ,2\r\n"
    "\r\n"
    "0.5,-2,  3   \r\n";
  ds_csv_options keep;
  ds_csv_defaults(&keep);
  keep.convert_units = 0;   /* this case is about parsing; units_si has its own tests */
  ds_dataset *ds = ds_csv_parse(text, strlen(text), "x.csv", &keep, &err);
  CHECK(ds != NULL);
  if (!ds) {
    fprintf(stderr, "%s\n", err.message);
    return;
  }
  CHECK(ds->nsamples == 2 && ds->nchannels == 3);
  CHECK(strcmp(ds->channels[0].unit, "s") == 0 && strcmp(ds->channels[1].unit, "deg") == 0);
  CHECK(ds->channels[2].unit[0] == 0);
  CHECK(ds->channels[1].values[0] == 1.5 && ds->channels[2].values[1] == 3);
  double run;
  CHECK(ds_dataset_get_number(ds, "run", &run) && run == 17);
  CHECK(ds_dataset_get_text(ds, "facility") && strcmp(ds_dataset_get_text(ds, "facility"), "VST") == 0);
  CHECK(ds->nmeta == 2);
  ds_dataset_free(ds);
  /* the time column need not be first; "t" is put first */
  const char *t2 = "alpha,t\n1,0\n2,1\n";
  ds = ds_csv_parse(t2, strlen(t2), "y.csv", NULL, &err);
  CHECK(ds && strcmp(ds->channels[0].name, "t") == 0 && ds->channels[1].values[1] == 2);
  ds_dataset_free(ds);
  /* without the time requirement any columns do */
  ds_csv_options o;
  ds_csv_defaults(&o);
  o.require_time = 0;
  const char *t3 = "x,y\n3,1\n1,2\n";
  ds = ds_csv_parse(t3, strlen(t3), "z.csv", &o, &err);
  CHECK(ds && ds->nsamples == 2);
  ds_dataset_free(ds);
}

static void test_malformed(void) {
  struct { const char *name, *text, *want; } cases[] = {
    { "empty", "", "empty.csv:1:1: expected a header line such as 't [s],alpha [rad]', found an empty file" },
    { "blank", "\n  \n\n", "found an empty file" },
    { "only comments", "# a = 1\n# b = 2\n", "only comments.csv:2: expected a header line after the comments" },
    { "missing header", "0,1,2\n1,2,3\n", "missing header.csv:1:1: expected a header line of channel names" },
    { "no t", "x [m],y\n1,2\n", "no t.csv:1:8: expected a time column ('t', or 'time'" },
    { "duplicate", "t,alpha,beta,alpha\n0,1,2,3\n", "duplicate.csv:1:14: duplicate channel name 'alpha' (also column 2" },
    { "empty name", "t,,alpha\n0,1,2\n", "empty name.csv:1:3: expected a channel name in the header, found nothing" },
    { "unit unclosed", "t [s,alpha\n0,1\n", "unit unclosed.csv:1:5: expected ']' to close the unit of channel 't'" },
    { "unit junk", "t [s]x,alpha\n0,1\n", "unit junk.csv:1:6: expected the delimiter after the unit" },
    { "no rows", "t,alpha\n", "no rows.csv:1: expected data rows after the header" },
    { "short row", "t,alpha,Cm\n0,1,2\n1,2\n", "short row.csv:3:4: expected 3 fields as in the header, found 2" },
    { "long row", "t,alpha\n0,1\n1,2,3,4\n", "long row.csv:3:5: expected 2 fields as in the header, found 4" },
    { "not a number", "t [s],alpha [rad]\n0,1\n0.01,abc\n", "not a number.csv:3:6: expected a number for channel 'alpha', found 'abc'" },
    { "trailing junk", "t,alpha\n0,1.5x\n", "trailing junk.csv:2:3: expected a number for channel 'alpha', found '1.5x'" },
    { "empty field", "t,alpha,Cm\n0,,2\n", "empty field.csv:2:3: empty cell for channel 'alpha'" },
    { "nan", "t,alpha\n0,NaN\n", "nan.csv:2:3: expected a finite number for channel 'alpha', found 'NaN'" },
    { "inf", "t,alpha\n0,-inf\n", "inf.csv:2:3: expected a finite number for channel 'alpha', found '-inf'" },
    { "overflow", "t,alpha\n0,1e999\n", "overflow.csv:2:3: expected a finite number for channel 'alpha', found '1e999'" },
    { "t repeats", "alpha,t\n1,0\n2,0.01\n3,0.01\n", "t repeats.csv:4:3: expected the sample time to increase: t = 0.01 is not after t = 0.01 (line 3)" },
    { "t decreases", "t\n0\n2\n1\n", "t decreases.csv:4:1: expected the sample time to increase" },
    { "comment in data", "t\n0\n# x = 1\n1\n", "comment in data.csv:3:1: expected a data row, found a comment" },
    { "meta no key", "# = 3\nt\n0\n", "meta no key.csv:1:3: expected a metadata key before '='" },
    { "meta dup", "# a = 3\n# a = 4\nt\n0\n", "meta dup.csv:2:3: duplicate metadata key 'a'" },
    { "meta quote", "# a = \"open\nt\n0\n", "meta quote.csv:1:12: expected the closing '\"'" },
    { "binary", "t\n0\n1\0\n", "binary.csv:3:2: expected text, found a NUL byte" },
  };
  for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
    char name[64];
    snprintf(name, sizeof name, "%s.csv", cases[i].name);
    size_t len = strlen(cases[i].text);
    if (strcmp(cases[i].name, "binary") == 0) len = 7;
    ds_error err;
    ds_error_clear(&err);
    ds_dataset *ds = ds_csv_parse(cases[i].text, len, name, NULL, &err);
    CHECK(ds == NULL);
    CHECK(err.status == DS_EPARSE);
    if (!strstr(err.message, cases[i].want))
      fprintf(stderr, "case '%s': message\n  %s\nlacks\n  %s\n", cases[i].name, err.message, cases[i].want);
    CHECK(strstr(err.message, cases[i].want) != NULL);
    ds_dataset_free(ds);
  }
  ds_error err;
  CHECK(ds_csv_load("no/such/file.csv", NULL, &err) == NULL && err.status == DS_EIO);
  CHECK(strstr(err.message, "cannot open 'no/such/file.csv'") != NULL);
}

static int leftover_temps(void) {
  int n = 0;
  DIR *d = opendir(".");
  struct dirent *e;
  while (d && (e = readdir(d)))
    if (strstr(e->d_name, ".tmp-")) n++;
  if (d) closedir(d);
  return n;
}

static void test_atomic_save(void) {
  ds_error err;
  ds_dataset *small = sample_set(10);
  CHECK_OK(ds_csv_save(small, "keep.csv", NULL, &err), err);
  FILE *f = fopen("keep.csv", "rb");
  char before[8192];
  size_t nb = fread(before, 1, sizeof before, f);
  fclose(f);
  /* 1: a value the format cannot hold is refused before anything is written */
  ds_dataset *bad = sample_set(10);
  bad->channels[1].values[4] = NAN;
  CHECK(ds_csv_save(bad, "keep.csv", NULL, &err) == DS_EINVAL);
  CHECK(strstr(err.message, "channel 'alpha' sample 5 is nan") != NULL);
  /* 2: a write that fails half way (file size limit) leaves the old file
  ** whole and no temporary behind */
  ds_dataset *big = sample_set(200000);
  struct rlimit old, lim;
  getrlimit(RLIMIT_FSIZE, &old);
  lim = old;
  lim.rlim_cur = 100000;
  signal(SIGXFSZ, SIG_IGN);
  setrlimit(RLIMIT_FSIZE, &lim);
  ds_status st = ds_csv_save(big, "keep.csv", NULL, &err);
  setrlimit(RLIMIT_FSIZE, &old);
  CHECK(st == DS_EIO);
  CHECK(strstr(err.message, "error writing 'keep.csv'") != NULL);
  f = fopen("keep.csv", "rb");
  char after[8192];
  size_t na = fread(after, 1, sizeof after, f);
  fclose(f);
  CHECK(na == nb && memcmp(before, after, nb) == 0);
  CHECK(leftover_temps() == 0);
  /* 3: a folder that does not exist */
  CHECK(ds_csv_save(small, "no/such/dir/x.csv", NULL, &err) == DS_EIO);
  CHECK(strstr(err.message, "cannot create a temporary file beside 'no/such/dir/x.csv'") != NULL);
  /* 4: names the header cannot hold */
  ds_dataset_add(small, "a,b", "", NULL);
  CHECK(ds_csv_save(small, "keep.csv", NULL, &err) == DS_EINVAL && strstr(err.message, "'a,b'"));
  ds_dataset_free(small);
  ds_dataset_free(bad);
  ds_dataset_free(big);
  remove("keep.csv");
}

static void test_twin_otter(void) {
  ds_error err;
  ds_dataset *ds = ds_csv_load(DYNSTAB_REFERENCE_DIR "/twin-otter/twin_otter_lon_018.csv", NULL, &err);
  CHECK(ds != NULL);
  if (!ds) {
    fprintf(stderr, "%s\n", err.message);
    return;
  }
  CHECK(ds->nsamples == 401 && ds->nchannels == 6);
  CHECK(strcmp(ds->channels[1].name, "alpha") == 0 && strcmp(ds->channels[1].unit, "rad") == 0);
  double dt;
  CHECK_OK(ds_dataset_sample_interval(ds, &dt, &err), err);
  CHECK_NEAR(dt, 0.02, 1e-12, 0);
  ds_dataset_free(ds);
}

int main(void) {
  test_round_trip();
  test_reading_details();
  test_malformed();
  test_atomic_save();
  test_twin_otter();
  return unit_done();
}
