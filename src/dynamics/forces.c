/* SPDX-License-Identifier: GPL-3.0-or-later */
/* forces.c: the equations of motion off the hot path (forces.h): the mesh and the residual at
   any instant, the accelerations, the initial state, and the inline k_m table */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "forces.h"

/* the pi law's auto gains: the speed loop's natural frequency and damping ratio */
#define PI_AUTO_BANDWIDTH_HZ 1.0
#define PI_AUTO_DAMPING 0.7

void gdi_forces_init(gd_sim *s, const gd_case *c, const gd_geometry *g,
                     const gd_model_matrices *mat) {
  memcpy(s->M, mat->mass, sizeof s->M);
  memcpy(s->C, mat->damping, sizeof s->C);
  memcpy(s->K, mat->stiffness, sizeof s->K);
  memcpy(s->V, mat->mesh_vector, sizeof s->V);
  memset(s->F0, 0, sizeof s->F0);
  s->F0[GD_DOF_Z1] = -mat->mass[GD_DOF_Z1] * c->environment.gravity;
  s->F0[GD_DOF_Z2] = -mat->mass[GD_DOF_Z2] * c->environment.gravity;
  s->kfac = mat->mesh_stiffness_normal_factor;
  s->cm = mat->mesh_damping;
  s->b = mat->half_backlash;
  s->law.T_low = mat->load_torque0;
  s->law.T_high = (1.0 + c->load.torque_step_ratio) * s->law.T_low;
  /* rigid rolling: w2 = -w1 z1/z2, so that rb1 w1 + rb2 w2 = 0 (its part of p is never formed) */
  gdi_rigid_speeds(c, s->w);
  s->rb[0] = g->gear[0].base_radius;
  s->rb[1] = g->gear[1].base_radius;
  s->J[0] = mat->mass[GD_DOF_THX1];
  s->J[1] = mat->mass[GD_DOF_THX2];
  s->Tm = c->drive.mean_torque;
  s->Tf = c->drive.floating_torque;
  s->om = c->drive.frequency;
  s->ripple_n = (double)c->drive.ripple_order;
  s->drive_mode = c->drive.law == GD_DRIVE_TABLE ? DRIVE_TABLE
                  : c->drive.ripple_order > 0    ? DRIVE_ANGLE
                                                 : DRIVE_TIME;
  gdi_model_drive_table(s->m, &s->dtab_t, &s->dtab_T, &s->dtab_n);
  gdi_model_callbacks(s->m, &s->cb_drive, &s->cb_drive_ctx, &s->cb_load, &s->cb_load_ctx);
  if (s->cb_drive) s->drive_mode = DRIVE_HELD;
  s->e_m = c->mesh.ste_mean;
  s->e_r = c->mesh.ste_amplitude;
  s->ord = (double)c->mesh.ste_order;

  /* the load law's thresholds on |thx2'| */
  s->law.sigma2 = s->w[1] < 0.0 ? -1.0 : 1.0;
  s->law.thr_up = c->load.speed_limit_ratio * fabs(s->w[1]);
  s->law.thr_down = (c->load.speed_limit_ratio - c->load.hysteresis_ratio) * fabs(s->w[1]);
  /* the constant law is the relay that never switches: its one level is T2(0) and no finite
     speed crosses its thresholds, so the step and the events run as they do for the relay;
     the smooth laws (pi, quadratic) are that relay too, their torque set before each sub-step
     (sim.c, doc/theory.md §6.2) */
  s->law.T0 = s->law.T_low;
  s->law.smooth = c->load.law == GD_LOAD_PI          ? SMOOTH_PI
                  : c->load.law == GD_LOAD_QUADRATIC ? SMOOTH_QUADRATIC
                                                     : SMOOTH_NONE;
  if (s->law.smooth == SMOOTH_PI) {
    /* auto gains: the rigid drivetrain's speed loop, J_eq e' = -kp e - ki int e with the
       inertia referred to gear 2, as a second-order system of 1 Hz and damping ratio 0.7,
       far below the supports' and the mesh's modes */
    const double rr = s->rb[1] / s->rb[0];
    const double Jeq = mat->mass[GD_DOF_THX2] + mat->mass[GD_DOF_THX1] * rr * rr;
    const double wn = 2.0 * M_PI * PI_AUTO_BANDWIDTH_HZ;
    s->law.kp = GD_IS_AUTO(c->load.kp) ? 2.0 * PI_AUTO_DAMPING * wn * Jeq : c->load.kp;
    s->law.ki = GD_IS_AUTO(c->load.ki) ? wn * wn * Jeq : c->load.ki;
    s->law.target = c->load.speed_target_ratio * fabs(s->w[1]);
    s->law.T_min = c->load.torque_min;
    s->law.T_max = GD_IS_AUTO(c->load.torque_max) ? 2.0 * s->law.T0 : c->load.torque_max;
  }
  if (s->law.smooth == SMOOTH_QUADRATIC)
    s->law.kq = GD_IS_AUTO(c->load.k_quadratic) ? s->law.T0 / (s->w[1] * s->w[1])
                                                : c->load.k_quadratic;
  /* callbacks: evaluated at each sub-step's start before the case's smooth law, if any; a
     load callback is a smooth law that replaces the case's */
  if (s->cb_drive || s->cb_load) {
    s->cb_law = s->cb_load ? SMOOTH_NONE : s->law.smooth;
    s->law.smooth = SMOOTH_CALLBACK;
  }
  if (c->load.law != GD_LOAD_RELAY || s->cb_load) {
    s->law.T_high = s->law.T_low;
    s->law.thr_up = DBL_MAX;
    s->law.thr_down = -DBL_MAX;
  }
  /* Filippov's sliding needs one switching surface: without a band (thr_down = thr_up) */
  s->law.filippov = c->load.sliding == GD_SLIDING_FILIPPOV && s->law.thr_down == s->law.thr_up &&
                    s->law.T_high != s->law.T_low;
  s->law.v_slide = s->law.sigma2 * s->law.thr_up - s->w[1];

  s->ste_d1 = fabs(s->e_r) * s->ord;
  s->ste_d2 = fabs(s->e_r) * s->ord * s->ord;
}

void gdi_mesh_at(const gd_sim *s, double t, const double *q, const double *v, mesh_eval *me) {
  time_ctx c;
  ctx_make(s, NULL, t, grid_index(s, t), q[GD_DOF_THX1], &c);
  mesh_eval_ctx(s, &c, q, v, me);
}

void gdi_residual(const gd_sim *s, double t, const double *q, const double *v, const double *a,
                  double T2, double *r, mesh_eval *me) {
  gdi_mesh_at(s, t, q, v, me);
  residual_r(s, me->T1, T2, q, v, a, me, r);
}

void gdi_eom_accel(const gd_sim *s, double t, const double *q, const double *v, double T2,
                   double *a) {
  mesh_eval me;
  double f[GD_NDOF], zero[GD_NDOF] = {0};
  gdi_residual(s, t, q, v, zero, T2, f, &me);
  for (int i = 0; i < GD_NDOF; i++) a[i] = f[i] / s->M[i];
}

/* the initial state of the case: rest (doc/theory.md §7) or static equilibrium */
void gdi_initial_state(const gd_sim *s, double T2, double *q, double *v, double *a,
                       int *contact) {
  memset(q, 0, GD_NDOF * sizeof *q);
  memset(v, 0, GD_NDOF * sizeof *v);
  double e0 = s->e_m; /* theta1(0) = 0: sin term vanishes */
  if (s->init == GD_INITIAL_STATIC) {
    /* static equations K q + f V = F with phi1 = 0: the thx2 row gives the mesh force
       f = T2(0) / V_thx2; every supported DOF then follows from its own row, and phi2 from p
       by the inverse of h on the side of f */
    double f = T2 / s->V[GD_DOF_THX2];
    double vq = 0.0;
    for (int i = 0; i < GD_NDOF; i++) {
      if (i == GD_DOF_THX1 || i == GD_DOF_THX2) continue;
      q[i] = (s->F0[i] - f * s->V[i]) / s->K[i];
      vq += s->V[i] * q[i];
    }
    double k0 = s->kfac * gd_mesh_stiffness(s->mesh, 0.0);
    double hh = f / k0;
    double p = hh > 0.0 ? hh + s->b : (hh < 0.0 ? hh - s->b : 0.0);
    q[GD_DOF_THX2] = (p + e0 - vq) / s->V[GD_DOF_THX2];
  } else {
    /* rest: p(0) = 0, the centre of the gap with backlash */
    q[GD_DOF_THX2] = e0 / s->V[GD_DOF_THX2];
  }
  mesh_eval me;
  gdi_mesh_at(s, 0.0, q, v, &me);
  *contact = contact_state(s, me.p);
  gdi_eom_accel(s, 0.0, q, v, T2, a);
}

/* the inline table: the mesh's own interpolant (gdi_mesh_interpolant: node values and, for a
   cubic, the periodic spline's second derivatives) turned into each interval's power form.
   On [i, i + 1]: k = a k_i + b k_i+1 + ((a^3 - a) k2_i + (b^3 - b) k2_i+1) step^2 / 6 with
   a = 1 - b, in powers of b; zero second derivatives give the linear interpolant (spur
   tables jump). Fewer than 4 positions: TABLE_DIRECT, gd_mesh_stiffness itself. Also the
   bound k2max on kfac |k''| for the step's acceptance by a bound: the cubic's (linear in b on
   each interval, so at its ends: c2, c2 + 3 c3 as k'' step^2 / 2); the linear table's is 0
   when it is constant, else +inf (its kinks): no bound */
int gdi_table_build(gd_sim *s, double period) {
  size_t n = gd_mesh_positions(s->mesh);
  s->tab_mode = TABLE_DIRECT;
  s->k2max = GD_INF;
  s->tab_period = period;
  s->tab_iperiod = 1.0 / period;
  if (n < 4) return GD_OK;
  s->tab_c = calloc(n, sizeof *s->tab_c);
  if (!s->tab_c) return GD_ENOMEM;
  const double *k = NULL, *k2 = NULL;
  const int cubic = gdi_mesh_interpolant(s->mesh, &k, &k2);
  s->tab_n = n;
  s->tab_mask = (n & (n - 1)) == 0 ? (long long)n - 1 : 0;
  double step = period / (double)n;
  s->tab_istep = 1.0 / step;
  const double h6 = step * step / 6.0;
  int flat = 1;
  for (size_t i = 0; i < n; i++) {
    double *c = s->tab_c[i];
    c[0] = k[i];
    if (cubic) {
      c[1] = (k[i + 1] - k[i]) - (2.0 * k2[i] + k2[i + 1]) * h6;
      c[2] = 3.0 * k2[i] * h6;
      c[3] = (k2[i + 1] - k2[i]) * h6;
    } else {
      c[1] = k[i + 1] - k[i];
      c[2] = 0.0;
      c[3] = 0.0;
      flat = flat && c[1] == 0.0;
    }
  }
  s->tab_mode = cubic ? TABLE_CUBIC : TABLE_LINEAR;
  if (cubic) {
    double m2 = 0.0;
    for (size_t i = 0; i < n; i++)
      m2 = fmax(m2, fmax(fabs(2.0 * s->tab_c[i][2]),
                         fabs(2.0 * s->tab_c[i][2] + 6.0 * s->tab_c[i][3])));
    s->k2max = s->kfac * m2 * s->tab_istep * s->tab_istep;
  } else if (flat) {
    s->k2max = 0.0;
  }
  return GD_OK;
}
