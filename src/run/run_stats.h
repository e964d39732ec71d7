/* SPDX-License-Identifier: GPL-3.0-or-later */
/* run_stats.h: steady-state statistics of summary.json (README, "Outputs of simulate") and Poincaré sampling, shared by simulate and sweeps */
#ifndef GEARDYN_SRC_RUN_STATS_H_
#define GEARDYN_SRC_RUN_STATS_H_

#include "gd_internal.h"

/* Over the window [from, end of run]: extremes over the states at every nominal step end,
 * time integrals by the trapezoid on the nominal step ends (the part of a step inside the
 * window), West's weighted mean and variance of dte, and impact episodes from the contact
 * flag at the step ends. An impact is an entry into the gap |p| <= b (a loss of drive-side
 * contact); it is double-sided if back-side contact p < -b follows before the drive side
 * re-engages; an episode still open at the end counts. With no backlash (b = 0: h(p) = p,
 * two-sided contact) there is no gap, so no impact and no contact loss is counted.
 * Plain data without pointers: run.c stores it in its checkpoint. */
typedef struct gdi_stats {
  double from;                          /* s, start of the steady window */
  double b;                             /* m, half backlash; impacts only when b > 0 */
  int seen;                             /* a state with t >= from has been observed */
  double disp_min[GD_NDOF], disp_max[GD_NDOF], vel_min[GD_NDOF], vel_max[GD_NDOF];
  double h_min, h_max, force_max, speed_min, speed_max, T2_min, T2_max, dte_min, dte_max;
  double weight;                        /* s of window covered */
  double gap_time, high_time;           /* s with contact lost, s at the raised load */
  double T2_integral, T2_ref;           /* integral of T2 - T2_ref (exact if T2 is constant) */
  int have_T2_ref;
  double dte_w, dte_mean, dte_m2;       /* West's weighted mean and sum of squares */
  int in_episode;                       /* inside a contact-loss episode */
  int episode_counted;                  /* ... that started inside the window */
  int episode_back;                     /* ... and reached back-side contact */
  unsigned long long single_impacts, double_impacts;
  int have_switches0;
  unsigned long long switches0;         /* load switches counted before the window */
  unsigned long long sliding_switches0; /* sliding-mode switches counted before the window */
  double sliding_time0;                 /* s with the sliding-mode fallback before it */
  double impulse0, impulse_t0;          /* N m s, the sim's load impulse at t0 (s), the start
                                           of the step that crosses the window start */
  unsigned long long strobes;           /* angle strobes: samples in the window */
  double strobe_first, strobe_last;     /* s, the first and the last of them */
  /* fatigue load spectra (gdi_stats_fatigue_init; off unless asked): the load duration
     distributions of T1 and of the mesh force on every step of the window (gd_ldd_step,
     gear 1's speed from v[thx1]), the rainflow count of the mesh force at every step end */
  int fatigue;
  gd_fatigue spectra;                   /* the open accumulator (gd_fatigue_init) */
} gdi_stats;

/* the scalar results derived from the accumulator at the end of a run (NaN where undefined:
   no time in the window, or no static mesh force) */
typedef struct gdi_stats_result {
  double contact_loss_fraction;         /* share of window time with |p| <= b */
  unsigned long long single_impacts, double_impacts;  /* open episode included */
  double dte_rms;                       /* m, about its time mean */
  double dynamic_factor;                /* max mesh force / static mesh force */
  double load_mean, load_duty;          /* N m; share of time at the raised torque */
  unsigned long long load_switches;     /* controller switches inside the window */
  unsigned long long sliding_switches;  /* of them, made by the sliding-mode fallback */
  double sliding_time;                  /* s of the window with that fallback active (from the
                                           step that crosses the window start) */
} gdi_stats_result;

/* start an accumulator for the window from `from` (s) with half backlash b (m) */
void gdi_stats_init(gdi_stats *a, double from, double b);

/* before the step that ends at t_next: remember the load switches counted so far when the
   window starts within that step (the switches inside the window are counted from there) */
void gdi_stats_before_step(gdi_stats *a, double t_next, const gd_sim *sim);

/* a state at a nominal step end (or the initial state): the extremes */
void gdi_stats_point(gdi_stats *a, const gd_state *s);

/* the fatigue load spectra too, with S-N exponent m for the damage-equivalent load (after
   gdi_stats_init) */
void gdi_stats_fatigue_init(gdi_stats *a, double sn_exponent);

/* the fatigue load spectra of the window so far (all zero, present false, when not asked;
   present false when no step is in the window); a is left as it is */
void gdi_stats_fatigue(const gdi_stats *a, gd_fatigue *out);

/* one nominal step sa -> sb: time integrals and impact episodes (and, with the fatigue
   spectra, the LDD: sa's v[thx1] is read then) */
void gdi_stats_step(gdi_stats *a, const gd_state *sa, const gd_state *sb);

/* copy the scalars of src (t, torques, mesh values, dte, flags) into dst, not q, v, a: what
   gdi_stats_step reads of the previous state (inline: the loop does it at every step) */
static inline void gdi_state_scalars(gd_state *dst, const gd_state *src) {
  dst->t = src->t;
  dst->T1 = src->T1;
  dst->T2 = src->T2;
  dst->k_m = src->k_m;
  dst->p = src->p;
  dst->h = src->h;
  dst->mesh_force = src->mesh_force;
  dst->dte = src->dte;
  dst->contact = src->contact;
  dst->load_high = src->load_high;
}

/* the results at the end of the run; end: the sim's counters then, static_force: N */
void gdi_stats_finish(const gdi_stats *a, const gd_sim_stats *end, double static_force,
                      gdi_stats_result *out);

/* an angle strobe's sample at t inside the window: its count and span */
void gdi_stats_strobe(gdi_stats *a, double t);

/* s, the mean period of the window's angle-strobe samples; NaN with fewer than two */
double gdi_stats_strobe_period(const gdi_stats *a);

/* the instant in (t_from, sb->t] where gear 1's absolute angle q[thx1](t) + w1 t reaches
   level on the last step (from sa to sb; sa needs only t, q[thx1] and v[thx1]), given that
   the angle lies below level at t_from (sa->t or a crossing of this step already found) and
   not below it at sb; *out the state there on the step's interpolant (gd_sim_interpolate:
   the cubic Hermite of q on q, v at its sub-step ends). Safeguarded Newton, first on the
   cubic of the step's ends, then on the sim's interpolant: the bracket shrinks at every
   evaluation and an iterate outside it is replaced by its midpoint (doc/theory.md,
   "Strobes") */
double gdi_strobe_crossing(const gd_sim *sim, const gd_state *sa, const gd_state *sb,
                           double w1, double level, double t_from, gd_state *out);

/* the state at t inside the last step, which ended in state sb (a Poincaré sample, never
   the nearest sample): the sim's own interpolant on its sub-steps (gd_sim_interpolate) */
void gdi_state_at(const gd_sim *sim, const gd_state *sb, double t, gd_state *out);

#endif
