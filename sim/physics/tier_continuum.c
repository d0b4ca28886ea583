/* tier_continuum.c -- the `continuum` tier: cell.c's transient finite
 * volumes behind the ops of tier.h.
 *
 * begin sets the stage's viscosity and, when the plan settles the pack
 * once, brings the embedment to equilibrium at the stage's load and
 * freezes the mechanics; the caller then marches the stage with step
 * (SIM_STAGE_MARCH).  The virtual rig drives it by step alone, at the
 * scene's own viscosity law and with the mechanics free. */
#include <stdio.h>
#include "tier.h"

static int
c_create(void **model, const struct scene *s, char *err, size_t errlen)
{
	struct cell *c = NULL;
	int rc = cell_new(&c, s, err, errlen);

	*model = c;
	return rc;
}

static int
c_begin(void *model, const struct sim_stage *stage)
{
	const struct scene_stage *st = stage->st;
	struct cell_load ld = { st->stress, st->p_out, st->flow, st->temp, 0 };
	int rc = cell_set_viscosity(model, stage->mu);

	if (rc < 0)
		return rc;
	if (stage->settle)
		cell_settle(model, &ld);
	return SIM_STAGE_MARCH;
}

static int
c_step(void *model, const struct cell_load *load, double dt)
{
	return cell_step(model, load, dt);
}

static bool
c_idle(const void *model)
{
	return cell_idle(model) != 0;
}

static void
c_observe(const void *model, struct cell_obs *o)
{
	cell_observe(model, o);
}

static size_t
c_profile(const void *model, double *x, double *sigma, size_t n)
{
	return cell_profile(model, x, sigma, n);
}

static void
c_free(void *model)
{
	cell_free(model);
}

static const char *
c_why(const void *model)
{
	return cell_why(model);
}

/* The adaptive step's retries (cell.h); no parcels, no fields to scan
 * beyond the observables. */
static void
c_tally(const void *model, struct sim_tally *t)
{
	const char *first;

	t->retries = (double)cell_retries(model, &first);
	snprintf(t->retry, sizeof(t->retry), "%s", first);
}

const struct sim_tier_ops sim_tier_continuum = {
	.version = 1,
	.name = "continuum",
	.summary = "transient finite volumes along the cell",
	.turbulence = false,
	.fines = true,
	.create = c_create,
	.begin = c_begin,
	.step = c_step,
	.idle = c_idle,
	.observe = c_observe,
	.profile = c_profile,
	.free = c_free,
	.why = c_why,
	.tally = c_tally,
};
