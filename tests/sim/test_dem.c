/* test_dem.c -- the DEM core against answers known exactly: Hertz impact
 * (contact time, peak overlap, restitution), a sphere resting on a wall
 * (Hertz approach), momentum to round-off, energy to the integrator's
 * order, the stability limit of the step, determinism, and the minimum
 * image across a periodic boundary (and the refusal of a box too narrow
 * for it). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <cmocka.h>
#include "dem.h"
#include "dem_pack.h"
#include "dem_bench.h"
#include "err.h"

#define PI 3.14159265358979323846
#define R0 2.5e-4
static const struct dem_material SAND = { 1e9, 0.25, 2650.0 };

static struct dem_params
params(double e, double mu, double dt)
{
	struct dem_params p;

	memset(&p, 0, sizeof(p));
	p.grain = SAND;
	p.e = e;
	p.mu = mu;
	p.dt = dt;
	p.dt_fraction = dt > 0 ? 0 : 0.2;
	return p;
}

static struct dem_box
open_box(double half)
{
	struct dem_box b = { { -half, -half, -half }, { half, half, half }, { 0, 0, 0 } };
	return b;
}

/* E* of two grains of SAND (and of a grain on a SAND wall) */
static double
estar(void)
{
	return SAND.E / (2.0 * (1.0 - SAND.nu * SAND.nu));
}

static double
mass(double r)
{
	return SAND.rho * 4.0 / 3.0 * PI * r * r * r;
}

struct impact {
	double t_contact, max_overlap, v_after, e_max_err, e0;
};

/* Two equal spheres approaching at relative speed v0 along x. */
static void
impact(double e, double v0, double dt, struct impact *out)
{
	struct dem_params p = params(e, 0.0, dt);
	struct dem_box b = open_box(10 * R0);
	char err[FR_ERRLEN];
	struct dem *d = dem_new(&p, &b, 2, err, sizeof(err));
	double xa[3] = { -R0 - 1e-6, 0, 0 }, xb[3] = { R0 + 1e-6, 0, 0 };
	double va[3] = { 0.5 * v0, 0, 0 }, vb[3] = { -0.5 * v0, 0, 0 };
	int in = 0, done = 0;
	long first = 0, last = 0;

	assert_non_null(d);
	assert_int_equal(dem_add(d, xa, va, R0), 0);
	assert_int_equal(dem_add(d, xb, vb, R0), 0);
	assert_int_equal(dem_prepare(d, err, sizeof(err)), 0);
	memset(out, 0, sizeof(*out));
	{
		struct dem_energy en;

		dem_energy(d, &en);
		out->e0 = en.balance;
	}
	for (long s = 1; s < 2000000 && !done; s++) {
		struct dem_energy en;
		double gap;

		assert_int_equal(dem_run(d, 1, err, sizeof(err)), 0);
		gap = fabs(d->x[1] - d->x[0]) - 2 * R0;
		if (gap < 0) {
			if (!in)
				first = s;
			in = 1;
			last = s;
			if (-gap > out->max_overlap)
				out->max_overlap = -gap;
		} else if (in)
			done = 1;
		dem_energy(d, &en);
		if (fabs(en.balance - out->e0) > out->e_max_err)
			out->e_max_err = fabs(en.balance - out->e0);
	}
	assert_true(done);
	/* the contact lasts from the step it began to the last step it held;
	 * on average that is (last - first + 1) dt */
	out->t_contact = (double)(last - first + 1) * d->dt;
	out->v_after = fabs(d->vx[0] - d->vx[1]);
	dem_free(d);
}

static void
test_hertz_impact_time_and_overlap(void **state)
{
	const double v0 = 0.2, ms = mass(R0) / 2, rs = R0 / 2, es = estar();
	double tc = 2.87 * pow(ms * ms / (rs * es * es * v0), 0.2);
	double dmax = pow(15.0 * ms * v0 * v0 / (16.0 * es * sqrt(rs)), 0.4);
	struct impact im;

	(void)state;
	impact(1.0, v0, tc / 2000, &im);
	printf("# contact time %.5g s (Hertz %.5g), peak overlap %.5g m (Hertz %.5g)\n",
	       im.t_contact, tc, im.max_overlap, dmax);
	assert_true(fabs(im.t_contact / tc - 1) < 0.01);
	assert_true(fabs(im.max_overlap / dmax - 1) < 0.01);
	/* elastic: the speed comes back */
	assert_true(fabs(im.v_after / v0 - 1) < 1e-4);
}

static void
test_restitution(void **state)
{
	const double v0 = 0.2, ms = mass(R0) / 2, rs = R0 / 2, es = estar();
	double tc = 2.87 * pow(ms * ms / (rs * es * es * v0), 0.2);
	const double es_set[] = { 0.9, 0.5 };
	struct impact im;

	(void)state;
	for (int k = 0; k < 2; k++) {
		impact(es_set[k], v0, tc / 2000, &im);
		printf("# restitution set %.3g, measured %.5g\n", es_set[k], im.v_after / v0);
		assert_true(fabs(im.v_after / v0 / es_set[k] - 1) < 0.02);
	}
}

/* Energy error of an elastic impact at dt, dt/2, dt/4: falls as dt^2. */
static void
test_energy_order(void **state)
{
	const double v0 = 0.2, ms = mass(R0) / 2, rs = R0 / 2, es = estar();
	double tc = 2.87 * pow(ms * ms / (rs * es * es * v0), 0.2), err[3];
	struct impact im;

	(void)state;
	for (int k = 0; k < 3; k++) {
		impact(1.0, v0, tc / (50 << k), &im);
		err[k] = im.e_max_err / im.e0;
		printf("# dt = tc/%d: peak energy error %.4g of the total\n", 50 << k, err[k]);
	}
	for (int k = 0; k < 2; k++) {
		double ratio = err[k] / err[k + 1];

		assert_true(ratio > 3.2 && ratio < 4.8);
	}
	assert_true(err[0] < 1e-2);
}

/* A sphere pressed on a wall by a body force F, settled with a drag. */
static void
test_sphere_on_wall(void **state)
{
	struct dem_params p = params(0.5, 0.0, 0.0);
	struct dem_box b = open_box(4 * R0);
	char err[FR_ERRLEN];
	const double n[3] = { 0, 0, 1 }, m = mass(R0);
	const double Fs[] = { 1e-3, 1e-2, 1e-1 };

	(void)state;
	for (int k = 0; k < 3; k++) {
		double x[3] = { 0, 0, R0 }, v[3] = { 0, 0, 0 }, want, got;
		struct dem *d;

		p.g[2] = -Fs[k] / m;
		p.drag = 0.0;
		d = dem_new(&p, &b, 1, err, sizeof(err));
		assert_non_null(d);
		assert_int_equal(dem_add(d, x, v, R0), 0);
		assert_int_equal(dem_add_wall(d, n, 0.0, &SAND), 0);
		assert_int_equal(dem_prepare(d, err, sizeof(err)), 0);
		d->p.drag = 0.02 / d->dt;
		assert_int_equal(dem_run(d, 40000, err, sizeof(err)), 0);
		want = pow(9.0 * Fs[k] * Fs[k] / (16.0 * R0 * estar() * estar()), 1.0 / 3.0);
		got = R0 - d->z[0];
		printf("# F = %.3g N: approach %.6g m (Hertz %.6g)\n", Fs[k], got, want);
		assert_true(fabs(got / want - 1) < 1e-3);
		assert_true(fabs(d->wall[0].force[2] + Fs[k]) < 1e-3 * Fs[k]);
		dem_free(d);
	}
}

/* Load the grain on a wall slowly to F (a ramp from its current load over
 * `steps`, then a hold with a drag) and return its approach. */
static double
load_to(struct dem *d, double F0, double F, long steps)
{
	char err[FR_ERRLEN];
	const long chunk = 10;

	for (long s = 0; s < steps; s += chunk) {
		double f = F0 + (F - F0) * (double)(s + chunk) / (double)steps;

		d->p.g[2] = -f * d->inv_m[0];
		dem_rebase_energy(d);   /* the load is a source changed by hand */
		if (dem_run(d, chunk, err, sizeof(err)) != 0)
			fail_msg("%s", err);
	}
	assert_int_equal(dem_run(d, 20000, err, sizeof(err)), 0);
	return R0 - d->z[0];
}

/* The slab's unloading law (dem.h), written out again from its statement:
 * on a dent dp, at the load F, the approach is dr + u0 (F / Fp)^(2/3). */
struct slab {
	double dy, Fy, dp, ap2, Fp, u0, dr;
};

static struct slab
slab_of(double H, double dp)
{
	const double ys = estar(), hc = 3.0 * PI * H / (4.0 * ys);
	struct slab s;

	s.dy = R0 * hc * hc;
	s.Fy = 4.0 / 3.0 * ys * sqrt(R0) * pow(s.dy, 1.5);
	s.dp = dp;
	s.ap2 = R0 * (s.dy + 2.0 * dp);
	s.Fp = H * PI * s.ap2;
	s.u0 = 3.0 * s.Fp / (4.0 * ys * sqrt(s.ap2));
	s.dr = dp + s.dy - s.u0;
	return s;
}

static double
unload_approach(const struct slab *s, double F)
{
	return s->dr + s->u0 * pow(F / s->Fp, 2.0 / 3.0);
}

/* The work of loading from contact to the approach dy + dp: Hertz to the
 * yield point, then F = H pi R (2 dn - dy). */
static double
load_work(const struct slab *s, double H)
{
	const double dn = s->dy + s->dp;

	return 0.4 * s->Fy * s->dy
	       + H * PI * R0 * ((dn * dn - s->dy * s->dy) - s->dy * (dn - s->dy));
}

/* A sphere pressed on an elastic-perfectly-plastic wall: the Hertz
 * approach below the hardness, the plastic branch F = H pi R (de_y + 2 dp)
 * above it, and the dent kept on unloading. */
static void
test_sphere_on_plastic_wall(void **state)
{
	const double H = 30e6;               /* e.g. twice a UCS of 15 MPa */
	const double cp = 4.0 * estar() / (3.0 * PI);
	const double dy = R0 * (H / cp) * (H / cp);
	const double Fy = 4.0 / 3.0 * estar() * sqrt(R0) * pow(dy, 1.5);
	struct dem_params p = params(0.5, 0.5, 0.0);
	struct dem_box b = open_box(4 * R0);
	const double nrm[3] = { 0, 0, 1 };
	double x[3] = { 0, 0, R0 }, v[3] = { 0, 0, 0 }, got, want, dp;
	char err[FR_ERRLEN];
	struct dem_embed em;
	struct dem *d = dem_new(&p, &b, 1, err, sizeof(err));
	int w;

	(void)state;
	assert_non_null(d);
	dem_add(d, x, v, R0);
	w = dem_add_wall(d, nrm, 0.0, &SAND);
	d->wall[w].hardness = H;
	assert_int_equal(dem_prepare(d, err, sizeof(err)), 0);
	d->p.drag = 0.01 / d->dt;
	/* elastic: half the yield load */
	got = load_to(d, 0.0, 0.5 * Fy, 20000);
	want = pow(9.0 * 0.25 * Fy * Fy / (16.0 * R0 * estar() * estar()), 1.0 / 3.0);
	printf("# yield at %.4g N, %.4g m; F = %.4g N: approach %.6g m (Hertz %.6g)\n",
	       Fy, dy, 0.5 * Fy, got, want);
	assert_true(fabs(got / want - 1) < 1e-3);
	assert_int_equal(dem_wall_embedment(d, w, &em), 0);
	assert_int_equal(em.count, 0);
	/* plastic: 3 and 10 times the yield load */
	for (int k = 0; k < 2; k++) {
		double F = (k == 0 ? 3.0 : 10.0) * Fy;

		got = load_to(d, k == 0 ? 0.5 * Fy : 3.0 * Fy, F, 40000);
		dp = 0.5 * (F / (H * PI * R0) - dy);
		assert_int_equal(dem_wall_embedment(d, w, &em), 0);
		printf("# F = %.4g N: approach %.6g m (plastic branch %.6g), embedment "
		       "%.6g m (%.6g)\n", F, got, dy + dp, em.mean, dp);
		assert_int_equal(em.count, 1);
		assert_true(fabs(got / (dy + dp) - 1) < 3e-3);
		assert_true(fabs(em.mean / dp - 1) < 5e-3);
	}
	/* unloading to the elastic range keeps the dent */
	dp = em.mean;
	got = load_to(d, 10.0 * Fy, 0.5 * Fy, 40000);
	{
		struct slab sl = slab_of(H, dp);

		want = unload_approach(&sl, 0.5 * Fy);
	}
	assert_int_equal(dem_wall_embedment(d, w, &em), 0);
	printf("# unloaded to %.4g N: approach %.6g m (%.6g), embedment %.6g m kept\n",
	       0.5 * Fy, got, want, em.mean);
	assert_true(em.mean == dp);
	assert_true(fabs(got / want - 1) < 1e-3);
	dem_free(d);
}

/* The slab's unloading branch, quasi-statically: a sphere pressed to 10
 * times its yield load, then unloaded in steps to nearly nothing.  Each
 * approach is the law's dr + u0 (F / Fp)^(2/3) within 1e-3 u0 (the settled
 * drag run leaves about 1e-4), and the last one, at 1e-4 Fp, is the
 * residual dent dr within 0.005 u0 (the law puts it 0.0022 u0 above dr);
 * the embedment dp stays as it was. */
static void
test_plastic_unloading_curve(void **state)
{
	const double H = 30e6;
	struct dem_params p = params(0.5, 0.5, 0.0);
	struct dem_box b = open_box(4 * R0);
	const double nrm[3] = { 0, 0, 1 }, frac[] = { 0.7, 0.4, 0.1, 0.01, 1e-4 };
	double x[3] = { 0, 0, R0 }, v[3] = { 0, 0, 0 }, got, want, last;
	char err[FR_ERRLEN];
	struct dem_embed em;
	struct slab sl = slab_of(H, 0.0);
	struct dem *d = dem_new(&p, &b, 1, err, sizeof(err));
	int w;

	(void)state;
	assert_non_null(d);
	dem_add(d, x, v, R0);
	w = dem_add_wall(d, nrm, 0.0, &SAND);
	d->wall[w].hardness = H;
	assert_int_equal(dem_prepare(d, err, sizeof(err)), 0);
	d->p.drag = 0.01 / d->dt;
	load_to(d, 0.0, 10.0 * sl.Fy, 40000);
	assert_int_equal(dem_wall_embedment(d, w, &em), 0);
	assert_int_equal(em.count, 1);
	sl = slab_of(H, em.mean);
	printf("# dent dp %.5g m, de_y %.5g m, u0 %.5g m, residual dr %.5g m, Fp %.5g N\n",
	       sl.dp, sl.dy, sl.u0, sl.dr, sl.Fp);
	last = 10.0 * sl.Fy;
	for (size_t k = 0; k < sizeof(frac) / sizeof(frac[0]); k++) {
		double F = frac[k] * sl.Fp;

		got = load_to(d, last, F, 20000);
		last = F;
		want = unload_approach(&sl, F);
		printf("# unloaded to %.4g Fp: approach %.7g m, law %.7g m (%.2g u0)\n",
		       frac[k], got, want, (got - want) / sl.u0);
		assert_true(fabs(got - want) < 1e-3 * sl.u0);
		assert_int_equal(dem_wall_embedment(d, w, &em), 0);
		assert_true(em.mean == sl.dp);
	}
	assert_true(fabs(got - sl.dr) < 5e-3 * sl.u0);
	dem_free(d);
}

/* Fire a grain at v (m/s, towards the wall) at a plastic wall (its dent, if
 * any, kept from before) and return its speed after the bounce. */
static double
bounce(struct dem *d, double v)
{
	char err[FR_ERRLEN];
	long s;

	d->z[0] = R0 + 1e-7;
	d->vx[0] = d->vy[0] = 0.0;
	d->wx[0] = d->wy[0] = d->wz[0] = 0.0;
	d->vz[0] = -v;
	dem_rebase_energy(d);
	for (s = 0; s < 1000000; s++) {
		if (dem_run(d, 1, err, sizeof(err)) != 0)
			fail_msg("%s", err);
		if (d->vz[0] > 0.0 && d->z[0] > R0 + 1e-7)
			break;
	}
	assert_true(s < 1000000);
	return sqrt(d->vx[0] * d->vx[0] + d->vy[0] * d->vy[0] + d->vz[0] * d->vz[0]);
}

static struct dem *
plastic_grain(double H, double dt_fraction)
{
	struct dem_params p = params(1.0, 0.0, 0.0);   /* no damping, no friction */
	struct dem_box b = open_box(4 * R0);
	const double nrm[3] = { 0, 0, 1 };
	double x[3] = { 0, 0, R0 + 1e-7 }, v[3] = { 0, 0, 0 };
	char err[FR_ERRLEN];
	struct dem *d;
	int w;

	p.dt_fraction = dt_fraction;
	d = dem_new(&p, &b, 1, err, sizeof(err));
	assert_non_null(d);
	dem_add(d, x, v, R0);
	w = dem_add_wall(d, nrm, 0.0, &SAND);
	d->wall[w].hardness = H;
	assert_int_equal(dem_prepare(d, err, sizeof(err)), 0);
	return d;
}

/* One impact, no damping: the energy lost is the area of the loop between
 * the loading curve (Hertz, then the plastic branch) and the unloading
 * branch, 0.4 Fp u0, within 0.2 % of the impact energy. */
static void
test_plastic_impact_loop(void **state)
{
	const double H = 30e6, m = mass(R0), v0 = 11.0;
	struct dem *d = plastic_grain(H, 0.2);
	struct slab sl;
	double v1, lost, loop;

	(void)state;
	v1 = bounce(d, v0);
	sl = slab_of(H, d->wemb[0]);
	lost = 0.5 * m * (v0 * v0 - v1 * v1);
	loop = load_work(&sl, H) - 0.4 * sl.Fp * sl.u0;
	printf("# impact at %.3g m/s: dent %.5g m (%.3g de_y), rebound %.4g m/s; lost %.6g J, "
	       "loop %.6g J (%.2g of the impact energy)\n", v0, sl.dp, sl.dp / sl.dy, v1, lost,
	       loop, (lost - loop) / (0.5 * m * v0 * v0));
	assert_true(sl.dp > 3.0 * sl.dy);
	assert_true(fabs(lost - loop) < 2e-3 * 0.5 * m * v0 * v0);
	/* the rebound speed, from the energy given back */
	assert_true(fabs(0.5 * m * v1 * v1 / (0.4 * sl.Fp * sl.u0) - 1) < 5e-3);
	dem_free(d);
}

/* Slow bounces in a deep dent at 0.25 of the Rayleigh step (more than the
 * loading needs): no damping, so each bounce must give back its energy.
 * The old unloading law (F = p pi a^2 at the fixed dent, whose stiffness
 * grows as dp / sqrt(de) near lift-off) gained energy here; this one stays
 * within 1 % and never gains more than that. */
static void
test_plastic_unloading_stable(void **state)
{
	const double H = 30e6, vs[] = { 1.0, 0.3, 0.1, 0.03 };
	const double fr[] = { 0.25, 0.5 };

	(void)state;
	for (int f = 0; f < 2; f++) {
		struct dem *d = plastic_grain(H, fr[f]);
		struct slab sl;

		bounce(d, 11.0);          /* the dent */
		sl = slab_of(H, d->wemb[0]);
		for (int k = 0; k < 4; k++) {
			double v1 = bounce(d, vs[k]), g = v1 * v1 / (vs[k] * vs[k]) - 1;

			printf("# dt %.2g Rayleigh, dent %.3g de_y: bounce at %.3g m/s, energy "
			       "gained %.3g\n", fr[f], sl.dp / sl.dy, vs[k], g);
			assert_true(fabs(g) < 1e-2);
			assert_true(d->wemb[0] == sl.dp);   /* below the dent's load */
		}
		dem_free(d);
	}
}

/* A small pack between two soft-rock slabs (periodic across x and y), the
 * top one a servo platen: each stage settles within 1 % of its stress, the
 * embedment grows with the stress on both faces, and unloading keeps it. */
static void
test_platen_stages_embedment(void **state)
{
	const double L = 12 * R0, T = 12 * R0, H = 30e6;
	struct dem_params p = params(0.5, 0.5, 0.0);
	struct dem_box b = { { 0, 0, 0 }, { L, L, T }, { 1, 1, 0 } };
	struct dem_pack_spec ps = { { 0, 0, 0 }, { L, L, T }, 0.6,
				    { 1.6 * R0, 2.4 * R0, NULL, NULL, 0 }, 7, 3000, 0.0 };
	const double up[3] = { 0, 0, 1 }, down[3] = { 0, 0, -1 };
	const double stages[] = { 0.5e6, 1e6, 2e6, 0.5e6 };
	double last_sum[2] = { 0, 0 };
	char err[FR_ERRLEN];
	struct dem *d = dem_new(&p, &b, 2000, err, sizeof(err));
	int bot, top;

	(void)state;
	assert_non_null(d);
	bot = dem_add_wall(d, up, 0.0, &SAND);
	top = dem_add_wall(d, down, -T, &SAND);
	assert_true(dem_pack_place(d, &ps, err, sizeof(err)) > 100);
	assert_int_equal(dem_prepare(d, err, sizeof(err)), 0);
	assert_int_equal(dem_pack_grow(d, &ps, err, sizeof(err)), 0);
	/* the slabs turn soft once the pack is made */
	d->wall[bot].hardness = d->wall[top].hardness = H;
	for (int k = 0; k < 4; k++) {
		long steps;
		struct dem_embed e[2];
		int rc = dem_servo(d, top, stages[k], L * L, 0.05, 400000, &steps, err, sizeof(err));

		if (rc != 0)
			fail_msg("stage %d: %s", k, err);
		dem_wall_embedment(d, bot, &e[0]);
		dem_wall_embedment(d, top, &e[1]);
		printf("# %zu grains, %.2g MPa in %ld steps: top %.4g MPa, bottom %.4g MPa; "
		       "embedment bottom %zu grains mean %.3g p10 %.3g p90 %.3g um, "
		       "top %zu mean %.3g p10 %.3g p90 %.3g um\n", d->n, stages[k] / 1e6, steps,
		       dem_wall_stress(d, top) / 1e6, -d->wall[bot].force[2] / (L * L) / 1e6,
		       e[0].count, e[0].mean * 1e6, e[0].p10 * 1e6, e[0].p90 * 1e6,
		       e[1].count, e[1].mean * 1e6, e[1].p10 * 1e6, e[1].p90 * 1e6);
		assert_true(fabs(dem_wall_stress(d, top) / stages[k] - 1) < 0.03);
		assert_true(fabs(-d->wall[bot].force[2] / (L * L) / stages[k] - 1) < 0.03);
		for (int f = 0; f < 2; f++) {
			double sum = e[f].mean * (double)e[f].count;

			assert_true(e[f].count > 0);
			assert_true(e[f].p10 <= e[f].mean && e[f].mean <= e[f].p90);
			/* loading deepens the dents; unloading keeps every one */
			if (k > 0 && k < 3)
				assert_true(sum > 1.05 * last_sum[f]);
			/* (the unloading transient may push a grain a little deeper) */
			if (k == 3)
				assert_true(sum >= last_sum[f] && sum < 1.01 * last_sum[f]);
			last_sum[f] = sum;
		}
	}
	dem_free(d);
}

/* A cloud of grains in a periodic box, random velocities. */
static struct dem *
cloud(double e, double mu, double dt, int n_side, int threads)
{
	struct dem_params p = params(e, mu, dt);
	double L = n_side * 2.6 * R0;
	struct dem_box b = { { 0, 0, 0 }, { L, L, L }, { 1, 1, 1 } };
	char err[FR_ERRLEN];
	struct dem *d;
	uint64_t s = 12345;

	p.threads = threads;
	d = dem_new(&p, &b, (size_t)(n_side * n_side * n_side), err, sizeof(err));
	assert_non_null(d);
	for (int i = 0; i < n_side; i++)
		for (int j = 0; j < n_side; j++)
			for (int k = 0; k < n_side; k++) {
				double x[3] = { (i + 0.5) * 2.6 * R0, (j + 0.5) * 2.6 * R0,
						(k + 0.5) * 2.6 * R0 }, v[3];
				for (int a = 0; a < 3; a++) {
					s = s * 6364136223846793005u + 1442695040888963407u;
					v[a] = 0.5 * ((double)(s >> 11) * 0x1.0p-53 - 0.5);
				}
				assert_int_equal(dem_add(d, x, v, R0 * (0.9 + 0.2 * ((i + j + k) % 3) / 2)), 0);
			}
	assert_int_equal(dem_prepare(d, err, sizeof(err)), 0);
	return d;
}

static void
test_momentum_cloud(void **state)
{
	struct dem *d = cloud(0.5, 0.5, 0.0, 6, 1);
	double p0[3], p1[3], scale = 0;
	char err[FR_ERRLEN];
	struct dem_energy e0, e1;

	(void)state;
	dem_momentum(d, p0);
	for (size_t i = 0; i < d->n; i++)
		scale += d->m[i] * sqrt(d->vx[i] * d->vx[i] + d->vy[i] * d->vy[i] + d->vz[i] * d->vz[i]);
	dem_energy(d, &e0);
	assert_int_equal(dem_run(d, 20000, err, sizeof(err)), 0);
	dem_momentum(d, p1);
	dem_energy(d, &e1);
	printf("# %zu grains, %ld rebuilds: momentum change %.3g of sum m|v|, "
	       "energy %.3g -> %.3g J\n", d->n, d->n_rebuild,
	       fabs(p1[0] - p0[0]) / scale, e0.balance, e1.balance);
	assert_true(d->n_rebuild > 2);
	for (int a = 0; a < 3; a++)
		assert_true(fabs(p1[a] - p0[a]) < 1e-12 * scale);
	/* collisions with e = 0.5 and friction dissipate */
	assert_true(e1.balance < 0.9 * e0.balance);
	dem_free(d);
}

/* The elastic frictionless cloud: the mean energy error over the same
 * simulated time falls as dt^2 (the peak is too chaotic to compare). */
static void
test_energy_cloud(void **state)
{
	double dtr = dem_rayleigh_dt(&SAND, 0.9 * R0), err[2];
	char msg[FR_ERRLEN];

	(void)state;
	for (int k = 0; k < 2; k++) {
		struct dem *d = cloud(1.0, 0.0, 0.2 * dtr / (1 << k), 5, 1);
		struct dem_energy e0, e;

		dem_energy(d, &e0);
		err[k] = 0;
		for (int s = 0; s < 4000 << k; s++) {
			assert_int_equal(dem_run(d, 1, msg, sizeof(msg)), 0);
			dem_energy(d, &e);
			err[k] += fabs(e.balance - e0.balance);
		}
		err[k] /= e0.balance * (4000 << k);
		printf("# cloud, dt = %.3g s: mean energy error %.3g\n", d->dt, err[k]);
		dem_free(d);
	}
	assert_true(err[0] / err[1] > 3.0 && err[0] / err[1] < 5.0);
}

/* A loaded sphere on a wall, undamped: the step at which the scheme blows
 * up is found by bisection, and lies at the linear limit 2/omega of the
 * contact stiffness; the Rayleigh step is far inside it; past the limit
 * the run is refused as unstable, never returned as NaN. */
static int
wall_run(double dt, double F, char *err, size_t n)
{
	struct dem_params p = params(1.0, 0.0, dt);
	struct dem_box b = open_box(4 * R0);
	const double nrm[3] = { 0, 0, 1 }, m = mass(R0);
	double d0 = pow(9.0 * F * F / (16.0 * R0 * estar() * estar()), 1.0 / 3.0);
	double x[3] = { 0, 0, R0 - 0.9 * d0 }, v[3] = { 0, 0, 0 };
	struct dem *d;
	int rc;

	p.g[2] = -F / m;
	d = dem_new(&p, &b, 1, err, n);
	assert_non_null(d);
	dem_add(d, x, v, R0);
	dem_add_wall(d, nrm, 0.0, &SAND);
	assert_int_equal(dem_prepare(d, err, n), 0);
	rc = dem_run(d, 20000, err, n);
	dem_free(d);
	return rc;
}

static void
test_step_stability_limit(void **state)
{
	const double F = 0.5, m = mass(R0);
	double d0 = pow(9.0 * F * F / (16.0 * R0 * estar() * estar()), 1.0 / 3.0);
	double k = 2.0 * estar() * sqrt(R0 * d0);       /* dF/d(overlap) at rest */
	double lim = 2.0 * sqrt(m / k), lo = 0.2 * lim, hi = 3.0 * lim;
	double dtr = dem_rayleigh_dt(&SAND, R0);
	char err[FR_ERRLEN];
	struct dem_params p = params(0.5, 0.5, 0.0);
	struct dem_box b = open_box(1e-3);

	(void)state;
	assert_int_equal(wall_run(lo, F, err, sizeof(err)), 0);
	assert_int_equal(wall_run(hi, F, err, sizeof(err)), FR_ERANGE);
	assert_non_null(strstr(err, "unstable: "));
	for (int it = 0; it < 12; it++) {
		double mid = 0.5 * (lo + hi);

		if (wall_run(mid, F, err, sizeof(err)) == 0)
			lo = mid;
		else
			hi = mid;
	}
	printf("# stability: blows up above %.4g s; 2/omega = %.4g s; Rayleigh step %.4g s\n",
	       hi, lim, dtr);
	assert_true(fabs(hi / lim - 1) < 0.1);
	/* the Rayleigh step is inside the limit even at this load (a mean
	 * contact pressure of about 50 MPa), and 0.2 of it by a factor 5 */
	assert_true(dtr < hi);
	assert_true(0.2 * dtr < hi / 5.0);
	assert_int_equal(wall_run(dtr, F, err, sizeof(err)), 0);
	/* a fraction above the Rayleigh step is refused up front */
	p.dt_fraction = 1.5;
	assert_null(dem_new(&p, &b, 1, err, sizeof(err)));
	assert_non_null(strstr(err, "dt_fraction"));
}

/* Same seed, same threads, same bits; the list is rebuilt and re-sorted
 * many times on the way. */
static void
test_deterministic_threads(void **state)
{
	char err[FR_ERRLEN];
	struct dem *a = cloud(0.5, 0.5, 0.0, 6, 2), *b = cloud(0.5, 0.5, 0.0, 6, 2);

	(void)state;
	assert_int_equal(dem_run(a, 3000, err, sizeof(err)), 0);
	assert_int_equal(dem_run(b, 3000, err, sizeof(err)), 0);
	assert_true(a->n_rebuild > 2);
	assert_memory_equal(a->x, b->x, a->n * sizeof(double));
	assert_memory_equal(a->vz, b->vz, a->n * sizeof(double));
	assert_memory_equal(a->wy, b->wy, a->n * sizeof(double));
	assert_int_equal(a->n_alloc, b->n_alloc);
	dem_free(a);
	dem_free(b);
}

/* The thread blocks (cut by cost, each thread's partners beyond its block
 * added in by their owner) give the one-thread forces: to 1e-9 of the
 * largest at every step of 1000 (with rebuilds), and the same grains
 * within 1e-9 of a radius at the end (the sums differ in order only).  Also
 * with more threads than the grains give work for (27 grains, 4 threads). */
static void
test_threads_same_forces(void **state)
{
	static const int cfg[][2] = { { 3, 4 }, { 6, 2 }, { 6, 3 } };   /* side, threads */
	char err[FR_ERRLEN];

	(void)state;
	for (size_t c = 0; c < sizeof(cfg) / sizeof(cfg[0]); c++) {
		const int side = cfg[c][0], T = cfg[c][1];
		struct dem *a = cloud(0.5, 0.5, 0.0, side, 1), *b = cloud(0.5, 0.5, 0.0, side, T);
		double fbig = 0.0, ferr = 0.0, xerr = 0.0;

		/* step by step, the forces compared at each */
		for (int k = 0; k < 1000; k++) {
			assert_int_equal(dem_run(a, 1, err, sizeof(err)), 0);
			assert_int_equal(dem_run(b, 1, err, sizeof(err)), 0);
			for (size_t i = 0; i < a->n; i++) {
				assert_int_equal(a->id[i], b->id[i]);
				fbig = fmax(fbig, fabs(a->fx[i]));
				ferr = fmax(ferr, fabs(a->fx[i] - b->fx[i])
						  + fabs(a->fz[i] - b->fz[i]));
			}
		}
		assert_int_equal(a->n_rebuild, b->n_rebuild);
		for (size_t i = 0; i < a->n; i++)
			xerr = fmax(xerr, fabs(a->x[i] - b->x[i]) + fabs(a->z[i] - b->z[i]));
		printf("# %zu grains, %d threads: force error %.2g of the largest, position "
		       "error after 1000 steps (%ld rebuilds) %.2g r\n", a->n, T, ferr / fbig,
		       b->n_rebuild, xerr / R0);
		assert_true(fbig > 0.0 && ferr <= 1e-9 * fbig);
		assert_true(xerr < 1e-9 * R0);
		dem_free(a);
		dem_free(b);
	}
}

/* A sheared contact keeps its tangential spring across rebuilds: the same
 * motion with a rebuild every step and with none gives the same forces. */
static void
test_history_across_rebuilds(void **state)
{
	char err[FR_ERRLEN];
	double ft[2];

	(void)state;
	for (int k = 0; k < 2; k++) {
		struct dem_params p = params(0.5, 0.5, 0.0);
		struct dem_box b = { { 0, 0, 0 }, { 20 * R0, 20 * R0, 20 * R0 }, { 1, 1, 0 } };
		struct dem *d;
		/* grain 1 below grain 0 in the input, so the sort swaps them */
		double x0[3] = { 10 * R0, 10 * R0, 10.998 * R0 }, x1[3] = { 10 * R0, 10 * R0, 9 * R0 };
		double v0[3] = { 0.01, 0, 0 }, v1[3] = { -0.01, 0, 0 };

		p.skin = k == 0 ? 1e-9 : 4 * R0;
		d = dem_new(&p, &b, 2, err, sizeof(err));
		assert_non_null(d);
		dem_add(d, x0, v0, R0);
		dem_add(d, x1, v1, R0);
		assert_int_equal(dem_prepare(d, err, sizeof(err)), 0);
		assert_int_equal(dem_run(d, 8, err, sizeof(err)), 0);
		ft[k] = d->id[0] == 0 ? d->fx[0] : d->fx[1];
		printf("# skin %.3g: %ld rebuilds, Fx on grain 0 %.6g N\n", p.skin,
		       d->n_rebuild, ft[k]);
		assert_true(k == 1 || d->n_rebuild >= 8);
		assert_true(k == 0 || d->n_rebuild == 1);
		dem_free(d);
	}
	assert_true(ft[0] < 0);   /* the spring resists the slip */
	assert_true(fabs(ft[0] - ft[1]) < 1e-9 * fabs(ft[1]));
}

/* A moving wall's work by the trapezoid.  One grain, no damping, no
 * friction, pressed between a fixed wall below and a wall above that
 * jitters: a stroke of K steps down, then K up, as a servo platen hunting
 * about its target does.  Nothing dissipates and nothing else works, so
 * kinetic + elastic - the wall's work must stay at its start to the
 * integrator's order.  Counted at the force before each move alone (the
 * old account) it rose by half of dF dx every step: dem stress case
 * 0xb15f38f3bf901dcc was refused "unstable: the energy balance rose ...
 * with no source" by that.  Here the old account is refused so at the
 * first stroke (the balance rose by 8.2e-12 J in 2 steps, against 5.8e-11
 * J of scale); by the trapezoid, over 200 strokes of 2 steps, the balance
 * moves by 3.6e-7 of the work that went in and out (asserted below 1e-3),
 * and by -8e-8 of it after the first stroke (below 1e-4: the integrator's
 * error is bounded, not cumulative). */
static void
test_wall_work_trapezoid(void **state)
{
	struct dem_params p = params(1.0, 0.0, 0.0);
	struct dem_box b = open_box(4 * R0);
	const double up[3] = { 0, 0, 1 }, down[3] = { 0, 0, -1 };
	double x[3] = { 0, 0, R0 }, v[3] = { 0, 0, 0 };
	char err[FR_ERRLEN];
	struct dem *d;
	struct dem_energy e0, e;
	double gross = 0.0, w_prev, first = 0.0;
	int top;

	(void)state;
	p.dt_fraction = 0.2;
	d = dem_new(&p, &b, 1, err, sizeof(err));
	assert_non_null(d);
	dem_add(d, x, v, R0);
	dem_add_wall(d, up, 0.0, &SAND);
	/* the top wall's plane is n . x = off with n pointing into the grains:
	 * -z = off, so the wall at z = 2 R0 - 1e-3 R0 presses the grain */
	top = dem_add_wall(d, down, -(2.0 * R0 - 1e-3 * R0), &SAND);
	assert_int_equal(dem_prepare(d, err, sizeof(err)), 0);
	/* settle the grain between the walls first, with a drag, then no drag */
	d->p.drag = 0.05 / d->dt;
	assert_int_equal(dem_run(d, 20000, err, sizeof(err)), 0);
	d->p.drag = 0.0;
	dem_freeze(d);
	dem_rebase_energy(d);
	dem_energy(d, &e0);
	w_prev = e0.work;
	for (int k = 0; k < 200; k++) {
		for (int dir = 0; dir < 2; dir++) {
			/* 2 steps at 1e-4 R0 a step: 2e-4 R0 strokes, a fifth of
			 * the overlap */
			d->wall[top].vel = (dir == 0 ? 1.0 : -1.0) * 1e-4 * R0 / d->dt;
			if (dem_run(d, 2, err, sizeof(err)) != 0)
				fail_msg("stroke %d: %s", k, err);
			dem_energy(d, &e);
			gross += fabs(e.work - w_prev);
			w_prev = e.work;
		}
		if (k == 0)
			first = e.balance - e0.balance;
	}
	d->wall[top].vel = 0.0;
	dem_energy(d, &e);
	printf("# jittering wall: work in and out %.4g J, balance moved %.4g J (%.3g of it), "
	       "drift after the first stroke %.3g of it\n", gross, e.balance - e0.balance,
	       (e.balance - e0.balance) / gross, (e.balance - e0.balance - first) / gross);
	assert_true(gross > 0.0);
	assert_true(fabs(e.balance - e0.balance) < 1e-3 * gross);
	assert_true(fabs(e.balance - e0.balance - first) < 1e-4 * gross);
	dem_free(d);
}

/* Gravity's work is not summed step by step but telescoped (the change of
 * sum m g . x over a run); the periodic wrap at rebuilds moves grains by a
 * box length without any work.  Grains falling freely through a box that
 * is periodic along g, wrapping many times: the work equals the kinetic
 * energy gained, and the balance stays at zero to round-off. */
static void
test_gravity_work_across_wraps(void **state)
{
	struct dem_params p = params(0.5, 0.5, 0.0);
	const double L = 20 * R0;
	struct dem_box b = { { 0, 0, 0 }, { L, L, L }, { 1, 1, 1 } };
	char err[FR_ERRLEN];
	struct dem *d;
	struct dem_energy e;

	(void)state;
	p.g[2] = -2000.0;
	d = dem_new(&p, &b, 8, err, sizeof(err));
	assert_non_null(d);
	for (int k = 0; k < 8; k++) {
		double x[3] = { (2 + 10 * (k & 1)) * R0, (2 + 10 * (k >> 1 & 1)) * R0,
				(2 + 10 * (k >> 2 & 1)) * R0 }, v[3] = { 0, 0, 0 };

		assert_int_equal(dem_add(d, x, v, R0), 0);
	}
	assert_int_equal(dem_prepare(d, err, sizeof(err)), 0);
	/* in several runs, so that the account is closed and reopened too */
	for (int r = 0; r < 4; r++)
		assert_int_equal(dem_run(d, 5000, err, sizeof(err)), 0);
	dem_energy(d, &e);
	double fall = 0.5 * 2000.0 * pow(20000 * d->dt, 2);
	printf("# fell %.3g box lengths, %ld rebuilds: work %.6g J, kinetic %.6g J, "
	       "balance %.3g J\n", fall / L, d->n_rebuild, e.work, e.kin, e.balance);
	assert_true(fall > 5 * L);
	assert_true(d->n_rebuild > 10);
	for (size_t i = 0; i < d->n; i++)
		assert_true(d->z[i] >= 0.0 && d->z[i] < L + 0.5 * d->skin);
	assert_true(fabs(e.work - e.kin) < 1e-9 * e.kin);
	assert_true(fabs(e.balance) < 1e-9 * e.kin);
	dem_free(d);
}

/* The benchmark's settled pack as a LIGGGHTS data file: every grain once,
 * ids 1..n, full diameter and density, inside the box, with velocities. */
static void
test_bench_data_file(void **state)
{
	char path[] = "/tmp/test_dem_data_XXXXXX", err[FR_ERRLEN], line[512];
	struct dem_bench_spec s = { { 4e-3, 3e-3, 8e-3 }, 2.5e-4, 10, 1, 0.5, 1 };
	struct dem_bench_result r;
	int fd = mkstemp(path), section = 0;
	size_t natoms = 0, nat = 0, nvel = 0;
	unsigned char *seen;
	FILE *f;

	(void)state;
	assert_true(fd >= 0);
	close(fd);
	memset(&r, 0, sizeof(r));
	setenv("DEM_BENCH_DATA", path, 1);
	assert_int_equal(dem_bench_run(&s, &r, err, sizeof(err)), 0);
	unsetenv("DEM_BENCH_DATA");
	assert_true(r.particles > 400);
	seen = calloc(r.particles + 1, 1);
	assert_non_null(seen);
	f = fopen(path, "r");
	assert_non_null(f);
	while (fgets(line, sizeof(line), f)) {
		size_t id;
		int type;
		double dia, rho, x[3], v[6];

		if (sscanf(line, "%zu atoms", &natoms) == 1 && strstr(line, "atoms"))
			continue;
		if (strncmp(line, "Atoms", 5) == 0 || strncmp(line, "Velocities", 10) == 0) {
			section = line[0] == 'A' ? 1 : 2;
			continue;
		}
		if (section == 1 && sscanf(line, "%zu %d %lf %lf %lf %lf %lf", &id, &type, &dia,
					   &rho, &x[0], &x[1], &x[2]) == 7) {
			assert_true(id >= 1 && id <= r.particles && !seen[id]);
			seen[id] = 1;
			assert_int_equal(type, 1);
			assert_true(fabs(dia - 5e-4) < 1e-9 && rho == 2650.0);
			for (int a = 0; a < 3; a++)
				assert_true(x[a] > 0.0 && x[a] < s.box[a]);
			nat++;
		} else if (section == 2 && sscanf(line, "%zu %lf %lf %lf %lf %lf %lf", &id, &v[0],
						  &v[1], &v[2], &v[3], &v[4], &v[5]) == 7) {
			assert_true(id >= 1 && id <= r.particles);
			nvel++;
		}
	}
	fclose(f);
	unlink(path);
	free(seen);
	printf("# data file: %zu atoms declared, %zu listed, %zu velocities\n", natoms, nat, nvel);
	assert_int_equal(natoms, r.particles);
	assert_int_equal(nat, r.particles);
	assert_int_equal(nvel, r.particles);
}

/* The force on grain id 0 of a pair overlapping by 1 % of R0 along x, in
 * a box periodic on every axis, L = side R0; the pair centred at x0 (the
 * second grain on its -x side, across the boundary when x0 is near lo).
 * Returns 0, or dem_prepare's code with its message in err. */
static int
pair_force(double side, double x0, double f[3], double dn_out[1], char *err, size_t n)
{
	struct dem_params p = params(0.5, 0.0, 0.0);
	const double L = side * R0, sep = 2.0 * R0 * 0.99;
	struct dem_box b = { { 0, 0, 0 }, { L, L, L }, { 1, 1, 1 } };
	struct dem *d = dem_new(&p, &b, 2, err, n);
	double xa[3] = { x0 + 0.5 * sep, 0.5 * L, 0.5 * L }, xb[3] = { x0 - 0.5 * sep, 0.5 * L, 0.5 * L };
	const double v[3] = { 0, 0, 0 };
	int rc;

	assert_non_null(d);
	if (xb[0] < 0)
		xb[0] += L;
	assert_int_equal(dem_add(d, xa, v, R0), 0);
	assert_int_equal(dem_add(d, xb, v, R0), 0);
	if ((rc = dem_prepare(d, err, n)) == 0) {
		size_t a = d->id[0] == 0 ? 0 : 1;

		f[0] = d->fx[a];
		f[1] = d->fy[a];
		f[2] = d->fz[a];
		dn_out[0] = 2.0 * R0 - sep;
		assert_int_equal(dem_contacts(d), 1);
	}
	dem_free(d);
	return rc;
}

/* The minimum image (dem_impl.h dem_min_image, one rule for every loop):
 * a pair touching across the periodic boundary feels the force it feels in
 * the middle of the box, the Hertz force 4/3 E* sqrt(R dn) dn, in a box
 * just wider than the list allows (3 cutoffs, 2 R0 + skin each; 2.3 R0
 * here); a narrower box is refused with its length and the minimum, so no
 * grain can meet two images of one neighbour. */
static void
test_min_image_across_boundary(void **state)
{
	char err[FR_ERRLEN];
	double fm[3], fb[3], dn, hertz;

	(void)state;
	assert_int_equal(pair_force(7.0, 3.5 * R0, fm, &dn, err, sizeof(err)), 0);
	assert_int_equal(pair_force(7.0, 0.2 * R0, fb, &dn, err, sizeof(err)), 0);
	hertz = 4.0 / 3.0 * estar() * sqrt(0.5 * R0 * dn) * dn;
	printf("# across the boundary %.9g N, in the middle %.9g N, Hertz %.9g N\n", fb[0], fm[0],
	       hertz);
	assert_true(fabs(fm[0] / hertz - 1) < 1e-9);
	assert_true(fabs(fb[0] / fm[0] - 1) < 1e-9);
	assert_true(fabs(fb[1]) < 1e-12 * hertz && fabs(fb[2]) < 1e-12 * hertz);
	/* below 3 cutoffs: refused, naming the axis, its length and the minimum */
	assert_int_equal(pair_force(6.5, 3.25 * R0, fb, &dn, err, sizeof(err)), FR_EINVAL);
	printf("# 6.5 R0: %s\n", err);
	assert_non_null(strstr(err, "periodic axis x is "));
	assert_non_null(strstr(err, "expected at least 3 cutoffs"));
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_hertz_impact_time_and_overlap),
		cmocka_unit_test(test_restitution),
		cmocka_unit_test(test_energy_order),
		cmocka_unit_test(test_sphere_on_wall),
		cmocka_unit_test(test_sphere_on_plastic_wall),
		cmocka_unit_test(test_plastic_unloading_curve),
		cmocka_unit_test(test_plastic_impact_loop),
		cmocka_unit_test(test_plastic_unloading_stable),
		cmocka_unit_test(test_platen_stages_embedment),
		cmocka_unit_test(test_momentum_cloud),
		cmocka_unit_test(test_energy_cloud),
		cmocka_unit_test(test_step_stability_limit),
		cmocka_unit_test(test_deterministic_threads),
		cmocka_unit_test(test_threads_same_forces),
		cmocka_unit_test(test_history_across_rebuilds),
		cmocka_unit_test(test_gravity_work_across_wraps),
		cmocka_unit_test(test_wall_work_trapezoid),
		cmocka_unit_test(test_bench_data_file),
		cmocka_unit_test(test_min_image_across_boundary),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
