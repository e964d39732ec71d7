/* SPDX-License-Identifier: GPL-3.0-or-later */
/* gd_status.h: status codes, the error record and the version query */
#ifndef GEARDYN_GD_STATUS_H_
#define GEARDYN_GD_STATUS_H_

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(GD_BUILDING_LIBRARY)
#define GD_API __attribute__((visibility("default")))
#else
#define GD_API
#endif

/* One list makes both the enum and gd_strerror(). */
#define GD_STATUS_LIST(X)                                                   \
  X(GD_OK, 0, "success")                                                    \
  X(GD_EINVAL, -1, "invalid argument or uninitialised definition")          \
  X(GD_ERANGE, -2, "value out of its allowed range")                        \
  X(GD_ENOMEM, -3, "out of memory")                                         \
  X(GD_EIO, -4, "file could not be opened, read or written")                \
  X(GD_EFORMAT, -5, "malformed case or table file")                         \
  X(GD_ENOCONV, -6, "Newton iteration did not converge")                    \
  X(GD_EDIVERGE, -7, "the simulation diverged")                             \
  X(GD_ECALLBACK, -8, "a user callback failed")                             \
  X(GD_EUNSUP, -9, "feature not available in this build")                   \
  X(GD_ESTATE, -10, "call out of order")                                    \
  X(GD_EGEOMETRY, -11, "unphysical gear geometry")                          \
  X(GD_EINTERRUPT, -12, "interrupted")                                      \
  X(GD_EEXIST, -13, "output already exists")                                \
  X(GD_EOUTDIR, -14, "output directory could not be created")

/// Status codes: GD_OK (0) or a negative error.
typedef enum gd_status {
#define GD_STATUS_ENUM_(name, value, text) name = value,
  GD_STATUS_LIST(GD_STATUS_ENUM_)
#undef GD_STATUS_ENUM_
} gd_status;

/// Warning sink: receives one complete message (no "geardyn: warning:" prefix, no newline).
typedef void (*gd_warn_fn)(void *ctx, const char *message);

/// Error record filled by every fallible function. Caller-owned; zero-initialise it
/// (`gd_error err = {0};`). `msg` is a complete sentence such as
/// "case.yaml:12: pair.face_width: must be > 0 m, got -0.1". Warnings that do not stop the
/// work go to `warn(warn_ctx, text)` when `warn` is set, and are dropped otherwise.
typedef struct gd_error {
  int code;         ///< gd_status of the failure, GD_OK if none
  char msg[512];    ///< human-readable message, empty if none
  gd_warn_fn warn;  ///< nullable warning sink
  void *warn_ctx;   ///< passed to warn
} gd_error;

/// Fixed text of a status code ("unknown status" for codes not in the list).
GD_API const char *gd_strerror(int code);

/// Name of a status code, e.g. "GD_ERANGE".
GD_API const char *gd_status_name(int code);

/// Free what the library allocated for the caller (the JSON texts of gd_json.h, the summary
/// text of gd_runner_summary_json). Nullable: p.
GD_API void gd_free(void *p);

/// Library version as major*10000 + minor*100 + patch (compare with GD_VERSION_NUMBER).
GD_API int gd_version_number(void);

/// Library version string, e.g. "0.1.0".
GD_API const char *gd_version_string(void);

#ifdef __cplusplus
}
#endif
#endif
