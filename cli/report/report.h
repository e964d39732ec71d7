/* SPDX-License-Identifier: GPL-3.0-or-later */
/* report.h: `geardyn report`: the cases it loads, its figures, its pages, and the links
   between the cases' page and the sweeps' pages */
#ifndef GEARDYN_CLI_REPORT_H_
#define GEARDYN_CLI_REPORT_H_

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

#include <cJSON.h>
#include <geardyn/geardyn.h>

enum { REPORT_MAX_CASES = 32, REPORT_MAX_FIGURES = 24, REPORT_MAX_NOTES = 16 };

/* one figure of a case: file base name (without extension) and a one-line caption */
typedef struct report_figure {
  char name[64];
  char caption[512];
} report_figure;

/* everything the page shows for one OUTDIR */
typedef struct report_case {
  char name[128];        /* the OUTDIR's base name, also the figure sub-directory */
  char outdir[1024];     /* as given on the command line */
  char figdir[1100];     /* figures, relative to the report directory */
  gd_summary summary;    /* summary.json */
  gd_case kase;          /* the case stored in the OUTDIR (case.yaml), if have_case */
  bool have_case;
  char case_msg[512];    /* why the case could not be loaded (!have_case) */
  bool bad_series;       /* its time series proved unreadable while the figures read it:
                            a refusal of the input (exit 2), not a failure of the report */
  cJSON *analysis;       /* analysis.json or NULL (owned) */
  cJSON *derived;        /* values the report computes itself (owned) */
  const cJSON *paper;    /* this case's list in the paper-values file, or NULL (borrowed) */
  report_figure figures[REPORT_MAX_FIGURES];
  int nfigures;
  char notes[REPORT_MAX_NOTES][256]; /* figures skipped and why */
  int nnotes;
} report_case;

/* a link from one report page to another */
typedef struct report_link {
  char href[2048];  /* relative to the page that shows the link, URL-encoded */
  char name[256];   /* the text shown (a sweep's directory base name) */
  char dir[1024];   /* the linked page's output directory, as given on the command line */
} report_link;

/* ---- messages (cmd_report.c) ---- */

/* "geardyn: report: MESSAGE" / "geardyn: warning: MESSAGE" on stderr */
void report_error(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
void report_warning(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

/* append a line to the case's notes (figures skipped and why) and warn */
void report_note(report_case *rc, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* ---- loading (report_load.c) ---- */

/* true if path names a regular file (symbolic links followed) */
bool report_is_file(const char *path);

/* the base name of an OUTDIR path without trailing slashes ("case" for "." or "..") */
void report_outdir_name(const char *outdir, char *name, size_t sz);

/* the cases of one report with what was read for them */
typedef struct report_set {
  report_case *cases;             /* ncases */
  int ncases;
  gd_series series[REPORT_MAX_CASES];   /* the row count of each time series (streamed) */
  gd_series samples[REPORT_MAX_CASES];  /* the Poincaré samples, owned until drawn */
  cJSON *paper;                   /* the --paper-values file (owned) */
  cJSON *owned_paper[REPORT_MAX_CASES];  /* paper values found beside an OUTDIR (owned) */
  char paper_source[2200];        /* the paper-values file used, "" if none */
} report_set;

/* load the OUTDIRs outdirs[0..n) (n <= REPORT_MAX_CASES) into set: each must hold
   summary.json and a time series, checked and read before any file is written; then the
   paper values (paper_file if not NULL, else found beside each OUTDIR). CLI_OK, or an exit
   status after printing why. set is to be freed with report_set_free in any case. */
int report_load(const char *const *outdirs, int n, const char *paper_file, report_set *set);
void report_set_free(report_set *set);

/* ---- figures (report_figures.c) ---- */

/* every figure of case rc into STAGE/NAME/ (a directory that exists) from its series ts (its
   row count; the rows streamed from the OUTDIR) and Poincaré samples pc (owned from the call
   on, freed); the figures' names and captions
   into rc, skipped figures as notes, the derived values into rc->derived. 0, or -1 after
   printing why a figure could not be written. */
int report_case_figures(const char *stage, report_case *rc, gd_series *ts, gd_series *pc);

/* the columns of the Poincaré samples the figures draw (read whole: one row per drive
   period); their count, each index once */
size_t report_poincare_columns(int *cols);

/* ---- pages (report_html.c, report_sweep.c) ---- */

/* write REPORTDIR/index.html (atomically) for n cases, with a "Parameter sweeps" section
   linking nlinks sweep pages (links nullable when nlinks == 0); paper_source names the
   paper-values file used ("" if none). Returns 0, or -1 with a message in msg. */
int report_html_write(const char *reportdir, const report_case *cases, int n,
                      const char *paper_source, const report_link *links, int nlinks,
                      char *msg, size_t msgsz);

/* write s to f with &, <, > and " as HTML entities */
void report_html_text(FILE *f, const char *s);

/* the node a JSON pointer (RFC 6901, "/a/0/b") names in root; NULL if absent */
const cJSON *report_json_pointer(const cJSON *root, const char *ptr);

/* a copy of the value a paper-values pointer names, NULL if absent (free with cJSON_Delete):
   "analysis.json#/a", "report#/a" (the derived values), or "summary.json#/a/b" or a bare
   "/a/b": a number of summary.json (gd_summary_number: the case's keys are not among
   them), null where the summary has none */
cJSON *report_value(const report_case *rc, const char *key);

/* the sweep's figures bifurcation.png/.svg (Poincaré samples of p against the first
   parameter, both branches) and regime_map.png/.svg (regime per point; a 2-D map for two
   or more parameters) from sweepdir's tables into reportdir (created if missing), and
   reportdir/index.html showing them, with a link back to the cases' page it was reported
   with (back nullable: no link). CLI_OK, or an exit status after printing why (CLI_USAGE:
   not a finished sweep). */
int report_sweep(const char *sweepdir, const char *reportdir, const report_link *back);

/* ---- continue OUTDIRs (report_branch.c) ---- */

enum { REPORT_MAX_BRANCHES = 4 };

/* dir holds branch.csv (a continue OUTDIR) */
bool report_is_branch(const char *dir);

/* the frequency response of the n continue OUTDIRs dirs (1..REPORT_MAX_BRANCHES, branches of
   one key drawn together, as from both ends of a range): REPORTDIR/figures/frequency_response
   and contact (.png and .svg) and REPORTDIR/index.html from each branch.csv and branch.json,
   with the rows of the sweep OUTDIR sweepdir (nullable) over the curves. CLI_OK, or an exit
   status after printing why (CLI_USAGE: a malformed table, FILE:LINE named, branches of
   different keys, or a sweep of another key) */
int report_branch(const char *const *dirs, int n, const char *reportdir, const char *sweepdir);

#endif
