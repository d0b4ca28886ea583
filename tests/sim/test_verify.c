/* test_verify.c -- verification of the continuum scheme against the
 * answers of sim/PHYSICS.md §6: Herzig's constant-lambda filtration, the
 * observed order of the scheme, conservation of fines over a whole
 * schedule, time-step independence, Kozeny-Carman consistency. */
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
#include "cell.h"
#include "scene.h"
#include "err.h"
#include "tc.h"

#define Q200 (200e-6 / 60.0)
#define NMAX 800


/* Constant lambda, no blocking, no damage, no bridging, fixed viscosity,
 * no stress: u and phi are the scene's own. */
static void
herzig_scene(struct scene *s, int n, double lam)
{
	scene_defaults(s);
	s->visc_auto = 0;
	s->viscosity = 1e-3;
	s->cells = n;
	s->lambda = lam;
	s->bridge_gain = 0;
	s->sigma_max = 1e30;
	s->adhesion = 0;
	s->beta = 0;
}

static double
carry_of(const struct scene *s)
{
	struct law l;

	law_init(&l, s);
	return law_carry(law_drag(&l, s, s->viscosity,
				  Q200 / (s->width * s->pack_width * s->porosity0)));
}

/* Max over the cells of |ln(c_num / c_exact)| at steady state, c from the
 * capture rate between two times (dsigma/dt = lambda u c). */
static double
steady_error(int n, double lam)
{
	struct scene s;
	struct cell *c;
	struct cell_load ld = { 0, 0, Q200, 299.15, 1.0 };
	static double x[NMAX], s1[NMAX], s2[NMAX];
	double u, worst = 0, c0;

	herzig_scene(&s, n, lam);
	assert_int_equal(cell_new(&c, &s, NULL, 0), 0);
	for (int t = 0; t < 10; t++)
		assert_int_equal(cell_step(c, &ld, 1.0), 0);
	cell_profile(c, x, s1, NMAX);
	assert_int_equal(cell_step(c, &ld, 2.0), 0);
	cell_profile(c, x, s2, NMAX);
	u = Q200 / (s.width * s.pack_width);
	c0 = ld.c_in * carry_of(&s);
	for (int i = 0; i < n; i++) {
		double e = fabs(log((s2[i] - s1[i]) / (lam * u * 2.0) / (c0 * exp(-lam * x[i]))));

		worst = e > worst ? e : worst;
	}
	cell_free(c);
	return worst;
}

/* The scheme is first-order upwind: the observed order of the steady
 * Herzig profile is 1 (0.9..1.1) as the grid halves from 25 to 400 cells,
 * and the error itself stays within 0.6 lambda dx. */
static void
test_observed_order(void **state)
{
	double lam = 20, e[5];
	int n[5] = { 25, 50, 100, 200, 400 };

	(void)state;
	for (int k = 0; k < 5; k++) {
		e[k] = steady_error(n[k], lam);
		assert_true(e[k] <= 0.6 * lam * 0.1 / n[k]);
	}
	for (int k = 0; k < 4; k++) {
		double p = log2(e[k] / e[k + 1]);

		if (!(p > 0.9 && p < 1.1))
			fail_msg("order %.3f between %d and %d cells", p, n[k], n[k + 1]);
	}
}

/* Herzig behind the front: sigma = lambda c0 (u t - phi x) e^{-lambda x};
 * at 800 cells the first-order scheme is within 2 % (lambda x lambda dx /
 * 2 plus a cell of front smear, which has long left the cell). */
static void
test_herzig_transient(void **state)
{
	struct scene s;
	struct cell *c;
	struct cell_load ld = { 0, 0, Q200, 299.15, 1.0 };
	static double x[NMAX], sg[NMAX];
	double lam = 20, u, c0, t = 12.0;

	(void)state;
	herzig_scene(&s, NMAX, lam);
	assert_int_equal(cell_new(&c, &s, NULL, 0), 0);
	assert_int_equal(cell_step(c, &ld, t), 0);
	cell_profile(c, x, sg, NMAX);
	u = Q200 / (s.width * s.pack_width);
	c0 = ld.c_in * carry_of(&s);
	assert_true(u * t / s.porosity0 > 2 * s.length);   /* the front passed */
	for (int i = 0; i < NMAX; i++) {
		double want = lam * c0 * (u * t - s.porosity0 * x[i]) * exp(-lam * x[i]);

		if (!(fabs(sg[i] - want) <= 0.02 * want))
			fail_msg("cell %d: sigma %.6g, Herzig %.6g", i, sg[i], want);
	}
	cell_free(c);
}

/* The impedance J = dp / dp_clean grows linearly with the injected volume
 * (constant lambda and damage, no blocking): equal increments over equal
 * times once the suspension is steady, to 1e-6. */
static void
test_impedance_linear(void **state)
{
	struct scene s;
	struct cell *c;
	struct cell_obs o;
	struct cell_load ld = { 0, 0, Q200, 299.15, 1.0 };
	double j[3];

	(void)state;
	herzig_scene(&s, 100, 50);
	s.beta = 0.05;
	assert_int_equal(cell_new(&c, &s, NULL, 0), 0);
	for (int k = 0; k < 3; k++) {
		assert_int_equal(cell_step(c, &ld, 10.0), 0);
		cell_observe(c, &o);
		j[k] = o.dp;
	}
	if (!(fabs((j[2] - j[1]) - (j[1] - j[0])) <= 1e-6 * (j[2] - j[1])))
		fail_msg("dp %.12g %.12g %.12g: not linear", j[0], j[1], j[2]);
	cell_free(c);
}

/* Fines mass, m_in + m_eroded = deposit + suspended + retained + out, to
 * 1e-12 relative at every step of whole schedules: the five stages of
 * v1-fines.ini (saturation, deposit) and the rate series at 300 mL/min
 * (erosion of the faces). */
static void
conserve(const char *rel, const char *flow2)
{
	struct scene s;
	struct cell *c;
	struct cell_obs o;
	char path[600], err[FR_ERRLEN] = "";

	tc_src(rel, path, sizeof path);
	if (scene_load(&s, path, err, sizeof(err)) != 0)
		fail_msg("%s", err);
	if (flow2 != NULL)
		assert_int_equal(scene_set(&s, "stage 2", "flow", flow2, err, sizeof(err)), 0);
	assert_int_equal(cell_new(&c, &s, err, sizeof(err)), 0);
	for (int i = 0; i < s.sched.n; i++) {
		const struct scene_stage *st = &s.sched.st[i];
		struct cell_load ld = { st->stress, st->p_out, st->flow, st->temp, 0 };

		cell_set_viscosity(c, st->visc_mode == 2 ? st->viscosity : 0);
		for (double t = 0; t < st->hold && t < 900; t += 0.5) {
			ld.c_in = t < st->injection ? scene_fines_conc(&s, st->fines) : 0;
			assert_int_equal(cell_step(c, &ld, 0.5), 0);
			cell_observe(c, &o);
			if (!(fabs(o.m_in + o.m_eroded - (o.m_deposit + o.m_susp + o.m_ret + o.m_out))
			      <= 1e-12 * (o.m_in + o.m_eroded)))
				fail_msg("%s stage %d t %g: in %.17g, accounted %.17g", rel,
					 i + 1, t, o.m_in + o.m_eroded,
					 o.m_deposit + o.m_susp + o.m_ret + o.m_out);
		}
	}
	assert_true(o.m_in > 0 && o.m_ret > 0);
	cell_free(c);
}

static void
test_conservation_schedule(void **state)
{
	(void)state;
	conserve("etc/scenes/v1-fines.ini", NULL);
	conserve("etc/scenes/v6-rate.ini", "300 mL/min");
}

/* The time step: in the linear regime the time-integrated upwind result
 * does not depend on the sub-step (F_out = F_in / (1 + lambda dx) per
 * cell), so halving the Courant number changes nothing beyond round-off;
 * at cfl = 1 no account goes negative. */
static void
test_time_step(void **state)
{
	struct scene s;
	struct cell *a, *b;
	struct cell_obs oa, ob;
	struct cell_load ld = { 0, 0, Q200, 299.15, 5.0 };
	double sg[50];

	(void)state;
	herzig_scene(&s, 50, 10);
	assert_int_equal(cell_new(&a, &s, NULL, 0), 0);
	s.cfl = 0.3;
	assert_int_equal(cell_new(&b, &s, NULL, 0), 0);
	assert_int_equal(cell_step(a, &ld, 2.0), 0);
	assert_int_equal(cell_step(b, &ld, 2.0), 0);
	ld.c_in = 0;
	assert_int_equal(cell_step(a, &ld, 120.0), 0);
	assert_int_equal(cell_step(b, &ld, 120.0), 0);
	cell_observe(a, &oa);
	cell_observe(b, &ob);
	assert_true(oa.m_susp < 1e-15 && ob.m_susp < 1e-15);
	if (!(fabs(oa.m_out - ob.m_out) <= 1e-9 * oa.m_out))
		fail_msg("m_out %.17g (cfl 0.9) vs %.17g (cfl 0.3)", oa.m_out, ob.m_out);
	cell_free(a);
	cell_free(b);
	s.cfl = 1;
	s.sigma_max = 5;
	s.lambda = 200;
	assert_int_equal(cell_new(&a, &s, NULL, 0), 0);
	ld.c_in = 20;
	assert_int_equal(cell_step(a, &ld, 30.0), 0);
	cell_observe(a, &oa);
	cell_profile(a, NULL, sg, 50);
	assert_true(oa.m_susp >= 0 && oa.m_out >= 0);
	for (int i = 0; i < 50; i++)
		assert_true(sg[i] >= 0 && sg[i] <= 5 * (1 + 1e-12));
	cell_free(a);
}

/* Kozeny-Carman, k = phi^3 d^2 / (180 (1 - phi)^2) at d50 and the pack's
 * porosity: the default pack (400 D, phi 0.36, 20/40) lies within a factor
 * 2 of it (KC's constant runs 150..180 and a sieved sand's effective
 * diameter sits above d50), and KC's d^2 scaling is what the 50/70 scenes
 * use (149 D from 850 D). */
static void
test_kozeny_carman(void **state)
{
	struct scene s, v;
	char path[600], err[FR_ERRLEN] = "";
	double kc, kc50;
	double phi, d;

	(void)state;
	scene_defaults(&s);
	phi = s.porosity0;
	d = s.d50;
	kc = phi * phi * phi * d * d / (180 * (1 - phi) * (1 - phi));
	if (!(s.k0 / kc > 0.5 && s.k0 / kc < 2))
		fail_msg("default k0 %.4g D vs Kozeny-Carman %.4g D", s.k0 / 9.869233e-13,
			 kc / 9.869233e-13);
	tc_src("etc/scenes/v5-viscosity.ini", path, sizeof path);
	assert_int_equal(scene_load(&v, path, err, sizeof(err)), 0);
	tc_src("etc/scenes/paper.ini", path, sizeof path);
	assert_int_equal(scene_load(&s, path, err, sizeof(err)), 0);
	kc50 = s.k0 * (v.d50 / s.d50) * (v.d50 / s.d50);
	assert_true(fabs(v.k0 - kc50) <= 0.01 * kc50);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_observed_order),
		cmocka_unit_test(test_herzig_transient),
		cmocka_unit_test(test_impedance_linear),
		cmocka_unit_test(test_conservation_schedule),
		cmocka_unit_test(test_time_step),
		cmocka_unit_test(test_kozeny_carman),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
