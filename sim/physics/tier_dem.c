/* tier_dem.c -- the `dem` tier: the mechanics from grains.
 *
 * The grain problem is sim/dem/dem_cell.h's: a pack of the scene's grains
 * (diameters uniform over the mesh's sieve openings, solid fraction 1 -
 * [proppant] porosity at the width [cell] pack_width) between two
 * elastic-perfectly-plastic rock slabs along z, the top one the servo
 * platen.  The domain is the scene's choice, [grains] domain:
 *   rve   a representative volume periodic along the flow and the height,
 *         [grains] rve median diameters square, tiled over the cell;
 *   cell  the whole cell [cell] length x width with steel side walls;
 *   auto  (the default) the RVE when the whole cell would hold more than
 *         20000 grains (the paper's 20/40 cell holds about 85000).
 * The pack is made geometrically, cached by its parameters and seed
 * (dem_cache.h: V2's two moduli share one pack per mesh), relaxed, and
 * closed frictionless at TG_STRESS_FLOOR between the still-elastic slabs
 * (dem_cell.h: with friction the loose pack would jam wider than the
 * scene's porosity; a lab pack is tamped when loaded).  Not at a higher
 * stress, though the platen would be faster there: once the slabs turn
 * plastic, the stiff grains' contacts that the closing pressed past the
 * hardness would dent at once (closing at 1 MPa put 2.4 um of dents into
 * 3000 MPa 20/40 grains before any load).
 *
 * The materials (one set, dem_cell.h, shared with `fracsim bench cell`):
 *     grains      [proppant] modulus (the paper's 1000-3000 MPa), density;
 *                 Poisson DEM_NU, restitution and friction DEM_RESTITUTION
 *                 and DEM_FRICTION (assumptions)
 *     slabs       [rock] modulus (default DEM_ROCK_E_UCS x the default
 *                 UCS = 3 GPa: an assumption, the paper gives only the UCS);
 *                 hardness [rock] hardness x [rock] ucs: the tier's one
 *                 calibration knob, default DEM_HARDNESS_UCS (fitted to V2's
 *                 3000 MPa 20/40 grains at 0.040 mm at 35 MPa, the table in
 *                 `fracsim embed`)
 * The crush flag (dem_report.h) counts the contacts whose mean contact
 * pressure passes [proppant] strength (default 500 MPa: a stated
 * placeholder of the order at which sand grains chip at contacts, not a
 * value from the paper; nothing is broken, there is no crushing model).
 *
 * A stage (dem_cell_stage) brings the platen to the effective stress s' =
 * stress - p_out and holds it until settled: the stress error below 1 %
 * over 200 steps and the kinetic energy below 1e-3 of the elastic one.  The
 * platen's speed limit keeps the inertial number I = (v / w) d50
 * sqrt(rho / s') at 8e-4 or below; the largest I met is measured and a
 * stage above 1e-3 is refused.  No density scaling (DENSITY_SCALE 1): at a
 * fixed inertial number a heavier grain allows a longer step but needs a
 * slower platen by the same factor, so it would not shorten a stage; the
 * report states it.  The state carries over between stages, so unloading
 * keeps every dent.  A stage of s' below TG_STRESS_FLOOR (0.2 MPa,
 * tier_grains.h) settles at it: the servo needs a positive target, and
 * 0.2 MPa dents nothing (its contact pressures are far below the
 * hardness).  Before the first stage
 * the DEM pack is as made (looser than the scene's porosity, in a gap
 * wider than pack_width, dem_cell.h), which is how it is made, not a
 * state of the cell: observe then reports the pack as loaded, the width
 * pack_width at the scene's porosity, no dents.
 *
 * The observables: the width is the gap between the slab planes; the
 * embedment per face is the mean plastic dent of the grains dented into
 * that face (both faces averaged); the porosity is the pack's between the
 * slabs (exact sphere slices, dem_report.h); the pack strain is
 * 1 - (w + 2 d_e) / w0.  Conductivity: Kozeny-Carman on the measured pack,
 *     k = phi^3 d^2 / (180 (1 - phi)^2),  kw = k w,
 * with d the grains' own Sauter mean diameter.  No fines are transported
 * and there is no fluid grid yet (that is the cfd-dem tier): the pack
 * stays clean (every fines mass is 0), and dp = mu Q L / (W kw).
 *
 * The rig drives the tier by step alone: a step re-settles the pack when
 * the effective stress has moved by more than 2 % (or 0.1 MPa) since the
 * last settling (tg_moved, tier_grains.h), else it only updates the flow
 * and temperature.  The DEM has no time-dependent creep: a hold changes
 * nothing after settling.  The planner's stages follow the same band
 * (the rule mech.history: a stage at the stress of the last keeps the
 * pack frozen) unless told to settle every stage (--no-skip
 * mech.history).  The planner's other rules here are fixed in the
 * scene it hands over: grains.plastic (hardness 0: elastic slabs, when no
 * contact can reach the hardness) and grains.rve (the domain).  The work
 * counted (sim_tally): the DEM steps of the settlings, and those times the
 * grains. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "tier.h"
#include "err.h"
#include "fluid.h"
#include "dem.h"
#include "dem_cell.h"
#include "dem_report.h"
#include "dem_vtk.h"
#include "tier_grains.h"

#define DENSITY_SCALE 1.0       /* none (above) */
#define SEED 1                  /* the pack's; dem_cell_paper's too (shared cache) */
#define THREADS 1               /* same bits on any machine */

static FILE *g_report;          /* sim_tier_dem_outputs */
static char g_vtk_dir[1024];

void
sim_tier_dem_outputs(FILE *report, const char *vtk_dir)
{
	g_report = report;
	snprintf(g_vtk_dir, sizeof(g_vtk_dir), "%s", vtk_dir != NULL ? vtk_dir : "");
}

struct demt {
	struct scene s;
	struct dem_cell *c;
	double d_sauter;        /* m */
	double sigma;           /* Pa, the stress last settled at (-1: never) */
	double max_sigma;       /* Pa */
	double mu;              /* Pa.s, 0: the scene's law */
	struct cell_load ld;
	struct dem_report rep;
	struct dem_stage_result res;    /* the last settling */
	int stage;              /* stages begun, for the report and snapshots */
	unsigned full;          /* SIM_RULE_* to do in full (the last begin's) */
	struct sim_tally work;  /* DEM steps of the settlings (the books: d_tally) */
	char err[FR_ERRLEN];
};

int
sim_tier_dem_spec(const struct scene *s, struct dem_cell_spec *c, char *why, size_t whylen,
		  char *err, size_t errlen)
{
	struct dem_domain dom;
	const char *domain = s->grains_domain == SCENE_DOMAIN_RVE ? "rve"
			     : s->grains_domain == SCENE_DOMAIN_CELL ? "cell" : NULL;
	char inner[FR_ERRLEN];

	/* the bench's spec first, so what the scene does not set (the side
	 * walls, the contact law) is the bench's by construction */
	dem_cell_paper(c);
	c->length = s->length;
	c->height = s->width;
	c->width = s->pack_width;
	c->phi = 1.0 - s->porosity0;
	c->sizes.d_min = s->d_min;
	c->sizes.d_max = s->d_max;
	c->grain = (struct dem_material){ s->modulus, DEM_NU, s->rho_p };
	c->rock = (struct dem_material){ s->rock_modulus, DEM_NU, DEM_ROCK_RHO };
	c->hardness = s->hardness * s->ucs;
	c->density_scale = DENSITY_SCALE;
	c->rve_diameters = s->grains_rve;
	c->dt_fraction = s->grains_step;        /* [grains] step; 0: dem_cell's own */
	c->domain = domain == NULL ? DEM_DOMAIN_AUTO
		    : s->grains_domain == SCENE_DOMAIN_RVE ? DEM_DOMAIN_RVE : DEM_DOMAIN_CELL;
	c->seed = s->grains_seed > 0 ? (uint64_t)s->grains_seed : SEED;   /* [grains] seed */
	c->threads = THREADS;
	c->close_stress = TG_STRESS_FLOOR;
	if (dem_cell_domain(domain, s->grains_rve, c, &dom, inner, sizeof(inner)) < 0) {
		snprintf(err, errlen, "dem tier: %s%s[grains] rve = %.6g (domain %s): %s",
			 s->path, s->path[0] ? ": " : "", s->grains_rve,
			 scene_domain_name(s->grains_domain), inner);
		return FR_EINVAL;
	}
	if (why != NULL && whylen > 0)
		snprintf(why, whylen, "domain %s: %s", dom.kind == DEM_DOMAIN_RVE ? "rve" : "cell",
			 dom.why);
	return 0;
}

static double
viscosity(const struct demt *m)
{
	if (m->mu > 0.0)
		return m->mu;
	return m->s.visc_auto ? fluid_brine_viscosity(m->ld.temp, m->s.salinity)
			      : m->s.viscosity;
}

static int
report(struct demt *m)
{
	return tg_report(m->c->d, m->s.grain_strength, &m->rep);
}

static void
print_report(const struct demt *m)
{
	const struct dem_report *r = &m->rep;
	const struct dem_stage_result *g = &m->res;
	const struct dem_cell *c = m->c;
	FILE *fp = g_report;

	if (fp == NULL)
		return;
	if (m->stage == 1)
		fprintf(fp, "dem domain %s: %s\ndem pack: %zu grains %s in %.3g s (%ld sweeps, "
			"largest overlap %.3g r), relaxed in %ld steps and closed frictionless "
			"at %.2g MPa in %ld; dt %.4g s; density scale %.4g (%s)\n", c->dom.kind == DEM_DOMAIN_RVE ? "rve" : "cell",
			c->dom.why, c->d->n, c->cache_hit ? "loaded from the cache" : "made",
			c->pack_seconds, c->pack_sweeps, c->pack_overlap, c->relax_steps,
			TG_STRESS_FLOOR / 1e6, c->close_steps, c->d->dt, DENSITY_SCALE, DENSITY_SCALE == 1.0 ? "none"
			: "grain density times this, settling only");
	fprintf(fp, "dem stage %d: s' %.4g MPa, %zu grains, %ld steps in %.2f s, "
		"width %.4f mm, porosity %.4f\n", m->stage, m->sigma / 1e6, r->n_grains,
		g->steps, g->seconds, r->width * 1e3, r->porosity_mean);
	fprintf(fp, "  settling: target %.4g MPa, platen %.4g MPa (mean of the last 200 "
		"steps %.4g), bottom slab %.4g MPa; largest inertial number %.2g (limit "
		"1e-3), platen speed limit %.3g m/s, density scale %.4g\n", g->stress / 1e6,
		g->stress_top / 1e6, g->stress_mean / 1e6, g->stress_bottom / 1e6, g->inertial,
		g->vmax, DENSITY_SCALE);
	for (int f = 0; f < 2; f++)
		fprintf(fp, "  embedment %s: %zu dented of %zu touching, mean %.4g um, p10 %.4g, "
			"p90 %.4g, max %.4g\n", f ? "top   " : "bottom", r->emb[f].count,
			r->touching[f], r->emb[f].mean * 1e6, r->emb[f].p10 * 1e6,
			r->emb[f].p90 * 1e6, r->emb[f].max * 1e6);
	fprintf(fp, "  contact forces: %zu, mean %.4g N; p10 %.2f p50 %.2f p90 %.2f max %.2f "
		"of the mean\n", r->force.count, r->force.mean, r->force.n_p10,
		r->force.n_p50, r->force.n_p90, r->force.n_max);
	fprintf(fp, "  coordination: %.3f grain-grain, %.3f with walls, %.3f without the %zu "
		"rattlers (< 4 contacts)\n", r->z_grains, r->z_all, r->z_mech, r->n_rattlers);
	fprintf(fp, "  crush flag: %zu contacts above %.4g MPa (largest mean contact pressure "
		"%.4g MPa; no crushing model)\n", r->n_crush, r->grain_strength / 1e6,
		r->p_max / 1e6);
	fprintf(fp, "  porosity profile (%d slices, bottom to top):", r->bins);
	for (int k = 0; k < r->bins; k++)
		fprintf(fp, " %.3f", r->porosity[k]);
	fprintf(fp, "\n");
}

static void
snapshot(struct demt *m)
{
	char path[1200], title[128];

	if (g_vtk_dir[0] == '\0')
		return;
	snprintf(path, sizeof(path), "%s/stage%02d.vtk", g_vtk_dir, m->stage);
	snprintf(title, sizeof(title), "fracsim dem tier, %s, stage %d at %.4g MPa",
		 m->s.mesh, m->stage, m->sigma / 1e6);
	if (dem_vtk_write(m->c->d, path, title, m->err, sizeof(m->err)) < 0 && g_report)
		fprintf(g_report, "dem: %s\n", m->err);
}

/* Bring the pack to effective stress sp and hold it until settled. */
static int
settle(struct demt *m, double sp)
{
	int rc = dem_cell_stage(m->c, tg_target(sp), &m->res, m->err, sizeof(m->err));

	if (rc < 0) {
		if (g_report != NULL)
			fprintf(g_report, "dem: %s\n", m->err);
		return rc;
	}
	m->sigma = sp;
	m->max_sigma = fmax(m->max_sigma, sp);
	if ((rc = report(m)) < 0)
		return rc;
	tg_count_settling(&m->work, m->res.steps, m->c->d, m->c->s.hardness, &m->rep);
	return 0;
}

static int
d_create(void **model, const struct scene *s, char *err, size_t errlen)
{
	struct demt *m = calloc(1, sizeof(*m));
	struct dem_cell_spec spec;
	int rc;

	*model = NULL;
	if (m == NULL)
		return FR_ENOMEM;
	m->s = *s;
	m->sigma = -1.0;
	m->ld = (struct cell_load){ 0, s->sched.st[0].p_out, 0, s->sched.st[0].temp, 0 };
	if ((rc = sim_tier_dem_spec(s, &spec, NULL, 0, err, errlen)) < 0) {
		free(m);
		return rc;
	}
	if (!(m->c = dem_cell_new(&spec, err, errlen))) {
		free(m);
		return FR_EINVAL;
	}
	if ((rc = report(m)) < 0) {
		snprintf(err, errlen, "dem tier: the pack's report failed (%s)", fr_strerror(rc));
		dem_cell_free(m->c);
		free(m);
		return rc;
	}
	m->d_sauter = tg_sauter(m->c->d);
	*model = m;
	return 0;
}

static int
d_begin(void *model, const struct sim_stage *stage)
{
	struct demt *m = model;
	const struct scene_stage *st = stage->st;
	int rc;

	double sp = tg_effective(st->stress, st->p_out);

	m->ld = (struct cell_load){ st->stress, st->p_out, st->flow, st->temp, 0 };
	m->mu = stage->mu;
	m->full = stage->full;
	m->stage++;
	/* mech.history: a stage within the band of the settled pack keeps it
	 * (frozen); in full, every stage settles again */
	if (!(m->full & SIM_RULE_FREEZE) && !tg_moved(m->sigma, sp)) {
		if (g_report != NULL)
			fprintf(g_report, "dem stage %d: s' %.4g MPa within the re-settling band of "
				"the pack settled at %.4g MPa: frozen, not settled again\n",
				m->stage, sp / 1e6, m->sigma / 1e6);
		snapshot(m);
		return SIM_STAGE_SOLVED;
	}
	if ((rc = settle(m, sp)) < 0)
		return rc;
	print_report(m);
	snapshot(m);
	return SIM_STAGE_SOLVED;
}

static int
d_step(void *model, const struct cell_load *ld, double dt)
{
	struct demt *m = model;
	double sp;
	int rc = tg_step_begin(ld, dt, m->sigma, &m->ld, &m->mu, &sp);

	return rc > 0 ? settle(m, sp) : rc;
}

static bool
d_idle(const void *model)
{
	(void)model;
	return true;            /* nothing in transit: no fines */
}

static void
d_observe(const void *model, struct cell_obs *o)
{
	const struct demt *m = model;
	const struct dem_report *r = &m->rep;
	double phi = r->porosity_mean, d = m->d_sauter, k, mu = viscosity(m);

	memset(o, 0, sizeof(*o));
	o->width = r->width;
	o->embed = 0.5 * (r->emb[0].mean + r->emb[1].mean);
	if (m->sigma < 0.0) {
		/* never settled: the pack as loaded into the cell (tier.h's
		 * clean pack before any step), not the generator's looser one */
		phi = m->s.porosity0;
		o->width = m->s.pack_width;
		o->embed = 0.0;
	}
	o->strain = 1.0 - (o->width + 2.0 * o->embed) / m->s.pack_width;
	o->porosity = phi;
	o->eff_stress = fmax(0.0, m->sigma);
	o->max_stress = m->max_sigma;
	o->viscosity = mu;
	k = tg_kozeny_carman(phi, d);
	o->k_clean = o->k_eff = k;
	if (m->ld.flow > 0.0 && k > 0.0) {
		o->conductivity = k * o->width;
		o->dp = mu * m->ld.flow * m->s.length / (m->s.width * o->conductivity);
	}
}

/* A clean pack: the retained fines are 0 in every cell of the scene. */
static size_t
d_profile(const void *model, double *x, double *sigma, size_t n)
{
	const struct demt *m = model;
	size_t c = (size_t)m->s.cells;

	for (size_t i = 0; i < c && i < n; i++) {
		if (x != NULL)
			x[i] = m->s.length * ((double)i + 0.5) / (double)c;
		if (sigma != NULL)
			sigma[i] = 0.0;
	}
	return c;
}

static void
d_free(void *model)
{
	struct demt *m = model;

	if (m == NULL)
		return;
	dem_cell_free(m->c);
	free(m);
}

/* The DEM's own message ("unstable: ...", "... not settled in N steps"). */
static const char *
d_why(const void *model)
{
	return ((const struct demt *)model)->err;
}

/* The settlings' work, and the adaptive step's replays (dem_cell.h). */
static void
d_tally(const void *model, struct sim_tally *t)
{
	const struct demt *m = model;

	tg_tally_begin(t, &m->work, m->c);
}

const struct sim_tier_ops sim_tier_dem = {
	.version = 1,
	.name = "dem",
	.summary = "grains: a DEM pack (an RVE tiled over the cell, or the whole cell) "
		   "between plastic slabs, servo to each stress; "
		   "Kozeny-Carman on the measured pack, no fines",
	.turbulence = false,
	.fines = false,
	.create = d_create,
	.begin = d_begin,
	.step = d_step,
	.idle = d_idle,
	.observe = d_observe,
	.profile = d_profile,
	.free = d_free,
	.why = d_why,
	/* mech.history (frozen within the band), grains.plastic and grains.rve
	 * (the planned scene's hardness and domain) */
	.rules = SIM_RULE_FREEZE | SIM_RULE_ELASTIC | SIM_RULE_RVE,
	.tally = d_tally,
};
