/* dem.c -- grains, walls, the step loop and the energy balance.
 *
 * One step: half kick (forces of the last step), drift (gravity's work is
 * m g . dx exactly, summed as the change of sum m g . x), walls move,
 * rebuild the list if some grain moved half the skin, forces, half kick.
 * Every CHECK steps the energy balance is compared with its reference
 * (dem.h: "unstable"). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif
#include "dem_impl.h"
#include "err.h"

#define CHECK 50          /* steps between energy checks */
#define GROWTH 0.1        /* allowed rise of the balance, of its scale */

static int
bad(char *err, size_t n, int code, const char *what, double v, const char *expect)
{
	if (err)
		snprintf(err, n, "dem: %s = %.6g, expected %s", what, v, expect);
	return code;
}

static int
check_material(const struct dem_material *m, const char *who, char *err, size_t n)
{
	char w[64];

	snprintf(w, sizeof(w), "%s.E", who);
	if (!(m->E > 0.0) || !isfinite(m->E))
		return bad(err, n, FR_EINVAL, w, m->E, "a positive modulus in Pa");
	snprintf(w, sizeof(w), "%s.nu", who);
	if (!(m->nu > -1.0 && m->nu < 0.5))
		return bad(err, n, FR_EINVAL, w, m->nu, "a Poisson ratio in (-1, 0.5)");
	snprintf(w, sizeof(w), "%s.rho", who);
	if (!(m->rho > 0.0) || !isfinite(m->rho))
		return bad(err, n, FR_EINVAL, w, m->rho, "a positive density in kg/m3");
	return 0;
}

static int
check_params(const struct dem_params *p, const struct dem_box *b, char *err, size_t n)
{
	int rc;

	if ((rc = check_material(&p->grain, "grain", err, n)) < 0)
		return rc;
	if (!(p->e > 0.0 && p->e <= 1.0))
		return bad(err, n, FR_EINVAL, "restitution", p->e, "a value in (0, 1]");
	if (!(p->mu >= 0.0) || !isfinite(p->mu))
		return bad(err, n, FR_EINVAL, "friction", p->mu, "a value >= 0");
	if (!(p->dt > 0.0) && !(p->dt_fraction > 0.0 && p->dt_fraction <= 1.0))
		return bad(err, n, FR_EINVAL, "dt_fraction", p->dt_fraction,
			   "a fraction of the Rayleigh step in (0, 1]");
	if (p->dt < 0.0 || !isfinite(p->dt))
		return bad(err, n, FR_EINVAL, "dt", p->dt, "0 (from dt_fraction) or a positive step in s");
	if (p->skin < 0.0 || !isfinite(p->skin))
		return bad(err, n, FR_EINVAL, "skin", p->skin, "0 (automatic) or a positive length in m");
	if (p->drag < 0.0 || !isfinite(p->drag))
		return bad(err, n, FR_EINVAL, "drag", p->drag, "a rate >= 0 in 1/s");
	if (p->threads < 0 || p->threads > 64)
		return bad(err, n, FR_EINVAL, "threads", p->threads, "0..64");
	for (int a = 0; a < 3; a++)
		if (!(b->hi[a] > b->lo[a]) || !isfinite(b->hi[a] - b->lo[a]))
			return bad(err, n, FR_EINVAL, "box length", b->hi[a] - b->lo[a],
				   "hi > lo on every axis");
	return 0;
}

double
dem_rayleigh_dt(const struct dem_material *m, double r)
{
	double G = m->E / (2.0 * (1.0 + m->nu));

	return M_PI * r * sqrt(m->rho / G) / (0.1631 * m->nu + 0.8766);
}

struct dem *
dem_new(const struct dem_params *p, const struct dem_box *box, size_t cap,
	char *err, size_t errlen)
{
	struct dem *d;

	if (check_params(p, box, err, errlen) < 0)
		return NULL;
	if (cap == 0 || cap > UINT32_MAX - 1) {
		bad(err, errlen, FR_EINVAL, "capacity", (double)cap, "1 .. 2^32-2 grains");
		return NULL;
	}
	if (!(d = calloc(1, sizeof(*d))))
		return NULL;
	d->p = *p;
	d->box = *box;
	d->cap = cap;
	d->threads = p->threads > 0 ? p->threads : 1;
	double **a[] = { &d->x, &d->y, &d->z, &d->vx, &d->vy, &d->vz, &d->fx, &d->fy,
			 &d->fz, &d->wx, &d->wy, &d->wz, &d->tx, &d->ty, &d->tz, &d->r,
			 &d->m, &d->inv_m, &d->inv_i, &d->x0, &d->y0, &d->z0 };
	for (size_t k = 0; k < sizeof(a) / sizeof(a[0]); k++)
		if (!(*a[k] = calloc(cap, sizeof(double))))
			goto fail;
	if (!(d->id = calloc(cap, sizeof(uint32_t))))
		goto fail;
	return d;
fail:
	dem_free(d);
	if (err)
		snprintf(err, errlen, "dem: out of memory for %zu grains", cap);
	return NULL;
}

void
dem_free(struct dem *d)
{
	if (!d)
		return;
	double *a[] = { d->x, d->y, d->z, d->vx, d->vy, d->vz, d->fx, d->fy, d->fz,
			d->wx, d->wy, d->wz, d->tx, d->ty, d->tz, d->r, d->m, d->inv_m,
			d->inv_i, d->x0, d->y0, d->z0, d->wsh, d->wemb, d->tbuf };
	for (size_t k = 0; k < sizeof(a) / sizeof(a[0]); k++)
		free(a[k]);
	free(d->id);
	dem_nlist_free(d->pl);
	free(d);
}

static void
set_mass(struct dem *d, size_t i)
{
	double r = d->r[i], m = d->p.grain.rho * 4.0 / 3.0 * M_PI * r * r * r;

	d->m[i] = m;
	d->inv_m[i] = 1.0 / m;
	d->inv_i[i] = 1.0 / (0.4 * m * r * r);
}

int
dem_add(struct dem *d, const double x[3], const double v[3], double r)
{
	size_t i = d->n;

	if (d->prepared)
		return FR_ESTATE;
	if (i >= d->cap)
		return FR_ERANGE;
	if (!(r > 0.0) || !isfinite(r))
		return FR_EINVAL;
	for (int a = 0; a < 3; a++)
		if (!isfinite(x[a]) || !isfinite(v[a]))
			return FR_EINVAL;
	d->x[i] = x[0]; d->y[i] = x[1]; d->z[i] = x[2];
	d->vx[i] = v[0]; d->vy[i] = v[1]; d->vz[i] = v[2];
	d->r[i] = r;
	d->id[i] = (uint32_t)i;
	set_mass(d, i);
	d->n++;
	return 0;
}

int
dem_add_wall(struct dem *d, const double n[3], double off, const struct dem_material *mat)
{
	double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
	struct dem_wall *w;

	if (d->prepared)
		return FR_ESTATE;
	if (d->nwall >= DEM_MAX_WALLS)
		return FR_ERANGE;
	if (!(len > 0.0) || !isfinite(off) || check_material(mat, "wall", NULL, 0) < 0)
		return FR_EINVAL;
	w = &d->wall[d->nwall];
	memset(w, 0, sizeof(*w));
	for (int a = 0; a < 3; a++)
		w->n[a] = n[a] / len;
	w->off = off;
	w->mat = *mat;
	return d->nwall++;
}

static void
kinetic(const struct dem *d, double *kin, double *rot)
{
	double k = 0.0, q = 0.0;

	for (size_t i = 0; i < d->n; i++) {
		k += d->m[i] * (d->vx[i] * d->vx[i] + d->vy[i] * d->vy[i] + d->vz[i] * d->vz[i]);
		q += (d->wx[i] * d->wx[i] + d->wy[i] * d->wy[i] + d->wz[i] * d->wz[i]) / d->inv_i[i];
	}
	*kin = 0.5 * k;
	*rot = 0.5 * q;
}

void
dem_energy(const struct dem *d, struct dem_energy *e)
{
	kinetic(d, &e->kin, &e->rot);
	e->el_n = d->el[0];
	e->el_t = d->el[1];
	e->work = d->grav_work;
	for (int w = 0; w < d->nwall; w++)
		e->work += d->wall[w].work;
	e->balance = e->kin + e->rot + e->el_n + e->el_t - e->work;
}

void
dem_momentum(const struct dem *d, double p[3])
{
	p[0] = p[1] = p[2] = 0.0;
	for (size_t i = 0; i < d->n; i++) {
		p[0] += d->m[i] * d->vx[i];
		p[1] += d->m[i] * d->vy[i];
		p[2] += d->m[i] * d->vz[i];
	}
}

size_t
dem_contacts(const struct dem *d)
{
	const struct dem_pairs *pl = d->pl;
	size_t c = 0;

	for (size_t i = 0; i < d->n; i++)
		for (size_t k = pl->row[i]; k < pl->row[i + 1]; k++) {
			size_t j = pl->j[k];
			double dd[3] = { d->x[i] - d->x[j], d->y[i] - d->y[j], d->z[i] - d->z[j] };
			double s = 0.0, rs = d->r[i] + d->r[j];

			for (int a = 0; a < 3; a++) {
				dd[a] = dem_sep(d, a, dd[a]);
				s += dd[a] * dd[a];
			}
			c += s < rs * rs;
		}
	return c;
}

void
dem_rebase_energy(struct dem *d)
{
	struct dem_energy e;

	dem_energy(d, &e);
	d->e_ref = e.balance;
	d->e_scale = e.kin + e.rot + e.el_n + e.el_t;
	d->work_ref = e.work;
}

int
dem_prepare(struct dem *d, char *err, size_t errlen)
{
	double rmin = INFINITY;
	int rc;

	if (d->prepared)
		return FR_ESTATE;
	if (d->n == 0)
		return bad(err, errlen, FR_EINVAL, "grains", 0, "at least one");
	d->rmax = 0.0;
	for (size_t i = 0; i < d->n; i++) {
		if (d->r[i] < rmin)
			rmin = d->r[i];
		if (d->r[i] > d->rmax)
			d->rmax = d->r[i];
	}
	d->rmin_dt = rmin;
	d->dt = d->p.dt > 0.0 ? d->p.dt : d->p.dt_fraction * dem_rayleigh_dt(&d->p.grain, rmin);
	d->skin = d->p.skin > 0.0 ? d->p.skin : 0.3 * d->rmax;
	if (d->nwall > 0 && (!(d->wsh = calloc(d->cap * 3 * (size_t)d->nwall, sizeof(double)))
			     || !(d->wemb = calloc(d->cap * (size_t)d->nwall, sizeof(double)))))
		return FR_ENOMEM;
	for (int w = 0; w < d->nwall; w++)
		if (d->wall[w].hardness < 0.0 || !isfinite(d->wall[w].hardness))
			return bad(err, errlen, FR_EINVAL, "wall hardness", d->wall[w].hardness,
				   "0 (elastic) or a positive pressure in Pa");
	if (d->threads > 1
	    && !(d->tbuf = calloc((size_t)(d->threads - 1) * 6 * d->cap, sizeof(double))))
		return FR_ENOMEM;
	if ((rc = dem_nlist_init(d, err, errlen)) < 0)
		return rc;
	if ((rc = dem_nlist_build(d)) < 0)
		return rc;
	dem_forces(d, d->el);
	d->prepared = 1;
	dem_rebase_energy(d);
	return 0;
}

void
dem_scale_radii(struct dem *d, double f)
{
	double rmax = 0.0;

	for (size_t i = 0; i < d->n; i++) {
		d->r[i] *= f;
		set_mass(d, i);
		if (d->r[i] > rmax)
			rmax = d->r[i];
	}
	/* surfaces approach by at most twice the largest growth */
	if (f > 1.0)
		d->grow += rmax * (1.0 - 1.0 / f);
	d->rmax = rmax;
	d->rmin_dt *= f;
	if (d->prepared) {
		if (dem_nlist_needed(d))
			dem_nlist_build(d);
		dem_forces(d, d->el);
		dem_rebase_energy(d);
	}
}

void
dem_freeze(struct dem *d)
{
	memset(d->vx, 0, d->n * sizeof(double));
	memset(d->vy, 0, d->n * sizeof(double));
	memset(d->vz, 0, d->n * sizeof(double));
	memset(d->wx, 0, d->n * sizeof(double));
	memset(d->wy, 0, d->n * sizeof(double));
	memset(d->wz, 0, d->n * sizeof(double));
}

/* The kicks (dem_impl.h).  kick_range works on grains lo..hi-1 and needs
 * nothing of the others, so the force pass can apply the fused kick to
 * each block of grains as soon as its forces are merged, inside its own
 * parallel region.  No sum runs through the loop (gravity's work is
 * telescoped, see potential()), so it vectorises; when it drifts it
 * returns the largest squared displacement since the last rebuild (the
 * list's check, fused here instead of a pass of its own), else 0. */
double
dem_kick_range(struct dem *d, int mode, size_t lo, size_t hi)
{
	const double h = 0.5 * d->dt, dt = d->dt;
	const double gx = d->p.g[0], gy = d->p.g[1], gz = d->p.g[2];
	double *restrict x = d->x, *restrict y = d->y, *restrict z = d->z;
	double *restrict vx = d->vx, *restrict vy = d->vy, *restrict vz = d->vz;
	double *restrict wx = d->wx, *restrict wy = d->wy, *restrict wz = d->wz;
	const double *restrict fx = d->fx, *restrict fy = d->fy, *restrict fz = d->fz;
	const double *restrict tx = d->tx, *restrict ty = d->ty, *restrict tz = d->tz;
	const double *restrict im = d->inv_m, *restrict ii = d->inv_i;
	const double *restrict x0 = d->x0, *restrict y0 = d->y0, *restrict z0 = d->z0;
	/* the settling drag, applied exactly over each half step */
	const double damp = d->p.drag > 0.0 ? exp(-d->p.drag * h) : 1.0;
	double m2 = 0.0;

	if (mode == DEM_KICK_END) {
#pragma omp simd
		for (size_t i = lo; i < hi; i++) {
			vx[i] = vx[i] * damp + h * (fx[i] * im[i] + gx);
			vy[i] = vy[i] * damp + h * (fy[i] * im[i] + gy);
			vz[i] = vz[i] * damp + h * (fz[i] * im[i] + gz);
			wx[i] = wx[i] * damp + h * (tx[i] * ii[i]);
			wy[i] = wy[i] * damp + h * (ty[i] * ii[i]);
			wz[i] = wz[i] * damp + h * (tz[i] * ii[i]);
		}
		return 0.0;
	}
	/* two half kicks (fused) or one, then the drift */
	const double d2 = mode == DEM_KICK_FUSED ? damp : 1.0;
	const double h2 = mode == DEM_KICK_FUSED ? h : 0.0;

#pragma omp simd reduction(max : m2)
	for (size_t i = lo; i < hi; i++) {
		const double ax = h * (fx[i] * im[i] + gx), ay = h * (fy[i] * im[i] + gy);
		const double az = h * (fz[i] * im[i] + gz);
		const double bx = h * (tx[i] * ii[i]), by = h * (ty[i] * ii[i]);
		const double bz = h * (tz[i] * ii[i]);
		/* the first half kick is skipped when not fused: v*1 + 0 */
		const double ux = vx[i] * d2 + (h2 > 0.0 ? ax : 0.0);
		const double uy = vy[i] * d2 + (h2 > 0.0 ? ay : 0.0);
		const double uz = vz[i] * d2 + (h2 > 0.0 ? az : 0.0);
		const double qx = wx[i] * d2 + (h2 > 0.0 ? bx : 0.0);
		const double qy = wy[i] * d2 + (h2 > 0.0 ? by : 0.0);
		const double qz = wz[i] * d2 + (h2 > 0.0 ? bz : 0.0);
		const double nx = ux * damp + ax, ny = uy * damp + ay, nz = uz * damp + az;

		vx[i] = nx;
		vy[i] = ny;
		vz[i] = nz;
		wx[i] = qx * damp + bx;
		wy[i] = qy * damp + by;
		wz[i] = qz * damp + bz;
		const double px = x[i] + dt * nx, py = y[i] + dt * ny, pz = z[i] + dt * nz;
		const double ex = px - x0[i], ey = py - y0[i], ez = pz - z0[i];
		const double s2 = ex * ex + ey * ey + ez * ez;

		x[i] = px;
		y[i] = py;
		z[i] = pz;
		m2 = s2 > m2 ? s2 : m2;
	}
	return m2;
}

/* A kick of every grain, in equal blocks per thread. */
static double
kick(struct dem *d, int mode)
{
	const size_t n = d->n;
	const int nt = d->threads;
	double part[64] = { 0 }, mx = 0.0;

#pragma omp parallel num_threads(nt) if (nt > 1)
	{
		int t = 0, T = 1;
#ifdef _OPENMP
		t = omp_get_thread_num();
		T = omp_get_num_threads();
#endif
		part[t] = dem_kick_range(d, mode, n * (size_t)t / (size_t)T,
					 n * (size_t)(t + 1) / (size_t)T);
	}
	for (int t = 0; t < nt; t++)
		mx = part[t] > mx ? part[t] : mx;
	return mx;
}

/* Gravity's potential term sum m g . x.  Its work over a run of steps is
 * the change of this sum (the drift is exact: m g . dx per step), so the
 * step loop needs no running sum; the account is closed before anything
 * moves grains without a drift (the periodic wrap of a rebuild) or changes
 * m or g (between runs). */
static double
potential(const struct dem *d)
{
	const double gx = d->p.g[0], gy = d->p.g[1], gz = d->p.g[2];
	double s = 0.0;

	if (gx == 0.0 && gy == 0.0 && gz == 0.0)
		return 0.0;
	for (size_t i = 0; i < d->n; i++)
		s += d->m[i] * (gx * d->x[i] + gy * d->y[i] + gz * d->z[i]);
	return s;
}

static int
check_energy(struct dem *d, char *err, size_t errlen)
{
	struct dem_energy e;
	double scale;

	dem_energy(d, &e);
	scale = d->e_scale + fabs(e.work - d->work_ref);
	if (!isfinite(e.balance) || e.balance - d->e_ref > GROWTH * scale + 1e-300) {
		if (err)
			snprintf(err, errlen, "unstable: the energy balance rose from %.6g J "
				 "to %.6g J (scale %.3g J) by step %ld with no source; "
				 "dt = %.4g s (%.3g of the Rayleigh step) is too long",
				 d->e_ref, e.balance, scale, d->step, d->dt,
				 d->dt / dem_rayleigh_dt(&d->p.grain, d->rmin_dt));
		return FR_ERANGE;
	}
	return 0;
}

int
dem_run(struct dem *d, long steps, char *err, size_t errlen)
{
	int rc, pending = 0;   /* pending: the last step's end kick is owed */
	double pot0, mx = 0.0;
	int kicked = 0;        /* the force pass has done the next fused kick */

	if (!d->prepared)
		return FR_ESTATE;
	pot0 = potential(d);
	for (long s = 0; s < steps; s++) {
		double moved[DEM_MAX_WALLS];

		if (!kicked)
			mx = kick(d, pending ? DEM_KICK_FUSED : DEM_KICK_START);
		for (int w = 0; w < d->nwall; w++) {
			struct dem_wall *W = &d->wall[w];

			moved[w] = W->vel * d->dt;
			if (moved[w] != 0.0) {
				/* the force on the grains (-force on the wall) along the
				 * move: half of it at the old force here, half at the
				 * new one after the force pass (the trapezoid, below) */
				W->work -= 0.5 * (W->force[0] * W->n[0] + W->force[1] * W->n[1]
						  + W->force[2] * W->n[2]) * moved[w];
				W->off += moved[w];
			}
		}
		if (dem_nlist_needed_after(d, mx)) {
			d->grav_work += potential(d) - pot0;
			if ((rc = dem_nlist_build(d)) < 0) {
				if (err)
					snprintf(err, errlen, "dem: out of memory for the neighbour list");
				return rc;
			}
			pot0 = potential(d);
		}
		/* the elastic energy only where it is read: at the checks and at
		 * the end of the run, where the end kick is done on its own; on the
		 * other steps the force pass goes on into the next step's fused
		 * kick (one parallel region a step instead of two) */
		const int last = (d->step + 1) % CHECK == 0 || s == steps - 1;

		kicked = !last;
		mx = dem_forces_kick(d, last ? d->el : NULL, kicked);
		for (int w = 0; w < d->nwall; w++) {
			struct dem_wall *W = &d->wall[w];

			/* The wall's work over the move by the trapezoid, the mean of
			 * the force before and after it (the drift moves grains and
			 * wall together, so this is the account the integrator's
			 * energy keeps).  At the old force alone it is only first
			 * order: loading or unloading, it misses half of dF dx every
			 * step, always so that the grains seem to hold more than was
			 * put in, and a servo platen hunting about its target made
			 * the balance rise "with no source".  dem stress case
			 * 0xb15f38f3bf901dcc: by step 30000 of its first try the old
			 * account had the platen put in 4.03e-6 J, the trapezoid
			 * 7.26e-6 J, on the same grains (kinetic and elastic
			 * energies bit for bit the same), and the case was refused
			 * at 2.0e-7 J of "gain" against a scale of 2.0e-6 J. */
			if (moved[w] != 0.0)
				W->work -= 0.5 * (W->force[0] * W->n[0] + W->force[1] * W->n[1]
						  + W->force[2] * W->n[2]) * moved[w];
			if (W->servo_stress > 0.0) {
				double e = (W->servo_stress - dem_wall_stress(d, w))
					   / (0.1 * W->servo_stress);

				W->vel = W->servo_vmax * (e > 1.0 ? 1.0 : e < -1.0 ? -1.0 : e);
			}
		}
		pending = 1;
		d->step++;
		if (d->step % CHECK == 0) {
			kick(d, DEM_KICK_END);
			pending = 0;
			d->grav_work += potential(d) - pot0;
			pot0 = potential(d);
			if ((rc = check_energy(d, err, errlen)) < 0)
				return rc;
		}
	}
	if (pending)
		kick(d, DEM_KICK_END);
	d->grav_work += potential(d) - pot0;
	return check_energy(d, err, errlen);
}

static int
cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;

	return (x > y) - (x < y);
}

int
dem_wall_embedment(const struct dem *d, int w, struct dem_embed *out)
{
	double *v;
	size_t k = 0;

	memset(out, 0, sizeof(*out));
	if (w < 0 || w >= d->nwall || !d->wemb)
		return FR_EINVAL;
	if (!(v = malloc(d->n * sizeof(double) + 8)))
		return FR_ENOMEM;
	for (size_t i = 0; i < d->n; i++) {
		double e = d->wemb[i * (size_t)d->nwall + (size_t)w];

		if (e > 0.0) {
			v[k++] = e;
			out->mean += e;
		}
	}
	if (k > 0) {
		qsort(v, k, sizeof(double), cmp_double);
		out->count = k;
		out->mean /= (double)k;
		out->p10 = v[(size_t)floor(0.1 * (double)(k - 1) + 0.5)];
		out->p90 = v[(size_t)floor(0.9 * (double)(k - 1) + 0.5)];
		out->max = v[k - 1];
	}
	free(v);
	return 0;
}

double
dem_wall_stress(const struct dem *d, int w)
{
	const struct dem_wall *W = &d->wall[w];
	double a = W->servo_area > 0.0 ? W->servo_area : 1.0;

	return -(W->force[0] * W->n[0] + W->force[1] * W->n[1] + W->force[2] * W->n[2]) / a;
}

int
dem_servo(struct dem *d, int w, double target, double area, double vmax,
	  long max_steps, long *steps, char *err, size_t errlen)
{
	struct dem_wall *W;
	const long win = 200;   /* sampled every 10 steps */
	int rc;

	*steps = 0;
	if (w < 0 || w >= d->nwall || !(target > 0.0) || !(area > 0.0) || !(vmax > 0.0))
		return bad(err, errlen, FR_EINVAL, "servo target", target,
			   "a wall, a positive stress, area and speed");
	W = &d->wall[w];
	W->servo_stress = target;
	W->servo_area = area;
	W->servo_vmax = vmax;
	dem_rebase_energy(d);
	while (*steps < max_steps) {
		double mean = 0.0;
		struct dem_energy e;

		for (long s = 0; s < win; s += 10) {
			if ((rc = dem_run(d, 10, err, errlen)) < 0)
				goto out;
			mean += dem_wall_stress(d, w);
		}
		*steps += win;
		mean /= (double)(win / 10);
		dem_energy(d, &e);
		if (fabs(mean - target) < 0.01 * target
		    && e.kin + e.rot < 1e-3 * (e.el_n + e.el_t)) {
			rc = 0;
			goto out;
		}
	}
	rc = FR_ERANGE;
	if (err)
		snprintf(err, errlen, "dem: the platen did not settle at %.4g Pa in %ld steps "
			 "(stress now %.4g Pa)", target, max_steps, dem_wall_stress(d, w));
out:
	W->servo_stress = 0.0;
	W->vel = 0.0;
	return rc;
}
