/* SPDX-License-Identifier: GPL-3.0-or-later */
/* dynamics.h: the simulation's private types (struct gd_sim, its state buffers and step
   history), the periodic phases and the inline k_m table, and the functions the dynamics
   files share: forces.c (equations of motion), newmark.c (the step), events.c (event
   functions, location and refinement), sim.c (lifecycle, the stepping loop, queries) */
#ifndef GEARDYN_SRC_DYNAMICS_SIM_INTERNAL_H_
#define GEARDYN_SRC_DYNAMICS_SIM_INTERNAL_H_

#include <gsl/gsl_roots.h>
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "gd_internal.h"

enum {
  MAX_NEWTON = 50,        /* Newton iterations per (sub)step before GD_ENOCONV */
  MAX_EVENTS = 64,        /* located events per nominal step (guards sliding modes) */
  HIST_CAP = 512,         /* accepted sub-steps kept for gd_sim_interpolate */
  SLIDE_HOLD = 100,       /* nominal steps without a switch that end a sliding episode */
  TRIG_BLOCK = 256,       /* grid steps between exact evaluations of the periodic phases */
  MAX_LEVELS = 31,        /* dyadic sub-step sizes dt / 2^L with a cached Jacobian */
  SNAP_MAGIC = 0x67645333 /* "gdS3": three state buffers */
};

/* one accepted (sub)step end: enough for the cubic Hermite interpolant */
typedef struct hist_point {
  /* the step moves these in 16-byte pairs: 16-byte aligned (in the slots of the calloc'd
     history too, the size being a multiple of 16), so that no access splits a cache line */
  _Alignas(16) double q[GD_NDOF];
  double v[GD_NDOF], a[GD_NDOF]; /* v relative rates */
  double t;
  double T2; /* load torque during the sub-step ending here */
} hist_point;

/* where the last step's ends are: points of the history, or the state buffers (a fast step
   writes no history point) */
typedef enum ends_place { ENDS_IN_HISTORY = 0, ENDS_IN_BUFFERS = 1 } ends_place;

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
  int ends;                /* an ends_place: where the last step's ends are (sim.c,
                              last_step_points); after a fast step the buffers ip and ic with
                              t_start, a2_start, a2_end and T2_step below */
  double t_start;          /* s, start of the last accepted sub-step */
  double a2_start, a2_end; /* its thx2 accelerations at both ends before the load jumps there */
  double T2_step;          /* N m, the load during it */
  double h_prev;           /* s, length of that sub-step; 0: no predictor history */
  double ste_ref;          /* rad, ord phi1 of the STE slow-phase reference */
  double ste_rs, ste_rc;   /* its sine and cosine; ste_rc = 0 and ste_rs = 0: not set */
  int contact;             /* a contact_side (forces.h): +1, 0, -1 (b > 0 only) */
  int load_high;           /* the load law's level: 1 at T_high */
  int sliding;             /* > 0 while the literal law slides on its threshold: switch at
                              sub-step ends; counts down the steps left without a switch */
  int slide;               /* 1 while the Filippov law slides: T2 is the equivalent torque
                              that holds the driven speed on the threshold (§6.1) */
  int ste_set;             /* the STE reference is valid */
  double T2;               /* N m, load torque in effect */
  double pi_int;           /* rad, the pi law's integral of e = |thx2'| - target */
  double pi_e;             /* rad/s, e at the midpoint of the sub-step being taken (pi) */
  int pi_hold;             /* 1: that sub-step's torque is at a limit that e pushes beyond, so
                              the integral holds (anti-windup) */
  double T2_from;          /* N m, while sliding: T2 at the start of the sub-step being taken */
  int slide_prev;          /* the last accepted sub-step was a sliding one (from T2_from) */
  double last_switch;      /* s, -1 if none */
  double last_event;       /* s, -1 if none */
  unsigned long long sched_pos;  /* next schedule entry */
  gd_sim_stats stats;
  hist_point last0, last1; /* ends of the last accepted sub-step */
  double T1;               /* N m, a drive callback's torque, held over the sub-step being
                              taken (smooth_begin) */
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
  double ic1;        /* 2 / h */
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

/* how k_m is evaluated: gd_mesh_stiffness itself (a mesh of fewer than 4 positions), or the
   inline table of the mesh's interpolant, linear or cubic */
typedef enum table_mode { TABLE_DIRECT = 0, TABLE_LINEAR = 1, TABLE_CUBIC = 2 } table_mode;

/* the load torque law of the closed loop (forces.h): a relay with hysteresis on the driven
   speed s = sigma2 (w2 + thx2'), which raises T2 to T_high above thr_up and lowers it to
   T_low below thr_down */
typedef struct load_law {
  double sigma2;           /* sign of w2: s is |w2 + thx2'| near the rigid rolling */
  double thr_up, thr_down; /* rad/s */
  double T_low, T_high;    /* N m */
  int filippov;            /* the Filippov treatment of its sliding mode (load.sliding:
                              filippov and no band, thr_up = thr_down) */
  double v_slide;          /* rad/s, thx2' (relative) on the threshold: sigma2 thr_up - w2 */
  /* the smooth laws (doc/theory.md §6.2): T2 evaluated once per sub-step, at its midpoint */
  int smooth;              /* a smooth_law: SMOOTH_NONE (relay, constant), SMOOTH_PI, ... */
  double T0;               /* N m, T2(0) */
  double kp, ki;           /* pi: N m s/rad, N m/rad */
  double target;           /* rad/s, pi: the speed it holds */
  double T_min, T_max;     /* N m, pi: the torque's limits */
  double kq;               /* N m s^2/rad^2, quadratic */
} load_law;

/* the smooth load laws */
enum smooth_law { SMOOTH_NONE = 0, SMOOTH_PI = 1, SMOOTH_QUADRATIC = 2,
                  SMOOTH_CALLBACK = 3 /* torque callbacks (gd_inputs), then the law cb_law */ };

/* how the drive torque T1 is formed (ctx_make) */
enum drive_mode {
  DRIVE_TIME = 0,  /* eq. (18), phase om t */
  DRIVE_ANGLE = 1, /* eq. (18), phase n theta1 (drive.ripple_order n), at the step's predicted
                      angle */
  DRIVE_TABLE = 2, /* drive.table, linear in t */
  DRIVE_HELD = 3   /* a drive callback's torque st.T1, held over the sub-step (smooth_begin) */
};

struct gd_sim {
  /* hot constants first, contiguous */
  _Alignas(16) double M[GD_NDOF];
  double C[GD_NDOF], K[GD_NDOF], V[GD_NDOF], F0[GD_NDOF];
  double Vd[GD_NDOF];              /* V with the tilt rows (thy, thz) zeroed */
  double rscale[GD_NDOF];          /* residual weights: 1 for forces, 1/rb for moments */
  double qscale[GD_NDOF];          /* displacement weights: 1 for m, rb for rad */
  double kfac, cm, b, fscale;
  double w[2], rb[2], J[2];
  double Tm, Tf, om;
  double ripple_n;                 /* drive.ripple_order (DRIVE_ANGLE) */
  int drive_mode;                  /* a drive_mode */
  double e_m, e_r, ord;
  double dt, idt;
  double tolF, tolq;
  load_law law;                    /* the closed loop's load torque (forces.h) */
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
  unsigned long long more_calls;    /* calls of newmark's further corrections (for the tests) */
  /* k_m table evaluated here: the mesh's own interpolant as one cubic in the fraction b of
     each interval, k = c0 + c1 b + c2 b^2 + c3 b^3 (power form: a short dependency chain in
     the step), made from the mesh's node values and spline (gdi_table_build) */
  int tab_mode;                    /* a table_mode */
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
  jac_level lev_slide[MAX_LEVELS]; /* the same for sliding steps (thx2's row fixed, §6.1) */
  grid_trig drive;                 /* drive torque phase om t */
  const double *dtab_t, *dtab_T;   /* drive.table (DRIVE_TABLE): the model's rows */
  size_t dtab_n, dtab_hint;        /* its rows, and the interval of the last lookup */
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
  size_t nh;                       /* the points of the last general step: hist[0 .. nh - 1] */
  gsl_root_fsolver *root;
  /* the last Newmark step of the Filippov law's event refinement (events.c): from the state
     at t0 with load T2 (sliding or not) to t1, so that the step to the event is not solved
     again */
  struct {
    int valid, slide;
    double t0, t1, T2;
    _Alignas(16) double q[GD_NDOF];
    double v[GD_NDOF], a[GD_NDOF];
    mesh_eval me;
  } evc;
  /* the torque callbacks of the model's gd_inputs (smooth_begin); a drive callback's torque
     is st.T1 (DRIVE_HELD) */
  gd_torque_fn cb_drive, cb_load;
  void *cb_drive_ctx, *cb_load_ctx;
  int cb_law;                      /* a smooth_law: the load's under callbacks without a load
                                      callback (SMOOTH_NONE: relay, constant) */
};

/* ---------------------------------------------------------------- phases and the k_m table */

/* floor(y), exact: by the integer conversion where |y| < 2^52, else the library's */
static inline double fast_floor(double y) {
  if (!(fabs(y) < 4.5e15)) return floor(y);
  double f = (double)(long long)y; /* truncation toward zero */
  return f > y ? f - 1.0 : f;
}

/* x - 2 pi floor(x / 2 pi): within a few ulp of x, the reduction used for every phase */
static inline double reduce_2pi(double x) { return x - 2.0 * M_PI * floor(x * (0.5 / M_PI)); }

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

/* k_m at a table position (TABLE_LINEAR or TABLE_CUBIC): (c0 + c1 b) + b^2 (c2 + c3 b) */
static inline double table_at(const gd_sim *s, kpos kp) {
  const double *c = s->tab_c[kp.i];
  double b = kp.b;
  return (c[0] + c[1] * b) + (b * b) * (c[2] + c[3] * b);
}

/* dk_m/dtheta at a table position (TABLE_LINEAR or TABLE_CUBIC): the derivative of the same cubic */
static inline double table_slope(const gd_sim *s, kpos kp) {
  const double *c = s->tab_c[kp.i];
  double b = kp.b;
  return (c[1] + b * (2.0 * c[2] + 3.0 * b * c[3])) * s->tab_istep;
}

/* k_m at a phase x in [0, tab_period): the mesh's own interpolant, inline */
static inline double table_k(const gd_sim *s, double x) {
  if (s->tab_mode == TABLE_DIRECT) return gd_mesh_stiffness(s->mesh, x);
  double u = x * s->tab_istep; /* 0 <= u < n + a few ulp */
  long i = (long)u;
  if (i >= (long)s->tab_n) i = (long)s->tab_n - 1;
  kpos kp = {i, u - (double)i};
  return table_at(s, kp);
}

/* cubic Hermite of x over [0, h] from values x0, x1 and slopes d0, d1, at tau */
static inline double hermite(double x0, double d0, double x1, double d1, double h, double tau) {
  double sg = tau / h, s2 = sg * sg, s3 = s2 * sg;
  return (2.0 * s3 - 3.0 * s2 + 1.0) * x0 + (s3 - 2.0 * s2 + sg) * h * d0 +
         (3.0 * s2 - 2.0 * s3) * x1 + (s3 - s2) * h * d1;
}

static inline void fill_point(hist_point *p, double t, const double *q, const double *v,
                              const double *a, double T2) {
  p->t = t;
  memcpy(p->q, q, sizeof p->q);
  memcpy(p->v, v, sizeof p->v);
  memcpy(p->a, a, sizeof p->a);
  p->T2 = T2;
}

/* ---------------------------------------------------------------- events */

/* what a trial sub-step runs into: nothing, a contact change, a crossing of the load law's
   threshold, or the sliding mode of the load law (its switches at sub-step ends) */
typedef enum event_kind { EV_NONE = 0, EV_CONTACT, EV_LOAD, EV_SLIDING, EV_SLIDE_EXIT } event_kind;

/* the event functions: the mesh displacement p, the load law's speed, or the equivalent
   torque of a Filippov sliding step */
typedef enum event_fn { FN_MESH_P = 0, FN_LOAD_SPEED, FN_SLIDE_TORQUE } event_fn;

/* the first event of a trial sub-step */
typedef struct sim_event {
  event_kind kind;
  double tau;   /* s after the sub-step's start (its length h if none) */
  double level; /* the boundary crossed: p = +-b, the load law's threshold, or the torque
                   level where sliding ends */
  int side;     /* EV_CONTACT: the contact side from the event on (a contact_side) */
} sim_event;

/* ---------------------------------------------------------------- shared functions */

/* newmark.c: one Newmark step of size t1 - t0 from (q0, v0, a0) at load T2 into (q, v, a)
   and the end's mesh values *me (t1 grid point n1, or n1 = -1; predictor a0, or 2 a0 - aprev
   with extrap = 1): GD_OK, GD_ENOCONV or GD_EDIVERGE. slide = 1: a Filippov sliding step,
   whose end rate of thx2 is the threshold's (law.v_slide) and whose T2 is the unknown of
   thx2's row (load_equivalent of the end; the T2 given is not used) */
int gdi_newmark(gd_sim *s, double t0, double t1, long long n1, const double *restrict q0,
                const double *restrict v0, const double *restrict a0,
                const double *restrict aprev, int extrap, double T2, int slide,
                double *restrict q, double *restrict v, double *restrict a,
                mesh_eval *restrict me);

/* events.c: the first event inside the trial sub-step from the current state to its end tp
   at t1, whose contact side is cnew (cc: another than the current): with `transitions:
   locate` the contact change, and the load law's crossing (closed loop), located on the
   interpolant and refined on the Newmark trajectory; a load switch at the very instant of
   the last one is the sliding mode (EV_SLIDING, tau = h). EV_NONE with tau = h if none */
sim_event gdi_event_find(gd_sim *s, const hist_point *tp, double t1, int cnew, int cc);

/* events.c: the step to an event at te from the current state, if the last refinement
   evaluated it (into q, v, a, *me): 1, else 0 */
int gdi_event_step_cached(gd_sim *s, double te, double *q, double *v, double *a, mesh_eval *me);

/* newmark.c: the Jacobian of step h without its gyroscopic blocks (needs s->Vd); slide: of
   a sliding step, without thx2's row and column (its acceleration is fixed) */
void gdi_level_fill(const gd_sim *s, double h, int slide, jac_level *lv);

/* sim.c: the accepted points of the last gd_sim_step in time order and their number (the
   history, or the fast step's two ends made into tmp); for tangent.c */
size_t gdi_sim_last_points(const gd_sim *s, hist_point tmp[2], const hist_point **pts);

#endif
