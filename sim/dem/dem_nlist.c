/* dem_nlist.c -- cell bins, the Morton re-sort and the half Verlet list.
 *
 * A rebuild wraps the periodic axes, ranks every grain's cell along a
 * Morton curve, counting-sorts the grains by that rank (stable, so the
 * order is a function of the state alone), permutes every per-grain array,
 * then lists each pair closer than ri + rj + skin once (j > i).  Tangential
 * histories are looked up in the previous list by original grain index and
 * flipped when the pair's orientation changed. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "dem_impl.h"
#include "err.h"

static uint32_t
spread3(uint32_t v)
{
	v &= 0x3ff;
	v = (v | (v << 16)) & 0x030000ff;
	v = (v | (v << 8)) & 0x0300f00f;
	v = (v | (v << 4)) & 0x030c30c3;
	v = (v | (v << 2)) & 0x09249249;
	return v;
}

/* Morton code in the high half, cell index in the low: sorting these
 * needs no global state (two packs may be built in two threads). */
static int
cmp_u64(const void *a, const void *b)
{
	uint64_t ka = *(const uint64_t *)a, kb = *(const uint64_t *)b;

	return (ka > kb) - (ka < kb);
}

static void
bins_free(struct dem_pairs *pl)
{
	free(pl->rank_of);
	free(pl->cell_at);
	free(pl->cstart);
	free(pl->cfill);
	pl->rank_of = pl->cell_at = NULL;
	pl->cstart = pl->cfill = NULL;
}

/* Cells at least as wide as the largest cutoff, ranked along the Morton
 * curve.  Also called when radii grow past the cell width. */
static int
bins_init(struct dem *d, char *err, size_t errlen)
{
	struct dem_pairs *pl = d->pl;
	double cut = 2.0 * d->rmax + d->skin;
	size_t ncell;
	uint64_t *key;

	bins_free(pl);
again:
	ncell = 1;
	for (int a = 0; a < 3; a++) {
		double L = d->box.hi[a] - d->box.lo[a];
		int nc = (int)floor(L / cut);

		if (nc < 1)
			nc = 1;
		if (nc > 1024)
			nc = 1024;
		if (d->box.periodic[a] && nc < 3) {
			if (err)
				snprintf(err, errlen, "dem: periodic axis %c is %.4g m long, "
					 "expected at least 3 cutoffs (%.4g m)", 'x' + a, L, 3 * cut);
			return FR_EINVAL;
		}
		pl->nc[a] = nc;
		pl->cs[a] = L / nc;
		ncell *= (size_t)nc;
	}
	/* a few grains in a large box: wider cells, not millions of empty ones */
	if (ncell > 4 * d->cap + 512) {
		cut *= 1.25;
		goto again;
	}
	pl->ncell = ncell;
	pl->rank_of = malloc(ncell * sizeof(uint32_t));
	pl->cell_at = malloc(ncell * sizeof(uint32_t));
	pl->cstart = calloc(ncell + 1, sizeof(size_t));
	pl->cfill = calloc(ncell + 1, sizeof(size_t));
	key = malloc(ncell * sizeof(uint64_t));
	if (!pl->rank_of || !pl->cell_at || !pl->cstart || !pl->cfill || !key) {
		free(key);
		bins_free(pl);
		return FR_ENOMEM;
	}
	for (size_t c = 0; c < ncell; c++) {
		uint32_t cx = (uint32_t)(c % (size_t)pl->nc[0]);
		uint32_t cy = (uint32_t)(c / (size_t)pl->nc[0] % (size_t)pl->nc[1]);
		uint32_t cz = (uint32_t)(c / ((size_t)pl->nc[0] * (size_t)pl->nc[1]));

		key[c] = (uint64_t)(spread3(cx) | spread3(cy) << 1 | spread3(cz) << 2) << 32 | c;
	}
	qsort(key, ncell, sizeof(uint64_t), cmp_u64);
	for (size_t k = 0; k < ncell; k++) {
		pl->cell_at[k] = (uint32_t)(key[k] & 0xffffffffu);
		pl->rank_of[pl->cell_at[k]] = (uint32_t)k;
	}
	free(key);
	d->n_alloc++;
	return 0;
}

static int
pairs_alloc(struct dem_pairs *pl, size_t cap)
{
	uint32_t *j = realloc(pl->j, cap * sizeof(uint32_t));

	if (j)
		pl->j = j;
	double *a = realloc(pl->sx, cap * sizeof(double));
	if (a)
		pl->sx = a;
	double *b = realloc(pl->sy, cap * sizeof(double));
	if (b)
		pl->sy = b;
	double *c = realloc(pl->sz, cap * sizeof(double));
	if (c)
		pl->sz = c;
	if (!j || !a || !b || !c)
		return FR_ENOMEM;
	pl->cap = cap;
	return 0;
}

int
dem_nlist_init(struct dem *d, char *err, size_t errlen)
{
	struct dem_pairs *pl = calloc(1, sizeof(*pl));
	size_t n = d->cap;
	int rc;

	if (!pl)
		return FR_ENOMEM;
	d->pl = pl;
	if ((rc = bins_init(d, err, errlen)) < 0)
		return rc;
	pl->row = calloc(n + 1, sizeof(size_t));
	pl->orow = calloc(n + 1, sizeof(size_t));
	pl->cell = malloc(n * sizeof(uint32_t) + 1);
	pl->perm = malloc(n * sizeof(uint32_t) + 1);
	pl->inv = malloc(n * sizeof(uint32_t) + 1);
	pl->utmp = malloc(n * sizeof(uint32_t) + 1);
	pl->tmp = malloc(3 * n * DEM_MAX_WALLS * sizeof(double) + 8);
	if (!pl->row || !pl->orow || !pl->cell || !pl->perm || !pl->inv || !pl->utmp
	    || !pl->tmp)
		return FR_ENOMEM;
	/* a dense pack lists about 7 partners per grain with a 0.3 r skin:
	 * start at 12 so that the step loop never grows it in practice */
	if ((rc = pairs_alloc(pl, 12 * n + 64)) < 0)
		return rc;
	struct dem_pairs o = { 0 };
	if ((rc = pairs_alloc(&o, 12 * n + 64)) < 0) {
		free(o.j); free(o.sx); free(o.sy); free(o.sz);
		return rc;
	}
	pl->oj = o.j; pl->osx = o.sx; pl->osy = o.sy; pl->osz = o.sz;
	pl->ocap = o.cap;
	for (int w = 0; w < d->nwall; w++)
		if (!(pl->wc[w] = malloc(n * sizeof(uint32_t) + 4)))
			return FR_ENOMEM;
	if (d->threads > 1
	    && (!(pl->halo = malloc((size_t)(d->threads - 1) * n * sizeof(uint32_t) + 4))
		|| !(pl->hmark = calloc(n + 1, sizeof(uint32_t)))))
		return FR_ENOMEM;
	pl->dirty = 1;
	return 0;
}

void
dem_nlist_free(struct dem_pairs *pl)
{
	if (!pl)
		return;
	bins_free(pl);
	free(pl->row); free(pl->j); free(pl->sx); free(pl->sy); free(pl->sz);
	free(pl->orow); free(pl->oj); free(pl->osx); free(pl->osy); free(pl->osz);
	for (int w = 0; w < DEM_MAX_WALLS; w++)
		free(pl->wc[w]);
	free(pl->cell); free(pl->perm); free(pl->inv); free(pl->utmp); free(pl->tmp);
	free(pl->halo); free(pl->hmark);
	free(pl);
}

/* The allowance left of half the skin: radius growth and wall moves use
 * it up as grain motion would. */
static double
allowance(const struct dem *d)
{
	double lim = 0.5 * d->skin - d->grow;

	for (int w = 0; w < d->nwall; w++)
		lim -= fabs(d->wall[w].off - d->pl->woff0[w]);
	return lim;
}

int
dem_nlist_needed_after(const struct dem *d, double mx2)
{
	double lim = allowance(d);

	return d->pl->dirty || lim <= 0.0 || mx2 > lim * lim;
}

int
dem_nlist_needed(const struct dem *d)
{
	double mx = 0.0;

	for (size_t i = 0; i < d->n; i++) {
		double dx = d->x[i] - d->x0[i], dy = d->y[i] - d->y0[i], dz = d->z[i] - d->z0[i];
		double s = dx * dx + dy * dy + dz * dz;

		if (s > mx)
			mx = s;
	}
	return dem_nlist_needed_after(d, mx);
}

static void
permute_d(double *a, const uint32_t *perm, size_t n, double *tmp)
{
	for (size_t k = 0; k < n; k++)
		tmp[k] = a[perm[k]];
	memcpy(a, tmp, n * sizeof(double));
}

static int
cell_of(const struct dem *d, double v, int a)
{
	const struct dem_pairs *pl = d->pl;
	int c = (int)floor((v - d->box.lo[a]) / pl->cs[a]);

	if (c < 0)
		c = 0;
	if (c >= pl->nc[a])
		c = pl->nc[a] - 1;
	return c;
}

static void
wrap_and_sort(struct dem *d)
{
	struct dem_pairs *pl = d->pl;
	const size_t n = d->n;
	double *pos[3] = { d->x, d->y, d->z };
	double *arr[] = { d->x, d->y, d->z, d->vx, d->vy, d->vz, d->wx, d->wy, d->wz,
			  d->r, d->m, d->inv_m, d->inv_i };

	for (int a = 0; a < 3; a++) {
		if (!d->box.periodic[a])
			continue;
		double lo = d->box.lo[a], L = d->box.hi[a] - lo;

		for (size_t i = 0; i < n; i++) {
			double v = pos[a][i];

			if (v < lo || v >= lo + L) {
				v -= L * floor((v - lo) / L);
				if (v >= lo + L)   /* rounding at the top edge */
					v = lo;
				pos[a][i] = v;
			}
		}
	}
	memset(pl->cstart, 0, (pl->ncell + 1) * sizeof(size_t));
	for (size_t i = 0; i < n; i++) {
		size_t c = (size_t)cell_of(d, d->x[i], 0)
			+ (size_t)pl->nc[0] * ((size_t)cell_of(d, d->y[i], 1)
			+ (size_t)pl->nc[1] * (size_t)cell_of(d, d->z[i], 2));

		pl->cell[i] = pl->rank_of[c];
		pl->cstart[pl->cell[i] + 1]++;
	}
	for (size_t c = 0; c < pl->ncell; c++)
		pl->cstart[c + 1] += pl->cstart[c];
	/* stable counting sort: fill positions in ascending old index */
	memcpy(pl->cfill, pl->cstart, pl->ncell * sizeof(size_t));
	for (size_t i = 0; i < n; i++)
		pl->perm[pl->cfill[pl->cell[i]]++] = (uint32_t)i;
	for (size_t k = 0; k < n; k++)
		pl->inv[pl->perm[k]] = (uint32_t)k;
	for (size_t a = 0; a < sizeof(arr) / sizeof(arr[0]); a++)
		permute_d(arr[a], pl->perm, n, pl->tmp);
	for (size_t k = 0; k < n; k++)
		pl->utmp[k] = d->id[pl->perm[k]];
	memcpy(d->id, pl->utmp, n * sizeof(uint32_t));
	for (size_t k = 0; k < n; k++)
		pl->utmp[k] = pl->cell[pl->perm[k]];
	memcpy(pl->cell, pl->utmp, n * sizeof(uint32_t));
	if (d->nwall > 0) {
		size_t w3 = 3 * (size_t)d->nwall;

		for (size_t k = 0; k < n; k++)
			memcpy(pl->tmp + k * w3, d->wsh + pl->perm[k] * w3, w3 * sizeof(double));
		memcpy(d->wsh, pl->tmp, n * w3 * sizeof(double));
		for (size_t k = 0; k < n; k++)
			memcpy(pl->tmp + k * (size_t)d->nwall, d->wemb + pl->perm[k] * (size_t)d->nwall,
			       (size_t)d->nwall * sizeof(double));
		memcpy(d->wemb, pl->tmp, n * (size_t)d->nwall * sizeof(double));
	}
	memcpy(d->x0, d->x, n * sizeof(double));
	memcpy(d->y0, d->y, n * sizeof(double));
	memcpy(d->z0, d->z, n * sizeof(double));
}

static void
swap_lists(struct dem_pairs *pl)
{
	size_t *r = pl->row; pl->row = pl->orow; pl->orow = r;
	uint32_t *j = pl->j; pl->j = pl->oj; pl->oj = j;
	double *a = pl->sx; pl->sx = pl->osx; pl->osx = a;
	a = pl->sy; pl->sy = pl->osy; pl->osy = a;
	a = pl->sz; pl->sz = pl->osz; pl->osz = a;
	size_t c = pl->cap; pl->cap = pl->ocap; pl->ocap = c;
	pl->onpair = pl->npair;
}

/* The partners of grain i (j > i) appended at pl->npair. */
static int
list_row(struct dem *d, size_t i)
{
	struct dem_pairs *pl = d->pl;
	uint32_t cidx = pl->cell_at[pl->cell[i]];
	int c[3] = { (int)(cidx % (uint32_t)pl->nc[0]),
		     (int)(cidx / (uint32_t)pl->nc[0] % (uint32_t)pl->nc[1]),
		     (int)(cidx / ((uint32_t)pl->nc[0] * (uint32_t)pl->nc[1])) };

	for (int oz = -1; oz <= 1; oz++)
	for (int oy = -1; oy <= 1; oy++)
	for (int ox = -1; ox <= 1; ox++) {
		int q[3] = { c[0] + ox, c[1] + oy, c[2] + oz }, skip = 0;
		int o[3] = { ox, oy, oz };

		for (int a = 0; a < 3; a++) {
			if (pl->nc[a] == 1 && o[a] != 0)
				skip = 1;
			else if (pl->nc[a] == 2 && o[a] == (c[a] == 0 ? -1 : 1))
				skip = 1;   /* the only other cell is reached by the other offset */
			else if (q[a] < 0 || q[a] >= pl->nc[a]) {
				if (!d->box.periodic[a])
					skip = 1;
				else
					q[a] = (q[a] + pl->nc[a]) % pl->nc[a];
			}
		}
		if (skip)
			continue;
		uint32_t rank = pl->rank_of[(size_t)q[0] + (size_t)pl->nc[0]
					    * ((size_t)q[1] + (size_t)pl->nc[1] * (size_t)q[2])];

		for (size_t jj = pl->cstart[rank]; jj < pl->cstart[rank + 1]; jj++) {
			if (jj <= i)
				continue;
			double dx = dem_sep(d, 0, d->x[i] - d->x[jj]);
			double dy = dem_sep(d, 1, d->y[i] - d->y[jj]);
			double dz = dem_sep(d, 2, d->z[i] - d->z[jj]);
			double cut = d->r[i] + d->r[jj] + d->skin;

			if (dx * dx + dy * dy + dz * dz >= cut * cut)
				continue;
			if (pl->npair == pl->cap) {
				if (pairs_alloc(pl, 2 * pl->cap) < 0)
					return FR_ENOMEM;
				d->n_alloc++;
			}
			pl->j[pl->npair++] = (uint32_t)jj;
		}
	}
	return 0;
}

/* History of the new pair k = (i, j) from the previous list. */
static void
carry(struct dem_pairs *pl, size_t i, size_t k)
{
	uint32_t oi = pl->perm[i], oj = pl->perm[pl->j[k]];
	uint32_t a = oi < oj ? oi : oj, b = oi < oj ? oj : oi;
	double sg = oi == a ? 1.0 : -1.0;

	pl->sx[k] = pl->sy[k] = pl->sz[k] = 0.0;
	for (size_t kk = pl->orow[a]; kk < pl->orow[a + 1]; kk++)
		if (pl->oj[kk] == b) {
			pl->sx[k] = sg * pl->osx[kk];
			pl->sy[k] = sg * pl->osy[kk];
			pl->sz[k] = sg * pl->osz[kk];
			return;
		}
}

/* The cost of row i in the force pass, in units of about 60 instructions
 * (measured with callgrind on the settled bench pack: about 180 a grain
 * for its kick, clearing and walls, 60 a listed pair, 160 more a touching
 * one). */
static size_t
row_cost(const struct dem *d, size_t i)
{
	const struct dem_pairs *pl = d->pl;
	size_t c = 3;

	for (size_t k = pl->row[i]; k < pl->row[i + 1]; k++) {
		const size_t j = pl->j[k];
		const double dx = dem_sep(d, 0, d->x[i] - d->x[j]);
		const double dy = dem_sep(d, 1, d->y[i] - d->y[j]);
		const double dz = dem_sep(d, 2, d->z[i] - d->z[j]);
		const double rs = d->r[i] + d->r[j];

		c += dx * dx + dy * dy + dz * dz < rs * rs ? 4 : 1;
	}
	return c;
}

/* The thread blocks and their cross-block partners (dem_impl.h): blocks
 * cut at equal shares of the rows' cost, then each thread's partners beyond
 * its block marked and collected in ascending order.  O(pairs + threads n),
 * a function of the state alone. */
static void
halo_build(struct dem *d)
{
	struct dem_pairs *pl = d->pl;
	const int T = d->threads;
	const size_t n = d->n;
	size_t h = 0, tot = 0, acc = 0, i = 0;

	pl->hthreads = T;
	pl->blk[0] = 0;
	pl->blk[T] = n;
	if (T > 1) {
		for (size_t r = 0; r < n; r++)
			tot += row_cost(d, r);
		for (int t = 1; t < T; t++) {
			const size_t want = tot / (size_t)T * (size_t)t;

			while (i < n && acc < want)
				acc += row_cost(d, i++);
			pl->blk[t] = i;
		}
	}
	pl->hrow[0] = 0;
	for (int t = 0; t < T; t++) {
		const size_t lo = pl->blk[t], hi = pl->blk[t + 1];

		if (t < T - 1) {
			const uint32_t stamp = (uint32_t)t + 1;

			for (size_t r = lo; r < hi; r++)
				for (size_t k = pl->row[r]; k < pl->row[r + 1]; k++)
					if (pl->j[k] >= hi)
						pl->hmark[pl->j[k]] = stamp;
			for (size_t j = hi; j < n; j++)
				if (pl->hmark[j] == stamp) {
					pl->halo[h++] = (uint32_t)j;
					pl->hmark[j] = 0;
				}
		}
		pl->hrow[t + 1] = h;
	}
}

int
dem_nlist_build(struct dem *d)
{
	struct dem_pairs *pl = d->pl;
	int rc;

	for (int a = 0; a < 3; a++)
		if (pl->nc[a] > 1 && 2.0 * d->rmax + d->skin > pl->cs[a]) {
			if ((rc = bins_init(d, NULL, 0)) < 0)
				return rc;
			break;
		}
	/* the old list, in the old order, is what carry() reads */
	swap_lists(pl);
	if (pl->cap < pl->ocap && (rc = pairs_alloc(pl, pl->ocap)) < 0)
		return rc;
	wrap_and_sort(d);
	pl->npair = 0;
	for (size_t i = 0; i < d->n; i++) {
		pl->row[i] = pl->npair;
		if ((rc = list_row(d, i)) < 0)
			return rc;
	}
	pl->row[d->n] = pl->npair;
	for (int w = 0; w < d->nwall; w++) {
		const struct dem_wall *W = &d->wall[w];

		pl->nwc[w] = 0;
		pl->woff0[w] = W->off;
		for (size_t i = 0; i < d->n; i++) {
			double s = W->n[0] * d->x[i] + W->n[1] * d->y[i] + W->n[2] * d->z[i] - W->off;

			if (s < d->r[i] + d->skin)
				pl->wc[w][pl->nwc[w]++] = (uint32_t)i;
			else {
				double *h = &d->wsh[(i * (size_t)d->nwall + (size_t)w) * 3];

				h[0] = h[1] = h[2] = 0.0;
			}
		}
	}
	for (size_t i = 0; i < d->n; i++)
		for (size_t k = pl->row[i]; k < pl->row[i + 1]; k++)
			carry(pl, i, k);
	halo_build(d);
	pl->dirty = 0;
	d->grow = 0.0;
	d->n_rebuild++;
	return 0;
}
