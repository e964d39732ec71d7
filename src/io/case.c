/* SPDX-License-Identifier: GPL-3.0-or-later */
/* case.c: the case schema (one table of keys), defaults, YAML loader, --set, validation, writers */
#define _POSIX_C_SOURCE 200809L

#include <cjson/cJSON.h>
#include <errno.h>
#include <libfyaml.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "gd_internal.h"

/* ---------------------------------------------------------------------------------------- */
/* the schema: every key of the case file, its type, place in gd_case, bounds and unit      */

typedef enum ktype {
  K_DOUBLE, /* finite double */
  K_AUTO,   /* finite double or `auto` (GD_AUTO) */
  K_INT,    /* int */
  K_ULONG,  /* unsigned long */
  K_BOOL,   /* bool */
  K_ENUM,   /* C enum stored as int, spelled by one of words[] */
  K_PATH    /* char[GD_PATH_MAX], relative paths resolved against the case file's directory */
} ktype;

enum { B_LO_OPEN = 1, B_HI_OPEN = 2 };

typedef struct keydef {
  const char *name;          /* "section.key" */
  ktype type;
  size_t off;                /* offset in gd_case */
  double lo, hi;             /* bounds (HUGE_VAL = unbounded) */
  int open;                  /* B_LO_OPEN | B_HI_OPEN */
  const char *unit;          /* unit text for messages, "" if dimensionless */
  const char *const *words;  /* K_ENUM: allowed words, NULL-terminated, index = enum value */
} keydef;

static const char *const w_hand[] = {"right", "left", NULL};
static const char *const w_model[] = {"potential_energy", "constant", "table", NULL};
static const char *const w_root[] = {"ma2014", "simple", NULL};
static const char *const w_proj[] = {"base_helix", "paper", NULL};
static const char *const w_trans[] = {"halve", "locate", NULL};
static const char *const w_init[] = {"rest", "static", NULL};
static const char *const w_format[] = {"hdf5", "csv", NULL};

#define OFF(member) offsetof(gd_case, member)
#define INF HUGE_VAL
#define D(n, m, lo, hi, o, u) {n, K_DOUBLE, OFF(m), lo, hi, o, u, NULL}
#define A(n, m, lo, hi, o, u) {n, K_AUTO, OFF(m), lo, hi, o, u, NULL}
#define I(n, m, lo, hi) {n, K_INT, OFF(m), lo, hi, 0, "", NULL}
#define B(n, m) {n, K_BOOL, OFF(m), 0, 1, 0, "", NULL}
#define E(n, m, w) {n, K_ENUM, OFF(m), 0, 0, 0, "", w}
#define P(n, m) {n, K_PATH, OFF(m), 0, 0, 0, "", NULL}

/* the same keys for both gears and both supports */
#define GEAR_KEYS(g)                                                                  \
  I(#g ".teeth", g.teeth, 5, 1000),                                                   \
  D(#g ".profile_shift", g.profile_shift, -1.5, 2.0, 0, ""),                          \
  D(#g ".addendum_coef", g.addendum_coef, 0, 2.0, B_LO_OPEN, ""),                     \
  D(#g ".dedendum_coef", g.dedendum_coef, 0, 2.5, B_LO_OPEN, ""),                     \
  D(#g ".tip_radius_coef", g.tip_radius_coef, 0, 1.0, 0, ""),                         \
  D(#g ".bore_radius", g.bore_radius, 0, 10, 0, "m"),                                 \
  A(#g ".tip_diameter", g.tip_diameter, 0, 20, B_LO_OPEN, "m"),                       \
  A(#g ".mass", g.mass, 0, 1e6, B_LO_OPEN, "kg"),                                     \
  A(#g ".polar_inertia", g.polar_inertia, 0, 1e6, B_LO_OPEN, "kg m^2"),               \
  A(#g ".diametral_inertia", g.diametral_inertia, 0, 1e6, B_LO_OPEN, "kg m^2")

#define SUPPORT_KEYS(s)                                                               \
  D(#s ".k_y", s.k_y, 0, 1e13, B_LO_OPEN, "N/m"),                                     \
  D(#s ".k_z", s.k_z, 0, 1e13, B_LO_OPEN, "N/m"),                                     \
  D(#s ".k_x", s.k_x, 0, 1e13, B_LO_OPEN, "N/m"),                                     \
  D(#s ".c_y", s.c_y, 0, 1e9, 0, "N s/m"),                                            \
  D(#s ".c_z", s.c_z, 0, 1e9, 0, "N s/m"),                                            \
  D(#s ".c_x", s.c_x, 0, 1e9, 0, "N s/m"),                                            \
  D(#s ".k_tilt", s.k_tilt, 0, 1e13, B_LO_OPEN, "N m/rad"),                           \
  D(#s ".c_tilt", s.c_tilt, 0, 1e9, 0, "N m s/rad")

static const keydef keys[] = {
    D("pair.normal_module", pair.normal_module, 0, 0.1, B_LO_OPEN, "m"),
    D("pair.normal_pressure_angle_deg", pair.normal_pressure_angle_deg, 10, 35, 0, "deg"),
    D("pair.helix_angle_deg", pair.helix_angle_deg, 0, 45, 0, "deg"),
    D("pair.face_width", pair.face_width, 0, 2, B_LO_OPEN, "m"),
    A("pair.center_distance", pair.center_distance, 0, 100, B_LO_OPEN, "m"),
    D("pair.backlash", pair.backlash, 0, 1e-3, B_HI_OPEN, "m"),
    E("pair.helix_hand", pair.helix_hand, w_hand),
    GEAR_KEYS(gear1),
    GEAR_KEYS(gear2),
    D("material.youngs_modulus", material.youngs_modulus, 1e8, 2e12, 0, "Pa"),
    D("material.poisson_ratio", material.poisson_ratio, 0, 0.5, B_LO_OPEN | B_HI_OPEN, ""),
    D("material.density", material.density, 0, 3e4, B_LO_OPEN, "kg/m^3"),
    SUPPORT_KEYS(support1),
    SUPPORT_KEYS(support2),
    D("environment.gravity", environment.gravity, 0, 100, 0, "m/s^2"),
    E("mesh.model", mesh.model, w_model),
    E("mesh.root_model", mesh.root_model, w_root),
    I("mesh.slices", mesh.slices, 1, 10000),
    I("mesh.positions", mesh.positions, 8, 1048576),
    I("mesh.quadrature_points", mesh.quadrature_points, 2, 200),
    B("mesh.fillet_foundation", mesh.fillet_foundation),
    A("mesh.stiffness", mesh.stiffness, 0, 1e13, B_LO_OPEN, "N/m"),
    P("mesh.table", mesh.table),
    D("mesh.stiffness_scale", mesh.stiffness_scale, 0, 1e3, B_LO_OPEN, ""),
    D("mesh.damping_ratio", mesh.damping_ratio, 0, 2, 0, ""),
    D("mesh.ste_mean", mesh.ste_mean, -1e-3, 1e-3, 0, "m"),
    D("mesh.ste_amplitude", mesh.ste_amplitude, 0, 1e-3, 0, "m"),
    I("mesh.ste_order", mesh.ste_order, 0, 1000),
    D("mesh.position_angle_deg", mesh.position_angle_deg, -360, 360, 0, "deg"),
    E("mesh.projection", mesh.projection, w_proj),
    D("drive.mean_torque", drive.mean_torque, 0, 1e7, 0, "N m"),
    D("drive.floating_torque", drive.floating_torque, 0, 1e7, 0, "N m"),
    D("drive.frequency", drive.frequency, 0, 1e6, 0, "rad/s"),
    D("drive.initial_speed_hz", drive.initial_speed_hz, 0, 1e4, B_LO_OPEN, "Hz"),
    A("load.initial_torque", load.initial_torque, 0, 1e7, 0, "N m"),
    D("load.speed_limit_ratio", load.speed_limit_ratio, 1, 10, 0, ""),
    D("load.torque_step_ratio", load.torque_step_ratio, 0, 10, 0, ""),
    D("load.hysteresis_ratio", load.hysteresis_ratio, 0, 9, 0, ""),
    D("solver.dt", solver.dt, 0, 1, B_LO_OPEN, "s"),
    D("solver.duration", solver.duration, 0, 1e6, B_LO_OPEN, "s"),
    E("solver.transitions", solver.transitions, w_trans),
    I("solver.max_halvings", solver.max_halvings, 0, 30),
    D("solver.newton_tol", solver.newton_tol, 0, 1e-2, B_LO_OPEN, ""),
    E("solver.initial_state", solver.initial_state, w_init),
    I("output.every", output.every, 1, 1e9),
    A("output.steady_state_from", output.steady_state_from, 0, 1e6, 0, "s"),
    E("output.format", output.format, w_format),
    A("analysis.lyapunov_duration", analysis.lyapunov_duration, 0, 1e6, B_LO_OPEN, "s"),
    D("analysis.lyapunov_separation", analysis.lyapunov_separation, 0, 1e-3, B_LO_OPEN, "m"),
    A("analysis.lyapunov_interval", analysis.lyapunov_interval, 0, 1e6, B_LO_OPEN, "s"),
    {"analysis.seed", K_ULONG, OFF(analysis.seed), 0, 0, 0, "", NULL},
};

#define NKEYS (sizeof keys / sizeof keys[0])
_Static_assert(sizeof keys / sizeof keys[0] <= GD_CASE_KEYS_MAX, "gd_case.line[] too small");

/* the sections in file order */
static const char *const sections[] = {"pair",     "gear1",       "gear2", "material", "support1",
                                       "support2", "environment", "mesh",  "drive",    "load",
                                       "solver",   "output",      "analysis"};
#define NSECTIONS (sizeof sections / sizeof sections[0])

/* enough room for any message fragment */
enum { TXT = 160 };

/* ---------------------------------------------------------------------------------------- */
/* small helpers                                                                            */

static void *field(gd_case *c, const keydef *k) { return (char *)c + k->off; }
static const void *cfield(const gd_case *c, const keydef *k) { return (const char *)c + k->off; }

static int key_index_n(const char *name, size_t len) {
  for (size_t i = 0; i < NKEYS; i++)
    if (strlen(keys[i].name) == len && strncmp(keys[i].name, name, len) == 0) return (int)i;
  return -1;
}

static int section_index_n(const char *name, size_t len) {
  for (size_t i = 0; i < NSECTIONS; i++)
    if (strlen(sections[i]) == len && strncmp(sections[i], name, len) == 0) return (int)i;
  return -1;
}

/* copy at most TXT-1 bytes of user text for a message, replacing control and non-ascii bytes */
static void show(char out[TXT], const char *s, size_t len) {
  size_t n = 0, i = 0;
  for (; i < len && n + 4 < TXT; i++) {
    unsigned char ch = (unsigned char)s[i];
    out[n++] = (ch < 0x20 || ch >= 0x7f) ? '?' : (char)ch;
  }
  if (i < len) memcpy(out + n, "...", 3), n += 3;
  out[n] = '\0';
}

/* a number for messages: shortest %g form that reads back */
static void fmt_num(char *buf, size_t n, double v) {
  if (v == floor(v) && fabs(v) < 1e15) {
    snprintf(buf, n, "%.0f", v);
    return;
  }
  for (int prec = 1; prec <= 17; prec++) {
    snprintf(buf, n, "%.*g", prec, v);
    if (strtod(buf, NULL) == v) return;
  }
}

void gdi_fmt_exact(char *buf, size_t n, double v) {
  for (int prec = 15; prec <= 17; prec++) {
    snprintf(buf, n, "%.*g", prec, v);
    if (strtod(buf, NULL) == v) return;
  }
}

/* Levenshtein distance of two short strings (for "did you mean") */
static size_t edit_distance(const char *a, size_t la, const char *b, size_t lb) {
  size_t row[96];
  if (la > 95 || lb > 95) return SIZE_MAX;
  for (size_t j = 0; j <= lb; j++) row[j] = j;
  for (size_t i = 1; i <= la; i++) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= lb; j++) {
      size_t up = row[j];
      size_t best = diag + (a[i - 1] != b[j - 1]);
      if (row[j] + 1 < best) best = row[j] + 1;
      if (row[j - 1] + 1 < best) best = row[j - 1] + 1;
      row[j] = best;
      diag = up;
    }
  }
  return row[lb];
}

/* what a key accepts, e.g. "a number > 0 (m)", "an integer in [5, 1000]", "one of a, b" */
static void describe(const keydef *k, char *buf, size_t n) {
  char lo[32], hi[32], unit[32] = "";
  fmt_num(lo, sizeof lo, k->lo);
  fmt_num(hi, sizeof hi, k->hi);
  if (k->unit[0]) snprintf(unit, sizeof unit, " (%s)", k->unit);
  switch (k->type) {
    case K_BOOL:
      snprintf(buf, n, "true or false");
      return;
    case K_ULONG:
      snprintf(buf, n, "an integer in [0, %lu]", ULONG_MAX);
      return;
    case K_PATH:
      snprintf(buf, n, "a file path (at most %d characters)", GD_PATH_MAX - 1);
      return;
    case K_ENUM: {
      size_t used = (size_t)snprintf(buf, n, "one of ");
      for (size_t i = 0; k->words[i] && used < n; i++)
        used += (size_t)snprintf(buf + used, n - used, "%s%s", i ? ", " : "", k->words[i]);
      return;
    }
    case K_DOUBLE:
    case K_AUTO:
    case K_INT: {
      const char *what = k->type == K_INT ? "an integer" : "a number";
      const char *pre = k->type == K_AUTO ? "auto or " : "";
      if (k->hi == INF)
        snprintf(buf, n, "%s%s %s %s%s", pre, what, (k->open & B_LO_OPEN) ? ">" : ">=", lo, unit);
      else
        snprintf(buf, n, "%s%s in %c%s, %s%c%s", pre, what, (k->open & B_LO_OPEN) ? '(' : '[', lo,
                 hi, (k->open & B_HI_OPEN) ? ')' : ']', unit);
      return;
    }
  }
}

/* true if v lies within the key's bounds */
static bool in_bounds(const keydef *k, double v) {
  if ((k->open & B_LO_OPEN) ? !(v > k->lo) : !(v >= k->lo)) return false;
  if ((k->open & B_HI_OPEN) ? !(v < k->hi) : !(v <= k->hi)) return false;
  return true;
}

/* YAML 1.2 core-schema float/int text: [-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)? */
static bool is_yaml_number(const char *s) {
  const char *p = s;
  if (*p == '+' || *p == '-') p++;
  size_t before = 0, after = 0;
  while (*p >= '0' && *p <= '9') p++, before++;
  if (*p == '.') {
    p++;
    while (*p >= '0' && *p <= '9') p++, after++;
  }
  if (before == 0 && after == 0) return false;
  if (*p == 'e' || *p == 'E') {
    p++;
    if (*p == '+' || *p == '-') p++;
    if (!(*p >= '0' && *p <= '9')) return false;
    while (*p >= '0' && *p <= '9') p++;
  }
  return *p == '\0';
}

/* .inf, -.Inf, .nan, ... of the YAML core schema */
static bool is_yaml_nonfinite(const char *s) {
  const char *p = (*s == '+' || *s == '-') ? s + 1 : s;
  static const char *const w[] = {".inf", ".Inf", ".INF", ".nan", ".NaN", ".GD_NAN"};
  for (size_t i = 0; i < sizeof w / sizeof w[0]; i++)
    if (strcmp(p, w[i]) == 0) return i < 3 || p == s;
  return false;
}

static bool is_yaml_int(const char *s) {
  const char *p = s;
  if (*p == '+' || *p == '-') p++;
  if (!*p) return false;
  for (; *p; p++)
    if (*p < '0' || *p > '9') return false;
  return true;
}

/* join dir and a relative path into out; absolute paths are kept */
static bool resolve_path(char *out, size_t n, const char *dir, const char *path) {
  if (!path[0] || path[0] == '/' || !dir) return (size_t)snprintf(out, n, "%s", path) < n;
  return (size_t)snprintf(out, n, "%s/%s", dir, path) < n;
}

/* ---------------------------------------------------------------------------------------- */
/* setting one key from the text of a YAML scalar                                          */

typedef enum vkind { V_PLAIN, V_QUOTED, V_NULL, V_MAP, V_SEQ, V_ALIAS } vkind;

/* parse text (kind) into key k of c; where is "FILE:LINE" or "--set"; dir resolves paths */
static int assign(gd_case *c, const keydef *k, const char *text, size_t len, vkind kind,
                  const char *where, const char *dir, int range_code, int type_code,
                  gd_error *err) {
  char allowed[200], shown[TXT], buf[GD_PATH_MAX + 8];
  describe(k, allowed, sizeof allowed);
  show(shown, text, len);

  /* structure that is never a value */
  if (kind == V_MAP) GD_FAIL(err, type_code, "%s: %s: must be %s, got a mapping", where, k->name, allowed);
  if (kind == V_SEQ) GD_FAIL(err, type_code, "%s: %s: must be %s, got a sequence", where, k->name, allowed);
  if (kind == V_ALIAS)
    GD_FAIL(err, type_code, "%s: %s: aliases (*%s) are not allowed; write the value (%s)", where,
            k->name, shown, allowed);
  if (kind == V_NULL && k->type != K_PATH)
    GD_FAIL(err, type_code, "%s: %s: must be %s, got nothing", where, k->name, allowed);
  if (len >= sizeof buf)
    GD_FAIL(err, type_code, "%s: %s: must be %s, got a %zu-character value", where, k->name,
            allowed, len);
  memcpy(buf, text, len);
  buf[len] = '\0';
  if (memchr(text, '\0', len))
    GD_FAIL(err, type_code, "%s: %s: must be %s, got a value with a NUL byte", where, k->name,
            allowed);

  switch (k->type) {
    case K_PATH: {
      char *dst = field(c, k);
      if (!resolve_path(dst, GD_PATH_MAX, dir, buf))
        GD_FAIL(err, range_code, "%s: %s: must be %s, got a longer one", where, k->name, allowed);
      return GD_OK;
    }
    case K_ENUM: {
      for (int i = 0; k->words[i]; i++)
        if (strcmp(buf, k->words[i]) == 0) {
          *(int *)field(c, k) = i;
          return GD_OK;
        }
      GD_FAIL(err, type_code, "%s: %s: must be %s, got \"%s\"", where, k->name, allowed, shown);
    }
    case K_BOOL: {
      if (kind == V_PLAIN && (!strcmp(buf, "true") || !strcmp(buf, "True") || !strcmp(buf, "TRUE"))) {
        *(bool *)field(c, k) = true;
        return GD_OK;
      }
      if (kind == V_PLAIN && (!strcmp(buf, "false") || !strcmp(buf, "False") || !strcmp(buf, "FALSE"))) {
        *(bool *)field(c, k) = false;
        return GD_OK;
      }
      GD_FAIL(err, type_code, "%s: %s: must be %s, got \"%s\"", where, k->name, allowed, shown);
    }
    case K_AUTO:
      if (strcmp(buf, "auto") == 0) {
        *(double *)field(c, k) = GD_AUTO;
        return GD_OK;
      }
      /* fall through */
    case K_DOUBLE: {
      if (kind == V_QUOTED)
        GD_FAIL(err, type_code, "%s: %s: must be %s, got the string \"%s\" (write it without quotes)",
                where, k->name, allowed, shown);
      if (is_yaml_nonfinite(buf))
        GD_FAIL(err, range_code, "%s: %s: must be %s, got %s (not a finite number)", where,
                k->name, allowed, shown);
      if (!is_yaml_number(buf))
        GD_FAIL(err, type_code, "%s: %s: must be %s, got \"%s\"", where, k->name, allowed, shown);
      double v = strtod(buf, NULL);
      if (!isfinite(v))
        GD_FAIL(err, range_code, "%s: %s: must be %s, got %s (beyond the range of a double)", where,
                k->name, allowed, shown);
      if (!in_bounds(k, v))
        GD_FAIL(err, range_code, "%s: %s: must be %s, got %s", where, k->name, allowed, shown);
      *(double *)field(c, k) = v;
      return GD_OK;
    }
    case K_INT: {
      if (kind == V_QUOTED || !is_yaml_int(buf))
        GD_FAIL(err, type_code, "%s: %s: must be %s, got \"%s\"", where, k->name, allowed, shown);
      errno = 0;
      long long v = strtoll(buf, NULL, 10);
      if (errno == ERANGE || !in_bounds(k, (double)v))
        GD_FAIL(err, range_code, "%s: %s: must be %s, got %s", where, k->name, allowed, shown);
      *(int *)field(c, k) = (int)v;
      return GD_OK;
    }
    case K_ULONG: {
      if (kind == V_QUOTED || !is_yaml_int(buf) || buf[0] == '-')
        GD_FAIL(err, type_code, "%s: %s: must be %s, got \"%s\"", where, k->name, allowed, shown);
      errno = 0;
      unsigned long long v = strtoull(buf, NULL, 10);
      if (errno == ERANGE || v > ULONG_MAX)
        GD_FAIL(err, range_code, "%s: %s: must be %s, got %s", where, k->name, allowed, shown);
      *(unsigned long *)field(c, k) = (unsigned long)v;
      return GD_OK;
    }
  }
  GD_FAIL(err, GD_EINVAL, "%s: %s: unsupported key type", where, k->name);
}

/* "unknown key" message with the nearest key or the allowed ones */
static int fail_unknown(gd_error *err, int code, const char *where, const char *name, size_t len,
                        const char *section, size_t slen) {
  char shown[TXT];
  show(shown, name, len);
  size_t best = SIZE_MAX, bi = 0;
  for (size_t i = 0; i < NKEYS; i++) {
    size_t d = edit_distance(name, len, keys[i].name, strlen(keys[i].name));
    if (d < best) best = d, bi = i;
  }
  /* a near miss: say which one */
  if (best <= 2 + len / 8)
    return gdi_fail(err, code, "%s: %s: unknown key; did you mean %s?", where, shown, keys[bi].name);
  /* a key of another section */
  const char *dot = memchr(name, '.', len);
  if (dot) {
    size_t klen = len - (size_t)(dot - name) - 1;
    for (size_t i = 0; i < NKEYS; i++) {
      const char *kd = strchr(keys[i].name, '.');
      if (strlen(kd + 1) == klen && strncmp(kd + 1, dot + 1, klen) == 0)
        return gdi_fail(err, code, "%s: %s: unknown key; did you mean %s?", where, shown,
                        keys[i].name);
    }
  }
  /* else list what the section allows */
  char list[400];
  size_t used = 0;
  list[0] = '\0';
  for (size_t i = 0; i < NKEYS && used < sizeof list; i++)
    if (strncmp(keys[i].name, section, slen) == 0 && keys[i].name[slen] == '.')
      used += (size_t)snprintf(list + used, sizeof list - used, "%s%s", used ? ", " : "",
                               keys[i].name + slen + 1);
  /* no key has that section: name the section and list the sections instead */
  if (used == 0) {
    char ss[TXT];
    show(ss, section, slen);
    for (size_t s = 0; s < NSECTIONS && used < sizeof list; s++)
      used += (size_t)snprintf(list + used, sizeof list - used, "%s%s", s ? ", " : "", sections[s]);
    return gdi_fail(err, code, "%s: %s: unknown section \"%s\"; sections: %s", where, shown, ss,
                    list);
  }
  return gdi_fail(err, code, "%s: %s: unknown key; allowed: %s", where, shown, list);
}

/* ---------------------------------------------------------------------------------------- */
/* public: defaults, key queries, locations                                                 */

void gd_case_default(gd_case *c) {
  if (!c) return;
  memset(c, 0, sizeof *c);
  c->magic = GD_CASE_MAGIC;

  /* SPEC.md §8: the seed paper's pair with an ISO 53 rack A */
  c->pair.normal_module = 0.007;
  c->pair.normal_pressure_angle_deg = 20;
  c->pair.helix_angle_deg = 15;
  c->pair.face_width = 0.1;
  c->pair.center_distance = GD_AUTO;
  c->pair.backlash = 0;
  c->pair.helix_hand = GD_HAND_RIGHT;

  /* gears: discs of diameter m_n z for masses and inertias (SPEC.md §8) */
  gd_gear_def g = {.teeth = 54, .profile_shift = 0, .addendum_coef = 1.0, .dedendum_coef = 1.25,
                   .tip_radius_coef = 0.38, .bore_radius = 0.075, .tip_diameter = GD_AUTO,
                   .mass = 88.0934, .polar_inertia = 1.57339, .diametral_inertia = 0.860107};
  c->gear1 = g;
  g.teeth = 21;
  g.bore_radius = 0.027;
  g.mass = 13.3228;
  g.polar_inertia = 0.0359864;
  g.diametral_inertia = 0.0290955;
  c->gear2 = g;

  /* steel */
  c->material.youngs_modulus = 206e9;
  c->material.poisson_ratio = 0.3;
  c->material.density = 7850;

  /* supports from the paper's static offsets */
  gd_support_def s = {.k_y = 1e8, .k_z = 1e8, .k_x = 1e8, .c_y = 500, .c_z = 500, .c_x = 500,
                      .k_tilt = 1e8, .c_tilt = 500};
  c->support1 = s;
  c->support2 = s;
  c->environment.gravity = 9.81;

  /* mesh */
  c->mesh.model = GD_MESH_POTENTIAL_ENERGY;
  c->mesh.root_model = GD_ROOT_MA2014;
  c->mesh.slices = 100;
  c->mesh.positions = 256;
  c->mesh.quadrature_points = 32;
  c->mesh.fillet_foundation = false;
  c->mesh.stiffness = GD_AUTO;
  c->mesh.table[0] = '\0';
  c->mesh.stiffness_scale = 1;
  c->mesh.damping_ratio = 0;
  c->mesh.ste_mean = 10e-6;
  c->mesh.ste_amplitude = 1e-10;
  c->mesh.ste_order = 1;
  c->mesh.position_angle_deg = 20;
  c->mesh.projection = GD_PROJECTION_BASE_HELIX;

  /* drive and load (the paper's torques and control law) */
  c->drive.mean_torque = 50;
  c->drive.floating_torque = 2.5;
  c->drive.frequency = 1065;
  c->drive.initial_speed_hz = 25;
  c->load.initial_torque = GD_AUTO;
  c->load.speed_limit_ratio = 1.01;
  c->load.torque_step_ratio = 0.10;
  c->load.hysteresis_ratio = 0;

  /* solver, output, analysis */
  c->solver.dt = 1e-5;
  c->solver.duration = 100;
  c->solver.transitions = GD_TRANSITIONS_HALVE;
  c->solver.max_halvings = 8;
  c->solver.newton_tol = 1e-10;
  c->solver.initial_state = GD_INITIAL_REST;
  c->output.every = 5;
  c->output.steady_state_from = GD_AUTO;
  c->output.format = GD_FORMAT_HDF5;
  c->analysis.lyapunov_duration = GD_AUTO;
  c->analysis.lyapunov_separation = 1e-9;
  c->analysis.lyapunov_interval = GD_AUTO;
  c->analysis.seed = 20231;
}

size_t gd_case_key_count(void) { return NKEYS; }

const char *gd_case_key_name(size_t i) { return i < NKEYS ? keys[i].name : NULL; }

int gd_case_key_index(const char *key) { return key ? key_index_n(key, strlen(key)) : -1; }

const char *gd_case_where(const gd_case *c, const char *key, char *buf, size_t n) {
  if (!buf || n == 0) return "";
  int i = gd_case_key_index(key);
  unsigned line = (c && i >= 0) ? c->line[i] : 0;
  const char *src = c ? c->source : "";
  if (line == GD_CASE_LINE_SET)
    snprintf(buf, n, "--set: %s", key);
  else if (line > 0 && src[0])
    snprintf(buf, n, "%s:%u: %s", src, line, key);
  else if (src[0])
    snprintf(buf, n, "%s: %s", src, key);
  else
    snprintf(buf, n, "%s", key ? key : "?");
  return buf;
}

int gd_case_get_number(const gd_case *c, const char *key, double *value, gd_error *err) {
  if (!c || !value) GD_FAIL(err, GD_EINVAL, "gd_case_get_number: NULL argument");
  int i = gd_case_key_index(key);
  if (i < 0) {
    const char *name = key ? key : "", *dot = strchr(name, '.');
    size_t slen = dot ? (size_t)(dot - name) : strlen(name);
    return fail_unknown(err, GD_EINVAL, "gd_case_get_number", name, strlen(name), name, slen);
  }
  const keydef *k = &keys[i];
  switch (k->type) {
    case K_DOUBLE:
    case K_AUTO:
      *value = *(const double *)cfield(c, k);
      return GD_OK;
    case K_INT:
      *value = *(const int *)cfield(c, k);
      return GD_OK;
    case K_ULONG:
      *value = (double)*(const unsigned long *)cfield(c, k);
      return GD_OK;
    case K_BOOL:
      *value = *(const bool *)cfield(c, k) ? 1.0 : 0.0;
      return GD_OK;
    case K_ENUM:
    case K_PATH:
      break;
  }
  GD_FAIL(err, GD_EINVAL, "%s: not a numeric key", k->name);
}

/* ---------------------------------------------------------------------------------------- */
/* validation                                                                               */

/* check one key's stored value against the schema */
static int check_key(const gd_case *c, size_t i, gd_error *err) {
  const keydef *k = &keys[i];
  char where[GD_PATH_MAX + 64], allowed[200], got[40];
  switch (k->type) {
    case K_AUTO:
    case K_DOUBLE: {
      double v = *(const double *)cfield(c, k);
      if (k->type == K_AUTO && GD_IS_AUTO(v)) return GD_OK;
      if (isfinite(v) && in_bounds(k, v)) return GD_OK;
      fmt_num(got, sizeof got, v);
      break;
    }
    case K_INT: {
      int v = *(const int *)cfield(c, k);
      if (in_bounds(k, v)) return GD_OK;
      snprintf(got, sizeof got, "%d", v);
      break;
    }
    case K_ENUM: {
      int v = *(const int *)cfield(c, k), nw = 0;
      while (k->words[nw]) nw++;
      if (v >= 0 && v < nw) return GD_OK;
      snprintf(got, sizeof got, "the value %d", v);
      break;
    }
    case K_PATH:
      if (memchr(cfield(c, k), '\0', GD_PATH_MAX)) return GD_OK;
      snprintf(got, sizeof got, "an unterminated string");
      break;
    case K_BOOL:
    case K_ULONG:
      return GD_OK;
  }
  describe(k, allowed, sizeof allowed); /* formatted only for the message (a sweep validates
                                           every grid point's case) */
  GD_FAIL(err, GD_ERANGE, "%s: must be %s, got %s",
          gd_case_where(c, k->name, where, sizeof where), allowed, got);
}

int gd_case_validate(const gd_case *c, gd_error *err) {
  char where[GD_PATH_MAX + 64];
  if (!c) GD_FAIL(err, GD_EINVAL, "gd_case_validate: NULL case");
  if (c->magic != GD_CASE_MAGIC)
    GD_FAIL(err, GD_EINVAL, "case not initialised (call gd_case_default first)");
  if (!memchr(c->source, '\0', sizeof c->source)) GD_FAIL(err, GD_EINVAL, "case source not terminated");

  /* every key on its own */
  for (size_t i = 0; i < NKEYS; i++) {
    int rc = check_key(c, i, err);
    if (rc) return rc;
  }

  /* keys that depend on each other */
  if (c->load.hysteresis_ratio > c->load.speed_limit_ratio - 1.0)
    GD_FAIL(err, GD_ERANGE,
            "%s: must be in [0, load.speed_limit_ratio - 1] = [0, %g] (the torque steps back "
            "down at (speed_limit_ratio - hysteresis_ratio) times the initial speed), got %g",
            gd_case_where(c, "load.hysteresis_ratio", where, sizeof where),
            c->load.speed_limit_ratio - 1.0, c->load.hysteresis_ratio);
  if (c->mesh.model == GD_MESH_TABLE && c->mesh.table[0] == '\0')
    GD_FAIL(err, GD_ERANGE, "%s: must name a CSV file when mesh.model is table",
            gd_case_where(c, "mesh.table", where, sizeof where));
  if (c->solver.dt >= c->solver.duration)
    GD_FAIL(err, GD_ERANGE, "%s: must be less than solver.duration = %g s, got %g s",
            gd_case_where(c, "solver.dt", where, sizeof where), c->solver.duration, c->solver.dt);
  if (!GD_IS_AUTO(c->output.steady_state_from) && c->output.steady_state_from >= c->solver.duration)
    GD_FAIL(err, GD_ERANGE, "%s: must be auto or less than solver.duration = %g s, got %g s",
            gd_case_where(c, "output.steady_state_from", where, sizeof where),
            c->solver.duration, c->output.steady_state_from);
  return GD_OK;
}

/* ---------------------------------------------------------------------------------------- */
/* --set                                                                                    */

static int check_plain(struct fy_node *n, const char *where, const char *what, gd_error *err);

int gd_case_set(gd_case *c, const char *assignment, gd_error *err) {
  char shown[TXT];
  if (!c || !assignment) GD_FAIL(err, GD_EINVAL, "--set: NULL argument");
  if (c->magic != GD_CASE_MAGIC)
    GD_FAIL(err, GD_EINVAL, "--set: case not initialised (call gd_case_default first)");
  const char *eq = strchr(assignment, '=');
  show(shown, assignment, strlen(assignment));
  if (!eq || eq == assignment)
    GD_FAIL(err, GD_EINVAL, "--set: \"%s\": expected section.key=value, e.g. pair.backlash=2e-6",
            shown);
  size_t klen = (size_t)(eq - assignment);
  int i = key_index_n(assignment, klen);
  if (i < 0) {
    const char *dot = memchr(assignment, '.', klen);
    size_t slen = dot ? (size_t)(dot - assignment) : klen;
    if (!dot || section_index_n(assignment, slen) < 0) {
      /* unknown section */
      char list[200];
      size_t used = 0;
      for (size_t s = 0; s < NSECTIONS; s++)
        used += (size_t)snprintf(list + used, sizeof list - used, "%s%s", s ? ", " : "", sections[s]);
      show(shown, assignment, klen);
      if (!dot)
        GD_FAIL(err, GD_EINVAL, "--set: %s: not a section.key path (sections: %s)", shown, list);
    }
    return fail_unknown(err, GD_EINVAL, "--set", assignment, klen, assignment, slen);
  }

  /* parse the value as one YAML scalar, exactly as the case file would */
  const char *value = eq + 1;
  size_t vlen = strlen(value);
  gd_case tmp = *c;
  int rc;
  size_t bad = gdi_text_check(value, vlen);
  if (vlen == 0) {
    rc = assign(&tmp, &keys[i], "", 0, V_NULL, "--set", NULL, GD_ERANGE, GD_ERANGE, err);
  } else if (bad < vlen) {
    /* the same text rule as a case file's (and libfyaml never sees what can hang it) */
    show(shown, assignment, klen);
    rc = gdi_fail(err, GD_EINVAL, "--set: %s: the value holds byte 0x%02x, which is not UTF-8 "
                  "text; give a number or a word", shown, (unsigned)(unsigned char)value[bad]);
  } else {
    struct fy_diag_cfg dc;
    fy_diag_cfg_default(&dc);
    dc.fp = NULL;
    dc.colorize = false;
    struct fy_diag *diag = fy_diag_create(&dc);
    if (!diag) GD_FAIL(err, GD_ENOMEM, "--set: out of memory");
    fy_diag_set_collect_errors(diag, true);
    struct fy_parse_cfg pc = {.flags = FYPCF_QUIET, .diag = diag};
    struct fy_document *doc = fy_document_build_from_string(&pc, value, vlen);
    struct fy_node *n = doc ? fy_document_root(doc) : NULL;
    if (!doc) {
      /* text that is not YAML at all: judged as the plain string it is */
      rc = assign(&tmp, &keys[i], value, vlen, V_PLAIN, "--set", NULL, GD_ERANGE, GD_ERANGE, err);
    } else if (!n || !fy_node_is_scalar(n)) {
      vkind kind = !n ? V_NULL : fy_node_is_mapping(n) ? V_MAP : V_SEQ;
      rc = assign(&tmp, &keys[i], "", 0, kind, "--set", NULL, GD_ERANGE, GD_ERANGE, err);
    } else if ((rc = check_plain(n, "--set", keys[i].name, err)) != GD_OK) {
      /* an anchor or a tag: refused as in a file */
    } else {
      size_t len = 0;
      const char *text = fy_node_get_scalar(n, &len);
      enum fy_node_style st = fy_node_get_style(n);
      vkind kind = st == FYNS_ALIAS ? V_ALIAS
                   : (st == FYNS_PLAIN && len == 0) ? V_NULL
                   : st == FYNS_PLAIN ? V_PLAIN : V_QUOTED;
      rc = assign(&tmp, &keys[i], text ? text : "", text ? len : 0, kind, "--set", NULL, GD_ERANGE,
                  GD_ERANGE, err);
    }
    if (doc) fy_document_destroy(doc);
    fy_diag_destroy(diag);
  }
  if (rc) return rc;
  tmp.line[i] = GD_CASE_LINE_SET;
  *c = tmp;
  return GD_OK;
}

/* ---------------------------------------------------------------------------------------- */
/* the loader                                                                               */

/* 1-based line of a node (its scalar token), 0 if unknown (collections have none) */
static int node_line(struct fy_node *n) {
  struct fy_token *t = n ? fy_node_get_scalar_token(n) : NULL;
  const struct fy_mark *m = t ? fy_token_start_mark(t) : NULL;
  return m ? m->line + 1 : 0;
}

/* 1-based line of a key or document: its scalar token, or for a collection (a complex key)
   its first scalar; depth bounds the descent into nested collections */
static int first_line(struct fy_node *n, int depth) {
  if (!n || depth > 64) return 0;
  if (fy_node_is_mapping(n)) {
    void *it = NULL;
    struct fy_node_pair *p = fy_node_mapping_iterate(n, &it);
    return p ? first_line(fy_node_pair_key(p), depth + 1) : 0;
  }
  if (fy_node_is_sequence(n)) {
    void *it = NULL;
    return first_line(fy_node_sequence_iterate(n, &it), depth + 1);
  }
  return node_line(n);
}

/* tags (!!str, !!float) are refused: a case file holds plain values, typed by the schema, so
   that a tag cannot make a reader see one type and the loader another (anchors alone are
   harmless; aliases are refused where they are used). what names the node. */
static int check_plain(struct fy_node *n, const char *where, const char *what, gd_error *err) {
  char shown[TXT];
  size_t len = 0;
  const char *text;
  text = n ? fy_node_get_tag(n, &len) : NULL;
  if (text) {
    show(shown, text, len);
    GD_FAIL(err, GD_EFORMAT, "%s: %s: tags (%s) are not allowed; write the plain value", where,
            what, shown);
  }
  return GD_OK;
}

static vkind node_kind(struct fy_node *n) {
  if (!n) return V_NULL;
  if (fy_node_is_mapping(n)) return V_MAP;
  if (fy_node_is_sequence(n)) return V_SEQ;
  enum fy_node_style st = fy_node_get_style(n);
  if (st == FYNS_ALIAS) return V_ALIAS;
  size_t len = 0;
  fy_node_get_scalar(n, &len);
  if (st == FYNS_PLAIN && len == 0) return V_NULL;
  return st == FYNS_PLAIN ? V_PLAIN : V_QUOTED;
}

static const char *kind_name(vkind k) {
  switch (k) {
    case V_MAP: return "a mapping";
    case V_SEQ: return "a sequence";
    case V_NULL: return "nothing";
    case V_ALIAS: return "an alias";
    case V_PLAIN:
    case V_QUOTED: return "a scalar";
  }
  return "something else";
}

/* walk the parsed document into c; path is for messages, dir for relative table paths */
static int load_document(gd_case *c, struct fy_document *doc, const char *path, const char *dir,
                         gd_error *err) {
  char where[GD_PATH_MAX + 32], shown[TXT], list[200];
  size_t used = 0;
  for (size_t s = 0; s < NSECTIONS; s++)
    used += (size_t)snprintf(list + used, sizeof list - used, "%s%s", s ? ", " : "", sections[s]);

  /* the top level: a mapping of sections */
  struct fy_node *root = fy_document_root(doc);
  if (!root) GD_FAIL(err, GD_EFORMAT, "%s: empty case file: expected a mapping of sections (%s)", path, list);
  if (!fy_node_is_mapping(root)) {
    vkind k = node_kind(root);
    GD_FAIL(err, GD_EFORMAT, "%s:%d: the top level must be a mapping of sections (%s), got %s",
            path, node_line(root) ? node_line(root) : 1, list, kind_name(k));
  }

  snprintf(where, sizeof where, "%s:%d", path, first_line(root, 0) ? first_line(root, 0) : 1);
  int rc = check_plain(root, where, "the top level", err);
  if (rc) return rc;

  int section_line[NSECTIONS] = {0};
  void *it = NULL;
  struct fy_node_pair *sp;
  while ((sp = fy_node_mapping_iterate(root, &it))) {
    struct fy_node *sk = fy_node_pair_key(sp), *sv = fy_node_pair_value(sp);
    int sline = first_line(sk, 0);
    size_t slen = 0;
    const char *sname = (sk && fy_node_is_scalar(sk)) ? fy_node_get_scalar(sk, &slen) : NULL;
    if (!sname) GD_FAIL(err, GD_EFORMAT, "%s:%d: section names must be plain words (%s)", path, sline, list);
    show(shown, sname, slen);

    /* which section, once */
    int si = section_index_n(sname, slen);
    if (si < 0) {
      size_t best = SIZE_MAX, bi = 0;
      for (size_t s = 0; s < NSECTIONS; s++) {
        size_t d = edit_distance(sname, slen, sections[s], strlen(sections[s]));
        if (d < best) best = d, bi = s;
      }
      if (best <= 2)
        GD_FAIL(err, GD_EFORMAT, "%s:%d: %s: unknown section; did you mean %s? (sections: %s)",
                path, sline, shown, sections[bi], list);
      GD_FAIL(err, GD_EFORMAT, "%s:%d: %s: unknown section; allowed: %s", path, sline, shown, list);
    }
    if (section_line[si])
      GD_FAIL(err, GD_EFORMAT, "%s:%d: %s: duplicate section (first at line %d)", path, sline,
              shown, section_line[si]);
    section_line[si] = sline ? sline : 1;
    snprintf(where, sizeof where, "%s:%d", path, section_line[si]);
    if ((rc = check_plain(sk, where, shown, err)) || (rc = check_plain(sv, where, shown, err)))
      return rc;

    /* an empty section changes nothing */
    vkind svk = node_kind(sv);
    if (svk == V_NULL) continue;
    if (svk != V_MAP)
      GD_FAIL(err, GD_EFORMAT, "%s:%d: %s: must be a mapping of keys (key: value), got %s", path,
              sline, shown, kind_name(svk));

    /* the keys of the section */
    int key_line[NKEYS] = {0};
    void *kit = NULL;
    struct fy_node_pair *kp;
    while ((kp = fy_node_mapping_iterate(sv, &kit))) {
      struct fy_node *kk = fy_node_pair_key(kp), *kv = fy_node_pair_value(kp);
      int kline = first_line(kk, 0);
      size_t klen = 0;
      const char *kname = (kk && fy_node_is_scalar(kk)) ? fy_node_get_scalar(kk, &klen) : NULL;
      if (!kline) kline = sline;
      if (!kname) GD_FAIL(err, GD_EFORMAT, "%s:%d: %s: keys must be plain words", path, kline, shown);

      /* the full name "section.key" */
      char full[TXT];
      if (slen + klen + 2 > sizeof full || memchr(kname, '\0', klen)) {
        char ks[TXT];
        show(ks, kname, klen);
        GD_FAIL(err, GD_EFORMAT, "%s:%d: %s.%s: unknown key", path, kline, shown, ks);
      }
      memcpy(full, sname, slen);
      full[slen] = '.';
      memcpy(full + slen + 1, kname, klen);
      full[slen + 1 + klen] = '\0';
      int ki = key_index_n(full, slen + 1 + klen);
      snprintf(where, sizeof where, "%s:%d", path, kline);
      if (ki < 0) return fail_unknown(err, GD_EFORMAT, where, full, slen + 1 + klen, sname, slen);
      if (key_line[ki])
        GD_FAIL(err, GD_EFORMAT, "%s: %s: duplicate key (first given at line %d)", where, full,
                key_line[ki]);
      key_line[ki] = kline;
      if ((rc = check_plain(kk, where, full, err))) return rc;

      /* the value, located at its own line where it has one */
      vkind vk = node_kind(kv);
      int vline = node_line(kv);
      if (vline) snprintf(where, sizeof where, "%s:%d", path, vline);
      if ((rc = check_plain(kv, where, full, err))) return rc;
      size_t vlen = 0;
      const char *vtext = (vk == V_PLAIN || vk == V_QUOTED || vk == V_ALIAS) ? fy_node_get_scalar(kv, &vlen) : "";
      rc = assign(c, &keys[ki], vtext ? vtext : "", vtext ? vlen : 0, vk, where, dir, GD_ERANGE,
                  GD_EFORMAT, err);
      if (rc) return rc;
      c->line[ki] = (unsigned)(vline ? vline : kline);
    }
  }
  return GD_OK;
}

enum { CASE_FILE_MAX = 4 << 20 };

/* offset of the first byte that is a control character (other than tab, newline, carriage
   return) or not well-formed UTF-8; len if there is none */
size_t gdi_text_check(const char *s, size_t len) {
  const unsigned char *u = (const unsigned char *)s;
  size_t i = 0;
  while (i < len) {
    unsigned ch = u[i];
    if (ch < 0x80) {
      if ((ch < 0x20 && ch != '\t' && ch != '\n' && ch != '\r') || ch == 0x7f) return i;
      i++;
      continue;
    }
    /* a multi-byte sequence: lead byte, then 1..3 continuation bytes, no overlong forms;
       0xf5..0xff never lead (the old 5- and 6-byte forms: libfyaml 0.7 loops for ever on a
       truncated one after a '%', found by fuzz_case) */
    size_t n = ch >= 0xf0 ? (ch <= 0xf4 ? 3 : 0) : ch >= 0xe0 ? 2 : ch >= 0xc2 ? 1 : 0;
    if (n == 0) return i;
    for (size_t j = 1; j <= n; j++)
      if (i + j >= len || (u[i + j] & 0xc0) != 0x80) return i;
    if ((ch == 0xe0 && u[i + 1] < 0xa0) || (ch == 0xf0 && u[i + 1] < 0x90) ||
        (ch == 0xf4 && u[i + 1] > 0x8f) || (ch == 0xed && u[i + 1] > 0x9f))
      return i;
    i += n + 1;
  }
  return len;
}

int gd_case_load(gd_case *c, const char *path, gd_error *err) {
  if (!c || !path) GD_FAIL(err, GD_EINVAL, "gd_case_load: NULL argument");
  if (c->magic != GD_CASE_MAGIC)
    GD_FAIL(err, GD_EINVAL, "%s: case not initialised (call gd_case_default first)", path);
  if (strlen(path) >= GD_PATH_MAX) GD_FAIL(err, GD_EINVAL, "case file path too long");

  /* open and read the whole file (case files are small) */
  struct stat st;
  if (stat(path, &st) != 0) GD_FAIL(err, GD_EIO, "%s: cannot open: %s", path, strerror(errno));
  if (S_ISDIR(st.st_mode)) GD_FAIL(err, GD_EIO, "%s: is a directory, not a case file", path);
  FILE *f = fopen(path, "rb");
  if (!f) GD_FAIL(err, GD_EIO, "%s: cannot open: %s", path, strerror(errno));
  /* grow the buffer as the file is read (regular files, pipes alike), up to the limit */
  size_t cap = 4096, len = 0;
  char *buf = malloc(cap);
  int read_err = 0;
  while (buf) {
    len += fread(buf + len, 1, cap - 1 - len, f);
    if (ferror(f)) {
      read_err = errno ? errno : EIO;
      break;
    }
    if (feof(f) || len > CASE_FILE_MAX) break;
    if (len == cap - 1) {
      char *bigger = realloc(buf, cap * 2);
      if (!bigger) {
        free(buf);
        buf = NULL;
        break;
      }
      buf = bigger;
      cap *= 2;
    }
  }
  fclose(f);
  if (!buf) GD_FAIL(err, GD_ENOMEM, "%s: out of memory", path);
  if (read_err) {
    free(buf);
    GD_FAIL(err, GD_EIO, "%s: cannot read: %s", path, strerror(read_err));
  }
  if (len > CASE_FILE_MAX) {
    free(buf);
    GD_FAIL(err, GD_EFORMAT, "%s: too large for a case file (more than %d bytes)", path, CASE_FILE_MAX);
  }
  buf[len] = '\0';

  /* binary data is refused before YAML sees it */
  const char *nul = memchr(buf, '\0', len);
  if (nul) {
    int line = 1;
    for (const char *p = buf; p < nul; p++) line += *p == '\n';
    free(buf);
    GD_FAIL(err, GD_EFORMAT, "%s:%d: binary data (a NUL byte) in a case file; expected YAML text",
            path, line);
  }

  /* text must be UTF-8 without control bytes (libfyaml drops some silently) */
  size_t bad = gdi_text_check(buf, len);
  if (bad < len) {
    int line = 1;
    for (size_t i = 0; i < bad; i++) line += buf[i] == '\n';
    unsigned byte = (unsigned char)buf[bad];
    free(buf);
    GD_FAIL(err, GD_EFORMAT, "%s:%d: binary data (byte 0x%02x) in a case file; expected UTF-8 YAML text",
            path, line, byte);
  }

  /* the directory that relative table paths are relative to, made absolute */
  char dir[GD_PATH_MAX];
  const char *slash = strrchr(path, '/');
  char cwd[GD_PATH_MAX];
  bool ok = true;
  if (slash && path[0] == '/') {
    ok = (size_t)snprintf(dir, sizeof dir, "%.*s", (int)(slash - path), path) < sizeof dir;
    if (slash == path) snprintf(dir, sizeof dir, "/");
  } else if (getcwd(cwd, sizeof cwd)) {
    if (slash)
      ok = (size_t)snprintf(dir, sizeof dir, "%s/%.*s", cwd, (int)(slash - path), path) < sizeof dir;
    else
      ok = (size_t)snprintf(dir, sizeof dir, "%s", cwd) < sizeof dir;
  } else {
    ok = (size_t)snprintf(dir, sizeof dir, "%.*s", slash ? (int)(slash - path) : 1,
                          slash ? path : ".") < sizeof dir;
  }
  if (!ok) {
    free(buf);
    GD_FAIL(err, GD_EINVAL, "%s: directory path too long", path);
  }

  /* parse with libfyaml; diagnostics are collected, never printed */
  struct fy_diag_cfg dc;
  fy_diag_cfg_default(&dc);
  dc.fp = NULL;
  dc.colorize = false;
  struct fy_diag *diag = fy_diag_create(&dc);
  if (!diag) {
    free(buf);
    GD_FAIL(err, GD_ENOMEM, "%s: out of memory", path);
  }
  fy_diag_set_collect_errors(diag, true);
  /* duplicates are let through so that the message can name the key and both lines */
  struct fy_parse_cfg pc = {.flags = FYPCF_QUIET | FYPCF_ALLOW_DUPLICATE_KEYS, .diag = diag};
  /* a stream parser, so that a second document (after ---) is seen and refused rather than
     silently ignored */
  struct fy_parser *fyp = fy_parser_create(&pc);
  struct fy_document *doc = NULL, *extra = NULL;
  if (fyp && fy_parser_set_string(fyp, buf, len) == 0) {
    doc = fy_parse_load_document(fyp);
    if (doc) extra = fy_parse_load_document(fyp);
  }
  int rc = GD_OK;
  if (!fyp) {
    rc = gdi_fail(err, GD_ENOMEM, "%s: out of memory", path);
  } else if (extra) {
    int line = first_line(fy_document_root(extra), 0);
    rc = gdi_fail(err, GD_EFORMAT,
                  "%s:%d: a second YAML document (after ---); a case file holds one mapping of "
                  "sections", path, line > 0 ? line : 1);
  } else if (doc && fy_diag_got_error(diag)) {
    /* the first document parsed, the rest of the stream did not */
    void *it = NULL;
    struct fy_diag_error *e = fy_diag_errors_iterate(diag, &it);
    char shown[TXT];
    show(shown, e && e->msg ? e->msg : "error", e && e->msg ? strlen(e->msg) : 5);
    rc = gdi_fail(err, GD_EFORMAT, "%s:%d: YAML syntax error: %s", path,
                  e && e->line > 0 ? e->line : 1, shown);
  } else if (!doc) {
    void *it = NULL;
    struct fy_diag_error *e = fy_diag_errors_iterate(diag, &it);
    if (e) {
      char shown[TXT];
      show(shown, e->msg ? e->msg : "error", e->msg ? strlen(e->msg) : 5);
      /* libfyaml's collected diagnostics carry 1-based lines (token marks are 0-based) */
      rc = gdi_fail(err, GD_EFORMAT, "%s:%d: YAML syntax error: %s", path, e->line > 0 ? e->line : 1,
                    shown);
    } else {
      /* no document and no error: nothing but blanks and comments */
      rc = gdi_fail(err, GD_EFORMAT,
                    "%s: empty case file: expected a mapping of sections (pair, gear1, ...)", path);
    }
  } else {
    /* load into a copy so that a failure leaves c untouched */
    gd_case *tmp = malloc(sizeof *tmp);
    if (!tmp) {
      rc = gdi_fail(err, GD_ENOMEM, "%s: out of memory", path);
    } else {
      *tmp = *c;
      memset(tmp->line, 0, sizeof tmp->line);
      snprintf(tmp->source, sizeof tmp->source, "%s", path);
      rc = load_document(tmp, doc, path, dir, err);
      if (rc == GD_OK) rc = gd_case_validate(tmp, err);
      if (rc == GD_OK) *c = *tmp;
      free(tmp);
    }
  }
  if (extra) fy_parse_document_destroy(fyp, extra);
  if (doc) fy_parse_document_destroy(fyp, doc);
  if (fyp) fy_parser_destroy(fyp);
  fy_diag_destroy(diag);
  free(buf);
  return rc;
}

/* ---------------------------------------------------------------------------------------- */
/* writers                                                                                  */

/* the YAML text of one key's value */
static void value_text(const gd_case *c, const keydef *k, char *buf, size_t n) {
  switch (k->type) {
    case K_DOUBLE:
    case K_AUTO: {
      double v = *(const double *)cfield(c, k);
      if (GD_IS_AUTO(v))
        snprintf(buf, n, "auto");
      else
        gdi_fmt_exact(buf, n, v);
      return;
    }
    case K_INT:
      snprintf(buf, n, "%d", *(const int *)cfield(c, k));
      return;
    case K_ULONG:
      snprintf(buf, n, "%lu", *(const unsigned long *)cfield(c, k));
      return;
    case K_BOOL:
      snprintf(buf, n, "%s", *(const bool *)cfield(c, k) ? "true" : "false");
      return;
    case K_ENUM: {
      int v = *(const int *)cfield(c, k), nw = 0;
      while (k->words[nw]) nw++;
      snprintf(buf, n, "%s", (v >= 0 && v < nw) ? k->words[v] : "?");
      return;
    }
    case K_PATH: {
      /* double-quoted YAML string with escapes */
      const char *s = cfield(c, k);
      size_t used = 0;
      buf[used++] = '"';
      for (; *s && used + 6 < n; s++) {
        unsigned char ch = (unsigned char)*s;
        if (ch == '"' || ch == '\\')
          buf[used++] = '\\', buf[used++] = (char)ch;
        else if (ch < 0x20 || ch == 0x7f)
          used += (size_t)snprintf(buf + used, n - used, "\\x%02x", ch);
        else
          buf[used++] = (char)ch;
      }
      buf[used++] = '"';
      buf[used] = '\0';
      return;
    }
  }
}

int gd_case_write_yaml(const gd_case *c, FILE *out, gd_error *err) {
  if (!c || !out) GD_FAIL(err, GD_EINVAL, "gd_case_write_yaml: NULL argument");
  char text[GD_PATH_MAX * 4 + 8];
  fprintf(out, "# geardyn %s case file (every key; see doc/case-file.md)\n", gd_version_string());
  const char *prev = "";
  size_t prevlen = 0;
  for (size_t i = 0; i < NKEYS; i++) {
    const keydef *k = &keys[i];
    const char *dot = strchr(k->name, '.');
    size_t slen = (size_t)(dot - k->name);
    if (slen != prevlen || strncmp(prev, k->name, slen) != 0) {
      fprintf(out, "%.*s:\n", (int)slen, k->name);
      prev = k->name;
      prevlen = slen;
    }
    value_text(c, k, text, sizeof text);
    fprintf(out, "  %s: %s\n", dot + 1, text);
  }
  if (ferror(out)) GD_FAIL(err, GD_EIO, "cannot write the case: %s", strerror(errno));
  return GD_OK;
}

int gd_case_write_json(const gd_case *c, FILE *out, gd_error *err) {
  if (!c || !out) GD_FAIL(err, GD_EINVAL, "gd_case_write_json: NULL argument");
  cJSON *root = cJSON_CreateObject();
  cJSON *sec = NULL;
  const char *prev = "";
  size_t prevlen = 0;
  bool ok = root != NULL;
  for (size_t i = 0; ok && i < NKEYS; i++) {
    const keydef *k = &keys[i];
    const char *dot = strchr(k->name, '.');
    size_t slen = (size_t)(dot - k->name);
    if (slen != prevlen || strncmp(prev, k->name, slen) != 0) {
      char sname[32];
      snprintf(sname, sizeof sname, "%.*s", (int)slen, k->name);
      sec = cJSON_AddObjectToObject(root, sname);
      prev = k->name;
      prevlen = slen;
      if (!sec) break;
    }
    const char *key = dot + 1;
    cJSON *item = NULL;
    switch (k->type) {
      case K_DOUBLE:
      case K_AUTO: {
        double v = *(const double *)cfield(c, k);
        item = GD_IS_AUTO(v) ? cJSON_AddStringToObject(sec, key, "auto")
                             : cJSON_AddNumberToObject(sec, key, v);
        break;
      }
      case K_INT:
        item = cJSON_AddNumberToObject(sec, key, *(const int *)cfield(c, k));
        break;
      case K_ULONG:
        item = cJSON_AddNumberToObject(sec, key, (double)*(const unsigned long *)cfield(c, k));
        break;
      case K_BOOL:
        item = cJSON_AddBoolToObject(sec, key, *(const bool *)cfield(c, k));
        break;
      case K_ENUM: {
        char w[64];
        value_text(c, k, w, sizeof w);
        item = cJSON_AddStringToObject(sec, key, w);
        break;
      }
      case K_PATH:
        item = cJSON_AddStringToObject(sec, key, (const char *)cfield(c, k));
        break;
    }
    ok = item != NULL;
  }
  char *text = ok ? cJSON_Print(root) : NULL;
  cJSON_Delete(root);
  if (!text) GD_FAIL(err, GD_ENOMEM, "cannot build the case JSON: out of memory");
  fputs(text, out);
  fputc('\n', out);
  cJSON_free(text);
  if (ferror(out)) GD_FAIL(err, GD_EIO, "cannot write the case: %s", strerror(errno));
  return GD_OK;
}
