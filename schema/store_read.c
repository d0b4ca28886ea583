/* store_read.c -- the readers of store.h: a test, the list of tests, a
 * test's stages, results, events and frames, and freeing what they return.
 * Every statement is prepared at open (store.c). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sqlite3.h>
#include "err.h"
#include "store.h"
#include "store_int.h"

/* --- reading ------------------------------------------------------------ */

static double
col_real(sqlite3_stmt *s, int i)
{
	return sqlite3_column_type(s, i) == SQLITE_NULL ? NAN :
	    sqlite3_column_double(s, i);
}

static char *
col_dup(sqlite3_stmt *s, int i, int *oom)
{
	const char *v = (const char *)sqlite3_column_text(s, i);
	char *d;

	if (v == NULL)
		return NULL;
	if ((d = strdup(v)) == NULL)
		*oom = 1;
	return d;
}

static void
col_copy(sqlite3_stmt *s, int i, char *dst, size_t len)
{
	const char *v = (const char *)sqlite3_column_text(s, i);

	snprintf(dst, len, "%s", v != NULL ? v : "");
}

void
store_test_clear(struct store_test *t)
{
	if (t == NULL)
		return;
	char **str[] = { &t->uuid, &t->name, &t->operator_name, &t->sample,
	    &t->status, &t->reason, &t->started_at, &t->finished_at,
	    &t->recipe_path, &t->recipe_text, &t->config_path, &t->config_text,
	    &t->backend, &t->scene_path, &t->software_version, &t->proppant,
	    &t->fluid, &t->scene_text, &t->scene_hash };
	for (size_t i = 0; i < sizeof str / sizeof str[0]; i++)
		free(*str[i]);
	memset(t, 0, sizeof *t);
}

void
store_test_list_free(struct store_test *v, size_t n)
{
	for (size_t i = 0; v != NULL && i < n; i++)
		store_test_clear(&v[i]);
	free(v);
}

/* One row of TEST_COLS; the string columns 1..17 are in struct order. */
static int
row_test(sqlite3_stmt *s, void *out)
{
	struct store_test *t = out;
	int oom = 0;

	memset(t, 0, sizeof *t);
	char **str[] = { &t->uuid, &t->name, &t->operator_name, &t->sample,
	    &t->status, &t->reason, &t->started_at, &t->finished_at,
	    &t->recipe_path, &t->recipe_text, &t->config_path, &t->config_text,
	    &t->backend, &t->scene_path, &t->software_version, &t->proppant,
	    &t->fluid };
	t->id = sqlite3_column_int64(s, 0);
	for (int i = 0; i < (int)(sizeof str / sizeof str[0]); i++)
		*str[i] = col_dup(s, 1 + i, &oom);
	t->seed = sqlite3_column_int64(s, 18);
	t->tick_s = col_real(s, 19);
	t->cell_length = col_real(s, 20);
	t->cell_width = col_real(s, 21);
	t->fines_fraction = col_real(s, 22);
	t->duration_s = col_real(s, 23);
	t->n_ticks = sqlite3_column_int64(s, 24);
	t->scene_text = col_dup(s, 25, &oom);
	t->scene_hash = col_dup(s, 26, &oom);
	if (oom) {
		store_test_clear(t);
		return FR_ENOMEM;
	}
	return 0;
}

static int
row_stage(sqlite3_stmt *s, void *out)
{
	struct store_stage *g = out;

	memset(g, 0, sizeof *g);
	g->test_id = sqlite3_column_int64(s, 0);
	g->idx = sqlite3_column_int(s, 1);
	g->stress_target = col_real(s, 2);
	g->flow_target = col_real(s, 3);
	g->fines_target = col_real(s, 4);
	g->t_start = col_real(s, 5);
	g->t_at_stress = col_real(s, 6);
	g->t_stable = col_real(s, 7);
	g->t_end = col_real(s, 8);
	col_copy(s, 9, g->status, sizeof g->status);
	return 0;
}

static int
row_result(sqlite3_stmt *s, void *out)
{
	struct store_result *r = out;

	memset(r, 0, sizeof *r);
	r->test_id = sqlite3_column_int64(s, 0);
	r->stage_idx = sqlite3_column_int(s, 1);
	col_copy(s, 2, r->method, sizeof r->method);
	r->window_start = col_real(s, 3);
	r->window_end = col_real(s, 4);
	r->n = sqlite3_column_int64(s, 5);
	double *mid[] = { &r->stress, &r->temp, &r->flow, &r->dp, &r->dp_sd,
	    &r->viscosity };
	for (int i = 0; i < 6; i++)
		*mid[i] = col_real(s, 6 + i);
	col_copy(s, 12, r->visc_source, sizeof r->visc_source);
	double *end[] = { &r->width, &r->width_l, &r->width_r, &r->conductivity,
	    &r->permeability, &r->uncertainty_pct, &r->k_uncertainty_pct,
	    &r->drift, &r->time_at_stress };
	for (int i = 0; i < 9; i++)
		*end[i] = col_real(s, 13 + i);
	r->flags = (unsigned)sqlite3_column_int64(s, 22);
	return 0;
}

static int
row_event(sqlite3_stmt *s, void *out)
{
	struct store_event *e = out;

	memset(e, 0, sizeof *e);
	e->test_id = sqlite3_column_int64(s, 0);	/* NULL (rig event) -> 0 */
	e->t = col_real(s, 1);
	col_copy(s, 2, e->level, sizeof e->level);
	col_copy(s, 3, e->kind, sizeof e->kind);
	col_copy(s, 4, e->msg, sizeof e->msg);
	return 0;
}

/* Room for one more element of size in *v (capacity doubling). */
static int
grow(void **v, size_t *cap, size_t n, size_t size)
{
	size_t ncap;
	void *nv;

	if (n < *cap)
		return 0;
	ncap = *cap ? *cap * 2 : 16;
	if ((nv = realloc(*v, ncap * size)) == NULL)
		return FR_ENOMEM;
	*v = nv;
	*cap = ncap;
	return 0;
}

/* Step s (bound by the caller) into a heap array of elements of size, each
 * filled by row(); on failure nothing is returned and clear() undoes the
 * rows already read.  s is reset and cleared. */
static int
read_rows(struct store *st, sqlite3_stmt *s, size_t size,
	  int (*row)(sqlite3_stmt *, void *), void (*clear)(void *),
	  void **out, size_t *nout, const char *what)
{
	void *v = NULL;
	size_t n = 0, cap = 0;
	int rc;

	while ((rc = sqlite3_step(s)) == SQLITE_ROW) {
		if (grow(&v, &cap, n, size) != 0 || row(s, (char *)v + n * size) != 0) {
			store__set_err(st, "database '%s': %s: out of memory",
			    st->path, what);
			rc = FR_ENOMEM;
			goto fail;
		}
		n++;
	}
	if (rc != SQLITE_DONE) {
		rc = store__db_fail(st, rc, what);
		goto fail;
	}
	sqlite3_reset(s);
	sqlite3_clear_bindings(s);
	*out = v;
	*nout = n;
	return 0;
fail:
	for (size_t i = 0; clear != NULL && i < n; i++)
		clear((char *)v + i * size);
	free(v);
	sqlite3_reset(s);
	sqlite3_clear_bindings(s);
	return rc;
}

static void
clear_test(void *t)
{
	store_test_clear(t);
}

int
store_test_get(struct store *st, int64_t id, struct store_test *out)
{
	struct store_test *v = NULL;
	size_t n = 0;
	int rc;

	if (st == NULL || out == NULL)
		return FR_EINVAL;
	memset(out, 0, sizeof *out);
	sqlite3_bind_int64(st->stmt[S_TEST_GET], 1, id);
	rc = read_rows(st, st->stmt[S_TEST_GET], sizeof *v, row_test, clear_test,
	    (void **)&v, &n, "reading a test");
	if (rc != 0)
		return rc;
	if (n == 0) {
		store__set_err(st, "database '%s': no test %lld", st->path, (long long)id);
		return FR_ENOTFOUND;
	}
	*out = v[0];
	free(v);
	return 0;
}

int
store_test_last(struct store *st, int64_t *id)
{
	sqlite3_stmt *s;
	int rc;

	if (st == NULL || id == NULL)
		return FR_EINVAL;
	s = st->stmt[S_TEST_LAST];
	rc = sqlite3_step(s);
	if (rc == SQLITE_ROW && sqlite3_column_type(s, 0) != SQLITE_NULL) {
		*id = sqlite3_column_int64(s, 0);
		rc = 0;
	} else if (rc == SQLITE_ROW) {
		store__set_err(st, "database '%s': no tests in the database", st->path);
		rc = FR_ENOTFOUND;
	} else {
		rc = store__db_fail(st, rc, "finding the last test");
	}
	sqlite3_reset(s);
	return rc;
}

int
store_test_list(struct store *st, struct store_test **out, size_t *n)
{
	if (st == NULL || out == NULL || n == NULL)
		return FR_EINVAL;
	*out = NULL;
	*n = 0;
	return read_rows(st, st->stmt[S_TEST_LIST], sizeof **out, row_test,
	    clear_test, (void **)out, n, "listing tests");
}

/* The by-test readers share this shape. */
static int
read_by_test(struct store *st, enum stmt_id id, int64_t test_id, size_t size,
	     int (*row)(sqlite3_stmt *, void *), void **out, size_t *n,
	     const char *what)
{
	if (st == NULL || out == NULL || n == NULL)
		return FR_EINVAL;
	*out = NULL;
	*n = 0;
	sqlite3_bind_int64(st->stmt[id], 1, test_id);
	return read_rows(st, st->stmt[id], size, row, NULL, out, n, what);
}

int
store_stages_get(struct store *st, int64_t test_id, struct store_stage **out, size_t *n)
{
	return read_by_test(st, S_STAGES_GET, test_id, sizeof **out, row_stage,
	    (void **)out, n, "reading stages");
}

int
store_results_get(struct store *st, int64_t test_id, struct store_result **out, size_t *n)
{
	return read_by_test(st, S_RESULTS_GET, test_id, sizeof **out, row_result,
	    (void **)out, n, "reading results");
}

int
store_events_get(struct store *st, int64_t test_id, struct store_event **out, size_t *n)
{
	return read_by_test(st, S_EVENTS_GET, test_id, sizeof **out, row_event,
	    (void **)out, n, "reading events");
}

/* --- frames ------------------------------------------------------------- */

int
store__frames_sql(char *buf, size_t len, uint32_t chans)
{
	size_t o = (size_t)snprintf(buf, len, "SELECT tick, t_s, stage_idx, state");

	for (int c = 0; c < CH_COUNT && o < len; c++)
		if (chans & (1u << c))
			o += (size_t)snprintf(buf + o, len - o, ", %s",
			    chan_info((enum chan)c)->name);
	if (o < len)
		o += (size_t)snprintf(buf + o, len - o, " FROM frame WHERE test_id = ?1 "
		    "AND t_s BETWEEN ?2 AND ?3 ORDER BY tick");
	return o < len ? 0 : FR_ERANGE;
}

struct store_cursor {
	struct store *st;
	sqlite3_stmt *s;
	int           owned;            /* s was prepared for this cursor */
	int           done;
	int           nch;
	int8_t        chan[CH_COUNT];   /* column 4 + k holds channel chan[k] */
};

int
store_frames_open(struct store *st, int64_t test_id, double t0, double t1,
		  uint32_t chans, struct store_cursor **out)
{
	struct store_cursor *c;
	char sql[128 + 20 * CH_COUNT];
	int rc;

	if (out != NULL)
		*out = NULL;
	if (st == NULL || out == NULL || chans == 0 || (chans >> CH_COUNT) != 0)
		return FR_EINVAL;
	if ((c = calloc(1, sizeof *c)) == NULL) {
		store__set_err(st, "database '%s': reading frames: out of memory", st->path);
		return FR_ENOMEM;
	}
	c->st = st;
	for (int k = 0; k < CH_COUNT; k++)
		if (chans & (1u << k))
			c->chan[c->nch++] = (int8_t)k;
	/* The statement prepared at open serves one cursor over every channel
	 * at a time; any other (a subset, or a second cursor) gets its own. */
	if (chans == STORE_ALL_CHANS && !st->frames_taken) {
		c->s = st->stmt[S_FRAMES_GET];
		st->frames_taken = 1;
	} else {
		if (store__frames_sql(sql, sizeof sql, chans) != 0) {
			free(c);
			return FR_ERANGE;
		}
		if ((rc = sqlite3_prepare_v2(st->db, sql, -1, &c->s, NULL)) != SQLITE_OK) {
			free(c);
			return store__db_fail(st, rc, "reading frames");
		}
		c->owned = 1;
	}
	sqlite3_bind_int64(c->s, 1, test_id);
	store__bind_real(c->s, 2, t0);
	store__bind_real(c->s, 3, t1);
	*out = c;
	return 0;
}

int
store_frames_next(struct store_cursor *c, struct frame *f, int64_t *tick)
{
	int rc;

	if (c == NULL || f == NULL)
		return FR_EINVAL;
	if (c->done)
		return 0;
	if ((rc = sqlite3_step(c->s)) == SQLITE_DONE) {
		c->done = 1;
		sqlite3_reset(c->s);	/* ends the read transaction now */
		return 0;
	}
	if (rc != SQLITE_ROW) {
		c->done = 1;
		rc = store__db_fail(c->st, rc, "reading frames");
		sqlite3_reset(c->s);
		return rc;
	}
	if (tick != NULL)
		*tick = sqlite3_column_int64(c->s, 0);
	f->t = sqlite3_column_double(c->s, 1);
	for (int k = 0; k < CH_COUNT; k++)
		f->v[k] = NAN;
	for (int k = 0; k < c->nch; k++)
		f->v[c->chan[k]] = col_real(c->s, 4 + k);
	return 1;
}

void
store_frames_close(struct store_cursor *c)
{
	if (c == NULL)
		return;
	if (c->owned) {
		sqlite3_finalize(c->s);
	} else {
		sqlite3_reset(c->s);
		sqlite3_clear_bindings(c->s);
		c->st->frames_taken = 0;
	}
	free(c);
}

int
store_frames_span(struct store *st, int64_t test_id, int64_t *n, double *t_first,
		  double *t_last)
{
	sqlite3_stmt *s = NULL;
	int rc;

	if (st == NULL || n == NULL)
		return FR_EINVAL;
	/* count(*) over the primary key's range of this test: the frame rows
	 * are visited but none is decoded past t_s. */
	rc = sqlite3_prepare_v2(st->db, "SELECT count(*), min(t_s), max(t_s) FROM frame "
	    "WHERE test_id = ?1", -1, &s, NULL);
	if (rc == SQLITE_OK) {
		sqlite3_bind_int64(s, 1, test_id);
		rc = sqlite3_step(s);
	}
	if (rc != SQLITE_ROW) {
		rc = store__db_fail(st, rc, "counting frames");
		sqlite3_finalize(s);
		return rc;
	}
	*n = sqlite3_column_int64(s, 0);
	if (t_first != NULL)
		*t_first = col_real(s, 1);
	if (t_last != NULL)
		*t_last = col_real(s, 2);
	sqlite3_finalize(s);
	return 0;
}

int
store_frames_chunk(struct store *st, int64_t test_id, int64_t tick0, double t0,
		   struct frame *buf, size_t max, size_t *n, int64_t *next)
{
	char sql[192 + 20 * CH_COUNT];
	sqlite3_stmt *s = NULL;
	size_t o;
	int rc;

	if (st == NULL || buf == NULL || n == NULL || next == NULL || max == 0)
		return FR_EINVAL;
	*n = 0;
	*next = tick0;
	/* tick first, so the primary key seeks to the chunk's start: each
	 * chunk costs its own rows, not a scan of the test before it. */
	o = (size_t)snprintf(sql, sizeof sql, "SELECT tick, t_s");
	for (int c = 0; c < CH_COUNT; c++)
		o += (size_t)snprintf(sql + o, sizeof sql - o, ", %s", chan_info((enum chan)c)->name);
	snprintf(sql + o, sizeof sql - o, " FROM frame WHERE test_id = ?1 AND tick >= ?2 "
	    "AND t_s >= ?3 ORDER BY tick LIMIT ?4");
	if ((rc = sqlite3_prepare_v2(st->db, sql, -1, &s, NULL)) != SQLITE_OK)
		return store__db_fail(st, rc, "reading frames");
	sqlite3_bind_int64(s, 1, test_id);
	sqlite3_bind_int64(s, 2, tick0);
	store__bind_real(s, 3, t0);
	sqlite3_bind_int64(s, 4, (sqlite3_int64)(max > INT64_MAX ? INT64_MAX : max));
	while ((rc = sqlite3_step(s)) == SQLITE_ROW) {
		struct frame *f = &buf[(*n)++];
		*next = sqlite3_column_int64(s, 0) + 1;
		f->t = sqlite3_column_double(s, 1);
		for (int c = 0; c < CH_COUNT; c++)
			f->v[c] = col_real(s, 2 + c);
	}
	if (rc != SQLITE_DONE) {
		rc = store__db_fail(st, rc, "reading frames");
		sqlite3_finalize(s);
		return rc;
	}
	sqlite3_finalize(s);
	return 0;
}

/* Every frame of a cursor into a heap array; closes the cursor. */
static int
frames_read(struct store *st, struct store_cursor *c, struct frame **out, size_t *nout)
{
	struct frame *v = NULL;
	size_t n = 0, cap = 0;
	int rc;

	*out = NULL;
	*nout = 0;
	for (;;) {
		if (grow((void **)&v, &cap, n, sizeof *v) != 0) {
			store__set_err(st, "database '%s': reading frames: out of memory",
			    st->path);
			rc = FR_ENOMEM;
			break;
		}
		if ((rc = store_frames_next(c, &v[n], NULL)) <= 0)
			break;
		n++;
	}
	store_frames_close(c);
	if (rc < 0) {
		free(v);
		return rc;
	}
	*out = v;
	*nout = n;
	return 0;
}

int
store_frames_get(struct store *st, int64_t test_id, double t0, double t1,
		 struct frame **out, size_t *nout)
{
	return store_frames_get_chans(st, test_id, t0, t1, STORE_ALL_CHANS, out, nout);
}

int
store_frames_get_chans(struct store *st, int64_t test_id, double t0, double t1,
		       uint32_t chans, struct frame **out, size_t *nout)
{
	struct store_cursor *c;
	int rc;

	if (st == NULL || out == NULL || nout == NULL)
		return FR_EINVAL;
	*out = NULL;
	*nout = 0;
	if ((rc = store_frames_open(st, test_id, t0, t1, chans, &c)) != 0)
		return rc;
	return frames_read(st, c, out, nout);
}

/* --- the daemon's restart ------------------------------------------------ */

/* One row of one int64 (and optionally one double) from an ad-hoc query;
 * these run once per daemon start, so they are not kept prepared. */
static int
query_one(struct store *st, const char *sql, int64_t arg, int64_t *i, double *d,
	  const char *what)
{
	sqlite3_stmt *s = NULL;
	int rc;

	if ((rc = sqlite3_prepare_v2(st->db, sql, -1, &s, NULL)) != SQLITE_OK)
		return store__db_fail(st, rc, what);
	sqlite3_bind_int64(s, 1, arg);
	rc = sqlite3_step(s);
	if (rc == SQLITE_ROW && sqlite3_column_type(s, 0) != SQLITE_NULL) {
		*i = sqlite3_column_int64(s, 0);
		if (d != NULL)
			*d = sqlite3_column_double(s, 1);
		rc = 0;
	} else if (rc == SQLITE_ROW || rc == SQLITE_DONE) {
		store__set_err(st, "database '%s': %s: none", st->path, what);
		rc = FR_ENOTFOUND;
	} else {
		rc = store__db_fail(st, rc, what);
	}
	sqlite3_finalize(s);
	return rc;
}

int
store_test_running(struct store *st, int64_t *id)
{
	if (st == NULL || id == NULL)
		return FR_EINVAL;
	return query_one(st, "SELECT max(id) FROM test WHERE status = 'running' AND ?1 = ?1",
			 0, id, NULL, "finding a running test");
}

int
store_last_frame(struct store *st, int64_t test_id, int64_t *tick, double *t)
{
	double tt = NAN;
	int rc;

	if (st == NULL || tick == NULL)
		return FR_EINVAL;
	rc = query_one(st, "SELECT tick, t_s FROM frame WHERE test_id = ?1 "
		       "ORDER BY tick DESC LIMIT 1", test_id, tick, &tt,
		       "finding the last frame of a test");
	if (rc == 0 && t != NULL)
		*t = tt;
	return rc;
}
