/* scene_sched.c -- a scene's schedule: [schedule], [stage N], and
 * scene_set on them (see scene.h for the keys). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "scene_sched.h"
#include "units.h"
#include "err.h"

void
sched_raw_init(struct sched_raw *r)
{
	memset(r, 0, sizeof(*r));
	r->n_stress = -1;
}

enum { SK_STRESS, SK_HOLD, SK_FLOW, SK_FINES, SK_INJECTION, SK_VISCOSITY,
       SK_TEMPERATURE, SK_BACK_PRESSURE, SK_COUNT };

static const struct {
	const char *key;
	enum units_dim dim;
} sched_keys[SK_COUNT] = {
	[SK_STRESS] = { "stress", UNITS_PRESSURE },
	[SK_HOLD] = { "hold", UNITS_TIME },
	[SK_FLOW] = { "flow", UNITS_FLOW },
	[SK_FINES] = { "fines", UNITS_FRACTION },
	[SK_INJECTION] = { "injection", UNITS_TIME },
	[SK_VISCOSITY] = { "viscosity", UNITS_VISCOSITY },
	[SK_TEMPERATURE] = { "temperature", UNITS_TEMPERATURE },
	[SK_BACK_PRESSURE] = { "back_pressure", UNITS_PRESSURE },
};

static int
sched_key(const char *key)
{
	for (int i = 0; i < SK_COUNT; i++)
		if (strcmp(sched_keys[i].key, key) == 0)
			return i;
	return -1;
}

/* "A to B step S" or "A, B, C" into out[]; returns the count or < 0. */
static int
stress_list(const char *value, double *out, char *err, size_t errlen)
{
	char buf[512], *p, *tok, *save = NULL;
	const char *to = strstr(value, " to ");
	double a, b, st;
	int n = 0, rc;

	if (to != NULL) {
		const char *step = strstr(to, " step ");
		char ta[128], tb[128];

		if (step == NULL) {
			snprintf(err, errlen, "a range needs a step ('A to B step S')");
			return FR_EPARSE;
		}
		snprintf(ta, sizeof(ta), "%.*s", (int)(to - value), value);
		snprintf(tb, sizeof(tb), "%.*s", (int)(step - to - 4), to + 4);
		if ((rc = units_parse(ta, UNITS_PRESSURE, &a, err, errlen)) < 0
		    || (rc = units_parse(tb, UNITS_PRESSURE, &b, err, errlen)) < 0
		    || (rc = units_parse(step + 6, UNITS_PRESSURE, &st, err, errlen)) < 0)
			return rc;
		if (!(st > 0) || fabs(b - a) / st > SCENE_MAX_STAGES - 1 + 1e-9) {
			snprintf(err, errlen, "the step must be > 0 and give at most "
				 "%d stages", SCENE_MAX_STAGES);
			return FR_ERANGE;
		}
		for (double x = a; n < SCENE_MAX_STAGES
		     && (b >= a ? x <= b + 1e-9 * st : x >= b - 1e-9 * st);
		     x += b >= a ? st : -st)
			out[n++] = x;
		return n;
	}
	if (strlen(value) >= sizeof(buf)) {
		snprintf(err, errlen, "list longer than %zu characters", sizeof(buf) - 1);
		return FR_ERANGE;
	}
	snprintf(buf, sizeof(buf), "%s", value);
	for (p = buf; (tok = strtok_r(p, ",", &save)) != NULL; p = NULL) {
		if (n == SCENE_MAX_STAGES) {
			snprintf(err, errlen, "more than %d stages", SCENE_MAX_STAGES);
			return FR_ERANGE;
		}
		rc = units_parse(tok, UNITS_PRESSURE, &out[n], err, errlen);
		if (rc < 0)
			return rc;
		n++;
	}
	if (n == 0) {
		snprintf(err, errlen, "an empty list of stresses");
		return FR_EPARSE;
	}
	return n;
}

/* One schedule value (not the stress list) into st. */
static int
stage_value(struct scene_stage *st, int k, const char *value, char *err,
	    size_t errlen)
{
	double x;
	int rc;

	if (k == SK_VISCOSITY && strcmp(value, "auto") == 0) {
		st->visc_mode = 1;
		return 0;
	}
	rc = units_parse(value, sched_keys[k].dim, &x, err, errlen);
	if (rc < 0)
		return rc;
	switch (k) {
	case SK_STRESS: st->stress = x; break;
	case SK_HOLD: st->hold = x; break;
	case SK_FLOW: st->flow = x; break;
	case SK_FINES: st->fines = x; break;
	case SK_INJECTION: st->injection = x; break;
	case SK_VISCOSITY: st->visc_mode = 2; st->viscosity = x; break;
	case SK_TEMPERATURE: st->temp = x; break;
	default: st->p_out = x; break;
	}
	return 0;
}

/* N of "stage N", 0 if the section is not one. */
static int
stage_number(const char *section)
{
	char *end;
	long n;

	if (strncmp(section, "stage ", 6) != 0)
		return 0;
	errno = 0;
	n = strtol(section + 6, &end, 10);
	if (errno != 0 || *end != '\0' || end == section + 6 || n < 1
	    || n > SCENE_MAX_STAGES)
		return -1;
	return (int)n;
}

int
sched_take(struct sched_raw *r, const char *section, const char *key,
	   const char *value, char *err, size_t errlen)
{
	int n = stage_number(section), k;

	if (strcmp(section, "schedule") != 0 && n == 0) {
		snprintf(err, errlen, "unknown section [%s] (sections: scene, cell, "
			 "proppant, rock, fluid, fines, numerics, schedule, "
			 "stage N)", section);
		return FR_ENOTFOUND;
	}
	if (n < 0) {
		snprintf(err, errlen, "a stage number must be 1..%d",
			 SCENE_MAX_STAGES);
		return FR_ERANGE;
	}
	k = sched_key(key);
	if (k < 0) {
		snprintf(err, errlen, "unknown key '%s' (expected stress, hold, "
			 "flow, fines, injection, viscosity, temperature, "
			 "back_pressure)", key);
		return FR_ENOTFOUND;
	}
	if (n == 0 && k == SK_STRESS) {
		int c = stress_list(value, r->stress, err, errlen);

		if (c < 0)
			return c;
		r->n_stress = c;
		return 1;
	}
	if (n == 0) {
		r->all_mask |= 1u << k;
		return stage_value(&r->all, k, value, err, errlen) < 0 ? FR_EPARSE : 1;
	}
	r->one_mask[n - 1] |= 1u << k;
	if (n > r->one_line_stage)
		r->one_line_stage = n;
	return stage_value(&r->one[n - 1], k, value, err, errlen) < 0 ? FR_EPARSE : 1;
}

static void
copy_masked(struct scene_stage *dst, const struct scene_stage *src, unsigned m)
{
	if (m & (1u << SK_STRESS)) dst->stress = src->stress;
	if (m & (1u << SK_HOLD)) dst->hold = src->hold;
	if (m & (1u << SK_FLOW)) dst->flow = src->flow;
	if (m & (1u << SK_FINES)) dst->fines = src->fines;
	if (m & (1u << SK_INJECTION)) dst->injection = src->injection;
	if (m & (1u << SK_VISCOSITY)) {
		dst->visc_mode = src->visc_mode;
		dst->viscosity = src->viscosity;
	}
	if (m & (1u << SK_TEMPERATURE)) dst->temp = src->temp;
	if (m & (1u << SK_BACK_PRESSURE)) dst->p_out = src->p_out;
}

/* Build the schedule from what the file said over the lab's default. */
int
sched_finish(struct scene *s, const struct sched_raw *r, char *err, size_t errlen)
{
	struct scene_stage base = s->sched.st[0];
	int n = r->n_stress >= 0 ? r->n_stress : s->sched.n;

	if (r->one_line_stage > n) {
		if (err != NULL && errlen > 0)
			snprintf(err, errlen, "%s: [stage %d]: the schedule has %d "
				 "stages (see [schedule] stress)", s->path,
				 r->one_line_stage, n);
		return FR_ERANGE;
	}
	for (int i = 0; i < n; i++) {
		struct scene_stage st = r->n_stress >= 0 ? base : s->sched.st[i];

		if (r->n_stress >= 0)
			st.stress = r->stress[i];
		copy_masked(&st, &r->all, r->all_mask & ~(1u << SK_STRESS));
		copy_masked(&st, &r->one[i], r->one_mask[i]);
		s->sched.st[i] = st;
	}
	s->sched.n = n;
	return 0;
}

/* scene_set on "schedule" (every stage; stress replaces the list) or
 * "stage N". */
int
sched_set(struct scene *s, const char *section, const char *key,
	  const char *value, char *err, size_t errlen)
{
	int n = stage_number(section), k = sched_key(key), rc;

	if (n < 0 || n > s->sched.n || k < 0) {
		snprintf(err, errlen, "[%s] %s: no such schedule key or stage",
			 section, key);
		return FR_ENOTFOUND;
	}
	if (n > 0)
		return stage_value(&s->sched.st[n - 1], k, value, err, errlen);
	if (k == SK_STRESS) {
		double v[SCENE_MAX_STAGES];
		int c = stress_list(value, v, err, errlen);

		if (c < 0)
			return c;
		for (int i = s->sched.n; i < c; i++)
			s->sched.st[i] = s->sched.st[s->sched.n - 1];
		for (int i = 0; i < c; i++)
			s->sched.st[i].stress = v[i];
		s->sched.n = c;
		return 0;
	}
	for (int i = 0; i < s->sched.n; i++)
		if ((rc = stage_value(&s->sched.st[i], k, value, err, errlen)) < 0)
			return rc;
	return 0;
}

