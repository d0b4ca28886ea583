/* test_cfd_plan.c -- the regime planner: the paper's flow (pore Re about
 * 4: Darcy-Forchheimer), a slow viscous one (Darcy-Brinkman, said with its
 * number), an open cell (Brinkman term solved), one past pore Re 150 (the
 * mean flow with Ergun's drag, said so) and bad input. */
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

static struct cfd_plan_in
paper(void)
{
	struct cfd_plan_in in = {
		.d = 250e-6, .alpha = 0.4, .q = 200e-6 / 60, .w = 0.004, .height = 0.05,
		.mu = 1e-3, .rho = 1010.0, .h = 1e-3, .drag = CFD_DRAG_ERGUN_WENYU,
	};
	return in;
}

static void
test_paper_flow_is_forchheimer(void **state)
{
	struct cfd_plan_in in = paper();
	struct cfd_plan pl;
	char err[FR_ERRLEN];

	(void)state;
	assert_int_equal(cfd_plan(&in, &pl, err, sizeof err), 0);
	printf("paper's flow: %s\n", pl.reason);
	double u = in.q / (0.004 * 0.05), re = 1010.0 * 250e-6 * u / 1e-3;
	double lch = 0.004 * 0.05 / (2 * 0.054), x = 1.75 * re / (150 * 0.6);
	assert_true(fabs(pl.re_pore / re - 1) < 1e-12);
	assert_true(fabs(pl.re_pore - 4.21) < 0.01);
	assert_true(fabs(pl.re_channel / (1010.0 * u * lch / 1e-3) - 1) < 1e-12);
	assert_true(pl.re_channel > 25 && pl.re_channel < 35);   /* "about 30" */
	assert_true(fabs(pl.inertia / (x / (1 + x)) - 1) < 1e-12);
	assert_int_equal(pl.regime, CFD_REGIME_FORCHHEIMER);
	assert_int_equal(pl.forchheimer, 1);
	assert_int_equal(pl.brinkman, 0);
	assert_true(pl.weight < 1e-4);
	assert_non_null(strstr(pl.reason, "Darcy-Forchheimer: pore Re 4.21"));
	assert_non_null(strstr(pl.reason, "Brinkman term dropped"));
	assert_null(strchr(pl.reason, '\n'));
}

static void
test_slow_viscous_flow_is_darcy_brinkman(void **state)
{
	struct cfd_plan_in in = paper();
	struct cfd_plan pl;

	(void)state;
	in.mu = 20e-3;
	in.q = 50e-6 / 60;     /* pore Re 0.053 */
	assert_int_equal(cfd_plan(&in, &pl, NULL, 0), 0);
	printf("20 mPa s at 50 mL/min: %s\n", pl.reason);
	assert_int_equal(pl.regime, CFD_REGIME_DARCY_BRINKMAN);
	assert_int_equal(pl.forchheimer, 0);
	assert_non_null(strstr(pl.reason, "steady Darcy-Brinkman: pore Re 0.0526 far below 1"));
	assert_true(pl.inertia < 2e-3);
	/* an open cell: the Brinkman term is solved */
	in.alpha_max = 1.0;
	assert_int_equal(cfd_plan(&in, &pl, NULL, 0), 0);
	assert_int_equal(pl.brinkman, 1);
	assert_true(isinf(pl.weight));
	assert_non_null(strstr(pl.reason, "Brinkman term solved"));
	/* a loose cell, alpha 0.9 (Wen-Yu): k / h^2 past 1e-3 too */
	in.alpha_max = 0.9;
	assert_int_equal(cfd_plan(&in, &pl, NULL, 0), 0);
	printf("most open cell at alpha 0.9: k/h^2 %.3g, brinkman %d\n", pl.weight, pl.brinkman);
	assert_int_equal(pl.brinkman, pl.weight > 1e-3);
}

/* Above pore Re 150 the pores' flow is unsteady; the cells' mean flow is
 * still solved, with Ergun's inertial term (Burke-Plummer's law of
 * turbulent flow through beds), and the reason says where it is and that
 * k-epsilon is not built.  It was refused ("not built: pore Re ..."),
 * which the stress tally counted as a failure: a flow the rig's pump
 * gives (a cfd-dem case at 868 mL/min of 0.3 mPa s through 0.8 mm
 * grains, pore Re 228). */
static void
test_unsteady_pores_solve_the_mean_flow(void **state)
{
	struct cfd_plan_in in = paper();
	struct cfd_plan pl;
	char err[FR_ERRLEN] = "";

	(void)state;
	in.q *= 50;      /* pore Re 210 */
	assert_int_equal(cfd_plan(&in, &pl, err, sizeof err), 0);
	printf("50 times the paper's flow: %s\n", pl.reason);
	assert_int_equal(pl.regime, CFD_REGIME_TURBULENT);
	assert_int_equal(pl.forchheimer, 1);
	assert_non_null(strstr(pl.reason, "mean-flow Darcy-Forchheimer: pore Re 210 above 150"));
	assert_non_null(strstr(pl.reason, "k-epsilon not built"));
	assert_true(pl.inertia > 0.7);
	assert_string_equal(err, "");
	in.q /= 1.5;     /* 140: steady */
	assert_int_equal(cfd_plan(&in, &pl, err, sizeof err), 0);
	assert_int_equal(pl.regime, CFD_REGIME_FORCHHEIMER);
	assert_non_null(strstr(pl.reason, "steady Darcy-Forchheimer: pore Re 140"));
}

static void
test_bad_input_is_refused(void **state)
{
	struct cfd_plan_in in = paper();
	struct cfd_plan pl;
	char err[FR_ERRLEN];

	(void)state;
	in.d = 0;
	assert_int_equal(cfd_plan(&in, &pl, err, sizeof err), FR_EINVAL);
	assert_non_null(strstr(err, "d 0 m"));
	in = paper();
	in.alpha_max = 0.3;    /* below the bulk */
	assert_int_equal(cfd_plan(&in, &pl, err, sizeof err), FR_EINVAL);
	assert_non_null(strstr(err, "alpha 0.4 (max 0.3)"));
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_paper_flow_is_forchheimer),
		cmocka_unit_test(test_slow_viscous_flow_is_darcy_brinkman),
		cmocka_unit_test(test_unsteady_pores_solve_the_mean_flow),
		cmocka_unit_test(test_bad_input_is_refused),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
