/* test_upload.c -- the sender's rules that need no server: backoff and
 * Retry-After, the token file's mode, URL schemes, and the outbox's
 * all-or-nothing enqueue (tests/integration/test_upload.py talks to a real
 * server). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "upload.h"
#include "store.h"
#include "err.h"
#include "tc.h"

struct fx {
	char dir[256], db[300], tok[300];
	struct store *st;
	int64_t id;
};

static int
setup(void **state)
{
	struct fx *fx = calloc(1, sizeof *fx);
	struct store_test t = { 0 };
	char err[FR_ERRLEN];

	assert_non_null(fx);
	assert_int_equal(tc_tmpdir(fx->dir, sizeof fx->dir, "upload"), 0);
	snprintf(fx->db, sizeof fx->db, "%s/u.db", fx->dir);
	snprintf(fx->tok, sizeof fx->tok, "%s/token", fx->dir);
	assert_int_equal(tc_write(fx->tok, "tok-123\n"), 0);
	assert_int_equal(store_open(&fx->st, fx->db, err, sizeof err), 0);
	t.name = "u";
	t.recipe_text = "[test]\n";
	t.config_text = "[rig]\n";
	assert_int_equal(store_test_begin(fx->st, &t), 0);
	fx->id = t.id;
	free(t.uuid);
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
test_backoff(void **state)
{
	(void)state;
	assert_true(upload_backoff(1, NAN) == 1.0);
	assert_true(upload_backoff(2, NAN) == 2.0);
	assert_true(upload_backoff(5, NAN) == 16.0);
	assert_true(upload_backoff(13, NAN) == UPLOAD_BACKOFF_MAX);   /* 4096 s capped */
	assert_true(upload_backoff(1000, NAN) == UPLOAD_BACKOFF_MAX);
	assert_true(upload_backoff(0, NAN) == 1.0);
	/* Retry-After wins, either way, capped at a day */
	assert_true(upload_backoff(1, 30.0) == 30.0);
	assert_true(upload_backoff(10, 2.0) == 2.0);
	assert_true(upload_backoff(1, 1e9) == UPLOAD_RETRY_AFTER_MAX);
}

static void
test_token_mode(void **state)
{
	struct fx *fx = *state;
	struct upload_conf c = { "http://127.0.0.1:9/r", fx->tok, NULL, 1.0 };
	struct uploader *u = NULL;
	char err[FR_ERRLEN] = "";

	assert_int_equal(chmod(fx->tok, 0644), 0);
	assert_int_equal(upload_new(&u, &c, err, sizeof err), FR_EINVAL);
	assert_null(u);
	assert_non_null(strstr(err, "has mode 0644: expected 0600"));
	assert_non_null(strstr(err, fx->tok));
	assert_null(strstr(err, "tok-123"));          /* the token is never shown */

	assert_int_equal(chmod(fx->tok, 0640), 0);
	assert_int_equal(upload_new(&u, &c, err, sizeof err), FR_EINVAL);

	assert_int_equal(chmod(fx->tok, 0600), 0);
	assert_int_equal(upload_new(&u, &c, err, sizeof err), 0);
	assert_non_null(u);
	upload_free(u);
	upload_free(NULL);

	c.token_file = "/nonexistent/token";
	assert_int_equal(upload_new(&u, &c, err, sizeof err), FR_EIO);
	assert_non_null(strstr(err, "token_file '/nonexistent/token'"));
}

static void
test_url_scheme(void **state)
{
	struct upload_conf c = { "ftp://lims/reports", NULL, NULL, 1.0 };
	struct uploader *u = NULL;
	char err[FR_ERRLEN] = "";

	(void)state;
	assert_int_equal(upload_new(&u, &c, err, sizeof err), FR_EINVAL);
	assert_non_null(strstr(err, "url 'ftp://lims/reports': expected an http:// or https:// URL"));
}

/* A refused connection is a retry, not a permanent failure. */
static void
test_connection_refused(void **state)
{
	struct upload_conf c = { "http://127.0.0.1:9/r", NULL, NULL, 2.0 };
	struct uploader *u = NULL;
	struct upload_attempt a;
	char err[FR_ERRLEN];

	(void)state;
	assert_int_equal(upload_new(&u, &c, err, sizeof err), 0);
	assert_int_equal(upload_post(u, "k-v1", "{}", &a), 0);
	assert_int_equal(a.verdict, UPLOAD_RETRY);
	assert_int_equal(a.http_status, 0);
	assert_non_null(strstr(a.error, "127.0.0.1:9"));
	upload_free(u);
}

/* Credentials in a URL never reach a message: user info and every query
 * value (and a fragment) become ***; the rest stays readable. */
static void
test_redact(void **state)
{
	static const char *const cases[][2] = {
		{ "https://lims.lab/r", "https://lims.lab/r" },
		{ "http://alice:pw@127.0.0.1:8080/r", "http://***@127.0.0.1:8080/r" },
		{ "https://h/r?api_key=K1&lab=3", "https://h/r?api_key=***&lab=***" },
		{ "https://u@h/r?token=T;x=y#frag", "https://***@h/r?token=***;x=***#***" },
		{ "https://h/a@b?x", "https://h/a@b?x" },       /* '@' in the path: no user info */
		{ "https://a:b@c@h/", "https://***@h/" },
		{ "http://h/?k==v", "http://h/?k=***" },
	};
	char out[128];

	(void)state;
	for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		upload_redact_url(cases[i][0], out, sizeof out);
		assert_string_equal(out, cases[i][1]);
	}
	upload_redact_url("https://u:p@h/?token=abcdefghijkl", out, 12);
	assert_null(strstr(out, "p@"));
	assert_int_equal(strlen(out), 11);
}

/* The token goes to the configured origin only, and never in clear text
 * beyond loopback. */
static void
test_token_allowed(void **state)
{
	(void)state;
	assert_true(upload_token_allowed("https://lims.lab/a", "https://lims.lab/r"));
	assert_true(upload_token_allowed("https://LIMS.lab:443/x", "https://lims.lab/r"));
	assert_false(upload_token_allowed("https://lims.lab:8443/r", "https://lims.lab/r"));
	assert_false(upload_token_allowed("https://evil.example/r", "https://lims.lab/r"));
	assert_false(upload_token_allowed("http://lims.lab/r", "https://lims.lab/r"));
	assert_false(upload_token_allowed("http://lims.lab/r", "http://lims.lab/r"));
	assert_true(upload_token_allowed("http://127.0.0.1:8080/x", "http://127.0.0.1:8080/r"));
	assert_true(upload_token_allowed("http://[::1]:80/x", "http://[::1]/r"));
	assert_false(upload_token_allowed("http://127.0.0.1:8081/x", "http://127.0.0.1:8080/r"));
	assert_false(upload_token_allowed("https://lims.lab/r", ""));
	assert_false(upload_token_allowed("not a url", "https://lims.lab/r"));
}

static int
build_ok(void *ctx, struct store *st, int64_t id, char **payload)
{
	struct store_test t = { 0 };

	(void)ctx;
	/* inside the transaction the test already reads as finished */
	assert_int_equal(store_test_get(st, id, &t), 0);
	assert_string_equal(t.status, "completed");
	store_test_clear(&t);
	*payload = strdup("{\"report_version\":1}");
	return *payload != NULL ? 0 : FR_ENOMEM;
}

static int
build_fail(void *ctx, struct store *st, int64_t id, char **payload)
{
	(void)ctx;
	(void)st;
	(void)id;
	*payload = NULL;
	return FR_EIO;
}

static void
test_enqueue_atomic(void **state)
{
	struct fx *fx = *state;
	struct store_outbox *v = NULL, o;
	struct store_test t = { 0 };
	size_t n = 0;

	/* a failing build rolls the finish back too */
	assert_int_equal(store_test_finish_enqueue(fx->st, fx->id, "completed", NULL,
						   build_fail, NULL), FR_EIO);
	assert_int_equal(store_test_get(fx->st, fx->id, &t), 0);
	assert_string_equal(t.status, "running");
	store_test_clear(&t);
	assert_int_equal(store_outbox_list(fx->st, STORE_OUTBOX_ALL, 0, &v, &n), 0);
	assert_int_equal(n, 0);
	store_outbox_free(v, n);

	assert_int_equal(store_test_finish_enqueue(fx->st, fx->id, "completed", NULL,
						   build_ok, NULL), 0);
	assert_int_equal(store_test_get(fx->st, fx->id, &t), 0);
	assert_string_equal(t.status, "completed");
	assert_int_equal(store_outbox_list(fx->st, STORE_OUTBOX_DUE, 1e12, &v, &n), 0);
	assert_int_equal(n, 1);
	assert_int_equal(v[0].result_version, 1);
	assert_string_equal(v[0].status, "pending");
	assert_string_equal(v[0].payload, "{\"report_version\":1}");
	assert_non_null(strstr(v[0].key, t.uuid));
	assert_non_null(strstr(v[0].key, "-v1"));

	/* a retry later: not due now */
	v[0].attempts = 1;
	v[0].next_attempt = 2e12;
	snprintf(v[0].last_error, sizeof v[0].last_error, "HTTP 503");
	assert_int_equal(store_outbox_update(fx->st, &v[0]), 0);
	store_outbox_free(v, n);
	assert_int_equal(store_outbox_list(fx->st, STORE_OUTBOX_DUE, 1e12, &v, &n), 0);
	assert_int_equal(n, 0);
	store_outbox_free(v, n);

	/* a re-reduction's report: the next version, its own key */
	assert_int_equal(store_outbox_add(fx->st, fx->id, "{}", &o), 0);
	assert_int_equal(o.result_version, 2);
	assert_non_null(strstr(o.key, "-v2"));
	assert_int_equal(store_outbox_add(fx->st, 999, "{}", &o), FR_ENOTFOUND);
	assert_non_null(strstr(store_errmsg(fx->st), "test 999: no such test"));
	store_test_clear(&t);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_backoff),
		cmocka_unit_test_setup_teardown(test_token_mode, setup, teardown),
		cmocka_unit_test(test_url_scheme),
		cmocka_unit_test(test_connection_refused),
		cmocka_unit_test(test_redact),
		cmocka_unit_test(test_token_allowed),
		cmocka_unit_test_setup_teardown(test_enqueue_atomic, setup, teardown),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
