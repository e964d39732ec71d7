/* SPDX-License-Identifier: GPL-3.0-or-later */
/* fs_api.c: the public file-system helpers of gd_io.h, on top of fsutil.c */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <string.h>

#include "fsutil.h"

bool gd_fs_is_dir(const char *path) { return path && gdi_fs_is_dir(path); }

int gd_fs_make_dirs(const char *path, gd_error *err) {
  if (!path || !*path) GD_FAIL(err, GD_EINVAL, "gd_fs_make_dirs: no path");
  errno = 0;
  int rc = gdi_fs_make_dirs(path, err);
  /* the message is formatted after the failed mkdir; its errno is what callers word */
  if (rc != GD_OK && errno == 0) errno = rc == GD_EINVAL ? ENAMETOOLONG : EIO;
  return rc;
}

int gd_fs_remove_tree(const char *path, gd_error *err) {
  if (!path || !*path) GD_FAIL(err, GD_EINVAL, "gd_fs_remove_tree: no path");
  errno = 0;
  if (gdi_fs_remove_tree(path) != GD_OK) {
    int e = errno;
    GD_FAIL(err, GD_EIO, "%s: cannot remove: %s", path, e ? strerror(e) : "something stayed");
  }
  return GD_OK;
}

int gd_fs_read_file(const char *path, char **data, size_t *len, gd_error *err) {
  if (!path || !data) GD_FAIL(err, GD_EINVAL, "gd_fs_read_file: NULL argument");
  return gdi_fs_read_all(path, data, len, err);
}
