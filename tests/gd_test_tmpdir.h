/* SPDX-License-Identifier: GPL-3.0-or-later */
/* gd_test_tmpdir.h: a fresh private directory for a test's files (include after defining
   _POSIX_C_SOURCE 200809L or _XOPEN_SOURCE 700, which mkdtemp needs) */
#ifndef GEARDYN_TESTS_GD_TEST_TMPDIR_H_
#define GEARDYN_TESTS_GD_TEST_TMPDIR_H_

#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>

/* make /tmp/gd_test_NAME_ plus six random characters (mkdtemp's template) into buf; false,
   with buf empty, when it cannot be made */
static inline bool gd_test_make_tmpdir(char *buf, size_t n, const char *name) {
  int len = snprintf(buf, n, "/tmp/gd_test_%s_%s", name, "XXXXXX");
  if (len < 0 || (size_t)len >= n || !mkdtemp(buf)) {
    if (n) buf[0] = '\0';
    return false;
  }
  return true;
}

#endif
