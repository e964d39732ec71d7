/* SPDX-License-Identifier: GPL-3.0-or-later */
/* case_write.c: the case written out through the schema's key table: a complete YAML case file
   (gd_case_write_yaml) and one JSON object (gd_case_write_json, cJSON) */
#define _POSIX_C_SOURCE 200809L

#include <cjson/cJSON.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "case_schema.h"
#include "geardyn/gd_json.h"
#include "json_text.h"

/* the YAML text of one key's value */
static void value_text(const gd_case *c, const gdi_keydef *k, char *buf, size_t n) {
  switch (k->type) {
    case K_DOUBLE:
    case K_AUTO: {
      double v = *(const double *)gdi_case_cfield(c, k);
      if (gd_is_auto(v))
        snprintf(buf, n, "auto");
      else
        gdi_fmt_exact(buf, n, v);
      return;
    }
    case K_INT:
      snprintf(buf, n, "%d", *(const int *)gdi_case_cfield(c, k));
      return;
    case K_ULONG:
      snprintf(buf, n, "%lu", *(const unsigned long *)gdi_case_cfield(c, k));
      return;
    case K_BOOL:
      snprintf(buf, n, "%s", *(const bool *)gdi_case_cfield(c, k) ? "true" : "false");
      return;
    case K_ENUM: {
      int v = *(const int *)gdi_case_cfield(c, k), nw = 0;
      while (k->words[nw]) nw++;
      snprintf(buf, n, "%s", (v >= 0 && v < nw) ? k->words[v] : "?");
      return;
    }
    case K_PATH: {
      /* double-quoted YAML string with escapes */
      const char *s = gdi_case_cfield(c, k);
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

static const char *reason_of(const char *key, gd_preset p);

/* every key of c in file order, section by section (a blank line before each section when
   commented); with commented, each key's line carries the reason of its value in c's preset */
static void write_keys(const gd_case *c, FILE *out, bool commented) {
  char text[GD_PATH_MAX * 4 + 8], line[GD_PATH_MAX * 4 + 80];
  const char *prev = "";
  size_t prevlen = 0;
  for (size_t i = 0; i < gdi_case_nkeys; i++) {
    const gdi_keydef *k = &gdi_case_keys[i];
    const char *dot = strchr(k->name, '.');
    size_t slen = (size_t)(dot - k->name);
    if (slen != prevlen || strncmp(prev, k->name, slen) != 0) {
      fprintf(out, "%s%.*s:\n", commented ? "\n" : "", (int)slen, k->name);
      prev = k->name;
      prevlen = slen;
    }
    value_text(c, k, text, sizeof text);
    snprintf(line, sizeof line, "  %s: %s", dot + 1, text);
    const char *why = commented ? reason_of(k->name, c->preset) : NULL;
    if (why)
      fprintf(out, "%-36s # %s\n", line, why);
    else
      fprintf(out, "%s\n", line);
  }
}

int gd_case_write_yaml(const gd_case *c, FILE *out, gd_error *err) {
  if (!c || !out) GD_FAIL(err, GD_EINVAL, "gd_case_write_yaml: NULL argument");
  const char *preset = gd_preset_name(c->preset);
  if (!preset) GD_FAIL(err, GD_EINVAL, "gd_case_write_yaml: unknown preset %d", (int)c->preset);
  fprintf(out, "# geardyn %s case file (every key; see doc/case-file.md)\n", gd_version_string());
  fprintf(out, "preset: %s\n", preset);
  write_keys(c, out, false);
  if (ferror(out)) GD_FAIL(err, GD_EIO, "cannot write the case: %s", strerror(errno));
  return GD_OK;
}

int gd_case_json(const gd_case *c, char **json, gd_error *err) {
  if (json) *json = NULL;
  if (!c || !json) GD_FAIL(err, GD_EINVAL, "gd_case_json: NULL argument");
  const char *preset = gd_preset_name(c->preset);
  if (!preset) GD_FAIL(err, GD_EINVAL, "gd_case_json: unknown preset %d", (int)c->preset);
  cJSON *root = cJSON_CreateObject();
  cJSON *sec = NULL;
  const char *prev = "";
  size_t prevlen = 0;
  bool ok = root != NULL && cJSON_AddStringToObject(root, "preset", preset) != NULL;
  for (size_t i = 0; ok && i < gdi_case_nkeys; i++) {
    const gdi_keydef *k = &gdi_case_keys[i];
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
        double v = *(const double *)gdi_case_cfield(c, k);
        item = gd_is_auto(v) ? cJSON_AddStringToObject(sec, key, "auto")
                             : cJSON_AddNumberToObject(sec, key, v);
        break;
      }
      case K_INT:
        item = cJSON_AddNumberToObject(sec, key, *(const int *)gdi_case_cfield(c, k));
        break;
      case K_ULONG:
        item = cJSON_AddNumberToObject(sec, key, (double)*(const unsigned long *)gdi_case_cfield(c, k));
        break;
      case K_BOOL:
        item = cJSON_AddBoolToObject(sec, key, *(const bool *)gdi_case_cfield(c, k));
        break;
      case K_ENUM: {
        char w[64];
        value_text(c, k, w, sizeof w);
        item = cJSON_AddStringToObject(sec, key, w);
        break;
      }
      case K_PATH:
        item = cJSON_AddStringToObject(sec, key, (const char *)gdi_case_cfield(c, k));
        break;
    }
    ok = item != NULL;
  }
  if (!ok) {
    cJSON_Delete(root);
    root = NULL;
  }
  return gdi_json_text(root, json, "cannot build the case JSON", err);
}

int gd_case_write_json(const gd_case *c, FILE *out, gd_error *err) {
  if (!c || !out) GD_FAIL(err, GD_EINVAL, "gd_case_write_json: NULL argument");
  char *text = NULL;
  int rc = gd_case_json(c, &text, err);
  if (rc != GD_OK) return rc;
  fputs(text, out);
  gd_free(text);
  if (ferror(out)) GD_FAIL(err, GD_EIO, "cannot write the case: %s", strerror(errno));
  return GD_OK;
}

/* ---------------------------------------------------------------------------------------- */
/* the commented case file of a preset (geardyn init)                                       */

/* the reason for each key's value in each preset: {key, paper, plain}; plain NULL = the
   paper's reason holds (doc/case-file.md, Presets, says the same at more length) */
static const struct {
  const char *key, *paper, *plain;
} reasons[] = {
    {"pair.normal_module", "paper: m_n = 7 mm", "m_n = 3 mm, a module of ISO 54's first series"},
    {"pair.normal_pressure_angle_deg", "not given; ISO 53 basic rack A",
     "ISO 53 basic rack: alpha_n = 20 deg"},
    {"pair.helix_angle_deg", "paper: beta = 15 deg", "spur (0); give beta for a helical pair"},
    {"pair.face_width", "paper: b = 100 mm", "b = 30 mm, 10 m_n"},
    {"pair.center_distance", "from the profile shifts (x = 0: standard 271.76 mm)",
     "from the profile shifts (x = 0: the standard a = m_n (z1 + z2) / 2)"},
    {"pair.backlash", "paper, first case: no backlash (total clearance 2b, m)",
     "0.15 mm total clearance: ISO/TR 10064-2's minimum (2/3)(0.06 + 0.0005 a + 0.03 m_n) mm "
     "at a = 150 mm, m_n = 3 mm"},
    {"pair.helix_hand", "not given; only the sign of the axial force depends on it",
     "only the sign of the axial force depends on it (none for spur)"},
    {"gear1.teeth", "paper: z1 = 54", "z1 = 25, the pinion (gear 1 drives)"},
    {"gear1.profile_shift", "not given; unshifted, so a_w is the standard distance",
     "unshifted (25 teeth are not undercut)"},
    {"gear1.addendum_coef", "ISO 53 rack A: ha* = 1.0", NULL},
    {"gear1.dedendum_coef", "ISO 53 rack A: hf* = 1.25 (tip clearance 0.25 m_n)", NULL},
    {"gear1.tip_radius_coef", "ISO 53 rack A: rack tip radius 0.38 m_n (full radius)", NULL},
    {"gear1.bore_radius", "assumed, about 0.4 r_f; used only by the fillet-foundation term",
     "auto: 0.4 r_f, inside the range of the fillet-foundation fit"},
    {"gear1.tip_diameter", "from the addendum: d_a = d + 2 m_n (ha* + x)", NULL},
    {"gear1.mass", "solid disc of diameter m_n z = 378 mm, 100 mm thick: sqrt(Ks/m1) = the "
     "paper's w_n", "auto: steel annulus from the bore to the reference radius, b thick"},
    {"gear1.polar_inertia", "the same disc, m r^2 / 2", "auto: the same annulus, m (r^2 + r_bore^2) / 2"},
    {"gear1.diametral_inertia", "the same disc, m (3 r^2 + b^2) / 12",
     "auto: the same annulus, m (3 (r^2 + r_bore^2) + b^2) / 12"},
    {"gear2.teeth", "paper: z2 = 21", "z2 = 75: ratio 3"},
    {"gear2.profile_shift", "not given; unshifted", "unshifted"},
    {"gear2.addendum_coef", "ISO 53 rack A", NULL},
    {"gear2.dedendum_coef", "ISO 53 rack A", NULL},
    {"gear2.tip_radius_coef", "ISO 53 rack A", NULL},
    {"gear2.bore_radius", "assumed, about 0.4 r_f; used only by the fillet-foundation term",
     "auto: 0.4 r_f, as gear 1"},
    {"gear2.tip_diameter", "from the addendum", NULL},
    {"gear2.mass", "solid disc of diameter m_n z = 147 mm, 100 mm thick",
     "auto: steel annulus, as gear 1"},
    {"gear2.polar_inertia", "the same disc, m r^2 / 2", "auto: the same annulus"},
    {"gear2.diametral_inertia", "the same disc, m (3 r^2 + b^2) / 12", "auto: the same annulus"},
    {"material.youngs_modulus", "206 GPa, the ISO 6336 reference steel", NULL},
    {"material.poisson_ratio", "steel", NULL},
    {"material.density", "steel, kg/m^3 (used by auto masses)", NULL},
    {"support1.k_y", "1e8 N/m: reproduces the paper's static offsets",
     "1e9 N/m: a rolling-element bearing of this size"},
    {"support1.k_z", "as k_y", "as k_y"},
    {"support1.k_x", "as k_y", "as k_y (axial)"},
    {"support1.c_y", "N s/m: the range the paper's velocities allow",
     "N s/m: about 2 % of critical, 2 sqrt(k_y m1), on the derived mass of gear 1"},
    {"support1.c_z", "as c_y", "as c_y"},
    {"support1.c_x", "as c_y", "as c_y"},
    {"support1.k_tilt", "N m/rad, assumed; of little influence",
     "N m/rad: k_y L^2 / 4, two bearings of k_y / 2 at a span L = 0.2 m"},
    {"support1.c_tilt", "N m s/rad, assumed; of little influence",
     "N m s/rad: about 2 % of critical on gear 1's diametral inertia"},
    {"support2.k_y", "as support1", "1e9 N/m, as support1"},
    {"support2.k_z", "as support1", "as k_y"},
    {"support2.k_x", "as support1", "as k_y (axial)"},
    {"support2.c_y", "as support1", "N s/m: about 2 % of critical on the derived mass of gear 2"},
    {"support2.c_z", "as support1", "as c_y"},
    {"support2.c_x", "as support1", "as c_y"},
    {"support2.k_tilt", "as support1", "as support1"},
    {"support2.c_tilt", "as support1",
     "N m s/rad: about 2 % of critical on gear 2's diametral inertia"},
    {"environment.gravity", "m/s^2 along -z; the paper's equations carry gravity terms",
     "m/s^2 along -z, standard gravity"},
    {"mesh.model", "paper: potential-energy method with slicing",
     "potential-energy method with slicing (doc/mesh-stiffness.md)"},
    {"mesh.root_model", "paper cites Ma et al. (2014): trochoidal fillet of the rack",
     "trochoidal fillet of the generating rack (Ma et al. 2014)"},
    {"mesh.slices", "slices across the face width; converged to well below 0.1 %",
     "slices across the face width: every slice of a spur pair is alike; enough for a helix"},
    {"mesh.positions", "table positions per mesh period", NULL},
    {"mesh.quadrature_points", "Gauss-Legendre points per integral segment", NULL},
    {"mesh.fillet_foundation", "the paper lists bending, shear, axial and Hertz terms only",
     "the gear body's compliance (Sainsot et al. 2004): without it k is far above ISO 6336's"},
    {"mesh.stiffness", "only for model constant (auto: the potential-energy mean)", NULL},
    {"mesh.table", "only for model table (CSV theta1[rad],k[N/m])", NULL},
    {"mesh.stiffness_scale", "no scaling (the paper-fit case uses 0.0704)", "no scaling"},
    {"mesh.damping_ratio", "the paper's equations have no mesh damping",
     "zeta_m = 0.05, within the 0.03-0.17 commonly quoted from Kasuba & Evans (1981)"},
    {"mesh.ste_mean", "paper: e_m = 10 um", "no static transmission error offset"},
    {"mesh.ste_amplitude", "paper: e_r = 1e-4 um", "no transmission error ripple"},
    {"mesh.ste_order", "e = e_m + e_r sin(theta_x1), as the paper's e(t)",
     "e = e_m + e_r sin(ste_order theta_x1), if an error is given"},
    {"mesh.position_angle_deg", "Psi: reproduces the paper's static offsets",
     "Psi = 0: the line of action's angle from the vertical (doc/theory.md §1)"},
    {"mesh.projection", "consistent mesh vector with beta_b (doc/theory.md §3)", NULL},
    {"drive.law", "paper: eq. (18), T1 = T_m + T_f (1 - cos omega t)",
     "eq. (18) with T_f = 0: a constant torque"},
    {"drive.mean_torque", "paper: T_m = 50 N m", "100 N m on the pinion"},
    {"drive.floating_torque", "paper: T_f = 2.5 N m", "a constant drive torque: no ripple"},
    {"drive.frequency", "paper: omega of the drive torque = w_n = 1065 rad/s",
     "no ripple, so no ripple frequency"},
    {"drive.ripple_order", "the ripple at the fixed frequency above, not tied to gear 1's angle",
     "no ripple"},
    {"drive.table", "only for law table (CSV t[s],T1[N*m])", NULL},
    {"drive.initial_speed_hz", "paper: gear 1 starts at 25 Hz", "auto: from initial_speed_rpm"},
    {"drive.initial_speed_rpm", "auto: from initial_speed_hz", "the pinion at 3000 rpm"},
    {"load.law", "paper: the speed-limiting relay", "constant: T2 = initial_torque"},
    {"load.initial_torque", "equilibrium with the drive at t = 0: 19.44 N m, as the paper",
     "auto: T1 r_b2 / r_b1, balancing the drive (300 N m)"},
    {"load.speed_limit_ratio", "paper: T2 steps up when the driven speed exceeds 1 % over its "
     "initial value", "relay only (ignored under law constant)"},
    {"load.torque_step_ratio", "paper: by 10 %", "relay only"},
    {"load.hysteresis_ratio", "paper: no hysteresis", "relay only"},
    {"load.sliding", "the relay on its threshold holds the equivalent torque (Filippov, "
     "doc/theory.md 6.1; chatter: the paper's literal law, switched on the step grid)",
     "relay without a band only"},
    {"load.kp", "pi only: the speed loop of 1 Hz, damping ratio 0.7", NULL},
    {"load.ki", "pi only: as kp", NULL},
    {"load.speed_target_ratio", "pi only: holds the initial driven speed", NULL},
    {"load.torque_min", "pi only: the torque's lower limit", NULL},
    {"load.torque_max", "pi only: twice T2(0)", NULL},
    {"load.k_quadratic", "quadratic only: T2(0) at the initial driven speed", NULL},
    {"solver.dt", "paper: 1e-5 s",
     "5e-6 s: 20 steps per period up to 10 kHz, above the pair's mesh mode"},
    {"solver.duration", "paper: 100 s without backlash",
     "1 s: 50 revolutions of the pinion, 1250 mesh periods; the damped transient has died out"},
    {"solver.transitions", "paper: a step that changes contact state is halved",
     "a contact change is located exactly"},
    {"solver.max_halvings", "down to dt / 2^8", NULL},
    {"solver.newton_tol", "force residual relative to the static mesh force", NULL},
    {"solver.initial_state", "the paper's start-up transient from rigid rolling",
     "static equilibrium under the mean load: no start-up transient"},
    {"output.every", "keep every 5th step: 20 kHz, resolves the mesh harmonics of 1350 Hz",
     "every 2nd step: 100 kHz, Nyquist 50 kHz, above the pair's modes"},
    {"output.steady_state_from", "half the duration", NULL},
    {"output.format", "timeseries.h5", NULL},
    {"output.compression", "shuffle + deflate: lossless, read by any HDF5 (h5py without plugins)", NULL},
    {"analysis.lyapunov_duration", "the steady-state window", NULL},
    {"analysis.lyapunov_separation", "m, initial and renormalised separation", NULL},
    {"analysis.lyapunov_interval", "1 ms between renormalisations (at most one drive period)",
     "1 ms between renormalisations"},
    {"analysis.seed", "fixed seed: the same input gives the same bits", NULL},
    {"analysis.strobe", "auto: the drive ripple's period, the paper's Poincaré section",
     "mesh: gear 1's angle at every tooth, the period of a constant-torque pair's excitation"},
    {"analysis.sn_exponent",
     "S-N exponent of the damage-equivalent mesh force: ISO 6336-6, tooth-root bending of "
     "case-hardened steel", NULL},
};

/* the reason for key in preset p, NULL if the table has none */
static const char *reason_of(const char *key, gd_preset p) {
  for (size_t i = 0; i < sizeof reasons / sizeof reasons[0]; i++)
    if (strcmp(reasons[i].key, key) == 0)
      return p == GD_PRESET_PLAIN && reasons[i].plain ? reasons[i].plain : reasons[i].paper;
  return NULL;
}

int gd_case_write_template(gd_preset p, FILE *out, gd_error *err) {
  if (!out) GD_FAIL(err, GD_EINVAL, "gd_case_write_template: NULL argument");
  const char *name = gd_preset_name(p);
  if (!name) GD_FAIL(err, GD_EINVAL, "gd_case_write_template: unknown preset %d", (int)p);
  gd_case *c = malloc(sizeof *c);
  if (!c) GD_FAIL(err, GD_ENOMEM, "gd_case_write_template: out of memory");
  gd_case_preset(c, p);
  fprintf(out,
          "# geardyn %s case file: every key of preset %s with the reason for its value\n"
          "# (geardyn init --preset %s). Change what your pair needs; a key left out takes the\n"
          "# preset's value. SI units, except keys named _deg, _hz, _rpm. Keys: doc/case-file.md.\n"
          "preset: %s\n",
          gd_version_string(), name, name, name);
  write_keys(c, out, true);
  free(c);
  if (ferror(out)) GD_FAIL(err, GD_EIO, "cannot write the case: %s", strerror(errno));
  return GD_OK;
}
