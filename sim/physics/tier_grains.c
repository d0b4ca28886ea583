/* tier_grains.c -- the grain tiers' shared rules (tier_grains.h). */
#include <math.h>
#include <stdio.h>
#include "tier_grains.h"
#include "dem_cell.h"
#include "err.h"
#include "tier.h"

int
tg_load_check(const struct cell_load *ld, double dt)
{
	if (ld == NULL || !(dt > 0) || !isfinite(ld->stress) || !isfinite(ld->flow)
	    || !(ld->flow >= 0) || !isfinite(ld->p_out) || !(ld->temp > 0))
		return FR_EINVAL;
	return 0;
}

double
tg_effective(double stress, double p_out)
{
	return fmax(0.0, stress - p_out);
}

double
tg_target(double sp)
{
	return fmax(sp, TG_STRESS_FLOOR);
}

bool
tg_moved(double s0, double sp)
{
	return s0 < 0.0 || fabs(sp - s0) > fmax(TG_RESETTLE_REL * s0, TG_RESETTLE_ABS);
}

int
tg_step_begin(const struct cell_load *ld, double dt, double s0, struct cell_load *keep,
	      double *mu, double *sp)
{
	if (tg_load_check(ld, dt) < 0)
		return FR_EINVAL;
	*keep = *ld;
	*mu = 0.0;
	*sp = tg_effective(ld->stress, ld->p_out);
	return tg_moved(s0, *sp) ? 1 : 0;
}

void
tg_tally_begin(struct sim_tally *t, const struct sim_tally *work, const struct dem_cell *c)
{
	*t = *work;
	if (c == NULL)
		return;
	t->retries = (double)c->retries;
	snprintf(t->retry, sizeof(t->retry), "%s", c->retry);
}

double
tg_sauter(const struct dem *d)
{
	double r2 = 0.0, r3 = 0.0;

	for (size_t i = 0; i < d->n; i++) {
		r2 += d->r[i] * d->r[i];
		r3 += d->r[i] * d->r[i] * d->r[i];
	}
	return r2 > 0.0 ? 2.0 * r3 / r2 : 0.0;
}

double
tg_kozeny_carman(double phi, double d)
{
	return phi > 0.0 && phi < 1.0 ? phi * phi * phi * d * d / (180.0 * (1 - phi) * (1 - phi))
				      : 0.0;
}

int
tg_report(const struct dem *d, double strength, struct dem_report *r)
{
	struct dem_report_spec sp = { 0, 1, TG_PROFILE_BINS, strength };

	return dem_report(d, &sp, r);
}

void
tg_count_settling(struct sim_tally *w, long steps, const struct dem *d, double hardness,
		  const struct dem_report *r)
{
	w->dem_steps += (double)steps;
	w->grain_steps += (double)steps * (double)d->n;
	if (hardness > 0.0)
		w->slab_contacts += (double)steps * (double)(r->touching[0] + r->touching[1]);
}
