/* run.c -- `fracrig run`: check everything, then run one test to the end. */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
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
#include "safety.h"
#include "seq.h"
#include "store.h"
#include "units.h"

static double
wall_now(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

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
	if (o->scene_path != NULL)
		snprintf(c->scene, sizeof c->scene, "%s", o->scene_path);
	if (o->report_dir != NULL)
		snprintf(c->report_dir, sizeof c->report_dir, "%s", o->report_dir);
	if (o->have_seed)
		c->seed = o->seed;
	if ((rc = recipe_load(r, o->recipe_path, err, errlen)) < 0)
		return rc;
	return safety_check_recipe(c, r, err, errlen);
}

static int
loop(struct seq *q, struct fr_clock *clk, struct drv *d, const struct recipe *r,
     volatile sig_atomic_t *stop)
{
	int rc;

	while (seq_state(q) != SEQ_DONE && seq_state(q) != SEQ_ABORTED) {
		if (stop != NULL && *stop) {
			seq_abort(q, clock_now(clk), "interrupted by a signal");
			return FR_EABORT;
		}
		if ((rc = seq_tick(q, clock_now(clk))) < 0)
			return rc;
		if (seq_state(q) == SEQ_DONE)
			break;
		if ((rc = clock_tick(clk, d, r->tick)) < 0) {
			char why[FR_ERRLEN + 16];
			snprintf(why, sizeof why, "driver: %s", d->err);
			seq_abort(q, clock_now(clk), why);
			return rc;
		}
	}
	return seq_state(q) == SEQ_DONE ? 0 : FR_EABORT;
}

int
run_open_driver(const struct rigconf *c, struct drv **d, char *err, size_t errlen)
{
	struct drv_config dc = {
		.scene_path = c->scene, .seed = c->seed,
		.registers = c->mb_registers, .response_timeout = c->mb_response_timeout,
		.byte_timeout = c->mb_byte_timeout, .stale_time = c->stale_time,
		.backoff_min = c->backoff_min, .backoff_max = c->backoff_max,
		.time_scale = c->clock == CLOCK_SCALED ? c->clock_scale : 1.0,
	};

	if (c->clock == CLOCK_VIRTUAL && strcmp(c->backend, "sim") != 0) {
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

/* Write text to a private temporary file for a loader that reads paths. */
static int
text_file(const char *text, char *tmp, size_t n, char *err, size_t errlen)
{
	const char *dir = getenv("TMPDIR");
	size_t len = strlen(text);
	int fd;

	snprintf(tmp, n, "%s/fracrig-stored-XXXXXX", dir != NULL && dir[0] ? dir : "/tmp");
	if ((fd = mkstemp(tmp)) < 0) {
		snprintf(err, errlen, "cannot write a temporary file '%s': %s", tmp, strerror(errno));
		return FR_EIO;
	}
	if (write(fd, text, len) != (ssize_t)len) {
		snprintf(err, errlen, "cannot write a temporary file '%s': %s", tmp, strerror(errno));
		close(fd);
		unlink(tmp);
		return FR_EIO;
	}
	close(fd);
	return 0;
}

int
run_recipe_from_text(struct recipe *r, const char *text, const char *path,
		     char *err, size_t errlen)
{
	char tmp[512];
	int rc;

	if ((rc = text_file(text, tmp, sizeof tmp, err, errlen)) < 0)
		return rc;
	rc = recipe_load(r, tmp, err, errlen);
	unlink(tmp);
	if (rc == 0 && path != NULL)
		snprintf(r->path, sizeof r->path, "%s", path);
	return rc;
}

int
run_rigconf_from_text(struct rigconf *c, const char *text, const char *path,
		      char *err, size_t errlen)
{
	char tmp[512];
	int rc;

	if ((rc = text_file(text, tmp, sizeof tmp, err, errlen)) < 0)
		return rc;
	rc = rigconf_load(c, tmp, err, errlen);
	unlink(tmp);
	if (rc == 0 && path != NULL)
		snprintf(c->path, sizeof c->path, "%s", path);
	return rc;
}

int
run_ctx_start(struct run_ctx *x, struct rigconf *c, struct store *st,
	      struct recipe *r, struct drv *d, const char *name,
	      char *err, size_t errlen)
{
	struct store_test t = { 0 };
	int rc;

	memset(x, 0, sizeof *x);
	x->c = c;
	x->st = st;
	x->r = *r;              /* moved: x owns r's text now */
	memset(r, 0, sizeof *r);
	x->d = d;
	t.name = name != NULL ? (char *)name : x->r.name;
	t.operator_name = x->r.operator_name;
	t.sample = x->r.sample;
	t.recipe_path = x->r.path;
	t.recipe_text = x->r.text;
	t.config_path = c->path;
	t.config_text = c->text;
	t.backend = (char *)d->ops->name;
	t.scene_path = c->scene;
	t.software_version = "fracrig " FRACRIG_VERSION;
	t.proppant = join(x->r.mesh, x->r.proppant_type);
	t.fluid = x->r.fluid;
	t.seed = (int64_t)c->seed;
	t.tick_s = x->r.tick;
	t.cell_length = x->r.length;
	t.cell_width = x->r.width;
	t.fines_fraction = recipe_max_fines(&x->r);
	rc = store_test_begin(st, &t);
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
		out->test_id = x->test_id;
		out->ticks = x->q != NULL ? seq_ticks(x->q) : 0;
		snprintf(out->db_path, sizeof out->db_path, "%s", store_path(x->st));
	}
	/* With [upload], the JSON report enters the outbox in the transaction
	 * that completes the test (h-report, store.h). */
	if ((done && x->c->upload_url[0] != '\0' ?
	     store_test_finish_enqueue(x->st, x->test_id, status, NULL, report_payload, NULL) :
	     store_test_finish(x->st, x->test_id, status, done ? NULL : reason)) < 0) {
		snprintf(err, errlen, "%s", store_errmsg(x->st));
		return RUN_IOERR;
	}
	if (!done) {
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
			out->completed = 1;
			snprintf(out->json_path, sizeof out->json_path, "%s", json);
			snprintf(out->csv_path, sizeof out->csv_path, "%s", csv);
			snprintf(out->html_path, sizeof out->html_path, "%s", html);
		}
		if (make_dirs(x->c->report_dir, err, errlen) < 0 ||
		    report_write_file(x->st, &x->test_id, 1, REPORT_JSON, json, err, errlen) < 0 ||
		    report_write_file(x->st, &x->test_id, 1, REPORT_CSV, csv, err, errlen) < 0 ||
		    report_write_file(x->st, &x->test_id, 1, REPORT_HTML, html, err, errlen) < 0)
			return RUN_IOERR;
	}
	return RUN_OK;
}

int
run_ctx_loop(struct run_ctx *x, volatile sig_atomic_t *stop)
{
	return loop(x->q, &x->clk, x->d, &x->r, stop);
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
	struct progress prog = { o->quiet };
	double w0;
	int rc, code = RUN_BADINPUT;

	memset(out, 0, sizeof *out);
	if ((rc = check_inputs(o, &c, &r, err, errlen)) < 0)
		goto done;
	/* The driver (and for sim, the scene) is input too: open it before
	 * anything touches the disk. */
	if ((code = run_open_driver(&c, &d, err, errlen)) != 0)
		goto done;
	code = RUN_IOERR;
	snprintf(out->db_path, sizeof out->db_path, "%s", c.db_path);
	if (run_make_dirs(&c, err, errlen) != 0)
		goto done;
	if ((rc = store_open(&st, c.db_path, err, errlen)) < 0)
		goto done;
	/* The commit interval bounds what a crash can lose in test time.  On
	 * the virtual clock a minute of test time passes in milliseconds, so
	 * committing every test second would only buy fsync-free transaction
	 * overhead; batch a minute's frames instead. */
	if (c.clock == CLOCK_VIRTUAL)
		store_set_commit_interval(st, 60.0);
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
	w0 = wall_now();
	(void)loop(x.q, &x.clk, x.d, &x.r, o->stop);
	out->wall_s = wall_now() - w0;
	code = run_ctx_finish(&x, NULL, NULL, out, err, errlen);
	out->wall_s = wall_now() - w0;
	snprintf(out->db_path, sizeof out->db_path, "%s", c.db_path);
	if (code == RUN_INCOMPLETE)
		snprintf(err, errlen, "test %lld %s: %s", (long long)x.test_id,
			 seq_failed(x.q) ? "failed" : "aborted",
			 seq_reason(x.q)[0] ? seq_reason(x.q) : "not completed");
done:
	run_ctx_clear(&x);
	drv_close(d);
	store_close(st);
	recipe_clear(&r);
	rigconf_clear(&c);
	return code;
}
