/* dem_impl.h -- internals shared by dem.c, dem_nlist.c and dem_force.c.
 * Not part of the library's interface. */
#ifndef FR_DEM_IMPL_H
#define FR_DEM_IMPL_H

#include "dem.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define DEM_MAX_THREADS 64

/* The minimum image of a separation v on a periodic axis of length L: the
 * one copy of this rule for every loop of the DEM (list, forces, contact
 * count, step bound, report, pack generator), so they cannot disagree on
 * which image of a neighbour a grain sees.  Keeping one image is exact,
 * not an approximation: the neighbour list refuses a periodic axis
 * shorter than 3 cutoffs (dem_nlist.c bins_init: L >= 3 (2 rmax + skin)),
 * so L > 2 (r_i + r_j + skin) and at most one image of a grain is within
 * the list's range of another (two would need L <= 2 (r_i + r_j + skin)).
 * Strict comparisons: a separation of exactly L/2 is kept as it is. */
static inline double
dem_min_image(double v, double L)
{
	return v > 0.5 * L ? v - L : v < -0.5 * L ? v + L : v;
}

/* The separation v along axis a of d's box: the minimum image when the
 * axis is periodic, v itself otherwise. */
static inline double
dem_sep(const struct dem *d, int a, double v)
{
	return d->box.periodic[a] ? dem_min_image(v, d->box.hi[a] - d->box.lo[a]) : v;
}

/* The half neighbour list in CSR form: the pairs of grain i are
 * row[i] .. row[i+1]-1, partner j[k] > i, tangential history s*[k] (m),
 * oriented with the normal from j to i.  The previous build is kept in the
 * o* arrays so that histories can be carried by grain identity. */
struct dem_pairs {
	size_t    npair, cap;
	size_t   *row;                 /* n + 1 */
	uint32_t *j;
	double   *sx, *sy, *sz;
	size_t    onpair, ocap;
	size_t   *orow;
	uint32_t *oj;
	double   *osx, *osy, *osz;
	/* bins: cells ranked along a Morton curve; the grains of the cell of
	 * rank c are cstart[c] .. cstart[c+1]-1 after the sort */
	int       nc[3];
	double    cs[3];
	size_t    ncell;
	uint32_t *rank_of;             /* cell index -> Morton rank */
	uint32_t *cell_at;             /* Morton rank -> cell index */
	size_t   *cstart;              /* ncell + 1 */
	size_t   *cfill;               /* ncell + 1, sort scratch */
	uint32_t *cell;                /* per grain: rank of its cell */
	uint32_t *perm;                /* new index -> old index */
	uint32_t *inv;                 /* old index -> new index */
	double   *tmp;                 /* n doubles, for permuting */
	uint32_t *utmp;
	int       dirty;               /* rebuild before the next force pass */
	/* The force pass's thread blocks: thread t of hthreads takes the rows
	 * blk[t] .. blk[t+1]-1, cut at each rebuild so that the blocks cost
	 * about the same (a row, its list pairs and its contacts weighed as
	 * profiled).  Thread t writes the grains of its own block straight
	 * into the force arrays, and those of later blocks (the partners j
	 * of its rows beyond it, few under the Morton order) into its buffer,
	 * which the owners add in: halo[hrow[t] .. hrow[t+1]-1] are thread
	 * t's, ascending. */
	size_t    blk[DEM_MAX_THREADS + 1];
	uint32_t *halo;                /* (threads - 1) * cap */
	uint32_t *hmark;               /* cap, scratch */
	size_t    hrow[DEM_MAX_THREADS + 1];
	int       hthreads;
	/* per wall, the grains within r + skin of it at the last build */
	uint32_t *wc[DEM_MAX_WALLS];
	size_t    nwc[DEM_MAX_WALLS];
	double    woff0[DEM_MAX_WALLS];
};

/* dem_nlist.c */
int  dem_nlist_init(struct dem *d, char *err, size_t errlen);
void dem_nlist_free(struct dem_pairs *pl);
int  dem_nlist_build(struct dem *d);    /* wrap, sort, bin, list, carry */
int  dem_nlist_needed(const struct dem *d);
/* the same, given the largest squared displacement since the last build */
int  dem_nlist_needed_after(const struct dem *d, double mx2);

/* dem_force.c: zero and compute forces and torques and the wall forces;
 * fill e_el[2] (normal, tangential elastic energy) unless it is NULL. */
void dem_forces(struct dem *d, double e_el[2]);
/* The same, then (if kick) the fused kick of the next step on each block
 * of grains once its forces are merged; returns the kick's largest squared
 * displacement since the last rebuild (0 without the kick). */
double dem_forces_kick(struct dem *d, double e_el[2], int kick);

/* dem.c: the kick of grains lo..hi-1.  END: the half kick that ends a step;
 * START: the half kick and drift that start one; FUSED: both in one pass.
 * Returns the largest squared displacement since the last rebuild when it
 * drifts, else 0. */
enum { DEM_KICK_END, DEM_KICK_START, DEM_KICK_FUSED };
double dem_kick_range(struct dem *d, int mode, size_t lo, size_t hi);

/* The combined moduli of LIGGGHTS (see dem.h). */
double dem_ystar(const struct dem_material *a, const struct dem_material *b);
double dem_gstar(const struct dem_material *a, const struct dem_material *b);
double dem_beta(double e);

#endif
