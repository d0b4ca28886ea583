/* test_report.c -- reports of a real store, read back by a real parser
 * (jansson for JSON, an RFC 4180 splitter for CSV). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <jansson.h>
#include "report.h"
#include "report_int.h"
#include "plan.h"
#include "reduce.h"
#include "store.h"
#include "err.h"
#include "tc_assert.h"
#include "tc.h"

#define PSI   6894.757293168
#define MDFT  3.008142e-16
#define DARCY 9.869233e-13

static const char recipe_text[] =
	"[test]\nname = \"run A\", 1\n; a backslash \\ and a tab\t\n"
	"[fluid]\nviscosity = auto\n";

struct fixture {
	char dir[256], path[300];
	struct store *st;
	int64_t id;
	struct store_result r[2];
	char uuid[40];
};

static void
fill_result(struct store_result *r, int64_t id, int idx)
{
	memset(r, 0, sizeof *r);
	r->test_id = id;
	r->stage_idx = idx;
	snprintf(r->method, sizeof r->method, "%s", REDUCE_METHOD);
	r->window_start = 1800.25 + 3600.0 * idx;
	r->window_end = r->window_start + 600.0;
	r->n = 600;
	r->stress = 3e6 + 6e6 * idx;
	r->temp = 299.15;
	r->flow = 200e-6 / 60.0;
	r->dp = 1234.5 * (idx + 1);
	r->dp_sd = 3.25;
	r->viscosity = 0.87e-3;
	snprintf(r->visc_source, sizeof r->visc_source, "auto");
	r->width_l = 4.1e-3;
	r->width_r = 3.9e-3;
	r->width = 4.0e-3;
	r->conductivity = r->viscosity * r->flow * 0.1 / (0.05 * r->dp);
	r->permeability = r->conductivity / r->width;
	r->uncertainty_pct = 2.125;
	r->k_uncertainty_pct = 5.5;
	r->drift = 0.001;
	r->time_at_stress = 2400.0;
}

/* Three stages: measured, unstable (low dp, no scatter estimate, a visc_source
 * that needs RFC 4180 quoting), aborted without a result. */
static void
put_stages(struct fixture *fx)
{
	static const char *status[3] = { "measured", "unstable", "aborted" };
	for (int i = 0; i < 3; i++) {
		struct store_stage g = {
			.test_id = fx->id, .idx = i, .stress_target = 3e6 + 6e6 * i,
			.flow_target = 200e-6 / 60.0, .t_start = 3600.0 * i,
			.t_at_stress = 3600.0 * i + 600, .t_stable = NAN, .t_end = NAN,
		};
		snprintf(g.status, sizeof g.status, "%s", status[i]);
		assert_int_equal(store_stage_put(fx->st, &g), 0);
	}
	/* Stage 0 is reduced twice: the report must show the newer result. */
	fill_result(&fx->r[0], fx->id, 0);
	fx->r[0].dp *= 2.0;
	assert_int_equal(store_result_put(fx->st, &fx->r[0]), 0);
	fill_result(&fx->r[0], fx->id, 0);
	assert_int_equal(store_result_put(fx->st, &fx->r[0]), 0);
	fill_result(&fx->r[1], fx->id, 1);
	fx->r[1].dp = 8.0;
	fx->r[1].dp_sd = NAN;
	fx->r[1].uncertainty_pct = NAN;
	fx->r[1].flags = RESULT_LOW_DP | RESULT_UNSTABLE;
	snprintf(fx->r[1].visc_source, sizeof fx->r[1].visc_source, "a,\"b\"");
	assert_int_equal(store_result_put(fx->st, &fx->r[1]), 0);
}

static int
setup(void **state)
{
	struct fixture *fx = calloc(1, sizeof *fx);
	struct store_test t = { 0 };
	char err[FR_ERRLEN];

	assert_non_null(fx);
	assert_int_equal(tc_tmpdir(fx->dir, sizeof fx->dir, "report"), 0);
	snprintf(fx->path, sizeof fx->path, "%s/fr.db", fx->dir);
	assert_int_equal(store_open(&fx->st, fx->path, err, sizeof err), 0);

	t.name = "run \"A\", 1";
	t.operator_name = "h-reduce";
	t.sample = "slab 7";
	t.recipe_path = "etc/recipes/a.ini";
	t.recipe_text = (char *)recipe_text;
	t.config_path = "etc/fracrig.conf";
	t.config_text = "[rig]\n";
	t.backend = "sim";
	t.scene_path = "etc/scenes/paper.ini";
	t.software_version = "0.1.0";
	t.proppant = "20/40 ceramic, 5 kg/m2";
	t.fluid = "2 wt% KCl brine";
	t.seed = 42424242;
	t.tick_s = 1.0;
	t.cell_length = 0.1;
	t.cell_width = 0.05;
	t.fines_fraction = 0.04;
	assert_int_equal(store_test_begin(fx->st, &t), 0);
	fx->id = t.id;
	snprintf(fx->uuid, sizeof fx->uuid, "%s", t.uuid);
	free(t.uuid);

	put_stages(fx);
	assert_int_equal(store_event(fx->st, fx->id, 0.0, "info", "state", "started"), 0);
	assert_int_equal(store_event(fx->st, fx->id, 7300.5, "alarm", "safety",
				     "dp %s", "\"high\""), 0);
	assert_int_equal(store_test_finish(fx->st, fx->id, "completed", NULL), 0);
	*state = fx;
	return 0;
}

static int
teardown(void **state)
{
	struct fixture *fx = *state;

	store_close(fx->st);
	assert_int_equal(tc_rmtree(fx->dir), 0);
	free(fx);
	return 0;
}


static json_t *
report_json(struct fixture *fx, int64_t id)
{
	char err[FR_ERRLEN] = "";
	json_error_t je;
	FILE *f = tmpfile();

	assert_non_null(f);
	assert_int_equal(report_write(fx->st, id, REPORT_JSON, f, err, sizeof err), 0);
	rewind(f);
	json_t *root = json_loadf(f, 0, &je);
	if (root == NULL)
		fail_msg("report is not JSON: %s at line %d", je.text, je.line);
	fclose(f);
	return root;
}

static double
num(json_t *o, const char *key)
{
	json_t *v = json_object_get(o, key);
	if (!json_is_number(v))
		fail_msg("key %s: not a number", key);
	return json_number_value(v);
}

static const char *
str(json_t *o, const char *key)
{
	json_t *v = json_object_get(o, key);
	if (!json_is_string(v))
		fail_msg("key %s: not a string", key);
	return json_string_value(v);
}

static void
test_json_test_object(void **state)
{
	struct fixture *fx = *state;
	json_t *root = report_json(fx, fx->id), *t = json_object_get(root, "test");

	assert_int_equal(json_integer_value(json_object_get(root, "report_version")), 1);
	assert_true(json_is_object(t));
	assert_int_equal(json_integer_value(json_object_get(t, "id")), fx->id);
	assert_string_equal(str(t, "uuid"), fx->uuid);
	assert_string_equal(str(t, "name"), "run \"A\", 1");
	assert_string_equal(str(t, "status"), "completed");
	assert_string_equal(str(t, "operator"), "h-reduce");
	assert_string_equal(str(t, "sample"), "slab 7");
	assert_non_null(strchr(str(t, "started_at"), 'T'));
	assert_non_null(strchr(str(t, "finished_at"), 'T'));
	assert_string_equal(str(t, "backend"), "sim");
	assert_string_equal(str(t, "scene"), "etc/scenes/paper.ini");
	assert_int_equal(json_integer_value(json_object_get(t, "seed")), 42424242);
	assert_string_equal(str(t, "software_version"), "0.1.0");
	assert_string_equal(str(t, "proppant"), "20/40 ceramic, 5 kg/m2");
	assert_string_equal(str(t, "fluid"), "2 wt% KCl brine");
	tc_rel(num(t, "cell_length_m"), 0.1, 1e-12);
	tc_rel(num(t, "cell_width_m"), 0.05, 1e-12);
	tc_rel(num(t, "fines_mass_fraction"), 0.04, 1e-12);
	assert_string_equal(str(t, "recipe"), recipe_text);
	assert_string_equal(str(t, "recipe_path"), "etc/recipes/a.ini");
	assert_string_equal(str(t, "method"), REDUCE_METHOD);
	assert_int_equal(json_object_size(t), 20);

	json_t *ev = json_object_get(root, "events");
	assert_int_equal(json_array_size(ev), 2);
	json_t *e = json_array_get(ev, 1);
	tc_rel(num(e, "t_s"), 7300.5, 1e-12);
	assert_string_equal(str(e, "level"), "alarm");
	assert_string_equal(str(e, "kind"), "safety");
	assert_string_equal(str(e, "msg"), "dp \"high\"");
	json_decref(root);
}

static void
test_json_stages(void **state)
{
	struct fixture *fx = *state;
	json_t *root = report_json(fx, fx->id), *a = json_object_get(root, "stages");
	const struct store_result *r = &fx->r[0];

	assert_int_equal(json_array_size(a), 3);
	json_t *s = json_array_get(a, 0);
	assert_int_equal(json_integer_value(json_object_get(s, "index")), 0);
	tc_rel(num(s, "closure_stress_MPa"), r->stress / 1e6, 1e-9);
	tc_rel(num(s, "closure_stress_psi"), r->stress / PSI, 1e-9);
	tc_rel(num(s, "flow_mL_min"), 200.0, 1e-9);
	tc_rel(num(s, "dp_kPa"), r->dp / 1e3, 1e-9);   /* the newer result */
	tc_rel(num(s, "dp_sd_kPa"), r->dp_sd / 1e3, 1e-9);
	tc_rel(num(s, "viscosity_mPas"), 0.87, 1e-9);
	assert_string_equal(str(s, "viscosity_source"), "auto");
	tc_rel(num(s, "temperature_C"), 26.0, 1e-9);
	tc_rel(num(s, "width_mm"), 4.0, 1e-9);
	tc_rel(num(s, "width_l_mm"), 4.1, 1e-9);
	tc_rel(num(s, "width_r_mm"), 3.9, 1e-9);
	tc_rel(num(s, "conductivity_um2cm"), r->conductivity / 1e-14, 1e-9);
	tc_rel(num(s, "conductivity_mDft"), r->conductivity / MDFT, 1e-6);
	tc_rel(num(s, "permeability_D"), r->permeability / DARCY, 1e-6);
	tc_rel(num(s, "uncertainty_pct"), 2.125, 1e-12);
	tc_rel(num(s, "k_uncertainty_pct"), 5.5, 1e-12);
	tc_rel(num(s, "window_start_s"), 1800.25, 1e-12);
	tc_rel(num(s, "window_end_s"), 2400.25, 1e-12);
	assert_int_equal(json_integer_value(json_object_get(s, "samples")), 600);
	tc_rel(num(s, "time_at_stress_h"), 2400.0 / 3600.0, 1e-9);
	assert_true(json_is_true(json_object_get(s, "stable")));
	assert_string_equal(str(s, "status"), "measured");
	assert_int_equal(json_array_size(json_object_get(s, "warnings")), 0);
	assert_int_equal(json_object_size(s), 24);

	s = json_array_get(a, 1);
	assert_int_equal(json_integer_value(json_object_get(s, "index")), 1);
	assert_true(json_is_null(json_object_get(s, "dp_sd_kPa")));
	assert_true(json_is_null(json_object_get(s, "uncertainty_pct")));
	assert_true(json_is_false(json_object_get(s, "stable")));
	assert_string_equal(str(s, "status"), "unstable");
	json_t *w = json_object_get(s, "warnings");
	assert_int_equal(json_array_size(w), 2);
	assert_string_equal(json_string_value(json_array_get(w, 0)),
			    "dp below 0.01 kPa (ISO 13503-5 minimum)");
	assert_string_equal(json_string_value(json_array_get(w, 1)),
			    "measured after stability timeout (unstable)");

	/* An aborted stage without a result keeps its keys, with nulls. */
	s = json_array_get(a, 2);
	assert_int_equal(json_integer_value(json_object_get(s, "index")), 2);
	assert_string_equal(str(s, "status"), "aborted");
	assert_true(json_is_null(json_object_get(s, "conductivity_um2cm")));
	assert_true(json_is_null(json_object_get(s, "samples")));
	assert_int_equal(json_object_size(s), 24);
	json_decref(root);
}

/* RFC 4180 split of one line (no embedded line breaks in our rows). */
static size_t
csv_split(const char *line, char fields[][128], size_t max)
{
	size_t n = 0, k = 0;
	int quoted = 0;

	memset(fields, 0, max * sizeof fields[0]);
	for (const char *p = line; *p != '\0' && *p != '\n'; p++) {
		if (quoted && *p == '"' && p[1] == '"') {
			fields[n][k++] = '"';
			p++;
		} else if (*p == '"') {
			quoted = !quoted;
		} else if (*p == ',' && !quoted) {
			if (++n >= max)
				fail_msg("too many fields in: %s", line);
			k = 0;
		} else if (k < 127) {
			fields[n][k++] = *p;
		}
	}
	return n + 1;
}

static double
cnum(const char *s)
{
	char *end;
	double v = strtod(s, &end);
	if (end == s || *end != '\0')
		fail_msg("'%s' is not a number", s);
	return v;
}

static void
test_csv(void **state)
{
	struct fixture *fx = *state;
	char err[FR_ERRLEN] = "", line[1024], f[20][128];
	FILE *out = tmpfile();
	const struct store_result *r = &fx->r[0];

	assert_non_null(out);
	assert_int_equal(report_write(fx->st, fx->id, REPORT_CSV, out, err, sizeof err), 0);
	rewind(out);
	assert_non_null(fgets(line, sizeof line, out));
	assert_string_equal(line,
		"stage,closure_stress_MPa,closure_stress_psi,temperature_C,flow_mL_min,"
		"dp_kPa,dp_sd_kPa,viscosity_mPas,viscosity_source,width_mm,"
		"conductivity_um2cm,conductivity_mDft,permeability_D,uncertainty_pct,"
		"window_start_s,window_end_s,samples,time_at_stress_h,stable,warnings\n");

	assert_non_null(fgets(line, sizeof line, out));
	assert_int_equal(csv_split(line, f, 20), 20);
	assert_string_equal(f[0], "1");                       /* 1-based */
	tc_rel(cnum(f[1]), r->stress / 1e6, 5e-6);
	tc_rel(cnum(f[2]), r->stress / PSI, 5e-6);
	tc_rel(cnum(f[3]), 26.0, 5e-6);
	tc_rel(cnum(f[4]), 200.0, 5e-6);
	tc_rel(cnum(f[5]), r->dp / 1e3, 5e-6);
	tc_rel(cnum(f[6]), r->dp_sd / 1e3, 5e-6);
	tc_rel(cnum(f[7]), 0.87, 5e-6);
	assert_string_equal(f[8], "auto");
	tc_rel(cnum(f[9]), 4.0, 5e-6);
	tc_rel(cnum(f[10]), r->conductivity / 1e-14, 5e-6);
	tc_rel(cnum(f[11]), r->conductivity / MDFT, 5e-6);
	tc_rel(cnum(f[12]), r->permeability / DARCY, 5e-6);
	tc_rel(cnum(f[13]), 2.125, 5e-6);
	tc_rel(cnum(f[14]), 1800.25, 1e-12);
	tc_rel(cnum(f[15]), 2400.25, 1e-12);
	assert_string_equal(f[16], "600");
	tc_rel(cnum(f[17]), 2400.0 / 3600.0, 5e-6);
	assert_string_equal(f[18], "yes");
	assert_string_equal(f[19], "");

	assert_non_null(fgets(line, sizeof line, out));
	assert_non_null(strstr(line, ",\"a,\"\"b\"\"\","));      /* RFC 4180 */
	assert_int_equal(csv_split(line, f, 20), 20);
	assert_string_equal(f[0], "2");
	assert_string_equal(f[6], "");                         /* NaN sd */
	assert_string_equal(f[8], "a,\"b\"");
	assert_string_equal(f[13], "");
	assert_string_equal(f[18], "no");
	assert_string_equal(f[19], "dp below 0.01 kPa (ISO 13503-5 minimum); "
			    "measured after stability timeout (unstable)");

	assert_null(fgets(line, sizeof line, out));             /* stage 3: no result */
	fclose(out);
}

static void
test_not_found(void **state)
{
	struct fixture *fx = *state;
	char err[FR_ERRLEN] = "", want[400];
	FILE *out = tmpfile();

	assert_non_null(out);
	assert_int_equal(report_write(fx->st, 42, REPORT_JSON, out, err, sizeof err),
			 FR_ENOTFOUND);
	snprintf(want, sizeof want, "no test 42 in database '%s'", fx->path);
	assert_string_equal(err, want);
	assert_int_equal(report_write(fx->st, 42, REPORT_CSV, out, err, sizeof err),
			 FR_ENOTFOUND);
	assert_non_null(strstr(err, "no test 42"));
	assert_int_equal(ftell(out), 0);                        /* nothing written */
	fclose(out);
}

/* A Latin-1 degree sign in a recipe must not cost the whole report. */
static void
test_latin1_recipe(void **state)
{
	struct fixture *fx = *state;
	struct store_test t = { 0 };

	t.name = "latin1";
	t.recipe_text = "; 26 \xb0" "C\n";
	t.config_text = "";
	assert_int_equal(store_test_begin(fx->st, &t), 0);
	free(t.uuid);
	json_t *root = report_json(fx, t.id);
	assert_string_equal(str(json_object_get(root, "test"), "recipe"), "; 26 ?C\n");
	assert_int_equal(json_array_size(json_object_get(root, "stages")), 0);
	json_decref(root);
}

static size_t
count_of(const char *hay, const char *needle)
{
	size_t n = 0;

	for (const char *p = hay; (p = strstr(p, needle)) != NULL; p++)
		n++;
	return n;
}

static char *
write_to_string(struct fixture *fx, const int64_t *ids, size_t n, enum report_format f,
		int *rc, char *err, size_t errlen)
{
	char *buf = NULL;
	size_t len = 0;
	FILE *out = open_memstream(&buf, &len);

	assert_non_null(out);
	*rc = report_write_many(fx->st, ids, n, f, out, err, errlen);
	fclose(out);
	return buf;
}

/* HTML: escaped text, the results table, a conductivity point per result,
 * no network reference; several tests only for html. */
static void
test_html(void **state)
{
	struct fixture *fx = *state;
	int64_t ids[2] = { fx->id, fx->id };
	char err[FR_ERRLEN] = "", *h;
	int rc;

	h = write_to_string(fx, ids, 1, REPORT_HTML, &rc, err, sizeof err);
	assert_int_equal(rc, 0);
	assert_non_null(strstr(h, "<!DOCTYPE html>"));
	assert_non_null(strstr(h, "run &quot;A&quot;, 1"));         /* escaped name */
	assert_null(strstr(h, "run \"A\""));
	assert_non_null(strstr(h, "a,&quot;b&quot;"));             /* visc source */
	assert_non_null(strstr(h, "dp &quot;high&quot;"));         /* event */
	assert_int_equal(count_of(h, "<table class=\"results\">"), 1);
	/* conductivity and width plots: 2 points each (two results) */
	assert_int_equal(count_of(h, "class=\"pt\""), 4);
	assert_non_null(strstr(h, "L = 10 cm"));
	assert_non_null(strstr(h, "W = 5 cm"));
	assert_non_null(strstr(h, "Embedment and the retained-fines profile: not plotted"));
	assert_null(strstr(h, "<script"));
	assert_null(strstr(h, "https://"));
	free(h);

	/* an overlay of two: 2 overlay plots + 3 per test; each series 2 points */
	h = write_to_string(fx, ids, 2, REPORT_HTML, &rc, err, sizeof err);
	assert_int_equal(rc, 0);
	assert_int_equal(count_of(h, "<svg"), 2 + 2 * 2);      /* no frames: no time plot */
	assert_int_equal(count_of(h, "No raw samples stored"), 2);
	free(h);

	h = write_to_string(fx, ids, 2, REPORT_CSV, &rc, err, sizeof err);
	assert_int_equal(rc, FR_EINVAL);
	assert_string_equal(err, "report: 2 tests for --format csv: expected one test "
			    "(only html overlays several)");
	free(h);
}

/* A simulated test of `fraction` fines (the lab's recipe) on scene `scene`,
 * with stage rows for its first `n_stages` stages; returns its id. */
static int64_t
sim_test(struct fixture *fx, const char *scene, const char *fraction, int n_stages)
{
	static char text[8192];
	struct store_test t = { 0 };
	char *at;
	FILE *f = fopen("etc/recipes/fines-10pct-3-27.ini", "r");
	size_t n;

	assert_non_null(f);
	n = fread(text, 1, sizeof text - 1, f);
	fclose(f);
	text[n] = '\0';
	at = strstr(text, "fraction = 10 %\n");
	assert_non_null(at);
	memcpy(at + strlen("fraction = "), fraction, 4);        /* 4 characters: "2 % " */
	t.name = "sim";
	t.recipe_path = "etc/recipes/fines-10pct-3-27.ini";
	t.recipe_text = text;
	t.config_text = "";
	t.backend = "sim";
	t.scene_path = (char *)scene;
	assert_int_equal(store_test_begin(fx->st, &t), 0);
	free(t.uuid);
	for (int i = 0; i < n_stages; i++) {
		struct store_stage g = {
			.test_id = t.id, .idx = i, .stress_target = 3e6 + 6e6 * i,
			.flow_target = 200e-6 / 60.0, .t_start = 3600.0 * i,
			.t_at_stress = 3600.0 * i + 600, .t_stable = NAN, .t_end = NAN,
		};
		snprintf(g.status, sizeof g.status, "measured");
		assert_int_equal(store_stage_put(fx->st, &g), 0);
	}
	return t.id;
}

/* The model-state block of a test section, or NULL. */
static char *
model_block(const char *h)
{
	const char *a = strstr(h, "<div class=\"model-state\">"), *b;

	if (a == NULL)
		return NULL;
	b = strstr(a, "<h3>Events</h3>");
	assert_non_null(b);
	return strndup(a, (size_t)(b - a));
}

/* Embedment and the retained-fines profile, re-computed for a simulated
 * test with 10 % fines: 5 stages -> 5 embedment points, 5 profile lines of
 * the scene's 50 cells, labelled as the model's state. */
static void
test_html_model(void **state)
{
	struct fixture *fx = *state;
	int64_t id = sim_test(fx, "etc/scenes/paper.ini", "10 %", 5);
	char err[FR_ERRLEN] = "", *h, *m;
	int rc;

	h = write_to_string(fx, &id, 1, REPORT_HTML, &rc, err, sizeof err);
	assert_int_equal(rc, 0);
	m = model_block(h);
	assert_non_null(m);
	assert_non_null(strstr(m, "Model state of the virtual sample (re-computed from "
			       "scene etc/scenes/paper.ini and this test's schedule, "
			       "continuum tier; not measured)"));
	assert_int_equal(count_of(m, "<svg"), 2);
	assert_int_equal(count_of(m, "(model, re-computed; not measured)</text>"), 2);
	assert_non_null(strstr(m, "embedment per face (\xc2\xb5m)"));
	assert_non_null(strstr(m, "data-name=\"embedment per face, continuum tier\" "
			       "data-n=\"5\""));
	assert_int_equal(count_of(m, "class=\"pt\""), 5);
	assert_int_equal(count_of(m, "<polyline class=\"line\""), 5);
	assert_int_equal(count_of(m, "data-n=\"50\""), 5);
	assert_non_null(strstr(m, "data-name=\"after stage 5 (27 MPa)\""));
	assert_null(strstr(h, "not plotted"));
	free(m);
	free(h);
}

/* The numbers behind the plots are the planner's: the recipe's schedule is
 * v1-fines.ini's (10 %, a 100 mL charge at 200 mL/min = 30 s per stage), so
 * embedment and the last profile match a plan_run of that scene; with 2 %
 * fines the retained mass grows from stage to stage; a test that stopped
 * in stage 3 is re-computed for 3 stages. */
static void
test_model_numbers(void **state)
{
	struct fixture *fx = *state;
	struct report_data d;
	struct report_model m;
	struct scene sc;
	struct plan p;
	struct plan_stage r[SCENE_MAX_STAGES];
	char err[FR_ERRLEN] = "", why[1200] = "";
	double *prof;
	int64_t id = sim_test(fx, "etc/scenes/paper.ini", "10 %", 5);

	memset(&d, 0, sizeof d);
	assert_int_equal(store_test_get(fx->st, id, &d.test), 0);
	assert_int_equal(store_stages_get(fx->st, id, &d.stages, &d.n_stages), 0);
	assert_int_equal(report_model_run(&d, &m, why, sizeof why), 0);
	assert_int_equal(scene_load(&sc, "etc/scenes/v1-fines.ini", err, sizeof err), 0);
	assert_int_equal(m.n, 5);
	assert_int_equal(m.cells, sc.cells);
	tc_rel(m.injection_s[4], 30.0, 1e-9);
	prof = calloc((size_t)sc.cells, sizeof *prof);
	assert_non_null(prof);
	plan_make(&p, &sc);
	assert_int_equal(plan_run(&sc, &p, sim_tier_default(), r, prof, err, sizeof err), 0);
	for (int k = 0; k < 5; k++) {
		tc_rel(m.stress_MPa[k], 3.0 + 6.0 * k, 1e-12);
		tc_rel(m.embed_um[k], r[k].obs.embed * 1e6, 1e-9);
		assert_true(k == 0 || m.embed_um[k] > m.embed_um[k - 1]);
	}
	assert_non_null(m.profile);
	for (int i = 0; i < sc.cells; i++)
		tc_rel(m.profile[4 * sc.cells + i], prof[i], 1e-9);
	report_model_clear(&m);
	free(prof);
	free(d.stages);
	store_test_clear(&d.test);

	memset(&d, 0, sizeof d);
	id = sim_test(fx, "etc/scenes/paper.ini", "2 % ", 3);
	assert_int_equal(store_test_get(fx->st, id, &d.test), 0);
	assert_int_equal(store_stages_get(fx->st, id, &d.stages, &d.n_stages), 0);
	assert_int_equal(report_model_run(&d, &m, why, sizeof why), 0);
	assert_int_equal(m.n, 3);
	for (int k = 1; k < 3; k++) {
		double a = 0, b = 0;

		for (int i = 0; i < m.cells; i++) {
			a += m.profile[(k - 1) * m.cells + i];
			b += m.profile[k * m.cells + i];
		}
		if (!(b > a * 1.05))
			fail_msg("stage %d retained %g <= stage %d's %g kg/m3 summed", k + 1, b, k, a);
	}
	report_model_clear(&m);
	free(d.stages);
	store_test_clear(&d.test);
}

/* No fines: the embedment plot, and a note for the profile. */
static void
test_html_model_no_fines(void **state)
{
	struct fixture *fx = *state;
	int64_t id = sim_test(fx, "etc/scenes/paper.ini", "0 % ", 5);
	char err[FR_ERRLEN] = "", *h, *m;
	int rc;

	h = write_to_string(fx, &id, 1, REPORT_HTML, &rc, err, sizeof err);
	assert_int_equal(rc, 0);
	m = model_block(h);
	assert_non_null(m);
	assert_int_equal(count_of(m, "<svg"), 1);
	assert_int_equal(count_of(m, "class=\"pt\""), 5);
	assert_non_null(strstr(m, "no fines: nothing retained"));
	free(m);
	free(h);
}

/* A scene file that is gone, or a stored recipe that does not load: the
 * note says why, the rest of the report is there. */
static void
test_html_model_missing(void **state)
{
	struct fixture *fx = *state;
	int64_t id = sim_test(fx, "/nonexistent/scene.ini", "10 %", 5);
	char err[FR_ERRLEN] = "", *h;
	int rc;

	h = write_to_string(fx, &id, 1, REPORT_HTML, &rc, err, sizeof err);
	assert_int_equal(rc, 0);
	assert_null(model_block(h));
	assert_non_null(strstr(h, "Embedment and the retained-fines profile: not "
			       "plotted: scene file /nonexistent/scene.ini not readable ("));
	assert_int_equal(count_of(h, "<svg"), 0);               /* no result, no frame */
	assert_non_null(strstr(h, "<h3>Events</h3>"));
	assert_non_null(strstr(h, "<h3>Method</h3>"));
	assert_non_null(strstr(h, "</html>"));
	free(h);

	h = write_to_string(fx, &fx->id, 1, REPORT_HTML, &rc, err, sizeof err);
	assert_int_equal(rc, 0);
	assert_non_null(strstr(h, "not plotted: the stored recipe does not load ("));
	free(h);
}

/* samples-csv: SI units in the header; with no frames, the header only. */
static void
test_samples_csv(void **state)
{
	struct fixture *fx = *state;
	char err[FR_ERRLEN] = "", *h;
	int rc;

	h = write_to_string(fx, &fx->id, 1, REPORT_SAMPLES_CSV, &rc, err, sizeof err);
	assert_int_equal(rc, 0);
	assert_non_null(strstr(h, "t_s,stage,stress_sp_Pa,stress_Pa,ramp_sp_Pa_per_s,"));
	assert_non_null(strstr(h, ",flow_m3_per_s,"));
	assert_non_null(strstr(h, ",route_sp_0_1,status_bits\n"));
	assert_int_equal(count_of(h, "\n"), 1);
	free(h);
}

/* The time plot of a long test: streamed into the plot's 612 pixel
 * columns, each drawn as its lowest and highest value.  A one-frame dp spike
 * of 80 kPa on 10 kPa must reach the axis (a mean of the ~33 frames of its
 * column would be 12 kPa); a constant column is one point, a column with a
 * spike or a step two: 612 + 1 dp points, 612 + 1 stress points. */
static void
test_html_time_envelope(void **state)
{
	struct fixture *fx = *state;
	struct store_test t = { 0 };
	char err[FR_ERRLEN] = "", *h, *plot;
	struct frame f;
	int rc;

	t.name = "long";
	t.recipe_text = "";
	t.config_text = "";
	assert_int_equal(store_test_begin(fx->st, &t), 0);
	free(t.uuid);
	store_set_commit_interval(fx->st, 1e9);
	for (int k = 0; k < 20000; k++) {
		f.t = k;
		for (int c = 0; c < CH_COUNT; c++)
			f.v[c] = 1.0;
		f.v[CH_DP] = k == 12345 ? 80e3 : 10e3;
		f.v[CH_STRESS] = k < 10100 ? 3e6 : 9e6;	/* inside column 309 */
		assert_int_equal(store_frame(fx->st, t.id, k, 0, 3, &f), 0);
	}
	assert_int_equal(store_flush(fx->st), 0);
	h = write_to_string(fx, &t.id, 1, REPORT_HTML, &rc, err, sizeof err);
	assert_int_equal(rc, 0);
	plot = strstr(h, "against time</text>");
	assert_non_null(plot);
	assert_non_null(strstr(h, "20000 frames, drawn as the lowest and highest value "
			       "in each of the plot's 612 pixel columns (613 and 613 points)"));
	assert_non_null(strstr(plot, "data-name=\"\xce\x94P\" data-n=\"613\""));
	assert_non_null(strstr(plot, "data-name=\"closure stress\" data-n=\"613\""));
	assert_non_null(strstr(plot, "text-anchor=\"end\">80</text>"));	/* dp axis to 80 kPa */
	free(h);
}

static void
test_format_parse(void **state)
{
	enum report_format f = REPORT_CSV;
	(void)state;

	assert_int_equal(report_format_parse("json", &f), 0);
	assert_int_equal(f, REPORT_JSON);
	assert_int_equal(report_format_parse("csv", &f), 0);
	assert_int_equal(f, REPORT_CSV);
	assert_int_equal(report_format_parse("CSV", &f), FR_EINVAL);
	assert_int_equal(report_format_parse("pdf", &f), FR_EINVAL);
	assert_int_equal(report_format_parse("html", &f), 0);
	assert_int_equal(f, REPORT_HTML);
	assert_int_equal(report_format_parse("samples-csv", &f), 0);
	assert_int_equal(f, REPORT_SAMPLES_CSV);
	f = REPORT_CSV;
	assert_int_equal(report_format_parse("", &f), FR_EINVAL);
	assert_int_equal(report_format_parse(NULL, &f), FR_EINVAL);
	assert_int_equal(f, REPORT_CSV);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_json_test_object),
		cmocka_unit_test(test_json_stages),
		cmocka_unit_test(test_csv),
		cmocka_unit_test(test_not_found),
		cmocka_unit_test(test_latin1_recipe),
		cmocka_unit_test(test_format_parse),
		cmocka_unit_test(test_html),
		cmocka_unit_test(test_samples_csv),
		cmocka_unit_test(test_html_time_envelope),
		cmocka_unit_test(test_html_model),
		cmocka_unit_test(test_model_numbers),
		cmocka_unit_test(test_html_model_no_fines),
		cmocka_unit_test(test_html_model_missing),
	};
	return cmocka_run_group_tests(tests, setup, teardown);
}
