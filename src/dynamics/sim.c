/* SPDX-License-Identifier: GPL-3.0-or-later */
/* sim.c: Newmark average acceleration with an O(n) Newton step, contact and load events */
/*
 * References: N.M. Newmark, J. Eng. Mech. Div. ASCE 85 (1959) 67-94 (beta = 1/4, gamma = 1/2);
 * A.K. Chopra, Dynamics of Structures, ch. 5 (Newton iterations in Newmark's method);
 * Sherman-Morrison rank-one update (doc/theory.md §5); MODEL.md §5.3 for the events.
 * doc/theory.md §5.1 explains the lean nominal step (predictor, residual by differences, phase
 * tables) and why each shortcut keeps the solution of the same equations.
 */
#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>
#include <gsl/gsl_spline.h>
#include <float.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "gd_internal.h"

enum {
  MAX_NEWTON = 50,        /* Newton iterations per (sub)step before GD_ENOCONV */
  MAX_EVENTS = 64,        /* located events per nominal step (guards sliding modes) */
  HIST_CAP = 512,         /* accepted sub-steps kept for gd_sim_interpolate */
  HIST_ROOM = 128,        /* free slots kept ahead of a nominal step's first point */
  SLIDE_HOLD = 100,       /* nominal steps without a switch that end a sliding episode */
  TRIG_BLOCK = 256,       /* grid steps between exact evaluations of the periodic phases */
  MAX_LEVELS = 31,        /* dyadic sub-step sizes dt / 2^L with a cached Jacobian */
  SNAP_MAGIC = 0x67645333 /* "gdS3": three state buffers */
};

/* The Newmark step in two versions chosen at load time (GCC's function multiversioning, an
   ifunc): x86-64-v4 (AVX-512: 32 vector registers, so fewer of the step's values spill to the
   stack, and wider operations; 6.7 % faster, doc/theory.md §5.1) and the baseline. Both compute the same bits: the
   expressions are IEEE operations lane by lane with contraction off (-ffp-contract=off), and
   every sum has a fixed order. valgrind, which has no AVX-512, gets the baseline */
#define GD_STEP_CLONES GD_HOT_CLONES

/* |ord (phi1 - reference)| below which the STE's slow phase comes from its Taylor series about
   the reference: terms to d^5 (sin) and d^4 (cos) leave d^7/5040, d^6/720 < 1.4e-21 */
static const double STE_SLOW_RADIUS = 1e-3;

/* Taylor coefficients as products (no division in the step) */
static const double INV6 = 1.0 / 6.0, INV12 = 1.0 / 12.0, INV20 = 1.0 / 20.0;

/* pairs of doubles for the 12-vectors of the Newmark step (GCC/Clang vector extension; plain
   IEEE double arithmetic lane by lane, so the results are those of the scalar expressions) */
typedef double v2d __attribute__((vector_size(16)));
static inline v2d ld2(const double *p) {
  v2d x;
  memcpy(&x, p, sizeof x);
  return x;
}
static inline void st2(double *p, v2d x) { memcpy(p, &x, sizeof x); }
static inline v2d bc2(double x) { return (v2d){x, x}; }
static inline double hsum2(v2d x) { return x[0] + x[1]; }

/* one accepted (sub)step end: enough for the cubic Hermite interpolant */
typedef struct hist_point {
  /* the step moves these in 16-byte pairs: 16-byte aligned (in the slots of the calloc'd
     history too, the size being a multiple of 16), so that no access splits a cache line */
  _Alignas(16) double q[GD_NDOF];
  double v[GD_NDOF], a[GD_NDOF]; /* v relative rates */
  double t;
  double T2; /* load torque during the sub-step ending here */
} hist_point;

/* everything that evolves: saved and restored as plain bytes */
typedef struct sim_dyn {
  unsigned magic;
  unsigned size;
  double t;                /* s */
  long long n;             /* index of the nominal grid point at or before t */
  /* the state in three buffers (16-byte aligned, as in hist_point): ic the current (ST_Q,
     ST_V, ST_A; thx: phi and phi', relative to the rigid rolling), ip the start of the last
     accepted sub-step, whose acceleration, with the load jumps since applied, is the
     extrapolating predictor's a_prev (ST_APREV); the third takes the fast path's trial, and
     a commit rotates the indices instead of copying the state */
  _Alignas(16) double bq[3][GD_NDOF];
  double bv[3][GD_NDOF];
  double ba[3][GD_NDOF];
  int ic, ip;
  int fast_last;           /* the last sub-step was the fast path's: its ends are the buffers ip
                              and ic (with the values below), not points of the history */
  double t_start;          /* s, start of the last accepted sub-step */
  double a2_start, a2_end; /* its thx2 accelerations at both ends before the load jumps there */
  double T2_step;          /* N m, the load during it */
  double h_prev;           /* s, length of that sub-step; 0: no predictor history */
  double ste_ref;          /* rad, ord phi1 of the STE slow-phase reference */
  double ste_rs, ste_rc;   /* its sine and cosine; ste_rc = 0 and ste_rs = 0: not set */
  int contact;             /* contact flag: +1, 0, -1 (b > 0 only) */
  int load_high;           /* controller level */
  int sliding;             /* > 0 while the literal law slides on its threshold: switch at
                              sub-step ends; counts down the steps left without a switch */
  int ste_set;             /* the STE reference is valid */
  double T2;               /* N m, load torque in effect */
  double last_switch;      /* s, -1 if none */
  double last_event;       /* s, -1 if none */
  unsigned long long sched_pos;  /* next schedule entry */
  gd_sim_stats stats;
  hist_point last0, last1; /* ends of the last accepted sub-step */
} sim_dyn;

#define ST_Q(st) ((st)->bq[(st)->ic])
#define ST_V(st) ((st)->bv[(st)->ic])
#define ST_A(st) ((st)->ba[(st)->ic])
#define ST_APREV(st) ((st)->ba[(st)->ip])

/* mesh quantities at one instant */
typedef struct mesh_eval {
  double k_t;   /* N/m, transverse table value */
  double k;     /* N/m, in the EOM */
  double p, pd; /* m, m/s */
  double e, ed; /* m, m/s: STE and its rate */
  double ep;    /* m/rad: de/dtheta1 */
  double h;     /* m */
  double hp;    /* h'(p): 1 in contact, 0 in the gap */
  double fm;    /* N, k h + c_m p' [contact] */
  int on;       /* damping active */
  int branch;   /* +1, 0, -1: the branch of h(p) */
  double T1;    /* N m, drive torque at the same instant */
} mesh_eval;

/* sine and cosine of freq * n * dt on the nominal grid: exact values at block starts n0 (a
   multiple of TRIG_BLOCK), the angle-addition formula with a table of freq * j * dt inside */
typedef struct grid_trig {
  double freq;             /* rad/s */
  double tc[TRIG_BLOCK];   /* cos(freq j dt) */
  double ts[TRIG_BLOCK];   /* sin(freq j dt) */
  long long n0;            /* block of the cached start values, -1 none */
  double c0, s0;           /* cos, sin at n0 */
} grid_trig;

/* the Jacobian's inverse diagonal for one step size */
typedef struct jac_level {
  double h;
  double bt[2];      /* the tilt diagonal of B, 1 / ibd, per gear */
  double bd[2][2];   /* the tilt diagonal of B, M + h/2 C + h^2/4 K, per gear (thy, thz) */
  double cj[2], cj2[2]; /* h/2 J and (h/2)^2 J per gear */
  double vu_plain;   /* V.u over the rows without the tilt blocks */
  _Alignas(16) double ibd[GD_NDOF];
  double u[GD_NDOF]; /* ibd V: B^-1 V without the gyroscopic blocks */
  /* per gear pairs (lane g: gear g) for the tilt blocks: u of th_x, the tilt diagonal */
  _Alignas(16) double ux2[2];
  double bd0[2], bd1[2];
} jac_level;

struct gd_sim {
  /* hot constants first, contiguous */
  _Alignas(16) double M[GD_NDOF];
  double C[GD_NDOF], K[GD_NDOF], V[GD_NDOF], F0[GD_NDOF];
  double Vd[GD_NDOF];              /* V with the tilt rows (thy, thz) zeroed */
  double rscale[GD_NDOF];          /* residual weights: 1 for forces, 1/rb for moments */
  double qscale[GD_NDOF];          /* displacement weights: 1 for m, rb for rad */
  double kfac, cm, b, fscale, T20, T2hi;
  double w[2], rb[2], J[2];
  double Tm, Tf, om;
  double e_m, e_r, ord;
  double dt, idt;
  double tolF, tolq;
  double thr_up, thr_down, sigma2; /* controller thresholds on |thx2'| */
  double minsub;                   /* s, shortest sub-step */
  double hmin;                     /* s, dt / 2^maxh */
  long long KU;                    /* nominal step in units of hmin */
  double iM2;                      /* 1 / J2 */
  double vnorm_plain;              /* max |V_i| rscale_i over the rows without gyroscopic terms */
  /* bounds on the second derivatives in the step's acceptance by a bound (newmark): kfac
     max |k_m''| of the cubic table per rad^2 (+inf without one: no bound), e_r ord^2 and
     e_r ord of the STE */
  double k2max, ste_d2, ste_d1;
  _Alignas(16) double vy2[2];      /* V of thy and thz per gear (lane g: gear g) */
  double vz2[2];
  double vnorm_all;                /* max |V_i| rscale_i over all rows */
  int exact_test;                  /* gdi_sim_exact_test: the exact test decides, both counted */
  unsigned long long test_counts[4];
  /* k_m table evaluated here: the mesh's own interpolant as one cubic in the fraction b of
     each interval, k = c0 + c1 b + c2 b^2 + c3 b^3 (power form: a short dependency chain in
     the step), checked against gd_mesh_stiffness at create (tab_mode 0: call it instead) */
  int tab_mode;                    /* 0 call gd_mesh_stiffness, 1 linear, 2 cubic */
  size_t tab_n;
  long long tab_mask;              /* tab_n - 1 when tab_n is a power of two, else 0 */
  double tab_period, tab_iperiod, tab_istep;
  double (*tab_c)[4];              /* tab_n intervals: c0 .. c3 */
  int diff_ok;                     /* the residual by differences may decide convergence */
  int maxh;
  gd_transitions mode;
  gd_initial_state init;
  const gd_mesh *mesh;
  const gd_model *m;
  jac_level lev[MAX_LEVELS];       /* dt / 2^L, L = 0 .. maxh */
  grid_trig drive;                 /* drive torque phase om t */
  grid_trig ste;                   /* STE fast phase ord w1 t */
  /* open-loop load schedule */
  double *sch_t, *sch_l;
  size_t sch_n;
  /* state */
  sim_dyn st;
  _Alignas(16) char out_lead[8];   /* places out.q (after out.t) on a 16-byte boundary */
  gd_state out;                    /* the current state (its q, v, a 16-byte aligned: asserted) */
  mesh_eval out_me;                /* the mesh of the last trial step of gd_sim_step */
  hist_point *hist;
  size_t h0, nh;                   /* the points of the last step: hist[h0 .. h0 + nh - 1] */
  gsl_root_fsolver *root;
};

/* ---------------------------------------------------------------- phases */

static inline int contact_state(const gd_sim *s, double p) {
  if (s->b <= 0.0) return 1;
  return p > s->b ? 1 : (p < -s->b ? -1 : 0);
}

/* floor(y), exact: by the integer conversion where |y| < 2^52, else the library's */
static inline double fast_floor(double y) {
  if (!(fabs(y) < 4.5e15)) return floor(y);
  double f = (double)(long long)y; /* truncation toward zero */
  return f > y ? f - 1.0 : f;
}

/* x - 2 pi floor(x / 2 pi): within a few ulp of x, the reduction used for every phase */
static inline double reduce_2pi(double x) { return x - 2.0 * M_PI * floor(x * (0.5 / M_PI)); }

static void grid_trig_init(grid_trig *g, double freq, double dt) {
  g->freq = freq;
  for (int j = 0; j < TRIG_BLOCK; j++) {
    double ang = freq * ((double)j * dt);
    g->tc[j] = cos(ang);
    g->ts[j] = sin(ang);
  }
  g->n0 = -1;
  g->c0 = 1.0;
  g->s0 = 0.0;
}

/* exact start values of block n0 */
static inline void grid_trig_start(const grid_trig *g, long long n0, double dt, double *c0,
                                   double *s0) {
  double ang = reduce_2pi(g->freq * ((double)n0 * dt));
  *c0 = cos(ang);
  *s0 = sin(ang);
}

/* cos and sin of freq n dt (n >= 0): two roundings from the exact block start and table
   entry, so the error stays a few ulp and does not grow with n; cache is updated if given */
static inline void grid_trig_at(grid_trig *cache, const grid_trig *g, long long n, double dt,
                                double *c, double *sn) {
  long long n0 = n - n % TRIG_BLOCK;
  double c0 = g->c0, s0 = g->s0;
  if (n0 != g->n0) {
    grid_trig_start(g, n0, dt, &c0, &s0);
    if (cache) {
      cache->n0 = n0;
      cache->c0 = c0;
      cache->s0 = s0;
    }
  }
  int j = (int)(n - n0);
  *c = c0 * g->tc[j] - s0 * g->ts[j];
  *sn = s0 * g->tc[j] + c0 * g->ts[j];
}

/* the grid index of t if t is a nominal grid time (n dt exactly), else -1 */
static inline long long grid_index(const gd_sim *s, double t) {
  if (!(t >= 0.0) || t > 9e15 * s->dt) return -1;
  long long n = llround(t * s->idt);
  return (double)n * s->dt == t ? n : -1;
}

/* what depends on time alone, computed once per (sub)step: the k_m phase of the rigid rolling
   (w1 t mod period), the STE phase (order w1 t mod 2 pi) with sin/cos at an anchor phi1, T1 */
typedef struct time_ctx {
  double t, xw, uw, y, phi_a, s_a, c_a, T1; /* xw = w1 t, uw = xw / table step, y = order w1 t
                                                 (none reduced) */
} time_ctx;

static inline double drive_torque_direct(const gd_sim *s, double t) {
  return s->Tm + s->Tf * (1.0 - cos(s->om * t));
}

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
  if (n >= 0) {
    double co, si;
    grid_trig_at(mut ? &mut->drive : NULL, &s->drive, n, s->dt, &co, &si);
    c->T1 = s->Tm + s->Tf * (1.0 - co);
  } else {
    c->T1 = drive_torque_direct(s, t);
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

/* a position in the table: interval i (0 <= i < n) and fraction b in [0, 1] */
typedef struct kpos {
  long i;
  double b;
} kpos;

/* the position of u table steps (any real: the period is n steps) */
static inline kpos kpos_at(const gd_sim *s, double u) {
  double fl = fast_floor(u);
  long long iu = (long long)fl;
  long long n = (long long)s->tab_n;
  kpos kp;
  kp.b = u - fl;
  kp.i = (long)(s->tab_mask ? (iu & s->tab_mask) : ((iu % n) + n) % n);
  return kp;
}

/* k_m at a table position (tab_mode 1 or 2): (c0 + c1 b) + b^2 (c2 + c3 b) */
static inline double table_at(const gd_sim *s, kpos kp) {
  const double *c = s->tab_c[kp.i];
  double b = kp.b;
  return (c[0] + c[1] * b) + (b * b) * (c[2] + c[3] * b);
}

/* dk_m/dtheta at a table position (tab_mode 1 or 2): the derivative of the same cubic */
static inline double table_slope(const gd_sim *s, kpos kp) {
  const double *c = s->tab_c[kp.i];
  double b = kp.b;
  return (c[1] + b * (2.0 * c[2] + 3.0 * b * c[3])) * s->tab_istep;
}

/* k_m at a phase x in [0, tab_period): the mesh's own interpolant, inline */
static inline double table_k(const gd_sim *s, double x) {
  if (s->tab_mode == 0) return gd_mesh_stiffness(s->mesh, x);
  double u = x * s->tab_istep; /* 0 <= u < n + a few ulp */
  long i = (long)u;
  if (i >= (long)s->tab_n) i = (long)s->tab_n - 1;
  kpos kp = {i, u - (double)i};
  return table_at(s, kp);
}

/* the inline table: node values from the mesh's samples, the periodic spline's second
   derivatives from GSL (the periodic cubic through given nodes is unique, so this is the
   mesh's interpolant), turned into each interval's power form; kept only if it reproduces
   gd_mesh_stiffness to 1e-12 at three points per interval, cubic tried first, then linear
   (spur tables jump) */
static int table_build(gd_sim *s, double period) {
  size_t n = gd_mesh_positions(s->mesh);
  s->tab_mode = 0;
  s->k2max = GD_INF; /* no bound until a cubic table is kept */
  s->tab_period = period;
  s->tab_iperiod = 1.0 / period;
  if (n < 4) return GD_OK;
  s->tab_c = calloc(n, sizeof *s->tab_c);
  double *k = calloc(n + 1, sizeof *k), *k2 = calloc(n + 1, sizeof *k2);
  double *x = calloc(n + 1, sizeof *x);
  int rc = GD_OK;
  if (!s->tab_c || !k || !k2 || !x) {
    rc = GD_ENOMEM;
    goto done;
  }
  s->tab_n = n;
  s->tab_mask = (n & (n - 1)) == 0 ? (long long)n - 1 : 0;
  double step = period / (double)n;
  s->tab_istep = 1.0 / step;
  double kmax = 0.0;
  for (size_t i = 0; i < n; i++) {
    gd_mesh_sample smp;
    if (gd_mesh_sample_at(s->mesh, i, &smp) != GD_OK) goto done;
    k[i] = smp.k;
    kmax = fmax(kmax, fabs(smp.k));
  }
  k[n] = k[0];
  for (size_t i = 0; i <= n; i++) x[i] = step * (double)i;
  int have_cubic = 0;
  gsl_spline *sp = gsl_spline_alloc(gsl_interp_cspline_periodic, n + 1);
  gsl_interp_accel *acc = gsl_interp_accel_alloc();
  if (sp && acc && gsl_spline_init(sp, x, k, n + 1) == GSL_SUCCESS) {
    for (size_t i = 0; i <= n; i++) k2[i] = gsl_spline_eval_deriv2(sp, x[i], acc);
    have_cubic = 1;
  }
  gsl_spline_free(sp);
  gsl_interp_accel_free(acc);
  static const double where[3] = {0.125, 0.5, 0.875};
  for (int mode = have_cubic ? 2 : 1; mode >= 1; mode--) {
    /* on [i, i + 1]: k = a k_i + b k_i+1 + ((a^3 - a) k2_i + (b^3 - b) k2_i+1) step^2 / 6 with
       a = 1 - b, in powers of b (zero second derivatives: the linear interpolant) */
    double h6 = mode == 2 ? step * step / 6.0 : 0.0;
    for (size_t i = 0; i < n; i++) {
      s->tab_c[i][0] = k[i];
      s->tab_c[i][1] = (k[i + 1] - k[i]) - (2.0 * k2[i] + k2[i + 1]) * h6;
      s->tab_c[i][2] = 3.0 * k2[i] * h6;
      s->tab_c[i][3] = (k2[i + 1] - k2[i]) * h6;
    }
    s->tab_mode = mode;
    int ok = 1;
    for (size_t i = 0; ok && i < n; i++)
      for (int j = 0; ok && j < 3; j++) {
        double th = ((double)i + where[j]) * step;
        ok = fabs(table_k(s, th) - gd_mesh_stiffness(s->mesh, th)) <= 1e-12 * kmax;
      }
    if (ok) goto done;
  }
  s->tab_mode = 0;
done:
  /* max |k''| of the cubic table: linear in b on each interval, so at its ends (c2, c2 + 3 c3
     as 2 k''/step^2); no bound for the linear table (spur tables jump) or the mesh's own */
  s->k2max = GD_INF;
  if (s->tab_mode == 2) {
    double m2 = 0.0;
    for (size_t i = 0; i < s->tab_n; i++)
      m2 = fmax(m2, fmax(fabs(2.0 * s->tab_c[i][2]), fabs(2.0 * s->tab_c[i][2] + 6.0 * s->tab_c[i][3])));
    s->k2max = s->kfac * m2 * s->tab_istep * s->tab_istep;
  }
  free(k);
  free(k2);
  free(x);
  return rc;
}

/* ---------------------------------------------------------------- mesh and residual */

/* p, h(p), k and the mesh force with the time context c, from V.q and V.v (vq, vv) and the
   gear-1 angle and rate (phi1, dphi1) */
static inline __attribute__((always_inline)) void mesh_finish(const gd_sim *restrict s, const time_ctx *restrict c, double phi1,
                               kpos kp, double dphi1, double vq, double vv,
                               mesh_eval *restrict me) {
  if (s->tab_mode != 0) {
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
    me->branch = 1;
    me->on = 1;
  } else if (me->p > s->b) {
    me->h = me->p - s->b;
    me->hp = 1.0;
    me->branch = 1;
    me->on = 1;
  } else if (me->p < -s->b) {
    me->h = me->p + s->b;
    me->hp = 1.0;
    me->branch = -1;
    me->on = 1;
  } else {
    me->h = 0.0;
    me->hp = 0.0;
    me->branch = 0;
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
  if (s->tab_mode != 0) kp = kpos_at(s, c->uw + q[GD_DOF_THX1] * s->tab_istep);
  mesh_finish(s, c, q[GD_DOF_THX1], kp, v[GD_DOF_THX1], vdot(s->V, q), vdot(s->V, v), me);
}

/* the same at any instant (off the hot path; no cache is touched) */
static void mesh_at(const gd_sim *s, double t, const double *q, const double *v, mesh_eval *me) {
  time_ctx c;
  ctx_make(s, NULL, t, grid_index(s, t), q[GD_DOF_THX1], &c);
  mesh_eval_ctx(s, &c, q, v, me);
}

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

/* accelerations from the equations of motion at (t, q, v) */
static void eom_accel(const gd_sim *s, double t, const double *q, const double *v, double T2,
                      double *a) {
  mesh_eval me;
  double f[GD_NDOF], zero[GD_NDOF] = {0};
  mesh_at(s, t, q, v, &me);
  residual_r(s, me.T1, T2, q, v, zero, &me, f);
  for (int i = 0; i < GD_NDOF; i++) a[i] = f[i] / s->M[i];
}

/* ---------------------------------------------------------------- the Newmark step */

/* y = B^-1 r for the a-form Jacobian: inverse diagonal ibd plus the two 2x2 gyroscopic blocks
   [[b, g], [-g, b]] of the tilts (b = 1/ibd, the same for thy and thz), whose inverse is
   [[b, -g], [g, b]] / (b^2 + g^2): gb[gear] = {b / det, g / det} */
static inline void bsolve(const double *restrict ibd, const double (*restrict gb)[2],
                          const double *restrict r, double *restrict y) {
  for (int i = 0; i < GD_NDOF; i++) y[i] = r[i] * ibd[i];
  for (int g = 0; g < 2; g++) {
    int o = 6 * g;
    double bb = gb[g][0], gg = gb[g][1];
    y[o + 3] = bb * r[o + 3] - gg * r[o + 4];
    y[o + 4] = gg * r[o + 3] + bb * r[o + 4];
  }
}

/* the Jacobian of step h without its gyroscopic blocks (needs s->Vd) */
static void level_fill(const gd_sim *s, double h, jac_level *lv) {
  double c1 = 0.5 * h, c2 = 0.25 * h * h;
  lv->h = h;
  lv->vu_plain = 0.0;
  for (int i = 0; i < GD_NDOF; i++) {
    lv->ibd[i] = 1.0 / (s->M[i] + c1 * s->C[i] + c2 * s->K[i]);
    lv->u[i] = lv->ibd[i] * s->V[i];
    lv->vu_plain += s->Vd[i] * lv->u[i];
  }
  for (int g = 0; g < 2; g++) {
    lv->cj[g] = c1 * s->J[g];
    lv->cj2[g] = c1 * c1 * s->J[g];
    lv->bt[g] = 1.0 / lv->ibd[6 * g + 3];
    for (int j = 0; j < 2; j++) {
      int i = 6 * g + 3 + j;
      lv->bd[g][j] = s->M[i] + c1 * s->C[i] + c2 * s->K[i];
    }
    lv->ux2[g] = lv->u[6 * g + 5];
    lv->bd0[g] = lv->bd[g][0];
    lv->bd1[g] = lv->bd[g][1];
  }
}

/* the Jacobian of step h without its gyroscopic blocks: a cached dyadic level dt / 2^L within
   1e-9 of h (the Jacobian only steers Newton; the residual is exact), else computed in buf */
static inline const jac_level *jacobian_level(const gd_sim *s, double h, jac_level *buf) {
  if (h == s->lev[0].h) return &s->lev[0]; /* the nominal step */
  for (int L = 0; L <= s->maxh; L++) {
    double hl = s->lev[L].h;
    if (fabs(h - hl) <= 1e-9 * hl) return &s->lev[L];
    if (h > hl * 1.5) break; /* h is coarser than every remaining level */
  }
  level_fill(s, h, buf);
  return buf;
}

/* 1 / (det0 det1) of the two tilt blocks at the start's spin rates (divided while the step's
   pass 1 runs; tilt_inverse refines it) */
static inline double tilt_idd_start(const gd_sim *s, const jac_level *jl, const double *v0) {
  double g0 = jl->cj[0] * (s->w[0] + v0[GD_DOF_THX1]), g1 = jl->cj[1] * (s->w[1] + v0[GD_DOF_THX2]);
  return 1.0 / ((jl->bt[0] * jl->bt[0] + g0 * g0) * (jl->bt[1] * jl->bt[1] + g1 * g1));
}

/* the tilt blocks' inverse per gear (lane g: gear g), [[b, g], [-g, b]]^-1 = [[b, -g], [g, b]]
   / det with g = h/2 J W at the spin rates W = w + VP5: *B0 = b / det, *B1 = g / det. 1 /
   (det0 det1) by one Newton step for the reciprocal from idd_n (tilt_idd_start): relative
   error (1 - D idd_n)^2, ~1e-16 for a spin change of 1e-3 within a step; it enters only the
   Jacobian */
static inline __attribute__((always_inline)) void tilt_inverse(const gd_sim *s,
                                                               const jac_level *jl, double idd_n,
                                                               v2d VP5, v2d *B0, v2d *B1) {
  const v2d BT = ld2(jl->bt), GG2 = ld2(jl->cj) * (ld2(s->w) + VP5);
  const v2d DET = BT * BT + GG2 * GG2;
  const double dd = DET[0] * DET[1];
  const double idd = idd_n * (2.0 - dd * idd_n);
  const v2d DETS = __builtin_shufflevector(DET, DET, 1, 0), IDD = bc2(idd);
  *B0 = BT * DETS * IDD;
  *B1 = GG2 * DETS * IDD;
}

/* the further corrections of newmark (rare: a contact branch crossed, or the dropped Jacobian
   terms large): plain Newton on the full residual, scalar, from newmark's iterate in (q, v, a,
   *me). What newmark had formed is formed again from its inputs (the same expressions, so the
   same values): the time context (ctx_make is idempotent), the base bq, bv, the predictor ap
   = xf a0 - xp apv and the tilt blocks at the predictor's spin rates vp5 */
static __attribute__((noinline)) int newmark_more(gd_sim *s, double t0, double t1, long long n1,
                                                  const double *restrict q0,
                                                  const double *restrict v0,
                                                  const double *restrict a0,
                                                  const double *restrict apv, double xf,
                                                  double xp, double T2, double qx1, double vp50,
                                                  double vp51, double *restrict q,
                                                  double *restrict v, double *restrict a,
                                                  mesh_eval *restrict me) {
  const double h = t1 - t0, c1 = 0.5 * h, c2 = 0.25 * h * h;
  jac_level jbuf;
  const jac_level *jl = jacobian_level(s, h, &jbuf);
  const double *restrict ibd = jl->ibd;
  const double *restrict V = s->V;
  time_ctx tc;
  ctx_make(s, s, t1, n1, qx1, &tc);
  /* the tilt blocks' inverse as newmark's: gb[gear] = {b / det, g / det} */
  v2d B0, B1;
  tilt_inverse(s, jl, tilt_idd_start(s, jl, v0), (v2d){vp50, vp51}, &B0, &B1);
  const double gb[2][2] = {{B0[0], B1[0]}, {B0[1], B1[1]}};
  double u[GD_NDOF], y[GD_NDOF], r[GD_NDOF], base_q[GD_NDOF], base_v[GD_NDOF], da[GD_NDOF];
  for (int i = 0; i < GD_NDOF; i++) {
    u[i] = jl->u[i];
    base_q[i] = q0[i] + (h * v0[i] + c2 * a0[i]);
    base_v[i] = v0[i] + c1 * a0[i];
    da[i] = a[i] - (xf * a0[i] - xp * apv[i]);
  }
  double vup = jl->vu_plain; /* V.u with the plain tilt blocks */
  for (int g = 0; g < 2; g++) {
    int o = 6 * g;
    u[o + 3] = gb[g][0] * V[o + 3] - gb[g][1] * V[o + 4];
    u[o + 4] = gb[g][1] * V[o + 3] + gb[g][0] * V[o + 4];
    vup += V[o + 3] * u[o + 3] + V[o + 4] * u[o + 4];
  }
  for (int it = 1; it < MAX_NEWTON; it++) {
    /* correction below the displacement resolution: the updated iterate is the solution */
    double dn = 0.0;
    for (int i = 0; i < GD_NDOF; i++) {
      double x = fabs(c2 * da[i]) * s->qscale[i];
      if (x > dn) dn = x;
    }
    if (dn <= s->tolq) return GD_OK;
    residual_r(s, tc.T1, T2, q, v, a, me, r);
    double rn = rnorm(s, r);
    if (!isfinite(rn)) return GD_EDIVERGE;
    s->st.stats.newton_iterations++;
    if (rn <= s->tolF) return GD_OK;
    double ke = c2 * me->k * me->hp + (me->on ? c1 * s->cm : 0.0);
    bsolve(ibd, (const double(*)[2])gb, r, y);
    double vy = vdot(V, y);
    double f = ke * vy / (1.0 + ke * vup);
    for (int i = 0; i < GD_NDOF; i++) {
      da[i] = y[i] - f * u[i];
      a[i] += da[i];
      q[i] = base_q[i] + c2 * a[i];
      v[i] = base_v[i] + c1 * a[i];
    }
    mesh_eval_ctx(s, &tc, q, v, me);
    if (!isfinite(me->p + me->pd)) return GD_EDIVERGE;
  }
  return GD_ENOCONV;
}

/* a pair of a 12-vector as two scalars (lanes 2k, 2k + 1) */
static inline v2d pair2(double lo, double hi) { return (v2d){lo, hi}; }

/* one Newmark step of size h = t1 - t0 from (q0, v0, a0) at load T2, from the predictor
   a0 (extrap = 0) or 2 a0 - a_prev (extrap = 1). t1 is grid point n1 (or n1 = -1). The
   unknown is the end acceleration (well conditioned for any h); J_a = M + h/2 (C + G_v) +
   h^2/4 (K + k_eff V V^T) is solved by Sherman-Morrison with u = B^-1 V computed once per
   step. The first correction is formed directly (doc/theory.md §5.1): in the rows where B is
   diagonal the predictor cancels, a1 = -z - G u with z = B^-1 (C bv + K bq - F) and G = fm +
   f; the tilt rows keep the residual form a1 = ap + B^-1 r - f u. Its residual comes from the
   exact difference form, so a step within one contact branch takes one solve and two mesh
   evaluations. The 12-vectors go in pairs (v2d: y1 z1 | x1 thy1 | thz1 thx1 | ...); the pairs
   holding the tilts are assembled from scalars in registers, never by scalar stores into a
   stored pair (a wide load of narrow stores stalls store forwarding). */
GD_STEP_CLONES
static int newmark(gd_sim *s, double t0, double t1, long long n1, const double *restrict q0,
                   const double *restrict v0, const double *restrict a0,
                   const double *restrict aprev, int extrap, double T2, double *restrict q,
                   double *restrict v, double *restrict a, mesh_eval *restrict me) {
  enum { NP = GD_NDOF / 2 };
  double h = t1 - t0;
  double c1 = 0.5 * h, c2 = 0.25 * h * h;
  jac_level jbuf;
  const jac_level *jl = jacobian_level(s, h, &jbuf);
  const double *restrict ibd = jl->ibd;
  const double *restrict V = s->V;
  const double xf = extrap ? 2.0 : 1.0, xp = extrap ? 1.0 : 0.0;
  const double *restrict apv = extrap ? aprev : a0; /* multiplied by 0 without history */
  const v2d H = bc2(h), C1 = bc2(c1), C2 = bc2(c2), XF = bc2(xf), XP = bc2(xp);
  const double idd_n = tilt_idd_start(s, jl, v0);

  /* pass 1, per pair: bq = q0 + h v0 + h^2/4 a0, bv = v0 + h/2 a0 (q = bq + h^2/4 a, v = bv +
     h/2 a), the predictor ap, and the solution of the diagonal rows' linear part z = B^-1 (C bv
     + K bq - F) (the torques in the th_x rows); the sums V.bq, V.bv, Vd.ap, Vd.z (Vd: V
     without the tilt rows) */
  v2d BQ[NP], BV[NP], Z[NP], AP[NP];
  v2d sbq = bc2(0.0), sbv = bc2(0.0), sap = bc2(0.0), sz = bc2(0.0);
  for (int k = 0; k < NP; k++) {
    int i = 2 * k;
    v2d A0 = ld2(a0 + i), W0 = ld2(v0 + i);
    v2d bq = ld2(q0 + i) + (H * W0 + C2 * A0), bv = W0 + C1 * A0;
    v2d ap = XF * A0 - XP * ld2(apv + i);
    v2d VV = ld2(V + i), VD = ld2(s->Vd + i);
    v2d P = ld2(s->C + i) * bv + ld2(s->K + i) * bq - ld2(s->F0 + i);
    BQ[k] = bq;
    BV[k] = bv;
    AP[k] = ap;
    Z[k] = P;
    sbq += VV * bq;
    sbv += VV * bv;
    sap += VD * ap;
  }
  /* the predictor's rows 3..5 of each gear (tilts, spin) as gear pairs (lane g: gear g, the
     same operations as per gear): the gyroscopic terms, the tilt blocks and the STE anchor
     need them */
  const v2d AP3 = __builtin_shufflevector(AP[1], AP[4], 1, 3);
  const v2d AP4 = __builtin_shufflevector(AP[2], AP[5], 0, 2);
  const v2d AP5 = __builtin_shufflevector(AP[2], AP[5], 1, 3);
  const v2d VP3 = __builtin_shufflevector(BV[1], BV[4], 1, 3) + C1 * AP3;
  const v2d VP4 = __builtin_shufflevector(BV[2], BV[5], 0, 2) + C1 * AP4;
  const v2d VP5 = __builtin_shufflevector(BV[2], BV[5], 1, 3) + C1 * AP5;
  const v2d P3 = __builtin_shufflevector(Z[1], Z[4], 1, 3);
  const v2d P4 = __builtin_shufflevector(Z[2], Z[5], 0, 2);
  const double ap5[2] = {AP5[0], AP5[1]}, vp5[2] = {VP5[0], VP5[1]};
  double qx1 = BQ[2][1] + c2 * ap5[0];
  time_ctx tc;
  ctx_make(s, s, t1, n1, qx1, &tc);
  /* z of the diagonal rows, with the drive and load torques */
  Z[2] -= pair2(0.0, tc.T1);
  Z[5] -= pair2(0.0, T2);
  for (int k = 0; k < NP; k++) {
    Z[k] *= ld2(ibd + 2 * k);
    sz += ld2(s->Vd + 2 * k) * Z[k];
  }

  /* B^-1 of the tilt rows: per gear the 2x2 block [[b, g], [-g, b]] with g = h/2 J W at the
     predictor's spin rate W, inverse [[b, -g], [g, b]] / det (one division for both blocks),
     and the gyroscopic terms' column of th_x (c = h/2 J (thz', -thy') at the predictor): the
     th_x row is diagonal, so B is block triangular, y_x = r_x / b_x first and the tilts from
     r - c y_x. Its u = B^-1 V, and yt = B^-1 (-(C bv + K bq + B ap + G(vp))) without the mesh
     force (y = yt - fm u there); up, the tilt blocks' u without the c column, serves the
     further corrections below, which keep the plain blocks */
  v2d B0, B1;
  tilt_inverse(s, jl, idd_n, VP5, &B0, &B1);
  const v2d CJ = ld2(jl->cj), W2 = ld2(s->w);
  const v2d CY = CJ * VP4, CZ = -CJ * VP3;
  const v2d ZX = __builtin_shufflevector(Z[2], Z[5], 1, 3);
  const v2d UX = ld2(jl->ux2), YX = -(AP5 + ZX); /* y_x = yx - fm ux */
  const v2d VY = ld2(s->vy2), VZ = ld2(s->vz2);
  const v2d W3 = VY - CY * UX, W4 = VZ - CZ * UX;
  const v2d U3 = B0 * W3 - B1 * W4, U4 = B1 * W3 + B0 * W4;
  /* gyroscopic terms with the absolute spin rate: +J W thz' in row thy, -J W thy' in thz */
  const v2d JW = ld2(s->J) * (W2 + VP5);
  const v2d R3 = -(P3 + ld2(jl->bd0) * AP3 + JW * VP4) - CY * YX;
  const v2d R4 = -(P4 + ld2(jl->bd1) * AP4 - JW * VP3) - CZ * YX;
  const v2d YT3 = B0 * R3 - B1 * R4, YT4 = B1 * R3 + B0 * R4;
  const v2d XU = VY * U3 + VZ * U4, XY = VY * YT3 + VZ * YT4, XA = VY * AP3 + VZ * AP4;
  const double vu = (jl->vu_plain + XU[0]) + XU[1], vyt = (0.0 + XY[0]) + XY[1];
  const double vapt = (0.0 + XA[0]) + XA[1];

  /* the mesh at the predictor: V.q = V.bq + h^2/4 V.ap, V.v = V.bv + h/2 V.ap */
  double vap = hsum2(sap) + vapt;
  double vq = hsum2(sbq) + c2 * vap, vv = hsum2(sbv) + c1 * vap;
  kpos kp = {0, 0.0};
  if (s->tab_mode != 0) kp = kpos_at(s, tc.uw + qx1 * s->tab_istep);
  mesh_eval mp; /* in registers: only the accepted iterate's values reach *me */
  mesh_finish(s, &tc, qx1, kp, vp5[0], vq, vv, &mp);
  s->st.stats.newton_iterations++;

  /* Sherman-Morrison on y = B^-1 (-R(ap)): V.y = -Vd.ap - Vd.z + V.yt - fm V.u, f = ke (V.y)
     / (1 + ke V.u), da = y - f u; then a = -z - (fm + f) u in the diagonal rows and
     ap + yt - (fm + f) u in the tilt rows. The mesh force is linearised about the predictor
     in the branch of h(p) given by lin (the predictor's first) */
  const double k0 = mp.k, e0 = mp.e, ed0 = mp.ed, pp = mp.p, pdp = mp.pd, ep0 = mp.ep;
  /* the mesh force's dependence on th_x1 through k_m and the STE (a rank-one term V e5^T of
     J_a beside k_eff V V^T, so that Sherman-Morrison still solves it): lam = h^2/4 (h dk/dth -
     k h' de/dth) - h/2 c_m de/dth [contact] */
  const double kth = s->tab_mode != 0 ? s->kfac * table_slope(s, kp) : 0.0;
  const double y5b = -(AP[2][1] + Z[2][1]), u5 = jl->u[GD_DOF_THX1]; /* y5 = y5b - fm u5 */
  double hl = mp.h, lam = 0.0;
  const double vy0 = -hsum2(sap) - hsum2(sz) + vyt; /* V.y without the mesh force */
  const double vq0 = vq, vv0 = vv;
  const kpos kp0 = kp;
  int lin = mp.branch;
  double fml = mp.fm, hpl = mp.hp;
  int onl = mp.on;
  double vy = 0.0, f = 0.0, ke = 0.0;
  double da3[2], da4[2], a3[2], a4[2], a5[2], da5[2], vda = 0.0, vx1n = 0.0;
  for (int pass = 0;; pass++) {
    vy = vy0 - fml * vu;
    ke = c2 * k0 * hpl + (onl ? c1 * s->cm : 0.0);
    lam = c2 * (hl * kth - k0 * hpl * ep0) - (onl ? c1 * s->cm * ep0 : 0.0);
    f = (ke * vy + lam * (y5b - fml * u5)) / (1.0 + ke * vu + lam * u5);
    double G = fml + f;
    const v2d GG = bc2(G);
    const v2d DA3 = YT3 - GG * U3, DA4 = YT4 - GG * U4;
    const v2d A3 = AP3 + DA3, A4 = AP4 + DA4;
    for (int g = 0; g < 2; g++) {
      da3[g] = DA3[g];
      da4[g] = DA4[g];
      a3[g] = A3[g];
      a4[g] = A4[g];
    }
    for (int g = 0; g < 2; g++) {
      int o = 6 * g, k = 3 * g;
      v2d A0 = -(Z[k] + GG * ld2(jl->u + o));
      v2d A1 = -(Z[k + 1] + GG * ld2(jl->u + o + 2));
      v2d A2 = -(Z[k + 2] + GG * ld2(jl->u + o + 4));
      A1 = pair2(A1[0], a3[g]);
      A2 = pair2(a4[g], A2[1]);
      a5[g] = A2[1];
      st2(a + o, A0);
      st2(a + o + 2, A1);
      st2(a + o + 4, A2);
      st2(q + o, BQ[k] + C2 * A0);
      st2(q + o + 2, BQ[k + 1] + C2 * A1);
      st2(q + o + 4, BQ[k + 2] + C2 * A2);
      st2(v + o, BV[k] + C1 * A0);
      st2(v + o + 2, BV[k + 1] + C1 * A1);
      st2(v + o + 4, BV[k + 2] + C1 * A2);
    }
    da5[0] = a5[0] - ap5[0];
    da5[1] = a5[1] - ap5[1];
    /* the new iterate's mesh values, with V.q, V.v from V.da = V.y - f V.u */
    vda = vy - f * vu;
    vq = vq0 + c2 * vda;
    vv = vv0 + c1 * vda;
    double qx1n = BQ[2][1] + c2 * a5[0];
    vx1n = BV[2][1] + c1 * a5[0];
    kp = kp0;
    if (s->tab_mode != 0) {
      /* the table position moves by the angle's correction c2 da (q1 - qp exactly, in exact
         arithmetic): usually within the same interval */
      double b1 = kp.b + c2 * da5[0] * s->tab_istep;
      if (b1 >= 0.0 && b1 <= 1.0)
        kp.b = b1;
      else
        kp = kpos_at(s, tc.uw + qx1n * s->tab_istep);
    }
    mesh_finish(s, &tc, qx1n, kp, vx1n, vq, vv, me);
    /* a non-finite iterate shows in p or p' (NaN * 0 is NaN, and every q, v, a enters them) */
    if (!isfinite(me->p + me->pd)) return GD_EDIVERGE;
    if (__builtin_expect(me->branch == lin || pass > 0 || !s->diff_ok, 1)) break;
    /* the iterate left the branch the force was linearised in: h is linear in each branch,
       so solve again from the predictor with the iterate's branch extended to the predictor,
       k0 (h(pp) + h' (p - pp)) + c_m p' [contact] (the Newton step of that branch's
       equation; the residual test below decides as before) */
    lin = me->branch;
    hpl = lin != 0 ? 1.0 : 0.0;
    onl = lin != 0;
    hl = lin == 0 ? 0.0 : (s->b <= 0.0 ? pp : (lin > 0 ? pp - s->b : pp + s->b));
    fml = k0 * hl + (onl ? s->cm * pdp : 0.0);
    s->st.stats.newton_iterations++;
  }
  if (s->diff_ok && me->branch == lin) {
    /* acceptance by a bound first: every term of the remainder mm below is second order in
       the correction, with a closed-form bound from dth = |th_x1 - th_x1p| = |h^2/4 da_x1| and
       dp = |p - pp| <= |h^2/4 V.da| + e_r ord dth (within one branch h - hl = p - pp):
         (k1 - k0) h1 - kth dth hl <= 1/2 max|k''| dth^2 |h1| + |kth| dth dp, |h1| <= |hl| + dp
         k0 h' ((e1 - e0) - ep0 dth) <= k0 h' e_r ord^2 dth^2 / 2
         c_m ((e1' - e0') - h/2 ep0 da_x1) = c_m (ep1 - ep0)(w1 + phi1') <= c_m e_r ord^2 dth |w1 + phi1'|
       (Taylor with the integral remainder: the periodic cubic spline is C2). This bounds the
       true remainder of the iterate; the exact test below computes the same remainder with
       round-off (its differences cancel k h, k e, c_m e', lam da), so where the two differ it
       is the bound that is right, and only for a remainder within round-off of the
       tolerance can their decisions differ (gdi_sim_exact_test counts that). The bound is
       known ~30 cycles before the exact value (the iterate's table lookup), and its branch
       gates the end of the step. Without a cubic table k2max is +inf and the bound NaN or
       inf: no. Grouped by powers of the correction, for a short chain to the branch */
    const double ak0 = fabs(k0), cmo = onl ? s->cm : 0.0;
    const double dth = fabs(c2 * da5[0]);
    const double dp = fabs(c2 * vda) + s->ste_d1 * dth;
    const double spin = fabs(s->w[0] + vx1n);
    const double c_dd = 0.5 * s->k2max * (fabs(hl) + dp) + ak0 * hpl * 0.5 * s->ste_d2;
    const double mb = dth * (dth * c_dd + (fabs(kth) * dp + cmo * s->ste_d2 * spin));
    double rb = mb * s->vnorm_plain;
    for (int g = 0; g < 2; g++) {
      int o = 6 * g;
      double jc = jl->cj2[g];
      double by = (mb * fabs(V[o + 3]) + jc * fabs(da5[g] * da4[g])) * s->rscale[o + 3];
      double bz = (mb * fabs(V[o + 4]) + jc * fabs(da5[g] * da3[g])) * s->rscale[o + 4];
      if (!(by <= rb)) rb = by;
      if (!(bz <= rb)) rb = bz;
    }
    if (rb <= s->tolF && !s->exact_test) {
      s->st.stats.newton_iterations++; /* the test counts as the residual's evaluation */
      return GD_OK;
    }
    /* the residual after the correction by differences: J_a da = -R(ap) (in the branch lin)
       cancels everything linear in a, leaving the mesh force's change beyond its
       linearisation, (k1 - k0) h1 - k0 h'(e1 - e0) - c_m (e1' - e0') - lam da_x1 along V
       (h is linear in one branch), and the gyroscopic terms' bilinear remainder, row thy
       J (h/2)^2 da_x da_z, row thz -J (h/2)^2 da_x da_y */
    double mm = (me->k - k0) * me->h - k0 * hpl * (me->e - e0) -
                (onl ? s->cm * (me->ed - ed0) : 0.0) - lam * da5[0];
    double rn = fabs(mm) * s->vnorm_plain;
    for (int g = 0; g < 2; g++) {
      int o = 6 * g;
      double jc = jl->cj2[g];
      double ry = -mm * V[o + 3] - jc * (da5[g] * da4[g]);
      double rz = -mm * V[o + 4] + jc * (da5[g] * da3[g]);
      double xy = fabs(ry) * s->rscale[o + 3], xz = fabs(rz) * s->rscale[o + 4];
      if (!(xy <= rn)) rn = xy;
      if (!(xz <= rn)) rn = xz;
    }
    if (s->exact_test) {
      /* gdi_sim_exact_test: both tests, and what the bound would have decided, up to the
         exact test's own round-off: 64 u of the magnitudes its differences cancel (a few
         roundings each), along V (all rows' weights) */
      const double ru = 64.0 * (0.5 * DBL_EPSILON);
      const double ro = ru * (ak0 * (fabs(hl) + dp + 2.0 * fabs(e0) + s->ste_d1 * dth) +
                              cmo * (2.0 * fabs(ed0) + s->ste_d1 * (c1 * fabs(da5[0]) + dth * spin)) +
                              fabs(lam * da5[0])) * s->vnorm_all;
      s->test_counts[0]++;
      if (rb <= s->tolF) s->test_counts[1]++;
      if (rb <= s->tolF && !(rn <= s->tolF + ro)) s->test_counts[2]++;
      if (!(rn <= rb + ro)) s->test_counts[3]++;
    }
    s->st.stats.newton_iterations++;
    if (rn <= s->tolF) return GD_OK;
  }

  /* further corrections (rare): apart, so that nothing of theirs stays live through the
     fast path above (on the baseline path the step is bound by its stores, and spills are
     stores) */
  return newmark_more(s, t0, t1, n1, q0, v0, a0, apv, xf, xp, T2, qx1, vp5[0], vp5[1], q, v, a,
                      me);
}

/* ---------------------------------------------------------------- interpolation and roots */

/* cubic Hermite of x over [0, h] from values x0, x1 and slopes d0, d1, at tau */
static inline double hermite(double x0, double d0, double x1, double d1, double h, double tau) {
  double sg = tau / h, s2 = sg * sg, s3 = s2 * sg;
  return (2.0 * s3 - 3.0 * s2 + 1.0) * x0 + (s3 - 2.0 * s2 + sg) * h * d0 +
         (3.0 * s2 - 2.0 * s3) * x1 + (s3 - s2) * h * d1;
}

typedef struct root_ctx {
  const gd_sim *s;
  const hist_point *p0, *p1; /* step ends */
  double level;              /* target value */
  int kind;                  /* 0: p = level; 1: sigma2 (w2 + thx2') = level */
} root_ctx;

/* event function on the interpolant: p(t) - level, or the driven speed - level */
static double root_fn(double tau, void *params) {
  const root_ctx *c = params;
  const gd_sim *s = c->s;
  double h = c->p1->t - c->p0->t;
  if (c->kind == 1) {
    double vx = hermite(c->p0->v[GD_DOF_THX2], c->p0->a[GD_DOF_THX2], c->p1->v[GD_DOF_THX2],
                        c->p1->a[GD_DOF_THX2], h, tau);
    return s->sigma2 * (s->w[1] + vx) - c->level;
  }
  double vq = 0.0;
  for (int i = 0; i < GD_NDOF; i++)
    vq += s->V[i] * hermite(c->p0->q[i], c->p0->v[i], c->p1->q[i], c->p1->v[i], h, tau);
  double e = s->e_m;
  if (s->e_r != 0.0) {
    double phi = hermite(c->p0->q[GD_DOF_THX1], c->p0->v[GD_DOF_THX1], c->p1->q[GD_DOF_THX1],
                         c->p1->v[GD_DOF_THX1], h, tau);
    double ang = fmod(s->ord * s->w[0] * (c->p0->t + tau), 2.0 * M_PI) + s->ord * phi;
    e += s->e_r * sin(ang);
  }
  return vq - e - c->level;
}

/* root of the event function in [0, h] by GSL's Brent solver, to 1e-15 s */
static double locate(gd_sim *s, root_ctx *c) {
  double h = c->p1->t - c->p0->t;
  double f0 = root_fn(0.0, c), f1 = root_fn(h, c);
  if (f0 == 0.0) return 0.0;
  if (f1 == 0.0) return h;
  if ((f0 > 0.0) == (f1 > 0.0)) return fabs(f0) < fabs(f1) ? 0.0 : h;
  gsl_function F = {root_fn, c};
  if (gsl_root_fsolver_set(s->root, &F, 0.0, h) != GSL_SUCCESS) return 0.5 * h;
  double lo = 0.0, hi = h, x = 0.5 * h;
  for (int it = 0; it < 200; it++) {
    if (gsl_root_fsolver_iterate(s->root) != GSL_SUCCESS) break;
    x = gsl_root_fsolver_root(s->root);
    lo = gsl_root_fsolver_x_lower(s->root);
    hi = gsl_root_fsolver_x_upper(s->root);
    if (gsl_root_test_interval(lo, hi, 1e-15, 0.0) == GSL_SUCCESS) break;
  }
  return x;
}

/* ---------------------------------------------------------------- state bookkeeping */

static void fill_point(hist_point *p, double t, const double *q, const double *v, const double *a,
                       double T2) {
  p->t = t;
  memcpy(p->q, q, sizeof p->q);
  memcpy(p->v, v, sizeof p->v);
  memcpy(p->a, a, sizeof p->a);
  p->T2 = T2;
}

/* the public state (absolute rates and derived columns) at (t, q, v, a) */
static void make_state_me(const gd_sim *s, const mesh_eval *mp, double t, const double *q,
                          const double *v, const double *a, double T2, int contact, int load_high,
                          gd_state *o) {
  const mesh_eval *me = mp;
  o->t = t;
  memcpy(o->q, q, sizeof o->q);
  memcpy(o->v, v, sizeof o->v);
  memcpy(o->a, a, sizeof o->a);
  o->v[GD_DOF_THX1] = s->w[0] + v[GD_DOF_THX1];
  o->v[GD_DOF_THX2] = s->w[1] + v[GD_DOF_THX2];
  o->T1 = me->T1;
  o->T2 = T2;
  o->k_m = me->k_t;
  o->p = me->p;
  o->h = me->h;
  o->mesh_force = me->fm;
  o->dte = s->rb[0] * q[GD_DOF_THX1] + s->rb[1] * q[GD_DOF_THX2];
  o->contact = s->b > 0.0 ? contact : (me->p >= 0.0 ? 1 : -1);
  o->load_high = load_high;
}

static void make_state(const gd_sim *s, double t, const double *q, const double *v,
                       const double *a, double T2, int contact, int load_high, gd_state *o) {
  mesh_eval me;
  mesh_at(s, t, q, v, &me);
  make_state_me(s, &me, t, q, v, a, T2, contact, load_high, o);
}

static void publish(gd_sim *s) {
  make_state(s, s->st.t, ST_Q(&s->st), ST_V(&s->st), ST_A(&s->st), s->st.T2, s->st.contact, s->st.load_high,
             &s->out);
}

/* schedule: the level in effect at time t and the index of the next switch after t */
static void schedule_seek(gd_sim *s, double t) {
  size_t i = 1;
  while (i < s->sch_n && s->sch_t[i] <= t) i++;
  s->st.sched_pos = i;
  s->st.T2 = s->sch_l[i - 1];
  s->st.load_high = s->st.T2 > s->T20 ? 1 : 0;
}

/* a jump of the load torque at the current instant; M is diagonal, so only thx2's a jumps,
   and the predictor history takes the same jump (it extrapolates the smooth part only) */
static void jump_load(gd_sim *s, double T2) {
  double da = (T2 - s->st.T2) * s->iM2;
  ST_A(&s->st)[GD_DOF_THX2] += da;
  ST_APREV(&s->st)[GD_DOF_THX2] += da;
  s->st.T2 = T2;
}

/* change the load torque at the current instant */
static void set_load(gd_sim *s, double T2, int high) {
  jump_load(s, T2);
  s->st.load_high = high;
  s->st.last_switch = s->st.t;
  s->st.stats.load_switches++;
}

/* a fresh start of the step history: no predictor history, STE reference re-taken */
static void forget_history(gd_sim *s) {
  s->st.h_prev = 0.0;
  memset(ST_APREV(&s->st), 0, sizeof ST_APREV(&s->st));
  s->st.ste_set = 0;
}

/* the initial state of the case: rest (SPEC.md §8) or static equilibrium */
static void initial_state(gd_sim *s) {
  sim_dyn *st = &s->st;
  double *q = ST_Q(st), *v = ST_V(st);
  memset(q, 0, sizeof ST_Q(st));
  memset(v, 0, sizeof ST_V(st));
  double e0 = s->e_m; /* theta1(0) = 0: sin term vanishes */
  if (s->init == GD_INITIAL_STATIC) {
    /* static equations K q + f V = F with phi1 = 0: the thx2 row gives the mesh force
       f = T2(0) / V_thx2; every supported DOF then follows from its own row, and phi2 from p */
    double f = st->T2 / s->V[GD_DOF_THX2];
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
  mesh_at(s, 0.0, q, v, &me);
  st->contact = contact_state(s, me.p);
  eom_accel(s, 0.0, q, v, st->T2, ST_A(st));
}

int gd_sim_reset(gd_sim *s, gd_error *err) {
  if (!s) GD_FAIL(err, GD_EINVAL, "gd_sim_reset: sim is NULL");
  sim_dyn *st = &s->st;
  memset(st, 0, sizeof *st);
  st->magic = SNAP_MAGIC;
  st->size = (unsigned)sizeof *st;
  st->t = 0.0;
  st->n = 0;
  st->last_switch = -1.0;
  st->last_event = -1.0;
  st->ic = 0;
  st->ip = 1;
  if (s->sch_n > 0) {
    schedule_seek(s, 0.0);
  } else {
    st->T2 = s->T20;
    st->load_high = 0;
  }
  forget_history(s);
  initial_state(s);
  s->h0 = 0;
  fill_point(&s->hist[0], 0.0, ST_Q(st), ST_V(st), ST_A(st), st->T2);
  s->nh = 1;
  st->fast_last = 0;
  st->a2_end = ST_A(st)[GD_DOF_THX2];
  publish(s);
  return GD_OK;
}

gd_sim *gd_sim_create(const gd_model *m, gd_error *err) {
  if (!m) {
    gdi_fail(err, GD_EINVAL, "gd_sim_create: model is NULL");
    return NULL;
  }
  gd_sim *s = calloc(1, sizeof *s);
  if (!s) {
    gdi_fail(err, GD_ENOMEM, "gd_sim_create: out of memory");
    return NULL;
  }
  s->hist = calloc(HIST_CAP, sizeof *s->hist);
  gdi_gsl_errors_off(); /* GSL returns error codes (root finders, the k_m spline) */
  s->root = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
  if (!s->hist || !s->root) {
    gd_sim_free(s);
    gdi_fail(err, GD_ENOMEM, "gd_sim_create: out of memory");
    return NULL;
  }
  s->m = m;
  s->mesh = gd_model_mesh(m);
  const gd_case *c = gd_model_case(m);
  const gd_geometry *g = gd_model_geometry(m);
  gd_model_matrices mat;
  gd_model_get_matrices(m, &mat);

  /* constants of the equations of motion */
  memcpy(s->M, mat.mass, sizeof s->M);
  memcpy(s->C, mat.damping, sizeof s->C);
  memcpy(s->K, mat.stiffness, sizeof s->K);
  memcpy(s->V, mat.mesh_vector, sizeof s->V);
  memset(s->F0, 0, sizeof s->F0);
  s->F0[GD_DOF_Z1] = -mat.mass[GD_DOF_Z1] * c->environment.gravity;
  s->F0[GD_DOF_Z2] = -mat.mass[GD_DOF_Z2] * c->environment.gravity;
  s->kfac = mat.mesh_stiffness_normal_factor;
  s->cm = mat.mesh_damping;
  s->b = mat.half_backlash;
  s->T20 = mat.load_torque0;
  s->T2hi = (1.0 + c->load.torque_step_ratio) * s->T20;
  /* rigid rolling: w2 = -w1 z1/z2, so that rb1 w1 + rb2 w2 = 0 (its part of p is never formed) */
  s->w[0] = g->gear[0].initial_speed;
  s->w[1] = -s->w[0] * (double)g->gear[0].teeth / (double)g->gear[1].teeth;
  s->rb[0] = g->gear[0].base_radius;
  s->rb[1] = g->gear[1].base_radius;
  s->J[0] = mat.mass[GD_DOF_THX1];
  s->J[1] = mat.mass[GD_DOF_THX2];
  s->Tm = c->drive.mean_torque;
  s->Tf = c->drive.floating_torque;
  s->om = c->drive.frequency;
  s->e_m = c->mesh.ste_mean;
  s->e_r = c->mesh.ste_amplitude;
  s->ord = (double)c->mesh.ste_order;
  s->dt = c->solver.dt;
  s->idt = 1.0 / s->dt;
  s->maxh = c->solver.max_halvings < 0 ? 0 : (c->solver.max_halvings > 30 ? 30 : c->solver.max_halvings);
  s->mode = c->solver.transitions;
  s->init = c->solver.initial_state;
  s->minsub = 1e-9 * s->dt;
  s->KU = 1LL << s->maxh;
  s->hmin = s->dt / (double)s->KU;
  s->iM2 = 1.0 / s->M[GD_DOF_THX2];

  /* controller thresholds on |thx2'| */
  s->sigma2 = s->w[1] < 0.0 ? -1.0 : 1.0;
  s->thr_up = c->load.speed_limit_ratio * fabs(s->w[1]);
  s->thr_down = (c->load.speed_limit_ratio - c->load.hysteresis_ratio) * fabs(s->w[1]);

  /* tolerances: force relative to the static mesh force; displacement at 1e-5 of the static
     mesh deflection (about 6e-13 m for the paper), never below 1e-15 m */
  double kmin, kmean, kmax;
  gd_mesh_stats(s->mesh, &kmin, &kmean, &kmax);
  double fs = fabs(mat.static_mesh_force);
  if (!(fs > 0.0)) fs = s->kfac * kmean * 1e-9; /* no load: the force of 1 nm of mesh deflection */
  s->fscale = fs;
  double tol = c->solver.newton_tol > 0.0 ? c->solver.newton_tol : 1e-10;
  s->tolF = tol * fs;
  s->tolq = fmax(1e-5 * fs / (s->kfac * kmean), 1e-15);
  /* the difference form of the residual omits only round-off of the full one (a few ulp of
     its largest term, below 1e-13 of the force scale); it may decide down to 1e-12 */
  s->diff_ok = tol >= 1e-12;
  for (int i = 0; i < GD_NDOF; i++) {
    int gear = i / 6, rot = (i % 6) >= 3;
    s->rscale[i] = rot ? 1.0 / s->rb[gear] : 1.0;
    s->qscale[i] = rot ? s->rb[gear] : 1.0;
  }
  for (int i = 0; i < GD_NDOF; i++) s->Vd[i] = (i % 6 == 3 || i % 6 == 4) ? 0.0 : s->V[i];
  for (int gi = 0; gi < 2; gi++) {
    s->vy2[gi] = s->V[6 * gi + 3];
    s->vz2[gi] = s->V[6 * gi + 4];
  }
  /* inverse Jacobian diagonals of the dyadic sub-step sizes */
  for (int L = 0; L <= s->maxh; L++) {
    level_fill(s, s->dt / (double)(1LL << L), &s->lev[L]);
  }
  s->vnorm_plain = 0.0;
  for (int i = 0; i < GD_NDOF; i++) {
    int tilt = i % 6 == 3 || i % 6 == 4;
    if (!tilt) s->vnorm_plain = fmax(s->vnorm_plain, fabs(s->V[i]) * s->rscale[i]);
    s->vnorm_all = fmax(s->vnorm_all, fabs(s->V[i]) * s->rscale[i]);
  }
  s->ste_d1 = fabs(s->e_r) * s->ord;
  s->ste_d2 = fabs(s->e_r) * s->ord * s->ord;
  if (table_build(s, g->mesh_angle_period) != GD_OK) {
    gd_sim_free(s);
    gdi_fail(err, GD_ENOMEM, "gd_sim_create: out of memory");
    return NULL;
  }
  grid_trig_init(&s->drive, s->om, s->dt);
  grid_trig_init(&s->ste, s->ord * s->w[0], s->dt);

  gd_sim_reset(s, err);
  return s;
}

void gd_sim_free(gd_sim *s) {
  if (!s) return;
  if (s->root) gsl_root_fsolver_free(s->root);
  free(s->hist);
  free(s->sch_t);
  free(s->sch_l);
  free(s->tab_c);
  free(s);
}

int gdi_sim_exact_test(gd_sim *s, int on, unsigned long long counts[4]) {
  if (!s) return GD_EINVAL;
  if (counts) memcpy(counts, s->test_counts, sizeof s->test_counts);
  s->exact_test = on != 0;
  memset(s->test_counts, 0, sizeof s->test_counts);
  return GD_OK;
}

_Static_assert(sizeof(hist_point) % 16 == 0 && offsetof(gd_sim, out.q) % 16 == 0 &&
                   offsetof(gd_sim, out.v) % 16 == 0 && offsetof(gd_sim, out.a) % 16 == 0,
               "the step's 16-byte pairs must be aligned");

const gd_state *gd_sim_state(const gd_sim *s) { return s ? &s->out : NULL; }

void gd_sim_get_stats(const gd_sim *s, gd_sim_stats *out) {
  if (s && out) *out = s->st.stats;
}

double gd_sim_last_switch_time(const gd_sim *s) { return s ? s->st.last_switch : -1.0; }

double gd_sim_last_event_time(const gd_sim *s) { return s ? s->st.last_event : -1.0; }

/* ---------------------------------------------------------------- stepping */

/* the slot after the last accepted point, where a trial step writes its end */
static inline hist_point *next_slot(gd_sim *s) { return &s->hist[s->h0 + s->nh]; }

/* the state buffer neither current nor the start of the last sub-step */
static inline int free_buf(const sim_dyn *st) { return 3 - st->ic - st->ip; }

/* make the end of the sub-step to t1, already in the free buffer, the current state: the
   current one becomes the start of the sub-step (its acceleration the predictor's a_prev),
   and the ends' thx2 accelerations before load jumps and the load are kept for the
   interpolant (point_start, point_end) */
static void commit(sim_dyn *st, double t1) {
  const double h = t1 - st->t;
  st->h_prev = h;
  if (st->sliding) st->stats.sliding_time += h;
  st->t_start = st->t;
  st->a2_start = st->a2_end;
  st->T2_step = st->T2;
  const int in = free_buf(st);
  st->ip = st->ic;
  st->ic = in;
  st->a2_end = st->ba[in][GD_DOF_THX2];
  st->t = t1;
  st->stats.steps++;
}

/* commit the sub-step ending at t1 whose end is in next_slot(s) */
static void accept(gd_sim *s, double t1) {
  sim_dyn *st = &s->st;
  hist_point *p = next_slot(s);
  const int in = free_buf(st);
  memcpy(st->bq[in], p->q, sizeof st->bq[in]);
  memcpy(st->bv[in], p->v, sizeof st->bv[in]);
  memcpy(st->ba[in], p->a, sizeof st->ba[in]);
  p->t = t1;
  p->T2 = st->T2;
  commit(st, t1);
  s->nh++;
  if (s->h0 + s->nh >= HIST_CAP) {
    /* full (hundreds of sub-steps in one nominal step): keep the step's first point and the
       last, so that gd_sim_interpolate still covers the whole step, by one cubic over the
       sub-steps dropped */
    hist_point first = s->hist[s->h0];
    s->hist[1] = s->hist[s->h0 + s->nh - 1];
    s->hist[0] = first;
    s->h0 = 0;
    s->nh = 2;
  }
}

/* load controller crossing inside the trial step (p0 -> p1): 1 and tau if one occurs */
static int load_crossing(gd_sim *s, const hist_point *p0, const hist_point *p1, double *tau,
                         double *level) {
  if (s->sch_n > 0) return 0;
  double s0 = s->sigma2 * (s->w[1] + p0->v[GD_DOF_THX2]);
  double s1 = s->sigma2 * (s->w[1] + p1->v[GD_DOF_THX2]);
  root_ctx c = {s, p0, p1, 0.0, 1};
  if (!s->st.load_high) {
    if (!(s1 > s->thr_up)) return 0;
    if (s0 >= s->thr_up) {
      *tau = 0.0;
      return 1;
    }
    c.level = s->thr_up;
  } else {
    if (!(s1 < s->thr_down)) return 0;
    if (s0 <= s->thr_down) {
      *tau = 0.0;
      return 1;
    }
    c.level = s->thr_down;
  }
  *level = c.level;
  *tau = locate(s, &c);
  return 1;
}

/* the event function on the Newmark trajectory itself: the end of a step of length tau from
   the current state, p - level (kind 0) or the driven speed - level (kind 1) */
typedef struct refine_ctx {
  gd_sim *s;
  int kind;
  double level;
} refine_ctx;

static double refine_fn(double tau, void *params) {
  refine_ctx *c = params;
  gd_sim *s = c->s;
  const sim_dyn *st = &s->st;
  double q[GD_NDOF], v[GD_NDOF], a[GD_NDOF];
  mesh_eval me;
  if (newmark(s, st->t, st->t + tau, -1, ST_Q(st), ST_V(st), ST_A(st), ST_A(st), 0, st->T2, q, v, a, &me) !=
      GD_OK)
    return (double)GD_NAN;
  if (c->kind == 1) return s->sigma2 * (s->w[1] + v[GD_DOF_THX2]) - c->level;
  return me.p - c->level;
}

/* refine an event time located on the interpolant: root of refine_fn in [0, h] by GSL's
   Brent solver to 1e-15 s, so that the state at the event lies on the boundary */
static double refine(gd_sim *s, int kind, double level, double h, double guess) {
  refine_ctx c = {s, kind, level};
  gsl_function F = {refine_fn, &c};
  if (gsl_root_fsolver_set(s->root, &F, 0.0, h) != GSL_SUCCESS) return guess;
  double x = guess;
  for (int it = 0; it < 100; it++) {
    if (gsl_root_fsolver_iterate(s->root) != GSL_SUCCESS) return guess;
    x = gsl_root_fsolver_root(s->root);
    double lo = gsl_root_fsolver_x_lower(s->root), hi = gsl_root_fsolver_x_upper(s->root);
    if (gsl_root_test_interval(lo, hi, 1e-15, 0.0) == GSL_SUCCESS) break;
  }
  /* the upper end of the bracket is on the new side of the boundary */
  return gsl_root_fsolver_x_upper(s->root) <= h ? gsl_root_fsolver_x_upper(s->root) : x;
}

static void toggle_load(gd_sim *s) {
  if (s->st.load_high)
    set_load(s, s->T20, 0);
  else
    set_load(s, s->T2hi, 1);
}

/* the literal load law evaluated at a sub-step end while it slides on its threshold:
   toggle_load without branches (the switch comes at about every other step, which no branch
   predictor foresees; without one the jump is 0.0 and changes nothing). 1 if it switched, and
   then the episode's countdown restarts */
static inline __attribute__((always_inline)) int slide_toggle(gd_sim *s) {
  sim_dyn *st = &s->st;
  const double s_end = s->sigma2 * (s->w[1] + ST_V(st)[GD_DOF_THX2]);
  const int hi = st->load_high;
  const int sw = hi ? s_end < s->thr_down : s_end > s->thr_up;
  jump_load(s, sw ? (hi ? s->T20 : s->T2hi) : st->T2);
  st->load_high = hi ^ sw;
  st->last_switch = sw ? st->t : st->last_switch;
  st->stats.load_switches += (unsigned)sw;
  st->stats.sliding_switches += (unsigned)sw;
  st->sliding = sw ? SLIDE_HOLD : st->sliding;
  return sw;
}

/* divergence check of the accepted state with mesh evaluation me: a NaN or Inf anywhere in q,
   v, a shows in p or p' (each enters V.q or V.v, and NaN * 0 is NaN) */
static int diverged(gd_sim *s, const mesh_eval *me, gd_error *err) {
  double p = me->p;
  int bad = !isfinite(p + me->pd);
  if (bad || fabs(p) > 1e-3) {
    publish(s);
    GD_FAIL(err, GD_EDIVERGE, "simulation diverged at t = %.9g s: %s (p = %g m)", s->st.t,
            bad ? "state not finite" : "|p| > 1 mm", p);
  }
  return GD_OK;
}

/* the predictor of a sub-step of length h from the current state: the linear extrapolation
   2 a0 - a_prev of the acceleration after a sub-step of the same length, else a0 */
static inline int extrapolate(const gd_sim *s, double h) {
  return fabs(h - s->st.h_prev) <= 1e-9 * h;
}

/* the ends of the last accepted sub-step as history points (their thx2 accelerations before
   the load jumps at those instants, as accept() records them) */
static void point_start(const sim_dyn *st, hist_point *p) {
  fill_point(p, st->t_start, st->bq[st->ip], st->bv[st->ip], st->ba[st->ip], st->T2_step);
  p->a[GD_DOF_THX2] = st->a2_start;
}
static void point_end(const sim_dyn *st, hist_point *p) {
  fill_point(p, st->t, ST_Q(st), ST_V(st), ST_A(st), st->T2_step);
  p->a[GD_DOF_THX2] = st->a2_end;
}

/* the nominal step's fast path: one trial over the whole step from a grid point, without a
   load schedule, written into the free state buffer; when it is accepted as it is (no
   contact change, no load threshold crossed, converged) it is committed here by rotating
   the buffers, with the public state written alongside, and 1 is returned. Its ends stay in
   the buffers (st->fast_last): no history point is written. Otherwise 0, with the trial's
   status in *rc and its end in the free buffer and out_me, which the general loop of
   gd_sim_step takes as its first trial (the same call) */
static int step_fast(gd_sim *s, long long n1, double target, int *rc, gd_error *err) {
  sim_dyn *st = &s->st;
  const int in = free_buf(st);
  mesh_eval *const me = &s->out_me;
  *rc = newmark(s, st->t, target, n1, ST_Q(st), ST_V(st), ST_A(st), ST_APREV(st),
                extrapolate(s, target - st->t), st->T2, st->bq[in], st->bv[in], st->ba[in], me);
  if (*rc != GD_OK) return 0;
  if (s->b > 0.0 && contact_state(s, me->p) != st->contact) return 0;
  if (!st->sliding) {
    double se = s->sigma2 * (s->w[1] + st->bv[in][GD_DOF_THX2]);
    if (st->load_high ? se < s->thr_down : se > s->thr_up) return 0;
  }
  /* commit (accept() without the copies) */
  commit(st, target);
  st->fast_last = 1;
  st->n = n1;
  if (!(fabs(me->p) <= 1e-3)) {
    *rc = diverged(s, me, err);
    return 1;
  }
  /* the sliding law at the step end; a whole nominal step without a switch counts down the
     episode (as at the end of gd_sim_step), without a branch on the switch */
  if (st->sliding) st->sliding -= !slide_toggle(s);
  /* the public state, after the load jump (if any) */
  make_state_me(s, me, target, ST_Q(st), ST_V(st), ST_A(st), st->T2, st->contact, st->load_high,
                &s->out);
  *rc = GD_OK;
  return 1;
}

/* the nominal step n1 - 1 -> n1 (grid times tn -> target) in sub-steps: events, halving, the
   load schedule; trial = 1 if the fast path's trial (status trial_rc, its end in the free
   buffer and out_me) is the first sub-step's. Apart from gd_sim_step, so that the fast path
   saves and restores only the registers it uses */
static __attribute__((noinline)) int step_general(gd_sim *s, long long n1, double tn,
                                                  double target, int trial, int trial_rc,
                                                  gd_error *err) {
  sim_dyn *st = &s->st;
  const long long KU = s->KU; /* nominal step in units of dt / 2^maxh */
  const double hmin = s->hmin;
  long long kend = KU;
  int L = 0, nev = 0;
  const unsigned long long switches0 = st->stats.load_switches;
  /* the trial steps' mesh evaluations go straight to out_me: after the loop it holds the last
     accepted one's when have_me (every trial after an accepted one is itself accepted or
     followed by one) */
  mesh_eval *const mep = &s->out_me;
  hist_point p0, p1;

  /* the last accepted point starts this step's history (no copy while there is room; after
     a fast step it is in the buffers) */
  if (st->fast_last) {
    s->h0 = 0;
    point_end(st, &s->hist[0]);
    st->fast_last = 0;
  } else {
    s->h0 += s->nh - 1;
    if (s->h0 + HIST_ROOM >= HIST_CAP) {
      s->hist[0] = s->hist[s->h0];
      s->h0 = 0;
    }
  }
  s->nh = 1;
  if (trial) {
    /* the fast path's trial, from the free buffer to the history slot */
    const int in = free_buf(st);
    fill_point(next_slot(s), target, st->bq[in], st->bv[in], st->ba[in], st->T2);
  }
  int have_me = 0;
  while (st->t < target) {
    double t_end = kend >= KU ? target : tn + (double)kend * hmin;
    double t1 = t_end;

    /* open-loop schedule: step exactly onto the next switch time */
    if (s->sch_n > 0 && st->sched_pos < s->sch_n) {
      double ts = s->sch_t[st->sched_pos];
      if (ts <= st->t + s->minsub) {
        set_load(s, s->sch_l[st->sched_pos], s->sch_l[st->sched_pos] > s->T20);
        st->sched_pos++;
        continue;
      }
      if (ts < t1 - s->minsub) t1 = ts;
    }

    /* trial step, written into the next history slot */
    hist_point *tp = next_slot(s);
    int rc = trial_rc;
    if (!trial)
      rc = newmark(s, st->t, t1, t1 == target ? n1 : -1, ST_Q(st), ST_V(st), ST_A(st),
                   ST_APREV(st), extrapolate(s, t1 - st->t), st->T2, tp->q, tp->v, tp->a, mep);
    trial = 0;
    if (rc == GD_ENOCONV && L < s->maxh) {
      L++;
      long long mid = kend - (KU >> L);
      if (tn + (double)mid * hmin > st->t + s->minsub) kend = mid;
      continue;
    }
    if (rc != GD_OK) {
      publish(s);
      GD_FAIL(err, rc, "%s at t = %.9g s (step %lld)",
              rc == GD_ENOCONV ? "Newton iteration did not converge" : "simulation diverged",
              st->t, n1);
    }
    int cnew = contact_state(s, mep->p);
    int cc = s->b > 0.0 && cnew != st->contact;

    /* halve: redo a step that changes contact state in halves */
    if (cc && s->mode == GD_TRANSITIONS_HALVE && L < s->maxh) {
      L++;
      long long mid = kend - (KU >> L);
      if (tn + (double)mid * hmin > st->t + s->minsub) kend = mid;
      continue;
    }

    /* events inside the trial step: contact (locate) and the load controller */
    double h = t1 - st->t, tau = h;
    int kind = 0; /* 1 contact, 2 load */
    int cflag = st->contact;
    double lev = 0.0;
    double se = s->sigma2 * (s->w[1] + tp->v[GD_DOF_THX2]);
    int maybe_load = s->sch_n == 0 && !st->sliding &&
                     (st->load_high ? se < s->thr_down : se > s->thr_up);
    if (nev < MAX_EVENTS && (maybe_load || (cc && s->mode == GD_TRANSITIONS_LOCATE))) {
      fill_point(&p0, st->t, ST_Q(st), ST_V(st), ST_A(st), st->T2);
      fill_point(&p1, t1, tp->q, tp->v, tp->a, st->T2);
      if (cc && s->mode == GD_TRANSITIONS_LOCATE) {
        double pb = st->contact == 1 ? s->b : (st->contact == -1 ? -s->b : (cnew == 1 ? s->b : -s->b));
        root_ctx c = {s, &p0, &p1, pb, 0};
        tau = locate(s, &c);
        kind = 1;
        lev = pb;
        cflag = st->contact != 0 ? 0 : cnew;
      }
      double tl, ll;
      if (load_crossing(s, &p0, &p1, &tl, &ll) && (kind == 0 || tl < tau)) {
        tau = tl;
        kind = 2;
        lev = ll;
      }
      /* from the interpolant's estimate to the Newmark trajectory's own crossing (a few
         Newmark solves per event; a sliding load law switches on the grid instead, below) */
      if (kind != 0 && tau > 0.0) tau = refine(s, kind == 2 ? 1 : 0, lev, h, tau);
      /* sliding mode of the literal law: the load switched at this very instant and the speed
         turns straight back across the threshold (the torque step reverses its slope), so the
         located switches would accumulate at one instant (Zeno). The law then switches at
         sub-step ends until a nominal step passes without a switch (doc/theory.md §6);
         load.hysteresis_ratio > 0 avoids the sliding mode */
      if (kind == 2 && tau <= s->minsub && st->last_switch == st->t) {
        kind = 3;
        tau = h;
        st->sliding = SLIDE_HOLD;
      }
    }
    if (kind != 0 && tau < h - s->minsub) {
      nev++;
      if (tau > s->minsub) {
        /* step exactly to the event (from the current state: the predictor a0, as refine) */
        double te = st->t + tau;
        rc = newmark(s, st->t, te, -1, ST_Q(st), ST_V(st), ST_A(st), ST_A(st), 0, st->T2, tp->q, tp->v,
                     tp->a, mep);
        if (rc != GD_OK) {
          publish(s);
          GD_FAIL(err, rc, "event step failed at t = %.9g s", te);
        }
        accept(s, te);
        have_me = 0;
        if ((rc = diverged(s, mep, err)) != GD_OK) return rc;
      }
      if (kind == 2) {
        toggle_load(s);
      } else {
        st->contact = cflag;
        st->last_event = st->t;
        st->stats.events++;
      }
      continue;
    }

    /* accept the trial step */
    accept(s, t1);
    have_me = 1;
    if ((rc = diverged(s, mep, err)) != GD_OK) return rc;
    if (kind == 2) {
      toggle_load(s);
    } else if (kind == 1) {
      st->contact = cflag;
      st->last_event = t1;
      st->stats.events++;
    }
    if (st->sliding && s->sch_n == 0) slide_toggle(s);
    if (s->b > 0.0 && contact_state(s, mep->p) != st->contact && kind != 1) {
      /* a straddling step accepted (halve at dt / 2^max, or events exhausted) */
      st->contact = contact_state(s, mep->p);
      st->last_event = t1;
      st->stats.events++;
    }
    if (s->sch_n > 0 && st->sched_pos < s->sch_n && s->sch_t[st->sched_pos] == t1) {
      set_load(s, s->sch_l[st->sched_pos], s->sch_l[st->sched_pos] > s->T20);
      st->sched_pos++;
    }
    if (t1 == t_end && kend < KU) {
      /* back to coarser pieces where the grid allows */
      while (L > 0 && kend % (KU >> (L - 1)) == 0) L--;
      kend += KU >> L;
    }
  }
  st->n = n1;
  st->t = target;
  /* SLIDE_HOLD nominal steps (1 ms at the paper's dt, more than a mesh period) without a
     switch end the sliding episode */
  if (st->sliding > 0 && st->stats.load_switches == switches0) st->sliding--;
  if (have_me && s->hist[s->h0 + s->nh - 1].t == target)
    make_state_me(s, mep, st->t, ST_Q(st), ST_V(st), ST_A(st), st->T2, st->contact, st->load_high,
                  &s->out);
  else
    publish(s);
  return GD_OK;
}

int gd_sim_step(gd_sim *s, gd_error *err) {
  if (!s) GD_FAIL(err, GD_EINVAL, "gd_sim_step: sim is NULL");
  sim_dyn *st = &s->st;
  const double dt = s->dt;
  const long long n1 = st->n + 1;
  const double tn = (double)st->n * dt;
  const double target = (double)n1 * dt;
  /* the common case first; its trial, if not committed there, is the loop's first */
  if (s->sch_n == 0 && st->t == tn) {
    int trial_rc = GD_OK;
    if (step_fast(s, n1, target, &trial_rc, err)) return trial_rc;
    return step_general(s, n1, tn, target, 1, trial_rc, err);
  }
  return step_general(s, n1, tn, target, 0, GD_OK, err);
}

/* ---------------------------------------------------------------- queries and state */

int gd_sim_interpolate(const gd_sim *s, double t, gd_state *out) {
  if (!s || !out) return GD_EINVAL;
  /* find the accepted sub-step of the last gd_sim_step containing t */
  const hist_point *hs = s->hist + s->h0;
  size_t nh = s->nh;
  hist_point ends[2];
  if (s->st.fast_last) {
    /* a fast step: its ends are the state buffers */
    point_start(&s->st, &ends[0]);
    point_end(&s->st, &ends[1]);
    hs = ends;
    nh = 2;
  }
  const hist_point *p0 = NULL, *p1 = NULL;
  if (nh >= 2 && t >= hs[0].t && t <= hs[nh - 1].t) {
    for (size_t i = 1; i < nh; i++) {
      if (t <= hs[i].t) {
        p0 = &hs[i - 1];
        p1 = &hs[i];
        break;
      }
    }
  }
  if (!p0) {
    if (t == s->st.t) {
      *out = s->out;
      return GD_OK;
    }
    return GD_ERANGE;
  }
  double h = p1->t - p0->t, tau = t - p0->t;
  if (!(h > 0.0)) {
    *out = s->out;
    return GD_OK;
  }
  /* q: Hermite on (q, v); v: Hermite on (v, a); a: linear */
  double q[GD_NDOF], v[GD_NDOF], a[GD_NDOF];
  double w = tau / h;
  for (int i = 0; i < GD_NDOF; i++) {
    q[i] = hermite(p0->q[i], p0->v[i], p1->q[i], p1->v[i], h, tau);
    v[i] = hermite(p0->v[i], p0->a[i], p1->v[i], p1->a[i], h, tau);
    a[i] = (1.0 - w) * p0->a[i] + w * p1->a[i];
  }
  int contact = s->st.contact;
  if (s->b > 0.0) {
    mesh_eval me;
    mesh_at(s, t, q, v, &me);
    contact = contact_state(s, me.p);
  }
  make_state(s, t, q, v, a, p1->T2, contact, p1->T2 > s->T20, out);
  return GD_OK;
}

int gd_sim_set_state(gd_sim *s, double t, const double q[GD_NDOF], const double v[GD_NDOF],
                     gd_error *err) {
  if (!s || !q || !v) GD_FAIL(err, GD_EINVAL, "gd_sim_set_state: NULL argument");
  if (!isfinite(t)) GD_FAIL(err, GD_EINVAL, "gd_sim_set_state: t is not finite");
  for (int i = 0; i < GD_NDOF; i++)
    if (!isfinite(q[i]) || !isfinite(v[i]))
      GD_FAIL(err, GD_EINVAL, "gd_sim_set_state: %s is not finite", gd_dof_name(i));
  sim_dyn *st = &s->st;
  st->t = t;
  /* grid index: the nominal point at or just before t */
  st->n = (long long)floor(t / s->dt + 1e-9);
  double *sq = ST_Q(st), *sv = ST_V(st);
  memcpy(sq, q, sizeof ST_Q(st));
  memcpy(sv, v, sizeof ST_V(st));
  sv[GD_DOF_THX1] -= s->w[0];
  sv[GD_DOF_THX2] -= s->w[1];
  if (s->sch_n > 0) schedule_seek(s, t);
  mesh_eval me;
  mesh_at(s, t, sq, sv, &me);
  st->contact = contact_state(s, me.p);
  eom_accel(s, t, sq, sv, st->T2, ST_A(st));
  forget_history(s);
  s->h0 = 0;
  fill_point(&s->hist[0], t, sq, sv, ST_A(st), st->T2);
  s->nh = 1;
  st->fast_last = 0;
  st->a2_end = ST_A(st)[GD_DOF_THX2];
  publish(s);
  return GD_OK;
}

int gd_sim_set_load_schedule(gd_sim *s, const double *switch_times, const double *levels,
                             size_t n, gd_error *err) {
  if (!s) GD_FAIL(err, GD_EINVAL, "gd_sim_set_load_schedule: sim is NULL");
  if (n > 0 && (!switch_times || !levels))
    GD_FAIL(err, GD_EINVAL, "gd_sim_set_load_schedule: NULL arrays");
  for (size_t i = 0; i < n; i++) {
    if (!isfinite(levels[i]) || (i > 0 && !(switch_times[i] > switch_times[i - 1])))
      GD_FAIL(err, GD_EINVAL, "gd_sim_set_load_schedule: entry %zu: times must increase and "
              "levels be finite", i);
  }
  double *nt = NULL, *nl = NULL;
  if (n > 0) {
    nt = malloc(n * sizeof *nt);
    nl = malloc(n * sizeof *nl);
    if (!nt || !nl) {
      free(nt);
      free(nl);
      GD_FAIL(err, GD_ENOMEM, "gd_sim_set_load_schedule: out of memory");
    }
    memcpy(nt, switch_times, n * sizeof *nt);
    memcpy(nl, levels, n * sizeof *nl);
  }
  free(s->sch_t);
  free(s->sch_l);
  s->sch_t = nt;
  s->sch_l = nl;
  s->sch_n = n;
  double T2old = s->st.T2;
  if (n > 0) {
    schedule_seek(s, s->st.t);
  } else {
    s->st.sched_pos = 0;
    s->st.T2 = s->st.load_high ? s->T2hi : s->T20;
  }
  double T2new = s->st.T2;
  s->st.T2 = T2old;
  jump_load(s, T2new);
  publish(s);
  return GD_OK;
}

int gd_sim_save(const gd_sim *s, gd_sim_snapshot *out, gd_error *err) {
  if (!s || !out) GD_FAIL(err, GD_EINVAL, "gd_sim_save: NULL argument");
  _Static_assert(sizeof(sim_dyn) <= sizeof out->bytes, "snapshot too small");
  memset(out, 0, sizeof *out);
  sim_dyn st = s->st;
  if (st.fast_last) {
    point_start(&s->st, &st.last0);
    point_end(&s->st, &st.last1);
    st.fast_last = 0; /* restored as history points */
  } else {
    const hist_point *hs = s->hist + s->h0;
    st.last0 = hs[s->nh >= 2 ? s->nh - 2 : 0];
    st.last1 = hs[s->nh - 1];
  }
  memcpy(out->bytes, &st, sizeof st);
  out->size = sizeof s->st;
  return GD_OK;
}

int gd_sim_restore(gd_sim *s, const gd_sim_snapshot *in, gd_error *err) {
  if (!s || !in) GD_FAIL(err, GD_EINVAL, "gd_sim_restore: NULL argument");
  sim_dyn st;
  if (in->size != sizeof st) GD_FAIL(err, GD_EINVAL, "gd_sim_restore: snapshot of another size");
  memcpy(&st, in->bytes, sizeof st);
  if (st.magic != SNAP_MAGIC || st.size != sizeof st)
    GD_FAIL(err, GD_EINVAL, "gd_sim_restore: not a geardyn sim snapshot");
  if (st.sched_pos > s->sch_n && s->sch_n > 0)
    GD_FAIL(err, GD_EINVAL, "gd_sim_restore: schedule position beyond the schedule set");
  if (st.ic < 0 || st.ic > 2 || st.ip < 0 || st.ip > 2 || st.ic == st.ip || st.fast_last != 0)
    GD_FAIL(err, GD_EINVAL, "gd_sim_restore: not a geardyn sim snapshot");
  s->st = st;
  s->h0 = 0;
  s->hist[0] = st.last0;
  s->hist[1] = st.last1;
  s->nh = st.last1.t > st.last0.t ? 2 : 1;
  if (s->nh == 1) s->hist[0] = st.last1;
  publish(s);
  return GD_OK;
}
