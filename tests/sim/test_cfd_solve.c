/* test_cfd_solve.c -- the pressure solve against exact answers: Darcy in a
 * uniform medium, layers in series (harmonic mean) and in parallel
 * (arithmetic mean), the Ergun quadratic in a uniform medium, fluid mass
 * per cell, the re-solve tolerance, grid convergence with the observed
 * order printed, and a slab of cells with shut throats (a permeability
 * factor from the effective-medium law) in series with the rest. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <math.h>
#include <cmocka.h>
#include "cfd.h"
#include "fines.h"
#include "err.h"

#define PI 3.14159265358979323846

static const double MU = 1e-3, RHO = 1010.0, D = 250e-6;

/* The paper's channel: 10 cm along the flow, 5 cm across, 0.4 cm wide. */
static struct cfd_params
base(int nx, int ny, int nz)
{
	struct cfd_params p = {
		.n = { nx, ny, nz }, .lo = { 0, 0, 0 }, .hi = { 0.10, 0.05, 0.004 },
		.frac = CFD_FRAC_OVERLAP, .drag = CFD_DRAG_ERGUN_WENYU,
		.mu = MU, .rho = RHO, .p_in = 101325.0 + 2000.0, .p_out = 101325.0,
		.cg_tol = 1e-12,
	};
	return p;
}

static double
darcy_k(double alpha)
{
	return MU / cfd_drag_resistivity(CFD_DRAG_ERGUN_WENYU, alpha, D, MU, RHO, 0.0);
}

static void
solve_uniform(int periodic_y, int periodic_z)
{
	struct cfd_params p = base(10, 6, 4);
	char err[FR_ERRLEN];
	struct cfd_result res;
	static double a[240];

	p.periodic[1] = periodic_y;
	p.periodic[2] = periodic_z;
	struct cfd *c = cfd_new(&p, err, sizeof err);
	assert_non_null(c);
	for (int i = 0; i < 240; i++)
		a[i] = 0.4;
	assert_int_equal(cfd_set_fraction(c, a, NULL, D, err, sizeof err), 1);
	assert_int_equal(cfd_solve(c, &res, err, sizeof err), 0);
	double k = darcy_k(0.4), dp = p.p_in - p.p_out, area = 0.05 * 0.004;
	double q = k * area * dp / (MU * 0.10);
	assert_true(fabs(res.q / q - 1) < 1e-10);
	assert_true(fabs(res.k / k - 1) < 1e-10);
	assert_true(fabs(res.kw / (k * 0.004) - 1) < 1e-10);
	assert_true(fabs(res.q_in / res.q_out - 1) < 1e-12);
	assert_true(res.div_max < 1e-10);
	assert_true(res.cg_resid < 1e-12);
	assert_string_equal(res.drag, "ergun-wen-yu (Gidaspow 1994)");
	/* the pressure is linear along the flow */
	const double *pr = cfd_pressure(c);
	for (int i = 0; i < 240; i++) {
		double x = ((i % 10) + 0.5) * 0.01;
		assert_true(fabs(pr[i] - (p.p_in - dp * x / 0.10)) < 1e-9 * dp);
	}
	cfd_free(c);
}

static void
test_uniform_is_exact_darcy(void **state)
{
	(void)state;
	solve_uniform(0, 0);
	solve_uniform(1, 0);
	solve_uniform(1, 1);
}

/* Layers along the flow add in series (harmonic mean); layers across it
 * in parallel (arithmetic mean).  Both exact with harmonic faces. */
static void
test_layers_take_harmonic_and_arithmetic_means(void **state)
{
	const double al[4] = { 0.30, 0.45, 0.38, 0.60 };
	char err[FR_ERRLEN];
	struct cfd_result res;
	static double a[8 * 4 * 4];

	(void)state;
	for (int axis = 0; axis < 3; axis++) {
		struct cfd_params p = base(8, 4, 4);
		struct cfd *c = cfd_new(&p, err, sizeof err);
		double sum = 0.0;
		assert_non_null(c);
		for (int i = 0; i < 128; i++) {
			int idx[3] = { i % 8, (i / 8) % 4, i / 32 };
			int layer = axis == 0 ? idx[0] / 2 : idx[axis];
			a[i] = al[layer];
		}
		for (int l = 0; l < 4; l++)
			sum += axis == 0 ? 1.0 / darcy_k(al[l]) : darcy_k(al[l]);
		double want = axis == 0 ? 4.0 / sum : sum / 4.0;
		assert_int_equal(cfd_set_fraction(c, a, NULL, D, err, sizeof err), 1);
		assert_int_equal(cfd_solve(c, &res, err, sizeof err), 0);
		printf("layers %s: k %.6e m2, %s mean %.6e m2 (1 %+.1e), %d CG iterations\n",
		       axis == 0 ? "along x" : axis == 1 ? "along y" : "along z", res.k,
		       axis == 0 ? "harmonic" : "arithmetic", want, res.k / want - 1, res.cg_iters);
		assert_true(fabs(res.k / want - 1) < 1e-10);
		assert_true(res.div_max < 1e-10);
		cfd_free(c);
	}
}

/* With the Ergun inertial term, -dP/L = a U + b U^2 in a uniform medium:
 * U = (sqrt(a^2 + 4 b G) - a) / (2 b). */
static void
test_forchheimer_uniform_is_exact_ergun(void **state)
{
	struct cfd_params p = base(10, 3, 3);
	char err[FR_ERRLEN];
	struct cfd_result res;
	static double a[90];
	const double al = 0.42, as = 1 - al;

	(void)state;
	p.forchheimer = 1;
	p.p_in = p.p_out + 2e5;   /* strong enough that inertia is a fifth */
	struct cfd *c = cfd_new(&p, err, sizeof err);
	assert_non_null(c);
	for (int i = 0; i < 90; i++)
		a[i] = al;
	assert_int_equal(cfd_set_fraction(c, a, NULL, D, err, sizeof err), 1);
	assert_int_equal(cfd_solve(c, &res, err, sizeof err), 0);
	double ca = 150 * MU * as * as / (al * al * al * D * D);
	double cb = 1.75 * RHO * as / (al * al * al * D);
	double g = 2e5 / 0.10, u = (sqrt(ca * ca + 4 * cb * g) - ca) / (2 * cb);
	double urun = res.q / (0.05 * 0.004);
	printf("Ergun uniform: U %.6e m/s (exact %.6e, 1 %+.1e), inertial share %.2f, "
	       "Re_p %.1f, %d Picard passes\n", urun, u, urun / u - 1,
	       cb * u / (ca + cb * u), RHO * D * u / MU, res.picard_iters);
	assert_true(fabs(urun / u - 1) < 1e-8);
	assert_true(cb * u / (ca + cb * u) > 0.1);
	cfd_free(c);
}

/* The same uniform medium driven to an inertial share of 0.95 (pore Re
 * about 950, Burke-Plummer's end of Ergun's law; the rig's pump reaches
 * pore Re over 1000 with 3 mm grains): the Picard loop still lands on
 * the exact U, in few passes.  Plain Picard closes in by the share per
 * pass, 0.95^200 = 3.5e-5, and stopped with "did not settle in 200
 * passes" (a cfd-dem stress case at 868 mL/min met it). */
static void
test_forchheimer_near_burke_plummer(void **state)
{
	struct cfd_params p = base(10, 3, 3);
	char err[FR_ERRLEN];
	struct cfd_result res;
	static double a[90];
	const double al = 0.42, as = 1 - al, m = 0.95;
	double ca = 150 * MU * as * as / (al * al * al * D * D);
	double cb = 1.75 * RHO * as / (al * al * al * D);
	double u = m / (1 - m) * ca / cb, g = ca * u + cb * u * u;

	(void)state;
	p.forchheimer = 1;
	p.p_in = p.p_out + g * 0.10;
	struct cfd *c = cfd_new(&p, err, sizeof err);
	assert_non_null(c);
	for (int i = 0; i < 90; i++)
		a[i] = al;
	assert_int_equal(cfd_set_fraction(c, a, NULL, D, err, sizeof err), 1);
	if (cfd_solve(c, &res, err, sizeof err) != 0)
		fail_msg("%s", err);
	double urun = res.q / (0.05 * 0.004);
	printf("Ergun at share %.2f: U %.6e m/s (exact %.6e, 1 %+.1e), Re_p %.0f, "
	       "%d Picard passes\n", m, urun, u, urun / u - 1, RHO * D * u / MU,
	       res.picard_iters);
	assert_true(fabs(urun / u - 1) < 1e-8);
	assert_true(res.picard_iters <= 40);
	cfd_free(c);
}

/* A random field on a grid: net outflow of every cell is the CG residual
 * (<= 1e-12 of the throughput here), and what enters leaves. */
static void
test_mass_conserved_per_cell(void **state)
{
	struct cfd_params p = base(24, 12, 6);
	char err[FR_ERRLEN];
	struct cfd_result res;
	static double a[24 * 12 * 6];
	uint64_t s = 12345;

	(void)state;
	p.periodic[1] = 1;
	struct cfd *c = cfd_new(&p, err, sizeof err);
	assert_non_null(c);
	for (size_t i = 0; i < 24 * 12 * 6; i++) {
		s = s * 6364136223846793005ULL + 1442695040888963407ULL;
		a[i] = 0.3 + 0.5 * (double)(s >> 11) * 0x1.0p-53;
	}
	assert_int_equal(cfd_set_fraction(c, a, NULL, D, err, sizeof err), 1);
	assert_int_equal(cfd_solve(c, &res, err, sizeof err), 0);
	printf("random field 24x12x6: %d CG iterations to relative residual %.1e; "
	       "max cell imbalance %.1e of Q; Q_in/Q_out - 1 = %.1e\n", res.cg_iters,
	       res.cg_resid, res.div_max, res.q_in / res.q_out - 1);
	assert_true(res.cg_resid < 1e-12);
	assert_true(res.div_max < 1e-11);
	assert_true(fabs(res.q_in / res.q_out - 1) < 1e-11);
	cfd_free(c);
}

/* A re-solve is due only when some cell's k moved past resolve_tol. */
static void
test_resolve_only_past_tolerance(void **state)
{
	struct cfd_params p = base(6, 3, 3);
	char err[FR_ERRLEN];
	struct cfd_result res;
	static double a[54];

	(void)state;
	p.resolve_tol = 0.02;
	struct cfd *c = cfd_new(&p, err, sizeof err);
	assert_non_null(c);
	for (int i = 0; i < 54; i++)
		a[i] = 0.40;
	assert_int_equal(cfd_set_fraction(c, a, NULL, D, err, sizeof err), 1);
	assert_int_equal(cfd_solve(c, &res, err, sizeof err), 0);
	/* dln k / d alpha = 3 / alpha + 2 / (1 - alpha) = 10.8 at 0.4 */
	a[17] = 0.4010;     /* k up 1.1% */
	assert_int_equal(cfd_set_fraction(c, a, NULL, D, err, sizeof err), 0);
	a[17] = 0.4030;     /* k up 3.3% */
	assert_int_equal(cfd_set_fraction(c, a, NULL, D, err, sizeof err), 1);
	assert_int_equal(cfd_solve(c, &res, err, sizeof err), 0);
	assert_int_equal(cfd_set_fraction(c, a, NULL, D, err, sizeof err), 0);
	/* grain size counts too: k ~ d^2 */
	assert_int_equal(cfd_set_fraction(c, a, NULL, D * 1.02, err, sizeof err), 1);
	a[0] = 1.5;
	assert_int_equal(cfd_set_fraction(c, a, NULL, D, err, sizeof err), FR_EINVAL);
	assert_non_null(strstr(err, "cell 0"));
	cfd_free(c);
}

static void
test_bad_parameters_are_refused(void **state)
{
	struct cfd_params p = base(4, 4, 4);
	char err[FR_ERRLEN];

	(void)state;
	p.mu = 0;
	assert_null(cfd_new(&p, err, sizeof err));
	assert_non_null(strstr(err, "mu = 0"));
	p = base(4, 0, 4);
	assert_null(cfd_new(&p, err, sizeof err));
	assert_non_null(strstr(err, "axis 1"));
	p = base(4, 4, 4);
	p.p_in = p.p_out;
	assert_null(cfd_new(&p, err, sizeof err));
	assert_non_null(strstr(err, "p_in"));
	/* cells narrower than two grains are refused for a pack */
	p = base(4, 4, 8);   /* 0.5 mm in z: two grains of 0.25 mm is the limit */
	p.min_cell_d = 3.0;
	struct cfd *c = cfd_new(&p, err, sizeof err);
	double x = 0.05, y = 0.025, z = 0.002, r = D / 2;
	struct cfd_pack pk = { .n = 1, .x = &x, .y = &y, .z = &z, .r = &r,
			       .lo = { 0, 0, 0 }, .hi = { 0.10, 0.05, 0.004 } };
	assert_int_equal(cfd_update_porosity(c, &pk, err, sizeof err), FR_EINVAL);
	assert_non_null(strstr(err, "grain diameters"));
	pk.hi[2] = 0.005;
	assert_int_equal(cfd_update_porosity(c, &pk, err, sizeof err), FR_EINVAL);
	assert_non_null(strstr(err, "pack axis 2"));
	cfd_free(c);
}

/* A smooth fluid fraction along the flow, alpha = 0.35 + 0.25 (x / L)^2
 * (not periodic: over a whole period the midpoint rule is spectral and
 * shows no order): the exact resistance is the integral of R(alpha(x)) dx, and the
 * cell-centred scheme with harmonic faces is its midpoint rule, second
 * order.  Then a field varying across the flow too, with the order from
 * three grids (Richardson), since no closed form exists there. */
static double
alpha_at(double x, double y)
{
	double f = x / 0.10;

	return 0.35 + 0.25 * f * f + 0.08 * cos(2 * PI * y / 0.05) * f;
}

static double
solve_field(int nx, int ny, int two_d, int *iters)
{
	struct cfd_params p = base(nx, two_d ? ny : 1, 1);
	static double a[512 * 256];
	char err[FR_ERRLEN];
	struct cfd_result res;

	struct cfd *c = cfd_new(&p, err, sizeof err);
	assert_non_null(c);
	for (int j = 0; j < p.n[1]; j++)
		for (int i = 0; i < nx; i++) {
			double x = (i + 0.5) * 0.10 / nx, y = (j + 0.5) * 0.05 / p.n[1];
			a[i + nx * j] = two_d ? alpha_at(x, y) : alpha_at(x, 0.0125);
		}
	assert_int_equal(cfd_set_fraction(c, a, NULL, D, err, sizeof err), 1);
	assert_int_equal(cfd_solve(c, &res, err, sizeof err), 0);
	*iters = res.cg_iters;
	cfd_free(c);
	return res.k;
}

static void
test_grid_convergence_order(void **state)
{
	double exact = 0.0, e[5], k3[5];
	int it, its[5];

	(void)state;
	/* 1-D: cos(2 pi y / W) vanishes at y = W / 4 */
	for (int i = 0; i < 4000; i++) {
		static const double gx[2] = { -0.5773502691896257, 0.5773502691896257 };
		for (int g = 0; g < 2; g++) {
			double x = (i + 0.5 + 0.5 * gx[g]) * 0.10 / 4000;
			exact += 0.5 * (0.10 / 4000) * cfd_drag_resistivity(CFD_DRAG_ERGUN_WENYU,
				alpha_at(x, 0.0125), D, MU, RHO, 0) / MU;
		}
	}
	exact = 0.10 / exact;    /* k = L / integral of 1/k */
	for (int l = 0; l < 5; l++) {
		int nx = 8 << l;
		e[l] = fabs(solve_field(nx, 1, 0, &it) / exact - 1);
		if (l)
			printf("1-D smooth alpha, nx %4d: error %.3e, observed order %.3f\n", nx,
			       e[l], log(e[l - 1] / e[l]) / log(2));
		else
			printf("1-D smooth alpha, nx %4d: error %.3e\n", nx, e[l]);
	}
	for (int l = 1; l < 5; l++)
		assert_true(fabs(log(e[l - 1] / e[l]) / log(2) - 2.0) < 0.1);
	for (int l = 0; l < 4; l++)
		k3[l] = solve_field(16 << l, 8 << l, 1, &its[l]);
	for (int l = 2; l < 4; l++) {
		double ord = log(fabs(k3[l - 2] - k3[l - 1]) / fabs(k3[l - 1] - k3[l])) / log(2);
		printf("2-D smooth alpha, %3d x %3d (%d CG iterations): k %.8e m2, observed "
		       "order %.3f\n", 16 << l, 8 << l, its[l], k3[l], ord);
		assert_true(fabs(ord - 2.0) < 0.25);
	}
}

static void
test_closures_named_and_limits(void **state)
{
	(void)state;
	/* Carman's Darcy limit is Kozeny-Carman exactly */
	for (double al = 0.3; al < 0.75; al += 0.05) {
		double kc = al * al * al * D * D / (180 * (1 - al) * (1 - al));
		double k = MU / cfd_drag_resistivity(CFD_DRAG_CARMAN, al, D, MU, RHO, 0);
		assert_true(fabs(k / kc - 1) < 1e-12);
	}
	/* Wen-Yu in the dilute limit is Stokes drag on each grain:
	 * n 3 pi mu d u_f = 18 mu alpha_s u_f / d^2, R = that / alpha^2 / alpha ... */
	double as = 1e-6, al = 1 - as;
	double stokes = 18 * MU * as / (D * D);
	assert_true(fabs(cfd_drag_resistivity(CFD_DRAG_ERGUN_WENYU, al, D, MU, RHO, 0) / stokes - 1)
		    < 1e-4);
	/* Di Felice at low Re: 0.96 of Stokes (its Cd is (4.8)^2/Re), alpha^-4.7 */
	double df = cfd_drag_resistivity(CFD_DRAG_DIFELICE, 0.36, D, MU, RHO, 0);
	double er = cfd_drag_resistivity(CFD_DRAG_ERGUN_WENYU, 0.36, D, MU, RHO, 0);
	printf("R at alpha 0.36, Re 0: di-felice / ergun = %.3f\n", df / er);
	assert_true(fabs(df / (17.28 * MU * 0.64 * pow(0.36, -4.7) / (D * D)) - 1) < 1e-12);
	assert_true(cfd_drag_resistivity(CFD_DRAG_ERGUN_WENYU, 1.0, D, MU, RHO, 1.0) == 0.0);
	/* inertia raises R */
	assert_true(cfd_drag_resistivity(CFD_DRAG_DIFELICE, 0.4, D, MU, RHO, 0.1) > df * 0.5);
	assert_true(cfd_drag_resistivity(CFD_DRAG_ERGUN_WENYU, 0.4, D, MU, RHO, 0.1)
		    > cfd_drag_resistivity(CFD_DRAG_ERGUN_WENYU, 0.4, D, MU, RHO, 0.0));
	assert_non_null(strstr(cfd_drag_name(CFD_DRAG_DIFELICE), "Di Felice"));
	assert_non_null(strstr(cfd_drag_name(CFD_DRAG_CARMAN), "180"));
}

/* At a set flow rate: Darcy's dP = mu Q L / (k A) in one step, and the
 * Ergun quadratic's dP = L (a U + b U^2) by secant steps; the pore Re and
 * the Brinkman weight k / h^2 are reported. */
static void
test_set_flow_rate(void **state)
{
	struct cfd_params p = base(10, 3, 3);
	char err[FR_ERRLEN];
	struct cfd_result res;
	static double a[90];
	const double al = 0.42, as = 1 - al, area = 0.05 * 0.004;
	const double q = 200e-6 / 60;   /* 200 mL/min */

	(void)state;
	for (int forch = 0; forch < 2; forch++) {
		p.forchheimer = forch;
		struct cfd *c = cfd_new(&p, err, sizeof err);
		assert_non_null(c);
		for (int i = 0; i < 90; i++)
			a[i] = al;
		assert_int_equal(cfd_set_fraction(c, a, NULL, D, err, sizeof err), 1);
		assert_int_equal(cfd_solve_flow(c, q, &res, err, sizeof err), 0);
		double u = q / area;
		double ca = 150 * MU * as * as / (al * al * al * D * D);
		double cb = forch ? 1.75 * RHO * as / (al * al * al * D) : 0.0;
		double want = 0.10 * (ca * u + cb * u * u);
		printf("Q = 200 mL/min, %s: dP %.6g Pa (exact %.6g, 1 %+.1e), pore Re %.3f, "
		       "k/h^2 %.1e, %zu capped cells\n", forch ? "Ergun" : "Darcy", res.dp, want,
		       res.dp / want - 1, res.re_max, res.brinkman_max, res.n_capped);
		assert_true(fabs(res.dp / want - 1) < 1e-8);
		assert_true(fabs(res.q / q - 1) < 1e-9);
		assert_true(fabs(res.re_max / (RHO * D * u / MU) - 1) < 1e-6);
		assert_int_equal(res.n_capped, 0);
		assert_true(res.brinkman_max < 1e-4);
		cfd_free(c);
	}
	/* an empty cell is capped at the slot permeability h^2 / 12 */
	struct cfd *c = cfd_new(&p, err, sizeof err);
	for (int i = 0; i < 90; i++)
		a[i] = i == 45 ? 1.0 : al;
	assert_int_equal(cfd_set_fraction(c, a, NULL, D, err, sizeof err), 1);
	assert_int_equal(cfd_solve(c, &res, err, sizeof err), 0);
	assert_int_equal(res.n_capped, 1);
	double hmin = 0.004 / 3;
	assert_true(fabs(cfd_perm(c)[45] / (hmin * hmin / 12) - 1) < 1e-12);
	assert_int_equal(cfd_solve_flow(c, -1.0, &res, err, sizeof err), FR_EINVAL);
	assert_non_null(strstr(err, "flow rate -1"));
	cfd_free(c);
}

/* Both preconditioners reach the same pressure; the multigrid V-cycle in
 * a fraction of the iterations, and its count barely grows with the grid
 * while one Gauss-Seidel sweep's grows with the grid's side. */
static void
test_preconditioners_agree(void **state)
{
	static double a[128 * 64 * 6];
	char err[FR_ERRLEN];
	int its[2][2];
	double k[2][2];

	(void)state;
	for (int g = 0; g < 2; g++) {
		int nx = 64 << g, ny = 32 << g;
		uint64_t s = 99;
		for (int i = 0; i < nx * ny * 6; i++) {
			s = s * 6364136223846793005ULL + 1442695040888963407ULL;
			a[i] = 0.35 + 0.2 * (double)(s >> 11) * 0x1.0p-53;
		}
		for (int m = 0; m < 2; m++) {
			struct cfd_params p = base(nx, ny, 6);
			struct cfd_result res;
			p.precond = m ? CFD_PRECOND_SGS : CFD_PRECOND_MG;
			struct cfd *c = cfd_new(&p, err, sizeof err);
			assert_non_null(c);
			assert_int_equal(cfd_set_fraction(c, a, NULL, D, err, sizeof err), 1);
			assert_int_equal(cfd_solve(c, &res, err, sizeof err), 0);
			its[g][m] = res.cg_iters;
			k[g][m] = res.k;
			assert_true(res.cg_resid < 1e-12);
			cfd_free(c);
		}
		printf("random field %d x %d x 6: CG iterations to 1e-12: multigrid %d, SGS %d; "
		       "k agree to %.1e\n", nx, ny, its[g][0], its[g][1], k[g][0] / k[g][1] - 1);
		assert_true(fabs(k[g][0] / k[g][1] - 1) < 1e-10);
		assert_true(its[g][0] * 3 < its[g][1]);
	}
	assert_true(its[1][0] < 1.5 * its[0][0]);
}

/* The velocity field: in a uniform channel U = (Q / A, 0, 0) in every
 * cell; in a random field each cell's outward fluxes add up to the solver
 * residual, a face carries the same flux from both sides, the x velocity
 * of every cross-section carries Q, and nothing is given before a solve. */
static void
test_velocity_is_flux_consistent(void **state)
{
	enum { NX = 24, NY = 12, NZ = 6, NC = NX * NY * NZ };
	static double a[NC], u[3 * NC], f[6 * NC];
	char err[FR_ERRLEN];
	struct cfd_result res;
	uint64_t s = 777;

	(void)state;
	for (int rnd = 0; rnd < 2; rnd++) {
		struct cfd_params p = base(NX, NY, NZ);
		p.periodic[1] = rnd;
		struct cfd *c = cfd_new(&p, err, sizeof err);
		assert_non_null(c);
		assert_int_equal(cfd_velocity(c, u), FR_EINVAL);
		assert_int_equal(cfd_flux(c, f), FR_EINVAL);
		for (int i = 0; i < NC; i++) {
			s = s * 6364136223846793005ULL + 1442695040888963407ULL;
			a[i] = rnd ? 0.3 + 0.5 * (double)(s >> 11) * 0x1.0p-53 : 0.4;
		}
		assert_int_equal(cfd_set_fraction(c, a, NULL, D, err, sizeof err), 1);
		assert_int_equal(cfd_solve(c, &res, err, sizeof err), 0);
		/* later port changes do not touch the last solution's field */
		assert_int_equal(cfd_set_ports(c, p.p_in + 5000.0, p.p_out, err, sizeof err), 0);
		assert_int_equal(cfd_velocity(c, u), 0);
		assert_int_equal(cfd_flux(c, f), 0);
		const double area = 0.05 * 0.004, q = res.q, ua = q / area;
		const double ax = area / (NY * NZ);
		double worst = 0.0, qsec[NX] = { 0 };
		for (int i = 0; i < NC; i++) {
			double net = 0.0;
			for (int k = 0; k < 6; k++)
				net += f[6 * i + k];
			worst = fmax(worst, fabs(net) / q);
			qsec[i % NX] += u[3 * i] * ax;
			if (!rnd) {
				assert_true(fabs(u[3 * i] / ua - 1) < 1e-10);
				assert_true(fabs(u[3 * i + 1]) < 1e-10 * ua);
				assert_true(fabs(u[3 * i + 2]) < 1e-10 * ua);
			}
			/* the +x face of i is the -x face of i + 1 */
			if (i % NX < NX - 1)
				assert_true(fabs(f[6 * i + 1] + f[6 * (i + 1)]) <= 1e-13 * q);
		}
		/* U_x at a cell is the mean of its two faces, so a section's sum
		 * is the mean of two face sections' fluxes: Q to the residual */
		for (int i = 0; i < NX; i++)
			assert_true(fabs(qsec[i] / q - 1) < 1e-10);
		printf("velocity, %s field: max cell imbalance %.1e of Q, U_x at the first "
		       "cell %.6e m/s (Q/A %.6e)\n", rnd ? "random" : "uniform", worst, u[0], ua);
		assert_true(worst < 1e-11);
		cfd_free(c);
	}
}


/* Pore blocking end to end: two slices of cells across the flow with a
 * share p = 0.2 of their throats shut, z = 4: the law gives k / k0 = 1 -
 * p z / (z - 2) = 0.6 there, and the solved flow has the series
 * permeability L / (sum h / k) of the slices.  The factor is checked,
 * asks for a re-solve past the tolerance, and 1 puts the clean k back. */
static void
test_perm_factor_in_series(void **state)
{
	(void)state;
	struct cfd_params p = base(10, 6, 4);
	char err[FR_ERRLEN];
	struct cfd_result res;
	static double a[240], kf[240];
	struct cfd *c = cfd_new(&p, err, sizeof err);

	assert_non_null(c);
	double f = fines_emt_perm(0.2, 4.0, 1e-3);
	assert_true(fabs(f - 0.6) < 1e-15);
	for (int i = 0; i < 240; i++) {
		a[i] = 0.4;
		kf[i] = (i % 10 == 3 || i % 10 == 4) ? f : 1.0;
	}
	assert_int_equal(cfd_set_fraction(c, a, NULL, D, err, sizeof err), 1);
	assert_int_equal(cfd_solve(c, &res, err, sizeof err), 0);
	double k0 = darcy_k(0.4);
	assert_true(fabs(res.k / k0 - 1) < 1e-10);
	assert_int_equal(cfd_set_fraction_k(c, a, NULL, D, kf, err, sizeof err), 1);
	assert_true(fabs(cfd_perm(c)[3] / (f * k0) - 1) < 1e-12);
	assert_int_equal(cfd_solve(c, &res, err, sizeof err), 0);
	double want = k0 * 10.0 / (8.0 + 2.0 / f);
	printf("shut throats: k %.6g m2 solved, series law %.6g (clean %.6g)\n", res.k, want, k0);
	assert_true(fabs(res.k / want - 1) < 1e-9);
	/* the same factor again: the solution stands; back to 1: re-solve */
	assert_int_equal(cfd_set_fraction_k(c, a, NULL, D, kf, err, sizeof err), 0);
	assert_int_equal(cfd_set_fraction_k(c, a, NULL, D, NULL, err, sizeof err), 1);
	assert_true(fabs(cfd_perm(c)[3] / k0 - 1) < 1e-12);
	kf[7] = 0.0;
	assert_int_equal(cfd_set_fraction_k(c, a, NULL, D, kf, err, sizeof err), FR_EINVAL);
	assert_non_null(strstr(err, "cell 7"));
	kf[7] = 1.5;
	assert_int_equal(cfd_set_fraction_k(c, a, NULL, D, kf, err, sizeof err), FR_EINVAL);
	cfd_free(c);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_uniform_is_exact_darcy),
		cmocka_unit_test(test_layers_take_harmonic_and_arithmetic_means),
		cmocka_unit_test(test_forchheimer_uniform_is_exact_ergun),
		cmocka_unit_test(test_forchheimer_near_burke_plummer),
		cmocka_unit_test(test_mass_conserved_per_cell),
		cmocka_unit_test(test_resolve_only_past_tolerance),
		cmocka_unit_test(test_bad_parameters_are_refused),
		cmocka_unit_test(test_grid_convergence_order),
		cmocka_unit_test(test_closures_named_and_limits),
		cmocka_unit_test(test_set_flow_rate),
		cmocka_unit_test(test_preconditioners_agree),
		cmocka_unit_test(test_velocity_is_flux_consistent),
		cmocka_unit_test(test_perm_factor_in_series),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
