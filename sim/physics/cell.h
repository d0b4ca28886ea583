/* cell.h -- the reduced physical model of the conductivity cell: the
 * `continuum` tier of sim/PHYSICS.md §4.
 *
 * One proppant pack between two soft-rock slabs, length L along the flow,
 * extent W across it, width w_f between the slabs.  The model holds the
 * mechanical state (stress history, per-face embedment, pack strain) and a
 * 1-D finite-volume field of fines along x (suspended and retained mass per
 * cell, plus the inlet deposit), and advances them under the loads the
 * instruments impose: closure stress, flow, outlet pressure, temperature
 * and the fines concentration arriving at the inlet.
 *
 *   effective stress   s' = max(0, stress - p_mean)
 *   embedment          d_e -> d_eq(max s') with time constant emb_time; plastic
 *   width              w_f = w0 (1 - eps_pack) - 2 d_e
 *   permeability       k(x) = k0 exp(alpha s') / (1 + beta sigma(x))
 *   fines              phi dc/dt + u dc/dx = -dsigma/dt, dsigma/dt = lambda_eff u c
 *   pressure drop      dp = mu u (integral dx/k(x)) + inlet-deposit (cake) term
 *
 * Fines mass is conserved to round-off: m_in + m_eroded = m_deposit +
 * m_suspended + m_retained + m_out at every step (cell_obs carries the
 * terms).  The laws (capture, entry, damage, erosion, embedment) are those
 * of analytic.h, shared with the analytic tier.
 *
 * Time step: transport is explicit upwind; each call is cut into sub-steps
 * h = min(cfl phi / (u (1/dx + lambda_eff)), phi / (2 lambda_eff u)) (no
 * cell gives away more than cfl of its suspended mass, and capture per
 * sub-step stays below half of it, so the blocking term is resolved),
 * further capped at erosion_time / 4 while the faces erode.  When no
 * fines are present and none arrive, transport is skipped entirely.
 *
 * The adaptive step.  At cfl <= 1 those sub-steps are stable and keep
 * every mass >= 0 by construction.  A scene may ask for more (cfl up to
 * 2: the user's request for a longer step); then each call is taken on a
 * saved copy of the fines, and a sub-step that leaves a cell below zero
 * (it gave away more than it held) rejects the call: it is taken again
 * from the copy at half the step, and the rest of the run keeps the
 * shorter step.  cell_retries counts the rejections and says what the
 * first one was; after 20 halvings the step is refused ("unstable: ...").
 * A run at cfl 1.5 so recovered gives the run at 0.75 (tests/stress).
 *
 * Ownership: cell_new allocates; cell_free releases (accepts NULL).  The
 * scene is copied; the caller may free it after cell_new.  No allocation
 * after cell_new. */
#ifndef FR_CELL_H
#define FR_CELL_H

#include <stddef.h>
#include "scene.h"

struct cell;

struct cell_load {
	double stress;  /* Pa, closure stress on the pistons */
	double p_out;   /* Pa, absolute outlet pressure */
	double flow;    /* m3/s, volumetric rate through the pack (>= 0) */
	double temp;    /* K, fluid temperature in the cell */
	double c_in;    /* kg/m3, fines mass concentration arriving at the inlet */
};

struct cell_obs {
	double width;        /* m, mean pack width w_f */
	double embed;        /* m, embedment per face */
	double strain;       /* -, pack strain */
	double porosity;     /* -, current pack porosity */
	double eff_stress;   /* Pa, s' */
	double max_stress;   /* Pa, max s' seen (plastic history) */
	double viscosity;    /* Pa.s, fluid viscosity at the cell temperature */
	double k_clean;      /* m2, k0 exp(alpha s') */
	double k_eff;        /* m2, the permeability that gives dp by Darcy */
	double dp;           /* Pa, across the ports */
	double conductivity; /* m3, mu Q L / (W dp); 0 at no flow */
	double front;        /* m, where cumulative retained mass reaches 90% */
	double m_in;         /* kg of fines that arrived at the inlet face */
	double m_deposit;    /* kg in the inlet deposit (not carried in) */
	double m_susp;       /* kg suspended in the pack */
	double m_ret;        /* kg retained in the pack */
	double m_out;        /* kg produced at the outlet */
	double m_eroded;     /* kg released from the slab faces into the pack */
	double damage;       /* m3, sum over retained kilograms of beta_eff */
};

int  cell_new(struct cell **out, const struct scene *s, char *err, size_t errlen);
void cell_free(struct cell *c);

/* Advance by dt seconds (> 0) under a load held constant over the step.  The
 * model sub-steps internally as stability and accuracy require.  Returns 0,
 * FR_EINVAL for a non-finite or negative load or a dt that would need more
 * than 1e9 transport sub-steps (cell_why says so), or FR_ERANGE for a load
 * that crushes the pack to zero width (cell_why says so). */
int  cell_step(struct cell *c, const struct cell_load *load, double dt);

/* Observables for the last load applied (dp at the last flow). */
void cell_observe(const struct cell *c, struct cell_obs *o);

/* Retained fines per pack volume (kg/m3) at the cell centres; writes up to n
 * values into x (m) and sigma, returns the number of cells. */
size_t cell_profile(const struct cell *c, double *x, double *sigma, size_t n);

/* Viscosity for the following steps (Pa.s), or 0 to return to the scene's
 * [fluid] law.  FR_EINVAL for a negative or non-finite value. */
int  cell_set_viscosity(struct cell *c, double mu);

/* The planner's "constant stress: settled once": bring the embedment to its
 * equilibrium at the load's effective stress now, then freeze the mechanics
 * (width, porosity, k_clean) until cell_freeze(c, 0). */
void cell_settle(struct cell *c, const struct cell_load *load);
void cell_freeze(struct cell *c, int on);

/* Why the last step was refused, when it names the quantity ("out of
 * range: width = ..."): a step whose load crushes the pack to zero width
 * is FR_ERANGE, the state left as it was.  "" when nothing was refused. */
const char *cell_why(const struct cell *c);

/* The adaptive step's rejections so far (cell.h's head), and in *first
 * (may be NULL) the first one in words ("" when none). */
long cell_retries(const struct cell *c, const char **first);

/* Whether anything is left to transport (suspended fines or erosion still
 * releasing); when not, any dt costs O(1). */
int  cell_idle(const struct cell *c);

#endif
