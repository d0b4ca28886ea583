/* test_fracrigd_cmd.c -- the daemon's socket commands (fracrigd_cmd.c),
 * called as the control socket calls them, on a daemon of the shipped rig
 * config (the simulator, virtual clock) over a private SQLite file: each
 * answer's JSON, from an idle rig through a test started from its text,
 * paused, resumed, run to its end and reported, and a second test aborted.
 * The socket's own framing is test_control.c's; the wire is
 * integration/daemon's. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>
#undef run_test    /* cmocka's old macro; run.h has a function of that name */
#include "err.h"
#include "fracrigd.h"
#include "log.h"
#include "seq.h"
#include "tc.h"
#include "tc_assert.h"
#include "tc_store.h"

struct fx {
	struct tc_db db;
	struct dmn   g;
	char         sock[340];
};

static int
setup(void **state)
{
	struct fx *fx = calloc(1, sizeof *fx);
	char path[512], err[FR_ERRLEN] = "";

	assert_non_null(fx);
	log_init("test_fracrigd_cmd", LOG_WARNING);
	tc_db_open(&fx->db, "dmn-cmd");
	if (rigconf_load(&fx->g.c, tc_src("etc/fracrig.conf", path, sizeof path), err, sizeof err) < 0)
		fail_msg("%s", err);
	assert_int_equal(fx->g.c.clock, CLOCK_VIRTUAL);
	snprintf(fx->g.c.db_path, sizeof fx->g.c.db_path, "%s", fx->db.path);
	snprintf(fx->g.c.report_dir, sizeof fx->g.c.report_dir, "%s/reports", fx->db.dir);
	fx->g.c.upload_url[0] = '\0';
	fx->g.st = fx->db.st;
	snprintf(fx->sock, sizeof fx->sock, "%s/s.sock", fx->db.dir);
	assert_int_equal(ctl_open(&fx->g.ctl, fx->sock, dmn_handle, &fx->g, err, sizeof err), 0);
	*state = fx;
	return 0;
}

static int
teardown(void **state)
{
	struct fx *fx = *state;

	dmn_stop_test(&fx->g, NULL, "teardown");
	ctl_close(fx->g.ctl);
	rigconf_clear(&fx->g.c);
	tc_db_close(&fx->db);
	free(fx);
	return 0;
}

/* One command: its answer (the caller decrefs). */
static json_t *
ask(struct fx *fx, const char *cmd, const char *fmt, ...)
{
	json_t *req = NULL, *ans;
	json_error_t je;
	va_list ap;

	va_start(ap, fmt);
	req = fmt != NULL ? json_vpack_ex(&je, 0, fmt, ap) : json_object();
	va_end(ap);
	assert_non_null(req);
	json_object_set_new(req, "cmd", json_string(cmd));
	ans = dmn_handle(&fx->g, fx->g.ctl, 0, cmd, req);
	json_decref(req);
	return ans;
}

static int
ok(const json_t *j)
{
	return json_is_true(json_object_get(j, "ok"));
}

static const char *
str(const json_t *j, const char *key)
{
	return json_string_value(json_object_get(j, key));
}

static json_int_t
num(const json_t *j, const char *key)
{
	return json_integer_value(json_object_get(j, key));
}

/* A good answer, or the failure says why not. */
static void
want_ok(const json_t *j)
{
	if (!ok(j))
		fail_msg("answer not ok: %s", j != NULL ? str(j, "error") : "(none)");
}

/* An error answer: ok false, and the message has piece. */
static void
refused(json_t *j, const char *piece)
{
	assert_non_null(j);
	assert_false(ok(j));
	tc_has_all(piece, str(j, "error"), piece, NULL);
	json_decref(j);
}

static void
test_idle(void **state)
{
	struct fx *fx = *state;
	json_t *j;

	j = ask(fx, "status", NULL);
	want_ok(j);
	assert_string_equal(str(j, "state"), "idle");
	assert_true(json_is_null(json_object_get(j, "test")));
	assert_string_equal(str(j, "rig"), fx->g.c.name);
	assert_string_equal(str(j, "database"), fx->db.path);
	assert_null(json_object_get(j, "delivery"));   /* no [upload] */
	json_decref(j);
	j = ask(fx, "tests", NULL);
	want_ok(j);
	assert_int_equal(json_array_size(json_object_get(j, "tests")), 0);
	json_decref(j);
	refused(ask(fx, "report", NULL), "report: no tests in the database");
	refused(ask(fx, "pause", NULL), "pause: no test is running");
	refused(ask(fx, "resume", NULL), "resume: no test is running");
	refused(ask(fx, "abort", NULL), "abort: no test is running");
	refused(ask(fx, "start", "{s:s}", "recipe", "/etc/passwd"),
		"start: needs \"text\": the recipe's text");
	j = ask(fx, "start", "{s:s, s:s}", "recipe", "bad.ini", "text", "[test]\nname\n");
	assert_true(json_is_true(json_object_get(j, "input")));  /* bad input: exit 2 */
	refused(j, "bad.ini:2:");
	/* No such command: control.c answers it, listing the table. */
	assert_null(ask(fx, "teleport", NULL));
}

/* A test from its text to its report, through every command. */
static void
test_a_test(void **state)
{
	struct fx *fx = *state;
	json_t *j, *t, *rep, *res;
	struct store_result *r;
	json_int_t id;
	long ticks = 0;
	size_t nr;

	j = ask(fx, "start", "{s:s, s:s}", "recipe", "cmd\x01.ini", "text", tc_recipe_short);
	want_ok(j);
	id = num(j, "test");
	assert_true(id >= 1);
	assert_string_equal(str(j, "name"), "short");
	assert_int_equal(num(j, "n_stages"), 2);
	json_decref(j);
	assert_true(fx->g.running);
	j = ask(fx, "start", "{s:s}", "text", tc_recipe_short);
	assert_null(json_object_get(j, "input"));      /* the rig's state, not the input */
	refused(j, "is running (abort it first)");
	for (int i = 0; i < 10; i++)
		dmn_tick(&fx->g);
	j = ask(fx, "status", NULL);
	want_ok(j);
	assert_int_equal(json_integer_value(json_object_get(json_object_get(j, "test"), "id")), id);
	assert_int_equal(num(j, "stage"), 1);
	assert_int_equal(num(j, "n_stages"), 2);
	assert_int_equal(num(j, "tick"), 10);
	assert_true(json_real_value(json_object_get(j, "t_s")) == 10.0);
	assert_false(json_is_true(json_object_get(j, "paused")));
	assert_true(json_is_object(json_object_get(j, "frame")));
	assert_string_equal(str(j, "state"), "prepare");
	json_decref(j);
	refused(ask(fx, "pause", NULL), "pause: cannot pause in state prepare");
	/* On to the first ramp, where a pause is taken. */
	for (int i = 0; seq_state(fx->g.x.q) == SEQ_PREPARE && i < 3600; i++)
		dmn_tick(&fx->g);
	j = ask(fx, "pause", NULL);
	want_ok(j);
	assert_int_equal(num(j, "test"), id);
	assert_string_equal(str(j, "state"), "paused");
	json_decref(j);
	j = ask(fx, "resume", NULL);
	want_ok(j);
	assert_string_not_equal(str(j, "state"), "paused");
	json_decref(j);
	/* To its end: 2 stages of 3 min and their ramps, well under 2 h. */
	while (fx->g.running && ticks++ < 7200)
		dmn_tick(&fx->g);
	assert_false(fx->g.running);
	j = ask(fx, "tests", NULL);
	want_ok(j);
	assert_int_equal(json_array_size(json_object_get(j, "tests")), 1);
	t = json_array_get(json_object_get(j, "tests"), 0);
	assert_int_equal(num(t, "id"), id);
	assert_string_equal(str(t, "status"), "completed");
	assert_string_equal(str(t, "name"), "short");
	assert_true(num(t, "ticks") > 360);
	json_decref(j);
	/* The report, by id and as "last": its two stages' results. */
	j = ask(fx, "report", "{s:I}", "test", id);
	want_ok(j);
	assert_int_equal(num(j, "test"), id);
	rep = json_object_get(j, "report");
	assert_true(json_is_object(rep));
	res = json_object_get(rep, "stages");
	assert_int_equal(json_array_size(res), 2);
	assert_int_equal(store_results_get(fx->g.st, id, &r, &nr), 0);
	assert_int_equal(nr, 2);
	for (size_t k = 0; k < 2; k++) {
		const json_t *sj = json_array_get(res, k);
		assert_int_equal(num(sj, "index"), r[k].stage_idx);
		/* the stored result, in the report's unit (1 m3 = 1e14 um2.cm) */
		tc_rel(json_number_value(json_object_get(sj, "conductivity_um2cm")),
		       r[k].conductivity * 1e14, 1e-9);
		tc_rel(json_number_value(json_object_get(sj, "closure_stress_MPa")),
		       k == 0 ? 3.0 : 9.0, 0.02);
	}
	free(r);
	json_decref(j);
	j = ask(fx, "report", "{s:s, s:s}", "test", "last", "format", "csv");
	want_ok(j);
	assert_int_equal(num(j, "test"), id);
	assert_non_null(strstr(str(j, "report"), "conductivity"));
	json_decref(j);
	refused(ask(fx, "report", "{s:s}", "format", "xml"), "report: format 'xml': expected one of csv, json, html or samples-csv");
	refused(ask(fx, "report", "{s:f}", "test", 1.5), "\"test\" must be a test id or \"last\"");
	refused(ask(fx, "report", "{s:I}", "test", id + 7), "");
	/* A second test, aborted by the operator. */
	j = ask(fx, "start", "{s:s}", "text", tc_recipe_short);
	want_ok(j);
	assert_int_equal(num(j, "test"), id + 1);
	json_decref(j);
	dmn_tick(&fx->g);
	j = ask(fx, "abort", NULL);
	want_ok(j);
	assert_int_equal(num(j, "test"), id + 1);
	assert_string_equal(str(j, "status"), "aborted");
	json_decref(j);
	assert_false(fx->g.running);
	j = ask(fx, "tests", NULL);
	t = json_array_get(json_object_get(j, "tests"), 1);
	assert_int_equal(num(t, "id"), id + 1);
	assert_string_equal(str(t, "status"), "aborted");
	json_decref(j);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_idle, setup, teardown),
		cmocka_unit_test_setup_teardown(test_a_test, setup, teardown),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
