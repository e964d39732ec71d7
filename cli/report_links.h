/* SPDX-License-Identifier: GPL-3.0-or-later */
/* report_links.h: links between report pages (the cases' page and the sweeps' pages) */
#ifndef GEARDYN_CLI_REPORT_LINKS_H_
#define GEARDYN_CLI_REPORT_LINKS_H_

#include <stddef.h>

#include "plot.h"

/* a link from one report page to another */
typedef struct report_link {
  char href[2048];  /* relative to the page that shows the link, URL-encoded */
  char name[256];   /* the text shown (a sweep's directory base name) */
  char dir[1024];   /* the linked page's output directory, as given on the command line */
} report_link;

/* report_html_write, with a "Parameter sweeps" section linking nlinks sweep pages
   (links nullable when nlinks == 0). cli/report_html.c. */
int report_html_write_links(const char *reportdir, const report_case *cases, int n,
                            const char *paper_source, const report_link *links, int nlinks,
                            char *msg, size_t msgsz);

/* report_sweep, with a link back to the page of the cases it was reported with (back: href
   relative to reportdir; nullable: no link). cli/report_sweep.c. */
int report_sweep_linked(const char *sweepdir, const char *reportdir, const report_link *back);

#endif
