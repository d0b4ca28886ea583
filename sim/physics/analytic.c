/* analytic.c -- the model's laws, and its closed-form steady state per
 * stage (the `analytic` tier, sim/PHYSICS.md §4; the equations are in
 * analytic.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "analytic.h"
#include "fluid.h"
#include "err.h"
#include "dem_cell.h"

#define PI 3.14159265358979323846
#define GRAV 9.80665                    /* m/s2 */
#define BRIDGE_WIDTH 0.005              /* width of the bridging onset in d_f/d_t */
#define REF_VISCOSITY 1e-3              /* Pa.s: Table 1's lambda is given here ... */
#define REF_FLOW (200e-6 / 60.0)        /* m3/s: ... at 200 mL/min */
#define PHI_MIN 0.05
#define FRONT_SHARE 0.9
#define FIX_ITER 8                      /* fixed point of s' = s - p_out - dp/2 */

/* ---- the laws ---- */

static double
attach(const struct scene *s, double nd)
{
	return 1.0 / (1.0 + pow(nd / s->detach_drag, s->detach_exp));
}

void
law_init(struct law *l, const struct scene *s)
{
	double d_t = s->throat_factor * s->d50, ratio = s->d_f / d_t;

	l->f_grav = (PI / 6.0) * (s->rho_s - s->rho_f) * GRAV * s->d_f * s->d_f * s->d_f;
	l->f_adh = s->adhesion * s->d_f;
	l->bridge = 1.0 + s->bridge_gain
		/ (1.0 + exp(-(ratio - s->bridge_ratio) / BRIDGE_WIDTH));
	l->n_ref = law_drag(l, s, REF_VISCOSITY,
			    REF_FLOW / (s->width * s->pack_width * s->porosity0));
	l->g_ref = s->strain_share + (1.0 - s->strain_share) * attach(s, l->n_ref);
	if (s->cake_auto)
		/* Carman-Kozeny cake of the fines at porosity 0.4 */
		l->r_cake = 180.0 * (1.0 - 0.4)
			/ (s->rho_s * 0.4 * 0.4 * 0.4 * s->d_f * s->d_f);
	else
		l->r_cake = s->cake_resistance;
}

/* Drag over what holds a grain back; v is the interstitial velocity. */
double
law_drag(const struct law *l, const struct scene *s, double mu, double v)
{
	return 3.0 * PI * mu * v * s->d_f / (l->f_grav + l->f_adh);
}

double
law_carry(double nd)
{
	return nd * nd / (1.0 + nd * nd);
}

double
law_lambda(const struct law *l, const struct scene *s, double nd)
{
	double g = s->strain_share + (1.0 - s->strain_share) * attach(s, nd);

	return s->lambda * l->bridge * g / l->g_ref;
}

double
law_beta(const struct law *l, const struct scene *s, double nd)
{
	if (s->dmg_exp == 0 || !(nd > 0))
		return s->beta;
	return s->beta * pow(nd / l->n_ref, s->dmg_exp);
}

double
law_hardness(const struct scene *s)
{
	return s->emb_h_auto ? s->hardness * s->ucs : s->emb_hardness;
}

/* A grain on a face: the two elastic compliances in series, with the dem
 * tier's Poisson's ratio for both (dem_cell.h), so the continuum's face is
 * the DEM's slab. */
double
law_face_modulus(const struct scene *s)
{
	double c = 1.0 - DEM_NU * DEM_NU;

	return 1.0 / (c / s->modulus + c / s->rock_modulus);
}

/* Contacts per d50^2 of face at pack strain eps: a compacted pack
 * touches the face at more points (the coordination grows with the
 * strain), so the load spreads over more contacts. */
static double
contacts(const struct scene *s, double eps)
{
	return s->emb_contacts * (1.0 + s->emb_growth * fmax(eps, 0.0));
}

double
law_embedment_onset_at(const struct scene *s, double eps)
{
	double h = law_hardness(s), hc = 3.0 * PI * h / (4.0 * law_face_modulus(s));

	return PI * h * contacts(s, eps) * hc * hc / 4.0;
}

double
law_embedment_slope_at(const struct scene *s, double eps)
{
	return s->d50 / (contacts(s, eps) * PI * law_hardness(s));
}

double
law_embedment_onset(const struct scene *s)
{
	return law_embedment_onset_at(s, 0.0);
}

double
law_embedment_slope(const struct scene *s)
{
	return law_embedment_slope_at(s, 0.0);
}

double
law_embedment(const struct scene *s, double sp)
{
	double sy, ks, w, eps;

	if (!(sp > 0))
		return 0;
	if (s->emb_law != SCENE_EMB_HERTZ)
		return s->emb_ref * pow(sp / s->emb_stress_ref, s->emb_n)
			* pow(s->modulus / s->emb_modulus_ref, s->emb_b)
			* pow(s->emb_size_ref / s->d50, s->emb_m);
	/* the pack's strain at the same (largest) stress sets the contacts */
	eps = law_pack_strain(s, sp);
	sy = law_embedment_onset_at(s, eps);
	ks = law_embedment_slope_at(s, eps);
	w = s->emb_spread;
	if (sp * (1.0 + w) <= sy)
		return 0;               /* not even the strongest contact yields */
	if (sp * (1.0 - w) >= sy)
		return ks * (sp - sy);  /* every contact has yielded */
	/* the contacts of x in (s_y/s', 1+w) have, dents k_s (x s' - s_y):
	 * their mean is the one at the middle of that range */
	return 0.5 * ks * (sp * (1.0 + w) - sy);
}

double
law_pack_strain(const struct scene *s, double se)
{
	double eg;

	if (s->pack_law != SCENE_PACK_HERTZ)
		return se > 0 ? se / s->pack_modulus : 0;
	/* two equal grains in contact: E* = E / (2 (1 - nu^2)) */
	eg = s->modulus / (2.0 * (1.0 - DEM_NU * DEM_NU));
	return s->compaction_off + s->compaction * pow(fmax(se, 0.0) / eg, s->compaction_exp);
}

double
law_k_clean(const struct scene *s, double sp, double eps)
{
	double p0 = s->porosity0, phi;

	if (s->pack_law != SCENE_PACK_HERTZ)
		return s->k0 * exp(s->alpha * sp);
	phi = 1.0 - (1.0 - p0) / (1.0 - eps);
	if (phi < PHI_MIN)
		phi = PHI_MIN;
	return s->k0 * pow(phi / p0, 3) * pow((1.0 - p0) / (1.0 - phi), 2);
}

double
law_erosion(const struct scene *s, double u)
{
	double r;

	if (!(s->er_mass > 0) || !(u > s->er_velocity))
		return 0;
	r = s->er_velocity / u;
	return 2.0 * s->length * s->width * s->er_mass * (1.0 - r * r);
}

/* ---- the steady state ---- */

struct astate {                 /* what a stage changes */
	double max_s, d_e, dp;
	double m_in, m_dep, m_out, m_er, er_target;
};

struct analytic {
	struct scene sc;
	struct law lw;
	size_t n;
	double dx;
	struct astate st;
	double *ret, *dmg;      /* kg and m3 per cell; n each */
	double *ret0, *dmg0;    /* the same before the stage (fixed-point restarts) */
	struct cell_obs obs;
	char why[256];          /* what the last refused stage named (analytic_why) */
};

int
analytic_new(struct analytic **out, const struct scene *s, char *err,
	     size_t errlen)
{
	struct analytic *a;
	int rc;

	if (out == NULL || s == NULL)
		return FR_EINVAL;
	*out = NULL;
	rc = scene_validate(s, err, errlen);
	if (rc < 0)
		return rc;
	a = calloc(1, sizeof(*a));
	if (a == NULL || (a->ret = calloc(4 * (size_t)s->cells, sizeof(double))) == NULL) {
		free(a);
		if (err != NULL && errlen > 0)
			snprintf(err, errlen, "analytic_new: out of memory");
		return FR_ENOMEM;
	}
	a->sc = *s;
	a->n = (size_t)s->cells;
	a->dmg = a->ret + a->n;
	a->ret0 = a->dmg + a->n;
	a->dmg0 = a->ret0 + a->n;
	a->dx = s->length / (double)a->n;
	law_init(&a->lw, s);
	a->obs.width = s->pack_width;
	a->obs.porosity = s->porosity0;
	a->obs.k_clean = s->k0;
	*out = a;
	return 0;
}

void
analytic_free(struct analytic *a)
{
	if (a == NULL)
		return;
	free(a->ret);
	free(a);
}

/* Flux integral leaving one finite volume of length dx: dF/dx = a_src -
 * b (1 - exp(-kappa F)).  With z = exp(-kappa F) this is logistic; with
 * w = 1/z, dw/dx = c1 w + c2 (c1 = kappa (a_src - b), c2 = kappa b), so
 * ln w(dx) = ln w0 + c1 dx + log1p(c2 (1 - exp(-c1 dx)) / c1 / w0), which
 * never overflows.  For kappa F << 1 (no blocking to speak of) the linear
 * form F' = a_src - kappa b F is exact to O(kappa F) and keeps the digits. */
static double
cell_flux(double f0, double a_src, double b, double kappa, double dx)
{
	double c1 = kappa * (a_src - b), c2 = kappa * b, lw0 = kappa * f0, phi, lnw;
	double mu = kappa * b;

	if (!(b > 0))
		return f0 + a_src * dx;         /* full: everything passes */
	if (kappa * (f0 + a_src * dx) < 1e-7)
		return f0 * exp(-mu * dx) + a_src / mu * -expm1(-mu * dx);
	phi = fabs(c1 * dx) < 1e-12 ? dx : -expm1(-c1 * dx) / c1;
	lnw = lw0 + c1 * dx + log1p(c2 * phi * exp(-lw0));
	return lnw / kappa;
}

static double
stage_viscosity(const struct scene *s, const struct scene_stage *st)
{
	if (st->visc_mode == 2)
		return st->viscosity;
	if (st->visc_mode == 1 || s->visc_auto)
		return fluid_brine_viscosity(st->temp, s->salinity);
	return s->viscosity;
}

/* Mechanics at effective stress sp after `hold` (max_s already updated). */
static void
mech(struct analytic *a, double sp, double d_prev, double hold)
{
	const struct scene *s = &a->sc;
	struct cell_obs *o = &a->obs;
	double d_eq = law_embedment(s, a->st.max_s), eps, phi;

	a->st.d_e = d_eq > d_prev ? d_eq - (d_eq - d_prev) * exp(-hold / s->emb_time)
		: d_prev;
	eps = law_pack_strain(s, (1.0 - s->plastic_fraction) * sp
			      + s->plastic_fraction * a->st.max_s);
	phi = 1.0 - (1.0 - s->porosity0) / (1.0 - eps);
	o->eff_stress = sp;
	o->max_stress = a->st.max_s;
	o->embed = a->st.d_e;
	o->strain = eps;
	o->width = s->pack_width * (1.0 - eps) - 2.0 * a->st.d_e;
	o->porosity = phi < PHI_MIN ? PHI_MIN : phi;
	o->k_clean = law_k_clean(s, sp, eps);
}

/* The fines of one stage (m kg arriving at the inlet over it), passed
 * through the cells; returns the damage sum. */
static double
fines(struct analytic *a, const struct scene_stage *st, double mu, double m)
{
	const struct scene *s = &a->sc;
	const struct cell_obs *o = &a->obs;
	double area = s->width * o->width, u = st->flow / area;
	double nd = law_drag(&a->lw, s, mu, u / o->porosity);
	double lam = law_lambda(&a->lw, s, nd), beta = law_beta(&a->lw, s, nd);
	double carry = law_carry(nd), kappa = lam / (area * s->sigma_max);
	double r_max = s->sigma_max * area * a->dx, f, rel, tot = 0;

	if (!(st->flow > 0))
		return 0;
	a->st.m_in += m;
	a->st.m_dep += (1.0 - carry) * m;
	f = carry * m;
	if (law_erosion(s, u) > a->st.er_target)
		a->st.er_target = law_erosion(s, u);
	rel = (a->st.er_target - a->st.m_er) * -expm1(-st->hold / s->er_time);
	a->st.m_er += rel;
	for (size_t i = 0; i < a->n; i++) {
		double src = rel / s->length, b = (r_max - a->ret[i]) / a->dx;
		double f1 = cell_flux(f, src, b, kappa, a->dx);
		double cap = f + src * a->dx - f1;

		a->ret[i] += cap;
		a->dmg[i] += beta * cap;
		tot += a->dmg[i];
		f = f1;
	}
	a->st.m_out += f;
	return tot;
}

static double
front(const struct analytic *a)
{
	double total = a->st.m_dep, goal, cum = a->st.m_dep;

	for (size_t i = 0; i < a->n; i++)
		total += a->ret[i];
	if (total <= 1e-18)     /* no fines to speak of: no front */
		return 0;
	goal = FRONT_SHARE * total;
	if (cum >= goal)
		return 0;
	for (size_t i = 0; i < a->n; i++) {
		if (cum + a->ret[i] >= goal)
			return a->dx * ((double)i + (goal - cum) / a->ret[i]);
		cum += a->ret[i];
	}
	return a->sc.length;
}

/* The state at the end of stage st, m_fines kg of fines arriving over it. */
static int
solve(struct analytic *a, const struct scene_stage *st, double m_fines)
{
	const struct scene *s = &a->sc;
	struct astate before;
	struct cell_obs *o = &a->obs, obs0 = a->obs;
	double mu, sp1, sp, dp, dmg = 0, area;

	mu = stage_viscosity(s, st);
	if (!isfinite(mu) || mu <= 0)
		return FR_EINVAL;
	a->why[0] = '\0';
	before = a->st;
	memcpy(a->ret0, a->ret, a->n * sizeof(double));
	memcpy(a->dmg0, a->dmg, a->n * sizeof(double));
	/* the first step of the stage sees the last stage's dp */
	sp1 = fmax(0, st->stress - st->p_out - 0.5 * before.dp);
	dp = before.dp;
	for (int it = 0; it < FIX_ITER; it++) {
		a->st = before;
		memcpy(a->ret, a->ret0, a->n * sizeof(double));
		memcpy(a->dmg, a->dmg0, a->n * sizeof(double));
		sp = fmax(0, st->stress - st->p_out - 0.5 * dp);
		a->st.max_s = fmax(before.max_s, fmax(sp1, sp));
		mech(a, sp, before.d_e, st->hold);
		/* a load past the jack's can crush the pack (cell.c's refusal) */
		if (!(o->width > 0)) {
			snprintf(a->why, sizeof(a->why), "out of range: width = %.4g mm: "
				 "the pack is crushed to zero width at s' = %.4g MPa (strain "
				 "%.3g, embedment %.4g mm per face of w0 = %.4g mm; expected a "
				 "width > 0)", o->width * 1e3, sp / 1e6, o->strain,
				 a->st.d_e * 1e3, s->pack_width * 1e3);
			a->st = before;
			memcpy(a->ret, a->ret0, a->n * sizeof(double));
			memcpy(a->dmg, a->dmg0, a->n * sizeof(double));
			*o = obs0;
			return FR_ERANGE;
		}
		dmg = fines(a, st, mu, m_fines);
		if (st->flow == 0)
			for (size_t i = 0; i < a->n; i++)
				dmg += a->dmg[i];
		area = s->width * o->width;
		o->viscosity = mu;
		if (st->flow > 0) {
			double u = st->flow / area;

			o->dp = mu * u * (s->length + dmg / area) / o->k_clean
				+ mu * u * a->lw.r_cake * a->st.m_dep / area;
			o->conductivity = mu * st->flow * s->length / (s->width * o->dp);
			o->k_eff = o->conductivity / o->width;
		} else
			o->dp = o->conductivity = o->k_eff = 0;
		if (fabs(o->dp - dp) <= 1e-13 * o->dp)
			break;
		dp = o->dp;
	}
	a->st.dp = o->dp;
	o->front = front(a);
	o->m_in = a->st.m_in;
	o->m_deposit = a->st.m_dep;
	o->m_out = a->st.m_out;
	o->m_eroded = a->st.m_er;
	o->m_susp = 0;
	o->m_ret = 0;
	for (size_t i = 0; i < a->n; i++)
		o->m_ret += a->ret[i];
	o->damage = dmg;
	return 0;
}

int
analytic_stage(struct analytic *a, const struct scene_stage *st)
{
	if (a == NULL || st == NULL || !(st->hold > 0) || !(st->flow >= 0))
		return FR_EINVAL;
	return solve(a, st, st->flow * scene_fines_conc(&a->sc, st->fines)
		     * st->injection);
}

int
analytic_step(struct analytic *a, const struct cell_load *ld, double dt)
{
	struct scene_stage st;

	if (a == NULL || ld == NULL || !(dt > 0) || !isfinite(dt)
	    || !isfinite(ld->stress) || !isfinite(ld->p_out) || !isfinite(ld->temp)
	    || !(ld->flow >= 0) || !isfinite(ld->flow) || !(ld->c_in >= 0)
	    || !isfinite(ld->c_in))
		return FR_EINVAL;
	/* A stage of dt at the load, the fines arriving throughout; the
	 * scene's [fluid] law gives the viscosity, as it does the cell's. */
	memset(&st, 0, sizeof(st));
	st.stress = ld->stress;
	st.hold = dt;
	st.flow = ld->flow;
	st.injection = dt;
	st.temp = ld->temp;
	st.p_out = ld->p_out;
	return solve(a, &st, ld->flow * ld->c_in * dt);
}

const char *
analytic_why(const struct analytic *a)
{
	return a != NULL ? a->why : "";
}

void
analytic_observe(const struct analytic *a, struct cell_obs *o)
{
	if (a != NULL && o != NULL)
		*o = a->obs;
}

size_t
analytic_profile(const struct analytic *a, double *x, double *sigma, size_t n)
{
	double vol;

	if (a == NULL)
		return 0;
	vol = a->sc.width * a->obs.width * a->dx;
	for (size_t i = 0; i < n && i < a->n; i++) {
		if (x != NULL)
			x[i] = a->dx * ((double)i + 0.5);
		if (sigma != NULL)
			sigma[i] = a->ret[i] / vol;
	}
	return a->n;
}
