/* SPDX-License-Identifier: GPL-3.0-or-later */
/* test_fs_api.c: the public file-system helpers of gd_io.h (directory test, mkdir -p, rm -r,
   read a file) */
#define _XOPEN_SOURCE 700

#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "gd_test.h"
#include "gd_test_tmpdir.h"
#include <geardyn/geardyn.h>

int main(void) {
  char root[256], deep[400], file[420], link[420];
  if (!gd_test_make_tmpdir(root, sizeof root, "fs_api")) return 1;
  gd_error e = {0};
  /* mkdir -p: the parents too; an existing directory is fine */
  snprintf(deep, sizeof deep, "%s/a/b/c", root);
  GD_CHECK(!gd_fs_is_dir(deep));
  GD_CHECK_STATUS(gd_fs_make_dirs(deep, &e), GD_OK);
  GD_CHECK(gd_fs_is_dir(deep));
  GD_CHECK_STATUS(gd_fs_make_dirs(deep, &e), GD_OK);
  /* a file is not a directory, and cannot be a parent */
  snprintf(file, sizeof file, "%s/a/b/f.txt", root);
  FILE *f = fopen(file, "w");
  GD_CHECK(f != NULL);
  if (f) {
    fputs("two\nlines", f);
    fclose(f);
  }
  GD_CHECK(!gd_fs_is_dir(file));
  char under[440];
  snprintf(under, sizeof under, "%s/x", file);
  GD_CHECK(gd_fs_make_dirs(under, &e) != GD_OK);
  GD_CHECK(strstr(e.msg, "f.txt") != NULL);
  /* read a file whole, NUL-terminated */
  char *text = NULL;
  size_t len = 0;
  GD_CHECK_STATUS(gd_fs_read_file(file, &text, &len, &e), GD_OK);
  GD_CHECK(len == 9 && text && strcmp(text, "two\nlines") == 0);
  free(text);
  text = NULL;
  GD_CHECK_STATUS(gd_fs_read_file("/nonexistent/file", &text, NULL, &e), GD_EIO);
  GD_CHECK(strstr(e.msg, "/nonexistent/file") != NULL && text == NULL);
  /* rm -r: a symbolic link into the tree is removed, not followed */
  char keep[420];
  snprintf(keep, sizeof keep, "%s/keep", root);
  GD_CHECK_STATUS(gd_fs_make_dirs(keep, &e), GD_OK);
  snprintf(link, sizeof link, "%s/a/b/c/to_keep", root);
  GD_CHECK(symlink(keep, link) == 0);
  char top[300];
  snprintf(top, sizeof top, "%s/a", root);
  GD_CHECK_STATUS(gd_fs_remove_tree(top, &e), GD_OK);
  GD_CHECK(!gd_fs_is_dir(top));
  GD_CHECK(gd_fs_is_dir(keep));
  GD_CHECK_STATUS(gd_fs_remove_tree(top, &e), GD_OK); /* nothing there: fine */
  GD_CHECK_STATUS(gd_fs_make_dirs("", &e), GD_EINVAL);
  GD_CHECK_STATUS(gd_fs_remove_tree(root, &e), GD_OK);
  GD_CHECK(!gd_fs_is_dir(root));
  return gd_test_summary();
}
