/*
** text_buf.h — the one growable buffer dynstab builds text and bytes in:
** SVG plots and HTML reports (stdlib/plot.c, report.c), design files
** (stdlib/doe_file.c) and the byte encoding of campaign runs sent between
** MPI ranks (stdlib/campaign_result.c).
**
** After an allocation failure `oom` is set and further appends are
** ignored, so a writer appends freely and checks once at the end. Also
** the one string copy that takes NULL (ds_strdup), for the figure and
** report models. The data
** are kept NUL-terminated (data is NULL until the first append), so a
** text buffer can be handed to anything that wants a C string; binary
** contents are read through len.
*/
#ifndef DS_TEXT_BUF_H
#define DS_TEXT_BUF_H

#include <stddef.h>

typedef struct ds_buf {
  char *data;
  size_t len, cap;   /* cap counts the terminating NUL */
  int oom;           /* an allocation failed: the contents are incomplete */
} ds_buf;

void ds_buf_init(ds_buf *b);
/* Frees the data and leaves b empty (and reusable). */
void ds_buf_free(ds_buf *b);
/* Room for `extra` more bytes (and the NUL); 0 once oom is set. */
int ds_buf_reserve(ds_buf *b, size_t extra);
void ds_buf_add(ds_buf *b, const void *p, size_t n);
void ds_buf_puts(ds_buf *b, const char *s);
void ds_buf_printf(ds_buf *b, const char *fmt, ...)
#if defined(__GNUC__)
  __attribute__((format(printf, 2, 3)))
#endif
  ;

/* A malloc'ed copy of s; NULL for a NULL s (and when out of memory). */
char *ds_strdup(const char *s);

#endif
