/* test_drv_sim.c -- the backend registry and the "sim" backend, run on the
 * real virtual rig and the real cell model (sim/physics/cell.c, sim/physics/scene.c) with
 * the calibration scene etc/scenes/paper.ini.
 *
 * The scene is found under $FRACRIG_SRCDIR, or the current directory (the
 * repository root) when that is unset. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>
#include "driver.h"
#include "rig.h"
#include "scene.h"
#include "tc.h"

#define MPA      1.0e6
#define ML_MIN   (1.0e-6 / 60.0)
#define Q200     (200.0 * ML_MIN)


static struct drv *
open_sim(const char *path, uint64_t seed)
{
	struct drv_config cfg = { .scene_path = path, .seed = seed };
	struct drv *d = NULL;
	char err[FR_ERRLEN] = "";
	int rc = drv_open(&d, "sim", &cfg, err, sizeof(err));

	if (rc != 0)
		print_error("drv_open: %s\n", err);
	assert_int_equal(rc, 0);
	assert_non_null(d);
	return d;
}

static void
wr(struct drv *d, enum chan c, double v)
{
	int rc = drv_write(d, c, v);

	if (rc != 0)
		print_error("drv_write: %s\n", d->err);
	assert_int_equal(rc, 0);
}

static void
test_registry_unknown_backend(void **state)
{
	struct drv *d = (struct drv *)&d;
	char err[FR_ERRLEN] = "";

	(void)state;
	assert_int_equal(drv_open(&d, "modbuss", NULL, err, sizeof(err)),
			 FR_ENOTFOUND);
	assert_null(d);
	assert_string_equal(err, "unknown backend 'modbuss' (expected one of: sim, modbus, replay, import)");
	assert_int_equal(drv_open(&d, NULL, NULL, err, sizeof(err)), FR_EINVAL);
	drv_close(NULL);
	assert_string_equal(drv_sim_ops.name, "sim");
	assert_int_equal(drv_sim_ops.version, 1);
}

/* The built-in default scene, no file: a virtual-clock driver at t = 0. */
static void
test_open_defaults(void **state)
{
	struct drv *d = open_sim(NULL, 1);
	struct frame f;

	(void)state;
	assert_int_equal(d->virtual_time, 1);
	assert_ptr_equal(d->ops, &drv_sim_ops);
	assert_int_equal(drv_read_frame(d, &f), 0);
	assert_true(f.t == 0.0);
	assert_true((unsigned)f.v[CH_STATUS] & STATUS_READY);
	assert_int_equal(drv_advance(d, 2.5), 0);
	assert_int_equal(drv_read_frame(d, &f), 0);
	assert_true(f.t == 2.5);
	drv_close(d);
}

static void
test_open_missing_scene(void **state)
{
	struct drv_config cfg = { .scene_path = "/nonexistent/x.ini", .seed = 1 };
	struct drv *d = (struct drv *)&cfg;
	char err[FR_ERRLEN] = "";

	(void)state;
	assert_true(drv_open(&d, "sim", &cfg, err, sizeof(err)) < 0);
	assert_null(d);
	assert_non_null(strstr(err, "/nonexistent/x.ini"));
}

static void
test_write_and_advance_errors(void **state)
{
	struct drv *d = open_sim(NULL, 1);

	(void)state;
	assert_int_equal(drv_write(d, CH_DP, 1.0), FR_EINVAL);
	assert_non_null(strstr(d->err, "channel 'dp' is not a set point"));
	assert_int_equal(drv_write(d, CH_STRESS_SP, 100.0 * MPA), FR_ERANGE);
	assert_non_null(strstr(d->err, "'stress_sp': 100 MPa"));
	assert_int_equal(drv_advance(d, -1.0), FR_EINVAL);
	assert_non_null(strstr(d->err, "cannot advance by -1 s"));
	drv_close(d);
}

/* A real-time backend: drv_advance must refuse it without calling in. */
static int
rt_write(struct drv *d, enum chan c, double si)
{
	(void)d;
	(void)c;
	(void)si;
	return 0;
}

static void
test_advance_needs_virtual_clock(void **state)
{
	static const struct drv_ops rt_ops = {
		.version = 1, .name = "wall", .write = rt_write,
	};
	struct drv d = { .ops = &rt_ops, .virtual_time = 0 };

	(void)state;
	assert_int_equal(drv_advance(&d, 1.0), FR_ESTATE);
	assert_non_null(strstr(d.err, "backend 'wall' runs in real time"));
	assert_int_equal(drv_write(&d, CH_FLOW_SP, 0.0), 0);
	assert_string_equal(d.err, "");
}

/* Conductivity as reduce will compute it, kw = mu Q L / (W dp). */
static double
kw_of(const struct scene *s, const struct frame *f, double mu)
{
	return mu * f->v[CH_FLOW] * s->length / (s->width * f->v[CH_DP]);
}

/* The paper's cell, clean brine at 200 mL/min and 26 C, 3 MPa: every
 * reading where the instruments and the cell together put it. */
static void
test_real_run_paper(void **state)
{
	char path[1024];
	struct scene s;
	char err[FR_ERRLEN];
	struct drv *d;
	struct frame f;
	double mu, kw, t = 0;

	(void)state;
	tc_src("etc/scenes/paper.ini", path, sizeof path);
	assert_int_equal(scene_load(&s, path, err, sizeof(err)), 0);
	d = open_sim(path, 42);
	wr(d, CH_TEMP_SP, 299.15);
	wr(d, CH_RAMP_SP, 0.7 * MPA / 60.0);
	wr(d, CH_STRESS_SP, 3.0 * MPA);
	wr(d, CH_FLOW_SP, Q200);
	for (int i = 0; i < 60; i++) {      /* 30 min in 30 s ticks */
		assert_int_equal(drv_advance(d, 30.0), 0);
		t += 30.0;
		assert_int_equal(drv_read_frame(d, &f), 0);
		assert_true(fabs(f.t - t) < 1e-9);
		for (int c = 0; c < CH_COUNT; c++)
			assert_true(isfinite(f.v[c]));
	}
	assert_int_equal((unsigned)f.v[CH_STATUS], STATUS_READY);
	assert_true(fabs(f.v[CH_STRESS] - 3.0 * MPA) < 26e3);
	assert_true(fabs(f.v[CH_FLOW] / Q200 - 1.0) < 0.003);
	assert_true(fabs(f.v[CH_TEMP] - (299.15 - 6.0 * exp(-6.0))) < 0.11);
	/* the volume the pump delivered: Q (t - 2 s lag) */
	assert_true(fabs(f.v[CH_PUMP_VOL] / (Q200 * (1800.0 - 2.0)) - 1.0) < 1e-9);
	/* p_in and p_out are separate gauges: their difference is dp to
	 * within their noise (2 x 200 Pa) and the DP cell's zero error */
	assert_true(f.v[CH_DP] > 0.0 && f.v[CH_DP] < 350e3);
	assert_true(fabs(f.v[CH_P_IN] - f.v[CH_P_OUT] - f.v[CH_DP]) <
		    5.0 * sqrt(2.0) * 200.0 + 5.0 * 35.0 + 5.0 * 5.0 +
		    0.0025 * f.v[CH_DP]);
	assert_true(fabs(f.v[CH_P_OUT] - 101325.0) < 1010.0);
	/* LVDTs read the compacted pack: below w0, not by more than 10 % */
	for (int c = CH_WIDTH_L; c <= CH_WIDTH_R; c++)
		assert_true(f.v[c] < s.pack_width + 10e-6 &&
			    f.v[c] > 0.9 * s.pack_width);
	/* units wired end to end: the fines-free conductivity of a 0.4 cm
	 * 20/40 pack is of order 100..1000 um2.cm (sim/PHYSICS.md §4, §7) */
	mu = s.visc_auto ? 0.87e-3 : s.viscosity;   /* brine at 26 C */
	kw = kw_of(&s, &f, mu) / 1e-14;
	assert_true(kw > 50.0 && kw < 2000.0);
	drv_close(d);
}

/* The real cell gets every kilogram the container holds. */
static void
test_real_rig_fines_mass_balance(void **state)
{
	char path[1024];
	struct scene s;
	char err[FR_ERRLEN];
	struct rig *r = NULL;
	struct cell_obs o;
	struct frame f0, f1;
	double f = 0.01, rho, m0;

	(void)state;
	tc_src("etc/scenes/paper.ini", path, sizeof path);
	assert_int_equal(scene_load(&s, path, err, sizeof(err)), 0);
	rho = 1.0 / ((1.0 - f) / s.rho_f + f / s.rho_s);
	m0 = f * rho * s.container_volume;
	assert_int_equal(rig_new(&r, &s, 3, err, sizeof(err)), 0);
	assert_int_equal(rig_set(r, CH_STRESS_SP, 3.0 * MPA, err, sizeof(err)), 0);
	assert_int_equal(rig_set(r, CH_FLOW_SP, Q200, err, sizeof(err)), 0);
	assert_int_equal(rig_set(r, CH_STIR_SP, 5.0, err, sizeof(err)), 0);
	assert_int_equal(rig_set(r, CH_FINES_SP, f, err, sizeof(err)), 0);
	assert_int_equal(rig_advance(r, 600.0), 0);
	rig_read(r, &f0);
	rig_observe(r, &o);
	assert_true(o.m_in == 0.0);                  /* route 0: bypass */
	assert_int_equal(rig_set(r, CH_ROUTE_SP, 1.0, err, sizeof(err)), 0);
	/* 100 container volumes: e^-100 is far below the 1e-12 kg floor */
	assert_int_equal(rig_advance(r, 100.0 * s.container_volume / Q200), 0);
	rig_read(r, &f1);
	rig_observe(r, &o);
	assert_true(fabs(o.m_in - m0) < 1e-9 * m0);
	assert_true(fabs(o.m_in - (o.m_deposit + o.m_susp + o.m_ret + o.m_out))
		    < 1e-9 * m0);
	/* and the fines cost conductivity: dp rose beyond the noise */
	assert_true(f1.v[CH_DP] > f0.v[CH_DP] + 5.0 * (5.0 + 5e-4 * f0.v[CH_DP]));
	rig_free(r);
}

static void
run(struct drv *d, struct frame *out, int n)
{
	wr(d, CH_STRESS_SP, 9.0 * MPA);
	wr(d, CH_FLOW_SP, Q200);
	wr(d, CH_STIR_SP, 5.0);
	wr(d, CH_FINES_SP, 0.01);
	wr(d, CH_ROUTE_SP, 1.0);
	for (int i = 0; i < n; i++) {
		assert_int_equal(drv_advance(d, 5.0), 0);
		assert_int_equal(drv_read_frame(d, &out[i]), 0);
	}
}

static void
test_real_run_reproducible(void **state)
{
	enum { N = 60 };
	static struct frame a[N], b[N], c[N];
	char path[1024];
	struct drv *da, *db, *dc;

	(void)state;
	tc_src("etc/scenes/paper.ini", path, sizeof path);
	da = open_sim(path, 7);
	db = open_sim(path, 7);
	dc = open_sim(path, 8);
	run(da, a, N);
	run(db, b, N);
	run(dc, c, N);
	assert_memory_equal(a, b, sizeof(a));
	assert_memory_not_equal(a, c, sizeof(a));
	drv_close(da);
	drv_close(db);
	drv_close(dc);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_registry_unknown_backend),
		cmocka_unit_test(test_open_defaults),
		cmocka_unit_test(test_open_missing_scene),
		cmocka_unit_test(test_write_and_advance_errors),
		cmocka_unit_test(test_advance_needs_virtual_clock),
		cmocka_unit_test(test_real_run_paper),
		cmocka_unit_test(test_real_rig_fines_mass_balance),
		cmocka_unit_test(test_real_run_reproducible),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
