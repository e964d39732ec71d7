/* SPDX-License-Identifier: GPL-3.0-or-later */
/* plot.h: small PLplot helpers of the report (figures, axes with units, series, legends) */
#ifndef GEARDYN_CLI_PLOT_H_
#define GEARDYN_CLI_PLOT_H_

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include <cJSON.h>

/* colours of the report, cmap0 indices set up by plot_figure */
enum plot_colour {
  PLOT_WHITE = 0,
  PLOT_BLACK,
  PLOT_DARKBLUE,
  PLOT_LIGHTBLUE,
  PLOT_RED,
  PLOT_GREY,
  PLOT_ORANGE,
  PLOT_GREEN,
  PLOT_GRID,     /* light grey grid lines */
  PLOT_SHADE,    /* pale band behind data (pairs in contact, steady window) */
  PLOT_PURPLE,
  PLOT_NCOLOURS
};

/* a display unit: plotted value = (SI value - offset) * factor, shown as "[label]" */
typedef struct plot_unit {
  double factor;
  char label[32];
} plot_unit;

/* pick an SI prefix for values of unit si_unit ("m", "m/s", "rad", "rad/s", "N/m", ...)
   whose magnitude reaches maxabs, so that tick labels read between 1 and 1000 */
plot_unit plot_unit_for(const char *si_unit, double maxabs);

/* draws the content of one figure; called once per output format */
typedef void (*plot_draw_fn)(void *ctx);

/* write BASE.png (width x height pixels, pngcairo) and BASE.svg (svgcairo) by running draw
   once for each; each file is written under a temporary name and renamed, so a reader never
   sees half a figure. Returns 0, or -1 with a message in msg. Never prints to stdout. */
int plot_figure(const char *base, int width, int height, plot_draw_fn draw, void *ctx, char *msg,
                size_t msgsz);

/* true while the figure being drawn is the vector (SVG) one */
bool plot_is_vector(void);

/* viewport of panel (row, col) in a rows x cols grid of the page, leaving room for the
   axis labels and for a page title above the panels */
void plot_panel(int row, int col, int rows, int cols);

/* one axes frame: window, grid, box, numeric labels, axis labels and title */
typedef struct plot_axes {
  double xmin, xmax, ymin, ymax;  /* window, in display units */
  const char *xlabel, *ylabel, *title;
} plot_axes;
void plot_axes_draw(const plot_axes *ax);

/* a title over the whole page */
void plot_page_title(const char *title);

/* a polyline of n points, each coordinate mapped (v - off) * factor; converted in chunks,
   so it allocates nothing */
void plot_line(size_t n, const double *x, plot_unit ux, double xoff, const double *y,
               plot_unit uy, double yoff, int colour, double width);

/* n dots (filled circles of the given size, 1 = default) */
void plot_points(size_t n, const double *x, plot_unit ux, double xoff, const double *y,
                 plot_unit uy, double yoff, int colour, double size);

/* vertical stems from y = base to each point (a line spectrum) */
void plot_stems(size_t n, const double *x, const double *y, double base, int colour,
                double width);

/* a filled rectangle in display coordinates (bands behind the data) */
void plot_rect(double x0, double x1, double y0, double y1, int colour);

/* legend in a corner of the current panel (corner 0 top right, 1 top left, 2 bottom right,
   3 bottom left); kind 0 = line, 1 = dots, 2 = filled box */
typedef struct plot_legend_entry {
  const char *text;
  int colour;
  int kind;
} plot_legend_entry;
void plot_legend(size_t n, const plot_legend_entry *e, int corner);

/* text at a fraction (fx, fy) of the current panel's window, left-justified */
void plot_note(double fx, double fy, const char *text);

/* min/max decimation of a time-ordered series for a display `columns` pixels wide over
   [xmin, xmax]: per column the extreme points in index order, so that no peak is lost.
   xo, yo hold 2*columns values; returns how many were written. */
size_t plot_decimate_minmax(size_t n, const double *x, const double *y, double xmin, double xmax,
                            size_t columns, double *xo, double *yo);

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

/* draw the runs of n entries (as plot_path_decimate writes them) as polylines */
void plot_runs(size_t n, const double *x, plot_unit ux, double xoff, const double *y,
               plot_unit uy, double yoff, int colour, double width);

/* range of v[i0..i1) (finite values only) in display units, widened by 5 % each side;
   a constant series gets a symmetric band around its value */
void plot_range(const double *v, size_t i0, size_t i1, plot_unit u, double off, double *lo,
                double *hi);

/* ---- report page (cli/report_html.c) ---- */

/* one figure of a case: file base name (without extension) and a one-line caption */
typedef struct report_figure {
  char name[64];
  char caption[256];
} report_figure;

enum { REPORT_MAX_FIGURES = 24, REPORT_MAX_NOTES = 16 };

/* everything the page shows for one OUTDIR */
typedef struct report_case {
  char name[128];        /* the OUTDIR's base name, also the figure sub-directory */
  char outdir[1024];     /* as given on the command line */
  char figdir[1100];     /* figures, relative to the report directory */
  cJSON *summary;        /* summary.json (owned) */
  cJSON *analysis;       /* analysis.json or NULL (owned) */
  cJSON *derived;        /* values the report computes itself (owned) */
  const cJSON *paper;    /* this case's list in the paper-values file, or NULL (borrowed) */
  report_figure figures[REPORT_MAX_FIGURES];
  int nfigures;
  char notes[REPORT_MAX_NOTES][256]; /* figures skipped and why */
  int nnotes;
} report_case;

/* write REPORTDIR/index.html (atomically) for n cases; paper_source names the paper-values
   file used ("" if none). Returns 0, or -1 with a message in msg. */
int report_html_write(const char *reportdir, const report_case *cases, int n,
                      const char *paper_source, char *msg, size_t msgsz);

/* write s to f with &, <, > and " as HTML entities */
void report_html_text(FILE *f, const char *s);

/* the node a JSON pointer (RFC 6901, "/a/0/b") names in root; NULL if absent */
const cJSON *report_json_pointer(const cJSON *root, const char *ptr);

/* the value a paper-values pointer names: "summary.json#/a/b", "analysis.json#/a",
   "report#/a" or a bare "/a/b" (summary.json); NULL if absent */
const cJSON *report_lookup(const report_case *rc, const char *key);

#endif
