/* fluid.c -- brine viscosity: Vogel for water times a KCl factor.
 *
 * Water: Vogel, mu_w = a 10^(b / (T - c)), a = 2.414e-5 Pa.s, b = 247.8 K,
 * c = 140 K (sim/PHYSICS.md §3; within about 1% of IAPWS over 0..100 C).
 * Below T = c the form has no meaning and the functions return NaN.
 *
 * KCl: the Jones-Dole form eta_r = 1 + A sqrt(c) + B(T) c, with c the
 * molarity (mol/L) from the mass fraction w, M_KCl = 74.5513 g/mol and the
 * solution density rho = 1000 + 650 w kg/m^3.  That density ignores the
 * water's own expansion (958 kg/m^3 at 100 C), a few percent in c at
 * most, which moves eta_r by well under 0.1% since B c is itself only a
 * few percent.  A = 0.0052 (L/mol)^0.5, near the Falkenhagen limiting
 * value for KCl; B = -0.014 L/mol at 25 C, rising by 0.0007 per K: KCl
 * breaks water's structure, so B is negative near room temperature and
 * climbs through zero as that structure melts.  These constants are the
 * project's fit, meant to reproduce Kestin, Khalifa & Correia (J. Phys.
 * Chem. Ref. Data 10, 57, 1981) for KCl to about 0.5% below 1 mol/kg.  The
 * tables themselves are not in the repository and were not re-checked
 * here; note that they cover 25..150 C, so below 25 C the factor is an
 * extrapolation.  At 2 wt% and 25 C the factor is 0.999.
 *
 * Outside the fit the inputs are clamped, not extrapolated: the molality to
 * 0..3 mol/kg (Jones-Dole without a c^2 term is not meant for strong
 * brines; a recipe's 2 wt% is 0.27 mol/kg), and the temperature in B(T) to
 * 0..100 C.  The derivative follows the clamps (B's slope is 0 outside).
 *
 * dmu/dT is analytic in both parts: Vogel's derivative times the factor,
 * plus mu_w times dB/dT c (c does not depend on T here, as rho does not). */
#include <math.h>
#include "fluid.h"

#define VOGEL_A   2.414e-5      /* Pa.s */
#define VOGEL_B   247.8         /* K */
#define VOGEL_C   140.0         /* K */
#define M_KCL     74.5513e-3    /* kg/mol */
#define JD_A      0.0052        /* (L/mol)^0.5 */
#define JD_B25    -0.014        /* L/mol at 25 C */
#define JD_DBDT   0.0007        /* L/mol/K */
#define MOLAL_MAX 3.0           /* mol/kg */
#define T_LO      273.15        /* K */
#define T_HI      373.15        /* K */

double
fluid_water_viscosity(double T)
{
	if (!(T > VOGEL_C))
		return NAN;
	return VOGEL_A * pow(10.0, VOGEL_B / (T - VOGEL_C));
}

/* d(mu_w)/dT, Pa.s/K. */
static double
water_dmu_dT(double T)
{
	double d = T - VOGEL_C;

	return -fluid_water_viscosity(T) * log(10.0) * VOGEL_B / (d * d);
}

/* Molarity (mol/L) of KCl at mass fraction w, molality clamped. */
static double
molarity(double w)
{
	double w_max = MOLAL_MAX * M_KCL / (1.0 + MOLAL_MAX * M_KCL);

	if (isnan(w))
		return NAN;
	if (w < 0.0)
		w = 0.0;
	if (w > w_max)
		w = w_max;
	/* w rho is kg of KCl per m^3, i.e. g/L. */
	return w * (1000.0 + 650.0 * w) / (M_KCL * 1e3);
}

/* B(T), L/mol, and its slope (0 where T is clamped). */
static double
jones_dole_b(double T, double *dbdt)
{
	double t = T;

	*dbdt = JD_DBDT;
	if (t < T_LO || t > T_HI) {
		t = t < T_LO ? T_LO : T_HI;
		*dbdt = 0.0;
	}
	return JD_B25 + JD_DBDT * (t - 298.15);
}

double
fluid_kcl_factor(double w_kcl, double T)
{
	double c = molarity(w_kcl), dbdt;
	double b = jones_dole_b(T, &dbdt);

	return 1.0 + JD_A * sqrt(c) + b * c;
}

double
fluid_brine_viscosity(double T, double w_kcl)
{
	return fluid_water_viscosity(T) * fluid_kcl_factor(w_kcl, T);
}

double
fluid_brine_dmu_dT(double T, double w_kcl)
{
	double c = molarity(w_kcl), dbdt;

	(void)jones_dole_b(T, &dbdt);
	return water_dmu_dT(T) * fluid_kcl_factor(w_kcl, T) +
	    fluid_water_viscosity(T) * dbdt * c;
}
