/* SPDX-License-Identifier: GPL-3.0-or-later */
/* sweep_journal.c: a sweep's OUTDIR and run state: checks, the journal, open, store, finish, close */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "fsutil.h"
#include "sweep_internal.h"

const char *const gdi_sweep_files[] = {"sweep.yaml", "points.journal", "sweep.h5", "sweep.csv",
                                       "poincare.csv", NULL};

int gd_sweep_check_outdir(const gd_sweep_opts *o, gd_error *err) {
  if (!o || o->magic != GDI_SWEEP_OPTS_MAGIC)
    GD_FAIL(err, GD_EINVAL, "sweep options not initialised (gd_sweep_opts_default)");
  const char *dir = o->outdir;
  if (!dir || !*dir) GD_FAIL(err, GD_EINVAL, "sweep: no output directory (-o OUTDIR)");
  struct stat st;
  if (stat(dir, &st) == 0) {
    if (!S_ISDIR(st.st_mode))
      GD_FAIL(err, GD_EIO, "%s: exists and is not a directory; give a directory", dir);
    if (access(dir, W_OK | X_OK) != 0) GD_FAIL(err, GD_EIO, "%s: directory is not writable", dir);
    if (o->resume) {
      char p[GD_PATH_MAX + 32];
      int rc = gdi_path_join(p, sizeof p, dir, "sweep.yaml", err);
      if (rc) return rc;
      if (!gdi_fs_exists(p))
        GD_FAIL(err, GD_EIO, "%s: no sweep to resume (sweep.yaml missing)", dir);
      return GD_OK;
    }
    if (o->force) return gdi_fs_check_replace(dir, err); /* empty, or written by geardyn */
    for (int i = 0; gdi_sweep_files[i]; i++) {
      char p[GD_PATH_MAX + 32];
      int rc = gdi_path_join(p, sizeof p, dir, gdi_sweep_files[i], err);
      if (rc) return rc;
      if (gdi_fs_exists(p))
        GD_FAIL(err, GD_EEXIST, "%s: already holds sweep results (%s); use --force to replace "
                "them or --resume to continue", dir, gdi_sweep_files[i]);
    }
    return GD_OK;
  }
  if (errno != ENOENT) GD_FAIL(err, GD_EIO, "%s: %s", dir, strerror(errno));
  if (o->resume) GD_FAIL(err, GD_EIO, "%s: no such directory to resume", dir);
  /* a new directory, created with its missing parents when the sweep opens */
  return gdi_fs_check_new_dir(dir, err);
}


const gd_sweep_def *gdi_sweep_ctx_def(const gdi_sweep_ctx *ctx) { return &ctx->def; }
size_t gdi_sweep_ctx_rows(const gdi_sweep_ctx *ctx) { return ctx->rows; }
bool gdi_sweep_stopped(const gdi_sweep_ctx *ctx) {
  return ctx->abort || ctx->halt || (ctx->o.stop && *ctx->o.stop);
}

/* the points' warning sink: the caller's, each distinct text once (a sweep's points share
   their warnings: the model's, the Lyapunov re-run's), serialised across the threads */
static void sweep_warn(void *user, const char *message) {
  gdi_sweep_ctx *ctx = user;
  unsigned long long h = 1469598103934665603ULL; /* FNV-1a */
  for (const unsigned char *p = (const unsigned char *)message; *p; p++)
    h = (h ^ *p) * 1099511628211ULL;
#ifdef GD_WITH_OPENMP
#pragma omp critical(gd_sweep_warn)
#endif
  {
    int seen = 0;
    for (int i = 0; i < ctx->nwarned && !seen; i++) seen = ctx->warned[i] == h;
    if (!seen) {
      if (ctx->nwarned < (int)(sizeof ctx->warned / sizeof ctx->warned[0]))
        ctx->warned[ctx->nwarned++] = h;
      ctx->warn(ctx->warn_ctx, message);
    }
  }
}

gd_error gdi_sweep_error(gdi_sweep_ctx *ctx) {
  gd_error e = {0};
  if (ctx->warn) {
    e.warn = sweep_warn;
    e.warn_ctx = ctx;
  }
  return e;
}

void gdi_sweep_row_get(const gdi_sweep_ctx *ctx, size_t row, double *rec) {
  const gd_sweep_result *r = &ctx->res[row];
  rec[0] = ctx->done[row];
  rec[1] = r->has_final;
  memcpy(rec + 2, r->final_q, sizeof r->final_q);
  memcpy(rec + 2 + GD_NDOF, r->final_v, sizeof r->final_v);
}

void gdi_sweep_row_set(gdi_sweep_ctx *ctx, size_t row, const double *rec) {
  gd_sweep_result *r = &ctx->res[row];
  ctx->done[row] = rec[0] != 0;
  r->has_final = rec[1] != 0;
  memcpy(r->final_q, rec + 2, sizeof r->final_q);
  memcpy(r->final_v, rec + 2 + GD_NDOF, sizeof r->final_v);
}

void gdi_sweep_set_sink(gdi_sweep_ctx *ctx, gdi_sweep_sink sink, void *user) {
  ctx->sink = sink;
  ctx->sink_user = user;
}

static const char journal_magic[] = "geardyn-sweep-journal 1 rows ";

/* read the journal's complete records into the slots (a torn last record is dropped) */
static int journal_load(gdi_sweep_ctx *ctx, const char *path, long long *valid_len,
                        gd_error *err) {
  char *data = NULL;
  size_t len = 0;
  int rc = gdi_fs_read_all(path, &data, &len, err);
  if (rc) return rc;
  *valid_len = 0;
  size_t ml = strlen(journal_magic);
  const char *nl = memchr(data, '\n', len);
  if (!nl || (size_t)(nl - data) < ml || strncmp(data, journal_magic, ml) != 0 ||
      strtoull(data + ml, NULL, 10) != ctx->rows) {
    free(data);
    GD_FAIL(err, GD_EFORMAT, "%s: not the journal of this sweep (%zu rows)", path, ctx->rows);
  }
  const char *p = nl + 1, *end = data + len;
  *valid_len = p - data;
  while (p < end) {
    const char *e = memchr(p, '\n', (size_t)(end - p));
    if (!e) break;  /* torn record */
    gd_sweep_result r;
    if (gdi_sweep_record_parse(&ctx->def, p, (size_t)(e - p), &r) != GD_OK) break;
    if (!ctx->done[r.row]) {
      ctx->res[r.row] = r;
      ctx->done[r.row] = 1;
      ctx->ndone++;
      ctx->nresumed++;
    } else {
      gd_sweep_result_free(&r);
    }
    p = e + 1;
    *valid_len = p - data;
  }
  free(data);
  return GD_OK;
}

/* append one record and fsync it */
static int journal_append(gdi_sweep_ctx *ctx, const char *line, size_t len, gd_error *err) {
  size_t off = 0;
  while (off < len) {
    ssize_t w = write(ctx->jfd, line + off, len - off);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) GD_FAIL(err, GD_EIO, "%s/points.journal: write failed: %s", ctx->o.outdir,
                        strerror(errno));
    off += (size_t)w;
  }
  if (fsync(ctx->jfd) != 0)
    GD_FAIL(err, GD_EIO, "%s/points.journal: fsync failed: %s", ctx->o.outdir, strerror(errno));
  return GD_OK;
}

/* the journal's first line: the row count of the sweep it belongs to */
static int journal_head(gdi_sweep_ctx *ctx, gd_error *err) {
  char head[96];
  int n = snprintf(head, sizeof head, "%s%zu\n", journal_magic, ctx->rows);
  return journal_append(ctx, head, (size_t)n, err);
}

/* a new sweep: the directory and its missing parents (mkdir -p); with --force the old
   contents removed, which gd_sweep_check_outdir found to be geardyn's alone (results of a
   sweep or a run, report pages); then sweep.yaml, read back so that fresh and resumed runs
   use the same inputs, and an empty journal */
static int open_new(gdi_sweep_ctx *ctx, const char *jpath, gd_error *err) {
  const char *dir = ctx->o.outdir;
  int rc = GD_OK;
  if (!gdi_fs_is_dir(dir)) rc = gdi_fs_make_dirs(dir, err);
  else if (ctx->o.force) rc = gdi_fs_clear_outdir(dir, err);
  for (int i = 0; !rc && gdi_sweep_files[i]; i++) {
    char p[GD_PATH_MAX + 32];
    if (gdi_path_join(p, sizeof p, dir, gdi_sweep_files[i], NULL) == GD_OK) unlink(p);
  }
  if (!rc) rc = gdi_sweep_write_yaml(&ctx->def, dir, err);
  gd_sweep_def back;
  if (!rc) rc = gd_sweep_load(dir, &back, err);
  if (rc) return rc;
  /* the values as read back; where each key came from (file line, --set) as given */
  memcpy(back.base.line, ctx->def.base.line, sizeof back.base.line);
  ctx->def = back;
  ctx->jfd = open(jpath, O_WRONLY | O_CREAT | O_TRUNC | O_APPEND, 0666);
  if (ctx->jfd < 0) GD_FAIL(err, GD_EIO, "%s: %s", jpath, strerror(errno));
  return journal_head(ctx, err);
}

/* resume: the journal's complete records are kept, a torn tail is cut off */
static int open_resumed(gdi_sweep_ctx *ctx, const char *jpath, gd_error *err) {
  if (!gdi_fs_exists(jpath)) {
    ctx->jfd = open(jpath, O_WRONLY | O_CREAT | O_APPEND, 0666);
    if (ctx->jfd < 0) GD_FAIL(err, GD_EIO, "%s: %s", jpath, strerror(errno));
    return journal_head(ctx, err);
  }
  long long valid = 0;
  int rc = journal_load(ctx, jpath, &valid, err);
  if (!rc) rc = gdi_fs_truncate(jpath, valid, err);
  if (rc) return rc;
  ctx->jfd = open(jpath, O_WRONLY | O_APPEND);
  if (ctx->jfd < 0) GD_FAIL(err, GD_EIO, "%s: %s", jpath, strerror(errno));
  return GD_OK;
}

int gdi_sweep_open(const gd_sweep_def *d, const gd_sweep_opts *o, int writer,
                   gdi_sweep_ctx **out, gd_error *err) {
  *out = NULL;
  int rc = gd_sweep_validate(d, err);
  if (!rc && writer) rc = gd_sweep_check_outdir(o, err);
  if (rc) return rc;
  gdi_sweep_ctx *ctx = calloc(1, sizeof *ctx);
  if (!ctx) GD_FAIL(err, GD_ENOMEM, "sweep: out of memory");
  clock_gettime(CLOCK_MONOTONIC, &ctx->t0);
  ctx->def = *d;
  ctx->o = *o;
  ctx->writer = writer;
  ctx->jfd = -1;
  ctx->warn = err ? err->warn : NULL;
  ctx->warn_ctx = err ? err->warn_ctx : NULL;
  ctx->rows = gd_sweep_rows(d);
  ctx->res = calloc(ctx->rows, sizeof *ctx->res);
  ctx->done = calloc(ctx->rows, 1);
  if (!ctx->res || !ctx->done) {
    gdi_sweep_close(ctx);
    GD_FAIL(err, GD_ENOMEM, "sweep: out of memory for %zu rows", ctx->rows);
  }
  if (writer) {
    char jpath[GD_PATH_MAX + 32];
    rc = gdi_path_join(jpath, sizeof jpath, o->outdir, "points.journal", err);
    if (!rc) rc = o->resume ? open_resumed(ctx, jpath, err) : open_new(ctx, jpath, err);
  }
  if (rc) {
    gdi_sweep_close(ctx);
    return rc;
  }
  *out = ctx;
  return GD_OK;
}

/* store a finished row (caller serialises): slot, journal, progress; takes r's memory */
int gdi_sweep_store(gdi_sweep_ctx *ctx, gd_sweep_result *r, gd_error *err) {
  if (r->row >= ctx->rows || ctx->done[r->row]) {
    gd_sweep_result_free(r);
    return GD_OK;
  }
  int rc = GD_OK;
  if (ctx->jfd >= 0) {
    char *line;
    size_t len;
    rc = gdi_sweep_record_format(r, &line, &len);
    if (rc) rc = gdi_fail(err, rc, "sweep: out of memory for a journal record");
    else {
      rc = journal_append(ctx, line, len, err);
      free(line);
    }
  }
  if (rc) {
    gd_sweep_result_free(r);
    return rc;
  }
  size_t row = r->row;
  ctx->res[row] = *r;
  memset(r, 0, sizeof *r);
  ctx->done[row] = 1;
  ctx->ndone++;
  if (ctx->o.progress) {
    /* the callback's status: > 0 stops taking rows (as o->stop), < 0 the same, failing */
    int c = ctx->o.progress(ctx->o.progress_ctx, ctx->ndone, ctx->rows);
    if (c && !ctx->callback_rc) {
      ctx->callback_rc = c;
      ctx->halt = 1;
    }
  }
  return GD_OK;
}

/* the verdict on a sweep that stopped with rows missing (done of them in) */
static int rows_missing(gdi_sweep_ctx *ctx, size_t done, gd_error *err) {
  const char *dir = ctx->o.outdir;
  if (ctx->callback_rc < 0)
    GD_FAIL(err, GD_ECALLBACK, "%s: sweep stopped after %zu of %zu rows: the progress callback "
            "failed (returned %d); continue with --resume", dir, done, ctx->rows,
            ctx->callback_rc);
  if (ctx->callback_rc > 0)
    GD_FAIL(err, GD_EINTERRUPT, "%s: sweep stopped by the progress callback after %zu of %zu "
            "rows; continue with --resume", dir, done, ctx->rows);
  if (ctx->o.stop && *ctx->o.stop)
    GD_FAIL(err, GD_EINTERRUPT, "%s: sweep interrupted after %zu of %zu rows; continue with "
            "--resume", dir, done, ctx->rows);
  if (ctx->fail_code) return ctx->fail_code;
  GD_FAIL(err, GD_ESTATE, "%s: %zu of %zu rows missing", dir, ctx->rows - done, ctx->rows);
}

static void fill_summary(const gdi_sweep_ctx *ctx, size_t done, gd_sweep_summary *sum) {
  struct timespec t1;
  clock_gettime(CLOCK_MONOTONIC, &t1);
  sum->rows = ctx->rows;
  sum->done = done;
  sum->resumed = ctx->nresumed;
  size_t div = 0;
  for (size_t i = 0; i < ctx->rows; i++) div += ctx->done[i] && ctx->res[i].status == GD_EDIVERGE;
  sum->diverged = div;
  sum->wall_s = (double)(t1.tv_sec - ctx->t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - ctx->t0.tv_nsec);
}

int gdi_sweep_finish(gdi_sweep_ctx *ctx, gd_sweep_summary *sum, gd_error *err) {
  int rc = GD_OK;
  size_t done = 0;
  for (size_t i = 0; i < ctx->rows; i++) done += ctx->done[i];
  if (done < ctx->rows) {
    rc = rows_missing(ctx, done, err);
  } else {
    /* every row is in: the tables, whatever the callback said after the last one, and then
       its failure, if it failed */
    if (ctx->writer) rc = gd_sweep_write_tables(&ctx->def, ctx->res, ctx->o.outdir, err);
    if (!rc && ctx->callback_rc < 0)
      rc = gdi_fail(err, GD_ECALLBACK, "%s: the progress callback failed (returned %d) after "
                    "the last row; the tables are written", ctx->o.outdir, ctx->callback_rc);
  }
  if (sum) fill_summary(ctx, done, sum);
  return rc;
}

void gdi_sweep_close(gdi_sweep_ctx *ctx) {
  if (!ctx) return;
  if (ctx->jfd >= 0) close(ctx->jfd);
  if (ctx->res)
    for (size_t i = 0; i < ctx->rows; i++) gd_sweep_result_free(&ctx->res[i]);
  free(ctx->res);
  free(ctx->done);
  free(ctx);
}

