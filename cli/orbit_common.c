/* SPDX-License-Identifier: GPL-3.0-or-later */
/* orbit_common.c: what "geardyn orbit" and "geardyn continue" share (orbit_common.h) */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "orbit_common.h"

int cli_orbit_periods(const char *command, const char *text, int *periods) {
  *periods = 1;
  if (!text) return CLI_OK;
  char *end = NULL;
  long p = strtol(text, &end, 10);
  if (!end || end == text || *end || p < 1 || p > 1000)
    return cli_usage_error(command, "--periods: must be an integer from 1 to 1000, got '%s'",
                           text);
  *periods = (int)p;
  return CLI_OK;
}

int cli_write_text_file(const char *path, const char *text) {
  FILE *f = fopen(path, "w");
  int ok = f && fputs(text, f) >= 0;
  if (f && fclose(f) != 0) ok = 0;
  if (!ok) cli_error("%s: cannot write: %s", path, strerror(errno));
  return ok ? CLI_OK : CLI_FAIL;
}
