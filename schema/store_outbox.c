/* store_outbox.c -- the outbox of store.h: reports waiting for the lab's
 * server, enqueued in the transaction that completes their test.
 *
 * These statements run a few times per test, not per tick, so they are
 * prepared on use rather than kept in the store's prepared-statement table. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <sqlite3.h>
#include "err.h"
#include "store.h"
#include "store_int.h"

#define OUTBOX_COLS "id, test_id, result_version, idempotency_key, payload, " \
	"created_at, status, attempts, next_attempt_s, http_status, last_error"

static void
iso_now(char *buf, size_t len)
{
	time_t t = time(NULL);
	struct tm tm;

	gmtime_r(&t, &tm);
	strftime(buf, len, "%Y-%m-%dT%H:%M:%SZ", &tm);
}

static int
prep(struct store *st, const char *sql, sqlite3_stmt **s, const char *what)
{
	int rc = sqlite3_prepare_v2(st->db, sql, -1, s, NULL);

	return rc == SQLITE_OK ? 0 : store__db_fail(st, rc, what);
}

/* Inserts the row (inside the caller's transaction).  The version is one
 * more than the test's newest; the key is the test's uuid and the version. */
static int
insert(struct store *st, int64_t test_id, const char *payload, struct store_outbox *o)
{
	static const char sql[] =
		"INSERT INTO outbox (test_id, result_version, idempotency_key, payload, "
		"created_at) SELECT t.id, v.n, t.uuid || '-v' || v.n, ?2, ?3 FROM test t, "
		"(SELECT coalesce(max(result_version), 0) + 1 AS n FROM outbox "
		"WHERE test_id = ?1) v WHERE t.id = ?1 RETURNING id, result_version, "
		"idempotency_key";
	sqlite3_stmt *s = NULL;
	char now[32];
	int rc;

	if ((rc = prep(st, sql, &s, "enqueueing a report")) != 0)
		return rc;
	iso_now(now, sizeof now);
	sqlite3_bind_int64(s, 1, test_id);
	sqlite3_bind_text(s, 2, payload, -1, SQLITE_STATIC);
	sqlite3_bind_text(s, 3, now, -1, SQLITE_STATIC);
	rc = sqlite3_step(s);
	if (rc == SQLITE_DONE) {
		store__set_err(st, "database '%s': enqueueing a report of test %lld: no such test",
		    st->path, (long long)test_id);
		rc = FR_ENOTFOUND;
	} else if (rc != SQLITE_ROW) {
		rc = store__db_fail(st, rc, "enqueueing a report");
	} else {
		if (o != NULL) {
			memset(o, 0, sizeof *o);
			o->id = sqlite3_column_int64(s, 0);
			o->test_id = test_id;
			o->result_version = sqlite3_column_int(s, 1);
			snprintf(o->key, sizeof o->key, "%s", sqlite3_column_text(s, 2));
			snprintf(o->created_at, sizeof o->created_at, "%s", now);
			snprintf(o->status, sizeof o->status, "pending");
		}
		rc = sqlite3_step(s) == SQLITE_DONE ? 0 : store__db_fail(st, rc, "enqueueing a report");
	}
	sqlite3_finalize(s);
	return rc;
}

static int
finish_row(struct store *st, int64_t test_id, const char *status, const char *reason)
{
	sqlite3_stmt *s = st->stmt[S_TEST_FIN];
	char now[32];
	int rc;

	iso_now(now, sizeof now);
	sqlite3_bind_int64(s, 1, test_id);
	sqlite3_bind_text(s, 2, status, -1, SQLITE_TRANSIENT);
	if (reason != NULL)
		sqlite3_bind_text(s, 3, reason, -1, SQLITE_TRANSIENT);
	else
		sqlite3_bind_null(s, 3);
	sqlite3_bind_text(s, 4, now, -1, SQLITE_TRANSIENT);
	rc = sqlite3_step(s);
	sqlite3_reset(s);
	sqlite3_clear_bindings(s);
	if (rc != SQLITE_DONE)
		return store__db_fail(st, rc, "finishing a test");
	if (sqlite3_changes(st->db) == 0) {
		store__set_err(st, "database '%s': finishing test %lld: no such test",
		    st->path, (long long)test_id);
		return FR_ENOTFOUND;
	}
	return 0;
}

int
store_test_finish_enqueue(struct store *st, int64_t test_id, const char *status,
			  const char *reason, store_payload_fn build, void *ctx)
{
	char *payload = NULL;
	int rc;

	if (st == NULL || status == NULL || build == NULL)
		return FR_EINVAL;
	if ((rc = store_flush(st)) != 0)
		return rc;
	if ((rc = sqlite3_exec(st->db, "BEGIN IMMEDIATE", NULL, NULL, NULL)) != SQLITE_OK)
		return store__db_fail(st, rc, "finishing a test");
	if ((rc = finish_row(st, test_id, status, reason)) != 0)
		goto fail;
	if ((rc = build(ctx, st, test_id, &payload)) != 0) {
		if (store_errmsg(st)[0] == '\0')
			store__set_err(st, "database '%s': test %lld: building the report "
			    "to enqueue failed (%s)", st->path, (long long)test_id, fr_strerror(rc));
		goto fail;
	}
	if ((rc = insert(st, test_id, payload, NULL)) != 0)
		goto fail;
	if ((rc = sqlite3_exec(st->db, "COMMIT", NULL, NULL, NULL)) != SQLITE_OK) {
		rc = store__db_fail(st, rc, "finishing a test");
		goto fail;
	}
	free(payload);
	return 0;
fail:
	free(payload);
	if (!sqlite3_get_autocommit(st->db))
		sqlite3_exec(st->db, "ROLLBACK", NULL, NULL, NULL);
	return rc;
}

int
store_outbox_add(struct store *st, int64_t test_id, const char *payload,
		 struct store_outbox *out)
{
	int rc;

	if (st == NULL || payload == NULL)
		return FR_EINVAL;
	if ((rc = store_flush(st)) != 0)
		return rc;
	if ((rc = sqlite3_exec(st->db, "BEGIN IMMEDIATE", NULL, NULL, NULL)) != SQLITE_OK)
		return store__db_fail(st, rc, "enqueueing a report");
	if ((rc = insert(st, test_id, payload, out)) != 0) {
		sqlite3_exec(st->db, "ROLLBACK", NULL, NULL, NULL);
		return rc;
	}
	if ((rc = sqlite3_exec(st->db, "COMMIT", NULL, NULL, NULL)) != SQLITE_OK) {
		rc = store__db_fail(st, rc, "enqueueing a report");
		sqlite3_exec(st->db, "ROLLBACK", NULL, NULL, NULL);
		return rc;
	}
	return 0;
}

static void
copy_col(sqlite3_stmt *s, int i, char *dst, size_t len)
{
	const unsigned char *v = sqlite3_column_text(s, i);

	snprintf(dst, len, "%s", v != NULL ? (const char *)v : "");
}

static int
row(sqlite3_stmt *s, struct store_outbox *o)
{
	const unsigned char *p = sqlite3_column_text(s, 4);

	memset(o, 0, sizeof *o);
	o->id = sqlite3_column_int64(s, 0);
	o->test_id = sqlite3_column_int64(s, 1);
	o->result_version = sqlite3_column_int(s, 2);
	copy_col(s, 3, o->key, sizeof o->key);
	if ((o->payload = strdup(p != NULL ? (const char *)p : "")) == NULL)
		return FR_ENOMEM;
	copy_col(s, 5, o->created_at, sizeof o->created_at);
	copy_col(s, 6, o->status, sizeof o->status);
	o->attempts = sqlite3_column_int(s, 7);
	o->next_attempt = sqlite3_column_double(s, 8);
	o->http_status = sqlite3_column_int(s, 9);
	copy_col(s, 10, o->last_error, sizeof o->last_error);
	return 0;
}

int
store_outbox_list(struct store *st, int which, double now,
		  struct store_outbox **out, size_t *n)
{
	static const char *const sql[] = {
		[STORE_OUTBOX_ALL] = "SELECT " OUTBOX_COLS " FROM outbox ORDER BY id",
		[STORE_OUTBOX_DUE] = "SELECT " OUTBOX_COLS " FROM outbox WHERE status = "
		    "'pending' AND next_attempt_s <= ?1 ORDER BY id",
		[STORE_OUTBOX_PENDING] = "SELECT " OUTBOX_COLS " FROM outbox WHERE "
		    "status = 'pending' ORDER BY id",
	};
	struct store_outbox *v = NULL, *g;
	sqlite3_stmt *s = NULL;
	size_t k = 0, cap = 0;
	int rc;

	if (st == NULL || out == NULL || n == NULL || which < 0 || which > STORE_OUTBOX_PENDING)
		return FR_EINVAL;
	*out = NULL;
	*n = 0;
	if ((rc = prep(st, sql[which], &s, "reading the outbox")) != 0)
		return rc;
	if (which == STORE_OUTBOX_DUE)
		sqlite3_bind_double(s, 1, now);
	while ((rc = sqlite3_step(s)) == SQLITE_ROW) {
		if (k == cap) {
			cap = cap ? cap * 2 : 8;
			if ((g = realloc(v, cap * sizeof *v)) == NULL) {
				rc = FR_ENOMEM;
				goto fail;
			}
			v = g;
		}
		if (row(s, &v[k]) != 0) {
			rc = FR_ENOMEM;
			goto fail;
		}
		k++;
	}
	if (rc != SQLITE_DONE) {
		rc = store__db_fail(st, rc, "reading the outbox");
		goto fail;
	}
	sqlite3_finalize(s);
	*out = v;
	*n = k;
	return 0;
fail:
	if (rc == FR_ENOMEM)
		store__set_err(st, "database '%s': reading the outbox: out of memory", st->path);
	sqlite3_finalize(s);
	store_outbox_free(v, k);
	return rc;
}

int
store_outbox_update(struct store *st, const struct store_outbox *o)
{
	static const char sql[] =
		"UPDATE outbox SET status = ?2, attempts = ?3, next_attempt_s = ?4, "
		"http_status = nullif(?5, 0), last_error = nullif(?6, ''), delivered_at = "
		"CASE WHEN ?2 = 'delivered' THEN ?7 ELSE delivered_at END WHERE id = ?1";
	sqlite3_stmt *s = NULL;
	char now[32];
	int rc;

	if (st == NULL || o == NULL)
		return FR_EINVAL;
	if ((rc = store_flush(st)) != 0 ||
	    (rc = prep(st, sql, &s, "updating the outbox")) != 0)
		return rc;
	iso_now(now, sizeof now);
	sqlite3_bind_int64(s, 1, o->id);
	sqlite3_bind_text(s, 2, o->status, -1, SQLITE_STATIC);
	sqlite3_bind_int(s, 3, o->attempts);
	sqlite3_bind_double(s, 4, o->next_attempt);
	sqlite3_bind_int(s, 5, o->http_status);
	sqlite3_bind_text(s, 6, o->last_error, -1, SQLITE_STATIC);
	sqlite3_bind_text(s, 7, now, -1, SQLITE_STATIC);
	rc = sqlite3_step(s);
	sqlite3_finalize(s);
	if (rc != SQLITE_DONE)
		return store__db_fail(st, rc, "updating the outbox");
	if (sqlite3_changes(st->db) == 0) {
		store__set_err(st, "database '%s': updating outbox row %lld: no such row",
		    st->path, (long long)o->id);
		return FR_ENOTFOUND;
	}
	return 0;
}

void
store_outbox_free(struct store_outbox *v, size_t n)
{
	if (v == NULL)
		return;
	for (size_t i = 0; i < n; i++)
		free(v[i].payload);
	free(v);
}

int
store_outbox_summary(struct store *st, struct store_outbox_summary *out)
{
	static const char sql[] =
		"SELECT (SELECT count(*) FROM outbox WHERE status = 'pending'), "
		"(SELECT count(*) FROM outbox WHERE status = 'delivered'), "
		"(SELECT count(*) FROM outbox WHERE status = 'failed'), "
		"(SELECT min(next_attempt_s) FROM outbox WHERE status = 'pending'), "
		"(SELECT last_error FROM outbox WHERE status != 'delivered' AND "
		"last_error IS NOT NULL ORDER BY id DESC LIMIT 1)";
	sqlite3_stmt *s = NULL;
	int rc;

	if (st == NULL || out == NULL)
		return FR_EINVAL;
	memset(out, 0, sizeof *out);
	out->next_attempt = NAN;
	if ((rc = prep(st, sql, &s, "reading the outbox")) != 0)
		return rc;
	if ((rc = sqlite3_step(s)) != SQLITE_ROW) {
		rc = store__db_fail(st, rc, "reading the outbox");
		sqlite3_finalize(s);
		return rc;
	}
	out->pending = (size_t)sqlite3_column_int64(s, 0);
	out->delivered = (size_t)sqlite3_column_int64(s, 1);
	out->failed = (size_t)sqlite3_column_int64(s, 2);
	if (sqlite3_column_type(s, 3) != SQLITE_NULL)
		out->next_attempt = sqlite3_column_double(s, 3);
	copy_col(s, 4, out->last_error, sizeof out->last_error);
	sqlite3_finalize(s);
	return 0;
}
