/* SPDX-License-Identifier: GPL-3.0-or-later */
/* prefault.c: a caller's large row buffer faulted in by a second thread while the run fills
   it, so that the first touch of fresh memory (the kernel's zeroing and mapping of its pages)
   is not paid on the stepping thread */
#define _GNU_SOURCE /* madvise's MADV_POPULATE_WRITE */

#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdlib.h>
#include <sys/mman.h>
#include <unistd.h>

#include "prefault.h"

/* below this a buffer's faults cost less than starting a thread */
enum { PREFAULT_MIN = 16 << 20, PREFAULT_PIECE = 2 << 20 };

struct gdi_prefault {
  pthread_t thread;
  uintptr_t from, to;  /* page-aligned range */
  atomic_bool stop;
};

/* the pages in order, a piece at a time, until done, asked to stop, or refused (a kernel
   without MADV_POPULATE_WRITE): populating writes nothing to a page, so it may run behind or
   beside the run that fills the buffer */
static void *prefault_main(void *arg) {
  gdi_prefault *p = arg;
#if defined(MADV_POPULATE_WRITE)
  for (uintptr_t a = p->from; a < p->to && !atomic_load(&p->stop); a += PREFAULT_PIECE) {
    size_t len = p->to - a < PREFAULT_PIECE ? p->to - a : PREFAULT_PIECE;
    if (madvise((void *)a, len, MADV_POPULATE_WRITE) != 0) break;
  }
#endif
  return NULL;
}

gdi_prefault *gdi_prefault_start(void *buf, size_t bytes) {
#if defined(MADV_POPULATE_WRITE)
  if (!buf || bytes < PREFAULT_MIN) return NULL;
  long page = sysconf(_SC_PAGESIZE);
  if (page <= 0) return NULL;
  gdi_prefault *p = malloc(sizeof *p);
  if (!p) return NULL;
  uintptr_t a = (uintptr_t)buf, mask = (uintptr_t)page - 1;
  p->from = a & ~mask;
  p->to = (a + bytes + mask) & ~mask;
  atomic_init(&p->stop, false);
  /* every signal blocked in the thread: they stay the caller's */
  sigset_t all, old;
  sigfillset(&all);
  pthread_sigmask(SIG_SETMASK, &all, &old);
  int rc = pthread_create(&p->thread, NULL, prefault_main, p);
  pthread_sigmask(SIG_SETMASK, &old, NULL);
  if (rc != 0) {
    free(p);
    return NULL;
  }
  return p;
#else
  (void)buf;
  (void)bytes;
  return NULL;
#endif
}

void gdi_prefault_stop(gdi_prefault *p) {
  if (!p) return;
  atomic_store(&p->stop, true);
  pthread_join(p->thread, NULL);
  free(p);
}
