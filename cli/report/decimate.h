/* SPDX-License-Identifier: GPL-3.0-or-later */
/* decimate.h: the report's pure figure helpers (no PLplot): display units, axis ranges, and
   the decimation of series and trajectories to what a figure of so many pixels can show */
#ifndef GEARDYN_CLI_REPORT_DECIMATE_H_
#define GEARDYN_CLI_REPORT_DECIMATE_H_

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

/* a display unit: plotted value = (SI value - offset) * factor, shown as "[label]" */
typedef struct plot_unit {
  double factor;
  char label[32];
} plot_unit;

/* pick an SI prefix for values of unit si_unit ("m", "m/s", "rad", "rad/s", "N/m", ...)
   whose magnitude reaches maxabs, so that tick labels read between 1 and 1000 */
plot_unit plot_unit_for(const char *si_unit, double maxabs);

/* range of v[i0..i1) (finite values only) in display units, widened by 5 % each side;
   a constant series gets a symmetric band around its value */
void plot_range(const double *v, size_t i0, size_t i1, plot_unit u, double off, double *lo,
                double *hi);

/* min/max decimation of a time-ordered series for a display `columns` pixels wide over
   [xmin, xmax]: per column the extreme points in index order, so that no peak is lost.
   xo, yo hold 2*columns values; returns how many were written. */
size_t plot_decimate_minmax(size_t n, const double *x, const double *y, double xmin, double xmax,
                            size_t columns, double *xo, double *yo);

/* plot_decimate_minmax over rows given in pieces: begin with the window and the columns,
   add the rows in their order (split anywhere, a pixel column's rows across pieces too),
   end: xo, yo (2 * columns each) then hold what the one call writes, bit for bit, and end
   returns its count. The rows before and after the window may be given or left out. */
typedef struct plot_envelope {
  double xmin, xmax, w, edge;  /* window, column width, right edge of column c */
  size_t columns, c;           /* columns, the current one */
  bool started, stopped;       /* past the rows left of the window; past its right end */
  bool have;                   /* column c holds a row */
  size_t k;                    /* rows added so far (their index) */
  size_t kmin, kmax;           /* index of column c's least and largest value */
  double xlo, ylo, xhi, yhi;   /* those rows */
  double *xo, *yo;
  size_t m;                    /* entries written */
} plot_envelope;
void plot_envelope_begin(plot_envelope *e, double xmin, double xmax, size_t columns, double *xo,
                         double *yo);
void plot_envelope_add(plot_envelope *e, size_t n, const double *x, const double *y);
size_t plot_envelope_end(plot_envelope *e);

/* per pixel column the largest value of a series sampled every dx from x = 0 (a spectrum's
   envelope: no line is lost) over [0, xmax] in `columns` columns; the x of each column's
   largest value into xo, the value into yo (columns entries each); returns how many */
size_t plot_decimate_max(size_t n, double dx, const double *y, double xmax, size_t columns,
                         double *xo, double *yo);

/* ---- decimation of a trajectory drawn as a line (phase portraits) or as dots ----

   The window [xmin, xmax] x [ymin, ymax] is cut into nx x ny cells (two per pixel, say).
   Walking the trajectory, a point is kept only when it enters a new cell; the segment from
   the previous kept point to it is drawn only if it adds something: it is dropped when
   depth segments between the same two cells were drawn already, or when every cell it
   passes through lies on depth segments drawn already (a limit cycle retraced thousands of
   times, or the inside of a region the trajectory has filled, then costs only the cells it
   covers; depth > 1 keeps the darkening of thin antialiased lines that overlap).
   The polyline is broken where a segment is dropped. Every original point lies in a cell
   that a kept segment passes through, i.e. within one cell of the figure drawn; segments
   outside the window (clipped anyway) are dropped. Non-finite points break the line. A
   degenerate axis (xmax <= xmin, or a bound not finite) has a single cell. */
typedef struct plot_path {
  double xmin, ymin, sx, sy;   /* cell (floor((x - xmin) sx), floor((y - ymin) sy)) */
  int nx, ny;
  int depth;                   /* how many kept segments a cell needs to count as covered */
  uint8_t *cover;              /* nx * ny counts (up to depth) of kept segments per cell */
  uint64_t *pairs;             /* open-addressing set of kept cell pairs (0: empty slot) */
  uint8_t *paircount;          /* per slot, how many kept segments join that pair */
  size_t nslots, npairs;
  /* the walk, resumable across calls */
  size_t i;                    /* next input point */
  bool done;                   /* every point consumed and the last run written */
  bool have;                   /* a stretch of finite points is under way */
  bool moved;                  /* the stretch has left its first cell */
  bool open;                   /* the pending point ends the run written last */
  bool cin;                    /* the current cell lies in the window */
  int ci, cj;                  /* the current cell */
  double px, py;               /* pending point: the first one in the current cell */
  double lx, ly;               /* the stretch's last point */
} plot_path;

/* set up p for a window and grid (nx, ny >= 1), depth (1 ... 255) and a trajectory of about
   npoints points (sizes the set of cell pairs, capped); 0, or -1 when out of memory */
int plot_path_init(plot_path *p, double xmin, double xmax, double ymin, double ymax, int nx,
                   int ny, int depth, size_t npoints);
void plot_path_free(plot_path *p);

/* continue the line decimation of x[0..n), y[0..n) (the same arrays at every call) from
   point p->i, writing at most cap (>= 4) entries to xo, yo: runs of points separated by
   one NAN entry (in both); a run left open at the end of a call starts the next call's
   output again, so that drawing each call's runs keeps the line connected. Returns the
   entries written; call again until p->done. */
size_t plot_path_decimate(plot_path *p, size_t n, const double *x, const double *y, double *xo,
                          double *yo, size_t cap);

/* dots: of x[0..n), y[0..n) keep the points whose cell holds fewer than depth dots kept
   before (by this p, across calls); points outside the window are kept, non-finite ones
   dropped. xo, yo hold n values; returns how many were written. */
size_t plot_path_points(plot_path *p, size_t n, const double *x, const double *y, double *xo,
                        double *yo);

#endif
