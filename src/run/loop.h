/* SPDX-License-Identifier: GPL-3.0-or-later */
/* loop.h: the time loop of a run, shared by simulate (run.c) and a sweep point (sweep_point.c) */
#ifndef GEARDYN_SRC_LOOP_H_
#define GEARDYN_SRC_LOOP_H_

#include <signal.h>
#include <stdbool.h>

#include "run_stats.h"

/* What the driver does with the run as it goes. Every sink is nullable; a sink that returns
 * non-zero ends the loop at once with that status (an I/O failure: gdi_loop_run returns it).
 *   strobe: the state at a strobe instant (the case's gd_case_strobe): the drive strobe's
 *           times t = k 2 pi / omega_T, k = 0, 1, ..., or the instants where gear 1's
 *           absolute angle crosses the levels k 2 pi / z1 (mesh) or k 2 pi (revolution) going
 *           up; the start state when it lies on one, else interpolated on the last step,
 *           never the nearest sample; in order, before and after the window start:
 *           in_window says t >= from.
 *   step:   after each nominal step end (its statistics and strobes done); loop->n counts
 *           it, loop->k is the next strobe index. It may return GDI_LOOP_PAUSE to end the
 *           loop cleanly there (gdi_loop_run returns GD_OK, status stays GD_OK): a later
 *           gdi_loop_run continues with the next step. */
enum { GDI_LOOP_PAUSE = 1 };

typedef struct gdi_loop_sinks {
  void *user;
  int (*strobe)(void *user, const gd_state *s, bool in_window, gd_error *err);
  int (*step)(void *user, const gd_state *s, gd_error *err);
} gdi_loop_sinks;

/* the driver's progress callback (gd_run_opts.progress): 0 goes on, > 0 stops the run as
   the stop flag does, < 0 stops it with GD_ECALLBACK */
typedef int (*gdi_loop_progress)(void *ctx, double fraction, double t);

typedef struct gdi_loop {
  /* set by gdi_loop_init from the case; the driver then sets the stop, progress and sinks */
  gd_sim *sim;
  double dt;                    /* s, nominal step */
  unsigned long long nsteps;    /* llround(duration / dt) nominal steps */
  gd_strobe strobe;             /* the case's strobe, auto resolved (gd_case_strobe) */
  bool strobed;                 /* strobe samples are taken (a drive strobe needs omega_T) */
  double period;                /* s, drive strobe: 2 pi / omega_T (NaN for the others) */
  double angle;                 /* rad, angle strobes: 2 pi / z1 or 2 pi (NaN for drive) */
  double w1;                    /* rad/s, gear 1's reference rate: its absolute angle is
                                   q[thx1] + w1 t */
  double level;                 /* rad, angle strobes: k angle, the next level (set from k
                                   by gdi_loop_start and gdi_loop_run) */
  const volatile sig_atomic_t *stop, *halt;  /* nullable: stop flags read before each step */
  gdi_loop_progress progress;   /* nullable: first after 1024 steps, then about every 0.5 s */
  void *progress_ctx;
  double next_progress;         /* s of wall time (CLOCK_MONOTONIC) of its next call, kept
                                   across the pieces of gdi_loop_run_to; 0: at once */
  gdi_loop_sinks sink;
  /* the run's position (a checkpoint stores n, k and acc, and a resume restores them) */
  unsigned long long n;         /* nominal steps done */
  unsigned long long k;         /* next strobe index (time k period or level k angle) */
  gdi_stats acc;                /* steady-window statistics */
  /* how the loop ended: GD_OK (the duration reached), GD_EINTERRUPT (a stop flag or the
     progress callback), GD_ECALLBACK (the progress callback failed) or the step's failure
     (GD_EDIVERGE, GD_ENOCONV); msg says why, t_end is the last completed step end (where the
     statistics and every sample end) */
  int status;
  char msg[512];
  double t_end;
} gdi_loop;

/* the loop of sim over case c's duration, window from gdi_steady_from(c), b the model's half
   backlash; at step 0 with no sinks, stop flags or progress */
void gdi_loop_init(gdi_loop *L, gd_sim *sim, const gd_case *c, double half_backlash);

/* a fresh start from the sim's current state (t = 0): its statistics and strobe k = 0 */
int gdi_loop_start(gdi_loop *L, gd_error *err);

/* step until the duration, a stop or a failure (L->status, L->msg, L->t_end). Returns GD_OK
   or the status of a sink that failed (the run then stopped mid-step). err: the step's
   warnings go to its sink, the sinks' failures to the record */
int gdi_loop_run(gdi_loop *L, gd_error *err);

/* gdi_loop_run, but ending (status GD_OK) once n_end nominal steps are done (at most nsteps;
   nothing when n >= n_end): a driver that advances in pieces. The pieces give the same
   bits as one gdi_loop_run */
int gdi_loop_run_to(gdi_loop *L, unsigned long long n_end, gd_error *err);

#endif
