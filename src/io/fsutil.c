/* SPDX-License-Identifier: GPL-3.0-or-later */
/* fsutil.c: atomic writes (temp + fsync + rename), directory checks and the --force swap */
/* _GNU_SOURCE for sync_file_range (Linux); it includes the XSI interfaces of _XOPEN_SOURCE 700 */
#define _GNU_SOURCE

#include "fsutil.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <ftw.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

const char *const gdi_result_names[] = {"summary.json",  "timeseries.h5", "timeseries.csv",
                                        "poincare.csv",  "case.yaml",     "timeseries.h5.tmp",
                                        "timeseries.csv.tmp", "poincare.csv.tmp",
                                        "checkpoint.bin", NULL};

int gdi_path_join(char *dst, size_t n, const char *dir, const char *name, gd_error *err) {
  int len = snprintf(dst, n, "%s/%s", dir, name);
  if (len < 0 || (size_t)len >= n) GD_FAIL(err, GD_EINVAL, "%s/%s: path too long", dir, name);
  return GD_OK;
}

bool gdi_fs_exists(const char *path) {
  struct stat st;
  return lstat(path, &st) == 0;
}

bool gdi_fs_is_dir(const char *path) {
  struct stat st;
  return stat(path, &st) == 0 && S_ISDIR(st.st_mode);
}

/* the parent directory of path into dst ("." when path has no slash) */
static void parent_of(const char *path, char *dst, size_t n) {
  snprintf(dst, n, "%s", path);
  size_t len = strlen(dst);
  while (len > 1 && dst[len - 1] == '/') dst[--len] = '\0';  /* drop trailing slashes */
  char *slash = strrchr(dst, '/');
  if (!slash) {
    snprintf(dst, n, ".");
  } else if (slash == dst) {
    dst[1] = '\0';
  } else {
    *slash = '\0';
  }
}

/* what geardyn writes at the top of an OUTDIR: simulate's outputs, analyze's analysis.json,
   a report written into it (index.html, figures/), a sweep's tables and its report page */
static const char *const geardyn_names[] = {
    "case.yaml",      "summary.json",   "timeseries.h5",   "timeseries.csv",  "poincare.csv",
    "checkpoint.bin", "analysis.json",  "index.html",      "figures",         "sweep.yaml",
    "points.journal", "sweep.h5",       "sweep.csv",       "bifurcation.png", "bifurcation.svg",
    "regime_map.png", "regime_map.svg", NULL};

/* stems of the temporary names beside them: STEM.tmp, STEM.tmp-SUFFIX or STEM.tmp.SUFFIX */
static const char *const geardyn_tmp_stems[] = {"bifurcation", "regime_map", ".index.html",
                                                ".figures", ".sweep-case.yaml", NULL};

/* true if name starts with stem followed by ".tmp" and nothing, '-' or '.' */
static bool is_tmp_of(const char *name, const char *stem) {
  size_t n = strlen(stem);
  if (strncmp(name, stem, n) != 0 || strncmp(name + n, ".tmp", 4) != 0) return false;
  char c = name[n + 4];
  return c == '\0' || c == '-' || c == '.';
}

bool gdi_fs_is_geardyn_name(const char *name) {
  for (int i = 0; geardyn_names[i]; i++)
    if (strcmp(name, geardyn_names[i]) == 0 || is_tmp_of(name, geardyn_names[i])) return true;
  for (int i = 0; geardyn_tmp_stems[i]; i++)
    if (is_tmp_of(name, geardyn_tmp_stems[i])) return true;
  return false;
}

/* --force never replaces "/", the current directory or one of its ancestors, or $HOME */
static int check_protected(const char *outdir, gd_error *err) {
  char real[PATH_MAX];
  if (!realpath(outdir, real)) GD_FAIL(err, GD_EIO, "%s: %s", outdir, strerror(errno));
  if (strcmp(real, "/") == 0)
    GD_FAIL(err, GD_EEXIST, "%s: is the root directory; refusing to replace it with --force",
            outdir);
  char cwd[PATH_MAX];
  if (getcwd(cwd, sizeof cwd)) {
    size_t n = strlen(real);
    if (strncmp(cwd, real, n) == 0 && (cwd[n] == '\0' || cwd[n] == '/'))
      GD_FAIL(err, GD_EEXIST, "%s: is the current directory%s; refusing to replace it with "
              "--force", outdir, cwd[n] ? " or one of its ancestors" : "");
  }
  const char *home = getenv("HOME");
  char rhome[PATH_MAX];
  if (home && *home && realpath(home, rhome) && strcmp(rhome, real) == 0)
    GD_FAIL(err, GD_EEXIST, "%s: is the home directory ($HOME); refusing to replace it with "
            "--force", outdir);
  return GD_OK;
}

int gdi_fs_check_replace(const char *outdir, gd_error *err) {
  int rc = check_protected(outdir, err);
  if (rc) return rc;
  DIR *d = opendir(outdir);
  if (!d) GD_FAIL(err, GD_EIO, "%s: %s", outdir, strerror(errno));
  /* the markers: case.yaml with summary.json (or a stopped run's checkpoint or partial
     series) for simulate; sweep.yaml with points.journal for a sweep */
  bool any = false, has_case = false, has_run = false, has_sweep = false, has_journal = false;
  char foreign[256] = "";
  struct dirent *e;
  while ((e = readdir(d)) != NULL) {
    const char *n = e->d_name;
    if (strcmp(n, ".") == 0 || strcmp(n, "..") == 0) continue;
    any = true;
    if (!foreign[0] && !gdi_fs_is_geardyn_name(n)) snprintf(foreign, sizeof foreign, "%s", n);
    has_case |= strcmp(n, "case.yaml") == 0;
    has_run |= strcmp(n, "summary.json") == 0 || strcmp(n, "checkpoint.bin") == 0 ||
               strcmp(n, "timeseries.h5.tmp") == 0 || strcmp(n, "timeseries.csv.tmp") == 0;
    has_sweep |= strcmp(n, "sweep.yaml") == 0;
    has_journal |= strcmp(n, "points.journal") == 0;
  }
  closedir(d);
  if (!any) return GD_OK; /* an empty directory */
  if (!(has_case && has_run) && !(has_sweep && has_journal))
    GD_FAIL(err, GD_EEXIST, "%s: is not empty and was not written by geardyn (no case.yaml with "
            "summary.json, no sweep.yaml with points.journal); refusing to replace it with "
            "--force", outdir);
  if (foreign[0])
    GD_FAIL(err, GD_EEXIST, "%s: holds %s, which geardyn did not write; refusing to replace the "
            "directory with --force (move it away first)", outdir, foreign);
  return GD_OK;
}

int gdi_fs_check_new_dir(const char *outdir, gd_error *err) {
  /* the nearest existing ancestor must be a writable directory (the rest is created) */
  char anc[GD_PATH_MAX];
  if (snprintf(anc, sizeof anc, "%s", outdir) >= (int)sizeof anc)
    GD_FAIL(err, GD_EINVAL, "%s: path too long", outdir);
  for (int depth = 0; depth < GD_PATH_MAX; depth++) {
    char up[GD_PATH_MAX];
    parent_of(anc, up, sizeof up);
    bool top = strcmp(up, anc) == 0; /* "." or "/" */
    snprintf(anc, sizeof anc, "%s", up);
    struct stat st;
    if (stat(anc, &st) == 0) {
      if (!S_ISDIR(st.st_mode))
        GD_FAIL(err, GD_EIO, "%s: cannot create it: %s is not a directory", outdir, anc);
      if (access(anc, W_OK | X_OK) != 0)
        GD_FAIL(err, GD_EIO, "%s: cannot create it: %s is not a writable directory", outdir,
                anc);
      return GD_OK;
    }
    if (errno != ENOENT) GD_FAIL(err, GD_EIO, "%s: %s: %s", outdir, anc, strerror(errno));
    if (top) break;
  }
  GD_FAIL(err, GD_EIO, "%s: cannot create it: no existing parent directory", outdir);
}

/* the status of a refused mkdir: GD_EOUTDIR when the path is unusable (a refusal before any
   work), GD_EIO when the system failed (a full disk, an I/O error: the run-time failures of
   doc/geardyn.1, EXIT STATUS) */
static int mkdir_status(int e) {
  return e == ENOSPC || e == EDQUOT || e == EIO || e == ENOMEM ? GD_EIO : GD_EOUTDIR;
}

int gdi_fs_make_dirs(const char *path, gd_error *err) {
  char buf[GD_PATH_MAX];
  if (snprintf(buf, sizeof buf, "%s", path) >= (int)sizeof buf)
    GD_FAIL(err, GD_EINVAL, "%s: path too long", path);
  /* each missing ancestor in turn, then path itself (mkdir -p) */
  for (char *p = buf + 1; *p; p++) {
    if (*p != '/' || p[-1] == '/') continue;
    *p = '\0';
    if (mkdir(buf, 0777) != 0 && errno != EEXIST) {
      int e = errno;
      GD_FAIL(err, mkdir_status(e), "%s: cannot create %s: %s", path, buf, strerror(e));
    }
    *p = '/';
  }
  if (mkdir(buf, 0777) != 0 && (errno != EEXIST || !gdi_fs_is_dir(buf))) {
    int e = errno;
    GD_FAIL(err, mkdir_status(e), "%s: cannot create: %s", path, strerror(e));
  }
  return GD_OK;
}

int gdi_fs_clear_outdir(const char *dir, gd_error *err) {
  DIR *d = opendir(dir);
  if (!d) GD_FAIL(err, GD_EIO, "%s: %s", dir, strerror(errno));
  int rc = GD_OK;
  struct dirent *e;
  while ((e = readdir(d)) != NULL) {
    /* only what geardyn wrote: anything else stays (gdi_fs_check_replace refused it anyway) */
    if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0) continue;
    if (!gdi_fs_is_geardyn_name(e->d_name)) continue;
    char p[GD_PATH_MAX + 256];
    if (gdi_path_join(p, sizeof p, dir, e->d_name, NULL) != GD_OK ||
        gdi_fs_remove_tree(p) != GD_OK) {
      if (rc == GD_OK) rc = gdi_fail(err, GD_EIO, "%s: cannot remove the old %s", dir, e->d_name);
    }
  }
  closedir(d);
  return rc;
}

int gdi_fs_check_outdir(const char *outdir, bool force, gd_error *err) {
  if (!outdir || !*outdir) GD_FAIL(err, GD_EINVAL, "output directory: none given (-o OUTDIR)");
  struct stat st;
  if (stat(outdir, &st) == 0) {
    /* an existing path must be a writable directory without results (unless force) */
    if (!S_ISDIR(st.st_mode))
      GD_FAIL(err, GD_EIO, "%s: exists and is not a directory; give a directory", outdir);
    if (access(outdir, W_OK | X_OK) != 0)
      GD_FAIL(err, GD_EIO, "%s: directory is not writable", outdir);
    if (!force) {
      for (int i = 0; gdi_result_names[i]; i++) {
        char p[GD_PATH_MAX + 64];
        int rc = gdi_path_join(p, sizeof p, outdir, gdi_result_names[i], err);
        if (rc) return rc;
        if (gdi_fs_exists(p))
          GD_FAIL(err, GD_EEXIST, "%s: already holds results (%s); use --force to replace "
                  "them", outdir, gdi_result_names[i]);
      }
      return GD_OK;
    }
    /* --force: only an empty directory or one geardyn wrote; the replacement is built in a
       sibling, so the parent must be writable too */
    int rc = gdi_fs_check_replace(outdir, err);
    if (rc) return rc;
    char parent[GD_PATH_MAX];
    parent_of(outdir, parent, sizeof parent);
    if (access(parent, W_OK | X_OK) != 0)
      GD_FAIL(err, GD_EIO, "%s: parent directory %s is not writable (needed by --force)",
              outdir, parent);
    return GD_OK;
  }
  if (errno != ENOENT) GD_FAIL(err, GD_EIO, "%s: %s", outdir, strerror(errno));
  /* a new directory, created with its missing parents once everything else is checked */
  return gdi_fs_check_new_dir(outdir, err);
}

int gdi_fs_sync(FILE *f, const char *path, gd_error *err) {
  if (fflush(f) != 0 || ferror(f))
    GD_FAIL(err, GD_EIO, "%s: write failed: %s", path, strerror(errno ? errno : EIO));
  if (fsync(fileno(f)) != 0 && errno != EINVAL && errno != EROFS)
    GD_FAIL(err, GD_EIO, "%s: fsync failed: %s", path, strerror(errno));
  return GD_OK;
}

int gdi_fs_close(FILE *f, const char *path, gd_error *err) {
  int rc = gdi_fs_sync(f, path, err);
  if (fclose(f) != 0 && rc == GD_OK)
    rc = gdi_fail(err, GD_EIO, "%s: close failed: %s", path, strerror(errno));
  return rc;
}

int gdi_fs_sync_path(const char *path, gd_error *err) {
  int fd = open(path, O_RDONLY);
  if (fd < 0) GD_FAIL(err, GD_EIO, "%s: %s", path, strerror(errno));
  int rc = GD_OK;
  if (fsync(fd) != 0 && errno != EINVAL && errno != EROFS)
    rc = gdi_fail(err, GD_EIO, "%s: fsync failed: %s", path, strerror(errno));
  close(fd);
  return rc;
}

int gdi_fs_write_behind_open(const char *path) {
#if defined(__linux__)
  return open(path, O_RDONLY | O_CLOEXEC);
#else
  (void)path;
  return -1;
#endif
}

void gdi_fs_write_behind(int fd) {
#if defined(__linux__)
  /* start the write-back of every dirty page of the file, without waiting for it */
  if (fd >= 0) (void)sync_file_range(fd, 0, 0, SYNC_FILE_RANGE_WRITE);
#else
  (void)fd;
#endif
}

int gdi_fs_sync_dir(const char *dir, gd_error *err) {
  int fd = open(dir, O_RDONLY | O_DIRECTORY);
  if (fd < 0) GD_FAIL(err, GD_EIO, "%s: %s", dir, strerror(errno));
  int rc = GD_OK;
  if (fsync(fd) != 0 && errno != EINVAL && errno != EROFS)
    rc = gdi_fail(err, GD_EIO, "%s: fsync failed: %s", dir, strerror(errno));
  close(fd);
  return rc;
}

int gdi_fs_rename(const char *from, const char *to, gd_error *err) {
  if (rename(from, to) != 0)
    GD_FAIL(err, GD_EIO, "%s: cannot rename to %s: %s", from, to, strerror(errno));
  char parent[GD_PATH_MAX];
  parent_of(to, parent, sizeof parent);
  return gdi_fs_sync_dir(parent, err);
}

int gdi_fs_write_atomic(const char *path, const void *data, size_t len, gd_error *err) {
  char tmp[GD_PATH_MAX + 8];
  int n = snprintf(tmp, sizeof tmp, "%s.tmp", path);
  if (n < 0 || (size_t)n >= sizeof tmp) GD_FAIL(err, GD_EINVAL, "%s: path too long", path);
  FILE *f = fopen(tmp, "wb");
  if (!f) GD_FAIL(err, GD_EIO, "%s: %s", tmp, strerror(errno));
  if (len && fwrite(data, 1, len, f) != len) {
    int e = errno;
    fclose(f);
    remove(tmp);
    GD_FAIL(err, GD_EIO, "%s: write failed: %s", tmp, strerror(e ? e : EIO));
  }
  int rc = gdi_fs_close(f, tmp, err);
  if (rc == GD_OK) rc = gdi_fs_rename(tmp, path, err);
  if (rc != GD_OK) remove(tmp);
  return rc;
}

int gdi_fs_read_all(const char *path, char **data, size_t *len, gd_error *err) {
  *data = NULL;
  if (len) *len = 0;
  FILE *f = fopen(path, "rb");
  if (!f) GD_FAIL(err, GD_EIO, "%s: %s", path, strerror(errno));
  size_t cap = 4096, n = 0;
  char *buf = malloc(cap);
  if (!buf) {
    fclose(f);
    GD_FAIL(err, GD_ENOMEM, "%s: out of memory", path);
  }
  for (;;) {
    if (n + 1 >= cap) {
      char *nb = realloc(buf, cap * 2);
      if (!nb) {
        free(buf);
        fclose(f);
        GD_FAIL(err, GD_ENOMEM, "%s: out of memory", path);
      }
      buf = nb;
      cap *= 2;
    }
    size_t got = fread(buf + n, 1, cap - 1 - n, f);
    n += got;
    if (got == 0) break;
  }
  int bad = ferror(f);
  fclose(f);
  if (bad) {
    free(buf);
    GD_FAIL(err, GD_EIO, "%s: read failed", path);
  }
  buf[n] = '\0';
  *data = buf;
  if (len) *len = n;
  return GD_OK;
}

int gdi_fs_truncate(const char *path, long long size, gd_error *err) {
  if (truncate(path, (off_t)size) != 0)
    GD_FAIL(err, GD_EIO, "%s: cannot truncate to %lld bytes: %s", path, size, strerror(errno));
  return GD_OK;
}

int gdi_fs_make_sibling(const char *outdir, const char *tag, char *tmp, size_t n,
                        gd_error *err) {
  char base[GD_PATH_MAX];
  snprintf(base, sizeof base, "%s", outdir);
  size_t len = strlen(base);
  while (len > 1 && base[len - 1] == '/') base[--len] = '\0';
  int k = snprintf(tmp, n, "%s.%s-XXXXXX", base, tag);
  if (k < 0 || (size_t)k >= n) GD_FAIL(err, GD_EINVAL, "%s: path too long", outdir);
  if (!mkdtemp(tmp)) GD_FAIL(err, mkdir_status(errno), "%s: cannot create a directory: %s", tmp,
                             strerror(errno));
  return GD_OK;
}

/* nftw callback: remove each entry after its children (FTW_DEPTH) */
static int remove_entry(const char *p, const struct stat *st, int flag, struct FTW *ftw) {
  (void)st;
  (void)flag;
  (void)ftw;
  return remove(p) != 0 ? -1 : 0;
}

int gdi_fs_remove_tree(const char *path) {
  if (!gdi_fs_exists(path)) return GD_OK;
  return nftw(path, remove_entry, 16, FTW_DEPTH | FTW_PHYS) == 0 ? GD_OK : GD_EIO;
}

int gdi_fs_swap_dir(const char *newdir, const char *outdir, gd_error *err) {
  if (!gdi_fs_exists(outdir)) return gdi_fs_rename(newdir, outdir, err);
  /* move the old tree to a fresh name, move the new one in, then remove the old */
  char old[GD_PATH_MAX + 32];
  int rc = gdi_fs_make_sibling(outdir, "old", old, sizeof old, err);
  if (rc) return rc;
  if (rename(outdir, old) != 0) {
    int e = errno;
    rmdir(old);
    GD_FAIL(err, GD_EIO, "%s: cannot move the old results away: %s", outdir, strerror(e));
  }
  if (rename(newdir, outdir) != 0) {
    int e = errno;
    if (rename(old, outdir) != 0) { /* put the old results back; nothing else to do */
    }
    GD_FAIL(err, GD_EIO, "%s: cannot move the new results in: %s", outdir, strerror(e));
  }
  char parent[GD_PATH_MAX];
  parent_of(outdir, parent, sizeof parent);
  rc = gdi_fs_sync_dir(parent, err);
  if (gdi_fs_remove_tree(old) != GD_OK && rc == GD_OK)
    rc = gdi_fail(err, GD_EIO, "%s: could not remove the replaced results", old);
  return rc;
}
