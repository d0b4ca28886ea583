/* seq.c -- the state machine of one conductivity test. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "err.h"
#include "reduce.h"
#include "safety.h"
#include "seq.h"
#include "units.h"

#define TEMP_TOL     0.5      /* K, prepare: temperature reached */
#define FLOW_TOL     0.02     /* -, the flow is at its set point */
#define STRESS_TOL   0.01     /* -, ramp: at stress */
#define STRESS_ABS   50e3     /* Pa, ramp: at stress, floor of the tolerance */
#define UNLOADED     0.5e6    /* Pa, unload: done below */
#define STEP_LEAD    2        /* ticks the rate step-down looks ahead: a pump's
                               * flow needs about that to come most of the way
                               * down to a lower set point */

struct seq {
	const struct recipe  *r;
	const struct rigconf *c;
	struct drv           *d;
	struct store         *st;
	int64_t               test_id;

	enum seq_state        state;
	double                t_state;     /* s, when the current state began */
	size_t                k;           /* current stage */
	struct store_stage    stage;
	double                drift;       /* dp drift when stability was judged */
	double                win_start, win_end;
	int                   unstable;
	int64_t               tick;
	struct frame          last;
	int                   have_last;
	struct safety_watch   watch;       /* watchdog and fault policy */
	double                t_stab0;     /* s, the stability wait began */

	/* Pause: where from, when, and the pump's ramp-down. */
	enum seq_state        paused_from;
	double                t_pause, rampdown, flow0;
	int                   pump_stopped;
	int                   started;     /* the first tick has run */
	int                   restarted;   /* seq_restart_at: a fresh charge */
	int                   charge;      /* put_fines may charge the container */
	/* The pump starts only once the first closure is on the pack (the
	 * lab's order: stress, then brine), and it runs from then on between
	 * stages.  `flow` is the current stage's rate (the recipe's); a
	 * stage whose pump has just started waits for its flow (flow_wait)
	 * before its stability wait begins. */
	int                   pumping;
	int                   flow_wait;
	double                flow;        /* m3/s */
	/* The rate step-down (recipe rate_step_at): the lowest rate it has
	 * set (INFINITY: none), which later stages keep, and whether the
	 * floor has been reported. */
	double                rate_cap;    /* m3/s */
	int                   at_floor;
	double                dp_step;     /* Pa, dp at the last step (0: none) */
	double                res_prev[2]; /* Pa s/m3, the last frame's dp/Q, over its
	                                    * flow and over the tick's mean (NaN: none) */
	double                q_prev;      /* m3/s, the last frame's flow (NaN: none) */

	struct store_result   res;         /* the last stage's result */
	int                   have_res;
	int                   failed;      /* a stage failed and the recipe says stop */

	/* The newest frames of the current stage since it reached stress:
	 * the stability test reads the last stab_window of them and the
	 * reduction the last measure_window, so `keep` frames cover both,
	 * however long the hold (ISO 13503-5 holds 50 h).  Allocated once, 2 x
	 * keep; when full, the newest keep move to the front. */
	struct frame         *buf;
	size_t                nbuf, cap, keep;

	seq_stage_fn          on_stage;
	void                 *user;
	seq_event_fn          on_event;
	void                 *ev_user;
	char                  reason[FR_ERRLEN];
};

static const char *const state_names[] = {
	"prepare", "ramp", "stabilize", "measure", "unload", "done", "aborted",
	"paused", "resuming"
};

const char *
seq_state_name(enum seq_state st)
{
	return (unsigned)st < sizeof state_names / sizeof state_names[0] ? state_names[st] : "?";
}

int
seq_new(struct seq **out, const struct recipe *r, const struct rigconf *c,
	struct drv *d, struct store *st, int64_t test_id, char *err, size_t errlen)
{
	struct seq *s;
	double wticks;

	*out = NULL;
	/* recipe_load bounds the windows; a recipe built another way is
	 * refused here rather than sizing the buffer from nonsense. */
	wticks = fmax(r->stab_window, r->measure_window) / r->tick;
	if (!(r->tick > 0) || !(wticks <= RECIPE_WINDOW_TICKS_MAX)) {
		snprintf(err, errlen, "%s: a window of %g ticks of %g s (expected a tick > 0 and "
			 "at most %d ticks per window)", r->path, wticks, r->tick,
			 RECIPE_WINDOW_TICKS_MAX);
		return FR_ERANGE;
	}
	s = calloc(1, sizeof *s);
	if (s == NULL)
		goto nomem;
	s->r = r;
	s->c = c;
	s->d = d;
	s->st = st;
	s->test_id = test_id;
	s->state = SEQ_PREPARE;
	s->t_state = -1;        /* entry actions pending */
	s->rate_cap = INFINITY;
	s->res_prev[0] = s->res_prev[1] = s->q_prev = NAN;
	safety_watch_init(&s->watch, c);
	s->keep = (size_t)ceil(wticks) + 16;
	s->cap = 2 * s->keep;
	s->buf = malloc(s->cap * sizeof *s->buf);
	if (s->buf == NULL)
		goto nomem;
	*out = s;
	return 0;
nomem:
	free(s);
	snprintf(err, errlen, "out of memory for the sequencer");
	return FR_ENOMEM;
}

void
seq_free(struct seq *s)
{
	if (s == NULL)
		return;
	free(s->buf);
	free(s);
}

void
seq_on_stage(struct seq *s, seq_stage_fn fn, void *user)
{
	s->on_stage = fn;
	s->user = user;
}

enum seq_state seq_state(const struct seq *s) { return s->state; }
const char *seq_reason(const struct seq *s) { return s->reason; }
int64_t seq_ticks(const struct seq *s) { return s->tick; }
size_t seq_stage_index(const struct seq *s) { return s->k; }
const struct frame *seq_last_frame(const struct seq *s) { return s->have_last ? &s->last : NULL; }
const struct store_stage *seq_stage(const struct seq *s) { return &s->stage; }
const struct store_result *seq_last_result(const struct seq *s) { return s->have_res ? &s->res : NULL; }
int seq_failed(const struct seq *s) { return s->failed; }

void
seq_on_event(struct seq *s, seq_event_fn fn, void *user)
{
	s->on_event = fn;
	s->ev_user = user;
}

/* A stage is "live" (has a running stage row) in these states. */
static int
in_stage(enum seq_state st)
{
	return (st >= SEQ_RAMP && st <= SEQ_MEASURE) || st == SEQ_PAUSED ||
	       st == SEQ_RESUMING;
}

size_t
seq_where(const struct seq *s, char *buf, size_t n)
{
	int w;

	if (in_stage(s->state))
		w = snprintf(buf, n, "stage %zu/%zu (%s at %.4g MPa)", s->k + 1, s->r->n_stages,
			     seq_state_name(s->state), s->r->stage[s->k].stress / 1e6);
	else
		w = snprintf(buf, n, "%s", seq_state_name(s->state));
	return w < 0 ? 0 : (size_t)w;
}

static void
event(struct seq *s, double t, const char *level, const char *kind, const char *msg)
{
	/* An event that cannot be stored must not hide the state change it
	 * reports; the store's own error surfaces at the next frame write. */
	(void)store_event(s->st, s->test_id, t, level, kind, "%s", msg);
	if (s->on_event != NULL)
		s->on_event(s->ev_user, t, level, kind, msg);
}

/* Write a set point through the safety check. */
static int
put(struct seq *s, enum chan ch, double v)
{
	char err[FR_ERRLEN];
	int rc;

	if ((rc = safety_check_setpoint(s->c, ch, v, err, sizeof err)) < 0) {
		snprintf(s->reason, sizeof s->reason, "%s", err);
		return rc;
	}
	if ((rc = drv_write(s->d, ch, v)) < 0) {
		snprintf(s->reason, sizeof s->reason, "driver: %.480s", s->d->err);
		return rc;
	}
	return 0;
}

static void
go(struct seq *s, enum seq_state to, double t)
{
	char msg[96];

	snprintf(msg, sizeof msg, "%s -> %s", seq_state_name(s->state), seq_state_name(to));
	event(s, t, "info", "state", msg);
	s->state = to;
	s->t_state = t;
}

static void
fail(struct seq *s, double t, const char *kind)
{
	char err[FR_ERRLEN];

	event(s, t, "alarm", kind, s->reason);
	if (safety_safe_state(s->c, s->d, s->have_last ? &s->last : NULL, s->r->ramp,
			      err, sizeof err) < 0)
		event(s, t, "alarm", "safety", err);
	else
		event(s, t, "info", "safety", "rig in safe state");
	if (in_stage(s->state)) {
		s->stage.t_end = t;
		snprintf(s->stage.status, sizeof s->stage.status, "aborted");
		(void)store_stage_put(s->st, &s->stage);
	}
	go(s, SEQ_ABORTED, t);
}

void
seq_abort(struct seq *s, double t, const char *why)
{
	if (s->state == SEQ_DONE || s->state == SEQ_ABORTED)
		return;
	snprintf(s->reason, sizeof s->reason, "%s", why);
	fail(s, t, "abort");
}

static int
enter_prepare(struct seq *s, double t)
{
	const struct recipe *r = s->r;
	int rc;

	if ((rc = put(s, CH_TEMP_SP, r->temperature)) < 0 ||
	    (rc = put(s, CH_BPR_SP, r->back_pressure)) < 0 ||
	    (rc = put(s, CH_RAMP_SP, r->ramp)) < 0 ||
	    (rc = put(s, CH_ROUTE_SP, 0)) < 0 ||
	    (rc = put(s, CH_FLOW_SP, 0)) < 0)
		return rc;
	s->pumping = 0;
	s->t_state = t;
	event(s, t, "info", "state", "prepare: heating; the pump waits for the first closure");
	return 0;
}

/* The stage's fines route: stirrer, charge, route through the container.
 * Called only once the stage is at stress (and on a resume of a stage that
 * was): fines that reach a pack whose jack is still ramping are carried
 * into a pack that is not yet the one the stage measures, and at the first
 * stage into one held by almost no closure at all.
 * Charging is a write of fines_sp; the recipe says whether each stage gets
 * a fresh charge or the first one lasts.  A resume after a pause at stress
 * re-opens the route without a new charge (at_stress cleared s->charge);
 * a pause in the ramp leaves the charge for the stress. */
static int
put_fines(struct seq *s, const struct recipe_stage *g)
{
	int rc;

	if (g->fines > 0 && s->r->route_container) {
		int charge = s->charge && (s->r->fines_every_stage || s->k == 0 ||
			     s->r->stage[s->k - 1].fines != g->fines || s->restarted);
		if ((rc = put(s, CH_STIR_SP, s->r->stirrer)) < 0 ||
		    (charge && (rc = put(s, CH_FINES_SP, g->fines)) < 0) ||
		    (rc = put(s, CH_ROUTE_SP, 1)) < 0)
			return rc;
		return 0;
	}
	return put(s, CH_ROUTE_SP, 0);
}

static int
start_stage(struct seq *s, double t)
{
	const struct recipe_stage *g = &s->r->stage[s->k];
	char msg[160], sbuf[32];
	int rc;

	memset(&s->stage, 0, sizeof s->stage);
	s->stage.test_id = s->test_id;
	s->stage.idx = (int)s->k;
	s->stage.stress_target = g->stress;
	s->stage.flow_target = g->flow;
	s->stage.fines_target = g->fines;
	s->stage.t_start = t;
	s->stage.t_at_stress = s->stage.t_stable = s->stage.t_end = NAN;
	snprintf(s->stage.status, sizeof s->stage.status, "running");
	s->nbuf = 0;
	s->unstable = 0;
	s->drift = NAN;

	s->charge = 1;
	/* A rate the step-down lowered stays lowered: the next stress only
	 * raises the dp, and the recipe's rate would be stepped down again
	 * (or trip max_dp in the ramp). */
	s->flow = fmin(g->flow, s->rate_cap);
	s->stage.flow_target = s->flow;
	s->flow_wait = 0;
	/* The ramp runs on clean brine (route closed; a stirrer left running
	 * keeps the container's fines up): the fines come at stress. */
	if ((s->pumping && (rc = put(s, CH_FLOW_SP, s->flow)) < 0) ||
	    (rc = put(s, CH_STRESS_SP, g->stress)) < 0 ||
	    (rc = put(s, CH_ROUTE_SP, 0)) < 0)
		return rc;
	if ((rc = store_stage_put(s->st, &s->stage)) < 0) {
		snprintf(s->reason, sizeof s->reason, "%s", store_errmsg(s->st));
		return rc;
	}
	units_format(g->stress, UNITS_PRESSURE, "MPa", 4, sbuf, sizeof sbuf);
	snprintf(msg, sizeof msg, "stage %zu/%zu: ramp to %s%s", s->k + 1,
		 s->r->n_stages, sbuf, g->fines > 0 ? " with fines" : "");
	event(s, t, "info", "stage", msg);
	go(s, SEQ_RAMP, t);
	return 0;
}

void
seq_reduce_params(const struct recipe *r, const struct rigconf *c, struct reduce_params *p)
{
	*p = (struct reduce_params){
		.length = r->length, .width = r->width,
		.visc_auto = r->visc_auto, .viscosity = r->viscosity,
		.salinity = r->salinity,
		.u_dp = c->u_dp, .u_flow = c->u_flow, .u_temp = c->u_temp,
		.u_lvdt = c->u_lvdt, .u_length = c->u_length,
		.u_width = c->u_width, .u_visc_rel = 0.01,
	};
}

static int
finish_stage(struct seq *s, double t)
{
	struct reduce_params p;
	struct store_result res;
	char err[FR_ERRLEN];
	size_t i0 = 0, i1 = s->nbuf;
	int rc;

	seq_reduce_params(s->r, s->c, &p);
	while (i0 < s->nbuf && s->buf[i0].t < s->win_start - 1e-9)
		i0++;
	memset(&res, 0, sizeof res);
	rc = reduce_window(&p, s->buf + i0, i1 - i0, &res, err, sizeof err);
	s->stage.t_end = t;
	snprintf(s->stage.status, sizeof s->stage.status, "%s",
		 rc < 0 ? "failed" : s->unstable ? "unstable" : "measured");
	if (store_stage_put(s->st, &s->stage) < 0)
		goto dberr;
	if (rc < 0) {
		/* A stage that cannot be reduced is part of the test's record,
		 * not a fault of the rig: its status says so, the event says
		 * why, and the recipe's on_failed_stage says whether the test
		 * goes on (the raw frames stay, for a re-reduction) or unloads
		 * and ends 'failed'. */
		char msg[FR_ERRLEN + 64];
		snprintf(msg, sizeof msg, "stage %zu not reduced: %s%s", s->k + 1, err,
			 s->r->stop_on_failed ? " (on_failed_stage = stop: unloading)" : "");
		event(s, t, "warn", "reduce", msg);
		if (s->r->stop_on_failed) {
			s->failed = 1;
			snprintf(s->reason, sizeof s->reason, "stage %zu not reduced: %.400s",
				 s->k + 1, err);
		}
		if (s->on_stage)
			s->on_stage(s->user, &s->stage, NULL, s->r->n_stages);
		return 0;
	}
	res.test_id = s->test_id;
	res.stage_idx = (int)s->k;
	res.drift = s->drift;
	res.time_at_stress = t - s->stage.t_at_stress;
	if (s->unstable)
		res.flags |= RESULT_UNSTABLE;
	if (res.flags & RESULT_LOW_DP)
		event(s, t, "warn", "reduce", "dp below 0.01 kPa, the ISO 13503-5 minimum");
	if (store_result_put(s->st, &res) < 0)
		goto dberr;
	s->res = res;
	s->have_res = 1;
	{
		char msg[160], kw[48], dp[48];
		units_format(res.conductivity, UNITS_CONDUCTIVITY, "um2.cm", 5, kw, sizeof kw);
		units_format(res.dp, UNITS_PRESSURE, "kPa", 5, dp, sizeof dp);
		snprintf(msg, sizeof msg, "stage %zu %s: kw %s, dp %s, +-%.2g %%",
			 s->k + 1, s->stage.status, kw, dp, res.uncertainty_pct);
		event(s, t, "info", "result", msg);
	}
	if (s->on_stage)
		s->on_stage(s->user, &s->stage, &res, s->r->n_stages);
	return 0;
dberr:
	snprintf(s->reason, sizeof s->reason, "%s", store_errmsg(s->st));
	return FR_EDB;
}

static int
enter_unload(struct seq *s, double t)
{
	int rc;

	if ((rc = put(s, CH_ROUTE_SP, 0)) < 0 ||
	    (rc = put(s, CH_STIR_SP, 0)) < 0 ||
	    (rc = put(s, CH_FLOW_SP, 0)) < 0 ||
	    (rc = put(s, CH_STRESS_SP, 0)) < 0)
		return rc;
	go(s, SEQ_UNLOAD, t);
	return 0;
}

/* While paused: the pump rate ramps down linearly, then the pump, the
 * stirrer and the fines route stop.  The stress set point is not touched. */
static int
pause_tick(struct seq *s, double t)
{
	double frac;
	int rc;

	if (s->pump_stopped)
		return 0;
	frac = s->rampdown > 0 ? (t - s->t_pause) / s->rampdown : 1.0;
	if (frac < 1.0)
		return put(s, CH_FLOW_SP, s->flow0 * (1.0 - frac));
	if ((rc = put(s, CH_FLOW_SP, 0)) < 0 || (rc = put(s, CH_ROUTE_SP, 0)) < 0 ||
	    (rc = put(s, CH_STIR_SP, 0)) < 0)
		return rc;
	s->pump_stopped = 1;
	event(s, t, "info", "pause", "pump stopped; stress held");
	return 0;
}

int
seq_pause(struct seq *s, double t, double rampdown, char *err, size_t errlen)
{
	char msg[96];
	int rc;

	if (s->state != SEQ_RAMP && s->state != SEQ_STABILIZE && s->state != SEQ_MEASURE) {
		snprintf(err, errlen, "cannot pause in state %s (expected ramp, stabilize or measure)",
			 seq_state_name(s->state));
		return FR_ESTATE;
	}
	s->paused_from = s->state;
	s->t_pause = t;
	s->rampdown = rampdown > 0 && isfinite(rampdown) ? rampdown : 0;
	s->flow0 = s->pumping ? s->flow : 0.0;
	s->pump_stopped = 0;
	snprintf(msg, sizeof msg, "paused in %s at stage %zu: pump ramping down over %g s",
		 seq_state_name(s->state), s->k + 1, s->rampdown);
	event(s, t, "info", "pause", msg);
	go(s, SEQ_PAUSED, t);
	if ((rc = pause_tick(s, t)) < 0) {
		snprintf(err, errlen, "%s", s->reason);
		fail(s, t, "fault");
	}
	return rc;
}

int
seq_resume(struct seq *s, double t, char *err, size_t errlen)
{
	const struct recipe_stage *g = &s->r->stage[s->k];
	char msg[96];
	int rc;

	if (s->state != SEQ_PAUSED) {
		snprintf(err, errlen, "cannot resume in state %s (expected paused)",
			 seq_state_name(s->state));
		return FR_ESTATE;
	}
	/* The fines route re-opens only if the stage had reached its stress
	 * (a pause in the ramp resumes on clean brine), and the pump only if
	 * it had started (a pause in the first ramp resumes with it off). */
	if ((s->pumping && (rc = put(s, CH_FLOW_SP, s->flow)) < 0) ||
	    (rc = isnan(s->stage.t_at_stress) ? put(s, CH_ROUTE_SP, 0) : put_fines(s, g)) < 0) {
		snprintf(err, errlen, "%s", s->reason);
		fail(s, t, "fault");
		return rc;
	}
	snprintf(msg, sizeof msg, "resumed at stage %zu after %.0f s: re-establishing flow",
		 s->k + 1, t - s->t_pause);
	event(s, t, "info", "resume", msg);
	go(s, SEQ_RESUMING, t);
	return 0;
}

int
seq_restart_at(struct seq *s, size_t k, int64_t next_tick, char *err, size_t errlen)
{
	if (s->started || k > s->r->n_stages || next_tick < 0) {
		snprintf(err, errlen, "cannot restart at stage %zu, tick %lld (%s)", k + 1,
			 (long long)next_tick, s->started ? "the test is running" :
			 "expected a stage of the recipe");
		return FR_ESTATE;
	}
	s->k = k;
	s->tick = next_tick;
	s->restarted = 1;
	return 0;
}

int
seq_end_unrecorded(struct seq *s, double t, const char *why)
{
	if (s->state != SEQ_UNLOAD)
		return FR_ESTATE;
	event(s, t, "warn", "unload", why);
	event(s, t, "info", "state", "test complete");
	go(s, SEQ_DONE, t);
	return 0;
}

/* The measured flow is within FLOW_TOL of the stage's current rate. */
static int
flow_settled(const struct seq *s, const struct frame *f)
{
	return fabs(f->v[CH_FLOW] - s->flow) < FLOW_TOL * s->flow;
}

/* Resuming: once the flow is back, the ramp goes on, or a fresh stability
 * wait begins (the buffer restarts, so a window only holds frames after
 * the pause). */
static int
resuming_tick(struct seq *s, double t, const struct frame *f)
{
	if (!s->pumping || flow_settled(s, f)) {
		s->flow_wait = 0;
		if (s->paused_from == SEQ_RAMP) {
			go(s, SEQ_RAMP, t);
			return 0;
		}
		s->nbuf = 0;
		s->t_stab0 = t;
		go(s, SEQ_STABILIZE, t);
		return 0;
	}
	if (t - s->t_state > s->r->stab_timeout) {
		snprintf(s->reason, sizeof s->reason,
			 "resume: flow not re-established within the stability timeout");
		return FR_ESTATE;
	}
	return 0;
}

/* How long a ramp to stage g may take: twice the time the recipe's ramp
 * needs for the step (from the previous stage's stress, or from zero if
 * that is further: a restart begins unloaded), plus the stability timeout
 * for the jack's lag.  Past it the jack is not following (a leak, a
 * stuck valve) and the test must not wait for ever. */
static double
ramp_allowance(const struct seq *s, const struct recipe_stage *g)
{
	double from = s->k > 0 ? s->r->stage[s->k - 1].stress : 0.0;
	double step = fmax(fabs(g->stress - from), g->stress);

	return 2.0 * step / s->r->ramp + s->r->stab_timeout;
}

/* RAMP -> STABILIZE: the stage's stress is on the pack.  Only now does the
 * pump start (at the first stage, or the first after a restart) and the
 * fines route open, so the hold, the fines and the measurement all see the
 * stage's closure. */
static int
at_stress(struct seq *s, double t, const struct recipe_stage *g)
{
	char msg[128];
	int rc;

	s->stage.t_at_stress = t;
	if (!s->pumping) {
		if ((rc = put(s, CH_FLOW_SP, s->flow)) < 0)
			return rc;
		s->pumping = 1;
		s->flow_wait = 1;
	}
	if ((rc = put_fines(s, g)) < 0)
		return rc;
	s->charge = 0;          /* one charge per stage, whatever pauses follow */
	if (s->flow_wait || (g->fines > 0 && s->r->route_container)) {
		int fines = g->fines > 0 && s->r->route_container;
		snprintf(msg, sizeof msg, "stage %zu at stress: %s%s%s", s->k + 1,
			 s->flow_wait ? "pump started" : "", s->flow_wait && fines ? ", " : "",
			 fines ? "fines route open" : "");
		event(s, t, "info", "stage", msg);
	}
	s->t_stab0 = t;
	s->nbuf = 0;
	go(s, SEQ_STABILIZE, t);
	return 0;
}

/* The rate step-down: with the pump running, a dp above rate_step_at x
 * max_dp, now or STEP_LEAD ticks ahead, lowers the rate by rate_step_factor,
 * not below rate_min.  Ahead is the dp at the pack's present resistance
 * growth: dp/Q grows by g a tick, and the dp is extrapolated as dp
 * g^STEP_LEAD.  While the flow changes, a dp reading may reflect the flow at
 * the tick's end or its mean over the tick (the virtual rig's does: its pump
 * start reads dp/Q x1.6 a tick on a clean pack against the end's flow, x1.03
 * against the tick's mean), and the wrong choice shows a growth that is the
 * pump's, not the pack's; g is the smaller of the two (Q the frame's flow,
 * or the mean of it and the last frame's), so only a growth both see steps
 * ahead of the level.  A pack that plugs as its fines arrive doubles its dp
 * in a second; a step taken only once the level is passed comes a tick too
 * late, with the pump's flow still coming down, and max_dp stops the test.
 * A steady or slowly drifting dp (g about 1) is judged on its level alone.
 * A flow still rising to the set point (a pump just started, as the first
 * fines arrive) counts: its dp can only grow as the flow comes up, so
 * waiting for the flow to settle would let a clogging pack run into max_dp
 * unchecked.  A flow still above the set point (falling after an earlier
 * step) waits for the new rate's dp, unless dp climbs above what it was at
 * that step: then the pack is plugging faster than the pump's flow comes
 * down, and the next step cannot wait either.  It acts only on a frame below
 * max_dp (safety_check_frame comes first): a dp that jumps past max_dp
 * within one tick still stops the test.  kw = mu Q L / (W dp) does not
 * depend on Q while the flow is Darcy's, so the stage is measured at the
 * lower rate, inside the transducer's range: a stage at stress restarts its
 * stability wait once the new flow is established, so no window mixes two
 * rates.  The stage row keeps the rate it was measured at (flow_target), and
 * the result its measured mean flow.  At the floor the step-down says so
 * once and does nothing more: max_dp itself still stops the test. */
static int
rate_step(struct seq *s, double t, const struct frame *f)
{
	const struct recipe *r = s->r;
	double limit = r->rate_step_at * s->c->max_dp, to;
	double qm = 0.5 * (f->v[CH_FLOW] + s->q_prev), g = INFINITY, ahead;
	double res[2] = {
		f->v[CH_FLOW] > 0 ? f->v[CH_DP] / f->v[CH_FLOW] : NAN,
		qm > 0 ? f->v[CH_DP] / qm : NAN,
	};
	char msg[420], dp[32], lim[32], mx[32], q0[32], q1[32], qmin[32], why[96];
	int rc;

	for (int i = 0; i < 2; i++) {
		/* NaN (no last frame, no flow) gives no growth */
		g = fmin(g, s->res_prev[i] > 0 && res[i] > s->res_prev[i] ?
			 res[i] / s->res_prev[i] : 1.0);
		s->res_prev[i] = s->pumping ? res[i] : NAN;
	}
	s->q_prev = s->pumping ? f->v[CH_FLOW] : NAN;
	ahead = f->v[CH_DP] * pow(g, STEP_LEAD);
	/* A frame the watch still holds for a spike counts: a clog raises dp
	 * as fast as a spike does, and a needless step costs only a lower
	 * rate and a fresh stability wait, a missed one the test. */
	if (!(r->rate_step_at > 0) || !s->pumping || !(ahead > limit))
		return 0;
	if (!(f->v[CH_FLOW] < s->flow * (1 + FLOW_TOL)) && !(f->v[CH_DP] > s->dp_step))
		return 0;
	units_format(f->v[CH_DP], UNITS_PRESSURE, "kPa", 4, dp, sizeof dp);
	units_format(limit, UNITS_PRESSURE, "kPa", 4, lim, sizeof lim);
	units_format(s->c->max_dp, UNITS_PRESSURE, "kPa", 4, mx, sizeof mx);
	units_format(s->flow, UNITS_FLOW, "mL/min", 4, q0, sizeof q0);
	units_format(r->rate_min, UNITS_FLOW, "mL/min", 4, qmin, sizeof qmin);
	if (f->v[CH_DP] > limit)
		snprintf(why, sizeof why, "above");
	else
		snprintf(why, sizeof why, "(dp/Q x%.3g a tick) heading %d ticks ahead above", g,
			 STEP_LEAD);
	if (s->flow <= r->rate_min * (1 + 1e-9)) {
		if (!s->at_floor) {
			snprintf(msg, sizeof msg, "stage %zu: dp %s %s %s (%.3g %% of max_dp %s) "
				 "at the step-down's floor %s: no lower rate", s->k + 1, dp, why, lim,
				 100 * r->rate_step_at, mx, qmin);
			event(s, t, "warn", "rate", msg);
			s->at_floor = 1;
		}
		return 0;
	}
	to = fmax(s->flow * r->rate_step_factor, r->rate_min);
	if ((rc = put(s, CH_FLOW_SP, to)) < 0)
		return rc;
	units_format(to, UNITS_FLOW, "mL/min", 4, q1, sizeof q1);
	snprintf(msg, sizeof msg, "stage %zu: dp %s %s %s (%.3g %% of max_dp %s): pump rate "
		 "%s -> %s (floor %s)%s", s->k + 1, dp, why, lim, 100 * r->rate_step_at, mx, q0, q1,
		 qmin, s->state == SEQ_RAMP ? "" : "; a fresh stability wait at the new rate");
	event(s, t, "warn", "rate", msg);
	s->flow = s->rate_cap = to;
	s->dp_step = f->v[CH_DP];
	s->stage.flow_target = to;
	if (store_stage_put(s->st, &s->stage) < 0) {
		snprintf(s->reason, sizeof s->reason, "%s", store_errmsg(s->st));
		return FR_EDB;
	}
	if (s->state == SEQ_STABILIZE || s->state == SEQ_MEASURE) {
		s->flow_wait = 1;
		s->t_stab0 = t;
		s->nbuf = 0;
		if (s->state == SEQ_MEASURE)
			go(s, SEQ_STABILIZE, t);
	}
	return 0;
}

/* The transitions that look at the frame. */
static int
advance_state(struct seq *s, double t, const struct frame *f)
{
	const struct recipe *r = s->r;
	const struct recipe_stage *g = &r->stage[s->k < r->n_stages ? s->k : 0];
	int rc;

	if (s->state == SEQ_RAMP || s->state == SEQ_STABILIZE || s->state == SEQ_MEASURE)
		if ((rc = rate_step(s, t, f)) < 0)
			return rc;
	switch (s->state) {
	case SEQ_PREPARE:
		if (fabs(f->v[CH_TEMP] - r->temperature) < TEMP_TOL)
			return start_stage(s, t);
		if (t - s->t_state > r->stab_timeout) {
			snprintf(s->reason, sizeof s->reason,
				 "prepare: temperature not reached within the stability timeout");
			return FR_ESTATE;
		}
		return 0;
	case SEQ_RAMP:
		if (fabs(f->v[CH_STRESS] - g->stress) < fmax(STRESS_TOL * g->stress, STRESS_ABS))
			return at_stress(s, t, g);
		if (t - s->t_state > ramp_allowance(s, g)) {
			char want[32], got[32];
			units_format(g->stress, UNITS_PRESSURE, "MPa", 4, want, sizeof want);
			units_format(f->v[CH_STRESS], UNITS_PRESSURE, "MPa", 4, got, sizeof got);
			snprintf(s->reason, sizeof s->reason, "ramp: stress %s not reached within "
				 "%.0f s (measured %s; allowed twice the ramp's time plus the "
				 "stability timeout)", want, t - s->t_state, got);
			return FR_ESTATE;
		}
		return 0;
	case SEQ_STABILIZE: {
		double since = t - s->t_stab0;
		size_t w = (size_t)llround(r->stab_window / r->tick);

		if (s->flow_wait) {
			/* The pump has just started: the stability wait begins
			 * with the flow established, as after a resume. */
			if (flow_settled(s, f)) {
				s->flow_wait = 0;
				s->t_stab0 = t;
				s->nbuf = 0;
			} else if (since > r->stab_timeout) {
				snprintf(s->reason, sizeof s->reason,
					 "stage %zu: flow not established within the stability timeout "
					 "after the pump started", s->k + 1);
				return FR_ESTATE;
			}
			return 0;
		}
		if (since + 1e-9 < r->stab_window || s->nbuf < w)
			return 0;
		s->drift = reduce_drift(s->buf + s->nbuf - w, w, CH_DP);
		if (s->drift < r->stab_threshold || since >= r->stab_timeout) {
			s->unstable = !(s->drift < r->stab_threshold);
			s->stage.t_stable = t;
			s->win_start = fmax(t, s->stage.t_at_stress + g->hold - r->measure_window);
			s->win_end = s->win_start + r->measure_window;
			if (s->unstable)
				event(s, t, "warn", "stability", "stability timeout: measuring anyway (flagged unstable)");
			go(s, SEQ_MEASURE, t);
		}
		return 0;
	}
	case SEQ_MEASURE:
		if (t + 1e-9 < s->win_end)
			return 0;
		if (finish_stage(s, t) < 0)
			return FR_EDB;
		if (s->failed)
			return enter_unload(s, t);
		if (++s->k < r->n_stages)
			return start_stage(s, t);
		return enter_unload(s, t);
	case SEQ_UNLOAD:
		if (f->v[CH_STRESS] < UNLOADED) {
			event(s, t, "info", "state", s->failed ? "unloaded after a failed stage"
			      : "test complete");
			go(s, SEQ_DONE, t);
		}
		return 0;
	case SEQ_PAUSED:
		return pause_tick(s, t);
	case SEQ_RESUMING:
		return resuming_tick(s, t, f);
	case SEQ_DONE:
	case SEQ_ABORTED:
		return 0;
	}
	return 0;
}

static void
watch_event(void *user, double t, const char *level, const char *kind, const char *msg)
{
	event(user, t, level, kind, msg);
}

/* safety_watch's verdict on this tick's frame: bad data never enters a
 * result, so the window it fell in starts again after it. */
static int
watch(struct seq *s, double t, const struct frame *f)
{
	int measuring = s->state == SEQ_STABILIZE || s->state == SEQ_MEASURE;
	int rc = safety_watch(&s->watch, f, measuring, s->d->err, watch_event, s,
			      s->reason, sizeof s->reason);

	if (rc != SAFETY_BAD_DATA || !measuring)
		return rc < 0 ? rc : 0;
	if (s->watch.bad_ticks == 1)
		event(s, t, "warn", "window", s->state == SEQ_MEASURE
		      ? "bad data in the measurement window: the window restarts after it"
		      : "bad data in the stability window: the window restarts after it");
	s->nbuf = 0;
	if (s->state == SEQ_MEASURE) {
		s->win_start = t + s->r->tick;
		s->win_end = s->win_start + s->r->measure_window;
	}
	return 0;
}

int
seq_tick(struct seq *s, double t)
{
	struct frame f;
	char err[FR_ERRLEN];
	int rc;

	if (s->state == SEQ_DONE || s->state == SEQ_ABORTED)
		return s->state == SEQ_ABORTED ? FR_EABORT : 0;
	if (s->t_state < 0) {
		s->started = 1;
		if (s->restarted) {
			char msg[96];
			snprintf(msg, sizeof msg, "restarted: continuing at stage %zu with a fresh stability wait",
				 s->k + 1);
			event(s, t, "info", "restart", msg);
		}
		rc = s->k < s->r->n_stages ? enter_prepare(s, t) : enter_unload(s, t);
		if (rc < 0)
			goto failed;
	}
	if ((rc = drv_read_frame(s->d, &f)) < 0) {
		char at[96];

		seq_where(s, at, sizeof at);
		snprintf(s->reason, sizeof s->reason, "%s: driver: %.400s", at, s->d->err);
		goto failed;
	}
	f.t = t;
	s->last = f;
	s->have_last = 1;
	if ((rc = store_frame(s->st, s->test_id, s->tick, (int)s->k, (int)s->state, &f)) < 0) {
		snprintf(s->reason, sizeof s->reason, "%s", store_errmsg(s->st));
		goto failed;
	}
	s->tick++;
	if (s->state >= SEQ_STABILIZE && s->state <= SEQ_MEASURE) {
		if (s->nbuf == s->cap) {
			/* Older frames are in no window any more (and in the
			 * store): memory stays flat with the hold's length. */
			memmove(s->buf, s->buf + s->nbuf - s->keep, s->keep * sizeof *s->buf);
			s->nbuf = s->keep;
		}
		s->buf[s->nbuf++] = f;
	}
	if ((rc = safety_check_frame(s->c, &f, err, sizeof err)) < 0) {
		/* the engineer's first question: where in the test it stopped */
		char at[96];

		seq_where(s, at, sizeof at);
		snprintf(s->reason, sizeof s->reason, "%s: %.400s", at, err);
		fail(s, t, "safety");
		return rc;
	}
	if ((rc = watch(s, t, &f)) < 0) {
		fail(s, t, "watchdog");
		return rc;
	}
	if ((rc = advance_state(s, t, &f)) < 0)
		goto failed;
	return 0;
failed:
	fail(s, t, "fault");
	return rc;
}
