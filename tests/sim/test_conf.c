/* test_conf.c -- conf_load and conf_set on real INI files in a temporary
 * directory: a good file, every error with its exact "file:line:" message
 * and code, and what inih (Debian r55) does with the lines it treats
 * specially. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "conf.h"
#include "err.h"
#include "tc.h"

struct tconf {
	double   temperature;
	int      temp_auto;
	double   back_pressure;
	double   flow;
	double   ramp;
	char     name[16];
	char     mesh[8];
	double   d_min, d_max;
	long long count;
	uint64_t seed;
	int      verbose;
	int      fidelity;
	double   stage_stress[4];
	int      nstage;
};

static const char *const fidelities[] = { "auto", "analytic", "continuum",
	"cfd-dem", NULL };

#define O(f) offsetof(struct tconf, f)

static const struct conf_key keys[] = {
	{ .section = "conditions", .key = "temperature", .type = CONF_QTY_AUTO,
	  .dim = UNITS_TEMPERATURE, .offset = O(temperature),
	  .aux_offset = O(temp_auto), .min = 273.15, .max = 423.15 },
	{ .section = "conditions", .key = "back_pressure", .type = CONF_QTY,
	  .dim = UNITS_PRESSURE, .offset = O(back_pressure), .min = 0,
	  .max = 10e6 },
	{ .section = "conditions", .key = "flow", .type = CONF_QTY,
	  .dim = UNITS_FLOW, .offset = O(flow), .required = 1,
	  .min = 1e-6 / 60, .max = 500e-6 / 60 },
	{ .section = "conditions", .key = "ramp", .type = CONF_QTY,
	  .dim = UNITS_STRESS_RATE, .offset = O(ramp) },   /* 0/0: unbounded */
	{ .section = "sample", .key = "name", .type = CONF_STRING,
	  .offset = O(name), .size = sizeof ((struct tconf *)0)->name,
	  .min = NAN, .max = NAN },
	{ .section = "sample", .key = "proppant", .type = CONF_MESH,
	  .offset = O(mesh), .size = sizeof ((struct tconf *)0)->mesh,
	  .offset2 = O(d_min), .aux_offset = O(d_max), .required = 1,
	  .min = NAN, .max = NAN },
	{ .section = "run", .key = "count", .type = CONF_INT,
	  .offset = O(count), .min = 1, .max = 100 },
	{ .section = "run", .key = "seed", .type = CONF_UINT64,
	  .offset = O(seed), .min = NAN, .max = NAN },
	{ .section = "run", .key = "verbose", .type = CONF_BOOL,
	  .offset = O(verbose) },
	{ .section = "run", .key = "fidelity", .type = CONF_CHOICE,
	  .offset = O(fidelity), .choices = fidelities, .required = 1,
	  .expect = "auto, analytic, continuum or cfd-dem" },
};

#define NKEYS (sizeof keys / sizeof keys[0])

static char dir[64];
static char path[128];

static int
setup(void **state)
{
	(void)state;
	if (tc_tmpdir(dir, sizeof dir, "conf") < 0)
		return -1;
	snprintf(path, sizeof path, "%s/t.ini", dir);
	return 0;
}

static int
teardown(void **state)
{
	(void)state;
	return tc_rmtree(dir);
}

static void
write_bytes(const char *text, size_t len)
{
	FILE *f = fopen(path, "wb");

	assert_non_null(f);
	assert_int_equal(fwrite(text, 1, len, f), len);
	assert_int_equal(fclose(f), 0);
}

static void
defaults(struct tconf *c)
{
	memset(c, 0, sizeof *c);
	c->temperature = 299.15;
	c->back_pressure = 101325;
	c->ramp = 0.7e6 / 60;
	c->count = 5;
}

/* [stage N] sections: "stress" only. */
static int
stage_other(void *obj, const char *section, const char *key,
	    const char *value, char *err, size_t errlen)
{
	struct tconf *c = obj;
	int n;

	if (sscanf(section, "stage %d", &n) != 1 || n < 1 || n > 4)
		return 0;
	if (strcmp(key, "stress") != 0)
		return 0;
	if (strcmp(value, "boom") == 0) {
		snprintf(err, errlen, "the stage went boom");
		return FR_ESAFETY;
	}
	if (units_parse(value, UNITS_PRESSURE, &c->stage_stress[n - 1], err,
	    errlen) < 0)
		return FR_EUNIT;
	c->nstage++;
	return 1;
}

static const char good[] =
	"; a recipe\n"
	"# comments of both kinds\n"
	"[conditions]\n"
	"temperature = 80 F\n"
	"flow = 200 mL/min ; pump A\n"
	"back_pressure: 100 psi\n"
	"\n"
	"[sample]\n"
	"  name = pack-7\n"
	"proppant = 20/40\n"
	"  ; an indented comment\n"
	"[run]\n"
	"count = 12\n"
	"seed = 18446744073709551615\n"
	"verbose = Yes\n"
	"fidelity = continuum\n"
	"[stage 2]\n"
	"stress = 15 MPa\n";

static int
load(const char *text, struct tconf *c, char *err, size_t errlen)
{
	write_bytes(text, strlen(text));
	defaults(c);
	return conf_load(path, keys, NKEYS, c, stage_other, NULL, err, errlen);
}

static void
test_good(void **state)
{
	struct tconf c;
	char err[FR_ERRLEN] = "", *text = NULL;

	(void)state;
	write_bytes(good, strlen(good));
	defaults(&c);
	c.temp_auto = 1;
	assert_int_equal(conf_load(path, keys, NKEYS, &c, stage_other, &text,
	    err, sizeof err), 0);
	assert_string_equal(err, "");
	assert_true(fabs(c.temperature - 299.81666666666666) < 1e-9);
	assert_int_equal(c.temp_auto, 0);          /* a number clears auto */
	assert_true(fabs(c.flow - 200e-6 / 60) < 1e-18);
	assert_true(fabs(c.back_pressure - 689475.7293168) < 1e-6);
	assert_true(c.ramp == 0.7e6 / 60);         /* not in the file: kept */
	assert_string_equal(c.name, "pack-7");
	assert_string_equal(c.mesh, "20/40");
	assert_true(fabs(c.d_max - 850e-6) < 1e-15);
	assert_true(fabs(c.d_min - 425e-6) < 1e-15);
	assert_int_equal(c.count, 12);
	assert_true(c.seed == UINT64_MAX);
	assert_int_equal(c.verbose, 1);
	assert_int_equal(c.fidelity, 2);
	assert_int_equal(c.nstage, 1);
	assert_true(c.stage_stress[1] == 15e6);
	/* the text is the file, byte for byte */
	assert_non_null(text);
	assert_memory_equal(text, good, sizeof good);
	free(text);
}

static void
test_crlf_bom_auto(void **state)
{
	static const char t[] = "\xef\xbb\xbf[conditions]\r\n"
	    "temperature = auto\r\nflow = 0.2 L/min\r\n[sample]\r\n"
	    "proppant = 30/50\r\n[run]\r\nfidelity = auto\r\nverbose = off";
	struct tconf c;
	char err[FR_ERRLEN] = "";

	(void)state;
	defaults(&c);
	assert_int_equal(load(t, &c, err, sizeof err), 0);
	assert_int_equal(c.temp_auto, 1);
	assert_true(c.temperature == 299.15);     /* auto leaves it alone */
	assert_true(fabs(c.flow - 0.2e-3 / 60) < 1e-18);
	assert_string_equal(c.mesh, "30/50");
	assert_int_equal(c.fidelity, 0);
	assert_int_equal(c.verbose, 0);
}

struct bad {
	const char *text;
	int         rc;
	const char *msg;    /* after "<path>:" */
};

#define REQ "[sample]\nproppant = 20/40\n[run]\nfidelity = auto\n"

static const struct bad bads[] = {
	{ "[conditions]\nflow = 200 mL/min\nflwo = 200 mL/min\n" REQ,
	  FR_ENOTFOUND, "3: [conditions] flwo = '200 mL/min': unknown key "
	  "'flwo' in [conditions] (expected one of: temperature, "
	  "back_pressure, flow, ramp)" },
	{ "[conditions]\nflow = 200 mL/min\nflow = 300 mL/min\n" REQ,
	  FR_EPARSE, "3: [conditions] flow = '300 mL/min': duplicate key "
	  "(first given on line 2)" },
	{ "[condition]\nflow = 200 mL/min\n" REQ, FR_ENOTFOUND,
	  "2: [condition] flow = '200 mL/min': unknown key 'flow' in "
	  "[condition] (sections: [conditions], [sample], [run], ...)" },
	{ "flow = 200 mL/min\n" REQ, FR_ENOTFOUND, "1: [] flow = "
	  "'200 mL/min': key 'flow' is before any [section] (expected a "
	  "section first: [conditions], [sample], [run])" },
	{ "[conditions]\nflow 200 mL/min\n" REQ, FR_EPARSE,
	  "2: 'flow 200 mL/min': expected 'key = value' or '[section]'" },
	{ "[conditions\nflow = 200 mL/min\n" REQ, FR_EPARSE,
	  "1: '[conditions': expected ']' to close the section name" },
	/* inih's own error comes first: it is the one reported ... */
	{ "[conditions]\nnonsense\nflow = 9 psi\n" REQ, FR_EPARSE,
	  "2: 'nonsense': expected 'key = value' or '[section]'" },
	/* ... and a handler error before it wins over it */
	{ "[conditions]\nflow = 9 psi\nnonsense\n" REQ, FR_EUNIT,
	  "2: [conditions] flow = '9 psi': unit 'psi' is for a pressure, not a "
	  "flow rate (expected m3/s, mL/min" },
	{ "[conditions]\nflow = 2.7.1 mL/min\n" REQ, FR_EPARSE,
	  "2: [conditions] flow = '2.7.1 mL/min': malformed number in "
	  "'2.7.1 mL/min' (expected <number> <unit>, e.g. 200 mL/min)" },
	{ "[conditions]\nflow = 200\n" REQ, FR_EUNIT,
	  "2: [conditions] flow = '200': missing unit in '200' for a flow rate" },
	/* '#' is a comment only at the start of a line */
	{ "[conditions]\nflow = 200 mL/min # pump A\n" REQ, FR_EUNIT,
	  "2: [conditions] flow = '200 mL/min # pump A': unknown unit "
	  "'mL/min # pump A'" },
	{ "[conditions]\nflow = 900 mL/min\n" REQ, FR_ERANGE,
	  "2: [conditions] flow = '900 mL/min': above the maximum 500 mL/min "
	  "(got 900 mL/min)" },
	{ "[conditions]\nflow = 1 mL/min\nback_pressure = 2000 psi\n" REQ,
	  FR_ERANGE, "3: [conditions] back_pressure = '2000 psi': above the "
	  "maximum 10 MPa (got 13.7895 MPa)" },
	{ "[conditions]\nflow = 1 mL/min\nback_pressure = -1 kPa\n" REQ,
	  FR_ERANGE, "3: [conditions] back_pressure = '-1 kPa': below the "
	  "minimum 0 MPa (got -0.001 MPa)" },
	{ "[conditions]\nflow = 1 mL/min\ntemperature = 200 C\n" REQ,
	  FR_ERANGE, "3: [conditions] temperature = '200 C': above the maximum "
	  "150 C (got 200 C) (or auto)" },
	{ "[conditions]\nflow = 1 mL/min\ntemperature = aut\n" REQ,
	  FR_EPARSE, "3: [conditions] temperature = 'aut': malformed number "
	  "in 'aut' (expected <number> <unit>, e.g. 26 C) (or auto)" },
	{ "[conditions]\nflow = 1 mL/min\n[sample]\nproppant = 40/20\n",
	  FR_EPARSE, "4: [sample] proppant = '40/20': sieve designation "
	  "'40/20' must name the coarser sieve first" },
	{ "[conditions]\nflow = 1 mL/min\n[sample]\nproppant = 20/41\n",
	  FR_EUNIT, "4: [sample] proppant = '20/41': unknown US mesh number 41" },
	{ "[conditions]\nflow = 1 mL/min\n[sample]\nname = "
	  "a-name-of-20-chars..\n", FR_ERANGE, "4: [sample] name = "
	  "'a-name-of-20-chars..': too long: 20 characters (at most 15)" },
	{ "[conditions]\nflow = 1 mL/min\n[run]\nfidelity = fast\n",
	  FR_EINVAL, "4: [run] fidelity = 'fast': expected auto, analytic, "
	  "continuum or cfd-dem" },
	{ "[conditions]\nflow = 1 mL/min\n[run]\nverbose = maybe\n",
	  FR_EINVAL, "4: [run] verbose = 'maybe': expected yes or no (or "
	  "true/false, on/off, 1/0)" },
	{ "[run]\ncount = 12x\n", FR_EPARSE, "2: [run] count = '12x': "
	  "expected a whole number, e.g. 42" },
	{ "[run]\ncount = 1.5\n", FR_EPARSE, "2: [run] count = '1.5': "
	  "expected a whole number" },
	{ "[run]\ncount = 99999999999999999999\n", FR_ERANGE, "2: [run] "
	  "count = '99999999999999999999': out of range of a signed 64-bit "
	  "integer" },
	{ "[run]\ncount = 101\n", FR_ERANGE, "2: [run] count = '101': above "
	  "the maximum 100 (got 101)" },
	{ "[run]\ncount = 0\n", FR_ERANGE, "2: [run] count = '0': below the "
	  "minimum 1 (got 0)" },
	{ "[run]\nseed = -1\n", FR_EPARSE, "2: [run] seed = '-1': expected a "
	  "whole number >= 0" },
	{ "[run]\nseed = 18446744073709551616\n", FR_ERANGE, "2: [run] seed = "
	  "'18446744073709551616': out of range of an unsigned" },
	/* [stage N] goes to the other callback */
	{ "[stage 2]\nstress = 15 MPa\nstress = 16 MPa\n", FR_EPARSE,
	  "3: [stage 2] stress = '16 MPa': duplicate key (first given on "
	  "line 2)" },
	{ "[stage 2]\nstrain = 1 %\n", FR_ENOTFOUND, "2: [stage 2] strain = "
	  "'1 %': unknown key 'strain' in [stage 2]" },
	{ "[stage 9]\nstress = 15 MPa\n", FR_ENOTFOUND, "2: [stage 9] stress "
	  "= '15 MPa': unknown key 'stress' in [stage 9]" },
	{ "[stage 1]\nstress = 15 mL/min\n", FR_EUNIT, "2: [stage 1] stress = "
	  "'15 mL/min': unit 'mL/min' is for a flow rate, not a pressure" },
	{ "[stage 1]\nstress = boom\n", FR_ESAFETY, "2: [stage 1] stress = "
	  "'boom': the stage went boom" },
};

static void
test_errors(void **state)
{
	char err[FR_ERRLEN], want[FR_ERRLEN];
	struct tconf c;

	(void)state;
	for (size_t i = 0; i < sizeof bads / sizeof bads[0]; i++) {
		int rc;

		err[0] = '\0';
		rc = load(bads[i].text, &c, err, sizeof err);
		snprintf(want, sizeof want, "%s:%s", path, bads[i].msg);
		if (rc != bads[i].rc || strncmp(err, want, strlen(want)) != 0)
			fail_msg("case %zu: rc %d (want %d)\n got  \"%s\"\n "
			    "want \"%s\"", i, rc, bads[i].rc, err, want);
	}
}

/* Without an `other` callback a section the table lacks is unknown. */
/* conf_load_text is conf_load without the file: for the good text and
 * every bad one, the same values, the same code and the same message (the
 * caller's name standing where the path was). */
static void
test_load_text(void **state)
{
	struct tconf a, b;
	char ea[FR_ERRLEN], eb[FR_ERRLEN], want[2 * FR_ERRLEN], *text = NULL;

	(void)state;
	write_bytes(good, strlen(good));
	defaults(&a);
	defaults(&b);
	assert_int_equal(conf_load(path, keys, NKEYS, &a, stage_other, NULL, ea, sizeof ea), 0);
	assert_int_equal(conf_load_text("stored", good, strlen(good), keys, NKEYS, &b,
	    stage_other, &text, eb, sizeof eb), 0);
	assert_memory_equal(&a, &b, sizeof a);
	assert_non_null(text);
	assert_string_equal(text, good);
	free(text);
	for (size_t i = 0; i < sizeof bads / sizeof bads[0]; i++) {
		int ra = load(bads[i].text, &a, ea, sizeof ea), rb;

		defaults(&b);
		text = (char *)"x";
		rb = conf_load_text("stored", bads[i].text, strlen(bads[i].text), keys, NKEYS,
		    &b, stage_other, &text, eb, sizeof eb);
		assert_int_equal(rb, ra);
		assert_null(text);              /* nothing on failure */
		snprintf(want, sizeof want, "stored:%s", ea + strlen(path) + 1);
		assert_string_equal(eb, want);
	}
	/* not NUL-terminated: only len bytes are read */
	defaults(&b);
	assert_int_equal(conf_load_text("n", "[conditions]\nflow = 1 mL/min\n" REQ "XX",
	    strlen("[conditions]\nflow = 1 mL/min\n" REQ), keys, NKEYS, &b, NULL, NULL,
	    eb, sizeof eb), 0);
	assert_int_equal(b.fidelity, 0);
}

static void
test_unknown_section(void **state)
{
	char err[FR_ERRLEN], want[FR_ERRLEN];
	const char *load_text;
	struct tconf c;

	(void)state;
	load_text = "[stage 2]\nstress = 15 MPa\n";
	write_bytes(load_text, strlen(load_text));
	defaults(&c);
	assert_int_equal(conf_load(path, keys, NKEYS, &c, NULL, NULL, err,
	    sizeof err), FR_ENOTFOUND);
	snprintf(want, sizeof want, "%s:2: [stage 2] stress = '15 MPa': "
	    "unknown section [stage 2] (expected one of: [conditions], "
	    "[sample], [run])", path);
	assert_string_equal(err, want);
}

static void
test_missing(void **state)
{
	static const char t[] = "[conditions]\nflow = 1 mL/min\n[sample]\n"
	    "proppant = 20/40\n";
	char err[FR_ERRLEN], want[FR_ERRLEN], dummy, *text = &dummy;
	struct tconf c;

	(void)state;
	write_bytes(t, sizeof t - 1);
	defaults(&c);
	assert_int_equal(conf_load(path, keys, NKEYS, &c, NULL, &text, err,
	    sizeof err), FR_EMISSING);
	assert_null(text);                        /* nothing on failure */
	snprintf(want, sizeof want, "%s: [run] fidelity: missing (expected "
	    "auto, analytic, continuum or cfd-dem)", path);
	assert_string_equal(err, want);

	/* without .expect the message says what the key is */
	assert_int_equal(load("[run]\nfidelity = auto\n", &c, err, sizeof err),
	    FR_EMISSING);
	snprintf(want, sizeof want, "%s: [conditions] flow: missing (expected "
	    "a flow rate with its unit)", path);
	assert_string_equal(err, want);
}

static void
test_missing_file(void **state)
{
	char err[FR_ERRLEN], want[FR_ERRLEN], nofile[160];
	struct tconf c;

	(void)state;
	snprintf(nofile, sizeof nofile, "%s/nope.ini", dir);
	defaults(&c);
	assert_int_equal(conf_load(nofile, keys, NKEYS, &c, NULL, NULL, err,
	    sizeof err), FR_ENOTFOUND);
	snprintf(want, sizeof want, "%s: cannot open: No such file or "
	    "directory", nofile);
	assert_string_equal(err, want);
	assert_int_equal(conf_load(dir, keys, NKEYS, &c, NULL, NULL, err,
	    sizeof err), FR_EINVAL);          /* a directory is not a file */
	assert_non_null(strstr(err, "not a regular file"));
	assert_int_equal(conf_load(NULL, keys, NKEYS, &c, NULL, NULL, err,
	    sizeof err), FR_EINVAL);
}

/* A FIFO (nobody writing: opening it used to wait for ever) and a device
 * (/dev/zero: endless bytes) are refused at once, before any read. */
static void
test_not_regular(void **state)
{
	char err[FR_ERRLEN], fifo[160];
	struct tconf c;

	(void)state;
	snprintf(fifo, sizeof fifo, "%s/fifo.ini", dir);
	assert_int_equal(mkfifo(fifo, 0600), 0);
	defaults(&c);
	assert_int_equal(conf_load(fifo, keys, NKEYS, &c, NULL, NULL, err,
	    sizeof err), FR_EINVAL);
	assert_non_null(strstr(err, fifo));
	assert_non_null(strstr(err, "not a regular file"));
	unlink(fifo);
	assert_int_equal(conf_load("/dev/zero", keys, NKEYS, &c, NULL, NULL,
	    err, sizeof err), FR_EINVAL);
	assert_non_null(strstr(err, "/dev/zero: not a regular file"));
}

/* inih reads 199 bytes at a time and would cut a longer line in two; a
 * line of 198 characters and its newline is the longest that fits. */
static void
test_long_line(void **state)
{
	char text[600], err[FR_ERRLEN], want[FR_ERRLEN];
	struct tconf c;
	size_t n;

	(void)state;
	for (size_t len = 197; len <= 250; len++) {
		/* line 2 is "fidelity = auto ;xxx...", len characters */
		n = (size_t)snprintf(text, sizeof text, "[run]\nfidelity = "
		    "auto ;");
		memset(text + n, 'x', len - (n - 6));
		snprintf(text + 6 + len, sizeof text - 6 - len,
		    "\nfidelity = auto\n");
		err[0] = '\0';
		int rc = load(text, &c, err, sizeof err);
		if (len <= 198) {
			/* read whole: the next line is line 3, a duplicate */
			snprintf(want, sizeof want, "%s:3: [run] fidelity = "
			    "'auto': duplicate key (first given on line 2)",
			    path);
			assert_int_equal(rc, FR_EPARSE);
			assert_string_equal(err, want);
		} else {
			snprintf(want, sizeof want, "%s:2: line is %zu "
			    "characters long (at most 198", path, len);
			assert_int_equal(rc, FR_EPARSE);
			if (strncmp(err, want, strlen(want)) != 0)
				fail_msg("len %zu: \"%s\"", len, err);
		}
	}
}

static void
test_nul_byte(void **state)
{
	static const char t[] = "[run]\nfidelity = au\0to\n";
	char err[FR_ERRLEN], want[FR_ERRLEN];
	struct tconf c;

	(void)state;
	write_bytes(t, sizeof t - 1);
	defaults(&c);
	assert_int_equal(conf_load(path, keys, NKEYS, &c, NULL, NULL, err,
	    sizeof err), FR_EPARSE);
	snprintf(want, sizeof want, "%s:2: line contains a NUL byte", path);
	assert_true(strncmp(err, want, strlen(want)) == 0);
}

/* What inih does with indented lines (INI_ALLOW_MULTILINE): after a key,
 * an indented line is handed over as a second value of that key -- even
 * one that looks like "key = value" or "[section]".  We refuse it with a
 * message that says so.  An indented key right after a section header,
 * and an indented comment, are ordinary lines. */
static void
test_continuation(void **state)
{
	char err[FR_ERRLEN], want[FR_ERRLEN];
	struct tconf c;

	(void)state;
	assert_int_equal(load("[conditions]\nflow = 200 mL/min\n  300 mL/min\n"
	    REQ, &c, err, sizeof err), FR_EPARSE);
	snprintf(want, sizeof want, "%s:3: [conditions] flow = '300 mL/min': "
	    "indented line continues the value of 'flow' from line 2; "
	    "multi-line values are not allowed (remove the leading blanks)",
	    path);
	assert_string_equal(err, want);

	/* an indented key after a key: inih's value is the whole line */
	assert_int_equal(load("[conditions]\nflow = 200 mL/min\n"
	    "\ttemperature = 26 C\n" REQ, &c, err, sizeof err), FR_EPARSE);
	snprintf(want, sizeof want, "%s:3: [conditions] flow = "
	    "'temperature = 26 C': indented line continues", path);
	assert_true(strncmp(err, want, strlen(want)) == 0);

	/* an indented section header after a key, likewise */
	assert_int_equal(load("[conditions]\nflow = 200 mL/min\n"
	    "  [sample]\nproppant = 20/40\n", &c, err, sizeof err), FR_EPARSE);
	snprintf(want, sizeof want, "%s:3: [conditions] flow = '[sample]': "
	    "indented line continues", path);
	assert_true(strncmp(err, want, strlen(want)) == 0);

	/* indented first key and indented comments are fine */
	err[0] = '\0';
	assert_int_equal(load("[conditions]\n  flow = 200 mL/min\n"
	    "  ; note\n" REQ, &c, err, sizeof err), 0);
	assert_string_equal(err, "");
	assert_true(fabs(c.flow - 200e-6 / 60) < 1e-18);
}

static void
test_conf_set(void **state)
{
	char err[FR_ERRLEN];
	struct tconf c;

	(void)state;
	defaults(&c);
	assert_int_equal(conf_set(keys, NKEYS, &c, "conditions", "flow",
	    " 300 mL/min ", err, sizeof err), 0);
	assert_true(fabs(c.flow - 300e-6 / 60) < 1e-18);
	assert_int_equal(conf_set(keys, NKEYS, &c, "conditions", "temperature",
	    "auto", err, sizeof err), 0);
	assert_int_equal(c.temp_auto, 1);
	assert_int_equal(conf_set(keys, NKEYS, &c, "run", "fidelity",
	    "cfd-dem", err, sizeof err), 0);
	assert_int_equal(c.fidelity, 3);

	assert_int_equal(conf_set(keys, NKEYS, &c, "conditions", "flow",
	    "900 mL/min", err, sizeof err), FR_ERANGE);
	assert_string_equal(err, "above the maximum 500 mL/min (got 900 "
	    "mL/min)");
	assert_true(fabs(c.flow - 300e-6 / 60) < 1e-18);   /* unchanged */
	assert_int_equal(conf_set(keys, NKEYS, &c, "conditions", "flwo",
	    "1 mL/min", err, sizeof err), FR_ENOTFOUND);
	assert_string_equal(err, "unknown key 'flwo' in [conditions] (expected "
	    "one of: temperature, back_pressure, flow, ramp)");
	assert_int_equal(conf_set(keys, NKEYS, &c, "run", "fidelity", "fast",
	    err, sizeof err), FR_EINVAL);
	assert_string_equal(err, "expected auto, analytic, continuum or "
	    "cfd-dem");
	assert_int_equal(conf_set(keys, NKEYS, NULL, "run", "count", "1", err,
	    sizeof err), FR_EINVAL);
}

/* conf_find_line: the line of a key in its section as conf_load numbers
 * lines, the value as written, and 0 for what is not there. */
static void
test_find_line(void **state)
{
	static const char text[] =
	    "; rig notes\n"                              /* 1 */
	    "[run]\n"                                    /* 2 */
	    "flow = 1 mL/min\n"                          /* 3 */
	    "\n"                                         /* 4 */
	    "  [ conditions ]  \r\n"                     /* 5 */
	    "# flow = 9 mL/min\n"                        /* 6 */
	    "flow_max = 400 mL/min\n"                    /* 7 */
	    "  flow :  200 mL/min ; pump A\r\n"          /* 8 */
	    "ramp = 1 MPa/min#x\n"                       /* 9 */
	    "[stage 3]\n"                                /* 10 */
	    "hold = 10 min";                             /* 11, no '\n' */
	char val[64];

	(void)state;
	assert_int_equal(conf_find_line(text, "conditions", "flow", val,
	    sizeof val), 8);
	assert_string_equal(val, "200 mL/min");
	assert_int_equal(conf_find_line(text, "run", "flow", val, sizeof val), 3);
	assert_string_equal(val, "1 mL/min");
	assert_int_equal(conf_find_line(text, "conditions", "ramp", val,
	    sizeof val), 9);
	assert_string_equal(val, "1 MPa/min#x");   /* '#' after a value stays */
	assert_int_equal(conf_find_line(text, "stage 3", "hold", val,
	    sizeof val), 11);
	assert_string_equal(val, "10 min");

	/* Section headers, blanks inside the brackets trimmed. */
	assert_int_equal(conf_find_line(text, "conditions", NULL, NULL, 0), 5);
	assert_int_equal(conf_find_line(text, "stage 3", NULL, NULL, 0), 10);

	/* Absent: key only in another section, only in a comment, no such
	 * section; val is emptied. */
	snprintf(val, sizeof val, "junk");
	assert_int_equal(conf_find_line(text, "run", "ramp", val, sizeof val), 0);
	assert_string_equal(val, "");
	assert_int_equal(conf_find_line(text, "fines", NULL, NULL, 0), 0);
	assert_int_equal(conf_find_line(text, "run", "flow_max", NULL, 0), 0);
	assert_int_equal(conf_find_line(NULL, "run", "flow", NULL, 0), 0);

	/* A short buffer gets the value cut, the line still found. */
	assert_int_equal(conf_find_line(text, "conditions", "flow_max", val, 4),
	    7);
	assert_string_equal(val, "400");
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_good),
		cmocka_unit_test(test_load_text),
		cmocka_unit_test(test_crlf_bom_auto),
		cmocka_unit_test(test_errors),
		cmocka_unit_test(test_unknown_section),
		cmocka_unit_test(test_missing),
		cmocka_unit_test(test_missing_file),
		cmocka_unit_test(test_not_regular),
		cmocka_unit_test(test_long_line),
		cmocka_unit_test(test_nul_byte),
		cmocka_unit_test(test_continuation),
		cmocka_unit_test(test_conf_set),
		cmocka_unit_test(test_find_line),
	};

	return cmocka_run_group_tests(tests, setup, teardown);
}
