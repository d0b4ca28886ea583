/* units.h -- parse and format physical quantities; SI inside.
 *
 * Everything above sim/ holds quantities in SI (Pa, m^3/s, Pa.s, K, s, m,
 * kg/m^2, kg/kg, ...).  Text with units enters and leaves only through this
 * module.  A quantity is "<number> <unit>", the space optional: "27 MPa",
 * "3000 psi", "200 mL/min", "1 mPa.s", "1 cP", "26 C", "80 F", "1 h",
 * "10 min", "5 kg/m2", "2 lb/ft2", "10 %".  Sieve sizes are "20/40"
 * (units_parse_mesh).
 *
 * Each dimension has a fixed list of accepted unit spellings (see units.c).
 * Units are case-sensitive where SI needs it (mPa vs MPa) and otherwise
 * spelled as a lab writes them: "m3/s" and "m^3/s", "mPa.s" and "mPa*s",
 * "degC", "C" and the UTF-8 degree sign.  A bare number with no unit is an
 * error for every dimension except UNITS_NONE, so that nothing is ever read
 * in a silently assumed unit.
 *
 * Errors: units_parse writes a one-line message into err (at most errlen bytes,
 * always NUL-terminated) naming the offending text and what was expected,
 * e.g.  "unknown unit 'kPa/h' for a flow rate (expected m3/s, mL/min, L/min,
 * L/h, bbl/min, gal/min, ...)", and returns FR_EUNIT or FR_EPARSE.  It does
 * not know the file or key; the caller prefixes those.
 *
 * This module is pure: no allocation, no global state, thread-safe. */
#ifndef FR_UNITS_H
#define FR_UNITS_H

#include <stddef.h>

enum units_dim {
	UNITS_NONE = 0,     /* dimensionless; a bare number, or "%" (x0.01) */
	UNITS_PRESSURE,     /* Pa:     Pa kPa MPa GPa bar mbar atm psi ksi */
	UNITS_FLOW,         /* m^3/s:  m3/s mL/min mL/s L/min L/h cm3/min cc/min gal/min bbl/min */
	UNITS_VISCOSITY,    /* Pa.s:   Pa.s mPa.s cP P */
	UNITS_TEMPERATURE,  /* K:      K C degC F degF (absolute temperatures) */
	UNITS_TIME,         /* s:      s ms min h d */
	UNITS_LENGTH,       /* m:      m cm mm um (and "µm") nm in ft */
	UNITS_AREAL_MASS,   /* kg/m^2: kg/m2 g/cm2 lb/ft2 */
	UNITS_FRACTION,     /* kg/kg:  %  wt%  ppm  kg/kg  (a bare number is an error) */
	UNITS_STRESS_RATE,  /* Pa/s:   Pa/s kPa/s MPa/s MPa/min psi/min psi/s */
	UNITS_DENSITY,      /* kg/m^3: kg/m3 g/cm3 g/L g/mL lb/ft3 */
	UNITS_INV_LENGTH,   /* 1/m:    1/m m-1 1/cm cm-1 */
	UNITS_SPEC_VOLUME,  /* m^3/kg: m3/kg L/g (the damage coefficient, "(g/L)^-1" == L/g) */
	UNITS_PERMEABILITY, /* m^2:    m2 D mD um2 */
	UNITS_ROTATION,     /* rev/s:  rev/s Hz rpm */
	UNITS_VOLUME,       /* m^3:    m3 L mL cm3 */
	UNITS_FORCE_PER_LENGTH, /* N/m: N/m mN/m */
	UNITS_MASS,         /* kg:     kg g mg */
	UNITS_INV_PRESSURE, /* 1/Pa:   1/Pa 1/MPa MPa-1 1/psi */
	UNITS_CONDUCTIVITY, /* m^3:    m3 mD.ft D.m um2.cm (report-side; parse for completeness) */
	UNITS_SPEC_RESISTANCE, /* m/kg: m/kg (filter-cake specific resistance) */
	UNITS__COUNT
};

/* A short noun for a dimension, for messages: "pressure", "flow rate". */
const char *units_dim_name(enum units_dim dim);

/* Parse text as a quantity of dimension dim; on success store the SI value
 * in *si and return 0.  Leading/trailing blanks are ignored.  Returns
 * FR_EPARSE for a malformed or missing number (also for NaN, inf, and values
 * that overflow a double), FR_EUNIT for a unit that is unknown or belongs to
 * another dimension, FR_EINVAL for NULL arguments. */
int units_parse(const char *text, enum units_dim dim, double *si,
		char *err, size_t errlen);

/* Convert an SI value of dimension dim to the named unit (one of the
 * spellings accepted by units_parse for that dimension).  Returns 0, or
 * FR_EUNIT if the unit is not one of dim's. */
int units_to(double si, enum units_dim dim, const char *unit, double *out);

/* Format si in the named unit with `sig` significant digits (1..17), as
 * "<number> <unit>" ("27 MPa", "200 mL/min").  Returns the length written
 * (snprintf semantics: output truncated to n-1 bytes, always terminated) or
 * FR_EUNIT for a unit not of dim. */
int units_format(double si, enum units_dim dim, const char *unit, int sig,
		 char *buf, size_t n);

/* Parse a sieve designation "A/B" (US mesh numbers, A < B: "20/40",
 * "30/50", "40/70") into the opening sizes in metres: *d_max is the opening
 * of sieve A (the grains pass it), *d_min that of sieve B (the grains are
 * retained on it).  20/40 gives 850e-6 and 425e-6.  A single sieve "N mesh"
 * ("100 mesh", slickwater sands) is the nominal range from the ASTM E11
 * sieve two steps coarser to the one two steps finer (openings step by
 * 2^(1/4): a factor sqrt(2) either side), so "100 mesh" is 70/140, 212e-6
 * and 106e-6; N must have two sieves either side in the table (6..450);
 * else FR_ERANGE.  A bare "100" is malformed.
 * Mesh numbers outside the ASTM E11 table are FR_EUNIT; malformed text is
 * FR_EPARSE. */
int units_parse_mesh(const char *text, double *d_min, double *d_max,
		     char *err, size_t errlen);

#endif
