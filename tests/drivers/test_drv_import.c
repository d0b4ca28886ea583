/* test_drv_import.c -- the import backend (drivers/drv_replay.c): frames
 * from the caller's reader, one per read, streamed; the end of the
 * recording is an error naming how many frames there were; set points are
 * accepted unchecked (another rig's controller wrote its own). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>
#include "driver.h"
#include "drv_replay.h"

struct src {
	int n, given, fail_at;
};

static int
next(void *ctx, struct frame *out, char *err, size_t errlen)
{
	struct src *s = ctx;

	if (s->given == s->fail_at) {
		snprintf(err, errlen, "other.csv:7:3: expected a number");
		return FR_EPARSE;
	}
	if (s->given == s->n)
		return 0;
	out->t = s->given;
	for (int c = 0; c < CH_COUNT; c++)
		out->v[c] = c == CH_DP ? 1000.0 + s->given : NAN;
	s->given++;
	return 1;
}

static void
test_needs_a_reader(void **state)
{
	struct drv_config cfg = { 0 };
	struct drv *d = NULL;
	char err[FR_ERRLEN];

	(void)state;
	assert_int_equal(drv_open(&d, "import", &cfg, err, sizeof err), FR_EINVAL);
	assert_null(d);
	assert_non_null(strstr(err, "opened by 'fracrig import'"));
}

static void
test_streams_then_ends(void **state)
{
	struct src s = { .n = 3, .fail_at = -1 };
	struct drv_import_conf ic = { .next = next, .ctx = &s };
	struct drv_config cfg = { .conf = &ic };
	struct drv *d = NULL;
	struct frame f;
	char err[FR_ERRLEN];

	(void)state;
	assert_int_equal(drv_open(&d, "import", &cfg, err, sizeof err), 0);
	assert_true(d->virtual_time);
	for (int i = 0; i < 3; i++) {
		/* a set point is taken as written, whatever the recording has */
		assert_int_equal(drv_write(d, CH_STRESS_SP, 9e6), 0);
		assert_int_equal(drv_read_frame(d, &f), 0);
		assert_true(f.v[CH_DP] == 1000.0 + i);
		assert_int_equal(s.given, i + 1);       /* one row per read: streamed */
		assert_int_equal(drv_advance(d, 1.0), 0);
	}
	assert_int_equal(drv_read_frame(d, &f), FR_EDRIVER);
	assert_string_equal(d->err, "import: the recording ends after 3 frames");
	assert_int_equal(drv_write(d, CH_DP, 1.0), FR_EINVAL);     /* not a set point */
	drv_close(d);
}

static void
test_reader_error(void **state)
{
	struct src s = { .n = 5, .fail_at = 1 };
	struct drv_import_conf ic = { .next = next, .ctx = &s };
	struct drv_config cfg = { .conf = &ic };
	struct drv *d = NULL;
	struct frame f;
	char err[FR_ERRLEN];

	(void)state;
	assert_int_equal(drv_open(&d, "import", &cfg, err, sizeof err), 0);
	assert_int_equal(drv_read_frame(d, &f), 0);
	assert_int_equal(drv_read_frame(d, &f), FR_EDRIVER);
	assert_string_equal(d->err, "other.csv:7:3: expected a number");
	drv_close(d);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_needs_a_reader),
		cmocka_unit_test(test_streams_then_ends),
		cmocka_unit_test(test_reader_error),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
