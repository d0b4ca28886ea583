/* report_json.c -- the JSON report: {"report_version":1, "test":{...},
 * "stages":[...], "events":[...]} (the keys: report.h; the schema:
 * schema/report.schema.json).  "index" is 0-based, as in the database, so
 * a tool can join the report to raw_samples.
 *
 * Through jansson rather than printf: string escaping (a recipe holds
 * quotes, backslashes, newlines, maybe non-ASCII), shortest-exact number
 * formatting and rejecting NaN are exactly what hand-rolled JSON gets
 * wrong.  NaN and inf (not measured, not estimable) become null.  The
 * stages are every stage of the test (one without a result has nulls). */
#include <math.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>
#include <jansson.h>
#include "report.h"
#include "report_fmt.h"
#include "reduce.h"
#include "err.h"

/* Valid UTF-8 (RFC 3629: no overlongs, surrogates or > U+10FFFF), the same
 * rule jansson applies; returns the length of the sequence at s, 0 if bad. */
static size_t
utf8_len(const unsigned char *s)
{
	unsigned char c = s[0];
	unsigned char lo = 0x80, hi = 0xbf;
	size_t n;

	if (c < 0x80)
		return 1;
	if (c >= 0xc2 && c <= 0xdf)
		n = 2;
	else if (c >= 0xe0 && c <= 0xef)
		n = 3;
	else if (c >= 0xf0 && c <= 0xf4)
		n = 4;
	else
		return 0;
	if (c == 0xe0) lo = 0xa0;
	if (c == 0xed) hi = 0x9f;
	if (c == 0xf0) lo = 0x90;
	if (c == 0xf4) hi = 0x8f;
	if (s[1] < lo || s[1] > hi)
		return 0;
	for (size_t i = 2; i < n; i++)
		if (s[i] < 0x80 || s[i] > 0xbf)
			return 0;
	return n;
}

/* A JSON string of s, or null for NULL.  Text typed on a lab PC may be
 * Latin-1 (a degree sign in a recipe comment); rather than fail the whole
 * report, each byte of an invalid sequence becomes '?'. */
static json_t *
jstr(const char *s)
{
	json_t *v;
	char *c;

	if (s == NULL)
		return json_null();
	if ((v = json_string(s)) != NULL)
		return v;
	if ((c = strdup(s)) == NULL)
		return NULL;
	for (unsigned char *p = (unsigned char *)c; *p != '\0';) {
		size_t n = utf8_len(p);
		if (n == 0)
			*p++ = '?';
		else
			p += n;
	}
	v = json_string(c);
	free(c);
	return v;
}

/* The report prints 10 significant digits (JSON_REAL_PRECISION below); a
 * number within that rounding of DBL_MAX prints as 1.797693135e308, which
 * no JSON reader can take back (it overflows a double), so such a number
 * is as unreportable as inf and becomes null too.  Found by
 * tests/fuzz/fuzz_report.c. */
#define JNUM_MAX 1.797693134e308

static json_t *
jnum(double x)
{
	return isfinite(x) && fabs(x) <= JNUM_MAX ? json_real(x) : json_null();
}

/* json_object_set_new steals v even on failure, and fails on a NULL v, so
 * one flag collects every allocation failure of a build. */
static void
put(json_t *o, const char *key, json_t *v, bool *bad)
{
	if (json_object_set_new(o, key, v) != 0)
		*bad = true;
}

static json_t *
json_test(const struct store_test *t, bool *bad)
{
	json_t *o = json_object();

	if (o == NULL) {
		*bad = true;
		return NULL;
	}
	put(o, "id", json_integer(t->id), bad);
	put(o, "uuid", jstr(t->uuid), bad);
	put(o, "name", jstr(t->name), bad);
	put(o, "status", jstr(t->status), bad);
	put(o, "operator", jstr(t->operator_name), bad);
	put(o, "sample", jstr(t->sample), bad);
	put(o, "started_at", jstr(t->started_at), bad);
	put(o, "finished_at", jstr(t->finished_at), bad);
	put(o, "backend", jstr(t->backend), bad);
	put(o, "scene", jstr(t->scene_path), bad);
	put(o, "seed", json_integer(t->seed), bad);
	put(o, "software_version", jstr(t->software_version), bad);
	put(o, "proppant", jstr(t->proppant), bad);
	put(o, "fluid", jstr(t->fluid), bad);
	put(o, "cell_length_m", jnum(t->cell_length), bad);
	put(o, "cell_width_m", jnum(t->cell_width), bad);
	put(o, "fines_mass_fraction", jnum(t->fines_fraction), bad);
	put(o, "recipe", jstr(t->recipe_text), bad);
	put(o, "recipe_path", jstr(t->recipe_path), bad);
	put(o, "method", jstr(REDUCE_METHOD), bad);
	return o;
}

static json_t *
json_stage(const struct stage_row *w, bool *bad)
{
	json_t *o = json_object(), *warn = json_array();
	bool r = w->has_result;

	if (o == NULL || warn == NULL) {
		json_decref(o);
		json_decref(warn);
		*bad = true;
		return NULL;
	}
	put(o, "index", json_integer(w->idx), bad);
	put(o, "closure_stress_MPa", jnum(w->stress_MPa), bad);
	put(o, "closure_stress_psi", jnum(w->stress_psi), bad);
	put(o, "flow_mL_min", jnum(w->flow_mLmin), bad);
	put(o, "dp_kPa", jnum(w->dp_kPa), bad);
	put(o, "dp_sd_kPa", jnum(w->dp_sd_kPa), bad);
	put(o, "viscosity_mPas", jnum(w->visc_mPas), bad);
	put(o, "viscosity_source", jstr(w->visc_source), bad);
	put(o, "temperature_C", jnum(w->temp_C), bad);
	put(o, "width_mm", jnum(w->width_mm), bad);
	put(o, "width_l_mm", jnum(w->wl_mm), bad);
	put(o, "width_r_mm", jnum(w->wr_mm), bad);
	put(o, "conductivity_um2cm", jnum(w->kw_um2cm), bad);
	put(o, "conductivity_mDft", jnum(w->kw_mDft), bad);
	put(o, "permeability_D", jnum(w->k_D), bad);
	put(o, "uncertainty_pct", jnum(w->unc_pct), bad);
	put(o, "k_uncertainty_pct", jnum(w->k_unc_pct), bad);
	put(o, "window_start_s", jnum(w->win_start_s), bad);
	put(o, "window_end_s", jnum(w->win_end_s), bad);
	put(o, "samples", r ? json_integer(w->samples) : json_null(), bad);
	put(o, "time_at_stress_h", jnum(w->tas_h), bad);
	put(o, "stable", r ? json_boolean(w->stable) : json_null(), bad);
	put(o, "status", jstr(w->status), bad);
	for (size_t i = 0; i < w->n_warn; i++)
		if (json_array_append_new(warn, json_string(w->warn[i])) != 0)
			*bad = true;
	put(o, "warnings", warn, bad);
	return o;
}

/* Every stage row, then any result whose stage row is missing (so that no
 * reduced number is ever dropped from a report). */
static json_t *
json_stages(const struct report_data *d, bool *bad)
{
	json_t *a = json_array();
	struct stage_row w;

	if (a == NULL) {
		*bad = true;
		return NULL;
	}
	for (size_t i = 0; i < d->n_stages; i++) {
		row_fill(&w, &d->stages[i], report_result_of(d, d->stages[i].idx));
		if (json_array_append_new(a, json_stage(&w, bad)) != 0)
			*bad = true;
	}
	for (size_t i = 0; i < d->n_results; i++) {
		if (report_stage_of(d, d->results[i].stage_idx) != NULL)
			continue;
		row_fill(&w, NULL, &d->results[i]);
		if (json_array_append_new(a, json_stage(&w, bad)) != 0)
			*bad = true;
	}
	return a;
}

static json_t *
json_events(const struct report_data *d, bool *bad)
{
	json_t *a = json_array();

	if (a == NULL) {
		*bad = true;
		return NULL;
	}
	for (size_t i = 0; i < d->n_events; i++) {
		const struct store_event *e = &d->events[i];
		json_t *o = json_object();

		if (o != NULL) {
			put(o, "t_s", jnum(e->t), bad);
			put(o, "level", jstr(e->level), bad);
			put(o, "kind", jstr(e->kind), bad);
			put(o, "msg", jstr(e->msg), bad);
		}
		if (json_array_append_new(a, o) != 0)
			*bad = true;
	}
	return a;
}

static int
write_json(const struct report_data *d, size_t n, FILE *out, char *err, size_t errlen)
{
	bool bad = false;
	json_t *root = json_object();
	int rc = 0;

	(void)n;
	if (root == NULL) {
		rc = FR_ENOMEM;
		goto out;
	}
	put(root, "report_version", json_integer(REPORT_VERSION), &bad);
	put(root, "test", json_test(&d->test, &bad), &bad);
	put(root, "stages", json_stages(d, &bad), &bad);
	put(root, "events", json_events(d, &bad), &bad);
	if (bad) {
		rc = FR_ENOMEM;
		goto out;
	}
	if (json_dumpf(root, out, JSON_INDENT(2) | JSON_PRESERVE_ORDER |
		       JSON_REAL_PRECISION(10)) != 0 || fputc('\n', out) == EOF) {
		snprintf(err, errlen, "report: test %lld: writing the JSON report failed",
			 (long long)d->test.id);
		rc = FR_EIO;
		goto out;
	}
out:
	if (rc == FR_ENOMEM)
		snprintf(err, errlen, "report: test %lld: out of memory building the "
			 "JSON report", (long long)d->test.id);
	json_decref(root);
	return rc;
}

const struct report_fmt report_fmt_json = {
	.version = 1,
	.name = "json",
	.extension = "json",
	.content_type = "application/json",
	.write = write_json,
};
