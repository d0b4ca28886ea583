/* test_store.c -- store.h against real SQLite files in a fresh directory,
 * read back both through the store and through a second, plain SQLite
 * connection (the way outside tools see the file). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <sqlite3.h>
#include "err.h"
#include "store.h"
#include "tc.h"

/* The newest schema/NNN_*.sql (004_wide_frame.sql). */
#define NEWEST_SCHEMA 6
#define NEWEST_SCHEMA_S "6"

/* cmocka 1.1.5 has no double comparison (assert_float_equal rounds to float). */
#define assert_double_equal(a, b, tol) \
	check_double((a), (b), (tol), #a, __FILE__, __LINE__)

static void
check_double(double a, double b, double tol, const char *what, const char *file,
	     int line)
{
	if (!(fabs(a - b) <= tol))
		fail_msg("%s:%d: %s = %.17g, expected %.17g (tolerance %g)", file,
		    line, what, a, b, tol);
}

struct fx {
	char dir[64];
	char db[128];
	struct store *st;
};

static int
setup(void **state)
{
	struct fx *fx = calloc(1, sizeof *fx);

	assert_non_null(fx);
	assert_int_equal(tc_tmpdir(fx->dir, sizeof fx->dir, "store"), 0);
	snprintf(fx->db, sizeof fx->db, "%s/t.db", fx->dir);
	*state = fx;
	return 0;
}

static int
teardown(void **state)
{
	struct fx *fx = *state;

	store_close(fx->st);
	assert_int_equal(tc_rmtree(fx->dir), 0);
	free(fx);
	return 0;
}

static void
open_ok(struct fx *fx)
{
	char err[FR_ERRLEN] = "";
	int rc = store_open(&fx->st, fx->db, err, sizeof err);

	if (rc != 0)
		fail_msg("store_open: %d %s", rc, err);
	assert_non_null(fx->st);
}

/* A second connection, as an outside tool would open the file. */
static sqlite3 *
peer(const struct fx *fx)
{
	sqlite3 *db = NULL;

	assert_int_equal(sqlite3_open(fx->db, &db), SQLITE_OK);
	return db;
}

static long long
peer_int(sqlite3 *db, const char *sql)
{
	sqlite3_stmt *s = NULL;
	long long v;

	assert_int_equal(sqlite3_prepare_v2(db, sql, -1, &s, NULL), SQLITE_OK);
	assert_int_equal(sqlite3_step(s), SQLITE_ROW);
	v = sqlite3_column_int64(s, 0);
	sqlite3_finalize(s);
	return v;
}

static void
make_frame(struct frame *f, double t, double base)
{
	f->t = t;
	for (int c = 0; c < CH_COUNT; c++)
		f->v[c] = base + c;
}

static int64_t
begin_test(struct fx *fx)
{
	struct store_test t = { 0 };

	t.name = "baseline";
	t.operator_name = "op";
	t.recipe_text = "[test]\nname = baseline\n";
	t.config_text = "[rig]\n";
	t.backend = "sim";
	t.seed = 42;
	t.tick_s = 1.0;
	t.cell_length = 0.1778;
	t.cell_width = 0.0381;
	t.fines_fraction = NAN;
	assert_int_equal(store_test_begin(fx->st, &t), 0);
	assert_true(t.id > 0);
	free(t.uuid);
	return t.id;
}

static void
test_open_creates_schema(void **state)
{
	struct fx *fx = *state;
	sqlite3_stmt *s = NULL;
	sqlite3 *db;

	open_ok(fx);
	assert_int_equal(store_schema_version(fx->st), NEWEST_SCHEMA);
	assert_string_equal(store_path(fx->st), fx->db);
	db = peer(fx);
	assert_int_equal(sqlite3_prepare_v2(db, "PRAGMA journal_mode", -1, &s, NULL),
	    SQLITE_OK);
	assert_int_equal(sqlite3_step(s), SQLITE_ROW);
	assert_string_equal((const char *)sqlite3_column_text(s, 0), "wal");
	sqlite3_finalize(s);
	assert_int_equal(peer_int(db, "PRAGMA user_version"), NEWEST_SCHEMA);
	assert_int_equal(peer_int(db, "SELECT count(*) FROM channel"), CH_COUNT);
	assert_int_equal(peer_int(db, "SELECT count(*) FROM channel WHERE id = 9 "
	    "AND name = 'dp' AND unit = 'Pa' AND kind = 'pv'"), 1);
	assert_int_equal(peer_int(db, "SELECT count(*) FROM sqlite_schema WHERE "
	    "name IN ('test','stage','frame','sample','event','result',"
	    "'raw_samples','event_test','result_test_stage')"), 9);
	sqlite3_close(db);
}

static void
test_reopen_idempotent(void **state)
{
	struct fx *fx = *state;
	int64_t id;
	sqlite3 *db;

	open_ok(fx);
	id = begin_test(fx);
	store_close(fx->st);
	fx->st = NULL;
	open_ok(fx);
	store_close(fx->st);
	fx->st = NULL;
	open_ok(fx);
	assert_int_equal(store_schema_version(fx->st), NEWEST_SCHEMA);
	db = peer(fx);
	assert_int_equal(peer_int(db, "SELECT count(*) FROM channel"), CH_COUNT);
	assert_int_equal(peer_int(db, "SELECT count(*) FROM test"), 1);
	sqlite3_close(db);
	int64_t last = 0;
	assert_int_equal(store_test_last(fx->st, &last), 0);
	assert_int_equal(last, id);
}

static void
put_result(struct fx *fx, int64_t id, int stage, double kw, const char *method)
{
	struct store_result r = { 0 };

	r.test_id = id;
	r.stage_idx = stage;
	snprintf(r.method, sizeof r.method, "%s", method);
	snprintf(r.visc_source, sizeof r.visc_source, "recipe");
	r.window_start = 100;
	r.window_end = 400;
	r.n = 301;
	r.stress = 6.9e6;
	r.temp = 299.15;
	r.flow = 3.333e-8;
	r.dp = 120;
	r.dp_sd = 1.5;
	r.viscosity = 1e-3;
	r.width = 5e-3;
	r.width_l = 5.1e-3;
	r.width_r = 4.9e-3;
	r.conductivity = kw;
	r.permeability = kw / 5e-3;
	r.uncertainty_pct = 3;
	r.k_uncertainty_pct = 4;
	r.drift = 0.001;
	r.time_at_stress = 400;
	r.flags = RESULT_LOW_DP | RESULT_NONDARCY;
	assert_int_equal(store_result_put(fx->st, &r), 0);
}

static void
write_test_data(struct fx *fx, int64_t id)
{
	struct store_stage g = { 0 };
	struct frame f;

	g.test_id = id;
	g.idx = 0;
	g.stress_target = 6.9e6;
	g.flow_target = 3.333e-8;
	g.fines_target = 0;
	g.t_start = 0;
	g.t_at_stress = 2;
	g.t_stable = NAN;
	g.t_end = NAN;
	snprintf(g.status, sizeof g.status, "running");
	assert_int_equal(store_stage_put(fx->st, &g), 0);
	g.t_end = 3;	/* replace: the stage ended */
	snprintf(g.status, sizeof g.status, "measured");
	assert_int_equal(store_stage_put(fx->st, &g), 0);
	g.idx = 1;
	g.stress_target = 13.8e6;
	g.t_start = 3;
	g.t_end = NAN;
	snprintf(g.status, sizeof g.status, "running");
	assert_int_equal(store_stage_put(fx->st, &g), 0);
	for (int k = 0; k < 5; k++) {
		make_frame(&f, k * 1.0, 1000.0 * k);
		if (k == 2)
			f.v[CH_DP] = NAN;
		assert_int_equal(store_frame(fx->st, id, k, k < 3 ? 0 : 1, 7, &f), 0);
	}
	assert_int_equal(store_event(fx->st, id, 0.0, "info", "state", "started %s",
	    "baseline"), 0);
	assert_int_equal(store_event(fx->st, id, 2.5, "alarm", "safety",
	    "dp %.0f Pa above %d", 200.0, 150), 0);
	put_result(fx, id, 0, 1e-12, "darcy-1");
	put_result(fx, id, 1, 3e-12, "darcy-1");
	put_result(fx, id, 0, 2e-12, "darcy-2");	/* re-reduction: newest wins */
}

static void
check_test_row(struct fx *fx, int64_t id)
{
	struct store_test t;

	assert_int_equal(store_test_get(fx->st, id, &t), 0);
	assert_int_equal(t.id, id);
	assert_int_equal(strlen(t.uuid), 36);
	assert_int_equal(t.uuid[14], '4');
	assert_non_null(strchr("89ab", t.uuid[19]));
	assert_string_equal(t.name, "baseline");
	assert_string_equal(t.operator_name, "op");
	assert_null(t.sample);
	assert_string_equal(t.status, "completed");
	assert_null(t.reason);
	assert_int_equal(strlen(t.started_at), 20);	/* 2024-01-02T03:04:05Z */
	assert_int_equal(t.started_at[10], 'T');
	assert_int_equal(t.started_at[19], 'Z');
	assert_non_null(t.finished_at);
	assert_string_equal(t.recipe_text, "[test]\nname = baseline\n");
	assert_string_equal(t.config_text, "[rig]\n");
	assert_int_equal(t.seed, 42);
	assert_double_equal(t.cell_length, 0.1778, 0);
	assert_true(isnan(t.fines_fraction));
	assert_double_equal(t.duration_s, 4.0, 0);
	assert_int_equal(t.n_ticks, 5);
	store_test_clear(&t);
	assert_null(t.uuid);
}

static void
check_readers(struct fx *fx, int64_t id)
{
	struct store_stage *g;
	struct store_result *r;
	struct store_event *e;
	size_t n;

	assert_int_equal(store_stages_get(fx->st, id, &g, &n), 0);
	assert_int_equal(n, 2);
	assert_int_equal(g[0].idx, 0);
	assert_string_equal(g[0].status, "measured");
	assert_double_equal(g[0].t_end, 3, 0);
	assert_true(isnan(g[0].t_stable));
	assert_true(isnan(g[1].t_end));
	assert_double_equal(g[1].stress_target, 13.8e6, 0);
	free(g);
	assert_int_equal(store_results_get(fx->st, id, &r, &n), 0);
	assert_int_equal(n, 2);
	assert_int_equal(r[0].stage_idx, 0);
	assert_string_equal(r[0].method, "darcy-2");
	assert_double_equal(r[0].conductivity, 2e-12, 0);
	assert_int_equal(r[1].stage_idx, 1);
	assert_double_equal(r[1].conductivity, 3e-12, 0);
	assert_string_equal(r[1].visc_source, "recipe");
	assert_int_equal(r[1].n, 301);
	assert_double_equal(r[1].time_at_stress, 400, 0);
	assert_int_equal(r[1].flags, RESULT_LOW_DP | RESULT_NONDARCY);
	free(r);
	assert_int_equal(store_events_get(fx->st, id, &e, &n), 0);
	assert_int_equal(n, 2);
	assert_string_equal(e[0].msg, "started baseline");
	assert_string_equal(e[1].level, "alarm");
	assert_string_equal(e[1].kind, "safety");
	assert_string_equal(e[1].msg, "dp 200 Pa above 150");
	assert_double_equal(e[1].t, 2.5, 0);
	free(e);
}

static void
test_round_trip(void **state)
{
	struct fx *fx = *state;
	struct store_test *list;
	struct frame *f;
	size_t n;
	int64_t id;

	open_ok(fx);
	id = begin_test(fx);
	write_test_data(fx, id);
	assert_int_equal(store_test_finish(fx->st, id, "completed", NULL), 0);
	check_test_row(fx, id);
	check_readers(fx, id);
	assert_int_equal(store_frames_get(fx->st, id, 1.0, 3.0, &f, &n), 0);
	assert_int_equal(n, 3);
	assert_double_equal(f[0].t, 1.0, 0);
	assert_double_equal(f[1].t, 2.0, 0);
	assert_double_equal(f[1].v[CH_STRESS], 2001.0, 0);
	assert_true(isnan(f[1].v[CH_DP]));
	assert_double_equal(f[1].v[CH_STATUS], 2000.0 + CH_STATUS, 0);
	assert_double_equal(f[2].v[CH_DP], 3000.0 + CH_DP, 0);
	free(f);
	assert_int_equal(store_frames_get(fx->st, id, 10, 20, &f, &n), 0);
	assert_int_equal(n, 0);
	free(f);
	/* Only the asked channels, the others NaN; the same frames. */
	assert_int_equal(store_frames_get_chans(fx->st, id, 1.0, 3.0,
						1u << CH_STRESS | 1u << CH_DP, &f, &n), 0);
	assert_int_equal(n, 3);
	assert_double_equal(f[1].t, 2.0, 0);
	assert_double_equal(f[1].v[CH_STRESS], 2001.0, 0);
	assert_true(isnan(f[1].v[CH_DP]));
	assert_double_equal(f[2].v[CH_DP], 3000.0 + CH_DP, 0);
	assert_true(isnan(f[2].v[CH_STATUS]));
	assert_true(isnan(f[2].v[CH_FLOW]));
	free(f);
	assert_int_equal(store_frames_get_chans(fx->st, id, 1.0, 3.0, 0, &f, &n), FR_EINVAL);
	assert_int_equal(store_frames_get_chans(fx->st, id, 1.0, 3.0, 1u << CH_COUNT, &f, &n),
			 FR_EINVAL);
	assert_int_equal(store_test_list(fx->st, &list, &n), 0);
	assert_int_equal(n, 1);
	assert_string_equal(list[0].status, "completed");
	store_test_list_free(list, n);
}

/* The readers with three tests in one database: each reads its own
 * test's rows only, in their order; the newest result of a stage wins;
 * a test with nothing reads as empty; the list is every test in id order
 * with its own fields; a chunk read never crosses into another test. */
static void
test_readers_many(void **state)
{
	struct fx *fx = *state;
	struct store_result res = { 0 }, *r;
	struct store_event *e;
	struct store_test *list;
	struct frame f, buf[8];
	int64_t a, b, c, next, nf;
	double t0, t1;
	size_t n;

	open_ok(fx);
	a = begin_test(fx);
	b = begin_test(fx);
	c = begin_test(fx);
	for (int i = 0; i < 5; i++) {
		make_frame(&f, i, 100.0 * (double)a);
		assert_int_equal(store_frame(fx->st, a, i, 0, 1, &f), 0);
		make_frame(&f, 10 + i, 100.0 * (double)b);
		assert_int_equal(store_frame(fx->st, b, i, 0, 1, &f), 0);
	}
	assert_int_equal(store_flush(fx->st), 0);
	/* results: a has stage 0 twice (the second wins) and stage 2; b none */
	res.test_id = a;
	snprintf(res.method, sizeof res.method, "darcy-2");
	res.conductivity = 1e-12;
	res.stage_idx = 2;
	assert_int_equal(store_result_put(fx->st, &res), 0);
	res.stage_idx = 0;
	assert_int_equal(store_result_put(fx->st, &res), 0);
	res.conductivity = 4e-12;
	assert_int_equal(store_result_put(fx->st, &res), 0);
	assert_int_equal(store_event(fx->st, b, 7.5, "warn", "fault", "b's %s", "first"), 0);
	assert_int_equal(store_event(fx->st, a, 1.0, "info", "state", "a's only"), 0);
	assert_int_equal(store_event(fx->st, b, 8.0, "alarm", "safety", "b's second"), 0);
	assert_int_equal(store_test_finish(fx->st, b, "aborted", "operator"), 0);

	assert_int_equal(store_results_get(fx->st, a, &r, &n), 0);
	assert_int_equal(n, 2);
	assert_int_equal(r[0].stage_idx, 0);
	assert_double_equal(r[0].conductivity, 4e-12, 0);
	assert_int_equal(r[1].stage_idx, 2);
	assert_double_equal(r[1].conductivity, 1e-12, 0);
	free(r);
	assert_int_equal(store_results_get(fx->st, b, &r, &n), 0);
	assert_int_equal(n, 0);
	free(r);
	assert_int_equal(store_events_get(fx->st, b, &e, &n), 0);
	assert_int_equal(n, 2);
	assert_string_equal(e[0].msg, "b's first");
	assert_double_equal(e[0].t, 7.5, 0);
	assert_string_equal(e[1].level, "alarm");
	assert_string_equal(e[1].msg, "b's second");
	free(e);
	assert_int_equal(store_events_get(fx->st, c, &e, &n), 0);
	assert_int_equal(n, 0);
	free(e);
	/* frames: b's own times and values, the span of each, c none */
	assert_int_equal(store_frames_chunk(fx->st, b, 0, -1e300, buf, 8, &n, &next), 0);
	assert_int_equal(n, 5);
	assert_int_equal(next, 5);
	for (size_t i = 0; i < n; i++) {
		assert_double_equal(buf[i].t, 10.0 + (double)i, 0);
		assert_double_equal(buf[i].v[CH_DP], 100.0 * (double)b + CH_DP, 0);
	}
	assert_int_equal(store_frames_chunk(fx->st, b, 3, -1e300, buf, 8, &n, &next), 0);
	assert_int_equal(n, 2);
	assert_double_equal(buf[0].t, 13.0, 0);
	assert_int_equal(store_frames_span(fx->st, a, &nf, &t0, &t1), 0);
	assert_true(nf == 5 && t0 == 0.0 && t1 == 4.0);
	assert_int_equal(store_frames_span(fx->st, c, &nf, &t0, &t1), 0);
	assert_true(nf == 0 && isnan(t0) && isnan(t1));
	assert_int_equal(store_frames_chunk(fx->st, c, 0, -1e300, buf, 8, &n, &next), 0);
	assert_int_equal(n, 0);
	assert_int_equal(next, 0);
	/* the list: all three, by id, each its own status */
	assert_int_equal(store_test_list(fx->st, &list, &n), 0);
	assert_int_equal(n, 3);
	assert_true(list[0].id == a && list[1].id == b && list[2].id == c);
	assert_string_equal(list[0].status, "running");
	assert_string_equal(list[1].status, "aborted");
	assert_string_equal(list[1].reason, "operator");
	assert_string_equal(list[2].name, "baseline");
	store_test_list_free(list, n);
}

static void
test_raw_samples_view(void **state)
{
	struct fx *fx = *state;
	sqlite3_stmt *s = NULL;
	struct frame f;
	int64_t id;
	sqlite3 *db;

	open_ok(fx);
	id = begin_test(fx);
	for (int k = 0; k < 7; k++) {
		make_frame(&f, 0.5 * k, 10.0 * k);
		f.v[CH_TEMP] = k == 3 ? NAN : f.v[CH_TEMP];
		assert_int_equal(store_frame(fx->st, id, k, k / 4, 0, &f), 0);
	}
	assert_int_equal(store_flush(fx->st), 0);
	db = peer(fx);
	assert_int_equal(peer_int(db, "SELECT count(*) FROM raw_samples"), 7 * CH_COUNT);
	assert_int_equal(sqlite3_prepare_v2(db, "SELECT test_id, stage_index, t_s, "
	    "value FROM raw_samples WHERE channel = ?1 AND t_s = 2.0", -1, &s, NULL),
	    SQLITE_OK);
	sqlite3_bind_text(s, 1, "width_l", -1, SQLITE_STATIC);
	assert_int_equal(sqlite3_step(s), SQLITE_ROW);
	assert_int_equal(sqlite3_column_int64(s, 0), id);
	assert_int_equal(sqlite3_column_int(s, 1), 1);	/* tick 4 is stage 1 */
	assert_double_equal(sqlite3_column_double(s, 2), 2.0, 0);
	assert_double_equal(sqlite3_column_double(s, 3), 40.0 + CH_WIDTH_L, 0);
	assert_int_equal(sqlite3_step(s), SQLITE_DONE);
	sqlite3_finalize(s);
	/* NaN is stored as NULL, not as a number */
	assert_int_equal(peer_int(db, "SELECT count(*) FROM raw_samples WHERE "
	    "value IS NULL"), 1);
	assert_int_equal(peer_int(db, "SELECT count(*) FROM raw_samples WHERE "
	    "value IS NULL AND channel = 'temp' AND t_s = 1.5"), 1);
	sqlite3_close(db);
}

static long long
visible_frames(sqlite3 *db)
{
	return peer_int(db, "SELECT count(*) FROM frame");
}

static void
test_commit_interval(void **state)
{
	struct fx *fx = *state;
	struct frame f;
	int64_t id;
	sqlite3 *db;
	int k = 0;

	open_ok(fx);
	id = begin_test(fx);
	db = peer(fx);
	for (; k <= 2; k++) {	/* t = 0, 0.25, 0.5 */
		make_frame(&f, 0.25 * k, k);
		assert_int_equal(store_frame(fx->st, id, k, 0, 0, &f), 0);
	}
	assert_int_equal(visible_frames(db), 0);
	make_frame(&f, 0.75, 3);
	assert_int_equal(store_frame(fx->st, id, k++, 0, 0, &f), 0);
	assert_int_equal(visible_frames(db), 0);
	make_frame(&f, 1.0, 4);	/* 1.0 - 0 >= 1 s: committed with this frame */
	assert_int_equal(store_frame(fx->st, id, k++, 0, 0, &f), 0);
	assert_int_equal(visible_frames(db), 5);
	assert_int_equal(peer_int(db, "SELECT count(*) FROM sample"), 5 * CH_COUNT);
	make_frame(&f, 1.25, 5);	/* starts the next transaction */
	assert_int_equal(store_frame(fx->st, id, k++, 0, 0, &f), 0);
	assert_int_equal(visible_frames(db), 5);
	assert_int_equal(store_flush(fx->st), 0);
	assert_int_equal(visible_frames(db), 6);
	assert_int_equal(store_flush(fx->st), 0);	/* nothing pending: no-op */
	/* any other write commits the pending frames first */
	make_frame(&f, 1.5, 6);
	assert_int_equal(store_frame(fx->st, id, k++, 0, 0, &f), 0);
	assert_int_equal(visible_frames(db), 6);
	assert_int_equal(store_event(fx->st, id, 1.5, "info", "state", "x"), 0);
	assert_int_equal(visible_frames(db), 7);
	/* a longer interval holds more */
	store_set_commit_interval(fx->st, 10.0);
	for (int i = 0; i < 20; i++, k++) {
		make_frame(&f, 2.0 + 0.25 * i, k);
		assert_int_equal(store_frame(fx->st, id, k, 0, 0, &f), 0);
	}
	assert_int_equal(visible_frames(db), 7);
	store_close(fx->st);	/* close flushes */
	fx->st = NULL;
	assert_int_equal(visible_frames(db), 27);
	sqlite3_close(db);
}

static void
test_frame_errors(void **state)
{
	struct fx *fx = *state;
	struct frame f;
	int64_t id;
	sqlite3 *db;
	int rc;

	open_ok(fx);
	id = begin_test(fx);
	make_frame(&f, 0, 0);
	assert_int_equal(store_frame(fx->st, id, 0, 0, 0, &f), 0);
	f.t = 0.5;
	rc = store_frame(fx->st, id, 0, 0, 0, &f);	/* same tick again */
	assert_int_equal(rc, FR_EDB);
	assert_non_null(strstr(store_errmsg(fx->st), "storing frame 0 of test 1"));
	assert_non_null(strstr(store_errmsg(fx->st), "UNIQUE constraint failed"));
	assert_non_null(strstr(store_errmsg(fx->st), fx->db));
	f.t = NAN;
	assert_int_equal(store_frame(fx->st, id, 1, 0, 0, &f), FR_EINVAL);
	assert_non_null(strstr(store_errmsg(fx->st), "frame 1 of test 1 has no time"));
	f.t = 0.75;	/* the transaction survived the failed frame */
	assert_int_equal(store_frame(fx->st, id, 1, 0, 0, &f), 0);
	assert_int_equal(store_frame(fx->st, 999, 2, 0, 0, &f), FR_EDB);
	assert_non_null(strstr(store_errmsg(fx->st), "FOREIGN KEY constraint failed"));
	assert_int_equal(store_flush(fx->st), 0);
	db = peer(fx);
	assert_int_equal(visible_frames(db), 2);
	assert_int_equal(peer_int(db, "SELECT count(*) FROM sample"), 2 * CH_COUNT);
	/* a frame is one row: a failed one leaves nothing behind */
	assert_int_equal(peer_int(db, "SELECT count(*) FROM frame WHERE test_id = 999"), 0);
	sqlite3_close(db);
}

static void
expect_open_fail(const char *path, int code, const char *want1, const char *want2)
{
	char err[FR_ERRLEN] = "";
	struct store *st = (struct store *)&err;	/* must be reset to NULL */
	int rc = store_open(&st, path, err, sizeof err);

	if (rc != code || strstr(err, want1) == NULL ||
	    (want2 != NULL && strstr(err, want2) == NULL))
		fail_msg("open '%s': got %d \"%s\", expected %d with \"%s\" \"%s\"",
		    path, rc, err, code, want1, want2 ? want2 : "");
	assert_null(st);
}

static void
write_file(const char *path, const char *text)
{
	FILE *f = fopen(path, "w");

	assert_non_null(f);
	for (int i = 0; i < 200; i++)
		fputs(text, f);
	assert_int_equal(fclose(f), 0);
}

static void
peer_exec(const char *path, const char *sql)
{
	sqlite3 *db = NULL;

	assert_int_equal(sqlite3_open(path, &db), SQLITE_OK);
	assert_int_equal(sqlite3_exec(db, sql, NULL, NULL, NULL), SQLITE_OK);
	sqlite3_close(db);
}

static void
test_bad_paths(void **state)
{
	struct fx *fx = *state;
	char p[128], want[400];

	snprintf(p, sizeof p, "%s/nodir/x.db", fx->dir);
	snprintf(want, sizeof want, "cannot open database '%s': directory "
	    "'%s/nodir' does not exist", p, fx->dir);
	expect_open_fail(p, FR_EIO, want, NULL);
	expect_open_fail("/etc/passwd/x.db", FR_EIO,
	    "database '/etc/passwd/x.db': cannot open: unable to open database file",
	    "Not a directory");
	expect_open_fail("/proc/fracrig-test.db", FR_EIO,
	    "database '/proc/fracrig-test.db': cannot open", NULL);
	snprintf(p, sizeof p, "%s/notes.txt", fx->dir);
	write_file(p, "this is a lab notebook, not a database\n");
	snprintf(want, sizeof want, "'%s' is not a fracrig database (file is not a "
	    "database)", p);
	expect_open_fail(p, FR_EDB, want, NULL);
	snprintf(p, sizeof p, "%s/newer.db", fx->dir);
	peer_exec(p, "PRAGMA user_version = 7");
	expect_open_fail(p, FR_EDB, "database schema version 7 is newer than this "
	    "fracrig (" NEWEST_SCHEMA_S ")", p);
	snprintf(p, sizeof p, "%s/other.db", fx->dir);
	peer_exec(p, "CREATE TABLE t(x)");
	expect_open_fail(p, FR_EDB, "is not a fracrig database (it has 1 tables", p);
	expect_open_fail("", FR_EINVAL, "no database path", NULL);
}

/* A shipped migration file, from the source tree (the test runs there). */
static char *
read_migration(const char *name)
{
	char path[512], rel[256];
	char *buf;
	FILE *f;
	long n;

	snprintf(rel, sizeof rel, "schema/%s", name);
	tc_src(rel, path, sizeof path);
	f = fopen(path, "rb");
	assert_non_null(f);
	assert_int_equal(fseek(f, 0, SEEK_END), 0);
	n = ftell(f);
	assert_true(n > 0);
	rewind(f);
	buf = malloc((size_t)n + 1);
	assert_non_null(buf);
	assert_int_equal(fread(buf, 1, (size_t)n, f), (size_t)n);
	buf[n] = '\0';
	fclose(f);
	return buf;
}

/* 005 widens stage's CHECK to allow 'failed'.  A database made by the
 * schema before it (001 + 002, user_version 2) is converted in place: its
 * rows are kept, the new status is accepted, other values still refused. */
static void
test_migrate_stage_failed(void **state)
{
	struct fx *fx = *state;
	struct store_stage g = { 0 }, *got = NULL;
	char *v1 = read_migration("001_init.sql"), *v2 = read_migration("002_outbox.sql");
	sqlite3 *db;
	size_t n = 0;

	/* the old schema, as a fracrig of version 2 left it */
	peer_exec(fx->db, v1);
	peer_exec(fx->db, v2);
	peer_exec(fx->db, "PRAGMA user_version = 2; "
	    "INSERT INTO test (id, uuid, status, started_at, recipe_text, config_text) "
	    "VALUES (1, 'u-1', 'completed', '2026-01-01T00:00:00Z', '[test]', '[rig]'); "
	    "INSERT INTO stage (test_id, idx, stress_target_Pa, t_start_s, status) "
	    "VALUES (1, 0, 3e6, 0.0, 'measured')");
	free(v1);
	free(v2);
	db = peer(fx);
	/* the defect: the old CHECK refuses a failed stage */
	assert_int_not_equal(sqlite3_exec(db, "INSERT INTO stage (test_id, idx, status) "
	    "VALUES (1, 1, 'failed')", NULL, NULL, NULL), SQLITE_OK);
	assert_non_null(strstr(sqlite3_errmsg(db), "CHECK constraint failed"));
	sqlite3_close(db);

	open_ok(fx);
	assert_int_equal(store_schema_version(fx->st), NEWEST_SCHEMA);
	g.test_id = 1;
	g.idx = 1;
	g.stress_target = 9e6;
	g.t_start = 100;
	g.t_at_stress = g.t_stable = NAN;
	g.t_end = 200;
	snprintf(g.status, sizeof g.status, "failed");
	assert_int_equal(store_stage_put(fx->st, &g), 0);
	assert_int_equal(store_stages_get(fx->st, 1, &got, &n), 0);
	assert_int_equal(n, 2);
	assert_string_equal(got[0].status, "measured");       /* kept */
	assert_true(got[0].stress_target == 3e6);
	assert_string_equal(got[1].status, "failed");
	free(got);
	store_close(fx->st);
	fx->st = NULL;

	db = peer(fx);
	assert_int_equal(peer_int(db, "PRAGMA user_version"), NEWEST_SCHEMA);
	assert_int_equal(peer_int(db, "SELECT count(*) FROM sqlite_schema WHERE name = 'stage_new'"), 0);
	/* the CHECK is still there for anything else */
	assert_int_not_equal(sqlite3_exec(db, "INSERT INTO stage (test_id, idx, status) "
	    "VALUES (1, 2, 'bogus')", NULL, NULL, NULL), SQLITE_OK);
	assert_int_equal(peer_int(db, "SELECT count(*) FROM stage"), 2);
	sqlite3_close(db);
}

static void
test_channel_mismatch(void **state)
{
	struct fx *fx = *state;

	open_ok(fx);
	store_close(fx->st);
	fx->st = NULL;
	peer_exec(fx->db, "UPDATE channel SET unit = 'kPa' WHERE id = 9");
	expect_open_fail(fx->db, FR_EDB, "channel 9 is 'dp' [kPa, pv] in the file but "
	    "'dp' [Pa, pv] in this fracrig", fx->db);
	peer_exec(fx->db, "UPDATE channel SET unit = 'Pa' WHERE id = 9; "
	    "INSERT INTO channel VALUES (40, 'future', 'm', 'pv', NULL)");
	expect_open_fail(fx->db, FR_EDB, "channel 40 'future' in the file is unknown",
	    NULL);
}

static void
test_last_empty(void **state)
{
	struct fx *fx = *state;
	struct store_test t;
	int64_t id = -5;

	open_ok(fx);
	assert_int_equal(store_test_last(fx->st, &id), FR_ENOTFOUND);
	assert_int_equal(id, -5);
	assert_non_null(strstr(store_errmsg(fx->st), "no tests"));
	assert_int_equal(store_test_get(fx->st, 3, &t), FR_ENOTFOUND);
	assert_non_null(strstr(store_errmsg(fx->st), "no test 3"));
	assert_int_equal(store_test_finish(fx->st, 3, "completed", NULL), FR_ENOTFOUND);
	assert_non_null(strstr(store_errmsg(fx->st), "finishing test 3: no such test"));
}

static void
test_status_check(void **state)
{
	struct fx *fx = *state;
	struct store_test t;
	int64_t id;
	sqlite3 *db;

	open_ok(fx);
	id = begin_test(fx);
	assert_int_equal(store_test_finish(fx->st, id, "done", "x"), FR_EDB);
	assert_non_null(strstr(store_errmsg(fx->st), "finishing test 1"));
	assert_non_null(strstr(store_errmsg(fx->st), "CHECK constraint failed"));
	assert_int_equal(store_test_get(fx->st, id, &t), 0);
	assert_string_equal(t.status, "running");
	store_test_clear(&t);
	db = peer(fx);
	assert_int_equal(sqlite3_exec(db, "UPDATE test SET status = 'paused'", NULL,
	    NULL, NULL), SQLITE_CONSTRAINT);
	sqlite3_close(db);
	assert_int_equal(store_event(fx->st, id, 0, "debug", "state", "x"), FR_EDB);
	assert_non_null(strstr(store_errmsg(fx->st), "storing an event"));
	assert_int_equal(store_test_finish(fx->st, id, "aborted", "operator"), 0);
}

/* The cursor gives the frames of store_frames_get one at a time, and the
 * span counts them; a subset of channels leaves the others NaN. */
static void
test_cursor(void **state)
{
	struct fx *fx = *state;
	struct store_cursor *c = NULL, *c2 = NULL;
	struct frame f, *all;
	size_t n;
	int64_t id, tick, nf = -1;
	double t0, t1;
	int k = 0;

	open_ok(fx);
	id = begin_test(fx);
	assert_int_equal(store_frames_span(fx->st, id, &nf, &t0, &t1), 0);
	assert_int_equal(nf, 0);
	assert_true(isnan(t0) && isnan(t1));
	for (int i = 0; i < 50; i++) {
		make_frame(&f, 0.5 * i, 100.0 * i);
		f.v[CH_DP] = i == 7 ? NAN : f.v[CH_DP];
		assert_int_equal(store_frame(fx->st, id, i, i / 10, 2, &f), 0);
	}
	assert_int_equal(store_flush(fx->st), 0);
	assert_int_equal(store_frames_span(fx->st, id, &nf, &t0, &t1), 0);
	assert_int_equal(nf, 50);
	assert_double_equal(t0, 0, 0);
	assert_double_equal(t1, 24.5, 0);
	assert_int_equal(store_frames_get(fx->st, id, 2.0, 20.0, &all, &n), 0);
	assert_int_equal(n, 37);
	assert_int_equal(store_frames_open(fx->st, id, 2.0, 20.0, STORE_ALL_CHANS, &c), 0);
	/* a second cursor at the same time gets its own statement */
	assert_int_equal(store_frames_open(fx->st, id, 2.0, 20.0, 1u << CH_DP, &c2), 0);
	while ((k < 40) && store_frames_next(c, &f, &tick) == 1) {
		struct frame g;

		assert_int_equal(tick, 4 + k);
		assert_memory_equal(&f.t, &all[k].t, sizeof f.t);
		for (int ch = 0; ch < CH_COUNT; ch++)
			if (isnan(all[k].v[ch]))
				assert_true(isnan(f.v[ch]));
			else
				assert_double_equal(f.v[ch], all[k].v[ch], 0);
		assert_int_equal(store_frames_next(c2, &g, NULL), 1);
		assert_double_equal(g.t, f.t, 0);
		assert_true(isnan(g.v[CH_STRESS]));
		if (tick == 7)
			assert_true(isnan(g.v[CH_DP]));
		else
			assert_double_equal(g.v[CH_DP], f.v[CH_DP], 0);
		k++;
	}
	assert_int_equal(k, 37);
	assert_int_equal(store_frames_next(c, &f, NULL), 0);	/* stays at the end */
	/* a cursor opened while a finished one is still open is independent of
	 * it: closing the old one must not reset the new one */
	struct store_cursor *c3 = NULL;
	assert_int_equal(store_frames_open(fx->st, id, 0.0, 1.0, STORE_ALL_CHANS, &c3), 0);
	store_frames_close(c);
	assert_int_equal(store_frames_next(c3, &f, &tick), 1);
	assert_int_equal(tick, 0);
	assert_int_equal(store_frames_next(c3, &f, &tick), 1);
	assert_int_equal(tick, 1);
	assert_int_equal(store_frames_next(c3, &f, &tick), 1);
	assert_int_equal(tick, 2);
	assert_int_equal(store_frames_next(c3, &f, NULL), 0);
	store_frames_close(c3);
	store_frames_close(c2);
	store_frames_close(NULL);
	free(all);
	assert_int_equal(store_frames_open(fx->st, id, 0, 1, 0, &c), FR_EINVAL);
	assert_null(c);
	/* writing works again once the cursors are closed */
	make_frame(&f, 30, 1);
	assert_int_equal(store_frame(fx->st, id, 60, 5, 2, &f), 0);
	assert_int_equal(store_flush(fx->st), 0);
}

/* store_frames_chunk: chunks by tick, t0 filtering, the next tick, and
 * reading between writes of another test (as the replay backend does). */
static void
test_frames_chunk(void **state)
{
	struct fx *fx = *state;
	struct frame f, buf[16];
	size_t n = 99, total = 0;
	int64_t id, other, next = -1;

	open_ok(fx);
	id = begin_test(fx);
	other = begin_test(fx);
	assert_int_equal(store_frames_chunk(fx->st, id, 0, -1e300, buf, 16, &n, &next), 0);
	assert_int_equal(n, 0);
	assert_int_equal(next, 0);
	for (int i = 0; i < 40; i++) {
		make_frame(&f, 0.5 * i, 100.0 * i);
		f.v[CH_DP] = i == 7 ? NAN : f.v[CH_DP];
		assert_int_equal(store_frame(fx->st, id, i, i / 10, 2, &f), 0);
	}
	assert_int_equal(store_flush(fx->st), 0);
	/* 40 frames by 16: 16, 16, 8; each chunk goes on after the last */
	for (int64_t tick = 0;;) {
		assert_int_equal(store_frames_chunk(fx->st, id, tick, -1e300, buf, 16, &n, &next), 0);
		for (size_t k = 0; k < n; k++) {
			int i = (int)(total + k);
			assert_double_equal(buf[k].t, 0.5 * i, 0);
			if (i == 7)
				assert_true(isnan(buf[k].v[CH_DP]));
			else
				assert_double_equal(buf[k].v[CH_DP], 100.0 * i + CH_DP, 0);
			assert_double_equal(buf[k].v[CH_STATUS], 100.0 * i + CH_STATUS, 0);
		}
		total += n;
		assert_int_equal(next, (int64_t)total);
		/* a write between two chunks, as a replay writes its new test */
		make_frame(&f, (double)total, 1);
		assert_int_equal(store_frame(fx->st, other, (int64_t)total, 0, 2, &f), 0);
		if (n < 16)
			break;
		tick = next;
	}
	assert_int_equal(total, 40);
	/* t0: the frames from that test time on (a restart's), by tick */
	assert_int_equal(store_frames_chunk(fx->st, id, 0, 10.25, buf, 16, &n, &next), 0);
	assert_int_equal(n, 16);
	assert_double_equal(buf[0].t, 10.5, 0);
	assert_int_equal(next, 21 + 16);
	assert_int_equal(store_frames_chunk(fx->st, id, next, 10.25, buf, 16, &n, &next), 0);
	assert_int_equal(n, 3);
	assert_double_equal(buf[2].t, 19.5, 0);
	assert_int_equal(next, 40);
	assert_int_equal(store_frames_chunk(fx->st, id, 0, 0, buf, 0, &n, &next), FR_EINVAL);
}

/* The bytes of a file, for building a database in an older layout from the
 * migrations as they were. */
static char *
slurp_src(const char *rel)
{
	char path[1024];
	FILE *fp;
	long len;
	char *buf;

	tc_src(rel, path, sizeof path);
	assert_non_null(fp = fopen(path, "rb"));
	assert_int_equal(fseek(fp, 0, SEEK_END), 0);
	assert_true((len = ftell(fp)) > 0);
	rewind(fp);
	assert_non_null(buf = malloc((size_t)len + 1));
	assert_int_equal(fread(buf, 1, (size_t)len, fp), (size_t)len);
	buf[len] = '\0';
	fclose(fp);
	return buf;
}

/* raw_samples in a canonical text: every value as the hex of its bits, so
 * that "identical" means the same doubles, not the same 15 digits. */
static char *
raw_dump(sqlite3 *db, size_t *rows)
{
	sqlite3_stmt *s = NULL;
	char *buf = NULL;
	size_t len = 0;
	FILE *fp = open_memstream(&buf, &len);

	assert_non_null(fp);
	*rows = 0;
	assert_int_equal(sqlite3_prepare_v2(db, "SELECT test_id, stage_index, t_s, "
	    "channel, value, typeof(value) FROM raw_samples", -1, &s, NULL), SQLITE_OK);
	while (sqlite3_step(s) == SQLITE_ROW) {
		double t = sqlite3_column_double(s, 2), v = sqlite3_column_double(s, 4);
		uint64_t tb, vb;

		memcpy(&tb, &t, sizeof tb);
		memcpy(&vb, &v, sizeof vb);
		fprintf(fp, "%lld %s %016llx %s %s %016llx\n",
		    (long long)sqlite3_column_int64(s, 0),
		    sqlite3_column_type(s, 1) == SQLITE_NULL ? "-" :
		    (const char *)sqlite3_column_text(s, 1), (unsigned long long)tb,
		    (const char *)sqlite3_column_text(s, 3),
		    (const char *)sqlite3_column_text(s, 5),
		    sqlite3_column_type(s, 4) == SQLITE_NULL ? 0ull : (unsigned long long)vb);
		(*rows)++;
	}
	sqlite3_finalize(s);
	fclose(fp);
	return buf;
}

/* A database of schema version 2 (one sample row per channel per tick),
 * written by a plain connection with the old migrations, opens as version
 * 4 with the same raw_samples, bit for bit, and the frames read back. */
static void
test_migrate_wide(void **state)
{
	struct fx *fx = *state;
	static const double odd[] = { 0.1, -1e-300, 1e300, 5e-324, 32768, -7,
	    2.2250738585072014e-308, 123456789012345.6, 3.141592653589793 };
	char *init = slurp_src("schema/001_init.sql");
	char *outbox = slurp_src("schema/002_outbox.sql");
	char *before, *after;
	size_t rows_before, rows_after, n;
	sqlite3_stmt *s = NULL;
	struct frame *f;
	sqlite3 *db;
	long long pages_before;

	assert_int_equal(sqlite3_open(fx->db, &db), SQLITE_OK);
	assert_int_equal(sqlite3_exec(db, "PRAGMA journal_mode = WAL", NULL, NULL, NULL),
	    SQLITE_OK);
	assert_int_equal(sqlite3_exec(db, init, NULL, NULL, NULL), SQLITE_OK);
	assert_int_equal(sqlite3_exec(db, outbox, NULL, NULL, NULL), SQLITE_OK);
	assert_int_equal(sqlite3_exec(db, "PRAGMA user_version = 2; BEGIN", NULL, NULL,
	    NULL), SQLITE_OK);
	for (int c = 0; c < CH_COUNT; c++) {
		char sql[256];
		const struct chan_info *ci = chan_info((enum chan)c);

		snprintf(sql, sizeof sql, "INSERT INTO channel VALUES (%d, '%s', '%s', "
		    "'%s', NULL)", c, ci->name, ci->unit, ci->kind == CHAN_SP ? "sp" : "pv");
		assert_int_equal(sqlite3_exec(db, sql, NULL, NULL, NULL), SQLITE_OK);
	}
	assert_int_equal(sqlite3_exec(db, "INSERT INTO test (id, uuid, status, "
	    "started_at, recipe_text, config_text) VALUES (1, 'u1', 'completed', "
	    "'2026-01-01T00:00:00Z', '', ''), (2, 'u2', 'aborted', "
	    "'2026-01-02T00:00:00Z', '', '')", NULL, NULL, NULL), SQLITE_OK);
	assert_int_equal(sqlite3_prepare_v2(db, "INSERT INTO frame VALUES (?1, ?2, ?3, "
	    "?4, 2)", -1, &s, NULL), SQLITE_OK);
	for (int t = 1; t <= 2; t++)
		for (int k = 0; k < 300; k++) {
			sqlite3_bind_int(s, 1, t);
			sqlite3_bind_int(s, 2, k);
			sqlite3_bind_double(s, 3, 0.1 * k);
			if (k < 20)
				sqlite3_bind_null(s, 4);	/* before the first stage */
			else
				sqlite3_bind_int(s, 4, k / 100);
			assert_int_equal(sqlite3_step(s), SQLITE_DONE);
			sqlite3_reset(s);
		}
	sqlite3_finalize(s);
	assert_int_equal(sqlite3_prepare_v2(db, "INSERT INTO sample VALUES (?1, ?2, ?3, ?4)",
	    -1, &s, NULL), SQLITE_OK);
	for (int t = 1; t <= 2; t++)
		for (int k = 0; k < 300; k++)
			for (int c = 0; c < CH_COUNT; c++) {
				sqlite3_bind_int(s, 1, t);
				sqlite3_bind_int(s, 2, k);
				sqlite3_bind_int(s, 3, c);
				if ((k + c) % 17 == 0)
					sqlite3_bind_null(s, 4);	/* a dropout */
				else if ((k + c) % 5 == 0)
					sqlite3_bind_double(s, 4, odd[(k + c) % 9]);
				else
					sqlite3_bind_double(s, 4, sin(k * 0.37 + c) * 1e5 / (c + 1));
				assert_int_equal(sqlite3_step(s), SQLITE_DONE);
				sqlite3_reset(s);
			}
	sqlite3_finalize(s);
	assert_int_equal(sqlite3_exec(db, "COMMIT", NULL, NULL, NULL), SQLITE_OK);
	before = raw_dump(db, &rows_before);
	assert_int_equal(rows_before, 2 * 300 * CH_COUNT);
	pages_before = peer_int(db, "PRAGMA page_count");
	sqlite3_close(db);

	open_ok(fx);
	assert_int_equal(store_schema_version(fx->st), NEWEST_SCHEMA);
	db = peer(fx);
	after = raw_dump(db, &rows_after);
	assert_int_equal(rows_after, rows_before);
	assert_string_equal(after, before);
	/* the old table's shape is still there, as a view */
	assert_int_equal(peer_int(db, "SELECT count(*) FROM sample WHERE test_id = 2"),
	    300 * CH_COUNT);
	assert_int_equal(peer_int(db, "SELECT count(*) FROM sample WHERE value IS NULL"),
	    peer_int(db, "SELECT count(*) FROM raw_samples WHERE value IS NULL"));
	assert_int_equal(peer_int(db, "SELECT count(*) FROM sqlite_schema WHERE "
	    "type = 'table' AND name = 'sample'"), 0);
	/* the VACUUM after the migration gave the freed pages back */
	assert_true(peer_int(db, "PRAGMA page_count") < pages_before * 2 / 3);
	assert_int_equal(peer_int(db, "PRAGMA freelist_count"), 0);
	sqlite3_close(db);
	/* and the store reads the migrated frames */
	assert_int_equal(store_frames_get(fx->st, 2, 1.0, 1.05, &f, &n), 0);
	assert_int_equal(n, 1);
	assert_double_equal(f[0].t, 0.1 * 10, 0);
	assert_double_equal(f[0].v[CH_STRESS], sin(10 * 0.37 + 1) * 1e5 / 2, 0);
	assert_true(isnan(f[0].v[CH_P_IN]));	/* (10 + 7) % 17 == 0: a dropout */
	free(f);
	/* the next test goes into the new layout */
	int64_t id = begin_test(fx);
	struct frame g;
	make_frame(&g, 0, 1);
	assert_int_equal(store_frame(fx->st, id, 0, 0, 0, &g), 0);
	assert_int_equal(store_flush(fx->st), 0);
	free(before);
	free(after);
	free(init);
	free(outbox);
}

static void
test_begin_requires_texts(void **state)
{
	struct fx *fx = *state;
	struct store_test t = { 0 };

	open_ok(fx);
	t.config_text = "[rig]\n";
	assert_int_equal(store_test_begin(fx->st, &t), FR_EINVAL);
	assert_non_null(strstr(store_errmsg(fx->st), "test has no recipe text"));
	t.recipe_text = "[test]\n";
	t.config_text = NULL;
	assert_int_equal(store_test_begin(fx->st, &t), FR_EINVAL);
	assert_non_null(strstr(store_errmsg(fx->st), "test has no config text"));
	assert_null(t.uuid);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_open_creates_schema, setup, teardown),
		cmocka_unit_test_setup_teardown(test_reopen_idempotent, setup, teardown),
		cmocka_unit_test_setup_teardown(test_round_trip, setup, teardown),
		cmocka_unit_test_setup_teardown(test_readers_many, setup, teardown),
		cmocka_unit_test_setup_teardown(test_raw_samples_view, setup, teardown),
		cmocka_unit_test_setup_teardown(test_commit_interval, setup, teardown),
		cmocka_unit_test_setup_teardown(test_frame_errors, setup, teardown),
		cmocka_unit_test_setup_teardown(test_bad_paths, setup, teardown),
		cmocka_unit_test_setup_teardown(test_channel_mismatch, setup, teardown),
		cmocka_unit_test_setup_teardown(test_last_empty, setup, teardown),
		cmocka_unit_test_setup_teardown(test_status_check, setup, teardown),
		cmocka_unit_test_setup_teardown(test_begin_requires_texts, setup, teardown),
		cmocka_unit_test_setup_teardown(test_migrate_stage_failed, setup, teardown),
		cmocka_unit_test_setup_teardown(test_cursor, setup, teardown),
		cmocka_unit_test_setup_teardown(test_frames_chunk, setup, teardown),
		cmocka_unit_test_setup_teardown(test_migrate_wide, setup, teardown),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
