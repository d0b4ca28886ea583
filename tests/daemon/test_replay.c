/* test_replay.c -- replay.c on a real recorded test: `fracrig run` of a
 * two-stage recipe on the simulator (in process, into a private SQLite
 * file), then re-reduction and re-driving of that recording.
 *
 *   re-reduce: both stages' windows reduce again to the stored values bit
 *     for bit; a result altered in the store is the one stage that
 *     differs, and the new rows (the newest per stage) are the original's.
 *   re-drive: a new test of backend "replay" reads every recorded frame,
 *     takes the same values, and reduces to the same results. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
/* cmocka's old run_test() macro would eat run.h's function. */
#undef run_test
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "err.h"
#include "replay.h"
#include "rigconf.h"
#include "run.h"
#include "store.h"
#include "tc.h"

struct fx {
	char                 dir[256], db[320], reports[320];
	int64_t              id;       /* the recorded test */
	struct store_result *orig;     /* its results, as run stored them */
	size_t               n;
};

static int
setup(void **state)
{
	struct fx *fx = calloc(1, sizeof *fx);
	char rpath[340], err[FR_ERRLEN] = "";
	struct run_opts o = { 0 };
	struct run_outcome res;
	struct store *st;

	assert_non_null(fx);
	assert_int_equal(tc_tmpdir(fx->dir, sizeof fx->dir, "replay-unit"), 0);
	snprintf(rpath, sizeof rpath, "%s/r.ini", fx->dir);
	snprintf(fx->db, sizeof fx->db, "%s/t.db", fx->dir);
	snprintf(fx->reports, sizeof fx->reports, "%s/reports", fx->dir);
	assert_int_equal(tc_write(rpath, tc_recipe_short), 0);
	o.recipe_path = rpath;
	o.db_path = fx->db;
	o.report_dir = fx->reports;
	o.quiet = 1;
	if (run_test(&o, &res, err, sizeof err) != RUN_OK)
		fail_msg("run_test: %s", err);
	fx->id = res.test_id;
	assert_int_equal(store_open(&st, fx->db, err, sizeof err), 0);
	assert_int_equal(store_results_get(st, fx->id, &fx->orig, &fx->n), 0);
	store_close(st);
	assert_int_equal(fx->n, 2);
	*state = fx;
	return 0;
}

static int
teardown(void **state)
{
	struct fx *fx = *state;

	free(fx->orig);
	assert_int_equal(tc_rmtree(fx->dir), 0);
	free(fx);
	return 0;
}

/* The reduced numbers of a and b are the same doubles. */
static void
same_result(const struct store_result *a, const struct store_result *b)
{
	assert_int_equal(a->stage_idx, b->stage_idx);
	assert_int_equal(a->n, b->n);
	assert_true(a->window_start == b->window_start && a->window_end == b->window_end);
	assert_true(a->dp == b->dp);
	assert_true(a->flow == b->flow);
	assert_true(a->conductivity == b->conductivity);
	assert_true(a->permeability == b->permeability);
	assert_true(a->uncertainty_pct == b->uncertainty_pct ||
		    (isnan(a->uncertainty_pct) && isnan(b->uncertainty_pct)));
}

static void
test_reduce(void **state)
{
	struct fx *fx = *state;
	struct store_result *r, bad;
	struct store *st;
	char err[FR_ERRLEN] = "";
	size_t ns = 0, same = 0, n;

	assert_int_equal(store_open(&st, fx->db, err, sizeof err), 0);
	assert_true(fx->orig[0].conductivity > 0 && fx->orig[1].conductivity > 0);
	assert_int_equal(replay_reduce(st, fx->id, &ns, &same, err, sizeof err), 0);
	assert_int_equal(ns, 2);
	assert_int_equal(same, 2);
	assert_int_equal(store_results_get(st, fx->id, &r, &n), 0);
	assert_int_equal(n, 2);
	same_result(&r[0], &fx->orig[0]);
	same_result(&r[1], &fx->orig[1]);
	free(r);
	/* Stage 2's stored result altered: it alone differs, and the
	 * re-reduction's row (now the newest) is the original again. */
	bad = fx->orig[1];
	bad.conductivity *= 1.01;
	assert_int_equal(store_result_put(st, &bad), 0);
	assert_int_equal(replay_reduce(st, fx->id, &ns, &same, err, sizeof err), 0);
	assert_int_equal(ns, 2);
	assert_int_equal(same, 1);
	assert_int_equal(store_results_get(st, fx->id, &r, &n), 0);
	same_result(&r[1], &fx->orig[1]);
	free(r);
	/* No such test: an error, nothing written. */
	assert_true(replay_reduce(st, fx->id + 100, &ns, &same, err, sizeof err) < 0);
	store_close(st);
}

static void
test_drive(void **state)
{
	struct fx *fx = *state;
	struct rigconf cur = { 0 };
	struct store_test t = { 0 };
	struct store_result *r;
	struct store *st;
	struct frame *a, *b;
	char err[FR_ERRLEN] = "";
	int64_t new_id = 0, na, nb;
	size_t ns = 0, same = 0, n, fa, fb;
	double a0, a1, b0, b1;

	assert_int_equal(store_open(&st, fx->db, err, sizeof err), 0);
	snprintf(cur.db_path, sizeof cur.db_path, "%s", fx->db);
	snprintf(cur.report_dir, sizeof cur.report_dir, "%s", fx->reports);
	if (replay_drive(st, &cur, fx->id, "again", 0, &new_id, &ns, &same, err, sizeof err) != 0)
		fail_msg("replay_drive: %s", err);
	assert_true(new_id > fx->id);
	assert_int_equal(ns, 2);
	assert_int_equal(same, 2);
	assert_int_equal(store_test_get(st, new_id, &t), 0);
	assert_string_equal(t.name, "again");
	assert_string_equal(t.backend, "replay");
	assert_string_equal(t.status, "completed");
	store_test_clear(&t);
	/* Every recorded frame, read back with the same values. */
	assert_int_equal(store_frames_span(st, fx->id, &na, &a0, &a1), 0);
	assert_int_equal(store_frames_span(st, new_id, &nb, &b0, &b1), 0);
	assert_true(na > 100);
	assert_int_equal(nb, na);
	assert_true(a0 == b0 && a1 == b1);
	assert_int_equal(store_frames_get(st, fx->id, a0, a1, &a, &fa), 0);
	assert_int_equal(store_frames_get(st, new_id, b0, b1, &b, &fb), 0);
	assert_int_equal(fa, (size_t)na);
	assert_int_equal(fb, fa);
	for (size_t i = 0; i < fa; i += 37) {
		assert_true(a[i].t == b[i].t);
		assert_true(a[i].v[CH_DP] == b[i].v[CH_DP]);
		assert_true(a[i].v[CH_STRESS] == b[i].v[CH_STRESS]);
	}
	free(a);
	free(b);
	assert_int_equal(store_results_get(st, new_id, &r, &n), 0);
	assert_int_equal(n, 2);
	same_result(&r[0], &fx->orig[0]);
	same_result(&r[1], &fx->orig[1]);
	free(r);
	store_close(st);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_reduce, setup, teardown),
		cmocka_unit_test_setup_teardown(test_drive, setup, teardown),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
