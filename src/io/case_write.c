/* SPDX-License-Identifier: GPL-3.0-or-later */
/* case_write.c: the case written out through the schema's key table: a complete YAML case file
   (gd_case_write_yaml) and one JSON object (gd_case_write_json, cJSON) */
#define _POSIX_C_SOURCE 200809L

#include <cjson/cJSON.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "case_schema.h"

/* the YAML text of one key's value */
static void value_text(const gd_case *c, const gdi_keydef *k, char *buf, size_t n) {
  switch (k->type) {
    case K_DOUBLE:
    case K_AUTO: {
      double v = *(const double *)gdi_case_cfield(c, k);
      if (gd_is_auto(v))
        snprintf(buf, n, "auto");
      else
        gdi_fmt_exact(buf, n, v);
      return;
    }
    case K_INT:
      snprintf(buf, n, "%d", *(const int *)gdi_case_cfield(c, k));
      return;
    case K_ULONG:
      snprintf(buf, n, "%lu", *(const unsigned long *)gdi_case_cfield(c, k));
      return;
    case K_BOOL:
      snprintf(buf, n, "%s", *(const bool *)gdi_case_cfield(c, k) ? "true" : "false");
      return;
    case K_ENUM: {
      int v = *(const int *)gdi_case_cfield(c, k), nw = 0;
      while (k->words[nw]) nw++;
      snprintf(buf, n, "%s", (v >= 0 && v < nw) ? k->words[v] : "?");
      return;
    }
    case K_PATH: {
      /* double-quoted YAML string with escapes */
      const char *s = gdi_case_cfield(c, k);
      size_t used = 0;
      buf[used++] = '"';
      for (; *s && used + 6 < n; s++) {
        unsigned char ch = (unsigned char)*s;
        if (ch == '"' || ch == '\\')
          buf[used++] = '\\', buf[used++] = (char)ch;
        else if (ch < 0x20 || ch == 0x7f)
          used += (size_t)snprintf(buf + used, n - used, "\\x%02x", ch);
        else
          buf[used++] = (char)ch;
      }
      buf[used++] = '"';
      buf[used] = '\0';
      return;
    }
  }
}

int gd_case_write_yaml(const gd_case *c, FILE *out, gd_error *err) {
  if (!c || !out) GD_FAIL(err, GD_EINVAL, "gd_case_write_yaml: NULL argument");
  char text[GD_PATH_MAX * 4 + 8];
  fprintf(out, "# geardyn %s case file (every key; see doc/case-file.md)\n", gd_version_string());
  const char *prev = "";
  size_t prevlen = 0;
  for (size_t i = 0; i < gdi_case_nkeys; i++) {
    const gdi_keydef *k = &gdi_case_keys[i];
    const char *dot = strchr(k->name, '.');
    size_t slen = (size_t)(dot - k->name);
    if (slen != prevlen || strncmp(prev, k->name, slen) != 0) {
      fprintf(out, "%.*s:\n", (int)slen, k->name);
      prev = k->name;
      prevlen = slen;
    }
    value_text(c, k, text, sizeof text);
    fprintf(out, "  %s: %s\n", dot + 1, text);
  }
  if (ferror(out)) GD_FAIL(err, GD_EIO, "cannot write the case: %s", strerror(errno));
  return GD_OK;
}

int gd_case_write_json(const gd_case *c, FILE *out, gd_error *err) {
  if (!c || !out) GD_FAIL(err, GD_EINVAL, "gd_case_write_json: NULL argument");
  cJSON *root = cJSON_CreateObject();
  cJSON *sec = NULL;
  const char *prev = "";
  size_t prevlen = 0;
  bool ok = root != NULL;
  for (size_t i = 0; ok && i < gdi_case_nkeys; i++) {
    const gdi_keydef *k = &gdi_case_keys[i];
    const char *dot = strchr(k->name, '.');
    size_t slen = (size_t)(dot - k->name);
    if (slen != prevlen || strncmp(prev, k->name, slen) != 0) {
      char sname[32];
      snprintf(sname, sizeof sname, "%.*s", (int)slen, k->name);
      sec = cJSON_AddObjectToObject(root, sname);
      prev = k->name;
      prevlen = slen;
      if (!sec) break;
    }
    const char *key = dot + 1;
    cJSON *item = NULL;
    switch (k->type) {
      case K_DOUBLE:
      case K_AUTO: {
        double v = *(const double *)gdi_case_cfield(c, k);
        item = gd_is_auto(v) ? cJSON_AddStringToObject(sec, key, "auto")
                             : cJSON_AddNumberToObject(sec, key, v);
        break;
      }
      case K_INT:
        item = cJSON_AddNumberToObject(sec, key, *(const int *)gdi_case_cfield(c, k));
        break;
      case K_ULONG:
        item = cJSON_AddNumberToObject(sec, key, (double)*(const unsigned long *)gdi_case_cfield(c, k));
        break;
      case K_BOOL:
        item = cJSON_AddBoolToObject(sec, key, *(const bool *)gdi_case_cfield(c, k));
        break;
      case K_ENUM: {
        char w[64];
        value_text(c, k, w, sizeof w);
        item = cJSON_AddStringToObject(sec, key, w);
        break;
      }
      case K_PATH:
        item = cJSON_AddStringToObject(sec, key, (const char *)gdi_case_cfield(c, k));
        break;
    }
    ok = item != NULL;
  }
  char *text = ok ? cJSON_Print(root) : NULL;
  cJSON_Delete(root);
  if (!text) GD_FAIL(err, GD_ENOMEM, "cannot build the case JSON: out of memory");
  fputs(text, out);
  fputc('\n', out);
  cJSON_free(text);
  if (ferror(out)) GD_FAIL(err, GD_EIO, "cannot write the case: %s", strerror(errno));
  return GD_OK;
}
