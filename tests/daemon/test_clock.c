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

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_virtual),
		cmocka_unit_test(test_scaled_waits_its_share),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
