/* test_erosion.c -- the slab faces' loose fines (sim/cfd/erosion.h) and
 * their release on the cfd-dem tier ([rock] erosion = on):
 *   - the torque balance against a value worked by hand (below), its
 *     d^(-4/3) scaling, and the moment at the critical shear equal to the
 *     adhesion's from O'Neill's force and Goldman-Cox-Brenner's torque
 *     written out afresh;
 *   - the released share: a step for one size, 1/2 at the median's
 *     critical shear, the normal's one-sigma value one sigma_g up;
 *   - the wall shear R_h |grad p| against the fluid's force balance;
 *   - the books of a release: released = inventory x area x share,
 *     eroded = parcels x m_parcel, eroded + waiting = released, no more at
 *     a shear already seen; bad input refused, nothing changed;
 *   - fines_add_wall: the parcels land in the wall cell, d_f / 2 off the
 *     face, outside the grains; a cell off the faces is refused;
 *   - on the tier (a 5 d50 RVE of the paper's 20/40): the books close
 *     exactly with the eroded mass as a source (inlet + eroded = deposit
 *     + suspended + retained + out), off erodes nothing, the eroded mass
 *     is at most the skin and, like the released mass, converges with
 *     the parcel count (the error within one parcel).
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
#include "erosion.h"
#include "fines.h"
#include "tier.h"
#include "scene.h"
#include "err.h"
#include "tc.h"
#include "tc_assert.h"
#include "tc_packcache.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* A 10 um silica fine (E 72 GPa, nu 0.17) on a 3 GPa face (nu 0.25), A
 * 1e-20 J, z0 0.4 nm. */
static struct erosion_params
params(void)
{
	struct erosion_params p;

	memset(&p, 0, sizeof(p));
	p.n[0] = 4;
	p.n[1] = 2;
	p.n[2] = 3;
	p.hi[0] = 4e-3;
	p.hi[1] = 2e-3;
	p.hi[2] = 3e-3;
	p.d_m = 10e-6;
	p.sigma_g = 2.5;
	p.hamaker = 1e-20;
	p.z0 = 0.4e-9;
	p.e_fine = 72e9;
	p.nu_fine = 0.17;
	p.e_wall = 3e9;
	p.nu_wall = 0.25;
	p.inventory = 0.03;
	return p;
}

/* By hand, for the fine above (a = 5 um):
 *   F_A = A d / (12 z0^2) = 1e-20 x 1e-5 / (12 x 1.6e-19) = 5.2083e-8 N
 *   1/E* = (1 - 0.17^2) / 72e9 + (1 - 0.25^2) / 3e9 = 3.25988e-10 /Pa,
 *   E* = 3.06760e9 Pa, K = 4/3 E* = 4.09014e9 Pa
 *   a_c = (F_A a / K)^(1/3) = (6.3669e-23)^(1/3) = 3.99310e-8 m
 *   C_M = 6 x 1.7009 + 4 x 0.944 = 13.9814
 *   tau_c = F_A a_c / (C_M pi a^3) = 2.07977e-15 / 5.49056e-15 = 0.378790 Pa */
static void
test_torque_hand(void **state)
{
	struct erosion_params p = params();
	double a = 5e-6, mu = 1e-3, tc, g, f, t;

	(void)state;
	tc_rel_what("Hamaker", erosion_adhesion(10e-6, 1e-20, 0.4e-9), 5.2083333e-8, 1e-7);
	tc_rel_what("DMT contact radius", erosion_contact_radius(10e-6, 5.2083333e-8, 72e9,
		    0.17, 3e9, 0.25), 3.993101e-8, 1e-6);
	tc = erosion_tau_crit(&p, 10e-6);
	tc_rel_what("critical wall shear", tc, 0.378790, 1e-5);
	/* the moment about the contact at that shear, from the two laws */
	g = tc / mu;
	f = 1.7009 * 6 * M_PI * mu * a * (g * a);
	t = 0.944 * 4 * M_PI * mu * a * a * a * g;
	tc_rel_what("moment = adhesion's", f * a + t, 5.2083333e-8 * 3.993101e-8, 1e-6);
	/* tau_c ~ d^(-4/3): twice the size, 2^(-4/3) the shear */
	tc_rel_what("d^(-4/3)", erosion_tau_crit(&p, 20e-6) / tc, pow(2.0, -4.0 / 3.0), 1e-12);
	/* no adhesion: nothing holds */
	assert_true(erosion_adhesion(10e-6, 0.0, 0.4e-9) == 0.0);
}

static void
test_share(void **state)
{
	struct erosion_params p = params();
	double tc = erosion_tau_crit(&p, p.d_m), prev = 0.0;

	(void)state;
	tc_rel_what("half at the median's shear", erosion_share(&p, tc), 0.5, 1e-12);
	/* d_c = d_m sigma_g (one sigma up) at tau = tc sigma_g^(-4/3): the
	 * normal's upper tail beyond one sigma */
	tc_rel_what("one sigma", erosion_share(&p, tc * pow(2.5, -4.0 / 3.0)),
		    0.5 * erfc(1.0 / sqrt(2.0)), 1e-9);
	for (double tau = tc / 100; tau < tc * 100; tau *= 1.3) {
		double f = erosion_share(&p, tau);

		assert_true(f >= prev && f <= 1.0);
		prev = f;
	}
	assert_true(erosion_share(&p, 0.0) == 0.0);
	p.sigma_g = 1.0;        /* one size: a step */
	assert_true(erosion_share(&p, tc * 0.999) == 0.0);
	assert_true(erosion_share(&p, tc * 1.001) == 1.0);
}

static void
test_wall_shear(void **state)
{
	double alpha = 0.4, d = 250e-6, gp = 1e6, tau;

	(void)state;
	tau = erosion_wall_shear(alpha, d, gp);
	tc_rel_what("R_h |grad p|", tau, 0.4 * 250e-6 / (6 * 0.6) * 1e6, 1e-12);
	/* the force balance: the pressure force on the fluid, alpha |grad p|,
	 * is the shear on the grains' surface per volume, 6 (1 - alpha) / d */
	tc_rel_what("force balance", tau * 6 * (1 - alpha) / d, alpha * gp, 1e-12);
	assert_true(erosion_wall_shear(1.0, d, gp) == 0.0);
	assert_true(erosion_wall_shear(alpha, d, -gp) == tau);
}

static void
test_release_books(void **state)
{
	struct erosion_params p = params();
	char err[FR_ERRLEN] = "";
	struct erosion *e = erosion_new(&p, err, sizeof err);
	struct erosion_books b;
	double tc = erosion_tau_crit(&p, p.d_m), tau[16], area = 1e-3 * 1e-3, mp = 1e-9;
	long n[16], k;
	int top;

	(void)state;
	assert_non_null(e);
	assert_int_equal(erosion_nwall(e), 16);
	assert_int_equal(erosion_wall_cell(e, 3, &top), 3);
	assert_int_equal(top, 0);
	assert_int_equal(erosion_wall_cell(e, 9, &top), 1 + 8 * 2);
	assert_int_equal(top, 1);
	for (int w = 0; w < 16; w++)
		tau[w] = tc;    /* half of every skin */
	k = erosion_release(e, tau, mp, n, err, sizeof err);
	erosion_books(e, &b);
	tc_rel_what("inventory", b.inventory, 16 * area * 0.03, 1e-12);
	tc_rel_what("released", b.released, 0.5 * b.inventory, 1e-12);
	tc_rel_what("eroded in parcels", b.eroded, (double)k * mp, 1e-12);
	tc_rel_what("eroded + waiting", b.eroded + b.waiting, b.released, 1e-12);
	/* under one parcel waits, over all the cells */
	assert_true(b.waiting >= 0.0 && b.waiting < mp);
	assert_int_equal(k, (long)floor(b.released / mp + 1e-9));
	tc_rel_what("mean shear", b.tau_mean, tc, 1e-12);
	tc_rel_what("first shear", b.tau_first, tc, 1e-12);
	{
		/* each cell's parcels within one of its own mass */
		double cell = 0.5 * area * 0.03 / mp;

		for (int w = 0; w < 16; w++)
			assert_true(fabs((double)n[w] - cell) <= 1.0 + 1e-9);
	}
	/* the same shear again: nothing more, and the waiting stays */
	assert_int_equal(erosion_release(e, tau, mp, n, err, sizeof err), 0);
	/* more shear in one cell: only its newly exceeded share */
	tau[5] = 10 * tc;
	k = erosion_release(e, tau, mp, n, err, sizeof err);
	erosion_books(e, &b);
	tc_rel_what("one cell more", b.released, (15 * 0.5 + erosion_share(&p, 10 * tc))
		    * area * 0.03, 1e-12);
	tc_rel_what("books", b.eroded + b.waiting, b.released, 1e-12);
	assert_true(k > 0 && n[5] >= k - 1 && b.waiting < mp);
	/* bad input: refused, nothing changed */
	tau[2] = -1.0;
	assert_int_equal(erosion_release(e, tau, mp, n, err, sizeof err), FR_EINVAL);
	assert_non_null(strstr(err, "wall shear -1 Pa"));
	tau[2] = NAN;
	assert_int_equal(erosion_release(e, tau, mp, n, err, sizeof err), FR_EINVAL);
	tau[2] = tc;
	assert_int_equal(erosion_release(e, tau, 0.0, n, err, sizeof err), FR_EINVAL);
	{
		struct erosion_books c;

		erosion_books(e, &c);
		assert_memory_equal(&b, &c, sizeof(b));
	}
	erosion_free(e);
	p.sigma_g = 0.5;
	assert_null(erosion_new(&p, err, sizeof err));
	assert_non_null(strstr(err, "sigma_g 0.5"));
	erosion_free(NULL);
}

/* fines_add_wall on a handle with a few grains resting on the bottom face. */
static void
test_add_wall(void **state)
{
	double gx[3] = { 0.5e-3, 1.5e-3, 2.5e-3 }, gy[3] = { 0.5e-3, 0.5e-3, 1.5e-3 };
	double gz[3] = { 0.3e-3, 0.3e-3, 2.7e-3 }, gr[3] = { 0.3e-3, 0.3e-3, 0.3e-3 };
	struct cfd_pack pk = { 3, gx, gy, gz, gr, { 0, 0, 0 }, { 4e-3, 2e-3, 3e-3 }, { 0, 1, 0 } };
	struct fines_params fp;
	struct fines_books b;
	char err[FR_ERRLEN] = "";
	struct fines *f;
	const struct fines_parcel *pp;
	size_t np, got = 0;

	(void)state;
	memset(&fp, 0, sizeof(fp));
	fp.n[0] = 4;
	fp.n[1] = 2;
	fp.n[2] = 3;
	fp.hi[0] = 4e-3;
	fp.hi[1] = 2e-3;
	fp.hi[2] = 3e-3;
	fp.periodic[1] = 1;
	fp.mu = 1e-3;
	fp.rho = 1000;
	fp.d_f = 10e-6;
	fp.rho_f = 2650;
	fp.m_parcel = 1e-9;
	fp.capacity = 256;
	fp.seed = 7;
	assert_non_null(f = fines_new(&fp, &pk, err, sizeof err));
	/* cell 0 (bottom, under grain 0) and cell 1 + 8 x 2 = 17 (top) */
	assert_int_equal(fines_add_wall(f, 0, 40, err, sizeof err), 40);
	assert_int_equal(fines_add_wall(f, 17, 30, err, sizeof err), 30);
	assert_int_equal(fines_add_wall(f, 9, 1, err, sizeof err), FR_EINVAL);
	assert_non_null(strstr(err, "layer 1"));
	assert_int_equal(fines_add_wall(f, 0, 1000, err, sizeof err), FR_ERANGE);
	fines_books(f, &b);
	assert_int_equal(b.injected, 70);
	pp = fines_parcels(f, &np);
	for (size_t i = 0; i < np; i++) {
		const double *x = pp[i].x;

		if (pp[i].state == FINES_FREE)
			continue;
		got++;
		if (x[2] < 1.5e-3) {
			assert_true(x[0] >= 0 && x[0] < 1e-3 && x[1] >= 0 && x[1] < 1e-3);
			tc_rel_what("d_f / 2 off the bottom", x[2], 5e-6, 1e-6);
		} else {
			assert_true(x[0] >= 1e-3 && x[0] < 2e-3 && x[1] >= 0 && x[1] < 1e-3);
			tc_rel_what("d_f / 2 off the top", 3e-3 - x[2], 5e-6, 1e-6);
		}
		for (int g = 0; g < 3; g++) {
			double dx = x[0] - gx[g], dy = x[1] - gy[g], dz = x[2] - gz[g];
			double R = gr[g] + 5e-6;

			assert_true(dx * dx + dy * dy + dz * dz >= R * R);
		}
	}
	assert_int_equal(got, 70);
	fines_free(f);
}

/* The paper's cell, 20/40, a 5 d50 RVE, one stage at 15 MPa and 200
 * mL/min of 1 mPa.s brine: inj s of 4 % fines (0: none), hold s. */
static void
run_stage(struct cell_obs *o, const char *erosion, const char *parcels, double inj,
	  double hold, struct sim_tally *ta)
{
	struct scene s;
	struct sim_tier *t = NULL;
	struct scene_stage st;
	struct sim_stage sg = { .st = &st, .mu = 1e-3, .settle = false };
	char err[FR_ERRLEN] = "";

	scene_defaults(&s);
	assert_int_equal(scene_set(&s, "grains", "rve", "5", err, sizeof err), 0);
	assert_int_equal(scene_set(&s, "rock", "erosion", erosion, err, sizeof err), 0);
	assert_int_equal(scene_set(&s, "fines", "parcels", parcels, err, sizeof err), 0);
	assert_int_equal(scene_validate(&s, err, sizeof err), 0);
	st = s.sched.st[0];
	st.stress = 15e6;
	st.flow = 200e-6 / 60;
	st.fines = inj > 0 ? 0.04 : 0.0;
	st.injection = inj;
	st.hold = hold;
	s.sched.st[0] = st;
	s.sched.n = 1;
	assert_int_equal(sim_tier_new(&t, &sim_tier_cfd_dem, &s, err, sizeof err), 0);
	if (sim_tier_begin(t, &sg) != SIM_STAGE_SOLVED)
		fail_msg("stage: %s", sim_tier_why(t));
	sim_tier_observe(t, o);
	if (ta != NULL)
		sim_tier_tally(t, ta);
	sim_tier_free(t);
}

/* [rock] erosion and [fines] drag_release: off by default, on and off
 * read, anything else refused
 * with what is expected (scene_load adds the file, line and key). */
static void
test_scene_key(void **state)
{
	struct scene s;
	char err[FR_ERRLEN] = "";

	(void)state;
	scene_defaults(&s);
	assert_int_equal(s.erosion, 0);
	assert_int_equal(scene_set(&s, "rock", "erosion", "on", err, sizeof err), 0);
	assert_int_equal(s.erosion, 1);
	assert_int_equal(scene_set(&s, "rock", "erosion", "off", err, sizeof err), 0);
	assert_int_equal(s.erosion, 0);
	assert_true(scene_set(&s, "rock", "erosion", "maybe", err, sizeof err) < 0);
	tc_has_all("erosion = maybe", err, "off or on", NULL);
	/* [fines] drag_release (fines.h "Drag release") likewise */
	assert_int_equal(s.drag_release, 0);
	assert_int_equal(scene_set(&s, "fines", "drag_release", "on", err, sizeof err), 0);
	assert_int_equal(s.drag_release, 1);
	assert_int_equal(scene_set(&s, "fines", "drag_release", "off", err, sizeof err), 0);
	assert_int_equal(s.drag_release, 0);
	assert_true(scene_set(&s, "fines", "drag_release", "yes", err, sizeof err) < 0);
	tc_has_all("drag_release = yes", err, "off or on", NULL);
}

/* Books exact with the slabs as a source; off erodes nothing. */
static void
test_tier_books(void **state)
{
	struct cell_obs on, off;
	struct sim_tally ta;
	double skin = 2 * 0.1 * 0.05 * 50e-6 * (1 - 0.203) * 2650 * 0.30;

	(void)state;
	run_stage(&off, "off", "1000", 0.2, 0.5, NULL);
	assert_true(off.m_eroded == 0.0);
	run_stage(&on, "on", "1000", 0.2, 0.5, &ta);
	assert_true(on.m_eroded > 0.0);
	/* the skin of both faces of the cell, at most */
	assert_true(on.m_eroded <= skin * (1 + 1e-9));
	tc_rel_what("inlet + eroded = deposit + suspended + retained + out",
		    on.m_deposit + on.m_susp + on.m_ret + on.m_out, on.m_in + on.m_eroded, 1e-12);
	/* the same inlet whatever the slabs do */
	tc_rel_what("the inlet's", on.m_in, off.m_in, 1e-12);
	/* the tier's books in parcels */
	assert_true(ta.injected == ta.suspended + ta.retained + ta.out_outlet + ta.out_inlet);
	/* eroded fines are captured too: more retained, more loss */
	assert_true(on.m_ret > off.m_ret);
	assert_true(on.k_eff < off.k_eff);
}

/* The released mass converges with the parcel count: whole parcels
 * under a shear that releases part of each skin (a share of 0.37, not a
 * whole number of parcels per cell), the eroded mass within one parcel of
 * the released, so the error falls as 1 / parcels. */
static void
test_release_converges(void **state)
{
	struct erosion_params p = params();
	double tc = erosion_tau_crit(&p, p.d_m), tau[16], prev = INFINITY;
	long n[16];
	char err[FR_ERRLEN] = "";

	(void)state;
	for (int w = 0; w < 16; w++)
		tau[w] = tc * (0.8 + 0.01 * w);     /* shares 0.40 .. 0.46 */
	for (int np = 100; np <= 6400; np *= 4) {
		struct erosion *e = erosion_new(&p, err, sizeof err);
		struct erosion_books b;
		double mp, rel;

		assert_non_null(e);
		erosion_books(e, &b);
		mp = b.inventory / np;
		assert_true(erosion_release(e, tau, mp, n, err, sizeof err) >= 0);
		erosion_books(e, &b);
		rel = (b.released - b.eroded) / b.released;
		printf("%5d parcels of the skin: eroded %.9g of %.9g kg released (%.3g)\n", np,
		       b.eroded, b.released, rel);
		assert_true(rel >= 0.0 && rel * b.released < mp);
		assert_true(rel < prev || rel == 0.0);
		prev = rel;
		erosion_free(e);
	}
	assert_true(prev < 1e-3);
}

/* On the tier: a stage with no injected fines, the skin alone, at two
 * parcel counts: the eroded mass is the skin's whatever the count, the
 * books close exactly. */
static void
test_tier_converges(void **state)
{
	struct cell_obs a, b;

	(void)state;
	run_stage(&a, "on", "300", 0.0, 0.3, NULL);
	run_stage(&b, "on", "1200", 0.0, 0.3, NULL);
	assert_true(a.m_in == 0.0 && b.m_in == 0.0);
	assert_true(a.m_eroded > 0.0);
	printf("eroded %.6g / %.6g kg, retained %.6g / %.6g kg at 300 / 1200 parcels\n",
	       a.m_eroded, b.m_eroded, a.m_ret, b.m_ret);
	tc_rel_what("eroded", a.m_eroded, b.m_eroded, 1.0 / 300);
	tc_rel_what("books", a.m_deposit + a.m_susp + a.m_ret + a.m_out, a.m_eroded, 1e-12);
	tc_rel_what("books", b.m_deposit + b.m_susp + b.m_ret + b.m_out, b.m_eroded, 1e-12);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_torque_hand),
		cmocka_unit_test(test_share),
		cmocka_unit_test(test_wall_shear),
		cmocka_unit_test(test_release_books),
		cmocka_unit_test(test_release_converges),
		cmocka_unit_test(test_add_wall),
		cmocka_unit_test(test_scene_key),
		cmocka_unit_test(test_tier_books),
		cmocka_unit_test(test_tier_converges),
	};

	return cmocka_run_group_tests(tests, tc_packcache_setup, tc_packcache_teardown);
}
