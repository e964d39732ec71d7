/* SPDX-License-Identifier: GPL-3.0-or-later */
/* test_gear_orbit.c: the gear pair as a periodic system (gear_orbit.c): its refusals, and its
   flow and sensitivity driven by a minimal single-shooting Newton of this file (the generic
   solver is gd_orbit_shoot's): (a) constant k without backlash: the orbit is the static
   equilibrium and the monodromy's eigenvalues are those of modes' damped eigenvalues through
   the Newmark map, and exp(lambda T) at a step fine enough for the method's phase error; (b) time-varying k without backlash: the orbit's h range and dynamic factor
   are those of a long run's steady state; (c) the two trivial multipliers at 1 */
#include <complex.h>
#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gd_test.h"
#include "geardyn/gd_orbit.h"
#include "geardyn/geardyn.h"

enum { N = 2 * GD_NDOF, NC = N + 1 };

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static gd_case case_of(const char *file, const char *const *sets, int n) {
  gd_case c;
  gd_error err = {0};
  gd_case_default(&c);
  if (file && gd_case_load(&c, file, &err) != GD_OK) fprintf(stderr, "%s: %s\n", file, err.msg);
  for (int i = 0; i < n; i++)
    if (gd_case_set(&c, sets[i], &err) != GD_OK) fprintf(stderr, "set %s: %s\n", sets[i], err.msg);
  return c;
}

/* the unknowns' scales: 1 um, 1 um of arc at the base circle, 1 mm/s (of arc), 1 N m */
static void scales(const gd_case *c, double sc[NC]) {
  gd_error err = {0};
  gd_geometry g;
  gd_geometry_compute(c, &g, &err);
  for (int i = 0; i < GD_NDOF; i++) {
    int gear = i / 6, rot = (i % 6) >= 3;
    double r = rot ? g.gear[gear].base_radius : 1.0;
    sc[i] = 1e-6 / r;
    sc[GD_NDOF + i] = 1e-3 / r;
  }
  sc[N] = 1.0;
}

/* Newton on x(T) - x0 = 0 in the unknowns x0 less thx1 (held) and the load offset xe, with
   the flow's sensitivity; the scaled correction below tol ends it. The monodromy at the
   solution into Phi (N x N, row-major). Returns the iterations, -1 on failure */
static int shoot(const gd_periodic_ops *ops, void *ctx, double lambda, double *x0, double *xe,
                 const double sc[NC], double *Phi, double *res) {
  double T;
  gd_error err = {0};
  if (ops->period(ctx, lambda, &T, &err) != GD_OK) return -1;
  const int fx = ops->fixed[0];
  static double J[N * NC];
  for (int it = 0; it < 30; it++) {
    double x1[N], A[N * N], F[N];
    if (ops->flow(ctx, lambda, xe, 0.0, T, x0, x1, J, &err) != GD_OK) {
      fprintf(stderr, "flow: %s\n", err.msg);
      return -1;
    }
    double rn = 0.0;
    for (int i = 0; i < N; i++) {
      F[i] = -(x1[i] - x0[i]) / sc[i];
      rn = fmax(rn, fabs(F[i]));
      /* column j: unknown j (j != fx) or the load offset in fx's place */
      for (int j = 0; j < N; j++) {
        const int u = j == fx ? N : j;
        double d = J[i * NC + u] - (u == i ? 1.0 : 0.0);
        A[i * N + j] = d * sc[u] / sc[i];
      }
    }
    *res = rn;
    for (int i = 0; i < N; i++)
      for (int j = 0; j < N; j++) Phi[i * N + j] = J[i * NC + j];
    lapack_int piv[N];
    if (LAPACKE_dgesv(LAPACK_ROW_MAJOR, N, 1, A, N, piv, F, 1) != 0) return -1;
    double dn = 0.0;
    for (int j = 0; j < N; j++) {
      const int u = j == fx ? N : j;
      if (u == N) xe[0] += F[j] * sc[N];
      else x0[u] += F[j] * sc[u];
      dn = fmax(dn, fabs(F[j]));
    }
    if (dn < 1e-9) return it + 1;
  }
  return -1;
}

/* the multipliers of Phi */
static void multipliers(const double *Phi, double complex mu[N]) {
  double A[N * N], wr[N], wi[N];
  memcpy(A, Phi, sizeof A);
  LAPACKE_dgeev(LAPACK_ROW_MAJOR, 'N', 'N', N, A, N, wr, wi, NULL, N, NULL, N);
  for (int i = 0; i < N; i++) mu[i] = CMPLX(wr[i], wi[i]);
}

/* the two multipliers nearest 1: their largest distance from it, and their mean's. They form
   a Jordan block (the neutral speed makes the phase drift), whose eigenvalues move by the
   square root of a perturbation of the matrix: round-off of 1e-16 leaves them 1e-8 from 1,
   while their mean (half the block's trace) stays within round-off */
static double trivial_distance(const double complex mu[N], double *mean) {
  int i1 = -1, i2 = -1;
  for (int i = 0; i < N; i++) {
    double d = cabs(mu[i] - 1.0);
    if (i1 < 0 || d < cabs(mu[i1] - 1.0)) {
      i2 = i1;
      i1 = i;
    } else if (i2 < 0 || d < cabs(mu[i2] - 1.0)) {
      i2 = i;
    }
  }
  *mean = cabs(0.5 * (mu[i1] + mu[i2]) - 1.0);
  return fmax(cabs(mu[i1] - 1.0), cabs(mu[i2] - 1.0));
}

static void test_refusals(void) {
  gd_error err = {0};
  gd_case c = case_of(NULL, NULL, 0); /* the paper: relay load, drive ripple */
  GD_CHECK(gd_gear_orbit_create(&c, NULL, &err) == NULL);
  GD_CHECK_EQ_INT(err.code, GD_ERANGE);
  GD_CHECK(strstr(err.msg, "load.law") != NULL);
  const char *s1[] = {"load.law=constant"};
  c = case_of(NULL, s1, 1);
  GD_CHECK(gd_gear_orbit_create(&c, NULL, &err) == NULL);
  GD_CHECK(strstr(err.msg, "drive.floating_torque") != NULL);
  const char *s2[] = {"load.law=constant", "drive.floating_torque=0", "pair.backlash=2e-6"};
  c = case_of(NULL, s2, 3);
  GD_CHECK(gd_gear_orbit_create(&c, NULL, &err) == NULL);
  GD_CHECK(strstr(err.msg, "solver.transitions") != NULL);
  const char *s3[] = {"load.law=constant", "drive.floating_torque=0"};
  c = case_of(NULL, s3, 2);
  GD_CHECK(gd_gear_orbit_create(&c, "load.law", &err) == NULL);
  GD_CHECK(strstr(err.msg, "load.law") != NULL);
  gd_gear_orbit *g = gd_gear_orbit_create(&c, NULL, &err);
  GD_CHECK(g != NULL);
  const gd_periodic_ops *ops = gd_gear_orbit_ops(g);
  double T = 0.0;
  GD_CHECK_STATUS(ops->period(gd_gear_orbit_ctx(g), 25.0, &T, &err), GD_OK);
  /* the paper's STE of order 1: the period is a revolution; without it the mesh period */
  GD_CHECK_CLOSE(T, 1.0 / 25.0, 1e-15, 0.0);
  gd_gear_orbit_free(g);
  const char *s4[] = {"load.law=constant", "drive.floating_torque=0", "mesh.ste_amplitude=0"};
  c = case_of(NULL, s4, 3);
  g = gd_gear_orbit_create(&c, NULL, &err);
  GD_CHECK_STATUS(gd_gear_orbit_ops(g)->period(gd_gear_orbit_ctx(g), 25.0, &T, &err), GD_OK);
  GD_CHECK_CLOSE(T, 1.0 / (54.0 * 25.0), 1e-15, 0.0);
  gd_gear_orbit_free(g);
}

/* (a) and (c): constant k without backlash */
static void test_linear(void) {
  const char *sets[] = {"load.law=constant",      "drive.floating_torque=0",
                        "mesh.ste_amplitude=0",   "mesh.model=constant",
                        "solver.initial_state=static", "mesh.damping_ratio=0.02"};
  gd_case c = case_of(NULL, sets, 6);
  gd_error err = {0};
  gd_gear_orbit *g = gd_gear_orbit_create(&c, NULL, &err);
  GD_CHECK(g != NULL);
  if (!g) return;
  const gd_periodic_ops *ops = gd_gear_orbit_ops(g);
  void *ctx = gd_gear_orbit_ctx(g);
  const double lambda = gd_gear_orbit_param(g);
  double x0[N], xe[1], sc[NC], res = 0.0;
  static double Phi[N * N];
  scales(&c, sc);
  GD_CHECK_STATUS(gd_gear_orbit_guess(g, lambda, 0.0, x0, xe, &err), GD_OK);
  double xs[N];
  memcpy(xs, x0, sizeof xs);
  int it = shoot(ops, ctx, lambda, x0, xe, sc, Phi, &res);
  printf("constant k: %d iterations, residual %.3e (scaled), load offset %.3e N m\n", it, res,
         xe[0]);
  GD_CHECK(it > 0);
  /* the static equilibrium: the orbit moves it by round-off only (1e-9 of the scales) */
  double dmax = 0.0;
  for (int i = 0; i < N; i++) dmax = fmax(dmax, fabs(x0[i] - xs[i]) / sc[i]);
  printf("  distance from the static equilibrium %.3e (scaled)\n", dmax);
  GD_CHECK(dmax < 1e-6);
  /* the multipliers against modes' damped eigenvalues lambda_i through the Newmark map: the
     average-acceleration step is the trapezoidal rule on (q, v), so one step multiplies a
     mode by (1 + lambda h/2)/(1 - lambda h/2) and a period of n steps by its n-th power (exp(
     lambda T) up to the method's phase error, (lambda h)^3 / 12 per step) */
  double T;
  GD_CHECK_STATUS(ops->period(ctx, lambda, &T, &err), GD_OK);
  const long long n = (long long)ceil(T / c.solver.dt * (1.0 - 1e-12));
  const double h = T / (double)n;
  gd_model *m = gd_model_create(&c, &err);
  gd_mode modes[GD_NDOF];
  GD_CHECK_STATUS(gd_model_modes(m, modes, &err), GD_OK);
  double complex mu[N];
  multipliers(Phi, mu);
  double worst = 0.0, worst_exp = 0.0;
  for (int k = 0; k < GD_NDOF; k++) {
    /* the free rotation is the trivial pair (modes' dgeev gives its double zero only to the
       square root of round-off) */
    if (modes[k].omega == 0.0) continue;
    for (int sgn = 1; sgn >= -1; sgn -= 2) {
      const double complex lam = CMPLX(modes[k].damped_real, sgn * modes[k].damped_imag);
      const double complex z = lam * h / 2.0;
      const double complex pred = cpow((1.0 + z) / (1.0 - z), (double)n);
      double best = GD_INF;
      for (int i = 0; i < N; i++) best = fmin(best, cabs(mu[i] - pred) / cabs(pred));
      worst = fmax(worst, best);
      if (getenv("GD_ORBIT_VERBOSE"))
        printf("  mode %2d: lambda %.6g%+.6gi, |mu| %.3e, error %.3e\n", k, creal(lam), cimag(lam),
               cabs(pred), best);
      double be = GD_INF;
      for (int i = 0; i < N; i++) be = fmin(be, cabs(mu[i] - cexp(lam * T)) / cabs(pred));
      worst_exp = fmax(worst_exp, be);
      if (modes[k].damped_imag == 0.0) break;
    }
  }
  double tmean;
  const double triv = trivial_distance(mu, &tmean);
  printf("  multipliers vs the Newmark map of modes' eigenvalues: worst relative error %.3e "
         "(vs exp(lambda T): %.3e); trivial ones at 1 within %.3e, their mean within %.3e\n",
         worst, worst_exp, triv, tmean);
  GD_CHECK(worst < 1e-8);
  GD_CHECK(triv < 1e-7);
  GD_CHECK(tmean < 1e-12);
  /* exp(lambda T) itself: the method's phase error over the period, |lambda| T (|lambda| h)^2
     / 12 for the fastest mode, is brought below 1e-9 by the step; the orbit is the static
     equilibrium (above), so the monodromy is one flow's sensitivity from it */
  double lmax = 0.0;
  for (int k = 0; k < GD_NDOF; k++)
    lmax = fmax(lmax, cabs(CMPLX(modes[k].damped_real, modes[k].damped_imag)));
  const double h_fine = sqrt(12.0 * 1e-9 / (lmax * lmax * lmax * T));
  gd_case cf = c;
  char set[64];
  snprintf(set, sizeof set, "solver.dt=%.17g", h_fine);
  GD_CHECK_STATUS(gd_case_set(&cf, set, &err), GD_OK);
  gd_gear_orbit *gf = gd_gear_orbit_create(&cf, NULL, &err);
  GD_CHECK(gf != NULL);
  if (gf) {
    static double J[N * NC];
    double x1[N];
    const gd_periodic_ops *of = gd_gear_orbit_ops(gf);
    GD_CHECK_STATUS(of->flow(gd_gear_orbit_ctx(gf), lambda, xe, 0.0, T, x0, x1, J, &err), GD_OK);
    for (int i = 0; i < N; i++)
      for (int j = 0; j < N; j++) Phi[i * N + j] = J[i * NC + j];
    multipliers(Phi, mu);
    double worst_fine = 0.0;
    for (int k = 0; k < GD_NDOF; k++) {
      if (modes[k].omega == 0.0) continue;
      for (int sgn = 1; sgn >= -1; sgn -= 2) {
        const double complex e = cexp(CMPLX(modes[k].damped_real, sgn * modes[k].damped_imag) * T);
        double best = GD_INF;
        for (int i = 0; i < N; i++) best = fmin(best, cabs(mu[i] - e) / cabs(e));
        worst_fine = fmax(worst_fine, best);
        if (modes[k].damped_imag == 0.0) break;
      }
    }
    printf("  at a step of %.3e s (%.0f a period): multipliers vs exp(lambda T): worst relative "
           "error %.3e\n", h_fine, T / h_fine, worst_fine);
    GD_CHECK(worst_fine < 1e-8);
  }
  gd_gear_orbit_free(gf);
  gd_model_free(m);
  gd_gear_orbit_free(g);
}

/* (b) and (c): the paper's pair without backlash, time-varying k, constant load, no ripple,
   at the speed whose mesh period is 74 steps of the case's 1e-5 s (the orbit's grid is then
   the case's own) */
static void test_time_varying(void) {
  const char *sets[] = {"load.law=constant", "drive.floating_torque=0", "mesh.ste_amplitude=0",
                        "drive.initial_speed_hz=25.025025025025027"};
  gd_case c = case_of(NULL, sets, 4);
  gd_error err = {0};
  gd_gear_orbit *g = gd_gear_orbit_create(&c, NULL, &err);
  GD_CHECK(g != NULL);
  if (!g) return;
  const gd_periodic_ops *ops = gd_gear_orbit_ops(g);
  void *ctx = gd_gear_orbit_ctx(g);
  const double lambda = gd_gear_orbit_param(g);
  double x0[N], xe[1], sc[NC], res = 0.0, T;
  static double Phi[N * N];
  scales(&c, sc);
  GD_CHECK_STATUS(ops->period(ctx, lambda, &T, &err), GD_OK);
  GD_CHECK_CLOSE(T / c.solver.dt, 74.0, 1e-12, 0.0);
  GD_CHECK_STATUS(gd_gear_orbit_guess(g, lambda, 0.02, x0, xe, &err), GD_OK);
  int it = shoot(ops, ctx, lambda, x0, xe, sc, Phi, &res);
  GD_CHECK(it > 0);
  gd_gear_orbit_measures om;
  GD_CHECK_STATUS(gd_gear_orbit_sample(g, lambda, x0, xe, 1, NULL, NULL, &om, &err), GD_OK);
  double complex mu[N];
  multipliers(Phi, mu);
  double tmean, mmax = 0.0;
  const double triv = trivial_distance(mu, &tmean);
  for (int i = 0; i < N; i++)
    if (cabs(mu[i] - 1.0) > triv) mmax = fmax(mmax, cabs(mu[i]));
  printf("time-varying k: %d iterations, residual %.3e (scaled), load offset %.3e N m, "
         "h %.9e..%.9e m, dynamic factor %.12f, max |mu| %.9f; trivial within %.3e, mean %.3e\n",
         it, res, xe[0], om.h_min, om.h_max, om.dynamic_factor, mmax, triv, tmean);
  GD_CHECK(triv < 1e-7);
  GD_CHECK(tmean < 1e-12);
  GD_CHECK(mmax < 1.0);
  GD_CHECK_CLOSE(om.mean_speed, 2.0 * M_PI * lambda, 1e-12, 0.0);
  /* the long run: the case's own sim from the orbit's start with the supports displaced by
     0.1 um (the rotations untouched: the rigid rotation's momentum and angle, which the
     neutral speed and phase keep, are the orbit's), whose transient decays at least as fast
     as the slowest damped mode, sigma = -max Re(lambda) over the modes that turn, 2.6 1/s:
     after ln(1e8) / sigma (7 s) it is 1e-15 m, 1e-8 of h */
  gd_model *m = gd_model_create(&c, &err);
  gd_mode modes[GD_NDOF];
  GD_CHECK_STATUS(gd_model_modes(m, modes, &err), GD_OK);
  double sigma = GD_INF;
  for (int k = 0; k < GD_NDOF; k++)
    if (modes[k].omega > 0.0) sigma = fmin(sigma, -modes[k].damped_real);
  const long long per = 74, nper = (long long)ceil(log(1e8) / sigma / T);
  gd_sim *s = gd_sim_create(m, NULL, &err);
  double q[GD_NDOF], v[GD_NDOF];
  memcpy(q, x0, sizeof q);
  memcpy(v, x0 + GD_NDOF, sizeof v);
  for (int i = 0; i < GD_NDOF; i++)
    if (i % 6 < 3) q[i] += 1e-7;
  v[GD_DOF_THX1] += 2.0 * M_PI * lambda;
  v[GD_DOF_THX2] -= 2.0 * M_PI * lambda * 54.0 / 21.0;
  GD_CHECK_STATUS(gd_sim_set_state(s, 0.0, q, v, &err), GD_OK);
  gd_model_matrices mat;
  gd_model_get_matrices(m, &mat);
  double hmin = GD_INF, hmax = -GD_INF, fmax_ = -GD_INF;
  const long long total = nper * per;
  for (long long k = 1; k <= total; k++) {
    if (gd_sim_step(s, &err) != GD_OK) break;
    const gd_state *st = gd_sim_state(s);
    if (k > total - 10 * per) {
      hmin = fmin(hmin, st->h);
      hmax = fmax(hmax, st->h);
      fmax_ = fmax(fmax_, st->mesh_force);
    }
  }
  const double df = fmax_ / mat.static_mesh_force;
  printf("  long run (%.2f s, sigma %.3f 1/s): h %.9e..%.9e m, dynamic factor %.12f\n",
         (double)total * c.solver.dt, sigma, hmin, hmax, df);
  GD_CHECK_CLOSE(om.h_min, hmin, 1e-6, 0.0);
  GD_CHECK_CLOSE(om.h_max, hmax, 1e-6, 0.0);
  GD_CHECK_CLOSE(om.dynamic_factor, df, 1e-6, 0.0);
  gd_sim_free(s);
  gd_model_free(m);
  gd_gear_orbit_free(g);
}

/* an impacting orbit: the paper-fit pair (2 um backlash) with located events at constant
   load, no ripple, no STE, 25.025 Hz (74 steps per mesh period). Newton from 0.5 s of
   simulation converges quadratically through the contact events; the orbit loses contact
   once per period; a 7 s run of the case's own sim from its start with the supports displaced
   by 0.1 um returns to it (h range, contact loss fraction, dynamic factor to 1e-6) */
static void test_impacting(void) {
  const char *sets[] = {"load.law=constant", "drive.floating_torque=0", "mesh.ste_amplitude=0",
                        "solver.transitions=locate", "drive.initial_speed_hz=25.025025025025027"};
  gd_case c = case_of(GD_SOURCE_DIR "/examples/cobem2023-backlash-paperfit.yaml", sets, 5);
  gd_error err = {0};
  gd_gear_orbit *g = gd_gear_orbit_create(&c, NULL, &err);
  GD_CHECK(g != NULL);
  if (!g) return;
  const gd_periodic_ops *ops = gd_gear_orbit_ops(g);
  void *ctx = gd_gear_orbit_ctx(g);
  const double lambda = gd_gear_orbit_param(g);
  double x0[N], xe[1], sc[NC], res = 0.0, T;
  static double Phi[N * N];
  scales(&c, sc);
  GD_CHECK_STATUS(ops->period(ctx, lambda, &T, &err), GD_OK);
  GD_CHECK_STATUS(gd_gear_orbit_guess(g, lambda, 0.5, x0, xe, &err), GD_OK);
  int it = shoot(ops, ctx, lambda, x0, xe, sc, Phi, &res);
  GD_CHECK(it > 0 && it <= 15);
  GD_CHECK(res < 1e-9);
  gd_gear_orbit_measures om;
  GD_CHECK_STATUS(gd_gear_orbit_sample(g, lambda, x0, xe, 1, NULL, NULL, &om, &err), GD_OK);
  double complex mu[N];
  multipliers(Phi, mu);
  double tmean, mmax = 0.0;
  const double triv = trivial_distance(mu, &tmean);
  for (int i = 0; i < N; i++)
    if (cabs(mu[i] - 1.0) > triv) mmax = fmax(mmax, cabs(mu[i]));
  printf("impacting: %d iterations, residual %.3e, h %.9e..%.9e m, contact loss %.6f, "
         "%d impacts, dynamic factor %.9f, max |mu| %.6f, trivial within %.3e, mean %.3e\n",
         it, res, om.h_min, om.h_max, om.contact_loss_fraction, om.impacts_per_period,
         om.dynamic_factor, mmax, triv, tmean);
  GD_CHECK(om.h_min == 0.0);
  GD_CHECK(om.contact_loss_fraction > 0.0 && om.contact_loss_fraction < 1.0);
  GD_CHECK_EQ_INT(om.impacts_per_period, 1);
  GD_CHECK(mmax < 1.0);
  GD_CHECK(triv < 1e-7);
  GD_CHECK(tmean < 1e-10);
  gd_model *m = gd_model_create(&c, &err);
  gd_sim *s = gd_sim_create(m, NULL, &err);
  double q[GD_NDOF], v[GD_NDOF];
  memcpy(q, x0, sizeof q);
  memcpy(v, x0 + GD_NDOF, sizeof v);
  for (int i = 0; i < GD_NDOF; i++)
    if (i % 6 < 3) q[i] += 1e-7;
  v[GD_DOF_THX1] += 2.0 * M_PI * lambda;
  v[GD_DOF_THX2] -= 2.0 * M_PI * lambda * 54.0 / 21.0;
  GD_CHECK_STATUS(gd_sim_set_state(s, 0.0, q, v, &err), GD_OK);
  gd_model_matrices mat;
  gd_model_get_matrices(m, &mat);
  const long long per = 74, total = 9500 * per; /* 7.03 s */
  double hmax = -GD_INF, fmax_ = -GD_INF, gap = 0.0;
  long long inwin = 0;
  for (long long k = 1; k <= total; k++) {
    if (gd_sim_step(s, &err) != GD_OK) break;
    const gd_state *st = gd_sim_state(s);
    if (k > total - 10 * per) {
      hmax = fmax(hmax, st->h);
      fmax_ = fmax(fmax_, st->mesh_force);
      gap += st->contact == 0;
      inwin++;
    }
  }
  printf("  long run: h max %.9e m, contact loss %.6f (of the step ends), dynamic factor %.9f\n",
         hmax, gap / (double)inwin, fmax_ / mat.static_mesh_force);
  GD_CHECK_CLOSE(om.h_max, hmax, 1e-6, 0.0);
  GD_CHECK_CLOSE(om.dynamic_factor, fmax_ / mat.static_mesh_force, 1e-6, 0.0);
  /* the step ends in the gap: the orbit's trapezoid of the contact flags over a period is
     the same count over its 74 steps */
  GD_CHECK_CLOSE(om.contact_loss_fraction, gap / (double)inwin, 1e-12, 0.0);
  gd_sim_free(s);
  gd_model_free(m);
  gd_gear_orbit_free(g);
}

/* the parameter: a flow at another value is the flow of the case with that value (the speed
   by the sim's speed-dependent parts, another key by the model rebuilt), bit for bit */
static void test_parameter(void) {
  const char *sets[] = {"load.law=constant", "drive.floating_torque=0", "mesh.ste_amplitude=0"};
  const char *keys[] = {"drive.initial_speed_hz", "mesh.stiffness_scale"};
  const double vals[] = {31.5, 0.8};
  gd_error err = {0};
  for (int k = 0; k < 2; k++) {
    gd_case c = case_of(NULL, sets, 3);
    gd_gear_orbit *g = gd_gear_orbit_create(&c, keys[k], &err);
    char set[128];
    snprintf(set, sizeof set, "%s=%.17g", keys[k], vals[k]);
    gd_case c2 = c;
    GD_CHECK_STATUS(gd_case_set(&c2, set, &err), GD_OK);
    gd_gear_orbit *g2 = gd_gear_orbit_create(&c2, keys[k], &err);
    GD_CHECK(g && g2);
    if (!g || !g2) return;
    double x0[N], xe[1] = {0.01}, xa[N], xb[N], T;
    static double Ja[N * NC], Jb[N * NC];
    GD_CHECK_STATUS(gd_gear_orbit_guess(g2, vals[k], 0.01, x0, NULL, &err), GD_OK);
    const gd_periodic_ops *ops = gd_gear_orbit_ops(g), *ops2 = gd_gear_orbit_ops(g2);
    GD_CHECK_STATUS(ops->period(gd_gear_orbit_ctx(g), vals[k], &T, &err), GD_OK);
    /* at the case's value first, then at the other */
    GD_CHECK_STATUS(ops->flow(gd_gear_orbit_ctx(g), gd_gear_orbit_param(g), xe, 0.0, T, x0, xa,
                              NULL, &err), GD_OK);
    GD_CHECK_STATUS(ops->flow(gd_gear_orbit_ctx(g), vals[k], xe, 0.0, T, x0, xa, Ja, &err), GD_OK);
    GD_CHECK_STATUS(ops2->flow(gd_gear_orbit_ctx(g2), vals[k], xe, 0.0, T, x0, xb, Jb, &err), GD_OK);
    int same = 1;
    for (int i = 0; i < N; i++) same = same && xa[i] == xb[i];
    for (int i = 0; i < N * NC; i++) same = same && Ja[i] == Jb[i];
    GD_CHECK(same);
    gd_gear_orbit_free(g);
    gd_gear_orbit_free(g2);
  }
}

int main(void) {
  test_refusals();
  test_parameter();
  test_linear();
  test_time_varying();
  test_impacting();
  printf("%d passed, %d failed\n", gd_test_passed_, gd_test_failed_);
  return gd_test_failed_ ? 1 : 0;
}
