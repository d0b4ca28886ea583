/* test_util.c -- the small helpers of the base (util.h) and the error
 * writer of err.h: trim and white space as the C locale has them, the two
 * clocks, and fr_seterr's truncation and its NULL buffer. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <cmocka.h>
#include "err.h"
#include "util.h"

static void
test_trim(void **state)
{
	static const struct {
		const char *in, *out;
	} cases[] = {
		{ "", "" },
		{ "   ", "" },
		{ "a", "a" },
		{ "  a b  ", "a b" },
		{ "\t\r\n\v\fkey = v\r\n", "key = v" },
		{ "x\t", "x" },
	};

	(void)state;
	for (size_t i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
		char buf[64];

		snprintf(buf, sizeof(buf), "%s", cases[i].in);
		assert_string_equal(fr_trim(buf), cases[i].out);
	}
}

/* The same set as isspace() in the C locale, for every char. */
static void
test_is_space(void **state)
{
	(void)state;
	for (int c = -128; c < 128; c++)
		assert_int_equal(fr_is_space((char)c),
				 c >= 0 && isspace(c) ? 1 : 0);
}

/* The monotonic clock does not go back; the wall clock is the epoch's. */
static void
test_clocks(void **state)
{
	double prev = fr_mono_s();

	(void)state;
	for (int i = 0; i < 1000; i++) {
		double now = fr_mono_s();

		assert_true(now >= prev);
		prev = now;
	}
	assert_true(fabs(fr_wall_s() - (double)time(NULL)) < 2.0);
}

static void
test_seterr(void **state)
{
	char err[8] = "old";

	(void)state;
	fr_seterr(err, sizeof(err), "%s=%d", "key", 12345);
	assert_string_equal(err, "key=123");            /* truncated, ended */
	fr_seterr(err, 0, "%s", "untouched");
	assert_string_equal(err, "key=123");
	fr_seterr(NULL, 64, "%s", "nowhere");           /* no crash */
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_trim),
		cmocka_unit_test(test_is_space),
		cmocka_unit_test(test_clocks),
		cmocka_unit_test(test_seterr),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
