/* SPDX-License-Identifier: GPL-3.0-or-later */
/* embed.c: a simulate run in memory (doc/api.md, "Embedding: a run in memory"); the test
   example_embed */
#include <geardyn/geardyn.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

/* the observer: the largest |p| over the rows it sees; 0 goes on */
static int watch(void *ctx, const gd_state *s) {
  double *p_max = ctx;
  if (fabs(s->p) > *p_max) *p_max = fabs(s->p);
  return 0;
}

int main(void) {
  gd_error err = {0};
  gd_case c;
  gd_case_default(&c);
  if (gd_case_set(&c, "pair.backlash=2e-6", &err) || gd_case_set(&c, "solver.duration=0.2", &err))
    return fprintf(stderr, "%s\n", err.msg), 2;
  gd_runner *r = gd_runner_create(&c, NULL, &err);
  if (!r) return fprintf(stderr, "%s\n", err.msg), 2;

  /* the first 0.1 s through the observer, the rest into a buffer of 1000 rows at a time */
  double p_max = 0, rows[1000][GD_COLUMNS], t_last = 0;
  int rc = gd_runner_advance(r, 0.1, watch, &p_max, &err);
  size_t n = 0, total = 0;
  while (rc == GD_OK && !gd_runner_done(r)) {
    rc = gd_runner_advance_rows(r, 1e9, &rows[0][0], 1000, &n, &err);
    for (size_t i = 0; i < n; i++) t_last = rows[i][0]; /* column 0 is t */
    total += n;
  }
  if (rc != GD_OK) fprintf(stderr, "stopped: %s\n", err.msg);
  printf("max |p| to 0.1 s: %.3g m; %zu rows after it, the last at t = %.4f s\n", p_max, total,
         t_last);

  size_t np;
  gd_runner_strobes(r, &np);
  gd_summary s;
  char *json = NULL;
  if (gd_runner_summary(r, &s, &err) == GD_OK && gd_runner_summary_json(r, &json, &err) == GD_OK)
    printf("%zu Poincare samples, status %s, dte_rms %.3g m, summary.json %zu bytes\n", np,
           s.status, s.steady_state.mesh.dte_rms, strlen(json));
  gd_free(json);
  gd_runner_free(r);
  return rc == GD_OK ? 0 : 1;
}
