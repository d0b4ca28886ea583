/* dem_pack.c -- grain sizes, the jittered-lattice pack and its growth,
 * and the solid fraction of a band. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include "dem_impl.h"
#include "dem_pack.h"
#include "err.h"

/* splitmix64: the pack needs a small, seedable stream of its own (the
 * library links nothing of the rest of sim/). */
static uint64_t
next_u64(uint64_t *s)
{
	uint64_t z = (*s += 0x9e3779b97f4a7c15u);

	z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9u;
	z = (z ^ (z >> 27)) * 0x94d049bb133111ebu;
	return z ^ (z >> 31);
}

static double
uniform(uint64_t *s)
{
	return ((double)(next_u64(s) >> 11) + 0.5) * 0x1.0p-53;
}

int
dem_sizes_check(const struct dem_sizes *s, char *err, size_t errlen)
{
	if (!(s->d_min > 0.0) || !(s->d_max >= s->d_min) || !isfinite(s->d_max)) {
		snprintf(err, errlen, "dem: grain diameters %.4g..%.4g m: expected 0 < d_min <= d_max",
			 s->d_min, s->d_max);
		return FR_EINVAL;
	}
	if (!s->psd_d)
		return 0;
	if (s->psd_n < 2 || s->psd_f[0] != 0.0 || s->psd_f[s->psd_n - 1] != 1.0) {
		snprintf(err, errlen, "dem: PSD of %d points: expected at least 2, "
			 "passing from 0 to 1", s->psd_n);
		return FR_EINVAL;
	}
	for (int k = 1; k < s->psd_n; k++)
		if (!(s->psd_d[k] > s->psd_d[k - 1]) || s->psd_f[k] < s->psd_f[k - 1]) {
			snprintf(err, errlen, "dem: PSD point %d (%.4g m, %.4g): expected "
				 "increasing diameters and non-decreasing fractions",
				 k + 1, s->psd_d[k], s->psd_f[k]);
			return FR_EINVAL;
		}
	return 0;
}

static double
psd_inverse(const struct dem_sizes *s, double u)
{
	for (int k = 1; k < s->psd_n; k++)
		if (u <= s->psd_f[k] && s->psd_f[k] > s->psd_f[k - 1]) {
			double t = (u - s->psd_f[k - 1]) / (s->psd_f[k] - s->psd_f[k - 1]);

			return s->psd_d[k - 1] + t * (s->psd_d[k] - s->psd_d[k - 1]);
		}
	return s->psd_d[s->psd_n - 1];
}

double
dem_sizes_draw(const struct dem_sizes *s, uint64_t *state)
{
	if (!s->psd_d)
		return s->d_min + (s->d_max - s->d_min) * uniform(state);
	for (;;) {
		/* by mass from the PSD; by number: keep with weight (d0/d)^3 */
		double d = psd_inverse(s, uniform(state)), q = s->psd_d[0] / d;

		if (uniform(state) < q * q * q)
			return d;
	}
}

long
dem_pack_place(struct dem *d, struct dem_pack_spec *s, char *err, size_t errlen)
{
	double L[3], V = 1.0, vol = 0.0, dmax = 0.0, a, jit;
	uint64_t st = s->seed;
	size_t n0 = d->n, nsite;
	long N = 0;
	int nc[3];
	uint32_t *site;
	int rc;

	if ((rc = dem_sizes_check(&s->sizes, err, errlen)) < 0)
		return rc;
	if (!(s->phi > 0.0 && s->phi <= 0.7)) {
		snprintf(err, errlen, "dem: pack solid fraction %.4g: expected (0, 0.7]", s->phi);
		return FR_EINVAL;
	}
	for (int k = 0; k < 3; k++) {
		L[k] = s->hi[k] - s->lo[k];
		if (!(L[k] > 0.0)) {
			snprintf(err, errlen, "dem: pack region %c length %.4g m: expected > 0",
				 'x' + k, L[k]);
			return FR_EINVAL;
		}
		V *= L[k];
	}
	/* draw diameters into r[] until the target volume is reached */
	while (vol < s->phi * V) {
		double dd = dem_sizes_draw(&s->sizes, &st);

		if (n0 + (size_t)N >= d->cap) {
			snprintf(err, errlen, "dem: the pack needs more than %zu grains", d->cap);
			return FR_ERANGE;
		}
		d->r[n0 + (size_t)N] = 0.5 * dd;
		vol += M_PI / 6.0 * dd * dd * dd;
		if (dd > dmax)
			dmax = dd;
		N++;
	}
	a = cbrt(V / (double)N);
	nsite = 1;
	for (int k = 0; k < 3; k++) {
		nc[k] = (int)ceil(L[k] / a);
		nsite *= (size_t)nc[k];
	}
	double amin = fmin(L[0] / nc[0], fmin(L[1] / nc[1], L[2] / nc[2]));
	/* the largest grain must fit its site with room to jitter */
	s->shrink = fmin(DEM_PACK_SHRINK, 0.85 * amin / dmax);
	jit = 0.45 * (amin - s->shrink * dmax);
	if (s->shrink < 0.3) {
		snprintf(err, errlen, "dem: pack of solid fraction %.3g too dense for its lattice "
			 "(spacing %.4g m, diameter %.4g m)", s->phi, amin, dmax);
		return FR_ERANGE;
	}
	if (!(site = malloc(nsite * sizeof(uint32_t))))
		return FR_ENOMEM;
	for (size_t k = 0; k < nsite; k++)
		site[k] = (uint32_t)k;
	for (size_t k = nsite - 1; k > 0; k--) {   /* Fisher-Yates */
		size_t j = (size_t)(next_u64(&st) % (k + 1));
		uint32_t t = site[k];

		site[k] = site[j];
		site[j] = t;
	}
	for (long g = 0; g < N; g++) {
		size_t c = site[g];
		int ix = (int)(c % (size_t)nc[0]), iy = (int)(c / (size_t)nc[0] % (size_t)nc[1]);
		int iz = (int)(c / ((size_t)nc[0] * (size_t)nc[1]));
		double r = d->r[n0 + (size_t)g] * s->shrink, x[3], v[3] = { 0, 0, 0 };
		int idx[3] = { ix, iy, iz };

		for (int k = 0; k < 3; k++) {
			double sp = L[k] / nc[k], lo = s->lo[k] + r, hi = s->hi[k] - r;

			x[k] = s->lo[k] + (idx[k] + 0.5) * sp + jit * (2.0 * uniform(&st) - 1.0);
			if (x[k] < lo) x[k] = lo;   /* never start inside a wall */
			if (x[k] > hi) x[k] = hi;
		}
		if ((rc = dem_add(d, x, v, r)) < 0) {
			free(site);
			return rc;
		}
	}
	free(site);
	return N;
}

int
dem_pack_grow(struct dem *d, const struct dem_pack_spec *s, char *err, size_t errlen)
{
	long steps = s->grow_steps > 0 ? s->grow_steps : 3000, ng = steps / 2;
	double mu = d->p.mu, drag = d->p.drag, f = pow(1.0 / s->shrink, 1.0 / (double)ng);
	int rc = 0;

	/* half the steps growing a little every step (so no step makes large
	 * overlaps), half relaxing at full size; friction off and a drag of
	 * 1/(100 dt) so the growth's energy leaves quickly */
	d->p.mu = 0.0;
	d->p.drag = 0.01 / d->dt;
	for (long c = 0; c < ng; c++) {
		dem_scale_radii(d, f);
		if ((rc = dem_run(d, 1, err, errlen)) < 0)
			goto out;
	}
	rc = dem_run(d, steps - ng, err, errlen);
out:
	d->p.mu = mu;
	d->p.drag = drag;
	dem_rebase_energy(d);
	return rc;
}

double
dem_solid_fraction(const struct dem *d, int axis, double lo, double hi)
{
	const double *c = axis == 0 ? d->x : axis == 1 ? d->y : d->z;
	double v = 0.0, area = 1.0;

	for (int a = 0; a < 3; a++)
		if (a != axis)
			area *= d->box.hi[a] - d->box.lo[a];
	for (size_t i = 0; i < d->n; i++)
		if (c[i] >= lo && c[i] < hi)
			v += 4.0 / 3.0 * M_PI * d->r[i] * d->r[i] * d->r[i];
	return v / (area * (hi - lo));
}
