/* store.h -- the data layer: the only C in fracrig that speaks SQL.
 *
 * One SQLite file holds every test: a `test` row (recipe and rig config
 * stored verbatim), its `stage` rows, the raw `frame` rows (one per tick,
 * every channel in a column of its own, SI, never rewritten), `event` rows
 * and `result` rows (reduced, tagged with the reduction method's version; a
 * re-reduction adds rows).  The view raw_samples(test_id, stage_index, t_s,
 * channel, value) is the outside tools' way in; the view sample(test_id,
 * tick, chan, value) keeps the shape of the one-row-per-sample table that
 * schema versions 1 to 3 stored (schema/004_wide_frame.sql).
 *
 * The schema lives in the numbered files schema/NNN_*.sql, compiled into the
 * program; store_open applies the ones newer than PRAGMA user_version, each in
 * its own transaction.  A database newer than this program is refused.
 *
 * Durability and speed: WAL mode, synchronous=NORMAL, prepared statements.
 * Frames are buffered inside one open transaction that is committed every
 * `commit_interval` seconds of test time (store_set_commit_interval, default
 * 1 s) and on store_flush; so at most that much test time is lost in a crash.
 * Every other write (test, stage, event, result) commits the pending frames
 * first, then itself, so the file is always a consistent prefix of the test.
 *
 * Errors: functions return 0 or a negative fr_err code and write a one-line
 * message (naming the database path and SQLite's reason) into the store's
 * error buffer, read with store_errmsg.
 *
 * Ownership: store_open allocates, store_close frees (flushes first; accepts
 * NULL).  Strings returned inside structs are owned by the struct and freed
 * by the matching *_free call. */
#ifndef FR_STORE_H
#define FR_STORE_H

#include <stddef.h>
#include <stdint.h>
#include "channel.h"

struct store;

/* A test as stored.  Text fields are heap strings (NULL when absent). */
struct store_test {
	int64_t id;
	char   *uuid;            /* random RFC 4122 v4, assigned by store_test_begin */
	char   *name;
	char   *operator_name;
	char   *sample;
	char   *status;          /* "running" "completed" "aborted" "failed" "interrupted" */
	char   *reason;          /* why it ended, if not completed */
	char   *started_at;      /* ISO 8601 UTC, wall clock */
	char   *finished_at;
	char   *recipe_path;
	char   *recipe_text;     /* verbatim */
	char   *config_path;
	char   *config_text;     /* verbatim */
	char   *backend;         /* "sim" ... */
	char   *scene_path;
	char   *software_version;
	char   *proppant;        /* e.g. "20/40 ceramic, 5 kg/m2" */
	char   *fluid;           /* e.g. "2 wt% KCl brine" */
	int64_t seed;
	double  tick_s;          /* s */
	double  cell_length;     /* m */
	double  cell_width;      /* m */
	double  fines_fraction;  /* kg/kg (max over the stages) */
	double  duration_s;      /* test time at the last frame */
	int64_t n_ticks;         /* frames recorded */
	char   *scene_text;      /* the scene as loaded (scene_bundle), NULL if none stored */
	char   *scene_hash;      /* 64-bit FNV-1a of scene_text, 16 hex digits */
};

struct store_stage {
	int64_t test_id;
	int     idx;             /* 0-based */
	double  stress_target;   /* Pa */
	double  flow_target;     /* m3/s */
	double  fines_target;    /* kg/kg */
	double  t_start;         /* s, stage began (ramp start) */
	double  t_at_stress;     /* s, ramp done; NaN if never */
	double  t_stable;        /* s, stability reached; NaN if never */
	double  t_end;           /* s; NaN while running */
	char    status[16];      /* "running" "measured" "unstable" "failed" "aborted" */
};

/* Flags of a result (bit set = true). */
enum {
	RESULT_LOW_DP    = 1u << 0,  /* mean dp below ISO 13503-5's 0.01 kPa */
	RESULT_UNSTABLE  = 1u << 1,  /* measured after the stability timeout */
	RESULT_BAD_DATA  = 1u << 2,  /* window held flagged samples (excluded) */
	RESULT_NONDARCY  = 1u << 3,  /* Forchheimer number above 0.11 */
	RESULT_OVERRANGE = 1u << 4,  /* a transducer was at full scale */
};

struct store_result {
	int64_t test_id;
	int     stage_idx;
	char    method[24];      /* e.g. "darcy-1" */
	double  window_start;    /* s */
	double  window_end;      /* s */
	int64_t n;               /* frames in the window */
	double  stress;          /* Pa, mean measured closure stress */
	double  temp;            /* K */
	double  flow;            /* m3/s */
	double  dp;              /* Pa, mean */
	double  dp_sd;           /* Pa */
	double  viscosity;       /* Pa.s */
	char    visc_source[16]; /* "recipe" or "auto" */
	double  width;           /* m, mean of both gauges */
	double  width_l, width_r;/* m */
	double  conductivity;    /* m3, kw */
	double  permeability;    /* m2, k */
	double  uncertainty_pct; /* %, of kw (k's is larger by the width term) */
	double  k_uncertainty_pct;
	double  drift;           /* -, dp drift over the stability window */
	double  time_at_stress;  /* s, at window end */
	unsigned flags;
};

struct store_event {
	int64_t test_id;
	double  t;               /* s, test time */
	char    level[8];        /* "info" "warn" "alarm" */
	char    kind[24];        /* "state" "safety" "fault" "stage" ... */
	char    msg[256];
};

int  store_open(struct store **out, const char *path, char *err, size_t errlen);
/* The same for commands that only read (tests, report): the file is opened
 * read-only, nothing is migrated or written, so a write-protected database
 * (or one on a read-only mount) can be listed and reported.  A schema older
 * than this program gives FR_ESTATE (a writing open would upgrade it); the
 * writers then fail with SQLite's "readonly database". */
int  store_open_ro(struct store **out, const char *path, char *err, size_t errlen);
void store_close(struct store *st);
const char *store_errmsg(const struct store *st);
const char *store_path(const struct store *st);
int  store_schema_version(struct store *st);           /* PRAGMA user_version */
void store_set_commit_interval(struct store *st, double seconds);

/* Writing a test.  store_test_begin reads the identifying fields of t
 * (everything but id, uuid, status, times, counters), inserts the row with
 * status "running", and sets t->id and t->uuid. */
int  store_test_begin(struct store *st, struct store_test *t);
int  store_stage_put(struct store *st, const struct store_stage *s);   /* insert or replace */
int  store_frame(struct store *st, int64_t test_id, int64_t tick, int stage_idx,
		 int state, const struct frame *f);                       /* buffered */
int  store_event(struct store *st, int64_t test_id, double t, const char *level,
		 const char *kind, const char *fmt, ...)
	__attribute__((format(printf, 6, 7)));
int  store_result_put(struct store *st, const struct store_result *r);
/* Ends the test: flushes frames, sets status, reason (may be NULL),
 * finished_at, duration and tick count, in one transaction. */
int  store_test_finish(struct store *st, int64_t test_id, const char *status,
		       const char *reason);
int  store_flush(struct store *st);
/* After a write failed for want of space (SQLITE_FULL, a disk I/O error
 * from a full disk or a file size limit): drops the open transaction (its
 * frames are lost) and checkpoints the WAL into the database file,
 * truncating the WAL, so that a small write such as store_test_finish has
 * a chance to fit.  Returns 0 or the error. */
int  store_make_room(struct store *st);

/* Reading. */
int  store_test_get(struct store *st, int64_t id, struct store_test *out);
int  store_test_last(struct store *st, int64_t *id);   /* FR_ENOTFOUND if none */
int  store_test_list(struct store *st, struct store_test **out, size_t *n);
void store_test_clear(struct store_test *t);             /* frees the strings */
void store_test_list_free(struct store_test *v, size_t n);
int  store_stages_get(struct store *st, int64_t test_id, struct store_stage **out, size_t *n);
/* The newest result of each stage (highest result id per stage). */
int  store_results_get(struct store *st, int64_t test_id, struct store_result **out, size_t *n);
int  store_events_get(struct store *st, int64_t test_id, struct store_event **out, size_t *n);
/* Frames with tick in [t0, t1] of test time, in order; caller frees *out. */
int  store_frames_get(struct store *st, int64_t test_id, double t0, double t1,
		      struct frame **out, size_t *n);
/* The same, reading only the channels whose bit (1u << chan) is set in
 * chans; the others are NaN.  For plots of a few channels over a long test. */
int  store_frames_get_chans(struct store *st, int64_t test_id, double t0, double t1,
			    uint32_t chans, struct frame **out, size_t *n);

/* Frames one at a time, for a test of any length in constant memory: a
 * cursor over the frames with t in [t0, t1] in tick order, reading only the
 * channels whose bit is set in chans (STORE_ALL_CHANS: all), the others NaN.
 * store_frames_next returns 1 with *f (and *tick, if not NULL) filled, 0 at
 * the end, or a negative code (message in store_errmsg).  A cursor holds a
 * read transaction until it reaches the end or is closed; write nothing
 * through the same store meanwhile.  store_frames_close accepts NULL. */
#define STORE_ALL_CHANS ((uint32_t)((1u << CH_COUNT) - 1u))
struct store_cursor;
int  store_frames_open(struct store *st, int64_t test_id, double t0, double t1,
		       uint32_t chans, struct store_cursor **out);
int  store_frames_next(struct store_cursor *c, struct frame *f, int64_t *tick);
void store_frames_close(struct store_cursor *c);
/* A chunk of a test's frames for a reader that holds no cursor across
 * writes (the replay backend writes its new test meanwhile): up to max
 * frames with tick >= tick0 and t >= t0, in tick order, every channel,
 * into the caller's buf; *n is how many (fewer than max: the end), *next
 * the tick after the last one returned (tick0 if none), the next call's
 * tick0.  Seeks on the primary key, so reading a test chunk by chunk
 * costs its rows once, in memory of one chunk. */
int  store_frames_chunk(struct store *st, int64_t test_id, int64_t tick0, double t0,
			struct frame *buf, size_t max, size_t *n, int64_t *next);
/* How many frames a test has, and the test time of its first and last
 * (NaN when it has none). */
int  store_frames_span(struct store *st, int64_t test_id, int64_t *n,
		       double *t_first, double *t_last);

/* For the daemon's restart (h-daemon).  store_test_running: the newest test
 * whose status is still "running" (a crash left it so); FR_ENOTFOUND if
 * none.  store_last_frame: the last committed frame of a test (its tick and
 * test time); FR_ENOTFOUND if it has none. */
int  store_test_running(struct store *st, int64_t *id);
int  store_last_frame(struct store *st, int64_t test_id, int64_t *tick, double *t);

/* The outbox (schema/002_outbox.sql; h-report): JSON reports waiting for
 * the lab's server.  Idempotency key: the test's uuid, "-v", result_version
 * (1 for the first report of a test, then 2, ... for re-reductions). */
struct store_outbox {
	int64_t id;
	int64_t test_id;
	int     result_version;
	char    key[80];          /* Idempotency-Key */
	char   *payload;          /* the JSON report (heap) */
	char    created_at[32];   /* ISO 8601 UTC */
	char    status[12];       /* "pending" "delivered" "failed" */
	int     attempts;
	double  next_attempt;     /* s, Unix time of the next try */
	int     http_status;      /* of the last attempt; 0 if none */
	char    last_error[256];  /* one line; "" if none */
};

/* Builds the payload of a test inside store_test_finish_enqueue's
 * transaction (it may call the store's readers, which then see the test as
 * finished); sets *payload to a heap string the store frees; returns 0 or a
 * negative code (the enqueue is then rolled back). */
typedef int (*store_payload_fn)(void *ctx, struct store *st, int64_t test_id,
				char **payload);

/* store_test_finish, plus one outbox row whose payload `build` makes, in one
 * transaction: both happen or neither. */
int  store_test_finish_enqueue(struct store *st, int64_t test_id, const char *status,
			       const char *reason, store_payload_fn build, void *ctx);
/* Enqueue a payload for test_id with the next result version (its own
 * transaction); fills *out (may be NULL; payload not copied into it). */
int  store_outbox_add(struct store *st, int64_t test_id, const char *payload,
		      struct store_outbox *out);
/* Rows in id order: every row (which = STORE_OUTBOX_ALL), or the pending
 * ones due at Unix time `now` (STORE_OUTBOX_DUE), payload included. */
enum { STORE_OUTBOX_ALL, STORE_OUTBOX_DUE, STORE_OUTBOX_PENDING };
int  store_outbox_list(struct store *st, int which, double now,
		       struct store_outbox **out, size_t *n);
/* Writes status, attempts, next_attempt, http_status, last_error of row o->id
 * (delivered_at is set when status becomes "delivered"). */
int  store_outbox_update(struct store *st, const struct store_outbox *o);
void store_outbox_free(struct store_outbox *v, size_t n);
/* Counts and the soonest due time, without payloads: what the daemon polls
 * (about once a second) and shows in `fracrig status`.  next_attempt is the
 * smallest next attempt (Unix s) of the pending rows, NaN if none;
 * last_error that of the newest row not delivered that has one ("" if
 * none). */
struct store_outbox_summary {
	size_t pending, delivered, failed;
	double next_attempt;
	char   last_error[256];
};
int  store_outbox_summary(struct store *st, struct store_outbox_summary *out);

#endif
