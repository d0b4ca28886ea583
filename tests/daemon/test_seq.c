/* test_seq.c -- the sequencer against a scripted driver and a real store. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "clock.h"
#include "err.h"
#include "fake_drv.h"
#include "recipe.h"
#include "reduce.h"
#include "rigconf.h"
/* cmocka's old run_test() macro would swallow run.h's function. */
#undef run_test
#include "run.h"
#include "seq.h"
#include "store.h"
#include "tc.h"
#include "tc_rigconf.h"

struct fx {
	char dir[64];
	char db[128];
	struct store *st;
	struct recipe r;
	struct rigconf c;
	struct drv *d;
	int64_t test_id;
};

static void
make_recipe(struct recipe *r)
{
	memset(r, 0, sizeof *r);
	snprintf(r->path, sizeof r->path, "test.ini");
	snprintf(r->name, sizeof r->name, "seq unit test");
	r->length = 0.10;
	r->width = 0.05;
	r->visc_auto = 0;
	r->viscosity = 1e-3;
	r->temperature = 299.15;
	r->back_pressure = 101325;
	r->ramp = 0.7e6 / 60;
	r->stirrer = 5;
	r->route_container = 1;
	r->fines_every_stage = 1;
	r->n_stages = 3;
	for (int i = 0; i < 3; i++) {
		r->stage[i].stress = 3e6 + 6e6 * i;
		r->stage[i].hold = 1200;
		r->stage[i].flow = 200e-6 / 60;
		r->stage[i].fines = i == 1 ? 0.02 : 0;
	}
	r->stab_window = 300;
	r->stab_threshold = 0.01;
	r->stab_timeout = 1800;
	r->measure_window = 300;
	r->tick = 1;
}

static void
make_conf(struct rigconf *c)
{
	tc_rigconf_limits(c, "rig.conf");
	c->u_dp = 70;
	c->u_flow = 0.01e-6 / 60;
	c->u_temp = 0.1;
	c->u_lvdt = 1e-6;
	c->u_length = 1e-4;
	c->u_width = 1e-4;
}

static int
setup(void **state)
{
	struct fx *f = calloc(1, sizeof *f);
	char err[FR_ERRLEN];
	struct store_test t = { 0 };

	assert_int_equal(tc_tmpdir(f->dir, sizeof f->dir, "seq"), 0);
	snprintf(f->db, sizeof f->db, "%s/t.db", f->dir);
	assert_int_equal(store_open(&f->st, f->db, err, sizeof err), 0);
	make_recipe(&f->r);
	make_conf(&f->c);
	fake_reset();
	f->d = fake_new();
	t.name = "seq";
	t.recipe_text = "[test]";
	t.config_text = "[rig]";
	assert_int_equal(store_test_begin(f->st, &t), 0);
	f->test_id = t.id;
	free(t.uuid);
	*state = f;
	return 0;
}

static int
teardown(void **state)
{
	struct fx *f = *state;

	store_close(f->st);
	assert_int_equal(tc_rmtree(f->dir), 0);
	free(f);
	return 0;
}

/* Run the loop as fracrig run does; returns the last seq_tick code. */
static int
drive(struct seq *q, struct drv *d, double tick, double until)
{
	struct fr_clock clk;
	int rc = 0;

	clock_start(&clk, CLOCK_VIRTUAL, 1);
	while (seq_state(q) != SEQ_DONE && seq_state(q) != SEQ_ABORTED && clock_now(&clk) < until) {
		if ((rc = seq_tick(q, clock_now(&clk))) < 0)
			break;
		assert_int_equal(clock_tick(&clk, d, tick), 0);
	}
	return rc;
}

static void
test_full_run(void **state)
{
	struct fx *f = *state;
	struct seq *q;
	struct store_result *res;
	struct store_stage *stg;
	size_t n, ns;
	char err[FR_ERRLEN];

	assert_int_equal(seq_new(&q, &f->r, &f->c, f->d, f->st, f->test_id, err, sizeof err), 0);
	assert_int_equal(drive(q, f->d, 1, 1e6), 0);
	assert_int_equal(seq_state(q), SEQ_DONE);
	assert_int_equal(store_flush(f->st), 0);
	assert_int_equal(store_results_get(f->st, f->test_id, &res, &n), 0);
	assert_int_equal(store_stages_get(f->st, f->test_id, &stg, &ns), 0);
	assert_int_equal(n, 3);
	assert_int_equal(ns, 3);
	for (size_t i = 0; i < n; i++) {
		/* the fake's dp is exact, so kw is mu Q L / (W dp) to round-off */
		double q_ = 200e-6 / 60, dp = 5e3 * (1 + f->r.stage[i].stress / 100e6);
		double kw = 1e-3 * q_ * 0.10 / (0.05 * dp);
		assert_true(fabs(res[i].conductivity - kw) / kw < 1e-9);
		assert_true(fabs(res[i].stress - f->r.stage[i].stress) < 1);
		/* window after stability, and the stage held at least `hold` */
		assert_true(res[i].window_start >= stg[i].t_stable - 1e-9);
		assert_true(res[i].window_end - stg[i].t_at_stress >= f->r.stage[i].hold - 1e-9);
		assert_true(fabs(res[i].window_end - res[i].window_start - 300) < 1e-9);
		assert_int_equal(res[i].n, 301);
		assert_string_equal(stg[i].status, "measured");
		assert_int_equal(res[i].flags & RESULT_UNSTABLE, 0);
	}
	/* the fines stage charged the container and opened the route */
	assert_int_equal(fake_state.writes[CH_FINES_SP], 1);
	assert_true(fake_state.writes[CH_ROUTE_SP] >= 3);
	/* unloaded at the end: pump stopped, stress to zero */
	assert_true(fake_state.sp[CH_FLOW_SP] == 0 && fake_state.sp[CH_STRESS_SP] == 0);
	assert_true(seq_ticks(q) > 3 * 1200);
	free(res);
	free(stg);
	seq_free(q);
}

static void
test_safety_violation_goes_safe(void **state)
{
	struct fx *f = *state;
	struct seq *q;
	char err[FR_ERRLEN];
	struct store_event *ev;
	size_t n;
	int safety = 0;

	fake_state.dp_spike_at = 2000;
	assert_int_equal(seq_new(&q, &f->r, &f->c, f->d, f->st, f->test_id, err, sizeof err), 0);
	assert_int_equal(drive(q, f->d, 1, 1e6), FR_ESAFETY);
	assert_int_equal(seq_state(q), SEQ_ABORTED);
	assert_non_null(strstr(seq_reason(q), "max_dp"));
	/* the stage it stopped in comes first */
	assert_non_null(strstr(seq_reason(q), "stage 2/3 (stabilize at 9 MPa): measured dp "));
	/* safe state: pump stopped, route closed, stress held where it was */
	assert_true(fake_state.sp[CH_FLOW_SP] == 0);
	assert_true(fake_state.sp[CH_ROUTE_SP] == 0);
	assert_true(fabs(fake_state.sp[CH_STRESS_SP] - fake_state.stress) < 1);
	assert_int_equal(store_events_get(f->st, f->test_id, &ev, &n), 0);
	for (size_t i = 0; i < n; i++)
		safety += strcmp(ev[i].kind, "safety") == 0;
	assert_true(safety >= 1);
	free(ev);
	seq_free(q);
}

static void
test_driver_error_aborts(void **state)
{
	struct fx *f = *state;
	struct seq *q;
	char err[FR_ERRLEN];

	fake_state.fail_read_at = 500;
	assert_int_equal(seq_new(&q, &f->r, &f->c, f->d, f->st, f->test_id, err, sizeof err), 0);
	assert_int_equal(drive(q, f->d, 1, 1e6), FR_EDRIVER);
	assert_int_equal(seq_state(q), SEQ_ABORTED);
	assert_non_null(strstr(seq_reason(q), "jack"));
	seq_free(q);
}

static void
test_abort_from_outside(void **state)
{
	struct fx *f = *state;
	struct seq *q;
	char err[FR_ERRLEN];

	assert_int_equal(seq_new(&q, &f->r, &f->c, f->d, f->st, f->test_id, err, sizeof err), 0);
	assert_int_equal(drive(q, f->d, 1, 100), 0);
	seq_abort(q, 100, "operator pressed stop");
	assert_int_equal(seq_state(q), SEQ_ABORTED);
	assert_string_equal(seq_reason(q), "operator pressed stop");
	assert_true(fake_state.sp[CH_FLOW_SP] == 0);
	assert_int_equal(seq_tick(q, 101), FR_EABORT);
	seq_free(q);
}

static void
test_unstable_stage_is_flagged(void **state)
{
	struct fx *f = *state;
	struct seq *q;
	struct store_result *res;
	size_t n;
	char err[FR_ERRLEN];

	f->r.n_stages = 1;
	fake_state.dp_drift = 0.5;   /* Pa/s: 3 % per 5 min at 5 kPa */
	assert_int_equal(seq_new(&q, &f->r, &f->c, f->d, f->st, f->test_id, err, sizeof err), 0);
	assert_int_equal(drive(q, f->d, 1, 1e6), 0);
	assert_int_equal(seq_state(q), SEQ_DONE);
	assert_int_equal(store_results_get(f->st, f->test_id, &res, &n), 0);
	assert_int_equal(n, 1);
	assert_true(res[0].flags & RESULT_UNSTABLE);
	assert_true(res[0].drift > 0.01);
	free(res);
	seq_free(q);
}

static void
test_setpoint_outside_limits_refused(void **state)
{
	struct fx *f = *state;
	struct seq *q;
	char err[FR_ERRLEN];

	f->c.max_stress = 10e6;   /* stage 2 asks 9 MPa, stage 3 15 MPa */
	assert_int_equal(seq_new(&q, &f->r, &f->c, f->d, f->st, f->test_id, err, sizeof err), 0);
	assert_true(drive(q, f->d, 1, 1e6) < 0);
	assert_int_equal(seq_state(q), SEQ_ABORTED);
	assert_non_null(strstr(seq_reason(q), "max_stress"));
	assert_true(fake_state.sp[CH_STRESS_SP] < 10e6);
	seq_free(q);
}

/* An abort while the oven is still heating (prepare), with the load cell
 * reading -6 kPa at zero load and a driver that refuses a negative set
 * point as the instruments do: the safe state holds, it is not
 * "incomplete" because of the noise. */
static void
test_abort_in_prepare_safe(void **state)
{
	struct fx *f = *state;
	struct seq *q;
	struct store_event *ev;
	size_t n;
	char err[FR_ERRLEN];
	int safe = 0, incomplete = 0;

	fake_state.strict = 1;
	fake_state.stress_offset = -0.006e6;
	fake_state.temp_offset = -20;         /* the oven has 20 K to go */
	fake_state.sp[CH_STRESS_SP] = 0;
	assert_int_equal(seq_new(&q, &f->r, &f->c, f->d, f->st, f->test_id, err, sizeof err), 0);
	assert_int_equal(drive(q, f->d, 1, 100), 0);
	assert_int_equal(seq_state(q), SEQ_PREPARE);
	assert_true(seq_last_frame(q)->v[CH_STRESS] < 0);
	seq_abort(q, 100, "interrupted by a signal");
	assert_int_equal(seq_state(q), SEQ_ABORTED);
	assert_true(fake_state.sp[CH_STRESS_SP] == 0);
	assert_true(fake_state.sp[CH_FLOW_SP] == 0);
	assert_int_equal(store_events_get(f->st, f->test_id, &ev, &n), 0);
	for (size_t i = 0; i < n; i++) {
		if (strcmp(ev[i].kind, "safety") != 0)
			continue;
		safe += strcmp(ev[i].msg, "rig in safe state") == 0;
		incomplete += strstr(ev[i].msg, "incomplete") != NULL;
	}
	assert_int_equal(safe, 1);
	assert_int_equal(incomplete, 0);
	free(ev);
	seq_free(q);
}

/* The frame buffer is sized from the windows, not the hold: a hold of
 * 1e30 h (whose frame count overflowed the size cast, and at 1e6 h
 * allocated until out of memory) makes a sequencer like any other, and a
 * stage holding 20 windows long is still reduced over exactly its window. */
static void
test_long_hold_small_buffer(void **state)
{
	struct fx *f = *state;
	struct seq *q;
	struct store_result *res;
	size_t n;
	char err[FR_ERRLEN];

	f->r.stage[0].hold = 1e30 * 3600;
	assert_int_equal(seq_new(&q, &f->r, &f->c, f->d, f->st, f->test_id, err, sizeof err), 0);
	seq_free(q);
	f->r.stage[0].hold = 1e6 * 3600;
	assert_int_equal(seq_new(&q, &f->r, &f->c, f->d, f->st, f->test_id, err, sizeof err), 0);
	seq_free(q);
	/* windows beyond the loader's bound are refused, not allocated */
	f->r.measure_window = 1e30;
	assert_int_equal(seq_new(&q, &f->r, &f->c, f->d, f->st, f->test_id, err, sizeof err), FR_ERANGE);
	assert_null(q);
	assert_non_null(strstr(err, "ticks per window"));
	f->r.measure_window = 300;

	f->r.n_stages = 1;
	f->r.stage[0].hold = 6000;           /* 20 measurement windows */
	assert_int_equal(seq_new(&q, &f->r, &f->c, f->d, f->st, f->test_id, err, sizeof err), 0);
	assert_int_equal(drive(q, f->d, 1, 1e6), 0);
	assert_int_equal(seq_state(q), SEQ_DONE);
	assert_int_equal(store_results_get(f->st, f->test_id, &res, &n), 0);
	assert_int_equal(n, 1);
	assert_int_equal(res[0].n, 301);
	assert_true(fabs(res[0].window_end - res[0].window_start - 300) < 1e-9);
	assert_true(res[0].time_at_stress >= 6000 - 1e-9);
	{
		double dp = 5e3 * (1 + 3e6 / 100e6), kw = 1e-3 * (200e-6 / 60) * 0.10 / (0.05 * dp);
		assert_true(fabs(res[0].conductivity - kw) / kw < 1e-9);
	}
	free(res);
	seq_free(q);
}

/* A jack that cannot reach the stage's stress (it stalls at 5 MPa; the
 * second stage asks 9): the ramp ends, bounded, in an abort that says so,
 * instead of ticking for ever. */
static void
test_ramp_not_reached_aborts(void **state)
{
	struct fx *f = *state;
	struct seq *q;
	char err[FR_ERRLEN];
	/* twice 9 MPa at the ramp (a restart would load from zero) + timeout */
	double allowed = 2 * 9e6 / f->r.ramp + f->r.stab_timeout;

	fake_state.jack_max = 5e6;
	assert_int_equal(seq_new(&q, &f->r, &f->c, f->d, f->st, f->test_id, err, sizeof err), 0);
	assert_int_equal(drive(q, f->d, 1, 1e6), FR_ESTATE);
	assert_int_equal(seq_state(q), SEQ_ABORTED);
	assert_int_equal(seq_stage_index(q), 1);
	assert_non_null(strstr(seq_reason(q), "ramp: stress 9 MPa not reached"));
	assert_true(seq_stage(q)->t_end - seq_stage(q)->t_start >= allowed);
	assert_true(seq_stage(q)->t_end - seq_stage(q)->t_start <= allowed + 2);
	assert_string_equal(seq_stage(q)->status, "aborted");
	assert_true(fake_state.sp[CH_FLOW_SP] == 0);          /* safe state */
	seq_free(q);
}

/* Tick on an existing clock until test time `until` or the end. */

static void
drive_on(struct seq *q, struct fr_clock *clk, struct drv *d, double until)
{
	while (seq_state(q) != SEQ_DONE && seq_state(q) != SEQ_ABORTED && clock_now(clk) < until) {
		assert_int_equal(seq_tick(q, clock_now(clk)), 0);
		assert_int_equal(clock_tick(clk, d, 1), 0);
	}
}

static int
count_events(struct fx *f, const char *kind)
{
	struct store_event *ev;
	size_t n;
	int k = 0;

	assert_int_equal(store_events_get(f->st, f->test_id, &ev, &n), 0);
	for (size_t i = 0; i < n; i++)
		k += strcmp(ev[i].kind, kind) == 0;
	free(ev);
	return k;
}

/* A dp transducer whose zero is 10 kPa low reads a negative dp all along
 * (the fake's true dp is ~5 kPa): no stage can be reduced.  Each stage is
 * recorded 'failed' with the reason as an event, never a database error;
 * with the default policy (continue) every stage runs and the rig unloads. */
static void
test_failed_stage_continues(void **state)
{
	struct fx *f = *state;
	struct seq *q;
	struct store_stage *stg;
	struct store_result *res;
	struct store_event *ev;
	size_t ns, nr, ne;
	char err[FR_ERRLEN];
	int reduce = 0;

	fake_state.dp_offset = -10e3;
	assert_int_equal(f->r.stop_on_failed, 0);       /* the default */
	assert_int_equal(seq_new(&q, &f->r, &f->c, f->d, f->st, f->test_id, err, sizeof err), 0);
	assert_int_equal(drive(q, f->d, 1, 1e6), 0);
	assert_int_equal(seq_state(q), SEQ_DONE);
	assert_int_equal(seq_failed(q), 0);
	assert_string_equal(seq_reason(q), "");
	assert_int_equal(store_flush(f->st), 0);
	assert_int_equal(store_stages_get(f->st, f->test_id, &stg, &ns), 0);
	assert_int_equal(ns, 3);
	for (size_t i = 0; i < ns; i++) {
		assert_string_equal(stg[i].status, "failed");
		assert_true(isfinite(stg[i].t_end));
	}
	assert_int_equal(store_results_get(f->st, f->test_id, &res, &nr), 0);
	assert_int_equal(nr, 0);
	assert_int_equal(store_events_get(f->st, f->test_id, &ev, &ne), 0);
	for (size_t i = 0; i < ne; i++)
		if (strcmp(ev[i].kind, "reduce") == 0) {
			assert_string_equal(ev[i].level, "warn");
			assert_non_null(strstr(ev[i].msg, "not reduced"));
			assert_non_null(strstr(ev[i].msg, "mean dp"));
			reduce++;
		}
	assert_int_equal(reduce, 3);
	/* unloaded as after any test */
	assert_true(fake_state.sp[CH_FLOW_SP] == 0 && fake_state.sp[CH_STRESS_SP] == 0);
	free(ev);
	free(res);
	free(stg);
	seq_free(q);
}

/* on_failed_stage = stop: the first failed stage unloads the cell and the
 * test ends failed, naming the stage; no later stage is started. */
static void
test_failed_stage_stops(void **state)
{
	struct fx *f = *state;
	struct seq *q;
	struct store_stage *stg;
	size_t ns;
	char err[FR_ERRLEN];

	fake_state.dp_offset = -10e3;
	f->r.stop_on_failed = 1;
	assert_int_equal(seq_new(&q, &f->r, &f->c, f->d, f->st, f->test_id, err, sizeof err), 0);
	assert_int_equal(drive(q, f->d, 1, 1e6), 0);
	assert_int_equal(seq_state(q), SEQ_DONE);
	assert_int_equal(seq_failed(q), 1);
	assert_non_null(strstr(seq_reason(q), "stage 1 not reduced"));
	assert_int_equal(store_flush(f->st), 0);
	assert_int_equal(store_stages_get(f->st, f->test_id, &stg, &ns), 0);
	assert_int_equal(ns, 1);
	assert_string_equal(stg[0].status, "failed");
	assert_true(fake_state.sp[CH_FLOW_SP] == 0 && fake_state.sp[CH_STRESS_SP] == 0);
	assert_true(fake_state.stress < 0.5e6);
	assert_int_equal(count_events(f, "reduce"), 1);
	/* the test record: 'failed' with the stage's reason, not completed */
	{
		struct run_ctx x = { 0 };
		struct store_test t = { 0 };

		x.c = &f->c;
		x.st = f->st;
		x.q = q;
		x.test_id = f->test_id;
		assert_int_equal(run_ctx_finish(&x, NULL, NULL, NULL, err, sizeof err), RUN_INCOMPLETE);
		assert_non_null(strstr(err, "failed: stage 1 not reduced"));
		assert_int_equal(store_test_get(f->st, f->test_id, &t), 0);
		assert_string_equal(t.status, "failed");
		assert_non_null(strstr(t.reason, "stage 1 not reduced"));
		store_test_clear(&t);
	}
	free(stg);
	seq_free(q);
}

/* run_ctx_step, the one tick of every loop: the hook sees each tick at its
 * own test time, the step says 1 while the test goes on and 0 at its end,
 * and the results are the fake's exact ones, as with drive() above. */
struct hook {
	int64_t calls;
	int     bad;          /* a call whose time was not its tick's */
};

static void
count_tick(void *user, struct run_ctx *x)
{
	struct hook *h = user;

	h->bad += clock_now(&x->clk) != (double)h->calls;
	h->calls++;
}

static void
test_step_is_the_loop(void **state)
{
	struct fx *f = *state;
	struct run_ctx x = { 0 };
	struct hook h = { 0 };
	struct store_result *res;
	size_t n;
	int64_t steps = 0;
	char err[FR_ERRLEN];

	x.c = &f->c;
	x.st = f->st;
	x.r = f->r;
	x.d = f->d;
	x.test_id = f->test_id;
	x.on_tick = count_tick;
	x.tick_user = &h;
	assert_int_equal(seq_new(&x.q, &x.r, x.c, x.d, x.st, x.test_id, err, sizeof err), 0);
	clock_start(&x.clk, CLOCK_VIRTUAL, 1);
	while (run_ctx_step(&x, 1) == 1)
		steps++;
	assert_int_equal(seq_state(x.q), SEQ_DONE);
	assert_int_equal(run_ctx_ended(&x), 1);
	assert_int_equal(run_ctx_step(&x, 1), 0);      /* ended: nothing more */
	/* every tick but the last was ended on the clock; each one hooked */
	assert_int_equal(h.calls, seq_ticks(x.q));
	assert_int_equal(steps + 1, seq_ticks(x.q));
	assert_int_equal(h.bad, 0);
	assert_true(clock_now(&x.clk) == (double)steps);
	assert_int_equal(store_flush(f->st), 0);
	assert_int_equal(store_results_get(f->st, f->test_id, &res, &n), 0);
	assert_int_equal(n, 3);
	for (size_t i = 0; i < n; i++) {
		double q_ = 200e-6 / 60, dp = 5e3 * (1 + f->r.stage[i].stress / 100e6);
		double kw = 1e-3 * q_ * 0.10 / (0.05 * dp);
		assert_true(fabs(res[i].conductivity - kw) / kw < 1e-9);
	}
	free(res);
	seq_free(x.q);
	/* the commit interval each clock gets */
	assert_true(run_commit_interval(CLOCK_VIRTUAL) == 60.0);
	assert_true(run_commit_interval(CLOCK_WALL) == 1.0);
	assert_true(run_commit_interval(CLOCK_SCALED) == 1.0);
}

/* A driver that fails to end a tick (a simulator that cannot advance):
 * the step aborts the test safely with the driver's message. */
static int
stuck_advance(struct drv *d, double dt)
{
	if (fake_state.t >= 100) {
		snprintf(d->err, sizeof d->err, "fake: the jack is stuck");
		return FR_EDRIVER;
	}
	return fake_advance(d, dt);
}

static void
test_step_driver_error_aborts(void **state)
{
	struct fx *f = *state;
	struct drv_ops ops = fake_ops;
	struct run_ctx x = { 0 };
	char err[FR_ERRLEN];

	ops.advance = stuck_advance;
	f->d->ops = &ops;
	x.c = &f->c;
	x.st = f->st;
	x.r = f->r;
	x.d = f->d;
	x.test_id = f->test_id;
	assert_int_equal(seq_new(&x.q, &x.r, x.c, x.d, x.st, x.test_id, err, sizeof err), 0);
	clock_start(&x.clk, CLOCK_VIRTUAL, 1);
	assert_int_equal(run_ctx_loop(&x, NULL), FR_EABORT);
	assert_int_equal(seq_state(x.q), SEQ_ABORTED);
	/* the reason says where the test stopped: the first ramp, at t = 100 s */
	assert_string_equal(seq_reason(x.q), "stage 1/3 (ramp at 3 MPa): driver: fake: the jack is stuck");
	/* the tick that could not end is not counted as time */
	assert_true(clock_now(&x.clk) == 100);
	/* the abort put the rig in its safe state: pump stopped */
	assert_true(fake_state.sp[CH_FLOW_SP] == 0);
	seq_free(x.q);
	f->d->ops = &fake_ops;
}

static void
test_pause_and_resume(void **state)
{
	struct fx *f = *state;
	struct seq *q;
	struct fr_clock clk;
	struct store_result *res;
	size_t n;
	char err[FR_ERRLEN];
	double flow0 = 200e-6 / 60, stress_sp, t_resume;

	f->r.n_stages = 1;
	assert_int_equal(seq_new(&q, &f->r, &f->c, f->d, f->st, f->test_id, err, sizeof err), 0);
	clock_start(&clk, CLOCK_VIRTUAL, 1);
	/* not in prepare */
	assert_int_equal(seq_pause(q, 0, 60, err, sizeof err), FR_ESTATE);
	assert_non_null(strstr(err, "cannot pause in state prepare"));
	assert_int_equal(seq_resume(q, 0, err, sizeof err), FR_ESTATE);
	assert_non_null(strstr(err, "expected paused"));
	while (seq_state(q) != SEQ_MEASURE)
		drive_on(q, &clk, f->d, clock_now(&clk) + 1);
	drive_on(q, &clk, f->d, clock_now(&clk) + 100);
	stress_sp = fake_state.sp[CH_STRESS_SP];
	assert_int_equal(seq_pause(q, clock_now(&clk), 60, err, sizeof err), 0);
	assert_int_equal(seq_state(q), SEQ_PAUSED);
	/* half-way down the ramp the pump runs at half its rate */
	drive_on(q, &clk, f->d, clock_now(&clk) + 30);
	assert_true(fabs(fake_state.sp[CH_FLOW_SP] - flow0 / 2) < flow0 * 0.02);
	drive_on(q, &clk, f->d, clock_now(&clk) + 100);
	assert_true(fake_state.sp[CH_FLOW_SP] == 0);
	assert_true(fake_state.sp[CH_STRESS_SP] == stress_sp);   /* stress held */
	t_resume = clock_now(&clk);
	assert_int_equal(seq_resume(q, t_resume, err, sizeof err), 0);
	assert_true(fake_state.sp[CH_FLOW_SP] == flow0);
	drive_on(q, &clk, f->d, 1e6);
	assert_int_equal(seq_state(q), SEQ_DONE);
	assert_int_equal(count_events(f, "pause"), 2);   /* paused; pump stopped */
	assert_int_equal(count_events(f, "resume"), 1);
	assert_int_equal(store_results_get(f->st, f->test_id, &res, &n), 0);
	assert_int_equal(n, 1);
	/* a fresh stability wait: the window is all after the resume, so the
	 * stopped pump never entered it and kw is still the fake's exact one */
	assert_true(res[0].window_start >= t_resume + f->r.stab_window - 1e-9);
	{
		double dp = 5e3 * (1 + 3e6 / 100e6), kw = 1e-3 * flow0 * 0.10 / (0.05 * dp);
		assert_true(fabs(res[0].conductivity - kw) / kw < 1e-9);
	}
	free(res);
	seq_free(q);
}

static void
test_restart_at_stage(void **state)
{
	struct fx *f = *state;
	struct seq *q;
	struct fr_clock clk;
	struct store_result *res;
	struct frame *fr;
	size_t n, nf;
	char err[FR_ERRLEN];

	/* the first life: stage 1 measured, then the daemon "dies" in stage 2 */
	assert_int_equal(seq_new(&q, &f->r, &f->c, f->d, f->st, f->test_id, err, sizeof err), 0);
	clock_start(&clk, CLOCK_VIRTUAL, 1);
	while (seq_stage_index(q) < 1)
		drive_on(q, &clk, f->d, clock_now(&clk) + 1);
	drive_on(q, &clk, f->d, clock_now(&clk) + 50);
	assert_int_equal(store_flush(f->st), 0);
	{
		int64_t next = seq_ticks(q);
		double t = clock_now(&clk);
		seq_free(q);
		/* the second life: a fresh rig, the same test */
		fake_reset();
		assert_int_equal(seq_new(&q, &f->r, &f->c, f->d, f->st, f->test_id, err, sizeof err), 0);
		assert_int_equal(seq_restart_at(q, 9, next, err, sizeof err), FR_ESTATE);
		assert_int_equal(seq_restart_at(q, 1, next, err, sizeof err), 0);
		clock_start_at(&clk, CLOCK_VIRTUAL, 1, t);
		drive_on(q, &clk, f->d, 1e6);
		assert_int_equal(seq_state(q), SEQ_DONE);
		assert_int_equal(seq_restart_at(q, 1, next, err, sizeof err), FR_ESTATE);
	}
	assert_int_equal(store_flush(f->st), 0);
	assert_int_equal(store_results_get(f->st, f->test_id, &res, &n), 0);
	assert_int_equal(n, 3);
	for (size_t i = 0; i < n; i++)
		assert_int_equal(res[i].stage_idx, (int)i);
	/* stage 2 has fines: the restarted stage charged the container again */
	assert_int_equal(fake_state.writes[CH_FINES_SP], 1);
	assert_int_equal(count_events(f, "restart"), 1);
	/* the frames are one continuous series of ticks and times */
	assert_int_equal(store_frames_get(f->st, f->test_id, -1, 1e9, &fr, &nf), 0);
	assert_int_equal((int64_t)nf, seq_ticks(q));
	for (size_t i = 1; i < nf; i++)
		assert_true(fabs(fr[i].t - fr[i - 1].t - 1) < 1e-9);
	free(fr);
	free(res);
	seq_free(q);
}

/* The lab's order (closure, then brine, then fines at the stage's stress):
 * tick by tick, the pump stays stopped through the heating and the first
 * ramp, and starts at the first stress; the fines stage (stage 2) keeps
 * its route shut and its container uncharged through its ramp, and both
 * come in the tick the jack reaches 9 MPa.  Before the fix the pump ran
 * from t = 0 and the fines came with the stress set point, 257 s before
 * the jack had its stress. */
static void
test_fines_and_pump_wait_for_stress(void **state)
{
	struct fx *f = *state;
	struct seq *q;
	struct fr_clock clk;
	char err[FR_ERRLEN];
	double flow = 200e-6 / 60, t_route = NAN, t_stab2 = NAN, t_pump = NAN, t_stab1 = NAN;
	int ramp_ticks = 0;

	assert_int_equal(seq_new(&q, &f->r, &f->c, f->d, f->st, f->test_id, err, sizeof err), 0);
	clock_start(&clk, CLOCK_VIRTUAL, 1);
	while (seq_stage_index(q) < 2 && seq_state(q) != SEQ_ABORTED) {
		double t = clock_now(&clk);
		enum seq_state was = seq_state(q);
		size_t k = seq_stage_index(q);

		assert_int_equal(seq_tick(q, t), 0);
		if (isnan(t_pump) && fake_state.sp[CH_FLOW_SP] > 0)
			t_pump = t;
		if (k == 0 && was == SEQ_RAMP && seq_state(q) == SEQ_STABILIZE)
			t_stab1 = t;
		if (seq_stage_index(q) == 1 && seq_state(q) == SEQ_RAMP) {
			/* the ramp to the fines stage: clean brine, no charge */
			ramp_ticks++;
			assert_true(fake_state.sp[CH_ROUTE_SP] == 0);
			assert_int_equal(fake_state.writes[CH_FINES_SP], 0);
			assert_true(fake_state.sp[CH_FLOW_SP] == flow);
		}
		if (k == 1 && isnan(t_route) && fake_state.sp[CH_ROUTE_SP] == 1)
			t_route = t;
		if (k == 1 && was == SEQ_RAMP && seq_state(q) == SEQ_STABILIZE) {
			t_stab2 = t;
			/* the jack is at the stage's stress in this very tick */
			assert_true(fabs(seq_last_frame(q)->v[CH_STRESS] - 9e6) < 0.01 * 9e6);
			assert_int_equal(fake_state.writes[CH_FINES_SP], 1);
			assert_true(fake_state.sp[CH_FINES_SP] == 0.02);
			assert_true(fake_state.sp[CH_STIR_SP] == f->r.stirrer);
		}
		assert_int_equal(clock_tick(&clk, f->d, 1), 0);
	}
	/* the pump started when stage 1 reached its stress, not before */
	assert_false(isnan(t_stab1));
	assert_true(t_pump == t_stab1);
	assert_true(t_stab1 >= (3e6 - 50e3) / f->r.ramp - 1);
	/* the route opened at stress, after a ramp of 6 MPa at 0.7 MPa/min */
	assert_true(ramp_ticks >= (int)floor((6e6 - 0.01 * 9e6) / f->r.ramp) - 1);
	assert_true(t_route == t_stab2);
	assert_true(fabs(seq_stage(q)->t_start - t_stab1) > 0);
	assert_int_equal(count_events(f, "stage") >= 4, 1);   /* two starts, two at-stress */
	seq_free(q);
}

/* A pause in the fines stage's ramp resumes on clean brine (the route
 * stays shut until stress), and a pause at stress re-opens the route with
 * no second charge.  A pause in the first ramp resumes with the pump
 * still stopped (it starts at the first stress). */
static void
test_pause_keeps_fines_for_stress(void **state)
{
	struct fx *f = *state;
	struct seq *q;
	struct fr_clock clk;
	char err[FR_ERRLEN];
	double flow = 200e-6 / 60;

	assert_int_equal(seq_new(&q, &f->r, &f->c, f->d, f->st, f->test_id, err, sizeof err), 0);
	clock_start(&clk, CLOCK_VIRTUAL, 1);
	while (seq_state(q) != SEQ_RAMP)
		drive_on(q, &clk, f->d, clock_now(&clk) + 1);
	drive_on(q, &clk, f->d, clock_now(&clk) + 60);
	assert_int_equal(seq_pause(q, clock_now(&clk), 0, err, sizeof err), 0);
	drive_on(q, &clk, f->d, clock_now(&clk) + 5);
	assert_int_equal(seq_resume(q, clock_now(&clk), err, sizeof err), 0);
	assert_true(fake_state.sp[CH_FLOW_SP] == 0);     /* no closure yet: no pump */
	drive_on(q, &clk, f->d, clock_now(&clk) + 2);
	assert_int_equal(seq_state(q), SEQ_RAMP);
	assert_true(fake_state.sp[CH_FLOW_SP] == 0);
	/* on to the fines stage's ramp, then pause there */
	while (seq_stage_index(q) < 1)
		drive_on(q, &clk, f->d, clock_now(&clk) + 1);
	drive_on(q, &clk, f->d, clock_now(&clk) + 60);
	assert_int_equal(seq_state(q), SEQ_RAMP);
	assert_int_equal(seq_pause(q, clock_now(&clk), 10, err, sizeof err), 0);
	drive_on(q, &clk, f->d, clock_now(&clk) + 20);
	assert_int_equal(seq_resume(q, clock_now(&clk), err, sizeof err), 0);
	assert_true(fake_state.sp[CH_FLOW_SP] == flow);
	assert_true(fake_state.sp[CH_ROUTE_SP] == 0);
	assert_int_equal(fake_state.writes[CH_FINES_SP], 0);
	while (seq_state(q) != SEQ_STABILIZE) {
		assert_true(fake_state.sp[CH_ROUTE_SP] == 0);
		drive_on(q, &clk, f->d, clock_now(&clk) + 1);
	}
	assert_true(fake_state.sp[CH_ROUTE_SP] == 1);
	assert_int_equal(fake_state.writes[CH_FINES_SP], 1);
	/* a pause at stress closes the route; the resume re-opens it, uncharged */
	drive_on(q, &clk, f->d, clock_now(&clk) + 30);
	assert_int_equal(seq_pause(q, clock_now(&clk), 0, err, sizeof err), 0);
	drive_on(q, &clk, f->d, clock_now(&clk) + 5);
	assert_true(fake_state.sp[CH_ROUTE_SP] == 0);
	assert_int_equal(seq_resume(q, clock_now(&clk), err, sizeof err), 0);
	assert_true(fake_state.sp[CH_ROUTE_SP] == 1);
	assert_int_equal(fake_state.writes[CH_FINES_SP], 1);
	drive_on(q, &clk, f->d, 1e6);
	assert_int_equal(seq_state(q), SEQ_DONE);
	seq_free(q);
}

/* The rate step-down: max_dp 6 kPa with the step at 80 % (4.8 kPa); the
 * fake's dp is 5.15 kPa at 200 mL/min and 3 MPa, so stage 1 steps the pump
 * to 100 mL/min (dp 2.58 kPa) as soon as it is at stress, waits for a
 * fresh stability at that rate, and every stage measures at it (9 MPa:
 * 2.73 kPa, 15 MPa: 2.88 kPa, no second step).  The fake's dp is
 * proportional to the rate, so kw is the one at 200 mL/min to
 * round-off: Darcy's kw does not depend on the rate. */
static void
test_rate_step_down(void **state)
{
	struct fx *f = *state;
	struct seq *q;
	struct store_result *res;
	struct store_stage *stg;
	struct store_event *ev;
	size_t n, ns, ne;
	char err[FR_ERRLEN];
	double q0 = 200e-6 / 60, q1 = 100e-6 / 60, t_step = NAN;
	int steps = 0;

	f->c.max_dp = 6e3;
	f->r.rate_step_at = 0.8;
	f->r.rate_step_factor = 0.5;
	f->r.rate_min = 25e-6 / 60;
	assert_int_equal(seq_new(&q, &f->r, &f->c, f->d, f->st, f->test_id, err, sizeof err), 0);
	assert_int_equal(drive(q, f->d, 1, 1e6), 0);
	assert_int_equal(seq_state(q), SEQ_DONE);
	assert_int_equal(store_flush(f->st), 0);
	assert_int_equal(store_results_get(f->st, f->test_id, &res, &n), 0);
	assert_int_equal(store_stages_get(f->st, f->test_id, &stg, &ns), 0);
	assert_int_equal(store_events_get(f->st, f->test_id, &ev, &ne), 0);
	for (size_t i = 0; i < ne; i++)
		if (strcmp(ev[i].kind, "rate") == 0) {
			steps++;
			t_step = ev[i].t;
			assert_string_equal(ev[i].level, "warn");
			assert_non_null(strstr(ev[i].msg, "stage 1: dp 5.1"));
			assert_non_null(strstr(ev[i].msg, " kPa above 4.8 kPa (80 % of max_dp 6 kPa): pump "
					       "rate 200 mL/min -> 100 mL/min (floor 25 mL/min)"));
		}
	assert_int_equal(steps, 1);
	/* at stress, in the first frame after the pump's start (the fake's pump
	 * is instant, so that frame reads the stage's flow and its dp) */
	assert_true(t_step == stg[0].t_at_stress + 1);
	assert_int_equal(n, 3);
	for (size_t i = 0; i < n; i++) {
		double dp0 = 5e3 * (1 + f->r.stage[i].stress / 100e6);
		double kw = 1e-3 * q0 * 0.10 / (0.05 * dp0);
		assert_true(fabs(res[i].conductivity - kw) / kw < 1e-9);
		assert_true(fabs(res[i].dp - dp0 / 2) < 1e-6);
		/* measured at the lower rate, and stored with it */
		assert_true(fabs(res[i].flow - q1) < 1e-15);
		assert_true(fabs(stg[i].flow_target - q1) < 1e-15);
		assert_string_equal(stg[i].status, "measured");
		assert_int_equal(res[i].n, 301);
	}
	/* stage 1's window is all after the step and a fresh stability wait */
	assert_true(res[0].window_start >= t_step + f->r.stab_window - 1e-9);
	free(ev);
	free(res);
	free(stg);
	seq_free(q);
}

/* At the floor: max_dp 6 kPa, the step at 60 % (3.6 kPa), rate_min
 * 150 mL/min.  The step goes 200 -> 150 mL/min (not the factor's 100), dp
 * 3.86 kPa is still above 3.6 kPa, so the floor is reported once and the
 * stage measures at 150 mL/min; below max_dp nothing trips.  Off (the
 * default), the same test runs at 200 mL/min with no step. */
static void
test_rate_step_floor(void **state)
{
	struct fx *f = *state;
	struct seq *q;
	struct store_result *res;
	size_t n;
	char err[FR_ERRLEN];

	f->r.n_stages = 1;
	f->c.max_dp = 6e3;
	f->r.rate_step_at = 0.6;
	f->r.rate_step_factor = 0.5;
	f->r.rate_min = 150e-6 / 60;
	assert_int_equal(seq_new(&q, &f->r, &f->c, f->d, f->st, f->test_id, err, sizeof err), 0);
	assert_int_equal(drive(q, f->d, 1, 1e6), 0);
	assert_int_equal(seq_state(q), SEQ_DONE);
	assert_int_equal(count_events(f, "rate"), 2);      /* the step, the floor */
	assert_int_equal(store_results_get(f->st, f->test_id, &res, &n), 0);
	assert_int_equal(n, 1);
	assert_true(fabs(res[0].flow - 150e-6 / 60) < 1e-15);
	{
		double dp0 = 5e3 * (1 + 3e6 / 100e6), kw = 1e-3 * (200e-6 / 60) * 0.10 / (0.05 * dp0);
		assert_true(fabs(res[0].conductivity - kw) / kw < 1e-9);
	}
	free(res);
	seq_free(q);
	f->r.rate_step_at = 0;
	fake_reset();
	{
		struct store_test t = { .name = "seq off", .recipe_text = "[test]",
					.config_text = "[rig]" };
		assert_int_equal(store_test_begin(f->st, &t), 0);
		f->test_id = t.id;
		free(t.uuid);
	}
	assert_int_equal(seq_new(&q, &f->r, &f->c, f->d, f->st, f->test_id, err, sizeof err), 0);
	assert_int_equal(drive(q, f->d, 1, 1e6), 0);
	assert_int_equal(seq_state(q), SEQ_DONE);
	assert_int_equal(count_events(f, "rate"), 0);
	assert_true(fabs(seq_last_result(q)->flow - 200e-6 / 60) < 1e-15);
	seq_free(q);
}

/* The step-down while a started pump's flow is still rising (the first
 * fines arrive with it): max_dp 5 kPa, the step at 60 % (3 kPa), a pump
 * that comes up at 20 mL/min a second, dp 5 kPa x Q/200 mL/min x 1.03 at
 * 3 MPa.  The flow passes 116.5 mL/min (dp 3 kPa) 6 s after the start: the
 * rate steps to 100 mL/min there, the flow (120 mL/min, above the new set
 * point) falls to it without a second step, and the stage is measured at
 * 100 mL/min.  Waiting for the flow to settle at 200 mL/min (the old rule)
 * let dp reach 5.15 kPa, over max_dp, and the test aborted. */
static void
test_rate_step_during_pump_start(void **state)
{
	struct fx *f = *state;
	struct seq *q;
	struct store_result *res;
	struct store_stage *stg;
	struct store_event *ev;
	size_t n, ns, ne;
	char err[FR_ERRLEN];
	double t_step = NAN, q1 = 100e-6 / 60;
	int steps = 0;

	f->r.n_stages = 1;
	f->c.max_dp = 5e3;
	f->r.rate_step_at = 0.6;
	f->r.rate_step_factor = 0.5;
	f->r.rate_min = 25e-6 / 60;
	fake_state.pump_rate = 20e-6 / 60;
	assert_int_equal(seq_new(&q, &f->r, &f->c, f->d, f->st, f->test_id, err, sizeof err), 0);
	assert_int_equal(drive(q, f->d, 1, 1e6), 0);
	assert_int_equal(seq_state(q), SEQ_DONE);
	assert_int_equal(store_flush(f->st), 0);
	assert_int_equal(store_results_get(f->st, f->test_id, &res, &n), 0);
	assert_int_equal(store_stages_get(f->st, f->test_id, &stg, &ns), 0);
	assert_int_equal(store_events_get(f->st, f->test_id, &ev, &ne), 0);
	for (size_t i = 0; i < ne; i++)
		if (strcmp(ev[i].kind, "rate") == 0) {
			steps++;
			t_step = ev[i].t;
			assert_non_null(strstr(ev[i].msg, "stage 1: dp 3.09 kPa above 3 kPa (60 % of "
					       "max_dp 5 kPa): pump rate 200 mL/min -> 100 mL/min"));
		}
	assert_int_equal(steps, 1);
	assert_int_equal(ns, 1);
	assert_true(t_step == stg[0].t_at_stress + 6);
	assert_int_equal(n, 1);
	assert_string_equal(stg[0].status, "measured");
	assert_true(fabs(stg[0].flow_target - q1) < 1e-15);
	assert_true(fabs(res[0].flow - q1) < 1e-15);
	assert_true(fabs(res[0].dp - 5e3 * 1.03 / 2) < 1e-6);
	assert_true(res[0].window_start >= t_step + f->r.stab_window - 1e-9);
	free(ev);
	free(res);
	free(stg);
	seq_free(q);
}

/* A pack that plugs as its fines arrive: the resistance grows x1.7 a tick
 * once the route opens, up to 50 times the clean pack's, while the pump
 * comes up (and down) at 30 mL/min a second; max_dp 100 kPa, the step at
 * 80 %.  Looking STEP_LEAD ticks ahead at the present growth steps at
 * 55 kPa (the flow still coming up), then at 75 and 95 kPa although the
 * flow is still above each new set point, because dp keeps rising past
 * its value at the last step; the stage is measured at 25 mL/min, dp
 * 32.19 kPa.  Stepping on the level alone, or ahead but waiting for each
 * lowered flow, lets the plug outrun the pump over max_dp: the test
 * aborts (the rules of the commits before this one). */
static void
test_rate_step_ahead_of_a_plug(void **state)
{
	struct fx *f = *state;
	struct seq *q;
	struct store_result *res;
	struct store_stage *stg;
	struct store_event *ev;
	size_t n, ns, ne;
	char err[FR_ERRLEN];
	double q1 = 25e-6 / 60, dp0 = 5e3 * 1.03;
	int steps = 0, ahead = 0, above = 0;

	f->r.n_stages = 1;
	f->r.stage[0].fines = 0.02;
	f->c.max_dp = 100e3;
	f->r.rate_step_at = 0.8;
	f->r.rate_step_factor = 0.5;
	f->r.rate_min = 10e-6 / 60;
	fake_state.pump_rate = 30e-6 / 60;
	fake_state.plug_rate = 0.7;
	fake_state.plug_max = 50;
	assert_int_equal(seq_new(&q, &f->r, &f->c, f->d, f->st, f->test_id, err, sizeof err), 0);
	assert_int_equal(drive(q, f->d, 1, 1e6), 0);
	assert_int_equal(seq_state(q), SEQ_DONE);
	assert_int_equal(store_flush(f->st), 0);
	assert_int_equal(store_results_get(f->st, f->test_id, &res, &n), 0);
	assert_int_equal(store_stages_get(f->st, f->test_id, &stg, &ns), 0);
	assert_int_equal(store_events_get(f->st, f->test_id, &ev, &ne), 0);
	for (size_t i = 0; i < ne; i++)
		if (strcmp(ev[i].kind, "rate") == 0) {
			steps++;
			/* the growth it names is the smaller of dp/Q over the
			 * frame's flow (x1.7 here) and over the tick's mean */
			ahead += strstr(ev[i].msg, " a tick) heading 2 ticks ahead above 80 kPa "
					"(80 % of max_dp 100 kPa)") != NULL;
			if (steps == 1)
				assert_non_null(strstr(ev[i].msg, "stage 1: dp 54.84 kPa (dp/Q x1.65 a "
							    "tick) heading 2 ticks ahead"));
			above += strstr(ev[i].msg, "stage 1: dp 95.1 kPa above 80 kPa (80 % of max_dp "
					"100 kPa): pump rate 50 mL/min -> 25 mL/min") != NULL;
		}
	assert_int_equal(steps, 3);             /* 200 -> 100 -> 50 -> 25 mL/min */
	assert_int_equal(ahead, 2);
	assert_int_equal(above, 1);
	assert_int_equal(n, 1);
	assert_string_equal(stg[0].status, "measured");
	assert_true(fabs(stg[0].flow_target - q1) < 1e-15);
	assert_true(fabs(res[0].flow - q1) < 1e-15);
	assert_true(fabs(res[0].dp - dp0 * 50 / 8) < 1e-6);
	free(ev);
	free(res);
	free(stg);
	seq_free(q);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_full_run, setup, teardown),
		cmocka_unit_test_setup_teardown(test_safety_violation_goes_safe, setup, teardown),
		cmocka_unit_test_setup_teardown(test_driver_error_aborts, setup, teardown),
		cmocka_unit_test_setup_teardown(test_abort_from_outside, setup, teardown),
		cmocka_unit_test_setup_teardown(test_unstable_stage_is_flagged, setup, teardown),
		cmocka_unit_test_setup_teardown(test_setpoint_outside_limits_refused, setup, teardown),
		cmocka_unit_test_setup_teardown(test_step_is_the_loop, setup, teardown),
		cmocka_unit_test_setup_teardown(test_step_driver_error_aborts, setup, teardown),
		cmocka_unit_test_setup_teardown(test_pause_and_resume, setup, teardown),
		cmocka_unit_test_setup_teardown(test_restart_at_stage, setup, teardown),
		cmocka_unit_test_setup_teardown(test_abort_in_prepare_safe, setup, teardown),
		cmocka_unit_test_setup_teardown(test_failed_stage_continues, setup, teardown),
		cmocka_unit_test_setup_teardown(test_failed_stage_stops, setup, teardown),
		cmocka_unit_test_setup_teardown(test_long_hold_small_buffer, setup, teardown),
		cmocka_unit_test_setup_teardown(test_ramp_not_reached_aborts, setup, teardown),
		cmocka_unit_test_setup_teardown(test_fines_and_pump_wait_for_stress, setup, teardown),
		cmocka_unit_test_setup_teardown(test_pause_keeps_fines_for_stress, setup, teardown),
		cmocka_unit_test_setup_teardown(test_rate_step_down, setup, teardown),
		cmocka_unit_test_setup_teardown(test_rate_step_floor, setup, teardown),
		cmocka_unit_test_setup_teardown(test_rate_step_during_pump_start, setup, teardown),
		cmocka_unit_test_setup_teardown(test_rate_step_ahead_of_a_plug, setup, teardown),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
