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

/* the figure being drawn is the SVG one (only the report's single thread draws) */
static bool drawing_vector = false;

bool plot_is_vector(void) { return drawing_vector; }

/* ---- units ---- */

plot_unit plot_unit_for(const char *si_unit, double maxabs) {
  plot_unit u = {1.0, ""};
  snprintf(u.label, sizeof u.label, "%s", si_unit);
  if (!(maxabs > 0) || !isfinite(maxabs)) maxabs = 1.0;
  /* stiffness reads best in N/µm, as gear engineers quote it */
  if (strcmp(si_unit, "N/m") == 0) {
    if (maxabs >= 1e5) {
      u.factor = 1e-6;
      snprintf(u.label, sizeof u.label, "N/µm");
    }
    return u;
  }
  /* only length- and angle-based units take a prefix; N·m, N, s, 1/s stay as they are */
  bool prefixable = strcmp(si_unit, "m") == 0 || strcmp(si_unit, "m/s") == 0 ||
                    strcmp(si_unit, "rad") == 0 || strcmp(si_unit, "rad/s") == 0 ||
                    strcmp(si_unit, "m/s^2") == 0;
  if (!prefixable) return u;
  static const struct {
    double factor;
    const char *prefix;
  } prefixes[] = {{1.0, ""}, {1e3, "m"}, {1e6, "µ"}, {1e9, "n"}};
  size_t k = 0;
  while (k + 1 < sizeof prefixes / sizeof prefixes[0] && maxabs * prefixes[k].factor < 1.0) k++;
  u.factor = prefixes[k].factor;
  snprintf(u.label, sizeof u.label, "%s%s", prefixes[k].prefix, si_unit);
  return u;
}

/* ---- figures ---- */

/* the report's palette in cmap0 */
static void set_palette(void) {
  static const int rgb[PLOT_NCOLOURS][3] = {
      [PLOT_WHITE] = {255, 255, 255},    [PLOT_BLACK] = {0, 0, 0},
      [PLOT_DARKBLUE] = {16, 42, 140},   [PLOT_LIGHTBLUE] = {92, 182, 255},
      [PLOT_RED] = {200, 30, 30},        [PLOT_GREY] = {110, 110, 110},
      [PLOT_ORANGE] = {230, 130, 0},     [PLOT_GREEN] = {20, 140, 60},
      [PLOT_GRID] = {222, 222, 222},     [PLOT_SHADE] = {255, 236, 200},
      [PLOT_PURPLE] = {130, 50, 160},
  };
  plscmap0n(16);
  for (int i = 0; i < PLOT_NCOLOURS; i++) plscol0a(i, rgb[i][0], rgb[i][1], rgb[i][2], 1.0);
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
  plscolbg(255, 255, 255);
  set_palette();
  plinit();
  pladv(0);
  /* character height for a 1200-pixel-wide page (PLplot's default reads too large) */
  plschr(0.0, TEXT_SCALE);
  plssym(0.0, 1.0);
  drawing_vector = strcmp(dev, "svgcairo") == 0;
  draw(ctx);
  drawing_vector = false;
  plend1();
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
  plbox("bcnst", 0.0, 0, "bcnstv", 0.0, 0);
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

void plot_legend(size_t n, const plot_legend_entry *e, int corner) {
  if (n == 0) return;
  PLFLT xmin, xmax, ymin, ymax, def, ht;
  plgvpw(&xmin, &xmax, &ymin, &ymax);
  plgchr(&def, &ht);
  (void)def;
  /* box size from the longest text, in fractions of the window (character height in mm
     against the viewport's height in mm) */
  PLFLT vx0, vx1, vy0, vy1;
  plgvpd(&vx0, &vx1, &vy0, &vy1);
  PLFLT px0, px1, py0, py1;
  plgspa(&px0, &px1, &py0, &py1);
  double vp_h_mm = (vy1 - vy0) * (py1 - py0), vp_w_mm = (vx1 - vx0) * (px1 - px0);
  double line_f = 1.9 * ht / vp_h_mm;
  size_t longest = 0;
  for (size_t i = 0; i < n; i++) {
    size_t len = strlen(e[i].text);
    if (len > longest) longest = len;
  }
  double char_w_f = 0.62 * ht / vp_w_mm;
  double box_w = (longest + 7) * char_w_f, box_h = (n + 0.6) * line_f;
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
    if (e[i].kind == 0) {
      PLFLT lx[2] = {sx0, sx1}, ly[2] = {yc, yc};
      plcol0(e[i].colour);
      plwidth(2.5);
      plline(2, lx, ly);
      plwidth(1.0);
    } else if (e[i].kind == 1) {
      PLFLT px = 0.5 * (sx0 + sx1), py = yc;
      plcol0(e[i].colour);
      plssym(0.0, 1.4);
      plpoin(1, &px, &py, 17);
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

/* ---- data helpers ---- */

size_t plot_decimate_minmax(size_t n, const double *x, const double *y, double xmin, double xmax,
                            size_t columns, double *xo, double *yo) {
  size_t out = 0;
  if (columns == 0 || !(xmax > xmin)) return 0;
  double w = (xmax - xmin) / (double)columns;
  size_t i = 0;
  /* skip what lies left of the window */
  while (i < n && x[i] < xmin) i++;
  for (size_t c = 0; c < columns && i < n; c++) {
    double edge = xmin + (double)(c + 1) * w;
    size_t imin = i, imax = i, first = i;
    for (; i < n && (x[i] < edge || c + 1 == columns); i++) {
      if (x[i] > xmax) break;
      if (y[i] < y[imin]) imin = i;
      if (y[i] > y[imax]) imax = i;
    }
    if (i == first) continue; /* an empty column */
    size_t a = imin < imax ? imin : imax, b = imin < imax ? imax : imin;
    xo[out] = x[a];
    yo[out++] = y[a];
    if (b != a) {
      xo[out] = x[b];
      yo[out++] = y[b];
    }
    if (i < n && x[i] > xmax) break;
  }
  return out;
}

/* ---- trajectory decimation ---- */

/* the set of cell pairs holds at most this many slots (8 bytes each), half of them used */
enum { PATH_MAX_SLOTS = 1 << 21 };

int plot_path_init(plot_path *p, double xmin, double xmax, double ymin, double ymax, int nx,
                   int ny, int depth, size_t npoints) {
  memset(p, 0, sizeof *p);
  p->depth = depth < 1 ? 1 : (depth > 255 ? 255 : depth);
  if (nx < 1) nx = 1;
  if (ny < 1) ny = 1;
  /* a degenerate axis: one cell, every point in it */
  bool xok = isfinite(xmin) && isfinite(xmax) && xmax > xmin;
  bool yok = isfinite(ymin) && isfinite(ymax) && ymax > ymin;
  if (!xok) nx = 1;
  if (!yok) ny = 1;
  p->nx = nx;
  p->ny = ny;
  p->xmin = xok ? xmin : 0.0;
  p->ymin = yok ? ymin : 0.0;
  p->sx = xok ? nx / (xmax - xmin) : 0.0;
  p->sy = yok ? ny / (ymax - ymin) : 0.0;
  size_t cells = (size_t)nx * (size_t)ny;
  p->cover = calloc(cells, sizeof *p->cover);

  /* twice as many slots as pairs expected (a trajectory has fewer pairs than points) */
  size_t want = 2 * (npoints > 0 ? npoints : 1), slots = 64;
  while (slots < want && slots < PATH_MAX_SLOTS) slots *= 2;
  p->pairs = calloc(slots, sizeof *p->pairs);
  p->paircount = calloc(slots, sizeof *p->paircount);
  p->nslots = slots;
  if (!p->cover || !p->pairs || !p->paircount) {
    plot_path_free(p);
    return -1;
  }
  return 0;
}

void plot_path_free(plot_path *p) {
  free(p->cover);
  free(p->pairs);
  free(p->paircount);
  p->cover = NULL;
  p->pairs = NULL;
  p->paircount = NULL;
  p->nslots = 0;
}

/* the cell of (x, y); false if it lies outside the window */
static bool path_cell(const plot_path *p, double x, double y, int *i, int *j) {
  double u = (x - p->xmin) * p->sx, v = (y - p->ymin) * p->sy;
  if (!(u >= 0 && u < p->nx && v >= 0 && v < p->ny)) return false;
  *i = (int)u;
  *j = (int)v;
  return true;
}

/* true if cell (i, j) is covered depth times already */
static bool cover_get(const plot_path *p, int i, int j) {
  return p->cover[(size_t)j * (size_t)p->nx + (size_t)i] >= p->depth;
}

static void cover_set(plot_path *p, int i, int j) {
  uint8_t *c = &p->cover[(size_t)j * (size_t)p->nx + (size_t)i];
  if (*c < p->depth) (*c)++;
}

/* the slot of the unordered pair of cells a, b (indices j nx + i) in the set: the one holding
   it, or the empty one where it would go */
static size_t pair_slot(const plot_path *p, uint64_t a, uint64_t b, uint64_t *key) {
  uint64_t lo = a < b ? a : b, hi = a < b ? b : a;
  *key = ((lo << 32) | hi) + 1; /* cells number fewer than 2^32; 0 marks an empty slot */
  /* splitmix64's finaliser spreads neighbouring cells over the table */
  uint64_t h = *key;
  h ^= h >> 30;
  h *= 0xbf58476d1ce4e5b9u;
  h ^= h >> 27;
  h *= 0x94d049bb133111ebu;
  h ^= h >> 31;
  size_t mask = p->nslots - 1, s = (size_t)h & mask;
  while (p->pairs[s] != 0 && p->pairs[s] != *key) s = (s + 1) & mask;
  return s;
}

/* walk the cells segment (x0, y0)-(x1, y1) passes through inside the window (a supercover
   traversal, after clipping the segment to the window); with mark false, true if all are
   covered already; with mark true, cover them (and return true) */
static bool path_walk(plot_path *p, double x0, double y0, double x1, double y1, bool mark) {
  double u0 = (x0 - p->xmin) * p->sx, v0 = (y0 - p->ymin) * p->sy;
  double u1 = (x1 - p->xmin) * p->sx, v1 = (y1 - p->ymin) * p->sy;
  double du = u1 - u0, dv = v1 - v0;
  /* Liang-Barsky clipping of the parameter range [ta, tb] to [0, nx] x [0, ny] */
  double ta = 0.0, tb = 1.0;
  const double pk[4] = {-du, du, -dv, dv};
  const double qk[4] = {u0, p->nx - u0, v0, p->ny - v0};
  for (int k = 0; k < 4; k++) {
    if (pk[k] == 0.0) {
      if (qk[k] < 0) return true; /* parallel to an edge and outside: nothing visible */
      continue;
    }
    double r = qk[k] / pk[k];
    if (pk[k] < 0) {
      if (r > ta) ta = r;
    } else if (r < tb) {
      tb = r;
    }
  }
  if (ta > tb) return true;
  double ua = u0 + ta * du, va = v0 + ta * dv, ub = u0 + tb * du, vb = v0 + tb * dv;
  /* end cells, clamped (a clipped end lies on the window's edge) */
  int i = (int)floor(ua), j = (int)floor(va), ie = (int)floor(ub), je = (int)floor(vb);
  i = i < 0 ? 0 : (i >= p->nx ? p->nx - 1 : i);
  j = j < 0 ? 0 : (j >= p->ny ? p->ny - 1 : j);
  ie = ie < 0 ? 0 : (ie >= p->nx ? p->nx - 1 : ie);
  je = je < 0 ? 0 : (je >= p->ny ? p->ny - 1 : je);
  int di = ie > i ? 1 : (ie < i ? -1 : 0), dj = je > j ? 1 : (je < j ? -1 : 0);
  /* parameter of the next vertical / horizontal cell boundary and the step between them */
  double tu = di > 0 ? (i + 1 - ua) / du : (di < 0 ? (i - ua) / du : HUGE_VAL);
  double tv = dj > 0 ? (j + 1 - va) / dv : (dj < 0 ? (j - va) / dv : HUGE_VAL);
  double su = di ? fabs(1.0 / du) : HUGE_VAL, sv = dj ? fabs(1.0 / dv) : HUGE_VAL;
  for (;;) {
    if (mark)
      cover_set(p, i, j);
    else if (!cover_get(p, i, j))
      return false;
    if (i == ie && j == je) break;
    /* step across the nearer boundary; once one index has arrived only the other moves, so
       that rounding cannot carry the walk past its end cell */
    if (j == je || (i != ie && tu < tv)) {
      i += di;
      tu += su;
    } else {
      j += dj;
      tv += sv;
    }
  }
  return true;
}

/* true if the segment from the pending point to (x, y) in cell (i, j) (in the window if in)
   adds to the figure; then it is recorded as drawn */
static bool path_keep(plot_path *p, double x, double y, bool in, int i, int j) {
  size_t slot = 0;
  uint64_t key = 0;
  bool pairable = in && p->cin;
  if (pairable) {
    uint64_t a = (uint64_t)p->cj * (uint64_t)p->nx + (uint64_t)p->ci;
    uint64_t b = (uint64_t)j * (uint64_t)p->nx + (uint64_t)i;
    slot = pair_slot(p, a, b, &key);
    /* the same two cells are joined depth times already */
    if (p->pairs[slot] == key && p->paircount[slot] >= p->depth) return false;
  }
  if (path_walk(p, p->px, p->py, x, y, false)) return false; /* nothing new is covered */
  path_walk(p, p->px, p->py, x, y, true);
  /* a full set (half its slots used) stops growing: segments are then kept on coverage */
  if (pairable && p->pairs[slot] == key) {
    p->paircount[slot]++;
  } else if (pairable && 2 * (p->npairs + 1) <= p->nslots) {
    p->pairs[slot] = key;
    p->paircount[slot] = 1;
    p->npairs++;
  }
  return true;
}

/* append (x, y) to the output */
#define PATH_EMIT(X, Y) \
  do {                  \
    xo[out] = (X);      \
    yo[out] = (Y);      \
    out++;              \
  } while (0)

/* close the current stretch: one that never left its first cell is kept as its first and
   last points, unless that cell is covered already */
static size_t path_end_stretch(plot_path *p, double *xo, double *yo, size_t out) {
  if (p->have && !p->moved) {
    int i, j;
    bool in = path_cell(p, p->px, p->py, &i, &j);
    if (!in || !cover_get(p, i, j)) {
      if (in) cover_set(p, i, j);
      if (out > 0) PATH_EMIT(__builtin_nan(""), __builtin_nan(""));
      PATH_EMIT(p->px, p->py);
      if (p->lx != p->px || p->ly != p->py) PATH_EMIT(p->lx, p->ly);
    }
  }
  p->have = false;
  p->open = false;
  return out;
}

size_t plot_path_decimate(plot_path *p, size_t n, const double *x, const double *y, double *xo,
                          double *yo, size_t cap) {
  size_t out = 0;
  if (p->done || cap < 4) return 0;
  /* the run left open by the previous call continues from its last point */
  if (p->open) PATH_EMIT(p->px, p->py);
  /* each point writes at most three entries: a break, the run's first point, this one */
  while (p->i < n && out + 3 <= cap) {
    double xv = x[p->i], yv = y[p->i];
    p->i++;
    if (!isfinite(xv) || !isfinite(yv)) {
      out = path_end_stretch(p, xo, yo, out);
      continue;
    }
    int i = 0, j = 0;
    bool in = path_cell(p, xv, yv, &i, &j);
    if (!p->have) {
      /* a new stretch: its first point is pending until a segment from it is kept */
      p->have = true;
      p->moved = false;
      p->open = false;
      p->cin = in;
      p->ci = i;
      p->cj = j;
      p->px = p->lx = xv;
      p->py = p->ly = yv;
      continue;
    }
    p->lx = xv;
    p->ly = yv;
    /* still in the current cell: nothing a grid cell could show (points outside the window
       are never merged, so that a line leaving and re-entering it stays exact) */
    if (in && p->cin && i == p->ci && j == p->cj) continue;
    p->moved = true;
    if (path_keep(p, xv, yv, in, i, j)) {
      if (!p->open) {
        if (out > 0) PATH_EMIT(__builtin_nan(""), __builtin_nan(""));
        PATH_EMIT(p->px, p->py);
      }
      PATH_EMIT(xv, yv);
      p->open = true;
    } else {
      p->open = false; /* a break: the next kept segment starts a new run */
    }
    p->cin = in;
    p->ci = i;
    p->cj = j;
    p->px = xv;
    p->py = yv;
  }
  if (p->i >= n && out + 3 <= cap) {
    out = path_end_stretch(p, xo, yo, out);
    p->done = true;
  }
  return out;
}

#undef PATH_EMIT

size_t plot_path_points(plot_path *p, size_t n, const double *x, const double *y, double *xo,
                        double *yo) {
  size_t out = 0;
  for (size_t k = 0; k < n; k++) {
    if (!isfinite(x[k]) || !isfinite(y[k])) continue;
    int i, j;
    if (path_cell(p, x[k], y[k], &i, &j)) {
      if (cover_get(p, i, j)) continue; /* depth dots were drawn in this cell already */
      cover_set(p, i, j);
    }
    xo[out] = x[k];
    yo[out] = y[k];
    out++;
  }
  return out;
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

void plot_range(const double *v, size_t i0, size_t i1, plot_unit u, double off, double *lo,
                double *hi) {
  double a = HUGE_VAL, b = -HUGE_VAL;
  for (size_t i = i0; i < i1; i++) {
    double s = (v[i] - off) * u.factor;
    if (!isfinite(s)) continue;
    if (s < a) a = s;
    if (s > b) b = s;
  }
  if (!(a <= b)) {
    a = 0.0;
    b = 1.0;
  }
  double span = b - a;
  if (span <= 1e-12 * (fabs(a) + fabs(b)) || span == 0.0) {
    /* a constant: show it in the middle of a band of +-5 % (or +-1 if it is zero) */
    double half = fabs(a) > 0 ? 0.05 * fabs(a) : 1.0;
    *lo = a - half;
    *hi = b + half;
    return;
  }
  *lo = a - 0.05 * span;
  *hi = b + 0.05 * span;
}
