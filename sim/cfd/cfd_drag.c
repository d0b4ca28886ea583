/* cfd_drag.c -- the drag closures as a resistivity R of -grad p = R U.
 *
 * Each is written in the superficial velocity U with Re = rho d |U| / mu,
 * and with Cd |U| multiplied out so that U = 0 (the Darcy limit) is a
 * plain evaluation, not a limit. */
#include <math.h>
#include "cfd.h"

const char *
cfd_drag_name(enum cfd_drag drag)
{
	switch (drag) {
	case CFD_DRAG_ERGUN_WENYU: return "ergun-wen-yu (Gidaspow 1994)";
	case CFD_DRAG_CARMAN:      return "carman-ergun (180, 1.8; Macdonald et al. 1979)";
	case CFD_DRAG_DIFELICE:    return "di-felice (Di Felice 1994)";
	}
	return "unknown";
}

static double
ergun(double a_visc, double b_inert, double alpha, double d, double mu,
      double rho, double u)
{
	double as = 1.0 - alpha, a3 = alpha * alpha * alpha;

	return a_visc * mu * as * as / (a3 * d * d) + b_inert * rho * as * u / (a3 * d);
}

/* Wen & Yu's dilute drag; the switch at 0.8 is Gidaspow's, and the jump
 * there (about 13% in R) is the closure's own. */
static double
wen_yu(double alpha, double d, double mu, double rho, double u)
{
	double re = rho * d * u / mu;
	double as = 1.0 - alpha;
	double corr = re < 1000.0 ? 1.0 + 0.15 * pow(re, 0.687) : 0.44 * re / 24.0;

	return 18.0 * mu * as * pow(alpha, -4.65) * corr / (d * d);
}

static double
di_felice(double alpha, double d, double mu, double rho, double u)
{
	double re = rho * d * u / mu;
	double chi = 3.7;
	double s = 0.63 * sqrt(re) + 4.8;

	if (re > 0.0) {
		double l = 1.5 - log10(re);
		chi = 3.7 - 0.65 * exp(-0.5 * l * l);
	}
	return 0.75 * (1.0 - alpha) * pow(alpha, -1.0 - chi) * mu * s * s / (d * d);
}

double
cfd_drag_resistivity(enum cfd_drag drag, double alpha, double d, double mu,
		     double rho, double u)
{
	u = fabs(u);
	if (alpha >= 1.0)
		return 0.0;
	if (alpha < CFD_ALPHA_MIN)
		alpha = CFD_ALPHA_MIN;
	switch (drag) {
	case CFD_DRAG_ERGUN_WENYU:
		return alpha < 0.8 ? ergun(150.0, 1.75, alpha, d, mu, rho, u)
				   : wen_yu(alpha, d, mu, rho, u);
	case CFD_DRAG_CARMAN:
		return alpha < 0.8 ? ergun(180.0, 1.8, alpha, d, mu, rho, u)
				   : wen_yu(alpha, d, mu, rho, u);
	case CFD_DRAG_DIFELICE:
		return di_felice(alpha, d, mu, rho, u);
	}
	return 0.0;
}

void
cfd_fouled(size_t n, const double *alpha, const double *d, double d0, const double *dep,
	   double vc, double d_f, double *alpha_f, double *d_mix)
{
	for (size_t c = 0; c < n; c++) {
		double dc = d != NULL ? d[c] : d0, phi = dep[c] / vc;

		if (!(dep[c] > 0.0)) {
			alpha_f[c] = alpha[c];
			d_mix[c] = dc;
			continue;
		}
		alpha_f[c] = fmax(CFD_ALPHA_MIN, alpha[c] - phi);
		/* 6 (1 - alpha_f) / S_v, the 6s cancelled */
		d_mix[c] = (1.0 - alpha_f[c]) / ((1.0 - alpha[c]) / dc + phi / d_f);
	}
}

double
cfd_cake_factor(double alpha, double d, double d_f, double phi_cake, double k_min)
{
	double r = d_f / d;
	double kc = r * r * phi_cake * phi_cake * phi_cake / ((1 - phi_cake) * (1 - phi_cake));
	double k0 = alpha * alpha * alpha / ((1 - alpha) * (1 - alpha));

	return fmin(1.0, fmax(k_min, alpha < 1 ? kc / k0 : k_min));
}

double
cfd_blocked_factor(double alpha, double d, double alpha_c, double d_c, double b, double d_f,
		   double phi_cake, double k_min)
{
	double kmix = alpha * alpha * alpha * d * d / ((1 - alpha) * (1 - alpha));
	double kcoat = alpha_c * alpha_c * alpha_c * d_c * d_c / ((1 - alpha_c) * (1 - alpha_c));
	/* no plug in the cell: the coat is the mixture, exactly 1 */
	double share = alpha_c == alpha && d_c == d ? 1.0 : kcoat / kmix;

	return fmin(1.0, fmax(k_min, fmax(cfd_cake_factor(alpha, d, d_f, phi_cake, k_min),
					  share * fmin(1.0, 1.0 - b))));
}
