/* test_plan.c -- the planner: what it skips and why, and that every skip
 * is harmless: forcing the module on changes the answer by less than the
 * tolerance its row states (plan_modules[].tol). */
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
#include "scene.h"
#include "err.h"
#include "tc_scene.h"


static void
close_to(const char *what, int stage, double got, double want, double tol)
{
	if (!(fabs(got - want) <= tol * fabs(want) + 1e-300))
		fail_msg("stage %d %s: %.15g forced vs %.15g skipped (tol %g)",
			 stage, what, got, want, tol);
}

/* The planner skips m for this scene; forcing it on agrees within tol. */
static void
skip_is_harmless(const char *rel, const char *const *kv, enum plan_mod m,
		 const char *why)
{
	struct scene s;
	struct plan p;
	struct plan_stage a[SCENE_MAX_STAGES], b[SCENE_MAX_STAGES];
	double tol = plan_modules[m].tol;

	tc_scene(&s, rel, kv, 1);
	plan_make(&p, &s);
	if (p.need[m])
		fail_msg("%s: %s needed (%s)", rel, plan_modules[m].name, p.note[m].why);
	if (strstr(p.note[m].why, why) == NULL)
		fail_msg("%s: reason '%s' lacks '%s'", plan_modules[m].name,
			 p.note[m].why, why);
	for (size_t k = 0; k < sim_tier_count(); k++) {
		const struct sim_tier_ops *tier = sim_tier_at(k);

		/* checked on the tiers that model the fines: the dem tier
		 * settles every stage from grains whatever the plan skips, and
		 * its runs take seconds (tests/sim/test_tier_dem.c covers it);
		 * so does the cfd-dem tier, whose fines are parcels
		 * (tests/sim/test_tier_cfddem.c) */
		if (!tier->fines || tier == &sim_tier_cfd_dem)
			continue;
		p.force[m] = false;
		assert_int_equal(plan_run(&s, &p, tier, a, NULL, NULL, 0), 0);
		p.force[m] = true;
		assert_int_equal(plan_run(&s, &p, tier, b, NULL, NULL, 0), 0);
		for (int i = 0; i < s.sched.n; i++) {
			close_to("kw", i + 1, b[i].obs.conductivity, a[i].obs.conductivity, tol);
			close_to("dp", i + 1, b[i].obs.dp, a[i].obs.dp, tol);
			close_to("width", i + 1, b[i].obs.width, a[i].obs.width, tol);
			close_to("embed", i + 1, b[i].obs.embed, a[i].obs.embed, tol);
			close_to("retained", i + 1, b[i].obs.m_ret, a[i].obs.m_ret, tol);
			if (!(fabs(b[i].obs.front - a[i].obs.front) <= tol * s.length))
				fail_msg("stage %d front %.6g vs %.6g", i + 1,
					 b[i].obs.front, a[i].obs.front);
		}
	}
}

static void
test_skip_transport(void **state)
{
	(void)state;
	skip_is_harmless("etc/scenes/paper.ini", NULL, PM_TRANSPORT, "no fines: no transport");
}

static void
test_skip_erosion(void **state)
{
	static const char *const kv[] = { "stage 2", "flow", "200 mL/min", NULL };

	(void)state;
	skip_is_harmless("etc/scenes/v6-rate.ini", kv, PM_EROSION, "too slow to scour");
	skip_is_harmless("etc/scenes/paper.ini", NULL, PM_EROSION, "too slow to scour");
}

static void
test_skip_bridging(void **state)
{
	static const char *const kv[] = { "fines", "size", "5 um", NULL };

	(void)state;
	skip_is_harmless("etc/scenes/v7-bridging.ini", kv, PM_BRIDGING, "no bridging");
}

static void
test_skip_embedment(void **state)
{
	static const char *const kv[] = { "rock", "embedment_ref", "0 mm", NULL };

	(void)state;
	skip_is_harmless("etc/scenes/paper.ini", kv, PM_EMBEDMENT, "rigid rock");
}

static void
test_skip_history(void **state)
{
	(void)state;
	skip_is_harmless("etc/scenes/v4-filtration.ini", NULL, PM_HISTORY,
			 "settled once and frozen");
	skip_is_harmless("etc/scenes/v6-rate.ini", NULL, PM_HISTORY,
			 "settled once and frozen");
}

static void
test_skip_heat(void **state)
{
	(void)state;
	skip_is_harmless("etc/scenes/paper.ini", NULL, PM_HEAT, "isothermal");
	skip_is_harmless("etc/scenes/v1-fines.ini", NULL, PM_HEAT, "isothermal");
}

static void
test_skip_march(void **state)
{
	(void)state;
	skip_is_harmless("etc/scenes/v1-fines.ini", NULL, PM_MARCH, "converged");
	skip_is_harmless("etc/scenes/v6-rate.ini", NULL, PM_MARCH, "converged");
}

/* The planner says "needed" where the scene calls for it. */
static void
test_needed(void **state)
{
	static const char *const fines[] = { "schedule", "fines", "2 %",
		"schedule", "injection", "10 s", NULL };
	static const char *const fast[] = { "stage 2", "flow", "300 mL/min", NULL };
	static const char *const short_hold[] = { "schedule", "hold", "10 min", NULL };
	static const char *const warm[] = { "stage 3", "temperature", "60 C", NULL };
	struct scene s;
	struct plan p;

	(void)state;
	tc_scene(&s, "etc/scenes/paper.ini", fines, 1);
	plan_make(&p, &s);
	assert_true(p.need[PM_TRANSPORT] && p.need[PM_HISTORY] && p.need[PM_EMBEDMENT]);
	assert_false(p.need[PM_KEPS]);
	assert_non_null(strstr(p.note[PM_KEPS].why, "laminar"));
	tc_scene(&s, "etc/scenes/v6-rate.ini", fast, 1);
	plan_make(&p, &s);
	assert_true(p.need[PM_EROSION]);
	tc_scene(&s, "etc/scenes/v4-filtration.ini", short_hold, 1);
	plan_make(&p, &s);
	assert_true(p.need[PM_HISTORY]);        /* too short to settle */
	tc_scene(&s, "etc/scenes/paper.ini", warm, 1);
	plan_make(&p, &s);
	assert_true(p.need[PM_HEAT]);
	tc_scene(&s, "etc/scenes/v5-viscosity.ini", NULL, 1);
	plan_make(&p, &s);
	assert_true(p.need[PM_BRIDGING]);
}

/* Heat is a real module: a warm stage changes the viscosity and so dp. */
static void
test_heat_matters(void **state)
{
	static const char *const warm[] = { "stage 3", "temperature", "60 C", NULL };
	struct scene s;
	struct plan p;
	struct plan_stage a[SCENE_MAX_STAGES];

	(void)state;
	tc_scene(&s, "etc/scenes/paper.ini", warm, 1);
	plan_make(&p, &s);
	assert_int_equal(plan_run(&s, &p, &sim_tier_continuum, a, NULL, NULL, 0), 0);
	assert_true(a[2].obs.viscosity < 0.6e-3 && a[1].obs.viscosity > 0.8e-3);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_skip_transport),
		cmocka_unit_test(test_skip_erosion),
		cmocka_unit_test(test_skip_bridging),
		cmocka_unit_test(test_skip_embedment),
		cmocka_unit_test(test_skip_history),
		cmocka_unit_test(test_skip_heat),
		cmocka_unit_test(test_skip_march),
		cmocka_unit_test(test_needed),
		cmocka_unit_test(test_heat_matters),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
