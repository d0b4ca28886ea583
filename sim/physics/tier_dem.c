/* tier_dem.c -- the `dem` tier: the mechanics from grains.
 *
 * A representative box of the pack, grain by grain (sim/dem): the pack's
 * full width w0 between two soft-rock slabs along z, periodic across the
 * flow and the height (x, y) over a side of [numerics] dem_box median
 * diameters.  The bottom slab is fixed, the top one is the servo platen
 * (dem_servo) that brings the pack to each stage's effective stress
 * s' = stress - p_out and holds it until settled; the state carries over
 * from stage to stage, so unloading keeps every dent.  The slabs are
 * elastic-perfectly-plastic (dem.h) with
 *     Young's modulus  [rock] modulus (default 200 x UCS: the modulus ratio
 *                      of weak sandstones, Deere and Miller 1966)
 *     hardness         [rock] hardness x [rock] ucs.  This multiple is the
 *                      tier's one calibration knob: DEM_HARDNESS_DEFAULT
 *                      (scene.h) is the value that puts V2's 3000 MPa, 20/40
 *                      grains at 0.040 mm at 35 MPa (`fracsim embed`
 *                      prints the table it was read from)
 * The crush flag (dem_report.h) counts the contacts whose mean contact
 * pressure passes [proppant] strength (default 500 MPa: a stated
 * placeholder of the order at which sand grains chip at contacts, not a
 * value from the paper; nothing is broken, there is no crushing model).
 * The grains: diameters uniform over the mesh's sieve openings, Young's
 * modulus [proppant] modulus, Poisson 0.25 (grains and rock, stated, not
 * in the paper), restitution 0.5 and friction 0.5 (those of the LIGGGHTS
 * comparison).
 *
 * Quasi-static settling uses density scaling: the grains' density is
 * DENSITY_SCALE times the proppant's, which lengthens the Rayleigh step
 * by its square root and changes no static answer.  The platen's speed is
 * capped so that the inertial number I = (v / w) d50 sqrt(rho_scaled / s')
 * stays below 1e-3 at the stage's stress (the report prints the bound).
 * A stage of s' below STRESS_FLOOR (0.2 MPa) settles at it: the servo needs
 * a positive target, and a light load settles slowly (the kinetic energy
 * must fall below 1e-3 of a tiny elastic one); 0.2 MPa dents nothing, its
 * contact pressures are a tenth of the hardness.  The pack is made filling
 * the gap w0 (what observe reports before any load); the first settling
 * starts by closing it against the still-hard slabs at that stress with a
 * fast platen (making the pack, not a measurement).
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
 * last settling, else it only updates the flow and temperature.  The DEM
 * has no time-dependent creep: a hold changes nothing after settling. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include "tier.h"
#include "err.h"
#include "fluid.h"
#include "dem.h"
#include "dem_pack.h"
#include "dem_report.h"
#include "dem_vtk.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define DENSITY_SCALE 100.0     /* grains' density over the proppant's, settling only */
#define STRESS_FLOOR 0.2e6      /* Pa */
#define PREP_STRESS STRESS_FLOOR /* Pa, the pack is closed at, before the first stage */
#define PREP_SPEED 0.01         /* m/s, the platen then */
#define INERTIAL_MAX 1e-3
#define RESETTLE_REL 0.02
#define RESETTLE_ABS 0.1e6      /* Pa */
#define MAX_STEPS 400000L       /* per settling */
#define PROFILE_BINS 16
#define NU 0.25
#define RESTITUTION 0.5
#define FRICTION 0.5
#define DT_FRACTION 0.2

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
	struct dem *d;
	int lo, hi;             /* the slab walls */
	double side;            /* m, the box across x and y */
	double d_sauter;        /* m */
	double sigma;           /* Pa, the stress last settled at (-1: never) */
	double max_sigma;       /* Pa */
	double mu;              /* Pa.s, 0: the scene's law */
	struct cell_load ld;
	struct dem_report rep;
	int stage;              /* stages begun, for the report and snapshots */
	int closed;             /* the pack has been closed against the slabs */
	long steps;             /* DEM steps of the last settling */
	double seconds;         /* its wall time */
	double i_bound;         /* the inertial-number bound of the last settling */
	char err[FR_ERRLEN];
};

static double
now(void)
{
	struct timespec t;

	clock_gettime(CLOCK_MONOTONIC, &t);
	return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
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

/* The pack: made geometrically in the box and grown to full size
 * (dem_pack.h), the slabs still hard.  The one place that builds it, so
 * that another pack (a periodic cell from a cache) is a change here. */
static int
build_pack(struct demt *m, char *err, size_t errlen)
{
	const struct scene *s = &m->s;
	const struct dem_material grain = { s->modulus, NU, s->rho_p * DENSITY_SCALE };
	const struct dem_material rock = { s->rock_modulus, NU, s->rho_p };
	struct dem_params p = { grain, RESTITUTION, FRICTION, DT_FRACTION, 0.0, 0.0,
				{ 0, 0, 0 }, 1, 0.0 };
	const double side = s->dem_box * s->d50, w0 = s->pack_width;
	struct dem_box box = { { 0, 0, 0 }, { side, side, w0 }, { 1, 1, 0 } };
	struct dem_pack_spec ps = { { 0, 0, 0 }, { side, side, w0 }, 1.0 - s->porosity0,
				    { s->d_min, s->d_max, NULL, NULL, 0 }, 20260415, 3000, 0.0 };
	const double up[3] = { 0, 0, 1 }, down[3] = { 0, 0, -1 };
	double vg = M_PI / 6.0 * s->d_min * s->d_min * s->d_min;
	double cap = side * side * w0 * 0.75 / vg + 64;
	long n;
	int rc;

	/* the periodic neighbour cells need 3 cutoffs (2.3 largest radii) */
	if (side < 3.5 * s->d_max) {
		snprintf(err, errlen, "dem tier: [numerics] dem_box = %.4g: the box, %.4g mm "
			 "across, must span 3.5 of the largest grains (%.4g mm)", s->dem_box,
			 side * 1e3, 3.5 * s->d_max * 1e3);
		return FR_ERANGE;
	}
	if (ps.phi > 0.7)
		ps.phi = 0.7;
	if (!(cap < 5e6)) {
		snprintf(err, errlen, "dem tier: a box of %.3g grains (dem_box %.3g, d_min "
			 "%.3g um): expected fewer than 5e6", cap, s->dem_box, s->d_min * 1e6);
		return FR_ERANGE;
	}
	if (!(m->d = dem_new(&p, &box, (size_t)cap, err, errlen)))
		return FR_EINVAL;
	m->lo = dem_add_wall(m->d, up, 0.0, &rock);
	m->hi = dem_add_wall(m->d, down, -w0, &rock);
	if ((n = dem_pack_place(m->d, &ps, err, errlen)) < 0)
		return (int)n;
	if ((rc = dem_prepare(m->d, err, errlen)) < 0
	    || (rc = dem_pack_grow(m->d, &ps, err, errlen)) < 0)
		return rc;
	m->side = side;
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
	struct dem_report_spec sp = { m->lo, m->hi, PROFILE_BINS, m->s.grain_strength };

	return dem_report(m->d, &sp, &m->rep);
}

static void
print_report(const struct demt *m)
{
	const struct dem_report *r = &m->rep;
	FILE *fp = g_report;

	if (fp == NULL)
		return;
	fprintf(fp, "dem stage %d: s' %.4g MPa, %zu grains, %ld steps in %.2f s (I <= %.2g), "
		"width %.4f mm, porosity %.4f\n", m->stage, m->sigma / 1e6, r->n_grains,
		m->steps, m->seconds, m->i_bound, r->width * 1e3, r->porosity_mean);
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
	if (dem_vtk_write(m->d, path, title, m->err, sizeof(m->err)) < 0 && g_report)
		fprintf(g_report, "dem: %s\n", m->err);
}

/* Bring the pack to effective stress sp and hold it until settled. */
static int
settle(struct demt *m, double sp)
{
	const double target = fmax(sp, STRESS_FLOOR);
	const double rho = m->s.rho_p * DENSITY_SCALE, w = m->s.pack_width;
	const double vmax = INERTIAL_MAX * w * sqrt(target / rho) / m->s.d50;
	double t0 = now(), hard = m->d->wall[m->lo].hardness;
	long prep = 0;
	int rc;

	/* first, close the pack as made (filling the gap w0) against the
	 * slabs, still hard, at PREP_STRESS with a fast platen: making the
	 * pack, not a measurement; the stage then loads from there under the
	 * inertial bound */
	if (!m->closed) {
		m->d->wall[m->lo].hardness = m->d->wall[m->hi].hardness = 0.0;
		rc = dem_servo(m->d, m->hi, PREP_STRESS, m->side * m->side, PREP_SPEED,
			       MAX_STEPS, &prep, m->err, sizeof(m->err));
		m->d->wall[m->lo].hardness = m->d->wall[m->hi].hardness = hard;
		if (rc < 0) {
			if (g_report != NULL)
				fprintf(g_report, "dem: closing the pack: %s\n", m->err);
			return rc;
		}
		m->closed = 1;
	}
	rc = dem_servo(m->d, m->hi, target, m->side * m->side, vmax, MAX_STEPS, &m->steps,
		       m->err, sizeof(m->err));
	m->seconds = now() - t0;
	m->steps += prep;
	m->i_bound = vmax / w * m->s.d50 * sqrt(rho / target);
	if (rc < 0) {
		if (g_report != NULL)
			fprintf(g_report, "dem: %s\n", m->err);
		return rc;
	}
	m->sigma = sp;
	m->max_sigma = fmax(m->max_sigma, sp);
	return report(m);
}

static int
d_create(void **model, const struct scene *s, char *err, size_t errlen)
{
	struct demt *m = calloc(1, sizeof(*m));
	int rc;

	*model = NULL;
	if (m == NULL)
		return FR_ENOMEM;
	m->s = *s;
	m->sigma = -1.0;
	m->ld = (struct cell_load){ 0, s->sched.st[0].p_out, 0, s->sched.st[0].temp, 0 };
	if ((rc = build_pack(m, err, errlen)) == 0 && (rc = report(m)) < 0)
		snprintf(err, errlen, "dem tier: the pack's report failed (%s)", fr_strerror(rc));
	if (rc < 0) {
		dem_free(m->d);
		free(m);
		return rc;
	}
	/* the slabs turn soft once the pack is made (and closed: settle) */
	m->d->wall[m->lo].hardness = m->d->wall[m->hi].hardness = s->hardness * s->ucs;
	m->d_sauter = sauter(m->d);
	*model = m;
	return 0;
}

static int
d_begin(void *model, const struct sim_stage *stage)
{
	struct demt *m = model;
	const struct scene_stage *st = stage->st;
	int rc;

	m->ld = (struct cell_load){ st->stress, st->p_out, st->flow, st->temp, 0 };
	m->mu = stage->mu;
	m->stage++;
	if ((rc = settle(m, fmax(0.0, st->stress - st->p_out))) < 0)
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

	if (!(dt > 0) || !isfinite(ld->stress) || !isfinite(ld->flow) || ld->flow < 0
	    || !isfinite(ld->p_out) || !(ld->temp > 0))
		return FR_EINVAL;
	m->ld = *ld;
	m->mu = 0.0;
	sp = fmax(0.0, ld->stress - ld->p_out);
	if (m->sigma < 0.0 || fabs(sp - m->sigma) > fmax(RESETTLE_REL * m->sigma, RESETTLE_ABS))
		return settle(m, sp);
	return 0;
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
	o->strain = 1.0 - (o->width + 2.0 * o->embed) / m->s.pack_width;
	o->porosity = phi;
	o->eff_stress = fmax(0.0, m->sigma);
	o->max_stress = m->max_sigma;
	o->viscosity = mu;
	k = phi > 0.0 && phi < 1.0 ? phi * phi * phi * d * d / (180.0 * (1 - phi) * (1 - phi)) : 0.0;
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
	dem_free(m->d);
	free(m);
}

/* The DEM's own message ("unstable: ...", "... not settled in N steps"). */
static const char *
d_why(const void *model)
{
	return ((const struct demt *)model)->err;
}

const struct sim_tier_ops sim_tier_dem = {
	.version = 1,
	.name = "dem",
	.summary = "grains: a DEM box between plastic slabs, servo to each stress; "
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
};
