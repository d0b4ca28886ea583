/* tier.h -- the physics tiers behind one ops table, and their registry.
 *
 * A tier is one way of solving the same model of the cell (the laws of
 * analytic.h): `analytic` answers a stage in closed form, `continuum`
 * integrates it in time along the cell.  The planner (plan.h), the virtual
 * rig (rig.h) and fracsim reach a tier only through this table, so they
 * never ask which tier they hold, and the rig runs on any of them.
 *
 * What a tier implements (struct sim_tier_ops, version 1; the optional
 * members at its end were added within version 1, NULL or 0 meaning none):
 *   create   a model of the scene's sample (the scene is copied; a tier may
 *            validate it and refuse with err filled)
 *   begin    the planner begins a stage of the schedule: the stage as
 *            scheduled, with the viscosity and settling the plan chose.
 *            Returns SIM_STAGE_MARCH (0) when the caller is to march the
 *            stage with step, SIM_STAGE_SOLVED (1) when the tier has solved
 *            the whole stage at once (a closed form: nothing to march), or
 *            a negative error.  Optional (NULL: nothing to prepare, march).
 *   step     advance dt seconds (> 0) under a load held constant over the
 *            step, the fines arriving at c_in throughout.  The rig drives a
 *            tier by step alone, never by begin.
 *   idle     nothing left to transport, so any dt is cheap (the planner
 *            then takes the rest of a hold in one step).  Optional (NULL:
 *            never idle).
 *   observe  the observables after the last step or stage (struct cell_obs,
 *            whatever tier computed them).
 *   profile  retained fines per pack volume (kg/m3) at the cell centres:
 *            up to n values into x (m, may be NULL) and sigma (may be NULL);
 *            returns the number of cells.  Optional (NULL: 0 cells).
 *   free     release the model (accepts NULL).
 *   why      (optional) the last failure's own message.
 *   rules    (optional) the planner's rules it honours (enum sim_rule).
 *   tally    (optional) what it has to own up to so far: its work counted,
 *            its retries, its books and the fields it looked at (struct
 *            sim_tally).
 * and declares what it can do as data, for callers to read without asking
 * its name: `turbulence` (it resolves turbulent flow, the planner's
 * flow.k-eps module) and `fines` (it transports fines; a tier without
 * leaves the pack clean, every fines mass 0, so checks of the fines
 * physics skip it).
 *
 * Adding a tier: write tier_NAME.c defining
 *     const struct sim_tier_ops sim_tier_NAME = { 1, "NAME", ... };
 * list it in sim/physics/meson.build, and add X(NAME, "NAME") to SIM_TIERS
 * below (the registry line: the C identifier, then the name, which must be
 * the ops table's; a name may hold '-', an identifier '_').  Nothing else
 * names it: `--fidelity NAME` and a scene's `[numerics] fidelity = NAME`
 * find it by name, and scene.c builds the names it accepts from this list
 * (test_tier checks the two agree).
 *
 * Names: "auto" is not a tier; it means SIM_TIER_DEFAULT, unless the scene
 * gives [numerics] tolerance: then scene_load has already replaced it by
 * the tier (and resolution) the accuracy table chose (accuracy.h), and
 * sim_tier_for_scene finds that tier by name like any other.  A name the
 * scene may ask for but no tier answers (SIM_TIERS_PLANNED) is not
 * registered: sim_tier_lookup refuses it, naming the registered tiers, and
 * sim_tier_for_scene answers with the default and says what was missing.
 *
 * Ownership: sim_tier_new allocates the handle and the tier's model;
 * sim_tier_free releases both (accepts NULL).  No allocation after
 * sim_tier_new, except in cfd-dem: a re-settled pack moves the slabs, so
 * its fluid grid and fines handle are made again (one per settling).
 * The ops tables are static and const. */
#ifndef FR_TIER_H
#define FR_TIER_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include "scene.h"
#include "cell.h"

/* What begin returns when it is not an error. */
enum { SIM_STAGE_MARCH = 0, SIM_STAGE_SOLVED = 1 };

/* The planner's rules that a tier takes part in (rows of plan.h's table),
 * one bit each.  A tier lists the ones it honours in its ops' `rules`; the
 * planner prints those rows for it (`fracsim run --explain`) and hands the
 * ones to do in full (`--no-skip RULE`) in struct sim_stage's `full`.  A
 * rule the tier can decide only when it builds its model (the walls, the
 * domain) reaches it through the planned scene instead (plan.c).  Where a
 * rule fires is the tier's own test, made as it runs (the stress band,
 * the permeability change, the parcels in suspension, the pore Re):
 *   SIM_RULE_FREEZE   mech.history: a stage whose load is within the
 *                     re-settling band keeps the pack (tier_grains.h)
 *   SIM_RULE_ELASTIC  grains.plastic: elastic slabs, no plastic walls, when
 *                     no contact can reach the hardness (planned scene)
 *   SIM_RULE_RESOLVE  flow.resolve: the flow re-solved only when a cell's
 *                     permeability has moved past its tolerance
 *   SIM_RULE_IDLE     fines.idle: no parcel work where no fines are
 *                     suspended and none arrive
 *   SIM_RULE_DARCY    flow.darcy: the steady Darcy-Brinkman solve below
 *                     pore Re 0.1 (the inertial term dropped)
 *   SIM_RULE_STEADY   run.march: once steady, the rest of a hold in one step
 *   SIM_RULE_RVE      grains.rve: a representative volume tiled over the
 *                     cell (planned scene)
 * 0 in `full` (the default, and what the rig's steps get): every skip the
 * tier can take. */
enum sim_rule {
	SIM_RULE_FREEZE = 1u << 0,
	SIM_RULE_ELASTIC = 1u << 1,
	SIM_RULE_RESOLVE = 1u << 2,
	SIM_RULE_IDLE = 1u << 3,
	SIM_RULE_DARCY = 1u << 4,
	SIM_RULE_STEADY = 1u << 5,
	SIM_RULE_RVE = 1u << 6,
};

/* A stage as the planner begins it. */
struct sim_stage {
	const struct scene_stage *st;   /* loads, hold and injection as scheduled */
	double mu;      /* Pa.s, the viscosity the plan chose (0: the scene's law) */
	bool settle;    /* bring the mechanics to equilibrium at the stage's load
			 * now and freeze them (the plan's "settled once") */
	unsigned full;  /* SIM_RULE_* bits: do that work in full (--no-skip);
			 * kept by the tier for the steps that follow */
};

/* What a tier has to own up to beyond its observables (the optional
 * `tally` op), one struct so a caller asks once.  Everything is since
 * create, 0 (or false, "") where the tier has no such thing.
 *
 * Its work, counted (not timed), so a test can show that a skip saved
 * some; the counts only grow, so a stage's share is the difference of the
 * tallies around it (plan_run's struct plan_stage holds that share):
 *   dem_steps      DEM time steps of the settlings
 *   grain_steps    the same, times the grains moved
 *   slab_contacts  the same, times the grains touching a plastic slab at the
 *                  settling's end: the plastic contact law's evaluations
 *                  (estimated so; 0 with elastic slabs)
 *   flow_solves    solves of the fluid grid
 *   parcel_steps   sub-steps of the fines' parcels
 *   parcel_moves   parcel moves within them
 *   marched        outer steps marched (the tier's own march)
 * Its books, as they stand (not differenced):
 *   retries    steps the tier rejected and took again shorter (its
 *              adaptive step: a result that broke positivity, or a grain
 *              loading past the quasi-static bound), and `retry` the first
 *              of them in words ("" when none);
 *   parcels    the tier counts its fines in parcels, and the counts are
 *              its books: injected = suspended + retained + out_outlet +
 *              out_inlet holds exactly when nothing was lost;
 *   fields, nonfinite  values of the tier's own fields it looked at (the
 *              cfd-dem grid's fraction, pressure and permeability, the
 *              parcels' positions), and how many of them were NaN or Inf. */
struct sim_tally {
	double dem_steps, grain_steps, slab_contacts;
	double flow_solves;
	double parcel_steps, parcel_moves;
	double marched;
	double retries;
	char retry[256];
	bool parcels;
	uint64_t injected, suspended, retained, out_outlet, out_inlet;
	double fields, nonfinite;
};

/* The work counters of a tally (dem_steps .. marched) from `before` to
 * `after` into d, the books as `after` has them: a stage's share. */
void sim_tally_since(struct sim_tally *d, const struct sim_tally *after,
		     const struct sim_tally *before);

struct sim_tier_ops {
	int version;            /* 1 */
	const char *name;       /* "analytic", "continuum" */
	const char *summary;    /* one line: how it solves */
	bool turbulence;        /* resolves turbulent flow (flow.k-eps) */
	bool fines;             /* transports fines */
	int    (*create)(void **model, const struct scene *s, char *err,
			 size_t errlen);
	int    (*begin)(void *model, const struct sim_stage *stage);
	int    (*step)(void *model, const struct cell_load *load, double dt);
	bool   (*idle)(const void *model);
	void   (*observe)(const void *model, struct cell_obs *o);
	size_t (*profile)(const void *model, double *x, double *sigma, size_t n);
	void   (*free)(void *model);
	/* Optional: why the last begin or step failed, naming the quantity
	 * ("unstable: ...", "out of range: ..."), for the caller's message;
	 * NULL or "": the error code says all there is. */
	const char *(*why)(const void *model);
	/* Optional (0: none): the planner's rules it honours (SIM_RULE_*
	 * bits). */
	unsigned rules;
	/* Optional (NULL: no work counted, no retries, no parcels, no fields
	 * looked at): the tally above, into t, which the caller has zeroed. */
	void (*tally)(const void *model, struct sim_tally *t);
};

/* The registry, in listing order.  One line per tier.  `dem` (tier_dem.c):
 * the mechanics from grains (a DEM box between plastic slabs, a servo
 * platen to each stress) and Kozeny-Carman on the measured pack; no fines
 * and no fluid grid (those are the cfd-dem tier's). */
#define SIM_TIERS(X) \
	X(analytic, "analytic") \
	X(continuum, "continuum") \
	X(dem, "dem") \
	X(cfd_dem, "cfd-dem")

/* Names a scene may ask for that no tier answers yet: scene.c accepts them,
 * and sim_tier_for_scene answers with the default and says what was
 * missing.  A tier that gets built moves from here to SIM_TIERS (cfd-dem
 * did; none waits now). */
#define SIM_TIERS_PLANNED(X)

#define SIM_TIER_DECLARE(name, str) extern const struct sim_tier_ops sim_tier_##name;
SIM_TIERS(SIM_TIER_DECLARE)
#undef SIM_TIER_DECLARE

/* What "auto" means: the tier that answers when nothing else is asked. */
#define SIM_TIER_DEFAULT "continuum"

/* The registered tier called name ("auto": the default), or NULL. */
const struct sim_tier_ops *sim_tier_find(const char *name);

/* The same, or FR_ENOTFOUND with "no tier 'x' (registered: analytic,
 * continuum; auto: continuum)" in err. */
int sim_tier_lookup(const char *name, const struct sim_tier_ops **out,
		    char *err, size_t errlen);

/* The dem tier's extra outputs, process-wide (fracsim sets them): after
 * each stage it settles, a report (dem_report.h: width, porosity profile,
 * embedment per face, contact forces, coordination, crush flag) to
 * `report`, and a legacy VTK snapshot vtk_dir/stageNN.vtk; its errors go
 * to `report` too.  NULL: none (the default). */
void sim_tier_dem_outputs(FILE *report, const char *vtk_dir);

/* The cfd-dem tier's extra outputs, process-wide (fracsim sets them):
 * after each stage it settles, a report (width, embedment distribution,
 * porosity, the fluid grid and its solve, kw against Kozeny-Carman, why
 * the pack moved, the cost) to `report`; VTK snapshots
 * vtk_dir/fluid-stageNN.vtk (fluid fraction, pressure, permeability,
 * velocity per cell), vtk_dir/grains-stageNN.vtk and, when fines are in
 * the pack, vtk_dir/parcels-stageNN.vtk; and a progress bar on `progress`,
 * drawn once a model has run for `after` seconds of wall time.  NULL:
 * none (the default). */
void sim_tier_cfddem_outputs(FILE *report, const char *vtk_dir, FILE *progress,
			     double after);

/* The dem tier's grain problem from a scene (sim/dem/dem_cell.h): the
 * cell, the pack, the materials and the domain, resolved ("auto" made rve
 * or cell).  The domain's sentence (dem_cell_domain: which domain, its
 * size, the grains, the tiles) into why, for `fracsim run --explain`.  0
 * or FR_EINVAL with one line in err (an RVE too narrow for the mesh). */
struct dem_cell_spec;
int sim_tier_dem_spec(const struct scene *s, struct dem_cell_spec *spec, char *why,
		      size_t whylen, char *err, size_t errlen);

/* The default tier (never NULL). */
const struct sim_tier_ops *sim_tier_default(void);

/* Listing: the number of registered tiers, the i-th (NULL past the end),
 * and their names as "analytic, continuum" (truncated to n, NUL-ended). */
size_t sim_tier_count(void);
const struct sim_tier_ops *sim_tier_at(size_t i);
void sim_tier_names(char *buf, size_t n);

/* The tier a scene's [numerics] fidelity asks for ("auto": the default).
 * When it names a tier that is not registered, the default answers and
 * *missing (if not NULL) gets the name asked for; otherwise *missing is
 * NULL.  Never returns NULL. */
const struct sim_tier_ops *sim_tier_for_scene(const struct scene *s,
					      const char **missing);

/* ---- a model of one sample at one tier ---- */

struct sim_tier;

/* FR_EINVAL for a NULL or incomplete ops table (name, create, step,
 * observe and free are required) or a version other than 1; the tier's
 * own error from create; FR_ENOMEM.  err names the tier. */
int    sim_tier_new(struct sim_tier **out, const struct sim_tier_ops *ops,
		    const struct scene *s, char *err, size_t errlen);
void   sim_tier_free(struct sim_tier *t);
int    sim_tier_begin(struct sim_tier *t, const struct sim_stage *stage);
int    sim_tier_step(struct sim_tier *t, const struct cell_load *load, double dt);
bool   sim_tier_idle(const struct sim_tier *t);
void   sim_tier_observe(const struct sim_tier *t, struct cell_obs *o);
size_t sim_tier_profile(const struct sim_tier *t, double *x, double *sigma,
			size_t n);
const struct sim_tier_ops *sim_tier_ops_of(const struct sim_tier *t);
/* The tier's why (never NULL: "" when it has none). */
const char *sim_tier_why(const struct sim_tier *t);
/* The tier's tally so far (all zero when it keeps none). */
void   sim_tier_tally(const struct sim_tier *t, struct sim_tally *tl);

/* The tier's own model (a struct cell for continuum), for a test that
 * hands in a fake tier and inspects it. */
void  *sim_tier_model(const struct sim_tier *t);

#endif
