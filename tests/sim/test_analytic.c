/* test_analytic.c -- the analytic tier against its closed forms, and the
 * continuum tier against the analytic one at steady state. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>
#include "analytic.h"
#include "plan.h"
#include "scene.h"
#include "err.h"
#include "tc_assert.h"
#include "tc.h"
#include "tc_scene.h"

#define Q200 (200e-6 / 60.0)




/* One slug through a clean pack at 15 MPa, fixed viscosity. */
static void
slug_scene(struct scene *s, double sigma_max)
{
	scene_defaults(s);
	s->visc_auto = 0;
	s->viscosity = 1e-3;
	s->sigma_max = sigma_max;
	s->lambda = 20;
	s->bridge_gain = 0;
	s->sched.n = 1;
	s->sched.st[0].stress = 15e6;
	s->sched.st[0].fines = 0.01;
	s->sched.st[0].injection = 2;
	s->sched.st[0].hold = 600;
}

/* Without blocking, the retained mass in cell i is F0 (e^{-lambda x_i} -
 * e^{-lambda x_{i+1}}) and the outlet gets F0 e^{-lambda L}, to round-off. */
static void
test_linear_slug(void **state)
{
	struct scene s;
	struct analytic *a;
	struct cell_obs o;
	struct law l;
	double sig[50], x[50], f0, lam, area, vol, dx, nd;

	(void)state;
	slug_scene(&s, 1e30);
	assert_int_equal(analytic_new(&a, &s, NULL, 0), 0);
	assert_int_equal(analytic_stage(a, &s.sched.st[0]), 0);
	analytic_observe(a, &o);
	analytic_profile(a, x, sig, 50);
	law_init(&l, &s);
	area = s.width * o.width;
	nd = law_drag(&l, &s, 1e-3, Q200 / area / o.porosity);
	lam = law_lambda(&l, &s, nd);
	f0 = law_carry(nd) * Q200 * scene_fines_conc(&s, 0.01) * 2;
	dx = s.length / 50;
	vol = area * dx;
	for (int i = 0; i < 50; i++)
		tc_rel(sig[i] * vol, f0 * (exp(-lam * dx * i) - exp(-lam * dx * (i + 1))), 1e-9);
	tc_rel(o.m_out, f0 * exp(-lam * s.length), 1e-9);
	tc_rel(o.m_in, o.m_deposit + o.m_ret + o.m_out, 1e-13);
	analytic_free(a);
}

/* With Langmuir blocking, the flux integral of a slug is exactly
 * G(x) = ln(1 + (e^{G0} - 1) e^{-lambda x}), G = lambda F / (A sigma_m). */
static void
test_langmuir_slug(void **state)
{
	struct scene s;
	struct analytic *a;
	struct cell_obs o;
	struct law l;
	double f0, lam, area, nd, kappa, g0;

	(void)state;
	slug_scene(&s, 2.0);       /* a low limit: the inlet saturates */
	s.sched.st[0].fines = 0.04;
	assert_int_equal(analytic_new(&a, &s, NULL, 0), 0);
	assert_int_equal(analytic_stage(a, &s.sched.st[0]), 0);
	analytic_observe(a, &o);
	law_init(&l, &s);
	area = s.width * o.width;
	nd = law_drag(&l, &s, 1e-3, Q200 / area / o.porosity);
	lam = law_lambda(&l, &s, nd);
	f0 = law_carry(nd) * Q200 * scene_fines_conc(&s, 0.04) * 2;
	kappa = lam / (area * s.sigma_max);
	g0 = kappa * f0;
	assert_true(g0 > 1);       /* well into blocking */
	tc_rel(o.m_out, log1p(expm1(g0) * exp(-lam * s.length)) / kappa, 1e-10);
	assert_true(o.m_ret <= s.sigma_max * area * s.length * (1 + 1e-12));
	analytic_free(a);
}

static void
cmp_tiers(const struct scene *s, double tol_w, double tol_kw, double tol_m,
	  double tol_front)
{
	struct plan p;
	struct plan_stage a[SCENE_MAX_STAGES], c[SCENE_MAX_STAGES];
	char err[FR_ERRLEN] = "";

	plan_make(&p, s);
	p.force[PM_HISTORY] = true;     /* the full model; skips: test_plan.c */
	if (plan_run(s, &p, &sim_tier_analytic, a, NULL, err, sizeof(err)) != 0
	    || plan_run(s, &p, &sim_tier_continuum, c, NULL, err, sizeof(err)) != 0)
		fail_msg("%s", err);
	for (int i = 0; i < s->sched.n; i++) {
		tc_rel(c[i].obs.width, a[i].obs.width, tol_w);
		tc_rel(c[i].obs.embed, a[i].obs.embed, tol_w);
		tc_rel(c[i].obs.conductivity, a[i].obs.conductivity, tol_kw);
		tc_rel(c[i].obs.dp, a[i].obs.dp, tol_kw);
		if (a[i].obs.m_in > 0) {
			tc_rel(c[i].obs.m_ret + c[i].obs.m_deposit,
				  a[i].obs.m_ret + a[i].obs.m_deposit, tol_m);
			if (fabs(c[i].obs.front - a[i].obs.front) > tol_front * s->length)
				fail_msg("stage %d: front %.4g vs %.4g", i + 1,
					 c[i].obs.front, a[i].obs.front);
		}
	}
}

/* Continuum == analytic at steady state (the full model: no skip).
 * Mechanics agree to 1e-8 (the same exact relaxation, the same pore
 * pressure once the stage has settled) without fines; with fines the dp
 * of the two differs as the fines do, and s' = s - p_out - dp/2 moves the
 * width by that difference / 2 over the pack modulus (< 1e-6).  The fines agree within the first-order upwind
 * error, lambda dx / 2 on the front (a few percent of the length at 50
 * cells) and much less on totals, which strong capture makes insensitive
 * to where the fines sit. */
static void
test_tiers_agree(void **state)
{
	struct scene s;

	(void)state;
	tc_scene(&s, "etc/scenes/paper.ini", NULL, 0);        /* no fines: exact */
	cmp_tiers(&s, 1e-8, 1e-8, 0, 0);
	tc_scene(&s, "etc/scenes/v4-filtration.ini", NULL, 0);
	cmp_tiers(&s, 1e-6, 2e-3, 2e-3, 0.04);
	tc_scene(&s, "etc/scenes/v6-rate.ini", NULL, 0);
	cmp_tiers(&s, 1e-6, 1e-2, 1e-2, 0.04);
	/* five stages, saturating: the largest s' of a stage comes from the
	 * transient dp, which the steady state only brackets (1e-4) */
	tc_scene(&s, "etc/scenes/v1-fines.ini", NULL, 0);
	cmp_tiers(&s, 1e-4, 2e-2, 1e-2, 0.06);
}

/* The disagreement shrinks with the grid: first order (the front within
 * a cell width, times a constant). */
static void
test_tiers_converge(void **state)
{
	struct scene s;
	struct plan p;
	struct plan_stage a[SCENE_MAX_STAGES], c[SCENE_MAX_STAGES];
	double e[3];
	int n[3] = { 25, 50, 100 };

	(void)state;
	tc_scene(&s, "etc/scenes/v6-rate.ini", NULL, 0);
	plan_make(&p, &s);
	for (int k = 0; k < 3; k++) {
		s.cells = n[k];
		assert_int_equal(plan_run(&s, &p, &sim_tier_analytic, a, NULL, NULL, 0), 0);
		assert_int_equal(plan_run(&s, &p, &sim_tier_continuum, c, NULL, NULL, 0), 0);
		e[k] = fabs(c[1].obs.front - a[1].obs.front);
	}
	if (!(e[1] < 0.7 * e[0] && e[2] < 0.7 * e[1]))
		fail_msg("front error %.3g %.3g %.3g does not shrink", e[0], e[1], e[2]);
}

/* analytic_step, the rig's way in: n steps of a constant load are one
 * stage of n dt.  After a long settling stage the width is fixed, so the
 * embedment relaxation and the Langmuir blocking compose exactly in each
 * finite volume, up to the retained fines being averaged over a volume
 * between steps. */
static void
test_steps_compose(void **state)
{
	struct scene s;
	struct analytic *a, *b;
	struct scene_stage settle, st;
	struct cell_obs oa, ob;
	struct cell_load ld;
	double sa[50], sb[50];
	const int n = 60;

	(void)state;
	slug_scene(&s, 20.0);
	s.sched.st[0].fines = 1e-4;     /* 0.2 g over 10 min: half the capacity */
	s.beta *= 1e-3;                 /* dp triples, not 1000x: the width holds */
	settle = s.sched.st[0];
	settle.fines = 0;
	settle.injection = 0;
	settle.hold = 1e5;
	st = s.sched.st[0];
	st.hold = st.injection = 600;
	st.visc_mode = 0;               /* the scene's [fluid] law, as a step's */
	assert_int_equal(analytic_new(&a, &s, NULL, 0), 0);
	assert_int_equal(analytic_new(&b, &s, NULL, 0), 0);
	assert_int_equal(analytic_stage(a, &settle), 0);
	assert_int_equal(analytic_stage(b, &settle), 0);
	assert_int_equal(analytic_stage(a, &st), 0);
	ld = (struct cell_load){ st.stress, st.p_out, st.flow, st.temp,
				 scene_fines_conc(&s, st.fines) };
	for (int i = 0; i < n; i++)
		assert_int_equal(analytic_step(b, &ld, st.hold / n), 0);
	analytic_observe(a, &oa);
	analytic_observe(b, &ob);
	analytic_profile(a, NULL, sa, 50);
	analytic_profile(b, NULL, sb, 50);
	/* blocking matters: the inlet volume is over half full */
	assert_true(oa.m_ret > 0.2 * oa.m_in && oa.m_out > 0.05 * oa.m_in);
	assert_true(sa[0] > 0.5 * s.sigma_max);
	tc_rel(ob.m_in, oa.m_in, 1e-12);
	tc_rel(ob.embed, oa.embed, 1e-12);
	tc_rel(ob.width, oa.width, 1e-9);
	/* measured: 7e-7, 3e-6, 3e-5 (the entry sees the width of each step,
	 * which the damage moves by 1e-5 over the stage), 6e-6, 2e-6 */
	tc_rel(ob.m_ret, oa.m_ret, 1e-5);
	tc_rel(ob.m_out, oa.m_out, 3e-5);
	tc_rel(ob.m_deposit, oa.m_deposit, 3e-4);
	tc_rel(ob.dp, oa.dp, 1e-4);
	for (int i = 0; i < 50; i++)
		tc_rel(sb[i], sa[i], 2e-5);
	/* a load the model cannot take */
	assert_int_equal(analytic_step(b, &ld, 0), FR_EINVAL);
	assert_int_equal(analytic_step(b, &ld, NAN), FR_EINVAL);
	assert_int_equal(analytic_step(b, NULL, 1), FR_EINVAL);
	ld.flow = -1;
	assert_int_equal(analytic_step(b, &ld, 1), FR_EINVAL);
	ld.flow = st.flow;
	ld.c_in = -1;
	assert_int_equal(analytic_step(b, &ld, 1), FR_EINVAL);
	ld.c_in = 0;
	ld.stress = INFINITY;
	assert_int_equal(analytic_step(b, &ld, 1), FR_EINVAL);
	analytic_free(a);
	analytic_free(b);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_linear_slug),
		cmocka_unit_test(test_langmuir_slug),
		cmocka_unit_test(test_tiers_agree),
		cmocka_unit_test(test_tiers_converge),
		cmocka_unit_test(test_steps_compose),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
