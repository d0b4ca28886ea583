/* test_cfd_mixture.c -- Kozeny-Carman on the solid mixture (cfd.h
 * cfd_fouled): the field the cfd-dem tier hands the flow for a pack
 * fouled by deposited fines.  Checked against the closed form
 *     k = alpha_f^3 / (5 S_v^2),  S_v = 6 (1 - alpha) / d + 6 phi / d_f,
 * through the grid's own per-cell Darcy k (cfd_perm after
 * cfd_set_fraction_k): bit for bit the clean closure without deposit,
 * 1e-12 relative at stated deposits, continuous and strictly falling from
 * no deposit up to the pores' cap (0.64 of the clean pores, fines.h), and
 * at the cap about alpha times the k of a cake of the fines, by the
 * closed-form ratio.  And the blocked-mode factor of a cell with shut
 * throats (cfd_blocked_factor) on hand-computed cases. */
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

#define NX 6
#define NY 2
#define NZ 2
#define NC (NX * NY * NZ)
#define MU 1e-3
#define D_F 10e-6               /* m, the scene's fines */
#define PHI_JAM 0.64            /* the fines' cap on a cell's pores (fines.h) */
#define PHI_CAKE 0.36           /* the cake's porosity (random close packing) */

static const double lo[3] = { 0, 0, 0 }, hi[3] = { 0.012, 0.004, 0.004 };

static double
cell_volume(void)
{
	return (hi[0] - lo[0]) / NX * (hi[1] - lo[1]) / NY * (hi[2] - lo[2]) / NZ;
}

static struct cfd *
grid(void)
{
	struct cfd_params p = {
		.n = { NX, NY, NZ }, .lo = { lo[0], lo[1], lo[2] },
		.hi = { hi[0], hi[1], hi[2] }, .frac = CFD_FRAC_OVERLAP,
		.drag = CFD_DRAG_CARMAN, .mu = MU, .rho = 1000.0,
		.p_in = 101325.0 + 1e3, .p_out = 101325.0,
	};
	char err[FR_ERRLEN];
	struct cfd *c = cfd_new(&p, err, sizeof err);

	assert_non_null(c);
	return c;
}

/* A pack of the tier's kind: alpha 0.36-0.46, Sauter d 540-660 um. */
static void
pack(double *alpha, double *d)
{
	for (int i = 0; i < NC; i++) {
		alpha[i] = 0.36 + 0.1 * (double)((i * 7) % NC) / NC;
		d[i] = 540e-6 + 120e-6 * (double)((i * 5) % NC) / NC;
	}
}

/* Carman's law on the mixture, written out. */
static double
mixture_kc(double alpha, double d, double dep, double vc)
{
	double phi = dep / vc, af = alpha - phi;
	double sv = 6.0 * (1.0 - alpha) / d + 6.0 * phi / D_F;

	return af * af * af / (5.0 * sv * sv);
}

/* The k of one cell through the grid, for a deposit dep (m3). */
static double
cell_k(struct cfd *c, double alpha, double d, double dep)
{
	double a[NC], dc[NC], dp[NC], af[NC], dm[NC];
	char err[FR_ERRLEN];

	for (int i = 0; i < NC; i++) {
		a[i] = alpha;
		dc[i] = d;
		dp[i] = dep;
	}
	cfd_fouled(NC, a, dc, 0.0, dp, cell_volume(), D_F, af, dm);
	assert_true(cfd_set_fraction_k(c, af, dm, 0.0, NULL, err, sizeof err) >= 0);
	return cfd_perm(c)[0];
}

/* No deposit: alpha and d handed on bit for bit, so the grid's k is the
 * clean closure's, byte for byte. */
static void
test_clean_is_bit_identical(void **state)
{
	double alpha[NC], d[NC], dep[NC], af[NC], dm[NC], k0[NC];
	struct cfd *c = grid();
	char err[FR_ERRLEN];

	(void)state;
	pack(alpha, d);
	memset(dep, 0, sizeof dep);
	cfd_fouled(NC, alpha, d, 0.0, dep, cell_volume(), D_F, af, dm);
	assert_memory_equal(af, alpha, sizeof af);
	assert_memory_equal(dm, d, sizeof dm);
	assert_true(cfd_set_fraction(c, alpha, d, 0.0, err, sizeof err) >= 0);
	memcpy(k0, cfd_perm(c), sizeof k0);
	assert_true(cfd_set_fraction_k(c, af, dm, 0.0, NULL, err, sizeof err) >= 0);
	assert_memory_equal(cfd_perm(c), k0, sizeof k0);
	/* and that is Kozeny-Carman on the grains, 5 S_g^-2 alpha^3 */
	for (int i = 0; i < NC; i++)
		assert_true(fabs(k0[i] / mixture_kc(alpha[i], d[i], 0.0, 1.0) - 1) < 1e-12);
	cfd_free(c);
}

/* Stated deposits, from one parcel's worth to the cap, in every cell at
 * once: the grid's k against the closed form, 1e-12 relative; and the
 * same as the grains' law at alpha_f times (S_g' / S_v)^2, S_g' = 6 (1 -
 * alpha_f) / d the surface the grains' law gives the fouled solid. */
static void
test_closed_form(void **state)
{
	static const double share[] = { 1e-6, 1e-3, 0.01, 0.1, 0.3, 0.6, 0.9, 1.0 };
	double alpha[NC], d[NC], dep[NC], af[NC], dm[NC];
	double vc = cell_volume(), worst = 0.0;
	struct cfd *c = grid();
	char err[FR_ERRLEN];

	(void)state;
	pack(alpha, d);
	for (size_t s = 0; s < sizeof share / sizeof share[0]; s++) {
		for (int i = 0; i < NC; i++)
			dep[i] = share[s] * PHI_JAM * alpha[i] * vc;
		cfd_fouled(NC, alpha, d, 0.0, dep, vc, D_F, af, dm);
		assert_true(cfd_set_fraction_k(c, af, dm, 0.0, NULL, err, sizeof err) >= 0);
		for (int i = 0; i < NC; i++) {
			double k = cfd_perm(c)[i], want = mixture_kc(alpha[i], d[i], dep[i], vc);
			double phi = dep[i] / vc, a = af[i];
			double sg = 6.0 * (1.0 - a) / d[i], sv = 6.0 * (1.0 - alpha[i]) / d[i]
				+ 6.0 * phi / D_F;
			double grains = a * a * a * d[i] * d[i] / (180.0 * (1 - a) * (1 - a));

			assert_true(fabs(a - (alpha[i] - phi)) < 1e-15);
			assert_true(fabs(k / want - 1) < 1e-12);
			assert_true(fabs(grains * (sg / sv) * (sg / sv) / want - 1) < 1e-12);
			worst = fmax(worst, fabs(k / want - 1));
		}
	}
	printf("mixture KC: the grid's k against the closed form, worst %.2e relative over "
	       "%zu deposits x %d cells\n", worst, sizeof share / sizeof share[0], NC);
	cfd_free(c);
}

/* From no deposit to the cap in fine steps: k strictly falls, no step
 * of 1/20000 of the cap moves ln k by more than the law's Lipschitz
 * bound allows (the old rule stepped k 20-200 times at the cap), the
 * first parcel costs continuously, and at the cap the
 * mixture's k over the cake's (Kozeny-Carman on d_f at PHI_CAKE) is the
 * closed form alpha^3 / (alpha + (1 - alpha) (d_f / d) / PHI_JAM)^2. */
static void
test_continuous_to_the_cap(void **state)
{
	static const double as[] = { 0.36, 0.40, 0.46 }, ds[] = { 300e-6, 600e-6, 900e-6 };
	const int steps = 20000;
	double vc = cell_volume();
	struct cfd *c = grid();

	(void)state;
	for (size_t ia = 0; ia < 3; ia++)
		for (size_t id = 0; id < 3; id++) {
			double a = as[ia], d = ds[id], cap = PHI_JAM * a * vc;
			double k0 = cell_k(c, a, d, 0.0), prev = k0, big = 1.0;

			for (int s = 1; s <= steps; s++) {
				double k = cell_k(c, a, d, cap * s / steps);

				assert_true(k < prev);
				big = fmax(big, prev / k);
				prev = k;
			}
			/* Lipschitz in the share phi: |d ln k / d phi| = 3 / alpha_f
			 * + 12 / (d_f S_v) <= 3 / ((1 - PHI_JAM) alpha) + 2 d / (d_f
			 * (1 - alpha)), so no step of dphi moves ln k by more */
			double lip = 3.0 / ((1 - PHI_JAM) * a) + 2.0 * d / (D_F * (1 - a));

			assert_true(log(big) <= lip * PHI_JAM * a / steps);
			/* a deposit of 1e-9 of the cap: k within 1e-6 of clean */
			assert_true(fabs(cell_k(c, a, d, 1e-9 * cap) / k0 - 1) < 1e-6);
			double r = D_F / d;
			double cake = D_F * D_F * PHI_CAKE * PHI_CAKE * PHI_CAKE
				/ (180.0 * (1 - PHI_CAKE) * (1 - PHI_CAKE));
			double want = a * a * a / ((a + (1 - a) * r / PHI_JAM)
						   * (a + (1 - a) * r / PHI_JAM));

			assert_true(fabs(prev / cake / want - 1) < 1e-12);
			assert_true(prev / cake > 0.8 * a && prev / cake < a);
			printf("alpha %.2f, d %3.0f um: k falls %.3g x to the cap, largest step "
			       "%.5f (bound %.5f); k_cap / k_cake %.4f\n", a, d * 1e6,
			       k0 / prev, big, exp(lip * PHI_JAM * a / steps), prev / cake);
		}
	cfd_free(c);
}

/* The blocked-mode factor (cfd_blocked_factor, cfd_cake_factor) on
 * hand-computed cases, d_f 10 um, the cake at 0.36, the least factor 1e-3:
 * - no plug (the coat is the mixture): 1 - b exactly, whatever b, where
 *   the cake is below it (alpha 0.35, d 600 um: cake (1/60)^2 0.36^3 /
 *   0.64^2 over 0.35^3 / 0.65^2 = 3.118e-4, held at 1e-3);
 * - all plug (b = 1): the cake's, at alpha 0.2, d 60 um (1/36) 0.046656 /
 *   0.4096 / (0.008 / 0.64) = 0.253125 exactly in decimals; at alpha 0.35,
 *   d 600 um the least factor 1e-3;
 * - a plug with a thinner coat: alpha 0.30, d 300 um for the mixture, 0.32
 *   and 400 um for the coat: k_coat / k_mix = 0.32^3 0.4^2 / 0.68^2 over
 *   0.3^3 0.3^2 / 0.7^2 = 2.286345707491421, times 1 - b = 0.4:
 *   0.9145382829965683 (the cake's 0.002296875 below it), and at b = 0.5
 *   above 1, so 1;
 * - a full cell (0.64 of alpha 0.35's pores as fines: alpha_f 0.126, d_mix
 *   0.874 / (0.65 / 600 um + 0.224 / 10 um) = 37.2 um): the mixture is
 *   tighter than the cake (its factor 3.14, held at 1), so 1 at any
 *   b: the cell's k is its mixture's. */
static void
test_blocked_factor(void **state)
{
	const double kmin = 1e-3, dfull = 0.874 / (0.65 / 600e-6 + 0.224 / D_F);

	(void)state;
	for (double b = 0.0; b <= 0.9; b += 0.1)
		assert_true(cfd_blocked_factor(0.35, 600e-6, 0.35, 600e-6, b, D_F, PHI_CAKE, kmin)
			    == 1.0 - b);
	assert_true(cfd_cake_factor(0.35, 600e-6, D_F, PHI_CAKE, kmin) == kmin);
	assert_true(cfd_blocked_factor(0.35, 600e-6, 0.35, 600e-6, 1.0, D_F, PHI_CAKE, kmin)
		    == kmin);
	assert_true(fabs(cfd_blocked_factor(0.2, 60e-6, 0.2, 60e-6, 1.0, D_F, PHI_CAKE, kmin)
			 / 0.253125 - 1) < 1e-12);
	assert_true(fabs(cfd_cake_factor(0.3, 300e-6, D_F, PHI_CAKE, kmin) / 0.002296875 - 1)
		    < 1e-12);
	assert_true(fabs(cfd_blocked_factor(0.30, 300e-6, 0.32, 400e-6, 0.6, D_F, PHI_CAKE, kmin)
			 / 0.9145382829965683 - 1) < 1e-12);
	assert_true(cfd_blocked_factor(0.30, 300e-6, 0.32, 400e-6, 0.5, D_F, PHI_CAKE, kmin)
		    == 1.0);
	assert_true(cfd_cake_factor(0.126, dfull, D_F, PHI_CAKE, kmin) == 1.0);
	for (double b = 0.0; b <= 1.0; b += 0.25)
		assert_true(cfd_blocked_factor(0.126, dfull, 0.2, 100e-6, b, D_F, PHI_CAKE, kmin)
			    == 1.0);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_clean_is_bit_identical),
		cmocka_unit_test(test_closed_form),
		cmocka_unit_test(test_continuous_to_the_cap),
		cmocka_unit_test(test_blocked_factor),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
