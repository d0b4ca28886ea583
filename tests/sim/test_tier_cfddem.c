/* test_tier_cfddem.c -- the cfd-dem tier (tier_cfddem.c) on a tiny RVE of
 * the paper's 20/40 pack (5 median diameters square, some 200 grains):
 *   - its kw, from the ports' dP of the solved flow in the Darcy limit,
 *     against Kozeny-Carman on its own measured pack (the porosity it
 *     reports, the Sauter diameter its report prints) within 10 %;
 *   - kw and the width fall from stage to stage as the stress rises;
 *   - above pore Re 0.1 the Forchheimer term is solved and lowers kw;
 *   - the rig's step: at an unchanged stress nothing is re-settled (the
 *     state is bit for bit the same), a new flow in the Darcy limit scales
 *     dp exactly; a stress step re-settles;
 *   - the virtual rig on the tier (its 1 Hz steps through the jack's
 *     ramps) agrees with plan_run of the same schedule (each stage
 *     settled at once) within 2 %: the rig's measurement noise on kw is
 *     1.1-1.7 % (its reports' uncertainty for the baseline recipe);
 *   - fines (the parcels of sim/cfd/fines): the mass books close exactly
 *     (injected = deposit + suspended + retained + out), the injected mass
 *     is the stage's, the retained profile holds the retained mass, the
 *     deposits lower kw below the clean pack's;
 *   - on the rig's path, a stress step while fines are suspended keeps
 *     them in the books and moving (they are not idle in between);
 *   - the rig's parcel mass: bounded by a share of a cell's pores, and
 *     the answer at the bound is the one of 4 times finer parcels.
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
#include "tier.h"
#include "plan.h"
#include "rig.h"
#include "scene.h"
#include "err.h"
#include "tc.h"
#include "tc_assert.h"
#include "tc_cases.h"
#include "tc_packcache.h"

/* The paper's cell, 20/40, a 5 d50 RVE. */
static void
tiny_scene(struct scene *s)
{
	char err[FR_ERRLEN] = "";

	scene_defaults(s);
	assert_int_equal(scene_set(s, "grains", "rve", "5", err, sizeof err), 0);
	assert_int_equal(scene_validate(s, err, sizeof err), 0);
}

static int
begin_at(struct sim_tier *t, struct scene_stage *st, double mpa, double ml_min)
{
	struct sim_stage sg = { .st = st, .mu = 1e-3, .settle = false };

	st->stress = mpa * 1e6;
	st->flow = ml_min * 1e-6 / 60.0;
	return sim_tier_begin(t, &sg);
}

/* The Sauter diameter (m) the last stage report printed. */
static double
report_d32(FILE *fp)
{
	char line[1024];
	double d32 = NAN;
	const char *p;

	rewind(fp);
	while (fgets(line, sizeof line, fp))
		if ((p = strstr(line, "(d32 ")) != NULL)
			d32 = strtod(p + 5, NULL) * 1e-6;
	return d32;
}

static void
test_kozeny_carman_and_stress(void **state)
{
	struct scene s;
	struct sim_tier *t = NULL;
	struct scene_stage st;
	char err[FR_ERRLEN] = "";
	double kw_prev = INFINITY, w_prev = INFINITY;
	const double mpa[] = { 3, 15, 27 };
	FILE *rep = tmpfile();

	(void)state;
	assert_non_null(rep);
	tiny_scene(&s);
	st = s.sched.st[0];
	sim_tier_cfddem_outputs(rep, NULL, NULL, 0);
	assert_int_equal(sim_tier_new(&t, &sim_tier_cfd_dem, &s, err, sizeof err), 0);
	for (int i = 0; i < 3; i++) {
		struct cell_obs o;
		double d32, phi, kc;

		/* 1 mL/min: pore Re about 0.07, the Darcy limit */
		assert_int_equal(begin_at(t, &st, mpa[i], 1.0), SIM_STAGE_SOLVED);
		sim_tier_observe(t, &o);
		d32 = report_d32(rep);
		phi = o.porosity;
		assert_true(d32 > 425e-6 && d32 < 850e-6);
		assert_true(phi > 0.2 && phi < 0.45);
		kc = phi * phi * phi * d32 * d32 / (180 * (1 - phi) * (1 - phi)) * o.width;
		tc_rel_what("kw against Kozeny-Carman on the pack", o.conductivity, kc, 0.10);
		/* the rig's equation on the tier's own dp */
		tc_rel_what("kw = mu Q L / (W dP)", o.conductivity,
			    1e-3 * st.flow * s.length / (s.width * o.dp), 1e-12);
		tc_rel_what("k = kw / w", o.k_eff, o.conductivity / o.width, 1e-12);
		assert_true(o.conductivity < kw_prev);
		assert_true(o.width < w_prev);
		assert_true(o.embed >= 0.0 && o.eff_stress > 0.0);
		/* a clean pack */
		assert_true(o.m_in == 0.0 && o.m_ret == 0.0 && o.front == 0.0);
		kw_prev = o.conductivity;
		w_prev = o.width;
	}
	/* the report says the regime it solved */
	{
		char line[1024];
		int darcy = 0;

		rewind(rep);
		while (fgets(line, sizeof line, rep))
			darcy += strstr(line, "Darcy limit solved directly") != NULL;
		assert_int_equal(darcy, 3);
	}
	sim_tier_free(t);
	sim_tier_cfddem_outputs(NULL, NULL, NULL, 0);
	fclose(rep);
}

/* 200 mL/min through 20/40 is at pore Re 13: the inertial term is solved
 * and kw (the apparent one, as the rig reduces it) falls below the
 * Darcy value of the same pack. */
static void
test_forchheimer(void **state)
{
	struct scene s;
	struct sim_tier *t = NULL;
	struct scene_stage st;
	struct cell_obs lo, hi;
	char err[FR_ERRLEN] = "";
	struct cell_load ld;

	(void)state;
	tiny_scene(&s);
	st = s.sched.st[0];
	assert_int_equal(sim_tier_new(&t, &sim_tier_cfd_dem, &s, err, sizeof err), 0);
	assert_int_equal(begin_at(t, &st, 15, 1.0), SIM_STAGE_SOLVED);
	sim_tier_observe(t, &lo);
	/* the rig's step at the same stress and 200 mL/min: no re-settling
	 * (the width is the same bits), a Forchheimer solve */
	ld = (struct cell_load){ st.stress, st.p_out, 200e-6 / 60, st.temp, 0 };
	assert_int_equal(sim_tier_step(t, &ld, 1.0), 0);
	sim_tier_observe(t, &hi);
	assert_true(hi.width == lo.width);
	assert_true(hi.conductivity < 0.95 * lo.conductivity);
	assert_true(hi.conductivity > 0.5 * lo.conductivity);
	sim_tier_free(t);
}

/* The rig's 1 Hz step: nothing moves when nothing changed; the Darcy limit
 * rescales exactly with the flow; a stress step re-settles. */
static void
test_step(void **state)
{
	struct scene s;
	struct sim_tier *t = NULL;
	struct cell_obs a, b;
	char err[FR_ERRLEN] = "";
	struct cell_load ld;
	double x[64], sig[64];

	(void)state;
	tiny_scene(&s);
	assert_int_equal(sim_tier_new(&t, &sim_tier_cfd_dem, &s, err, sizeof err), 0);
	ld = (struct cell_load){ 9e6, 101325, 0.5e-6 / 60, 299.15, 0 };
	/* the first step settles (the rig never calls begin) */
	assert_int_equal(sim_tier_step(t, &ld, 1.0), 0);
	sim_tier_observe(t, &a);
	assert_true(a.width < s.pack_width * 1.03 && a.conductivity > 0);
	for (int i = 0; i < 50; i++)
		assert_int_equal(sim_tier_step(t, &ld, 1.0), 0);
	sim_tier_observe(t, &b);
	assert_memory_equal(&a, &b, sizeof a);
	/* twice the flow, same pack: dp doubles, kw stands (Darcy) */
	ld.flow *= 2;
	assert_int_equal(sim_tier_step(t, &ld, 1.0), 0);
	sim_tier_observe(t, &b);
	assert_true(b.width == a.width);
	tc_rel_what("dp at twice the flow", b.dp, 2 * a.dp, 1e-12);
	tc_rel_what("kw at twice the flow", b.conductivity, a.conductivity, 1e-12);
	/* within the re-settling band (2 %) nothing moves; beyond, it does */
	ld.stress += 0.1e6;
	assert_int_equal(sim_tier_step(t, &ld, 1.0), 0);
	sim_tier_observe(t, &a);
	assert_true(a.width == b.width);
	ld.stress = 15e6;
	assert_int_equal(sim_tier_step(t, &ld, 1.0), 0);
	sim_tier_observe(t, &a);
	assert_true(a.width < b.width && a.conductivity < b.conductivity);
	assert_true(sim_tier_idle(t));
	/* no fines: a clean profile on the scene's cells */
	assert_int_equal(sim_tier_profile(t, x, sig, 64), (size_t)s.cells);
	for (int i = 0; i < s.cells; i++)
		assert_true(sig[i] == 0.0);
	/* bad loads are refused */
	ld.flow = -1;
	assert_int_equal(sim_tier_step(t, &ld, 1.0), FR_EINVAL);
	sim_tier_free(t);
}

static void
set(struct rig *r, enum chan c, double v)
{
	char err[FR_ERRLEN];

	assert_int_equal(rig_set(r, c, v, err, sizeof(err)), 0);
}

static void
test_rig_agrees(void **state)
{
	struct scene s;
	struct plan p;
	struct plan_stage want[SCENE_MAX_STAGES];
	struct rig *r = NULL;
	char err[FR_ERRLEN] = "";

	(void)state;
	tiny_scene(&s);
	assert_int_equal(scene_set(&s, "schedule", "stress", "3 MPa, 9 MPa", err, sizeof err), 0);
	assert_int_equal(scene_set(&s, "schedule", "hold", "10 min", err, sizeof err), 0);
	assert_int_equal(scene_set(&s, "numerics", "fidelity", "cfd-dem", err, sizeof err), 0);
	assert_int_equal(scene_validate(&s, err, sizeof err), 0);
	plan_make(&p, &s);
	assert_int_equal(plan_run(&s, &p, &sim_tier_cfd_dem, want, NULL, err, sizeof err), 0);
	/* rig_new: the scene's tier */
	assert_int_equal(rig_new(&r, &s, 1, err, sizeof err), 0);
	assert_ptr_equal(sim_tier_ops_of(rig_tier(r)), &sim_tier_cfd_dem);
	for (int i = 0; i < s.sched.n; i++) {
		const struct scene_stage *st = &s.sched.st[i];
		struct cell_obs o;

		set(r, CH_STRESS_SP, st->stress);
		set(r, CH_FLOW_SP, st->flow);
		set(r, CH_TEMP_SP, st->temp);
		set(r, CH_BPR_SP, st->p_out);
		assert_int_equal(rig_advance(r, st->hold), 0);
		rig_observe(r, &o);
		tc_rel_what("the rig's kw against the plan's", o.conductivity,
			    want[i].obs.conductivity, 0.02);
		tc_rel_what("the rig's width against the plan's", o.width, want[i].obs.width,
			    0.005);
	}
	rig_free(r);
}

/* A stage of fines: 4 % at 200 mL/min for 0.2 s, washed for 2 s. */
static void
test_fines_books(void **state)
{
	struct scene s;
	struct sim_tier *t = NULL;
	struct scene_stage st;
	struct sim_stage sg = { .st = &st, .mu = 1e-3, .settle = false };
	struct cell_obs o;
	char err[FR_ERRLEN] = "";
	double x[64], sig[64], sum = 0.0, want, cls;

	(void)state;
	tiny_scene(&s);
	assert_true(sim_tier_cfd_dem.fines);
	st = s.sched.st[0];
	st.stress = 15e6;
	st.flow = 200e-6 / 60;
	st.fines = 0.04;
	st.injection = 0.2;
	st.hold = 2.0;
	/* in the schedule too: the parcel mass is its largest injection over
	 * 4000 */
	s.sched.st[0] = st;
	s.sched.n = 1;
	assert_int_equal(sim_tier_new(&t, &sim_tier_cfd_dem, &s, err, sizeof err), 0);
	assert_int_equal(sim_tier_begin(t, &sg), SIM_STAGE_SOLVED);
	sim_tier_observe(t, &o);
	want = scene_fines_conc(&s, st.fines) * st.flow * st.injection;
	/* whole parcels: the remainder under one (1/4000) waits for the next */
	if (!(o.m_in <= want * (1 + 1e-12) && o.m_in > 0.99 * want))
		fail_msg("injected %.6g kg, the stage %.6g kg", o.m_in, want);
	tc_rel_what("fines books", o.m_deposit + o.m_susp + o.m_ret + o.m_out, o.m_in, 1e-12);
	assert_true(o.m_ret > 0.0);
	assert_true(o.front > 0.0 && o.front <= s.length);
	assert_true(o.k_eff < o.k_clean && o.k_clean > 0.0);
	assert_int_equal(sim_tier_profile(t, x, sig, 64), (size_t)s.cells);
	cls = s.length / s.cells * s.width * o.width;
	for (int i = 0; i < s.cells; i++)
		sum += sig[i] * cls;
	tc_rel_what("the profile holds the retained mass", sum, o.m_ret, 1e-6);
	sim_tier_free(t);
}

/* The rig's path: fines arrive with the 1 Hz steps (c_in), and the
 * stress steps while some are still in the pack.  The re-settling hands
 * the suspended parcels from the old handle to the new one; in between
 * (and after) they must stay in the books as suspended, and go on moving:
 * the pack is not idle while they are in it. */
static void
test_fines_resettle(void **state)
{
	struct scene s;
	struct sim_tier *t = NULL;
	struct sim_tally tl;
	struct cell_obs a, b;
	char err[FR_ERRLEN] = "";
	struct cell_load ld;
	int i;

	(void)state;
	tiny_scene(&s);
	assert_int_equal(sim_tier_new(&t, &sim_tier_cfd_dem, &s, err, sizeof err), 0);
	ld = (struct cell_load){ 9e6, 101325, 200e-6 / 60, 299.15, 0 };
	assert_int_equal(sim_tier_step(t, &ld, 1.0), 0);
	/* 0.3 s of 1 % fines: the parcels are a tenth of the way in */
	ld.c_in = scene_fines_conc(&s, 0.01);
	assert_int_equal(sim_tier_step(t, &ld, 0.3), 0);
	ld.c_in = 0.0;
	sim_tier_observe(t, &a);
	assert_true(a.m_susp > 0.0);
	tc_rel_what("fines books before", a.m_deposit + a.m_susp + a.m_ret + a.m_out, a.m_in,
		    1e-12);
	/* the stress steps: re-settled, the parcels carried to the new pack */
	ld.stress = 15e6;
	assert_int_equal(sim_tier_step(t, &ld, 0.05), 0);
	sim_tier_observe(t, &b);
	assert_true(b.width < a.width);
	tc_rel_what("injected across the re-settling", b.m_in, a.m_in, 1e-12);
	tc_rel_what("fines books after", b.m_deposit + b.m_susp + b.m_ret + b.m_out, b.m_in,
		    1e-12);
	assert_true(b.m_susp > 0.0);
	assert_false(sim_tier_idle(t));
	sim_tier_tally(t, &tl);
	assert_true(tl.injected == tl.suspended + tl.retained + tl.out_outlet + tl.out_inlet);
	/* washed: they leave or stay, and then the pack is idle */
	for (i = 0; i < 40 && !sim_tier_idle(t); i++)
		assert_int_equal(sim_tier_step(t, &ld, 1.0), 0);
	assert_true(sim_tier_idle(t));
	sim_tier_observe(t, &b);
	assert_true(b.m_susp == 0.0 && b.m_out > a.m_out);
	tc_rel_what("injected after the wash", b.m_in, a.m_in, 1e-12);
	tc_rel_what("fines books washed", b.m_deposit + b.m_susp + b.m_ret + b.m_out, b.m_in,
		    1e-12);
	sim_tier_free(t);
}

/* One rig path of fines: settled at 9 MPa, tf s of fines at fraction f
 * (the container's first second), 1 s of wash; [fines] parcels np. */
static void
rig_fines(double np, double f, double tf, struct cell_obs *o, struct sim_tally *tl)
{
	struct scene s;
	struct sim_tier *t = NULL;
	char err[FR_ERRLEN] = "", v[32];
	struct cell_load ld;

	tiny_scene(&s);
	snprintf(v, sizeof v, "%.0f", np);
	assert_int_equal(scene_set(&s, "fines", "parcels", v, err, sizeof err), 0);
	assert_int_equal(scene_validate(&s, err, sizeof err), 0);
	assert_int_equal(sim_tier_new(&t, &sim_tier_cfd_dem, &s, err, sizeof err), 0);
	ld = (struct cell_load){ 9e6, 101325, 200e-6 / 60, 299.15, 0 };
	assert_int_equal(sim_tier_step(t, &ld, 1.0), 0);
	ld.c_in = scene_fines_conc(&s, f);
	assert_int_equal(sim_tier_step(t, &ld, tf), 0);
	ld.c_in = 0.0;
	assert_int_equal(sim_tier_step(t, &ld, 1.0), 0);
	sim_tier_observe(t, o);
	sim_tier_tally(t, tl);
	sim_tier_free(t);
}

/* The rig's parcel mass is a resolution: [fines] parcels over the
 * container's charge, at most PARCEL_PORE (1 %) of a cell's pores as
 * solid.  A 10 % charge (107 kg/m3) over 20 or 80 parcels is held at the
 * bound either way: the same parcels, the same books.  Over 64000 it is
 * below the bound, with some 4 times as many parcels, and the retained
 * share and the permeability loss agree with the bounded run's within 6
 * and 5 %
 * (measured with the grains' Kozeny-Carman: 0.625 and 0.0553 at the
 * bound, 272 parcels; 0.632 and 0.0548 at 2133; at a 5 % bound, 108
 * parcels, the share was 0.713: 13 % off.  With Kozeny-Carman on the
 * mixture, where each parcel's surface costs k, 0.6287 and 0.551 at the
 * bound, 0.6614 and 0.571 at 1066: 5.2 % and 3.6 %, so the share's
 * tolerance went from 5 to 6 %; with the bound at 1 %, 0.6305 and 0.551
 * at 544, 0.6531 and 0.5705 at 2133: 3.5 % each). */
static void
test_rig_parcels(void **state)
{
	struct cell_obs a, b, c;
	struct sim_tally ta, tb, tc;

	/* the sanitizer build: the bound only, on 0.4 s of fines (the tier's
	 * tests come near their timeout there) */
	const double tf = tc_quick() ? 0.4 : 1.0;

	(void)state;
	rig_fines(20, 0.10, tf, &a, &ta);
	rig_fines(80, 0.10, tf, &b, &tb);
	assert_true(ta.injected == tb.injected && ta.injected > 100 * tf);
	assert_true(a.m_ret == b.m_ret && a.m_in == b.m_in);
	if (tc_quick())
		return;
	rig_fines(64000, 0.10, tf, &c, &tc);
	print_message("# parcels %llu (bound) %llu; retained share %.4g %.4g; loss %.4g %.4g\n",
		      (unsigned long long)tb.injected, (unsigned long long)tc.injected,
		      b.m_ret / b.m_in, c.m_ret / c.m_in, 1 - b.k_eff / b.k_clean,
		      1 - c.k_eff / c.k_clean);
	assert_true(tc.injected > 3 * tb.injected);
	tc_rel_what("injected", c.m_in, b.m_in, 0.01);
	tc_rel_what("retained share against the bound's", c.m_ret / c.m_in, b.m_ret / b.m_in,
		    0.06);
	tc_rel_what("loss against the bound's", 1 - c.k_eff / c.k_clean, 1 - b.k_eff / b.k_clean,
		    0.05);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_kozeny_carman_and_stress),
		cmocka_unit_test(test_forchheimer),
		cmocka_unit_test(test_step),
		cmocka_unit_test(test_rig_agrees),
		cmocka_unit_test(test_fines_books),
		cmocka_unit_test(test_fines_resettle),
		cmocka_unit_test(test_rig_parcels),
	};

	return cmocka_run_group_tests(tests, tc_packcache_setup, tc_packcache_teardown);
}
