/* SPDX-License-Identifier: GPL-3.0-or-later */
/* cmd_geometry.c: "geardyn geometry": every derived geometric quantity, as JSON
   (gd_geometry_json) or as a table read from that JSON */
#include <cjson/cJSON.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

/* the unit of a key's suffix (the longest suffix first); "-" without one */
static const struct {
  const char *suffix, *unit;
} units[] = {{"_rad_s", "rad/s"}, {"_kg_m2", "kg m^2"}, {"_rad", "rad"}, {"_hz", "Hz"},
             {"_kg", "kg"},       {"_m", "m"},           {"_s", "s"}};

/* the key's quantity name into name (the key less its suffix) and the unit */
static const char *split_key(const char *key, char *name, size_t n) {
  size_t len = strlen(key);
  for (size_t i = 0; i < sizeof units / sizeof units[0]; i++) {
    size_t sl = strlen(units[i].suffix);
    if (len > sl && strcmp(key + len - sl, units[i].suffix) == 0) {
      snprintf(name, n, "%.*s", (int)(len - sl), key);
      return units[i].unit;
    }
  }
  snprintf(name, n, "%s", key);
  return "-";
}

/* one aligned line per quantity of obj: name, value, unit (an angle's _deg beside its _rad;
   the counts and flags as integers) */
static void print_rows(const cJSON *obj) {
  for (const cJSON *it = obj->child; it; it = it->next) {
    char name[96];
    size_t len = strlen(it->string);
    if (cJSON_IsObject(it) || cJSON_IsString(it) || cJSON_IsNull(it)) continue;
    if (len > 4 && strcmp(it->string + len - 4, "_deg") == 0) continue;
    if (cJSON_IsBool(it) || strcmp(it->string, "teeth") == 0) {
      printf("  %-28s %16d\n", it->string, cJSON_IsBool(it) ? cJSON_IsTrue(it) : it->valueint);
      continue;
    }
    const char *unit = split_key(it->string, name, sizeof name);
    if (strcmp(unit, "rad") == 0 && it->next) {
      printf("  %-28s %16.9g %-7s (%.6f deg)\n", name, it->valuedouble, unit,
             it->next->valuedouble);
    } else {
      printf("  %-28s %16.9g %s\n", name, it->valuedouble, unit);
    }
  }
}

static void print_table(const gd_case *c, const cJSON *root) {
  printf("geometry of %s\n\npair\n", c->source[0] ? c->source : "the built-in case");
  print_rows(root);
  for (int i = 0; i < 2; i++) {
    printf("\ngear%d%s\n", i + 1, i == 0 ? " (driving)" : " (driven)");
    print_rows(cJSON_GetObjectItemCaseSensitive(root, i == 0 ? "gear1" : "gear2"));
  }
}

int cmd_geometry(int argc, char **argv) {
  bool json = false;
  gd_case *c = NULL;
  int status = cli_case_command("geometry", argc, argv, NULL, &json, &c);
  if (status != CLI_OK) return status == CLI_HELP_SHOWN ? CLI_OK : status;
  gd_error err = {0};
  err.warn = cli_warn;
  char *text = NULL;
  int rc = gd_geometry_json(c, &text, &err);
  if (rc != GD_OK) {
    cli_error("%s", err.msg);
    status = cli_exit_status(rc);
  } else if (json) {
    fputs(text, stdout);
  } else {
    cJSON *root = cJSON_Parse(text);
    if (root) print_table(c, root);
    else status = cli_exit_status(GD_ENOMEM);
    if (!root) cli_error("geometry: out of memory");
    cJSON_Delete(root);
  }
  gd_free(text);
  free(c);
  return status;
}
