/* SPDX-License-Identifier: GPL-3.0-or-later */
/* test_lyapunov.c: the fitted Benettin estimate: closed forms, calibration, oscillators, Lorenz and the gear modes */
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gd_internal.h"
#include "gd_test.h"

enum { MAXDIM = 4 };

/* two trajectories of one ODE, each with its own rk8pd driver at tight tolerances (1e-11),
   so that integration error (~1e-11 per unit time) is far below the separation d0 */
typedef struct ode_pair {
  gsl_odeiv2_system sys;
  gsl_odeiv2_driver *drv[2];
  double y[2][MAXDIM];
  double t[2];
  int neutral; /* index of a neutral coordinate to project out, -1 none */
} ode_pair;

static int pair_advance(void *ctx, int which, double t, gd_error *err) {
  ode_pair *p = ctx;
  int rc = gsl_odeiv2_driver_apply(p->drv[which], &p->t[which], t, p->y[which]);
  if (rc != GSL_SUCCESS) GD_FAIL(err, GD_ECALLBACK, "rk8pd failed: %s", gsl_strerror(rc));
  return GD_OK;
}

static void pair_get(void *ctx, int which, double *x) {
  ode_pair *p = ctx;
  memcpy(x, p->y[which], p->sys.dimension * sizeof(double));
}

static int pair_set(void *ctx, int which, double t, const double *x, gd_error *err) {
  (void)err;
  ode_pair *p = ctx;
  memcpy(p->y[which], x, p->sys.dimension * sizeof(double));
  p->t[which] = t;
  gsl_odeiv2_driver_reset(p->drv[which]);
  return GD_OK;
}

static void pair_project(void *ctx, double *dx) {
  ode_pair *p = ctx;
  if (p->neutral >= 0) dx[p->neutral] = 0;
}

static void pair_init(ode_pair *p, gsl_odeiv2_system sys, const double *y0, double t0) {
  memset(p, 0, sizeof *p);
  p->sys = sys;
  p->neutral = -1;
  for (int w = 0; w < 2; w++) {
    p->drv[w] = gsl_odeiv2_driver_alloc_y_new(&p->sys, gsl_odeiv2_step_rk8pd, 1e-3, 1e-11, 1e-11);
    memcpy(p->y[w], y0, sys.dimension * sizeof(double));
    p->t[w] = t0;
  }
}

static void pair_free(ode_pair *p) {
  gsl_odeiv2_driver_free(p->drv[0]);
  gsl_odeiv2_driver_free(p->drv[1]);
}

static int run(ode_pair *p, double transient, double interval, size_t intervals, double d0,
               gd_lyap_result *res) {
  gd_error err = {0};
  /* reach the attractor with the reference alone */
  if (transient > 0 && pair_advance(p, 0, p->t[0] + transient, &err) != GD_OK) return -1;
  p->t[1] = p->t[0];
  gd_lyap_ops ops = {p->sys.dimension, pair_advance, pair_get, pair_set,
                     p->neutral >= 0 ? pair_project : NULL, NULL};
  gd_lyap_opts o = {.t0 = p->t[0], .interval = interval, .intervals = intervals,
                    .separation = d0, .seed = 42, .tail_fraction = 0.5};
  int rc = gd_lyapunov_benettin(&ops, p, &o, NULL, res, &err);
  if (rc != GD_OK) fprintf(stderr, "benettin: %s\n", err.msg);
  return rc;
}

/* linear oscillator x'' + 2 zeta w x' + w^2 x = F cos(W t) (F = 0: free) */
typedef struct lin_par { double zeta, w, F, W; } lin_par;
static int linear_rhs(double t, const double y[], double f[], void *params) {
  const lin_par *a = params;
  f[0] = y[1];
  f[1] = -2 * a->zeta * a->w * y[1] - a->w * a->w * y[0] + a->F * cos(a->W * t);
  if (a->F == 0 && a->W > 0) f[2] = a->W; /* a neutral phase variable */
  return GSL_SUCCESS;
}

/* the largest exponent of a linear oscillator is -zeta w, forced or not (the forcing drops
   out of the difference). S(t) = ln of the Euclidean norm of the difference, which
   oscillates within a factor ~w = 2 about exp(-zeta w t): a residual R of range ln 2 about
   the trend. The fitted slope errs by sum_k c_k R_k with c_k the least-squares weights,
   at most (ln 2 / 2) sum |c_k| = (ln 2 / 2) 3 / L over the fitted L = 500: 2.1e-3, 2.1 %
   of 0.1 in the worst case; 3 % is that bound with margin. The constant offset of the
   start-up direction does not enter the slope */
static void check_linear(void) {
  lin_par a = {0.05, 2.0, 0.0, 0.0};
  double y0[3] = {1.0, 0.0, 0.0};
  ode_pair p;
  gd_lyap_result r;
  pair_init(&p, (gsl_odeiv2_system){linear_rhs, NULL, 2, &a}, y0, 0);
  GD_CHECK_STATUS(run(&p, 0, 1.0, 1000, 1e-6, &r), GD_OK);
  printf("damped linear: lambda = %.5f +- %.5f (block se %.5f), exact %.5f\n", r.largest,
         r.uncertainty, r.block_stderr, -a.zeta * a.w);
  GD_CHECK_CLOSE(r.largest, -a.zeta * a.w, 0.03, 0);
  GD_CHECK_CLOSE(r.window, 1000.0, 1e-12, 0);
  pair_free(&p);

  lin_par b = {0.05, 2.0, 3.0, 1.3};
  pair_init(&p, (gsl_odeiv2_system){linear_rhs, NULL, 2, &b}, y0, 0);
  GD_CHECK_STATUS(run(&p, 50, 1.0, 1000, 1e-6, &r), GD_OK);
  printf("forced linear: lambda = %.5f +- %.5f, exact %.5f\n", r.largest, r.uncertainty,
         -b.zeta * b.w);
  GD_CHECK_CLOSE(r.largest, -b.zeta * b.w, 0.03, 0);
  pair_free(&p);

  /* a neutral phase coordinate dominates the unprojected estimate (exponent 0); projecting
     it out recovers the transverse -zeta w */
  lin_par c = {0.05, 2.0, 0.0, 1.0};
  pair_init(&p, (gsl_odeiv2_system){linear_rhs, NULL, 3, &c}, y0, 0);
  GD_CHECK_STATUS(run(&p, 0, 1.0, 1000, 1e-6, &r), GD_OK);
  printf("with a neutral direction, unprojected: lambda = %.5f\n", r.largest);
  GD_CHECK(fabs(r.largest) < 0.01);
  pair_free(&p);
  pair_init(&p, (gsl_odeiv2_system){linear_rhs, NULL, 3, &c}, y0, 0);
  p.neutral = 2;
  GD_CHECK_STATUS(run(&p, 0, 1.0, 1000, 1e-6, &r), GD_OK);
  printf("with a neutral direction, projected: lambda = %.5f\n", r.largest);
  GD_CHECK_CLOSE(r.largest, -c.zeta * c.w, 0.03, 0);
  pair_free(&p);
}

/* x'' + delta x' + alpha x + beta x^3 = gamma cos(omega t) */
typedef struct duf_par { double delta, alpha, beta, gamma, omega; } duf_par;
static int duffing_rhs(double t, const double y[], double f[], void *params) {
  const duf_par *a = params;
  f[0] = y[1];
  f[1] = -a->delta * y[1] - a->alpha * y[0] - a->beta * y[0] * y[0] * y[0] +
         a->gamma * cos(a->omega * t);
  return GSL_SUCCESS;
}

/* Chaotic forced oscillators. The two-well case (0.3, -1, 1, 0.5, 1.2) has no tabulated
   exponent we can cite, so only its sign is asserted (> 0.05, well above the |u| of its
   window). The Ueda oscillator x'' + 0.05 x' + x^3 = 7.5 cos t is tabulated by Sprott,
   Chaos and Time-Series Analysis (OUP 2003), as about 0.10 (0.0999 in a reproduction of his
   table, 0.103 in others); we accept 0.10 +- (0.005 for the spread of those values + 3 times
   the run's own uncertainty, the standard error of the fitted slope from 8 block slopes). */
static void check_duffing(void) {
  duf_par a = {0.3, -1.0, 1.0, 0.5, 1.2};
  double y0[2] = {1.0, 0.0};
  ode_pair p;
  gd_lyap_result r;
  double T = 2 * M_PI / a.omega;
  pair_init(&p, (gsl_odeiv2_system){duffing_rhs, NULL, 2, &a}, y0, 0);
  GD_CHECK_STATUS(run(&p, 100 * T, T, 3000, 1e-8, &r), GD_OK);
  printf("two-well Duffing: lambda = %.4f +- %.4f (block se %.4f) over %.0f\n", r.largest,
         r.uncertainty, r.block_stderr, r.window);
  GD_CHECK(r.largest > 0.05);
  GD_CHECK(r.largest - r.uncertainty > 0);
  pair_free(&p);

  duf_par u = {0.05, 0.0, 1.0, 7.5, 1.0};
  T = 2 * M_PI;
  pair_init(&p, (gsl_odeiv2_system){duffing_rhs, NULL, 2, &u}, y0, 0);
  GD_CHECK_STATUS(run(&p, 100 * T, T, 3000, 1e-8, &r), GD_OK);
  printf("Ueda: lambda = %.4f +- %.4f (block se %.4f), Sprott ~0.10\n", r.largest,
         r.uncertainty, r.block_stderr);
  GD_CHECK_CLOSE(r.largest, 0.10, 0, 0.005 + 3 * r.uncertainty);
  GD_CHECK(r.uncertainty < 0.01);
  pair_free(&p);
}

static int lorenz_rhs(double t, const double y[], double f[], void *params) {
  (void)t;
  (void)params;
  f[0] = 10.0 * (y[1] - y[0]);
  f[1] = y[0] * (28.0 - y[2]) - y[1];
  f[2] = y[0] * y[1] - 8.0 / 3.0 * y[2];
  return GSL_SUCCESS;
}

/* Lorenz (10, 28, 8/3): 0.9056 (Sprott 2003; Viswanath 1998 gives 0.905630...). The
   fitted slope over the last half (L = 1500) fluctuates like a drift estimate of a random
   walk; the run measures that spread itself (u, from block slopes, ~0.005). The brief's
   +- 0.02 band is then about 4 u, and u itself must be below 0.01 for the band to mean
   something (2 u) */
static void check_lorenz(void) {
  double y0[3] = {1.0, 1.0, 20.0};
  ode_pair p;
  gd_lyap_result r;
  pair_init(&p, (gsl_odeiv2_system){lorenz_rhs, NULL, 3, NULL}, y0, 0);
  GD_CHECK_STATUS(run(&p, 50, 0.5, 6000, 1e-8, &r), GD_OK);
  printf("Lorenz: lambda = %.4f +- %.4f (block se %.4f), literature 0.9056\n", r.largest,
         r.uncertainty, r.block_stderr);
  GD_CHECK_CLOSE(r.largest, 0.906, 0, 0.02);
  GD_CHECK(r.uncertainty < 0.01);
  pair_free(&p);
}

static void check_errors(void) {
  gd_lyap_ops ops = {0};
  gd_lyap_opts o = {0};
  gd_lyap_result r;
  gd_error err = {0};
  GD_CHECK_STATUS(gd_lyapunov_benettin(&ops, NULL, &o, NULL, &r, &err), GD_EINVAL);
  lin_par a = {0.05, 2.0, 0.0, 0.0};
  double y0[2] = {1.0, 0.0};
  ode_pair p;
  pair_init(&p, (gsl_odeiv2_system){linear_rhs, NULL, 2, &a}, y0, 0);
  gd_lyap_ops ok = {2, pair_advance, pair_get, pair_set, NULL, NULL};
  o.interval = 1;
  o.intervals = 2; /* too few */
  o.separation = 1e-6;
  GD_CHECK_STATUS(gd_lyapunov_benettin(&ok, &p, &o, NULL, &r, &err), GD_EINVAL);
  o.intervals = 10;
  o.separation = -1;
  GD_CHECK_STATUS(gd_lyapunov_benettin(&ok, &p, &o, NULL, &r, &err), GD_EINVAL);
  /* the running estimate ends at running_final, S(T)/T */
  double running[10];
  o.separation = 1e-6;
  GD_CHECK_STATUS(gd_lyapunov_benettin(&ok, &p, &o, running, &r, &err), GD_OK);
  GD_CHECK(running[9] == r.running_final);
  pair_free(&p);
}

/* the gear exponent's running estimate, decimated: a 0.1 s window renormalised every 10
   steps (1e-4 s) holds 1000 intervals, of which 500 are kept, evenly spread by index (every
   second one: times 2e-4 s apart) and ending at running_final. Without the running
   buffer the same re-run gives the same bits (the buffer only observes) */
static void check_gear_running(void) {
  gd_case c;
  gd_case_default(&c);
  gd_error err = {0};
  GD_CHECK_STATUS(gd_case_set(&c, "solver.duration=0.15", &err), GD_OK);
  GD_CHECK_STATUS(gd_case_set(&c, "output.steady_state_from=0.05", &err), GD_OK);
  GD_CHECK_STATUS(gd_case_set(&c, "analysis.lyapunov_interval=1e-4", &err), GD_OK);
  gd_lyap_running *run = malloc(sizeof *run);
  gd_lyap_result r, r2;
  GD_CHECK_STATUS(gd_lyapunov_gear_running(&c, 0, 2.0, run, &r, &err), GD_OK);
  GD_CHECK_EQ_INT(r.intervals, 1000);
  GD_CHECK_EQ_INT(run->n, GD_LYAP_RUNNING_MAX);
  if (run->n == GD_LYAP_RUNNING_MAX) {
    GD_CHECK(run->estimate[run->n - 1] == r.running_final);
    double t0 = 0.05;
    /* t_k = t0 + (2j + 2) interval, to the round-off of the sums (1e-12 s) */
    int ok = 1;
    for (size_t j = 0; j < run->n; j++)
      ok &= fabs(run->t[j] - (t0 + (double)(2 * j + 2) * 1e-4)) < 1e-12;
    GD_CHECK(ok);
  }
  GD_CHECK_STATUS(gd_lyapunov_gear(&c, 0, 2.0, &r2, &err), GD_OK);
  GD_CHECK(r2.largest == r.largest && r2.uncertainty == r.uncertainty &&
           r2.running_final == r.running_final);
  free(run);
}

/* ---- closed form: two real exponents, exact advance. x' = diag(l1, l2) x has
   S(t) = ln |Phi(t) u0| = ln sqrt(a^2 e^{2 l1 t} + b^2 e^{2 l2 t}) for the initial unit
   direction u0 = (a, b). Once the l2 part has died (l1 - l2 = 4, e^{-8 t} < 1e-17 on the
   fitted tail t >= 5), S = l1 t + ln|a| up to round-off: the fitted slope is l1 and the
   intercept ln|a| to ~1e-12, while the running value S(T)/T keeps ln|a| / T */
typedef struct diag_sys {
  double l[2];
  double x[2][2];
  double t[2];
  double first[2]; /* the copy's state at its first set (t0) */
  int sets;
} diag_sys;

static int diag_advance(void *ctx, int which, double t, gd_error *err) {
  (void)err;
  diag_sys *d = ctx;
  for (int i = 0; i < 2; i++) d->x[which][i] *= exp(d->l[i] * (t - d->t[which]));
  d->t[which] = t;
  return GD_OK;
}
static void diag_get(void *ctx, int which, double *x) {
  diag_sys *d = ctx;
  memcpy(x, d->x[which], sizeof d->x[which]);
}
static int diag_set(void *ctx, int which, double t, const double *x, gd_error *err) {
  (void)err;
  diag_sys *d = ctx;
  memcpy(d->x[which], x, sizeof d->x[which]);
  d->t[which] = t;
  if (which == 1 && d->sets++ == 0) memcpy(d->first, x, sizeof d->first);
  return GD_OK;
}

static void check_alignment_offset(void) {
  diag_sys d = {.l = {-1.0, -5.0}};
  gd_lyap_ops ops = {2, diag_advance, diag_get, diag_set, NULL, NULL};
  gd_lyap_opts o = {.t0 = 0, .interval = 0.01, .intervals = 1000, .separation = 1e-6,
                    .seed = 7, .tail_fraction = 0.5};
  gd_lyap_result r;
  gd_error err = {0};
  GD_CHECK_STATUS(gd_lyapunov_benettin(&ops, &d, &o, NULL, &r, &err), GD_OK);
  double a = fabs(d.first[0]) / hypot(d.first[0], d.first[1]); /* projection on the l1 axis */
  printf("two exponents (-1, -5): fit %.12f, offset %.6f (ln a = %.6f), running %.6f "
         "(-1 + ln a / T = %.6f)\n", r.largest, r.fit_offset, log(a), r.running_final,
         -1.0 + log(a) / r.window);
  GD_CHECK_CLOSE(r.largest, -1.0, 0, 1e-9);
  GD_CHECK_CLOSE(r.fit_offset, log(a), 0, 1e-9);
  GD_CHECK_CLOSE(r.running_final, -1.0 + log(a) / r.window, 0, 1e-9);
  GD_CHECK_CLOSE(r.fit_from, 5.0, 1e-12, 0);
  /* the slope has no residual at all: the block slopes agree to round-off */
  GD_CHECK(r.fit_blocks == 8 && r.uncertainty < 1e-9);
}

/* ---- calibration of the uncertainty: a copy whose separation grows by
   exp(l tau + s xi_k) per interval, xi_k iid N(0, 1), is the random walk with drift that the
   log growth of a chaotic system is on long scales. Over M = 400 seeds the reported u must
   match the actual spread of the fitted slopes: mean(u) / sd(fit) has sampling error
   ~ sqrt(1/(2M) + 1/(2 * 7 M)) = 3.8 % and a c4(8) = 0.965 bias (sd from 8 blocks), so
   [0.85, 1.10] is about 3 sigma either side; the mean of the fits must be l within
   3 sd / sqrt(M) */
typedef struct walk_sys {
  double x[2];
  double t[2];
  double drift, sigma;
  gsl_rng *rng;
} walk_sys;

static int walk_advance(void *ctx, int which, double t, gd_error *err) {
  (void)err;
  walk_sys *w = ctx;
  if (which == 1)
    w->x[1] *= exp(w->drift * (t - w->t[1]) + w->sigma * gsl_ran_ugaussian(w->rng));
  w->t[which] = t;
  return GD_OK;
}
static void walk_get(void *ctx, int which, double *x) {
  walk_sys *w = ctx;
  x[0] = w->x[which];
}
static int walk_set(void *ctx, int which, double t, const double *x, gd_error *err) {
  (void)err;
  walk_sys *w = ctx;
  w->x[which] = x[0];
  w->t[which] = t;
  return GD_OK;
}

static void check_uncertainty_calibration(void) {
  enum { M = 400 };
  walk_sys w = {.drift = 0.3, .sigma = 0.2, .rng = gsl_rng_alloc(gsl_rng_mt19937)};
  gsl_rng_set(w.rng, 12345);
  gd_lyap_ops ops = {1, walk_advance, walk_get, walk_set, NULL, NULL};
  double sum = 0, sum2 = 0, usum = 0, run2 = 0;
  int ok = 1;
  for (int m = 0; m < M; m++) {
    w.x[0] = w.x[1] = 0;
    w.t[0] = w.t[1] = 0;
    gd_lyap_opts o = {.t0 = 0, .interval = 0.1, .intervals = 800, .separation = 1e-6,
                      .seed = (unsigned long)m + 1, .tail_fraction = 0.5};
    gd_lyap_result r;
    gd_error err = {0};
    ok &= gd_lyapunov_benettin(&ops, &w, &o, NULL, &r, &err) == GD_OK;
    sum += r.largest;
    sum2 += r.largest * r.largest;
    usum += r.uncertainty;
    run2 += (r.running_final - w.drift) * (r.running_final - w.drift);
  }
  gsl_rng_free(w.rng);
  double mean = sum / M, sd = sqrt((sum2 - M * mean * mean) / (M - 1)), ubar = usum / M;
  printf("random walk (drift 0.3): mean fit %.5f, sd %.5f, mean u %.5f (ratio %.3f); "
         "rms error of the running value %.5f\n", mean, sd, ubar, ubar / sd, sqrt(run2 / M));
  GD_CHECK(ok);
  GD_CHECK_CLOSE(mean, w.drift, 0, 3 * sd / sqrt((double)M));
  GD_CHECK(ubar / sd > 0.85 && ubar / sd < 1.10);
}

/* ---- the gear: exponents against the damped eigenvalues of gd_model_modes. A linear
   time-invariant case: no backlash, constant k_m, no torque ripple (T1 constant), T2(0) in
   equilibrium and a speed limit (1.5) that is never reached, so T2 stays constant. Then the
   difference of the two sims obeys the linearised system and its exponent transverse to
   the free rotation is max Re over the non-rigid damped eigenvalues. Gear 1's bearings get
   c_x = c_y = 2000 N s/m: with the paper's 500 the two least-damped modes (-2.62 and -2.84)
   are only 0.21 1/s apart and the initial direction aligns in ~5 s (reported below); here
   the gap is 6 1/s, so on the fitted tail (t >= 5 s) the second mode's share is
   e^{-2 * 6 * 5} and the fit sees one exponent. The interval is 1e-3 s (100 steps), not one
   drive period: the drive frequency (1065 rad/s) is the bearing modes' frequency, and
   sampling at their period turns their fast bounded wobble of S into a slow one that the
   fit cannot average out within seconds. Newmark's average acceleration adds no numerical
   damping; its error in a decay rate is O((omega dt)^2) = 1e-4 relative. What remains is the
   bounded oscillation of S (the metric weights speeds by 1/Omega_mesh^2, so a slow mode's
   norm swings with its phase), which the block-slope standard error u bounds
   conservatively: |fit - Re| <= 3 u, and u < 0.5 % of |Re| so that the check has teeth */
static int gear_case(gd_case *c, const char *model, int paper_supports, double window,
                     const char *interval) {
  gd_error err = {0};
  char buf[64];
  gd_case_default(c);
  int rc = gd_case_set(c, "pair.backlash=0", &err);
  snprintf(buf, sizeof buf, "mesh.model=%s", model);
  rc |= gd_case_set(c, buf, &err);
  rc |= gd_case_set(c, "drive.floating_torque=0", &err);
  rc |= gd_case_set(c, "load.speed_limit_ratio=1.5", &err);
  if (!paper_supports) {
    rc |= gd_case_set(c, "support1.c_x=2000", &err);
    rc |= gd_case_set(c, "support1.c_y=2000", &err);
  }
  rc |= gd_case_set(c, "output.steady_state_from=0.5", &err);
  snprintf(buf, sizeof buf, "solver.duration=%g", 0.5 + window);
  rc |= gd_case_set(c, buf, &err);
  snprintf(buf, sizeof buf, "analysis.lyapunov_interval=%s", interval);
  rc |= gd_case_set(c, buf, &err);
  if (rc != GD_OK) fprintf(stderr, "gear case: %s\n", err.msg);
  return rc;
}

/* max Re of the damped eigenvalues over the non-rigid modes (omega > 0) */
static double least_damped(const gd_case *c) {
  gd_error err = {0};
  gd_model *m = gd_model_create(c, &err);
  gd_mode md[GD_NDOF];
  double re = GD_NAN;
  if (m && gd_model_modes(m, md, &err) == GD_OK) {
    re = -GD_INF;
    for (int i = 0; i < GD_NDOF; i++)
      if (md[i].omega > 0) re = fmax(re, md[i].damped_real);
  }
  gd_model_free(m);
  return re;
}

static void check_gear_modes(void) {
  gd_case c;
  gd_lyap_result lti, ltv, r;
  gd_error err = {0};
  GD_CHECK_STATUS(gear_case(&c, "constant", 0, 10, "1e-3"), GD_OK);
  double re = least_damped(&c);
  GD_CHECK(isfinite(re) && re < 0);
  GD_CHECK_STATUS(gd_lyapunov_gear(&c, 0, 10, &lti, &err), GD_OK);
  printf("gear LTI: fit %.5f +- %.5f, running %.5f, modes %.5f (fit - modes %.2e)\n",
         lti.largest, lti.uncertainty, lti.running_final, re, lti.largest - re);
  GD_CHECK(lti.uncertainty < 0.005 * fabs(re));
  GD_CHECK_CLOSE(lti.largest, re, 0, 3 * lti.uncertainty);
  /* the running value carries fit_offset / T; the fit is the better estimate */
  GD_CHECK(fabs(lti.largest - re) < fabs(lti.running_final - re));

  /* (b) the potential-energy k_m(theta): linear time-varying, +- ~3 % about the same mean.
     The least-damped mode is a bearing mode with a small mesh share, and the mesh
     frequency (1350 Hz) is far from its parametric resonances (2 f_2 / n, f_2 = 163 Hz), so
     the modulation moves its exponent at second order: within 1 % of |Re| (plus 3 u) */
  GD_CHECK_STATUS(gear_case(&c, "potential_energy", 0, 10, "1e-3"), GD_OK);
  GD_CHECK_STATUS(gd_lyapunov_gear(&c, 0, 10, &ltv, &err), GD_OK);
  printf("gear LTV (potential energy): fit %.5f +- %.5f (LTV - LTI fit %.2e), LTI modes %.5f\n",
         ltv.largest, ltv.uncertainty, ltv.largest - lti.largest, re);
  GD_CHECK_CLOSE(ltv.largest, re, 0, 0.01 * fabs(re) + 3 * ltv.uncertainty);

  /* report only: the paper's bearings (gap 0.21 1/s), 10 s, both intervals */
  GD_CHECK_STATUS(gear_case(&c, "constant", 1, 10, "1e-3"), GD_OK);
  re = least_damped(&c);
  if (gd_lyapunov_gear(&c, 0, 10, &r, &err) == GD_OK)
    printf("gear LTI, paper bearings, 10 s, interval 1e-3 s: fit %.4f +- %.4f, running %.4f, "
           "modes %.4f (alignment not complete)\n", r.largest, r.uncertainty, r.running_final, re);
  GD_CHECK_STATUS(gear_case(&c, "constant", 1, 10, "auto"), GD_OK);
  if (gd_lyapunov_gear(&c, 0, 10, &r, &err) == GD_OK)
    printf("gear LTI, paper bearings, 10 s, interval one drive period: fit %.4f +- %.4f, "
           "running %.4f, modes %.4f\n", r.largest, r.uncertainty, r.running_final, re);
}

/* gd_lyapunov_gear_from: with no start state it is the rest-start re-run of analyze.c's
   gd_lyapunov_gear_running (an independent copy of the construction in lyapunov.c), so the
   two give the same bits; a given start state is used (the value changes when the start is
   a displaced state), and a half-given state or a non-finite start time is refused */
static void check_gear_from(void) {
  gd_case c;
  gd_case_default(&c);
  gd_error err = {0};
  GD_CHECK_STATUS(gd_case_set(&c, "solver.duration=0.15", &err), GD_OK);
  GD_CHECK_STATUS(gd_case_set(&c, "output.steady_state_from=0.05", &err), GD_OK);
  gd_lyap_running *ra = malloc(sizeof *ra), *rb = malloc(sizeof *rb);
  gd_lyap_result a, b, x;
  GD_CHECK_STATUS(gd_lyapunov_gear_running(&c, 0, 2.0, ra, &a, &err), GD_OK);
  GD_CHECK_STATUS(gd_lyapunov_gear_from(&c, 0.0, NULL, NULL, 0, 2.0, rb, &b, &err), GD_OK);
  GD_CHECK(a.largest == b.largest && a.uncertainty == b.uncertainty &&
           a.running_final == b.running_final && a.intervals == b.intervals);
  GD_CHECK(ra->n == rb->n && ra->n > 0 &&
           memcmp(ra->estimate, rb->estimate, ra->n * sizeof ra->estimate[0]) == 0 &&
           memcmp(ra->t, rb->t, ra->n * sizeof ra->t[0]) == 0);

  /* the rest state of the case with gear 1 displaced radially by 5 um: another trajectory */
  gd_model *m = gd_model_create(&c, &err);
  gd_sim *s = m ? gd_sim_create(m, NULL, &err) : NULL;
  GD_CHECK(s != NULL);
  if (s) {
    GD_CHECK_STATUS(gd_sim_reset(s, &err), GD_OK);
    double q[GD_NDOF], v[GD_NDOF];
    memcpy(q, gd_sim_state(s)->q, sizeof q);
    memcpy(v, gd_sim_state(s)->v, sizeof v);
    q[GD_DOF_Y1] += 5e-6;
    GD_CHECK_STATUS(gd_lyapunov_gear_from(&c, 0.0, q, v, 0, 2.0, NULL, &x, &err), GD_OK);
    GD_CHECK(isfinite(x.largest) && x.largest != a.largest);
    /* the same call twice: the same bits (no hidden state) */
    gd_lyap_result y;
    GD_CHECK_STATUS(gd_lyapunov_gear_from(&c, 0.0, q, v, 0, 2.0, NULL, &y, &err), GD_OK);
    GD_CHECK(y.largest == x.largest && y.uncertainty == x.uncertainty);
    gd_error e2 = {0};
    GD_CHECK_STATUS(gd_lyapunov_gear_from(&c, 0.0, q, NULL, 0, 2.0, NULL, &y, &e2), GD_EINVAL);
    GD_CHECK_STATUS(gd_lyapunov_gear_from(&c, GD_NAN, q, v, 0, 2.0, NULL, &y, &e2), GD_EINVAL);
  }
  gd_sim_free(s);
  gd_model_free(m);
  free(ra);
  free(rb);
}

int main(void) {
  gsl_set_error_handler_off();
  check_alignment_offset();
  check_uncertainty_calibration();
  check_linear();
  check_duffing();
  check_lorenz();
  check_errors();
  check_gear_running();
  check_gear_from();
  check_gear_modes();
  return gd_test_summary();
}
