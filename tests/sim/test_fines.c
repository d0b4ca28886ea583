/* test_fines.c -- fines as Lagrangian parcels (sim/cfd/fines.h):
 * Stokes and Schiller-Naumann settling against the analytic terminal
 * speeds, the implicit drag at steps of 100 relaxation times, exact parcel
 * books through a generated pack, the constant-lambda limit against
 * Herzig's exponential profile, parcel convergence with its observed
 * order, attachment and detachment, no work without suspended fines, and
 * determinism for a seed.  The capture laws: the bridging law against its
 * Poisson tail (none below d_f/d_t = 0.1), the collision efficiency's
 * three terms with their scalings, collision-limited attachment through
 * a generated pack against lambda = 3 (1 - eps) eta / (2 d), and bridging
 * through the pack: a jump across the onset, not every fine above it, a
 * rise with the concentration and convergence in the parcel count (the
 * last three fail with the old fixed p_bridge law).  The transport in a
 * dense pack (porosity 0.31): a pulse crosses in about L / u and a steady
 * feed's suspended concentration is the feed's (both fail with the old
 * slide-and-wait contact rule); deposits narrow the throats by twice
 * their coating, whatever the parcel count.  Drag release: attached and
 * wedged fines released exactly across their analytic critical speed,
 * throat-strained ones kept. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <math.h>
#include <cmocka.h>
#include "cfd.h"
#include "fines.h"
#include "fines_search.h"
#include "err.h"
#include "test_cfd_packgen.h"

static const double MU = 1e-3, RHO = 1000.0, G = 9.81, RHOF = 2650.0;
static const double D0 = 250e-6;
static const double PI_ = 3.14159265358979323846;

/* A fines model without grains in a box of side L, one cell, periodic
 * across the flow, gravity -z. */
static struct fines_params
free_params(double d_f, double L)
{
	struct fines_params p = {
		.n = { 1, 1, 1 }, .lo = { 0, 0, 0 }, .hi = { L, L, L },
		.periodic = { 0, 1, 1 }, .mu = MU, .rho = RHO, .g = { 0, 0, -G },
		.d_f = d_f, .rho_f = RHOF, .m_parcel = 1e-12, .capacity = 16, .seed = 1,
	};
	return p;
}

/* Stokes: the exact trajectory from rest, at dt = tau / 10 and 100 tau. */
static void
test_stokes_settling(void **state)
{
	(void)state;
	const double d_f = 10e-6;
	const double tau = RHOF * d_f * d_f / (18 * MU);
	const double vt = tau * G * (1 - RHO / RHOF);
	const double re = RHO * vt * d_f / MU;
	const double factors[2] = { 0.1, 100.0 };
	char err[FR_ERRLEN];

	assert_true(re < 0.1);
	for (int k = 0; k < 2; k++) {
		struct fines_params p = free_params(d_f, 1.0);
		struct fines *f = fines_new(&p, NULL, err, sizeof err);
		assert_non_null(f);
		const double x0[3] = { 0.5, 0.5, 0.5 }, v0[3] = { 0, 0, 0 };
		long id = fines_add(f, x0, v0, err, sizeof err);
		assert_true(id >= 0);
		double dt = factors[k] * tau, t = 0;
		for (int s = 0; s < (k ? 200 : 400); s++) {
			assert_int_equal(fines_step(f, dt, err, sizeof err), 0);
			t += dt;
		}
		size_t n;
		const struct fines_parcel *q = fines_parcels(f, &n);
		double zx = 0.5 - vt * (t - tau * (1 - exp(-t / tau)));
		printf("Stokes, dt = %g tau: v = %.6e m/s (terminal %.6e, Re %.3g), "
		       "z error %.2e of the fall\n", factors[k], -q[id].v[2], vt, re,
		       fabs(q[id].x[2] - zx) / (0.5 - zx));
		assert_true(fabs(-q[id].v[2] / vt - 1) < 1e-9);
		assert_true(fabs(q[id].x[2] - zx) < 1e-9 * (0.5 - zx) + 1e-14);
		assert_true(fabs(q[id].x[0] - 0.5) < 1e-15 && fabs(q[id].v[0]) < 1e-15);
		fines_free(f);
	}
}

/* Schiller-Naumann: the terminal speed solving v = tau g' / f(Re(v)). */
static void
test_schiller_naumann(void **state)
{
	(void)state;
	const double d_f = 100e-6;
	const double tau = RHOF * d_f * d_f / (18 * MU), gp = G * (1 - RHO / RHOF);
	double v = tau * gp, lo = 0, hi = tau * gp;
	char err[FR_ERRLEN];

	/* bisection on v f(Re(v)) - tau g' (monotone in v) */
	for (int i = 0; i < 200; i++) {
		double m = 0.5 * (lo + hi), re = RHO * m * d_f / MU;
		if (m * (1 + 0.15 * pow(re, 0.687)) > tau * gp)
			hi = m;
		else
			lo = m;
	}
	v = 0.5 * (lo + hi);
	double re = RHO * v * d_f / MU;
	assert_true(re > 0.1);
	assert_true(tau * gp / v - 1 > 0.05);   /* the test tells the laws apart */
	for (int k = 0; k < 2; k++) {
		double dt = k ? 100 * tau : 0.1 * tau;
		struct fines_params p = free_params(d_f, 10.0);
		struct fines *f = fines_new(&p, NULL, err, sizeof err);
		assert_non_null(f);
		const double x0[3] = { 5, 5, 5 }, v0[3] = { 0, 0, 0 };
		long id = fines_add(f, x0, v0, err, sizeof err);
		assert_true(id >= 0);
		for (int s = 0; s < (k ? 100 : 2000); s++)
			assert_int_equal(fines_step(f, dt, err, sizeof err), 0);
		size_t n;
		const struct fines_parcel *q = fines_parcels(f, &n);
		printf("Schiller-Naumann, dt = %g tau: v = %.6e m/s, terminal %.6e (Re %.3f), "
		       "Stokes would be %.6e; error %.2e\n", dt / tau, -q[id].v[2], v, re,
		       tau * gp, fabs(-q[id].v[2] / v - 1));
		assert_true(fabs(-q[id].v[2] / v - 1) < 0.01);
		assert_true(isfinite(q[id].x[2]));
		fines_free(f);
	}
}

/* The drag at steps of 100 tau in a moving fluid: the parcel takes the
 * fluid's velocity plus its settling, no overshoot. */
static void
test_implicit_in_flow(void **state)
{
	(void)state;
	const double d_f = 10e-6;
	const double tau = RHOF * d_f * d_f / (18 * MU);
	const double vt = tau * G * (1 - RHO / RHOF);
	char err[FR_ERRLEN];
	struct fines_params p = free_params(d_f, 1.0);
	p.n[0] = 4;
	struct fines *f = fines_new(&p, NULL, err, sizeof err);
	assert_non_null(f);
	double U[12], al[4];
	for (int c = 0; c < 4; c++) {
		U[3 * c] = 0.02 * 0.4; U[3 * c + 1] = 0; U[3 * c + 2] = 0;
		al[c] = 0.4;
	}
	assert_int_equal(fines_set_flow(f, U, al, err, sizeof err), 0);
	const double x0[3] = { 0.01, 0.5, 0.5 }, v0[3] = { -1, 0, 0.3 };
	long id = fines_add(f, x0, v0, err, sizeof err);
	size_t n;
	const struct fines_parcel *q = fines_parcels(f, &n);
	double vmax = 0;
	for (int s = 0; s < 50; s++) {
		assert_int_equal(fines_step(f, 100 * tau, err, sizeof err), 0);
		vmax = fmax(vmax, fabs(q[id].v[0] - 0.02));   /* from the first step on */
	}
	assert_true(fabs(q[id].v[0] / 0.02 - 1) < 1e-12);
	assert_true(fabs(-q[id].v[2] / vt - 1) < 1e-9);
	assert_true(vmax < 1e-12);   /* relaxed in one step, no overshoot after */
	fines_free(f);
}

/* ---- through a generated pack ------------------------------------- */

static struct tpack pack;
static struct cfd_pack cpk;
static double t_med;   /* median local throat over random points, m */

static int
setup_pack(void **state)
{
	(void)state;
	const double L[3] = { 16 * D0, 8 * D0, 8 * D0 };
	if (tp_make(&pack, L, D0, 0.52, 2026))
		return -1;
	cpk = (struct cfd_pack){ .n = pack.n, .x = pack.x, .y = pack.y, .z = pack.z,
				 .r = pack.r, .lo = { 0, 0, 0 },
				 .hi = { L[0], L[1], L[2] }, .periodic = { 1, 1, 1 } };
	return 0;
}

/* The dense pack: the same centres with the radii 1.12 times larger, so
 * neighbours overlap as in a pack compressed under closure (the tier's
 * settled packs are at porosity 0.27-0.33); its porosity measured by
 * random points. */
static double *dense_r;
static struct cfd_pack dpk;
static double dense_eps;

static int
setup_dense(void **state)
{
	if (setup_pack(state))
		return -1;
	dense_r = malloc(pack.n * sizeof *dense_r);
	if (!dense_r)
		return -1;
	for (size_t i = 0; i < pack.n; i++)
		dense_r[i] = 1.12 * pack.r[i];
	dpk = cpk;
	dpk.r = dense_r;
	uint64_t s = 31;
	int in = 0, ns = 20000;
	for (int k = 0; k < ns; k++) {
		double x[3] = { pack.L[0] * tp_unit(&s), pack.L[1] * tp_unit(&s),
				pack.L[2] * tp_unit(&s) };
		for (size_t i = 0; i < pack.n; i++) {
			double dx = tp_min_image(x[0] - pack.x[i], pack.L[0]);
			double dy = tp_min_image(x[1] - pack.y[i], pack.L[1]);
			double dz = tp_min_image(x[2] - pack.z[i], pack.L[2]);
			if (dx * dx + dy * dy + dz * dz < dense_r[i] * dense_r[i]) {
				in++;
				break;
			}
		}
	}
	dense_eps = 1.0 - (double)in / ns;
	return 0;
}

static int
teardown_pack(void **state)
{
	(void)state;
	tp_free(&pack);
	return 0;
}

static int
teardown_dense(void **state)
{
	free(dense_r);
	dense_r = NULL;
	return teardown_pack(state);
}

static struct fines_params
pack_params(double d_f, double m_parcel)
{
	struct fines_params p = {
		.n = { 6, 3, 3 }, .lo = { 0, 0, 0 },
		.hi = { pack.L[0], pack.L[1], pack.L[2] }, .periodic = { 0, 1, 1 },
		.mu = MU, .rho = RHO, .g = { 0, 0, -G }, .d_f = d_f, .rho_f = RHOF,
		.m_parcel = m_parcel, .capacity = 1 << 14, .seed = 7,
	};
	return p;
}

/* A uniform superficial flow along x through the pack's porosity. */
static void
pack_flow(struct fines *f, const struct fines_params *p, double u_int)
{
	size_t nc = (size_t)p->n[0] * p->n[1] * p->n[2];
	double U[3 * 54], al[54];
	assert_true(nc <= 54);
	for (size_t c = 0; c < nc; c++) {
		al[c] = 1 - pack.solid;
		U[3 * c] = u_int * al[c]; U[3 * c + 1] = 0; U[3 * c + 2] = 0;
	}
	assert_true(fines_set_flow(f, U, al, NULL, 0) >= 0);
}

/* The same with a fluid fraction eps. */
static void
pack_flow_eps(struct fines *f, const struct fines_params *p, double u_int, double eps)
{
	size_t nc = (size_t)p->n[0] * p->n[1] * p->n[2];
	double U[3 * 54], al[54];
	assert_true(nc <= 54);
	for (size_t c = 0; c < nc; c++) {
		al[c] = eps;
		U[3 * c] = u_int * eps; U[3 * c + 1] = 0; U[3 * c + 2] = 0;
	}
	assert_true(fines_set_flow(f, U, al, NULL, 0) >= 0);
}

static void
check_books(const struct fines *f)
{
	struct fines_books b;
	size_t n, ns = 0, nr = 0;
	uint64_t bym = 0;
	fines_books(f, &b);
	const struct fines_parcel *q = fines_parcels(f, &n);
	for (size_t i = 0; i < n; i++) {
		ns += q[i].state == FINES_SUSPENDED;
		nr += q[i].state == FINES_RETAINED;
	}
	for (int m = 0; m < FINES_NMECH; m++)
		bym += b.by_mech[m];
	assert_true(b.injected == b.suspended + b.retained + b.out_outlet + b.out_inlet);
	assert_true(b.suspended == ns && b.retained == nr && b.retained == bym);
}

static void
test_throats(void **state)
{
	(void)state;
	char err[FR_ERRLEN];
	struct fines_params p = pack_params(1e-6, 1e-12);
	struct fines *f = fines_new(&p, &cpk, err, sizeof err);
	assert_non_null(f);
	assert_int_equal(fines_ngrains(f), pack.n);
	enum { NS = 4001 };
	static double ts[NS];
	uint64_t s = 99;
	for (int i = 0; i < NS; i++) {
		double n[3];
		for (int a = 0; a < 3; a++)
			n[a] = 2 * tp_unit(&s) - 1;
		size_t g = (size_t)(tp_unit(&s) * pack.n);
		ts[i] = fines_throat(f, g, n);
		assert_true(ts[i] >= 0);
	}
	/* insertion-free median: sort a copy */
	for (int i = 1; i < NS; i++)
		for (int j = i; j > 0 && ts[j - 1] > ts[j]; j--) {
			double t = ts[j]; ts[j] = ts[j - 1]; ts[j - 1] = t;
		}
	t_med = ts[NS / 2];
	printf("local throats over %d random grain points: 10%% %.3f, median %.3f, "
	       "90%% %.3f grain diameters\n", NS, ts[NS / 10] / D0, t_med / D0,
	       ts[9 * NS / 10] / D0);
	/* a dense random pack: pores a fraction of a grain, not zero, not huge */
	assert_true(t_med > 0.05 * D0 && t_med < 1.0 * D0);
	/* exact for a lone pair: two grains, the sphere between them */
	fines_free(f);
	double x[2] = { 1e-3, 1e-3 + 2 * 125e-6 + 50e-6 }, y[2] = { 1e-3, 1e-3 },
	       z[2] = { 1e-3, 1e-3 }, r[2] = { 125e-6, 125e-6 };
	struct cfd_pack two = { .n = 2, .x = x, .y = y, .z = z, .r = r, .lo = { 0, 0, 0 },
				.hi = { 2e-3, 2e-3, 2e-3 } };
	struct fines_params q = free_params(1e-6, 2e-3);
	q.n[0] = 2;
	f = fines_new(&q, &two, err, sizeof err);
	assert_non_null(f);
	const double nx[3] = { 1, 0, 0 };
	assert_true(fabs(fines_throat(f, 0, nx) - 50e-6) < 1e-12);
	fines_free(f);
	/* three touching grains on a triangle: the classic constriction
	 * 2 R (2 / sqrt 3 - 1) = 0.1547 d */
	const double R = 125e-6, h3 = sqrt(3.0) * R;
	double x3[3] = { 1e-3 - R, 1e-3 + R, 1e-3 }, y3[3] = { 1e-3, 1e-3, 1e-3 + h3 },
	       z3[3] = { 1e-3, 1e-3, 1e-3 }, r3[3] = { R, R, R };
	struct cfd_pack tri = { .n = 3, .x = x3, .y = y3, .z = z3, .r = r3,
				.lo = { 0, 0, 0 }, .hi = { 2e-3, 2e-3, 2e-3 } };
	f = fines_new(&q, &tri, err, sizeof err);
	assert_non_null(f);
	const double toc[3] = { R, h3 / 3, 0 };   /* grain 0 toward the centroid */
	double dt3 = fines_throat(f, 0, toc);
	printf("triangle of touching grains: d_t = %.6f d (exact %.6f)\n", dt3 / (2 * R),
	       2 / sqrt(3.0) - 1);
	assert_true(fabs(dt3 - 2 * R * (2 / sqrt(3.0) - 1)) < 1e-9 * R);
	fines_free(f);
}

/* Run: inject `mass` in `ninj` shots over the first steps, then step until
 * nothing is suspended (or maxsteps); books checked at every step. */
static void
run_pack(struct fines *f, double mass, int ninj, double dt, int maxsteps)
{
	char err[FR_ERRLEN];
	for (int s = 0; s < maxsteps; s++) {
		if (s < ninj)
			assert_true(fines_inject(f, mass / ninj, err, sizeof err) >= 0);
		assert_int_equal(fines_step(f, dt, err, sizeof err), 0);
		check_books(f);
		struct fines_books b;
		fines_books(f, &b);
		if (s >= ninj && b.suspended == 0)
			break;
	}
}

static void
test_books_exact(void **state)
{
	(void)state;
	char err[FR_ERRLEN];
	const double mp = 1e-13;
	struct fines_params p = pack_params(0.05 * t_med, mp);
	/* every law on: straining, bridging, and attachment limited by a fixed
	 * collision efficiency (adhesion far above the drag) */
	p.f_adh = 1e-6;
	p.collision = 0.02;
	struct fines *f = fines_new(&p, &cpk, err, sizeof err);
	assert_non_null(f);
	pack_flow(f, &p, 0.01);
	clock_t c0 = clock();
	run_pack(f, 3000.5 * mp, 30, 0.01, 400);
	double cpu = (double)(clock() - c0) / CLOCKS_PER_SEC;
	struct fines_books b;
	fines_books(f, &b);
	printf("throughput (printed, not asserted): %.3g parcel sub-steps per CPU second "
	       "in a pack of %zu grains\n", cpu > 0 ? (double)b.moves / cpu : 0.0, pack.n);
	printf("books: injected %llu = suspended %llu + retained %llu (strain %llu, bridge "
	       "%llu, attach %llu) + out %llu + back %llu; %llu contacts, %llu moves\n",
	       (unsigned long long)b.injected, (unsigned long long)b.suspended,
	       (unsigned long long)b.retained, (unsigned long long)b.by_mech[FINES_STRAIN],
	       (unsigned long long)b.by_mech[FINES_BRIDGE],
	       (unsigned long long)b.by_mech[FINES_ATTACH], (unsigned long long)b.out_outlet,
	       (unsigned long long)b.out_inlet, (unsigned long long)b.contacts,
	       (unsigned long long)b.moves);
	assert_true(b.injected == 3000);         /* the half parcel carried */
	assert_true(b.retained > 0 && b.out_outlet > 0);
	/* the deposit: exactly the retained parcels' solid volume */
	const double *dep = fines_deposit(f);
	double vs = 0;
	for (int c = 0; c < 54; c++)
		vs += dep[c];
	assert_true(fabs(vs - b.retained * mp / RHOF) <= 1e-12 * vs);
	/* no work where nothing is suspended */
	if (b.suspended == 0) {
		uint64_t m0 = b.moves;
		for (int s = 0; s < 100; s++)
			assert_int_equal(fines_step(f, 0.01, err, sizeof err), 0);
		fines_books(f, &b);
		assert_true(b.moves == m0);
	}
	/* deterministic for a seed: the same run again, the same slots */
	struct fines *g = fines_new(&p, &cpk, err, sizeof err);
	assert_non_null(g);
	pack_flow(g, &p, 0.01);
	run_pack(g, 3000.5 * mp, 30, 0.01, 400);
	struct fines_books b2;
	fines_books(g, &b2);
	size_t n1, n2;
	const struct fines_parcel *q1 = fines_parcels(f, &n1), *q2 = fines_parcels(g, &n2);
	assert_true(n1 == n2);
	assert_true(b2.retained == b.retained && b2.out_outlet == b.out_outlet);
	assert_memory_equal(q1, q2, n1 * sizeof *q1);
	fines_free(g);
	fines_free(f);
}

/* Attachment where adhesion beats drag, detachment above u_detach. */
static void
test_attach_detach(void **state)
{
	(void)state;
	char err[FR_ERRLEN];
	const double d_f = 2e-6, u = 0.01;
	struct fines_params p = pack_params(d_f, 1e-14);
	p.capture = FINES_CAP_ATTACH;
	p.u_detach = 0.05;
	p.collision = 1;   /* every fine reaches the surface within a few grains */
	/* adhesion at 3x the contact drag at u: all stick at their first contact */
	p.f_adh = 3 * 1.7009 * 3 * PI_ * MU * d_f * u;
	struct fines *f = fines_new(&p, &cpk, err, sizeof err);
	assert_non_null(f);
	pack_flow(f, &p, u);
	run_pack(f, 500 * 1e-14, 1, 0.01, 400);
	struct fines_books b;
	fines_books(f, &b);
	assert_true(b.injected == 500 && b.by_mech[FINES_ATTACH] == 500);
	size_t n;
	const struct fines_parcel *q = fines_parcels(f, &n);
	double xm = 0;
	for (size_t i = 0; i < n; i++)
		if (q[i].state == FINES_RETAINED) {
			assert_true(q[i].grain >= 0 && q[i].mech == FINES_ATTACH);
			xm += q[i].x[0] / 500;
		}
	/* above the critical speed: all released, none sticks again */
	pack_flow(f, &p, 2 * p.u_detach);
	fines_books(f, &b);
	assert_true(b.detached == 500 && b.retained == 0 && b.suspended == 500);
	run_pack(f, 0, 0, 0.002, 2000);
	fines_books(f, &b);
	printf("attach: 500 parcels stuck at a mean depth of %.2f grains; released above "
	       "%.3g m/s, %llu out, %llu still suspended\n", xm / D0, p.u_detach,
	       (unsigned long long)b.out_outlet, (unsigned long long)b.suspended);
	assert_true(b.retained == 0 && b.out_outlet + b.suspended == 500);
	assert_true(b.out_outlet >= 450);
	fines_free(f);
	/* adhesion below the drag: none sticks */
	p.f_adh = 0.3 * 1.7009 * 3 * PI_ * MU * d_f * u;
	f = fines_new(&p, &cpk, err, sizeof err);
	pack_flow(f, &p, u);
	run_pack(f, 200 * 1e-14, 1, 0.01, 400);
	fines_books(f, &b);
	assert_true(b.retained == 0);
	fines_free(f);
}

/* A steady feed through the pack: fines of d_f at volume fraction phi in
 * the pore fluid for 1 s in `np` parcels at u = 0.01 m/s, then washed out;
 * capture by the laws in `cap` (fixed eta `eta` when > 0).  Returns the
 * retained share; *bridged the bridged share. */
static double
feed(double d_f, double phi, long np, unsigned cap, double eta, double f_adh,
     double *bridged)
{
	char err[FR_ERRLEN];
	const double u = 0.01, T = 1.0, dt = 0.01;
	const double q = u * (1 - pack.solid) * pack.L[1] * pack.L[2];
	const double mass = phi * q * T * RHOF;
	struct fines_params p = pack_params(d_f, mass / (double)np);
	p.capture = cap;
	p.collision = eta;
	p.f_adh = f_adh;
	struct fines *f = fines_new(&p, &cpk, err, sizeof err);
	assert_non_null(f);
	pack_flow(f, &p, u);
	run_pack(f, mass * (1 + 1e-9), (int)(T / dt), dt, 2000);
	struct fines_books b;
	fines_books(f, &b);
	assert_true(b.suspended == 0);
	if (bridged)
		*bridged = (double)b.by_mech[FINES_BRIDGE] / (double)b.injected;
	double r = (double)b.retained / (double)b.injected;
	fines_free(f);
	return r;
}

/* The flow goes round the grains (fines.h, "The flow goes round the
 * grains"): with no capture, a pulse of parcels released at the inlet of
 * the clean dense pack crosses it in a mean time within 25 % of L / u (a tracer's mean
 * residence time is the pore volume over the flow, L / u exactly), and
 * none goes back out of the inlet beyond 2 %.  Fails on a slide that
 * keeps parcels waiting in the pockets the uniform cell velocity pushes
 * them into. */
static void
test_transit(void **state)
{
	(void)state;
	char err[FR_ERRLEN];
	const double u = 0.01, dt = 0.01, mp = 1e-15;
	const int np = 500;
	struct fines_params p = pack_params(2e-6, mp);
	p.capture = FINES_CAP_LAMBDA;
	p.lambda = 1e-9;                 /* a free path of 1e9 m: no capture */
	struct fines *f = fines_new(&p, &dpk, err, sizeof err);
	assert_non_null(f);
	pack_flow_eps(f, &p, u, dense_eps);
	assert_int_equal(fines_inject(f, (np + 0.5) * mp, err, sizeof err), np);
	struct fines_books b;
	double tsum = 0;
	uint64_t out = 0;
	int s;
	for (s = 0; s < 2000; s++) {
		assert_int_equal(fines_step(f, dt, err, sizeof err), 0);
		check_books(f);
		fines_books(f, &b);
		tsum += (double)(b.out_outlet - out) * (s + 0.5) * dt;
		out = b.out_outlet;
		if (b.suspended == 0)
			break;
	}
	double tl = pack.L[0] / u, tm = out ? tsum / (double)out : INFINITY;
	printf("dense pack, porosity %.3f\n", dense_eps);
	printf("transit, no capture: %llu of %d out at the outlet, %llu back at the inlet, "
	       "%llu still in; mean transit %.4g s against L / u = %.4g s (%.3f); %.1f "
	       "sub-steps per parcel\n", (unsigned long long)b.out_outlet, np,
	       (unsigned long long)b.out_inlet, (unsigned long long)b.suspended, tm, tl, tm / tl,
	       (double)b.moves / np);
	assert_true(b.suspended == 0);
	assert_true(b.out_inlet <= (uint64_t)(0.02 * np));
	assert_true(fabs(tm / tl - 1) < 0.25);
	fines_free(f);
}

/* A steady feed with capture off: the suspended concentration the
 * bridging law reads (fines_conc) equals the feed's in every slice of the
 * pack within 25 %, the inlet slice included (a stalled parcel counts in
 * its cell for as long as it waits, so stalls pile concentration up; it
 * was 2.5-3.2 times the feed's).  The model's own excess is the parcels'
 * mean speed, about 1 / 1.15 of u (test_transit). */
static void
test_feed_conc(void **state)
{
	(void)state;
	char err[FR_ERRLEN];
	const double u = 0.01, dt = 0.01, d_f = 2e-6, phi = 0.01;
	const double q = u * dense_eps * pack.L[1] * pack.L[2];
	const double rate = phi * q * RHOF;            /* kg/s of fines */
	const double mp = rate * dt / 10;              /* 10 parcels a step */
	struct fines_params p = pack_params(d_f, mp);
	p.capture = FINES_CAP_LAMBDA;
	p.lambda = 1e-9;
	struct fines *f = fines_new(&p, &dpk, err, sizeof err);
	assert_non_null(f);
	pack_flow_eps(f, &p, u, dense_eps);
	const int nx = p.n[0], ns = p.n[1] * p.n[2];
	double col[6] = { 0 };
	const double n_feed = phi / (PI_ / 6 * d_f * d_f * d_f);
	/* 0.7 s to fill (1.75 L / u), then 0.8 s averaged */
	int nav = 0;
	for (int s = 0; s < 150; s++) {
		assert_true(fines_inject(f, rate * dt, err, sizeof err) >= 0);
		assert_int_equal(fines_step(f, dt, err, sizeof err), 0);
		if (s < 70)
			continue;
		const double *c = fines_conc(f);
		for (int j = 0; j < ns; j++)
			for (int i = 0; i < nx; i++)
				col[i] += c[(size_t)i + (size_t)nx * (size_t)j] / ns;
		nav++;
	}
	check_books(f);
	printf("steady feed, no capture: suspended concentration over the feed's by slice:");
	for (int i = 0; i < nx; i++)
		printf(" %.3f", col[i] / nav / n_feed);
	printf("\n");
	for (int i = 0; i < nx; i++)
		assert_true(fabs(col[i] / nav / n_feed - 1) < 0.25);
	fines_free(f);
}

/* Deposits narrow the throats (fines.h): with the whole pack in one cell,
 * every grain carries the coating delta = retained volume / the grains'
 * surface, so a local throat of the face's three grains (or two) is the
 * clean one less 2 delta (the circle's centre is the centres'; a few
 * faces pick other neighbours, the contact point being delta further
 * out).  delta depends on the retained mass, not on the parcel count. */
static double
coat_feed(long np, double M, double *delta, double *frac_exact, double *mean_drop)
{
	char err[FR_ERRLEN];
	struct fines_params p = pack_params(2e-6, M / (double)np);
	p.n[0] = p.n[1] = p.n[2] = 1;
	p.capture = FINES_CAP_LAMBDA;
	p.lambda = 2000;                 /* exp(-8) out: nearly all retained */
	struct fines *f = fines_new(&p, &cpk, err, sizeof err);
	struct fines *g = fines_new(&p, &cpk, err, sizeof err);
	assert_non_null(f);
	assert_non_null(g);
	pack_flow(f, &p, 0.01);
	pack_flow(g, &p, 0.01);
	run_pack(f, M * (1 + 1e-9), 10, 0.05, 400);
	struct fines_books b;
	fines_books(f, &b);
	double S = 0;
	for (size_t i = 0; i < pack.n; i++)
		S += 4 * PI_ * pack.r[i] * pack.r[i];
	*delta = (double)b.retained * p.m_parcel / RHOF / S;
	/* the same volume handed in as carried (a retired handle's) coats
	 * alike; a negative volume is refused */
	struct fines *h = fines_new(&p, &cpk, err, sizeof err);
	assert_non_null(h);
	double vol = (double)b.retained * p.m_parcel / RHOF, bad = -1e-12;
	assert_int_equal(fines_set_carried(h, &bad, err, sizeof err), FR_EINVAL);
	assert_int_equal(fines_set_carried(h, &vol, err, sizeof err), 0);
	uint64_t s = 77;
	int n = 0, exact = 0;
	double drop = 0;
	for (int k = 0; k < 2000; k++) {
		double nv[3];
		for (int a = 0; a < 3; a++)
			nv[a] = 2 * tp_unit(&s) - 1;
		size_t gi = (size_t)(tp_unit(&s) * pack.n);
		double t0 = fines_throat(g, gi, nv), t1 = fines_throat(f, gi, nv);
		assert_true(fabs(fines_throat(h, gi, nv) - t1) <= 1e-12 * D0);
		if (!(t0 > 2 * *delta + 1e-9) || t0 > 0.5 * D0)
			continue;             /* closed by the coating, or an open pore */
		n++;
		exact += fabs(t1 - (t0 - 2 * *delta)) < 1e-9 * D0;
		drop += (t0 - t1) / (2 * *delta);
	}
	*frac_exact = (double)exact / n;
	*mean_drop = drop / n;
	fines_free(f);
	fines_free(g);
	fines_free(h);
	return (double)b.retained / (double)b.injected;
}

static void
test_deposit_throats(void **state)
{
	(void)state;
	const double M = 1.5e-6;         /* kg: a coating of about 5 um */
	double d1, d4, e1, e4, m1, m4;
	double r1 = coat_feed(500, M, &d1, &e1, &m1);
	double r4 = coat_feed(2000, M, &d4, &e4, &m4);
	printf("deposit coating: %.3f um from %.3f retained (500 parcels), %.3f um from %.3f "
	       "(2000 parcels); throats narrowed by exactly 2 delta at %.1f %% of faces, mean "
	       "narrowing %.4f x 2 delta\n", 1e6 * d1, r1, 1e6 * d4, r4, 100 * e4, m4);
	assert_true(d1 > 0.01 * D0);
	assert_true(fabs(d4 / d1 - 1) < 0.02);   /* the mass, not the parcels */
	assert_true(e1 > 0.9 && e4 > 0.9);
	assert_true(fabs(m4 - 1) < 0.05);
}

/* The bridging law itself: no arch at or below the onset, a crowd effect
 * above it (rising with the concentration, falling with d_t / d_f), and
 * the Poisson tail it is: for d_t = 3 d_f, two others, P = 1 - e^-n (1 + n). */
static void
test_bridge_law(void **state)
{
	(void)state;
	const double d_t = 100e-6, nf = 1e12;
	assert_true(fines_bridge_prob(9.99e-6, d_t, nf, 0.1) == 0.0);
	assert_true(fines_bridge_prob(10.01e-6, d_t, nf, 0.1) > 0.0);
	assert_true(fines_bridge_prob(120e-6, d_t, nf, 0.1) == 1.0);
	double d_f = d_t / 3, nbar = nf * 0.25 * PI_ * d_t * d_t * d_f;
	double want = 1 - exp(-nbar) * (1 + nbar);
	printf("bridging law: d_t = 3 d_f, nbar %.3f: P %.6f (Poisson tail %.6f)\n", nbar,
	       fines_bridge_prob(d_f, d_t, nf, 0.1), want);
	assert_true(fabs(fines_bridge_prob(d_f, d_t, nf, 0.1) / want - 1) < 1e-10);
	/* one other fine: 1 - e^-n */
	d_f = d_t / 2;
	nbar = nf * 0.25 * PI_ * d_t * d_t * d_f;
	assert_true(fabs(fines_bridge_prob(d_f, d_t, nf, 0.1) / (1 - exp(-nbar)) - 1) < 1e-10);
	/* the large-nbar branch (continued fraction) against the sum */
	d_f = d_t / 8;
	nbar = 30.0;
	double nf2 = nbar / (0.25 * PI_ * d_t * d_t * d_f), term = exp(-nbar), cdf = 0;
	for (int k = 0; k < 7; k++) {
		cdf += term;
		term *= nbar / (k + 1);
	}
	assert_true(fabs(fines_bridge_prob(d_f, d_t, nf2, 0.1) - (1 - cdf)) < 1e-12);
	double lo = fines_bridge_prob(15e-6, d_t, 1e12, 0.1);
	double hi = fines_bridge_prob(15e-6, d_t, 1e13, 0.1);
	double big = fines_bridge_prob(30e-6, d_t, 1e12, 0.1);
	assert_true(hi > lo && big > lo && lo > 0);
}

/* The collision efficiency: each of its three terms with its scaling in
 * the approach speed (diffusion U^-0.715, interception U^-0.125,
 * sedimentation U^-1.11), and Happel's A_s at eps 0.4 (about 37.9). */
static void
test_collision_eff(void **state)
{
	(void)state;
	const double dg = (RHOF - RHO) * G, T = 298.15, A = 1e-20;
	struct { double d_f, dc, U, want; const char *what; } c[] = {
		{ 0.05e-6, 250e-6, 1e-3, -0.715, "diffusion" },
		{ 20e-6, 250e-6, 1.0, -0.125, "interception" },
		{ 40e-6, 2e-3, 0.01, -1.11, "sedimentation" },
	};
	for (int k = 0; k < 3; k++) {
		double e1 = fines_collision_eff(c[k].d_f, c[k].dc, 0.4, c[k].U, MU, dg, T, A);
		double e2 = fines_collision_eff(c[k].d_f, c[k].dc, 0.4, 2 * c[k].U, MU, dg, T, A);
		double ord = log(e2 / e1) / log(2.0);
		printf("collision efficiency, %s: d_f %.3g um, U %.3g m/s: eta %.4g, order in "
		       "U %.3f (term %.3f)\n", c[k].what, 1e6 * c[k].d_f, c[k].U, e1, ord,
		       c[k].want);
		assert_true(e1 > 0 && e1 < 1);
		assert_true(fabs(ord - c[k].want) < 0.1);
		/* viscosity acts as U does in every term but interception's
		 * N_A, and both fall: a thicker flow carries fines past */
		double em = fines_collision_eff(c[k].d_f, c[k].dc, 0.4, c[k].U, 2 * MU, dg, T, A);
		assert_true(em < e1);
	}
	/* interception alone, A_s from Happel: 0.55 A_s N_R^1.675 N_A^0.125 */
	const double g = cbrt(0.6), As = 2 * (1 - pow(g, 5)) / (2 - 3 * g + 3 * pow(g, 5) -
								2 * pow(g, 6));
	assert_true(fabs(As - 37.9) < 0.5);
	/* the paper's V5 point: 10 um on 250 um at 0.0167 m/s superficial */
	double e1 = fines_collision_eff(10e-6, 250e-6, 0.4, 0.0167, 1e-3, dg, T, A);
	double e10 = fines_collision_eff(10e-6, 250e-6, 0.4, 0.0167, 10e-3, dg, T, A);
	printf("collision efficiency at the V5 point: eta %.4g at 1 mPa.s, %.4g at 10 mPa.s "
	       "(lambda_c = 1.5 (1 - eps) eta / d_c = %.3g and %.3g 1/m)\n", e1, e10,
	       1.5 * 0.6 * e1 / 250e-6, 1.5 * 0.6 * e10 / 250e-6);
	assert_true(e1 > e10);
}

/* Collision-limited attachment through the pack: with every collision
 * sticking and a fixed eta, the pack removes fines at lambda_c = 3 (1 -
 * eps) eta / (2 d_c) per unit length (Herzig through a bed of collectors),
 * whatever the number of grain contacts a parcel makes. */
static void
test_collision_rate(void **state)
{
	(void)state;
	const double eta = 0.05, d_f = 2e-6;
	double ret = feed(d_f, 1e-5, 2000, FINES_CAP_ATTACH, eta, 1e-3, NULL);
	double lam = -log(1 - ret) / pack.L[0];
	double want = 1.5 * pack.solid * eta / D0;
	printf("collision-limited attachment, eta %.3g: retained %.3f over %.0f grains, "
	       "lambda %.4g 1/m against 3 (1 - eps) eta / (2 d) = %.4g (%+.1f %%)\n", eta, ret,
	       pack.L[0] / D0, lam, want, 100 * (lam / want - 1));
	assert_true(fabs(lam / want - 1) < 0.15);
}

/* Bridging through the pack: a crowd effect.  Fines below the onset at
 * nearly every local throat are hardly retained, fines above it at nearly
 * every throat are retained far more, but not all (the old fixed-chance
 * law bridged every one of them at the first contact); the bridged share
 * rises with the concentration at the same parcel count; and it converges
 * as the parcels get lighter (the same feed in 4x as many parcels). */
static void
test_bridging(void **state)
{
	(void)state;
	char err[FR_ERRLEN];
	/* the spread of local throats: 10 % and 90 % points */
	struct fines_params p = pack_params(1e-6, 1e-12);
	struct fines *f = fines_new(&p, &cpk, err, sizeof err);
	assert_non_null(f);
	enum { NS = 2001 };
	static double ts[NS];
	uint64_t s = 5;
	for (int i = 0; i < NS; i++) {
		double n[3];
		for (int a = 0; a < 3; a++)
			n[a] = 2 * tp_unit(&s) - 1;
		ts[i] = fines_throat(f, (size_t)(tp_unit(&s) * pack.n), n);
	}
	fines_free(f);
	for (int i = 1; i < NS; i++)
		for (int j = i; j > 0 && ts[j - 1] > ts[j]; j--) {
			double t = ts[j]; ts[j] = ts[j - 1]; ts[j - 1] = t;
		}
	const double t10 = ts[NS / 10], t90 = ts[9 * NS / 10];
	const unsigned B = FINES_CAP_BRIDGE;
	double bb, ba, bc, bn;
	double below = feed(0.08 * t10, 0.02, 1000, B, 0, 0, &bb);
	double above = feed(0.125 * t90, 0.02, 1000, B, 0, 0, &ba);
	double dilute = feed(0.125 * t90, 0.002, 1000, B, 0, 0, &bc);
	double fine = feed(0.125 * t90, 0.02, 4000, B, 0, 0, &bn);
	printf("bridging, 2 %% fines by volume: d_f = 0.08 d_t,10 (below the onset at 90 %% of "
	       "throats): retained %.3f; d_f = 0.125 d_t,90 (above at 90 %%): %.3f; at 0.2 %% "
	       "fines %.3f; in 4x the parcels %.3f\n", below, above, dilute, fine);
	(void)bb; (void)bc;
	/* (the margins were 0.05 and 0.1 while parcels stalled in pockets
	 * and piled the concentration the law reads up to 3x the feed's,
	 * test_feed_conc; at the feed's own concentration about 3 % bridge) */
	assert_true(above > 3 * below + 0.02);
	assert_true(above < 0.95);          /* not every fine: a crowd is needed */
	assert_true(above > 4 * dilute + 0.02);  /* the concentration dependence */
	assert_true(fabs(bn / ba - 1) < 0.15);   /* parcel convergence */
}

/* Two-way coupling: the deposit lowers the fluid fraction of its cells,
 * the fluid is due a re-solve and its conductivity falls. */
static void
test_coupling(void **state)
{
	(void)state;
	char err[FR_ERRLEN];
	struct cfd_params cp = {
		.n = { 6, 3, 3 }, .lo = { 0, 0, 0 }, .hi = { pack.L[0], pack.L[1], pack.L[2] },
		.periodic = { 1, 1, 1 }, .frac = CFD_FRAC_OVERLAP, .drag = CFD_DRAG_CARMAN,
		.mu = MU, .rho = RHO, .p_in = 1e5 + 100, .p_out = 1e5,
	};
	struct cfd *c = cfd_new(&cp, err, sizeof err);
	assert_non_null(c);
	assert_true(cfd_update_porosity(c, &cpk, err, sizeof err) >= 0);
	struct cfd_result r0, r1;
	assert_int_equal(cfd_solve(c, &r0, err, sizeof err), 0);
	const size_t nc = cfd_ncells(c);
	const double vcell = pack.L[0] * pack.L[1] * pack.L[2] / (double)nc;
	double alpha[54], U[3 * 54];
	memcpy(alpha, cfd_alpha(c), nc * sizeof *alpha);
	/* the mean superficial velocity of the solve, along x */
	for (size_t k = 0; k < nc; k++) {
		U[3 * k] = r0.q / (pack.L[1] * pack.L[2]); U[3 * k + 1] = U[3 * k + 2] = 0;
	}
	/* fines of 0.2 throats, a charge of 2 % of the pore volume */
	double mp = 5e-11, d_f = 0.2 * t_med;
	struct fines_params p = pack_params(d_f, mp);
	p.capture = FINES_CAP_STRAIN | FINES_CAP_BRIDGE;
	struct fines *f = fines_new(&p, &cpk, err, sizeof err);
	assert_non_null(f);
	assert_true(fines_set_flow(f, U, alpha, err, sizeof err) >= 0);
	double mass = 0.02 * r0.alpha_mean * vcell * (double)nc * RHOF;
	double dt = 0.2 * D0 / (U[0] / r0.alpha_mean);
	run_pack(f, mass, 1, dt, 2000);
	struct fines_books b;
	fines_books(f, &b);
	const double *dep = fines_deposit(f);
	double a1[54], amin = 1;
	for (size_t k = 0; k < nc; k++) {
		a1[k] = alpha[k] - dep[k] / vcell;
		amin = fmin(amin, a1[k] / alpha[k]);
	}
	int due = cfd_set_fraction(c, a1, NULL, pack.d32, err, sizeof err);
	assert_int_equal(due, 1);
	assert_int_equal(cfd_solve(c, &r1, err, sizeof err), 0);
	printf("coupling: %llu of %llu parcels retained, the inlet cells' fluid fraction down "
	       "to %.3f of clean; kw %.4g -> %.4g um2 cm (%.1f%% down)\n",
	       (unsigned long long)b.retained, (unsigned long long)b.injected, amin,
	       r0.kw * 1e16, r1.kw * 1e16, 100 * (1 - r1.kw / r0.kw));
	assert_true(b.retained > 0 && amin < 0.99);
	assert_true(r1.kw < r0.kw);
	fines_free(f);
	cfd_free(c);
}

/* ---- the constant-lambda limit ------------------------------------ */

/* Retained parcels per bin of a lambda run: N parcels, lambda L = 2. */
static void
lambda_run(long N, uint64_t seed, int nbins, double *prof, struct fines_books *bk)
{
	char err[FR_ERRLEN];
	const double L = 0.01, lam = 200.0;
	struct fines_params p = {
		.n = { 10, 1, 1 }, .lo = { 0, 0, 0 }, .hi = { L, 1e-3, 1e-3 },
		.periodic = { 0, 1, 1 }, .mu = MU, .rho = RHO, .d_f = 1e-6, .rho_f = RHOF,
		.capture = FINES_CAP_LAMBDA, .lambda = lam, .m_parcel = 1e-6 / (double)N,
		.capacity = (size_t)N, .seed = seed,
	};
	struct fines *f = fines_new(&p, NULL, err, sizeof err);
	assert_non_null(f);
	double U[30], al[10];
	for (int c = 0; c < 10; c++) {
		U[3 * c] = 1e-3; U[3 * c + 1] = U[3 * c + 2] = 0; al[c] = 1;
	}
	assert_int_equal(fines_set_flow(f, U, al, err, sizeof err), 0);
	assert_int_equal(fines_inject(f, 1e-6, err, sizeof err), N);
	for (int s = 0; s < 100; s++) {
		assert_int_equal(fines_step(f, 1.0, err, sizeof err), 0);
		fines_books(f, bk);
		if (!bk->suspended)
			break;
	}
	assert_int_equal(fines_profile(f, nbins, FINES_LAMBDA, prof, err, sizeof err), 0);
	for (int i = 0; i < nbins; i++)
		prof[i] /= p.m_parcel;   /* parcels */
	check_books(f);
	fines_free(f);
}

static void
test_herzig(void **state)
{
	(void)state;
	const long N = 100000;
	const double lam = 200.0, L = 0.01;
	double prof[10], worst = 0, cum = 0;
	struct fines_books b;
	lambda_run(N, 3, 10, prof, &b);
	assert_true(b.suspended == 0 && b.out_inlet == 0);
	for (int i = 0; i < 10; i++) {
		double x0 = i * L / 10, x1 = (i + 1) * L / 10;
		double want = N * (exp(-lam * x0) - exp(-lam * x1));
		worst = fmax(worst, fabs(prof[i] / want - 1));
		cum += prof[i];
		/* the suspended flux past x1: c / c0 */
		double c = 1 - cum / N;
		assert_true(fabs(c / exp(-lam * x1) - 1) < 0.05);
	}
	double out = (double)b.out_outlet / N;
	printf("Herzig, lambda L = 2, %ld parcels: retained per slice within %.2f%% of "
	       "c0 exp(-lambda x), out %.4f (exp(-2) = %.4f)\n", N, 100 * worst, out,
	       exp(-2.0));
	assert_true(worst < 0.05);
	assert_true(fabs(out / exp(-2.0) - 1) < 0.05);
}

static void
test_parcel_convergence(void **state)
{
	(void)state;
	const double lam = 200.0, L = 0.01;
	const long Ns[4] = { 500, 2000, 8000, 32000 };
	double e[4];
	for (int k = 0; k < 4; k++) {
		e[k] = 0;
		for (uint64_t seed = 1; seed <= 6; seed++) {
			double prof[10], err = 0;
			struct fines_books b;
			lambda_run(Ns[k], 100 * seed + (uint64_t)k, 10, prof, &b);
			for (int i = 0; i < 10; i++) {
				double x0 = i * L / 10, x1 = (i + 1) * L / 10;
				double want = exp(-lam * x0) - exp(-lam * x1);
				err += fabs(prof[i] / Ns[k] - want);
			}
			e[k] += err / 6;
		}
	}
	printf("parcel convergence (retained profile, L1 error over 6 seeds):\n");
	for (int k = 0; k < 4; k++) {
		printf("  %6ld parcels (m_parcel = M/%ld): error %.4e", Ns[k], Ns[k], e[k]);
		if (k)
			printf(", observed order %.2f in 1/m_parcel",
			       log(e[k - 1] / e[k]) / log((double)Ns[k] / Ns[k - 1]));
		printf("\n");
	}
	double order = log(e[0] / e[3]) / log((double)Ns[3] / Ns[0]);
	printf("  overall order %.2f (Monte Carlo: 0.5)\n", order);
	for (int k = 1; k < 4; k++)
		assert_true(e[k] < e[k - 1]);
	assert_true(order > 0.35 && order < 0.7);
}

static void
test_bad_input(void **state)
{
	(void)state;
	char err[FR_ERRLEN];
	struct fines_params p = free_params(1e-6, 1.0);
	p.m_parcel = 0;
	assert_null(fines_new(&p, NULL, err, sizeof err));
	assert_non_null(strstr(err, "m_parcel"));
	p = free_params(1e-6, 1.0);
	p.capture = FINES_CAP_LAMBDA;
	assert_null(fines_new(&p, NULL, err, sizeof err));
	assert_non_null(strstr(err, "lambda"));
	p = free_params(1e-6, 1.0);
	p.capacity = 2;
	struct fines *f = fines_new(&p, NULL, err, sizeof err);
	assert_non_null(f);
	assert_int_equal(fines_inject(f, 3e-12, err, sizeof err), FR_ERANGE);
	struct fines_books b;
	fines_books(f, &b);
	assert_true(b.injected == 0);   /* nothing injected on refusal */
	const double out[3] = { 2, 0.5, 0.5 };
	assert_true(fines_add(f, out, NULL, err, sizeof err) == FR_EINVAL);
	double U[3] = { 0, 0, 0 }, al[1] = { 1.5 };
	assert_int_equal(fines_set_flow(f, U, al, err, sizeof err), FR_EINVAL);
	assert_non_null(strstr(err, "fluid fraction"));
	fines_free(f);
}

/* ---- the contact search's lists (fines_search.h) ------------------- */

/* The reference: every grain of the pack by its nearest image, with
 * fines.c's own arithmetic for the first hit of x + t s. */
static double
hit_t(const double c[3], double R, const double x[3], const double s[3], const double L[3],
      const int per[3])
{
	double d[3];
	for (int a = 0; a < 3; a++) {
		d[a] = c[a] - x[a];
		if (per[a])
			d[a] -= L[a] * nearbyint(d[a] / L[a]);
	}
	double ss = s[0] * s[0] + s[1] * s[1] + s[2] * s[2];
	double bq = s[0] * d[0] + s[1] * d[1] + s[2] * d[2];
	double cq = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) - R * R;
	if (bq <= 0)
		return 2.0;
	if (cq <= 0)
		return 0.0;
	double disc = bq * bq - ss * cq;
	if (disc < 0)
		return 2.0;
	double t = (bq - sqrt(disc)) / ss;
	return t > 1.0 ? 2.0 : t;
}

/* The per sub-bin lists give the brute force's first hit, bit for bit,
 * from random points in and just outside the box (and on contact
 * spheres), for segments up to smax; longer ones are handed back. */
static void
test_search_lists(void **state)
{
	(void)state;
	const size_t ng = pack.n;
	const double df = 10e-6, coat = 2e-6;
	const int per[3] = { 0, 1, 1 };
	double *gc = malloc(3 * ng * sizeof *gc), rmin = INFINITY, rmax = 0;
	size_t *gcell = calloc(ng, sizeof *gcell), *blist = malloc(ng * sizeof *blist);
	int nb[3];
	double bh[3];
	assert_non_null(gc); assert_non_null(gcell); assert_non_null(blist);
	for (size_t g = 0; g < ng; g++) {
		gc[3 * g] = pack.x[g] - pack.L[0] * floor(pack.x[g] / pack.L[0]);
		gc[3 * g + 1] = pack.y[g] - pack.L[1] * floor(pack.y[g] / pack.L[1]);
		gc[3 * g + 2] = pack.z[g] - pack.L[2] * floor(pack.z[g] / pack.L[2]);
		rmin = fmin(rmin, dense_r[g]);
		rmax = fmax(rmax, dense_r[g]);
	}
	const double mm = 0.2 * rmin, smax = 1.5 * mm;
	for (int a = 0; a < 3; a++) {
		nb[a] = (int)floor(pack.L[a] / (2 * rmax + df + mm));
		bh[a] = pack.L[a] / nb[a];
	}
	assert_true(nb[0] > 3 && nb[1] > 3 && nb[2] > 3);
	size_t nbins = (size_t)nb[0] * nb[1] * nb[2], k = 0;
	size_t *bstart = calloc(nbins + 1, sizeof *bstart);
	assert_non_null(bstart);
	for (size_t b = 0; b < nbins; b++) {
		bstart[b] = k;
		for (size_t g = 0; g < ng; g++) {
			size_t bg = 0, mul = 1;
			for (int a = 0; a < 3; a++) {
				int i = (int)floor(gc[3 * g + a] / bh[a]);
				i = i < 0 ? 0 : i >= nb[a] ? nb[a] - 1 : i;
				bg += mul * (size_t)i;
				mul *= (size_t)nb[a];
			}
			if (bg == b)
				blist[k++] = g;
		}
	}
	bstart[nbins] = k;
	assert_int_equal(k, ng);
	struct fsearch_pack sp = { .ng = ng, .gc = gc, .gr = dense_r, .gcell = gcell,
				   .coat = &coat, .nb = { nb[0], nb[1], nb[2] },
				   .bh = { bh[0], bh[1], bh[2] }, .lo = { 0, 0, 0 },
				   .L = { pack.L[0], pack.L[1], pack.L[2] },
				   .pper = { 0, 1, 1 }, .bstart = bstart, .blist = blist,
				   .half_df = 0.5 * df };
	struct fsearch *fs = fsearch_new(&sp, smax, 2 * coat, NULL, 0);
	assert_non_null(fs);
	assert_true(fsearch_covers(fs, &coat, 1));
	/* the lists keep far fewer than the 27 bins' gather */
	assert_true(fsearch_entries(fs) < 27 * ng);
	uint64_t rs = 99;
	int hits = 0, inside = 0, nq = 5000;
	for (int q = 0; q < nq; q++) {
		double x[3], s[3], dl = 0;
		for (int a = 0; a < 3; a++)
			x[a] = pack.L[a] * (1.1 * tp_unit(&rs) - 0.05);
		if (q % 4 == 0) {
			/* on a contact sphere, as after a contact */
			size_t g = (size_t)(tp_unit(&rs) * ng) % ng;
			double n[3] = { tp_unit(&rs) - 0.5, tp_unit(&rs) - 0.5, tp_unit(&rs) - 0.5 };
			double nl = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
			for (int a = 0; a < 3; a++)
				x[a] = gc[3 * g + a] + (dense_r[g] + coat + 0.5 * df) * n[a] / nl;
		}
		for (int a = 0; a < 3; a++) {
			s[a] = tp_unit(&rs) - 0.5;
			dl += s[a] * s[a];
		}
		double len = smax * tp_unit(&rs) / sqrt(dl);
		for (int a = 0; a < 3; a++)
			s[a] *= len;
		double best = 2.0, th = -1;
		for (size_t g = 0; g < ng; g++)
			best = fmin(best, hit_t(gc + 3 * g, dense_r[g] + coat + 0.5 * df, x, s,
						pack.L, per));
		long h = fsearch_first_hit(fs, x, s, NULL, 0, &th);
		if (best > 1.0) {
			assert_int_equal(h, -1);
		} else {
			assert_true(h >= 0);
			/* the same fraction, and the grain found is at it */
			assert_true(th == best);
			assert_true(hit_t(gc + 3 * h, dense_r[h] + coat + 0.5 * df, x, s, pack.L,
					  per) == best);
			hits++;
			inside += best == 0.0;
			/* skipping that grain gives the next one, as the brute force */
			long gs[1] = { h };
			double b2 = 2.0, th2 = -1;
			for (size_t g = 0; g < ng; g++)
				if ((long)g != h)
					b2 = fmin(b2, hit_t(gc + 3 * g, dense_r[g] + coat + 0.5 * df,
							    x, s, pack.L, per));
			long h2 = fsearch_first_hit(fs, x, s, gs, 1, &th2);
			assert_true(h2 != h);
			assert_true(b2 > 1.0 ? h2 == -1 : th2 == b2);
		}
	}
	/* the queries met grains, some from inside a contact sphere */
	assert_true(hits > nq / 10);
	assert_true(inside > 0);
	/* a segment beyond smax goes back to the caller's full gather */
	double x0[3] = { 0.5 * pack.L[0], 0.5 * pack.L[1], 0.5 * pack.L[2] }, th = 0;
	double sl[3] = { 1.01 * smax, 0, 0 };
	assert_int_equal(fsearch_first_hit(fs, x0, sl, NULL, 0, &th), FSEARCH_NA);
	/* a coat beyond the allowance is not covered */
	double thick = 3 * coat;
	assert_false(fsearch_covers(fs, &thick, 1));
	fsearch_free(fs);
	free(gc); free(gcell); free(blist); free(bstart);
}

/* ---- pore blocking (fines.h, "Pore blocking") ------------------------ */

/* Kirkpatrick's effective medium against its closed forms: equal bonds
 * with a share p cut give 1 - p z / (z - 2), zero (the floor) at p = 2 / z;
 * the medium of such a network solved from its bonds is that line; the
 * weight of one cut bond in an equal network is z / (z - 2); and for a
 * two-valued network the linearised law (the weights) matches the full
 * solve to first order in the share cut. */
static void
test_emt_law(void **state)
{
	(void)state;
	assert_true(fines_emt_perm(0.0, 4.0, 1e-3) == 1.0);
	assert_true(fabs(fines_emt_perm(0.1, 4.0, 1e-3) - 0.8) < 1e-15);
	assert_true(fabs(fines_emt_perm(0.25, 6.0, 1e-3) - 0.625) < 1e-15);
	assert_true(fines_emt_perm(0.5, 4.0, 1e-3) == 1e-3);      /* the threshold 2 / z */
	assert_true(fines_emt_perm(0.9, 4.0, 1e-3) == 1e-3);
	assert_true(fines_emt_perm(0.1, 2.0, 1e-3) == 1e-3);      /* no network */
	enum { N = 1000 };
	static double g[N];
	double D;
	for (int z = 3; z <= 6; z++)
		for (int cut = 0; cut <= 300; cut += 100) {
			for (int i = 0; i < N; i++)
				g[i] = i < cut ? 0.0 : 2.5;
			double gm = fines_emt_medium(g, N, z, &D), p = cut / (double)N;
			double want = 2.5 * fmax(0.0, 1 - p * z / (z - 2.0));
			assert_true(fabs(gm - want) < 1e-9 * 2.5);
		}
	for (int i = 0; i < N; i++)
		g[i] = 2.5;
	double gm = fines_emt_medium(g, N, 4.0, &D);
	assert_true(fabs(fines_emt_weight(2.5, gm, D, 4.0) - 2.0) < 1e-9);
	/* bonds of 1 and 0.1, half each; cut 1 % of the strong ones */
	for (int i = 0; i < N; i++)
		g[i] = i % 2 ? 1.0 : 0.1;
	gm = fines_emt_medium(g, N, 4.0, &D);
	double ws = fines_emt_weight(1.0, gm, D, 4.0), ww = fines_emt_weight(0.1, gm, D, 4.0);
	for (int i = 1; i < 20; i += 2)
		g[i] = 0.0;
	double gc = fines_emt_medium(g, N, 4.0, NULL);
	printf("effective medium, bonds 1 and 0.1: g_m %.5f, weights %.4f (strong) and %.4f "
	       "(weak); 10 strong of 1000 cut: %.6f solved, %.6f linearised\n", gm, ws, ww,
	       gc / gm, 1 - 10 * ws / N);
	assert_true(ws > 2.0 && ww < 2.0);   /* about the equal network's z / (z - 2) */
	/* first order: the difference is second order in the drop (4 %) */
	assert_true(fabs(gc / gm - (1 - 10 * ws / N)) < 0.05 * 10 * ws / N);
}

/* The pore faces of the generated pack: the faces per grain found within
 * 25 % of the tessellation's 3 n_e - 6 from the neighbours found; a
 * cell's throats are its grains times n_e - 2. */
static void
test_network(void **state)
{
	(void)state;
	char err[FR_ERRLEN];
	struct fines_params p = pack_params(1e-6, 1e-12);
	struct fines *f = fines_new(&p, &cpk, err, sizeof err);
	struct fines_network nw;
	assert_non_null(f);
	fines_network(f, &nw);
	printf("pore faces per grain: %.2f found (%.2f open), %.2f neighbours (3 n_e - 6 = "
	       "%.2f); throats per grain %.2f, z %.0f; medium g_m %.4f of the mean d_t^4 "
	       "scale over %.0f faces\n", nw.faces, nw.open_faces, nw.degree,
	       3 * nw.degree - 6, nw.throats_per_grain, nw.z, nw.g_medium, nw.faces_sampled);
	assert_true(fabs(nw.faces / (3 * nw.degree - 6) - 1) < 0.25);
	assert_true(fabs(nw.throats_per_grain - (nw.degree - 2)) < 1e-12);
	assert_true(nw.g_medium > 0 && nw.g_medium < 2);
	const double *th = fines_throats(f);
	double sum = 0;
	for (int c = 0; c < 54; c++)
		sum += th[c];
	assert_true(fabs(sum / (nw.throats_per_grain * (double)pack.n) - 1) < 1e-12);
	fines_free(f);
}

/* Run fines a little larger than the median throat (strained or bridged
 * at most faces) as np parcels of total mass M; returns the pack's mean
 * block b and checks the books: each cell's shut count is its retained
 * parcels' (fines / k a bridge, fines a strain at d_f >= d_t, none for the
 * cake's d_t 0). */
static double
shut_feed(long np, double M, double *caked, double *ret, double *shut)
{
	char err[FR_ERRLEN];
	struct fines_params p = pack_params(1.1 * t_med, M / (double)np);
	p.capture = FINES_CAP_STRAIN | FINES_CAP_BRIDGE;
	p.cake = 1;
	struct fines *f = fines_new(&p, &cpk, err, sizeof err);
	assert_non_null(f);
	pack_flow(f, &p, 0.01);
	run_pack(f, M * (1 + 1e-9), 10, 0.05, 400);
	const double *th = fines_throats(f), *sh = fines_shut(f);
	double want[54] = { 0 }, nfines = p.m_parcel / (RHOF * PI_ / 6 * pow(p.d_f, 3));
	double bm = 0, nsh = 0;
	size_t n;
	const struct fines_parcel *q = fines_parcels(f, &n);
	for (size_t i = 0; i < n; i++) {
		if (q[i].state != FINES_RETAINED)
			continue;
		if (q[i].mech == FINES_BRIDGE)
			want[q[i].cell] += nfines / ceil(q[i].d_t / p.d_f * (1 - 1e-12));
		else if (q[i].mech == FINES_STRAIN && q[i].d_t > 0 && q[i].d_t <= p.d_f)
			want[q[i].cell] += nfines;
	}
	double b[54], sq[54];
	assert_int_equal(fines_block(f, b, sq, err, sizeof err), 0);
	for (int c = 0; c < 54; c++) {
		assert_true(fabs(sh[c] - want[c]) <= 1e-9 * want[c]);
		assert_true(b[c] >= 0 && sq[c] >= 0 && sq[c] <= 1);
		assert_true(b[c] == b[c % 6] && sq[c] == sq[c % 6]);   /* per slice */
		bm += b[c] / 54;
		nsh += sh[c] / th[c] / 54;
	}
	struct fines_network nw;
	fines_network(f, &nw);
	for (int i = 0; i < 6; i++) {       /* no more shut than the slice has */
		double ns = 0, nt = 0;
		for (int c = i; c < 54; c += 6) {
			ns += sh[c];
			nt += th[c];
		}
		assert_true(ns <= nt * (nw.strain_share + nw.bridge_share) * (1 + 1e-12));
	}
	struct fines_books bk;
	fines_books(f, &bk);
	*caked = (double)bk.caked / (double)bk.injected;
	*ret = (double)bk.retained / (double)bk.injected;
	*shut = nsh;
	fines_free(f);
	return bm;
}

static void
test_shut_converges(void **state)
{
	(void)state;
	const double M = 2e-8;   /* kg: about 1 % of each cell's throats shut */
	double c1, c4, r1, r4, n1, n4;
	clock_t t0 = clock();
	double b1 = shut_feed(150, M, &c1, &r1, &n1), b4 = shut_feed(600, M, &c4, &r4, &n4);
	printf("(the two feeds: %.2f CPU-s)\n", (double)(clock() - t0) / CLOCKS_PER_SEC);
	printf("pore blocking: %.4f of the throats shut, block b %.4f (150 parcels; %.3f "
	       "retained, %.3f on the cake); %.4f, %.4f (600; %.3f, %.3f)\n", n1, b1, r1, c1,
	       n4, b4, r4, c4);
	assert_true(n1 > 0.003 && n4 > 0.003);
	assert_true(c4 > 0);                    /* later fines meet shut faces */
	assert_true(fabs(n4 / n1 - 1) < 0.1);   /* the mass, not the parcels */
	assert_true(fabs(b4 / b1 - 1) < 0.1);
}

/* Whether x is inside a grain of the test pack (bare radii). */
static int
in_pack(const double x[3])
{
	for (size_t i = 0; i < pack.n; i++) {
		double dx = tp_min_image(x[0] - pack.x[i], pack.L[0]);
		double dy = tp_min_image(x[1] - pack.y[i], pack.L[1]);
		double dz = tp_min_image(x[2] - pack.z[i], pack.L[2]);
		if (dx * dx + dy * dy + dz * dz < pack.r[i] * pack.r[i])
			return 1;
	}
	return 0;
}

/* The pores' room (fines.h): no cell holds more than 0.64 of its pores as
 * solid.  Cells x = 2 have room for 3 parcels, x = 1 for 2, x = 0 for
 * none; 40 parcels a row start in cell x = 2 and stick at their first
 * collision.  The x = 2 cells hold exactly 3, the fines beyond them are
 * strained at their face in x = 1 (2 each), and the rest, with no room
 * upstream, are turned back out through the inlet; the books stay exact.  Also: the lattice estimate of
 * the pores is the pack's porosity. */
static void
test_pore_room(void **state)
{
	(void)state;
	char err[FR_ERRLEN];
	const double mp = 1e-12, vp = mp / RHOF, u = 0.01;
	struct fines_params p = pack_params(2e-6, mp);
	p.capture = FINES_CAP_ATTACH;
	p.collision = 1;
	p.f_adh = 1e-3;            /* every colliding fine sticks */
	struct fines *f = fines_new(&p, &cpk, err, sizeof err);
	assert_non_null(f);
	const double *pe = fines_pores(f);
	double vc = pack.L[0] / 6 * pack.L[1] / 3 * pack.L[2] / 3, pm = 0, pore[54];
	for (int c = 0; c < 54; c++)
		pm += pe[c] / vc / 54;
	printf("pores: lattice estimate %.4f of the cells, the pack's porosity %.4f\n", pm,
	       1 - pack.solid);
	assert_true(fabs(pm / (1 - pack.solid) - 1) < 0.03);
	for (int c = 0; c < 54; c++) {
		int i = c % 6;
		pore[c] = i == 2 ? 3.5 * vp / 0.64 : i == 1 ? 2.5 * vp / 0.64
			: i == 0 ? 0.5 * vp / 0.64 : pe[c];
	}
	pore[7] = 2 * vc;
	assert_int_equal(fines_set_pores(f, pore, err, sizeof err), FR_EINVAL);
	assert_non_null(strstr(err, "cell 7"));
	pore[7] = 2.5 * vp / 0.64;
	assert_int_equal(fines_set_pores(f, pore, err, sizeof err), 0);
	pack_flow(f, &p, u);
	uint64_t s = 99;
	for (int row = 0; row < 9; row++)
		for (int k = 0; k < 40; k++) {
			double x[3];
			do {
				x[0] = pack.L[0] / 6 * (2 + 0.2 + 0.6 * tp_unit(&s));
				x[1] = pack.L[1] / 3 * (row % 3 + tp_unit(&s));
				x[2] = pack.L[2] / 3 * (row / 3 + tp_unit(&s));
			} while (in_pack(x));
			assert_true(fines_add(f, x, NULL, err, sizeof err) >= 0);
		}
	run_pack(f, 0, 0, 0.005, 4000);
	struct fines_books b;
	fines_books(f, &b);
	const double *dep = fines_deposit(f);
	int full2 = 0, full1 = 0;
	for (int c = 0; c < 54; c++) {
		int i = c % 6;
		assert_true(dep[c] <= 0.64 * pore[c] * (1 + 1e-12));
		if (i == 0)
			assert_true(dep[c] == 0);
		full2 += i == 2 && fabs(dep[c] / (3 * vp) - 1) < 1e-12;
		full1 += i == 1 && fabs(dep[c] / (2 * vp) - 1) < 1e-12;
	}
	size_t n;
	const struct fines_parcel *q = fines_parcels(f, &n);
	for (size_t i = 0; i < n; i++)
		if (q[i].state == FINES_RETAINED && q[i].cell % 6 == 1) {
			/* strained at the face of the full cell x = 2 */
			assert_true(q[i].mech == FINES_STRAIN && q[i].grain == -1);
			assert_true(fabs(q[i].x[0] - 2 * pack.L[0] / 6) < 1e-5 * pack.L[0]);
		}
	printf("pore room: %llu injected, %llu retained, %llu jammed upstream, %llu turned "
	       "back, %llu out; %d of 9 cells at x = 2 hold their 3, %d of 9 at x = 1 their 2\n",
	       (unsigned long long)b.injected, (unsigned long long)b.retained,
	       (unsigned long long)b.jammed, (unsigned long long)b.turned,
	       (unsigned long long)b.out_outlet, full2, full1);
	assert_true(b.injected == 360 && b.suspended == 0);
	assert_true(full2 == 9 && full1 == 9);
	assert_true(b.jammed == 18 && b.turned > 0 && b.out_inlet == b.turned);
	check_books(f);
	fines_free(f);
}

/* A bridging feed as feed()'s (fines of d_f at 2 % by volume, 1000
 * parcels, bridging alone) at interstitial u, with params.arch and f_adh;
 * returns the bridged share, *broken the arches that failed per parcel
 * injected.  Every arch kept must hold by the law (fines.h "Arches that
 * fail"): k F_d <= 2 F_adh at the throat's speed, which is at least u
 * d_t^2 / <d_t^2> (the slice's shut share only speeds it up) and with
 * f(Re) >= 1, so k times the Stokes drag there is within 2 F_adh. */
static double
arch_feed(double d_f, double u, int arch, double f_adh, double *broken, struct fines_books *bk,
	  struct fines **keep)
{
	char err[FR_ERRLEN];
	const double T = 1.0, dt = 0.01;
	const double q = u * (1 - pack.solid) * pack.L[1] * pack.L[2];
	const double mass = 0.02 * q * T * RHOF;
	struct fines_params p = pack_params(d_f, mass / 1000.0);
	p.capture = FINES_CAP_BRIDGE;
	p.arch = arch;
	p.f_adh = f_adh;
	struct fines *f = fines_new(&p, &cpk, err, sizeof err);
	assert_non_null(f);
	pack_flow(f, &p, u);
	run_pack(f, mass * (1 + 1e-9), (int)(T / dt), dt, 2000);
	struct fines_books b;
	fines_books(f, &b);
	assert_true(b.suspended == 0);
	check_books(f);
	struct fines_network nw;
	fines_network(f, &nw);
	size_t n;
	const struct fines_parcel *qs = fines_parcels(f, &n);
	for (size_t i = 0; arch && i < n; i++) {
		if (qs[i].state != FINES_RETAINED || qs[i].mech != FINES_BRIDGE)
			continue;
		double k = ceil(qs[i].d_t / d_f * (1 - 1e-12));
		double fd = 1.7009 * 3 * PI_ * MU * d_f * u * qs[i].d_t * qs[i].d_t / nw.throat2;
		assert_true(k * fd <= 2 * f_adh * (1 + 1e-9));
	}
	*broken = (double)b.broken / (double)b.injected;
	if (bk)
		*bk = b;
	if (keep)
		*keep = f;
	else
		fines_free(f);
	return (double)b.by_mech[FINES_BRIDGE] / (double)b.injected;
}

/* Arches that fail (fines.h): with adhesion far above any drag the law
 * changes nothing (the same parcels, bit for bit, as without it); with
 * the adhesion at half the Stokes drag on one fine at the mean throat,
 * only arches in the smaller throats hold, the rest fail (broken); four
 * times the speed fails more of them (the drag response). */
static void
test_arch_law(void **state)
{
	(void)state;
	const double d_f = 1.2e-5, u = 0.01;
	const double fd1 = 1.7009 * 3 * PI_ * MU * d_f * u;
	double br0, br1, br2, br3;
	struct fines_books b0, b1;
	struct fines *f0, *f1;
	clock_t t0 = clock();
	double s0 = arch_feed(d_f, u, 0, 1e-3, &br0, &b0, &f0);
	double s1 = arch_feed(d_f, u, 1, 1e-3, &br1, &b1, &f1);
	size_t n0, n1;
	const struct fines_parcel *q0 = fines_parcels(f0, &n0), *q1 = fines_parcels(f1, &n1);
	assert_true(n0 == n1 && s0 == s1 && br1 == 0);
	assert_memory_equal(q0, q1, n0 * sizeof *q0);
	fines_free(f0);
	fines_free(f1);
	double s2 = arch_feed(d_f, u, 1, 0.5 * fd1, &br2, NULL, NULL);
	double s3 = arch_feed(d_f, 4 * u, 1, 0.5 * fd1, &br3, NULL, NULL);
	printf("arches that fail: bridged %.4f with every arch held; F_adh = F_d / 2 at the "
	       "mean throat: bridged %.4f (%.4f failed), at 4x the speed %.4f (%.4f failed); "
	       "%.2f CPU-s\n", s0, s2, br2, s3, br3, (double)(clock() - t0) / CLOCKS_PER_SEC);
	assert_true(s0 > 0.01);
	assert_true(br2 > 0 && s2 < s0 && s2 > 0);
	assert_true(s3 < s2 && br3 > 0);
}

/* Drag release (fines.h): the balance n F_adh > 1.7009 3 pi mu d_f u at its
 * analytic critical speed; an attached fine released exactly across it
 * (one contact) and not below; fines pressed into junctions swept on
 * where two contacts' adhesion is below the drag, kept (and later
 * released by a faster flow) where it is above; throat-strained fines
 * stay; the books exact throughout. */
static void
test_drag_release(void **state)
{
	(void)state;
	char err[FR_ERRLEN];
	clock_t t0 = clock();
	const double d_f = 2e-6, u = 0.01;
	const double fd1 = 1.7009 * 3 * PI_ * MU * d_f * u;   /* contact drag at u (Stokes) */
	/* the balance: u_c = n F_adh / (1.7009 3 pi mu d_f), Re 0.02 here */
	for (int n = 1; n <= 2; n++) {
		double uc = n * fd1 / (1.7009 * 3 * PI_ * MU * d_f);
		assert_true(fabs(uc - n * u) < 1e-15);
		assert_true(fines_drag_holds(d_f, fd1, n, MU, RHO, uc * (1 - 1e-9), 0));
		assert_false(fines_drag_holds(d_f, fd1, n, MU, RHO, uc * (1 + 1e-9), 0));
	}
	/* above Re 0.1 the Schiller-Naumann factor raises the drag: a speed
	 * that holds in Stokes drag at f = 1 fails with f(Re) > 1 */
	{
		double ub = 0.2, re = RHO * ub * d_f / MU;            /* Re 0.4 */
		double fsn = 1 + 0.15 * pow(re, 0.687);
		double fa = 1.7009 * 3 * PI_ * MU * d_f * ub * (1 + fsn) / 2;
		assert_false(fines_drag_holds(d_f, fa, 1, MU, RHO, ub, 0));
		assert_true(fines_drag_holds(d_f, fa * fsn / ((1 + fsn) / 2) * (1 + 1e-9), 1, MU,
					     RHO, ub, 0));
	}
	/* one contact: attached at u with F_adh = 3 F_d(u), so u_c = 3 u */
	struct fines_params p = pack_params(d_f, 1e-14);
	p.capture = FINES_CAP_ATTACH;
	p.collision = 1;
	p.release = 1;
	p.f_adh = 3 * fd1;
	struct fines *f = fines_new(&p, &cpk, err, sizeof err);
	assert_non_null(f);
	pack_flow(f, &p, u);
	run_pack(f, 300 * 1e-14, 1, 0.01, 400);
	struct fines_books b;
	fines_books(f, &b);
	assert_true(b.injected == 300 && b.by_mech[FINES_ATTACH] == 300);
	size_t n;
	const struct fines_parcel *q = fines_parcels(f, &n);
	for (size_t i = 0; i < n; i++)
		if (q[i].state == FINES_RETAINED)
			assert_int_equal(q[i].held, 1);
	pack_flow(f, &p, 3 * u * (1 - 1e-6));       /* just below u_c: all stay */
	fines_books(f, &b);
	assert_true(b.detached == 0 && b.retained == 300);
	pack_flow(f, &p, 3 * u * (1 + 1e-6));       /* just above: all go */
	fines_books(f, &b);
	assert_true(b.detached == 300 && b.retained == 0 && b.suspended == 300);
	check_books(f);
	run_pack(f, 0, 0, 0.002, 2000);
	fines_books(f, &b);
	assert_true(b.retained == 0 && b.out_outlet + b.suspended == 300);
	fines_free(f);
	/* without the release, the same speed takes none (u_detach 0) */
	p.release = 0;
	f = fines_new(&p, &cpk, err, sizeof err);
	pack_flow(f, &p, u);
	run_pack(f, 300 * 1e-14, 1, 0.01, 400);
	pack_flow(f, &p, 30 * u);
	fines_books(f, &b);
	assert_true(b.detached == 0 && b.retained == 300);
	fines_free(f);

	/* two contacts: straining only, every contact a collision, fines of a
	 * half the median throat (junction and throat strains) */
	struct fines_books w0, w1, w2;
	const double df2 = 0.5 * t_med, fd2 = 1.7009 * 3 * PI_ * MU * df2 * u;
	struct fines_params ps = pack_params(df2, 1e-13);
	ps.capture = FINES_CAP_STRAIN;
	ps.collision = 1;
	ps.f_adh = 0.4 * fd2;                       /* 2 F_adh = 0.8 F_d: swept */
	for (int k = 0; k < 3; k++) {
		ps.release = k > 0;
		if (k == 2)
			ps.f_adh = 0.75 * fd2;      /* 2 F_adh = 1.5 F_d: held */
		f = fines_new(&ps, &cpk, err, sizeof err);
		assert_non_null(f);
		pack_flow(f, &ps, u);
		run_pack(f, 1000 * 1e-13, 10, 0.01, 400);
		fines_books(f, k == 0 ? &w0 : k == 1 ? &w1 : &w2);
		if (k < 2) {
			fines_free(f);
			continue;
		}
		/* the wedged ones hold at two contacts, the throat-strained by
		 * geometry; a flow just above their u_c takes every wedged one */
		size_t nw = 0, ng = 0;
		q = fines_parcels(f, &n);
		for (size_t i = 0; i < n; i++)
			if (q[i].state == FINES_RETAINED) {
				assert_true(q[i].mech == FINES_STRAIN);
				assert_true(q[i].held == 2 || q[i].held == 0);
				nw += q[i].held == 2;
				ng += q[i].held == 0;
			}
		const double *sh = fines_shut(f);
		double s0 = 0, s1 = 0;
		for (int c = 0; c < 54; c++)
			s0 += sh[c];
		/* u_c: 2 F_adh = 1.5 F_d(u) = F_d(u_c) f(Re(u_c)) / f = 1 at u, by
		 * bisection (Re about 0.3: Schiller-Naumann) */
		double lo = u, hi = 1.5 * u;
		for (int it = 0; it < 100; it++) {
			double m = 0.5 * (lo + hi);
			double fr = 1 + 0.15 * pow(RHO * m * df2 / MU, 0.687);
			if (m / u * fr < 1.5)
				lo = m;
			else
				hi = m;
		}
		pack_flow(f, &ps, lo * (1 - 1e-6));     /* just below u_c: none */
		fines_books(f, &b);
		assert_true(b.detached == 0);
		pack_flow(f, &ps, lo * (1 + 1e-6));
		fines_books(f, &b);
		check_books(f);
		printf("drag release: %zu wedged, %zu throat-strained; above u_c = %.4g u: %llu "
		       "released, %llu kept; shut throats %.4g -> ", nw, ng, lo / u,
		       (unsigned long long)b.detached,
		       (unsigned long long)b.retained, s0);
		for (int c = 0; c < 54; c++)
			s1 += sh[c];
		printf("%.4g\n", s1);
		assert_true(nw > 0 && b.detached == nw && b.retained == ng);
		assert_true(s1 <= s0 * (1 + 1e-12) && s1 >= 0);
		fines_free(f);
	}
	printf("junctions: off %llu wedged (of %llu retained); on, 2 F_adh = 0.8 F_d: %llu "
	       "wedged, %llu swept; 2 F_adh = 1.5 F_d: %llu wedged, %llu swept; %.2f CPU-s\n",
	       (unsigned long long)w0.wedged, (unsigned long long)w0.retained,
	       (unsigned long long)w1.wedged, (unsigned long long)w1.swept,
	       (unsigned long long)w2.wedged, (unsigned long long)w2.swept,
	       (double)(clock() - t0) / CLOCKS_PER_SEC);
	assert_true(w0.wedged > 0 && w0.swept == 0);
	assert_true(w1.wedged == 0 && w1.swept > 0);
	assert_true(w2.wedged > 0 && w2.swept == 0);
}

/* Carried blocks count as the handle's own, per slice; out of range refused. */
static void
test_carried_block(void **state)
{
	(void)state;
	char err[FR_ERRLEN];
	struct fines_params p = pack_params(1e-6, 1e-12);
	struct fines *f = fines_new(&p, &cpk, err, sizeof err);
	assert_non_null(f);
	double b[54], s[54], ob[54], os[54];
	for (int c = 0; c < 54; c++) {     /* per slice across the flow (x index) */
		b[c] = 0.3 * (c % 6);
		s[c] = 0.1 * (c % 6);
	}
	s[3] = 1.5;
	assert_int_equal(fines_set_carried_block(f, b, s, err, sizeof err), FR_EINVAL);
	assert_non_null(strstr(err, "cell 3"));
	s[3] = 0.3;
	assert_int_equal(fines_set_carried_block(f, b, s, err, sizeof err), 0);
	assert_int_equal(fines_block(f, ob, os, err, sizeof err), 0);
	for (int c = 0; c < 54; c++)
		assert_true(fabs(ob[c] - b[c]) < 1e-12 && fabs(os[c] - s[c]) < 1e-12);
	fines_free(f);
}

int
main(void)
{
	const struct CMUnitTest free_tests[] = {
		cmocka_unit_test(test_stokes_settling),
		cmocka_unit_test(test_schiller_naumann),
		cmocka_unit_test(test_implicit_in_flow),
		cmocka_unit_test(test_herzig),
		cmocka_unit_test(test_parcel_convergence),
		cmocka_unit_test(test_bad_input),
		cmocka_unit_test(test_bridge_law),
		cmocka_unit_test(test_collision_eff),
		cmocka_unit_test(test_emt_law),
	};
	const struct CMUnitTest pack_tests[] = {
		cmocka_unit_test(test_throats),
		cmocka_unit_test(test_books_exact),
		cmocka_unit_test(test_attach_detach),
		cmocka_unit_test(test_collision_rate),
		cmocka_unit_test(test_bridging),
		cmocka_unit_test(test_coupling),
		cmocka_unit_test(test_deposit_throats),
		cmocka_unit_test(test_network),
		cmocka_unit_test(test_shut_converges),
		cmocka_unit_test(test_carried_block),
		cmocka_unit_test(test_pore_room),
		cmocka_unit_test(test_arch_law),
		cmocka_unit_test(test_drag_release),
	};
	const struct CMUnitTest dense_tests[] = {
		cmocka_unit_test(test_transit),
		cmocka_unit_test(test_feed_conc),
		cmocka_unit_test(test_search_lists),
	};
	int rc = cmocka_run_group_tests_name("fines", free_tests, NULL, NULL);
	rc |= cmocka_run_group_tests_name("fines in a pack", pack_tests, setup_pack,
					  teardown_pack);
	return rc | cmocka_run_group_tests_name("fines in a dense pack", dense_tests, setup_dense,
						teardown_dense);
}
