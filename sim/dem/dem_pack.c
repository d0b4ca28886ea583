/* dem_pack.c -- grain sizes, the jittered-lattice pack and its growth,
 * the geometric pack (collective rearrangement), and the solid fraction
 * of a band. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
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

/* --- the geometric pack (dem_pack.h: dem_packing_make) ------------------ */

#define GROW_SWEEPS 20     /* sweeps over which the radii grow to full size */
/* Each sweep moves the grains by 1.9 times the Jacobi push: over-relaxed,
 * as in SOR (dem_pack.h gives the measurement). */
#define RELAX       1.9
#define PHI_START   0.35   /* the solid fraction the grains start at */

struct grid {
	int      nc[3], per[3];
	double   lo[3], L[3], cs[3];
	size_t   ncell;
	size_t  *start;        /* ncell + 1: grains of cell c are order[start[c]..] */
	size_t  *fill;         /* ncell, scratch */
	uint32_t *order;       /* n */
	uint32_t *cell;        /* n */
};

static void
grid_free(struct grid *g)
{
	free(g->start);
	free(g->fill);
	free(g->order);
	free(g->cell);
}

static int
grid_init(struct grid *g, const struct dem_packing_spec *s, double rmax, size_t n)
{
	memset(g, 0, sizeof(*g));
	g->ncell = 1;
	for (int a = 0; a < 3; a++) {
		g->lo[a] = s->lo[a];
		g->L[a] = s->hi[a] - s->lo[a];
		g->per[a] = s->periodic[a] != 0;
		g->nc[a] = (int)floor(g->L[a] / (2.0 * rmax));
		if (g->nc[a] < 1)
			g->nc[a] = 1;
		if (g->nc[a] > 1024)
			g->nc[a] = 1024;
		g->cs[a] = g->L[a] / g->nc[a];
		g->ncell *= (size_t)g->nc[a];
	}
	g->start = calloc(g->ncell + 1, sizeof(size_t));
	g->fill = calloc(g->ncell, sizeof(size_t));
	g->order = malloc(n * sizeof(uint32_t) + 4);
	g->cell = malloc(n * sizeof(uint32_t) + 4);
	if (!g->start || !g->fill || !g->order || !g->cell) {
		grid_free(g);
		return FR_ENOMEM;
	}
	return 0;
}

/* Counting sort of the grains into their cells. */
static void
grid_bin(struct grid *g, size_t n, double *const c[3])
{
	memset(g->start, 0, (g->ncell + 1) * sizeof(size_t));
	for (size_t i = 0; i < n; i++) {
		size_t cell = 0;

		for (int a = 2; a >= 0; a--) {
			int k = (int)floor((c[a][i] - g->lo[a]) / g->cs[a]);

			k = k < 0 ? 0 : k >= g->nc[a] ? g->nc[a] - 1 : k;
			cell = cell * (size_t)g->nc[a] + (size_t)k;
		}
		g->cell[i] = (uint32_t)cell;
		g->start[cell + 1]++;
	}
	for (size_t c2 = 0; c2 < g->ncell; c2++) {
		g->start[c2 + 1] += g->start[c2];
		g->fill[c2] = g->start[c2];
	}
	for (size_t i = 0; i < n; i++)
		g->order[g->fill[g->cell[i]]++] = (uint32_t)i;
}

/* Put the grains in cell order (the arrays of `arr`, and the cells), so
 * that the sweep reads neighbours from nearby memory: with the grains in
 * their drawn (random) order a sweep of 80k grains was 4x slower per grain
 * than one of 6k.  Afterwards order[] is the identity. */
static void
grid_sort(struct grid *g, size_t n, double *const *arr, int narr, double *tmp)
{
	for (int k = 0; k < narr; k++) {
		for (size_t q = 0; q < n; q++)
			tmp[q] = arr[k][g->order[q]];
		memcpy(arr[k], tmp, n * sizeof(double));
	}
	for (size_t c = 0; c < g->ncell; c++)
		for (size_t q = g->start[c]; q < g->start[c + 1]; q++)
			g->cell[q] = (uint32_t)c;
	for (size_t q = 0; q < n; q++)
		g->order[q] = (uint32_t)q;
}

/* The neighbour cells of index k on axis a (no repeats when a periodic
 * axis has fewer than 3 cells); returns their count. */
static int
near_cells(const struct grid *g, int a, int k, int out[3])
{
	int m = 0;

	for (int o = -1; o <= 1; o++) {
		int t = k + o, dup = 0;

		if (g->per[a])
			t = (t + g->nc[a]) % g->nc[a];
		else if (t < 0 || t >= g->nc[a])
			continue;
		for (int q = 0; q < m; q++)
			dup |= out[q] == t;
		if (!dup)
			out[m++] = t;
	}
	return m;
}

/* The minimum image on the periodic axes. */
static inline void
wrap_d(const struct grid *g, double *d0, double *d1, double *d2)
{
	if (g->per[0])
		*d0 = dem_min_image(*d0, g->L[0]);
	if (g->per[1])
		*d1 = dem_min_image(*d1, g->L[1]);
	if (g->per[2])
		*d2 = dem_min_image(*d2, g->L[2]);
}

/* The Verlet list of the sweeps: for each grain (after grid_sort) every
 * other within r_i + r_j + skin at full size, both ways (each grain sums
 * its own pushes, so threads write only their own grains). */
struct vlist {
	size_t *start;          /* n + 1 */
	uint32_t *j;
	size_t cap;
};

/* Count (out == NULL) or list the neighbours of grain i. */
static size_t
near_grains(const struct grid *g, size_t i, double *const c[3], const double *rf,
	    double skin, uint32_t *out)
{
	size_t cell = g->cell[i], m = 0;
	int ck[3], nb[3][3], nn[3];

	ck[0] = (int)(cell % (size_t)g->nc[0]);
	ck[1] = (int)(cell / (size_t)g->nc[0] % (size_t)g->nc[1]);
	ck[2] = (int)(cell / ((size_t)g->nc[0] * (size_t)g->nc[1]));
	for (int a = 0; a < 3; a++)
		nn[a] = near_cells(g, a, ck[a], nb[a]);
	for (int p = 0; p < nn[2]; p++)
		for (int q = 0; q < nn[1]; q++)
			for (int u = 0; u < nn[0]; u++) {
				size_t cc = (size_t)nb[0][u] + (size_t)g->nc[0]
					    * ((size_t)nb[1][q] + (size_t)g->nc[1] * (size_t)nb[2][p]);

				for (size_t k = g->start[cc]; k < g->start[cc + 1]; k++) {
					uint32_t j = g->order[k];
					double d0 = c[0][i] - c[0][j], d1 = c[1][i] - c[1][j];
					double d2 = c[2][i] - c[2][j], rs = rf[i] + rf[j] + skin;

					if (j == i)
						continue;
					wrap_d(g, &d0, &d1, &d2);
					if (d0 * d0 + d1 * d1 + d2 * d2 < rs * rs) {
						if (out)
							out[m] = j;
						m++;
					}
				}
			}
	return m;
}

static int
vlist_build(struct vlist *v, const struct grid *g, size_t n, double *const c[3],
	    const double *rf, double skin, int threads)
{
	v->start[0] = 0;
#pragma omp parallel for num_threads(threads) schedule(static) if (threads > 1)
	for (size_t i = 0; i < n; i++)
		v->start[i + 1] = near_grains(g, i, c, rf, skin, NULL);
	for (size_t i = 0; i < n; i++)
		v->start[i + 1] += v->start[i];
	if (v->start[n] > v->cap) {
		size_t cap = v->start[n] + v->start[n] / 4 + 16;
		uint32_t *t = realloc(v->j, cap * sizeof(uint32_t));

		if (!t)
			return FR_ENOMEM;
		v->j = t;
		v->cap = cap;
	}
#pragma omp parallel for num_threads(threads) schedule(static) if (threads > 1)
	for (size_t i = 0; i < n; i++)
		near_grains(g, i, c, rf, skin, v->j + v->start[i]);
	return 0;
}

/* One Jacobi sweep: every grain's push from its overlaps into dx; returns
 * the largest overlap over the smaller radius. */
static double
sweep(const struct grid *g, const struct vlist *v, size_t n, double *const c[3],
      const double *r, const double *r3, double *const dx[3], int threads)
{
	double worst = 0.0;
	const double *cx = c[0], *cy = c[1], *cz = c[2];

#pragma omp parallel for num_threads(threads) schedule(static) reduction(max:worst) if (threads > 1)
	for (size_t i = 0; i < n; i++) {
		double m0 = 0.0, m1 = 0.0, m2 = 0.0;

		for (size_t k = v->start[i]; k < v->start[i + 1]; k++) {
			uint32_t j = v->j[k];
			double d0 = cx[i] - cx[j], d1 = cy[i] - cy[j];
			double d2 = cz[i] - cz[j], rs = r[i] + r[j], s2, dist, ov, w;

			wrap_d(g, &d0, &d1, &d2);
			s2 = d0 * d0 + d1 * d1 + d2 * d2;
			if (s2 >= rs * rs)
				continue;
			dist = sqrt(s2);
			ov = rs - dist;
			if (ov / fmin(r[i], r[j]) > worst)
				worst = ov / fmin(r[i], r[j]);
			w = ov * r3[j] / (r3[i] + r3[j]);
			if (dist > 1e-9 * rs) {
				m0 += w * d0 / dist;
				m1 += w * d1 / dist;
				m2 += w * d2 / dist;
			} else {
				/* coincident centres: apart along x by identity */
				m0 += i < j ? w : -w;
			}
		}
		dx[0][i] = m0;
		dx[1][i] = m1;
		dx[2][i] = m2;
	}
	return worst;
}

void
dem_packing_free(struct dem_packing *p)
{
	if (!p)
		return;
	free(p->x);
	free(p->y);
	free(p->z);
	free(p->r);
	memset(p, 0, sizeof(*p));
}

int
dem_packing_make(const struct dem_packing_spec *s, struct dem_packing *out,
		 char *err, size_t errlen)
{
	double L[3], V = 1.0, vol = 0.0, rmax = 0.0, tol = s->tol > 0.0 ? s->tol : 0.005;
	double *rf = NULL, *r3 = NULL, *dx[3] = { NULL, NULL, NULL }, *acc = NULL, s0;
	long max_iter = s->max_iter > 0 ? s->max_iter : 4000;
	int threads = s->threads > 0 ? s->threads : 1, rc;
	uint64_t st = s->seed;
	size_t n = 0, cap = 1024;
	struct grid g;

	memset(out, 0, sizeof(*out));
	if ((rc = dem_sizes_check(&s->sizes, err, errlen)) < 0)
		return rc;
	if (!(s->phi > 0.0 && s->phi <= 0.7)) {
		snprintf(err, errlen, "dem: pack solid fraction %.4g: expected (0, 0.7]", s->phi);
		return FR_EINVAL;
	}
	if (!(tol < 1.0) || threads > 64) {
		snprintf(err, errlen, "dem: pack tolerance %.4g, threads %d: expected a tolerance "
			 "below 1 and 1..64 threads", tol, threads);
		return FR_EINVAL;
	}
	for (int k = 0; k < 3; k++) {
		L[k] = s->hi[k] - s->lo[k];
		if (!(L[k] > 0.0) || !isfinite(L[k])) {
			snprintf(err, errlen, "dem: pack region %c length %.4g m: expected > 0",
				 'x' + k, L[k]);
			return FR_EINVAL;
		}
		V *= L[k];
	}
	if (!(rf = malloc(cap * sizeof(double))))
		return FR_ENOMEM;
	while (vol < s->phi * V) {
		double dd = dem_sizes_draw(&s->sizes, &st);

		if (n == cap) {
			double *t;

			if (cap > ((size_t)1 << 31)
			    || !(t = realloc(rf, 2 * cap * sizeof(double)))) {
				free(rf);
				return FR_ENOMEM;
			}
			rf = t;
			cap *= 2;
		}
		rf[n++] = 0.5 * dd;
		vol += M_PI / 6.0 * dd * dd * dd;
		if (0.5 * dd > rmax)
			rmax = 0.5 * dd;
	}
	for (int k = 0; k < 3; k++)
		if (s->periodic[k] ? L[k] < 4.0 * rmax : L[k] <= 2.0 * rmax) {
			snprintf(err, errlen, "dem: pack region %c length %.4g m is too short for "
				 "grains of diameter %.4g m: expected more than %s diameter%s",
				 'x' + k, L[k], 2.0 * rmax, s->periodic[k] ? "2" : "1",
				 s->periodic[k] ? "s (periodic)" : "");
			free(rf);
			return FR_ERANGE;
		}
	out->n = n;
	out->x = malloc(n * sizeof(double));
	out->y = malloc(n * sizeof(double));
	out->z = malloc(n * sizeof(double));
	out->r = malloc(n * sizeof(double));
	r3 = malloc(n * sizeof(double));
	for (int a = 0; a < 3; a++)
		dx[a] = malloc(n * sizeof(double));
	if (!out->x || !out->y || !out->z || !out->r || !r3 || !dx[0] || !dx[1] || !dx[2]
	    || grid_init(&g, s, rmax, n) < 0) {
		rc = FR_ENOMEM;
		goto fail_nogrid;
	}
	double *const c[3] = { out->x, out->y, out->z };
	double *const sorted[4] = { out->x, out->y, out->z, rf };
	/* the list's skin: half the largest radius.  Measured on 6.5k grains
	 * at 0.60: 0.1, 0.25, 0.5, 1.0 rmax took 1.18, 0.99, 1.07, 0.90 CPU s
	 * (the over-relaxed moves are large, so rebuilds stay frequent) */
	const double skin = 0.5 * rmax;
	struct vlist vl = { NULL, NULL, 0 };
	int rebuild = 1;

	if (!(vl.start = malloc((n + 1) * sizeof(size_t))) || !(acc = malloc(3 * n * sizeof(double)))) {
		rc = FR_ENOMEM;
		goto fail;
	}

	/* uniform positions: a centre is never closer than its full radius to
	 * a bound, so the growth needs no special case there */
	for (size_t i = 0; i < n; i++)
		for (int a = 0; a < 3; a++) {
			double u = uniform(&st);

			c[a][i] = s->periodic[a] ? s->lo[a] + L[a] * u
				  : s->lo[a] + rf[i] + (L[a] - 2.0 * rf[i]) * u;
		}
	s0 = s->phi > PHI_START ? cbrt(PHI_START / s->phi) : 1.0;
	out->sweeps = 0;
	for (long it = 0;; it++) {
		double f = it >= GROW_SWEEPS ? 1.0 : pow(s0, 1.0 - (double)it / GROW_SWEEPS);
		double worst;

		if (rebuild) {
			grid_bin(&g, n, c);
			grid_sort(&g, n, sorted, 4, r3);
			if (vlist_build(&vl, &g, n, c, rf, skin, threads) < 0) {
				rc = FR_ENOMEM;
				goto fail;
			}
			memset(acc, 0, 3 * n * sizeof(double));
			rebuild = 0;
			out->rebuilds++;
		}
		for (size_t i = 0; i < n; i++) {
			out->r[i] = f == 1.0 ? rf[i] : f * rf[i];
			r3[i] = out->r[i] * out->r[i] * out->r[i];
		}
		worst = sweep(&g, &vl, n, c, out->r, r3, dx, threads);
		out->max_overlap = worst;
		if (f == 1.0 && (worst < tol || it >= max_iter))
			break;
		out->sweeps++;
		double far = 0.0;
		for (size_t i = 0; i < n; i++) {
			double m2 = 0.0;

			for (int a = 0; a < 3; a++) {
				double v = c[a][i] + RELAX * dx[a][i], moved;

				if (s->periodic[a]) {
					moved = v - c[a][i];
					v -= L[a] * floor((v - s->lo[a]) / L[a]);
					if (v >= s->hi[a])   /* floor's rounding at the top */
						v = s->lo[a];
				} else {
					double lo = s->lo[a] + rf[i], hi = s->hi[a] - rf[i];

					v = v < lo ? lo : v > hi ? hi : v;
					moved = v - c[a][i];
				}
				c[a][i] = v;
				acc[a * n + i] += moved;
				m2 += acc[a * n + i] * acc[a * n + i];
			}
			if (m2 > far)
				far = m2;
		}
		/* two grains that each moved less than skin/2 since the build
		 * cannot have come into contact unlisted */
		rebuild = 2.0 * sqrt(far) >= skin;
	}
	out->phi = vol / V;
	rc = 0;
fail:
	grid_free(&g);
	free(vl.start);
	free(vl.j);
	if (rc == 0)
		goto done;
fail_nogrid:
	dem_packing_free(out);
done:
	free(rf);
	free(r3);
	free(acc);
	for (int a = 0; a < 3; a++)
		free(dx[a]);
	return rc;
}

int
dem_packing_add(struct dem *d, const struct dem_packing *p)
{
	const double v[3] = { 0, 0, 0 };
	int rc;

	for (size_t i = 0; i < p->n; i++) {
		double x[3] = { p->x[i], p->y[i], p->z[i] };

		if ((rc = dem_add(d, x, v, p->r[i])) < 0)
			return rc;
	}
	return 0;
}
