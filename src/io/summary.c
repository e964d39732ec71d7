/* SPDX-License-Identifier: GPL-3.0-or-later */
/* summary.c: summary.json, written and read through one table of (JSON path, field) */
#define _XOPEN_SOURCE 700

#include "summary.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fsutil.h"

/* ---- the table ---- */

typedef enum field_type {
  F_STR,   /* char[size] */
  F_DBL,   /* double; null when not finite */
  F_U64,   /* unsigned long long, written as a number */
  F_BOOL,  /* bool */
  F_CASE,  /* the case object (written from the gd_case; not read) */
  F_FATIGUE /* gd_fatigue: the object of gdi_fatigue_json (null when not present) */
} field_type;

enum {
  F_STOPPED = 1,  /* written only for a run that did not complete (message not empty) */
  F_LATER = 2     /* absent in the summaries of earlier versions: read with a default */
};

typedef struct field {
  const char *path;  /* JSON pointer */
  field_type type;
  int flags;
  size_t off, size;  /* offset in gd_summary; bytes (strings) */
} field;

#define S_(member) offsetof(gd_summary, member)
#define STR(path, m, fl) {path, F_STR, fl, S_(m), sizeof(((gd_summary *)0)->m)}
#define DBL(path, m, fl) {path, F_DBL, fl, S_(m), sizeof(double)}
#define U64(path, m, fl) {path, F_U64, fl, S_(m), sizeof(unsigned long long)}
#define BOOL(path, m, fl) {path, F_BOOL, fl, S_(m), sizeof(bool)}
#define SLIDING(prefix, m)                                   \
  U64(prefix "/sliding_mode/switches", m.switches, F_LATER), \
  DBL(prefix "/sliding_mode/time_s", m.time_s, F_LATER),     \
  BOOL(prefix "/sliding_mode/active", m.active, F_LATER)
#define FILIPPOV(prefix, m)                                   \
  U64(prefix "/filippov/entries", m.entries, F_LATER),        \
  U64(prefix "/filippov/exits", m.exits, F_LATER),            \
  DBL(prefix "/filippov/time_s", m.time_s, F_LATER),          \
  DBL(prefix "/filippov/torque_min", m.torque_min, F_LATER),  \
  DBL(prefix "/filippov/torque_max", m.torque_max, F_LATER)
#define DOF(i, name)                                                                     \
  DBL("/steady_state/dofs/" name "/disp_min", steady_state.dofs[i].disp_min, 0),         \
  DBL("/steady_state/dofs/" name "/disp_max", steady_state.dofs[i].disp_max, 0),         \
  DBL("/steady_state/dofs/" name "/vel_min", steady_state.dofs[i].vel_min, 0),           \
  DBL("/steady_state/dofs/" name "/vel_max", steady_state.dofs[i].vel_max, 0)

/* every key of summary.json in the order written (objects open where their first key is) */
static const field fields[] = {
    STR("/geardyn_version", geardyn_version, 0),
    STR("/status", status, 0),
    STR("/message", message, F_STOPPED),
    DBL("/t_stop", t_stop, F_STOPPED),
    {"/case", F_CASE, 0, 0, 0},
    U64("/run/steps", run.steps, 0),
    U64("/run/halved_or_located_events", run.halved_or_located_events, 0),
    DBL("/run/simulated_s", run.simulated_s, 0),
    DBL("/run/wall_s", run.wall_s, 0),
    SLIDING("/run", run.sliding_mode),
    FILIPPOV("/run", run.filippov),
    DBL("/steady_state/from_s", steady_state.from_s, 0),
    DBL("/steady_state/to_s", steady_state.to_s, 0),
    STR("/steady_state/statistics_from", steady_state.statistics_from, F_LATER),
    DOF(0, "y1"), DOF(1, "z1"), DOF(2, "x1"), DOF(3, "thy1"), DOF(4, "thz1"), DOF(5, "thx1"),
    DOF(6, "y2"), DOF(7, "z2"), DOF(8, "x2"), DOF(9, "thy2"), DOF(10, "thz2"), DOF(11, "thx2"),
    DBL("/steady_state/mesh/h_min", steady_state.mesh.h_min, 0),
    DBL("/steady_state/mesh/h_max", steady_state.mesh.h_max, 0),
    DBL("/steady_state/mesh/contact_loss_fraction", steady_state.mesh.contact_loss_fraction, 0),
    U64("/steady_state/mesh/single_sided_impacts", steady_state.mesh.single_sided_impacts, 0),
    U64("/steady_state/mesh/double_sided_impacts", steady_state.mesh.double_sided_impacts, 0),
    DBL("/steady_state/mesh/dte_rms", steady_state.mesh.dte_rms, 0),
    DBL("/steady_state/mesh/dynamic_factor", steady_state.mesh.dynamic_factor, 0),
    DBL("/steady_state/driven_speed/min", steady_state.driven_speed.min, 0),
    DBL("/steady_state/driven_speed/max", steady_state.driven_speed.max, 0),
    DBL("/steady_state/load_torque/min", steady_state.load_torque.min, 0),
    DBL("/steady_state/load_torque/max", steady_state.load_torque.max, 0),
    DBL("/steady_state/load_torque/mean", steady_state.load_torque.mean, 0),
    DBL("/steady_state/load_torque/duty", steady_state.load_torque.duty, 0),
    U64("/steady_state/load_torque/switches", steady_state.load_torque.switches, 0),
    SLIDING("/steady_state/load_torque", steady_state.load_torque.sliding_mode),
    {"/steady_state/fatigue", F_FATIGUE, F_LATER, S_(steady_state.fatigue), sizeof(gd_fatigue)},
    U64("/poincare/points", poincare.points, 0),
    DBL("/poincare/period_s", poincare.period_s, 0),
    STR("/poincare/strobe", poincare.strobe, F_LATER),
};
enum { NFIELDS = sizeof fields / sizeof fields[0] };

static const char *const dof_names[GD_NDOF] = {"y1", "z1", "x1", "thy1", "thz1", "thx1",
                                               "y2", "z2", "x2", "thy2", "thz2", "thx2"};

const char *gd_summary_dof_name(int i) {
  return i >= 0 && i < GD_NDOF ? dof_names[i] : NULL;
}

static void *at(gd_summary *s, const field *f) { return (char *)s + f->off; }
static const void *cat(const gd_summary *s, const field *f) { return (const char *)s + f->off; }

/* the last token of a path (after its last '/') */
static const char *leaf(const char *path) { return strrchr(path, '/') + 1; }

/* the object holding path's leaf under root: each token but the last names an object,
   created (at the end of its parent) when create and missing; NULL if absent */
static cJSON *parent(cJSON *root, const char *path, bool create) {
  cJSON *node = root;
  char tok[64];
  const char *p = path + 1;
  for (const char *slash = strchr(p, '/'); slash && node; p = slash + 1, slash = strchr(p, '/')) {
    size_t len = (size_t)(slash - p);
    if (len >= sizeof tok) return NULL;
    memcpy(tok, p, len);
    tok[len] = '\0';
    cJSON *next = cJSON_GetObjectItemCaseSensitive(node, tok);
    if (!next && create) next = cJSON_AddObjectToObject(node, tok);
    node = cJSON_IsObject(next) ? next : NULL;
  }
  return node;
}

/* ---- writer ---- */

/* the case as JSON, through gd_case_write_json; NULL if it cannot be produced */
static cJSON *case_json(const gd_case *c, gd_error *err) {
  char *buf = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  if (!f) return NULL;
  int rc = gd_case_write_json(c, f, err);
  fclose(f);
  cJSON *j = rc == GD_OK && buf ? cJSON_Parse(buf) : NULL;
  free(buf);
  /* the file it came from is not a case value (and differs between run and resume) */
  if (j) cJSON_DeleteItemFromObjectCaseSensitive(j, "source");
  return j;
}

/* a number, printed with the fewest digits that read back to the same double (cJSON's own
   printer can lose the last bit); null when undefined (no samples in the window) */
static cJSON *add_num(cJSON *o, const char *key, double v) {
  if (!isfinite(v)) return cJSON_AddNullToObject(o, key);
  char buf[40];
  gdi_fmt_exact(buf, sizeof buf, v);
  return cJSON_AddRawToObject(o, key, buf);
}

/* ---- the fatigue load spectra ---- */

/* a number as add_num writes it, for arrays */
static cJSON *num(double v) {
  if (!isfinite(v)) return cJSON_CreateNull();
  char buf[40];
  gdi_fmt_exact(buf, sizeof buf, v);
  return cJSON_CreateRaw(buf);
}

/* n + 1 edges first + k w, k = 0..n */
static cJSON *edges(double first, double w, size_t n) {
  cJSON *a = cJSON_CreateArray();
  for (size_t k = 0; a && k <= n; k++) cJSON_AddItemToArray(a, num(first + (double)k * w));
  return a;
}

static cJSON *ldd_json(const gd_ldd *d) {
  double first, w;
  size_t n = gd_ldd_bins(d, &first, &w);
  long long s0 = d->axis.kmin - d->axis.k0;
  cJSON *o = cJSON_CreateObject(), *ts = cJSON_CreateArray(), *rs = cJSON_CreateArray();
  if (!o || !ts || !rs) {
    cJSON_Delete(o);
    cJSON_Delete(ts);
    cJSON_Delete(rs);
    return NULL;
  }
  add_num(o, "bin_width", w);
  cJSON_AddItemToObject(o, "edges", n ? edges(first, w, n) : cJSON_CreateArray());
  for (size_t i = 0; i < n; i++) {
    cJSON_AddItemToArray(ts, num(d->time_s[s0 + (long long)i]));
    cJSON_AddItemToArray(rs, num(d->revolutions[s0 + (long long)i]));
  }
  cJSON_AddItemToObject(o, "time_s", ts);
  cJSON_AddItemToObject(o, "revolutions", rs);
  add_num(o, "total_time_s", d->total_time_s);
  add_num(o, "total_revolutions", d->total_revolutions);
  return o;
}

static cJSON *rainflow_json(const gd_rainflow *r) {
  double wr, first, wm;
  size_t nr = gd_rainflow_range_bins(r, &wr), nm = gd_rainflow_mean_bins(r, &first, &wm);
  cJSON *o = cJSON_CreateObject();
  if (!o) return NULL;
  cJSON_AddStringToObject(o, "signal", "mesh_force");
  cJSON_AddStringToObject(o, "method", "ASTM E1049-85 5.4.4, residue as half cycles");
  add_num(o, "range_bin_width", wr);
  cJSON_AddItemToObject(o, "range_edges", nr ? edges(0.0, wr, nr) : cJSON_CreateArray());
  add_num(o, "mean_bin_width", wm);
  cJSON_AddItemToObject(o, "mean_edges", nm ? edges(first, wm, nm) : cJSON_CreateArray());
  cJSON *rows = cJSON_AddArrayToObject(o, "cycles");
  for (size_t i = 0; rows && i < nr; i++) {
    cJSON *row = cJSON_CreateArray();
    for (size_t j = 0; row && j < nm; j++)
      cJSON_AddItemToArray(row, num(gd_rainflow_cycles(r, i, j)));
    cJSON_AddItemToArray(rows, row);
  }
  add_num(o, "total_cycles", 0.5 * (double)r->half_cycles);
  add_num(o, "residue_capped", (double)r->capped);
  return o;
}

cJSON *gdi_fatigue_json(const gd_fatigue *f) {
  if (!f->present) return cJSON_CreateNull();
  cJSON *o = cJSON_CreateObject();
  if (!o) return NULL;
  add_num(o, "sn_exponent", f->sn_exponent);
  add_num(o, "reference_cycles", f->reference_cycles);
  cJSON_AddStringToObject(o, "reference", "gear-1 revolutions in the window");
  add_num(o, "damage_equivalent_load", f->del);
  cJSON *ld = cJSON_AddObjectToObject(o, "load_duration");
  if (ld) {
    cJSON_AddItemToObject(ld, "T1", ldd_json(&f->torque));
    cJSON_AddItemToObject(ld, "mesh_force", ldd_json(&f->force));
  }
  cJSON_AddItemToObject(o, "rainflow", rainflow_json(&f->rainflow));
  return o;
}

/* add field f of s (of case c) to root; false when out of memory */
static bool add_field(cJSON *root, const field *f, const gd_case *c, const gd_summary *s) {
  cJSON *o = parent(root, f->path, true);
  if (!o) return false;
  const char *key = leaf(f->path);
  const void *v = cat(s, f);
  switch (f->type) {
    case F_STR: return cJSON_AddStringToObject(o, key, (const char *)v) != NULL;
    case F_DBL: return add_num(o, key, *(const double *)v) != NULL;
    case F_U64: return add_num(o, key, (double)*(const unsigned long long *)v) != NULL;
    case F_BOOL: return cJSON_AddBoolToObject(o, key, *(const bool *)v) != NULL;
    case F_FATIGUE: {
      cJSON *fj = gdi_fatigue_json((const gd_fatigue *)v);
      return fj && cJSON_AddItemToObject(o, key, fj);
    }
    case F_CASE: {
      gd_error jerr = {0};
      cJSON *cj = case_json(c, &jerr);
      if (cj) {
        cJSON_AddItemToObject(o, key, cj);
        return true;
      }
      return cJSON_AddNullToObject(o, key) != NULL;
    }
  }
  return false;
}

/* the text of summary.json, what for the messages */
static int summary_text(const char *what, const gd_case *c, const gd_summary *s, char **text,
                        size_t *len, gd_error *err) {
  *text = NULL;
  cJSON *root = cJSON_CreateObject();
  bool ok = root != NULL;
  for (size_t i = 0; ok && i < NFIELDS; i++) {
    if ((fields[i].flags & F_STOPPED) && !s->message[0]) continue;
    ok = add_field(root, &fields[i], c, s);
  }
  char *t = ok ? cJSON_Print(root) : NULL;
  cJSON_Delete(root);
  if (!t) GD_FAIL(err, GD_ENOMEM, "%s: out of memory", what);
  size_t n = strlen(t);
  /* the text, a final newline and the terminator */
  char *out = realloc(t, n + 2);
  if (!out) {
    free(t);
    GD_FAIL(err, GD_ENOMEM, "%s: out of memory", what);
  }
  out[n] = '\n';
  out[n + 1] = '\0';
  *text = out;
  if (len) *len = n + 1;
  return GD_OK;
}

int gdi_summary_text(const gd_case *c, const gd_summary *s, char **text, size_t *len,
                     gd_error *err) {
  return summary_text("summary.json", c, s, text, len, err);
}

int gdi_summary_write(const char *path, const gd_case *c, const gd_summary *s, gd_error *err) {
  char *text;
  size_t len;
  int rc = summary_text(path, c, s, &text, &len, err);
  if (rc) return rc;
  rc = gdi_fs_write_atomic(path, text, len, err);
  free(text);
  return rc;
}

/* ---- reader ---- */

/* no fatigue spectra: all zero (present false) */
static void fatigue_absent(gd_fatigue *f) { memset(f, 0, sizeof *f); }

/* the number at key of o into *v; false if it is not one */
static bool get_num(const cJSON *o, const char *key, double *v) {
  const cJSON *n = cJSON_GetObjectItemCaseSensitive(o, key);
  if (!cJSON_IsNumber(n)) return false;
  *v = n->valuedouble;
  return true;
}

/* the bins' axis from their width (a power of two) and first edge; false if they are not
   a grid of at most n bins */
static bool axis_of(gd_bin_axis *a, double w, double first, size_t bins, size_t n) {
  int e;
  if (!(w > 0) || frexp(w, &e) != 0.5 || bins > n) return false;
  a->scale = e - 1;
  a->inv = ldexp(1.0, 1 - e);
  a->width = w;
  double k = first / w;
  if (!(fabs(k) < 1e18) || k != floor(k)) return false;
  a->k0 = a->kmin = (long long)k;
  a->kmax = a->kmin + (long long)bins - 1;
  a->qlo = (double)a->kmin;
  a->qhi = (double)a->kmax + 1.0;
  return true;
}

/* the array arr of n numbers into x */
static bool array_of(const cJSON *arr, size_t n, double *x) {
  if (!cJSON_IsArray(arr) || (size_t)cJSON_GetArraySize(arr) != n) return false;
  size_t i = 0;
  for (const cJSON *it = arr->child; it; it = it->next, i++) {
    if (!cJSON_IsNumber(it)) return false;
    x[i] = it->valuedouble;
  }
  return true;
}

/* the array at key of o, of n numbers, into x */
static bool get_array(const cJSON *o, const char *key, size_t n, double *x) {
  return array_of(cJSON_GetObjectItemCaseSensitive(o, key), n, x);
}

static bool ldd_read(const cJSON *o, gd_ldd *d) {
  double w, first;
  const cJSON *ed = cJSON_GetObjectItemCaseSensitive(o, "edges");
  int ne = cJSON_IsArray(ed) ? cJSON_GetArraySize(ed) : 0;
  if (!get_num(o, "bin_width", &w) || ne < 2 || !cJSON_IsNumber(ed->child)) return false;
  first = ed->child->valuedouble;
  size_t n = (size_t)ne - 1;
  if (!axis_of(&d->axis, w, first, n, GD_LDD_BINS) || !get_array(o, "time_s", n, d->time_s) ||
      !get_array(o, "revolutions", n, d->revolutions))
    return false;
  return get_num(o, "total_time_s", &d->total_time_s) &&
         get_num(o, "total_revolutions", &d->total_revolutions);
}

static bool rainflow_read(const cJSON *o, gd_rainflow *r) {
  double wr, wm, total, capped;
  const cJSON *re = cJSON_GetObjectItemCaseSensitive(o, "range_edges");
  const cJSON *me = cJSON_GetObjectItemCaseSensitive(o, "mean_edges");
  const cJSON *rows = cJSON_GetObjectItemCaseSensitive(o, "cycles");
  if (!get_num(o, "range_bin_width", &wr) || !get_num(o, "mean_bin_width", &wm) ||
      !get_num(o, "total_cycles", &total) || !get_num(o, "residue_capped", &capped) ||
      !cJSON_IsArray(re) || !cJSON_IsArray(me) || !cJSON_IsArray(rows))
    return false;
  int nre = cJSON_GetArraySize(re), nme = cJSON_GetArraySize(me);
  if (nre < 2 || nme < 2 || cJSON_GetArraySize(rows) != nre - 1 || !cJSON_IsNumber(me->child))
    return false;
  size_t nr = (size_t)nre - 1, nm = (size_t)nme - 1;
  if (!axis_of(&r->range, wr, 0.0, nr, GD_RAINFLOW_RANGE_BINS) ||
      !axis_of(&r->mean, wm, me->child->valuedouble, nm, GD_RAINFLOW_MEAN_BINS))
    return false;
  size_t i = 0;
  for (const cJSON *row = rows->child; row; row = row->next, i++) {
    double c[GD_RAINFLOW_MEAN_BINS];
    if (!array_of(row, nm, c)) return false;
    for (size_t j = 0; j < nm; j++) {
      if (!(c[j] >= 0) || 2.0 * c[j] != floor(2.0 * c[j])) return false;
      r->half[i][j] = (unsigned long long)(2.0 * c[j]);
    }
  }
  r->half_cycles = (unsigned long long)(2.0 * total);
  r->capped = (unsigned long long)capped;
  r->finished = true;
  return true;
}

/* "steady_state/fatigue" (an object, or null) into f */
static int fatigue_read(const cJSON *n, gd_fatigue *f, const char *file, const char *path,
                        gd_error *err) {
  fatigue_absent(f);
  if (cJSON_IsNull(n)) return GD_OK;
  const cJSON *ld = cJSON_GetObjectItemCaseSensitive(n, "load_duration");
  bool ok = cJSON_IsObject(n) && get_num(n, "sn_exponent", &f->sn_exponent) &&
            get_num(n, "reference_cycles", &f->reference_cycles) &&
            get_num(n, "damage_equivalent_load", &f->del) && cJSON_IsObject(ld) &&
            ldd_read(cJSON_GetObjectItemCaseSensitive(ld, "T1"), &f->torque) &&
            ldd_read(cJSON_GetObjectItemCaseSensitive(ld, "mesh_force"), &f->force) &&
            rainflow_read(cJSON_GetObjectItemCaseSensitive(n, "rainflow"), &f->rainflow);
  if (!ok) {
    fatigue_absent(f);
    GD_FAIL(err, GD_EFORMAT, "%s: %s must be null or the object of doc/analysis.md, \"Fatigue "
            "load spectra\"", file, path);
  }
  f->rainflow.sn_exponent = f->sn_exponent;
  f->present = true;
  return GD_OK;
}

/* the default of an absent key read with one (F_STOPPED, F_LATER) */
static void set_default(gd_summary *s, const field *f) {
  void *v = at(s, f);
  switch (f->type) {
    case F_STR: ((char *)v)[0] = '\0'; break;
    case F_DBL: *(double *)v = GD_NAN; break;
    case F_U64: *(unsigned long long *)v = 0; break;
    case F_BOOL: *(bool *)v = false; break;
    case F_FATIGUE: fatigue_absent(v); break;
    case F_CASE: break;
  }
}

/* read field f from node n (present) into s */
static int get_field(gd_summary *s, const field *f, const cJSON *n, const char *file,
                     gd_error *err) {
  void *v = at(s, f);
  switch (f->type) {
    case F_STR:
      if (!cJSON_IsString(n) || strlen(n->valuestring) >= f->size)
        GD_FAIL(err, GD_EFORMAT, "%s: %s must be a string of fewer than %zu bytes", file,
                f->path, f->size);
      memcpy(v, n->valuestring, strlen(n->valuestring) + 1);
      return GD_OK;
    case F_DBL:
      if (cJSON_IsNull(n)) {
        *(double *)v = GD_NAN;
        return GD_OK;
      }
      if (!cJSON_IsNumber(n)) GD_FAIL(err, GD_EFORMAT, "%s: %s must be a number or null", file, f->path);
      *(double *)v = n->valuedouble;
      return GD_OK;
    case F_U64: {
      double x = cJSON_IsNumber(n) ? n->valuedouble : -1.0;
      if (!(x >= 0 && x < 18446744073709551616.0 && x == floor(x)))
        GD_FAIL(err, GD_EFORMAT, "%s: %s must be a count (a whole number >= 0)", file, f->path);
      *(unsigned long long *)v = (unsigned long long)x;
      return GD_OK;
    }
    case F_BOOL:
      if (!cJSON_IsBool(n)) GD_FAIL(err, GD_EFORMAT, "%s: %s must be true or false", file, f->path);
      *(bool *)v = cJSON_IsTrue(n);
      return GD_OK;
    case F_FATIGUE: return fatigue_read(n, (gd_fatigue *)v, file, f->path, err);
    case F_CASE: return GD_OK;
  }
  return GD_OK;
}

static int read_fields(const cJSON *root, gd_summary *out, const char *file, gd_error *err) {
  for (size_t i = 0; i < NFIELDS; i++) {
    const field *f = &fields[i];
    if (f->type == F_CASE) continue;
    const cJSON *o = parent((cJSON *)root, f->path, false);
    const cJSON *n = o ? cJSON_GetObjectItemCaseSensitive(o, leaf(f->path)) : NULL;
    if (!n) {
      if (f->flags & (F_STOPPED | F_LATER)) {
        set_default(out, f);
        continue;
      }
      GD_FAIL(err, GD_EFORMAT,
              "%s: no %s (a summary of another geardyn version, or edited by hand: run geardyn "
              "simulate again)", file, f->path);
    }
    int rc = get_field(out, f, n, file, err);
    if (rc) return rc;
  }
  static const char *const statuses[] = {"complete", "diverged", "interrupted"};
  for (size_t k = 0; k < 3; k++)
    if (strcmp(out->status, statuses[k]) == 0) return GD_OK;
  GD_FAIL(err, GD_EFORMAT, "%s: /status is \"%s\"; expected complete, diverged or interrupted",
          file, out->status);
}

int gd_summary_read(const char *outdir, gd_summary *out, gd_error *err) {
  if (!outdir || !out) GD_FAIL(err, GD_EINVAL, "gd_summary_read: NULL argument");
  memset(out, 0, sizeof *out);
  char path[GD_PATH_MAX + 16];
  int rc = gdi_path_join(path, sizeof path, outdir, "summary.json", err);
  if (rc) return rc;
  char *text = NULL;
  size_t len = 0;
  if ((rc = gdi_fs_read_all(path, &text, &len, err))) return rc;
  if (len == 0) {
    free(text);
    GD_FAIL(err, GD_EFORMAT, "%s: empty file", path);
  }
  cJSON *root = cJSON_ParseWithLength(text, len);
  if (!root) {
    /* the line of the first error, for a file edited by hand */
    const char *bad = cJSON_GetErrorPtr();
    size_t line = 1;
    for (const char *p = text; bad && p < bad && *p; p++) line += *p == '\n';
    free(text);
    GD_FAIL(err, GD_EFORMAT, "%s:%zu: not valid JSON", path, line);
  }
  if (!cJSON_IsObject(root)) {
    cJSON_Delete(root);
    free(text);
    GD_FAIL(err, GD_EFORMAT, "%s: not a JSON object", path);
  }
  free(text);
  rc = read_fields(root, out, path, err);
  cJSON_Delete(root);
  if (rc) memset(out, 0, sizeof *out);
  return rc;
}

int gd_summary_number(const gd_summary *s, const char *pointer, double *value) {
  if (!s || !pointer || !value) return GD_EINVAL;
  for (size_t i = 0; i < NFIELDS; i++) {
    const field *f = &fields[i];
    if (strcmp(f->path, pointer) != 0) continue;
    const void *v = cat(s, f);
    switch (f->type) {
      case F_DBL: *value = *(const double *)v; return GD_OK;
      case F_U64: *value = (double)*(const unsigned long long *)v; return GD_OK;
      case F_BOOL: *value = *(const bool *)v ? 1.0 : 0.0; return GD_OK;
      case F_STR:
      case F_FATIGUE:
      case F_CASE: return GD_EINVAL;
    }
  }
  return GD_EINVAL;
}
