/* cfd_frac.c -- the fluid fraction of grid cells over a pack of spheres:
 * the point count of eq. 5 and the exact sphere-cell overlap. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include "cfd.h"
#include "err.h"

#define PI 3.14159265358979323846
#define NPANEL 8   /* Gauss-Legendre panels per piece, in the mapped variable */

/* Area of the disc of radius rho at the origin with y < u, z < v.  The
 * strip y in [a, b] of the disc below z = v has height min(s, v) + s
 * (s = sqrt(rho^2 - y^2)) where that is positive; its primitive is
 * closed-form on each side of |y| = sqrt(rho^2 - v^2). */
static double
prim2s(double y, double rho)
{
	double t = y / rho, s;

	if (t > 1.0) t = 1.0;
	if (t < -1.0) t = -1.0;
	s = rho * sqrt(1.0 - t * t);
	return y * s + rho * rho * asin(t);    /* integral of 2 s dy */
}

static double
strip(double a, double b, double v, double rho, int full)
{
	if (b <= a)
		return 0.0;
	if (full)
		return prim2s(b, rho) - prim2s(a, rho);
	return v * (b - a) + 0.5 * (prim2s(b, rho) - prim2s(a, rho));
}

static double
quadrant(double u, double v, double rho)
{
	double b, w;

	if (u <= -rho || v <= -rho)
		return 0.0;
	b = u < rho ? u : rho;
	if (v >= rho)
		return strip(-rho, b, v, rho, 1);
	w = sqrt(rho * rho - v * v);
	if (v >= 0.0) {
		/* |y| > w: the whole chord lies below v */
		double s = strip(-rho, fmin(b, -w), v, rho, 1);
		s += strip(-w, fmin(b, w), v, rho, 0);
		s += strip(w, b, v, rho, 1);
		return s;
	}
	return strip(-w, fmin(b, w), v, rho, 0);
}

static double
disc_rect(double rho, double u0, double u1, double v0, double v1)
{
	if (rho <= 0.0 || u0 >= rho || u1 <= -rho || v0 >= rho || v1 <= -rho)
		return 0.0;
	if (u0 <= -rho && u1 >= rho && v0 <= -rho && v1 >= rho)
		return PI * rho * rho;
	return quadrant(u1, v1, rho) - quadrant(u0, v1, rho)
	     - quadrant(u1, v0, rho) + quadrant(u0, v0, rho);
}

static int
cmp_d(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;

	return (x > y) - (x < y);
}

/* Gauss-Legendre, 8 nodes on [-1, 1]. */
static const double gl_x[4] = { 0.1834346424956498, 0.5255324099163290,
				0.7966664774136267, 0.9602898564975363 };
static const double gl_w[4] = { 0.3626837833783620, 0.3137066458778873,
				0.2223810344533745, 0.1012285362903763 };

/* The cross-section area A(x) is analytic between the x where the disc's
 * radius passes an edge or corner distance of the rectangle; at those
 * points it behaves like (x - xb)^(3/2).  The map x = a + (b - a)(3s^2 -
 * 2s^3) makes each piece's integrand analytic at both ends, so 8 panels of
 * 8 nodes per piece give the volume to about 1e-11 relative. */
double
cfd_sphere_box(const double c[3], double r, const double b0[3], const double b1[3])
{
	double xa = fmax(b0[0], c[0] - r), xb = fmin(b1[0], c[0] + r);
	double u0 = b0[1] - c[1], u1 = b1[1] - c[1];
	double v0 = b0[2] - c[2], v1 = b1[2] - c[2];
	double dist[8], bp[18], vol = 0.0;
	int nb = 0;

	if (xa >= xb || u0 >= r || u1 <= -r || v0 >= r || v1 <= -r)
		return 0.0;
	if (c[0] - r >= b0[0] && c[0] + r <= b1[0] && u0 <= -r && u1 >= r
	    && v0 <= -r && v1 >= r)
		return 4.0 / 3.0 * PI * r * r * r;
	dist[0] = fabs(u0); dist[1] = fabs(u1); dist[2] = fabs(v0); dist[3] = fabs(v1);
	dist[4] = hypot(u0, v0); dist[5] = hypot(u0, v1);
	dist[6] = hypot(u1, v0); dist[7] = hypot(u1, v1);
	bp[nb++] = xa;
	bp[nb++] = xb;
	for (int i = 0; i < 8; i++) {
		if (dist[i] >= r)
			continue;
		double t = sqrt(r * r - dist[i] * dist[i]);
		if (c[0] - t > xa && c[0] - t < xb) bp[nb++] = c[0] - t;
		if (c[0] + t > xa && c[0] + t < xb) bp[nb++] = c[0] + t;
	}
	qsort(bp, (size_t)nb, sizeof bp[0], cmp_d);
	for (int p = 0; p + 1 < nb; p++) {
		double a = bp[p], len = bp[p + 1] - bp[p];
		if (len <= 0.0)
			continue;
		for (int q = 0; q < 8 * NPANEL; q++) {
			int g = q % 8, pan = q / 8;
			double s = (pan + 0.5 * (1.0 + (g < 4 ? -gl_x[g] : gl_x[g - 4]))) / NPANEL;
			double w = 0.5 * gl_w[g < 4 ? g : g - 4] / NPANEL;
			double x = a + len * s * s * (3.0 - 2.0 * s);
			double dx = len * 6.0 * s * (1.0 - s);
			double dxc = x - c[0], rho2 = r * r - dxc * dxc;
			if (rho2 <= 0.0)
				continue;
			vol += w * dx * disc_rect(sqrt(rho2), u0, u1, v0, v1);
		}
	}
	return vol;
}

/* splitmix64: a per-sphere shift of the quasi-random set, so that spheres
 * do not all carry the same pattern relative to the grid. */
static uint64_t
mix(uint64_t x)
{
	x += UINT64_C(0x9e3779b97f4a7c15);
	x = (x ^ (x >> 30)) * UINT64_C(0xbf58476d1ce4e5b9);
	x = (x ^ (x >> 27)) * UINT64_C(0x94d049bb133111eb);
	return x ^ (x >> 31);
}

static double
unit(uint64_t x)
{
	return (double)(x >> 11) * 0x1.0p-53;
}

/* Cell index along one axis, wrapped if periodic; -1 if outside. */
static int
wrap(long i, int n, int periodic)
{
	if (periodic) {
		long m = i % n;
		return (int)(m < 0 ? m + n : m);
	}
	return i < 0 || i >= n ? -1 : (int)i;
}

static int
check(const struct cfd_pack *pk, const int n[3], enum cfd_frac m, int np,
      char *err, size_t errlen)
{
	for (int a = 0; a < 3; a++) {
		if (n[a] < 1 || !(pk->hi[a] > pk->lo[a])) {
			if (err)
				snprintf(err, errlen, "cfd: axis %d: %d cells over [%g, %g] m; "
					 "expected >= 1 cell over a box with hi > lo",
					 a, n[a], pk->lo[a], pk->hi[a]);
			return FR_EINVAL;
		}
	}
	if (m == CFD_FRAC_POINTS && np < 1) {
		if (err)
			snprintf(err, errlen, "cfd: n_points = %d; expected >= 1", np);
		return FR_EINVAL;
	}
	if (m != CFD_FRAC_POINTS && m != CFD_FRAC_OVERLAP) {
		if (err)
			snprintf(err, errlen, "cfd: fraction method %d; expected points or overlap", (int)m);
		return FR_EINVAL;
	}
	for (size_t i = 0; i < pk->n; i++) {
		if (!(pk->r[i] > 0.0) || !isfinite(pk->r[i]) || !isfinite(pk->x[i])
		    || !isfinite(pk->y[i]) || !isfinite(pk->z[i])) {
			if (err)
				snprintf(err, errlen, "cfd: sphere %zu: r = %g at (%g, %g, %g); "
					 "expected r > 0 and a finite centre", i, pk->r[i],
					 pk->x[i], pk->y[i], pk->z[i]);
			return FR_EINVAL;
		}
	}
	return 0;
}

static void
add_overlap(const struct cfd_pack *pk, const int n[3], const double h[3],
	    size_t s, double *vs, double *vd)
{
	double c[3] = { pk->x[s], pk->y[s], pk->z[s] }, r = pk->r[s];
	long lo[3], hi[3];

	for (int a = 0; a < 3; a++) {
		lo[a] = (long)floor((c[a] - r - pk->lo[a]) / h[a]);
		hi[a] = (long)floor((c[a] + r - pk->lo[a]) / h[a]);
	}
	for (long k = lo[2]; k <= hi[2]; k++) {
		int kk = wrap(k, n[2], pk->periodic[2]);
		if (kk < 0) continue;
		for (long j = lo[1]; j <= hi[1]; j++) {
			int jj = wrap(j, n[1], pk->periodic[1]);
			if (jj < 0) continue;
			for (long i = lo[0]; i <= hi[0]; i++) {
				int ii = wrap(i, n[0], pk->periodic[0]);
				if (ii < 0) continue;
				double b0[3] = { pk->lo[0] + (double)i * h[0],
						 pk->lo[1] + (double)j * h[1],
						 pk->lo[2] + (double)k * h[2] };
				double b1[3] = { b0[0] + h[0], b0[1] + h[1], b0[2] + h[2] };
				double v = cfd_sphere_box(c, r, b0, b1);
				size_t cell = (size_t)ii + (size_t)n[0] * ((size_t)jj + (size_t)n[1] * (size_t)kk);
				vs[cell] += v;
				if (vd) vd[cell] += v / (2.0 * r);
			}
		}
	}
}

/* Roberts' R3 sequence: the additive recurrence on the inverse powers of
 * the root of x^4 = x + 1, the 3-D low-discrepancy set with the most even
 * gaps for any count of points. */
static void
add_points(const struct cfd_pack *pk, const int n[3], const double h[3],
	   size_t s, int np, double *vs, double *vd)
{
	static const double g[3] = { 0.8191725133961645, 0.6710436067037893,
				     0.5497004779019703 };
	double c[3] = { pk->x[s], pk->y[s], pk->z[s] }, r = pk->r[s];
	double dv = 4.0 / 3.0 * PI * r * r * r / np, u0[3];
	uint64_t key = mix((uint64_t)s);

	for (int a = 0; a < 3; a++) {
		key = mix(key);
		u0[a] = unit(key);
	}
	for (int k = 0; k < np; k++) {
		double u[3], p[3];
		int idx[3], ok = 1;
		for (int a = 0; a < 3; a++) {
			double t = u0[a] + g[a] * (k + 1);
			u[a] = t - floor(t);
		}
		/* volume-preserving map of the unit cube onto the ball */
		double rr = r * cbrt(u[0]), ct = 1.0 - 2.0 * u[1];
		double st = sqrt(fmax(0.0, 1.0 - ct * ct)), ph = 2.0 * PI * u[2];
		p[0] = c[0] + rr * st * cos(ph);
		p[1] = c[1] + rr * st * sin(ph);
		p[2] = c[2] + rr * ct;
		for (int a = 0; a < 3 && ok; a++) {
			idx[a] = wrap((long)floor((p[a] - pk->lo[a]) / h[a]), n[a], pk->periodic[a]);
			ok = idx[a] >= 0;
		}
		if (!ok)
			continue;
		size_t cell = (size_t)idx[0] + (size_t)n[0] * ((size_t)idx[1] + (size_t)n[1] * (size_t)idx[2]);
		vs[cell] += dv;
		if (vd) vd[cell] += dv / (2.0 * r);
	}
}

int
cfd_fraction(const struct cfd_pack *pk, const int n[3], enum cfd_frac m,
	     int n_points, double *alpha, double *dcell, char *err, size_t errlen)
{
	double h[3], vcell = 1.0, s2 = 0.0, s3 = 0.0, d32;
	size_t nc;
	int rc = check(pk, n, m, n_points, err, errlen);

	if (rc)
		return rc;
	for (int a = 0; a < 3; a++) {
		h[a] = (pk->hi[a] - pk->lo[a]) / n[a];
		vcell *= h[a];
	}
	nc = (size_t)n[0] * (size_t)n[1] * (size_t)n[2];
	/* alpha and dcell hold the solid volume and volume / d until the end */
	for (size_t c = 0; c < nc; c++) {
		alpha[c] = 0.0;
		if (dcell) dcell[c] = 0.0;
	}
	for (size_t s = 0; s < pk->n; s++) {
		s2 += pk->r[s] * pk->r[s];
		s3 += pk->r[s] * pk->r[s] * pk->r[s];
		if (m == CFD_FRAC_OVERLAP)
			add_overlap(pk, n, h, s, alpha, dcell);
		else
			add_points(pk, n, h, s, n_points, alpha, dcell);
	}
	d32 = s2 > 0.0 ? 2.0 * s3 / s2 : 0.0;
	for (size_t c = 0; c < nc; c++) {
		double vs = alpha[c];
		if (dcell)
			dcell[c] = vs > 0.0 ? vs / dcell[c] : d32;
		alpha[c] = 1.0 - vs / vcell;
		if (alpha[c] < CFD_ALPHA_MIN)
			alpha[c] = CFD_ALPHA_MIN;
	}
	return 0;
}

/* ---- the Gaussian-filtered fraction ---- */

/* The share of a Gaussian of standard deviation sg about a point at
 * distance r from a ball's centre that falls in the ball (radius R): the
 * ball's indicator convolved with the Gaussian, in closed form (the
 * non-central chi distribution of 3 degrees of freedom). */
static double
ball_gauss(double r, double R, double sg)
{
	const double s2 = sqrt(2.0) * sg;

	if (r < 1e-9 * R)       /* the limit r -> 0 */
		return erf(R / s2) - sqrt(2.0 / PI) * (R / sg) * exp(-R * R / (s2 * s2));
	return 0.5 * (erf((R - r) / s2) + erf((R + r) / s2))
	       - sg / (r * sqrt(2.0 * PI)) * (exp(-(R - r) * (R - r) / (s2 * s2))
					      - exp(-(R + r) * (R + r) / (s2 * s2)));
}

/* The images of a coordinate within `cut` of the box along one axis:
 * periodic shifts, or for a wall axis the mirror images about both faces
 * (the reflecting filter: no solid leaves through a wall). */
static int
images(double c, double lo, double hi, int periodic, double cut, double *out, int max)
{
	const double L = hi - lo;
	const int k = (int)ceil(cut / L) + 1;
	int n = 0;

	for (int j = -k; j <= k && n < max; j++) {
		double a = c + j * (periodic ? L : 2.0 * L);

		if (a > lo - cut && a < hi + cut)
			out[n++] = a;
		if (!periodic) {
			double b = 2.0 * lo - c + j * 2.0 * L;

			if (b > lo - cut && b < hi + cut && n < max)
				out[n++] = b;
		}
	}
	return n;
}

#define GAUSS_CUT 6.0   /* in standard deviations: the tail beyond is < 1e-9 */
#define GAUSS_IMG 16    /* images per axis at most */

int
cfd_fraction_gauss(const struct cfd_pack *pk, const int n[3], double width,
		   double *alpha, double *dcell, char *err, size_t errlen)
{
	double h[3], s2 = 0.0, s3 = 0.0, d32;
	size_t nc;
	int rc = check(pk, n, CFD_FRAC_OVERLAP, 0, err, errlen);

	if (rc)
		return rc;
	if (!(width > 0.0) || !isfinite(width)) {
		if (err)
			snprintf(err, errlen, "cfd: filter width %g m; expected > 0", width);
		return FR_EINVAL;
	}
	for (int a = 0; a < 3; a++)
		h[a] = (pk->hi[a] - pk->lo[a]) / n[a];
	nc = (size_t)n[0] * (size_t)n[1] * (size_t)n[2];
	/* alpha and dcell hold the solid fraction and fraction / d until the end */
	for (size_t c = 0; c < nc; c++) {
		alpha[c] = 0.0;
		if (dcell) dcell[c] = 0.0;
	}
	for (size_t s = 0; s < pk->n; s++) {
		const double R = pk->r[s], cut = R + GAUSS_CUT * width;
		const double cen[3] = { pk->x[s], pk->y[s], pk->z[s] };
		double im[3][GAUSS_IMG];
		int ni[3];

		s2 += R * R;
		s3 += R * R * R;
		for (int a = 0; a < 3; a++)
			ni[a] = images(cen[a], pk->lo[a], pk->hi[a], pk->periodic[a], cut, im[a],
				       GAUSS_IMG);
		for (int ix = 0; ix < ni[0]; ix++)
			for (int iy = 0; iy < ni[1]; iy++)
				for (int iz = 0; iz < ni[2]; iz++) {
					const double p[3] = { im[0][ix], im[1][iy], im[2][iz] };
					int lo[3], hi[3];

					/* the cell centres within cut of the image */
					for (int a = 0; a < 3; a++) {
						lo[a] = (int)ceil((p[a] - cut - pk->lo[a]) / h[a] - 0.5);
						hi[a] = (int)floor((p[a] + cut - pk->lo[a]) / h[a] - 0.5);
						lo[a] = lo[a] < 0 ? 0 : lo[a];
						hi[a] = hi[a] > n[a] - 1 ? n[a] - 1 : hi[a];
					}
					for (int k = lo[2]; k <= hi[2]; k++)
						for (int j = lo[1]; j <= hi[1]; j++)
							for (int i = lo[0]; i <= hi[0]; i++) {
								double dx = pk->lo[0] + (i + 0.5) * h[0] - p[0];
								double dy = pk->lo[1] + (j + 0.5) * h[1] - p[1];
								double dz = pk->lo[2] + (k + 0.5) * h[2] - p[2];
								double r = sqrt(dx * dx + dy * dy + dz * dz);
								size_t c = (size_t)i + (size_t)n[0]
									   * ((size_t)j + (size_t)n[1] * (size_t)k);
								double f;

								if (r >= cut)
									continue;
								f = ball_gauss(r, R, width);
								alpha[c] += f;
								if (dcell)
									dcell[c] += f / (2.0 * R);
							}
				}
	}
	d32 = s2 > 0.0 ? 2.0 * s3 / s2 : 0.0;
	for (size_t c = 0; c < nc; c++) {
		double fs = alpha[c];
		if (dcell)
			dcell[c] = fs > 0.0 ? fs / dcell[c] : d32;
		alpha[c] = 1.0 - fs;
		if (alpha[c] < CFD_ALPHA_MIN)
			alpha[c] = CFD_ALPHA_MIN;
		if (alpha[c] > 1.0)
			alpha[c] = 1.0;
	}
	return 0;
}
