/* bench_slab_dt -- does a step fraction keep the plastic slabs' dents on
 * unloading?  The experiment of dem_cell.h ("The step"):
 *
 *   build/tests/bench/bench_slab_dt FRACTION [SEED]        # 100-grain RVE
 *   PAPER=1 build/tests/bench/bench_slab_dt FRACTION [SEED] # the paper's RVE
 *
 * The small case is a 5 d50 RVE 2.4 mm wide (about 100 grains) taken
 * through 3, 9, 15 and back to 9 MPa; the paper's is dem_cell_paper's RVE
 * through 3..27 MPa and back to 9.  Printed: per stage the width and the
 * mean dent per face, and per face the change of the dent sum (mean x
 * count) on the last, unloading stage, which the slab law keeps: a change
 * means integration error at that step.  Exit 1 with the message if a
 * stage fails (e.g. "unstable: ..."). */
#include <stdio.h>
#include <stdlib.h>
#include "dem_cell.h"

int
main(int argc, char **argv)
{
	static const double small[] = { 3e6, 9e6, 15e6, 9e6 };
	static const double paper[] = { 3e6, 9e6, 15e6, 21e6, 27e6, 9e6 };
	const int big = getenv("PAPER") != NULL;
	const double *st = big ? paper : small;
	const int ns = big ? 6 : 4;
	struct dem_stage_result r[6];
	struct dem_cell_spec s;
	struct dem_cell *c;
	char err[512];
	long steps = 0;

	if (argc < 2 || !(atof(argv[1]) > 0.0 && atof(argv[1]) <= 1.0)) {
		fprintf(stderr, "usage: [PAPER=1] bench_slab_dt FRACTION(0..1] [SEED]\n");
		return 2;
	}
	dem_cell_paper(&s);
	if (!big) {
		s.width = 2.4e-3;
		s.rve_diameters = 5;
	}
	s.dt_fraction = atof(argv[1]);
	if (argc > 2)
		s.seed = strtoull(argv[2], NULL, 10);
	s.cache_dir = "";
	if (!(c = dem_cell_new(&s, err, sizeof(err)))) {
		fprintf(stderr, "bench_slab_dt: %s\n", err);
		return 1;
	}
	printf("dt %.3g of the Rayleigh step, seed %llu, %zu grains\n", s.dt_fraction,
	       (unsigned long long)s.seed, c->d->n);
	for (int k = 0; k < ns; k++) {
		if (dem_cell_stage(c, st[k], &r[k], err, sizeof(err)) != 0) {
			fprintf(stderr, "bench_slab_dt: stage %d (%g MPa): %s\n", k, st[k] / 1e6, err);
			dem_cell_free(c);
			return 1;
		}
		steps += r[k].steps;
		printf("  %4.0f MPa: width %.5f mm, mean dent %.3f / %.3f um (%zu / %zu grains), "
		       "%ld steps\n", st[k] / 1e6, r[k].width * 1e3, r[k].emb[0].mean * 1e6,
		       r[k].emb[1].mean * 1e6, r[k].emb[0].count, r[k].emb[1].count, r[k].steps);
	}
	for (int f = 0; f < 2; f++) {
		const double a = r[ns - 2].emb[f].mean * (double)r[ns - 2].emb[f].count;
		const double b = r[ns - 1].emb[f].mean * (double)r[ns - 1].emb[f].count;

		printf("  face %d: dent sum %.6g um at %.0f MPa, %.6g um unloaded to %.0f MPa "
		       "(%+.3f %%)\n", f, a * 1e6, st[ns - 2] / 1e6, b * 1e6, st[ns - 1] / 1e6,
		       100.0 * (b / a - 1.0));
	}
	printf("  %ld steps in all\n", steps);
	dem_cell_free(c);
	return 0;
}
