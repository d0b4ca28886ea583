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
	if (out->re_pore > CFD_RE_UNSTEADY) {
		out->regime = CFD_REGIME_TURBULENT;
		snprintf(out->reason, sizeof out->reason, "not built: pore Re %.3g is above %g, "
			 "where pore flow turns unsteady and then turbulent (Dybbs & Edwards 1984) "
			 "and needs the k-epsilon model, which this tier does not implement",
			 out->re_pore, CFD_RE_UNSTEADY);
		if (err)
			snprintf(err, errlen, "%s", out->reason);
		return FR_ERANGE;
	}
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
	} else {
		out->regime = CFD_REGIME_FORCHHEIMER;
		out->forchheimer = 1;
		snprintf(out->reason, sizeof out->reason, "steady Darcy-Forchheimer: pore Re %.3g "
			 "(inertia %.2g%% of the drag, channel Re %.3g; steady laminar below %g); %s",
			 out->re_pore, 100.0 * out->inertia, out->re_channel, CFD_RE_UNSTEADY, bk);
	}
	return 0;
}
