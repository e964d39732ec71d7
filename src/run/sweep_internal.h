/* SPDX-License-Identifier: GPL-3.0-or-later */
/* sweep_internal.h: the sweep driver's internal interface, shared by the sweep_*.c files, sweep_mpi.c and the tests */
#ifndef GEARDYN_SRC_SWEEP_INTERNAL_H_
#define GEARDYN_SRC_SWEEP_INTERNAL_H_

#include <signal.h>
#include <stdbool.h>
#include <stddef.h>
#include <time.h>

#include "gd_internal.h"
#include "geardyn/gd_sweep.h"

#define GDI_SWEEP_MAGIC 0x67645357u      /* gd_sweep_def.magic */
#define GDI_SWEEP_OPTS_MAGIC 0x67645350u /* gd_sweep_opts.magic */

/* the files of a sweep OUTDIR, NULL-terminated */
extern const char *const gdi_sweep_files[];

/* "none", "up", "down", "both": sweep.yaml's and sweep.h5's name of c */
const char *gdi_sweep_cont_name(gd_sweep_continuation c);

/* ---- the sweep run (sweep_journal.c; sweep.c runs its tasks) ---- */

typedef struct gdi_sweep_ctx gdi_sweep_ctx;

/* where finished rows go instead of gdi_sweep_store (MPI workers send them to rank 0) */
typedef int (*gdi_sweep_sink)(gdi_sweep_ctx *ctx, gd_sweep_result *r, void *user);

/* the state of one sweep run: definition, one result slot per row, the journal */
struct gdi_sweep_ctx {
  gd_sweep_def def;         /* the definition in use (as read back from sweep.yaml) */
  gd_sweep_opts o;
  size_t rows;
  gd_sweep_result *res;     /* slot per row */
  unsigned char *done;      /* 1 once a row is in the journal (or known done elsewhere) */
  int writer;               /* owns the journal and the outputs */
  int jfd;                  /* journal descriptor, -1 if none */
  size_t ndone, nresumed;
  volatile int abort;       /* internal stop: a journal write failed */
  int fail_code;
  gd_error fail;
  volatile sig_atomic_t halt;  /* the progress callback asked to stop (> 0) or failed (< 0) */
  int callback_rc;             /* its first non-zero return value */
  gd_warn_fn warn;             /* the caller's warning sink (gdi_sweep_open's err), nullable */
  void *warn_ctx;
  unsigned long long warned[64];  /* hashes of the distinct warnings passed on */
  int nwarned;
  gdi_sweep_sink sink;
  void *sink_user;
  struct timespec t0;
};

/* validate d, check and prepare OUTDIR (writer only: sweep.yaml, the journal, resume), and
   allocate the row slots; *out is NULL on failure. err's warning sink receives the warnings
   of every point (each distinct text once, serialised across threads) */
int gdi_sweep_open(const gd_sweep_def *d, const gd_sweep_opts *o, int writer,
                   gdi_sweep_ctx **out, gd_error *err);
const gd_sweep_def *gdi_sweep_ctx_def(const gdi_sweep_ctx *ctx);
size_t gdi_sweep_ctx_rows(const gdi_sweep_ctx *ctx);

/* an error record for work on ctx's rows: no code, the sweep's warning sink */
gd_error gdi_sweep_error(gdi_sweep_ctx *ctx);

/* a row's continuation record: done flag, has_final, final_q, final_v (GDI_SWEEP_ROW_REC) */
enum { GDI_SWEEP_ROW_REC = 2 + 2 * GD_NDOF };
void gdi_sweep_row_get(const gdi_sweep_ctx *ctx, size_t row, double *rec);
void gdi_sweep_row_set(gdi_sweep_ctx *ctx, size_t row, const double *rec);

void gdi_sweep_set_sink(gdi_sweep_ctx *ctx, gdi_sweep_sink sink, void *user);

/* store a finished row (caller serialises): slot, journal, progress; takes r's memory */
int gdi_sweep_store(gdi_sweep_ctx *ctx, gd_sweep_result *r, gd_error *err);

/* run this rank's share of the pending tasks on o->nthreads threads */
int gdi_sweep_execute(gdi_sweep_ctx *ctx, int rank, int nranks, gd_error *err);

/* write the tables when every row is done (writer), fill *sum (nullable) */
int gdi_sweep_finish(gdi_sweep_ctx *ctx, gd_sweep_summary *sum, gd_error *err);
void gdi_sweep_close(gdi_sweep_ctx *ctx);
/* no more rows are to be taken: a stop flag, the progress callback, or a failed store */
bool gdi_sweep_stopped(const gdi_sweep_ctx *ctx);

/* ---- one point (sweep_point.c) ---- */

/* row `row` of d before it is run: its identity (row, grid point, branch, parameter values),
   every result zero, the exponent NaN (sweep_point.c) */
void gdi_sweep_row_init(const gd_sweep_def *d, size_t row, gd_sweep_result *out);

/* gd_sweep_point with a second stop flag (nullable): the sweep's halt */
int gdi_sweep_point_run(const gd_sweep_def *d, size_t row, const double *start_q,
                        const double *start_v, const volatile sig_atomic_t *stop,
                        const volatile sig_atomic_t *halt, gd_sweep_result *out, gd_error *err);

/* ---- files (sweep_record.c, sweep_yaml.c) ---- */

/* one journal line of a result (%.17g for every double) and back; GD_EFORMAT if torn */
int gdi_sweep_record_format(const gd_sweep_result *r, char **line, size_t *len);
int gdi_sweep_record_parse(const gd_sweep_def *d, const char *line, size_t len,
                           gd_sweep_result *r);

/* OUTDIR/sweep.yaml of d, atomically */
int gdi_sweep_write_yaml(const gd_sweep_def *d, const char *outdir, gd_error *err);

/* a growable text buffer: bad is set (and the text dropped) when memory runs out */
typedef struct gdi_sbuf {
  char *s;
  size_t len, cap;
  int bad;
} gdi_sbuf;

void gdi_sb_printf(gdi_sbuf *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* b's text into OUTDIR/name atomically (GD_ENOMEM if b ran out of memory); frees the text */
int gdi_sb_write(gdi_sbuf *b, const char *outdir, const char *name, gd_error *err);

#endif
