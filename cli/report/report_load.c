/* SPDX-License-Identifier: GPL-3.0-or-later */
/* report_load.c: what the report reads of each OUTDIR (summary, case, analysis, series) and
   the paper's values, all checked before any file is written */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli.h"
#include "report.h"

bool report_is_file(const char *path) {
  struct stat st;
  return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

void report_outdir_name(const char *outdir, char *name, size_t sz) {
  char buf[128];
  snprintf(buf, sizeof buf, "%s", outdir);
  size_t len = strlen(buf);
  while (len > 1 && buf[len - 1] == '/') buf[--len] = '\0';
  const char *slash = strrchr(buf, '/');
  const char *base = slash ? slash + 1 : buf;
  if (strcmp(base, ".") == 0 || strcmp(base, "..") == 0 || !*base) base = "case";
  snprintf(name, sz, "%s", base);
}

/* parse a whole JSON file; NULL with a message in msg when absent or malformed */
static cJSON *read_json(const char *path, char *msg, size_t msgsz) {
  char *text = NULL;
  gd_error err = {0};
  if (gd_fs_read_file(path, &text, NULL, &err) != GD_OK) {
    snprintf(msg, msgsz, "%s", err.msg);
    return NULL;
  }
  cJSON *root = cJSON_Parse(text);
  if (!root) {
    const char *at = cJSON_GetErrorPtr();
    size_t line = 1;
    for (const char *p = text; at && p < at && *p; p++) line += *p == '\n';
    snprintf(msg, msgsz, "%s:%zu: not valid JSON", path, line);
  }
  free(text);
  return root;
}

/* the case's name (the OUTDIR's base name, "-K" added when an earlier case has it) and its
   figure directory */
static void name_case(report_case *cases, int k, const char *outdir) {
  report_case *rc = &cases[k];
  snprintf(rc->outdir, sizeof rc->outdir, "%s", outdir);
  report_outdir_name(outdir, rc->name, sizeof rc->name);
  for (int j = 0; j < k; j++) {
    if (strcmp(cases[j].name, rc->name) == 0) {
      size_t len = strlen(rc->name);
      snprintf(rc->name + (len < sizeof rc->name - 4 ? len : sizeof rc->name - 4), 4, "-%d",
               (k + 1) % 100);
    }
  }
  snprintf(rc->figdir, sizeof rc->figdir, "figures/%s", rc->name);
}

/* the OUTDIR is a directory holding summary.json and a time series; CLI_OK or CLI_USAGE */
static int check_outdir(const char *outdir) {
  char path[2200];
  if (!gd_fs_is_dir(outdir)) {
    if (access(outdir, F_OK) == 0)
      report_error("%s: not a directory (give the OUTDIR of geardyn simulate or sweep)", outdir);
    else
      report_error("%s: no such output directory (run geardyn simulate CASE -o %s first)",
                   outdir, outdir);
    return CLI_USAGE;
  }
  snprintf(path, sizeof path, "%s/summary.json", outdir);
  if (!report_is_file(path)) {
    report_error("%s: no summary.json: not an output directory of geardyn simulate (or the "
                 "run has not finished)", outdir);
    return CLI_USAGE;
  }
  char ts_h5[1100], ts_csv[1100];
  snprintf(ts_h5, sizeof ts_h5, "%s/timeseries.h5", outdir);
  snprintf(ts_csv, sizeof ts_csv, "%s/timeseries.csv", outdir);
  if (!report_is_file(ts_h5) && !report_is_file(ts_csv)) {
    report_error("%s: no timeseries.h5 or timeseries.csv", outdir);
    return CLI_USAGE;
  }
  return CLI_OK;
}

/* one OUTDIR: summary.json, the stored case, analysis.json (optional), the time series'
   row count (its datasets checked: one missing or of another length is refused before
   drawing; the rows are streamed as the figures are drawn) and the Poincaré samples' columns
   the figures use */
static int load_case(report_case *rc, gd_series *ts, gd_series *pc) {
  int st = check_outdir(rc->outdir);
  if (st != CLI_OK) return st;
  gd_error err = {0};
  if (gd_summary_read(rc->outdir, &rc->summary, &err) != GD_OK) {
    report_error("%s", err.msg);
    return CLI_USAGE;
  }
  /* the case: its mesh table for the k_m figure, and the values the figures are set by */
  gd_error cerr = {0};
  cerr.warn = cli_warn;
  gd_case_default(&rc->kase);
  rc->have_case = gd_outdir_case(rc->outdir, &rc->kase, &cerr) == GD_OK;
  if (!rc->have_case) snprintf(rc->case_msg, sizeof rc->case_msg, "%s", cerr.msg);
  /* analysis.json: the spectra's observable, the regime and the Lyapunov values */
  char path[2200], msg[1400];
  snprintf(path, sizeof path, "%s/analysis.json", rc->outdir);
  if (report_is_file(path)) {
    rc->analysis = read_json(path, msg, sizeof msg);
    if (!rc->analysis) report_warning("%s (its figures and values are skipped)", msg);
  }
  int cols[GD_COLUMNS];
  size_t ncols = report_poincare_columns(cols);
  if (gd_series_read_columns(rc->outdir, "timeseries", NULL, 0, ts, &err) != GD_OK ||
      gd_series_read_columns(rc->outdir, "poincare", cols, ncols, pc, &err) != GD_OK) {
    report_error("%s: %s", rc->outdir, err.msg);
    return CLI_USAGE;
  }
  return CLI_OK;
}

/* a paper-values file found beside an OUTDIR: its object, or NULL after a warning */
static cJSON *found_paper(const char *path, report_set *set) {
  char msg[1400];
  cJSON *p = read_json(path, msg, sizeof msg);
  if (p) snprintf(set->paper_source, sizeof set->paper_source, "%s", path);
  else report_warning("%s", msg);
  return p;
}

/* the paper's values: the file given, else OUTDIR/../paper-values/NAME.json (the case's
   list alone), else OUTDIR/../paper-values.json (the map of every case) */
static int load_paper(const char *paper_file, report_set *set) {
  char msg[1400], path[2200];
  if (paper_file) {
    set->paper = read_json(paper_file, msg, sizeof msg);
    if (!set->paper || !cJSON_IsObject(set->paper)) {
      report_error("%s", set->paper ? "--paper-values: the file must hold one JSON object" : msg);
      return CLI_USAGE;
    }
    snprintf(set->paper_source, sizeof set->paper_source, "%s", paper_file);
    for (int k = 0; k < set->ncases; k++)
      set->cases[k].paper = cJSON_GetObjectItemCaseSensitive(set->paper, set->cases[k].name);
    return CLI_OK;
  }
  for (int k = 0; k < set->ncases; k++) {
    report_case *rc = &set->cases[k];
    snprintf(path, sizeof path, "%s/../paper-values/%s.json", rc->outdir, rc->name);
    if (report_is_file(path)) {
      rc->paper = set->owned_paper[k] = found_paper(path, set);
      continue;
    }
    snprintf(path, sizeof path, "%s/../paper-values.json", rc->outdir);
    if (report_is_file(path)) {
      set->owned_paper[k] = found_paper(path, set);
      rc->paper = cJSON_GetObjectItemCaseSensitive(set->owned_paper[k], rc->name);
    }
  }
  return CLI_OK;
}

int report_load(const char *const *outdirs, int n, const char *paper_file, report_set *set) {
  memset(set, 0, sizeof *set);
  set->cases = calloc((size_t)n, sizeof *set->cases);
  if (!set->cases) {
    report_error("out of memory");
    return CLI_FAIL;
  }
  set->ncases = n;
  for (int k = 0; k < n; k++) {
    name_case(set->cases, k, outdirs[k]);
    int st = load_case(&set->cases[k], &set->series[k], &set->samples[k]);
    if (st != CLI_OK) return st;
  }
  return load_paper(paper_file, set);
}

void report_set_free(report_set *set) {
  for (int k = 0; k < REPORT_MAX_CASES; k++) {
    gd_series_free(&set->series[k]);
    gd_series_free(&set->samples[k]);
    cJSON_Delete(set->owned_paper[k]);
  }
  for (int k = 0; k < set->ncases; k++) {
    cJSON_Delete(set->cases[k].analysis);
    cJSON_Delete(set->cases[k].derived);
  }
  cJSON_Delete(set->paper);
  free(set->cases);
  memset(set, 0, sizeof *set);
}
