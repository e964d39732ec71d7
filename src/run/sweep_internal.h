/* SPDX-License-Identifier: GPL-3.0-or-later */
/* sweep_internal.h: the sweep driver's internal interface, shared by sweep.c, sweep_mpi.c and the tests */
#ifndef GEARDYN_SRC_SWEEP_INTERNAL_H_
#define GEARDYN_SRC_SWEEP_INTERNAL_H_

#include <stdbool.h>
#include <stddef.h>

#include "gd_internal.h"
#include "geardyn/gd_sweep.h"

/* the state of one sweep run: definition, one result slot per row, the journal */
typedef struct gdi_sweep_ctx gdi_sweep_ctx;

/* where finished rows go instead of gdi_sweep_store (MPI workers send them to rank 0) */
typedef int (*gdi_sweep_sink)(gdi_sweep_ctx *ctx, gd_sweep_result *r, void *user);

/* validate d, check and prepare OUTDIR (writer only: sweep.yaml, the journal, resume), and
   allocate the row slots; *out is NULL on failure */
int gdi_sweep_open(const gd_sweep_def *d, const gd_sweep_opts *o, int writer,
                   gdi_sweep_ctx **out, gd_error *err);
const gd_sweep_def *gdi_sweep_ctx_def(const gdi_sweep_ctx *ctx);
size_t gdi_sweep_ctx_rows(const gdi_sweep_ctx *ctx);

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
bool gdi_sweep_stopped(const gdi_sweep_ctx *ctx);

/* one journal line of a result (%.17g for every double) and back; GD_EFORMAT if torn */
int gdi_sweep_record_format(const gd_sweep_result *r, char **line, size_t *len);
int gdi_sweep_record_parse(const gd_sweep_def *d, const char *line, size_t len,
                           gd_sweep_result *r);

#endif
