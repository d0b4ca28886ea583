/* fines_search.c -- per sub-bin candidate lists for fines.c's contact
 * search (fines_search.h has the contract and why it is exact). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "fines_search.h"
#include "err.h"

#define SUB 2                    /* sub-bins per bin and axis */

struct fsearch {
	struct fsearch_pack p;   /* the caller's arrays, borrowed */
	double   smax, allow, margin;
	size_t   nsub;           /* bins * SUB^3 */
	size_t  *start;          /* CSR over sub-bins */
	uint32_t *list;
	double  *cx, *cy, *cz;   /* the centres, SoA */
};

/* The bins of axis a round bin b, as fines.c's axis_bins gives them for a
 * point in b (span 1), in the same order. */
static int
axis_list(const struct fsearch_pack *p, int a, int b, int *out)
{
	int nb = p->nb[a], k = 0;
	if (3 >= nb) {
		for (int i = 0; i < nb; i++)
			out[k++] = i;
		return k;
	}
	for (int o = -1; o <= 1; o++) {
		int bi = b + o;
		if (p->pper[a])
			bi = (bi + nb) % nb;
		else if (bi < 0 || bi >= nb)
			continue;
		out[k++] = bi;
	}
	return k;
}

/* Distance on axis a from coordinate c to sub-bin (b, sub)'s interval,
 * nearest image on a periodic axis; the outer halves of the end bins of a
 * bounded axis reach to infinity (a point outside the box is searched
 * from the end bin). */
static double
axis_dist(const struct fsearch_pack *p, int a, int b, int sub, double c)
{
	double bh = p->bh[a];
	double lo = p->lo[a] + ((double)b + 0.5 * sub) * bh, hi = lo + 0.5 * bh;
	if (!p->pper[a]) {
		if (b == 0 && sub == 0)
			lo = -INFINITY;
		if (b == p->nb[a] - 1 && sub == SUB - 1)
			hi = INFINITY;
		return c < lo ? lo - c : c > hi ? c - hi : 0.0;
	}
	double best = INFINITY;
	for (int k = -1; k <= 1; k++) {
		double y = c + k * p->L[a];
		double d = y < lo ? lo - y : y > hi ? y - hi : 0.0;
		best = d < best ? d : best;     /* (no libm call in the build's loop) */
	}
	return best;
}

static double
max_coat(const double *coat, size_t nc)
{
	double m = 0.0;
	for (size_t c = 0; c < nc; c++)
		m = fmax(m, coat[c]);
	return m;
}

struct fsearch *
fsearch_new(const struct fsearch_pack *pk, double smax, double coat_allow, char *err,
	    size_t errlen)
{
	struct fsearch *s = calloc(1, sizeof *s);
	size_t nbins = (size_t)pk->nb[0] * (size_t)pk->nb[1] * (size_t)pk->nb[2];
	size_t ng = pk->ng, cap, n = 0, gcap = 0;
	uint32_t *gat = NULL;      /* one bin's gather, and its sub-bin bits */
	uint8_t *msk = NULL;

	if (!s)
		goto nomem;
	s->p = *pk;
	s->smax = smax;
	s->allow = coat_allow;
	s->margin = 1e-6 * fmin(pk->bh[0], fmin(pk->bh[1], pk->bh[2]));
	s->nsub = nbins * SUB * SUB * SUB;
	s->start = calloc(s->nsub + 1, sizeof *s->start);
	s->cx = malloc((ng ? ng : 1) * sizeof *s->cx);
	s->cy = malloc((ng ? ng : 1) * sizeof *s->cy);
	s->cz = malloc((ng ? ng : 1) * sizeof *s->cz);
	cap = 8 * (ng ? ng : 1);
	s->list = malloc(cap * sizeof *s->list);
	if (!s->start || !s->cx || !s->cy || !s->cz || !s->list || ng > UINT32_MAX)
		goto nomem;
	for (size_t g = 0; g < ng; g++) {
		s->cx[g] = pk->gc[3 * g];
		s->cy[g] = pk->gc[3 * g + 1];
		s->cz[g] = pk->gc[3 * g + 2];
	}
	for (int bz = 0; bz < pk->nb[2]; bz++)
	for (int by = 0; by < pk->nb[1]; by++)
	for (int bx = 0; bx < pk->nb[0]; bx++) {
		int ib[3][3], nl[3];
		nl[0] = axis_list(pk, 0, bx, ib[0]);
		nl[1] = axis_list(pk, 1, by, ib[1]);
		nl[2] = axis_list(pk, 2, bz, ib[2]);
		size_t b = (size_t)bx + (size_t)pk->nb[0] * ((size_t)by + (size_t)pk->nb[1] * (size_t)bz);
		/* which sub-bins each grain of the gather reaches: a bit each */
		size_t ng_b = 0;
		for (int o = 0; o < nl[0] * nl[1] * nl[2]; o++) {
			size_t bb = (size_t)ib[0][o % nl[0]] + (size_t)pk->nb[0] *
				((size_t)ib[1][(o / nl[0]) % nl[1]] +
				 (size_t)pk->nb[1] * (size_t)ib[2][o / (nl[0] * nl[1])]);
			for (size_t k = pk->bstart[bb]; k < pk->bstart[bb + 1]; k++) {
				size_t g = pk->blist[k];
				double d[3][SUB];
				unsigned m = 0;
				double reach = pk->gr[g] + coat_allow + pk->half_df + smax + s->margin;
				const double c3[3] = { s->cx[g], s->cy[g], s->cz[g] };
				const int b3[3] = { bx, by, bz };
				int far = 0;
				/* an axis on which it is out of reach of both halves
				 * leaves it out of every sub-bin */
				for (int a = 0; a < 3 && !far; a++) {
					for (int h = 0; h < SUB; h++)
						d[a][h] = axis_dist(pk, a, b3[a], h, c3[a]);
					far = d[a][0] > reach && d[a][1] > reach;
				}
				if (far)
					continue;
				for (int sb = 0; sb < SUB * SUB * SUB; sb++) {
					double dx = d[0][sb % SUB], dy = d[1][(sb / SUB) % SUB],
					       dz = d[2][sb / (SUB * SUB)];
					if (dx * dx + dy * dy + dz * dz <= reach * reach)
						m |= 1u << sb;
				}
				if (ng_b == gcap) {
					size_t nc2 = gcap ? 2 * gcap : 256;
					uint32_t *gg = realloc(gat, nc2 * sizeof *gg);
					uint8_t *mm = realloc(msk, nc2 * sizeof *mm);
					if (gg) gat = gg;
					if (mm) msk = mm;
					if (!gg || !mm)
						goto nomem;
					gcap = nc2;
				}
				gat[ng_b] = (uint32_t)g;
				msk[ng_b++] = (uint8_t)m;
			}
		}
		for (int sb = 0; sb < SUB * SUB * SUB; sb++) {
			size_t si = b * SUB * SUB * SUB + (size_t)sb;
			for (size_t i = 0; i < ng_b; i++) {
				if (!(msk[i] >> sb & 1u))
					continue;
				if (n == cap) {
					uint32_t *nl2 = realloc(s->list, 2 * cap * sizeof *nl2);
					if (!nl2)
						goto nomem;
					s->list = nl2;
					cap *= 2;
				}
				s->list[n++] = gat[i];
			}
			s->start[si + 1] = n;
		}
	}
	free(gat);
	free(msk);
	return s;
nomem:
	free(gat);
	free(msk);
	fsearch_free(s);
	if (err && errlen)
		snprintf(err, errlen, "fines: no memory for the contact lists of %g grains",
			 (double)ng);
	return NULL;
}

void
fsearch_free(struct fsearch *s)
{
	if (!s)
		return;
	free(s->start); free(s->list); free(s->cx); free(s->cy); free(s->cz);
	free(s);
}

int
fsearch_covers(const struct fsearch *s, const double *coat, size_t nc)
{
	return max_coat(coat, nc) <= s->allow;
}

double fsearch_coat_allow(const struct fsearch *s) { return s->allow; }

size_t fsearch_entries(const struct fsearch *s) { return s->start[s->nsub]; }

/* The sub-bin of x: its bin as fines.c's axis_bins finds it, and which half
 * of that bin on each axis. */
static int
sub_of(const struct fsearch *s, const double x[3], size_t *out)
{
	size_t b = 0, mul = 1;
	int sb = 0, smul = 1;
	for (int a = 0; a < 3; a++) {
		int nb = s->p.nb[a], bi, h;
		double r = (x[a] - s->p.lo[a]) / s->p.bh[a];
		if (!isfinite(r))
			return -1;
		double f = floor(r);
		if (s->p.pper[a]) {
			bi = (int)(f - nb * floor(f / nb));
			h = r - f >= 0.5;
		} else if (f < 0) {
			bi = 0; h = 0;
		} else if (f >= nb) {
			bi = nb - 1; h = SUB - 1;
		} else {
			bi = (int)f;
			h = r - f >= 0.5;
		}
		b += mul * (size_t)bi;
		mul *= (size_t)nb;
		sb += smul * h;
		smul *= SUB;
	}
	*out = b * SUB * SUB * SUB + (size_t)sb;
	return 0;
}

long
fsearch_first_hit(const struct fsearch *s, const double x[3], const double sv[3],
		  const long *gs, int k, double *th)
{
	double ss = sv[0] * sv[0] + sv[1] * sv[1] + sv[2] * sv[2], best = 2.0;
	long hit = -1;
	size_t si;

	if (!(ss <= s->smax * s->smax) || sub_of(s, x, &si))
		return FSEARCH_NA;
	const double Lx = s->p.L[0], Ly = s->p.L[1], Lz = s->p.L[2];
	const double hx = 0.49 * Lx, hy = 0.49 * Ly, hz = 0.49 * Lz;
	const int px = s->p.pper[0], py = s->p.pper[1], pz = s->p.pper[2];
	for (size_t e = s->start[si]; e < s->start[si + 1]; e++) {
		uint32_t g = s->list[e];
		int skip = 0;
		for (int i = 0; i < k; i++)
			skip |= gs[i] == (long)g;
		if (skip)
			continue;
		/* d = c_g - x, nearest image: fines.c's rel(), where |d| < 0.49 L
		 * leaves d as it is (nearbyint would give 0) */
		double d0 = s->cx[g] - x[0], d1 = s->cy[g] - x[1], d2 = s->cz[g] - x[2];
		if (px && !(fabs(d0) < hx))
			d0 -= Lx * nearbyint(d0 / Lx);
		if (py && !(fabs(d1) < hy))
			d1 -= Ly * nearbyint(d1 / Ly);
		if (pz && !(fabs(d2) < hz))
			d2 -= Lz * nearbyint(d2 / Lz);
		double bq = sv[0] * d0 + sv[1] * d1 + sv[2] * d2;
		if (bq <= 0)
			continue;                 /* moving away from it */
		double R = s->p.gr[g] + s->p.coat[s->p.gcell[g]] + s->p.half_df, t;
		double cq = (d0 * d0 + d1 * d1 + d2 * d2) - R * R;
		if (!fsearch_seg_t(bq, cq, ss, &t))
			continue;
		if (t < best) {
			best = t;
			hit = (long)g;
		}
	}
	*th = best;
	return hit;
}

