/* dem_bench.c -- build, settle and time the benchmark pack (dem_bench.h). */
#include <math.h>
#include <stdio.h>
#include <time.h>
#include <stdlib.h>
#include "dem_impl.h"
#include "dem_pack.h"
#include "dem_bench.h"
#include "../err.h"

static double
now(void)
{
	struct timespec t;

	clock_gettime(CLOCK_MONOTONIC, &t);
	return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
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
		{ 2 * R, 2 * R, NULL, NULL, 0 }, s->seed ? s->seed : 1, 3000 };
	double cap_d, t0, t1, ke_lim;
	struct dem *d;
	long n, lid;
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
		dem_add_wall(d, nhi, a == 2 ? -ps.hi[2] : -s->box[a], &mat);   /* the lid first */
	}
	lid = 5;
	if ((n = dem_pack_place(d, &ps, err, errlen)) < 0) {
		rc = (int)n;
		goto out;
	}
	if ((rc = dem_prepare(d, err, errlen)) < 0 || (rc = dem_pack_grow(d, &ps, err, errlen)) < 0)
		goto out;
	if (getenv("DEMDBG")) fprintf(stderr, "after growth: contacts %zu n %zu\n", dem_contacts(d), d->n);
	/* lift the lid; settle under 50 g with a drag (terminal speed
	 * 0.1 m/s) so the pack closes its gaps in a few thousand steps; then
	 * at 1 g without drag until the kinetic energy has decayed */
	d->wall[lid].off = -s->box[2];
	d->p.g[2] = -50 * 9.81;
	d->p.drag = 50 * 9.81 / 0.1;
	dem_rebase_energy(d);
	if ((rc = dem_run(d, 4000, err, errlen)) < 0)
		goto out;
	if (getenv("DEMDBG")) fprintf(stderr, "after 50g: contacts %zu\n", dem_contacts(d));
	d->p.g[2] = -9.81;
	d->p.drag = 0.0;
	dem_rebase_energy(d);
	ke_lim = 1e-4 * (double)d->n * d->m[0] * 9.81 * R;
	res->settle_steps = 4000;
	for (;;) {
		struct dem_energy e;

		if ((rc = dem_run(d, 500, err, errlen)) < 0)
			goto out;
		res->settle_steps += 500;
		dem_energy(d, &e);
		if (getenv("DEMDBG")) fprintf(stderr, "settle %ld ke %.3g lim %.3g contacts %zu\n", res->settle_steps, e.kin+e.rot, ke_lim, dem_contacts(d));
		if (e.kin + e.rot < ke_lim || res->settle_steps >= 20000)
			break;
	}
	t1 = now();
	res->setup_seconds = t1 - t0;
	long nb = d->n_rebuild;
	if ((rc = dem_run(d, s->steps, err, errlen)) < 0)
		goto out;
	res->seconds = now() - t1;
	res->particles = d->n;
	res->steps = s->steps;
	res->particle_steps_per_s = (double)d->n * (double)s->steps / res->seconds;
	res->solid_fraction = dem_solid_fraction(d, 2, 4 * R, 12 * R);
	res->threads = d->threads;
	res->rebuilds = d->n_rebuild - nb;
	res->contacts = dem_contacts(d);
out:
	dem_free(d);
	return rc;
}
