/* test_vtable.c -- the table of `fracsim validate` (vtable.h), driven with
 * rows made by hand, so no tier runs:
 *   - a run the tier refused, beside a continuum that answered the same
 *     target: the continuum's column shows the continuum's answer (it
 *     printed "(run failed)" there, the other tier's outcome);
 *   - a refusal standing for a target of three cases: the continuum's
 *     other two cases still print, the tier's column "(not run)";
 *   - the continuum refused where the tier answered: its column says so;
 *   - a case the tier words its own way (cfd-dem's V4 on the measured
 *     lambda) is shown beside the continuum's row of that place, with no
 *     difference taken (they are not one case);
 *   - the same cases: the difference, and the line as it was before;
 *   - alone: the model column, and the summary's counts. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>
#include "vtable.h"

/* The table printed into buf. */
static void
print_to(char *buf, size_t n, const char *tier, const struct vtable *t,
	 const struct vtable *c)
{
	FILE *f = fmemopen(buf, n, "w");

	assert_non_null(f);
	vt_print(f, tier, t, c);
	assert_int_equal(fclose(f), 0);
}

/* The k-th line (from 0) starting with id and a blank, or fail. */
static const char *
line_of(const char *buf, const char *id, int k, char *out, size_t n)
{
	size_t l = strlen(id);

	for (const char *p = buf; *p != '\0';) {
		const char *e = strchr(p, '\n');
		size_t len = e ? (size_t)(e - p) : strlen(p);

		if (strncmp(p, id, l) == 0 && p[l] == ' ' && k-- == 0) {
			assert_true(len < n);
			memcpy(out, p, len);
			out[len] = '\0';
			return out;
		}
		p += len + (e != NULL);
	}
	fail_msg("no line %d of %s in:\n%s", k, id, buf);
	return NULL;
}

static void
has(const char *line, const char *want)
{
	if (strstr(line, want) == NULL)
		fail_msg("'%s' lacks '%s'", line, want);
}

static void
lacks(const char *line, const char *bad)
{
	if (strstr(line, bad) != NULL)
		fail_msg("'%s' holds '%s'", line, bad);
}

static const char v1_case[] = "10 % fines, 27 MPa: kw / fines-free";

/* The tier's table and the continuum's, empty at each case's start. */
static struct vtable g_tier, g_cont;

static int
clear_tables(void **state)
{
	(void)state;
	memset(&g_tier, 0, sizeof g_tier);
	memset(&g_cont, 0, sizeof g_cont);
	return 0;
}

static void
test_refused_beside_answer(void **state)
{
	struct vtable *t = &g_tier, *c = &g_cont;
	char buf[8192], ln[512];

	(void)state;
	vt_refused(t, "V1", "v1-fines.ini");
	vt_row(c, "V1", v1_case, "kw 2.13 / 212 = 0.010", "< 0.05", "-", true, 0.010,
	       "fines: kw", -1, -1);
	print_to(buf, sizeof buf, "cfd-dem", t, c);
	line_of(buf, "V1", 0, ln, sizeof ln);
	has(ln, "run refused (stderr)");
	has(ln, "kw 2.13 / 212 = 0.010");
	lacks(ln, "(run failed)");
	has(ln, "FAIL");
	/* one line for the target: the refusal and the continuum's answer */
	assert_null(strstr(strstr(buf, ln) + strlen(ln), "\nV1 "));
	has(buf, "1 rows, 1 failed\n");
}

static void
test_refusal_of_three_cases(void **state)
{
	static const char *const what[] = { "lambda 35, 15 MPa, 1 % fines: kw",
		"lambda 35, 15 MPa, 4 % fines: kw", "falls with lambda (5..50) and with 1..4 %" };
	static const char *const model[] = { "151 um2.cm", "79.5 um2.cm", "120..40 um2.cm" };
	struct vtable *t = &g_tier, *c = &g_cont;
	char buf[8192], ln[512];

	(void)state;
	vt_refused(t, "V4", "v4-filtration.ini with schedule.fines=0 %");
	vt_row(t, "V5", "1 mPa.s: front (90 % retained)", "front 0.100 L", "< 0.20 L", "-",
	       true, 0.1, NULL, 0, 0);
	for (int i = 0; i < 3; i++)
		vt_row(c, "V4", what[i], model[i], "-", "-", true, 1.0 + i, NULL, 0, 0);
	vt_row(c, "V5", "1 mPa.s: front (90 % retained)", "front 0.120 L", "< 0.20 L", "-",
	       true, 0.12, NULL, 0, 0);
	print_to(buf, sizeof buf, "cfd-dem", t, c);
	has(line_of(buf, "V4", 0, ln, sizeof ln), "run refused (stderr)");
	has(ln, model[0]);
	for (int i = 1; i < 3; i++) {
		line_of(buf, "V4", i, ln, sizeof ln);
		has(ln, what[i]);
		has(ln, "(not run)");
		has(ln, model[i]);
		lacks(ln, "pass");
	}
	/* the next target's line after them, with its difference */
	has(strstr(buf, what[2]), "\nV5 ");
	has(line_of(buf, "V5", 0, ln, sizeof ln), "-0.02 (-16.7 %)");
}

static void
test_continuum_refused(void **state)
{
	struct vtable *t = &g_tier, *c = &g_cont;
	char buf[8192], ln[512];

	(void)state;
	vt_row(t, "V1", v1_case, "kw 3.0 / 200 = 0.015", "< 0.05", "-", true, 0.015,
	       "fines: kw", -1, -1);
	vt_refused(c, "V1", "v1-fines.ini");
	print_to(buf, sizeof buf, "analytic", t, c);
	line_of(buf, "V1", 0, ln, sizeof ln);
	has(ln, "kw 3.0 / 200 = 0.015");
	has(ln, "run refused (stderr)");
	has(ln, "pass");
	has(buf, "1 rows, 0 failed\n");
}

static void
test_own_wording(void **state)
{
	struct vtable *t = &g_tier, *c = &g_cont;
	char buf[8192], ln[512];

	(void)state;
	vt_row(t, "V4", "falls with measured lambda and with 1..4 %", "lambda 20..60/m",
	       "kw falls", "-", true, 80, "lambda meas. up", -1, -1);
	vt_row(c, "V4", "falls with lambda (5..50) and with 1..4 %", "120..40 um2.cm",
	       "monotone", "-", true, 40, "lambda 5->50", -1, -1);
	print_to(buf, sizeof buf, "cfd-dem", t, c);
	line_of(buf, "V4", 0, ln, sizeof ln);
	has(ln, "lambda 20..60/m");
	has(ln, "120..40 um2.cm");
	lacks(ln, "(run failed)");
	lacks(ln, "%)");        /* no difference between two cases */
	/* one line: the continuum's row is not printed again */
	assert_null(strstr(strstr(buf, ln) + strlen(ln), "\nV4 "));
}

static void
test_same_cases(void **state)
{
	struct vtable *t = &g_tier, *c = &g_cont;
	char buf[8192], ln[512], want[512];

	(void)state;
	vt_row(t, "V2", "embedment at 35 MPa, E_p 3000 MPa, 20/40", "0.0420 mm", "0.040 mm",
	       "0.004 mm", true, 0.042, "E_p 1000->3000", 1, 1);
	vt_row(c, "V2", "embedment at 35 MPa, E_p 3000 MPa, 20/40", "0.0400 mm", "0.040 mm",
	       "0.004 mm", true, 0.040, "E_p 1000->3000", 1, 1);
	print_to(buf, sizeof buf, "analytic", t, c);
	/* the line as the table printed it before */
	snprintf(want, sizeof want, "%-4s %-44s %-24s %-24s %-16s %-22s %-10s %-34s %s", "V2",
		 "embedment at 35 MPa, E_p 3000 MPa, 20/40", "0.0420 mm", "0.0400 mm",
		 "+0.002 (+5.0 %)", "0.040 mm", "0.004 mm", "E_p 1000->3000 + (paper +) ok",
		 "pass");
	assert_string_equal(line_of(buf, "V2", 0, ln, sizeof ln), want);
	has(buf, "directions: 1 of 1 as the paper's\n");
}

static void
test_alone(void **state)
{
	struct vtable *t = &g_tier;
	char buf[8192], ln[512];

	(void)state;
	vt_na_row(t, "V1", v1_case, "< 0.05", "-");
	vt_row(t, "V2", "embedment at 35 MPa, E_p 1000 MPa, 20/40", "0.0300 mm", "0.020 mm",
	       "0.002 mm", false, 0.03, "stress 5->35 MPa", 1, 1);
	print_to(buf, sizeof buf, "dem", t, NULL);
	has(buf, " model ");
	lacks(buf, "continuum");
	has(line_of(buf, "V1", 0, ln, sizeof ln), "n/a: tier has no fines");
	has(line_of(buf, "V2", 0, ln, sizeof ln), "FAIL");
	has(buf, "2 rows, 1 failed, 1 n/a (the dem tier has no fines)\n");
	has(buf, "directions: 1 of 1 as the paper's\n");
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup(test_refused_beside_answer, clear_tables),
		cmocka_unit_test_setup(test_refusal_of_three_cases, clear_tables),
		cmocka_unit_test_setup(test_continuum_refused, clear_tables),
		cmocka_unit_test_setup(test_own_wording, clear_tables),
		cmocka_unit_test_setup(test_same_cases, clear_tables),
		cmocka_unit_test_setup(test_alone, clear_tables),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
