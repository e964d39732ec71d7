/* SPDX-License-Identifier: GPL-3.0-or-later */
/* run.c: the simulate driver: time loop, outputs, steady-state summary, checkpoint and resume */
#define _XOPEN_SOURCE 700

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "fsutil.h"
#include "loop.h"
#include "run_common.h"
#include "run_stats.h"
#include "summary.h"

/* ---- checkpoint file ---- */

enum { CKPT_VERSION = 5 }; /* 2: the shared accumulator of run_stats.h; 3: its sliding-mode
                              counters; 4: its angle-strobe count and span; 5: its fatigue
                              load spectra, and the sim's pi-law state */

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
  gdi_loop loop;                    /* the time loop, its counters and statistics */
  ckpt k;                           /* the checkpoint record, read on resume, rewritten */
  double ck_every;                  /* s between checkpoints, 0 = none */
  double wall0, wall_before;        /* wall clock at the start; s of earlier sessions */
  /* steps to the next time-series row and checkpoint (n is a multiple of them there):
     counted down, not n % every, a 64-bit division in every step */
  unsigned long long every, to_row, ck_steps, to_ck;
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
   loop's statistics and counters (n nominal steps done, k the next strobe index) */
static int checkpoint(run_ctx *x, gd_error *err) {
  size_t r1 = 0, r2 = 0;
  long long b1 = 0, b2 = 0;
  int rc = gdi_writer_sync(x->ts, &r1, &b1, err);
  if (!rc) rc = gdi_writer_sync(x->pc, &r2, &b2, err);
  if (rc) return rc;
  ckpt *k = &x->k;
  k->n = x->loop.n;
  k->k_next = x->loop.k;
  k->ts_rows = r1;
  k->pc_rows = r2;
  k->ts_bytes = b1;
  k->pc_bytes = b2;
  k->checkpoint_every = x->ck_every;
  k->wall_before = x->wall_before + (now_s() - x->wall0);
  memcpy(&k->acc, &x->loop.acc, sizeof k->acc);
  rc = gd_sim_save(x->sim, &k->snap, err);
  if (!rc) rc = ckpt_write(x->ckpt_path, k, err);
  return rc;
}

/* the loop's strobe sink: poincare.csv holds the strobe samples of the steady window */
static int run_strobe(void *user, const gd_state *s, bool in_window, gd_error *err) {
  run_ctx *x = user;
  if (!in_window) return GD_OK;
  double row[GD_COLUMNS];
  gdi_state_row(s, row);
  return gdi_writer_row(x->pc, row, err);
}

/* the loop's step sink: every output.every-th step end a time-series row, every ck_steps-th
   (before the last) a checkpoint */
static int run_step(void *user, const gd_state *s, gd_error *err) {
  run_ctx *x = user;
  int rc = GD_OK;
  if (--x->to_row == 0) {
    x->to_row = x->every;
    double row[GD_COLUMNS];
    gdi_state_row(s, row);
    rc = gdi_writer_row(x->ts, row, err);
  }
  if (!rc && x->ck_steps && --x->to_ck == 0) {
    x->to_ck = x->ck_steps;
    if (x->loop.n < x->loop.nsteps) rc = checkpoint(x, err);
  }
  return rc;
}

/* the case (as given, or OUTDIR's when resuming), its model, sim and YAML text, and the loop
   over them: a bad case is refused before the file system is touched */
static int prepare(run_ctx *x, const gd_case *c, const gd_run_opts *opts, gd_error *err) {
  if (opts->resume) {
    int rc = gd_outdir_case(opts->outdir, &x->cs, err);
    if (rc) return rc;
  } else {
    x->cs = *c;
  }
  const gd_case *cs = &x->cs;
  int rc = gdi_run_check_case(cs, err);
  if (rc) return rc;
  x->model = gd_model_create(cs, err);
  if (!x->model) return err && err->code ? err->code : GD_EINVAL;
  rc = gdi_run_setup(cs, x->model, &x->sim, &x->loop, err);
  if (!rc) rc = case_yaml(cs, &x->yaml, &(size_t){0}, err);
  if (rc) return rc;
  x->loop.stop = opts->stop;
  x->loop.progress = opts->progress;
  x->loop.progress_ctx = opts->progress_ctx;
  x->loop.sink = (gdi_loop_sinks){x, run_strobe, run_step};
  x->every = (unsigned long long)cs->output.every;
  x->ck_every = opts->checkpoint_every;
  return GD_OK;
}

/* where to write: OUTDIR itself, or (--force over results; gd_run_check_outdir has made sure
   that it holds only what geardyn wrote) a sibling swapped in at the end */
static int choose_workdir(run_ctx *x, const gd_run_opts *opts, gd_error *err) {
  if (opts->resume) {
    x->keep_partial = true;
  } else if (gdi_fs_is_dir(opts->outdir) && holds_results(opts->outdir)) {
    x->swap = true;
    return gdi_fs_make_sibling(opts->outdir, "tmp", x->workdir, sizeof x->workdir, err);
  } else if (!gdi_fs_is_dir(opts->outdir)) {
    /* OUTDIR and its missing parents (mkdir -p), now that the case has been accepted */
    int rc = gdi_fs_make_dirs(opts->outdir, err);
    if (rc) return rc;
  }
  snprintf(x->workdir, sizeof x->workdir, "%s", opts->outdir);
  return GD_OK;
}

/* resume: the sim snapshot, the loop's counters and statistics, and the outputs cut back to
   the checkpoint; on failure the directory is left as it was */
static int open_resume(run_ctx *x, gd_error *err) {
  int rc = ckpt_read(x->ckpt_path, &x->k, err);
  if (!rc) rc = gd_sim_restore(x->sim, &x->k.snap, err);
  if (rc) return rc;
  memcpy(&x->loop.acc, &x->k.acc, sizeof x->loop.acc);
  x->loop.n = x->k.n;
  x->loop.k = x->k.k_next;
  x->loop.t_end = gd_sim_state(x->sim)->t;
  x->wall_before = x->k.wall_before;
  if (!(x->ck_every > 0)) x->ck_every = x->k.checkpoint_every;
  remove(x->summary_path); /* it describes the stop being resumed */
  rc = reclaim_partial(x->ts_tmp, x->ts_final, err);
  if (!rc) rc = reclaim_partial(x->pc_tmp, x->pc_final, err);
  if (rc) return rc;
  x->ts = gdi_writer_open(x->ts_tmp, x->cs.output.format, x->cs.output.compression, x->yaml,
                          true, x->k.ts_rows, x->k.ts_bytes, err);
  if (!x->ts) return err && err->code ? err->code : GD_EIO;
  x->pc = gdi_writer_open(x->pc_tmp, GD_FORMAT_CSV, GD_COMPRESSION_NONE, NULL, true,
                          x->k.pc_rows, x->k.pc_bytes, err);
  if (!x->pc) return err && err->code ? err->code : GD_EIO;
  return GD_OK;
}

/* fresh: case.yaml first, so the directory describes itself, then the streams, the initial
   state's row 0 and the loop's start (its strobe sample k = 0 if the window starts at 0) */
static int open_fresh(run_ctx *x, gd_error *err) {
  char path[GD_PATH_MAX + 64];
  int rc = gdi_path_join(path, sizeof path, x->workdir, "case.yaml", err);
  if (!rc) rc = gdi_fs_write_atomic(path, x->yaml, strlen(x->yaml), err);
  if (rc) return rc;
  x->ts = gdi_writer_open(x->ts_tmp, x->cs.output.format, x->cs.output.compression, x->yaml,
                          false, 0, 0, err);
  if (!x->ts) return err && err->code ? err->code : GD_EIO;
  x->pc = gdi_writer_open(x->pc_tmp, GD_FORMAT_CSV, GD_COMPRESSION_NONE, NULL, false, 0, 0,
                          err);
  if (!x->pc) return err && err->code ? err->code : GD_EIO;
  double row[GD_COLUMNS];
  gdi_state_row(gd_sim_state(x->sim), row);
  rc = gdi_writer_row(x->ts, row, err);
  return rc ? rc : gdi_loop_start(&x->loop, err);
}

/* close both writers whatever happens to the first (the first error is the one reported),
   then rename the streams to their final names; *pc_points: the Poincaré rows */
static int close_streams(run_ctx *x, size_t *pc_points, gd_error *err) {
  int rc = gdi_writer_sync(x->pc, pc_points, NULL, err);
  if (rc) return rc;
  rc = gdi_writer_close(x->ts, err);
  x->ts = NULL;
  gd_error pc_err = gdi_error_child(err);
  int pc_rc = gdi_writer_close(x->pc, rc ? &pc_err : err);
  x->pc = NULL;
  if (!rc) rc = pc_rc;
  if (!rc) rc = gdi_fs_rename(x->ts_tmp, x->ts_final, err);
  if (!rc) rc = gdi_fs_rename(x->pc_tmp, x->pc_final, err);
  if (!rc) x->ts_tmp[0] = x->pc_tmp[0] = '\0';
  return rc;
}

/* the end of a run: a checkpoint at a stop by the caller (so --resume continues from
   there), the streams, the summary, and with --force the new directory swapped in */
static int finish(run_ctx *x, const gd_run_opts *opts, gd_run_result *result, gd_error *err) {
  const gdi_loop *L = &x->loop;
  int stop = L->status;
  gd_sim_stats st;
  gd_sim_get_stats(x->sim, &st);
  int rc = GD_OK;
  if ((stop == GD_EINTERRUPT || stop == GD_ECALLBACK) && x->ck_every > 0) rc = checkpoint(x, err);
  double wall = x->wall_before + (now_s() - x->wall0);
  size_t pc_points = 0;
  if (!rc) rc = close_streams(x, &pc_points, err);
  if (rc) return rc;
  gd_summary s;
  gdi_run_summary(&x->cs, x->model, L, &st, gdi_run_status_name(stop),
                  stop == GD_OK ? NULL : L->msg, wall, (unsigned long long)pc_points, &s);
  rc = gdi_summary_write(x->summary_path, &x->cs, &s, err);
  if (rc) return rc;
  if (stop == GD_OK) remove(x->ckpt_path); /* nothing left to resume */
  if (x->swap) {
    if ((rc = gdi_fs_swap_dir(x->workdir, opts->outdir, err))) return rc;
    x->swap = false;
  }
  if (result) {
    result->status = stop;
    result->t_end = L->t_end;
    result->wall_s = wall;
    result->stats = st;
  }
  return GD_OK;
}

/* a failure before anything was written (a case refused, an OUTDIR that cannot be made) */
static int fail_untouched(run_ctx *x, gd_run_result *result, int rc) {
  ctx_free(x, false);
  if (result) result->status = rc;
  return rc;
}

int gd_run(const gd_case *c, const gd_run_opts *opts, gd_run_result *result, gd_error *err) {
  if (result) memset(result, 0, sizeof *result);
  if (!opts || (!c && !opts->resume)) GD_FAIL(err, GD_EINVAL, "gd_run: NULL argument");
  int rc = gd_run_check_outdir(opts, err);
  if (rc) return rc;
  run_ctx *x = calloc(1, sizeof *x);
  if (!x) GD_FAIL(err, GD_ENOMEM, "gd_run: out of memory");
  x->wall0 = now_s();
  rc = prepare(x, c, opts, err);
  if (!rc) rc = choose_workdir(x, opts, err);
  if (rc) {
    rc = fail_untouched(x, result, rc);
    free(x);
    return rc;
  }
  /* from here a failure removes what this run wrote (a resume keeps its partial outputs) */
  rc = set_paths(x, err);
  if (!rc) rc = opts->resume ? open_resume(x, err) : open_fresh(x, err);
  gdi_loop *L = &x->loop;
  x->ck_steps =
      x->ck_every > 0 ? (unsigned long long)fmax(1.0, (double)llround(x->ck_every / L->dt)) : 0;
  x->to_row = x->every - L->n % x->every;
  x->to_ck = x->ck_steps ? x->ck_steps - L->n % x->ck_steps : 0;
  if (!rc) rc = gdi_loop_run(L, err);
  if (!rc) rc = finish(x, opts, result, err);
  int stop = L->status;
  char msg[sizeof L->msg];
  memcpy(msg, L->msg, sizeof msg);
  ctx_free(x, rc != GD_OK);
  free(x);
  if (rc) {
    if (result) result->status = rc;
    return rc;
  }
  if (stop != GD_OK) return gdi_fail(err, stop, "%s", msg);
  return GD_OK;
}
