/* cfd_plan.c -- the regime planner: which equations the flow through a
 * pack needs, from the grain size, the flow and the fluid (cfd.h). */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "cfd.h"
#include "err.h"

int
cfd_plan(const struct cfd_plan_in *in, struct cfd_plan *out, char *err, size_t errlen)
{
	const double amax = in->alpha_max > 0.0 ? in->alpha_max : in->alpha;

	memset(out, 0, sizeof *out);
	if (!(in->d > 0.0) || !(in->alpha > 0.0 && in->alpha < 1.0) || !(amax >= in->alpha)
	    || !(amax <= 1.0) || !(in->q > 0.0) || !(in->w > 0.0) || !(in->height > 0.0)
	    || !(in->mu > 0.0) || !(in->rho > 0.0) || !(in->h > 0.0) || !isfinite(in->q)
	    || in->drag < CFD_DRAG_ERGUN_WENYU || in->drag > CFD_DRAG_DIFELICE) {
		if (err)
			snprintf(err, errlen, "cfd plan: d %g m, alpha %g (max %g), q %g m3/s, "
				 "w %g m, height %g m, mu %g Pa s, rho %g kg/m3, h %g m; expected "
				 "all > 0, alpha < 1, alpha <= max <= 1, a known closure", in->d,
				 in->alpha, amax, in->q, in->w, in->height, in->mu, in->rho, in->h);
		return FR_EINVAL;
	}
	const double area = in->w * in->height, u = in->q / area;
	const double lch = in->w * in->height / (2.0 * (in->w + in->height));
	const double x = 1.75 * in->rho * u * in->d / (150.0 * in->mu * (1.0 - in->alpha));
	const double rmax = cfd_drag_resistivity(in->drag, amax, in->d, in->mu, in->rho, 0.0);

	out->re_pore = in->rho * in->d * u / in->mu;
	out->re_channel = in->rho * u * lch / in->mu;
	out->inertia = x / (1.0 + x);
	out->weight = rmax > 0.0 ? in->mu / rmax / (in->h * in->h) : INFINITY;
	out->brinkman = out->weight > CFD_BRINKMAN_WEIGHT;
	char bk[96];
	if (out->brinkman)
		snprintf(bk, sizeof bk, "Brinkman term solved (k/h^2 %.2g above %g)",
			 out->weight, CFD_BRINKMAN_WEIGHT);
	else
		snprintf(bk, sizeof bk, "Brinkman term dropped (k/h^2 %.2g below %g)",
			 out->weight, CFD_BRINKMAN_WEIGHT);
	if (out->re_pore < CFD_RE_DARCY) {
		out->regime = CFD_REGIME_DARCY_BRINKMAN;
		snprintf(out->reason, sizeof out->reason, "steady Darcy-Brinkman: pore Re %.3g "
			 "far below 1 (inertia %.2g%% of the drag, channel Re %.3g); %s",
			 out->re_pore, 100.0 * out->inertia, out->re_channel, bk);
	} else if (out->re_pore > CFD_RE_UNSTEADY) {
		/* the pores' flow is unsteady here, turbulent from about 300;
		 * the cells average it, and the mean drag of a packed bed there
		 * is still Ergun's: its inertial term is Burke-Plummer's law for
		 * turbulent flow through beds, fitted to data well past this
		 * Re.  The pump's 1000 mL/min reaches pore Re over 1000 (3 mm
		 * grains, 0.2 mPa s); the Picard loop's relaxed step
		 * (cfd_solve.c) solves it at an inertial share near 1.  What is
		 * not resolved is the pores' turbulence itself (k-epsilon) */
		out->regime = CFD_REGIME_TURBULENT;
		out->forchheimer = 1;
		snprintf(out->reason, sizeof out->reason, "mean-flow Darcy-Forchheimer: pore Re "
			 "%.3g above %g (unsteady pores, Dybbs & Edwards 1984), Ergun's "
			 "Burke-Plummer term the mean drag (inertia %.2g%%, channel Re %.3g; "
			 "k-epsilon not built); %s", out->re_pore, CFD_RE_UNSTEADY,
			 100.0 * out->inertia, out->re_channel, bk);
	} else {
		out->regime = CFD_REGIME_FORCHHEIMER;
		out->forchheimer = 1;
		snprintf(out->reason, sizeof out->reason, "steady Darcy-Forchheimer: pore Re %.3g "
			 "(inertia %.2g%% of the drag, channel Re %.3g; steady laminar below %g); %s",
			 out->re_pore, 100.0 * out->inertia, out->re_channel, CFD_RE_UNSTEADY, bk);
	}
	return 0;
}
