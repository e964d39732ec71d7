/* SPDX-License-Identifier: GPL-3.0-or-later */
/* json_text.h: the JSON texts of gd_json.h from cJSON trees, and the numbers they share */
#ifndef GEARDYN_IO_JSON_TEXT_H_
#define GEARDYN_IO_JSON_TEXT_H_

#include <cjson/cJSON.h>
#include <stdbool.h>

#include "geardyn/gd_status.h"

/* root printed (cJSON_Print, indented) with a trailing newline into *json (malloc'd, for
   gd_free); root is deleted in every case (NULL: out of memory). GD_OK, or GD_ENOMEM naming
   what */
int gdi_json_text(cJSON *root, char **json, const char *what, gd_error *err);

/* a number into o, or null where it is not finite (JSON has no NaN); false when out of
   memory */
bool gdi_json_num(cJSON *o, const char *key, double v);

#endif
