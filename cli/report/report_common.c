/* SPDX-License-Identifier: GPL-3.0-or-later */
/* report_common.c: what every page of the report uses: its messages, a case's notes and
   figure list, and the index of a time-series column */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "figures.h"

/* ---- messages ---- */

void report_error(const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  fputs("geardyn: report: ", stderr);
  vfprintf(stderr, fmt, ap);
  fputc('\n', stderr);
  va_end(ap);
}

void report_warning(const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  fputs("geardyn: warning: ", stderr);
  vfprintf(stderr, fmt, ap);
  fputc('\n', stderr);
  va_end(ap);
}

void report_note(report_case *rc, const char *fmt, ...) {
  char text[256];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(text, sizeof text, fmt, ap);
  va_end(ap);
  report_warning("%s: %s", rc->outdir, text);
  if (rc->nnotes < REPORT_MAX_NOTES) snprintf(rc->notes[rc->nnotes++], sizeof rc->notes[0], "%s", text);
}

/* ---- the columns and figures of a case ---- */

int report_column(const char *name) {
  for (int i = 0; i < GD_COLUMNS; i++) {
    const char *c = gd_column_name(i);
    if (c && strcmp(c, name) == 0) return i;
  }
  return -1;
}

static int add_figure(report_case *rc, const char *name, const char *caption) {
  if (rc->nfigures >= REPORT_MAX_FIGURES) return -1;
  report_figure *f = &rc->figures[rc->nfigures++];
  snprintf(f->name, sizeof f->name, "%s", name);
  snprintf(f->caption, sizeof f->caption, "%s", caption);
  return 0;
}

int report_draw_figure(const char *stage, report_case *rc, const char *name, const char *caption,
                       int h, plot_draw_fn draw, void *ctx) {
  char base[2400], msg[512];
  snprintf(base, sizeof base, "%s/%s/%s", stage, rc->name, name);
  if (plot_figure(base, FIG_W, h, draw, ctx, msg, sizeof msg) != 0) {
    report_error("%s", msg);
    return -1;
  }
  add_figure(rc, name, caption);
  return 0;
}
