/* test_tier_grains.c -- the rules the two grain tiers share
 * (tier_grains.h), and the write-then-rename of their snapshots
 * (fileio.h fio_write_atomic):
 *   - the re-settling band: 2 % of the stress settled at, or 0.1 MPa,
 *     whichever is larger; a pack never settled always settles;
 *   - the settling target never below the 0.2 MPa floor; s' never below 0;
 *   - a load the rig may hand a step, and the ones it may not;
 *   - the Sauter diameter and Kozeny-Carman against hand values;
 *   - a written file appears whole; a writer that fails, or a directory
 *     that cannot be written, leaves the old file as it was and no
 *     temporary file behind. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <math.h>
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>
#include "tier_grains.h"
#include "fileio.h"
#include "err.h"
#include "tc.h"

static void
test_band(void **state)
{
	(void)state;
	assert_true(tg_moved(-1.0, 0.0));               /* never settled */
	assert_true(tg_moved(-1.0, 30e6));
	/* at 30 MPa the band is 2 %: 0.6 MPa */
	assert_false(tg_moved(30e6, 30.59e6));
	assert_false(tg_moved(30e6, 29.41e6));
	assert_true(tg_moved(30e6, 30.61e6));
	assert_true(tg_moved(30e6, 29.39e6));
	/* at 1 MPa the 0.1 MPa floor of the band rules (2 % would be 0.02) */
	assert_false(tg_moved(1e6, 1.09e6));
	assert_true(tg_moved(1e6, 1.11e6));
	assert_false(tg_moved(0.0, 0.09e6));
	assert_true(tg_moved(0.0, 0.11e6));
}

static void
test_target(void **state)
{
	(void)state;
	assert_true(tg_target(0.0) == TG_STRESS_FLOOR);
	assert_true(tg_target(0.1e6) == TG_STRESS_FLOOR);
	assert_true(tg_target(5e6) == 5e6);
	assert_true(tg_effective(10e6, 1e6) == 9e6);
	assert_true(tg_effective(1e6, 2e6) == 0.0);     /* never tension */
}

static void
test_load_check(void **state)
{
	struct cell_load ok = { 10e6, 0.1e6, 1e-6, 298.15, 0 }, bad;

	(void)state;
	assert_int_equal(tg_load_check(&ok, 1.0), 0);
	ok.flow = 0.0;
	assert_int_equal(tg_load_check(&ok, 1.0), 0);   /* no flow is a load */
	assert_int_equal(tg_load_check(&ok, 0.0), FR_EINVAL);
	assert_int_equal(tg_load_check(&ok, NAN), FR_EINVAL);
	assert_int_equal(tg_load_check(NULL, 1.0), FR_EINVAL);
	bad = ok, bad.flow = -1e-9;
	assert_int_equal(tg_load_check(&bad, 1.0), FR_EINVAL);
	bad = ok, bad.flow = NAN;
	assert_int_equal(tg_load_check(&bad, 1.0), FR_EINVAL);
	bad = ok, bad.stress = INFINITY;
	assert_int_equal(tg_load_check(&bad, 1.0), FR_EINVAL);
	bad = ok, bad.p_out = NAN;
	assert_int_equal(tg_load_check(&bad, 1.0), FR_EINVAL);
	bad = ok, bad.temp = 0.0;
	assert_int_equal(tg_load_check(&bad, 1.0), FR_EINVAL);
}

static void
test_sauter_kc(void **state)
{
	double r[2] = { 1e-4, 2e-4 };
	struct dem d;
	double k;

	(void)state;
	memset(&d, 0, sizeof d);
	d.n = 2;
	d.r = r;
	/* 2 (1 + 8) / (1 + 4) x 1e-4 = 3.6e-4 m */
	assert_true(fabs(tg_sauter(&d) - 3.6e-4) < 1e-16);
	d.n = 0;
	assert_true(tg_sauter(&d) == 0.0);
	/* phi 0.4, d 0.5 mm: 0.064 x 2.5e-7 / (180 x 0.36) = 2.469e-10 m2 */
	k = tg_kozeny_carman(0.4, 0.5e-3);
	assert_true(fabs(k / (0.064 * 2.5e-7 / 64.8) - 1) < 1e-14);
	assert_true(tg_kozeny_carman(0.0, 1e-3) == 0.0);
	assert_true(tg_kozeny_carman(1.0, 1e-3) == 0.0);
}

/* ---- fio_write_atomic ---- */

static int
body_ok(FILE *fp, void *ctx)
{
	fprintf(fp, "%s", (const char *)ctx);
	return 0;
}

static int
body_fails(FILE *fp, void *ctx)
{
	(void)ctx;
	fprintf(fp, "half");
	return FR_ERANGE;
}

static void
slurp(const char *path, char *buf, size_t n)
{
	FILE *fp = fopen(path, "r");
	size_t k;

	assert_non_null(fp);
	k = fread(buf, 1, n - 1, fp);
	buf[k] = '\0';
	fclose(fp);
}

/* Only the named file in dir: no temporary left behind. */
static int
entries(const char *dir)
{
	DIR *d = opendir(dir);
	struct dirent *e;
	int n = 0;

	assert_non_null(d);
	while ((e = readdir(d)) != NULL)
		n += e->d_name[0] != '.';
	closedir(d);
	return n;
}

static void
test_write_atomic(void **state)
{
	char dir[512], path[700], buf[64], err[FR_ERRLEN] = "";

	(void)state;
	assert_int_equal(tc_tmpdir(dir, sizeof dir, "atomic"), 0);
	snprintf(path, sizeof path, "%s/snap.vtk", dir);
	assert_int_equal(fio_write_atomic(path, body_ok, "first\n", err, sizeof err), 0);
	slurp(path, buf, sizeof buf);
	assert_string_equal(buf, "first\n");
	/* a writer that fails: the old file stands, no temporary remains */
	assert_int_equal(fio_write_atomic(path, body_fails, NULL, err, sizeof err), FR_ERANGE);
	slurp(path, buf, sizeof buf);
	assert_string_equal(buf, "first\n");
	assert_int_equal(entries(dir), 1);
	/* a second write replaces it whole */
	assert_int_equal(fio_write_atomic(path, body_ok, "second\n", err, sizeof err), 0);
	slurp(path, buf, sizeof buf);
	assert_string_equal(buf, "second\n");
	assert_int_equal(entries(dir), 1);
	/* no such directory: FR_EIO naming the temporary file */
	snprintf(path, sizeof path, "%s/none/snap.vtk", dir);
	assert_int_equal(fio_write_atomic(path, body_ok, "x", err, sizeof err), FR_EIO);
	assert_non_null(strstr(err, "/none/snap.vtk.tmp"));
	assert_int_equal(fio_write_atomic(path, NULL, NULL, NULL, 0), FR_EINVAL);
	assert_int_equal(tc_rmtree(dir), 0);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_band),
		cmocka_unit_test(test_target),
		cmocka_unit_test(test_load_check),
		cmocka_unit_test(test_sauter_kc),
		cmocka_unit_test(test_write_atomic),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
