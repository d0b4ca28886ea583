/* run.h -- one whole test in this process: `fracrig run`.
 *
 * Loads the rig config and the recipe, checks the recipe against the rig's
 * limits, opens the database and the driver, records the test, runs the
 * sequencer on the configured clock to the end, then writes the CSV and
 * JSON reports to the config's report directory (atomically: a report file
 * is either whole or absent).  Nothing is written to the database before
 * every input has been checked, so bad input never leaves a test row; a test
 * that starts and then fails is marked "aborted" or "failed" with its reason,
 * never "completed".
 *
 * Exit codes (run_exit_code): 0 completed; 1 the test started and did not
 * complete; 2 bad input (usage, config, recipe, scene, a set point outside
 * the rig's limits, config paths that name the same file); 3 the database
 * or a report could not be written, or another process drives the rig or
 * writes the database.
 *
 * One writer per rig and per database: `fracrig run` and fracrigd take
 * the same two locks (run_lock below) before they touch either, so neither
 * can "resume" or write into a test the other is driving. */
#ifndef FR_RUN_H
#define FR_RUN_H

#include <signal.h>
#include <stddef.h>
#include <stdint.h>
#include <sys/types.h>
#include "clock.h"
#include "driver.h"
#include "recipe.h"
#include "report.h"
#include "rigconf.h"
#include "seq.h"
#include "store.h"

struct run_opts {
	const char *recipe_path;
	const char *config_path;       /* default etc/fracrig.conf */
	const char *db_path;           /* NULL: the config's */
	const char *scene_path;        /* NULL: the config's */
	const char *report_dir;        /* NULL: the config's */
	int         have_seed;
	uint64_t    seed;
	int         quiet;             /* no progress lines */
	volatile sig_atomic_t *stop;   /* set by a signal handler: abort safely */
};

struct run_outcome {
	int64_t test_id;
	int     completed;     /* recorded completed (the reports may still have failed) */
	int     recorded;      /* the test's end is in the database (any status) */
	int     reports;       /* the report files below were written (an aborted
				* test's too: the stages it measured) */
	char    db_path[512];
	char    csv_path[1024];
	char    json_path[1024];
	char    html_path[1024];
	double  wall_s;                /* wall time of the sequencer loop */
	int64_t ticks;
};

enum { RUN_OK = 0, RUN_INCOMPLETE = 1, RUN_BADINPUT = 2, RUN_IOERR = 3 };

/* Returns one of the RUN_* codes; err holds the one-line reason otherwise. */
int run_test(const struct run_opts *o, struct run_outcome *out,
	     char *err, size_t errlen);

/* The event fracrigd writes when it resumes a test after a restart (stage
 * 1-based, then the first tick of the new life); replay.c reads it back to
 * re-drive the restart at the same tick. */
#define RUN_RESTART_FMT "fracrigd restarted: resuming at stage %zu from tick %lld"

/* One test driven by a caller-owned loop: `fracrig run`'s loop below,
 * fracrigd's poll loop, a replay.  The caller loads and checks the inputs;
 * run_ctx_start takes ownership of the recipe (moved in: the caller's copy
 * must not be cleared) and the driver, records the test (name: NULL for
 * the recipe's) and makes its sequencer; run_ctx_resume does the same for
 * a test a crash left "running" (recipe from the stored text, stage and
 * tick from the last committed frame; seq_restart_at).  run_ctx_finish ends
 * the test in the store ("completed" when the sequencer is DONE, else
 * "aborted" with its reason, or `status` if not NULL) and, when completed,
 * writes the JSON and CSV reports to c->report_dir (paths in out).
 * Returns a RUN_* code.  run_ctx_clear frees what the ctx owns (the config
 * and store are borrowed). */
struct run_ctx {
	struct rigconf *c;
	struct store   *st;
	struct recipe   r;
	struct drv     *d;
	struct seq     *q;
	struct fr_clock clk;
	int64_t         test_id;
	size_t          resumed_at;    /* stage index after run_ctx_resume */
	/* Called after each tick's seq_tick, before the tick ends (so at that
	 * tick's test time): fracrigd's frames for its watchers.  Set it after
	 * run_ctx_start or run_ctx_resume (they clear the ctx). */
	void          (*on_tick)(void *user, struct run_ctx *x);
	void           *tick_user;
};

int  run_ctx_start(struct run_ctx *x, struct rigconf *c, struct store *st,
		   struct recipe *r, struct drv *d, const char *name,
		   char *err, size_t errlen);
int  run_ctx_resume(struct run_ctx *x, struct rigconf *c, struct store *st,
		    int64_t test_id, char *err, size_t errlen);
int  run_ctx_finish(struct run_ctx *x, const char *status, const char *reason,
		    struct run_outcome *out, char *err, size_t errlen);
void run_ctx_clear(struct run_ctx *x);
/* The one tick of every loop (`fracrig run`, replay, import, fracrigd):
 * seq_tick at the clock's test time (the driver's frame read, stamped,
 * stored, checked by safety, the state advanced, a stage reduced and its
 * result and events recorded), x->on_tick, then the tick ended on the
 * clock (a virtual-time driver advanced by the recipe's tick; with wait,
 * on the wall and scaled clocks, a sleep until the next tick is due;
 * without, the caller's poll waits, see clock_due).  A driver error while
 * ending the tick aborts the test safely, naming the driver's message.
 * Frames are committed by the store's interval, which run_ctx_start and
 * run_ctx_resume set from the clock (run_commit_interval).  Callers only
 * decide when to call it and what happens between ticks (a signal, an
 * operator's command, a recording's restart or end).  Returns 1 while the
 * test goes on, 0 once it has ended (seq_state: DONE or ABORTED). */
int  run_ctx_step(struct run_ctx *x, int wait);
/* 1 when x's sequencer is DONE or ABORTED. */
int  run_ctx_ended(const struct run_ctx *x);
/* run_ctx_step with wait until the end (`fracrig run`); a set *stop aborts
 * the test safely before the next tick.  0 when DONE, else FR_EABORT. */
int  run_ctx_loop(struct run_ctx *x, volatile sig_atomic_t *stop);
/* The commit interval for a clock, s of test time: what a crash may lose.
 * A second on the wall and scaled clocks; a minute on the virtual clock,
 * where it passes in milliseconds and a commit per test second would only
 * buy transaction overhead. */
double run_commit_interval(enum clock_mode mode);

/* Open the config's driver backend (checks that the virtual clock has an
 * in-process backend).  RUN_BADINPUT with err on failure. */
int  run_open_driver(const struct rigconf *c, struct drv **d, char *err, size_t errlen);
/* A recipe from its stored text, parsed in memory (recipe_load_text);
 * r->path and the messages name `path` (NULL: "(stored recipe)"). */
int  run_recipe_from_text(struct recipe *r, const char *text, const char *path,
			  char *err, size_t errlen);
/* Same for a rig config stored with a test. */
int  run_rigconf_from_text(struct rigconf *c, const char *text, const char *path,
			   char *err, size_t errlen);
/* mkdir -p the database's directory and the report directory. */
int  run_make_dirs(const struct rigconf *c, char *err, size_t errlen);

/* The paths a config names that fracrig writes or removes (database and
 * its journals, reports directory, lock, and with_socket the control
 * socket) must each be their own file, distinct from each other and from
 * what it only reads (the config, the token, the scene, the register map).
 * Compared by device and inode when the file exists, else by the real path
 * of its directory.  FR_EINVAL with err naming both keys and paths. */
int  run_check_paths(const struct rigconf *c, int with_socket, char *err, size_t errlen);

/* The two locks of one writer.  run_lock_rig: an fcntl write lock on
 * [daemon] lock, a file holding the holder's pid; a file already there is
 * used only if it looks like a lock (regular, empty or a pid), never
 * truncated otherwise, and run_unlock removes the file only if this process
 * created it and it is still the same file.  run_lock_db: flock on the
 * database file itself (SQLite's own locks are fcntl ones, which flock does
 * not touch), taken before the store is opened.  Both die with the
 * process.  FR_ESTATE when another process holds one, FR_EINVAL for a path
 * that is not a lock or a regular file, FR_EIO otherwise; err says which.
 * run_unlock (idempotent) must follow store_close: closing a descriptor of
 * the database would drop SQLite's fcntl locks with it. */
struct run_lock {
	int   rig_fd, db_fd;           /* -1: not held */
	int   created;                 /* this process created the lock file */
	dev_t dev;
	ino_t ino;
	char  path[512];
};
#define RUN_LOCK_INIT { .rig_fd = -1, .db_fd = -1 }
int  run_lock_rig(struct run_lock *l, const char *path, char *err, size_t errlen);
int  run_lock_db(struct run_lock *l, const char *db_path, char *err, size_t errlen);
void run_unlock_db(struct run_lock *l);
void run_unlock(struct run_lock *l);

#endif
