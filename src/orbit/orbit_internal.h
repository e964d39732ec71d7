/* SPDX-License-Identifier: GPL-3.0-or-later */
/* orbit_internal.h: the shooting system shared by gd_orbit_shoot and gd_orbit_continue
   (doc/theory.md §10) */
#ifndef GEARDYN_SRC_ORBIT_ORBIT_INTERNAL_H_
#define GEARDYN_SRC_ORBIT_ORBIT_INTERNAL_H_

#include <lapacke.h>

#include "gd_internal.h"
#include "geardyn/gd_orbit.h"

/* C11's CMPLX where <complex.h> lacks it (glibc defines it for GCC only, not for clang):
   the same value from the compiler's builtin */
#if defined(_Complex_I) && !defined(CMPLX)
#define CMPLX(x, y) __builtin_complex((double)(x), (double)(y))
#endif

/* The unknowns y of M-segment shooting at parameter lambda, dim + 1 of them (dim = M n):
   y[0 .. n - ne - 1]  segment 0's start less its fixed components (col0 maps them),
   y[n - ne .. n - 1]  the extra unknowns xe,
   y[j n .. j n + n - 1] segment j's start (j = 1 .. M - 1),
   y[dim]              lambda.
   Residual rows j n .. j n + n - 1: segment j's end state less segment (j + 1) mod M's start. */
typedef struct gdi_orbit_sys {
  const gd_periodic_ops *ops;
  void *ctx;
  int n, ne, M, N, dim;
  int col0[GD_ORBIT_MAX_DIM];          /* y index of segment 0's component i, -1 if fixed */
  double fixed_val[GD_ORBIT_MAX_EXTRA]; /* the phase conditions' values */
  double tol;
  int max_iter;
  double wx[GD_ORBIT_MAX_DIM]; /* the states' scales */
  double *w;     /* dim + 1: each unknown's scale (the arclength's metric is sum (dy / w)^2) */
  double dlam;   /* finite-difference step of d/dlambda (continuation only) */
  double T;      /* N T(lambda) at the last evaluation */
  double res;    /* relative residual at the last evaluation */
  int have_jac;  /* Jseg holds the sensitivities of some evaluation, Gl its dG/dlambda */
  int held;      /* the system's grid is held (ops->hold_grid) at hold_lambda */
  double hold_lambda;
  /* work, sized by gdi_orbit_sys_init */
  double *Jseg;  /* M blocks of n x (n + ne), row-major: d(end of j) / d(start of j, xe) */
  double *xs;    /* M x n segment starts */
  double *xend;  /* M x n segment ends */
  double *G;     /* dim: the residual at the last evaluation */
  double *Gl;    /* dim: d G / d lambda */
  double *Gp, *Gm;
  double *A;     /* (dim + 1)^2 bordered Jacobian */
  double *b;     /* dim + 1 */
  lapack_int *ipiv;
  double *yt;    /* dim + 1: a trial point */
  gd_error flow_err; /* the last failure of ops->flow, for the caller's message */
} gdi_orbit_sys;

int gdi_orbit_sys_init(gdi_orbit_sys *s, const gd_periodic_ops *ops, void *ctx,
                       const gd_orbit_opts *opts, const double *x0, gd_error *err);
void gdi_orbit_sys_free(gdi_orbit_sys *s);

/* y from the full start x0 and xe at lambda; segment starts j >= 1 by integrating x0 */
int gdi_orbit_pack(gdi_orbit_sys *s, double lambda, const double *x0, const double *xe,
                   double *y, gd_error *err);

/* the residual G at y (and the segment sensitivities when jac), s->res its relative norm */
int gdi_orbit_eval(gdi_orbit_sys *s, const double *y, int jac, gd_error *err);

/* Newton on G(y) = 0 with the bordering row c . y = cval (c NULL: lambda held at y[dim]);
   damped: halve a step that raises the residual. On GD_OK s holds G and the sensitivities
   at the solution. GD_ENOCONV for no convergence or a flow's GD_ENOCONV / GD_EDIVERGE (in
   s->flow_err); other statuses are the system's errors. */
int gdi_orbit_newton(gdi_orbit_sys *s, double *y, const double *c, double cval, int damped,
                     int *iterations, gd_error *err);

/* the system's grid held at lambda (on = 1) or released (ops->hold_grid; nothing for a
   system without it) */
int gdi_orbit_hold(gdi_orbit_sys *s, int on, double lambda, gd_error *err);

/* the chord corrector: gdi_orbit_newton's equations solved with the bordered Jacobian
   assembled from the sensitivities and dG/dlambda of an earlier evaluation (a nearby point
   of the branch: s->have_jac), factored once, and flows without sensitivities; the
   sensitivities are evaluated once more at the solution, on its own grid when the grid is
   held (a step across a change of the system's grid ends on the grid of its end). A contraction slower than
   GDI_CHORD_RATE per iteration, or max_chord iterations, hands the point over to
   gdi_orbit_newton from where the chord left it. *iterations: the chord's iterations plus
   twice Newton's (a Newton iteration costs several chord ones), which steers the step. */
#define GDI_CHORD_RATE 0.5
int gdi_orbit_chord(gdi_orbit_sys *s, double *y, const double *c, double cval, int max_chord,
                    int *iterations, gd_error *err);

/* the tangent t at the solution y (s evaluated there): the null vector of
   [dG/du dG/dlambda], from the system bordered by tprev, oriented along tprev, of unit
   length in the scaled metric */
int gdi_orbit_tangent(gdi_orbit_sys *s, const double *y, const double *tprev, double *t,
                      gd_error *err);

/* the orbit at the solution y (s evaluated there): x0, xe, multipliers, verdict */
int gdi_orbit_fill(gdi_orbit_sys *s, const double *y, int iterations, gd_orbit *o,
                   gd_error *err);

#endif
