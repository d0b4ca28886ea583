/* test_tier_dem.c -- the dem tier (tier_dem.c) behind the tier table: a
 * small representative volume of 20/40 grains (5 median diameters square,
 * about 190 grains) through a schedule by the planner, and the virtual rig
 * driving it by steps.  What is checked is what the grains must give: the
 * servo holds each stress, the pack narrows as the stress rises and the
 * slabs keep their dents when it falls, the conductivity is Kozeny-Carman
 * on the measured pack, and the pack stays clean.  Also: the tier's
 * materials are the bench's (dem_cell_paper) for paper.ini, the domain is
 * the scene's choice, and an RVE too narrow for the mesh is refused.  The
 * pack cache is a private temporary directory (XDG_CACHE_HOME). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <dirent.h>
#include <cmocka.h>
#include "scene.h"
#include "plan.h"
#include "rig.h"
#include "tier.h"
#include "err.h"
#include "dem_cell.h"

static char g_cache[64];

static void
paper(struct scene *s)
{
	char path[600], err[FR_ERRLEN] = "";
	const char *dir = getenv("FRACRIG_SRCDIR");

	snprintf(path, sizeof(path), "%s/etc/scenes/paper.ini", dir != NULL && dir[0] ? dir : ".");
	if (scene_load(s, path, err, sizeof(err)) != 0)
		fail_msg("%s", err);
}

/* paper.ini on an RVE 5 median diameters across */
static void
small_scene(struct scene *s, const char *stress)
{
	char err[FR_ERRLEN] = "";

	paper(s);
	if (scene_set(s, "grains", "rve", "5", err, sizeof(err)) != 0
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

/* An RVE too narrow for the periodic neighbour cells (3.5 of the largest
 * grain: 4.67 median diameters of 20/40) is refused by name. */
static void
test_rve_too_small(void **state)
{
	struct scene s;
	struct sim_tier *t = NULL;
	char err[FR_ERRLEN] = "";

	(void)state;
	small_scene(&s, "5 MPa");
	assert_int_equal(scene_set(&s, "grains", "rve", "4.5", err, sizeof(err)), 0);
	assert_int_equal(scene_validate(&s, err, sizeof(err)), 0);
	assert_int_equal(sim_tier_new(&t, &sim_tier_dem, &s, err, sizeof(err)), FR_EINVAL);
	assert_null(t);
	assert_non_null(strstr(err, "paper.ini: [grains] rve = 4.5 (domain auto)"));
	assert_non_null(strstr(err, "expected at least 4.7 (3.5 of the largest grain, 0.85 mm)"));
}

/* One material set: the tier's spec from paper.ini is the bench's
 * (dem_cell_paper), field by field, but for the domain (the scene's auto,
 * the bench's rve) and the RVE's side. */
static void
test_materials_are_the_bench(void **state)
{
	struct scene s;
	struct dem_cell_spec a, b;
	char why[400], err[FR_ERRLEN] = "";

	(void)state;
	paper(&s);
	assert_int_equal(sim_tier_dem_spec(&s, &a, why, sizeof(why), err, sizeof(err)), 0);
	dem_cell_paper(&b);
	assert_int_equal(a.domain, DEM_DOMAIN_AUTO);
	assert_true(a.rve_diameters == 12);
	a.domain = b.domain;
	a.rve_diameters = b.rve_diameters;
	assert_memory_equal(&a.grain, &b.grain, sizeof(a.grain));
	assert_memory_equal(&a.rock, &b.rock, sizeof(a.rock));
	assert_memory_equal(&a.body, &b.body, sizeof(a.body));
	assert_true(a.hardness == b.hardness && a.hardness == DEM_HARDNESS_UCS * 15e6);
	assert_true(a.rock.E == DEM_ROCK_E_UCS * 15e6);
	assert_true(a.e == b.e && a.mu == b.mu && a.seed == b.seed);
	assert_true(a.length == b.length && a.height == b.height && a.width == b.width);
	assert_true(fabs(a.phi - b.phi) < 1e-15);
	assert_true(a.sizes.d_min == b.sizes.d_min && a.sizes.d_max == b.sizes.d_max);
	assert_true(a.density_scale == 1.0 && a.dt_fraction == b.dt_fraction);
	/* the paper's cell holds about 85000 grains: auto takes the RVE */
	printf("# %s\n", why);
	assert_non_null(strstr(why, "domain rve: a representative volume (auto: "));
	assert_non_null(strstr(why, "tiled 85.4 times over the cell"));
}

/* The domain is the scene's: cell gives the whole (here small) cell with
 * side walls, and auto takes it too when it holds 20000 grains or fewer. */
static void
test_domain_choice(void **state)
{
	struct scene s;
	struct dem_cell_spec a;
	struct sim_tier *t = NULL;
	struct cell_obs o;
	const struct scene_stage st = { 5e6, 600, 0, 0, 0, 0, 1e-3, 299.15, 101325 };
	struct sim_stage sg = { .st = &st, .mu = 1e-3 };
	char why[400], err[FR_ERRLEN] = "";

	(void)state;
	small_scene(&s, "5 MPa");
	assert_int_equal(scene_set(&s, "grains", "domain", "cell", err, sizeof(err)), 0);
	assert_int_equal(sim_tier_dem_spec(&s, &a, why, sizeof(why), err, sizeof(err)), 0);
	assert_int_equal(a.domain, DEM_DOMAIN_CELL);
	assert_non_null(strstr(why, "domain cell: the whole cell (scene choice): 100 x 50 mm"));
	/* a 4 x 4 mm cell: auto takes the whole of it, and it runs */
	assert_int_equal(scene_set(&s, "cell", "length", "4 mm", err, sizeof(err)), 0);
	assert_int_equal(scene_set(&s, "cell", "width", "4 mm", err, sizeof(err)), 0);
	assert_int_equal(scene_set(&s, "grains", "domain", "auto", err, sizeof(err)), 0);
	assert_int_equal(sim_tier_dem_spec(&s, &a, why, sizeof(why), err, sizeof(err)), 0);
	assert_non_null(strstr(why, "domain cell: the whole cell (auto: 20000 grains or fewer)"));
	if (sim_tier_new(&t, &sim_tier_dem, &s, err, sizeof(err)) != 0)
		fail_msg("%s", err);
	assert_int_equal(sim_tier_begin(t, &sg), SIM_STAGE_SOLVED);
	sim_tier_observe(t, &o);
	printf("# whole 4 x 4 mm cell at 5 MPa: width %.4f mm, embedment %.3f um\n",
	       o.width * 1e3, o.embed * 1e6);
	assert_true(fabs(o.eff_stress - (5e6 - 101325)) < 1e-6 * 5e6);
	/* the side walls loosen the pack along them (six grains across), so
	 * the grains of the nominal porosity stand a little wider than w0 */
	assert_true(o.width > 0.9 * s.pack_width && o.width < 1.1 * s.pack_width);
	assert_true(o.porosity > 0.3 && o.porosity < 0.45);
	sim_tier_free(t);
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

/* the pack cache in a private directory, removed after */
static int
cache_up(void **state)
{
	(void)state;
	snprintf(g_cache, sizeof(g_cache), "/tmp/test_tier_dem.XXXXXX");
	if (mkdtemp(g_cache) == NULL)
		return -1;
	return setenv("XDG_CACHE_HOME", g_cache, 1);
}

static void
rm_tree(const char *dir)
{
	DIR *d = opendir(dir);
	struct dirent *e;
	char p[600];

	while (d != NULL && (e = readdir(d)) != NULL) {
		if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
			continue;
		snprintf(p, sizeof(p), "%s/%s", dir, e->d_name);
		if (unlink(p) != 0)
			rm_tree(p);
	}
	if (d != NULL)
		closedir(d);
	rmdir(dir);
}

static int
cache_down(void **state)
{
	(void)state;
	rm_tree(g_cache);
	return 0;
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_registered),
		cmocka_unit_test(test_rve_too_small),
		cmocka_unit_test(test_materials_are_the_bench),
		cmocka_unit_test(test_domain_choice),
		cmocka_unit_test(test_plan_stages),
		cmocka_unit_test(test_rig_drives_it),
	};

	return cmocka_run_group_tests(tests, cache_up, cache_down);
}
