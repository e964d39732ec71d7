/* SPDX-License-Identifier: GPL-3.0-or-later */
/* continuation.c: pseudo-arclength continuation of periodic orbits in a parameter, with the
   tangent from the extended Jacobian's null vector, Keller's orthogonal corrector, a step
   adapted to the corrector's iterations, and folds, period doublings, Neimark-Sacker and
   grazing points located on the branch (doc/theory.md §10) */
#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "orbit_internal.h"

const char *gd_branch_label_name(int label) {
  switch (label) {
  case GD_LABEL_FOLD: return "fold";
  case GD_LABEL_PERIOD_DOUBLING: return "period_doubling";
  case GD_LABEL_NEIMARK_SACKER: return "neimark_sacker";
  case GD_LABEL_GRAZING: return "grazing";
  default: return "";
  }
}

/* the corrector's nominal iterations (chord iterations, gdi_orbit_chord): fewer grow the
   step, more shrink it */
#define NOMINAL_ITER 8.0
/* chord iterations before the corrector turns to Newton */
#define MAX_CHORD 12
/* a step whose tangent turns by more than acos(0.8) (37 degrees) is retried shorter */
#define MIN_TANGENT_COS 0.8
/* a labelled point is located to this fraction of its interval's arclength */
#define LOCATE_TOL 1e-6
#define LOCATE_MAX_ITER 40

enum { TEST_FOLD, TEST_PD, TEST_NS, TEST_GRAZE, N_TESTS };

/* a point of the branch: unknowns, unit tangent, orbit and its test functions */
typedef struct bpoint {
  double *y, *t;
  gd_orbit o;
  double test[N_TESTS];
  int complex_out; /* complex multipliers with |mu| > 1 */
} bpoint;

typedef struct cont {
  gdi_orbit_sys s;
  const gd_continue_opts *opts;
  gd_branch_fn on_point;
  void *user;
  gd_continue_result *res;
  double arclength;
  double *row; /* dim + 1: the corrector's bordering row */
} cont;

static int label_of_test(int k) {
  static const int labels[N_TESTS] = {GD_LABEL_FOLD, GD_LABEL_PERIOD_DOUBLING,
                                      GD_LABEL_NEIMARK_SACKER, GD_LABEL_GRAZING};
  return labels[k];
}

/* test functions at a point: the tangent's lambda component (folds), prod (mu + 1) / (|mu| + 1)
   (a real mu through -1), Re prod_{i<j} (mu_i mu_j - 1) / (|mu_i| |mu_j| + 1) (a pair with
   mu_i mu_j = |mu|^2 = 1), the system's grazing function; each factor bounded by 1 */
static int tests_at(cont *c, bpoint *p, gd_error *err) {
  const gd_orbit *o = &p->o;
  p->test[TEST_FOLD] = p->t[c->s.dim];
  double complex pd = 1.0, ns = 1.0;
  p->complex_out = 0;
  for (int i = 0; i < o->n_multipliers; i++) {
    double complex mi = CMPLX(o->multipliers[i].re, o->multipliers[i].im);
    pd *= (mi + 1.0) / (o->multipliers[i].abs + 1.0);
    if (o->multipliers[i].im != 0.0 && o->multipliers[i].abs > 1.0) p->complex_out++;
    for (int j = i + 1; j < o->n_multipliers; j++) {
      double complex mj = CMPLX(o->multipliers[j].re, o->multipliers[j].im);
      ns *= (mi * mj - 1.0) / (o->multipliers[i].abs * o->multipliers[j].abs + 1.0);
    }
  }
  p->test[TEST_PD] = creal(pd);
  p->test[TEST_NS] = creal(ns);
  p->test[TEST_GRAZE] = 0.0;
  if (c->opts->grazing) {
    double g = GD_NAN;
    int rc = c->opts->grazing(c->s.ctx, o, &g, err);
    if (rc) {
      if (rc > 0) rc = GD_ECALLBACK;
      if (!err || !err->msg[0])
        return gdi_fail(err, rc, "gd_continue_opts.grazing failed at lambda %.9g", o->lambda);
      return rc;
    }
    if (!isfinite(g))
      GD_FAIL(err, GD_ERANGE, "gd_continue_opts.grazing: not finite at lambda %.9g", o->lambda);
    p->test[TEST_GRAZE] = g;
  }
  return GD_OK;
}

/* a point from the corrector: the chord corrector (chord) or Newton from y with the bordering
   row cr . y = cval (cr NULL: lambda = cval), then tangent (bordered by tprev), orbit and
   tests. GD_ENOCONV: no point. The located points take Newton: near a fold the hyperplane
   may cut the branch twice, and Newton's fresh Jacobian keeps to the intersection nearest
   the trial where a chord's older one may land on the other */
static int solve_point(cont *c, bpoint *p, const double *cr, double cval, const double *tprev,
                       int chord, gd_error *err) {
  int it = 0;
  /* the corrector on the grid of the predicted point, the tangent and multipliers on the
     solution's (gdi_orbit_chord, doc/theory.md §10.4) */
  int rc = gdi_orbit_hold(&c->s, 1, cr ? p->y[c->s.dim] : cval, err);
  if (!rc && chord) rc = gdi_orbit_chord(&c->s, p->y, cr, cval, MAX_CHORD, &it, err);
  if (!rc && !chord) rc = gdi_orbit_newton(&c->s, p->y, cr, cval, 0, &it, err);
  if (!rc) rc = gdi_orbit_tangent(&c->s, p->y, tprev, p->t, err);
  if (!rc) rc = gdi_orbit_fill(&c->s, p->y, it, &p->o, err);
  int rc2 = gdi_orbit_hold(&c->s, 0, 0.0, err);
  if (!rc) rc = rc2;
  if (!rc) rc = tests_at(c, p, err);
  return rc;
}

/* the scaled metric's product and distance */
static double dot(const cont *c, const double *a, const double *b) {
  const double *w = c->s.w;
  double s = 0.0;
  for (int i = 0; i <= c->s.dim; i++) s += a[i] * b[i] / (w[i] * w[i]);
  return s;
}

static double dist(const cont *c, const double *a, const double *b) {
  const double *w = c->s.w;
  double s = 0.0;
  for (int i = 0; i <= c->s.dim; i++) s += ((a[i] - b[i]) / w[i]) * ((a[i] - b[i]) / w[i]);
  return sqrt(s);
}

/* the corrector's bordering row for the tangent t: t / w^2, so row . y = dot(t, y) */
static const double *row_of(cont *c, const double *t) {
  for (int i = 0; i <= c->s.dim; i++) c->row[i] = t[i] / (c->s.w[i] * c->s.w[i]);
  return c->row;
}

static int emit(cont *c, const bpoint *p, double arclength, int label, gd_error *err) {
  c->res->points++;
  switch (label) {
  case GD_LABEL_FOLD: c->res->folds++; break;
  case GD_LABEL_PERIOD_DOUBLING: c->res->period_doublings++; break;
  case GD_LABEL_NEIMARK_SACKER: c->res->neimark_sacker++; break;
  case GD_LABEL_GRAZING: c->res->grazings++; break;
  default: break;
  }
  if (!c->on_point) return GD_OK;
  int rc = c->on_point(c->user, &p->o, arclength, label);
  if (!rc) return GD_OK;
  rc = rc == GD_EINTERRUPT ? GD_EINTERRUPT : GD_ECALLBACK;
  c->res->status = rc;
  snprintf(c->res->reason, sizeof c->res->reason, "stopped by on_point at lambda %.9g",
           p->o.lambda);
  GD_FAIL(err, rc, "gd_orbit_continue: on_point returned %s at lambda %.9g (point %d)",
          gd_status_name(rc), p->o.lambda, c->res->points);
}

/* does test k change between a and b */
static int crossed(const bpoint *a, const bpoint *b, int k, int have_graze) {
  if (k == TEST_GRAZE && !have_graze) return 0;
  int sa = a->test[k] > 0.0, sb = b->test[k] > 0.0;
  if (a->test[k] == 0.0 || sa == sb) return 0;
  /* Neimark-Sacker also changes the count of complex multipliers outside the circle, which
     a real pair with mu_i mu_j = 1 (a neutral saddle) does not */
  if (k == TEST_NS) return a->complex_out != b->complex_out;
  return 1;
}

static void copy_point(bpoint *dst, const bpoint *src, int d1) {
  memcpy(dst->y, src->y, (size_t)d1 * sizeof(double));
  memcpy(dst->t, src->t, (size_t)d1 * sizeof(double));
  dst->o = src->o;
  memcpy(dst->test, src->test, sizeof dst->test);
  dst->complex_out = src->complex_out;
}

/* locate test k's zero between a and b (corrected point b from a's tangent) by the Illinois
   secant on the arclength s = t_a . (y - y_a): into out the point of least |test| found
   inside the interval, *inside 1; *inside 0 when no trial inside did better than the ends */
static int locate(cont *c, const bpoint *a, const bpoint *b, int k, bpoint *trial, bpoint *out,
                  int *inside, gd_error *err) {
  int d1 = c->s.dim + 1;
  double ca = dot(c, a->t, a->y);
  double S = dot(c, a->t, b->y) - ca;
  double slo = 0.0, flo = a->test[k], shi = S, fhi = b->test[k];
  const bpoint *best0 = fabs(flo) <= fabs(fhi) ? a : b;
  copy_point(out, best0, d1);
  double fbest = fabs(best0->test[k]), sprev = best0 == a ? 0.0 : S;
  int side = 0;
  *inside = 0;
  for (int it = 0; it < LOCATE_MAX_ITER; it++) {
    double s = fhi != flo ? shi - fhi * (shi - slo) / (fhi - flo) : 0.5 * (slo + shi);
    if (!(s > fmin(slo, shi) && s < fmax(slo, shi))) s = 0.5 * (slo + shi);
    double th = s / S;
    for (int i = 0; i < d1; i++) trial->y[i] = a->y[i] + th * (b->y[i] - a->y[i]);
    int rc = solve_point(c, trial, row_of(c, a->t), ca + s, a->t, 1, err);
    if (rc == GD_ENOCONV) break;
    if (rc) return rc;
    double f = trial->test[k];
    if (fabs(f) < fbest) {
      fbest = fabs(f);
      copy_point(out, trial, d1);
      *inside = 1;
    }
    if (f == 0.0 || fabs(s - sprev) <= LOCATE_TOL * fabs(S)) break;
    sprev = s;
    if ((f > 0.0) == (fhi > 0.0)) {
      shi = s, fhi = f;
      if (side == -1) flo *= 0.5;
      side = -1;
    } else {
      slo = s, flo = f;
      if (side == +1) fhi *= 0.5;
      side = +1;
    }
  }
  return GD_OK;
}

/* the labelled points between a and b, in arclength order, then b; a crossing whose location
   found no point inside the interval labels b, the first point past it (a is already out) */
static int emit_interval(cont *c, const bpoint *a, const bpoint *b, bpoint *work, bpoint *lab,
                         gd_error *err) {
  int have_graze = c->opts->grazing != NULL;
  double sl[N_TESTS];
  int kl[N_TESTS], nl = 0, label_b = GD_LABEL_NONE;
  bpoint *found = lab;
  for (int k = 0; k < N_TESTS; k++) {
    if (!crossed(a, b, k, have_graze)) continue;
    int inside = 0;
    int rc = locate(c, a, b, k, work, &found[nl], &inside, err);
    if (rc) return rc;
    if (!inside) {
      if (label_b == GD_LABEL_NONE) label_b = label_of_test(k);
      continue;
    }
    sl[nl] = dist(c, found[nl].y, a->y);
    kl[nl] = k;
    nl++;
  }
  /* in order of the arclength from a */
  int order[N_TESTS];
  for (int i = 0; i < nl; i++) order[i] = i;
  for (int i = 1; i < nl; i++)
    for (int j = i; j > 0 && sl[order[j]] < sl[order[j - 1]]; j--) {
      int t = order[j];
      order[j] = order[j - 1];
      order[j - 1] = t;
    }
  for (int i = 0; i < nl && c->res->points < c->opts->max_points; i++) {
    int rc = emit(c, &found[order[i]], c->arclength + sl[order[i]], label_of_test(kl[order[i]]), err);
    if (rc) return rc;
  }
  c->arclength += dist(c, b->y, a->y);
  if (c->res->points >= c->opts->max_points) return GD_OK;
  return emit(c, b, c->arclength, label_b, err);
}

static void init_points(bpoint *p, int count, double *mem, int d1) {
  for (int i = 0; i < count; i++) {
    memset(&p[i], 0, sizeof p[i]);
    p[i].y = mem + (size_t)i * 2 * (size_t)d1;
    p[i].t = p[i].y + d1;
  }
}

/* the step's factor from the corrector's iterations: NOMINAL_ITER / iterations in [1/2, 2] */
static double it_factor(int iterations) {
  if (iterations <= 0) return 2.0;
  return fmin(2.0, fmax(0.5, NOMINAL_ITER / iterations));
}

static void swap_points(bpoint *a, bpoint *b) {
  bpoint t = *a;
  *a = *b;
  *b = t;
}

static int check_opts(const gd_continue_opts *o, gd_continue_opts *out, gd_error *err) {
  *out = *o;
  if (!isfinite(o->from) || !isfinite(o->to) || o->from == o->to)
    GD_FAIL(err, GD_ERANGE, "gd_continue_opts.from, to: must be finite and differ, got %g and %g",
            o->from, o->to);
  double span = fabs(o->to - o->from);
  if (!(o->step >= 0.0) || !isfinite(o->step))
    GD_FAIL(err, GD_ERANGE, "gd_continue_opts.step: must be > 0 (0 for |to - from|/100), got %g", o->step);
  out->step = o->step > 0.0 ? o->step : span / 100.0;
  if (!(o->step_min >= 0.0) || !isfinite(o->step_min) || o->step_min > out->step)
    GD_FAIL(err, GD_ERANGE, "gd_continue_opts.step_min: must be in [0, step = %g] (0 for step/1e4), got %g",
            out->step, o->step_min);
  out->step_min = o->step_min > 0.0 ? o->step_min : out->step * 1e-4;
  if (!(o->step_max >= 0.0) || !isfinite(o->step_max) || (o->step_max > 0.0 && o->step_max < out->step))
    GD_FAIL(err, GD_ERANGE, "gd_continue_opts.step_max: must be >= step = %g (0 for 10 step), got %g",
            out->step, o->step_max);
  out->step_max = o->step_max > 0.0 ? o->step_max : 10.0 * out->step;
  if (o->max_points < 0)
    GD_FAIL(err, GD_ERANGE, "gd_continue_opts.max_points: must be >= 1 (0 for 1000), got %d", o->max_points);
  out->max_points = o->max_points ? o->max_points : 1000;
  if (!(o->flow_tol >= 0.0) || !(o->flow_tol < 1e-2))
    GD_FAIL(err, GD_ERANGE, "gd_continue_opts.flow_tol: must be in [0, 1e-2) (0 for 1e-12), got %g",
            o->flow_tol);
  out->flow_tol = o->flow_tol > 0.0 ? o->flow_tol : 1e-12;
  return GD_OK;
}

enum { N_POINTS = 3 + N_TESTS };

static int run(cont *c, const gd_orbit *start, bpoint *P, gd_error *err) {
  gdi_orbit_sys *s = &c->s;
  const gd_continue_opts *o = c->opts;
  int d = s->dim, d1 = d + 1;
  double lo = fmin(o->from, o->to), hi = fmax(o->from, o->to);
  gd_continue_result *res = c->res;
  bpoint *a = &P[0], *b = &P[1], *work = &P[2], *lab = &P[3];
  int rc = gdi_orbit_pack(s, o->from, start->x0, start->xe, a->y, err);
  if (rc) return rc;
  int it = 0;
  rc = gdi_orbit_newton(s, a->y, NULL, o->from, 1, &it, err);
  /* the first tangent: bordered by the parameter's direction towards to */
  double *t0 = work->t;
  for (int i = 0; i < d; i++) t0[i] = 0.0;
  t0[d] = o->to > o->from ? 1.0 : -1.0;
  if (!rc) rc = gdi_orbit_tangent(s, a->y, t0, a->t, err);
  if (!rc) rc = gdi_orbit_fill(s, a->y, it, &a->o, err);
  if (!rc) rc = tests_at(c, a, err);
  if (rc == GD_ENOCONV) {
    res->status = GD_ENOCONV;
    snprintf(res->reason, sizeof res->reason, "no orbit at the start lambda %.9g: %.200s", o->from,
             s->flow_err.msg);
    GD_FAIL(err, GD_ENOCONV, "gd_orbit_continue: %s", res->reason);
  }
  if (rc) return rc;
  rc = emit(c, a, 0.0, GD_LABEL_NONE, err);
  if (rc) return rc;
  double h = o->step;
  while (res->points < o->max_points) {
    /* predictor along the tangent, corrector on the hyperplane orthogonal to it (Keller) */
    for (int i = 0; i < d1; i++) b->y[i] = a->y[i] + h * a->t[i];
    rc = solve_point(c, b, row_of(c, a->t), dot(c, a->t, b->y), a->t, 1, err);
    if (!rc && h > o->step_min && dot(c, a->t, b->t) < MIN_TANGENT_COS) {
      rc = GD_ENOCONV;
      snprintf(s->flow_err.msg, sizeof s->flow_err.msg,
               "the tangent turns by %.0f degrees over the step",
               acos(dot(c, a->t, b->t)) * 180.0 / M_PI);
    }
    if (rc == GD_ENOCONV) {
      /* the least step itself is tried before the branch ends: there a tangent that turns
         (a kink of a non-smooth branch, such as a grazing) is accepted */
      if (h <= o->step_min) {
        res->status = GD_ENOCONV;
        snprintf(res->reason, sizeof res->reason,
                 "the branch cannot go on from lambda %.9g (arclength %.6g): the corrector fails "
                 "at the least step %.3g: %.120s", a->o.lambda, c->arclength, h, s->flow_err.msg);
        return GD_OK;
      }
      h = fmax(h * 0.5, o->step_min);
      continue;
    }
    if (rc) return rc;
    double lb = b->o.lambda;
    if (lb < lo || lb > hi) {
      /* the end point at the bound the step crossed, with lambda held there */
      double bound = lb > hi ? hi : lo;
      double th = (bound - a->o.lambda) / (lb - a->o.lambda);
      for (int i = 0; i < d1; i++) b->y[i] = a->y[i] + th * (b->y[i] - a->y[i]);
      rc = solve_point(c, b, NULL, bound, a->t, 1, err);
      if (!rc) rc = emit_interval(c, a, b, work, lab, err);
      if (rc && rc != GD_ENOCONV) return rc;
      res->status = GD_OK;
      snprintf(res->reason, sizeof res->reason, "lambda left [%.9g, %.9g] at %.9g (arclength %.6g)",
               lo, hi, bound, c->arclength);
      return GD_OK;
    }
    rc = emit_interval(c, a, b, work, lab, err);
    if (rc) return rc;
    h = fmin(h * it_factor(b->o.iterations), o->step_max);
    swap_points(a, b);
  }
  res->status = GD_OK;
  snprintf(res->reason, sizeof res->reason, "max_points (%d) reached at lambda %.9g (arclength %.6g)",
           o->max_points, a->o.lambda, c->arclength);
  return GD_OK;
}

int gd_orbit_continue(const gd_periodic_ops *ops, void *ctx, const gd_orbit *start,
                      const gd_continue_opts *opts, gd_branch_fn on_point, void *user,
                      gd_continue_result *res, gd_error *err) {
  if (!res) GD_FAIL(err, GD_EINVAL, "gd_orbit_continue: res is NULL");
  memset(res, 0, sizeof *res);
  res->status = GD_EINVAL;
  if (!start || !opts) GD_FAIL(err, GD_EINVAL, "gd_orbit_continue: %s is NULL", start ? "opts" : "start");
  gd_continue_opts o;
  int rc = check_opts(opts, &o, err);
  if (rc) return res->status = rc;
  if (ops && start->n != ops->n)
    GD_FAIL(err, GD_EINVAL, "gd_orbit_continue: start has n = %d, the system %d", start->n, ops->n);
  cont c = {.opts = &o, .on_point = on_point, .user = user, .res = res};
  rc = gdi_orbit_sys_init(&c.s, ops, ctx, &opts->orbit, start->x0, err);
  if (rc) return res->status = rc;
  double scale = fmax(fmax(fabs(o.from), fabs(o.to)), fabs(o.to - o.from));
  c.s.dlam = cbrt(3.0 * o.flow_tol) * scale;
  int d1 = c.s.dim + 1;
  bpoint P[N_POINTS];
  double *mem = malloc(((size_t)N_POINTS * 2 + 1) * (size_t)d1 * sizeof(double));
  if (!mem) {
    gdi_orbit_sys_free(&c.s);
    GD_FAIL(err, GD_ENOMEM, "gd_orbit_continue: out of memory for %d unknowns", d1);
  }
  init_points(P, N_POINTS, mem, d1);
  c.row = mem + (size_t)N_POINTS * 2 * (size_t)d1;
  rc = run(&c, start, P, err);
  if (rc && res->status == GD_EINVAL) res->status = rc;
  free(mem);
  gdi_orbit_sys_free(&c.s);
  return rc;
}
