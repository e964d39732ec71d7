/* SPDX-License-Identifier: GPL-3.0-or-later */
/* test_series.c: column table, HDF5 (compressed or not) and CSV writers read back bit-exactly,
   resume cuts, the HDF5 filters, write errors of the writer thread, bad files */
#define _XOPEN_SOURCE 700

#include <hdf5/serial/hdf5.h>
#include <math.h>
#include <signal.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <unistd.h>
#include <zlib.h>

#include "fsutil.h"
#include "gd_test.h"
#include "gd_test_tmpdir.h"

/* awkward but finite doubles: random bit patterns (all exponents, subnormals, -0) */
static double value(size_t r, int c) {
  uint64_t x = (uint64_t)r * 0x9E3779B97F4A7C15ULL + (uint64_t)c * 0xBF58476D1CE4E5B9ULL + 1;
  x ^= x >> 31;
  x *= 0x94D049BB133111EBULL;
  x ^= x >> 29;
  double d;
  if ((x & 7) == 0) x &= ~(0x7FFULL << 52); /* subnormal or zero */
  if (((x >> 52) & 0x7FF) == 0x7FF) x &= ~(1ULL << 52); /* no Inf/NaN */
  memcpy(&d, &x, sizeof d);
  return d;
}

static void fill(size_t r, double *row, int salt) {
  for (int c = 0; c < GD_COLUMNS; c++) row[c] = value(r + 1000003u * (size_t)salt, c);
}

/* bitwise comparison of a series with the generator (salt changes from row cut on) */
static int matches(const gd_series *s, size_t n, size_t cut, int salt_after) {
  if (s->n != n) return 0;
  double row[GD_COLUMNS];
  for (size_t r = 0; r < n; r++) {
    fill(r, row, r < cut ? 0 : salt_after);
    for (int c = 0; c < GD_COLUMNS; c++)
      if (memcmp(&row[c], &s->col[c][r], sizeof(double)) != 0) return 0;
  }
  return 1;
}

/* the compression of the HDF5 writers the tests open (gd_output_compression) */
static int g_comp = GD_COMPRESSION_DEFLATE;

static void make_dir(char *buf, size_t n) {
  gd_test_make_tmpdir(buf, n, "series");
}

/* write n rows (syncing once in the middle), close, move into place, read back */
static void roundtrip(int fmt, size_t n) {
  char dir[256], tmp[300], fin[300];
  make_dir(dir, sizeof dir);
  const char *name = fmt == GD_FORMAT_HDF5 ? "timeseries.h5" : "timeseries.csv";
  snprintf(tmp, sizeof tmp, "%s/%s.tmp", dir, name);
  snprintf(fin, sizeof fin, "%s/%s", dir, name);
  gd_error err = {0};
  gdi_writer *w = gdi_writer_open(tmp, fmt, g_comp,
                                  "pair:\n  backlash: 0\n", false, 0, 0, &err);
  GD_CHECK(w != NULL);
  if (!w) return;
  double row[GD_COLUMNS];
  int ok = 1;
  size_t rows = 0;
  for (size_t r = 0; r < n; r++) {
    fill(r, row, 0);
    ok &= gdi_writer_row(w, row, &err) == GD_OK;
    if (r == n / 2) ok &= gdi_writer_sync(w, &rows, NULL, &err) == GD_OK;
  }
  GD_CHECK(ok);
  if (n) GD_CHECK_EQ_INT(rows, n / 2 + 1);
  GD_CHECK_STATUS(gdi_writer_close(w, &err), GD_OK);
  GD_CHECK_STATUS(gdi_fs_rename(tmp, fin, &err), GD_OK);
  gd_series s;
  GD_CHECK_STATUS(gd_series_read(dir, "timeseries", &s, &err), GD_OK);
  GD_CHECK(matches(&s, n, n, 0));
  gd_series_free(&s);

  if (fmt == GD_FORMAT_HDF5) {
    /* attributes: units of every column, the case text on the root */
    hid_t f = H5Fopen(fin, H5F_ACC_RDONLY, H5P_DEFAULT);
    GD_CHECK(f >= 0);
    int units_ok = 1;
    for (int c = 0; c < GD_COLUMNS && f >= 0; c++) {
      hid_t d = H5Dopen2(f, gd_column_name(c), H5P_DEFAULT);
      hid_t a = H5Aopen(d, "units", H5P_DEFAULT);
      hid_t t = H5Aget_type(a);
      char buf[64] = "";
      if (H5Tget_size(t) < sizeof buf) H5Aread(a, t, buf);
      units_ok &= strcmp(buf, gd_column_unit(c)) == 0 && H5Aexists(d, "description") > 0;
      H5Tclose(t);
      H5Aclose(a);
      H5Dclose(d);
    }
    GD_CHECK(units_ok);
    GD_CHECK(f >= 0 && H5Aexists(f, "case") > 0 && H5Aexists(f, "geardyn_version") > 0);
    if (f >= 0) H5Fclose(f);
  }
  gdi_fs_remove_tree(dir);
}

/* write n1 rows, checkpoint (sync) at cut, write more, drop the writer as a crash would;
   reopen with the checkpointed lengths and write different rows: the file is cut exactly */
static void resume_cut(int fmt, size_t cut) {
  char dir[256], tmp[300], fin[300];
  make_dir(dir, sizeof dir);
  const char *name = fmt == GD_FORMAT_HDF5 ? "timeseries.h5" : "timeseries.csv";
  snprintf(tmp, sizeof tmp, "%s/%s.tmp", dir, name);
  snprintf(fin, sizeof fin, "%s/%s", dir, name);
  gd_error err = {0};
  const size_t n = 20000;
  gdi_writer *w = gdi_writer_open(tmp, fmt, g_comp, NULL, false, 0, 0, &err);
  GD_CHECK(w != NULL);
  if (!w) return;
  double row[GD_COLUMNS];
  size_t rows = 0;
  long long bytes = 0;
  for (size_t r = 0; r < cut; r++) {
    fill(r, row, 0);
    gdi_writer_row(w, row, &err);
  }
  GD_CHECK_STATUS(gdi_writer_sync(w, &rows, &bytes, &err), GD_OK);
  for (size_t r = cut; r < cut + 10000; r++) { /* rows the crash loses */
    fill(r, row, 0);
    gdi_writer_row(w, row, &err);
  }
  gdi_writer_sync(w, NULL, NULL, &err);
  gdi_writer_discard(w);
  w = gdi_writer_open(tmp, fmt, g_comp, NULL, true, rows, bytes, &err);
  GD_CHECK(w != NULL);
  if (!w) return;
  for (size_t r = cut; r < n; r++) {
    fill(r, row, 7);
    gdi_writer_row(w, row, &err);
  }
  GD_CHECK_STATUS(gdi_writer_close(w, &err), GD_OK);
  GD_CHECK_STATUS(gdi_fs_rename(tmp, fin, &err), GD_OK);
  gd_series s;
  GD_CHECK_STATUS(gd_series_read(dir, "timeseries", &s, &err), GD_OK);
  GD_CHECK_EQ_INT(rows, cut);
  GD_CHECK(matches(&s, n, cut, 7));
  gd_series_free(&s);
  gdi_fs_remove_tree(dir);
}

/* damaged files give an error code, never a crash */
static void bad_files(void) {
  char dir[256], p[400];
  make_dir(dir, sizeof dir);
  gd_error err = {0};
  gd_series s;
  /* missing */
  GD_CHECK(gd_series_read(dir, "poincare", &s, &err) == GD_EIO);
  GD_CHECK(gd_series_read(dir, "nonsense", &s, &err) == GD_EINVAL);
  /* a CSV cut in the middle of a row */
  snprintf(p, sizeof p, "%s/poincare.csv.tmp", dir);
  gdi_writer *w = gdi_writer_open(p, GD_FORMAT_CSV, GD_COMPRESSION_NONE, NULL, false, 0, 0,
                                  &err);
  double row[GD_COLUMNS];
  for (size_t r = 0; r < 10; r++) {
    fill(r, row, 0);
    gdi_writer_row(w, row, &err);
  }
  long long bytes = 0;
  gdi_writer_sync(w, NULL, &bytes, &err);
  gdi_writer_close(w, &err);
  char fin[300];
  snprintf(fin, sizeof fin, "%s/poincare.csv", dir);
  gdi_fs_rename(p, fin, &err);
  GD_CHECK_STATUS(gd_series_read(dir, "poincare", &s, &err), GD_OK);
  GD_CHECK_EQ_INT(s.n, 10);
  gd_series_free(&s);
  gdi_fs_truncate(fin, bytes - 40, &err);
  GD_CHECK_STATUS(gd_series_read(dir, "poincare", &s, &err), GD_EFORMAT);
  GD_CHECK(strstr(err.msg, "poincare.csv:11") != NULL); /* names the row */
  /* a wrong header */
  FILE *f = fopen(fin, "w");
  fputs("t[s],y1[mm]\n1,2\n", f);
  fclose(f);
  GD_CHECK_STATUS(gd_series_read(dir, "poincare", &s, &err), GD_EFORMAT);
  /* garbage and a truncated HDF5 file */
  snprintf(p, sizeof p, "%s/timeseries.h5", dir);
  f = fopen(p, "w");
  fputs("this is not HDF5\n", f);
  fclose(f);
  GD_CHECK_STATUS(gd_series_read(dir, "timeseries", &s, &err), GD_EFORMAT);
  remove(p);
  char tmp[300];
  snprintf(tmp, sizeof tmp, "%s/timeseries.h5.tmp", dir);
  w = gdi_writer_open(tmp, GD_FORMAT_HDF5, g_comp, NULL, false, 0, 0, &err);
  for (size_t r = 0; r < 20000; r++) {
    fill(r, row, 0);
    gdi_writer_row(w, row, &err);
  }
  gdi_writer_close(w, &err);
  gdi_fs_rename(tmp, p, &err);
  GD_CHECK_STATUS(gd_series_read(dir, "timeseries", &s, &err), GD_OK);
  gd_series_free(&s);
  char *data = NULL;
  size_t len = 0;
  gdi_fs_read_all(p, &data, &len, &err);
  gdi_fs_truncate(p, (long long)len / 2, &err);
  GD_CHECK(gd_series_read(dir, "timeseries", &s, &err) != GD_OK);
  for (int c = 0; c < GD_COLUMNS; c++) GD_CHECK(s.col[c] == NULL); /* nothing leaked out */
  /* the same bytes with a damaged middle */
  FILE *g = fopen(p, "wb");
  for (size_t i = len / 3; i < len / 3 + 4096 && i < len; i++) data[i] = (char)0xA5;
  fwrite(data, 1, len, g);
  fclose(g);
  int rc = gd_series_read(dir, "timeseries", &s, &err);
  GD_CHECK(rc == GD_OK || rc == GD_EFORMAT); /* damaged data may still parse; no crash */
  gd_series_free(&s);
  free(data);
  gdi_fs_remove_tree(dir);
}

/* write n generator rows into dir/name with the writer of fmt (as gd_run does: a .tmp file
   moved into place) */
static int write_rows(const char *dir, const char *name, int fmt, size_t n) {
  char tmp[300], fin[300];
  snprintf(tmp, sizeof tmp, "%s/%s.tmp", dir, name);
  snprintf(fin, sizeof fin, "%s/%s", dir, name);
  gd_error err = {0};
  gdi_writer *w = gdi_writer_open(tmp, fmt, g_comp, NULL, false, 0, 0, &err);
  if (!w) return 0;
  double row[GD_COLUMNS];
  int ok = 1;
  for (size_t r = 0; r < n; r++) {
    fill(r, row, 0);
    ok &= gdi_writer_row(w, row, &err) == GD_OK;
  }
  ok &= gdi_writer_close(w, &err) == GD_OK;
  return ok && gdi_fs_rename(tmp, fin, &err) == GD_OK;
}

/* the chunked reader (gdi_series_chunks) gives the rows of the full read bit for bit, in
   chunks of `chunk` rows from row 0 on, the columns asked for only */
static void chunks_match(const char *dir, const char *which, const gd_series *full,
                         size_t chunk) {
  gd_error err = {0};
  const int cols[] = {28, 0, 25};
  gdi_series_chunks *rd = NULL;
  GD_CHECK_STATUS(gdi_series_chunks_open(dir, which, cols, 3, chunk, &rd, &err), GD_OK);
  if (!rd) return;
  size_t row = 0, calls = 0;
  int same = 1;
  for (;;) {
    gd_series ch;
    size_t r0 = 99;
    GD_CHECK_STATUS(gdi_series_chunks_next(rd, &ch, &r0, &err), GD_OK);
    if (ch.n == 0) break;
    calls++;
    same &= r0 == row && ch.n <= chunk && row + ch.n <= full->n && ch.col[1] == NULL;
    for (size_t k = 0; same && k < 3; k++)
      same &= memcmp(ch.col[cols[k]], full->col[cols[k]] + row, ch.n * sizeof(double)) == 0;
    row += ch.n;
  }
  GD_CHECK(same);
  GD_CHECK_EQ_INT(row, full->n);
  GD_CHECK_EQ_INT(calls, (full->n + chunk - 1) / chunk);
  gdi_series_chunks_close(rd);
}

/* the public reader (gd_series_chunks): the rows of the full read bit for bit from a row
   sought to (forward, back, at the end), and the row count, in either format */
static void public_chunks_match(const char *dir, const char *which, const gd_series *full) {
  gd_error err = {0};
  const int cols[] = {0, 24};
  gd_series_chunks *rd = NULL;
  GD_CHECK_STATUS(gd_series_chunks_open(dir, which, cols, 2, 777, &rd, &err), GD_OK);
  if (!rd) return;
  size_t n = 0;
  GD_CHECK_STATUS(gd_series_chunks_rows(rd, &n, &err), GD_OK);
  GD_CHECK_EQ_INT(n, full->n);
  const size_t starts[] = {full->n / 2 + 3, 5, full->n - 1, 0, full->n};
  for (size_t s = 0; s < sizeof starts / sizeof starts[0]; s++) {
    GD_CHECK_STATUS(gd_series_chunks_seek(rd, starts[s], &err), GD_OK);
    size_t row = starts[s];
    int same = 1;
    for (;;) {
      gd_series ch;
      size_t r0 = 0;
      GD_CHECK_STATUS(gd_series_chunks_next(rd, &ch, &r0, &err), GD_OK);
      if (ch.n == 0) break;
      same &= r0 == row && ch.col[1] == NULL && row + ch.n <= full->n &&
              memcmp(ch.col[0], full->col[0] + row, ch.n * sizeof(double)) == 0 &&
              memcmp(ch.col[24], full->col[24] + row, ch.n * sizeof(double)) == 0;
      row += ch.n;
      /* the count again in the middle of a pass: the pass goes on where it was */
      if (s == 0 && r0 == starts[0]) {
        GD_CHECK_STATUS(gd_series_chunks_rows(rd, &n, &err), GD_OK);
        GD_CHECK_EQ_INT(n, full->n);
      }
    }
    GD_CHECK(same);
    GD_CHECK_EQ_INT(row, full->n);
  }
  GD_CHECK_STATUS(gd_series_chunks_seek(rd, full->n + 1, &err), GD_EINVAL);
  GD_CHECK(strstr(err.msg, "past the series") != NULL);
  gd_series_chunks_close(rd);
  gd_series_chunks_close(NULL);
  GD_CHECK_STATUS(gd_series_chunks_open(dir, which, cols, 2, 0, &rd, &err), GD_EINVAL);
  GD_CHECK(rd == NULL);
}

/* a subset read of `which` equals the full read bit for bit in the columns asked for (in the
   order given, not sorted) and leaves every other column NULL */
static void subset_matches(const char *dir, const char *which, size_t n) {
  gd_error err = {0};
  gd_series full, sub;
  GD_CHECK_STATUS(gd_series_read(dir, which, &full, &err), GD_OK);
  GD_CHECK(matches(&full, n, n, 0));
  chunks_match(dir, which, &full, 1000);
  chunks_match(dir, which, &full, n + 1);
  if (n > 0) public_chunks_match(dir, which, &full);
  const int cols[] = {31, 0, 12, 25, 6, 13};
  const size_t ncols = sizeof cols / sizeof cols[0];
  GD_CHECK_STATUS(gd_series_read_columns(dir, which, cols, ncols, &sub, &err), GD_OK);
  GD_CHECK_EQ_INT(sub.n, full.n);
  int same = 1, nulls = 1;
  for (int c = 0; c < GD_COLUMNS; c++) {
    int asked = 0;
    for (size_t k = 0; k < ncols; k++) asked |= cols[k] == c;
    if (!asked) {
      nulls &= sub.col[c] == NULL;
      continue;
    }
    same &= sub.col[c] != NULL && full.col[c] != NULL &&
            (n == 0 || memcmp(sub.col[c], full.col[c], n * sizeof(double)) == 0);
  }
  GD_CHECK(same);
  GD_CHECK(nulls);
  gd_series_free(&sub);
  for (int c = 0; c < GD_COLUMNS; c++) GD_CHECK(sub.col[c] == NULL);
  GD_CHECK_EQ_INT(sub.n, 0);
  /* no column: the row count alone */
  GD_CHECK_STATUS(gd_series_read_columns(dir, which, NULL, 0, &sub, &err), GD_OK);
  GD_CHECK_EQ_INT(sub.n, n);
  nulls = 1;
  for (int c = 0; c < GD_COLUMNS; c++) nulls &= sub.col[c] == NULL;
  GD_CHECK(nulls);
  gd_series_free(&sub);
  /* a single column, the last one */
  const int last = GD_COLUMNS - 1;
  GD_CHECK_STATUS(gd_series_read_columns(dir, which, &last, 1, &sub, &err), GD_OK);
  GD_CHECK(sub.col[last] != NULL && sub.col[0] == NULL &&
           (n == 0 || memcmp(sub.col[last], full.col[last], n * sizeof(double)) == 0));
  gd_series_free(&sub);
  gd_series_free(&full);
}

/* bad column lists: refused with GD_EINVAL naming the index, nothing allocated */
static void subset_refused(const char *dir, const int *cols, size_t ncols, const char *named) {
  gd_error err = {0};
  gd_series s;
  GD_CHECK_STATUS(gd_series_read_columns(dir, "timeseries", cols, ncols, &s, &err), GD_EINVAL);
  GD_CHECK(strstr(err.msg, named) != NULL);
  int nulls = s.n == 0;
  for (int c = 0; c < GD_COLUMNS; c++) nulls &= s.col[c] == NULL;
  GD_CHECK(nulls);
}

/* the column-selective reader in both formats, on both series */
static void read_columns(void) {
  char dir[256], p[400];
  gd_error err = {0};
  gd_series s;
  /* HDF5: more than two chunks of rows; the Poincare samples (always CSV) beside it */
  make_dir(dir, sizeof dir);
  const size_t nh = 2 * 8192 + 77, np = 1234;
  GD_CHECK(write_rows(dir, "timeseries.h5", GD_FORMAT_HDF5, nh));
  GD_CHECK(write_rows(dir, "poincare.csv", GD_FORMAT_CSV, np));
  subset_matches(dir, "timeseries", nh);
  subset_matches(dir, "poincare", np);
  /* bad indices */
  const int out_hi[] = {3, GD_COLUMNS}, out_lo[] = {-1}, twice[] = {5, 7, 5};
  subset_refused(dir, out_hi, 2, "cols[1] = 32");
  subset_refused(dir, out_lo, 1, "cols[0] = -1");
  subset_refused(dir, twice, 3, "cols[2] = 5 (thz1): column listed twice");
  subset_refused(dir, NULL, 1, "cols is NULL");
  /* a file missing a dataset not asked for is refused all the same */
  snprintf(p, sizeof p, "%s/timeseries.h5", dir);
  hid_t f = H5Fopen(p, H5F_ACC_RDWR, H5P_DEFAULT);
  GD_CHECK(f >= 0 && H5Ldelete(f, "mesh_force", H5P_DEFAULT) >= 0);
  if (f >= 0) H5Fclose(f);
  const int t_only[] = {0};
  GD_CHECK_STATUS(gd_series_read_columns(dir, "timeseries", t_only, 1, &s, &err), GD_EFORMAT);
  GD_CHECK(s.col[0] == NULL);
  gdi_series_chunks *rd = NULL;
  GD_CHECK_STATUS(gdi_series_chunks_open(dir, "timeseries", t_only, 1, 100, &rd, &err),
                  GD_EFORMAT);
  GD_CHECK(rd == NULL);
  gdi_fs_remove_tree(dir);

  /* CSV: the text format, and an empty series */
  make_dir(dir, sizeof dir);
  const size_t nc = 2500;
  GD_CHECK(write_rows(dir, "timeseries.csv", GD_FORMAT_CSV, nc));
  subset_matches(dir, "timeseries", nc);
  /* a malformed number in a column not asked for is refused, naming its line */
  snprintf(p, sizeof p, "%s/timeseries.csv", dir);
  char *text = NULL;
  size_t len = 0;
  GD_CHECK_STATUS(gdi_fs_read_all(p, &text, &len, &err), GD_OK);
  char *line = text;
  for (int k = 0; k < 4 && line; k++) line = strchr(line, '\n') ? strchr(line, '\n') + 1 : NULL;
  char *comma = line;
  for (int k = 0; k < 20 && comma; k++) comma = strchr(comma, ',') ? strchr(comma, ',') + 1 : NULL;
  GD_CHECK(comma != NULL); /* the 21st number of data row 4, file line 5 */
  if (comma) {
    *comma = 'x';
    FILE *g = fopen(p, "wb");
    if (g) {
      fwrite(text, 1, len, g);
      fclose(g);
    }
    GD_CHECK_STATUS(gd_series_read_columns(dir, "timeseries", t_only, 1, &s, &err), GD_EFORMAT);
    GD_CHECK(strstr(err.msg, "timeseries.csv:5:") != NULL);
    GD_CHECK(s.col[0] == NULL);
    /* the chunked reader refuses the same row, in the chunk that holds it */
    gdi_series_chunks *rc = NULL;
    GD_CHECK_STATUS(gdi_series_chunks_open(dir, "timeseries", t_only, 1, 3, &rc, &err), GD_OK);
    gd_series ch;
    GD_CHECK_STATUS(gdi_series_chunks_next(rc, &ch, NULL, &err), GD_OK);
    GD_CHECK_EQ_INT(ch.n, 3);
    err.msg[0] = '\0';
    GD_CHECK_STATUS(gdi_series_chunks_next(rc, &ch, NULL, &err), GD_EFORMAT);
    GD_CHECK(strstr(err.msg, "timeseries.csv:5:") != NULL);
    gdi_series_chunks_close(rc);
  }
  free(text);
  gdi_fs_remove_tree(dir);
  make_dir(dir, sizeof dir);
  GD_CHECK(write_rows(dir, "timeseries.csv", GD_FORMAT_CSV, 0));
  subset_matches(dir, "timeseries", 0);
  gdi_fs_remove_tree(dir);
}

/* the datasets' creation properties: chunks of 8192 rows; shuffle then deflate by default
   (the filters every HDF5 reader has, h5py without a plugin), none without compression */
static void filters(int comp) {
  char dir[256], p[300];
  make_dir(dir, sizeof dir);
  GD_CHECK(write_rows(dir, "timeseries.h5", GD_FORMAT_HDF5, 3 * 8192 + 5));
  snprintf(p, sizeof p, "%s/timeseries.h5", dir);
  hid_t f = H5Fopen(p, H5F_ACC_RDONLY, H5P_DEFAULT);
  GD_CHECK(f >= 0);
  int ok = f >= 0;
  for (int c = 0; ok && c < GD_COLUMNS; c++) {
    hid_t d = H5Dopen2(f, gd_column_name(c), H5P_DEFAULT);
    hid_t dcpl = d >= 0 ? H5Dget_create_plist(d) : -1;
    hsize_t chunk = 0;
    ok = dcpl >= 0 && H5Pget_layout(dcpl) == H5D_CHUNKED && H5Pget_chunk(dcpl, 1, &chunk) == 1 &&
         chunk == 8192;
    int nf = ok ? H5Pget_nfilters(dcpl) : -1;
    if (comp == GD_COMPRESSION_NONE) {
      ok = ok && nf == 0;
    } else {
      unsigned flags = 0, cd[4] = {0};
      size_t ncd = 4;
      char name[64];
      ok = ok && nf == 2 &&
           H5Pget_filter2(dcpl, 0, &flags, &ncd, cd, sizeof name, name, NULL) ==
               H5Z_FILTER_SHUFFLE;
      ncd = 4;
      ok = ok && H5Pget_filter2(dcpl, 1, &flags, &ncd, cd, sizeof name, name, NULL) ==
                     H5Z_FILTER_DEFLATE &&
           ncd >= 1 && cd[0] >= 1 && cd[0] <= 9;
    }
    if (dcpl >= 0) H5Pclose(dcpl);
    if (d >= 0) H5Dclose(d);
    if (!ok) fprintf(stderr, "  column %s: not the expected layout and filters\n",
                     gd_column_name(c));
  }
  GD_CHECK(ok);
  if (f >= 0) H5Fclose(f);
  gdi_fs_remove_tree(dir);
}

/* a write that fails on the writer thread (a file-size limit, SIGXFSZ ignored so that the
   write fails with EFBIG): a later row, or the close, returns GD_EIO naming the file; the
   thread is joined and everything freed (valgrind) */
static void write_error(void) {
  char dir[256], tmp[300];
  make_dir(dir, sizeof dir);
  snprintf(tmp, sizeof tmp, "%s/timeseries.h5.tmp", dir);
  struct rlimit old, lim;
  GD_CHECK(getrlimit(RLIMIT_FSIZE, &old) == 0);
  void (*old_handler)(int) = signal(SIGXFSZ, SIG_IGN);
  gd_error err = {0};
  gdi_writer *w = gdi_writer_open(tmp, GD_FORMAT_HDF5, GD_COMPRESSION_DEFLATE, NULL, false, 0,
                                  0, &err);
  GD_CHECK(w != NULL);
  lim = old;
  lim.rlim_cur = 256 * 1024; /* the generator's random bits do not compress: 2 MiB a block */
  GD_CHECK(setrlimit(RLIMIT_FSIZE, &lim) == 0);
  int rc = GD_OK;
  size_t r = 0;
  double row[GD_COLUMNS];
  for (; w && rc == GD_OK && r < 16 * 8192; r++) {
    fill(r, row, 0);
    rc = gdi_writer_row(w, row, &err);
  }
  GD_CHECK_STATUS(rc, GD_EIO); /* at a row: the caller waits for a block within 4 blocks */
  GD_CHECK(strstr(err.msg, tmp) != NULL && strstr(err.msg, "HDF5 write failed") != NULL);
  /* further rows and the close say it again, and nothing blocks */
  fill(r, row, 0);
  GD_CHECK_STATUS(w ? gdi_writer_row(w, row, &err) : GD_EIO, GD_EIO);
  GD_CHECK_STATUS(w ? gdi_writer_close(w, &err) : GD_EIO, GD_EIO);
  GD_CHECK(setrlimit(RLIMIT_FSIZE, &old) == 0);
  signal(SIGXFSZ, old_handler);
  /* a discard after a failure joins the thread as well */
  err = (gd_error){0};
  w = gdi_writer_open(tmp, GD_FORMAT_HDF5, GD_COMPRESSION_DEFLATE, NULL, false, 0, 0, &err);
  GD_CHECK(w != NULL);
  for (r = 0; w && r < 3 * 8192 + 3; r++) {
    fill(r, row, 0);
    gdi_writer_row(w, row, &err);
  }
  gdi_writer_discard(w);
  gdi_fs_remove_tree(dir);
}

/* one short run of the paper's case each way through gd_run: every column the same bits,
   the compressed file smaller (the run's own data, unlike the generator's, compresses) */
static void run_both_ways(void) {
  char dir[256], d1[300], d2[300], p1[320], p2[320];
  make_dir(dir, sizeof dir);
  snprintf(d1, sizeof d1, "%s/deflate", dir);
  snprintf(d2, sizeof d2, "%s/none", dir);
  gd_series s[2];
  for (int k = 0; k < 2; k++) {
    gd_case c;
    gd_case_default(&c);
    c.solver.duration = 0.1;
    c.output.every = 1;
    c.output.compression = k ? GD_COMPRESSION_NONE : GD_COMPRESSION_DEFLATE;
    gd_run_opts o;
    memset(&o, 0, sizeof o);
    o.outdir = k ? d2 : d1;
    gd_error err = {0};
    GD_CHECK_STATUS(gd_run(&c, &o, NULL, &err), GD_OK);
    GD_CHECK_STATUS(gd_series_read(o.outdir, "timeseries", &s[k], &err), GD_OK);
  }
  GD_CHECK_EQ_INT(s[0].n, 10001);
  int same = s[0].n == s[1].n;
  for (int c = 0; same && c < GD_COLUMNS; c++)
    same = memcmp(s[0].col[c], s[1].col[c], s[0].n * sizeof(double)) == 0;
  GD_CHECK(same);
  gd_series_free(&s[0]);
  gd_series_free(&s[1]);
  snprintf(p1, sizeof p1, "%s/timeseries.h5", d1);
  snprintf(p2, sizeof p2, "%s/timeseries.h5", d2);
  char *a = NULL, *b = NULL;
  size_t la = 0, lb = 0;
  gd_error err = {0};
  GD_CHECK_STATUS(gdi_fs_read_all(p1, &a, &la, &err), GD_OK);
  GD_CHECK_STATUS(gdi_fs_read_all(p2, &b, &lb, &err), GD_OK);
  GD_CHECK(la > 0 && la < lb * 9 / 10);
  free(a);
  free(b);
  gdi_fs_remove_tree(dir);
}

/* the output-directory checks */
static void outdir_checks(void) {
  char dir[256], p[400];
  make_dir(dir, sizeof dir);
  gd_error err = {0};
  GD_CHECK_STATUS(gdi_fs_check_outdir(dir, false, &err), GD_OK); /* empty: fine */
  snprintf(p, sizeof p, "%s/new", dir);
  GD_CHECK_STATUS(gdi_fs_check_outdir(p, false, &err), GD_OK); /* parent exists */
  GD_CHECK(!gdi_fs_exists(p));                                    /* and nothing created */
  snprintf(p, sizeof p, "%s/missing/new", dir);
  GD_CHECK_STATUS(gdi_fs_check_outdir(p, true, &err), GD_OK);  /* parents created later */
  GD_CHECK(!gdi_fs_exists(p));
  char f[300];
  snprintf(f, sizeof f, "%s/summary.json", dir);
  GD_CHECK_STATUS(gdi_fs_write_atomic(f, "{}\n", 3, &err), GD_OK);
  snprintf(p, sizeof p, "%s/missing/new", f);
  GD_CHECK_STATUS(gdi_fs_check_outdir(p, false, &err), GD_EIO); /* an ancestor is a file */
  GD_CHECK_STATUS(gdi_fs_check_outdir(dir, false, &err), GD_EEXIST);
  /* force: summary.json alone is not a geardyn OUTDIR; with case.yaml it is, unless a
     file geardyn does not write lies beside them */
  GD_CHECK_STATUS(gdi_fs_check_outdir(dir, true, &err), GD_EEXIST);
  snprintf(p, sizeof p, "%s/case.yaml", dir);
  GD_CHECK_STATUS(gdi_fs_write_atomic(p, "x: 1\n", 5, &err), GD_OK);
  GD_CHECK_STATUS(gdi_fs_check_outdir(dir, true, &err), GD_OK);
  snprintf(p, sizeof p, "%s/notes.txt", dir);
  GD_CHECK_STATUS(gdi_fs_write_atomic(p, "mine\n", 5, &err), GD_OK);
  GD_CHECK_STATUS(gdi_fs_check_outdir(dir, true, &err), GD_EEXIST);
  GD_CHECK(strstr(err.msg, "notes.txt") != NULL);
  remove(p);
  GD_CHECK_STATUS(gdi_fs_check_outdir(f, true, &err), GD_EIO); /* a file */
  /* what the checks cannot foresee, mkdir refuses: GD_EOUTDIR (the CLI's exit 2), not a run's
     I/O failure; a name over NAME_MAX (255), and a file as an ancestor */
  char longp[700];
  int nl = snprintf(longp, sizeof longp, "%s/", dir);
  for (int i = 0; i < 300 && nl < (int)sizeof longp - 1; i++) longp[nl++] = 'x';
  longp[nl] = '\0';
  GD_CHECK_STATUS(gdi_fs_make_dirs(longp, &err), GD_EOUTDIR);
  GD_CHECK(strstr(err.msg, "cannot create") != NULL);
  snprintf(longp, sizeof longp, "%s/below/it", f);
  GD_CHECK_STATUS(gdi_fs_make_dirs(longp, &err), GD_EOUTDIR);
  GD_CHECK(!gdi_fs_exists(longp));
  snprintf(p, sizeof p, "%s/summary.json", dir);
  /* the swap replaces the directory as a whole */
  char nd[320];
  GD_CHECK_STATUS(gdi_fs_make_sibling(dir, "tmp", nd, sizeof nd, &err), GD_OK);
  snprintf(p, sizeof p, "%s/case.yaml", nd);
  GD_CHECK_STATUS(gdi_fs_write_atomic(p, "x: 1\n", 5, &err), GD_OK);
  GD_CHECK_STATUS(gdi_fs_swap_dir(nd, dir, &err), GD_OK);
  snprintf(p, sizeof p, "%s/case.yaml", dir);
  GD_CHECK(gdi_fs_exists(p));
  snprintf(p, sizeof p, "%s/summary.json", dir);
  GD_CHECK(!gdi_fs_exists(p));
  GD_CHECK(!gdi_fs_exists(nd));
  gdi_fs_remove_tree(dir);
}

/* HDF5's shuffle (gdi_shuffle8, SSE2 where there is one) against byte b of value i taken
   one at a time, from the least significant: whole groups of 16 and the rest */
static void shuffle_bytes(void) {
  static const size_t ns[] = {8192, 8192 + 13, 16, 5, 1, 0};
  static double col[8192 + 13];
  static unsigned char got[8 * (8192 + 13)];
  for (size_t i = 0; i < sizeof col / sizeof col[0]; i++) col[i] = value(i, 7);
  for (size_t k = 0; k < sizeof ns / sizeof ns[0]; k++) {
    size_t n = ns[k], bad = 0;
    memset(got, 0xA5, sizeof got);
    gdi_shuffle8(col, n, got);
    for (size_t i = 0; i < n; i++) {
      uint64_t u;
      memcpy(&u, &col[i], sizeof u);
      for (int b = 0; b < 8; b++) bad += got[(size_t)b * n + i] != (unsigned char)(u >> (8 * b));
    }
    bad += n < 8192 && got[8 * n] != 0xA5; /* nothing written past the planes */
    GD_CHECK_EQ_INT((long)bad, 0L);
  }
}

/* gdi_adler32 against zlib's adler32: lengths across its 32-byte groups and its reduction
   blocks, random bytes and all 0xFF (the largest sums), from 1 and continued */
static void adler_sums(void) {
  static unsigned char buf[3 * 5536 + 100];
  static const size_t ns[] = {0, 1, 31, 32, 33, 5535, 5536, 5537, 5552, 11072, 65536 / 4,
                              sizeof buf};
  for (int fillk = 0; fillk < 2; fillk++) {
    uint64_t r = 0x2545F4914F6CDD1DULL;
    for (size_t i = 0; i < sizeof buf; i++) {
      r = r * 6364136223846793005ULL + 1442695040888963407ULL;
      buf[i] = fillk ? 0xFF : (unsigned char)(r >> 56);
    }
    for (size_t k = 0; k < sizeof ns / sizeof ns[0]; k++) {
      size_t n = ns[k];
      GD_CHECK(gdi_adler32(1, buf, n) == (uint32_t)adler32(1, buf, (uInt)n));
      uint32_t part = (uint32_t)adler32(1, buf, 7);
      GD_CHECK(gdi_adler32(part, buf + 7, n - (n > 7 ? 7 : n)) ==
               (uint32_t)adler32(part, buf + 7, (uInt)(n - (n > 7 ? 7 : n))));
    }
  }
}

/* one value through gdi_format_g17 and snprintf's %.17g: the same characters */
static size_t g17_mismatches;
static void g17_same(double x) {
  char a[40], b[40];
  int la = gdi_format_g17(x, a), lb = snprintf(b, sizeof b, "%.17g", x);
  if (la == lb && strcmp(a, b) == 0) return;
  if (g17_mismatches++ < 5) fprintf(stderr, "  %%.17g of %a: %s, snprintf %s\n", x, a, b);
}

/* gdi_format_g17 gives printf's bytes: zeros, infinities, NaN, extremes and subnormals (the
   C library's way), every power of ten and its neighbours (the choice of form at 1e-5,
   1e-4, 1e16, 1e17 and a carry into the next decade), halfway cases (ties to even: an
   integer of 53 bits over a small power of two), random bit patterns and random decimals */
static void format_g17(void) {
  const double special[] = {0.0, -0.0, 1.0, -1.0, 0.1, 0.5, 123.0, 1e-4, 1e-5, 1e16, 1e17,
                            9.9999999999999999e-5, 99999999999999999.0, 1e-16, 2.5e-16,
                            5e-324, 2.2250738585072014e-308, 1.7976931348623157e308,
                            (double)INFINITY, -(double)INFINITY, (double)NAN};
  for (size_t i = 0; i < sizeof special / sizeof special[0]; i++) {
    g17_same(special[i]);
    g17_same(nextafter(special[i], 1e300));
    g17_same(nextafter(special[i], -1e300));
  }
  for (int k = -330; k <= 310; k++) {
    double p = pow(10.0, k);
    g17_same(p);
    g17_same(-p);
    g17_same(nextafter(p, 0.0));
    g17_same(nextafter(p, (double)INFINITY));
  }
  uint64_t r = 0x853C49E6748FEA9BULL;
  for (int i = 0; i < 100000; i++) {
    r = r * 6364136223846793005ULL + 1442695040888963407ULL;
    uint64_t u = r ^ (r >> 29);
    double x;
    memcpy(&x, &u, sizeof x);
    g17_same(x);
    g17_same(ldexp((double)(u >> 11), -(int)(r >> 58)));  /* ties near 2^53 */
    g17_same(ldexp((double)(u >> 11), (int)(r >> 56) - 200)); /* the columns' range */
    char text[48];
    snprintf(text, sizeof text, "%llu.%03llue%d", (unsigned long long)(u % 100000000000000000ULL),
             (unsigned long long)((u >> 7) % 1000), (int)(r >> 58) - 40);
    g17_same(strtod(text, NULL));
  }
  GD_CHECK_EQ_INT((long)g17_mismatches, 0L);
}

int main(void) {
  /* the column table */
  GD_CHECK_EQ_INT(GD_COLUMNS, 32);
  GD_CHECK(strcmp(gd_column_name(0), "t") == 0 && strcmp(gd_column_unit(0), "s") == 0);
  GD_CHECK(strcmp(gd_column_name(1), "y1") == 0 && strcmp(gd_column_unit(1), "m") == 0);
  GD_CHECK(strcmp(gd_column_name(12), "thx2") == 0 && strcmp(gd_column_unit(12), "rad") == 0);
  GD_CHECK(strcmp(gd_column_name(13), "dy1") == 0 && strcmp(gd_column_unit(13), "m/s") == 0);
  GD_CHECK(strcmp(gd_column_name(24), "dthx2") == 0 && strcmp(gd_column_unit(24), "rad/s") == 0);
  GD_CHECK(strcmp(gd_column_name(25), "T1") == 0 && strcmp(gd_column_unit(25), "N*m") == 0);
  GD_CHECK(strcmp(gd_column_name(31), "dte") == 0 && strcmp(gd_column_unit(31), "m") == 0);
  GD_CHECK(gd_column_name(-1) == NULL && gd_column_name(GD_COLUMNS) == NULL);
  GD_CHECK(gd_column_unit(GD_COLUMNS) == NULL);
  /* state -> row follows the same order */
  gd_state st;
  memset(&st, 0, sizeof st);
  st.t = 1;
  st.q[GD_DOF_THX2] = 2;
  st.v[GD_DOF_Y1] = 3;
  st.dte = 4;
  double row[GD_COLUMNS];
  gdi_state_row(&st, row);
  GD_CHECK(row[0] == 1 && row[12] == 2 && row[13] == 3 && row[31] == 4);

  /* HDF5 both ways: whole chunks (a block of the writer thread each) before the sync at row
     n / 2, that chunk written partial at the sync and whole again once its block is full,
     whole chunks after it, a partial one at the end */
  for (int k = 0; k < 2; k++) {
    g_comp = k ? GD_COMPRESSION_NONE : GD_COMPRESSION_DEFLATE;
    roundtrip(GD_FORMAT_HDF5, 2 * 8192 + 123);
    roundtrip(GD_FORMAT_HDF5, 5 * 8192 + 7);
    roundtrip(GD_FORMAT_HDF5, 0);
    roundtrip(GD_FORMAT_HDF5, 8192);
    resume_cut(GD_FORMAT_HDF5, 9000); /* within a chunk: its rows read back on reopen */
    resume_cut(GD_FORMAT_HDF5, 8192); /* at a chunk boundary */
    filters(g_comp);
  }
  g_comp = GD_COMPRESSION_DEFLATE;
  roundtrip(GD_FORMAT_CSV, 3000);
  resume_cut(GD_FORMAT_CSV, 9000);
  write_error();
  run_both_ways();
  bad_files();
  read_columns();
  outdir_checks();
  shuffle_bytes();
  adler_sums();
  format_g17();
  return gd_test_summary();
}
