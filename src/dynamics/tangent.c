/* SPDX-License-Identifier: GPL-3.0-or-later */
/* tangent.c: the sensitivity of the state to its start and to parameters through the Newmark
   sub-steps of gd_sim_step (doc/theory.md, "The gear pair's flow and its sensitivity").
   The sim steps as it always does; after each nominal step the accepted sub-steps' ends
   (gdi_sim_last_points) are read and the sensitivity is carried through each sub-step with
   that step's linearisation at its converged end. Per sub-step one O(n) solve per column:
   the Jacobian J_a = M + h/2 (C + G_v) + h^2/4 K + V w^T is diagonal but for the two 3x3
   gyroscopic blocks of the tilts (block triangular: the th_x row is diagonal) plus the
   rank-one mesh term, solved by Sherman-Morrison as the step's own Newton solve (newmark.c),
   here with the full linearisation (the theta1 coupling through k_m, e, e' included). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "forces.h"
#include "tangent.h"

enum { NQ = GD_NDOF, NS = 2 * GD_NDOF };

/* the linearisation of the residual R = M a + C v + G(v) + K q + f_m V - F at one state:
     R_q = K + V (kh V + alpha e5)^T,
     R_v = C + G_v + V (cmo V + beta e5)^T,
     R_t = w1 alpha V - T1'(t) e5,
   with kh = k h'(p), cmo = c_m [contact], alpha = d f_m / d theta1 = h dk/dtheta - k h'
   de/dtheta - c_m [contact] e''(theta1) (w1 + phi1'), beta = -c_m [contact] de/dtheta, and
   G_v the gyroscopic terms' derivative (rows thy, thz of each gear: columns thz, thy and th_x) */
typedef struct lin {
  double kh, cmo, alpha, beta, ep, dT1;
  double W[2];          /* the absolute spin rates w_g + thx_g' */
  double vt[2][2];      /* the tilt rates (thy', thz') per gear */
} lin;

/* dk/dtheta of gd_mesh_stiffness itself (TABLE_DIRECT) at the reduced phase x: a central
   difference over 1e-6 of the mesh period, wrapped into the period */
static double kth_direct(const gd_sim *s, double x) {
  const double P = s->tab_period, d = 1e-6 * P;
  double xp = x + d, xm = x - d;
  if (xp >= P) xp -= P;
  if (xm < 0.0) xm += P;
  return s->kfac * (gd_mesh_stiffness(s->mesh, xp) - gd_mesh_stiffness(s->mesh, xm)) / (2.0 * d);
}

/* the linearisation at (t, q, v) in the branch of h(p) that p lies in; *p the mesh
   displacement there */
static void lin_at(const gd_sim *s, double t, const double *q, const double *v, lin *L,
                   double *p) {
  time_ctx c;
  ctx_make(s, NULL, t, grid_index(s, t), q[GD_DOF_THX1], &c);
  mesh_eval me;
  mesh_eval_ctx(s, &c, q, v, &me);
  double kth;
  if (s->tab_mode != TABLE_DIRECT) {
    kth = s->kfac * table_slope(s, kpos_at(s, c.uw + q[GD_DOF_THX1] * s->tab_istep));
  } else {
    double x = c.xw + q[GD_DOF_THX1];
    x -= s->tab_period * fast_floor(x * s->tab_iperiod);
    if (!(x >= 0.0) || x >= s->tab_period) x = 0.0;
    kth = kth_direct(s, x);
  }
  const double W1 = s->w[0] + v[GD_DOF_THX1];
  const double epp = -s->ord * s->ord * (me.e - s->e_m); /* e'' of e_m + e_r sin(n theta) */
  L->kh = me.k * me.hp;
  L->cmo = me.on ? s->cm : 0.0;
  L->ep = me.ep;
  L->alpha = kth * me.h - me.k * me.hp * me.ep - L->cmo * epp * W1;
  L->beta = -L->cmo * me.ep;
  L->dT1 = s->Tf * s->om * sin(s->om * t);
  for (int g = 0; g < 2; g++) {
    L->W[g] = s->w[g] + v[6 * g + 5];
    L->vt[g][0] = v[6 * g + 3];
    L->vt[g][1] = v[6 * g + 4];
  }
  *p = me.p;
}

/* out = R_q X + R_v Y */
static void lin_apply(const gd_sim *s, const lin *L, const double *X, const double *Y,
                      double *out) {
  const double f = L->kh * vdot(s->V, X) + L->alpha * X[GD_DOF_THX1] +
                   L->cmo * vdot(s->V, Y) + L->beta * Y[GD_DOF_THX1];
  for (int i = 0; i < NQ; i++) out[i] = s->K[i] * X[i] + s->C[i] * Y[i] + f * s->V[i];
  for (int g = 0; g < 2; g++) {
    const int o = 6 * g;
    const double J = s->J[g];
    out[o + 3] += J * (L->W[g] * Y[o + 4] + L->vt[g][1] * Y[o + 5]);
    out[o + 4] -= J * (L->W[g] * Y[o + 3] + L->vt[g][0] * Y[o + 5]);
  }
}

/* J_a of a step h = 2 c1 at the linearisation L, factored: the diagonal D = M + c1 C + c2 K,
   the tilt blocks, u = B^-1 V and the rank-one term w = kap V + mu e5 */
typedef struct jsolve {
  double c1;
  double D[NQ], iD[NQ];
  double gy[2];    /* c1 J W per gear */
  double cv[2][2]; /* c1 J (thz', thy') per gear: the th_x column of the tilt rows */
  double idet[2];  /* 1 / (D3 D4 + gy^2) */
  double u[NQ];
  double kap, mu, den; /* den = 1 + w.u */
} jsolve;

/* y = B^-1 r: the diagonal rows, then per gear th_x first and the tilts from the 2x2 block */
static void bsolve_full(const jsolve *js, const double *r, double *y) {
  for (int i = 0; i < NQ; i++) y[i] = r[i] * js->iD[i];
  for (int g = 0; g < 2; g++) {
    const int o = 6 * g;
    const double r3 = r[o + 3] - js->cv[g][0] * y[o + 5];
    const double r4 = r[o + 4] + js->cv[g][1] * y[o + 5];
    const double d3 = js->D[o + 3], d4 = js->D[o + 4], gg = js->gy[g];
    y[o + 3] = (d4 * r3 - gg * r4) * js->idet[g];
    y[o + 4] = (gg * r3 + d3 * r4) * js->idet[g];
  }
}

static void jsolve_init(const gd_sim *s, const lin *L, double h, jsolve *js) {
  const double c1 = 0.5 * h, c2 = 0.25 * h * h;
  js->c1 = c1;
  for (int i = 0; i < NQ; i++) {
    js->D[i] = s->M[i] + c1 * s->C[i] + c2 * s->K[i];
    js->iD[i] = 1.0 / js->D[i];
  }
  for (int g = 0; g < 2; g++) {
    const int o = 6 * g;
    js->gy[g] = c1 * s->J[g] * L->W[g];
    js->cv[g][0] = c1 * s->J[g] * L->vt[g][1];
    js->cv[g][1] = c1 * s->J[g] * L->vt[g][0];
    js->idet[g] = 1.0 / (js->D[o + 3] * js->D[o + 4] + js->gy[g] * js->gy[g]);
  }
  bsolve_full(js, s->V, js->u);
  js->kap = c2 * L->kh + c1 * L->cmo;
  js->mu = c2 * L->alpha + c1 * L->beta;
  js->den = 1.0 + js->kap * vdot(s->V, js->u) + js->mu * js->u[GD_DOF_THX1];
}

/* x = J_a^-1 r (Sherman-Morrison) */
static void jsolve_apply(const gd_sim *s, const jsolve *js, const double *r, double *x) {
  double y[NQ];
  bsolve_full(js, r, y);
  const double f = (js->kap * vdot(s->V, y) + js->mu * y[GD_DOF_THX1]) / js->den;
  for (int i = 0; i < NQ; i++) x[i] = y[i] - f * js->u[i];
}

/* t is an end of the dyadic sub-step grid of the nominal step from tn to target (as sim.c's
   sub_end forms them), not a located event */
static int on_subgrid(const gd_sim *s, double t, double tn, double target) {
  if (t == target) return 1;
  const long long k = llround((t - tn) / s->hmin);
  return k >= 1 && k < s->KU && tn + (double)k * s->hmin == t;
}

/* the end acceleration's sensitivity a1 of one column, J_a a1 = -(R_q X + R_v Y + R_p), with
   X = dq0 + h dv0 + c2 da0 + v1 dh and Y = dv0 + c1 da0 + (a0 + a1)/2 dh; X, Y out */
static void step_col(const gd_sim *s, const lin *L, const jsolve *js, double h,
                     const double *v1, const double *ab, const double *dq, const double *dv,
                     const double *da, double dh, const double *Rpj, double *X, double *Y,
                     double *a1) {
  const double c1 = 0.5 * h, c2 = 0.25 * h * h;
  double r[NQ];
  for (int i = 0; i < NQ; i++) {
    X[i] = dq[i] + h * dv[i] + c2 * da[i] + v1[i] * dh;
    Y[i] = dv[i] + c1 * da[i] + ab[i] * dh;
  }
  lin_apply(s, L, X, Y, r);
  for (int i = 0; i < NQ; i++) r[i] = -(r[i] + (Rpj ? Rpj[i] : 0.0));
  jsolve_apply(s, js, r, a1);
}

/* the event's instant as the sim may take it: where the cubic Hermite interpolant of the
   trial sub-step from p0 to tt (rejected for the contact change it holds) reaches p = level.
   The sim takes this estimate when its refinement on the Newmark trajectory fails: with a
   damped mesh, whose force jumps by c_m p' at the boundary, the step's end has no solution
   in either branch for ends just past it, Newton fails there and Brent's refinement stops at
   its first evaluation (events.c, refine). 1 if the instant te is that estimate, with the
   trial end (qt, vt, at) and the interpolant's basis and slope at te */
typedef struct interp_event {
  double tt;                       /* the trial's end time */
  double qt[NQ], vt[NQ], at[NQ];   /* its end */
  double H[4], Hd[4];              /* Hermite basis and its time derivative at te */
  double ep;                       /* de/dtheta at the interpolated state */
} interp_event;

static int interp_instant(gd_sim *s, const hist_point *p0, double te, double tt, double level,
                          interp_event *ie) {
  const gd_sim_stats keep = s->st.stats;
  const unsigned long long more = s->more_calls;
  mesh_eval me;
  /* the trial again (its predictor aside, the same step: the converged end to the Newton
     tolerance); the counters as they were */
  int rc = gdi_newmark(s, p0->t, tt, -1, p0->q, p0->v, p0->a, p0->a, 0, p0->T2, 0, ie->qt,
                       ie->vt, ie->at, &me);
  s->st.stats = keep;
  s->more_calls = more;
  if (rc != GD_OK) return 0;
  const double h = tt - p0->t, sg = (te - p0->t) / h, s2 = sg * sg, s3 = s2 * sg;
  ie->tt = tt;
  ie->H[0] = 2.0 * s3 - 3.0 * s2 + 1.0;
  ie->H[1] = (s3 - 2.0 * s2 + sg) * h;
  ie->H[2] = 3.0 * s2 - 2.0 * s3;
  ie->H[3] = (s3 - s2) * h;
  ie->Hd[0] = (6.0 * s2 - 6.0 * sg) / h;
  ie->Hd[1] = 3.0 * s2 - 4.0 * sg + 1.0;
  ie->Hd[2] = (6.0 * sg - 6.0 * s2) / h;
  ie->Hd[3] = 3.0 * s2 - 2.0 * sg;
  double q[NQ], v[NQ];
  for (int i = 0; i < NQ; i++) {
    q[i] = ie->H[0] * p0->q[i] + ie->H[1] * p0->v[i] + ie->H[2] * ie->qt[i] + ie->H[3] * ie->vt[i];
    v[i] = hermite(p0->v[i], p0->a[i], ie->vt[i], ie->at[i], h, te - p0->t);
  }
  gdi_mesh_at(s, te, q, v, &me);
  ie->ep = me.ep;
  /* the located root on the interpolant: within its 1e-15 s of time (a few 1e-18 m of p)
     where the end of the step to te lies 1e-11 m from the boundary */
  return fabs(me.p - level) <= 1e-11 * s->b;
}

/* the sensitivity through the sub-step p0 -> p1 (its end an event when event; tt the end of
   the piece of the sub-step grid it lies in): S (m columns of dq, dv), Sa (m columns of da),
   dt0 (the start time's sensitivity, m values) updated. With the end time t1 = t0 + h and the
   step q1 = q0 + h v0 + h^2/4 (a0 + a1), v1 = v0 + h/2 (a0 + a1), R(a1, q1, v1, t1) = 0:
     dq1 = X + c2 da1, X = dq0 + h dv0 + c2 da0 + v1 dh,
     dv1 = Y + c1 da1, Y = dv0 + c1 da0 + (a0 + a1)/2 dh,
     J_a da1 = -(R_q X + R_v Y + R_t dt1 + R_p), dh = dt1 - dt0,
   dt1 = 0 at a grid end; at an event the end lies on p = +-b, so that (V - e' e5).dq1 - e'
   w1 dt1 = 0 fixes dt1, or, where the sim took the instant from the trial's interpolant
   (interp_instant), the interpolant's p = +-b with the trial end's sensitivity does. This is
   the discrete form of the saltation: the event time's dependence enters the step's map, so
   that a field that jumps at the event (the mesh damping switched off in the gap) is carried
   with it */
static void substep(gd_sim *s, const hist_point *p0, const hist_point *p1, int event,
                    double tt, int m, double *S, double *Sa, double *dt0, const double *Rp) {
  const double h = p1->t - p0->t, c1 = 0.5 * h, c2 = 0.25 * h * h;
  lin L;
  double p;
  lin_at(s, p1->t, p1->q, p1->v, &L, &p);
  jsolve js;
  jsolve_init(s, &L, h, &js);
  double ab[NQ], r[NQ], zq[NQ] = {0}, zv[NQ] = {0}, za[NQ] = {0}, den = 0.0;
  for (int i = 0; i < NQ; i++) ab[i] = 0.5 * (p0->a[i] + p1->a[i]);
  /* the interpolant's instant: the trial's linearisation at its end */
  static const interp_event none = {0};
  interp_event ie = none;
  lin Lt = {0};
  jsolve jt = {0};
  double abt[NQ] = {0}, qdH[NQ] = {0};
  int interp = 0, pred = 0;
  double vpr[NQ] = {0}, ep_pr = 0.0;
  if (event) {
    /* the end's dependence on its time: X = v1, Y = (a0 + a1)/2 per unit dt1, with R_t */
    lin_apply(s, &L, p1->v, ab, r);
    for (int i = 0; i < NQ; i++) r[i] = -(r[i] + s->w[0] * L.alpha * s->V[i]);
    r[GD_DOF_THX1] += L.dT1;
    jsolve_apply(s, &js, r, za);
    for (int i = 0; i < NQ; i++) {
      zq[i] = p1->v[i] + c2 * za[i];
      zv[i] = ab[i] + c1 * za[i];
    }
    den = vdot(s->V, zq) - L.ep * zq[GD_DOF_THX1] - L.ep * s->w[0];
    const double level = p > 0.0 ? s->b : -s->b;
    /* the end off the boundary: the step's end jumps there as a function of its length (a
       damped mesh), and the located instant is where that jump lies: where the predictor
       (a1 = a0), whose branch the step's first correction is made in, crosses the boundary
       (at the end of contact, where both branches hold a solution just past it), or the
       interpolant's estimate (at its start, where neither does: interp_instant) */
    double qpr[NQ];
    mesh_eval mpr;
    for (int i = 0; i < NQ; i++) {
      qpr[i] = p0->q[i] + h * p0->v[i] + 2.0 * c2 * p0->a[i];
      vpr[i] = p0->v[i] + h * p0->a[i];
    }
    gdi_mesh_at(s, p1->t, qpr, vpr, &mpr);
    const int off = fabs(p - level) > 1e-10 * s->b;
    if (off && fabs(mpr.p - level) <= 1e-11 * s->b) {
      pred = 1;
      ep_pr = mpr.ep;
      den = vdot(s->V, vpr) - ep_pr * vpr[GD_DOF_THX1] - ep_pr * s->w[0];
    } else if (off && tt > p1->t && interp_instant(s, p0, p1->t, tt, level, &ie)) {
      interp = 1;
      double pt;
      lin_at(s, tt, ie.qt, ie.vt, &Lt, &pt);
      jsolve_init(s, &Lt, tt - p0->t, &jt);
      for (int i = 0; i < NQ; i++) {
        abt[i] = 0.5 * (p0->a[i] + ie.at[i]);
        qdH[i] = ie.Hd[0] * p0->q[i] + ie.Hd[1] * p0->v[i] + ie.Hd[2] * ie.qt[i] +
                 ie.Hd[3] * ie.vt[i];
      }
      den = vdot(s->V, qdH) - ie.ep * qdH[GD_DOF_THX1] - ie.ep * s->w[0];
    }
  }
  for (int j = 0; j < m; j++) {
    double *dq = S + (size_t)j * NS, *dv = dq + NQ, *da = Sa + (size_t)j * NQ;
    const double *Rpj = Rp ? Rp + (size_t)j * NQ : NULL;
    double X[NQ], Y[NQ], a1[NQ], te = 0.0;
    if (interp && den != 0.0) {
      /* the trial end's sensitivity, then the interpolant's p at te */
      const double ht = tt - p0->t, c2t = 0.25 * ht * ht, c1t = 0.5 * ht;
      double at[NQ], dqH[NQ];
      step_col(s, &Lt, &jt, ht, ie.vt, abt, dq, dv, da, -dt0[j], Rpj, X, Y, at);
      for (int i = 0; i < NQ; i++)
        dqH[i] = ie.H[0] * dq[i] + ie.H[1] * dv[i] + ie.H[2] * (X[i] + c2t * at[i]) +
                 ie.H[3] * (Y[i] + c1t * at[i]);
      te = dt0[j] - (vdot(s->V, dqH) - ie.ep * dqH[GD_DOF_THX1]) / den;
    }
    if (pred && den != 0.0) {
      /* p of the predictor's q0 + tau v0 + tau^2/2 a0 on the boundary at te = t0 + tau */
      double dp[NQ];
      for (int i = 0; i < NQ; i++) dp[i] = dq[i] + h * dv[i] + 2.0 * c2 * da[i];
      te = (vdot(s->V, vpr) - ep_pr * vpr[GD_DOF_THX1]) * dt0[j];
      te = (te - (vdot(s->V, dp) - ep_pr * dp[GD_DOF_THX1])) / den;
    }
    step_col(s, &L, &js, h, p1->v, ab, dq, dv, da, -dt0[j], Rpj, X, Y, a1);
    for (int i = 0; i < NQ; i++) {
      dq[i] = X[i] + c2 * a1[i];
      dv[i] = Y[i] + c1 * a1[i];
      da[i] = a1[i];
    }
    if (event && !interp && !pred && den != 0.0)
      te = -(vdot(s->V, dq) - L.ep * dq[GD_DOF_THX1]) / den;
    if (event) {
      /* the end at its moving instant: dt1 = te, dh = te - dt0 (X, Y hold -dt0) */
      for (int i = 0; i < NQ; i++) {
        dq[i] += zq[i] * te;
        dv[i] += zv[i] * te;
        da[i] += za[i] * te;
      }
    }
    dt0[j] = event ? te : 0.0;
  }
}

/* the sub-step p0 -> p1 ending on the grid (dt1 = 0), for all columns at once: the
   sensitivity held row by row (B: 3 GD_NDOF rows of m, dq then dv then da; Rr: GD_NDOF rows
   of m or NULL; W: work of 3 GD_NDOF m + m), so that the columns are the inner, vectorised
   loop (in the AVX-512 clone eight at a time; the clones compute the same bits, lane-wise IEEE
   operations without contraction). The same arithmetic as substep's for one column */
GD_HOT_CLONES
static void substep_rows(const gd_sim *s, const hist_point *p0, const hist_point *p1, int m,
                         double *restrict B, double *restrict dt0, const double *restrict Rr,
                         double *restrict W) {
  const size_t M = (size_t)m;
  const double h = p1->t - p0->t, c1 = 0.5 * h, c2 = 0.25 * h * h;
  lin L;
  double p;
  lin_at(s, p1->t, p1->q, p1->v, &L, &p);
  jsolve js;
  jsolve_init(s, &L, h, &js);
  double *restrict X = W, *restrict Y = W + NQ * M, *restrict R = W + 2 * NQ * M;
  double *restrict f = W + 3 * NQ * M;
  for (int i = 0; i < NQ; i++) {
    const double *q = B + i * M, *v = B + (NQ + i) * M, *a = B + (2 * NQ + i) * M;
    double *x = X + i * M, *y = Y + i * M;
    const double v1 = p1->v[i], ab = 0.5 * (p0->a[i] + p1->a[i]);
    for (size_t j = 0; j < M; j++) {
      x[j] = q[j] + h * v[j] + c2 * a[j] - v1 * dt0[j];
      y[j] = v[j] + c1 * a[j] - ab * dt0[j];
    }
  }
  /* the mesh force's change, R_q X + R_v Y less the diagonal and gyroscopic parts */
  {
    const double *x5 = X + GD_DOF_THX1 * M, *y5 = Y + GD_DOF_THX1 * M;
    for (size_t j = 0; j < M; j++) f[j] = L.alpha * x5[j] + L.beta * y5[j];
    for (int i = 0; i < NQ; i++) {
      const double kv = L.kh * s->V[i], cv = L.cmo * s->V[i];
      const double *x = X + i * M, *y = Y + i * M;
      for (size_t j = 0; j < M; j++) f[j] += kv * x[j] + cv * y[j];
    }
  }
  /* -(R_q X + R_v Y + R_p), then y = B^-1 of it: the diagonal rows scaled, the tilt rows from
     their 2x2 blocks after th_x */
  for (int i = 0; i < NQ; i++) {
    const double *x = X + i * M, *y = Y + i * M, *rp = Rr ? Rr + i * M : NULL;
    double *r = R + i * M;
    const double K = s->K[i], C = s->C[i], V = s->V[i];
    for (size_t j = 0; j < M; j++) r[j] = -(K * x[j] + C * y[j] + f[j] * V);
    if (rp)
      for (size_t j = 0; j < M; j++) r[j] -= rp[j];
  }
  for (int g = 0; g < 2; g++) {
    const int o = 6 * g;
    const double J = s->J[g], Wg = L.W[g], t3 = L.vt[g][0], t4 = L.vt[g][1];
    double *r3 = R + (o + 3) * M, *r4 = R + (o + 4) * M;
    const double *y3 = Y + (o + 3) * M, *y4 = Y + (o + 4) * M, *y5 = Y + (o + 5) * M;
    for (size_t j = 0; j < M; j++) {
      r3[j] -= J * (Wg * y4[j] + t4 * y5[j]);
      r4[j] += J * (Wg * y3[j] + t3 * y5[j]);
    }
  }
  for (int i = 0; i < NQ; i++) {
    if (i % 6 == 3 || i % 6 == 4) continue;
    double *r = R + i * M;
    const double d = js.iD[i];
    for (size_t j = 0; j < M; j++) r[j] *= d;
  }
  for (int g = 0; g < 2; g++) {
    const int o = 6 * g;
    double *r3 = R + (o + 3) * M, *r4 = R + (o + 4) * M;
    const double *y5 = R + (o + 5) * M;
    const double d3 = js.D[o + 3], d4 = js.D[o + 4], gg = js.gy[g], id = js.idet[g];
    const double cv0 = js.cv[g][0], cv1 = js.cv[g][1];
    for (size_t j = 0; j < M; j++) {
      const double a3 = r3[j] - cv0 * y5[j], a4 = r4[j] + cv1 * y5[j];
      r3[j] = (d4 * a3 - gg * a4) * id;
      r4[j] = (gg * a3 + d3 * a4) * id;
    }
  }
  /* Sherman-Morrison: a1 = y - u (w.y) / (1 + w.u), and the update */
  {
    const double *y5 = R + GD_DOF_THX1 * M, iden = 1.0 / js.den;
    for (size_t j = 0; j < M; j++) f[j] = js.mu * y5[j];
    for (int i = 0; i < NQ; i++) {
      const double kv = js.kap * s->V[i], *y = R + i * M;
      for (size_t j = 0; j < M; j++) f[j] += kv * y[j];
    }
    for (size_t j = 0; j < M; j++) f[j] *= iden;
  }
  for (int i = 0; i < NQ; i++) {
    double *q = B + i * M, *v = B + (NQ + i) * M, *a = B + (2 * NQ + i) * M;
    const double *x = X + i * M, *y = Y + i * M, *r = R + i * M, u = js.u[i];
    for (size_t j = 0; j < M; j++) {
      const double a1 = r[j] - f[j] * u;
      q[j] = x[j] + c2 * a1;
      v[j] = y[j] + c1 * a1;
      a[j] = a1;
    }
  }
  for (size_t j = 0; j < M; j++) dt0[j] = 0.0;
}

int gdi_tangent_advance(gd_sim *s, double t1, int m, double *S, const double *Rp,
                        gd_error *err) {
  if (!s || !S || m < 1) GD_FAIL(err, GD_EINVAL, "gdi_tangent_advance: bad arguments");
  sim_dyn *st = &s->st;
  /* the sensitivity differentiates the case's laws (dT1/dt of eq. 18, a constant T2); a
     callback's derivatives are unknown */
  if (s->cb_drive || s->cb_load)
    GD_FAIL(err, GD_EINVAL, "the sensitivity (orbit, continue) needs the case's drive and load "
            "laws; a model with a %s torque callback (gd_inputs) has none",
            s->cb_drive ? "drive" : "load");
  if (s->b > 0.0 && s->mode != GD_TRANSITIONS_LOCATE)
    GD_FAIL(err, GD_ERANGE,
            "solver.transitions: the sensitivity through contact events needs them located "
            "(locate), got halve");
  if (grid_index(s, t1) < 0 || !(t1 >= st->t))
    GD_FAIL(err, GD_EINVAL,
            "gdi_tangent_advance: t1 = %.17g s is not a step-grid time at or after t = %.17g s",
            t1, st->t);
  /* the columns as given (S, and Sa for da) for the event sub-steps, and row by row (B) for
     the others */
  const size_t M = (size_t)m;
  double *Sa = malloc(sizeof *Sa * M * (NQ + 1 + 3 * NQ + 3 * NQ + 1 + (Rp ? NQ : 0)));
  if (!Sa) GD_FAIL(err, GD_ENOMEM, "gdi_tangent_advance: out of memory");
  double *dt0 = Sa + M * NQ, *B = dt0 + M, *W = B + 3 * NQ * M;
  double *Rr = Rp ? W + 3 * NQ * M + M : NULL;
  if (Rp)
    for (int i = 0; i < NQ; i++)
      for (size_t j = 0; j < M; j++) Rr[i * M + j] = Rp[j * NQ + i];
  /* the acceleration's sensitivity at the start from the equations of motion there:
     M da = -(R_q dq + R_v dv + R_p) */
  {
    lin L;
    double p, r[NQ];
    lin_at(s, st->t, ST_Q(st), ST_V(st), &L, &p);
    for (int j = 0; j < m; j++) {
      const double *dq = S + (size_t)j * NS;
      lin_apply(s, &L, dq, dq + NQ, r);
      for (int i = 0; i < NQ; i++)
        Sa[(size_t)j * NQ + i] = -(r[i] + (Rp ? Rp[(size_t)j * NQ + i] : 0.0)) / s->M[i];
      dt0[j] = 0.0;
    }
  }
  /* to rows */
  for (size_t j = 0; j < M; j++) {
    for (int i = 0; i < NS; i++) B[i * M + j] = S[j * NS + i];
    for (int i = 0; i < NQ; i++) B[(NS + i) * M + j] = Sa[j * NQ + i];
  }
  gd_sim_stats s0;
  gd_sim_get_stats(s, &s0);
  int rc = GD_OK;
  while (st->t < t1) {
    const double tn = (double)st->n * s->dt, target = (double)(st->n + 1) * s->dt;
    const unsigned long long steps0 = st->stats.steps;
    if ((rc = gd_sim_step(s, err)) != GD_OK) break;
    if (st->stats.load_switches != s0.load_switches ||
        st->stats.filippov_entries != s0.filippov_entries) {
      rc = gdi_fail(err, GD_ERANGE,
                    "load.law: the load torque switched at t = %.9g s: its jump is not "
                    "carried by the sensitivity (load.law: constant has none)",
                    st->last_switch);
      break;
    }
    hist_point tmp[2];
    const hist_point *pts;
    const size_t np = gdi_sim_last_points(s, tmp, &pts);
    if (st->stats.steps - steps0 != np - 1) {
      rc = gdi_fail(err, GD_ERANGE,
                    "gdi_tangent_advance: more sub-steps in the step to t = %.9g s than the "
                    "history keeps",
                    target);
      break;
    }
    for (size_t i = 1; i < np; i++) {
      if (on_subgrid(s, pts[i].t, tn, target)) {
        substep_rows(s, &pts[i - 1], &pts[i], m, B, dt0, Rr, W);
        continue;
      }
      /* an event: column by column, with the end of the piece of the sub-step grid it lies
         in (the next grid end) */
      double tt = target;
      for (size_t k = i; k < np; k++)
        if (on_subgrid(s, pts[k].t, tn, target)) {
          tt = pts[k].t;
          break;
        }
      for (size_t j = 0; j < M; j++) {
        for (int r = 0; r < NS; r++) S[j * NS + r] = B[r * M + j];
        for (int r = 0; r < NQ; r++) Sa[j * NQ + r] = B[(NS + r) * M + j];
      }
      substep(s, &pts[i - 1], &pts[i], 1, tt, m, S, Sa, dt0, Rp);
      for (size_t j = 0; j < M; j++) {
        for (int r = 0; r < NS; r++) B[r * M + j] = S[j * NS + r];
        for (int r = 0; r < NQ; r++) B[(NS + r) * M + j] = Sa[j * NQ + r];
      }
    }
  }
  for (size_t j = 0; j < M; j++)
    for (int i = 0; i < NS; i++) S[j * NS + i] = B[i * M + j];
  free(Sa);
  return rc;
}

int gdi_sim_set_constant_load(gd_sim *s, double T2, gd_error *err) {
  if (!s) GD_FAIL(err, GD_EINVAL, "gdi_sim_set_constant_load: sim is NULL");
  if (gd_model_case(s->m)->load.law != GD_LOAD_CONSTANT)
    GD_FAIL(err, GD_ERANGE, "load.law: a load torque offset needs the constant law");
  if (!isfinite(T2)) GD_FAIL(err, GD_ERANGE, "load torque: must be finite, got %g", T2);
  s->law.T_low = s->law.T_high = T2;
  s->st.T2 = T2;
  return GD_OK;
}

void gdi_sim_rigid_rates(const gd_sim *s, double w[2]) {
  w[0] = s->w[0];
  w[1] = s->w[1];
}
