/* run.c -- `fracrig run`: check everything, then run one test to the end. */
/* realpath (XSI) and flock (BSD) for the path checks and the locks. */
#define _DEFAULT_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <limits.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>
#include "config.h"
#include "clock.h"
#include "driver.h"
#include "err.h"
#include "recipe.h"
#include "rigconf.h"
#include "run.h"
#include "scene.h"
#include "safety.h"
#include "seq.h"
#include "store.h"
#include "units.h"
#include "util.h"

/* mkdir -p for the directory part of a file path or a directory. */
static int
make_dirs(const char *dir, char *err, size_t errlen)
{
	char buf[1024];
	size_t n = strlen(dir);

	if (n == 0 || n >= sizeof buf)
		return 0;
	memcpy(buf, dir, n + 1);
	for (char *p = buf + 1; ; p++) {
		if (*p == '/' || *p == '\0') {
			char c = *p;
			*p = '\0';
			if (mkdir(buf, 0775) < 0 && errno != EEXIST) {
				snprintf(err, errlen, "cannot create directory '%s': %s", buf, strerror(errno));
				return FR_EIO;
			}
			if (c == '\0')
				break;
			*p = c;
		}
	}
	return 0;
}

static int
parent_dir(const char *path, char *dir, size_t n)
{
	const char *slash = strrchr(path, '/');

	if (slash == NULL || slash == path) {
		dir[0] = '\0';
		return 0;
	}
	if ((size_t)(slash - path) >= n)
		return FR_ERANGE;
	memcpy(dir, path, (size_t)(slash - path));
	dir[slash - path] = '\0';
	return 0;
}

struct progress {
	int quiet;
};

static void
on_stage(void *user, const struct store_stage *st, const struct store_result *r, size_t n)
{
	const struct progress *p = user;
	double mpa, kw_um, kw_md, dp_kpa, k_d, w_mm;

	if (p->quiet)
		return;
	units_to(st->stress_target, UNITS_PRESSURE, "MPa", &mpa);
	if (r == NULL) {
		printf("stage %d/%zu  %5.1f MPa  %s: no result\n", st->idx + 1, n, mpa, st->status);
		fflush(stdout);
		return;
	}
	units_to(r->conductivity, UNITS_CONDUCTIVITY, "um2.cm", &kw_um);
	units_to(r->conductivity, UNITS_CONDUCTIVITY, "mD.ft", &kw_md);
	units_to(r->dp, UNITS_PRESSURE, "kPa", &dp_kpa);
	units_to(r->permeability, UNITS_PERMEABILITY, "D", &k_d);
	units_to(r->width, UNITS_LENGTH, "mm", &w_mm);
	printf("stage %d/%zu  %5.1f MPa  dp %8.3f kPa  width %.3f mm  kw %8.2f um2.cm (%8.1f mD.ft)"
	       "  k %7.1f D  +-%.1f%%  %s at %.2f h\n",
	       st->idx + 1, n, mpa, dp_kpa, w_mm, kw_um, kw_md, k_d, r->uncertainty_pct,
	       st->status, r->window_end / 3600.0);
	fflush(stdout);
}

static char *
join(const char *a, const char *b)
{
	size_t n = strlen(a) + strlen(b) + 2;
	char *s = malloc(n);

	if (s != NULL)
		snprintf(s, n, "%s %s", a, b);
	return s;
}

/* Everything that can be checked before a test row exists. */
static int
check_inputs(const struct run_opts *o, struct rigconf *c, struct recipe *r,
	     char *err, size_t errlen)
{
	int rc;

	if ((rc = rigconf_load(c, o->config_path ? o->config_path : "etc/fracrig.conf",
			       err, errlen)) < 0)
		return rc;
	if (o->db_path != NULL)
		snprintf(c->db_path, sizeof c->db_path, "%s", o->db_path);
	/* --scene is the sim backend's [rig] scene; another backend has none. */
	if (o->scene_path != NULL && rigconf_backend_field(c, "rig", "scene", NULL) != NULL &&
	    (rc = rigconf_backend_set(c, "rig", "scene", o->scene_path, err, errlen)) < 0)
		return rc;
	if (o->report_dir != NULL)
		snprintf(c->report_dir, sizeof c->report_dir, "%s", o->report_dir);
	if (o->have_seed)
		c->seed = o->seed;
	if ((rc = recipe_load(r, o->recipe_path, err, errlen)) < 0)
		return rc;
	return safety_check_recipe(c, r, err, errlen);
}

int
run_open_driver(const struct rigconf *c, struct drv **d, char *err, size_t errlen)
{
	/* The backend's own settings go as the config parsed them. */
	struct drv_config dc = {
		.seed = c->seed,
		.time_scale = c->clock == CLOCK_SCALED ? c->clock_scale : 1.0,
		.conf = c->drv_conf,
	};

	if (c->clock == CLOCK_VIRTUAL && (c->drv == NULL || !c->drv->virtual_clock)) {
		snprintf(err, errlen, "%s: [clock] mode = virtual needs backend sim (backend is '%s')",
			 c->path, c->backend);
		return RUN_BADINPUT;
	}
	return drv_open(d, c->backend, &dc, err, errlen) < 0 ? RUN_BADINPUT : 0;
}

int
run_make_dirs(const struct rigconf *c, char *err, size_t errlen)
{
	char dir[1024];

	if (parent_dir(c->db_path, dir, sizeof dir) < 0 || make_dirs(dir, err, errlen) < 0 ||
	    make_dirs(c->report_dir, err, errlen) < 0)
		return RUN_IOERR;
	return 0;
}

/* Which file a path names: its device and inode when it exists, else the
 * real path of its directory and its last name. */
struct ident {
	const char *what, *path;
	int         written;           /* fracrig writes or removes it */
	int         exists;
	dev_t       dev;
	ino_t       ino;
	char        real[PATH_MAX + 256];
};

static void
ident_of(struct ident *d, const char *what, const char *path, int written)
{
	struct stat sb;
	char dir[PATH_MAX], rdir[PATH_MAX];
	const char *base;

	d->what = what;
	d->path = path;
	d->written = written;
	d->exists = stat(path, &sb) == 0;
	if (d->exists) {
		d->dev = sb.st_dev;
		d->ino = sb.st_ino;
		return;
	}
	base = strrchr(path, '/');
	if (base == NULL) {
		snprintf(dir, sizeof dir, ".");
		base = path;
	} else {
		snprintf(dir, sizeof dir, "%.*s", base == path ? 1 : (int)(base - path), path);
		base++;
	}
	if (realpath(dir, rdir) != NULL)
		snprintf(d->real, sizeof d->real, "%s/%s", rdir, base);
	else
		snprintf(d->real, sizeof d->real, "%s", path);
}

static int
same_file(const struct ident *a, const struct ident *b)
{
	if (a->exists != b->exists)
		return 0;
	return a->exists ? a->dev == b->dev && a->ino == b->ino : strcmp(a->real, b->real) == 0;
}

int
run_check_paths(const struct rigconf *c, int with_socket, char *err, size_t errlen)
{
	static const char *const journal[] = { "-journal", "-wal", "-shm" };
	char jpath[3][600], what[8][80];
	struct ident id[16];
	size_t n = 0, nwhat = 0;

	ident_of(&id[n++], "[database] path", c->db_path, 1);
	for (int k = 0; k < 3; k++) {
		snprintf(jpath[k], sizeof jpath[k], "%s%s", c->db_path, journal[k]);
		ident_of(&id[n++], "the database's journal", jpath[k], 1);
	}
	ident_of(&id[n++], "[database] reports", c->report_dir, 1);
	ident_of(&id[n++], "[daemon] lock", c->lock_path, 1);
	if (with_socket)
		ident_of(&id[n++], "[daemon] socket", c->socket_path, 1);
	ident_of(&id[n++], "the config", c->path, 0);
	if (c->upload_token_file[0] != '\0')
		ident_of(&id[n++], "[upload] token_file", c->upload_token_file, 0);
	/* The files the backend reads: its text settings. */
	for (size_t i = 0; c->drv != NULL && c->drv_conf != NULL && i < c->drv->nkeys &&
			   n < sizeof id / sizeof id[0] && nwhat < sizeof what / sizeof what[0]; i++) {
		const struct conf_key *k = &c->drv->keys[i];
		const char *v = (const char *)c->drv_conf + k->offset;

		if (k->type != CONF_STRING || v[0] == '\0')
			continue;
		snprintf(what[nwhat], sizeof what[nwhat], "[%s] %s", k->section, k->key);
		ident_of(&id[n++], what[nwhat++], v, 0);
	}
	for (size_t i = 0; i < n; i++) {
		for (size_t j = i + 1; j < n; j++) {
			if (!(id[i].written || id[j].written) || !same_file(&id[i], &id[j]))
				continue;
			/* The journals share the database's prefix by design. */
			if (i == 0 && j < 4)
				continue;
			snprintf(err, errlen, "%s: %s '%s' and %s '%s' name the same file "
				 "(each must be its own; refusing to start rather than overwrite one)",
				 c->path, id[i].what, id[i].path, id[j].what, id[j].path);
			return FR_EINVAL;
		}
	}
	return 0;
}

/* A file already at the lock's path is ours to take over only if it looks
 * like a lock: a regular file, empty or holding a pid. */
static int
looks_like_lock(int fd, char *pid, size_t n)
{
	struct stat sb;
	ssize_t r;

	pid[0] = '\0';
	if (fstat(fd, &sb) < 0 || !S_ISREG(sb.st_mode) || sb.st_size > 24)
		return 0;
	if ((r = pread(fd, pid, n - 1, 0)) < 0)
		return 0;
	pid[r] = '\0';
	for (ssize_t i = 0; i < r; i++)
		if (!((pid[i] >= '0' && pid[i] <= '9') || (pid[i] == '\n' && i == r - 1)))
			return 0;
	pid[strcspn(pid, "\n")] = '\0';
	return 1;
}

int
run_lock_rig(struct run_lock *l, const char *path, char *err, size_t errlen)
{
	struct flock fl = { .l_type = F_WRLCK, .l_whence = SEEK_SET };
	char pid[32], old[32];
	struct stat sb;
	int fd;

	char dir[1024];

	snprintf(l->path, sizeof l->path, "%s", path);
	l->created = 0;
	/* Its directory is made like the database's (var/ on a fresh
	 * checkout). */
	if (parent_dir(path, dir, sizeof dir) < 0 || make_dirs(dir, err, errlen) < 0)
		return FR_EIO;
	fd = open(path, O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, 0644);
	if (fd >= 0)
		l->created = 1;
	else if (errno == EEXIST)
		fd = open(path, O_RDWR | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK | O_NOCTTY);
	if (fd < 0) {
		snprintf(err, errlen, "lock file '%.300s': %s%s", path, strerror(errno),
			 errno == ELOOP ? " (a symbolic link: not a lock file)" : "");
		return errno == ELOOP ? FR_EINVAL : FR_EIO;
	}
	if (!l->created && !looks_like_lock(fd, old, sizeof old)) {
		snprintf(err, errlen, "lock file '%.300s' exists and is not a lock (expected an empty "
			 "file or a pid): refusing to overwrite it; check [daemon] lock", path);
		close(fd);
		return FR_EINVAL;
	}
	if (fcntl(fd, F_SETLK, &fl) < 0) {
		if (l->created || !looks_like_lock(fd, old, sizeof old))
			old[0] = '\0';
		snprintf(err, errlen, "another fracrigd or fracrig run (pid %.20s) holds the lock "
			 "'%.300s' for this rig", old[0] ? old : "?", path);
		close(fd);
		/* Even one we created stays: the holder opened it first. */
		l->created = 0;
		return FR_ESTATE;
	}
	if (fstat(fd, &sb) == 0) {
		l->dev = sb.st_dev;
		l->ino = sb.st_ino;
	}
	snprintf(pid, sizeof pid, "%ld\n", (long)getpid());
	/* Held and checked: the file is a lock, so it may be rewritten. */
	if (ftruncate(fd, 0) < 0 || pwrite(fd, pid, strlen(pid), 0) != (ssize_t)strlen(pid))
		fprintf(stderr, "lock file '%s': cannot write the pid: %s\n", path, strerror(errno));
	l->rig_fd = fd;
	return 0;
}

int
run_lock_db(struct run_lock *l, const char *db_path, char *err, size_t errlen)
{
	struct stat sb;
	int fd;

	/* Created empty if absent (SQLite takes an empty file as a new
	 * database); a path that cannot be opened is left to store_open's
	 * own message. */
	fd = open(db_path, O_RDONLY | O_CREAT | O_CLOEXEC | O_NONBLOCK | O_NOCTTY, 0644);
	if (fd < 0)
		return 0;
	if (fstat(fd, &sb) < 0 || !S_ISREG(sb.st_mode)) {
		snprintf(err, errlen, "database '%.300s': not a regular file", db_path);
		close(fd);
		return FR_EINVAL;
	}
	if (flock(fd, LOCK_EX | LOCK_NB) < 0) {
		int e = errno;
		close(fd);
		if (e == EWOULDBLOCK) {
			snprintf(err, errlen, "database '%.300s' is being written by another fracrigd or "
				 "fracrig run (one writer per database)", db_path);
			return FR_ESTATE;
		}
		snprintf(err, errlen, "database '%.300s': cannot lock: %s", db_path, strerror(e));
		return FR_EIO;
	}
	l->db_fd = fd;
	return 0;
}

void
run_unlock_db(struct run_lock *l)
{
	if (l->db_fd >= 0)
		close(l->db_fd);
	l->db_fd = -1;
}

void
run_unlock(struct run_lock *l)
{
	struct stat sb;

	run_unlock_db(l);
	if (l->rig_fd < 0)
		return;
	if (l->created && lstat(l->path, &sb) == 0 && S_ISREG(sb.st_mode) &&
	    sb.st_dev == l->dev && sb.st_ino == l->ino)
		unlink(l->path);
	close(l->rig_fd);
	l->rig_fd = -1;
	l->created = 0;
}

/* Parsed from the text itself: a stored recipe or config never goes
 * through a file (which could be raced, or fail on a full /tmp). */
int
run_recipe_from_text(struct recipe *r, const char *text, const char *path,
		     char *err, size_t errlen)
{
	return recipe_load_text(r, path != NULL ? path : "(stored recipe)", text, err, errlen);
}

int
run_rigconf_from_text(struct rigconf *c, const char *text, const char *path,
		      char *err, size_t errlen)
{
	return rigconf_load_text(c, path != NULL ? path : "(stored config)", text, err, errlen);
}

int
run_ctx_start(struct run_ctx *x, struct rigconf *c, struct store *st,
	      struct recipe *r, struct drv *d, const char *name,
	      char *err, size_t errlen)
{
	struct store_test t = { 0 };
	const char *scene_path;
	char *scene = NULL, hash[17] = "";
	int rc;

	memset(x, 0, sizeof *x);
	x->c = c;
	x->st = st;
	x->r = *r;              /* moved: x owns r's text now */
	memset(r, 0, sizeof *r);
	x->d = d;
	/* The scene goes into the test's row, so that its report and replay
	 * never read the file again (it may have changed by then). */
	scene_path = rigconf_backend_field(c, "rig", "scene", NULL);
	if (strcmp(d->ops->name, "sim") == 0 && scene_path != NULL && scene_path[0] != '\0') {
		if (scene_bundle(scene_path, &scene, err, errlen) < 0)
			return RUN_BADINPUT;
		snprintf(hash, sizeof hash, "%016llx", (unsigned long long)scene_hash64(scene));
	}
	t.name = name != NULL ? (char *)name : x->r.name;
	t.operator_name = x->r.operator_name;
	t.sample = x->r.sample;
	t.recipe_path = x->r.path;
	t.recipe_text = x->r.text;
	t.config_path = c->path;
	t.config_text = c->text;
	t.backend = (char *)d->ops->name;
	t.scene_path = (char *)(scene_path != NULL ? scene_path : "");
	t.software_version = "fracrig " FRACRIG_VERSION;
	t.proppant = join(x->r.mesh, x->r.proppant_type);
	t.fluid = x->r.fluid;
	t.seed = (int64_t)c->seed;
	t.tick_s = x->r.tick;
	t.cell_length = x->r.length;
	t.cell_width = x->r.width;
	t.fines_fraction = recipe_max_fines(&x->r);
	t.scene_text = scene;
	t.scene_hash = scene != NULL ? hash : NULL;
	rc = store_test_begin(st, &t);
	free(scene);
	free(t.proppant);
	free(t.uuid);
	if (rc < 0) {
		snprintf(err, errlen, "%s", store_errmsg(st));
		return RUN_IOERR;
	}
	x->test_id = t.id;
	if (seq_new(&x->q, &x->r, c, d, st, t.id, err, errlen) < 0) {
		(void)store_test_finish(st, t.id, "failed", err);
		return RUN_IOERR;
	}
	clock_start(&x->clk, c->clock, c->clock_scale);
	store_set_commit_interval(st, run_commit_interval(c->clock));
	return 0;
}

/* The first stage a restart must run again: the first without a result. */
static int
restart_stage(struct store *st, int64_t id, size_t n_stages, size_t *k)
{
	struct store_result *res = NULL;
	size_t n = 0;
	int rc;

	if ((rc = store_results_get(st, id, &res, &n)) < 0)
		return rc;
	*k = 0;
	for (size_t i = 0; i < n; i++)
		if ((size_t)res[i].stage_idx == *k)
			(*k)++;
	if (*k > n_stages)
		*k = n_stages;
	free(res);
	return 0;
}

int
run_ctx_resume(struct run_ctx *x, struct rigconf *c, struct store *st,
	       int64_t test_id, char *err, size_t errlen)
{
	struct store_test t = { 0 };
	int64_t tick = -1;
	double t_last = 0;
	int rc, code = RUN_IOERR;

	memset(x, 0, sizeof *x);
	x->c = c;
	x->st = st;
	x->test_id = test_id;
	if (store_test_get(st, test_id, &t) < 0) {
		snprintf(err, errlen, "%s", store_errmsg(st));
		return RUN_IOERR;
	}
	code = RUN_BADINPUT;
	if ((rc = run_recipe_from_text(&x->r, t.recipe_text, t.recipe_path, err, errlen)) < 0 ||
	    (rc = safety_check_recipe(c, &x->r, err, errlen)) < 0 ||
	    (rc = run_open_driver(c, &x->d, err, errlen)) < 0)
		goto out;
	code = RUN_IOERR;
	rc = store_last_frame(st, test_id, &tick, &t_last);
	if (rc < 0 && rc != FR_ENOTFOUND) {
		snprintf(err, errlen, "%s", store_errmsg(st));
		goto out;
	}
	if ((rc = restart_stage(st, test_id, x->r.n_stages, &x->resumed_at)) < 0) {
		snprintf(err, errlen, "%s", store_errmsg(st));
		goto out;
	}
	if (seq_new(&x->q, &x->r, c, x->d, st, test_id, err, errlen) < 0 ||
	    seq_restart_at(x->q, x->resumed_at, tick + 1, err, errlen) < 0)
		goto out;
	/* Test time goes on from the last committed frame: the frames stay one
	 * continuous series, and the outage is an event, not a gap. */
	clock_start_at(&x->clk, c->clock, c->clock_scale, tick < 0 ? 0 : t_last + x->r.tick);
	store_set_commit_interval(st, run_commit_interval(c->clock));
	code = 0;
out:
	store_test_clear(&t);
	return code;
}

int
run_ctx_finish(struct run_ctx *x, const char *status, const char *reason,
	       struct run_outcome *out, char *err, size_t errlen)
{
	int done = x->q != NULL && seq_state(x->q) == SEQ_DONE && status == NULL;
	char why[FR_ERRLEN];

	/* The recipe stopped the test at a stage it could not reduce: the
	 * rig unloaded normally, but the test is 'failed', not completed. */
	if (done && seq_failed(x->q)) {
		done = 0;
		status = "failed";
	}
	if (status == NULL)
		status = done ? "completed" : "aborted";
	if (reason == NULL && !done && x->q != NULL && seq_reason(x->q)[0] != '\0') {
		snprintf(why, sizeof why, "%s", seq_reason(x->q));
		reason = why;
	}
	if (out != NULL) {
		out->completed = out->recorded = out->reports = 0;
		out->test_id = x->test_id;
		out->ticks = x->q != NULL ? seq_ticks(x->q) : 0;
		snprintf(out->db_path, sizeof out->db_path, "%s", store_path(x->st));
	}
	/* With [upload], the JSON report enters the outbox in the transaction
	 * that completes the test (h-report, store.h). */
	if ((done && x->c->upload_url[0] != '\0' ?
	     store_test_finish_enqueue(x->st, x->test_id, status, NULL, report_payload, NULL) :
	     store_test_finish(x->st, x->test_id, status, done ? NULL : reason)) < 0) {
		/* A full database (or disk) must not leave the test "running":
		 * drop what did not fit, make room, and record it aborted with
		 * the reason.  If even that fails, say exactly that. */
		char first[FR_ERRLEN];

		snprintf(first, sizeof first, "%s", store_errmsg(x->st));
		if (store_make_room(x->st) == 0 &&
		    store_test_finish(x->st, x->test_id, "aborted",
				      !done && reason != NULL ? reason : first) == 0) {
			snprintf(err, errlen, "test %lld recorded as aborted: the database could not "
				 "be written (a full disk or a file size limit?): %s", (long long)x->test_id,
				 !done && reason != NULL ? reason : first);
			if (out != NULL)
				out->recorded = 1;
			return RUN_IOERR;
		}
		snprintf(err, errlen, "%s; test %lld could not be recorded as finished (%s): the "
			 "database still calls it running until fracrigd's next start marks it",
			 first, (long long)x->test_id, store_errmsg(x->st));
		return RUN_IOERR;
	}
	if (out != NULL)
		out->recorded = 1;
	if (!done) {
		/* An aborted or failed test keeps its reports too: the stages it
		 * measured before it stopped, and (in the JSON and HTML) the
		 * events that say why.  Best effort: the database has it all, and
		 * the reason below matters more than a file. */
		char json[1024], csv[1024], html[1024], rerr[FR_ERRLEN];

		snprintf(json, sizeof json, "%s/test-%lld.json", x->c->report_dir, (long long)x->test_id);
		snprintf(csv, sizeof csv, "%s/test-%lld.csv", x->c->report_dir, (long long)x->test_id);
		snprintf(html, sizeof html, "%s/test-%lld.html", x->c->report_dir, (long long)x->test_id);
		if (make_dirs(x->c->report_dir, rerr, sizeof rerr) == 0 &&
		    report_write_file(x->st, &x->test_id, 1, REPORT_JSON, json, rerr, sizeof rerr) == 0 &&
		    report_write_file(x->st, &x->test_id, 1, REPORT_CSV, csv, rerr, sizeof rerr) == 0 &&
		    report_write_file(x->st, &x->test_id, 1, REPORT_HTML, html, rerr, sizeof rerr) == 0 &&
		    out != NULL) {
			out->reports = 1;
			snprintf(out->json_path, sizeof out->json_path, "%s", json);
			snprintf(out->csv_path, sizeof out->csv_path, "%s", csv);
			snprintf(out->html_path, sizeof out->html_path, "%s", html);
		}
		snprintf(err, errlen, "test %lld %s: %s", (long long)x->test_id, status,
			 reason != NULL ? reason : "not completed");
		return RUN_INCOMPLETE;
	}
	{
		char json[1024], csv[1024], html[1024];
		snprintf(json, sizeof json, "%s/test-%lld.json", x->c->report_dir, (long long)x->test_id);
		snprintf(csv, sizeof csv, "%s/test-%lld.csv", x->c->report_dir, (long long)x->test_id);
		snprintf(html, sizeof html, "%s/test-%lld.html", x->c->report_dir, (long long)x->test_id);
		if (out != NULL) {
			out->completed = out->reports = 1;
			snprintf(out->json_path, sizeof out->json_path, "%s", json);
			snprintf(out->csv_path, sizeof out->csv_path, "%s", csv);
			snprintf(out->html_path, sizeof out->html_path, "%s", html);
		}
		if (make_dirs(x->c->report_dir, err, errlen) < 0 ||
		    report_write_file(x->st, &x->test_id, 1, REPORT_JSON, json, err, errlen) < 0 ||
		    report_write_file(x->st, &x->test_id, 1, REPORT_CSV, csv, err, errlen) < 0 ||
		    report_write_file(x->st, &x->test_id, 1, REPORT_HTML, html, err, errlen) < 0) {
			/* The test is completed in the database; its files are not.
			 * Both say so: an alarm event, and the caller's message. */
			char rerr[FR_ERRLEN];

			snprintf(rerr, sizeof rerr, "%s", err);
			(void)store_event(x->st, x->test_id, NAN, "alarm", "report",
					  "reports not written: %s", rerr);
			snprintf(err, errlen, "test %lld completed, but its reports were not written: "
				 "%s (write them again with 'fracrig report %lld --format json|csv|html "
				 "-o FILE')", (long long)x->test_id, rerr, (long long)x->test_id);
			return RUN_IOERR;
		}
	}
	return RUN_OK;
}

double
run_commit_interval(enum clock_mode mode)
{
	return mode == CLOCK_VIRTUAL ? 60.0 : 1.0;
}

int
run_ctx_ended(const struct run_ctx *x)
{
	enum seq_state s = seq_state(x->q);

	return s == SEQ_DONE || s == SEQ_ABORTED;
}

int
run_ctx_step(struct run_ctx *x, int wait)
{
	int rc;

	if (run_ctx_ended(x))
		return 0;
	/* < 0 only when the tick aborted the test (seq_reason says why). */
	rc = seq_tick(x->q, clock_now(&x->clk));
	if (x->on_tick != NULL)
		x->on_tick(x->tick_user, x);
	if (rc < 0 || run_ctx_ended(x))
		return 0;
	rc = wait ? clock_tick(&x->clk, x->d, x->r.tick) : clock_step(&x->clk, x->d, x->r.tick);
	if (rc < 0) {
		/* the engineer's first question: where in the test it stopped */
		char why[FR_ERRLEN + 128], at[96];

		seq_where(x->q, at, sizeof at);
		snprintf(why, sizeof why, "%s: driver: %s", at, x->d->err);
		seq_abort(x->q, clock_now(&x->clk), why);
		return 0;
	}
	return 1;
}

int
run_ctx_loop(struct run_ctx *x, volatile sig_atomic_t *stop)
{
	while (!run_ctx_ended(x)) {
		if (stop != NULL && *stop) {
			seq_abort(x->q, clock_now(&x->clk), "interrupted by a signal");
			break;
		}
		(void)run_ctx_step(x, 1);
	}
	return seq_state(x->q) == SEQ_DONE ? 0 : FR_EABORT;
}

void
run_ctx_clear(struct run_ctx *x)
{
	if (x == NULL)
		return;
	seq_free(x->q);
	drv_close(x->d);
	recipe_clear(&x->r);
	memset(x, 0, sizeof *x);
}

int
run_test(const struct run_opts *o, struct run_outcome *out, char *err, size_t errlen)
{
	struct rigconf c = { 0 };
	struct recipe r = { 0 };
	struct store *st = NULL;
	struct drv *d = NULL;
	struct run_ctx x = { 0 };
	struct run_lock lk = RUN_LOCK_INIT;
	struct progress prog = { o->quiet };
	double w0;
	int rc, code = RUN_BADINPUT;

	memset(out, 0, sizeof *out);
	if ((rc = check_inputs(o, &c, &r, err, errlen)) < 0 ||
	    (rc = run_check_paths(&c, 0, err, errlen)) < 0)
		goto done;
	/* A real rig has one driver at a time, fracrigd's or ours.  The
	 * simulator is private to each process: two runs on it share nothing
	 * but a database, which has its own lock below. */
	code = RUN_IOERR;
	if (!c.drv->virtual_clock && run_lock_rig(&lk, c.lock_path, err, errlen) < 0)
		goto done;
	code = RUN_BADINPUT;
	/* The driver (and for sim, the scene) is input too: open it before
	 * anything touches the disk. */
	if ((code = run_open_driver(&c, &d, err, errlen)) != 0)
		goto done;
	code = RUN_IOERR;
	snprintf(out->db_path, sizeof out->db_path, "%s", c.db_path);
	if (run_make_dirs(&c, err, errlen) != 0)
		goto done;
	if (run_lock_db(&lk, c.db_path, err, errlen) < 0 ||
	    (rc = store_open(&st, c.db_path, err, errlen)) < 0)
		goto done;
	code = run_ctx_start(&x, &c, st, &r, d, NULL, err, errlen);
	d = NULL;               /* x owns it, even on failure */
	if (x.test_id > 0)
		out->test_id = x.test_id;
	if (code != 0)
		goto done;
	seq_on_stage(x.q, on_stage, &prog);
	if (!o->quiet) {
		printf("test %lld: %s (%zu stages, backend %s, database %s)\n",
		       (long long)x.test_id, x.r.name, x.r.n_stages, c.backend, c.db_path);
		fflush(stdout);
	}
	w0 = fr_mono_s();
	(void)run_ctx_loop(&x, o->stop);
	out->wall_s = fr_mono_s() - w0;
	code = run_ctx_finish(&x, NULL, NULL, out, err, errlen);
	out->wall_s = fr_mono_s() - w0;
	snprintf(out->db_path, sizeof out->db_path, "%s", c.db_path);
	if (code == RUN_INCOMPLETE)
		snprintf(err, errlen, "test %lld %s: %s", (long long)x.test_id,
			 seq_failed(x.q) ? "failed" : "aborted",
			 seq_reason(x.q)[0] ? seq_reason(x.q) : "not completed");
done:
	run_ctx_clear(&x);
	drv_close(d);
	store_close(st);
	run_unlock(&lk);        /* after store_close: see run_lock_db */
	recipe_clear(&r);
	rigconf_clear(&c);
	return code;
}
