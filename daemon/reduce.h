/* reduce.h -- Darcy reduction of one stage's measurement window
 * (sim/PHYSICS.md §3).
 *
 *   kw = mu Q L / (W dp)        conductivity, m^3  (means over the window)
 *   k  = kw / w_f               permeability, m^2  (w_f = mean of both LVDTs)
 *
 * mu is the recipe's value or, for "auto", the brine viscosity (fluid.h) at
 * the window's mean temperature.  The relative standard uncertainty of kw
 * combines, in quadrature, the transducer accuracies (dp, Q, T through
 * dmu/dT, L, W) and the window's scatter (standard error of the mean of dp
 * and Q); k adds the width gauges.  Frames whose dp, flow, temp or widths are
 * NaN, or whose status carries a fault bit, are excluded and flag the result
 * RESULT_BAD_DATA.
 *
 * Pure functions over caller-owned arrays; no allocation. */
#ifndef FR_REDUCE_H
#define FR_REDUCE_H

#include <stddef.h>
#include "channel.h"
#include "store.h"

#define REDUCE_METHOD "darcy-1"
#define REDUCE_MIN_DP 10.0        /* Pa: ISO 13503-5 minimum, 0.01 kPa */

struct reduce_params {
	double length, width;     /* m, the recipe's L and W */
	int    visc_auto;
	double viscosity;         /* Pa.s, when !visc_auto */
	double salinity;          /* kg/kg, for auto */
	double u_dp, u_flow, u_temp, u_lvdt, u_length, u_width;  /* rig config */
	double u_visc_rel;        /* relative uncertainty of a recipe viscosity (default 0.01) */
};

/* Reduce frames f[0..n) (the measurement window).  Fills r (all but test_id,
 * stage_idx, time_at_stress, drift, which the caller owns).  Returns 0,
 * FR_EINVAL when no usable frame remains or the mean dp or flow is not
 * positive (err says which). */
int reduce_window(const struct reduce_params *p, const struct frame *f, size_t n,
		  struct store_result *r, char *err, size_t errlen);

/* Drift of channel c over frames f[0..n): |slope| * (t_last - t_first) / mean,
 * by least squares; NaN frames skipped; +inf if fewer than 3 usable frames
 * or a zero mean. */
double reduce_drift(const struct frame *f, size_t n, enum chan c);

#endif
