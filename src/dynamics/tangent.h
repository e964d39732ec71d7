/* SPDX-License-Identifier: GPL-3.0-or-later */
/* tangent.h: the sensitivity of the simulation's state to its start and to parameters,
   propagated through the Newmark sub-steps that gd_sim_step takes (doc/theory.md, "The gear
   pair's flow and its sensitivity"), and the sim's settings that periodic orbits change */
#ifndef GEARDYN_SRC_DYNAMICS_TANGENT_H_
#define GEARDYN_SRC_DYNAMICS_TANGENT_H_

#include "gd_internal.h"

/* Advance sim s from its current time to t1 (a point of its step grid, t1 = n dt) by
   gd_sim_step, and propagate through every accepted sub-step the m columns of the sensitivity
   S = d (q, v) / d (parameters): S holds m columns of 2 GD_NDOF values each (column j at S +
   24 j: dq then dv, v the rates relative to the rigid rolling), in and out. Rp: m columns of
   GD_NDOF values, the derivative of the residual of the equations of motion (M a + C v + G(v)
   + K q + f_m V - F) by each parameter at fixed state (NULL: all zero; a load torque offset
   added to T2 has -1 in row thx2). The acceleration's sensitivity is derived from the equations
   of motion at the start (where gd_sim_set_state takes a from them too) and carried from step
   to step. Steps that end at located contact events carry the event time's dependence on the
   state (the discrete form of the saltation). Refused: backlash with `solver.transitions:
   halve` (GD_ERANGE), a load law that switches inside the interval (GD_ERANGE), t1 off the
   grid (GD_EINVAL); the sim's own failures are returned as they come. */
int gdi_tangent_advance(gd_sim *s, double t1, int m, double *S, const double *Rp,
                        gd_error *err);

/* the constant load torque of sim s (load.law: constant) set to T2, N m, from the next
   gd_sim_set_state or gd_sim_reset on (which derive the accelerations); GD_ERANGE for
   another law */
int gdi_sim_set_constant_load(gd_sim *s, double T2, gd_error *err);

/* sim.c: gear 1's rigid-rolling speed set to speed_hz (> 0) and what the sim derives from it
   (the rigid rates, the load law's thresholds, the STE phase table), then gd_sim_reset: the
   sim of the same model at another drive.initial_speed_hz, without rebuilding the model */
int gdi_sim_set_speed(gd_sim *s, double speed_hz, gd_error *err);

/* sim.c: gdi_sim_set_speed and the nominal step set to dt (> 0) at once, with what the sim
   derives from the step (the sub-step levels' Newmark constants, the drive phase table): the
   sim of gd_sim_create at that speed and step, without reallocating it; one gd_sim_reset */
int gdi_sim_retune(gd_sim *s, double speed_hz, double dt, gd_error *err);

/* the rigid-rolling rates w[2] of sim s, rad/s */
void gdi_sim_rigid_rates(const gd_sim *s, double w[2]);

#endif
