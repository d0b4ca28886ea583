/* dem_pack.h -- grain sizes and packs made geometrically, never poured.
 *
 * Sizes: diameters uniform between two sieve openings (a mesh designation
 * such as 20/40 gives 425..850 um), or drawn from a stated particle size
 * distribution: cumulative mass fraction passing f[k] at diameter d[k]
 * (increasing, f from 0 to 1), interpolated linearly and turned from mass
 * into number by rejection with weight (d_min/d)^3.
 *
 * A pack: the region is filled with the number of grains that gives the
 * target solid fraction, on a shuffled lattice with jitter at a shrunken
 * radius (no overlaps), then the radii grow back to full size in a short
 * DEM run (friction off and a strong drag while growing, so the grains
 * find a dense random arrangement without heating; both restored after).  Seconds,
 * not the minutes of pouring under gravity.  The same seed gives the same
 * pack. */
#ifndef FR_DEM_PACK_H
#define FR_DEM_PACK_H

#include <stdint.h>
#include "dem.h"

struct dem_sizes {
	double d_min, d_max;          /* m: sieve openings (uniform), or the PSD's range */
	const double *psd_d, *psd_f;  /* NULL: uniform; else n points of the PSD */
	int psd_n;
};

/* Draw one diameter; `state` is the caller's 64-bit generator state. */
double dem_sizes_draw(const struct dem_sizes *s, uint64_t *state);

/* Check a size spec; one line into err.  0 or FR_EINVAL. */
int dem_sizes_check(const struct dem_sizes *s, char *err, size_t errlen);

struct dem_pack_spec {
	double lo[3], hi[3];          /* m: the region the grains fill */
	double phi;                   /* target solid fraction of the region, (0, 0.7] */
	struct dem_sizes sizes;
	uint64_t seed;
	long grow_steps;              /* DEM steps of the growth; 0: 3000 */
	double shrink;                /* set by dem_pack_place: the radii's start
				       * factor, at most 0.8, less when the
				       * largest grain needs it to fit */
};

/* Add the grains of a pack to d (not yet prepared); returns the count
 * added (>= 0) or a negative code.  The radii are shrunk (see above):
 * call dem_pack_grow after dem_prepare. */
long dem_pack_place(struct dem *d, struct dem_pack_spec *s, char *err, size_t errlen);

/* Grow the radii back to full size over s->grow_steps steps. */
int dem_pack_grow(struct dem *d, const struct dem_pack_spec *s, char *err, size_t errlen);

/* Solid fraction of the band lo <= coordinate `axis` < hi: the volume of
 * the grains whose centres lie in it over the band's volume (the box's
 * cross-section times hi - lo). */
double dem_solid_fraction(const struct dem *d, int axis, double lo, double hi);

/* A pack made by geometry alone, at full size, before any DEM.
 *
 * Collective rearrangement (the "force-biased" family of Jodrey-Tory and
 * Mościński-Bargieł): the grains are drawn (dem_sizes_draw) until their
 * volume is phi of the region, put at uniform random positions, at first at
 * radii shrunk to a solid fraction of 0.35, and then swept: in each sweep
 * every overlapping pair is pushed apart along its normal by its overlap
 * (each grain by the share r_other^3 / (r_i^3 + r_j^3), so the small move
 * more), all at once (Jacobi, from the positions of the last sweep), over-
 * relaxed by 1.9 (as in SOR; measured on 850 grains of 20/40 at solid
 * fraction 0.60: 156 sweeps against 3239 for the plain push; 1.95 took a
 * few fewer but sits closer to the limit 2 of over-relaxation), the centres wrapped on
 * periodic axes and kept at least r from the bounds on the others.  The
 * radii grow back to full size over the first 20 sweeps (the
 * Lubachevsky-Stillinger idea without events: the overlaps stay small
 * while the grains find room).  Sweeps go on at full size until no overlap
 * exceeds tol of the smaller radius, or max_iter.  A Verlet list (pairs
 * within r_i + r_j + skin, found on a cell grid of side at least the largest
 * diameter, the grains sorted by cell at each build) is rebuilt when some
 * grain has moved half the skin; each sweep is O(n), threaded over grains
 * with each thread writing only its own grains' moves (so the result does
 * not depend on the thread count).  Same spec, same bits.
 *
 * A sweep costs a fraction of a DEM step (no history, no velocities) and
 * moves grains by up to their overlap, where a DEM step moves them by
 * v dt: this is what makes the pack cheap.  Solid fractions up to about
 * 0.6 converge in some hundred sweeps; near random close packing (0.64
 * for these size ratios) it slows down and may stop at max_iter with
 * max_overlap above tol (reported, not an error: a DEM relax takes the
 * rest). */
struct dem_packing_spec {
	double lo[3], hi[3];          /* m: the region the grains fill */
	double phi;                   /* target solid fraction of the region, (0, 0.7] */
	struct dem_sizes sizes;
	uint64_t seed;
	int periodic[3];              /* axes that wrap (the others are hard bounds) */
	double tol;                   /* stop when no overlap exceeds tol of the
				       * smaller radius; 0: 0.005 */
	long max_iter;                /* sweeps at most; 0: 4000 */
	int threads;                  /* OpenMP threads; 0: 1 */
};

struct dem_packing {
	size_t n;
	double *x, *y, *z, *r;        /* m */
	double phi;                   /* the grains' volume over the region's */
	long   sweeps;
	long   rebuilds;              /* of the sweeps' neighbour list */
	double max_overlap;           /* at the end, of the smaller radius */
};

/* Fill out (zeroed by the caller or reused after dem_packing_free) from
 * spec s.  0, or FR_EINVAL / FR_ERANGE (one line into err) / FR_ENOMEM. */
int dem_packing_make(const struct dem_packing_spec *s, struct dem_packing *out,
		     char *err, size_t errlen);
void dem_packing_free(struct dem_packing *p);

/* Add the grains of p to d (not yet prepared), at rest.  0 or the code of
 * dem_add. */
int dem_packing_add(struct dem *d, const struct dem_packing *p);

/* The largest shrink factor of dem_pack_place. */
#define DEM_PACK_SHRINK 0.8

#endif
