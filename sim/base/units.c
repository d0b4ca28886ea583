/* units.c -- parse and format physical quantities; SI inside.
 *
 * One table lists every accepted spelling with its dimension and its exact
 * conversion to SI, si = (v + pre) * scale + post (pre and post are only
 * non-zero for the temperature scales).  Before a unit is looked up its
 * spelling is normalised, so that the table holds one spelling where a lab
 * writes several: '^' is dropped ("m^3/s" -> "m3/s"), '*' and the UTF-8
 * middle dot become '.', the UTF-8 micro sign and Greek mu become 'u', and
 * the UTF-8 degree sign becomes "deg" ("°C" -> "degC"). */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include "err.h"
#include "units.h"

#define PSI      6894.757293168          /* Pa, 1 lbf/in^2 exactly */
#define LB       0.45359237              /* kg */
#define FT       0.3048                  /* m */
#define USGAL    3.785411784e-3          /* m^3 */
#define BBL      0.158987294928          /* m^3, 42 US gal */
#define DARCY    9.869233e-13            /* m^2 */
#define UNIT_MAX 64                      /* longest unit text accepted */
#define NUM_MAX  64                      /* longest number text accepted */

struct unit {
	const char    *name;    /* normalised spelling */
	enum units_dim dim;
	double         pre;     /* added before scaling (F: -32) */
	double         scale;
	double         post;    /* added after scaling (C, F: 273.15) */
	int            shown;   /* listed in "expected ..." messages */
};

#define U(n, d, s)      { n, d, 0.0, s, 0.0, 1 }
#define ALIAS(n, d, s)  { n, d, 0.0, s, 0.0, 0 }

static const struct unit table[] = {
	U("", UNITS_NONE, 1.0),
	U("%", UNITS_NONE, 0.01),

	U("Pa", UNITS_PRESSURE, 1.0),
	U("kPa", UNITS_PRESSURE, 1e3),
	U("MPa", UNITS_PRESSURE, 1e6),
	U("GPa", UNITS_PRESSURE, 1e9),
	U("bar", UNITS_PRESSURE, 1e5),
	U("mbar", UNITS_PRESSURE, 1e2),
	U("atm", UNITS_PRESSURE, 101325.0),
	U("psi", UNITS_PRESSURE, PSI),
	U("ksi", UNITS_PRESSURE, PSI * 1e3),

	U("m3/s", UNITS_FLOW, 1.0),
	U("mL/min", UNITS_FLOW, 1e-6 / 60.0),
	ALIAS("ml/min", UNITS_FLOW, 1e-6 / 60.0),
	U("mL/s", UNITS_FLOW, 1e-6),
	ALIAS("ml/s", UNITS_FLOW, 1e-6),
	U("mL/h", UNITS_FLOW, 1e-6 / 3600.0),
	ALIAS("ml/h", UNITS_FLOW, 1e-6 / 3600.0),
	U("L/min", UNITS_FLOW, 1e-3 / 60.0),
	ALIAS("l/min", UNITS_FLOW, 1e-3 / 60.0),
	U("L/h", UNITS_FLOW, 1e-3 / 3600.0),
	ALIAS("l/h", UNITS_FLOW, 1e-3 / 3600.0),
	U("cm3/min", UNITS_FLOW, 1e-6 / 60.0),
	U("cc/min", UNITS_FLOW, 1e-6 / 60.0),
	U("gal/min", UNITS_FLOW, USGAL / 60.0),
	U("bbl/min", UNITS_FLOW, BBL / 60.0),

	U("Pa.s", UNITS_VISCOSITY, 1.0),
	U("mPa.s", UNITS_VISCOSITY, 1e-3),
	U("cP", UNITS_VISCOSITY, 1e-3),
	ALIAS("cp", UNITS_VISCOSITY, 1e-3),
	U("P", UNITS_VISCOSITY, 0.1),

	U("K", UNITS_TEMPERATURE, 1.0),
	{ "C", UNITS_TEMPERATURE, 0.0, 1.0, 273.15, 1 },
	{ "degC", UNITS_TEMPERATURE, 0.0, 1.0, 273.15, 1 },
	{ "F", UNITS_TEMPERATURE, -32.0, 5.0 / 9.0, 273.15, 1 },
	{ "degF", UNITS_TEMPERATURE, -32.0, 5.0 / 9.0, 273.15, 1 },

	U("s", UNITS_TIME, 1.0),
	U("ms", UNITS_TIME, 1e-3),
	U("min", UNITS_TIME, 60.0),
	U("h", UNITS_TIME, 3600.0),
	U("d", UNITS_TIME, 86400.0),

	U("m", UNITS_LENGTH, 1.0),
	U("cm", UNITS_LENGTH, 1e-2),
	U("mm", UNITS_LENGTH, 1e-3),
	U("um", UNITS_LENGTH, 1e-6),
	U("nm", UNITS_LENGTH, 1e-9),
	U("in", UNITS_LENGTH, 0.0254),
	U("ft", UNITS_LENGTH, FT),

	U("kg/m2", UNITS_AREAL_MASS, 1.0),
	U("g/cm2", UNITS_AREAL_MASS, 10.0),
	U("lb/ft2", UNITS_AREAL_MASS, LB / (FT * FT)),

	U("%", UNITS_FRACTION, 0.01),
	U("wt%", UNITS_FRACTION, 0.01),
	U("ppm", UNITS_FRACTION, 1e-6),
	U("kg/kg", UNITS_FRACTION, 1.0),

	U("Pa/s", UNITS_STRESS_RATE, 1.0),
	U("kPa/s", UNITS_STRESS_RATE, 1e3),
	U("kPa/min", UNITS_STRESS_RATE, 1e3 / 60.0),
	U("MPa/s", UNITS_STRESS_RATE, 1e6),
	U("MPa/min", UNITS_STRESS_RATE, 1e6 / 60.0),
	U("MPa/h", UNITS_STRESS_RATE, 1e6 / 3600.0),
	U("psi/s", UNITS_STRESS_RATE, PSI),
	U("psi/min", UNITS_STRESS_RATE, PSI / 60.0),

	U("kg/m3", UNITS_DENSITY, 1.0),
	U("g/cm3", UNITS_DENSITY, 1e3),
	U("g/L", UNITS_DENSITY, 1.0),
	ALIAS("g/l", UNITS_DENSITY, 1.0),
	U("g/mL", UNITS_DENSITY, 1e3),
	ALIAS("g/ml", UNITS_DENSITY, 1e3),
	U("kg/L", UNITS_DENSITY, 1e3),
	U("lb/ft3", UNITS_DENSITY, LB / (FT * FT * FT)),

	U("1/m", UNITS_INV_LENGTH, 1.0),
	U("m-1", UNITS_INV_LENGTH, 1.0),
	U("1/cm", UNITS_INV_LENGTH, 1e2),
	U("cm-1", UNITS_INV_LENGTH, 1e2),
	U("1/mm", UNITS_INV_LENGTH, 1e3),
	U("mm-1", UNITS_INV_LENGTH, 1e3),

	U("m3/kg", UNITS_SPEC_VOLUME, 1.0),
	U("L/g", UNITS_SPEC_VOLUME, 1.0),
	ALIAS("l/g", UNITS_SPEC_VOLUME, 1.0),
	U("(g/L)-1", UNITS_SPEC_VOLUME, 1.0),
	U("mL/g", UNITS_SPEC_VOLUME, 1e-3),

	U("m2", UNITS_PERMEABILITY, 1.0),
	U("D", UNITS_PERMEABILITY, DARCY),
	U("mD", UNITS_PERMEABILITY, DARCY * 1e-3),
	ALIAS("md", UNITS_PERMEABILITY, DARCY * 1e-3),
	U("um2", UNITS_PERMEABILITY, 1e-12),

	U("rev/s", UNITS_ROTATION, 1.0),
	U("Hz", UNITS_ROTATION, 1.0),
	U("rpm", UNITS_ROTATION, 1.0 / 60.0),
	ALIAS("rev/min", UNITS_ROTATION, 1.0 / 60.0),

	U("m3", UNITS_VOLUME, 1.0),
	U("L", UNITS_VOLUME, 1e-3),
	ALIAS("l", UNITS_VOLUME, 1e-3),
	U("mL", UNITS_VOLUME, 1e-6),
	ALIAS("ml", UNITS_VOLUME, 1e-6),
	U("cm3", UNITS_VOLUME, 1e-6),
	ALIAS("cc", UNITS_VOLUME, 1e-6),

	U("N/m", UNITS_FORCE_PER_LENGTH, 1.0),
	U("mN/m", UNITS_FORCE_PER_LENGTH, 1e-3),

	U("kg", UNITS_MASS, 1.0),
	U("g", UNITS_MASS, 1e-3),
	U("mg", UNITS_MASS, 1e-6),
	U("lb", UNITS_MASS, LB),

	U("1/Pa", UNITS_INV_PRESSURE, 1.0),
	U("Pa-1", UNITS_INV_PRESSURE, 1.0),
	U("1/kPa", UNITS_INV_PRESSURE, 1e-3),
	U("1/MPa", UNITS_INV_PRESSURE, 1e-6),
	U("MPa-1", UNITS_INV_PRESSURE, 1e-6),
	U("1/psi", UNITS_INV_PRESSURE, 1.0 / PSI),

	U("m3", UNITS_CONDUCTIVITY, 1.0),
	U("mD.ft", UNITS_CONDUCTIVITY, DARCY * 1e-3 * FT),
	ALIAS("md.ft", UNITS_CONDUCTIVITY, DARCY * 1e-3 * FT),
	U("D.m", UNITS_CONDUCTIVITY, DARCY),
	U("um2.cm", UNITS_CONDUCTIVITY, 1e-14),

	U("m/kg", UNITS_SPEC_RESISTANCE, 1.0),
};

#define NUNITS (sizeof table / sizeof table[0])

struct dim_info {
	const char *name;
	const char *article;
	const char *example;    /* a good value, for "malformed number" */
};

static const struct dim_info dims[UNITS__COUNT] = {
	[UNITS_NONE]             = { "dimensionless number", "a", "0.5" },
	[UNITS_PRESSURE]         = { "pressure", "a", "27 MPa" },
	[UNITS_FLOW]             = { "flow rate", "a", "200 mL/min" },
	[UNITS_VISCOSITY]        = { "viscosity", "a", "1 mPa.s" },
	[UNITS_TEMPERATURE]      = { "temperature", "a", "26 C" },
	[UNITS_TIME]             = { "time", "a", "30 min" },
	[UNITS_LENGTH]           = { "length", "a", "0.4 cm" },
	[UNITS_AREAL_MASS]       = { "areal mass", "an", "5 kg/m2" },
	[UNITS_FRACTION]         = { "mass fraction", "a", "4 %" },
	[UNITS_STRESS_RATE]      = { "stress rate", "a", "0.7 MPa/min" },
	[UNITS_DENSITY]          = { "density", "a", "1010 kg/m3" },
	[UNITS_INV_LENGTH]       = { "inverse length", "an", "10 1/m" },
	[UNITS_SPEC_VOLUME]      = { "specific volume", "a", "0.02 L/g" },
	[UNITS_PERMEABILITY]     = { "permeability", "a", "100 D" },
	[UNITS_ROTATION]         = { "rotation rate", "a", "300 rpm" },
	[UNITS_VOLUME]           = { "volume", "a", "500 mL" },
	[UNITS_FORCE_PER_LENGTH] = { "force per length", "a", "72 mN/m" },
	[UNITS_MASS]             = { "mass", "a", "50 g" },
	[UNITS_INV_PRESSURE]     = { "inverse pressure", "an", "1e-4 1/MPa" },
	[UNITS_CONDUCTIVITY]     = { "fracture conductivity", "a", "3000 mD.ft" },
	[UNITS_SPEC_RESISTANCE]  = { "specific resistance", "a", "1e11 m/kg" },
};

/* ASTM E11 sieve openings, micrometres, by US mesh number. */
static const struct { int mesh; int um; } sieves[] = {
	{ 4, 4750 }, { 5, 4000 }, { 6, 3350 }, { 7, 2800 }, { 8, 2360 },
	{ 10, 2000 }, { 12, 1700 }, { 14, 1400 }, { 16, 1180 }, { 18, 1000 },
	{ 20, 850 }, { 25, 710 }, { 30, 600 }, { 35, 500 }, { 40, 425 },
	{ 45, 355 }, { 50, 300 }, { 60, 250 }, { 70, 212 }, { 80, 180 },
	{ 100, 150 }, { 120, 125 }, { 140, 106 }, { 170, 90 }, { 200, 75 },
	{ 230, 63 }, { 270, 53 }, { 325, 45 }, { 400, 38 }, { 450, 32 },
	{ 500, 25 }, { 635, 20 },
};

#define NSIEVES (sizeof sieves / sizeof sieves[0])

__attribute__((format(printf, 3, 4)))
static void
seterr(char *err, size_t errlen, const char *fmt, ...)
{
	va_list ap;

	if (err == NULL || errlen == 0)
		return;
	va_start(ap, fmt);
	vsnprintf(err, errlen, fmt, ap);
	va_end(ap);
}

static int
is_blank(char c)
{
	return c == ' ' || c == '\t' || c == '\r' || c == '\n' ||
	    c == '\f' || c == '\v';
}

/* Copy the unit text [s, s+len) to out in normalised form (see the top of
 * this file).  Returns -1 if it does not fit. */
static int
normalise(const char *s, size_t len, char *out, size_t n)
{
	size_t o = 0;

	for (size_t i = 0; i < len; i++) {
		const char *rep = NULL;
		char one[2] = { s[i], '\0' };
		size_t skip = 0;
		unsigned char c = (unsigned char)s[i];
		unsigned char c1 = i + 1 < len ? (unsigned char)s[i + 1] : 0;

		if (c == '^')
			rep = "";
		else if (c == '*')
			rep = ".";
		else if (c == 0xC2 && c1 == 0xB7)        /* U+00B7 middle dot */
			rep = ".", skip = 1;
		else if (c == 0xC2 && c1 == 0xB5)        /* U+00B5 micro sign */
			rep = "u", skip = 1;
		else if (c == 0xCE && c1 == 0xBC)        /* U+03BC Greek mu */
			rep = "u", skip = 1;
		else if (c == 0xC2 && c1 == 0xB0)        /* U+00B0 degree sign */
			rep = "deg", skip = 1;
		else
			rep = one;
		i += skip;
		size_t r = strlen(rep);
		if (o + r >= n)
			return -1;
		memcpy(out + o, rep, r);
		o += r;
	}
	out[o] = '\0';
	return 0;
}

/* The entry for the unit text [unit, unit+len) of dim, or NULL. */
static const struct unit *
lookup(enum units_dim dim, const char *unit, size_t len)
{
	char norm[UNIT_MAX];

	if (unit == NULL || normalise(unit, len, norm, sizeof norm) < 0)
		return NULL;
	for (size_t i = 0; i < NUNITS; i++)
		if (table[i].dim == dim && strcmp(table[i].name, norm) == 0)
			return &table[i];
	return NULL;
}

/* "m3/s, mL/min, ..." for dim, into buf. */
static void
expected_list(enum units_dim dim, char *buf, size_t n)
{
	size_t o = 0;

	buf[0] = '\0';
	for (size_t i = 0; i < NUNITS && o < n; i++) {
		if (table[i].dim != dim || !table[i].shown)
			continue;
		const char *name = table[i].name[0] ? table[i].name : "no unit";
		int w = snprintf(buf + o, n - o, "%s%s", o ? ", " : "", name);
		if (w < 0)
			break;
		o += (size_t)w;
	}
}

static int
valid_dim(enum units_dim dim)
{
	return (int)dim >= 0 && dim < UNITS__COUNT;
}

const char *
units_dim_name(enum units_dim dim)
{
	return valid_dim(dim) ? dims[dim].name : "quantity";
}

/* A unit unknown for dim: say whether it belongs to another dimension. */
static int
unit_error(const char *text, size_t tlen, const char *unit, size_t ulen,
	   enum units_dim dim, char *err, size_t errlen)
{
	char norm[UNIT_MAX], list[256];
	const struct unit *other = NULL;

	expected_list(dim, list, sizeof list);
	if (ulen == 0) {
		seterr(err, errlen, "missing unit in '%.*s' for %s %s "
		    "(expected <number> <unit>, e.g. %s; units: %s)",
		    (int)tlen, text, dims[dim].article, dims[dim].name,
		    dims[dim].example, list);
		return FR_EUNIT;
	}
	if (normalise(unit, ulen, norm, sizeof norm) == 0)
		for (size_t i = 0; i < NUNITS && other == NULL; i++)
			if (strcmp(table[i].name, norm) == 0 && table[i].name[0])
				other = &table[i];
	if (other != NULL)
		seterr(err, errlen, "unit '%.*s' is for %s %s, not %s %s "
		    "(expected %s)", (int)ulen, unit,
		    dims[other->dim].article, dims[other->dim].name,
		    dims[dim].article, dims[dim].name, list);
	else
		seterr(err, errlen, "unknown unit '%.*s' for %s %s (expected %s)",
		    (int)ulen, unit, dims[dim].article, dims[dim].name, list);
	return FR_EUNIT;
}

/* Read the number at the start of [s, end): the longest run of characters
 * that can belong to a decimal number must convert whole, so "2.7.1 MPa"
 * is a malformed number rather than 2.7 in the unknown unit ".1 MPa". */
static int
read_number(const char *s, const char *end, double *v, const char **rest)
{
	char buf[NUM_MAX];
	size_t n = 0;
	char *stop;

	while (s + n < end && s[n] != '\0' &&
	    strchr("0123456789.eE+-", s[n]) != NULL)
		n++;
	if (n == 0 || n >= sizeof buf)
		return FR_EPARSE;
	memcpy(buf, s, n);
	buf[n] = '\0';
	/* Overflow gives HUGE_VAL (caught by isfinite); underflow gives a
	 * value near zero, which is kept. */
	*v = strtod(buf, &stop);
	if (stop != buf + n || !isfinite(*v))
		return FR_EPARSE;
	*rest = s + n;
	return 0;
}

int
units_parse(const char *text, enum units_dim dim, double *si,
	    char *err, size_t errlen)
{
	const char *s, *end, *unit;
	const struct unit *u;
	double v, x;

	if (text == NULL || si == NULL || !valid_dim(dim)) {
		seterr(err, errlen, "units_parse: invalid argument");
		return FR_EINVAL;
	}
	s = text;
	while (is_blank(*s))
		s++;
	end = s + strlen(s);
	while (end > s && is_blank(end[-1]))
		end--;
	if (read_number(s, end, &v, &unit) < 0) {
		seterr(err, errlen, "malformed number in '%.*s' (expected "
		    "<number> <unit>, e.g. %s)", (int)(end - s), s,
		    dims[dim].example);
		return FR_EPARSE;
	}
	while (unit < end && is_blank(*unit))
		unit++;
	if (unit == end && dim != UNITS_NONE)
		return unit_error(s, (size_t)(end - s), unit, 0, dim, err,
		    errlen);
	u = lookup(dim, unit, (size_t)(end - unit));
	if (u == NULL)
		return unit_error(s, (size_t)(end - s), unit,
		    (size_t)(end - unit), dim, err, errlen);
	x = (v + u->pre) * u->scale + u->post;
	if (!isfinite(x)) {
		seterr(err, errlen, "'%.*s' is too large to hold "
		    "(expected a %s that fits a double)", (int)(end - s), s,
		    dims[dim].name);
		return FR_EPARSE;
	}
	if (dim == UNITS_TEMPERATURE && x < 0.0) {
		seterr(err, errlen, "'%.*s' is below absolute zero (%.6g K; "
		    "expected an absolute temperature, e.g. 26 C)",
		    (int)(end - s), s, x);
		return FR_ERANGE;
	}
	*si = x;
	return 0;
}

int
units_to(double si, enum units_dim dim, const char *unit, double *out)
{
	const struct unit *u;

	if (out == NULL)
		return FR_EINVAL;
	if (!valid_dim(dim) || unit == NULL ||
	    (u = lookup(dim, unit, strlen(unit))) == NULL)
		return FR_EUNIT;
	*out = (si - u->post) / u->scale - u->pre;
	return 0;
}

int
units_format(double si, enum units_dim dim, const char *unit, int sig,
	     char *buf, size_t n)
{
	double v;
	int w;

	if (buf == NULL && n > 0)
		return FR_EINVAL;
	if (units_to(si, dim, unit, &v) < 0)
		return FR_EUNIT;
	if (sig < 1)
		sig = 1;
	if (sig > 17)
		sig = 17;
	if (v == 0.0)
		v = 0.0;        /* no "-0" */
	w = snprintf(buf, n, "%.*g%s%s", sig, v, unit[0] ? " " : "", unit);
	return w < 0 ? FR_EINVAL : w;
}

static int
sieve_um(int mesh)
{
	for (size_t i = 0; i < NSIEVES; i++)
		if (sieves[i].mesh == mesh)
			return sieves[i].um;
	return -1;
}

/* A mesh number: 1..4 decimal digits.  Returns the number or -1. */
static int
read_mesh(const char **sp)
{
	const char *s = *sp;
	int v = 0, n = 0;

	while (*s >= '0' && *s <= '9' && n < 5) {
		v = v * 10 + (*s - '0');
		s++;
		n++;
	}
	if (n == 0 || n > 4)
		return -1;
	*sp = s;
	return v;
}

static int
sieve_index(int mesh)
{
	for (size_t i = 0; i < NSIEVES; i++)
		if (sieves[i].mesh == mesh)
			return (int)i;
	return -1;
}

/* "N mesh" (case-insensitive "mesh", blanks around): the number, or -1. */
static int
single_sieve(const char *s)
{
	int n;

	while (is_blank(*s))
		s++;
	if ((n = read_mesh(&s)) < 0)
		return -1;
	while (is_blank(*s))
		s++;
	if (strncasecmp(s, "mesh", 4) != 0)
		return -1;
	for (s += 4; is_blank(*s); s++)
		;
	return *s == '\0' ? n : -1;
}

int
units_parse_mesh(const char *text, double *d_min, double *d_max,
		 char *err, size_t errlen)
{
	const char *s = text;
	int a, b, ua, ub;

	if (text == NULL || d_min == NULL || d_max == NULL) {
		seterr(err, errlen, "units_parse_mesh: invalid argument");
		return FR_EINVAL;
	}
	if ((a = single_sieve(text)) >= 0) {
		/* A single-sieve name ("100 mesh", common for slickwater sands)
		 * is a nominal size: the grains between the sieves two steps
		 * coarser and two steps finer in the ASTM E11 series, whose
		 * openings step by 2^(1/4), so a factor sqrt(2) either side of
		 * sieve N.  "100 mesh" is then 70/140 (212..106 um), the size
		 * range 100-mesh frac sand is sold as. */
		int i = sieve_index(a);
		if (i < 0) {
			seterr(err, errlen, "unknown US mesh number %d in '%s' "
			    "(expected ASTM E11 sieves 4..635, e.g. 100 mesh)", a, text);
			return FR_EUNIT;
		}
		if (i < 2 || (size_t)i + 2 >= NSIEVES) {
			seterr(err, errlen, "no standard sieves two steps "
			    "either side of %d mesh (expected %d..%d mesh, or A/B)",
			    a, sieves[2].mesh, sieves[NSIEVES - 3].mesh);
			return FR_ERANGE;
		}
		*d_max = sieves[i - 2].um * 1e-6;
		*d_min = sieves[i + 2].um * 1e-6;
		return 0;
	}
	while (is_blank(*s))
		s++;
	a = read_mesh(&s);
	while (is_blank(*s))
		s++;
	if (a < 0 || *s++ != '/')
		goto malformed;
	while (is_blank(*s))
		s++;
	b = read_mesh(&s);
	while (is_blank(*s))
		s++;
	if (b < 0 || *s != '\0')
		goto malformed;
	ua = sieve_um(a);
	ub = sieve_um(b);
	if (ua < 0 || ub < 0) {
		seterr(err, errlen, "unknown US mesh number %d in '%s' "
		    "(expected ASTM E11 sieves 4..635, e.g. 20/40, 30/50, "
		    "40/70)", ua < 0 ? a : b, text);
		return FR_EUNIT;
	}
	if (a >= b) {
		seterr(err, errlen, "sieve designation '%s' must name the "
		    "coarser sieve first, A < B (e.g. 20/40)", text);
		return FR_EPARSE;
	}
	*d_max = ua * 1e-6;
	*d_min = ub * 1e-6;
	return 0;
malformed:
	seterr(err, errlen, "malformed sieve designation '%s' (expected "
	    "A/B in US mesh numbers, e.g. 20/40, or N mesh, e.g. 100 mesh)", text);
	return FR_EPARSE;
}
