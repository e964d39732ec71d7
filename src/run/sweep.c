/* SPDX-License-Identifier: GPL-3.0-or-later */
/* sweep.c: parameter grids, per-point evaluation, the OpenMP driver, the journal and the tables */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <fcntl.h>
#include <hdf5.h>
#include <libfyaml.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#ifdef GD_WITH_OPENMP
#include <omp.h>
#endif

#include "fsutil.h"
#include "geardyn/gd_analysis.h"
#include "run_stats.h"
#include "sweep_internal.h"

#define SWEEP_MAGIC 0x67645357u
#define SWEEP_OPTS_MAGIC 0x67645350u


/* names of the files of a sweep OUTDIR */
static const char *const sweep_files[] = {"sweep.yaml", "points.journal", "sweep.h5",
                                          "sweep.csv", "poincare.csv", NULL};

static const char *const obs_names[GD_SWEEP_NOBS] = {"y1", "z1", "p", "h", "dte", "dthx2"};
static const char *const obs_units[GD_SWEEP_NOBS] = {"m", "m", "m", "m", "m", "rad/s"};

const char *gd_sweep_obs_name(int i) {
  return (i >= 0 && i < GD_SWEEP_NOBS) ? obs_names[i] : NULL;
}
const char *gd_sweep_obs_unit(int i) {
  return (i >= 0 && i < GD_SWEEP_NOBS) ? obs_units[i] : NULL;
}

/* ------------------------------------------------------------------ definition and grid */

void gd_sweep_def_default(gd_sweep_def *d) {
  memset(d, 0, sizeof *d);
  d->magic = SWEEP_MAGIC;
  gd_case_default(&d->base);
  d->nparams = 0;
  d->continuation = GD_CONTINUATION_NONE;
  d->lyapunov = true;
}

void gd_sweep_opts_default(gd_sweep_opts *o) {
  memset(o, 0, sizeof *o);
  o->magic = SWEEP_OPTS_MAGIC;
}

int gd_sweep_param_parse(const char *key, const char *values, gd_sweep_param *out,
                         gd_error *err) {
  if (!key || !*key) GD_FAIL(err, GD_EINVAL, "--param: a key is needed before --values");
  if (strlen(key) >= GD_SWEEP_KEY_MAX) GD_FAIL(err, GD_EINVAL, "%s: key too long", key);
  if (!values) GD_FAIL(err, GD_EINVAL, "%s: --values A:B:N missing", key);
  memset(out, 0, sizeof *out);
  snprintf(out->key, sizeof out->key, "%s", key);
  /* A:B:N, each field parsed in full */
  char buf[256];
  if (strlen(values) >= sizeof buf) GD_FAIL(err, GD_EINVAL, "%s: --values too long", key);
  snprintf(buf, sizeof buf, "%s", values);
  char *c1 = strchr(buf, ':');
  char *c2 = c1 ? strchr(c1 + 1, ':') : NULL;
  if (!c1 || !c2 || strchr(c2 + 1, ':'))
    GD_FAIL(err, GD_EINVAL, "%s: --values '%s': expected A:B:N (N points from A to B)", key,
            values);
  *c1 = '\0';
  *c2 = '\0';
  char *end;
  errno = 0;
  double a = strtod(buf, &end);
  if (end == buf || *end || !isfinite(a))
    GD_FAIL(err, GD_EINVAL, "%s: --values: A = '%s' is not a finite number", key, buf);
  double b = strtod(c1 + 1, &end);
  if (end == c1 + 1 || *end || !isfinite(b))
    GD_FAIL(err, GD_EINVAL, "%s: --values: B = '%s' is not a finite number", key, c1 + 1);
  errno = 0;
  long long n = strtoll(c2 + 1, &end, 10);
  /* N: 1 .. GRID_N_MAX points along one key (the grid's product is checked by validate) */
  enum { GRID_N_MAX = 100000000 };
  if (end == c2 + 1 || *end || (errno && errno != ERANGE) || n < 1)
    GD_FAIL(err, GD_EINVAL, "%s: --values: N = '%s' must be an integer >= 1", key, c2 + 1);
  if (errno == ERANGE || n > GRID_N_MAX)
    GD_FAIL(err, GD_EINVAL, "%s: --values: N = '%s' must be an integer from 1 to %d", key,
            c2 + 1, (int)GRID_N_MAX);
  out->from = a;
  out->to = b;
  out->n = (size_t)n;
  return GD_OK;
}

size_t gd_sweep_grid_size(const gd_sweep_def *d) {
  size_t n = 1;
  for (size_t j = 0; j < d->nparams; j++) n *= d->param[j].n;
  return d->nparams ? n : 0;
}

size_t gd_sweep_branches(const gd_sweep_def *d) {
  return d->continuation == GD_CONTINUATION_BOTH ? 2 : 1;
}

size_t gd_sweep_rows(const gd_sweep_def *d) { return gd_sweep_grid_size(d) * gd_sweep_branches(d); }

/* index of grid point g along parameter j (first parameter fastest) */
static size_t grid_index(const gd_sweep_def *d, size_t j, size_t g) {
  for (size_t k = 0; k < j; k++) g /= d->param[k].n;
  return g % d->param[j].n;
}

/* value i of parameter p's grid: its ends exactly, linear between */
static double param_value(const gd_sweep_param *p, size_t i) {
  if (p->n == 1 || i == 0) return p->from;
  if (i == p->n - 1) return p->to;
  return p->from + (p->to - p->from) * ((double)i / (double)(p->n - 1));
}

double gd_sweep_value(const gd_sweep_def *d, size_t j, size_t g) {
  return param_value(&d->param[j], grid_index(d, j, g));
}

int gd_sweep_point_case(const gd_sweep_def *d, size_t g, gd_case *out, gd_error *err) {
  *out = d->base;
  for (size_t j = 0; j < d->nparams; j++) {
    char a[GD_SWEEP_KEY_MAX + 40];
    snprintf(a, sizeof a, "%s=%.17g", d->param[j].key, gd_sweep_value(d, j, g));
    int rc = gd_case_set(out, a, err);
    if (rc) return rc;
  }
  return GD_OK;
}

int gd_sweep_validate(const gd_sweep_def *d, gd_error *err) {
  if (!d || d->magic != SWEEP_MAGIC)
    GD_FAIL(err, GD_EINVAL, "sweep definition not initialised (gd_sweep_def_default)");
  if (d->nparams < 1 || d->nparams > GD_SWEEP_MAX_PARAMS)
    GD_FAIL(err, GD_EINVAL, "sweep: %zu parameters given; 1 to %d --param KEY --values A:B:N",
            d->nparams, (int)GD_SWEEP_MAX_PARAMS);
  if ((unsigned)d->continuation > GD_CONTINUATION_BOTH)
    GD_FAIL(err, GD_EINVAL, "--continuation: must be up, down or both");
  size_t total = 1;
  for (size_t j = 0; j < d->nparams; j++) {
    const gd_sweep_param *p = &d->param[j];
    if (p->n < 1) GD_FAIL(err, GD_EINVAL, "%s: --values: N must be >= 1", p->key);
    if (!isfinite(p->from) || !isfinite(p->to))
      GD_FAIL(err, GD_EINVAL, "%s: --values: A and B must be finite", p->key);
    for (size_t k = 0; k < j; k++)
      if (strcmp(d->param[k].key, p->key) == 0)
        GD_FAIL(err, GD_EINVAL, "%s: swept twice; give each --param once", p->key);
    double v;
    gd_error e = {0};
    if (gd_case_get_number(&d->base, p->key, &v, &e) != GD_OK)
      GD_FAIL(err, GD_EINVAL, "%s: not a numeric case key (%s)", p->key, e.msg);
    if (total > ((size_t)1 << 40) / p->n)
      GD_FAIL(err, GD_ERANGE, "%s: the grid is too large", p->key);
    total *= p->n;
  }
  /* every value of every parameter through gd_case_set on a copy, one parameter at a time */
  for (size_t j = 0; j < d->nparams; j++) {
    const gd_sweep_param *p = &d->param[j];
    for (size_t i = 0; i < p->n; i++) {
      double v = param_value(p, i);
      gd_case c = d->base;
      char a[GD_SWEEP_KEY_MAX + 40], vs[32];
      gdi_fmt_exact(vs, sizeof vs, v); /* the same double as gd_sweep_point_case's %.17g */
      snprintf(a, sizeof a, "%s=%s", p->key, vs);
      gd_error e = {0};
      e.warn = err ? err->warn : NULL;
      e.warn_ctx = err ? err->warn_ctx : NULL;
      int rc = gd_case_set(&c, a, &e);
      if (rc) {
        /* named by the option that gave the value, not by gd_case_set's "--set" */
        const char *m = strncmp(e.msg, "--set: ", 7) == 0 ? e.msg + 7 : e.msg;
        char fs[32], ts[32];
        gdi_fmt_exact(fs, sizeof fs, p->from);
        gdi_fmt_exact(ts, sizeof ts, p->to);
        GD_FAIL(err, rc, "--param %s --values %s:%s:%zu: %s", p->key, fs, ts, p->n, m);
      }
    }
  }
  /* the geometry of every grid point (contact ratio, interference) before any work */
  size_t grid = gd_sweep_grid_size(d);
  for (size_t g = 0; g < grid; g++) {
    gd_case c;
    int rc = gd_sweep_point_case(d, g, &c, err);
    if (rc) return rc;
    rc = gd_case_validate(&c, err);
    if (rc) return rc;
    gd_geometry geo;
    rc = gd_geometry_compute(&c, &geo, err);
    if (rc) return rc;
  }
  /* the models of the first and last grid points (a mesh table that cannot be read or holds
     a bad row, a stiffness the grid makes unusable): refused here, as a bad case, rather than
     as every point "failed". The base case itself is never run (every point overrides the
     swept keys), so it is not built: each table build is serial work before the threads */
  for (size_t k = 0; k < 2 && k < grid; k++) {
    gd_case c;
    int rc = gd_sweep_point_case(d, k == 0 ? 0 : grid - 1, &c, err);
    if (rc) return rc;
    gd_model *m = gd_model_create(&c, err);
    if (!m) return err && err->code ? err->code : GD_EINVAL;
    gd_model_free(m);
  }
  return GD_OK;
}

void gd_sweep_result_free(gd_sweep_result *r) {
  if (!r) return;
  free(r->poincare);
  memset(r, 0, sizeof *r);
}

/* ------------------------------------------------------------------ one point */

/* the row's summary from the shared accumulator (run_stats.c, as summary.json) */
static void stats_to_result(const gdi_stats *a, const gd_sim_stats *end, double f_static,
                            gd_sweep_result *r) {
  gdi_stats_result s;
  gdi_stats_finish(a, end, f_static, &s);
  r->contact_loss_fraction = s.contact_loss_fraction;
  r->single_sided_impacts = (double)s.single_impacts;
  r->double_sided_impacts = (double)s.double_impacts;
  r->dte_rms = s.dte_rms;
  r->dynamic_factor = s.dynamic_factor;
  r->speed_min = a->speed_min;
  r->speed_max = a->speed_max;
  r->load_mean = s.load_mean;
  r->load_duty = s.load_duty;
  r->load_switches = (double)s.load_switches;
  static const int dofs[4] = {GD_DOF_Y1, GD_DOF_Z1, GD_DOF_Y2, GD_DOF_Z2};
  for (int i = 0; i < 4; i++) {
    r->range[2 * i] = a->disp_min[dofs[i]];
    r->range[2 * i + 1] = a->disp_max[dofs[i]];
  }
  r->h_min = a->h_min;
  r->h_max = a->h_max;
}

/* one Poincaré sample row from a state */
static void poincare_row(const gd_state *s, double *row) {
  row[0] = s->t;
  row[1] = s->q[GD_DOF_Y1];
  row[2] = s->q[GD_DOF_Z1];
  row[3] = s->p;
  row[4] = s->h;
  row[5] = s->dte;
  row[6] = s->v[GD_DOF_THX2];
}

/* the regime of a row: the rule of geardyn analyze (gd_regime_classify) on the Poincaré
   samples of dte, scaled by the peak-to-peak dte over the window; "diverged" or "failed"
   for runs that stopped */
static void classify(gd_sweep_result *r, double scale, unsigned long seed) {
  if (r->status != GD_OK) {
    snprintf(r->regime, sizeof r->regime, "%s", r->status == GD_EDIVERGE ? "diverged" : "failed");
    return;
  }
  size_t n = r->npoincare;
  double *x = malloc((n ? n : 1) * sizeof *x);
  if (!x) {
    snprintf(r->regime, sizeof r->regime, "undetermined");
    return;
  }
  for (size_t k = 0; k < n; k++) x[k] = r->poincare[k * (1 + GD_SWEEP_NOBS) + 5];
  gd_regime reg;
  gd_regime_classify(x, n, scale, seed, r->lyapunov, r->lyapunov_err, &reg, NULL);
  snprintf(r->regime, sizeof r->regime, "%s", reg.regime);
  free(x);
}

int gd_sweep_point(const gd_sweep_def *d, size_t row, const double *start_q,
                   const double *start_v, const volatile sig_atomic_t *stop,
                   gd_sweep_result *out, gd_error *err) {
  memset(out, 0, sizeof *out);
  size_t nb = gd_sweep_branches(d);
  size_t g = row / nb;
  out->row = row;
  out->point = g;
  out->branch = (int)(row % nb);
  for (size_t j = 0; j < d->nparams; j++) out->value[j] = gd_sweep_value(d, j, g);
  out->lyapunov = GD_NAN;
  out->lyapunov_err = GD_NAN;

  /* the point's case, model and simulation (each call owns its own: thread-safe) */
  gd_case c;
  int rc = gd_sweep_point_case(d, g, &c, err);
  if (rc) return rc;
  gd_model *m = gd_model_create(&c, err);
  if (!m) return err && err->code ? err->code : GD_EINVAL;
  gd_sim *s = gd_sim_create(m, err);
  if (!s) {
    gd_model_free(m);
    return err && err->code ? err->code : GD_ENOMEM;
  }
  rc = gd_sim_reset(s, err);
  const gd_state *st = gd_sim_state(s);
  /* rigid-rolling reference rates of this run: thx(abs) = thx + w_ref t */
  double w1 = st->v[GD_DOF_THX1], w2 = st->v[GD_DOF_THX2];
  if (!rc && start_q && start_v) {
    rc = gd_sim_set_state(s, 0.0, start_q, start_v, err);
    out->continued = 1;
  }
  if (rc) {
    gd_sim_free(s);
    gd_model_free(m);
    return rc;
  }
  gd_model_matrices mat;
  gd_model_get_matrices(m, &mat);

  /* time window, drive period and the Poincaré samples (t = k 2 pi / omega_T >= from) */
  double T = c.solver.duration, dt = c.solver.dt;
  double from = GD_IS_AUTO(c.output.steady_state_from) ? 0.5 * T : c.output.steady_state_from;
  double period = c.drive.frequency > 0 ? 2.0 * M_PI / c.drive.frequency : (double)GD_INF;
  size_t cap = isfinite(period) && T >= from ? (size_t)((T - from) / period) + 3 : 1;
  double *pc = malloc(cap * (1 + GD_SWEEP_NOBS) * sizeof *pc);
  if (!pc) {
    gd_sim_free(s);
    gd_model_free(m);
    GD_FAIL(err, GD_ENOMEM, "sweep: out of memory for the Poincaré samples");
  }
  size_t np = 0;
  gdi_stats acc;
  gdi_stats_init(&acc, from, mat.half_backlash);
  gd_state prev = *st, fin = *st, tmp;
  int have_fin = 1;
  unsigned long long kb = 0;  /* next drive-period boundary index */
  /* the boundary k = 0 is the start itself */
  if (isfinite(period)) {
    if (from <= 0 && np < cap) poincare_row(st, pc + (np++) * (1 + GD_SWEEP_NOBS));
    kb = 1;
  }

  /* the time loop (as simulate: llround(T / dt) nominal steps); no allocation inside */
  int status = GD_OK;
  unsigned long long nstep = 0, nsteps = (unsigned long long)llround(T / dt);
  gd_error e = {0};
  gdi_stats_point(&acc, st);
  while (nstep < nsteps) {
    gdi_stats_before_step(&acc, (double)(nstep + 1) * dt, s);
    if (stop && *stop && (nstep & 255u) == 0) {
      free(pc);
      gd_sim_free(s);
      gd_model_free(m);
      return gdi_fail(err, GD_EINTERRUPT, "sweep: interrupted");
    }
    gdi_state_scalars(&prev, st); /* what gdi_stats_step reads of it */
    int src = gd_sim_step(s, &e);
    nstep++;
    if (src != GD_OK) {
      status = src;
      break;
    }
    st = gd_sim_state(s);
    gdi_stats_step(&acc, &prev, st);
    gdi_stats_point(&acc, st);
    /* every drive-period boundary crossed by this step: a sample and the continuation state */
    while (isfinite(period) && (double)kb * period <= st->t) {
      double tb = (double)kb * period;
      gdi_state_at(s, st, tb, &tmp);
      if (tb >= from && np < cap) poincare_row(&tmp, pc + (np++) * (1 + GD_SWEEP_NOBS));
      fin = tmp;
      kb++;
    }
  }
  st = gd_sim_state(s);
  if (!isfinite(period)) fin = *st;
  out->status = status;
  out->t_end = st->t;
  gd_sim_stats send;
  gd_sim_get_stats(s, &send);
  stats_to_result(&acc, &send, mat.static_mesh_force, out);
  out->npoincare = np;
  out->poincare = np ? realloc(pc, np * (1 + GD_SWEEP_NOBS) * sizeof *pc) : NULL;
  if (!out->poincare) free(pc);

  /* the continuation state: the last drive-period boundary, angles made absolute (t = 0 of
     the next run) less whole turns of gear 1 (gear 2 by the same rolling, z1/z2 turns) */
  if (status == GD_OK && have_fin) {
    double a1 = fin.q[GD_DOF_THX1] + w1 * fin.t;
    double a2 = fin.q[GD_DOF_THX2] + w2 * fin.t;
    double turns = floor(a1 / (2.0 * M_PI));
    double ratio = (double)c.gear1.teeth / (double)c.gear2.teeth;
    memcpy(out->final_q, fin.q, sizeof out->final_q);
    memcpy(out->final_v, fin.v, sizeof out->final_v);
    out->final_q[GD_DOF_THX1] = a1 - turns * 2.0 * M_PI;
    out->final_q[GD_DOF_THX2] = a2 + turns * 2.0 * M_PI * ratio;
    out->has_final = 1;
  }
  gd_sim_free(s);
  gd_model_free(m);

  /* the largest exponent (a re-run of the point's case, analysis module) from the state the
     point itself started from: a continued point's start state at t = 0, so the reference of
     the re-run follows the same branch as the point (not the one reached from rest) */
  if (d->lyapunov && status == GD_OK && T > from) {
    gd_lyap_result lr;
    gd_error le = {0};
    const double *lq = out->continued ? start_q : NULL, *lv = out->continued ? start_v : NULL;
    if (gd_lyapunov_gear_from(&c, 0.0, lq, lv, T - from, T - from, NULL, &lr, &le) == GD_OK) {
      out->lyapunov = lr.largest;
      out->lyapunov_err = lr.uncertainty;
    }
  }
  classify(out, acc.dte_max - acc.dte_min, c.analysis.seed);
  return GD_OK;
}

/* ------------------------------------------------------------------ journal records */

/* a growable text buffer */
typedef struct sbuf {
  char *s;
  size_t len, cap;
  int bad;
} sbuf;

static void sb_printf(sbuf *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void sb_printf(sbuf *b, const char *fmt, ...) {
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
  sbuf b = {0};
  double v[REC_SCALARS];
  rec_scalars(r, v);
  sb_printf(&b, "R %zu %d %d %s %d %d", r->row, r->status, r->continued,
            r->regime[0] ? r->regime : "-", r->has_final, (int)REC_SCALARS);
  for (int i = 0; i < REC_SCALARS; i++) sb_printf(&b, " %.17g", v[i]);
  for (int i = 0; i < GD_NDOF; i++) sb_printf(&b, " %.17g", r->final_q[i]);
  for (int i = 0; i < GD_NDOF; i++) sb_printf(&b, " %.17g", r->final_v[i]);
  sb_printf(&b, " %zu", r->npoincare);
  for (size_t k = 0; k < r->npoincare * (1 + GD_SWEEP_NOBS); k++)
    sb_printf(&b, " %.17g", r->poincare[k]);
  sb_printf(&b, " E\n");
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

/* ------------------------------------------------------------------ sweep.yaml */

static const char *cont_name(gd_sweep_continuation c) {
  switch (c) {
    case GD_CONTINUATION_UP: return "up";
    case GD_CONTINUATION_DOWN: return "down";
    case GD_CONTINUATION_BOTH: return "both";
    case GD_CONTINUATION_NONE: break;
  }
  return "none";
}

/* sweep.yaml: the grid, the options, and the base case as a nested mapping */
static int write_sweep_yaml(const gd_sweep_def *d, const char *outdir, gd_error *err) {
  char *cbuf = NULL;
  size_t clen = 0;
  FILE *mf = open_memstream(&cbuf, &clen);
  if (!mf) GD_FAIL(err, GD_ENOMEM, "sweep.yaml: out of memory");
  int rc = gd_case_write_yaml(&d->base, mf, err);
  fclose(mf);
  if (rc) {
    free(cbuf);
    return rc;
  }
  sbuf b = {0};
  sb_printf(&b, "# geardyn sweep definition, read back by `geardyn sweep --resume`\n");
  sb_printf(&b, "# grid order: the first parameter varies fastest; row = point * branches + "
                "branch\n");
  sb_printf(&b, "geardyn_sweep: 1\n");
  sb_printf(&b, "geardyn_version: \"%s\"\n", gd_version_string());
  sb_printf(&b, "rows: %zu\n", gd_sweep_rows(d));
  sb_printf(&b, "params:\n");
  for (size_t j = 0; j < d->nparams; j++) {
    sb_printf(&b, "  - key: %s\n    from: %.17g\n    to: %.17g\n    n: %zu\n", d->param[j].key,
              d->param[j].from, d->param[j].to, d->param[j].n);
  }
  sb_printf(&b, "continuation: %s\n", cont_name(d->continuation));
  sb_printf(&b, "lyapunov: %s\n", d->lyapunov ? "true" : "false");
  sb_printf(&b, "case_source: \"%s\"\n", d->base.source);
  sb_printf(&b, "case:\n");
  /* indent the case file by two spaces (skip document markers and directives) */
  const char *p = cbuf;
  while (p && *p) {
    const char *nl = strchr(p, '\n');
    size_t n = nl ? (size_t)(nl - p) : strlen(p);
    if (!(n >= 3 && strncmp(p, "---", 3) == 0) && !(n >= 3 && strncmp(p, "...", 3) == 0) &&
        !(n >= 1 && p[0] == '%')) {
      if (n) sb_printf(&b, "  %.*s\n", (int)n, p);
      else sb_printf(&b, "\n");
    }
    p = nl ? nl + 1 : p + n;
  }
  free(cbuf);
  if (b.bad) {
    free(b.s);
    GD_FAIL(err, GD_ENOMEM, "sweep.yaml: out of memory");
  }
  char path[GD_PATH_MAX + 32];
  rc = gdi_path_join(path, sizeof path, outdir, "sweep.yaml", err);
  if (!rc) rc = gdi_fs_write_atomic(path, b.s, b.len, err);
  free(b.s);
  return rc;
}

static const char *yaml_scalar(struct fy_node *map, const char *key) {
  struct fy_node *n = fy_node_mapping_lookup_by_string(map, key, FY_NT);
  if (!n || !fy_node_is_scalar(n)) return NULL;
  return fy_node_get_scalar0(n);
}

int gd_sweep_load(const char *outdir, gd_sweep_def *d, gd_error *err) {
  char path[GD_PATH_MAX + 32];
  int rc = gdi_path_join(path, sizeof path, outdir, "sweep.yaml", err);
  if (rc) return rc;
  if (!gdi_fs_exists(path))
    GD_FAIL(err, GD_EIO, "%s: no sweep here (sweep.yaml missing); nothing to resume", outdir);
  /* read whole and checked as text first (libfyaml 0.7 can loop for ever on some invalid
     UTF-8), then parsed from memory */
  char *ytext = NULL; /* borrowed by the document: freed after it */
  size_t ylen = 0;
  rc = gdi_fs_read_all(path, &ytext, &ylen, err);
  if (rc) return rc;
  if (gdi_text_check(ytext, ylen) < ylen) {
    free(ytext);
    GD_FAIL(err, GD_EFORMAT, "%s: not UTF-8 text: not a sweep.yaml geardyn wrote", path);
  }
  struct fy_parse_cfg cfg = {.flags = FYPCF_QUIET};
  struct fy_document *doc = fy_document_build_from_string(&cfg, ytext, ylen);
  if (!doc) {
    free(ytext);
    GD_FAIL(err, GD_EFORMAT, "%s: not a readable YAML file", path);
  }
  struct fy_node *root = fy_document_root(doc);
  gd_sweep_def_default(d);
  rc = GD_OK;
  const char *ver = root && fy_node_is_mapping(root) ? yaml_scalar(root, "geardyn_sweep") : NULL;
  struct fy_node *params = root ? fy_node_mapping_lookup_by_string(root, "params", FY_NT) : NULL;
  struct fy_node *cnode = root ? fy_node_mapping_lookup_by_string(root, "case", FY_NT) : NULL;
  if (!ver || strcmp(ver, "1") != 0 || !params || !fy_node_is_sequence(params) || !cnode ||
      !fy_node_is_mapping(cnode)) {
    fy_document_destroy(doc);
    free(ytext);
    GD_FAIL(err, GD_EFORMAT, "%s: not a geardyn sweep definition (geardyn_sweep: 1, params, case)",
            path);
  }
  /* the grid */
  void *it = NULL;
  struct fy_node *pn;
  while ((pn = fy_node_sequence_iterate(params, &it)) != NULL) {
    const char *key = fy_node_is_mapping(pn) ? yaml_scalar(pn, "key") : NULL;
    const char *sf = key ? yaml_scalar(pn, "from") : NULL;
    const char *st = key ? yaml_scalar(pn, "to") : NULL;
    const char *sn = key ? yaml_scalar(pn, "n") : NULL;
    if (!key || !sf || !st || !sn || d->nparams >= GD_SWEEP_MAX_PARAMS ||
        strlen(key) >= GD_SWEEP_KEY_MAX) {
      rc = gdi_fail(err, GD_EFORMAT, "%s: params: each entry needs key, from, to, n", path);
      break;
    }
    char *e1, *e2, *e3;
    gd_sweep_param *p = &d->param[d->nparams];
    snprintf(p->key, sizeof p->key, "%s", key);
    p->from = strtod(sf, &e1);
    p->to = strtod(st, &e2);
    long long n = strtoll(sn, &e3, 10);
    if (*e1 || *e2 || *e3 || n < 1) {
      rc = gdi_fail(err, GD_EFORMAT, "%s: params: %s: bad from/to/n", path, key);
      break;
    }
    p->n = (size_t)n;
    d->nparams++;
  }
  const char *cont = yaml_scalar(root, "continuation");
  if (!rc && cont) {
    if (strcmp(cont, "none") == 0) d->continuation = GD_CONTINUATION_NONE;
    else if (strcmp(cont, "up") == 0) d->continuation = GD_CONTINUATION_UP;
    else if (strcmp(cont, "down") == 0) d->continuation = GD_CONTINUATION_DOWN;
    else if (strcmp(cont, "both") == 0) d->continuation = GD_CONTINUATION_BOTH;
    else rc = gdi_fail(err, GD_EFORMAT, "%s: continuation: '%s' is not none|up|down|both", path, cont);
  }
  const char *ly = yaml_scalar(root, "lyapunov");
  if (!rc && ly) d->lyapunov = strcmp(ly, "false") != 0;
  const char *src = yaml_scalar(root, "case_source");
  /* the base case: emit the nested mapping to a file of its own and load it */
  if (!rc) {
    char *text = fy_emit_node_to_string(cnode, FYECF_MODE_BLOCK);
    char cpath[GD_PATH_MAX + 48];
    rc = gdi_path_join(cpath, sizeof cpath, outdir, ".sweep-case.yaml.tmp", err);
    if (!rc && !text) rc = gdi_fail(err, GD_ENOMEM, "%s: case: out of memory", path);
    if (!rc) {
      FILE *f = fopen(cpath, "w");
      if (!f) {
        rc = gdi_fail(err, GD_EIO, "%s: %s", cpath, strerror(errno));
      } else {
        int ok = fputs(text, f) >= 0 && fputc('\n', f) != EOF;
        ok = (fclose(f) == 0) && ok;
        if (!ok) rc = gdi_fail(err, GD_EIO, "%s: write failed", cpath);
      }
      if (!rc) {
        gd_case_default(&d->base);
        rc = gd_case_load(&d->base, cpath, err);
      }
      unlink(cpath);
    }
    free(text);
    if (!rc && src) snprintf(d->base.source, sizeof d->base.source, "%s", src);
  }
  fy_document_destroy(doc);
  free(ytext);
  return rc;
}

/* ------------------------------------------------------------------ tables */

/* a scalar column of the tables */
typedef struct col_def {
  const char *name, *unit;
  int kind;  /* 0 double, 1 integer, 2 string */
} col_def;

enum { NCOLS_FIXED = 30 };
static const col_def fixed_cols[NCOLS_FIXED] = {
    {"status", "", 1},                 {"continued", "", 1},
    {"t_end", "s", 0},                 {"contact_loss_fraction", "", 0},
    {"single_sided_impacts", "", 1},   {"double_sided_impacts", "", 1},
    {"dte_rms", "m", 0},               {"dynamic_factor", "", 0},
    {"driven_speed_min", "rad/s", 0},  {"driven_speed_max", "rad/s", 0},
    {"load_torque_mean", "N m", 0},    {"load_torque_duty", "", 0},
    {"load_switches", "", 1},          {"y1_min", "m", 0},
    {"y1_max", "m", 0},                {"z1_min", "m", 0},
    {"z1_max", "m", 0},                {"y2_min", "m", 0},
    {"y2_max", "m", 0},                {"z2_min", "m", 0},
    {"z2_max", "m", 0},                {"h_min", "m", 0},
    {"h_max", "m", 0},                 {"lyapunov", "1/s", 0},
    {"lyapunov_err", "1/s", 0},        {"regime", "", 2},
    {"poincare_points", "", 1},        {"has_final", "", 1},
    {"branch_name", "", 2},            {"status_name", "", 2}};

static double col_value(const gd_sweep_result *r, int c) {
  switch (c) {
    case 0: return r->status;
    case 1: return r->continued;
    case 2: return r->t_end;
    case 3: return r->contact_loss_fraction;
    case 4: return r->single_sided_impacts;
    case 5: return r->double_sided_impacts;
    case 6: return r->dte_rms;
    case 7: return r->dynamic_factor;
    case 8: return r->speed_min;
    case 9: return r->speed_max;
    case 10: return r->load_mean;
    case 11: return r->load_duty;
    case 12: return r->load_switches;
    case 21: return r->h_min;
    case 22: return r->h_max;
    case 23: return r->lyapunov;
    case 24: return r->lyapunov_err;
    case 26: return (double)r->npoincare;
    case 27: return r->has_final;
    default: break;
  }
  if (c >= 13 && c <= 20) return r->range[c - 13];
  return GD_NAN;
}

static const char *status_text(int status) {
  return status == GD_OK ? "complete" : status == GD_EDIVERGE ? "diverged" : "failed";
}

static const char *branch_text(const gd_sweep_def *d, int branch) {
  switch (d->continuation) {
    case GD_CONTINUATION_UP: return "up";
    case GD_CONTINUATION_DOWN: return "down";
    case GD_CONTINUATION_BOTH: return branch ? "down" : "up";
    case GD_CONTINUATION_NONE: break;
  }
  return "independent";
}

/* the column name with its unit, "name[unit]" */
static void csv_name(sbuf *b, const char *name, const char *unit) {
  if (unit && *unit) sb_printf(b, "%s[%s]", name, unit);
  else sb_printf(b, "%s", name);
}

static int write_csvs(const gd_sweep_def *d, const gd_sweep_result *res, const char *outdir,
                      gd_error *err) {
  size_t rows = gd_sweep_rows(d);
  sbuf b = {0};
  /* sweep.csv: one row per point and branch */
  sb_printf(&b, "row,point,branch");
  for (size_t j = 0; j < d->nparams; j++) sb_printf(&b, ",%s", d->param[j].key);
  sb_printf(&b, ",status");
  for (int c = 1; c < 27; c++) {
    if (c == 25) continue;
    sb_printf(&b, ",");
    csv_name(&b, fixed_cols[c].name, fixed_cols[c].unit);
  }
  sb_printf(&b, ",regime\n");
  for (size_t i = 0; i < rows; i++) {
    const gd_sweep_result *r = &res[i];
    sb_printf(&b, "%zu,%zu,%s", r->row, r->point, branch_text(d, r->branch));
    for (size_t j = 0; j < d->nparams; j++) sb_printf(&b, ",%.17g", r->value[j]);
    sb_printf(&b, ",%s", status_text(r->status));
    for (int c = 1; c < 27; c++) {
      if (c == 25) continue;
      if (fixed_cols[c].kind == 1) sb_printf(&b, ",%.0f", col_value(r, c));
      else sb_printf(&b, ",%.17g", col_value(r, c));
    }
    sb_printf(&b, ",%s\n", r->regime[0] ? r->regime : "-");
  }
  if (b.bad) {
    free(b.s);
    GD_FAIL(err, GD_ENOMEM, "sweep.csv: out of memory");
  }
  char path[GD_PATH_MAX + 32];
  int rc = gdi_path_join(path, sizeof path, outdir, "sweep.csv", err);
  if (!rc) rc = gdi_fs_write_atomic(path, b.s, b.len, err);
  free(b.s);
  if (rc) return rc;

  /* poincare.csv: every sample with its point's parameters */
  sbuf q = {0};
  sb_printf(&q, "row,point,branch");
  for (size_t j = 0; j < d->nparams; j++) sb_printf(&q, ",%s", d->param[j].key);
  sb_printf(&q, ",t[s]");
  for (int k = 0; k < GD_SWEEP_NOBS; k++) sb_printf(&q, ",%s[%s]", obs_names[k], obs_units[k]);
  sb_printf(&q, "\n");
  for (size_t i = 0; i < rows; i++) {
    const gd_sweep_result *r = &res[i];
    for (size_t k = 0; k < r->npoincare; k++) {
      const double *s = r->poincare + k * (1 + GD_SWEEP_NOBS);
      sb_printf(&q, "%zu,%zu,%s", r->row, r->point, branch_text(d, r->branch));
      for (size_t j = 0; j < d->nparams; j++) sb_printf(&q, ",%.17g", r->value[j]);
      for (int c = 0; c < 1 + GD_SWEEP_NOBS; c++) sb_printf(&q, ",%.17g", s[c]);
      sb_printf(&q, "\n");
    }
  }
  if (q.bad) {
    free(q.s);
    GD_FAIL(err, GD_ENOMEM, "poincare.csv: out of memory");
  }
  rc = gdi_path_join(path, sizeof path, outdir, "poincare.csv", err);
  if (!rc) rc = gdi_fs_write_atomic(path, q.s, q.len, err);
  free(q.s);
  return rc;
}

/* hdf5: a string attribute */
static int h5_attr_str(hid_t obj, const char *name, const char *value) {
  hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, strlen(value) + 1);
  hid_t sp = H5Screate(H5S_SCALAR);
  hid_t a = H5Acreate2(obj, name, t, sp, H5P_DEFAULT, H5P_DEFAULT);
  herr_t w = a >= 0 ? H5Awrite(a, t, value) : -1;
  if (a >= 0) H5Aclose(a);
  H5Sclose(sp);
  H5Tclose(t);
  return w < 0 ? -1 : 0;
}

/* hdf5: a 1-D or 2-D dataset of type t from buf (no timestamps: identical bytes per run) */
static int h5_dataset(hid_t loc, const char *name, hid_t t, int rank, const hsize_t *dims,
                      const void *buf, const char *units) {
  hid_t sp = H5Screate_simple(rank, dims, NULL);
  hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  H5Pset_obj_track_times(dcpl, 0);
  hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  hid_t ds = H5Dcreate2(loc, name, t, sp, lcpl, dcpl, H5P_DEFAULT);
  int rc = ds < 0 ? -1 : 0;
  hsize_t total = 1;
  for (int i = 0; i < rank; i++) total *= dims[i];
  if (!rc && total && H5Dwrite(ds, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) < 0) rc = -1;
  if (!rc && units && h5_attr_str(ds, "units", units) < 0) rc = -1;
  if (ds >= 0) H5Dclose(ds);
  H5Pclose(lcpl);
  H5Pclose(dcpl);
  H5Sclose(sp);
  return rc;
}

static hid_t h5_group(hid_t loc, const char *name) {
  hid_t gcpl = H5Pcreate(H5P_GROUP_CREATE);
  H5Pset_obj_track_times(gcpl, 0);
  hid_t g = H5Gcreate2(loc, name, H5P_DEFAULT, gcpl, H5P_DEFAULT);
  H5Pclose(gcpl);
  return g;
}

/* sweep.h5: /table/<column> (one value per row), /poincare/{data,offset,count} */
static int write_h5(const gd_sweep_def *d, const gd_sweep_result *res, const char *outdir,
                    gd_error *err) {
  size_t rows = gd_sweep_rows(d);
  char path[GD_PATH_MAX + 32], tmp[GD_PATH_MAX + 48];
  int rc = gdi_path_join(path, sizeof path, outdir, "sweep.h5", err);
  if (!rc) rc = gdi_path_join(tmp, sizeof tmp, outdir, "sweep.h5.tmp", err);
  if (rc) return rc;
  size_t total = 0;
  for (size_t i = 0; i < rows; i++) total += res[i].npoincare;
  double *col = malloc((rows ? rows : 1) * sizeof *col);
  long long *icol = malloc((rows ? rows : 1) * sizeof *icol);
  unsigned long long *off = malloc((rows ? rows : 1) * sizeof *off);
  unsigned long long *cnt = malloc((rows ? rows : 1) * sizeof *cnt);
  double *pdata = malloc((total ? total : 1) * (1 + GD_SWEEP_NOBS) * sizeof *pdata);
  char *strs = malloc((rows ? rows : 1) * GD_SWEEP_REGIME_MAX);
  if (!col || !icol || !off || !cnt || !pdata || !strs) {
    free(col); free(icol); free(off); free(cnt); free(pdata); free(strs);
    GD_FAIL(err, GD_ENOMEM, "sweep.h5: out of memory");
  }
  H5Eset_auto2(H5E_DEFAULT, NULL, NULL);  /* errors come back as return values */
  hid_t fcpl = H5Pcreate(H5P_FILE_CREATE);
  hid_t f = H5Fcreate(tmp, H5F_ACC_TRUNC, fcpl, H5P_DEFAULT);
  H5Pclose(fcpl);
  int bad = f < 0;
  hid_t tg = -1, pg = -1;
  if (!bad) {
    bad |= h5_attr_str(f, "grid_order", "first parameter fastest; row = point * branches + branch");
    bad |= h5_attr_str(f, "continuation", cont_name(d->continuation));
    bad |= h5_attr_str(f, "geardyn_version", gd_version_string());
    tg = h5_group(f, "table");
    pg = h5_group(f, "poincare");
    bad |= tg < 0 || pg < 0;
  }
  hsize_t dims1[1] = {rows};
  /* index columns, parameters, then the scalar results */
  if (!bad) {
    for (size_t i = 0; i < rows; i++) icol[i] = (long long)res[i].row;
    bad |= h5_dataset(tg, "row", H5T_NATIVE_LLONG, 1, dims1, icol, NULL);
    for (size_t i = 0; i < rows; i++) icol[i] = (long long)res[i].point;
    bad |= h5_dataset(tg, "point", H5T_NATIVE_LLONG, 1, dims1, icol, NULL);
    for (size_t i = 0; i < rows; i++) icol[i] = res[i].branch;
    bad |= h5_dataset(tg, "branch", H5T_NATIVE_LLONG, 1, dims1, icol, NULL);
    for (size_t j = 0; j < d->nparams && !bad; j++) {
      for (size_t i = 0; i < rows; i++) col[i] = res[i].value[j];
      bad |= h5_dataset(tg, d->param[j].key, H5T_NATIVE_DOUBLE, 1, dims1, col, NULL);
    }
    for (int c = 0; c < 28 && !bad; c++) {
      if (fixed_cols[c].kind == 2) continue;
      const char *u = fixed_cols[c].unit[0] ? fixed_cols[c].unit : NULL;
      if (fixed_cols[c].kind == 1) {
        for (size_t i = 0; i < rows; i++) icol[i] = (long long)col_value(&res[i], c);
        bad |= h5_dataset(tg, fixed_cols[c].name, H5T_NATIVE_LLONG, 1, dims1, icol, u);
      } else {
        for (size_t i = 0; i < rows; i++) col[i] = col_value(&res[i], c);
        bad |= h5_dataset(tg, fixed_cols[c].name, H5T_NATIVE_DOUBLE, 1, dims1, col, u);
      }
    }
    /* regime as fixed-length strings */
    memset(strs, 0, (rows ? rows : 1) * GD_SWEEP_REGIME_MAX);
    for (size_t i = 0; i < rows; i++)
      snprintf(strs + i * GD_SWEEP_REGIME_MAX, GD_SWEEP_REGIME_MAX, "%s", res[i].regime);
    hid_t st = H5Tcopy(H5T_C_S1);
    H5Tset_size(st, GD_SWEEP_REGIME_MAX);
    bad |= h5_dataset(tg, "regime", st, 1, dims1, strs, NULL);
    H5Tclose(st);
  }
  /* the ragged Poincaré set: flat rows t, y1, z1, p, h, dte, dthx2 and per-row offset/count */
  if (!bad) {
    size_t o = 0;
    for (size_t i = 0; i < rows; i++) {
      off[i] = o;
      cnt[i] = res[i].npoincare;
      if (res[i].npoincare)
        memcpy(pdata + o * (1 + GD_SWEEP_NOBS), res[i].poincare,
               res[i].npoincare * (1 + GD_SWEEP_NOBS) * sizeof *pdata);
      o += res[i].npoincare;
    }
    hsize_t dims2[2] = {total, 1 + GD_SWEEP_NOBS};
    bad |= h5_dataset(pg, "data", H5T_NATIVE_DOUBLE, 2, dims2, pdata, NULL);
    bad |= h5_dataset(pg, "offset", H5T_NATIVE_ULLONG, 1, dims1, off, NULL);
    bad |= h5_dataset(pg, "count", H5T_NATIVE_ULLONG, 1, dims1, cnt, NULL);
    bad |= h5_attr_str(pg, "columns", "t,y1,z1,p,h,dte,dthx2");
    bad |= h5_attr_str(pg, "units", "s,m,m,m,m,m,rad/s");
  }
  if (tg >= 0) H5Gclose(tg);
  if (pg >= 0) H5Gclose(pg);
  if (f >= 0 && H5Fclose(f) < 0) bad = 1;
  free(col); free(icol); free(off); free(cnt); free(pdata); free(strs);
  if (bad) {
    unlink(tmp);
    GD_FAIL(err, GD_EIO, "%s: HDF5 write failed", tmp);
  }
  rc = gdi_fs_sync_path(tmp, err);
  if (!rc) rc = gdi_fs_rename(tmp, path, err);
  return rc;
}

int gd_sweep_write_tables(const gd_sweep_def *d, const gd_sweep_result *results,
                          const char *outdir, gd_error *err) {
  int rc = write_h5(d, results, outdir, err);
  if (!rc) rc = write_csvs(d, results, outdir, err);
  return rc;
}

/* ------------------------------------------------------------------ output directory */

int gd_sweep_check_outdir(const gd_sweep_opts *o, gd_error *err) {
  if (!o || o->magic != SWEEP_OPTS_MAGIC)
    GD_FAIL(err, GD_EINVAL, "sweep options not initialised (gd_sweep_opts_default)");
  const char *dir = o->outdir;
  if (!dir || !*dir) GD_FAIL(err, GD_EINVAL, "sweep: no output directory (-o OUTDIR)");
  struct stat st;
  if (stat(dir, &st) == 0) {
    if (!S_ISDIR(st.st_mode))
      GD_FAIL(err, GD_EIO, "%s: exists and is not a directory; give a directory", dir);
    if (access(dir, W_OK | X_OK) != 0) GD_FAIL(err, GD_EIO, "%s: directory is not writable", dir);
    if (o->resume) {
      char p[GD_PATH_MAX + 32];
      int rc = gdi_path_join(p, sizeof p, dir, "sweep.yaml", err);
      if (rc) return rc;
      if (!gdi_fs_exists(p))
        GD_FAIL(err, GD_EIO, "%s: no sweep to resume (sweep.yaml missing)", dir);
      return GD_OK;
    }
    if (o->force) return gdi_fs_check_replace(dir, err); /* empty, or written by geardyn */
    for (int i = 0; sweep_files[i]; i++) {
      char p[GD_PATH_MAX + 32];
      int rc = gdi_path_join(p, sizeof p, dir, sweep_files[i], err);
      if (rc) return rc;
      if (gdi_fs_exists(p))
        GD_FAIL(err, GD_EEXIST, "%s: already holds sweep results (%s); use --force to replace "
                "them or --resume to continue", dir, sweep_files[i]);
    }
    return GD_OK;
  }
  if (errno != ENOENT) GD_FAIL(err, GD_EIO, "%s: %s", dir, strerror(errno));
  if (o->resume) GD_FAIL(err, GD_EIO, "%s: no such directory to resume", dir);
  /* a new directory, created with its missing parents when the sweep opens */
  return gdi_fs_check_new_dir(dir, err);
}

/* ------------------------------------------------------------------ the driver */

struct gdi_sweep_ctx {
  gd_sweep_def def;         /* the definition in use (as read back from sweep.yaml) */
  gd_sweep_opts o;
  size_t rows;
  gd_sweep_result *res;     /* slot per row */
  unsigned char *done;      /* 1 once a row is in the journal (or known done elsewhere) */
  int writer;               /* owns the journal and the outputs */
  int jfd;                  /* journal descriptor, -1 if none */
  size_t ndone, nresumed;
  volatile int abort;       /* internal stop: a journal write failed */
  int fail_code;
  gd_error fail;
  gdi_sweep_sink sink;
  void *sink_user;
  struct timespec t0;
};

const gd_sweep_def *gdi_sweep_ctx_def(const gdi_sweep_ctx *ctx) { return &ctx->def; }
size_t gdi_sweep_ctx_rows(const gdi_sweep_ctx *ctx) { return ctx->rows; }
bool gdi_sweep_stopped(const gdi_sweep_ctx *ctx) {
  return ctx->abort || (ctx->o.stop && *ctx->o.stop);
}

void gdi_sweep_row_get(const gdi_sweep_ctx *ctx, size_t row, double *rec) {
  const gd_sweep_result *r = &ctx->res[row];
  rec[0] = ctx->done[row];
  rec[1] = r->has_final;
  memcpy(rec + 2, r->final_q, sizeof r->final_q);
  memcpy(rec + 2 + GD_NDOF, r->final_v, sizeof r->final_v);
}

void gdi_sweep_row_set(gdi_sweep_ctx *ctx, size_t row, const double *rec) {
  gd_sweep_result *r = &ctx->res[row];
  ctx->done[row] = rec[0] != 0;
  r->has_final = rec[1] != 0;
  memcpy(r->final_q, rec + 2, sizeof r->final_q);
  memcpy(r->final_v, rec + 2 + GD_NDOF, sizeof r->final_v);
}

void gdi_sweep_set_sink(gdi_sweep_ctx *ctx, gdi_sweep_sink sink, void *user) {
  ctx->sink = sink;
  ctx->sink_user = user;
}

static const char journal_magic[] = "geardyn-sweep-journal 1 rows ";

/* read the journal's complete records into the slots (a torn last record is dropped) */
static int journal_load(gdi_sweep_ctx *ctx, const char *path, long long *valid_len,
                        gd_error *err) {
  char *data = NULL;
  size_t len = 0;
  int rc = gdi_fs_read_all(path, &data, &len, err);
  if (rc) return rc;
  *valid_len = 0;
  size_t ml = strlen(journal_magic);
  const char *nl = memchr(data, '\n', len);
  if (!nl || (size_t)(nl - data) < ml || strncmp(data, journal_magic, ml) != 0 ||
      strtoull(data + ml, NULL, 10) != ctx->rows) {
    free(data);
    GD_FAIL(err, GD_EFORMAT, "%s: not the journal of this sweep (%zu rows)", path, ctx->rows);
  }
  const char *p = nl + 1, *end = data + len;
  *valid_len = p - data;
  while (p < end) {
    const char *e = memchr(p, '\n', (size_t)(end - p));
    if (!e) break;  /* torn record */
    gd_sweep_result r;
    if (gdi_sweep_record_parse(&ctx->def, p, (size_t)(e - p), &r) != GD_OK) break;
    if (!ctx->done[r.row]) {
      ctx->res[r.row] = r;
      ctx->done[r.row] = 1;
      ctx->ndone++;
      ctx->nresumed++;
    } else {
      gd_sweep_result_free(&r);
    }
    p = e + 1;
    *valid_len = p - data;
  }
  free(data);
  return GD_OK;
}

/* append one record and fsync it */
static int journal_append(gdi_sweep_ctx *ctx, const char *line, size_t len, gd_error *err) {
  size_t off = 0;
  while (off < len) {
    ssize_t w = write(ctx->jfd, line + off, len - off);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) GD_FAIL(err, GD_EIO, "%s/points.journal: write failed: %s", ctx->o.outdir,
                        strerror(errno));
    off += (size_t)w;
  }
  if (fsync(ctx->jfd) != 0)
    GD_FAIL(err, GD_EIO, "%s/points.journal: fsync failed: %s", ctx->o.outdir, strerror(errno));
  return GD_OK;
}

int gdi_sweep_open(const gd_sweep_def *d, const gd_sweep_opts *o, int writer,
                   gdi_sweep_ctx **out, gd_error *err) {
  *out = NULL;
  int rc = gd_sweep_validate(d, err);
  if (rc) return rc;
  if (writer) {
    rc = gd_sweep_check_outdir(o, err);
    if (rc) return rc;
  }
  gdi_sweep_ctx *ctx = calloc(1, sizeof *ctx);
  if (!ctx) GD_FAIL(err, GD_ENOMEM, "sweep: out of memory");
  clock_gettime(CLOCK_MONOTONIC, &ctx->t0);
  ctx->def = *d;
  ctx->o = *o;
  ctx->writer = writer;
  ctx->jfd = -1;
  ctx->rows = gd_sweep_rows(d);
  ctx->res = calloc(ctx->rows, sizeof *ctx->res);
  ctx->done = calloc(ctx->rows, 1);
  if (!ctx->res || !ctx->done) {
    gdi_sweep_close(ctx);
    GD_FAIL(err, GD_ENOMEM, "sweep: out of memory for %zu rows", ctx->rows);
  }
  if (writer) {
    const char *dir = o->outdir;
    char jpath[GD_PATH_MAX + 32];
    rc = gdi_path_join(jpath, sizeof jpath, dir, "points.journal", err);
    if (!rc && !o->resume) {
      /* a new sweep: the directory and its missing parents (mkdir -p); with --force the old
         contents removed, which gd_sweep_check_outdir found to be geardyn's alone (results
         of a sweep or a run, report pages); then sweep.yaml, read back */
      if (!gdi_fs_is_dir(dir)) rc = gdi_fs_make_dirs(dir, err);
      else if (o->force) rc = gdi_fs_clear_outdir(dir, err);
      for (int i = 0; !rc && sweep_files[i]; i++) {
        char p[GD_PATH_MAX + 32];
        if (gdi_path_join(p, sizeof p, dir, sweep_files[i], NULL) == GD_OK) unlink(p);
      }
      if (!rc) rc = write_sweep_yaml(d, dir, err);
      if (!rc) {
        gd_sweep_def back;
        rc = gd_sweep_load(dir, &back, err);
        if (!rc) ctx->def = back;  /* fresh and resumed runs then use the same inputs */
      }
      if (!rc) {
        ctx->jfd = open(jpath, O_WRONLY | O_CREAT | O_TRUNC | O_APPEND, 0666);
        if (ctx->jfd < 0) rc = gdi_fail(err, GD_EIO, "%s: %s", jpath, strerror(errno));
      }
      if (!rc) {
        char head[96];
        int n = snprintf(head, sizeof head, "%s%zu\n", journal_magic, ctx->rows);
        rc = journal_append(ctx, head, (size_t)n, err);
      }
    } else if (!rc) {
      /* resume: the journal's complete records are kept, a torn tail is cut off */
      if (gdi_fs_exists(jpath)) {
        long long valid = 0;
        rc = journal_load(ctx, jpath, &valid, err);
        if (!rc) rc = gdi_fs_truncate(jpath, valid, err);
        if (!rc) {
          ctx->jfd = open(jpath, O_WRONLY | O_APPEND);
          if (ctx->jfd < 0) rc = gdi_fail(err, GD_EIO, "%s: %s", jpath, strerror(errno));
        }
      } else {
        ctx->jfd = open(jpath, O_WRONLY | O_CREAT | O_APPEND, 0666);
        if (ctx->jfd < 0) rc = gdi_fail(err, GD_EIO, "%s: %s", jpath, strerror(errno));
        if (!rc) {
          char head[96];
          int n = snprintf(head, sizeof head, "%s%zu\n", journal_magic, ctx->rows);
          rc = journal_append(ctx, head, (size_t)n, err);
        }
      }
    }
  }
  if (rc) {
    gdi_sweep_close(ctx);
    return rc;
  }
  *out = ctx;
  return GD_OK;
}

/* store a finished row (caller serialises): slot, journal, progress; takes r's memory */
int gdi_sweep_store(gdi_sweep_ctx *ctx, gd_sweep_result *r, gd_error *err) {
  if (r->row >= ctx->rows || ctx->done[r->row]) {
    gd_sweep_result_free(r);
    return GD_OK;
  }
  int rc = GD_OK;
  if (ctx->jfd >= 0) {
    char *line;
    size_t len;
    rc = gdi_sweep_record_format(r, &line, &len);
    if (rc) rc = gdi_fail(err, rc, "sweep: out of memory for a journal record");
    else {
      rc = journal_append(ctx, line, len, err);
      free(line);
    }
  }
  if (rc) {
    gd_sweep_result_free(r);
    return rc;
  }
  size_t row = r->row;
  ctx->res[row] = *r;
  memset(r, 0, sizeof *r);
  ctx->done[row] = 1;
  ctx->ndone++;
  if (ctx->o.progress) ctx->o.progress(ctx->o.progress_ctx, ctx->ndone, ctx->rows);
  return GD_OK;
}

/* the tasks: rows of one point, or one chain of points along the first parameter */
typedef struct task_list {
  size_t n, chain_len;
  int chains;   /* 1 with continuation */
} task_list;

static void tasks_of(const gd_sweep_def *d, task_list *t) {
  size_t grid = gd_sweep_grid_size(d);
  if (d->continuation == GD_CONTINUATION_NONE) {
    t->chains = 0;
    t->chain_len = 1;
    t->n = grid;
  } else {
    t->chains = 1;
    t->chain_len = d->param[0].n;
    t->n = (grid / d->param[0].n) * gd_sweep_branches(d);
  }
}

/* row of step k of task i (k < chain_len) */
static size_t task_row(const gd_sweep_def *d, const task_list *t, size_t i, size_t k) {
  if (!t->chains) return i;  /* one branch: row = grid point */
  size_t nb = gd_sweep_branches(d);
  size_t chain = i / nb, b = i % nb;
  int down = d->continuation == GD_CONTINUATION_DOWN || (d->continuation == GD_CONTINUATION_BOTH && b == 1);
  size_t i0 = down ? t->chain_len - 1 - k : k;
  size_t g = chain * t->chain_len + i0;
  return g * nb + b;
}

/* hand a finished row to the sink (MPI) or store it; serialised across threads */
static void deliver(gdi_sweep_ctx *ctx, gd_sweep_result *r) {
  int rc;
  gd_error e = {0};
#ifdef GD_WITH_OPENMP
#pragma omp critical(gd_sweep_deliver)
#endif
  {
    if (ctx->sink) rc = ctx->sink(ctx, r, ctx->sink_user);
    else rc = gdi_sweep_store(ctx, r, &e);
    if (rc && !ctx->fail_code) {
      ctx->fail_code = rc;
      ctx->fail = e;
      ctx->abort = 1;
    }
  }
}

/* run one task: its rows in order, each from the previous row's final state in a chain */
static void run_task(gdi_sweep_ctx *ctx, const task_list *t, size_t i) {
  const gd_sweep_def *d = &ctx->def;
  double q[GD_NDOF], v[GD_NDOF];
  int have = 0;
  for (size_t k = 0; k < t->chain_len; k++) {
    size_t row = task_row(d, t, i, k);
    if (ctx->done[row]) {
      /* already in the journal: its final state carries the chain on */
      have = ctx->res[row].has_final && ctx->res[row].status == GD_OK;
      if (have) {
        memcpy(q, ctx->res[row].final_q, sizeof q);
        memcpy(v, ctx->res[row].final_v, sizeof v);
      }
      continue;
    }
    if (gdi_sweep_stopped(ctx)) return;
    gd_sweep_result r;
    gd_error e = {0};
    int use = t->chains && have;
    int rc = gd_sweep_point(d, row, use ? q : NULL, use ? v : NULL, ctx->o.stop, &r, &e);
    if (rc == GD_EINTERRUPT) return;  /* dropped: recomputed on resume */
    if (rc != GD_OK) {
      /* the point could not be built: a failed row, the chain restarts from the case */
      memset(&r, 0, sizeof r);
      size_t nb = gd_sweep_branches(d);
      r.row = row;
      r.point = row / nb;
      r.branch = (int)(row % nb);
      for (size_t j = 0; j < d->nparams; j++) r.value[j] = gd_sweep_value(d, j, r.point);
      r.status = rc;
      r.lyapunov = r.lyapunov_err = GD_NAN;
      snprintf(r.regime, sizeof r.regime, "failed");
    }
    have = r.has_final && r.status == GD_OK;
    if (have) {
      memcpy(q, r.final_q, sizeof q);
      memcpy(v, r.final_v, sizeof v);
    }
    deliver(ctx, &r);
    gd_sweep_result_free(&r);
  }
}

int gdi_sweep_execute(gdi_sweep_ctx *ctx, int rank, int nranks, gd_error *err) {
  task_list t;
  tasks_of(&ctx->def, &t);
  /* pending tasks (any row not done), dealt round-robin over the ranks */
  size_t *mine = malloc((t.n ? t.n : 1) * sizeof *mine);
  if (!mine) GD_FAIL(err, GD_ENOMEM, "sweep: out of memory");
  size_t nmine = 0, npend = 0;
  for (size_t i = 0; i < t.n; i++) {
    int pending = 0;
    for (size_t k = 0; k < t.chain_len && !pending; k++)
      pending = !ctx->done[task_row(&ctx->def, &t, i, k)];
    if (!pending) continue;
    if ((int)(npend % (size_t)nranks) == rank) mine[nmine++] = i;
    npend++;
  }
  int nth = ctx->o.nthreads;
#ifdef GD_WITH_OPENMP
  if (nth <= 0) nth = omp_get_num_procs();
  if ((size_t)nth > nmine) nth = nmine ? (int)nmine : 1;
#pragma omp parallel for schedule(dynamic, 1) num_threads(nth)
#endif
  for (long long k = 0; k < (long long)nmine; k++) {
    if (gdi_sweep_stopped(ctx)) continue;
    run_task(ctx, &t, mine[k]);
  }
  (void)nth;
  free(mine);
  if (ctx->fail_code) {
    if (err) {
      snprintf(err->msg, sizeof err->msg, "%s", ctx->fail.msg);
      err->code = ctx->fail_code;
    }
    return ctx->fail_code;
  }
  return GD_OK;
}

int gdi_sweep_finish(gdi_sweep_ctx *ctx, gd_sweep_summary *sum, gd_error *err) {
  int rc = GD_OK;
  size_t done = 0;
  for (size_t i = 0; i < ctx->rows; i++) done += ctx->done[i];
  if (done == ctx->rows) {
    if (ctx->writer) rc = gd_sweep_write_tables(&ctx->def, ctx->res, ctx->o.outdir, err);
  } else if (ctx->o.stop && *ctx->o.stop) {
    rc = gdi_fail(err, GD_EINTERRUPT, "%s: sweep interrupted after %zu of %zu rows; "
                  "continue with --resume", ctx->o.outdir, done, ctx->rows);
  } else if (ctx->fail_code) {
    rc = ctx->fail_code;
  } else {
    rc = gdi_fail(err, GD_ESTATE, "%s: %zu of %zu rows missing", ctx->o.outdir,
                  ctx->rows - done, ctx->rows);
  }
  if (sum) {
    struct timespec t1;
    clock_gettime(CLOCK_MONOTONIC, &t1);
    sum->rows = ctx->rows;
    sum->done = done;
    sum->resumed = ctx->nresumed;
    size_t div = 0;
    for (size_t i = 0; i < ctx->rows; i++) div += ctx->done[i] && ctx->res[i].status == GD_EDIVERGE;
    sum->diverged = div;
    sum->wall_s = (double)(t1.tv_sec - ctx->t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - ctx->t0.tv_nsec);
  }
  return rc;
}

void gdi_sweep_close(gdi_sweep_ctx *ctx) {
  if (!ctx) return;
  if (ctx->jfd >= 0) close(ctx->jfd);
  if (ctx->res)
    for (size_t i = 0; i < ctx->rows; i++) gd_sweep_result_free(&ctx->res[i]);
  free(ctx->res);
  free(ctx->done);
  free(ctx);
}

int gd_sweep_run(const gd_sweep_def *d, const gd_sweep_opts *o, gd_sweep_summary *sum,
                 gd_error *err) {
  if (!o || o->magic != SWEEP_OPTS_MAGIC)
    GD_FAIL(err, GD_EINVAL, "sweep options not initialised (gd_sweep_opts_default)");
  gdi_sweep_ctx *ctx;
  int rc = gdi_sweep_open(d, o, 1, &ctx, err);
  if (rc) return rc;
  rc = gdi_sweep_execute(ctx, 0, 1, err);
  int frc = gdi_sweep_finish(ctx, sum, rc ? NULL : err);
  gdi_sweep_close(ctx);
  return rc ? rc : frc;
}

#ifndef GD_WITH_MPI
int gd_sweep_run_mpi(const gd_sweep_def *d, const gd_sweep_opts *o, gd_sweep_summary *sum,
                     gd_error *err) {
  (void)d;
  (void)o;
  (void)sum;
  GD_FAIL(err, GD_EUNSUP, "sweep: this build has no MPI (configure with Open MPI installed)");
}
#endif
