/* SPDX-License-Identifier: GPL-3.0-or-later */
/* test_crosscheck.c: the sim's Newmark trajectory against an independent rk8pd integration of the 12-DOF equations */
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "gd_test.h"
#include "gd_test_model.h"
#include "geardyn/geardyn.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define NSETS(a) ((int)(sizeof(a) / sizeof((a)[0])))
enum { NX = 2 * GD_NDOF, NLEV = 5 };

/* the model's data as the right-hand side needs it, taken from the public API only; the
   equations are transcribed from doc/theory.md §3-4, not from src/dynamics/ */
typedef struct xc_rhs {
  const gd_model *m;
  const gd_mesh *mesh;
  double M[GD_NDOF], K[GD_NDOF], C[GD_NDOF], V[GD_NDOF];
  double kf;          /* k in the EOM = kf * k_t */
  double cm;          /* mesh damping, N s/m */
  double b;           /* half backlash */
  double T2;          /* constant load torque (open-loop schedule of one level) */
  double grav;        /* m/s^2 along -z */
  double w[2];        /* rigid-rolling speeds at t = 0 (thx are relative to them) */
  double period;      /* mesh angle period 2 pi / z1 */
  double em, er;      /* STE mean and amplitude */
  double ord;         /* STE order */
  double hmin_eval;   /* least h(p) over all evaluations */
  long gap_evals;     /* evaluations with |p| <= b (out of contact) */
  long evals;
} xc_rhs;

/* mesh displacement, its rate, h(p) and the contact flag at (t, y) */
static void xc_mesh(xc_rhs *r, double t, const double *y, double *p, double *dp, double *h,
                    int *contact, double *k) {
  const double *q = y, *u = y + GD_NDOF;
  /* absolute gear-1 angle theta1 = w1 t + phi1; its rate is the absolute spin rate */
  double w1t = fmod(r->w[0] * t, 2.0 * M_PI);
  double arg = r->ord * w1t + r->ord * q[GD_DOF_THX1];
  double W1 = r->w[0] + u[GD_DOF_THX1];
  double e = r->em + r->er * sin(arg);
  double de = r->er * r->ord * cos(arg) * W1;
  double vq = 0.0, vu = 0.0;
  for (int i = 0; i < GD_NDOF; i++) {
    vq += r->V[i] * q[i];
    vu += r->V[i] * u[i];
  }
  *p = vq - e;
  *dp = vu - de;
  /* backlash function (eq. 15); b = 0 is two-sided contact */
  if (r->b == 0.0) {
    *h = *p;
    *contact = 1;
  } else if (*p > r->b) {
    *h = *p - r->b;
    *contact = 1;
  } else if (*p < -r->b) {
    *h = *p + r->b;
    *contact = -1;
  } else {
    *h = 0.0;
    *contact = 0;
  }
  /* k_m's phase: w1 t + phi1, the w1 t part reduced modulo the mesh period first */
  *k = r->kf * gd_mesh_stiffness(r->mesh, fmod(r->w[0] * t, r->period) + q[GD_DOF_THX1]);
}

/* first-order system y = (q, u), u the relative rates (absolute for all but thx):
   M u' = F(t) - C_s u - K_s q - [k h(p) + c_m p' (contact)] V - G(u) */
static int xc_func(double t, const double y[], double f[], void *params) {
  xc_rhs *r = params;
  const double *q = y, *u = y + GD_NDOF;
  double p, dp, h, k;
  int contact;
  xc_mesh(r, t, y, &p, &dp, &h, &contact, &k);
  r->evals++;
  if (h < r->hmin_eval) r->hmin_eval = h;
  if (contact == 0) r->gap_evals++;
  double fm = k * h + (contact != 0 ? r->cm * dp : 0.0);
  double F[GD_NDOF];
  for (int i = 0; i < GD_NDOF; i++) F[i] = -r->C[i] * u[i] - r->K[i] * q[i] - fm * r->V[i];
  /* gravity along -z on both gears */
  F[GD_DOF_Z1] -= r->M[GD_DOF_Z1] * r->grav;
  F[GD_DOF_Z2] -= r->M[GD_DOF_Z2] * r->grav;
  /* drive torque on gear 1, load torque +T2 on gear 2 (resistive: gear 2 spins negative) */
  F[GD_DOF_THX1] += gd_model_drive_torque(r->m, t);
  F[GD_DOF_THX2] += r->T2;
  /* gyroscopic terms, residual form: row thy + J W thz', row thz - J W thy', with J the polar
     inertia and W the absolute spin rate */
  for (int g = 0; g < 2; g++) {
    int o = 6 * g;
    double JW = r->M[o + 5] * (r->w[g] + u[o + 5]);
    F[o + 3] -= JW * u[o + 4];
    F[o + 4] += JW * u[o + 3];
  }
  for (int i = 0; i < GD_NDOF; i++) {
    f[i] = u[i];
    f[GD_NDOF + i] = F[i] / r->M[i];
  }
  return GSL_SUCCESS;
}

/* the case: the paper's default with sets[0..n) and the step dt */
static gd_model *xc_make(const char *const *sets, int n, double dt) {
  char buf[64];
  snprintf(buf, sizeof buf, "solver.dt=%.17g", dt);
  return gd_test_model(sets, n, buf);
}

/* weights of the comparison: m for translations, r_b * rad for rotations (the LOA scale) */
static void xc_weights(const gd_model *m, double w[GD_NDOF]) {
  const gd_geometry *g = gd_model_geometry(m);
  for (int i = 0; i < GD_NDOF; i++)
    w[i] = (i % 6) >= 3 ? g->gear[i / 6].base_radius : 1.0;
}

/* the sim over nsteps steps of dt with T2 held at its initial value (open-loop schedule of
   one level): final q and absolute v; *in_contact = 0 if the contact flag ever left +1 */
static int xc_sim(const char *const *sets, int n, double dt, long nsteps, double *t_end,
                  double q[GD_NDOF], double v[GD_NDOF], int *in_contact) {
  gd_model *m = xc_make(sets, n, dt);
  if (!m) return -1;
  gd_model_matrices mat;
  gd_model_get_matrices(m, &mat);
  gd_error err = {0};
  gd_sim *s = gd_sim_create(m, NULL, &err);
  if (!s) {
    fprintf(stderr, "sim: %s\n", err.msg);
    gd_model_free(m);
    return -1;
  }
  double t0 = 0.0, lvl = mat.load_torque0;
  int rc = gd_sim_set_load_schedule(s, &t0, &lvl, 1, &err);
  if (rc == GD_OK) rc = gd_sim_reset(s, &err);
  const gd_state *st = gd_sim_state(s);
  *in_contact = 1;
  for (long k = 0; k < nsteps && rc == GD_OK; k++) {
    rc = gd_sim_step(s, &err);
    if (st->contact != 1) *in_contact = 0;
  }
  if (rc != GD_OK) fprintf(stderr, "sim dt=%g: %s\n", dt, err.msg);
  *t_end = st->t;
  memcpy(q, st->q, sizeof(double) * GD_NDOF);
  memcpy(v, st->v, sizeof(double) * GD_NDOF);
  gd_sim_free(s);
  gd_model_free(m);
  return rc;
}

/* the reference: rk8pd from the sim's initial state to t_end at relative tolerance tol, with
   absolute scales per DOF (1e-6 m on the LOA scale for q, that times 1e4 1/s for the rates);
   the path is sampled every dt_s for the least h(p) */
static int xc_rk(xc_rhs *r, const double y0[NX], double t_end, double tol, double dt_s,
                 double y[NX], double *hmin_path) {
  double wgt[GD_NDOF], scale[NX];
  xc_weights(r->m, wgt);
  for (int i = 0; i < GD_NDOF; i++) {
    scale[i] = 1e-6 / wgt[i];
    scale[GD_NDOF + i] = 1e-2 / wgt[i];
  }
  gsl_odeiv2_system sys = {xc_func, NULL, NX, r};
  gsl_odeiv2_driver *d = gsl_odeiv2_driver_alloc_scaled_new(&sys, gsl_odeiv2_step_rk8pd, 1e-8,
                                                            tol, tol, 1.0, 0.0, scale);
  if (!d) return -1;
  memcpy(y, y0, sizeof(double) * NX);
  double t = 0.0;
  int rc = GSL_SUCCESS;
  long nsamp = (long)ceil(t_end / dt_s - 1e-9);
  *hmin_path = GD_INF;
  for (long j = 1; j <= nsamp && rc == GSL_SUCCESS; j++) {
    double tj = j == nsamp ? t_end : (double)j * dt_s;
    rc = gsl_odeiv2_driver_apply(d, &t, tj, y);
    double p, dp, h, k;
    int contact;
    xc_mesh(r, t, y, &p, &dp, &h, &contact, &k);
    if (h < *hmin_path) *hmin_path = h;
  }
  gsl_odeiv2_driver_free(d);
  if (rc != GSL_SUCCESS) fprintf(stderr, "rk8pd: %s\n", gsl_strerror(rc));
  return rc;
}

/* weighted max-norm of the difference of two q's, and the DOF where it sits */
static double xc_diff(const double w[GD_NDOF], const double *a, const double *b, int *where) {
  double d = 0.0;
  for (int i = 0; i < GD_NDOF; i++) {
    double di = fabs(a[i] - b[i]) * w[i];
    if (di > d) {
      d = di;
      if (where) *where = i;
    }
  }
  return d;
}

/* one cross-check: the sim at dt0 / 2^j, j = 0..4, over t_end against rk8pd from the same
   start, by the weighted max-norm d of the q difference at t_end.
   Newmark's average acceleration is the trapezoidal rule on the first-order form: its global
   error has an expansion in even powers of h, e(h) = C h^2 + D h^4 + ..., and x = |D| h0^2/|C|
   measures the h^4 part at h0. For one mode of frequency w the trapezoidal frequency is
   (2/h) atan(w h/2) = w (1 - (w h)^2/12 + (w h)^4/80 ...), so x = 0.15 (w h0)^2 <= 0.053 even
   for the stiffest mode (59288 rad/s at h0 = 1e-5 s).
   (1) d(h0)/d(h0/2) = 4 (1 + x)/(1 + x/4): the observed order must lie in [1.8, 2.2] (|x| <=
       0.17), for both halvings. A wrong term in either right-hand side leaves a difference
       that does not fall with h: the order then drops towards 0.
   (2) The Richardson limit N(h/2) + (N(h/2) - N(h))/3 of a pair (h, h/2) removes C h^2 and
       leaves D h^4/4: for (h0/2, h0/4) that is x/64 of d(h0). Require < 5 % (x < 3.2; the
       max-norm mixes components whose h^4 parts are not parallel to their h^2 parts, so the
       effective x exceeds the one-mode bound: the backlash case shows x ~ 0.8).
   (3) The same for (h0/8, h0/16): x/16384 of d(h0); require < 1e-3 (x < 16, 300 times the
       one-mode bound; the backlash case's mix shows an effective x of 0.8 in (2) and 2.3
       here). This is the sharp one: a model difference too small for (1) and (2) (e.g.
       the gyroscopic terms with the opposite sign: 1.3 % of d(h0) in the no-backlash case)
       stays at its size here.
   (4) The reference itself: rk8pd at tol and 10 tol differ by the error at 10 tol (~10 times
       the error at tol, for a method whose error follows its tolerance); require < 1e-5 of
       d(h0), so that its own error is 1 % of the bound of (3). */
static void xc_case(const char *label, const char *const *sets, int n, double dt0, double t_end,
                    int want_contact) {
  printf("--- %s: t_end = %g s, dt = %g s / 2^j, j = 0..%d\n", label, t_end, dt0, NLEV - 1);
  gd_model *m = xc_make(sets, n, dt0);
  GD_CHECK(m != NULL);
  if (!m) return;
  gd_model_matrices mat;
  gd_model_get_matrices(m, &mat);
  const gd_geometry *g = gd_model_geometry(m);
  const gd_case *c = gd_model_case(m);
  xc_rhs r;
  memset(&r, 0, sizeof r);
  r.m = m;
  r.mesh = gd_model_mesh(m);
  memcpy(r.M, mat.mass, sizeof r.M);
  memcpy(r.K, mat.stiffness, sizeof r.K);
  memcpy(r.C, mat.damping, sizeof r.C);
  memcpy(r.V, mat.mesh_vector, sizeof r.V);
  r.kf = mat.mesh_stiffness_normal_factor;
  r.cm = mat.mesh_damping;
  r.b = mat.half_backlash;
  r.T2 = mat.load_torque0;
  r.grav = c->environment.gravity;
  r.w[0] = g->gear[0].initial_speed;
  r.w[1] = g->gear[1].initial_speed;
  r.period = g->mesh_angle_period;
  r.em = c->mesh.ste_mean;
  r.er = c->mesh.ste_amplitude;
  r.ord = (double)c->mesh.ste_order;
  r.hmin_eval = GD_INF;
  /* the rotations are free: no support stiffness or damping on thx, so C_s acting on the
     relative or the absolute rate is the same */
  GD_CHECK(mat.stiffness[GD_DOF_THX1] == 0.0 && mat.stiffness[GD_DOF_THX2] == 0.0);
  GD_CHECK(mat.damping[GD_DOF_THX1] == 0.0 && mat.damping[GD_DOF_THX2] == 0.0);
  printf("c_m = %.6g N s/m, b = %.3g m, T2 = %.6g N m, k factor = %.6f, e_r = %.3g m\n", r.cm,
         r.b, r.T2, r.kf, r.er);

  /* the sim's initial state (rest or static, after gd_sim_reset) */
  double y0[NX];
  {
    gd_sim *s = gd_sim_create(m, NULL, NULL);
    GD_CHECK(s != NULL);
    if (!s) {
      gd_model_free(m);
      return;
    }
    GD_CHECK_STATUS(gd_sim_reset(s, NULL), GD_OK);
    const gd_state *st = gd_sim_state(s);
    for (int i = 0; i < GD_NDOF; i++) {
      y0[i] = st->q[i];
      y0[GD_NDOF + i] = st->v[i];
    }
    y0[GD_NDOF + GD_DOF_THX1] -= r.w[0];
    y0[GD_NDOF + GD_DOF_THX2] -= r.w[1];
    gd_sim_free(s);
  }

  /* the sim at five steps dt0 / 2^j */
  double qs[NLEV][GD_NDOF], vs[NLEV][GD_NDOF], ts[NLEV];
  long n0 = lround(t_end / dt0);
  int ok = 1;
  for (int j = 0; j < NLEV; j++) {
    int contact = 1;
    int rc = xc_sim(sets, n, dt0 / (double)(1 << j), n0 << j, &ts[j], qs[j], vs[j], &contact);
    GD_CHECK_STATUS(rc, GD_OK);
    if (rc != GD_OK) ok = 0;
    if (want_contact) GD_CHECK(contact == 1);
  }
  if (!ok) {
    gd_model_free(m);
    return;
  }
  /* the grid ends agree to round-off of n dt */
  for (int j = 1; j < NLEV; j++) GD_CHECK(fabs(ts[j] - ts[0]) <= 1e-15);

  /* the reference at tol and 10 tol */
  double yr[NX], yr10[NX], hmin = 0.0, hmin10 = 0.0;
  int rc = xc_rk(&r, y0, ts[0], 1e-12, dt0, yr, &hmin);
  GD_CHECK_STATUS(rc, GSL_SUCCESS);
  long evals12 = r.evals;
  rc = xc_rk(&r, y0, ts[0], 1e-11, dt0, yr10, &hmin10);
  GD_CHECK_STATUS(rc, GSL_SUCCESS);
  printf("rk8pd: %ld evaluations at tol 1e-12, %ld at 1e-11\n", evals12, r.evals - evals12);

  double w[GD_NDOF];
  xc_weights(m, w);
  double d[NLEV], dv[NLEV], dR[NLEV];
  int where[NLEV], whR[NLEV];
  for (int j = 0; j < NLEV; j++) {
    where[j] = whR[j] = 0;
    d[j] = xc_diff(w, qs[j], yr, &where[j]);
    /* velocity difference on the same scale, for the log (absolute rates on both sides) */
    dv[j] = 0.0;
    for (int i = 0; i < GD_NDOF; i++) {
      double vr = yr[GD_NDOF + i] + (i == GD_DOF_THX1 ? r.w[0] : i == GD_DOF_THX2 ? r.w[1] : 0.0);
      dv[j] = fmax(dv[j], fabs(vs[j][i] - vr) * w[i]);
    }
    /* Richardson limit of the pair (dt_{j-1}, dt_j) */
    dR[j] = GD_NAN;
    if (j > 0) {
      double qR[GD_NDOF];
      for (int i = 0; i < GD_NDOF; i++) qR[i] = qs[j][i] + (qs[j][i] - qs[j - 1][i]) / 3.0;
      dR[j] = xc_diff(w, qR, yr, &whR[j]);
    }
  }
  int wr = 0;
  double d_rk = xc_diff(w, yr10, yr, &wr);
  double o1 = log2(d[0] / d[1]), o2 = log2(d[1] / d[2]);
  for (int j = 0; j < NLEV; j++) {
    printf("dt = %-9g |q_sim - q_rk| = %.4e m (largest at %-4s), |v_sim - v_rk| = %.4e m/s",
           dt0 / (double)(1 << j), d[j], gd_dof_name(where[j]), dv[j]);
    if (j > 0)
      printf(", order %.4f, Richardson with dt/2 -> %.4e m = %.2e of the dt0 difference (%s)",
             log2(d[j - 1] / d[j]), dR[j], dR[j] / d[0], gd_dof_name(whR[j]));
    printf("\n");
  }
  printf("observed order %.4f (dt0 -> dt0/2), %.4f (dt0/2 -> dt0/4)\n", o1, o2);
  printf("Richardson limit (dt0/2, dt0/4) vs rk8pd: %.4e m = %.4f of the dt0 difference\n",
         dR[2], dR[2] / d[0]);
  printf("Richardson limit (dt0/8, dt0/16) vs rk8pd: %.4e m = %.2e of the dt0 difference\n",
         dR[NLEV - 1], dR[NLEV - 1] / d[0]);
  printf("rk8pd tol 1e-11 vs 1e-12: %.4e m = %.2e of the dt0 difference\n", d_rk, d_rk / d[0]);
  /* scale of the motion, to read the differences against */
  double qmax = 0.0;
  for (int i = 0; i < GD_NDOF; i++)
    if (i != GD_DOF_THX1 && i != GD_DOF_THX2) qmax = fmax(qmax, fabs(yr[i]) * w[i]);
  double p, dp, h, k;
  int contact;
  xc_mesh(&r, ts[0], yr, &p, &dp, &h, &contact, &k);
  printf("at t_end: largest support deflection %.4e m, p = %.6e m, h = %.6e m, k = %.6e N/m\n",
         qmax, p, h, k);
  GD_CHECK(o1 >= 1.8 && o1 <= 2.2);
  GD_CHECK(o2 >= 1.8 && o2 <= 2.2);
  GD_CHECK(dR[2] < 0.05 * d[0]);
  GD_CHECK(dR[NLEV - 1] < 1e-3 * d[0]);
  GD_CHECK(d_rk < 1e-5 * d[0]);
  if (want_contact) {
    /* drive-side contact all along: h > 0 on the reference path (sampled every dt0) and in
       every stage the integrator evaluated */
    printf("least h on the rk8pd path %.4e m (every %g s), over all evaluations %.4e m, "
           "%ld evaluations in the gap\n", hmin, dt0, r.hmin_eval, r.gap_evals);
    GD_CHECK(hmin > 0.0);
    GD_CHECK(r.gap_evals == 0);
  }
  gd_model_free(m);
}

int main(void) {
  gsl_set_error_handler_off();
  /* the paper's no-backlash case from rest, with a visible STE ripple and mesh damping */
  const char *nobl[] = {"mesh.ste_amplitude=1e-6", "mesh.damping_ratio=0.05"};
  xc_case("no backlash, rest", nobl, NSETS(nobl), 1e-5, 0.03, 0);
  /* backlash 2b = 2 um from the static equilibrium: drive-side contact throughout, so the
     h = p - b branch is the one exercised */
  const char *bl[] = {"mesh.ste_amplitude=1e-6", "mesh.damping_ratio=0.05",
                      "pair.backlash=2e-6", "solver.initial_state=static"};
  xc_case("backlash 2 um, static start", bl, NSETS(bl), 1e-5, 0.03, 1);
  return gd_test_summary();
}
