/* SPDX-License-Identifier: GPL-3.0-or-later */
/* runner.c: the simulate run of one case in memory (gd_embed.h): the time loop of loop.c
   advanced in pieces, rows to an observer or the caller's arrays, strobes to a growing
   buffer, the summary of run_common.c */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fsutil.h"
#include "loop.h"
#include "prefault.h"
#include "run_common.h"
#include "summary.h"

struct gd_runner {
  gd_case cs;                  /* the case in use */
  gd_model *model;
  gd_sim *sim;
  gdi_loop loop;               /* the time loop, its counters and statistics */
  unsigned long long every;    /* output.every */
  unsigned long long to_row;   /* steps to the next row (counted down by the step sink) */
  bool row0_done;              /* the initial state's row has been given */
  bool busy;                   /* inside an advance (a call from its observer is refused) */
  bool failed;                 /* the run failed (status): it goes no further */
  /* the sinks of the advance under way */
  gd_observer obs;
  void *obs_ctx;
  int obs_rc;                  /* the observer's non-zero return that stopped it, else 0 */
  double *rows;                /* the caller's buffer and the rows written into it */
  size_t nrows;
  /* the window's strobe samples, GD_COLUMNS each: np of cap rows */
  double *pc;
  size_t np, cap;
  /* where the run stands: GD_OK complete, GD_EINTERRUPT short of the duration,
     GD_ECALLBACK after a failed callback, or the failure; msg says why (empty: complete) */
  int status;
  char msg[512];
  double wall;                 /* s of wall time spent in create and the advances */
};

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* the run short of its duration, not stopped otherwise */
static void set_partial(gd_runner *r) {
  r->status = GD_EINTERRUPT;
  snprintf(r->msg, sizeof r->msg, "advanced to t = %.9g s of solver.duration = %.9g s",
           r->loop.t_end, r->cs.solver.duration);
}

/* the loop's strobe sink: the window's samples, into the growing buffer */
static int runner_strobe(void *user, const gd_state *s, bool in_window, gd_error *err) {
  gd_runner *r = user;
  if (!in_window) return GD_OK;
  if (r->np == r->cap) {
    size_t cap = r->cap ? 2 * r->cap : 64;
    double *pc = realloc(r->pc, cap * GD_COLUMNS * sizeof *pc);
    if (!pc) GD_FAIL(err, GD_ENOMEM, "gd_runner: Poincare samples: out of memory");
    r->pc = pc;
    r->cap = cap;
  }
  gdi_state_row(s, r->pc + r->np * GD_COLUMNS);
  r->np++;
  return GD_OK;
}

/* a time-series row: into the buffer, to the observer (whose non-zero return pauses) */
static int give_row(gd_runner *r, const gd_state *s) {
  if (r->rows) gdi_state_row(s, r->rows + r->nrows++ * GD_COLUMNS);
  if (r->obs) {
    int c = r->obs(r->obs_ctx, s);
    if (c) {
      r->obs_rc = c;
      return GDI_LOOP_PAUSE;
    }
  }
  return GD_OK;
}

/* the loop's step sink while rows are wanted: every output.every-th step end a row */
static int runner_step(void *user, const gd_state *s, gd_error *err) {
  (void)err;
  gd_runner *r = user;
  if (--r->to_row) return GD_OK;
  r->to_row = r->every;
  return give_row(r, s);
}

gd_runner *gd_runner_create(const gd_case *c, const gd_inputs *in, gd_error *err) {
  if (!c) {
    gdi_fail(err, GD_EINVAL, "gd_runner_create: NULL case");
    return NULL;
  }
  double w0 = now_s();
  if (gd_case_validate(c, err) != GD_OK || gdi_run_check_case(c, err) != GD_OK) return NULL;
  gd_runner *r = calloc(1, sizeof *r);
  if (!r) {
    gdi_fail(err, GD_ENOMEM, "gd_runner_create: out of memory");
    return NULL;
  }
  r->cs = *c;
  r->model = gd_model_create_inputs(&r->cs, in, err);
  int rc = r->model ? GD_OK : (err && err->code ? err->code : GD_EINVAL);
  if (!rc) rc = gdi_run_setup(&r->cs, r->model, &r->sim, &r->loop, err);
  if (!rc) {
    r->every = (unsigned long long)r->cs.output.every;
    r->loop.sink = (gdi_loop_sinks){r, runner_strobe, NULL}; /* the step sink: per advance */
    rc = gdi_loop_start(&r->loop, err);
  }
  if (rc) {
    gd_runner_free(r);
    return NULL;
  }
  r->status = GD_OK;
  if (r->loop.n < r->loop.nsteps) set_partial(r);
  r->wall = now_s() - w0;
  return r;
}

void gd_runner_free(gd_runner *r) {
  if (!r) return;
  gd_sim_free(r->sim);
  gd_model_free(r->model);
  free(r->pc);
  free(r);
}

size_t gd_runner_rows_total(const gd_runner *r) {
  return r ? (size_t)(1 + r->loop.nsteps / r->every) : 0;
}

double gd_runner_time(const gd_runner *r) { return r ? r->loop.t_end : GD_NAN; }

int gd_runner_done(const gd_runner *r) {
  return r && (r->failed || r->loop.n >= r->loop.nsteps);
}

void gd_runner_set_stop(gd_runner *r, const volatile sig_atomic_t *stop) {
  if (r) r->loop.stop = stop;
}

void gd_runner_set_progress(gd_runner *r, int (*progress)(void *ctx, double fraction, double t),
                            void *ctx) {
  if (!r) return;
  r->loop.progress = progress;
  r->loop.progress_ctx = ctx;
  r->loop.next_progress = 0; /* its first call at the next multiple of 1024 steps */
}

/* the nominal steps done at the last grid point n dt <= t_end (one within a relative 1e-9
   counts as reached), at most nsteps; -1 when t_end lies before the start */
static long long target_step(const gd_runner *r, double t_end) {
  const gdi_loop *L = &r->loop;
  if (t_end >= r->cs.solver.duration) return (long long)L->nsteps;
  double x = t_end / L->dt, near = nearbyint(x);
  double n = fabs(x - near) <= 1e-9 * fmax(1.0, fabs(x)) ? near : floor(x);
  if (n < 0) return -1;
  return n >= (double)L->nsteps ? (long long)L->nsteps : (long long)n;
}

/* the advance of gd_runner_advance and gd_runner_advance_rows (rows: NULL, or max_rows of
   them) */
static int advance(gd_runner *r, const char *fn, double t_end, gd_observer obs, void *ctx,
                   double *rows, size_t max_rows, size_t *written, gd_error *err) {
  if (written) *written = 0;
  if (!r) GD_FAIL(err, GD_EINVAL, "%s: NULL runner", fn);
  if (isnan(t_end)) GD_FAIL(err, GD_EINVAL, "%s: t_end is NaN; give a time in s", fn);
  if (r->busy) GD_FAIL(err, GD_ESTATE, "%s: called from the runner's own observer", fn);
  if (r->failed) return gdi_fail(err, r->status, "%s", r->msg);
  double w0 = now_s();
  gdi_loop *L = &r->loop;
  long long target = target_step(r, t_end);
  r->obs = obs;
  r->obs_ctx = ctx;
  r->obs_rc = 0;
  r->rows = rows;
  r->nrows = 0;
  bool want_rows = rows || obs;
  r->busy = true;
  size_t room = rows ? max_rows : (size_t)-1;
  if (target >= 0 && !r->row0_done && room > 0) {
    /* the initial state's row, before any step */
    r->row0_done = true;
    room--;
    if (give_row(r, gd_sim_state(r->sim)) == GDI_LOOP_PAUSE) target = (long long)L->n;
  }
  if (rows && target > (long long)L->n) {
    /* no further than the step of the row that fills the buffer, when one does before the
       end (the rows after step n: the multiples of every in (n, nsteps]) */
    unsigned long long ahead = L->nsteps / r->every - L->n / r->every;
    if (room < ahead) {
      unsigned long long last = (L->n / r->every + room) * r->every;
      if ((unsigned long long)target > last) target = (long long)last;
    }
  }
  int rc = GD_OK;
  if (target > (long long)L->n) {
    r->to_row = r->every - L->n % r->every;
    L->sink.step = want_rows ? runner_step : NULL;
    /* the rows this call can fill, faulted in ahead of them on the second core */
    gdi_prefault *pf = rows ? gdi_prefault_start(rows, max_rows * GD_COLUMNS * sizeof *rows) : NULL;
    rc = gdi_loop_run_to(L, (unsigned long long)target, err);
    gdi_prefault_stop(pf);
  }
  r->busy = false;
  if (written) *written = r->nrows;
  r->rows = NULL;
  r->obs = NULL;
  int stop = L->status;
  if (rc) {
    /* a sink failed mid-step (out of memory): the run cannot go on */
    stop = rc;
    snprintf(L->msg, sizeof L->msg, "%s", err && err->msg[0] ? err->msg : gd_strerror(rc));
  }
  int ret = GD_OK;
  if (stop != GD_OK && stop != GD_EINTERRUPT && stop != GD_ECALLBACK) {
    r->failed = true;
    r->status = stop;
    snprintf(r->msg, sizeof r->msg, "%s", L->msg);
    ret = gdi_fail(err, stop, "%s", r->msg);
  } else if (stop != GD_OK) {
    /* a stop flag or the progress callback: the loop goes on at the next advance */
    L->status = GD_OK;
    r->status = stop;
    snprintf(r->msg, sizeof r->msg, "%s", L->msg);
    ret = gdi_fail(err, stop, "%s", r->msg);
  } else if (r->obs_rc > 0) {
    r->status = GD_EINTERRUPT;
    snprintf(r->msg, sizeof r->msg, "stopped by the observer at t = %.9g s", L->t_end);
  } else if (r->obs_rc < 0) {
    r->status = GD_ECALLBACK;
    snprintf(r->msg, sizeof r->msg, "the observer failed (returned %d) at t = %.9g s",
             r->obs_rc, L->t_end);
    ret = gdi_fail(err, GD_ECALLBACK, "%s", r->msg);
  } else if (L->n < L->nsteps) {
    set_partial(r);
  }
  if (!r->failed && L->n >= L->nsteps) {
    r->status = GD_OK;
    r->msg[0] = '\0';
  }
  r->wall += now_s() - w0;
  return ret;
}

int gd_runner_advance(gd_runner *r, double t_end, gd_observer obs, void *ctx, gd_error *err) {
  return advance(r, "gd_runner_advance", t_end, obs, ctx, NULL, 0, NULL, err);
}

int gd_runner_advance_rows(gd_runner *r, double t_end, double *rows, size_t max_rows,
                           size_t *written, gd_error *err) {
  if (written) *written = 0;
  if (!written) GD_FAIL(err, GD_EINVAL, "gd_runner_advance_rows: NULL written");
  if (!rows && max_rows > 0)
    GD_FAIL(err, GD_EINVAL, "gd_runner_advance_rows: NULL rows with max_rows = %zu", max_rows);
  if (max_rows == 0) {
    if (!r) GD_FAIL(err, GD_EINVAL, "gd_runner_advance_rows: NULL runner");
    return GD_OK;
  }
  return advance(r, "gd_runner_advance_rows", t_end, NULL, NULL, rows, max_rows, written, err);
}

const double *gd_runner_strobes(const gd_runner *r, size_t *n) {
  if (n) *n = r ? r->np : 0;
  return r && r->np ? r->pc : NULL;
}

int gd_runner_result(const gd_runner *r, gd_run_result *out) {
  if (!r || !out) return GD_EINVAL;
  memset(out, 0, sizeof *out);
  out->status = r->status;
  out->t_end = r->loop.t_end;
  out->wall_s = r->wall;
  gd_sim_get_stats(r->sim, &out->stats);
  return GD_OK;
}

int gd_runner_summary(const gd_runner *r, gd_summary *out, gd_error *err) {
  if (!r || !out) GD_FAIL(err, GD_EINVAL, "gd_runner_summary: NULL argument");
  gd_sim_stats st;
  gd_sim_get_stats(r->sim, &st);
  gdi_run_summary(&r->cs, r->model, &r->loop, &st, gdi_run_status_name(r->status),
                  r->status == GD_OK ? NULL : r->msg, r->wall, (unsigned long long)r->np, out);
  return GD_OK;
}

int gd_runner_summary_json(const gd_runner *r, char **json, gd_error *err) {
  if (json) *json = NULL;
  if (!r || !json) GD_FAIL(err, GD_EINVAL, "gd_runner_summary_json: NULL argument");
  gd_summary *s = malloc(sizeof *s);
  if (!s) GD_FAIL(err, GD_ENOMEM, "summary.json: out of memory");
  int rc = gd_runner_summary(r, s, err);
  if (!rc) rc = gdi_summary_text(&r->cs, s, json, NULL, err);
  free(s);
  return rc;
}

const gd_model *gd_runner_model(const gd_runner *r) { return r ? r->model : NULL; }

const gd_sim *gd_runner_sim(const gd_runner *r) { return r ? r->sim : NULL; }
