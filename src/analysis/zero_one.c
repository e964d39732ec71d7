/* SPDX-License-Identifier: GPL-3.0-or-later */
/* zero_one.c: the 0-1 test for chaos (Gottwald & Melbourne 2004; SIAM J. Appl. Dyn. Syst. 8, 2009) */
#include <gsl/gsl_errno.h>
#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdlib.h>

#include "gd_internal.h"

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* K_c for one c: translation variables p, q, the mean square displacement M_c(n) for
   n = 1..ncut (mean over the N - n available pairs), the oscillatory term removed (D_c), and
   the correlation of D_c(n) with n */
static double k_of_c(const double *phi, size_t N, size_t ncut, double c, double mean,
                     double *p, double *q, double *D) {
  double ps = 0, qs = 0;
  for (size_t j = 0; j < N; j++) {
    double arg = (double)(j + 1) * c;
    ps += phi[j] * cos(arg);
    qs += phi[j] * sin(arg);
    p[j] = ps;
    q[j] = qs;
  }
  for (size_t n = 1; n <= ncut; n++) {
    double m = 0;
    size_t cnt = N - n;
    for (size_t j = 0; j < cnt; j++) {
      double dp = p[j + n] - p[j], dq = q[j + n] - q[j];
      m += dp * dp + dq * dq;
    }
    m /= (double)cnt;
    double vosc = mean * mean * (1.0 - cos((double)n * c)) / (1.0 - cos(c));
    D[n - 1] = m - vosc;
  }

  /* Pearson correlation of (n, D_c(n)) */
  double sx = 0, sy = 0;
  for (size_t n = 1; n <= ncut; n++) {
    sx += (double)n;
    sy += D[n - 1];
  }
  double mx = sx / (double)ncut, my = sy / (double)ncut;
  double cxy = 0, cxx = 0, cyy = 0;
  for (size_t n = 1; n <= ncut; n++) {
    double dx = (double)n - mx, dy = D[n - 1] - my;
    cxy += dx * dy;
    cxx += dx * dx;
    cyy += dy * dy;
  }
  if (!(cyy > 0)) return 0.0; /* constant D_c: no growth at all, regular */
  return cxy / sqrt(cxx * cyy);
}

int gd_zero_one_test(const double *phi, size_t n, size_t n_c, unsigned long seed,
                     gd_zero_one *out, gd_error *err) {
  if (!out) GD_FAIL(err, GD_EINVAL, "0-1 test: no output");
  out->K = GD_NAN;
  out->K_q1 = out->K_q3 = GD_NAN;
  out->samples = n;
  out->n_cut = 0;
  if (!phi || n < 20) GD_FAIL(err, GD_EINVAL, "0-1 test: need at least 20 samples, got %zu", n);
  for (size_t j = 0; j < n; j++)
    if (!isfinite(phi[j])) GD_FAIL(err, GD_EINVAL, "0-1 test: sample %zu is not finite", j);
  if (n_c == 0) n_c = 100;

  /* n_cut = N/10 as the 2009 notes recommend, so each M_c(n) averages >= 0.9 N pairs */
  size_t ncut = n / 10;
  out->n_cut = ncut;
  double mean = 0;
  for (size_t j = 0; j < n; j++) mean += phi[j];
  mean /= (double)n;

  double *p = malloc(sizeof(double) * n), *q = malloc(sizeof(double) * n);
  double *D = malloc(sizeof(double) * ncut), *Kc = malloc(sizeof(double) * n_c);
  gsl_set_error_handler_off(); /* GSL must return errors, never abort */
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  if (!p || !q || !D || !Kc || !rng) {
    free(p);
    free(q);
    free(D);
    free(Kc);
    if (rng) gsl_rng_free(rng);
    GD_FAIL(err, GD_ENOMEM, "0-1 test: out of memory for %zu samples", n);
  }
  gsl_rng_set(rng, seed);

  /* c uniform in (pi/5, 4 pi/5): away from the resonances c = 0 and c = pi */
  for (size_t i = 0; i < n_c; i++) {
    double c = M_PI / 5.0 + gsl_rng_uniform_pos(rng) * (3.0 * M_PI / 5.0);
    Kc[i] = k_of_c(phi, n, ncut, c, mean, p, q, D);
  }

  /* the median is robust to the few c near a resonance of a regular signal */
  qsort(Kc, n_c, sizeof(double), cmp_double);
  out->K = (n_c % 2) ? Kc[n_c / 2] : 0.5 * (Kc[n_c / 2 - 1] + Kc[n_c / 2]);
  out->K_q1 = Kc[n_c / 4];
  out->K_q3 = Kc[(3 * n_c) / 4];

  gsl_rng_free(rng);
  free(p);
  free(q);
  free(D);
  free(Kc);
  return GD_OK;
}
