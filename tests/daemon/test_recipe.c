/* test_recipe.c -- recipe_load on the shipped recipes, the two forms of
 * [stages] stress, [stage N] overrides, and bad files (code and message).
 *
 * Run from the repository root, or with FRACRIG_SRCDIR naming it. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <cmocka.h>

#include "err.h"
#include "recipe.h"
#include "tc.h"
#include "tc_assert.h"

/* Path of a file in the source tree. */
/* Relative agreement to 1e-12 (SI values computed from exact decimals). */
#define near(got, want) tc_rel((got), (want), 1e-12)

/* A good minimal recipe; [stages] and anything else appended by the test. */
static const char minimal[] =
	"[test]\nname = t\n"
	"[cell]\nlength = 10 cm\nwidth = 5 cm\n"
	"[proppant]\nmesh = 20/40\nloading = 5 kg/m2\n"
	"[fluid]\nname = brine\n"
	"[conditions]\ntemperature = 26 C\nflow = 200 mL/min\n";

static int
load_text(struct recipe *r, const char *tail, char *err, size_t errlen)
{
	char text[4096], path[512];
	int rc;

	snprintf(text, sizeof(text), "%s%s", minimal, tail);
	assert_int_equal(tc_tmpfile(path, sizeof path, "recipe", text), 0);
	rc = recipe_load(r, path, err, errlen);
	unlink(path);
	return rc;
}

static const double ML_MIN = 1e-6 / 60.0;   /* m3/s */

/* The fields both shipped recipes share. */
static void
check_common(const struct recipe *r)
{
	assert_string_equal(r->operator_name, "");
	assert_string_equal(r->sample, "");
	near(r->length, 0.10);
	near(r->width, 0.05);
	assert_string_equal(r->mesh, "20/40");
	near(r->d_min, 425e-6);
	near(r->d_max, 850e-6);
	near(r->loading, 5.0);
	assert_string_equal(r->proppant_type, "ceramic");
	assert_string_equal(r->fluid, "2 wt% KCl brine");
	assert_int_equal(r->visc_auto, 1);
	near(r->salinity, 0.02);
	near(r->temperature, 299.15);
	near(r->back_pressure, 101325.0);
	near(r->flow, 200 * ML_MIN);
	near(r->ramp, 0.7e6 / 60.0);
	assert_int_equal(r->n_stages, 5);
	for (size_t i = 0; i < r->n_stages; i++) {
		near(r->stage[i].stress, (3.0 + 6.0 * (double)i) * 1e6);
		near(r->stage[i].hold, 3600.0);
		near(r->stage[i].flow, 200 * ML_MIN);
		near(r->stage[i].fines, r->fines);
	}
	near(r->stab_window, 600.0);
	near(r->stab_threshold, 0.01);
	near(r->stab_timeout, 7200.0);
	near(r->measure_window, 600.0);
	near(r->tick, 1.0);
	assert_non_null(r->text);
	assert_non_null(strstr(r->text, "stress = 3 MPa to 27 MPa step 6 MPa\n"));
}

static void
test_baseline(void **state)
{
	struct recipe r;
	char path[512], err[FR_ERRLEN] = "";

	(void)state;
	tc_src("etc/recipes/baseline-3-27.ini", path, sizeof(path));
	assert_int_equal(recipe_load(&r, path, err, sizeof(err)), 0);
	assert_string_equal(r.path, path);
	assert_string_equal(r.name, "Baseline 20/40, 2 wt% KCl, no fines, 3-27 MPa");
	near(r.fines, 0.0);
	near(r.stirrer, 5.0);
	assert_int_equal(r.route_container, 1);
	assert_int_equal(r.fines_every_stage, 1);
	check_common(&r);
	near(recipe_max_fines(&r), 0.0);
	recipe_clear(&r);
	assert_null(r.text);
	recipe_clear(NULL);
}

static void
test_fines(void **state)
{
	struct recipe r;
	char path[512], err[FR_ERRLEN] = "";

	(void)state;
	tc_src("etc/recipes/fines-10pct-3-27.ini", path, sizeof(path));
	assert_int_equal(recipe_load(&r, path, err, sizeof(err)), 0);
	assert_string_equal(r.name, "Fines 10 wt%, 20/40, 2 wt% KCl, 3-27 MPa");
	near(r.fines, 0.10);
	near(r.stirrer, 5.0);
	assert_int_equal(r.route_container, 1);
	assert_int_equal(r.fines_every_stage, 1);
	/* the step-down the shipped fines recipe carries (its comment says
	 * why): 80 % of max_dp, halving, down to 2 mL/min */
	near(r.rate_step_at, 0.80);
	near(r.rate_step_factor, 0.50);
	near(r.rate_min, 2e-6 / 60);
	check_common(&r);
	near(recipe_max_fines(&r), 0.10);
	recipe_clear(&r);
}

/* Only the required keys: every default recipe.c documents. */
static void
test_defaults(void **state)
{
	struct recipe r;
	char err[FR_ERRLEN] = "";

	(void)state;
	assert_int_equal(load_text(&r, "[stages]\nstress = 3 MPa\nhold = 1 h\n",
				   err, sizeof(err)), 0);
	assert_string_equal(r.operator_name, "");
	assert_string_equal(r.sample, "");
	assert_string_equal(r.proppant_type, "");
	assert_int_equal(r.visc_auto, 1);
	near(r.salinity, 0.02);
	near(r.back_pressure, 101325.0);
	near(r.ramp, 0.7e6 / 60.0);
	near(r.fines, 0.0);
	near(r.stirrer, 5.0);
	assert_int_equal(r.route_container, 1);
	assert_int_equal(r.fines_every_stage, 1);
	near(r.stab_window, 600.0);
	near(r.stab_threshold, 0.01);
	near(r.stab_timeout, 7200.0);
	near(r.measure_window, 600.0);
	near(r.tick, 1.0);
	recipe_clear(&r);

	/* The words, and a viscosity given as a value. */
	assert_int_equal(load_text(&r, "[stages]\nstress = 3 MPa\nhold = 1 h\n"
				   "[fluid]\nviscosity = 10 cP\n"
				   "[fines]\nroute = bypass\nevery_stage = no\nstirrer = 2 Hz\n",
				   err, sizeof(err)), 0);
	assert_int_equal(r.visc_auto, 0);
	near(r.viscosity, 0.010);
	assert_int_equal(r.route_container, 0);
	assert_int_equal(r.fines_every_stage, 0);
	near(r.stirrer, 2.0);
	recipe_clear(&r);
}

/* The bounds themselves are allowed, and so is the failed-stage policy. */
static void
test_limits_accepted(void **state)
{
	struct recipe r;
	char err[FR_ERRLEN] = "";

	(void)state;
	assert_int_equal(load_text(&r, "[conditions]\nramp = 0.01 MPa/min\n"
				   "[stages]\nstress = 3 MPa\nhold = 1000 h\n"
				   "[stability]\nwindow = 24 h\ntimeout = 100 h\nmeasure = 24 h\n",
				   err, sizeof(err)), 0);
	near(r.stage[0].hold, 1000 * 3600.0);
	near(r.stab_timeout, 100 * 3600.0);
	near(r.ramp, 0.01e6 / 60);
	assert_int_equal(r.stop_on_failed, 0);
	recipe_clear(&r);
	assert_int_equal(load_text(&r, "[stages]\nstress = 3 MPa\nhold = 1 h\n"
				   "on_failed_stage = stop\n", err, sizeof(err)), 0);
	assert_int_equal(r.stop_on_failed, 1);
	recipe_clear(&r);
	assert_int_equal(load_text(&r, "[stages]\nstress = 3 MPa\nhold = 1 h\n"
				   "on_failed_stage = continue\n", err, sizeof(err)), 0);
	assert_int_equal(r.stop_on_failed, 0);
	recipe_clear(&r);
	assert_int_equal(load_text(&r, "[stages]\nstress = 3 MPa\nhold = 1 h\n"
				   "on_failed_stage = maybe\n", err, sizeof(err)), FR_EINVAL);
	assert_non_null(strstr(err, ":17: [stages] on_failed_stage = 'maybe'"));
	assert_non_null(strstr(err, "continue"));
}

/* The list and the range give the same stages; either may step down. */
static void
test_stress_forms(void **state)
{
	struct recipe a, b;
	char err[FR_ERRLEN] = "";

	(void)state;
	assert_int_equal(load_text(&a, "[stages]\nstress = 3 MPa to 27 MPa step 6 MPa\n"
				   "hold = 1 h\n", err, sizeof(err)), 0);
	assert_int_equal(load_text(&b, "[stages]\nstress = 3 MPa, 9 MPa,15 MPa , 21 MPa, 27MPa\n"
				   "hold = 1 h\n", err, sizeof(err)), 0);
	assert_int_equal(a.n_stages, 5);
	assert_int_equal(b.n_stages, 5);
	for (size_t i = 0; i < 5; i++)
		near(a.stage[i].stress, b.stage[i].stress);
	recipe_clear(&a);
	recipe_clear(&b);

	/* Unloading steps, and other units: 1000 psi = 6.894757 MPa. */
	assert_int_equal(load_text(&a, "[stages]\nstress = 3 MPa, 27 MPa, 3 MPa, 1000 psi\n"
				   "hold = 1 h\n", err, sizeof(err)), 0);
	assert_int_equal(a.n_stages, 4);
	near(a.stage[1].stress, 27e6);
	near(a.stage[2].stress, 3e6);
	near(a.stage[3].stress, 6894757.293168361);
	recipe_clear(&a);

	assert_int_equal(load_text(&a, "[stages]\nstress = 35 MPa to 5 MPa step 5 MPa\n"
				   "hold = 30 min\n", err, sizeof(err)), 0);
	assert_int_equal(a.n_stages, 7);
	near(a.stage[0].stress, 35e6);
	near(a.stage[3].stress, 20e6);
	near(a.stage[6].stress, 5e6);
	near(a.stage[6].hold, 1800.0);
	recipe_clear(&a);

	/* A single stage. */
	assert_int_equal(load_text(&a, "[stages]\nstress = 15 MPa\nhold = 1 h\n",
				   err, sizeof(err)), 0);
	assert_int_equal(a.n_stages, 1);
	near(a.stage[0].stress, 15e6);
	recipe_clear(&a);

	/* 0.1 MPa steps are not exact in binary; the range still divides. */
	assert_int_equal(load_text(&a, "[stages]\nstress = 0.1 MPa to 6.4 MPa step 0.1 MPa\n"
				   "hold = 1 h\n", err, sizeof(err)), 0);
	assert_int_equal(a.n_stages, RECIPE_MAX_STAGES);
	near(a.stage[63].stress, 6.4e6);
	recipe_clear(&a);
}

/* [stage N] sets one stage; the others keep the defaults; order in the
 * file does not matter. */
static void
test_overrides(void **state)
{
	struct recipe r;
	char err[FR_ERRLEN] = "";

	(void)state;
	assert_int_equal(load_text(&r,
		"[stage 3]\nfines = 5 %\n"
		"[fines]\nfraction = 1 %\n"
		"[stages]\nstress = 3 MPa, 9 MPa, 15 MPa, 21 MPa\nhold = 1 h\n"
		"[stage 2]\nhold = 2 h\nflow = 100 mL/min\n"
		"[stage 4]\nfines = 0 %\n", err, sizeof(err)), 0);
	assert_int_equal(r.n_stages, 4);
	near(r.stage[0].hold, 3600.0);
	near(r.stage[0].flow, 200 * ML_MIN);
	near(r.stage[0].fines, 0.01);
	near(r.stage[1].hold, 7200.0);
	near(r.stage[1].flow, 100 * ML_MIN);
	near(r.stage[1].fines, 0.01);
	near(r.stage[2].hold, 3600.0);
	near(r.stage[2].fines, 0.05);
	near(r.stage[3].fines, 0.0);
	near(recipe_max_fines(&r), 0.05);
	recipe_clear(&r);
}

/* A shipped bad fixture: its code, and every piece of the message. */
static void
expect_bad(const char *rel, int code, ...)
{
	struct recipe r;
	char path[512], err[FR_ERRLEN] = "";
	va_list ap;
	int rc;

	tc_src(rel, path, sizeof(path));
	rc = recipe_load(&r, path, err, sizeof(err));
	if (rc != code) {
		print_error("%s: code %d, want %d: %s\n", rel, rc, code, err);
		fail();
	}
	assert_null(r.text);
	va_start(ap, code);
	tc_has_allv(rel, err, ap);
	va_end(ap);
	recipe_clear(&r);
}

static void
test_bad_files(void **state)
{
	(void)state;
	expect_bad("tests/data/bad/recipe-no-equals.ini", FR_EPARSE,
		   "recipe-no-equals.ini:15: 'flow 200 mL/min': expected 'key = value'",
		   NULL);
	expect_bad("tests/data/bad/recipe-unknown-unit.ini", FR_EUNIT,
		   "recipe-unknown-unit.ini:15: [conditions] flow = '200 mL/mn'",
		   "mL/mn", NULL);
	expect_bad("tests/data/bad/recipe-unknown-key.ini", FR_ENOTFOUND,
		   "recipe-unknown-key.ini:8: [cell] colour", "unknown", NULL);
	expect_bad("tests/data/bad/recipe-duplicate-key.ini", FR_EPARSE,
		   "recipe-duplicate-key.ini:8: [cell] length = '12 cm'",
		   "duplicate key (first given on line 6)", NULL);
	expect_bad("tests/data/bad/recipe-missing-key.ini", FR_EMISSING,
		   "recipe-missing-key.ini: [cell] width: missing", NULL);
	expect_bad("tests/data/bad/recipe-step-not-dividing.ini", FR_EINVAL,
		   "recipe-step-not-dividing.ini:17: [stages] stress = "
		   "'3 MPa to 27 MPa step 7 MPa'", "does not divide", NULL);
	expect_bad("tests/data/bad/recipe-stage-beyond.ini", FR_ERANGE,
		   "recipe-stage-beyond.ini:19: [stage 9]", "lists 5", NULL);
	expect_bad("tests/data/bad/recipe-hold-short.ini", FR_ERANGE,
		   "recipe-hold-short.ini:18: [stages] hold = '5 min'",
		   "shorter than the measurement window", "600 s", NULL);
	expect_bad("tests/data/bad/recipe-stress-zero.ini", FR_ERANGE,
		   "recipe-stress-zero.ini:17: [stages] stress", "'0 MPa' must be > 0", NULL);
	expect_bad("tests/data/bad/recipe-length-1m.ini", FR_ERANGE,
		   "recipe-length-1m.ini:6: [cell] length = '1 m'", "< 1 m", NULL);
	expect_bad("tests/data/bad/recipe-window-short.ini", FR_ERANGE,
		   "recipe-window-short.ini:20: [stability] window = '5 s'",
		   "10 ticks", NULL);
	expect_bad("tests/data/bad/recipe-temperature-range.ini", FR_ERANGE,
		   "recipe-temperature-range.ini:14: [conditions] temperature = '250 C'",
		   NULL);
	expect_bad("tests/data/bad/no-such-recipe.ini", FR_ENOTFOUND,
		   "no-such-recipe.ini: cannot open", NULL);
}

/* Bad [stages], [stage N] and range text that needs no fixture of its own.
 * Lines: minimal is 13 lines, so [stages] is line 14. */
#define STAGES "[stages]\nstress = 3 MPa\nhold = 1 h\n"

static const struct bad_case {
	const char *tail;
	int code;
	const char *piece[2];
} bad_cases[] = {
	/* the rate step-down (rate_step_* keys sit in [conditions], the last
	 * section of the minimal recipe) */
	{ "rate_min = 25 mL/min\n[stages]\nstress = 3 MPa\nhold = 1 h\n", FR_EINVAL,
	  { "[conditions] rate_step_at (default): the rate step-down is off",
	    "rate_min would do nothing" } },
	{ "rate_step_factor = 50 %\n[stages]\nstress = 3 MPa\nhold = 1 h\n", FR_EINVAL,
	  { "the rate step-down is off", NULL } },
	{ "rate_step_at = 80 %\nrate_min = 300 mL/min\n[stages]\nstress = 3 MPa\nhold = 1 h\n",
	  FR_ERANGE, { "[conditions] rate_min = '300 mL/min'", "above stage 1's flow 200 mL/min" } },
	{ "rate_step_at = 80 %\nrate_min = 0 mL/min\n[stages]\nstress = 3 MPa\nhold = 1 h\n",
	  FR_ERANGE, { "[conditions] rate_min = '0 mL/min'", "must be > 0" } },
	{ "rate_step_at = 100 %\n[stages]\nstress = 3 MPa\nhold = 1 h\n",
	  FR_ERANGE, { "[conditions] rate_step_at = '100 %'", "above the maximum 99 %" } },
	{ "rate_step_at = 80 %\nrate_step_factor = 1 %\n[stages]\nstress = 3 MPa\nhold = 1 h\n",
	  FR_ERANGE, { "[conditions] rate_step_factor = '1 %'", "below the minimum 5 %" } },
	{ "[stages]\nhold = 1 h\n", FR_EMISSING,
	  { ": [stages] stress: missing", NULL } },
	{ "[stages]\nstress = 3 MPa to 27 MPa\nhold = 1 h\n", FR_EPARSE,
	  { "needs a step", NULL } },
	{ "[stages]\nstress = 3 MPa to 27 MPa step 6.0006 MPa\n"
	  "hold = 1 h\n", FR_EINVAL,
	  { "does not divide", NULL } },
	{ "[stages]\nstress = 3 MPa, , 9 MPa\nhold = 1 h\n", FR_EPARSE,
	  { "empty item", NULL } },
	{ "[stages]\nstress = 3 MPa, 9 MPa,\nhold = 1 h\n", FR_EPARSE,
	  { "empty item", NULL } },
	{ "[stages]\nstress = 3 MPa, 9 mL/min\nhold = 1 h\n", FR_EUNIT,
	  { "[stages] stress = '3 MPa, 9 mL/min'", NULL } },
	{ "[stages]\nstress = 1 MPa to 66 MPa step 1 MPa\n"
	  "hold = 1 h\n", FR_ERANGE,
	  { "more than 64", NULL } },
	{ "[stages]\nstress = 3 MPa\nstress = 9 MPa\nhold = 1 h\n", FR_EPARSE,
	  { ":16: [stages] stress = '9 MPa'", NULL } },
	{ STAGES "[stage 0]\nhold = 2 h\n", FR_ERANGE,
	  { "[stage 0] hold = '2 h'", "outside 1..64" } },
	{ STAGES "[stage 1]\nhold = 2 h\nhold = 3 h\n", FR_EPARSE,
	  { ":19: [stage 1] hold = '3 h'", NULL } },
	{ STAGES "[stage 1]\nhold = 2 h\n[stage 01]\nhold = 3 h\n", FR_EPARSE,
	  { ":20: [stage 01] hold = '3 h'", "also given in [stage 1]" } },
	{ STAGES "[stage 1]\nhold = 2 min\n", FR_ERANGE,
	  { ":18: [stage 1] hold = '2 min': shorter than", NULL } },
	{ STAGES "[stage 1]\nfines = 60 %\n", FR_ERANGE,
	  { ":18: [stage 1] fines = '60 %'", NULL } },
	{ STAGES "[stage 1]\nflow = 0 mL/min\n", FR_ERANGE,
	  { ":18: [stage 1] flow = '0 mL/min': must be > 0", NULL } },
	{ STAGES "[stage 1]\npressure = 2 MPa\n", FR_ENOTFOUND,
	  { ":18: [stage 1] pressure", NULL } },
	{ STAGES "[pump]\nrate = 2 mL/min\n", FR_ENOTFOUND,
	  { ":18: [pump] rate = '2 mL/min': unknown section [pump]", NULL } },
	{ "[stages]\nstress = 3 MPa\nhold = 1 h\nsteps = 4\n", FR_ENOTFOUND,
	  { ":17: [stages] steps = '4': unknown key 'steps'", NULL } },
	{ "[stages]\nstress = 3 MPa\n", FR_EMISSING,
	  { ": [stages] hold: missing", NULL } },
	{ STAGES "[stage x]\nhold = 2 h\n", FR_EPARSE,
	  { ":18: [stage x] hold = '2 h': stage sections are numbered", NULL } },
	{ STAGES "[stability]\nthreshold = 50 %\n", FR_ERANGE,
	  { ":18: [stability] threshold = '50 %'", NULL } },
	{ STAGES "[stability]\ntick = 5 ms\n", FR_ERANGE,
	  { ":18: [stability] tick = '5 ms'", NULL } },
	/* Values that would break a run: refused at load, with the range. */
	{ "[stages]\nstress = 3 MPa\nhold = 1e6 h\n", FR_ERANGE,
	  { ":16: [stages] hold = '1e6 h': longer than 1000 h", "to 1000 h" } },
	{ "[stages]\nstress = 3 MPa\nhold = 1e30 h\n", FR_ERANGE,
	  { ":16: [stages] hold = '1e30 h'", "to 1000 h" } },
	{ STAGES "[stage 1]\nhold = 2000 h\n", FR_ERANGE,
	  { ":18: [stage 1] hold = '2000 h': longer than 1000 h", NULL } },
	{ STAGES "[stability]\ntimeout = 1e6 h\n", FR_ERANGE,
	  { ":18: [stability] timeout = '1e6 h': longer than 100 h", "600 s, to 100 h" } },
	{ STAGES "[stability]\ntimeout = 1e30 h\n", FR_ERANGE,
	  { ":18: [stability] timeout = '1e30 h'", "to 100 h" } },
	{ "[conditions]\nramp = 1e-9 MPa/min\n" STAGES, FR_ERANGE,
	  { ":15: [conditions] ramp = '1e-9 MPa/min': below 0.01 MPa/min", "max_ramp" } },
	{ "[conditions]\nramp = 0 MPa/min\n" STAGES, FR_ERANGE,
	  { "[conditions] ramp = '0 MPa/min': below 0.01 MPa/min", NULL } },
	{ STAGES "[stability]\nwindow = 48 h\ntimeout = 50 h\n", FR_ERANGE,
	  { ":18: [stability] window = '48 h': longer than 24 h", "10 s, to 24 h" } },
	{ STAGES "[stability]\nmeasure = 1e30 s\n", FR_ERANGE,
	  { ":18: [stability] measure = '1e30 s': longer than 24 h", NULL } },
	{ STAGES "[stability]\ntick = 0.01 s\nmeasure = 30 min\n", FR_ERANGE,
	  { ":19: [stability] measure = '30 min': longer than 16.67 min", "100000 ticks of 0.01 s" } },
	{ STAGES "[fines]\nstirrer = -5 rpm\n", FR_ERANGE,
	  { ":18: [fines] stirrer = '-5 rpm'", NULL } },
};

/* The rate step-down: off unless rate_step_at is given; its factor and
 * floor default to 50 % and 25 mL/min. */
static void
test_rate_step(void **state)
{
	struct recipe r;
	char err[FR_ERRLEN] = "";

	(void)state;
	assert_int_equal(load_text(&r, "[stages]\nstress = 3 MPa\nhold = 1 h\n", err,
				   sizeof err), 0);
	assert_true(r.rate_step_at == 0);
	recipe_clear(&r);
	assert_int_equal(load_text(&r, "rate_step_at = 80 %\n[stages]\nstress = 3 MPa\n"
				   "hold = 1 h\n", err, sizeof err), 0);
	near(r.rate_step_at, 0.8);
	near(r.rate_step_factor, 0.5);
	near(r.rate_min, 25 * ML_MIN);
	recipe_clear(&r);
	assert_int_equal(load_text(&r, "rate_step_at = 70 %\nrate_step_factor = 25 %\n"
				   "rate_min = 10 mL/min\n[stages]\nstress = 3 MPa\n"
				   "hold = 1 h\n", err, sizeof err), 0);
	near(r.rate_step_at, 0.7);
	near(r.rate_step_factor, 0.25);
	near(r.rate_min, 10 * ML_MIN);
	recipe_clear(&r);
}

static void
test_bad_inline(void **state)
{
	struct recipe r;
	char err[FR_ERRLEN];

	(void)state;
	for (size_t i = 0; i < sizeof(bad_cases) / sizeof(bad_cases[0]); i++) {
		const struct bad_case *b = &bad_cases[i];
		int rc;

		err[0] = '\0';
		rc = load_text(&r, b->tail, err, sizeof(err));
		if (rc != b->code) {
			print_error("case %zu: code %d, want %d: %s\n", i, rc, b->code, err);
			fail();
		}
		assert_null(r.text);
		for (int j = 0; j < 2; j++)
			if (b->piece[j] != NULL && strstr(err, b->piece[j]) == NULL) {
				print_error("case %zu: '%s' not in \"%s\"\n", i, b->piece[j], err);
				fail();
			}
	}
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_baseline),
		cmocka_unit_test(test_fines),
		cmocka_unit_test(test_defaults),
		cmocka_unit_test(test_limits_accepted),
		cmocka_unit_test(test_stress_forms),
		cmocka_unit_test(test_overrides),
		cmocka_unit_test(test_bad_files),
		cmocka_unit_test(test_bad_inline),
		cmocka_unit_test(test_rate_step),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
