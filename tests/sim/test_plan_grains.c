/* test_plan_grains.c -- the planner's rules on the grain tiers (plan.h):
 * for each rule, a small scene where it fires, and
 *   - the answer with the skip agrees with the answer forced in full
 *     (`fracsim run --no-skip RULE`, plan.force) within the tolerance
 *     the rule's row states (kw, dp, width, embedment, retained fines,
 *     the front; each stage), and
 *   - the skip saved work, counted by the tier (struct sim_tally: DEM
 *     steps or grain-steps, flow solves or CG iterations, parcel
 *     sub-steps, marched steps), never timed.
 * The scenes are the paper's cell with a 5 d50 RVE of 20/40 (about 200
 * grains) and holds of seconds, so each run takes a second or so; the
 * RVE rule compares against a whole cell of 10 x 10 mm (some 1700 grains).
 * The rules' cases are rows of one table (rule_cases), run by one runner,
 * each a cmocka test of its own name.  The pack cache goes to a private
 * directory ($XDG_CACHE_HOME, tc_packcache.h). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>
#include "plan.h"
#include "tier.h"
#include "scene.h"
#include "err.h"
#include "tc.h"
#include "tc_packcache.h"
#include "tc_scene.h"

/* The observables compared at the rule's tolerance, stage by stage. */
enum {
	Q_KW = 1u << 0,
	Q_DP = 1u << 1,
	Q_WIDTH = 1u << 2,
	Q_EMBED = 1u << 3,
	Q_RET = 1u << 4,        /* retained fines */
	Q_FRONT = 1u << 5,      /* the front, to tol of the cell's length */
	Q_ALL = (1u << 6) - 1,
};

/* One rule's case: a small scene where the rule fires (the paper's cell,
 * a 5 d50 RVE, two stages at 15 MPa of `hold`, then the overrides kv as
 * triples), run at each tier with the skip and in full (--no-skip).  The
 * reason must hold `why`; the answers agree within `tol` (the rule's row
 * states the same) on the observables `q`; the count at `off` in struct
 * sim_tally (its words: `count`) is smaller with the skip.  `also`
 * (optional) asserts what else the case shows. */
struct rule_case {
	const char *name;               /* the cmocka test's (meson's argument) */
	enum plan_mod rule;
	const struct sim_tier_ops *tier[2];     /* run at each (NULL: no second) */
	const char *hold;
	const char *const *kv;
	const char *why;
	size_t off;
	const char *count;
	double tol;
	unsigned q;
	void (*also)(const struct scene *s, const struct plan_stage *skip,
		     const struct plan_stage *full);
};

static void
close_to(const char *rule, const char *what, int stage, double full, double skip, double tol)
{
	if (!(fabs(full - skip) <= tol * fabs(full) + 1e-300))
		fail_msg("%s: stage %d %s: %.15g in full vs %.15g skipped (tol %g)", rule, stage,
			 what, full, skip, tol);
}

static double
total(const struct plan_stage *r, int n, size_t off)
{
	double t = 0;

	for (int i = 0; i < n; i++)
		t += *(const double *)((const char *)&r[i].tally + off);
	return t;
}

/* The case c at tier on s: the rule fires (its reason holds c->why); the
 * run with its skip agrees with the run in full on c->q within c->tol,
 * then c->also, and the count at c->off is smaller with the skip. */
static void
rule_holds(const struct rule_case *c, const struct scene *s, const struct sim_tier_ops *tier)
{
	struct plan p;
	struct plan_stage a[SCENE_MAX_STAGES], b[SCENE_MAX_STAGES];
	enum plan_mod m = c->rule;
	const char *name = plan_modules[m].name;
	double tol = c->tol, ws, wf;
	char err[FR_ERRLEN] = "";

	/* the tolerance tested is the one the rule's row states */
	if (!(plan_modules[m].tol == tol))
		fail_msg("%s: its row states tol %g, the case %g", name, plan_modules[m].tol, tol);
	plan_make(&p, s);
	assert_true(plan_applies(m, tier));
	if (p.need[m])
		fail_msg("%s: not fired for the scene (%s)", name, p.note[m].why);
	if (strstr(p.note[m].why, c->why) == NULL)
		fail_msg("%s: reason '%s' lacks '%s'", name, p.note[m].why, c->why);
	if (plan_run(s, &p, tier, a, NULL, err, sizeof err) != 0)
		fail_msg("%s skipped: %s", name, err);
	assert_int_equal(plan_no_skip(&p, name, tier, err, sizeof err), 0);
	if (plan_run(s, &p, tier, b, NULL, err, sizeof err) != 0)
		fail_msg("%s in full: %s", name, err);
	for (int i = 0; i < s->sched.n; i++) {
		if (c->q & Q_KW)
			close_to(name, "kw", i + 1, b[i].obs.conductivity, a[i].obs.conductivity,
				 tol);
		if (c->q & Q_DP)
			close_to(name, "dp", i + 1, b[i].obs.dp, a[i].obs.dp, tol);
		if (c->q & Q_WIDTH)
			close_to(name, "width", i + 1, b[i].obs.width, a[i].obs.width, tol);
		if (c->q & Q_EMBED)
			close_to(name, "embed", i + 1, b[i].obs.embed, a[i].obs.embed, tol);
		if (c->q & Q_RET)
			close_to(name, "retained", i + 1, b[i].obs.m_ret, a[i].obs.m_ret, tol);
		if ((c->q & Q_FRONT) && !(fabs(b[i].obs.front - a[i].obs.front) <= tol * s->length))
			fail_msg("%s: stage %d front %.6g vs %.6g", name, i + 1, b[i].obs.front,
				 a[i].obs.front);
	}
	if (c->also != NULL)
		c->also(s, a, b);
	ws = total(a, s->sched.n, c->off);
	wf = total(b, s->sched.n, c->off);
	print_message("%s on %s: %s %.0f skipped, %.0f in full; kw %.6g vs %.6g um2.cm\n", name,
		      tier->name, c->count, ws, wf, a[s->sched.n - 1].obs.conductivity / 1e-14,
		      b[s->sched.n - 1].obs.conductivity / 1e-14);
	if (!(ws < wf))
		fail_msg("%s: no work saved: %s %.0f skipped, %.0f in full", name, c->count, ws,
			 wf);
}

/* The elastic slabs are the grain tiers' reading of the planned scene
 * (hardness 0): the continuum, which validates its scene, never sees it
 * (it refused "[rock] hardness = 0: must be > 0" before). */
static void
also_plastic(const struct scene *s, const struct plan_stage *skip,
	     const struct plan_stage *full)
{
	struct plan p;
	struct plan_stage r[SCENE_MAX_STAGES];
	char err[FR_ERRLEN] = "";

	(void)skip;
	(void)full;
	plan_make(&p, s);
	assert_false(p.need[PM_PLASTIC]);
	if (plan_run(s, &p, &sim_tier_continuum, r, NULL, err, sizeof err) != 0)
		fail_msg("the continuum on a hard-rock scene: %s", err);
}

/* The RVE stands for the pack away from the side walls (dem_cell.h), so
 * its tolerance holds for the mechanics it gives per area, the width and
 * the embedment per face.  The whole cell's kw is higher: along its side
 * walls lies a looser layer of about half a grain, which the RVE leaves
 * out by design (it is 1.8 % of the paper's cell face, 24 % of this
 * one's); asserted in that direction, the difference printed. */
static void
also_rve(const struct scene *s, const struct plan_stage *a, const struct plan_stage *b)
{
	(void)s;
	assert_true(b[0].obs.porosity > a[0].obs.porosity);
	assert_true(b[0].obs.conductivity > a[0].obs.conductivity);
	print_message("grains.rve on dem: grain-steps %.4g (RVE) against %.4g (whole cell); "
		      "width %.5g vs %.5g mm, embedment %.4g vs %.4g um, kw %.4g vs %.4g "
		      "um2.cm (porosity %.4f vs %.4f: the side-wall layer)\n",
		      a[0].tally.grain_steps, b[0].tally.grain_steps, a[0].obs.width * 1e3,
		      b[0].obs.width * 1e3, a[0].obs.embed * 1e6, b[0].obs.embed * 1e6,
		      a[0].obs.conductivity / 1e-14, b[0].obs.conductivity / 1e-14,
		      a[0].obs.porosity, b[0].obs.porosity);
}

/* A hard rock far stiffer than the proppant (a granite: UCS 200 MPa, E
 * 60 GPa). */
static const char *const kv_hard[] = { "rock", "ucs", "200 MPa", "rock", "modulus",
	"60 GPa", NULL };
/* Fines, 4 % for 0.2 s at 200 mL/min, one stage washed for its hold.  The
 * tier's own parcel count: at 1000 the parcels' front, whose paths follow
 * the two runs' slightly different flows, differed by 6.7 % of L (62.7
 * against 69.5 mm), past the rule's 2 %. */
static const char *const kv_fines[] = { "schedule", "fines", "4 %", "schedule",
	"injection", "0.2 s", "schedule", "stress", "15 MPa", NULL };
/* The same fines, then a second stage with none, on 1000 parcels: a
 * quarter of the tier's cost, the rules exact. */
static const char *const kv_fines_then_none[] = { "schedule", "fines", "4 %", "schedule",
	"injection", "0.2 s", "fines", "parcels", "1000", "stage 2", "fines", "0 %", NULL };
/* Pore Re far below 1: 1 then 0.5 mL/min. */
static const char *const kv_slow[] = { "schedule", "flow", "1 mL/min", "stage 2", "flow",
	"0.5 mL/min", NULL };
/* A 10 x 10 mm cell as a representative volume (some 1700 grains in full,
 * between steel side walls), one stage. */
static const char *const kv_small[] = { "cell", "length", "10 mm", "cell", "width", "10 mm",
	"grains", "domain", "rve", "schedule", "stress", "15 MPa", NULL };

#define W(f) offsetof(struct sim_tally, f)

static const struct rule_case rule_cases[] = {
	/* constant stress: the pack settled once and frozen; in full, the
	 * second stage settles again at the same stress */
	{ "test_freeze", PM_HISTORY, { &sim_tier_dem, &sim_tier_cfd_dem }, "1 h", NULL,
	  "settled once and frozen", W(dem_steps), "DEM steps", 1e-2, Q_ALL, NULL },
	/* no grain presses a slab past its hardness, so elastic slabs answer
	 * as the plastic ones do */
	{ "test_plastic", PM_PLASTIC, { &sim_tier_dem, NULL }, "1 h", kv_hard,
	  "no plastic walls", W(slab_contacts), "plastic slab contact-steps", 1e-3, Q_ALL,
	  also_plastic },
	/* the deposits lower the permeability, and the flow is re-solved only
	 * when a cell's moves by more than 1 %; in full, after every fines
	 * step */
	{ "test_resolve", PM_RESOLVE, { &sim_tier_cfd_dem, NULL }, "2 s", kv_fines,
	  "re-solved only when", W(flow_solves), "flow solves", 2e-2, Q_ALL, NULL },
	/* no parcel work once none are suspended; in full, the parcels are
	 * stepped through every hold */
	{ "test_idle", PM_IDLE, { &sim_tier_cfd_dem, NULL }, "5 s", kv_fines_then_none,
	  "no parcel work", W(parcel_steps), "parcel sub-steps", 1e-12, Q_ALL, NULL },
	/* once steady, the rest of a hold in one step; in full, marched at the
	 * fines' step */
	{ "test_steady", PM_MARCH, { &sim_tier_cfd_dem, NULL }, "5 s", kv_fines_then_none,
	  "one exact step", W(marched), "marched steps", 1e-9, Q_ALL, NULL },
	/* the steady Darcy solve, which any flow rescales exactly; in full,
	 * the Forchheimer term by Picard, solved again for the second flow */
	{ "test_darcy", PM_DARCY, { &sim_tier_cfd_dem, NULL }, "10 s", kv_slow,
	  "steady Darcy-Brinkman", W(flow_solves), "flow solves", 1e-2, Q_ALL, NULL },
	/* a representative volume tiled over the cell, against the whole cell */
	{ "test_rve", PM_RVE, { &sim_tier_dem, NULL }, "1 h", kv_small,
	  "representative volume", W(grain_steps), "grain-steps", 0.1, Q_WIDTH | Q_EMBED,
	  also_rve },
};
#define N_RULE_CASES (sizeof(rule_cases) / sizeof(rule_cases[0]))

/* The paper's cell, a 5 d50 RVE, two stages at 15 MPa of `hold`, and the
 * overrides in kv. */
static void
grain_scene(struct scene *s, const char *hold, const char *const *kv)
{
	static const char *const base[] = { "grains", "rve", "5",
		"schedule", "stress", "15 MPa, 15 MPa", NULL };
	char err[FR_ERRLEN] = "";

	tc_scene(s, "etc/scenes/paper.ini", base, 0);
	assert_int_equal(scene_set(s, "schedule", "hold", hold, err, sizeof err), 0);
	for (int i = 0; kv != NULL && kv[i] != NULL; i += 3)
		if (scene_set(s, kv[i], kv[i + 1], kv[i + 2], err, sizeof err) != 0)
			fail_msg("%s", err);
	if (scene_validate(s, err, sizeof err) != 0)
		fail_msg("%s", err);
}

/* The runner: the case in *state at each of its tiers. */
static void
run_rule_case(void **state)
{
	const struct rule_case *c = *state;
	struct scene s;

	grain_scene(&s, c->hold, c->kv);
	for (int t = 0; t < 2 && c->tier[t] != NULL; t++)
		rule_holds(c, &s, c->tier[t]);
}

/* --no-skip names a rule of the tier, or is refused naming the rules. */
static void
test_no_skip_names(void **state)
{
	struct plan p;
	char err[FR_ERRLEN] = "";

	(void)state;
	memset(&p, 0, sizeof p);
	assert_int_equal(plan_no_skip(&p, "flow.bogus", &sim_tier_cfd_dem, err, sizeof err),
			 FR_ENOTFOUND);
	assert_non_null(strstr(err, "no rule 'flow.bogus' (rules: fines.transport,"));
	assert_non_null(strstr(err, "grains.rve"));
	assert_int_equal(plan_no_skip(&p, "flow.resolve", &sim_tier_continuum, err, sizeof err),
			 FR_EINVAL);
	assert_non_null(strstr(err, "not the continuum tier's"));
	assert_int_equal(plan_no_skip(&p, "flow.resolve", &sim_tier_cfd_dem, err, sizeof err), 0);
	assert_true(p.force[PM_RESOLVE]);
	/* the continuum's modules take --no-skip too */
	assert_int_equal(plan_no_skip(&p, "fluid.heat", &sim_tier_continuum, err, sizeof err), 0);
	assert_true(p.force[PM_HEAT]);
	/* the rows each tier is shown */
	assert_true(plan_applies(PM_RESOLVE, &sim_tier_cfd_dem));
	assert_false(plan_applies(PM_RESOLVE, &sim_tier_dem));
	assert_false(plan_applies(PM_RESOLVE, &sim_tier_continuum));
	assert_true(plan_applies(PM_HISTORY, &sim_tier_continuum));
	assert_true(plan_applies(PM_HISTORY, &sim_tier_dem));
	assert_false(plan_applies(PM_TRANSPORT, &sim_tier_dem));
	assert_true(plan_applies(PM_KEPS, &sim_tier_cfd_dem));
}

/* --explain prints the rows of the tier run, each with its tolerance and
 * tiers, and marks a forced one. */
static void
test_print(void **state)
{
	struct scene s;
	struct plan p;
	char buf[8192], err[FR_ERRLEN] = "";
	FILE *fp;
	size_t n;

	(void)state;
	grain_scene(&s, "1 h", NULL);
	plan_make(&p, &s);
	assert_int_equal(plan_no_skip(&p, "flow.resolve", &sim_tier_cfd_dem, err, sizeof err), 0);
	assert_non_null(fp = tmpfile());
	plan_print(&p, &sim_tier_cfd_dem, fp);
	rewind(fp);
	n = fread(buf, 1, sizeof buf - 1, fp);
	buf[n] = '\0';
	fclose(fp);
	assert_non_null(strstr(buf, "plan (cfd-dem tier):"));
	assert_non_null(strstr(buf, "forced on (--no-skip) [tol 0.02; cfd-dem]"));
	assert_non_null(strstr(buf, "[tol 0.01; analytic, continuum, dem, cfd-dem]"));
	assert_null(strstr(buf, "fines.transport"));   /* the continuum's module */
	assert_non_null(fp = tmpfile());
	plan_print(&p, &sim_tier_continuum, fp);
	rewind(fp);
	n = fread(buf, 1, sizeof buf - 1, fp);
	buf[n] = '\0';
	fclose(fp);
	assert_non_null(strstr(buf, "fines.transport"));
	assert_null(strstr(buf, "flow.resolve"));
	assert_null(strstr(buf, "grains.rve"));
}

int
main(int argc, char **argv)
{
	struct CMUnitTest tests[2 + N_RULE_CASES] = {
		cmocka_unit_test(test_no_skip_names),
		cmocka_unit_test(test_print),
	};

	for (size_t i = 0; i < N_RULE_CASES; i++)
		tests[2 + i] = (struct CMUnitTest){ rule_cases[i].name, run_rule_case, NULL, NULL,
			(void *)(uintptr_t)&rule_cases[i] };
	/* one case: its name as the argument (meson runs each so, to spread
	 * them over the cores), or PLAN_GRAINS_FILTER=test_rve (to time it) */
	if (argc > 1)
		cmocka_set_test_filter(argv[1]);
	else if (getenv("PLAN_GRAINS_FILTER") != NULL)
		cmocka_set_test_filter(getenv("PLAN_GRAINS_FILTER"));
	return cmocka_run_group_tests(tests, tc_packcache_setup, tc_packcache_teardown);
}
