/* fuzz_report.c -- the report writers (report.c) on a database of fuzzed
 * content.  Entry point: report_write, the public call behind `fracrig
 * report` and the upload payload, on a test whose every stored string and
 * number comes from the input: names, operator, sample, recipe text and
 * path, fluid, proppant, scene, event kinds and messages, the stages' and
 * results' doubles as raw 64-bit patterns (NaN, inf, -0, subnormals,
 * 1e308), result flags, stage indexes with gaps and duplicates, results
 * without a stage, a few frames.  This exercises the writers' escaping
 * (quotes, backslashes, control bytes, invalid UTF-8) and their number
 * formatting, which is where a writer goes wrong; the store only
 * refuses what its CHECKs refuse (statuses, levels), and so does the
 * input decoder here, which keeps those to the allowed words.
 *
 * Properties (each a fuzz_fail):
 *   JSON: report_write succeeds; the output is one JSON document
 *     (duplicate keys refused) that conforms to schema/report.schema.json
 *     in structure: type, const, enum, required, additionalProperties,
 *     properties, items (bounds and patterns are the store's business:
 *     fuzzed numbers need not be physical); test.name, .operator, .recipe
 *     and every event msg are the stored text exactly when it is valid
 *     UTF-8.
 *   CSV: the header's 20 fields and, per result, one RFC 4180 record of
 *     20 fields (quotes balanced).
 *   samples-csv: one record per frame, each of 2 + CH_COUNT fields.
 * The database is fuzz_store.h's scratch file. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <jansson.h>
#include "err.h"
#include "report.h"
#include "store.h"
#include "fuzz.h"
#include "fuzz_store.h"

#define STORE_REUSE 2000

static struct store *st;
static json_t *schema;

int
LLVMFuzzerInitialize(int *argc, char ***argv)
{
	json_error_t je;

	(void)argc;
	(void)argv;
	schema = json_load_file(fuzz_src("schema/report.schema.json"), 0, &je);
	if (schema == NULL)
		fuzz_fail("schema/report.schema.json: %s", je.text);
	return 0;
}

/* ---- the schema, in structure ---- */

static const json_t *
resolve(const json_t *s)
{
	const char *ref = json_string_value(json_object_get(s, "$ref"));

	if (ref == NULL)
		return s;
	if (strncmp(ref, "#/$defs/", 8) != 0)
		fuzz_fail("schema: $ref %s not understood", ref);
	s = json_object_get(json_object_get(schema, "$defs"), ref + 8);
	if (s == NULL)
		fuzz_fail("schema: $ref %s not found", ref);
	return s;
}

static int
is_type(const json_t *v, const char *t)
{
	if (strcmp(t, "string") == 0)  return json_is_string(v);
	if (strcmp(t, "null") == 0)    return json_is_null(v);
	if (strcmp(t, "number") == 0)  return json_is_number(v);
	if (strcmp(t, "integer") == 0) return json_is_integer(v);
	if (strcmp(t, "boolean") == 0) return json_is_boolean(v);
	if (strcmp(t, "object") == 0)  return json_is_object(v);
	if (strcmp(t, "array") == 0)   return json_is_array(v);
	fuzz_fail("schema: type %s not understood", t);
}

static void
conform(const json_t *v, const json_t *s, const char *where)
{
	const json_t *t, *e, *props, *x;
	const char *key;
	size_t i;
	char sub[256];

	s = resolve(s);
	if ((t = json_object_get(s, "type")) != NULL) {
		int ok = 0;
		if (json_is_string(t))
			ok = is_type(v, json_string_value(t));
		json_array_foreach(t, i, x)
			ok |= is_type(v, json_string_value(x));
		if (!ok)
			fuzz_fail("report %s: wrong type", where);
	}
	if ((e = json_object_get(s, "const")) != NULL && !json_equal(v, e))
		fuzz_fail("report %s: not the constant", where);
	if ((e = json_object_get(s, "enum")) != NULL) {
		int ok = 0;
		json_array_foreach(e, i, x)
			ok |= json_equal(v, x);
		if (!ok)
			fuzz_fail("report %s: not one of the schema's values", where);
	}
	props = json_object_get(s, "properties");
	if (json_is_object(v)) {
		json_array_foreach(json_object_get(s, "required"), i, x)
			if (json_object_get(v, json_string_value(x)) == NULL)
				fuzz_fail("report %s: no required key %s", where, json_string_value(x));
		json_object_foreach((json_t *)v, key, x) {
			const json_t *ps = props != NULL ? json_object_get(props, key) : NULL;
			snprintf(sub, sizeof sub, "%s.%s", where, key);
			if (ps != NULL)
				conform(x, ps, sub);
			else if (json_is_false(json_object_get(s, "additionalProperties")))
				fuzz_fail("report %s: a key the schema does not allow", sub);
		}
	}
	if (json_is_array(v) && (e = json_object_get(s, "items")) != NULL)
		json_array_foreach(v, i, x) {
			snprintf(sub, sizeof sub, "%s[%zu]", where, i);
			conform(x, e, sub);
		}
}

/* The stored text comes back exactly when jansson would take it. */
static void
same_text(const json_t *v, const char *stored, const char *where)
{
	json_t *probe;

	if (stored == NULL)
		return;
	if ((probe = json_string(stored)) == NULL)
		return;         /* invalid UTF-8: the writer may replace bytes */
	json_decref(probe);
	if (!json_is_string(v) || strcmp(json_string_value(v), stored) != 0)
		fuzz_fail("report %s: the stored text does not come back", where);
}

/* ---- CSV: RFC 4180 records ---- */

/* Count the records and check each has nf fields; -1 on bad quoting. */
static long
csv_records(const char *p, size_t n, int nf)
{
	const char *end = p + n;
	long records = 0;
	int fields = 1, quoted = 0, at_start = 1;

	for (; p < end; p++) {
		char c = *p;
		if (quoted) {
			if (c == '"') {
				if (p + 1 < end && p[1] == '"')
					p++;
				else
					quoted = 0;
			}
			continue;
		}
		if (c == '"' && at_start) {
			quoted = 1;
			at_start = 0;
		} else if (c == '"') {
			return -1;      /* a quote inside an unquoted field */
		} else if (c == ',') {
			fields++;
			at_start = 1;
		} else if (c == '\n') {
			if (fields != nf)
				return -1;
			records++;
			fields = 1;
			at_start = 1;
		} else {
			at_start = 0;
		}
	}
	if (quoted || fields != 1 || !at_start)
		return -1;      /* an open quote, or no final newline */
	return records;
}

static char *
write_fmt(int64_t id, enum report_format fmt, size_t *len)
{
	char err[FR_ERRLEN] = "", *buf = NULL;
	FILE *fp = open_memstream(&buf, len);
	int rc;

	if (fp == NULL)
		fuzz_fail("open_memstream");
	rc = report_write(st, id, fmt, fp, err, sizeof err);
	fclose(fp);
	if (rc != 0)
		fuzz_fail("report_write %s: %d: %s", report_format_name(fmt), rc, err);
	return buf;
}

/* ---- the input ---- */

static const char *const test_status[] = { "running", "completed", "aborted", "failed", "interrupted" };
static const char *const stage_status[] = { "running", "measured", "unstable", "aborted" };
static const char *const levels[] = { "info", "warn", "alarm" };
#define PICK(a, in) a[fuzz_u8(in) % (sizeof a / sizeof a[0])]

static void
fill_arr(char *dst, size_t n, struct fuzz_in *in)
{
	char *s = fuzz_str(in, n - 1);

	snprintf(dst, n, "%s", s != NULL ? s : "");
	free(s);
}

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	struct fuzz_in in = { data, size };
	struct store_test t = { 0 };
	char *reason = NULL, *json = NULL, *csv = NULL;
	char *events[4] = { NULL };
	size_t len, nres = 0, nframes;
	int nev;
	json_error_t je;
	json_t *root = NULL;
	long rec;

	if (schema == NULL)
		LLVMFuzzerInitialize(NULL, NULL);
	st = fuzz_store(STORE_REUSE);
	t.name = fuzz_str(&in, 300);
	t.operator_name = fuzz_str(&in, 100);
	t.sample = fuzz_str(&in, 100);
	t.recipe_path = fuzz_str(&in, 100);
	t.recipe_text = fuzz_str(&in, 4000);
	t.config_text = fuzz_str(&in, 200);
	t.backend = fuzz_str(&in, 20);
	t.scene_path = fuzz_str(&in, 100);
	t.proppant = fuzz_str(&in, 100);
	t.fluid = fuzz_str(&in, 100);
	t.software_version = "fracrig fuzz";
	t.seed = (int64_t)fuzz_u32(&in);     /* two statements: a fixed byte order */
	t.seed = (int64_t)((uint64_t)t.seed << 32 | fuzz_u32(&in));
	t.tick_s = fuzz_double(&in);
	t.cell_length = fuzz_double(&in);
	t.cell_width = fuzz_double(&in);
	t.fines_fraction = fuzz_double(&in);
	if (t.recipe_text == NULL || t.config_text == NULL || store_test_begin(st, &t) < 0)
		goto out;       /* refused by the store: nothing to report */
	for (int k = fuzz_u8(&in) % 4; k > 0; k--) {
		struct store_stage g = { .test_id = t.id };
		g.idx = fuzz_u8(&in) % 8;
		g.stress_target = fuzz_double(&in);
		g.flow_target = fuzz_double(&in);
		g.fines_target = fuzz_double(&in);
		g.t_start = fuzz_double(&in);
		g.t_at_stress = fuzz_double(&in);
		g.t_stable = fuzz_double(&in);
		g.t_end = fuzz_double(&in);
		snprintf(g.status, sizeof g.status, "%s", PICK(stage_status, &in));
		(void)store_stage_put(st, &g);
	}
	for (int k = fuzz_u8(&in) % 4; k > 0; k--) {
		struct store_result r = { .test_id = t.id };
		double *x[] = { &r.window_start, &r.window_end, &r.stress, &r.temp, &r.flow,
		    &r.dp, &r.dp_sd, &r.viscosity, &r.width, &r.width_l, &r.width_r,
		    &r.conductivity, &r.permeability, &r.uncertainty_pct,
		    &r.k_uncertainty_pct, &r.drift, &r.time_at_stress };
		r.stage_idx = fuzz_u8(&in) % 8;
		fill_arr(r.method, sizeof r.method, &in);
		fill_arr(r.visc_source, sizeof r.visc_source, &in);
		r.n = (int64_t)fuzz_u32(&in) - 1000;
		r.flags = fuzz_u8(&in);
		for (size_t i = 0; i < sizeof x / sizeof x[0]; i++)
			*x[i] = fuzz_double(&in);
		nres += store_result_put(st, &r) == 0;
	}
	nev = fuzz_u8(&in) % 5;
	for (int k = 0; k < nev && k < 4; k++) {
		double te = fuzz_double(&in);
		const char *lv = PICK(levels, &in);
		char *kind = fuzz_str(&in, 23);
		events[k] = fuzz_str(&in, 255);
		if (store_event(st, t.id, te, lv, kind ? kind : "k", "%s",
				events[k] ? events[k] : "") < 0) {
			free(events[k]);
			events[k] = NULL;
		}
		free(kind);
	}
	nframes = fuzz_u8(&in) % 4;
	for (size_t k = 0; k < nframes; k++) {
		struct frame f;
		f.t = (double)k;
		for (int c = 0; c < CH_COUNT; c++)
			f.v[c] = fuzz_double(&in);
		if (store_frame(st, t.id, (int64_t)k, 0, 0, &f) < 0)
			nframes = k;
	}
	(void)store_flush(st);
	reason = fuzz_str(&in, 200);
	(void)store_test_finish(st, t.id, PICK(test_status, &in), reason);

	fuzz_debug("test %lld: %zu results, %d events, %zu frames", (long long)t.id, nres, nev, nframes);
	/* JSON */
	json = write_fmt(t.id, REPORT_JSON, &len);
	if ((root = json_loadb(json, len, JSON_REJECT_DUPLICATES, &je)) == NULL)
		fuzz_fail("the JSON report does not parse: line %d column %d: %s", je.line,
			  je.column, je.text);
	conform(root, schema, "$");
	{
		json_t *jt = json_object_get(root, "test"), *ev = json_object_get(root, "events");
		same_text(json_object_get(jt, "name"), t.name, "test.name");
		same_text(json_object_get(jt, "operator"), t.operator_name, "test.operator");
		same_text(json_object_get(jt, "recipe"), t.recipe_text, "test.recipe");
		for (int k = 0; k < nev && k < 4; k++) {
			json_t *e, *probe;
			size_t i;
			int found = 0;
			if (events[k] == NULL || (probe = json_string(events[k])) == NULL)
				continue;
			json_array_foreach(ev, i, e)
				found |= json_equal(json_object_get(e, "msg"), probe);
			json_decref(probe);
			if (!found)
				fuzz_fail("report events: the stored msg does not come back");
		}
	}
	/* CSV */
	csv = write_fmt(t.id, REPORT_CSV, &len);
	if ((rec = csv_records(csv, len, 20)) < 1)
		fuzz_fail("the CSV report is not 20-field RFC 4180 records:\n%.*s",
			  (int)(len > 2000 ? 2000 : len), csv);
	free(csv);
	csv = write_fmt(t.id, REPORT_SAMPLES_CSV, &len);
	if ((rec = csv_records(csv, len, 2 + CH_COUNT)) != (long)nframes + 1)
		fuzz_fail("the samples CSV has %ld records for %zu frames", rec, nframes);
	(void)nres;
out:
	json_decref(root);
	free(json);
	free(csv);
	free(reason);
	for (int k = 0; k < 4; k++)
		free(events[k]);
	free(t.name);
	free(t.operator_name);
	free(t.sample);
	free(t.recipe_path);
	free(t.recipe_text);
	free(t.config_text);
	free(t.backend);
	free(t.scene_path);
	free(t.proppant);
	free(t.fluid);
	free(t.uuid);
	return 0;
}
