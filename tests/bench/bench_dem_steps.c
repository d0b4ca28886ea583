/* bench_dem_steps -- time (or count, under callgrind) the DEM step loop on
 * the settled pack of `fracsim bench dem`, without building it again.
 *
 *   DEM_BENCH_DATA=/tmp/large.data build/sim/fracsim bench dem --box 40,16,24 \
 *       --radius 0.25 --steps 10                  # writes the settled pack once
 *   OMP_WAIT_POLICY=passive valgrind --tool=callgrind --instr-atstart=no \
 *       --separate-threads=yes build/tests/bench/bench_dem_steps /tmp/large.data 2 100
 *
 * Arguments: the data file, threads, timed steps, warm-up steps (default 20:
 * they rebuild the tangential histories the file does not carry).  Only the
 * timed steps are instrumented (callgrind's client requests, when its header
 * is there), so callgrind's per-thread totals are the instructions of the
 * step loop: the busier thread's is the critical path, and what the main
 * thread runs outside GOMP_parallel is the serial share.  With threads
 * waiting passively (OMP_WAIT_POLICY=passive) no spinning is counted.
 * Prints the CPU seconds and a hash of the final state (same threads, same
 * hash).  The problem is the bench's: 6 walls, 1 g, E 1 GPa, nu 0.25,
 * rho 2650, e 0.5, mu 0.5, dt 4e-7 s. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "dem.h"

#if defined(__has_include)
#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#endif
#endif
#ifndef CALLGRIND_START_INSTRUMENTATION
#define CALLGRIND_START_INSTRUMENTATION
#define CALLGRIND_STOP_INSTRUMENTATION
#endif

static double
cpu_now(void)
{
	struct timespec t;

	clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
	return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* The atoms and velocities of a data file of dem_bench.c's writer into
 * g[10 n] (x y z r vx vy vz wx wy wz, by id), the box into lo, hi. */
static double *
read_data(const char *path, size_t *np, double lo[3], double hi[3])
{
	FILE *f = fopen(path, "r");
	char line[512];
	size_t n = 0, k = 0;
	double *g;

	if (!f)
		return NULL;
	while (fgets(line, sizeof(line), f) && strncmp(line, "Atoms", 5) != 0) {
		char tag[4] = "xlo";

		if (strstr(line, " atoms"))
			n = strtoul(line, NULL, 10);
		for (int a = 0; a < 3; a++) {
			tag[0] = (char)('x' + a);
			if (strstr(line, tag) && sscanf(line, "%lf %lf", &lo[a], &hi[a]) != 2)
				n = 0;
		}
	}
	if (n == 0 || !(g = calloc(n * 10, sizeof(double)))) {
		fclose(f);
		return NULL;
	}
	while (k < 2 * n && fgets(line, sizeof(line), f)) {
		size_t id;
		int ty;
		double v[6];

		if (k < n && sscanf(line, "%zu %d %lf %lf %lf %lf %lf", &id, &ty, &v[0], &v[1],
				    &v[2], &v[3], &v[4]) == 7 && id >= 1 && id <= n) {
			double *q = g + (id - 1) * 10;

			q[0] = v[2], q[1] = v[3], q[2] = v[4], q[3] = 0.5 * v[0];
			k++;
		} else if (k >= n && sscanf(line, "%zu %lf %lf %lf %lf %lf %lf", &id, &v[0], &v[1],
					    &v[2], &v[3], &v[4], &v[5]) == 7 && id >= 1 && id <= n) {
			memcpy(g + (id - 1) * 10 + 4, v, sizeof(v));
			k++;
		}
	}
	fclose(f);
	if (k < 2 * n) {
		free(g);
		return NULL;
	}
	*np = n;
	return g;
}

int
main(int argc, char **argv)
{
	const struct dem_material mat = { 1e9, 0.25, 2650.0 };
	double lo[3], hi[3], c0, c1;
	size_t n;
	char err[256];
	struct dem *d;
	double *g;

	if (argc < 4 || atoi(argv[2]) < 1 || atol(argv[3]) < 1) {
		fprintf(stderr, "usage: bench_dem_steps DATAFILE THREADS STEPS [WARMUP]\n");
		return 2;
	}
	const int threads = atoi(argv[2]);
	const long steps = atol(argv[3]), warm = argc > 4 ? atol(argv[4]) : 20;
	struct dem_params p = { mat, 0.5, 0.5, 0.0, 4e-7, 0.0, { 0, 0, -9.81 }, threads, 0.0 };

	if (!(g = read_data(argv[1], &n, lo, hi))) {
		fprintf(stderr, "bench_dem_steps: %s: not a readable data file of fracsim bench dem\n",
			argv[1]);
		return 1;
	}
	struct dem_box box = { { lo[0], lo[1], lo[2] }, { hi[0], hi[1], hi[2] }, { 0, 0, 0 } };

	if (!(d = dem_new(&p, &box, n, err, sizeof(err)))) {
		fprintf(stderr, "bench_dem_steps: %s\n", err);
		return 1;
	}
	for (int a = 0; a < 3; a++) {
		double nlo[3] = { 0, 0, 0 }, nhi[3] = { 0, 0, 0 };

		nlo[a] = 1.0;
		nhi[a] = -1.0;
		dem_add_wall(d, nlo, lo[a], &mat);
		dem_add_wall(d, nhi, -hi[a], &mat);
	}
	for (size_t i = 0; i < n; i++)
		dem_add(d, g + 10 * i, g + 10 * i + 4, g[10 * i + 3]);
	if (dem_prepare(d, err, sizeof(err)) < 0) {
		fprintf(stderr, "bench_dem_steps: %s\n", err);
		return 1;
	}
	for (size_t i = 0; i < n; i++) {
		const double *q = g + 10 * (size_t)d->id[i];

		d->wx[i] = q[7], d->wy[i] = q[8], d->wz[i] = q[9];
	}
	dem_rebase_energy(d);   /* the spins were set by hand */
	if (dem_run(d, warm, err, sizeof(err)) < 0) {
		fprintf(stderr, "bench_dem_steps: %s\n", err);
		return 1;
	}
	long nb = d->n_rebuild;

	c0 = cpu_now();
	CALLGRIND_START_INSTRUMENTATION;
	int rc = dem_run(d, steps, err, sizeof(err));
	CALLGRIND_STOP_INSTRUMENTATION;
	c1 = cpu_now();
	if (rc < 0) {
		fprintf(stderr, "bench_dem_steps: %s\n", err);
		return 1;
	}
	unsigned long long h = 1469598103934665603ull;

	for (size_t i = 0; i < n; i++) {
		const double v[6] = { d->x[i], d->y[i], d->z[i], d->vx[i], d->wy[i], d->fz[i] };
		const unsigned char *c = (const unsigned char *)v;

		for (size_t q = 0; q < sizeof(v); q++)
			h = (h ^ c[q]) * 1099511628211ull;
	}
	printf("particles %zu threads %d steps %ld cpu_seconds %.3f rebuilds %ld contacts %zu "
	       "hash %016llx\n", n, threads, steps, c1 - c0, d->n_rebuild - nb, dem_contacts(d), h);
	dem_free(d);
	free(g);
	return 0;
}
