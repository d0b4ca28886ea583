/* tier_cfddem.c -- the `cfd-dem` tier: the fluid solved on a grid over the
 * grain pack.
 *
 * The pack.  A representative volume of the scene's pack (dem_cell.h,
 * domain "rve"): [numerics] dem_box median diameters square along the flow
 * (x) and the height (y), periodic on both, between the two rock slabs
 * along z, the top one the servo platen.  Its geometric pack comes from
 * the pack cache (dem_cache.h), so a rerun or a sweep does not rebuild it.
 * Each stage settles it at the stage's effective stress s' = stress - p_out
 * (at least STRESS_FLOOR: the servo needs a positive target; 0.2 MPa dents
 * nothing).  The state carries over from stage to stage, so unloading keeps
 * every dent.  The material: the scene's grains (E [proppant] modulus,
 * density), slabs of [rock] modulus and hardness [rock] hardness x ucs,
 * Poisson 0.25, restitution 0.5 and friction 0.5 (the dem tier's stated
 * values), no density scaling, and a DEM step of 0.1 of the Rayleigh step,
 * not dem_cell's 0.2: the rig unloads the pack from 27 MPa to nothing at
 * the end of a test, and at 0.2 the plastic slabs' unloading branch (which
 * stiffens without bound as a contact lifts off, dem_cell.h) made the
 * energy check refuse the step at 1.3 MPa (baseline recipe through
 * fracrig run); at 0.1 the whole unloading settles.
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
 * 2 Sauter diameters cfd.h requires).  The RVE's field is tiled along the
 * flow over the whole length L of the cell (round(L / side) tiles; the
 * tile is stretched by less than half a tile over L, a fraction being a
 * ratio of volumes), so that the inlet and outlet ports are the cell's
 * and the profile along the flow is the cell's.  Across the height the
 * grid is the RVE's, periodic.  The flow through that strip is the pump's
 * rate scaled from the cell's cross-section to the strip's,
 *     q = Q x side / W,
 * solved with cfd_solve_flow and the Carman-Kozeny drag closure
 * (CFD_DRAG_CARMAN: Kozeny-Carman per cell in the Darcy limit, Macdonald's
 * 1.8 for the inertial term).  The regime comes from the pore Reynolds
 * number rho d32 U / mu of the cell's superficial velocity U = Q / (W w):
 * below RE_DARCY (0.1) the steady Darcy limit is solved directly, and dp is
 * then linear in Q and mu, so a change of flow or viscosity rescales the
 * last solution exactly; above it the Forchheimer term is solved by Picard
 * iteration (the lab's 200 mL/min of water through 20/40 is at Re 13, where
 * the inertial term is 17 % of dp), and the solution stands while the flow
 * and viscosity stay within RESOLVE_TOL (0.1 %) of the solved ones.  Either
 * way the flow is solved again when the fraction changes (a new settling).
 * Not solved: the Brinkman term (cfd.h caps a cell at the slot value) and
 * turbulence (the plan's flow.k-eps row; the cell is laminar).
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
 * Fines.  Not transported yet: the Lagrangian parcels (sim/cfd/fines) are
 * not in this tier, so it declares fines = false, the pack stays clean
 * (every fines mass 0, the front 0, the retained profile 0) and the
 * injected fines of a stage are not counted.
 *
 * Outputs (sim_tier_cfddem_outputs, process-wide, set by fracsim): a stage
 * report after each settling (width, embedment distribution per face,
 * porosity, the grid and its solve, kw against Kozeny-Carman, why the pack
 * moved, the cost), VTK snapshots of the fluid grid (fluid fraction,
 * pressure, permeability, velocity) and of the grains, and a progress bar
 * that appears once a run has taken more than a second. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "tier.h"
#include "err.h"
#include "fluid.h"
#include "dem.h"
#include "dem_cell.h"
#include "dem_report.h"
#include "dem_vtk.h"
#include "cfd.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define STRESS_FLOOR 0.2e6      /* Pa */
#define RESETTLE_REL 0.02
#define RESETTLE_ABS 0.1e6      /* Pa */
#define FLUID_FORCE_FRAC 0.01   /* of the mean contact force: the pack moves */
#define GRID_D50 2.5            /* cell side in median diameters, at least */
#define NU 0.25
#define RESTITUTION 0.5
#define FRICTION 0.5
#define SEED 20260415
#define PROFILE_BINS 16
#define Q_MIN 1e-9              /* m3/s (0.06 mL/min, pore Re near 0.005): the flow
				 * solved below it (and at none), in the Darcy limit,
				 * which rescales exactly to any smaller flow */
#define RE_DARCY 0.1            /* pore Re below which the Darcy limit is solved */
#define RESOLVE_TOL 1e-3        /* relative change of flow or viscosity: re-solve */
#define BAR 30                  /* progress bar characters */
#define BAR_AFTER 1.0           /* s of wall time before the bar shows */

static FILE *g_report, *g_progress;
static char g_vtk_dir[1024];

void
sim_tier_cfddem_outputs(FILE *report, const char *vtk_dir, FILE *progress)
{
	g_report = report;
	g_progress = progress;
	snprintf(g_vtk_dir, sizeof(g_vtk_dir), "%s", vtk_dir != NULL ? vtk_dir : "");
}

struct cfdt {
	struct scene s;
	struct dem_cell_spec spec;
	struct dem_cell *dc;
	struct cfd *f;                  /* the strip's grid, NULL before a settling */
	int n_rve[3], tiles, n[3];      /* RVE grid, tiles along x, strip grid */
	double side;                    /* m, the RVE along x and y */
	double zlo, zhi;                /* m, the slab planes at the last settling */
	double p_out_grid;              /* Pa, the grid's outlet pressure */
	double mu_grid;                 /* Pa.s, the grid's viscosity */
	int forch;                      /* the grid solves the Forchheimer term */
	double *alpha_rve, *d_rve;      /* the RVE's field (n_rve cells) */
	double *alpha, *dcell;          /* the strip's (n cells) */
	double *pbuf;                   /* a scratch per strip cell */
	double d32;                     /* m, the grains' Sauter diameter */
	double sigma, max_sigma;        /* Pa, s' last settled at (-1: never) */
	double mu;                      /* Pa.s set by the stage (0: the scene's law) */
	struct cell_load ld;
	struct dem_stage_result sr;
	struct dem_report rep;
	struct cfd_result fr;           /* the last solve */
	double q_solved, mu_solved;     /* m3/s through the strip, Pa.s */
	double f_ratio;                 /* largest fluid / contact force, last solve */
	const char *moved;              /* why the pack last moved */
	int stage, nstage;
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
 * run has taken BAR_AFTER seconds of wall time. */
static void
progress(struct cfdt *m, double phase, const char *what)
{
	double t = clk(CLOCK_MONOTONIC) - m->t0, share;
	char bar[BAR + 1];
	int k;

	if (g_progress == NULL || (t < BAR_AFTER && !m->bar_shown))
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

static void
spec_from_scene(struct dem_cell_spec *c, const struct scene *s)
{
	memset(c, 0, sizeof(*c));
	c->length = s->length;
	c->height = s->width;
	c->width = s->pack_width;
	c->phi = fmin(0.7, 1.0 - s->porosity0);
	c->sizes.d_min = s->d_min;
	c->sizes.d_max = s->d_max;
	c->grain = (struct dem_material){ s->modulus, NU, s->rho_p };
	c->rock = (struct dem_material){ s->rock_modulus, NU, s->rho_p };
	c->body = (struct dem_material){ 200e9, 0.3, 7800.0 };
	c->e = RESTITUTION;
	c->mu = FRICTION;
	c->hardness = s->hardness * s->ucs;
	c->rve_diameters = s->dem_box;
	c->domain = DEM_DOMAIN_RVE;
	c->seed = SEED;
	c->dt_fraction = 0.1;
	c->threads = 1;
	c->cache_dir = NULL;            /* the default pack cache */
}

static double
sauter(const struct dem *d)
{
	double r2 = 0.0, r3 = 0.0;

	for (size_t i = 0; i < d->n; i++) {
		r2 += d->r[i] * d->r[i];
		r3 += d->r[i] * d->r[i] * d->r[i];
	}
	return r2 > 0.0 ? 2.0 * r3 / r2 : 0.0;
}

static int
grid_n(double extent, double d50, double d32)
{
	int n = (int)floor(extent / fmax(GRID_D50 * d50, 2.0 * d32));

	return n < 1 ? 1 : n;
}

/* The kw of the last solve at the flow and viscosity now (the Darcy
 * limit: dp scales with mu q), by the rig's equation; also dp (Pa). */
static double
kw_now(const struct cfdt *m, double *dp)
{
	double mu = viscosity(m), q = m->ld.flow > 0.0 ? m->ld.flow : 0.0;
	double qs = q * m->side / m->s.width, d;

	*dp = 0.0;
	if (m->f == NULL || !(m->fr.dp > 0.0) || !(m->q_solved > 0.0))
		return 0.0;
	d = m->fr.dp * (qs / m->q_solved) * (mu / m->mu_solved);
	*dp = d;
	if (!(q > 0.0))
		/* no flow: the conductivity of the Darcy solve at Q_MIN */
		return m->mu_solved * m->q_solved * m->s.length / (m->side * m->fr.dp);
	return mu * q * m->s.length / (m->s.width * d);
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
	int rc, nr[3];
	size_t nrc, nc;

	nr[0] = nr[1] = grid_n(m->side, m->s.d50, m->d32);
	nr[2] = grid_n(zhi - zlo, m->s.d50, m->d32);
	nrc = (size_t)nr[0] * (size_t)nr[1] * (size_t)nr[2];
	if (m->alpha_rve == NULL || memcmp(nr, m->n_rve, sizeof(nr)) != 0) {
		/* the grid changes only with the number of cells across the width */
		free(m->alpha_rve);
		free(m->d_rve);
		free(m->alpha);
		free(m->dcell);
		free(m->pbuf);
		m->alpha = m->dcell = m->pbuf = NULL;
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
		if (!m->alpha_rve || !m->d_rve || !m->alpha || !m->dcell || !m->pbuf) {
			snprintf(m->err, sizeof(m->err), "cfd-dem: out of memory for a grid of "
				 "%zu cells", nc);
			return FR_ENOMEM;
		}
	}
	if ((rc = cfd_fraction(&pk, nr, CFD_FRAC_OVERLAP, 0, m->alpha_rve, m->d_rve, m->err,
			       sizeof(m->err))) < 0)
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

/* The pore Reynolds number rho d32 U / mu of the flow now, U the cell's
 * superficial velocity Q / (W w): the planner's test of the regime. */
static double
pore_re(const struct cfdt *m, double q, double mu)
{
	double w = m->zhi - m->zlo;

	return w > 0.0 && mu > 0.0 ? m->s.rho_f * m->d32 * q / (m->s.width * w) / mu : 0.0;
}

/* The grid for viscosity mu and the regime of flow q (Darcy where the pore
 * Re is below RE_DARCY, else Forchheimer by Picard), its fraction set. */
static int
grid(struct cfdt *m, double q, double mu)
{
	struct cfd_params p;
	int rc;

	memset(&p, 0, sizeof(p));
	memcpy(p.n, m->n, sizeof(p.n));
	p.lo[2] = m->zlo;
	p.hi[0] = m->s.length;
	p.hi[1] = m->side;
	p.hi[2] = m->zhi;
	p.periodic[1] = 1;
	p.frac = CFD_FRAC_OVERLAP;
	p.drag = CFD_DRAG_CARMAN;
	p.mu = mu;
	p.rho = m->s.rho_f;
	p.p_out = m->ld.p_out;
	p.p_in = m->ld.p_out + 1e3;
	p.forchheimer = pore_re(m, q, mu) >= RE_DARCY;
	p.precond = CFD_PRECOND_MG;
	cfd_free(m->f);
	if (!(m->f = cfd_new(&p, m->err, sizeof(m->err))))
		return FR_EINVAL;
	m->forch = p.forchheimer;
	m->mu_grid = mu;
	m->p_out_grid = p.p_out;
	if ((rc = cfd_set_fraction(m->f, m->alpha, m->dcell, m->d32, m->err,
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
	int forch = pore_re(m, q, mu) >= RE_DARCY, rc;

	if (m->f != NULL && m->fr.dp > 0.0 && forch == m->forch
	    && (!forch || (fabs(qs / m->q_solved - 1) < RESOLVE_TOL
			   && fabs(mu / m->mu_solved - 1) < RESOLVE_TOL)))
		return 0;
	if ((m->f == NULL || forch != m->forch || (forch && fabs(mu / m->mu_grid - 1) >= 1e-12))
	    && (rc = grid(m, q, mu)) < 0)
		return rc;
	m->q_solved = qs;
	m->mu_solved = m->mu_grid;
	rc = cfd_solve_flow(m->f, qs, &m->fr, m->err, sizeof(m->err));
	m->cpu_fluid += clk(CLOCK_PROCESS_CPUTIME_ID) - c0;
	m->solves++;
	if (rc < 0)
		m->fr.dp = 0.0;
	return rc;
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
	const double hx = m->s.length / nx;
	double dp, fmax_ = 0.0, pin, pout;

	kw_now(m, &dp);
	*g = dp / m->s.length;
	if (!(m->rep.force.mean > 0.0) || !(dp > 0.0) || !(m->fr.dp > 0.0))
		return 0.0;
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
	struct dem_report_spec sp = { 0, 1, PROFILE_BINS, m->s.grain_strength };

	return dem_report(m->dc->d, &sp, &m->rep);
}

/* Settle at s' (Pa), then the fraction, the flow and the fluid-force
 * check; the pack moves again at the same stress under the fluid's body
 * force if that check says so. */
static int
settle(struct cfdt *m, double sp)
{
	const double target = fmax(sp, STRESS_FLOOR);
	struct dem *d = m->dc->d;
	double c0 = clk(CLOCK_PROCESS_CPUTIME_ID), g;
	int rc;

	progress(m, 0.05, "settling the pack");
	d->p.g[0] = 0.0;
	if ((rc = dem_cell_stage(m->dc, target, &m->sr, m->err, sizeof(m->err))) < 0
	    || (rc = report(m)) < 0)
		goto out;
	m->moved = "stress";
	m->settles++;
	progress(m, 0.6, "fluid fraction");
	if ((rc = fraction(m)) < 0)
		goto out;
	progress(m, 0.7, "solving the flow");
	if ((rc = solve(m)) < 0)
		goto out;
	m->f_ratio = fluid_force_ratio(m, &g);
	if (m->f_ratio > FLUID_FORCE_FRAC) {
		/* the fluid pushes the grains hard enough to move them: settle
		 * again with the mean force on the solid as a body force */
		double phi = m->rep.porosity_mean;

		progress(m, 0.75, "re-settling (fluid)");
		d->p.g[0] = g / (d->p.grain.rho * fmax(1.0 - phi, 1e-3));
		rc = dem_cell_stage(m->dc, target, &m->sr, m->err, sizeof(m->err));
		d->p.g[0] = 0.0;
		if (rc < 0 || (rc = report(m)) < 0 || (rc = fraction(m)) < 0
		    || (rc = solve(m)) < 0)
			goto out;
		m->moved = "fluid force";
		m->fluid_moves++;
		m->settles++;
	}
	m->sigma = sp;
	m->max_sigma = fmax(m->max_sigma, sp);
out:
	m->cpu_settle += clk(CLOCK_PROCESS_CPUTIME_ID) - c0;
	if (rc < 0 && g_report != NULL)
		fprintf(g_report, "cfd-dem: %s\n", m->err);
	return rc;
}

static double
kozeny_carman(const struct cfdt *m)
{
	double phi = m->rep.porosity_mean;

	return phi > 0.0 && phi < 1.0 ? phi * phi * phi * m->d32 * m->d32
					/ (180.0 * (1 - phi) * (1 - phi)) : 0.0;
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
	fprintf(fp, "  fluid: %d x %d x %d cells (%.3g x %.3g x %.3g mm), fraction by the "
		"exact overlap, drag %s; CG %d iterations, residual %.2g, div %.2g\n",
		m->n[0], m->n[1], m->n[2], m->s.length / m->n[0] * 1e3,
		m->side / m->n[1] * 1e3, (m->zhi - m->zlo) / m->n[2] * 1e3, f->drag,
		f->cg_iters, f->cg_resid, f->div_max);
	fprintf(fp, "  regime: pore Re %.3g (cell mean; up to %.3g in a cell): %s; k-eps "
		"not solved (see the plan's flow.k-eps row); k/h^2 up to %.2g (Brinkman not "
		"solved); %zu cells at the slot cap\n", pore_re(m, m->ld.flow, viscosity(m)),
		f->re_max, m->forch ? "Forchheimer term solved (Picard)" : "Darcy limit solved "
		"directly (Re below 0.1)", f->brinkman_max, f->n_capped);
	fprintf(fp, "  kw %.5g um2.cm from the ports' dp %.4g kPa (kw = mu Q L / (W dP)); "
		"Kozeny-Carman on the measured pack %.5g um2.cm (d32 %.4g um): %+.2f %%\n",
		kw / 1e-14, dp / 1e3, kc / 1e-14, m->d32 * 1e6,
		kc > 0 ? 100 * (kw / kc - 1) : 0.0);
	fprintf(fp, "  pack moved: %s; fluid force / contact force up to %.2g (moves "
		"above %.2g)\n", m->moved, m->f_ratio, FLUID_FORCE_FRAC);
	fprintf(fp, "  fines: not transported (the parcels are not in this tier yet): "
		"front 0, retained 0 along the flow\n");
	fprintf(fp, "  cost so far: %ld settlings %.3g s CPU, %ld solves %.3g s CPU\n",
		m->settles, m->cpu_settle, m->solves, m->cpu_fluid);
	fflush(fp);
}

/* The grid as a legacy VTK structured-points file: fluid fraction,
 * pressure, Darcy permeability and superficial velocity per cell.  Written
 * to a temporary file and renamed, so a failed write leaves none. */
static int
grid_vtk(struct cfdt *m, const char *path)
{
	const size_t nc = cfd_ncells(m->f);
	const double *a = cfd_alpha(m->f), *p = cfd_pressure(m->f), *k = cfd_perm(m->f);
	char tmp[1300];
	FILE *fp;
	int ok;

	if (cfd_velocity(m->f, m->pbuf) < 0)
		memset(m->pbuf, 0, 3 * nc * sizeof(double));
	snprintf(tmp, sizeof(tmp), "%s.tmp", path);
	if (!(fp = fopen(tmp, "w"))) {
		snprintf(m->err, sizeof(m->err), "%.400s: %s", tmp, strerror(errno));
		return FR_EIO;
	}
	fprintf(fp, "# vtk DataFile Version 3.0\nfracsim cfd-dem tier, stage %d at %.4g MPa\n"
		"ASCII\nDATASET STRUCTURED_POINTS\nDIMENSIONS %d %d %d\nORIGIN 0 0 %.17g\n"
		"SPACING %.17g %.17g %.17g\nCELL_DATA %zu\n", m->stage, m->sigma / 1e6,
		m->n[0] + 1, m->n[1] + 1, m->n[2] + 1, m->zlo, m->s.length / m->n[0],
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
	ok = !ferror(fp);
	ok = fclose(fp) == 0 && ok;
	if (!ok || rename(tmp, path) != 0) {
		snprintf(m->err, sizeof(m->err), "%.400s: %s", path, strerror(errno));
		remove(tmp);
		return FR_EIO;
	}
	return 0;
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
}

static void c_free(void *model);

static int
c_create(void **model, const struct scene *s, char *err, size_t errlen)
{
	struct cfdt *m = calloc(1, sizeof(*m));

	*model = NULL;
	if (m == NULL)
		return FR_ENOMEM;
	m->s = *s;
	m->t0 = clk(CLOCK_MONOTONIC);
	m->sigma = -1.0;
	m->nstage = s->sched.n;
	m->moved = "not yet settled";
	m->ld = (struct cell_load){ 0, s->sched.st[0].p_out, 0, s->sched.st[0].temp, 0 };
	spec_from_scene(&m->spec, s);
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
	m->d32 = sauter(m->dc->d);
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
	m->stage++;
	if ((rc = settle(m, fmax(0.0, st->stress - st->p_out))) < 0)
		return rc;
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

	if (!(dt > 0) || !isfinite(ld->stress) || !isfinite(ld->flow) || ld->flow < 0
	    || !isfinite(ld->p_out) || !(ld->temp > 0))
		return FR_EINVAL;
	m->ld = *ld;
	m->mu = 0.0;
	sp = fmax(0.0, ld->stress - ld->p_out);
	if (m->sigma < 0.0 || fabs(sp - m->sigma) > fmax(RESETTLE_REL * m->sigma, RESETTLE_ABS))
		return settle(m, sp);
	return solve(m);        /* nothing when the last solution stands */
}

static bool
c_idle(const void *model)
{
	(void)model;
	return true;            /* nothing in transit: no fines */
}

static void
c_observe(const void *model, struct cell_obs *o)
{
	const struct cfdt *m = model;
	const struct dem_report *r = &m->rep;
	double dp, kw = kw_now(m, &dp), k;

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
	k = o->width > 0.0 ? kw / o->width : 0.0;
	o->k_clean = o->k_eff = k;
	if (m->ld.flow > 0.0) {
		o->conductivity = kw;
		o->dp = dp;
	}
}

/* A clean pack: the retained fines are 0 in every cell of the scene. */
static size_t
c_profile(const void *model, double *x, double *sigma, size_t n)
{
	const struct cfdt *m = model;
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
	dem_cell_free(m->dc);
	free(m->alpha_rve);
	free(m->d_rve);
	free(m->alpha);
	free(m->dcell);
	free(m->pbuf);
	free(m);
}

const struct sim_tier_ops sim_tier_cfd_dem = {
	.version = 1,
	.name = "cfd-dem",
	.summary = "grains and fluid: the DEM RVE settled at each stress, the Darcy flow "
		   "solved on a grid over it, kw from the ports' dP; no fines yet",
	.turbulence = false,
	.fines = false,
	.create = c_create,
	.begin = c_begin,
	.step = c_step,
	.idle = c_idle,
	.observe = c_observe,
	.profile = c_profile,
	.free = c_free,
};
