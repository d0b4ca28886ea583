/* test_safety.c -- limits on recipes, set points and readings; safe state. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "err.h"
#include "fake_drv.h"
#include "safety.h"
#include "tc_rigconf.h"

static void
conf(struct rigconf *c)
{
	tc_rigconf_limits(c, "etc/fracrig.conf");
}

static void
test_recipe_limits(void **state)
{
	struct rigconf c;
	struct recipe r;
	char err[FR_ERRLEN];

	(void)state;
	conf(&c);
	memset(&r, 0, sizeof r);
	snprintf(r.path, sizeof r.path, "x.ini");
	r.n_stages = 2;
	r.stage[0] = (struct recipe_stage){ 3e6, 3600, 200e-6 / 60, 0 };
	r.stage[1] = (struct recipe_stage){ 27e6, 3600, 200e-6 / 60, 0 };
	r.temperature = 299.15;
	r.ramp = 0.7e6 / 60;
	r.back_pressure = 101325;
	assert_int_equal(safety_check_recipe(&c, &r, err, sizeof err), 0);

	r.stage[1].stress = 40e6;
	assert_int_equal(safety_check_recipe(&c, &r, err, sizeof err), FR_ESAFETY);
	assert_non_null(strstr(err, "x.ini"));
	assert_non_null(strstr(err, "stress_sp 40 MPa exceeds max_stress 35 MPa"));
	assert_non_null(strstr(err, "etc/fracrig.conf"));

	r.stage[1].stress = 27e6;
	r.stage[0].flow = 500e-6 / 60;
	assert_int_equal(safety_check_recipe(&c, &r, err, sizeof err), FR_ESAFETY);
	assert_non_null(strstr(err, "flow_sp 500 mL/min exceeds max_flow 400 mL/min"));

	r.stage[0].flow = 200e-6 / 60;
	r.temperature = 473.15;
	assert_int_equal(safety_check_recipe(&c, &r, err, sizeof err), FR_ESAFETY);
	assert_non_null(strstr(err, "max_temperature"));
}

/* Limits that come from the rig, checked before a test: the stirrer speed
 * against max_stirrer, and every refusal names the recipe's line, key and
 * the allowed range. */
static void
test_recipe_rig_limits(void **state)
{
	struct rigconf c;
	struct recipe r;
	char err[FR_ERRLEN];
	char text[] = "[conditions]\nramp = 50 MPa/min\n[fines]\nstirrer = 1000000 rpm\n"
		      "[stages]\nstress = 3 MPa, 40 MPa\n";

	(void)state;
	conf(&c);
	memset(&r, 0, sizeof r);
	snprintf(r.path, sizeof r.path, "x.ini");
	r.text = text;
	r.n_stages = 1;
	r.stage[0] = (struct recipe_stage){ 3e6, 3600, 200e-6 / 60, 0 };
	r.temperature = 299.15;
	r.ramp = 0.7e6 / 60;
	r.back_pressure = 101325;
	r.stirrer = 5;
	assert_int_equal(safety_check_recipe(&c, &r, err, sizeof err), 0);

	r.stirrer = 1e6 / 60;         /* 1e6 rpm: the driver would refuse it at stage 1 */
	assert_int_equal(safety_check_recipe(&c, &r, err, sizeof err), FR_ESAFETY);
	assert_non_null(strstr(err, "x.ini:4: [fines] stirrer = '1000000 rpm'"));
	assert_non_null(strstr(err, "exceeds max_stirrer 1200 rpm of etc/fracrig.conf"));
	assert_non_null(strstr(err, "allowed: up to 1200 rpm"));
	/* the same speed written to the rig mid-test */
	assert_int_equal(safety_check_setpoint(&c, CH_STIR_SP, 1e6 / 60, err, sizeof err), FR_ESAFETY);
	assert_int_equal(safety_check_setpoint(&c, CH_STIR_SP, 5, err, sizeof err), 0);

	r.stirrer = 5;
	r.ramp = 50e6 / 60;
	assert_int_equal(safety_check_recipe(&c, &r, err, sizeof err), FR_ESAFETY);
	assert_non_null(strstr(err, "x.ini:2: [conditions] ramp = '50 MPa/min'"));
	assert_non_null(strstr(err, "allowed: up to 5 MPa/min"));

	r.ramp = 0.7e6 / 60;
	r.n_stages = 2;
	r.stage[1] = (struct recipe_stage){ 40e6, 3600, 200e-6 / 60, 0 };
	assert_int_equal(safety_check_recipe(&c, &r, err, sizeof err), FR_ESAFETY);
	assert_non_null(strstr(err, "x.ini:6: [stages] stress = '3 MPa, 40 MPa'"));
	assert_non_null(strstr(err, "stress_sp 40 MPa exceeds max_stress 35 MPa"));

	/* a key the file leaves to its default is named as such */
	r.n_stages = 1;
	r.back_pressure = 5e6;
	assert_int_equal(safety_check_recipe(&c, &r, err, sizeof err), FR_ESAFETY);
	assert_non_null(strstr(err, "x.ini: [conditions] back_pressure (default)"));
}

static void
test_frame_limits(void **state)
{
	struct rigconf c;
	struct frame f;
	char err[FR_ERRLEN];

	(void)state;
	conf(&c);
	for (int i = 0; i < CH_COUNT; i++)
		f.v[i] = 0;
	f.v[CH_STRESS] = 27e6;
	f.v[CH_DP] = 5e3;
	f.v[CH_P_IN] = 2e5;
	f.v[CH_TEMP] = 299.15;
	assert_int_equal(safety_check_frame(&c, &f, err, sizeof err), 0);
	f.v[CH_DP] = NAN;      /* a dropout is not an overpressure */
	assert_int_equal(safety_check_frame(&c, &f, err, sizeof err), 0);
	f.v[CH_DP] = 352.1e3;
	assert_int_equal(safety_check_frame(&c, &f, err, sizeof err), FR_ESAFETY);
	assert_non_null(strstr(err, "dp 352.1 kPa exceeds max_dp 340 kPa"));
	f.v[CH_DP] = 5e3;
	f.v[CH_P_IN] = 3.2e6;
	assert_int_equal(safety_check_frame(&c, &f, err, sizeof err), FR_ESAFETY);
	assert_non_null(strstr(err, "p_in 3.2 MPa exceeds max_inlet_pressure 3 MPa"));
	f.v[CH_P_IN] = 2e5;
	f.v[CH_STRESS] = 36e6;
	assert_int_equal(safety_check_frame(&c, &f, err, sizeof err), FR_ESAFETY);
	assert_non_null(strstr(err, "stress 36 MPa"));
}

static void
test_setpoints(void **state)
{
	struct rigconf c;
	char err[FR_ERRLEN];

	(void)state;
	conf(&c);
	assert_int_equal(safety_check_setpoint(&c, CH_STRESS_SP, 27e6, err, sizeof err), 0);
	assert_int_equal(safety_check_setpoint(&c, CH_STRESS_SP, 36e6, err, sizeof err), FR_ESAFETY);
	assert_int_equal(safety_check_setpoint(&c, CH_FLOW_SP, NAN, err, sizeof err), FR_EINVAL);
	assert_non_null(strstr(err, "flow_sp"));
	assert_int_equal(safety_check_setpoint(&c, CH_ROUTE_SP, 1, err, sizeof err), 0);
}

static void
test_safe_state(void **state)
{
	struct rigconf c;
	struct frame last;
	struct drv *d;
	char err[FR_ERRLEN];

	(void)state;
	conf(&c);
	fake_reset();
	d = fake_new();
	fake_state.sp[CH_FLOW_SP] = 1e-6;
	fake_state.sp[CH_ROUTE_SP] = 1;
	memset(&last, 0, sizeof last);
	last.v[CH_STRESS] = 14.9e6;
	assert_int_equal(safety_safe_state(&c, d, &last, 1e4, err, sizeof err), 0);
	assert_true(fake_state.sp[CH_FLOW_SP] == 0);
	assert_true(fake_state.sp[CH_ROUTE_SP] == 0);
	assert_true(fake_state.sp[CH_STIR_SP] == 0);
	assert_true(fake_state.sp[CH_STRESS_SP] == 14.9e6);   /* held */

	c.safe_stress_ramp = 1;
	assert_int_equal(safety_safe_state(&c, d, &last, 1e4, err, sizeof err), 0);
	assert_true(fake_state.sp[CH_STRESS_SP] == 0);          /* ramped down */
	assert_true(fake_state.sp[CH_RAMP_SP] == 1e4);

	/* an over-stress is held at the limit, not at the bad value */
	c.safe_stress_ramp = 0;
	last.v[CH_STRESS] = 36e6;
	assert_int_equal(safety_safe_state(&c, d, &last, 1e4, err, sizeof err), 0);
	assert_true(fake_state.sp[CH_STRESS_SP] == 35e6);
}

/* At zero load the load cell reads a little below zero (-6 kPa on the
 * virtual rig).  Holding that reading as the set point is a write the
 * instrument refuses, and the safe state must not be "incomplete" because
 * of sensor noise: every set point is clamped into its channel's range. */
static void
test_safe_state_noise_below_zero(void **state)
{
	struct rigconf c;
	struct frame last;
	struct drv *d;
	char err[FR_ERRLEN] = "";

	(void)state;
	conf(&c);
	fake_reset();
	fake_state.strict = 1;
	d = fake_new();
	fake_state.sp[CH_STRESS_SP] = 1e6;
	memset(&last, 0, sizeof last);
	last.v[CH_STRESS] = -0.006e6;
	last.v[CH_STATUS] = STATUS_READY;
	assert_int_equal(safety_safe_state(&c, d, &last, 1e4, err, sizeof err), 0);
	assert_true(fake_state.sp[CH_STRESS_SP] == 0);          /* clamped to the range */
	assert_true(fake_state.sp[CH_FLOW_SP] == 0);

	/* ramp_down at a rate above the rig's limit: the limit */
	c.safe_stress_ramp = 1;
	assert_int_equal(safety_safe_state(&c, d, &last, 1e9, err, sizeof err), 0);
	assert_true(fake_state.sp[CH_RAMP_SP] == c.max_ramp);
	assert_true(fake_state.sp[CH_STRESS_SP] == 0);
	/* a negative or NaN rate: the limit too, never a refused write */
	assert_int_equal(safety_safe_state(&c, d, &last, -5, err, sizeof err), 0);
	assert_true(fake_state.sp[CH_RAMP_SP] == c.max_ramp);
	assert_int_equal(safety_safe_state(&c, d, &last, NAN, err, sizeof err), 0);
	assert_true(fake_state.sp[CH_RAMP_SP] == c.max_ramp);
}

/* ---- safety_watch: bad data, recovery, watchdog ---- */

struct evlog {
	int  n;
	char kind[16][16];
	char msg[16][FR_ERRLEN];
	double t[16];
};

static void
log_event(void *user, double t, const char *level, const char *kind, const char *msg)
{
	struct evlog *l = user;

	(void)level;
	if (l->n < 16) {
		l->t[l->n] = t;
		snprintf(l->kind[l->n], sizeof l->kind[0], "%s", kind);
		snprintf(l->msg[l->n], sizeof l->msg[0], "%s", msg);
		l->n++;
	}
}

static void
good_frame(struct frame *f, double t)
{
	memset(f, 0, sizeof *f);
	f->t = t;
	f->v[CH_DP] = 2000;
	f->v[CH_FLOW] = 200e-6 / 60;
	f->v[CH_TEMP] = 299.15;
	f->v[CH_WIDTH_L] = f->v[CH_WIDTH_R] = 3.9e-3;
	f->v[CH_STATUS] = STATUS_READY;
}

static void
test_watch_comms_lost_and_back(void **state)
{
	struct rigconf c;
	struct safety_watch w;
	struct evlog l = { 0 };
	struct frame f;
	char err[FR_ERRLEN] = "";

	(void)state;
	conf(&c);
	c.watchdog = 10;
	safety_watch_init(&w, &c);
	good_frame(&f, 0);
	assert_int_equal(safety_watch(&w, &f, 1, "", log_event, &l, err, sizeof err), 0);
	assert_int_equal(l.n, 0);
	/* a device is lost at t = 1: bad data, one fault event, one driver note */
	f.t = 1;
	f.v[CH_DP] = NAN;
	f.v[CH_STATUS] = STATUS_COMMS_FAULT;
	assert_int_equal(safety_watch(&w, &f, 1, "daq: reading dp failed", log_event, &l, err, sizeof err),
			 SAFETY_BAD_DATA);
	assert_int_equal(l.n, 2);
	assert_string_equal(l.kind[0], "driver");
	assert_string_equal(l.kind[1], "fault");
	assert_string_equal(l.msg[1], "bad data: comms lost, no dp reading");
	/* the same note tick after tick is one event */
	for (int t = 2; t <= 11; t++) {
		f.t = t;
		assert_int_equal(safety_watch(&w, &f, 1, "daq: reading dp failed", log_event, &l, err,
					      sizeof err), SAFETY_BAD_DATA);
	}
	assert_int_equal(l.n, 2);
	/* back at t = 11: recovery after 10 s, not beyond the watchdog */
	good_frame(&f, 11);
	assert_int_equal(safety_watch(&w, &f, 1, "daq: reconnected after 0.01 s down", log_event, &l,
				      err, sizeof err), 0);
	assert_int_equal(l.n, 4);
	assert_string_equal(l.kind[3], "recovery");
	assert_string_equal(l.msg[3], "recovered after 10 s: comms lost");
	/* lost again, for longer than the watchdog: FR_ESAFETY naming it */
	for (int t = 20; t <= 30; t++) {
		f.t = t;
		f.v[CH_STATUS] = STATUS_COMMS_FAULT;
		assert_int_equal(safety_watch(&w, &f, 0, "", log_event, &l, err, sizeof err), SAFETY_BAD_DATA);
	}
	f.t = 30.5;
	assert_int_equal(safety_watch(&w, &f, 0, "", log_event, &l, err, sizeof err), FR_ESAFETY);
	assert_string_equal(err, "watchdog: comms lost for 10.5 s, longer than the watchdog 10 s");
}

static void
test_watch_spike_and_step(void **state)
{
	struct rigconf c;
	struct safety_watch w;
	struct evlog l = { 0 };
	struct frame f;
	char err[FR_ERRLEN] = "";
	int t = 0;

	(void)state;
	conf(&c);
	c.watchdog = 100;
	safety_watch_init(&w, &c);
	good_frame(&f, t++);
	assert_int_equal(safety_watch(&w, &f, 1, "", log_event, &l, err, sizeof err), 0);
	/* 2000 -> 2500 Pa is more than 20 % + 200 Pa: a spike while measuring */
	f.t = t++;
	f.v[CH_DP] = 2700;
	assert_int_equal(safety_watch(&w, &f, 1, "", log_event, &l, err, sizeof err), SAFETY_BAD_DATA);
	assert_non_null(strstr(l.msg[0], "dp spike 2700 Pa (last good 2000 Pa)"));
	/* not while ramping: the same jump is a reading */
	safety_watch_init(&w, &c);
	good_frame(&f, t++);
	assert_int_equal(safety_watch(&w, &f, 0, "", log_event, &l, err, sizeof err), 0);
	f.v[CH_DP] = 2700;
	assert_int_equal(safety_watch(&w, &f, 0, "", log_event, &l, err, sizeof err), 0);
	/* a jump that lasts 5 ticks is a step, and the new level is good */
	safety_watch_init(&w, &c);
	good_frame(&f, t++);
	assert_int_equal(safety_watch(&w, &f, 1, "", log_event, &l, err, sizeof err), 0);
	for (int i = 0; i < 4; i++) {
		f.v[CH_DP] = 4000;
		assert_int_equal(safety_watch(&w, &f, 1, "", log_event, &l, err, sizeof err), SAFETY_BAD_DATA);
	}
	assert_int_equal(safety_watch(&w, &f, 1, "", log_event, &l, err, sizeof err), 0);
	f.v[CH_DP] = 4010;
	assert_int_equal(safety_watch(&w, &f, 1, "", log_event, &l, err, sizeof err), 0);
}

static void
test_watch_status_bits(void **state)
{
	struct rigconf c;
	struct safety_watch w;
	struct evlog l = { 0 };
	struct frame f;
	char err[FR_ERRLEN] = "";

	(void)state;
	conf(&c);
	safety_watch_init(&w, &c);
	assert_true(w.watchdog == 10.0);      /* 0 in the config: the default */
	good_frame(&f, 0);
	f.v[CH_STATUS] = STATUS_PUMP_STALL | STATUS_JACK_FAULT;
	assert_int_equal(safety_watch(&w, &f, 0, "", log_event, &l, err, sizeof err), SAFETY_BAD_DATA);
	assert_string_equal(l.msg[0], "bad data: jack fault, pump stall");
	/* READY alone is not a fault */
	good_frame(&f, 1);
	assert_int_equal(safety_watch(&w, &f, 0, "", log_event, &l, err, sizeof err), 0);
	assert_string_equal(l.msg[1], "recovered after 1 s: jack fault, pump stall");
}

static void
test_safe_state_comms_lost(void **state)
{
	struct rigconf c;
	struct frame last;
	struct drv *d;
	char err[FR_ERRLEN];

	(void)state;
	conf(&c);
	fake_reset();
	d = fake_new();
	memset(&last, 0, sizeof last);
	last.v[CH_STRESS] = 9e6;
	last.v[CH_STATUS] = STATUS_COMMS_FAULT;
	/* written to the driver, but not claimed as delivered */
	assert_int_equal(safety_safe_state(&c, d, &last, 1e4, err, sizeof err), FR_EDRIVER);
	assert_true(fake_state.sp[CH_STRESS_SP] == 9e6);
	assert_non_null(strstr(err, "safe state incomplete: comms lost, the set points go out when the instruments reconnect"));

	/* A status past 32 bits (an imported CSV's cell of 3e107, found by
	 * fuzz_csv) is no status word, as in the watch and the reduction: its
	 * cast was undefined, and on x86 kept the low bits (here COMMS). */
	last.v[CH_STATUS] = 4294967296.0 + STATUS_COMMS_FAULT;
	assert_int_equal(safety_safe_state(&c, d, &last, 1e4, err, sizeof err), 0);
	last.v[CH_STATUS] = 3.27e107;
	assert_int_equal(safety_safe_state(&c, d, &last, 1e4, err, sizeof err), 0);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_recipe_limits),
		cmocka_unit_test(test_frame_limits),
		cmocka_unit_test(test_setpoints),
		cmocka_unit_test(test_safe_state),
		cmocka_unit_test(test_recipe_rig_limits),
		cmocka_unit_test(test_safe_state_noise_below_zero),
		cmocka_unit_test(test_watch_comms_lost_and_back),
		cmocka_unit_test(test_watch_spike_and_step),
		cmocka_unit_test(test_watch_status_bits),
		cmocka_unit_test(test_safe_state_comms_lost),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
