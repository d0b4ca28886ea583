/* test_cfd_pack.c -- the fluid through a generated pack (fines-free):
 * the Ergun pressure drop within 5% of the formula for the pack's measured
 * porosity and Sauter diameter, in the Darcy limit and with inertia, and
 * the Kozeny-Carman permeability within 10%, the Ergun check at the
 * paper's pore Re of about 4 with the Forchheimer term, and the pressure
 * drop's grid convergence on cells of 6 to 2 grain diameters.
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

/* Solve on cells of `cells` grain diameters (at pressure drop dp, or at
 * flow rate q if q > 0; brinkman as in cfd_params); returns the result. */
static struct cfd_result
run_full(double cells, enum cfd_drag drag, enum cfd_frac frac, int forch, double dp,
	 double q, int brinkman, double smooth)
{
	struct cfd_params p = {
		.lo = { 0, 0, 0 }, .hi = { pack.L[0], pack.L[1], pack.L[2] },
		.periodic = { 1, 1, 1 }, .frac = frac, .n_points = 64, .drag = drag,
		.mu = MU, .rho = RHO, .p_in = 1e5 + dp, .p_out = 1e5,
		.forchheimer = forch, .cg_tol = 1e-12, .brinkman = brinkman,
		.min_cell_d = 1.5,    /* cells of 2 grains are 1.97 Sauter diameters */
		.smooth = smooth,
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
	if (q > 0)
		assert_int_equal(cfd_solve_flow(c, q, &res, err, sizeof err), 0);
	else
		assert_int_equal(cfd_solve(c, &res, err, sizeof err), 0);
	/* the grid holds the pack's solid exactly */
	assert_true(fabs((1 - res.alpha_mean) / pack.solid - 1) < 1e-9);
	assert_true(res.div_max < 1e-10);
	cfd_free(c);
	return res;
}

static struct cfd_result
run(double cells, enum cfd_drag drag, enum cfd_frac frac, int forch, double dp)
{
	return run_full(cells, drag, frac, forch, dp, 0.0, 0, 0.0);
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

/* At the paper's pore Re (about 4: 200 mL/min of brine through 0.25 mm
 * grains), with the Forchheimer term on, as the planner asks: the Ergun
 * closure against the Ergun formula and the Carman closure against its
 * own formula (Macdonald's 180 and 1.8), both within 5%; in the Brinkman
 * mode the packed cells give the same to 1e-3 (k / h^2 is 1e-4). */
static void
test_ergun_at_the_papers_pore_re(void **state)
{
	const double phi = 1 - pack.solid, d = pack.d32, area = pack.L[1] * pack.L[2];
	const double u = 4.2 * MU / (RHO * d), q = u * area;
	struct cfd_plan_in in = { .d = d, .alpha = phi, .q = q, .w = pack.L[2],
				  .height = pack.L[1], .mu = MU, .rho = RHO, .h = 4 * D0,
				  .drag = CFD_DRAG_CARMAN };
	struct cfd_plan pl;

	(void)state;
	assert_int_equal(cfd_plan(&in, &pl, NULL, 0), 0);
	printf("plan: %s\n", pl.reason);
	assert_int_equal(pl.regime, CFD_REGIME_FORCHHEIMER);
	struct cfd_result e = run_full(4, CFD_DRAG_ERGUN_WENYU, CFD_FRAC_OVERLAP, 1, 100.0, q, 0, 0.0);
	struct cfd_result c = run_full(4, CFD_DRAG_CARMAN, CFD_FRAC_OVERLAP, 1, 100.0, q, 0, 0.0);
	struct cfd_result b = run_full(4, CFD_DRAG_CARMAN, CFD_FRAC_OVERLAP, 1, 100.0, q, 1, 0.0);
	double as = 1 - phi, p3 = phi * phi * phi;
	double we = ergun_grad(phi, d, u) * pack.L[0];
	double wc = (180 * MU * as * as * u / (p3 * d * d) + 1.8 * RHO * as * u * u / (p3 * d))
		  * pack.L[0];
	printf("pore Re %.2f (largest cell %.2f), inertial share %.3f: Ergun closure dP %.4g Pa "
	       "vs Ergun %.4g Pa (1 %+.2f%%); Carman closure dP %.4g Pa vs its formula %.4g Pa "
	       "(1 %+.2f%%), %d Picard passes; Brinkman mode 1 %+.1e\n", RHO * d * u / MU,
	       e.re_max, pl.inertia, e.dp, we, 100 * (e.dp / we - 1), c.dp, wc,
	       100 * (c.dp / wc - 1), c.picard_iters, b.dp / c.dp - 1);
	assert_true(fabs(RHO * d * u / MU - 4.2) < 1e-9);
	assert_true(fabs(e.dp / we - 1) < 0.05);
	assert_true(fabs(c.dp / wc - 1) < 0.05);
	assert_true(fabs(b.dp / c.dp - 1) < 1e-3);
	assert_true(pl.inertia > 0.05);
}

/* The pressure drop at the paper's pore Re (Carman closure, Forchheimer
 * on) on cells of 6, 4, 3 and 2 grain diameters.  With the fraction as
 * the plain cell average, the averaging width is the cell, so refining
 * also changes what is averaged: the changes shrink from 6 to 3 grains
 * (observed order printed, about 1.3) and grow again at 2, where cells
 * start to see the pack's own heterogeneity (hence the 2-3 diameter rule).
 * With the fraction filtered to a fixed width (smooth = 2 d) the answer
 * no longer depends on the grid: all four agree within 0.1%, at which
 * level the pack's finite sample, not the grid, sets the differences, so
 * no order shows there.  The observed order p solves (f1 - f2) / (f2 -
 * f3) = (h1^p - h2^p) / (h2^p - h3^p) (the ratios are not constant). */
static double
order3(double h1, double h2, double h3, double f1, double f2, double f3)
{
	double lo = 0.05, hi = 8.0, want = (f1 - f2) / (f2 - f3);
	double glo = (pow(h1, lo) - pow(h2, lo)) / (pow(h2, lo) - pow(h3, lo));
	double ghi = (pow(h1, hi) - pow(h2, hi)) / (pow(h2, hi) - pow(h3, hi));

	if (!(want >= glo && want <= ghi))
		return NAN;    /* no order in (0.05, 8): not a convergent sequence */
	for (int it = 0; it < 200; it++) {
		double m = 0.5 * (lo + hi);
		double g = (pow(h1, m) - pow(h2, m)) / (pow(h2, m) - pow(h3, m));
		if (g < want)   /* g rises with m for h1 > h2 > h3 */
			lo = m;
		else
			hi = m;
	}
	return 0.5 * (lo + hi);
}

static void
test_grid_convergence_through_the_pack(void **state)
{
	const double cells[4] = { 6, 4, 3, 2 }, area = pack.L[1] * pack.L[2];
	const double q = 4.2 * MU / (RHO * pack.d32) * area;
	double dp[2][4];

	(void)state;
	for (int sm = 0; sm < 2; sm++) {
		for (int l = 0; l < 4; l++) {
			struct cfd_result r = run_full(cells[l], CFD_DRAG_CARMAN, CFD_FRAC_OVERLAP, 1,
						       100.0, q, 0, sm ? 2.0 * D0 : 0.0);
			dp[sm][l] = r.dp;
			printf("pack, %s, cells of %.0f grains (%2d along the flow): dP %.6g Pa",
			       sm ? "filtered to 2 d" : "cell average", cells[l],
			       (int)lround(pack.L[0] / (cells[l] * D0)), dp[sm][l]);
			if (l)
				printf(", change %+.3f%%", 100 * (dp[sm][l] / dp[sm][l - 1] - 1));
			double o = l < 2 ? NAN : order3(cells[l - 2], cells[l - 1], cells[l],
							dp[sm][l - 2], dp[sm][l - 1], dp[sm][l]);
			if (l >= 2 && isfinite(o))
				printf(", observed order %.2f", o);
			else if (l >= 2)
				printf(", no order (not a converging sequence)");
			printf("\n");
		}
	}
	/* cell average: converging from 6 to 3 grains, monotone */
	assert_true(fabs(dp[0][2] - dp[0][1]) < fabs(dp[0][1] - dp[0][0]));
	assert_true((dp[0][2] - dp[0][1]) * (dp[0][1] - dp[0][0]) > 0);
	double o = order3(cells[0], cells[1], cells[2], dp[0][0], dp[0][1], dp[0][2]);
	assert_true(o > 1.0 && o < 2.5);
	/* filtered: grid-independent within 0.1% from 6 down to 2 grains */
	double lo = dp[1][0], hi = dp[1][0];
	for (int l = 1; l < 4; l++) {
		lo = fmin(lo, dp[1][l]);
		hi = fmax(hi, dp[1][l]);
	}
	printf("filtered to 2 d: spread over the four grids %.3f%%\n", 100 * (hi / lo - 1));
	assert_true(hi / lo - 1 < 1e-3);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_ergun_pressure_drop),
		cmocka_unit_test(test_kozeny_carman_permeability),
		cmocka_unit_test(test_ergun_at_the_papers_pore_re),
		cmocka_unit_test(test_grid_convergence_through_the_pack),
		cmocka_unit_test(test_resolve_due_only_when_pack_changes),
	};
	return cmocka_run_group_tests(tests, setup, teardown);
}
