/* dem_bench.c -- build, settle and time the benchmark pack (dem_bench.h). */
#include <math.h>
#include <stdio.h>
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
	/* settle at 1 g: first with a drag of 500/s (terminal speed 2 cm/s),
	 * which closes the gaps left by the growth without bouncing, then
	 * without until the kinetic energy has decayed */
	d->p.drag = 500.0;
	dem_rebase_energy(d);
	if ((rc = dem_run(d, 6000, err, errlen)) < 0)
		goto out;
	d->p.drag = 0.0;
	dem_rebase_energy(d);
	ke_lim = 1e-4 * (double)d->n * d->m[0] * 9.81 * R;
	res->settle_steps = 6000;
	for (;;) {
		struct dem_energy e;

		if ((rc = dem_run(d, 500, err, errlen)) < 0)
			goto out;
		res->settle_steps += 500;
		dem_energy(d, &e);
		if (e.kin + e.rot < ke_lim || res->settle_steps >= 12000)
			break;
	}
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
