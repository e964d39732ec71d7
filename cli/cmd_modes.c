/* SPDX-License-Identifier: GPL-3.0-or-later */
/* cmd_modes.c: "geardyn modes": natural frequencies, dominant DOFs, damped eigenvalues, the
   mesh mode and the speeds at which the mesh frequency and its harmonics meet it, as JSON
   (gd_modes_json) or as a table read from that JSON */
#include <cjson/cJSON.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

/* the least mesh strain share of the other modes that gd_modes_json lists with their
   critical speeds (mesh_coupled_modes), for the table's heading */
static const double coupled_share = 0.10;

static const cJSON *item(const cJSON *o, const char *key) {
  return cJSON_GetObjectItemCaseSensitive(o, key);
}

static void print_table(const gd_case *c, const cJSON *root) {
  int mm = (int)cli_json_number(root, "mesh_mode") - 1;
  printf("modes of %s (undamped, non-gyroscopic, mean k_m, contact)\n\n",
         c->source[0] ? c->source : "the built-in case");
  printf("  %2s %14s %12s  %-15s %-17s %19s  %s\n", "#", "omega [rad/s]", "f [Hz]",
         "damped Re [1/s]", "damped Im [rad/s]", "mesh strain share %",
         "dominant DOFs (kinetic-energy share)");
  int j = 0;
  const cJSON *md;
  cJSON_ArrayForEach(md, item(root, "modes")) {
    const cJSON *dm = item(md, "damped");
    double omega = cli_json_number(md, "omega_rad_s");
    printf("  %2d %14.6g %12.6g  %-15.6g %-17.6g %19.1f ", j + 1, omega,
           cli_json_number(md, "frequency_hz"), cli_json_number(dm, "real"),
           cli_json_number(dm, "imag"), 100.0 * cli_json_number(md, "mesh_strain_share"));
    const cJSON *d;
    cJSON_ArrayForEach(d, item(md, "dominant")) {
      printf(" %s %.0f%%", item(d, "dof")->valuestring, 100.0 * cli_json_number(d, "share"));
    }
    printf("%s%s\n", omega == 0.0 ? "  (free rotation)" : "", j == mm ? "  <- mesh mode" : "");
    j++;
  }
  printf("\n  mesh mode: mode %d, %.6g Hz (the largest share of its strain energy in the mesh)\n",
         mm + 1, cli_json_number(root, "mesh_mode_frequency_hz"));
  printf("  speeds at which h x the mesh frequency z1 n1 (z1 = %d) meets it:\n", c->gear1.teeth);
  printf("  %4s %14s %14s %14s %14s\n", "h", "gear1 [Hz]", "gear1 [rpm]", "gear2 [Hz]",
         "gear2 [rpm]");
  const cJSON *cs;
  cJSON_ArrayForEach(cs, item(root, "critical_speeds")) {
    printf("  %4d %14.6g %14.6g %14.6g %14.6g\n", (int)cli_json_number(cs, "harmonic"),
           cli_json_number(cs, "gear1_speed_hz"), cli_json_number(cs, "gear1_speed_rpm"),
           cli_json_number(cs, "gear2_speed_hz"), cli_json_number(cs, "gear2_speed_rpm"));
  }
  bool any = false;
  const cJSON *cm;
  cJSON_ArrayForEach(cm, item(root, "mesh_coupled_modes")) {
    if (!any)
      printf("\n  other modes with %.0f %% or more of their strain energy in the mesh, and the "
             "gear 1 speeds [rpm] at which h = 1, 2, 3 x the mesh frequency meets them:\n",
             100.0 * coupled_share);
    any = true;
    printf("  mode %2d, %10.6g Hz, %4.1f %%:", (int)cli_json_number(cm, "mode"),
           cli_json_number(cm, "frequency_hz"), 100.0 * cli_json_number(cm, "mesh_strain_share"));
    const cJSON *rpm;
    cJSON_ArrayForEach(rpm, item(cm, "gear1_speed_rpm")) {
      printf(" %14.6g", rpm->valuedouble);
    }
    putchar('\n');
  }
}

int cmd_modes(int argc, char **argv) {
  bool json = false;
  gd_case *c = NULL;
  int status = cli_case_command("modes", argc, argv, NULL, &json, &c);
  if (status != CLI_OK) return status == CLI_HELP_SHOWN ? CLI_OK : status;
  gd_error err = {0};
  err.warn = cli_warn;
  char *text = NULL;
  int rc = gd_modes_json(c, &text, &err);
  if (rc != GD_OK) {
    cli_error("%s", err.msg);
    /* a mesh table that cannot be read is a bad case: refused (modes writes nothing) */
    status = rc == GD_EIO ? CLI_USAGE : cli_exit_status(rc);
  } else if (json) {
    fputs(text, stdout);
  } else {
    cJSON *root = cJSON_Parse(text);
    if (root) {
      print_table(c, root);
    } else {
      cli_error("modes: out of memory");
      status = CLI_FAIL;
    }
    cJSON_Delete(root);
  }
  gd_free(text);
  free(c);
  return status;
}
