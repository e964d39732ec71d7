/* SPDX-License-Identifier: GPL-3.0-or-later */
/* run.c: the simulate driver: time loop, outputs, steady-state summary, checkpoint and resume */
#define _XOPEN_SOURCE 700

#include <cjson/cJSON.h>
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "fsutil.h"
#include "run_stats.h"
#include "summary.h"

/* ---- checkpoint file ---- */

enum { CKPT_VERSION = 3 }; /* 2: the shared accumulator of run_stats.h; 3: its sliding-mode counters */

typedef struct ckpt {
  char magic[8];                    /* "GDCKPT\0\0" */
  unsigned version;
  unsigned size;                    /* sizeof(ckpt) */
  unsigned long long n;             /* nominal steps done */
  unsigned long long k_next;        /* next Poincaré index */
  unsigned long long ts_rows, pc_rows;
  long long ts_bytes, pc_bytes;     /* CSV byte sizes (HDF5: 0) */
  double checkpoint_every;          /* s */
  double wall_before;               /* s of wall time of earlier sessions */
  gdi_stats acc;
  gd_sim_snapshot snap;
  uint64_t checksum;                /* FNV-1a of every byte before this field */
} ckpt;

static uint64_t fnv1a(const void *p, size_t n) {
  const unsigned char *b = p;
  uint64_t h = 1469598103934665603ULL;
  for (size_t i = 0; i < n; i++) h = (h ^ b[i]) * 1099511628211ULL;
  return h;
}

static int ckpt_write(const char *path, ckpt *k, gd_error *err) {
  memcpy(k->magic, "GDCKPT\0", 8);
  k->version = CKPT_VERSION;
  k->size = (unsigned)sizeof *k;
  k->checksum = fnv1a(k, offsetof(ckpt, checksum));
  return gdi_fs_write_atomic(path, k, sizeof *k, err);
}

static int ckpt_read(const char *path, ckpt *k, gd_error *err) {
  char *data = NULL;
  size_t len = 0;
  int rc = gdi_fs_read_all(path, &data, &len, err);
  if (rc) return rc;
  if (len != sizeof *k) {
    free(data);
    GD_FAIL(err, GD_EFORMAT, "%s: not a checkpoint of this geardyn build (%zu bytes)", path,
            len);
  }
  memcpy(k, data, sizeof *k);
  free(data);
  if (memcmp(k->magic, "GDCKPT\0", 8) != 0 || k->version != CKPT_VERSION ||
      k->size != sizeof *k || k->checksum != fnv1a(k, offsetof(ckpt, checksum)))
    GD_FAIL(err, GD_EFORMAT, "%s: corrupt or foreign checkpoint", path);
  return GD_OK;
}

/* ---- helpers ---- */

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* the case as YAML text into a malloc'd string */
static int case_yaml(const gd_case *c, char **text, size_t *len, gd_error *err) {
  *text = NULL;
  FILE *f = open_memstream(text, len);
  if (!f) GD_FAIL(err, GD_ENOMEM, "case.yaml: out of memory");
  int rc = gd_case_write_yaml(c, f, err);
  if (fclose(f) != 0 && rc == GD_OK) rc = gdi_fail(err, GD_ENOMEM, "case.yaml: out of memory");
  if (rc != GD_OK) {
    free(*text);
    *text = NULL;
  }
  return rc;
}

/* summary.json (gd_summary.h): the accumulator's results as a gd_summary, written by
   gdi_summary_write */
static int write_summary(const char *path, const gd_case *c, const gd_model *model,
                         const gdi_stats *acc, const gd_sim_stats *st, const char *status,
                         const char *message, double t_end, double wall, double period,
                         unsigned long long points, gd_error *err) {
  gd_summary s;
  memset(&s, 0, sizeof s);
  snprintf(s.geardyn_version, sizeof s.geardyn_version, "%s", gd_version_string());
  snprintf(s.status, sizeof s.status, "%s", status);
  snprintf(s.message, sizeof s.message, "%s", message ? message : "");
  s.t_stop = message ? t_end : GD_NAN;
  s.run.steps = st->steps;
  s.run.halved_or_located_events = st->events;
  s.run.simulated_s = t_end;
  s.run.wall_s = wall;
  /* the load law's sliding-mode fallback over the whole run (MODEL.md §4) */
  s.run.sliding_mode.switches = st->sliding_switches;
  s.run.sliding_mode.time_s = st->sliding_time;
  s.run.sliding_mode.active = st->sliding_time > 0 || st->sliding_switches > 0;
  s.steady_state.from_s = acc->from;
  s.steady_state.to_s = t_end;
  for (int i = 0; i < GD_NDOF; i++) {
    s.steady_state.dofs[i].disp_min = acc->disp_min[i];
    s.steady_state.dofs[i].disp_max = acc->disp_max[i];
    s.steady_state.dofs[i].vel_min = acc->vel_min[i];
    s.steady_state.dofs[i].vel_max = acc->vel_max[i];
  }
  gd_model_matrices mat;
  gd_model_get_matrices(model, &mat);
  gdi_stats_result r;
  gdi_stats_finish(acc, st, mat.static_mesh_force, &r);
  s.steady_state.mesh.h_min = acc->h_min;
  s.steady_state.mesh.h_max = acc->h_max;
  s.steady_state.mesh.contact_loss_fraction = r.contact_loss_fraction;
  s.steady_state.mesh.single_sided_impacts = r.single_impacts;
  s.steady_state.mesh.double_sided_impacts = r.double_impacts;
  s.steady_state.mesh.dte_rms = r.dte_rms;
  s.steady_state.mesh.dynamic_factor = r.dynamic_factor;
  s.steady_state.driven_speed.min = acc->speed_min;
  s.steady_state.driven_speed.max = acc->speed_max;
  s.steady_state.load_torque.min = acc->T2_min;
  s.steady_state.load_torque.max = acc->T2_max;
  s.steady_state.load_torque.mean = r.load_mean;
  s.steady_state.load_torque.duty = r.load_duty;
  s.steady_state.load_torque.switches = r.load_switches;
  /* ... and over the steady window */
  s.steady_state.load_torque.sliding_mode.switches = r.sliding_switches;
  s.steady_state.load_torque.sliding_mode.time_s = r.sliding_time;
  s.steady_state.load_torque.sliding_mode.active = r.sliding_time > 0 || r.sliding_switches > 0;
  s.poincare.points = points;
  s.poincare.period_s = period;
  return gdi_summary_write(path, c, &s, err);
}

int gd_run_check_outdir(const gd_run_opts *opts, gd_error *err) {
  if (!opts) GD_FAIL(err, GD_EINVAL, "gd_run_check_outdir: NULL options");
  if (opts->resume) {
    char p[GD_PATH_MAX + 64];
    int rc = gdi_path_join(p, sizeof p, opts->outdir ? opts->outdir : "", "checkpoint.bin", err);
    if (rc) return rc;
    if (!gdi_fs_is_dir(opts->outdir))
      GD_FAIL(err, GD_EIO, "%s: no such output directory to resume", opts->outdir);
    if (!gdi_fs_exists(p))
      GD_FAIL(err, GD_ESTATE, "%s: no checkpoint to resume from (run with --checkpoint-every)",
              opts->outdir);
    return GD_OK;
  }
  return gdi_fs_check_outdir(opts->outdir, opts->force, err);
}

/* true if dir holds at least one result file */
static bool holds_results(const char *dir) {
  for (int i = 0; gdi_result_names[i]; i++) {
    char p[GD_PATH_MAX + 64];
    if (gdi_path_join(p, sizeof p, dir, gdi_result_names[i], NULL) == GD_OK && gdi_fs_exists(p))
      return true;
  }
  return false;
}

/* everything one run holds, so that failures can clean up in one place */
typedef struct run_ctx {
  gd_case cs;                 /* the case in use */
  gd_model *model;
  gd_sim *sim;
  gdi_writer *ts, *pc;
  char workdir[GD_PATH_MAX + 32];   /* where files are written (outdir or its temp sibling) */
  bool swap;                        /* workdir is a temp sibling to swap in at the end */
  char ts_tmp[GD_PATH_MAX + 64], ts_final[GD_PATH_MAX + 64];
  char pc_tmp[GD_PATH_MAX + 64], pc_final[GD_PATH_MAX + 64];
  char ckpt_path[GD_PATH_MAX + 64], summary_path[GD_PATH_MAX + 64];
  char *yaml;
  bool keep_partial;                /* resuming: the partial outputs stay for another try */
} run_ctx;

static void ctx_free(run_ctx *x, bool failed) {
  gdi_writer_discard(x->ts);
  gdi_writer_discard(x->pc);
  x->ts = x->pc = NULL;
  if (failed && !x->keep_partial) {
    /* leave no partial file behind: temp outputs or the whole temp sibling */
    if (x->swap) {
      gdi_fs_remove_tree(x->workdir);
    } else {
      if (x->ts_tmp[0]) remove(x->ts_tmp);
      if (x->pc_tmp[0]) remove(x->pc_tmp);
    }
  }
  gd_sim_free(x->sim);
  gd_model_free(x->model);
  free(x->yaml);
}

static int set_paths(run_ctx *x, gd_error *err) {
  const char *ext = x->cs.output.format == GD_FORMAT_HDF5 ? "timeseries.h5" : "timeseries.csv";
  char tmpname[64];
  snprintf(tmpname, sizeof tmpname, "%s.tmp", ext);
  int rc = gdi_path_join(x->ts_final, sizeof x->ts_final, x->workdir, ext, err);
  if (!rc) rc = gdi_path_join(x->ts_tmp, sizeof x->ts_tmp, x->workdir, tmpname, err);
  if (!rc) rc = gdi_path_join(x->pc_final, sizeof x->pc_final, x->workdir, "poincare.csv", err);
  if (!rc) rc = gdi_path_join(x->pc_tmp, sizeof x->pc_tmp, x->workdir, "poincare.csv.tmp", err);
  if (!rc) rc = gdi_path_join(x->ckpt_path, sizeof x->ckpt_path, x->workdir, "checkpoint.bin",
                              err);
  if (!rc) rc = gdi_path_join(x->summary_path, sizeof x->summary_path, x->workdir,
                              "summary.json", err);
  return rc;
}

/* for resume: the partial output is the .tmp file (killed run) or the final one (a run that
   stopped cleanly); move the latter back to .tmp so that it is never seen half-extended */
static int reclaim_partial(const char *tmp, const char *final, gd_error *err) {
  if (gdi_fs_exists(tmp)) {
    if (gdi_fs_exists(final) && remove(final) != 0)
      GD_FAIL(err, GD_EIO, "%s: %s", final, strerror(errno));
    return GD_OK;
  }
  if (!gdi_fs_exists(final)) GD_FAIL(err, GD_EFORMAT, "%s: missing; cannot resume", final);
  return gdi_fs_rename(final, tmp, err);
}

/* a checkpoint: both streams flushed, their lengths recorded with the sim snapshot, the
   accumulator and the counters (n nominal steps done, kp the next Poincaré index) */
static int checkpoint(run_ctx *x, ckpt *k, unsigned long long n, unsigned long long kp,
                      double ck_every, double wall, const gdi_stats *acc, gd_error *err) {
  size_t r1 = 0, r2 = 0;
  long long b1 = 0, b2 = 0;
  int rc = gdi_writer_sync(x->ts, &r1, &b1, err);
  if (!rc) rc = gdi_writer_sync(x->pc, &r2, &b2, err);
  if (rc) return rc;
  k->n = n;
  k->k_next = kp;
  k->ts_rows = r1;
  k->pc_rows = r2;
  k->ts_bytes = b1;
  k->pc_bytes = b2;
  k->checkpoint_every = ck_every;
  k->wall_before = wall;
  memcpy(&k->acc, acc, sizeof *acc);
  rc = gd_sim_save(x->sim, &k->snap, err);
  if (!rc) rc = ckpt_write(x->ckpt_path, k, err);
  return rc;
}

int gd_run(const gd_case *c, const gd_run_opts *opts, gd_run_result *result, gd_error *err) {
  double wall0 = now_s();
  if (result) memset(result, 0, sizeof *result);
  if (!opts || (!c && !opts->resume)) GD_FAIL(err, GD_EINVAL, "gd_run: NULL argument");
  int rc = gd_run_check_outdir(opts, err);
  if (rc) return rc;

  run_ctx x;
  memset(&x, 0, sizeof x);
  ckpt k;
  memset(&k, 0, sizeof k);

  /* the case: as given, or the one stored in OUTDIR when resuming */
  if (opts->resume) {
    rc = gd_outdir_case(opts->outdir, &x.cs, err);
    if (rc) return rc;
  } else {
    x.cs = *c;
  }
  const gd_case *cs = &x.cs;
  if (!(cs->solver.dt > 0) || !(cs->solver.duration >= 0) || cs->output.every < 1)
    GD_FAIL(err, GD_ERANGE, "solver.dt, solver.duration, output.every: must be > 0, >= 0, >= 1");

  /* build the model before touching the file system: a bad case is refused untouched */
  x.model = gd_model_create(cs, err);
  if (!x.model) return err && err->code ? err->code : GD_EINVAL;
  x.sim = gd_sim_create(x.model, err);
  if (!x.sim) {
    rc = err && err->code ? err->code : GD_ENOMEM;
    ctx_free(&x, false);
    return rc;
  }
  rc = case_yaml(cs, &x.yaml, &(size_t){0}, err);
  if (rc) {
    ctx_free(&x, false);
    return rc;
  }

  /* where to write: OUTDIR itself, or (--force over results; gd_run_check_outdir has made sure
     that it holds only what geardyn wrote) a sibling swapped in at the end */
  if (opts->resume) {
    snprintf(x.workdir, sizeof x.workdir, "%s", opts->outdir);
    x.keep_partial = true;
  } else if (gdi_fs_is_dir(opts->outdir) && holds_results(opts->outdir)) {
    rc = gdi_fs_make_sibling(opts->outdir, "tmp", x.workdir, sizeof x.workdir, err);
    if (rc) {
      ctx_free(&x, false);
      return rc;
    }
    x.swap = true;
  } else {
    /* OUTDIR and its missing parents (mkdir -p), now that the case has been accepted */
    if (!gdi_fs_is_dir(opts->outdir) && (rc = gdi_fs_make_dirs(opts->outdir, err)) != GD_OK) {
      ctx_free(&x, false);
      return rc;
    }
    snprintf(x.workdir, sizeof x.workdir, "%s", opts->outdir);
  }
  rc = set_paths(&x, err);
  if (rc) goto fail;

  double dt = cs->solver.dt;
  unsigned long long nsteps = (unsigned long long)llround(cs->solver.duration / dt);
  double from = GD_IS_AUTO(cs->output.steady_state_from) ? 0.5 * cs->solver.duration
                                                           : cs->output.steady_state_from;
  double omega = cs->drive.frequency;
  double period = omega > 0 ? 2 * M_PI / omega : (double)GD_NAN;
  unsigned long long every = (unsigned long long)cs->output.every;
  double ck_every = opts->checkpoint_every;
  gdi_stats acc;
  unsigned long long n = 0, kp = 0;
  double wall_before = 0;

  if (opts->resume) {
    /* restore: sim snapshot, accumulators, counters; cut the outputs back to the checkpoint */
    rc = ckpt_read(x.ckpt_path, &k, err);
    if (rc) goto fail_keep;
    rc = gd_sim_restore(x.sim, &k.snap, err);
    if (rc) goto fail_keep;
    memcpy(&acc, &k.acc, sizeof acc);
    n = k.n;
    kp = k.k_next;
    wall_before = k.wall_before;
    if (!(ck_every > 0)) ck_every = k.checkpoint_every;
    remove(x.summary_path); /* it describes the stop being resumed */
    rc = reclaim_partial(x.ts_tmp, x.ts_final, err);
    if (!rc) rc = reclaim_partial(x.pc_tmp, x.pc_final, err);
    if (rc) goto fail_keep;
    x.ts = gdi_writer_open(x.ts_tmp, cs->output.format, x.yaml, true, k.ts_rows, k.ts_bytes, err);
    if (!x.ts) { rc = err && err->code ? err->code : GD_EIO; goto fail_keep; }
    x.pc = gdi_writer_open(x.pc_tmp, GD_FORMAT_CSV, NULL, true, k.pc_rows, k.pc_bytes, err);
    if (!x.pc) { rc = err && err->code ? err->code : GD_EIO; goto fail_keep; }
  } else {
    /* fresh: case.yaml first, so the directory describes itself, then the streams */
    char path[GD_PATH_MAX + 64];
    rc = gdi_path_join(path, sizeof path, x.workdir, "case.yaml", err);
    if (!rc) rc = gdi_fs_write_atomic(path, x.yaml, strlen(x.yaml), err);
    if (rc) goto fail;
    x.ts = gdi_writer_open(x.ts_tmp, cs->output.format, x.yaml, false, 0, 0, err);
    if (!x.ts) { rc = err && err->code ? err->code : GD_EIO; goto fail; }
    x.pc = gdi_writer_open(x.pc_tmp, GD_FORMAT_CSV, NULL, false, 0, 0, err);
    if (!x.pc) { rc = err && err->code ? err->code : GD_EIO; goto fail; }
    gd_model_matrices mat;
    gd_model_get_matrices(x.model, &mat);
    gdi_stats_init(&acc, from, mat.half_backlash);
    /* first Poincaré index at or after the window start */
    if (omega > 0) {
      kp = from > 0 ? (unsigned long long)ceil(from / period) : 0;
      while ((double)kp * period < from) kp++;
    }
    /* the initial state: row 0, Poincaré sample k = 0 if the window starts at 0 */
    const gd_state *s0 = gd_sim_state(x.sim);
    double row[GD_COLUMNS];
    gdi_state_row(s0, row);
    rc = gdi_writer_row(x.ts, row, err);
    if (!rc && omega > 0 && kp == 0 && s0->t >= from) {
      rc = gdi_writer_row(x.pc, row, err);
      kp = 1;
    }
    if (rc) goto fail;
    gdi_stats_point(&acc, s0);
  }
  unsigned long long ck_steps =
      ck_every > 0 ? (unsigned long long)fmax(1.0, (double)llround(ck_every / dt)) : 0;

  /* the time loop: step, statistics, Poincaré samples, decimated rows, checkpoints */
  int stop_code = GD_OK;
  char stop_msg[512] = "";
  double next_progress = wall0 + 0.5;
  /* sa: the scalars of the previous step end (the statistics' trapezoids need no more; its
     q, v, a are not kept); serr: one error record for all steps (written only on failure) */
  gd_state sa = *gd_sim_state(x.sim), sp;
  gd_error serr = {0};
  serr.warn = err ? err->warn : NULL;
  serr.warn_ctx = err ? err->warn_ctx : NULL;
  /* steps to the next time-series row and checkpoint (n is a multiple of them there): counted
     down, not n % every, a 64-bit division in every step */
  unsigned long long to_row = every - n % every;
  unsigned long long to_ck = ck_steps ? ck_steps - n % ck_steps : 0;
  while (n < nsteps) {
    if (opts->stop && *opts->stop) {
      stop_code = GD_EINTERRUPT;
      snprintf(stop_msg, sizeof stop_msg, "interrupted at t = %.9g s", gd_sim_state(x.sim)->t);
      break;
    }
    if (!acc.have_switches0) gdi_stats_before_step(&acc, (double)(n + 1) * dt, x.sim);
    gdi_state_scalars(&sa, gd_sim_state(x.sim));
    int src = gd_sim_step(x.sim, &serr);
    if (src != GD_OK) {
      /* divergence (or a failed Newton solve): stop at once, keep what is valid */
      stop_code = src;
      snprintf(stop_msg, sizeof stop_msg, "%s",
               serr.msg[0] ? serr.msg : gd_strerror(src));
      break;
    }
    n++;
    const gd_state *sb = gd_sim_state(x.sim);
    gdi_stats_step(&acc, &sa, sb);
    gdi_stats_point(&acc, sb);
    double row[GD_COLUMNS];
    /* Poincaré samples inside this step, on the step's interpolant */
    while (omega > 0 && (double)kp * period <= sb->t) {
      double tk = (double)kp * period;
      if (tk >= acc.from && tk > sa.t) {
        gdi_state_at(x.sim, sb, tk, &sp);
        gdi_state_row(&sp, row);
        if ((rc = gdi_writer_row(x.pc, row, err))) goto fail;
      }
      kp++;
    }
    if (--to_row == 0) {
      to_row = every;
      gdi_state_row(sb, row);
      if ((rc = gdi_writer_row(x.ts, row, err))) goto fail;
    }
    if (ck_steps && --to_ck == 0) {
      to_ck = ck_steps;
      if (n < nsteps) {
        /* periodic checkpoint: outputs flushed, their lengths recorded with the state */
        rc = checkpoint(&x, &k, n, kp, ck_every, wall_before + (now_s() - wall0), &acc, err);
        if (rc) goto fail;
      }
    }
    if (opts->progress && (n & 1023) == 0) {
      double tw = now_s();
      if (tw >= next_progress) {
        opts->progress(opts->progress_ctx, (double)n / (double)nsteps, sb->t);
        next_progress = tw + 0.5;
      }
    }
  }

  /* finish: a checkpoint at an interruption (so --resume continues from here), close and
     rename the streams, then the summary; with --force swap the new directory in */
  const gd_state *se = gd_sim_state(x.sim);
  double t_end = stop_code == GD_OK || stop_code == GD_EINTERRUPT ? se->t : sa.t;
  gd_sim_stats st;
  gd_sim_get_stats(x.sim, &st);
  double wall = wall_before + (now_s() - wall0);
  if (stop_code == GD_EINTERRUPT && ck_every > 0) {
    if ((rc = checkpoint(&x, &k, n, kp, ck_every, wall, &acc, err))) goto fail;
  }
  size_t pc_points = 0;
  if ((rc = gdi_writer_sync(x.pc, &pc_points, NULL, err))) goto fail;
  /* close both writers whatever happens to the first: the first error is the one reported */
  rc = gdi_writer_close(x.ts, err);
  x.ts = NULL;
  gd_error pc_err = {0};
  int pc_rc = gdi_writer_close(x.pc, rc ? &pc_err : err);
  x.pc = NULL;
  if (!rc) rc = pc_rc;
  if (rc) goto fail;
  if ((rc = gdi_fs_rename(x.ts_tmp, x.ts_final, err))) goto fail;
  if ((rc = gdi_fs_rename(x.pc_tmp, x.pc_final, err))) goto fail;
  x.ts_tmp[0] = x.pc_tmp[0] = '\0';
  const char *status = stop_code == GD_OK ? "complete"
                       : stop_code == GD_EINTERRUPT ? "interrupted" : "diverged";
  rc = write_summary(x.summary_path, cs, x.model, &acc, &st, status,
                     stop_code == GD_OK ? NULL : stop_msg, t_end, wall, period,
                     (unsigned long long)pc_points, err);
  if (rc) goto fail;
  if (stop_code == GD_OK) remove(x.ckpt_path); /* nothing left to resume */
  if (x.swap) {
    if ((rc = gdi_fs_swap_dir(x.workdir, opts->outdir, err))) goto fail;
    x.swap = false;
  }
  if (result) {
    result->status = stop_code;
    result->t_end = t_end;
    result->wall_s = wall;
    result->stats = st;
  }
  ctx_free(&x, false);
  if (stop_code != GD_OK) return gdi_fail(err, stop_code, "%s", stop_msg);
  return GD_OK;

fail:
  ctx_free(&x, true);
  if (result) result->status = rc;
  return rc;
fail_keep:
  /* resume refused or failed before writing: leave the directory as it was */
  ctx_free(&x, false);
  if (result) result->status = rc;
  return rc;
}
