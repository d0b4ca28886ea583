/* fluid.h -- brine properties (sim/PHYSICS.md §3).
 *
 * Water viscosity follows Vogel, mu = 2.414e-5 * 10^(247.8/(T-140)) Pa.s
 * (T in K; +-1% over 0..100 C).  KCl brine multiplies it by a salinity
 * factor fitted to Kestin, Khalifa & Correia (1981) (close to 1 at 2 wt%).
 * Pure functions; SI in and out. */
#ifndef FR_FLUID_H
#define FR_FLUID_H

double fluid_water_viscosity(double T);               /* Pa.s */
double fluid_kcl_factor(double w_kcl, double T);      /* -, mass fraction w */
double fluid_brine_viscosity(double T, double w_kcl); /* Pa.s */
/* d(mu)/dT of the brine at T, Pa.s/K, for uncertainty propagation. */
double fluid_brine_dmu_dT(double T, double w_kcl);

#endif
