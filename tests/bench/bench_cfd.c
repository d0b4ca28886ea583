/* bench_cfd.c -- how long the grid fluid takes on the paper's channel
 * (10 cm x 5 cm x 0.4 cm, cells of 3 grains of 0.25 mm: 133 x 67 x 5),
 * in the Darcy mode, with the Forchheimer term at 200 mL/min, and in the
 * Brinkman mode with and without an open layer one cell thick along one
 * slab (a gap between the pack and the rock).  Prints times; asserts
 * nothing.  Usage: bench_cfd [cells-along-x] */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "cfd.h"
#include "err.h"

static double
now(void)
{
	struct timespec t;

	clock_gettime(CLOCK_MONOTONIC, &t);
	return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

int
main(int argc, char **argv)
{
	int nx = argc > 1 ? atoi(argv[1]) : 133;
	int ny = nx / 2, nz = 5;
	size_t nc = (size_t)nx * (size_t)ny * (size_t)nz;
	double *a = malloc(nc * sizeof *a);
	char err[FR_ERRLEN];
	uint64_t s = 7;

	if (!a || nx < 2)
		return 1;
	for (int pass = 0; pass < 4; pass++) {
		int open = pass == 3;
		for (size_t i = 0; i < nc; i++) {
			s = s * 6364136223846793005ULL + 1442695040888963407ULL;
			a[i] = 0.38 + 0.08 * (double)(s >> 11) * 0x1.0p-53;
			if (open && i / ((size_t)nx * (size_t)ny) == (size_t)nz - 1)
				a[i] = 1.0;
		}
		struct cfd_params p = {
			.n = { nx, ny, nz }, .lo = { 0, 0, 0 }, .hi = { 0.10, 0.05, 0.004 },
			.frac = CFD_FRAC_OVERLAP, .drag = CFD_DRAG_CARMAN, .mu = 1e-3,
			.rho = 1010.0, .p_in = 101325.0 + 2000.0, .p_out = 101325.0,
			.forchheimer = pass >= 1, .brinkman = pass >= 2,
		};
		struct cfd_result r;
		double t0 = now();
		clock_t c0 = clock();
		struct cfd *c = cfd_new(&p, err, sizeof err);
		if (!c || cfd_set_fraction(c, a, NULL, 250e-6, err, sizeof err) < 0
		    || cfd_solve_flow(c, 200e-6 / 60, &r, err, sizeof err)) {
			fprintf(stderr, "bench_cfd: %s\n", err);
			return 1;
		}
		double t1 = now(), cpu = (double)(clock() - c0) / CLOCKS_PER_SEC;
		printf("%d x %d x %d, %-30s: %.3f s CPU (%.3f s wall); dP %.1f Pa, %d CG iterations, %d Picard "
		       "passes (last solve), pore Re %.2f, %zu open cells\n", nx, ny, nz,
		       pass == 0 ? "Darcy" : pass == 1 ? "Darcy-Forchheimer"
		       : pass == 2 ? "Darcy-Brinkman-Forchheimer" : "the same, open layer at a slab",
		       cpu, t1 - t0, r.dp, r.cg_iters, r.picard_iters, r.re_max, r.n_capped);
		cfd_free(c);
	}
	free(a);
	return 0;
}
