/* plan.c -- the planner's module table and the run of a schedule. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "plan.h"
#include "analytic.h"
#include "fluid.h"
#include "err.h"
#include "dem_cell.h"
#include "cfd.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif
#define RE_TURB 2000.0          /* channel Reynolds number (eq. 7, L of eq. 8) */
#define MARCH_STEP 1.0          /* s, the continuum's outer step while fines move */
#define SETTLED 10.0            /* holds of this many embedment times settle it (e^-10) */
#define LAG_STEP 1e-3           /* s, the short steps that close a stage */
#define BRIDGE_OFF 1e-3         /* B - 1 below this: bridging changes lambda by < 0.1 % */
#define FORCE_PEAK 4.0          /* the largest grain-slab force over the mean one (the
				 * dem tier's reports: the largest contact force is 3 to
				 * 4 times the mean) */
#define PERM_TOL 0.01           /* the fluid grid's default resolve_tol (cfd.h), which
				 * the cfd-dem tier keeps */
#define ELASTIC_MARGIN 0.5      /* elastic slabs when the largest contact pressure is
				 * below this share of the hardness */

static double stage_mu(const struct scene *s, const struct scene_stage *st);

static void
note(struct plan_note *w, const char *fmt, double a, double b)
{
	snprintf(w->why, sizeof(w->why), fmt, a, b);
}

/* The fastest superficial velocity stage i can reach: its flow through the
 * thinnest pack the stresses so far can make (all strain plastic, the
 * embedment settled at the largest stress). */
static double
u_bound(const struct scene *s, int i)
{
	double smax = 0, w;

	for (int j = 0; j <= i; j++)
		smax = fmax(smax, s->sched.st[j].stress);
	w = s->pack_width * (1.0 - law_pack_strain(s, smax))
		- 2.0 * law_embedment(s, smax);
	return s->sched.st[i].flow / (s->width * w);
}

static bool
need_transport(const struct scene *s, struct plan_note *w)
{
	double fmax = 0;

	for (int i = 0; i < s->sched.n; i++)
		fmax = fmax > s->sched.st[i].fines ? fmax : s->sched.st[i].fines;
	if (fmax > 0) {
		note(w, "fines injected (up to %.3g %%)", 100 * fmax, 0);
		return true;
	}
	for (int i = 0; i < s->sched.n; i++)
		if (law_erosion(s, u_bound(s, i)) > 0) {
			note(w, "no fines injected, but the slab faces may erode "
			     "(stage %.0f)", i + 1, 0);
			return true;
		}
	note(w, "no fines: no transport", 0, 0);
	return false;
}

static bool
need_erosion(const struct scene *s, struct plan_note *w)
{
	double u = 0;

	if (!(s->er_mass > 0)) {
		note(w, "consolidated faces (erosion_mass 0): no erosion", 0, 0);
		return false;
	}
	for (int i = 0; i < s->sched.n; i++)
		u = fmax(u, u_bound(s, i));
	if (u <= s->er_velocity) {
		note(w, "flow too slow to scour the faces (u <= %.3g m/s < %.3g m/s)",
		     u, s->er_velocity);
		return false;
	}
	note(w, "u up to %.3g m/s above the critical %.3g m/s", u, s->er_velocity);
	return true;
}

static bool
need_bridging(const struct scene *s, struct plan_note *w)
{
	struct law l;
	double ratio = s->d_f / (s->throat_factor * s->d50);

	law_init(&l, s);
	if (l.bridge - 1.0 < BRIDGE_OFF) {
		note(w, "d_f/d_t = %.3g well below %.3g: no bridging", ratio,
		     s->bridge_ratio);
		return false;
	}
	note(w, "d_f/d_t = %.3g near or above %.3g: bridging", ratio, s->bridge_ratio);
	return true;
}

static bool
need_embedment(const struct scene *s, struct plan_note *w)
{
	if (s->emb_law == SCENE_EMB_HERTZ) {
		/* a finite hardness always dents above its onset */
		note(w, "hertz-plastic faces: dents above %.3g MPa, %.3g mm per face at 35 MPa",
		     law_embedment_onset(s) / (1.0 + s->emb_spread) / 1e6,
		     law_embedment(s, 35e6) * 1e3);
		return true;
	}
	if (!(s->emb_ref > 0)) {
		note(w, "rigid rock (embedment_ref 0): no embedment", 0, 0);
		return false;
	}
	note(w, "soft rock: %.3g mm per face at %.3g MPa", law_embedment(s,
	     s->emb_stress_ref) * 1e3, s->emb_stress_ref / 1e6);
	return true;
}

static bool
need_history(const struct scene *s, struct plan_note *w)
{
	for (int i = 1; i < s->sched.n; i++)
		if (s->sched.st[i].stress != s->sched.st[0].stress) {
			note(w, "stress changes (%.3g to %.3g MPa): history tracked",
			     s->sched.st[0].stress / 1e6, s->sched.st[i].stress / 1e6);
			return true;
		}
	if (s->sched.st[0].hold < SETTLED * s->emb_time) {
		note(w, "constant stress, but the first hold (%.3g s) is too short "
		     "to settle the embedment (time %.3g s): history tracked",
		     s->sched.st[0].hold, s->emb_time);
		return true;
	}
	note(w, "constant stress (%.3g MPa): the pack is settled once and frozen",
	     s->sched.st[0].stress / 1e6, 0);
	return false;
}

static bool
need_heat(const struct scene *s, struct plan_note *w)
{
	for (int i = 1; i < s->sched.n; i++)
		if (s->sched.st[i].temp != s->sched.st[0].temp) {
			note(w, "temperature changes (%.4g to %.4g K): viscosity per stage",
			     s->sched.st[0].temp, s->sched.st[i].temp);
			return true;
		}
	note(w, "isothermal (%.4g K): no heat, viscosity evaluated once",
	     s->sched.st[0].temp, 0);
	return false;
}

static bool
need_keps(const struct scene *s, struct plan_note *w)
{
	double re = 0;

	for (int i = 0; i < s->sched.n; i++) {
		const struct scene_stage *st = &s->sched.st[i];
		double wd = s->pack_width, h = s->width, lc = wd * h / (2 * (wd + h));
		double mu = st->visc_mode == 2 ? st->viscosity
			: (st->visc_mode == 1 || s->visc_auto)
			? fluid_brine_viscosity(st->temp, s->salinity) : s->viscosity;
		double r = s->rho_f * (st->flow / (wd * h)) * lc / mu;

		re = fmax(re, r);
	}
	if (re < RE_TURB) {
		note(w, "laminar (Re <= %.3g < %.0f, eqs. 7-8): no k-eps", re, RE_TURB);
		return false;
	}
	note(w, "Re up to %.3g >= %.0f: k-eps needed (cfd-dem tier only)", re, RE_TURB);
	return true;
}

static bool
need_march(const struct scene *s, struct plan_note *w)
{
	(void)s;
	note(w, "converged: once the fines have passed, the rest of each hold "
	     "is one exact step", 0, 0);
	return false;
}

/* The largest effective stress of the schedule, Pa. */
static double
sigma_max(const struct scene *s)
{
	double m = 0;

	for (int i = 0; i < s->sched.n; i++)
		m = fmax(m, s->sched.st[i].stress - s->sched.st[i].p_out);
	return m;
}

/* No grain's contact with a slab can reach the slab's hardness: the slabs
 * stay elastic, and plastic walls would do nothing but cost.  The contact
 * pressure is Hertz's mean, F / (pi a^2) with a = (3 F R / (4 E*))^(1/3),
 * for a grain of radius d50 / 2 bearing FORCE_PEAK times the mean force
 * s' d50^2 (one grain per d50^2 of the slab face) at the schedule's largest
 * s'; E* from both moduli.  When the rock is far stiffer than the
 * proppant, E* is the grain's: the grain gives, and the pressure stays
 * below a hard rock's hardness. */
static bool
need_plastic(const struct scene *s, struct plan_note *w)
{
	double h = s->hardness * s->ucs, nu2 = 1 - DEM_NU * DEM_NU;
	double es = 1.0 / (nu2 / s->modulus + nu2 / s->rock_modulus);
	double f = FORCE_PEAK * sigma_max(s) * s->d50 * s->d50, r = 0.5 * s->d50;
	double a = cbrt(3 * f * r / (4 * es)), pc = f > 0 ? f / (M_PI * a * a) : 0;

	if (!(h > 0)) {
		note(w, "no slab hardness: elastic slabs", 0, 0);
		return false;
	}
	if (pc < ELASTIC_MARGIN * h) {
		snprintf(w->why, sizeof(w->why), "rock %.3g times stiffer than the proppant: "
			 "contact pressure up to %.3g MPa, below half the slab hardness %.4g "
			 "MPa: elastic slabs, no plastic walls", s->rock_modulus / s->modulus,
			 pc / 1e6, h / 1e6);
		return false;
	}
	note(w, "contact pressure up to %.3g MPa against the slab hardness %.4g MPa: "
	     "plastic walls", pc / 1e6, h / 1e6);
	return true;
}

static bool
fines_injected(const struct scene *s)
{
	for (int i = 0; i < s->sched.n; i++)
		if (s->sched.st[i].fines > 0 && s->sched.st[i].injection > 0
		    && s->sched.st[i].flow > 0)
			return true;
	return false;
}

static bool
need_resolve(const struct scene *s, struct plan_note *w)
{
	if (!fines_injected(s)) {
		note(w, "no fines: the permeability changes only with a settling, and the "
		     "flow is solved once per settling", 0, 0);
		return false;
	}
	note(w, "deposits lower the permeability: the flow is re-solved only when a "
	     "cell's permeability moves by more than %.3g %%", 100 * PERM_TOL, 0);
	return false;
}

/* Time with nothing suspended: a stage with no injection, or its hold
 * after the injection (once the fines have passed). */
static bool
need_idle(const struct scene *s, struct plan_note *w)
{
	double idle = 0, total = 0;

	for (int i = 0; i < s->sched.n; i++) {
		const struct scene_stage *st = &s->sched.st[i];
		double inj = st->fines > 0 && st->flow > 0 ? fmin(st->injection, st->hold) : 0;

		total += st->hold;
		idle += st->hold - inj;
	}
	if (!(idle > 0)) {
		note(w, "fines arrive throughout every hold: parcel work at every step", 0, 0);
		return true;
	}
	note(w, "up to %.4g s of %.4g s with no fines arriving: no parcel work once none "
	     "are suspended", idle, total);
	return false;
}

/* The pore Reynolds number rho d50 U / mu at the cell's superficial
 * velocity U = Q / (W w) (the tier's own planner, cfd_plan, decides from
 * the settled pack; this is the scene's estimate). */
static bool
need_darcy(const struct scene *s, struct plan_note *w)
{
	double re = 0;

	for (int i = 0; i < s->sched.n; i++) {
		const struct scene_stage *st = &s->sched.st[i];

		re = fmax(re, s->rho_f * s->d50 * st->flow / (s->width * s->pack_width)
			  / stage_mu(s, st));
	}
	if (re < CFD_RE_DARCY) {
		note(w, "pore Re <= %.3g < %.3g: the steady Darcy-Brinkman solve, no "
		     "inertial term", re, CFD_RE_DARCY);
		return false;
	}
	note(w, "pore Re up to %.3g >= %.3g: the Forchheimer term, by Picard iteration",
	     re, CFD_RE_DARCY);
	return true;
}

static bool
need_rve(const struct scene *s, struct plan_note *w)
{
	struct dem_cell_spec spec;
	struct dem_domain d, whole;
	char err[FR_ERRLEN], why[8];

	if (s->grains_domain == SCENE_DOMAIN_CELL) {
		note(w, "the scene asks for the whole cell ([grains] domain = cell)", 0, 0);
		return true;
	}
	if (sim_tier_dem_spec(s, &spec, why, sizeof(why), err, sizeof(err)) < 0
	    || dem_cell_domain(s->grains_domain == SCENE_DOMAIN_RVE ? "rve" : NULL,
			       s->grains_rve, &spec, &d, err, sizeof(err)) < 0
	    || dem_cell_domain("cell", s->grains_rve, &spec, &whole, err, sizeof(err)) < 0) {
		snprintf(w->why, sizeof(w->why), "domain refused: %.170s", err);
		return true;
	}
	if (d.kind != DEM_DOMAIN_RVE) {
		note(w, "the whole cell is small (%.0f grains): no RVE", whole.grains, 0);
		return true;
	}
	snprintf(w->why, sizeof(w->why), "a representative volume of %.0f grains tiled %.4g "
		 "times over the cell (the whole cell: %.0f grains)", d.grains, d.tiles,
		 whole.grains);
	return false;
}

const struct plan_module_ops plan_modules[PM_COUNT] = {
	[PM_TRANSPORT] = { "fines.transport", PH_SOURCE | PH_TRANSPORT, 1e-12, need_transport,
			   PW_MODEL, 0 },
	[PM_EROSION] = { "fines.erosion", PH_SOURCE, 1e-12, need_erosion, PW_MODEL, 0 },
	[PM_BRIDGING] = { "fines.bridging", PH_TRANSPORT, 2e-3, need_bridging, PW_MODEL, 0 },
	[PM_EMBEDMENT] = { "mech.embedment", PH_MECH, 1e-12, need_embedment, PW_MODEL, 0 },
	[PM_HISTORY] = { "mech.history", PH_MECH, 1e-2, need_history, PW_MODEL,
			 SIM_RULE_FREEZE },
	[PM_HEAT] = { "fluid.heat", PH_FLOW, 1e-12, need_heat, PW_MODEL, 0 },
	[PM_KEPS] = { "flow.k-eps", PH_FLOW, 0, need_keps, PW_EVERY, 0 },
	[PM_MARCH] = { "run.march", PH_END_OF_STEP, 1e-9, need_march, PW_MODEL,
		       SIM_RULE_STEADY },
	[PM_PLASTIC] = { "grains.plastic", PH_MECH, 1e-3, need_plastic, 0, SIM_RULE_ELASTIC },
	[PM_RESOLVE] = { "flow.resolve", PH_FLOW, 2e-2, need_resolve, 0, SIM_RULE_RESOLVE },
	[PM_IDLE] = { "fines.idle", PH_TRANSPORT, 1e-12, need_idle, 0, SIM_RULE_IDLE },
	[PM_DARCY] = { "flow.darcy", PH_FLOW, 1e-2, need_darcy, 0, SIM_RULE_DARCY },
	[PM_RVE] = { "grains.rve", PH_MECH, 0.1, need_rve, 0, SIM_RULE_RVE },
};

bool
plan_applies(int m, const struct sim_tier_ops *tier)
{
	const struct plan_module_ops *r = &plan_modules[m];

	return (r->where & PW_EVERY) || ((r->where & PW_MODEL) && tier->rules == 0)
	       || (r->rule & tier->rules);
}

/* "a, b, c": the rows that apply to tier (NULL: all rows). */
static void
row_names(const struct sim_tier_ops *tier, char *buf, size_t n)
{
	size_t len = 0;

	buf[0] = '\0';
	for (int i = 0; i < PM_COUNT; i++)
		if (tier == NULL || plan_applies(i, tier)) {
			snprintf(buf + len, n - len, "%s%s", len ? ", " : "", plan_modules[i].name);
			len = strlen(buf);
		}
}

int
plan_no_skip(struct plan *p, const char *name, const struct sim_tier_ops *tier, char *err,
	     size_t errlen)
{
	char names[600];

	for (int i = 0; i < PM_COUNT; i++) {
		if (strcmp(plan_modules[i].name, name) != 0)
			continue;
		if (!plan_applies(i, tier)) {
			row_names(tier, names, sizeof(names));
			snprintf(err, errlen, "rule '%s' is not the %s tier's (its rules: %s)",
				 name, tier->name, names);
			return FR_EINVAL;
		}
		p->force[i] = true;
		return 0;
	}
	row_names(NULL, names, sizeof(names));
	snprintf(err, errlen, "no rule '%s' (rules: %s)", name, names);
	return FR_ENOTFOUND;
}

void
plan_make(struct plan *p, const struct scene *s)
{
	memset(p, 0, sizeof(*p));
	for (int i = 0; i < PM_COUNT; i++)
		p->need[i] = plan_modules[i].needed(s, &p->note[i]);
	{
		/* the dem tier's domain choice, printed for that tier only */
		struct dem_cell_spec spec;
		char err[FR_ERRLEN];

		if (sim_tier_dem_spec(s, &spec, p->dem_domain, sizeof(p->dem_domain), err,
				      sizeof(err)) < 0)
			snprintf(p->dem_domain, sizeof(p->dem_domain), "domain refused: %.380s", err);
	}
}

/* "mech+flow": the phases of a step a module joins. */
static void
phase_names(unsigned ph, char *buf, size_t n)
{
	static const char *const names[] = { "mech", "source", "transport", "flow", "end" };
	size_t len = 0;

	buf[0] = '\0';
	for (unsigned i = 0; i < 5; i++)
		if (ph & (1u << i) && len + 1 < n) {
			snprintf(buf + len, n - len, "%s%s", len ? "+" : "", names[i]);
			len = strlen(buf);
		}
}

/* "dem, cfd-dem": the registered tiers row m applies to. */
static void
tier_names(int m, char *buf, size_t n)
{
	size_t len = 0;

	buf[0] = '\0';
	for (size_t k = 0; k < sim_tier_count(); k++)
		if (plan_applies(m, sim_tier_at(k))) {
			snprintf(buf + len, n - len, "%s%s", len ? ", " : "", sim_tier_at(k)->name);
			len = strlen(buf);
		}
}

void
plan_print(const struct plan *p, const struct sim_tier_ops *tier, FILE *f)
{
	char ph[64], tiers[128];

	fprintf(f, "plan (%s tier):\n", tier->name);
	for (int i = 0; i < PM_COUNT; i++) {
		if (!plan_applies(i, tier))
			continue;
		phase_names(plan_modules[i].phases, ph, sizeof(ph));
		tier_names(i, tiers, sizeof(tiers));
		fprintf(f, "  %-16s %-5s %-16s %s%s%s [tol %.2g; %s]\n", plan_modules[i].name,
			p->need[i] || p->force[i] ? "run" : "skip", ph, p->note[i].why,
			p->force[i] && !p->need[i] ? " -- forced on (--no-skip)" : "",
			i == PM_KEPS && p->need[i] && !tier->turbulence
			? " -- NOT AVAILABLE at this tier: results ignore turbulence" : "",
			plan_modules[i].tol, tiers);
	}
	if (strcmp(tier->name, "dem") == 0)
		fprintf(f, "  grains: %s\n", p->dem_domain);
}

/* The scene as the plan runs it at tier: skipped modules switched off. */
static void
planned_scene(struct scene *r, const struct scene *s, const struct plan *p,
	      const struct sim_tier_ops *tier)
{
	*r = *s;
	if (!p->need[PM_EROSION] && !p->force[PM_EROSION])
		r->er_mass = 0;
	if (!p->need[PM_BRIDGING] && !p->force[PM_BRIDGING])
		r->bridge_gain = 0;
	if (!p->need[PM_EMBEDMENT] && !p->force[PM_EMBEDMENT]) {
		r->emb_ref = 0;
		r->emb_law = SCENE_EMB_PAPER;
	}
	/* the grain tiers' rules fixed when they build their model, for the
	 * tiers that honour them only: a hardness of 0 (elastic slabs) is the
	 * grain tiers' reading, and no valid scene of the others' */
	if (plan_applies(PM_PLASTIC, tier) && !p->need[PM_PLASTIC] && !p->force[PM_PLASTIC])
		r->hardness = 0;
	if (plan_applies(PM_RVE, tier) && p->force[PM_RVE])
		r->grains_domain = SCENE_DOMAIN_CELL;
}

/* The rules forced on that the tier decides as it runs (tier.h). */
static unsigned
full_rules(const struct plan *p)
{
	unsigned full = 0;

	for (int i = 0; i < PM_COUNT; i++)
		if (p->force[i])
			full |= plan_modules[i].rule;
	return full;
}

static double
stage_mu(const struct scene *s, const struct scene_stage *st)
{
	if (st->visc_mode == 2)
		return st->viscosity;
	if (st->visc_mode == 1 || s->visc_auto)
		return fluid_brine_viscosity(st->temp, s->salinity);
	return s->viscosity;
}

/* One stage: begun by the tier, which may solve it whole; otherwise
 * marched.  Returns 0 or an error. */
static int
run_stage(struct sim_tier *model, const struct scene *s, const struct plan *p,
	  const struct scene_stage *st, int first, double mu_once, double *steps)
{
	struct cell_load ld = { st->stress, st->p_out, st->flow, st->temp, 0 };
	bool on = p->need[PM_TRANSPORT] || p->force[PM_TRANSPORT];
	double t = 0;
	struct sim_stage sg = {
		.st = st,
		.mu = p->need[PM_HEAT] || p->force[PM_HEAT] || st->visc_mode == 2
			? stage_mu(s, st) : mu_once,
		.settle = first && !p->need[PM_HISTORY] && !p->force[PM_HISTORY],
		.full = full_rules(p),
	};
	int rc;

	if ((rc = sim_tier_begin(model, &sg)) != SIM_STAGE_MARCH)
		return rc < 0 ? rc : 0;         /* solved whole, or refused */
	if (st->injection > 0 && st->fines > 0) {
		ld.c_in = scene_fines_conc(s, st->fines);
		if ((rc = sim_tier_step(model, &ld, st->injection)) < 0)
			return rc;
		t = st->injection;
		++*steps;
	}
	ld.c_in = p->force[PM_TRANSPORT] && !p->need[PM_TRANSPORT] ? 1e-300 : 0;
	while (t < st->hold) {
		double h = fmin(MARCH_STEP, st->hold - t);

		if ((!on || sim_tier_idle(model)) && !p->need[PM_MARCH] && !p->force[PM_MARCH]
		    && st->hold - t > 4 * LAG_STEP)
			/* the rest in one exact step, less a few short ones that
			 * let s' = s - p_out - dp/2 catch up with its own dp */
			h = st->hold - t - 3 * LAG_STEP;
		else if (st->hold - t <= 4 * LAG_STEP)
			h = fmin(LAG_STEP, st->hold - t);
		if ((rc = sim_tier_step(model, &ld, h)) < 0)
			return rc;
		t += h;
		++*steps;
	}
	return 0;
}

/* The pore pressure at the inlet, the back pressure plus dp, above the
 * closure stress: the fluid, not the pack, would hold the slabs apart
 * (the pistons lift), so no answer of any tier means anything.  Checked at
 * the end of each stage, where dp is largest (damage only grows within a
 * stage), and before any tier is made with dp = 0: a back pressure alone
 * above the closure lifts the pistons at any dp, and a grain tier would
 * settle its pack first for nothing.  Tier-independent, so it is here and
 * not in each tier. */
static int
lifted(const struct scene_stage *st, double dp, int i, char *err, size_t errlen)
{
	if (!(st->flow > 0) || !(st->p_out + dp > st->stress))
		return 0;
	if (dp > 0)
		snprintf(err, errlen, "out of range: dp = %.4g MPa at stage %d: with the back "
			 "pressure %.4g MPa it is above the closure stress %.4g MPa (the fluid "
			 "would lift the pistons; expected p_out + dp <= stress: lower the flow "
			 "or the viscosity)", dp / 1e6, i + 1, st->p_out / 1e6, st->stress / 1e6);
	else
		snprintf(err, errlen, "out of range: dp = 0 MPa or more at stage %d: the back "
			 "pressure %.4g MPa alone is above the closure stress %.4g MPa "
			 "(the fluid would lift the pistons; expected p_out + dp <= "
			 "stress: raise the stress or lower the back pressure)", i + 1,
			 st->p_out / 1e6, st->stress / 1e6);
	return FR_ERANGE;
}

static void
summarize(struct plan_stage *r, const double *sig, size_t n, double dx)
{
	double sum = 0;

	r->sigma_max = 0;
	r->x_sigma_max = 0;
	for (size_t i = 0; i < n; i++) {
		sum += sig[i];
		if (sig[i] > r->sigma_max) {
			r->sigma_max = sig[i];
			r->x_sigma_max = dx * ((double)i + 0.5);
		}
	}
	r->sigma_mean = n ? sum / (double)n : 0;
	/* A clean pack (no damage in it, no cake at its inlet) has lost
	 * exactly 0, not the round-off of k_eff / k_clean (-2.2e-14).  Damage
	 * and cake only lower k, so a negative loss is round-off too. */
	r->loss = (r->obs.damage > 0 || r->obs.m_deposit > 0) && r->obs.k_clean > 0 &&
		  r->obs.k_eff > 0 ? fmax(0.0, 1.0 - r->obs.k_eff / r->obs.k_clean) : 0;
}

int
plan_run(const struct scene *s0, const struct plan *p,
	 const struct sim_tier_ops *tier, struct plan_stage *out,
	 double *profile, char *err, size_t errlen)
{
	struct scene s;
	struct sim_tier *model = NULL;
	double *sig = NULL, mu_once;
	int rc;

	planned_scene(&s, s0, p, tier);
	/* a back pressure alone above a stage's closure (lifted at dp = 0):
	 * refused before a tier is made, which on the grain tiers means a
	 * settled pack (32 CPU-s for 1.5 mm grains on the dem tier) */
	for (int i = 0; i < s.sched.n; i++)
		if ((rc = lifted(&s.sched.st[i], 0.0, i, err, errlen)) < 0)
			return rc;
	sig = calloc((size_t)s.cells, sizeof(double));
	if (sig == NULL)
		return FR_ENOMEM;
	rc = sim_tier_new(&model, tier, &s, err, errlen);
	if (rc < 0)
		goto out;
	{
		struct scene_stage st0 = s.sched.st[0];

		if (st0.visc_mode == 2)
			st0.visc_mode = 0;
		mu_once = stage_mu(&s, &st0);
	}
	for (int i = 0; i < s.sched.n; i++) {
		struct plan_stage *r = &out[i];

		struct sim_tally t0, t1;

		memset(r, 0, sizeof(*r));
		sim_tier_tally(model, &t0);
		rc = run_stage(model, &s, p, &s.sched.st[i], i == 0, mu_once,
			       &r->steps);
		sim_tier_tally(model, &t1);
		sim_tally_since(&r->tally, &t1, &t0);
		sim_tier_observe(model, &r->obs);
		sim_tier_profile(model, NULL, sig, (size_t)s.cells);
		if (rc < 0) {
			const char *why = sim_tier_why(model);

			snprintf(err, errlen, "%s: stage %d: the model refused the "
				 "load (%s)%s%s", s.path[0] ? s.path : "scene", i + 1,
				 fr_strerror(rc), why[0] ? ": " : "", why);
			goto out;
		}
		if ((rc = lifted(&s.sched.st[i], r->obs.dp, i, err, errlen)) < 0)
			goto out;
		summarize(r, sig, (size_t)s.cells, s.length / s.cells);
		if (profile != NULL && i == s.sched.n - 1)
			memcpy(profile, sig, (size_t)s.cells * sizeof(double));
	}
out:
	sim_tier_free(model);
	free(sig);
	return rc;
}
