/* SPDX-License-Identifier: GPL-3.0-or-later */
/* test_runner.c: the run in memory (gd_embed.h) against gd_run's files: rows bit-identical to
   timeseries.h5, strobes to poincare.csv, summary text to summary.json but for wall_s; chunks
   and pieces equal to one call; observer stop and failure, stop flag, progress callback;
   divergence; refusals; the heap cases; doc/api.md's copy of examples/embed.c */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <signal.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fsutil.h"
#include "gd_test.h"
#include "gd_test_tmpdir.h"

static char root[256];

/* the paper's backlash case, 0.3 s, with the --set values given (NULL-terminated) */
static void backlash_case(gd_case *c, const char *const *sets) {
  gd_error err = {0};
  gd_case_default(c);
  GD_CHECK_STATUS(gd_case_load(c, GD_SOURCE_DIR "/examples/cobem2023-backlash.yaml", &err),
                  GD_OK);
  GD_CHECK_STATUS(gd_case_set(c, "solver.duration=0.3", &err), GD_OK);
  for (int i = 0; sets && sets[i]; i++) GD_CHECK_STATUS(gd_case_set(c, sets[i], &err), GD_OK);
}

/* what gd_run wrote into dir: both series as row-major arrays and the summary's text */
typedef struct ref_run {
  int status;
  size_t nts, npc;
  double *ts, *pc;
  char *summary;
} ref_run;

static double *rows_of(const gd_series *s) {
  double *rows = malloc((s->n ? s->n : 1) * GD_COLUMNS * sizeof *rows);
  if (!rows) return NULL;
  for (size_t i = 0; i < s->n; i++)
    for (int c = 0; c < GD_COLUMNS; c++) rows[i * GD_COLUMNS + c] = s->col[c][i];
  return rows;
}

static void ref_make(const gd_case *c, const char *name, ref_run *ref) {
  memset(ref, 0, sizeof *ref);
  char dir[400], path[500];
  snprintf(dir, sizeof dir, "%s/%s", root, name);
  gd_run_opts o;
  memset(&o, 0, sizeof o);
  o.outdir = dir;
  gd_error err = {0};
  ref->status = gd_run(c, &o, NULL, &err);
  gd_series s;
  GD_CHECK_STATUS(gd_series_read(dir, "timeseries", &s, &err), GD_OK);
  ref->nts = s.n;
  ref->ts = rows_of(&s);
  gd_series_free(&s);
  GD_CHECK_STATUS(gd_series_read(dir, "poincare", &s, &err), GD_OK);
  ref->npc = s.n;
  ref->pc = rows_of(&s);
  gd_series_free(&s);
  snprintf(path, sizeof path, "%s/summary.json", dir);
  GD_CHECK_STATUS(gdi_fs_read_all(path, &ref->summary, NULL, &err), GD_OK);
}

static void ref_free(ref_run *ref) {
  free(ref->ts);
  free(ref->pc);
  free(ref->summary);
}

/* true if line s[0..n) holds key */
static bool line_has(const char *s, size_t n, const char *key) {
  size_t k = strlen(key);
  for (size_t i = 0; i + k <= n; i++)
    if (memcmp(s + i, key, k) == 0) return true;
  return false;
}

/* text a and b line by line, the lines of "wall_s" excepted */
static bool same_but_wall(const char *a, const char *b) {
  if (!a || !b) return false;
  while (*a && *b) {
    const char *ea = strchr(a, '\n'), *eb = strchr(b, '\n');
    size_t la = ea ? (size_t)(ea - a) : strlen(a), lb = eb ? (size_t)(eb - b) : strlen(b);
    bool wall = line_has(a, la, "\"wall_s\":") && line_has(b, lb, "\"wall_s\":");
    if (!wall && (la != lb || memcmp(a, b, la) != 0)) {
      fprintf(stderr, "differs: %.*s | %.*s\n", (int)la, a, (int)lb, b);
      return false;
    }
    a += la + (ea ? 1 : 0);
    b += lb + (eb ? 1 : 0);
  }
  return *a == *b;
}

static bool same_rows(const double *a, const double *b, size_t n) {
  return n == 0 || memcmp(a, b, n * GD_COLUMNS * sizeof *a) == 0;
}

/* a buffer of n rows, every value NaN until written (so that a row the runner misses shows,
   whatever an earlier buffer at the same address held) */
static double *nan_rows(size_t n) {
  double *rows = malloc((n ? n : 1) * GD_COLUMNS * sizeof *rows);
  if (rows) memset(rows, 0xff, (n ? n : 1) * GD_COLUMNS * sizeof *rows);
  return rows;
}

static char *summary_text(const gd_runner *r) {
  char *json = NULL;
  gd_error err = {0};
  GD_CHECK_STATUS(gd_runner_summary_json(r, &json, &err), GD_OK);
  return json;
}

/* the strobes and the summary of runner r (at its end) against ref */
static void check_end(const gd_runner *r, const ref_run *ref) {
  size_t np = 0;
  const double *pc = gd_runner_strobes(r, &np);
  GD_CHECK_EQ_INT(np, ref->npc);
  GD_CHECK(np == ref->npc && same_rows(pc, ref->pc, np));
  char *json = summary_text(r);
  GD_CHECK(same_but_wall(json, ref->summary));
  gd_free(json);
}

/* one call into a buffer of every row: the same bits as gd_run's files */
static void one_call(const gd_case *c, const ref_run *ref, double **rows_out) {
  gd_error err = {0};
  gd_runner *r = gd_runner_create(c, NULL, &err);
  GD_CHECK(r != NULL);
  if (!r) return;
  size_t total = gd_runner_rows_total(r), written = 0;
  if (ref->status == GD_OK) GD_CHECK_EQ_INT(total, ref->nts);
  double *rows = nan_rows(total);
  /* a max_rows beyond every row the run has (the buffer holds them all: no more are written) */
  GD_CHECK_STATUS(gd_runner_advance_rows(r, GD_INF, rows, SIZE_MAX, &written, &err),
                  ref->status);
  GD_CHECK_EQ_INT(written, ref->nts);
  GD_CHECK(written == ref->nts && same_rows(rows, ref->ts, written));
  GD_CHECK(gd_runner_done(r));
  gd_run_result res;
  GD_CHECK_STATUS(gd_runner_result(r, &res), GD_OK);
  GD_CHECK_EQ_INT(res.status, ref->status);
  GD_CHECK(res.t_end == gd_runner_time(r) && res.wall_s > 0 && res.stats.steps > 0);
  check_end(r, ref);
  gd_runner_free(r);
  if (rows_out) *rows_out = rows;
  else free(rows);
}

static int count_calls(void *ctx, double fraction, double t) {
  (void)t;
  ++*(int *)ctx;
  return fraction >= 0 && fraction <= 1 ? 0 : -1;
}

static double wall_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* chunks of a few rows, and pieces to times off and on the grid: the same as one call */
static void chunked(const gd_case *c, const ref_run *ref) {
  gd_error err = {0};
  gd_runner *r = gd_runner_create(c, NULL, &err);
  GD_CHECK(r != NULL);
  if (!r) return;
  double *rows = nan_rows(ref->nts);
  size_t got = 0, w = 0, chunk = 1;
  /* a progress callback that only counts: about every 0.5 s of wall time, not at every
     1024 steps of each piece */
  int calls = 0;
  gd_runner_set_progress(r, count_calls, &calls);
  double w0 = wall_now();
  GD_CHECK_STATUS(gd_runner_advance_rows(r, 0.1234, rows, 3, &w, &err), GD_OK);
  GD_CHECK_EQ_INT(w, 3);
  GD_CHECK(gd_runner_time(r) == ref->ts[2 * GD_COLUMNS]); /* at the row that filled it */
  got += w;
  /* to 0.1234 s (between grid points when dt does not divide it: the step end below), to the
     grid point 0.2 s given a little short, then to the end; chunks of 1 to 13 rows */
  const double targets[3] = {0.1234, 0.2 * (1 - 1e-12), GD_INF};
  for (int phase = 0; phase < 3; phase++) {
    for (;;) {
      size_t room = ref->nts - got < chunk ? ref->nts - got : chunk;
      GD_CHECK_STATUS(gd_runner_advance_rows(r, targets[phase], rows + got * GD_COLUMNS, room,
                                             &w, &err),
                      GD_OK);
      got += w;
      chunk = chunk % 13 + 1;
      if (w < room || room == 0) break;
    }
    double want = phase == 0 ? floor(0.1234 / c->solver.dt + 1e-6) * c->solver.dt : 0.2;
    if (phase < 2) {
      GD_CHECK_CLOSE(gd_runner_time(r), want, 0, 1e-12);
      GD_CHECK(!gd_runner_done(r));
      char *json = summary_text(r);
      GD_CHECK(json && strstr(json, "\"status\":\t\"interrupted\"") &&
               strstr(json, "\"message\":\t\"advanced to t = "));
      gd_free(json);
    }
  }
  GD_CHECK(gd_runner_done(r));
  GD_CHECK(calls >= 1 && calls <= 2 + (int)((wall_now() - w0) / 0.5));
  GD_CHECK_EQ_INT(got, ref->nts);
  GD_CHECK(got == ref->nts && same_rows(rows, ref->ts, got));
  /* done: a further call gives nothing */
  GD_CHECK_STATUS(gd_runner_advance_rows(r, GD_INF, rows, 1, &w, &err), GD_OK);
  GD_CHECK_EQ_INT(w, 0);
  check_end(r, ref);
  free(rows);
  gd_runner_free(r);
}

/* the observer: collects rows, stops (> 0) or fails (< 0) at row stop_at */
typedef struct obs_ctx {
  double *rows;
  size_t n, cap, stop_at;
  int ret;
} obs_ctx;

static int collect(void *ctx, const gd_state *s) {
  obs_ctx *o = ctx;
  if (o->n < o->cap) {
    double row[GD_COLUMNS];
    /* the columns as gd_column_name lists them */
    row[0] = s->t;
    memcpy(row + 1, s->q, GD_NDOF * sizeof *row);
    memcpy(row + 1 + GD_NDOF, s->v, GD_NDOF * sizeof *row);
    double tail[7] = {s->T1, s->T2, s->k_m, s->p, s->h, s->mesh_force, s->dte};
    memcpy(row + 1 + 2 * GD_NDOF, tail, sizeof tail);
    memcpy(o->rows + o->n * GD_COLUMNS, row, sizeof row);
  }
  o->n++;
  return o->n == o->stop_at ? o->ret : 0;
}

static void observer(const gd_case *c, const ref_run *ref) {
  gd_error err = {0};
  gd_runner *r = gd_runner_create(c, NULL, &err);
  GD_CHECK(r != NULL);
  if (!r) return;
  obs_ctx o = {nan_rows(ref->nts), 0, ref->nts, 5, 1};
  if (!o.rows) return;
  /* > 0: a clean stop at row 5, GD_OK, not done */
  GD_CHECK_STATUS(gd_runner_advance(r, GD_INF, collect, &o, &err), GD_OK);
  GD_CHECK_EQ_INT(o.n, 5);
  GD_CHECK(!gd_runner_done(r));
  GD_CHECK(gd_runner_time(r) == ref->ts[4 * GD_COLUMNS]);
  gd_run_result res;
  gd_runner_result(r, &res);
  GD_CHECK_EQ_INT(res.status, GD_EINTERRUPT);
  char *json = summary_text(r);
  GD_CHECK(json && strstr(json, "stopped by the observer"));
  gd_free(json);
  /* < 0: GD_ECALLBACK naming the value, usable after */
  o.stop_at = 1000;
  o.ret = -3;
  GD_CHECK_STATUS(gd_runner_advance(r, GD_INF, collect, &o, &err), GD_ECALLBACK);
  GD_CHECK(strstr(err.msg, "observer") && strstr(err.msg, "returned -3"));
  GD_CHECK_EQ_INT(o.n, 1000);
  gd_runner_result(r, &res);
  GD_CHECK_EQ_INT(res.status, GD_ECALLBACK);
  /* on to 0.1 s without an observer (its rows skipped), then the rest observed */
  GD_CHECK_STATUS(gd_runner_advance(r, 0.1, NULL, NULL, &err), GD_OK);
  size_t skip_to = (size_t)llround(0.1 / c->solver.dt) / (size_t)c->output.every + 1;
  GD_CHECK(fabs(gd_runner_time(r) - 0.1) < 1e-12);
  o.n = skip_to;
  o.stop_at = 0;
  GD_CHECK_STATUS(gd_runner_advance(r, GD_INF, collect, &o, &err), GD_OK);
  GD_CHECK_EQ_INT(o.n, ref->nts);
  /* the rows observed: 0 to 999, then from 0.1 s on */
  GD_CHECK(same_rows(o.rows, ref->ts, 1000));
  GD_CHECK(o.n == ref->nts && same_rows(o.rows + skip_to * GD_COLUMNS,
                                        ref->ts + skip_to * GD_COLUMNS, o.n - skip_to));
  GD_CHECK(gd_runner_done(r));
  check_end(r, ref);
  free(o.rows);
  gd_runner_free(r);
}

/* an observer that advances its own runner */
static int reenter(void *ctx, const gd_state *s) {
  (void)s;
  gd_error e = {0};
  int rc = gd_runner_advance(ctx, GD_INF, NULL, NULL, &e);
  return rc == GD_ESTATE && strstr(e.msg, "own observer") ? 1 : -1;
}

static volatile sig_atomic_t flag;

static int progress_stop(void *ctx, double fraction, double t) {
  (void)fraction;
  (void)t;
  return *(int *)ctx;
}

/* the stop flag and the progress callback: GD_EINTERRUPT / GD_ECALLBACK, usable after, the
   same bits in the end */
static void stops(const gd_case *c, const ref_run *ref) {
  gd_error err = {0};
  gd_runner *r = gd_runner_create(c, NULL, &err);
  GD_CHECK(r != NULL);
  if (!r) return;
  double *rows = nan_rows(ref->nts);
  size_t got = 0, w = 0;
  GD_CHECK_STATUS(gd_runner_advance_rows(r, 0.05, rows, ref->nts, &w, &err), GD_OK);
  got += w;
  double t0 = gd_runner_time(r);
  flag = 1;
  gd_runner_set_stop(r, &flag);
  GD_CHECK_STATUS(gd_runner_advance_rows(r, GD_INF, rows + got * GD_COLUMNS, ref->nts - got, &w,
                                         &err),
                  GD_EINTERRUPT);
  GD_CHECK(strstr(err.msg, "interrupted at t = ") != NULL);
  GD_CHECK_EQ_INT(w, 0);
  GD_CHECK(gd_runner_time(r) == t0 && !gd_runner_done(r));
  char *json = summary_text(r);
  GD_CHECK(json && strstr(json, "\"status\":\t\"interrupted\"") &&
           strstr(json, "\"message\":\t\"interrupted at t = "));
  gd_free(json);
  flag = 0;
  /* the progress callback (first after 1024 steps): > 0 interrupts, < 0 fails */
  int ret = 1;
  gd_runner_set_progress(r, progress_stop, &ret);
  err = (gd_error){0};
  GD_CHECK_STATUS(gd_runner_advance_rows(r, GD_INF, rows + got * GD_COLUMNS, ref->nts - got, &w,
                                         &err),
                  GD_EINTERRUPT);
  GD_CHECK(strstr(err.msg, "progress callback") != NULL);
  got += w;
  GD_CHECK(gd_runner_time(r) > t0 && !gd_runner_done(r));
  ret = -2;
  gd_runner_set_progress(r, progress_stop, &ret); /* called again at the next 1024 steps */
  GD_CHECK_STATUS(gd_runner_advance_rows(r, GD_INF, rows + got * GD_COLUMNS, ref->nts - got, &w,
                                         &err),
                  GD_ECALLBACK);
  GD_CHECK(strstr(err.msg, "returned -2") != NULL);
  got += w;
  gd_runner_set_progress(r, NULL, NULL);
  gd_runner_set_stop(r, NULL);
  GD_CHECK_STATUS(gd_runner_advance_rows(r, GD_INF, rows + got * GD_COLUMNS, ref->nts - got, &w,
                                         &err),
                  GD_OK);
  got += w;
  GD_CHECK_EQ_INT(got, ref->nts);
  GD_CHECK(got == ref->nts && same_rows(rows, ref->ts, got));
  check_end(r, ref);
  free(rows);
  gd_runner_free(r);
}

/* a drive torque 1e5 times the paper's: diverged, as gd_run's files say, and it stays so */
static void divergence(void) {
  gd_case c;
  gd_case_default(&c);
  c.solver.duration = 0.05;
  c.drive.mean_torque *= 1e5;
  c.drive.floating_torque *= 1e5;
  ref_run ref;
  ref_make(&c, "diverge", &ref);
  GD_CHECK_EQ_INT(ref.status, GD_EDIVERGE);
  one_call(&c, &ref, NULL);
  gd_error err = {0};
  gd_runner *r = gd_runner_create(&c, NULL, &err);
  GD_CHECK(r != NULL);
  if (r) {
    GD_CHECK_STATUS(gd_runner_advance(r, GD_INF, NULL, NULL, &err), GD_EDIVERGE);
    GD_CHECK(gd_runner_done(r) && gd_runner_time(r) < c.solver.duration);
    char msg[512];
    memcpy(msg, err.msg, sizeof msg);
    err = (gd_error){0};
    GD_CHECK_STATUS(gd_runner_advance(r, GD_INF, NULL, NULL, &err), GD_EDIVERGE);
    GD_CHECK(strcmp(err.msg, msg) == 0);
    char *json = summary_text(r);
    GD_CHECK(json && strstr(json, "\"status\":\t\"diverged\""));
    GD_CHECK(same_but_wall(json, ref.summary));
    gd_free(json);
    gd_runner_free(r);
  }
  ref_free(&ref);
}

/* bad arguments: GD_EINVAL (GD_ERANGE, GD_EUNSUP, GD_ESTATE) with a message saying which */
static void refusals(void) {
  gd_error err = {0};
  GD_CHECK(gd_runner_create(NULL, NULL, &err) == NULL);
  GD_CHECK(err.code == GD_EINVAL && strstr(err.msg, "NULL case"));
  gd_case c;
  memset(&c, 0, sizeof c);
  err = (gd_error){0};
  GD_CHECK(gd_runner_create(&c, NULL, &err) == NULL);
  GD_CHECK(err.code == GD_EINVAL && strstr(err.msg, "gd_case_default"));
  gd_case_default(&c);
  c.output.every = 0;
  err = (gd_error){0};
  GD_CHECK(gd_runner_create(&c, NULL, &err) == NULL);
  GD_CHECK(err.code != GD_OK && strstr(err.msg, "output.every"));
  gd_case_default(&c);
  c.solver.duration = 0.01;
  double theta[2] = {0, 1}, k[2] = {1e8, 1e8};
  gd_inputs in;
  memset(&in, 0, sizeof in);
  in.mesh_theta = theta;
  in.mesh_k = k;
  in.mesh_n = 2;
  err = (gd_error){0};
  gd_runner *r = gd_runner_create(&c, &in, &err);
  if (r) {
    /* the inputs are built: a run with them */
    GD_CHECK_STATUS(gd_runner_advance(r, GD_INF, NULL, NULL, &err), GD_OK);
    gd_runner_free(r);
  } else {
    GD_CHECK(err.code == GD_EUNSUP && strstr(err.msg, "inputs"));
  }
  memset(&in, 0, sizeof in);
  err = (gd_error){0};
  r = gd_runner_create(&c, &in, &err); /* all empty: the case's own */
  GD_CHECK(r != NULL);
  if (!r) return;
  double rows[GD_COLUMNS];
  size_t w = 7;
  GD_CHECK_STATUS(gd_runner_advance(NULL, 1.0, NULL, NULL, &err), GD_EINVAL);
  GD_CHECK(strstr(err.msg, "NULL runner") != NULL);
  GD_CHECK_STATUS(gd_runner_advance(r, GD_NAN, NULL, NULL, &err), GD_EINVAL);
  GD_CHECK(strstr(err.msg, "t_end") != NULL);
  GD_CHECK_STATUS(gd_runner_advance_rows(r, 1.0, NULL, 4, &w, &err), GD_EINVAL);
  GD_CHECK(strstr(err.msg, "NULL rows") != NULL && w == 0);
  GD_CHECK_STATUS(gd_runner_advance_rows(r, 1.0, rows, 1, NULL, &err), GD_EINVAL);
  GD_CHECK(strstr(err.msg, "NULL written") != NULL);
  GD_CHECK_STATUS(gd_runner_advance_rows(NULL, 1.0, rows, 1, &w, &err), GD_EINVAL);
  GD_CHECK_STATUS(gd_runner_summary_json(r, NULL, &err), GD_EINVAL);
  GD_CHECK_STATUS(gd_runner_summary(NULL, NULL, &err), GD_EINVAL);
  GD_CHECK_STATUS(gd_runner_result(NULL, NULL), GD_EINVAL);
  GD_CHECK(gd_runner_strobes(NULL, &w) == NULL && w == 0);
  GD_CHECK(gd_runner_model(r) != NULL && gd_runner_sim(r) != NULL);
  GD_CHECK(gd_runner_time(r) == 0.0);
  /* before the start: nothing, not even row 0 */
  GD_CHECK_STATUS(gd_runner_advance_rows(r, -1.0, rows, 1, &w, &err), GD_OK);
  GD_CHECK_EQ_INT(w, 0);
  /* max_rows = 0: nothing */
  GD_CHECK_STATUS(gd_runner_advance_rows(r, 1.0, rows, 0, &w, &err), GD_OK);
  GD_CHECK(w == 0 && gd_runner_time(r) == 0.0);
  /* an observer advancing its own runner is refused (GD_ESTATE), from row 0 on */
  err = (gd_error){0};
  GD_CHECK_STATUS(gd_runner_advance(r, GD_INF, reenter, r, &err), GD_OK);
  GD_CHECK(gd_runner_time(r) == 0.0 && !gd_runner_done(r));
  gd_runner_free(r);
  gd_runner_free(NULL);
}

/* case c as YAML text (malloc'd) */
static char *case_text(const gd_case *c) {
  char *text = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&text, &len);
  if (!f) return NULL;
  int rc = gd_case_write_yaml(c, f, NULL);
  fclose(f);
  if (rc != GD_OK) {
    free(text);
    return NULL;
  }
  return text;
}

static void keep_warning(void *ctx, const char *message) {
  if (strstr(message, "aliases")) ++*(int *)ctx;
}

/* gd_run's warning of a time series that aliases the mesh mode reaches the creator's sink */
static void aliasing_warning(void) {
  gd_case c;
  gd_case_default(&c);
  c.solver.duration = 0.01;
  c.output.every = 50;
  int seen = 0;
  gd_error err = {0};
  err.warn = keep_warning;
  err.warn_ctx = &seen;
  gd_runner *r = gd_runner_create(&c, NULL, &err);
  GD_CHECK(r != NULL);
  GD_CHECK_EQ_INT(seen, 1);
  gd_runner_free(r);
}

/* the heap cases */
static void heap_cases(void) {
  gd_case d, *c = gd_case_new();
  GD_CHECK(c != NULL);
  if (!c) return;
  gd_case_default(&d);
  char *a = case_text(c), *b = case_text(&d);
  GD_CHECK(a && b && strcmp(a, b) == 0 && strcmp(c->source, d.source) == 0 &&
           memcmp(c->line, d.line, sizeof d.line) == 0);
  free(a);
  free(b);
  gd_error err = {0};
  GD_CHECK_STATUS(gd_case_set(c, "pair.backlash=2e-6", &err), GD_OK);
  gd_case *e = gd_case_clone(c);
  GD_CHECK(e != NULL && memcmp(e, c, sizeof *c) == 0);
  GD_CHECK(gd_case_clone(NULL) == NULL);
  gd_case_delete(e);
  gd_case_delete(c);
  gd_case_delete(NULL);
  gd_free(NULL);
}

/* doc/api.md shows examples/embed.c (from its first #include on) as it is */
static void doc_example(void) {
  char *doc = NULL, *ex = NULL;
  GD_CHECK_STATUS(gdi_fs_read_all(GD_SOURCE_DIR "/doc/api.md", &doc, NULL, NULL), GD_OK);
  GD_CHECK_STATUS(gdi_fs_read_all(GD_SOURCE_DIR "/examples/embed.c", &ex, NULL, NULL), GD_OK);
  const char *body = ex ? strstr(ex, "#include") : NULL;
  GD_CHECK(doc && body && strstr(doc, body) != NULL);
  free(doc);
  free(ex);
}

int main(void) {
  if (!gd_test_make_tmpdir(root, sizeof root, "runner")) return 1;
  static const char *const sets[][3] = {
      {NULL},                                                   /* as the paper's file */
      {"output.steady_state_from=0", "output.every=3", NULL},   /* strobe k = 0 at the start */
      {"analysis.strobe=mesh", "output.format=csv", NULL},      /* an angle strobe */
  };
  for (size_t i = 0; i < sizeof sets / sizeof sets[0]; i++) {
    gd_case c;
    backlash_case(&c, sets[i]);
    ref_run ref;
    char name[32];
    snprintf(name, sizeof name, "ref%zu", i);
    ref_make(&c, name, &ref);
    GD_CHECK_EQ_INT(ref.status, GD_OK);
    GD_CHECK(ref.npc > 0);
    one_call(&c, &ref, NULL);
    chunked(&c, &ref);
    if (i == 0) {
      observer(&c, &ref);
      stops(&c, &ref);
    }
    ref_free(&ref);
  }
  divergence();
  refusals();
  aliasing_warning();
  heap_cases();
  doc_example();
  if (!getenv("GD_TEST_KEEP")) gdi_fs_remove_tree(root);
  return gd_test_summary();
}
