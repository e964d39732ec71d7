/* SPDX-License-Identifier: GPL-3.0-or-later */
/* gear_orbit.c: the gear pair of a case as a periodic system for shooting, Floquet multipliers
   and continuation (gd_periodic_ops; doc/theory.md, "The gear pair's flow and its
   sensitivity"): the flow is the sim's own stepping on a grid that divides the period, its
   sensitivity the tangent propagation through the sub-steps (src/dynamics/tangent.c), the
   measures those of summary.json's steady state over one period */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "geardyn/gd_orbit.h"
#include "gd_internal.h"
#include "run_stats.h"
#include "tangent.h"

enum { NX = 2 * GD_NDOF, NE = 1 };

struct gd_gear_orbit {
  gd_periodic_ops ops;
  gd_case c;        /* the case as given */
  int key;          /* the parameter's index in the schema */
  char key_name[96];
  int speed_key;    /* 0: another key, 1: drive.initial_speed_hz, 60: drive.initial_speed_rpm */
  double param0;    /* its value in the case */
  int angle_div;    /* the period's angle is 2 pi / angle_div of gear 1 */
  gd_model *m;      /* the model at m_param (the case's for a speed key) */
  double m_param;
  gd_sim *s;        /* the sim on the grid s_dt at the speed s_hz */
  double s_dt, s_hz;
  double T2_0;      /* N m, the model's constant load torque */
  double T_hold;    /* s, the period whose grid the flows keep (hold_grid), 0: none */
  /* the measures of the last sample (gd_gear_orbit_sample), for a second call on the same
     orbit: the grazing function's, then the branch's own */
  int have_last;
  double last_lambda, last_x0[NX], last_xe;
  int last_periods;
  gd_gear_orbit_measures last;
};

static int gcd_int(int a, int b) {
  while (b) {
    int t = a % b;
    a = b;
    b = t;
  }
  return a;
}

/* gear 1's speed (Hz) at lambda */
static double speed_hz(const gd_gear_orbit *g, double lambda) {
  if (g->speed_key == 1) return lambda;
  if (g->speed_key == 60) return lambda / 60.0;
  return gd_case_speed_hz(&g->c);
}

static int orbit_period(void *ctx, double lambda, double *T, gd_error *err) {
  const gd_gear_orbit *g = ctx;
  const double f = speed_hz(g, lambda);
  if (!(f > 0.0) || !isfinite(f))
    GD_FAIL(err, GD_ERANGE, "%s: the orbit needs gear 1 turning (a speed > 0), got %g",
            g->key_name, lambda);
  *T = 1.0 / ((double)g->angle_div * f);
  return GD_OK;
}

/* the model at lambda: rebuilt for a parameter other than the speed when it changes */
static int ensure_model(gd_gear_orbit *g, double lambda, gd_error *err) {
  if (g->m && (g->speed_key || lambda == g->m_param)) return GD_OK;
  gd_case c = g->c;
  char set[160];
  snprintf(set, sizeof set, "%s=%.17g", g->key_name, lambda);
  int rc = gd_case_set(&c, set, err);
  if (rc != GD_OK) return rc;
  gd_model *m = gd_model_create(&c, err);
  if (!m) return err && err->code ? err->code : GD_EINVAL;
  gd_sim_free(g->s);
  g->s = NULL;
  gd_model_free(g->m);
  g->m = m;
  g->m_param = lambda;
  gd_model_matrices mat;
  gd_model_get_matrices(m, &mat);
  g->T2_0 = mat.load_torque0;
  return GD_OK;
}

/* the sim at lambda on the grid dt, with the load T2_0 + xe */
static int ensure_sim(gd_gear_orbit *g, double lambda, double dt, const double *xe,
                      gd_error *err) {
  int rc = ensure_model(g, lambda, err);
  if (rc != GD_OK) return rc;
  const double f = speed_hz(g, lambda);
  if (!g->s) {
    gd_solver_opts so = gd_model_case(g->m)->solver;
    so.dt = dt;
    g->s = gd_sim_create(g->m, &so, err);
    if (!g->s) return err && err->code ? err->code : GD_ENOMEM;
    g->s_dt = dt;
    g->s_hz = gd_case_speed_hz(gd_model_case(g->m));
  }
  if (g->s_dt != dt || g->s_hz != f) {
    if ((rc = gdi_sim_retune(g->s, f, dt, err)) != GD_OK) return rc;
    g->s_dt = dt;
    g->s_hz = f;
  }
  return gdi_sim_set_constant_load(g->s, g->T2_0 + (xe ? xe[0] : 0.0), err);
}

/* the orbit's grid over the span t1 - t0: the finest step that divides it without exceeding
   the case's (of the model at the parameter), and t0 as a grid index (t0 must be a whole
   number of spans). M segments of a period share the period's grid when M divides its
   steps */
static int orbit_grid(const gd_gear_orbit *g, double lambda, double t0, double t1, double *dt,
                      long long *n0, long long *n, gd_error *err) {
  const double span = t1 - t0;
  if (!(span > 0.0) || !(t0 >= 0.0))
    GD_FAIL(err, GD_EINVAL, "gear orbit flow: needs 0 <= t0 < t1, got %g, %g", t0, t1);
  const double dt_case = gd_model_case(g->m)->solver.dt; /* the key may be solver.dt */
  /* a held grid: the steps the same share of the held period has (hold_grid) */
  double T = 0.0, held = span;
  if (g->T_hold > 0.0 && orbit_period((void *)g, lambda, &T, err) == GD_OK)
    held = span * (g->T_hold / T);
  *n = (long long)ceil(held / dt_case * (1.0 - 1e-12));
  if (*n < 1) *n = 1;
  *dt = span / (double)*n;
  *n0 = llround(t0 / *dt);
  if (fabs((double)*n0 * *dt - t0) > 1e-9 * *dt)
    GD_FAIL(err, GD_EINVAL,
            "gear orbit flow: t0 = %g s is not a whole number of segments of %g s", t0, span);
  return GD_OK;
}

static void x_to_state(const gd_sim *s, const double *x, double *q, double *v) {
  double w[2];
  gdi_sim_rigid_rates(s, w);
  memcpy(q, x, sizeof(double) * GD_NDOF);
  memcpy(v, x + GD_NDOF, sizeof(double) * GD_NDOF);
  v[GD_DOF_THX1] += w[0];
  v[GD_DOF_THX2] += w[1];
}

static void state_to_x(const gd_sim *s, double *x) {
  const gd_state *st = gd_sim_state(s);
  double w[2];
  gdi_sim_rigid_rates(s, w);
  memcpy(x, st->q, sizeof st->q);
  memcpy(x + GD_NDOF, st->v, sizeof st->v);
  x[GD_NDOF + GD_DOF_THX1] -= w[0];
  x[GD_NDOF + GD_DOF_THX2] -= w[1];
}

static int orbit_flow(void *ctx, double lambda, const double *xe, double t0, double t1,
                      const double *x0, double *x1, double *J, gd_error *err) {
  gd_gear_orbit *g = ctx;
  double dt;
  long long n0, n;
  int rc = ensure_model(g, lambda, err);
  if (rc == GD_OK) rc = orbit_grid(g, lambda, t0, t1, &dt, &n0, &n, err);
  if (rc == GD_OK) rc = ensure_sim(g, lambda, dt, xe, err);
  if (rc != GD_OK) return rc;
  const double ta = (double)n0 * dt, tb = (double)(n0 + n) * dt;
  double q[GD_NDOF], v[GD_NDOF];
  x_to_state(g->s, x0, q, v);
  if ((rc = gd_sim_set_state(g->s, ta, q, v, err)) != GD_OK) return rc;
  if (J) {
    /* the columns: the 24 start components, then the load offset (-1 in thx2's residual) */
    enum { MC = NX + NE };
    double S[MC * NX] = {0}, Rp[MC * GD_NDOF] = {0};
    for (int j = 0; j < NX; j++) S[j * NX + j] = 1.0;
    Rp[NX * GD_NDOF + GD_DOF_THX2] = -1.0;
    if ((rc = gdi_tangent_advance(g->s, tb, MC, S, Rp, err)) != GD_OK) return rc;
    for (int i = 0; i < NX; i++)
      for (int j = 0; j < MC; j++) J[i * MC + j] = S[j * NX + i];
  } else {
    while (gd_sim_state(g->s)->t < tb)
      if ((rc = gd_sim_step(g->s, err)) != GD_OK) return rc;
  }
  state_to_x(g->s, x1);
  return GD_OK;
}

/* hold_grid: the grid of the period at lambda kept until released */
static int orbit_hold_grid(void *ctx, int on, double lambda, gd_error *err) {
  gd_gear_orbit *g = ctx;
  g->T_hold = 0.0;
  if (!on) return GD_OK;
  double T = 0.0;
  int rc = orbit_period(g, lambda, &T, err);
  if (rc == GD_OK) g->T_hold = T;
  return rc;
}

gd_gear_orbit *gd_gear_orbit_create(const gd_case *c, const char *param_key, gd_error *err) {
  if (!c) {
    gdi_fail(err, GD_EINVAL, "gd_gear_orbit_create: case is NULL");
    return NULL;
  }
  if (gd_case_validate(c, err) != GD_OK) return NULL;
  char where[256];
  const char *key = param_key ? param_key : "drive.initial_speed_hz";
  if (c->load.law != GD_LOAD_CONSTANT) {
    gdi_fail(err, GD_ERANGE,
             "%s: the relay has no periodic steady state (its torque switches on the driven "
             "speed); a periodic orbit needs load.law: constant",
             gd_case_where(c, "load.law", where, sizeof where));
    return NULL;
  }
  if (c->drive.floating_torque != 0.0 && c->drive.frequency > 0.0) {
    gdi_fail(err, GD_ERANGE,
             "%s: a drive ripple at the fixed drive.frequency has no period common with the "
             "mesh at every speed; a periodic orbit needs drive.floating_torque: 0",
             gd_case_where(c, "drive.floating_torque", where, sizeof where));
    return NULL;
  }
  if (c->pair.backlash > 0.0 && c->solver.transitions != GD_TRANSITIONS_LOCATE) {
    gdi_fail(err, GD_ERANGE,
             "%s: the orbit's sensitivity through contact events needs them located: "
             "solver.transitions: locate (got halve)",
             gd_case_where(c, "solver.transitions", where, sizeof where));
    return NULL;
  }
  double pv;
  gd_error e2 = gdi_error_child(err);
  if (gd_case_get_number(c, key, &pv, &e2) != GD_OK || GD_IS_AUTO(pv)) {
    gdi_fail(err, GD_EINVAL, "%s: the orbit's parameter must be a numeric case key with a value",
             key);
    return NULL;
  }
  gd_gear_orbit *g = calloc(1, sizeof *g);
  if (!g) {
    gdi_fail(err, GD_ENOMEM, "gd_gear_orbit_create: out of memory");
    return NULL;
  }
  g->c = *c;
  g->key = gd_case_key_index(key);
  snprintf(g->key_name, sizeof g->key_name, "%s", key);
  g->speed_key = strcmp(key, "drive.initial_speed_hz") == 0   ? 1
                 : strcmp(key, "drive.initial_speed_rpm") == 0 ? 60
                                                               : 0;
  g->param0 = pv;
  g->m_param = pv;
  const int z1 = c->gear1.teeth, n = c->mesh.ste_order;
  g->angle_div = c->mesh.ste_amplitude != 0.0 && n > 0 ? gcd_int(z1, n) : z1;
  g->ops.n = NX;
  g->ops.n_extra = NE;
  g->ops.fixed[0] = GD_DOF_THX1;
  g->ops.n_trivial = 2;
  g->ops.period = orbit_period;
  g->ops.flow = orbit_flow;
  g->ops.hold_grid = orbit_hold_grid;
  g->m = gd_model_create(c, err);
  if (!g->m) {
    free(g);
    return NULL;
  }
  gd_model_matrices mat;
  gd_model_get_matrices(g->m, &mat);
  g->T2_0 = mat.load_torque0;
  return g;
}

void gd_gear_orbit_free(gd_gear_orbit *g) {
  if (!g) return;
  gd_sim_free(g->s);
  gd_model_free(g->m);
  free(g);
}

const gd_periodic_ops *gd_gear_orbit_ops(const gd_gear_orbit *g) { return g ? &g->ops : NULL; }
void *gd_gear_orbit_ctx(gd_gear_orbit *g) { return g; }
double gd_gear_orbit_param(const gd_gear_orbit *g) { return g ? g->param0 : (double)GD_NAN; }

/* the grid of whole periods: step and steps per period */
static int period_grid(gd_gear_orbit *g, double lambda, double *T, double *dt, long long *n,
                       gd_error *err) {
  int rc = orbit_period(g, lambda, T, err);
  long long n0;
  if (rc == GD_OK) rc = ensure_model(g, lambda, err);
  if (rc == GD_OK) rc = orbit_grid(g, lambda, 0.0, *T, dt, &n0, n, err);
  return rc;
}

int gd_gear_orbit_guess(gd_gear_orbit *g, double lambda, double settle, double *x0, double *xe,
                        gd_error *err) {
  if (!g || !x0) GD_FAIL(err, GD_EINVAL, "gd_gear_orbit_guess: NULL argument");
  double T = 0.0, dt = 0.0;
  long long n = 0;
  int rc = period_grid(g, lambda, &T, &dt, &n, err);
  if (rc == GD_OK) rc = ensure_sim(g, lambda, dt, NULL, err);
  if (rc == GD_OK) rc = gd_sim_reset(g->s, err);
  if (rc != GD_OK) return rc;
  const long long periods = settle > 0.0 ? (long long)ceil(settle / T) : 0;
  const double tend = (double)(periods * n) * dt;
  while (rc == GD_OK && gd_sim_state(g->s)->t < tend) rc = gd_sim_step(g->s, err);
  if (rc != GD_OK) return rc;
  state_to_x(g->s, x0);
  /* the rigid rotation removed: thx1 to 0 and thx2 by the rolling ratio, which keeps p */
  double w[2];
  gdi_sim_rigid_rates(g->s, w);
  const double phi = x0[GD_DOF_THX1];
  x0[GD_DOF_THX1] = 0.0;
  x0[GD_DOF_THX2] -= phi * w[1] / w[0];
  if (xe) xe[0] = 0.0;
  return GD_OK;
}

int gd_gear_orbit_sample(gd_gear_orbit *g, double lambda, const double *x0, const double *xe,
                         int periods, int (*fn)(void *user, const gd_state *st), void *user,
                         gd_gear_orbit_measures *out, gd_error *err) {
  if (!g || !x0) GD_FAIL(err, GD_EINVAL, "gd_gear_orbit_sample: NULL argument");
  if (periods < 1) GD_FAIL(err, GD_ERANGE, "periods: must be >= 1, got %d", periods);
  const double xe0 = xe ? xe[0] : 0.0;
  const int same = g->have_last && lambda == g->last_lambda && periods == g->last_periods &&
                   xe0 == g->last_xe && memcmp(x0, g->last_x0, sizeof g->last_x0) == 0;
  if (same && !fn && out) {
    *out = g->last;
    return GD_OK;
  }
  g->have_last = 0;
  double T = 0.0, dt = 0.0;
  long long n = 0;
  int rc = period_grid(g, lambda, &T, &dt, &n, err);
  if (rc == GD_OK) rc = ensure_sim(g, lambda, dt, xe, err);
  if (rc != GD_OK) return rc;
  double q[GD_NDOF], v[GD_NDOF];
  x_to_state(g->s, x0, q, v);
  if ((rc = gd_sim_set_state(g->s, 0.0, q, v, err)) != GD_OK) return rc;
  gd_model_matrices mat;
  gd_model_get_matrices(g->m, &mat);
  const double b = mat.half_backlash;
  gdi_stats acc;
  gdi_stats_init(&acc, 0.0, b);
  gd_state prev = *gd_sim_state(g->s);
  gdi_stats_point(&acc, &prev);
  double p_min = prev.p, p_max = prev.p;
  const long long steps = n * periods;
  /* the contact flags over the orbit, for the episodes counted around the cycle */
  signed char *flag = malloc((size_t)steps + 1);
  if (!flag) GD_FAIL(err, GD_ENOMEM, "gd_gear_orbit_sample: out of memory");
  flag[0] = (signed char)prev.contact;
  if (fn && fn(user, &prev)) rc = GD_ECALLBACK;
  for (long long k = 1; rc == GD_OK && k <= steps; k++) {
    if ((rc = gd_sim_step(g->s, err)) != GD_OK) break;
    const gd_state *st = gd_sim_state(g->s);
    gdi_stats_point(&acc, st);
    gdi_stats_step(&acc, &prev, st);
    p_min = fmin(p_min, st->p);
    p_max = fmax(p_max, st->p);
    flag[k] = (signed char)st->contact;
    if (fn && fn(user, st)) rc = GD_ECALLBACK;
    prev = *st;
  }
  if (rc == GD_ECALLBACK) gdi_fail(err, rc, "gd_gear_orbit_sample: the callback stopped it");
  if (rc == GD_OK && out) {
    gd_sim_stats ss;
    gd_sim_get_stats(g->s, &ss);
    gdi_stats_result r;
    gdi_stats_finish(&acc, &ss, mat.static_mesh_force, &r);
    double w[2];
    gdi_sim_rigid_rates(g->s, w);
    const double Tn = T * (double)periods;
    out->period = Tn;
    out->mean_speed = w[0] + (gd_sim_state(g->s)->q[GD_DOF_THX1] - x0[GD_DOF_THX1]) / Tn;
    out->dynamic_factor = r.dynamic_factor;
    out->dte_rms = r.dte_rms;
    out->h_min = acc.h_min;
    out->h_max = acc.h_max;
    out->p_min = p_min;
    out->p_max = p_max;
    out->contact_loss_fraction = b > 0.0 ? r.contact_loss_fraction : 0.0;
    /* episodes around the cycle (the orbit repeats): an entry from drive-side contact into
       the gap or the back side, double-sided if the back side comes before the drive side
       again; none without backlash or without drive-side contact */
    int episodes = 0, dbl = 0;
    long long k0 = -1;
    for (long long k = 0; k < steps && b > 0.0; k++)
      if (flag[k] == 1) {
        k0 = k;
        break;
      }
    if (k0 >= 0) {
      int in = 0, back = 0;
      for (long long j = 1; j <= steps; j++) {
        const int c0 = flag[(k0 + j - 1) % steps], c1 = flag[(k0 + j) % steps];
        if (!in && c0 == 1 && c1 != 1) {
          in = 1;
          back = c1 == -1;
          episodes++;
        } else if (in) {
          if (c1 == -1) back = 1;
          if (c1 == 1) {
            dbl |= back;
            in = 0;
          }
        }
      }
      if (in) dbl |= back;
    }
    out->impacts_per_period = episodes;
    out->double_sided = dbl;
    g->have_last = 1;
    g->last_lambda = lambda;
    g->last_periods = periods;
    g->last_xe = xe0;
    memcpy(g->last_x0, x0, sizeof g->last_x0);
    g->last = *out;
  }
  free(flag);
  return rc;
}
