/*
** atomic_file.c — temporary file + rename (atomic_file.h).
*/
#include "atomic_file.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

ds_status ds_atomic_open(ds_atomic_file *af, const char *path, ds_error *err) {
  memset(af, 0, sizeof *af);
  af->path = path;
  size_t plen = strlen(path);
  af->tmp = malloc(plen + 16);
  if (!af->tmp) return ds_fail(err, DS_ENOMEM, "out of memory writing '%s'", path);
  snprintf(af->tmp, plen + 16, "%s.tmp-XXXXXX", path);
  int fd = mkstemp(af->tmp);
  if (fd < 0) {
    ds_status st = ds_fail(err, DS_EIO, "cannot create a temporary file beside '%s': %s", path, strerror(errno));
    free(af->tmp);
    af->tmp = NULL;
    return st;
  }
  fchmod(fd, 0644); /* mkstemp makes 0600; a data file is for others to read */
  af->fp = fdopen(fd, "w");
  if (!af->fp) {
    int e = errno;
    close(fd);
    unlink(af->tmp);
    free(af->tmp);
    af->tmp = NULL;
    return ds_fail(err, DS_EIO, "cannot write '%s': %s", path, strerror(e));
  }
  /* a big buffer: CSV rows are many small writes */
  setvbuf(af->fp, NULL, _IOFBF, 1 << 16);
  return DS_OK;
}

void ds_atomic_abort(ds_atomic_file *af) {
  if (af->fp) fclose(af->fp);
  if (af->tmp) unlink(af->tmp);
  free(af->tmp);
  af->fp = NULL;
  af->tmp = NULL;
}

ds_status ds_atomic_commit(ds_atomic_file *af, ds_error *err) {
  if (!af->fp) return ds_fail(err, DS_EIO, "'%s' was not opened for writing", af->path);
  int bad = ferror(af->fp), e = errno;
  if (fflush(af->fp) != 0) bad = 1, e = errno;
  if (fsync(fileno(af->fp)) != 0 && errno != EINVAL) bad = 1, e = errno;
  if (fclose(af->fp) != 0) bad = 1, e = errno;
  af->fp = NULL;
  ds_status st = DS_OK;
  if (bad)
    st = ds_fail(err, DS_EIO, "error writing '%s': %s (nothing was written)", af->path, strerror(e));
  else if (rename(af->tmp, af->path) != 0)
    st = ds_fail(err, DS_EIO, "cannot rename the temporary file to '%s': %s", af->path, strerror(errno));
  if (st != DS_OK) unlink(af->tmp);
  free(af->tmp);
  af->tmp = NULL;
  return st;
}

ds_status ds_write_file_atomic(const char *path, const void *data, size_t n, ds_error *err) {
  ds_atomic_file af;
  ds_status st = ds_atomic_open(&af, path, err);
  if (st != DS_OK) return st;
  if (n && fwrite(data, 1, n, af.fp) != n) {
    int e = errno;
    ds_atomic_abort(&af);
    return ds_fail(err, DS_EIO, "error writing '%s': %s (nothing was written)", path, strerror(e));
  }
  return ds_atomic_commit(&af, err);
}
