/* dem_report.h -- what a pack between two slabs reports after a stage:
 * pure functions of a struct dem (nothing is changed, nothing kept).
 *
 * The pack lies between two parallel plane walls whose normals point
 * into it along one coordinate axis (the thickness); the other two axes
 * give the cross-section (the box's extent on them).
 *
 *   width        the gap between the two wall planes (m): what the LVDTs
 *                of the cell read, embedded grains included
 *   porosity     in `bins` equal slices of the gap: 1 - the solid volume
 *                in the slice over the slice's volume.  Each sphere adds
 *                the exact volume of its part inside the slice,
 *                pi [r^2 t - t^3/3] between the slice's planes (t from the
 *                centre), not its whole volume at its centre's bin, so a
 *                profile finer than a grain is still right.  The part of a
 *                grain sunk into a slab is outside the gap and not counted.
 *                `porosity_mean` is the same over the whole gap.
 *   embedment    per face, the plastic dents of the grains that have one
 *                (dem_wall_embedment: count, mean, p10, p90, max), and
 *                `touching`, the grains in contact with that face now
 *   forces       the normal forces of the grain-grain contacts (elastic
 *                Hertz part 4/3 Y* sqrt(R*) dn^1.5, without the damping
 *                term, which vanishes at rest): count, mean, p10, p50,
 *                p90, max (N), and the same over the mean: a dense
 *                static pack has the exponential tail of strong force
 *                chains, p90/mean about 2 and max/mean 4 or more
 *   coordination grain-grain contacts per grain, 2 Nc / N (z_grains), and
 *                with the wall contacts counted too (z_all).  Rattlers are
 *                the grains with fewer than 4 contacts of any kind (they
 *                carry no load in a stable 3-D packing); their count is
 *                given, and z_mech is 2 Nc' / N' over the other grains and
 *                the contacts among them
 *   crush flag   the contacts (grain-grain and grain-wall) whose Hertz
 *                mean contact pressure passes the stated grain strength:
 *                grain-grain p = 4 Y* / (3 pi) sqrt(dn / R*), grain-wall
 *                the slab's law of dem.h (at most its hardness).  Only a
 *                flag: no grain is broken (no crushing model yet).
 *                p_max is the largest mean contact pressure seen.
 *
 * The contacts are read from the neighbour list, which holds every
 * overlapping pair while the list is current: dem_report refuses with
 * FR_ESTATE before dem_prepare or after dem_scale_radii until the next
 * step.  FR_ENOMEM, or FR_EINVAL for walls that are not two opposite
 * planes normal to one axis. */
#ifndef FR_DEM_REPORT_H
#define FR_DEM_REPORT_H

#include <stddef.h>
#include "dem.h"

#define DEM_REPORT_MAX_BINS 256

struct dem_report_spec {
	int wall_lo, wall_hi;     /* the two slab walls (indices into d->wall) */
	int bins;                 /* porosity slices, 1..DEM_REPORT_MAX_BINS */
	double grain_strength;    /* Pa; 0: no crush flag */
};

struct dem_forces_stat {
	size_t count;
	double mean, p10, p50, p90, max;         /* N */
	double n_p10, n_p50, n_p90, n_max;       /* over the mean */
};

struct dem_report {
	int axis;                 /* the thickness axis (0, 1, 2) */
	double lo, hi;            /* m: the wall planes along it */
	double width;             /* m */
	int bins;
	double porosity[DEM_REPORT_MAX_BINS];
	double porosity_mean;
	struct dem_embed emb[2];  /* [0] wall_lo, [1] wall_hi */
	size_t touching[2];
	struct dem_forces_stat force;
	size_t n_grains, n_rattlers;
	size_t c_grains, c_walls; /* contacts: grain-grain, grain-wall */
	double z_grains, z_all, z_mech;
	double grain_strength;    /* Pa, as asked */
	size_t n_crush;           /* contacts above it */
	double p_max;             /* Pa */
};

int dem_report(const struct dem *d, const struct dem_report_spec *spec,
	       struct dem_report *out);

/* The volume of a sphere of radius r centred at c between the planes a and
 * b (a <= b) of one axis, m3. */
double dem_sphere_slice(double r, double c, double a, double b);

/* The axis (0, 1, 2) a plane wall's normal lies along, or -1 if it lies
 * along none (a slab wall of the report and the VTK writer must be
 * axis-aligned). */
int dem_wall_axis(const struct dem_wall *W);

#endif
