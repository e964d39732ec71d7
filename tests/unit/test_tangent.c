/* SPDX-License-Identifier: GPL-3.0-or-later */
/* test_tangent.c: the sensitivity propagated through the Newmark sub-steps (tangent.c) against
   central finite differences of full runs, for the no-backlash paper case and for backlash
   cases over intervals with contact loss (undamped mesh, the paper-fit case; and a damped mesh,
   whose force jumps where contact ends) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gd_test.h"
#include "geardyn/geardyn.h"
#include "tangent.h"

enum { N = 2 * GD_NDOF };

/* the state x = (q, v relative to the rigid rolling) of the sim now */
static void get_x(const gd_sim *s, double x[N]) {
  const gd_state *st = gd_sim_state(s);
  double w[2];
  gdi_sim_rigid_rates(s, w);
  memcpy(x, st->q, sizeof st->q);
  memcpy(x + GD_NDOF, st->v, sizeof st->v);
  x[GD_NDOF + GD_DOF_THX1] -= w[0];
  x[GD_NDOF + GD_DOF_THX2] -= w[1];
}

static int set_x(gd_sim *s, double t, const double x[N]) {
  double v[GD_NDOF], w[2];
  gdi_sim_rigid_rates(s, w);
  memcpy(v, x + GD_NDOF, sizeof v);
  v[GD_DOF_THX1] += w[0];
  v[GD_DOF_THX2] += w[1];
  return gd_sim_set_state(s, t, x, v, NULL);
}

/* the state at t1 of the run from x0 at t0 (both on the step grid) */
static int run_to(gd_sim *s, double t0, const double x0[N], double t1, double x1[N]) {
  int rc = set_x(s, t0, x0);
  while (rc == GD_OK && gd_sim_state(s)->t < t1) rc = gd_sim_step(s, NULL);
  get_x(s, x1);
  return rc;
}

/* the weights that make the columns' entries comparable: 1 for m, r_b for rad, and the rates
   by 1e-4 s (about the inverse of the mesh mode's frequency) */
static void weights(const gd_model *m, double wt[N]) {
  const gd_geometry *g = gd_model_geometry(m);
  for (int i = 0; i < GD_NDOF; i++) {
    int gear = i / 6, rot = (i % 6) >= 3;
    wt[i] = rot ? g->gear[gear].base_radius : 1.0;
    wt[GD_NDOF + i] = 1e-4 * wt[i];
  }
}

/* Compare the propagated sensitivity d x(t1) / d x(t0) (and the column of a load torque
   offset) with central differences of full runs from x0 with steps delta_j = rel * (scale of
   component j). Returns the largest relative column error (weighted max norm over the
   column's max), and the events the interval holds in *events */
static double fd_check(gd_model *m, const char *label, long long n0, long long nsteps,
                       double rel, unsigned long long *events) {
  gd_error err = {0};
  gd_sim *s = gd_sim_create(m, NULL, &err);
  GD_CHECK(s != NULL);
  if (!s) return GD_INF;
  const double dt = gd_model_case(m)->solver.dt;
  const double t0 = (double)n0 * dt, t1 = (double)(n0 + nsteps) * dt;
  double x0[N], x1[N], wt[N];
  weights(m, wt);
  /* the start: the run from the case's initial state to t0 */
  while (gd_sim_state(s)->t < t0) GD_CHECK_STATUS(gd_sim_step(s, &err), GD_OK);
  get_x(s, x0);
  /* the sensitivity: 24 columns of the identity and the load torque offset (-e_thx2 in R) */
  const int mc = gd_model_case(m)->load.law == GD_LOAD_CONSTANT ? N + 1 : N;
  double *S = calloc((size_t)mc * N, sizeof *S), *Rp = calloc((size_t)mc * GD_NDOF, sizeof *Rp);
  for (int j = 0; j < N; j++) S[(size_t)j * N + j] = 1.0;
  if (mc > N) Rp[(size_t)N * GD_NDOF + GD_DOF_THX2] = -1.0;
  GD_CHECK_STATUS(set_x(s, t0, x0), GD_OK);
  gd_sim_stats st0, st1;
  gd_sim_get_stats(s, &st0);
  int rc = gdi_tangent_advance(s, t1, mc, S, Rp, &err);
  if (rc != GD_OK) fprintf(stderr, "%s: %s\n", label, err.msg);
  GD_CHECK_STATUS(rc, GD_OK);
  gd_sim_get_stats(s, &st1);
  *events = st1.events - st0.events;
  get_x(s, x1);
  /* the same end by plain stepping */
  double xr[N];
  GD_CHECK_STATUS(run_to(s, t0, x0, t1, xr), GD_OK);
  for (int i = 0; i < N; i++) GD_CHECK(xr[i] == x1[i]);
  double worst = 0.0, cbig = 0.0;
  double *emax_j = calloc((size_t)mc, sizeof *emax_j), *cmax_j = calloc((size_t)mc, sizeof *cmax_j);
  if (getenv("GD_TANGENT_REL")) rel = atof(getenv("GD_TANGENT_REL"));
  double T2 = gd_sim_state(s)->T2;
  for (int j = 0; j < mc; j++) {
    double xp[N], xm[N], fp[N], fm[N];
    memcpy(xp, x0, sizeof xp);
    memcpy(xm, x0, sizeof xm);
    double d;
    if (j < N) {
      /* 1 um and 1 cm/s (at the base circle for the rotations): the scale of the motion */
      d = rel * (j < GD_NDOF ? 1e-6 / wt[j] : 1e-2 / wt[j - GD_NDOF]);
      xp[j] += d;
      xm[j] -= d;
      GD_CHECK_STATUS(run_to(s, t0, xp, t1, fp), GD_OK);
      GD_CHECK_STATUS(run_to(s, t0, xm, t1, fm), GD_OK);
    } else {
      d = rel * fabs(T2);
      GD_CHECK_STATUS(gdi_sim_set_constant_load(s, T2 + d, &err), GD_OK);
      GD_CHECK_STATUS(run_to(s, t0, x0, t1, fp), GD_OK);
      GD_CHECK_STATUS(gdi_sim_set_constant_load(s, T2 - d, &err), GD_OK);
      GD_CHECK_STATUS(run_to(s, t0, x0, t1, fm), GD_OK);
      GD_CHECK_STATUS(gdi_sim_set_constant_load(s, T2, &err), GD_OK);
    }
    double emax = 0.0, cmax = 0.0;
    for (int i = 0; i < N; i++) {
      double fd = (fp[i] - fm[i]) / (2.0 * d);
      emax = fmax(emax, fabs(S[(size_t)j * N + i] - fd) * wt[i]);
      cmax = fmax(cmax, fabs(fd) * wt[i]);
    }
    emax_j[j] = emax;
    cmax_j[j] = cmax;
    cbig = fmax(cbig, cmax);
  }
  /* each column's error relative to its size, or to 1e-6 of the largest column's for the
     columns below that (a perturbation of a tilt rate has decayed to round-off in 4 ms: its
     column is noise) */
  for (int j = 0; j < mc; j++) {
    double e = emax_j[j] / fmax(cmax_j[j], 1e-6 * cbig);
    if (getenv("GD_TANGENT_VERBOSE")) printf("  column %2d: error %.3e of %.3e\n", j, emax_j[j], cmax_j[j]);
    if (e > worst) worst = e;
  }
  free(emax_j);
  free(cmax_j);
  printf("%s: t %.4g..%.4g s, %llu events, FD step %.0e: worst column error %.3e\n", label,
         t0, t1, *events, rel, worst);
  free(S);
  free(Rp);
  gd_sim_free(s);
  return worst;
}

static gd_model *model_of(const char *file, const char *const *sets, int n) {
  gd_case c;
  gd_error err = {0};
  gd_case_default(&c);
  if (file && gd_case_load(&c, file, &err) != GD_OK) {
    fprintf(stderr, "%s: %s\n", file, err.msg);
    return NULL;
  }
  for (int i = 0; i < n; i++) {
    if (gd_case_set(&c, sets[i], &err) != GD_OK) {
      fprintf(stderr, "set %s: %s\n", sets[i], err.msg);
      return NULL;
    }
  }
  gd_model *m = gd_model_create(&c, &err);
  if (!m) fprintf(stderr, "model: %s\n", err.msg);
  return m;
}

int main(void) {
  unsigned long long ev = 0;
  {
    /* the paper's no-backlash case as it is (drive ripple, relay load that does not switch
       inside the interval) */
    const char *sets[] = {"solver.newton_tol=1e-13"};
    gd_model *m = model_of(GD_SOURCE_DIR "/examples/cobem2023.yaml", sets, 1);
    GD_CHECK(m != NULL);
    if (m) {
      /* the FD error is round-off and Newton noise over the step (it scales as 1 / step:
         1.2e-7 at 1e-4, 1.2e-8 at 1e-3, 1e-9 at 1e-2, where the truncation is still below
         it): 1e-3 keeps both two decades under the tolerance */
      double e = fd_check(m, "cobem2023", 2000, 500, 1e-3, &ev);
      GD_CHECK(e < 1e-6);
      gd_model_free(m);
    }
  }
  {
    /* the paper-fit backlash case with located events, constant load: from 2 ms after the rest
       start, where the pair bounces in the backlash (15 contact events in 8 ms). The FD
       error has two parts: truncation by the event sequence's curvature (3e-5 at a step of
       1e-3, so 3e-7 at 1e-4) and noise (1.2e-6 at 1e-5, so 1.2e-7 at 1e-4): 1e-4 keeps their
       sum (measured 9e-8) under the tolerance */
    const char *sets[] = {"solver.transitions=locate", "load.law=constant",
                          "solver.newton_tol=1e-13"};
    gd_model *m = model_of(GD_SOURCE_DIR "/examples/cobem2023-backlash-paperfit.yaml", sets, 3);
    GD_CHECK(m != NULL);
    if (m) {
      double e = fd_check(m, "paperfit", 200, 800, 1e-4, &ev);
      GD_CHECK(ev > 0);
      GD_CHECK(e < 1e-6);
      gd_model_free(m);
    }
  }
  {
    /* the same with a damped mesh, whose force c_m p' is switched off in the gap: the vector
       field jumps at each event, and so does the Newmark step's end as a function of its
       length, so that the sim's instant is not the root of p = b: at the contact's start
       (the rest start's first event) its refinement fails and the instant is the trial
       interpolant's estimate; at its end (the third) it is where the predictor crosses the
       boundary (tangent.c, substep). Over the first event the FD step 1e-4 gives 6e-8 (1e-3:
       8.6e-7, truncation): 1e-6. Over the first three the noise is larger (the damped steps
       converge to their tolerance with more iterations: 2.5e-5 at 1e-4, so 2.5e-6 at 1e-3)
       and a step of 3e-3 already changes the event's kind in some runs: at 1e-3 the measured
       2.8e-6 is within the noise, and the bound is 1e-5 */
    const char *sets[] = {"solver.transitions=locate", "load.law=constant",
                          "solver.newton_tol=1e-13", "mesh.damping_ratio=0.05"};
    gd_model *m = model_of(GD_SOURCE_DIR "/examples/cobem2023-backlash-paperfit.yaml", sets, 4);
    GD_CHECK(m != NULL);
    if (m) {
      double e = fd_check(m, "paperfit damped, 1 event", 0, 50, 1e-4, &ev);
      GD_CHECK_EQ_INT(ev, 1);
      GD_CHECK(e < 1e-6);
      e = fd_check(m, "paperfit damped, 3 events", 0, 400, 1e-3, &ev);
      GD_CHECK_EQ_INT(ev, 3);
      GD_CHECK(e < 1e-5);
      gd_model_free(m);
    }
  }
  {
    /* gdi_sim_retune gives the sim that gd_sim_create gives at that step: the same bits over
       a run with contact events (the paper-fit case, located, from rest) */
    const char *sets[] = {"solver.transitions=locate", "load.law=constant"};
    gd_model *m = model_of(GD_SOURCE_DIR "/examples/cobem2023-backlash-paperfit.yaml", sets, 2);
    GD_CHECK(m != NULL);
    if (m) {
      gd_solver_opts so = gd_model_case(m)->solver;
      const double dt = so.dt * 0.987654321;
      gd_sim *a = gd_sim_create(m, &so, NULL);
      so.dt = dt;
      gd_sim *b = gd_sim_create(m, &so, NULL);
      GD_CHECK(a && b);
      if (a && b) {
        const double f = gd_case_speed_hz(gd_model_case(m));
        GD_CHECK_STATUS(gdi_sim_retune(a, f, 0.0, NULL), GD_ERANGE);
        GD_CHECK_STATUS(gdi_sim_retune(a, f, dt, NULL), GD_OK);
        int same = 1, rc = GD_OK;
        for (int i = 0; i < 2000 && rc == GD_OK; i++) {
          rc = gd_sim_step(a, NULL);
          if (rc == GD_OK) rc = gd_sim_step(b, NULL);
          const gd_state *sa = gd_sim_state(a), *sb = gd_sim_state(b);
          same = same && sa->t == sb->t && memcmp(sa->q, sb->q, sizeof sa->q) == 0 &&
                 memcmp(sa->v, sb->v, sizeof sa->v) == 0;
        }
        gd_sim_stats st;
        gd_sim_get_stats(b, &st);
        printf("retune: 2000 steps of %.9g s, %llu events, bit-identical %d\n", dt, st.events,
               same);
        GD_CHECK_STATUS(rc, GD_OK);
        GD_CHECK(st.events > 0);
        GD_CHECK(same);
      }
      gd_sim_free(a);
      gd_sim_free(b);
      gd_model_free(m);
    }
  }
  printf("%d passed, %d failed\n", gd_test_passed_, gd_test_failed_);
  return gd_test_failed_ ? 1 : 0;
}
