/* dem_bench.h -- the DEM speed benchmark behind `fracsim bench dem`.
 *
 * The problem (the same in LIGGGHTS for the side-by-side script): a box
 * X x Y x Z bounded by six walls, z up, gravity -9.81 m/s2 along z, the
 * bottom wall at z = 0.  Monodisperse spheres of radius R, rho 2650 kg/m3,
 * E 1 GPa, nu 0.25, e 0.5, mu 0.5 (grains and walls), dt 4e-7 s.  The pack
 * is made for the lower `fill` of the box height (default 0.5) at solid
 * fraction 0.6: placed on a jittered lattice and grown (dem_pack.h) under
 * gravity with no lid, then settled at 1 g, first with a drag of 500/s for
 * 11000 steps, then without until its kinetic energy is below 1e-4 of
 * m g R per grain (at most 12000 steps in all).  Then `steps` steps are
 * timed.
 *
 * With the environment variable DEM_BENCH_DATA naming a file, the settled
 * pack is written there as a LIGGGHTS data file (read_data, atom_style
 * granular, with velocities and spins) before the timing, so that
 * LIGGGHTS can time the same pack (tests/bench/dem_vs_liggghts.sh).
 *
 * The solid fraction reported is that of the band 4R..12R above the bottom
 * wall: the volume of the spheres whose centres lie in it over its volume. */
#ifndef FR_DEM_BENCH_H
#define FR_DEM_BENCH_H

#include <stddef.h>
#include <stdint.h>

#define DEM_BENCH_DATA_ENV "DEM_BENCH_DATA"

struct dem_bench_spec {
	double box[3];       /* m */
	double radius;       /* m */
	long   steps;
	int    threads;      /* 0: 1 */
	double fill;         /* of the box height; 0: 0.5 */
	uint64_t seed;       /* 0: 1 */
};

struct dem_bench_result {
	size_t particles;
	long   steps;
	double seconds;              /* the timed steps, wall clock */
	double particle_steps_per_s;
	double cpu_seconds;          /* CPU time of the process over the timed steps */
	double particle_steps_per_cpu_s;   /* x threads: what the steps would do
					    * on otherwise idle cores (the figure
					    * to quote on a loaded machine) */
	double solid_fraction;
	int    threads;
	double setup_seconds;        /* placing, growing and settling */
	long   settle_steps;
	long   rebuilds;             /* during the timed steps */
	size_t contacts;             /* grain-grain, at the end */
	size_t pairs;                /* in the neighbour list, at the end */
};

int dem_bench_run(const struct dem_bench_spec *s, struct dem_bench_result *r,
		  char *err, size_t errlen);

#endif
