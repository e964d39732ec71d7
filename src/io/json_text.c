/* SPDX-License-Identifier: GPL-3.0-or-later */
/* json_text.c: the JSON texts of gd_json.h from cJSON trees (json_text.h) */
#include "json_text.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gd_internal.h"

int gdi_json_text(cJSON *root, char **json, const char *what, gd_error *err) {
  char *text = root ? cJSON_Print(root) : NULL;
  cJSON_Delete(root);
  char *out = NULL;
  if (text) {
    size_t n = strlen(text);
    out = malloc(n + 2);
    if (out) {
      memcpy(out, text, n);
      out[n] = '\n';
      out[n + 1] = '\0';
    }
  }
  cJSON_free(text);
  *json = out;
  if (!out) GD_FAIL(err, GD_ENOMEM, "%s: out of memory for the JSON text", what);
  return GD_OK;
}

bool gdi_json_num(cJSON *o, const char *key, double v) {
  return (isfinite(v) ? cJSON_AddNumberToObject(o, key, v) : cJSON_AddNullToObject(o, key)) !=
         NULL;
}
