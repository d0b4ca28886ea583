/* report_sim.c -- the virtual sample's model state for the HTML report:
 * embedment per face and the retained-fines profile of a simulated test,
 * re-computed from the test's scene and recipe as the report loaded them
 * (report_data: the stored copies, parsed once) by the planner on the
 * tier the virtual rig runs (the default, continuum; sim/physics/tier.h).
 *
 * Why re-compute: the database holds the measured channels only, and
 * neither quantity is one; they are the simulator's internal state.  The
 * continuum run of a 5-stage schedule takes ~0.05 s, so the report runs it
 * again rather than the store growing columns no real rig could fill.  The
 * result is the model's, never a measurement, and report_html.c labels it
 * so.
 *
 * The schedule is the recipe's, mapped the way the sequencer drives the
 * virtual rig (seq.c put_fines, rig.h container): stress, hold (the recipe's
 * minimum time at stress; ramps and stability waits are not modelled),
 * flow, temperature, back pressure, viscosity; a stage whose container is
 * charged injects its fraction for V/Q (the container's volume over the
 * flow: a washout c0 exp(-Q t / V) delivers the same mass c0 V), one that
 * is not charged (every_stage = no and the same fraction, or route =
 * bypass) injects nothing.
 *
 * plan_run hands back the last stage's profile only, so the profile after
 * stage k is the last profile of the schedule cut at k, run with the plan
 * of the whole schedule (a stage's state depends only on the stages before
 * it): n(n+1)/2 stage runs, 15 for the lab's 5 stages, and only when
 * fines were retained at all. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "report_fmt.h"
#include "recipe.h"
#include "plan.h"
#include "err.h"

/* Stages that ran: up to the last stored stage row (the test may have
 * ended early) that was not aborted, at most the recipe's and the scene's
 * limit.  An aborted stage is left out: the rig stopped it part way (a
 * safety limit, an operator), which the schedule cannot say, and its
 * cause (a pack clogged by fines) is often what makes the model run
 * slow on the grain tiers. */
static int
stages_ran(const struct report_data *d, const struct recipe *r, int *truncated)
{
	int n = 0;

	for (size_t i = 0; i < d->n_stages; i++)
		if (d->stages[i].idx + 1 > n && strcmp(d->stages[i].status, "aborted") != 0)
			n = d->stages[i].idx + 1;
	if (n > (int)r->n_stages)
		n = (int)r->n_stages;
	*truncated = n > SCENE_MAX_STAGES;
	return n > SCENE_MAX_STAGES ? SCENE_MAX_STAGES : n;
}

static void
fill_schedule(struct scene *sc, const struct recipe *r, int n, double *inj)
{
	sc->sched.n = n;
	for (int k = 0; k < n; k++) {
		const struct recipe_stage *g = &r->stage[k];
		struct scene_stage *st = &sc->sched.st[k];
		int charged = g->fines > 0 && r->route_container &&
		    (r->fines_every_stage || k == 0 || r->stage[k - 1].fines != g->fines);

		memset(st, 0, sizeof *st);
		st->stress = g->stress;
		st->hold = g->hold;
		st->flow = g->flow;
		st->fines = charged ? g->fines : 0.0;
		st->injection = charged && g->flow > 0 ?
		    fmin(sc->container_volume / g->flow, g->hold) : 0.0;
		st->visc_mode = r->visc_auto ? 1 : 2;
		st->viscosity = r->viscosity;
		st->temp = r->temperature;
		st->p_out = r->back_pressure;
		inj[k] = st->injection;
	}
}

/* sc: the test's scene with its schedule, validated; why says what failed. */
static int
model_scene(const struct report_data *d, struct scene *sc, struct report_model *m,
	    char *why, size_t len)
{
	const struct recipe *r = d->recipe;
	char err[FR_ERRLEN] = "";
	int rc;

	/* The loader's reasons, in the order the model needs the two. */
	if (d->scene == NULL) {
		snprintf(why, len, "%s", d->scene_why != NULL ? d->scene_why :
			 "the report loaded no scene");
		return FR_EINVAL;
	}
	if (r == NULL) {
		snprintf(why, len, "%s", d->recipe_why != NULL ? d->recipe_why :
			 "the report loaded no recipe");
		return FR_EINVAL;
	}
	*sc = *d->scene;
	if ((m->n = stages_ran(d, r, &m->truncated)) == 0) {
		snprintf(why, len, "no stage of this test ran to its end");
		return FR_EMISSING;
	}
	fill_schedule(sc, r, m->n, m->injection_s);
	if ((rc = scene_validate(sc, err, sizeof err)) < 0)
		snprintf(why, len, "scene %s with this test's schedule: %s",
			 d->test.scene_path, err);
	return rc;
}

/* Stage k's row of an n x cells profile. */
static double *
row(const struct report_model *m, double *prof, int k)
{
	return prof + (size_t)k * (size_t)m->cells;
}

int
report_model_run(const struct report_data *d, struct report_model *m,
		 char *why, size_t len)
{
	struct scene *sc = NULL, *cut = NULL;
	struct plan_stage out[SCENE_MAX_STAGES];
	struct plan p;
	/* the tier the virtual rig ran the test on (rig_new: the scene's) */
	const struct sim_tier_ops *tier = sim_tier_default();
	char err[FR_ERRLEN] = "";
	double *prof = NULL;
	int rc;

	memset(m, 0, sizeof *m);
	if (d->test.backend == NULL || strcmp(d->test.backend, "sim") != 0 ||
	    d->test.scene_path == NULL || d->test.scene_path[0] == '\0') {
		snprintf(why, len, "not a simulated test with a scene file");
		return FR_EINVAL;
	}
	sc = malloc(sizeof *sc);
	cut = malloc(sizeof *cut);
	if (sc == NULL || cut == NULL) {
		snprintf(why, len, "out of memory");
		rc = FR_ENOMEM;
		goto out;
	}
	if ((rc = model_scene(d, sc, m, why, len)) < 0)
		goto out;
	tier = sim_tier_for_scene(sc, NULL);
	snprintf(m->scene, sizeof m->scene, "%s", d->test.scene_path);
	m->cells = sc->cells;
	m->length = sc->length;
	if ((prof = calloc((size_t)m->n * (size_t)sc->cells, sizeof *prof)) == NULL) {
		snprintf(why, len, "out of memory");
		rc = FR_ENOMEM;
		goto out;
	}
	plan_make(&p, sc);
	/* The whole schedule first: embedment, and whether anything is retained. */
	if ((rc = plan_run(sc, &p, tier, out, row(m, prof, m->n - 1),
			   err, sizeof err)) < 0) {
		snprintf(why, len, "the %s tier failed: %s", tier->name, err);
		goto out;
	}
	for (int k = 0; k < m->n; k++) {
		m->stress_MPa[k] = sc->sched.st[k].stress / 1e6;
		m->embed_um[k] = out[k].obs.embed * 1e6;
		m->fines_in |= sc->sched.st[k].fines > 0;
		m->retained |= out[k].sigma_max > 0;
	}
	for (int k = 1; m->retained && k < m->n; k++) {
		struct plan_stage part[SCENE_MAX_STAGES];

		*cut = *sc;
		cut->sched.n = k;
		if ((rc = plan_run(cut, &p, tier, part, row(m, prof, k - 1),
				   err, sizeof err)) < 0) {
			snprintf(why, len, "the %s tier failed: %s", tier->name, err);
			goto out;
		}
	}
	if (m->retained) {
		m->profile = prof;
		prof = NULL;
	}
out:
	free(prof);
	free(sc);
	free(cut);
	return rc;
}

void
report_model_clear(struct report_model *m)
{
	if (m == NULL)
		return;
	free(m->profile);
	m->profile = NULL;
}
