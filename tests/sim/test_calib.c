/* test_calib.c -- the calibration's least squares on synthetic data with
 * known answers: linear fits exact to round-off, the embedment and
 * permeability-stress laws' exponents recovered to 1e-6 (also under a
 * scatter orthogonal to the law), an unvaried factor held at its prior, and
 * Levenberg-Marquardt recovering the capture law's logistic. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>
#include "calib.h"
#include "err.h"

static void
test_lsq_exact(void **state)
{
	double A[20 * 3], y[20], x[3], rms;

	(void)state;
	for (int i = 0; i < 20; i++) {
		double t = 0.1 * i;

		A[i * 3] = 1.0;
		A[i * 3 + 1] = t;
		A[i * 3 + 2] = t * t;
		y[i] = 2.5 - 1.25 * t + 0.375 * t * t;
	}
	assert_int_equal(calib_lsq(A, y, 20, 3, x, &rms), 0);
	assert_true(fabs(x[0] - 2.5) < 1e-12);
	assert_true(fabs(x[1] + 1.25) < 1e-12);
	assert_true(fabs(x[2] - 0.375) < 1e-12);
	assert_true(rms < 1e-12);
}

/* A residual orthogonal to the columns: the fit ignores it and its rms is
 * reported.  Columns 1, t; residual +-0.5 alternating on a symmetric t. */
static void
test_lsq_residual(void **state)
{
	double A[4 * 2] = { 1, -3, 1, -1, 1, 1, 1, 3 };
	double y[4] = { 1 + 0.5, 1 - 0.5, 1 - 0.5, 1 + 0.5 }, x[2], rms;

	(void)state;
	assert_int_equal(calib_lsq(A, y, 4, 2, x, &rms), 0);
	assert_true(fabs(x[0] - 1.0) < 1e-14);
	assert_true(fabs(x[1]) < 1e-14);
	assert_true(fabs(rms - 0.5) < 1e-14);
}

static void
test_lsq_errors(void **state)
{
	double A[2 * 2] = { 1, 2, 2, 4 }, y[2] = { 1, 2 }, x[2];
	double An[1 * 2] = { 1, NAN };

	(void)state;
	assert_int_equal(calib_lsq(A, y, 2, 2, x, NULL), FR_ERANGE);   /* dependent columns */
	assert_int_equal(calib_lsq(A, y, 1, 2, x, NULL), FR_EINVAL);   /* n < p */
	assert_int_equal(calib_lsq(A, y, 2, 0, x, NULL), FR_EINVAL);
	assert_int_equal(calib_lsq(An, y, 1, 2, x, NULL), FR_EINVAL);
	assert_int_equal(calib_lsq(A, y, 2, CALIB_MAX_P + 1, x, NULL), FR_EINVAL);
}

/* The continuum tier's embedment law, d = d_ref (s/s_ref)^n (E/E_ref)^b
 * (D_ref/D)^m, on a grid of stresses, moduli and grain sizes: every
 * exponent and the prefactor come back to 1e-6. */
#define NS 7
#define NE 3
#define ND 3
static void
emb_data(double *y, double *u)
{
	static const double E[NE] = { 1000e6, 2000e6, 3000e6 };
	static const double D[ND] = { 601e-6, 424e-6, 300e-6 };
	const double n = 2.0 / 3.0, b = log(2.0) / log(3.0), m = 0.5;
	int i = 0;

	for (int a = 0; a < NS; a++)
		for (int e = 0; e < NE; e++)
			for (int d = 0; d < ND; d++, i++) {
				double s = 5e6 * (a + 1);

				u[i * 3] = s / 35e6;
				u[i * 3 + 1] = E[e] / 3000e6;
				u[i * 3 + 2] = 601e-6 / D[d];
				y[i] = 0.040e-3 * pow(u[i * 3], n) * pow(u[i * 3 + 1], b)
				       * pow(u[i * 3 + 2], m);
			}
}

static void
test_powerlaw_embedment(void **state)
{
	double y[NS * NE * ND], u[NS * NE * ND * 3], c, e[3], rms;
	const double prior[3] = { 1, 1, 1 };
	bool fit[3];

	(void)state;
	emb_data(y, u);
	assert_int_equal(calib_powerlaw(y, u, NS * NE * ND, 3, prior, &c, e, fit, &rms), 0);
	assert_true(fit[0] && fit[1] && fit[2]);
	assert_true(fabs(c / 0.040e-3 - 1) < 1e-6);
	assert_true(fabs(e[0] - 2.0 / 3.0) < 1e-6);
	assert_true(fabs(e[1] - log(2.0) / log(3.0)) < 1e-6);
	assert_true(fabs(e[2] - 0.5) < 1e-6);
	assert_true(rms < 1e-9);
}

/* Only the stress varies (one modulus, one mesh): the modulus and size
 * exponents are held at the priors and flagged, the stress exponent and
 * the prefactor are still exact. */
static void
test_powerlaw_held(void **state)
{
	double y[NS], u[NS * 3], c, e[3], rms;
	const double prior[3] = { 0.7, 0.63, 0.5 };
	bool fit[3];

	(void)state;
	for (int i = 0; i < NS; i++) {
		u[i * 3] = 5e6 * (i + 1) / 35e6;
		u[i * 3 + 1] = 2.0 / 3.0;       /* 2000 MPa over 3000 */
		u[i * 3 + 2] = 1.0;
		y[i] = 0.04e-3 * pow(u[i * 3], 0.61) * pow(u[i * 3 + 1], 0.63);
	}
	assert_int_equal(calib_powerlaw(y, u, NS, 3, prior, &c, e, fit, &rms), 0);
	assert_true(fit[0] && !fit[1] && !fit[2]);
	assert_true(fabs(e[0] - 0.61) < 1e-6);
	assert_true(e[1] == 0.63 && e[2] == 0.5);
	assert_true(fabs(c / 0.04e-3 - 1) < 1e-6);
	assert_true(rms < 1e-9);
	/* a zero (no embedment at 0 MPa) cannot be taken the log of */
	y[0] = 0.0;
	assert_int_equal(calib_powerlaw(y, u, NS, 3, prior, &c, e, fit, &rms), FR_EINVAL);
}

/* The permeability-stress law k = k0 exp(alpha s) as a power law in
 * exp(s): calib_powerlaw_ex with x = s.  With a balanced +-2 % scatter the
 * exponent is still exact (the scatter is orthogonal to the columns) and
 * the rms says 2 %. */
static void
test_exponential_law(void **state)
{
	double lny[10], x[10], lnc, alpha, rms;
	const double prior = 0.0;
	bool fit;

	(void)state;
	for (int i = 0; i < 10; i++) {
		/* pairs at each stress, +-0.02 in the log */
		x[i] = 3e6 * (i / 2 + 1);
		lny[i] = log(850 * 9.869233e-13) - 0.028e-6 * x[i] + (i % 2 ? 0.02 : -0.02);
	}
	assert_int_equal(calib_powerlaw_ex(lny, x, 10, 1, &prior, &lnc, &alpha, &fit, &rms), 0);
	assert_true(fit);
	assert_true(fabs(alpha / -0.028e-6 - 1) < 1e-6);
	assert_true(fabs(exp(lnc) / (850 * 9.869233e-13) - 1) < 1e-6);
	assert_true(fabs(rms - 0.02) < 1e-9);
}

/* The capture law's shape: lambda(N) = L (s + (1 - s)/(1 + (N/Nc)^p)),
 * fitted by Levenberg-Marquardt in logs of L, Nc, p and s, from a start
 * 30-60 % off.  The data are exact, so the answer is to 1e-6. */
struct capture { double N[24], lam[24]; };

static double
capture_law(const double *q, double N)
{
	double L = exp(q[0]), Nc = exp(q[1]), p = exp(q[2]), s = exp(q[3]);

	return L * (s + (1 - s) / (1 + pow(N / Nc, p)));
}

static int
capture_resid(void *ctx, const double *q, double *r)
{
	const struct capture *c = ctx;

	for (int i = 0; i < 24; i++)
		r[i] = log(capture_law(q, c->N[i]) / c->lam[i]);
	return 0;
}

static void
test_lm_capture(void **state)
{
	const double truth[4] = { log(150.0), log(105.0), log(8.0), log(0.27) };
	double q[4] = { log(100.0), log(150.0), log(5.0), log(0.4) };
	const double h[4] = { 1e-7, 1e-7, 1e-7, 1e-7 };
	struct capture c;
	struct calib_lm_result res;

	(void)state;
	for (int i = 0; i < 24; i++) {
		c.N[i] = 5.0 * pow(1.2, i);     /* 5 .. 330: both sides of Nc */
		c.lam[i] = capture_law(truth, c.N[i]);
	}
	assert_int_equal(calib_lm(capture_resid, &c, 4, 24, q, h, 200, 1e-14, &res), 0);
	for (int j = 0; j < 4; j++) {
		assert_true(res.fitted[j]);
		assert_true(fabs(q[j] - truth[j]) < 1e-6);
		assert_true(res.vif[j] >= 1.0 - 1e-9 && isfinite(res.vif[j]));
	}
	assert_true(res.cost < 1e-16 && res.cost < res.cost0);
}

/* Only the sum of two parameters is seen: both are moved, but their
 * variance inflation says the runs do not tell them apart; a third, seen
 * in the last residual only, has the inflation of its column's overlap
 * with the first two's, 1 / (1 - 6^2 / 91) = 91/55.  From an exact start nothing
 * moves and the verdicts are the same. */
static int
sum_resid(void *ctx, const double *q, double *r)
{
	(void)ctx;
	for (int i = 0; i < 6; i++)
		r[i] = (q[0] + q[1]) * (i + 1) - 3.0 * (i + 1) + (i == 5 ? q[2] - 1.0 : 0.0);
	return 0;
}

static void
test_lm_degenerate(void **state)
{
	double q[3] = { 0.5, 0.5, 0.0 }, exact[3] = { 1.0, 2.0, 1.0 };
	const double h[3] = { 1e-6, 1e-6, 1e-6 };
	struct calib_lm_result res;

	(void)state;
	assert_int_equal(calib_lm(sum_resid, NULL, 3, 6, q, h, 100, 1e-14, &res), 0);
	assert_true(fabs(q[0] + q[1] - 3.0) < 1e-6 && fabs(q[2] - 1.0) < 1e-6);
	assert_true(res.vif[0] > 1e6 && res.vif[1] > 1e6);
	assert_true(fabs(res.vif[2] - 91.0 / 55.0) < 1e-3);
	assert_int_equal(calib_lm(sum_resid, NULL, 3, 6, exact, h, 100, 1e-14, &res), 0);
	assert_true(exact[0] == 1.0 && exact[1] == 2.0 && exact[2] == 1.0);
	assert_true(res.fitted[0] && res.fitted[1] && res.fitted[2]);
	assert_true(res.vif[0] > 1e6 && fabs(res.vif[2] - 91.0 / 55.0) < 1e-3);
}

/* A parameter the residuals do not see is held at its start, flagged. */
static int
blind_resid(void *ctx, const double *q, double *r)
{
	(void)ctx;
	for (int i = 0; i < 5; i++)
		r[i] = q[0] * i - 2.0 * i;      /* q[1] does not enter */
	return 0;
}

static int
failing_resid(void *ctx, const double *q, double *r)
{
	(void)ctx;
	(void)q;
	(void)r;
	return FR_EINVAL;
}

static void
test_lm_blind_and_errors(void **state)
{
	double q[2] = { 0.5, 7.0 };
	const double h[2] = { 1e-6, 1e-6 }, hbad[2] = { 1e-6, 0.0 };
	struct calib_lm_result res;

	(void)state;
	assert_int_equal(calib_lm(blind_resid, NULL, 2, 5, q, h, 50, 1e-14, &res), 0);
	assert_true(res.fitted[0] && !res.fitted[1]);
	assert_true(fabs(q[0] - 2.0) < 1e-6);
	assert_true(q[1] == 7.0);
	assert_int_equal(calib_lm(failing_resid, NULL, 2, 5, q, h, 50, 1e-14, &res), FR_EINVAL);
	assert_int_equal(calib_lm(blind_resid, NULL, 2, 5, q, hbad, 50, 1e-14, &res), FR_EINVAL);
	assert_int_equal(calib_lm(blind_resid, NULL, 2, 1, q, h, 50, 1e-14, &res), FR_EINVAL);
}

/* One stage of a fines run: width 3.6 mm, 5 um dents, 20 D, flowing;
 * share R of 0.1 g retained, the loss, the mean and peak deposit. */
static void
fines_stage(struct calib_run *t, const char *path, double R, double loss, double mean,
	    double peak)
{
	struct plan_stage *r = &t->r[0];

	scene_defaults(&t->s);
	t->s.sched.n = 1;
	t->path = path;
	memset(r, 0, sizeof(*r));
	r->obs.width = 3.6e-3;
	r->obs.embed = 5e-6;
	r->obs.k_clean = r->obs.k_eff = 20 * 9.869233e-13;
	r->obs.conductivity = r->obs.k_eff * r->obs.width;
	r->obs.m_in = 1e-4;
	r->obs.m_ret = R * 1e-4;
	r->obs.front = 0.5 * t->s.length;
	r->loss = loss;
	r->sigma_mean = mean;
	r->sigma_max = peak;
}

/* calib_compare names the quantity that differs most (the loss here,
 * floored at 0.05: 0.06 against 0.04 is +40 %), and none when the two
 * agree; calib_lacks maps it to the closure, with the tier's own numbers:
 * its loss per retained kilogram in each run (0.04 / 4 and 0.02 / 1), its
 * lambda from the share (-ln(1 - 0.5)/L = 6.93 1/m over 0.1 m) and one
 * exponential's peak over mean (ln 2 / 0.5 = 1.39) against its 4; a run
 * without fines sends the permeability to the pack's law, not the
 * damage. */
static void
test_compare_and_lacks(void **state)
{
	static struct calib c;
	static struct calib_run run[2];
	struct plan_stage cont[1];
	char what[96], by[256], buf[1024];
	int q = 99;
	double w;

	(void)state;
	memset(&c, 0, sizeof(c));
	fines_stage(&run[0], "dir/a.ini", 0.5, 0.04, 4.0, 16.0);
	fines_stage(&run[1], "b.ini", 0.5, 0.02, 1.0, 4.0);
	c.run = run;
	c.nfit = 2;
	cont[0] = run[0].r[0];
	w = calib_compare(&run[0], cont, true, what, sizeof(what), by, sizeof(by), &q);
	assert_true(w == 0 && q == CALIB_Q_NONE);
	cont[0].loss = 0.06;
	w = calib_compare(&run[0], cont, true, what, sizeof(what), by, sizeof(by), &q);
	assert_true(fabs(w - 0.4) < 1e-12);
	assert_int_equal(q, CALIB_Q_LOSS);
	assert_string_equal(what, "stage 1 loss +40.00 %");
	calib_lacks(&c, &run[0], q, buf, sizeof(buf));
	assert_non_null(strstr(buf, "the damage: the tier's loss per retained kg (loss / "
				   "sigma_mean) is 0.01 m3/kg in a.ini to 0.02 in b.ini"));
	calib_lacks(&c, &run[1], CALIB_Q_FRONT, buf, sizeof(buf));
	assert_non_null(strstr(buf, "the capture law: the tier's clean-bed lambda from its "
				   "retained share, -ln(1 - R)/L, is 6.93 1/m in a.ini to 6.93"));
	assert_non_null(strstr(buf, "peak retained over its mean is 4, where one exponential "
				   "with its retained share 0.5 gives 1.39"));
	/* no fines in the run: its permeability is the pack law's */
	run[1].r[0].obs.m_in = 0;
	calib_lacks(&c, &run[1], CALIB_Q_COND, buf, sizeof(buf));
	assert_true(strncmp(buf, "the permeability-stress law", 27) == 0);
	/* a 10 s hold at a new stress: the continuum's dent (5 min to relax)
	 * lags the grains' whatever the law, and the line says so */
	run[1].s.sched.st[0].stress = 15e6;
	run[1].s.sched.st[0].hold = 10;
	run[1].s.emb_time = 300;
	calib_lacks(&c, &run[1], CALIB_Q_EMBED, buf, sizeof(buf));
	assert_non_null(strstr(buf, "stage 1 is held 10 s at a new stress, under 10 embedment "
				   "times (3e+03 s): the continuum's dent has not settled"));
	run[1].s.sched.st[0].hold = 3600;
	calib_lacks(&c, &run[1], CALIB_Q_EMBED, buf, sizeof(buf));
	assert_null(strstr(buf, "has not settled"));
	calib_lacks(&c, &run[1], CALIB_Q_NONE, buf, sizeof(buf));
	assert_string_equal(buf, "nothing: the runs agree");
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_lsq_exact),
		cmocka_unit_test(test_lsq_residual),
		cmocka_unit_test(test_lsq_errors),
		cmocka_unit_test(test_powerlaw_embedment),
		cmocka_unit_test(test_powerlaw_held),
		cmocka_unit_test(test_exponential_law),
		cmocka_unit_test(test_lm_capture),
		cmocka_unit_test(test_lm_blind_and_errors),
		cmocka_unit_test(test_lm_degenerate),
		cmocka_unit_test(test_compare_and_lacks),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
