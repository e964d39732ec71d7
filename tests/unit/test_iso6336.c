/* SPDX-License-Identifier: GPL-3.0-or-later */
/* test_iso6336.c: ISO 6336-1 Method B against ISO/TR 6336-30 example 1
   (doc/mesh-stiffness.md §4) */
#include <math.h>
#include <stdio.h>

#include "gd_internal.h"
#include "gd_test.h"

/* ISO/TR 6336-30 example 1. The TR's tip diameters are the nominal d + 2 m_n (1 + x)
   (159.6601 and 872.3548 mm) rounded to 0.01 mm: 159.66 and 872.35 mm; with them eps_alpha
   = 1.549090 and c_gamma_alpha, c_gamma_beta match the published decimals. The tip
   shortening k = x1 + x2 - (a_w - a)/m_n = 0.00093 implied by a_w = 500 mm would give
   eps_alpha = 1.54803 and c_gamma_alpha = 17.4530 instead (doc/mesh-stiffness.md). */
static void tr_case(gd_case *c) {
  gd_case_default(c);
  c->pair.normal_module = 8e-3;
  c->pair.normal_pressure_angle_deg = 20;
  c->pair.helix_angle_deg = 15.8;
  c->pair.face_width = 0.1;
  c->pair.center_distance = 0.5;
  c->gear1.teeth = 17;
  c->gear2.teeth = 103;
  c->gear1.profile_shift = 0.145;
  c->gear2.profile_shift = 0;
  c->gear1.dedendum_coef = c->gear2.dedendum_coef = 1.4; /* rack type D: h_fP = 1.4 m_n */
  c->gear1.tip_radius_coef = c->gear2.tip_radius_coef = 0.39;
  c->gear1.tip_diameter = 0.15966;
  c->gear2.tip_diameter = 0.87235;
  c->gear1.bore_radius = 0.02;
  c->gear2.bore_radius = 0.1;
  c->material.youngs_modulus = 206e9;
}

static void test_tr_example1(void) {
  gd_case c;
  tr_case(&c);
  gd_geometry g;
  gd_error err = {0};
  int rc = gd_geometry_compute(&c, &g, &err);
  GD_CHECK_STATUS(rc, GD_OK);
  if (rc) {
    fprintf(stderr, "geometry: %s\n", err.msg);
    return;
  }
  /* published values are rounded to the last decimal: half a unit of it is the tolerance */
  GD_CHECK_CLOSE(g.gear[0].virtual_teeth, 18.905, 0, 0.0005);
  GD_CHECK_CLOSE(g.gear[1].virtual_teeth, 114.543, 0, 0.0005);
  double ft = 2.0 * 9000.0 / (2.0 * g.gear[0].reference_radius);
  GD_CHECK_CLOSE(ft, 127352, 0, 0.5);
  gd_iso6336 iso;
  GD_CHECK_STATUS(gd_iso6336_compute(&c, &g, ft, &iso, &err), GD_OK);
  printf("eps_alpha %.6f q' %.8f c'_th %.6f c' %.6f c_ga %.6f c_gb %.6f\n",
         g.transverse_contact_ratio, iso.q_prime, iso.c_prime_th, iso.c_prime,
         iso.c_gamma_alpha, iso.c_gamma_beta);
  GD_CHECK_CLOSE(iso.c_prime_th, 17.85584, 0, 0.000005);
  GD_CHECK_CLOSE(iso.c_prime, 12.37047, 0, 0.000005);
  GD_CHECK_CLOSE(iso.c_gamma_alpha, 17.46485, 0, 0.000005);
  GD_CHECK_CLOSE(iso.c_gamma_beta, 14.84512, 0, 0.000005);
  /* 1273 N/mm: no light-load reduction */
  GD_CHECK_CLOSE(iso.light_load_factor, 1.0, 0, 0);
  GD_CHECK_CLOSE(iso.mean_mesh_stiffness, iso.c_gamma_alpha * 100 * 1e6, 1e-15, 0);

  /* the nominal tip diameters give eps_alpha 1.54934 and a c_gamma_alpha 0.013 % high:
     the comparison above does depend on the tip diameters */
  c.gear1.tip_diameter = c.gear2.tip_diameter = GD_AUTO;
  GD_CHECK_STATUS(gd_geometry_compute(&c, &g, NULL), GD_OK);
  GD_CHECK_CLOSE(g.transverse_contact_ratio, 1.54934, 0, 0.000005);
  gd_iso6336_compute(&c, &g, ft, &iso, NULL);
  GD_CHECK(fabs(iso.c_gamma_alpha - 17.46485) > 0.001);
}

/* light load, the 0.9 factor below eps_alpha 1.2, C_B and E_R, for the seed pair */
static void test_factors(void) {
  gd_case c;
  gd_case_default(&c);
  gd_geometry g;
  GD_CHECK_STATUS(gd_geometry_compute(&c, &g, NULL), GD_OK);
  gd_iso6336 iso;
  double ft = 52.5 / g.gear[0].reference_radius; /* mean drive torque at the reference circle */
  GD_CHECK_STATUS(gd_iso6336_compute(&c, &g, ft, &iso, NULL), GD_OK);
  /* q' written out for x = 0 */
  double q = 0.04723 + 0.15551 / g.gear[0].virtual_teeth + 0.25791 / g.gear[1].virtual_teeth;
  GD_CHECK_CLOSE(iso.q_prime, q, 1e-15, 0);
  /* h_fP = 1.25 m_n: C_B = 0.975 */
  GD_CHECK_CLOSE(iso.c_prime, iso.c_prime_th * 0.8 * 0.975 * cos(15 * M_PI / 180), 1e-14, 0);
  GD_CHECK_CLOSE(iso.tangential_load_per_width, ft / 100.0, 1e-15, 0);
  GD_CHECK_CLOSE(iso.light_load_factor, pow(ft / 100.0 / 100.0, 0.25), 1e-15, 0);
  GD_CHECK(iso.light_load_factor < 1);
  GD_CHECK_CLOSE(iso.c_gamma_alpha_light, iso.c_gamma_alpha * iso.light_load_factor, 1e-15, 0);
  printf("seed pair: c_gamma_alpha %.5f N/(mm um), k %.4e N/m (light load %.4e N/m)\n",
         iso.c_gamma_alpha, iso.mean_mesh_stiffness, iso.mean_mesh_stiffness_light);
  /* E_R scales c' linearly */
  gd_iso6336 iso2;
  c.material.youngs_modulus = 103e9;
  gd_iso6336_compute(&c, &g, ft, &iso2, NULL);
  GD_CHECK_CLOSE(iso2.c_prime, 0.5 * iso.c_prime, 1e-14, 0);
  /* the 0.9 factor: a geometry with eps_alpha < 1.2 (set by hand; only the factor matters) */
  gd_geometry g2 = g;
  g2.transverse_contact_ratio = 1.1;
  gd_iso6336_compute(&c, &g2, ft, &iso2, NULL);
  GD_CHECK_CLOSE(iso2.c_gamma_alpha, iso2.c_prime * (0.75 * 1.1 + 0.25) * 0.9, 1e-15, 0);
  GD_CHECK_STATUS(gd_iso6336_compute(&c, &g, -1.0, &iso2, NULL), GD_ERANGE);
}

int main(void) {
  test_tr_example1();
  test_factors();
  return gd_test_summary();
}
