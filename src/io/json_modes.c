/* SPDX-License-Identifier: GPL-3.0-or-later */
/* json_modes.c: gd_modes_json, the modes of a case as `geardyn modes --json` prints them:
   natural frequencies, dominant DOFs, damped eigenvalues, the mesh mode and the speeds at
   which the mesh frequency and its harmonics meet it */
#include <math.h>
#include <stdbool.h>

#include "gd_internal.h"
#include "geardyn/gd_json.h"
#include "geardyn/gd_model.h"
#include "json_text.h"

enum { MAX_DOMINANT = 4 };
/* a DOF is dominant when it holds at least this share of the mode's kinetic energy */
static const double dominant_share = 0.05;

/* indices of the dominant DOFs of a mode, by decreasing share; returns their count */
static int dominant(const gd_mode *md, int idx[MAX_DOMINANT]) {
  int n = 0;
  int taken[GD_NDOF] = {0};
  while (n < MAX_DOMINANT) {
    int best = -1;
    for (int i = 0; i < GD_NDOF; i++)
      if (!taken[i] && (best < 0 || md->energy_share[i] > md->energy_share[best])) best = i;
    if (best < 0 || (n > 0 && md->energy_share[best] < dominant_share)) break;
    taken[best] = 1;
    idx[n++] = best;
  }
  return n;
}

/* the harmonics h of the mesh frequency z1 n1 whose crossing of the mesh mode is listed */
enum { HARMONICS = 3 };

/* gear speeds (Hz, rev/s) at which harmonic h of the mesh frequency z1 n1 equals f:
   n1 = f / (h z1), n2 = n1 z1 / z2 */
typedef struct critical_speed {
  int harmonic;
  double gear1_hz, gear2_hz;
} critical_speed;

static void critical_speeds(const gd_case *c, double f, critical_speed out[HARMONICS]) {
  for (int h = 1; h <= HARMONICS; h++) {
    critical_speed *cs = &out[h - 1];
    cs->harmonic = h;
    cs->gear1_hz = f / ((double)h * (double)c->gear1.teeth);
    cs->gear2_hz = cs->gear1_hz * (double)c->gear1.teeth / (double)c->gear2.teeth;
  }
}

/* a mode other than the mesh mode whose mesh strain share reaches this is listed with its
   critical speeds too: it is excited by the mesh as well (e.g. a coupled torsion-bearing mode
   of a pair on stiff bearings, with a quarter of its strain in the mesh) */
static const double coupled_share = 0.10;

static bool mesh_coupled(const gd_mode *modes, int j, int mm) {
  return j != mm && modes[j].omega > 0.0 && modes[j].mesh_strain_share >= coupled_share;
}

/* the mesh mode and the speeds of its crossings */
static bool add_mesh_mode(cJSON *root, const gd_case *c, const gd_mode *modes, int mm) {
  critical_speed cs[HARMONICS];
  critical_speeds(c, modes[mm].frequency_hz, cs);
  bool ok = cJSON_AddNumberToObject(root, "mesh_mode", mm + 1) != NULL;
  ok = ok && cJSON_AddNumberToObject(root, "mesh_mode_frequency_hz", modes[mm].frequency_hz);
  cJSON *crit = ok ? cJSON_AddArrayToObject(root, "critical_speeds") : NULL;
  ok = crit != NULL;
  for (int h = 0; ok && h < HARMONICS; h++) {
    cJSON *o = cJSON_CreateObject();
    ok = o && cJSON_AddItemToArray(crit, o);
    ok = ok && cJSON_AddNumberToObject(o, "harmonic", cs[h].harmonic);
    ok = ok && cJSON_AddNumberToObject(o, "gear1_speed_hz", cs[h].gear1_hz);
    ok = ok && cJSON_AddNumberToObject(o, "gear1_speed_rpm", 60.0 * cs[h].gear1_hz);
    ok = ok && cJSON_AddNumberToObject(o, "gear2_speed_hz", cs[h].gear2_hz);
    ok = ok && cJSON_AddNumberToObject(o, "gear2_speed_rpm", 60.0 * cs[h].gear2_hz);
  }
  return ok;
}

/* the other modes the mesh excites, with the gear-1 speeds of their crossings */
static bool add_coupled(cJSON *root, const gd_case *c, const gd_mode *modes, int mm) {
  cJSON *cpl = cJSON_AddArrayToObject(root, "mesh_coupled_modes");
  bool ok = cpl != NULL;
  for (int j = 0; ok && j < GD_NDOF; j++) {
    if (!mesh_coupled(modes, j, mm)) continue;
    critical_speed cj[HARMONICS];
    critical_speeds(c, modes[j].frequency_hz, cj);
    cJSON *o = cJSON_CreateObject();
    ok = o && cJSON_AddItemToArray(cpl, o);
    ok = ok && cJSON_AddNumberToObject(o, "mode", j + 1);
    ok = ok && cJSON_AddNumberToObject(o, "frequency_hz", modes[j].frequency_hz);
    ok = ok && cJSON_AddNumberToObject(o, "mesh_strain_share", modes[j].mesh_strain_share);
    cJSON *sp = ok ? cJSON_AddArrayToObject(o, "gear1_speed_rpm") : NULL;
    ok = sp != NULL;
    for (int h = 0; ok && h < HARMONICS; h++) {
      cJSON *x = cJSON_CreateNumber(60.0 * cj[h].gear1_hz);
      ok = x && cJSON_AddItemToArray(sp, x);
    }
  }
  return ok;
}

/* every mode: frequency, mesh strain share, dominant DOFs, damped eigenvalue (when found) */
static bool add_modes(cJSON *root, const gd_mode *modes) {
  cJSON *arr = cJSON_AddArrayToObject(root, "modes");
  bool ok = arr != NULL;
  for (int j = 0; ok && j < GD_NDOF; j++) {
    const gd_mode *md = &modes[j];
    cJSON *o = cJSON_CreateObject();
    ok = o && cJSON_AddItemToArray(arr, o);
    ok = ok && cJSON_AddNumberToObject(o, "omega_rad_s", md->omega);
    ok = ok && cJSON_AddNumberToObject(o, "frequency_hz", md->frequency_hz);
    ok = ok && cJSON_AddNumberToObject(o, "mesh_strain_share", md->mesh_strain_share);
    cJSON *dom = ok ? cJSON_AddArrayToObject(o, "dominant") : NULL;
    ok = dom != NULL;
    int idx[MAX_DOMINANT];
    int nd = dominant(md, idx);
    for (int k = 0; ok && k < nd; k++) {
      cJSON *d = cJSON_CreateObject();
      ok = d && cJSON_AddItemToArray(dom, d);
      ok = ok && cJSON_AddStringToObject(d, "dof", gd_dof_name(idx[k]));
      ok = ok && cJSON_AddNumberToObject(d, "share", md->energy_share[idx[k]]);
    }
    if (ok && isfinite(md->damped_real)) {
      cJSON *dm = cJSON_AddObjectToObject(o, "damped");
      ok = dm && cJSON_AddNumberToObject(dm, "real", md->damped_real);
      ok = ok && cJSON_AddNumberToObject(dm, "imag", md->damped_imag);
    }
  }
  return ok;
}

int gd_modes_json(const gd_case *c, char **json, gd_error *err) {
  if (json) *json = NULL;
  if (!c || !json) GD_FAIL(err, GD_EINVAL, "gd_modes_json: NULL case or text pointer");
  gd_error e = gdi_error_child(err);
  gd_model *m = gd_model_create(c, &e);
  if (!m) GD_FAIL(err, e.code ? e.code : GD_EINVAL, "%s", e.msg);
  gd_mode modes[GD_NDOF];
  int rc = gd_model_modes(m, modes, err);
  gd_model_free(m);
  if (rc != GD_OK) return rc;
  int mm = gd_modes_mesh_mode(modes);
  cJSON *root = cJSON_CreateObject();
  bool ok = root && add_mesh_mode(root, c, modes, mm) && add_coupled(root, c, modes, mm) &&
            add_modes(root, modes);
  if (!ok) {
    cJSON_Delete(root);
    root = NULL;
  }
  return gdi_json_text(root, json, "modes", err);
}
