/* SPDX-License-Identifier: GPL-3.0-or-later */
/* sim.c: the simulation's lifecycle, its state buffers and step history, the nominal step
   (the fast path and the general loop of sub-steps: halving, events, the load law's switches,
   the schedule), interpolation and snapshots. The equations of motion are forces.{h,c}, the
   Newmark step newmark.c, the event functions events.c (doc/theory.md §5-8) */
#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "forces.h"
#include "tangent.h"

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

/* ---------------------------------------------------------------- state bookkeeping */

static int callbacks_initial(gd_sim *s, gd_error *err);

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
  gdi_mesh_at(s, t, q, v, &me);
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
  s->st.load_high = load_level_of(&s->law, s->st.T2);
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
  st->stats.filippov_T2_min = GD_INF;
  st->stats.filippov_T2_max = -GD_INF;
  st->ic = 0;
  st->ip = 1;
  if (s->sch_n > 0) {
    schedule_seek(s, 0.0);
  } else {
    st->T2 = s->law.T_low;
    st->load_high = 0;
  }
  forget_history(s);
  s->evc.valid = 0;
  if (s->cb_drive) st->T1 = gd_model_drive_torque(s->m, 0.0);
  gdi_initial_state(s, st->T2, ST_Q(st), ST_V(st), ST_A(st), &st->contact);
  int rc = callbacks_initial(s, err);
  if (rc) return rc;
  fill_point(&s->hist[0], 0.0, ST_Q(st), ST_V(st), ST_A(st), st->T2);
  s->nh = 1;
  st->ends = ENDS_IN_HISTORY;
  st->a2_end = ST_A(st)[GD_DOF_THX2];
  publish(s);
  return GD_OK;
}

/* the Newmark step's constants: residual and displacement weights, V without the tilt rows
   and the tilt rows' V per gear, the Jacobian levels of the dyadic sub-step sizes, the norms
   of V for the acceptance bound */
static void step_constants_init(gd_sim *s) {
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
    gdi_level_fill(s, s->dt / (double)(1LL << L), 0, &s->lev[L]);
    gdi_level_fill(s, s->dt / (double)(1LL << L), 1, &s->lev_slide[L]);
  }
  s->vnorm_plain = 0.0;
  for (int i = 0; i < GD_NDOF; i++) {
    int tilt = i % 6 == 3 || i % 6 == 4;
    if (!tilt) s->vnorm_plain = fmax(s->vnorm_plain, fabs(s->V[i]) * s->rscale[i]);
    s->vnorm_all = fmax(s->vnorm_all, fabs(s->V[i]) * s->rscale[i]);
  }
}

/* the solver options a sim can run with: a finite step > 0, halvings in [0, 30], a tolerance
   >= 0 (0: the default 1e-10), known enum values */
static int check_solver(const gd_solver_opts *o, gd_error *err) {
  if (!(o->dt > 0.0) || !isfinite(o->dt))
    GD_FAIL(err, GD_ERANGE, "solver.dt: must be a finite step > 0 s, got %g", o->dt);
  if (o->max_halvings < 0 || o->max_halvings > 30)
    GD_FAIL(err, GD_ERANGE, "solver.max_halvings: must be an integer from 0 to 30, got %d",
            o->max_halvings);
  if (!(o->newton_tol >= 0.0) || !isfinite(o->newton_tol))
    GD_FAIL(err, GD_ERANGE, "solver.newton_tol: must be >= 0 (0: the default), got %g",
            o->newton_tol);
  if (o->transitions != GD_TRANSITIONS_HALVE && o->transitions != GD_TRANSITIONS_LOCATE)
    GD_FAIL(err, GD_ERANGE, "solver.transitions: must be halve or locate");
  if (o->initial_state != GD_INITIAL_REST && o->initial_state != GD_INITIAL_STATIC)
    GD_FAIL(err, GD_ERANGE, "solver.initial_state: must be rest or static");
  return GD_OK;
}

gd_sim *gd_sim_create(const gd_model *m, const gd_solver_opts *solver, gd_error *err) {
  if (!m) {
    gdi_fail(err, GD_EINVAL, "gd_sim_create: model is NULL");
    return NULL;
  }
  const gd_solver_opts *so = solver ? solver : &gd_model_case(m)->solver;
  if (check_solver(so, err) != GD_OK) return NULL;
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

  gdi_forces_init(s, c, g, &mat);
  s->dt = so->dt;
  s->idt = 1.0 / s->dt;
  s->maxh = so->max_halvings;
  s->mode = so->transitions;
  s->init = so->initial_state;
  s->minsub = 1e-9 * s->dt;
  s->KU = 1LL << s->maxh;
  s->hmin = s->dt / (double)s->KU;
  s->iM2 = 1.0 / s->M[GD_DOF_THX2];

  /* tolerances: force relative to the static mesh force; displacement at 1e-5 of the static
     mesh deflection (about 6e-13 m for the paper), never below 1e-15 m */
  double kmin, kmean, kmax;
  gd_mesh_stats(s->mesh, &kmin, &kmean, &kmax);
  double fs = fabs(mat.static_mesh_force);
  if (!(fs > 0.0)) fs = s->kfac * kmean * 1e-9; /* no load: the force of 1 nm of mesh deflection */
  s->fscale = fs;
  double tol = so->newton_tol > 0.0 ? so->newton_tol : 1e-10;
  s->tolF = tol * fs;
  s->tolq = fmax(1e-5 * fs / (s->kfac * kmean), 1e-15);
  /* the difference form of the residual omits only round-off of the full one (a few ulp of
     its largest term, below 1e-13 of the force scale); it may decide down to 1e-12 */
  s->diff_ok = tol >= 1e-12;
  step_constants_init(s);
  if (gdi_table_build(s, g->mesh_angle_period) != GD_OK) {
    gd_sim_free(s);
    gdi_fail(err, GD_ENOMEM, "gd_sim_create: out of memory");
    return NULL;
  }
  grid_trig_init(&s->drive, s->om, s->dt);
  grid_trig_init(&s->ste, s->ord * s->w[0], s->dt);

  if (gd_sim_reset(s, err) != GD_OK) {
    gd_sim_free(s);
    return NULL;
  }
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

/* ---------------------------------------------------------------- state buffers and history */

/* the slot after the last accepted point, where a trial step writes its end */
static inline hist_point *next_slot(gd_sim *s) { return &s->hist[s->nh]; }

/* the state buffer neither current nor the start of the last sub-step */
static inline int free_buf(const sim_dyn *st) { return 3 - st->ic - st->ip; }

/* the pi law's integral over a committed sub-step of length h (the midpoint rule) */
static inline void smooth_commit(sim_dyn *st, double h) {
  if (!st->pi_hold) st->pi_int += h * st->pi_e;
}

/* make the end of the sub-step to t1, already in the free buffer, the current state: the
   current one becomes the start of the sub-step (its acceleration the predictor's a_prev),
   and the ends' thx2 accelerations before load jumps and the load are kept for the
   interpolant (point_start, point_end) */
static void commit(sim_dyn *st, double t1) {
  const double h = t1 - st->t;
  st->h_prev = h;
  smooth_commit(st, h);
  st->slide_prev = st->slide;
  if (st->sliding) st->stats.sliding_time += h;
  if (st->slide) st->stats.filippov_time += h;
  /* the load's impulse: T2 constant over a sub-step, or the trapezoid of the equivalent
     torques of a sliding one's ends (Newmark's momentum balance) */
  st->stats.load_impulse += h * (st->slide ? 0.5 * (st->T2_from + st->T2) : st->T2);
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
  s->evc.valid = 0; /* the state moves on */
  memcpy(st->bq[in], p->q, sizeof st->bq[in]);
  memcpy(st->bv[in], p->v, sizeof st->bv[in]);
  memcpy(st->ba[in], p->a, sizeof st->ba[in]);
  p->t = t1;
  p->T2 = st->T2;
  commit(st, t1);
  s->nh++;
  if (s->nh >= HIST_CAP) {
    /* full (hundreds of sub-steps in one nominal step): keep the step's first point and the
       last, so that gd_sim_interpolate still covers the whole step, by one cubic over the
       sub-steps dropped */
    s->hist[1] = s->hist[s->nh - 1];
    s->nh = 2;
  }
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

/* the accepted points of the last step, in time order, and their number: the history, or
   after a fast step (ENDS_IN_BUFFERS) its two ends made from the state buffers into tmp. The
   one place that knows where they are (gd_sim_interpolate, gd_sim_save, history_begin) */
static size_t last_step_points(const gd_sim *s, hist_point tmp[2], const hist_point **pts) {
  if (s->st.ends == ENDS_IN_BUFFERS) {
    point_start(&s->st, &tmp[0]);
    point_end(&s->st, &tmp[1]);
    *pts = tmp;
    return 2;
  }
  *pts = s->hist;
  return s->nh;
}

/* a general step's history starts from the last accepted point */
static void history_begin(gd_sim *s) {
  hist_point tmp[2];
  const hist_point *pts;
  size_t n = last_step_points(s, tmp, &pts);
  s->hist[0] = pts[n - 1];
  s->nh = 1;
  s->st.ends = ENDS_IN_HISTORY;
}

/* ---------------------------------------------------------------- load switches, schedule */

/* the load law's switch to its other level at the current instant */
static void load_switch(gd_sim *s) {
  const int high = !s->st.load_high;
  set_load(s, load_torque(&s->law, high), high);
}

/* the load law evaluated at a sub-step end while it slides on its threshold (the sliding
   fallback): load_switch without branches (the switch comes at about every other step, which
   no branch predictor foresees; without one the jump is 0.0 and changes nothing). 1 if it
   switched, and then the episode's countdown restarts */
static inline __attribute__((always_inline)) int slide_toggle(gd_sim *s) {
  sim_dyn *st = &s->st;
  const double s_end = load_speed(s, ST_V(st)[GD_DOF_THX2]);
  const int hi = st->load_high;
  const int sw = load_crosses(&s->law, hi, s_end);
  jump_load(s, sw ? load_torque(&s->law, !hi) : st->T2);
  st->load_high = hi ^ sw;
  st->last_switch = sw ? st->t : st->last_switch;
  st->stats.load_switches += (unsigned)sw;
  st->stats.sliding_switches += (unsigned)sw;
  st->sliding = sw ? SLIDE_HOLD : st->sliding;
  return sw;
}

/* the sliding fallback begins (EV_SLIDING): the law switches at sub-step ends */
static void sliding_start(sim_dyn *st) { st->sliding = SLIDE_HOLD; }

/* at the end of a nominal step: SLIDE_HOLD nominal steps (1 ms at the paper's dt, more than a
   mesh period) without a switch end the sliding episode */
static void sliding_count_down(sim_dyn *st, unsigned long long switches0) {
  if (st->sliding > 0 && st->stats.load_switches == switches0) st->sliding--;
}

/* the Filippov law (doc/theory.md §6.1). The equivalent torque Teq of a sliding sub-step's end
   becomes the load in effect (before its commit: the sub-step's load and its end point's) */
static inline void slide_take(sim_dyn *st, double Teq) {
  st->T2_from = st->T2;
  st->T2 = Teq;
  st->stats.filippov_T2_min = Teq < st->stats.filippov_T2_min ? Teq : st->stats.filippov_T2_min;
  st->stats.filippov_T2_max = Teq > st->stats.filippov_T2_max ? Teq : st->stats.filippov_T2_max;
}

/* the law reaches its threshold (a located crossing, at the current instant): if both
   one-sided rates of the speed point at the threshold, sliding begins, at the torque that
   holds the speed there (thx2's acceleration 0: T2 - J2 a2, the predictor history taking the
   same jump), else the relay switches as without Filippov. The rate of thx2 is put on the
   threshold exactly (the located crossing leaves it within the event's tolerance, ~1e-12
   rad/s): a sliding step then keeps v = v_slide and a = 0 exactly, whatever its length,
   where an offset would come back as offset 2/h in its acceleration */
static void load_reach(gd_sim *s) {
  sim_dyn *st = &s->st;
  const double a2 = ST_A(st)[GD_DOF_THX2];
  if (!load_slides(s, a2, st->T2)) {
    load_switch(s);
    return;
  }
  ST_APREV(st)[GD_DOF_THX2] -= a2;
  ST_A(st)[GD_DOF_THX2] = 0.0;
  ST_V(st)[GD_DOF_THX2] = s->law.v_slide;
  slide_take(st, st->T2 - s->M[GD_DOF_THX2] * a2);
  st->slide = 1;
  st->load_high = 0;
  st->last_switch = st->t;
  st->stats.filippov_entries++;
}

/* sliding ends where the equivalent torque reaches a level (EV_SLIDE_EXIT, at the current
   instant): the law continues at that level, on the side the speed leaves to (T_high: above
   the threshold, T_low: below), T2 continuous (the jump is the event's round-off) */
static void slide_exit(gd_sim *s, double level) {
  sim_dyn *st = &s->st;
  const int high = level == s->law.T_high;
  jump_load(s, level);
  st->slide = 0;
  st->load_high = high;
  st->last_switch = st->t;
  st->stats.filippov_exits++;
}

/* the smooth load laws (pi, quadratic; doc/theory.md §6.2): T2 of the sub-step of length h
   from the current state, the law `law` at the sub-step's midpoint with the driven speed
   predicted there from the start (v + h/2 a: second order, as Newmark's step), held over the
   sub-step. The pi law's error at the midpoint and its anti-windup decision wait for the
   sub-step's commit (smooth_commit) */
static inline double smooth_torque(gd_sim *s, int law, double h) {
  sim_dyn *st = &s->st;
  const load_law *L = &s->law;
  const double speed =
      load_speed(s, ST_V(st)[GD_DOF_THX2] + 0.5 * h * ST_A(st)[GD_DOF_THX2]);
  double T2;
  if (law == SMOOTH_QUADRATIC) {
    T2 = L->kq * speed * speed;
  } else {
    const double e = speed - L->target;
    T2 = L->T0 + L->kp * e + L->ki * (st->pi_int + 0.5 * h * e);
    /* at a limit the integral holds while e pushes further into it (conditional
       integration) */
    st->pi_hold = 0;
    if (T2 > L->T_max) {
      T2 = L->T_max;
      st->pi_hold = e > 0.0;
    } else if (T2 < L->T_min) {
      T2 = L->T_min;
      st->pi_hold = e < 0.0;
    }
    st->pi_e = e;
  }
  return T2;
}

/* a jump of the drive torque at the current instant, as jump_load's of the load: only thx1's
   a jumps, the predictor history with it */
static void jump_drive(gd_sim *s, double T1) {
  double da = (T1 - s->st.T1) / s->M[GD_DOF_THX1];
  ST_A(&s->st)[GD_DOF_THX1] += da;
  ST_APREV(&s->st)[GD_DOF_THX1] += da;
  s->st.T1 = T1;
}

/* a torque callback's value T, finite, or GD_ECALLBACK naming it and the instant */
static int callback_value(double T, const char *which, double t, gd_error *err) {
  if (isfinite(T)) return GD_OK;
  GD_FAIL(err, GD_ECALLBACK, "the %s torque callback returned %g at t = %.9g s; a torque must "
          "be finite (N m)", which, T, t);
}

/* the callbacks' torques at t for the state ps: T1 from the drive callback (if any) and, when
   load is set, T2 from the load callback, each finite, or GD_ECALLBACK */
static int callbacks_call(const gd_sim *s, double t, const gd_state *ps, int load, double *T1,
                          double *T2, gd_error *err) {
  int rc = GD_OK;
  if (s->cb_drive)
    rc = callback_value(*T1 = s->cb_drive(s->cb_drive_ctx, t, ps), "drive", t, err);
  if (!rc && load) rc = callback_value(*T2 = s->cb_load(s->cb_load_ctx, t, ps), "load", t, err);
  return rc;
}

/* the public state at (t, q, v, a) with the contact side of its own mesh displacement: what a
   torque callback is given */
static void callback_state(const gd_sim *s, double t, const double *q, const double *v,
                           const double *a, gd_state *o) {
  mesh_eval me;
  gdi_mesh_at(s, t, q, v, &me);
  make_state_me(s, &me, t, q, v, a, s->st.T2, contact_state(s, me.p), s->st.load_high, o);
}

/* the torques of the sub-step of length h under callbacks (doc/theory.md §6.2): each
   callback is called once, with the state predicted at the sub-step's midpoint from its start
   (q + h/2 v + h^2/8 a, v + h/2 a, the start's a), and its torque is held over the sub-step,
   taking effect as the smooth laws' does (the start's acceleration jumps); then the case's
   smooth law, if any and no load callback replaces it. A non-finite torque changes nothing
   and stops the step. A load schedule (gd_sim_set_load_schedule) prescribes T2 instead of
   the load callback */
static int callbacks_begin(gd_sim *s, double h, gd_error *err) {
  sim_dyn *st = &s->st;
  const double hh = 0.5 * h, tm = st->t + hh;
  const double *q0 = ST_Q(st), *v0 = ST_V(st), *a0 = ST_A(st);
  double q[GD_NDOF], v[GD_NDOF];
  for (int i = 0; i < GD_NDOF; i++) {
    q[i] = q0[i] + hh * (v0[i] + 0.5 * hh * a0[i]);
    v[i] = v0[i] + hh * a0[i];
  }
  gd_state ps;
  callback_state(s, tm, q, v, a0, &ps);
  const int load_cb = s->cb_load && s->sch_n == 0;
  double T1 = 0.0, T2 = 0.0;
  int rc = callbacks_call(s, tm, &ps, load_cb, &T1, &T2, err);
  if (rc) {
    publish(s);
    return rc;
  }
  if (s->cb_drive) jump_drive(s, T1);
  if (load_cb) jump_load(s, T2);
  else if (s->cb_law) jump_load(s, smooth_torque(s, s->cb_law, h));
  return GD_OK;
}

/* the torques evaluated at each sub-step's start (law.smooth set): the smooth load laws, their
   torque taking effect as the relay's switches do (jump_load), or the callbacks */
static int smooth_begin(gd_sim *s, double h, gd_error *err) {
  if (s->law.smooth == SMOOTH_CALLBACK) return callbacks_begin(s, h, err);
  jump_load(s, smooth_torque(s, s->law.smooth, h));
  return GD_OK;
}

/* the callbacks at the initial state of a reset (t = 0, a from the case's torques): T1 and T2
   there, and a again with them */
static int callbacks_initial(gd_sim *s, gd_error *err) {
  sim_dyn *st = &s->st;
  if (!s->cb_drive && !s->cb_load) return GD_OK;
  gd_state ps;
  callback_state(s, st->t, ST_Q(st), ST_V(st), ST_A(st), &ps);
  double T1 = st->T1, T2 = st->T2;
  int rc = callbacks_call(s, st->t, &ps, s->cb_load && s->sch_n == 0, &T1, &T2, err);
  if (rc) return rc;
  st->T1 = T1;
  st->T2 = T2;
  gdi_eom_accel(s, st->t, ST_Q(st), ST_V(st), st->T2, ST_A(st));
  return GD_OK;
}

/* the schedule's next switch, at the current instant */
static void schedule_apply_next(gd_sim *s) {
  sim_dyn *st = &s->st;
  const double T2 = s->sch_l[st->sched_pos];
  set_load(s, T2, load_level_of(&s->law, T2));
  st->sched_pos++;
}

/* the open-loop schedule at the start of a sub-step ending at *t1: a switch due now (within
   minsub) is applied and 1 returned (start the sub-step again); one inside the sub-step ends
   it there, exactly on the switch time */
static int schedule_begin(gd_sim *s, double *t1) {
  sim_dyn *st = &s->st;
  if (s->sch_n == 0 || st->sched_pos >= s->sch_n) return 0;
  double ts = s->sch_t[st->sched_pos];
  if (ts <= st->t + s->minsub) {
    schedule_apply_next(s);
    return 1;
  }
  if (ts < *t1 - s->minsub) *t1 = ts;
  return 0;
}

/* the schedule after a sub-step accepted at t1: a switch at t1 itself is applied */
static void schedule_end(gd_sim *s, double t1) {
  if (s->sch_n > 0 && s->st.sched_pos < s->sch_n && s->sch_t[s->st.sched_pos] == t1)
    schedule_apply_next(s);
}

/* ---------------------------------------------------------------- stepping */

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

/* the nominal step's fast path: one trial over the whole step from a grid point, without a
   load schedule, written into the free state buffer; when it is accepted as it is (no
   contact change, no load threshold crossed, converged) it is committed here by rotating
   the buffers, with the public state written alongside, and 1 is returned. Its ends stay in
   the buffers (ENDS_IN_BUFFERS): no history point is written. Otherwise 0, with the trial's
   status in *rc and its end in the free buffer and out_me, which the general loop of
   gd_sim_step takes as its first trial (TRIAL_FROM_FAST) */
static int step_fast(gd_sim *s, long long n1, double target, int *rc, gd_error *err) {
  sim_dyn *st = &s->st;
  const int in = free_buf(st);
  mesh_eval *const me = &s->out_me;
  const int slide = st->slide;
  if (s->law.smooth && (*rc = smooth_begin(s, target - st->t, err)) != GD_OK) return 1;
  *rc = gdi_newmark(s, st->t, target, n1, ST_Q(st), ST_V(st), ST_A(st), ST_APREV(st),
                    extrapolate(s, target - st->t), st->T2, slide, st->bq[in], st->bv[in],
                    st->ba[in], me);
  if (*rc != GD_OK) return 0;
  if (s->b > 0.0 && contact_state(s, me->p) != st->contact) return 0;
  double Teq = 0.0;
  if (slide) {
    /* Filippov sliding: the step's equivalent torque, unless it leaves the levels' interval */
    Teq = load_equivalent(s, st->bq[in], st->bv[in], st->ba[in], me);
    if (load_slide_leaves(&s->law, Teq)) return 0;
  } else if (!st->sliding &&
             load_crosses(&s->law, st->load_high, load_speed(s, st->bv[in][GD_DOF_THX2]))) {
    return 0;
  }
  /* commit (accept() without the copies) */
  if (slide) slide_take(st, Teq);
  commit(st, target);
  st->ends = ENDS_IN_BUFFERS;
  st->n = n1;
  if (!(fabs(me->p) <= 1e-3)) {
    *rc = diverged(s, me, err);
    return 1;
  }
  /* the sliding law at the step end; a whole nominal step without a switch counts down the
     episode (as sliding_count_down), without a branch on the switch */
  if (st->sliding) st->sliding -= !slide_toggle(s);
  /* the public state, after the load jump (if any) */
  make_state_me(s, me, target, ST_Q(st), ST_V(st), ST_A(st), st->T2, st->contact, st->load_high,
                &s->out);
  *rc = GD_OK;
  return 1;
}

/* where the first trial of the general loop comes from */
typedef enum trial_source {
  TRIAL_NEW = 0,      /* a Newmark step of the loop */
  TRIAL_FROM_FAST = 1 /* the fast path's, its end in the free buffer and out_me */
} trial_source;

/* the sub-steps of a nominal step: dyadic pieces on the grid of hmin = dt / 2^maxh; the
   current piece ends at kend (in units of hmin) and has the size dt / 2^L */
typedef struct sub_grid {
  long long kend;
  int L;
} sub_grid;

static inline double sub_end(const gd_sim *s, const sub_grid *g, double tn, double target) {
  return g->kend >= s->KU ? target : tn + (double)g->kend * s->hmin;
}

/* redo the current piece in halves (from the current time): 0 at the finest level */
static int sub_halve(const gd_sim *s, sub_grid *g, double tn) {
  if (g->L >= s->maxh) return 0;
  g->L++;
  long long mid = g->kend - (s->KU >> g->L);
  if (tn + (double)mid * s->hmin > s->st.t + s->minsub) g->kend = mid;
  return 1;
}

/* after a piece accepted to its end: the next, back to coarser pieces where the grid allows */
static void sub_next(const gd_sim *s, sub_grid *g) {
  if (g->kend >= s->KU) return;
  while (g->L > 0 && g->kend % (s->KU >> (g->L - 1)) == 0) g->L--;
  g->kend += s->KU >> g->L;
}

/* a contact change at the current instant */
static void contact_change(gd_sim *s, int side) {
  sim_dyn *st = &s->st;
  st->contact = side;
  st->last_event = st->t;
  st->stats.events++;
}

/* what an event does at the current instant (its time) */
static void event_apply(gd_sim *s, const sim_event *ev) {
  switch (ev->kind) {
  case EV_LOAD:
    if (s->law.filippov)
      load_reach(s);
    else
      load_switch(s);
    break;
  case EV_SLIDE_EXIT:
    slide_exit(s, ev->level);
    break;
  case EV_CONTACT:
    contact_change(s, ev->side);
    break;
  case EV_NONE:
  case EV_SLIDING:
    break;
  }
}

/* the Newmark step from the current state to t, its status */
static int step_from_now(gd_sim *s, double t, hist_point *tp, mesh_eval *mep) {
  sim_dyn *st = &s->st;
  return gdi_newmark(s, st->t, t, -1, ST_Q(st), ST_V(st), ST_A(st), ST_A(st), 0, st->T2,
                     st->slide, tp->q, tp->v, tp->a, mep);
}

/* a step to the event at *te that Newton could not solve: a damped mesh's force jumps by
   c_m p' where contact begins or ends, so for an end a little past the boundary (where the
   located instant may lie, by the interpolant's error) neither branch holds a solution and
   the iterates cycle between them. The step then ends at the latest instant before *te that
   it solves, found by cutting 1e-9, 1e-8, ... of the sub-step and bisecting to 1e-10 of it:
   on the side the step started from, where the force is smooth, on the boundary to the
   time resolution of an event (1e-15 s for sub-steps of 1e-5 s); the event applies there */
static int step_before_event(gd_sim *s, double *te, hist_point *tp, mesh_eval *mep) {
  const double t0 = s->st.t, h = *te - t0;
  double good = -1.0, bad = 1.0; /* fractions of h: solved, and not */
  for (double cut = 1e-9; cut <= 0.5 && good < 0.0; cut *= 10.0) {
    if (step_from_now(s, t0 + h * (1.0 - cut), tp, mep) == GD_OK) good = 1.0 - cut;
    else bad = 1.0 - cut;
  }
  if (good < 0.0) return GD_ENOCONV;
  while (bad - good > 1e-10) {
    double mid = 0.5 * (good + bad);
    if (step_from_now(s, t0 + h * mid, tp, mep) == GD_OK) good = mid;
    else bad = mid;
  }
  *te = t0 + h * good;
  return step_from_now(s, *te, tp, mep);
}

/* a sub-step exactly to the event at te from the current state (the predictor a0, as the
   refinement), accepted */
static int step_to_event(gd_sim *s, double te, hist_point *tp, mesh_eval *mep, gd_error *err) {
  sim_dyn *st = &s->st;
  int rc = gdi_event_step_cached(s, te, tp->q, tp->v, tp->a, mep)
               ? GD_OK
               : gdi_newmark(s, st->t, te, -1, ST_Q(st), ST_V(st), ST_A(st), ST_A(st), 0,
                             st->T2, st->slide, tp->q, tp->v, tp->a, mep);
  if (rc == GD_ENOCONV) rc = step_before_event(s, &te, tp, mep);
  if (rc != GD_OK) {
    publish(s);
    GD_FAIL(err, rc, "event step failed at t = %.9g s", te);
  }
  if (st->slide) slide_take(st, load_equivalent(s, tp->q, tp->v, tp->a, mep));
  accept(s, te);
  return diverged(s, mep, err);
}

/* the nominal step n1 - 1 -> n1 (grid times tn -> target) in sub-steps: halving, events, the
   load law's switches and its sliding fallback, the load schedule; the first trial from
   trial (trial_rc its status). Apart from gd_sim_step, so that the fast path saves and
   restores only the registers it uses */
static __attribute__((noinline)) int step_general(gd_sim *s, long long n1, double tn,
                                                  double target, trial_source trial,
                                                  int trial_rc, gd_error *err) {
  sim_dyn *st = &s->st;
  sub_grid g = {s->KU, 0};
  int nev = 0;
  const unsigned long long switches0 = st->stats.load_switches;
  /* the trial steps' mesh evaluations go straight to out_me: after the loop it holds the last
     accepted one's when have_me (every trial after an accepted one is itself accepted or
     followed by one) */
  mesh_eval *const mep = &s->out_me;

  history_begin(s);
  if (trial == TRIAL_FROM_FAST) {
    const int in = free_buf(st);
    fill_point(next_slot(s), target, st->bq[in], st->bv[in], st->ba[in], st->T2);
  }
  int have_me = 0;
  while (st->t < target) {
    const double t_end = sub_end(s, &g, tn, target);
    double t1 = t_end;
    if (schedule_begin(s, &t1)) continue;

    /* trial step, written into the next history slot */
    hist_point *tp = next_slot(s);
    int rc = trial_rc;
    if (trial != TRIAL_FROM_FAST && s->law.smooth && (rc = smooth_begin(s, t1 - st->t, err)))
      return rc;
    if (trial != TRIAL_FROM_FAST)
      rc = gdi_newmark(s, st->t, t1, t1 == target ? n1 : -1, ST_Q(st), ST_V(st), ST_A(st),
                       ST_APREV(st), extrapolate(s, t1 - st->t), st->T2, st->slide, tp->q,
                       tp->v, tp->a, mep);
    trial = TRIAL_NEW;
    if (rc == GD_ENOCONV && sub_halve(s, &g, tn)) continue;
    if (rc != GD_OK) {
      publish(s);
      GD_FAIL(err, rc, "%s at t = %.9g s (step %lld)",
              rc == GD_ENOCONV ? "Newton iteration did not converge" : "simulation diverged",
              st->t, n1);
    }
    const int cnew = contact_state(s, mep->p);
    const int cc = s->b > 0.0 && cnew != st->contact;
    /* a Filippov sliding step: its end's equivalent torque (the exit test reads it) */
    if (st->slide) tp->T2 = load_equivalent(s, tp->q, tp->v, tp->a, mep);

    /* halve: redo a step that changes contact state in halves */
    if (cc && s->mode == GD_TRANSITIONS_HALVE && sub_halve(s, &g, tn)) continue;

    /* events inside the trial step: contact (locate) and the load law */
    const double h = t1 - st->t;
    sim_event ev = {EV_NONE, h, 0.0, st->contact};
    if (nev < MAX_EVENTS) ev = gdi_event_find(s, tp, t1, cnew, cc);
    if (ev.kind == EV_SLIDING) sliding_start(st);
    if (ev.kind != EV_NONE && ev.tau < h - s->minsub) {
      nev++;
      if (ev.tau > s->minsub) {
        if ((rc = step_to_event(s, st->t + ev.tau, tp, mep, err)) != GD_OK) return rc;
        have_me = 0;
      }
      event_apply(s, &ev);
      continue;
    }

    /* accept the trial step */
    if (st->slide) slide_take(st, tp->T2);
    accept(s, t1);
    have_me = 1;
    if ((rc = diverged(s, mep, err)) != GD_OK) return rc;
    event_apply(s, &ev);
    if (st->sliding && s->sch_n == 0) slide_toggle(s);
    if (ev.kind != EV_CONTACT && s->b > 0.0 && contact_state(s, mep->p) != st->contact) {
      /* a straddling step accepted (halve at dt / 2^max, or events exhausted) */
      contact_change(s, contact_state(s, mep->p));
    }
    schedule_end(s, t1);
    if (t1 == t_end) sub_next(s, &g);
  }
  st->n = n1;
  st->t = target;
  sliding_count_down(st, switches0);
  if (have_me && s->hist[s->nh - 1].t == target)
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
    return step_general(s, n1, tn, target, TRIAL_FROM_FAST, trial_rc, err);
  }
  return step_general(s, n1, tn, target, TRIAL_NEW, GD_OK, err);
}

/* ---------------------------------------------------------------- the tangent and orbits */

size_t gdi_sim_last_points(const gd_sim *s, hist_point tmp[2], const hist_point **pts) {
  return last_step_points(s, tmp, pts);
}

int gdi_sim_retune(gd_sim *s, double speed_hz, double dt, gd_error *err) {
  if (!s) GD_FAIL(err, GD_EINVAL, "gdi_sim_retune: sim is NULL");
  if (!(speed_hz > 0.0) || !isfinite(speed_hz))
    GD_FAIL(err, GD_ERANGE, "drive.initial_speed_hz: must be a finite speed > 0 Hz, got %g",
            speed_hz);
  if (!(dt > 0.0) || !isfinite(dt))
    GD_FAIL(err, GD_ERANGE, "solver.dt: must be a finite step > 0 s, got %g", dt);
  const gd_case *c = gd_model_case(s->m);
  gd_case cs = *c;
  cs.drive.initial_speed_hz = speed_hz;
  cs.drive.initial_speed_rpm = GD_AUTO;
  gdi_rigid_speeds(&cs, s->w);
  /* what gdi_forces_init and gd_sim_create derive from the rigid rolling: the load law's
     thresholds on the driven speed (a constant law keeps its unreachable ones) */
  s->law.sigma2 = s->w[1] < 0.0 ? -1.0 : 1.0;
  if (c->load.law == GD_LOAD_RELAY && !s->cb_load) {
    s->law.thr_up = c->load.speed_limit_ratio * fabs(s->w[1]);
    s->law.thr_down = (c->load.speed_limit_ratio - c->load.hysteresis_ratio) * fabs(s->w[1]);
  }
  s->law.v_slide = s->law.sigma2 * s->law.thr_up - s->w[1];
  /* ... and from the step: the sub-step levels' constants, the drive phase table */
  if (dt != s->dt) {
    s->dt = dt;
    s->idt = 1.0 / s->dt;
    s->minsub = 1e-9 * s->dt;
    s->hmin = s->dt / (double)s->KU;
    step_constants_init(s);
    grid_trig_init(&s->drive, s->om, s->dt);
  }
  /* the STE's phase table, from both */
  grid_trig_init(&s->ste, s->ord * s->w[0], s->dt);
  return gd_sim_reset(s, err);
}

int gdi_sim_set_speed(gd_sim *s, double speed_hz, gd_error *err) {
  return gdi_sim_retune(s, speed_hz, s ? s->dt : 1.0, err);
}

/* ---------------------------------------------------------------- queries and state */

int gd_sim_interpolate(const gd_sim *s, double t, gd_state *out) {
  if (!s || !out) return GD_EINVAL;
  /* find the accepted sub-step of the last gd_sim_step containing t */
  hist_point tmp[2];
  const hist_point *hs;
  const size_t nh = last_step_points(s, tmp, &hs);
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
    gdi_mesh_at(s, t, q, v, &me);
    contact = contact_state(s, me.p);
  }
  make_state(s, t, q, v, a, p1->T2, contact, load_level_of(&s->law, p1->T2), out);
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
  if (st->slide) {
    /* a new state is not on the sliding surface: the law's level from its speed (a later
       crossing of the threshold decides again) */
    st->slide = 0;
    st->load_high = load_speed(s, sv[GD_DOF_THX2]) > s->law.thr_up;
    st->T2 = load_torque(&s->law, st->load_high);
  }
  if (s->sch_n > 0) schedule_seek(s, t);
  mesh_eval me;
  gdi_mesh_at(s, t, sq, sv, &me);
  st->contact = contact_state(s, me.p);
  gdi_eom_accel(s, t, sq, sv, st->T2, ST_A(st));
  forget_history(s);
  s->evc.valid = 0;
  fill_point(&s->hist[0], t, sq, sv, ST_A(st), st->T2);
  s->nh = 1;
  st->ends = ENDS_IN_HISTORY;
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
  s->st.slide = 0; /* a prescribed T2, or the controller again from its level */
  if (n > 0) {
    schedule_seek(s, s->st.t);
  } else {
    s->st.sched_pos = 0;
    s->st.T2 = load_torque(&s->law, s->st.load_high);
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
  hist_point tmp[2];
  const hist_point *hs;
  const size_t nh = last_step_points(s, tmp, &hs);
  st.last0 = hs[nh >= 2 ? nh - 2 : 0];
  st.last1 = hs[nh - 1];
  st.ends = ENDS_IN_HISTORY; /* restored as history points */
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
  if (st.ic < 0 || st.ic > 2 || st.ip < 0 || st.ip > 2 || st.ic == st.ip || st.ends != ENDS_IN_HISTORY)
    GD_FAIL(err, GD_EINVAL, "gd_sim_restore: not a geardyn sim snapshot");
  s->st = st;
  s->evc.valid = 0;
  s->hist[0] = st.last0;
  s->hist[1] = st.last1;
  s->nh = st.last1.t > st.last0.t ? 2 : 1;
  if (s->nh == 1) s->hist[0] = st.last1;
  publish(s);
  return GD_OK;
}
