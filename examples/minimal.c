/* SPDX-License-Identifier: GPL-3.0-or-later */
/* minimal.c: a tour of the public API in the order a program uses it (doc/api.md follows it):
   the paper's case with 2 um backlash; the model; 0.05 s of motion; the state, the counters,
   an error and a warning; everything freed. It needs only libgeardyn_core:
     cc minimal.c $(pkg-config --cflags --libs --static geardyn-core) -o minimal
   (or geardyn instead of geardyn-core: the full library holds the same functions) */
#include <stdio.h>

#include <geardyn/geardyn.h>

/* the warning sink: one complete sentence per call, from any function given this gd_error */
static void print_warning(void *ctx, const char *message) {
  fprintf((FILE *)ctx, "warning: %s\n", message);
}

int main(void) {
  /* 1. the case: the built-in default is the paper's, then overrides as --set spells them;
     the error record is the caller's, zeroed, with the optional warning sink */
  gd_error err = {0};
  err.warn = print_warning;
  err.warn_ctx = stdout;
  gd_case c;
  gd_case_default(&c);
  if (gd_case_set(&c, "pair.backlash=2e-6", &err) != GD_OK) goto fail;
  if (gd_case_set(&c, "solver.duration=0.05", &err) != GD_OK) goto fail;
  printf("center distance: %s\n", GD_IS_AUTO(c.pair.center_distance) ? "auto" : "given");

  /* 2. a refused value: a status code and a message naming the key and what it allows; the
     case is left as it was */
  if (gd_case_set(&c, "mesh.slices=0", &err) != GD_OK)
    printf("refused (%s): %s\n", gd_status_name(err.code), err.msg);
  err.code = GD_OK;

  /* 3. the model: immutable (geometry, mesh-stiffness table, matrices), shareable between
     threads; it copies what it needs from the case */
  gd_model *m = gd_model_create(&c, &err);
  if (!m) goto fail;
  const gd_geometry *g = gd_model_geometry(m);
  double k_min, k_mean, k_max;
  gd_mesh_stats(gd_model_mesh(m), &k_min, &k_mean, &k_max);
  printf("a_w = %.6f m (derived), eps_gamma = %.4f\n", g->center_distance, g->total_contact_ratio);
  printf("k_m: %.4e .. %.4e N/m (mean %.4e)\n", k_min, k_max, k_mean);

  /* 4. a simulation: mutable, one thread at a time, the model outlives it; step to the end */
  gd_sim *s = gd_sim_create(m, &c.solver, &err);
  int rc = s ? GD_OK : err.code;
  while (rc == GD_OK && gd_sim_state(s)->t < c.solver.duration - 0.5 * c.solver.dt)
    rc = gd_sim_step(s, &err);
  if (rc == GD_OK) {
    const gd_state *st = gd_sim_state(s);
    printf("t = %.4f s: y1 = %.4e m, z1 = %.4e m, p = %.4e m, mesh force = %.2f N\n", st->t,
           st->q[GD_DOF_Y1], st->q[GD_DOF_Z1], st->p, st->mesh_force);
    gd_sim_stats stats;
    gd_sim_get_stats(s, &stats);
    printf("steps %llu, contact events %llu, Newton iterations %llu, load switches %llu\n",
           stats.steps, stats.events, stats.newton_iterations, stats.load_switches);
  }
  gd_sim_free(s);
  gd_model_free(m);
  if (rc != GD_OK) goto fail;

  /* 5. a warning: a time step too coarse for the drive period still builds the model, and
     the sink hears why the results would be poor */
  gd_case coarse = c;
  if (gd_case_set(&coarse, "mesh.model=constant", &err) != GD_OK ||
      gd_case_set(&coarse, "mesh.stiffness=4e9", &err) != GD_OK ||
      gd_case_set(&coarse, "solver.dt=5e-4", &err) != GD_OK)
    goto fail;
  gd_model *mc = gd_model_create(&coarse, &err);
  if (!mc) goto fail;
  gd_model_free(mc);
  return 0;
fail:
  fprintf(stderr, "minimal: %s: %s\n", gd_status_name(err.code), err.msg);
  return 1;
}
