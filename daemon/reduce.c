/* reduce.c -- Darcy reduction of a measurement window (sim/PHYSICS.md §3).
 *
 * kw is computed from the window's MEANS: kw = mu <Q> L / (W <dp>), a ratio
 * of means, not the mean of per-frame ratios.  The two differ by the
 * covariance of the noise (second order in the scatter); the ratio of means
 * is what a lab computes from the logged averages, what ISO 13503-5 reports
 * and what the integration test recomputes from the raw samples.  The
 * scatter enters the uncertainty instead, as the standard error of each mean.
 *
 * Means are two-pass (sum, then a correction from the residuals) so that a
 * constant window reproduces its value to round-off; the sds are sample sds
 * (n - 1).  A window with one usable frame has no scatter estimate: its sds
 * and uncertainties are NaN (reported as null), not a falsely small 0. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "reduce.h"
#include "fluid.h"
#include "err.h"

/* Vogel's stated accuracy (sim/PHYSICS.md §3), the model part of an auto mu. */
#define VISC_MODEL_REL 0.01
#define VISC_RECIPE_REL_DEFAULT 0.01

/* The channels a window needs; a frame missing any of them is excluded. */
static const enum chan needed[] = { CH_DP, CH_FLOW, CH_TEMP, CH_WIDTH_L, CH_WIDTH_R };
#define N_NEEDED (sizeof needed / sizeof needed[0])

/* The channels whose mean and sd are taken (stress is the report's label,
 * not an input of kw, so a frame without it still counts). */
enum { S_DP, S_FLOW, S_TEMP, S_STRESS, S_WL, S_WR, S_COUNT };
static const enum chan stat_chan[S_COUNT] = {
	[S_DP] = CH_DP, [S_FLOW] = CH_FLOW, [S_TEMP] = CH_TEMP,
	[S_STRESS] = CH_STRESS, [S_WL] = CH_WIDTH_L, [S_WR] = CH_WIDTH_R,
};

#define OVERRANGE_BITS (STATUS_DP_OVERRANGE | STATUS_PIN_OVERRANGE | STATUS_POUT_OVERRANGE)

struct stats {
	size_t n[S_COUNT];
	double mean[S_COUNT];
	double sd[S_COUNT];
	size_t used, nan_frames, fault_frames;
	unsigned flags;
};

/* The status channel holds an exact integer as a double.  A missing or
 * nonsensical status (NaN, negative, huge) carries no fault information: it
 * must not exclude the frame by itself, and converting it to an integer
 * would be undefined behaviour. */
static unsigned
status_bits(double v)
{
	if (!isfinite(v) || v < 0.0 || v > 4294967295.0)
		return 0;
	return (unsigned)v;
}

static int
frame_usable(const struct frame *fr, unsigned *bits, int *has_nan)
{
	*bits = status_bits(fr->v[CH_STATUS]);
	*has_nan = 0;
	for (size_t i = 0; i < N_NEEDED; i++)
		if (isnan(fr->v[needed[i]]))
			*has_nan = 1;
	return !*has_nan && (*bits & STATUS_FAULT_MASK) == 0;
}

/* Pass 1: counts, flags and provisional means. */
static void
stats_first_pass(const struct frame *f, size_t n, struct stats *s)
{
	double sum[S_COUNT] = { 0 };

	memset(s, 0, sizeof *s);
	for (size_t i = 0; i < n; i++) {
		unsigned bits;
		int has_nan;

		int ok = frame_usable(&f[i], &bits, &has_nan);

		if (bits & OVERRANGE_BITS)
			s->flags |= RESULT_OVERRANGE;
		if (!ok) {
			s->flags |= RESULT_BAD_DATA;
			if (has_nan)
				s->nan_frames++;
			else
				s->fault_frames++;
			continue;
		}
		s->used++;
		for (int k = 0; k < S_COUNT; k++) {
			double v = f[i].v[stat_chan[k]];
			if (isfinite(v)) {
				sum[k] += v;
				s->n[k]++;
			}
		}
	}
	for (int k = 0; k < S_COUNT; k++)
		s->mean[k] = s->n[k] > 0 ? sum[k] / (double)s->n[k] : NAN;
}

/* Pass 2: the residuals refine the means and give the sample sds. */
static void
stats_second_pass(const struct frame *f, size_t n, struct stats *s)
{
	double r1[S_COUNT] = { 0 }, r2[S_COUNT] = { 0 };

	for (size_t i = 0; i < n; i++) {
		unsigned bits;
		int has_nan;

		if (!frame_usable(&f[i], &bits, &has_nan))
			continue;
		for (int k = 0; k < S_COUNT; k++) {
			double v = f[i].v[stat_chan[k]];
			if (isfinite(v)) {
				double d = v - s->mean[k];
				r1[k] += d;
				r2[k] += d * d;
			}
		}
	}
	for (int k = 0; k < S_COUNT; k++) {
		double m = (double)s->n[k];
		if (s->n[k] == 0) {
			s->sd[k] = NAN;
			continue;
		}
		/* Corrected two-pass: the r1 terms remove pass 1's rounding. */
		s->mean[k] += r1[k] / m;
		s->sd[k] = s->n[k] > 1 ?
		    sqrt(fmax(0.0, (r2[k] - r1[k] * r1[k] / m) / (m - 1.0))) : NAN;
	}
}

static int
check_params(const struct reduce_params *p, char *err, size_t errlen)
{
	if (!(p->length > 0.0) || !isfinite(p->length)) {
		snprintf(err, errlen, "reduce: cell length %g m: expected a positive length",
			 p->length);
		return FR_EINVAL;
	}
	if (!(p->width > 0.0) || !isfinite(p->width)) {
		snprintf(err, errlen, "reduce: cell width %g m: expected a positive width",
			 p->width);
		return FR_EINVAL;
	}
	if (!p->visc_auto && (!(p->viscosity > 0.0) || !isfinite(p->viscosity))) {
		snprintf(err, errlen, "reduce: viscosity %g Pa.s: expected a positive "
			 "value or auto", p->viscosity);
		return FR_EINVAL;
	}
	return 0;
}

/* Viscosity and its relative standard uncertainty. */
static int
viscosity(const struct reduce_params *p, double T, struct store_result *r,
	  double *u_rel, char *err, size_t errlen)
{
	if (!p->visc_auto) {
		r->viscosity = p->viscosity;
		snprintf(r->visc_source, sizeof r->visc_source, "recipe");
		*u_rel = p->u_visc_rel > 0.0 ? p->u_visc_rel : VISC_RECIPE_REL_DEFAULT;
		return 0;
	}
	r->viscosity = fluid_brine_viscosity(T, p->salinity);
	snprintf(r->visc_source, sizeof r->visc_source, "auto");
	if (!(r->viscosity > 0.0) || !isfinite(r->viscosity)) {
		snprintf(err, errlen, "reduce: auto viscosity at %.2f K, salinity %g "
			 "kg/kg gave %g Pa.s: expected a positive value",
			 T, p->salinity, r->viscosity);
		return FR_EINVAL;
	}
	/* The temperature reading's error through the model's slope, plus the
	 * model's own accuracy. */
	*u_rel = hypot(fabs(fluid_brine_dmu_dT(T, p->salinity)) * p->u_temp / r->viscosity,
		       VISC_MODEL_REL);
	return 0;
}

static void
uncertainty(const struct reduce_params *p, const struct stats *s, double u_visc,
	    struct store_result *r)
{
	double dp = s->mean[S_DP], q = s->mean[S_FLOW];
	double sqn = sqrt((double)s->n[S_DP]);
	double terms[] = {
		p->u_dp / dp,
		p->u_flow / q,
		u_visc,
		p->u_length / p->length,
		p->u_width / p->width,
		s->sd[S_DP] / (sqn * dp),
		s->sd[S_FLOW] / (sqn * q),
	};
	double sum = 0.0;

	for (size_t i = 0; i < sizeof terms / sizeof terms[0]; i++)
		sum += terms[i] * terms[i];
	r->uncertainty_pct = 100.0 * sqrt(sum);

	/* Both gauges have u_lvdt, so their mean has u_lvdt/sqrt(2); the pack's
	 * tilt (one gauge reads more than the other) is an honest doubt about
	 * which width the flow sees, taken as half the difference. */
	double u_lvdt = p->u_lvdt / sqrt(2.0) / r->width;
	double tilt = fabs(r->width_l - r->width_r) / 2.0 / r->width;
	r->k_uncertainty_pct = r->width > 0.0 ?
	    100.0 * sqrt(sum + u_lvdt * u_lvdt + tilt * tilt) : NAN;
}

int
reduce_window(const struct reduce_params *p, const struct frame *f, size_t n,
	      struct store_result *r, char *err, size_t errlen)
{
	struct stats s;
	double u_visc = 0.0;
	int rc;

	if (p == NULL || r == NULL || (f == NULL && n > 0)) {
		snprintf(err, errlen, "reduce: NULL argument");
		return FR_EINVAL;
	}
	if ((rc = check_params(p, err, errlen)) != 0)
		return rc;
	stats_first_pass(f, n, &s);
	if (s.used == 0) {
		snprintf(err, errlen, "reduce: no usable frame in the window "
			 "(%zu frames: %zu with NaN in dp/flow/temp/width_l/width_r, "
			 "%zu with a fault status)", n, s.nan_frames, s.fault_frames);
		return FR_EINVAL;
	}
	stats_second_pass(f, n, &s);
	if (!(s.mean[S_DP] > 0.0) || !(s.mean[S_FLOW] > 0.0)) {
		snprintf(err, errlen, "reduce: mean dp %g Pa, mean flow %g m3/s over %zu "
			 "frames: expected both positive", s.mean[S_DP], s.mean[S_FLOW], s.used);
		return FR_EINVAL;
	}

	snprintf(r->method, sizeof r->method, "%s", REDUCE_METHOD);
	r->window_start = n > 0 ? f[0].t : NAN;
	r->window_end = n > 0 ? f[n - 1].t : NAN;
	r->n = (int64_t)s.used;
	r->stress = s.mean[S_STRESS];
	r->temp = s.mean[S_TEMP];
	r->flow = s.mean[S_FLOW];
	r->dp = s.mean[S_DP];
	r->dp_sd = s.sd[S_DP];
	r->width_l = s.mean[S_WL];
	r->width_r = s.mean[S_WR];
	r->width = 0.5 * (r->width_l + r->width_r);
	if ((rc = viscosity(p, r->temp, r, &u_visc, err, errlen)) != 0)
		return rc;
	r->conductivity = r->viscosity * r->flow * p->length / (p->width * r->dp);
	/* An unzeroed or failed pair of gauges can read a non-positive mean;
	 * kw stands without the width, k does not. */
	r->permeability = r->width > 0.0 ? r->conductivity / r->width : NAN;
	uncertainty(p, &s, u_visc, r);
	r->flags = s.flags;
	if (r->dp < REDUCE_MIN_DP)
		r->flags |= RESULT_LOW_DP;
	return 0;
}

double
reduce_drift(const struct frame *f, size_t n, enum chan c)
{
	double st = 0.0, sv = 0.0, stt = 0.0, stv = 0.0;
	double t_first = NAN, t_last = NAN;
	size_t m = 0;

	if (f == NULL || (int)c < 0 || c >= CH_COUNT)
		return INFINITY;
	for (size_t i = 0; i < n; i++)
		if (isfinite(f[i].t) && isfinite(f[i].v[c])) {
			st += f[i].t;
			sv += f[i].v[c];
			if (m == 0)
				t_first = f[i].t;
			t_last = f[i].t;
			m++;
		}
	if (m < 3)
		return INFINITY;
	double tbar = st / (double)m, vbar = sv / (double)m;
	/* Centred sums: t is large (seconds into a test) and the slope small. */
	for (size_t i = 0; i < n; i++)
		if (isfinite(f[i].t) && isfinite(f[i].v[c])) {
			double dt = f[i].t - tbar;
			stt += dt * dt;
			stv += dt * (f[i].v[c] - vbar);
		}
	if (vbar == 0.0 || stt == 0.0)
		return INFINITY;
	return fabs(stv / stt) * (t_last - t_first) / fabs(vbar);
}
