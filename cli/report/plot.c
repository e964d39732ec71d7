/* SPDX-License-Identifier: GPL-3.0-or-later */
/* plot.c: PLplot helpers of the report: cairo PNG/SVG figures, unit prefixes, series, legends */
#define _POSIX_C_SOURCE 200809L
#include "plot.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <plplot.h>

/* text size relative to PLplot's default, for every label of the report */
#define TEXT_SCALE 0.62

/* ---- figures ---- */

/* the report's palette in cmap0 */
static void set_palette(void) {
  static const int rgb[PLOT_NCOLOURS][3] = {
      [PLOT_WHITE] = {255, 255, 255},    [PLOT_BLACK] = {0, 0, 0},
      [PLOT_DARKBLUE] = {16, 42, 140},   [PLOT_LIGHTBLUE] = {92, 182, 255},
      [PLOT_RED] = {200, 30, 30},        [PLOT_GREY] = {110, 110, 110},
      [PLOT_ORANGE] = {230, 130, 0},     [PLOT_GREEN] = {20, 140, 60},
      [PLOT_GRID] = {222, 222, 222},     [PLOT_SHADE] = {255, 236, 200},
      [PLOT_PURPLE] = {130, 50, 160},    [PLOT_SLIDE] = {200, 232, 200},
  };
  plscmap0n(16);
  for (int i = 0; i < PLOT_NCOLOURS; i++) plscol0a(i, rgb[i][0], rgb[i][1], rgb[i][2], 1.0);
}

/* on the new stream whose device is set: the report's background, palette and text sizes,
   one page drawn by draw, the stream ended */
static void run_page(plot_draw_fn draw, void *ctx) {
  plscolbg(255, 255, 255);
  set_palette();
  plinit();
  pladv(0);
  /* character height for a 1200-pixel-wide page (PLplot's default reads too large) */
  plschr(0.0, TEXT_SCALE);
  plssym(0.0, 1.0);
  draw(ctx);
  plend1();
}

/* draw one figure with device dev into path; 0 or -1 */
static int draw_one(const char *dev, const char *path, int width, int height, plot_draw_fn draw,
                    void *ctx, char *msg, size_t msgsz) {
  char geometry[64];
  snprintf(geometry, sizeof geometry, "%dx%d", width, height);
  PLINT strm = 0;
  plmkstrm(&strm);
  if (strm < 0) {
    snprintf(msg, msgsz, "PLplot could not open a new stream");
    return -1;
  }
  plsdev(dev);
  plsfnam(path);
  plsetopt("geometry", geometry);
  run_page(draw, ctx);
  struct stat st;
  if (stat(path, &st) != 0 || st.st_size == 0) {
    snprintf(msg, msgsz, "%s: PLplot (%s) wrote no figure", path, dev);
    return -1;
  }
  return 0;
}

int plot_figure(const char *base, int width, int height, plot_draw_fn draw, void *ctx, char *msg,
                size_t msgsz) {
  static const char *const devs[2] = {"pngcairo", "svgcairo"};
  static const char *const exts[2] = {"png", "svg"};
  for (int k = 0; k < 2; k++) {
    char tmp[2048], final[2048];
    int n1 = snprintf(final, sizeof final, "%s.%s", base, exts[k]);
    int n2 = snprintf(tmp, sizeof tmp, "%s.tmp-%ld.%s", base, (long)getpid(), exts[k]);
    if (n1 < 0 || n2 < 0 || (size_t)n1 >= sizeof final || (size_t)n2 >= sizeof tmp) {
      snprintf(msg, msgsz, "%s: path too long", base);
      return -1;
    }
    if (draw_one(devs[k], tmp, width, height, draw, ctx, msg, msgsz) != 0) {
      remove(tmp);
      return -1;
    }
    if (rename(tmp, final) != 0) {
      snprintf(msg, msgsz, "%s: %s", final, strerror(errno));
      remove(tmp);
      return -1;
    }
  }
  return 0;
}

/* ---- panels and axes ---- */

void plot_panel(int row, int col, int rows, int cols) {
  /* page margins in normalised device coordinates: left for the y label, top for the title */
  const double left = 0.08, right = 0.975, top = 0.905, bottom = 0.075;
  const double gapx = cols > 1 ? 0.08 : 0.0, gapy = rows > 1 ? 0.06 : 0.0;
  double w = (right - left - (cols - 1) * gapx) / cols;
  double h = (top - bottom - (rows - 1) * gapy) / rows;
  double x0 = left + col * (w + gapx);
  double y1 = top - row * (h + gapy);
  plvpor(x0, x0 + w, y1 - h, y1);
}

void plot_axes_draw(const plot_axes *ax) {
  double xmin = ax->xmin, xmax = ax->xmax, ymin = ax->ymin, ymax = ax->ymax;
  if (!(xmax > xmin)) xmax = xmin + 1.0;
  if (!(ymax > ymin)) ymax = ymin + 1.0;
  plwind(xmin, xmax, ymin, ymax);
  /* light grid first, then the black frame with ticks and numbers over it */
  plcol0(PLOT_GRID);
  plwidth(0.8);
  plbox("g", 0.0, 0, "g", 0.0, 0);
  plcol0(PLOT_BLACK);
  plwidth(1.0);
  /* fixed-point numbers with at most 5 digits, never "x10^n" beside the axis */
  plsxax(5, 0);
  plsyax(5, 0);
  double xspan = xmax - xmin, xmag = fmax(fabs(xmin), fabs(xmax));
  if (xmag > 100.0 * xspan) {
    /* a zoom far from 0 (99.97 .. 100 s): PLplot's own precision prints neighbouring ticks
       alike (99.98, 99.98), so the x numbers get the decimals of a tick about a fifth of the
       span, and the digits to hold them */
    int dec = (int)-floor(log10(xspan / 5.0));
    if (dec < 0) dec = 0;
    plsxax(dec + (int)floor(log10(xmag)) + 2, 0);
    plprec(1, dec);
    plbox("bcnst", 0.0, 0, "", 0.0, 0);
    plprec(0, 0);
    plbox("", 0.0, 0, "bcnstv", 0.0, 0);
  } else {
    plbox("bcnst", 0.0, 0, "bcnstv", 0.0, 0);
  }
  if (ax->xlabel) plmtex("b", 2.8, 0.5, 0.5, ax->xlabel);
  if (ax->ylabel) plmtex("l", 5.0, 0.5, 0.5, ax->ylabel);
  if (ax->title) plmtex("t", 0.7, 0.0, 0.0, ax->title);
}

void plot_page_title(const char *title) {
  plvpor(0.0, 1.0, 0.0, 1.0);
  plwind(0.0, 1.0, 0.0, 1.0);
  plcol0(PLOT_BLACK);
  plschr(0.0, 1.3 * TEXT_SCALE);
  plptex(0.5, 0.962, 1.0, 0.0, 0.5, title);
  plschr(0.0, TEXT_SCALE);
}

/* ---- series ---- */

enum { CHUNK = 4096 };

void plot_line(size_t n, const double *x, plot_unit ux, double xoff, const double *y,
               plot_unit uy, double yoff, int colour, double width) {
  PLFLT bx[CHUNK], by[CHUNK];
  plcol0(colour);
  plwidth(width);
  /* consecutive chunks share their end point so that the line stays unbroken */
  size_t i = 0;
  while (i + 1 < n) {
    size_t m = n - i < CHUNK ? n - i : CHUNK;
    for (size_t k = 0; k < m; k++) {
      bx[k] = (x[i + k] - xoff) * ux.factor;
      by[k] = (y[i + k] - yoff) * uy.factor;
    }
    plline((PLINT)m, bx, by);
    i += m - 1;
  }
  plwidth(1.0);
  plcol0(PLOT_BLACK);
}

void plot_line_strokes(size_t n, const double *x, plot_unit ux, double xoff, const double *y,
                       plot_unit uy, double yoff, int colour, double width, size_t stroke) {
  if (stroke < 1) stroke = 1;
  for (size_t i = 0; i + 1 < n; i += stroke) {
    size_t m = n - i < stroke + 1 ? n - i : stroke + 1;
    plot_line(m, x + i, ux, xoff, y + i, uy, yoff, colour, width);
  }
}

void plot_stroker_begin(plot_stroker *s, plot_unit ux, double xoff, plot_unit uy, double yoff,
                        int colour, double width, size_t stroke) {
  s->ux = ux;
  s->uy = uy;
  s->xoff = xoff;
  s->yoff = yoff;
  s->colour = colour;
  s->width = width;
  s->stroke = stroke < 1 ? 1 : (stroke > PLOT_STROKE_MAX ? PLOT_STROKE_MAX : stroke);
  s->m = 0;
}

/* a full stroke drawn, its last point the next stroke's first */
void plot_stroker_add(plot_stroker *s, size_t n, const double *x, const double *y) {
  for (size_t k = 0; k < n; k++) {
    s->x[s->m] = x[k];
    s->y[s->m] = y[k];
    if (++s->m == s->stroke + 1) {
      plot_line(s->m, s->x, s->ux, s->xoff, s->y, s->uy, s->yoff, s->colour, s->width);
      s->x[0] = s->x[s->stroke];
      s->y[0] = s->y[s->stroke];
      s->m = 1;
    }
  }
}

void plot_stroker_end(plot_stroker *s) {
  if (s->m >= 2) plot_line(s->m, s->x, s->ux, s->xoff, s->y, s->uy, s->yoff, s->colour, s->width);
  s->m = 0;
}

void plot_points(size_t n, const double *x, plot_unit ux, double xoff, const double *y,
                 plot_unit uy, double yoff, int colour, double size) {
  PLFLT bx[CHUNK], by[CHUNK];
  plcol0(colour);
  plssym(0.0, size);
  for (size_t i = 0; i < n; i += CHUNK) {
    size_t m = n - i < CHUNK ? n - i : CHUNK;
    for (size_t k = 0; k < m; k++) {
      bx[k] = (x[i + k] - xoff) * ux.factor;
      by[k] = (y[i + k] - yoff) * uy.factor;
    }
    /* a filled circle (Hershey symbol 17 in PLplot's standard set) */
    plpoin((PLINT)m, bx, by, 17);
  }
  plssym(0.0, 1.0);
  plcol0(PLOT_BLACK);
}

void plot_stems(size_t n, const double *x, const double *y, double base, int colour,
                double width) {
  plcol0(colour);
  plwidth(width);
  for (size_t i = 0; i < n; i++) {
    PLFLT sx[2] = {x[i], x[i]}, sy[2] = {base, y[i]};
    plline(2, sx, sy);
  }
  plwidth(1.0);
  plcol0(PLOT_BLACK);
}

void plot_rect(double x0, double x1, double y0, double y1, int colour) {
  PLFLT rx[4] = {x0, x1, x1, x0}, ry[4] = {y0, y0, y1, y1};
  plcol0(colour);
  plfill(4, rx, ry);
  plcol0(PLOT_BLACK);
}

/* the character height against the current viewport's height and width (fractions of
   the viewport per mm of character height) */
static void char_fractions(double *ht_h, double *ht_w) {
  PLFLT def, ht;
  plgchr(&def, &ht);
  (void)def;
  PLFLT vx0, vx1, vy0, vy1;
  plgvpd(&vx0, &vx1, &vy0, &vy1);
  PLFLT px0, px1, py0, py1;
  plgspa(&px0, &px1, &py0, &py1);
  *ht_h = ht / ((vy1 - vy0) * (py1 - py0));
  *ht_w = ht / ((vx1 - vx0) * (px1 - px0));
}

/* one legend line, in fractions of the viewport's height */
static double legend_line(void) {
  double ht_h, ht_w;
  char_fractions(&ht_h, &ht_w);
  return 1.9 * ht_h;
}

double plot_legend_height(size_t n) { return (n + 0.6) * legend_line() + 0.025; }

void plot_legend(size_t n, const plot_legend_entry *e, int corner) {
  if (n == 0) return;
  PLFLT xmin, xmax, ymin, ymax;
  plgvpw(&xmin, &xmax, &ymin, &ymax);
  /* box size from the longest text, in fractions of the window (character height in mm
     against the viewport's size in mm) */
  double ht_h, ht_w;
  char_fractions(&ht_h, &ht_w);
  double line_f = legend_line();
  size_t longest = 0;
  for (size_t i = 0; i < n; i++) {
    size_t len = strlen(e[i].text);
    if (len > longest) longest = len;
  }
  /* the symbol and the gaps in units of 0.62 character heights; the text at up to 0.72
     character heights a character (lowercase sans-serif runs 0.6-0.9), two spare */
  double char_w_f = 0.62 * ht_w;
  double box_w = 5.5 * char_w_f + (longest + 2) * 0.72 * ht_w, box_h = (n + 0.6) * line_f;
  if (box_w > 0.9) box_w = 0.9;
  double fx0 = (corner == 1 || corner == 3) ? 0.015 : 0.985 - box_w;
  double fy1 = (corner <= 1) ? 0.975 : 0.025 + box_h;
  double dx = xmax - xmin, dy = ymax - ymin;
  double bx0 = xmin + fx0 * dx, bx1 = bx0 + box_w * dx;
  double by1 = ymin + fy1 * dy, by0 = by1 - box_h * dy;
  plot_rect(bx0, bx1, by0, by1, PLOT_WHITE);
  PLFLT fx[5] = {bx0, bx1, bx1, bx0, bx0}, fy[5] = {by0, by0, by1, by1, by0};
  plcol0(PLOT_GREY);
  plline(5, fx, fy);
  for (size_t i = 0; i < n; i++) {
    double yc = by1 - (i + 0.8) * line_f * dy;
    double sx0 = bx0 + 1.0 * char_w_f * dx, sx1 = bx0 + 4.5 * char_w_f * dx;
    if (e[i].kind == 0 || e[i].kind == 3) {
      PLFLT lx[2] = {sx0, sx1}, ly[2] = {yc, yc};
      plcol0(e[i].colour);
      plwidth(2.5);
      pllsty(e[i].style > 0 ? e[i].style : 1);
      plline(2, lx, ly);
      pllsty(1);
      plwidth(1.0);
      if (e[i].kind == 3) {
        PLFLT px = 0.5 * (sx0 + sx1), py = yc;
        plssym(0.0, 1.2);
        plpoin(1, &px, &py, 17);
        plssym(0.0, 1.0);
      }
    } else if (e[i].kind == 1 || e[i].kind == 4) {
      PLFLT px = 0.5 * (sx0 + sx1), py = yc;
      plcol0(e[i].colour);
      plssym(0.0, 1.4);
      plpoin(1, &px, &py, e[i].kind == 4 ? e[i].style : 17);
      plssym(0.0, 1.0);
    } else {
      plot_rect(sx0, sx1, yc - 0.3 * line_f * dy, yc + 0.3 * line_f * dy, e[i].colour);
    }
    plcol0(PLOT_BLACK);
    plptex(bx0 + 5.5 * char_w_f * dx, yc, 1.0, 0.0, 0.0, e[i].text);
  }
  plcol0(PLOT_BLACK);
}

void plot_note(double fx, double fy, const char *text) {
  PLFLT xmin, xmax, ymin, ymax;
  plgvpw(&xmin, &xmax, &ymin, &ymax);
  plcol0(PLOT_BLACK);
  plptex(xmin + fx * (xmax - xmin), ymin + fy * (ymax - ymin), 1.0, 0.0, 0.0, text);
}

void plot_runs(size_t n, const double *x, plot_unit ux, double xoff, const double *y,
               plot_unit uy, double yoff, int colour, double width) {
  size_t a = 0;
  while (a < n) {
    size_t b = a;
    while (b < n && !isnan(x[b])) b++;
    if (b - a >= 2) plot_line(b - a, x + a, ux, xoff, y + a, uy, yoff, colour, width);
    a = b + 1;
  }
}


/* ---- raster layers ---- */

int plot_layer_render(plot_layer *layer, int width, int height, int colour, plot_draw_fn draw,
                      void *ctx, char *msg, size_t msgsz) {
  memset(layer, 0, sizeof *layer);
  size_t npx = (size_t)width * (size_t)height;
  /* memcairo draws into the caller's RGB bytes as they are: a white page */
  unsigned char *rgb = malloc(3 * npx);
  layer->alpha = malloc(npx);
  if (!rgb || !layer->alpha) {
    free(rgb);
    plot_layer_free(layer);
    snprintf(msg, msgsz, "out of memory for a %dx%d figure layer", width, height);
    return -1;
  }
  memset(rgb, 255, 3 * npx);
  PLINT prev = 0, strm = 0;
  plgstrm(&prev);
  plmkstrm(&strm);
  if (strm < 0) {
    free(rgb);
    plot_layer_free(layer);
    snprintf(msg, msgsz, "PLplot could not open a new stream");
    return -1;
  }
  plsdev("memcairo");
  plsmem(width, height, rgb);
  run_page(draw, ctx);
  plsstrm(prev);
  /* the opacity from the channel where the colour differs most from white */
  PLINT r, g, b;
  PLFLT a;
  plgcol0a(colour, &r, &g, &b, &a);
  int c[3] = {r, g, b}, k = 0;
  for (int m = 1; m < 3; m++)
    if (c[m] < c[k]) k = m;
  double range = 255.0 - c[k];
  for (size_t p = 0; p < npx; p++) {
    double op = range > 0 ? (255.0 - rgb[3 * p + (size_t)k]) / range : 0.0;
    long q = lround(255.0 * op);
    layer->alpha[p] = (uint8_t)(q < 0 ? 0 : (q > 255 ? 255 : q));
  }
  free(rgb);
  layer->width = width;
  layer->height = height;
  layer->colour = colour;
  return 0;
}

void plot_layer_draw(const plot_layer *layer) {
  if (!layer->alpha) return;
  int w = layer->width, h = layer->height;
  /* the rows and columns that hold anything */
  int i0 = w, i1 = -1, r0 = h, r1 = -1;
  for (int r = 0; r < h; r++)
    for (int i = 0; i < w; i++)
      if (layer->alpha[(size_t)r * (size_t)w + (size_t)i]) {
        if (i < i0) i0 = i;
        if (i > i1) i1 = i;
        if (r < r0) r0 = r;
        if (r > r1) r1 = r;
      }
  if (i1 < 0) return;
  int nx = i1 - i0 + 1, ny = r1 - r0 + 1;
  PLFLT **z = NULL;
  plAlloc2dGrid(&z, nx, ny);
  if (!z) return;
  /* cell (i, j) is the pixel of column i0 + i and row r1 - j (PLplot's y points up); an
     empty pixel lies below the range and is not drawn */
  for (int i = 0; i < nx; i++)
    for (int j = 0; j < ny; j++) {
      uint8_t op = layer->alpha[(size_t)(r1 - j) * (size_t)w + (size_t)(i0 + i)];
      z[i][j] = op ? (op + 0.5) / 256.0 : -1.0;
    }
  /* cmap1: the colour at opacity k / 255 in entry k */
  PLINT cr, cg, cb;
  PLFLT ca;
  plgcol0a(layer->colour, &cr, &cg, &cb, &ca);
  PLINT rr[256], gg[256], bb[256];
  PLFLT aa[256];
  for (int k = 0; k < 256; k++) {
    rr[k] = cr;
    gg[k] = cg;
    bb[k] = cb;
    aa[k] = k / 255.0;
  }
  plscmap1a(rr, gg, bb, aa, 256);
  PLFLT vx0, vx1, vy0, vy1, wx0, wx1, wy0, wy1;
  plgvpd(&vx0, &vx1, &vy0, &vy1);
  plgvpw(&wx0, &wx1, &wy0, &wy1);
  /* the whole page in pixels, y up: PLplot's cairo devices spread the normalised page over
     width + 1 and height + 1 pixel widths, so that this window puts cell (i, j) of the
     image on the pixel [i, i + 1] x [j, j + 1] exactly (the rasterised image is drawn
     without antialiasing: each cell fills the one pixel whose centre it holds) */
  plvpor(0.0, 1.0, 0.0, 1.0);
  plwind(0.0, w + 1.0, 0.0, h + 1.0);
  double x0 = i0, y0 = h - 1 - r1;
  /* values map to cmap1 as they are (plimage would stretch them over their own range) */
  plimagefr((const PLFLT *const *)z, nx, ny, x0, x0 + nx, y0, y0 + ny, 0.0, 1.0, 0.0, 1.0, NULL,
            NULL);
  plFree2dGrid(z, nx, ny);
  plvpor(vx0, vx1, vy0, vy1);
  plwind(wx0, wx1, wy0, wy1);
}

void plot_layer_free(plot_layer *layer) {
  free(layer->alpha);
  layer->alpha = NULL;
}
