/* SPDX-License-Identifier: GPL-3.0-or-later */
/* test_plot_decimate.c: the report's pure figure helpers of cli/report/decimate.c, linked
   without PLplot: the phase-portrait decimation (plot_path_*), the min/max and max per pixel
   column of series and spectra, axis ranges and display units */
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gd_test.h"
#include "decimate.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* the whole decimated output of x, y, written cap entries per call and concatenated with
   the break (a NaN entry) that separate calls imply; *runs counts the runs */
typedef struct output {
  double *x, *y;
  size_t n, runs;
} output;

static output decimate(plot_path *p, size_t n, const double *x, const double *y, size_t cap) {
  output o = {malloc((3 * n + 8) * sizeof(double) * 2), NULL, 0, 0};
  o.y = o.x + 3 * n + 8;
  double *bx = malloc(cap * sizeof *bx), *by = malloc(cap * sizeof *by);
  int calls = 0;
  while (!p->done && calls++ < 1000000) {
    size_t m = plot_path_decimate(p, n, x, y, bx, by, cap);
    /* a call that starts with the open run's last point continues that run: drop the copy */
    size_t k0 = 0;
    if (o.n > 0 && m > 0 && !isnan(o.x[o.n - 1]) && bx[0] == o.x[o.n - 1] && by[0] == o.y[o.n - 1])
      k0 = 1;
    else if (o.n > 0 && m > 0 && !isnan(o.x[o.n - 1])) {
      o.x[o.n] = o.y[o.n] = GD_NAN;
      o.n++;
    }
    for (size_t k = k0; k < m; k++) {
      o.x[o.n] = bx[k];
      o.y[o.n] = by[k];
      o.n++;
    }
  }
  for (size_t k = 0; k < o.n; k++)
    if (!isnan(o.x[k]) && (k == 0 || isnan(o.x[k - 1]))) o.runs++;
  free(bx);
  free(by);
  return o;
}

/* finite points and drawn segments of an output */
static size_t points_of(const output *o) {
  size_t c = 0;
  for (size_t k = 0; k < o->n; k++) c += !isnan(o->x[k]);
  return c;
}

static size_t segments_of(const output *o) {
  size_t c = 0;
  for (size_t k = 1; k < o->n; k++) c += !isnan(o->x[k]) && !isnan(o->x[k - 1]);
  return c;
}

/* Chebyshev distance in cell units from (px, py) to segment a-b (scaled by sx, sy): the
   largest coordinate difference to the nearest point, minimised over the segment by a fine
   scan (the tolerance below leaves room for the scan's 1/256 step) */
static double cell_dist(double px, double py, double ax, double ay, double bx, double by,
                        double sx, double sy) {
  double best = HUGE_VAL;
  for (int k = 0; k <= 256; k++) {
    double t = k / 256.0;
    double dx = fabs((ax + t * (bx - ax) - px) * sx), dy = fabs((ay + t * (by - ay) - py) * sy);
    double d = dx > dy ? dx : dy;
    if (d < best) best = d;
  }
  return best;
}

/* every original point within `tol` cells of a drawn segment (or of a single point). The
   method guarantees less than one cell: a point's cell holds the end of a kept segment or is
   crossed by one, and two points of one cell differ by less than a cell per axis; the scan
   in cell_dist only overestimates, so tol = 1 is a bound, not a fit */
static bool all_near(const output *o, size_t n, const double *x, const double *y, double sx,
                     double sy, double tol, double *worst) {
  *worst = 0;
  for (size_t i = 0; i < n; i++) {
    if (!isfinite(x[i]) || !isfinite(y[i])) continue;
    double best = HUGE_VAL;
    for (size_t k = 0; k < o->n && best > tol; k++) {
      if (isnan(o->x[k])) continue;
      bool seg = k + 1 < o->n && !isnan(o->x[k + 1]);
      double d = seg ? cell_dist(x[i], y[i], o->x[k], o->y[k], o->x[k + 1], o->y[k + 1], sx, sy)
                     : cell_dist(x[i], y[i], o->x[k], o->y[k], o->x[k], o->y[k], sx, sy);
      if (d < best) best = d;
    }
    if (best > *worst) *worst = best;
    if (best > tol) fprintf(stderr, "point %zu (%.17g, %.17g): %.4f cells from the drawing\n", i, x[i], y[i], best);
  }
  return *worst <= tol;
}

/* every kept point is one of the inputs, in input order (a subsequence) */
static bool is_subsequence(const output *o, size_t n, const double *x, const double *y) {
  size_t i = 0;
  for (size_t k = 0; k < o->n; k++) {
    if (isnan(o->x[k])) continue;
    while (i < n && !(x[i] == o->x[k] && y[i] == o->y[k])) i++;
    if (i == n) return false;
  }
  return true;
}

/* a circle sampled at an irrational step, so every turn meets the cells at new phases */
static size_t circle(size_t turns, double *x, double *y) {
  const double step = 2 * M_PI / (400.0 + M_PI / 10);
  size_t n = (size_t)(turns * 2 * M_PI / step);
  for (size_t i = 0; i < n; i++) {
    x[i] = cos(step * (double)i);
    y[i] = sin(step * (double)i);
  }
  return n;
}

static void test_circle(int depth) {
  enum { TURNS = 1000, G = 200 };
  size_t cap = (size_t)(TURNS * 405);
  double *x = malloc(cap * sizeof *x), *y = malloc(cap * sizeof *y);
  plot_path p1, pk;
  size_t n1 = circle(1, x, y);
  GD_CHECK(plot_path_init(&p1, -1.1, 1.1, -1.1, 1.1, G, G, depth, n1) == 0);
  output o1 = decimate(&p1, n1, x, y, 4400);
  size_t nk = circle(TURNS, x, y);
  GD_CHECK(plot_path_init(&pk, -1.1, 1.1, -1.1, 1.1, G, G, depth, nk) == 0);
  output ok = decimate(&pk, nk, x, y, 4400);
  size_t k1 = points_of(&o1), kk = points_of(&ok);
  /* one turn keeps one point per cell entered: the circle (radius 1 in a window of 2.2)
     crosses about 4 * 2 * G / 2.2 = 727 cells, fewer than its 400 samples allow, so about
     400; a fifth of that is the least a working consecutive-cell rule could give */
  GD_CHECK(k1 > 80 && k1 <= n1);
  /* retracing: a kept segment must raise some cell's count below depth, so the segments of
     all turns cannot exceed depth times the cells they touch; the cells near the circle are
     at most ~3x those one turn touches, hence <= 3 depth k1 points (plus one per run) */
  size_t cells = 0;
  for (size_t c = 0; c < (size_t)G * G; c++) cells += pk.cover[c] > 0;
  GD_CHECK(segments_of(&ok) <= (size_t)depth * cells);
  GD_CHECK(kk <= 3 * (size_t)depth * k1 + ok.runs);
  /* without segment dropping all ~400 000 samples' cells would be kept: 1000 x */
  GD_CHECK(kk < nk / 50);
  if (depth == 1) printf("circle: 1 turn keeps %zu of %zu points, %d turns keep %zu of %zu (%zu runs)\n",
                         k1, n1, TURNS, kk, nk, ok.runs);
  /* every sample lies within one cell of the figure drawn (Chebyshev, cell units), and the
     kept points are samples in their order; checked on a 20-turn prefix for speed */
  size_t npre = n1 * 20;
  plot_path pp;
  GD_CHECK(plot_path_init(&pp, -1.1, 1.1, -1.1, 1.1, G, G, depth, npre) == 0);
  output op = decimate(&pp, npre, x, y, 4400);
  double worst;
  double s = G / 2.2;
  GD_CHECK(all_near(&op, npre, x, y, s, s, 1.0, &worst));
  GD_CHECK(is_subsequence(&op, npre, x, y));
  plot_path_free(&p1);
  plot_path_free(&pk);
  plot_path_free(&pp);
  free(o1.x);
  free(ok.x);
  free(op.x);
  free(x);
  free(y);
}

/* a random walk: one pass, in cells of its own and crossing itself; connected output where
   it never meets a cell twice, every point within a cell of the drawing; chunked output
   (small cap) equal to one-shot output */
static void test_random_walk(void) {
  enum { N = 6000, G = 120 };
  double *x = malloc(N * sizeof *x), *y = malloc(N * sizeof *y);
  unsigned long long r = 88172645463325252ull;
  double px = 0, py = 0;
  for (size_t i = 0; i < N; i++) {
    /* xorshift64: a fixed, portable sequence of steps of up to 0.6 cell per axis */
    r ^= r << 13;
    r ^= r >> 7;
    r ^= r << 17;
    double u = (double)(r >> 11) / 9007199254740992.0;
    r ^= r << 13;
    r ^= r >> 7;
    r ^= r << 17;
    double v = (double)(r >> 11) / 9007199254740992.0;
    px += (u - 0.5) * 1.2 / G;
    py += (v - 0.5) * 1.2 / G;
    x[i] = px;
    y[i] = py;
  }
  double xmin = HUGE_VAL, xmax = -HUGE_VAL, ymin = HUGE_VAL, ymax = -HUGE_VAL;
  for (size_t i = 0; i < N; i++) {
    xmin = fmin(xmin, x[i]);
    xmax = fmax(xmax, x[i]);
    ymin = fmin(ymin, y[i]);
    ymax = fmax(ymax, y[i]);
  }
  xmax += 1e-9;
  ymax += 1e-9;
  plot_path a, b;
  GD_CHECK(plot_path_init(&a, xmin, xmax, ymin, ymax, G, G, 1, N) == 0);
  output oa = decimate(&a, N, x, y, 4400);
  GD_CHECK(plot_path_init(&b, xmin, xmax, ymin, ymax, G, G, 1, N) == 0);
  output ob = decimate(&b, N, x, y, 4);
  double worst;
  GD_CHECK(all_near(&oa, N, x, y, G / (xmax - xmin), G / (ymax - ymin), 1.0, &worst));
  GD_CHECK(is_subsequence(&oa, N, x, y));
  /* the same drawing whatever the output chunk */
  GD_CHECK_EQ_INT(oa.n, ob.n);
  bool same = oa.n == ob.n;
  for (size_t k = 0; same && k < oa.n; k++)
    same = (isnan(oa.x[k]) && isnan(ob.x[k])) || (oa.x[k] == ob.x[k] && oa.y[k] == ob.y[k]);
  GD_CHECK(same);
  /* the walk's first point starts the drawing */
  GD_CHECK(oa.n > 0 && oa.x[0] == x[0] && oa.y[0] == y[0]);
  printf("random walk: %d points -> %zu kept in %zu runs (worst distance %.3f cell)\n", N,
         points_of(&oa), oa.runs, worst);
  plot_path_free(&a);
  plot_path_free(&b);
  free(oa.x);
  free(ob.x);

  /* the walk's first 300 steps on a grid 4x finer: a walk that never re-enters a cell it
     left is drawn as one connected run */
  size_t m = 300;
  plot_path c;
  GD_CHECK(plot_path_init(&c, xmin, xmax, ymin, ymax, 4 * G, 4 * G, 1, m) == 0);
  output oc = decimate(&c, m, x, y, 4400);
  /* count re-entries to know whether the claim applies */
  bool revisits = false;
  {
    int *seen = calloc((size_t)16 * G * G, sizeof *seen);
    int last = -1;
    for (size_t i = 0; i < m; i++) {
      int ci = (int)((x[i] - xmin) * 4 * G / (xmax - xmin)), cj = (int)((y[i] - ymin) * 4 * G / (ymax - ymin));
      int id = cj * 4 * G + ci;
      if (id != last && seen[id]) revisits = true;
      seen[id] = 1;
      last = id;
    }
    free(seen);
  }
  if (!revisits) {
    GD_CHECK_EQ_INT(oc.runs, 1);
  } else {
    GD_CHECK(oc.runs >= 1);
  }
  printf("random walk prefix: %zu points, revisits %s, %zu runs\n", m, revisits ? "yes" : "no", oc.runs);
  plot_path_free(&c);
  free(oc.x);
  free(x);
  free(y);
}

/* degenerate windows and non-finite points */
static void test_degenerate(void) {
  enum { N = 2000 };
  double x[N], y[N];
  for (size_t i = 0; i < N; i++) {
    x[i] = 3.0;
    y[i] = sin(0.01 * (double)i);
  }
  /* constant x with an empty x range: one cell across, y still decimated to its cells */
  plot_path p;
  GD_CHECK(plot_path_init(&p, 3.0, 3.0, -1.0, 1.0, 100, 100, 1, N) == 0);
  GD_CHECK_EQ_INT(p.nx, 1);
  output o = decimate(&p, N, x, y, 64);
  bool xs = true;
  double ylo = HUGE_VAL, yhi = -HUGE_VAL;
  for (size_t k = 0; k < o.n; k++) {
    if (isnan(o.x[k])) {
      xs &= isnan(o.y[k]);
      continue;
    }
    xs &= o.x[k] == 3.0;
    ylo = fmin(ylo, o.y[k]);
    yhi = fmax(yhi, o.y[k]);
  }
  GD_CHECK(xs);
  /* the sine reaches -1 and +1: the drawing must come within one cell (0.02) of both */
  GD_CHECK(ylo < -1.0 + 0.02 && yhi > 1.0 - 0.02);
  GD_CHECK(points_of(&o) < N / 4); /* 100 cells swept ~6 times at depth 1 */
  plot_path_free(&p);
  free(o.x);

  /* a constant point: one cell, kept once */
  for (size_t i = 0; i < N; i++) y[i] = 0.25;
  GD_CHECK(plot_path_init(&p, 2.0, 4.0, 0.0, 1.0, 50, 50, 4, N) == 0);
  o = decimate(&p, N, x, y, 64);
  GD_CHECK(points_of(&o) == 1 && o.x[0] == 3.0 && o.y[0] == 0.25);
  plot_path_free(&p);
  free(o.x);

  /* NaN and infinite points break the line and are never written */
  for (size_t i = 0; i < N; i++) { /* 6 rad: less than one turn, so no segment retraced */
    x[i] = cos(0.003 * (double)i);
    y[i] = sin(0.003 * (double)i);
  }
  x[500] = GD_NAN;
  y[1200] = GD_INF;
  GD_CHECK(plot_path_init(&p, -1.1, 1.1, -1.1, 1.1, 100, 100, 1, N) == 0);
  o = decimate(&p, N, x, y, 64);
  bool pairs_ok = true, finite_ok = true;
  for (size_t k = 0; k < o.n; k++) {
    pairs_ok &= isnan(o.x[k]) == isnan(o.y[k]);
    finite_ok &= isnan(o.x[k]) || (isfinite(o.x[k]) && isfinite(o.y[k]));
  }
  GD_CHECK(pairs_ok && finite_ok);
  GD_CHECK(o.runs >= 3); /* two breaks */
  double worst;
  GD_CHECK(all_near(&o, N, x, y, 100 / 2.2, 100 / 2.2, 1.0, &worst));
  plot_path_free(&p);
  free(o.x);

  /* all NaN, and no points at all: nothing written, done */
  for (size_t i = 0; i < N; i++) x[i] = GD_NAN;
  GD_CHECK(plot_path_init(&p, -1.0, 1.0, GD_NAN, 1.0, 10, 10, 1, N) == 0);
  GD_CHECK_EQ_INT(p.ny, 1);
  o = decimate(&p, N, x, y, 64);
  GD_CHECK_EQ_INT(points_of(&o), 0);
  GD_CHECK(p.done);
  plot_path_free(&p);
  free(o.x);
  GD_CHECK(plot_path_init(&p, -1.0, 1.0, -1.0, 1.0, 10, 10, 1, 0) == 0);
  o = decimate(&p, 0, x, y, 64);
  GD_CHECK_EQ_INT(o.n, 0);
  GD_CHECK(p.done);
  plot_path_free(&p);
  free(o.x);

  /* a segment wholly outside the window is dropped; one crossing it is drawn */
  double ox[4] = {5.0, 6.0, 7.0, -5.0}, oy[4] = {5.0, 5.0, 0.0, 0.0};
  GD_CHECK(plot_path_init(&p, -1.0, 1.0, -1.0, 1.0, 10, 10, 1, 4) == 0);
  o = decimate(&p, 4, ox, oy, 64);
  GD_CHECK_EQ_INT(segments_of(&o), 1);
  GD_CHECK(o.n >= 2 && o.x[o.n - 2] == 7.0 && o.x[o.n - 1] == -5.0);
  plot_path_free(&p);
  free(o.x);
}

/* dots: at most depth per cell, outside ones kept, non-finite ones dropped */
static void test_points(void) {
  enum { N = 10000 };
  static double x[N], y[N], xo[N], yo[N];
  for (size_t i = 0; i < N; i++) {
    /* ten spots, each dot jittered by less than a tenth of a cell (cells 0.1 wide) */
    double j = 0.005 * sin(1.7 * (double)i);
    x[i] = 0.05 + 0.1 * (double)(i % 10) + j;
    y[i] = 0.55 + j;
  }
  x[7] = 5.0; /* outside */
  y[8] = GD_NAN;
  plot_path p;
  GD_CHECK(plot_path_init(&p, 0.0, 1.0, 0.0, 1.0, 10, 10, 2, 0) == 0);
  size_t m = plot_path_points(&p, N / 2, x, y, xo, yo);
  m += plot_path_points(&p, N / 2, x + N / 2, y + N / 2, xo + m, yo + m);
  GD_CHECK_EQ_INT(m, 10 * 2 + 1); /* two per spot, and the outside one */
  bool outside = false, finite = true;
  for (size_t k = 0; k < m; k++) {
    outside |= xo[k] == 5.0;
    finite &= isfinite(xo[k]) && isfinite(yo[k]);
  }
  GD_CHECK(outside && finite);
  plot_path_free(&p);
}

/* min/max per pixel column: every column's extremes kept in index order, nothing outside
   the window, at most two points per column */
static void test_minmax(void) {
  enum { N = 10000, COLS = 100 };
  static double x[N], y[N], xo[2 * COLS], yo[2 * COLS];
  for (size_t i = 0; i < N; i++) {
    x[i] = 0.001 * (double)i;       /* 0 ... 9.999 */
    y[i] = sin(37.0 * x[i]) + 0.001 * (double)(i % 7);
  }
  y[5003] = 50.0;  /* a one-sample peak */
  y[7001] = -40.0;
  size_t m = plot_decimate_minmax(N, x, y, 2.0, 8.0, COLS, xo, yo);
  GD_CHECK(m > COLS && m <= 2 * COLS);
  bool inside = true, ordered = true, peak = false, dip = false;
  for (size_t k = 0; k < m; k++) {
    inside &= xo[k] >= 2.0 && xo[k] <= 8.0;
    if (k) ordered &= xo[k] > xo[k - 1];
    peak |= yo[k] == 50.0;
    dip |= yo[k] == -40.0;
  }
  GD_CHECK(inside && ordered && peak && dip);
  /* per column the largest and smallest samples of the input */
  double w = 6.0 / COLS;
  bool extremes = true;
  for (size_t c = 0; c < COLS; c++) {
    double lo = HUGE_VAL, hi = -HUGE_VAL, dlo = HUGE_VAL, dhi = -HUGE_VAL;
    /* the last column holds its right edge, xmax, too */
    bool last = c + 1 == COLS;
    for (size_t i = 0; i < N; i++)
      if (x[i] >= 2.0 + c * w && (x[i] < 2.0 + (c + 1) * w || (last && x[i] <= 8.0))) {
        lo = fmin(lo, y[i]);
        hi = fmax(hi, y[i]);
      }
    for (size_t k = 0; k < m; k++)
      if (xo[k] >= 2.0 + c * w && (xo[k] < 2.0 + (c + 1) * w || (last && xo[k] <= 8.0))) {
        dlo = fmin(dlo, yo[k]);
        dhi = fmax(dhi, yo[k]);
      }
    if (lo <= hi) extremes &= lo == dlo && hi == dhi;
  }
  GD_CHECK(extremes);
  /* an empty or inverted window, no columns */
  GD_CHECK_EQ_INT(plot_decimate_minmax(N, x, y, 3.0, 3.0, COLS, xo, yo), 0);
  GD_CHECK_EQ_INT(plot_decimate_minmax(N, x, y, 0.0, 1.0, 0, xo, yo), 0);
  GD_CHECK_EQ_INT(plot_decimate_minmax(N, x, y, 20.0, 30.0, COLS, xo, yo), 0);
  /* one sample per column: each kept once; several in one column: its two extremes */
  GD_CHECK_EQ_INT(plot_decimate_minmax(5, x, y, 0.0, 0.005, COLS, xo, yo), 5);
  GD_CHECK_EQ_INT(plot_decimate_minmax(5, x, y, 0.0, 1.0, COLS, xo, yo), 2);
}

/* the envelope of x, y streamed in pieces of `piece` rows against the one call: the same
   count and the same values bit for bit */
static bool envelope_same(size_t n, const double *x, const double *y, double xmin, double xmax,
                          size_t cols, size_t piece) {
  double *xa = malloc(2 * (cols + 1) * sizeof *xa), *ya = malloc(2 * (cols + 1) * sizeof *ya);
  double *xb = malloc(2 * (cols + 1) * sizeof *xb), *yb = malloc(2 * (cols + 1) * sizeof *yb);
  bool same = xa && ya && xb && yb;
  if (same) {
    size_t m = plot_decimate_minmax(n, x, y, xmin, xmax, cols, xa, ya);
    plot_envelope e;
    plot_envelope_begin(&e, xmin, xmax, cols, xb, yb);
    for (size_t i = 0; i < n; i += piece)
      plot_envelope_add(&e, n - i < piece ? n - i : piece, x + i, y + i);
    size_t mb = plot_envelope_end(&e);
    same = m == mb && memcmp(xa, xb, m * sizeof *xa) == 0 && memcmp(ya, yb, m * sizeof *ya) == 0;
  }
  free(xa);
  free(ya);
  free(xb);
  free(yb);
  return same;
}

/* the streamed envelope (plot_envelope) equals plot_decimate_minmax whatever the pieces:
   pieces of one row, of a prime count that cuts pixel columns in the middle, and whole;
   ties (the first row of an extreme kept), a column's minimum after its maximum, NaNs,
   empty columns, rows left and right of the window, a degenerate window */
static void test_envelope_streamed(void) {
  enum { N = 20000, COLS = 1100 };
  static double x[N], y[N];
  for (size_t i = 0; i < N; i++) {
    /* rows denser than the columns, with gaps that leave columns empty */
    x[i] = 0.37 * (double)i + (i > 12000 && i < 12100 ? 400.0 : 0.0) + (i >= 12100 ? 400.0 : 0.0);
    y[i] = sin(0.013 * (double)i) + (double)(i % 5 == 0) * 0.25 - 0.5 * (double)(i % 11 == 0);
  }
  y[777] = NAN;
  y[3000] = y[3001] = 4.0; /* a tie: the first row is the column's maximum */
  y[5001] = -3.0;
  x[9000] = NAN;           /* a non-finite time sends the rest to the last column */
  static const size_t pieces[] = {1, 7, 257, 8192, N};
  const double win[][2] = {{0.0, 0.37 * N + 400.0}, {1000.0, 2000.0}, {-50.0, 3000.0},
                           {3000.0, 3000.0}, {8000.0, 9000.0}};
  bool same = true;
  for (size_t w = 0; w < sizeof win / sizeof win[0]; w++)
    for (size_t p = 0; p < sizeof pieces / sizeof pieces[0]; p++) {
      same &= envelope_same(N, x, y, win[w][0], win[w][1], COLS, pieces[p]);
      same &= envelope_same(N, x, y, win[w][0], win[w][1], 37, pieces[p]);
      same &= envelope_same(8999, x, y, win[w][0], win[w][1], 1, pieces[p]);
    }
  GD_CHECK(same);
  /* no columns */
  GD_CHECK(envelope_same(N, x, y, 0.0, 1.0, 0, 100));
}

/* the largest value per column of a spectrum: its peaks survive */
static void test_max(void) {
  enum { N = 5000, COLS = 50 };
  static double y[N], xo[COLS], yo[COLS];
  for (size_t i = 0; i < N; i++) y[i] = -8.0 + 1e-4 * (double)(i % 13);
  y[1234] = 2.5;
  y[4321] = 1.5;
  double dx = 0.5;
  size_t m = plot_decimate_max(N, dx, y, (double)(N - 1) * dx, COLS, xo, yo);
  GD_CHECK_EQ_INT(m, COLS);
  bool p1 = false, p2 = false, ordered = true;
  for (size_t k = 0; k < m; k++) {
    p1 |= yo[k] == 2.5 && xo[k] == 1234 * dx;
    p2 |= yo[k] == 1.5 && xo[k] == 4321 * dx;
    if (k) ordered &= xo[k] > xo[k - 1];
  }
  GD_CHECK(p1 && p2 && ordered);
}

/* axis ranges and display units */
static void test_range_unit(void) {
  double v[5] = {1.0, 3.0, GD_NAN, 2.0, GD_INF}, lo, hi;
  plot_unit one = {1.0, ""};
  plot_range(v, 0, 5, one, 0.0, &lo, &hi);
  GD_CHECK_CLOSE(lo, 0.9, 0, 1e-12);
  GD_CHECK_CLOSE(hi, 3.1, 0, 1e-12);
  double c[3] = {2.0, 2.0, 2.0};
  plot_range(c, 0, 3, one, 0.0, &lo, &hi);
  GD_CHECK_CLOSE(lo, 1.9, 0, 1e-12);
  GD_CHECK_CLOSE(hi, 2.1, 0, 1e-12);
  plot_range(c, 0, 0, one, 0.0, &lo, &hi);  /* nothing: [0, 1] widened */
  GD_CHECK(lo < 0.0 && hi > 1.0);
  plot_unit u = plot_unit_for("m", 3e-6);
  GD_CHECK(u.factor == 1e6 && strcmp(u.label, "µm") == 0);
  u = plot_unit_for("rad/s", 400.0);
  GD_CHECK(u.factor == 1.0 && strcmp(u.label, "rad/s") == 0);
  u = plot_unit_for("N/m", 4e8);
  GD_CHECK(u.factor == 1e-6 && strcmp(u.label, "N/µm") == 0);
  u = plot_unit_for("N·m", 1e-3);
  GD_CHECK(u.factor == 1.0 && strcmp(u.label, "N·m") == 0);
  u = plot_unit_for("m/s", 0.0);
  GD_CHECK(u.factor == 1.0);
}

int main(void) {
  test_minmax();
  test_envelope_streamed();
  test_max();
  test_range_unit();
  test_circle(1);
  test_circle(4);
  test_random_walk();
  test_degenerate();
  test_points();
  return gd_test_summary();
}
