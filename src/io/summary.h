/* SPDX-License-Identifier: GPL-3.0-or-later */
/* summary.h: the writer of summary.json (its reader is gd_summary_read of gd_summary.h) */
#ifndef GEARDYN_SRC_SUMMARY_H_
#define GEARDYN_SRC_SUMMARY_H_

#include "gd_internal.h"

/* write s as summary.json to path, atomically (path.tmp, fsync, rename), with the case c
   (gd_case_write_json, less its "source") under "case" (null if it cannot be produced).
   The keys and their order come from the table gd_summary_read reads by; message and t_stop
   are written only when s->message is not empty. Numbers are written in the shortest form
   that reads back to the same double, non-finite ones as null. GD_ENOMEM, GD_EIO. */
int gdi_summary_write(const char *path, const gd_case *c, const gd_summary *s, gd_error *err);

/* the text gdi_summary_write writes (final newline included), malloc'd into *text (free it),
   its length in *len (nullable). GD_ENOMEM */
int gdi_summary_text(const gd_case *c, const gd_summary *s, char **text, size_t *len,
                     gd_error *err);

/* the fatigue spectra f as the object of summary.json's "steady_state/fatigue" and of
   analysis.json's "fatigue" (doc/analysis.md, "Fatigue load spectra"); null when
   !f->present; NULL when out of memory */
struct cJSON *gdi_fatigue_json(const gd_fatigue *f);

#endif
