/* tier_cfddem.c -- the `cfd-dem` tier: the fluid solved on a grid over the
 * grain pack.
 *
 * The pack.  A representative volume of the scene's pack (dem_cell.h,
 * domain "rve"): [grains] rve median diameters square along the flow (x)
 * and the height (y), periodic on both, between the two rock slabs along
 * z, the top one the servo platen.  Grains, slabs, contact law, seed and
 * step are the dem tier's (sim_tier_dem_spec: one material set for both
 * grain tiers and the bench), except that no density scaling is used.
 * The geometric pack comes from the pack cache (dem_cache.h), so a rerun
 * or a sweep does not rebuild it.  Each stage settles it at the stage's
 * effective stress s' = stress - p_out (at least TG_STRESS_FLOOR: the servo
 * needs a positive target; 0.2 MPa dents nothing).  The state carries
 * over from stage to stage, so unloading keeps every dent.  The step is
 * dem_cell's (dem_cell.h, "The step").  `[grains] domain = cell` is
 * refused: the whole-cell fluid is not built.
 *
 * Frozen while the fluid runs.  The pack moves only
 *   - when the closure stress moves: a step whose s' differs from the one
 *     last settled at by more than 2 % (or 0.1 MPa) re-settles it, or
 *   - when the fluid force on a grain passes FLUID_FORCE_FRAC (1 %) of the
 *     mean grain-grain contact force: the pack is then settled again at the
 *     same stress with the solved pressure gradient as a body force on the
 *     grains along the flow (the mean force per unit solid volume,
 *     |dp/dx| / (1 - porosity), as an acceleration of the grains).
 * The stage report says which ("pack moved: stress", "fluid force") and
 * the largest fluid-over-contact ratio it saw.  In the paper's cell at
 * 200 mL/min it is about 1e-5: the pack never moves for the fluid.
 *
 * The fluid.  The settled RVE's fluid fraction, by the exact sphere-cell
 * overlap (cfd.h CFD_FRAC_OVERLAP, the divided-volume variant), on a grid
 * of cells GRID_D50 (2.5) median diameters wide or more (and at least the
 * 2 Sauter diameters cfd.h requires; with [grains] smooth the field is
 * filtered by a Gaussian of that width in grains whatever the cell, cfd.h
 * cfd_fraction_gauss, and the cell may be narrower).  The RVE's field is tiled along the
 * flow over the whole length L of the cell (round(L / side) tiles; the
 * tile is stretched by less than half a tile over L, a fraction being a
 * ratio of volumes), so that the inlet and outlet ports are the cell's
 * and the profile along the flow is the cell's.  Across the height the
 * grid is the RVE's, periodic.  The flow through that strip is the pump's
 * rate scaled from the cell's cross-section to the strip's,
 *     q = Q x side / W,
 * solved with cfd_solve_flow and the Carman-Kozeny drag closure
 * (CFD_DRAG_CARMAN: Kozeny-Carman per cell in the Darcy limit, Macdonald's
 * 1.8 for the inertial term).  The regime is the fluid's planner's
 * (cfd_plan, from the pore Reynolds number rho d32 U / mu of the cell's
 * superficial velocity U = Q / (W w), and the Brinkman weight of the most
 * open cell; beyond pore Re 150 the cells' mean flow, k-epsilon not built):
 * below pore Re 0.1 the steady Darcy limit is solved directly, and dp is
 * then linear in Q and mu, so a change of flow or viscosity rescales the
 * last solution exactly; above it the Forchheimer term is solved by Picard
 * iteration (the lab's 200 mL/min of water through 20/40 is at Re 13, where
 * the inertial term is 17 % of dp), and the solution stands while the flow
 * and viscosity stay within RESOLVE_TOL (0.1 %) of the solved ones.  Either
 * way the flow is solved again when the fraction changes (a new settling).
 * The Brinkman term is solved where the planner finds a cell open enough
 * (k / h^2 above 1e-3), else dropped.
 *
 * Conductivity.  The ports' pressure difference of the strip is the
 * cell's (same length, same superficial velocity), and it is reduced with
 * the rig's own equation (sim/PHYSICS.md §3; the reduction lives in the
 * daemon, which sim/ may not call, so the formula is written here):
 *     kw = mu Q L / (W dP),   k = kw / w
 * with w the slab-to-slab width of the settled pack.  For comparison the
 * report prints Kozeny-Carman on the measured pack, phi^3 d32^2 / (180
 * (1 - phi)^2) w, with phi the porosity between the slabs (dem_report.h)
 * and d32 the grains' Sauter diameter.
 *
 * Fines.  Lagrangian parcels (sim/cfd/fines.h has the model and its
 * sources) through the strip's tiled grains, one handle per settled pack
 * and viscosity.  A stage's fines enter at the inlet with the flow (each
 * inlet cell by its share of the inflow) at the scene's concentration,
 * in steps of DT_FINES, and are moved through the solved field: drag
 * integrated exactly, carried round the grains (a contact keeps the
 * fluid's tangential motion; a parcel walled in leaves by the most open
 * way of its pore), and captured only by mechanics: straining at a
 * throat smaller than the fine or in a junction, bridging as a Poisson
 * crowd at d_f / d_t above the scene's onset (read from the suspended
 * concentration of the parcel's slice), attachment after a
 * Tufenkji-Elimelech collision where the Hamaker adhesion (A 1e-20 J)
 * beats the drag; no fitted knob of the continuum tier ([fines]
 * adhesion, filtration, bridging_gain) is used.  Retained fines coat the
 * grains of their cell, which narrows the throats later fines meet (the
 * retired handles' deposits included), and lower the cell's fluid
 * fraction and its permeability, Kozeny-Carman on the surface of the
 * grains and the fines together (fouled, cfd.h cfd_fouled), re-solving
 * the flow when a permeability moves by more than cfd's tolerance
 * (two-way).  The parcel mass is the largest stage
 * injection over [fines] parcels (or a container charge over [fines]
 * parcels on the rig, at most PARCEL_PORE of a cell's pores: parcel_mass);
 * books are whole parcels, so injected =
 * suspended + retained + out + back exactly.  The stage reports the
 * retained mass by mechanism, the profile along the flow, the front (90
 * % of the retained mass) and the permeability loss.  No cell holds
 * more than 0.64 of its clean pores as fines (fines.h "The pores' room":
 * the tier hands fines its fluid fraction's pore volumes).  Pore blocking
 * (fines.h; counted and reported always, applied to the flow and the
 * cake only with [fines] pore_blocking = on or arch, off by default: see
 * the note on it below why): a
 * bridged parcel shuts fines / ceil(d_t / d_f) throats and a
 * strained one a throat a fine, of the pack's own throat count per cell
 * (its grains times n_e - 2); the shut throats' d_t^4-weighted
 * effective-medium block b of each slice across the flow gives the
 * cell's k a factor 1 - b, not below the k of a cake of the fines at
 * random close packing (cake_floor), through
 * cfd_set_fraction_k, so the flow is re-solved when it moves k past
 * cfd's tolerance; later fines at a shut face are strained there (the
 * cake); retired handles carry their blocks as their deposits.  With
 * pore_blocking = arch an arch forms only where the drag on its fines
 * stays within their adhesion at its ends (fines.h "Arches that fail":
 * fewer and smaller arches at higher viscosity and rate, and fewer as a
 * slice shuts), and the cake takes only the shut throats' real share of
 * the flow.  Not modelled: no closed bridge is released by the flow
 * (detachment is of attached fines above u_detach, off here).  With
 * [fines] drag_release = on (off by default) the fines held by adhesion,
 * attached (one contact) or wedged in a junction (two), stay only while
 * it beats the drag at their cell's speed, and are released when a new
 * flow breaks that (fines.h "Drag release").
 *
 * Fines from the slabs ([rock] erosion = on; off by default).  The faces'
 * skin of loose fines (sim/cfd/erosion.h: a rolling torque balance of
 * O'Neill's drag and Goldman-Cox-Brenner's torque against the Hamaker
 * adhesion at DMT's contact radius, over a log-normal skin) is released
 * where the wall cells' shear R_h |grad p| of the solved flow exceeds its
 * critical, as parcels d_f / 2 off the face (fines_add_wall), and booked
 * apart: the observation's m_in is the inlet's, m_eroded the slabs', and
 * m_in + m_eroded = deposit + suspended + retained + out.  Why off: the
 * median fine's critical shear is 0.38 Pa, the wall cells' 93 / 186 / 280
 * Pa at V6's 100 / 200 / 300 mL/min (onset near 0.4 mL/min), so the whole
 * skin goes at every rate; a source that does not grow with the rate
 * lengthens the fronts most where the inlet brings least, and V6's front
 * then falls with the rate (0.94, 0.86, 0.83 L) where the paper's rises.
 *
 * The planner's rules (tier.h enum sim_rule; plan.c's rows): this tier
 * honours mech.history (the stress band above), flow.resolve (the 1 %
 * permeability change), fines.idle and run.march (fines_run: nothing
 * suspended and none arriving is steady), flow.darcy (below pore Re 0.1)
 * and, through the scene the planner hands it, grains.plastic and
 * grains.rve (the whole cell is refused: not built).  Each can be undone
 * for a stage by struct sim_stage's `full` (`fracsim run --no-skip
 * RULE`).  The work is counted (struct sim_tally): DEM steps, flow solves,
 * parcel sub-steps and moves, marched fines steps.
 *
 * Outputs (sim_tier_cfddem_outputs, process-wide, set by fracsim): a stage
 * report after each settling (width, embedment distribution per face,
 * porosity, the grid and its solve, kw against Kozeny-Carman, why the pack
 * moved, the cost), VTK snapshots of the fluid grid (fluid fraction,
 * pressure, permeability, velocity) and of the grains, and a progress bar
 * that appears once a run has taken more than a second. */
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "tier.h"
#include "err.h"
#include "fileio.h"
#include "fluid.h"
#include "dem.h"
#include "dem_cell.h"
#include "dem_report.h"
#include "dem_vtk.h"
#include "cfd.h"
#include "fines.h"
#include "erosion.h"
#include "tier_grains.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define FLUID_FORCE_FRAC 0.01   /* of the mean contact force: the pack moves */
#define GRID_D50 2.5            /* cell side in median diameters, at least: the
				 * default of [grains] grid (scene.c) */
#define SEED 20260415
#define PROFILE_BINS TG_PROFILE_BINS /* slices of the stage report's profiles */
#define FRONT_BINS 200          /* slices the front is found in (0.5 % of L) */
#define Q_MIN 1e-9              /* m3/s (0.06 mL/min, pore Re near 0.005): the flow
				 * solved below it (and at none), in the Darcy limit,
				 * which rescales exactly to any smaller flow */
#define RESOLVE_TOL 1e-3        /* relative change of flow or viscosity: re-solve */
/* [fines] pore_blocking (scene.h), off by default: with it on, the pack
 * plugs at the inlet (losses 89-99 % on V5/V6, most runs refused at dp
 * above the closure stress), and flow.resolve's skip no longer keeps kw
 * within its 2 % (test_plan_grains test_resolve: 4.13e-13 m3 in full,
 * 1.44e-14 skipped).  With arch (arches that fail under the drag) V5/V6
 * lose 13-20 % at 10-20 mPa.s and 100-300 mL/min (paper 35-80 %), with
 * the fronts where off has them, but at 1 mPa.s the arches hold and V4's
 * 4 % pack plugs (0.27 um2.cm against 80), V5's loss still falls with
 * viscosity and V6's is flat with rate; so the default stays off.
 * test_resolve with arch at 0.87 mPa.s fails the same way as with on: the
 * inlet slice plugs in some realizations and not in others (stage 1 loss
 * over four fines seeds 94/42/7/97 % skipped, 94/94/94/7 % in full), the
 * answer being bimodal at the test's parcels, whichever the rule. */
#define K_BLOCKED 1e-3          /* the least k factor of a cell, whatever its
				 * cake (below): keeps the flow solvable */
#define PHI_JAM (1.0 - PHI_CAKE) /* the fines' share of a full cell's pores
				 * (fines.c's cap, the same packing) */
#define PHI_CAKE 0.36           /* porosity of the fines' cake: random close
				 * packing of spheres (Scott and Kilgour, J. Phys.
				 * D 2, 863, 1969) */
#define DT_FINES 0.05           /* s, the fines' outer step (the flow is updated
				 * between): about one grid cell of travel at the
				 * lab's rate */
#define PARCELS_STAGE 4000      /* parcels for the largest stage injection of
				 * the schedule (the resolution): the default of
				 * [fines] parcels (scene.c) */
#define PARCEL_PORE 0.01        /* the rig's parcel: at most this share of a
				 * strip cell's mean pore volume, as solid */
#define PARCEL_SLOTS 131072     /* parcels held at once (suspended + retained) */
#define BAR 30                  /* progress bar characters */
/* [rock] erosion = on (erosion.h has the law): the slabs' skin of loose
 * fines.  From the paper: the slab's porosity (Table 1, 20.3 %) and its
 * clay share (§2.1: 24 % illite and 6 % montmorillonite by mass); the
 * median size is the scene's fines', the face's modulus the scene's [rock]
 * modulus with the grain tiers' Poisson ratio (DEM_NU).  Assumed, not in
 * the paper: */
#define ER_SKIN 50e-6           /* m, assumed: the loose skin of each face, 5 of the
				 * scene's 10 um fines deep */
#define ER_SIGMA_G 2.5          /* assumed: the skin's fines sizes, geometric
				 * standard deviation by mass (log-normal) */
#define ER_E_FINE 72e9          /* Pa, assumed: the fine's modulus (silica) */
#define ER_NU_FINE 0.17         /* assumed: its Poisson ratio (silica) */
#define ER_SLAB_PHI 0.203       /* the slab's porosity (Table 1) */
#define ER_CLAY 0.30            /* the slab's clay share by mass (§2.1) */

static FILE *g_report, *g_progress;
static double g_bar_after;      /* s of wall time before the bar shows */
static char g_vtk_dir[1024];

void
sim_tier_cfddem_outputs(FILE *report, const char *vtk_dir, FILE *progress, double after)
{
	g_report = report;
	g_progress = progress;
	g_bar_after = after;
	snprintf(g_vtk_dir, sizeof(g_vtk_dir), "%s", vtk_dir != NULL ? vtk_dir : "");
}

struct cfdt {
	struct scene s;
	struct dem_cell_spec spec;
	struct dem_cell *dc;
	struct cfd *f;                  /* the strip's grid, NULL before a settling */
	int n_rve[3], tiles, n[3];      /* RVE grid, tiles along x, strip grid */
	double side;                    /* m, the RVE along x and y */
	double Ls;                      /* m, the strip: tiles x side (the cell's L
					 * within half a tile) */
	double zlo, zhi;                /* m, the slab planes at the last settling */
	double p_out_grid;              /* Pa, the grid's outlet pressure */
	double mu_grid;                 /* Pa.s, the grid's viscosity */
	int forch, brink;               /* the grid solves the Forchheimer, Brinkman terms */
	struct cfd_plan plan;           /* the regime of the last solve, and why */
	double *alpha_rve, *d_rve;      /* the RVE's field (n_rve cells) */
	double *alpha, *dcell;          /* the strip's (n cells), clean */
	double *alpha_f;                /* the strip's with the fines deposits */
	double *dmix;                   /* the Sauter diameter of grains and deposits
					 * (cfd_fouled: Carman on the mixture) */
	double *dflow;                  /* what the flow is handed: dmix, or dcell
					 * for the clean solve */
	double *dep_carry;              /* m3 per cell, deposits of retired fines handles */
	double *plug_carry;             /* m3 per cell, of dep_carry the fines in shut
					 * throats or on them (plugs, below) */
	double *blk_carry;              /* 2 per cell: the throats' block b and the flow
					 * share shut s, retired handles (fines.h) */
	double *kf_buf;                 /* per cell, the shut throats' k factor */
	double *kf_f;                   /* kf_buf when some factor is below 1, else NULL */
	struct fines_network net;       /* the pore faces of the last handle's pack */
	double inj_pending;             /* kg injected, not yet a whole parcel, of the
					 * retired handle: the next one's */
	double *pbuf;                   /* 3 per strip cell: velocities */
	double *tx, *ty, *tz, *tr;      /* the grains tiled over the strip */
	size_t ntiled;
	/* the fines (fines.h): one handle per settled pack */
	struct fines *fp;
	double m_parcel;                /* kg per parcel (0: not chosen yet) */
	double c_inj, c_ret, c_out, c_back;     /* kg in the strip, retired handles */
	double c_mech[FINES_NMECH];
	uint64_t c_parcels, c_moves;
	uint64_t c_n_ret, c_n_out, c_n_back;   /* parcels, retired handles */
	double *keep;                   /* suspended parcels carried to the next handle */
	struct erosion *er;             /* the slab faces' loose fines ([rock] erosion) */
	double *er_tau;                 /* Pa per wall cell (erosion.h), scratch */
	long *er_n;                     /* parcels per wall cell, scratch */
	size_t nkeep, capkeep;
	long fouled_solves;
	double cpu_fines;
	int lift_stop;                  /* c_begin: stop a stage's fines once it lifts */
	double lifted_at;               /* s into the stage's fines when p_out + dp
					 * passed the stress (-1: not lifted) */
	double t_fines;                 /* s of fines marched in this stage */
	double kw, kw_clean;            /* m3, the last solve's (fouled and clean) */
	double mu_fines;                /* Pa.s of the fines handle */
	long fines_solves;              /* the solve the fines handle's flow is from */
	double *prof;                   /* s.cells, scratch of the profile */
	double d32;                     /* m, the grains' Sauter diameter */
	double sigma, max_sigma;        /* Pa, s' last settled at (-1: never) */
	double mu;                      /* Pa.s set by the stage (0: the scene's law) */
	struct cell_load ld;
	struct dem_stage_result sr;
	struct dem_report rep;
	struct cfd_result fr;           /* the last solve */
	double q_solved, mu_solved;     /* m3/s through the strip, Pa.s */
	double f_ratio;                 /* largest fluid / contact force, last check */
	double f_ratio_moved;           /* the ratio the pack last moved at (0: none) */
	const char *moved;              /* why the pack last moved */
	int stage, nstage;
	unsigned full;                  /* SIM_RULE_* to do in full (the last begin's) */
	struct sim_tally work;          /* DEM steps, parcel sub-steps, marched steps
					 * (solves, moves and the books: c_tally) */
	long settles, solves, fluid_moves;
	double cpu_settle, cpu_fluid;   /* s, over the run */
	double t0;                      /* s, wall clock at create (progress bar) */
	int bar_shown;
	char err[FR_ERRLEN];
};

static double
clk(clockid_t c)
{
	struct timespec t;

	clock_gettime(c, &t);
	return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static double
viscosity(const struct cfdt *m)
{
	if (m->mu > 0.0)
		return m->mu;
	return m->s.visc_auto ? fluid_brine_viscosity(m->ld.temp, m->s.salinity)
			      : m->s.viscosity;
}

/* The progress bar: the share of the stages done (the stage in hand
 * counted by its phase, 0..1), on one line rewritten in place, once the
 * run has taken g_bar_after seconds of wall time. */
static void
progress(struct cfdt *m, double phase, const char *what)
{
	double t = clk(CLOCK_MONOTONIC) - m->t0, share;
	char bar[BAR + 1];
	int k;

	if (g_progress == NULL || (t < g_bar_after && !m->bar_shown))
		return;
	share = m->nstage > 0 ? ((double)(m->stage > 0 ? m->stage - 1 : 0) + phase)
				/ (double)m->nstage : 0.0;
	if (share > 1.0)
		share = 1.0;
	k = (int)(share * BAR + 0.5);
	memset(bar, '#', (size_t)k);
	memset(bar + k, ' ', (size_t)(BAR - k));
	bar[BAR] = '\0';
	fprintf(g_progress, "\rcfd-dem [%s] %3.0f%% stage %d/%d %-22s %6.1f s", bar,
		100 * share, m->stage, m->nstage, what, t);
	fflush(g_progress);
	m->bar_shown = 1;
}

/* The grains of the dem tier (sim_tier_dem_spec: the one material set,
 * the pack, the cache), always on the RVE: the fluid field is the RVE's
 * tiled along the flow, and a whole-cell fluid is not built. */
static int
spec_from_scene(struct dem_cell_spec *c, const struct scene *s, char *err, size_t errlen)
{
	if (s->grains_domain == SCENE_DOMAIN_CELL) {
		snprintf(err, errlen, "cfd-dem tier: %s%s[grains] domain = cell: this tier runs on "
			 "a representative volume only (expected rve or auto; the whole-cell "
			 "fluid is not built)", s->path, s->path[0] ? ": " : "");
		return FR_EINVAL;
	}
	struct scene t = *s;
	t.grains_domain = SCENE_DOMAIN_RVE;
	int rc = sim_tier_dem_spec(&t, c, NULL, 0, err, errlen);
	if (rc < 0)
		return rc;
	c->domain = DEM_DOMAIN_RVE;
	c->density_scale = 0;           /* none: the rig's steps are real time */
	c->seed = s->grains_seed > 0 ? (uint64_t)s->grains_seed : SEED;   /* [grains] seed */
	return 0;
}

/* Cells across an extent: [grains] grid median diameters wide or more,
 * and at least 2 Sauter diameters when the closure reads the cell's own
 * average (a cell must hold grains enough for its porosity to be the
 * pack's); with [grains] smooth the closure reads the fraction filtered to
 * a width fixed in grains, not the cell's, so the floor is the scene's
 * grid alone (the bench's grid ladder, acc-grid.ini). */
static int
grid_n(double extent, double d50, double d32, double grid_d50, bool smoothed)
{
	int n = (int)floor(extent / fmax(grid_d50 * d50, smoothed ? 0.0 : 2.0 * d32));

	return n < 1 ? 1 : n;
}

/* The kw of the last solve, by the rig's equation on the strip (its
 * length Ls, its extent side across the flow and its flow): exact at any
 * flow and viscosity in the Darcy limit, within RESOLVE_TOL with the
 * Forchheimer term (solve re-solves beyond); and the cell's dp at the flow
 * and viscosity now, the same equation turned round. */
static double
kw_now(const struct cfdt *m, double *dp)
{
	double mu = viscosity(m);

	*dp = 0.0;
	if (m->f == NULL || !(m->kw > 0.0))
		return 0.0;
	if (m->ld.flow > 0.0)
		*dp = mu * m->ld.flow * m->s.length / (m->s.width * m->kw);
	return m->kw;
}

/* Whether the inlet's pore pressure (the back pressure + dp, dp set) is
 * above the closure stress with some flow: the fluid, not the pack, would
 * hold the slabs apart (the planner's lift test). */
static bool
lifts(const struct cfdt *m, double *dp)
{
	kw_now(m, dp);
	return m->ld.flow > 0.0 && m->ld.p_out + *dp > m->ld.stress;
}

/* Whether a retained fine is a plug (fines.h "Pore blocking"): in the
 * throat it shut or piled on one (bridged; strained at a throat it does
 * not fit, or on a shut face or jammed fines, stored with d_t 0), not a
 * coat on the grains (attached; wedged in a junction wider than itself). */
static bool
is_plug(const struct fines_parcel *q, double d_f)
{
	return q->state == FINES_RETAINED
		&& ((q->mech == FINES_BRIDGE && q->d_t > 0.0)
		    || (q->mech == FINES_STRAIN && q->d_t <= d_f));
}

/* Add the live handle's plugs (m3 of solid per cell) to v. */
static void
live_plugs(const struct cfdt *m, double *v)
{
	const struct fines_parcel *pp;
	size_t np, nc = (size_t)m->n[0] * (size_t)m->n[1] * (size_t)m->n[2];
	double vp = m->m_parcel / m->s.rho_s;

	if (m->fp == NULL)
		return;
	pp = fines_parcels(m->fp, &np);
	for (size_t i = 0; i < np; i++)
		if (is_plug(&pp[i], m->s.d_f) && pp[i].cell < nc)
			v[pp[i].cell] += vp;
}

/* Retire the fines handle (its pack is about to move, or its viscosity
 * changed): its books go to the carried totals, its deposits to
 * dep_carry on the grid as it is, its suspended parcels to keep (x, y and
 * the height as a share of the gap) for the next handle. */
static int
retire(struct cfdt *m)
{
	struct fines_books b;
	const struct fines_parcel *pp;
	size_t np, nc = (size_t)m->n[0] * (size_t)m->n[1] * (size_t)m->n[2];
	const double *d;

	if (m->fp == NULL)
		return 0;
	fines_books(m->fp, &b);
	m->c_inj += (double)b.injected * m->m_parcel;
	m->c_ret += (double)b.retained * m->m_parcel;
	m->c_out += (double)b.out_outlet * m->m_parcel;
	m->c_back += (double)b.out_inlet * m->m_parcel;
	for (int k = 0; k < FINES_NMECH; k++)
		m->c_mech[k] += (double)b.by_mech[k] * m->m_parcel;
	m->c_parcels += b.injected - b.suspended;
	m->c_n_ret += b.retained;
	m->c_n_out += b.out_outlet;
	m->c_n_back += b.out_inlet;
	m->c_moves += b.moves;
	/* the suspended ones are carried as parcels: not injected again */
	m->c_inj -= (double)b.suspended * m->m_parcel;
	if (m->dep_carry == NULL && !(m->dep_carry = calloc(nc, sizeof(double))))
		return FR_ENOMEM;
	d = fines_deposit(m->fp);
	for (size_t c = 0; c < nc; c++)
		m->dep_carry[c] += d[c];
	if (m->plug_carry == NULL && !(m->plug_carry = calloc(nc, sizeof(double))))
		return FR_ENOMEM;
	live_plugs(m, m->plug_carry);
	/* the shut throats: the shares (carried ones included) go on */
	if (m->blk_carry == NULL && !(m->blk_carry = calloc(2 * nc, sizeof(double))))
		return FR_ENOMEM;
	if (fines_block(m->fp, m->blk_carry, m->blk_carry + nc, m->err, sizeof(m->err)) < 0)
		return FR_EINVAL;
	fines_network(m->fp, &m->net);
	m->inj_pending = fines_pending(m->fp);
	pp = fines_parcels(m->fp, &np);
	m->nkeep = 0;
	for (size_t i = 0; i < np; i++) {
		if (pp[i].state != FINES_SUSPENDED)
			continue;
		if (m->nkeep == m->capkeep) {
			size_t cap = m->capkeep ? 2 * m->capkeep : 1024;
			double *k = realloc(m->keep, 3 * cap * sizeof(double));

			if (k == NULL)
				return FR_ENOMEM;
			m->keep = k;
			m->capkeep = cap;
		}
		m->keep[3 * m->nkeep] = pp[i].x[0];
		m->keep[3 * m->nkeep + 1] = pp[i].x[1];
		m->keep[3 * m->nkeep + 2] = (pp[i].x[2] - m->zlo) / (m->zhi - m->zlo);
		m->nkeep++;
	}
	fines_free(m->fp);
	m->fp = NULL;
	return 0;
}

/* An amount per cell (m3) onto a grid of nz cells across the width from
 * old_nz: each column's sum spread evenly. */
static int
remap_amount(const struct cfdt *m, int old_nz, double **v)
{
	size_t ncol = (size_t)m->n[0] * (size_t)m->n[1], nc = ncol * (size_t)m->n[2];
	double *nd;

	if (*v == NULL)
		return 0;
	if (!(nd = calloc(nc, sizeof(double))))
		return FR_ENOMEM;
	for (size_t col = 0; col < ncol; col++) {
		double sum = 0.0;

		for (int k = 0; k < old_nz; k++)
			sum += (*v)[col + ncol * (size_t)k];
		for (int k = 0; k < m->n[2]; k++)
			nd[col + ncol * (size_t)k] = sum / m->n[2];
	}
	free(*v);
	*v = nd;
	return 0;
}

/* dep_carry (and plug_carry) onto a grid with another number of cells
 * across the width (the only count that changes): each column's deposit
 * spread evenly. */
static int
remap_deposits(struct cfdt *m, int old_nz)
{
	size_t ncol = (size_t)m->n[0] * (size_t)m->n[1], nc = ncol * (size_t)m->n[2];
	double *nd;

	if (m->dep_carry == NULL || old_nz == m->n[2])
		return 0;
	if (remap_amount(m, old_nz, &m->dep_carry) < 0
	    || remap_amount(m, old_nz, &m->plug_carry) < 0)
		return FR_ENOMEM;
	if (m->blk_carry != NULL) {
		/* the blocks alike: each column's mean (shares, not amounts) */
		size_t onc = ncol * (size_t)old_nz;

		if (!(nd = calloc(2 * nc, sizeof(double))))
			return FR_ENOMEM;
		for (int h = 0; h < 2; h++)
			for (size_t col = 0; col < ncol; col++) {
				double sum = 0.0;

				for (int k = 0; k < old_nz; k++)
					sum += m->blk_carry[h * onc + col + ncol * (size_t)k];
				for (int k = 0; k < m->n[2]; k++)
					nd[h * nc + col + ncol * (size_t)k] = sum / old_nz;
			}
		free(m->blk_carry);
		m->blk_carry = nd;
	}
	return 0;
}

/* The fluid fraction of the settled pack: the RVE's field, tiled over the
 * strip (the slabs' planes moved with the settling). */
static int
fraction(struct cfdt *m)
{
	const struct dem *d = m->dc->d;
	const double zlo = d->wall[0].off, zhi = -d->wall[1].off;
	struct cfd_pack pk = { d->n, d->x, d->y, d->z, d->r, { 0.0, 0.0, zlo },
			       { m->side, m->side, zhi }, { 1, 1, 0 } };
	int rc, nr[3], old_nz = m->n[2];
	size_t nrc, nc;

	if ((rc = retire(m)) < 0)
		return rc;
	nr[0] = nr[1] = grid_n(m->side, m->s.d50, m->d32, m->s.grains_grid, m->s.grains_smooth > 0);
	nr[2] = grid_n(zhi - zlo, m->s.d50, m->d32, m->s.grains_grid, m->s.grains_smooth > 0);
	nrc = (size_t)nr[0] * (size_t)nr[1] * (size_t)nr[2];
	if (m->alpha_rve == NULL || memcmp(nr, m->n_rve, sizeof(nr)) != 0) {
		/* the grid changes only with the number of cells across the width */
		free(m->alpha_rve);
		free(m->d_rve);
		free(m->alpha);
		free(m->dcell);
		free(m->pbuf);
		free(m->alpha_f);
		free(m->dmix);
		free(m->kf_buf);
		m->alpha = m->dcell = m->pbuf = m->alpha_f = m->dmix = m->dflow = NULL;
		m->kf_buf = m->kf_f = NULL;
		memcpy(m->n_rve, nr, sizeof(nr));
		m->n[0] = nr[0] * m->tiles;
		m->n[1] = nr[1];
		m->n[2] = nr[2];
		nc = nrc * (size_t)m->tiles;
		m->alpha_rve = malloc(nrc * sizeof(double));
		m->d_rve = malloc(nrc * sizeof(double));
		m->alpha = malloc(nc * sizeof(double));
		m->dcell = malloc(nc * sizeof(double));
		m->pbuf = malloc(3 * nc * sizeof(double));
		m->alpha_f = malloc(nc * sizeof(double));
		m->dmix = malloc(nc * sizeof(double));
		m->dflow = m->dmix;
		m->kf_buf = malloc(nc * sizeof(double));
		if (!m->alpha_rve || !m->d_rve || !m->alpha || !m->dcell || !m->pbuf
		    || !m->alpha_f || !m->dmix || !m->kf_buf || remap_deposits(m, old_nz) < 0) {
			snprintf(m->err, sizeof(m->err), "cfd-dem: out of memory for a grid of "
				 "%zu cells", nc);
			return FR_ENOMEM;
		}
	}
	if (m->tx == NULL) {
		m->ntiled = d->n * (size_t)m->tiles;
		m->tx = malloc(m->ntiled * sizeof(double));
		m->ty = malloc(m->ntiled * sizeof(double));
		m->tz = malloc(m->ntiled * sizeof(double));
		m->tr = malloc(m->ntiled * sizeof(double));
		if (!m->tx || !m->ty || !m->tz || !m->tr) {
			snprintf(m->err, sizeof(m->err), "cfd-dem: out of memory for %zu tiled "
				 "grains", m->ntiled);
			return FR_ENOMEM;
		}
	}
	/* the grains tiled along the strip, for the fines' contacts */
	for (int t = 0; t < m->tiles; t++)
		for (size_t i = 0; i < d->n; i++) {
			size_t k = (size_t)t * d->n + i;
			double xr = fmod(d->x[i], m->side), yr = fmod(d->y[i], m->side);

			m->tx[k] = (xr < 0 ? xr + m->side : xr) + t * m->side;
			m->ty[k] = yr < 0 ? yr + m->side : yr;
			m->tz[k] = d->z[i];
			m->tr[k] = d->r[i];
		}
	/* [grains] points: the point count of the same fraction (the bench's
	 * ladder of it converges to the exact overlap, the default).
	 * [grains] smooth: the fraction filtered by a Gaussian of that width
	 * in grains (cfd_fraction_gauss), periodic along x and y as the RVE
	 * is, reflected at the slabs: the closure reads the same averaged
	 * pack on every grid, which a finer grid only samples more finely
	 * (the bench's grid ladder, acc-grid.ini) */
	if (m->s.grains_smooth > 0)
		rc = cfd_fraction_gauss(&pk, nr, m->s.grains_smooth * m->s.d50, m->alpha_rve,
					m->d_rve, m->err, sizeof(m->err));
	else
		rc = cfd_fraction(&pk, nr, m->s.grains_points > 0 ? CFD_FRAC_POINTS : CFD_FRAC_OVERLAP,
				  (int)m->s.grains_points, m->alpha_rve, m->d_rve, m->err,
				  sizeof(m->err));
	if (rc < 0)
		return rc;
	for (int k = 0; k < m->n[2]; k++)
		for (int j = 0; j < m->n[1]; j++)
			for (int i = 0; i < m->n[0]; i++) {
				size_t c = (size_t)i + (size_t)m->n[0] * ((size_t)j + (size_t)m->n[1]
									   * (size_t)k);
				size_t r = (size_t)(i % nr[0]) + (size_t)nr[0] * ((size_t)j + (size_t)nr[1]
									      * (size_t)k);

				m->alpha[c] = fmax(CFD_ALPHA_MIN, m->alpha_rve[r]);
				m->dcell[c] = m->d_rve[r] > 0.0 ? m->d_rve[r] : m->d32;
			}
	m->zlo = zlo;
	m->zhi = zhi;
	cfd_free(m->f);         /* the box moved: a new grid */
	m->f = NULL;
	return 0;
}

/* The solid volume of the fines retained per strip cell (m3): the live
 * handle's and the retired ones'. */
static void
deposits(struct cfdt *m, double *dep)
{
	size_t nc = (size_t)m->n[0] * (size_t)m->n[1] * (size_t)m->n[2];
	const double *d = m->fp != NULL ? fines_deposit(m->fp) : NULL;

	for (size_t c = 0; c < nc; c++)
		dep[c] = (m->dep_carry != NULL ? m->dep_carry[c] : 0.0) + (d != NULL ? d[c] : 0.0);
}

/* The cell's k factor when its throats are all shut: the flow goes on
 * through the fines that shut them, a cake of spheres d_f at PHI_CAKE,
 * by the same Kozeny-Carman as the cell's (cfd.h CFD_DRAG_CARMAN):
 * (d_f / d)^2 phi^3 / (1 - phi)^2 over the cell's alpha^3 / (1 -
 * alpha)^2, with the cell's alpha and d those the flow is handed (the
 * fouled fraction and the mixture's Sauter diameter: the factor is on
 * the mixture's k, so the fines are not counted again); not below
 * K_BLOCKED, at most 1 (a cell whose mixture is already tighter than the
 * cake takes no factor). */
static double
cake_floor(const struct cfdt *m, size_t c)
{
	return cfd_cake_factor(m->alpha_f[c], m->dmix[c], m->s.d_f, PHI_CAKE, K_BLOCKED);
}

/* The fouled field (cfd_fouled): the clean fraction less the deposits'
 * volume share, and the mixture's Sauter diameter, so that the closure's
 * k is Kozeny-Carman on the surface of grains and deposited fines
 * together; and the shut throats' permeability factor (fines.h "Pore
 * blocking": Kirkpatrick's effective medium on the pack's pore network,
 * 1 - b, not below the cake's, cake_floor), kf_f NULL when no throat is
 * shut.
 *
 * Why the mixture.  Kozeny-Carman on the grains' surface alone (the
 * fouled fraction with the grains' d) made a deposit of d_f = 10 um cost
 * what the same volume of grains costs: at small deposits d ln k / d phi
 * is 3 / alpha + 2 / (1 - alpha) for grains, 3 / alpha + 2 d / (d_f (1 -
 * alpha)) for the fines' surface, 7 times more on V5/V6's 50/70 pack (d32
 * 261 um, alpha 0.3) and 19 times on 20/40 (600 um, 0.4).  A full cell
 * then took a rule of its own, the cake's k over the clean cell's as a
 * factor on the fouled closure, a drop of 300-1000 times (K_BLOCKED) in
 * one parcel.  Counted as surface, the fines cost from the first parcel
 * (k falls as (S_g / (S_g + S_f))^2 at small deposits, S_f = 6 phi /
 * d_f), and the law is continuous and strictly falling up to the pores'
 * cap (PHI_JAM of the clean pores, fines.h "The pores' room"), where
 *     k_cap / k_cake = alpha^3 / (alpha + (1 - alpha) (d_f / d) / PHI_JAM)^2,
 * 0.8-0.93 alpha on these packs (0.23 on 50/70 at alpha 0.3, 0.37 on 20/40
 * at 0.4): the cell is its grains (no flow) and a cake of the fines filling
 * its pores, and a cake in a share alpha of the volume round impermeable
 * grains conducts about alpha of the cake alone (Maxwell's 2 alpha / (3 -
 * alpha), Bruggeman's alpha^1.5 on either side).  So a full cell needs no
 * rule of its own; the cap stops the deposits (fines.c), and the cell's k
 * stops with them.
 *
 * What the surface term over- and understates (not tuned).  fines.h puts
 * the retained fines as a coat on the grains of their cell.  Kozeny-
 * Carman counts each fine's whole surface as wetted: a monolayer on a
 * grain hides part of its own and the grain's surface, so the coat's cost
 * is overstated, by up to about 2 in S_f (4 in its share of 1 / k), while
 * the deposit is thin; fines wedged in junctions or in pore bodies out of
 * the main paths sit in near-still fluid and cost less than the law says;
 * fines in the throats, which carry the pack's resistance, cost more than
 * a surface spread evenly (pore blocking's effective medium, below). 
 *
 * Pore blocking (on, arch): each fine counted once.  A fine in a shut
 * throat (a plug: is_plug) is in the effective medium's 1 - b, the throat
 * it took out of the network; spread as surface over the open pores as
 * well, it would be counted twice.  So the blocked cell's k is Kozeny-
 * Carman on the grains and the coating fines alone (fraction and surface)
 * times 1 - b, not below the cake's; and, since a cell that fills up is a
 * cake of its fines whichever way they came (the effective medium's b
 * stops at the throats of the kind, the surface law does not), never above
 * Kozeny-Carman on the whole mixture.  The factor handed with the
 * mixture's field is then
 *     kf = min(1, max(k_cake, k_coat (1 - b)) / k_mix),
 * not below K_BLOCKED: the more restrictive of the two pictures, never
 * their product; continuous, and 1 - b where a cell has no plug. */
static void
fouled(struct cfdt *m)
{
	size_t nc = (size_t)m->n[0] * (size_t)m->n[1] * (size_t)m->n[2];
	double vc = m->Ls / m->n[0] * m->side / m->n[1] * (m->zhi - m->zlo) / m->n[2];
	double *coat = m->pbuf, *ac = m->pbuf + nc, *dc = m->pbuf + 2 * nc;
	int any = 0;

	deposits(m, coat);
	cfd_fouled(nc, m->alpha, m->dcell, m->d32, coat, vc, m->s.d_f, m->alpha_f, m->dmix);
	m->kf_f = NULL;
	if (!m->s.pore_blocking || (m->fp == NULL && m->blk_carry == NULL))
		return;
	/* the coat: the deposits less the plugs (ac as scratch) */
	for (size_t c = 0; c < nc; c++)
		ac[c] = m->plug_carry != NULL ? m->plug_carry[c] : 0.0;
	live_plugs(m, ac);
	for (size_t c = 0; c < nc; c++)
		coat[c] = fmax(0.0, coat[c] - ac[c]);
	cfd_fouled(nc, m->alpha, m->dcell, m->d32, coat, vc, m->s.d_f, ac, dc);
	/* the blocks into coat, now free */
	if (m->fp != NULL) {
		if (fines_block(m->fp, coat, NULL, NULL, 0) < 0)
			return;
	} else
		memcpy(coat, m->blk_carry, nc * sizeof(double));
	for (size_t c = 0; c < nc; c++) {
		m->kf_buf[c] = cfd_blocked_factor(m->alpha_f[c], m->dmix[c], ac[c], dc[c], coat[c],
						  m->s.d_f, PHI_CAKE, K_BLOCKED);
		any |= m->kf_buf[c] < 1.0;
	}
	if (any)
		m->kf_f = m->kf_buf;
}

/* The regime of flow q (m3/s through the cell) at viscosity mu, by the
 * fluid's planner (cfd.h cfd_plan: Darcy below pore Re 0.1, Forchheimer up
 * to 150 and the mean flow beyond (k-epsilon not built); Brinkman where a cell is
 * open enough), from the grains' Sauter diameter and the fouled field. */
static int
plan_flow(struct cfdt *m, double q, double mu, struct cfd_plan *pl)
{
	size_t nc = (size_t)m->n[0] * (size_t)m->n[1] * (size_t)m->n[2];
	struct cfd_plan_in in;
	double sum = 0.0, amax = 0.0;
	int rc;

	for (size_t c = 0; c < nc; c++) {
		sum += m->alpha_f[c];
		amax = fmax(amax, m->alpha_f[c]);
	}
	memset(&in, 0, sizeof(in));
	in.d = m->d32;
	in.alpha = fmin(sum / (double)nc, 0.999);
	in.alpha_max = fmin(fmax(amax, in.alpha), 0.999);
	in.q = q;
	in.w = m->zhi - m->zlo;
	in.height = m->s.width;
	in.mu = mu;
	in.rho = m->s.rho_f;
	in.h = fmin(fmin(m->Ls / m->n[0], m->side / m->n[1]), (m->zhi - m->zlo) / m->n[2]);
	in.drag = CFD_DRAG_CARMAN;
	if ((rc = cfd_plan(&in, pl, m->err, sizeof(m->err))) < 0)
		return rc;
	return 0;
}

/* The grid for viscosity mu and the planned regime, its fraction set. */
static int
grid(struct cfdt *m, const struct cfd_plan *pl, double mu)
{
	struct cfd_params p;
	int rc;

	memset(&p, 0, sizeof(p));
	memcpy(p.n, m->n, sizeof(p.n));
	p.lo[2] = m->zlo;
	p.hi[0] = m->Ls;
	p.hi[1] = m->side;
	p.hi[2] = m->zhi;
	p.periodic[1] = 1;
	p.frac = CFD_FRAC_OVERLAP;
	p.drag = CFD_DRAG_CARMAN;
	p.mu = mu;
	p.rho = m->s.rho_f;
	p.p_out = m->ld.p_out;
	p.p_in = m->ld.p_out + 1e3;
	p.forchheimer = pl->forchheimer;
	p.brinkman = pl->brinkman;
	p.precond = CFD_PRECOND_MG;
	cfd_free(m->f);
	if (!(m->f = cfd_new(&p, m->err, sizeof(m->err))))
		return FR_EINVAL;
	m->forch = p.forchheimer;
	m->brink = p.brinkman;
	m->mu_grid = mu;
	m->p_out_grid = p.p_out;
	if ((rc = cfd_set_fraction_k(m->f, m->alpha_f, m->dflow, m->d32, m->kf_f, m->err,
				     sizeof(m->err))) < 0)
		return rc;
	return 0;
}

/* Solve for the flow and viscosity now, unless the last solution stands:
 * in the Darcy limit any flow and viscosity rescale it exactly; with the
 * Forchheimer term it stands while both are within RESOLVE_TOL of it.  A
 * new viscosity or regime needs a new grid. */
static int
solve(struct cfdt *m)
{
	double c0 = clk(CLOCK_PROCESS_CPUTIME_ID), mu = viscosity(m);
	double q = fmax(m->ld.flow, Q_MIN), qs = q * m->side / m->s.width;
	struct cfd_plan pl;
	int forch, rc;

	if ((rc = plan_flow(m, q, mu, &pl)) < 0)
		return rc;
	/* flow.darcy in full: the inertial term solved (Picard) below pore Re
	 * 0.1 too, where the planner drops it */
	if ((m->full & SIM_RULE_DARCY) && !pl.forchheimer)
		pl.forchheimer = 1;
	forch = pl.forchheimer;
	if (m->f != NULL && m->fr.dp > 0.0 && forch == m->forch && pl.brinkman == m->brink
	    && (!forch || (fabs(qs / m->q_solved - 1) < RESOLVE_TOL
			   && fabs(mu / m->mu_solved - 1) < RESOLVE_TOL)))
		return 0;
	if ((m->f == NULL || forch != m->forch || pl.brinkman != m->brink
	     || (forch && fabs(mu / m->mu_grid - 1) >= 1e-12))
	    && (rc = grid(m, &pl, mu)) < 0)
		return rc;
	m->plan = pl;
	m->q_solved = qs;
	m->mu_solved = m->mu_grid;
	rc = cfd_solve_flow(m->f, qs, &m->fr, m->err, sizeof(m->err));
	m->cpu_fluid += clk(CLOCK_PROCESS_CPUTIME_ID) - c0;
	m->solves++;
	if (rc < 0 || !(m->fr.dp > 0.0)) {
		m->fr.dp = 0.0;
		m->kw = 0.0;
		return rc < 0 ? rc : FR_ERANGE;
	}
	/* the rig's equation on the strip */
	m->kw = m->mu_solved * m->q_solved * m->Ls / (m->side * m->fr.dp);
	return 0;
}

/* The clean pack's kw, then (with deposits) the fouled one's. */
static int
solve_both(struct cfdt *m)
{
	size_t nc = (size_t)m->n[0] * (size_t)m->n[1] * (size_t)m->n[2];
	int rc, any = 0;

	fouled(m);
	any = m->kf_f != NULL;
	for (size_t c = 0; c < nc && !any; c++)
		any = m->alpha_f[c] != m->alpha[c];
	if (any) {
		double *t = m->alpha_f, *tk = m->kf_f;

		m->alpha_f = m->alpha;          /* the clean field, for one solve */
		m->dflow = m->dcell;
		m->kf_f = NULL;
		m->fr.dp = 0.0;
		if (m->f != NULL)
			cfd_set_fraction(m->f, m->alpha, m->dcell, m->d32, NULL, 0);
		rc = solve(m);
		m->alpha_f = t;
		m->dflow = m->dmix;
		m->kf_f = tk;
		if (rc < 0)
			return rc;
		m->kw_clean = m->kw;
		if ((rc = cfd_set_fraction_k(m->f, m->alpha_f, m->dflow, m->d32, m->kf_f, m->err,
					     sizeof(m->err))) < 0)
			return rc;
		m->fr.dp = 0.0;
		return solve(m);
	}
	m->fr.dp = 0.0;
	if ((rc = solve(m)) < 0)
		return rc;
	m->kw_clean = m->kw;
	return 0;
}

/* The strip's share of a cell's quantity (mass, flow): side / W. */
static double
strip_share(const struct cfdt *m)
{
	return m->side / m->s.width;
}

/* The parcel mass: the largest stage injection of the schedule over
 * [fines] parcels, or (the rig, whose recipe the scene does not know) a
 * container charge at c_in over [fines] parcels, at most PARCEL_PORE of
 * the mean pore volume of a strip cell as solid.
 *
 * Why the bound on the rig.  The charge of a 10 wt% recipe (100 mL at
 * 107 kg/m3, 10.7 g, 1.6 g of it in the strip) over 4000 parcels made each
 * parcel 8.9 % of a cell's pore volume: a cell's deposit then grew by
 * tenths of its pores at a time, and the time to clog the inlet moved
 * with the resolution (12, 15, 17 s after the fines start at 36 %, 8.9 %,
 * 2.2 %).  The bound (then 2 %) kept a cell's filling at 50 parcels or
 * more whatever the charge (17 800 for that charge; the clog then came 19
 * s after the fines start); a dilute charge (1 % fines: 0.9 %) was not
 * touched (nor is it at 1 %).  At that bound a short 10 % injection
 * retained the share and lost the permeability of 4 times finer parcels
 * within 3 % (grains' Kozeny-Carman), where a 5 % bound was 13 % off
 * (tests/sim/test_tier_cfddem.c, test_rig_parcels).
 * The bound was 2 % until the mixture's Kozeny-Carman (cfd_fouled), where
 * each parcel's surface costs k at once: on the paper's cell at 3 MPa,
 * 200 mL/min, a 10 % charge (tests/bench/bench_rig_fines), the 2 % bound
 * put dP at 80.7 / 266 / 1953 kPa after 3 / 4 / 6 s of fines where 1, 0.5
 * and 0.25 % give 45.0 / 46.3 / 46.0, 81.0 / 81.5 / 80.8 and 235 / 228 /
 * 230 (the slabs lift in the 10th second in all three, the 7th at 2
 * %): the 2 % parcel's lumps tripled dP each second where the converged
 * trace rises 1.7-2 times.  Two realizations at 1 % are within 4 % of 0.25 %'s to 6
 * s (0.24 MPa) and 6-9 % high at 7 s (0.40 against 0.376 MPa; 0.5 %:
 * 0.373); the last two seconds before the lift (above 0.7 MPa) scatter by
 * 15-35 % between realizations at any of these resolutions (which slice
 * shuts first), and the slabs lift in the same second.  The cost: 1.2
 * times the 2 % bound's CPU (0.5 %: 2, 0.25 %: 3.5).  At most 64 parcels a
 * cell at the cap, 0.64 / PARCEL_PORE.
 * The fracsim path keeps [fines] parcels over its largest injection, which
 * bench accuracy ladders. */
static double
parcel_mass(const struct cfdt *m, double c_in)
{
	size_t nc = (size_t)m->n[0] * (size_t)m->n[1] * (size_t)m->n[2];
	double big = 0.0, pore = 0.0, mp;

	for (int i = 0; i < m->s.sched.n; i++) {
		const struct scene_stage *st = &m->s.sched.st[i];

		if (st->fines > 0 && st->injection > 0 && st->flow > 0)
			big = fmax(big, scene_fines_conc(&m->s, st->fines) * st->flow
				   * st->injection);
	}
	if (big > 0.0)
		return big * strip_share(m) / m->s.parcels;  /* [fines] parcels */
	mp = c_in * m->s.container_volume * strip_share(m) / m->s.parcels;
	/* the clean pack's pores (the fraction is set: a settling came first) */
	for (size_t c = 0; c < nc && m->alpha != NULL; c++)
		pore += m->alpha[c];
	pore *= m->Ls / m->n[0] * m->side / m->n[1] * (m->zhi - m->zlo) / m->n[2] / (double)nc;
	if (pore > 0.0 && mp > PARCEL_PORE * pore * m->s.rho_s)
		mp = PARCEL_PORE * pore * m->s.rho_s;
	return mp;
}

/* A fines handle on the grid and pack as they are, for the viscosity
 * now; the parcels a retired handle left suspended go back in. */
static int
ensure_fines(struct cfdt *m, double c_in)
{
	struct fines_params fp;
	struct cfd_pack pk = { m->ntiled, m->tx, m->ty, m->tz, m->tr, { 0.0, 0.0, m->zlo },
			       { m->Ls, m->side, m->zhi }, { 0, 1, 0 } };
	double mu = viscosity(m);

	if (m->fp != NULL && fabs(mu / m->mu_fines - 1) < RESOLVE_TOL)
		return 0;
	if (m->fp != NULL && retire(m) < 0)
		return FR_ENOMEM;
	if (!(m->m_parcel > 0.0))
		m->m_parcel = parcel_mass(m, c_in);
	if (!(m->m_parcel > 0.0)) {
		snprintf(m->err, sizeof(m->err), "cfd-dem: no parcel mass for fines at %.4g kg/m3",
			 c_in);
		return FR_EINVAL;
	}
	memset(&fp, 0, sizeof(fp));
	memcpy(fp.n, m->n, sizeof(fp.n));
	fp.lo[2] = m->zlo;
	fp.hi[0] = m->Ls;
	fp.hi[1] = m->side;
	fp.hi[2] = m->zhi;
	fp.periodic[1] = 1;
	fp.mu = mu;
	fp.rho = m->s.rho_f;
	fp.g[2] = -9.81;        /* the slabs horizontal, the pack's width vertical */
	fp.d_f = m->s.d_f;
	fp.rho_f = m->s.rho_s;
	/* capture from the fines' own mechanics (fines.h), not the continuum
	 * tier's fitted knobs ([fines] adhesion, bridging_gain): adhesion is
	 * the Hamaker sphere-plate force, A 1e-20 J (silica across water,
	 * the order of Israelachvili's 0.8e-20 J for quartz; the value
	 * colloid filtration work uses), z0 0.4 nm; the same A in the
	 * collision efficiency; the onset of bridging the scene's (the
	 * paper's 0.1) */
	fp.f_adh = 0.0;
	fp.hamaker = 1e-20;
	fp.temp = m->ld.temp > 0.0 ? m->ld.temp : 298.15;
	fp.bridge_ratio = m->s.bridge_ratio;
	fp.capture = FINES_CAP_PHYSICAL;
	fp.cake = m->s.pore_blocking != SCENE_BLOCK_OFF;   /* the cake goes with the
							     * blocked flow */
	fp.arch = m->s.pore_blocking == SCENE_BLOCK_ARCH;
	fp.release = m->s.drag_release;   /* [fines] drag_release (fines.h) */
	fp.m_parcel = m->m_parcel;
	fp.capacity = PARCEL_SLOTS;
	fp.seed = m->s.fines_seed > 0 ? (uint64_t)m->s.fines_seed : SEED;    /* [fines] seed */
	if (!(m->fp = fines_new(&fp, &pk, m->err, sizeof(m->err))))
		return FR_EINVAL;
	{
		/* the deposits stop at 0.64 of the pores the flow sees (fines.h
		 * "The pores' room"): the clean fraction's */
		size_t nc = (size_t)m->n[0] * (size_t)m->n[1] * (size_t)m->n[2];
		double vc = m->Ls / m->n[0] * m->side / m->n[1] * (m->zhi - m->zlo) / m->n[2];
		for (size_t c = 0; c < nc; c++)
			m->pbuf[c] = fmin(m->alpha[c], 1.0) * vc;
		if (fines_set_pores(m->fp, m->pbuf, m->err, sizeof(m->err)) < 0)
			return FR_EINVAL;
	}
	m->mu_fines = mu;
	m->fines_solves = -1;
	/* the retired handles' deposits narrow this one's throats too, and
	 * the throats they shut stay shut */
	if (m->dep_carry != NULL && fines_set_carried(m->fp, m->dep_carry, m->err,
						       sizeof(m->err)) < 0)
		return FR_EINVAL;
	if (m->blk_carry != NULL && fines_set_carried_block(m->fp, m->blk_carry, m->blk_carry
							     + (size_t)m->n[0] * (size_t)m->n[1]
							     * (size_t)m->n[2], m->err,
							     sizeof(m->err)) < 0)
		return FR_EINVAL;
	for (size_t i = 0; i < m->nkeep; i++) {
		double x[3] = { fmin(fmax(m->keep[3 * i], 0.0), m->Ls * (1 - 1e-12)),
				m->keep[3 * i + 1],
				m->zlo + fmin(fmax(m->keep[3 * i + 2], 1e-6), 1 - 1e-6)
				* (m->zhi - m->zlo) };

		if (fines_add(m->fp, x, NULL, m->err, sizeof(m->err)) < 0)
			return FR_ERANGE;
	}
	/* (retire took them off the carried injection: this handle counts
	 * them as injected, by fines_add) */
	m->nkeep = 0;
	/* the retired handle's part of a parcel: lost at every re-settling
	 * before (the pore blocking re-settles the pack often: 1 % of a
	 * stage's fines went so in test_tier_cfddem) */
	if (m->inj_pending > 0.0 && fines_inject(m->fp, m->inj_pending, m->err,
						  sizeof(m->err)) < 0)
		return FR_ERANGE;
	m->inj_pending = 0.0;
	return 0;
}

/* The solved flow to the fines, when it is newer than theirs. */
static int
flow_to_fines(struct cfdt *m)
{
	int rc;

	if (m->fines_solves == m->solves)
		return 0;
	if ((rc = cfd_velocity(m->f, m->pbuf)) < 0
	    || (rc = fines_set_flow(m->fp, m->pbuf, m->alpha_f, m->err, sizeof(m->err))) < 0)
		return rc;
	m->fines_solves = m->solves;
	return 0;
}

/* Two-way coupling: the deposits lower the fraction; the flow is solved
 * again when cfd_set_fraction says a cell's permeability moved by more
 * than its tolerance (1 %). */
static int
couple(struct cfdt *m)
{
	int rc;

	fouled(m);
	if ((rc = cfd_set_fraction_k(m->f, m->alpha_f, m->dflow, m->d32, m->kf_f, m->err,
				     sizeof(m->err))) < 0)
		return rc;
	/* flow.resolve in full: after every fines step, whatever the change */
	if (rc == 1 || (m->full & SIM_RULE_RESOLVE)) {
		m->fr.dp = 0.0;
		if ((rc = solve(m)) < 0)
			return rc;
		m->fouled_solves++;
	}
	return 0;
}

/* The parcels in the pack's fluid: the live handle's and those a retired
 * handle left in keep for the next one (a re-settling between two fines
 * steps), which are as suspended as the others and must go on moving. */
static uint64_t
suspended(const struct cfdt *m)
{
	struct fines_books b;

	/* with no handle, the parcels a retired one left suspended (they
	 * wait for the next handle; counted as none, they were dropped when
	 * the pack re-settled after the injection) */
	if (m->fp == NULL)
		return m->nkeep;
	fines_books(m->fp, &b);
	return b.suspended + m->nkeep;
}

/* [rock] erosion = on: the slab faces' loose fines released by the solved
 * wall shear (sim/cfd/erosion.h), as parcels in the wall cells.  The
 * shear of a wall cell is R_h |grad p| (erosion_wall_shear) with the
 * gradient along the faces (x and y) of the last solve's pressure,
 * scaled to the flow now as the fluid check does, the cell's fouled
 * fraction and its grains' Sauter diameter.  The parcel is the tier's
 * (the scene's fines' d_f): the eroded fines are carried and captured
 * as the injected are.  Called once per fines step, before the idle test
 * (the released parcels make the pack not idle). */
static int
slab_erosion(struct cfdt *m, double c_in)
{
	const size_t nx = (size_t)m->n[0], ny = (size_t)m->n[1], nxy = nx * ny;
	double dp, scale, hx, hy;
	const double *p, *a;
	long n;
	int rc;

	if (!m->s.erosion || m->f == NULL || !(m->ld.flow > 0.0) || !(m->fr.dp > 0.0))
		return 0;
	if (m->er == NULL) {
		struct erosion_params ep;

		memset(&ep, 0, sizeof(ep));
		memcpy(ep.n, m->n, sizeof(ep.n));
		ep.lo[2] = m->zlo;
		ep.hi[0] = m->Ls;
		ep.hi[1] = m->side;
		ep.hi[2] = m->zhi;
		ep.d_m = m->s.d_f;
		ep.sigma_g = ER_SIGMA_G;
		ep.hamaker = 1e-20;     /* the parcels' (ensure_fines) */
		ep.z0 = 0.4e-9;
		ep.e_fine = ER_E_FINE;
		ep.nu_fine = ER_NU_FINE;
		ep.e_wall = m->s.rock_modulus;
		ep.nu_wall = DEM_NU;
		ep.inventory = ER_SKIN * (1.0 - ER_SLAB_PHI) * m->s.rho_s * ER_CLAY;
		if (!(m->er = erosion_new(&ep, m->err, sizeof(m->err))))
			return FR_EINVAL;
		m->er_tau = calloc(erosion_nwall(m->er), sizeof(double));
		m->er_n = calloc(erosion_nwall(m->er), sizeof(long));
		if (!m->er_tau || !m->er_n)
			return FR_ENOMEM;
	}
	kw_now(m, &dp);
	scale = dp * (m->Ls / m->s.length) / m->fr.dp;  /* the strip's, at the flow now */
	p = cfd_pressure(m->f);
	a = cfd_alpha(m->f);
	hx = m->Ls / m->n[0];
	hy = m->side / m->n[1];
	for (size_t w = 0; w < erosion_nwall(m->er); w++) {
		int top;
		size_t col = erosion_wall_cell(m->er, w, &top) % nxy;
		size_t c = col + (top ? nxy * (size_t)(m->n[2] - 1) : 0), i = col % nx, j = col / nx;
		double pl = i > 0 ? p[c - 1] : m->p_out_grid + m->fr.dp;
		double pr = i < nx - 1 ? p[c + 1] : m->p_out_grid;
		double gx = (pl - pr) / ((i > 0 ? hx : 0.5 * hx) + (i < nx - 1 ? hx : 0.5 * hx));
		double gy = ny > 1 ? (p[c - j * nx + ((j + ny - 1) % ny) * nx]
				      - p[c - j * nx + ((j + 1) % ny) * nx]) / (2.0 * hy) : 0.0;

		/* Kozeny's R_h = alpha_f / S_v, the deposits' surface counted */
		m->er_tau[w] = erosion_wall_shear(a[c], m->dflow[c], hypot(gx, gy) * scale);
	}
	if (!(m->m_parcel > 0.0))
		m->m_parcel = parcel_mass(m, c_in);
	if (!(m->m_parcel > 0.0)) {
		/* no fines in the schedule: the strip's skin over [fines] parcels */
		struct erosion_books b;

		erosion_books(m->er, &b);
		m->m_parcel = b.inventory / m->s.parcels;
	}
	if ((n = erosion_release(m->er, m->er_tau, m->m_parcel, m->er_n, m->err,
				 sizeof(m->err))) <= 0)
		return n < 0 ? (int)n : 0;
	if ((rc = ensure_fines(m, c_in)) < 0 || (rc = flow_to_fines(m)) < 0)
		return rc;
	for (size_t w = 0; w < erosion_nwall(m->er); w++) {
		int top;
		size_t col = erosion_wall_cell(m->er, w, &top) % nxy;

		if (m->er_n[w] > 0
		    && fines_add_wall(m->fp, col + (top ? nxy * (size_t)(m->n[2] - 1) : 0),
				      m->er_n[w], m->err, sizeof(m->err)) < 0)
			return FR_ERANGE;
	}
	return 0;
}

/* dt seconds of fines arriving at c_in (kg/m3) with the flow: injected at
 * the inlet, moved through the solved field, deposited, the flow updated,
 * in steps of DT_FINES.  Once none arrive and none are suspended the pack
 * is steady (frozen, its flow solved, its deposits fixed): the rest is one
 * step (run.march), with no parcel work (fines.idle); --no-skip marches
 * it at DT_FINES, or steps the parcels through it. */
static int
fines_run(struct cfdt *m, double c_in, double dt)
{
	double c0 = clk(CLOCK_PROCESS_CPUTIME_ID), t = 0.0;
	int rc = 0;

	if (m->lift_stop && m->lifted_at >= 0.0)
		return 0;                 /* lifted: the planner refuses the stage */
	while (t < dt) {
		double h = fmin(DT_FINES, dt - t);
		double mass = c_in > 0.0 && m->ld.flow > 0.0
			      ? c_in * m->ld.flow * h * strip_share(m) : 0.0;

		if ((rc = slab_erosion(m, c_in)) < 0)
			break;
		int idle = !(mass > 0.0) && suspended(m) == 0;

		if (idle && !(m->full & SIM_RULE_STEADY))
			h = dt - t;
		m->work.marched++;
		/* a handle that never was has no parcels to step in any case */
		if (idle && (!(m->full & SIM_RULE_IDLE) || m->fp == NULL)) {
			t += h;
			continue;
		}
		if ((rc = ensure_fines(m, c_in)) < 0 || (rc = flow_to_fines(m)) < 0)
			break;
		if (mass > 0.0 && (rc = (int)fines_inject(m->fp, mass, m->err,
							   sizeof(m->err))) < 0)
			break;
		m->work.parcel_steps++;
		if ((rc = fines_step(m->fp, h, m->err, sizeof(m->err))) < 0
		    || (rc = couple(m)) < 0)
			break;
		t += h;
		/* the inlet's pore pressure above the closure: the fluid would
		 * lift the pistons, and the planner refuses the stage at its end
		 * whatever follows (the deposits that raised dp stay); the rest
		 * of the stage's parcels would only be work on a pack that is no
		 * longer held */
		double dp;

		if (m->lift_stop && lifts(m, &dp)) {
			m->lifted_at = m->t_fines + t;
			break;
		}
	}
	m->t_fines += t;
	m->cpu_fines += clk(CLOCK_PROCESS_CPUTIME_ID) - c0;
	if (rc < 0 && g_report != NULL)
		fprintf(g_report, "cfd-dem: fines: %s\n", m->err);
	return rc < 0 ? rc : 0;
}

/* Retained fines (kg) in nb equal slices of the strip: the live handle's
 * parcels and the retired deposits. */
static void
retained_slices(const struct cfdt *m, int nb, double *kg)
{
	size_t ncol = (size_t)m->n[0] * (size_t)m->n[1];

	for (int b = 0; b < nb; b++)
		kg[b] = 0.0;
	if (m->fp != NULL)
		fines_profile(m->fp, nb, FINES_NONE, kg, NULL, 0);
	if (m->dep_carry == NULL)
		return;
	for (size_t c = 0; c < ncol * (size_t)m->n[2]; c++) {
		int i = (int)(c % (size_t)m->n[0]);
		int b = (int)(((double)i + 0.5) / m->n[0] * nb);

		kg[b < nb ? b : nb - 1] += m->dep_carry[c] * m->s.rho_s;
	}
}

/* The largest fluid force on a grain over the mean contact force: each
 * grain feels the pressure gradient of its cell over its share of the
 * solid, |dp/dx| V / (1 - alpha) (the force the fluid puts on the solid
 * per unit volume, shared by volume), at the flow now.  Also the mean
 * gradient (Pa/m) into *g. */
static double
fluid_force_ratio(struct cfdt *m, double *g)
{
	const struct dem *d = m->dc->d;
	const double *p = cfd_pressure(m->f), *a = cfd_alpha(m->f);
	const int nx = m->n[0], ny = m->n[1], nz = m->n[2];
	const double hx = m->Ls / nx;
	double dp, fmax_ = 0.0, pin, pout;

	kw_now(m, &dp);
	*g = dp / m->s.length;
	if (!(m->rep.force.mean > 0.0) || !(dp > 0.0) || !(m->fr.dp > 0.0))
		return 0.0;
	dp *= m->Ls / m->s.length;      /* the strip's, at the flow now */
	pout = m->p_out_grid;
	pin = pout + m->fr.dp;
	for (size_t i = 0; i < d->n; i++) {
		double v = 4.0 / 3.0 * M_PI * d->r[i] * d->r[i] * d->r[i];
		double xr = fmod(d->x[i], m->side), yr = fmod(d->y[i], m->side);
		int ci = (int)floor((xr < 0 ? xr + m->side : xr) / (m->side / m->n_rve[0]));
		int cj = (int)floor((yr < 0 ? yr + m->side : yr) / (m->side / ny));
		int ck = (int)floor((d->z[i] - m->zlo) / ((m->zhi - m->zlo) / nz));
		double worst = 0.0;

		ci = ci < 0 ? 0 : ci >= m->n_rve[0] ? m->n_rve[0] - 1 : ci;
		cj = cj < 0 ? 0 : cj >= ny ? ny - 1 : cj;
		ck = ck < 0 ? 0 : ck >= nz ? nz - 1 : ck;
		/* the grain sits in every tile: take the steepest tile */
		for (int t = 0; t < m->tiles; t++) {
			int ii = t * m->n_rve[0] + ci;
			size_t c = (size_t)ii + (size_t)nx * ((size_t)cj + (size_t)ny * (size_t)ck);
			double pl = ii > 0 ? p[c - 1] : pin, pr = ii < nx - 1 ? p[c + 1] : pout;
			double hl = ii > 0 ? hx : 0.5 * hx, hr = ii < nx - 1 ? hx : 0.5 * hx;
			double gx = fabs(pl - pr) / (hl + hr);

			gx *= v / fmax(1.0 - a[c], 1e-3);
			if (gx > worst)
				worst = gx;
		}
		/* the last solve was at q_solved, mu_solved: scale to now */
		worst *= dp / m->fr.dp;
		if (worst > fmax_)
			fmax_ = worst;
	}
	return fmax_ / m->rep.force.mean;
}

static int
report(struct cfdt *m)
{
	return tg_report(m->dc->d, m->s.grain_strength, &m->rep);
}

/* The fluid-force check: when the fluid's force on some grain passes
 * FLUID_FORCE_FRAC of the mean contact force, the pack is settled again at
 * the same stress with the mean force on the solid as a body force along
 * the flow, and the flow solved on it.  Not again while the ratio stays
 * within 10 % of the one it last moved at (the rig steps at 1 Hz).
 *
 * Before that re-settle, the pore pressure at the inlet (the back
 * pressure plus dp) above the closure stress is refused: the fluid, not
 * the pack, would hold the slabs apart, so no pack settled under that push means anything (the
 * planner's end-of-stage check says the same, but only after the tier has
 * re-settled the pack with it: the stress suite met pushes of 39 and 160
 * MPa of dp against 0.2 and 4.65 MPa of closure, which then read as grains
 * gaining energy).  The same test as the planner's, p_out + dp > stress
 * with some flow, made only where the push would re-settle the pack: the
 * rig's path steps through ramps where the closure is still below the
 * back pressure, with a push far too small to move a grain, and the
 * planner judges a stage at its end. */
static int
fluid_check(struct cfdt *m, double target)
{
	struct dem *d = m->dc->d;
	double g, phi = m->rep.porosity_mean, dp;
	int rc;

	m->f_ratio = fluid_force_ratio(m, &g);
	if (!(m->f_ratio > FLUID_FORCE_FRAC) || (m->f_ratio_moved > 0.0
	    && fabs(m->f_ratio / m->f_ratio_moved - 1) < 0.1))
		return 0;
	if (lifts(m, &dp)) {
		/* the rig's path begins no stage of its own (m->stage stays 0):
		 * the sequencer names its stage in the abort, so say none here */
		char at[32] = "";

		if (m->stage > 0)
			snprintf(at, sizeof at, " at stage %d", m->stage);
		snprintf(m->err, sizeof(m->err), "out of range: dp %.4g kPa above the closure "
			 "%.4g MPa%s (with the back pressure %.4g MPa the pore pressure "
			 "at the inlet is %.4g MPa): the fluid would lift the slabs, refused before "
			 "the pack is re-settled with that push (expected p_out + dp <= the closure "
			 "stress: lower the flow or the viscosity)", dp / 1e3, m->ld.stress / 1e6,
			 at, m->ld.p_out / 1e6, (m->ld.p_out + dp) / 1e6);
		return FR_ERANGE;
	}
	progress(m, 0.75, "re-settling (fluid)");
	m->f_ratio_moved = m->f_ratio;
	d->p.g[0] = g / (d->p.grain.rho * fmax(1.0 - phi, 1e-3));
	rc = dem_cell_stage(m->dc, target, &m->sr, m->err, sizeof(m->err));
	d->p.g[0] = 0.0;
	if (rc < 0 || (rc = report(m)) < 0 || (rc = fraction(m)) < 0
	    || (rc = solve_both(m)) < 0)
		return rc;
	m->moved = "fluid force";
	m->fluid_moves++;
	m->settles++;
	tg_count_settling(&m->work, m->sr.steps, m->dc->d, m->dc->s.hardness, &m->rep);
	return 0;
}

/* Settle at s' (Pa), then the fraction, the flow and the fluid-force
 * check. */
static int
settle(struct cfdt *m, double sp)
{
	const double target = tg_target(sp);
	struct dem *d = m->dc->d;
	double c0 = clk(CLOCK_PROCESS_CPUTIME_ID);
	int rc;

	progress(m, 0.05, "settling the pack");
	d->p.g[0] = 0.0;
	if ((rc = dem_cell_stage(m->dc, target, &m->sr, m->err, sizeof(m->err))) < 0
	    || (rc = report(m)) < 0)
		goto out;
	m->moved = "stress";
	m->settles++;
	tg_count_settling(&m->work, m->sr.steps, m->dc->d, m->dc->s.hardness, &m->rep);
	progress(m, 0.6, "fluid fraction");
	if ((rc = fraction(m)) < 0)
		goto out;
	progress(m, 0.7, "solving the flow");
	if ((rc = solve_both(m)) < 0)
		goto out;
	m->f_ratio_moved = 0.0;
	if ((rc = fluid_check(m, target)) < 0)
		goto out;
	m->sigma = sp;
	m->max_sigma = fmax(m->max_sigma, sp);
out:
	m->cpu_settle += clk(CLOCK_PROCESS_CPUTIME_ID) - c0;
	if (rc < 0 && g_report != NULL)
		fprintf(g_report, "cfd-dem: %s\n", m->err);
	return rc;
}

/* The fines books in the strip, kg: the live handle's and the retired
 * ones'. */
struct fbooks {
	double inj, ret, out, back, susp, mech[FINES_NMECH];
	double ero;                     /* of inj: eroded from the slabs (erosion.h) */
	uint64_t parcels, moves;
};

static void
fines_totals(const struct cfdt *m, struct fbooks *t)
{
	struct fines_books b;

	memset(t, 0, sizeof(*t));
	t->inj = m->c_inj;
	t->ret = m->c_ret;
	t->out = m->c_out;
	t->back = m->c_back;
	for (int k = 0; k < FINES_NMECH; k++)
		t->mech[k] = m->c_mech[k];
	t->parcels = m->c_parcels;
	t->moves = m->c_moves;
	if (m->er != NULL) {
		struct erosion_books eb;

		erosion_books(m->er, &eb);
		t->ero = (double)eb.parcels * m->m_parcel;
	}
	/* parcels between handles (retire took them off the carried
	 * injection; the next handle counts them injected again) */
	t->inj += (double)m->nkeep * m->m_parcel;
	t->susp = (double)m->nkeep * m->m_parcel;
	t->parcels += m->nkeep;
	if (m->fp == NULL)
		return;
	fines_books(m->fp, &b);
	t->inj += (double)b.injected * m->m_parcel;
	t->ret += (double)b.retained * m->m_parcel;
	t->out += (double)b.out_outlet * m->m_parcel;
	t->back += (double)b.out_inlet * m->m_parcel;
	t->susp += (double)b.suspended * m->m_parcel;
	for (int k = 0; k < FINES_NMECH; k++)
		t->mech[k] += (double)b.by_mech[k] * m->m_parcel;
	t->parcels += b.injected;
	t->moves += b.moves;
}

/* Where the cumulative retained mass along the flow reaches 90 % (m, in
 * the cell's length), from nb slices; 0 with nothing retained. */
static double
front_of(const struct cfdt *m, const double *kg, int nb)
{
	double tot = 0.0, acc = 0.0;

	for (int b = 0; b < nb; b++)
		tot += kg[b];
	if (!(tot > 0.0))
		return 0.0;
	for (int b = 0; b < nb; b++) {
		if (acc + kg[b] >= 0.9 * tot) {
			double f = kg[b] > 0 ? (0.9 * tot - acc) / kg[b] : 0.0;

			return ((double)b + f) / nb * m->s.length;
		}
		acc += kg[b];
	}
	return m->s.length;
}

static double
kozeny_carman(const struct cfdt *m)
{
	return tg_kozeny_carman(m->rep.porosity_mean, m->d32);
}

static void
print_report(const struct cfdt *m)
{
	const struct dem_report *r = &m->rep;
	const struct cfd_result *f = &m->fr;
	FILE *fp = g_report;
	double dp, kw = kw_now(m, &dp), kc = kozeny_carman(m) * r->width;
	double phi = r->porosity_mean;

	if (fp == NULL)
		return;
	if (m->bar_shown) {
		/* clear the bar's line; the next progress call draws it again */
		fprintf(g_progress, "\r%*s\r", BAR + 60, "");
		fflush(g_progress);
	}
	fprintf(fp, "cfd-dem stage %d: s' %.4g MPa, %zu grains in a %.3g mm RVE tiled %d "
		"times along the flow; %ld DEM steps (I <= %.2g), width %.4f mm, porosity %.4f\n",
		m->stage, m->sigma / 1e6, r->n_grains, m->side * 1e3, m->tiles, m->sr.steps,
		m->sr.inertial, r->width * 1e3, phi);
	for (int k = 0; k < 2; k++)
		fprintf(fp, "  embedment %s: %zu dented of %zu touching, mean %.4g um, p10 %.4g, "
			"p90 %.4g, max %.4g\n", k ? "top   " : "bottom", r->emb[k].count,
			r->touching[k], r->emb[k].mean * 1e6, r->emb[k].p10 * 1e6,
			r->emb[k].p90 * 1e6, r->emb[k].max * 1e6);
	fprintf(fp, "  fluid: %d x %d x %d cells (%.3g x %.3g x %.3g mm), fraction by "
		"%s, drag %s; CG %d iterations, residual %.2g, div %.2g\n",
		m->n[0], m->n[1], m->n[2], m->Ls / m->n[0] * 1e3,
		m->side / m->n[1] * 1e3, (m->zhi - m->zlo) / m->n[2] * 1e3,
		m->s.grains_smooth > 0 ? "a Gaussian filter of the pack at the cell centres"
		: m->s.grains_points > 0 ? "the point count" : "the exact overlap", f->drag,
		f->cg_iters, f->cg_resid, f->div_max);
	fprintf(fp, "  regime: %s: %s, %s (the planner: %s); pore Re up to %.3g in a cell, "
		"k/h^2 up to %.2g, %zu open cells\n",
		m->plan.regime == CFD_REGIME_FORCHHEIMER ? "Darcy-Forchheimer" : "Darcy-Brinkman",
		m->forch ? "Forchheimer term solved (Picard)" : "Darcy limit solved directly",
		m->brink ? "Brinkman term solved" : "Brinkman term dropped", m->plan.reason,
		f->re_max, f->brinkman_max, f->n_capped);
	fprintf(fp, "  kw %.5g um2.cm from the ports' dp %.4g kPa (kw = mu Q L / (W dP)); "
		"Kozeny-Carman on the measured pack %.5g um2.cm (d32 %.4g um): %+.2f %%\n",
		kw / 1e-14, dp / 1e3, kc / 1e-14, m->d32 * 1e6,
		kc > 0 ? 100 * (kw / kc - 1) : 0.0);
	fprintf(fp, "  pack moved: %s; fluid force / contact force up to %.2g (moves "
		"above %.2g)\n", m->moved, m->f_ratio, FLUID_FORCE_FRAC);
	{
		struct fbooks t;
		double kg[PROFILE_BINS], fk[FRONT_BINS], sc = 1.0 / strip_share(m), vb, front;

		fines_totals(m, &t);
		retained_slices(m, FRONT_BINS, fk);
		front = front_of(m, fk, FRONT_BINS);
		retained_slices(m, PROFILE_BINS, kg);
		fprintf(fp, "  fines (cell, mg): injected %.4g = retained %.4g (strain %.4g, "
			"bridge %.4g, attach %.4g) + suspended %.4g + out %.4g + back out the "
			"inlet %.4g; %llu parcels of %.3g ng, %llu sub-steps; front (90 %% of "
			"the retained) %.3g %% of L; clean kw %.5g um2.cm, loss %.3g %%; %ld "
			"re-solves for deposits\n",
			t.inj * sc * 1e6, t.ret * sc * 1e6, t.mech[FINES_STRAIN] * sc * 1e6,
			t.mech[FINES_BRIDGE] * sc * 1e6, t.mech[FINES_ATTACH] * sc * 1e6,
			t.susp * sc * 1e6, t.out * sc * 1e6, t.back * sc * 1e6,
			(unsigned long long)t.parcels, m->m_parcel * 1e12,
			(unsigned long long)t.moves, 100 * front / m->s.length,
			m->kw_clean / 1e-14, m->kw_clean > 0 ? 100 * (1 - m->kw / m->kw_clean) : 0.0,
			m->fouled_solves);
		if (m->er != NULL) {
			/* the slab source (erosion.h): of the injected, the eroded */
			struct erosion_books eb;
			struct erosion_params ep = { .d_m = m->s.d_f, .e_fine = ER_E_FINE,
						     .nu_fine = ER_NU_FINE, .e_wall = m->s.rock_modulus,
						     .nu_wall = DEM_NU };

			erosion_books(m->er, &eb);
			fprintf(fp, "  slab erosion: injected %.4g = %.4g through the inlet + %.4g "
				"eroded from the faces (mg, cell); skin %.4g mg, released %.4g "
				"(%.4g waiting for a whole parcel); critical wall shear %.4g Pa for "
				"the median %.3g um fine (rolling: O'Neill drag and Goldman-Cox-Brenner "
				"torque against the Hamaker adhesion at DMT's contact radius), sizes "
				"log-normal sigma_g %.3g; wall shear (R_h |grad p|) at first %.4g Pa "
				"mean, %.4g at the last step, up to %.4g, released share up to "
				"%.4g; the median fine's onset near %.3g mL/min (the wall shear "
				"in proportion to the flow)\n", t.inj * sc * 1e6,
				(t.inj - t.ero) * sc * 1e6, t.ero * sc * 1e6, eb.inventory * sc * 1e6,
				eb.released * sc * 1e6, eb.waiting * sc * 1e6,
				erosion_tau_crit(&ep, m->s.d_f), m->s.d_f * 1e6, ER_SIGMA_G,
				eb.tau_first, eb.tau_mean, eb.tau_max, eb.share_max,
				eb.tau_mean > 0.0 ? m->ld.flow * 6e7 * erosion_tau_crit(&ep, m->s.d_f)
				/ eb.tau_mean : 0.0);
		}
		{
			/* pore blocking (fines.h): the blocks and their k factor */
			size_t nc = (size_t)m->n[0] * (size_t)m->n[1] * (size_t)m->n[2], nfl = 0;
			double mean = 0.0, smean = 0.0, kmin = 1.0, flmean = 0.0;
			int have = 0;
			struct fines_network nw = m->net;

			if (m->fp != NULL) {
				fines_network(m->fp, &nw);
				have = fines_block(m->fp, m->pbuf, m->pbuf + nc, NULL, 0) == 0;
			} else if (m->blk_carry != NULL) {
				memcpy(m->pbuf, m->blk_carry, 2 * nc * sizeof(double));
				have = 1;
			}
			for (size_t c = 0; have && c < nc; c++) {
				double fl = cake_floor(m, c);
				double kf = fmax(fl, fmin(1.0, 1.0 - m->pbuf[c]));

				mean += m->pbuf[c] / (double)nc;
				smean += m->pbuf[nc + c] / (double)nc;
				kmin = fmin(kmin, kf);
				nfl += kf <= fl;
				flmean += fl / (double)nc;
			}
			struct fines_books lb = { 0 };

			if (m->fp != NULL)
				fines_books(m->fp, &lb);
			if (have)
				fprintf(fp, "  pore blocking: %.3g throats per grain (n_e - 2; %.3g "
					"faces found, %.3g open), z 4; mean block b %.3g, flow share "
					"through shut throats %.3g; k factor (1 - b) down to %.3g, %zu "
					"cells at the cake's (mean %.3g; Kirkpatrick EMT, d_t^4 "
					"weighted); this pack's fines: %llu arches failed under the "
					"drag, %llu parcels stopped at full cells, %llu turned back at a "
					"jammed inlet%s\n",
					nw.throats_per_grain, nw.faces, nw.open_faces, mean, smean, kmin,
					nfl, flmean, (unsigned long long)lb.broken,
					(unsigned long long)lb.jammed, (unsigned long long)lb.turned,
					m->s.pore_blocking == SCENE_BLOCK_ARCH ? " ([fines] pore_blocking "
					"= arch)" : m->s.pore_blocking ? " ([fines] pore_blocking = on)"
					: "; not applied to the flow ([fines] pore_blocking = off)");
		}
		vb = m->s.length / PROFILE_BINS * m->side * (m->zhi - m->zlo);
		fprintf(fp, "  retained along the flow (%d slices, kg/m3 of pack, inlet to "
			"outlet):", PROFILE_BINS);
		for (int b = 0; b < PROFILE_BINS; b++)
			fprintf(fp, " %.4g", kg[b] / vb);
		fprintf(fp, "\n");
	}
	fprintf(fp, "  cost so far: %ld settlings %.3g s CPU, %ld solves %.3g s CPU, fines "
		"%.3g s CPU\n", m->settles, m->cpu_settle, m->solves, m->cpu_fluid, m->cpu_fines);
	fflush(fp);
}

/* The grid as a legacy VTK structured-points file: fluid fraction,
 * pressure, Darcy permeability and superficial velocity per cell.  Written
 * whole or not at all (fio_write_atomic). */
static int
grid_body(FILE *fp, void *ctx)
{
	const struct cfdt *m = ctx;
	const size_t nc = cfd_ncells(m->f);
	const double *a = cfd_alpha(m->f), *p = cfd_pressure(m->f), *k = cfd_perm(m->f);

	fprintf(fp, "# vtk DataFile Version 3.0\nfracsim cfd-dem tier, stage %d at %.4g MPa\n"
		"ASCII\nDATASET STRUCTURED_POINTS\nDIMENSIONS %d %d %d\nORIGIN 0 0 %.17g\n"
		"SPACING %.17g %.17g %.17g\nCELL_DATA %zu\n", m->stage, m->sigma / 1e6,
		m->n[0] + 1, m->n[1] + 1, m->n[2] + 1, m->zlo, m->Ls / m->n[0],
		m->side / m->n[1], (m->zhi - m->zlo) / m->n[2], nc);
	fprintf(fp, "SCALARS fluid_fraction double 1\nLOOKUP_TABLE default\n");
	for (size_t c = 0; c < nc; c++)
		fprintf(fp, "%.17g\n", a[c]);
	fprintf(fp, "SCALARS pressure_Pa double 1\nLOOKUP_TABLE default\n");
	for (size_t c = 0; c < nc; c++)
		fprintf(fp, "%.17g\n", p[c]);
	fprintf(fp, "SCALARS permeability_m2 double 1\nLOOKUP_TABLE default\n");
	for (size_t c = 0; c < nc; c++)
		fprintf(fp, "%.17g\n", k[c]);
	fprintf(fp, "VECTORS velocity_m_s double\n");
	for (size_t c = 0; c < nc; c++)
		fprintf(fp, "%.17g %.17g %.17g\n", m->pbuf[3 * c], m->pbuf[3 * c + 1],
			m->pbuf[3 * c + 2]);
	return 0;
}

static int
grid_vtk(struct cfdt *m, const char *path)
{
	if (cfd_velocity(m->f, m->pbuf) < 0)
		memset(m->pbuf, 0, 3 * cfd_ncells(m->f) * sizeof(double));
	return fio_write_atomic(path, grid_body, m, m->err, sizeof(m->err));
}

/* The parcels as legacy VTK points: state (1 suspended, 2 retained) and
 * the capture mechanism (fines.h). */
static int
parcels_body(FILE *fp, void *ctx)
{
	const struct cfdt *m = ctx;
	size_t np, k = 0;
	const struct fines_parcel *pp = fines_parcels(m->fp, &np);

	for (size_t i = 0; i < np; i++)
		k += pp[i].state != FINES_FREE;
	fprintf(fp, "# vtk DataFile Version 3.0\nfracsim cfd-dem tier, fines parcels, stage %d\n"
		"ASCII\nDATASET POLYDATA\nPOINTS %zu double\n", m->stage, k);
	for (size_t i = 0; i < np; i++)
		if (pp[i].state != FINES_FREE)
			fprintf(fp, "%.17g %.17g %.17g\n", pp[i].x[0], pp[i].x[1], pp[i].x[2]);
	fprintf(fp, "VERTICES %zu %zu\n", k, 2 * k);
	for (size_t i = 0; i < k; i++)
		fprintf(fp, "1 %zu\n", i);
	fprintf(fp, "POINT_DATA %zu\nSCALARS state int 1\nLOOKUP_TABLE default\n", k);
	for (size_t i = 0; i < np; i++)
		if (pp[i].state != FINES_FREE)
			fprintf(fp, "%d\n", pp[i].state);
	fprintf(fp, "SCALARS mechanism int 1\nLOOKUP_TABLE default\n");
	for (size_t i = 0; i < np; i++)
		if (pp[i].state != FINES_FREE)
			fprintf(fp, "%d\n", pp[i].mech);
	return 0;
}

static int
parcels_vtk(struct cfdt *m, const char *path)
{
	return fio_write_atomic(path, parcels_body, m, m->err, sizeof(m->err));
}

static void
snapshot(struct cfdt *m)
{
	char path[1200], title[128];

	if (g_vtk_dir[0] == '\0' || m->f == NULL)
		return;
	snprintf(path, sizeof(path), "%s/fluid-stage%02d.vtk", g_vtk_dir, m->stage);
	if (grid_vtk(m, path) < 0 && g_report)
		fprintf(g_report, "cfd-dem: %s\n", m->err);
	snprintf(path, sizeof(path), "%s/grains-stage%02d.vtk", g_vtk_dir, m->stage);
	snprintf(title, sizeof(title), "fracsim cfd-dem tier, the RVE, stage %d at %.4g MPa",
		 m->stage, m->sigma / 1e6);
	if (dem_vtk_write(m->dc->d, path, title, m->err, sizeof(m->err)) < 0 && g_report)
		fprintf(g_report, "cfd-dem: %s\n", m->err);
	if (m->fp == NULL)
		return;
	snprintf(path, sizeof(path), "%s/parcels-stage%02d.vtk", g_vtk_dir, m->stage);
	if (parcels_vtk(m, path) < 0 && g_report)
		fprintf(g_report, "cfd-dem: %s\n", m->err);
}

static void c_free(void *model);

static int
c_create(void **model, const struct scene *s, char *err, size_t errlen)
{
	struct cfdt *m = calloc(1, sizeof(*m));
	int rc;

	*model = NULL;
	if (m == NULL)
		return FR_ENOMEM;
	m->lifted_at = -1.0;
	m->s = *s;
	m->t0 = clk(CLOCK_MONOTONIC);
	m->sigma = -1.0;
	m->nstage = s->sched.n;
	m->moved = "not yet settled";
	m->ld = (struct cell_load){ 0, s->sched.st[0].p_out, 0, s->sched.st[0].temp, 0 };
	if ((rc = spec_from_scene(&m->spec, s, err, errlen)) < 0) {
		c_free(m);
		return rc;
	}
	if (!(m->dc = dem_cell_new(&m->spec, err, errlen))) {
		char why[FR_ERRLEN];

		snprintf(why, sizeof(why), "%s", err);
		snprintf(err, errlen, "cfd-dem tier: %s", why);
		c_free(m);
		return FR_EINVAL;
	}
	m->side = m->dc->dom.size[0];
	m->tiles = (int)floor(s->length / m->side + 0.5);
	if (m->tiles < 1)
		m->tiles = 1;
	m->Ls = m->tiles * m->side;
	m->d32 = tg_sauter(m->dc->d);
	if (!(m->prof = calloc((size_t)s->cells, sizeof(double)))) {
		c_free(m);
		return FR_ENOMEM;
	}
	*model = m;
	return 0;
}

static int
c_begin(void *model, const struct sim_stage *stage)
{
	struct cfdt *m = model;
	const struct scene_stage *st = stage != NULL ? stage->st : NULL;
	int rc;

	if (st == NULL || !isfinite(st->stress) || !isfinite(st->p_out) || !(st->flow >= 0)
	    || !(st->temp > 0) || !(stage->mu >= 0))
		return FR_EINVAL;
	m->ld = (struct cell_load){ st->stress, st->p_out, st->flow, st->temp, 0 };
	m->mu = stage->mu;
	m->full = stage->full;
	m->stage++;
	m->lift_stop = 1;
	m->lifted_at = -1.0;
	m->t_fines = 0.0;
	{
		double sp = tg_effective(st->stress, st->p_out);

		/* mech.history: frozen within the band; in full, every stage */
		if (tg_moved(m->sigma, sp) || (m->full & SIM_RULE_FREEZE))
			rc = settle(m, sp);
		else {
			/* the same stress: the pack stays; the flow of this stage */
			m->moved = "not moved (the stress is within the re-settling band)";
			m->sr.steps = 0;        /* none this stage (the report's count) */
			rc = solve(m);
		}
		if (rc < 0)
			return rc;
	}
	if (st->fines > 0 && st->injection > 0 && st->flow > 0) {
		double c_in = scene_fines_conc(&m->s, st->fines), inj = fmin(st->injection, st->hold);

		progress(m, 0.8, "fines: injection");
		m->ld.c_in = c_in;
		if ((rc = fines_run(m, c_in, inj)) < 0)
			return rc;
		m->ld.c_in = 0.0;
		progress(m, 0.9, "fines: washing");
		if (st->hold > inj && (rc = fines_run(m, 0.0, st->hold - inj)) < 0)
			return rc;
	} else if ((rc = fines_run(m, 0.0, st->hold)) < 0)
		return rc;
	/* the deposits raised dp: the fluid's force on the grains again (not
	 * on a lifted pack, which the planner refuses) */
	if (m->lifted_at < 0.0 && (rc = fluid_check(m, tg_target(m->sigma))) < 0)
		return rc;
	m->lift_stop = 0;
	if (m->lifted_at >= 0.0 && g_report != NULL)
		fprintf(g_report, "cfd-dem stage %d: lifted after %.3g s of fines: p_out + dp "
			"above the closure stress %.4g MPa; the fines stopped there\n", m->stage,
			m->lifted_at, m->ld.stress / 1e6);
	progress(m, 1.0, "stage done");
	print_report(m);
	snapshot(m);
	return SIM_STAGE_SOLVED;
}

/* The rig's 1 Hz step: cheap unless the stress moved. */
static int
c_step(void *model, const struct cell_load *ld, double dt)
{
	struct cfdt *m = model;
	double sp;
	int rc;

	if ((rc = tg_step_begin(ld, dt, m->sigma, &m->ld, &m->mu, &sp)) < 0)
		return rc;
	if (rc > 0)
		rc = settle(m, sp);
	else
		rc = solve(m);  /* nothing when the last solution stands */
	if (rc < 0)
		return rc;
	/* fines only when some arrive or some are in the pack */
	if ((rc = fines_run(m, ld->c_in > 0.0 && isfinite(ld->c_in) ? ld->c_in : 0.0, dt)) < 0)
		return rc;
	return m->fouled_solves > 0 ? fluid_check(m, tg_target(m->sigma)) : 0;
}

static bool
c_idle(const void *model)
{
	return suspended(model) == 0;
}

static void
c_observe(const void *model, struct cell_obs *o)
{
	const struct cfdt *m = model;
	const struct dem_report *r = &m->rep;
	double dp, kw = kw_now(m, &dp), sc = 1.0 / strip_share(m);
	struct fbooks t;

	memset(o, 0, sizeof(*o));
	o->viscosity = viscosity(m);
	o->eff_stress = fmax(0.0, m->sigma);
	o->max_stress = m->max_sigma;
	if (m->f == NULL) {
		/* not settled yet: the pack as made fills the nominal width */
		o->width = m->s.pack_width;
		o->porosity = m->s.porosity0;
		return;
	}
	o->width = r->width;
	o->embed = 0.5 * (r->emb[0].mean + r->emb[1].mean);
	o->strain = 1.0 - (o->width + 2.0 * o->embed) / m->s.pack_width;
	o->porosity = r->porosity_mean;
	o->k_eff = o->width > 0.0 ? kw / o->width : 0.0;
	o->k_clean = o->width > 0.0 ? m->kw_clean / o->width : 0.0;
	if (m->ld.flow > 0.0) {
		o->conductivity = kw;
		o->dp = dp;
	}
	/* the fines, the strip's books scaled to the cell; the parcels that
	 * went back out through the inlet never entered the pack: they are
	 * the inlet's (m_deposit), so m_in = m_deposit + m_susp + m_ret +
	 * m_out exactly */
	fines_totals(m, &t);
	o->m_in = (t.inj - t.ero) * sc;        /* through the inlet */
	o->m_eroded = t.ero * sc;              /* from the slab faces */
	o->m_ret = t.ret * sc;
	o->m_out = t.out * sc;
	o->m_deposit = t.back * sc;
	o->m_susp = t.susp * sc;
	/* "damage" here is the fines' solid volume in the pack (m3), not a
	 * fitted law: it is what lowered k, and it is > 0 exactly when the
	 * loss 1 - k_eff / k_clean is the fines' */
	o->damage = t.ret * sc / m->s.rho_s;
	{
		double fk[FRONT_BINS];

		retained_slices(m, FRONT_BINS, fk);
		o->front = front_of(m, fk, FRONT_BINS);
	}
}

/* The retained fines per pack volume (kg/m3) at the scene's cells along
 * the flow. */
static size_t
c_profile(const void *model, double *x, double *sigma, size_t n)
{
	const struct cfdt *m = model;
	size_t c = (size_t)m->s.cells;
	/* per pack volume of the cell: the strip stands for the cell stretched
	 * by L / Ls, which carries the same mass (the books) */
	double vb = m->s.length / (double)c * m->side * (m->zhi - m->zlo);

	if (m->f != NULL)
		retained_slices(m, (int)c, m->prof);
	for (size_t i = 0; i < c && i < n; i++) {
		if (x != NULL)
			x[i] = m->s.length * ((double)i + 0.5) / (double)c;
		if (sigma != NULL)
			sigma[i] = m->f != NULL && vb > 0.0 ? m->prof[i] / vb : 0.0;
	}
	return c;
}

static void
c_free(void *model)
{
	struct cfdt *m = model;

	if (m == NULL)
		return;
	if (m->bar_shown && g_progress != NULL) {
		fputc('\n', g_progress);
		fflush(g_progress);
	}
	cfd_free(m->f);
	fines_free(m->fp);
	dem_cell_free(m->dc);
	free(m->alpha_f);
	free(m->dmix);
	free(m->kf_buf);
	free(m->dep_carry);
	free(m->plug_carry);
	free(m->blk_carry);
	free(m->tx);
	free(m->ty);
	free(m->tz);
	free(m->tr);
	free(m->keep);
	erosion_free(m->er);
	free(m->er_tau);
	free(m->er_n);
	free(m->prof);
	free(m->alpha_rve);
	free(m->d_rve);
	free(m->alpha);
	free(m->dcell);
	free(m->pbuf);
	free(m);
}

/* The last failure's own message (the DEM's "unstable: ...", the grid's,
 * the fluid's "out of range: dp ..."), for plan_run to name. */
static const char *
c_why(const void *model)
{
	return ((const struct cfdt *)model)->err;
}

static void
scan(struct sim_tally *a, const double *v, size_t n)
{
	if (v == NULL)
		return;
	for (size_t i = 0; i < n; i++)
		a->nonfinite += !isfinite(v[i]);
	a->fields += (double)n;
}

/* The work counted (the flow solves and parcel moves kept apart), the
 * books in parcels, over the live handle and the retired ones (a retired
 * handle's suspended parcels are the next one's injected, so they are
 * counted once; those between handles are injected and suspended), and
 * the fields looked at for NaN or Inf: the grid's fraction, pressure and
 * permeability, the live parcels' positions and velocities. */
static void
c_tally(const void *model, struct sim_tally *a)
{
	const struct cfdt *m = model;
	struct fines_books b;
	struct fbooks t;

	tg_tally_begin(a, &m->work, m->dc);
	a->flow_solves = (double)m->solves;
	fines_totals(m, &t);
	a->parcel_moves = (double)t.moves;
	a->parcels = true;
	a->injected = m->c_parcels + m->nkeep;  /* as fines_totals */
	a->suspended = m->nkeep;
	a->retained = m->c_n_ret;
	a->out_outlet = m->c_n_out;
	a->out_inlet = m->c_n_back;
	if (m->fp != NULL) {
		const struct fines_parcel *pp;
		size_t np;

		fines_books(m->fp, &b);
		a->injected += b.injected;
		a->suspended += b.suspended;
		a->retained += b.retained;
		a->out_outlet += b.out_outlet;
		a->out_inlet += b.out_inlet;
		pp = fines_parcels(m->fp, &np);
		for (size_t i = 0; i < np; i++)
			if (pp[i].state != FINES_FREE)
				scan(a, pp[i].x, 3), scan(a, pp[i].v, 3);
	}
	if (m->f != NULL) {
		size_t nc = cfd_ncells(m->f);

		scan(a, cfd_alpha(m->f), nc);
		scan(a, cfd_pressure(m->f), nc);
		scan(a, cfd_perm(m->f), nc);
	}
}

const struct sim_tier_ops sim_tier_cfd_dem = {
	.version = 1,
	.name = "cfd-dem",
	.summary = "grains, fluid and fines: the DEM RVE settled at each stress, the flow "
		   "solved on a grid over it, kw from the ports' dP, fines as parcels",
	.turbulence = false,
	.fines = true,
	.create = c_create,
	.begin = c_begin,
	.step = c_step,
	.idle = c_idle,
	.observe = c_observe,
	.profile = c_profile,
	.why = c_why,
	.tally = c_tally,
	.free = c_free,
	.rules = SIM_RULE_FREEZE | SIM_RULE_ELASTIC | SIM_RULE_RESOLVE | SIM_RULE_IDLE
		 | SIM_RULE_DARCY | SIM_RULE_STEADY | SIM_RULE_RVE,
};
