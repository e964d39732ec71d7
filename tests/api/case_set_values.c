/* SPDX-License-Identifier: GPL-3.0-or-later */
/* case_set_values.c: gd_case_set of many values on every key, one line each: the status, the
   message and a hash of the whole case. Built twice, against libgeardyn_core (GD_TEST_CORE=1)
   and libgeardyn; compare_set_values.cmake checks that the two print the same text: every
   plain value gives the same case and message in both, and the core refuses every other */
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <geardyn/geardyn.h>

/* values of every kind: numbers, words, auto, the edges of YAML's plain scalars, paths */
static const char *const values[] = {
    "0", "1", "-1", "2.5", "1e-6", "2e-6", "+3", ".5", "-.5", "1.", "1e999", "-1e999", "1e-400",
    "0x10", "1_000", "007", "18446744073709551615", "18446744073709551616", "2147483648",
    "-1.7976931348623157e308", ".inf", "-.inf", ".nan", ".NaN", ".NAN", "auto", "Auto", "true",
    "True", "TRUE", "false", "yes", "no", "on", "null", "Null", "right", "left", "table",
    "constant", "locate", "halve", "static", "csv", "hdf5", "paper", "ma2014", "simple", "-",
    "--", "--x", "-x", "---", "---x", "...", "....", ".", "+", "/", "/tmp/k.csv", "k.csv",
    "a/b/c", "a.b", "_", "x_y", "1.0.0", "1e", "e1", "1e+", "-+1", "1-", "NaN", "inf", "",
    "'locate'", "\"2e-6\"", "a b", "x: 1", "[1]", "{a: 1}", "!!str 1", "&a 1", "*a", "1 # c",
    "#", "|", ">", "%x", "@x", "`x`", "?x", ",", "~"};

/* FNV-1a of bytes p[0..n) into h */
static uint64_t fnv(uint64_t h, const void *p, size_t n) {
  for (size_t i = 0; i < n; i++) h = (h ^ ((const unsigned char *)p)[i]) * 1099511628211u;
  return h;
}

/* a hash of every key's value (numbers bit for bit, the words' enums, the path) and of where
   each came from; field by field, since struct padding is indeterminate */
static uint64_t hash_case(const gd_case *c) {
  uint64_t h = 1469598103934665603u;
  for (size_t i = 0; i < gd_case_key_count(); i++) {
    double v;
    gd_error err = {0};
    if (gd_case_get_number(c, gd_case_key_name(i), &v, &err) == GD_OK) h = fnv(h, &v, sizeof v);
  }
  int words[] = {(int)c->pair.helix_hand,       (int)c->mesh.model,
                 (int)c->mesh.root_model,       (int)c->mesh.projection,
                 (int)c->solver.transitions,    (int)c->solver.initial_state,
                 (int)c->output.format};
  h = fnv(h, words, sizeof words);
  h = fnv(h, c->mesh.table, strlen(c->mesh.table));
  return fnv(h, c->line, sizeof c->line);
}

/* the core's rule for a plain value (src/core/case_set.c), restated as the specification */
static bool plain(const char *v) {
  if (strcmp(v, "-") == 0 || strncmp(v, "---", 3) == 0 || strncmp(v, "...", 3) == 0) return false;
  return strspn(v, "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.+-/") ==
         strlen(v);
}

int main(void) {
  for (size_t k = 0; k < gd_case_key_count(); k++) {
    for (size_t v = 0; v < sizeof values / sizeof values[0]; v++) {
      char a[256];
      snprintf(a, sizeof a, "%s=%s", gd_case_key_name(k), values[v]);
      gd_case c;
      gd_case_default(&c);
      gd_error err = {0};
      int rc = gd_case_set(&c, a, &err);
      bool core_refused = rc == GD_EINVAL && strstr(err.msg, "geardyn_core takes a plain");
      if (!plain(values[v])) {
#ifdef GD_TEST_CORE
        printf("%s\tnot plain, %s\n", a, core_refused ? "refused" : "TAKEN BY THE CORE");
#else
        printf("%s\tnot plain, refused\n", a);
#endif
      } else if (core_refused)
        printf("%s\tplain, REFUSED BY THE CORE\n", a);
      else
        printf("%s\t%s\t%s\t%016llx\n", a, gd_status_name(rc), rc ? err.msg : "",
               (unsigned long long)hash_case(&c));
    }
  }
  return 0;
}
