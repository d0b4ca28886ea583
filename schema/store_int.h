/* store_int.h -- what store.c and store_read.c share; private to
 * libfracstore, not part of the store.h contract.
 *
 * store.c opens and migrates the file, seeds the channels, writes and
 * buffers frames; store_read.c reads tests back.  Functions with external
 * linkage here are named store__*, so that they cannot be mistaken for the
 * public store_* API. */
#ifndef FR_STORE_INT_H
#define FR_STORE_INT_H

#include <math.h>
#include <sqlite3.h>
#include "err.h"
#include "store.h"

/* Every statement is prepared once at open and reset after each use. */
enum stmt_id {
	S_BEGIN, S_COMMIT, S_ROLLBACK, S_FRAME,
	S_TEST_INS, S_TEST_FIN, S_STAGE_PUT, S_EVENT_INS, S_RESULT_INS,
	S_TEST_GET, S_TEST_LIST, S_TEST_LAST, S_STAGES_GET, S_RESULTS_GET,
	S_EVENTS_GET, S_FRAMES_GET, S_N
};

struct store {
	sqlite3      *db;
	char         *path;
	double        commit_interval;   /* s of test time */
	int           in_txn;            /* frames pending in an open transaction */
	double        t_first;           /* s, first frame of that transaction */
	sqlite3_stmt *stmt[S_N];
	int           frames_taken;      /* a cursor holds stmt[S_FRAMES_GET] */
	char          errmsg[FR_ERRLEN];
};

/* SELECT tick, t_s, stage_idx, state and the channels of `chans` (bits
 * 1u << chan) FROM frame WHERE test_id = ?1 AND t_s BETWEEN ?2 AND ?3 in
 * tick order: the query of every frame reader.  Column 4 + k is the k-th
 * set bit's channel.  0, or FR_ERANGE if buf is too short. */
int store__frames_sql(char *buf, size_t len, uint32_t chans);

/* Write the store's one-line message (store_errmsg). */
void store__set_err(struct store *st, const char *fmt, ...)
	__attribute__((format(printf, 2, 3)));

/* "database 'path': what: sqlite's reason"; returns the fr_err code. */
int store__db_fail(struct store *st, int rc, const char *what);

/* NaN (not known) is stored as NULL. */
static inline void
store__bind_real(sqlite3_stmt *s, int i, double x)
{
	if (isnan(x))
		sqlite3_bind_null(s, i);
	else
		sqlite3_bind_double(s, i, x);
}

#endif
