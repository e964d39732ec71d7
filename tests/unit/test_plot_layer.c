/* SPDX-License-Identifier: GPL-3.0-or-later */
/* test_plot_layer.c: the report's phase-portrait drawing (cli/report/plot.c): a long
   synthetic trajectory drawn segment by segment straight onto the page, against the
   report's way (every segment rasterised into a plot_layer in strokes of
   PLOT_TRAJECTORY_STROKE segments, the layer composited as one image), the pages rendered
   by PLplot's memcairo device (cairo's image rasteriser, as the PNG figures), compared
   pixel by pixel (doc/report.md, "Phase portraits") */
#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <plplot.h>

#include "gd_test.h"
#include "plot.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

enum { W = 1200, H = 800 };

/* under LeakSanitizer: the font caches fontconfig and pango keep for PLplot's cairo text, and
   what libltdl keeps of the drivers PLplot loads, are never freed by design; they are not
   geardyn's leaks (the same list as tests/cli/test_report.sh's) */
const char *__lsan_default_suppressions(void);
__attribute__((visibility("default"))) const char *__lsan_default_suppressions(void) {
  return "leak:libfontconfig.so\nleak:libpango\nleak:libcairo\nleak:libglib\nleak:libgobject\n"
         "leak:libharfbuzz\nleak:libltdl.so\n";
}

/* the report's portrait line width (cli/report/report_figures.c) */
#define WIDTH 0.6

typedef struct scene {
  size_t n;
  const double *x, *y;
  bool layered;      /* false: every segment on the page; true: into a layer */
  size_t stroke;     /* segments per stroke */
  plot_layer layer;
  bool layer_done;
} scene;

static const plot_unit UNIT = {1.0, "m"};

static void window(void) {
  plot_panel(0, 0, 1, 1);
  plwind(-1.6, 1.6, -1.3, 1.5);
}

static void draw_trajectory(void *ctx) {
  scene *s = ctx;
  window();
  plot_line_strokes(s->n, s->x, UNIT, 0.0, s->y, UNIT, 0.0, PLOT_DARKBLUE, WIDTH, s->stroke);
}

static void draw_page(void *ctx) {
  scene *s = ctx;
  plot_page_title("a synthetic phase portrait");
  window();
  plot_axes ax = {-1.6, 1.6, -1.3, 1.5, "x [m]", "y [m/s]", NULL};
  plot_axes_draw(&ax);
  if (!s->layered) {
    plot_line_strokes(s->n, s->x, UNIT, 0.0, s->y, UNIT, 0.0, PLOT_DARKBLUE, WIDTH, s->stroke);
  } else {
    char msg[128];
    if (!s->layer_done) {
      s->layer_done = true;
      GD_CHECK(plot_layer_render(&s->layer, W, H, PLOT_DARKBLUE, draw_trajectory, s, msg,
                                 sizeof msg) == 0);
    }
    plot_layer_draw(&s->layer);
  }
  /* something drawn over the trajectory, as the portraits' last 0.1 s and Poincaré dots */
  double lx[2] = {-1.5, 1.5}, ly[2] = {1.4, -1.2};
  plot_line(2, lx, UNIT, 0.0, ly, UNIT, 0.0, PLOT_LIGHTBLUE, 1.3);
}

/* the page of scene s as RGB bytes (memcairo, on white) */
static unsigned char *render(scene *s) {
  unsigned char *rgb = malloc(3 * (size_t)W * H);
  if (!rgb) return NULL;
  memset(rgb, 255, 3 * (size_t)W * H);
  PLINT strm = 0;
  plmkstrm(&strm);
  plsdev("memcairo");
  plsmem(W, H, rgb);
  plscolbg(255, 255, 255);
  plinit();
  pladv(0);
  plschr(0.0, 0.62);
  /* the report's palette: plot_layer_render sets it in its own stream, the page here */
  plscmap0n(16);
  plscol0a(PLOT_BLACK, 0, 0, 0, 1.0);
  plscol0a(PLOT_DARKBLUE, 16, 42, 140, 1.0);
  plscol0a(PLOT_LIGHTBLUE, 92, 182, 255, 1.0);
  plscol0a(PLOT_GRID, 222, 222, 222, 1.0);
  draw_page(s);
  plend1();
  return rgb;
}

/* the largest channel difference of two pages and how many pixels differ by more than tol */
static int compare(const unsigned char *a, const unsigned char *b, int tol, size_t *over,
                   size_t *differ) {
  int worst = 0;
  *over = *differ = 0;
  for (size_t p = 0; p < (size_t)W * H; p++) {
    int d = 0;
    for (int c = 0; c < 3; c++) {
      int e = abs((int)a[3 * p + c] - (int)b[3 * p + c]);
      if (e > d) d = e;
    }
    if (d > worst) worst = d;
    if (d > 0) (*differ)++;
    if (d > tol) (*over)++;
  }
  return worst;
}

/* 1.2 M points, as 600 s of rows at 2 kHz: a limit cycle retraced 7500 times (80 points a
   turn), a band that a fast small oscillation fills as the curve drifts (the aliased mesh
   mode of a long run), and a sparse spiral whose turns are pixels apart */
static size_t trajectory(double *x, double *y) {
  size_t n = 0;
  for (size_t k = 0; k < 600000; k++, n++) {
    double a = 2 * M_PI * (double)k / 80.0;
    x[n] = -0.8 + 0.5 * cos(a) + 0.02 * cos(7 * a);
    y[n] = 0.7 + 0.4 * sin(a);
  }
  for (size_t k = 0; k < 500000; k++, n++) {
    double u = (double)k / 500000.0, a = 2 * M_PI * 3 * u;
    x[n] = 0.2 + 0.9 * cos(a) * (0.6 + 0.4 * u) + 0.004 * sin(2 * M_PI * (double)k / 2.7);
    y[n] = -0.3 + 0.5 * sin(a) + 0.012 * sin(2 * M_PI * (double)k / 3.3);
  }
  for (size_t k = 0; k < 100000; k++, n++) {
    double u = (double)k / 100000.0, a = 2 * M_PI * 40 * u;
    x[n] = 0.9 + (0.05 + 0.5 * u) * cos(a);
    y[n] = 0.6 + (0.05 + 0.5 * u) * sin(a);
  }
  return n;
}

/* the trajectory given to a plot_stroker in pieces of `piece` points, as the report streams
   a long run's rows chunk by chunk into the portrait's layer */
typedef struct pieces {
  size_t n, piece;
  const double *x, *y;
} pieces;

static void draw_pieces(void *ctx) {
  pieces *p = ctx;
  window();
  plot_stroker st;
  plot_stroker_begin(&st, UNIT, 0.0, UNIT, 0.0, PLOT_DARKBLUE, WIDTH, PLOT_TRAJECTORY_STROKE);
  for (size_t i = 0; i < p->n; i += p->piece)
    plot_stroker_add(&st, p->n - i < p->piece ? p->n - i : p->piece, p->x + i, p->y + i);
  plot_stroker_end(&st);
}

/* a layer drawn from pieces equals the layer drawn whole, byte for byte: pieces of one
   point, of a prime count that cuts strokes in the middle, of whole strokes, and one piece;
   n chosen so that the last stroke is partial, and so that it is a single point */
static void test_streamed_layer(const double *x, const double *y) {
  static const size_t counts[] = {200003, 200001, 2};
  static const size_t sizes[] = {1, 8191, 32 * 64, 300000};
  char msg[128];
  for (size_t c = 0; c < sizeof counts / sizeof counts[0]; c++) {
    scene whole = {counts[c], x, y, true, PLOT_TRAJECTORY_STROKE, {0}, false};
    plot_layer ref;
    GD_CHECK(plot_layer_render(&ref, W, H, PLOT_DARKBLUE, draw_trajectory, &whole, msg,
                               sizeof msg) == 0);
    size_t ink = 0;
    for (size_t p = 0; ref.alpha && p < (size_t)W * H; p++) ink += ref.alpha[p] != 0;
    if (counts[c] > 10) printf("streamed layer: %zu points, %zu pixels inked\n", counts[c], ink);
    GD_CHECK(counts[c] < 10 || ink > 5000);
    for (size_t k = 0; k < sizeof sizes / sizeof sizes[0]; k++) {
      pieces pc = {counts[c], sizes[k], x, y};
      plot_layer got;
      GD_CHECK(plot_layer_render(&got, W, H, PLOT_DARKBLUE, draw_pieces, &pc, msg,
                                 sizeof msg) == 0);
      GD_CHECK(ref.alpha && got.alpha &&
               memcmp(ref.alpha, got.alpha, (size_t)W * H) == 0);
      plot_layer_free(&got);
    }
    plot_layer_free(&ref);
  }
}

/* the pixels of b against a, printed; the count of those off by more than 2 */
static size_t report(const char *what, const unsigned char *a, const unsigned char *b,
                     size_t ink, int *worst) {
  size_t over, differ;
  *worst = compare(a, b, 2, &over, &differ);
  printf("%s: worst channel difference %d, %zu pixels differ, %zu by more than 2, of %zu "
         "inked\n", what, *worst, differ, over, ink);
  return over;
}

int main(void) {
  double *x = malloc(1200000 * sizeof *x), *y = malloc(1200000 * sizeof *y);
  if (!x || !y) return 1;
  size_t n = trajectory(x, y);
  test_streamed_layer(x + 500000, y + 500000); /* the cycle's end and the band's start */
  /* every segment on the page in strokes of 4096 points (plot_line's) and of the layer's
     length, and the report's layer */
  scene page = {n, x, y, false, 4095, {0}, false};
  scene page_short = {n, x, y, false, PLOT_TRAJECTORY_STROKE, {0}, false};
  scene lay = {n, x, y, true, PLOT_TRAJECTORY_STROKE, {0}, false};
  unsigned char *a = render(&page), *s = render(&page_short), *b = render(&lay);
  GD_CHECK(a && s && b);
  if (a && s && b) {
    size_t ink = 0;
    for (size_t p = 0; p < (size_t)W * H; p++) ink += a[3 * p] != 255 || a[3 * p + 2] != 255;
    GD_CHECK(ink > 50000);
    int w_layer, w_stroke, w_both;
    /* the layer alone (the same strokes): a channel off by 2 or less, as the layer's
       opacity is rounded to 1/255, recovered from a channel of 239 levels and composited
       once, where the page rounds each channel at every pass; more than 2 only where
       thousands of faint passes over one pixel (the limit cycle's edges, retraced 7500
       times) let the page's per-channel rounding drift off the colour's hue */
    size_t o_layer = report("layer vs the page, same strokes", s, b, ink, &w_layer);
    GD_CHECK(o_layer < ink / 100);
    GD_CHECK(w_layer < 96);
    /* the stroke length alone, between two drawings of every segment: where a stroke
       crosses itself it covers a pixel once, separate strokes accumulate; this is how far
       the same trajectory's picture depends on how it is cut into strokes */
    size_t o_stroke = report("page in strokes of 32 vs of 4095 segments", a, s, ink, &w_stroke);
    /* the report's figure against the page of long strokes: no further from it than the
       stroke length alone takes the picture (the layer adds its rounding only) */
    size_t o_both = report("the report's layer vs the page of long strokes", a, b, ink, &w_both);
    GD_CHECK(o_both <= o_stroke + o_layer);
    GD_CHECK(w_both <= w_stroke + w_layer);
  }
  if (getenv("GD_TEST_DUMP")) {
    const unsigned char *pg[3] = {a, s, b};
    for (int k = 0; k < 3 && a && s && b; k++) {
      char fn[64];
      snprintf(fn, sizeof fn, "test_plot_layer_%d.ppm", k);
      FILE *fp = fopen(fn, "wb");
      if (!fp) continue;
      fprintf(fp, "P6 %d %d 255\n", W, H);
      fwrite(pg[k], 3, (size_t)W * H, fp);
      fclose(fp);
    }
  }
  plot_layer_free(&lay.layer);
  free(a);
  free(s);
  free(b);
  free(x);
  free(y);
  return gd_test_summary();
}
