/* SPDX-License-Identifier: GPL-3.0-or-later */
/* test_inputs.c: gd_model_create_inputs (doc/api.md "Tables and torques from arrays or
   callbacks"): tables from arrays give the runs of the same tables from files bit for bit,
   torque callbacks give the runs of the laws they equal (bit for bit where the law is held
   over the step too, to the midpoint rule's derived difference for the ripple), bad arrays
   and a non-finite torque are refused naming what is wrong */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dynamics.h"
#include "gd_test.h"
#include "gd_test_tmpdir.h"
#include "geardyn/geardyn.h"
#include "tangent.h"

enum { STEPS = 400 };

/* the default case with the sets applied */
static void make_case(gd_case *c, const char *const *sets, int n) {
  gd_error err = {0};
  gd_case_default(c);
  for (int i = 0; i < n; i++) GD_CHECK_STATUS(gd_case_set(c, sets[i], &err), GD_OK);
}

/* the states of two sims bit for bit (every column simulate writes) */
static int same_state(const gd_state *a, const gd_state *b) {
  return memcmp(&a->t, &b->t, sizeof a->t) == 0 && memcmp(a->q, b->q, sizeof a->q) == 0 &&
         memcmp(a->v, b->v, sizeof a->v) == 0 && memcmp(a->a, b->a, sizeof a->a) == 0 &&
         memcmp(&a->T1, &b->T1, sizeof a->T1) == 0 && memcmp(&a->T2, &b->T2, sizeof a->T2) == 0 &&
         memcmp(&a->k_m, &b->k_m, sizeof a->k_m) == 0 && memcmp(&a->p, &b->p, sizeof a->p) == 0 &&
         memcmp(&a->mesh_force, &b->mesh_force, sizeof a->mesh_force) == 0 &&
         a->contact == b->contact && a->load_high == b->load_high;
}

/* runs of models a and b, STEPS steps each: the number of steps whose states differ in any
   bit (the initial state counted as step 0) */
static int runs_differ(const gd_model *a, const gd_model *b) {
  gd_error err = {0};
  gd_sim *sa = gd_sim_create(a, NULL, &err), *sb = gd_sim_create(b, NULL, &err);
  GD_CHECK(sa && sb);
  if (!sa || !sb) {
    gd_sim_free(sa);
    gd_sim_free(sb);
    return -1;
  }
  int differ = !same_state(gd_sim_state(sa), gd_sim_state(sb));
  for (int i = 0; i < STEPS; i++) {
    GD_CHECK_STATUS(gd_sim_step(sa, &err), GD_OK);
    GD_CHECK_STATUS(gd_sim_step(sb, &err), GD_OK);
    differ += !same_state(gd_sim_state(sa), gd_sim_state(sb));
  }
  gd_sim_free(sa);
  gd_sim_free(sb);
  return differ;
}

/* the CSV file DIR/KEY.csv of the table x, y (every double exactly, %.17g) under header, and
   in set the --set text KEY=PATH that names it; 0 if it cannot be written */
static int write_table(const char *dir, const char *key, const char *header, const double *x,
                       const double *y, size_t n, char *set, size_t set_size) {
  char path[512];
  snprintf(path, sizeof path, "%s/%s.csv", dir, key);
  FILE *f = fopen(path, "w");
  GD_CHECK(f != NULL);
  if (!f) return 0;
  fprintf(f, "%s\n", header);
  for (size_t i = 0; i < n; i++) fprintf(f, "%.17g,%.17g\n", x[i], y[i]);
  fclose(f);
  snprintf(set, set_size, "%s=%s", key, path);
  return 1;
}

/* the mesh table of the default case's potential-energy model, n rows on its grid */
static size_t pe_table(double **th, double **k) {
  gd_case c;
  make_case(&c, NULL, 0);
  gd_model *m = gd_model_create(&c, NULL);
  GD_CHECK(m != NULL);
  const gd_mesh *mesh = gd_model_mesh(m);
  const size_t n = gd_mesh_positions(mesh);
  const double period = gd_model_geometry(m)->mesh_angle_period;
  *th = malloc(n * sizeof **th);
  *k = malloc(n * sizeof **k);
  for (size_t i = 0; i < n; i++) {
    gd_mesh_sample smp;
    GD_CHECK_STATUS(gd_mesh_sample_at(mesh, i, &smp), GD_OK);
    (*th)[i] = period * (double)i / (double)n;
    (*k)[i] = smp.k;
  }
  gd_model_free(m);
  return n;
}

/* the same mesh table from a CSV file (mesh.model table) and from arrays (the case's own
   model potential_energy, replaced): the same bits at every step, with and without backlash;
   the model's case says where the table came from */
static void test_mesh_arrays(const char *dir) {
  double *th, *k;
  const size_t n = pe_table(&th, &k);
  char set[600];
  if (!write_table(dir, "mesh.table", "theta1[rad],k[N/m]", th, k, n, set, sizeof set)) return;
  static const char *const backlash[] = {"pair.backlash=0", "pair.backlash=2e-6"};
  for (int b = 0; b < 2; b++) {
    const char *file_sets[] = {backlash[b], "mesh.model=table", set};
    gd_case cf, ca;
    make_case(&cf, file_sets, 3);
    make_case(&ca, backlash + b, 1);
    gd_error err = {0};
    gd_model *mf = gd_model_create(&cf, &err);
    gd_inputs in = {0};
    in.mesh_theta = th, in.mesh_k = k, in.mesh_n = n;
    gd_model *ma = gd_model_create_inputs(&ca, &in, &err);
    GD_CHECK(mf && ma);
    if (mf && ma) {
      const int d = runs_differ(mf, ma);
      printf("mesh table (%s): arrays and file differ at %d of %d states\n", backlash[b], d,
             STEPS + 1);
      GD_CHECK_EQ_INT(d, 0);
      GD_CHECK_EQ_INT(gd_model_input_sources(ma), GD_INPUT_MESH_ARRAYS);
      GD_CHECK_EQ_INT(gd_model_input_sources(mf), 0);
      GD_CHECK_EQ_INT(gd_model_case(ma)->mesh.model, GD_MESH_TABLE);
      GD_CHECK(strcmp(gd_model_case(ma)->mesh.table, "(arrays)") == 0);
      /* that case read for its files again: refused, naming the key */
      gd_error e2 = {0};
      gd_model *again = gd_model_create(gd_model_case(ma), &e2);
      GD_CHECK(again == NULL);
      gd_model_free(again);
      GD_CHECK_EQ_INT(e2.code, GD_EINVAL);
      GD_CHECK(strstr(e2.msg, "mesh.table") && strstr(e2.msg, "given as arrays"));
    }
    gd_model_free(mf);
    gd_model_free(ma);
  }
  free(th);
  free(k);
}

/* drive.table from a file and from arrays (the case's law ripple, replaced): the same bits */
static void test_drive_arrays(const char *dir) {
  static const double tt[] = {0.0, 0.001, 0.0025, 0.003}, TT[] = {50.0, 55.0, 45.0, 52.5};
  char set[600];
  if (!write_table(dir, "drive.table", "t[s],T1[N*m]", tt, TT, 4, set, sizeof set)) return;
  const char *file_sets[] = {"drive.law=table", set};
  gd_case cf, ca;
  make_case(&cf, file_sets, 2);
  make_case(&ca, NULL, 0);
  gd_error err = {0};
  gd_model *mf = gd_model_create(&cf, &err);
  gd_inputs in = {0};
  in.drive_t = tt, in.drive_T1 = TT, in.drive_n = 4;
  gd_model *ma = gd_model_create_inputs(&ca, &in, &err);
  GD_CHECK(mf && ma);
  if (mf && ma) {
    const int d = runs_differ(mf, ma);
    printf("drive table: arrays and file differ at %d of %d states\n", d, STEPS + 1);
    GD_CHECK_EQ_INT(d, 0);
    GD_CHECK_EQ_INT(gd_model_input_sources(ma), GD_INPUT_DRIVE_ARRAYS);
    GD_CHECK_EQ_INT(gd_model_case(ma)->drive.law, GD_DRIVE_TABLE);
    GD_CHECK(strcmp(gd_model_case(ma)->drive.table, "(arrays)") == 0);
  }
  gd_model_free(mf);
  gd_model_free(ma);
}

/* a torque callback's context: the constant it returns or the ripple of eq. (18), NaN from
   t_nan on, and the calls made */
typedef struct torque_ctx {
  double T, Tm, Tf, om, t_nan;
  unsigned long calls;
  int bad_state; /* a state whose t is not the callback's t, or not finite */
  double dt;     /* s, > 0: count the calls after t = 0 off the steps' midpoints (n + 1/2) dt */
  int off_mid;
} torque_ctx;

static int state_ok(double t, const gd_state *s) {
  int ok = s->t == t && isfinite(s->p) && isfinite(s->T1) && isfinite(s->T2);
  for (int i = 0; i < GD_NDOF; i++) ok = ok && isfinite(s->q[i]) && isfinite(s->v[i]);
  return ok;
}

static double constant_torque(void *ctx, double t, const gd_state *s) {
  torque_ctx *c = ctx;
  c->calls++;
  c->bad_state += !state_ok(t, s);
  if (c->dt > 0.0 && t > 0.0) {
    const double k = t / c->dt - 0.5;
    c->off_mid += !(fabs(k - round(k)) < 1e-6);
  }
  return t >= c->t_nan ? GD_NAN : c->T;
}

static double ripple_torque(void *ctx, double t, const gd_state *s) {
  torque_ctx *c = ctx;
  c->calls++;
  c->bad_state += !state_ok(t, s);
  return c->Tm + c->Tf * (1.0 - cos(c->om * t));
}

/* constant torques from callbacks against the laws that hold them: a load callback returning
   T2(0) against load.law constant, with the default relay replaced; a drive callback
   returning T_m against drive.law ripple with T_f = 0. Both laws hold their torque over each
   step as the callbacks do, and a jump by zero changes no bit: the same bits at every step */
static void test_constant_callbacks(void) {
  static const char *const backlash[] = {"pair.backlash=0", "pair.backlash=2e-6"};
  for (int b = 0; b < 2; b++) {
    const char *law_sets[] = {backlash[b], "load.law=constant"};
    gd_case cl, cc;
    make_case(&cl, law_sets, 2);
    make_case(&cc, backlash + b, 1);
    gd_error err = {0};
    gd_model *ml = gd_model_create(&cl, &err);
    GD_CHECK(ml != NULL);
    if (!ml) return;
    gd_model_matrices mat;
    gd_model_get_matrices(ml, &mat);
    /* without backlash every step is one sub-step: the calls are at t = 0 (the reset) and
       at each step's midpoint */
    torque_ctx tc = {.T = mat.load_torque0, .t_nan = GD_INF, .dt = b ? 0.0 : cc.solver.dt};
    gd_inputs in = {0};
    in.load = constant_torque, in.load_ctx = &tc;
    gd_model *mc = gd_model_create_inputs(&cc, &in, &err);
    GD_CHECK(mc != NULL);
    if (mc) {
      const int d = runs_differ(ml, mc);
      printf("load callback T2 = %.6g N m (%s): differs from load.law constant at %d of %d "
             "states, %lu calls\n", tc.T, backlash[b], d, STEPS + 1, tc.calls);
      GD_CHECK_EQ_INT(d, 0);
      GD_CHECK(tc.calls >= STEPS);
      GD_CHECK_EQ_INT(tc.bad_state, 0);
      GD_CHECK_EQ_INT(tc.off_mid, 0);
      if (!b) GD_CHECK_EQ_INT(tc.calls, STEPS + 1); /* the reset, then one a step */
      GD_CHECK_EQ_INT(gd_model_input_sources(mc), GD_INPUT_LOAD_CALLBACK);
    }
    gd_model_free(mc);
    gd_model_free(ml);
  }
  /* the drive callback under the relay and under the pi law (which the callbacks' sub-step
     start then evaluates after them) */
  static const char *const load_sets[] = {"load.law=relay", "load.law=pi"};
  for (int l = 0; l < 2; l++) {
    const char *law_sets[] = {"drive.floating_torque=0", load_sets[l]};
    gd_case cl;
    make_case(&cl, law_sets, 2);
    gd_error err = {0};
    gd_model *ml = gd_model_create(&cl, &err);
    torque_ctx tc = {.T = cl.drive.mean_torque, .t_nan = GD_INF};
    gd_inputs in = {0};
    in.drive = constant_torque, in.drive_ctx = &tc;
    gd_model *mc = gd_model_create_inputs(&cl, &in, &err);
    GD_CHECK(ml && mc);
    if (ml && mc) {
      const int d = runs_differ(ml, mc);
      printf("drive callback T1 = %.6g N m (%s): differs from drive.law ripple (T_f = 0) at %d "
             "of %d states\n", tc.T, load_sets[l], d, STEPS + 1);
      GD_CHECK_EQ_INT(d, 0);
      GD_CHECK_EQ_INT(tc.bad_state, 0);
      GD_CHECK_EQ_INT(gd_model_input_sources(mc), GD_INPUT_DRIVE_CALLBACK);
    }
    gd_model_free(mc);
    gd_model_free(ml);
  }
}

/* max over a run of |x - y| for the mesh displacement p of three runs: the law's (a), the
   callback's (b) and the law's with the ripple's mean part only (c: T_f cos removed) */
typedef struct ripple_runs {
  double dp_cb;    /* m, max |p_b - p_a| */
  double dp_cos;   /* m, max |p_a - p_c|: the response to T_f cos(omega t) */
  double dT1;      /* N m, max |T1_b - T1_a| as reported */
} ripple_runs;

/* a drive callback of eq. (18) against drive.law ripple. The law evaluates T1 at each step's
   ends (Newmark's trapezoid: impulse h (T(t0) + T(t1)) / 2), the callback once at the
   midpoint (impulse h T(t0 + h/2)); the difference per step is h^3 T''/8, i.e. a torque
   perturbation (h^2/8) T'' = (h omega)^2/8 T_f cos(omega t): the ripple's cosine scaled by
   (h omega)^2 / 8 (1.4e-5 at the default 1e-5 s and 1065 rad/s). The pair responds to it as
   to the cosine itself, scaled: |p_cb - p_law| <= (h omega)^2/8 max |p_cos| to first order,
   checked with a factor 2 for the second-order terms and the Newton tolerance's noise; and
   the reported T1 (the one held over the last step, from its midpoint) lags by h/2: at most
   T_f omega h / 2 */
static void test_ripple_callback(void) {
  gd_case cl, cm;
  make_case(&cl, NULL, 0);
  const double Tm = cl.drive.mean_torque, Tf = cl.drive.floating_torque, om = cl.drive.frequency;
  char set_m[64];
  snprintf(set_m, sizeof set_m, "drive.mean_torque=%.17g", Tm + Tf);
  const char *mean_sets[] = {"drive.floating_torque=0", set_m};
  make_case(&cm, mean_sets, 2);
  gd_error err = {0};
  gd_model *ml = gd_model_create(&cl, &err), *mm = gd_model_create(&cm, &err);
  torque_ctx tc = {.Tm = Tm, .Tf = Tf, .om = om};
  gd_inputs in = {0};
  in.drive = ripple_torque, in.drive_ctx = &tc;
  gd_model *mc = gd_model_create_inputs(&cl, &in, &err);
  GD_CHECK(ml && mm && mc);
  if (!ml || !mm || !mc) return;
  gd_sim *sa = gd_sim_create(ml, NULL, &err), *sb = gd_sim_create(mc, NULL, &err),
         *sc = gd_sim_create(mm, NULL, &err);
  GD_CHECK(sa && sb && sc);
  ripple_runs r = {0};
  const double h = cl.solver.dt;
  for (int i = 0; i < 4000 && sa && sb && sc; i++) {
    GD_CHECK_STATUS(gd_sim_step(sa, &err), GD_OK);
    GD_CHECK_STATUS(gd_sim_step(sb, &err), GD_OK);
    GD_CHECK_STATUS(gd_sim_step(sc, &err), GD_OK);
    const gd_state *a = gd_sim_state(sa), *b = gd_sim_state(sb), *c = gd_sim_state(sc);
    r.dp_cb = fmax(r.dp_cb, fabs(b->p - a->p));
    r.dp_cos = fmax(r.dp_cos, fabs(a->p - c->p));
    r.dT1 = fmax(r.dT1, fabs(b->T1 - a->T1));
  }
  const double scale = (h * om) * (h * om) / 8.0;
  printf("ripple callback over 40 ms: max |dp| %.3g m against the bound %.3g m ((h om)^2/8 = "
         "%.3g of the cosine's response %.3g m, ratio %.3g); max |dT1| %.3g N m (lag bound "
         "%.3g)\n", r.dp_cb, 2.0 * scale * r.dp_cos, scale, r.dp_cos, r.dp_cb / (scale * r.dp_cos),
         r.dT1, 0.5 * Tf * om * h);
  GD_CHECK(r.dp_cos > 0.0);
  GD_CHECK(r.dp_cb <= 2.0 * scale * r.dp_cos);
  GD_CHECK(r.dT1 <= 0.5 * Tf * om * h * (1.0 + 1e-9));
  GD_CHECK_EQ_INT(tc.bad_state, 0);
  gd_sim_free(sa);
  gd_sim_free(sb);
  gd_sim_free(sc);
  gd_model_free(ml);
  gd_model_free(mm);
  gd_model_free(mc);
}

/* a callback returning NaN: GD_ECALLBACK from the step (the sim still at the step's start,
   finite), or from gd_sim_create when it is NaN at t = 0; the sensitivity refuses callbacks */
static void test_callback_refused(void) {
  gd_case c;
  make_case(&c, NULL, 0);
  gd_error err = {0};
  torque_ctx tc = {.T = 10.0, .t_nan = 1e-3};
  gd_inputs in = {0};
  in.load = constant_torque, in.load_ctx = &tc;
  gd_model *m = gd_model_create_inputs(&c, &in, &err);
  GD_CHECK(m != NULL);
  if (!m) return;
  gd_sim *s = gd_sim_create(m, NULL, &err);
  GD_CHECK(s != NULL);
  int rc = GD_OK, steps = 0;
  while (s && rc == GD_OK && steps < 1000) {
    rc = gd_sim_step(s, &err);
    steps += rc == GD_OK;
  }
  printf("NaN load torque: %s after %d steps: %s\n", gd_status_name(rc), steps, err.msg);
  GD_CHECK_EQ_INT(rc, GD_ECALLBACK);
  GD_CHECK_EQ_INT(err.code, GD_ECALLBACK);
  GD_CHECK(strstr(err.msg, "load torque callback returned nan") != NULL);
  GD_CHECK_EQ_INT(steps, 100); /* the 101st step, from 1 ms: its midpoint is the first past it */
  if (s) {
    const gd_state *st = gd_sim_state(s);
    GD_CHECK(state_ok(st->t, st));
    GD_CHECK_CLOSE(st->t, 1e-3, 0.0, 1e-15);
    /* the sensitivity of orbit and continue refuses a model with callbacks */
    double S[24 * 24] = {0};
    gd_error e2 = {0};
    GD_CHECK_STATUS(gdi_tangent_advance(s, st->t + c.solver.dt, 24, S, NULL, &e2), GD_EINVAL);
    GD_CHECK(strstr(e2.msg, "callback") != NULL);
  }
  gd_sim_free(s);
  /* NaN at t = 0: the sim is refused */
  tc.t_nan = 0.0;
  err = (gd_error){0};
  s = gd_sim_create(m, NULL, &err);
  GD_CHECK(s == NULL);
  GD_CHECK_EQ_INT(err.code, GD_ECALLBACK);
  gd_sim_free(s);
  gd_model_free(m);
}

/* one refusal of create_inputs: the code and a part of the message */
static void refused(const gd_inputs *in, int code, const char *want) {
  gd_case c;
  make_case(&c, NULL, 0);
  gd_error err = {0};
  gd_model *m = gd_model_create_inputs(&c, in, &err);
  GD_CHECK(m == NULL);
  gd_model_free(m);
  GD_CHECK_EQ_INT(err.code, code);
  if (!strstr(err.msg, want)) fprintf(stderr, "message \"%s\" lacks \"%s\"\n", err.msg, want);
  GD_CHECK(strstr(err.msg, want) != NULL);
}

/* bad arrays: refused with the table's place (row i, 0-based) and key, as the file's rows */
static void test_bad_arrays(void) {
  double *th, *k;
  const size_t n = pe_table(&th, &k);
  gd_inputs in = {0};
  in.mesh_theta = th, in.mesh_k = k, in.mesh_n = n;
  k[3] = GD_NAN;
  refused(&in, GD_EINVAL, "mesh table (arrays), row 3: mesh.table: theta1 = ");
  refused(&in, GD_EINVAL, "theta1 and k must be finite numbers");
  k[3] = -1.0;
  refused(&in, GD_EINVAL, "mesh table (arrays), row 3: mesh.table: k = -1 N/m; every stiffness "
                          "must be > 0");
  k[3] = k[2];
  const double t5 = th[5];
  th[5] = th[6]; /* not on the uniform grid (unsorted: rows 5 and 6 equal) */
  refused(&in, GD_EINVAL, "mesh table (arrays), row 5: mesh.table: theta1 = ");
  th[5] = t5;
  in.mesh_n = 1;
  refused(&in, GD_EINVAL, "mesh table (arrays), row 0: mesh.table: 1 rows; at least 8 are needed");
  in.mesh_k = NULL;
  refused(&in, GD_EINVAL, "mesh_n = 1 with a NULL mesh_theta or mesh_k (mesh.table)");
  free(th);
  free(k);

  double tt[] = {0.0, 0.002, 0.001}, TT[] = {50.0, 51.0, 52.0};
  gd_inputs d = {0};
  d.drive_t = tt, d.drive_T1 = TT, d.drive_n = 3;
  refused(&d, GD_EINVAL, "drive table (arrays), row 2: drive.table: t = 0.001 s is before the "
                         "row before (t = 0.002 s); times must increase strictly");
  tt[2] = 0.002;
  refused(&d, GD_EINVAL, "drive table (arrays), row 2: drive.table: t = 0.002 s repeats");
  tt[2] = 0.003;
  TT[1] = GD_INF;
  refused(&d, GD_EINVAL, "drive table (arrays), row 1: drive.table: t = 0.002, T1 = inf; t and "
                         "T1 must be finite numbers");
  TT[1] = 51.0;
  d.drive_n = 1;
  refused(&d, GD_EINVAL, "drive table (arrays), row 0: drive.table: 1 row; at least 2 are needed");
  d.drive_n = 3;
  torque_ctx tc = {.T = 50.0, .t_nan = GD_INF};
  d.drive = constant_torque, d.drive_ctx = &tc;
  refused(&d, GD_EINVAL, "drive arrays (drive.table) and a drive callback both give T1");
}

/* gd_model_create is gd_model_create_inputs with no inputs, and with a zeroed gd_inputs */
static void test_no_inputs(void) {
  gd_case c;
  make_case(&c, NULL, 0);
  gd_error err = {0};
  gd_inputs none = {0};
  gd_model *a = gd_model_create(&c, &err), *b = gd_model_create_inputs(&c, &none, &err);
  GD_CHECK(a && b);
  if (a && b) {
    GD_CHECK_EQ_INT(runs_differ(a, b), 0);
    GD_CHECK_EQ_INT(gd_model_input_sources(b), 0);
    GD_CHECK(memcmp(gd_model_case(a), gd_model_case(b), sizeof c) == 0);
  }
  gd_model_free(a);
  gd_model_free(b);
}

int main(void) {
  char dir[256];
  GD_CHECK(gd_test_make_tmpdir(dir, sizeof dir, "inputs"));
  test_mesh_arrays(dir);
  test_drive_arrays(dir);
  test_constant_callbacks();
  test_ripple_callback();
  test_callback_refused();
  test_bad_arrays();
  test_no_inputs();
  char cmd[300];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
  if (dir[0] && system(cmd) != 0) fprintf(stderr, "could not remove %s\n", dir);
  return gd_test_summary();
}
