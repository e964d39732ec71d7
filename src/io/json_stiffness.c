/* SPDX-License-Identifier: GPL-3.0-or-later */
/* json_stiffness.c: gd_stiffness_json, the mesh stiffness of a case as `geardyn stiffness
   --json` prints it: the table's summary, ISO 6336-1 method B at the mean drive torque, the
   contact-line length and the mean of each component stiffness */
#include <math.h>
#include <stddef.h>

#include "gd_internal.h"
#include "geardyn/gd_geometry.h"
#include "geardyn/gd_json.h"
#include "geardyn/gd_mesh.h"
#include "json_text.h"

static const char *const model_name[] = {"potential_energy", "constant", "table"};
static const char *const root_name[] = {"ma2014", "simple"};

/* contact-line length statistics over the table: min, mean, max */
static void contact_stats(const gd_mesh *m, double out[3]) {
  out[0] = (double)INFINITY, out[1] = 0, out[2] = 0;
  size_t n = gd_mesh_positions(m);
  for (size_t i = 0; i < n; i++) {
    gd_mesh_sample s;
    gd_mesh_sample_at(m, i, &s);
    out[0] = fmin(out[0], s.contact_length);
    out[2] = fmax(out[2], s.contact_length);
    out[1] += s.contact_length / (double)n;
  }
}

/* the mean of each component stiffness over the period: bending, shear, axial, Hertz,
   fillet */
static void component_means(const gd_mesh *m, double sum[5]) {
  size_t n = gd_mesh_positions(m);
  for (int k = 0; k < 5; k++) sum[k] = 0;
  for (size_t p = 0; p < n; p++) {
    gd_mesh_sample s;
    gd_mesh_sample_at(m, p, &s);
    sum[0] += s.k_bending / n, sum[1] += s.k_shear / n, sum[2] += s.k_axial / n;
    sum[3] += s.k_hertz / n, sum[4] += s.k_fillet / n;
  }
}

static cJSON *stiffness_tree(const gd_case *c, const gd_geometry *g, const gd_mesh *m,
                             const gd_iso6336 *iso) {
  double lo, mean, hi, cl[3], km[5];
  gd_mesh_stats(m, &lo, &mean, &hi);
  contact_stats(m, cl);
  component_means(m, km);
  cJSON *o = cJSON_CreateObject();
  if (!o) return NULL;
  bool ok = cJSON_AddStringToObject(o, "model", model_name[c->mesh.model]) != NULL;
  ok = ok && cJSON_AddStringToObject(o, "root_model", root_name[c->mesh.root_model]);
  ok = ok && cJSON_AddBoolToObject(o, "fillet_foundation", c->mesh.fillet_foundation);
  ok = ok && cJSON_AddNumberToObject(o, "slices", c->mesh.slices);
  ok = ok && cJSON_AddNumberToObject(o, "positions", (double)gd_mesh_positions(m));
  ok = ok && cJSON_AddNumberToObject(o, "pairs", gd_mesh_pairs(m));
  ok = ok && cJSON_AddNumberToObject(o, "stiffness_scale", c->mesh.stiffness_scale);
  /* keys carry their unit as geometry's do (k_mean_n_per_m; an angle in _rad and _deg; no
     suffix when dimensionless), c in N/(mm um) as _n_per_mm_um */
  ok = ok && cJSON_AddNumberToObject(o, "mesh_angle_period_rad", g->mesh_angle_period);
  ok = ok && cJSON_AddNumberToObject(o, "mesh_angle_period_deg",
                                     g->mesh_angle_period * 180 / 3.14159265358979323846);
  ok = ok && cJSON_AddNumberToObject(o, "k_min_n_per_m", lo);
  ok = ok && cJSON_AddNumberToObject(o, "k_mean_n_per_m", mean);
  ok = ok && cJSON_AddNumberToObject(o, "k_max_n_per_m", hi);
  ok = ok && cJSON_AddNumberToObject(o, "transverse_contact_ratio", g->transverse_contact_ratio);
  ok = ok && cJSON_AddNumberToObject(o, "overlap_ratio", g->overlap_ratio);
  ok = ok && cJSON_AddNumberToObject(o, "iso6336_c_gamma_alpha_n_per_mm_um", iso->c_gamma_alpha);
  cJSON *i = ok ? cJSON_AddObjectToObject(o, "iso6336") : NULL;
  ok = i != NULL;
  ok = ok && cJSON_AddNumberToObject(i, "tangential_load_n",
                                     iso->tangential_load_per_width * g->face_width * 1e3);
  ok = ok && cJSON_AddNumberToObject(i, "tangential_load_per_width_n_per_mm",
                                     iso->tangential_load_per_width);
  ok = ok && cJSON_AddNumberToObject(i, "q_prime_mm_um_per_n", iso->q_prime);
  ok = ok && cJSON_AddNumberToObject(i, "c_prime_th_n_per_mm_um", iso->c_prime_th);
  ok = ok && cJSON_AddNumberToObject(i, "c_prime_n_per_mm_um", iso->c_prime);
  ok = ok && cJSON_AddNumberToObject(i, "c_gamma_alpha_n_per_mm_um", iso->c_gamma_alpha);
  ok = ok && cJSON_AddNumberToObject(i, "c_gamma_beta_n_per_mm_um", iso->c_gamma_beta);
  ok = ok && cJSON_AddNumberToObject(i, "light_load_factor", iso->light_load_factor);
  ok = ok && cJSON_AddNumberToObject(i, "c_prime_light_n_per_mm_um", iso->c_prime_light);
  ok = ok && cJSON_AddNumberToObject(i, "c_gamma_alpha_light_n_per_mm_um",
                                     iso->c_gamma_alpha_light);
  ok = ok && cJSON_AddNumberToObject(i, "mean_mesh_stiffness_n_per_m", iso->mean_mesh_stiffness);
  ok = ok && cJSON_AddNumberToObject(i, "mean_mesh_stiffness_light_n_per_m",
                                     iso->mean_mesh_stiffness_light);
  cJSON *l = ok ? cJSON_AddObjectToObject(o, "contact_line_length") : NULL;
  ok = l != NULL;
  ok = ok && cJSON_AddNumberToObject(l, "min_m", cl[0]);
  ok = ok && cJSON_AddNumberToObject(l, "mean_m", cl[1]);
  ok = ok && cJSON_AddNumberToObject(l, "max_m", cl[2]);
  cJSON *k = ok ? cJSON_AddObjectToObject(o, "component_mean") : NULL;
  ok = k != NULL;
  static const char *const comp[5] = {"bending_n_per_m", "shear_n_per_m", "axial_n_per_m",
                                      "hertz_n_per_m", "fillet_n_per_m"};
  for (int j = 0; ok && j < 5; j++) ok = gdi_json_num(k, comp[j], km[j]);
  if (!ok) {
    cJSON_Delete(o);
    return NULL;
  }
  return o;
}

int gd_stiffness_json_mesh(const gd_case *c, const gd_mesh *m, char **json, gd_error *err) {
  if (json) *json = NULL;
  if (!c || !m || !json)
    GD_FAIL(err, GD_EINVAL, "gd_stiffness_json: NULL case, mesh or text pointer");
  gd_geometry g;
  gd_iso6336 iso;
  int rc = gd_geometry_compute(c, &g, err);
  if (rc != GD_OK) return rc;
  /* ISO 6336-1 at the mean drive torque's tangential force at the reference circle */
  double ft = (c->drive.mean_torque + c->drive.floating_torque) / g.gear[0].reference_radius;
  rc = gd_iso6336_compute(c, &g, ft, &iso, err);
  if (rc != GD_OK) return rc;
  return gdi_json_text(stiffness_tree(c, &g, m, &iso), json, "stiffness", err);
}

int gd_stiffness_json(const gd_case *c, char **json, gd_error *err) {
  if (json) *json = NULL;
  if (!c || !json) GD_FAIL(err, GD_EINVAL, "gd_stiffness_json: NULL case or text pointer");
  gd_geometry g;
  int rc = gd_geometry_compute(c, &g, err);
  if (rc != GD_OK) return rc;
  gd_error e = gdi_error_child(err);
  gd_mesh *m = gd_mesh_create(c, &g, &e);
  if (!m) GD_FAIL(err, e.code ? e.code : GD_EINVAL, "%s", e.msg);
  rc = gd_stiffness_json_mesh(c, m, json, err);
  gd_mesh_free(m);
  return rc;
}
