/* rig.c -- the virtual instruments of sim/PHYSICS.md §8 around a model of the
 * cell at any tier (tier.h), which it drives by step and observe alone.
 *
 * Every lag is a first-order system advanced by its exact exponential
 * solution over a sub-step (the set point held constant, or ramping
 * linearly for the jack), so any dt is stable and the answer does not
 * depend on how a caller slices time beyond the 1 s sub-step.  The pump's
 * delivered volume and the container's washout use the exact integrals of
 * the same solutions, so the mass and volume books balance to round-off. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "err.h"
#include "rig.h"
#include "rng.h"
#include "tier.h"

/* The virtual rig's datasheet (sim/PHYSICS.md §8, figures as the project
 * specified them for a servo-hydraulic jack, an HPLC-class pump, a
 * dome-loaded BPR, a forced-air oven and a 350 kPa DP cell).  A later issue
 * may read them from the rig config. */

/* Jack: test procedures load at about 0.7 MPa/min (100 psi/min); the servo
 * can do 5 MPa/min, and ramp_sp = 0 asks for that maximum. */
#define JACK_RATE_MAX   (5.0e6 / 60.0)  /* Pa/s, servo rate limit */
#define JACK_TAU        5.0             /* s, pressure-loop lag */
#define JACK_MAX        70.0e6          /* Pa, force limit over the piston area */
#define STRESS_SD       5.0e3           /* Pa, load-cell noise */
#define STRESS_RES      1.0e3           /* Pa, load-cell resolution */

/* Pump: HPLC-class dual piston, 0.01 mL/min accuracy (read as +-2 sd). */
#define PUMP_TAU        2.0             /* s */
#define PUMP_PULSE_REL  5.0e-4          /* -, pulsation sd, share of the rate */
#define PUMP_ACC_SD     (0.005e-6 / 60.0) /* m3/s, readback noise sd */
#define PUMP_STALL_P    10.0e6          /* Pa, stalls above this inlet pressure */
#define PUMP_RESUME_P   9.0e6           /* Pa, resumes below this (hysteresis) */

/* Back-pressure regulator: dome-loaded, cannot go below atmosphere. */
#define ATM             101325.0        /* Pa */
#define BPR_TAU         1.0             /* s */
#define BPR_MAX         3.5e6           /* Pa, regulator range */

/* Oven: forced-air oven around a steel cell; minutes of lag. */
#define OVEN_TAU        300.0           /* s */
#define OVEN_T0         293.15          /* K, the lab */
#define OVEN_MIN        273.15          /* K */
#define OVEN_MAX        473.15          /* K */
#define TEMP_SD         0.02            /* K, Pt100 noise */
#define TEMP_RES        0.01            /* K */

/* Stirrer and fines container. */
#define STIR_TAU        2.0             /* s, motor spin-up */
#define STIR_SD         0.01            /* rev/s, tachometer noise */
#define STIR_MAX        20.0            /* rev/s */
#define STIR_RUNNING    0.5             /* rev/s, above this the fines stay up */
#define RESUSPEND_TAU   5.0             /* s, a running stirrer lifts the bed */
#define FINES_MAX       0.5             /* kg/kg, a pumpable slurry */
#define FINES_EMPTY     1.0e-12         /* kg, below this the container is empty */
#define SETTLE_MU       1.0e-3          /* Pa.s, container water when the scene's is "auto" */
#define GRAVITY         9.80665         /* m/s2 */

/* Transducers. */
#define DP_FS           350.0e3         /* Pa, DP cell span */
#define DP_BIAS_SD      35.0            /* Pa, 0.01 %FS zero error (0.02 %FS at 2 sd) */
#define DP_SD           5.0             /* Pa, noise floor */
#define DP_SD_REL       5.0e-4          /* -, noise share of the reading */
#define DP_RES          1.0             /* Pa */
#define P_FS            3.5e6           /* Pa abs, p_in and p_out gauges */
#define P_SD            200.0           /* Pa */
#define P_RES           10.0            /* Pa */
#define LVDT_OFF_SD     2.0e-6          /* m, per-gauge zero offset */
#define LVDT_SD         0.3e-6          /* m */
#define LVDT_RES        1.0e-6          /* m */

#define FLOW_MAX        (1000.0e-6 / 60.0) /* m3/s, pump range */
#define RIG_SUBSTEP     1.0             /* s, longest instrument step */

struct rig {
	struct scene     sc;
	struct sim_tier *tier;
	struct cell_obs  obs;        /* after the last step */
	struct rng       rng;
	double           t;          /* s */
	double           sp[CH_COUNT]; /* set points as written; PV slots unused */

	double ramp_ref;             /* Pa, rate-limited stress reference */
	double stress;               /* Pa, true piston stress */
	double flow;                 /* m3/s, true pump rate */
	double pump_vol;             /* m3 */
	int    stalled;
	int    forced_stall;         /* fault hook: the pump stalls whatever p_in */
	double leak;                 /* Pa/s, fault hook: the jack bleeds stress */
	double p_out;                /* Pa, true outlet pressure */
	double temp;                 /* K, true cell temperature */
	double stir;                 /* rev/s, true stirrer speed */
	double m_c;                  /* kg of fines in the container */
	double chi;                  /* -, share of them in suspension */
	double t_settle;             /* s, Stokes settling time (inf: never) */
	double dp_bias;              /* Pa, DP cell zero error */
	double lvdt_off[2];          /* m */
};

/* Validation of the set points, and the unit a person reads them in. */
struct sp_limit {
	double      lo, hi;          /* SI */
	const char *unit;
	double      scale;           /* SI per display unit */
};

static const struct sp_limit sp_limits[CH_COUNT] = {
	[CH_STRESS_SP] = { 0.0, JACK_MAX, "MPa", 1.0e6 },
	[CH_RAMP_SP]   = { 0.0, HUGE_VAL, "MPa/min", 1.0e6 / 60.0 },
	[CH_FLOW_SP]   = { 0.0, FLOW_MAX, "mL/min", 1.0e-6 / 60.0 },
	[CH_BPR_SP]    = { 0.0, BPR_MAX, "MPa", 1.0e6 },
	[CH_TEMP_SP]   = { OVEN_MIN, OVEN_MAX, "K", 1.0 },
	[CH_STIR_SP]   = { 0.0, STIR_MAX, "rev/s", 1.0 },
	[CH_FINES_SP]  = { 0.0, FINES_MAX, "kg/kg", 1.0 },
	[CH_ROUTE_SP]  = { 0.0, 1.0, "", 1.0 },
};

/* y' = (u - y) / tau over h with u constant. */
static double
lag(double y, double u, double tau, double h)
{
	if (!isfinite(tau))
		return y;
	return u + (y - u) * exp(-h / tau);
}

/* Integral of the same y over the step. */
static double
lag_integral(double y, double u, double tau, double h)
{
	if (!isfinite(tau))
		return y * h;
	return u * h - (y - u) * tau * expm1(-h / tau);
}

/* y' = (u0 + a t - y) / tau over h: the error e = y - u + a tau decays
 * freely, which is exact for the jack's ramping reference. */
static double
lag_ramp(double y, double u0, double a, double tau, double h)
{
	return u0 + a * h - a * tau + (y - u0 + a * tau) * exp(-h / tau);
}

static void
jack_step(struct rig *r, double h)
{
	double rate = r->sp[CH_RAMP_SP];
	double target = fmin(r->sp[CH_STRESS_SP], JACK_MAX);
	double gap = target - r->ramp_ref;
	double a, t_reach;

	if (!(rate > 0.0) || rate > JACK_RATE_MAX)
		rate = JACK_RATE_MAX;
	a = gap < 0.0 ? -rate : rate;
	t_reach = fabs(gap) / rate;
	if (t_reach >= h) {
		r->stress = lag_ramp(r->stress, r->ramp_ref, a, JACK_TAU, h);
		r->ramp_ref += a * h;
	} else {
		r->stress = lag_ramp(r->stress, r->ramp_ref, a, JACK_TAU, t_reach);
		r->stress = lag(r->stress, target, JACK_TAU, h - t_reach);
		r->ramp_ref = target;
	}
	/* A leaking jack loses piston stress faster than its loop restores
	 * it: modelled as a bleed on top of the servo. */
	if (r->leak > 0.0)
		r->stress = fmax(0.0, r->stress - r->leak * h);
}

/* Returns the mean delivered rate over the step, so that the cell sees
 * exactly the volume the pump books. */
static double
pump_step(struct rig *r, double h)
{
	double p_in = r->p_out + r->obs.dp;
	double target, vol;

	/* A stalled pump stops driving; its rate decays through the same lag,
	 * the pressure falls, and it resumes below the hysteresis band. */
	if (!r->stalled && p_in > PUMP_STALL_P)
		r->stalled = 1;
	else if (r->stalled && p_in < PUMP_RESUME_P)
		r->stalled = 0;
	target = r->stalled || r->forced_stall ? 0.0 : r->sp[CH_FLOW_SP];
	vol = lag_integral(r->flow, target, PUMP_TAU, h);
	r->flow = lag(r->flow, target, PUMP_TAU, h);
	r->pump_vol += vol;
	return vol / h;
}

/* Stirrer, settling and washout; returns c_in (kg/m3) for a mean rate q.
 * With chi(t) exact, dm/dt = -q chi m / V integrates to
 * m1 = m0 exp(-q int(chi) / V), and the cell gets exactly m0 - m1. */
static double
fines_step(struct rig *r, double q, double h)
{
	int running = r->stir > STIR_RUNNING;
	double chi_target = running ? 1.0 : 0.0;
	double chi_tau = running ? RESUSPEND_TAU : r->t_settle;
	double chi_int, m1, c_in;

	r->stir = lag(r->stir, r->sp[CH_STIR_SP], STIR_TAU, h);
	chi_int = lag_integral(r->chi, chi_target, chi_tau, h);
	r->chi = lag(r->chi, chi_target, chi_tau, h);
	if (r->sp[CH_ROUTE_SP] != 1.0 || !(q > 0.0) || r->m_c == 0.0)
		return 0.0;
	m1 = r->m_c * exp(-q * chi_int / r->sc.container_volume);
	if (m1 < FINES_EMPTY)
		m1 = 0.0;        /* empty, so the cell can skip transport */
	c_in = (r->m_c - m1) / (q * h);
	r->m_c = m1;
	return c_in;
}

static int
substep(struct rig *r, double h)
{
	struct cell_load load;
	double q, c_in;
	int rc;

	jack_step(r, h);
	q = pump_step(r, h);
	r->p_out = lag(r->p_out, fmax(ATM, r->sp[CH_BPR_SP]), BPR_TAU, h);
	r->temp = lag(r->temp, r->sp[CH_TEMP_SP], OVEN_TAU, h);
	c_in = fines_step(r, q, h);

	load.stress = r->stress;
	load.p_out = r->p_out;
	load.flow = q;
	load.temp = r->temp;
	load.c_in = c_in;
	rc = sim_tier_step(r->tier, &load, h);
	if (rc < 0)
		return rc;
	sim_tier_observe(r->tier, &r->obs);
	return 0;
}

int
rig_advance(struct rig *r, double dt)
{
	uint64_t n;
	double h, t0;
	int rc;

	/* 1e12 s is 30 000 years: beyond it the sub-step count overflows. */
	if (r == NULL || !(dt > 0.0) || !(dt < 1.0e12))
		return FR_EINVAL;
	t0 = r->t;
	n = (uint64_t)ceil(dt / RIG_SUBSTEP);
	h = dt / (double)n;
	/* Time is t0 + i h, not a running sum, so that frames sit exactly on
	 * the caller's clock however the step was cut. */
	for (uint64_t i = 0; i < n; i++) {
		rc = substep(r, h);
		if (rc < 0) {
			r->t = t0 + (double)i * h;
			return rc;
		}
	}
	r->t = t0 + dt;
	return 0;
}

/* (Re)prepare the container: a fresh, fully mixed batch at mass fraction
 * f, or empty for f = 0. */
static void
charge(struct rig *r, double f)
{
	double rho_susp;

	if (f <= 0.0) {
		r->m_c = 0.0;
		r->chi = 0.0;
		return;
	}
	rho_susp = 1.0 / ((1.0 - f) / r->sc.rho_f + f / r->sc.rho_s);
	r->m_c = f * rho_susp * r->sc.container_volume;
	if (r->m_c < FINES_EMPTY)
		r->m_c = 0.0;
	r->chi = 1.0;
}

static int
range_error(enum chan c, double si, char *err, size_t errlen)
{
	const struct sp_limit *l = &sp_limits[c];
	const char *name = chan_info(c)->name;

	if (c == CH_ROUTE_SP) {
		snprintf(err, errlen, "channel '%s': %g is not a route "
			 "(expected 0: clean bypass or 1: through the fines "
			 "container)", name, si);
	} else if (!isfinite(l->hi)) {
		snprintf(err, errlen, "channel '%s': %g %s is out of range "
			 "(expected >= %g %s)", name, si / l->scale, l->unit,
			 l->lo / l->scale, l->unit);
	} else {
		snprintf(err, errlen, "channel '%s': %g %s is out of range "
			 "(expected %g..%g %s)", name, si / l->scale, l->unit,
			 l->lo / l->scale, l->hi / l->scale, l->unit);
	}
	return FR_ERANGE;
}

int
rig_set(struct rig *r, enum chan c, double si, char *err, size_t errlen)
{
	const struct chan_info *ci = chan_info(c);
	const struct sp_limit *l;

	if (r == NULL) {
		snprintf(err, errlen, "rig: no rig to set '%s' on",
			 ci != NULL ? ci->name : "?");
		return FR_EINVAL;
	}
	if (ci == NULL) {
		snprintf(err, errlen, "channel %d does not exist (expected "
			 "0..%d)", (int)c, CH_COUNT - 1);
		return FR_EINVAL;
	}
	if (ci->kind != CHAN_SP) {
		snprintf(err, errlen, "channel '%s' is not a set point",
			 ci->name);
		return FR_EINVAL;
	}
	if (!isfinite(si)) {
		snprintf(err, errlen, "channel '%s': %g is not a finite value",
			 ci->name, si);
		return FR_EINVAL;
	}
	l = &sp_limits[c];
	if (c == CH_ROUTE_SP ? (si != 0.0 && si != 1.0)
			     : (si < l->lo || si > l->hi))
		return range_error(c, si, err, errlen);
	r->sp[c] = si;
	if (c == CH_FINES_SP)
		charge(r, si);   /* every write re-prepares, even the same value */
	return 0;
}

static double
quantize(double x, double res)
{
	return res * round(x / res);
}

/* One pressure reading: noise, resolution, then the span. */
static double
gauge(struct rng *g, double x, double sd, double res, double lo, double fs,
      unsigned bit, unsigned *status)
{
	double v = quantize(x + sd * rng_normal(g), res);

	if (v > fs) {
		*status |= bit;
		v = fs;
	} else if (v < lo) {
		v = lo;
	}
	return v;
}

/* Noise is drawn in channel order, the same draws every call whatever the
 * values, so that a seed fixes the whole record. */
void
rig_read(struct rig *r, struct frame *f)
{
	struct rng *g = &r->rng;
	unsigned st = 0;
	double dp = r->obs.dp, pulse, acc;

	f->t = r->t;
	for (int i = 0; i < CH_COUNT; i++)
		f->v[i] = chan_info((enum chan)i)->kind == CHAN_SP ? r->sp[i] : NAN;

	f->v[CH_STRESS] = quantize(r->stress + STRESS_SD * rng_normal(g),
				   STRESS_RES);
	pulse = PUMP_PULSE_REL * r->flow * rng_normal(g);
	acc = PUMP_ACC_SD * rng_normal(g);
	f->v[CH_FLOW] = fmax(0.0, r->flow + pulse + acc);
	f->v[CH_PUMP_VOL] = r->pump_vol;
	f->v[CH_P_IN] = gauge(g, r->p_out + dp, P_SD, P_RES, 0.0, P_FS,
			      STATUS_PIN_OVERRANGE, &st);
	f->v[CH_P_OUT] = gauge(g, r->p_out, P_SD, P_RES, 0.0, P_FS,
			       STATUS_POUT_OVERRANGE, &st);
	/* A DP cell reads a little below zero at no flow; only the top of
	 * its span clips. */
	f->v[CH_DP] = gauge(g, dp + r->dp_bias, DP_SD + DP_SD_REL * fabs(dp),
			    DP_RES, -HUGE_VAL, DP_FS, STATUS_DP_OVERRANGE, &st);
	f->v[CH_TEMP] = quantize(r->temp + TEMP_SD * rng_normal(g), TEMP_RES);
	f->v[CH_WIDTH_L] = quantize(r->obs.width + r->lvdt_off[0] +
				    LVDT_SD * rng_normal(g), LVDT_RES);
	f->v[CH_WIDTH_R] = quantize(r->obs.width + r->lvdt_off[1] +
				    LVDT_SD * rng_normal(g), LVDT_RES);
	f->v[CH_STIR] = fmax(0.0, r->stir + STIR_SD * rng_normal(g));

	if (r->stalled || r->forced_stall)
		st |= STATUS_PUMP_STALL;
	if (r->leak > 0.0)
		st |= STATUS_JACK_FAULT;
	if ((st & STATUS_FAULT_MASK) == 0)
		st |= STATUS_READY;
	f->v[CH_STATUS] = (double)st;
}

/* The scene values the instruments use; scene_validate should have caught
 * these, but a rig built from a hand-filled scene must not divide by 0. */
static int
check_scene(const struct scene *s, char *err, size_t errlen)
{
	const struct { const char *key; double v; } need[] = {
		{ "fluid.density",          s->rho_f },
		{ "fines.density",          s->rho_s },
		{ "fines.container_volume", s->container_volume },
		{ "fines.settling_height",  s->settling_height },
	};

	for (size_t i = 0; i < sizeof(need) / sizeof(need[0]); i++) {
		if (need[i].v > 0.0 && isfinite(need[i].v))
			continue;
		snprintf(err, errlen, "rig: scene key '%s' = %g (SI) is not "
			 "positive (the fines container needs it)",
			 need[i].key, need[i].v);
		return FR_ERANGE;
	}
	return 0;
}

static double
settling_time(const struct scene *s)
{
	double mu = (!s->visc_auto && s->viscosity > 0.0) ? s->viscosity
							  : SETTLE_MU;
	double v_s = (s->rho_s - s->rho_f) * GRAVITY * s->d_f * s->d_f /
		     (18.0 * mu);

	/* Neutrally buoyant or sizeless fines never settle. */
	return v_s > 0.0 ? s->settling_height / v_s : HUGE_VAL;
}

int
rig_new(struct rig **out, const struct scene *s, uint64_t seed,
	char *err, size_t errlen)
{
	/* the scene's tier: a scene with fidelity = cfd-dem drives that tier */
	return rig_new_tier(out, s, s != NULL ? sim_tier_for_scene(s, NULL) : sim_tier_default(),
			    seed, err, errlen);
}

int
rig_new_tier(struct rig **out, const struct scene *s,
	     const struct sim_tier_ops *tier, uint64_t seed, char *err,
	     size_t errlen)
{
	struct rig *r = NULL;
	int rc;

	if (out == NULL || s == NULL) {
		snprintf(err, errlen, "rig: no scene given");
		return FR_EINVAL;
	}
	*out = NULL;
	rc = check_scene(s, err, errlen);
	if (rc < 0)
		goto fail;
	r = calloc(1, sizeof(*r));
	if (r == NULL) {
		snprintf(err, errlen, "rig: out of memory");
		rc = FR_ENOMEM;
		goto fail;
	}
	r->sc = *s;
	rc = sim_tier_new(&r->tier, tier, s, err, errlen);
	if (rc < 0)
		goto fail;
	rng_seed(&r->rng, seed);
	/* Calibration errors are drawn first, once: they are the rig's own. */
	r->dp_bias = DP_BIAS_SD * rng_normal(&r->rng);
	r->lvdt_off[0] = LVDT_OFF_SD * rng_normal(&r->rng);
	r->lvdt_off[1] = LVDT_OFF_SD * rng_normal(&r->rng);
	r->p_out = ATM;
	r->temp = OVEN_T0;
	r->sp[CH_TEMP_SP] = OVEN_T0;
	r->t_settle = settling_time(s);
	sim_tier_observe(r->tier, &r->obs);
	*out = r;
	return 0;
fail:
	rig_free(r);
	return rc;
}

void
rig_free(struct rig *r)
{
	if (r == NULL)
		return;
	sim_tier_free(r->tier);
	free(r);
}

double
rig_time(const struct rig *r)
{
	return r->t;
}

struct sim_tier *
rig_tier(const struct rig *r)
{
	return r->tier;
}

void
rig_observe(const struct rig *r, struct cell_obs *o)
{
	*o = r->obs;
}

void
rig_fault_pump_stall(struct rig *r, int on)
{
	r->forced_stall = on != 0;
}

void
rig_fault_jack_leak(struct rig *r, double rate)
{
	r->leak = rate > 0.0 && isfinite(rate) ? rate : 0.0;
}
