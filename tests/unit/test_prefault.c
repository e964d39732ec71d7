/* SPDX-License-Identifier: GPL-3.0-or-later */
/* test_prefault.c: a buffer faulted in on the second thread keeps what the caller writes
   into it meanwhile, and small buffers start nothing */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "gd_test.h"
#include "prefault.h"

int main(void) {
  /* small: no thread */
  char small[4096];
  GD_CHECK(gdi_prefault_start(small, sizeof small) == NULL);
  gdi_prefault_stop(NULL);

  /* 48 MiB, written in order while the pages are faulted in beside the writes (the thread
     may be ahead, beside or behind them): every value stays what was written */
  const size_t n = (size_t)48 << 17; /* doubles */
  double *buf = malloc(n * sizeof *buf);
  GD_CHECK(buf != NULL);
  if (!buf) return gd_test_summary();
  for (int pass = 0; pass < 3; pass++) {
    gdi_prefault *p = gdi_prefault_start(buf, n * sizeof *buf);
    for (size_t i = 0; i < n; i++) buf[i] = (double)i * 0.5 + pass;
    gdi_prefault_stop(p);
    size_t bad = 0;
    for (size_t i = 0; i < n; i++) bad += buf[i] != (double)i * 0.5 + pass;
    GD_CHECK_EQ_INT(bad, 0);
  }
  /* stopped at once, before it has gone far */
  gdi_prefault *p = gdi_prefault_start(buf + 1, n * sizeof *buf - 8);
  gdi_prefault_stop(p);
  free(buf);
  return gd_test_summary();
}
