/*
** test_atomic_file.c — the one atomic writer (atomic_file.h): a written
** file has exactly the bytes given and mode 0644, an existing target is
** replaced whole, a failure leaves the target as it was and no temporary
** behind, and an aborted writer leaves nothing.
*/
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "atomic_file.h"
#include "unit.h"

static size_t read_all(const char *path, char *buf, size_t size) {
  FILE *f = fopen(path, "rb");
  if (!f) return (size_t)-1;
  size_t n = fread(buf, 1, size, f);
  fclose(f);
  return n;
}

/* Files in the current folder whose name starts with prefix. */
static int count_prefix(const char *prefix) {
  DIR *d = opendir(".");
  int n = 0;
  struct dirent *e;
  while (d && (e = readdir(d)))
    if (strncmp(e->d_name, prefix, strlen(prefix)) == 0) n++;
  if (d) closedir(d);
  return n;
}

int main(void) {
  char dir[] = "/tmp/ds_atomic_XXXXXX";
  CHECK(mkdtemp(dir) != NULL);
  CHECK(chdir(dir) == 0);
  ds_error err;
  ds_error_clear(&err);
  char buf[64];

  CHECK_OK(ds_write_file_atomic("a.txt", "hello", 5, &err), err);
  CHECK(read_all("a.txt", buf, sizeof buf) == 5 && memcmp(buf, "hello", 5) == 0);
  struct stat sb;
  CHECK(stat("a.txt", &sb) == 0 && (sb.st_mode & 0777) == 0644);
  CHECK_OK(ds_write_file_atomic("a.txt", "hi", 2, &err), err);   /* replaced whole, not overwritten in place */
  CHECK(read_all("a.txt", buf, sizeof buf) == 2 && memcmp(buf, "hi", 2) == 0);
  CHECK(count_prefix("a.txt.tmp") == 0);

  /* a folder that does not exist: refused, nothing written */
  CHECK(ds_write_file_atomic("no/such/dir/b.txt", "x", 1, &err) == DS_EIO);
  CHECK(strstr(err.message, "cannot create a temporary file beside 'no/such/dir/b.txt'") != NULL);

  /* streamed and abandoned: the target keeps its content, no temporary left */
  ds_atomic_file af;
  CHECK_OK(ds_atomic_open(&af, "a.txt", &err), err);
  fputs("partial", af.fp);
  ds_atomic_abort(&af);
  CHECK(read_all("a.txt", buf, sizeof buf) == 2 && memcmp(buf, "hi", 2) == 0);
  CHECK(count_prefix("a.txt.tmp") == 0);

  /* a commit that fails (the temporary removed behind the writer's back, so
  ** the rename fails): an error naming the target, which keeps its content */
  CHECK_OK(ds_atomic_open(&af, "a.txt", &err), err);
  fputs("new", af.fp);
  CHECK(unlink(af.tmp) == 0);
  CHECK(ds_atomic_commit(&af, &err) == DS_EIO);
  CHECK(strstr(err.message, "'a.txt'") != NULL);
  CHECK(read_all("a.txt", buf, sizeof buf) == 2 && memcmp(buf, "hi", 2) == 0);

  unlink("a.txt");
  CHECK(chdir("/") == 0 && rmdir(dir) == 0);
  return unit_done();
}
