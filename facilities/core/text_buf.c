/*
** text_buf.c — the growable buffer (text_buf.h).
*/
#include "text_buf.h"

#include <assert.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

char *ds_strdup(const char *s) {
  if (!s) return NULL;
  size_t n = strlen(s) + 1;
  char *d = malloc(n);
  if (d) memcpy(d, s, n);
  return d;
}

void ds_buf_init(ds_buf *b) { memset(b, 0, sizeof *b); }

void ds_buf_free(ds_buf *b) {
  free(b->data);
  memset(b, 0, sizeof *b);
}

int ds_buf_reserve(ds_buf *b, size_t extra) {
  assert(b->len <= b->cap);
  if (b->oom) return 0;
  if (extra > SIZE_MAX / 2 - b->len) {             /* the doubling below would wrap */
    b->oom = 1;
    return 0;
  }
  if (b->len + extra + 1 <= b->cap) return 1;
  size_t cap = b->cap ? b->cap : 4096;
  while (cap < b->len + extra + 1) cap *= 2;
  char *p = realloc(b->data, cap);
  if (!p) {
    b->oom = 1;
    return 0;
  }
  b->data = p;
  b->cap = cap;
  return 1;
}

void ds_buf_add(ds_buf *b, const void *p, size_t n) {
  if (!ds_buf_reserve(b, n)) return;
  if (n) memcpy(b->data + b->len, p, n);
  b->len += n;
  b->data[b->len] = '\0';
}

void ds_buf_puts(ds_buf *b, const char *s) { ds_buf_add(b, s, strlen(s)); }

void ds_buf_printf(ds_buf *b, const char *fmt, ...) {
  char small[512];   /* most pieces fit: one formatting pass */
  va_list ap;
  va_start(ap, fmt);
  int n = vsnprintf(small, sizeof small, fmt, ap);
  va_end(ap);
  if (n < 0) return;
  if ((size_t)n < sizeof small) {
    ds_buf_add(b, small, (size_t)n);
    return;
  }
  if (!ds_buf_reserve(b, (size_t)n)) return;
  va_start(ap, fmt);
  vsnprintf(b->data + b->len, (size_t)n + 1, fmt, ap);
  va_end(ap);
  b->len += (size_t)n;
}
