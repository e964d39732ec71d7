/* SPDX-License-Identifier: GPL-3.0-or-later */
/* run_stats.c: steady-state statistics of summary.json and Poincaré sampling, shared by run.c and sweep.c */
#include <float.h>
#include <math.h>
#include <string.h>

#include "run_stats.h"

void gdi_stats_init(gdi_stats *a, double from, double b) {
  memset(a, 0, sizeof *a);
  a->from = from;
  a->b = b > 0 ? b : 0.0;
  a->h_min = a->speed_min = a->T2_min = a->dte_min = GD_INF;
  a->h_max = a->force_max = a->speed_max = a->T2_max = a->dte_max = -GD_INF;
  for (int i = 0; i < GD_NDOF; i++) {
    a->disp_min[i] = a->vel_min[i] = GD_INF;
    a->disp_max[i] = a->vel_max[i] = -GD_INF;
  }
}

void gdi_stats_before_step(gdi_stats *a, double t_next, const gd_sim *sim) {
  if (a->have_switches0 || !(t_next > a->from)) return;
  gd_sim_stats st;
  gd_sim_get_stats(sim, &st);
  a->switches0 = st.load_switches;
  a->sliding_switches0 = st.sliding_switches;
  a->sliding_time0 = st.sliding_time;
  a->impulse0 = st.load_impulse;
  a->impulse_t0 = gd_sim_state(sim)->t;
  a->have_switches0 = 1;
}

/* running extremes m = min(m, x), M = max(m, x) as compare-and-select (minsd/maxsd, and
   minpd/maxpd over the DOF loops) instead of libm's fmin/fmax calls: a run stops at the
   first non-finite state, so fmin's NaN rule is not needed (a NaN x leaves m as it is) */
static inline double lo(double m, double x) { return x < m ? x : m; }
static inline double hi(double m, double x) { return x > m ? x : m; }

/* extremes over the states of the window (every nominal step end) */
void gdi_stats_point(gdi_stats *a, const gd_state *s) {
  if (s->t < a->from) return;
  a->seen = 1;
  for (int i = 0; i < GD_NDOF; i++) {
    a->disp_min[i] = lo(a->disp_min[i], s->q[i]);
    a->disp_max[i] = hi(a->disp_max[i], s->q[i]);
    a->vel_min[i] = lo(a->vel_min[i], s->v[i]);
    a->vel_max[i] = hi(a->vel_max[i], s->v[i]);
  }
  double speed = fabs(s->v[GD_DOF_THX2]);
  a->h_min = lo(a->h_min, s->h);
  a->h_max = hi(a->h_max, s->h);
  a->force_max = hi(a->force_max, s->mesh_force);
  a->speed_min = lo(a->speed_min, speed);
  a->speed_max = hi(a->speed_max, speed);
  a->T2_min = lo(a->T2_min, s->T2);
  a->T2_max = hi(a->T2_max, s->T2);
  a->dte_min = lo(a->dte_min, s->dte);
  a->dte_max = hi(a->dte_max, s->dte);
  if (a->fatigue) gd_rainflow_add(&a->spectra.rainflow, s->mesh_force);
}

void gdi_stats_fatigue_init(gdi_stats *a, double sn_exponent) {
  a->fatigue = 1;
  gd_fatigue_init(&a->spectra, sn_exponent);
}

void gdi_stats_fatigue(const gdi_stats *a, gd_fatigue *out) {
  if (!a->fatigue) {
    memset(out, 0, sizeof *out);
    return;
  }
  *out = a->spectra;
  gd_fatigue_finish(out);
}

/* weighted sample for the dte mean and variance (West 1979), stable for tiny fluctuations */
static void dte_add(gdi_stats *a, double x, double w) {
  if (w <= 0) return;
  double wn = a->dte_w + w;
  double delta = x - a->dte_mean;
  a->dte_mean += delta * w / wn;
  a->dte_m2 += w * delta * (x - a->dte_mean);
  a->dte_w = wn;
}

void gdi_stats_step(gdi_stats *a, const gd_state *sa, const gd_state *sb) {
  /* time-weighted integrals over the part of the step inside the window */
  if (sb->t >= a->from) {
    /* fmax's value (neither is NaN), without its libm call */
    double w = sb->t - (sa->t > a->from ? sa->t : a->from);
    if (w > 0) {
      a->weight += w;
      if (a->b > 0) a->gap_time += 0.5 * w * ((sa->contact == 0) + (sb->contact == 0));
      a->high_time += 0.5 * w * ((sa->load_high != 0) + (sb->load_high != 0));
      if (!a->have_T2_ref) {
        a->T2_ref = sa->T2;
        a->have_T2_ref = 1;
      }
      a->T2_integral += 0.5 * w * ((sa->T2 - a->T2_ref) + (sb->T2 - a->T2_ref));
      dte_add(a, sa->dte, 0.5 * w);
      dte_add(a, sb->dte, 0.5 * w);
      if (a->fatigue)
        gd_fatigue_step(&a->spectra, a->from, sa->t, sa->T1, sa->mesh_force, sa->v[GD_DOF_THX1],
                        sb->t, sb->T1, sb->mesh_force, sb->v[GD_DOF_THX1]);
    }
  }
  /* impact episodes: only where there is a gap to enter (b > 0); with b = 0 the contact flag
     is the sign of p, and its changes are two-sided contact, not impacts */
  if (!(a->b > 0)) return;
  if (!a->in_episode && sa->contact == 1 && sb->contact != 1) {
    a->in_episode = 1;
    a->episode_counted = sb->t >= a->from;
    a->episode_back = sb->contact == -1;
  } else if (a->in_episode) {
    if (sb->contact == -1) a->episode_back = 1;
    if (sb->contact == 1) {
      if (a->episode_counted) {
        if (a->episode_back) a->double_impacts++;
        else a->single_impacts++;
      }
      a->in_episode = 0;
    }
  }
}

void gdi_stats_finish(const gdi_stats *a, const gd_sim_stats *end, double static_force,
                      gdi_stats_result *out) {
  memset(out, 0, sizeof *out);
  /* an episode still open at the end counts */
  out->single_impacts = a->single_impacts;
  out->double_impacts = a->double_impacts;
  if (a->in_episode && a->episode_counted) {
    if (a->episode_back) out->double_impacts++;
    else out->single_impacts++;
  }
  double w = a->weight;
  out->contact_loss_fraction = w > 0 ? a->gap_time / w : (double)GD_NAN;
  out->dte_rms = a->dte_w > 0 ? sqrt(a->dte_m2 / a->dte_w) : (double)GD_NAN;
  out->dynamic_factor = static_force > 0 ? a->force_max / static_force : (double)GD_NAN;
  out->load_mean = w > 0 ? a->T2_ref + a->T2_integral / w : (double)GD_NAN;
  /* where the law slid by Filippov's treatment its torque jumps inside steps (at entries),
     which the samples at step ends miss: the mean from the sim's own impulse instead, over
     the window from the start of the step that crosses its start */
  const double span = w + (a->from - a->impulse_t0);
  if (w > 0 && end && end->filippov_time > 0 && a->have_switches0 && span > 0)
    out->load_mean = (end->load_impulse - a->impulse0) / span;
  out->load_duty = w > 0 ? a->high_time / w : (double)GD_NAN;
  out->load_switches =
      a->have_switches0 && end && end->load_switches >= a->switches0
          ? end->load_switches - a->switches0
          : 0;
  /* the sliding-mode fallback inside the window: the counters less those before it */
  out->sliding_switches =
      a->have_switches0 && end && end->sliding_switches >= a->sliding_switches0
          ? end->sliding_switches - a->sliding_switches0
          : 0;
  out->sliding_time = a->have_switches0 && end ? fmax(0.0, end->sliding_time - a->sliding_time0)
                                               : 0.0;
}

void gdi_state_at(const gd_sim *sim, const gd_state *sb, double t, gd_state *out) {
  if (gd_sim_interpolate(sim, t, out) == GD_OK) return;
  /* t outside the last step (not a caller's case): its end state, at t */
  *out = *sb;
  out->t = t;
}

void gdi_stats_strobe(gdi_stats *a, double t) {
  if (a->strobes == 0) a->strobe_first = t;
  a->strobe_last = t;
  a->strobes++;
}

double gdi_stats_strobe_period(const gdi_stats *a) {
  return a->strobes >= 2 ? (a->strobe_last - a->strobe_first) / (double)(a->strobes - 1)
                         : (double)GD_NAN;
}

/* the cubic Hermite on [0, h] from x0, slope d0 to x1, slope d1 at tau, and its slope there
   (gd_sim_interpolate's cubic of q, doc/theory.md §8) */
static double cubic(double x0, double d0, double x1, double d1, double h, double tau,
                    double *slope) {
  double sg = tau / h, s2 = sg * sg, s3 = s2 * sg;
  *slope = ((6.0 * s2 - 6.0 * sg) * x0 + (3.0 * s2 - 4.0 * sg + 1.0) * h * d0 +
            (6.0 * sg - 6.0 * s2) * x1 + (3.0 * s2 - 2.0 * sg) * h * d1) / h;
  return (2.0 * s3 - 3.0 * s2 + 1.0) * x0 + (s3 - 2.0 * s2 + sg) * h * d0 +
         (3.0 * s2 - 2.0 * s3) * x1 + (s3 - s2) * h * d1;
}

/* a Newton iterate kept inside the bracket (lo, hi): its midpoint otherwise */
static double inside(double tn, double t_lo, double t_hi) {
  return tn > t_lo && tn < t_hi ? tn : 0.5 * (t_lo + t_hi);
}

double gdi_strobe_crossing(const gd_sim *sim, const gd_state *sa, const gd_state *sb,
                           double w1, double level, double t_from, gd_state *out) {
  double ta = sa->t, tb = sb->t, h = tb - ta;
  double f_b = sb->q[GD_DOF_THX1] + w1 * tb - level;
  if (f_b == 0.0 || !(tb > t_from) || !(h > 0.0)) {
    *out = *sb;
    return tb;
  }
  /* the angle's rounding: a few ulp of the level (the reference rotation dominates it) */
  double tol = 4.0 * DBL_EPSILON * fmax(fabs(level), 1.0);
  /* first on the cubic of the step's two ends (relative angle, relative rate), which is the
     sim's own interpolant when the step took one sub-step: no evaluation of the sim */
  double qa = sa->q[GD_DOF_THX1], da = sa->v[GD_DOF_THX1] - w1;
  double qb = sb->q[GD_DOF_THX1], db = sb->v[GD_DOF_THX1] - w1;
  double t_lo = t_from, t_hi = tb;
  double t = inside(tb - f_b / sb->v[GD_DOF_THX1], t_lo, t_hi);
  for (int it = 0; it < 64; it++) {
    double slope, f = cubic(qa, da, qb, db, h, t - ta, &slope) + w1 * t - level;
    if (f < 0.0)
      t_lo = t;
    else
      t_hi = t;
    if (fabs(f) <= tol || !(t_hi - t_lo > 4.0 * DBL_EPSILON * fabs(t_hi))) break;
    t = inside(t - f / (slope + w1), t_lo, t_hi);
  }
  /* then on the sim's interpolant over its sub-steps: at once the answer after one
     sub-step, else safeguarded Newton from there in the whole bracket */
  t_lo = t_from;
  t_hi = tb;
  for (int it = 0;; it++) {
    gdi_state_at(sim, sb, t, out);
    double f = out->q[GD_DOF_THX1] + w1 * t - level;
    if (f < 0.0)
      t_lo = t;
    else
      t_hi = t;
    /* converged, or the bracket is a few ulp wide (64 halvings are far more than that) */
    if (fabs(f) <= tol || !(t_hi - t_lo > 4.0 * DBL_EPSILON * fabs(t_hi)) || it == 64) return t;
    t = inside(t - f / out->v[GD_DOF_THX1], t_lo, t_hi);
  }
}
