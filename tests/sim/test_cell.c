/* test_cell.c -- the continuum tier against closed forms and the
 * paper's embedment targets. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <math.h>
#include <string.h>
#include <cmocka.h>
#include "cell.h"
#include "scene.h"
#include "err.h"
#include "tc_assert.h"

#define Q200 (200e-6 / 60.0)    /* m3/s */
#define MPA 1e6

/* The default scene with a fixed viscosity, so the closed forms need no
 * viscosity law. */
static void
base_scene(struct scene *s)
{
	scene_defaults(s);
	s->visc_auto = 0;
	s->viscosity = 1e-3;
}

static struct cell *
make(const struct scene *s)
{
	struct cell *c = NULL;
	char err[FR_ERRLEN] = "";

	assert_int_equal(cell_new(&c, s, err, sizeof(err)), 0);
	assert_non_null(c);
	return c;
}


/* Embedment equilibrium of the law, written out independently. */
static double
d_eq(const struct scene *s, double sp)
{
	return s->emb_ref * pow(sp / s->emb_stress_ref, s->emb_n)
		* pow(s->modulus / s->emb_modulus_ref, s->emb_b)
		* pow(s->emb_size_ref / s->d50, s->emb_m);
}

/* (1) no fines: dp is the Darcy value mu Q L / (W w_f k_clean) with w_f and
 * k_clean from the model's equations (one long step: embedment relaxed). */
static void
test_darcy_no_fines(void **state)
{
	struct scene s;
	struct cell *c;
	struct cell_obs o;
	struct cell_load ld = { 10 * MPA, 101325, Q200, 299.15, 0 };
	double sp = 10 * MPA - 101325, eps, w, k, dp;

	(void)state;
	base_scene(&s);
	c = make(&s);
	assert_int_equal(cell_step(c, &ld, 1e6), 0);
	cell_observe(c, &o);
	eps = sp / s.pack_modulus;      /* s' = max s' on first loading */
	w = s.pack_width * (1 - eps) - 2 * d_eq(&s, sp);
	k = s.k0 * exp(s.alpha * sp);
	dp = s.viscosity * Q200 * s.length / (s.width * w * k);
	tc_rel(o.eff_stress, sp, 1e-15);
	tc_rel(o.width, w, 1e-12);
	tc_rel(o.k_clean, k, 1e-12);
	tc_rel(o.dp, dp, 1e-12);
	tc_rel(o.conductivity, k * w, 1e-12);
	tc_rel(o.k_eff, k, 1e-12);
	tc_rel(o.porosity, 1 - (1 - s.porosity0) / (1 - eps), 1e-12);
	cell_free(c);
}

/* Hold a stress without flow (so s' = stress exactly) for `secs`. */
static void
hold(struct cell *c, double stress, double secs)
{
	struct cell_load ld = { stress, 0, 0, 299.15, 0 };

	for (double t = 0; t < secs; t += 1.0)
		assert_int_equal(cell_step(c, &ld, 1.0), 0);
}

static double
embed_at_35(double modulus, double dmin, double dmax)
{
	struct scene s;
	struct cell *c;
	struct cell_obs o;

	base_scene(&s);
	s.modulus = modulus;
	s.d_min = dmin;
	s.d_max = dmax;
	s.d50 = sqrt(dmin * dmax);
	c = make(&s);
	/* 0..35 MPa by 5, 30 min holds (§3.2) */
	for (int k = 1; k <= 7; k++)
		hold(c, 5.0 * k * MPA, 1800);
	cell_observe(c, &o);
	cell_free(c);
	return o.embed;
}

/* (2) V2 and V3. */
static void
test_embedment_targets(void **state)
{
	double e3000, e1000, e3050, e4070;

	(void)state;
	e3000 = embed_at_35(3000 * MPA, 425e-6, 850e-6);
	e1000 = embed_at_35(1000 * MPA, 425e-6, 850e-6);
	assert_true(fabs(e3000 - 0.040e-3) <= 0.004e-3);       /* V2 */
	assert_true(fabs(e1000 - 0.020e-3) <= 0.002e-3);
	e3050 = embed_at_35(2000 * MPA, 300e-6, 600e-6);
	e4070 = embed_at_35(2000 * MPA, 212e-6, 425e-6);
	/* V3: at equal stress 20/40 < 30/50 < 40/70 */
	assert_true(embed_at_35(2000 * MPA, 425e-6, 850e-6) < e3050);
	assert_true(e3050 < e4070);
}

/* V3: embedment grows with stress, step by step. */
static void
test_embedment_grows(void **state)
{
	struct scene s;
	struct cell *c;
	struct cell_obs o;
	double prev = 0;

	(void)state;
	base_scene(&s);
	c = make(&s);
	for (int k = 1; k <= 7; k++) {
		hold(c, 5.0 * k * MPA, 1800);
		cell_observe(c, &o);
		assert_true(o.embed > prev);
		prev = o.embed;
	}
	cell_free(c);
}

/* (3) embedment is plastic; width recovers only the elastic strain. */
static void
test_unloading(void **state)
{
	struct scene s;
	struct cell *c;
	struct cell_obs o3, o27, back;
	struct cell_load ld = { 0, 0, 0, 299.15, 0 };

	(void)state;
	base_scene(&s);
	c = make(&s);
	ld.stress = 3 * MPA;
	assert_int_equal(cell_step(c, &ld, 1e6), 0);
	cell_observe(c, &o3);
	ld.stress = 27 * MPA;
	assert_int_equal(cell_step(c, &ld, 1e6), 0);
	cell_observe(c, &o27);
	ld.stress = 3 * MPA;
	assert_int_equal(cell_step(c, &ld, 1e6), 0);
	cell_observe(c, &back);
	tc_rel(back.embed, o27.embed, 1e-14);
	assert_true(back.embed > o3.embed);
	assert_true(back.max_stress == 27 * MPA);
	/* w(3 back) - w(27) = w0 (1 - f_pl) (27 - 3) MPa / M_pack */
	tc_rel(back.width - o27.width, s.pack_width * (1 - s.plastic_fraction)
		  * 24 * MPA / s.pack_modulus, 1e-9);
	assert_true(back.width < o3.width);
	cell_free(c);
}

/* (4) mass balance over a schedule with injection, flow and stress changes. */
static void
test_conservation(void **state)
{
	struct scene s;
	struct cell *c;
	struct cell_obs o;
	struct cell_load ld = { 0, 101325, Q200, 299.15, 0 };

	(void)state;
	scene_defaults(&s);
	s.beta = 0.008;
	s.sigma_max = 20;       /* saturates: capture limit and blocking exercised */
	c = make(&s);
	for (int t = 0; t < 4000; t++) {
		ld.stress = (3 + 6 * (t / 800)) * MPA;
		ld.flow = (t % 1000 < 900 ? 1.0 + 0.5 * ((t / 300) % 2) : 0) * Q200;
		ld.c_in = t % 800 < 300 ? 50 * exp(-(double)(t % 800) / 30.0) : 0;
		assert_int_equal(cell_step(c, &ld, 1.0), 0);
		cell_observe(c, &o);
		if (!(fabs(o.m_in - (o.m_deposit + o.m_susp + o.m_ret + o.m_out))
		      <= 1e-12 * o.m_in))
			fail_msg("step %d: in %.17g, accounted %.17g", t, o.m_in,
				 o.m_deposit + o.m_susp + o.m_ret + o.m_out);
	}
	assert_true(o.m_in > 1e-3);     /* grams went in */
	assert_true(o.m_ret > 0 && o.m_out > 0 && o.m_deposit > 0);
	cell_free(c);
}

/* Max over the cells of |ln(c_num / c_exact)| behind the front for the
 * constant-lambda Herzig case at n cells. */
static double
herzig_error(int n, double lam)
{
	struct scene s;
	struct cell *c;
	struct cell_obs o;
	struct cell_load ld = { 0, 0, Q200, 299.15, 1.0 };
	double x[200], s1[200], s2[200], u, nd, carry, worst = 0;
	const double g = 9.80665, pi = 3.14159265358979323846;

	base_scene(&s);
	s.cells = n;
	s.lambda = lam;
	s.bridge_gain = 0;
	s.sigma_max = 1e30;
	s.adhesion = 0;
	s.beta = 0;
	c = make(&s);
	for (int t = 0; t < 10; t++)    /* 4.6 pore volumes */
		assert_int_equal(cell_step(c, &ld, 1.0), 0);
	assert_int_equal(cell_profile(c, x, s1, 200), (size_t)n);
	for (int t = 0; t < 2; t++)
		assert_int_equal(cell_step(c, &ld, 1.0), 0);
	cell_profile(c, x, s2, 200);
	cell_observe(c, &o);
	u = Q200 / (s.width * s.pack_width);
	nd = 3 * pi * s.viscosity * (u / s.porosity0) * s.d_f
		/ ((pi / 6) * (s.rho_s - s.rho_f) * g * pow(s.d_f, 3));
	carry = nd * nd / (1 + nd * nd);
	for (int i = 0; i < n; i++) {
		/* steady: dsigma/dt = lambda u c */
		double cnum = (s2[i] - s1[i]) / (lam * u * 2.0);
		double cex = ld.c_in * carry * exp(-lam * x[i]);
		double e = fabs(log(cnum / cex));
		if (e > worst)
			worst = e;
	}
	cell_free(c);
	return worst;
}

/* (5) Herzig: behind the front c = c0 exp(-lambda x).  First-order upwind
 * reaches the steady state c_i = c_{i-1} / (1 + a), a = lambda dx, so at the
 * centre x_i = (i + 1/2) dx, ln(c_num/c_exact) = a/2 - a^2/4 - lambda x a/2
 * + O(a^3): for lambda L = 2 the error is a/2 at both ends.  Tolerance
 * 0.6 a (2.4 % at N = 50, lambda = 20 1/m; 0.6 % at N = 200), and the error
 * must shrink about 4x from N = 50 to N = 200 (first order). */
static void
test_herzig(void **state)
{
	double lam = 20, e50, e200;

	(void)state;
	e50 = herzig_error(50, lam);
	e200 = herzig_error(200, lam);
	assert_true(e50 <= 0.6 * lam * (0.1 / 50));
	assert_true(e200 <= 0.6 * lam * (0.1 / 200));
	assert_true(e50 / e200 > 3.5 && e50 / e200 < 4.5);
}

/* (6) fines-free conductivity falls with stress over the lab's stages, and
 * equals k_clean w_f there. */
static void
test_conductivity_falls(void **state)
{
	struct scene s;
	struct cell *c;
	struct cell_obs o;
	struct cell_load ld = { 0, 101325, Q200, 299.15, 0 };
	double prev = INFINITY;

	(void)state;
	scene_defaults(&s);
	c = make(&s);
	for (int k = 0; k < 5; k++) {
		ld.stress = (3 + 6 * k) * MPA;
		for (int t = 0; t < 3600; t++)
			assert_int_equal(cell_step(c, &ld, 1.0), 0);
		cell_observe(c, &o);
		assert_true(o.conductivity < prev);
		tc_rel(o.conductivity, o.k_clean * o.width, 1e-12);
		prev = o.conductivity;
	}
	cell_free(c);
}

/* (7) no fines: the step skips transport.  A dt that transport would need
 * more than 1e9 sub-steps for (1e9 s) is refused with fines arriving and
 * taken without; and skipping agrees with transporting a vanishing load. */
static void
test_no_fines_skip(void **state)
{
	struct scene s;
	struct cell *a, *b;
	struct cell_obs oa, ob;
	struct cell_load ld = { 15 * MPA, 101325, Q200, 299.15, 0 };
	double w, k, sp;

	(void)state;
	base_scene(&s);
	a = make(&s);
	b = make(&s);
	assert_int_equal(cell_step(a, &ld, 1e9), 0);
	ld.c_in = 1.0;
	assert_int_equal(cell_step(b, &ld, 1e9), FR_EINVAL);
	cell_free(b);
	b = make(&s);
	ld.c_in = 0;
	assert_int_equal(cell_step(b, &ld, 1e9), 0);
	for (int t = 0; t < 100; t++) {
		struct cell_load lb;

		ld.stress = (15 + 0.1 * t) * MPA;
		ld.flow = Q200 * (1 + 0.01 * t);
		lb = ld;
		lb.c_in = 1e-300;       /* forces transport, carries no mass */
		assert_int_equal(cell_step(a, &ld, 1.0), 0);
		assert_int_equal(cell_step(b, &lb, 1.0), 0);
		cell_observe(a, &oa);
		cell_observe(b, &ob);
		assert_true(oa.m_in == 0 && oa.m_deposit == 0 && oa.m_susp == 0
			    && oa.m_ret == 0 && oa.m_out == 0 && oa.front == 0);
		tc_rel(oa.dp, ob.dp, 1e-12);
	}
	/* and dp stays analytic at the last load */
	sp = oa.eff_stress;
	k = s.k0 * exp(s.alpha * sp);
	w = oa.width;
	tc_rel(oa.dp, s.viscosity * ld.flow * s.length / (s.width * w * k), 1e-12);
	cell_free(a);
	cell_free(b);
}

/* Loads outside their domain are refused. */
static void
test_bad_load(void **state)
{
	struct scene s;
	struct cell *c;
	struct cell_load ld = { 3 * MPA, 101325, Q200, 299.15, 0 };

	(void)state;
	scene_defaults(&s);
	c = make(&s);
	assert_int_equal(cell_step(c, &ld, 0), FR_EINVAL);
	ld.flow = -1e-6;
	assert_int_equal(cell_step(c, &ld, 1), FR_EINVAL);
	ld.flow = Q200;
	ld.c_in = NAN;
	assert_int_equal(cell_step(c, &ld, 1), FR_EINVAL);
	ld.c_in = 0;
	ld.temp = 100;          /* below Vogel's 140 K pole */
	assert_int_equal(cell_step(c, &ld, 1), FR_EINVAL);
	cell_free(c);
	cell_free(NULL);
}

/* An invalid scene does not make a cell; the message names the key. */
static void
test_new_invalid(void **state)
{
	struct scene s;
	struct cell *c = (struct cell *)&s;
	char err[FR_ERRLEN] = "";

	(void)state;
	scene_defaults(&s);
	s.cfl = 0;
	assert_int_equal(cell_new(&c, &s, err, sizeof(err)), FR_ERANGE);
	assert_null(c);
	assert_non_null(strstr(err, "[numerics] cfl"));
}

/* A viscosity set on the cell replaces the scene's law: dp scales with it
 * (no fines); 0 returns to the law; a negative one is refused. */
static void
test_set_viscosity(void **state)
{
	struct scene s;
	struct cell *c;
	struct cell_obs o1, o2;
	struct cell_load ld = { 15 * MPA, 101325, Q200, 299.15, 0 };

	(void)state;
	base_scene(&s);
	c = make(&s);
	assert_int_equal(cell_step(c, &ld, 1e5), 0);
	cell_observe(c, &o1);
	assert_int_equal(cell_set_viscosity(c, 10e-3), 0);
	assert_int_equal(cell_step(c, &ld, 1e5), 0);
	cell_observe(c, &o2);
	tc_rel(o2.viscosity, 10e-3, 1e-15);
	tc_rel(o2.conductivity, o1.conductivity, 1e-4);     /* dp/2 shifts s' */
	assert_true(o2.dp > 9.9 * o1.dp);
	assert_int_equal(cell_set_viscosity(c, -1), FR_EINVAL);
	assert_int_equal(cell_set_viscosity(c, 0), 0);
	assert_int_equal(cell_step(c, &ld, 1e5), 0);
	cell_observe(c, &o2);
	tc_rel(o2.viscosity, 1e-3, 1e-15);
	cell_free(c);
}

/* The slab faces erode only above the critical velocity; above it they
 * release 2 L W m_er (1 - (u_c/u)^2), all of it, once (the largest
 * velocity seen), and the books still balance. */
static void
test_erosion(void **state)
{
	struct scene s;
	struct cell *c;
	struct cell_obs o;
	struct cell_load ld = { 0, 0, Q200, 299.15, 0 };
	double u, want;

	(void)state;
	base_scene(&s);
	s.er_mass = 0.1;
	s.er_velocity = 0.02;
	c = make(&s);
	assert_int_equal(cell_step(c, &ld, 60), 0);     /* u = 0.0167 m/s */
	cell_observe(c, &o);
	assert_true(o.m_eroded == 0 && cell_idle(c));
	ld.flow = 2 * Q200;
	for (int t = 0; t < 60; t++)
		assert_int_equal(cell_step(c, &ld, 1), 0);
	cell_observe(c, &o);
	u = 2 * Q200 / (s.width * o.width);
	want = 2 * s.length * s.width * s.er_mass * (1 - pow(s.er_velocity / u, 2));
	tc_rel(o.m_eroded, want, 1e-9);
	tc_rel(o.m_eroded, o.m_susp + o.m_ret + o.m_out + o.m_deposit, 1e-12);
	ld.flow = Q200;                                 /* slower: nothing more */
	assert_int_equal(cell_step(c, &ld, 60), 0);
	cell_observe(c, &o);
	tc_rel(o.m_eroded, want, 1e-9);
	cell_free(c);
}

/* Settled once: the embedment jumps to its equilibrium and the mechanics
 * stay frozen whatever the stress does, until thawed. */
static void
test_settle_freeze(void **state)
{
	struct scene s;
	struct cell *c;
	struct cell_obs o;
	struct cell_load ld = { 15 * MPA, 0, 0, 299.15, 0 };

	(void)state;
	base_scene(&s);
	c = make(&s);
	cell_settle(c, &ld);
	assert_int_equal(cell_step(c, &ld, 1), 0);
	cell_observe(c, &o);
	tc_rel(o.embed, d_eq(&s, 15 * MPA), 1e-12);
	ld.stress = 30 * MPA;
	assert_int_equal(cell_step(c, &ld, 1e4), 0);
	cell_observe(c, &o);
	tc_rel(o.embed, d_eq(&s, 15 * MPA), 1e-12);
	tc_rel(o.eff_stress, 15 * MPA, 1e-12);
	cell_freeze(c, 0);
	assert_int_equal(cell_step(c, &ld, 1e5), 0);
	cell_observe(c, &o);
	tc_rel(o.embed, d_eq(&s, 30 * MPA), 1e-9);
	cell_free(c);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_darcy_no_fines),
		cmocka_unit_test(test_embedment_targets),
		cmocka_unit_test(test_embedment_grows),
		cmocka_unit_test(test_unloading),
		cmocka_unit_test(test_conservation),
		cmocka_unit_test(test_herzig),
		cmocka_unit_test(test_conductivity_falls),
		cmocka_unit_test(test_no_fines_skip),
		cmocka_unit_test(test_bad_load),
		cmocka_unit_test(test_new_invalid),
		cmocka_unit_test(test_set_viscosity),
		cmocka_unit_test(test_erosion),
		cmocka_unit_test(test_settle_freeze),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
