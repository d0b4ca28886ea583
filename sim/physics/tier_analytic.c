/* tier_analytic.c -- the `analytic` tier: analytic.c's closed-form steady
 * state behind the ops of tier.h.
 *
 * begin solves the whole stage (SIM_STAGE_SOLVED): the mechanics at the end
 * of the hold, the fines after they have all passed.  It takes the stage's
 * own viscosity and always relaxes the embedment exactly, so the plan's
 * mu and settle, which only save a marching tier work, do not apply.  step
 * is a stage of dt at the load (analytic_step), which is how the virtual
 * rig drives it. */
#include "tier.h"
#include "analytic.h"

static int
a_create(void **model, const struct scene *s, char *err, size_t errlen)
{
	struct analytic *a = NULL;
	int rc = analytic_new(&a, s, err, errlen);

	*model = a;
	return rc;
}

static int
a_begin(void *model, const struct sim_stage *stage)
{
	int rc = analytic_stage(model, stage->st);

	return rc < 0 ? rc : SIM_STAGE_SOLVED;
}

static int
a_step(void *model, const struct cell_load *load, double dt)
{
	return analytic_step(model, load, dt);
}

/* Fines pass within the step that brings them: nothing is ever in transit. */
static bool
a_idle(const void *model)
{
	(void)model;
	return true;
}

static void
a_observe(const void *model, struct cell_obs *o)
{
	analytic_observe(model, o);
}

static size_t
a_profile(const void *model, double *x, double *sigma, size_t n)
{
	return analytic_profile(model, x, sigma, n);
}

static void
a_free(void *model)
{
	analytic_free(model);
}

static const char *
a_why(const void *model)
{
	return analytic_why(model);
}

const struct sim_tier_ops sim_tier_analytic = {
	.version = 1,
	.name = "analytic",
	.summary = "closed-form steady state of each stage",
	.turbulence = false,
	.fines = true,
	.create = a_create,
	.begin = a_begin,
	.step = a_step,
	.idle = a_idle,
	.observe = a_observe,
	.profile = a_profile,
	.free = a_free,
	.why = a_why,
};
