/* SPDX-License-Identifier: GPL-3.0-or-later */
/* json_analysis.c: gd_analysis as the text of analysis.json (gd_analysis_json) and its
   writer (gd_analysis_write_json) */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>

#include "gd_internal.h"
#include "geardyn/gd_json.h"
#include "json_text.h"
#include "summary.h"

static cJSON *peaks_json(const gd_peak *pk, size_t n, const char *fkey) {
  cJSON *arr = cJSON_CreateArray();
  for (size_t i = 0; arr && i < n; i++) {
    cJSON *p = cJSON_CreateObject();
    (void)gdi_json_num(p, fkey, pk[i].frequency);
    (void)gdi_json_num(p, "amplitude", pk[i].amplitude);
    if (pk[i].label[0])
      cJSON_AddStringToObject(p, "label", pk[i].label);
    else
      cJSON_AddNullToObject(p, "label");
    cJSON_AddItemToArray(arr, p);
  }
  return arr;
}

/* the evidence the regime rests on */
static void evidence_json(cJSON *root, const gd_analysis *a) {
  cJSON *ev = cJSON_AddObjectToObject(root, "evidence");
  cJSON_AddStringToObject(ev, "reason", a->reason);
  cJSON *per = cJSON_AddObjectToObject(ev, "periodicity");
  if (a->period > 0)
    cJSON_AddNumberToObject(per, "period", a->period);
  else
    cJSON_AddNullToObject(per, "period");
  (void)gdi_json_num(per, "residual", a->period_residual);
  cJSON_AddNumberToObject(per, "max_period", a->period_max);
  cJSON_AddNumberToObject(per, "tolerance", 1e-3);
  cJSON_AddStringToObject(per, "strobe", a->strobe);
  (void)gdi_json_num(per, "strobe_period_s", a->strobe_period);
  (void)gdi_json_num(ev, "zero_one_K", a->zero_one.K);
  (void)gdi_json_num(ev, "lyapunov_largest", a->lyapunov_done ? a->lyapunov.largest : (double)GD_NAN);
  (void)gdi_json_num(ev, "lyapunov_uncertainty", a->lyapunov_done ? a->lyapunov.uncertainty : (double)GD_NAN);
  cJSON_AddNumberToObject(ev, "spectral_lines", (double)a->spectral_lines);
  (void)gdi_json_num(ev, "broadband_floor", a->broadband_floor);
}

/* the Lyapunov exponent and its running estimate; null when there is none */
static void lyapunov_json(cJSON *root, const gd_analysis *a) {
  if (!a->lyapunov_done) {
    cJSON_AddNullToObject(root, "lyapunov");
    return;
  }
  cJSON *ly = cJSON_AddObjectToObject(root, "lyapunov");
  (void)gdi_json_num(ly, "largest", a->lyapunov.largest);
  (void)gdi_json_num(ly, "uncertainty", a->lyapunov.uncertainty);
  (void)gdi_json_num(ly, "block_stderr", a->lyapunov.block_stderr);
  (void)gdi_json_num(ly, "running_final", a->lyapunov.running_final);
  (void)gdi_json_num(ly, "running_spread", a->lyapunov.running_spread);
  (void)gdi_json_num(ly, "fit_offset", a->lyapunov.fit_offset);
  (void)gdi_json_num(ly, "fit_from_s", a->lyapunov.fit_from);
  (void)gdi_json_num(ly, "window_s", a->lyapunov.window);
  (void)gdi_json_num(ly, "interval_s", a->lyapunov.interval);
  cJSON_AddNumberToObject(ly, "intervals", (double)a->lyapunov.intervals);
  cJSON_AddBoolToObject(ly, "open_loop_load", !a->lyapunov_load_closed);
  cJSON_AddStringToObject(ly, "metric",
                          "mass-weighted (q, v), rigid rotation projected out");
  /* the running estimate (decimated), for the convergence figure of geardyn report */
  const gd_lyap_running *lr = &a->lyapunov_running;
  if (lr->n > 0) {
    cJSON *run = cJSON_AddObjectToObject(ly, "running");
    cJSON *ts = cJSON_AddArrayToObject(run, "t_s");
    cJSON *es = cJSON_AddArrayToObject(run, "estimate");
    for (size_t k = 0; k < lr->n && ts && es; k++) {
      cJSON_AddItemToArray(ts, cJSON_CreateNumber(lr->t[k]));
      cJSON_AddItemToArray(es, isfinite(lr->estimate[k]) ? cJSON_CreateNumber(lr->estimate[k])
                                                          : cJSON_CreateNull());
    }
  }
}

/* the 0-1 test and the impact counts */
static void zero_one_impacts_json(cJSON *root, const gd_analysis *a) {
  cJSON *zo = cJSON_AddObjectToObject(root, "zero_one_test");
  (void)gdi_json_num(zo, "K", a->zero_one.K);
  (void)gdi_json_num(zo, "K_q1", a->zero_one.K_q1);
  (void)gdi_json_num(zo, "K_q3", a->zero_one.K_q3);
  cJSON_AddStringToObject(zo, "observable", a->observable);
  cJSON_AddNumberToObject(zo, "samples", (double)a->zero_one.samples);
  cJSON_AddNumberToObject(zo, "n_cut", (double)a->zero_one.n_cut);

  cJSON *im = cJSON_AddObjectToObject(root, "impacts");
  cJSON_AddNumberToObject(im, "periods", (double)a->impacts.periods);
  cJSON_AddNumberToObject(im, "none", (double)a->impacts.none);
  cJSON_AddNumberToObject(im, "single_sided", (double)a->impacts.single_sided);
  cJSON_AddNumberToObject(im, "double_sided", (double)a->impacts.double_sided);
  (void)gdi_json_num(im, "contact_loss_fraction", a->impacts.contact_loss_fraction);
  (void)gdi_json_num(im, "back_contact_fraction", a->impacts.back_contact_fraction);
  cJSON_AddNumberToObject(im, "separations", (double)a->impacts.separations);
  (void)gdi_json_num(im, "separations_per_mesh_cycle", a->impacts.separations_per_mesh_cycle);
}

/* the spectrum and the order spectrum with their peaks */
static void spectra_json(cJSON *root, const gd_analysis *a) {
  cJSON *sp = cJSON_AddObjectToObject(root, "spectrum");
  cJSON_AddStringToObject(sp, "observable", a->observable);
  (void)gdi_json_num(sp, "window_s", a->window_to - a->window_from);
  (void)gdi_json_num(sp, "from_s", a->window_from);
  (void)gdi_json_num(sp, "to_s", a->window_to);
  (void)gdi_json_num(sp, "resolution_hz", a->resolution_hz);
  cJSON_AddNumberToObject(sp, "segments", (double)a->spectrum_segments);
  (void)gdi_json_num(sp, "mesh_frequency_hz", a->mesh_frequency);
  (void)gdi_json_num(sp, "drive_frequency_hz", a->drive_frequency);
  cJSON_AddItemToObject(sp, "peaks", peaks_json(a->peaks, a->n_peaks, "frequency_hz"));

  cJSON *os = cJSON_AddObjectToObject(root, "order_spectrum");
  cJSON_AddStringToObject(os, "observable", a->observable);
  (void)gdi_json_num(os, "resolution_orders", a->order_resolution);
  cJSON_AddNumberToObject(os, "segments", (double)a->spectrum_segments);
  cJSON_AddItemToObject(os, "peaks", peaks_json(a->order_peaks, a->n_order_peaks, "order"));
}

int gd_analysis_json(const gd_analysis *a, char **json, gd_error *err) {
  if (json) *json = NULL;
  if (!a || !json) GD_FAIL(err, GD_EINVAL, "analysis json: nothing to write");
  cJSON *root = cJSON_CreateObject();
  if (!root) GD_FAIL(err, GD_ENOMEM, "analysis json: out of memory");
  cJSON_AddStringToObject(root, "regime", a->regime);
  /* a run that did not complete, analysed as far as it went */
  cJSON_AddBoolToObject(root, "partial", a->partial);
  if (a->run_status[0])
    cJSON_AddStringToObject(root, "run_status", a->run_status);
  else
    cJSON_AddNullToObject(root, "run_status");
  evidence_json(root, a);
  lyapunov_json(root, a);
  zero_one_impacts_json(root, a);
  spectra_json(root, a);
  cJSON *fat = gdi_fatigue_json(&a->fatigue);
  if (fat) cJSON_AddItemToObject(root, "fatigue", fat);
  return gdi_json_text(root, json, "analysis json", err);
}

int gd_analysis_write_json(const gd_analysis *a, FILE *out, gd_error *err) {
  if (!a || !out) GD_FAIL(err, GD_EINVAL, "analysis json: nothing to write");
  char *text = NULL;
  int rc = gd_analysis_json(a, &text, err);
  if (rc != GD_OK) return rc;
  int ok = fputs(text, out) >= 0;
  gd_free(text);
  if (!ok) GD_FAIL(err, GD_EIO, "analysis json: write failed");
  return GD_OK;
}
