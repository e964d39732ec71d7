/* SPDX-License-Identifier: GPL-3.0-or-later */
/* cmd_report.c: `geardyn report OUTDIR... [-o REPORTDIR]`: the arguments, the order of the
   work (load and check everything, draw into a staging directory, publish the figures, the
   sweeps' pages and index.html) and the links between the pages */
#define _XOPEN_SOURCE 700
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli.h"
#include "report.h"

/* ---- links between pages ---- */

/* split the real path of dir into its components (in buf); their count, or -1 */
static int path_parts(const char *dir, char *buf, char **part, int max) {
  if (!realpath(dir, buf)) return -1;
  int n = 0;
  char *save = NULL;
  for (char *tok = strtok_r(buf, "/", &save); tok; tok = strtok_r(NULL, "/", &save)) {
    if (n == max) return -1;
    part[n++] = tok;
  }
  return n;
}

/* the URL of to_dir/file relative to from_dir (both existing directories), each path
   component percent-encoded but for unreserved characters; 0, or -1 */
static int rel_href(const char *from_dir, const char *to_dir, const char *file, char *out,
                    size_t n) {
  enum { MAX_PARTS = 256 };
  char abuf[PATH_MAX], bbuf[PATH_MAX];
  char *a[MAX_PARTS], *b[MAX_PARTS];
  int na = path_parts(from_dir, abuf, a, MAX_PARTS);
  int nb = path_parts(to_dir, bbuf, b, MAX_PARTS);
  if (na < 0 || nb < 0) return -1;
  int common = 0;
  while (common < na && common < nb && strcmp(a[common], b[common]) == 0) common++;
  size_t len = 0;
  out[0] = '\0';
  /* up out of from_dir to the common ancestor, then down into to_dir */
  for (int k = common; k < na; k++) {
    if (len + 3 >= n) return -1;
    memcpy(out + len, "../", 4);
    len += 3;
  }
  for (int k = common; k <= nb; k++) {
    const char *c = k < nb ? b[k] : file;
    for (; *c; c++) {
      unsigned char ch = (unsigned char)*c;
      bool plain = (ch >= 'A' && ch <= 'Z') || (ch >= 'a' && ch <= 'z') ||
                   (ch >= '0' && ch <= '9') || ch == '-' || ch == '.' || ch == '_' || ch == '~';
      if (len + 4 >= n) return -1;
      if (plain) out[len++] = (char)ch;
      else len += (size_t)snprintf(out + len, n - len, "%%%02X", ch);
    }
    if (k < nb) {
      if (len + 2 >= n) return -1;
      out[len++] = '/';
    }
  }
  out[len] = '\0';
  return 0;
}

/* true if paths a and b name the same existing directory */
static bool same_dir(const char *a, const char *b) {
  struct stat sa, sb;
  return stat(a, &sa) == 0 && stat(b, &sb) == 0 && sa.st_dev == sb.st_dev &&
         sa.st_ino == sb.st_ino;
}

/* ---- the command ---- */

/* what the command line asks for: simulate OUTDIRs (runs), sweep directories, or a continue
   OUTDIR (branch) with a sweep to overlay (overlay, --sweep) */
typedef struct report_job {
  const char *reportdir, *paper_file, *overlay;
  const char *runs[REPORT_MAX_CASES], *sweeps[REPORT_MAX_CASES];
  const char *branches[REPORT_MAX_BRANCHES];
  int nruns, nsweeps, nbranches;
} report_job;

/* a file NAME in dir exists */
static bool has_file(const char *dir, const char *name) {
  char p[2200];
  snprintf(p, sizeof p, "%s/%s", dir, name);
  return report_is_file(p);
}

/* the options and OUTDIRs into job (runs and sweeps apart: a sweep directory holds
   sweep.yaml): each directory once (the same one twice would give two sections under one
   name), -o a directory, not a file. CLI_OK, CLI_HELP_SHOWN or CLI_USAGE */
static int parse_job(int argc, char **argv, report_job *job) {
  memset(job, 0, sizeof *job);
  const cli_opt own[] = {{"--output", "-o", NULL, &job->reportdir, NULL, "a directory"},
                         {"--paper-values", NULL, NULL, &job->paper_file, NULL, "a file"},
                         {"--sweep", NULL, NULL, &job->overlay, NULL, "a sweep OUTDIR"},
                         {NULL, NULL, NULL, NULL, NULL, NULL}};
  cli_args args;
  int prc = cli_parse_args("report", argc, argv, 0, REPORT_MAX_CASES, "OUTDIRs", own, NULL, &args);
  if (prc == CLI_OK && args.npos == 0) prc = cli_usage_error("report", "no OUTDIR given");
  const char *dirs[REPORT_MAX_CASES] = {NULL};
  int n = 0;
  for (int k = 0; k < args.npos && k < REPORT_MAX_CASES; k++) dirs[n++] = args.pos[k];
  cli_args_free(&args);
  if (prc != CLI_OK || n < 1) return prc == CLI_HELP_SHOWN ? CLI_HELP_SHOWN : CLI_USAGE;
  for (int k = 0; k < n; k++)
    for (int j = 0; j < k; j++)
      if (same_dir(dirs[j], dirs[k]))
        return cli_usage_error("report", "%s: listed twice (as %s too); give each OUTDIR once",
                               dirs[k], dirs[j]);
  struct stat rst;
  if (job->reportdir && stat(job->reportdir, &rst) == 0 && !S_ISDIR(rst.st_mode))
    return cli_usage_error("report", "-o %s: exists and is not a directory", job->reportdir);
  for (int k = 0; k < n; k++) {
    if (report_is_branch(dirs[k])) {
      if (job->nbranches == REPORT_MAX_BRANCHES)
        return cli_usage_error("report", "%s: more than %d continue OUTDIRs", dirs[k],
                               REPORT_MAX_BRANCHES);
      job->branches[job->nbranches++] = dirs[k];
    } else if (has_file(dirs[k], "sweep.yaml")) {
      job->sweeps[job->nsweeps++] = dirs[k];
    } else {
      job->runs[job->nruns++] = dirs[k];
    }
  }
  /* continue OUTDIRs are reported together and alone (a sweep over them with --sweep) */
  if (job->nbranches && (job->nruns || job->nsweeps))
    return cli_usage_error("report", "%s: a continue OUTDIR (branch.csv) is reported alone or "
                           "with other continue OUTDIRs; overlay a sweep with --sweep SWEEPDIR",
                           job->branches[0]);
  if (job->overlay && !job->nbranches)
    return cli_usage_error("report", "--sweep %s: overlays a sweep on a continue OUTDIR "
                           "(branch.csv), and none is given", job->overlay);
  if (job->overlay && !has_file(job->overlay, "sweep.yaml"))
    return cli_usage_error("report", "--sweep %s: not a sweep OUTDIR (no sweep.yaml)",
                           job->overlay);
  return CLI_OK;
}

/* one sweep alone: its bifurcation diagram, regime map and page (into the SWEEPDIR unless
   -o names another directory) */
static int report_sweep_alone(report_job *job) {
  if (job->nsweeps > 1)
    return cli_usage_error("report", "several sweep directories: give one SWEEPDIR alone, or "
                           "the sweeps with simulate OUTDIRs (whose page then links them)");
  const char *reportdir = job->reportdir ? job->reportdir : job->sweeps[0];
  int st = report_sweep(job->sweeps[0], reportdir, NULL);
  if (st == CLI_OK) printf("%s/index.html\n", reportdir);
  return st;
}

/* the cases' page never goes into a sweep directory (whose index.html is the sweep's own
   page), and each sweep reported beside the runs must be finished */
static int check_beside_sweeps(const report_job *job) {
  if (has_file(job->reportdir, "sweep.yaml")) {
    report_error("%s: is a sweep directory, whose index.html is the sweep's own page; give "
                 "another -o REPORTDIR", job->reportdir);
    return CLI_USAGE;
  }
  for (int j = 0; j < job->nsweeps; j++) {
    if (!has_file(job->sweeps[j], "sweep.csv")) {
      report_error("%s: not a finished sweep (sweep.csv missing; try geardyn sweep --resume)",
                   job->sweeps[j]);
      return CLI_USAGE;
    }
    if (same_dir(job->reportdir, job->sweeps[j])) {
      report_error("%s: is the sweep directory %s, whose own page is written there; give "
                   "another -o REPORTDIR", job->reportdir, job->sweeps[j]);
      return CLI_USAGE;
    }
  }
  return CLI_OK;
}

/* where the figures are drawn: REPORTDIR/.figures.tmp-PID/NAME for each case, renamed to
   REPORTDIR/figures/NAME only when every figure and check succeeded, so that a failure
   leaves no partial report behind */
typedef struct staging {
  char dir[2200];       /* "" until it exists */
  bool made_reportdir;  /* this run created REPORTDIR (removed again on failure) */
} staging;

/* REPORTDIR and the staging directory with one directory per case */
static int stage_begin(const char *reportdir, const report_set *set, staging *sg) {
  gd_error err = {0};
  sg->made_reportdir = !gd_fs_is_dir(reportdir);
  if (gd_fs_make_dirs(reportdir, &err) != GD_OK) {
    report_error("%s: cannot create the report directory: %s", reportdir, strerror(errno));
    sg->made_reportdir = false;
    return CLI_FAIL;
  }
  snprintf(sg->dir, sizeof sg->dir, "%s/.figures.tmp-%ld", reportdir, (long)getpid());
  for (int k = 0; k < set->ncases; k++) {
    char path[2200];
    if (snprintf(path, sizeof path, "%s/%s", sg->dir, set->cases[k].name) >= (int)sizeof path) {
      report_error("%s/%s: path too long", sg->dir, set->cases[k].name);
      return CLI_FAIL;
    }
    if (gd_fs_make_dirs(path, &err) != GD_OK) {
      report_error("%s", err.msg);
      return CLI_FAIL;
    }
  }
  return CLI_OK;
}

/* every case's figures drawn: REPORTDIR/figures/NAME replaced by the staged one */
static int stage_publish(const char *reportdir, const report_set *set, const staging *sg) {
  char path[2200];
  gd_error err = {0};
  snprintf(path, sizeof path, "%s/figures", reportdir);
  if (gd_fs_make_dirs(path, &err) != GD_OK) {
    report_error("%s", err.msg);
    return CLI_FAIL;
  }
  for (int k = 0; k < set->ncases; k++) {
    char from[2400], to[2400];
    snprintf(from, sizeof from, "%s/%s", sg->dir, set->cases[k].name);
    snprintf(to, sizeof to, "%s/%s", reportdir, set->cases[k].figdir);
    if (gd_fs_remove_tree(to, &err) != GD_OK) {
      report_error("%s", err.msg);
      return CLI_FAIL;
    }
    if (rename(from, to) != 0) {
      report_error("%s: cannot replace: %s", to, strerror(errno));
      return CLI_FAIL;
    }
  }
  return CLI_OK;
}

/* the staging directory always; on failure REPORTDIR too if this run made it */
static void stage_end(const char *reportdir, const staging *sg, bool failed) {
  if (sg->dir[0]) gd_fs_remove_tree(sg->dir, NULL);
  if (failed && sg->made_reportdir) gd_fs_remove_tree(reportdir, NULL);
}

/* the sweeps' pages, each written into its SWEEPDIR with a link back to REPORTDIR's page,
   and links[j] to each of them from there */
static int sweep_pages(const report_job *job, report_link *links) {
  for (int j = 0; j < job->nsweeps; j++) {
    report_link back;
    memset(&back, 0, sizeof back);
    snprintf(back.name, sizeof back.name, "geardyn report");
    const char *sweepdir = job->sweeps[j];
    if (rel_href(sweepdir, job->reportdir, "index.html", back.href, sizeof back.href) != 0 ||
        rel_href(job->reportdir, sweepdir, "index.html", links[j].href,
                 sizeof links[j].href) != 0) {
      report_error("%s: cannot link it from %s: %s", sweepdir, job->reportdir,
                   errno ? strerror(errno) : "path too long");
      return CLI_FAIL;
    }
    report_outdir_name(sweepdir, links[j].name, sizeof links[j].name);
    snprintf(links[j].dir, sizeof links[j].dir, "%s", sweepdir);
    int st = report_sweep(sweepdir, sweepdir, &back);
    if (st != CLI_OK) return st;
    printf("%s/index.html\n", sweepdir);
  }
  return CLI_OK;
}

/* REPORTDIR/index.html linking the sweeps' pages, and the count of figures */
static int cases_page(const report_job *job, const report_set *set, const report_link *links) {
  char msg[1400];
  if (report_html_write(job->reportdir, set->cases, set->ncases, set->paper_source, links,
                        job->nsweeps, msg, sizeof msg) != 0) {
    report_error("%s", msg);
    return CLI_FAIL;
  }
  int nfig = 0;
  for (int k = 0; k < set->ncases; k++) nfig += set->cases[k].nfigures;
  fprintf(stderr, "geardyn: report: %d figures (PNG and SVG) for %d case%s\n", nfig,
          set->ncases, set->ncases == 1 ? "" : "s");
  printf("%s/index.html\n", job->reportdir);
  return CLI_OK;
}

/* the runs (and the sweeps beside them): everything checked and read, then drawn and
   written */
static int report_runs(report_job *job) {
  report_set set;
  int st = report_load(job->runs, job->nruns, job->paper_file, &set);
  staging sg = {"", false};
  if (st == CLI_OK) st = stage_begin(job->reportdir, &set, &sg);
  for (int k = 0; k < set.ncases && st == CLI_OK; k++)
    if (report_case_figures(sg.dir, &set.cases[k], &set.series[k], &set.samples[k]) != 0)
      st = set.cases[k].bad_series ? CLI_USAGE : CLI_FAIL;
  if (st == CLI_OK) st = stage_publish(job->reportdir, &set, &sg);
  report_link *links = job->nsweeps ? calloc((size_t)job->nsweeps, sizeof *links) : NULL;
  if (st == CLI_OK && job->nsweeps && !links) {
    report_error("out of memory");
    st = CLI_FAIL;
  }
  if (st == CLI_OK) st = sweep_pages(job, links);
  if (st == CLI_OK) st = cases_page(job, &set, links);
  stage_end(job->reportdir, &sg, st != CLI_OK);
  free(links);
  report_set_free(&set);
  return st;
}

int cmd_report(int argc, char **argv) {
  report_job job;
  int st = parse_job(argc, argv, &job);
  if (st != CLI_OK) return st == CLI_HELP_SHOWN ? CLI_OK : st;
  if (job.nbranches) {
    const char *reportdir = job.reportdir ? job.reportdir : job.branches[0];
    st = report_branch(job.branches, job.nbranches, reportdir, job.overlay);
    if (st == CLI_OK) printf("%s/index.html\n", reportdir);
    return st;
  }
  if (job.nruns == 0) return report_sweep_alone(&job);
  /* runs, and sweeps beside them: the cases' page links each sweep's page (written into its
     SWEEPDIR, as by `geardyn report SWEEPDIR`), which links back */
  if (!job.reportdir) job.reportdir = job.runs[0];
  st = check_beside_sweeps(&job);
  return st == CLI_OK ? report_runs(&job) : st;
}
