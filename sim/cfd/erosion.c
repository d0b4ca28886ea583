/* erosion.c -- the slab faces' loose fines, released by the wall shear
 * (erosion.h has the law and its sources). */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "err.h"
#include "erosion.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

struct erosion {
	struct erosion_params p;
	size_t nw;            /* wall cells, 2 nx ny */
	double area;          /* m2 of face per wall cell */
	double tau_c;         /* Pa, tau_c of the median fine */
	double *share;        /* per wall cell: the share released so far */
	double wait;          /* kg released, not yet a whole parcel (all cells) */
	double released, eroded, tau_max, share_max, tau_mean, tau_first;
	uint64_t parcels;
};

double
erosion_adhesion(double d, double hamaker, double z0)
{
	if (!(d > 0) || !(z0 > 0) || !(hamaker >= 0))
		return 0.0;
	return hamaker * d / (12.0 * z0 * z0);
}

double
erosion_contact_radius(double d, double f_adh, double e1, double nu1, double e2, double nu2)
{
	if (!(d > 0) || !(f_adh > 0) || !(e1 > 0) || !(e2 > 0))
		return 0.0;
	double es = 1.0 / ((1.0 - nu1 * nu1) / e1 + (1.0 - nu2 * nu2) / e2);
	double k = 4.0 / 3.0 * es;
	return cbrt(f_adh * 0.5 * d / k);
}

static double
ham(const struct erosion_params *p)
{
	return p->hamaker > 0 ? p->hamaker : 1e-20;
}

static double
zz(const struct erosion_params *p)
{
	return p->z0 > 0 ? p->z0 : 0.4e-9;
}

double
erosion_tau_crit(const struct erosion_params *p, double d)
{
	if (!p || !(d > 0))
		return 0.0;
	double a = 0.5 * d, fa = erosion_adhesion(d, ham(p), zz(p));
	double ac = erosion_contact_radius(d, fa, p->e_fine, p->nu_fine, p->e_wall, p->nu_wall);
	return fa * ac / (EROSION_CM * M_PI * a * a * a);
}

double
erosion_share(const struct erosion_params *p, double tau)
{
	if (!p || !(tau > 0) || !(p->d_m > 0))
		return 0.0;
	double tc = erosion_tau_crit(p, p->d_m);
	if (!(tc > 0))
		return 1.0;     /* no adhesion: everything goes */
	/* tau_c ~ d^(-4/3): the fines above d_c = d_m (tc / tau)^(3/4) go */
	double lnr = 0.75 * log(tc / tau);
	if (!(p->sigma_g > 1.0))
		return lnr <= 0.0 ? 1.0 : 0.0;
	return 0.5 * erfc(lnr / (sqrt(2.0) * log(p->sigma_g)));
}

double
erosion_wall_shear(double alpha, double d, double grad_p)
{
	if (!(alpha > 0 && alpha < 1) || !(d > 0) || !isfinite(grad_p))
		return 0.0;
	return alpha * d / (6.0 * (1.0 - alpha)) * fabs(grad_p);
}

struct erosion *
erosion_new(const struct erosion_params *p, char *err, size_t errlen)
{
	struct erosion *e;

	if (!p) {
		fr_fail(err, errlen, FR_EINVAL, "erosion: no parameters");
		return NULL;
	}
	for (int a = 0; a < 3; a++)
		if (p->n[a] < 1 || !(p->hi[a] > p->lo[a])) {
			fr_fail(err, errlen, FR_EINVAL, "erosion: grid axis %d of %d cells over [%g, "
			     "%g] m; expected >= 1 cell over a positive extent", a, p->n[a],
			     p->lo[a], p->hi[a]);
			return NULL;
		}
	if (!(p->d_m > 0) || !(p->sigma_g >= 1.0) || !isfinite(p->sigma_g)
	    || !(p->inventory >= 0) || !isfinite(p->inventory) || !(p->e_fine > 0)
	    || !(p->e_wall > 0) || !(p->nu_fine >= 0 && p->nu_fine < 0.5)
	    || !(p->nu_wall >= 0 && p->nu_wall < 0.5) || p->hamaker < 0 || p->z0 < 0) {
		fr_fail(err, errlen, FR_EINVAL, "erosion: median %g m, sigma_g %g, inventory %g "
		     "kg/m2, moduli %g and %g Pa, Poisson %g and %g; expected d > 0, sigma_g >= "
		     "1, inventory >= 0, moduli > 0, Poisson in [0, 0.5)", p->d_m, p->sigma_g,
		     p->inventory, p->e_fine, p->e_wall, p->nu_fine, p->nu_wall);
		return NULL;
	}
	if (!(e = calloc(1, sizeof(*e)))) {
		fr_fail(err, errlen, FR_ENOMEM, "erosion: out of memory");
		return NULL;
	}
	e->p = *p;
	e->nw = 2 * (size_t)p->n[0] * (size_t)p->n[1];
	e->area = (p->hi[0] - p->lo[0]) / p->n[0] * (p->hi[1] - p->lo[1]) / p->n[1];
	e->tau_c = erosion_tau_crit(p, p->d_m);
	e->share = calloc(e->nw, sizeof(double));
	if (!e->share) {
		erosion_free(e);
		fr_fail(err, errlen, FR_ENOMEM, "erosion: out of memory for %zu wall cells",
		     2 * (size_t)p->n[0] * (size_t)p->n[1]);
		return NULL;
	}
	return e;
}

void
erosion_free(struct erosion *e)
{
	if (!e)
		return;
	free(e->share);
	free(e);
}

size_t
erosion_nwall(const struct erosion *e)
{
	return e ? e->nw : 0;
}

size_t
erosion_wall_cell(const struct erosion *e, size_t w, int *top)
{
	size_t nxy = e->nw / 2;
	int t = w >= nxy;

	if (top)
		*top = t;
	return (w % nxy) + (t ? nxy * (size_t)(e->p.n[2] - 1) : 0);
}

long
erosion_release(struct erosion *e, const double *tau, double m_parcel, long *parcels,
		char *err, size_t errlen)
{
	long n = 0;

	if (!e || !tau || !parcels || !(m_parcel > 0) || !isfinite(m_parcel))
		return fr_fail(err, errlen, FR_EINVAL, "erosion: release with parcels of %g kg; "
			    "expected the shear, the counts and a parcel mass > 0", m_parcel);
	for (size_t w = 0; w < e->nw; w++)
		if (!(tau[w] >= 0) || !isfinite(tau[w]))
			return fr_fail(err, errlen, FR_EINVAL, "erosion: wall shear %g Pa at wall "
				    "cell %zu; expected >= 0", tau[w], w);
	e->tau_mean = 0.0;
	for (size_t w = 0; w < e->nw; w++) {
		double f = erosion_share(&e->p, tau[w]), k;

		e->tau_mean += tau[w] / (double)e->nw;
		if (tau[w] > e->tau_max)
			e->tau_max = tau[w];
		if (f > e->share[w]) {
			double dm = (f - e->share[w]) * e->p.inventory * e->area;

			e->share[w] = f;
			e->wait += dm;
			e->released += dm;
			if (f > e->share_max)
				e->share_max = f;
		}
		/* whole parcels of the running sum, where it crosses each
		 * m_parcel: the remainder (under one parcel in all) goes on to
		 * the next cell and the next call.  Per cell it waited, under one
		 * parcel in each: with 1280 wall cells and 3 ng parcels that held
		 * 15 % of the V6 skin back at 300 mL/min. */
		k = floor(e->wait / m_parcel + 1e-9);
		parcels[w] = (long)k;
		if (k > 0) {
			e->wait = fmax(0.0, e->wait - k * m_parcel);
			e->eroded += k * m_parcel;
			e->parcels += (uint64_t)k;
			n += (long)k;
		}
	}
	if (!(e->tau_first > 0.0))
		e->tau_first = e->tau_mean;
	return n;
}

void
erosion_books(const struct erosion *e, struct erosion_books *b)
{
	memset(b, 0, sizeof(*b));
	if (!e)
		return;
	b->inventory = e->p.inventory * e->area * (double)e->nw;
	b->released = e->released;
	b->eroded = e->eroded;
	b->waiting = e->wait;
	b->tau_mean = e->tau_mean;
	b->tau_first = e->tau_first;
	b->parcels = e->parcels;
	b->tau_max = e->tau_max;
	b->share_max = e->share_max;
}
