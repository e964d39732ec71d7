/* SPDX-License-Identifier: GPL-3.0-or-later */
/* test_sweep_table.c: a sweep's sweep.csv and poincare.csv read back by the writer's column
   names: rows written through gd_sweep_write_tables come back field by field, a tiny
   gd_sweep_run's tables read, and tables with a column renamed or a line damaged refused */
#define _XOPEN_SOURCE 700

#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fsutil.h"
#include "gd_test.h"
#include "gd_test_tmpdir.h"

static char root[256];

/* two parameters, continuation both: 2 x 2 grid points x 2 branches = 8 rows */
static void make_def(gd_sweep_def *d) {
  gd_sweep_def_default(d);
  gd_error e = {0};
  GD_CHECK_STATUS(gd_sweep_param_parse("mesh.stiffness_scale", "0.1:0.3:2", &d->param[0], &e), GD_OK);
  GD_CHECK_STATUS(gd_sweep_param_parse("drive.frequency", "1000:1100:2", &d->param[1], &e), GD_OK);
  d->nparams = 2;
  d->continuation = GD_CONTINUATION_BOTH;
}

/* row i with a distinct value in every field the tables carry, samples (i % 3) of them */
static void make_row(const gd_sweep_def *d, size_t i, gd_sweep_result *r) {
  memset(r, 0, sizeof *r);
  size_t nb = gd_sweep_branches(d);
  r->row = i;
  r->point = i / nb;
  r->branch = (int)(i % nb);
  for (size_t j = 0; j < d->nparams; j++) r->value[j] = gd_sweep_value(d, j, r->point);
  r->status = i == 5 ? GD_EDIVERGE : i == 6 ? GD_EIO : GD_OK;
  r->continued = (int)(i % 2);
  r->t_end = 0.3 + 1e-17 * (double)i;
  r->contact_loss_fraction = 0.1 * (double)i / 3.0;
  r->single_sided_impacts = (double)(3 * i);
  r->double_sided_impacts = (double)i;
  r->dte_rms = 1.8151457653367726e-07 * (double)(i + 1);
  r->dynamic_factor = i == 2 ? GD_NAN : 1.0 + 1.0 / (double)(i + 7);
  r->speed_min = 407.9578096509109 + (double)i;
  r->speed_max = 407.9587506994997 + (double)i;
  r->load_mean = 20.416634259256853;
  r->load_duty = 0.49998333333333833;
  r->load_switches = (double)(100 + i);
  for (int k = 0; k < 8; k++) r->range[k] = (k % 2 ? 1e-6 : -1e-6) * (double)(k + 1 + i);
  r->h_min = -2e-6 / (double)(i + 1);
  r->h_max = 6.451883056474301e-08;
  r->lyapunov = i == 3 ? GD_NAN : -12.5 + (double)i;
  r->lyapunov_err = i == 3 ? GD_NAN : 0.25;
  snprintf(r->regime, sizeof r->regime, "%s", i == 4 ? "" : i % 2 ? "periodic-2" : "chaotic");
  r->npoincare = i % 3;
  r->poincare = r->npoincare ? malloc(r->npoincare * (1 + GD_SWEEP_NOBS) * sizeof(double)) : NULL;
  for (size_t k = 0; k < r->npoincare * (1 + GD_SWEEP_NOBS); k++)
    r->poincare[k] = 1.0 / (double)(k + 3) + (double)i;
}

static void round_trip(void) {
  gd_sweep_def d;
  make_def(&d);
  size_t rows = gd_sweep_rows(&d);
  GD_CHECK_EQ_INT(rows, 8);
  gd_sweep_result res[8];
  for (size_t i = 0; i < rows; i++) make_row(&d, i, &res[i]);
  char dir[300];
  snprintf(dir, sizeof dir, "%s/written", root);
  gd_error e = {0};
  GD_CHECK_STATUS(gdi_fs_make_dirs(dir, &e), GD_OK);
  GD_CHECK_STATUS(gd_sweep_write_tables(&d, res, dir, &e), GD_OK);
  gd_sweep_table t;
  GD_CHECK_STATUS(gd_sweep_table_read(dir, &t, &e), GD_OK);
  if (e.code) fprintf(stderr, "  %s\n", e.msg);
  GD_CHECK_EQ_INT(t.nparams, 2);
  GD_CHECK(strcmp(t.key[0], "mesh.stiffness_scale") == 0 && strcmp(t.key[1], "drive.frequency") == 0);
  GD_CHECK_EQ_INT(t.nrows, rows);
  size_t nsamples = 0;
  for (size_t i = 0; i < rows && i < t.nrows; i++) {
    const gd_sweep_result *w = &res[i];
    const gd_sweep_table_row *r = &t.rows[i];
    GD_CHECK(r->row == w->row && r->point == w->point);
    GD_CHECK(strcmp(r->branch, w->branch ? "down" : "up") == 0);
    GD_CHECK(r->value[0] == w->value[0] && r->value[1] == w->value[1]);
    const char *st = w->status == GD_OK ? "complete" : w->status == GD_EDIVERGE ? "diverged" : "failed";
    GD_CHECK(strcmp(r->status, st) == 0);
    GD_CHECK(r->continued == w->continued);
    GD_CHECK(r->t_end == w->t_end);
    GD_CHECK(r->contact_loss_fraction == w->contact_loss_fraction);
    GD_CHECK(r->single_sided_impacts == w->single_sided_impacts);
    GD_CHECK(r->double_sided_impacts == w->double_sided_impacts);
    GD_CHECK(r->dte_rms == w->dte_rms);
    GD_CHECK(r->dynamic_factor == w->dynamic_factor || (isnan(r->dynamic_factor) && isnan(w->dynamic_factor)));
    GD_CHECK(r->speed_min == w->speed_min && r->speed_max == w->speed_max);
    GD_CHECK(r->load_mean == w->load_mean && r->load_duty == w->load_duty);
    GD_CHECK(r->load_switches == w->load_switches);
    bool ranges = true;
    for (int k = 0; k < 8; k++) ranges &= r->range[k] == w->range[k];
    GD_CHECK(ranges);
    GD_CHECK(r->h_min == w->h_min && r->h_max == w->h_max);
    GD_CHECK(r->lyapunov == w->lyapunov || (isnan(r->lyapunov) && isnan(w->lyapunov)));
    GD_CHECK(r->lyapunov_err == w->lyapunov_err || (isnan(r->lyapunov_err) && isnan(w->lyapunov_err)));
    GD_CHECK(r->npoincare == w->npoincare);
    GD_CHECK(strcmp(r->regime, w->regime) == 0);
    nsamples += w->npoincare;
  }
  /* the samples, in row order, each with its row's values */
  GD_CHECK_EQ_INT(t.nsamples, nsamples);
  size_t s = 0;
  bool same = t.nsamples == nsamples;
  for (size_t i = 0; same && i < rows; i++)
    for (size_t k = 0; k < res[i].npoincare; k++, s++) {
      const double *w = res[i].poincare + k * (1 + GD_SWEEP_NOBS);
      same &= t.samples[s].row == i && t.samples[s].t == w[0];
      for (int o = 0; o < GD_SWEEP_NOBS; o++) same &= t.samples[s].obs[o] == w[1 + o];
    }
  GD_CHECK(same);
  gd_sweep_table_free(&t);
  GD_CHECK(t.rows == NULL && t.nrows == 0);
  gd_sweep_table_free(NULL);
  for (size_t i = 0; i < rows; i++) gd_sweep_result_free(&res[i]);
}

static char *slurp(const char *dir, const char *name) {
  char path[400], *text = NULL;
  snprintf(path, sizeof path, "%s/%s", dir, name);
  gd_error e = {0};
  return gdi_fs_read_all(path, &text, NULL, &e) == GD_OK ? text : NULL;
}

static void spit(const char *dir, const char *name, const char *text) {
  char path[400];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  FILE *f = fopen(path, "w");
  if (!f) return;
  fputs(text, f);
  fclose(f);
}

/* damaged tables: refused with the file, the line and the column named */
static void refusals(void) {
  char dir[300];
  snprintf(dir, sizeof dir, "%s/written", root);
  char *sw = slurp(dir, "sweep.csv"), *pc = slurp(dir, "poincare.csv");
  GD_CHECK(sw && pc);
  if (!sw || !pc) return;
  static const struct {
    const char *file, *from, *to, *msg;
  } cases[] = {
      {"sweep.csv", "dte_rms[m]", "dte_rms", "sweep.csv:1: column 12 must be dte_rms[m]"},
      {"sweep.csv", ",regime\n", "\n", "sweep.csv:1: column 32 must be regime"},
      {"sweep.csv", "row,point,branch,mesh.stiffness_scale,drive.frequency,",
       "row,point,branch,", "no parameter column"},
      {"sweep.csv", "\n1,0,down,", "\n1,0,down,x", "sweep.csv:3: column mesh.stiffness_scale"},
      {"sweep.csv", "\n2,1,up,", "\n7,1,up,", "sweep.csv:4: row 7 where row 2 belongs"},
      {"sweep.csv", ",chaotic\n", ",chaotic,extra\n", "sweep.csv:2: 33 fields, the header has 32"},
      {"poincare.csv", "dthx2[rad/s]", "dthx2", "poincare.csv:1: column 12 must be dthx2[rad/s]"},
      {"poincare.csv", "\n1,0,down,", "\n9,0,down,", "poincare.csv:2: row 9: sweep.csv has 8 rows"},
      {"poincare.csv", "\n1,0,down,", "\n1,0,up,", "differ from row 1 of sweep.csv"},
  };
  for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
    bool is_sw = strcmp(cases[k].file, "sweep.csv") == 0;
    char *text = gd_test_replace(is_sw ? sw : pc, cases[k].from, cases[k].to);
    GD_CHECK(text != NULL);
    if (!text) {
      fprintf(stderr, "  case %zu: %s not found\n", k, cases[k].from);
      continue;
    }
    spit(dir, cases[k].file, text);
    free(text);
    gd_sweep_table t;
    gd_error e = {0};
    GD_CHECK_STATUS(gd_sweep_table_read(dir, &t, &e), GD_EFORMAT);
    GD_CHECK(strstr(e.msg, cases[k].msg) != NULL);
    if (!strstr(e.msg, cases[k].msg)) fprintf(stderr, "  case %zu: %s\n", k, e.msg);
    GD_CHECK(t.rows == NULL && t.samples == NULL);
    spit(dir, cases[k].file, is_sw ? sw : pc);
  }
  /* a line cut short at the end of the file (a copy interrupted) */
  size_t n = strlen(pc);
  pc[n - 3] = '\0';
  spit(dir, "poincare.csv", pc);
  gd_sweep_table t;
  gd_error e = {0};
  GD_CHECK_STATUS(gd_sweep_table_read(dir, &t, &e), GD_EFORMAT);
  GD_CHECK(strstr(e.msg, "the last line is not complete") != NULL);
  /* no tables at all */
  char none[320];
  snprintf(none, sizeof none, "%s/none", root);
  GD_CHECK_STATUS(gd_sweep_table_read(none, &t, &e), GD_EIO);
  GD_CHECK(strstr(e.msg, "sweep.csv") != NULL);
  free(sw);
  free(pc);
}

/* a tiny sweep run: its tables read with one row per grid point and its samples */
static void from_a_run(void) {
  gd_sweep_def d;
  gd_sweep_def_default(&d);
  gd_error e = {0};
  GD_CHECK_STATUS(gd_case_set(&d.base, "solver.duration=0.05", &e), GD_OK);
  GD_CHECK_STATUS(gd_sweep_param_parse("mesh.stiffness_scale", "0.5:1:3", &d.param[0], &e), GD_OK);
  d.nparams = 1;
  d.lyapunov = false;
  char dir[300];
  snprintf(dir, sizeof dir, "%s/run", root);
  gd_sweep_opts o;
  gd_sweep_opts_default(&o);
  o.outdir = dir;
  o.nthreads = 1;
  gd_sweep_summary s;
  GD_CHECK_STATUS(gd_sweep_run(&d, &o, &s, &e), GD_OK);
  gd_sweep_table t;
  GD_CHECK_STATUS(gd_sweep_table_read(dir, &t, &e), GD_OK);
  GD_CHECK_EQ_INT(t.nparams, 1);
  GD_CHECK(strcmp(t.key[0], "mesh.stiffness_scale") == 0);
  GD_CHECK_EQ_INT(t.nrows, 3);
  size_t samples = 0;
  for (size_t i = 0; i < t.nrows; i++) {
    GD_CHECK(t.rows[i].value[0] == gd_sweep_value(&d, 0, i));
    GD_CHECK(strcmp(t.rows[i].branch, "independent") == 0);
    GD_CHECK(strcmp(t.rows[i].status, "complete") == 0);
    GD_CHECK(isnan(t.rows[i].lyapunov));
    samples += t.rows[i].npoincare;
  }
  GD_CHECK_EQ_INT(t.nsamples, samples);
  GD_CHECK(samples > 0);
  gd_sweep_table_free(&t);
}

int main(void) {
  if (!gd_test_make_tmpdir(root, sizeof root, "sweep_table")) return 1;
  round_trip();
  refusals();
  from_a_run();
  if (!getenv("GD_TEST_KEEP")) gdi_fs_remove_tree(root);
  return gd_test_summary();
}
