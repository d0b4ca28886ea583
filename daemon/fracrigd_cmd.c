/* fracrigd_cmd.c -- fracrigd's control commands, the running test's ticks
 * and the stream its watchers see. */
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "cmd.h"
#include "fluid.h"
#include "fracrigd.h"
#include "log.h"
#include "report.h"
#include "safety.h"
#include "util.h"

#define FRAME_PERIOD 0.2     /* wall s between frames sent to watchers */

static void
on_event(void *user, double t, const char *level, const char *kind, const char *msg)
{
	struct dmn *g = user;
	json_t *j;

	if (ctl_watchers(g->ctl) == 0)
		return;
	j = json_pack("{s:s, s:I, s:f, s:s, s:s, s:s}", "type", "event",
		      "test", (json_int_t)g->x.test_id, "t_s", t, "level", level,
		      "kind", kind, "msg", msg);
	ctl_broadcast(g->ctl, j);
	json_decref(j);
}

static void
on_stage(void *user, const struct store_stage *st, const struct store_result *r, size_t n)
{
	struct dmn *g = user;

	if (r != NULL)
		log_info("test %lld stage %d/%zu %s: kw %.6g um2.cm", (long long)g->x.test_id,
			 st->idx + 1, n, st->status, r->conductivity * 1e14);
	else
		log_warnx("test %lld stage %d/%zu %s: no result", (long long)g->x.test_id,
			  st->idx + 1, n, st->status);
}

static void on_tick(void *user, struct run_ctx *x);

void
dmn_attach(struct dmn *g)
{
	g->running = 1;
	g->t_sent = 0;
	seq_on_event(g->x.q, on_event, g);
	seq_on_stage(g->x.q, on_stage, g);
	g->x.on_tick = on_tick;
	g->x.tick_user = g;
}

/* Conductivity so far: Darcy on this frame alone (the stage's reduced
 * value comes at the end of its window). */
static double
kw_now(const struct run_ctx *x, const struct frame *f)
{
	const struct recipe *r = &x->r;
	double mu = r->visc_auto ? fluid_brine_viscosity(f->v[CH_TEMP], r->salinity) : r->viscosity;

	if (!(f->v[CH_DP] > 0) || !(f->v[CH_FLOW] > 0))
		return NAN;
	return mu * f->v[CH_FLOW] * r->length / (r->width * f->v[CH_DP]);
}

/* Rough time left in the current stage, s (NaN when it cannot be told). */
static double
stage_eta(const struct run_ctx *x, double t, const struct frame *f)
{
	const struct recipe *r = &x->r;
	const struct store_stage *st = seq_stage(x->q);
	size_t k = seq_stage_index(x->q);
	double hold;

	if (k >= r->n_stages)
		return NAN;
	hold = r->stage[k].hold;
	switch (seq_state(x->q)) {
	case SEQ_RAMP:
		return fabs(r->stage[k].stress - f->v[CH_STRESS]) / r->ramp + fmax(hold, r->stab_window + r->measure_window);
	case SEQ_STABILIZE:
	case SEQ_MEASURE:
		return fmax(st->t_at_stress + hold, (isnan(st->t_stable) ? t + r->stab_window : st->t_stable) +
			    r->measure_window) - t;
	default:
		return NAN;
	}
}

/* NaN is not JSON: null. */
static json_t *
num(double v)
{
	return isfinite(v) ? json_real(v) : json_null();
}

static json_t *
progress(const struct dmn *g)
{
	const struct run_ctx *x = &g->x;
	const struct frame *f = seq_last_frame(x->q);
	const struct store_result *res = seq_last_result(x->q);
	double t = clock_now(&x->clk);
	json_t *j;

	j = json_pack("{s:s, s:I, s:s, s:I, s:I, s:f, s:I}", "type", "frame",
		      "test", (json_int_t)x->test_id, "state", seq_state_name(seq_state(x->q)),
		      "stage", (json_int_t)(seq_stage_index(x->q) + 1),
		      "n_stages", (json_int_t)x->r.n_stages, "t_s", t,
		      "tick", (json_int_t)seq_ticks(x->q));
	if (f != NULL) {
		json_object_set_new(j, "stress_MPa", num(f->v[CH_STRESS] * 1e-6));
		json_object_set_new(j, "stress_target_MPa",
				    num(seq_stage_index(x->q) < x->r.n_stages ?
					x->r.stage[seq_stage_index(x->q)].stress * 1e-6 : 0));
		json_object_set_new(j, "dp_kPa", num(f->v[CH_DP] * 1e-3));
		json_object_set_new(j, "flow_mL_min", num(f->v[CH_FLOW] * 6e7));
		json_object_set_new(j, "temperature_C", num(f->v[CH_TEMP] - 273.15));
		json_object_set_new(j, "kw_um2cm", num(kw_now(x, f) * 1e14));
		json_object_set_new(j, "eta_s", num(stage_eta(x, t, f)));
		json_object_set_new(j, "stage_elapsed_s", num(t - seq_stage(x->q)->t_start));
	}
	if (res != NULL)
		json_object_set_new(j, "last_result", json_pack("{s:I, s:f, s:f}",
				    "stage", (json_int_t)res->stage_idx + 1,
				    "conductivity_um2cm", res->conductivity * 1e14,
				    "uncertainty_pct", res->uncertainty_pct));
	return j;
}

void
dmn_stop_test(struct dmn *g, const char *status, const char *reason)
{
	struct run_outcome out;
	char err[FR_ERRLEN];
	json_t *j;
	int code;

	if (!g->running)
		return;
	if (seq_state(g->x.q) != SEQ_DONE && seq_state(g->x.q) != SEQ_ABORTED)
		seq_abort(g->x.q, clock_now(&g->x.clk), reason);
	code = run_ctx_finish(&g->x, status, status != NULL ? reason : NULL, &out, err, sizeof err);
	if (code == RUN_OK)
		log_info("test %lld completed: %lld ticks; reports %s, %s", (long long)out.test_id,
			 (long long)out.ticks, out.json_path, out.csv_path);
	else
		log_warnx("%s", err);
	j = json_pack("{s:s, s:I, s:s, s:s}", "type", "end", "test", (json_int_t)g->x.test_id,
		      "status", code == RUN_OK || out.completed ? "completed" :
		      status != NULL ? status : seq_failed(g->x.q) ? "failed" : "aborted",
		      "reason", code == RUN_OK ? "" : err);
	ctl_broadcast(g->ctl, j);
	json_decref(j);
	run_ctx_clear(&g->x);
	g->running = 0;
	deliver_kick(g->dl);    /* a completed test has a report in the outbox */
}

/* run_ctx_step's hook, at the tick's own test time: a frame for the
 * watchers, at most one per FRAME_PERIOD of wall time. */
static void
on_tick(void *user, struct run_ctx *x)
{
	struct dmn *g = user;

	(void)x;
	if (ctl_watchers(g->ctl) > 0 && fr_mono_s() - g->t_sent >= FRAME_PERIOD) {
		json_t *j = progress(g);
		ctl_broadcast(g->ctl, j);
		json_decref(j);
		g->t_sent = fr_mono_s();
	}
}

/* One due tick (fracrigd.c's poll loop decides when); the poll waits for
 * the next, so the step does not sleep. */
void
dmn_tick(struct dmn *g)
{
	if (run_ctx_step(&g->x, 0) == 0)
		dmn_stop_test(g, NULL, NULL);
}

/* start takes the recipe's text, not a path: fracrigd opens no file a
 * client names.  A path would let anyone on the socket have the daemon read
 * (and quote back in its error) any file it can read, the upload token
 * included, or wait for ever on a FIFO.  Confining paths to a recipes
 * directory would need a new config key and still quote what is there; the
 * text is what the engineer can read anyway, read with their own rights by
 * `fracrig start`, and errors about it quote only what they sent.  The
 * "recipe" path is the record's name for it. */
static json_t *
cmd_start(struct dmn *g, json_t *req)
{
	json_t *jtext = json_object_get(req, "text");
	const char *path = json_string_value(json_object_get(req, "recipe"));
	struct recipe r = { 0 };
	struct drv *d = NULL;
	char err[FR_ERRLEN], name[512];
	int code;

	if (!json_is_string(jtext))
		return ctl_error("start: needs \"text\": the recipe's text (and \"recipe\": its name); "
				 "fracrigd reads no file a client names, `fracrig start FILE` sends it");
	if (strlen(json_string_value(jtext)) != json_string_length(jtext))
		return ctl_error("start: the recipe's text contains a NUL byte (expected an INI file)");
	if (g->running)
		return ctl_error("start: test %lld is running (abort it first)", (long long)g->x.test_id);
	/* A name for the record and the messages, printable and bounded. */
	snprintf(name, sizeof name, "%s", path != NULL && path[0] ? path : "recipe");
	for (char *p = name; *p; p++)
		if ((unsigned char)*p < 0x20 || *p == 0x7f)
			*p = '?';
	/* A recipe refused by its own checks or the rig's limits is bad input
	 * ("input": true), so the client exits 2 as `fracrig run` does. */
	if (run_recipe_from_text(&r, json_string_value(jtext), name, err, sizeof err) < 0 ||
	    safety_check_recipe(&g->c, &r, err, sizeof err) < 0) {
		json_t *rep = ctl_error("%s", err);

		recipe_clear(&r);
		json_object_set_new(rep, "input", json_true());
		return rep;
	}
	if (run_open_driver(&g->c, &d, err, sizeof err) != 0) {
		recipe_clear(&r);
		return ctl_error("%s", err);
	}
	code = run_ctx_start(&g->x, &g->c, g->st, &r, d, NULL, err, sizeof err);
	if (code != 0) {
		run_ctx_clear(&g->x);
		return ctl_error("%s", err);
	}
	dmn_attach(g);
	log_info("test %lld started: %s (%zu stages)", (long long)g->x.test_id, g->x.r.name,
		 g->x.r.n_stages);
	return json_pack("{s:b, s:I, s:s, s:I}", "ok", 1, "test", (json_int_t)g->x.test_id,
			 "name", g->x.r.name, "n_stages", (json_int_t)g->x.r.n_stages);
}

/* The outbox sender's state, when [upload] is set: "delivery". */
static json_t *
with_delivery(struct dmn *g, json_t *j)
{
	json_t *dv = deliver_status(g->dl);

	if (j != NULL && dv != NULL)
		json_object_set_new(j, "delivery", dv);
	else
		json_decref(dv);
	return j;
}

static json_t *
cmd_status(struct dmn *g)
{
	json_t *j, *p;

	if (!g->running)
		return with_delivery(g, json_pack("{s:b, s:s, s:n, s:s, s:s}", "ok", 1, "state",
				     "idle", "test", "rig", g->c.name, "database", g->c.db_path));
	p = progress(g);
	j = json_pack("{s:b, s:s, s:{s:I, s:s}, s:I, s:I, s:f, s:I, s:b, s:f, s:s, s:s}",
		      "ok", 1, "state", seq_state_name(seq_state(g->x.q)),
		      "test", "id", (json_int_t)g->x.test_id, "name", g->x.r.name,
		      "stage", (json_int_t)(seq_stage_index(g->x.q) + 1),
		      "n_stages", (json_int_t)g->x.r.n_stages, "t_s", clock_now(&g->x.clk),
		      "tick", (json_int_t)seq_ticks(g->x.q),
		      "paused", seq_state(g->x.q) == SEQ_PAUSED,
		      "commit_interval_s", g->c.clock == CLOCK_VIRTUAL ? 60.0 : 1.0,
		      "rig", g->c.name, "database", g->c.db_path);
	json_object_set(j, "frame", p);
	json_decref(p);
	return with_delivery(g, j);
}

static json_t *
cmd_tests(struct dmn *g)
{
	struct store_test *v = NULL;
	size_t n = 0;
	json_t *a;

	if (store_test_list(g->st, &v, &n) < 0)
		return ctl_error("%s", store_errmsg(g->st));
	a = json_array();
	for (size_t k = 0; k < n; k++)
		json_array_append_new(a, json_pack("{s:I, s:s?, s:s?, s:s?, s:f, s:I}",
				      "id", (json_int_t)v[k].id, "status", v[k].status,
				      "name", v[k].name, "started_at", v[k].started_at,
				      "duration_s", isfinite(v[k].duration_s) ? v[k].duration_s : 0.0,
				      "ticks", (json_int_t)v[k].n_ticks));
	store_test_list_free(v, n);
	return json_pack("{s:b, s:o}", "ok", 1, "tests", a);
}

static json_t *
cmd_report(struct dmn *g, json_t *req)
{
	json_t *jt = json_object_get(req, "test"), *rep;
	const char *fs = json_string_value(json_object_get(req, "format"));
	enum report_format fmt = REPORT_JSON;
	char err[FR_ERRLEN], *buf = NULL;
	size_t len = 0;
	int64_t id;
	FILE *fp;
	int rc;

	if (fs != NULL && report_format_parse(fs, &fmt) < 0) {
		char names[128];

		return ctl_error("report: format '%.32s': expected one of %s", fs,
				 report_format_list(names, sizeof names));
	}
	if (json_is_integer(jt))
		id = json_integer_value(jt);
	else if (jt == NULL || (json_is_string(jt) && strcmp(json_string_value(jt), "last") == 0)) {
		if (store_test_last(g->st, &id) < 0)
			return ctl_error("report: no tests in the database");
	} else
		return ctl_error("report: \"test\" must be a test id or \"last\"");
	if ((fp = open_memstream(&buf, &len)) == NULL)
		return ctl_error("report: out of memory");
	rc = report_write(g->st, id, fmt, fp, err, sizeof err);
	fclose(fp);
	if (rc < 0) {
		free(buf);
		return ctl_error("%s", err);
	}
	if (fmt == REPORT_JSON)
		rep = json_pack("{s:b, s:I, s:o?}", "ok", 1, "test", (json_int_t)id,
				"report", json_loadb(buf, len, 0, NULL));
	else
		rep = json_pack("{s:b, s:I, s:s%}", "ok", 1, "test", (json_int_t)id, "report", buf, len);
	free(buf);
	return rep;
}

static json_t *
cmd_pause_resume(struct dmn *g, int pause)
{
	char err[FR_ERRLEN];
	double t;
	int rc;

	if (!g->running)
		return ctl_error("%s: no test is running", pause ? "pause" : "resume");
	t = clock_now(&g->x.clk);
	rc = pause ? seq_pause(g->x.q, t, g->c.pause_rampdown, err, sizeof err)
		   : seq_resume(g->x.q, t, err, sizeof err);
	if (rc < 0)
		return ctl_error("%s: %s", pause ? "pause" : "resume", err);
	log_info("test %lld %s at %.0f s", (long long)g->x.test_id, pause ? "paused" : "resumed", t);
	return json_pack("{s:b, s:I, s:s}", "ok", 1, "test", (json_int_t)g->x.test_id,
			 "state", seq_state_name(seq_state(g->x.q)));
}

static json_t *
cmd_abort(struct dmn *g)
{
	int64_t id = g->x.test_id;

	if (!g->running)
		return ctl_error("abort: no test is running");
	dmn_stop_test(g, NULL, "aborted by the operator");
	return json_pack("{s:b, s:I, s:s}", "ok", 1, "test", (json_int_t)id, "status", "aborted");
}

/* The socket's commands are cmd.h's rows; the switch has no default, so
 * a row without its case here is a compile error (-Wswitch). */
json_t *
dmn_handle(void *user, struct ctl *s, int client, const char *cmd, json_t *req)
{
	struct dmn *g = user;
	int id = ctl_cmd_find(cmd);

	if (id < 0)
		return NULL;    /* control.c: "unknown command", listing ctl_cmds */
	switch ((enum ctl_cmd_id)id) {
	case CTL_STATUS:
		return cmd_status(g);
	case CTL_START:
		return cmd_start(g, req);
	case CTL_PAUSE:
		return cmd_pause_resume(g, 1);
	case CTL_RESUME:
		return cmd_pause_resume(g, 0);
	case CTL_TESTS:
		return cmd_tests(g);
	case CTL_REPORT:
		return cmd_report(g, req);
	case CTL_ABORT:
		return cmd_abort(g);
	case CTL_WATCH:
		ctl_watch(s, client);
		return json_pack("{s:b, s:b, s:b}", "ok", 1, "watching", 1, "running", g->running);
	case CTL_NCMD:
		break;
	}
	return NULL;
}
