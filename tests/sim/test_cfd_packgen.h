/* test_cfd_packgen.h -- a random, dense-ish pack of spheres in a periodic
 * box, for the fluid tests (the DEM is not used, so these tests stand on
 * their own).
 *
 * Random centres at the target solid fraction, then overlap removal: every
 * overlapping pair is pushed apart along its centre line by half its
 * overlap each (all pairs at once, Jacobi style) until the largest overlap
 * is below 1e-6 of the mean diameter.  Below the jamming fraction (about
 * 0.64) this settles into a disordered, non-overlapping pack much denser
 * than random sequential addition (which jams near 0.38).  Radii are
 * uniform in [0.85, 1.15] r0 so that the pack does not crystallise. */
#ifndef TEST_CFD_PACKGEN_H
#define TEST_CFD_PACKGEN_H

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

struct tpack {
	size_t  n;
	double *x, *y, *z, *r;
	double  L[3];
	double  solid;      /* sum of sphere volumes / box volume */
	double  d32;        /* Sauter mean diameter, m */
	double  max_ov;     /* largest remaining overlap / d0 */
	int     iters;
};

static uint64_t
tp_next(uint64_t *s)
{
	uint64_t x = (*s += UINT64_C(0x9e3779b97f4a7c15));
	x = (x ^ (x >> 30)) * UINT64_C(0xbf58476d1ce4e5b9);
	x = (x ^ (x >> 27)) * UINT64_C(0x94d049bb133111eb);
	return x ^ (x >> 31);
}

static double
tp_unit(uint64_t *s)
{
	return ((double)(tp_next(s) >> 11) + 0.5) * 0x1.0p-53;
}

static double
tp_min_image(double d, double L)
{
	return d - L * nearbyint(d / L);
}

static void
tp_free(struct tpack *p)
{
	free(p->x); free(p->y); free(p->z); free(p->r);
	memset(p, 0, sizeof *p);
}

/* Box L (m), grain diameter d0 (m), target solid fraction; 0 or -1. */
static int
tp_make(struct tpack *p, const double L[3], double d0, double solid, uint64_t seed)
{
	const double pi = 3.14159265358979323846;
	double vbox = L[0] * L[1] * L[2], vs = 0.0, s2 = 0.0, s3 = 0.0;
	size_t cap = (size_t)(solid * vbox / (pi / 6.0 * d0 * d0 * d0) * 1.2) + 8;
	double *dx = NULL, *dy = NULL, *dz = NULL;
	int *head = NULL, *next = NULL, rc = -1;
	int nc[3];
	uint64_t s = seed;

	memset(p, 0, sizeof *p);
	p->x = malloc(cap * sizeof(double)); p->y = malloc(cap * sizeof(double));
	p->z = malloc(cap * sizeof(double)); p->r = malloc(cap * sizeof(double));
	dx = malloc(cap * sizeof(double)); dy = malloc(cap * sizeof(double));
	dz = malloc(cap * sizeof(double)); next = malloc(cap * sizeof(int));
	if (!p->x || !p->y || !p->z || !p->r || !dx || !dy || !dz || !next)
		goto out;
	memcpy(p->L, L, sizeof p->L);
	while (vs < solid * vbox && p->n < cap) {
		double r = 0.5 * d0 * (0.85 + 0.3 * tp_unit(&s));
		p->x[p->n] = L[0] * tp_unit(&s);
		p->y[p->n] = L[1] * tp_unit(&s);
		p->z[p->n] = L[2] * tp_unit(&s);
		p->r[p->n] = r;
		vs += 4.0 / 3.0 * pi * r * r * r;
		s2 += r * r;
		s3 += r * r * r;
		p->n++;
	}
	p->solid = vs / vbox;
	p->d32 = 2.0 * s3 / s2;
	for (int a = 0; a < 3; a++) {
		nc[a] = (int)(L[a] / (1.15 * d0));
		if (nc[a] < 3) nc[a] = 3;   /* a cell list needs 3 per axis here */
	}
	head = malloc((size_t)nc[0] * nc[1] * nc[2] * sizeof(int));
	if (!head)
		goto out;
	for (p->iters = 0; p->iters < 20000; p->iters++) {
		double maxov = 0.0;
		for (int i = 0; i < nc[0] * nc[1] * nc[2]; i++)
			head[i] = -1;
		for (size_t i = 0; i < p->n; i++) {
			double q[3] = { p->x[i], p->y[i], p->z[i] };
			int ci[3];
			for (int a = 0; a < 3; a++) {
				q[a] -= L[a] * floor(q[a] / L[a]);
				ci[a] = (int)(q[a] / L[a] * nc[a]);
				if (ci[a] >= nc[a]) ci[a] = nc[a] - 1;
			}
			p->x[i] = q[0]; p->y[i] = q[1]; p->z[i] = q[2];
			int c = ci[0] + nc[0] * (ci[1] + nc[1] * ci[2]);
			next[i] = head[c];
			head[c] = (int)i;
			dx[i] = dy[i] = dz[i] = 0.0;
		}
		for (size_t i = 0; i < p->n; i++) {
			int ci[3] = { (int)(p->x[i] / L[0] * nc[0]), (int)(p->y[i] / L[1] * nc[1]),
				      (int)(p->z[i] / L[2] * nc[2]) };
			for (int a = 0; a < 3; a++)
				if (ci[a] >= nc[a]) ci[a] = nc[a] - 1;
			for (int o = 0; o < 27; o++) {
				int cx = (ci[0] + o % 3 - 1 + nc[0]) % nc[0];
				int cy = (ci[1] + (o / 3) % 3 - 1 + nc[1]) % nc[1];
				int cz = (ci[2] + o / 9 - 1 + nc[2]) % nc[2];
				for (int j = head[cx + nc[0] * (cy + nc[1] * cz)]; j >= 0; j = next[j]) {
					if ((size_t)j <= i)
						continue;
					double ex = tp_min_image(p->x[j] - p->x[i], L[0]);
					double ey = tp_min_image(p->y[j] - p->y[i], L[1]);
					double ez = tp_min_image(p->z[j] - p->z[i], L[2]);
					double dd = sqrt(ex * ex + ey * ey + ez * ez);
					double ov = p->r[i] + p->r[j] - dd;
					if (ov <= 0.0 || dd == 0.0)
						continue;
					if (ov > maxov) maxov = ov;
					/* a little past half, so that pairs do not creep */
					double f = 0.55 * ov / dd;
					dx[i] -= f * ex; dy[i] -= f * ey; dz[i] -= f * ez;
					dx[j] += f * ex; dy[j] += f * ey; dz[j] += f * ez;
				}
			}
		}
		p->max_ov = maxov / d0;
		if (p->max_ov < 1e-6)
			break;
		for (size_t i = 0; i < p->n; i++) {
			p->x[i] += dx[i]; p->y[i] += dy[i]; p->z[i] += dz[i];
		}
	}
	rc = 0;
out:
	free(dx); free(dy); free(dz); free(head); free(next);
	if (rc)
		tp_free(p);
	return rc;
}

#endif
