/* dem_cell.c -- the cell's pack through the stress schedule (dem_cell.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <time.h>
#include "dem_impl.h"
#include "dem_cache.h"
#include "dem_cell.h"
#include "dem_src_hash.h"
#include "err.h"

#define RELAX_STEPS 200      /* the frictionless relax after the geometric pack */
#define AUTO_GRAINS 20000.0  /* auto: the RVE above this many grains in the cell */
#define I_LIMIT     1e-3     /* the quasi-static bound on the inertial number */
#define OMEGA_DT    1.8      /* the step keeps dem_omega_bound x dt below this
			      * (dem_cell.h, "The step") */
#define RETRIES     2        /* replays of a stage (the adaptive step) before it is refused */
#define KE_ELASTIC  10.0     /* kinetic over elastic energy: not quasi-static (with KE_PLATEN) */
#define KE_PLATEN   10.0     /* ... and the grains' rms speed above this many platen speeds */

static double
clk(clockid_t c)
{
	struct timespec t;

	clock_gettime(c, &t);
	return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* The median diameter: by number for the uniform sieve range, by mass
 * (f = 0.5 of the PSD) otherwise. */
static double
median_d(const struct dem_sizes *z)
{
	if (!z->psd_d)
		return 0.5 * (z->d_min + z->d_max);
	for (int k = 1; k < z->psd_n; k++)
		if (z->psd_f[k] >= 0.5 && z->psd_f[k] > z->psd_f[k - 1]) {
			double t = (0.5 - z->psd_f[k - 1]) / (z->psd_f[k] - z->psd_f[k - 1]);

			return z->psd_d[k - 1] + t * (z->psd_d[k] - z->psd_d[k - 1]);
		}
	return z->psd_d[z->psd_n - 1];
}

/* The mean grain volume (uniform: pi/6 E[d^3] exactly; PSD: of d50). */
static double
mean_volume(const struct dem_sizes *z)
{
	double a = z->d_min, b = z->d_max, d3;

	if (z->psd_d) {
		d3 = median_d(z);
		return M_PI / 6.0 * d3 * d3 * d3;
	}
	d3 = b > a ? (b * b * b * b - a * a * a * a) / (4.0 * (b - a)) : a * a * a;
	return M_PI / 6.0 * d3;
}

int
dem_cell_domain(const char *domain, double rve_diameters, const struct dem_cell_spec *s,
		struct dem_domain *out, char *err, size_t errlen)
{
	double d50 = median_d(&s->sizes), side, n_cell;
	int kind, is_auto = !domain || strcasecmp(domain, "auto") == 0;

	memset(out, 0, sizeof(*out));
	if (rve_diameters == 0.0)
		rve_diameters = 12.0;
	if (!(rve_diameters >= 4.0 && rve_diameters <= 1000.0)) {
		snprintf(err, errlen, "grains: rve_size = %.6g grain diameters: expected 4 to 1000",
			 rve_diameters);
		return FR_EINVAL;
	}
	if (!(s->length > 0.0 && s->height > 0.0 && s->width > 0.0 && s->phi > 0.0
	      && d50 > 0.0)) {
		snprintf(err, errlen, "grains: cell %.4g x %.4g x %.4g m, phi %.4g, d50 %.4g m: "
			 "expected positive", s->length, s->height, s->width, s->phi, d50);
		return FR_EINVAL;
	}
	n_cell = s->phi * s->length * s->height * s->width / mean_volume(&s->sizes);
	side = rve_diameters * d50;
	if (is_auto)
		kind = n_cell > AUTO_GRAINS ? DEM_DOMAIN_RVE : DEM_DOMAIN_CELL;
	else if (strcasecmp(domain, "rve") == 0)
		kind = DEM_DOMAIN_RVE;
	else if (strcasecmp(domain, "cell") == 0)
		kind = DEM_DOMAIN_CELL;
	else {
		snprintf(err, errlen, "grains: domain = '%s': expected rve, cell or auto", domain);
		return FR_EINVAL;
	}
	{
		/* the DEM list wraps a periodic axis of at least 3 cutoffs
		 * (2 rmax + its skin of 0.3 rmax): 3.45 largest diameters */
		double dmax = s->sizes.psd_d ? s->sizes.psd_d[s->sizes.psd_n - 1] : s->sizes.d_max;

		if (kind == DEM_DOMAIN_RVE && side < 3.5 * dmax) {
			snprintf(err, errlen, "grains: rve_size = %.6g grain diameters (%.3g mm): "
				 "expected at least %.3g (3.5 of the largest grain, %.3g mm)",
				 rve_diameters, side * 1e3, ceil(3.5 * dmax / d50 * 10) / 10,
				 dmax * 1e3);
			return FR_EINVAL;
		}
	}
	if (kind == DEM_DOMAIN_RVE && (side >= s->length || side >= s->height)) {
		kind = DEM_DOMAIN_CELL;
		snprintf(out->why, sizeof(out->why), "the whole cell: a representative volume "
			 "of %.4g d50 (%.3g mm) would not fit in the %.3g x %.3g mm cell",
			 rve_diameters, side * 1e3, s->length * 1e3, s->height * 1e3);
	}
	out->kind = kind;
	if (kind == DEM_DOMAIN_RVE) {
		out->size[0] = out->size[1] = side;
		out->tiles = s->length * s->height / (side * side);
		out->grains = n_cell / out->tiles;
		snprintf(out->why, sizeof(out->why), "a representative volume (%s): %.4g d50 = "
			 "%.3g mm square, periodic along the flow and the height, about %.0f "
			 "grains, tiled %.1f times over the cell (%.0f grains); tiling assumes "
			 "the stress is homogeneous along the cell",
			 !is_auto ? "scene choice" : "auto: the whole cell would have more than "
			 "20000 grains", rve_diameters, side * 1e3, out->grains,
			 out->tiles, n_cell);
	} else {
		out->size[0] = s->length;
		out->size[1] = s->height;
		out->tiles = 1.0;
		out->grains = n_cell;
		if (!out->why[0])
			snprintf(out->why, sizeof(out->why), "the whole cell (%s): %.3g x %.3g mm "
				 "with its side walls, about %.0f grains",
				 !is_auto ? "scene choice" : "auto: 20000 grains or fewer",
				 s->length * 1e3, s->height * 1e3, n_cell);
	}
	return 0;
}

void
dem_cell_paper(struct dem_cell_spec *s)
{
	memset(s, 0, sizeof(*s));
	s->length = 0.10;
	s->height = 0.05;
	s->width = 0.004;
	s->phi = 1.0 - 0.36;
	s->sizes.d_min = 425e-6;
	s->sizes.d_max = 850e-6;
	s->grain = (struct dem_material){ 2000e6, DEM_NU, 2650.0 };
	s->rock = (struct dem_material){ DEM_ROCK_E_UCS * 15e6, DEM_NU, DEM_ROCK_RHO };
	s->body = (struct dem_material){ 200e9, 0.3, 7800.0 };
	s->e = DEM_RESTITUTION;
	s->mu = DEM_FRICTION;
	s->hardness = DEM_HARDNESS_UCS * 15e6;
	s->seed = 1;
}

double
dem_cell_width(const struct dem_cell *c)
{
	/* bottom: z > off0; top (normal -z): -z > off1, z < -off1 */
	return -c->d->wall[1].off - c->d->wall[0].off;
}

/* The dem of c over the grains of pk, slab 0 at off0 and the platen at
 * off1, prepared (mu and drag as in the spec: the caller changes them). */
static struct dem *
cell_dem(const struct dem_cell *c, const struct dem_packing *pk, double wgen, double off0,
	 double off1, char *err, size_t errlen)
{
	const struct dem_cell_spec *s = &c->s;
	const double rs = s->density_scale > 0.0 ? s->density_scale : 1.0;
	const int per = c->dom.kind == DEM_DOMAIN_RVE;
	const double up[3] = { 0, 0, 1 }, down[3] = { 0, 0, -1 };
	struct dem_params p;
	struct dem_box box;
	struct dem *d;
	int ok;

	memset(&p, 0, sizeof(p));
	p.grain = s->grain;
	p.grain.rho *= rs;
	p.e = s->e;
	p.mu = s->mu;
	p.dt_fraction = s->dt_fraction > 0.0 ? s->dt_fraction : 0.25;   /* dem_cell.h, "The step" */
	p.threads = s->threads;
	memset(&box, 0, sizeof(box));
	box.hi[0] = c->dom.size[0];
	box.hi[1] = c->dom.size[1];
	box.hi[2] = wgen * 1.02;
	box.periodic[0] = box.periodic[1] = per;
	if (!(d = dem_new(&p, &box, pk->n, err, errlen)))
		return NULL;
	ok = dem_add_wall(d, up, off0, &s->rock) == 0 && dem_add_wall(d, down, off1, &s->rock) == 1;
	for (int a = 0; a < 2 && !per; a++) {
		double lo[3] = { 0, 0, 0 }, hi[3] = { 0, 0, 0 };

		lo[a] = 1.0;
		hi[a] = -1.0;
		ok = ok && dem_add_wall(d, lo, 0.0, &s->body) >= 0
		     && dem_add_wall(d, hi, -c->dom.size[a], &s->body) >= 0;
	}
	if (!ok || dem_packing_add(d, pk) < 0) {
		snprintf(err, errlen, "grains: cannot set up the walls and %zu grains", pk->n);
		dem_free(d);
		return NULL;
	}
	if (dem_prepare(d, err, errlen) < 0) {
		dem_free(d);
		return NULL;
	}
	return d;
}

/* The closed pack's key (dem_cache.h): the generated pack's key, then
 * everything the relax and the closing depend on.  Not the friction (off
 * in both) nor the hardness (the slabs are elastic until the pack is
 * made). */
static int
closed_key(const struct dem_cell *c, const struct dem_packing_spec *ps, char *key, size_t keylen)
{
	const struct dem_cell_spec *s = &c->s;
	size_t o;
	int k;

	k = snprintf(key, keylen, "closed pack 1\nsrc %s\n", DEM_SRC_HASH);
	if (k < 0 || (size_t)k >= keylen)
		return FR_ERANGE;
	o = (size_t)k;
	if (dem_cache_key(ps, key + o, keylen - o) < 0)
		return FR_ERANGE;
	o += strlen(key + o);
	k = snprintf(key + o, keylen - o,
		     "grain %a %a %a\nrock %a %a %a\nbody %a %a %a\ne %a dt_fraction %a "
		     "density_scale %a\ninertial_max %a max_steps %ld close %a\nrelax %d "
		     "threads %d domain %d\n",
		     s->grain.E, s->grain.nu, s->grain.rho, s->rock.E, s->rock.nu, s->rock.rho,
		     s->body.E, s->body.nu, s->body.rho, s->e, s->dt_fraction > 0.0 ? s->dt_fraction : 0.25,
		     s->density_scale > 0.0 ? s->density_scale : 1.0,
		     s->inertial_max > 0.0 ? s->inertial_max : 8e-4,
		     s->max_steps > 0 ? s->max_steps : 400000L, s->close_stress, RELAX_STEPS,
		     s->threads > 0 ? s->threads : 1, c->dom.kind);
	return k < 0 || (size_t)k >= keylen - o ? FR_ERANGE : 0;
}

struct dem_cell *
dem_cell_new(const struct dem_cell_spec *s, char *err, size_t errlen)
{
	struct dem_cell *c;
	struct dem_packing pk;
	struct dem_packing_spec ps;
	struct dem_closed cl;
	char dir[4096], ckey[8192] = "";
	double phi_gen = s->phi_gen > 0.0 ? s->phi_gen : 0.60, wgen, t0, c0;
	double rs = s->density_scale > 0.0 ? s->density_scale : 1.0;
	int per;

	if (!(rs >= 1.0 && rs <= 1e6) || !(s->hardness >= 0.0) || s->threads < 0
	    || !(s->close_stress >= 0.0 && s->close_stress < 1e9)) {
		snprintf(err, errlen, "grains: density scale %.4g, hardness %.4g Pa, threads %d, "
			 "closing stress %.4g Pa: expected a scale of 1 or more, hardness >= 0, "
			 "threads >= 0, closing stress in [0, 1 GPa)",
			 rs, s->hardness, s->threads, s->close_stress);
		return NULL;
	}
	if (!(c = calloc(1, sizeof(*c)))) {
		snprintf(err, errlen, "grains: out of memory");
		return NULL;
	}
	c->s = *s;
	c->speed_scale = 1.0;
	c->dt_scale = 1.0;
	if (dem_cell_domain(s->domain == DEM_DOMAIN_CELL ? "cell"
			    : s->domain == DEM_DOMAIN_AUTO ? NULL : "rve", s->rve_diameters,
			    s, &c->dom, err, errlen) < 0)
		goto fail;
	c->d50 = median_d(&s->sizes);
	if (phi_gen > s->phi)
		phi_gen = s->phi;
	wgen = s->width * s->phi / phi_gen;
	per = c->dom.kind == DEM_DOMAIN_RVE;
	memset(&ps, 0, sizeof(ps));
	ps.hi[0] = c->dom.size[0];
	ps.hi[1] = c->dom.size[1];
	ps.hi[2] = wgen;
	ps.phi = phi_gen;
	ps.sizes = s->sizes;
	ps.seed = s->seed;
	ps.periodic[0] = ps.periodic[1] = per;
	ps.tol = 0.02;
	ps.max_iter = 4000;
	ps.threads = s->threads;
	c->area = c->dom.size[0] * c->dom.size[1];
	c->relax_steps = RELAX_STEPS;
	if (dem_cache_dir(s->cache_dir, dir, sizeof(dir)) < 0) {
		snprintf(err, errlen, "dem cache: directory '%s': path too long", s->cache_dir);
		goto fail;
	}
	t0 = clk(CLOCK_MONOTONIC);
	c0 = clk(CLOCK_PROCESS_CPUTIME_ID);
	/* the closed pack from the cache: any failure to read it (missing,
	 * another key's, damaged, unreadable) is a rebuild, never a refusal */
	if (s->close_stress > 0.0 && dir[0] && closed_key(c, &ps, ckey, sizeof(ckey)) == 0) {
		char e2[FR_ERRLEN];

		if (dem_cache_closed_load(dir, ckey, &cl, e2, sizeof(e2)) == 0) {
			c->d = cell_dem(c, &cl.pk, wgen, cl.off[0], cl.off[1], err, errlen);
			c->pack_sweeps = cl.pk.sweeps;
			c->pack_overlap = cl.pk.max_overlap;
			c->close_steps = cl.close_steps;
			dem_packing_free(&cl.pk);
			if (!c->d)
				goto fail;
			c->cache_hit = c->closed_hit = 1;
			c->pack_seconds = clk(CLOCK_MONOTONIC) - t0;
			c->pack_cpu_seconds = clk(CLOCK_PROCESS_CPUTIME_ID) - c0;
			goto soft;
		}
	} else
		ckey[0] = '\0';
	if (dem_cache_packing(s->cache_dir, &ps, &pk, &c->cache_hit, err, errlen) < 0)
		goto fail;
	c->pack_seconds = clk(CLOCK_MONOTONIC) - t0;
	c->pack_cpu_seconds = clk(CLOCK_PROCESS_CPUTIME_ID) - c0;
	c->pack_sweeps = pk.sweeps;
	c->pack_overlap = pk.max_overlap;
	c->d = cell_dem(c, &pk, wgen, 0.0, -wgen, err, errlen);
	dem_packing_free(&pk);
	if (!c->d)
		goto fail;
	c->dt_rayleigh = c->d->dt;
	/* the relax: friction off and a drag of 1/(100 dt), as the growth of
	 * dem_pack_grow, so the generator's overlaps open without heating */
	t0 = clk(CLOCK_MONOTONIC);
	c->d->p.mu = 0.0;
	c->d->p.drag = 0.01 / c->d->dt;
	dem_rebase_energy(c->d);
	if (dem_run(c->d, RELAX_STEPS, err, errlen) < 0)
		goto fail;
	c->d->p.mu = s->mu;
	c->d->p.drag = 0.0;
	dem_freeze(c->d);
	dem_rebase_energy(c->d);
	if (s->close_stress > 0.0) {
		struct dem_stage_result r;
		struct dem *d2;
		int rc;

		c->d->p.mu = 0.0;
		rc = dem_cell_stage(c, s->close_stress, &r, err, errlen);
		c->d->p.mu = s->mu;
		c->close_steps = r.steps;
		if (rc < 0)
			goto fail;
		/* The closed pack, at rest, is what the stages start from, with
		 * or without a cache: its grains (in their current order) and the
		 * slabs' offsets are handed to a fresh dem, as a load from the
		 * cache does, so a run that closed the pack and one that loaded
		 * it go on with the same bits.  Frictionless, it carries no
		 * tangential history, and the slabs are still elastic (no dent). */
		memset(&cl, 0, sizeof(cl));
		cl.pk.n = c->d->n;
		cl.pk.x = c->d->x;
		cl.pk.y = c->d->y;
		cl.pk.z = c->d->z;
		cl.pk.r = c->d->r;
		cl.pk.sweeps = c->pack_sweeps;
		cl.pk.max_overlap = c->pack_overlap;
		cl.off[0] = c->d->wall[0].off;
		cl.off[1] = c->d->wall[1].off;
		cl.close_steps = c->close_steps;
		if (!(d2 = cell_dem(c, &cl.pk, wgen, cl.off[0], cl.off[1], err, errlen)))
			goto fail;
		if (ckey[0]) {
			char e2[FR_ERRLEN];

			/* a cache that cannot be written costs the next run the
			 * closing again, not this run */
			if (dem_cache_closed_store(dir, ckey, &cl, e2, sizeof(e2)) < 0)
				snprintf(c->cache_note, sizeof(c->cache_note), "%.300s", e2);
		}
		dem_free(c->d);
		c->d = d2;
	}
	c->relax_seconds = clk(CLOCK_MONOTONIC) - t0;
soft:
	c->dt_rayleigh = c->d->dt;
	dem_rebase_energy(c->d);
	/* the slabs turn soft once the pack is made */
	c->d->wall[0].hardness = c->d->wall[1].hardness = s->hardness;
	return c;
fail:
	dem_cell_free(c);
	return NULL;
}

void
dem_cell_free(struct dem_cell *c)
{
	if (!c)
		return;
	dem_free(c->d);
	free(c);
}

/* Shorten the step (never lengthen it) so that the contacts' highest
 * frequency keeps omega dt <= OMEGA_DT.  At a stage's start (predict)
 * omega is the bound now (dem_omega_bound) scaled from the platen's
 * settled stress to the target as the sixth root (a Hertz contact's
 * stiffness goes as the cube root of its force, omega as its square root;
 * a ratio of stresses above 1000, a platen barely touching, is not
 * extrapolated); within the stage, when the bound now passes OMEGA_DT, the
 * step is cut to 0.9 OMEGA_DT / omega, the margin for the rest of the
 * loading.  0 or FR_ENOMEM. */
static int
cap_step(struct dem_cell *c, double stress, int predict)
{
	struct dem *d = c->d;
	double om = dem_omega_bound(d), P = dem_wall_stress(d, 1);

	if (om < 0.0)
		return FR_ENOMEM;
	if (predict) {
		if (P > 1e-3 * stress && stress > P)
			om *= pow(stress / P, 1.0 / 6.0);
		if (om * d->dt > OMEGA_DT)
			d->dt = OMEGA_DT / om;
	} else if (om * d->dt > OMEGA_DT)
		d->dt = 0.9 * OMEGA_DT / om;
	return 0;
}

/* A body force across the slabs' normal (the fluid's push along the flow,
 * which cfd-dem sets as d->p.g while it re-settles the pack) can be held
 * on a periodic axis by nothing but friction at the two slabs: the only
 * other forces along that axis are between grains, and they cancel.  At
 * rest each slab contact carries at most mu times its normal force, so a
 * state of rest needs
 *     M |g_t| <= mu (N_bottom + N_top) = mu (2 stress A - M g_n),
 * M the grains' mass, g_t the push along the periodic axes, g_n along the
 * slabs' normal (gravity, negative, loads the bottom slab).  Past that no
 * stage can settle: the pack slides along the flow and the push's work
 * turns into kinetic energy.  The stress suite met it (cfd-dem cases
 * 0xbeeb8da1658eec67 and 0xe099ec6cd7363ca5 before the fines stopped
 * clogging: a dp of 39 and 160 MPa over the cell against 0.2 and 4.65
 * MPa of closure, pushes 8 and 1.4 times the friction's hold) as grains
 * "gaining energy from nowhere", refused "unstable" after two replays at
 * half the step: the energy came from the push, and the balance, which
 * counts its work, fell.  So this is refused at the stage's start as out
 * of range, with the two forces.  0 or FR_ERANGE. */
static int
held_by_friction(const struct dem_cell *c, double stress, double mass, char *err,
		 size_t errlen)
{
	const struct dem *d = c->d;
	double gt2 = 0.0, hold, push;

	for (int a = 0; a < 2; a++)   /* the slabs' normal is z (cell_dem) */
		if (d->box.periodic[a])
			gt2 += d->p.g[a] * d->p.g[a];
	if (!(gt2 > 0.0))
		return 0;
	push = mass * sqrt(gt2);
	hold = d->p.mu * (2.0 * stress * c->area - mass * d->p.g[2]);
	if (push <= hold)
		return 0;
	snprintf(err, errlen, "out of range: grains: a push of %.4g N along the flow (%.4g m/s2 on "
		 "%.4g g of grains, the fluid's) is above what friction at the slabs can hold at "
		 "%.4g MPa, mu (N_bottom + N_top) = %.3g x %.4g N = %.4g N (%.3g times over): the "
		 "pack would slide along the flow (expected a push below the friction's hold: a "
		 "pressure gradient this steep lifts the pistons first)", push, sqrt(gt2),
		 mass * 1e3, stress / 1e6, d->p.mu, hold / fmax(d->p.mu, 1e-300), hold,
		 push / fmax(hold, 1e-300));
	return FR_ERANGE;
}

/* One try at a stage.  *again: 0, or why a replay may mend it: 1 the
 * platen too fast (the inertial number past I_LIMIT), 2 the step too long
 * (the DEM's energy check, or the grains flying: kinetic energy above
 * KE_ELASTIC times the elastic and the grains' rms speed above KE_PLATEN
 * platen speeds, which a quasi-static stage never sees). */
static int
stage_try(struct dem_cell *c, double stress, struct dem_stage_result *r, char *err,
	  size_t errlen, int *again)
{
	struct dem *d = c->d;
	struct dem_wall *W = &d->wall[1];
	const double rho = d->p.grain.rho;
	double imax = (c->s.inertial_max > 0.0 ? c->s.inertial_max : 8e-4) * c->speed_scale;
	double mass = 0.0;
	long max_steps = c->s.max_steps > 0 ? c->s.max_steps : 400000;
	double t0 = clk(CLOCK_MONOTONIC), c0 = clk(CLOCK_PROCESS_CPUTIME_ID);
	const long win = 200;   /* sampled every 10 steps */
	int rc;

	memset(r, 0, sizeof(*r));
	if (!(stress > 0.0) || !isfinite(stress)) {
		snprintf(err, errlen, "grains: stage stress %.4g Pa: expected > 0", stress);
		return FR_EINVAL;
	}
	r->stress = stress;
	for (size_t i = 0; i < d->n; i++)
		mass += d->m[i];
	if ((rc = held_by_friction(c, stress, mass, err, errlen)) < 0)
		return rc;
	d->dt = c->dt_rayleigh * c->dt_scale;
	if ((rc = cap_step(c, stress, 1)) < 0)
		goto nomem;
	r->vmax = imax * dem_cell_width(c) / (c->d50 * sqrt(rho / stress));
	W->servo_stress = stress;
	W->servo_area = c->area;
	W->servo_vmax = r->vmax;
	dem_rebase_energy(d);
	rc = FR_ERANGE;
	while (r->steps < max_steps) {
		double mean = 0.0, lo = INFINITY, hi = -INFINITY;
		/* the window's start, for the stalled-platen test below */
		const double w_start = dem_cell_width(c), v_start = W->servo_vmax, dt_win = d->dt;
		struct dem_energy e;

		for (long k = 0; k < win; k += 10) {
			double P, I;

			if ((rc = dem_run(d, 10, err, errlen)) < 0) {
				*again = strstr(err, "unstable: ") != NULL ? 2 : 0;
				goto out;
			}
			P = dem_wall_stress(d, 1);
			mean += P;
			lo = fmin(lo, P);
			hi = fmax(hi, P);
			I = fabs(W->vel) / dem_cell_width(c) * c->d50 * sqrt(rho / fmax(P, stress));
			if (I > r->inertial)
				r->inertial = I;
		}
		r->steps += win;
		if ((rc = cap_step(c, stress, 0)) < 0)
			goto nomem;
		mean /= (double)(win / 10);
		r->stress_mean = mean;
		/* The speed limit was set from the width at the stage's start;
		 * a thin pack (a few grains across) closing by a large strain
		 * raises I as 1 / width, so the limit follows the width down
		 * and the loading stays at inertial_max.  Found by the stress
		 * suite: 3 mm grains in a 4 mm pack at 60 MPa met I = 1.02e-3. */
		{
			double vcap = imax * dem_cell_width(c) / (c->d50 * sqrt(rho / stress));

			if (W->servo_vmax > vcap)
				W->servo_vmax = vcap;
		}
		if (r->inertial > I_LIMIT) {
			snprintf(err, errlen, "out of range: grains: inertial number %.3g at %.4g MPa: expected "
				 "below %.0e for quasi-static loading (platen %.3g m/s)",
				 r->inertial, stress / 1e6, I_LIMIT, fabs(W->vel));
			rc = FR_ERANGE;
			*again = 1;
			goto out;
		}
		dem_energy(d, &e);
		if (e.kin + e.rot > KE_ELASTIC * (e.el_n + e.el_t)
		    && e.kin + e.rot > 0.5 * mass * (KE_PLATEN * r->vmax) * (KE_PLATEN * r->vmax)) {
			snprintf(err, errlen, "unstable: grains: kinetic energy %.3g J, %.3g times the "
				 "elastic energy in the contacts, at %.4g MPa after %ld steps (grains "
				 "at %.3g m/s rms, the platen at most %.3g m/s; expected quasi-static "
				 "loading)", e.kin + e.rot, (e.kin + e.rot) / fmax(e.el_n + e.el_t,
				 1e-300), stress / 1e6, r->steps, sqrt(2 * (e.kin + e.rot) / mass),
				 r->vmax);
			rc = FR_ERANGE;
			*again = 2;
			goto out;
		}
		if (fabs(mean - stress) < 0.01 * stress && hi - stress < 0.02 * stress
		    && stress - lo < 0.02 * stress && e.kin + e.rot < 1e-3 * (e.el_n + e.el_t)) {
			rc = 0;
			break;
		}
		/* The platen's law (dem.c) has a fixed proportional band of 10 %
		 * of the target, so its gain is vmax over that band.  Where the
		 * pack is stiff (unloading from a higher stress) and the stress
		 * reaches the platen late, that gain makes the stress swing
		 * about the target with the mean on it: halve vmax while the
		 * stress swings by more than 4 % about a mean within 5 %. */
		if (hi - lo > 0.04 * stress && fabs(mean - stress) < 0.05 * stress
		    && W->servo_vmax > r->vmax / 64)
			W->servo_vmax *= 0.5;
		/* A platen that hunts step by step.  Where a step's move changes
		 * the platen's force by about the band (fine grains on a stiff
		 * slab at a low target: one move of vmax dt is a tenth of the
		 * target's force), the law flips the platen's direction every
		 * step: its stress alternates high, low, high about the target
		 * while the platen stands still.  The samples above are 10 steps
		 * apart, an even number, so they see one phase only: a steady
		 * stress far from the target, no swing, and the rule above never
		 * fires (dem stress case 0xb15f38f3bf901dcc: closing at 0.2 MPa,
		 * every sample 0.107-0.111 MPa from step 30000 to 400000 while the
		 * platen, commanded at full speed, moved 0.3 um in 5000 steps
		 * against 71 um at that speed).  So: every sample on one side of
		 * the band, which commands the full speed, and the platen moved
		 * less than half of that speed over the window, is a platen that
		 * hunts, and vmax is halved as above.  A platen that follows its
		 * law moves exactly vmax dt each such step, so nothing else
		 * changes. */
		if ((hi < 0.9 * stress || lo > 1.1 * stress)
		    && fabs(dem_cell_width(c) - w_start) < 0.5 * v_start * (double)win * dt_win
		    && W->servo_vmax > r->vmax / 64)
			W->servo_vmax *= 0.5;
		rc = FR_ERANGE;
	}
	if (rc < 0)
		snprintf(err, errlen, "grains: the platen did not settle at %.4g MPa in %ld steps "
			 "(stress now %.4g MPa)", stress / 1e6, max_steps,
			 dem_wall_stress(d, 1) / 1e6);
	if (0) {
nomem:
		snprintf(err, errlen, "grains: out of memory for the step's bound");
	}
out:
	r->dt = d->dt;
	W->servo_stress = 0.0;
	W->vel = 0.0;
	r->stress_top = dem_wall_stress(d, 1);
	r->stress_bottom = dem_wall_stress(d, 0) / c->area;   /* wall 0 has no servo area */
	r->width = dem_cell_width(c);
	if (rc == 0 && ((rc = dem_wall_embedment(d, 0, &r->emb[0])) < 0
			|| (rc = dem_wall_embedment(d, 1, &r->emb[1])) < 0))
		snprintf(err, errlen, "grains: out of memory for the embedment");
	r->seconds = clk(CLOCK_MONOTONIC) - t0;
	r->cpu_seconds = clk(CLOCK_PROCESS_CPUTIME_ID) - c0;
	return rc;
}

/* The adaptive step: a try that a slower platen or a shorter step may
 * mend is replayed from the stage's start (dem_save) at half the one or
 * the other, up to RETRIES times; the run keeps them for its later
 * stages.  The last try's error stands. */
int
dem_cell_stage(struct dem_cell *c, double stress, struct dem_stage_result *r,
	       char *err, size_t errlen)
{
	struct dem_state *s0 = dem_save(c->d);
	long steps = 0;
	int rc, k;

	for (k = 0;; k++) {
		int again = 0;

		rc = stage_try(c, stress, r, err, errlen, &again);
		steps += r->steps;
		if (rc == 0 || again == 0 || k == RETRIES || s0 == NULL
		    || dem_restore(c->d, s0) < 0)
			break;
		if (c->retries++ == 0) {
			char why[160];

			snprintf(why, sizeof(why), "%s", err);
			snprintf(c->retry, sizeof(c->retry), "%s: replayed from the stage's start "
				 "at half the %s", why, again == 1 ? "platen speed" : "step");
		}
		if (again == 1)
			c->speed_scale *= 0.5;
		else
			c->dt_scale *= 0.5;   /* each try starts from dt_rayleigh x dt_scale */
	}
	r->retries = k;
	r->steps_tried = steps;
	dem_state_free(s0);
	return rc;
}

int
dem_cell_bench(const struct dem_cell_spec *s, const double *stress, int nstage,
	       int json, FILE *out, char *err, size_t errlen)
{
	double t0 = clk(CLOCK_MONOTONIC), c0 = clk(CLOCK_PROCESS_CPUTIME_ID);
	struct dem_stage_result r;
	struct dem_cell *c;
	long steps = 0;
	int rc = 0;

	if (!(c = dem_cell_new(s, err, errlen)))
		return FR_EINVAL;
	if (json)
		fprintf(out, "{\"domain\": \"%s\", \"why\": \"%s\", \"grains\": %zu, \"tiles\": %.4g, "
			"\"threads\": %d, \"dt\": %.4g, \"density_scale\": %.4g, "
			"\"pack_cache_hit\": %s, \"pack_seconds\": %.4g, "
			"\"pack_cpu_seconds\": %.4g, \"pack_sweeps\": %ld, \"relax_steps\": %ld, "
			"\"stages\": [",
			c->dom.kind == DEM_DOMAIN_RVE ? "rve" : "cell", c->dom.why, c->d->n,
			c->dom.tiles, c->d->threads, c->d->dt, s->density_scale > 0 ? s->density_scale : 1.0,
			c->cache_hit ? "true" : "false", c->pack_seconds, c->pack_cpu_seconds,
			c->pack_sweeps, c->relax_steps);
	else
		fprintf(out, "domain %s: %s\ngrains %zu (tiles %.4g), threads %d, dt %.4g s, "
			"density scale %.4g\npack %s in %.3g s (CPU %.3g s), %ld sweeps, largest "
			"overlap %.3g r; relax %ld steps\n"
			"stage_MPa width_mm emb_bot_mean_um p10 p90 n emb_top_mean_um p10 p90 n "
			"steps inertial seconds cpu_seconds\n",
			c->dom.kind == DEM_DOMAIN_RVE ? "rve" : "cell", c->dom.why, c->d->n,
			c->dom.tiles, c->d->threads, c->d->dt, s->density_scale > 0 ? s->density_scale : 1.0,
			c->cache_hit ? "loaded from the cache" : "made", c->pack_seconds,
			c->pack_cpu_seconds, c->pack_sweeps, c->pack_overlap, c->relax_steps);
	fflush(out);
	for (int k = 0; k < nstage; k++) {
		if ((rc = dem_cell_stage(c, stress[k], &r, err, errlen)) < 0)
			break;
		steps += r.steps;
		if (json)
			fprintf(out, "%s{\"stress_MPa\": %.4g, \"width_mm\": %.6g, "
				"\"embedment_bottom_um\": [%.4g, %.4g, %.4g, %zu], "
				"\"embedment_top_um\": [%.4g, %.4g, %.4g, %zu], \"steps\": %ld, "
				"\"inertial\": %.3g, \"seconds\": %.4g, \"cpu_seconds\": %.4g}",
				k ? ", " : "", r.stress / 1e6, r.width * 1e3,
				r.emb[0].mean * 1e6, r.emb[0].p10 * 1e6, r.emb[0].p90 * 1e6, r.emb[0].count,
				r.emb[1].mean * 1e6, r.emb[1].p10 * 1e6, r.emb[1].p90 * 1e6, r.emb[1].count,
				r.steps, r.inertial, r.seconds, r.cpu_seconds);
		else
			fprintf(out, "%g %.5f %.3f %.3f %.3f %zu %.3f %.3f %.3f %zu %ld %.2g %.3g %.3g\n",
				r.stress / 1e6, r.width * 1e3,
				r.emb[0].mean * 1e6, r.emb[0].p10 * 1e6, r.emb[0].p90 * 1e6, r.emb[0].count,
				r.emb[1].mean * 1e6, r.emb[1].p10 * 1e6, r.emb[1].p90 * 1e6, r.emb[1].count,
				r.steps, r.inertial, r.seconds, r.cpu_seconds);
		fflush(out);
	}
	if (rc == 0) {
		double sec = clk(CLOCK_MONOTONIC) - t0, cpu = clk(CLOCK_PROCESS_CPUTIME_ID) - c0;

		if (json)
			fprintf(out, "], \"steps\": %ld, \"seconds\": %.4g, \"cpu_seconds\": %.4g}\n",
				steps, sec, cpu);
		else
			fprintf(out, "total %ld steps, %.4g s (CPU %.4g s)\n", steps, sec, cpu);
	}
	dem_cell_free(c);
	return rc;
}
