/* test_tier.c -- the registry of physics tiers (tier.h): lookup by name,
 * the listing, the error that names the registered tiers, the tier a scene
 * asks for, and the wrappers' refusal of an incomplete ops table. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>
#include "tier.h"
#include "scene.h"
#include "err.h"
#include "tc_cases.h"

static void
test_registry(void **state)
{
	char names[256];

	(void)state;
	assert_int_equal(sim_tier_count(), 4);
	assert_ptr_equal(sim_tier_at(0), &sim_tier_analytic);
	assert_ptr_equal(sim_tier_at(1), &sim_tier_continuum);
	assert_ptr_equal(sim_tier_at(2), &sim_tier_dem);
	assert_ptr_equal(sim_tier_at(3), &sim_tier_cfd_dem);
	assert_null(sim_tier_at(4));
	for (size_t i = 0; i < sim_tier_count(); i++) {
		const struct sim_tier_ops *t = sim_tier_at(i);

		assert_int_equal(t->version, 1);
		assert_ptr_equal(sim_tier_find(t->name), t);
		assert_non_null(t->summary);
	}
	assert_ptr_equal(sim_tier_find("auto"), &sim_tier_continuum);
	assert_ptr_equal(sim_tier_default(), &sim_tier_continuum);
	assert_string_equal(sim_tier_default()->name, SIM_TIER_DEFAULT);
	assert_ptr_equal(sim_tier_find("cfd-dem"), &sim_tier_cfd_dem);
	assert_null(sim_tier_find("cfd_dem"));  /* the name, not the identifier */
	assert_null(sim_tier_find("Analytic"));
	assert_null(sim_tier_find(NULL));
	sim_tier_names(names, sizeof(names));
	assert_string_equal(names, "analytic, continuum, dem, cfd-dem");
	sim_tier_names(names, 5);               /* truncated, still a string */
	assert_string_equal(names, "anal");
}

static void
test_lookup_error(void **state)
{
	const struct sim_tier_ops *t = &sim_tier_analytic;
	char err[FR_ERRLEN] = "";

	(void)state;
	assert_int_equal(sim_tier_lookup("lbm", &t, err, sizeof(err)),
			 FR_ENOTFOUND);
	assert_null(t);
	assert_string_equal(err, "no tier 'lbm' (registered: analytic, "
			    "continuum, dem, cfd-dem; auto: continuum)");
	assert_int_equal(sim_tier_lookup("analytic", &t, err, sizeof(err)), 0);
	assert_ptr_equal(t, &sim_tier_analytic);
	assert_int_equal(sim_tier_lookup("auto", &t, NULL, 0), 0);
	assert_ptr_equal(t, &sim_tier_continuum);
}

/* [numerics] fidelity: auto and continuum give continuum, analytic gives
 * analytic, dem gives dem, cfd-dem gives cfd-dem (no tier is planned and
 * unbuilt now, so none answers with the default). */
static void
test_for_scene(void **state)
{
	static const struct {
		const char *fid, *want, *missing;
	} cases[] = {
		{ "auto", "continuum", NULL },
		{ "analytic", "analytic", NULL },
		{ "continuum", "continuum", NULL },
		{ "cfd-dem", "cfd-dem", NULL },
		{ "dem", "dem", NULL },
	};
	struct scene s;
	char err[FR_ERRLEN] = "";

	(void)state;
	for (size_t i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
		const char *missing = "unset";

		scene_defaults(&s);
		assert_int_equal(scene_set(&s, "numerics", "fidelity", cases[i].fid,
					   err, sizeof(err)), 0);
		assert_string_equal(sim_tier_for_scene(&s, &missing)->name,
				    cases[i].want);
		if (cases[i].missing == NULL)
			assert_null(missing);
		else
			assert_string_equal(missing, cases[i].missing);
		assert_string_equal(scene_fidelity_name(s.fidelity), cases[i].fid);
	}
	assert_string_equal(scene_fidelity_name(99), "?");

	/* The names a scene accepts come from the registry line (tier.h), so
	 * every registered tier is one a scene can ask for by its ops name,
	 * and it answers (a mismatch between X(id, "name") and the ops table's
	 * name would answer with the default and a missing name). */
	for (size_t i = 0; i < sim_tier_count(); i++) {
		const char *name = sim_tier_at(i)->name, *missing = "unset";

		scene_defaults(&s);
		assert_int_equal(scene_set(&s, "numerics", "fidelity", name, err,
					   sizeof(err)), 0);
		assert_ptr_equal(sim_tier_for_scene(&s, &missing), sim_tier_at(i));
		assert_null(missing);
	}
	/* and a name nothing registers or plans is refused, naming them all */
	scene_defaults(&s);
	assert_true(scene_set(&s, "numerics", "fidelity", "lbm", err, sizeof(err)) < 0);
	for (size_t i = 0; i < sim_tier_count(); i++)
		assert_non_null(strstr(err, sim_tier_at(i)->name));
	assert_non_null(strstr(err, "cfd-dem"));
}

static int
no_create(void **m, const struct scene *s, char *err, size_t errlen)
{
	(void)s;
	snprintf(err, errlen, "no-create: refused");
	*m = NULL;
	return FR_ERANGE;
}

static void
test_new_refuses(void **state)
{
	static const struct sim_tier_ops half = { .version = 1, .name = "half",
						  .create = no_create };
	struct sim_tier_ops v2 = sim_tier_continuum, refusing = sim_tier_continuum;
	struct sim_tier *t = (struct sim_tier *)&v2;
	struct scene s;
	char err[FR_ERRLEN] = "";

	(void)state;
	scene_defaults(&s);
	assert_int_equal(sim_tier_new(&t, &half, &s, err, sizeof(err)), FR_EINVAL);
	assert_null(t);
	assert_non_null(strstr(err, "tier 'half'"));
	v2.version = 2;
	assert_int_equal(sim_tier_new(&t, &v2, &s, err, sizeof(err)), FR_EINVAL);
	assert_int_equal(sim_tier_new(&t, NULL, &s, err, sizeof(err)), FR_EINVAL);
	assert_non_null(strstr(err, "no tier"));
	refusing.create = no_create;
	assert_int_equal(sim_tier_new(&t, &refusing, &s, err, sizeof(err)), FR_ERANGE);
	assert_null(t);
	assert_string_equal(err, "no-create: refused");
	/* the wrappers accept NULL where a caller might pass it */
	sim_tier_free(NULL);
	assert_false(sim_tier_idle(NULL));
	assert_int_equal(sim_tier_profile(NULL, NULL, NULL, 0), 0);
	assert_int_equal(sim_tier_step(NULL, NULL, 1.0), FR_EINVAL);
}

/* Each registered tier makes a model of the paper's cell and reports the
 * clean pack before any step; begin says whether it solved the stage.  In
 * the quick setting (tc_cases.h) the grain tiers' RVE is 5 grains across,
 * not 12: the same checks at a fifth of the cost under ASan. */
static void
test_each_tier(void **state)
{
	struct scene s;
	char err[FR_ERRLEN] = "";

	(void)state;
	scene_defaults(&s);
	if (tc_quick())
		assert_int_equal(scene_set(&s, "grains", "rve", "5", err, sizeof err), 0);
	assert_int_equal(scene_validate(&s, err, sizeof(err)), 0);
	for (size_t i = 0; i < sim_tier_count(); i++) {
		const struct sim_tier_ops *ops = sim_tier_at(i);
		struct sim_tier *t = NULL;
		struct sim_stage sg = { .st = &s.sched.st[0], .mu = 0, .settle = false };
		struct cell_obs o;
		double x[1000], sig[1000];
		int rc;

		assert_int_equal(sim_tier_new(&t, ops, &s, err, sizeof(err)), 0);
		assert_ptr_equal(sim_tier_ops_of(t), ops);
		assert_non_null(sim_tier_model(t));
		sim_tier_observe(t, &o);
		assert_true(o.width == s.pack_width);
		assert_int_equal(sim_tier_profile(t, x, sig, 1000), (size_t)s.cells);
		assert_true(fabs(x[0] - 0.5 * s.length / s.cells) < 1e-15);
		assert_true(sig[0] == 0.0);
		rc = sim_tier_begin(t, &sg);
		assert_true(rc == SIM_STAGE_MARCH || rc == SIM_STAGE_SOLVED);
		if (rc == SIM_STAGE_MARCH) {
			struct cell_load ld = { sg.st->stress, sg.st->p_out,
						sg.st->flow, sg.st->temp, 0 };

			assert_int_equal(sim_tier_step(t, &ld, sg.st->hold), 0);
		}
		sim_tier_observe(t, &o);
		/* an hour at 3 MPa: the pack is narrower, dp is positive.  The
		 * cfd-dem pack holds the grains of the scene's porosity at the
		 * nominal width, and its grains settle at 3 MPa to their own
		 * porosity (0.369 for the paper's 20/40, against the scene's
		 * 0.36): 1.5 % wider than nominal, as grains say, not narrower.
		 * Its fall with stress is tested in test_tier_cfddem. */
		if (ops == &sim_tier_cfd_dem)
			assert_true(fabs(o.width / s.pack_width - 1) < 0.03 && o.dp > 0);
		else
			assert_true(o.width < s.pack_width && o.dp > 0);
		assert_int_equal(sim_tier_begin(t, &(struct sim_stage){ 0 }), FR_EINVAL);
		sim_tier_free(t);
	}
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_registry),
		cmocka_unit_test(test_lookup_error),
		cmocka_unit_test(test_for_scene),
		cmocka_unit_test(test_new_refuses),
		cmocka_unit_test(test_each_tier),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
