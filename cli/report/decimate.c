/* SPDX-License-Identifier: GPL-3.0-or-later */
/* decimate.c: the report's pure figure helpers: units, ranges, series and trajectory decimation */
#define _POSIX_C_SOURCE 200809L
#include "decimate.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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

/* the streamed envelope follows plot_decimate_minmax step by step: a row goes to the first
   column from the current one whose right edge lies beyond it (the last column takes the
   rest), a row right of the window ends it; each column's extremes are kept as the first
   row holding them, written in row order */
void plot_envelope_begin(plot_envelope *e, double xmin, double xmax, size_t columns, double *xo,
                         double *yo) {
  memset(e, 0, sizeof *e);
  e->xmin = xmin;
  e->xmax = xmax;
  e->columns = columns;
  e->xo = xo;
  e->yo = yo;
  e->stopped = columns == 0 || !(xmax > xmin);
  if (e->stopped) return;
  e->w = (xmax - xmin) / (double)columns;
  e->edge = xmin + e->w;
}

/* column c's extremes written, in row order */
static void envelope_column_end(plot_envelope *e) {
  if (!e->have) return;
  bool lo_first = e->kmin < e->kmax;
  double xa = lo_first ? e->xlo : e->xhi, ya = lo_first ? e->ylo : e->yhi;
  double xb = lo_first ? e->xhi : e->xlo, yb = lo_first ? e->yhi : e->ylo;
  e->xo[e->m] = xa;
  e->yo[e->m++] = ya;
  if (e->kmin != e->kmax) {
    e->xo[e->m] = xb;
    e->yo[e->m++] = yb;
  }
  e->have = false;
}

void plot_envelope_add(plot_envelope *e, size_t n, const double *x, const double *y) {
  for (size_t i = 0; i < n && !e->stopped; i++, e->k++) {
    double xv = x[i], yv = y[i];
    if (!e->started) {
      if (xv < e->xmin) continue;
      e->started = true;
    }
    if (xv > e->xmax) {
      envelope_column_end(e);
      e->stopped = true;
      break;
    }
    while (e->c + 1 < e->columns && !(xv < e->edge)) {
      envelope_column_end(e);
      e->c++;
      e->edge = e->xmin + (double)(e->c + 1) * e->w;
    }
    if (!e->have) {
      e->have = true;
      e->kmin = e->kmax = e->k;
      e->xlo = e->xhi = xv;
      e->ylo = e->yhi = yv;
      continue;
    }
    if (yv < e->ylo) {
      e->kmin = e->k;
      e->xlo = xv;
      e->ylo = yv;
    }
    if (yv > e->yhi) {
      e->kmax = e->k;
      e->xhi = xv;
      e->yhi = yv;
    }
  }
}

size_t plot_envelope_end(plot_envelope *e) {
  envelope_column_end(e);
  e->stopped = true;
  return e->m;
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

size_t plot_decimate_max(size_t n, double dx, const double *y, double xmax, size_t columns,
                         double *xo, double *yo) {
  size_t out = 0, i = 0;
  double w = xmax / (double)columns;
  for (size_t c = 0; c < columns && i < n; c++) {
    double edge = (double)(c + 1) * w, best = -HUGE_VAL, bx = 0;
    for (; i < n && (double)i * dx < edge; i++) {
      if (y[i] > best) {
        best = y[i];
        bx = (double)i * dx;
      }
    }
    if (best > -(double)INFINITY) {
      xo[out] = bx;
      yo[out++] = best;
    }
  }
  return out;
}
