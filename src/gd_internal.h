/* SPDX-License-Identifier: GPL-3.0-or-later */
/* gd_internal.h: private helpers shared by the library's modules (never installed) */
#ifndef GEARDYN_SRC_GD_INTERNAL_H_
#define GEARDYN_SRC_GD_INTERNAL_H_

#include "geardyn/geardyn.h"

/* double NaN and infinity: <math.h>'s NAN and INFINITY are floats under clang
   (-Wdouble-promotion) */
#define GD_NAN (__builtin_nan(""))
#define GD_INF (__builtin_inf())

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* record code and formatted message in err (nullable) and return code */
int gdi_fail(gd_error *err, int code, const char *fmt, ...) __attribute__((format(printf, 3, 4)));

/* the shortest decimal text (15..17 significant digits) that reads back to exactly v (schema.c):
   for files and messages that must give the double itself */
void gdi_fmt_exact(char *buf, size_t n, double v);

/* send a formatted warning to err->warn if set */
void gdi_warn(gd_error *err, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* a fresh error record (no code, no message) with parent's warning sink (none if parent is
   NULL): for a call whose failure the caller handles itself, so that its warnings still reach
   the caller's sink */
gd_error gdi_error_child(const gd_error *parent);

/* the start of the steady-state window of case c, s: output.steady_state_from, or half the
   duration when it is auto. The one rule of simulate's summary and Poincaré section, the
   sweeps, analyze and the Lyapunov window */
static inline double gdi_steady_from(const gd_case *c) {
  return GD_IS_AUTO(c->output.steady_state_from) ? 0.5 * c->solver.duration
                                                 : c->output.steady_state_from;
}

/* true if case c's drive torque has a ripple, T_f (1 - cos phi) with T_f > 0 and the phase
   omega t (omega > 0) or n theta1 (drive.ripple_order n > 0): the condition of the drive
   strobe (gd_case_strobe) */
static inline bool gdi_has_ripple(const gd_case *c) {
  return c->drive.law == GD_DRIVE_RIPPLE && c->drive.floating_torque > 0 &&
         (c->drive.frequency > 0 || c->drive.ripple_order > 0);
}

/* true if the Lyapunov copies of case c each run the load law (closed loop) rather than
   share the reference's T2(t): a law that does not switch (constant, pi, quadratic: T2 is a
   function of the state) or the relay under Filippov's sliding, whose sliding mode is a
   constraint of the motion (doc/analysis.md "Largest Lyapunov exponent") */
static inline bool gdi_lyap_closed(const gd_case *c) {
  return c->load.law != GD_LOAD_RELAY ||
         (c->load.sliding == GD_SLIDING_FILIPPOV && c->load.hysteresis_ratio == 0.0);
}

/* the drive ripple's angle period in gear 1's absolute angle, 2 pi / n, when its phase is
   n theta1 (drive.ripple_order n > 0); 0 when it is omega t or there is none */
static inline double gdi_ripple_angle(const gd_case *c) {
  return gdi_has_ripple(c) && c->drive.ripple_order > 0 ? 2.0 * M_PI / c->drive.ripple_order
                                                         : 0.0;
}

/* s, the drive ripple's period: 2 pi / omega, or for a ripple of order n the period at the
   initial speed, 1 / (n f1); NaN without a ripple */
double gdi_ripple_period(const gd_case *c);

/* the drive torque's table of model m (drive.law table; n = 0 otherwise): times, torques */
void gdi_model_drive_table(const gd_model *m, const double **t, const double **T, size_t *n);

/* linear interpolation in a table (t strictly increasing, n >= 2) at x, its end values held
   outside; hint (nullable) is the interval of the last call, tried first */
static inline double gdi_table_linear(const double *t, const double *y, size_t n, double x,
                                      size_t *hint) {
  if (!(x > t[0])) return y[0];
  if (!(x < t[n - 1])) return y[n - 1];
  size_t i = hint ? *hint : 0;
  if (!(i + 1 < n && t[i] <= x && x < t[i + 1])) {
    if (i + 2 < n && t[i + 1] <= x && x < t[i + 2]) {
      i++;
    } else {
      size_t lo = 0, hi = n - 1; /* t[lo] <= x < t[hi] */
      while (hi - lo > 1) {
        size_t mid = lo + (hi - lo) / 2;
        if (t[mid] <= x) lo = mid;
        else hi = mid;
      }
      i = lo;
    }
  }
  if (hint) *hint = i;
  return y[i] + (y[i + 1] - y[i]) * ((x - t[i]) / (t[i + 1] - t[i]));
}

/* make GSL return error codes instead of aborting. GSL's handler is process-wide: the library
   switches it off and never restores it, because a save/restore pair races between threads
   (each thread may run its own simulation, table build or analysis) */
void gdi_gsl_errors_off(void);

/* the index where s stops being UTF-8 text without control bytes (tab, LF, CR allowed), len
   if it never does: every YAML text is checked with it before libfyaml sees it (schema.c) */
size_t gdi_text_check(const char *s, size_t len);

/* the first line (1-based) of YAML text s[0..len) whose first token, after indentation and
   block-sequence dashes, is an explicit mapping key '?' and which holds a tab; 0 if none.
   libfyaml 0.7 crashes destroying its parser after such text (a tab after the key's colon),
   so it never reaches it; a case file's keys are plain names indented with spaces */
int gdi_yaml_unsafe_line(const char *s, size_t len);

/* test hook of the Newmark step's acceptance by a bound (sim.c): with on, the exact test by
   differences decides every step that the bound could, and counts[] receives (then resets),
   since the last call: the exact tests made, those the bound would have accepted, those it
   would have accepted wrongly (remainder above the tolerance), and those where the bound was
   below the remainder. Off: the bound decides first (the default) */
int gdi_sim_exact_test(gd_sim *s, int on, unsigned long long counts[4]);

/* the interpolant of gd_mesh_stiffness (mesh.c), for the simulation's inline k_m table: *k
   the n + 1 node values (k[n] = k[0]) at theta1 = i period / n, and, when the interpolant is
   the periodic cubic spline (return 1), *k2 its n + 1 second derivatives there; linear
   (return 0): *k2 = NULL. The arrays live as long as the mesh */
int gdi_mesh_interpolant(const gd_mesh *m, const double **k, const double **k2);

/* two versions of a hot function chosen at load time (GCC's function multiversioning, an
   ifunc): x86-64-v4 (AVX-512) and the baseline; they must compute the same bits (lane-wise
   IEEE operations with -ffp-contract=off, sums in a fixed order). -DGD_NO_CLONES: baseline
   only */
#if defined(__x86_64__) && defined(__linux__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(GD_NO_CLONES)
#define GD_HOT_CLONES __attribute__((target_clones("arch=x86-64-v4", "default")))
#else
#define GD_HOT_CLONES
#endif

/* the rigid-rolling rates of case c (rad/s): w[0] = 2 pi gd_case_speed_hz(c), w[1] =
   -w[0] z1/z2, so that rb1 w1 + rb2 w2 = 0. The one rule for the sim's reference rates and
   for a sweep chain that carries a state to a case of another speed (model.c) */
void gdi_rigid_speeds(const gd_case *c, double w[2]);

/* the index of the other of the two speed keys (drive.initial_speed_hz, _rpm) when key is one
   of them, else -1 */
int gdi_case_speed_partner(int key);

/* the bore radius of gear i (0 or 1) of case c: gearN.bore_radius, or GDI_BORE_AUTO_FRACTION
   of the root radius when auto (geometry.c) */
#define GDI_BORE_AUTO_FRACTION 0.4
double gdi_gear_bore_radius(const gd_case *c, int i);

/* the mesh vector V of case c with geometry g (p = V.q - e; doc/theory.md §2): the one
   formula for the model and for a sweep chain that carries a state to another geometry */
void gdi_mesh_vector(const gd_case *c, const gd_geometry *g, double v[GD_NDOF]);

/* the static transmission error e = e_m + e_r sin(n theta1) of case c at gear 1's absolute
   angle theta1, and its rate for the rate dtheta1 (doc/theory.md §2); a reference evaluation
   outside the step, which has its own phase tables */
void gdi_ste_at(const gd_case *c, double theta1, double dtheta1, double *e, double *de);

/* an input table of a case (case_tables.c): the file's name for messages, the key that names
   it, the exact header and the two columns' names */
typedef struct gdi_csv_pairs_spec {
  const char *name, *key, *header, *x, *y;
  int arrays; /* the table came as arrays (gd_inputs): name is "mesh table (arrays)" or the
                 like, and a place is "NAME, row i" (row i 0-based) instead of FILE:LINE */
} gdi_csv_pairs_spec;

/* the file key (mesh.table, drive.table) of a table that came as arrays, in the model's case */
#define GDI_ARRAYS_NAME "(arrays)"

/* a refusal of table sp at line `line` of its file (row i is line i + 2): "FILE:LINE: key:
   what" (GD_EFORMAT), or for arrays "NAME, row LINE-2: key: what" (GD_EINVAL). The one
   wording of the checks that the file and the arrays share */
int gdi_table_fail(gd_error *err, const gdi_csv_pairs_spec *sp, size_t line, const char *what);

/* the arrays x, y of n rows of table sp (sp->arrays set) copied into *x_out, *y_out
   (malloc'd, the caller frees), each value finite: what gdi_csv_pairs_parse gives for a file
   (its further checks are the caller's, through gdi_table_fail with line = row + 2 and, for
   the number of rows, line = n + 1: the last row) */
int gdi_table_arrays(const gdi_csv_pairs_spec *sp, const double *x, const double *y, size_t n,
                     double **x_out, double **y_out, gd_error *err);

/* the callbacks of model m (model.c; all NULL for gd_model_create) */
void gdi_model_callbacks(const gd_model *m, gd_torque_fn *drive, void **drive_ctx,
                         gd_torque_fn *load, void **load_ctx);

/* the first two columns of a CSV table under sp->header as finite decimal numbers (rows after
   the header, blank lines only at the end): x, y and n (malloc'd, the caller frees), and the
   number of lines read; row i is line i + 2. GD_EFORMAT with FILE:LINE: key: what */
int gdi_csv_pairs_parse(const char *text, size_t len, const gdi_csv_pairs_spec *sp, double **x,
                        double **y, size_t *n, size_t *lines, gd_error *err);

/* the whole file named by the value file of case key key, relative to the case file's
   directory: buf (malloc'd) and len, its path in path[path_size] */
int gdi_case_file_read(const gd_case *c, const char *key, const char *file, char **buf,
                       size_t *len, char *path, size_t path_size, gd_error *err);

/* OUTDIR's series `which` ("timeseries" or "poincare") read chunk_rows rows at a time (HDF5
   hyperslabs, CSV line by line; series.c), only the columns cols[0..ncols-1]. The file is
   checked as gd_series_read_columns checks it (every HDF5 dataset present and of one length
   at open, every CSV number of a row as the row is read). Each next gives chunk->n rows
   (0 at the end) from row *row0 (nullable), chunk->col[c] borrowed until the next call and
   NULL for the columns not asked for. */
typedef struct gdi_series_chunks gdi_series_chunks;
int gdi_series_chunks_open(const char *outdir, const char *which, const int *cols, size_t ncols,
                           size_t chunk_rows, gdi_series_chunks **out, gd_error *err);
int gdi_series_chunks_next(gdi_series_chunks *r, gd_series *chunk, size_t *row0,
                           gd_error *err);
void gdi_series_chunks_close(gdi_series_chunks *r);

/* gd_impacts_compute on rows given in pieces (regime.c): begin with the first and last
   sample times, add the rows in order, finish; the same numbers as the one call */
typedef struct gdi_impacts_acc {
  gd_impacts *out;
  double b, period, mesh_cycles, start, end, pe, ta, pa, t_open, t_back;
  size_t periods, j, seps;
  int worst;
  bool skipping, have_prev;
} gdi_impacts_acc;
int gdi_impacts_begin(gdi_impacts_acc *a, double b, double t0, double period,
                      double mesh_cycles, double t_first, double t_last, gd_impacts *out,
                      gd_error *err);
void gdi_impacts_add(gdi_impacts_acc *a, const double *t, const double *p, size_t n);
void gdi_impacts_finish(gdi_impacts_acc *a);

/* the most samples one spectrum of analyze takes: a longer window is cut into the fewest
   equal segments of at most this many, whose spectra are averaged (analyze.c) */
#define GDI_SPECTRUM_SEGMENT ((size_t)1 << 20)

/* rows given in order, in chunks, resampled on the grid from + k h, k < m (resample.c): each
   grid point's values, the cubic splines of the rows at min(from + k h, t_last), go to the
   sink in order of k as soon as the rows around them are in; the same values as one spline
   over all n_rows rows (to rounding), in memory bounded by a chunk. */
enum { GDI_RESAMPLE_MAX = 2 };
typedef int (*gdi_resample_sink)(void *user, size_t k, const double *v, gd_error *err);
typedef struct gdi_resampler {
  int nv;                  /* values per row */
  double from, h, t_last;  /* the grid; the last row's time */
  size_t m, k;             /* grid points; the next one to give */
  size_t n_rows, rows;     /* the series' rows; those given so far */
  double *t, *v[GDI_RESAMPLE_MAX];  /* the buffered rows */
  size_t n, cap;
} gdi_resampler;
int gdi_resampler_init(gdi_resampler *rs, int nv, double from, double h, size_t m,
                       double t_last, size_t n_rows, gd_error *err);
/* the next n rows: t[i] and the values v[j][i], j < nv; a sink's failure is returned */
int gdi_resampler_add(gdi_resampler *rs, const double *t, const double *const *v, size_t n,
                      gdi_resample_sink sink, void *user, gd_error *err);
void gdi_resampler_free(gdi_resampler *rs);

/* gd_order_spectrum over `revs` revolutions from theta_start, n_out samples: theta[0] <=
   theta_start and theta[n - 1] >= theta_start + revs 2 pi (up to the last sample) */
int gdi_order_spectrum_at(const double *theta, const double *x, size_t n, double theta_start,
                          double revs, size_t n_out, gd_spectrum *out, gd_error *err);

#define GD_FAIL(err, code, ...) return gdi_fail((err), (code), __VA_ARGS__)

#endif
