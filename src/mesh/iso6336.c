/* SPDX-License-Identifier: GPL-3.0-or-later */
/* iso6336.c: ISO 6336-1 Method B tooth stiffness c', c_gamma (doc/mesh-stiffness.md §4) */
#include <math.h>
#include <string.h>

#include "gd_internal.h"

/* ISO 6336-1:2006 eq. (8), coefficients C1..C9 of q' (mm um/N) */
static const double iso_c[9] = {0.04723, 0.15551, 0.25791, -0.00635, -0.11654,
                                -0.00193, -0.24188, 0.00529, 0.00182};

/* basic-rack factor of one gear: [1 + 0.5 (1.2 - h_fP/m_n)] [1 - 0.02 (20 deg - alpha_Pn)] */
static double basic_rack_factor(double hfp, double alpha_n_deg) {
  return (1.0 + 0.5 * (1.2 - hfp)) * (1.0 - 0.02 * (20.0 - alpha_n_deg));
}

int gd_iso6336_compute(const gd_case *c, const gd_geometry *g, double ft, gd_iso6336 *out,
                       gd_error *err) {
  if (!c || !g || !out) GD_FAIL(err, GD_EINVAL, "gd_iso6336_compute: NULL argument");
  if (!(ft >= 0) || !isfinite(ft))
    GD_FAIL(err, GD_ERANGE, "gd_iso6336_compute: tangential load must be >= 0 N, got %g", ft);
  memset(out, 0, sizeof *out);

  /* minimum flexibility q' of a tooth pair from the virtual tooth numbers and shifts */
  double zn1 = g->gear[0].virtual_teeth, zn2 = g->gear[1].virtual_teeth;
  double x1 = c->gear1.profile_shift, x2 = c->gear2.profile_shift;
  if (x1 < x2 || x1 + x2 < -0.5 || x1 + x2 > 2.0)
    gdi_warn(err,
             "ISO 6336-1 stiffness: profile shifts x1 = %g, x2 = %g are outside the range of "
             "its regression (x1 >= x2, -0.5 <= x1 + x2 <= 2)", x1, x2);
  const double *C = iso_c;
  out->q_prime = C[0] + C[1] / zn1 + C[2] / zn2 + C[3] * x1 + C[4] * x1 / zn1 + C[5] * x2 +
                 C[6] * x2 / zn2 + C[7] * x1 * x1 + C[8] * x2 * x2;
  out->c_prime_th = 1.0 / out->q_prime;

  /* single stiffness: C_M = 0.8 (solid discs), C_R = 1 (solid blanks), C_B mean of both
     gears' racks (h_fP = hf* m_n), E_R = E / 206000 N/mm^2 */
  double an_deg = c->pair.normal_pressure_angle_deg;
  double cb = 0.5 * (basic_rack_factor(c->gear1.dedendum_coef, an_deg) +
                     basic_rack_factor(c->gear2.dedendum_coef, an_deg));
  double er = c->material.youngs_modulus / 206000e6;
  out->c_prime = out->c_prime_th * 0.8 * 1.0 * cb * cos(g->helix_angle) * er;

  /* mesh stiffness: c_gamma_alpha = c' (0.75 eps_alpha + 0.25), x 0.9 below eps_alpha 1.2 */
  double ea = g->transverse_contact_ratio;
  double f_eps = (0.75 * ea + 0.25) * (ea < 1.2 ? 0.9 : 1.0);
  out->c_gamma_alpha = out->c_prime * f_eps;
  out->c_gamma_beta = 0.85 * out->c_gamma_alpha;

  /* light load: below F_t K_A / b = 100 N/mm, c' x (F_t K_A / b / 100)^0.25 (K_A = 1) */
  double b_mm = g->face_width * 1e3;
  out->tangential_load_per_width = ft / b_mm;
  out->light_load_factor = out->tangential_load_per_width < 100.0
                               ? pow(out->tangential_load_per_width / 100.0, 0.25)
                               : 1.0;
  out->c_prime_light = out->c_prime * out->light_load_factor;
  out->c_gamma_alpha_light = out->c_gamma_alpha * out->light_load_factor;

  /* per mesh: N/(mm um) x b (mm) = N/um, x 1e6 = N/m */
  out->mean_mesh_stiffness = out->c_gamma_alpha * b_mm * 1e6;
  out->mean_mesh_stiffness_light = out->c_gamma_alpha_light * b_mm * 1e6;
  return GD_OK;
}
