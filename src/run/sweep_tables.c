/* SPDX-License-Identifier: GPL-3.0-or-later */
/* sweep_tables.c: the final tables of a sweep: sweep.csv, poincare.csv and sweep.h5 */
#include <hdf5.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fsutil.h"
#include "sweep_internal.h"

/* a scalar column of the tables */
typedef struct col_def {
  const char *name, *unit;
  int kind;  /* 0 double, 1 integer, 2 string */
} col_def;

enum { NCOLS_FIXED = 30 };
static const col_def fixed_cols[NCOLS_FIXED] = {
    {"status", "", 1},                 {"continued", "", 1},
    {"t_end", "s", 0},                 {"contact_loss_fraction", "", 0},
    {"single_sided_impacts", "", 1},   {"double_sided_impacts", "", 1},
    {"dte_rms", "m", 0},               {"dynamic_factor", "", 0},
    {"driven_speed_min", "rad/s", 0},  {"driven_speed_max", "rad/s", 0},
    {"load_torque_mean", "N m", 0},    {"load_torque_duty", "", 0},
    {"load_switches", "", 1},          {"y1_min", "m", 0},
    {"y1_max", "m", 0},                {"z1_min", "m", 0},
    {"z1_max", "m", 0},                {"y2_min", "m", 0},
    {"y2_max", "m", 0},                {"z2_min", "m", 0},
    {"z2_max", "m", 0},                {"h_min", "m", 0},
    {"h_max", "m", 0},                 {"lyapunov", "1/s", 0},
    {"lyapunov_err", "1/s", 0},        {"regime", "", 2},
    {"poincare_points", "", 1},        {"has_final", "", 1},
    {"branch_name", "", 2},            {"status_name", "", 2}};

static double col_value(const gd_sweep_result *r, int c) {
  switch (c) {
    case 0: return r->status;
    case 1: return r->continued;
    case 2: return r->t_end;
    case 3: return r->contact_loss_fraction;
    case 4: return r->single_sided_impacts;
    case 5: return r->double_sided_impacts;
    case 6: return r->dte_rms;
    case 7: return r->dynamic_factor;
    case 8: return r->speed_min;
    case 9: return r->speed_max;
    case 10: return r->load_mean;
    case 11: return r->load_duty;
    case 12: return r->load_switches;
    case 21: return r->h_min;
    case 22: return r->h_max;
    case 23: return r->lyapunov;
    case 24: return r->lyapunov_err;
    case 26: return (double)r->npoincare;
    case 27: return r->has_final;
    default: break;
  }
  if (c >= 13 && c <= 20) return r->range[c - 13];
  return GD_NAN;
}

static const char *status_text(int status) {
  return status == GD_OK ? "complete" : status == GD_EDIVERGE ? "diverged" : "failed";
}

static const char *branch_text(const gd_sweep_def *d, int branch) {
  switch (d->continuation) {
    case GD_CONTINUATION_UP: return "up";
    case GD_CONTINUATION_DOWN: return "down";
    case GD_CONTINUATION_BOTH: return branch ? "down" : "up";
    case GD_CONTINUATION_NONE: break;
  }
  return "independent";
}

/* the column name with its unit, "name[unit]" */
static void csv_name(gdi_sbuf *b, const char *name, const char *unit) {
  if (unit && *unit) gdi_sb_printf(b, "%s[%s]", name, unit);
  else gdi_sb_printf(b, "%s", name);
}

/* sweep.csv: one row per point and branch */
static void sweep_csv(const gd_sweep_def *d, const gd_sweep_result *res, size_t rows,
                      gdi_sbuf *b) {
  gdi_sb_printf(b, "row,point,branch");
  for (size_t j = 0; j < d->nparams; j++) gdi_sb_printf(b, ",%s", d->param[j].key);
  gdi_sb_printf(b, ",status");
  for (int c = 1; c < 27; c++) {
    if (c == 25) continue;
    gdi_sb_printf(b, ",");
    csv_name(b, fixed_cols[c].name, fixed_cols[c].unit);
  }
  gdi_sb_printf(b, ",regime\n");
  for (size_t i = 0; i < rows; i++) {
    const gd_sweep_result *r = &res[i];
    gdi_sb_printf(b, "%zu,%zu,%s", r->row, r->point, branch_text(d, r->branch));
    for (size_t j = 0; j < d->nparams; j++) gdi_sb_printf(b, ",%.17g", r->value[j]);
    gdi_sb_printf(b, ",%s", status_text(r->status));
    for (int c = 1; c < 27; c++) {
      if (c == 25) continue;
      if (fixed_cols[c].kind == 1) gdi_sb_printf(b, ",%.0f", col_value(r, c));
      else gdi_sb_printf(b, ",%.17g", col_value(r, c));
    }
    gdi_sb_printf(b, ",%s\n", r->regime[0] ? r->regime : "-");
  }
}

/* poincare.csv: every sample with its point's parameters */
static void poincare_csv(const gd_sweep_def *d, const gd_sweep_result *res, size_t rows,
                         gdi_sbuf *b) {
  gdi_sb_printf(b, "row,point,branch");
  for (size_t j = 0; j < d->nparams; j++) gdi_sb_printf(b, ",%s", d->param[j].key);
  gdi_sb_printf(b, ",t[s]");
  for (int k = 0; k < GD_SWEEP_NOBS; k++)
    gdi_sb_printf(b, ",%s[%s]", gd_sweep_obs_name(k), gd_sweep_obs_unit(k));
  gdi_sb_printf(b, "\n");
  for (size_t i = 0; i < rows; i++) {
    const gd_sweep_result *r = &res[i];
    for (size_t k = 0; k < r->npoincare; k++) {
      const double *s = r->poincare + k * (1 + GD_SWEEP_NOBS);
      gdi_sb_printf(b, "%zu,%zu,%s", r->row, r->point, branch_text(d, r->branch));
      for (size_t j = 0; j < d->nparams; j++) gdi_sb_printf(b, ",%.17g", r->value[j]);
      for (int c = 0; c < 1 + GD_SWEEP_NOBS; c++) gdi_sb_printf(b, ",%.17g", s[c]);
      gdi_sb_printf(b, "\n");
    }
  }
}

static int write_csvs(const gd_sweep_def *d, const gd_sweep_result *res, const char *outdir,
                      gd_error *err) {
  size_t rows = gd_sweep_rows(d);
  gdi_sbuf b = {0}, q = {0};
  sweep_csv(d, res, rows, &b);
  int rc = gdi_sb_write(&b, outdir, "sweep.csv", err);
  if (rc) return rc;
  poincare_csv(d, res, rows, &q);
  return gdi_sb_write(&q, outdir, "poincare.csv", err);
}

/* hdf5: a string attribute */
static int h5_attr_str(hid_t obj, const char *name, const char *value) {
  hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, strlen(value) + 1);
  hid_t sp = H5Screate(H5S_SCALAR);
  hid_t a = H5Acreate2(obj, name, t, sp, H5P_DEFAULT, H5P_DEFAULT);
  herr_t w = a >= 0 ? H5Awrite(a, t, value) : -1;
  if (a >= 0) H5Aclose(a);
  H5Sclose(sp);
  H5Tclose(t);
  return w < 0 ? -1 : 0;
}

/* hdf5: a 1-D or 2-D dataset of type t from buf (no timestamps: identical bytes per run) */
static int h5_dataset(hid_t loc, const char *name, hid_t t, int rank, const hsize_t *dims,
                      const void *buf, const char *units) {
  hid_t sp = H5Screate_simple(rank, dims, NULL);
  hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  H5Pset_obj_track_times(dcpl, 0);
  hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  hid_t ds = H5Dcreate2(loc, name, t, sp, lcpl, dcpl, H5P_DEFAULT);
  int rc = ds < 0 ? -1 : 0;
  hsize_t total = 1;
  for (int i = 0; i < rank; i++) total *= dims[i];
  if (!rc && total && H5Dwrite(ds, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) < 0) rc = -1;
  if (!rc && units && h5_attr_str(ds, "units", units) < 0) rc = -1;
  if (ds >= 0) H5Dclose(ds);
  H5Pclose(lcpl);
  H5Pclose(dcpl);
  H5Sclose(sp);
  return rc;
}

static hid_t h5_group(hid_t loc, const char *name) {
  hid_t gcpl = H5Pcreate(H5P_GROUP_CREATE);
  H5Pset_obj_track_times(gcpl, 0);
  hid_t g = H5Gcreate2(loc, name, H5P_DEFAULT, gcpl, H5P_DEFAULT);
  H5Pclose(gcpl);
  return g;
}

/* the buffers of sweep.h5's columns: one value per row, the flat Poincaré rows */
typedef struct h5_bufs {
  double *col;
  long long *icol;
  unsigned long long *off, *cnt;
  double *pdata;
  char *strs;
  size_t total;  /* Poincaré samples of all rows */
} h5_bufs;

static void h5_bufs_free(h5_bufs *b) {
  free(b->col);
  free(b->icol);
  free(b->off);
  free(b->cnt);
  free(b->pdata);
  free(b->strs);
}

static int h5_bufs_alloc(h5_bufs *b, const gd_sweep_result *res, size_t rows) {
  memset(b, 0, sizeof *b);
  for (size_t i = 0; i < rows; i++) b->total += res[i].npoincare;
  size_t n = rows ? rows : 1;
  b->col = malloc(n * sizeof *b->col);
  b->icol = malloc(n * sizeof *b->icol);
  b->off = malloc(n * sizeof *b->off);
  b->cnt = malloc(n * sizeof *b->cnt);
  b->pdata = malloc((b->total ? b->total : 1) * (1 + GD_SWEEP_NOBS) * sizeof *b->pdata);
  b->strs = malloc(n * GD_SWEEP_REGIME_MAX);
  return b->col && b->icol && b->off && b->cnt && b->pdata && b->strs ? 0 : -1;
}

/* /table: index columns, parameters, the scalar results and the regime; non-zero on failure */
static int h5_table(hid_t tg, const gd_sweep_def *d, const gd_sweep_result *res, size_t rows,
                    h5_bufs *b) {
  hsize_t dims1[1] = {rows};
  int bad = 0;
  for (size_t i = 0; i < rows; i++) b->icol[i] = (long long)res[i].row;
  bad |= h5_dataset(tg, "row", H5T_NATIVE_LLONG, 1, dims1, b->icol, NULL);
  for (size_t i = 0; i < rows; i++) b->icol[i] = (long long)res[i].point;
  bad |= h5_dataset(tg, "point", H5T_NATIVE_LLONG, 1, dims1, b->icol, NULL);
  for (size_t i = 0; i < rows; i++) b->icol[i] = res[i].branch;
  bad |= h5_dataset(tg, "branch", H5T_NATIVE_LLONG, 1, dims1, b->icol, NULL);
  for (size_t j = 0; j < d->nparams && !bad; j++) {
    for (size_t i = 0; i < rows; i++) b->col[i] = res[i].value[j];
    bad |= h5_dataset(tg, d->param[j].key, H5T_NATIVE_DOUBLE, 1, dims1, b->col, NULL);
  }
  for (int c = 0; c < 28 && !bad; c++) {
    if (fixed_cols[c].kind == 2) continue;
    const char *u = fixed_cols[c].unit[0] ? fixed_cols[c].unit : NULL;
    if (fixed_cols[c].kind == 1) {
      for (size_t i = 0; i < rows; i++) b->icol[i] = (long long)col_value(&res[i], c);
      bad |= h5_dataset(tg, fixed_cols[c].name, H5T_NATIVE_LLONG, 1, dims1, b->icol, u);
    } else {
      for (size_t i = 0; i < rows; i++) b->col[i] = col_value(&res[i], c);
      bad |= h5_dataset(tg, fixed_cols[c].name, H5T_NATIVE_DOUBLE, 1, dims1, b->col, u);
    }
  }
  if (bad) return bad;
  /* regime as fixed-length strings */
  memset(b->strs, 0, (rows ? rows : 1) * GD_SWEEP_REGIME_MAX);
  for (size_t i = 0; i < rows; i++)
    snprintf(b->strs + i * GD_SWEEP_REGIME_MAX, GD_SWEEP_REGIME_MAX, "%s", res[i].regime);
  hid_t st = H5Tcopy(H5T_C_S1);
  H5Tset_size(st, GD_SWEEP_REGIME_MAX);
  bad |= h5_dataset(tg, "regime", st, 1, dims1, b->strs, NULL);
  H5Tclose(st);
  return bad;
}

/* /poincare: the ragged set as flat rows t, y1, z1, p, h, dte, dthx2 and per-row offset and
   count; non-zero on failure */
static int h5_poincare(hid_t pg, const gd_sweep_result *res, size_t rows, h5_bufs *b) {
  size_t o = 0;
  for (size_t i = 0; i < rows; i++) {
    b->off[i] = o;
    b->cnt[i] = res[i].npoincare;
    if (res[i].npoincare)
      memcpy(b->pdata + o * (1 + GD_SWEEP_NOBS), res[i].poincare,
             res[i].npoincare * (1 + GD_SWEEP_NOBS) * sizeof *b->pdata);
    o += res[i].npoincare;
  }
  hsize_t dims1[1] = {rows}, dims2[2] = {b->total, 1 + GD_SWEEP_NOBS};
  int bad = h5_dataset(pg, "data", H5T_NATIVE_DOUBLE, 2, dims2, b->pdata, NULL);
  bad |= h5_dataset(pg, "offset", H5T_NATIVE_ULLONG, 1, dims1, b->off, NULL);
  bad |= h5_dataset(pg, "count", H5T_NATIVE_ULLONG, 1, dims1, b->cnt, NULL);
  bad |= h5_attr_str(pg, "columns", "t,y1,z1,p,h,dte,dthx2");
  bad |= h5_attr_str(pg, "units", "s,m,m,m,m,m,rad/s");
  return bad;
}

/* the file tmp: attributes, /table and /poincare (no timestamps: identical bytes per run);
   non-zero on failure */
static int h5_file(const char *tmp, const gd_sweep_def *d, const gd_sweep_result *res,
                   size_t rows, h5_bufs *b) {
  H5Eset_auto2(H5E_DEFAULT, NULL, NULL);  /* errors come back as return values */
  hid_t fcpl = H5Pcreate(H5P_FILE_CREATE);
  hid_t f = H5Fcreate(tmp, H5F_ACC_TRUNC, fcpl, H5P_DEFAULT);
  H5Pclose(fcpl);
  if (f < 0) return 1;
  int bad = h5_attr_str(f, "grid_order", "first parameter fastest; row = point * branches + branch");
  bad |= h5_attr_str(f, "continuation", gdi_sweep_cont_name(d->continuation));
  bad |= h5_attr_str(f, "geardyn_version", gd_version_string());
  hid_t tg = h5_group(f, "table"), pg = h5_group(f, "poincare");
  bad |= tg < 0 || pg < 0;
  if (!bad) bad |= h5_table(tg, d, res, rows, b);
  if (!bad) bad |= h5_poincare(pg, res, rows, b);
  if (tg >= 0) H5Gclose(tg);
  if (pg >= 0) H5Gclose(pg);
  if (H5Fclose(f) < 0) bad = 1;
  return bad;
}

/* sweep.h5: /table/<column> (one value per row), /poincare/{data,offset,count}, written to
   a temporary file, synced and renamed */
static int write_h5(const gd_sweep_def *d, const gd_sweep_result *res, const char *outdir,
                    gd_error *err) {
  size_t rows = gd_sweep_rows(d);
  char path[GD_PATH_MAX + 32], tmp[GD_PATH_MAX + 48];
  int rc = gdi_path_join(path, sizeof path, outdir, "sweep.h5", err);
  if (!rc) rc = gdi_path_join(tmp, sizeof tmp, outdir, "sweep.h5.tmp", err);
  if (rc) return rc;
  h5_bufs b;
  if (h5_bufs_alloc(&b, res, rows)) {
    h5_bufs_free(&b);
    GD_FAIL(err, GD_ENOMEM, "sweep.h5: out of memory");
  }
  int bad = h5_file(tmp, d, res, rows, &b);
  h5_bufs_free(&b);
  if (bad) {
    unlink(tmp);
    GD_FAIL(err, GD_EIO, "%s: HDF5 write failed", tmp);
  }
  rc = gdi_fs_sync_path(tmp, err);
  if (!rc) rc = gdi_fs_rename(tmp, path, err);
  return rc;
}

int gd_sweep_write_tables(const gd_sweep_def *d, const gd_sweep_result *results,
                          const char *outdir, gd_error *err) {
  int rc = write_h5(d, results, outdir, err);
  if (!rc) rc = write_csvs(d, results, outdir, err);
  return rc;
}

