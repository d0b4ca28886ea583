/* safety.c -- limits on set points and readings, and the safe state. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "conf.h"
#include "err.h"
#include "safety.h"
#include "units.h"

/* One limit: the channel it guards, the config key, the unit to print. */
struct limit {
	enum chan      ch;
	const char    *key;
	const char    *unit;
	enum units_dim dim;
	double         max;
};

static void
fmt_qty(double si, enum units_dim dim, const char *unit, char *buf, size_t n)
{
	if (units_format(si, dim, unit, 4, buf, n) < 0)
		snprintf(buf, n, "%g (SI)", si);
}

static int
over(const struct rigconf *c, const struct limit *l, double v, const char *what,
     char *err, size_t errlen)
{
	char a[64], b[64];

	if (!(v > l->max))
		return 0;
	fmt_qty(v, l->dim, l->unit, a, sizeof a);
	fmt_qty(l->max, l->dim, l->unit, b, sizeof b);
	snprintf(err, errlen, "%s %s %s exceeds %s %s of %s", what,
		 chan_info(l->ch)->name, a, l->key, b, c->path);
	return FR_ESAFETY;
}

/* "path:line: [section] key = 'value'" of a recipe key, or "path: [section]
 * key (default)" when the file does not set it, so that a refusal reads
 * like the recipe loader's own messages. */
static void
recipe_where(const struct recipe *r, const char *section, const char *key,
	     char *buf, size_t n)
{
	char val[256];
	int line = r->text != NULL ? conf_find_line(r->text, section, key, val, sizeof val) : 0;

	if (line > 0)
		snprintf(buf, n, "%s:%d: [%s] %s = '%s': set point", r->path, line,
			 section, key, val);
	else
		snprintf(buf, n, "%s: [%s] %s (default): set point", r->path, section, key);
}

/* A recipe value against one limit: "<where> stress_sp 40 MPa exceeds
 * max_stress 35 MPa of <rig config> (allowed: up to 35 MPa)". */
static int
recipe_over(const struct rigconf *c, const struct recipe *r, const struct limit *l,
	    double v, const char *section, const char *key, char *err, size_t errlen)
{
	char where[900], b[64];
	size_t len;
	int rc;

	if (!(v > l->max) && !isnan(v))
		return 0;
	recipe_where(r, section, key, where, sizeof where);
	if ((rc = over(c, l, isnan(v) ? INFINITY : v, where, err, errlen)) < 0 &&
	    (len = strlen(err)) + 1 < errlen) {
		fmt_qty(l->max, l->dim, l->unit, b, sizeof b);
		snprintf(err + len, errlen - len, " (allowed: up to %s)", b);
	}
	return rc;
}

int
safety_check_recipe(const struct rigconf *c, const struct recipe *r,
		    char *err, size_t errlen)
{
	const struct limit stress = { CH_STRESS_SP, "max_stress", "MPa", UNITS_PRESSURE, c->max_stress };
	const struct limit flow = { CH_FLOW_SP, "max_flow", "mL/min", UNITS_FLOW, c->max_flow };
	const struct limit temp = { CH_TEMP_SP, "max_temperature", "C", UNITS_TEMPERATURE, c->max_temperature };
	const struct limit ramp = { CH_RAMP_SP, "max_ramp", "MPa/min", UNITS_STRESS_RATE, c->max_ramp };
	const struct limit bpr = { CH_BPR_SP, "max_inlet_pressure", "MPa", UNITS_PRESSURE, c->max_inlet_pressure };
	const struct limit stir = { CH_STIR_SP, "max_stirrer", "rpm", UNITS_ROTATION, c->max_stirrer };
	char sec[32];
	int rc;

	for (size_t i = 0; i < r->n_stages; i++) {
		if ((rc = recipe_over(c, r, &stress, r->stage[i].stress, "stages", "stress",
				      err, errlen)) < 0)
			return rc;
		/* A stage's own flow is written in [stage N], as numbered here. */
		snprintf(sec, sizeof sec, "stage %zu", i + 1);
		if (r->text == NULL || conf_find_line(r->text, sec, "flow", NULL, 0) == 0)
			snprintf(sec, sizeof sec, "conditions");
		if ((rc = recipe_over(c, r, &flow, r->stage[i].flow, sec, "flow", err, errlen)) < 0)
			return rc;
	}
	if ((rc = recipe_over(c, r, &temp, r->temperature, "conditions", "temperature",
			      err, errlen)) < 0 ||
	    (rc = recipe_over(c, r, &ramp, r->ramp, "conditions", "ramp", err, errlen)) < 0 ||
	    (rc = recipe_over(c, r, &bpr, r->back_pressure, "conditions", "back_pressure",
			      err, errlen)) < 0)
		return rc;
	/* The stirrer speed is checked even when no stage has fines: a value
	 * the rig cannot run is a wrong recipe either way. */
	return recipe_over(c, r, &stir, r->stirrer, "fines", "stirrer", err, errlen);
}

int
safety_check_setpoint(const struct rigconf *c, enum chan ch, double si,
		      char *err, size_t errlen)
{
	struct limit l = { ch, NULL, NULL, UNITS_NONE, INFINITY };

	if (!isfinite(si)) {
		snprintf(err, errlen, "set point %s = %g is not a number",
			 chan_info(ch) ? chan_info(ch)->name : "?", si);
		return FR_EINVAL;
	}
	switch (ch) {
	case CH_STRESS_SP: l = (struct limit){ ch, "max_stress", "MPa", UNITS_PRESSURE, c->max_stress }; break;
	case CH_FLOW_SP:   l = (struct limit){ ch, "max_flow", "mL/min", UNITS_FLOW, c->max_flow }; break;
	case CH_TEMP_SP:   l = (struct limit){ ch, "max_temperature", "C", UNITS_TEMPERATURE, c->max_temperature }; break;
	case CH_RAMP_SP:   l = (struct limit){ ch, "max_ramp", "MPa/min", UNITS_STRESS_RATE, c->max_ramp }; break;
	case CH_BPR_SP:    l = (struct limit){ ch, "max_inlet_pressure", "MPa", UNITS_PRESSURE, c->max_inlet_pressure }; break;
	case CH_STIR_SP:   l = (struct limit){ ch, "max_stirrer", "rpm", UNITS_ROTATION, c->max_stirrer }; break;
	default:           return 0;
	}
	return over(c, &l, si, "set point", err, errlen);
}

int
safety_check_frame(const struct rigconf *c, const struct frame *f,
		   char *err, size_t errlen)
{
	const struct limit lim[] = {
		{ CH_STRESS, "max_stress", "MPa", UNITS_PRESSURE, c->max_stress },
		{ CH_P_IN, "max_inlet_pressure", "MPa", UNITS_PRESSURE, c->max_inlet_pressure },
		{ CH_DP, "max_dp", "kPa", UNITS_PRESSURE, c->max_dp },
		{ CH_TEMP, "max_temperature", "C", UNITS_TEMPERATURE, c->max_temperature },
	};
	int rc;

	/* A NaN (no reading) is not a violation here: stale and missing data
	 * are the driver's and the reduction's business. */
	for (size_t i = 0; i < sizeof lim / sizeof lim[0]; i++)
		if ((rc = over(c, &lim[i], f->v[lim[i].ch], "measured", err, errlen)) < 0)
			return rc;
	return 0;
}

/* x clamped into [lo, hi]; NaN gives lo. */
static double
clamp(double x, double lo, double hi)
{
	return !(x > lo) ? lo : x > hi ? hi : x;
}

int
safety_safe_state(const struct rigconf *c, struct drv *d, const struct frame *last,
		  double ramp, char *err, size_t errlen)
{
	int first = 0, rc;
	double hold = last != NULL && isfinite(last->v[CH_STRESS]) ? last->v[CH_STRESS] : NAN;

	/* Every value written here is clamped into its channel's range: the
	 * measured stress at zero load reads a few kPa below zero, and a
	 * set point the instrument refuses would leave the rig unsafe because
	 * of sensor noise.  The jack's range is 0 .. max_stress; its rate
	 * (0, max_ramp], the configured limit when the recipe's is unusable.
	 * Order matters: stop what pushes fluid first, then settle the jack. */
	if ((rc = drv_write(d, CH_ROUTE_SP, 0)) < 0 && first == 0)
		first = rc;
	if ((rc = drv_write(d, CH_STIR_SP, 0)) < 0 && first == 0)
		first = rc;
	if (c->safe_pump_stop && (rc = drv_write(d, CH_FLOW_SP, 0)) < 0 && first == 0)
		first = rc;
	if (c->safe_stress_ramp) {
		double rate = ramp > 0 && ramp <= c->max_ramp ? ramp : c->max_ramp;

		if ((rc = drv_write(d, CH_RAMP_SP, rate)) < 0 && first == 0)
			first = rc;
		if ((rc = drv_write(d, CH_STRESS_SP, 0)) < 0 && first == 0)
			first = rc;
	} else if (isfinite(hold)) {
		/* Hold where the pack is, but never above the limit nor below
		 * zero. */
		if ((rc = drv_write(d, CH_STRESS_SP, clamp(hold, 0.0, c->max_stress))) < 0 &&
		    first == 0)
			first = rc;
	}
	if (first < 0) {
		snprintf(err, errlen, "safe state incomplete: %s", d->err);
		return first;
	}
	/* A driver keeps what it cannot deliver to a lost device until it
	 * reconnects: say so rather than claim a safe rig. */
	if (last != NULL && isfinite(last->v[CH_STATUS]) && last->v[CH_STATUS] >= 0 &&
	    last->v[CH_STATUS] < 4294967296.0 &&     /* else the cast is undefined */
	    ((unsigned)last->v[CH_STATUS] & STATUS_COMMS_FAULT)) {
		snprintf(err, errlen, "safe state incomplete: comms lost, the set points go out when "
			 "the instruments reconnect (their own watchdogs must act meanwhile)");
		return FR_EDRIVER;
	}
	return 0;
}

/* ---- watchdog and fault policy ---- */

#define SPIKE_REL   0.2      /* -, share of the last good dp */
#define SPIKE_ABS   200.0    /* Pa */
#define SPIKE_STEP  5        /* ticks: a jump that persists is a step, not a spike */

void
safety_watch_init(struct safety_watch *w, const struct rigconf *c)
{
	memset(w, 0, sizeof *w);
	w->watchdog = c->watchdog > 0 ? c->watchdog : 10.0;
}

/* Names of the fault bits, for the event text. */
static void
bit_names(unsigned bits, char *buf, size_t n)
{
	static const char *const names[] = {
		"jack fault", "pump stall", "bpr fault", "oven fault", "dp over range",
		"p_in over range", "p_out over range", "lvdt fault", "stirrer fault",
		"sensor fault", "comms lost",
	};
	size_t len = 0;

	buf[0] = '\0';
	for (unsigned i = 0; i < sizeof names / sizeof names[0]; i++)
		if (bits & (1u << i) && len + 2 < n) {
			snprintf(buf + len, n - len, "%s%s", len ? ", " : "", names[i]);
			len = strlen(buf);
		}
}

/* Why this frame is bad ("" if it is not). */
static void
judge(struct safety_watch *w, const struct frame *f, int measuring, char *why, size_t n,
      unsigned *bits_out)
{
	static const enum chan needed[] = { CH_DP, CH_FLOW, CH_TEMP, CH_WIDTH_L, CH_WIDTH_R };
	double st = f->v[CH_STATUS], dp = f->v[CH_DP];
	unsigned bits = isfinite(st) && st >= 0 && st < 4294967296.0 ? (unsigned)st & STATUS_FAULT_MASK : 0;
	size_t len;

	why[0] = '\0';
	bit_names(bits, why, n);
	for (size_t i = 0; i < sizeof needed / sizeof needed[0]; i++)
		if (isnan(f->v[needed[i]]) && (len = strlen(why)) + 2 < n)
			snprintf(why + len, n - len, "%sno %s reading", len ? ", " : "",
				 chan_info(needed[i])->name);
	*bits_out = bits;
	if (!isfinite(dp))
		return;
	if (measuring && w->have_dp && fabs(dp - w->last_dp) > SPIKE_REL * fabs(w->last_dp) + SPIKE_ABS &&
	    ++w->spike_run < SPIKE_STEP) {
		if ((len = strlen(why)) + 2 < n)
			snprintf(why + len, n - len, "%sdp spike %.0f Pa (last good %.0f Pa)",
				 len ? ", " : "", dp, w->last_dp);
		return;
	}
	if (why[0] == '\0') {
		w->last_dp = dp;
		w->have_dp = 1;
		w->spike_run = 0;
	}
}

int
safety_watch(struct safety_watch *w, const struct frame *f, int measuring, const char *note,
	     safety_event_fn ev, void *user, char *err, size_t errlen)
{
	char why[400], msg[FR_ERRLEN + 64];
	unsigned bits;

	if (note != NULL && note[0] != '\0' && strcmp(note, w->last_note) != 0)
		ev(user, f->t, "warn", "driver", note);
	snprintf(w->last_note, sizeof w->last_note, "%s", note != NULL ? note : "");
	judge(w, f, measuring, why, sizeof why, &bits);
	if (why[0] == '\0') {
		if (w->bad) {
			char b[200];
			bit_names(w->bad_bits, b, sizeof b);
			snprintf(msg, sizeof msg, "recovered after %.3g s%s%s", f->t - w->bad_since,
				 b[0] ? ": " : "", b);
			ev(user, f->t, "info", "recovery", msg);
		}
		w->bad = 0;
		w->bad_ticks = 0;
		w->bad_bits = 0;
		return 0;
	}
	if (!w->bad) {
		w->bad = 1;
		w->bad_since = f->t;
		snprintf(msg, sizeof msg, "bad data: %s", why);
		ev(user, f->t, "warn", "fault", msg);
	} else if ((bits & ~w->bad_bits) != 0) {
		snprintf(msg, sizeof msg, "bad data continues: %s", why);
		ev(user, f->t, "warn", "fault", msg);
	}
	w->bad_bits |= bits;
	w->bad_ticks++;
	if (f->t - w->bad_since > w->watchdog) {
		snprintf(err, errlen, "watchdog: %s for %.3g s, longer than the watchdog %.3g s",
			 why, f->t - w->bad_since, w->watchdog);
		return FR_ESAFETY;
	}
	return SAFETY_BAD_DATA;
}
