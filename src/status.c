/* SPDX-License-Identifier: GPL-3.0-or-later */
/* status.c: status messages, error formatting and the version query */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

#include <gsl/gsl_errno.h>

#include "gd_internal.h"
#include "geardyn/gd_json.h"
#include "geardyn/gd_version.h"

const char *gd_strerror(int code) {
  switch (code) {
#define GD_STATUS_TEXT_(name, value, text) \
  case value:                              \
    return text;
    GD_STATUS_LIST(GD_STATUS_TEXT_)
#undef GD_STATUS_TEXT_
  }
  return "unknown status";
}

const char *gd_status_name(int code) {
  switch (code) {
#define GD_STATUS_NAME_(name, value, text) \
  case value:                              \
    return #name;
    GD_STATUS_LIST(GD_STATUS_NAME_)
#undef GD_STATUS_NAME_
  }
  return "GD_UNKNOWN";
}

int gd_version_number(void) { return GD_VERSION_NUMBER; }

const char *gd_version_string(void) { return GD_VERSION_STRING; }

/* declared in gd_status.h: what the library malloc'd for the caller */
void gd_free(void *p) { free(p); }

int gdi_fail(gd_error *err, int code, const char *fmt, ...) {
  if (err) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err->msg, sizeof err->msg, fmt, ap);
    va_end(ap);
    err->code = code;
  }
  return code;
}

void gdi_warn(gd_error *err, const char *fmt, ...) {
  if (!err || !err->warn) return;
  char text[512];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(text, sizeof text, fmt, ap);
  va_end(ap);
  err->warn(err->warn_ctx, text);
}

gd_error gdi_error_child(const gd_error *parent) {
  gd_error e = {0};
  if (parent) {
    e.warn = parent->warn;
    e.warn_ctx = parent->warn_ctx;
  }
  return e;
}

void gdi_gsl_errors_off(void) { gsl_set_error_handler_off(); }
