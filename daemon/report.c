/* report.c -- CSV and JSON conductivity reports of a stored test.
 *
 * Both formats are built from one per-stage row of converted numbers
 * (stage_row), so the two can never disagree about a unit.  Conversions go
 * through units_to: the report is an edge, the only place SI leaves.
 *
 * Numbering: JSON "index" is 0-based, as in the database (stage.idx,
 * result.stage_idx), so a tool can join the report to raw_samples; the CSV
 * "stage" column is 1-based, as engineers count stages and as recipes name
 * them ([stage N]).
 *
 * JSON goes through jansson rather than printf: string escaping (a recipe
 * holds quotes, backslashes, newlines, maybe non-ASCII), shortest-exact
 * number formatting and rejecting NaN are exactly what hand-rolled JSON gets
 * wrong.  NaN and inf (not measured, not estimable) become null.  JSON stages
 * are every stage of the test (one without a result has nulls), CSV rows
 * only the stages with a result: a CSV row with empty numbers is noise in a
 * spreadsheet.  In CSV a missing number is an empty field.
 *
 * CSV follows RFC 4180 quoting; rows end in LF (every CSV reader accepts it
 * and line-oriented Unix tools prefer it to CRLF). */
#include <errno.h>
#include <math.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <jansson.h>
#include "report.h"
#include "report_int.h"
#include "reduce.h"
#include "units.h"
#include "err.h"

#define MAX_WARN REPORT_MAX_WARN

static const struct {
	unsigned flag;
	const char *text;
} warning_text[MAX_WARN] = {
	{ RESULT_LOW_DP,    "dp below 0.01 kPa (ISO 13503-5 minimum)" },
	{ RESULT_UNSTABLE,  "measured after stability timeout (unstable)" },
	{ RESULT_BAD_DATA,  "window contained flagged samples (excluded)" },
	{ RESULT_OVERRANGE, "transducer over range" },
	{ RESULT_NONDARCY,  "non-Darcy flow" },
};

/* The unit names are fixed strings of this file, so a failure is a bug in
 * it; NaN makes such a bug visible as a null rather than a wrong number. */
static double
conv(double si, enum units_dim dim, const char *unit)
{
	double v;

	if (!isfinite(si) || units_to(si, dim, unit, &v) != 0)
		return NAN;
	return v;
}

void
row_fill(struct stage_row *w, const struct store_stage *s, const struct store_result *r)
{
	memset(w, 0, sizeof *w);
	w->idx = s != NULL ? s->idx : r->stage_idx;
	w->status = s != NULL ? s->status : NULL;
	w->has_result = r != NULL;
	if (r == NULL) {
		/* Not measured: every number is null, not a plausible 0. */
		double *x[] = { &w->stress_MPa, &w->stress_psi, &w->temp_C,
		    &w->flow_mLmin, &w->dp_kPa, &w->dp_sd_kPa, &w->visc_mPas,
		    &w->width_mm, &w->wl_mm, &w->wr_mm, &w->kw_um2cm, &w->kw_mDft,
		    &w->k_D, &w->unc_pct, &w->k_unc_pct, &w->win_start_s,
		    &w->win_end_s, &w->tas_h };
		for (size_t i = 0; i < sizeof x / sizeof x[0]; i++)
			*x[i] = NAN;
		return;
	}
	w->stress_MPa = conv(r->stress, UNITS_PRESSURE, "MPa");
	w->stress_psi = conv(r->stress, UNITS_PRESSURE, "psi");
	w->temp_C = conv(r->temp, UNITS_TEMPERATURE, "C");
	w->flow_mLmin = conv(r->flow, UNITS_FLOW, "mL/min");
	w->dp_kPa = conv(r->dp, UNITS_PRESSURE, "kPa");
	w->dp_sd_kPa = conv(r->dp_sd, UNITS_PRESSURE, "kPa");
	w->visc_mPas = conv(r->viscosity, UNITS_VISCOSITY, "mPa.s");
	w->visc_source = r->visc_source;
	w->width_mm = conv(r->width, UNITS_LENGTH, "mm");
	w->wl_mm = conv(r->width_l, UNITS_LENGTH, "mm");
	w->wr_mm = conv(r->width_r, UNITS_LENGTH, "mm");
	w->kw_um2cm = conv(r->conductivity, UNITS_CONDUCTIVITY, "um2.cm");
	w->kw_mDft = conv(r->conductivity, UNITS_CONDUCTIVITY, "mD.ft");
	w->k_D = conv(r->permeability, UNITS_PERMEABILITY, "D");
	w->unc_pct = isfinite(r->uncertainty_pct) ? r->uncertainty_pct : NAN;
	w->k_unc_pct = isfinite(r->k_uncertainty_pct) ? r->k_uncertainty_pct : NAN;
	w->win_start_s = r->window_start;
	w->win_end_s = r->window_end;
	w->samples = r->n;
	w->tas_h = conv(r->time_at_stress, UNITS_TIME, "h");
	w->flags = r->flags;
	w->stable = !(r->flags & RESULT_UNSTABLE) &&
	    !(s != NULL && strcmp(s->status, "unstable") == 0);
	for (size_t i = 0; i < MAX_WARN; i++)
		if (r->flags & warning_text[i].flag)
			w->warn[w->n_warn++] = warning_text[i].text;
	if (!w->stable && !(r->flags & RESULT_UNSTABLE))
		w->warn[w->n_warn++] = warning_text[1].text;
}

const struct store_result *
report_result_of(const struct report_data *d, int idx)
{
	for (size_t i = 0; i < d->n_results; i++)
		if (d->results[i].stage_idx == idx)
			return &d->results[i];
	return NULL;
}

const struct store_stage *
report_stage_of(const struct report_data *d, int idx)
{
	for (size_t i = 0; i < d->n_stages; i++)
		if (d->stages[i].idx == idx)
			return &d->stages[i];
	return NULL;
}

/* ---- JSON ---- */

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
write_json(const struct report_data *d, FILE *out, char *err, size_t errlen)
{
	bool bad = false;
	json_t *root = json_object();
	int rc = 0;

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

/* ---- CSV ---- */

static const char csv_header[] =
	"stage,closure_stress_MPa,closure_stress_psi,temperature_C,flow_mL_min,"
	"dp_kPa,dp_sd_kPa,viscosity_mPas,viscosity_source,width_mm,"
	"conductivity_um2cm,conductivity_mDft,permeability_D,uncertainty_pct,"
	"window_start_s,window_end_s,samples,time_at_stress_h,stable,warnings";

/* RFC 4180: a field with a comma, quote or line break is quoted, and its
 * quotes doubled. */
static void
csv_text(FILE *out, const char *s)
{
	fputc(',', out);
	if (s == NULL)
		return;
	if (strpbrk(s, ",\"\r\n") == NULL) {
		fputs(s, out);
		return;
	}
	fputc('"', out);
	for (; *s != '\0'; s++) {
		if (*s == '"')
			fputc('"', out);
		fputc(*s, out);
	}
	fputc('"', out);
}

/* %.6g: six significant digits, more than any transducer resolves; times
 * take %.10g so a window edge five hours in keeps its tenths of a second. */
static void
csv_num(FILE *out, double x, int sig)
{
	fputc(',', out);
	if (isfinite(x))
		fprintf(out, "%.*g", sig, x);
}

static void
csv_row(FILE *out, const struct stage_row *w)
{
	char warn[256] = "";
	size_t len = 0;

	fprintf(out, "%d", w->idx + 1);
	csv_num(out, w->stress_MPa, 6);
	csv_num(out, w->stress_psi, 6);
	csv_num(out, w->temp_C, 6);
	csv_num(out, w->flow_mLmin, 6);
	csv_num(out, w->dp_kPa, 6);
	csv_num(out, w->dp_sd_kPa, 6);
	csv_num(out, w->visc_mPas, 6);
	csv_text(out, w->visc_source);
	csv_num(out, w->width_mm, 6);
	csv_num(out, w->kw_um2cm, 6);
	csv_num(out, w->kw_mDft, 6);
	csv_num(out, w->k_D, 6);
	csv_num(out, w->unc_pct, 6);
	csv_num(out, w->win_start_s, 10);
	csv_num(out, w->win_end_s, 10);
	fprintf(out, ",%lld", (long long)w->samples);
	csv_num(out, w->tas_h, 6);
	csv_text(out, w->stable ? "yes" : "no");
	for (size_t i = 0; i < w->n_warn && len < sizeof warn; i++) {
		int k = snprintf(warn + len, sizeof warn - len, "%s%s",
				 i > 0 ? "; " : "", w->warn[i]);
		if (k > 0)
			len += (size_t)k;
	}
	csv_text(out, warn);
	fputc('\n', out);
}

static int
write_csv(const struct report_data *d, FILE *out, char *err, size_t errlen)
{
	struct stage_row w;

	fprintf(out, "%s\n", csv_header);
	for (size_t i = 0; i < d->n_results; i++) {
		row_fill(&w, report_stage_of(d, d->results[i].stage_idx), &d->results[i]);
		csv_row(out, &w);
	}
	if (ferror(out) || fflush(out) != 0) {
		snprintf(err, errlen, "report: test %lld: writing the CSV report failed",
			 (long long)d->test.id);
		return FR_EIO;
	}
	return 0;
}

/* ---- raw samples ---- */

/* "m3/s" -> "m3_per_s", "0/1" -> "0_1": a header cell without '/', which
 * some spreadsheet imports read as a date or a division. */
static void
csv_unit(FILE *out, const char *u)
{
	for (size_t i = 0; u[i] != '\0'; i++) {
		if (u[i] == '/')
			fputs(i > 0 && u[i - 1] >= '0' && u[i - 1] <= '9' &&
			      u[i + 1] >= '0' && u[i + 1] <= '9' ? "_" : "_per_", out);
		else
			fputc(u[i], out);
	}
}

/* The stage whose [t_start, t_end) holds t, 0-based, or -1. */
static int
stage_at(const struct report_data *d, double t)
{
	for (size_t i = 0; i < d->n_stages; i++) {
		const struct store_stage *g = &d->stages[i];
		if (t >= g->t_start && (!isfinite(g->t_end) || t < g->t_end))
			return g->idx;
	}
	return -1;
}

/* Row by row from a cursor: a test of any length in constant memory. */
static int
write_samples(struct store *st, const struct report_data *d, FILE *out,
	      char *err, size_t errlen)
{
	struct store_cursor *cur = NULL;
	struct frame f;
	int rc;

	if ((rc = store_frames_open(st, d->test.id, -INFINITY, INFINITY,
				    STORE_ALL_CHANS, &cur)) != 0) {
		snprintf(err, errlen, "%s", store_errmsg(st));
		return rc;
	}
	fputs("t_s,stage", out);
	for (int c = 0; c < CH_COUNT; c++) {
		const struct chan_info *ci = chan_info((enum chan)c);
		fprintf(out, ",%s_", ci->name);
		csv_unit(out, ci->unit);
	}
	fputc('\n', out);
	while ((rc = store_frames_next(cur, &f, NULL)) == 1) {
		int g = stage_at(d, f.t);

		fprintf(out, "%.10g,", f.t);
		if (g >= 0)
			fprintf(out, "%d", g + 1);
		for (int c = 0; c < CH_COUNT; c++)
			csv_num(out, f.v[c], c == CH_STATUS ? 10 : 8);
		fputc('\n', out);
	}
	store_frames_close(cur);
	if (rc < 0) {
		snprintf(err, errlen, "%s", store_errmsg(st));
		return rc;
	}
	if (ferror(out) || fflush(out) != 0) {
		snprintf(err, errlen, "report: test %lld: writing the samples CSV failed",
			 (long long)d->test.id);
		return FR_EIO;
	}
	return 0;
}

/* ---- entry ---- */

static int
fmt_csv(struct store *st, const struct report_data *d, size_t n, FILE *out,
	char *err, size_t errlen)
{
	(void)st;
	(void)n;
	return write_csv(d, out, err, errlen);
}

static int
fmt_json(struct store *st, const struct report_data *d, size_t n, FILE *out,
	 char *err, size_t errlen)
{
	(void)st;
	(void)n;
	return write_json(d, out, err, errlen);
}

static int
fmt_samples(struct store *st, const struct report_data *d, size_t n, FILE *out,
	    char *err, size_t errlen)
{
	(void)n;
	return write_samples(st, d, out, err, errlen);
}

/* The formats, by enum report_format. */
static const struct report_fmt {
	const char *name;
	int many;                 /* takes several tests */
	int (*write)(struct store *st, const struct report_data *d, size_t n,
		     FILE *out, char *err, size_t errlen);
} formats[] = {
	[REPORT_CSV]         = { "csv",         0, fmt_csv },
	[REPORT_JSON]        = { "json",        0, fmt_json },
	[REPORT_HTML]        = { "html",        1, report_html },
	[REPORT_SAMPLES_CSV] = { "samples-csv", 0, fmt_samples },
};
#define N_FORMATS (sizeof formats / sizeof formats[0])

int
report_format_parse(const char *s, enum report_format *out)
{
	if (s == NULL || out == NULL)
		return FR_EINVAL;
	for (size_t i = 0; i < N_FORMATS; i++)
		if (strcmp(s, formats[i].name) == 0) {
			*out = (enum report_format)i;
			return 0;
		}
	return FR_EINVAL;
}

const char *
report_format_name(enum report_format fmt)
{
	return (unsigned)fmt < N_FORMATS ? formats[fmt].name : NULL;
}

static int
load(struct store *st, int64_t test_id, struct report_data *d, char *err, size_t errlen)
{
	int rc = store_test_get(st, test_id, &d->test);

	if (rc == FR_ENOTFOUND) {
		snprintf(err, errlen, "no test %lld in database '%s'",
			 (long long)test_id, store_path(st));
		return rc;
	}
	if (rc == 0)
		rc = store_stages_get(st, test_id, &d->stages, &d->n_stages);
	if (rc == 0)
		rc = store_results_get(st, test_id, &d->results, &d->n_results);
	if (rc == 0)
		rc = store_events_get(st, test_id, &d->events, &d->n_events);
	if (rc != 0)
		snprintf(err, errlen, "%s", store_errmsg(st));
	return rc;
}

int
report_write_many(struct store *st, const int64_t *ids, size_t n,
		  enum report_format fmt, FILE *out, char *err, size_t errlen)
{
	struct report_data d[REPORT_MAX_TESTS];
	size_t loaded = 0;
	int rc = 0;

	memset(d, 0, sizeof d);
	if (st == NULL || out == NULL || ids == NULL) {
		snprintf(err, errlen, "report: NULL store, ids or output");
		return FR_EINVAL;
	}
	if ((unsigned)fmt >= N_FORMATS) {
		snprintf(err, errlen, "report: format %d: expected csv, json, html or "
			 "samples-csv", (int)fmt);
		return FR_EINVAL;
	}
	if (n < 1 || n > REPORT_MAX_TESTS || (n > 1 && !formats[fmt].many)) {
		snprintf(err, errlen, "report: %zu tests for --format %s: expected %s", n,
			 formats[fmt].name, formats[fmt].many ? "1 to 8 tests" :
			 "one test (only html overlays several)");
		return FR_EINVAL;
	}
	for (; loaded < n; loaded++)
		if ((rc = load(st, ids[loaded], &d[loaded], err, errlen)) != 0) {
			loaded++;
			goto out;
		}
	rc = formats[fmt].write(st, d, n, out, err, errlen);
out:
	for (size_t i = 0; i < loaded; i++) {
		store_test_clear(&d[i].test);
		free(d[i].stages);
		free(d[i].results);
		free(d[i].events);
	}
	return rc;
}

int
report_write(struct store *st, int64_t test_id, enum report_format fmt,
	     FILE *out, char *err, size_t errlen)
{
	return report_write_many(st, &test_id, 1, fmt, out, err, errlen);
}

int
report_write_file(struct store *st, const int64_t *ids, size_t n,
		  enum report_format fmt, const char *path, char *err, size_t errlen)
{
	char tmp[1100];
	FILE *fp = NULL;
	int fd, rc;

	/* A unique temporary beside the target, fsync'd, then renamed: a
	 * reader sees the old report or the whole new one, never a part. */
	if (path == NULL || snprintf(tmp, sizeof tmp, "%s.tmpXXXXXX", path) >= (int)sizeof tmp) {
		snprintf(err, errlen, "report: output path too long or NULL");
		return FR_EINVAL;
	}
	if ((fd = mkstemp(tmp)) < 0) {
		snprintf(err, errlen, "cannot write report '%s': %s", path, strerror(errno));
		return FR_EIO;
	}
	if ((fp = fdopen(fd, "w")) == NULL) {
		close(fd);
		rc = FR_EIO;
		snprintf(err, errlen, "cannot write report '%s': %s", path, strerror(errno));
		goto fail;
	}
	if ((rc = report_write_many(st, ids, n, fmt, fp, err, errlen)) != 0)
		goto fail;
	if (fflush(fp) != 0 || fsync(fileno(fp)) != 0 || fchmod(fileno(fp), 0644) != 0) {
		snprintf(err, errlen, "cannot write report '%s': %s", path, strerror(errno));
		rc = FR_EIO;
		goto fail;
	}
	if (fclose(fp) != 0 || (fp = NULL, rename(tmp, path) != 0)) {
		fp = NULL;
		snprintf(err, errlen, "cannot write report '%s': %s", path, strerror(errno));
		rc = FR_EIO;
		goto fail;
	}
	return 0;
fail:
	if (fp != NULL)
		fclose(fp);
	unlink(tmp);
	return rc;
}

int
report_json_string(struct store *st, int64_t id, char **out, char *err, size_t errlen)
{
	size_t len = 0;
	FILE *fp;
	int rc;

	if (out == NULL)
		return FR_EINVAL;
	*out = NULL;
	if ((fp = open_memstream(out, &len)) == NULL) {
		snprintf(err, errlen, "report: test %lld: out of memory", (long long)id);
		return FR_ENOMEM;
	}
	rc = report_write(st, id, REPORT_JSON, fp, err, errlen);
	if (fclose(fp) != 0 && rc == 0) {
		snprintf(err, errlen, "report: test %lld: out of memory", (long long)id);
		rc = FR_ENOMEM;
	}
	if (rc != 0) {
		free(*out);
		*out = NULL;
	}
	return rc;
}

int
report_payload(void *ctx, struct store *st, int64_t id, char **payload)
{
	char err[FR_ERRLEN];

	(void)ctx;
	return report_json_string(st, id, payload, err, sizeof err);
}
