/* SPDX-License-Identifier: GPL-3.0-or-later */
/* test_continue_gear.c: continuation of the gear pair's orbits (gd_orbit_continue on the gear
   orbit with gd_gear_orbit_scale and gd_gear_orbit_grazing): the paper-fit pair at constant
   load, no ripple, no STE, in speed across the mesh resonance (27.06 Hz). Up from 22 Hz the
   non-impacting branch grazes and folds near 26.51 Hz and returns as an unstable impacting
   branch; down from 27.6 Hz the other non-impacting branch grazes near 27.47 Hz into the stable
   impacting one. A stable orbit of each branch, started in the case's own sim (gd_sim_set_state
   on the orbit's grid), stays on it over 50 periods; an unstable one leaves it */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gd_test.h"
#include "geardyn/gd_orbit.h"
#include "geardyn/geardyn.h"

enum { N = 2 * GD_NDOF, MAXP = 400 };

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

typedef struct pt {
  double lambda, x0[N], max_mu;
  int stable, label;
} pt;

typedef struct branch {
  pt p[MAXP];
  int n;
} branch;

static int keep(void *user, const gd_orbit *o, double s, int label) {
  (void)s;
  branch *b = user;
  if (b->n >= MAXP) return 1;
  pt *p = &b->p[b->n++];
  p->lambda = o->lambda;
  memcpy(p->x0, o->x0, sizeof p->x0);
  p->max_mu = o->max_abs_multiplier;
  p->stable = o->stable;
  p->label = label;
  return 0;
}

static gd_case paperfit(void) {
  const char *sets[] = {"load.law=constant", "drive.floating_torque=0", "mesh.ste_amplitude=0",
                        "solver.transitions=locate"};
  gd_case c;
  gd_error err = {0};
  gd_case_default(&c);
  if (gd_case_load(&c, GD_SOURCE_DIR "/examples/cobem2023-backlash-paperfit.yaml", &err) != GD_OK)
    fprintf(stderr, "%s\n", err.msg);
  for (int i = 0; i < 4; i++)
    if (gd_case_set(&c, sets[i], &err) != GD_OK) fprintf(stderr, "%s\n", err.msg);
  return c;
}

/* the branch from `from` to `to` from the orbit shot at from */
static int run_branch(gd_gear_orbit *g, const gd_case *c, double from, double to, branch *b,
                      gd_continue_result *res) {
  gd_error err = {0};
  static double w[N + 2];
  GD_CHECK_STATUS(gd_gear_orbit_scale(c, fabs(to - from), w, &err), GD_OK);
  gd_continue_opts co;
  memset(&co, 0, sizeof co);
  co.orbit.scale = w;
  co.from = from;
  co.to = to;
  co.step = 0.01;
  co.grazing = gd_gear_orbit_grazing;
  double x0[N], xe[1];
  gd_orbit start;
  int rc = gd_gear_orbit_guess(g, from, 0.5, x0, xe, &err);
  if (rc == GD_OK)
    rc = gd_orbit_shoot(gd_gear_orbit_ops(g), gd_gear_orbit_ctx(g), from, x0, xe, &co.orbit,
                        &start, &err);
  GD_CHECK_STATUS(rc, GD_OK);
  if (rc != GD_OK) return rc;
  b->n = 0;
  rc = gd_orbit_continue(gd_gear_orbit_ops(g), gd_gear_orbit_ctx(g), &start, &co, keep, b, res,
                         &err);
  GD_CHECK_STATUS(rc, GD_OK);
  if (rc != GD_OK) fprintf(stderr, "%s\n", err.msg);
  return rc;
}

/* the unstable orbit's start offset in drift(), in its scales: above the orbits' Newton
   residual (1e-10, which the corrector may beat by orders), so that its growth over the 50
   periods is the multipliers' doing, not the residual's */
#define DRIFT_DELTA 1e-9

/* the case's own sim at the orbit's speed on the orbit's grid (the period's steps, the
   finest that does not exceed solver.dt), started at the orbit's x0 (rates relative to rigid
   rolling) moved by delta of every scale: the largest scaled distance from x0 of its state
   at the ends of 50 periods */
static double drift(const gd_case *c0, const pt *p, const double *w, double delta) {
  gd_case c = *c0;
  gd_error err = {0};
  char set[96];
  snprintf(set, sizeof set, "drive.initial_speed_hz=%.17g", p->lambda);
  GD_CHECK_STATUS(gd_case_set(&c, set, &err), GD_OK);
  const double T = 1.0 / (54.0 * p->lambda);
  const long long per = (long long)ceil(T / c.solver.dt * (1.0 - 1e-12));
  gd_model *m = gd_model_create(&c, &err);
  gd_solver_opts so = c.solver;
  so.dt = T / (double)per;
  gd_sim *s = m ? gd_sim_create(m, &so, &err) : NULL;
  GD_CHECK(s != NULL);
  if (!s) {
    gd_model_free(m);
    return GD_INF;
  }
  const double w1 = 2.0 * M_PI * p->lambda, w2 = -w1 * 54.0 / 21.0;
  double q[GD_NDOF], v[GD_NDOF];
  memcpy(q, p->x0, sizeof q);
  memcpy(v, p->x0 + GD_NDOF, sizeof v);
  for (int i = 0; i < GD_NDOF; i++) q[i] += delta * w[i], v[i] += delta * w[GD_NDOF + i];
  v[GD_DOF_THX1] += w1;
  v[GD_DOF_THX2] += w2;
  GD_CHECK_STATUS(gd_sim_set_state(s, 0.0, q, v, &err), GD_OK);
  double worst = 0.0;
  for (int k = 1; k <= 50; k++) {
    for (long long i = 0; i < per; i++)
      if (gd_sim_step(s, &err) != GD_OK) {
        fprintf(stderr, "sim: %s\n", err.msg);
        worst = GD_INF;
        break;
      }
    const gd_state *st = gd_sim_state(s);
    const double t = st->t;
    /* the state relative to rigid rolling at the orbit's speed, thx by the rolled angle */
    for (int i = 0; i < GD_NDOF; i++) {
      double qi = st->q[i], vi = st->v[i];
      if (i == GD_DOF_THX1) vi -= w1;
      if (i == GD_DOF_THX2) vi -= w2;
      worst = fmax(worst, fabs(qi - p->x0[i]) / w[i]);
      worst = fmax(worst, fabs(vi - p->x0[GD_NDOF + i]) / w[GD_NDOF + i]);
    }
    (void)t;
  }
  gd_sim_free(s);
  gd_model_free(m);
  return worst;
}

static void test_resonance(void) {
  gd_case c = paperfit();
  gd_error err = {0};
  gd_gear_orbit *g = gd_gear_orbit_create(&c, "drive.initial_speed_hz", &err);
  GD_CHECK(g != NULL);
  if (!g) return;
  static double w[N + 2];
  GD_CHECK_STATUS(gd_gear_orbit_scale(&c, 8.0, w, &err), GD_OK);
  for (int i = 0; i < N + 2; i++) GD_CHECK(w[i] > 0.0 && isfinite(w[i]));
  GD_CHECK(w[N + 1] == 8.0);
  /* the half backlash (1 um) sizes y1 by the mesh vector's component, the rates by the
     mesh's angular frequency at 25 Hz */
  GD_CHECK_CLOSE(w[GD_NDOF] / w[0], 2.0 * M_PI * 54.0 * 25.0, 1e-12, 0.0);

  static branch up, down;
  gd_continue_result res;
  if (run_branch(g, &c, 22.0, 30.0, &up, &res) != GD_OK) goto out;
  printf("up: %d points, %d folds, %d grazings: %s\n", res.points, res.folds, res.grazings,
         res.reason);
  GD_CHECK_EQ_INT(res.folds, 1);
  GD_CHECK_EQ_INT(res.grazings, 1);
  GD_CHECK_EQ_INT(res.period_doublings + res.neimark_sacker, 0);
  int fold = -1, graze = -1;
  for (int i = 0; i < up.n; i++) {
    if (up.p[i].label == GD_LABEL_FOLD) fold = i;
    if (up.p[i].label == GD_LABEL_GRAZING) graze = i;
  }
  GD_CHECK(fold > 0 && graze > 0 && graze < fold && fold + 1 < up.n);
  if (!(fold > 0 && graze > 0 && fold + 1 < up.n)) goto out;
  printf("  grazing at %.9f Hz, fold at %.9f Hz\n", up.p[graze].lambda, up.p[fold].lambda);
  GD_CHECK(up.p[fold].lambda > 26.4 && up.p[fold].lambda < 26.6);
  /* stable up to the fold, unstable after it */
  for (int i = 0; i < up.n; i++) GD_CHECK(up.p[i].stable == (i <= fold));
  /* the last stable non-impacting point (before the grazing), and the first unstable one */
  static double wd[N + 2];
  GD_CHECK_STATUS(gd_gear_orbit_scale(&c, 1.0, wd, &err), GD_OK);
  const double ds = drift(&c, &up.p[graze - 1], wd, 0.0),
               du = drift(&c, &up.p[fold + 1], wd, DRIFT_DELTA);
  printf("  50 periods from the orbit: %.3e (stable at %.6f Hz), %.3e (unstable at %.6f Hz, "
         "max |mu| %.4f)\n", ds, up.p[graze - 1].lambda, du, up.p[fold + 1].lambda,
         up.p[fold + 1].max_mu);
  /* the stable orbit, started on it: within 1e-7 of the scales (of the half backlash:
     1e-13 m), the Newton residual's share that the supports' multipliers (0.998) gather; the
     unstable one, started 1e-9 of its scales off: the offset grows by the largest multiplier
     (1.27-1.29) each period, 1.6e5 over 50 of them, of which its share along the unstable
     direction keeps more than a thousandfold (past 1e-6 of the scales) */
  GD_CHECK(ds < 1e-7);
  GD_CHECK(du > 1e3 * DRIFT_DELTA);

  if (run_branch(g, &c, 27.6, 23.0, &down, &res) != GD_OK) goto out;
  printf("down: %d points, %d folds, %d grazings: %s\n", res.points, res.folds, res.grazings,
         res.reason);
  GD_CHECK_EQ_INT(res.folds, 0);
  GD_CHECK_EQ_INT(res.grazings, 1);
  int gd = -1;
  for (int i = 0; i < down.n; i++)
    if (down.p[i].label == GD_LABEL_GRAZING) gd = i;
  GD_CHECK(gd > 0 && gd + 2 < down.n);
  if (!(gd > 0 && gd + 2 < down.n)) goto out;
  printf("  grazing at %.9f Hz\n", down.p[gd].lambda);
  /* the impacting branch's least damped pair of multipliers stays within 1e-3 of the unit
     circle (the supports' damping, the mesh has none) and may leave it for a short interval
     between two Neimark-Sacker labels: the stability changes only at a labelled point */
  const pt *pi = NULL;
  for (int i = 0; i < down.n; i++) {
    if (i > 0 && down.p[i].stable != down.p[i - 1].stable) {
      printf("  stability changes at %.9f Hz (max |mu| %.6f), labels %d %d\n", down.p[i].lambda,
             down.p[i].max_mu, down.p[i - 1].label, down.p[i].label);
      GD_CHECK(down.p[i].label == GD_LABEL_NEIMARK_SACKER ||
               down.p[i - 1].label == GD_LABEL_NEIMARK_SACKER);
    }
    GD_CHECK(down.p[i].stable || (down.p[i].max_mu < 1.002 && down.p[i].lambda > 26.0));
    if (i > gd && down.p[i].stable && down.p[i].lambda < 25.9 && !pi) pi = &down.p[i];
  }
  GD_CHECK(pi != NULL);
  if (!pi) goto out;
  /* a stable impacting orbit, coexisting with the non-impacting one of the branch above */
  const double di = drift(&c, pi, wd, 0.0);
  printf("  50 periods from the impacting orbit at %.6f Hz: %.3e\n", pi->lambda, di);
  GD_CHECK(di < 1e-7);
out:
  gd_gear_orbit_free(g);
}

int main(void) {
  test_resonance();
  printf("%d passed, %d failed\n", gd_test_passed_, gd_test_failed_);
  return gd_test_failed_ ? 1 : 0;
}
