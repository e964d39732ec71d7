/* SPDX-License-Identifier: GPL-3.0-or-later */
/* spectrum.c: amplitude and order spectra on FFTW, peak picking and harmonic labels
   (doc/analysis.md, "Spectrum" and "Order spectrum") */
#define _POSIX_C_SOURCE 200809L
#include <fftw3.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_interp.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gd_internal.h"

/* FFTW's planner keeps global state and is not thread-safe (its execution is): every plan of
   the library is made and destroyed under this lock */
static pthread_mutex_t fftw_planner_lock = PTHREAD_MUTEX_INITIALIZER;

int gd_spectrum_compute(const double *x, size_t n, double dt, gd_spectrum *out, gd_error *err) {
  if (!out) GD_FAIL(err, GD_EINVAL, "spectrum: no output");
  out->n = 0;
  out->df = 0;
  out->amp = NULL;
  if (!x || n < 4) GD_FAIL(err, GD_EINVAL, "spectrum: need at least 4 samples, got %zu", n);
  if (!(dt > 0) || !isfinite(dt)) GD_FAIL(err, GD_EINVAL, "spectrum: sample step must be > 0");

  size_t nb = n / 2 + 1;
  double *in = fftw_malloc(sizeof(double) * n);
  fftw_complex *spec = fftw_malloc(sizeof(fftw_complex) * nb);
  double *amp = malloc(sizeof(double) * nb);
  if (!in || !spec || !amp) {
    fftw_free(in);
    fftw_free(spec);
    free(amp);
    GD_FAIL(err, GD_ENOMEM, "spectrum: out of memory for %zu samples", n);
  }

  /* plan first: FFTW_ESTIMATE does not touch the arrays, but keep the order anyway */
  pthread_mutex_lock(&fftw_planner_lock);
  fftw_plan plan = fftw_plan_dft_r2c_1d((int)n, in, spec, FFTW_ESTIMATE);
  pthread_mutex_unlock(&fftw_planner_lock);
  if (!plan) {
    fftw_free(in);
    fftw_free(spec);
    free(amp);
    GD_FAIL(err, GD_ENOMEM, "spectrum: FFTW could not plan %zu points", n);
  }

  /* remove the mean, then the periodic Hann window (its sum is exactly n/2) */
  double mean = 0;
  for (size_t i = 0; i < n; i++) mean += x[i];
  mean /= (double)n;
  double wsum = 0;
  for (size_t i = 0; i < n; i++) {
    double w = 0.5 * (1.0 - cos(2.0 * M_PI * (double)i / (double)n));
    wsum += w;
    in[i] = (x[i] - mean) * w;
  }
  fftw_execute(plan);

  /* one-sided amplitude: a sine A sin(2 pi k t / T) on bin k gives |X_k| = A wsum / 2 */
  for (size_t k = 0; k < nb; k++) {
    double mag = hypot(spec[k][0], spec[k][1]);
    bool edge = (k == 0) || (n % 2 == 0 && k == nb - 1);
    amp[k] = (edge ? 1.0 : 2.0) * mag / wsum;
  }

  pthread_mutex_lock(&fftw_planner_lock);
  fftw_destroy_plan(plan);
  pthread_mutex_unlock(&fftw_planner_lock);
  fftw_free(in);
  fftw_free(spec);

  out->n = nb;
  out->df = 1.0 / ((double)n * dt);
  out->amp = amp;
  return GD_OK;
}

void gd_spectrum_free(gd_spectrum *s) {
  if (!s) return;
  free(s->amp);
  s->amp = NULL;
  s->n = 0;
}

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

static int cmp_peak_amp(const void *a, const void *b) {
  double x = ((const gd_peak *)a)->amplitude, y = ((const gd_peak *)b)->amplitude;
  return (x < y) - (x > y);
}

/* median of the bins (the broadband floor); 0 when memory is short */
static double spectrum_median(const gd_spectrum *s) {
  double *tmp = malloc(sizeof(double) * s->n);
  if (!tmp) return 0;
  memcpy(tmp, s->amp, sizeof(double) * s->n);
  qsort(tmp, s->n, sizeof(double), cmp_double);
  double med = tmp[s->n / 2];
  free(tmp);
  return med;
}

size_t gd_spectrum_peaks(const gd_spectrum *s, double rel_threshold, gd_peak *peaks,
                         size_t max_peaks) {
  if (!s || !s->amp || s->n < 3 || !peaks || max_peaks == 0) return 0;
  double amax = 0;
  for (size_t k = 1; k < s->n; k++) amax = fmax(amax, s->amp[k]);
  if (!(amax > 0)) return 0;
  double floor_amp = 10.0 * spectrum_median(s);
  double thr = fmax(rel_threshold * amax, floor_amp);

  /* scan local maxima; keep the strongest max_peaks by replacing the weakest kept */
  size_t count = 0;
  for (size_t k = 1; k + 1 < s->n; k++) {
    double a = s->amp[k - 1], b = s->amp[k], c = s->amp[k + 1];
    if (!(b > a && b >= c && b >= thr)) continue;

    /* parabola through the log magnitudes of the three bins: vertex offset and height */
    double delta = 0, la = 0, lb = log(b), lc = 0, height = lb;
    if (a > 0 && c > 0) {
      la = log(a);
      lc = log(c);
      double den = la - 2.0 * lb + lc;
      if (den < 0) {
        delta = 0.5 * (la - lc) / den;
        height = lb - 0.25 * (la - lc) * delta;
      }
    }
    gd_peak pk = {.frequency = ((double)k + delta) * s->df, .amplitude = exp(height)};
    pk.label[0] = '\0';
    if (count < max_peaks) {
      peaks[count++] = pk;
    } else {
      size_t weakest = 0;
      for (size_t i = 1; i < count; i++)
        if (peaks[i].amplitude < peaks[weakest].amplitude) weakest = i;
      if (pk.amplitude > peaks[weakest].amplitude) peaks[weakest] = pk;
    }
  }
  qsort(peaks, count, sizeof(gd_peak), cmp_peak_amp);
  return count;
}

void gd_spectrum_label(gd_peak *peaks, size_t n, double f_mesh, double f_drive, double tol_hz) {
  if (!peaks) return;
  for (size_t i = 0; i < n; i++) {
    double f = peaks[i].frequency;
    peaks[i].label[0] = '\0';
    if (!(f_mesh > 0) || !(f_drive > 0) || !(tol_hz > 0)) continue;
    int kmax = (int)floor(f / f_mesh + 1.0);

    /* mesh harmonics first */
    int k = (int)lround(f / f_mesh);
    if (k >= 1 && fabs(f - k * f_mesh) <= tol_hz) {
      snprintf(peaks[i].label, sizeof peaks[i].label, "%dfm", k);
      continue;
    }
    /* then drive harmonics */
    int l = (int)lround(f / f_drive);
    if (l >= 1 && fabs(f - l * f_drive) <= tol_hz) {
      snprintf(peaks[i].label, sizeof peaks[i].label, "%dfT", l);
      continue;
    }
    /* then sidebands, the smallest |l| and then the smallest k; a sideband belongs to its
       mesh harmonic only within half the mesh spacing (l f_T <= f_m / 2) */
    bool found = false;
    for (int al = 1; al <= 12 && al * f_drive <= 0.5 * f_mesh && !found; al++) {
      for (int km = 1; km <= kmax + 1 && !found; km++) {
        for (int sgn = -1; sgn <= 1 && !found; sgn += 2) {
          double fc = km * f_mesh + sgn * al * f_drive;
          if (fc > 0 && fabs(f - fc) <= tol_hz) {
            snprintf(peaks[i].label, sizeof peaks[i].label, "%dfm%c%dfT", km,
                     sgn > 0 ? '+' : '-', al);
            found = true;
          }
        }
      }
    }
  }
}

void gd_order_label(gd_peak *peaks, size_t n, int z1, double tol_orders) {
  if (!peaks) return;
  for (size_t i = 0; i < n; i++) {
    double o = peaks[i].frequency;
    peaks[i].label[0] = '\0';
    if (z1 <= 0 || !(tol_orders > 0)) continue;
    long k = lround(o / z1);
    if (k >= 1 && fabs(o - (double)k * z1) <= tol_orders) {
      snprintf(peaks[i].label, sizeof peaks[i].label, "%ld mesh", k);
      continue;
    }
    long j = lround(o);
    if (j >= 1 && fabs(o - (double)j) <= tol_orders)
      snprintf(peaks[i].label, sizeof peaks[i].label, "%ld shaft", j);
  }
}

int gd_order_spectrum(const double *theta, const double *x, size_t n, size_t n_out,
                      gd_spectrum *out, gd_error *err) {
  if (!out) GD_FAIL(err, GD_EINVAL, "order spectrum: no output");
  out->n = 0;
  out->amp = NULL;
  out->df = 0;
  if (!theta || !x || n < 4) GD_FAIL(err, GD_EINVAL, "order spectrum: need at least 4 samples");
  for (size_t i = 1; i < n; i++)
    if (!(theta[i] > theta[i - 1]))
      GD_FAIL(err, GD_EINVAL, "order spectrum: the angle must increase strictly (sample %zu)", i);
  /* an integer number of revolutions keeps integer orders on bins */
  double revs = floor((theta[n - 1] - theta[0]) / (2.0 * M_PI));
  if (revs < 1) GD_FAIL(err, GD_EINVAL, "order spectrum: the angle spans less than a revolution");
  return gdi_order_spectrum_at(theta, x, n, theta[0], revs, n_out == 0 ? n : n_out, out, err);
}

int gdi_order_spectrum_at(const double *theta, const double *x, size_t n, double theta_start,
                          double revs, size_t n_out, gd_spectrum *out, gd_error *err) {
  out->n = 0;
  out->amp = NULL;
  out->df = 0;
  if (n < 4 || !(revs >= 1) || !(theta[0] <= theta_start))
    GD_FAIL(err, GD_EINVAL, "order spectrum: need 4 samples, a revolution, the start inside");
  if (n_out < 4) n_out = 4;
  double span = revs * 2.0 * M_PI, dth = span / (double)n_out;

  double *y = malloc(sizeof(double) * n_out);
  if (!y) GD_FAIL(err, GD_ENOMEM, "order spectrum: out of memory");

  /* cubic spline of x over the angle, evaluated on the uniform angle grid */
  gsl_set_error_handler_off(); /* GSL must return errors, never abort */
  gsl_interp *sp = gsl_interp_alloc(gsl_interp_cspline, n);
  gsl_interp_accel *acc = gsl_interp_accel_alloc();
  int rc = GD_OK;
  if (!sp || !acc || gsl_interp_init(sp, theta, x, n) != GSL_SUCCESS) {
    rc = gdi_fail(err, GD_ENOMEM, "order spectrum: spline setup failed");
  } else {
    for (size_t i = 0; i < n_out; i++) {
      double th = theta_start + (double)i * dth;
      if (th > theta[n - 1]) th = theta[n - 1];
      y[i] = gsl_interp_eval(sp, theta, x, th, acc);
    }
  }
  gsl_interp_accel_free(acc);
  gsl_interp_free(sp);

  /* the sample "time" is the angle in revolutions, so bins are in orders */
  if (rc == GD_OK) rc = gd_spectrum_compute(y, n_out, dth / (2.0 * M_PI), out, err);
  free(y);
  return rc;
}

void gd_spectrum_lines(const gd_spectrum *s, size_t *lines, double *floor_rel) {
  if (lines) *lines = 0;
  if (floor_rel) *floor_rel = 0;
  if (!s || !s->amp || s->n < 3) return;
  double amax = 0;
  for (size_t k = 1; k < s->n; k++) amax = fmax(amax, s->amp[k]);
  if (!(amax > 0)) return;
  size_t count = 0;
  for (size_t k = 1; k + 1 < s->n; k++)
    if (s->amp[k] > s->amp[k - 1] && s->amp[k] >= s->amp[k + 1] && s->amp[k] >= 1e-3 * amax)
      count++;
  if (lines) *lines = count;
  if (floor_rel) *floor_rel = spectrum_median(s) / amax;
}
