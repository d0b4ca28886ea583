/* recipe.c -- a test procedure read from an INI file: the table behind recipe.h.
 *
 * conf_load does the reading, the units and the single-key checks.  What it
 * cannot do is here: the [stages] stress list (a list, or a range with a
 * step), the numbered [stage N] overrides, and the checks that need more
 * than one key (hold against the measurement window, windows against the
 * tick).  Those later checks find the key's line in the verbatim text so
 * that their messages read like conf_load's. */
#include <ctype.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "conf.h"
#include "err.h"
#include "recipe.h"
#include "units.h"
#include "util.h"

/* What a run can live with.  A value outside these bounds is not a slow
 * test but a broken one: a hold or a timeout of a million hours, a window
 * of more frames than memory holds, a ramp so slow that loading a stage
 * never ends.  Each bound is far beyond any procedure of the conductivity
 * standards (50 h at a stress is a long-term test; loading runs at about
 * 0.7 MPa/min), and every one is checked before a test row exists. */
#define HOLD_MAX     (1000.0 * 3600.0)   /* s, time at one stress */
#define TIMEOUT_MAX  (100.0 * 3600.0)    /* s, stability (and prepare) timeout */
#define WINDOW_MAX   (24.0 * 3600.0)     /* s, stability and measurement windows */
#define RAMP_MIN     (0.01e6 / 60.0)     /* Pa/s: 0.01 MPa/min, 35 MPa in 58 h */

/* Per-stage overrides that [stage N] set (bits of rload.ov_set). */
enum { OV_HOLD = 1, OV_FLOW = 2, OV_FINES = 4 };

/* One load in progress: the recipe, plus what the file said that struct
 * recipe does not keep.  The recipe is the first member, so the key table's
 * offsets and the `other` callback address the same object. */
struct rload {
	struct recipe r;
	double hold;                           /* [stages] hold, s */
	int    have_stress, have_hold;
	unsigned ov_set[RECIPE_MAX_STAGES];
	struct recipe_stage ov[RECIPE_MAX_STAGES];
	char   ov_section[RECIPE_MAX_STAGES][32];  /* as written, for messages */
};

#define NOB NAN
#define RF(field) offsetof(struct rload, r.field)

#define QTY(sec, k, dim, off, req, lo, hi, exp) \
	{ sec, k, CONF_QTY, dim, off, 0, 0, 0, NULL, req, lo, hi, exp }
#define STR(sec, k, field, req, exp) \
	{ sec, k, CONF_STRING, UNITS_NONE, RF(field), sizeof(((struct recipe *)0)->field), \
	  0, 0, NULL, req, NOB, NOB, exp }

static const char *const route_choices[] = { "bypass", "container", NULL };

static const struct conf_key recipe_keys[] = {
	STR("test", "name", name, 1, "a test name"),
	STR("test", "operator", operator_name, 0, "the operator's name"),
	STR("test", "sample", sample, 0, "a sample label"),

	QTY("cell", "length", UNITS_LENGTH, RF(length), 1, NOB, NOB,
	    "the port spacing along the flow, e.g. 10 cm"),
	QTY("cell", "width", UNITS_LENGTH, RF(width), 1, NOB, NOB,
	    "the cell's extent across the flow, e.g. 5 cm"),

	{ "proppant", "mesh", CONF_MESH, UNITS_NONE, RF(mesh), sizeof(((struct recipe *)0)->mesh),
	  RF(d_max), RF(d_min), NULL, 1, NOB, NOB, "a sieve range such as 20/40" },
	QTY("proppant", "loading", UNITS_AREAL_MASS, RF(loading), 1, NOB, NOB,
	    "an areal loading, e.g. 5 kg/m2"),
	STR("proppant", "type", proppant_type, 0, "a proppant type, e.g. ceramic"),

	STR("fluid", "name", fluid, 1, "a fluid name, e.g. 2 wt% KCl brine"),
	{ "fluid", "viscosity", CONF_QTY_AUTO, UNITS_VISCOSITY, RF(viscosity), 0,
	  RF(visc_auto), 0, NULL, 0, NOB, NOB, "auto, or a viscosity such as 1 mPa.s" },
	QTY("fluid", "salinity", UNITS_FRACTION, RF(salinity), 0, 0.0, 0.3,
	    "a salt mass fraction, 0..30 %"),

	QTY("conditions", "temperature", UNITS_TEMPERATURE, RF(temperature), 1,
	    273.15, 473.15, "a cell temperature, 0..200 C"),
	QTY("conditions", "back_pressure", UNITS_PRESSURE, RF(back_pressure), 0,
	    0.0, NOB, "an absolute outlet pressure, e.g. 1 atm"),
	QTY("conditions", "flow", UNITS_FLOW, RF(flow), 1, NOB, NOB,
	    "a pump rate, e.g. 200 mL/min"),
	QTY("conditions", "ramp", UNITS_STRESS_RATE, RF(ramp), 0, NOB, NOB,
	    "a stress rate, e.g. 0.7 MPa/min"),
	QTY("conditions", "rate_step_at", UNITS_FRACTION, RF(rate_step_at), 0, 0.0, 0.99,
	    "a share of the rig's max_dp, 0..99 % (0 %: off), e.g. 80 %"),
	QTY("conditions", "rate_step_factor", UNITS_FRACTION, RF(rate_step_factor), 0,
	    0.05, 0.95, "the lowered rate's share of the rate, 5..95 %, e.g. 50 %"),
	QTY("conditions", "rate_min", UNITS_FLOW, RF(rate_min), 0, NOB, NOB,
	    "the lowest pump rate of the step-down, e.g. 25 mL/min"),

	QTY("fines", "fraction", UNITS_FRACTION, RF(fines), 0, 0.0, 0.5,
	    "a fines mass fraction, 0..50 %"),
	QTY("fines", "stirrer", UNITS_ROTATION, RF(stirrer), 0, 0.0, NOB,
	    "a stirrer speed, e.g. 300 rpm"),
	{ "fines", "route", CONF_CHOICE, UNITS_NONE, RF(route_container), 0, 0, 0,
	  route_choices, 0, NOB, NOB, "bypass or container" },
	{ "fines", "every_stage", CONF_BOOL, UNITS_NONE, RF(fines_every_stage), 0, 0, 0,
	  NULL, 0, NOB, NOB, "yes or no" },

	QTY("stability", "window", UNITS_TIME, RF(stab_window), 0, NOB, NOB,
	    "a stability window, e.g. 10 min"),
	QTY("stability", "threshold", UNITS_FRACTION, RF(stab_threshold), 0, NOB, NOB,
	    "a drift fraction, e.g. 1 %"),
	QTY("stability", "timeout", UNITS_TIME, RF(stab_timeout), 0, NOB, NOB,
	    "a time, e.g. 2 h"),
	QTY("stability", "measure", UNITS_TIME, RF(measure_window), 0, NOB, NOB,
	    "a measurement window, e.g. 10 min"),
	QTY("stability", "tick", UNITS_TIME, RF(tick), 0, 0.01, 60.0,
	    "a sampling period, 0.01..60 s"),
};

/* [stages] is not in recipe_keys: conf_load gives the `other` callback only
 * sections its table does not know, and stress is parsed here.  So [stages]
 * hold comes through the callback too, and is applied with conf_set. */
static const char *const failed_choices[] = { "continue", "stop", NULL };  /* index = stop_on_failed */

static const struct conf_key stages_keys[] = {
	QTY("stages", "hold", UNITS_TIME, offsetof(struct rload, hold), 1, NOB, NOB,
	    "a time at each stress, e.g. 1 h"),
	{ "stages", "on_failed_stage", CONF_CHOICE, UNITS_NONE, RF(stop_on_failed), 0, 0, 0,
	  failed_choices, 0, NOB, NOB, "continue or stop" },
};

/* [stage N] keys, applied with conf_set to one struct recipe_stage. */
static const struct conf_key stage_keys[] = {
	QTY("stage", "hold", UNITS_TIME, offsetof(struct recipe_stage, hold), 0,
	    NOB, NOB, "a time at this stress, e.g. 1 h"),
	QTY("stage", "flow", UNITS_FLOW, offsetof(struct recipe_stage, flow), 0,
	    NOB, NOB, "a pump rate, e.g. 200 mL/min"),
	QTY("stage", "fines", UNITS_FRACTION, offsetof(struct recipe_stage, fines), 0,
	    0.0, 0.5, "a fines mass fraction, 0..50 %"),
};

#define NKEYS(t) (sizeof(t) / sizeof((t)[0]))

static const char stress_expect[] =
	"a comma list of stresses (3 MPa, 9 MPa) or 'A to B step S'";

/* ---- [stages] stress ---- */

static int
stress_one(char *text, double *si, char *err, size_t errlen)
{
	char *t = fr_trim(text);
	int rc;

	if (*t == '\0') {
		snprintf(err, errlen, "empty item in the list (expected %s)", stress_expect);
		return FR_EPARSE;
	}
	rc = units_parse(t, UNITS_PRESSURE, si, err, errlen);
	if (rc < 0)
		return rc;
	if (!(*si > 0)) {
		snprintf(err, errlen, "stress '%s' must be > 0", t);
		return FR_ERANGE;
	}
	return 0;
}

/* "A to B step S": A, A+S, ..., B inclusive; B < A steps down (unloading). */
static int
stress_range(struct recipe *r, char *buf, char *to, char *err, size_t errlen)
{
	char *step = strstr(to, " step ");
	double a, b, s, n, k;
	int rc;

	if (step == NULL) {
		snprintf(err, errlen, "a range needs a step (expected 'A to B step S')");
		return FR_EPARSE;
	}
	*to = '\0';
	*step = '\0';
	if ((rc = stress_one(buf, &a, err, errlen)) < 0 ||
	    (rc = stress_one(to + 4, &b, err, errlen)) < 0 ||
	    (rc = stress_one(step + 6, &s, err, errlen)) < 0)
		return rc;
	n = fabs(b - a) / s;
	k = nearbyint(n);
	if (fabs(n - k) > 1e-9 * fmax(n, 1.0)) {
		snprintf(err, errlen, "step %s does not divide %s to %s evenly "
			 "(%.6g steps)", fr_trim(step + 6), fr_trim(buf), fr_trim(to + 4), n);
		return FR_EINVAL;
	}
	if (k + 1 > RECIPE_MAX_STAGES) {
		snprintf(err, errlen, "%.0f stages, more than %d", k + 1, RECIPE_MAX_STAGES);
		return FR_ERANGE;
	}
	r->n_stages = (size_t)k + 1;
	for (size_t i = 0; i < r->n_stages; i++)
		r->stage[i].stress = a + (b >= a ? 1.0 : -1.0) * s * (double)i;
	r->stage[r->n_stages - 1].stress = b;   /* exactly as written */
	return 0;
}

static int
stress_list(struct recipe *r, char *buf, char *err, size_t errlen)
{
	char *p = buf;
	size_t n = 0;
	int rc;

	for (;;) {
		char *comma = strchr(p, ',');

		if (comma != NULL)
			*comma = '\0';
		if (n == RECIPE_MAX_STAGES) {
			snprintf(err, errlen, "more than %d stages", RECIPE_MAX_STAGES);
			return FR_ERANGE;
		}
		if ((rc = stress_one(p, &r->stage[n].stress, err, errlen)) < 0)
			return rc;
		n++;
		if (comma == NULL)
			break;
		p = comma + 1;
	}
	r->n_stages = n;
	return 0;
}

static int
parse_stress(struct rload *w, const char *value, char *err, size_t errlen)
{
	char buf[512];
	char *to;
	int rc;

	if (strlen(value) >= sizeof(buf)) {
		snprintf(err, errlen, "too long (expected %s)", stress_expect);
		return FR_EPARSE;
	}
	memcpy(buf, value, strlen(value) + 1);
	to = strstr(buf, " to ");
	if (to != NULL)
		rc = stress_range(&w->r, buf, to, err, errlen);
	else
		rc = stress_list(&w->r, buf, err, errlen);
	if (rc < 0)
		return rc;
	w->have_stress = 1;
	return 1;
}

/* ---- [stage N] ---- */

/* "stage N" -> N (1-based); 0 if the section is not a stage section at all,
 * < 0 with err filled if it is one with a bad number. */
static int
stage_number(const char *section, char *err, size_t errlen)
{
	const char *p;
	char *end;
	long n;

	if (strncmp(section, "stage", 5) != 0 ||
	    (section[5] != '\0' && !isspace((unsigned char)section[5])))
		return 0;
	p = section + 5;
	while (isspace((unsigned char)*p))
		p++;
	if (!isdigit((unsigned char)*p)) {
		snprintf(err, errlen, "stage sections are numbered: [stage 1] .. [stage %d]",
			 RECIPE_MAX_STAGES);
		return FR_EPARSE;
	}
	n = strtol(p, &end, 10);
	if (*end != '\0') {
		snprintf(err, errlen, "stage sections are numbered: [stage 1] .. [stage %d]",
			 RECIPE_MAX_STAGES);
		return FR_EPARSE;
	}
	if (n < 1 || n > RECIPE_MAX_STAGES) {
		snprintf(err, errlen, "stage number %ld outside 1..%d", n, RECIPE_MAX_STAGES);
		return FR_ERANGE;
	}
	return (int)n;
}

static int
stage_key(struct rload *w, int n, const char *section, const char *key,
	  const char *value, char *err, size_t errlen)
{
	unsigned bit;
	int rc;

	if (strcmp(key, "hold") == 0)
		bit = OV_HOLD;
	else if (strcmp(key, "flow") == 0)
		bit = OV_FLOW;
	else if (strcmp(key, "fines") == 0)
		bit = OV_FINES;
	else {
		snprintf(err, errlen, "unknown key '%s' in [%s] (expected one of: hold, "
			 "flow, fines)", key, section);
		return 0;
	}
	/* conf_load finds a key given twice in one section; this is the same
	 * stage written two ways ("stage 2", "stage 02"). */
	if (w->ov_set[n - 1] & bit) {
		snprintf(err, errlen, "duplicate key (also given in [%s])",
			 w->ov_section[n - 1]);
		return FR_EPARSE;
	}
	rc = conf_set(stage_keys, NKEYS(stage_keys), &w->ov[n - 1], "stage", key,
		      value, err, errlen);
	if (rc < 0)
		return rc;
	w->ov_set[n - 1] |= bit;
	if (w->ov_section[n - 1][0] == '\0')
		snprintf(w->ov_section[n - 1], sizeof(w->ov_section[0]), "%s", section);
	return 1;
}

static int
recipe_other(void *obj, const char *section, const char *key, const char *value,
	     char *err, size_t errlen)
{
	struct rload *w = obj;
	int n, rc;

	if (strcmp(section, "stages") == 0) {
		if (strcmp(key, "stress") == 0)
			return parse_stress(w, value, err, errlen);
		if (strcmp(key, "hold") != 0 && strcmp(key, "on_failed_stage") != 0) {
			snprintf(err, errlen, "unknown key '%s' in [stages] (expected one "
				 "of: stress, hold, on_failed_stage)", key);
			return 0;
		}
		rc = conf_set(stages_keys, NKEYS(stages_keys), w, section, key, value,
			      err, errlen);
		if (rc < 0)
			return rc;
		if (strcmp(key, "hold") == 0)
			w->have_hold = 1;
		return 1;
	}
	n = stage_number(section, err, errlen);
	if (n == 0)
		snprintf(err, errlen, "unknown section [%s] (expected one of: [test], "
			 "[cell], [proppant], [fluid], [conditions], [fines], [stages], "
			 "[stage N], [stability])", section);
	if (n <= 0)
		return n;
	return stage_key(w, n, section, key, value, err, errlen);
}

/* ---- checks after loading ---- */

/* Write "<path>:<line>: [<section>] <key> = '<value>': <reason>" and return
 * code; a key that the file does not set is named as a default. */
static int __attribute__((format(printf, 7, 8)))
bad(const struct rload *w, const char *section, const char *key, int code,
    char *err, size_t errlen, const char *fmt, ...)
{
	char val[256];
	int line, n;
	va_list ap;

	line = conf_find_line(w->r.text, section, key, val, sizeof(val));
	if (line > 0)
		n = snprintf(err, errlen, "%s:%d: [%s] %s = '%s': ", w->r.path, line,
			     section, key, val);
	else
		n = snprintf(err, errlen, "%s: [%s] %s (default): ", w->r.path, section, key);
	if (n >= 0 && (size_t)n < errlen) {
		va_start(ap, fmt);
		vsnprintf(err + n, errlen - (size_t)n, fmt, ap);
		va_end(ap);
	}
	return code;
}

/* Stage sections beyond the stress list, then every stage's hold, flow and
 * fines from the defaults unless [stage N] set them. */
static int
fill_stages(struct rload *w, char *err, size_t errlen)
{
	struct recipe *r = &w->r;

	if (!w->have_stress) {
		snprintf(err, errlen, "%s: [stages] stress: missing (expected %s)",
			 r->path, stress_expect);
		return FR_EMISSING;
	}
	if (!w->have_hold) {
		snprintf(err, errlen, "%s: [stages] hold: missing (expected %s)", r->path,
			 stages_keys[0].expect);
		return FR_EMISSING;
	}
	for (size_t i = r->n_stages; i < RECIPE_MAX_STAGES; i++) {
		if (w->ov_set[i] == 0)
			continue;
		snprintf(err, errlen, "%s:%d: [%s]: beyond the last stage ([stages] "
			 "stress lists %zu: expected [stage 1] .. [stage %zu])", r->path,
			 conf_find_line(r->text, w->ov_section[i], NULL, NULL, 0),
			 w->ov_section[i], r->n_stages, r->n_stages);
		return FR_ERANGE;
	}
	for (size_t i = 0; i < r->n_stages; i++) {
		struct recipe_stage *st = &r->stage[i];

		st->hold = w->ov_set[i] & OV_HOLD ? w->ov[i].hold : w->hold;
		st->flow = w->ov_set[i] & OV_FLOW ? w->ov[i].flow : r->flow;
		st->fines = w->ov_set[i] & OV_FINES ? w->ov[i].fines : r->fines;
	}
	return 0;
}

/* A time in the unit a person reads it in. */
static const char *
fmt_time(double s, char *buf, size_t n)
{
	const char *unit = s < 120.0 ? "s" : s < 7200.0 ? "min" : "h";

	if (units_format(s, UNITS_TIME, unit, 4, buf, n) < 0)
		snprintf(buf, n, "%g s", s);
	return buf;
}

static int
check_stages(struct rload *w, char *err, size_t errlen)
{
	const struct recipe *r = &w->r;
	char hi[32];

	for (size_t i = 0; i < r->n_stages; i++) {
		const struct recipe_stage *st = &r->stage[i];
		int own = (w->ov_set[i] & OV_HOLD) != 0;

		if (!(st->hold >= r->measure_window))
			return bad(w, own ? w->ov_section[i] : "stages", "hold", FR_ERANGE,
				   err, errlen, "shorter than the measurement window "
				   "([stability] measure = %g s)", r->measure_window);
		if (!(st->hold <= HOLD_MAX))
			return bad(w, own ? w->ov_section[i] : "stages", "hold", FR_ERANGE,
				   err, errlen, "longer than %s (allowed: the measurement "
				   "window, %g s, to %s)", fmt_time(HOLD_MAX, hi, sizeof hi),
				   r->measure_window, hi);
		if (!(st->flow > 0))
			return bad(w, w->ov_section[i], "flow", FR_ERANGE, err, errlen,
				   "must be > 0");
		if (r->rate_step_at > 0 && !(r->rate_min <= st->flow))
			return bad(w, "conditions", "rate_min", FR_ERANGE, err, errlen,
				   "above stage %zu's flow %g mL/min (expected > 0 and at most "
				   "every stage's flow)", i + 1, st->flow * 60e6);
	}
	return 0;
}

/* A stability or measurement window: at least 10 ticks (the lower check
 * is check_recipe's), at most WINDOW_MAX and RECIPE_WINDOW_TICKS_MAX frames,
 * which is what the sequencer's buffer holds. */
static int
check_window(struct rload *w, const char *key, double v, char *err, size_t errlen)
{
	double tick = w->r.tick, most = fmin(WINDOW_MAX, RECIPE_WINDOW_TICKS_MAX * tick);
	char lo[32], hi[32];

	if (v <= most)
		return 0;
	return bad(w, "stability", key, FR_ERANGE, err, errlen,
		   "longer than %s (allowed: 10 ticks, %s, to %s; at most 24 h and "
		   "%d ticks of %g s)", fmt_time(most, hi, sizeof hi),
		   fmt_time(10 * tick, lo, sizeof lo), hi, RECIPE_WINDOW_TICKS_MAX, tick);
}

static int
check_recipe(struct rload *w, char *err, size_t errlen)
{
	const struct recipe *r = &w->r;
	char hi[32];
	int rc;

	if (!(r->length > 0 && r->length < 1.0))
		return bad(w, "cell", "length", FR_ERANGE, err, errlen, "expected > 0 and < 1 m");
	if (!(r->width > 0 && r->width < 1.0))
		return bad(w, "cell", "width", FR_ERANGE, err, errlen, "expected > 0 and < 1 m");
	if (!(r->loading > 0))
		return bad(w, "proppant", "loading", FR_ERANGE, err, errlen, "must be > 0");
	if (!r->visc_auto && !(r->viscosity > 0))
		return bad(w, "fluid", "viscosity", FR_ERANGE, err, errlen, "must be > 0");
	if (!(r->flow > 0))
		return bad(w, "conditions", "flow", FR_ERANGE, err, errlen, "must be > 0");
	if (r->rate_step_at == 0 && (conf_find_line(r->text, "conditions", "rate_step_factor",
						    NULL, 0) > 0 ||
				     conf_find_line(r->text, "conditions", "rate_min", NULL, 0) > 0))
		return bad(w, "conditions", "rate_step_at", FR_EINVAL, err, errlen,
			   "the rate step-down is off, so rate_step_factor and rate_min would "
			   "do nothing (expected rate_step_at, e.g. 80 %%, or neither key)");
	if (r->rate_step_at > 0 && !(r->rate_min > 0))
		return bad(w, "conditions", "rate_min", FR_ERANGE, err, errlen, "must be > 0");
	if (!(r->ramp >= RAMP_MIN))
		return bad(w, "conditions", "ramp", FR_ERANGE, err, errlen,
			   "below %g MPa/min (allowed: %g MPa/min to the rig's [limits] "
			   "max_ramp; slower, loading a stage would not end)",
			   RAMP_MIN * 60e-6, RAMP_MIN * 60e-6);
	if (!(r->stab_threshold > 0 && r->stab_threshold < 0.5))
		return bad(w, "stability", "threshold", FR_ERANGE, err, errlen,
			   "expected > 0 and < 50 %%");
	if (!(r->stab_window >= 10 * r->tick))
		return bad(w, "stability", "window", FR_ERANGE, err, errlen,
			   "shorter than 10 ticks (tick = %g s)", r->tick);
	if (!(r->measure_window >= 10 * r->tick))
		return bad(w, "stability", "measure", FR_ERANGE, err, errlen,
			   "shorter than 10 ticks (tick = %g s)", r->tick);
	if ((rc = check_window(w, "window", r->stab_window, err, errlen)) < 0 ||
	    (rc = check_window(w, "measure", r->measure_window, err, errlen)) < 0)
		return rc;
	if (!(r->stab_timeout >= r->stab_window))
		return bad(w, "stability", "timeout", FR_ERANGE, err, errlen,
			   "shorter than the stability window (%g s)", r->stab_window);
	if (!(r->stab_timeout <= TIMEOUT_MAX))
		return bad(w, "stability", "timeout", FR_ERANGE, err, errlen,
			   "longer than %s (allowed: the stability window, %g s, to %s)",
			   fmt_time(TIMEOUT_MAX, hi, sizeof hi), r->stab_window, hi);
	return check_stages(w, err, errlen);
}

/* ---- public ---- */

static void
set_defaults(struct recipe *r)
{
	r->visc_auto = 1;
	r->viscosity = NAN;
	r->salinity = 0.02;
	r->back_pressure = 101325.0;
	r->ramp = 0.7e6 / 60.0;
	r->rate_step_at = 0.0;
	r->rate_step_factor = 0.5;
	r->rate_min = 25e-6 / 60.0;
	r->fines = 0.0;
	r->stirrer = 300.0 / 60.0;
	r->route_container = 1;
	r->fines_every_stage = 1;
	r->stab_window = 600.0;
	r->stab_threshold = 0.01;
	r->stab_timeout = 7200.0;
	r->measure_window = 600.0;
	r->tick = 1.0;
}

/* text == NULL: read the file at path; else parse text, named path. */
static int
load(struct recipe *r, const char *path, const char *text, size_t len, char *err,
     size_t errlen)
{
	struct rload *w = NULL;
	int rc;

	if (r == NULL || path == NULL) {
		snprintf(err, errlen, "recipe_load: NULL %s", r == NULL ? "recipe" : "path");
		return FR_EINVAL;
	}
	memset(r, 0, sizeof(*r));
	/* Too big for a comfortable stack frame with the overrides. */
	if ((w = calloc(1, sizeof(*w))) == NULL) {
		snprintf(err, errlen, "%s: out of memory", path);
		return FR_ENOMEM;
	}
	if ((size_t)snprintf(w->r.path, sizeof(w->r.path), "%s", path) >= sizeof(w->r.path)) {
		snprintf(err, errlen, "%.64s...: path longer than %zu bytes", path,
			 sizeof(w->r.path) - 1);
		rc = FR_EINVAL;
		goto out;
	}
	set_defaults(&w->r);
	if (text != NULL)
		rc = conf_load_text(path, text, len, recipe_keys, NKEYS(recipe_keys), w,
				    recipe_other, &w->r.text, err, errlen);
	else
		rc = conf_load(path, recipe_keys, NKEYS(recipe_keys), w, recipe_other,
			       &w->r.text, err, errlen);
	if (rc < 0)
		goto out;
	if ((rc = fill_stages(w, err, errlen)) < 0 || (rc = check_recipe(w, err, errlen)) < 0)
		goto out;
	*r = w->r;
	w->r.text = NULL;
out:
	free(w->r.text);
	free(w);
	return rc < 0 ? rc : 0;
}

int
recipe_load(struct recipe *r, const char *path, char *err, size_t errlen)
{
	return load(r, path, NULL, 0, err, errlen);
}

int
recipe_load_text(struct recipe *r, const char *name, const char *text, char *err,
		 size_t errlen)
{
	return load(r, name, text != NULL ? text : "", text != NULL ? strlen(text) : 0,
		    err, errlen);
}

void
recipe_clear(struct recipe *r)
{
	if (r == NULL)
		return;
	free(r->text);
	memset(r, 0, sizeof(*r));
}

double
recipe_max_fines(const struct recipe *r)
{
	double m = 0.0;

	if (r == NULL)
		return 0.0;
	for (size_t i = 0; i < r->n_stages; i++)
		if (r->stage[i].fines > m)
			m = r->stage[i].fines;
	return m;
}
