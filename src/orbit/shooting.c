/* SPDX-License-Identifier: GPL-3.0-or-later */
/* shooting.c: single and multiple shooting for periodic orbits, Newton with the segments'
   sensitivities, and the Floquet multipliers of the monodromy matrix (LAPACKE dgesv, dgeev;
   doc/theory.md §10) */
#include <gsl/gsl_blas.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "orbit_internal.h"

/* the Newton matrix is dense, (M n + 1)^2 doubles: 32 MiB at the most unknowns */
enum { GDI_ORBIT_MAX_SEGMENTS = 1000, GDI_ORBIT_MAX_UNKNOWNS = 2048 };

/* a flow or period failure: the system's own message, or one naming the call */
static int flow_fail(gdi_orbit_sys *s, int rc, const char *what, double lambda, gd_error *err) {
  if (rc > 0) rc = GD_ECALLBACK;
  if (!s->flow_err.msg[0])
    snprintf(s->flow_err.msg, sizeof s->flow_err.msg, "gd_periodic_ops.%s failed at lambda %.9g (%s)",
             what, lambda, gd_strerror(rc));
  s->flow_err.code = rc;
  if (rc == GD_ENOCONV || rc == GD_EDIVERGE) return GD_ENOCONV;
  GD_FAIL(err, rc, "%s", s->flow_err.msg);
}

int gdi_orbit_sys_init(gdi_orbit_sys *s, const gd_periodic_ops *ops, void *ctx,
                       const gd_orbit_opts *opts, const double *x0, gd_error *err) {
  memset(s, 0, sizeof *s);
  if (!ops) GD_FAIL(err, GD_EINVAL, "gd_orbit: ops is NULL");
  if (!ops->flow || !ops->period)
    GD_FAIL(err, GD_EINVAL, "gd_periodic_ops.%s: is NULL, the solver needs it",
            ops->flow ? "period" : "flow");
  if (ops->n < 1 || ops->n > GD_ORBIT_MAX_DIM)
    GD_FAIL(err, GD_ERANGE, "gd_periodic_ops.n: must be 1..%d, got %d", GD_ORBIT_MAX_DIM, ops->n);
  if (ops->n_extra < 0 || ops->n_extra > GD_ORBIT_MAX_EXTRA || ops->n_extra > ops->n)
    GD_FAIL(err, GD_ERANGE, "gd_periodic_ops.n_extra: must be 0..%d and at most n = %d, got %d",
            GD_ORBIT_MAX_EXTRA, ops->n, ops->n_extra);
  if (ops->n_trivial < 0 || ops->n_trivial > ops->n)
    GD_FAIL(err, GD_ERANGE, "gd_periodic_ops.n_trivial: must be 0..n = %d, got %d", ops->n,
            ops->n_trivial);
  int n = ops->n, ne = ops->n_extra;
  for (int i = 0; i < n; i++) s->col0[i] = 0;
  for (int k = 0; k < ne; k++) {
    int f = ops->fixed[k];
    if (f < 0 || f >= n)
      GD_FAIL(err, GD_ERANGE, "gd_periodic_ops.fixed[%d]: must be a component 0..%d, got %d", k,
              n - 1, f);
    if (s->col0[f] < 0)
      GD_FAIL(err, GD_EINVAL, "gd_periodic_ops.fixed[%d]: component %d is fixed twice", k, f);
    s->col0[f] = -1;
  }
  gd_orbit_opts o = opts ? *opts : (gd_orbit_opts){0};
  if (o.periods < 0) GD_FAIL(err, GD_ERANGE, "gd_orbit_opts.periods: must be >= 1, got %d", o.periods);
  if (o.segments < 0 || o.segments > GDI_ORBIT_MAX_SEGMENTS)
    GD_FAIL(err, GD_ERANGE, "gd_orbit_opts.segments: must be 1..%d, got %d",
            GDI_ORBIT_MAX_SEGMENTS, o.segments);
  if ((o.segments ? o.segments : 1) * n > GDI_ORBIT_MAX_UNKNOWNS)
    GD_FAIL(err, GD_ERANGE, "gd_orbit_opts.segments: segments x n must be at most %d, got %d x %d",
            GDI_ORBIT_MAX_UNKNOWNS, o.segments, n);
  if (!(o.tol >= 0.0) || !isfinite(o.tol))
    GD_FAIL(err, GD_ERANGE, "gd_orbit_opts.tol: must be > 0 (0 for 1e-10), got %g", o.tol);
  if (o.max_iter < 0)
    GD_FAIL(err, GD_ERANGE, "gd_orbit_opts.max_iter: must be >= 1 (0 for 20), got %d", o.max_iter);
  if (!x0) GD_FAIL(err, GD_EINVAL, "gd_orbit: the start state x0 is NULL");
  if (o.scale)
    for (int i = 0; i < n + ne + 1; i++)
      if (!(o.scale[i] > 0.0) || !isfinite(o.scale[i]))
        GD_FAIL(err, GD_ERANGE, "gd_orbit_opts.scale[%d]: must be > 0 and finite, got %g", i,
                o.scale[i]);
  s->ops = ops;
  s->ctx = ctx;
  s->n = n;
  s->ne = ne;
  s->N = o.periods ? o.periods : 1;
  s->M = o.segments ? o.segments : 1;
  s->tol = o.tol > 0.0 ? o.tol : 1e-10;
  s->max_iter = o.max_iter ? o.max_iter : 20;
  s->dim = s->M * n;
  for (int i = 0, c = 0; i < n; i++) s->col0[i] = s->col0[i] < 0 ? -1 : c++;
  for (int k = 0; k < ne; k++) s->fixed_val[k] = x0[ops->fixed[k]];
  size_t d1 = (size_t)s->dim + 1, M = (size_t)s->M, nn = (size_t)n;
  s->Jseg = malloc(M * nn * (nn + (size_t)ne) * sizeof(double));
  s->xs = malloc(M * nn * sizeof(double));
  s->xend = malloc(M * nn * sizeof(double));
  s->G = malloc(4 * d1 * sizeof(double));
  s->A = malloc(d1 * d1 * sizeof(double));
  s->b = malloc(d1 * sizeof(double));
  s->yt = malloc(d1 * sizeof(double));
  s->w = malloc(d1 * sizeof(double));
  s->ipiv = malloc(d1 * sizeof(lapack_int));
  if (!s->Jseg || !s->xs || !s->xend || !s->G || !s->A || !s->b || !s->yt || !s->ipiv || !s->w) {
    gdi_orbit_sys_free(s);
    GD_FAIL(err, GD_ENOMEM, "gd_orbit: out of memory for %d unknowns", s->dim);
  }
  for (int i = 0; i < n; i++) s->wx[i] = o.scale ? o.scale[i] : 1.0;
  for (int i = 0; i < n; i++)
    if (s->col0[i] >= 0) s->w[s->col0[i]] = s->wx[i];
  for (int k = 0; k < ne; k++) s->w[n - ne + k] = o.scale ? o.scale[n + k] : 1.0;
  for (int j = 1; j < s->M; j++)
    for (int i = 0; i < n; i++) s->w[(size_t)j * nn + (size_t)i] = s->wx[i];
  s->w[s->dim] = o.scale ? o.scale[n + ne] : 1.0;
  s->Gl = s->G + d1;
  s->Gp = s->G + 2 * d1;
  s->Gm = s->G + 3 * d1;
  s->flow_err = gdi_error_child(err);
  return GD_OK;
}

void gdi_orbit_sys_free(gdi_orbit_sys *s) {
  free(s->Jseg);
  free(s->xs);
  free(s->xend);
  free(s->G);
  free(s->A);
  free(s->b);
  free(s->yt);
  free(s->ipiv);
  free(s->w);
  memset(s, 0, sizeof *s);
}

static int period_at(gdi_orbit_sys *s, double lambda, gd_error *err) {
  double T = GD_NAN;
  s->flow_err.code = GD_OK;
  s->flow_err.msg[0] = '\0';
  int rc = s->ops->period(s->ctx, lambda, &T, &s->flow_err);
  if (rc) return flow_fail(s, rc, "period", lambda, err);
  if (!(T > 0.0) || !isfinite(T)) {
    /* a Newton iterate's lambda may leave the system's domain: the caller's step fails */
    s->flow_err.code = GD_ERANGE;
    snprintf(s->flow_err.msg, sizeof s->flow_err.msg,
             "gd_periodic_ops.period: must be > 0, got %g at lambda %.9g", T, lambda);
    return GD_ENOCONV;
  }
  s->T = s->N * T;
  return GD_OK;
}

/* the full start of segment 0 and xe from y */
static void unpack0(const gdi_orbit_sys *s, const double *y, double *x0, double *xe) {
  for (int i = 0; i < s->n; i++) {
    int c = s->col0[i];
    if (c >= 0) {
      x0[i] = y[c];
    } else {
      for (int k = 0; k < s->ne; k++)
        if (s->ops->fixed[k] == i) x0[i] = s->fixed_val[k];
    }
  }
  for (int k = 0; k < s->ne; k++) xe[k] = y[s->n - s->ne + k];
}

int gdi_orbit_pack(gdi_orbit_sys *s, double lambda, const double *x0, const double *xe,
                   double *y, gd_error *err) {
  int n = s->n, ne = s->ne;
  if (ne > 0 && !xe) GD_FAIL(err, GD_EINVAL, "gd_orbit: xe is NULL with n_extra = %d", ne);
  for (int i = 0; i < n; i++) {
    if (!isfinite(x0[i])) GD_FAIL(err, GD_ERANGE, "gd_orbit: x0[%d] is not finite", i);
    if (s->col0[i] >= 0) y[s->col0[i]] = x0[i];
  }
  for (int k = 0; k < ne; k++) {
    if (!isfinite(xe[k])) GD_FAIL(err, GD_ERANGE, "gd_orbit: xe[%d] is not finite", k);
    y[n - ne + k] = xe[k];
  }
  y[s->dim] = lambda;
  if (s->M == 1) return GD_OK;
  int rc = period_at(s, lambda, err);
  if (rc) return rc == GD_ENOCONV ? gdi_fail(err, s->flow_err.code, "%s", s->flow_err.msg) : rc;
  const double *xa = x0;
  for (int j = 1; j < s->M; j++) {
    double t0 = s->T * (j - 1) / s->M, t1 = s->T * j / s->M;
    rc = s->ops->flow(s->ctx, lambda, ne ? xe : NULL, t0, t1, xa, y + (size_t)j * n, NULL,
                      &s->flow_err);
    if (rc) {
      rc = flow_fail(s, rc, "flow", lambda, err);
      return rc == GD_ENOCONV ? gdi_fail(err, s->flow_err.code, "%s", s->flow_err.msg) : rc;
    }
    xa = y + (size_t)j * n;
  }
  return GD_OK;
}

/* the residual at y (into G) and, when jac, the segment sensitivities */
static int residual(gdi_orbit_sys *s, const double *y, double lambda, double *G, int jac,
                    gd_error *err) {
  int n = s->n, ne = s->ne, M = s->M;
  int rc = period_at(s, lambda, err);
  if (rc) return rc;
  double xe[GD_ORBIT_MAX_EXTRA];
  unpack0(s, y, s->xs, xe);
  for (int j = 1; j < M; j++) memcpy(s->xs + (size_t)j * n, y + (size_t)j * n, (size_t)n * sizeof(double));
  size_t blk = (size_t)n * (size_t)(n + ne);
  for (int j = 0; j < M; j++) {
    double t0 = s->T * j / M, t1 = s->T * (j + 1) / M;
    rc = s->ops->flow(s->ctx, lambda, ne ? xe : NULL, t0, t1, s->xs + (size_t)j * n,
                      s->xend + (size_t)j * n, jac ? s->Jseg + j * blk : NULL, &s->flow_err);
    if (rc) return flow_fail(s, rc, "flow", lambda, err);
  }
  double r2 = 0.0, x2 = 0.0;
  for (int j = 0; j < M; j++) {
    const double *next = s->xs + (size_t)((j + 1) % M) * n;
    for (int i = 0; i < n; i++) {
      double g = s->xend[(size_t)j * n + i] - next[i];
      G[(size_t)j * n + i] = g;
      r2 += (g / s->wx[i]) * (g / s->wx[i]);
    }
  }
  for (int i = 0; i < n; i++) x2 += (s->xs[i] / s->wx[i]) * (s->xs[i] / s->wx[i]);
  double res = sqrt(r2) / fmax(1.0, sqrt(x2));
  if (!isfinite(res)) {
    s->flow_err.code = GD_EDIVERGE;
    snprintf(s->flow_err.msg, sizeof s->flow_err.msg,
             "gd_orbit: the residual is not finite at lambda %.9g", lambda);
    return GD_ENOCONV;
  }
  if (G == s->G) s->res = res;
  return GD_OK;
}

int gdi_orbit_eval(gdi_orbit_sys *s, const double *y, int jac, gd_error *err) {
  if (jac) s->have_jac = 0;
  int rc = residual(s, y, y[s->dim], s->G, jac, err);
  if (!rc && jac) s->have_jac = 1;
  return rc;
}

int gdi_orbit_hold(gdi_orbit_sys *s, int on, double lambda, gd_error *err) {
  if (!s->ops->hold_grid) return GD_OK;
  s->held = on;
  s->hold_lambda = lambda;
  int rc = s->ops->hold_grid(s->ctx, on, lambda, &s->flow_err);
  if (rc) return flow_fail(s, rc, "hold_grid", lambda, err);
  return GD_OK;
}

/* d G / d lambda at y by central differences of the flow (the period's dependence
   included, since the segments' times follow N T(lambda)); s->xs, s->xend and s->T are
   those of y again afterwards only through the caller's next evaluation */
static int dlambda(gdi_orbit_sys *s, const double *y, gd_error *err) {
  double lam = y[s->dim], h = s->dlam;
  double T = s->T;
  /* both quotients on the grid of lambda (a grid that changes between them is a jump of the
     discretised flow, not its derivative), then the caller's hold again */
  int held = s->held;
  double held_lambda = s->hold_lambda;
  int rc = gdi_orbit_hold(s, 1, lam, err);
  if (!rc) rc = residual(s, y, lam + h, s->Gp, 0, err);
  if (!rc) rc = residual(s, y, lam - h, s->Gm, 0, err);
  int rc2 = gdi_orbit_hold(s, held, held_lambda, err);
  if (!rc) rc = rc2;
  s->T = T;
  if (rc) return rc;
  for (int i = 0; i < s->dim; i++) s->Gl[i] = (s->Gp[i] - s->Gm[i]) / (2.0 * h);
  return GD_OK;
}

/* the bordered Jacobian [dG/du dG/dlambda; c] into s->A (row-major, dim + 1 square) */
static void assemble(gdi_orbit_sys *s, const double *c, int with_gl) {
  int n = s->n, ne = s->ne, M = s->M, d = s->dim, d1 = d + 1;
  size_t blk = (size_t)n * (size_t)(n + ne);
  memset(s->A, 0, (size_t)d1 * (size_t)d1 * sizeof(double));
  for (int j = 0; j < M; j++) {
    const double *J = s->Jseg + j * blk;
    int next = (j + 1) % M;
    for (int r = 0; r < n; r++) {
      double *row = s->A + (size_t)(j * n + r) * (size_t)d1;
      for (int i = 0; i < n; i++) {
        int col = j == 0 ? s->col0[i] : j * n + i;
        if (col >= 0) row[col] += J[(size_t)r * (size_t)(n + ne) + (size_t)i];
      }
      for (int k = 0; k < ne; k++) row[n - ne + k] += J[(size_t)r * (size_t)(n + ne) + (size_t)(n + k)];
      int col = next == 0 ? s->col0[r] : next * n + r;
      if (col >= 0) row[col] -= 1.0;
      row[d] = with_gl ? s->Gl[j * n + r] : 0.0;
    }
  }
  double *last = s->A + (size_t)d * (size_t)d1;
  if (c) {
    memcpy(last, c, (size_t)d1 * sizeof(double));
  } else {
    last[d] = 1.0;
  }
}

static int solve(gdi_orbit_sys *s, const char *what, gd_error *err) {
  lapack_int d1 = s->dim + 1;
  lapack_int info = LAPACKE_dgesv(LAPACK_ROW_MAJOR, d1, 1, s->A, d1, s->ipiv, s->b, 1);
  if (info < 0) GD_FAIL(err, GD_EINVAL, "gd_orbit: LAPACKE_dgesv argument %d", (int)-info);
  if (info > 0) {
    s->flow_err.code = GD_ENOCONV;
    snprintf(s->flow_err.msg, sizeof s->flow_err.msg,
             "gd_orbit: the %s system is singular (pivot %d of %d)", what, (int)info, (int)d1);
    return GD_ENOCONV;
  }
  return GD_OK;
}

int gdi_orbit_newton(gdi_orbit_sys *s, double *y, const double *c, double cval, int damped,
                     int *iterations, gd_error *err) {
  int d = s->dim, d1 = d + 1;
  *iterations = 0;
  if (!c) y[d] = cval;
  int rc = gdi_orbit_eval(s, y, 1, err);
  if (rc) return rc;
  double res0 = s->res, best = s->res;
  int stalled = 0;
  for (int it = 0;; it++) {
    if (s->res < s->tol) {
      *iterations = it;
      return GD_OK;
    }
    /* Newton converges quadratically near a regular solution: three iterations in a row that
       fail to halve the least residual, once it is within 1e4 tolerances, mean a point it
       cannot reach (a flow that is not smooth enough there), and the caller's shorter step
       is the remedy */
    if (it > 0) {
      stalled = s->res > 0.5 * best && best < 1e4 * s->tol ? stalled + 1 : 0;
      best = fmin(best, s->res);
    }
    if (stalled == 3) {
      s->flow_err.code = GD_ENOCONV;
      snprintf(s->flow_err.msg, sizeof s->flow_err.msg,
               "gd_orbit: Newton stalls at lambda %.9g (residual %.3g after %d iterations, "
               "tolerance %.3g)", y[d], s->res, it, s->tol);
      return GD_ENOCONV;
    }
    if (it == s->max_iter) {
      s->flow_err.code = GD_ENOCONV;
      snprintf(s->flow_err.msg, sizeof s->flow_err.msg,
               "gd_orbit: Newton did not converge in %d iterations at lambda %.9g (residual %.3g, "
               "tolerance %.3g)", s->max_iter, y[d], s->res, s->tol);
      return GD_ENOCONV;
    }
    if (c) {
      rc = dlambda(s, y, err);
      if (rc) return rc;
    }
    assemble(s, c, c != NULL);
    double cy = 0.0;
    if (c)
      for (int i = 0; i < d1; i++) cy += c[i] * y[i];
    for (int i = 0; i < d; i++) s->b[i] = -s->G[i];
    s->b[d] = c ? cval - cy : 0.0;
    rc = solve(s, "Newton", err);
    if (rc) return rc;
    double res = s->res, alpha = 1.0;
    for (int tries = 0;; tries++) {
      for (int i = 0; i < d1; i++) s->yt[i] = y[i] + alpha * s->b[i];
      rc = gdi_orbit_eval(s, s->yt, 1, err);
      if (rc && rc != GD_ENOCONV) return rc;
      int better = !rc && s->res < res;
      if (!damped || better || tries == 6) break;
      alpha *= 0.5;
    }
    if (rc) return rc;
    memcpy(y, s->yt, (size_t)d1 * sizeof(double));
    if (s->res > 1e6 * fmax(res0, s->tol)) {
      s->flow_err.code = GD_ENOCONV;
      snprintf(s->flow_err.msg, sizeof s->flow_err.msg,
               "gd_orbit: Newton diverges at lambda %.9g (residual %.3g from %.3g)", y[d], s->res,
               res0);
      return GD_ENOCONV;
    }
  }
}

int gdi_orbit_chord(gdi_orbit_sys *s, double *y, const double *c, double cval, int max_chord,
                    int *iterations, gd_error *err) {
  int d = s->dim, d1 = d + 1;
  *iterations = 0;
  if (!c) y[d] = cval;
  lapack_int info = 1;
  if (s->have_jac) {
    assemble(s, c, c != NULL);
    info = LAPACKE_dgetrf(LAPACK_ROW_MAJOR, d1, d1, s->A, d1, s->ipiv);
    if (info < 0) GD_FAIL(err, GD_EINVAL, "gd_orbit: LAPACKE_dgetrf argument %d", (int)-info);
  }
  int it = 0, rc = GD_OK;
  if (info == 0) {
    rc = gdi_orbit_eval(s, y, 0, err);
    double prev = GD_INF;
    while (!rc && s->res >= s->tol && it < max_chord && !(s->res > GDI_CHORD_RATE * prev)) {
      prev = s->res;
      double cy = 0.0;
      if (c)
        for (int i = 0; i < d1; i++) cy += c[i] * y[i];
      for (int i = 0; i < d; i++) s->b[i] = -s->G[i];
      s->b[d] = c ? cval - cy : 0.0;
      info = LAPACKE_dgetrs(LAPACK_ROW_MAJOR, 'N', d1, 1, s->A, d1, s->ipiv, s->b, 1);
      if (info < 0) GD_FAIL(err, GD_EINVAL, "gd_orbit: LAPACKE_dgetrs argument %d", (int)-info);
      for (int i = 0; i < d1; i++) y[i] += s->b[i];
      it++;
      rc = gdi_orbit_eval(s, y, 0, err);
    }
    if (rc) return rc;
    if (s->res < s->tol) {
      /* the sensitivities at the solution, for its multipliers and tangent, on its grid */
      *iterations = it;
      if (s->held) rc = gdi_orbit_hold(s, 1, y[d], err);
      if (!rc) rc = gdi_orbit_eval(s, y, 1, err);
      if (rc || s->res < s->tol) return rc;
    }
  }
  int nit = 0;
  rc = gdi_orbit_newton(s, y, c, cval, 0, &nit, err);
  *iterations = it + 2 * nit;
  return rc;
}

int gdi_orbit_tangent(gdi_orbit_sys *s, const double *y, const double *tprev, double *t,
                      gd_error *err) {
  int d = s->dim, d1 = d + 1;
  int rc = dlambda(s, y, err);
  if (rc) return rc;
  /* bordered by tprev / w^2: the solution's scaled product with tprev is 1 */
  for (int i = 0; i < d1; i++) s->yt[i] = tprev[i] / (s->w[i] * s->w[i]);
  assemble(s, s->yt, 1);
  for (int i = 0; i < d; i++) s->b[i] = 0.0;
  s->b[d] = 1.0;
  rc = solve(s, "tangent", err);
  if (rc) return rc;
  double nrm = 0.0;
  for (int i = 0; i < d1; i++) nrm += (s->b[i] / s->w[i]) * (s->b[i] / s->w[i]);
  nrm = sqrt(nrm);
  for (int i = 0; i < d1; i++) t[i] = s->b[i] / nrm;
  return GD_OK;
}

static int by_abs_desc(const void *pa, const void *pb) {
  const gd_multiplier *a = pa, *b = pb;
  if (a->abs != b->abs) return a->abs < b->abs ? 1 : -1;
  if (a->re != b->re) return a->re < b->re ? 1 : -1;
  return (a->im < b->im) - (a->im > b->im);
}

int gdi_orbit_fill(gdi_orbit_sys *s, const double *y, int iterations, gd_orbit *o,
                   gd_error *err) {
  int n = s->n, ne = s->ne;
  memset(o, 0, sizeof *o);
  o->lambda = y[s->dim];
  o->period = s->T;
  o->n = n;
  o->n_extra = ne;
  unpack0(s, y, o->x0, o->xe);
  o->residual = s->res;
  o->iterations = iterations;
  /* the monodromy: the product of the segments' state columns, last segment leftmost */
  size_t nn = (size_t)n * (size_t)n, w = (size_t)(n + ne);
  double *P = malloc(3 * nn * sizeof(double));
  if (!P) GD_FAIL(err, GD_ENOMEM, "gd_orbit: out of memory for the monodromy matrix");
  double *Q = P + nn, *S = P + 2 * nn;
  for (int j = 0; j < s->M; j++) {
    const double *J = s->Jseg + (size_t)j * (size_t)n * w;
    double *dst = j == 0 ? P : S;
    for (int r = 0; r < n; r++)
      for (int i = 0; i < n; i++) dst[(size_t)r * n + i] = J[(size_t)r * w + i];
    if (j > 0) {
      gsl_matrix_view a = gsl_matrix_view_array(S, (size_t)n, (size_t)n);
      gsl_matrix_view b = gsl_matrix_view_array(P, (size_t)n, (size_t)n);
      gsl_matrix_view c = gsl_matrix_view_array(Q, (size_t)n, (size_t)n);
      gsl_blas_dgemm(CblasNoTrans, CblasNoTrans, 1.0, &a.matrix, &b.matrix, 0.0, &c.matrix);
      memcpy(P, Q, nn * sizeof(double));
    }
  }
  double wr[GD_ORBIT_MAX_DIM], wi[GD_ORBIT_MAX_DIM];
  lapack_int info = LAPACKE_dgeev(LAPACK_ROW_MAJOR, 'N', 'N', n, P, n, wr, wi, NULL, n, NULL, n);
  free(P);
  if (info != 0)
    GD_FAIL(err, GD_ENOCONV, "gd_orbit: LAPACKE_dgeev of the monodromy matrix failed (info %d)",
            (int)info);
  gd_multiplier mu[GD_ORBIT_MAX_DIM];
  int trivial[GD_ORBIT_MAX_DIM] = {0};
  for (int i = 0; i < n; i++) mu[i] = (gd_multiplier){wr[i], wi[i], hypot(wr[i], wi[i])};
  /* the n_trivial nearest +1 are the symmetries' */
  for (int k = 0; k < s->ops->n_trivial; k++) {
    int best = -1;
    double dbest = GD_INF;
    for (int i = 0; i < n; i++) {
      double di = hypot(mu[i].re - 1.0, mu[i].im);
      if (!trivial[i] && di < dbest) best = i, dbest = di;
    }
    trivial[best] = 1;
    o->trivial[o->n_trivial++] = mu[best];
  }
  for (int i = 0; i < n; i++)
    if (!trivial[i]) o->multipliers[o->n_multipliers++] = mu[i];
  qsort(o->multipliers, (size_t)o->n_multipliers, sizeof(gd_multiplier), by_abs_desc);
  qsort(o->trivial, (size_t)o->n_trivial, sizeof(gd_multiplier), by_abs_desc);
  o->max_abs_multiplier = o->n_multipliers ? o->multipliers[0].abs : 0.0;
  o->stable = o->max_abs_multiplier < 1.0;
  return GD_OK;
}

int gd_orbit_shoot(const gd_periodic_ops *ops, void *ctx, double lambda, const double *x0,
                   const double *xe, const gd_orbit_opts *opts, gd_orbit *out, gd_error *err) {
  if (!out) GD_FAIL(err, GD_EINVAL, "gd_orbit_shoot: out is NULL");
  if (!isfinite(lambda)) GD_FAIL(err, GD_ERANGE, "gd_orbit_shoot: lambda is not finite");
  gdi_orbit_sys s;
  int rc = gdi_orbit_sys_init(&s, ops, ctx, opts, x0, err);
  if (rc) return rc;
  double *y = malloc(((size_t)s.dim + 1) * sizeof(double));
  if (!y) {
    gdi_orbit_sys_free(&s);
    GD_FAIL(err, GD_ENOMEM, "gd_orbit_shoot: out of memory");
  }
  int it = 0;
  rc = gdi_orbit_pack(&s, lambda, x0, xe, y, err);
  if (!rc) rc = gdi_orbit_newton(&s, y, NULL, lambda, 1, &it, err);
  if (rc == GD_ENOCONV) {
    int code = s.flow_err.code == GD_ERANGE && y[s.dim] == lambda ? GD_ERANGE : GD_ENOCONV;
    rc = gdi_fail(err, code, "gd_orbit_shoot: %s", s.flow_err.msg);
  } else if (!rc) {
    rc = gdi_orbit_fill(&s, y, it, out, err);
  }
  free(y);
  gdi_orbit_sys_free(&s);
  return rc;
}
