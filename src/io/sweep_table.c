/* SPDX-License-Identifier: GPL-3.0-or-later */
/* sweep_table.c: reader of a sweep's sweep.csv and poincare.csv, by the writer's column names */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "fsutil.h"

/* ---- a CSV file split in place ---- */

typedef struct csv {
  char path[GD_PATH_MAX + 16];
  char *text;      /* the file, its commas and newlines replaced by NULs */
  char *next;      /* the next line */
  size_t line;     /* number of the line last split (1 = the header) */
  char **field;    /* the fields of that line */
  size_t nfields, cap;
} csv;

static void csv_free(csv *c) {
  free(c->text);
  free(c->field);
  memset(c, 0, sizeof *c);
}

static int csv_open(csv *c, const char *dir, const char *name, gd_error *err) {
  memset(c, 0, sizeof *c);
  int rc = gdi_path_join(c->path, sizeof c->path, dir, name, err);
  if (!rc) rc = gdi_fs_read_all(c->path, &c->text, NULL, err);
  c->next = c->text;
  return rc;
}

/* split the next line into c->field; 0 at the end of the file, 1 with a line, or an error */
static int csv_line(csv *c, gd_error *err) {
  if (!c->next || !*c->next) return 0;
  char *p = c->next, *end = strchr(p, '\n');
  if (!end) GD_FAIL(err, GD_EFORMAT, "%s:%zu: the last line is not complete", c->path, c->line + 1);
  *end = '\0';
  c->next = end + 1;
  c->line++;
  c->nfields = 0;
  for (;;) {
    if (c->nfields == c->cap) {
      size_t ncap = c->cap ? 2 * c->cap : 64;
      char **nf = realloc(c->field, ncap * sizeof *nf);
      if (!nf) GD_FAIL(err, GD_ENOMEM, "%s: out of memory", c->path);
      c->field = nf;
      c->cap = ncap;
    }
    c->field[c->nfields++] = p;
    char *comma = strchr(p, ',');
    if (!comma) break;
    *comma = '\0';
    p = comma + 1;
  }
  return 1;
}

/* field k of the current line as a number (the writer's %.17g, nan and inf included) */
static int csv_number(const csv *c, size_t k, const char *name, double *v, gd_error *err) {
  const char *s = c->field[k];
  char *end = NULL;
  errno = 0;
  *v = strtod(s, &end);
  if (!*s || *end || (errno == ERANGE && fabs(*v) > 1.0))
    GD_FAIL(err, GD_EFORMAT, "%s:%zu: column %s: \"%s\" is not a number", c->path, c->line,
            name, s);
  return GD_OK;
}

/* field k as a count (a whole number >= 0) */
static int csv_count(const csv *c, size_t k, const char *name, size_t *v, gd_error *err) {
  double x;
  int rc = csv_number(c, k, name, &x, err);
  if (rc) return rc;
  if (!(x >= 0 && x == floor(x) && x < 9007199254740992.0))
    GD_FAIL(err, GD_EFORMAT, "%s:%zu: column %s: \"%s\" is not a count", c->path, c->line, name,
            c->field[k]);
  *v = (size_t)x;
  return GD_OK;
}

/* field k as a string of fewer than n bytes into dst */
static int csv_string(const csv *c, size_t k, const char *name, char *dst, size_t n,
                      gd_error *err) {
  size_t len = strlen(c->field[k]);
  if (len >= n)
    GD_FAIL(err, GD_EFORMAT, "%s:%zu: column %s: \"%s\" is longer than %zu bytes", c->path,
            c->line, name, c->field[k], n - 1);
  memcpy(dst, c->field[k], len + 1);
  return GD_OK;
}

/* the header field k must be name */
static int csv_expect(const csv *c, size_t k, const char *name, gd_error *err) {
  if (k >= c->nfields || strcmp(c->field[k], name) != 0)
    GD_FAIL(err, GD_EFORMAT, "%s:1: column %zu must be %s (found %s): not a table of this "
            "geardyn's sweep", c->path, k + 1, name, k < c->nfields ? c->field[k] : "nothing");
  return GD_OK;
}

/* every line after the header has the header's number of fields */
static int csv_width(const csv *c, size_t want, gd_error *err) {
  if (c->nfields != want)
    GD_FAIL(err, GD_EFORMAT, "%s:%zu: %zu fields, the header has %zu", c->path, c->line,
            c->nfields, want);
  return GD_OK;
}

/* ---- sweep.csv ---- */

typedef enum { C_DBL, C_INT, C_SIZE, C_STR } col_kind;

typedef struct column {
  const char *name;  /* as in the header, with the unit */
  col_kind kind;
  size_t off, size;
} column;

#define R_(m) offsetof(gd_sweep_table_row, m)
#define DBL(name, m) {name, C_DBL, R_(m), 0}

/* the columns after the parameters, in the order gd_sweep_write_tables writes them */
static const column columns[] = {
    {"status", C_STR, R_(status), sizeof(((gd_sweep_table_row *)0)->status)},
    {"continued", C_INT, R_(continued), 0},
    DBL("t_end[s]", t_end),
    DBL("contact_loss_fraction", contact_loss_fraction),
    DBL("single_sided_impacts", single_sided_impacts),
    DBL("double_sided_impacts", double_sided_impacts),
    DBL("dte_rms[m]", dte_rms),
    DBL("dynamic_factor", dynamic_factor),
    DBL("driven_speed_min[rad/s]", speed_min),
    DBL("driven_speed_max[rad/s]", speed_max),
    DBL("load_torque_mean[N m]", load_mean),
    DBL("load_torque_duty", load_duty),
    DBL("load_switches", load_switches),
    DBL("y1_min[m]", range[0]),
    DBL("y1_max[m]", range[1]),
    DBL("z1_min[m]", range[2]),
    DBL("z1_max[m]", range[3]),
    DBL("y2_min[m]", range[4]),
    DBL("y2_max[m]", range[5]),
    DBL("z2_min[m]", range[6]),
    DBL("z2_max[m]", range[7]),
    DBL("h_min[m]", h_min),
    DBL("h_max[m]", h_max),
    DBL("lyapunov[1/s]", lyapunov),
    DBL("lyapunov_err[1/s]", lyapunov_err),
    {"poincare_points", C_SIZE, R_(npoincare), 0},
    {"regime", C_STR, R_(regime), GD_SWEEP_REGIME_MAX},
};
enum { NCOLUMNS = sizeof columns / sizeof columns[0], NLEAD = 3 };

/* the header of sweep.csv: row, point, branch, the keys up to "status", then the columns */
static int sweep_header(const csv *c, gd_sweep_table *t, gd_error *err) {
  int rc = GD_OK;
  static const char *const lead[NLEAD] = {"row", "point", "branch"};
  for (size_t k = 0; k < NLEAD && !rc; k++) rc = csv_expect(c, k, lead[k], err);
  if (rc) return rc;
  size_t k = NLEAD;
  while (k < c->nfields && strcmp(c->field[k], "status") != 0) {
    if (t->nparams == GD_SWEEP_MAX_PARAMS)
      GD_FAIL(err, GD_EFORMAT, "%s:1: more than %d parameter columns before status", c->path,
              GD_SWEEP_MAX_PARAMS);
    if (strlen(c->field[k]) >= GD_SWEEP_KEY_MAX || !*c->field[k])
      GD_FAIL(err, GD_EFORMAT, "%s:1: column %zu: not a case key", c->path, k + 1);
    strcpy(t->key[t->nparams++], c->field[k]);
    k++;
  }
  if (t->nparams == 0)
    GD_FAIL(err, GD_EFORMAT, "%s:1: no parameter column between branch and status", c->path);
  for (size_t j = 0; j < NCOLUMNS && !rc; j++) rc = csv_expect(c, k + j, columns[j].name, err);
  if (!rc && c->nfields != k + NCOLUMNS)
    GD_FAIL(err, GD_EFORMAT, "%s:1: %zu columns after regime", c->path, c->nfields - k - NCOLUMNS);
  return rc;
}

static int sweep_line(const csv *c, const gd_sweep_table *t, size_t index, gd_sweep_table_row *r,
                      gd_error *err) {
  int rc = csv_width(c, NLEAD + t->nparams + NCOLUMNS, err);
  if (!rc) rc = csv_count(c, 0, "row", &r->row, err);
  if (!rc && r->row != index)
    rc = gdi_fail(err, GD_EFORMAT, "%s:%zu: row %zu where row %zu belongs", c->path, c->line,
                  r->row, index);
  if (!rc) rc = csv_count(c, 1, "point", &r->point, err);
  if (!rc) rc = csv_string(c, 2, "branch", r->branch, sizeof r->branch, err);
  for (size_t j = 0; j < t->nparams && !rc; j++)
    rc = csv_number(c, NLEAD + j, t->key[j], &r->value[j], err);
  for (size_t j = 0; j < NCOLUMNS && !rc; j++) {
    const column *col = &columns[j];
    size_t k = NLEAD + t->nparams + j;
    void *v = (char *)r + col->off;
    size_t n = 0;
    switch (col->kind) {
      case C_DBL: rc = csv_number(c, k, col->name, (double *)v, err); break;
      case C_INT:
        rc = csv_count(c, k, col->name, &n, err);
        *(int *)v = (int)n;
        break;
      case C_SIZE: rc = csv_count(c, k, col->name, (size_t *)v, err); break;
      case C_STR: rc = csv_string(c, k, col->name, (char *)v, col->size, err); break;
    }
  }
  /* no regime is written as "-" */
  if (!rc && strcmp(r->regime, "-") == 0) r->regime[0] = '\0';
  return rc;
}

/* ---- poincare.csv ---- */

static int samples_header(const csv *c, gd_sweep_table *t, gd_error *err) {
  static const char *const lead[NLEAD] = {"row", "point", "branch"};
  int rc = GD_OK;
  for (size_t k = 0; k < NLEAD && !rc; k++) rc = csv_expect(c, k, lead[k], err);
  for (size_t j = 0; j < t->nparams && !rc; j++) rc = csv_expect(c, NLEAD + j, t->key[j], err);
  size_t k = NLEAD + t->nparams;
  if (!rc) rc = csv_expect(c, k, "t[s]", err);
  for (int o = 0; o < GD_SWEEP_NOBS && !rc; o++) {
    char name[64];
    snprintf(name, sizeof name, "%s[%s]", gd_sweep_obs_name(o), gd_sweep_obs_unit(o));
    rc = csv_expect(c, k + 1 + (size_t)o, name, err);
  }
  if (!rc && c->nfields != k + 1 + GD_SWEEP_NOBS)
    GD_FAIL(err, GD_EFORMAT, "%s:1: %zu columns after the observables", c->path,
            c->nfields - k - 1 - GD_SWEEP_NOBS);
  return rc;
}

/* one sample; its row, point, branch and parameter values must be those of its sweep.csv row */
static int sample_line(const csv *c, const gd_sweep_table *t, gd_sweep_table_sample *s,
                       gd_error *err) {
  size_t k = NLEAD + t->nparams;
  int rc = csv_width(c, k + 1 + GD_SWEEP_NOBS, err);
  size_t point = 0;
  if (!rc) rc = csv_count(c, 0, "row", &s->row, err);
  if (!rc && s->row >= t->nrows)
    GD_FAIL(err, GD_EFORMAT, "%s:%zu: row %zu: sweep.csv has %zu rows", c->path, c->line,
            s->row, t->nrows);
  if (!rc) rc = csv_count(c, 1, "point", &point, err);
  if (rc) return rc;
  const gd_sweep_table_row *r = &t->rows[s->row];
  bool same = point == r->point && strcmp(c->field[2], r->branch) == 0;
  for (size_t j = 0; j < t->nparams && !rc; j++) {
    double v;
    rc = csv_number(c, NLEAD + j, t->key[j], &v, err);
    same = same && (v == r->value[j] || (isnan(v) && isnan(r->value[j])));
  }
  if (!rc && !same)
    GD_FAIL(err, GD_EFORMAT, "%s:%zu: point, branch or parameters differ from row %zu of "
            "sweep.csv", c->path, c->line, s->row);
  if (!rc) rc = csv_number(c, k, "t[s]", &s->t, err);
  for (int o = 0; o < GD_SWEEP_NOBS && !rc; o++)
    rc = csv_number(c, k + 1 + (size_t)o, gd_sweep_obs_name(o), &s->obs[o], err);
  return rc;
}

/* the header and each line of one table */
typedef int (*header_fn)(const csv *c, gd_sweep_table *t, gd_error *err);
typedef int (*line_fn)(const csv *c, gd_sweep_table *t, size_t index, void *item, gd_error *err);

static int sweep_item(const csv *c, gd_sweep_table *t, size_t index, void *item, gd_error *err) {
  memset(item, 0, sizeof(gd_sweep_table_row));
  return sweep_line(c, t, index, item, err);
}

static int sample_item(const csv *c, gd_sweep_table *t, size_t index, void *item, gd_error *err) {
  (void)index;
  return sample_line(c, t, item, err);
}

/* read dir/name: its header by header, then each line into (*items)[*n] (size bytes each,
   the array grown as needed) by line */
static int read_table(const char *dir, const char *name, gd_sweep_table *t, header_fn header,
                      line_fn line, void **items, size_t *n, size_t size, gd_error *err) {
  csv c;
  int rc = csv_open(&c, dir, name, err);
  int got = rc ? rc : csv_line(&c, err);
  if (got == 0) rc = gdi_fail(err, GD_EFORMAT, "%s: empty (no header)", c.path);
  else if (got < 0) rc = got;
  if (!rc) rc = header(&c, t, err);
  size_t cap = 0;
  while (!rc && (got = csv_line(&c, err)) == 1) {
    if (*n == cap) {
      size_t ncap = cap ? 2 * cap : 64;
      void *grown = realloc(*items, ncap * size);
      if (!grown) {
        rc = gdi_fail(err, GD_ENOMEM, "%s: out of memory", c.path);
        break;
      }
      *items = grown;
      cap = ncap;
    }
    rc = line(&c, t, *n, (char *)*items + *n * size, err);
    if (!rc) (*n)++;
  }
  if (!rc && got < 0) rc = got;
  csv_free(&c);
  return rc;
}

int gd_sweep_table_read(const char *outdir, gd_sweep_table *t, gd_error *err) {
  if (!outdir || !t) GD_FAIL(err, GD_EINVAL, "gd_sweep_table_read: NULL argument");
  memset(t, 0, sizeof *t);
  void *rows = NULL, *samples = NULL;
  int rc = read_table(outdir, "sweep.csv", t, sweep_header, sweep_item, &rows, &t->nrows,
                      sizeof *t->rows, err);
  t->rows = rows;
  if (!rc)
    rc = read_table(outdir, "poincare.csv", t, samples_header, sample_item, &samples,
                    &t->nsamples, sizeof *t->samples, err);
  t->samples = samples;
  if (rc) gd_sweep_table_free(t);
  return rc;
}

void gd_sweep_table_free(gd_sweep_table *t) {
  if (!t) return;
  free(t->rows);
  free(t->samples);
  memset(t, 0, sizeof *t);
}
