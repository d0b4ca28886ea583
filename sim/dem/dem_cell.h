/* dem_cell.h -- the grain mechanics of the conductivity cell, stage by
 * stage: a pack between two elastic-perfectly-plastic rock slabs, the top
 * one the servo platen, driven through the closure-stress schedule.
 *
 * Axes: x along the flow (the cell's length), y across the height (the
 * cell's width W of the permeability law), z across the pack thickness,
 * from the bottom slab (wall 0, z = 0, normal +z) to the platen (wall 1,
 * normal -z).
 *
 * The domain (dem_cell_domain).
 *   rve:  a representative volume, periodic along x and y, of side
 *         rve_diameters x d50 on both, the slabs bounding z.  It is tiled
 *         over the cell: tiles = (length x height) / side^2.  Tiling
 *         assumes that the closure stress and the pack are statistically
 *         homogeneous along the cell (the platen is rigid and the slabs
 *         flat, so every tile sees the same stress history) and that the
 *         side walls of the real cell touch a layer of grains too thin to
 *         matter (a grain diameter of 5 cm).  Then the cell's width is the
 *         RVE's, its embedment distribution per face is the RVE's (mean and
 *         percentiles unchanged; the count of dents times tiles), and any
 *         per-area figure is the RVE's.
 *   cell: the whole cell, x and y bounded by elastic side walls of the
 *         cell body (steel), no periodicity.
 *
 * The pack.  The number of grains is the solid fraction phi (1 - the
 * scene's porosity) of the domain at the nominal width.  The geometric pack
 * (dem_packing_make, cached by dem_cache) is made at the looser phi_gen
 * (default 0.60) in a taller gap, width x phi / phi_gen, because the
 * generator is fast up to 0.6 and slow near random close packing; the
 * first stage's platen closes the rest (on the RVE, 0.58, 0.60 and 0.62
 * took 80, 142 and 577 sweeps and 10000, 8400 and 7200 steps in the first
 * stage: a sweep costs about four DEM steps).  A short frictionless relax (RELAX_STEPS DEM steps, drag on)
 * takes up the generator's small overlaps (at most tol of a radius).
 *
 * Closing (close_stress > 0, the dem tier's 0.2 MPa).  With friction on,
 * the first stage jams the generator's loose pack before it reaches phi:
 * on the paper's RVE the pack stands at 4.05 mm at 3 MPa, wider than the
 * nominal 4 mm.  A lab pack is tamped to its porosity when loaded.  So the
 * pack is first closed at close_stress with friction off and the slabs
 * still elastic (a stage by the same runner, counted in close_steps):
 * making the pack, not a measurement.  The bench leaves it off.  The
 * closed pack, at rest, is handed to a fresh dem (its grains in their
 * order and the slabs' offsets), and cached so (dem_cache.h): a rerun
 * loads it at once, and a run that closed it and one that loaded it go
 * on with the same bits.
 *
 * A stage (dem_cell_stage).  The platen is driven to the stress: its speed
 * is vmax clamp((target - stress) / (0.1 target), -1, 1), and the stage is
 * settled when the stress error averaged over 200 steps is below 1 %, no
 * sample of those 200 steps (one every 10) is more than 2 % off, and the
 * kinetic energy is below 1e-3 of the elastic energy in the contacts (the
 * criteria of dem_servo, plus the swing).  While the stress swings by more
 * than 4 % about a mean near the target the platen's speed limit is halved
 * (down to 1/64).  The state carries over between stages:
 * unloading keeps each grain's plastic dent.  vmax is set per stage from the
 * inertial number I = (v / width) d50 sqrt(rho / P): at the target stress
 * the fastest platen gives I = inertial_max (default 8e-4), so the loading
 * is quasi-static (measured on the paper's RVE through 3..27 MPa: with
 * 5e-4 and 9e-4 the widths agree to 0.1 % and the mean dents to 1.5 %,
 * in 24400 and 14000 steps); the largest I met over the stage (from the platen's
 * speed and the larger of the measured and target stress) is returned, and
 * the stage is refused (FR_ERANGE, "inertial number ...") if it exceeds
 * 1e-3.
 *
 * The adaptive step.  A stage that meets an inertial number above 1e-3,
 * the DEM's "unstable: ..." energy check, or grains flying (kinetic
 * energy above 10 times the elastic, at an rms speed above 10 platen
 * speeds) is replayed from its start (dem_save) at half the platen speed
 * (the first) or half the step (the others), at most twice; the run keeps
 * the slower platen or shorter step, and c->retries counts the replays.
 * Then the last error stands: "out of range: grains: inertial number
 * ..." or "unstable: ...".
 *
 * A push the slabs cannot hold.  A body force across the slabs' normal on
 * a periodic axis (d->p.g: the fluid's push that cfd-dem re-settles the
 * pack under) is held by nothing but the friction at the two slabs.  When
 * the grains' mass times it exceeds mu (N_bottom + N_top) at the stage's
 * stress, no state of rest exists, and the stage is refused at its start,
 * before any step: FR_ERANGE, "out of range: grains: a push of ... N".
 *
 * The step.  At most dt_fraction (default 0.25) of the Rayleigh step of
 * the smallest grain, and short enough for the contacts as they are
 * loaded: each stage keeps dem_omega_bound x dt <= 1.8 (OMEGA_DT), the
 * bound predicted at the stage's start for its target stress and checked
 * after every 200 steps (the step is shortened, never lengthened, within a
 * stage; each stage starts again from the longest).  Why: the Rayleigh
 * step knows the materials, not the load.  A Hertz contact stiffens as
 * the square root of its overlap, and a grain's spin, whose inertia is
 * 0.4 m r^2, sees every tangential spring on it at the lever r: at 15
 * MPa the spin modes of the V5 scene's narrow 50/70 sieve range (212-300
 * um, whose Rayleigh step is set by grains near the median) passed
 * Verlet's limit at 0.25 (bound x dt 2.2-2.3), and the pack never came to
 * rest: the spin energy stayed at about 1 % of the elastic (the settle
 * test wants 0.1 %) while the pack crept, and the platen did not settle in
 * 400000 steps; frictionless, or at 0.18 (bound x dt 1.5), it settled in
 * 4000.  The paper's 20/40 RVE at 0.25 has bound x dt 1.87 at 15 MPa
 * and 1.98 at 27 (where its kinetic energy already stays near 1e-5 of
 * the elastic instead of decaying), so the bound shortens its step by at
 * most about 15 % at the highest stresses.  On the V5 RVE (2664 grains)
 * the stage at 14.9 MPa then runs at 0.196 of the Rayleigh step and
 * settles in 3200 steps to the width of a run at 0.1 within 0.01 %.
 * tests/sim/test_dem_pack.c (test_step_bounded_by_contacts) is a small
 * case of it.  Unloading: the plastic slab's unloading branch (dem.h) has
 * a bounded stiffness, 2 Y* a_p at most, so unloading needs no shorter
 * step than loading.  Measured on a 100-grain RVE (5 d50,
 * 2.4 mm, seeds 1-3) unloaded from 15 to 9 MPa, the change of the dent sum
 * per face is at most +0.014 % at 0.2 and 0.25, +0.037 % at 0.3; on the
 * paper's RVE (1032 grains, 3..27 MPa, then 9) 0.25 gives the widths of
 * 0.2 within 0.04 % and the mean dents within 0.8 %, in 20 % fewer steps,
 * while at 0.3 the platen did not settle at 15 MPa (and the small RVE's
 * dents at 15 MPa came out 7-9 % deeper than at 0.2): 0.3 is too long
 * (tests/bench/bench_slab_dt measures it; those figures predate the
 * contacts' bound).
 *
 * Density scaling.  density_scale multiplies the grain density for the
 * whole run (stated in the result).  It lengthens the step as its square
 * root but, at a fixed inertial number, also slows the platen by the same
 * factor, so it does not shorten a quasi-static stage; the default is 1
 * (none). */
#ifndef FR_DEM_CELL_H
#define FR_DEM_CELL_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include "dem.h"
#include "dem_pack.h"

/* DEM_DOMAIN_AUTO: dem_cell_new resolves it as dem_cell_domain(NULL, ...). */
enum { DEM_DOMAIN_RVE = 0, DEM_DOMAIN_CELL = 1, DEM_DOMAIN_AUTO = 2 };

/* The materials and contact law that the dem tier (from a scene) and
 * `fracsim bench cell` (dem_cell_paper) share, so that the two cannot
 * disagree.  What the paper gives: the grains' Young's modulus (1000 to
 * 3000 MPa, the scene's [proppant] modulus) and the slabs' UCS (15 MPa,
 * [rock] ucs).  Everything else here is an assumption, stated:
 *   DEM_NU             Poisson's ratio of grains and rock, 0.25 (typical of
 *                      sand grains and sandstone; not in the paper)
 *   DEM_RESTITUTION    0.5 and DEM_FRICTION 0.5 (those of the LIGGGHTS
 *                      comparison; quasi-static loading barely depends on
 *                      the restitution)
 *   DEM_ROCK_E_UCS     the slabs' Young's modulus over their UCS, 200 (the
 *                      modulus ratio of weak sandstones in Deere and Miller's
 *                      classification): 3 GPa at 15 MPa; the scene's [rock]
 *                      modulus overrides it
 *   DEM_HARDNESS_UCS   the slabs' indentation hardness over their UCS: the
 *                      one calibration knob of the grain tier (the textbook
 *                      value for an ideally plastic solid is about 3 x the
 *                      yield stress; see its value's comment for the fit);
 *                      the scene's [rock] hardness overrides it
 *   DEM_ROCK_RHO       2200 kg/m3 (the slabs' density enters only the
 *                      contact's effective mass, and the slabs are walls)
 *   the side walls (domain cell): steel, E 200 GPa, nu 0.3, 7800 kg/m3 */
#define DEM_NU           0.25
#define DEM_RESTITUTION  0.5
#define DEM_FRICTION     0.5
#define DEM_ROCK_E_UCS   200.0
#define DEM_ROCK_RHO     2200.0
/* The calibration, fitted to V2's two points (20/40 at 35 MPa: 0.040 mm
 * per face for 3000 MPa grains, 0.020 mm for 1000 MPa) on the tier's
 * default RVE (12 d50, seed 1, closed at 0.2 MPa) with `fracsim embed`, as
 * the multiple that makes the larger of the two distances smallest: 9.9
 * gives +2.1 % and -2.9 % (9.7: +5.4 %, +5.6 %; 9.8: +3.8 %, +1.2 %;
 * 10.4: -4.2 %, -25 %: the softer grains' contact pressures sit near the
 * hardness, so their dents are the more sensitive).  It is 3.3 times the
 * textbook ~3 x yield stress, if the UCS were that yield stress; under
 * the confinement of an indent a weak sandstone yields well above its
 * UCS.  The table is in the README.  The pack sample scatters it: RVEs
 * of 8, 12, 16, 20 d50 give 20.85, 19.43, 19.84, 19.92 um (1000 MPa) and
 * 43.17, 40.86, 41.92, 40.83 um (3000 MPa). */
#define DEM_HARDNESS_UCS 9.9

struct dem_cell_spec {
	double length, height, width;  /* m: the cell along x and y; the nominal pack width (z) */
	double phi;                    /* solid fraction at the nominal width, (0, 0.7] */
	struct dem_sizes sizes;
	struct dem_material grain, rock, body;   /* body: the side walls (domain cell) */
	double e, mu;                  /* restitution, friction (grains and walls) */
	double hardness;               /* Pa: the slabs' (a multiple of the rock's UCS) */
	double dt_fraction;            /* of the Rayleigh step; 0: 0.25 (see below) */
	double density_scale;          /* 0 or 1: none */
	double inertial_max;           /* 0: 8e-4 */
	double phi_gen;                /* 0: 0.60 */
	double rve_diameters;          /* the RVE's side in d50; 0: 12 */
	int    domain;                 /* DEM_DOMAIN_RVE, _CELL or _AUTO */
	uint64_t seed;
	int    threads;                /* 0: 1 */
	const char *cache_dir;         /* NULL: the default; "": no cache */
	long   max_steps;              /* per stage; 0: 400000 */
	double close_stress;           /* Pa: before the first stage, close the pack
				        * frictionless between still-hard slabs at
				        * this stress (0: not; see below) */
};

/* The domain choice, for the planner to report.  `domain` is the scene's
 * text: "rve", "cell" or NULL/"auto" (auto: the RVE when the whole cell
 * would need more than 20000 grains, else the cell).  `rve_diameters` 0:
 * 12.  Fills kind, the simulated extent along x and y, the tile count, the
 * estimated grains and a sentence in why.  FR_EINVAL (one line naming the
 * value) for an unknown domain or a side below 4 or above 1000 d50. */
struct dem_domain {
	int    kind;
	double size[2];                /* m, along x and y */
	double tiles;                  /* cell area over the domain's (1: the cell) */
	double grains;                 /* estimated count in the domain */
	char   why[320];
};
int dem_cell_domain(const char *domain, double rve_diameters, const struct dem_cell_spec *s,
		    struct dem_domain *out, char *err, size_t errlen);

struct dem_stage_result {
	double stress;                 /* Pa, the target */
	double stress_top, stress_bottom;   /* Pa, measured at the end */
	double stress_mean;            /* Pa, the platen's over the last 200 steps */
	double width;                  /* m, slab to slab */
	struct dem_embed emb[2];       /* the dents per face: 0 bottom, 1 top (platen) */
	long   steps;                  /* to settle */
	double inertial;               /* the largest inertial number met */
	double vmax;                   /* m/s, the platen's speed limit */
	double dt;                     /* s, the step at the end of the stage */
	int    retries;                /* replays of the stage (the adaptive step) */
	long   steps_tried;            /* steps over every try (steps: the last's) */
	double seconds, cpu_seconds;   /* wall and process CPU time of the stage */
};

struct dem_cell {
	struct dem_cell_spec s;
	struct dem_domain dom;
	struct dem *d;
	double d50;                    /* m */
	double dt_rayleigh;            /* s, dt_fraction of the Rayleigh step: the longest */
	double area;                   /* m2, the platen's (the domain's x-y area) */
	int    cache_hit;              /* the generated pack, or the closed one, from the cache */
	int    closed_hit;             /* the closed pack from the cache (no relax, no closing) */
	char   cache_note[320];        /* why the closed pack could not be stored ("": it was) */
	long   pack_sweeps;
	double pack_overlap;           /* the generator's largest, of a radius */
	double pack_seconds, pack_cpu_seconds;     /* making or loading the pack */
	double relax_seconds;
	long   relax_steps;
	long   close_steps;            /* of the frictionless closing (0: none) */
	/* the adaptive step (dem_cell_stage): the platen's speed limit as a
	 * share of inertial_max's, the replays so far and the first in words */
	double speed_scale;
	double dt_scale;        /* the adaptive step's halvings of the step (1: none) */
	long   retries;
	char   retry[256];
};

/* Build the domain (dem_cell_domain with the spec's choice), the pack
 * (from the cache when there), the walls, and relax.  NULL on error with
 * one line in err. */
struct dem_cell *dem_cell_new(const struct dem_cell_spec *s, char *err, size_t errlen);
void dem_cell_free(struct dem_cell *c);

/* One stage at `stress` Pa (> 0). */
int dem_cell_stage(struct dem_cell *c, double stress, struct dem_stage_result *r,
		   char *err, size_t errlen);

/* The slab-to-slab width now, m. */
double dem_cell_width(const struct dem_cell *c);

/* The paper's cell with 20/40 sand (for the bench and the tests), the
 * values of etc/scenes/paper.ini as the dem tier reads them: 10 x 5 cm,
 * 0.4 cm wide, porosity 0.36, grains E 2000 MPa, 2650 kg/m3, and the
 * shared constants above: rock E DEM_ROCK_E_UCS x UCS 15 MPa, hardness
 * DEM_HARDNESS_UCS x UCS; body steel; seed 1 (the tier's too, so the two
 * share cached packs).  tests/sim/test_tier_dem.c checks that the tier's
 * spec from paper.ini is this one. */
void dem_cell_paper(struct dem_cell_spec *s);

/* The bench behind `fracsim bench cell`: build c from s, run the stages
 * (Pa), print one line per stage and the totals (or one JSON object) to
 * out: grains, pack seconds and cache hit, per stage the width, the
 * embedment per face, the steps, the inertial number, wall and CPU
 * seconds.  0 or the failing call's code (message in err). */
int dem_cell_bench(const struct dem_cell_spec *s, const double *stress, int nstage,
		   int json, FILE *out, char *err, size_t errlen);

#endif
