/* SPDX-License-Identifier: GPL-3.0-or-later */
/* json_geometry.c: gd_geometry_json, every derived geometric quantity as `geardyn geometry
   --json` prints it: a key per quantity with its unit as suffix, angles also in degrees */
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "gd_internal.h"
#include "geardyn/gd_geometry.h"
#include "geardyn/gd_json.h"
#include "json_text.h"

/* how a quantity is named: key = name + suffix; angles also as name_deg */
typedef enum qkind { Q_M, Q_RAD, Q_ONE, Q_HZ, Q_S, Q_KG, Q_KGM2, Q_RADS, Q_INT } qkind;

typedef struct quantity {
  const char *name;
  size_t off;
  qkind kind;
} quantity;

static const char *const suffix[] = {"_m", "_rad", "", "_hz", "_s", "_kg", "_kg_m2", "_rad_s", ""};

#define PQ(n, k) {#n, offsetof(gd_geometry, n), k}
static const quantity pair_q[] = {
    PQ(normal_module, Q_M),
    PQ(transverse_module, Q_M),
    PQ(normal_pressure_angle, Q_RAD),
    PQ(transverse_pressure_angle, Q_RAD),
    PQ(helix_angle, Q_RAD),
    PQ(base_helix_angle, Q_RAD),
    PQ(working_pressure_angle, Q_RAD),
    PQ(standard_center_distance, Q_M),
    PQ(center_distance, Q_M),
    PQ(face_width, Q_M),
    PQ(transverse_pitch, Q_M),
    PQ(transverse_base_pitch, Q_M),
    PQ(normal_base_pitch, Q_M),
    PQ(axial_pitch, Q_M),
    PQ(line_of_action_length, Q_M),
    PQ(path_start, Q_M),
    PQ(path_end, Q_M),
    PQ(path_of_contact, Q_M),
    PQ(face_advance, Q_M),
    PQ(transverse_contact_ratio, Q_ONE),
    PQ(overlap_ratio, Q_ONE),
    PQ(total_contact_ratio, Q_ONE),
    PQ(gear_ratio, Q_ONE),
    PQ(mesh_angle_period, Q_RAD),
    PQ(mesh_frequency, Q_HZ),
    PQ(mesh_period, Q_S),
};

#define GQ(n, k) {#n, offsetof(gd_gear_geometry, n), k}
static const quantity gear_q[] = {
    {"teeth", offsetof(gd_gear_geometry, teeth), Q_INT},
    GQ(reference_radius, Q_M),
    GQ(base_radius, Q_M),
    GQ(tip_radius, Q_M),
    GQ(root_radius, Q_M),
    GQ(working_pitch_radius, Q_M),
    GQ(form_radius, Q_M),
    GQ(tip_thickness, Q_M),
    GQ(virtual_teeth, Q_ONE),
    GQ(half_tooth_angle_base, Q_RAD),
    GQ(mass, Q_KG),
    GQ(polar_inertia, Q_KGM2),
    GQ(diametral_inertia, Q_KGM2),
    GQ(initial_speed, Q_RADS),
    {"undercut", offsetof(gd_gear_geometry, undercut), Q_INT},
};

static double value_of(const void *base, const quantity *q) {
  const char *p = (const char *)base + q->off;
  return q->kind == Q_INT ? (double)*(const int *)p : *(const double *)p;
}

/* the quantities of one object (the pair or a gear) into a JSON object */
static bool add_quantities(cJSON *obj, const void *base, const quantity *q, size_t n) {
  char name[96];
  for (size_t i = 0; i < n; i++) {
    double v = value_of(base, &q[i]);
    if (!strcmp(q[i].name, "undercut")) {
      if (!cJSON_AddBoolToObject(obj, q[i].name, v != 0)) return false;
      continue;
    }
    snprintf(name, sizeof name, "%s%s", q[i].name, suffix[q[i].kind]);
    if (!cJSON_AddNumberToObject(obj, name, v)) return false;
    if (q[i].kind == Q_RAD) {
      snprintf(name, sizeof name, "%s_deg", q[i].name);
      if (!cJSON_AddNumberToObject(obj, name, v * 180 / 3.14159265358979323846)) return false;
    }
  }
  return true;
}

int gd_geometry_json(const gd_case *c, char **json, gd_error *err) {
  if (json) *json = NULL;
  if (!c || !json) GD_FAIL(err, GD_EINVAL, "gd_geometry_json: NULL case or text pointer");
  gd_geometry g;
  int rc = gd_geometry_compute(c, &g, err);
  if (rc != GD_OK) return rc;
  cJSON *root = cJSON_CreateObject();
  bool ok = root != NULL;
  ok = ok && cJSON_AddStringToObject(root, "geardyn_version", gd_version_string());
  ok = ok && (c->source[0] ? cJSON_AddStringToObject(root, "case", c->source)
                           : cJSON_AddNullToObject(root, "case"));
  ok = ok && add_quantities(root, &g, pair_q, sizeof pair_q / sizeof pair_q[0]);
  for (int i = 0; ok && i < 2; i++) {
    cJSON *gear = cJSON_AddObjectToObject(root, i == 0 ? "gear1" : "gear2");
    ok = gear && add_quantities(gear, &g.gear[i], gear_q, sizeof gear_q / sizeof gear_q[0]);
  }
  if (!ok) {
    cJSON_Delete(root);
    root = NULL;
  }
  return gdi_json_text(root, json, "geometry", err);
}
