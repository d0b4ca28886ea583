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

/* The largest shrink factor of dem_pack_place. */
#define DEM_PACK_SHRINK 0.8

#endif
