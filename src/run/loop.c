/* SPDX-License-Identifier: GPL-3.0-or-later */
/* loop.c: the time loop of a run: steps, steady-window statistics, strobe samples, stops */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "loop.h"

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void gdi_loop_init(gdi_loop *L, gd_sim *sim, const gd_case *c, double half_backlash) {
  memset(L, 0, sizeof *L);
  L->sim = sim;
  L->dt = c->solver.dt;
  L->nsteps = (unsigned long long)llround(c->solver.duration / c->solver.dt);
  L->strobe = gd_case_strobe(c);
  double w[2];
  gdi_rigid_speeds(c, w);
  L->w1 = w[0];
  if (L->strobe == GD_STROBE_DRIVE) {
    L->strobed = c->drive.frequency > 0;
    L->period = L->strobed ? 2.0 * M_PI / c->drive.frequency : (double)GD_NAN;
    L->angle = GD_NAN;
  } else {
    L->strobed = true;
    L->period = GD_NAN;
    L->angle = 2.0 * M_PI / (L->strobe == GD_STROBE_MESH ? (double)c->gear1.teeth : 1.0);
  }
  L->level = GD_NAN;
  gdi_stats_init(&L->acc, gdi_steady_from(c), half_backlash);
  L->status = GD_OK;
  L->t_end = gd_sim_state(sim)->t;
}

/* gear 1's absolute angle in state s (rad): the relative angle plus the reference rotation */
static inline double angle_of(const gdi_loop *L, const gd_state *s) {
  return s->q[GD_DOF_THX1] + L->w1 * s->t;
}

/* an angle strobe's sample s: the window's count and span (the mean period), then the sink */
static int angle_sample(gdi_loop *L, const gd_state *s, gd_error *err) {
  bool in_window = s->t >= L->acc.from;
  if (in_window) gdi_stats_strobe(&L->acc, s->t);
  return L->sink.strobe ? L->sink.strobe(L->sink.user, s, in_window, err) : GD_OK;
}

/* an angle strobe's start: the first level at or above the start angle; the start state
   itself when it lies on one */
static int start_angle(gdi_loop *L, const gd_state *s0, gd_error *err) {
  double th0 = angle_of(L, s0);
  L->k = th0 > 0 ? (unsigned long long)ceil(th0 / L->angle) : 0;
  while ((double)L->k * L->angle < th0) L->k++;
  L->level = (double)L->k * L->angle;
  if (L->level != th0) return GD_OK;
  L->k++;
  L->level = (double)L->k * L->angle;
  return angle_sample(L, s0, err);
}

int gdi_loop_start(gdi_loop *L, gd_error *err) {
  const gd_state *s0 = gd_sim_state(L->sim);
  gdi_stats_point(&L->acc, s0);
  L->t_end = s0->t;
  if (!L->strobed) return GD_OK;
  if (L->strobe != GD_STROBE_DRIVE) return start_angle(L, s0, err);
  /* the first strobe time at or after the start; the start state itself when it is one */
  L->k = s0->t > 0 ? (unsigned long long)ceil(s0->t / L->period) : 0;
  while ((double)L->k * L->period < s0->t) L->k++;
  if ((double)L->k * L->period != s0->t) return GD_OK;
  L->k++;
  return L->sink.strobe ? L->sink.strobe(L->sink.user, s0, s0->t >= L->acc.from, err) : GD_OK;
}

/* every level the step from sa to sb has crossed (its angle at sa lies below L->level), in
   order, each at its instant on the step's interpolant: several in one step each from the
   one before, the angle need not be monotonic within the step */
static int take_crossings(gdi_loop *L, const gd_state *sa, const gd_state *sb, gd_error *err) {
  gd_state sk;
  double th_b = angle_of(L, sb), lo = sa->t;
  while (th_b >= L->level) {
    double level = L->level;
    L->k++;
    L->level = (double)L->k * L->angle;
    lo = gdi_strobe_crossing(L->sim, sa, sb, L->w1, level, lo, &sk);
    int rc = angle_sample(L, &sk, err);
    if (rc) return rc;
  }
  return GD_OK;
}

/* every strobe instant the step from sa to sb has reached, on the step's interpolant; an
   angle strobe costs one comparison in a step without a crossing */
static int take_strobes(gdi_loop *L, const gd_state *sa, const gd_state *sb, gd_error *err) {
  if (!L->strobed) return GD_OK;
  if (L->strobe != GD_STROBE_DRIVE)
    return angle_of(L, sb) >= L->level ? take_crossings(L, sa, sb, err) : GD_OK;
  gd_state sk;
  while ((double)L->k * L->period <= sb->t) {
    double tk = (double)L->k * L->period;
    L->k++;
    if (!L->sink.strobe) continue;
    gdi_state_at(L->sim, sb, tk, &sk);
    int rc = L->sink.strobe(L->sink.user, &sk, tk >= L->acc.from, err);
    if (rc) return rc;
  }
  return GD_OK;
}

/* true (L->status and L->msg set) when a stop flag is raised */
static bool stop_raised(gdi_loop *L) {
  if (!(L->stop && *L->stop) && !(L->halt && *L->halt)) return false;
  L->status = GD_EINTERRUPT;
  snprintf(L->msg, sizeof L->msg, "interrupted at t = %.9g s", gd_sim_state(L->sim)->t);
  return true;
}

/* the progress callback when its time has come (*next: wall time of the next call); true
   (L->status and L->msg set) when it asks the run to stop */
static bool progress_stops(gdi_loop *L, double t, double *next) {
  double tw = now_s();
  if (tw < *next) return false;
  *next = tw + 0.5;
  int c = L->progress(L->progress_ctx, (double)L->n / (double)L->nsteps, t);
  if (c == 0) return false;
  L->status = c > 0 ? GD_EINTERRUPT : GD_ECALLBACK;
  if (c > 0)
    snprintf(L->msg, sizeof L->msg, "stopped by the progress callback at t = %.9g s", t);
  else
    snprintf(L->msg, sizeof L->msg, "the progress callback failed (returned %d) at t = %.9g s",
             c, t);
  return true;
}

int gdi_loop_run(gdi_loop *L, gd_error *err) { return gdi_loop_run_to(L, L->nsteps, err); }

int gdi_loop_run_to(gdi_loop *L, unsigned long long n_end, gd_error *err) {
  if (n_end > L->nsteps) n_end = L->nsteps;
  /* sa: the scalars of the previous step end (the statistics' trapezoids need no more) and
     gear 1's angle and rate (an angle strobe's); its other q, v, a are not kept; serr: one
     record for all steps, read only on failure */
  gd_state sa = *gd_sim_state(L->sim);
  gd_error serr = gdi_error_child(err);
  if (L->strobed && L->strobe != GD_STROBE_DRIVE) L->level = (double)L->k * L->angle;
  while (L->n < n_end) {
    if (stop_raised(L)) break;
    if (!L->acc.have_switches0) gdi_stats_before_step(&L->acc, (double)(L->n + 1) * L->dt, L->sim);
    const gd_state *now = gd_sim_state(L->sim);
    gdi_state_scalars(&sa, now);
    /* and gear 1's angle and rate, an angle strobe's cubic of the step */
    sa.q[GD_DOF_THX1] = now->q[GD_DOF_THX1];
    sa.v[GD_DOF_THX1] = now->v[GD_DOF_THX1];
    int src = gd_sim_step(L->sim, &serr);
    if (src != GD_OK) {
      /* divergence (or a failed Newton solve): stop at once, keep what is valid */
      L->status = src;
      snprintf(L->msg, sizeof L->msg, "%s", serr.msg[0] ? serr.msg : gd_strerror(src));
      break;
    }
    L->n++;
    const gd_state *sb = gd_sim_state(L->sim);
    L->t_end = sb->t;
    gdi_stats_step(&L->acc, &sa, sb);
    gdi_stats_point(&L->acc, sb);
    int rc = take_strobes(L, &sa, sb, err);
    if (!rc && L->sink.step) rc = L->sink.step(L->sink.user, sb, err);
    if (rc) return rc == GDI_LOOP_PAUSE ? GD_OK : rc;
    if (L->progress && (L->n & 1023) == 0 && progress_stops(L, sb->t, &L->next_progress)) break;
  }
  return GD_OK;
}
