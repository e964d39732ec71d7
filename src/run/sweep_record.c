/* SPDX-License-Identifier: GPL-3.0-or-later */
/* sweep_record.c: the journal's record of one row (format and parse) and the text buffer it is built in */
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fsutil.h"
#include "sweep_internal.h"

/* the growable text buffer of the journal records, sweep.yaml and the CSV tables */
void gdi_sb_printf(gdi_sbuf *b, const char *fmt, ...) {
  if (b->bad) return;
  for (;;) {
    va_list ap;
    va_start(ap, fmt);
    size_t room = b->cap - b->len;
    int n = vsnprintf(b->s ? b->s + b->len : NULL, room, fmt, ap);
    va_end(ap);
    if (n < 0) {
      b->bad = 1;
      return;
    }
    if ((size_t)n < room) {
      b->len += (size_t)n;
      return;
    }
    size_t nc = (b->cap ? 2 * b->cap : 1024) + (size_t)n;
    char *ns = realloc(b->s, nc);
    if (!ns) {
      b->bad = 1;
      return;
    }
    b->s = ns;
    b->cap = nc;
  }
}

int gdi_sb_write(gdi_sbuf *b, const char *outdir, const char *name, gd_error *err) {
  if (b->bad) {
    free(b->s);
    GD_FAIL(err, GD_ENOMEM, "%s: out of memory", name);
  }
  char path[GD_PATH_MAX + 32];
  int rc = gdi_path_join(path, sizeof path, outdir, name, err);
  if (!rc) rc = gdi_fs_write_atomic(path, b->s, b->len, err);
  free(b->s);
  return rc;
}

/* the scalar fields of a result in record order */
enum { REC_SCALARS = 17 + 8 };
static void rec_scalars(const gd_sweep_result *r, double *v) {
  double x[REC_SCALARS] = {
      r->t_end, r->contact_loss_fraction, r->single_sided_impacts, r->double_sided_impacts,
      r->dte_rms, r->dynamic_factor, r->speed_min, r->speed_max, r->load_mean, r->load_duty,
      r->load_switches, r->range[0], r->range[1], r->range[2], r->range[3], r->range[4],
      r->range[5], r->range[6], r->range[7], r->h_min, r->h_max, r->lyapunov,
      r->lyapunov_err, 0, 0};
  memcpy(v, x, sizeof x);
}
static void rec_scalars_set(gd_sweep_result *r, const double *v) {
  r->t_end = v[0];
  r->contact_loss_fraction = v[1];
  r->single_sided_impacts = v[2];
  r->double_sided_impacts = v[3];
  r->dte_rms = v[4];
  r->dynamic_factor = v[5];
  r->speed_min = v[6];
  r->speed_max = v[7];
  r->load_mean = v[8];
  r->load_duty = v[9];
  r->load_switches = v[10];
  for (int i = 0; i < 8; i++) r->range[i] = v[11 + i];
  r->h_min = v[19];
  r->h_max = v[20];
  r->lyapunov = v[21];
  r->lyapunov_err = v[22];
}

/* one line: "R row status continued regime has_final nscalars s... q... v... np samples... E\n",
   every double with %.17g so that the text reads back to the same bits */
int gdi_sweep_record_format(const gd_sweep_result *r, char **line, size_t *len) {
  gdi_sbuf b = {0};
  double v[REC_SCALARS];
  rec_scalars(r, v);
  gdi_sb_printf(&b, "R %zu %d %d %s %d %d", r->row, r->status, r->continued,
            r->regime[0] ? r->regime : "-", r->has_final, (int)REC_SCALARS);
  for (int i = 0; i < REC_SCALARS; i++) gdi_sb_printf(&b, " %.17g", v[i]);
  for (int i = 0; i < GD_NDOF; i++) gdi_sb_printf(&b, " %.17g", r->final_q[i]);
  for (int i = 0; i < GD_NDOF; i++) gdi_sb_printf(&b, " %.17g", r->final_v[i]);
  gdi_sb_printf(&b, " %zu", r->npoincare);
  for (size_t k = 0; k < r->npoincare * (1 + GD_SWEEP_NOBS); k++)
    gdi_sb_printf(&b, " %.17g", r->poincare[k]);
  gdi_sb_printf(&b, " E\n");
  if (b.bad) {
    free(b.s);
    return GD_ENOMEM;
  }
  *line = b.s;
  *len = b.len;
  return GD_OK;
}

/* next whitespace-separated token of [*p, end) into tok (n bytes); 0 if none */
static int next_tok(const char **p, const char *end, char *tok, size_t n) {
  const char *s = *p;
  while (s < end && (*s == ' ' || *s == '\t')) s++;
  const char *t = s;
  while (t < end && *t != ' ' && *t != '\t' && *t != '\n') t++;
  if (t == s || (size_t)(t - s) >= n) return 0;
  memcpy(tok, s, (size_t)(t - s));
  tok[t - s] = '\0';
  *p = t;
  return 1;
}

static int tok_double(const char **p, const char *end, double *x) {
  char tok[64], *e;
  if (!next_tok(p, end, tok, sizeof tok)) return 0;
  *x = strtod(tok, &e);
  return *e == '\0';
}

static int tok_long(const char **p, const char *end, long long *x) {
  char tok[64], *e;
  if (!next_tok(p, end, tok, sizeof tok)) return 0;
  errno = 0;
  *x = strtoll(tok, &e, 10);
  return *e == '\0' && !errno;
}

/* parse one record line (without or with its newline); GD_EFORMAT if it is torn or bad */
int gdi_sweep_record_parse(const gd_sweep_def *d, const char *line, size_t len,
                           gd_sweep_result *r) {
  const char *p = line, *end = line + len;
  memset(r, 0, sizeof *r);
  char tok[GD_SWEEP_REGIME_MAX + 8];
  long long row, status, cont, hf, ns, np;
  if (!next_tok(&p, end, tok, sizeof tok) || strcmp(tok, "R") != 0) return GD_EFORMAT;
  if (!tok_long(&p, end, &row) || !tok_long(&p, end, &status) || !tok_long(&p, end, &cont))
    return GD_EFORMAT;
  if (!next_tok(&p, end, tok, sizeof tok) || strlen(tok) >= GD_SWEEP_REGIME_MAX)
    return GD_EFORMAT;
  if (strcmp(tok, "-") != 0) memcpy(r->regime, tok, strlen(tok) + 1);
  if (!tok_long(&p, end, &hf) || !tok_long(&p, end, &ns) || ns != REC_SCALARS)
    return GD_EFORMAT;
  if (row < 0 || (size_t)row >= gd_sweep_rows(d)) return GD_EFORMAT;
  double v[REC_SCALARS];
  for (int i = 0; i < REC_SCALARS; i++)
    if (!tok_double(&p, end, &v[i])) return GD_EFORMAT;
  for (int i = 0; i < GD_NDOF; i++)
    if (!tok_double(&p, end, &r->final_q[i])) return GD_EFORMAT;
  for (int i = 0; i < GD_NDOF; i++)
    if (!tok_double(&p, end, &r->final_v[i])) return GD_EFORMAT;
  if (!tok_long(&p, end, &np) || np < 0 || np > 100000000LL) return GD_EFORMAT;
  size_t nv = (size_t)np * (1 + GD_SWEEP_NOBS);
  if (np) {
    r->poincare = malloc(nv * sizeof *r->poincare);
    if (!r->poincare) return GD_ENOMEM;
  }
  for (size_t k = 0; k < nv; k++)
    if (!tok_double(&p, end, &r->poincare[k])) {
      gd_sweep_result_free(r);
      return GD_EFORMAT;
    }
  if (!next_tok(&p, end, tok, sizeof tok) || strcmp(tok, "E") != 0) {
    gd_sweep_result_free(r);
    return GD_EFORMAT;
  }
  size_t nb = gd_sweep_branches(d);
  r->row = (size_t)row;
  r->point = r->row / nb;
  r->branch = (int)(r->row % nb);
  for (size_t j = 0; j < d->nparams; j++) r->value[j] = gd_sweep_value(d, j, r->point);
  r->status = (int)status;
  r->continued = (int)cont;
  r->has_final = (int)hf;
  r->npoincare = (size_t)np;
  rec_scalars_set(r, v);
  return GD_OK;
}

