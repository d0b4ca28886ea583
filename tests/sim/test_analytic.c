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
#include "dem.h"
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

/* ---- the hertz laws (analytic.h) ---- */

#define PI_ 3.14159265358979323846

/* got within tol of want, absolutely. */
static void
abs_near(double got, double want, double tol)
{
	if (!(fabs(got - want) <= tol))
		fail_msg("got %.17g, want %.17g (abs tol %g)", got, want, tol);
}

#define NU2 (1.0 - 0.25 * 0.25)         /* the dem tier's Poisson's ratio */

static void
hertz_scene(struct scene *s, double spread)
{
	scene_defaults(s);
	s->emb_law = SCENE_EMB_HERTZ;
	s->emb_spread = spread;
	s->emb_growth = 0;
	s->pack_law = SCENE_PACK_PAPER;
}

/* The stress at which a contact of the mean force F = s' D^2 / c has a
 * mean Hertz pressure F / (pi a^2) of H, by bisection on Hertz's own
 * formulas (a = sqrt(R d), F = 4/3 E* sqrt(R) d^1.5), not the law's
 * closed form. */
static double
onset_by_hertz(const struct scene *s)
{
	double ystar = 1.0 / (NU2 / s->modulus + NU2 / s->rock_modulus);
	double h = s->hardness * s->ucs, r = s->d50 / 2, lo = 1e3, hi = 1e9;

	for (int i = 0; i < 200; i++) {
		double sp = sqrt(lo * hi), f = sp * s->d50 * s->d50 / s->emb_contacts;
		double d = pow(3.0 * f / (4.0 * ystar * sqrt(r)), 2.0 / 3.0);

		if (f / (PI_ * r * d) > h)
			hi = sp;
		else
			lo = sp;
	}
	return sqrt(lo * hi);
}

/* No dent until the mean contact pressure reaches the hardness; at w = 0
 * the dent above it is the DEM's slab law's (dem_slab_force) for one
 * grain pressed by the mean force; the law is continuous at the onset. */
static void
test_hertz_onset(void **state)
{
	struct scene s;
	double sy, ystar, h, r;

	(void)state;
	hertz_scene(&s, 0.0);
	sy = law_embedment_onset(&s);
	tc_rel(sy, onset_by_hertz(&s), 1e-9);
	/* the paper's 20/40 on 2000 MPa grains and the 15 MPa rock: ~10 MPa */
	assert_true(sy > 5e6 && sy < 20e6);
	assert_true(law_embedment(&s, sy * (1 - 1e-9)) == 0.0);
	assert_true(law_embedment(&s, 0.5 * sy) == 0.0);
	/* continuity at the onset: the dent grows from 0 at slope k_s */
	abs_near(law_embedment(&s, sy * (1 + 1e-6)),
			  law_embedment_slope(&s) * sy * 1e-6, 1e-15);
	ystar = 1.0 / (NU2 / s.modulus + NU2 / s.rock_modulus);
	h = s.hardness * s.ucs;
	r = s.d50 / 2;
	for (double k = 1.2; k < 6; k *= 1.7) {
		double sp = k * sy, f = sp * s.d50 * s.d50 / s.emb_contacts, lo = 0, hi = r;
		double dp = 0, a, u;

		/* the approach at which the slab's loading curve carries f */
		for (int i = 0; i < 200; i++) {
			double mid = 0.5 * (lo + hi), p = 0;

			if (dem_slab_force(r, ystar, h, mid, &p, &a, &u) > f)
				hi = mid;
			else
				lo = mid;
		}
		dem_slab_force(r, ystar, h, 0.5 * (lo + hi), &dp, &a, &u);
		tc_rel(law_embedment(&s, sp), dp, 1e-9);
	}
}

/* Spread contact forces: the strongest (1 + w) yields first, every one
 * has above s_y / (1 - w), and the mean over the dented is continuous at
 * both ends; above both it is the w = 0 law. */
static void
test_hertz_spread(void **state)
{
	struct scene s, s0;
	double sy, ks, lo, hi, e = 1e-7;

	(void)state;
	hertz_scene(&s, 0.4);
	hertz_scene(&s0, 0.0);
	sy = law_embedment_onset(&s);
	ks = law_embedment_slope(&s);
	lo = sy / 1.4;
	hi = sy / 0.6;
	assert_true(law_embedment(&s, lo * (1 - e)) == 0.0);
	abs_near(law_embedment(&s, lo * (1 + e)), 0.0, 1e-12);
	assert_true(law_embedment(&s, lo * (1 + 1e-3)) > 0.0);
	tc_rel(law_embedment(&s, hi * (1 - e)), law_embedment(&s, hi * (1 + e)), 1e-6);
	tc_rel(law_embedment(&s, hi * (1 + e)), ks * (hi - sy), 1e-6);
	tc_rel(law_embedment(&s, 2 * hi), law_embedment(&s0, 2 * hi), 1e-12);
	/* the dented mean lies above the single contact's below s_y / (1 - w) */
	assert_true(law_embedment(&s, sy) > law_embedment(&s0, sy));
	/* linear in the grain size (the onset does not depend on it) */
	s0.d50 *= 2;
	tc_rel(law_embedment(&s0, 3 * sy), 2 * ks * 2 * sy, 1e-12);
	/* more contacts on the face: a later onset, a smaller slope */
	s.emb_growth = 5;
	tc_rel(law_embedment_onset_at(&s, 0.1), 1.5 * sy, 1e-12);
	tc_rel(law_embedment_slope_at(&s, 0.1), ks / 1.5, 1e-12);
}

/* The default is the paper's law, exactly as before the choice existed. */
static void
test_paper_law_default(void **state)
{
	struct scene s;
	double sp = 21e6;

	(void)state;
	scene_defaults(&s);
	assert_int_equal(s.emb_law, SCENE_EMB_PAPER);
	assert_int_equal(s.pack_law, SCENE_PACK_PAPER);
	assert_true(law_embedment(&s, sp) == s.emb_ref * pow(sp / s.emb_stress_ref, s.emb_n)
		    * pow(s.modulus / s.emb_modulus_ref, s.emb_b)
		    * pow(s.emb_size_ref / s.d50, s.emb_m));
	assert_true(law_pack_strain(&s, sp) == sp / s.pack_modulus);
	assert_true(law_k_clean(&s, sp, 0.02) == s.k0 * exp(s.alpha * sp));
}

/* The hertz pack: a column of equal spheres pressed by F = s' D^2 has the
 * strain (1.5 s'/E*)^(2/3) (Hertz, E* = E / (2 (1 - nu^2))); the
 * permeability is Kozeny-Carman's of the porosity it leaves, and its
 * alpha at small strain follows the grain modulus as E^(-2/3). */
static void
test_hertz_pack(void **state)
{
	struct scene s;
	double estar, d, r, f, sp = 12e6, eps, phi, k, a1, a3, h = 1e3;

	(void)state;
	scene_defaults(&s);
	s.pack_law = SCENE_PACK_HERTZ;
	s.compaction = pow(1.5, 2.0 / 3.0);
	estar = s.modulus / (2 * NU2);
	r = s.d50 / 2;
	f = sp * s.d50 * s.d50;
	/* two spheres of radius r: R_eff = r / 2, F = 4/3 E* sqrt(R_eff) d^1.5 */
	d = pow(3 * f / (4 * estar * sqrt(r / 2)), 2.0 / 3.0);
	tc_rel(law_pack_strain(&s, sp), d / s.d50, 1e-12);
	s.compaction_off = -0.01;
	tc_rel(law_pack_strain(&s, sp), d / s.d50 - 0.01, 1e-12);
	tc_rel(law_pack_strain(&s, 0), -0.01, 1e-12);
	s.compaction_off = 0;
	eps = law_pack_strain(&s, sp);
	phi = 1 - (1 - s.porosity0) / (1 - eps);
	k = s.k0 * pow(phi / s.porosity0, 3) * pow((1 - s.porosity0) / (1 - phi), 2);
	tc_rel(law_k_clean(&s, sp, eps), k, 1e-12);
	/* alpha = d ln k / ds' at a small stress against the closed form */
	sp = 0.05e6;
	a1 = (log(law_k_clean(&s, sp + h, law_pack_strain(&s, sp + h)))
	      - log(law_k_clean(&s, sp - h, law_pack_strain(&s, sp - h)))) / (2 * h);
	tc_rel(a1, -(3 * (1 - s.porosity0) / s.porosity0 + 2) * (2.0 / 3.0)
			  * s.compaction * pow(estar, -2.0 / 3.0) * pow(sp, -1.0 / 3.0), 0.02);
	s.modulus *= 3;
	a3 = (log(law_k_clean(&s, sp + h, law_pack_strain(&s, sp + h)))
	      - log(law_k_clean(&s, sp - h, law_pack_strain(&s, sp - h)))) / (2 * h);
	tc_rel(a1 / a3, pow(3.0, 2.0 / 3.0), 0.01);
}

/* Both tiers run the law the scene chose: the analytic tier's settled
 * embedment and width are the laws' at the stage's s'. */
static void
test_hertz_in_tiers(void **state)
{
	struct scene s;
	struct analytic *a;
	struct cell_obs o;
	double sp, eps;

	(void)state;
	hertz_scene(&s, 0.3);
	s.pack_law = SCENE_PACK_HERTZ;
	s.emb_growth = 2;
	s.sched.n = 1;
	s.sched.st[0].stress = 25e6;
	s.sched.st[0].flow = 0;
	s.sched.st[0].hold = 100 * s.emb_time;
	assert_int_equal(analytic_new(&a, &s, NULL, 0), 0);
	assert_int_equal(analytic_stage(a, &s.sched.st[0]), 0);
	analytic_observe(a, &o);
	sp = s.sched.st[0].stress - s.sched.st[0].p_out;
	eps = law_pack_strain(&s, sp);
	tc_rel(o.embed, law_embedment(&s, sp), 1e-9);
	assert_true(o.embed > 0);
	tc_rel(o.width, s.pack_width * (1 - eps) - 2 * o.embed, 1e-12);
	tc_rel(o.k_clean, law_k_clean(&s, sp, eps), 1e-12);
	analytic_free(a);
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
		cmocka_unit_test(test_hertz_onset),
		cmocka_unit_test(test_hertz_spread),
		cmocka_unit_test(test_paper_law_default),
		cmocka_unit_test(test_hertz_pack),
		cmocka_unit_test(test_hertz_in_tiers),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
