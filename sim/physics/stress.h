/* stress.h -- numerical stress tests: seeded random scenes at and past the
 * extremes of what the cell can be asked, run on a tier and classified.
 *
 * A case is one scene drawn from one 64-bit case seed (stress_draw): the
 * paper's cell (scene_defaults) with these drawn over the ranges below,
 * log-uniform where a range spans a decade or more:
 *     fluid viscosity       0.3 - 200 mPa.s          (log)
 *     flow per stage        0.1 - 2000 mL/min        (log)
 *     closure per stage     0 - 80 MPa               (linear)
 *     proppant d50          100 - 2000 um            (log; openings d50/sqrt2, d50 sqrt2)
 *     fines mass fraction   0 - 20 %                 (linear)
 *     fines size            1 - 100 um               (log)
 *     d_f / d_t             0.01 - 1                 (log; sets the throat factor)
 *     time step             0.05 - 1.5 of the stable limit (log; the cfl)
 *     cells                 5 - 1000                 (log)
 * Each draw lands exactly on the low or the high end with probability
 * STRESS_P_EDGE each, and past it (by STRESS_PAST: a factor for log
 * ranges, that share of the span for linear ones) with STRESS_P_PAST each.
 * 1-3 stages, holds 10 s - 1 h, injections of 1 s up to the hold.  A
 * case's cost is capped: its holds and injections are shortened (never
 * below 1 s) until the continuum's explicit transport would need at most
 * STRESS_WORK cell updates, so that the extremes stay cheap to test.
 *
 * A grain tier costs its pack and its parcels, not cell updates: on
 * cfd-dem (stress_fit) the RVE's side is drawn in STRESS_CFDDEM_RVE_LO..HI
 * median diameters, holds are cut to STRESS_CFDDEM_HOLD and injections to
 * STRESS_CFDDEM_INJ (the tier's parcels are its fixed resolution per
 * stage injection); the other draws are every tier's.
 *
 * A run (stress_run) goes through plan_run, as `fracsim run` does, and
 * ends in one of:
 *   passed     no NaN or Inf in any stage's observables or the profile,
 *              every mass, width, conductivity and dp >= 0, the retained
 *              fines at most retention_max, and the fines mass conserved,
 *              m_in + m_eroded = m_deposit + m_susp + m_ret + m_out to
 *              STRESS_MASS_TOL relative (a tier that transports fines);
 *              and what the tier accounts for (tier.h struct sim_tally):
 *              its own fields all finite, and a tier that counts parcels
 *              with injected = suspended + retained + out exactly;
 *   recovered  as passed, after the tier rejected a step and took it
 *              again shorter (its tally's retries > 0): the continuum
 *              at a cfl in (1, 2] (scene_validate refuses more) halves a
 *              sub-step that left a cell below zero (cell.h);
 *   refused    the scene or the run stopped with a reason naming the
 *              quantity: scene_validate's "[section] key = value: ..."
 *              (counted as "out of range"), or a message holding
 *              "unstable: " or "out of range: "; reason is the key the
 *              refusals are grouped by (numbers and stage indices
 *              removed: "out of range: [stage N] flow");
 *   failed     anything else: an error with no such reason, or a run that
 *              ended but broke one of the checks (detail says which).
 *
 * The case loop is laid out for spreading over processes: case i of a run
 * seeded S has the seed stress_case_seed(S, i), a pure function, so any
 * process can run any case; a record is plain data (no pointers), complete
 * in itself, and the summary (stress_tally) reads records in index order.
 * `fracsim stress` hands stress_range's cases to par_map (par.h), which
 * spreads them over MPI ranks and gathers the records in index order.
 *
 * Energy: the grain tiers check their own (dem_cell.h): the DEM's energy
 * balance, and grains flying (kinetic energy above 10 times the elastic
 * at more than 10 platen speeds); each is replayed at half the step, then
 * refused with "unstable: ...".  The continuum and the analytic tier have
 * no energy to bound (their checks are the masses).
 *
 * Ownership: everything is caller-owned; nothing allocates except inside
 * stress_run (plan_run's model, freed before it returns). */
#ifndef FR_STRESS_H
#define FR_STRESS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include "scene.h"
#include "tier.h"
#include "err.h"

#define STRESS_P_EDGE 0.06      /* each end, exactly */
#define STRESS_P_PAST 0.03      /* each side, past the end */
#define STRESS_PAST 1.5         /* factor (log) or share of the span (x 1/5, linear) */
#define STRESS_WORK 3e7         /* cell updates a case may cost the continuum */
#define STRESS_MASS_TOL 1e-12   /* relative fines-mass balance */
#define STRESS_CFDDEM_RVE_LO 5.0  /* cfd-dem: the RVE's side, median diameters (below
				   * 4.95 the tier refuses: the largest grain, d50
				   * sqrt 2, must fit 3.5 times) */
#define STRESS_CFDDEM_RVE_HI 8.0
#define STRESS_CFDDEM_HOLD 20.0   /* s, the longest hold */
#define STRESS_CFDDEM_INJ 2.0     /* s, the longest injection */

enum stress_outcome { STRESS_PASSED, STRESS_RECOVERED, STRESS_REFUSED, STRESS_FAILED };

/* What was drawn, for the record (SI). */
struct stress_draws {
	double viscosity, d50, fines, d_f, ratio, cfl;
	double rve;             /* the grain tiers' RVE side in d50 (stress_fit; 0: not set) */
	int cells, stages;
	double stress[3], flow[3], hold[3], injection[3];
};

struct stress_record {
	long index;             /* case index in its run (-1: run alone) */
	uint64_t seed;          /* the case seed: stress_run(seed) reruns it */
	char tier[32];
	enum stress_outcome outcome;
	bool recovered;         /* the tier rejected a step and took it shorter */
	double retries;         /* how many times (the tally's, over the run) */
	char retry[256];        /* the first, in the tier's words */
	double parcels;         /* the most parcels injected (0: the tier counts none) */
	double fields;          /* field values the tier checked finite */
	double steps;           /* step calls over all stages */
	double imbalance;       /* the largest relative fines-mass imbalance of its stages */
	struct stress_draws d;
	char reason[128];       /* refused: the group key */
	char detail[FR_ERRLEN]; /* the whole message (refused, failed) */
	double cpu_seconds;     /* the case's CPU time where it ran (fracsim stress
				 * --verbose shows it on stderr; never in the
				 * records' text, which must not depend on the
				 * machine) */
};

/* Case i's seed in a run seeded `seed` (splitmix64 of both). */
uint64_t stress_case_seed(uint64_t seed, uint64_t i);

/* The scene of a case seed, unvalidated (some draws are meant to be
 * refused); d (may be NULL) gets the draws. */
void stress_draw(uint64_t case_seed, struct scene *s, struct stress_draws *d);

/* Make the drawn scene cheap on tier (see the head; nothing for a tier
 * without a fit); d (may be NULL) gets the holds, injections and RVE. */
void stress_fit(uint64_t case_seed, const struct sim_tier_ops *tier, struct scene *s,
		struct stress_draws *d);

/* Draw, fit, run on tier, classify.  Always fills r; returns 0 (the outcome is
 * in r) or FR_EINVAL for a NULL argument. */
int stress_run(uint64_t case_seed, const struct sim_tier_ops *tier,
	       struct stress_record *r);

/* The case loop: cases lo..hi-1 of the run seeded `seed`, into rec[0 ..
 * hi-lo) with their indices.  A process given a share of 0..N-1 runs its
 * share; putting the records back in index order gives the serial run's
 * output (stress_tally). */
void stress_range(uint64_t seed, const struct sim_tier_ops *tier, long lo, long hi,
		  struct stress_record *rec);

/* The group key of a refusal message, or false when it names no reason
 * (then the run failed). */
bool stress_reason(const char *msg, char *key, size_t n);

const char *stress_outcome_name(enum stress_outcome o);

/* One record as a line ("case 12 seed 0x... continuum: refused: out of
 * range: [stage N] flow | <detail>"), or as a JSON object. */
void stress_print(FILE *f, const struct stress_record *r);
void stress_print_json(FILE *f, const struct stress_record *r);

/* The summary of n records in index order: runs, passed, recovered,
 * refused by reason (counts, in order of first appearance), failed with
 * their seeds.  json: one object.  Returns the number failed. */
long stress_tally(FILE *f, const struct stress_record *r, long n, bool json);

#endif
