/* SPDX-License-Identifier: GPL-3.0-or-later */
/* gear_driver.c: the periodic orbits of a case as `geardyn orbit` and `geardyn continue`
   compute them (gd_orbit_case, gd_continue_case): the first orbit by shooting from a settled
   guess, its measures, the branch with its labelled points, and their JSON and CSV texts */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "gd_internal.h"
#include "geardyn/gd_json.h"
#include "geardyn/gd_model.h"
#include "geardyn/gd_orbit.h"
#include "json_text.h"

/* s of simulation from the case's initial state before the first shooting guess: a few
   hundred mesh periods, long enough for the mesh mode's transient (decay rates of hundreds
   of 1/s), not for the supports' (2.6 1/s), which Newton removes */
static const double settle_s = 0.5;

enum { MAX_PERIODS = 1000, MAX_POINTS = 1000000, DEFAULT_POINTS = 1000 };

/* the orbit at lambda by shooting from the state after the settling run
   (gd_gear_orbit_guess): o filled, a gd_status */
static int shoot_first(gd_gear_orbit *g, double lambda, const gd_orbit_opts *opts, gd_orbit *o,
                       gd_error *err) {
  double x0[GD_ORBIT_MAX_DIM] = {0}, xe[GD_ORBIT_MAX_EXTRA] = {0};
  memset(o, 0, sizeof *o);
  int rc = gd_gear_orbit_guess(g, lambda, settle_s, x0, xe, err);
  if (rc == GD_OK)
    rc = gd_orbit_shoot(gd_gear_orbit_ops(g), gd_gear_orbit_ctx(g), lambda, x0, xe, opts, o,
                        err);
  return rc;
}

static int check_periods(int periods, gd_error *err) {
  if (periods < 1 || periods > MAX_PERIODS)
    GD_FAIL(err, GD_EINVAL, "periods: must be an integer from 1 to %d, got %d", MAX_PERIODS,
            periods);
  return GD_OK;
}

static bool stopped(const volatile sig_atomic_t *stop) { return stop && *stop; }

/* the gear pair of c with the parameter key (NULL: drive.initial_speed_hz) into *g, or its
   refusal */
static int gear_pair(const gd_case *c, const char *key, gd_gear_orbit **g, gd_error *err) {
  gd_error e = gdi_error_child(err);
  *g = gd_gear_orbit_create(c, key, &e);
  if (!*g) GD_FAIL(err, e.code ? e.code : GD_EINVAL, "%s", e.msg);
  return GD_OK;
}

/* ------------------------------------------------------------------------ orbit */

void gd_orbit_case_opts_default(gd_orbit_case_opts *o) {
  if (!o) return;
  memset(o, 0, sizeof *o);
  o->periods = 1;
}

/* item (NULL: out of memory) added to o under key, or deleted: false when it could not be */
static bool add_item(cJSON *o, const char *key, cJSON *item) {
  if (item && cJSON_AddItemToObject(o, key, item)) return true;
  cJSON_Delete(item);
  return false;
}

/* a new object appended to array a (NULL: out of memory) */
static cJSON *append_object(cJSON *a) {
  cJSON *e = cJSON_CreateObject();
  if (e && !cJSON_AddItemToArray(a, e)) {
    cJSON_Delete(e);
    e = NULL;
  }
  return e;
}

static cJSON *multipliers_json(const gd_multiplier *mu, int n) {
  cJSON *a = cJSON_CreateArray();
  bool ok = a != NULL;
  for (int i = 0; ok && i < n; i++) {
    cJSON *e = append_object(a);
    ok = e && cJSON_AddNumberToObject(e, "re", mu[i].re);
    ok = ok && cJSON_AddNumberToObject(e, "im", mu[i].im);
    ok = ok && cJSON_AddNumberToObject(e, "abs", mu[i].abs);
  }
  if (!ok) {
    cJSON_Delete(a);
    return NULL;
  }
  return a;
}

/* orbit.json's object: the measures null where the orbit was not measured */
static cJSON *orbit_tree(const gd_orbit_case_result *r) {
  const gd_orbit *o = &r->orbit;
  const gd_gear_orbit_measures *me = r->measured ? &r->measures : NULL;
  const double none = GD_NAN; /* a measure of an orbit not measured */
  cJSON *j = cJSON_CreateObject();
  bool ok = j && gdi_json_num(j, "period", me ? me->period : o->period);
  ok = ok && gdi_json_num(j, "mean_speed", me ? me->mean_speed : none);
  ok = ok && add_item(j, "multipliers", multipliers_json(o->multipliers, o->n_multipliers));
  ok = ok && add_item(j, "trivial_multipliers", multipliers_json(o->trivial, o->n_trivial));
  ok = ok && gdi_json_num(j, "max_abs_multiplier", o->max_abs_multiplier);
  ok = ok && cJSON_AddBoolToObject(j, "stable", o->stable != 0);
  ok = ok && gdi_json_num(j, "dynamic_factor", me ? me->dynamic_factor : none);
  ok = ok && gdi_json_num(j, "dte_rms", me ? me->dte_rms : none);
  ok = ok && gdi_json_num(j, "h_min", me ? me->h_min : none);
  ok = ok && gdi_json_num(j, "h_max", me ? me->h_max : none);
  ok = ok && gdi_json_num(j, "p_min", me ? me->p_min : none);
  ok = ok && gdi_json_num(j, "p_max", me ? me->p_max : none);
  ok = ok && gdi_json_num(j, "contact_loss_fraction", me ? me->contact_loss_fraction : none);
  ok = ok && cJSON_AddNumberToObject(j, "impacts_per_period", me ? me->impacts_per_period : 0);
  ok = ok && cJSON_AddBoolToObject(j, "double_sided", me && me->double_sided);
  ok = ok && gdi_json_num(j, "residual", o->residual);
  ok = ok && cJSON_AddNumberToObject(j, "iterations", o->iterations);
  ok = ok && cJSON_AddStringToObject(j, "status", r->status);
  if (!ok) {
    cJSON_Delete(j);
    return NULL;
  }
  return j;
}

int gd_orbit_case(const gd_case *c, const gd_orbit_case_opts *opts, gd_orbit_case_result *res,
                  char **json, gd_error *err) {
  if (json) *json = NULL;
  gd_orbit_case_opts o;
  gd_orbit_case_opts_default(&o);
  if (opts) o = *opts;
  if (o.periods == 0) o.periods = 1;
  if (!c) GD_FAIL(err, GD_EINVAL, "gd_orbit_case: NULL case");
  int rc = check_periods(o.periods, err);
  if (rc != GD_OK) return rc;
  gd_gear_orbit *g = NULL;
  rc = gear_pair(c, NULL, &g, err);
  if (rc != GD_OK) return rc;
  gd_orbit_case_result *r = malloc(sizeof *r);
  if (!r) {
    gd_gear_orbit_free(g);
    GD_FAIL(err, GD_ENOMEM, "gd_orbit_case: out of memory");
  }
  memset(r, 0, sizeof *r);
  const double lambda = gd_gear_orbit_param(g);
  gd_orbit_opts so = {0};
  so.periods = o.periods;
  rc = stopped(o.stop) ? gdi_fail(err, GD_EINTERRUPT, "orbit: interrupted before the shooting")
                       : shoot_first(g, lambda, &so, &r->orbit, err);
  r->converged = rc == GD_OK;
  if (r->converged && stopped(o.stop))
    rc = gdi_fail(err, GD_EINTERRUPT, "orbit: interrupted before the orbit was measured");
  if (rc == GD_OK) {
    rc = gd_gear_orbit_sample(g, lambda, r->orbit.x0, r->orbit.xe, o.periods, o.sample,
                              o.sample_ctx, &r->measures, err);
    r->measured = rc == GD_OK;
  }
  snprintf(r->status, sizeof r->status, "%s",
           r->converged ? (r->measured ? "converged" : "measures failed") : "no convergence");
  if (json) {
    gd_error je = gdi_error_child(err);
    int jrc = gdi_json_text(orbit_tree(r), json, "orbit", &je);
    if (jrc != GD_OK && rc == GD_OK) rc = gdi_fail(err, jrc, "%s", je.msg);
  }
  if (res) *res = *r;
  free(r);
  gd_gear_orbit_free(g);
  return rc;
}

int gd_orbit_case_json(const gd_case *c, const gd_orbit_case_opts *opts, char **json,
                       gd_error *err) {
  if (json) *json = NULL;
  if (!json) GD_FAIL(err, GD_EINVAL, "gd_orbit_case_json: NULL text pointer");
  return gd_orbit_case(c, opts, NULL, json, err);
}

/* --------------------------------------------------------------------- continue */

void gd_continue_case_opts_default(gd_continue_case_opts *o) {
  if (!o) return;
  memset(o, 0, sizeof *o);
  o->max_points = DEFAULT_POINTS;
  o->periods = 1;
}

/* the options with their defaults for zero fields */
static gd_continue_case_opts resolved_opts(const gd_continue_case_opts *opts) {
  gd_continue_case_opts o;
  gd_continue_case_opts_default(&o);
  if (opts) o = *opts;
  if (o.max_points == 0) o.max_points = DEFAULT_POINTS;
  if (o.periods == 0) o.periods = 1;
  return o;
}

/* c's key set to value (and the other speed key to auto, as a case gives one of the two),
   validated; the message names which end (what) */
static int set_param(gd_case *c, const char *key, const char *what, double value,
                     gd_error *err) {
  gd_error e = gdi_error_child(err);
  char set[256];
  int rc = GD_OK;
  if (strcmp(key, "drive.initial_speed_hz") == 0)
    rc = gd_case_set(c, "drive.initial_speed_rpm=auto", &e);
  else if (strcmp(key, "drive.initial_speed_rpm") == 0)
    rc = gd_case_set(c, "drive.initial_speed_hz=auto", &e);
  snprintf(set, sizeof set, "%s=%.17g", key, value);
  if (rc == GD_OK) rc = gd_case_set(c, set, &e);
  if (rc == GD_OK) rc = gd_case_validate(c, &e);
  if (rc != GD_OK) GD_FAIL(err, rc, "continue: %s %.17g: %s", what, value, e.msg);
  return GD_OK;
}

/* the checks of gd_continue_case_check; on success *work is the case at from (its key set
   to to first, so that both ends are checked) and *g the gear pair of *work */
static int check_continue(const gd_case *c, const char *key, double from, double to,
                          const gd_continue_case_opts *o, gd_case *work, gd_gear_orbit **g,
                          gd_error *err) {
  *g = NULL;
  if (!c || !key) GD_FAIL(err, GD_EINVAL, "gd_continue_case: NULL case or key");
  double v;
  gd_error e = gdi_error_child(err);
  if (gd_case_get_number(c, key, &v, &e) != GD_OK)
    GD_FAIL(err, GD_EINVAL, "continue: key %s: not a numeric case key (%s)", key, e.msg);
  if (!isfinite(from) || !isfinite(to))
    GD_FAIL(err, GD_EINVAL, "continue: from and to: must be finite, got %g and %g", from, to);
  if (from == to)
    GD_FAIL(err, GD_EINVAL, "continue: from and to: must differ, both are %.17g", from);
  const double span = fabs(to - from);
  if (o->step != 0.0 && !(o->step > 0.0 && o->step <= span))
    GD_FAIL(err, GD_EINVAL, "continue: step: must be > 0 and at most |to - from| = %.17g, "
            "got %.17g", span, o->step);
  if (o->max_points < 2 || o->max_points > MAX_POINTS)
    GD_FAIL(err, GD_EINVAL, "continue: max_points: must be an integer from 2 to %d, got %d",
            MAX_POINTS, o->max_points);
  int rc = check_periods(o->periods, err);
  if (rc != GD_OK) return rc;
  *work = *c;
  if ((rc = set_param(work, key, "to", to, err)) != GD_OK) return rc;
  if ((rc = set_param(work, key, "from", from, err)) != GD_OK) return rc;
  return gear_pair(work, key, g, err);
}

int gd_continue_case_check(const gd_case *c, const char *key, double from, double to,
                           const gd_continue_case_opts *opts, gd_error *err) {
  gd_continue_case_opts o = resolved_opts(opts);
  gd_case *work = malloc(sizeof *work);
  if (!work) GD_FAIL(err, GD_ENOMEM, "gd_continue_case_check: out of memory");
  gd_gear_orbit *g = NULL;
  int rc = check_continue(c, key, from, to, &o, work, &g, err);
  gd_gear_orbit_free(g);
  free(work);
  return rc;
}

/* the gear pair's ops seen through a wrapper that counts the flows (with and without the
   sensitivity) and gives the grazing function the gear pair's context */
typedef struct counted {
  gd_periodic_ops ops;
  gd_gear_orbit *g;
  long long flows, flows_sens;
} counted;

static int counted_period(void *ctx, double lambda, double *T, gd_error *err) {
  counted *w = ctx;
  return gd_gear_orbit_ops(w->g)->period(gd_gear_orbit_ctx(w->g), lambda, T, err);
}

static int counted_flow(void *ctx, double lambda, const double *xe, double t0, double t1,
                        const double *x0, double *x1, double *J, gd_error *err) {
  counted *w = ctx;
  if (J) w->flows_sens++;
  else w->flows++;
  return gd_gear_orbit_ops(w->g)->flow(gd_gear_orbit_ctx(w->g), lambda, xe, t0, t1, x0, x1, J,
                                       err);
}

static int counted_grazing(void *ctx, const gd_orbit *o, double *value, gd_error *err) {
  counted *w = ctx;
  return gd_gear_orbit_grazing(gd_gear_orbit_ctx(w->g), o, value, err);
}

enum { N_LABELS = 4 };

/* a labelled point of branch.json */
typedef struct label_point {
  double param, dynamic_factor;
} label_point;

/* a growing text (branch.csv) */
typedef struct text_buf {
  char *s;
  size_t len, cap;
} text_buf;

static bool text_add(text_buf *t, const char *s) {
  size_t n = strlen(s);
  if (t->len + n + 1 > t->cap) {
    size_t cap = t->cap ? t->cap : 4096;
    while (t->len + n + 1 > cap) cap *= 2;
    char *p = realloc(t->s, cap);
    if (!p) return false;
    t->s = p;
    t->cap = cap;
  }
  memcpy(t->s + t->len, s, n + 1);
  t->len += n;
  return true;
}

/* what on_point needs and gathers */
typedef struct branch {
  gd_gear_orbit *g;
  const gd_continue_case_opts *o;
  text_buf csv;
  int points;
  double last_param;    /* the last point's parameter */
  long long iterations; /* the corrector's Newton iterations of the points */
  int stable_points;
  label_point *labels[N_LABELS + 1]; /* by gd_branch_label, 1..N_LABELS */
  int nlabels[N_LABELS + 1], caps[N_LABELS + 1];
  gd_error err;          /* a failure of on_point (measures, the caller's point) */
  int failed;            /* its status */
} branch;

static int add_label(branch *b, int label, double param, double df) {
  if (label < 1 || label > N_LABELS) return GD_OK;
  if (b->nlabels[label] == b->caps[label]) {
    int cap = b->caps[label] ? 2 * b->caps[label] : 8;
    label_point *p = realloc(b->labels[label], (size_t)cap * sizeof *p);
    if (!p) return gdi_fail(&b->err, GD_ENOMEM, "continue: out of memory for the labelled points");
    b->labels[label] = p;
    b->caps[label] = cap;
  }
  b->labels[label][b->nlabels[label]++] = (label_point){param, df};
  return GD_OK;
}

static const char *const csv_columns =
    "param,arclength,mean_speed,stable,max_abs_multiplier,dynamic_factor,dte_rms,h_min,h_max,"
    "contact_loss_fraction,label\n";

/* each point of the branch: its measures, its label, its row of branch.csv, the caller's
   point callback */
static int on_point(void *user, const gd_orbit *o, double arclength, int label) {
  branch *b = user;
  if (stopped(b->o->stop)) return GD_EINTERRUPT;
  gd_gear_orbit_measures me;
  int rc = gd_gear_orbit_sample(b->g, o->lambda, o->x0, o->xe, b->o->periods, NULL, NULL, &me,
                                &b->err);
  if (rc == GD_OK) rc = add_label(b, label, o->lambda, me.dynamic_factor);
  if (rc != GD_OK) {
    b->failed = rc;
    return rc;
  }
  const char *name = gd_branch_label_name(label);
  char row[512];
  snprintf(row, sizeof row, "%.17g,%.17g,%.17g,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%s\n",
           o->lambda, arclength, me.mean_speed, o->stable ? 1 : 0, o->max_abs_multiplier,
           me.dynamic_factor, me.dte_rms, me.h_min, me.h_max, me.contact_loss_fraction, name);
  if (b->o->point) {
    gd_continue_case_point p = {b->points + 1, o->lambda, arclength, o, &me, label, name, row};
    rc = b->o->point(b->o->ctx, &p, &b->err);
    if (rc == GD_EINTERRUPT) return rc;
    if (rc != GD_OK) {
      b->failed = rc;
      return rc;
    }
  }
  if (!text_add(&b->csv, row)) {
    b->failed = gdi_fail(&b->err, GD_ENOMEM, "continue: out of memory for branch.csv");
    return b->failed;
  }
  b->points++;
  b->last_param = o->lambda;
  b->iterations += o->iterations;
  b->stable_points += o->stable != 0;
  return 0;
}

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static cJSON *labels_json(const branch *b, int label) {
  cJSON *a = cJSON_CreateArray();
  bool ok = a != NULL;
  for (int i = 0; ok && i < b->nlabels[label]; i++) {
    cJSON *e = append_object(a);
    ok = e && gdi_json_num(e, "param", b->labels[label][i].param);
    ok = ok && gdi_json_num(e, "dynamic_factor", b->labels[label][i].dynamic_factor);
  }
  if (!ok) {
    cJSON_Delete(a);
    return NULL;
  }
  return a;
}

/* the case as JSON (gd_case_json), or null */
static cJSON *case_tree(const gd_case *c) {
  char *text = NULL;
  gd_error e = {0};
  cJSON *j = gd_case_json(c, &text, &e) == GD_OK ? cJSON_Parse(text) : NULL;
  gd_free(text);
  return j ? j : cJSON_CreateNull();
}

/* branch.json's object */
static cJSON *branch_tree(const char *key, double from, double to, const branch *b,
                          const gd_continue_case_result *r, const gd_case *c) {
  cJSON *j = cJSON_CreateObject();
  bool ok = j && cJSON_AddStringToObject(j, "param", key);
  ok = ok && gdi_json_num(j, "from", from);
  ok = ok && gdi_json_num(j, "to", to);
  ok = ok && cJSON_AddNumberToObject(j, "periods", b->o->periods);
  ok = ok && cJSON_AddNumberToObject(j, "points", r->points);
  ok = ok && cJSON_AddNumberToObject(j, "stable_points", r->stable_points);
  static const struct {
    const char *key;
    int label;
  } arrays[] = {{"folds", GD_LABEL_FOLD},
                {"period_doublings", GD_LABEL_PERIOD_DOUBLING},
                {"neimark_sacker", GD_LABEL_NEIMARK_SACKER},
                {"grazings", GD_LABEL_GRAZING}};
  for (size_t i = 0; ok && i < sizeof arrays / sizeof arrays[0]; i++)
    ok = add_item(j, arrays[i].key, labels_json(b, arrays[i].label));
  ok = ok && cJSON_AddNumberToObject(j, "newton_iterations", (double)r->newton_iterations);
  ok = ok && cJSON_AddNumberToObject(j, "flows_with_sensitivity",
                                     (double)r->flows_with_sensitivity);
  ok = ok && cJSON_AddNumberToObject(j, "flows", (double)r->flows);
  ok = ok && gdi_json_num(j, "wall_time", r->wall_time);
  ok = ok && cJSON_AddStringToObject(j, "status", r->status);
  ok = ok && cJSON_AddStringToObject(j, "reason", r->reason);
  ok = ok && add_item(j, "case", case_tree(c));
  if (!ok) {
    cJSON_Delete(j);
    return NULL;
  }
  return j;
}

/* the branch's status and reason from how gd_orbit_continue ended (rc, its result) and what
   on_point gathered; the call's status */
static int branch_end(int rc, const gd_continue_result *cr, const branch *b, double from,
                      double to, const gd_error *err, gd_continue_case_result *r) {
  const char *status;
  snprintf(r->reason, sizeof r->reason, "%s", cr->reason);
  if (rc == GD_EINTERRUPT) {
    status = "interrupted";
    snprintf(r->reason, sizeof r->reason, "interrupted after %d points", b->points);
  } else if (b->failed) {
    status = "failed";
    snprintf(r->reason, sizeof r->reason, "%s", b->err.msg);
    rc = b->failed;
  } else if (rc != GD_OK) {
    status = "failed";
    snprintf(r->reason, sizeof r->reason, "%s", err ? err->msg : gd_strerror(rc));
  } else if (cr->status == GD_ENOCONV) {
    status = "stopped";
  } else if (b->points > 1 && (b->last_param == from || b->last_param == to)) {
    status = "complete"; /* the last point is solved at the bound it crossed */
  } else {
    status = "max_points";
  }
  snprintf(r->status, sizeof r->status, "%s", status);
  r->points = b->points;
  r->stable_points = b->stable_points;
  r->folds = b->nlabels[GD_LABEL_FOLD];
  r->period_doublings = b->nlabels[GD_LABEL_PERIOD_DOUBLING];
  r->neimark_sacker = b->nlabels[GD_LABEL_NEIMARK_SACKER];
  r->grazings = b->nlabels[GD_LABEL_GRAZING];
  r->newton_iterations = b->iterations;
  return rc;
}

/* the continuation's options: the scales (see gd_gear_orbit_scale; lambda's is the range's
   width, so that a step S in the key's unit is the arclength S / |to - from|), the grazing
   label where there is backlash */
static int continuation_opts(const gd_case *work, double from, double to,
                             const gd_continue_case_opts *o, double *w, gd_continue_opts *co,
                             gd_error *err) {
  const double span = fabs(to - from);
  int rc = gd_gear_orbit_scale(work, span, w, err);
  if (rc != GD_OK) return rc;
  memset(co, 0, sizeof *co);
  co->orbit.periods = o->periods;
  co->orbit.scale = w;
  co->from = from;
  co->to = to;
  co->step = (o->step > 0.0 ? o->step : span / 100.0) / span;
  co->max_points = o->max_points;
  gd_error e = gdi_error_child(err);
  gd_model *m = gd_model_create(work, &e);
  if (!m) GD_FAIL(err, e.code ? e.code : GD_EINVAL, "%s", e.msg);
  gd_model_matrices mat;
  gd_model_get_matrices(m, &mat);
  gd_model_free(m);
  if (mat.half_backlash > 0.0) co->grazing = counted_grazing;
  return GD_OK;
}

/* the whole branch once the arguments are checked (work: the case at from, g its pair) */
static int run_branch(const gd_case *c, const gd_case *work, gd_gear_orbit *g, const char *key,
                      double from, double to, const gd_continue_case_opts *o,
                      gd_continue_case_result *r, char **branch_json, char **branch_csv,
                      gd_error *err) {
  double w[GD_ORBIT_MAX_DIM + GD_ORBIT_MAX_EXTRA + 1];
  gd_continue_opts co;
  int rc = continuation_opts(work, from, to, o, w, &co, err);
  if (rc != GD_OK) return rc;
  counted cw = {.g = g};
  cw.ops = *gd_gear_orbit_ops(g);
  cw.ops.period = counted_period;
  cw.ops.flow = counted_flow;

  const double t0 = now_s();
  gd_orbit start;
  if (stopped(o->stop))
    GD_FAIL(err, GD_EINTERRUPT, "continue: interrupted before the first orbit");
  gd_error se = gdi_error_child(err);
  if (shoot_first(g, from, &co.orbit, &start, &se) != GD_OK)
    GD_FAIL(err, se.code ? se.code : GD_ENOCONV, "continue: no periodic orbit at the start "
            "%s = %.9g: %s", key, from, se.msg);
  if (o->start && (rc = o->start(o->ctx, err)) != GD_OK) return rc;

  branch b;
  memset(&b, 0, sizeof b);
  b.g = g;
  b.o = o;
  b.err = gdi_error_child(err);
  gd_continue_result cr;
  memset(&cr, 0, sizeof cr);
  if (!text_add(&b.csv, csv_columns)) {
    rc = gdi_fail(err, GD_ENOMEM, "continue: out of memory for branch.csv");
  } else {
    rc = gd_orbit_continue(&cw.ops, &cw, &start, &co, on_point, &b, &cr, err);
    r->wall_time = now_s() - t0;
    r->flows = cw.flows;
    r->flows_with_sensitivity = cw.flows_sens;
    rc = branch_end(rc, &cr, &b, from, to, err, r);
    if (b.failed) gdi_fail(err, b.failed, "%s", b.err.msg);
    gd_error je = gdi_error_child(err);
    int jrc = GD_OK;
    if (branch_json) jrc = gdi_json_text(branch_tree(key, from, to, &b, r, c), branch_json,
                                         "continue", &je);
    if (jrc == GD_OK && branch_csv) {
      *branch_csv = b.csv.s;
      b.csv.s = NULL;
    }
    if (jrc != GD_OK) {
      gd_free(branch_json ? *branch_json : NULL);
      if (branch_json) *branch_json = NULL;
      if (rc == GD_OK || rc == GD_EINTERRUPT) rc = gdi_fail(err, jrc, "%s", je.msg);
    }
  }
  free(b.csv.s);
  for (int i = 0; i <= N_LABELS; i++) free(b.labels[i]);
  return rc;
}

int gd_continue_case(const gd_case *c, const char *key, double from, double to,
                     const gd_continue_case_opts *opts, gd_continue_case_result *res,
                     char **branch_json, char **branch_csv, gd_error *err) {
  if (branch_json) *branch_json = NULL;
  if (branch_csv) *branch_csv = NULL;
  gd_continue_case_opts o = resolved_opts(opts);
  gd_case *work = malloc(sizeof *work);
  gd_continue_case_result *r = calloc(1, sizeof *r);
  if (!work || !r) {
    free(work);
    free(r);
    GD_FAIL(err, GD_ENOMEM, "gd_continue_case: out of memory");
  }
  gd_gear_orbit *g = NULL;
  int rc = check_continue(c, key, from, to, &o, work, &g, err);
  if (rc == GD_OK) rc = run_branch(c, work, g, key, from, to, &o, r, branch_json, branch_csv, err);
  if (res) *res = *r;
  gd_gear_orbit_free(g);
  free(work);
  free(r);
  return rc;
}
