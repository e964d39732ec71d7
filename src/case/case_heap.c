/* SPDX-License-Identifier: GPL-3.0-or-later */
/* case_heap.c: cases on the heap, for callers that cannot size the library's structs
   (gd_embed.h); gd_free, which frees what they and the other texts get, is in status.c */
#include <stdlib.h>
#include <string.h>

#include "gd_internal.h"

gd_case *gd_case_new(void) {
  gd_case *c = calloc(1, sizeof *c);
  if (c) gd_case_default(c);
  return c;
}

void gd_case_delete(gd_case *c) { free(c); }

gd_case *gd_case_clone(const gd_case *c) {
  if (!c) return NULL;
  gd_case *d = malloc(sizeof *d);
  if (d) memcpy(d, c, sizeof *d);
  return d;
}
