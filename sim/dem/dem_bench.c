/* dem_bench.c -- build, settle and time the benchmark pack (dem_bench.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "dem_impl.h"
#include "dem_pack.h"
#include "dem_bench.h"
#include "err.h"

static double
clk(clockid_t c)
{
	struct timespec t;

	clock_gettime(c, &t);
	return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static double
now(void)
{
	return clk(CLOCK_MONOTONIC);
}

/* The settled pack as a LIGGGHTS data file (atom_style granular: id type
 * diameter density x y z, then the velocities and spins), so that LIGGGHTS
 * can time the very pack we timed.  0, or FR_EIO with a message. */
static int
write_data(const struct dem *d, const char *path, char *err, size_t errlen)
{
	size_t *at = malloc(d->n * sizeof(size_t) + 1);
	FILE *f;
	int ok;

	if (!at)
		return FR_ENOMEM;
	for (size_t i = 0; i < d->n; i++)
		at[d->id[i]] = i;
	if (!(f = fopen(path, "w"))) {
		free(at);
		snprintf(err, errlen, "bench dem: %s: cannot write the pack (%s=%s)", path,
			 DEM_BENCH_DATA_ENV, path);
		return FR_EIO;
	}
	fprintf(f, "LIGGGHTS data file: the settled pack of fracsim bench dem\n\n"
		"%zu atoms\n1 atom types\n\n", d->n);
	for (int a = 0; a < 3; a++)
		fprintf(f, "%.17g %.17g %clo %chi\n", d->box.lo[a], d->box.hi[a], 'x' + a, 'x' + a);
	fprintf(f, "\nAtoms\n\n");
	/* in the grains' original order, ids from 1 */
	for (size_t k = 0; k < d->n; k++) {
		const size_t i = at[k];

		fprintf(f, "%zu 1 %.17g %.17g %.17g %.17g %.17g\n", k + 1, 2.0 * d->r[i],
			d->p.grain.rho, d->x[i], d->y[i], d->z[i]);
	}
	fprintf(f, "\nVelocities\n\n");
	for (size_t k = 0; k < d->n; k++) {
		const size_t i = at[k];

		fprintf(f, "%zu %.17g %.17g %.17g %.17g %.17g %.17g\n", k + 1, d->vx[i], d->vy[i],
			d->vz[i], d->wx[i], d->wy[i], d->wz[i]);
	}
	free(at);
	ok = !ferror(f);
	if (fclose(f) != 0 || !ok) {
		snprintf(err, errlen, "bench dem: %s: write failed", path);
		return FR_EIO;
	}
	return 0;
}

int
dem_bench_run(const struct dem_bench_spec *s, struct dem_bench_result *res,
	      char *err, size_t errlen)
{
	const struct dem_material mat = { 1e9, 0.25, 2650.0 };
	struct dem_params p = { mat, 0.5, 0.5, 0.0, 4e-7, 0.0, { 0, 0, 0 }, s->threads, 0.0 };
	struct dem_box box = { { 0, 0, 0 }, { s->box[0], s->box[1], s->box[2] }, { 0, 0, 0 } };
	double fill = s->fill > 0.0 ? s->fill : 0.5, R = s->radius;
	struct dem_pack_spec ps = {
		{ 0, 0, 0 }, { s->box[0], s->box[1], fill * s->box[2] }, 0.6,
		{ 2 * R, 2 * R, NULL, NULL, 0 }, s->seed ? s->seed : 1, 3000, 0.0 };
	double cap_d, t0, t1, ke_lim;
	struct dem *d;
	long n;
	int rc = 0;

	if (!(R > 0.0) || !(s->steps > 0) || !(fill > 0.0 && fill <= 1.0)) {
		snprintf(err, errlen, "bench dem: radius %.4g m, steps %ld, fill %.3g: "
			 "expected positive radius and steps, fill in (0, 1]", R, s->steps, fill);
		return FR_EINVAL;
	}
	cap_d = 0.7 * s->box[0] * s->box[1] * ps.hi[2] / (4.0 / 3.0 * M_PI * R * R * R) + 16;
	if (!(cap_d < 2e8)) {
		snprintf(err, errlen, "bench dem: box of %.3g grains, expected fewer than 2e8", cap_d);
		return FR_ERANGE;
	}
	t0 = now();
	if (!(d = dem_new(&p, &box, (size_t)cap_d, err, errlen)))
		return FR_EINVAL;
	for (int a = 0; a < 3; a++) {
		double nlo[3] = { 0, 0, 0 }, nhi[3] = { 0, 0, 0 };

		nlo[a] = 1.0;
		nhi[a] = -1.0;
		dem_add_wall(d, nlo, 0.0, &mat);
		dem_add_wall(d, nhi, -s->box[a], &mat);
	}
	if ((n = dem_pack_place(d, &ps, err, errlen)) < 0) {
		rc = (int)n;
		goto out;
	}
	/* grow under gravity, with no lid: where the lattice was too dense
	 * for the walls the pack rises instead of being compressed */
	d->p.g[2] = -9.81;
	if ((rc = dem_prepare(d, err, errlen)) < 0 || (rc = dem_pack_grow(d, &ps, err, errlen)) < 0)
		goto out;
	/* settle at 1 g: first with a drag of 500/s (terminal speed 2 cm/s)
	 * for 11000 steps, which closes the gaps left by the growth without
	 * bouncing, then without until the kinetic energy has decayed (at most
	 * 12000 steps in all; with 6000 steps of drag the pack was still falling
	 * into place when the timing started) */
	d->p.drag = 500.0;
	dem_rebase_energy(d);
	if ((rc = dem_run(d, 11000, err, errlen)) < 0)
		goto out;
	d->p.drag = 0.0;
	dem_rebase_energy(d);
	ke_lim = 1e-4 * (double)d->n * d->m[0] * 9.81 * R;
	res->settle_steps = 11000;
	for (;;) {
		struct dem_energy e;

		if ((rc = dem_run(d, 500, err, errlen)) < 0)
			goto out;
		res->settle_steps += 500;
		dem_energy(d, &e);
		if (e.kin + e.rot < ke_lim || res->settle_steps >= 12000)
			break;
	}
	const char *data = getenv(DEM_BENCH_DATA_ENV);

	if (data && *data && (rc = write_data(d, data, err, errlen)) < 0)
		goto out;
	t1 = now();
	double c1 = clk(CLOCK_PROCESS_CPUTIME_ID);
	res->setup_seconds = t1 - t0;
	long nb = d->n_rebuild;
	if ((rc = dem_run(d, s->steps, err, errlen)) < 0)
		goto out;
	res->seconds = now() - t1;
	res->cpu_seconds = clk(CLOCK_PROCESS_CPUTIME_ID) - c1;
	res->particles = d->n;
	res->steps = s->steps;
	res->particle_steps_per_s = (double)d->n * (double)s->steps / res->seconds;
	res->particle_steps_per_cpu_s = (double)d->n * (double)s->steps * d->threads
					/ res->cpu_seconds;
	res->solid_fraction = dem_solid_fraction(d, 2, 4 * R, 12 * R);
	res->threads = d->threads;
	res->rebuilds = d->n_rebuild - nb;
	res->contacts = dem_contacts(d);
	res->pairs = d->pl->npair;
out:
	dem_free(d);
	return rc;
}
