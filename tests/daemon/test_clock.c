/* test_clock.c -- virtual time advances the simulator; scaled time waits. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <time.h>
#include "clock.h"
#include "fake_drv.h"

static void
test_virtual(void **state)
{
	struct fr_clock c;
	struct drv *d;

	(void)state;
	fake_reset();
	d = fake_new();
	clock_start(&c, CLOCK_VIRTUAL, 1);
	assert_true(clock_now(&c) == 0);
	for (int i = 0; i < 3600; i++)
		assert_int_equal(clock_tick(&c, d, 1.0), 0);
	assert_true(clock_now(&c) == 3600);
	assert_true(fake_state.t == 3600);     /* the simulator moved with it */
}

static void
test_scaled_waits_its_share(void **state)
{
	struct fr_clock c;
	struct drv *d;

	(void)state;
	fake_reset();
	d = fake_new();
	clock_start(&c, CLOCK_SCALED, 100);
	for (int i = 0; i < 5; i++) {
		assert_int_equal(clock_tick(&c, d, 1.0), 0);
		/* A tick never ends before its due time (1/100 s of wall time
		 * per test second after the start; a clock that did not wait
		 * would be 50 ms early after five).  Only this lower bound is
		 * asserted: a loaded machine may end a tick later. */
		assert_true(clock_due(&c, 0) <= 1e-6);   /* 1 us: the sleep rounds to ns */
	}
	assert_true(clock_now(&c) == 5);
	assert_true(fake_state.t == 5);
}

static double
t0_s(const struct fr_clock *c)
{
	return (double)c->t0.tv_sec + c->t0.tv_nsec * 1e-9;
}

/* A stalled loop (here 100 ms, ten periods at 100x) is not replayed as a
 * burst of back-to-back ticks: the origin moves forward by the lateness
 * beyond one period.  Only lower bounds on wall time go in (the stall is
 * at least 100 ms; a loaded machine makes it longer, and the shift with
 * it), so the assertion holds however slow the machine is. */
static void
test_stall_is_not_replayed(void **state)
{
	struct timespec stall = { 0, 100 * 1000000L };
	struct fr_clock c;
	struct drv *d;
	double before;

	(void)state;
	fake_reset();
	d = fake_new();
	for (int use_step = 0; use_step < 2; use_step++) {
		clock_start(&c, CLOCK_SCALED, 100);
		assert_int_equal(clock_tick(&c, d, 1.0), 0);
		before = t0_s(&c);
		nanosleep(&stall, NULL);
		/* ended at least 0.1 + 0.01 s after the start, due at 0.02 s:
		 * at least 0.09 s late, of which one period (0.01 s) is kept */
		assert_int_equal(use_step ? clock_step(&c, d, 1.0) : clock_tick(&c, d, 1.0), 0);
		assert_true(t0_s(&c) - before >= 0.08 - 1e-6);
		assert_true(clock_now(&c) == 2);        /* test time: the ticks that ran */
	}
	/* the virtual clock has no origin to move */
	clock_start(&c, CLOCK_VIRTUAL, 1);
	before = t0_s(&c);
	nanosleep(&stall, NULL);
	assert_int_equal(clock_tick(&c, d, 1.0), 0);
	assert_true(t0_s(&c) == before);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_virtual),
		cmocka_unit_test(test_scaled_waits_its_share),
		cmocka_unit_test(test_stall_is_not_replayed),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
