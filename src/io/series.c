/* SPDX-License-Identifier: GPL-3.0-or-later */
/* series.c: output columns, the streaming HDF5 (compressed, on a writer thread) and CSV
   time-series writers, and the reader */
#define _XOPEN_SOURCE 700

#include <errno.h>
#include <hdf5.h>
#include <math.h>
#include <pthread.h>
#include <signal.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>
#include <unistd.h>
#include <zlib.h>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "fsutil.h"

/* column names, units and descriptions, in the order of gd_io.h */
static const char *const col_name[GD_COLUMNS] = {
    "t",     "y1",    "z1",    "x1",    "thy1",  "thz1",  "thx1",  "y2",
    "z2",    "x2",    "thy2",  "thz2",  "thx2",  "dy1",   "dz1",   "dx1",
    "dthy1", "dthz1", "dthx1", "dy2",   "dz2",   "dx2",   "dthy2", "dthz2",
    "dthx2", "T1",    "T2",    "k_m",   "p",     "h",     "mesh_force", "dte"};
static const char *const col_unit[GD_COLUMNS] = {
    "s",     "m",     "m",     "m",     "rad",   "rad",   "rad",   "m",
    "m",     "m",     "rad",   "rad",   "rad",   "m/s",   "m/s",   "m/s",
    "rad/s", "rad/s", "rad/s", "m/s",   "m/s",   "m/s",   "rad/s", "rad/s",
    "rad/s", "N*m",   "N*m",   "N/m",   "m",     "m",     "N",     "m"};
static const char *const dof_desc[GD_NDOF] = {
    "gear 1 horizontal displacement", "gear 1 vertical displacement",
    "gear 1 axial displacement",      "gear 1 tilt about y",
    "gear 1 tilt about z",            "gear 1 rotation less the initial rigid rolling",
    "gear 2 horizontal displacement", "gear 2 vertical displacement",
    "gear 2 axial displacement",      "gear 2 tilt about y",
    "gear 2 tilt about z",            "gear 2 rotation less the initial rigid rolling"};
static const char *const tail_desc[7] = {
    "drive torque on gear 1", "load torque on gear 2",
    "transverse mesh stiffness in effect", "mesh displacement p = V.q - e",
    "backlash function h(p)", "mesh force k h(p) (+ mesh damping)",
    "dynamic transmission error rb1 thx1 + rb2 thx2 (relative)"};

const char *gd_column_name(int i) { return i >= 0 && i < GD_COLUMNS ? col_name[i] : NULL; }
const char *gd_column_unit(int i) { return i >= 0 && i < GD_COLUMNS ? col_unit[i] : NULL; }

/* description of column i (HDF5 attribute) into buf */
static void col_description(int i, char *buf, size_t n) {
  if (i == 0)
    snprintf(buf, n, "time");
  else if (i <= GD_NDOF)
    snprintf(buf, n, "%s", dof_desc[i - 1]);
  else if (i <= 2 * GD_NDOF)
    snprintf(buf, n, "rate of: %s%s", dof_desc[i - 1 - GD_NDOF],
             (i - GD_NDOF == 6 || i - GD_NDOF == 12) ? " (absolute rate, rigid speed included)"
                                                    : "");
  else
    snprintf(buf, n, "%s", tail_desc[i - 1 - 2 * GD_NDOF]);
}

void gdi_state_row(const gd_state *s, double *row) {
  row[0] = s->t;
  for (int i = 0; i < GD_NDOF; i++) {
    row[1 + i] = s->q[i];
    row[1 + GD_NDOF + i] = s->v[i];
  }
  double *r = row + 1 + 2 * GD_NDOF;
  r[0] = s->T1;
  r[1] = s->T2;
  r[2] = s->k_m;
  r[3] = s->p;
  r[4] = s->h;
  r[5] = s->mesh_force;
  r[6] = s->dte;
}

/* ---- the HDF5 writer: a second thread compresses and writes whole chunks ----

   The calling (stepping) thread fills blocks of CHUNK_ROWS rows, one column after another,
   and hands every full block to a writer thread through a ring of NBLOCKS blocks: while the
   writer compresses and writes one block, the caller fills the next, and it waits only when
   every block is still queued. Nothing is allocated per row or per block.

   Every block is one chunk of every column's dataset, written whole by H5Dwrite_chunk: the
   writer does the shuffle and the deflate itself (the same byte transposition and zlib stream
   format as HDF5's own filters, which therefore read the chunk back; doc/theory.md, "Writing
   the time series"). A partial block (at a checkpoint, at the end, after a resume) is written
   as a whole chunk whose rows past the dataset's extent are zeros, HDF5's fill value; the
   rows that follow a checkpoint rewrite that chunk when the block fills.

   HDF5 (Debian's build is not thread-safe) is called by one thread at a time: between open
   and close only the writer thread calls it for this file, and the calling thread touches the
   file only before the writer starts and after it has been joined. Every HDF5 call of this
   file is moreover made holding h5_lock, so that two writers, or a writer and a reader, of
   different runs in one process never overlap in the library either. */

/* rows per chunk and per block: 64 KiB per column, 2 MiB per block */
enum { CHUNK_ROWS = 8192, NBLOCKS = 3 };
/* a block's columns lie COL_STRIDE doubles apart, a cache line more than a chunk: a row
   stored into the block touches one line per column, and columns exactly CHUNK_BYTES apart
   would put all those lines in the same cache set, which holds a few of them */
enum { COL_STRIDE = CHUNK_ROWS + 8 };
/* zlib's fastest level; the higher ones gain little on these columns (doc/theory.md,
   "Writing the time series") */
enum { DEFLATE_LEVEL = 1 };
enum { CHUNK_BYTES = CHUNK_ROWS * (int)sizeof(double) };

static pthread_mutex_t h5_lock = PTHREAD_MUTEX_INITIALIZER;

typedef struct block {
  double *col;   /* GD_COLUMNS columns of CHUNK_ROWS, COL_STRIDE apart */
  size_t start;  /* its first row, a multiple of CHUNK_ROWS */
  size_t n;      /* rows it holds */
} block;

struct gdi_writer {
  int fmt;
  char path[GD_PATH_MAX + 32];
  FILE *f;                   /* CSV */
  char *iobuf;               /* CSV stdio buffer */
  size_t rows_file;          /* CSV: rows written */
  /* HDF5: the file, the datasets, the blocks; posted - done blocks are queued, the caller
     fills blk[posted % NBLOCKS] (cur) */
  hid_t file;
  hid_t dset[GD_COLUMNS];
  int compress;              /* shuffle + deflate */
  double *mem;               /* the blocks' columns, one allocation */
  block blk[NBLOCKS];
  block *cur;
  size_t rows;               /* rows given (the caller's) */
  /* the writer thread; the fields from posted to fail_msg are shared, under mu */
  pthread_t thread;
  bool thread_on;
  pthread_mutex_t mu;
  pthread_cond_t wake;       /* to the writer: a block posted, or a request */
  pthread_cond_t done_cv;    /* to the caller: a block written, or a request served */
  unsigned long long posted, done;
  int request;               /* REQ_NONE, REQ_SYNC (write cur too and flush), REQ_STOP */
  int failed;                /* the writer's first error, in fail_msg; later blocks dropped */
  char fail_msg[GD_PATH_MAX + 32 + sizeof(((gd_error *)0)->msg) + 4];
  bool exited;               /* the writer thread has served REQ_STOP */
  /* the writer's own scratch: one column's shuffled bytes, its deflate stream */
  unsigned char *shuf, *zout;
  size_t zcap;
  z_stream z;
  bool z_on;
  int wb_fd;                 /* the file's write-behind descriptor (-1: none) */
};

enum { REQ_NONE, REQ_SYNC, REQ_STOP };

/* ---- HDF5 helpers; every call is checked, and the library's own error printing is off ---- */

/* HDF5 1.10 crashes in its atexit clean-up when a file could not be closed (a full disk
   leaves dirty metadata it cannot write): ask it not to install that hook. It must come
   before the library initialises; afterwards the call is refused, harmlessly. Our files are
   always closed explicitly. */
static void h5_setup(void) { (void)H5dont_atexit(); }

/* dataset access without a chunk cache: whole chunks are written at once, so the cache only
   delays (and hides) write errors until the file is closed */
static hid_t h5_dapl(void) {
  hid_t dapl = H5Pcreate(H5P_DATASET_ACCESS);
  if (dapl >= 0 && H5Pset_chunk_cache(dapl, 0, 0, 1.0) < 0) {
    H5Pclose(dapl);
    return -1;
  }
  return dapl;
}

static int h5_put_string_attr(hid_t obj, const char *name, const char *value) {
  int ok = 0;
  H5E_BEGIN_TRY {
    hid_t type = H5Tcopy(H5T_C_S1);
    hid_t space = H5Screate(H5S_SCALAR);
    hid_t attr = -1;
    if (type >= 0 && space >= 0 && H5Tset_size(type, strlen(value) + 1) >= 0 &&
        H5Tset_strpad(type, H5T_STR_NULLTERM) >= 0) {
      attr = H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
      if (attr >= 0 && H5Awrite(attr, type, value) >= 0) ok = 1;
    }
    if (attr >= 0 && H5Aclose(attr) < 0) ok = 0;
    if (space >= 0) H5Sclose(space);
    if (type >= 0) H5Tclose(type);
  } H5E_END_TRY;
  return ok;
}

/* byte b of a double as the file stores it (IEEE little-endian) */
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
#define FILE_BYTE(b) (7 - (b))
#else
#define FILE_BYTE(b) (b)
#endif

/* how a byte plane is deflated, from 1024 of its bytes: a plane of a few values (exponents,
   the top of slowly varying mantissas) by run lengths (Z_RLE); one of few distinct
   differences to the next byte (a counter, a slowly turning angle) by zlib's matches
   (Z_DEFAULT_STRATEGY); any other (the low bytes of most mantissas: random, about 250 of 256
   values and differences) is stored as it is (level 0), a copy instead of zlib's search. It
   reads the chunk only, so a chunk's bytes do not depend on the chunks before it (a resumed
   run writes the same ones). The counts only grow, so the scan stops once both are past
   their bounds (a random plane: after a hundred bytes or so). Returns the level, *strategy
   the strategy */
enum { PLANE_FEW_VALUES = 8, PLANE_FEW_DIFFS = 64 };
static int plane_method(const unsigned char *p, int *strategy) {
  uint64_t seen_v[4] = {0}, seen_d[4] = {0};
  int nv = 0, nd = 0;
  for (size_t i = 0; i + 1 < CHUNK_ROWS; i += CHUNK_ROWS / 1024) {
    unsigned char v = p[i], d = (unsigned char)(p[i + 1] - p[i]);
    uint64_t bv = (uint64_t)1 << (v & 63), bd = (uint64_t)1 << (d & 63);
    nv += !(seen_v[v >> 6] & bv);
    nd += !(seen_d[d >> 6] & bd);
    seen_v[v >> 6] |= bv;
    seen_d[d >> 6] |= bd;
    if (nv > PLANE_FEW_VALUES && nd > PLANE_FEW_DIFFS) break;
  }
  *strategy = nv <= PLANE_FEW_VALUES ? Z_RLE : Z_DEFAULT_STRATEGY;
  return nv <= PLANE_FEW_VALUES || nd <= PLANE_FEW_DIFFS ? DEFLATE_LEVEL : 0;
}

void gdi_shuffle8(const double *col, size_t n, unsigned char *out) {
  const unsigned char *src = (const unsigned char *)col;
  size_t i = 0;
#if defined(__SSE2__) && !(defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__)
  /* 16 values (8 registers of two) at a time: four rounds of byte interleaving, register k
     with register k + 4, leave register b holding byte b of the 16 values in order */
  for (; i + 16 <= n; i += 16) {
    __m128i x[8], y[8];
    for (int k = 0; k < 8; k++) x[k] = _mm_loadu_si128((const __m128i *)(src + i * 8) + k);
    for (int round = 0; round < 4; round++) {
      for (int k = 0; k < 4; k++) {
        y[2 * k] = _mm_unpacklo_epi8(x[k], x[k + 4]);
        y[2 * k + 1] = _mm_unpackhi_epi8(x[k], x[k + 4]);
      }
      memcpy(x, y, sizeof x);
    }
    for (int b = 0; b < 8; b++) _mm_storeu_si128((__m128i *)(out + (size_t)b * n + i), x[b]);
  }
#endif
  const double *rest = col + i;
  for (size_t j = 0; j < n - i; j++) {
    uint64_t u;
    memcpy(&u, rest + j, sizeof u);
    for (int b = 0; b < 8; b++) out[(size_t)b * n + i + j] = (unsigned char)(u >> (8 * b));
  }
}

uint32_t gdi_adler32(uint32_t adler, const unsigned char *p, size_t n) {
  enum { BASE = 65521, BLOCK = 5536 }; /* BLOCK: a multiple of 32 below zlib's NMAX, 5552 */
  uint32_t a = adler & 0xffff, b = adler >> 16;
  while (n > 0) {
    size_t k = n < BLOCK ? n : BLOCK;
    n -= k;
#if defined(__SSE2__)
    /* 32 bytes x[0..31] at a time: a += sum x[i], b += 32 a + sum (32 - i) x[i]; the 32 a of
       each group summed as the bytes before it (prior), every lane below 2^32 */
    size_t groups = k / 32;
    if (groups > 0) {
      const __m128i zero = _mm_setzero_si128();
      const __m128i w0 = _mm_setr_epi16(32, 31, 30, 29, 28, 27, 26, 25);
      const __m128i w1 = _mm_setr_epi16(24, 23, 22, 21, 20, 19, 18, 17);
      const __m128i w2 = _mm_setr_epi16(16, 15, 14, 13, 12, 11, 10, 9);
      const __m128i w3 = _mm_setr_epi16(8, 7, 6, 5, 4, 3, 2, 1);
      __m128i sum = zero, prior = zero, weighted = zero;
      for (size_t g = 0; g < groups; g++, p += 32) {
        __m128i x0 = _mm_loadu_si128((const __m128i *)p);
        __m128i x1 = _mm_loadu_si128((const __m128i *)(p + 16));
        prior = _mm_add_epi32(prior, sum);
        sum = _mm_add_epi32(sum, _mm_add_epi32(_mm_sad_epu8(x0, zero), _mm_sad_epu8(x1, zero)));
        weighted = _mm_add_epi32(weighted, _mm_madd_epi16(_mm_unpacklo_epi8(x0, zero), w0));
        weighted = _mm_add_epi32(weighted, _mm_madd_epi16(_mm_unpackhi_epi8(x0, zero), w1));
        weighted = _mm_add_epi32(weighted, _mm_madd_epi16(_mm_unpacklo_epi8(x1, zero), w2));
        weighted = _mm_add_epi32(weighted, _mm_madd_epi16(_mm_unpackhi_epi8(x1, zero), w3));
      }
      uint32_t ls[4], lp[4], lw[4];
      _mm_storeu_si128((__m128i *)ls, sum);
      _mm_storeu_si128((__m128i *)lp, prior);
      _mm_storeu_si128((__m128i *)lw, weighted);
      uint64_t s1 = (uint64_t)ls[0] + ls[2], s2 = (uint64_t)lp[0] + lp[2];
      uint64_t bw = (uint64_t)lw[0] + lw[1] + lw[2] + lw[3];
      uint64_t bb = b + 32 * (uint64_t)groups * a + 32 * s2 + bw;
      a = (uint32_t)((a + s1) % BASE);
      b = (uint32_t)(bb % BASE);
      k -= groups * 32;
    }
#endif
    for (size_t i = 0; i < k; i++) {
      a += *p++;
      b += a;
    }
    a %= BASE;
    b %= BASE;
  }
  return b << 16 | a;
}

/* the zlib stream's two-byte header (RFC 1950) as deflate writes it for a window of 2^13 and
   the stream's first level and strategy */
static void zlib_header(unsigned char *out, int level, int strategy) {
  unsigned h = (Z_DEFLATED + ((13 - 8) << 4)) << 8;
  unsigned flags = strategy >= Z_HUFFMAN_ONLY || level < 2 ? 0 : level < 6 ? 1 : level == 6 ? 2 : 3;
  h |= flags << 6;
  h += 31 - h % 31;
  out[0] = (unsigned char)(h >> 8);
  out[1] = (unsigned char)(h & 0xff);
}

/* one column's chunk in the file's form into *out, *len bytes: shuffled and deflated, or
   (no compression) its little-endian bytes. Nonzero on a zlib failure */
static int chunk_bytes(gdi_writer *w, const double *col, const void **out, size_t *len) {
  const unsigned char *src = (const unsigned char *)col;
  if (!w->compress) {
    if (FILE_BYTE(1) == 1) {
      *out = col;
      *len = CHUNK_BYTES;
      return 0;
    }
    for (size_t i = 0; i < CHUNK_ROWS; i++)
      for (int b = 0; b < 8; b++) w->shuf[i * 8 + (size_t)b] = src[i * 8 + (size_t)FILE_BYTE(b)];
    *out = w->shuf;
    *len = CHUNK_BYTES;
    return 0;
  }
  gdi_shuffle8(col, CHUNK_ROWS, w->shuf);
  /* one zlib stream, each plane's deflate blocks by its own method (plane_method): what
     inflate, and so HDF5's deflate filter, reads as any other. zlib writes the deflate data
     only (a raw stream), and the header and the Adler-32 trailer (RFC 1950) are added here:
     the same bytes as zlib's own wrapping, whose checksum runs byte by byte, this one 32
     bytes at a time (gdi_adler32). The deflate data gets the output room it has after the
     header, as in a wrapped stream */
  z_stream *z = &w->z;
  if (deflateReset(z) != Z_OK) return 1;
  int level = -1, strategy = -1;
  z->next_out = w->zout + 2;
  z->avail_out = (uInt)(w->zcap - 2);
  for (int b = 0; b < 8; b++) {
    unsigned char *plane = w->shuf + (size_t)b * CHUNK_ROWS;
    int st, lv = plane_method(plane, &st);
    if (b == 0) zlib_header(w->zout, lv, st);
    if ((lv != level || st != strategy) && deflateParams(z, lv, st) != Z_OK) return 1;
    level = lv;
    strategy = st;
    z->next_in = plane;
    z->avail_in = CHUNK_ROWS;
    int rc = deflate(z, b == 7 ? Z_FINISH : Z_NO_FLUSH);
    if (rc != (b == 7 ? Z_STREAM_END : Z_OK) || z->avail_in != 0) return 1;
  }
  size_t n = 2 + (size_t)z->total_out;
  uint32_t sum = gdi_adler32(1, w->shuf, CHUNK_BYTES);
  for (int i = 0; i < 4; i++) w->zout[n + (size_t)i] = (unsigned char)(sum >> (24 - 8 * i));
  *out = w->zout;
  *len = n + 4;
  return 0;
}

/* the writer's first failure: kept for the caller, later blocks are dropped */
static void writer_failed(gdi_writer *w, const char *what) {
  pthread_mutex_lock(&w->mu);
  if (!w->failed) {
    w->failed = 1;
    snprintf(w->fail_msg, sizeof w->fail_msg, "%s: %s", w->path, what);
  }
  pthread_mutex_unlock(&w->mu);
}

/* write block b as one chunk of every dataset, the extent grown to its last row (rows past
   b->n are zeroed: the fill value of a partial chunk). Writer thread only, or the caller
   while no writer runs */
static void write_block(gdi_writer *w, block *b) {
  if (b->n == 0) return;
  for (size_t c = 0; c < GD_COLUMNS; c++)
    memset(b->col + c * COL_STRIDE + b->n, 0, (CHUNK_ROWS - b->n) * sizeof(double));
  hsize_t start = b->start, total = b->start + b->n;
  for (size_t c = 0; c < GD_COLUMNS; c++) {
    const void *bytes;
    size_t len;
    if (chunk_bytes(w, b->col + c * COL_STRIDE, &bytes, &len)) {
      writer_failed(w, "deflate failed (out of memory?)");
      return;
    }
    herr_t st;
    pthread_mutex_lock(&h5_lock);
    H5E_BEGIN_TRY {
      st = H5Dset_extent(w->dset[c], &total);
      if (st >= 0) st = H5Dwrite_chunk(w->dset[c], H5P_DEFAULT, 0, &start, len, bytes);
      /* the failure's error stack: its messages are the library's allocations */
      if (st < 0) H5Eclear2(H5E_DEFAULT);
    } H5E_END_TRY;
    pthread_mutex_unlock(&h5_lock);
    if (st < 0) {
      writer_failed(w, "HDF5 write failed (disk full or file size limit?)");
      return;
    }
  }
}

/* the HDF5 file's buffers to the kernel and the disk (the sync of a checkpoint) */
static void flush_file(gdi_writer *w) {
  herr_t st;
  pthread_mutex_lock(&h5_lock);
  H5E_BEGIN_TRY {
    st = H5Fflush(w->file, H5F_SCOPE_GLOBAL);
    if (st < 0) H5Eclear2(H5E_DEFAULT);
  } H5E_END_TRY;
  pthread_mutex_unlock(&h5_lock);
  if (st < 0) {
    writer_failed(w, "HDF5 flush failed");
    return;
  }
  gd_error e = {0};
  if (gdi_fs_sync_path(w->path, &e) != GD_OK) writer_failed(w, e.msg);
}

/* the writer thread: the posted blocks in order; a request once they are all written */
static void *writer_main(void *arg) {
  gdi_writer *w = arg;
  pthread_mutex_lock(&w->mu);
  for (;;) {
    if (w->done < w->posted) {
      block *b = &w->blk[w->done % NBLOCKS];
      int skip = w->failed;
      pthread_mutex_unlock(&w->mu);
      if (!skip) {
        write_block(w, b);
        /* the block's bytes on their way to the disk now, not all at the close's fsync */
        gdi_fs_write_behind(w->wb_fd);
      }
      pthread_mutex_lock(&w->mu);
      w->done++;
      pthread_cond_signal(&w->done_cv);
      continue;
    }
    if (w->request != REQ_NONE) {
      /* the caller waits, so its block cur stays as it is while it is written */
      int req = w->request, skip = w->failed;
      pthread_mutex_unlock(&w->mu);
      if (!skip) write_block(w, w->cur);
      if (!skip && req == REQ_SYNC) flush_file(w);
      pthread_mutex_lock(&w->mu);
      w->request = REQ_NONE;
      w->exited = req == REQ_STOP;
      pthread_cond_signal(&w->done_cv);
      if (req == REQ_STOP) break;
      continue;
    }
    pthread_cond_wait(&w->wake, &w->mu);
  }
  pthread_mutex_unlock(&w->mu);
  return NULL;
}

/* start the writer thread, with every signal blocked in it (they stay the caller's) */
static int writer_start(gdi_writer *w, gd_error *err) {
  if (pthread_mutex_init(&w->mu, NULL) != 0) GD_FAIL(err, GD_ENOMEM, "%s: no mutex", w->path);
  if (pthread_cond_init(&w->wake, NULL) != 0) {
    pthread_mutex_destroy(&w->mu);
    GD_FAIL(err, GD_ENOMEM, "%s: no condition variable", w->path);
  }
  if (pthread_cond_init(&w->done_cv, NULL) != 0) {
    pthread_cond_destroy(&w->wake);
    pthread_mutex_destroy(&w->mu);
    GD_FAIL(err, GD_ENOMEM, "%s: no condition variable", w->path);
  }
  sigset_t all, old;
  sigfillset(&all);
  pthread_sigmask(SIG_SETMASK, &all, &old);
  int rc = pthread_create(&w->thread, NULL, writer_main, w);
  pthread_sigmask(SIG_SETMASK, &old, NULL);
  if (rc != 0) {
    pthread_cond_destroy(&w->done_cv);
    pthread_cond_destroy(&w->wake);
    pthread_mutex_destroy(&w->mu);
    GD_FAIL(err, GD_ENOMEM, "%s: cannot start the writer thread: %s", w->path, strerror(rc));
  }
  w->thread_on = true;
  return GD_OK;
}

/* ask the writer for req (REQ_SYNC or REQ_STOP) after the posted blocks and wait for it;
   the writer's error, if any, as a gd_status */
static int writer_request(gdi_writer *w, int req, gd_error *err) {
  pthread_mutex_lock(&w->mu);
  w->request = req;
  pthread_cond_signal(&w->wake);
  while (w->request != REQ_NONE) pthread_cond_wait(&w->done_cv, &w->mu);
  int failed = w->failed;
  pthread_mutex_unlock(&w->mu);
  if (failed) GD_FAIL(err, GD_EIO, "%s", w->fail_msg);
  return GD_OK;
}

/* join the writer thread: at once after a REQ_STOP, else (a discard) with what is queued
   dropped */
static void writer_join(gdi_writer *w) {
  if (!w->thread_on) return;
  pthread_mutex_lock(&w->mu);
  if (!w->exited) {
    w->failed = w->failed ? w->failed : 2;
    w->request = REQ_STOP;
    pthread_cond_signal(&w->wake);
  }
  pthread_mutex_unlock(&w->mu);
  pthread_join(w->thread, NULL);
  w->thread_on = false;
  pthread_cond_destroy(&w->done_cv);
  pthread_cond_destroy(&w->wake);
  pthread_mutex_destroy(&w->mu);
}

static void h5_close_all(gdi_writer *w) {
  pthread_mutex_lock(&h5_lock);
  H5E_BEGIN_TRY {
    for (int c = 0; c < GD_COLUMNS; c++)
      if (w->dset[c] >= 0) H5Dclose(w->dset[c]);
    if (w->file >= 0) H5Fclose(w->file);
  } H5E_END_TRY;
  pthread_mutex_unlock(&h5_lock);
  for (int c = 0; c < GD_COLUMNS; c++) w->dset[c] = -1;
  w->file = -1;
}

/* create the file, one chunked extendible dataset per column (shuffle + deflate unless
   uncompressed), and the attributes */
static int h5_create(gdi_writer *w, const char *case_yaml, gd_error *err) {
  int ok = 1;
  pthread_mutex_lock(&h5_lock);
  H5E_BEGIN_TRY {
    w->file = H5Fcreate(w->path, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    ok = w->file >= 0;
    ok = ok && h5_put_string_attr(w->file, "geardyn_version", gd_version_string());
    if (ok && case_yaml) ok = h5_put_string_attr(w->file, "case", case_yaml);
    hsize_t zero = 0, unlim = H5S_UNLIMITED, chunk = CHUNK_ROWS;
    hid_t space = ok ? H5Screate_simple(1, &zero, &unlim) : -1;
    hid_t dcpl = ok ? H5Pcreate(H5P_DATASET_CREATE) : -1;
    hid_t dapl = ok ? h5_dapl() : -1;
    ok = ok && space >= 0 && dcpl >= 0 && dapl >= 0 && H5Pset_chunk(dcpl, 1, &chunk) >= 0;
    /* no object time stamps, so that the same run gives the same bytes (a resumed one too:
       README, "Outputs of `simulate -o OUTDIR`") */
    ok = ok && H5Pset_obj_track_times(dcpl, 0) >= 0;
    /* the filters a reader applies; the writer forms the chunks itself (chunk_bytes) */
    if (ok && w->compress)
      ok = H5Pset_shuffle(dcpl) >= 0 && H5Pset_deflate(dcpl, DEFLATE_LEVEL) >= 0;
    for (int c = 0; ok && c < GD_COLUMNS; c++) {
      char desc[160];
      col_description(c, desc, sizeof desc);
      w->dset[c] = H5Dcreate2(w->file, col_name[c], H5T_IEEE_F64LE, space, H5P_DEFAULT, dcpl,
                              dapl);
      ok = w->dset[c] >= 0 && h5_put_string_attr(w->dset[c], "units", col_unit[c]) &&
           h5_put_string_attr(w->dset[c], "description", desc);
    }
    if (dapl >= 0) H5Pclose(dapl);
    if (dcpl >= 0) H5Pclose(dcpl);
    if (space >= 0) H5Sclose(space);
  } H5E_END_TRY;
  pthread_mutex_unlock(&h5_lock);
  if (!ok) GD_FAIL(err, GD_EIO, "%s: cannot create the HDF5 file", w->path);
  return GD_OK;
}

/* reopen an existing file, cut every dataset to rows and read the rows of the last partial
   chunk back into the first block (so that it is completed and written whole); the file's
   filters are kept, whatever w->compress says */
static int h5_reopen(gdi_writer *w, size_t rows, gd_error *err) {
  int ok = 1;
  block *b = w->cur;
  b->start = rows / CHUNK_ROWS * CHUNK_ROWS;
  b->n = rows - b->start;
  pthread_mutex_lock(&h5_lock);
  H5E_BEGIN_TRY {
    w->file = H5Fopen(w->path, H5F_ACC_RDWR, H5P_DEFAULT);
    ok = w->file >= 0;
    hsize_t n = rows, start = b->start, count = b->n;
    hid_t dapl = ok ? h5_dapl() : -1;
    hid_t mem = ok && count ? H5Screate_simple(1, &count, NULL) : -1;
    ok = ok && dapl >= 0 && (count == 0 || mem >= 0);
    for (int c = 0; ok && c < GD_COLUMNS; c++) {
      w->dset[c] = H5Dopen2(w->file, col_name[c], dapl);
      hid_t fs = -1, dcpl = -1;
      hsize_t cur = 0;
      ok = w->dset[c] >= 0 && (fs = H5Dget_space(w->dset[c])) >= 0 &&
           H5Sget_simple_extent_dims(fs, &cur, NULL) == 1 && cur >= n;
      if (ok && c == 0) {
        ok = (dcpl = H5Dget_create_plist(w->dset[c])) >= 0;
        int nf = ok ? H5Pget_nfilters(dcpl) : -1;
        ok = ok && nf >= 0;
        w->compress = nf > 0;
      }
      if (ok && count)
        ok = H5Sselect_hyperslab(fs, H5S_SELECT_SET, &start, NULL, &count, NULL) >= 0 &&
             H5Dread(w->dset[c], H5T_NATIVE_DOUBLE, mem, fs, H5P_DEFAULT,
                     b->col + (size_t)c * COL_STRIDE) >= 0;
      ok = ok && H5Dset_extent(w->dset[c], &n) >= 0;
      if (dcpl >= 0) H5Pclose(dcpl);
      if (fs >= 0) H5Sclose(fs);
    }
    if (mem >= 0) H5Sclose(mem);
    if (dapl >= 0) H5Pclose(dapl);
  } H5E_END_TRY;
  pthread_mutex_unlock(&h5_lock);
  if (!ok) GD_FAIL(err, GD_EIO, "%s: cannot reopen the HDF5 file at %zu rows", w->path, rows);
  w->rows = rows;
  return GD_OK;
}

/* the blocks, the scratch and the deflate stream of an HDF5 writer */
static int h5_alloc(gdi_writer *w, gd_error *err) {
  w->mem = malloc(sizeof(double) * GD_COLUMNS * COL_STRIDE * NBLOCKS);
  w->shuf = malloc(CHUNK_BYTES);
  w->zcap = compressBound(CHUNK_BYTES) + 8 * 64; /* and a stored block's header per plane */
  w->zout = malloc(w->zcap + 4); /* and the trailer past the wrapped stream's room */
  if (!w->mem || !w->shuf || !w->zout) GD_FAIL(err, GD_ENOMEM, "%s: out of memory", w->path);
  for (int i = 0; i < NBLOCKS; i++) w->blk[i].col = w->mem + (size_t)i * GD_COLUMNS * COL_STRIDE;
  w->cur = &w->blk[0];
  /* an 8 KiB window, one byte plane (matches reach back within the plane, as those to the
     plane before are rare), and a hash of 2^12 heads: less to clear at each chunk's reset.
     An inflate with the default window reads any smaller one */
  if (deflateInit2(&w->z, DEFLATE_LEVEL, Z_DEFLATED, -13, 5, Z_DEFAULT_STRATEGY) != Z_OK)
    GD_FAIL(err, GD_ENOMEM, "%s: out of memory (zlib)", w->path);
  w->z_on = true;
  return GD_OK;
}

/* ---- %.17g without the C library's printf ----

   The CSV rows hold every value as printf's "%.17g" does (17 significant digits, correctly
   rounded, ties to even, then %g's choice of fixed or exponent form and its trailing zeros
   dropped), the same bytes, but formatted here: x = m 2^e is scaled by 10^s exactly in
   128-bit integers (m 5^s, then the power of two as a shift with its remainder), which
   covers |x| from about 1e-16 to 1e17 (every column of a run); any other value (smaller,
   larger, subnormal, not finite) goes to snprintf. */
__extension__ typedef unsigned __int128 u128;

/* 10^k, k = 0..17 */
static const uint64_t POW10[18] = {1ULL, 10ULL, 100ULL, 1000ULL, 10000ULL, 100000ULL,
  1000000ULL, 10000000ULL, 100000000ULL, 1000000000ULL, 10000000000ULL, 100000000000ULL,
  1000000000000ULL, 10000000000000ULL, 100000000000000ULL, 1000000000000000ULL,
  10000000000000000ULL, 100000000000000000ULL};

/* 5^s, s = 0..32, as (high, low) 64-bit halves */
static const uint64_t POW5[33][2] = {
    {0x0000000000000000ULL, 0x0000000000000001ULL},
    {0x0000000000000000ULL, 0x0000000000000005ULL},
    {0x0000000000000000ULL, 0x0000000000000019ULL},
    {0x0000000000000000ULL, 0x000000000000007dULL},
    {0x0000000000000000ULL, 0x0000000000000271ULL},
    {0x0000000000000000ULL, 0x0000000000000c35ULL},
    {0x0000000000000000ULL, 0x0000000000003d09ULL},
    {0x0000000000000000ULL, 0x000000000001312dULL},
    {0x0000000000000000ULL, 0x000000000005f5e1ULL},
    {0x0000000000000000ULL, 0x00000000001dcd65ULL},
    {0x0000000000000000ULL, 0x00000000009502f9ULL},
    {0x0000000000000000ULL, 0x0000000002e90eddULL},
    {0x0000000000000000ULL, 0x000000000e8d4a51ULL},
    {0x0000000000000000ULL, 0x0000000048c27395ULL},
    {0x0000000000000000ULL, 0x000000016bcc41e9ULL},
    {0x0000000000000000ULL, 0x000000071afd498dULL},
    {0x0000000000000000ULL, 0x0000002386f26fc1ULL},
    {0x0000000000000000ULL, 0x000000b1a2bc2ec5ULL},
    {0x0000000000000000ULL, 0x000003782dace9d9ULL},
    {0x0000000000000000ULL, 0x00001158e460913dULL},
    {0x0000000000000000ULL, 0x000056bc75e2d631ULL},
    {0x0000000000000000ULL, 0x0001b1ae4d6e2ef5ULL},
    {0x0000000000000000ULL, 0x000878678326eac9ULL},
    {0x0000000000000000ULL, 0x002a5a058fc295edULL},
    {0x0000000000000000ULL, 0x00d3c21bcecceda1ULL},
    {0x0000000000000000ULL, 0x0422ca8b0a00a425ULL},
    {0x0000000000000000ULL, 0x14adf4b7320334b9ULL},
    {0x0000000000000000ULL, 0x6765c793fa10079dULL},
    {0x0000000000000002ULL, 0x04fce5e3e2502611ULL},
    {0x000000000000000aULL, 0x18f07d736b90be55ULL},
    {0x0000000000000032ULL, 0x7cb2734119d3b7a9ULL},
    {0x00000000000000fcULL, 0x6f7c40458122964dULL},
    {0x00000000000004eeULL, 0x2d6d415b85acef81ULL},
};

/* round(m 10^s 2^e) to an integer, ties to even, exactly (m < 2^53): false when it does
   not fit the 128-bit arithmetic (s outside [0, 32], or a result of 64 bits or more) */
static int scaled(uint64_t m, int e, int s, uint64_t *out) {
  if (s < 0 || s > 32) return 0;
  /* m 5^s < 2^53 5^32 < 2^128 */
  u128 n = (u128)m * POW5[s][1] + ((u128)(m * POW5[s][0]) << 64);
  int k = s + e;                      /* the power of two left */
  if (k >= 0) {
    if (k >= 64 || (n << k) >> k != n) return 0;
    n <<= k;
    if (n >> 64) return 0;
    *out = (uint64_t)n;
    return 1;
  }
  k = -k;
  if (k >= 127) return 0;
  u128 q = n >> k, rem = n - (q << k), half = (u128)1 << (k - 1);
  if (rem > half || (rem == half && (q & 1))) q++;
  if (q >> 64) return 0;
  *out = (uint64_t)q;
  return 1;
}

int gdi_format_g17(double x, char *buf) {
  uint64_t bits;
  memcpy(&bits, &x, sizeof bits);
  int neg = (int)(bits >> 63), be = (int)((bits >> 52) & 0x7ff);
  uint64_t m = bits & ((1ULL << 52) - 1);
  char *p = buf;
  if (be == 0x7ff) return snprintf(buf, 32, "%.17g", x);
  if (neg) *p++ = '-';
  if (be == 0 && m == 0) {
    *p++ = '0';
    *p = '\0';
    return (int)(p - buf);
  }
  int e;
  if (be == 0) {
    e = -1074; /* subnormal */
  } else {
    m |= 1ULL << 52;
    e = be - 1075;
  }
  /* X: the decimal exponent of x rounded to 17 digits, first estimated from the binary one
     (its top bit at 2^(e + 63 - clz)) and corrected until the digits D lie in [1e16, 1e17) */
  int top = e + 63 - __builtin_clzll(m);
  int X = (int)floor((double)top * 0.30102999566398119521);
  uint64_t D = 0;
  for (int tries = 0;; tries++) {
    if (tries == 3 || !scaled(m, e, 16 - X, &D)) return snprintf(buf, 32, "%.17g", x);
    if (D >= POW10[17]) X++;
    else if (D < POW10[16]) X--;
    else break;
  }
  /* the 17 digits: the first 9 and the last 8 each in 32-bit arithmetic */
  char dig[17];
  uint32_t hi9 = (uint32_t)(D / 100000000U), lo8 = (uint32_t)(D % 100000000U);
  for (int i = 16; i >= 9; i--) {
    dig[i] = (char)('0' + lo8 % 10);
    lo8 /= 10;
  }
  for (int i = 8; i >= 0; i--) {
    dig[i] = (char)('0' + hi9 % 10);
    hi9 /= 10;
  }
  int nd = 17; /* significant digits without the trailing zeros */
  while (nd > 1 && dig[nd - 1] == '0') nd--;
  if (X >= -4 && X < 17) {
    if (X >= 0) {
      for (int i = 0; i <= X; i++) *p++ = dig[i];
      if (nd > X + 1) {
        *p++ = '.';
        for (int i = X + 1; i < nd; i++) *p++ = dig[i];
      }
    } else {
      *p++ = '0';
      *p++ = '.';
      for (int i = 0; i < -X - 1; i++) *p++ = '0';
      for (int i = 0; i < nd; i++) *p++ = dig[i];
    }
  } else {
    *p++ = dig[0];
    if (nd > 1) {
      *p++ = '.';
      for (int i = 1; i < nd; i++) *p++ = dig[i];
    }
    *p++ = 'e';
    *p++ = X < 0 ? '-' : '+';
    int ax = X < 0 ? -X : X;
    if (ax >= 100) *p++ = (char)('0' + ax / 100);
    *p++ = (char)('0' + ax / 10 % 10);
    *p++ = (char)('0' + ax % 10);
  }
  *p = '\0';
  return (int)(p - buf);
}

/* ---- CSV ---- */

static int csv_header(gdi_writer *w, gd_error *err) {
  for (int c = 0; c < GD_COLUMNS; c++)
    if (fprintf(w->f, "%s%s[%s]", c ? "," : "", col_name[c], col_unit[c]) < 0)
      GD_FAIL(err, GD_EIO, "%s: write failed: %s", w->path, strerror(errno));
  if (fputc('\n', w->f) == EOF) GD_FAIL(err, GD_EIO, "%s: write failed: %s", w->path,
                                        strerror(errno));
  return GD_OK;
}

/* CSV stays on the calling thread: its rows are formatted into a large stdio buffer */
gdi_writer *gdi_writer_open(const char *path, int fmt, int compression, const char *case_yaml,
                            bool resume, size_t rows, long long bytes, gd_error *err) {
  gdi_writer *w = calloc(1, sizeof *w);
  if (!w) {
    gdi_fail(err, GD_ENOMEM, "%s: out of memory", path);
    return NULL;
  }
  w->fmt = fmt;
  w->file = -1;
  w->wb_fd = -1;
  for (int c = 0; c < GD_COLUMNS; c++) w->dset[c] = -1;
  snprintf(w->path, sizeof w->path, "%s", path);
  int rc = GD_OK;
  if (fmt == GD_FORMAT_HDF5) {
    h5_setup();
    w->compress = compression != GD_COMPRESSION_NONE;
    rc = h5_alloc(w, err);
    if (rc == GD_OK) rc = resume ? h5_reopen(w, rows, err) : h5_create(w, case_yaml, err);
    if (rc == GD_OK) w->wb_fd = gdi_fs_write_behind_open(path);
    if (rc == GD_OK) rc = writer_start(w, err);
  } else {
    /* CSV: a large stdio buffer; resume cuts the file at the checkpointed byte */
    if (resume) rc = gdi_fs_truncate(path, bytes, err);
    if (rc == GD_OK) {
      w->f = fopen(path, resume ? "ab" : "wb");
      if (!w->f) rc = gdi_fail(err, GD_EIO, "%s: %s", path, strerror(errno));
    }
    w->iobuf = malloc(1 << 20);
    if (rc == GD_OK && w->iobuf) setvbuf(w->f, w->iobuf, _IOFBF, 1 << 20);
    if (rc == GD_OK && !resume) rc = csv_header(w, err);
    w->rows_file = resume ? rows : 0;
  }
  if (rc != GD_OK) {
    gdi_writer_discard(w);
    return NULL;
  }
  return w;
}

/* a full block to the writer, and the next free one to fill (waiting while all are queued) */
static int h5_post(gdi_writer *w, gd_error *err) {
  size_t next_start = w->cur->start + CHUNK_ROWS;
  pthread_mutex_lock(&w->mu);
  w->posted++;
  pthread_cond_signal(&w->wake);
  while (w->posted - w->done >= NBLOCKS && !w->failed) pthread_cond_wait(&w->done_cv, &w->mu);
  int failed = w->failed;
  pthread_mutex_unlock(&w->mu);
  /* after a failure the writer drops queued blocks without writing them: the block to fill
     next may be one it has not reached yet, but nothing more is written */
  if (failed) GD_FAIL(err, GD_EIO, "%s", w->fail_msg);
  w->cur = &w->blk[w->posted % NBLOCKS];
  w->cur->start = next_start;
  w->cur->n = 0;
  return GD_OK;
}

int gdi_writer_row(gdi_writer *w, const double *row, gd_error *err) {
  if (w->fmt == GD_FORMAT_HDF5) {
    block *b = w->cur;
    /* full only when the writer has failed (h5_post) */
    if (b->n == CHUNK_ROWS) GD_FAIL(err, GD_EIO, "%s", w->fail_msg);
    for (size_t c = 0; c < GD_COLUMNS; c++) b->col[c * COL_STRIDE + b->n] = row[c];
    w->rows++;
    return ++b->n == CHUNK_ROWS ? h5_post(w, err) : GD_OK;
  }
  /* %.17g round-trips every double exactly (gdi_format_g17: at most 24 characters) */
  char line[GD_COLUMNS * 26 + 2];
  size_t len = 0;
  for (int c = 0; c < GD_COLUMNS; c++) {
    if (c) line[len++] = ',';
    int k = gdi_format_g17(row[c], line + len);
    if (k < 0) GD_FAIL(err, GD_EIO, "%s: formatting failed", w->path);
    len += (size_t)k;
  }
  line[len++] = '\n';
  if (fwrite(line, 1, len, w->f) != len)
    GD_FAIL(err, GD_EIO, "%s: write failed: %s", w->path, strerror(errno ? errno : EIO));
  w->rows_file++;
  return GD_OK;
}

int gdi_writer_sync(gdi_writer *w, size_t *rows, long long *bytes, gd_error *err) {
  int rc;
  if (w->fmt == GD_FORMAT_HDF5) {
    rc = writer_request(w, REQ_SYNC, err);
    if (bytes) *bytes = 0;
    if (rows) *rows = w->rows;
  } else {
    rc = gdi_fs_sync(w->f, w->path, err);
    if (bytes) *bytes = (long long)ftello(w->f);
    if (rows) *rows = w->rows_file;
  }
  return rc;
}

/* the HDF5 writer's memory (its thread joined, its file closed) */
static void h5_free(gdi_writer *w) {
  if (w->wb_fd >= 0) close(w->wb_fd);
  if (w->z_on) deflateEnd(&w->z);
  free(w->zout);
  free(w->shuf);
  free(w->mem);
}

int gdi_writer_close(gdi_writer *w, gd_error *err) {
  if (!w) return GD_OK;
  int rc = GD_OK;
  if (w->fmt == GD_FORMAT_HDF5) {
    rc = writer_request(w, REQ_STOP, err);
    writer_join(w);
    int ok = 1;
    pthread_mutex_lock(&h5_lock);
    H5E_BEGIN_TRY {
      for (int c = 0; c < GD_COLUMNS; c++)
        if (w->dset[c] >= 0 && H5Dclose(w->dset[c]) < 0) ok = 0;
      if (w->file >= 0 && H5Fclose(w->file) < 0) ok = 0;
      if (!ok) H5Eclear2(H5E_DEFAULT);
    } H5E_END_TRY;
    pthread_mutex_unlock(&h5_lock);
    for (int c = 0; c < GD_COLUMNS; c++) w->dset[c] = -1;
    w->file = -1;
    if (!ok && rc == GD_OK) rc = gdi_fail(err, GD_EIO, "%s: HDF5 close failed", w->path);
    if (rc == GD_OK) rc = gdi_fs_sync_path(w->path, err);
    h5_free(w);
  } else if (w->f) {
    rc = gdi_fs_close(w->f, w->path, err);
    w->f = NULL;
  }
  free(w->iobuf);
  free(w);
  return rc;
}

void gdi_writer_discard(gdi_writer *w) {
  if (!w) return;
  if (w->fmt == GD_FORMAT_HDF5) {
    writer_join(w);
    h5_close_all(w);
    h5_free(w);
  }
  if (w->f) fclose(w->f);
  free(w->iobuf);
  free(w);
}

/* ---- reading back ---- */

void gd_series_free(gd_series *s) {
  if (!s) return;
  for (int c = 0; c < GD_COLUMNS; c++) {
    free(s->col[c]);
    s->col[c] = NULL;
  }
  s->n = 0;
}

/* the mask of the columns wanted; GD_EINVAL naming an index out of range or repeated */
static int want_mask(const int *cols, size_t ncols, bool *want, gd_error *err) {
  for (int c = 0; c < GD_COLUMNS; c++) want[c] = false;
  if (ncols > 0 && !cols) GD_FAIL(err, GD_EINVAL, "gd_series_read_columns: cols is NULL");
  for (size_t k = 0; k < ncols; k++) {
    int c = cols[k];
    if (c < 0 || c >= GD_COLUMNS)
      GD_FAIL(err, GD_EINVAL, "gd_series_read_columns: cols[%zu] = %d: not a column index "
              "(0 to %d)", k, c, GD_COLUMNS - 1);
    if (want[c])
      GD_FAIL(err, GD_EINVAL, "gd_series_read_columns: cols[%zu] = %d (%s): column listed "
              "twice", k, c, col_name[c]);
    want[c] = true;
  }
  return GD_OK;
}

/* every dataset is opened and its length checked (a file missing one, or of unequal
   lengths, is refused whatever is asked for); only the wanted ones are read, each in full
   (one dataset per column, so nothing else is touched) */
static int read_h5(const char *path, const bool *want, gd_series *out, gd_error *err) {
  int ok = 1;
  size_t n = 0;
  h5_setup();
  pthread_mutex_lock(&h5_lock);
  H5E_BEGIN_TRY {
    hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    ok = f >= 0;
    for (int c = 0; ok && c < GD_COLUMNS; c++) {
      hid_t d = H5Dopen2(f, col_name[c], H5P_DEFAULT);
      hid_t fs = d >= 0 ? H5Dget_space(d) : -1;
      hsize_t dim = 0;
      ok = fs >= 0 && H5Sget_simple_extent_ndims(fs) == 1 &&
           H5Sget_simple_extent_dims(fs, &dim, NULL) == 1 && (c == 0 || dim == n);
      if (ok) n = (size_t)dim;
      if (ok && want[c]) {
        out->col[c] = malloc(sizeof(double) * (n ? n : 1));
        ok = out->col[c] != NULL &&
             (n == 0 || H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT,
                                out->col[c]) >= 0);
      }
      if (fs >= 0) H5Sclose(fs);
      if (d >= 0) H5Dclose(d);
    }
    if (f >= 0) H5Fclose(f);
  } H5E_END_TRY;
  pthread_mutex_unlock(&h5_lock);
  if (!ok) {
    gd_series_free(out);
    GD_FAIL(err, GD_EFORMAT, "%s: not a readable geardyn HDF5 time series", path);
  }
  out->n = n;
  return GD_OK;
}

/* the header of a time-series CSV must be exactly ours: its first line read into *line */
static int csv_header_check(FILE *f, const char *path, char **line, size_t *cap,
                            gd_error *err) {
  char header[GD_COLUMNS * 24];
  size_t hl = 0;
  for (int c = 0; c < GD_COLUMNS; c++)
    hl += (size_t)snprintf(header + hl, sizeof header - hl, "%s%s[%s]", c ? "," : "",
                           col_name[c], col_unit[c]);
  ssize_t len = getline(line, cap, f);
  if (len != (ssize_t)hl + 1 || strncmp(*line, header, hl) != 0 || (*line)[hl] != '\n')
    return ferror(f) ? gdi_fail(err, GD_EIO, "%s: read failed", path)
                     : gdi_fail(err, GD_EFORMAT, "%s:1: header is not the geardyn column header",
                                path);
  return GD_OK;
}

/* one row: GD_COLUMNS numbers parsed with strtod, separated by commas, ended by a newline
   (a last row without one is a truncated row); the wanted ones (dst[c] not NULL) stored at
   dst[c][r]. False if the row is malformed. */
static bool csv_parse_row(const char *line, double *const *dst, size_t r) {
  const char *p = line;
  for (int c = 0; c < GD_COLUMNS; c++) {
    char *q;
    errno = 0;
    double v = strtod(p, &q);
    char want_ch = c + 1 < GD_COLUMNS ? ',' : '\n';
    if (q == p || *q != want_ch || (errno == ERANGE && v != 0 && (v > 1 || v < -1)))
      return false;
    if (dst[c]) dst[c][r] = v;
    p = q + 1;
  }
  return true;
}

/* streamed, so that the text is never held whole (a 100 s run writes 1.5 GB of it): one
   pass counts the rows, the second parses every number of every row (a malformed one is
   refused whether wanted or not) and stores the wanted ones */
static int read_csv(const char *path, const bool *want, gd_series *out, gd_error *err) {
  FILE *f = fopen(path, "rb");
  if (!f) GD_FAIL(err, GD_EIO, "%s: %s", path, strerror(errno));
  char *line = NULL;
  size_t cap = 0;
  int rc = GD_OK;
  size_t r = 0;
  ssize_t len;
  if ((rc = csv_header_check(f, path, &line, &cap, err)) != GD_OK) goto out;
  /* count the rows (newlines after the header) */
  off_t data_at = ftello(f);
  size_t rows = 0;
  {
    char buf[1 << 16];
    size_t got;
    while ((got = fread(buf, 1, sizeof buf, f)) > 0)
      for (const char *q = buf; (q = memchr(q, '\n', (size_t)(buf + got - q))) != NULL; q++)
        rows++;
  }
  if (ferror(f) || data_at < 0 || fseeko(f, data_at, SEEK_SET) != 0) {
    rc = gdi_fail(err, GD_EIO, "%s: read failed", path);
    goto out;
  }
  double *dst[GD_COLUMNS];
  for (int c = 0; c < GD_COLUMNS; c++) {
    dst[c] = NULL;
    if (!want[c]) continue;
    dst[c] = out->col[c] = malloc(sizeof(double) * (rows ? rows : 1));
    if (!dst[c]) {
      rc = gdi_fail(err, GD_ENOMEM, "%s: out of memory", path);
      goto out;
    }
  }
  while ((len = getline(&line, &cap, f)) > 0) {
    if (r >= rows) goto bad; /* text after the last newline: a truncated row */
    if (!csv_parse_row(line, dst, r)) goto bad;
    r++;
  }
  if (ferror(f)) {
    rc = gdi_fail(err, GD_EIO, "%s: read failed", path);
    goto out;
  }
  out->n = r;
  goto out;
bad:
  rc = gdi_fail(err, GD_EFORMAT, "%s:%zu: malformed or truncated row (want %d numbers)", path,
                r + 2, GD_COLUMNS);
out:
  free(line);
  fclose(f);
  if (rc != GD_OK) gd_series_free(out);
  return rc;
}

/* the file of OUTDIR's series `which`: timeseries.h5, else timeseries.csv, or poincare.csv;
   *h5 says which format */
static int series_path(const char *outdir, const char *which, char *path, size_t sz, bool *h5,
                       gd_error *err) {
  int rc;
  *h5 = false;
  if (strcmp(which, "timeseries") == 0) {
    /* HDF5 first, then CSV */
    if ((rc = gdi_path_join(path, sz, outdir, "timeseries.h5", err))) return rc;
    if (gdi_fs_exists(path)) {
      *h5 = true;
      return GD_OK;
    }
    if ((rc = gdi_path_join(path, sz, outdir, "timeseries.csv", err))) return rc;
    /* neither file: say so (rather than "timeseries.csv: No such file"); GD_EIO as for any
       missing file */
    if (!gdi_fs_exists(path))
      GD_FAIL(err, GD_EIO, "%s: no timeseries.h5 or timeseries.csv: not a complete output "
              "directory of geardyn simulate", outdir);
    return GD_OK;
  }
  if (strcmp(which, "poincare") == 0) {
    if ((rc = gdi_path_join(path, sz, outdir, "poincare.csv", err))) return rc;
    if (!gdi_fs_exists(path))
      GD_FAIL(err, GD_EIO, "%s: no poincare.csv: not a complete output directory of geardyn "
              "simulate", outdir);
    return GD_OK;
  }
  GD_FAIL(err, GD_EINVAL, "gd_series_read: which = \"%s\": allowed \"timeseries\", \"poincare\"",
          which);
}

int gd_series_read_columns(const char *outdir, const char *which, const int *cols,
                           size_t ncols, gd_series *out, gd_error *err) {
  if (!outdir || !which || !out) GD_FAIL(err, GD_EINVAL, "gd_series_read: NULL argument");
  memset(out, 0, sizeof *out);
  bool want[GD_COLUMNS];
  int rc = want_mask(cols, ncols, want, err);
  if (rc) return rc;
  char path[GD_PATH_MAX + 64];
  bool h5;
  if ((rc = series_path(outdir, which, path, sizeof path, &h5, err))) return rc;
  return h5 ? read_h5(path, want, out, err) : read_csv(path, want, out, err);
}

/* ---- reading back in chunks ---- */

struct gdi_series_chunks {
  char path[GD_PATH_MAX + 64];
  bool want[GD_COLUMNS];
  size_t chunk;       /* rows per chunk */
  size_t row;         /* rows delivered so far */
  size_t n;           /* rows in the file (HDF5) */
  double *buf[GD_COLUMNS]; /* chunk rows of each wanted column */
  hid_t file, dset[GD_COLUMNS]; /* HDF5 */
  FILE *f;            /* CSV */
  char *line;
  size_t cap;
};

void gdi_series_chunks_close(gdi_series_chunks *r) {
  if (!r) return;
  H5E_BEGIN_TRY {
    for (int c = 0; c < GD_COLUMNS; c++)
      if (r->dset[c] >= 0) H5Dclose(r->dset[c]);
    if (r->file >= 0) H5Fclose(r->file);
  } H5E_END_TRY;
  if (r->f) fclose(r->f);
  free(r->line);
  for (int c = 0; c < GD_COLUMNS; c++) free(r->buf[c]);
  free(r);
}

/* every dataset opened and its length checked, as read_h5 does; the wanted ones kept open */
static int chunks_open_h5(gdi_series_chunks *r, gd_error *err) {
  int ok = 1;
  h5_setup();
  H5E_BEGIN_TRY {
    r->file = H5Fopen(r->path, H5F_ACC_RDONLY, H5P_DEFAULT);
    ok = r->file >= 0;
    for (int c = 0; ok && c < GD_COLUMNS; c++) {
      hid_t d = H5Dopen2(r->file, col_name[c], H5P_DEFAULT);
      hid_t fs = d >= 0 ? H5Dget_space(d) : -1;
      hsize_t dim = 0;
      ok = fs >= 0 && H5Sget_simple_extent_ndims(fs) == 1 &&
           H5Sget_simple_extent_dims(fs, &dim, NULL) == 1 && (c == 0 || dim == r->n);
      if (ok) r->n = (size_t)dim;
      if (fs >= 0) H5Sclose(fs);
      if (ok && r->want[c])
        r->dset[c] = d;
      else if (d >= 0)
        H5Dclose(d);
    }
  } H5E_END_TRY;
  if (!ok) GD_FAIL(err, GD_EFORMAT, "%s: not a readable geardyn HDF5 time series", r->path);
  return GD_OK;
}

int gdi_series_chunks_open(const char *outdir, const char *which, const int *cols, size_t ncols,
                           size_t chunk_rows, gdi_series_chunks **out, gd_error *err) {
  if (!outdir || !which || !out || chunk_rows == 0)
    GD_FAIL(err, GD_EINVAL, "gdi_series_chunks_open: NULL argument or no rows per chunk");
  *out = NULL;
  gdi_series_chunks *r = calloc(1, sizeof *r);
  if (!r) GD_FAIL(err, GD_ENOMEM, "%s: out of memory for the series reader", outdir);
  r->file = -1;
  for (int c = 0; c < GD_COLUMNS; c++) r->dset[c] = -1;
  r->chunk = chunk_rows;
  bool h5 = false;
  int rc = want_mask(cols, ncols, r->want, err);
  if (!rc) rc = series_path(outdir, which, r->path, sizeof r->path, &h5, err);
  for (int c = 0; !rc && c < GD_COLUMNS; c++)
    if (r->want[c] && !(r->buf[c] = malloc(chunk_rows * sizeof(double))))
      rc = gdi_fail(err, GD_ENOMEM, "%s: out of memory for the series reader", r->path);
  if (!rc && h5) rc = chunks_open_h5(r, err);
  if (!rc && !h5) {
    r->f = fopen(r->path, "rb");
    if (!r->f) rc = gdi_fail(err, GD_EIO, "%s: %s", r->path, strerror(errno));
    if (!rc) rc = csv_header_check(r->f, r->path, &r->line, &r->cap, err);
  }
  if (rc) {
    gdi_series_chunks_close(r);
    return rc;
  }
  *out = r;
  return GD_OK;
}

/* the next rows of an HDF5 series: a hyperslab of each wanted dataset */
static int chunks_next_h5(gdi_series_chunks *r, size_t *got, gd_error *err) {
  size_t k = r->n - r->row < r->chunk ? r->n - r->row : r->chunk;
  int ok = 1;
  H5E_BEGIN_TRY {
    hsize_t off = r->row, cnt = k;
    hid_t ms = k ? H5Screate_simple(1, &cnt, NULL) : -1;
    ok = k == 0 || ms >= 0;
    for (int c = 0; ok && k && c < GD_COLUMNS; c++) {
      if (!r->want[c]) continue;
      hid_t fs = H5Dget_space(r->dset[c]);
      ok = fs >= 0 && H5Sselect_hyperslab(fs, H5S_SELECT_SET, &off, NULL, &cnt, NULL) >= 0 &&
           H5Dread(r->dset[c], H5T_NATIVE_DOUBLE, ms, fs, H5P_DEFAULT, r->buf[c]) >= 0;
      if (fs >= 0) H5Sclose(fs);
    }
    if (ms >= 0) H5Sclose(ms);
  } H5E_END_TRY;
  if (!ok) GD_FAIL(err, GD_EFORMAT, "%s: not a readable geardyn HDF5 time series", r->path);
  *got = k;
  return GD_OK;
}

/* the next rows of a CSV series, line by line, each checked as read_csv checks it */
static int chunks_next_csv(gdi_series_chunks *r, size_t *got, gd_error *err) {
  size_t k = 0;
  ssize_t len;
  while (k < r->chunk && (len = getline(&r->line, &r->cap, r->f)) > 0) {
    if (!csv_parse_row(r->line, r->buf, k))
      GD_FAIL(err, GD_EFORMAT, "%s:%zu: malformed or truncated row (want %d numbers)", r->path,
              r->row + k + 2, GD_COLUMNS);
    k++;
  }
  if (ferror(r->f)) GD_FAIL(err, GD_EIO, "%s: read failed", r->path);
  *got = k;
  return GD_OK;
}

int gdi_series_chunks_next(gdi_series_chunks *r, gd_series *chunk, size_t *row0,
                           gd_error *err) {
  if (!r || !chunk) GD_FAIL(err, GD_EINVAL, "gdi_series_chunks_next: NULL argument");
  memset(chunk, 0, sizeof *chunk);
  size_t got = 0;
  int rc = r->f ? chunks_next_csv(r, &got, err) : chunks_next_h5(r, &got, err);
  if (rc) return rc;
  if (row0) *row0 = r->row;
  for (int c = 0; c < GD_COLUMNS; c++) chunk->col[c] = r->want[c] ? r->buf[c] : NULL;
  chunk->n = got;
  r->row += got;
  return GD_OK;
}

/* the next chunk from row `row` on: HDF5 sets the hyperslab's start; CSV reads on (from the
   header again for an earlier row), the rows passed over not parsed */
static int chunks_seek(gdi_series_chunks *r, size_t row, gd_error *err) {
  if (!r->f) {
    if (row > r->n)
      GD_FAIL(err, GD_EINVAL, "%s: row %zu is past the series' %zu rows", r->path, row, r->n);
    r->row = row;
    return GD_OK;
  }
  if (row < r->row) {
    if (fseeko(r->f, 0, SEEK_SET) != 0) GD_FAIL(err, GD_EIO, "%s: %s", r->path, strerror(errno));
    int rc = csv_header_check(r->f, r->path, &r->line, &r->cap, err);
    if (rc) return rc;
    r->row = 0;
  }
  while (r->row < row) {
    if (getline(&r->line, &r->cap, r->f) <= 0) {
      if (ferror(r->f)) GD_FAIL(err, GD_EIO, "%s: read failed", r->path);
      GD_FAIL(err, GD_EINVAL, "%s: row %zu is past the series' %zu rows", r->path, row, r->row);
    }
    r->row++;
  }
  return GD_OK;
}

/* the rows of the file: HDF5 its datasets' length; CSV the rows delivered or passed over and
   the lines after them, counted and read again from where they start */
static int chunks_rows(gdi_series_chunks *r, size_t *n, gd_error *err) {
  if (!r->f) {
    *n = r->n;
    return GD_OK;
  }
  off_t at = ftello(r->f);
  if (at < 0) GD_FAIL(err, GD_EIO, "%s: %s", r->path, strerror(errno));
  size_t more = 0;
  while (getline(&r->line, &r->cap, r->f) > 0) more++;
  if (ferror(r->f)) GD_FAIL(err, GD_EIO, "%s: read failed", r->path);
  clearerr(r->f);
  if (fseeko(r->f, at, SEEK_SET) != 0) GD_FAIL(err, GD_EIO, "%s: %s", r->path, strerror(errno));
  *n = r->row + more;
  return GD_OK;
}

/* the public reader: the internal one behind a type of the public header */
struct gd_series_chunks {
  gdi_series_chunks *in;
};

int gd_series_chunks_open(const char *outdir, const char *which, const int *cols, size_t ncols,
                          size_t chunk_rows, gd_series_chunks **out, gd_error *err) {
  if (!out) GD_FAIL(err, GD_EINVAL, "gd_series_chunks_open: NULL argument");
  *out = NULL;
  gd_series_chunks *r = calloc(1, sizeof *r);
  if (!r) GD_FAIL(err, GD_ENOMEM, "out of memory for the series reader");
  int rc = gdi_series_chunks_open(outdir, which, cols, ncols, chunk_rows, &r->in, err);
  if (rc) {
    free(r);
    return rc;
  }
  *out = r;
  return GD_OK;
}

int gd_series_chunks_next(gd_series_chunks *r, gd_series *chunk, size_t *row0, gd_error *err) {
  if (!r) GD_FAIL(err, GD_EINVAL, "gd_series_chunks_next: NULL argument");
  return gdi_series_chunks_next(r->in, chunk, row0, err);
}

int gd_series_chunks_seek(gd_series_chunks *r, size_t row, gd_error *err) {
  if (!r) GD_FAIL(err, GD_EINVAL, "gd_series_chunks_seek: NULL argument");
  return chunks_seek(r->in, row, err);
}

int gd_series_chunks_rows(gd_series_chunks *r, size_t *n, gd_error *err) {
  if (!r || !n) GD_FAIL(err, GD_EINVAL, "gd_series_chunks_rows: NULL argument");
  return chunks_rows(r->in, n, err);
}

void gd_series_chunks_close(gd_series_chunks *r) {
  if (!r) return;
  gdi_series_chunks_close(r->in);
  free(r);
}

int gd_series_read(const char *outdir, const char *which, gd_series *out, gd_error *err) {
  int all[GD_COLUMNS];
  for (int c = 0; c < GD_COLUMNS; c++) all[c] = c;
  return gd_series_read_columns(outdir, which, all, GD_COLUMNS, out, err);
}

int gd_outdir_case(const char *outdir, gd_case *c, gd_error *err) {
  if (!outdir || !c) GD_FAIL(err, GD_EINVAL, "gd_outdir_case: NULL argument");
  char path[GD_PATH_MAX + 64];
  int rc = gdi_path_join(path, sizeof path, outdir, "case.yaml", err);
  if (rc) return rc;
  gd_case_default(c);
  return gd_case_load(c, path, err);
}
