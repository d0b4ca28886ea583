/* test_fluid.c -- Vogel water viscosity against IAPWS values, the KCl
 * factor at the recipe's 2 wt%, and dmu/dT against finite differences. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>
#include <math.h>
#include "fluid.h"

#define C0 273.15

static void
check_rel(const char *what, double got, double want, double tol)
{
	double d = fabs(got - want);

	if (!(d <= tol * fabs(want)))
		fail_msg("%s: got %.10g, want %.10g (rel %.3g > %.3g)", what,
		    got, want, d / fabs(want), tol);
}

/* IAPWS 2008 at 0.1 MPa; Vogel is stated +-1% over 0..100 C, a bit more
 * at the ends, hence the wider bands at 40 and 80 C. */
static void
test_vogel_iapws(void **state)
{
	(void)state;
	check_rel("20 C", fluid_water_viscosity(C0 + 20), 1.0016e-3, 0.01);
	check_rel("25 C", fluid_water_viscosity(C0 + 25), 0.8900e-3, 0.01);
	check_rel("40 C", fluid_water_viscosity(C0 + 40), 0.6527e-3, 0.015);
	check_rel("80 C", fluid_water_viscosity(C0 + 80), 0.3544e-3, 0.02);
}

/* The constants of the form itself: 2.414e-5 * 10^(247.8 / 153.15). */
static void
test_vogel_form(void **state)
{
	(void)state;
	check_rel("Vogel 20 C", fluid_water_viscosity(293.15),
	    1.0017487594089526e-3, 1e-12);
	assert_true(isnan(fluid_water_viscosity(140.0)));
	assert_true(isnan(fluid_water_viscosity(100.0)));
	assert_true(isnan(fluid_water_viscosity(NAN)));
}

static void
test_kcl_factor(void **state)
{
	double f;

	(void)state;
	/* 2 wt%: c = 0.02 * 1013 / 74.5513 = 0.27175917790836646 mol/L,
	 * 1 + 0.0052 sqrt(c) - 0.014 c at 25 C. */
	f = fluid_kcl_factor(0.02, C0 + 25);
	check_rel("factor 2 wt% 25 C", f, 0.9989061588802588, 1e-12);
	/* "close to 1 at 2 wt%" (sim/PHYSICS.md §3) over the usual cell range */
	for (double t = 0; t <= 60; t += 10) {
		f = fluid_kcl_factor(0.02, C0 + t);
		assert_true(f >= 0.99 && f <= 1.01);
	}
	assert_true(fluid_kcl_factor(0.0, C0 + 25) == 1.0);
	/* B rises with T: a brine gets relatively more viscous when hot */
	assert_true(fluid_kcl_factor(0.05, C0 + 80) >
	    fluid_kcl_factor(0.05, C0 + 20));
	/* clamps: molality to 3 mol/kg (w = 0.18278...), w < 0 to 0, and
	 * T in B(T) to 0..100 C */
	assert_true(fluid_kcl_factor(0.5, C0 + 25) ==
	    fluid_kcl_factor(0.3, C0 + 25));
	assert_true(fluid_kcl_factor(0.5, C0 + 25) !=
	    fluid_kcl_factor(0.18, C0 + 25));
	assert_true(fluid_kcl_factor(-0.1, C0 + 25) == 1.0);
	assert_true(fluid_kcl_factor(0.02, C0 + 150) ==
	    fluid_kcl_factor(0.02, C0 + 100));
	assert_true(isnan(fluid_kcl_factor(NAN, C0 + 25)));
}

static void
test_brine(void **state)
{
	(void)state;
	check_rel("brine = water * factor", fluid_brine_viscosity(C0 + 26,
	    0.02), fluid_water_viscosity(C0 + 26) *
	    fluid_kcl_factor(0.02, C0 + 26), 1e-15);
}

static void
test_dmu_dT(void **state)
{
	static const double T[] = { C0 + 5, C0 + 20, C0 + 26, C0 + 50,
	    C0 + 80, C0 + 95, C0 + 120 };
	static const double w[] = { 0.0, 0.02, 0.07, 0.15 };
	const double h = 1e-3;

	(void)state;
	for (size_t i = 0; i < sizeof T / sizeof T[0]; i++) {
		for (size_t j = 0; j < sizeof w / sizeof w[0]; j++) {
			double fd = (fluid_brine_viscosity(T[i] + h, w[j]) -
			    fluid_brine_viscosity(T[i] - h, w[j])) / (2 * h);
			double d = fluid_brine_dmu_dT(T[i], w[j]);
			assert_true(d < 0.0);
			check_rel("dmu/dT vs central difference", d, fd, 1e-6);
		}
	}
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_vogel_iapws),
		cmocka_unit_test(test_vogel_form),
		cmocka_unit_test(test_kcl_factor),
		cmocka_unit_test(test_brine),
		cmocka_unit_test(test_dmu_dT),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
