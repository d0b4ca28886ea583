/* test_physonly.c -- the physics library (sim/physics) on its own, without
 * the Modbus part of sim/ and without libmodbus.
 *
 * tests/meson.build builds this test from simphys_dep alone and links it
 * with --no-as-needed, so it fails when the physics grows a Modbus edge:
 *   - a physics header that needs <modbus.h>: the #error below fires when
 *     simphys_dep puts libmodbus's include directory on the command line;
 *   - a physics file that calls the register map, the faults, the server
 *     (libsimmodbus) or libmodbus itself: the link fails, they are absent;
 *   - libmodbus among the physics library's dependencies, even unused:
 *     -lmodbus reaches this link line, --no-as-needed keeps it NEEDED, and
 *     test_no_libmodbus_loaded finds it in the process.
 * The other cases run every registered tier and the virtual rig on the
 * paper's scene and check them against the closed forms they must obey,
 * so the library is known to be whole without the Modbus part. */
#define _GNU_SOURCE             /* dl_iterate_phdr */
#include <link.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>
#include "err.h"
#include "plan.h"
#include "rig.h"
#include "scene.h"
#include "tier.h"

#if defined(__has_include)
#if __has_include(<modbus.h>)
#error "libmodbus's headers are on the physics library's include path"
#endif
#endif

#define MPA 1e6

static int
find_modbus(struct dl_phdr_info *info, size_t size, void *data)
{
	(void)size;
	if (info->dlpi_name != NULL && strstr(info->dlpi_name, "libmodbus") != NULL) {
		snprintf(data, 512, "%s", info->dlpi_name);
		return 1;
	}
	return 0;
}

/* No shared object of libmodbus in this process. */
static void
test_no_libmodbus_loaded(void **state)
{
	char name[512] = "";

	(void)state;
	if (dl_iterate_phdr(find_modbus, name) != 0)
		fail_msg("the physics library pulled %s into a program that "
			 "links only simphys_dep", name);
}

static void
paper(struct scene *s)
{
	char path[600], err[FR_ERRLEN] = "";
	const char *dir = getenv("FRACRIG_SRCDIR");

	snprintf(path, sizeof(path), "%s/etc/scenes/paper.ini",
		 dir != NULL && dir[0] ? dir : ".");
	if (scene_load(s, path, err, sizeof(err)) != 0)
		fail_msg("%s", err);
	/* the dem tier on a small RVE (about 190 grains), to keep this quick */
	s->grains_rve = 5;
}

/* The tiers that solve the scene's laws (analytic, continuum) have the
 * clean permeability k0 exp(alpha s'); the grain tiers take it from their
 * own grains: dem by Kozeny-Carman (tests/sim/test_tier_dem.c), cfd-dem
 * from the flow solved through them (tests/sim/test_tier_cfddem.c). */
static bool
scene_law_k(const struct sim_tier_ops *t)
{
	return t->fines && t != &sim_tier_cfd_dem;
}

static void
rel_close(const char *tier, int stage, const char *what, double got,
	  double want, double tol)
{
	if (!(fabs(got - want) <= tol * fabs(want)))
		fail_msg("%s stage %d %s: %.9g, expected %.9g (rel. tol. %g)", tier,
			 stage, what, got, want, tol);
}

/* Every registered tier over the paper's schedule, through the planner:
 * at the end of each stage the clean permeability is k0 exp(alpha s')
 * at the tier's effective stress, and the conductivity is Darcy's
 * mu Q L / (W dp) at the stage's rate. */
static void
test_every_tier_through_the_planner(void **state)
{
	struct scene s;
	char err[FR_ERRLEN] = "";

	(void)state;
	paper(&s);
	assert_true(s.sched.n > 0);
	for (size_t k = 0; k < sim_tier_count(); k++) {
		const struct sim_tier_ops *tier = sim_tier_at(k);
		struct plan p;
		struct plan_stage out[SCENE_MAX_STAGES];

		plan_make(&p, &s);
		if (plan_run(&s, &p, tier, out, NULL, err, sizeof(err)) != 0)
			fail_msg("%s: %s", tier->name, err);
		for (int i = 0; i < s.sched.n; i++) {
			const struct cell_obs *o = &out[i].obs;
			double q = s.sched.st[i].flow;

			assert_true(o->eff_stress > 0 && o->dp > 0 && q > 0);
			if (scene_law_k(tier))
				rel_close(tier->name, i + 1, "k_clean", o->k_clean,
					  s.k0 * exp(s.alpha * o->eff_stress), 1e-9);
			rel_close(tier->name, i + 1, "kw", o->conductivity,
				  o->viscosity * q * s.length / (s.width * o->dp), 1e-9);
		}
	}
}

/* The virtual rig on every tier: the jack brings the closure stress to its
 * set point (within the gauge's noise), and the tier under it sees that
 * load and narrows the pack from its initial width. */
static void
test_rig_on_every_tier(void **state)
{
	struct scene s;
	char err[FR_ERRLEN] = "";

	(void)state;
	paper(&s);
	for (size_t k = 0; k < sim_tier_count(); k++) {
		const struct sim_tier_ops *tier = sim_tier_at(k);
		struct rig *r = NULL;
		struct cell_obs o;
		struct frame f;

		if (rig_new_tier(&r, &s, tier, 7, err, sizeof(err)) != 0)
			fail_msg("%s: %s", tier->name, err);
		assert_int_equal(rig_set(r, CH_STRESS_SP, 10 * MPA, err, sizeof(err)), 0);
		assert_int_equal(rig_set(r, CH_FLOW_SP, 2e-6 / 60, err, sizeof(err)), 0);
		for (int i = 0; i < 3600; i++)
			assert_int_equal(rig_advance(r, 1.0), 0);
		rig_read(r, &f);
		rig_observe(r, &o);
		rel_close(tier->name, 0, "stress", f.v[CH_STRESS], 10 * MPA, 0.01);
		assert_true(o.width < s.pack_width);
		if (scene_law_k(tier))
			rel_close(tier->name, 0, "k_clean", o.k_clean,
				  s.k0 * exp(s.alpha * o.eff_stress), 1e-9);
		rig_free(r);
	}
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_no_libmodbus_loaded),
		cmocka_unit_test(test_every_tier_through_the_planner),
		cmocka_unit_test(test_rig_on_every_tier),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
