/* SPDX-License-Identifier: GPL-3.0-or-later */
/* case_tables.c: the input tables of a case (mesh.table, drive.table): a CSV file named by a
   case key, read relative to the case file, whose first two columns are numbers under a fixed
   header; every refusal names FILE:LINE and the key */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gd_internal.h"

enum { ROWS_MAX = 1048576 };

static int pairs_fail(gd_error *err, const char *name, size_t line, const char *key,
                      const char *what) {
  return gdi_fail(err, GD_EFORMAT, "%s:%zu: %s: %s", name, line, key, what);
}

/* one field as a finite number (surrounding blanks allowed) */
static int parse_number(const char *f, size_t len, double *v) {
  char buf[128];
  while (len && (*f == ' ' || *f == '\t')) f++, len--;
  while (len && (f[len - 1] == ' ' || f[len - 1] == '\t' || f[len - 1] == '\r')) len--;
  if (len == 0 || len >= sizeof buf) return -1;
  memcpy(buf, f, len);
  buf[len] = 0;
  /* decimal text only: strtod would also take hex floats, "nan" and "inf" */
  for (size_t i = 0; i < len; i++)
    if (!strchr("0123456789+-.eE", buf[i])) return -1;
  char *end;
  errno = 0;
  *v = strtod(buf, &end);
  if (*end || errno == ERANGE || !isfinite(*v)) return -1;
  return 0;
}

int gdi_csv_pairs_parse(const char *text, size_t len, const gdi_csv_pairs_spec *sp, double **x_out,
                        double **y_out, size_t *n_out, size_t *lines_out, gd_error *err) {
  *x_out = *y_out = NULL;
  *n_out = 0;
  if (lines_out) *lines_out = 0;
  size_t cap = 0, n = 0, line = 0, cols = 0, pos = 0;
  double *xs = NULL, *ys = NULL;
  int rc = GD_OK;
  char msg[256];
  bool blank_seen = false;
  const size_t hl = strlen(sp->header);
  while (pos < len && !rc) {
    /* one line */
    size_t end = pos;
    while (end < len && text[end] != '\n') end++;
    const char *l = text + pos;
    size_t ll = end - pos;
    pos = end + 1;
    line++;
    if (ll && l[ll - 1] == '\r') ll--;
    if (memchr(l, 0, ll)) {
      rc = pairs_fail(err, sp->name, line, sp->key, "a NUL byte; the file must be plain text");
      break;
    }
    if (line == 1) {
      /* the header, optionally followed by further named columns */
      if (ll < hl || memcmp(l, sp->header, hl) != 0 || (ll > hl && l[hl] != ',')) {
        snprintf(msg, sizeof msg,
                 "the header must be exactly %s (further columns may follow after a comma)",
                 sp->header);
        rc = pairs_fail(err, sp->name, line, sp->key, msg);
        break;
      }
      cols = 1;
      for (size_t i = 0; i < ll; i++) cols += l[i] == ',';
      continue;
    }
    if (ll == 0) {
      blank_seen = true;
      continue;
    }
    if (blank_seen) {
      rc = pairs_fail(err, sp->name, line, sp->key,
                      "a row after a blank line; blank lines may only end the file");
      break;
    }
    /* split on commas: the first two fields are the numbers, the count must match */
    size_t nf = 1, c1 = ll, c2 = ll;
    for (size_t i = 0; i < ll; i++)
      if (l[i] == ',') {
        if (nf == 1) c1 = i;
        else if (nf == 2) c2 = i;
        nf++;
      }
    if (nf != cols) {
      snprintf(msg, sizeof msg, "%zu fields where the header has %zu; every row is %s,%s[,...]",
               nf, cols, sp->x, sp->y);
      rc = pairs_fail(err, sp->name, line, sp->key, msg);
      break;
    }
    double a, b;
    if (parse_number(l, c1, &a) || parse_number(l + c1 + 1, (nf > 2 ? c2 : ll) - c1 - 1, &b)) {
      snprintf(msg, sizeof msg, "%s and %s must be finite numbers, written in decimal", sp->x,
               sp->y);
      rc = pairs_fail(err, sp->name, line, sp->key, msg);
      break;
    }
    if (n == cap) {
      if (cap >= ROWS_MAX) {
        rc = pairs_fail(err, sp->name, line, sp->key, "more than 1048576 rows");
        break;
      }
      cap = cap ? 2 * cap : 64;
      double *p = realloc(xs, cap * sizeof *p);
      if (p) xs = p;
      double *q = realloc(ys, cap * sizeof *q);
      if (q) ys = q;
      if (!p || !q) {
        rc = gdi_fail(err, GD_ENOMEM, "%s: no memory for the table", sp->name);
        break;
      }
    }
    xs[n] = a, ys[n] = b, n++;
  }
  if (!rc && line == 0) {
    snprintf(msg, sizeof msg, "empty file; the first line must be %s", sp->header);
    rc = pairs_fail(err, sp->name, 1, sp->key, msg);
  }
  if (rc) {
    free(xs);
    free(ys);
    return rc;
  }
  *x_out = xs, *y_out = ys, *n_out = n;
  if (lines_out) *lines_out = line;
  return GD_OK;
}

int gdi_table_fail(gd_error *err, const gdi_csv_pairs_spec *sp, size_t line, const char *what) {
  if (sp->arrays)
    return gdi_fail(err, GD_EINVAL, "%s, row %zu: %s: %s", sp->name, line - 2, sp->key, what);
  return pairs_fail(err, sp->name, line, sp->key, what);
}

int gdi_table_arrays(const gdi_csv_pairs_spec *sp, const double *x, const double *y, size_t n,
                     double **x_out, double **y_out, gd_error *err) {
  *x_out = *y_out = NULL;
  if (!x || !y)
    return gdi_fail(err, GD_EINVAL, "%s: %s: a NULL array for %zu rows", sp->name, sp->key, n);
  if (n > ROWS_MAX)
    return gdi_table_fail(err, sp, (size_t)ROWS_MAX + 2, "more than 1048576 rows");
  char msg[256];
  for (size_t i = 0; i < n; i++)
    if (!isfinite(x[i]) || !isfinite(y[i])) {
      snprintf(msg, sizeof msg, "%s = %g, %s = %g; %s and %s must be finite numbers", sp->x, x[i],
               sp->y, y[i], sp->x, sp->y);
      return gdi_table_fail(err, sp, i + 2, msg);
    }
  double *xs = malloc((n ? n : 1) * sizeof *xs), *ys = malloc((n ? n : 1) * sizeof *ys);
  if (!xs || !ys) {
    free(xs);
    free(ys);
    return gdi_fail(err, GD_ENOMEM, "%s: no memory for the table", sp->name);
  }
  memcpy(xs, x, n * sizeof *xs);
  memcpy(ys, y, n * sizeof *ys);
  *x_out = xs, *y_out = ys;
  return GD_OK;
}

int gdi_case_file_read(const gd_case *c, const char *key, const char *file, char **buf_out,
                       size_t *len_out, char *path, size_t path_size, gd_error *err) {
  char where[GD_PATH_MAX + 64];
  *buf_out = NULL;
  *len_out = 0;
  if (!file[0])
    GD_FAIL(err, GD_EINVAL, "%s: needs a file name", gd_case_where(c, key, where, sizeof where));
  const char *slash = strrchr(c->source, '/');
  if (file[0] != '/' && slash)
    snprintf(path, path_size, "%.*s/%s", (int)(slash - c->source), c->source, file);
  else
    snprintf(path, path_size, "%s", file);
  FILE *f = fopen(path, "rb");
  if (!f && strcmp(file, GDI_ARRAYS_NAME) == 0)
    GD_FAIL(err, GD_EINVAL, "%s: %s stands for a table that was given as arrays "
            "(gd_model_create_inputs); a case read for its files needs the table as a file",
            gd_case_where(c, key, where, sizeof where), file);
  if (!f)
    GD_FAIL(err, GD_EIO, "%s: cannot open %s: %s", gd_case_where(c, key, where, sizeof where), path,
            strerror(errno));
  size_t cap = 1 << 16, len = 0;
  char *buf = malloc(cap);
  while (buf) {
    size_t got = fread(buf + len, 1, cap - len, f);
    len += got;
    if (len < cap) break;
    char *b = cap < (1u << 28) ? realloc(buf, 2 * cap) : NULL;
    if (!b) {
      free(buf);
      buf = NULL;
      break;
    }
    buf = b, cap *= 2;
  }
  int bad = ferror(f);
  fclose(f);
  if (!buf || bad) {
    free(buf);
    GD_FAIL(err, GD_EIO, "%s: cannot read %s", gd_case_where(c, key, where, sizeof where), path);
  }
  *buf_out = buf;
  *len_out = len;
  return GD_OK;
}
