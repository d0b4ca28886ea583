/* plan.h -- the planner: which physics modules a scene needs, and the run
 * of a scene's schedule through a tier (README "The virtual rig and its physics tiers").
 *
 * The run reaches the tier only through its ops (tier.h): each stage is
 * begun by the tier, which either solves it whole (analytic) or leaves it
 * to the planner to march with step (continuum), the plan deciding how
 * finely: fines moving, one outer step per MARCH_STEP; idle, the rest of
 * the hold in one exact step.
 *
 * Each module is a row of a const ops table: its name, the phases of a
 * step it joins, and needed(scene, why), asked once before the run; the
 * answer and its reason are what `fracsim run --explain` prints.  A module
 * not needed is skipped by the run (plan_run), and every skip is tested:
 * forcing the module on changes the answer by less than the tolerance
 * stated in its row (tests/sim/test_plan.c).
 *
 * Ownership: plan_run fills a caller-owned array of n stage results. */
#ifndef FR_PLAN_H
#define FR_PLAN_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>
#include "scene.h"
#include "cell.h"
#include "tier.h"

enum phase {
	PH_MECH = 1 << 0,       /* stress history, embedment, compaction */
	PH_SOURCE = 1 << 1,     /* fines entering: inlet, slab faces */
	PH_TRANSPORT = 1 << 2,  /* advection and capture */
	PH_FLOW = 1 << 3,       /* pressure drop */
	PH_END_OF_STEP = 1 << 4 /* convergence, output */
};

enum plan_mod {
	PM_TRANSPORT,   /* fines.transport: deep-bed filtration */
	PM_EROSION,     /* fines.erosion: fines scoured from the slab faces */
	PM_BRIDGING,    /* fines.bridging: capture jump above d_f/d_t = 0.1 */
	PM_EMBEDMENT,   /* mech.embedment: proppant into the soft rock */
	PM_HISTORY,     /* mech.history: stress changes (else settled once) */
	PM_HEAT,        /* fluid.heat: temperature changes between stages */
	PM_KEPS,        /* flow.k-eps: turbulence (cfd-dem tier only) */
	PM_MARCH,       /* run.march: time-march a converged hold (else one exact step) */
	PM_COUNT
};

struct plan_note {
	char why[200];
};

struct plan_module_ops {
	const char *name;
	unsigned phases;
	double tol;     /* relative change of the answer when forced on */
	bool (*needed)(const struct scene *s, struct plan_note *why);
};

extern const struct plan_module_ops plan_modules[PM_COUNT];

struct plan {
	bool need[PM_COUNT];
	bool force[PM_COUNT];           /* tests: run the module even if skipped */
	struct plan_note note[PM_COUNT];
	char dem_domain[400];           /* the dem tier's domain (sim_tier_dem_spec) */
};

void plan_make(struct plan *p, const struct scene *s);
/* The plan as `fracsim run --explain` prints it, for that tier. */
void plan_print(const struct plan *p, const struct sim_tier_ops *tier, FILE *f);

struct plan_stage {
	struct cell_obs obs;
	double loss;            /* -, 1 - k_eff / k_clean */
	double sigma_max;       /* kg/m3, the largest retained concentration */
	double x_sigma_max;     /* m, where it is */
	double sigma_mean;      /* kg/m3, retained mass over the pack volume */
	double steps;           /* step calls (a marched tier; 0 when solved whole) */
	struct sim_tier_account acct;   /* the tier's account after the stage */
};

/* Run the schedule at `tier` (a registered tier, tier.h, or any complete
 * ops table).  out has room for s->sched.n stages; profile, if not NULL,
 * has room for s->cells values and receives the last stage's retained
 * fines (kg/m3 at the cell centres).  Returns 0 or an error
 * with err filled. */
int plan_run(const struct scene *s, const struct plan *p,
	     const struct sim_tier_ops *tier, struct plan_stage *out,
	     double *profile, char *err, size_t errlen);

#endif
