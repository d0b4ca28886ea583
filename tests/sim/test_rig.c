/* test_rig.c -- the virtual instruments against their datasheet.
 *
 * The cell is a fake tier (a sim_tier_ops table, tier.h, defined here and
 * handed to rig_new_tier): a Darcy resistor dp = mu L Q / (k0 W w0) with a
 * fixed width, which books the fines mass that arrives.  So every number
 * below is the instruments' alone, and each is checked against the
 * closed-form answer of its lag, ramp or washout.  The last tests run the
 * rig on the registered tiers. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>
#include "err.h"
#include "rig.h"
#include "plan.h"
#include "tc_scene.h"

/* ---- the fake tier ---------------------------------------------------- */

struct fake_cell {
	double coef;            /* Pa per m3/s */
	double width;           /* m */
	struct cell_load last;
	double m_in;            /* kg, sum of flow c_in dt */
	double max_dt;
	int    steps;
	int    fail;            /* step returns this when < 0 */
};

static int
fake_create(void **out, const struct scene *s, char *err, size_t errlen)
{
	struct fake_cell *c = calloc(1, sizeof(*c));

	(void)err;
	(void)errlen;
	if (c == NULL)
		return FR_ENOMEM;
	c->coef = s->viscosity * s->length / (s->k0 * s->width * s->pack_width);
	c->width = s->pack_width;
	*out = c;
	return 0;
}

static void
fake_free(void *m)
{
	free(m);
}

static int
fake_step(void *m, const struct cell_load *load, double dt)
{
	struct fake_cell *c = m;

	if (c->fail < 0)
		return c->fail;
	if (!(dt > 0) || !(load->flow >= 0) || !(load->c_in >= 0) ||
	    !isfinite(load->stress) || !isfinite(load->p_out) ||
	    !isfinite(load->temp))
		return FR_EINVAL;
	c->last = *load;
	c->m_in += load->flow * load->c_in * dt;
	c->max_dt = fmax(c->max_dt, dt);
	c->steps++;
	return 0;
}

static void
fake_observe(const void *m, struct cell_obs *o)
{
	const struct fake_cell *c = m;

	memset(o, 0, sizeof(*o));
	o->width = c->width;
	o->dp = c->coef * c->last.flow;
	o->m_in = c->m_in;
}

/* No begin, idle or profile: the rig needs none of them. */
static const struct sim_tier_ops fake_tier = {
	.version = 1,
	.name = "fake",
	.create = fake_create,
	.step = fake_step,
	.observe = fake_observe,
	.free = fake_free,
};

/* ---- helpers ---------------------------------------------------------- */

#define MPA      1.0e6
#define ML_MIN   (1.0e-6 / 60.0)
#define ATM      101325.0
#define Q200     (200.0 * ML_MIN)
#define VOL      1.0e-4          /* m3, container */

static struct fake_cell *
fake(struct rig *r)
{
	return sim_tier_model(rig_tier(r));
}

static void
test_scene(struct scene *s)
{
	memset(s, 0, sizeof(*s));
	s->length = 0.1;
	s->width = 0.05;
	s->pack_width = 0.004;
	s->k0 = 400.0 * 9.869233e-13;
	s->viscosity = 1.0e-3;
	s->rho_f = 1010.0;
	s->rho_s = 2650.0;
	s->d_f = 10.0e-6;
	s->container_volume = VOL;
	s->settling_height = 0.1;
}

/* A scene whose fake cell gives dp_at_200 at 200 mL/min. */
static void
scene_with_dp(struct scene *s, double dp_at_200)
{
	test_scene(s);
	s->k0 = s->viscosity * s->length * Q200 /
		(dp_at_200 * s->width * s->pack_width);
}

static struct rig *
make(const struct scene *s, uint64_t seed)
{
	struct rig *r = NULL;
	char err[FR_ERRLEN];

	assert_int_equal(rig_new_tier(&r, s, &fake_tier, seed, err, sizeof(err)), 0);
	assert_non_null(r);
	return r;
}

static void
set(struct rig *r, enum chan c, double v)
{
	char err[FR_ERRLEN];

	assert_int_equal(rig_set(r, c, v, err, sizeof(err)), 0);
}

static struct frame
rd(struct rig *r)
{
	struct frame f;

	rig_read(r, &f);
	return f;
}

static unsigned
status(const struct frame *f)
{
	return (unsigned)f->v[CH_STATUS];
}

/* ---- tests ------------------------------------------------------------ */

static void
test_initial_state(void **state)
{
	struct scene s;
	struct rig *r;
	struct frame f;

	(void)state;
	test_scene(&s);
	r = make(&s, 1);
	f = rd(r);
	assert_true(f.t == 0.0);
	assert_int_equal(status(&f), STATUS_READY);
	assert_true(f.v[CH_TEMP_SP] == 293.15);
	assert_true(fabs(f.v[CH_TEMP] - 293.15) < 0.11);
	assert_true(f.v[CH_STRESS_SP] == 0.0 && f.v[CH_ROUTE_SP] == 0.0);
	assert_true(fabs(f.v[CH_P_OUT] - ATM) < 1010.0);
	assert_true(f.v[CH_PUMP_VOL] == 0.0);
	rig_free(r);
	rig_free(NULL);
}

/* Closed form of the jack: a ramp at rate a from 0 to top through a lag
 * tau; y = a (t - tau (1 - e^-t/tau)) until T = top/a, then it relaxes. */
static double
jack_expected(double t, double a, double top, double tau)
{
	double T = top / a, yT;

	if (t <= T)
		return a * (t - tau * (1.0 - exp(-t / tau)));
	yT = a * (T - tau * (1.0 - exp(-T / tau)));
	return top - (top - yT) * exp(-(t - T) / tau);
}

static void
test_jack_ramp_limit(void **state)
{
	const double a = 0.7 * MPA / 60.0;
	struct scene s;
	struct rig *r;
	double t_prev = 0, y_prev = 0, t_cross = -1;

	(void)state;
	test_scene(&s);
	r = make(&s, 2);
	set(r, CH_RAMP_SP, a);
	set(r, CH_STRESS_SP, 3.0 * MPA);
	for (int i = 1; i <= 400; i++) {
		struct frame f;

		assert_int_equal(rig_advance(r, 1.0), 0);
		f = rd(r);
		/* 5 sd of the 5 kPa noise, plus half the 1 kPa resolution */
		assert_true(fabs(f.v[CH_STRESS] - jack_expected(f.t, a, 3.0 * MPA,
			    5.0)) < 25.5e3);
		if (t_cross < 0 && f.v[CH_STRESS] >= 1.5 * MPA)
			t_cross = t_prev + (1.5 * MPA - y_prev) /
				  (f.v[CH_STRESS] - y_prev) * (f.t - t_prev);
		t_prev = f.t;
		y_prev = f.v[CH_STRESS];
		if (i == 255)   /* 3 MPa at 0.7 MPa/min takes 257 s */
			assert_true(f.v[CH_STRESS] < 2.95 * MPA);
		if (i == 290)   /* and the lag is gone 6 tau later */
			assert_true(fabs(f.v[CH_STRESS] - 3.0 * MPA) < 25.5e3);
	}
	/* half way at 128.6 s of ramp plus the 5 s a lag trails a ramp by */
	assert_true(fabs(t_cross - (1.5 * MPA / a + 5.0)) < 1.0);
	rig_free(r);
}

/* ramp_sp above the servo's 5 MPa/min, or 0, both mean 5 MPa/min. */
static void
test_jack_rate_cap(void **state)
{
	const double amax = 5.0 * MPA / 60.0;
	const double ramps[2] = { 10.0 * MPA / 60.0, 0.0 };
	struct scene s;

	(void)state;
	test_scene(&s);
	for (int k = 0; k < 2; k++) {
		struct rig *r = make(&s, 3);
		struct frame f;

		set(r, CH_RAMP_SP, ramps[k]);
		set(r, CH_STRESS_SP, 10.0 * MPA);
		assert_int_equal(rig_advance(r, 60.0), 0);
		f = rd(r);
		assert_true(fabs(f.v[CH_STRESS] - jack_expected(60.0, amax,
			    10.0 * MPA, 5.0)) < 25.5e3);
		assert_true(f.v[CH_RAMP_SP] == ramps[k]);
		/* and down again at the same rate: 60 s from 10 MPa, with the
		 * lag now trailing above */
		assert_int_equal(rig_advance(r, 100.0), 0);
		set(r, CH_STRESS_SP, 0.0);
		assert_int_equal(rig_advance(r, 60.0), 0);
		f = rd(r);
		assert_true(fabs(f.v[CH_STRESS] - (10.0 * MPA -
			    jack_expected(60.0, amax, 10.0 * MPA, 5.0))) < 25.5e3);
		rig_free(r);
	}
}

static void
test_oven_lag(void **state)
{
	struct scene s;
	struct rig *r;
	struct frame f;
	double rise;

	(void)state;
	test_scene(&s);
	r = make(&s, 4);
	set(r, CH_TEMP_SP, 353.15);
	assert_int_equal(rig_advance(r, 300.0), 0);
	f = rd(r);
	rise = (f.v[CH_TEMP] - 293.15) / 60.0;
	assert_true(fabs(rise - (1.0 - exp(-1.0))) < 0.02 * (1.0 - exp(-1.0)));
	/* tighter: 5 sd of the 0.02 K sensor plus its 0.01 K step */
	assert_true(fabs(f.v[CH_TEMP] - (293.15 + 60.0 * (1.0 - exp(-1.0))))
		    < 0.11);
	rig_free(r);
}

/* Exact exponentials: one long call and many odd-sized ones agree. */
static void
test_any_dt_same_answer(void **state)
{
	struct scene s;
	struct rig *a, *b;
	struct frame fa, fb;

	(void)state;
	test_scene(&s);
	a = make(&s, 5);
	b = make(&s, 5);
	for (int k = 0; k < 2; k++) {
		struct rig *r = k ? b : a;
		set(r, CH_TEMP_SP, 353.15);
		set(r, CH_FLOW_SP, Q200);
		set(r, CH_STRESS_SP, 2.0 * MPA);
	}
	assert_int_equal(rig_advance(a, 300.0), 0);
	for (int i = 0; i < 7; i++)
		assert_int_equal(rig_advance(b, 300.0 / 7.0), 0);
	assert_true(fake(a)->max_dt <= 1.0 && fake(b)->max_dt <= 1.0);
	assert_int_equal(fake(a)->steps, 300);
	fa = rd(a);
	fb = rd(b);
	assert_true(fabs(fa.t - fb.t) < 1e-9);
	assert_true(fabs(fa.v[CH_PUMP_VOL] - fb.v[CH_PUMP_VOL]) <
		    1e-9 * fa.v[CH_PUMP_VOL]);
	assert_true(fabs(fa.v[CH_TEMP] - fb.v[CH_TEMP]) < 0.011);
	assert_true(fabs(fa.v[CH_STRESS] - fb.v[CH_STRESS]) < 1001.0);
	rig_free(a);
	rig_free(b);
}

static void
test_pump_volume_and_noise(void **state)
{
	const int n = 20000;
	struct scene s;
	struct rig *r;
	double sum = 0, sum2 = 0, sd;

	(void)state;
	test_scene(&s);
	r = make(&s, 6);
	set(r, CH_FLOW_SP, Q200);
	assert_int_equal(rig_advance(r, 600.0), 0);
	/* integral of Q (1 - e^-t/2 s) over 600 s */
	assert_true(fabs(rd(r).v[CH_PUMP_VOL] - Q200 * (600.0 - 2.0 *
		    (1.0 - exp(-300.0)))) < 1e-9 * Q200 * 600.0);
	for (int i = 0; i < n; i++) {
		double q = rd(r).v[CH_FLOW];
		sum += q;
		sum2 += q * q;
	}
	/* pulsation 0.05 % of rate and 0.005 mL/min readback, independent */
	sd = sqrt(pow(5e-4 * Q200, 2) + pow(0.005 * ML_MIN, 2));
	assert_true(fabs(sum / n - Q200) < 5.0 * sd / sqrt(n));
	assert_true(fabs(sqrt(sum2 / n - pow(sum / n, 2)) / sd - 1.0) < 0.05);
	rig_free(r);
}

/* 200 mL/min into a pack that needs 20 MPa for it: the pump stalls above
 * 10 MPa, its rate decays, it resumes below 9 MPa; at 50 mL/min (5 MPa)
 * it runs clean. */
static void
test_pump_stall_and_recovery(void **state)
{
	struct scene s;
	struct rig *r;
	struct frame f;
	int stalls = 0, resumes = 0, was = 0;

	(void)state;
	scene_with_dp(&s, 20.0 * MPA);
	r = make(&s, 7);
	set(r, CH_FLOW_SP, Q200);
	for (int i = 0; i < 300; i++) {
		struct fake_cell *c = fake(r);
		double p_in = c->last.p_out + c->coef * c->last.flow;
		int now;

		assert_int_equal(rig_advance(r, 0.1), 0);
		f = rd(r);
		now = (status(&f) & STATUS_PUMP_STALL) != 0;
		if (now && !was) {
			stalls++;
			assert_true(p_in > 10.0 * MPA);
		}
		if (!now && was) {
			resumes++;
			assert_true(p_in < 9.0 * MPA);
		}
		if (now)
			assert_true((status(&f) & STATUS_READY) == 0);
		was = now;
	}
	assert_true(stalls >= 1 && resumes >= 1);
	set(r, CH_FLOW_SP, 50.0 * ML_MIN);
	assert_int_equal(rig_advance(r, 60.0), 0);
	f = rd(r);
	/* running, though 5 MPa is over both pressure gauges' spans */
	assert_int_equal(status(&f), STATUS_PIN_OVERRANGE | STATUS_DP_OVERRANGE);
	assert_true(f.v[CH_P_IN] == 3.5e6);
	assert_true(fabs(f.v[CH_FLOW] / (50.0 * ML_MIN) - 1.0) < 0.003);
	rig_free(r);
}

/* Fault hooks (fracsim serve --faults): a forced stall stops the pump
 * whatever the pressure, a jack leak bleeds stress at its rate; both raise
 * their status bit and clear when switched off. */
static void
test_fault_hooks(void **state)
{
	struct scene s;
	struct rig *r;
	struct frame f;
	double held;

	(void)state;
	scene_with_dp(&s, 5e3);
	r = make(&s, 3);
	set(r, CH_FLOW_SP, Q200);
	set(r, CH_STRESS_SP, 10.0 * MPA);
	assert_int_equal(rig_advance(r, 600.0), 0);
	f = rd(r);
	assert_int_equal(status(&f) & STATUS_FAULT_MASK, 0);
	held = f.v[CH_STRESS];

	rig_fault_pump_stall(r, 1);
	assert_int_equal(rig_advance(r, 30.0), 0);   /* 15 pump time constants */
	f = rd(r);
	assert_true((status(&f) & STATUS_PUMP_STALL) != 0);
	assert_true((status(&f) & STATUS_READY) == 0);
	assert_true(f.v[CH_FLOW] < 1e-3 * Q200);
	rig_fault_pump_stall(r, 0);
	assert_int_equal(rig_advance(r, 30.0), 0);
	f = rd(r);
	assert_int_equal(status(&f) & STATUS_FAULT_MASK, 0);
	assert_true(fabs(f.v[CH_FLOW] / Q200 - 1.0) < 0.003);

	/* 1 MPa/min bleed against a 5 s servo: the stress sits below its set
	 * point by about rate * tau (83 kPa) */
	rig_fault_jack_leak(r, 1.0 * MPA / 60.0);
	assert_int_equal(rig_advance(r, 60.0), 0);
	f = rd(r);
	assert_true((status(&f) & STATUS_JACK_FAULT) != 0);
	assert_true(held - f.v[CH_STRESS] > 50e3);
	rig_fault_jack_leak(r, 0);
	assert_int_equal(rig_advance(r, 60.0), 0);
	f = rd(r);
	assert_int_equal(status(&f) & STATUS_FAULT_MASK, 0);
	assert_true(fabs(f.v[CH_STRESS] - 10.0 * MPA) < 30e3);
	rig_free(r);
}

static double
charged_mass(const struct scene *s, double f)
{
	double rho = 1.0 / ((1.0 - f) / s->rho_f + f / s->rho_s);

	return f * rho * s->container_volume;
}

/* A well-stirred tank of volume V washed at Q: m = m0 e^-Qt/V, and all
 * of it ends up in the cell. */
static void
test_container_washout_mass_balance(void **state)
{
	struct scene s;
	struct rig *r;
	double m0;

	(void)state;
	test_scene(&s);
	m0 = charged_mass(&s, 0.05);
	r = make(&s, 8);
	set(r, CH_FINES_SP, 0.05);
	set(r, CH_STIR_SP, 5.0);
	set(r, CH_FLOW_SP, Q200);
	assert_int_equal(rig_advance(r, 30.0), 0);   /* route 0: nothing leaves */
	assert_true(fake(r)->m_in == 0.0 && fake(r)->last.c_in == 0.0);
	set(r, CH_ROUTE_SP, 1.0);
	assert_int_equal(rig_advance(r, 30.0), 0);   /* one V/Q */
	assert_true(fabs((m0 - fake(r)->m_in) / m0 - exp(-1.0)) < 1e-3);
	/* the last step's c_in is its mean: m1 (e^(Q h/V) - 1) / (Q h) */
	assert_true(fabs(fake(r)->last.c_in * Q200 / ((m0 - fake(r)->m_in) *
		    expm1(Q200 / VOL)) - 1.0) < 1e-3);
	assert_int_equal(rig_advance(r, 3000.0), 0);
	assert_true(fabs(fake(r)->m_in - m0) < 1e-9 * m0);
	assert_true(fake(r)->last.c_in == 0.0);      /* emptied: exactly 0 */
	assert_true(rd(r).v[CH_FINES_SP] == 0.05);

	/* the same value written again recharges; 0 empties */
	set(r, CH_FINES_SP, 0.05);
	assert_int_equal(rig_advance(r, 1.0), 0);
	assert_true(fake(r)->last.c_in > 0.9 * m0 / VOL);
	set(r, CH_FINES_SP, 0.0);
	assert_int_equal(rig_advance(r, 1.0), 0);
	assert_true(fake(r)->last.c_in == 0.0);
	rig_free(r);
}

/* With the stirrer off the suspended share decays with the Stokes time
 * H / v_s; switched on again, it comes back up within seconds. */
static void
test_settling_when_stirrer_stops(void **state)
{
	struct scene s;
	struct rig *r;
	double m0, v_s, t_s, chi, want, m_now;

	(void)state;
	test_scene(&s);
	m0 = charged_mass(&s, 0.05);
	v_s = (s.rho_s - s.rho_f) * 9.80665 * s.d_f * s.d_f / (18.0 * 1e-3);
	t_s = s.settling_height / v_s;
	r = make(&s, 9);
	set(r, CH_FINES_SP, 0.05);
	set(r, CH_STIR_SP, 5.0);
	set(r, CH_FLOW_SP, Q200);
	assert_int_equal(rig_advance(r, 60.0), 0);
	set(r, CH_STIR_SP, 0.0);
	assert_int_equal(rig_advance(r, t_s), 0);
	assert_true(rd(r).v[CH_STIR] < 0.06);
	set(r, CH_ROUTE_SP, 1.0);
	assert_int_equal(rig_advance(r, 1.0), 0);
	/* the stirrer coasts below 0.5 rev/s 2 ln 10 = 4.6 s after stopping:
	 * settling starts with the 1 s step that begins after that (5 s) */
	chi = exp(-(t_s + 1.0 - 5.0) / t_s);
	want = m0 / (Q200 * 1.0) * (1.0 - exp(-Q200 * chi * 1.0 / VOL));
	assert_true(fabs(fake(r)->last.c_in / want - 1.0) < 0.005);

	set(r, CH_ROUTE_SP, 0.0);
	set(r, CH_STIR_SP, 5.0);
	assert_int_equal(rig_advance(r, 60.0), 0);
	set(r, CH_ROUTE_SP, 1.0);
	assert_int_equal(rig_advance(r, 1.0), 0);
	m_now = m0 - fake(r)->m_in;
	assert_true(fabs(fake(r)->last.c_in * Q200 * 1.0 / (m_now *
		    expm1(Q200 / VOL)) - 1.0) < 0.01);
	rig_free(r);
}

static void
test_bpr_and_gauges(void **state)
{
	struct scene s;
	struct rig *r;
	struct frame f;
	double p1;

	(void)state;
	test_scene(&s);
	r = make(&s, 10);
	assert_int_equal(rig_advance(r, 10.0), 0);
	f = rd(r);
	assert_true(fabs(f.v[CH_P_OUT] - ATM) < 1010.0);   /* never below 1 atm */
	set(r, CH_BPR_SP, 0.5 * MPA);
	assert_int_equal(rig_advance(r, 1.0), 0);
	f = rd(r);
	p1 = ATM + (0.5 * MPA - ATM) * (1.0 - exp(-1.0));
	assert_true(fabs(f.v[CH_P_OUT] - p1) < 1010.0);
	assert_true(fmod(f.v[CH_P_OUT], 10.0) == 0.0);      /* 10 Pa steps */
	/* LVDTs: whole micrometres, near the cell width */
	for (int i = 0; i < 100; i++) {
		f = rd(r);
		for (int k = CH_WIDTH_L; k <= CH_WIDTH_R; k++) {
			double um = f.v[k] / 1e-6;
			assert_true(fabs(um - round(um)) < 1e-6);
			assert_true(fabs(f.v[k] - s.pack_width) < 12e-6);
		}
		assert_true(f.v[CH_DP] == round(f.v[CH_DP]));
		assert_true(fabs(f.v[CH_DP]) < 5.0 * 35.0 + 30.0);
	}
	rig_free(r);
}

static void
test_overrange_clamp(void **state)
{
	struct scene s;
	struct rig *r;
	struct frame f;

	(void)state;
	scene_with_dp(&s, 1.0 * MPA);
	r = make(&s, 11);
	set(r, CH_FLOW_SP, Q200);
	assert_int_equal(rig_advance(r, 30.0), 0);
	f = rd(r);
	assert_true(f.v[CH_DP] == 350.0e3);
	assert_true(status(&f) & STATUS_DP_OVERRANGE);
	assert_true((status(&f) & (STATUS_READY | STATUS_PIN_OVERRANGE)) == 0);
	assert_true(fabs(f.v[CH_P_IN] - (ATM + 1.0 * MPA)) < 1010.0);

	set(r, CH_BPR_SP, 3.0 * MPA);          /* p_in 4 MPa over a 3.5 MPa gauge */
	assert_int_equal(rig_advance(r, 30.0), 0);
	f = rd(r);
	assert_true(f.v[CH_P_IN] == 3.5e6);
	assert_true(status(&f) & STATUS_PIN_OVERRANGE);

	set(r, CH_BPR_SP, 0.0);
	set(r, CH_FLOW_SP, 10.0 * ML_MIN);     /* 50 kPa: back in range */
	assert_int_equal(rig_advance(r, 30.0), 0);
	f = rd(r);
	assert_int_equal(status(&f), STATUS_READY);
	assert_true(fabs(f.v[CH_DP] - 50.0e3) < 5.0 * 35.0 + 5.0 * 30.0);
	rig_free(r);
}

static void
expect_err(struct rig *r, enum chan c, double v, int code,
	   const char *s1, const char *s2)
{
	char err[FR_ERRLEN] = "";

	assert_int_equal(rig_set(r, c, v, err, sizeof(err)), code);
	assert_non_null(strstr(err, s1));
	if (s2 != NULL)
		assert_non_null(strstr(err, s2));
}

static void
test_set_errors(void **state)
{
	struct scene s;
	struct rig *r;
	struct frame f;

	(void)state;
	test_scene(&s);
	r = make(&s, 12);
	expect_err(r, CH_DP, 1.0, FR_EINVAL, "channel 'dp' is not a set point", NULL);
	expect_err(r, CH_STATUS, 0.0, FR_EINVAL, "'status' is not a set point", NULL);
	expect_err(r, CH_FLOW_SP, NAN, FR_EINVAL, "'flow_sp'", "not a finite");
	expect_err(r, (enum chan)99, 0.0, FR_EINVAL, "channel 99 does not exist", NULL);
	expect_err(r, CH_STRESS_SP, 80.0 * MPA, FR_ERANGE, "'stress_sp': 80 MPa",
		   "0..70 MPa");
	expect_err(r, CH_RAMP_SP, -1.0 * MPA / 60.0, FR_ERANGE,
		   "'ramp_sp': -1 MPa/min", ">= 0 MPa/min");
	expect_err(r, CH_FLOW_SP, -1.0 * ML_MIN, FR_ERANGE, "'flow_sp': -1 mL/min",
		   "0..1000 mL/min");
	expect_err(r, CH_FLOW_SP, 1200.0 * ML_MIN, FR_ERANGE, "1200 mL/min", NULL);
	expect_err(r, CH_BPR_SP, 4.0 * MPA, FR_ERANGE, "'bpr_sp': 4 MPa", "0..3.5 MPa");
	expect_err(r, CH_TEMP_SP, 500.0, FR_ERANGE, "'temp_sp': 500 K",
		   "273.15..473.15 K");
	expect_err(r, CH_STIR_SP, 25.0, FR_ERANGE, "'stir_sp': 25 rev/s", "0..20 rev/s");
	expect_err(r, CH_FINES_SP, 0.6, FR_ERANGE, "'fines_sp': 0.6 kg/kg",
		   "0..0.5 kg/kg");
	expect_err(r, CH_ROUTE_SP, 0.5, FR_ERANGE, "'route_sp': 0.5", "0: clean bypass");
	/* nothing failed was applied; what passed reads back exactly */
	set(r, CH_STRESS_SP, 27.0 * MPA);
	set(r, CH_FLOW_SP, 1000.0 * ML_MIN);
	set(r, CH_ROUTE_SP, 1.0);
	set(r, CH_FINES_SP, 0.02);
	f = rd(r);
	assert_true(f.v[CH_STRESS_SP] == 27.0 * MPA);
	assert_true(f.v[CH_FLOW_SP] == 1000.0 * ML_MIN);
	assert_true(f.v[CH_ROUTE_SP] == 1.0 && f.v[CH_FINES_SP] == 0.02);
	assert_true(f.v[CH_BPR_SP] == 0.0 && f.v[CH_TEMP_SP] == 293.15);

	assert_int_equal(rig_advance(r, 0.0), FR_EINVAL);
	assert_int_equal(rig_advance(r, -1.0), FR_EINVAL);
	assert_int_equal(rig_advance(r, NAN), FR_EINVAL);
	assert_int_equal(rig_advance(r, INFINITY), FR_EINVAL);
	fake(r)->fail = FR_EDRIVER;           /* a cell failure comes back up */
	assert_int_equal(rig_advance(r, 1.0), FR_EDRIVER);
	rig_free(r);
}

static void
test_bad_scene(void **state)
{
	struct scene s;
	struct rig *r = (struct rig *)&s;
	char err[FR_ERRLEN] = "";

	(void)state;
	test_scene(&s);
	s.container_volume = 0.0;
	assert_int_equal(rig_new(&r, &s, 1, err, sizeof(err)), FR_ERANGE);
	assert_null(r);
	assert_non_null(strstr(err, "fines.container_volume"));
	assert_int_equal(rig_new(&r, NULL, 1, err, sizeof(err)), FR_EINVAL);
}

static void
run_scenario(struct rig *r, struct frame *out, int n)
{
	set(r, CH_RAMP_SP, 1.0 * MPA / 60.0);
	set(r, CH_STRESS_SP, 3.0 * MPA);
	set(r, CH_FLOW_SP, Q200);
	set(r, CH_STIR_SP, 5.0);
	set(r, CH_FINES_SP, 0.05);
	set(r, CH_ROUTE_SP, 1.0);
	set(r, CH_TEMP_SP, 323.15);
	for (int i = 0; i < n; i++) {
		assert_int_equal(rig_advance(r, 2.5), 0);
		rig_read(r, &out[i]);
	}
}

static void
test_reproducible(void **state)
{
	enum { N = 200 };
	static struct frame a[N], b[N], c[N];
	struct scene s;
	struct rig *ra, *rb, *rc;

	(void)state;
	test_scene(&s);
	ra = make(&s, 7);
	rb = make(&s, 7);
	rc = make(&s, 8);
	run_scenario(ra, a, N);
	run_scenario(rb, b, N);
	run_scenario(rc, c, N);
	assert_memory_equal(a, b, sizeof(a));
	assert_memory_not_equal(&a[0], &c[0], sizeof(a[0]));
	assert_memory_not_equal(a, c, sizeof(a));
	rig_free(ra);
	rig_free(rb);
	rig_free(rc);
}

/* ---- the rig on the registered tiers ---------------------------------- */

/* A short schedule of the paper's cell: 3 MPa, 9 MPa, then 9 MPa again
 * with 2 % fines charged into the container (the container's volume over
 * the flow is the plan's injection time: a washout c0 exp(-Q t / V)
 * delivers the same c0 V as a constant c0 over V / Q). */
static void
short_schedule(struct scene *s)
{
	static const char *const kv[] = {
		"schedule", "stress", "3 MPa, 9 MPa, 9 MPa",
		"stage 3", "fines", "2 %",
		NULL,
	};
	char err[FR_ERRLEN] = "";

	tc_scene(s, "etc/scenes/paper.ini", kv, 0);
	s->sched.st[2].injection = s->container_volume / s->sched.st[2].flow;
	assert_int_equal(scene_validate(s, err, sizeof(err)), 0);
}

/* Drive the rig through the schedule the way the sequencer does (set
 * points at a stage's start, the state read at its end). */
static void
rig_schedule(struct rig *r, const struct scene *s, struct cell_obs *out)
{
	set(r, CH_STIR_SP, 5.0);
	for (int i = 0; i < s->sched.n; i++) {
		const struct scene_stage *st = &s->sched.st[i];

		set(r, CH_STRESS_SP, st->stress);
		set(r, CH_FLOW_SP, st->flow);
		set(r, CH_TEMP_SP, st->temp);
		set(r, CH_BPR_SP, st->p_out);
		if (st->fines > 0) {
			set(r, CH_FINES_SP, st->fines);
			set(r, CH_ROUTE_SP, 1.0);
		}
		assert_int_equal(rig_advance(r, st->hold), 0);
		rig_observe(r, &out[i]);
	}
}

static void
rel_close(const char *tier, int stage, const char *what, double got,
	  double want, double tol)
{
	if (!(fabs(got - want) <= tol * fabs(want)))
		fail_msg("%s tier, stage %d, %s: rig %.10g vs plan %.10g "
			 "(tol %g)", tier, stage, what, got, want, tol);
}

/* The rig runs on every registered tier (the analytic one by closed-form
 * stages of one sub-step each), and at the end of each hold agrees with
 * plan_run of the same schedule on that tier.  They differ only where the
 * rig is a rig, and the tolerances say by how much (measured: about 5x
 * below each):
 *   embedment 5e-4  the plan's first stage takes its first step at dp = 0,
 *                   so its largest s' is dp/2 (1 kPa of 3 MPa) higher, and
 *                   d_eq goes as s'^(2/3); the jack's ramp delays settling
 *   dp, kw    2e-4  and the width 1e-5: the same, through the width
 *   viscosity 1e-5  the oven is e^-12 short of its set point after 1 h
 *   fines     1e-3  the container washes out over minutes, the plan
 *                   injects c0 for V/Q (the same mass, 1e-9); the
 *                   continuum's capture sees the difference
 * and the fines books balance on the rig as in the cell. */
static void
test_rig_on_every_tier(void **state)
{
	struct scene s;
	char err[FR_ERRLEN] = "";

	(void)state;
	short_schedule(&s);
	for (size_t k = 0; k < sim_tier_count(); k++) {
		const struct sim_tier_ops *tier = sim_tier_at(k);
		struct plan p;
		struct plan_stage want[SCENE_MAX_STAGES];
		struct cell_obs got[SCENE_MAX_STAGES];
		struct rig *r = NULL;

		/* the checks below are of the fines' books; a tier without fines
		 * (dem) runs on the rig in tests/sim/test_tier_dem.c, and the
		 * grain-scale cfd-dem tier (whose pack the rig's ramps settle
		 * step by step, not at once) in tests/sim/test_tier_cfddem.c */
		if (!tier->fines || tier == &sim_tier_cfd_dem)
			continue;

		plan_make(&p, &s);
		assert_int_equal(plan_run(&s, &p, tier, want, NULL, err, sizeof(err)), 0);
		assert_int_equal(rig_new_tier(&r, &s, tier, 1, err, sizeof(err)), 0);
		assert_ptr_equal(sim_tier_ops_of(rig_tier(r)), tier);
		rig_schedule(r, &s, got);
		for (int i = 0; i < s.sched.n; i++) {
			const struct cell_obs *w = &want[i].obs, *g = &got[i];

			double books = g->m_deposit + g->m_susp + g->m_ret + g->m_out;

			rel_close(tier->name, i + 1, "width", g->width, w->width, 1e-5);
			rel_close(tier->name, i + 1, "embedment", g->embed, w->embed, 5e-4);
			rel_close(tier->name, i + 1, "dp", g->dp, w->dp, 2e-4);
			rel_close(tier->name, i + 1, "kw", g->conductivity,
				  w->conductivity, 2e-4);
			rel_close(tier->name, i + 1, "viscosity", g->viscosity,
				  w->viscosity, 1e-5);
			rel_close(tier->name, i + 1, "fines in", g->m_in, w->m_in, 1e-9);
			rel_close(tier->name, i + 1, "retained", g->m_ret, w->m_ret, 1e-3);
			rel_close(tier->name, i + 1, "deposit", g->m_deposit,
				  w->m_deposit, 1e-3);
			rel_close(tier->name, i + 1, "produced", g->m_out, w->m_out, 1e-3);
			rel_close(tier->name, i + 1, "front", g->front, w->front, 1e-4);
			rel_close(tier->name, i + 1, "books", books, g->m_in + g->m_eroded,
				  1e-9);
		}
		/* the schedule did what it says: the pack narrowed with the
		 * stress, and the fines cost it conductivity */
		assert_true(got[1].width < got[0].width);
		assert_true(got[2].m_ret > 0 && got[2].conductivity
			    < 0.2 * got[1].conductivity);
		rig_free(r);
	}
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_initial_state),
		cmocka_unit_test(test_jack_ramp_limit),
		cmocka_unit_test(test_jack_rate_cap),
		cmocka_unit_test(test_oven_lag),
		cmocka_unit_test(test_any_dt_same_answer),
		cmocka_unit_test(test_pump_volume_and_noise),
		cmocka_unit_test(test_pump_stall_and_recovery),
		cmocka_unit_test(test_fault_hooks),
		cmocka_unit_test(test_container_washout_mass_balance),
		cmocka_unit_test(test_settling_when_stirrer_stops),
		cmocka_unit_test(test_bpr_and_gauges),
		cmocka_unit_test(test_overrange_clamp),
		cmocka_unit_test(test_set_errors),
		cmocka_unit_test(test_bad_scene),
		cmocka_unit_test(test_reproducible),
		cmocka_unit_test(test_rig_on_every_tier),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
