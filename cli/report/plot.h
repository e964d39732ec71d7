/* SPDX-License-Identifier: GPL-3.0-or-later */
/* plot.h: small PLplot helpers of the report (figures, axes with units, series, legends) */
#ifndef GEARDYN_CLI_PLOT_H_
#define GEARDYN_CLI_PLOT_H_

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "decimate.h"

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
  PLOT_SLIDE,    /* pale band behind the load torque while the relay slides (Filippov) */
  PLOT_NCOLOURS
};

/* draws the content of one figure; called once per output format */
typedef void (*plot_draw_fn)(void *ctx);

/* write BASE.png (width x height pixels, pngcairo) and BASE.svg (svgcairo) by running draw
   once for each; each file is written under a temporary name and renamed, so a reader never
   sees half a figure. Returns 0, or -1 with a message in msg. Never prints to stdout. */
int plot_figure(const char *base, int width, int height, plot_draw_fn draw, void *ctx, char *msg,
                size_t msgsz);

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

/* the same polyline in strokes of `stroke` segments (>= 1), consecutive strokes sharing
   their end point: cairo's scan conversion of one stroke grows with the edges it holds at
   once, so a dense trajectory of long segments rasterises several times faster in short
   strokes (where a stroke crosses itself it covers a pixel once; separate strokes
   accumulate there) */
void plot_line_strokes(size_t n, const double *x, plot_unit ux, double xoff, const double *y,
                       plot_unit uy, double yoff, int colour, double width, size_t stroke);

/* the stroke length of the phase portraits' trajectories */
enum { PLOT_TRAJECTORY_STROKE = 32 };

/* plot_line_strokes over points given in pieces: begin with the mapping, the colour, the
   width and the stroke (1 ... PLOT_STROKE_MAX), add the points in order (split anywhere),
   end: the same strokes, so the same PLplot calls, as the one call on all the points, the
   line unbroken across the pieces */
enum { PLOT_STROKE_MAX = 256 };
typedef struct plot_stroker {
  plot_unit ux, uy;
  double xoff, yoff, width;
  int colour;
  size_t stroke, m;     /* segments per stroke; points held */
  double x[PLOT_STROKE_MAX + 1], y[PLOT_STROKE_MAX + 1];
} plot_stroker;
void plot_stroker_begin(plot_stroker *s, plot_unit ux, double xoff, plot_unit uy, double yoff,
                        int colour, double width, size_t stroke);
void plot_stroker_add(plot_stroker *s, size_t n, const double *x, const double *y);
void plot_stroker_end(plot_stroker *s);

/* n dots (filled circles of the given size, 1 = default) */
void plot_points(size_t n, const double *x, plot_unit ux, double xoff, const double *y,
                 plot_unit uy, double yoff, int colour, double size);

/* vertical stems from y = base to each point (a line spectrum) */
void plot_stems(size_t n, const double *x, const double *y, double base, int colour,
                double width);

/* a filled rectangle in display coordinates (bands behind the data) */
void plot_rect(double x0, double x1, double y0, double y1, int colour);

/* legend in a corner of the current panel (corner 0 top right, 1 top left, 2 bottom right,
   3 bottom left); kind 0 = line, 1 = dots, 2 = filled box, 3 = line with a dot (a series
   drawn as a line through marked points), 4 = a marker whose PLplot symbol (plpoin's code)
   is style; style: PLplot's line style (pllsty) of kinds 0 and 3, 0 or 1 solid */
typedef struct plot_legend_entry {
  const char *text;
  int colour;
  int kind;
  int style;
} plot_legend_entry;
void plot_legend(size_t n, const plot_legend_entry *e, int corner);

/* the height of a legend of n entries in a top or bottom corner, from the panel's edge, as a
   fraction of the current panel (room to leave free of data above or below) */
double plot_legend_height(size_t n);

/* text at a fraction (fx, fy) of the current panel's window, left-justified */
void plot_note(double fx, double fy, const char *text);

/* draw the runs of n entries (as plot_path_decimate writes them) as polylines */
void plot_runs(size_t n, const double *x, plot_unit ux, double xoff, const double *y,
               plot_unit uy, double yoff, int colour, double width);

/* ---- a raster layer of one colour (a trajectory of millions of segments) ----

   plot_layer_render runs draw in a page of width x height pixels of its own (PLplot's
   memcairo device: cairo's image rasteriser, as pngcairo's, on white) and keeps, per pixel,
   the opacity a of the one colour the drawing uses (recovered from the pixel's value
   v = 255 - a (255 - c) in the channel of the colour farthest from white); nothing of the
   drawing is retained but those width x height bytes. plot_layer_draw composites the layer
   onto the current page (of the same size) as an image of that colour with opacity a per
   pixel, each image cell on its pixel: the pixels come out as the drawing would have made
   them on the page, to the rounding of the 8-bit opacity, while an SVG holds one image
   instead of every segment. */
typedef struct plot_layer {
  int width, height;
  int colour;         /* the drawing's colour (enum plot_colour) */
  uint8_t *alpha;     /* width x height opacities, row 0 at the top of the page */
} plot_layer;

/* 0, or -1 with a message in msg (out of memory, PLplot could not open a stream) */
int plot_layer_render(plot_layer *layer, int width, int height, int colour, plot_draw_fn draw,
                      void *ctx, char *msg, size_t msgsz);
void plot_layer_draw(const plot_layer *layer);
void plot_layer_free(plot_layer *layer);

#endif
