/* SPDX-License-Identifier: GPL-3.0-or-later */
/* report_spectra.c: the figures of a case's analysis: the spectrum and the order spectrum
   (the analysis' own, gd_analyze_spectra) and the Lyapunov exponent's running estimate */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <plplot.h>

#include "figures.h"

double report_jnum(const cJSON *root, const char *ptr, double fallback) {
  const cJSON *n = report_json_pointer(root, ptr);
  return cJSON_IsNumber(n) ? n->valuedouble : fallback;
}


/* first array of numbers among the names in obj, with its length */
static const cJSON *num_array(const cJSON *obj, const char *const *names, int *len) {
  for (int i = 0; names[i]; i++) {
    const cJSON *a = cJSON_GetObjectItemCaseSensitive(obj, names[i]);
    if (cJSON_IsArray(a) && cJSON_GetArraySize(a) > 1 && cJSON_IsNumber(cJSON_GetArrayItem(a, 0))) {
      *len = cJSON_GetArraySize(a);
      return a;
    }
  }
  *len = 0;
  return NULL;
}

enum { MAX_PEAKS = GD_ANALYSIS_MAX_PEAKS };

/* a curve in display units, with labelled marks (spectral peaks) and a reference line */
typedef struct curve_fig {
  double *x, *y;                 /* n points, display units */
  double *y_log;                 /* a spectrum's log amplitudes (owned), decimated into y */
  size_t n;
  double px[MAX_PEAKS], py[MAX_PEAKS];
  char plabel[MAX_PEAKS][40];
  size_t np;
  bool logy;                     /* y holds log10 values: label the axis as a log axis */
  double ybottom;                /* lowest y shown (the floor of a log spectrum) */
  double ref, band;              /* horizontal reference +- band (NAN: none) */
  char title[256], xlabel[128], ylabel[128], note[128];
} curve_fig;

static void draw_curve(void *ctx) {
  curve_fig *f = ctx;
  plot_unit one = {1.0, ""};
  double xlo = INFINITY, xhi = -INFINITY, ylo = INFINITY, yhi = -INFINITY;
  for (size_t i = 0; i < f->n; i++) {
    if (!isfinite(f->x[i]) || !isfinite(f->y[i])) continue;
    xlo = fmin(xlo, f->x[i]);
    xhi = fmax(xhi, f->x[i]);
    ylo = fmin(ylo, f->y[i]);
    yhi = fmax(yhi, f->y[i]);
  }
  if (isfinite(f->ref)) {
    ylo = fmin(ylo, f->ref - f->band);
    yhi = fmax(yhi, f->ref + f->band);
  }
  if (isfinite(f->ybottom)) ylo = f->ybottom;
  if (!(xhi > xlo)) xhi = xlo + 1;
  if (!(yhi > ylo)) {
    ylo -= 1;
    yhi += 1;
  }
  double span = yhi - ylo;
  if (!isfinite(f->ybottom)) ylo -= 0.05 * span;
  yhi += (f->np ? 0.16 : 0.06) * span;
  plot_page_title(f->title);
  plot_panel(0, 0, 1, 1);
  plwind(xlo, xhi, ylo, yhi);
  if (isfinite(f->ref) && f->band > 0) plot_rect(xlo, xhi, f->ref - f->band, f->ref + f->band, PLOT_SHADE);
  plcol0(PLOT_GRID);
  plbox("g", 0.0, 0, "g", 0.0, 0);
  plcol0(PLOT_BLACK);
  plsxax(5, 0);
  plsyax(5, 0);
  plbox("bcnst", 0.0, 0, f->logy ? "bclnstv" : "bcnstv", 0.0, 0);
  plmtex("b", 2.8, 0.5, 0.5, f->xlabel);
  plmtex("l", 5.0, 0.5, 0.5, f->ylabel);
  if (f->n > 0) plot_line(f->n, f->x, one, 0.0, f->y, one, 0.0, PLOT_DARKBLUE, 1.2);
  if (isfinite(f->ref)) {
    double rx[2] = {xlo, xhi}, ry[2] = {f->ref, f->ref};
    pllsty(2);
    plot_line(2, rx, one, 0.0, ry, one, 0.0, PLOT_RED, 1.4);
    pllsty(1);
  }
  /* the peaks: a red dot and the harmonic they match, strongest first (labels of weaker
     peaks that would overlap a stronger one's are left out) */
  double placed[MAX_PEAKS];
  size_t nplaced = 0;
  double min_sep = 0.035 * (xhi - xlo);
  for (size_t i = 0; i < f->np; i++) {
    if (f->px[i] < xlo || f->px[i] > xhi) continue;
    double y = fmax(f->py[i], ylo);
    plot_points(1, &f->px[i], one, 0.0, &y, one, 0.0, PLOT_RED, 0.9);
    bool clash = false;
    for (size_t k = 0; k < nplaced; k++) clash |= fabs(placed[k] - f->px[i]) < min_sep;
    if (clash || !f->plabel[i][0]) continue;
    placed[nplaced++] = f->px[i];
    plcol0(PLOT_BLACK);
    plschr(0.0, 0.5);
    plptex(f->px[i], y + 0.025 * (yhi - ylo), 1.0, 0.0, 0.5, f->plabel[i]);
    plschr(0.0, 0.62);
  }
  if (f->note[0]) plot_note(0.01, 0.955, f->note);
}

/* fill f from spectrum s (bins df apart, amplitudes in SI unit si) up to xmax: log10 of the
   amplitude in a readable unit, the floor 8 decades below the largest line; 0, or -1 after
   printing why (f->y_log, the log amplitudes, is the caller's to free) */
static int curve_from_spectrum(curve_fig *f, const gd_spectrum *s, const char *si, double xmax,
                               case_data *d, const gd_peak *peaks, size_t npeaks) {
  double amax = 0;
  size_t nb = s->n;
  if (xmax > 0 && (size_t)(xmax / s->df) + 1 < nb) nb = (size_t)(xmax / s->df) + 1;
  for (size_t i = 1; i < nb; i++) amax = fmax(amax, s->amp[i]);
  plot_unit u = plot_unit_for(si, amax);
  double lmax = amax > 0 ? log10(amax * u.factor) : 0.0, lfloor = lmax - 8.0;
  double *ly = f->y_log = malloc(nb * sizeof *ly);
  if (!ly) {
    report_error("out of memory for a spectrum of %zu bins", nb);
    return -1;
  }
  for (size_t i = 0; i < nb; i++) {
    double a = s->amp[i] * u.factor;
    ly[i] = a > 0 ? fmax(log10(a), lfloor) : lfloor;
  }
  ly[0] = lfloor; /* the mean was removed */
  f->x = d->dx;
  f->y = d->dy;
  f->n = plot_decimate_max(nb, s->df, ly, (double)(nb - 1) * s->df, PLOT_COLUMNS, d->dx, d->dy);
  f->logy = true;
  f->ybottom = lfloor;
  f->ref = NAN;
  f->band = 0;
  f->np = 0;
  for (size_t i = 0; i < npeaks && f->np < MAX_PEAKS; i++) {
    double a = peaks[i].amplitude * u.factor;
    f->px[f->np] = peaks[i].frequency;
    f->py[f->np] = a > 0 ? fmax(log10(a), lfloor) : lfloor;
    snprintf(f->plabel[f->np], sizeof f->plabel[0], "%s", peaks[i].label);
    f->np++;
  }
  snprintf(f->ylabel, sizeof f->ylabel, "amplitude [%s] (log scale)", u.label);
  return 0;
}

/* what both spectra are taken of: the signal (its unit), the mesh order z1 and the mesh and
   drive frequencies that label the peaks, with the analysis' spectra and peaks */
typedef struct spectrum_src {
  const char *signal, *unit;
  int z1;
  gd_analysis *an;
  gd_spectrum sp, so;
} spectrum_src;

/* the amplitude spectrum over time */
static int spectrum_figure(const char *stage, case_data *d, spectrum_src *in) {
  report_case *rc = d->rc;
  const gd_analysis *an = in->an;
  curve_fig f;
  memset(&f, 0, sizeof f);
  double fmax = an->mesh_frequency > 0 ? 3.6 * an->mesh_frequency : 0.0;
  if (curve_from_spectrum(&f, &in->sp, in->unit, fmax, d, an->peaks, an->n_peaks) != 0)
    return -1;
  snprintf(f.title, sizeof f.title, "%s: spectrum of %s over the steady state", rc->name,
           in->signal);
  snprintf(f.xlabel, sizeof f.xlabel, "frequency [Hz]");
  snprintf(f.note, sizeof f.note, "f#dm#u = %.1f Hz, f#dT#u = %.1f Hz; %zu segment%s",
           an->mesh_frequency, an->drive_frequency, an->spectrum_segments,
           an->spectrum_segments == 1 ? "" : "s averaged");
  char cap[320];
  snprintf(cap, sizeof cap, "Amplitude spectrum of %s over the steady window (Hann window%s, "
           "envelope per pixel column); peaks labelled as mesh (fm) and drive (fT) harmonics "
           "and sidebands.", in->signal,
           an->spectrum_segments > 1 ? ", the mean power of equal segments" : "");
  int status = report_draw_figure(stage, rc, "spectrum", cap, FIG_H, draw_curve, &f);
  free(f.y_log);
  return status;
}

/* the order spectrum: the signal resampled on the absolute gear-1 angle */
static int order_spectrum_figure(const char *stage, case_data *d, spectrum_src *in) {
  report_case *rc = d->rc;
  const gd_analysis *an = in->an;
  if (!in->so.amp) {
    report_note(rc, "order spectrum skipped: gear 1 turns less than a revolution in the steady "
                    "window, or not monotonically");
    return 0;
  }
  curve_fig f;
  memset(&f, 0, sizeof f);
  if (curve_from_spectrum(&f, &in->so, in->unit, in->z1 > 0 ? 3.6 * in->z1 : 0.0, d,
                          an->order_peaks, an->n_order_peaks) != 0)
    return -1;
  snprintf(f.title, sizeof f.title, "%s: order spectrum of %s (per revolution of gear 1)",
           rc->name, in->signal);
  snprintf(f.xlabel, sizeof f.xlabel, "order [cycles per revolution of gear 1]");
  snprintf(f.note, sizeof f.note, "mesh order z#d1#u = %d", in->z1);
  int status = report_draw_figure(stage, rc, "order_spectrum",
                  "Order spectrum: the signal resampled on the gear-1 angle, so that the mesh "
                  "order z1 and its harmonics stay sharp while the speed varies.",
                  FIG_H, draw_curve, &f);
  free(f.y_log);
  return status;
}

/* spectrum and order spectrum of the steady window, as the analysis takes them
   (gd_analyze_spectra: the same window, segments, resampling and peaks as analysis.json, in
   bounded memory), of the observable analysis.json names (dte without one) */
int report_spectrum_figures(const char *stage, case_data *d) {
  report_case *rc = d->rc;
  const cJSON *obs = report_json_pointer(rc->analysis, "/spectrum/observable");
  spectrum_src in;
  memset(&in, 0, sizeof in);
  in.signal = cJSON_IsString(obs) && report_column(obs->valuestring) >= 0 ? obs->valuestring
                                                                           : "dte";
  const char *unit = gd_column_unit(report_column(in.signal));
  in.unit = unit ? unit : "";
  in.z1 = rc->have_case ? rc->kase.gear1.teeth : 0;
  in.an = malloc(sizeof *in.an);
  if (!in.an) {
    report_error("out of memory");
    return -1;
  }
  gd_analyze_opts o;
  gd_analyze_opts_default(&o);
  o.lyapunov = false;
  o.write_json = false;
  o.observable = in.signal;
  gd_error err = {0};
  int status = 0;
  if (gd_analyze_spectra(rc->outdir, &o, in.an, &in.sp, &in.so, &err) == GD_OK) {
    status = spectrum_figure(stage, d, &in);
    status |= order_spectrum_figure(stage, d, &in);
  } else {
    report_note(rc, "spectra skipped: %s", err.msg);
  }
  gd_spectrum_free(&in.sp);
  gd_spectrum_free(&in.so);
  free(in.an);
  return status;
}

/* the Lyapunov running estimate against time, when analysis.json carries it */
int report_lyapunov_figure(const char *stage, case_data *d) {
  report_case *rc = d->rc;
  const cJSON *ly = cJSON_GetObjectItemCaseSensitive(rc->analysis, "lyapunov");
  if (!rc->analysis) {
    report_note(rc, "no analysis.json: regime, 0-1 test and Lyapunov values left out (run "
                  "geardyn analyze %s)", rc->outdir);
    return 0;
  }
  static const char *const tx[] = {"t_s", "time_s", "t", "time", NULL};
  static const char *const vy[] = {"running", "estimate", "values", "lambda", "running_estimate", NULL};
  static const char *const sub[] = {"convergence", "running", "history", NULL};
  const cJSON *conv = ly;
  for (int i = 0; sub[i] && cJSON_IsObject(ly); i++) {
    const cJSON *c = cJSON_GetObjectItemCaseSensitive(ly, sub[i]);
    if (cJSON_IsObject(c)) {
      conv = c;
      break;
    }
  }
  int nt = 0, nv = 0;
  const cJSON *ta = cJSON_IsObject(conv) ? num_array(conv, tx, &nt) : NULL;
  const cJSON *va = cJSON_IsObject(conv) ? num_array(conv, vy, &nv) : NULL;
  if (!ta || !va) {
    report_note(rc, "analysis.json holds no running Lyapunov estimate: convergence figure skipped");
    return 0;
  }
  size_t m = (size_t)(nt < nv ? nt : nv);
  curve_fig f;
  memset(&f, 0, sizeof f);
  f.x = malloc(m * sizeof(double));
  f.y = malloc(m * sizeof(double));
  if (!f.x || !f.y) {
    free(f.x);
    free(f.y);
    report_error("out of memory");
    return -1;
  }
  for (size_t i = 0; i < m; i++) {
    f.x[i] = cJSON_GetArrayItem(ta, (int)i)->valuedouble;
    const cJSON *v = cJSON_GetArrayItem(va, (int)i);
    f.y[i] = cJSON_IsNumber(v) ? v->valuedouble : (double)NAN;
  }
  f.n = m;
  f.ybottom = NAN;
  f.ref = report_jnum(ly, "/largest", NAN);
  double u = report_jnum(ly, "/uncertainty", NAN);
  f.band = isfinite(u) ? u : 0.0;
  snprintf(f.title, sizeof f.title, "%s: largest Lyapunov exponent, running estimate", rc->name);
  snprintf(f.xlabel, sizeof f.xlabel, "time of the re-run [s]");
  snprintf(f.ylabel, sizeof f.ylabel, "λ#d1#u [1/s]");
  snprintf(f.note, sizeof f.note, "red dashes: reported value; band: its uncertainty");
  int status = report_draw_figure(stage, rc, "lyapunov",
                      "Largest Lyapunov exponent transverse to the free rotation: running estimate "
                      "against time, the reported value (red dashes) and its uncertainty (band).",
                      FIG_H, draw_curve, &f);
  free(f.x);
  free(f.y);
  return status;
}

