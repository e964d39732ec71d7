/* SPDX-License-Identifier: GPL-3.0-or-later */
/* run_common.c: what simulate's drivers share: run checks, set-up, summary.json's quantities */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "run_common.h"

int gdi_run_check_case(const gd_case *c, gd_error *err) {
  if (!(c->solver.dt > 0) || !(c->solver.duration >= 0) || c->output.every < 1)
    GD_FAIL(err, GD_ERANGE, "solver.dt, solver.duration, output.every: must be > 0, >= 0, >= 1");
  return GD_OK;
}

/* a warning when the time series' Nyquist frequency 1 / (2 dt every) lies below the mesh mode
   (gd_modes_mesh_mode): its rows alias the mode's vibration, while the statistics of
   summary.json, taken at every step, do not. Once per run, before the time loop. */
static void warn_aliasing(const gd_model *m, const gd_case *c, gd_error *err) {
  gd_mode modes[GD_NDOF];
  gd_error merr = {0}; /* the modes' own warnings (no damped eigenvalues) do not concern the run */
  if (gd_model_modes(m, modes, &merr) != GD_OK) return;
  int mm = gd_modes_mesh_mode(modes);
  double f = modes[mm].frequency_hz, dt = c->solver.dt;
  double nyquist = 1.0 / (2.0 * dt * (double)c->output.every);
  if (!(f > 0.0) || nyquist >= f) return;
  char where[GD_PATH_MAX + 64];
  gd_case_where(c, "output.every", where, sizeof where);
  /* the largest every whose Nyquist frequency is not below f; a few ulp of slack so that an
     every giving exactly f counts */
  double fit = floor((1.0 + 1e-12) / (2.0 * dt * f));
  char fix[128];
  if (fit >= 1.0)
    snprintf(fix, sizeof fix, "output.every <= %.0f avoids it", fit);
  else {
    /* 1 / (2 f) rounded down to the 4 digits printed, so that the value given does avoid it */
    double dt_fit = 1.0 / (2.0 * f), unit = pow(10.0, floor(log10(dt_fit)) - 3.0);
    snprintf(fix, sizeof fix, "no output.every avoids it at this solver.dt: solver.dt <= %.4g s "
             "with output.every = 1 does", floor(dt_fit / unit) * unit);
  }
  gdi_warn(err, "%s: %d writes a row every %g s, a Nyquist frequency of %.6g Hz, below the mesh "
           "mode at %.6g Hz (mode %d of geardyn modes): the time series aliases it "
           "(summary.json's statistics use every step); %s",
           where, c->output.every, dt * (double)c->output.every, nyquist, f, mm + 1, fix);
}

int gdi_run_setup(const gd_case *c, const gd_model *m, gd_sim **sim, gdi_loop *L,
                  gd_error *err) {
  warn_aliasing(m, c, err);
  *sim = gd_sim_create(m, &c->solver, err);
  if (!*sim) return err && err->code ? err->code : GD_ENOMEM;
  gd_model_matrices mat;
  gd_model_get_matrices(m, &mat);
  gdi_loop_init(L, *sim, c, mat.half_backlash);
  gdi_stats_fatigue_init(&L->acc, c->analysis.sn_exponent);
  return GD_OK;
}

const char *gdi_run_status_name(int stop) {
  if (stop == GD_OK) return "complete";
  if (stop == GD_EINTERRUPT || stop == GD_ECALLBACK) return "interrupted";
  return "diverged";
}

void gdi_run_summary(const gd_case *c, const gd_model *m, const gdi_loop *L,
                     const gd_sim_stats *st, const char *status, const char *message,
                     double wall, unsigned long long points, gd_summary *out) {
  const gdi_stats *acc = &L->acc;
  double t_end = L->t_end;
  gd_summary *s = out;
  memset(s, 0, sizeof *s);
  snprintf(s->geardyn_version, sizeof s->geardyn_version, "%s", gd_version_string());
  snprintf(s->status, sizeof s->status, "%s", status);
  snprintf(s->message, sizeof s->message, "%s", message ? message : "");
  s->t_stop = message ? t_end : GD_NAN;
  s->run.steps = st->steps;
  s->run.halved_or_located_events = st->events;
  s->run.simulated_s = t_end;
  s->run.wall_s = wall;
  /* the load law's sliding-mode fallback over the whole run (doc/theory.md §6) */
  s->run.sliding_mode.switches = st->sliding_switches;
  s->run.sliding_mode.time_s = st->sliding_time;
  s->run.sliding_mode.active = st->sliding_time > 0 || st->sliding_switches > 0;
  /* the Filippov treatment of the sliding mode (doc/theory.md §6.1); the torques are
     undefined (null) when the law never slid */
  s->run.filippov.entries = st->filippov_entries;
  s->run.filippov.exits = st->filippov_exits;
  s->run.filippov.time_s = st->filippov_time;
  s->run.filippov.torque_min = st->filippov_T2_min;
  s->run.filippov.torque_max = st->filippov_T2_max;
  s->steady_state.from_s = acc->from;
  s->steady_state.to_s = t_end;
  /* the accumulator sees every step (run_stats.h), not only the rows written */
  snprintf(s->steady_state.statistics_from, sizeof s->steady_state.statistics_from,
           "every step");
  for (int i = 0; i < GD_NDOF; i++) {
    s->steady_state.dofs[i].disp_min = acc->disp_min[i];
    s->steady_state.dofs[i].disp_max = acc->disp_max[i];
    s->steady_state.dofs[i].vel_min = acc->vel_min[i];
    s->steady_state.dofs[i].vel_max = acc->vel_max[i];
  }
  gd_model_matrices mat;
  gd_model_get_matrices(m, &mat);
  gdi_stats_result r;
  gdi_stats_finish(acc, st, mat.static_mesh_force, &r);
  s->steady_state.mesh.h_min = acc->h_min;
  s->steady_state.mesh.h_max = acc->h_max;
  s->steady_state.mesh.contact_loss_fraction = r.contact_loss_fraction;
  s->steady_state.mesh.single_sided_impacts = r.single_impacts;
  s->steady_state.mesh.double_sided_impacts = r.double_impacts;
  s->steady_state.mesh.dte_rms = r.dte_rms;
  s->steady_state.mesh.dynamic_factor = r.dynamic_factor;
  s->steady_state.driven_speed.min = acc->speed_min;
  s->steady_state.driven_speed.max = acc->speed_max;
  s->steady_state.load_torque.min = acc->T2_min;
  s->steady_state.load_torque.max = acc->T2_max;
  s->steady_state.load_torque.mean = r.load_mean;
  s->steady_state.load_torque.duty = r.load_duty;
  s->steady_state.load_torque.switches = r.load_switches;
  /* ... and over the steady window */
  s->steady_state.load_torque.sliding_mode.switches = r.sliding_switches;
  s->steady_state.load_torque.sliding_mode.time_s = r.sliding_time;
  s->steady_state.load_torque.sliding_mode.active = r.sliding_time > 0 || r.sliding_switches > 0;
  /* the strobe: the drive's exact period, or the mean period of an angle strobe's samples */
  gd_strobe strobe = gd_case_strobe(c);
  s->poincare.points = points;
  s->poincare.period_s = strobe == GD_STROBE_DRIVE ? L->period : gdi_stats_strobe_period(acc);
  snprintf(s->poincare.strobe, sizeof s->poincare.strobe, "%s", gd_strobe_name(strobe));
  /* the fatigue load spectra of the window (doc/analysis.md, "Fatigue load spectra") */
  gdi_stats_fatigue(acc, &s->steady_state.fatigue);
}
