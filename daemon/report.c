/* report.c -- what every report format shares: the registry of formats
 * (report_fmt.h), loading a test's report data from the store, the
 * per-stage numbers in report units, and the atomic file write.  The
 * formats are one file each: report_csv.c, report_json.c, report_html.c,
 * report_samples.c.
 *
 * Every format is built from one per-stage row of converted numbers
 * (stage_row), so no two formats can disagree about a unit.  Conversions go
 * through units_to: the report is an edge, the only place SI leaves.
 *
 * Numbering: JSON "index" is 0-based, as in the database (stage.idx,
 * result.stage_idx), so a tool can join the report to raw_samples; the CSV
 * "stage" column is 1-based, as engineers count stages and as recipes name
 * them ([stage N]).
 *
 * What a format asks for (its `needs`) is parsed here, once per test, from
 * the texts stored with the test: a format never reads a file or parses
 * text itself, and the stored copies, not the files as they read now, are
 * what a report of an old test shows. */
#include <errno.h>
#include <math.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "report.h"
#include "report_fmt.h"
#include "recipe.h"
#include "rigconf.h"
#include "run.h"
#include "conf.h"
#include "fileio.h"
#include "units.h"
#include "err.h"

/* ---- the registry ---- */

#define REPORT_FMT_ENTRY(name) &report_fmt_##name,
static const struct report_fmt *const formats[] = {
	REPORT_FORMATS(REPORT_FMT_ENTRY)
};
#undef REPORT_FMT_ENTRY
#define N_FORMATS (sizeof formats / sizeof formats[0])

_Static_assert(REPORT_SAMPLES_CSV < N_FORMATS, "report.h names more formats than are registered");

const struct report_fmt *
report_fmt_at(size_t i)
{
	return i < N_FORMATS ? formats[i] : NULL;
}

int
report_format_parse(const char *s, enum report_format *out)
{
	if (s == NULL || out == NULL)
		return FR_EINVAL;
	for (size_t i = 0; i < N_FORMATS; i++)
		if (strcmp(s, formats[i]->name) == 0) {
			*out = (enum report_format)i;
			return 0;
		}
	return FR_EINVAL;
}

const char *
report_format_name(enum report_format fmt)
{
	return (size_t)fmt < N_FORMATS ? formats[fmt]->name : NULL;
}

const char *
report_format_extension(enum report_format fmt)
{
	return (size_t)fmt < N_FORMATS ? formats[fmt]->extension : NULL;
}

const char *
report_format_content_type(enum report_format fmt)
{
	return (size_t)fmt < N_FORMATS ? formats[fmt]->content_type : NULL;
}

/* "csv, json, html or samples-csv": the registered names (only those that
 * overlay several tests, with many_only), for messages. */
static void
format_list(char *buf, size_t len, bool many_only, size_t *count)
{
	size_t n = 0, k = 0, at = 0;

	for (size_t i = 0; i < N_FORMATS; i++)
		n += !many_only || formats[i]->many;
	buf[0] = '\0';
	for (size_t i = 0; i < N_FORMATS && at < len; i++) {
		int w;

		if (many_only && !formats[i]->many)
			continue;
		w = snprintf(buf + at, len - at, "%s%s", k == 0 ? "" : k + 1 == n ?
			     (many_only ? " and " : " or ") : ", ", formats[i]->name);
		k++;
		if (w > 0)
			at += (size_t)w;
	}
	*count = n;
}

const char *
report_format_list(char *buf, size_t len)
{
	size_t count;

	if (buf != NULL && len > 0)
		format_list(buf, len, false, &count);
	return buf;
}

/* ---- per-stage rows ---- */

static const struct {
	unsigned flag;
	const char *text;
} warning_text[REPORT_MAX_WARN] = {
	{ RESULT_LOW_DP,    "dp below 0.01 kPa (ISO 13503-5 minimum)" },
	{ RESULT_UNSTABLE,  "measured after stability timeout (unstable)" },
	{ RESULT_BAD_DATA,  "window contained flagged samples (excluded)" },
	{ RESULT_OVERRANGE, "transducer over range" },
	{ RESULT_NONDARCY,  "non-Darcy flow" },
};

/* The unit names are fixed strings of the formats, so a failure is a bug
 * in one; NaN makes such a bug visible as a null rather than a wrong
 * number. */
double
report_conv(double si, enum units_dim dim, const char *unit)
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
	w->stress_MPa = report_conv(r->stress, UNITS_PRESSURE, "MPa");
	w->stress_psi = report_conv(r->stress, UNITS_PRESSURE, "psi");
	w->temp_C = report_conv(r->temp, UNITS_TEMPERATURE, "C");
	w->flow_mLmin = report_conv(r->flow, UNITS_FLOW, "mL/min");
	w->dp_kPa = report_conv(r->dp, UNITS_PRESSURE, "kPa");
	w->dp_sd_kPa = report_conv(r->dp_sd, UNITS_PRESSURE, "kPa");
	w->visc_mPas = report_conv(r->viscosity, UNITS_VISCOSITY, "mPa.s");
	w->visc_source = r->visc_source;
	w->width_mm = report_conv(r->width, UNITS_LENGTH, "mm");
	w->wl_mm = report_conv(r->width_l, UNITS_LENGTH, "mm");
	w->wr_mm = report_conv(r->width_r, UNITS_LENGTH, "mm");
	w->kw_um2cm = report_conv(r->conductivity, UNITS_CONDUCTIVITY, "um2.cm");
	w->kw_mDft = report_conv(r->conductivity, UNITS_CONDUCTIVITY, "mD.ft");
	w->k_D = report_conv(r->permeability, UNITS_PERMEABILITY, "D");
	w->unc_pct = isfinite(r->uncertainty_pct) ? r->uncertainty_pct : NAN;
	w->k_unc_pct = isfinite(r->k_uncertainty_pct) ? r->k_uncertainty_pct : NAN;
	w->win_start_s = r->window_start;
	w->win_end_s = r->window_end;
	w->samples = r->n;
	w->tas_h = report_conv(r->time_at_stress, UNITS_TIME, "h");
	w->flags = r->flags;
	w->stable = !(r->flags & RESULT_UNSTABLE) &&
	    !(s != NULL && strcmp(s->status, "unstable") == 0);
	for (size_t i = 0; i < REPORT_MAX_WARN; i++)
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

/* ---- CSV fields (csv and samples-csv) ---- */

/* RFC 4180: a field with a comma, quote or line break is quoted, and its
 * quotes doubled. */
void
report_csv_text(FILE *out, const char *s)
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

void
report_csv_num(FILE *out, double x, int sig)
{
	fputc(',', out);
	if (isfinite(x))
		fprintf(out, "%.*g", sig, x);
}

/* ---- values as written ---- */

static int
asis_put(struct report_asis *a, const char *section, const char *key, const char *value)
{
	size_t ls = strlen(section) + 1, lk = strlen(key) + 1, lv = strlen(value) + 1;
	size_t need = a->len + ls + lk + lv;

	if (need > a->cap) {
		size_t cap = a->cap > 0 ? a->cap : 256;
		char *p;

		while (cap < need)
			cap *= 2;
		if ((p = realloc(a->pool, cap)) == NULL)
			return FR_ENOMEM;
		a->pool = p;
		a->cap = cap;
	}
	memcpy(a->pool + a->len, section, ls);
	memcpy(a->pool + a->len + ls, key, lk);
	memcpy(a->pool + a->len + ls + lk, value, lv);
	a->len = need;
	a->n++;
	return 0;
}

static int
asis_take(void *user, int line, const char *section, const char *key,
	  const char *value, char *err, size_t errlen)
{
	(void)line;
	if (asis_put(user, section, key, value) < 0) {
		snprintf(err, errlen, "out of memory");
		return FR_ENOMEM;
	}
	return 0;
}

/* text[0..len) read into a.  A text that does not read leaves what was
 * read before the bad line (it was read by the parsers when the test ran,
 * so this is a database edited by hand); only running out of memory is an
 * error. */
static int
asis_read(struct report_asis *a, const char *name, const char *text, size_t len,
	  char *err, size_t errlen)
{
	char why[FR_ERRLEN];
	int rc;

	if (text == NULL)
		return 0;
	/* The texts are short (a recipe is ~2 kB): one block nearly always. */
	if (a->pool == NULL && (a->pool = malloc(a->cap = 2 * len + 256)) == NULL) {
		a->cap = 0;
		snprintf(err, errlen, "out of memory");
		return FR_ENOMEM;
	}
	rc = conf_scan_text(name, text, len, asis_take, a, why, sizeof why);
	if (rc != FR_ENOMEM)
		return 0;
	snprintf(err, errlen, "%s", why);
	return rc;
}

static void
asis_clear(struct report_asis *a)
{
	free(a->pool);
	memset(a, 0, sizeof *a);
}

const char *
report_asis(const struct report_asis *a, const char *section, const char *key)
{
	const char *p = a->pool, *end = a->pool + a->len;

	while (p != NULL && p < end) {
		const char *k = p + strlen(p) + 1, *v = k + strlen(k) + 1;

		if (strcmp(p, section) == 0 && strcmp(k, key) == 0)
			return v;
		p = v + strlen(v) + 1;
	}
	return "";
}

/* ---- loading ---- */

/* Big enough for "scene file <path> does not load (<err>)" whole. */
#define WHY_LEN (FR_ERRLEN + 640)

/* What REPORT_NEEDS_SETUP parses, in one block (report_data.parsed). */
struct parsed {
	struct recipe recipe;
	struct rigconf config;
	struct scene scene;
	char recipe_why[WHY_LEN], config_why[WHY_LEN], scene_why[WHY_LEN];
};

static int
load_scene(struct report_data *d, struct parsed *p, char *err, size_t errlen)
{
	const struct store_test *t = &d->test;
	char e[FR_ERRLEN] = "", *text = NULL;
	const char *own;
	size_t n = 0;
	int rc = 0;

	d->scene_from_disk = t->scene_text == NULL;
	/* The scene's own text, as written: the stored copy, or the file. */
	if (t->scene_text != NULL) {
		if (scene_bundle_own(t->scene_text, &own, &n) == 0)
			rc = asis_read(&d->scene_asis, t->scene_path != NULL ? t->scene_path :
				       "(stored scene)", own, n, err, errlen);
	} else if (t->scene_path != NULL) {
		rc = fio_read_text(t->scene_path, "a scene file", (size_t)1 << 20, &text, &n,
				   e, sizeof e);
		if (rc == 0)
			rc = asis_read(&d->scene_asis, t->scene_path, text, n, err, errlen);
		else if (rc != FR_ENOMEM)
			rc = 0;         /* not readable: not recorded, and the report says so */
		else
			snprintf(err, errlen, "%s", e);
		free(text);
	}
	if (rc < 0)
		return rc;

	/* The scene parsed, for the model's re-computation (report_sim.c). */
	if (t->backend == NULL || strcmp(t->backend, "sim") != 0 ||
	    t->scene_path == NULL || t->scene_path[0] == '\0') {
		snprintf(p->scene_why, sizeof p->scene_why,
			 "not a simulated test with a scene file");
		return 0;
	}
	if (t->scene_text != NULL)
		rc = scene_load_text(&p->scene, t->scene_path, t->scene_text, e, sizeof e);
	else
		rc = scene_load(&p->scene, t->scene_path, e, sizeof e);
	if (rc == FR_ENOMEM) {
		snprintf(err, errlen, "%s", e);
		return rc;
	}
	if (rc < 0)
		snprintf(p->scene_why, sizeof p->scene_why, rc == FR_EIO ?
			 "scene file %s not readable (%s)" : "scene file %s does not load (%s)",
			 t->scene_path, e);
	else
		d->scene = &p->scene;
	return 0;
}

/* The recipe, rig config and scene of d->test, parsed and as written. */
static int
load_setup(struct report_data *d, char *err, size_t errlen)
{
	const struct store_test *t = &d->test;
	struct parsed *p = calloc(1, sizeof *p);
	char e[FR_ERRLEN] = "";
	int rc;

	if (p == NULL) {
		snprintf(err, errlen, "out of memory");
		return FR_ENOMEM;
	}
	d->parsed = p;
	d->recipe_why = p->recipe_why;
	d->config_why = p->config_why;
	d->scene_why = p->scene_why;

	rc = run_recipe_from_text(&p->recipe, t->recipe_text != NULL ? t->recipe_text : "",
				  t->recipe_path, e, sizeof e);
	if (rc == FR_ENOMEM)
		goto nomem;
	if (rc < 0)
		snprintf(p->recipe_why, sizeof p->recipe_why,
			 "the stored recipe does not load (%s)", e);
	else
		d->recipe = &p->recipe;

	rc = run_rigconf_from_text(&p->config, t->config_text != NULL ? t->config_text : "",
				   t->config_path, e, sizeof e);
	if (rc == FR_ENOMEM)
		goto nomem;
	if (rc < 0)
		snprintf(p->config_why, sizeof p->config_why,
			 "the stored rig config does not load (%s)", e);
	else
		d->config = &p->config;

	if (t->recipe_text != NULL &&
	    (rc = asis_read(&d->recipe_asis, t->recipe_path != NULL ? t->recipe_path :
			    "(stored recipe)", t->recipe_text, strlen(t->recipe_text),
			    err, errlen)) < 0)
		return rc;
	if (t->config_text != NULL &&
	    (rc = asis_read(&d->config_asis, t->config_path != NULL ? t->config_path :
			    "(stored config)", t->config_text, strlen(t->config_text),
			    err, errlen)) < 0)
		return rc;
	return load_scene(d, p, err, errlen);
nomem:
	snprintf(err, errlen, "%s", e[0] != '\0' ? e : "out of memory");
	return FR_ENOMEM;
}

void
report_data_clear(struct report_data *d)
{
	struct parsed *p;

	if (d == NULL)
		return;
	/* Both clears accept a struct that failed to load (calloc'd). */
	if ((p = d->parsed) != NULL) {
		recipe_clear(&p->recipe);
		rigconf_clear(&p->config);
		free(p);
	}
	store_test_clear(&d->test);
	free(d->stages);
	free(d->results);
	free(d->events);
	asis_clear(&d->recipe_asis);
	asis_clear(&d->config_asis);
	asis_clear(&d->scene_asis);
	memset(d, 0, sizeof *d);
}

int
report_data_load(struct store *st, int64_t id, unsigned needs, struct report_data *d,
		 char *err, size_t errlen)
{
	int rc;

	memset(d, 0, sizeof *d);
	d->st = st;
	rc = store_test_get(st, id, &d->test);
	if (rc == FR_ENOTFOUND) {
		snprintf(err, errlen, "no test %lld in database '%s'",
			 (long long)id, store_path(st));
		return rc;
	}
	if (rc == 0)
		rc = store_stages_get(st, id, &d->stages, &d->n_stages);
	if (rc == 0)
		rc = store_results_get(st, id, &d->results, &d->n_results);
	if (rc == 0)
		rc = store_events_get(st, id, &d->events, &d->n_events);
	if (rc != 0)
		snprintf(err, errlen, "%s", store_errmsg(st));
	else if (needs & REPORT_NEEDS_SETUP)
		rc = load_setup(d, err, errlen);
	if (rc == FR_ENOMEM) {
		char why[FR_ERRLEN];

		snprintf(why, sizeof why, "%s", err);
		snprintf(err, errlen, "report: test %lld: %s", (long long)id, why);
	}
	if (rc != 0)
		report_data_clear(d);
	return rc;
}

/* ---- writing ---- */

int
report_write_many(struct store *st, const int64_t *ids, size_t n,
		  enum report_format fmt, FILE *out, char *err, size_t errlen)
{
	struct report_data d[REPORT_MAX_TESTS];
	const struct report_fmt *f;
	char names[256];
	size_t loaded = 0, count;
	int rc = 0;

	memset(d, 0, sizeof d);
	if (st == NULL || out == NULL || ids == NULL) {
		snprintf(err, errlen, "report: NULL store, ids or output");
		return FR_EINVAL;
	}
	if ((f = report_fmt_at((size_t)fmt)) == NULL) {
		format_list(names, sizeof names, false, &count);
		snprintf(err, errlen, "report: format %d: expected %s", (int)fmt, names);
		return FR_EINVAL;
	}
	if (n < 1 || n > REPORT_MAX_TESTS || (n > 1 && !f->many)) {
		format_list(names, sizeof names, true, &count);
		if (f->many)
			snprintf(err, errlen, "report: %zu tests for --format %s: expected "
				 "1 to %d tests", n, f->name, REPORT_MAX_TESTS);
		else
			snprintf(err, errlen, "report: %zu tests for --format %s: expected "
				 "one test (only %s overlay%s several)", n, f->name, names,
				 count == 1 ? "s" : "");
		return FR_EINVAL;
	}
	for (; loaded < n; loaded++)
		if ((rc = report_data_load(st, ids[loaded], f->needs, &d[loaded],
					   err, errlen)) != 0)
			goto out;
	rc = f->write(d, n, out, err, errlen);
out:
	for (size_t i = 0; i < loaded; i++)
		report_data_clear(&d[i]);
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
