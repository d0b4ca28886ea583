/* test_tier_dem.c -- the dem tier (tier_dem.c) behind the tier table: a
 * small box of 20/40 grains through a schedule by the planner, and the
 * virtual rig driving it by steps.  What is checked is what the grains
 * must give: the servo holds each stress, the pack narrows as the stress
 * rises and the slabs keep their dents when it falls, the conductivity
 * is Kozeny-Carman on the measured pack, and the pack stays clean. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>
#include "scene.h"
#include "plan.h"
#include "rig.h"
#include "tier.h"
#include "err.h"

/* paper.ini on a box 5 median diameters across (about 150 grains) */
static void
small_scene(struct scene *s, const char *stress)
{
	char path[600], err[FR_ERRLEN] = "";
	const char *dir = getenv("FRACRIG_SRCDIR");

	snprintf(path, sizeof(path), "%s/etc/scenes/paper.ini", dir != NULL && dir[0] ? dir : ".");
	if (scene_load(s, path, err, sizeof(err)) != 0)
		fail_msg("%s", err);
	if (scene_set(s, "numerics", "dem_box", "5", err, sizeof(err)) != 0
	    || scene_set(s, "schedule", "stress", stress, err, sizeof(err)) != 0
	    || scene_set(s, "schedule", "hold", "10 min", err, sizeof(err)) != 0
	    || scene_set(s, "numerics", "fidelity", "dem", err, sizeof(err)) != 0)
		fail_msg("%s", err);
	assert_int_equal(scene_validate(s, err, sizeof(err)), 0);
}

static void
test_registered(void **state)
{
	const struct sim_tier_ops *t = sim_tier_find("dem");
	struct scene s;

	(void)state;
	assert_ptr_equal(t, &sim_tier_dem);
	assert_false(t->fines);
	small_scene(&s, "5 MPa");
	assert_ptr_equal(sim_tier_for_scene(&s, NULL), t);
	assert_string_equal(scene_fidelity_name(s.fidelity), "dem");
}

/* A box too narrow for the periodic neighbour cells is refused by name. */
static void
test_box_too_small(void **state)
{
	struct scene s;
	struct sim_tier *t = NULL;
	char err[FR_ERRLEN] = "";

	(void)state;
	small_scene(&s, "5 MPa");
	s.dem_box = 4;
	assert_int_equal(sim_tier_new(&t, &sim_tier_dem, &s, err, sizeof(err)), FR_ERANGE);
	assert_null(t);
	assert_non_null(strstr(err, "dem_box = 4: the box, 2.404 mm across, must span 3.5"));
}

static void
test_plan_stages(void **state)
{
	struct scene s;
	struct plan p;
	struct plan_stage r[SCENE_MAX_STAGES];
	char err[FR_ERRLEN] = "";

	(void)state;
	small_scene(&s, "5 MPa, 30 MPa, 10 MPa");
	plan_make(&p, &s);
	if (plan_run(&s, &p, &sim_tier_dem, r, NULL, err, sizeof(err)) != 0)
		fail_msg("%s", err);
	for (int i = 0; i < 3; i++) {
		const struct cell_obs *o = &r[i].obs;
		double sp = s.sched.st[i].stress - s.sched.st[i].p_out;
		double phi = o->porosity;

		printf("# stage %d: s' %.4g MPa, width %.4f mm, embedment %.3f um, porosity "
		       "%.4f, k %.4g D, kw %.4g um2.cm\n", i + 1, o->eff_stress / 1e6,
		       o->width * 1e3, o->embed * 1e6, phi, o->k_eff / 9.869233e-13,
		       o->conductivity / 1e-14);
		assert_true(fabs(o->eff_stress - sp) < 1e-6 * sp);
		assert_true(phi > 0.2 && phi < 0.5);
		/* Kozeny-Carman: k (1 - phi)^2 / phi^3 is d^2 / 180 with d of 20/40 */
		{
			double d = sqrt(180.0 * o->k_eff * (1 - phi) * (1 - phi) / (phi * phi * phi));

			assert_true(d > s.d_min && d < s.d_max);
		}
		assert_true(fabs(o->conductivity / (o->k_eff * o->width) - 1) < 1e-12);
		assert_true(fabs(o->dp * s.width * o->conductivity
				 / (o->viscosity * s.sched.st[i].flow * s.length) - 1) < 1e-12);
		assert_true(o->m_in == 0 && o->m_ret == 0 && r[i].loss == 0);
	}
	/* loading: narrower and deeper; unloading: the dents stay, the pack
	 * springs back only elastically */
	assert_true(r[1].obs.width < r[0].obs.width);
	assert_true(r[1].obs.embed > r[0].obs.embed && r[1].obs.embed > 0);
	assert_true(r[2].obs.embed >= 0.99 * r[1].obs.embed);
	assert_true(r[2].obs.width > r[1].obs.width && r[2].obs.width < r[0].obs.width);
	assert_true(r[2].obs.max_stress == r[1].obs.eff_stress);
	assert_true(r[1].obs.k_eff < r[0].obs.k_eff);
}

/* The rig steps the tier under the jack's ramp: the pack follows the
 * stress the jack delivers. */
static void
test_rig_drives_it(void **state)
{
	struct scene s;
	struct rig *r = NULL;
	struct cell_obs o[2];
	char err[FR_ERRLEN] = "";

	(void)state;
	small_scene(&s, "3 MPa, 9 MPa");
	assert_int_equal(rig_new_tier(&r, &s, &sim_tier_dem, 1, err, sizeof(err)), 0);
	for (int i = 0; i < 2; i++) {
		assert_int_equal(rig_set(r, CH_STRESS_SP, s.sched.st[i].stress, err, sizeof(err)), 0);
		assert_int_equal(rig_set(r, CH_FLOW_SP, s.sched.st[i].flow, err, sizeof(err)), 0);
		assert_int_equal(rig_advance(r, 1200.0), 0);
		rig_observe(r, &o[i]);
		printf("# rig stage %d: s' %.4g MPa, width %.4f mm, kw %.4g um2.cm\n", i + 1,
		       o[i].eff_stress / 1e6, o[i].width * 1e3, o[i].conductivity / 1e-14);
		/* settled within the re-settling band of the delivered stress */
		assert_true(fabs(o[i].eff_stress - (s.sched.st[i].stress - s.sched.st[i].p_out))
			    <= fmax(0.02 * s.sched.st[i].stress, 0.1e6));
		assert_true(o[i].conductivity > 0);
	}
	assert_true(o[1].width < o[0].width);
	rig_free(r);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_registered),
		cmocka_unit_test(test_box_too_small),
		cmocka_unit_test(test_plan_stages),
		cmocka_unit_test(test_rig_drives_it),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
