/* SPDX-License-Identifier: GPL-3.0-or-later */
/* gd_io.h: the files of an output directory: columns, time series, the stored case */
#ifndef GEARDYN_GD_IO_H_
#define GEARDYN_GD_IO_H_

#include <stdbool.h>
#include <stddef.h>

#include "gd_case.h"
#include "gd_model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* An OUTDIR holds:
 *   case.yaml        the resolved case (gd_case_write_yaml), so analyze and --resume re-run it
 *   timeseries.h5    one 1-D double dataset per column (names below), each with string
 *                    attributes "units" and "description"; or timeseries.csv with the
 *                    header t[s],y1[m],...
 *   poincare.csv     the same columns at t = k 2 pi / omega_T, t >= steady_state_from
 *   summary.json     the run's result (gd_run_result: status, t_end, counters), the case
 *                    and the steady-state statistics
 *   checkpoint.bin   the last checkpoint (only with --checkpoint-every)
 * Columns, in order: t, y1 z1 x1 thy1 thz1 thx1 y2 z2 x2 thy2 thz2 thx2, dy1 ... dthx2,
 * T1, T2, k_m, p, h, mesh_force, dte. */
enum { GD_COLUMNS = 1 + 2 * GD_NDOF + 7 };

/// Name ("t", "y1", ..., "dte") and unit ("s", "m", ...) of column i; NULL if out of range.
GD_API const char *gd_column_name(int i);
GD_API const char *gd_column_unit(int i);

/// A time series read back from an OUTDIR (timeseries.h5 or .csv, or poincare.csv).
typedef struct gd_series {
  size_t n;                    ///< rows
  double *col[GD_COLUMNS];     ///< each n values, in column order
} gd_series;

/// Read OUTDIR's time series (which = "timeseries" or "poincare"). Free with gd_series_free.
GD_API int gd_series_read(const char *outdir, const char *which, gd_series *out, gd_error *err);
GD_API void gd_series_free(gd_series *s);

/// Read only the columns cols[0..ncols-1] (indices in the column order above, in any order)
/// of OUTDIR's series `which` ("timeseries" or "poincare"): out->n rows, out->col[c] holding
/// n values for every listed c and NULL for every other column (ncols = 0 gives the row count
/// alone). The file is checked as by gd_series_read (every HDF5 dataset present and of one
/// length, every CSV number parsed), so what one refuses the other refuses. An index outside
/// [0, GD_COLUMNS) or listed twice is GD_EINVAL naming it. Free with gd_series_free (which
/// skips the NULL columns). gd_series_read is this call with every column.
/// Nullable: cols (when ncols = 0), err.
GD_API int gd_series_read_columns(const char *outdir, const char *which, const int *cols,
                                  size_t ncols, gd_series *out, gd_error *err);

/// A reader of OUTDIR's series `which` ("timeseries" or "poincare") chunk_rows rows at a
/// time (HDF5 hyperslabs, CSV line by line), only the columns cols[0..ncols-1] (as for
/// gd_series_read_columns): for series longer than memory should hold. The file is checked
/// at open as gd_series_read_columns checks it (every HDF5 dataset present and of one
/// length) and each CSV row as it is read. Close with gd_series_chunks_close (NULL is fine).
typedef struct gd_series_chunks gd_series_chunks;
GD_API int gd_series_chunks_open(const char *outdir, const char *which, const int *cols,
                                 size_t ncols, size_t chunk_rows, gd_series_chunks **out,
                                 gd_error *err);
/// The next rows: chunk->n of them (0 at the end) from row *row0 (nullable) on, chunk->col[c]
/// borrowed until the next call on r (NULL for the columns not asked for); do not free chunk.
GD_API int gd_series_chunks_next(gd_series_chunks *r, gd_series *chunk, size_t *row0,
                                 gd_error *err);
/// Let the next chunk start at row `row` (0 ... the row count; forward or back). HDF5 reads
/// from there directly; CSV reads on to it (from the header again for an earlier row), the
/// rows passed over not parsed. GD_EINVAL past the last row.
GD_API int gd_series_chunks_seek(gd_series_chunks *r, size_t row, gd_error *err);
/// The series' row count into *n: HDF5 its datasets' length; CSV the lines counted (a pass
/// over the rest of the file; where the next chunk starts does not change).
GD_API int gd_series_chunks_rows(gd_series_chunks *r, size_t *n, gd_error *err);
GD_API void gd_series_chunks_close(gd_series_chunks *r);

/// Load OUTDIR/case.yaml into c (over the defaults).
GD_API int gd_outdir_case(const char *outdir, gd_case *c, gd_error *err);

/* File-system helpers of the library, for programs that write beside an OUTDIR (the report's
 * pages and figures): the same calls gd_run uses for its own directories. */

/// True if path names a directory (a symbolic link to one included).
GD_API bool gd_fs_is_dir(const char *path);

/// mkdir -p path: create it and its missing parents (mode 0777 less the umask); an existing
/// directory is fine. GD_EOUTDIR naming path if one cannot be created, GD_EIO if the system
/// failed (a full disk), GD_EINVAL if path is too long; on a refused mkdir errno is left as
/// mkdir(2) set it (ENOTDIR, EACCES, ...), for a caller's own wording. Nullable: err.
GD_API int gd_fs_make_dirs(const char *path, gd_error *err);

/// rm -r path: remove a file or a directory tree, without following symbolic links; nothing
/// to do if path does not exist. GD_EIO naming path if something stayed. Nullable: err.
GD_API int gd_fs_remove_tree(const char *path, gd_error *err);

/// Read the whole file path into a malloc'd buffer with a NUL after its len bytes (free it;
/// len nullable). GD_EIO (naming path and the system's reason), GD_ENOMEM. Nullable: err.
GD_API int gd_fs_read_file(const char *path, char **data, size_t *len, gd_error *err);

#ifdef __cplusplus
}
#endif
#endif
