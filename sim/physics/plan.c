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

#define RE_TURB 2000.0          /* channel Reynolds number (eq. 7, L of eq. 8) */
#define MARCH_STEP 1.0          /* s, the continuum's outer step while fines move */
#define SETTLED 10.0            /* holds of this many embedment times settle it (e^-10) */
#define LAG_STEP 1e-3           /* s, the short steps that close a stage */
#define BRIDGE_OFF 1e-3         /* B - 1 below this: bridging changes lambda by < 0.1 % */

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
	w = s->pack_width * (1.0 - smax / s->pack_modulus)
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

const struct plan_module_ops plan_modules[PM_COUNT] = {
	[PM_TRANSPORT] = { "fines.transport", PH_SOURCE | PH_TRANSPORT, 1e-12, need_transport },
	[PM_EROSION] = { "fines.erosion", PH_SOURCE, 1e-12, need_erosion },
	[PM_BRIDGING] = { "fines.bridging", PH_TRANSPORT, 2e-3, need_bridging },
	[PM_EMBEDMENT] = { "mech.embedment", PH_MECH, 1e-12, need_embedment },
	[PM_HISTORY] = { "mech.history", PH_MECH, 1e-2, need_history },
	[PM_HEAT] = { "fluid.heat", PH_FLOW, 1e-12, need_heat },
	[PM_KEPS] = { "flow.k-eps", PH_FLOW, 0, need_keps },
	[PM_MARCH] = { "run.march", PH_END_OF_STEP, 1e-9, need_march },
};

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

void
plan_print(const struct plan *p, const struct sim_tier_ops *tier, FILE *f)
{
	char ph[64];

	fprintf(f, "plan (%s tier):\n", tier->name);
	for (int i = 0; i < PM_COUNT; i++) {
		phase_names(plan_modules[i].phases, ph, sizeof(ph));
		fprintf(f, "  %-16s %-5s %-16s %s%s\n", plan_modules[i].name,
			p->need[i] || p->force[i] ? "run" : "skip", ph, p->note[i].why,
			i == PM_KEPS && p->need[i] && !tier->turbulence
			? " -- NOT AVAILABLE at this tier: results ignore turbulence" : "");
	}
	if (strcmp(tier->name, "dem") == 0)
		fprintf(f, "  grains: %s\n", p->dem_domain);
}

/* The scene as the plan runs it: skipped modules switched off. */
static void
planned_scene(struct scene *r, const struct scene *s, const struct plan *p)
{
	*r = *s;
	if (!p->need[PM_EROSION] && !p->force[PM_EROSION])
		r->er_mass = 0;
	if (!p->need[PM_BRIDGING] && !p->force[PM_BRIDGING])
		r->bridge_gain = 0;
	if (!p->need[PM_EMBEDMENT] && !p->force[PM_EMBEDMENT])
		r->emb_ref = 0;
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
 * stage).  Tier-independent, so it is here and not in each tier. */
static int
lifted(const struct scene_stage *st, const struct cell_obs *o, int i, char *err,
       size_t errlen)
{
	if (!(st->flow > 0) || !(st->p_out + o->dp > st->stress))
		return 0;
	snprintf(err, errlen, "out of range: dp = %.4g MPa at stage %d: with the back "
		 "pressure %.4g MPa it is above the closure stress %.4g MPa (the fluid "
		 "would lift the pistons; expected p_out + dp <= stress: lower the flow "
		 "or the viscosity)", o->dp / 1e6, i + 1, st->p_out / 1e6, st->stress / 1e6);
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

	planned_scene(&s, s0, p);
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

		memset(r, 0, sizeof(*r));
		rc = run_stage(model, &s, p, &s.sched.st[i], i == 0, mu_once,
			       &r->steps);
		sim_tier_observe(model, &r->obs);
		sim_tier_account(model, &r->acct);
		sim_tier_profile(model, NULL, sig, (size_t)s.cells);
		if (rc < 0) {
			const char *why = sim_tier_why(model);

			snprintf(err, errlen, "%s: stage %d: the model refused the "
				 "load (%s)%s%s", s.path[0] ? s.path : "scene", i + 1,
				 fr_strerror(rc), why[0] ? ": " : "", why);
			goto out;
		}
		if ((rc = lifted(&s.sched.st[i], &r->obs, i, err, errlen)) < 0)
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
