/* tier.c -- the registry of physics tiers and the sim_tier_* wrappers of
 * tier.h. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "tier.h"
#include "err.h"

#define SIM_TIER_ENTRY(name, str) &sim_tier_##name,
static const struct sim_tier_ops *const registry[] = {
	SIM_TIERS(SIM_TIER_ENTRY)
};
#undef SIM_TIER_ENTRY
#define NTIERS (sizeof(registry) / sizeof(registry[0]))

struct sim_tier {
	const struct sim_tier_ops *ops;
	void *model;
};

const struct sim_tier_ops *
sim_tier_find(const char *name)
{
	if (name == NULL)
		return NULL;
	if (strcmp(name, "auto") == 0)
		name = SIM_TIER_DEFAULT;
	for (size_t i = 0; i < NTIERS; i++)
		if (strcmp(registry[i]->name, name) == 0)
			return registry[i];
	return NULL;
}

const struct sim_tier_ops *
sim_tier_default(void)
{
	/* The default is registered: tests/sim/test_tier.c checks it. */
	return sim_tier_find(SIM_TIER_DEFAULT);
}

size_t
sim_tier_count(void)
{
	return NTIERS;
}

const struct sim_tier_ops *
sim_tier_at(size_t i)
{
	return i < NTIERS ? registry[i] : NULL;
}

void
sim_tier_names(char *buf, size_t n)
{
	size_t len;

	if (buf == NULL || n == 0)
		return;
	buf[0] = '\0';
	for (size_t i = 0; i < NTIERS; i++) {
		len = strlen(buf);
		snprintf(buf + len, n - len, "%s%s", i ? ", " : "",
			 registry[i]->name);
	}
}

int
sim_tier_lookup(const char *name, const struct sim_tier_ops **out,
		char *err, size_t errlen)
{
	const struct sim_tier_ops *t = sim_tier_find(name);
	char names[256];

	if (out != NULL)
		*out = t;
	if (t != NULL)
		return 0;
	sim_tier_names(names, sizeof(names));
	if (err != NULL && errlen > 0)
		snprintf(err, errlen, "no tier '%s' (registered: %s; auto: %s)",
			 name != NULL ? name : "(null)", names, SIM_TIER_DEFAULT);
	return FR_ENOTFOUND;
}

const struct sim_tier_ops *
sim_tier_for_scene(const struct scene *s, const char **missing)
{
	const char *want = scene_fidelity_name(s->fidelity);
	const struct sim_tier_ops *t = sim_tier_find(want);

	if (missing != NULL)
		*missing = t != NULL ? NULL : want;
	return t != NULL ? t : sim_tier_default();
}

int
sim_tier_new(struct sim_tier **out, const struct sim_tier_ops *ops,
	     const struct scene *s, char *err, size_t errlen)
{
	struct sim_tier *t;
	int rc;

	if (out == NULL || ops == NULL || s == NULL) {
		if (err != NULL && errlen > 0)
			snprintf(err, errlen, "sim_tier_new: no %s given",
				 ops == NULL ? "tier" : "scene");
		return FR_EINVAL;
	}
	*out = NULL;
	if (ops->version != 1 || ops->name == NULL || ops->create == NULL
	    || ops->step == NULL || ops->observe == NULL || ops->free == NULL) {
		if (err != NULL && errlen > 0)
			snprintf(err, errlen, "tier '%s': ops version %d, or no "
				 "create, step, observe or free (expected version "
				 "1, all four)", ops->name ? ops->name : "?",
				 ops->version);
		return FR_EINVAL;
	}
	t = calloc(1, sizeof(*t));
	if (t == NULL) {
		if (err != NULL && errlen > 0)
			snprintf(err, errlen, "tier '%s': out of memory", ops->name);
		return FR_ENOMEM;
	}
	t->ops = ops;
	rc = ops->create(&t->model, s, err, errlen);
	if (rc < 0) {
		free(t);        /* a failed create leaves nothing to free */
		return rc;
	}
	*out = t;
	return 0;
}

void
sim_tier_free(struct sim_tier *t)
{
	if (t == NULL)
		return;
	t->ops->free(t->model);
	free(t);
}

int
sim_tier_begin(struct sim_tier *t, const struct sim_stage *stage)
{
	if (t == NULL || stage == NULL || stage->st == NULL)
		return FR_EINVAL;
	return t->ops->begin != NULL ? t->ops->begin(t->model, stage)
				     : SIM_STAGE_MARCH;
}

int
sim_tier_step(struct sim_tier *t, const struct cell_load *load, double dt)
{
	if (t == NULL || load == NULL)
		return FR_EINVAL;
	return t->ops->step(t->model, load, dt);
}

bool
sim_tier_idle(const struct sim_tier *t)
{
	return t != NULL && t->ops->idle != NULL && t->ops->idle(t->model);
}

void
sim_tier_observe(const struct sim_tier *t, struct cell_obs *o)
{
	if (t != NULL && o != NULL)
		t->ops->observe(t->model, o);
}

size_t
sim_tier_profile(const struct sim_tier *t, double *x, double *sigma, size_t n)
{
	if (t == NULL || t->ops->profile == NULL)
		return 0;
	return t->ops->profile(t->model, x, sigma, n);
}

const struct sim_tier_ops *
sim_tier_ops_of(const struct sim_tier *t)
{
	return t != NULL ? t->ops : NULL;
}

const char *
sim_tier_why(const struct sim_tier *t)
{
	const char *w = t != NULL && t->ops->why != NULL ? t->ops->why(t->model) : NULL;

	return w != NULL ? w : "";
}

void
sim_tier_tally(const struct sim_tier *t, struct sim_tally *tl)
{
	if (tl == NULL)
		return;
	memset(tl, 0, sizeof(*tl));
	if (t != NULL && t->ops->tally != NULL)
		t->ops->tally(t->model, tl);
}

void
sim_tally_since(struct sim_tally *d, const struct sim_tally *after,
		const struct sim_tally *before)
{
	*d = *after;
	d->dem_steps = after->dem_steps - before->dem_steps;
	d->grain_steps = after->grain_steps - before->grain_steps;
	d->slab_contacts = after->slab_contacts - before->slab_contacts;
	d->flow_solves = after->flow_solves - before->flow_solves;
	d->parcel_steps = after->parcel_steps - before->parcel_steps;
	d->parcel_moves = after->parcel_moves - before->parcel_moves;
	d->marched = after->marched - before->marched;
}

void *
sim_tier_model(const struct sim_tier *t)
{
	return t != NULL ? t->model : NULL;
}
