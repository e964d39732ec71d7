/* SPDX-License-Identifier: GPL-3.0-or-later */
/* test_orbit.c: shooting, Floquet multipliers and continuation (doc/theory.md §10) on textbook
   systems that the test integrates itself through gd_periodic_ops: a fixed-step RK4 of the
   state and its variational equations, with the switching instants of piecewise-linear forces
   located so that every RK4 step sees one smooth vector field */
#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "gd_test.h"
#include "geardyn/geardyn.h"
#include "orbit_internal.h"

#define CI_ CMPLX(0.0, 1.0)
#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

enum { MAXN = 8, MAXSW = 2 };

/* a first-order system x' = f(t, x, xe; lambda) forced at frequency lambda (or a fixed one),
   with linear switching functions g_k = x[sw_comp[k]] - sw_at[k] whose sign selects the
   branch of a piecewise-linear force (mode[k]) */
typedef struct tsys tsys;
struct tsys {
  int n, ne;
  int steps;       /* RK4 steps per forcing period */
  int nsw;         /* switching functions */
  int sw_comp[MAXSW];
  double sw_at[MAXSW];
  /* f and, when A is not NULL, df/d(x, xe): n rows of n + ne */
  void (*rhs)(const tsys *s, double t, const double *x, const double *xe, double lambda,
              const int *mode, double *f, double *A);
  double (*omega)(const tsys *s, double lambda); /* forcing frequency */
  double p[16];                                  /* the system's parameters */
  double diverge_above;                          /* flow fails for lambda above (0: never) */
  long flows;
};

static double omega_lambda(const tsys *s, double lambda) {
  (void)s;
  return lambda;
}

static int t_period(void *ctx, double lambda, double *T, gd_error *err) {
  const tsys *s = ctx;
  (void)err;
  *T = 2.0 * M_PI / s->omega(s, lambda);
  return 0;
}

/* the augmented derivative z' of z = (x, P) with P = dx/d(x0, xe), n x (n + ne) */
static void aug_deriv(const tsys *s, double t, const double *z, const double *xe, double lam,
                      const int *mode, int jac, double *dz) {
  int n = s->n, w = s->n + s->ne;
  double A[MAXN * (MAXN + 4)];
  s->rhs(s, t, z, xe, lam, mode, dz, jac ? A : NULL);
  if (!jac) return;
  const double *P = z + n;
  double *dP = dz + n;
  for (int r = 0; r < n; r++)
    for (int c = 0; c < w; c++) {
      double v = c >= n ? A[r * w + c] : 0.0;
      for (int k = 0; k < n; k++) v += A[r * w + k] * P[k * w + c];
      dP[r * w + c] = v;
    }
}

static void rk4(const tsys *s, double t, double h, const double *z, const double *xe, double lam,
                const int *mode, int jac, double *out) {
  int m = s->n + (jac ? s->n * (s->n + s->ne) : 0);
  double k1[MAXN * (MAXN + 5)], k2[MAXN * (MAXN + 5)], k3[MAXN * (MAXN + 5)],
      k4[MAXN * (MAXN + 5)], y[MAXN * (MAXN + 5)];
  aug_deriv(s, t, z, xe, lam, mode, jac, k1);
  for (int i = 0; i < m; i++) y[i] = z[i] + 0.5 * h * k1[i];
  aug_deriv(s, t + 0.5 * h, y, xe, lam, mode, jac, k2);
  for (int i = 0; i < m; i++) y[i] = z[i] + 0.5 * h * k2[i];
  aug_deriv(s, t + 0.5 * h, y, xe, lam, mode, jac, k3);
  for (int i = 0; i < m; i++) y[i] = z[i] + h * k3[i];
  aug_deriv(s, t + h, y, xe, lam, mode, jac, k4);
  for (int i = 0; i < m; i++) out[i] = z[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
}

static double swf(const tsys *s, int k, const double *x) { return x[s->sw_comp[k]] - s->sw_at[k]; }

/* a sampled state for the callers that want the orbit (NULL: none) */
typedef void (*sample_fn)(void *u, double t, const double *x, const double *dx);

/* one step of h from (t, z) with the modes frozen, ending at the first switching instant
   inside it: returns the fraction of h taken and flips that mode */
static double step_events(const tsys *s, double t, double h, double *z, const double *xe,
                          double lam, int *mode, int jac) {
  int m = s->n + (jac ? s->n * (s->n + s->ne) : 0);
  double out[MAXN * (MAXN + 5)];
  rk4(s, t, h, z, xe, lam, mode, jac, out);
  double first = 2.0;
  int kfirst = -1;
  for (int k = 0; k < s->nsw; k++) {
    double g0 = swf(s, k, z), g1 = swf(s, k, out);
    double hi = -1.0;
    if ((g1 > 0.0) != (mode[k] != 0)) {
      hi = 1.0;
    } else {
      /* both ends on the mode's side: an excursion across inside the step, from the cubic
         through the ends' values and slopes */
      double f0[MAXN], f1[MAXN];
      s->rhs(s, t, z, xe, lam, mode, f0, NULL);
      s->rhs(s, t + h, out, xe, lam, mode, f1, NULL);
      double d0 = h * f0[s->sw_comp[k]], d1 = h * f1[s->sw_comp[k]];
      if ((d0 > 0.0) != (d1 > 0.0)) {
        /* p(u) = g0 + d0 u + a u^2 + b u^3 */
        double a = 3.0 * (g1 - g0) - 2.0 * d0 - d1, b = 2.0 * (g0 - g1) + d0 + d1;
        double disc = a * a - 3.0 * b * d0, ue = -1.0;
        if (fabs(b) < 1e-300) {
          if (a != 0.0) ue = -d0 / (2.0 * a);
        } else if (disc >= 0.0) {
          double r1 = (-a + sqrt(disc)) / (3.0 * b), r2 = (-a - sqrt(disc)) / (3.0 * b);
          ue = (r1 > 0.0 && r1 < 1.0) ? r1 : r2;
        }
        if (ue > 0.0 && ue < 1.0) {
          double tmp[MAXN * (MAXN + 5)];
          rk4(s, t, ue * h, z, xe, lam, mode, 0, tmp);
          if ((swf(s, k, tmp) > 0.0) != (mode[k] != 0)) hi = ue;
        }
      }
    }
    if (hi < 0.0) continue;
    /* the crossing in (0, hi) by the Illinois secant on g(RK4 over u h) */
    double lo = 0.0, glo = g0, uhi = hi, ghi;
    {
      double tmp[MAXN * (MAXN + 5)];
      rk4(s, t, uhi * h, z, xe, lam, mode, 0, tmp);
      ghi = swf(s, k, tmp);
    }
    int side = 0;
    double u = 0.5 * hi;
    for (int it = 0; it < 100 && uhi - lo > 1e-15; it++) {
      u = uhi - ghi * (uhi - lo) / (ghi - glo);
      if (!(u > lo && u < uhi)) u = 0.5 * (lo + uhi);
      double tmp[MAXN * (MAXN + 5)];
      rk4(s, t, u * h, z, xe, lam, mode, 0, tmp);
      double g = swf(s, k, tmp);
      if (g == 0.0) break;
      if ((g > 0.0) == (glo > 0.0)) {
        lo = u, glo = g;
        if (side == 1) ghi *= 0.5;
        side = 1;
      } else {
        uhi = u, ghi = g;
        if (side == -1) glo *= 0.5;
        side = -1;
      }
      if (fabs(g) < 1e-15) break;
    }
    if (u < first) first = u, kfirst = k;
  }
  if (kfirst < 0) {
    memcpy(z, out, (size_t)m * sizeof(double));
    return 1.0;
  }
  rk4(s, t, first * h, z, xe, lam, mode, jac, out);
  memcpy(z, out, (size_t)m * sizeof(double));
  mode[kfirst] = !mode[kfirst];
  return first;
}

/* integrate from t0 to t1 with a fixed number of steps per forcing period (so that the
   discrete flow is smooth in lambda), the switching instants located */
static void integrate(const tsys *s, double lam, const double *xe, double t0, double t1,
                      double *z, int jac, sample_fn fn, void *u) {
  double T = 2.0 * M_PI / s->omega(s, lam);
  int ns = (int)lround((t1 - t0) / T * s->steps);
  if (ns < 1) ns = 1;
  double h = (t1 - t0) / ns;
  int mode[MAXSW];
  for (int k = 0; k < s->nsw; k++) mode[k] = swf(s, k, z) > 0.0;
  double t = t0;
  for (int i = 0; i < ns; i++) {
    double left = 1.0;
    double ts = t0 + i * h;
    t = ts;
    while (left > 1e-14) {
      double frac = step_events(s, t, left * h, z, xe, lam, mode, jac);
      t += frac * left * h;
      left -= frac * left;
      if (fn) {
        double f[MAXN];
        s->rhs(s, t, z, xe, lam, mode, f, NULL);
        fn(u, t, z, f);
      }
    }
  }
}

static int t_flow(void *ctx, double lambda, const double *xe, double t0, double t1,
                  const double *x0, double *x1, double *J, gd_error *err) {
  tsys *s = ctx;
  s->flows++;
  if (s->diverge_above > 0.0 && lambda > s->diverge_above) {
    snprintf(err->msg, sizeof err->msg, "test flow: diverged at lambda %g", lambda);
    return GD_EDIVERGE;
  }
  int n = s->n, w = s->n + s->ne;
  double z[MAXN * (MAXN + 5)];
  memcpy(z, x0, (size_t)n * sizeof(double));
  for (int r = 0; r < n; r++)
    for (int c = 0; c < w; c++) z[n + r * w + c] = r == c ? 1.0 : 0.0;
  integrate(s, lambda, xe, t0, t1, z, J != NULL, NULL, NULL);
  memcpy(x1, z, (size_t)n * sizeof(double));
  if (J) memcpy(J, z + n, (size_t)(n * w) * sizeof(double));
  return 0;
}

static gd_periodic_ops ops_of(const tsys *s) {
  gd_periodic_ops o = {.n = s->n, .n_extra = s->ne, .period = t_period, .flow = t_flow};
  return o;
}

/* ------------------------------------------------------------------ linear oscillator */

/* m x'' + c x' + k x = F cos(lambda t): p = m, c, k, F */
static void lin_rhs(const tsys *s, double t, const double *x, const double *xe, double lam,
                    const int *mode, double *f, double *A) {
  const double m = s->p[0], c = s->p[1], k = s->p[2], F = s->p[3];
  f[0] = x[1];
  f[1] = (F * cos(lam * t) - c * x[1] - k * x[0]) / m;
  if (A) {
    A[0] = 0.0, A[1] = 1.0;
    A[2] = -k / m, A[3] = -c / m;
  }
}

static tsys lin_sys(void) {
  tsys s = {.n = 2, .steps = 1000, .rhs = lin_rhs, .omega = omega_lambda};
  s.p[0] = 1.0, s.p[1] = 0.1, s.p[2] = 4.0, s.p[3] = 1.0;
  return s;
}

static void test_linear(void) {
  tsys s = lin_sys();
  gd_periodic_ops ops = ops_of(&s);
  const double m = s.p[0], c = s.p[1], k = s.p[2], F = s.p[3], W = 1.3;
  double complex H = F / (k - m * W * W + CI_ * c * W);
  double T = 2.0 * M_PI / W;
  double complex s1 = (-c + csqrt(c * c - 4.0 * m * k)) / (2.0 * m);
  double complex mu = cexp(s1 * T);
  /* RK4 of 1000 steps a period: |s h| = 0.0097, the per-step error |s h|^5/120 of the
     amplification gives 7e-11 relative over the period, the orbit likewise */
  for (int M = 1; M <= 4; M += 3) {
    gd_orbit_opts oo = {.segments = M};
    gd_orbit o;
    gd_error err = {0};
    double x0[2] = {0.0, 0.0};
    GD_CHECK_STATUS(gd_orbit_shoot(&ops, &s, W, x0, NULL, &oo, &o, &err), GD_OK);
    GD_CHECK_CLOSE(o.x0[0], creal(H), 0.0, 1e-9);
    GD_CHECK_CLOSE(o.x0[1], creal(CI_ * W * H), 0.0, 1e-9);
    GD_CHECK_CLOSE(o.period, T, 1e-15, 0.0);
    GD_CHECK_EQ_INT(o.n_multipliers, 2);
    GD_CHECK_EQ_INT(o.n_trivial, 0);
    GD_CHECK(o.residual < 1e-10);
    /* the pair exp(s T), exp(conj(s) T), the positive imaginary part first */
    GD_CHECK_CLOSE(o.multipliers[0].re, creal(mu), 0.0, 1e-9);
    GD_CHECK_CLOSE(fabs(o.multipliers[0].im), fabs(cimag(mu)), 0.0, 1e-9);
    GD_CHECK_CLOSE(o.multipliers[0].im, -o.multipliers[1].im, 0.0, 1e-15);
    GD_CHECK_CLOSE(o.max_abs_multiplier, cabs(mu), 1e-9, 0.0);
    GD_CHECK(o.stable);
    /* two forcing periods: the same orbit, the multipliers squared */
    gd_orbit o2;
    gd_orbit_opts o2o = {.segments = M, .periods = 2};
    GD_CHECK_STATUS(gd_orbit_shoot(&ops, &s, W, x0, NULL, &o2o, &o2, &err), GD_OK);
    GD_CHECK_CLOSE(o2.x0[0], creal(H), 0.0, 1e-9);
    GD_CHECK_CLOSE(o2.period, 2.0 * T, 1e-15, 0.0);
    GD_CHECK_CLOSE(o2.multipliers[0].abs, cabs(mu * mu), 2e-9, 0.0);
    GD_CHECK_CLOSE(o2.multipliers[0].re, creal(mu * mu), 0.0, 2e-9);
    printf("linear, %d segment(s): x0 %.12f (exact %.12f), mu %.12f%+.12fi (exact %.12f%+.12fi), "
           "%d iterations\n", M, o.x0[0], creal(H), o.multipliers[0].re, o.multipliers[0].im,
           creal(mu), cimag(mu), o.iterations);
  }
}

/* the tangent from the extended Jacobian, with dG/dlambda from central differences of the
   flow (the period's dependence included), against d(x0, v0)/dOmega of the closed form: its
   error is the central difference's delta^2 |d3G/dlambda3| / 6, so a quarter of the default step
   (cbrt(3e-12) Omega = 1.9e-4) divides it by 16 (8 to 32 allowed: the rounding, 1e-14 / delta,
   and the RK4 orbit's error of 4e-11 are below 2 % of it) */
static void tangent_error(int M, double dlam, double *ex, double *ev) {
  tsys s = lin_sys();
  gd_periodic_ops ops = ops_of(&s);
  const double m = s.p[0], c = s.p[1], k = s.p[2], F = s.p[3], W = 1.3;
  double complex den = k - m * W * W + CI_ * c * W;
  double complex H = F / den, dH = -F * (-2.0 * m * W + CI_ * c) / (den * den);
  double dx = creal(dH), dv = creal(CI_ * H + CI_ * W * dH);
  gdi_orbit_sys sy;
  gd_error err = {0};
  gd_orbit_opts oo = {.segments = M};
  double x0[2] = {0.0, 0.0};
  GD_CHECK_STATUS(gdi_orbit_sys_init(&sy, &ops, &s, &oo, x0, &err), GD_OK);
  sy.dlam = dlam;
  double y[7], t[7], e[7] = {0};
  int it;
  GD_CHECK_STATUS(gdi_orbit_pack(&sy, W, x0, NULL, y, &err), GD_OK);
  GD_CHECK_STATUS(gdi_orbit_newton(&sy, y, NULL, W, 1, &it, &err), GD_OK);
  e[sy.dim] = 1.0;
  GD_CHECK_STATUS(gdi_orbit_tangent(&sy, y, e, t, &err), GD_OK);
  GD_CHECK(t[sy.dim] > 0.0);
  double nrm = 0.0;
  for (int i = 0; i <= sy.dim; i++) nrm += t[i] * t[i];
  GD_CHECK_CLOSE(nrm, 1.0, 1e-14, 0.0);
  *ex = t[0] / t[sy.dim] - dx;
  *ev = t[1] / t[sy.dim] - dv;
  gdi_orbit_sys_free(&sy);
}

static void test_tangent(void) {
  double d = cbrt(3e-12) * 1.3;
  for (int M = 1; M <= 3; M += 2) {
    double ex1, ev1, ex4, ev4;
    tangent_error(M, d, &ex1, &ev1);
    tangent_error(M, d / 4.0, &ex4, &ev4);
    printf("tangent, %d segment(s): d(x0, v0)/dOmega error %.3g %.3g (delta %.3g), %.3g %.3g "
           "(delta / 4)\n", M, ex1, ev1, d, ex4, ev4);
    GD_CHECK(fabs(ex1) < 1e-6 && fabs(ev1) < 1e-6);
    GD_CHECK(fabs(ex1 / ex4) > 8.0 && fabs(ex1 / ex4) < 32.0);
    GD_CHECK(fabs(ev1 / ev4) > 8.0 && fabs(ev1 / ev4) < 32.0);
  }
}

/* ------------------------------------------------------------------ Duffing */

/* x'' + 2 zeta x' + x + gamma x^3 = F cos(lambda t) in the unit u of x (the state is x u):
   p = zeta, gamma, F, u */
static void duf_rhs(const tsys *s, double t, const double *x, const double *xe, double lam,
                    const int *mode, double *f, double *A) {
  const double z = s->p[0], u = s->p[3], g = s->p[1] / (u * u), F = s->p[2] * u;
  f[0] = x[1];
  f[1] = F * cos(lam * t) - 2.0 * z * x[1] - x[0] - g * x[0] * x[0] * x[0];
  if (A) {
    A[0] = 0.0, A[1] = 1.0;
    A[2] = -1.0 - 3.0 * g * x[0] * x[0], A[3] = -2.0 * z;
  }
}

/* one-term harmonic balance: w = Omega^2 on the branch above the backbone,
   (1 - w + 3/4 g a^2)^2 + 4 z^2 w = F^2 / a^2, plus (corr) the first-order effect of the third
   harmonic a3 = g a^3 / (4 (9 w - 1)) on the first harmonic's balance, 3/4 g a^2 a3 / a */
static double hb_w(double a, double z, double g, double F, int corr) {
  double kap = 0.75 * g * a * a;
  double c = 1.0 + kap - 2.0 * z * z;
  double D = c * c - (1.0 + kap) * (1.0 + kap) + F * F / (a * a);
  if (D < 0.0) return GD_NAN;
  double w = c + sqrt(D);
  if (corr) {
    for (int it = 0; it < 50; it++) {
      double a3 = g * a * a * a / (4.0 * (9.0 * w - 1.0));
      double k2 = kap + 0.75 * g * a * a3;
      double c2 = 1.0 + k2 - 2.0 * z * z;
      double D2 = c2 * c2 - (1.0 + k2) * (1.0 + k2) + F * F / (a * a);
      if (D2 < 0.0) return GD_NAN;
      w = c2 + sqrt(D2);
    }
  }
  return w;
}

/* the extremum of w(a) in [lo, hi] (sign +1 max, -1 min) by golden section */
static void hb_fold(double lo, double hi, int sign, double z, double g, double F, int corr,
                    double *a_out, double *W_out) {
  const double r = 0.5 * (sqrt(5.0) - 1.0);
  double x1 = hi - r * (hi - lo), x2 = lo + r * (hi - lo);
  double f1 = sign * hb_w(x1, z, g, F, corr), f2 = sign * hb_w(x2, z, g, F, corr);
  for (int it = 0; it < 200 && hi - lo > 1e-13; it++) {
    if (f1 > f2) {
      hi = x2, x2 = x1, f2 = f1;
      x1 = hi - r * (hi - lo);
      f1 = sign * hb_w(x1, z, g, F, corr);
    } else {
      lo = x1, x1 = x2, f1 = f2;
      x2 = lo + r * (hi - lo);
      f2 = sign * hb_w(x2, z, g, F, corr);
    }
  }
  *a_out = 0.5 * (lo + hi);
  *W_out = sqrt(hb_w(*a_out, z, g, F, corr));
}

typedef struct fourier_acc {
  double W, t_prev, x_prev, c1, s1;
  int first;
} fourier_acc;

/* the first harmonic of x over the orbit by the trapezoid rule on the RK4 samples (spectrally
   accurate on a periodic function, up to the uneven steps at switches: none here) */
static void fourier_sample(void *u, double t, const double *x, const double *dx) {
  fourier_acc *f = u;
  (void)dx;
  if (!f->first) {
    double h = t - f->t_prev;
    f->c1 += 0.5 * h * (f->x_prev * cos(f->W * f->t_prev) + x[0] * cos(f->W * t));
    f->s1 += 0.5 * h * (f->x_prev * sin(f->W * f->t_prev) + x[0] * sin(f->W * t));
  }
  f->first = 0;
  f->t_prev = t;
  f->x_prev = x[0];
}

static double first_harmonic(const tsys *s, const gd_orbit *o) {
  fourier_acc f = {.W = s->omega(s, o->lambda), .t_prev = 0.0, .x_prev = o->x0[0], .first = 0};
  double z[MAXN * (MAXN + 5)];
  memcpy(z, o->x0, (size_t)s->n * sizeof(double));
  integrate(s, o->lambda, o->xe, 0.0, o->period, z, 0, fourier_sample, &f);
  double T = o->period;
  return 2.0 / T * hypot(f.c1, f.s1);
}

enum { MAXPTS = 4000 };
typedef struct branch {
  int n;
  gd_orbit o[MAXPTS];
  double s[MAXPTS];
  int label[MAXPTS];
} branch;

static int record(void *user, const gd_orbit *o, double arclength, int label) {
  branch *b = user;
  if (b->n < MAXPTS) {
    b->o[b->n] = *o;
    b->s[b->n] = arclength;
    b->label[b->n] = label;
    b->n++;
  }
  return 0;
}

static branch g_branch;

/* the multiplier nearest target (nontrivial ones) */
static double nearest_to(const gd_orbit *o, double complex target, gd_multiplier *out) {
  double best = GD_INF;
  for (int i = 0; i < o->n_multipliers; i++) {
    double d = cabs(CMPLX(o->multipliers[i].re, o->multipliers[i].im) - target);
    if (d < best) best = d, *out = o->multipliers[i];
  }
  return best;
}

/* between labelled points the verdict does not change; at a fold a real multiplier is at +1,
   at a period doubling one at -1, at Neimark-Sacker a complex pair on the circle, each to
   the located test function's accuracy */
static void check_labels(const branch *b, double tol, const char *name) {
  int changes_unlabelled = 0;
  for (int i = 1; i < b->n; i++) {
    if (b->label[i] || b->label[i - 1]) continue;
    if (b->o[i].stable != b->o[i - 1].stable) {
      changes_unlabelled++;
      printf("%s: stability changes between unlabelled points at lambda %.6f and %.6f\n", name,
             b->o[i - 1].lambda, b->o[i].lambda);
    }
  }
  GD_CHECK_EQ_INT(changes_unlabelled, 0);
  for (int i = 0; i < b->n; i++) {
    gd_multiplier m = {0};
    double d;
    switch (b->label[i]) {
    case GD_LABEL_FOLD:
      d = nearest_to(&b->o[i], 1.0, &m);
      GD_CHECK(d < tol);
      break;
    case GD_LABEL_PERIOD_DOUBLING:
      d = nearest_to(&b->o[i], -1.0, &m);
      GD_CHECK(d < tol);
      GD_CHECK(m.im == 0.0);
      break;
    case GD_LABEL_NEIMARK_SACKER: {
      double best = GD_INF;
      for (int j = 0; j < b->o[i].n_multipliers; j++)
        if (b->o[i].multipliers[j].im != 0.0 && fabs(b->o[i].multipliers[j].abs - 1.0) < best)
          best = fabs(b->o[i].multipliers[j].abs - 1.0), m = b->o[i].multipliers[j];
      d = best;
      GD_CHECK(d < tol);
      break;
    }
    default: continue;
    }
    printf("%s: %-16s lambda %.8f, multiplier %.8f%+.8fi (|mu| %.8f), distance %.2g\n", name,
           gd_branch_label_name(b->label[i]), b->o[i].lambda, m.re, m.im, m.abs, d);
  }
}

static void test_duffing(void) {
  tsys s = {.n = 2, .steps = 800, .rhs = duf_rhs, .omega = omega_lambda};
  const double z = 0.05, g = 0.3, F = 0.15;
  s.p[0] = z, s.p[1] = g, s.p[2] = F, s.p[3] = 1.0;
  gd_periodic_ops ops = ops_of(&s);
  double W0 = 0.6;
  double x0[2] = {F / (1.0 - W0 * W0), 0.0};
  gd_orbit start;
  gd_error err = {0};
  GD_CHECK_STATUS(gd_orbit_shoot(&ops, &s, W0, x0, NULL, NULL, &start, &err), GD_OK);
  gd_continue_opts co = {.from = W0, .to = 1.6, .step = 0.02, .step_max = 0.05};
  gd_continue_result res;
  branch *b = &g_branch;
  b->n = 0;
  GD_CHECK_STATUS(gd_orbit_continue(&ops, &s, &start, &co, record, b, &res, &err), GD_OK);
  printf("duffing: %d points, %d folds, %d PD, %d NS; %s\n", res.points, res.folds,
         res.period_doublings, res.neimark_sacker, res.reason);
  GD_CHECK_EQ_INT(res.status, GD_OK);
  GD_CHECK_EQ_INT(res.folds, 2);
  GD_CHECK_EQ_INT(res.period_doublings, 0);
  GD_CHECK_EQ_INT(res.neimark_sacker, 0);
  GD_CHECK_CLOSE(b->o[b->n - 1].lambda, 1.6, 0.0, 1e-12);
  /* the harmonic-balance folds: the maximum (jump down) and minimum (jump up) of Omega(a) on
     the branch above the backbone, between a = F (static-like) and the peak */
  double apk = 0.0;
  for (double a = 0.01; a < 10.0; a += 1e-4)
    if (isfinite(hb_w(a, z, g, F, 0))) apk = a;
  double ad, Wd, au, Wu, adc, Wdc, auc, Wuc;
  hb_fold(0.5 * apk, apk, +1, z, g, F, 0, &ad, &Wd);
  hb_fold(0.05, 0.9 * apk, -1, z, g, F, 0, &au, &Wu);
  double apkc = 0.0;
  for (double a = 0.01; a < 10.0; a += 1e-4)
    if (isfinite(hb_w(a, z, g, F, 1))) apkc = a;
  hb_fold(0.5 * apkc, apkc, +1, z, g, F, 1, &adc, &Wdc);
  hb_fold(0.05, 0.9 * apk, -1, z, g, F, 1, &auc, &Wuc);
  int nf = 0;
  double Wf[2] = {0.0, 0.0}, af[2] = {0.0, 0.0};
  int idx[2] = {-1, -1};
  for (int i = 0; i < b->n; i++)
    if (b->label[i] == GD_LABEL_FOLD && nf < 2) {
      idx[nf] = i;
      Wf[nf] = b->o[i].lambda;
      af[nf] = first_harmonic(&s, &b->o[i]);
      nf++;
    }
  GD_CHECK_EQ_INT(nf, 2);
  /* the branch meets the jump-down fold first (higher Omega), then the jump-up one. The
     one-term HB misses the third harmonic a3 (1.5 % of a here); its first-order effect on the
     first harmonic's balance (hb_w's corr) estimates the truncation error. The terms left out
     of that estimate (a3's own cubic term, 6 % of it; the damping's phase shift of a3, 3 %)
     are an order below it: 1.5 times the estimate, plus 1e-4 for the located fold, bounds
     the HB1 error of the fold frequencies and of the jump-up amplitude */
  double eWd = fabs(Wdc - Wd), eWu = fabs(Wuc - Wu), eau = fabs(auc - au);
  printf("duffing folds: jump-down Omega %.6f a %.6f (HB1 %.6f, %.6f; HB1+3 %.6f, %.6f), "
         "jump-up Omega %.6f a %.6f (HB1 %.6f, %.6f; HB1+3 %.6f, %.6f)\n",
         Wf[0], af[0], Wd, ad, Wdc, adc, Wf[1], af[1], Wu, au, Wuc, auc);
  GD_CHECK_CLOSE(Wf[0], Wd, 0.0, 1.5 * eWd + 1e-4);
  GD_CHECK_CLOSE(Wf[1], Wu, 0.0, 1.5 * eWu + 1e-4);
  GD_CHECK_CLOSE(af[1], au, 0.0, 1.5 * eau + 1e-4);
  /* the jump-down fold sits where Omega(a) is flat next to the peak (w = c + sqrt(D), D -> 0),
     so its amplitude moves by delta'(a) / w''(a) for an error delta(a) of the relation, which
     sqrt(D) amplifies: the well-conditioned check is that the fold point lies on the HB
     curve, Omega_HB1(a) at the fold's amplitude within the same bound */
  double Wa = sqrt(hb_w(af[0], z, g, F, 0)), Wac = sqrt(hb_w(af[0], z, g, F, 1));
  printf("duffing: at the jump-down fold's amplitude, HB1 Omega %.6f, HB1+3 %.6f\n", Wa, Wac);
  GD_CHECK_CLOSE(Wf[0], Wa, 0.0, 1.5 * fabs(Wac - Wa) + 1e-4);
  /* the middle branch, between the folds, is unstable; the rest stable */
  int wrong = 0;
  for (int i = 0; i < b->n; i++) {
    if (b->label[i]) continue;
    int middle = i > idx[0] && i < idx[1];
    if (b->o[i].stable == middle) wrong++;
  }
  GD_CHECK_EQ_INT(wrong, 0);
  check_labels(b, 1e-4, "duffing");
  /* a middle-branch orbit again by multiple shooting from a perturbed guess */
  int im = (idx[0] + idx[1]) / 2;
  gd_orbit_opts oo = {.segments = 3};
  gd_orbit o;
  double g0[2] = {b->o[im].x0[0] * 1.01, b->o[im].x0[1] * 0.99};
  GD_CHECK_STATUS(gd_orbit_shoot(&ops, &s, b->o[im].lambda, g0, NULL, &oo, &o, &err), GD_OK);
  GD_CHECK_CLOSE(o.x0[0], b->o[im].x0[0], 0.0, 1e-8);
  GD_CHECK_CLOSE(o.x0[1], b->o[im].x0[1], 0.0, 1e-8);
  GD_CHECK_CLOSE(o.max_abs_multiplier, b->o[im].max_abs_multiplier, 1e-7, 0.0);
  GD_CHECK(!o.stable);
  /* the same branch by 2-segment shooting: the same folds, to the locator's accuracy */
  co.orbit.segments = 2;
  b->n = 0;
  GD_CHECK_STATUS(gd_orbit_continue(&ops, &s, &start, &co, record, b, &res, &err), GD_OK);
  GD_CHECK_EQ_INT(res.folds, 2);
  for (int i = 0, k = 0; i < b->n; i++)
    if (b->label[i] == GD_LABEL_FOLD && k < 2) {
      printf("duffing, 2 segments: fold at Omega %.9f (1 segment %.9f)\n", b->o[i].lambda, Wf[k]);
      GD_CHECK_CLOSE(b->o[i].lambda, Wf[k], 0.0, 1e-7);
      k++;
    }
  /* the same oscillator with its state in micro-units (x 1e-6): with the states' scales the
     residual and the arclength are those of the unit system, and so are the folds */
  s.p[3] = 1e-6;
  const double sc[3] = {1e-6, 1e-6, 1.0};
  double xs0[2] = {start.x0[0] * 1e-6, start.x0[1] * 1e-6};
  gd_orbit_opts so = {.scale = sc};
  GD_CHECK_STATUS(gd_orbit_shoot(&ops, &s, W0, xs0, NULL, &so, &start, &err), GD_OK);
  co.orbit = so;
  b->n = 0;
  GD_CHECK_STATUS(gd_orbit_continue(&ops, &s, &start, &co, record, b, &res, &err), GD_OK);
  GD_CHECK_EQ_INT(res.folds, 2);
  for (int i = 0, k = 0; i < b->n; i++)
    if (b->label[i] == GD_LABEL_FOLD && k < 2) {
      printf("duffing in micro-units, scaled: fold at Omega %.9f (unit system %.9f)\n",
             b->o[i].lambda, Wf[k]);
      GD_CHECK_CLOSE(b->o[i].lambda, Wf[k], 0.0, 1e-7);
      k++;
    }
  const double bad_scale[3] = {1e-6, 0.0, 1.0};
  so.scale = bad_scale;
  GD_CHECK_STATUS(gd_orbit_shoot(&ops, &s, W0, xs0, NULL, &so, &start, &err), GD_ERANGE);
  GD_CHECK(strstr(err.msg, "scale[1]") != NULL);
}

/* ------------------------------------------------------------------ clearance oscillator */

/* x'' + 2 zeta x' + f(x) = Fm + Fa lambda^2 cos(lambda t), f the three-branch clearance
   function with unit half-clearance; modes: 0 x > 1, 1 x > -1. p = zeta, Fm, Fa */
static void clr_rhs(const tsys *s, double t, const double *x, const double *xe, double lam,
                    const int *mode, double *f, double *A) {
  const double z = s->p[0], Fm = s->p[1], Fa = s->p[2];
  double fx = 0.0, kx = 0.0;
  if (mode[0]) {
    fx = x[0] - 1.0, kx = 1.0;
  } else if (!mode[1]) {
    fx = x[0] + 1.0, kx = 1.0;
  }
  f[0] = x[1];
  f[1] = Fm + Fa * lam * lam * cos(lam * t) - 2.0 * z * x[1] - fx;
  if (A) {
    A[0] = 0.0, A[1] = 1.0;
    A[2] = -kx, A[3] = -2.0 * z;
  }
}

typedef struct min_acc {
  double t_prev, x_prev, v_prev, min;
  int first;
} min_acc;

/* the least x over the orbit: the sampled values, and inside a step where x' changes sign
   the minimum of the cubic Hermite interpolant (error O(h^4)) */
static void min_sample(void *u, double t, const double *x, const double *dx) {
  min_acc *m = u;
  if (x[0] < m->min) m->min = x[0];
  if (!m->first && m->v_prev < 0.0 && x[1] >= 0.0) {
    double h = t - m->t_prev, g0 = m->x_prev, g1 = x[0], d0 = h * m->v_prev, d1 = h * x[1];
    double a = 3.0 * (g1 - g0) - 2.0 * d0 - d1, b = 2.0 * (g0 - g1) + d0 + d1;
    for (int it = 0; it < 2; it++) {
      double disc = a * a - 3.0 * b * d0;
      if (disc < 0.0 || fabs(b) < 1e-300) break;
      double r = (-a + (it ? -1.0 : 1.0) * sqrt(disc)) / (3.0 * b);
      if (r > 0.0 && r < 1.0) {
        double p = g0 + r * (d0 + r * (a + r * b));
        if (p < m->min) m->min = p;
      }
    }
  }
  (void)dx;
  m->first = 0;
  m->t_prev = t, m->x_prev = x[0], m->v_prev = x[1];
}

static int clr_grazing(void *ctx, const gd_orbit *o, double *value, gd_error *err) {
  const tsys *s = ctx;
  (void)err;
  min_acc m = {.t_prev = 0.0, .x_prev = o->x0[0], .v_prev = o->x0[1], .min = o->x0[0]};
  double z[MAXN * (MAXN + 5)];
  memcpy(z, o->x0, 2 * sizeof(double));
  integrate(s, o->lambda, NULL, 0.0, o->period, z, 0, min_sample, &m);
  *value = m.min - 1.0;
  return 0;
}

static void test_clearance(void) {
  tsys s = {.n = 2, .steps = 1000, .nsw = 2, .sw_comp = {0, 0}, .sw_at = {1.0, -1.0},
            .rhs = clr_rhs, .omega = omega_lambda};
  const double z = 0.05, Fm = 0.1, Fa = 0.02;
  s.p[0] = z, s.p[1] = Fm, s.p[2] = Fa;
  gd_periodic_ops ops = ops_of(&s);
  /* the grazing frequency of the linear response: X(Omega) = Fm */
  double lo = 0.5, hi = 1.0;
  for (int it = 0; it < 200; it++) {
    double W = 0.5 * (lo + hi);
    double X = Fa * W * W / hypot(1.0 - W * W, 2.0 * z * W);
    if (X < Fm) lo = W; else hi = W;
  }
  double Wg = 0.5 * (lo + hi);
  double W0 = 0.5;
  double complex H0 = Fa * W0 * W0 / (1.0 - W0 * W0 + 2.0 * CI_ * z * W0);
  double x0[2] = {1.0 + Fm + creal(H0), -W0 * cimag(H0)};
  gd_orbit start;
  gd_error err = {0};
  GD_CHECK_STATUS(gd_orbit_shoot(&ops, &s, W0, x0, NULL, NULL, &start, &err), GD_OK);
  gd_continue_opts co = {.from = W0, .to = 1.5, .step = 0.02, .step_max = 0.05, .max_points = 400,
                         .grazing = clr_grazing};
  gd_continue_result res;
  branch *b = &g_branch;
  b->n = 0;
  GD_CHECK_STATUS(gd_orbit_continue(&ops, &s, &start, &co, record, b, &res, &err), GD_OK);
  if (err.code) printf("clearance: %s\n", err.msg);
  printf("clearance: %d points, %d folds, %d PD, %d NS, %d grazings; %s\n", res.points, res.folds,
         res.period_doublings, res.neimark_sacker, res.grazings, res.reason);
  GD_CHECK(res.grazings >= 1);
  /* below the first grazing the orbit is the linear one (RK4 at 1000 steps a period: 1e-10) */
  int ig = -1, linear_checked = 0;
  double worst = 0.0;
  for (int i = 0; i < b->n; i++) {
    if (b->label[i] == GD_LABEL_GRAZING) {
      ig = i;
      break;
    }
    double W = b->o[i].lambda;
    double complex H = Fa * W * W / (1.0 - W * W + 2.0 * CI_ * z * W);
    worst = fmax(worst, fabs(b->o[i].x0[0] - (1.0 + Fm + creal(H))));
    worst = fmax(worst, fabs(b->o[i].x0[1] + W * cimag(H)));
    GD_CHECK(b->o[i].stable);
    linear_checked++;
  }
  GD_CHECK(linear_checked > 5);
  GD_CHECK(worst < 1e-8);
  GD_CHECK(ig > 0);
  if (ig > 0) {
    /* the located grazing point: Newton's tolerance and the locator's 1e-6 of the step */
    printf("clearance: grazing at Omega %.9f (closed form X = Fm at %.9f), linear orbits to %.2g\n",
           b->o[ig].lambda, Wg, worst);
    GD_CHECK_CLOSE(b->o[ig].lambda, Wg, 0.0, 1e-6);
    double g;
    clr_grazing(&s, &b->o[ig], &g, &err);
    GD_CHECK(fabs(g) < 1e-7);
    /* past it the orbit loses contact */
    GD_CHECK(ig + 1 < b->n);
    if (ig + 1 < b->n) {
      clr_grazing(&s, &b->o[ig + 1], &g, &err);
      GD_CHECK(g < 0.0);
    }
  }
  check_labels(b, 1e-4, "clearance");
}

/* ------------------------------------------------------------------ 2-DOF chain */

/* q'' + D q' + K q + 100 max(q1 - 1, 0) e1 = 0.1 cos(lambda t) e2, K = [1 -1; -1 2],
   D = 0.03 K; mode 0: q1 > 1 */
static void chain_rhs(const tsys *s, double t, const double *x, const double *xe, double lam,
                      const int *mode, double *f, double *A) {
  const double K[4] = {1.0, -1.0, -1.0, 2.0}, d = 0.03, kn = 100.0;
  double knl = mode[0] ? kn : 0.0;
  const double *q = x, *v = x + 2;
  f[0] = v[0], f[1] = v[1];
  f[2] = -(K[0] * q[0] + K[1] * q[1]) - d * (K[0] * v[0] + K[1] * v[1]) - knl * (q[0] - 1.0);
  f[3] = -(K[2] * q[0] + K[3] * q[1]) - d * (K[2] * v[0] + K[3] * v[1]) + 0.1 * cos(lam * t);
  if (A) {
    memset(A, 0, 16 * sizeof(double));
    A[0 * 4 + 2] = 1.0, A[1 * 4 + 3] = 1.0;
    A[2 * 4 + 0] = -K[0] - knl, A[2 * 4 + 1] = -K[1], A[2 * 4 + 2] = -d * K[0], A[2 * 4 + 3] = -d * K[1];
    A[3 * 4 + 0] = -K[2], A[3 * 4 + 1] = -K[3], A[3 * 4 + 2] = -d * K[2], A[3 * 4 + 3] = -d * K[3];
  }
}

/* the doubled branch from a period-doubling point of b: orbits of two forcing periods
   (gd_orbit_opts.periods = 2) shot at lambda_pd +- 1e-3 from the period-1 orbit there moved
   along each state component in turn; one of them is a true period-2 orbit (its state after
   one forcing period is not its start), and at least one is found */
static void pd_switch(const gd_periodic_ops *ops, void *ctx, const branch *b) {
  const gd_orbit *pd = NULL;
  for (int i = 0; i < b->n && !pd; i++)
    if (b->label[i] == GD_LABEL_PERIOD_DOUBLING) pd = &b->o[i];
  GD_CHECK(pd != NULL);
  if (!pd) return;
  gd_orbit_opts oo = {.periods = 2};
  int found = 0;
  double sep = 0.0, lam_found = 0.0, mu_found = 0.0;
  for (int side = -1; side <= 1 && !found; side += 2)
    for (int k = 0; k < pd->n && !found; k++)
      for (int sg = -1; sg <= 1 && !found; sg += 2) {
        const double lam = pd->lambda + side * 1e-3;
        double x[GD_ORBIT_MAX_DIM];
        memcpy(x, pd->x0, sizeof(double) * (size_t)pd->n);
        x[k] += sg * 0.05;
        gd_orbit o;
        gd_error err = {0};
        if (gd_orbit_shoot(ops, ctx, lam, x, NULL, &oo, &o, &err) != GD_OK) continue;
        double T, x1[GD_ORBIT_MAX_DIM], d = 0.0;
        if (ops->period(ctx, lam, &T, &err) != GD_OK ||
            ops->flow(ctx, lam, NULL, 0.0, T, o.x0, x1, NULL, &err) != GD_OK)
          continue;
        for (int i = 0; i < pd->n; i++) d = fmax(d, fabs(x1[i] - o.x0[i]));
        if (d > 1e-3) found = 1, sep = d, lam_found = lam, mu_found = o.max_abs_multiplier;
      }
  printf("chain: period doubling at %.8f: a period-2 orbit at %.8f, x(T) - x(0) %.3e, max |mu| "
         "%.4f\n", pd->lambda, lam_found, sep, mu_found);
  GD_CHECK(found);
}

static void test_chain(void) {
  tsys s = {.n = 4, .steps = 2000, .nsw = 1, .sw_comp = {0}, .sw_at = {1.0}, .rhs = chain_rhs,
            .omega = omega_lambda};
  gd_periodic_ops ops = ops_of(&s);
  double W0 = 0.3;
  /* the linear response as the guess */
  double x0[4] = {0.0, 0.0, 0.0, 0.0};
  gd_orbit start;
  gd_error err = {0};
  GD_CHECK_STATUS(gd_orbit_shoot(&ops, &s, W0, x0, NULL, NULL, &start, &err), GD_OK);
  gd_continue_opts co = {.from = W0, .to = 1.2, .step = 0.01, .step_max = 0.05, .max_points = 2000};
  gd_continue_result res;
  branch *b = &g_branch;
  b->n = 0;
  int rc = gd_orbit_continue(&ops, &s, &start, &co, record, b, &res, &err);
  GD_CHECK_STATUS(rc, GD_OK);
  if (rc) printf("chain: %s\n", err.msg);
  printf("chain: %d points, %d folds, %d PD, %d NS; %s\n", res.points, res.folds,
         res.period_doublings, res.neimark_sacker, res.reason);
  /* the resonance's impacting branch turns twice, and loses stability through a period
     doubling and a Neimark-Sacker point (computed here, not taken from a reference) */
  GD_CHECK(res.folds >= 2);
  GD_CHECK(res.period_doublings >= 1);
  GD_CHECK(res.neimark_sacker >= 1);
  GD_CHECK_EQ_INT(res.status, GD_OK);
  check_labels(b, 1e-4, "chain");
  pd_switch(&ops, &s, b);
  /* 3-segment shooting (segment ends inside contact phases) finds the same labelled points */
  double lab1[64];
  int kind1[64], n1 = 0;
  for (int i = 0; i < b->n && n1 < 64; i++)
    if (b->label[i]) lab1[n1] = b->o[i].lambda, kind1[n1++] = b->label[i];
  co.orbit.segments = 3;
  b->n = 0;
  GD_CHECK_STATUS(gd_orbit_continue(&ops, &s, &start, &co, record, b, &res, &err), GD_OK);
  int n3 = 0;
  for (int i = 0; i < b->n; i++)
    if (b->label[i]) {
      if (n3 < n1) {
        GD_CHECK_EQ_INT(b->label[i], kind1[n3]);
        GD_CHECK_CLOSE(b->o[i].lambda, lab1[n3], 0.0, 1e-6);
      }
      n3++;
    }
  GD_CHECK_EQ_INT(n3, n1);
  check_labels(b, 1e-4, "chain, 3 segments");
}

/* ------------------------------------------------------------------ a neutral rotation */

/* two inertias J1, J2 on a shaft (k, c) turning at the mean speed Wm, seen relative to the
   rigid rotation at Wm: x = (phi1, phi2, w1, w2); gear 1 driven by T0 + A cos(lambda t),
   gear 2 braked by the balancing torque xe[0] = Tb and a viscous load c0 (Wm + w2). The
   common angle is neutral (a multiplier at +1, phi1(0) held fixed); the periodic orbit
   exists only for the Tb that balances the mean torque, Tb = T0 - c0 Wm.
   p = J1, J2, k, c, c0, T0, A, Wm */
static void rot_rhs(const tsys *s, double t, const double *x, const double *xe, double lam,
                    const int *mode, double *f, double *A) {
  const double J1 = s->p[0], J2 = s->p[1], k = s->p[2], c = s->p[3], c0 = s->p[4], T0 = s->p[5],
               Af = s->p[6], Wm = s->p[7];
  double tq = k * (x[0] - x[1]) + c * (x[2] - x[3]);
  f[0] = x[2], f[1] = x[3];
  f[2] = (T0 + Af * cos(lam * t) - tq) / J1;
  f[3] = (tq - xe[0] - c0 * (Wm + x[3])) / J2;
  if (A) {
    const double r2[5] = {-k / J1, k / J1, -c / J1, c / J1, 0.0};
    const double r3[5] = {k / J2, -k / J2, c / J2, -(c + c0) / J2, -1.0 / J2};
    memset(A, 0, 20 * sizeof(double));
    A[0 * 5 + 2] = 1.0, A[1 * 5 + 3] = 1.0;
    memcpy(A + 10, r2, sizeof r2);
    memcpy(A + 15, r3, sizeof r3);
  }
}

static void check_rotor_orbit(const tsys *s, const gd_orbit *o, double Tb, double trA) {
  GD_CHECK(o->x0[0] == 0.3);
  GD_CHECK_CLOSE(o->xe[0], Tb, 0.0, 1e-9);
  GD_CHECK_EQ_INT(o->n_trivial, 1);
  GD_CHECK_EQ_INT(o->n_multipliers, 3);
  GD_CHECK_CLOSE(o->trivial[0].re, 1.0, 0.0, 1e-8);
  GD_CHECK_CLOSE(o->trivial[0].im, 0.0, 0.0, 1e-8);
  /* Liouville: the product of all multipliers is exp(tr A T) */
  double complex prod = CMPLX(o->trivial[0].re, o->trivial[0].im);
  for (int i = 0; i < o->n_multipliers; i++)
    prod *= CMPLX(o->multipliers[i].re, o->multipliers[i].im);
  GD_CHECK_CLOSE(creal(prod), exp(trA * o->period), 1e-8, 0.0);
  GD_CHECK(o->stable);
  (void)s;
}

static void test_rotor(void) {
  tsys s = {.n = 4, .ne = 1, .steps = 1000, .rhs = rot_rhs, .omega = omega_lambda};
  const double P[8] = {1.0, 2.0, 5.0, 0.2, 0.3, 1.0, 0.5, 2.0};
  memcpy(s.p, P, sizeof P);
  gd_periodic_ops ops = ops_of(&s);
  ops.fixed[0] = 0;
  ops.n_trivial = 1;
  double Tb = P[5] - P[4] * P[7], trA = -P[3] / P[0] - (P[3] + P[4]) / P[1];
  double x0[4] = {0.3, 0.0, 0.0, 0.0}, xe[1] = {0.0};
  for (int M = 1; M <= 2; M++) {
    gd_orbit_opts oo = {.segments = M};
    gd_orbit o;
    gd_error err = {0};
    GD_CHECK_STATUS(gd_orbit_shoot(&ops, &s, 1.2, x0, xe, &oo, &o, &err), GD_OK);
    check_rotor_orbit(&s, &o, Tb, trA);
    printf("rotor, %d segment(s): Tb %.12f (exact %.12f), trivial mu %.3g%+.3gi - 1, "
           "nontrivial |mu| %.6f %.6f %.6f\n", M, o.xe[0], Tb, o.trivial[0].re - 1.0,
           o.trivial[0].im, o.multipliers[0].abs, o.multipliers[1].abs, o.multipliers[2].abs);
  }
  /* along a branch in the forcing frequency the balance and the neutral multiplier hold */
  gd_orbit start;
  gd_error err = {0};
  GD_CHECK_STATUS(gd_orbit_shoot(&ops, &s, 1.0, x0, xe, NULL, &start, &err), GD_OK);
  gd_continue_opts co = {.from = 1.0, .to = 1.5, .step = 0.05, .step_max = 0.05};
  gd_continue_result res;
  branch *b = &g_branch;
  b->n = 0;
  GD_CHECK_STATUS(gd_orbit_continue(&ops, &s, &start, &co, record, b, &res, &err), GD_OK);
  GD_CHECK(res.points > 5);
  for (int i = 0; i < b->n; i++) check_rotor_orbit(&s, &b->o[i], Tb, trA);
  GD_CHECK_CLOSE(b->o[b->n - 1].lambda, 1.5, 0.0, 1e-12);
}

/* ------------------------------------------------------------------ ends and refusals */

static int stop_at_3(void *user, const gd_orbit *o, double arclength, int label) {
  int *count = user;
  (void)o, (void)arclength, (void)label;
  return ++*count == 3 ? 1 : 0;
}

static int interrupt_at_2(void *user, const gd_orbit *o, double arclength, int label) {
  int *count = user;
  (void)o, (void)arclength, (void)label;
  return ++*count == 2 ? GD_EINTERRUPT : 0;
}

static void test_ends(void) {
  tsys s = lin_sys();
  s.diverge_above = 1.5;
  gd_periodic_ops ops = ops_of(&s);
  double x0[2] = {0.0, 0.0};
  gd_orbit start;
  gd_error err = {0};
  GD_CHECK_STATUS(gd_orbit_shoot(&ops, &s, 1.0, x0, NULL, NULL, &start, &err), GD_OK);
  /* the flow fails above 1.5: the branch keeps its points and says where it stopped */
  gd_continue_opts co = {.from = 1.0, .to = 2.0, .step = 0.05};
  gd_continue_result res;
  branch *b = &g_branch;
  b->n = 0;
  GD_CHECK_STATUS(gd_orbit_continue(&ops, &s, &start, &co, record, b, &res, &err), GD_OK);
  printf("ends: %d points, status %s: %s\n", res.points, gd_status_name(res.status), res.reason);
  GD_CHECK_EQ_INT(res.status, GD_ENOCONV);
  GD_CHECK_EQ_INT(res.points, b->n);
  GD_CHECK(b->n >= 8);
  GD_CHECK(b->o[b->n - 1].lambda <= 1.5 && b->o[b->n - 1].lambda > 1.5 - 1e-3);
  GD_CHECK(strstr(res.reason, "cannot go on") != NULL);
  GD_CHECK(strstr(res.reason, "diverged") != NULL);
  /* max_points, in the falling direction */
  s.diverge_above = 0.0;
  gd_continue_opts down = {.from = 1.0, .to = 0.5, .step = 0.01, .max_points = 7};
  b->n = 0;
  GD_CHECK_STATUS(gd_orbit_continue(&ops, &s, &start, &down, record, b, &res, &err), GD_OK);
  GD_CHECK_EQ_INT(res.status, GD_OK);
  GD_CHECK_EQ_INT(b->n, 7);
  GD_CHECK(b->o[6].lambda < b->o[1].lambda && b->o[1].lambda < 1.0);
  GD_CHECK(strstr(res.reason, "max_points") != NULL);
  /* on_point stops the branch */
  int count = 0;
  GD_CHECK_STATUS(gd_orbit_continue(&ops, &s, &start, &co, stop_at_3, &count, &res, &err),
                  GD_ECALLBACK);
  GD_CHECK_EQ_INT(res.points, 3);
  GD_CHECK_EQ_INT(res.status, GD_ECALLBACK);
  count = 0;
  GD_CHECK_STATUS(gd_orbit_continue(&ops, &s, &start, &co, interrupt_at_2, &count, &res, &err),
                  GD_EINTERRUPT);
  GD_CHECK_EQ_INT(res.points, 2);
  /* refusals, each naming the field */
  struct {
    gd_periodic_ops ops;
    gd_orbit_opts oo;
    double lambda;
    int want;
    const char *name;
  } bad[] = {
      {{.n = 0, .period = t_period, .flow = t_flow}, {0}, 1.0, GD_ERANGE, "n:"},
      {{.n = GD_ORBIT_MAX_DIM + 1, .period = t_period, .flow = t_flow}, {0}, 1.0, GD_ERANGE, "n:"},
      {{.n = 2, .period = t_period}, {0}, 1.0, GD_EINVAL, "flow"},
      {{.n = 2, .flow = t_flow}, {0}, 1.0, GD_EINVAL, "period"},
      {{.n = 2, .n_extra = 5, .period = t_period, .flow = t_flow}, {0}, 1.0, GD_ERANGE, "n_extra"},
      {{.n = 2, .n_extra = 1, .fixed = {2}, .period = t_period, .flow = t_flow}, {0}, 1.0,
       GD_ERANGE, "fixed[0]"},
      {{.n = 2, .n_trivial = 3, .period = t_period, .flow = t_flow}, {0}, 1.0, GD_ERANGE,
       "n_trivial"},
      {{.n = 2, .period = t_period, .flow = t_flow}, {.periods = -1}, 1.0, GD_ERANGE, "periods"},
      {{.n = 2, .period = t_period, .flow = t_flow}, {.segments = -2}, 1.0, GD_ERANGE, "segments"},
      {{.n = 64, .period = t_period, .flow = t_flow}, {.segments = 33}, 1.0, GD_ERANGE,
       "segments x n"},
      {{.n = 2, .period = t_period, .flow = t_flow}, {.tol = -1.0}, 1.0, GD_ERANGE, "tol"},
      {{.n = 2, .period = t_period, .flow = t_flow}, {0}, -1.0, GD_ERANGE, "period: must be > 0"},
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    gd_error e = {0};
    gd_orbit o;
    double xe[1] = {0.0};
    GD_CHECK_STATUS(gd_orbit_shoot(&bad[i].ops, &s, bad[i].lambda, x0, xe, &bad[i].oo, &o, &e),
                    bad[i].want);
    GD_CHECK(strstr(e.msg, bad[i].name) != NULL);
    if (!strstr(e.msg, bad[i].name)) printf("refusal %zu: %s\n", i, e.msg);
  }
  gd_error e = {0};
  gd_continue_opts same = {.from = 1.0, .to = 1.0};
  GD_CHECK_STATUS(gd_orbit_continue(&ops, &s, &start, &same, NULL, NULL, &res, &e), GD_ERANGE);
  GD_CHECK(strstr(e.msg, "from, to") != NULL);
  gd_continue_opts neg = {.from = 1.0, .to = 2.0, .step = -0.1};
  GD_CHECK_STATUS(gd_orbit_continue(&ops, &s, &start, &neg, NULL, NULL, &res, &e), GD_ERANGE);
  GD_CHECK(strstr(e.msg, "step") != NULL);
  GD_CHECK_STATUS(gd_orbit_continue(&ops, &s, NULL, &co, NULL, NULL, &res, &e), GD_EINVAL);
  GD_CHECK(!strcmp(gd_branch_label_name(GD_LABEL_NEIMARK_SACKER), "neimark_sacker"));
  GD_CHECK(!strcmp(gd_branch_label_name(GD_LABEL_NONE), ""));
}

int main(void) {
  test_linear();
  test_tangent();
  test_duffing();
  test_clearance();
  test_chain();
  test_rotor();
  test_ends();
  return gd_test_summary();
}
