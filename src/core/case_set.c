/* SPDX-License-Identifier: GPL-3.0-or-later */
/* case_set.c: gd_case_set of libgeardyn_core, which has no YAML parser: a value is taken when
   it is a plain word or number (every value that YAML reads back as exactly its own text and
   that needs no quoting), which the full library's YAML gd_case_set (src/io/case_yaml.c)
   reads to the same key value with the same messages */
#include <string.h>

#include "case_schema.h"

/* true if YAML reads text[0..len) as a plain scalar equal to the text itself: letters, digits
   and _ . + - / only, and not a document marker (---, ...) or a lone sequence dash */
static bool plain_word(const char *text, size_t len) {
  if (len == 1 && text[0] == '-') return false;
  if (len >= 3 && (strncmp(text, "---", 3) == 0 || strncmp(text, "...", 3) == 0)) return false;
  for (size_t i = 0; i < len; i++) {
    unsigned char ch = (unsigned char)text[i];
    bool ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
              ch == '_' || ch == '.' || ch == '+' || ch == '-' || ch == '/';
    if (!ok) return false;
  }
  return true;
}

int gd_case_set(gd_case *c, const char *assignment, gd_error *err) {
  int i = -1;
  const char *value = NULL;
  int rc = gdi_case_set_key(c, assignment, &i, &value, err);
  if (rc) return rc;
  size_t vlen = strlen(value);
  if (!plain_word(value, vlen)) {
    char shown[GDI_TXT];
    gdi_case_show(shown, value, vlen);
    GD_FAIL(err, GD_EINVAL, "--set: %s: \"%s\": geardyn_core takes a plain number or word "
            "(letters, digits, _ . + - /); quoted and other YAML values need libgeardyn",
            gdi_case_keys[i].name, shown);
  }
  return gdi_case_set_value(c, i, value, vlen, vlen ? V_PLAIN : V_NULL, err);
}
