/* store.c -- the SQLite data layer behind store.h: open and migrate the file,
 * seed the channels, buffer frames in timed transactions, write tests.
 * Reading them back is store_read.c. */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>
#include <sqlite3.h>
#include "err.h"
#include "store.h"
#include "store_int.h"
#include "schema_sql.h"

/* The SQL of each enum stmt_id (store_int.h), prepared by prepare_all(). */
#define TEST_COLS "id, uuid, name, operator, sample, status, reason, " \
	"started_at, finished_at, recipe_path, recipe_text, config_path, " \
	"config_text, backend, scene_path, software_version, proppant, fluid, " \
	"seed, tick_s, cell_length_m, cell_width_m, fines_fraction, " \
	"duration_s, n_ticks, scene_text, scene_hash"

static const char *const stmt_sql[S_N] = {
	[S_BEGIN]      = "BEGIN IMMEDIATE",
	[S_COMMIT]     = "COMMIT",
	[S_ROLLBACK]   = "ROLLBACK",
	[S_FRAME]      = NULL,	/* built by frame_sql() */
	[S_TEST_INS]   = "INSERT INTO test (uuid, status, started_at, name, operator, "
	                 "sample, recipe_path, recipe_text, config_path, config_text, "
	                 "backend, scene_path, software_version, proppant, fluid, seed, "
	                 "tick_s, cell_length_m, cell_width_m, fines_fraction, scene_text, "
	                 "scene_hash) VALUES "
	                 "(?1, 'running', ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, "
	                 "?13, ?14, ?15, ?16, ?17, ?18, ?19, ?20, ?21)",
	[S_TEST_FIN]   = "UPDATE test SET status = ?2, reason = ?3, finished_at = ?4, "
	                 "duration_s = (SELECT max(t_s) FROM frame WHERE test_id = ?1), "
	                 "n_ticks = (SELECT count(*) FROM frame WHERE test_id = ?1) "
	                 "WHERE id = ?1",
	[S_STAGE_PUT]  = "INSERT OR REPLACE INTO stage (test_id, idx, stress_target_Pa, "
	                 "flow_target_m3s, fines_target, t_start_s, t_at_stress_s, "
	                 "t_stable_s, t_end_s, status) "
	                 "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)",
	[S_EVENT_INS]  = "INSERT INTO event (test_id, t_s, level, kind, msg) "
	                 "VALUES (?1, ?2, ?3, ?4, ?5)",
	[S_RESULT_INS] = "INSERT INTO result (test_id, stage_idx, method, computed_at, "
	                 "window_start_s, window_end_s, n, stress_Pa, temp_K, flow_m3s, "
	                 "dp_Pa, dp_sd_Pa, viscosity_Pas, visc_source, width_m, width_l_m, "
	                 "width_r_m, conductivity_m3, permeability_m2, uncertainty_pct, "
	                 "k_uncertainty_pct, drift, time_at_stress_s, flags) VALUES (?1, ?2, "
	                 "?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, "
	                 "?17, ?18, ?19, ?20, ?21, ?22, ?23, ?24)",
	[S_TEST_GET]   = "SELECT " TEST_COLS " FROM test WHERE id = ?1",
	[S_TEST_LIST]  = "SELECT " TEST_COLS " FROM test ORDER BY id",
	[S_TEST_LAST]  = "SELECT max(id) FROM test",
	[S_STAGES_GET] = "SELECT test_id, idx, stress_target_Pa, flow_target_m3s, "
	                 "fines_target, t_start_s, t_at_stress_s, t_stable_s, t_end_s, "
	                 "status FROM stage WHERE test_id = ?1 ORDER BY idx",
	[S_RESULTS_GET] = "SELECT test_id, stage_idx, method, window_start_s, "
	                 "window_end_s, n, stress_Pa, temp_K, flow_m3s, dp_Pa, dp_sd_Pa, "
	                 "viscosity_Pas, visc_source, width_m, width_l_m, width_r_m, "
	                 "conductivity_m3, permeability_m2, uncertainty_pct, "
	                 "k_uncertainty_pct, drift, time_at_stress_s, flags "
	                 "FROM result r WHERE test_id = ?1 AND id = (SELECT max(id) "
	                 "FROM result WHERE test_id = ?1 AND stage_idx = r.stage_idx) "
	                 "ORDER BY stage_idx",
	[S_EVENTS_GET] = "SELECT test_id, t_s, level, kind, msg FROM event "
	                 "WHERE test_id = ?1 ORDER BY id",
	[S_FRAMES_GET] = NULL,	/* built by store__frames_sql() */
};

void
store__set_err(struct store *st, const char *fmt, ...)
{
	va_list ap;

	va_start(ap, fmt);
	vsnprintf(st->errmsg, sizeof st->errmsg, fmt, ap);
	va_end(ap);
}

/* A full disk or an unreadable file is I/O; everything else is the database. */
static int
code_of(int rc)
{
	switch (rc & 0xff) {
	case SQLITE_IOERR: case SQLITE_FULL: case SQLITE_CANTOPEN:
	case SQLITE_READONLY: case SQLITE_PERM:
		return FR_EIO;
	case SQLITE_NOMEM:
		return FR_ENOMEM;
	}
	return FR_EDB;
}

int
store__db_fail(struct store *st, int rc, const char *what)
{
	store__set_err(st, "database '%s': %s: %s", st->path, what, sqlite3_errmsg(st->db));
	return code_of(rc);
}

/* An error may have made SQLite roll the frame transaction back itself. */
static void
txn_check(struct store *st)
{
	if (st->in_txn && sqlite3_get_autocommit(st->db))
		st->in_txn = 0;
}

/* Step a statement that returns no rows, then reset it; 0 or an SQLite code. */
static int
step_done(sqlite3_stmt *s)
{
	int rc = sqlite3_step(s);

	sqlite3_reset(s);
	return rc == SQLITE_DONE ? 0 : rc;
}

static void
rollback(struct store *st)
{
	if (!sqlite3_get_autocommit(st->db))
		step_done(st->stmt[S_ROLLBACK]);
	st->in_txn = 0;
}

/* Bound SQLITE_STATIC: every caller steps and clears before returning. */
static void
bind_text(sqlite3_stmt *s, int i, const char *t, size_t max)
{
	if (t == NULL)
		sqlite3_bind_null(s, i);
	else
		sqlite3_bind_text(s, i, t, (int)strnlen(t, max), SQLITE_STATIC);
}

#define BIND_STR(s, i, t) bind_text((s), (i), (t), (size_t)0x7fffffff)
#define BIND_ARR(s, i, a) bind_text((s), (i), (a), sizeof(a))

static void
now_iso(char *buf, size_t len)
{
	time_t now = time(NULL);
	struct tm tm;

	if (gmtime_r(&now, &tm) == NULL ||
	    strftime(buf, len, "%Y-%m-%dT%H:%M:%SZ", &tm) == 0)
		snprintf(buf, len, "1970-01-01T00:00:00Z");
}

/* RFC 4122 version 4: 122 random bits from the kernel, SQLite's PRNG if the
 * kernel's are unavailable (a chroot without /dev). */
static void
make_uuid(char out[37])
{
	unsigned char b[16];
	size_t got = 0;
	int fd = open("/dev/urandom", O_RDONLY | O_CLOEXEC);

	while (fd >= 0 && got < sizeof b) {
		ssize_t r = read(fd, b + got, sizeof b - got);
		if (r < 0 && errno == EINTR)
			continue;
		if (r <= 0)
			break;
		got += (size_t)r;
	}
	if (fd >= 0)
		close(fd);
	if (got < sizeof b)
		sqlite3_randomness((int)sizeof b, b);
	b[6] = (unsigned char)((b[6] & 0x0f) | 0x40);
	b[8] = (unsigned char)((b[8] & 0x3f) | 0x80);
	snprintf(out, 37, "%02x%02x%02x%02x-%02x%02x-%02x%02x-%02x%02x-"
	    "%02x%02x%02x%02x%02x%02x", b[0], b[1], b[2], b[3], b[4], b[5], b[6],
	    b[7], b[8], b[9], b[10], b[11], b[12], b[13], b[14], b[15]);
}

/* --- opening ------------------------------------------------------------ */

/* SQLite says only "unable to open database file" for a missing directory. */
static int
check_dir(struct store *st)
{
	const char *slash = strrchr(st->path, '/');
	struct stat sb;
	char dir[4096];

	if (slash == NULL || slash == st->path)
		return 0;
	if ((size_t)(slash - st->path) >= sizeof dir)
		return 0;
	memcpy(dir, st->path, (size_t)(slash - st->path));
	dir[slash - st->path] = '\0';
	if (stat(dir, &sb) != 0 && errno == ENOENT) {
		store__set_err(st, "cannot open database '%s': directory '%s' does not exist",
		    st->path, dir);
		return FR_EIO;
	}
	return 0;
}

static int
open_file(struct store *st)
{
	int rc, sys;

	rc = sqlite3_open_v2(st->path, &st->db,
	    SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, NULL);
	if (rc != SQLITE_OK) {
		sys = st->db != NULL ? sqlite3_system_errno(st->db) : 0;
		store__set_err(st, "database '%s': cannot open: %s%s%s%s", st->path,
		    st->db != NULL ? sqlite3_errmsg(st->db) : sqlite3_errstr(rc),
		    sys ? " (" : "", sys ? strerror(sys) : "", sys ? ")" : "");
		return FR_EIO;
	}
	sqlite3_busy_timeout(st->db, 5000);
	/* READWRITE silently falls back to read-only on a write-protected file. */
	if (sqlite3_db_readonly(st->db, "main") == 1) {
		store__set_err(st, "database '%s': cannot open for writing: the file is "
		    "read-only", st->path);
		return FR_EIO;
	}
	return 0;
}

/* One integer from a query (a pragma, a count); SQLite's code on failure. */
static int
query_int(sqlite3 *db, const char *sql, int *out)
{
	sqlite3_stmt *s = NULL;
	int rc = sqlite3_prepare_v2(db, sql, -1, &s, NULL);

	if (rc == SQLITE_OK) {
		rc = sqlite3_step(s);
		if (rc == SQLITE_ROW) {
			*out = sqlite3_column_int(s, 0);
			rc = SQLITE_OK;
		}
	}
	sqlite3_finalize(s);
	return rc;
}

/* Reads the header and the schema version without writing anything, so a
 * file that is not ours is refused untouched. */
static int
check_file(struct store *st, int *version)
{
	int newest = store_migrations[STORE_N_MIGRATIONS - 1].version;
	int ntables = 0, rc;

	rc = query_int(st->db, "SELECT count(*) FROM sqlite_schema", &ntables);
	if (rc == SQLITE_NOTADB) {
		store__set_err(st, "'%s' is not a fracrig database (%s)", st->path,
		    sqlite3_errmsg(st->db));
		return FR_EDB;
	}
	if (rc != SQLITE_OK || (rc = query_int(st->db, "PRAGMA user_version",
	    version)) != SQLITE_OK)
		return store__db_fail(st, rc, "reading the schema");
	if (*version == 0 && ntables > 0) {
		store__set_err(st, "'%s' is not a fracrig database (it has %d tables but "
		    "no fracrig schema version)", st->path, ntables);
		return FR_EDB;
	}
	if (*version > newest) {
		store__set_err(st, "database '%s': database schema version %d is newer "
		    "than this fracrig (%d)", st->path, *version, newest);
		return FR_EDB;
	}
	return 0;
}

static int
set_pragmas(struct store *st)
{
	sqlite3_stmt *s = NULL;
	int rc, wal = 0;

	rc = sqlite3_prepare_v2(st->db, "PRAGMA journal_mode = WAL", -1, &s, NULL);
	if (rc == SQLITE_OK && (rc = sqlite3_step(s)) == SQLITE_ROW) {
		const char *mode = (const char *)sqlite3_column_text(s, 0);
		wal = mode != NULL && strcmp(mode, "wal") == 0;
		if (!wal)
			store__set_err(st, "database '%s': journal_mode WAL was not accepted "
			    "(the mode is '%s'; expected 'wal')", st->path,
			    mode ? mode : "?");
		rc = SQLITE_OK;
	}
	if (rc != SQLITE_OK)
		store__db_fail(st, rc, "setting journal_mode WAL");
	sqlite3_finalize(s);
	if (rc != SQLITE_OK || !wal)
		return rc != SQLITE_OK ? code_of(rc) : FR_EDB;
	rc = sqlite3_exec(st->db, "PRAGMA synchronous = NORMAL; "
	    "PRAGMA foreign_keys = ON", NULL, NULL, NULL);
	return rc == SQLITE_OK ? 0 : store__db_fail(st, rc, "setting pragmas");
}

/* The migration that made frames wide rows (schema/004_wide_frame.sql). */
#define WIDE_FRAME_VERSION 4

/* Each migration and its user_version in one transaction; the version is
 * read again inside it, in case another process migrated meanwhile. */
static int
migrate(struct store *st, int version)
{
	char what[160], sql[64];
	int rc = SQLITE_OK, from = version;

	for (int i = 0; i < STORE_N_MIGRATIONS; i++) {
		const struct store_migration *m = &store_migrations[i];

		if (m->version <= version)
			continue;
		snprintf(what, sizeof what, "applying migration %s", m->name);
		snprintf(sql, sizeof sql, "PRAGMA user_version = %d", m->version);
		if ((rc = sqlite3_exec(st->db, "BEGIN IMMEDIATE", NULL, NULL, NULL)) ||
		    (rc = query_int(st->db, "PRAGMA user_version", &version)))
			goto fail;
		if (version < m->version &&
		    ((rc = sqlite3_exec(st->db, m->sql, NULL, NULL, NULL)) ||
		     (rc = sqlite3_exec(st->db, sql, NULL, NULL, NULL))))
			goto fail;
		if ((rc = sqlite3_exec(st->db, "COMMIT", NULL, NULL, NULL)))
			goto fail;
		if (version < m->version)
			version = m->version;
	}
	/* 004 rewrote the frames of an existing file into a third of their
	 * pages; the rest are free but stay in the file until a VACUUM, which
	 * cannot run inside the migration's transaction.  Best effort: another
	 * process reading the file makes it busy, and then the free pages are
	 * simply reused by the next frames (the migration itself is done). */
	if (from >= 1 && from < WIDE_FRAME_VERSION && version >= WIDE_FRAME_VERSION)
		sqlite3_exec(st->db, "VACUUM", NULL, NULL, NULL);
	return 0;
fail:
	rc = store__db_fail(st, rc, what);
	if (!sqlite3_get_autocommit(st->db))
		sqlite3_exec(st->db, "ROLLBACK", NULL, NULL, NULL);
	return rc;
}

static const char *
kind_name(enum chan_kind k)
{
	return k == CHAN_SP ? "sp" : "pv";
}

/* Every row must be the channel of that number in this program; a file whose
 * dictionary differs would be read with the wrong meanings. */
static int
verify_channels(struct store *st)
{
	sqlite3_stmt *s = NULL;
	int rc, ret = 0;

	rc = sqlite3_prepare_v2(st->db, "SELECT id, name, unit, kind FROM channel "
	    "ORDER BY id", -1, &s, NULL);
	while (rc == SQLITE_OK && ret == 0 && (rc = sqlite3_step(s)) == SQLITE_ROW) {
		sqlite3_int64 id = sqlite3_column_int64(s, 0);
		const char *name = (const char *)sqlite3_column_text(s, 1);
		const char *unit = (const char *)sqlite3_column_text(s, 2);
		const char *kind = (const char *)sqlite3_column_text(s, 3);
		const struct chan_info *ci = (id >= 0 && id < CH_COUNT) ?
		    chan_info((enum chan)id) : NULL;

		if (ci == NULL) {
			store__set_err(st, "database '%s': channel %lld '%s' in the file is "
			    "unknown to this fracrig (it knows channels 0..%d); "
			    "refusing the file", st->path, (long long)id,
			    name ? name : "", CH_COUNT - 1);
			ret = FR_EDB;
		} else if (!name || !unit || !kind || strcmp(name, ci->name) ||
		    strcmp(unit, ci->unit) || strcmp(kind, kind_name(ci->kind))) {
			store__set_err(st, "database '%s': channel %lld is '%s' [%s, %s] in "
			    "the file but '%s' [%s, %s] in this fracrig; refusing the "
			    "file", st->path, (long long)id, name ? name : "",
			    unit ? unit : "", kind ? kind : "", ci->name, ci->unit,
			    kind_name(ci->kind));
			ret = FR_EDB;
		}
		rc = SQLITE_OK;
	}
	if (ret == 0 && rc != SQLITE_DONE)
		ret = store__db_fail(st, rc, "checking the channel table");
	sqlite3_finalize(s);
	return ret;
}

/* chan_info() is the single source of truth: add missing rows, then check
 * all of them.  (doc is commentary and is not compared.) */
static int
seed_channels(struct store *st)
{
	sqlite3_stmt *s = NULL;
	int rc, ret;

	if ((rc = sqlite3_exec(st->db, "BEGIN IMMEDIATE", NULL, NULL, NULL)) ||
	    (rc = sqlite3_prepare_v2(st->db, "INSERT OR IGNORE INTO channel "
	    "(id, name, unit, kind, doc) VALUES (?1, ?2, ?3, ?4, ?5)", -1, &s, NULL)))
		goto fail;
	for (int c = 0; c < CH_COUNT; c++) {
		const struct chan_info *ci = chan_info((enum chan)c);

		sqlite3_bind_int(s, 1, c);
		BIND_STR(s, 2, ci->name);
		BIND_STR(s, 3, ci->unit);
		BIND_STR(s, 4, kind_name(ci->kind));
		BIND_STR(s, 5, ci->doc);
		if ((rc = step_done(s)))
			goto fail;
	}
	sqlite3_finalize(s);
	s = NULL;
	if ((ret = verify_channels(st)) != 0)
		goto out;
	if ((rc = sqlite3_exec(st->db, "COMMIT", NULL, NULL, NULL)) == SQLITE_OK)
		return 0;
fail:
	ret = store__db_fail(st, rc, "seeding the channel table");
out:
	sqlite3_finalize(s);
	if (!sqlite3_get_autocommit(st->db))
		sqlite3_exec(st->db, "ROLLBACK", NULL, NULL, NULL);
	return ret;
}

/* INSERT INTO frame (test_id, tick, t_s, stage_idx, state, stress_sp, ...)
 * VALUES (?1, ..., ?24): one row per frame, every channel a column named as
 * in chan_info(), so a file whose columns differ fails to prepare here
 * rather than storing a value under another channel's name.  One statement
 * per frame: all of a frame's samples go in or none do. */
static int
frame_sql(char *buf, size_t len)
{
	size_t o = (size_t)snprintf(buf, len, "INSERT INTO frame (test_id, tick, "
	    "t_s, stage_idx, state");

	for (int c = 0; c < CH_COUNT && o < len; c++)
		o += (size_t)snprintf(buf + o, len - o, ", %s", chan_info((enum chan)c)->name);
	if (o < len)
		o += (size_t)snprintf(buf + o, len - o, ") VALUES (?1, ?2, ?3, ?4, ?5");
	for (int c = 0; c < CH_COUNT && o < len; c++)
		o += (size_t)snprintf(buf + o, len - o, ", ?%d", c + 6);
	if (o < len)
		o += (size_t)snprintf(buf + o, len - o, ")");
	return o < len ? 0 : FR_ERANGE;
}

static int
prepare_all(struct store *st)
{
	char frame[128 + 20 * CH_COUNT], frames[128 + 20 * CH_COUNT];
	int rc;

	if (frame_sql(frame, sizeof frame) != 0 ||
	    store__frames_sql(frames, sizeof frames, STORE_ALL_CHANS) != 0) {
		store__set_err(st, "database '%s': the frame statements do not "
		    "fit", st->path);
		return FR_ERANGE;
	}
	for (int i = 0; i < S_N; i++) {
		const char *sql = i == S_FRAME ? frame : i == S_FRAMES_GET ? frames :
		    stmt_sql[i];

		rc = sqlite3_prepare_v3(st->db, sql, -1, SQLITE_PREPARE_PERSISTENT,
		    &st->stmt[i], NULL);
		if (rc != SQLITE_OK)
			return store__db_fail(st, rc, "preparing statements");
	}
	return 0;
}

static void
store_destroy(struct store *st)
{
	if (st == NULL)
		return;
	for (int i = 0; i < S_N; i++)
		sqlite3_finalize(st->stmt[i]);
	sqlite3_close(st->db);
	free(st->path);
	free(st);
}

/* The handle both opens start from: *out cleared, path copied. */
static int
store_alloc(struct store **out, const char *path, const char *who, struct store **stp,
	    char *err, size_t errlen)
{
	struct store *st;

	if (out != NULL)
		*out = NULL;
	if (out == NULL || path == NULL || *path == '\0') {
		snprintf(err, err ? errlen : 0, "%s: no database path given", who);
		return FR_EINVAL;
	}
	if ((st = calloc(1, sizeof *st)) == NULL || (st->path = strdup(path)) == NULL) {
		snprintf(err, err ? errlen : 0, "database '%s': out of memory", path);
		free(st);
		return FR_ENOMEM;
	}
	st->commit_interval = 1.0;
	*stp = st;
	return 0;
}

int
store_open(struct store **out, const char *path, char *err, size_t errlen)
{
	struct store *st = NULL;
	int rc, version = 0;

	if ((rc = store_alloc(out, path, "store_open", &st, err, errlen)) < 0)
		return rc;
	if ((rc = check_dir(st)) || (rc = open_file(st)) ||
	    (rc = check_file(st, &version)) || (rc = set_pragmas(st)) ||
	    (rc = migrate(st, version)) || (rc = seed_channels(st)) ||
	    (rc = prepare_all(st)))
		goto fail;
	*out = st;
	return 0;
fail:
	if (err != NULL && errlen > 0)
		snprintf(err, errlen, "%s", st->errmsg);
	store_destroy(st);
	return rc;
}

int
store_make_room(struct store *st)
{
	int rc;

	if (st == NULL)
		return FR_EINVAL;
	rollback(st);
	/* TRUNCATE: the WAL's pages into the database file and the WAL back to
	 * zero length, so the next small transaction reuses no new space in it. */
	rc = sqlite3_wal_checkpoint_v2(st->db, NULL, SQLITE_CHECKPOINT_TRUNCATE, NULL, NULL);
	return rc == SQLITE_OK ? 0 : store__db_fail(st, rc, "making room (checkpoint)");
}

/* Read-only (store.h).  A WAL database needs its -shm file; where this
 * user cannot create it (a read-only directory) the file is opened as
 * immutable instead, which is right for a file nobody here can write. */
static int
open_file_ro(struct store *st)
{
	char uri[8192];
	size_t k;
	int rc, n = 0;

	rc = sqlite3_open_v2(st->path, &st->db, SQLITE_OPEN_READONLY, NULL);
	/* SQLITE_CANTOPEN or SQLITE_READONLY_CANTINIT: no -shm and no right
	 * to create it */
	if (rc == SQLITE_OK && (rc = query_int(st->db, "SELECT count(*) FROM sqlite_schema",
	    &n)) != SQLITE_OK && (rc & 0xff) != SQLITE_NOTADB) {
		sqlite3_close(st->db);
		st->db = NULL;
		k = (size_t)snprintf(uri, sizeof uri, "file:");
		for (const char *p = st->path; *p != '\0' && k + 4 < sizeof uri; p++)
			k += (size_t)(*p == '%' || *p == '?' || *p == '#' ?
			    snprintf(uri + k, sizeof uri - k, "%%%02X", (unsigned char)*p) :
			    snprintf(uri + k, sizeof uri - k, "%c", *p));
		snprintf(uri + k, sizeof uri - k, "?immutable=1");
		rc = sqlite3_open_v2(uri, &st->db, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, NULL);
	}
	if (rc != SQLITE_OK && rc != SQLITE_NOTADB) {
		int sys = st->db != NULL ? sqlite3_system_errno(st->db) : 0;
		store__set_err(st, "database '%s': cannot open for reading: %s%s%s%s", st->path,
		    st->db != NULL ? sqlite3_errmsg(st->db) : sqlite3_errstr(rc),
		    sys ? " (" : "", sys ? strerror(sys) : "", sys ? ")" : "");
		return FR_EIO;
	}
	sqlite3_busy_timeout(st->db, 5000);
	return 0;
}

int
store_open_ro(struct store **out, const char *path, char *err, size_t errlen)
{
	struct store *st = NULL;
	int rc, version = 0, newest = store_migrations[STORE_N_MIGRATIONS - 1].version;

	if ((rc = store_alloc(out, path, "store_open_ro", &st, err, errlen)) < 0)
		return rc;
	if ((rc = check_dir(st)) || (rc = open_file_ro(st)) || (rc = check_file(st, &version)))
		goto fail;
	if (version < newest) {
		store__set_err(st, "database '%s': schema version %d is older than this "
		    "fracrig's (%d) and the file is opened read-only: open it once with a "
		    "command that writes (fracrig run, fracrigd) to upgrade it", st->path,
		    version, newest);
		rc = FR_ESTATE;
		goto fail;
	}
	if ((rc = prepare_all(st)))
		goto fail;
	*out = st;
	return 0;
fail:
	if (err != NULL && errlen > 0)
		snprintf(err, errlen, "%s", st->errmsg);
	store_destroy(st);
	return rc;
}

void
store_close(struct store *st)
{
	if (st == NULL)
		return;
	store_flush(st);	/* a caller who needs the error calls it first */
	store_destroy(st);
}

const char *
store_errmsg(const struct store *st)
{
	return st != NULL ? st->errmsg : "no database";
}

const char *
store_path(const struct store *st)
{
	return st != NULL ? st->path : NULL;
}

int
store_schema_version(struct store *st)
{
	int v = 0, rc;

	if (st == NULL)
		return FR_EINVAL;
	if ((rc = query_int(st->db, "PRAGMA user_version", &v)) != SQLITE_OK)
		return store__db_fail(st, rc, "reading user_version");
	return v;
}

void
store_set_commit_interval(struct store *st, double seconds)
{
	if (st != NULL && seconds >= 0)	/* NaN and negatives are ignored */
		st->commit_interval = seconds;
}

/* --- writing ------------------------------------------------------------ */

int
store_flush(struct store *st)
{
	int rc;

	if (st == NULL)
		return FR_EINVAL;
	if (!st->in_txn)
		return 0;
	st->in_txn = 0;
	if ((rc = sqlite3_step(st->stmt[S_COMMIT])) == SQLITE_DONE) {
		sqlite3_reset(st->stmt[S_COMMIT]);
		return 0;
	}
	rc = store__db_fail(st, rc, "committing frames (the pending frames are lost)");
	sqlite3_reset(st->stmt[S_COMMIT]);
	rollback(st);
	return rc;
}

/* A non-frame write: pending frames first, then s alone in its own
 * transaction.  s is reset and its bindings cleared in every case. */
static int
write_one(struct store *st, sqlite3_stmt *s, const char *what, int *changes)
{
	int rc;

	if ((rc = store_flush(st)) != 0)
		goto out;
	if ((rc = sqlite3_step(st->stmt[S_BEGIN])) != SQLITE_DONE) {
		rc = store__db_fail(st, rc, what);
		sqlite3_reset(st->stmt[S_BEGIN]);
		goto out;
	}
	sqlite3_reset(st->stmt[S_BEGIN]);
	if ((rc = sqlite3_step(s)) != SQLITE_DONE ||
	    (rc = sqlite3_step(st->stmt[S_COMMIT])) != SQLITE_DONE) {
		rc = store__db_fail(st, rc, what);
		sqlite3_reset(st->stmt[S_COMMIT]);
		rollback(st);
		goto out;
	}
	sqlite3_reset(st->stmt[S_COMMIT]);
	if (changes != NULL)
		*changes = sqlite3_changes(st->db);
	rc = 0;
out:
	sqlite3_reset(s);
	sqlite3_clear_bindings(s);
	return rc;
}

/* A failed frame: report it.  The frame is one row, so the file holds whole
 * frames whatever failed. */
static int
frame_fail(struct store *st, sqlite3_stmt *s, int rc, int64_t test_id,
	   int64_t tick)
{
	char what[96];

	snprintf(what, sizeof what, "storing frame %lld of test %lld",
	    (long long)tick, (long long)test_id);
	rc = store__db_fail(st, rc, what);
	sqlite3_reset(s);
	txn_check(st);
	return rc;
}

/* The hot path: one prepared insert, no allocation. */
int
store_frame(struct store *st, int64_t test_id, int64_t tick, int stage_idx,
	    int state, const struct frame *f)
{
	sqlite3_stmt *fs;
	int rc;

	if (st == NULL || f == NULL)
		return FR_EINVAL;
	if (isnan(f->t)) {
		store__set_err(st, "database '%s': frame %lld of test %lld has no time "
		    "(t is NaN; expected seconds of test time)", st->path,
		    (long long)tick, (long long)test_id);
		return FR_EINVAL;
	}
	if (!st->in_txn) {
		if ((rc = sqlite3_step(st->stmt[S_BEGIN])) != SQLITE_DONE)
			return frame_fail(st, st->stmt[S_BEGIN], rc, test_id, tick);
		sqlite3_reset(st->stmt[S_BEGIN]);
		st->in_txn = 1;
		st->t_first = f->t;
	}
	fs = st->stmt[S_FRAME];
	sqlite3_bind_int64(fs, 1, test_id);
	sqlite3_bind_int64(fs, 2, tick);
	sqlite3_bind_double(fs, 3, f->t);
	sqlite3_bind_int(fs, 4, stage_idx);
	sqlite3_bind_int(fs, 5, state);
	for (int c = 0; c < CH_COUNT; c++)
		store__bind_real(fs, c + 6, f->v[c]);
	if ((rc = sqlite3_step(fs)) != SQLITE_DONE)
		return frame_fail(st, fs, rc, test_id, tick);
	sqlite3_reset(fs);
	if (f->t - st->t_first >= st->commit_interval)
		return store_flush(st);
	return 0;
}

int
store_test_begin(struct store *st, struct store_test *t)
{
	char uuid[37], now[32], *dup;
	sqlite3_stmt *s;
	int rc;

	if (st == NULL || t == NULL)
		return FR_EINVAL;
	if (t->recipe_text == NULL || t->config_text == NULL) {
		store__set_err(st, "database '%s': test has no %s text (expected it "
		    "verbatim)", st->path, t->recipe_text == NULL ? "recipe" : "config");
		return FR_EINVAL;
	}
	make_uuid(uuid);
	now_iso(now, sizeof now);
	if ((dup = strdup(uuid)) == NULL) {
		store__set_err(st, "database '%s': out of memory", st->path);
		return FR_ENOMEM;
	}
	s = st->stmt[S_TEST_INS];
	BIND_ARR(s, 1, uuid);
	BIND_ARR(s, 2, now);
	const char *text[] = { t->name, t->operator_name, t->sample, t->recipe_path,
	    t->recipe_text, t->config_path, t->config_text, t->backend,
	    t->scene_path, t->software_version, t->proppant, t->fluid };
	for (int i = 0; i < (int)(sizeof text / sizeof text[0]); i++)
		BIND_STR(s, 3 + i, text[i]);
	sqlite3_bind_int64(s, 15, t->seed);
	store__bind_real(s, 16, t->tick_s);
	store__bind_real(s, 17, t->cell_length);
	store__bind_real(s, 18, t->cell_width);
	store__bind_real(s, 19, t->fines_fraction);
	BIND_STR(s, 20, t->scene_text);
	BIND_STR(s, 21, t->scene_hash);
	if ((rc = write_one(st, s, "inserting the test", NULL)) != 0) {
		free(dup);
		return rc;
	}
	t->id = sqlite3_last_insert_rowid(st->db);
	free(t->uuid);	/* the struct owns its strings */
	t->uuid = dup;
	return 0;
}

int
store_test_finish(struct store *st, int64_t test_id, const char *status,
		  const char *reason)
{
	sqlite3_stmt *s;
	char now[32], what[64];
	int rc, changes = 0;

	if (st == NULL)
		return FR_EINVAL;
	if (status == NULL) {
		store__set_err(st, "database '%s': finishing test %lld: no status given",
		    st->path, (long long)test_id);
		return FR_EINVAL;
	}
	now_iso(now, sizeof now);
	s = st->stmt[S_TEST_FIN];
	sqlite3_bind_int64(s, 1, test_id);
	BIND_STR(s, 2, status);
	BIND_STR(s, 3, reason);
	BIND_ARR(s, 4, now);
	snprintf(what, sizeof what, "finishing test %lld", (long long)test_id);
	if ((rc = write_one(st, s, what, &changes)) != 0)
		return rc;
	if (changes == 0) {
		store__set_err(st, "database '%s': finishing test %lld: no such test",
		    st->path, (long long)test_id);
		return FR_ENOTFOUND;
	}
	return 0;
}

int
store_stage_put(struct store *st, const struct store_stage *g)
{
	sqlite3_stmt *s;
	char what[64];

	if (st == NULL || g == NULL)
		return FR_EINVAL;
	s = st->stmt[S_STAGE_PUT];
	sqlite3_bind_int64(s, 1, g->test_id);
	sqlite3_bind_int(s, 2, g->idx);
	store__bind_real(s, 3, g->stress_target);
	store__bind_real(s, 4, g->flow_target);
	store__bind_real(s, 5, g->fines_target);
	store__bind_real(s, 6, g->t_start);
	store__bind_real(s, 7, g->t_at_stress);
	store__bind_real(s, 8, g->t_stable);
	store__bind_real(s, 9, g->t_end);
	BIND_ARR(s, 10, g->status);
	snprintf(what, sizeof what, "storing stage %d of test %lld", g->idx,
	    (long long)g->test_id);
	return write_one(st, s, what, NULL);
}

int
store_event(struct store *st, int64_t test_id, double t, const char *level,
	    const char *kind, const char *fmt, ...)
{
	sqlite3_stmt *s;
	va_list ap;
	char *msg;
	int len, rc;

	if (st == NULL || fmt == NULL)
		return FR_EINVAL;
	va_start(ap, fmt);
	len = vsnprintf(NULL, 0, fmt, ap);
	va_end(ap);
	if (len < 0 || (msg = malloc((size_t)len + 1)) == NULL) {
		store__set_err(st, "database '%s': formatting an event: out of "
		    "memory", st->path);
		return FR_ENOMEM;
	}
	va_start(ap, fmt);
	vsnprintf(msg, (size_t)len + 1, fmt, ap);
	va_end(ap);
	s = st->stmt[S_EVENT_INS];
	if (test_id > 0)	/* otherwise an event of the rig, outside a test */
		sqlite3_bind_int64(s, 1, test_id);
	else
		sqlite3_bind_null(s, 1);
	store__bind_real(s, 2, t);
	BIND_STR(s, 3, level);
	BIND_STR(s, 4, kind);
	BIND_STR(s, 5, msg);
	rc = write_one(st, s, "storing an event", NULL);
	free(msg);
	return rc;
}

int
store_result_put(struct store *st, const struct store_result *r)
{
	sqlite3_stmt *s;
	char now[32], what[64];

	if (st == NULL || r == NULL)
		return FR_EINVAL;
	const double mid[] = { r->stress, r->temp, r->flow, r->dp, r->dp_sd,
	    r->viscosity };
	const double end[] = { r->width, r->width_l, r->width_r, r->conductivity,
	    r->permeability, r->uncertainty_pct, r->k_uncertainty_pct, r->drift,
	    r->time_at_stress };
	now_iso(now, sizeof now);
	s = st->stmt[S_RESULT_INS];
	sqlite3_bind_int64(s, 1, r->test_id);
	sqlite3_bind_int(s, 2, r->stage_idx);
	BIND_ARR(s, 3, r->method);
	BIND_ARR(s, 4, now);
	store__bind_real(s, 5, r->window_start);
	store__bind_real(s, 6, r->window_end);
	sqlite3_bind_int64(s, 7, r->n);
	for (int i = 0; i < 6; i++)
		store__bind_real(s, 8 + i, mid[i]);
	BIND_ARR(s, 14, r->visc_source);
	for (int i = 0; i < 9; i++)
		store__bind_real(s, 15 + i, end[i]);
	sqlite3_bind_int64(s, 24, (sqlite3_int64)r->flags);
	snprintf(what, sizeof what, "storing the result of stage %d of test %lld",
	    r->stage_idx, (long long)r->test_id);
	return write_one(st, s, what, NULL);
}
