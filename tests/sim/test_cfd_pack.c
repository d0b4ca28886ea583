/* test_cfd_pack.c -- the fluid through a generated pack (fines-free):
 * the Ergun pressure drop within 5% of the formula for the pack's measured
 * porosity and Sauter diameter, in the Darcy limit and with inertia, and
 * the Kozeny-Carman permeability within 10%.
 *
 * The pack (test_cfd_packgen.h): about 3400 grains of 0.25 mm (uniform in
 * 0.85..1.15 of that), relaxed to no overlap at solid fraction 0.55 in a
 * periodic box 24 x 12 x 12 grain diameters; its porosity is 0.45.  The
 * fluid has the ports on the x faces and is periodic across y and z, like
 * the pack, so there are no wall layers. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <math.h>
#include <cmocka.h>
#include "cfd.h"
#include "err.h"
#include "test_cfd_packgen.h"

static const double MU = 1e-3, RHO = 1010.0, D0 = 250e-6;
static struct tpack pack;

static int
setup(void **state)
{
	const double L[3] = { 24 * D0, 12 * D0, 12 * D0 };

	(void)state;
	if (tp_make(&pack, L, D0, 0.55, 2026))
		return -1;
	printf("pack: %zu grains, d32 %.4g mm, porosity %.4f, largest overlap %.1e d after "
	       "%d passes\n", pack.n, pack.d32 * 1e3, 1 - pack.solid, pack.max_ov, pack.iters);
	return 0;
}

static int
teardown(void **state)
{
	(void)state;
	tp_free(&pack);
	return 0;
}

/* Solve on cells of `cells` grain diameters; returns the result. */
static struct cfd_result
run(double cells, enum cfd_drag drag, enum cfd_frac frac, int forch, double dp)
{
	struct cfd_params p = {
		.lo = { 0, 0, 0 }, .hi = { pack.L[0], pack.L[1], pack.L[2] },
		.periodic = { 1, 1, 1 }, .frac = frac, .n_points = 64, .drag = drag,
		.mu = MU, .rho = RHO, .p_in = 1e5 + dp, .p_out = 1e5,
		.forchheimer = forch, .cg_tol = 1e-12,
	};
	struct cfd_pack pk = { .n = pack.n, .x = pack.x, .y = pack.y, .z = pack.z,
			       .r = pack.r, .lo = { 0, 0, 0 },
			       .hi = { pack.L[0], pack.L[1], pack.L[2] }, .periodic = { 1, 1, 1 } };
	struct cfd_result res;
	char err[FR_ERRLEN];

	for (int a = 0; a < 3; a++)
		p.n[a] = (int)lround(pack.L[a] / (cells * D0));
	struct cfd *c = cfd_new(&p, err, sizeof err);
	assert_non_null(c);
	assert_int_equal(cfd_update_porosity(c, &pk, err, sizeof err), 1);
	assert_int_equal(cfd_solve(c, &res, err, sizeof err), 0);
	/* the grid holds the pack's solid exactly */
	assert_true(fabs((1 - res.alpha_mean) / pack.solid - 1) < 1e-9);
	assert_true(res.div_max < 1e-10);
	cfd_free(c);
	return res;
}

static double
ergun_grad(double phi, double d, double u)
{
	return 150 * MU * (1 - phi) * (1 - phi) * u / (phi * phi * phi * d * d)
	     + 1.75 * RHO * (1 - phi) * u * u / (phi * phi * phi * d);
}

static void
test_ergun_pressure_drop(void **state)
{
	const double phi = 1 - pack.solid, d = pack.d32, area = pack.L[1] * pack.L[2];

	(void)state;
	for (int cells = 3; cells <= 6; cells += 1) {
		if (cells == 5)
			continue;
		struct cfd_result r = run(cells, CFD_DRAG_ERGUN_WENYU, CFD_FRAC_OVERLAP, 0, 100.0);
		double u = r.q / area, want = ergun_grad(phi, d, u) * pack.L[0];
		printf("Ergun, Darcy limit, cells %d d (%s): dP %.4g Pa, Ergun at the run's U "
		       "%.4g Pa (1 %+.2f%%); k %.4g m2\n", cells, r.drag, r.dp, want,
		       100 * (r.dp / want - 1), r.k);
		assert_true(fabs(r.dp / want - 1) < 0.05);
	}
	/* with inertia: Re_p about 10, the quadratic term a sixth of the drop */
	struct cfd_result r = run(4, CFD_DRAG_ERGUN_WENYU, CFD_FRAC_OVERLAP, 1, 2.0e3);
	double u = r.q / area, want = ergun_grad(phi, d, u) * pack.L[0];
	double inert = 1.75 * RHO * (1 - phi) * u * u / (phi * phi * phi * d) * pack.L[0];
	printf("Ergun with inertia, cells 4 d: U %.4g m/s, Re_p %.1f, inertial share %.2f; "
	       "dP %.4g Pa vs Ergun %.4g Pa (1 %+.2f%%), %d Picard passes\n", u,
	       RHO * d * u / MU, inert / want, r.dp, want, 100 * (r.dp / want - 1),
	       r.picard_iters);
	assert_true(inert / want > 0.1);
	assert_true(fabs(r.dp / want - 1) < 0.05);
	/* the point count of eq. 5 gives the same to well within the target */
	struct cfd_result rp = run(4, CFD_DRAG_ERGUN_WENYU, CFD_FRAC_POINTS, 0, 100.0);
	struct cfd_result ro = run(4, CFD_DRAG_ERGUN_WENYU, CFD_FRAC_OVERLAP, 0, 100.0);
	printf("cells 4 d: k with points(64) / k with overlap = %.5f\n", rp.k / ro.k);
	assert_true(fabs(rp.k / ro.k - 1) < 0.01);
}

/* Kozeny-Carman is the Darcy limit of the Carman closure (constant 180);
 * the Ergun closure's 150 sits 20% above it, as the two formulas do. */
static void
test_kozeny_carman_permeability(void **state)
{
	const double phi = 1 - pack.solid, d = pack.d32;
	const double kc = phi * phi * phi * d * d / (180 * (1 - phi) * (1 - phi));

	(void)state;
	struct cfd_result r = run(4, CFD_DRAG_CARMAN, CFD_FRAC_OVERLAP, 0, 100.0);
	struct cfd_result e = run(4, CFD_DRAG_ERGUN_WENYU, CFD_FRAC_OVERLAP, 0, 100.0);
	struct cfd_result f = run(4, CFD_DRAG_DIFELICE, CFD_FRAC_OVERLAP, 0, 100.0);
	printf("Kozeny-Carman k %.4g m2 (%.1f D); %s: %.4g m2 (1 %+.2f%%); %s: 1 %+.2f%%; "
	       "%s: 1 %+.2f%%\n", kc, kc / 9.869233e-13, r.drag, r.k, 100 * (r.k / kc - 1),
	       e.drag, 100 * (e.k / kc - 1), f.drag, 100 * (f.k / kc - 1));
	assert_true(fabs(r.k / kc - 1) < 0.10);
}

/* A pack that barely moves needs no re-solve; one that loses grains does. */
static void
test_resolve_due_only_when_pack_changes(void **state)
{
	struct cfd_params p = {
		.n = { 6, 3, 3 }, .lo = { 0, 0, 0 }, .hi = { pack.L[0], pack.L[1], pack.L[2] },
		.periodic = { 1, 1, 1 }, .frac = CFD_FRAC_OVERLAP, .drag = CFD_DRAG_ERGUN_WENYU,
		.mu = MU, .rho = RHO, .p_in = 1e5 + 100, .p_out = 1e5, .resolve_tol = 0.01,
	};
	struct cfd_pack pk = { .n = pack.n, .x = pack.x, .y = pack.y, .z = pack.z,
			       .r = pack.r, .lo = { 0, 0, 0 },
			       .hi = { pack.L[0], pack.L[1], pack.L[2] }, .periodic = { 1, 1, 1 } };
	struct cfd_result res;
	char err[FR_ERRLEN];

	(void)state;
	struct cfd *c = cfd_new(&p, err, sizeof err);
	assert_non_null(c);
	assert_int_equal(cfd_update_porosity(c, &pk, err, sizeof err), 1);
	assert_int_equal(cfd_solve(c, &res, err, sizeof err), 0);
	for (size_t i = 0; i < pack.n; i++)
		pack.x[i] += 1e-3 * D0;
	assert_int_equal(cfd_update_porosity(c, &pk, err, sizeof err), 0);
	for (size_t i = 0; i < pack.n; i++)
		pack.x[i] -= 1e-3 * D0;
	pk.n = pack.n - pack.n / 50;   /* 2% of the grains gone */
	assert_int_equal(cfd_update_porosity(c, &pk, err, sizeof err), 1);
	cfd_free(c);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_ergun_pressure_drop),
		cmocka_unit_test(test_kozeny_carman_permeability),
		cmocka_unit_test(test_resolve_due_only_when_pack_changes),
	};
	return cmocka_run_group_tests(tests, setup, teardown);
}
