/* test_cfd_frac.c -- the fluid fraction: the exact sphere-cell overlap
 * against closed forms and a brute-force count, conservation of solid
 * volume by both methods, and the point count of eq. 5 agreeing with the
 * exact overlap once cells are large. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h>
#include <math.h>
#include <cmocka.h>
#include "cfd.h"
#include "err.h"
#include "test_cfd_packgen.h"

#define PI 3.14159265358979323846

static void
test_overlap_closed_forms(void **state)
{
	double c[3] = { 0.0, 0.0, 0.0 }, r = 1.0, v = 4.0 / 3.0 * PI;

	(void)state;
	/* whole, half, octant */
	assert_true(fabs(cfd_sphere_box(c, r, (double[3]){ -2, -2, -2 },
					(double[3]){ 2, 2, 2 }) - v) < 1e-14);
	assert_true(fabs(cfd_sphere_box(c, r, (double[3]){ 0, -2, -2 },
					(double[3]){ 2, 2, 2 }) / (v / 2) - 1) < 1e-12);
	assert_true(fabs(cfd_sphere_box(c, r, (double[3]){ 0, 0, 0 },
					(double[3]){ 2, 2, 2 }) / (v / 8) - 1) < 1e-12);
	/* caps cut by a plane normal to each axis: pi h^2 (3r - h) / 3 */
	for (int a = 0; a < 3; a++) {
		double b0[3] = { -2, -2, -2 }, b1[3] = { 2, 2, 2 }, h = 0.7;
		b0[a] = r - h;
		double cap = PI * h * h * (3 * r - h) / 3;
		assert_true(fabs(cfd_sphere_box(c, r, b0, b1) / cap - 1) < 1e-10);
	}
	/* a slab through the middle, |y| < 0.25: pi (r^2 t - t^3 / 3) * 2 */
	double t = 0.25, slab = 2 * PI * (t - t * t * t / 3);
	assert_true(fabs(cfd_sphere_box(c, r, (double[3]){ -2, -t, -2 },
					(double[3]){ 2, t, 2 }) / slab - 1) < 1e-10);
	/* outside */
	assert_true(cfd_sphere_box(c, r, (double[3]){ 1, -2, -2 },
				   (double[3]){ 2, 2, 2 }) == 0.0);
}

/* A sphere cut by an irregular grid: the pieces sum to its volume, and
 * each piece matches a brute-force count of 100^3 cell midpoints. */
static void
test_overlap_pieces_sum_and_count(void **state)
{
	double c[3] = { 0.137, -0.291, 0.083 }, r = 0.77, v = 4.0 / 3.0 * PI * r * r * r;
	double cuts[3][4] = { { -1, -0.31, 0.42, 1 }, { -1.3, -0.52, 0.1, 1 },
			      { -1, -0.05, 0.6, 1 } };
	double sum = 0.0, worst = 0.0;

	(void)state;
	for (int i = 0; i < 3; i++)
	for (int j = 0; j < 3; j++)
	for (int k = 0; k < 3; k++) {
		double b0[3] = { cuts[0][i], cuts[1][j], cuts[2][k] };
		double b1[3] = { cuts[0][i + 1], cuts[1][j + 1], cuts[2][k + 1] };
		double o = cfd_sphere_box(c, r, b0, b1);
		sum += o;
		if (o < 1e-3 * v)
			continue;
		const int m = 100;
		double hx = (b1[0] - b0[0]) / m, hy = (b1[1] - b0[1]) / m, hz = (b1[2] - b0[2]) / m;
		long in = 0;
		for (int a = 0; a < m; a++)
		for (int b = 0; b < m; b++)
		for (int q = 0; q < m; q++) {
			double x = b0[0] + (a + 0.5) * hx - c[0], y = b0[1] + (b + 0.5) * hy - c[1];
			double z = b0[2] + (q + 0.5) * hz - c[2];
			in += x * x + y * y + z * z < r * r;
		}
		double rel = fabs(in * hx * hy * hz / o - 1);
		if (rel > worst) worst = rel;
	}
	printf("overlap: pieces sum to V (1 %+.2e); worst piece vs 100^3 count %.2e\n",
	       sum / v - 1, worst);
	assert_true(fabs(sum / v - 1) < 1e-10);
	assert_true(worst < 5e-3);
}

static struct cfd_pack
as_pack(const struct tpack *t)
{
	struct cfd_pack pk = { .n = t->n, .x = t->x, .y = t->y, .z = t->z, .r = t->r,
			       .lo = { 0, 0, 0 }, .hi = { t->L[0], t->L[1], t->L[2] },
			       .periodic = { 1, 1, 1 } };
	return pk;
}

/* Both methods hand out each sphere's whole volume in a periodic box. */
static void
test_fraction_conserves_solid(void **state)
{
	const double d = 250e-6, L[3] = { 12 * d, 12 * d, 12 * d };
	struct tpack t;
	double alpha[6 * 6 * 6], dc[6 * 6 * 6];
	int n[3] = { 6, 6, 6 };
	char err[FR_ERRLEN];

	(void)state;
	assert_int_equal(tp_make(&t, L, d, 0.55, 7), 0);
	struct cfd_pack pk = as_pack(&t);
	for (int m = 0; m < 2; m++) {
		assert_int_equal(cfd_fraction(&pk, n, (enum cfd_frac)m, 32, alpha, dc, err,
					      sizeof err), 0);
		double s = 0.0;
		for (int i = 0; i < 216; i++) {
			s += 1 - alpha[i];
			assert_true(dc[i] > 0.8 * d && dc[i] < 1.2 * d);
		}
		assert_true(fabs(s / 216 / t.solid - 1) < 1e-10);
	}
	tp_free(&t);
}

/* The point count against the exact overlap on the same pack: the
 * difference falls as the cells grow and as the sample count rises, and
 * at cells four grains wide it is below 0.01 in alpha with 64 points. */
static void
test_points_agree_with_overlap_in_large_cells(void **state)
{
	const double d = 250e-6, L[3] = { 16 * d, 16 * d, 16 * d };
	static double ap[32 * 32 * 32], ao[32 * 32 * 32];
	struct tpack t;
	char err[FR_ERRLEN];
	double prev = INFINITY, max4 = 0.0;

	(void)state;
	assert_int_equal(tp_make(&t, L, d, 0.55, 11), 0);
	printf("pack: %zu grains, solid fraction %.4f (porosity %.4f), max overlap %.1e d "
	       "after %d passes\n", t.n, t.solid, 1 - t.solid, t.max_ov, t.iters);
	struct cfd_pack pk = as_pack(&t);
	for (int nc = 16; nc >= 4; nc /= 2) {
		int n[3] = { nc, nc, nc };
		size_t m = (size_t)nc * nc * nc;
		double rms = 0.0, mx = 0.0;
		assert_int_equal(cfd_fraction(&pk, n, CFD_FRAC_OVERLAP, 0, ao, NULL, err, sizeof err), 0);
		assert_int_equal(cfd_fraction(&pk, n, CFD_FRAC_POINTS, 64, ap, NULL, err, sizeof err), 0);
		for (size_t i = 0; i < m; i++) {
			double e = ap[i] - ao[i];
			rms += e * e;
			if (fabs(e) > mx) mx = fabs(e);
		}
		rms = sqrt(rms / m);
		printf("cells %5.2f d: alpha points(64) - overlap: rms %.2e, max %.2e\n",
		       16.0 / nc, rms, mx);
		assert_true(rms < prev);
		prev = rms;
		if (nc == 4) max4 = mx;
	}
	assert_true(max4 < 0.01);
	/* at cells one grain wide, more points close the gap */
	{
		int n[3] = { 16, 16, 16 };
		double prms = INFINITY;
		assert_int_equal(cfd_fraction(&pk, n, CFD_FRAC_OVERLAP, 0, ao, NULL, err, sizeof err), 0);
		for (int np = 16; np <= 1024; np *= 4) {
			double rms = 0.0;
			assert_int_equal(cfd_fraction(&pk, n, CFD_FRAC_POINTS, np, ap, NULL, err,
						      sizeof err), 0);
			for (size_t i = 0; i < 4096; i++)
				rms += (ap[i] - ao[i]) * (ap[i] - ao[i]);
			rms = sqrt(rms / 4096);
			printf("cells 1 d, %4d points per sphere: rms %.2e\n", np, rms);
			assert_true(rms < prms);
			prms = rms;
		}
		assert_true(prms < 0.01);
	}
	tp_free(&t);
}

static void
test_fraction_rejects_bad_input(void **state)
{
	double x = 0, r = -1, alpha[1];
	struct cfd_pack pk = { .n = 1, .x = &x, .y = &x, .z = &x, .r = &r,
			       .lo = { -1, -1, -1 }, .hi = { 1, 1, 1 } };
	int n[3] = { 1, 1, 1 };
	char err[FR_ERRLEN];

	(void)state;
	assert_int_equal(cfd_fraction(&pk, n, CFD_FRAC_OVERLAP, 0, alpha, NULL, err, sizeof err),
			 FR_EINVAL);
	assert_non_null(strstr(err, "sphere 0"));
	r = 0.5;
	assert_int_equal(cfd_fraction(&pk, n, CFD_FRAC_POINTS, 0, alpha, NULL, err, sizeof err),
			 FR_EINVAL);
	assert_non_null(strstr(err, "n_points"));
	/* a non-periodic face drops what lies outside: half a sphere */
	x = 1.0;
	double one = 0.0;
	pk.x = &x; pk.y = &one; pk.z = &one;
	assert_int_equal(cfd_fraction(&pk, n, CFD_FRAC_OVERLAP, 0, alpha, NULL, err, sizeof err), 0);
	assert_true(fabs((1 - alpha[0]) * 8 / (2.0 / 3.0 * PI * 0.125) - 1) < 1e-12);
}

/* The Gaussian-filtered fraction (cfd_fraction_gauss) against numbers
 * worked by hand, and its solid kept through a periodic face and a wall:
 *   - at a sphere's centre with the filter's sigma equal to its radius,
 *     the solid share is P(|X| < sigma) of a 3-D Gaussian, erf(1/sqrt 2)
 *     - sqrt(2/pi) e^-1/2 = 0.682689 - 0.483941 = 0.198748;
 *   - at 2 R off the centre of a ball of R = sigma, the closed form
 *     1/2 [erf(-1/sqrt 2) + erf(3/sqrt 2)] - 1/(2 sqrt(2 pi))
 *     [e^-1/2 - e^-9/2] = 0.157305 - 0.118769 = 0.038536;
 *   - on a fine grid the cells' solid adds up to the sphere's volume,
 *     wherever it sits (the periodic images and the mirror images at a
 *     wall hand back what the filter spreads outside);
 *   - a cell centre common to two grids gets the same value on both (the
 *     field is the pack's, not the grid's). */
static void
test_gauss_filter(void **state)
{
	static double a[40 * 40 * 40], b[27];
	double x = 0.0, y = 0.0, z = 0.0, r = 1.0;
	struct cfd_pack pk = { .n = 1, .x = &x, .y = &y, .z = &z, .r = &r,
			       .lo = { -5, -5, -5 }, .hi = { 5, 5, 5 }, .periodic = { 1, 1, 0 } };
	int n1[3] = { 1, 1, 1 }, n[3] = { 40, 40, 40 };
	char err[FR_ERRLEN];

	(void)state;
	/* one cell: its centre is the sphere's */
	assert_int_equal(cfd_fraction_gauss(&pk, n1, 1.0, a, NULL, err, sizeof err), 0);
	assert_true(fabs((1 - a[0]) - 0.198748) < 2e-6);
	/* 5 cells of 2 along x: the centre of the cell at x = 2 is 2 R off */
	int n5[3] = { 5, 1, 1 };
	assert_int_equal(cfd_fraction_gauss(&pk, n5, 1.0, a, NULL, err, sizeof err), 0);
	assert_true(fabs((1 - a[3]) - 0.038536) < 2e-6);
	/* the solid kept: inside, across the periodic x face, against the wall */
	const double at[3][3] = { { 0.3, -0.2, 0.1 }, { 4.6, 0.0, 0.0 }, { 0.0, 0.0, -4.2 } };
	for (int k = 0; k < 3; k++) {
		double sum = 0.0, v = 4.0 / 3.0 * PI, vc = 0.25 * 0.25 * 0.25;
		x = at[k][0], y = at[k][1], z = at[k][2];
		assert_int_equal(cfd_fraction_gauss(&pk, n, 0.6, a, NULL, err, sizeof err), 0);
		for (size_t i = 0; i < 40 * 40 * 40; i++)
			sum += (1 - a[i]) * vc;
		printf("gauss filter, sphere at (%g, %g, %g): solid %.6f of its volume\n", x, y, z,
		       sum / v);
		assert_true(fabs(sum / v - 1) < 1e-3);
	}
	/* 3 and 9 cells over the box: cell 1 of 3 and cell 4 of 9 are both
	 * centred on the origin */
	{
		int g3[3] = { 3, 3, 3 }, g9[3] = { 9, 9, 9 };
		x = 0.4, y = -0.3, z = 0.2;
		assert_int_equal(cfd_fraction_gauss(&pk, g3, 0.8, b, NULL, err, sizeof err), 0);
		assert_int_equal(cfd_fraction_gauss(&pk, g9, 0.8, a, NULL, err, sizeof err), 0);
		assert_true(fabs(b[1 + 3 * (1 + 3 * 1)] - a[4 + 9 * (4 + 9 * 4)]) < 1e-14);
	}
	assert_int_equal(cfd_fraction_gauss(&pk, n, 0.0, a, NULL, err, sizeof err), FR_EINVAL);
	assert_non_null(strstr(err, "filter width"));
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_overlap_closed_forms),
		cmocka_unit_test(test_overlap_pieces_sum_and_count),
		cmocka_unit_test(test_fraction_conserves_solid),
		cmocka_unit_test(test_points_agree_with_overlap_in_large_cells),
		cmocka_unit_test(test_fraction_rejects_bad_input),
		cmocka_unit_test(test_gauss_filter),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
