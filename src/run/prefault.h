/* SPDX-License-Identifier: GPL-3.0-or-later */
/* prefault.h: a large buffer faulted in on a second thread (prefault.c) */
#ifndef GEARDYN_SRC_PREFAULT_H_
#define GEARDYN_SRC_PREFAULT_H_

#include <stddef.h>

/* start faulting in the pages of buf[0..bytes) for writing, in order, on a thread of its
   own; NULL (nothing started) for a buffer under 16 MiB, where the system cannot, or when
   no thread can be made. The buffer's contents are never changed. */
typedef struct gdi_prefault gdi_prefault;
gdi_prefault *gdi_prefault_start(void *buf, size_t bytes);

/* stop (at the next 2 MiB piece) and join; nullable */
void gdi_prefault_stop(gdi_prefault *p);

#endif
