/* test_reduce.c -- the Darcy reduction against answers known by hand. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>
#include <math.h>
#include <string.h>
#include "reduce.h"
#include "fluid.h"
#include "err.h"
#include "tc_assert.h"

#define NF 64

/* Conversions as sim/PHYSICS.md §3 states them, independent of units.c. */
#define MDFT   3.008142e-16          /* m3 */
#define UM2CM  1e-14                 /* m3 */
#define INCH   0.0254                /* m */
#define PSI    6894.757293168        /* Pa */
#define ML_MIN (1e-6 / 60.0)         /* m3/s */

static void
set_frame(struct frame *fr, double t, double dp, double q, double T, double wl, double wr)
{
	for (int c = 0; c < CH_COUNT; c++)
		fr->v[c] = NAN;
	fr->t = t;
	fr->v[CH_DP] = dp;
	fr->v[CH_FLOW] = q;
	fr->v[CH_TEMP] = T;
	fr->v[CH_WIDTH_L] = wl;
	fr->v[CH_WIDTH_R] = wr;
	fr->v[CH_STRESS] = 15e6;
	fr->v[CH_STATUS] = STATUS_READY;
}

static void
fill(struct frame *f, size_t n, double dp, double q, double T, double w)
{
	for (size_t i = 0; i < n; i++)
		set_frame(&f[i], 100.0 + (double)i, dp, q, T, w, w);
}

static struct reduce_params
params(void)
{
	struct reduce_params p = {
		.length = 0.10, .width = 0.05, .visc_auto = 0, .viscosity = 1e-3,
	};
	return p;
}


static void
test_kw_constant(void **state)
{
	struct frame f[NF];
	struct store_result r = { 0 };
	struct reduce_params p = params();
	char err[FR_ERRLEN] = "";
	double q = 200 * ML_MIN;
	(void)state;

	fill(f, NF, 5000.0, q, 299.15, 0.004);
	assert_int_equal(reduce_window(&p, f, NF, &r, err, sizeof err), 0);
	tc_rel(r.conductivity, 1e-3 * q * 0.10 / (0.05 * 5000.0), 1e-12);
	tc_rel(r.permeability, r.conductivity / 0.004, 1e-12);
	tc_rel(r.dp, 5000.0, 1e-14);
	tc_rel(r.width, 0.004, 1e-14);
	tc_rel(r.stress, 15e6, 1e-14);
	assert_true(r.dp_sd < 1e-9);
	assert_string_equal(r.method, REDUCE_METHOD);
	assert_string_equal(r.visc_source, "recipe");
	assert_int_equal(r.n, NF);
	assert_true(r.window_start == 100.0 && r.window_end == 100.0 + NF - 1);
	assert_int_equal(r.flags, 0);
}

/* Noisy window: kw is the ratio of the MEANS (reduce.c's documented choice). */
static void
test_kw_ratio_of_means(void **state)
{
	struct frame f[NF];
	struct store_result r = { 0 };
	struct reduce_params p = params();
	char err[FR_ERRLEN] = "";
	double sdp = 0.0, sq = 0.0;
	(void)state;

	for (size_t i = 0; i < NF; i++) {
		double dp = 4000.0 + 300.0 * sin(0.7 * (double)i);
		double q = 3e-6 * (1.0 + 0.02 * cos(1.3 * (double)i));
		set_frame(&f[i], (double)i, dp, q, 300.0, 0.0041, 0.0039);
		sdp += dp;
		sq += q;
	}
	assert_int_equal(reduce_window(&p, f, NF, &r, err, sizeof err), 0);
	tc_rel(r.conductivity, 1e-3 * (sq / NF) * 0.10 / (0.05 * (sdp / NF)), 1e-12);
	tc_rel(r.width, 0.004, 1e-12);
	tc_rel(r.permeability, r.conductivity / 0.004, 1e-12);
}

/* sim/PHYSICS.md §3: the API cell's field formulas. */
static void
test_api_cell(void **state)
{
	struct frame f[8];
	struct store_result r = { 0 };
	struct reduce_params p = params();
	char err[FR_ERRLEN] = "";
	(void)state;

	p.length = 5 * INCH;
	p.width = 1.5 * INCH;
	p.viscosity = 1e-3;                              /* 1 cP */
	fill(f, 8, 1.0 * PSI, 10 * ML_MIN, 299.15, 0.004);
	assert_int_equal(reduce_window(&p, f, 8, &r, err, sizeof err), 0);
	tc_rel(r.conductivity / MDFT, 26.78 * 1.0 * 10.0 / 1.0, 1e-3);
	tc_rel(r.conductivity / UM2CM, 5.556 * 1.0 * 10.0 / (PSI / 1000.0), 1e-3);
}

static void
test_auto_viscosity(void **state)
{
	struct frame f[8];
	struct store_result r = { 0 };
	struct reduce_params p = params();
	char err[FR_ERRLEN] = "";
	double T = 273.15 + 26.0;
	double vogel = 2.414e-5 * pow(10.0, 247.8 / (T - 140.0));
	(void)state;

	p.visc_auto = 1;
	p.viscosity = 0.0;
	p.salinity = 0.02;
	fill(f, 8, 5000.0, 3e-6, T, 0.004);
	assert_int_equal(reduce_window(&p, f, 8, &r, err, sizeof err), 0);
	assert_string_equal(r.visc_source, "auto");
	tc_rel(r.viscosity, vogel, 0.01);
	tc_rel(r.viscosity, 0.8705e-3, 0.01);       /* water at 26 C */
	tc_rel(r.conductivity, r.viscosity * 3e-6 * 0.10 / (0.05 * 5000.0), 1e-12);
}

/* The alternating window dp0 +- a (n even) has sample sd a sqrt(n/(n-1)). */
static void
alternating(struct frame *f, size_t n, double dp0, double a, double q0, double b)
{
	for (size_t i = 0; i < n; i++) {
		double s = (i % 2) ? 1.0 : -1.0;
		set_frame(&f[i], (double)i, dp0 + s * a, q0 + s * b, 300.0, 0.0042, 0.0038);
	}
}

static void
test_uncertainty_recipe(void **state)
{
	struct frame f[NF];
	struct store_result r = { 0 };
	struct reduce_params p = params();
	char err[FR_ERRLEN] = "";
	double n = NF, dp0 = 2000.0, a = 40.0, q0 = 3e-6, b = 3e-8;
	(void)state;

	p.u_dp = 5.0;
	p.u_flow = 1.7e-10;
	p.u_temp = 0.5;
	p.u_lvdt = 1e-6;
	p.u_length = 1e-4;
	p.u_width = 5e-5;
	p.u_visc_rel = 0.02;
	alternating(f, NF, dp0, a, q0, b);
	assert_int_equal(reduce_window(&p, f, NF, &r, err, sizeof err), 0);

	double sd_dp = a * sqrt(n / (n - 1)), sd_q = b * sqrt(n / (n - 1));
	tc_rel(r.dp_sd, sd_dp, 1e-12);
	double t[] = { 5.0 / dp0, 1.7e-10 / q0, 0.02, 1e-4 / 0.10, 5e-5 / 0.05,
		       sd_dp / (sqrt(n) * dp0), sd_q / (sqrt(n) * q0) };
	double s = 0.0;
	for (size_t i = 0; i < sizeof t / sizeof t[0]; i++)
		s += t[i] * t[i];
	tc_rel(r.uncertainty_pct, 100.0 * sqrt(s), 1e-9);

	double w = 0.004, lv = 1e-6 / sqrt(2.0) / w, tilt = 0.0004 / 2.0 / w;
	tc_rel(r.k_uncertainty_pct, 100.0 * sqrt(s + lv * lv + tilt * tilt), 1e-9);

	/* u_visc_rel 0 means the default 1 %. */
	p.u_visc_rel = 0.0;
	assert_int_equal(reduce_window(&p, f, NF, &r, err, sizeof err), 0);
	s += 0.01 * 0.01 - 0.02 * 0.02;
	tc_rel(r.uncertainty_pct, 100.0 * sqrt(s), 1e-9);
}

static void
test_uncertainty_auto(void **state)
{
	struct frame f[NF];
	struct store_result r = { 0 };
	struct reduce_params p = params();
	char err[FR_ERRLEN] = "";
	double T = 300.0, dp0 = 2000.0, q0 = 3e-6;
	(void)state;

	p.visc_auto = 1;
	p.salinity = 0.02;
	p.u_temp = 0.5;
	fill(f, NF, dp0, q0, T, 0.004);
	assert_int_equal(reduce_window(&p, f, NF, &r, err, sizeof err), 0);
	double mu = fluid_brine_viscosity(T, 0.02);
	double ut = fabs(fluid_brine_dmu_dT(T, 0.02)) * 0.5 / mu;
	tc_rel(r.uncertainty_pct, 100.0 * sqrt(ut * ut + 0.01 * 0.01), 1e-9);
	/* Vogel's slope near 27 C is about -2.2 %/K: 0.5 K is about 1.1 %. */
	assert_true(ut > 0.009 && ut < 0.013);
}

static void
test_single_frame_has_no_scatter(void **state)
{
	struct frame f[1];
	struct store_result r = { 0 };
	struct reduce_params p = params();
	char err[FR_ERRLEN] = "";
	(void)state;

	fill(f, 1, 2000.0, 3e-6, 300.0, 0.004);
	assert_int_equal(reduce_window(&p, f, 1, &r, err, sizeof err), 0);
	assert_true(isnan(r.dp_sd));
	assert_true(isnan(r.uncertainty_pct));
	tc_rel(r.conductivity, 1e-3 * 3e-6 * 0.10 / (0.05 * 2000.0), 1e-12);
}

static void
test_bad_frames_excluded(void **state)
{
	struct frame f[NF];
	struct store_result r = { 0 };
	struct reduce_params p = params();
	char err[FR_ERRLEN] = "";
	(void)state;

	fill(f, NF, 3000.0, 3e-6, 300.0, 0.004);
	f[3].v[CH_DP] = NAN;
	f[7].v[CH_WIDTH_R] = NAN;
	f[9].v[CH_TEMP] = NAN;
	f[11].v[CH_DP] = 1e9;                              /* a spike, flagged */
	f[11].v[CH_STATUS] = STATUS_READY | STATUS_SENSOR_FAULT;
	f[13].v[CH_FLOW] = 0.0;                            /* a stall, flagged */
	f[13].v[CH_STATUS] = STATUS_PUMP_STALL;
	f[15].v[CH_STRESS] = NAN;                          /* not needed: kept */
	assert_int_equal(reduce_window(&p, f, NF, &r, err, sizeof err), 0);
	assert_int_equal(r.n, NF - 5);
	tc_rel(r.dp, 3000.0, 1e-14);
	tc_rel(r.flow, 3e-6, 1e-14);
	tc_rel(r.stress, 15e6, 1e-14);
	assert_true(r.flags & RESULT_BAD_DATA);
	assert_false(r.flags & RESULT_OVERRANGE);
	assert_true(r.window_start == f[0].t && r.window_end == f[NF - 1].t);

	f[20].v[CH_STATUS] = STATUS_DP_OVERRANGE;
	assert_int_equal(reduce_window(&p, f, NF, &r, err, sizeof err), 0);
	assert_true(r.flags & RESULT_OVERRANGE);
	assert_true(r.flags & RESULT_BAD_DATA);
	assert_int_equal(r.n, NF - 6);

	/* A clean window with no status reading at all is not flagged. */
	fill(f, NF, 3000.0, 3e-6, 300.0, 0.004);
	for (size_t i = 0; i < NF; i++)
		f[i].v[CH_STATUS] = NAN;
	assert_int_equal(reduce_window(&p, f, NF, &r, err, sizeof err), 0);
	assert_int_equal(r.flags, 0);
	assert_int_equal(r.n, NF);
}

static void
test_low_dp(void **state)
{
	struct frame f[8];
	struct store_result r = { 0 };
	struct reduce_params p = params();
	char err[FR_ERRLEN] = "";
	(void)state;

	fill(f, 8, 9.9, 3e-6, 300.0, 0.004);
	assert_int_equal(reduce_window(&p, f, 8, &r, err, sizeof err), 0);
	assert_true(r.flags & RESULT_LOW_DP);
	fill(f, 8, 10.1, 3e-6, 300.0, 0.004);
	assert_int_equal(reduce_window(&p, f, 8, &r, err, sizeof err), 0);
	assert_false(r.flags & RESULT_LOW_DP);
}

static void
test_errors(void **state)
{
	struct frame f[8];
	struct store_result r = { 0 };
	struct reduce_params p = params();
	char err[FR_ERRLEN] = "";
	(void)state;

	fill(f, 8, 3000.0, 3e-6, 300.0, 0.004);
	for (size_t i = 0; i < 8; i++)
		f[i].v[CH_DP] = NAN;
	assert_int_equal(reduce_window(&p, f, 8, &r, err, sizeof err), FR_EINVAL);
	assert_non_null(strstr(err, "no usable frame"));
	assert_non_null(strstr(err, "8 frames: 8 with NaN"));

	assert_int_equal(reduce_window(&p, f, 0, &r, err, sizeof err), FR_EINVAL);
	assert_non_null(strstr(err, "no usable frame"));

	fill(f, 8, -3.0, 3e-6, 300.0, 0.004);
	assert_int_equal(reduce_window(&p, f, 8, &r, err, sizeof err), FR_EINVAL);
	assert_non_null(strstr(err, "mean dp -3 Pa"));

	fill(f, 8, 3000.0, 0.0, 300.0, 0.004);
	assert_int_equal(reduce_window(&p, f, 8, &r, err, sizeof err), FR_EINVAL);
	assert_non_null(strstr(err, "expected both positive"));

	fill(f, 8, 3000.0, 3e-6, 300.0, 0.004);
	p.length = 0.0;
	assert_int_equal(reduce_window(&p, f, 8, &r, err, sizeof err), FR_EINVAL);
	assert_non_null(strstr(err, "cell length 0 m"));
	p = params();
	p.viscosity = -1.0;
	assert_int_equal(reduce_window(&p, f, 8, &r, err, sizeof err), FR_EINVAL);
	assert_non_null(strstr(err, "viscosity -1 Pa.s"));
}

static void
test_drift(void **state)
{
	struct frame f[NF];
	(void)state;

	/* dp = 1000 + 2 t over t = 50 .. 50+NF-1: slope 2 exactly. */
	fill(f, NF, 0.0, 3e-6, 300.0, 0.004);
	for (size_t i = 0; i < NF; i++) {
		f[i].t = 50.0 + (double)i;
		f[i].v[CH_DP] = 1000.0 + 2.0 * f[i].t;
	}
	double mean = 1000.0 + 2.0 * (50.0 + (NF - 1) / 2.0);
	tc_rel(reduce_drift(f, NF, CH_DP), 2.0 * (NF - 1) / mean, 1e-12);

	/* NaN samples are skipped; a ramp stays a ramp, and the span is the
	 * span of the finite samples. */
	f[0].v[CH_DP] = NAN;
	f[NF - 1].v[CH_DP] = NAN;
	mean = 1000.0 + 2.0 * (51.0 + (NF - 3) / 2.0);
	tc_rel(reduce_drift(f, NF, CH_DP), 2.0 * (NF - 3) / mean, 1e-12);

	for (size_t i = 0; i < NF; i++)
		f[i].v[CH_DP] = 1234.5;
	assert_true(reduce_drift(f, NF, CH_DP) == 0.0);

	assert_true(isinf(reduce_drift(f, 2, CH_DP)));
	for (size_t i = 0; i < NF; i++)
		f[i].v[CH_DP] = (i % 2) ? 1.0 : -1.0;        /* mean exactly 0 */
	assert_true(isinf(reduce_drift(f, NF, CH_DP)));
	for (size_t i = 2; i < NF; i++)
		f[i].v[CH_DP] = NAN;
	assert_true(isinf(reduce_drift(f, NF, CH_DP)));
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_kw_constant),
		cmocka_unit_test(test_kw_ratio_of_means),
		cmocka_unit_test(test_api_cell),
		cmocka_unit_test(test_auto_viscosity),
		cmocka_unit_test(test_uncertainty_recipe),
		cmocka_unit_test(test_uncertainty_auto),
		cmocka_unit_test(test_single_frame_has_no_scatter),
		cmocka_unit_test(test_bad_frames_excluded),
		cmocka_unit_test(test_low_dp),
		cmocka_unit_test(test_errors),
		cmocka_unit_test(test_drift),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
