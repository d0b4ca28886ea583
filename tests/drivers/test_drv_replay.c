/* test_drv_replay.c -- the replay backend (drivers/drv_replay.c) over a
 * real SQLite file: a recording longer than several of the backend's
 * chunks comes back frame by frame, in order, across the chunks, while the
 * caller writes another test through the same store between reads (as a
 * replay writes its new test); a set point that differs from the recording
 * is named by its frame's index in the whole recording; replay_t0 starts
 * the recording at a restart's test time; its end names the frame count. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <cmocka.h>
#include "driver.h"
#include "drv_replay.h"
#include "store.h"
#include "tc.h"
#include "tc_store.h"

/* More than two of the backend's chunks (4096 frames), not a multiple. */
#define NFRAMES 8292
#define ODD     4200         /* the frame whose recorded stress set point differs */

struct fx {
	struct tc_db db;             /* the recording's store */
	int64_t      id, other;
};

static double
sp_at(int i)
{
	return i == ODD ? 6e6 : 5e6;
}

static int64_t
begin(struct store *st)
{
	struct store_test t = { 0 };

	t.name = "recorded";
	t.recipe_text = "[test]\n";
	t.config_text = "[rig]\n";
	t.backend = "sim";
	t.tick_s = 1.0;
	t.fines_fraction = NAN;
	assert_int_equal(store_test_begin(st, &t), 0);
	free(t.uuid);
	return t.id;
}

static int
setup(void **state)
{
	struct fx *fx = calloc(1, sizeof *fx);
	struct frame f;

	assert_non_null(fx);
	tc_db_open(&fx->db, "replay");
	fx->id = begin(fx->db.st);
	for (int i = 0; i < NFRAMES; i++) {
		f.t = i;
		for (int c = 0; c < CH_COUNT; c++)
			f.v[c] = NAN;
		f.v[CH_DP] = 1000.0 + i;
		f.v[CH_STRESS_SP] = sp_at(i);
		assert_int_equal(store_frame(fx->db.st, fx->id, i, 0, 1, &f), 0);
	}
	assert_int_equal(store_flush(fx->db.st), 0);
	fx->other = begin(fx->db.st);
	*state = fx;
	return 0;
}

static int
teardown(void **state)
{
	struct fx *fx = *state;

	tc_db_close(&fx->db);
	free(fx);
	return 0;
}

static void
test_needs_a_store(void **state)
{
	struct drv_config cfg = { 0 };
	struct drv *d = NULL;
	char err[FR_ERRLEN];

	(void)state;
	assert_int_equal(drv_open(&d, "replay", &cfg, err, sizeof err), FR_EINVAL);
	assert_null(d);
	assert_non_null(strstr(err, "opened by 'fracrig replay'"));
}

static void
test_no_frames(void **state)
{
	struct fx *fx = *state;
	struct drv_replay_conf rp = { .store = fx->db.st, .test = fx->other, .t0 = -1e300 };
	struct drv_config cfg = { .conf = &rp };
	struct drv *d = NULL;
	char err[FR_ERRLEN];

	assert_int_equal(drv_open(&d, "replay", &cfg, err, sizeof err), FR_ENOTFOUND);
	assert_null(d);
	assert_non_null(strstr(err, "no recorded frames"));
}

/* Every frame from first on, with the recorded set point written before
 * each read and a frame of another test stored after it. */
static void
replay_from(struct fx *fx, double t0, int first)
{
	struct drv_replay_conf rp = { .store = fx->db.st, .test = fx->id, .t0 = t0 };
	struct drv_config cfg = { .conf = &rp };
	struct drv *d = NULL;
	struct frame f;
	char err[FR_ERRLEN], want[256];

	assert_int_equal(drv_open(&d, "replay", &cfg, err, sizeof err), 0);
	assert_true(d->virtual_time);
	for (int i = first; i < NFRAMES; i++) {
		assert_int_equal(drv_write(d, CH_STRESS_SP, sp_at(i)), 0);
		if (drv_read_frame(d, &f) != 0)
			fail_msg("frame %d: %s", i, d->err);
		assert_true(f.t == i);
		assert_true(f.v[CH_DP] == 1000.0 + i);
		assert_true(isnan(f.v[CH_FLOW]));
		assert_int_equal(store_frame(fx->db.st, fx->other, i, 0, 1, &f), 0);
		assert_int_equal(drv_advance(d, 1.0), 0);
	}
	assert_int_equal(drv_read_frame(d, &f), FR_EDRIVER);
	snprintf(want, sizeof want, "replay: the recording of test %lld ends after %d frames, "
		 "but the sequencer wants more", (long long)fx->id, NFRAMES - first);
	assert_string_equal(d->err, want);
	drv_close(d);
}

static void
test_streams_across_chunks(void **state)
{
	replay_from(*state, -1e300, 0);
}

/* A restart in the recording reopens the backend at its test time. */
static void
test_from_t0(void **state)
{
	replay_from(*state, 4095.5, 4096);
}

static void
test_mismatch_names_the_frame(void **state)
{
	struct fx *fx = *state;
	struct drv_replay_conf rp = { .store = fx->db.st, .test = fx->id, .t0 = -1e300 };
	struct drv_config cfg = { .conf = &rp };
	struct drv *d = NULL;
	struct frame f;
	char err[FR_ERRLEN], want[256];
	int i;

	assert_int_equal(drv_open(&d, "replay", &cfg, err, sizeof err), 0);
	for (i = 0; i < NFRAMES; i++) {
		assert_int_equal(drv_write(d, CH_STRESS_SP, 5e6), 0);
		if (drv_read_frame(d, &f) != 0)
			break;
		assert_int_equal(drv_advance(d, 1.0), 0);
	}
	assert_int_equal(i, ODD);
	snprintf(want, sizeof want, "replay: frame %d of test %lld: the sequencer wrote stress_sp = "
		 "5000000, the recording has 6000000", ODD, (long long)fx->id);
	assert_string_equal(d->err, want);
	drv_close(d);
}

/* A recording of exactly two chunks: the second chunk ends the
 * recording only when the next read finds nothing, and the count the
 * error names is still every frame, none lost or repeated at the seam. */
static void
test_whole_chunks(void **state)
{
	struct fx *fx = *state;
	struct drv_replay_conf rp = { .store = fx->db.st, .test = fx->other, .t0 = -1e300 };
	struct drv_config cfg = { .conf = &rp };
	struct drv *d = NULL;
	struct frame f;
	char err[FR_ERRLEN], want[256];
	const int n = 2 * 4096;

	for (int i = 0; i < n; i++) {
		f.t = 0.5 * i;
		for (int c = 0; c < CH_COUNT; c++)
			f.v[c] = NAN;
		f.v[CH_DP] = 7.0 * i;
		assert_int_equal(store_frame(fx->db.st, fx->other, i, 0, 1, &f), 0);
	}
	assert_int_equal(store_flush(fx->db.st), 0);
	assert_int_equal(drv_open(&d, "replay", &cfg, err, sizeof err), 0);
	for (int i = 0; i < n; i++) {
		if (drv_read_frame(d, &f) != 0)
			fail_msg("frame %d: %s", i, d->err);
		assert_true(f.t == 0.5 * i);
		assert_true(f.v[CH_DP] == 7.0 * i);
		assert_int_equal(drv_advance(d, 0.5), 0);
	}
	assert_int_equal(drv_read_frame(d, &f), FR_EDRIVER);
	snprintf(want, sizeof want, "replay: the recording of test %lld ends after %d frames, "
		 "but the sequencer wants more", (long long)fx->other, n);
	assert_string_equal(d->err, want);
	drv_close(d);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_needs_a_store),
		cmocka_unit_test_setup_teardown(test_no_frames, setup, teardown),
		cmocka_unit_test_setup_teardown(test_streams_across_chunks, setup, teardown),
		cmocka_unit_test_setup_teardown(test_from_t0, setup, teardown),
		cmocka_unit_test_setup_teardown(test_mismatch_names_the_frame, setup, teardown),
		cmocka_unit_test_setup_teardown(test_whole_chunks, setup, teardown),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
