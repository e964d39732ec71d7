/* SPDX-License-Identifier: GPL-3.0-or-later */
/* fsutil.h: internal file-system helpers (atomic writes, directory checks) and output writers */
#ifndef GEARDYN_SRC_FSUTIL_H_
#define GEARDYN_SRC_FSUTIL_H_

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "gd_internal.h"

/* ---- fsutil.c ---- */

/* dst = dir "/" name; GD_EINVAL if it does not fit in n bytes */
int gdi_path_join(char *dst, size_t n, const char *dir, const char *name, gd_error *err);

/* true if path exists (any type) / is a directory */
bool gdi_fs_exists(const char *path);
bool gdi_fs_is_dir(const char *path);

/* the names an OUTDIR holds when it has results (NULL-terminated) */
extern const char *const gdi_result_names[];

/* refuse an OUTDIR that cannot be written (GD_EIO) or that already holds results while
   !force (GD_EEXIST), or (force) that gdi_fs_check_replace refuses. A missing OUTDIR is
   checked with gdi_fs_check_new_dir. Creates and modifies nothing. */
int gdi_fs_check_outdir(const char *outdir, bool force, gd_error *err);

/* true if name (no directory) is one geardyn writes at the top of a simulate or sweep OUTDIR:
   case.yaml, summary.json, timeseries.h5/.csv, poincare.csv, checkpoint.bin, analysis.json,
   index.html, figures, sweep.yaml, points.journal, sweep.h5, sweep.csv, bifurcation.png/.svg,
   regime_map.png/.svg, or one of their temporary names (NAME.tmp, NAME.tmp-*, NAME.tmp.*) */
bool gdi_fs_is_geardyn_name(const char *name);

/* may --force replace the existing directory outdir? Only if it is empty, or was written by
   geardyn: it holds case.yaml with summary.json (or with checkpoint.bin or a partial
   timeseries.*.tmp of a stopped run), or sweep.yaml with points.journal, and nothing but
   gdi_fs_is_geardyn_name entries. Never "/", the current directory or one of its ancestors,
   or $HOME. GD_EEXIST (message naming outdir and why), GD_EIO. Reads only. */
int gdi_fs_check_replace(const char *outdir, gd_error *err);

/* a directory to create: its nearest existing ancestor must be a writable directory
   (GD_EIO naming outdir otherwise). Creates nothing. */
int gdi_fs_check_new_dir(const char *outdir, gd_error *err);

/* mkdir -p path (missing parents too); GD_EOUTDIR naming path if one cannot be created (the
   checks cannot foresee every refusal: a special file system, root's access() passing),
   GD_EIO if the system failed (a full disk, an I/O error) */
int gdi_fs_make_dirs(const char *path, gd_error *err);

/* remove every gdi_fs_is_geardyn_name entry of dir (trees too), leaving anything else;
   GD_EIO if one could not be removed */
int gdi_fs_clear_outdir(const char *dir, gd_error *err);

/* flush, fsync and close f (always closed); GD_EIO naming path on any failure */
int gdi_fs_close(FILE *f, const char *path, gd_error *err);

/* flush stdio buffers and fsync f's descriptor; GD_EIO naming path on failure */
int gdi_fs_sync(FILE *f, const char *path, gd_error *err);

/* fsync a file by name (for files written by other libraries, e.g. HDF5) */
int gdi_fs_sync_path(const char *path, gd_error *err);

/* write-behind for a file another library writes (HDF5): a descriptor on it (-1 where the
   system has no sync_file_range, or on failure; close(2) it when done), and
   gdi_fs_write_behind, which starts the disk write of the file's dirty pages without waiting
   for it, so that the fsync at its close waits only for the tail. Best effort: its failures
   are ignored (the fsync reports them). */
int gdi_fs_write_behind_open(const char *path);
void gdi_fs_write_behind(int fd);

/* fsync a directory so that renames in it are durable (best effort on failure: GD_EIO) */
int gdi_fs_sync_dir(const char *dir, gd_error *err);

/* rename(2) from -> to and fsync the directory of to */
int gdi_fs_rename(const char *from, const char *to, gd_error *err);

/* write len bytes to path atomically: path.tmp, fsync, rename */
int gdi_fs_write_atomic(const char *path, const void *data, size_t len, gd_error *err);

/* read a whole file into a malloc'd, NUL-terminated buffer (free it); GD_EIO */
int gdi_fs_read_all(const char *path, char **data, size_t *len, gd_error *err);

/* truncate path to size bytes */
int gdi_fs_truncate(const char *path, long long size, gd_error *err);

/* create a fresh empty sibling directory of outdir, named OUTDIR.TAG- and six random
   characters (mkdtemp), in tmp (n bytes); GD_EOUTDIR if it cannot be */
int gdi_fs_make_sibling(const char *outdir, const char *tag, char *tmp, size_t n,
                        gd_error *err);

/* remove a directory tree (best effort; returns GD_EIO if something stayed) */
int gdi_fs_remove_tree(const char *path);

/* replace outdir by newdir atomically for a reader: rename outdir away, rename newdir in,
   remove the old tree. Works when outdir does not exist. */
int gdi_fs_swap_dir(const char *newdir, const char *outdir, gd_error *err);

/* ---- series.c: streaming writers of the time-series files ---- */

typedef struct gdi_writer gdi_writer;

/* open a writer on path (fmt GD_FORMAT_HDF5 or GD_FORMAT_CSV). Fresh (resume == false):
   creates path, writes the header / datasets and attributes (case_yaml is stored as the
   HDF5 root attribute "case"; nullable); compression (gd_output_compression) says whether
   HDF5 datasets are shuffled and deflated. Resume: opens the existing path and truncates it
   to rows rows (CSV: to bytes bytes), then appends (an HDF5 file keeps its own filters).
   HDF5 rows are compressed and written by a thread of the writer's own: its errors come
   back from a later gdi_writer_row, gdi_writer_sync or gdi_writer_close. */
gdi_writer *gdi_writer_open(const char *path, int fmt, int compression, const char *case_yaml,
                            bool resume, size_t rows, long long bytes, gd_error *err);

/* append one row of GD_COLUMNS values (buffered) */
int gdi_writer_row(gdi_writer *w, const double *row, gd_error *err);

/* write buffered rows, flush and fsync; report rows in the file and (CSV) its byte size */
int gdi_writer_sync(gdi_writer *w, size_t *rows, long long *bytes, gd_error *err);

/* sync and close; always frees w. Nullable: w */
int gdi_writer_close(gdi_writer *w, gd_error *err);

/* close without reporting (after another failure); always frees w. Nullable: w */
void gdi_writer_discard(gdi_writer *w);

/* HDF5's shuffle of n doubles: out[b n + i] is byte b (from the least significant, the
   file's little-endian order) of col[i] */
void gdi_shuffle8(const double *col, size_t n, unsigned char *out);

/* the Adler-32 checksum (RFC 1950, zlib's adler32) of n bytes at p, continued from adler
   (1 to start) */
uint32_t gdi_adler32(uint32_t adler, const unsigned char *p, size_t n);

/* x as printf's "%.17g" writes it, the same characters, into buf (at least 32 bytes, NUL
   terminated); returns its length */
int gdi_format_g17(double x, char *buf);

/* fill row[GD_COLUMNS] from a state, in column order */
void gdi_state_row(const gd_state *s, double *row);

#endif
