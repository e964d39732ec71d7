/* SPDX-License-Identifier: GPL-3.0-or-later */
/* forces.h: the equations of motion of the 12-DOF model in one place (doc/theory.md §3-4),
     M a + C v + G(v) + K q + f_m V = F0 + T1(t) e_thx1 + T2 e_thx2,
   and the derivatives that the Newton step needs. The terms:
     supports      diagonal C and K (K q + C v);
     mesh          f_m = k h(p) + c_m p' [contact], p = V.q - e(theta1), h(p) with three
                   branches (drive side, gap, back side) and k = kfac k_m(w1 t + phi1)
                   (mesh_finish);
     gravity       F0 (the z rows);
     gyroscopic    G(v): +J W thz' in row thy, -J W thy' in row thz, W the absolute spin;
     drive torque  T1 = Tm + Tf (1 - cos om t) (drive_torque);
     load torque   T2 from the load law (load_law: a relay with hysteresis on the driven
                   speed) or the open-loop schedule;
   the derivatives: k_eff along V V^T (force_keff), the coupling through theta1 by dk/dtheta
   and de/dtheta (force_theta_coupling). residual_r is the full residual; the Newmark step's
   further corrections, the event functions, the accelerations and the initial state use
   these definitions. The step's fast path (newmark.c) keeps specialised forms of them (the
   residual by differences and its bound, doc/theory.md §5.1), which test_forces.c checks
   against these. The hot pieces are inline here; forces.c has the rest. */
#ifndef GEARDYN_SRC_DYNAMICS_FORCES_H_
#define GEARDYN_SRC_DYNAMICS_FORCES_H_

#include "dynamics.h"

/* |ord (phi1 - reference)| below which the STE's slow phase comes from its Taylor series about
   the reference: terms to d^5 (sin) and d^4 (cos) leave d^7/5040, d^6/720 < 1.4e-21 */
static const double STE_SLOW_RADIUS = 1e-3;

/* Taylor coefficients as products (no division in the step) */
static const double INV6 = 1.0 / 6.0, INV12 = 1.0 / 12.0, INV20 = 1.0 / 20.0;


/* the contact side: the branch of h(p) (b > 0 only; without backlash always drive side) */
typedef enum contact_side { SIDE_BACK = -1, SIDE_GAP = 0, SIDE_DRIVE = 1 } contact_side;

static inline int contact_state(const gd_sim *s, double p) {
  if (s->b <= 0.0) return SIDE_DRIVE;
  return p > s->b ? SIDE_DRIVE : (p < -s->b ? SIDE_BACK : SIDE_GAP);
}

/* ---------------------------------------------------------------- drive and load torques */

/* the drive torque from cos(om t) (on the grid from the phase table, else directly) */
static inline double drive_torque_cos(const gd_sim *s, double cos_omt) {
  return s->Tm + s->Tf * (1.0 - cos_omt);
}

static inline double drive_torque_direct(const gd_sim *s, double t) {
  return drive_torque_cos(s, cos(s->om * t));
}

/* the drive torque of a ripple of order n at gear 1's absolute angle theta1 (the step's
   predicted one: its error, of the order of the step's local error, moves T1 by T_f n times
   it), a drive callback's held torque, or drive.table at t (mut: the mutable sim, whose
   lookup hint it keeps) */
static inline double drive_torque_state(const gd_sim *s, gd_sim *mut, double t, double theta1) {
  if (s->drive_mode == DRIVE_ANGLE) return drive_torque_cos(s, cos(s->ripple_n * theta1));
  if (s->drive_mode == DRIVE_HELD) return s->st.T1;
  return gdi_table_linear(s->dtab_t, s->dtab_T, s->dtab_n, t, mut ? &mut->dtab_hint : NULL);
}

/* the load law's interface: the measured speed, the crossing test at a step end, the
   threshold a step crosses, the torque at each level, and the level of a given torque */
static inline double load_speed(const gd_sim *s, double dthx2) {
  return s->law.sigma2 * (s->w[1] + dthx2);
}
/* the speed sp beyond the threshold of the level high: the law switches */
static inline int load_crosses(const load_law *L, int high, double sp) {
  return high ? sp < L->thr_down : sp > L->thr_up;
}
/* sp at or beyond that threshold (a step that starts there switches at once) */
static inline int load_reached(const load_law *L, int high, double sp) {
  return high ? sp <= L->thr_down : sp >= L->thr_up;
}
static inline double load_threshold(const load_law *L, int high) {
  return high ? L->thr_down : L->thr_up;
}
static inline double load_torque(const load_law *L, int high) {
  return high ? L->T_high : L->T_low;
}
static inline int load_level_of(const load_law *L, double T2) { return T2 > L->T_low ? 1 : 0; }

/* the Filippov law (doc/theory.md §6.1). T2 that balances thx2's row at (q, v, a) with the
   mesh force me->fm: M a + C v + K q + fm V - F0 = T2 there; in a sliding step, whose thx2
   acceleration is fixed, the equivalent torque */
static inline double load_equivalent(const gd_sim *s, const double *q, const double *v,
                                     const double *a, const mesh_eval *me) {
  const int i = GD_DOF_THX2;
  return s->M[i] * a[i] + s->C[i] * v[i] + s->K[i] * q[i] + me->fm * s->V[i] - s->F0[i];
}
/* the rate of the driven speed under the torque T, from the state's acceleration a2 at the
   torque T2 in effect (M is diagonal: only thx2's acceleration depends on T2) */
static inline double load_speed_rate(const gd_sim *s, double a2, double T2, double T) {
  return s->law.sigma2 * (a2 + (T - T2) * s->iM2);
}
/* the sliding condition at the threshold: both one-sided rates point at it, the speed rises
   under the low torque and falls under the high one */
static inline int load_slides(const gd_sim *s, double a2, double T2) {
  return load_speed_rate(s, a2, T2, s->law.T_low) > 0.0 &&
         load_speed_rate(s, a2, T2, s->law.T_high) < 0.0;
}
/* the equivalent torque leaves [T_low, T_high]: sliding ends */
static inline int load_slide_leaves(const load_law *L, double Teq) {
  return !(Teq >= L->T_low && Teq <= L->T_high);
}

/* ---------------------------------------------------------------- the time context */

/* what depends on time alone, computed once per (sub)step: the k_m phase of the rigid rolling
   (w1 t mod period), the STE phase (order w1 t mod 2 pi) with sin/cos at an anchor phi1, T1 */
typedef struct time_ctx {
  double t, xw, uw, y, phi_a, s_a, c_a, T1; /* xw = w1 t, uw = xw / table step, y = order w1 t
                                                 (none reduced) */
} time_ctx;


/* the time context at t (grid index n or -1). On the grid the drive and STE fast phases come
   from their block tables; the STE slow phase ord phi_anchor from the reference in st (when
   mutable: mut is s itself) by its Taylor series. Off the grid, or from const callers
   (mut = NULL), sin/cos directly, and the tables' caches are only read. */
static inline __attribute__((always_inline)) void ctx_make(const gd_sim *s, gd_sim *mut, double t, long long n, double phi_anchor,
                     time_ctx *c) {
  c->t = t;
  double x = s->w[0] * t;
  c->xw = x;
  c->uw = x * s->tab_istep;
  if (__builtin_expect(s->drive_mode == DRIVE_TIME, 1)) {
    if (n >= 0) {
      double co, si;
      grid_trig_at(mut ? &mut->drive : NULL, &s->drive, n, s->dt, &co, &si);
      c->T1 = drive_torque_cos(s, co);
    } else {
      c->T1 = drive_torque_direct(s, t);
    }
  } else {
    c->T1 = drive_torque_state(s, mut, t, x + phi_anchor);
  }
  c->phi_a = phi_anchor;
  c->y = s->ord * x;
  c->s_a = 0.0;
  c->c_a = 1.0;
  if (s->e_r == 0.0) return;
  double slow = s->ord * phi_anchor;
  if (n >= 0 && mut) {
    /* fast phase from the table, slow phase about its reference, then the angle sum */
    double fc, fs;
    grid_trig_at(&mut->ste, &s->ste, n, s->dt, &fc, &fs);
    sim_dyn *st = &mut->st;
    double d = slow - st->ste_ref;
    if (!st->ste_set || !(fabs(d) <= STE_SLOW_RADIUS)) {
      st->ste_ref = slow;
      st->ste_rs = sin(slow);
      st->ste_rc = cos(slow);
      st->ste_set = 1;
      d = 0.0;
    }
    double d2 = d * d;
    double sd = d * (1.0 - d2 * INV6 * (1.0 - d2 * INV20));
    double cd2 = 1.0 - 0.5 * d2 * (1.0 - d2 * INV12);
    double ss = st->ste_rs * cd2 + st->ste_rc * sd;
    double sc = st->ste_rc * cd2 - st->ste_rs * sd;
    c->s_a = fs * sc + fc * ss;
    c->c_a = fc * sc - fs * ss;
  } else {
    double ang = reduce_2pi(c->y) + slow;
    c->s_a = sin(ang);
    c->c_a = cos(ang);
  }
}

/* ---------------------------------------------------------------- the mesh force */


/* p, h(p), k and the mesh force with the time context c, from V.q and V.v (vq, vv) and the
   gear-1 angle and rate (phi1, dphi1) */
static inline __attribute__((always_inline)) void mesh_finish(const gd_sim *restrict s, const time_ctx *restrict c, double phi1,
                               kpos kp, double dphi1, double vq, double vv,
                               mesh_eval *restrict me) {
  if (s->tab_mode != TABLE_DIRECT) {
    /* k_m at its table position kp (of w1 t + phi1, from kpos_at or a step within it) */
    me->k_t = table_at(s, kp);
  } else {
    /* k_m phase w1 t + phi1 reduced modulo the mesh period (within a few ulp of w1 t: ~5e-12
       rad at 100 s); the large absolute angle enters only this reduction */
    double x = c->xw + phi1;
    x -= s->tab_period * fast_floor(x * s->tab_iperiod);
    if (!(x >= 0.0)) x = 0.0;
    if (x >= s->tab_period) x = 0.0;
    me->k_t = gd_mesh_stiffness(s->mesh, x);
  }
  me->k = s->kfac * me->k_t;
  /* STE on the absolute angle of gear 1, e = e_m + e_r sin(order theta1); near the anchor the
     sine comes from its Taylor series in d = order (phi1 - anchor) (|d| < 1e-4: error d^4/24) */
  double e = s->e_m, ed = 0.0, ep = 0.0;
  if (s->e_r != 0.0) {
    double d = s->ord * (phi1 - c->phi_a), sn, cs;
    if (d == 0.0) {
      /* at the anchor itself (the predictor): its sine and cosine */
      sn = c->s_a;
      cs = c->c_a;
    } else if (fabs(d) < 1e-4) {
      double d2 = 0.5 * d * d, d3 = d * (1.0 - d * d * INV6);
      sn = c->s_a * (1.0 - d2) + c->c_a * d3;
      cs = c->c_a * (1.0 - d2) - c->s_a * d3;
    } else {
      double ang = reduce_2pi(c->y) + s->ord * phi1;
      sn = sin(ang);
      cs = cos(ang);
    }
    e += s->e_r * sn;
    ep = s->e_r * s->ord * cs;
    ed = ep * (s->w[0] + dphi1);
  }
  me->e = e;
  me->ed = ed;
  me->ep = ep;
  me->p = vq - e;
  me->pd = vv - ed;
  /* backlash function eq. (15); b = 0 is two-sided contact, h = p */
  if (s->b <= 0.0) {
    me->h = me->p;
    me->hp = 1.0;
    me->branch = SIDE_DRIVE;
    me->on = 1;
  } else if (me->p > s->b) {
    me->h = me->p - s->b;
    me->hp = 1.0;
    me->branch = SIDE_DRIVE;
    me->on = 1;
  } else if (me->p < -s->b) {
    me->h = me->p + s->b;
    me->hp = 1.0;
    me->branch = SIDE_BACK;
    me->on = 1;
  } else {
    me->h = 0.0;
    me->hp = 0.0;
    me->branch = SIDE_GAP;
    me->on = 0;
  }
  me->fm = me->k * me->h + (me->on ? s->cm * me->pd : 0.0);
  me->T1 = c->T1;
}

/* V.x in two interleaved partial sums */
static inline double vdot(const double *restrict V, const double *restrict x) {
  double s0 = 0.0, s1 = 0.0;
  for (int i = 0; i < GD_NDOF; i += 2) {
    s0 += V[i] * x[i];
    s1 += V[i + 1] * x[i + 1];
  }
  return s0 + s1;
}

static inline void mesh_eval_ctx(const gd_sim *restrict s, const time_ctx *restrict c,
                                 const double *restrict q, const double *restrict v,
                                 mesh_eval *restrict me) {
  /* the table position of w1 t + phi1 in steps: within a few ulp of w1 t (~3e-12 rad at 100 s);
     the large absolute angle enters only this product and the floor */
  kpos kp = {0, 0.0};
  if (s->tab_mode != TABLE_DIRECT) kp = kpos_at(s, c->uw + q[GD_DOF_THX1] * s->tab_istep);
  mesh_finish(s, c, q[GD_DOF_THX1], kp, v[GD_DOF_THX1], vdot(s->V, q), vdot(s->V, v), me);
}

/* h(p) on the branch side extended beyond its interval (h is linear on each branch): the
   force's linearisation when an iterate changes branch */
static inline double force_h_branch(const gd_sim *s, int side, double p) {
  return side == SIDE_GAP ? 0.0 : (s->b <= 0.0 ? p : (side > 0 ? p - s->b : p + s->b));
}

/* k_eff of the Newton Jacobian along V V^T for a step with coefficients c1 = h/2, c2 = h^2/4:
   d f_m / d a = h^2/4 k h'(p) + h/2 c_m [contact] */
static inline double force_keff(const gd_sim *s, double c1, double c2, double k, double hp,
                                int on) {
  return c2 * k * hp + (on ? c1 * s->cm : 0.0);
}

/* the mesh force's dependence on the end acceleration of th_x1 through k_m and the STE (the
   rank-one term V e_thx1^T of the Jacobian): h^2/4 (h dk/dtheta - k h' de/dtheta) - h/2 c_m
   de/dtheta [contact], with h = h(p), kth = dk/dtheta, ep = de/dtheta */
static inline double force_theta_coupling(const gd_sim *s, double c1, double c2, double h,
                                          double kth, double k, double hp, double ep, int on) {
  return c2 * (h * kth - k * hp * ep) - (on ? c1 * s->cm * ep : 0.0);
}

/* ---------------------------------------------------------------- the residual */

/* minus the residual, -(M a + C v + G(v) + K q + fm V - F(t, T2)), into r */
static inline void residual_r(const gd_sim *restrict s, double T1, double T2,
                              const double *restrict q, const double *restrict v,
                              const double *restrict a, const mesh_eval *restrict me,
                              double *restrict r) {
  const double fm = me->fm;
  for (int i = 0; i < GD_NDOF; i++) r[i] = s->C[i] * v[i] + s->K[i] * q[i] + fm * s->V[i] - s->F0[i];
  /* gyroscopic terms with the absolute spin rate: +J W thz' in row thy, -J W thy' in row thz */
  for (int g = 0; g < 2; g++) {
    int o = 6 * g;
    double jw = s->J[g] * (s->w[g] + v[o + 5]);
    r[o + 3] += jw * v[o + 4];
    r[o + 4] -= jw * v[o + 3];
  }
  r[GD_DOF_THX1] -= T1;
  r[GD_DOF_THX2] -= T2;
  for (int i = 0; i < GD_NDOF; i++) r[i] = -(r[i] + s->M[i] * a[i]);
}

/* weighted max norm of r (NaN-propagating) */
static inline double rnorm(const gd_sim *restrict s, const double *restrict r) {
  double rn = 0.0;
  for (int i = 0; i < GD_NDOF; i++) {
    double x = fabs(r[i]) * s->rscale[i];
    if (!(x <= rn)) rn = x; /* also catches NaN */
  }
  return rn;
}

/* ---------------------------------------------------------------- forces.c */

/* the constants of the equations of motion from the case, its geometry and the model's
   matrices: M, C, K, V, F0, the mesh's factor, damping and half backlash, the rigid rolling,
   the drive torque, the STE, the load law */
void gdi_forces_init(gd_sim *s, const gd_case *c, const gd_geometry *g,
                     const gd_model_matrices *mat);

/* the mesh at any instant (off the hot path; no phase cache is touched) */
void gdi_mesh_at(const gd_sim *s, double t, const double *q, const double *v, mesh_eval *me);

/* minus the residual of the equations of motion at (t, q, v, a) and load T2, into r; the
   mesh's values into *me */
void gdi_residual(const gd_sim *s, double t, const double *q, const double *v, const double *a,
                  double T2, double *r, mesh_eval *me);

/* accelerations from the equations of motion at (t, q, v) */
void gdi_eom_accel(const gd_sim *s, double t, const double *q, const double *v, double T2,
                   double *a);

/* the initial q, v (rest, or static equilibrium with phi1 = 0) at load T2, its a from the
   equations of motion, and the contact side there */
void gdi_initial_state(const gd_sim *s, double T2, double *q, double *v, double *a,
                       int *contact);

/* the inline k_m table from the mesh's own interpolant (GD_OK or GD_ENOMEM) */
int gdi_table_build(gd_sim *s, double period);

#endif
