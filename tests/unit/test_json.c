/* SPDX-License-Identifier: GPL-3.0-or-later */
/* test_json.c: the results as JSON text (gd_json.h): each text parses, ends in one newline
   and has the keys the program prints; where the program is built, its --json output is the
   same text to the byte; gd_case_json and gd_analysis_json are what their writers write;
   gd_analyze_series on an OUTDIR's arrays gives what gd_analyze(OUTDIR) gives, field by field
   and in its JSON text, with and without the run's status; bad arguments are refused with a
   message naming what is wrong */
#define _POSIX_C_SOURCE 200809L
#include <cjson/cJSON.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <geardyn/geardyn.h>

#include "gd_test.h"
#include "gd_test_tmpdir.h"

/* text parsed (NULL if it is not one JSON value followed by a single newline) */
static cJSON *parse_text(const char *text) {
  if (!text) return NULL;
  size_t n = strlen(text);
  if (n < 2 || text[n - 1] != '\n' || text[n - 2] == '\n') return NULL;
  const char *end = NULL;
  cJSON *j = cJSON_ParseWithOpts(text, &end, 0);
  if (j && strcmp(end, "\n") != 0) {
    cJSON_Delete(j);
    return NULL;
  }
  return j;
}

/* every key of keys (NULL-terminated, "a/b" for a nested one) is in j */
static int has_keys(const cJSON *j, const char *const *keys) {
  int ok = 1;
  for (const char *const *k = keys; *k; k++) {
    char path[128];
    snprintf(path, sizeof path, "%s", *k);
    const cJSON *o = j;
    for (char *part = strtok(path, "/"); part && o; part = strtok(NULL, "/"))
      o = cJSON_GetObjectItemCaseSensitive(o, part);
    if (!o) {
      fprintf(stderr, "missing key %s\n", *k);
      ok = 0;
    }
  }
  return ok;
}

/* the program's stdout for args (malloc'd), or NULL when the program is not built */
static char *program_output(const char *args) {
  const char *bin = GD_BINARY_DIR "/geardyn";
  if (access(bin, X_OK) != 0) return NULL;
  char cmd[1024];
  snprintf(cmd, sizeof cmd, "cd '%s' && '%s' %s 2>/dev/null", GD_SOURCE_DIR, bin, args);
  FILE *p = popen(cmd, "r");
  if (!p) return NULL;
  size_t cap = 1 << 16, n = 0;
  char *buf = malloc(cap);
  size_t got;
  while (buf && (got = fread(buf + n, 1, cap - n - 1, p)) > 0) {
    n += got;
    if (cap - n < 2) {
      char *nb = realloc(buf, cap *= 2);
      if (!nb) free(buf);
      buf = nb;
    }
  }
  if (pclose(p) != 0 || !buf) {
    free(buf);
    return NULL;
  }
  buf[n] = '\0';
  return buf;
}

/* the case of examples/NAME.yaml as the program loads it (source as given, relative) */
static void load_example(gd_case *c, const char *name) {
  char path[256];
  snprintf(path, sizeof path, "examples/%s.yaml", name);
  gd_error err = {0};
  gd_case_default(c);
  char cwd[4096];
  GD_CHECK(getcwd(cwd, sizeof cwd) != NULL);
  GD_CHECK(chdir(GD_SOURCE_DIR) == 0);
  GD_CHECK_STATUS(gd_case_load(c, path, &err), GD_OK);
  GD_CHECK(chdir(cwd) == 0);
}

typedef int (*json_fn)(const gd_case *c, char **json, gd_error *err);

/* fn's text for the example parses, has keys, and is the program's `command --json` */
static void check_command(const char *command, json_fn fn, const char *example,
                          const char *const *keys) {
  gd_case c;
  load_example(&c, example);
  char *text = NULL;
  gd_error err = {0};
  GD_CHECK_STATUS(fn(&c, &text, &err), GD_OK);
  cJSON *j = parse_text(text);
  GD_CHECK(j != NULL);
  GD_CHECK(j && has_keys(j, keys));
  cJSON_Delete(j);
  char args[256];
  snprintf(args, sizeof args, "%s examples/%s.yaml --json", command, example);
  char *cli = program_output(args);
  if (cli) {
    GD_CHECK(text && strcmp(cli, text) == 0);
    free(cli);
  } else {
    printf("note: %s: no program built, its --json output not compared\n", command);
  }
  gd_free(text);
}

static void check_commands(void) {
  static const char *const geometry_keys[] = {
      "geardyn_version", "case", "normal_module_m", "helix_angle_rad", "helix_angle_deg",
      "center_distance_m", "transverse_contact_ratio", "mesh_frequency_hz", "mesh_period_s",
      "gear1/teeth", "gear1/base_radius_m", "gear1/polar_inertia_kg_m2",
      "gear1/initial_speed_rad_s", "gear2/undercut", NULL};
  static const char *const stiffness_keys[] = {
      "model", "root_model", "positions", "pairs", "k_mean_n_per_m", "mesh_angle_period_deg",
      "iso6336/c_gamma_alpha_n_per_mm_um", "iso6336/mean_mesh_stiffness_n_per_m",
      "contact_line_length/mean_m", "component_mean/hertz_n_per_m", NULL};
  static const char *const modes_keys[] = {"mesh_mode", "mesh_mode_frequency_hz",
                                           "critical_speeds", "mesh_coupled_modes", "modes",
                                           NULL};
  check_command("geometry", gd_geometry_json, "cobem2023", geometry_keys);
  check_command("geometry", gd_geometry_json, "cobem2023-backlash-paperfit", geometry_keys);
  check_command("stiffness", gd_stiffness_json, "cobem2023", stiffness_keys);
  check_command("modes", gd_modes_json, "cobem2023-backlash", modes_keys);

  /* the mode objects: 12, each with its frequency and dominant DOFs */
  gd_case c;
  gd_case_default(&c);
  char *text = NULL;
  gd_error err = {0};
  GD_CHECK_STATUS(gd_modes_json(&c, &text, &err), GD_OK);
  cJSON *j = parse_text(text);
  const cJSON *modes = cJSON_GetObjectItemCaseSensitive(j, "modes");
  GD_CHECK_EQ_INT(cJSON_GetArraySize(modes), GD_NDOF);
  static const char *const mode_keys[] = {"omega_rad_s", "frequency_hz", "mesh_strain_share",
                                          "dominant", NULL};
  GD_CHECK(modes && has_keys(modes->child, mode_keys));
  cJSON_Delete(j);
  gd_free(text);

  /* the built-in case has no source: "case" is null */
  GD_CHECK_STATUS(gd_geometry_json(&c, &text, &err), GD_OK);
  j = parse_text(text);
  GD_CHECK(cJSON_IsNull(cJSON_GetObjectItemCaseSensitive(j, "case")));
  cJSON_Delete(j);
  gd_free(text);
}

/* gd_case_json is what gd_case_write_json writes */
static void check_case_json(void) {
  gd_case c;
  load_example(&c, "cobem2023-backlash");
  char *text = NULL, *buf = NULL;
  size_t len = 0;
  gd_error err = {0};
  GD_CHECK_STATUS(gd_case_json(&c, &text, &err), GD_OK);
  FILE *f = open_memstream(&buf, &len);
  GD_CHECK(f != NULL);
  if (f) {
    GD_CHECK_STATUS(gd_case_write_json(&c, f, &err), GD_OK);
    fclose(f);
  }
  GD_CHECK(text && buf && strcmp(text, buf) == 0);
  cJSON *j = parse_text(text);
  static const char *const keys[] = {"preset", "pair/backlash", "solver/duration",
                                     "drive/initial_speed_hz", "load/law", NULL};
  GD_CHECK(j && has_keys(j, keys));
  cJSON_Delete(j);
  free(buf);
  gd_free(text);
}

/* a and b: the same analysis (the JSON text covers every reported number to the bit) */
static void same_analysis(const gd_analysis *a, const gd_analysis *b) {
  GD_CHECK(strcmp(a->regime, b->regime) == 0);
  GD_CHECK(strcmp(a->reason, b->reason) == 0);
  GD_CHECK(strcmp(a->run_status, b->run_status) == 0);
  GD_CHECK(strcmp(a->strobe, b->strobe) == 0);
  GD_CHECK_EQ_INT(a->partial, b->partial);
  GD_CHECK(memcmp(&a->window_from, &b->window_from, sizeof(double)) == 0);
  GD_CHECK(memcmp(&a->window_to, &b->window_to, sizeof(double)) == 0);
  GD_CHECK(memcmp(&a->mesh_frequency, &b->mesh_frequency, sizeof(double)) == 0);
  GD_CHECK(memcmp(&a->strobe_period, &b->strobe_period, sizeof(double)) == 0);
  GD_CHECK_EQ_INT(a->period, b->period);
  GD_CHECK_EQ_INT(a->period_max, b->period_max);
  GD_CHECK_EQ_INT(a->poincare_samples, b->poincare_samples);
  GD_CHECK(memcmp(&a->zero_one.K, &b->zero_one.K, sizeof(double)) == 0);
  GD_CHECK(memcmp(&a->impacts, &b->impacts, sizeof a->impacts) == 0);
  GD_CHECK_EQ_INT(a->n_peaks, b->n_peaks);
  for (size_t k = 0; k < a->n_peaks && k < GD_ANALYSIS_MAX_PEAKS; k++) {
    GD_CHECK(memcmp(&a->peaks[k].frequency, &b->peaks[k].frequency, sizeof(double)) == 0);
    GD_CHECK(memcmp(&a->peaks[k].amplitude, &b->peaks[k].amplitude, sizeof(double)) == 0);
    GD_CHECK(strcmp(a->peaks[k].label, b->peaks[k].label) == 0);
  }
  GD_CHECK_EQ_INT(a->n_order_peaks, b->n_order_peaks);
  GD_CHECK_EQ_INT(a->lyapunov_done, b->lyapunov_done);
  GD_CHECK(memcmp(&a->lyapunov.largest, &b->lyapunov.largest, sizeof(double)) == 0);
  GD_CHECK_EQ_INT(a->lyapunov_running.n, b->lyapunov_running.n);
  GD_CHECK(memcmp(a->lyapunov_running.estimate, b->lyapunov_running.estimate,
                  sizeof a->lyapunov_running.estimate) == 0);
  GD_CHECK_EQ_INT(a->fatigue.present, b->fatigue.present);
  GD_CHECK(memcmp(&a->fatigue.del, &b->fatigue.del, sizeof(double)) == 0);
  GD_CHECK(memcmp(a->fatigue.force.time_s, b->fatigue.force.time_s,
                  sizeof a->fatigue.force.time_s) == 0);
  char *ja = NULL, *jb = NULL;
  gd_error err = {0};
  GD_CHECK_STATUS(gd_analysis_json(a, &ja, &err), GD_OK);
  GD_CHECK_STATUS(gd_analysis_json(b, &jb, &err), GD_OK);
  GD_CHECK(ja && jb && strcmp(ja, jb) == 0);
  gd_free(ja);
  gd_free(jb);
}

/* a short run of the backlash case into an OUTDIR, analysed from the files and from the
   arrays read back from them */
static void check_analyze_series(void) {
  char dir[64];
  if (!gd_test_make_tmpdir(dir, sizeof dir, "json")) {
    GD_CHECK(!"mkdtemp failed");
    return;
  }
  char outdir[sizeof dir + 8];
  snprintf(outdir, sizeof outdir, "%s/run", dir);
  gd_case c;
  load_example(&c, "cobem2023-backlash");
  gd_error err = {0};
  GD_CHECK_STATUS(gd_case_set(&c, "solver.duration=0.4", &err), GD_OK);
  gd_run_opts ro = {0};
  ro.outdir = outdir;
  gd_run_result rr;
  int rc = gd_run(&c, &ro, &rr, &err);
  GD_CHECK_STATUS(rc, GD_OK);
  if (rc != GD_OK) {
    fprintf(stderr, "gd_run: %s\n", err.msg);
    return;
  }
  gd_analyze_opts o;
  gd_analyze_opts_default(&o);
  o.lyapunov_max_s = 0.05;
  o.write_json = true;
  gd_analysis *a = malloc(sizeof *a), *b = malloc(sizeof *b);
  gd_case stored;
  gd_series ts = {0}, pc = {0};
  GD_CHECK(a && b);
  if (!a || !b) goto out;
  GD_CHECK_STATUS(gd_analyze(outdir, &o, a, &err), GD_OK);
  gd_case_default(&stored);
  GD_CHECK_STATUS(gd_outdir_case(outdir, &stored, &err), GD_OK);
  GD_CHECK_STATUS(gd_series_read(outdir, "timeseries", &ts, &err), GD_OK);
  GD_CHECK_STATUS(gd_series_read(outdir, "poincare", &pc, &err), GD_OK);
  GD_CHECK_STATUS(gd_analyze_series(&stored, &ts, &pc, "complete", &o, b, &err), GD_OK);
  GD_CHECK(strcmp(b->run_status, "complete") == 0 && !b->partial);
  GD_CHECK(a->lyapunov_done && a->fatigue.present && a->poincare_samples > 0);
  same_analysis(a, b);

  /* gd_analyze_spectra: the same window and peaks, and the bins they were picked from */
  gd_spectrum sp = {0}, so = {0};
  GD_CHECK_STATUS(gd_analyze_spectra(outdir, &o, b, &sp, &so, &err), GD_OK);
  GD_CHECK(b->window_from == a->window_from && b->window_to == a->window_to);
  GD_CHECK(b->resolution_hz == a->resolution_hz && b->spectrum_segments == 1);
  GD_CHECK(sp.amp && so.amp && sp.df == a->resolution_hz && so.df == a->order_resolution);
  GD_CHECK_EQ_INT(b->n_peaks, a->n_peaks);
  GD_CHECK_EQ_INT(b->n_order_peaks, a->n_order_peaks);
  gd_peak pk[GD_ANALYSIS_MAX_PEAKS];
  size_t npk = gd_spectrum_peaks(&sp, 1e-3, pk, GD_ANALYSIS_MAX_PEAKS);
  GD_CHECK_EQ_INT(npk, a->n_peaks);
  for (size_t k = 0; k < npk && k < a->n_peaks; k++)
    GD_CHECK(pk[k].frequency == a->peaks[k].frequency && pk[k].amplitude == a->peaks[k].amplitude &&
             strcmp(b->peaks[k].label, a->peaks[k].label) == 0);
  npk = gd_spectrum_peaks(&so, 1e-3, pk, GD_ANALYSIS_MAX_PEAKS);
  GD_CHECK_EQ_INT(npk, a->n_order_peaks);
  for (size_t k = 0; k < npk && k < a->n_order_peaks; k++)
    GD_CHECK(pk[k].frequency == a->order_peaks[k].frequency);
  gd_spectrum_free(&sp);
  gd_spectrum_free(&so);

  /* gd_analysis_json is analysis.json, which gd_analyze wrote */
  char path[sizeof outdir + 32], *file = NULL, *text = NULL;
  snprintf(path, sizeof path, "%s/analysis.json", outdir);
  GD_CHECK_STATUS(gd_fs_read_file(path, &file, NULL, &err), GD_OK);
  GD_CHECK_STATUS(gd_analysis_json(a, &text, &err), GD_OK);
  GD_CHECK(file && text && strcmp(file, text) == 0);
  free(file);
  gd_free(text);

  /* without summary.json (a run that did not finish) and without a status: the same */
  snprintf(path, sizeof path, "%s/summary.json", outdir);
  GD_CHECK(remove(path) == 0);
  o.lyapunov = false;
  o.write_json = false;
  GD_CHECK_STATUS(gd_analyze(outdir, &o, a, &err), GD_OK);
  GD_CHECK_STATUS(gd_analyze_series(&stored, &ts, &pc, NULL, &o, b, &err), GD_OK);
  GD_CHECK(b->partial && b->run_status[0] == '\0');
  same_analysis(a, b);

  /* refusals, each naming what is wrong */
  GD_CHECK_STATUS(gd_analyze_series(&stored, &ts, &pc, "finished", &o, b, &err), GD_EINVAL);
  GD_CHECK(strstr(err.msg, "run_status 'finished'") != NULL);
  GD_CHECK_STATUS(gd_analyze_series(NULL, &ts, &pc, "complete", &o, b, &err), GD_EINVAL);
  GD_CHECK(strstr(err.msg, "NULL case") != NULL);
  int thx1 = 0;
  while (thx1 < GD_COLUMNS && strcmp(gd_column_name(thx1), "thx1") != 0) thx1++;
  GD_CHECK(thx1 < GD_COLUMNS);
  double *saved = ts.col[thx1];
  ts.col[thx1] = NULL;
  GD_CHECK_STATUS(gd_analyze_series(&stored, &ts, &pc, "complete", &o, b, &err), GD_EINVAL);
  GD_CHECK(strstr(err.msg, "no column thx1") != NULL);
  ts.col[thx1] = saved;
  o.observable = "speed";
  GD_CHECK_STATUS(gd_analyze_series(&stored, &ts, &pc, "complete", &o, b, &err), GD_EINVAL);
  GD_CHECK(strstr(err.msg, "unknown observable 'speed'") != NULL);
out:
  gd_series_free(&ts);
  gd_series_free(&pc);
  free(a);
  free(b);
  gd_fs_remove_tree(dir, NULL);
}

/* the paper-fit pair made autonomous, as tests/cli/test_continue.sh continues it */
static void paperfit_autonomous(gd_case *c) {
  gd_error err = {0};
  load_example(c, "cobem2023-backlash-paperfit");
  GD_CHECK_STATUS(gd_case_set(c, "load.law=constant", &err), GD_OK);
  GD_CHECK_STATUS(gd_case_set(c, "drive.floating_torque=0", &err), GD_OK);
  GD_CHECK_STATUS(gd_case_set(c, "mesh.ste_amplitude=0", &err), GD_OK);
  GD_CHECK_STATUS(gd_case_set(c, "solver.transitions=locate", &err), GD_OK);
}

static const char *const paperfit_sets =
    "examples/cobem2023-backlash-paperfit.yaml --set load.law=constant --set "
    "drive.floating_torque=0 --set mesh.ste_amplitude=0 --set solver.transitions=locate";

/* a text parsed with one key removed (the wall time, which no two runs share) */
static cJSON *parse_without(const char *text, const char *key) {
  cJSON *j = parse_text(text);
  cJSON_DeleteItemFromObjectCaseSensitive(j, key);
  return j;
}

/* the rows of an orbit, counted */
static int sample_count(void *ctx, const gd_state *s) {
  (void)s;
  (*(int *)ctx)++;
  return 0;
}

static void check_orbit(void) {
  gd_case c;
  paperfit_autonomous(&c);
  gd_orbit_case_opts o;
  gd_orbit_case_opts_default(&o);
  GD_CHECK_EQ_INT(o.periods, 1);
  int rows = 0;
  o.sample = sample_count;
  o.sample_ctx = &rows;
  gd_orbit_case_result *r = malloc(sizeof *r);
  char *text = NULL;
  gd_error err = {0};
  GD_CHECK_STATUS(gd_orbit_case(&c, &o, r, &text, &err), GD_OK);
  GD_CHECK(r->converged && r->measured && strcmp(r->status, "converged") == 0);
  GD_CHECK(rows > 10);
  cJSON *j = parse_text(text);
  static const char *const keys[] = {
      "period", "mean_speed", "multipliers", "trivial_multipliers", "max_abs_multiplier",
      "stable", "dynamic_factor", "dte_rms", "h_min", "h_max", "p_min", "p_max",
      "contact_loss_fraction", "impacts_per_period", "double_sided", "residual", "iterations",
      "status", NULL};
  GD_CHECK(j && has_keys(j, keys));
  const cJSON *per = cJSON_GetObjectItemCaseSensitive(j, "period");
  GD_CHECK(cJSON_IsNumber(per) && per->valuedouble == r->measures.period);
  cJSON_Delete(j);
  char args[512];
  snprintf(args, sizeof args, "orbit %s --periods 2 --json", paperfit_sets);
  char *cli = program_output(args);
  o.periods = 2;
  o.sample = NULL;
  char *two = NULL;
  GD_CHECK_STATUS(gd_orbit_case_json(&c, &o, &two, &err), GD_OK);
  if (cli) GD_CHECK(two && strcmp(cli, two) == 0);
  free(cli);
  gd_free(two);
  gd_free(text);

  /* refused: a relay load (naming the key), periods out of range, a NULL case */
  gd_case relay;
  load_example(&relay, "cobem2023");
  text = (char *)"untouched";
  GD_CHECK_STATUS(gd_orbit_case(&relay, NULL, r, &text, &err), GD_ERANGE);
  GD_CHECK(text == NULL && strstr(err.msg, "load.law") != NULL);
  o.periods = 1001;
  GD_CHECK_STATUS(gd_orbit_case_json(&c, &o, &text, &err), GD_EINVAL);
  GD_CHECK(strstr(err.msg, "periods") != NULL);
  GD_CHECK_STATUS(gd_orbit_case_json(NULL, NULL, &text, &err), GD_EINVAL);
  GD_CHECK_STATUS(gd_orbit_case_json(&c, NULL, NULL, &err), GD_EINVAL);
  /* a stop flag raised before the shooting: interrupted, nothing shot */
  volatile sig_atomic_t stop = 1;
  gd_orbit_case_opts_default(&o);
  o.stop = &stop;
  GD_CHECK_STATUS(gd_orbit_case(&c, &o, r, &text, &err), GD_EINTERRUPT);
  GD_CHECK(!r->converged && strcmp(r->status, "no convergence") == 0);
  gd_free(text);
  free(r);
}

/* what the point callback of check_continue sees; it raises stop after stop_after points */
typedef struct points_seen {
  int n, stop_after, started;
  volatile sig_atomic_t stop;
  char rows[8192];
} points_seen;

static int on_start(void *ctx, gd_error *err) {
  (void)err;
  ((points_seen *)ctx)->started++;
  return GD_OK;
}

static int on_point(void *ctx, const gd_continue_case_point *p, gd_error *err) {
  (void)err;
  points_seen *ps = ctx;
  ps->n++;
  if (p->index != ps->n || !p->orbit || !p->measures) return GD_EINVAL;
  size_t len = strlen(ps->rows);
  snprintf(ps->rows + len, sizeof ps->rows - len, "%s", p->csv_row);
  if (ps->stop_after && ps->n == ps->stop_after) ps->stop = 1;
  return GD_OK;
}

static void check_continue(void) {
  gd_case c;
  paperfit_autonomous(&c);
  gd_continue_case_opts o;
  gd_continue_case_opts_default(&o);
  GD_CHECK_EQ_INT(o.max_points, 1000);
  o.max_points = 5;
  o.step = 0.1;
  points_seen ps;
  memset(&ps, 0, sizeof ps);
  o.start = on_start;
  o.point = on_point;
  o.ctx = &ps;
  gd_continue_case_result res;
  char *json = NULL, *csv = NULL;
  gd_error err = {0};
  const char *key = "drive.initial_speed_hz";
  GD_CHECK_STATUS(gd_continue_case_check(&c, key, 22, 30, &o, &err), GD_OK);
  GD_CHECK_STATUS(gd_continue_case(&c, key, 22, 30, &o, &res, &json, &csv, &err), GD_OK);
  GD_CHECK(strcmp(res.status, "max_points") == 0 && res.points == 5);
  GD_CHECK(strstr(res.reason, "max_points (5) reached") != NULL);
  GD_CHECK_EQ_INT(ps.started, 1);
  GD_CHECK_EQ_INT(ps.n, 5);
  /* branch.csv: the header and the rows the callback saw */
  const char *nl = csv ? strchr(csv, '\n') : NULL;
  GD_CHECK(nl && strncmp(csv, "param,arclength,mean_speed,stable,", 34) == 0);
  GD_CHECK(nl && strcmp(nl + 1, ps.rows) == 0);
  cJSON *j = parse_text(json);
  static const char *const keys[] = {
      "param", "from", "to", "periods", "points", "stable_points", "folds", "period_doublings",
      "neimark_sacker", "grazings", "newton_iterations", "flows_with_sensitivity", "flows",
      "wall_time", "status", "reason", "case/pair/backlash", NULL};
  GD_CHECK(j && has_keys(j, keys));
  cJSON_Delete(j);
  /* the program's branch of the same arguments: the same texts but for the wall time */
  char dir[64];
  if (gd_test_make_tmpdir(dir, sizeof dir, "json_continue")) {
    char args[1024];
    snprintf(args, sizeof args, "continue %s --param %s --from 22 --to 30 --max-points 5 "
             "--step 0.1 -q --json -o %s/b", paperfit_sets, key, dir);
    char *cli = program_output(args);
    if (cli) {
      cJSON *a = parse_without(cli, "wall_time"), *b = parse_without(json, "wall_time");
      GD_CHECK(a && b && cJSON_Compare(a, b, 1));
      cJSON_Delete(a);
      cJSON_Delete(b);
      char path[128], *file = NULL;
      snprintf(path, sizeof path, "%s/b/branch.csv", dir);
      GD_CHECK_STATUS(gd_fs_read_file(path, &file, NULL, &err), GD_OK);
      GD_CHECK(file && strcmp(file, csv) == 0);
      free(file);
      free(cli);
    }
    gd_fs_remove_tree(dir, NULL);
  }
  gd_free(json);
  gd_free(csv);

  /* stopped after 3 points: interrupted, the 3 points kept in both texts */
  memset(&ps, 0, sizeof ps);
  ps.stop_after = 3;
  o.stop = &ps.stop;
  o.max_points = 0; /* the default */
  GD_CHECK_STATUS(gd_continue_case(&c, key, 22, 30, &o, &res, &json, &csv, &err),
                  GD_EINTERRUPT);
  GD_CHECK(strcmp(res.status, "interrupted") == 0 && res.points == 3);
  GD_CHECK(strcmp(res.reason, "interrupted after 3 points") == 0);
  j = parse_text(json);
  const cJSON *st = cJSON_GetObjectItemCaseSensitive(j, "status");
  GD_CHECK(cJSON_IsString(st) && strcmp(st->valuestring, "interrupted") == 0);
  cJSON_Delete(j);
  int lines = 0;
  for (const char *q = csv; q && *q; q++) lines += *q == '\n';
  GD_CHECK_EQ_INT(lines, 4);
  gd_free(json);
  gd_free(csv);

  /* refusals before any work, each naming what is wrong; no texts */
  gd_continue_case_opts_default(&o);
  json = (char *)"untouched";
  GD_CHECK_STATUS(gd_continue_case(&c, "load.law", 1, 2, &o, &res, &json, NULL, &err),
                  GD_EINVAL);
  GD_CHECK(json == NULL && strstr(err.msg, "load.law: not a numeric case key") != NULL);
  GD_CHECK_STATUS(gd_continue_case_check(&c, NULL, 22, 30, &o, &err), GD_EINVAL);
  GD_CHECK_STATUS(gd_continue_case_check(&c, key, 22, 22, &o, &err), GD_EINVAL);
  GD_CHECK(strstr(err.msg, "must differ") != NULL);
  GD_CHECK_STATUS(gd_continue_case_check(&c, key, 22, GD_NAN, &o, &err), GD_EINVAL);
  GD_CHECK(strstr(err.msg, "finite") != NULL);
  o.step = 9;
  GD_CHECK_STATUS(gd_continue_case_check(&c, key, 22, 30, &o, &err), GD_EINVAL);
  GD_CHECK(strstr(err.msg, "step") != NULL);
  o.step = 0;
  o.max_points = 1;
  GD_CHECK_STATUS(gd_continue_case_check(&c, key, 22, 30, &o, &err), GD_EINVAL);
  GD_CHECK(strstr(err.msg, "max_points") != NULL);
  o.max_points = 0;
  o.periods = -1;
  GD_CHECK_STATUS(gd_continue_case_check(&c, key, 22, 30, &o, &err), GD_EINVAL);
  GD_CHECK(strstr(err.msg, "periods") != NULL);
  o.periods = 0;
  GD_CHECK(gd_continue_case_check(&c, key, -5, 30, &o, &err) != GD_OK);
  GD_CHECK(strstr(err.msg, "from -5") != NULL && strstr(err.msg, key) != NULL);
  gd_case relay;
  load_example(&relay, "cobem2023");
  GD_CHECK_STATUS(gd_continue_case_check(&relay, key, 22, 30, &o, &err), GD_ERANGE);
  GD_CHECK(strstr(err.msg, "load.law") != NULL);
}

/* bad arguments: refused with a message, *json NULL */
static void check_refusals(void) {
  gd_case c;
  gd_case_default(&c);
  char *text = (char *)"untouched";
  gd_error err = {0};
  GD_CHECK_STATUS(gd_geometry_json(NULL, &text, &err), GD_EINVAL);
  GD_CHECK(text == NULL && strstr(err.msg, "gd_geometry_json") != NULL);
  GD_CHECK_STATUS(gd_stiffness_json(&c, NULL, &err), GD_EINVAL);
  GD_CHECK(strstr(err.msg, "gd_stiffness_json") != NULL);
  GD_CHECK_STATUS(gd_stiffness_json_mesh(&c, NULL, &text, &err), GD_EINVAL);
  GD_CHECK_STATUS(gd_modes_json(NULL, &text, &err), GD_EINVAL);
  GD_CHECK_STATUS(gd_case_json(NULL, &text, &err), GD_EINVAL);
  GD_CHECK_STATUS(gd_analysis_json(NULL, &text, &err), GD_EINVAL);
  /* a case the geometry refuses: its message, no text */
  c.gear1.teeth = 3;
  text = (char *)"untouched";
  int rc = gd_geometry_json(&c, &text, &err);
  GD_CHECK(rc != GD_OK && text == NULL && err.msg[0] != '\0');
  rc = gd_modes_json(&c, &text, &err);
  GD_CHECK(rc != GD_OK && text == NULL && err.msg[0] != '\0');
  gd_free(NULL);
}

int main(void) {
  check_commands();
  check_case_json();
  check_analyze_series();
  check_refusals();
  check_orbit();
  check_continue();
  return gd_test_summary();
}
