/* test_cfd_brinkman.c -- the Darcy-Brinkman solve against exact answers:
 * plane Poiseuille flow in an open slot (conductivity w^3 / 12, exact for
 * any number of cells across), a rectangular duct (observed order 2), a
 * gap beside a tight pack, Darcy in a packed channel where k / h^2 is small,
 * and a half-packed, half-open channel against the analytic Brinkman
 * solution with its boundary layer of thickness sqrt(k mu_e / mu). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <math.h>
#include <cmocka.h>
#include "cfd.h"
#include "err.h"

static const double MU = 1e-3, RHO = 1010.0;
static const double LEN = 0.02, WID = 0.004;    /* along the flow; slot width */

/* A slot: nx cells along the flow, one periodic cell across y (no shear
 * there), nz cells between the two walls z = 0 and z = WID. */
static struct cfd_params
slot_params(int nx, int nz)
{
	struct cfd_params p = {
		.n = { nx, 1, nz }, .lo = { 0, 0, 0 }, .hi = { LEN, 0.01, WID },
		.periodic = { 0, 1, 0 }, .frac = CFD_FRAC_OVERLAP,
		.drag = CFD_DRAG_ERGUN_WENYU, .mu = MU, .rho = RHO,
		.p_in = 101325.0 + 10.0, .p_out = 101325.0, .brinkman = 1,
		.cg_tol = 1e-12,
	};
	return p;
}

static double
solve_kw(struct cfd_params *p, const double *alpha, double d, struct cfd_result *res,
	 double *u)
{
	char err[FR_ERRLEN];
	struct cfd *c = cfd_new(p, err, sizeof err);

	assert_non_null(c);
	assert_int_equal(cfd_set_fraction(c, alpha, NULL, d, err, sizeof err), 1);
	if (cfd_solve(c, res, err, sizeof err))
		fail_msg("%s", err);
	if (u)
		assert_int_equal(cfd_velocity(c, u), 0);
	cfd_free(c);
	return res->kw;
}

/* An open slot: the wall correction makes the discrete conductivity the
 * plane Poiseuille w^3 / 12 for every number N of cells across, one
 * included (the no-slip ghost alone gives (1 + 2 / N^2) times it). */
static void
test_open_slot_is_plane_poiseuille(void **state)
{
	static double a[4 * 32], u[3 * 4 * 32];
	static const int ns[6] = { 1, 2, 3, 4, 8, 32 };
	struct cfd_result res;

	(void)state;
	for (int l = 0; l < 6; l++) {
		int nz = ns[l];
		struct cfd_params p = slot_params(4, nz);
		for (int i = 0; i < 4 * nz; i++)
			a[i] = 1.0;
		double kw = solve_kw(&p, a, 250e-6, &res, u);
		double want = WID * WID * WID / 12.0;
		printf("open slot, %2d cells across: kw/(w^3/12) - 1 = %+.2e (ghost alone: "
		       "2/N^2 = %.2e), %d CG iterations\n", nz, kw / want - 1, 2.0 / (nz * nz),
		       res.cg_iters);
		assert_true(fabs(kw / want - 1) < 1e-8);
		assert_true(res.div_max < 1e-10);
		assert_true(fabs(res.q_in / res.q_out - 1) < 1e-10);
		/* the profile is the same along x, and the velocity field
		 * carries Q through every section */
		for (int k = 0; k < nz; k++)
			assert_true(fabs(u[3 * (4 * k)] / u[3 * (4 * k + 3)] - 1) < 1e-9);
		for (int i = 0; i < 4; i++) {
			double qs = 0.0;
			for (int k = 0; k < nz; k++) {
				qs += u[3 * (4 * k + i)] * 0.01 * WID / nz;
				assert_true(fabs(u[3 * (4 * k + i) + 2]) < 1e-12 * u[3 * (4 * k + i)]);
			}
			assert_true(fabs(qs / res.q - 1) < 1e-10);
		}
		assert_int_equal(res.n_capped, 4 * nz);
	}
}

/* A rectangular duct w x H (walls all round, no grains): the series
 * solution Q = G w^3 H / (12 mu) (1 - 192 w / (pi^5 H) sum over odd n of
 * tanh(n pi H / (2 w)) / n^5).  The wall correction is exact only for
 * one-dimensional profiles, so the corners leave an error whose observed
 * order is printed and must be about 2. */
static void
test_duct_converges_at_second_order(void **state)
{
	static double a[2 * 64 * 32];
	const double w = WID, H = 2 * WID, PI = 3.14159265358979323846;
	struct cfd_result res;
	double sum = 0.0, e[4];

	(void)state;
	for (int n = 1; n < 200; n += 2)
		sum += tanh(n * PI * H / (2 * w)) / pow(n, 5);
	double want = w * w * w * H / 12.0 * (1 - 192 * w / (pow(PI, 5) * H) * sum) / H;
	for (int l = 0; l < 4; l++) {
		int nz = 4 << l;
		struct cfd_params p = slot_params(2, nz);
		p.n[1] = 2 * nz;
		p.hi[1] = H;
		p.periodic[1] = 0;
		for (int i = 0; i < 2 * 2 * nz * nz; i++)
			a[i] = 1.0;
		double kw = solve_kw(&p, a, 250e-6, &res, NULL);
		e[l] = kw / want - 1;
		printf("duct %d x %d cells: kw error %+.4e", 2 * nz, nz, e[l]);
		if (l)
			printf(", observed order %.3f", log(fabs(e[l - 1] / e[l])) / log(2.0));
		printf(", %d CG iterations\n", res.cg_iters);
	}
	for (int l = 1; l < 4; l++)
		assert_true(fabs(log(fabs(e[l - 1] / e[l])) / log(2.0) - 2.0) < 0.3);
	assert_true(fabs(e[1]) < 0.02);
}

/* A gap of N open cells between a wall and a tight pack (k / h^2 1e-4):
 * the pack is a wall to the gap, so the gap carries w_g^3 / 12 and the
 * pack its Darcy flow; the analytic Brinkman answer adds the slip at the
 * pack's surface, a relative O(sqrt(k) / w_g), which the grid does not
 * resolve.  Without the correction a one-cell gap would carry 4 times too
 * much. */
static void
test_gap_beside_a_tight_pack(void **state)
{
	static double a[2 * 16];
	const double al = 0.4, d = 250e-6;
	const double k = MU / cfd_drag_resistivity(CFD_DRAG_ERGUN_WENYU, al, d, MU, RHO, 0.0);
	const double L = sqrt(k);
	struct cfd_result res;

	(void)state;
	for (int ng = 1; ng <= 4; ng *= 2) {
		int nz = 4 * ng;
		struct cfd_params p = slot_params(2, nz);
		p.hi[0] = 0.004;
		for (int i = 0; i < 2 * nz; i++)
			a[i] = i / 2 < nz - ng ? al : 1.0;
		double kw = solve_kw(&p, a, d, &res, NULL);
		double g = 1.0, gap = WID / 4, b = WID - gap, ud = g * k / MU;
		/* semi-infinite pack below the gap (b / L is 300): the layers
		 * decay as exp(-distance / L) from the interface and the wall */
		double ui = (g * gap * gap / (2 * MU) + ud * gap / L) / (1 + gap / L);
		double cc = (ui - ud) / L;
		double qgap = -g * gap * gap * gap / (6 * MU) + cc * gap * gap / 2 + ui * gap;
		double qpack = ud * b + (ui - ud) * L - ud * L;
		double want = MU * (qgap + qpack) / g, noslip = gap * gap * gap / 12 + k * b;
		printf("gap of %d cells (%.1f mm) over a tight pack: kw %.5e m3, analytic %.5e "
		       "(1 %+.2e; slip estimate 3 sqrt(k)/w_g = %.1e), no-slip %.5e (1 %+.1e)\n",
		       ng, gap * 1e3, kw, want, kw / want - 1, 3 * L / gap, noslip,
		       kw / noslip - 1);
		assert_true(fabs(kw / noslip - 1) < 1e-3);
		assert_true(fabs(kw / want - 1) < 4 * L / gap);
	}
}

/* A packed channel with walls on both sides: Darcy to 1e-3 where k / h^2
 * is small (the wall's boundary layer, sqrt(k) = 9 um, is far inside one
 * cell and the solve does not resolve it). */
static void
test_packed_channel_is_darcy(void **state)
{
	static double a[10 * 6 * 4];
	struct cfd_result res;
	const double al = 0.4, d = 250e-6;

	(void)state;
	struct cfd_params p = {
		.n = { 10, 6, 4 }, .lo = { 0, 0, 0 }, .hi = { 0.10, 0.05, 0.004 },
		.frac = CFD_FRAC_OVERLAP, .drag = CFD_DRAG_ERGUN_WENYU, .mu = MU,
		.rho = RHO, .p_in = 101325.0 + 2000.0, .p_out = 101325.0, .brinkman = 1,
		.cg_tol = 1e-12,
	};
	for (int i = 0; i < 240; i++)
		a[i] = al;
	double k = MU / cfd_drag_resistivity(CFD_DRAG_ERGUN_WENYU, al, d, MU, RHO, 0.0);
	solve_kw(&p, a, d, &res, NULL);
	printf("packed channel, Brinkman: k %.6e m2, Darcy %.6e m2 (1 %+.2e), k/h^2 %.2e, "
	       "%d CG iterations\n", res.k, k, res.k / k - 1, res.brinkman_max, res.cg_iters);
	assert_true(fabs(res.k / k - 1) < 1e-3);
	assert_true(res.k < k);        /* the walls only slow it */
	assert_true(res.brinkman_max < 1e-4);
	assert_int_equal(res.n_capped, 0);
	assert_true(res.div_max < 1e-10);
}

/* The analytic profile of a channel with walls at z = 0 and z = W, packed
 * (permeability k) below z = b and open above, under gradient G, with one
 * viscosity mu_e = mu: U = G k / mu (1 - cosh(z/L)) + B sinh(z/L) in the
 * pack, L = sqrt(k), and U = -G z^2 / (2 mu) + C z + E in the open part,
 * with B, C, E from U(W) = 0 and U, U' continuous at b. */
struct bl { double g, k, l, b, w, cb, cc, ce; };

static struct bl
bl_solve(double g, double k, double b, double w)
{
	struct bl s = { .g = g, .k = k, .l = sqrt(k), .b = b, .w = w };
	const double A = -g * k / MU, L = s.l;
	/* unknowns B, C, E: open U = -g z^2 / (2 mu) + C z + E
	 *   U(W) = 0:     C W + E = g W^2 / (2 mu)
	 *   U(b) match:   B sh - C b - E = -g b^2 / (2 mu) - g k / mu - A ch
	 *   U'(b) match:  B ch / L - C = -g b / mu - A sh / L */
	double ch = cosh(b / L), sh = sinh(b / L);
	double r1 = g * w * w / (2 * MU), r2 = -g * b * b / (2 * MU) - g * k / MU - A * ch;
	double r3 = -g * b / MU - A * sh / L;
	/* from row 1: E = r1 - C W; row 2: B sh - C (b - W) = r2 + r1; row 3 */
	double a11 = sh, a12 = -(b - w), a21 = ch / L, a22 = -1.0;
	double y1 = r2 + r1, y2 = r3, det = a11 * a22 - a12 * a21;
	s.cb = (y1 * a22 - a12 * y2) / det;
	s.cc = (a11 * y2 - a21 * y1) / det;
	s.ce = r1 - s.cc * w;
	return s;
}

static double
bl_u(const struct bl *s, double z)
{
	if (z <= s->b)
		return s->g * s->k / MU * (1 - cosh(z / s->l)) + s->cb * sinh(z / s->l);
	return -s->g * z * z / (2 * MU) + s->cc * z + s->ce;
}

/* The integral of U over (0, W), by composite Gauss-Legendre. */
static double
bl_flux(const struct bl *s)
{
	static const double gx[3] = { -0.7745966692414834, 0.0, 0.7745966692414834 };
	static const double gw[3] = { 5.0 / 9, 8.0 / 9, 5.0 / 9 };
	double sum = 0.0;
	int n = 4000;

	for (int i = 0; i < n; i++) {
		double z0 = s->w * i / n, hz = s->w / n;
		for (int q = 0; q < 3; q++)
			sum += 0.5 * hz * gw[q] * bl_u(s, z0 + 0.5 * hz * (1 + gx[q]));
	}
	return sum;
}

static void
test_half_packed_channel_boundary_layer(void **state)
{
	static double a[2 * 128], u[3 * 2 * 128];
	const double al = 0.6, k = 4e-8;    /* sqrt(k) = 0.2 mm, W / 20 */
	/* the grain size that gives this k with Ergun at alpha 0.6 */
	const double d = sqrt(k * 150 * 0.16 / (0.216));
	struct cfd_result res;
	double e[4], eu[4];

	(void)state;
	double kchk = MU / cfd_drag_resistivity(CFD_DRAG_ERGUN_WENYU, al, d, MU, RHO, 0.0);
	assert_true(fabs(kchk / k - 1) < 1e-12);
	for (int l = 0; l < 4; l++) {
		int nz = 16 << l;
		struct cfd_params p = slot_params(2, nz);
		p.hi[0] = 0.004;
		for (int i = 0; i < 2 * nz; i++)
			a[i] = (i / 2) < nz / 2 ? al : 1.0;
		double kw = solve_kw(&p, a, d, &res, u);
		double g = (p.p_in - p.p_out) / p.hi[0];
		struct bl s = bl_solve(g, k, WID / 2, WID);
		double want = MU * bl_flux(&s) / g;
		double umax = 0.0, du = 0.0;
		for (int kz = 0; kz < nz; kz++) {
			double z = (kz + 0.5) * WID / nz, ue = bl_u(&s, z);
			umax = fmax(umax, fabs(ue));
			du = fmax(du, fabs(u[3 * (2 * kz)] - ue));
		}
		e[l] = fabs(kw / want - 1);
		eu[l] = du / umax;
		printf("half-packed channel, %3d cells across (%.1f per sqrt(k)): kw error %.3e, "
		       "profile error %.3e of max U", nz, sqrt(k) / (WID / nz), e[l], eu[l]);
		if (l)
			printf(", observed orders %.3f, %.3f", log(e[l - 1] / e[l]) / log(2.0),
			       log(eu[l - 1] / eu[l]) / log(2.0));
		printf("; %d CG iterations\n", res.cg_iters);
		/* the boundary layer: inside the pack, U - G k / mu decays as
		 * exp(-(b - z) / sqrt(k)) away from the open part */
		if (l == 3) {
			int k1 = nz / 2 - 1 - 13, k2 = nz / 2 - 1 - 26;   /* 2 and 4 sqrt(k) deeper */
			double ud = g * k / MU;
			double z1 = (k1 + 0.5) * WID / nz, z2 = (k2 + 0.5) * WID / nz;
			double rate = log((u[6 * k1] - ud) / (u[6 * k2] - ud)) / (z1 - z2);
			printf("  decay length in the pack %.4e m (sqrt(k) = %.4e m)\n", 1 / rate,
			       sqrt(k));
			assert_true(fabs(1 / rate / sqrt(k) - 1) < 0.02);
		}
	}
	for (int l = 1; l < 4; l++) {
		assert_true(e[l] < e[l - 1]);
		assert_true(log(e[l - 1] / e[l]) / log(2.0) > 1.7);
	}
	assert_true(e[3] < 1e-3);
}

/* A random packed field: with a vanishing Brinkman viscosity the Schur
 * complement is the Darcy matrix, so both modes give the same flow; with
 * mu_e = mu and a block of open cells the solve still conserves mass per
 * cell to the residual and the outer iterations stay few (the capped
 * Darcy multigrid preconditions it).  Forchheimer's Picard loop runs on
 * it as on Darcy. */
static void
test_random_field_matches_darcy_limit(void **state)
{
	enum { NX = 24, NY = 12, NZ = 6, NC = NX * NY * NZ };
	static double a[NC];
	struct cfd_result rd, rb;
	uint64_t s = 4242;

	(void)state;
	for (int open = 0; open < 2; open++) {
		for (int i = 0; i < NC; i++) {
			s = s * 6364136223846793005ULL + 1442695040888963407ULL;
			int ix = i % NX, iy = (i / NX) % NY;
			a[i] = 0.3 + 0.4 * (double)(s >> 11) * 0x1.0p-53;
			if (open && ix >= 8 && ix < 16 && iy >= 4 && iy < 8)
				a[i] = 1.0;
		}
		struct cfd_params p = {
			.n = { NX, NY, NZ }, .lo = { 0, 0, 0 }, .hi = { 0.10, 0.05, 0.004 },
			.periodic = { 0, 1, 0 }, .frac = CFD_FRAC_OVERLAP,
			.drag = CFD_DRAG_ERGUN_WENYU, .mu = MU, .rho = RHO,
			.p_in = 101325.0 + 2000.0, .p_out = 101325.0, .cg_tol = 1e-12,
		};
		solve_kw(&p, a, 250e-6, &rd, NULL);
		p.brinkman = 1;
		p.mu_eff = open ? 0.0 : 1e-12 * MU;
		solve_kw(&p, a, 250e-6, &rb, NULL);
		printf("random field%s: Brinkman (mu_e %s) k %.6e m2, Darcy%s %.6e m2 (1 %+.2e); "
		       "%d outer CG iterations, max cell imbalance %.1e of Q\n",
		       open ? " with an open block" : "", open ? "mu" : "1e-12 mu", rb.k,
		       open ? " capped" : "", rd.k, rb.k / rd.k - 1, rb.cg_iters, rb.div_max);
		assert_true(rb.div_max < 1e-10);
		assert_true(fabs(rb.q_in / rb.q_out - 1) < 1e-10);
		if (!open)
			assert_true(fabs(rb.k / rd.k - 1) < 1e-9);
		else
			assert_true(rb.cg_iters < 3 * rd.cg_iters);
		if (open) {    /* on every other cell of the field, to stay quick */
			static double a2[NC / 8];
			for (int i = 0; i < NC / 8; i++) {
				int ix = i % (NX / 2), iy = (i / (NX / 2)) % (NY / 2), iz = i / (NC / 16);
				a2[i] = a[2 * ix + NX * (2 * iy + NY * 2 * iz)];
			}
			p.n[0] = NX / 2; p.n[1] = NY / 2; p.n[2] = NZ / 2;
			p.forchheimer = 1;
			p.p_in = p.p_out + 5e3;
			solve_kw(&p, a2, 250e-6, &rb, NULL);
			printf("  with Forchheimer at dP 5e3 Pa: %d Picard passes, pore Re %.1f, "
			       "imbalance %.1e\n", rb.picard_iters, rb.re_max, rb.div_max);
			assert_true(rb.picard_iters > 2);
			assert_true(rb.div_max < 1e-10);
		}
	}
}

static void
test_brinkman_parameters(void **state)
{
	struct cfd_params p = slot_params(2, 4);
	char err[FR_ERRLEN];

	(void)state;
	p.mu_eff = -1;
	assert_null(cfd_new(&p, err, sizeof err));
	assert_non_null(strstr(err, "mu_eff = -1"));
	p.mu_eff = 0;
	p.brinkman = 2;
	assert_null(cfd_new(&p, err, sizeof err));
	assert_non_null(strstr(err, "brinkman 2"));
	p.brinkman = 1;
	p.smooth = -1e-3;
	assert_null(cfd_new(&p, err, sizeof err));
	assert_non_null(strstr(err, "smooth = -0.001 m"));
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_open_slot_is_plane_poiseuille),
		cmocka_unit_test(test_duct_converges_at_second_order),
		cmocka_unit_test(test_gap_beside_a_tight_pack),
		cmocka_unit_test(test_packed_channel_is_darcy),
		cmocka_unit_test(test_half_packed_channel_boundary_layer),
		cmocka_unit_test(test_random_field_matches_darcy_limit),
		cmocka_unit_test(test_brinkman_parameters),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
