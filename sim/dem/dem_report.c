/* dem_report.c -- the per-stage report of a pack between two slabs
 * (dem_report.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "dem_impl.h"
#include "dem_report.h"
#include "err.h"

double
dem_sphere_slice(double r, double c, double a, double b)
{
	double t0 = fmax(a - c, -r), t1 = fmin(b - c, r);

	if (!(t1 > t0))
		return 0.0;
	return M_PI * (r * r * (t1 - t0) - (t1 * t1 * t1 - t0 * t0 * t0) / 3.0);
}

static int
cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;

	return (x > y) - (x < y);
}

/* The axis a wall's normal lies along (dem_report.h); the VTK writer uses
 * it too. */
int
dem_wall_axis(const struct dem_wall *W)
{
	for (int a = 0; a < 3; a++)
		if (fabs(fabs(W->n[a]) - 1.0) < 1e-12)
			return a;
	return -1;
}

static double
coord(const struct dem *d, int a, size_t i)
{
	return a == 0 ? d->x[i] : a == 1 ? d->y[i] : d->z[i];
}

static double
pct(const double *v, size_t k, double q)
{
	return v[(size_t)floor(q * (double)(k - 1) + 0.5)];
}

static void
porosity(const struct dem *d, struct dem_report *o)
{
	const int a = o->axis, b1 = (a + 1) % 3, b2 = (a + 2) % 3;
	const double area = (d->box.hi[b1] - d->box.lo[b1]) * (d->box.hi[b2] - d->box.lo[b2]);
	const double h = o->width / o->bins;
	double solid[DEM_REPORT_MAX_BINS] = { 0 }, all = 0.0;

	for (size_t i = 0; i < d->n; i++) {
		const double c = coord(d, a, i), r = d->r[i];
		/* only the slices the sphere reaches */
		int k0 = (int)floor((c - r - o->lo) / h), k1 = (int)floor((c + r - o->lo) / h);

		if (k0 < 0)
			k0 = 0;
		if (k1 > o->bins - 1)
			k1 = o->bins - 1;
		for (int k = k0; k <= k1; k++)
			solid[k] += dem_sphere_slice(r, c, o->lo + k * h, o->lo + (k + 1) * h);
		all += dem_sphere_slice(r, c, o->lo, o->hi);
	}
	for (int k = 0; k < o->bins; k++)
		o->porosity[k] = 1.0 - solid[k] / (area * h);
	o->porosity_mean = 1.0 - all / (area * o->width);
}

int
dem_report(const struct dem *d, const struct dem_report_spec *spec,
	   struct dem_report *o)
{
	const struct dem_pairs *pl;
	const struct dem_wall *W0, *W1;
	const int px = d->box.periodic[0], py = d->box.periodic[1], pz = d->box.periodic[2];
	const double Lx = d->box.hi[0] - d->box.lo[0], Ly = d->box.hi[1] - d->box.lo[1];
	const double Lz = d->box.hi[2] - d->box.lo[2];
	const double ygg = dem_ystar(&d->p.grain, &d->p.grain), cgg = 4.0 * ygg / (3.0 * M_PI);
	double *f = NULL;
	unsigned *nc = NULL;
	size_t nf = 0, cmech = 0;
	int rc = 0;

	if (d == NULL || spec == NULL || o == NULL)
		return FR_EINVAL;
	memset(o, 0, sizeof(*o));
	if (!d->prepared || d->pl == NULL || d->pl->dirty)
		return FR_ESTATE;
	pl = d->pl;
	if (spec->wall_lo < 0 || spec->wall_lo >= d->nwall || spec->wall_hi < 0
	    || spec->wall_hi >= d->nwall || spec->wall_lo == spec->wall_hi
	    || spec->bins < 1 || spec->bins > DEM_REPORT_MAX_BINS
	    || !(spec->grain_strength >= 0.0))
		return FR_EINVAL;
	W0 = &d->wall[spec->wall_lo];
	W1 = &d->wall[spec->wall_hi];
	o->axis = dem_wall_axis(W0);
	if (o->axis < 0 || dem_wall_axis(W1) != o->axis || W0->n[o->axis] * W1->n[o->axis] > 0)
		return FR_EINVAL;
	/* the plane n.x = off, n = +-e_axis, sits at axis coordinate off n[axis] */
	{
		double c0 = W0->off * W0->n[o->axis], c1 = W1->off * W1->n[o->axis];

		o->lo = fmin(c0, c1);
		o->hi = fmax(c0, c1);
	}
	o->width = o->hi - o->lo;
	o->bins = spec->bins;
	o->grain_strength = spec->grain_strength;
	o->n_grains = d->n;
	if (!(o->width > 0.0))
		return FR_EINVAL;
	porosity(d, o);
	if ((rc = dem_wall_embedment(d, spec->wall_lo, &o->emb[0])) < 0
	    || (rc = dem_wall_embedment(d, spec->wall_hi, &o->emb[1])) < 0)
		return rc;
	if (!(f = malloc((pl->npair + 1) * sizeof(double)))
	    || !(nc = calloc(d->n + 1, sizeof(unsigned)))) {
		rc = FR_ENOMEM;
		goto out;
	}
	/* grain-grain contacts: the pairs of the list that overlap now */
	for (size_t i = 0; i < d->n; i++)
		for (size_t k = pl->row[i]; k < pl->row[i + 1]; k++) {
			const size_t j = pl->j[k];
			double dx = d->x[i] - d->x[j], dy = d->y[i] - d->y[j];
			double dz = d->z[i] - d->z[j], rs = d->r[i] + d->r[j], dn, rstar, p;

			if (px)
				dx = dem_min_image(dx, Lx);
			if (py)
				dy = dem_min_image(dy, Ly);
			if (pz)
				dz = dem_min_image(dz, Lz);
			dn = rs - sqrt(dx * dx + dy * dy + dz * dz);
			if (!(dn > 0.0))
				continue;
			rstar = d->r[i] * d->r[j] / rs;
			f[nf++] = 4.0 / 3.0 * ygg * sqrt(rstar) * dn * sqrt(dn);
			nc[i]++;
			nc[j]++;
			p = cgg * sqrt(dn / rstar);
			o->p_max = fmax(o->p_max, p);
			if (spec->grain_strength > 0.0 && p > spec->grain_strength)
				o->n_crush++;
		}
	o->c_grains = nf;
	/* grain-wall contacts, on every wall (the slabs and any others) */
	for (int w = 0; w < d->nwall; w++) {
		const struct dem_wall *W = &d->wall[w];
		const double ys = dem_ystar(&d->p.grain, &W->mat), cp = 4.0 * ys / (3.0 * M_PI);

		for (size_t i = 0; i < d->n; i++) {
			const double s = W->n[0] * d->x[i] + W->n[1] * d->y[i]
					 + W->n[2] * d->z[i] - W->off;
			double dn = d->r[i] - s, p;

			if (W->hardness > 0.0) {
				/* the slab's law (a copy of the dent: nothing flows here) */
				double dp = d->wemb[i * (size_t)d->nwall + (size_t)w], a, u;
				double fs = dem_slab_force(d->r[i], ys, W->hardness,
							  dn, &dp, &a, &u);

				if (!(fs > 0.0))
					continue;
				p = fmin(fs / (M_PI * a * a), W->hardness);
			} else {
				if (!(dn > 0.0))
					continue;
				p = cp * sqrt(dn / d->r[i]);
			}
			nc[i] += 1u << 16;       /* wall contacts in the high half */
			o->c_walls++;
			if (w == spec->wall_lo)
				o->touching[0]++;
			else if (w == spec->wall_hi)
				o->touching[1]++;
			o->p_max = fmax(o->p_max, p);
			if (spec->grain_strength > 0.0 && p > spec->grain_strength)
				o->n_crush++;
		}
	}
	/* rattlers: fewer than 4 contacts of any kind */
	for (size_t i = 0; i < d->n; i++)
		if ((nc[i] & 0xffffu) + (nc[i] >> 16) < 4)
			o->n_rattlers++;
	for (size_t i = 0; i < d->n; i++)
		for (size_t k = pl->row[i]; k < pl->row[i + 1]; k++) {
			const size_t j = pl->j[k];
			double dx = d->x[i] - d->x[j], dy = d->y[i] - d->y[j];
			double dz = d->z[i] - d->z[j], rs = d->r[i] + d->r[j];

			if (px)
				dx = dem_min_image(dx, Lx);
			if (py)
				dy = dem_min_image(dy, Ly);
			if (pz)
				dz = dem_min_image(dz, Lz);
			if (dx * dx + dy * dy + dz * dz < rs * rs
			    && (nc[i] & 0xffffu) + (nc[i] >> 16) >= 4
			    && (nc[j] & 0xffffu) + (nc[j] >> 16) >= 4)
				cmech++;
		}
	if (d->n > 0) {
		o->z_grains = 2.0 * (double)nf / (double)d->n;
		o->z_all = (2.0 * (double)nf + (double)o->c_walls) / (double)d->n;
	}
	if (d->n > o->n_rattlers)
		o->z_mech = 2.0 * (double)cmech / (double)(d->n - o->n_rattlers);
	if (nf > 0) {
		struct dem_forces_stat *s = &o->force;
		double sum = 0.0;

		for (size_t k = 0; k < nf; k++)
			sum += f[k];
		qsort(f, nf, sizeof(double), cmp_double);
		s->count = nf;
		s->mean = sum / (double)nf;
		s->p10 = pct(f, nf, 0.1);
		s->p50 = pct(f, nf, 0.5);
		s->p90 = pct(f, nf, 0.9);
		s->max = f[nf - 1];
		if (s->mean > 0.0) {
			s->n_p10 = s->p10 / s->mean;
			s->n_p50 = s->p50 / s->mean;
			s->n_p90 = s->p90 / s->mean;
			s->n_max = s->max / s->mean;
		}
	}
out:
	free(f);
	free(nc);
	return rc;
}
