/* SPDX-License-Identifier: GPL-3.0-or-later */
/* run_common.h: what simulate's drivers share (the run into files, run.c, and the run in
   memory, runner.c): the case's run checks, the sim and loop set-up, summary.json's
   quantities. One set of functions so that both give the same bits */
#ifndef GEARDYN_SRC_RUN_COMMON_H_
#define GEARDYN_SRC_RUN_COMMON_H_

#include "loop.h"

/* the run keys' ranges of case c that gd_sim_create does not check (solver.dt > 0,
   solver.duration >= 0, output.every >= 1). GD_ERANGE */
int gdi_run_check_case(const gd_case *c, gd_error *err);

/* the run of case c on model m (built from c): the aliasing warning of the time series,
   *sim (the case's initial state) and the loop L over it with its statistics, the fatigue
   spectra included; at step 0 with no sinks (gdi_loop_init). On failure *sim is NULL */
int gdi_run_setup(const gd_case *c, const gd_model *m, gd_sim **sim, gdi_loop *L,
                  gd_error *err);

/* summary.json's status of a loop that ended with status stop: "complete" (GD_OK),
   "interrupted" (GD_EINTERRUPT, GD_ECALLBACK) or "diverged" (any failure of the step) */
const char *gdi_run_status_name(int stop);

/* summary.json's quantities (gd_summary.h) of the run of case c on model m by loop L so
   far: status, message (NULL for a complete run: then no message and no t_stop), wall (s),
   points (the Poincaré samples of the window); st: the sim's counters now */
void gdi_run_summary(const gd_case *c, const gd_model *m, const gdi_loop *L,
                     const gd_sim_stats *st, const char *status, const char *message,
                     double wall, unsigned long long points, gd_summary *out);

#endif
