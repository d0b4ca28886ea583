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
 * RVE rule compares against a whole cell of 6 x 6 mm (some 800 grains).
 * The pack cache goes to a private directory ($XDG_CACHE_HOME). */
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
#include "tc_scene.h"

static char g_dir[512];

static int
setup(void **state)
{
	(void)state;
	if (tc_tmpdir(g_dir, sizeof g_dir, "plangrains") != 0)
		return -1;
	return setenv("XDG_CACHE_HOME", g_dir, 1);
}

static int
teardown(void **state)
{
	(void)state;
	return tc_rmtree(g_dir);
}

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

/* The rule m fires for s (its reason holds `why`); the run with its skip
 * agrees with the run in full within the row's tolerance, and the count at
 * `off` in struct sim_tally is smaller with the skip.  Returns the two
 * counts' ratio (full over skipped) for the message. */
static double
rule_holds(const struct scene *s, const struct sim_tier_ops *tier, enum plan_mod m,
	   const char *why, size_t off, const char *count)
{
	struct plan p;
	struct plan_stage a[SCENE_MAX_STAGES], b[SCENE_MAX_STAGES];
	const char *name = plan_modules[m].name;
	double tol = plan_modules[m].tol, ws, wf;
	char err[FR_ERRLEN] = "";

	plan_make(&p, s);
	assert_true(plan_applies(m, tier));
	if (p.need[m])
		fail_msg("%s: not fired for the scene (%s)", name, p.note[m].why);
	if (strstr(p.note[m].why, why) == NULL)
		fail_msg("%s: reason '%s' lacks '%s'", name, p.note[m].why, why);
	if (plan_run(s, &p, tier, a, NULL, err, sizeof err) != 0)
		fail_msg("%s skipped: %s", name, err);
	assert_int_equal(plan_no_skip(&p, name, tier, err, sizeof err), 0);
	if (plan_run(s, &p, tier, b, NULL, err, sizeof err) != 0)
		fail_msg("%s in full: %s", name, err);
	for (int i = 0; i < s->sched.n; i++) {
		close_to(name, "kw", i + 1, b[i].obs.conductivity, a[i].obs.conductivity, tol);
		close_to(name, "dp", i + 1, b[i].obs.dp, a[i].obs.dp, tol);
		close_to(name, "width", i + 1, b[i].obs.width, a[i].obs.width, tol);
		close_to(name, "embed", i + 1, b[i].obs.embed, a[i].obs.embed, tol);
		close_to(name, "retained", i + 1, b[i].obs.m_ret, a[i].obs.m_ret, tol);
		if (!(fabs(b[i].obs.front - a[i].obs.front) <= tol * s->length))
			fail_msg("%s: stage %d front %.6g vs %.6g", name, i + 1, b[i].obs.front,
				 a[i].obs.front);
	}
	ws = total(a, s->sched.n, off);
	wf = total(b, s->sched.n, off);
	print_message("%s on %s: %s %.0f skipped, %.0f in full; kw %.6g vs %.6g um2.cm\n", name,
		      tier->name, count, ws, wf, a[s->sched.n - 1].obs.conductivity / 1e-14,
		      b[s->sched.n - 1].obs.conductivity / 1e-14);
	if (!(ws < wf))
		fail_msg("%s: no work saved: %s %.0f skipped, %.0f in full", name, count, ws, wf);
	return wf / ws;
}

#define W(f) offsetof(struct sim_tally, f)

/* Constant stress: the pack settled once and frozen; in full, the second
 * stage settles again at the same stress. */
static void
test_freeze(void **state)
{
	struct scene s;

	(void)state;
	grain_scene(&s, "1 h", NULL);
	rule_holds(&s, &sim_tier_dem, PM_HISTORY, "settled once and frozen", W(dem_steps),
		   "DEM steps");
	rule_holds(&s, &sim_tier_cfd_dem, PM_HISTORY, "settled once and frozen", W(dem_steps),
		   "DEM steps");
}

/* A hard rock far stiffer than the proppant (a granite: UCS 200 MPa, E
 * 60 GPa): no grain presses a slab past its hardness, so elastic slabs
 * answer as the plastic ones do. */
static void
test_plastic(void **state)
{
	static const char *const hard[] = { "rock", "ucs", "200 MPa", "rock", "modulus",
		"60 GPa", NULL };
	struct scene s;

	(void)state;
	struct plan p;
	struct plan_stage r[SCENE_MAX_STAGES];
	char err[FR_ERRLEN] = "";

	grain_scene(&s, "1 h", hard);
	rule_holds(&s, &sim_tier_dem, PM_PLASTIC, "no plastic walls", W(slab_contacts),
		   "plastic slab contact-steps");
	/* the elastic slabs are the grain tiers' reading of the planned scene
	 * (hardness 0): the continuum, which validates its scene, never sees
	 * it (it refused "[rock] hardness = 0: must be > 0" before) */
	plan_make(&p, &s);
	assert_false(p.need[PM_PLASTIC]);
	if (plan_run(&s, &p, &sim_tier_continuum, r, NULL, err, sizeof err) != 0)
		fail_msg("the continuum on a hard-rock scene: %s", err);
}

/* Fines (4 % for 0.2 s at 200 mL/min, washed for 2 s): the deposits lower
 * the permeability, and the flow is re-solved only when a cell's moves by
 * more than 1 %; in full, after every fines step. */
static void
test_resolve(void **state)
{
	/* the tier's own parcel count: at 1000 the parcels' front, whose paths
	 * follow the two runs' slightly different flows, differed by 6.7 % of L
	 * (62.7 against 69.5 mm), past the rule's 2 % */
	static const char *const fines[] = { "schedule", "fines", "4 %", "schedule",
		"injection", "0.2 s", "schedule", "stress", "15 MPa", NULL };
	struct scene s;

	(void)state;
	grain_scene(&s, "2 s", fines);
	rule_holds(&s, &sim_tier_cfd_dem, PM_RESOLVE, "re-solved only when", W(flow_solves),
		   "flow solves");
}

/* The same fines, then a second stage with none: no parcel work once none
 * are suspended; in full, the parcels are stepped through every hold. */
static void
test_idle(void **state)
{
	static const char *const fines[] = { "schedule", "fines", "4 %", "schedule",
		"injection", "0.2 s", "fines", "parcels", "1000", "stage 2", "fines", "0 %",
		NULL };   /* 1000 parcels: a quarter of the tier's cost, the rule exact */
	struct scene s;

	(void)state;
	grain_scene(&s, "5 s", fines);
	rule_holds(&s, &sim_tier_cfd_dem, PM_IDLE, "no parcel work", W(parcel_steps),
		   "parcel sub-steps");
}

/* Once steady, the rest of a hold in one step; in full, marched at the
 * fines' step. */
static void
test_steady(void **state)
{
	static const char *const fines[] = { "schedule", "fines", "4 %", "schedule",
		"injection", "0.2 s", "fines", "parcels", "1000", "stage 2", "fines", "0 %",
		NULL };   /* 1000 parcels: a quarter of the tier's cost, the rule exact */
	struct scene s;

	(void)state;
	grain_scene(&s, "5 s", fines);
	rule_holds(&s, &sim_tier_cfd_dem, PM_MARCH, "one exact step", W(marched),
		   "marched steps");
}

/* Pore Re far below 1 (1 then 0.5 mL/min): the steady Darcy solve, which
 * any flow rescales exactly; in full, the Forchheimer term by Picard,
 * solved again for the second flow. */
static void
test_darcy(void **state)
{
	static const char *const slow[] = { "schedule", "flow", "1 mL/min", "stage 2", "flow",
		"0.5 mL/min", NULL };
	struct scene s;

	(void)state;
	grain_scene(&s, "10 s", slow);
	rule_holds(&s, &sim_tier_cfd_dem, PM_DARCY, "steady Darcy-Brinkman", W(flow_solves),
		   "flow solves");
}

/* A representative volume tiled over the cell: against the whole of a
 * 10 x 10 mm cell (some 1700 grains between steel side walls), one stage.
 * The RVE stands for the pack away from the side walls (dem_cell.h), so
 * its tolerance holds for the mechanics it gives per area, the width and
 * the embedment per face.  The whole cell's kw is higher: along its side
 * walls lies a looser layer of about half a grain, which the RVE leaves
 * out by design (it is 1.8 % of the paper's cell face, 24 % of this
 * one's); the test asserts that direction and prints the difference. */
static void
test_rve(void **state)
{
	static const char *const small[] = { "cell", "length", "10 mm", "cell", "width", "10 mm",
		"grains", "domain", "rve", "schedule", "stress", "15 MPa", NULL };
	struct scene s;
	struct plan p;
	struct plan_stage a[SCENE_MAX_STAGES], b[SCENE_MAX_STAGES];
	double tol = plan_modules[PM_RVE].tol;
	char err[FR_ERRLEN] = "";

	(void)state;
	grain_scene(&s, "1 h", small);
	plan_make(&p, &s);
	assert_false(p.need[PM_RVE]);
	assert_non_null(strstr(p.note[PM_RVE].why, "representative volume"));
	if (plan_run(&s, &p, &sim_tier_dem, a, NULL, err, sizeof err) != 0)
		fail_msg("the RVE: %s", err);
	assert_int_equal(plan_no_skip(&p, "grains.rve", &sim_tier_dem, err, sizeof err), 0);
	if (plan_run(&s, &p, &sim_tier_dem, b, NULL, err, sizeof err) != 0)
		fail_msg("the whole cell: %s", err);
	close_to("grains.rve", "width", 1, b[0].obs.width, a[0].obs.width, tol);
	close_to("grains.rve", "embed", 1, b[0].obs.embed, a[0].obs.embed, tol);
	assert_true(b[0].obs.porosity > a[0].obs.porosity);
	assert_true(b[0].obs.conductivity > a[0].obs.conductivity);
	print_message("grains.rve on dem: grain-steps %.4g (RVE) against %.4g (whole cell); "
		      "width %.5g vs %.5g mm, embedment %.4g vs %.4g um, kw %.4g vs %.4g "
		      "um2.cm (porosity %.4f vs %.4f: the side-wall layer)\n",
		      a[0].tally.grain_steps, b[0].tally.grain_steps, a[0].obs.width * 1e3,
		      b[0].obs.width * 1e3, a[0].obs.embed * 1e6, b[0].obs.embed * 1e6,
		      a[0].obs.conductivity / 1e-14, b[0].obs.conductivity / 1e-14,
		      a[0].obs.porosity, b[0].obs.porosity);
	assert_true(a[0].tally.grain_steps < b[0].tally.grain_steps);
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
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_no_skip_names),
		cmocka_unit_test(test_print),
		cmocka_unit_test(test_freeze),
		cmocka_unit_test(test_plastic),
		cmocka_unit_test(test_resolve),
		cmocka_unit_test(test_idle),
		cmocka_unit_test(test_steady),
		cmocka_unit_test(test_darcy),
		cmocka_unit_test(test_rve),
	};

	/* one case: its name as the argument (meson runs each so, to spread
	 * them over the cores), or PLAN_GRAINS_FILTER=test_rve (to time it) */
	if (argc > 1)
		cmocka_set_test_filter(argv[1]);
	else if (getenv("PLAN_GRAINS_FILTER") != NULL)
		cmocka_set_test_filter(getenv("PLAN_GRAINS_FILTER"));
	return cmocka_run_group_tests(tests, setup, teardown);
}
