/* SPDX-License-Identifier: GPL-3.0-or-later */
/* cmd_stiffness.c: `geardyn stiffness`: the mesh-stiffness table, its summary and ISO 6336 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cJSON.h>

#include "cli.h"

/* a number for CSV: NaN as "nan" (component unknown), inf as "inf" (not compliant) */
static void csv_num(FILE *f, double v) {
  if (isnan(v)) fputs(",nan", f);
  else if (isinf(v)) fputs(",inf", f);
  else fprintf(f, ",%.17g", v);
}

/* the table per position, atomically: temp file in the same directory, then rename */
static int write_csv(const gd_mesh *m, const char *path) {
  size_t len = strlen(path) + 32;
  char *tmp = malloc(len);
  if (!tmp) return GD_ENOMEM;
  snprintf(tmp, len, "%s.tmp.%ld", path, (long)getpid());
  FILE *f = fopen(tmp, "w");
  if (!f) {
    cli_error("stiffness: %s: cannot write: %s", path, strerror(errno));
    free(tmp);
    return GD_EIO;
  }
  int np = gd_mesh_pairs(m);
  /* the first two columns make it a valid mesh.table file (doc/mesh-stiffness.md §3) */
  fputs("theta1[rad],k[N/m]", f);
  for (int j = 0; j < np; j++) fprintf(f, ",pair%d_k[N/m]", j + 1);
  fputs(",k_bending[N/m],k_shear[N/m],k_axial[N/m],k_hertz[N/m],k_fillet[N/m],"
        "pairs_in_contact[-],contact_length[m]\n", f);
  for (size_t i = 0; i < gd_mesh_positions(m); i++) {
    gd_mesh_sample s;
    gd_mesh_sample_at(m, i, &s);
    fprintf(f, "%.17g,%.17g", s.theta1, s.k);
    for (int j = 0; j < np; j++) csv_num(f, s.pair_k[j]);
    csv_num(f, s.k_bending);
    csv_num(f, s.k_shear);
    csv_num(f, s.k_axial);
    csv_num(f, s.k_hertz);
    csv_num(f, s.k_fillet);
    fprintf(f, ",%d,%.17g\n", s.pairs_in_contact, s.contact_length);
  }
  int bad = ferror(f) | (fflush(f) != 0) | (fsync(fileno(f)) != 0);
  bad |= fclose(f) != 0;
  if (bad || rename(tmp, path) != 0) {
    cli_error("stiffness: %s: cannot write: %s", path, errno ? strerror(errno) : "write error");
    remove(tmp);
    free(tmp);
    return GD_EIO;
  }
  free(tmp);
  return GD_OK;
}

/* refuse an -o FILE that cannot be a file before any work: empty, a directory, or a parent
   that is missing or not a directory (the message names FILE and says what is allowed) */
static int check_output(const char *path) {
  struct stat st;
  if (!path[0]) return cli_usage_error("stiffness", "-o: expected a FILE.csv, got an empty name");
  if (stat(path, &st) == 0 && S_ISDIR(st.st_mode)) {
    cli_error("stiffness: %s: is a directory; -o takes the name of a CSV file", path);
    return CLI_USAGE;
  }
  size_t n = strlen(path);
  char *dir = malloc(n + 2);
  if (!dir) {
    cli_error("stiffness: out of memory");
    return CLI_FAIL;
  }
  memcpy(dir, path, n + 1);
  char *slash = strrchr(dir, '/');
  if (!slash) snprintf(dir, n + 2, ".");
  else if (slash == dir) dir[1] = '\0';
  else *slash = '\0';
  int rc = CLI_OK;
  if (stat(dir, &st) != 0) {
    cli_error("stiffness: %s: cannot write: directory %s: %s", path, dir, strerror(errno));
    rc = CLI_USAGE;
  } else if (!S_ISDIR(st.st_mode)) {
    cli_error("stiffness: %s: cannot write: %s is not a directory", path, dir);
    rc = CLI_USAGE;
  }
  free(dir);
  return rc;
}

/* the summary of gd_stiffness_json's object j, and a coarse view of the table of m */
static void print_summary(const gd_case *c, const cJSON *j, const gd_mesh *m) {
  const cJSON *iso = cJSON_GetObjectItemCaseSensitive(j, "iso6336");
  const cJSON *cl = cJSON_GetObjectItemCaseSensitive(j, "contact_line_length");
  printf("mesh stiffness of %s\n", c->source[0] ? c->source : "the built-in case");
  printf("  model %s, root %s, fillet foundation %s, %d slices, %zu positions, scale %g\n\n",
         cJSON_GetObjectItemCaseSensitive(j, "model")->valuestring,
         cJSON_GetObjectItemCaseSensitive(j, "root_model")->valuestring,
         cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(j, "fillet_foundation")) ? "on" : "off",
         (int)cli_json_number(j, "slices"), (size_t)cli_json_number(j, "positions"),
         cli_json_number(j, "stiffness_scale"));
  printf("  %-34s %14.6e N/m\n", "k_min", cli_json_number(j, "k_min_n_per_m"));
  printf("  %-34s %14.6e N/m\n", "k_mean", cli_json_number(j, "k_mean_n_per_m"));
  printf("  %-34s %14.6e N/m\n", "k_max", cli_json_number(j, "k_max_n_per_m"));
  printf("  %-34s %14.6f\n", "transverse contact ratio",
         cli_json_number(j, "transverse_contact_ratio"));
  printf("  %-34s %14.6f\n", "overlap ratio", cli_json_number(j, "overlap_ratio"));
  printf("  %-34s %14.4f / %.4f / %.4f mm\n", "contact line min / mean / max",
         cli_json_number(cl, "min_m") * 1e3, cli_json_number(cl, "mean_m") * 1e3,
         cli_json_number(cl, "max_m") * 1e3);
  printf("\n  ISO 6336-1 method B at %.4g N/mm (mean drive torque at the reference circle)\n",
         cli_json_number(iso, "tangential_load_per_width_n_per_mm"));
  printf("  %-34s %14.5f N/(mm um)\n", "c'_th", cli_json_number(iso, "c_prime_th_n_per_mm_um"));
  printf("  %-34s %14.5f N/(mm um)\n", "c'", cli_json_number(iso, "c_prime_n_per_mm_um"));
  printf("  %-34s %14.5f N/(mm um)  -> %.4e N/m\n", "c_gamma_alpha",
         cli_json_number(iso, "c_gamma_alpha_n_per_mm_um"),
         cli_json_number(iso, "mean_mesh_stiffness_n_per_m"));
  printf("  %-34s %14.5f N/(mm um)\n", "c_gamma_beta",
         cli_json_number(iso, "c_gamma_beta_n_per_mm_um"));
  printf("  %-34s %14.5f N/(mm um)  -> %.4e N/m (factor %.4f)\n", "c_gamma_alpha, light load",
         cli_json_number(iso, "c_gamma_alpha_light_n_per_mm_um"),
         cli_json_number(iso, "mean_mesh_stiffness_light_n_per_m"),
         cli_json_number(iso, "light_load_factor"));
  /* a coarse view of the period: 16 rows */
  size_t n = gd_mesh_positions(m), every = n >= 16 ? n / 16 : 1;
  printf("\n  %12s %14s %6s %12s\n", "theta1[rad]", "k[N/m]", "pairs", "line[mm]");
  for (size_t i = 0; i < n; i += every) {
    gd_mesh_sample s;
    gd_mesh_sample_at(m, i, &s);
    printf("  %12.6f %14.6e %6d %12.4f\n", s.theta1, s.k, s.pairs_in_contact,
           s.contact_length * 1e3);
  }
}

int cmd_stiffness(int argc, char **argv) {
  const char *out = NULL;
  const cli_opt own[] = {{"--output", "-o", NULL, &out, NULL, "FILE.csv"},
                         {NULL, NULL, NULL, NULL, NULL, NULL}};
  bool json = false;
  gd_case *c = NULL;
  int status = cli_case_command("stiffness", argc, argv, own, &json, &c);
  if (status != CLI_OK) return status == CLI_HELP_SHOWN ? CLI_OK : status;
  status = out ? check_output(out) : CLI_OK; /* refused before any work */
  gd_mesh *m = NULL;
  gd_geometry g;
  char *text = NULL;
  gd_error err = {0};
  err.warn = cli_warn;
  if (status == CLI_OK) {
    int rc = gd_geometry_compute(c, &g, &err);
    if (!rc) {
      m = gd_mesh_create(c, &g, &err);
      rc = m ? GD_OK : err.code;
    }
    if (!rc) rc = gd_stiffness_json_mesh(c, m, &text, &err);
    if (rc) {
      cli_error("%s", err.msg);
      /* a table file that cannot be read is a bad case too: refused before work */
      status = rc == GD_EIO ? CLI_USAGE : cli_exit_status(rc);
    }
  }
  if (status == CLI_OK && out && write_csv(m, out) != GD_OK) status = CLI_FAIL;
  if (status == CLI_OK) {
    cJSON *j = json ? NULL : cJSON_Parse(text);
    if (json) fputs(text, stdout);
    else if (j) print_summary(c, j, m);
    else status = CLI_FAIL;
    cJSON_Delete(j);
  }
  gd_free(text);
  gd_mesh_free(m);
  free(c);
  return status;
}
