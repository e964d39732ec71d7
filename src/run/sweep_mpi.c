/* SPDX-License-Identifier: GPL-3.0-or-later */
/* sweep_mpi.c: the MPI sweep driver: tasks dealt round-robin over ranks, rank 0 journals and writes */
#ifdef GD_WITH_MPI

#include <mpi.h>
#include <stdlib.h>
#include <string.h>

#include "sweep_internal.h"


/* message tags: a journal record, and "this rank is done" (with its stop flag) */
enum { TAG_RECORD = 71, TAG_DONE = 72 };

/* a worker's pending non-blocking sends (their buffers live until MPI_Waitall) */
typedef struct send_queue {
  MPI_Request *req;
  char **buf;
  size_t n, cap;
  int fail;
} send_queue;

/* worker ranks: each finished row goes to rank 0 as its journal line (called serialised) */
static int worker_sink(gdi_sweep_ctx *ctx, gd_sweep_result *r, void *user) {
  (void)ctx;
  send_queue *q = user;
  char *line;
  size_t len;
  if (gdi_sweep_record_format(r, &line, &len) != GD_OK || len > (size_t)0x7fffffff) {
    q->fail = 1;
    return GD_ENOMEM;
  }
  if (q->n == q->cap) {
    size_t nc = q->cap ? 2 * q->cap : 64;
    MPI_Request *nr = realloc(q->req, nc * sizeof *nr);
    if (nr) q->req = nr;
    char **nb = nr ? realloc(q->buf, nc * sizeof *nb) : NULL;
    if (nb) q->buf = nb;
    if (!nr || !nb) {
      free(line);
      q->fail = 1;
      return GD_ENOMEM;
    }
    q->cap = nc;
  }
  MPI_Isend(line, (int)len, MPI_CHAR, 0, TAG_RECORD, MPI_COMM_WORLD, &q->req[q->n]);
  q->buf[q->n++] = line;
  return GD_OK;
}

/* rank 0: receive one pending message from a worker; returns 1 if it was a DONE */
static int receive_one(gdi_sweep_ctx *ctx, const MPI_Status *probe, int *stop_seen,
                       gd_error *err, int *rc) {
  if (probe->MPI_TAG == TAG_DONE) {
    int flag = 0;
    MPI_Recv(&flag, 1, MPI_INT, probe->MPI_SOURCE, TAG_DONE, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (flag) *stop_seen = 1;
    return 1;
  }
  int count = 0;
  MPI_Get_count(probe, MPI_CHAR, &count);
  char *line = malloc((size_t)count + 1);
  if (!line) {
    MPI_Recv(NULL, 0, MPI_CHAR, probe->MPI_SOURCE, TAG_RECORD, MPI_COMM_WORLD,
             MPI_STATUS_IGNORE);
    *rc = gdi_fail(err, GD_ENOMEM, "sweep: out of memory for a record");
    return 0;
  }
  MPI_Recv(line, count, MPI_CHAR, probe->MPI_SOURCE, TAG_RECORD, MPI_COMM_WORLD,
           MPI_STATUS_IGNORE);
  line[count] = '\0';
  gd_sweep_result r;
  size_t len = (size_t)count;
  if (len && line[len - 1] == '\n') len--;
  if (gdi_sweep_record_parse(gdi_sweep_ctx_def(ctx), line, len, &r) != GD_OK) {
    if (!*rc) *rc = gdi_fail(err, GD_EFORMAT, "sweep: a malformed record from rank %d",
                             probe->MPI_SOURCE);
  } else {
    int src = gdi_sweep_store(ctx, &r, err);
    if (src && !*rc) *rc = src;
  }
  free(line);
  return 0;
}

/* rank 0's sink: store its own row, then drain what the workers sent meanwhile */
typedef struct root_state {
  int done_ranks, stop_seen, rc;
  gd_error err;
} root_state;

static int root_sink(gdi_sweep_ctx *ctx, gd_sweep_result *r, void *user) {
  root_state *s = user;
  int rc = gdi_sweep_store(ctx, r, &s->err);
  for (;;) {
    int flag = 0;
    MPI_Status st;
    MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
    if (!flag) break;
    s->done_ranks += receive_one(ctx, &st, &s->stop_seen, &s->err, &s->rc);
  }
  return rc;
}

int gd_sweep_run_mpi(const gd_sweep_def *d, const gd_sweep_opts *o, gd_sweep_summary *sum,
                     gd_error *err) {
  int inited = 0;
  MPI_Initialized(&inited);
  if (!inited) GD_FAIL(err, GD_ESTATE, "sweep: MPI is not initialised (call MPI_Init_thread)");
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (size == 1) return gd_sweep_run(d, o, sum, err);

  /* rank 0 opens the sweep (checks, OUTDIR, sweep.yaml, journal) and sends every rank the
     definition as read back, so all ranks compute from the same bits */
  gd_sweep_def *def = malloc(sizeof *def);
  if (!def) GD_FAIL(err, GD_ENOMEM, "sweep: out of memory");
  gdi_sweep_ctx *ctx = NULL;
  int rc = GD_OK;
  if (rank == 0) {
    rc = gdi_sweep_open(d, o, 1, &ctx, err);
    if (!rc) *def = *gdi_sweep_ctx_def(ctx);
  }
  MPI_Bcast(&rc, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (rc) {
    if (rank != 0) gdi_fail(err, rc, "sweep: refused on rank 0");
    free(def);
    return rc;
  }
  MPI_Bcast(def, (int)sizeof *def, MPI_BYTE, 0, MPI_COMM_WORLD);
  if (rank != 0) rc = gdi_sweep_open(def, o, 0, &ctx, err);
  int any = rc;
  MPI_Allreduce(&rc, &any, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  if (any) {
    gdi_sweep_close(ctx);
    free(def);
    return rc ? rc : gdi_fail(err, any, "sweep: refused on another rank");
  }

  /* the rows already in the journal (and their continuation states) go to every rank */
  size_t rows = gdi_sweep_ctx_rows(ctx);
  double *rec = malloc((rows ? rows : 1) * GDI_SWEEP_ROW_REC * sizeof *rec);
  if (!rec) {
    gdi_sweep_close(ctx);
    free(def);
    GD_FAIL(err, GD_ENOMEM, "sweep: out of memory");
  }
  if (rank == 0)
    for (size_t i = 0; i < rows; i++) gdi_sweep_row_get(ctx, i, rec + i * GDI_SWEEP_ROW_REC);
  /* in chunks that fit an int count */
  size_t total = rows * GDI_SWEEP_ROW_REC, chunk = 1u << 26;
  for (size_t off = 0; off < total; off += chunk) {
    size_t n = total - off < chunk ? total - off : chunk;
    MPI_Bcast(rec + off, (int)n, MPI_DOUBLE, 0, MPI_COMM_WORLD);
  }
  if (rank != 0)
    for (size_t i = 0; i < rows; i++) gdi_sweep_row_set(ctx, i, rec + i * GDI_SWEEP_ROW_REC);
  free(rec);

  /* compute this rank's share; workers send rows as they finish, rank 0 stores them */
  send_queue q = {0};
  root_state rs = {0};
  if (rank == 0) gdi_sweep_set_sink(ctx, root_sink, &rs);
  else gdi_sweep_set_sink(ctx, worker_sink, &q);
  gd_error xerr = gdi_error_child(err);
  int xrc = gdi_sweep_execute(ctx, rank, size, &xerr);

  if (rank != 0) {
    /* done: the stop flag goes with the DONE message, after every record (ordered) */
    int flag = gdi_sweep_stopped(ctx) ? 1 : 0;
    MPI_Send(&flag, 1, MPI_INT, 0, TAG_DONE, MPI_COMM_WORLD);
    if (q.n) MPI_Waitall((int)q.n, q.req, MPI_STATUSES_IGNORE);
    for (size_t i = 0; i < q.n; i++) free(q.buf[i]);
    free(q.req);
    free(q.buf);
  } else {
    /* rank 0: everything the workers still send, until each has said DONE */
    while (rs.done_ranks < size - 1) {
      MPI_Status st;
      MPI_Probe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &st);
      rs.done_ranks += receive_one(ctx, &st, &rs.stop_seen, &rs.err, &rs.rc);
    }
  }

  /* rank 0 writes the tables when every row is in; all ranks return its verdict */
  int frc = GD_OK;
  gd_sweep_summary s0;
  memset(&s0, 0, sizeof s0);
  if (rank == 0) {
    if (xrc) {
      frc = xrc;
      if (err) *err = xerr;
    } else if (rs.rc) {
      frc = rs.rc;
      if (err) *err = rs.err;
    } else {
      frc = gdi_sweep_finish(ctx, &s0, err);
    }
    if (xrc || rs.rc) gdi_sweep_finish(ctx, &s0, NULL);
    /* a worker that was interrupted leaves rows missing: the sweep was interrupted */
    if (frc == GD_ESTATE && rs.stop_seen)
      frc = gdi_fail(err, GD_EINTERRUPT, "%s: sweep interrupted after %zu of %zu rows; "
                     "continue with --resume", o->outdir, s0.done, s0.rows);
  }
  double pack[5] = {(double)s0.rows, (double)s0.done, (double)s0.resumed, (double)s0.diverged,
                    s0.wall_s};
  MPI_Bcast(&frc, 1, MPI_INT, 0, MPI_COMM_WORLD);
  MPI_Bcast(pack, 5, MPI_DOUBLE, 0, MPI_COMM_WORLD);
  if (sum) {
    sum->rows = (size_t)pack[0];
    sum->done = (size_t)pack[1];
    sum->resumed = (size_t)pack[2];
    sum->diverged = (size_t)pack[3];
    sum->wall_s = pack[4];
  }
  if (rank != 0 && frc) gdi_fail(err, frc, "sweep: failed on rank 0");
  gdi_sweep_close(ctx);
  free(def);
  return frc;
}

#else
/* without MPI, sweep.c's gd_sweep_run_mpi returns GD_EUNSUP; ISO C wants a declaration here */
typedef int gdi_sweep_mpi_absent;
#endif
