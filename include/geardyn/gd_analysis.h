/* SPDX-License-Identifier: GPL-3.0-or-later */
/* gd_analysis.h: spectra, impact regimes, the 0-1 test, Lyapunov exponents and the regime (doc/analysis.md) */
#ifndef GEARDYN_GD_ANALYSIS_H_
#define GEARDYN_GD_ANALYSIS_H_

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

#include "gd_case.h"
#include "gd_status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---------------------------------------------------------------- spectra (spectrum.c) */

/// One-sided amplitude spectrum. Owns amp; free with gd_spectrum_free.
typedef struct gd_spectrum {
  size_t n;      ///< bins, N/2 + 1 for N input samples
  double df;     ///< bin width, 1/(N dt): Hz for time signals, orders for angle signals
  double *amp;   ///< n amplitudes: a sine of amplitude A on a bin reads A
} gd_spectrum;

/// Amplitude spectrum of x[0..n-1] sampled every dt: mean removed, Hann window, scaled by
/// 2/sum(w) so that a pure sine on a bin gives its amplitude. FFTW r2c, plan made per call
/// with FFTW_ESTIMATE under a process-wide lock (FFTW's planner is not thread-safe; its
/// execution is). n >= 4. out is overwritten (free a previous spectrum first). GD_EINVAL,
/// GD_ENOMEM. Nullable: err.
GD_API int gd_spectrum_compute(const double *x, size_t n, double dt, gd_spectrum *out,
                               gd_error *err);
/// Free the bins of s (nullable; s is left empty).
GD_API void gd_spectrum_free(gd_spectrum *s);

/// A spectral line.
typedef struct gd_peak {
  double frequency;  ///< Hz (or order), parabolic interpolation of log magnitude
  double amplitude;  ///< signal units, interpolated
  char label[40];    ///< e.g. "1fm", "2fT", "1fm-1fT" (orders: "1 mesh", "3 shaft"); "" if none
} gd_peak;

/// Local maxima of s above rel_threshold times the largest bin (and above 10 times the
/// median bin, the broadband floor), strongest first, at most max_peaks. Returns the count.
GD_API size_t gd_spectrum_peaks(const gd_spectrum *s, double rel_threshold, gd_peak *peaks,
                                size_t max_peaks);

/// Label peaks (Hz) as mesh harmonics "kfm" (k f_m), drive harmonics "kfT" or sidebands
/// "kfm+lfT" / "kfm-lfT" (|l| <= 12 and l f_T <= f_m / 2), when within tol_hz of the
/// combination; mesh harmonics win over drive harmonics over sidebands (smallest |l| first).
/// f_m or f_T <= 0 disables it.
GD_API void gd_spectrum_label(gd_peak *peaks, size_t n, double f_mesh, double f_drive,
                              double tol_hz);

/// Label peaks of an order spectrum: "k mesh" at k z1, "k shaft" at other integer orders.
GD_API void gd_order_label(gd_peak *peaks, size_t n, int z1, double tol_orders);

/// Order spectrum: resample x(t) uniformly in the absolute angle theta(t) (rad, strictly
/// increasing) with a GSL cubic spline over an integer number of revolutions (at least one),
/// n_out samples (0: as many as the input), then gd_spectrum_compute with bins in orders
/// (cycles per revolution). GD_EINVAL if theta is not increasing or spans < 1 revolution.
GD_API int gd_order_spectrum(const double *theta, const double *x, size_t n, size_t n_out,
                             gd_spectrum *out, gd_error *err);

/// Spectral evidence: lines above 1e-3 of the largest, and the floor (median bin / largest).
GD_API void gd_spectrum_lines(const gd_spectrum *s, size_t *lines, double *floor_rel);

/* ------------------------------------------------------------ impact regimes (regime.c) */

/// Impact regimes per period (the strobe's; Kahraman & Singh 1990: the drive's) from p(t).
typedef struct gd_impacts {
  size_t periods;               ///< complete periods analysed
  size_t none;                  ///< periods with p > b throughout
  size_t single_sided;          ///< periods that enter |p| <= b but never p < -b
  size_t double_sided;          ///< periods that reach p < -b
  double contact_loss_fraction; ///< fraction of time with p <= b (drive side open)
  double back_contact_fraction; ///< fraction of time with p < -b
  size_t separations;           ///< entries into p <= b from p > b
  double separations_per_mesh_cycle; ///< separations / mesh cycles (0 if mesh_cycles <= 0)
} gd_impacts;

/// Classify t[0..n-1], p[] (increasing t) per period [t0 + j T, t0 + (j+1) T) with half
/// backlash b >= 0. Time fractions assume p linear between samples, over [t0, t0 + periods T].
/// mesh_cycles: mesh cycles within that span (for the per-cycle rate). GD_EINVAL.
GD_API int gd_impacts_compute(const double *t, const double *p, size_t n, double b,
                              double t0, double period, double mesh_cycles, gd_impacts *out,
                              gd_error *err);

/// Smallest N in 1..max_period with |x[j+N] - x[j]| <= rel_tol * scale for every j. scale is
/// the size of the motion (e.g. the peak-to-peak of the observable over the window); scale
/// <= 0 uses the spread max x - min x of the samples (a constant sequence is period 1). 0 if
/// none; *residual (nullable) receives max |x[j+N] - x[j]| / scale of the best N. Needs
/// n >= 2 max_period samples, else 0.
GD_API int gd_poincare_period(const double *x, size_t n, int max_period, double rel_tol,
                              double scale, double *residual);

/* ------------------------------------------------------------ 0-1 test (zero_one.c) */

/// Result of the 0-1 test.
typedef struct gd_zero_one {
  double K;         ///< median of K_c over the c values: ~0 regular, ~1 chaotic
  double K_q1, K_q3;///< quartiles of K_c (spread over c)
  size_t samples;   ///< N
  size_t n_cut;     ///< largest n of D_c(n), N/10
} gd_zero_one;

/// Gottwald & Melbourne 0-1 test (2004; 2009 notes) on phi[0..n-1] (n >= 20): modified mean
/// square displacement D_c with the oscillatory term removed, K_c = corr(n, D_c(n)),
/// n_c values of c uniform in (pi/5, 4 pi/5) from a GSL mt19937 seeded with seed (0: 100 c).
GD_API int gd_zero_one_test(const double *phi, size_t n, size_t n_c, unsigned long seed,
                            gd_zero_one *out, gd_error *err);

/* ------------------------------------------------------------ the regime (regime.c) */

enum {
  GD_REGIME_MAX_PERIOD = 16,   ///< longest period the periodicity test looks for
  GD_REGIME_MIN_SAMPLES = 20   ///< fewest Poincaré samples the 0-1 test is run on
};

/// The regime of a steady motion with the evidence that decided it (doc/analysis.md).
typedef struct gd_regime {
  char regime[32];          ///< "periodic-N", "quasi-periodic" or "chaotic"
  char reason[200];         ///< one sentence naming the deciding evidence
  int period;               ///< periodicity test result (0: none up to period_max)
  int period_max;           ///< longest period tested, min(GD_REGIME_MAX_PERIOD, n / 2)
  double period_residual;   ///< relative residual of the best period (NaN if not tested)
  gd_zero_one zero_one;     ///< K (and quartiles) NaN with fewer than GD_REGIME_MIN_SAMPLES
} gd_regime;

/// Classify the motion from its Poincaré samples x[0..n-1] (one observable, one sample per
/// strobe period over the steady window) and the largest Lyapunov exponent (NaN: not
/// computed) with its uncertainty (NaN: taken as 0). The one rule that `geardyn analyze` and
/// the sweeps use:
///   1. `periodic-N` when the samples repeat after N <= min(16, n/2) periods to 1e-3 of
///      scale (the observable's peak-to-peak over the window; <= 0: the samples' spread),
///   2. else `chaotic` when the 0-1 test (n >= 20, seed for its c values) gives K > 0.5 and
///      the exponent is positive beyond its uncertainty, or was not computed,
///   3. else `quasi-periodic` (also when too few samples leave only this answer; the reason
///      says so).
/// A 0-1 test that cannot run is a warning through err (K stays NaN), not an error.
/// GD_EINVAL only for a NULL out or x with n > 0. Nullable: err.
GD_API int gd_regime_classify(const double *x, size_t n, double scale, unsigned long seed,
                              double lyapunov, double lyapunov_err, gd_regime *out,
                              gd_error *err);

/// gd_regime_classify of samples taken by strobe (gd_case_strobe of the run's case), whose
/// period the reason names: "drive period(s)", "mesh period(s)" or "revolution(s)".
/// gd_regime_classify is this with GD_STROBE_DRIVE.
GD_API int gd_regime_classify_strobe(const double *x, size_t n, double scale,
                                     unsigned long seed, double lyapunov, double lyapunov_err,
                                     gd_strobe strobe, gd_regime *out, gd_error *err);

/* ------------------------------------------------------------ Lyapunov (lyapunov.c) */

/// Two trajectories (0 = reference, 1 = perturbed copy) of a system of dimension dim.
typedef struct gd_lyap_ops {
  size_t dim;  ///< state dimension
  /// advance trajectory which from its current time to t; 0 or a gd_status
  int (*advance)(void *ctx, int which, double t, gd_error *err);
  /// copy the state of trajectory which into x[dim]
  void (*get)(void *ctx, int which, double *x);
  /// replace the state of trajectory which at time t by x[dim]; 0 or a gd_status
  int (*set)(void *ctx, int which, double t, const double *x, gd_error *err);
  /// nullable: remove neutral directions from a difference dx[dim] in place
  void (*project)(void *ctx, double *dx);
  /// nullable: norm of a difference (NULL: Euclidean)
  double (*norm)(void *ctx, const double *dx);
} gd_lyap_ops;

/// Options of the Benettin estimate.
typedef struct gd_lyap_opts {
  double t0;             ///< start time (both trajectories are there, or will be set there)
  double interval;       ///< time between renormalisations (> 0)
  size_t intervals;      ///< number of renormalisations (>= 4)
  double separation;     ///< d0 in the metric of norm (> 0)
  unsigned long seed;    ///< random initial direction (GSL mt19937)
  double tail_fraction;  ///< last part of the window that the slope is fitted on (0: 0.5)
} gd_lyap_opts;

/// Largest exponent: the fitted slope of the accumulated log growth, with its standard error,
/// and the running value as a diagnostic (doc/analysis.md).
typedef struct gd_lyap_result {
  double largest;      ///< 1/(time unit): least-squares slope of S(t) = sum_k ln(d_k/d0) over the tail
  double uncertainty;  ///< standard error of that slope, batch means of the increments (8 blocks)
  double block_stderr; ///< standard error of 8 block means over the whole window (comparison only)
  double window;       ///< time covered, intervals * interval
  double interval;     ///< time between renormalisations
  size_t intervals;    ///< renormalisations done
  double running_final;  ///< S(T)/T, the final running estimate (not the fit)
  double running_spread; ///< half the range of S(t)/t over the tail (not the fit's error)
  double fit_offset;     ///< intercept of the fit at t0: ln of the initial alignment (<= ~0)
  double fit_from;       ///< time from t0 where the fitted tail starts
  size_t fit_blocks;     ///< blocks of the standard error (0: too few intervals, uncertainty NaN)
} gd_lyap_result;

/// Benettin two-trajectory estimate: the reference is at t0 (state from get(0)); the copy is
/// set to it plus separation along a random direction (projected), both are advanced by
/// interval, the difference is projected, measured, logged and rescaled to separation.
/// The exponent is the least-squares slope of the accumulated log growth against time over
/// the last tail_fraction of the window (the constant alignment offset drops out), its
/// uncertainty the slope's standard error from batch means of the increments.
/// running (nullable) receives intervals values of the running estimate S(t_k)/(t_k - t0)
/// (the last one is out->running_final). GD_EINVAL, or the callbacks' codes.
GD_API int gd_lyapunov_benettin(const gd_lyap_ops *ops, void *ctx, const gd_lyap_opts *opts,
                                double *running, gd_lyap_result *out, gd_error *err);

/// The running estimate of the largest exponent, decimated for plots and analysis.json.
enum { GD_LYAP_RUNNING_MAX = 500 };
typedef struct gd_lyap_running {
  size_t n;                             ///< points kept, <= GD_LYAP_RUNNING_MAX
  double t[GD_LYAP_RUNNING_MAX];        ///< s, time of the re-run at the renormalisation
  double estimate[GD_LYAP_RUNNING_MAX]; ///< 1/s, running estimate there
} gd_lyap_running;

/* ------------------------------------------------ fatigue load spectra (fatigue.c) */

/* doc/analysis.md, "Fatigue load spectra". Every accumulator is plain data of fixed size
 * (no pointers, no allocation): it is filled one sample at a time, online during a run or
 * from arrays, and the two give the same bits for the same samples. Its bins lie on a grid
 * anchored at 0 of width 2^scale (in the signal's unit): bin k is [k w, (k + 1) w). The grid
 * starts about 1/1024 of the first sample's magnitude wide (the power of two 2^(e - 10) for
 * a first sample in [2^e, 2^(e+1)); 2^-30 for 0) and doubles, merging bins pairwise, when
 * the values seen so far would span more bins than it holds, so that its width is the finest
 * one at which the whole range fits: no range is needed in advance. */

enum {
  GD_LDD_BINS = 64,             ///< bins of a load duration distribution
  GD_RAINFLOW_RANGE_BINS = 32,  ///< range bins of a rainflow matrix
  GD_RAINFLOW_MEAN_BINS = 32,   ///< mean bins of a rainflow matrix
  GD_RAINFLOW_STACK = 512       ///< reversals kept unclosed at most (the residue)
};

/// One axis of bins: bin k = [k 2^scale, (k + 1) 2^scale) sits in slot k - k0; kmin..kmax
/// are the bins holding something (kmin > kmax: none yet).
typedef struct gd_bin_axis {
  int scale;                        ///< the width's exponent (INT_MIN: not set yet)
  double inv, width;                ///< 2^-scale and 2^scale, exact
  long long k0, kmin, kmax;
  double qlo, qhi;                  ///< kmin and kmax + 1 as doubles (none in use: +inf, -inf)
} gd_bin_axis;

/// A load duration distribution (LDD): the time spent, and the revolutions gear 1 turned,
/// with the signal in each bin.
typedef struct gd_ldd {
  gd_bin_axis axis;
  double time_s[GD_LDD_BINS];       ///< s, by slot
  double revolutions[GD_LDD_BINS];  ///< gear-1 revolutions, by slot
  double total_time_s, total_revolutions;
  bool pending;                     ///< gd_ldd_step's last sample holds a half step not yet
  double pending_x, pending_time, pending_revolutions;  ///< added (gd_ldd_flush adds it)
} gd_ldd;

/// Start an empty distribution.
GD_API void gd_ldd_init(gd_ldd *d);

/// Add time_s and revolutions at the value x (finite; a non-finite x is ignored).
GD_API void gd_ldd_add(gd_ldd *d, double x, double time_s, double revolutions);

/// Add the half step gd_ldd_step holds at its last sample (until the next step brings that
/// sample's other half): before the bins are read. gd_fatigue_finish does it.
GD_API void gd_ldd_flush(gd_ldd *d);

/// One step of a sampled series from (ta, xa, wa) to (tb, xb, wb), w the gear-1 speed in
/// rad/s: the part of the step at or after from (none if tb < from), half of it at either
/// end's value with that end's revolutions (the trapezoid rule, as the summary's other time
/// integrals). Steps come in order; one that starts at the last one's end value adds that
/// sample's two halves at once (one bin look-up per sample).
GD_API void gd_ldd_step(gd_ldd *d, double from, double ta, double xa, double wa, double tb,
                        double xb, double wb);

/// The bins in use (after gd_ldd_flush): their count (0 if none), the first bin's lower edge
/// and the width; bin i of them is slot d->axis.kmin - d->axis.k0 + i.
GD_API size_t gd_ldd_bins(const gd_ldd *d, double *first_edge, double *width);

/// A rainflow count (ASTM E1049-85 §5.4.4, the three-point method with the residue counted
/// as half cycles) binned into a matrix of range x mean, with the damage sum of the cycles.
/// Every reversal is counted (no dead band): a sample is a reversal where the signal turns
/// (equal successive samples are one level), and the first and the last samples are.
typedef struct gd_rainflow {
  double sn_exponent;                  ///< m of the damage sum
  gd_bin_axis range, mean;             ///< range bins from k0 = 0; mean bins
  unsigned long long half[GD_RAINFLOW_RANGE_BINS][GD_RAINFLOW_MEAN_BINS]; ///< half cycles
  unsigned long long half_cycles;      ///< all half cycles counted (a full cycle is 2)
  double damage_range;                 ///< the largest range counted
  double damage;                       ///< sum of half cycles x (S / damage_range)^m
  unsigned long long capped;           ///< reversals closed as half cycles on a full stack
  int started, dir;                    ///< a sample seen; the signal's direction (+1, -1, 0)
  double last;                         ///< the last sample
  size_t depth;                        ///< reversals on the stack
  double stack[GD_RAINFLOW_STACK];     ///< the unclosed reversals, oldest first
  bool finished;                       ///< gd_rainflow_finish done: no more samples
} gd_rainflow;

/// Start an empty count for S-N exponent m (the damage sum's).
GD_API void gd_rainflow_init(gd_rainflow *r, double sn_exponent);

/// Add one sample (a non-finite one, or any after gd_rainflow_finish, is ignored). Cycles
/// close as reversals come; when GD_RAINFLOW_STACK reversals stay unclosed, the oldest
/// range is counted as a half cycle (as ASTM counts a range holding the starting point) and
/// r->capped counts it.
GD_API void gd_rainflow_add(gd_rainflow *r, double x);

/// End of the signal: the last sample is a reversal, and the ranges left unclosed (the
/// residue) count as half cycles.
GD_API void gd_rainflow_finish(gd_rainflow *r);

/// The count of x[0..n-1] (finite), finished. GD_EINVAL on a NULL or non-finite input or an
/// exponent outside (1, 50]. Nullable: err.
GD_API int gd_rainflow_count(const double *x, size_t n, double sn_exponent, gd_rainflow *out,
                             gd_error *err);

/// The damage-equivalent load: the constant range that in n_eq cycles does the damage of the
/// counted ones, (sum_i n_i S_i^m / n_eq)^(1/m), n_i counting a half cycle 1/2; 0 without
/// cycles, NaN if n_eq <= 0.
GD_API double gd_rainflow_del(const gd_rainflow *r, double n_eq);

/// The cycles of range bin i (0 <= i < GD_RAINFLOW_RANGE_BINS) and mean bin j in use (j from
/// the first mean bin in use): half cycles / 2.
GD_API double gd_rainflow_cycles(const gd_rainflow *r, size_t i, size_t j);

/// The range bins in use (from 0 to the largest range's bin; 0 if none) and their width;
/// the mean bins in use, the first's lower edge and their width.
GD_API size_t gd_rainflow_range_bins(const gd_rainflow *r, double *width);
GD_API size_t gd_rainflow_mean_bins(const gd_rainflow *r, double *first_edge, double *width);

/// The fatigue load spectra of a run's steady window: the LDD of the drive torque T1 and of
/// the mesh force, the rainflow count of the mesh force, and its damage-equivalent load
/// with the gear-1 revolutions in the window as the reference cycle count.
typedef struct gd_fatigue {
  bool present;               ///< computed (false: none, e.g. no sample in the window)
  gd_ldd torque;              ///< T1, N m
  gd_ldd force;               ///< mesh force, N
  gd_rainflow rainflow;       ///< mesh force, N, finished
  double sn_exponent;         ///< m
  double reference_cycles;    ///< N_eq: gear-1 revolutions in the window
  double del;                 ///< N, gd_rainflow_del(rainflow, N_eq)
} gd_fatigue;

/// Start empty spectra (an accumulator: present false until gd_fatigue_finish) for S-N
/// exponent m.
GD_API void gd_fatigue_init(gd_fatigue *f, double sn_exponent);

/// One step of a run or series from ta to tb: T1 (N m), the mesh force (N) and gear 1's
/// absolute speed (rad/s) at either end; both distributions as gd_ldd_step does each. The
/// rainflow count takes the samples in the window by gd_rainflow_add(&f->rainflow, F).
GD_API void gd_fatigue_step(gd_fatigue *f, double from, double ta, double T1a, double Fa,
                            double wa, double tb, double T1b, double Fb, double wb);

/// After the last sample: the held half steps added, the rainflow count finished,
/// present (time in the window), N_eq from the torque's revolutions and the DEL. No more
/// steps or samples after it (work on a copy to go on).
GD_API void gd_fatigue_finish(gd_fatigue *f);

/// The spectra of n samples at times t (increasing) over the window t >= from: T1 (N m), the
/// mesh force (N) and gear 1's absolute speed omega1 (rad/s, the rigid speed included: the
/// time series' dthx1); gd_fatigue_step on each step, the rainflow count on the samples in
/// the window, then gd_fatigue_finish. GD_EINVAL on a NULL input, a non-finite value, or an
/// exponent outside (1, 50]. Nullable: err.
GD_API int gd_fatigue_series(const double *t, const double *T1, const double *force,
                             const double *omega1, size_t n, double from, double sn_exponent,
                             gd_fatigue *out, gd_error *err);

/* ------------------------------------------------------------ the whole analysis (analyze.c) */

enum { GD_ANALYSIS_MAX_PEAKS = 24 };

/// Options of gd_analyze.
typedef struct gd_analyze_opts {
  bool lyapunov;              ///< re-run the case for the exponent (slow part)
  double lyapunov_max_s;      ///< cap on the simulated window of the re-run (s), 0: 2 s
  const char *observable;     ///< column for spectrum, 0-1 test, periodicity (NULL: "dte")
  bool write_json;            ///< write OUTDIR/analysis.json (atomically)
  size_t spectrum_samples_max; ///< the most samples one spectrum takes, at least 64 (0:
                              ///< 2^20): a longer window is cut into the fewest equal
                              ///< segments of at most this many, their spectra averaged
} gd_analyze_opts;

/// Default options: lyapunov on, cap 2 s, observable dte, write_json on, segments of at most
/// 2^20 samples.
GD_API void gd_analyze_opts_default(gd_analyze_opts *o);

/// Everything analyze reports (doc/analysis.md, JSON keys).
typedef struct gd_analysis {
  char regime[32];            ///< "periodic-N", "quasi-periodic" or "chaotic"
  char reason[200];           ///< one sentence naming the deciding evidence
  char observable[16];
  double window_from, window_to; ///< s, the steady-state window (integer strobe periods)
  double drive_period;        ///< s, 2 pi / omega_T (NaN without a drive ripple)
  double mesh_frequency;      ///< Hz, z1 mean speed / 2 pi over the window
  double drive_frequency;     ///< Hz (0 without a drive ripple)
  int period;                 ///< periodicity test result (0: none up to period_max)
  int period_max;             ///< longest period tested, min(16, samples / 2)
  double period_residual;     ///< relative residual of the best period
  size_t poincare_samples;
  gd_zero_one zero_one;       ///< K is NaN when too few samples
  bool lyapunov_done;
  gd_lyap_result lyapunov;    ///< 1/s
  gd_impacts impacts;
  size_t n_peaks;
  gd_peak peaks[GD_ANALYSIS_MAX_PEAKS];  ///< spectrum lines, Hz
  double resolution_hz;       ///< Hz, one segment's bin width
  size_t spectrum_segments;   ///< segments averaged by both spectra: 1, or more for a window
                              ///< of over 2^20 samples (doc/analysis.md, "Long runs")
  size_t spectral_lines;      ///< lines above 1e-3 of the largest
  double broadband_floor;     ///< median bin / largest
  size_t n_order_peaks;
  gd_peak order_peaks[GD_ANALYSIS_MAX_PEAKS];  ///< order spectrum lines, orders
  double order_resolution;
  gd_lyap_running lyapunov_running;  ///< running estimate (n = 0 when not computed)
  bool lyapunov_load_closed;  ///< the copies each ran the load law (its Filippov sliding mode), not a shared T2(t)
  bool lyapunov_load_relay;   ///< that law is the relay (sliding under Filippov), not a smooth one
  char run_status[16];        ///< of OUTDIR's summary.json: complete, interrupted, diverged; ""
                              ///< when there is none (a run killed before it finished)
  bool partial;               ///< the run did not complete: analysed as far as it went
  char strobe[16];            ///< the Poincaré samples' strobe: drive, mesh or revolution
  double strobe_period;       ///< s, its period: drive_period, or the mean spacing of an
                              ///< angle strobe's samples in the window
  gd_fatigue fatigue;         ///< load spectra over the series' rows from window_from to
                              ///< the last row (doc/analysis.md, "Fatigue load spectra")
} gd_analysis;

/// Analyse OUTDIR (case.yaml, timeseries, poincare.csv): spectra, impacts, 0-1 test,
/// periodicity, Lyapunov (optional re-run), regime; writes OUTDIR/analysis.json when asked.
/// Nullable: opts (defaults), err.
GD_API int gd_analyze(const char *outdir, const gd_analyze_opts *opts, gd_analysis *out,
                      gd_error *err);

/// The spectra of gd_analyze alone, with their bins: OUTDIR's steady window, its spectrum and
/// order spectrum (the same segments, resampling and peaks as gd_analyze; no impacts,
/// fatigue, 0-1 test or Lyapunov, and nothing written). out gets the window's and the
/// spectra's fields (the rest cleared); *spectrum and *order (nullable) own their bins (free
/// with gd_spectrum_free); *order is left empty, with a warning, when gear 1 turns less than
/// a revolution in the window. In memory bounded whatever the duration (doc/analysis.md,
/// "Long runs"). Nullable: opts (defaults), err.
GD_API int gd_analyze_spectra(const char *outdir, const gd_analyze_opts *opts,
                              gd_analysis *out, gd_spectrum *spectrum, gd_spectrum *order,
                              gd_error *err);

/// Largest Lyapunov exponent transverse to the free rotation of case c (doc/analysis.md,
/// Largest Lyapunov exponent): a re-run with located events, the reference's T2(t) shared by
/// the copy (open loop), the mass-weighted (q, v) metric. Window: from steady_state_from for duration_s (<= 0: the
/// case's analysis.lyapunov_duration or its steady window, capped at max_s).
GD_API int gd_lyapunov_gear(const gd_case *c, double duration_s, double max_s,
                            gd_lyap_result *out, gd_error *err);

/// gd_lyapunov_gear, also returning the running estimate: at most GD_LYAP_RUNNING_MAX of
/// its renormalisations, evenly spread by index and always including the last (whose
/// estimate is out->running_final; out->largest is the fitted slope). running->n is 0 on failure. Nullable: running (then it is
/// gd_lyapunov_gear), err.
GD_API int gd_lyapunov_gear_running(const gd_case *c, double duration_s, double max_s,
                                    gd_lyap_running *running, gd_lyap_result *out,
                                    gd_error *err);

/// gd_lyapunov_gear_running from a given start instead of the case's: both sims are reset
/// (load controller in its initial state), the reference is set to (start_q, start_v) at
/// t_start (the drive phase is that of t_start; angles as in gd_sim_set_state) and run alone
/// to steady_state_from (or not at all if t_start is later), then the estimate as there.
/// start_q = start_v = NULL is the case's own start (then t_start is ignored). Used by the
/// sweeps for continued points (start_q, start_v at t_start = 0). Both or neither of start_q,
/// start_v, each GD_NDOF values. Nullable: running, err.
GD_API int gd_lyapunov_gear_from(const gd_case *c, double t_start, const double *start_q,
                                 const double *start_v, double duration_s, double max_s,
                                 gd_lyap_running *running, gd_lyap_result *out,
                                 gd_error *err);

/// Write a as the JSON object of doc/analysis.md, JSON keys (one line per key, trailing newline).
GD_API int gd_analysis_write_json(const gd_analysis *a, FILE *out, gd_error *err);

#ifdef __cplusplus
}
#endif
#endif
