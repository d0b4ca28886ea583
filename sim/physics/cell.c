/* cell.c -- the continuum tier: mechanics of the pack plus 1-D deep-bed
 * filtration of fines along the cell (sim/PHYSICS.md §4).
 *
 * The fines field is held as masses per finite volume (suspended and
 * retained), never as concentrations, so that a change of width or porosity
 * moves no mass.  Transport is first-order upwind, explicit, written as mass
 * fluxes: every kilogram leaving one account enters another in the same
 * operation, so m_in = m_deposit + m_susp + m_ret + m_out holds to round-off.
 * The running totals m_in, m_deposit and m_out are compensated (Kahan) sums
 * because they collect millions of small increments, and so is every
 * cell's retained mass (a low-order word beside it): a plain update
 * rounded at each sub-step, and over 10^5 sub-steps those roundings left
 * the balance 1e-12 off (the stress case 0x14054170b5437222,
 * tests/stress). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <stdio.h>
#include "cell.h"
#include "fluid.h"
#include "analytic.h"
#include "err.h"

#define MAX_SUB 1e9             /* sub-steps per call beyond which dt is refused */
#define PHI_MIN 0.05            /* porosity floor; scene_validate keeps us above it */
#define SKIP_MASS 1e-18         /* kg: below this nothing is left to transport */
#define FRONT_SHARE 0.9         /* the front holds 90% of the retained mass */
#define POS_TOL 1e-9            /* a cell may give away this share more than it
				 * holds (round-off of shares summing to 1) */
#define SCALE_MIN 0x1p-20       /* halvings of the step beyond which it is refused */

struct ksum {                   /* compensated running sum */
	double s, c;
};

struct cell {
	struct scene sc;
	struct law lw;
	size_t n;
	double dx;
	double mu_set;          /* Pa.s, cell_set_viscosity; 0: the scene's law */
	int frozen;             /* mechanics settled once (planner) */

	/* mechanical state */
	double max_s;           /* Pa, max effective stress seen */
	double d_e;             /* m, embedment per face */
	double dp_prev;         /* Pa, last dp (for the mean pore pressure) */

	/* fines accounts */
	struct ksum m_in, m_dep, m_out, m_er;
	double er_target;       /* kg, the most the faces have been asked to release */
	double m_susp, m_ret;   /* kg, exact sums of the arrays after the last sweep */
	double dmg_tot;         /* m3, sum of dmg[] */
	double front;           /* m */
	double *susp;           /* kg per cell, n values */
	double *ret;            /* kg per cell, n values */
	double *ret_lo;         /* kg, ret's compensation terms (the mass is ret + ret_lo) */
	double *dmg;            /* m3 per cell: beta_eff x kg captured */

	/* the adaptive step (cell.h): the sub-step's share of the asked one,
	 * the retries, the first in words; save: the fines arrays as they
	 * were before a call whose sub-steps may break positivity (4 n
	 * values, allocated only when the scene's cfl is above 1) */
	double h_scale;
	long retries;
	char retry[256];
	double *save;
	struct ksum save_k[4];

	struct cell_obs obs;    /* observables of the last step */
	char why[256];          /* what the last refused step named (cell_why) */
};

static void
ksum_add(struct ksum *k, double x)
{
	double y = x - k->c;
	double t = k->s + y;

	k->c = (t - k->s) - y;
	k->s = t;
}

int
cell_new(struct cell **out, const struct scene *s, char *err, size_t errlen)
{
	struct cell *c = NULL;
	int rc = FR_EINVAL;

	if (out == NULL || s == NULL) {
		if (err != NULL && errlen > 0)
			snprintf(err, errlen, "cell_new: NULL argument");
		goto fail;
	}
	*out = NULL;
	/* the model divides by and sub-steps on these; an invalid scene is refused */
	rc = scene_validate(s, err, errlen);
	if (rc < 0)
		goto fail;
	rc = FR_ENOMEM;
	c = calloc(1, sizeof(*c));
	if (c == NULL)
		goto nomem;
	c->n = (size_t)s->cells;
	/* above cfl 1 a call may have to be taken again: room for its start */
	c->susp = calloc((s->cfl > 1 ? 8 : 4) * c->n, sizeof(double));
	if (c->susp == NULL)
		goto nomem;
	c->save = s->cfl > 1 ? c->susp + 4 * c->n : NULL;
	c->h_scale = 1.0;
	c->ret = c->susp + c->n;
	c->dmg = c->ret + c->n;
	c->ret_lo = c->dmg + c->n;
	c->sc = *s;
	c->dx = s->length / (double)c->n;
	law_init(&c->lw, s);
	c->obs.width = s->pack_width;
	c->obs.porosity = s->porosity0;
	c->obs.k_clean = s->k0;
	*out = c;
	return 0;
nomem:
	if (err != NULL && errlen > 0)
		snprintf(err, errlen, "cell_new: out of memory for %d cells",
			 s->cells);
	cell_free(c);
fail:
	return rc;
}

void
cell_free(struct cell *c)
{
	if (c == NULL)
		return;
	free(c->susp);
	free(c);
}

/* Steps 1-3 and the clean permeability: stress history, embedment, strain,
 * width, porosity.  Fills the mechanical fields of c->obs.  Frozen (the
 * planner settled the pack once): nothing moves. */
static void
mechanics(struct cell *c, const struct cell_load *ld, double dt)
{
	const struct scene *s = &c->sc;
	struct cell_obs *o = &c->obs;
	double sp, d_eq, eps, phi;

	if (c->frozen)
		return;
	sp = ld->stress - (ld->p_out + 0.5 * c->dp_prev);
	if (sp < 0)
		sp = 0;
	if (sp > c->max_s)
		c->max_s = sp;
	d_eq = law_embedment(s, c->max_s);
	/* embedment is plastic: it only ever relaxes upward */
	if (d_eq > c->d_e)
		c->d_e += (d_eq - c->d_e) * -expm1(-dt / s->emb_time);
	eps = law_pack_strain(s, (1.0 - s->plastic_fraction) * sp
			      + s->plastic_fraction * c->max_s);
	/* the solids keep their volume as the pack thins */
	phi = 1.0 - (1.0 - s->porosity0) / (1.0 - eps);
	if (phi < PHI_MIN)
		phi = PHI_MIN;
	o->eff_stress = sp;
	o->max_stress = c->max_s;
	o->embed = c->d_e;
	o->strain = eps;
	o->width = s->pack_width * (1.0 - eps) - 2.0 * c->d_e;
	o->porosity = phi;
	o->k_clean = law_k_clean(s, sp, eps);
}

/* Where the cumulative retained mass, from the inlet and counting the
 * deposit at x = 0, reaches FRONT_SHARE of the total.  Linear within a cell. */
static double
find_front(const struct cell *c)
{
	double total = c->m_dep.s + c->m_ret, goal, cum;

	if (total <= 1e-18)     /* no fines to speak of: no front */
		return 0;
	goal = FRONT_SHARE * total;
	cum = c->m_dep.s;
	if (cum >= goal)
		return 0;
	for (size_t i = 0; i < c->n; i++) {
		if (cum + c->ret[i] >= goal)
			return c->dx * ((double)i + (goal - cum) / c->ret[i]);
		cum += c->ret[i];
	}
	return c->sc.length;
}

/* Fines the faces still owe at superficial velocity u (kg). */
static double
erosion_pending(struct cell *c, double u)
{
	double t = law_erosion(&c->sc, u);

	if (t > c->er_target)
		c->er_target = t;
	return c->er_target - c->m_er.s;
}

struct sweep {                  /* per-sub-step constants of one transport call */
	double k_out, k_cap, beta, r_max, in_share, er_share;
};

/* One sub-step over the cells: upwind outflow, Langmuir-blocked capture,
 * the eroded source spread evenly; `in` is the mass entering cell 0.
 * Every kilogram moved is taken from one account and given to another.
 * The retained mass of a cell grows by small captures on a large total,
 * so each addition's rounding is kept in its low word (Knuth's TwoSum);
 * the suspended mass turns over every few sub-steps, so its roundings
 * stay at round-off of what is in transit and are not compensated (that
 * would cost the sweep 2x for nothing the balance can see).  Returns the
 * mass leaving the outlet; *bad (if < 0) gets the first cell that gave
 * away more than it held. */
static double
sweep(struct cell *c, const struct sweep *w, double in, long *bad)
{
	double er = w->er_share;

	for (size_t i = 0; i < c->n; i++) {
		double m = c->susp[i], out = w->k_out * m;
		double room = w->r_max - c->ret[i];
		double cap = w->k_cap * m * (room / w->r_max);
		double r, rr;

		if (cap > room)
			cap = room;
		if (cap < 0)
			cap = 0;
		/* positivity: no cell gives away more than it holds (only
		 * possible when the shares sum past 1, cfl > 1) */
		if (m - out - cap < -POS_TOL * m && *bad < 0)
			*bad = (long)i;
		c->susp[i] = (m - out - cap) + in + er;
		r = c->ret[i] + cap;
		rr = r - c->ret[i];
		c->ret_lo[i] += (c->ret[i] - (r - rr)) + (cap - rr);
		c->ret[i] = r;
		c->dmg[i] += w->beta * cap;
		in = out;
	}
	return in;
}

/* The accounts' totals after a transport call (compensated sums). */
static void
totals(struct cell *c)
{
	struct ksum s = { 0, 0 }, r = { 0, 0 };
	double d = 0;

	for (size_t i = 0; i < c->n; i++) {
		ksum_add(&s, c->susp[i]);
		ksum_add(&r, c->ret[i]);
		ksum_add(&r, c->ret_lo[i]);
		d += c->dmg[i];
	}
	c->m_susp = s.s;
	c->m_ret = r.s;
	c->dmg_tot = d;
}

/* Step 5: deep-bed filtration over dt at the current width and porosity.
 *
 * Per sub-step h and cell i (all masses):
 *   out_i = Q c_i h                      (upwind flux to i+1 or the outlet)
 *   cap_i = lambda_eff u c_i (A dx) h (1 - ret_i / r_max)   (Langmuir)
 * with c_i = susp_i / (phi A dx); h as cell.h states.  Returns FR_EINVAL,
 * before touching the fines, for a dt that would need more than MAX_SUB
 * sub-steps. */
/* The fines arrays and running sums before a call that may be taken
 * again (transport), and back. */
static void
save_fines(struct cell *c)
{
	memcpy(c->save, c->susp, 4 * c->n * sizeof(double));
	c->save_k[0] = c->m_in;
	c->save_k[1] = c->m_dep;
	c->save_k[2] = c->m_out;
	c->save_k[3] = c->m_er;
}

static void
restore_fines(struct cell *c)
{
	memcpy(c->susp, c->save, 4 * c->n * sizeof(double));
	c->m_in = c->save_k[0];
	c->m_dep = c->save_k[1];
	c->m_out = c->save_k[2];
	c->m_er = c->save_k[3];
}

static int
transport(struct cell *c, double q, double c_in, double mu, double dt)
{
	const struct scene *s = &c->sc;
	const struct cell_obs *o = &c->obs;
	double area = s->width * o->width, u = q / area, phi = o->porosity;
	double nd = law_drag(&c->lw, s, mu, u / phi);
	double carry = law_carry(nd), lam = law_lambda(&c->lw, s, nd);
	double pend0 = erosion_pending(c, u), h0;

	h0 = s->cfl * phi / (u * (1.0 / c->dx + lam));
	if (lam > 0 && 0.5 * phi / (lam * u) < h0)
		h0 = 0.5 * phi / (lam * u);
	if (pend0 > SKIP_MASS && 0.25 * s->er_time < h0)
		h0 = 0.25 * s->er_time;
	/* The adaptive step: at cfl <= 1 a sub-step's shares (leaving plus
	 * captured) sum to at most 1, so no cell can give away more than it
	 * holds and the call is taken once.  Above (a scene asking for more
	 * than the stable step) the call is taken on a saved copy; a sub-step
	 * that leaves a cell below zero rejects the call, which is taken
	 * again from the copy at half the step, and the run keeps the shorter
	 * step from then on (c->h_scale, counted in c->retries). */
	for (;;) {
		double h = h0 * c->h_scale, decay = 0, pend = pend0;
		struct sweep w;
		long nsub, bad = -1;
		int risky;

		if (!(dt / h <= MAX_SUB)) {
			snprintf(c->why, sizeof(c->why), "out of range: dt = %.4g s: the "
				 "explicit transport would need %.3g sub-steps of %.3g s (at "
				 "most %.0e; expected a shorter step)", dt, dt / h, h, MAX_SUB);
			return FR_EINVAL;
		}
		nsub = (long)ceil(dt / h);
		if (nsub < 1)
			nsub = 1;
		h = dt / (double)nsub;
		w.k_out = u * h / (phi * c->dx);  /* share of susp_i leaving per sub-step */
		w.k_cap = lam * u * h / phi;      /* share captured, before blocking */
		w.beta = law_beta(&c->lw, s, nd);
		w.r_max = s->sigma_max * area * c->dx;
		if (pend > SKIP_MASS)
			decay = -expm1(-h / s->er_time);
		risky = c->save != NULL && w.k_out + w.k_cap > 1.0;
		if (risky)
			save_fines(c);
		for (long j = 0; j < nsub && bad < 0; j++) {
			double arrive = q * c_in * h, in = carry * arrive, er = 0;

			if (decay > 0) {
				pend = c->er_target - c->m_er.s;
				/* the last crumbs go at once, so the cell can fall idle */
				er = pend > 1e-12 * c->er_target ? pend * decay : pend;
				if (er < 0)
					er = 0;
				ksum_add(&c->m_er, er);
			}
			ksum_add(&c->m_in, arrive);
			ksum_add(&c->m_dep, arrive - in);
			w.er_share = er / (double)c->n;
			ksum_add(&c->m_out, sweep(c, &w, in, &bad));
			if (!risky)
				bad = -1;
		}
		if (bad < 0)
			break;
		restore_fines(c);
		if (c->retries++ == 0)
			snprintf(c->retry, sizeof(c->retry), "transport: a sub-step "
				 "of %.3g s (Courant number %.3g, above the stable 1; cfl "
				 "%.3g) left cell %.0f below zero: retried at half the step",
				 h, w.k_out + w.k_cap, s->cfl, (double)(bad + 1) > 1e7
				 ? 1e7 : (double)(bad + 1));
		c->h_scale *= 0.5;
		if (c->h_scale < SCALE_MIN) {
			snprintf(c->why, sizeof(c->why), "unstable: fines transport: a cell "
				 "still gave away more than it held after %ld halvings of the "
				 "step (now %.3g s)", c->retries, h * 0.5);
			return FR_ERANGE;
		}
	}
	totals(c);
	c->front = find_front(c);
	return 0;
}

/* Step 6: Darcy through the pack plus the cake.  With k_i = k_clean /
 * (1 + sum(beta_eff dm) / V_i), sum(dx / k_i) = (L + dmg_tot / A) / k_clean
 * exactly, so dp costs O(1) and needs no sweep. */
static void
pressure(struct cell *c, double q, double mu)
{
	const struct scene *s = &c->sc;
	struct cell_obs *o = &c->obs;
	double area = s->width * o->width, u = q / area;

	o->viscosity = mu;
	if (q <= 0) {
		o->dp = o->conductivity = o->k_eff = 0;
		return;
	}
	o->dp = mu * u * (s->length + c->dmg_tot / area) / o->k_clean
		+ mu * u * c->lw.r_cake * c->m_dep.s / area;
	o->conductivity = mu * q * s->length / (s->width * o->dp);
	o->k_eff = o->conductivity / o->width;
}

static int
load_ok(const struct cell_load *ld)
{
	return isfinite(ld->stress) && isfinite(ld->p_out) && isfinite(ld->flow)
		&& isfinite(ld->temp) && isfinite(ld->c_in) && ld->stress >= 0
		&& ld->p_out >= 0 && ld->flow >= 0 && ld->temp > 0 && ld->c_in >= 0;
}

int
cell_step(struct cell *c, const struct cell_load *ld, double dt)
{
	const struct scene *s;
	struct cell_obs before;
	double mu, max_s, d_e;
	int rc;

	if (c == NULL || ld == NULL || !isfinite(dt) || dt <= 0 || !load_ok(ld))
		return FR_EINVAL;
	c->why[0] = '\0';
	s = &c->sc;
	before = c->obs;
	max_s = c->max_s;
	d_e = c->d_e;
	if (c->mu_set > 0)
		mu = c->mu_set;
	else
		mu = s->visc_auto ? fluid_brine_viscosity(ld->temp, s->salinity)
			: s->viscosity;
	if (!isfinite(mu) || mu <= 0)
		return FR_EINVAL;       /* temperature outside the viscosity law */
	mechanics(c, ld, dt);
	/* A load beyond the one scene_validate checks (the jack's) can crush
	 * the pack: no width, no flow path, and u = Q / (W w) would be
	 * infinite or negative.  Refused, the state as it was before. */
	if (!(c->obs.width > 0)) {
		snprintf(c->why, sizeof(c->why), "out of range: width = %.4g mm: the pack "
			 "is crushed to zero width at s' = %.4g MPa (strain %.3g, embedment "
			 "%.4g mm per face of w0 = %.4g mm; expected a width > 0)",
			 c->obs.width * 1e3, c->obs.eff_stress / 1e6, c->obs.strain,
			 c->obs.embed * 1e3, s->pack_width * 1e3);
		c->obs = before;
		c->max_s = max_s;
		c->d_e = d_e;
		return FR_ERANGE;
	}
	/* The planner's "no fines: no transport": nothing arrives, nothing is
	 * left in suspension and the faces owe nothing, so the step is O(1). */
	if (ld->flow > 0 && (ld->c_in > 0 || c->m_susp >= SKIP_MASS
	    || erosion_pending(c, ld->flow / (s->width * c->obs.width)) > SKIP_MASS)) {
		rc = transport(c, ld->flow, ld->c_in, mu, dt);
		if (rc < 0)
			return rc;
	}
	pressure(c, ld->flow, mu);
	c->dp_prev = c->obs.dp;
	return 0;
}

void
cell_observe(const struct cell *c, struct cell_obs *o)
{
	if (c == NULL || o == NULL)
		return;
	*o = c->obs;
	o->front = c->front;
	o->m_in = c->m_in.s;
	o->m_deposit = c->m_dep.s;
	o->m_susp = c->m_susp;
	o->m_ret = c->m_ret;
	o->m_out = c->m_out.s;
	o->m_eroded = c->m_er.s;
	o->damage = c->dmg_tot;
}

size_t
cell_profile(const struct cell *c, double *x, double *sigma, size_t n)
{
	double vol;

	if (c == NULL)
		return 0;
	vol = c->sc.width * c->obs.width * c->dx;
	for (size_t i = 0; i < n && i < c->n; i++) {
		if (x != NULL)
			x[i] = c->dx * ((double)i + 0.5);
		if (sigma != NULL)
			sigma[i] = (c->ret[i] + c->ret_lo[i]) / vol;
	}
	return c->n;
}

int
cell_set_viscosity(struct cell *c, double mu)
{
	if (c == NULL || !isfinite(mu) || mu < 0)
		return FR_EINVAL;
	c->mu_set = mu;
	return 0;
}

void
cell_settle(struct cell *c, const struct cell_load *ld)
{
	double sp;

	if (c == NULL || ld == NULL || !load_ok(ld))
		return;
	c->frozen = 0;
	sp = fmax(0, ld->stress - (ld->p_out + 0.5 * c->dp_prev));
	if (sp > c->max_s)
		c->max_s = sp;
	if (law_embedment(&c->sc, c->max_s) > c->d_e)
		c->d_e = law_embedment(&c->sc, c->max_s);
	mechanics(c, ld, 1.0);
	c->frozen = 1;
}

void
cell_freeze(struct cell *c, int on)
{
	if (c != NULL)
		c->frozen = on != 0;
}

const char *
cell_why(const struct cell *c)
{
	return c != NULL ? c->why : "";
}

long
cell_retries(const struct cell *c, const char **first)
{
	if (first != NULL)
		*first = c != NULL ? c->retry : "";
	return c != NULL ? c->retries : 0;
}

int
cell_idle(const struct cell *c)
{
	return c == NULL || (c->m_susp < SKIP_MASS
			     && c->er_target - c->m_er.s <= SKIP_MASS);
}
