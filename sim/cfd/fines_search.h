/* fines_search.h -- the contact search of fines.c, precomputed per bin.
 *
 * Internal to sim/cfd (fines.c is its only user).  fines.c bins the frozen
 * pack in cubic bins of side at least 2 r_max + d_f + max_move and tests a
 * parcel's segment against every grain of the 27 bins round its start, in
 * a fixed order (bins x fastest, then y, z; grains of a bin in index
 * order).  Most of those grains are out of reach of a short segment, and
 * gathering them again at each sub-step was most of a run's time.
 *
 * This module splits every bin in 2 x 2 x 2 sub-bins and keeps, per
 * sub-bin, the grains of that 27-bin gather whose contact sphere a
 * segment of length <= smax starting anywhere in the sub-bin can touch
 * (centre within r_g + coat_allow + d_f / 2 + smax of the sub-bin, nearest
 * periodic image, with a margin far above rounding).  The kept grains are
 * a subsequence of the gather, in the gather's order, so the first hit
 * (ties to the first in that order) is the same grain at the same
 * fraction, bit for bit, as the full gather's.  Centres are stored in
 * three flat arrays (SoA) for the test's loop.
 *
 * Validity.  The lists hold while every cell's deposit thickness is at
 * most coat_allow and the segment is at most smax long: fsearch_first_hit
 * returns FSEARCH_NA when |s| > smax (the caller falls back to the full
 * gather), fsearch_covers() tells when the coats outgrew the lists (the
 * caller rebuilds with a larger allowance).
 *
 * Errors: fsearch_new returns NULL (with err set) on no memory.  No global
 * state; the handle is read-only in queries.
 */
#ifndef FINES_SEARCH_H
#define FINES_SEARCH_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>

#define FSEARCH_NA (-2L)

struct fsearch;

/* The pack as fines.c holds it: ng centres gc (interleaved, wrapped into the
 * box on periodic axes), radii gr, the cell of each grain gcell, and its
 * bins (nb, bh, CSR bstart/blist).  half_df = d_f / 2. */
struct fsearch_pack {
	size_t        ng;
	const double *gc, *gr;
	const size_t *gcell;
	const double *coat;          /* per cell, read at query time */
	int           nb[3];
	double        bh[3], lo[3], L[3];
	int           pper[3];
	const size_t *bstart, *blist;
	double        half_df;
};

struct fsearch *fsearch_new(const struct fsearch_pack *pk, double smax, double coat_allow,
			    char *err, size_t errlen);
void fsearch_free(struct fsearch *s);

/* 1 when the lists hold for the coats of nc cells, else 0. */
int fsearch_covers(const struct fsearch *s, const double *coat, size_t nc);
double fsearch_coat_allow(const struct fsearch *s);

/* The first contact sphere hit by x + t s, t in [0, 1], skipping the k
 * grains of gs: the grain (th its t), -1 none (th 2), or FSEARCH_NA when
 * |s| > smax.  Same answer as fines.c's full gather. */
long fsearch_first_hit(const struct fsearch *s, const double x[3], const double sv[3],
		       const long *gs, int k, double *th);

/* Where the segment x + t s (t in [0, 1], ss = |s|^2) first meets a sphere
 * that it is moving into (bq = s . d > 0, d the centre less x; cq = |d|^2
 * - R^2): 1 with *t (0 when x is already inside), 0 when it misses within
 * the segment.  The one root both searches use, so they agree bit for
 * bit. */
static inline int
fsearch_seg_t(double bq, double cq, double ss, double *t)
{
	double disc;

	if (cq <= 0) {
		*t = 0.0;
		return 1;
	}
	disc = bq * bq - ss * cq;
	if (disc < 0)
		return 0;
	*t = (bq - sqrt(disc)) / ss;
	return *t <= 1.0;
}

/* Entries over all sub-bins (a size for the benchmark's report). */
size_t fsearch_entries(const struct fsearch *s);

#endif
