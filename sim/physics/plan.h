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
 * step it joins, the tolerance of its skip, the tiers it applies to, and
 * needed(scene, why), asked once before the run; the answer and its
 * reason, with the numbers it was decided on, are what `fracsim run
 * --explain` prints for the tier being run.  A module not needed is
 * skipped by the run (plan_run), and every skip is tested: forcing the
 * module on (`--no-skip NAME`, plan.force) changes the answer by less than
 * the tolerance stated in its row (tests/sim/test_plan.c, and
 * tests/sim/test_plan_grains.c for the grain tiers' rules), and saves work
 * the tier counts (struct sim_tally).
 *
 * Which tiers a row applies to (plan_applies):
 *   PW_MODEL  a module of the cell's continuum model (the laws of
 *             analytic.h), switched off in the planned scene or by the
 *             march: the tiers that honour no rule of their own
 *             (analytic, continuum);
 *   PW_EVERY  every tier (flow.k-eps: said even where it is not built);
 *   rule      a SIM_RULE_* bit (tier.h): the tiers whose ops list it (the
 *             grain tiers).  Most such rules are the tier's to decide as
 *             it runs (it knows the stress band, the permeability change,
 *             the suspended parcels); needed() says whether the scene lets
 *             the rule fire, and --no-skip hands the tier the bit in
 *             struct sim_stage's `full`.  Two are fixed when the tier
 *             builds its model and go through the planned scene instead:
 *             grains.plastic (slab hardness 0: elastic walls) and
 *             grains.rve (--no-skip: [grains] domain = cell).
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
	PM_PLASTIC,     /* grains.plastic: plastic slabs (else elastic) */
	PM_RESOLVE,     /* flow.resolve: re-solve the flow after every fines step */
	PM_IDLE,        /* fines.idle: parcel sub-steps while none are suspended */
	PM_DARCY,       /* flow.darcy: the inertial (Forchheimer) term below pore Re 0.1 */
	PM_RVE,         /* grains.rve: the whole cell instead of a tiled RVE */
	PM_COUNT
};

enum plan_where {
	PW_MODEL = 1 << 0,
	PW_EVERY = 1 << 1,
};

struct plan_note {
	char why[200];
};

struct plan_module_ops {
	const char *name;
	unsigned phases;
	double tol;     /* relative change of the answer when forced on */
	bool (*needed)(const struct scene *s, struct plan_note *why);
	unsigned where; /* PW_* */
	unsigned rule;  /* SIM_RULE_* of the tiers that honour it (0: none) */
};

extern const struct plan_module_ops plan_modules[PM_COUNT];

struct plan {
	bool need[PM_COUNT];
	bool force[PM_COUNT];           /* tests: run the module even if skipped */
	struct plan_note note[PM_COUNT];
	char dem_domain[400];           /* the dem tier's domain (sim_tier_dem_spec) */
};

void plan_make(struct plan *p, const struct scene *s);

/* Whether row m is one of tier's (above). */
bool plan_applies(int m, const struct sim_tier_ops *tier);

/* --no-skip NAME for the run at `tier`: force row NAME on.  0, or
 * FR_ENOTFOUND with "no rule 'x' (rules: ...)" in err, or FR_EINVAL with
 * "rule 'x' is not the T tier's (its rules: ...)". */
int plan_no_skip(struct plan *p, const char *name, const struct sim_tier_ops *tier,
		 char *err, size_t errlen);
/* The plan as `fracsim run --explain` prints it: the rows of that tier,
 * each with its state (run, skip, run (--no-skip)), phases, tolerance,
 * reason and tiers. */
void plan_print(const struct plan *p, const struct sim_tier_ops *tier, FILE *f);

struct plan_stage {
	struct cell_obs obs;
	double loss;            /* -, 1 - k_eff / k_clean */
	double sigma_max;       /* kg/m3, the largest retained concentration */
	double x_sigma_max;     /* m, where it is */
	double sigma_mean;      /* kg/m3, retained mass over the pack volume */
	double steps;           /* step calls (a marched tier; 0 when solved whole) */
	struct sim_tally tally; /* the tier's tally (tier.h): its work in this
				 * stage, its books after it */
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
