/* replay.c -- re-reduce, re-drive and import recorded tests. */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "config.h"
#include "drv_replay.h"
#include "err.h"
#include "log.h"
#include "recipe.h"
#include "reduce.h"
#include "replay.h"
#include "run.h"
#include "safety.h"
#include "seq.h"
#include "units.h"

/* The recipe and rig config a test was run with, from their stored text. */
static int
load_stored(struct store *st, int64_t id, struct store_test *t, struct recipe *r,
	    struct rigconf *c, char *err, size_t errlen)
{
	int rc;

	if ((rc = store_test_get(st, id, t)) < 0) {
		snprintf(err, errlen, "%s", store_errmsg(st));
		return rc;
	}
	if ((rc = run_recipe_from_text(r, t->recipe_text, t->recipe_path, err, errlen)) < 0)
		return rc;
	return run_rigconf_from_text(c, t->config_text, t->config_path, err, errlen);
}

/* Equal, or both not a number (a permeability with no width): NaN is
 * never == itself, which made identical results count as different. */
static int
same(double a, double b)
{
	return a == b || (isnan(a) && isnan(b));
}

/* "To the last digit": the numbers a report prints, bit for bit. */
static int
same_result(const struct store_result *a, const struct store_result *b)
{
	return a->n == b->n && same(a->conductivity, b->conductivity) &&
	       same(a->permeability, b->permeability) && same(a->dp, b->dp) &&
	       same(a->uncertainty_pct, b->uncertainty_pct) && same(a->flow, b->flow) &&
	       a->window_start == b->window_start && a->window_end == b->window_end;
}

int
replay_reduce(struct store *st, int64_t id, size_t *n_stages, size_t *n_same,
	      char *err, size_t errlen)
{
	struct store_test t = { 0 };
	struct recipe r = { 0 };
	struct rigconf c = { 0 };
	struct reduce_params p;
	struct store_result *old = NULL;
	struct frame *f = NULL;
	size_t n = 0, nf;
	int rc;

	*n_stages = *n_same = 0;
	if ((rc = load_stored(st, id, &t, &r, &c, err, errlen)) < 0)
		goto out;
	seq_reduce_params(&r, &c, &p);
	if ((rc = store_results_get(st, id, &old, &n)) < 0) {
		snprintf(err, errlen, "%s", store_errmsg(st));
		goto out;
	}
	for (size_t i = 0; i < n; i++) {
		struct store_result res;
		memset(&res, 0, sizeof res);
		rc = store_frames_get(st, id, old[i].window_start, old[i].window_end, &f, &nf);
		if (rc < 0) {
			snprintf(err, errlen, "%s", store_errmsg(st));
			goto out;
		}
		if ((rc = reduce_window(&p, f, nf, &res, err, errlen)) < 0)
			goto out;
		free(f);
		f = NULL;
		/* What the sequencer, not the reduction, knew. */
		res.test_id = id;
		res.stage_idx = old[i].stage_idx;
		res.drift = old[i].drift;
		res.time_at_stress = old[i].time_at_stress;
		res.flags |= old[i].flags & RESULT_UNSTABLE;
		if ((rc = store_result_put(st, &res)) < 0) {
			snprintf(err, errlen, "%s", store_errmsg(st));
			goto out;
		}
		*n_same += same_result(&res, &old[i]);
	}
	*n_stages = n;
	(void)store_event(st, id, NAN, "info", "reduce",
			  "re-reduced from the raw samples with %s: %zu of %zu stages identical",
			  REDUCE_METHOD, *n_same, n);
	rc = 0;
out:
	free(f);
	free(old);
	store_test_clear(&t);
	recipe_clear(&r);
	rigconf_clear(&c);
	return rc;
}

static int
compare_results(struct store *st, int64_t a, int64_t b, size_t *n_stages, size_t *n_same,
		char *err, size_t errlen)
{
	struct store_result *ra = NULL, *rb = NULL;
	size_t na = 0, nb = 0;
	int rc = 0;

	if (store_results_get(st, a, &ra, &na) < 0 || store_results_get(st, b, &rb, &nb) < 0) {
		snprintf(err, errlen, "%s", store_errmsg(st));
		rc = FR_EDB;
		goto out;
	}
	*n_stages = na;
	*n_same = 0;
	for (size_t i = 0; i < na && i < nb; i++)
		*n_same += ra[i].stage_idx == rb[i].stage_idx && same_result(&ra[i], &rb[i]);
out:
	free(ra);
	free(rb);
	return rc;
}

/* The daemon's restarts in the recording: the stage (0-based) it resumed
 * at, the first tick and the test time of each new life. */
struct restart {
	size_t  k;
	int64_t tick;
	double  t;
};

static int
restarts_get(struct store *st, int64_t id, struct restart **out, size_t *n)
{
	struct store_event *ev = NULL;
	size_t nev = 0;

	*out = NULL;
	*n = 0;
	if (store_events_get(st, id, &ev, &nev) < 0)
		return FR_EDB;
	if (nev > 0 && (*out = calloc(nev, sizeof **out)) == NULL) {
		free(ev);
		return FR_ENOMEM;
	}
	for (size_t i = 0; i < nev; i++) {
		size_t k;
		long long tick;
		if (strcmp(ev[i].kind, "restart") == 0 &&
		    sscanf(ev[i].msg, RUN_RESTART_FMT, &k, &tick) == 2 && k > 0) {
			(*out)[*n].k = k - 1;
			(*out)[*n].tick = tick;
			(*out)[(*n)++].t = ev[i].t;
		}
	}
	free(ev);
	return 0;
}

/* The operator's commands in the recording (fracrigd's pause, resume and
 * abort), at the test time they took effect: the daemon runs a command
 * between two ticks, at the time of the tick that follows. */
enum op_kind { OP_PAUSE, OP_RESUME, OP_ABORT };

struct op {
	enum op_kind kind;
	double       t;
	char         msg[256];
};

static int
ops_get(struct store *st, int64_t id, struct op **out, size_t *n)
{
	struct store_event *ev = NULL;
	size_t nev = 0;

	*out = NULL;
	*n = 0;
	if (store_events_get(st, id, &ev, &nev) < 0)
		return FR_EDB;
	if (nev > 0 && (*out = calloc(nev, sizeof **out)) == NULL) {
		free(ev);
		return FR_ENOMEM;
	}
	for (size_t i = 0; i < nev; i++) {
		struct op *o = &(*out)[*n];
		/* seq.c's own pause events ("pump stopped") are not commands. */
		if (strcmp(ev[i].kind, "pause") == 0 && strncmp(ev[i].msg, "paused in", 9) == 0)
			o->kind = OP_PAUSE;
		else if (strcmp(ev[i].kind, "resume") == 0 && strncmp(ev[i].msg, "resumed at", 10) == 0)
			o->kind = OP_RESUME;
		else if (strcmp(ev[i].kind, "abort") == 0)
			o->kind = OP_ABORT;
		else
			continue;
		o->t = ev[i].t;
		snprintf(o->msg, sizeof o->msg, "%s", ev[i].msg);
		(*n)++;
	}
	free(ev);
	return 0;
}

/* Apply the commands due at test time t, as fracrigd did before that tick. */
static int
redo_ops(struct run_ctx *x, const struct op *ops, size_t nops, size_t *oi, double t,
	 char *err, size_t errlen)
{
	int rc = 0;

	while (*oi < nops && ops[*oi].t <= t + 1e-6) {
		const struct op *o = &ops[(*oi)++];
		if (o->t < t - 1e-6)
			continue;       /* before this life of the sequencer */
		if (o->kind == OP_PAUSE)
			rc = seq_pause(x->q, t, x->c->pause_rampdown, err, errlen);
		else if (o->kind == OP_RESUME)
			rc = seq_resume(x->q, t, err, errlen);
		else
			seq_abort(x->q, t, o->msg);
		if (rc < 0)
			return rc;
	}
	return 0;
}

/* Re-drive a restart as fracrigd did it: a fresh rig (the backend
 * reopened at the new life's first frame) in its safe state, and a new
 * sequencer continuing at the stage, on a clock going on from there. */
static int
redo_restart(struct run_ctx *x, struct drv_config *dc, const struct restart *rs,
	     char *err, size_t errlen)
{
	struct drv_replay_conf rp = *(const struct drv_replay_conf *)dc->conf;
	struct drv_config at = *dc;
	struct drv *d = NULL;
	int rc;

	seq_free(x->q);
	x->q = NULL;
	drv_close(x->d);
	x->d = NULL;
	rp.t0 = rs->t;          /* the same recording, from the restart on */
	at.conf = &rp;
	if ((rc = drv_open(&d, "replay", &at, err, errlen)) < 0)
		return rc;
	x->d = d;
	if ((rc = safety_safe_state(x->c, d, NULL, x->r.ramp, err, errlen)) < 0 ||
	    (rc = seq_new(&x->q, &x->r, x->c, d, x->st, x->test_id, err, errlen)) < 0 ||
	    (rc = seq_restart_at(x->q, rs->k, rs->tick, err, errlen)) < 0)
		return rc;
	clock_start_at(&x->clk, x->c->clock, x->c->clock_scale, rs->t);
	return 0;
}

void
replay_end_of_recording(struct run_ctx *x, int64_t n_frames)
{
	struct seq *q = x->q;
	const struct frame *f = seq_last_frame(q);
	const struct store_stage *g = seq_stage(q);
	enum seq_state s = seq_state(q);
	double t = clock_now(&x->clk);
	char why[FR_ERRLEN], at[32] = "no reading", target[32] = "?";

	if (s == SEQ_DONE || s == SEQ_ABORTED)
		return;
	if (f != NULL && isfinite(f->v[CH_STRESS]))
		units_format(f->v[CH_STRESS], UNITS_PRESSURE, "MPa", 4, at, sizeof at);
	if (s == SEQ_UNLOAD) {
		snprintf(why, sizeof why, "the recording ends after %lld frames (t = %.0f s) in the "
			 "unload, at %s: every stage was measured; the unload is not in the recording",
			 (long long)n_frames, t, at);
		(void)seq_end_unrecorded(q, t, why);
		return;
	}
	if (s == SEQ_PREPARE) {
		snprintf(why, sizeof why, "the recording ends after %lld frames (t = %.0f s) in prepare, "
			 "before stage 1: the temperature or the flow never reached the recipe's",
			 (long long)n_frames, t);
	} else {
		units_format(g->stress_target, UNITS_PRESSURE, "MPa", 4, target, sizeof target);
		snprintf(why, sizeof why, "the recording ends after %lld frames (t = %.0f s) inside "
			 "stage %zu/%zu (%s, stress %s, target %s): the stage has no result",
			 (long long)n_frames, t, seq_stage_index(q) + 1, x->r.n_stages,
			 seq_state_name(s), at, target);
	}
	seq_abort(q, t, why);
}

/* run_ctx_loop, with the recording's restarts and the operator's commands
 * done at their ticks, and its end (n_frames) handled as an end, not as a
 * driver failure.  < 0 only when a restart could not be redone. */
static int
drive_loop(struct run_ctx *x, struct drv_config *dc, const struct restart *rs, size_t nrs,
	   const struct op *ops, size_t nops, int64_t n_frames, char *err, size_t errlen)
{
	size_t ri = 0, oi = 0;
	int rc;

	while (!run_ctx_ended(x)) {
		if (seq_ticks(x->q) >= n_frames && !(ri < nrs && seq_ticks(x->q) == rs[ri].tick)) {
			replay_end_of_recording(x, n_frames);
			break;
		}
		if (ri < nrs && seq_ticks(x->q) == rs[ri].tick) {
			if ((rc = redo_restart(x, dc, &rs[ri++], err, errlen)) < 0)
				return rc;
		}
		if ((rc = redo_ops(x, ops, nops, &oi, clock_now(&x->clk), err, errlen)) < 0)
			return rc;
		(void)run_ctx_step(x, 1);
	}
	return 0;
}

int
replay_drive(struct store *st, const struct rigconf *cur, int64_t id, const char *as,
	     double speed, int64_t *new_id, size_t *n_stages, size_t *n_same,
	     char *err, size_t errlen)
{
	struct store_test t = { 0 };
	struct recipe r = { 0 };
	struct rigconf c = { 0 };
	struct run_ctx x = { 0 };
	struct drv *d = NULL;
	struct drv_replay_conf rconf = { .store = st, .test = id, .t0 = -1e300 };
	struct drv_config dc = { .conf = &rconf };
	struct restart *rs = NULL;
	struct op *ops = NULL;
	size_t nrs = 0, nops = 0;
	char name[256];
	int rc;

	*new_id = 0;
	if ((rc = load_stored(st, id, &t, &r, &c, err, errlen)) < 0)
		goto out;
	/* The original's limits, accuracies and safe state; this machine's
	 * database and reports; virtual time, or paced. */
	snprintf(c.db_path, sizeof c.db_path, "%s", cur->db_path);
	snprintf(c.report_dir, sizeof c.report_dir, "%s", cur->report_dir);
	c.clock = speed > 0 ? CLOCK_SCALED : CLOCK_VIRTUAL;
	c.clock_scale = speed > 0 ? speed : 1;
	/* A replay checks the daemon; it is not a lab result to upload. */
	c.upload_url[0] = '\0';
	if ((rc = restarts_get(st, id, &rs, &nrs)) < 0 || (rc = ops_get(st, id, &ops, &nops)) < 0) {
		snprintf(err, errlen, "%s", store_errmsg(st));
		goto out;
	}
	/* An imported test's set points are another rig's (drv_replay.c). */
	rconf.nocheck = t.backend != NULL && strcmp(t.backend, "import") == 0;
	if ((rc = drv_open(&d, "replay", &dc, err, errlen)) < 0)
		goto out;
	snprintf(name, sizeof name, "%s", as != NULL ? as : "");
	if (as == NULL)
		snprintf(name, sizeof name, "replay of test %lld: %.200s", (long long)id,
			 t.name != NULL ? t.name : "");
	rc = run_ctx_start(&x, &c, st, &r, d, name, err, errlen);
	d = NULL;
	*new_id = x.test_id;
	if (rc != 0) {
		rc = FR_EDB;
		goto out;
	}
	(void)store_event(st, x.test_id, 0, "info", "replay", "re-driving test %lld from its recording",
			  (long long)id);
	if ((rc = drive_loop(&x, &dc, rs, nrs, ops, nops, t.n_ticks, err, errlen)) < 0 && x.q == NULL) {
		(void)store_test_finish(st, x.test_id, "failed", err);
		goto out;
	}
	if ((rc = run_ctx_finish(&x, NULL, NULL, NULL, err, errlen)) != RUN_OK) {
		rc = rc == RUN_INCOMPLETE ? FR_EABORT : FR_EIO;
		goto out;
	}
	rc = compare_results(st, id, x.test_id, n_stages, n_same, err, errlen);
out:
	free(rs);
	free(ops);
	run_ctx_clear(&x);
	drv_close(d);
	store_test_clear(&t);
	recipe_clear(&r);
	rigconf_clear(&c);
	return rc;
}
