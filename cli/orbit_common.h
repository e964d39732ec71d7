/* SPDX-License-Identifier: GPL-3.0-or-later */
/* orbit_common.h: what "geardyn orbit" and "geardyn continue" share: --periods and text
   files */
#ifndef GEARDYN_CLI_ORBIT_COMMON_H_
#define GEARDYN_CLI_ORBIT_COMMON_H_

/* --periods N of command (NULL: 1) into *periods: CLI_OK, or CLI_USAGE after the message */
int cli_orbit_periods(const char *command, const char *text, int *periods);

/* text (a JSON text of the library, its newline included) into path: CLI_OK, or CLI_FAIL
   after the message */
int cli_write_text_file(const char *path, const char *text);

#endif
