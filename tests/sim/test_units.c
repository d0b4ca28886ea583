/* test_units.c -- units_parse, units_to, units_format, units_parse_mesh
 * against hand-computed SI values, round trips and every error class. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "err.h"
#include "units.h"

#define REL 1e-12

static void
check_rel(const char *what, double got, double want, double tol)
{
	double d = fabs(got - want);

	if (!(d <= tol * fabs(want)))
		fail_msg("%s: got %.17g, want %.17g (rel %.3g > %.3g)", what,
		    got, want, want != 0.0 ? d / fabs(want) : d, tol);
}

struct good {
	const char    *text;
	enum units_dim dim;
	double         si;     /* by hand, from the exact definitions */
};

static const struct good goods[] = {
	/* units.h and the issue */
	{ "27 MPa", UNITS_PRESSURE, 27e6 },
	{ "3000 psi", UNITS_PRESSURE, 20684271.879504 },
	{ "200 mL/min", UNITS_FLOW, 200e-6 / 60.0 },
	{ "1 mPa.s", UNITS_VISCOSITY, 1e-3 },
	{ "1 cP", UNITS_VISCOSITY, 1e-3 },
	{ "26 C", UNITS_TEMPERATURE, 299.15 },
	{ "80 F", UNITS_TEMPERATURE, 299.81666666666666 },
	{ "1 h", UNITS_TIME, 3600.0 },
	{ "10 min", UNITS_TIME, 600.0 },
	{ "5 kg/m2", UNITS_AREAL_MASS, 5.0 },
	{ "2 lb/ft2", UNITS_AREAL_MASS, 9.7648552727661 },  /* 45359237/4645152 */
	{ "10 %", UNITS_FRACTION, 0.1 },
	/* the other exact factors of the brief */
	{ "1 atm", UNITS_PRESSURE, 101325.0 },
	{ "2.5 bar", UNITS_PRESSURE, 2.5e5 },
	{ "1 ksi", UNITS_PRESSURE, 6894757.293168 },
	{ "1 bbl/min", UNITS_FLOW, 0.158987294928 / 60.0 },
	{ "1 gal/min", UNITS_FLOW, 3.785411784e-3 / 60.0 },
	{ "3 L/min", UNITS_FLOW, 5e-5 },
	{ "1 lb", UNITS_MASS, 0.45359237 },
	{ "1 ft", UNITS_LENGTH, 0.3048 },
	{ "1 in", UNITS_LENGTH, 0.0254 },
	{ "1 D", UNITS_PERMEABILITY, 9.869233e-13 },
	{ "250 mD", UNITS_PERMEABILITY, 2.46730825e-13 },
	{ "1 um2", UNITS_PERMEABILITY, 1e-12 },
	{ "1 mD.ft", UNITS_CONDUCTIVITY, 3.0081422184e-16 },
	{ "1 um2.cm", UNITS_CONDUCTIVITY, 1e-14 },
	{ "1 D.m", UNITS_CONDUCTIVITY, 9.869233e-13 },
	{ "90 rpm", UNITS_ROTATION, 1.5 },
	{ "0.02 L/g", UNITS_SPEC_VOLUME, 0.02 },
	{ "0.02 (g/L)^-1", UNITS_SPEC_VOLUME, 0.02 },
	{ "-40 F", UNITS_TEMPERATURE, 233.15 },
	{ "212 F", UNITS_TEMPERATURE, 373.15 },
	{ "300 K", UNITS_TEMPERATURE, 300.0 },
	{ "0.7 MPa/min", UNITS_STRESS_RATE, 0.7e6 / 60.0 },
	{ "1010 kg/m3", UNITS_DENSITY, 1010.0 },
	{ "1.01 g/cm3", UNITS_DENSITY, 1010.0 },
	{ "10 1/m", UNITS_INV_LENGTH, 10.0 },
	{ "0.1 cm-1", UNITS_INV_LENGTH, 10.0 },
	{ "500 mL", UNITS_VOLUME, 5e-4 },
	{ "72 mN/m", UNITS_FORCE_PER_LENGTH, 0.072 },
	{ "1 1/MPa", UNITS_INV_PRESSURE, 1e-6 },
	{ "1e11 m/kg", UNITS_SPEC_RESISTANCE, 1e11 },
	/* spellings */
	{ "1 m^3/s", UNITS_FLOW, 1.0 },
	{ "1 m3/s", UNITS_FLOW, 1.0 },
	{ "1 mPa*s", UNITS_VISCOSITY, 1e-3 },
	{ "1 mPa\xc2\xb7s", UNITS_VISCOSITY, 1e-3 },      /* middle dot */
	{ "26 degC", UNITS_TEMPERATURE, 299.15 },
	{ "26 \xc2\xb0" "C", UNITS_TEMPERATURE, 299.15 },  /* degree sign */
	{ "80 \xc2\xb0" "F", UNITS_TEMPERATURE, 299.81666666666666 },
	{ "5 um", UNITS_LENGTH, 5e-6 },
	{ "5 \xc2\xb5m", UNITS_LENGTH, 5e-6 },            /* micro sign */
	{ "5 \xce\xbcm", UNITS_LENGTH, 5e-6 },            /* Greek mu */
	{ "4 wt%", UNITS_FRACTION, 0.04 },
	{ "50 ppm", UNITS_FRACTION, 5e-5 },
	{ "1 kg/kg", UNITS_FRACTION, 1.0 },
	{ "0.5", UNITS_NONE, 0.5 },
	{ "25 %", UNITS_NONE, 0.25 },
	/* number forms and blanks */
	{ "  27MPa \t", UNITS_PRESSURE, 27e6 },
	{ "1e-3 Pa.s", UNITS_VISCOSITY, 1e-3 },
	{ "+2E3 Pa", UNITS_PRESSURE, 2e3 },
	{ ".5 h", UNITS_TIME, 1800.0 },
	{ "-5 C", UNITS_TEMPERATURE, 268.15 },
};

static void
test_parse_good(void **state)
{
	char err[FR_ERRLEN];

	(void)state;
	for (size_t i = 0; i < sizeof goods / sizeof goods[0]; i++) {
		double si = NAN;
		int rc = units_parse(goods[i].text, goods[i].dim, &si, err,
		    sizeof err);
		if (rc != 0)
			fail_msg("'%s': rc %d: %s", goods[i].text, rc, err);
		check_rel(goods[i].text, si, goods[i].si, REL);
	}
}

static void
test_mesh(void **state)
{
	static const int mesh[] = { 8, 10, 12, 14, 16, 18, 20, 25, 30, 35,
	    40, 45, 50, 60, 70, 80, 100, 120, 140, 170, 200, 230, 270, 325,
	    400 };
	static const int um[] = { 2360, 2000, 1700, 1400, 1180, 1000, 850,
	    710, 600, 500, 425, 355, 300, 250, 212, 180, 150, 125, 106, 90,
	    75, 63, 53, 45, 38 };
	char text[32], err[FR_ERRLEN];
	double dmin, dmax;

	(void)state;
	assert_int_equal(units_parse_mesh("20/40", &dmin, &dmax, err,
	    sizeof err), 0);
	check_rel("20/40 d_max", dmax, 850e-6, REL);
	check_rel("20/40 d_min", dmin, 425e-6, REL);
	assert_int_equal(units_parse_mesh(" 40 / 70 ", &dmin, &dmax, err,
	    sizeof err), 0);
	check_rel("40/70 d_max", dmax, 425e-6, REL);
	check_rel("40/70 d_min", dmin, 212e-6, REL);
	for (size_t i = 0; i + 1 < sizeof mesh / sizeof mesh[0]; i++) {
		snprintf(text, sizeof text, "%d/%d", mesh[i], mesh[i + 1]);
		assert_int_equal(units_parse_mesh(text, &dmin, &dmax, err,
		    sizeof err), 0);
		check_rel(text, dmax, um[i] * 1e-6, REL);
		check_rel(text, dmin, um[i + 1] * 1e-6, REL);
	}
	/* A single sieve: from two sieves coarser to two finer (sqrt 2 each
	 * side): 100 mesh is 70/140. */
	assert_int_equal(units_parse_mesh("100 mesh", &dmin, &dmax, err, sizeof err), 0);
	check_rel("100 mesh d_max", dmax, 212e-6, REL);
	check_rel("100 mesh d_min", dmin, 106e-6, REL);
	assert_int_equal(units_parse_mesh(" 40  Mesh ", &dmin, &dmax, err, sizeof err), 0);
	check_rel("40 mesh d_max", dmax, 600e-6, REL);
	check_rel("40 mesh d_min", dmin, 300e-6, REL);
	for (size_t i = 2; i + 2 < sizeof mesh / sizeof mesh[0]; i++) {
		snprintf(text, sizeof text, "%d mesh", mesh[i]);
		assert_int_equal(units_parse_mesh(text, &dmin, &dmax, err, sizeof err), 0);
		check_rel(text, dmax, um[i - 2] * 1e-6, REL);
		check_rel(text, dmin, um[i + 2] * 1e-6, REL);
		/* nominal: the range is centred on sieve N within 3 % */
		check_rel(text, sqrt(dmin * dmax), um[i] * 1e-6, 0.03);
	}
}

static void
test_to_and_format(void **state)
{
	char buf[64];
	double v;

	(void)state;
	assert_int_equal(units_to(27e6, UNITS_PRESSURE, "MPa", &v), 0);
	check_rel("27e6 Pa in MPa", v, 27.0, REL);
	assert_int_equal(units_to(299.81666666666666, UNITS_TEMPERATURE, "F",
	    &v), 0);
	check_rel("K in F", v, 80.0, REL);
	assert_int_equal(units_to(299.15, UNITS_TEMPERATURE,
	    "\xc2\xb0" "C", &v), 0);
	check_rel("K in degree C", v, 26.0, REL);
	assert_int_equal(units_to(3.008142e-16, UNITS_CONDUCTIVITY, "mD.ft",
	    &v), 0);
	check_rel("mD.ft", v, 1.0, 1e-6);    /* 3.008142e-16 is rounded */

	assert_int_equal(units_format(27e6, UNITS_PRESSURE, "MPa", 6, buf,
	    sizeof buf), 6);
	assert_string_equal(buf, "27 MPa");
	units_format(200e-6 / 60.0, UNITS_FLOW, "mL/min", 6, buf, sizeof buf);
	assert_string_equal(buf, "200 mL/min");
	units_format(299.15, UNITS_TEMPERATURE, "C", 4, buf, sizeof buf);
	assert_string_equal(buf, "26 C");
	units_format(0.1, UNITS_NONE, "", 3, buf, sizeof buf);
	assert_string_equal(buf, "0.1");
	units_format(1e-3, UNITS_VISCOSITY, "cP", 17, buf, sizeof buf);
	assert_string_equal(buf, "1 cP");
	/* snprintf semantics: the length it wanted, output cut and ended */
	assert_int_equal(units_format(27e6, UNITS_PRESSURE, "MPa", 6, buf, 4),
	    6);
	assert_string_equal(buf, "27 ");
}

/* parse(format(x)) gives x back for every spelling of every good case. */
static void
test_round_trip(void **state)
{
	static const struct { enum units_dim dim; const char *unit; } u[] = {
		{ UNITS_PRESSURE, "psi" }, { UNITS_PRESSURE, "kPa" },
		{ UNITS_FLOW, "mL/min" }, { UNITS_FLOW, "bbl/min" },
		{ UNITS_VISCOSITY, "cP" }, { UNITS_TEMPERATURE, "F" },
		{ UNITS_TEMPERATURE, "C" }, { UNITS_TIME, "h" },
		{ UNITS_LENGTH, "in" }, { UNITS_AREAL_MASS, "lb/ft2" },
		{ UNITS_FRACTION, "ppm" }, { UNITS_STRESS_RATE, "psi/min" },
		{ UNITS_DENSITY, "lb/ft3" }, { UNITS_PERMEABILITY, "mD" },
		{ UNITS_ROTATION, "rpm" }, { UNITS_CONDUCTIVITY, "mD.ft" },
		{ UNITS_CONDUCTIVITY, "um2.cm" }, { UNITS_INV_PRESSURE, "1/psi" },
		{ UNITS_NONE, "%" }, { UNITS_LENGTH, "\xc2\xb5m" },
	};
	static const double x[] = { 1.0, 3.3333333333333333e-6, 299.15,
	    1e-13, 27e6, 0.1234567890123 };
	char buf[64], err[FR_ERRLEN], what[128];

	(void)state;
	for (size_t i = 0; i < sizeof u / sizeof u[0]; i++) {
		for (size_t j = 0; j < sizeof x / sizeof x[0]; j++) {
			double back = NAN;
			if (u[i].dim == UNITS_TEMPERATURE && x[j] < 200.0)
				continue;       /* not a temperature */
			assert_true(units_format(x[j], u[i].dim, u[i].unit, 17,
			    buf, sizeof buf) > 0);
			snprintf(what, sizeof what, "round trip '%s'", buf);
			if (units_parse(buf, u[i].dim, &back, err,
			    sizeof err) != 0)
				fail_msg("%s: %s", what, err);
			check_rel(what, back, x[j], 1e-15);
		}
	}
}

struct bad {
	const char    *text;
	enum units_dim dim;
	int            rc;
	const char    *msg;    /* must occur in the message */
};

static const struct bad bads[] = {
	{ "2.7.1 MPa", UNITS_PRESSURE, FR_EPARSE, "malformed number in "
	    "'2.7.1 MPa' (expected <number> <unit>, e.g. 27 MPa)" },
	{ "abc MPa", UNITS_PRESSURE, FR_EPARSE, "malformed number in 'abc MPa'" },
	{ "", UNITS_PRESSURE, FR_EPARSE, "malformed number in ''" },
	{ "   ", UNITS_TIME, FR_EPARSE, "malformed number in ''" },
	{ "MPa", UNITS_PRESSURE, FR_EPARSE, "malformed number in 'MPa'" },
	{ "1e999 Pa", UNITS_PRESSURE, FR_EPARSE, "malformed number in '1e999 Pa'" },
	{ "nan Pa", UNITS_PRESSURE, FR_EPARSE, "malformed number in 'nan Pa'" },
	{ "inf Pa", UNITS_PRESSURE, FR_EPARSE, "malformed number in 'inf Pa'" },
	{ "-inf C", UNITS_TEMPERATURE, FR_EPARSE, "malformed number" },
	{ "3e MPa", UNITS_PRESSURE, FR_EPARSE, "malformed number in '3e MPa'" },
	{ "1e308 GPa", UNITS_PRESSURE, FR_EPARSE, "'1e308 GPa' is too large" },
	{ "2 kPa/h", UNITS_FLOW, FR_EUNIT, "unknown unit 'kPa/h' for a flow "
	    "rate (expected m3/s, mL/min, mL/s, mL/h, L/min, L/h, cm3/min, "
	    "cc/min, gal/min, bbl/min)" },
	{ "27 MPa", UNITS_FLOW, FR_EUNIT, "unit 'MPa' is for a pressure, not "
	    "a flow rate (expected m3/s, mL/min" },
	{ "27 mpa", UNITS_PRESSURE, FR_EUNIT, "unknown unit 'mpa' for a "
	    "pressure (expected Pa, kPa, MPa, GPa, bar, mbar, atm, psi, ksi)" },
	{ "1 MPa.s", UNITS_VISCOSITY, FR_EUNIT, "unknown unit 'MPa.s' for a "
	    "viscosity" },
	{ "27 MPa extra", UNITS_PRESSURE, FR_EUNIT, "unknown unit 'MPa extra'" },
	{ "5 kg/m3", UNITS_AREAL_MASS, FR_EUNIT, "unit 'kg/m3' is for a "
	    "density, not an areal mass" },
	{ "27", UNITS_PRESSURE, FR_EUNIT, "missing unit in '27' for a "
	    "pressure (expected <number> <unit>, e.g. 27 MPa; units: Pa, kPa" },
	{ "0.04", UNITS_FRACTION, FR_EUNIT, "missing unit in '0.04' for a "
	    "mass fraction" },
	{ "0.5 m", UNITS_NONE, FR_EUNIT, "unit 'm' is for a length, not a "
	    "dimensionless number (expected no unit, %)" },
	{ "-300 C", UNITS_TEMPERATURE, FR_ERANGE, "'-300 C' is below "
	    "absolute zero" },
	{ "-1 K", UNITS_TEMPERATURE, FR_ERANGE, "below absolute zero" },
	{ "-500 F", UNITS_TEMPERATURE, FR_ERANGE, "below absolute zero" },
};

static void
test_parse_errors(void **state)
{
	char err[FR_ERRLEN];

	(void)state;
	for (size_t i = 0; i < sizeof bads / sizeof bads[0]; i++) {
		double si = 42.0;
		int rc;

		err[0] = '\0';
		rc = units_parse(bads[i].text, bads[i].dim, &si, err,
		    sizeof err);
		if (rc != bads[i].rc || strstr(err, bads[i].msg) == NULL)
			fail_msg("'%s': rc %d (want %d), message \"%s\" lacks "
			    "\"%s\"", bads[i].text, rc, bads[i].rc, err,
			    bads[i].msg);
		assert_true(si == 42.0);        /* untouched on error */
	}
}

static void
test_mesh_errors(void **state)
{
	static const struct { const char *text; int rc; const char *msg; } b[] = {
		{ "100", FR_EPARSE, "malformed sieve designation '100' "
		    "(expected A/B in US mesh numbers, e.g. 20/40, or N mesh, e.g. 100 mesh)" },
		{ "100 meshes", FR_EPARSE, "malformed sieve designation" },
		{ "mesh", FR_EPARSE, "malformed sieve designation" },
		{ "101 mesh", FR_EUNIT, "unknown US mesh number 101 in '101 mesh'" },
		{ "4 mesh", FR_ERANGE, "no standard sieves two steps either side of 4 mesh (expected 6..450 mesh, or A/B)" },
		{ "635 mesh", FR_ERANGE, "no standard sieves two steps either side" },
		{ "20-40", FR_EPARSE, "malformed sieve designation '20-40'" },
		{ "20/40/70", FR_EPARSE, "malformed sieve designation" },
		{ "a/b", FR_EPARSE, "malformed sieve designation" },
		{ "", FR_EPARSE, "malformed sieve designation" },
		{ "12345/40", FR_EPARSE, "malformed sieve designation" },
		{ "40/20", FR_EPARSE, "must name the coarser sieve first" },
		{ "40/40", FR_EPARSE, "must name the coarser sieve first" },
		{ "19/40", FR_EUNIT, "unknown US mesh number 19 in '19/40'" },
		{ "20/41", FR_EUNIT, "unknown US mesh number 41 in '20/41'" },
	};
	char err[FR_ERRLEN];
	double dmin = 1.0, dmax = 1.0;

	(void)state;
	for (size_t i = 0; i < sizeof b / sizeof b[0]; i++) {
		int rc = units_parse_mesh(b[i].text, &dmin, &dmax, err,
		    sizeof err);
		if (rc != b[i].rc || strstr(err, b[i].msg) == NULL)
			fail_msg("'%s': rc %d, \"%s\"", b[i].text, rc, err);
	}
	assert_true(dmin == 1.0 && dmax == 1.0);
}

static void
test_api_errors(void **state)
{
	char err[FR_ERRLEN], small[12], buf[32];
	double v;

	(void)state;
	assert_int_equal(units_parse(NULL, UNITS_TIME, &v, err, sizeof err),
	    FR_EINVAL);
	assert_int_equal(units_parse("1 s", UNITS_TIME, NULL, err, sizeof err),
	    FR_EINVAL);
	assert_int_equal(units_parse("1 s", UNITS__COUNT, &v, err, sizeof err),
	    FR_EINVAL);
	assert_int_equal(units_parse_mesh(NULL, &v, &v, err, sizeof err),
	    FR_EINVAL);
	/* NULL err is allowed; a short one is cut and terminated */
	assert_int_equal(units_parse("x", UNITS_TIME, &v, NULL, 0), FR_EPARSE);
	assert_int_equal(units_parse("x", UNITS_TIME, &v, small, sizeof small),
	    FR_EPARSE);
	assert_int_equal(strlen(small), sizeof small - 1);
	assert_int_equal(units_to(1.0, UNITS_FLOW, "MPa", &v), FR_EUNIT);
	assert_int_equal(units_to(1.0, UNITS_FLOW, NULL, &v), FR_EUNIT);
	assert_int_equal(units_to(1.0, UNITS_FLOW, "m3/s", NULL), FR_EINVAL);
	assert_int_equal(units_format(1.0, UNITS_TIME, "parsec", 6, buf,
	    sizeof buf), FR_EUNIT);
	assert_string_equal(units_dim_name(UNITS_FLOW), "flow rate");
	assert_string_equal(units_dim_name(UNITS_PRESSURE), "pressure");
	assert_string_equal(units_dim_name(UNITS__COUNT), "quantity");
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_parse_good),
		cmocka_unit_test(test_mesh),
		cmocka_unit_test(test_to_and_format),
		cmocka_unit_test(test_round_trip),
		cmocka_unit_test(test_parse_errors),
		cmocka_unit_test(test_mesh_errors),
		cmocka_unit_test(test_api_errors),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
