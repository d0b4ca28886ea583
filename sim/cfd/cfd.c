/* cfd.c -- the grid, the cell resistivities and the pressure solve
 * (finite volumes, harmonic faces, SGS-preconditioned conjugate gradients,
 * Picard for the Forchheimer terms). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cfd.h"
#include "err.h"

#include "cfd_impl.h"

static int
fail(char *err, size_t errlen, int code, const char *msg)
{
	if (err)
		snprintf(err, errlen, "%s", msg);
	return code;
}

size_t cfd_ncells(const struct cfd *c) { return c->nc; }
const double *cfd_alpha(const struct cfd *c) { return c->alpha; }
const double *cfd_pressure(const struct cfd *c) { return c->p; }
const double *cfd_perm(const struct cfd *c) { return c->kd; }

void
cfd_free(struct cfd *c)
{
	if (!c)
		return;
	double *bufs[] = { c->alpha, c->dcell, c->res, c->kd, c->ksolved, c->speed,
			   c->p, c->b, c->r, c->z, c->dir, c->adir, c->diag, c->tn,
			   c->tin, c->tout, c->kf };
	for (size_t i = 0; i < sizeof bufs / sizeof bufs[0]; i++)
		free(bufs[i]);
	free(c->nb);
	cfd_mg_free(c);
	cfd_brink_free(c);
	free(c);
}

static int
check_params(const struct cfd_params *p, char *err, size_t errlen)
{
	char msg[FR_ERRLEN];

	for (int a = 0; a < 3; a++) {
		if (p->n[a] < 1 || p->n[a] > 1 << 20 || !(p->hi[a] > p->lo[a])
		    || !isfinite(p->lo[a]) || !isfinite(p->hi[a])) {
			snprintf(msg, sizeof msg, "cfd: axis %d: %d cells over [%g, %g] m; "
				 "expected 1..2^20 cells over hi > lo", a, p->n[a], p->lo[a], p->hi[a]);
			return fail(err, errlen, FR_EINVAL, msg);
		}
	}
	if (!(p->mu > 0.0) || !(p->rho > 0.0) || !isfinite(p->mu) || !isfinite(p->rho)) {
		snprintf(msg, sizeof msg, "cfd: mu = %g Pa s, rho = %g kg/m3; expected both > 0",
			 p->mu, p->rho);
		return fail(err, errlen, FR_EINVAL, msg);
	}
	if (!isfinite(p->p_in) || !isfinite(p->p_out) || p->p_in == p->p_out) {
		snprintf(msg, sizeof msg, "cfd: p_in = %g Pa, p_out = %g Pa; expected finite "
			 "and different", p->p_in, p->p_out);
		return fail(err, errlen, FR_EINVAL, msg);
	}
	if (p->drag < CFD_DRAG_ERGUN_WENYU || p->drag > CFD_DRAG_DIFELICE
	    || (p->frac != CFD_FRAC_POINTS && p->frac != CFD_FRAC_OVERLAP)) {
		snprintf(msg, sizeof msg, "cfd: drag %d, fraction %d; expected a known closure "
			 "and method", (int)p->drag, (int)p->frac);
		return fail(err, errlen, FR_EINVAL, msg);
	}
	if (!(p->smooth >= 0.0) || !isfinite(p->smooth)) {
		snprintf(msg, sizeof msg, "cfd: smooth = %g m; expected >= 0 (0: none)", p->smooth);
		return fail(err, errlen, FR_EINVAL, msg);
	}
	if (!(p->mu_eff >= 0.0) || !isfinite(p->mu_eff) || (p->brinkman != 0 && p->brinkman != 1)) {
		snprintf(msg, sizeof msg, "cfd: brinkman %d, mu_eff = %g Pa s; expected 0 or 1 "
			 "and mu_eff >= 0 (0: mu)", p->brinkman, p->mu_eff);
		return fail(err, errlen, FR_EINVAL, msg);
	}
	if (p->n_points < 0 || p->cg_tol < 0.0 || p->cg_maxit < 0 || p->resolve_tol < 0.0
	    || p->min_cell_d < 0.0) {
		snprintf(msg, sizeof msg, "cfd: n_points %d, cg_tol %g, cg_maxit %d, resolve_tol "
			 "%g, min_cell_d %g; expected none negative", p->n_points, p->cg_tol,
			 p->cg_maxit, p->resolve_tol, p->min_cell_d);
		return fail(err, errlen, FR_EINVAL, msg);
	}
	return 0;
}

struct cfd *
cfd_new(const struct cfd_params *p, char *err, size_t errlen)
{
	struct cfd *c;
	double hmin = INFINITY;

	if (check_params(p, err, errlen))
		return NULL;
	c = calloc(1, sizeof *c);
	if (!c) {
		fail(err, errlen, FR_ENOMEM, "cfd: out of memory");
		return NULL;
	}
	c->prm = *p;
	if (!c->prm.n_points) c->prm.n_points = 64;
	if (!c->prm.cg_tol) c->prm.cg_tol = 1e-10;
	if (!c->prm.resolve_tol) c->prm.resolve_tol = 0.01;
	if (!c->prm.min_cell_d) c->prm.min_cell_d = 2.0;
	c->vcell = 1.0;
	for (int a = 0; a < 3; a++) {
		c->n[a] = p->n[a];
		c->h[a] = (p->hi[a] - p->lo[a]) / p->n[a];
		c->vcell *= c->h[a];
		hmin = fmin(hmin, c->h[a]);
	}
	for (int a = 0; a < 3; a++)
		c->area[a] = c->vcell / c->h[a];
	/* Darcy mode, the Brinkman stand-in: no cell is more permeable than a
	 * slot as wide as the cell.  Brinkman mode: no cap, only a floor on R
	 * a million times below the shear of the box's widest span, which
	 * keeps K definite in a box open and periodic across the flow. */
	c->hmin = hmin;
	c->kcap = hmin * hmin / 12.0;
	c->kmax = c->kcap;
	c->mu_e = p->mu_eff > 0.0 ? p->mu_eff : p->mu;
	if (p->brinkman) {
		double lmax = 0.0;
		for (int a = 0; a < 3; a++)
			lmax = fmax(lmax, p->hi[a] - p->lo[a]);
		c->kmax = 1e6 * lmax * lmax;
	}
	c->nc = (size_t)c->n[0] * (size_t)c->n[1] * (size_t)c->n[2];
	c->nyz = (size_t)c->n[1] * (size_t)c->n[2];
	if (!c->prm.cg_maxit)
		c->prm.cg_maxit = (int)(c->nc < 100000000 ? 10 * c->nc + 100 : 1000000000);
	double **bufs[] = { &c->alpha, &c->dcell, &c->res, &c->kd, &c->ksolved, &c->speed,
			    &c->p, &c->b, &c->r, &c->z, &c->dir, &c->adir, &c->diag };
	int ok = 1;
	for (size_t i = 0; i < sizeof bufs / sizeof bufs[0]; i++)
		ok &= (*bufs[i] = calloc(c->nc, sizeof(double))) != NULL;
	ok &= (c->kf = malloc(c->nc * sizeof(double))) != NULL;
	ok &= (c->tn = calloc(c->nc * NSLOT, sizeof(double))) != NULL;
	ok &= (c->nb = calloc(c->nc * NSLOT, sizeof(int))) != NULL;
	ok &= (c->tin = calloc(c->nyz, sizeof(double))) != NULL;
	ok &= (c->tout = calloc(c->nyz, sizeof(double))) != NULL;
	ok &= cfd_mg_alloc(c) == 0;
	if (ok && p->brinkman)
		ok &= cfd_brink_alloc(c) == 0;
	if (!ok) {
		cfd_free(c);
		fail(err, errlen, FR_ENOMEM, "cfd: out of memory");
		return NULL;
	}
	for (size_t i = 0; i < c->nc; i++) {
		c->alpha[i] = 1.0;
		c->speed[i] = 0.0;
		c->kf[i] = 1.0;
	}
	return c;
}

/* Resistivity of one cell at its current speed, floored at mu / kmax
 * (the slot cap in the Darcy mode, a floor far below any wall's shear in
 * the Brinkman mode). */
double
cfd_cell_res(const struct cfd *c, size_t i, double u)
{
	double rs = cfd_drag_resistivity(c->prm.drag, c->alpha[i], c->dcell[i],
					 c->prm.mu, c->prm.rho, u) / c->kf[i];
	double rmin = c->prm.mu / c->kmax;

	return rs > rmin ? rs : rmin;
}

/* Adopt alpha/d from the given arrays; 1 if k moved past resolve_tol. */
static int
adopt(struct cfd *c, const double *alpha, const double *d, double d0, const double *kf)
{
	int due = !c->solved;

	for (size_t i = 0; i < c->nc; i++) {
		c->alpha[i] = alpha[i];
		c->dcell[i] = d ? d[i] : d0;
		c->kf[i] = kf ? kf[i] : 1.0;
		c->kd[i] = c->prm.mu / cfd_cell_res(c, i, 0.0);
		if (c->solved && fabs(c->kd[i] / c->ksolved[i] - 1.0) > c->prm.resolve_tol)
			due = 1;
	}
	return due;
}

int
cfd_set_fraction_k(struct cfd *c, const double *alpha, const double *d, double d0,
		   const double *kf, char *err, size_t errlen)
{
	char msg[FR_ERRLEN];

	for (size_t i = 0; i < c->nc; i++) {
		double di = d ? d[i] : d0;
		if (!(alpha[i] > 0.0 && alpha[i] <= 1.0) || !(di > 0.0) || !isfinite(di)) {
			snprintf(msg, sizeof msg, "cfd: cell %zu: alpha = %g, d = %g m; expected "
				 "alpha in (0, 1] and d > 0", i, alpha[i], di);
			return fail(err, errlen, FR_EINVAL, msg);
		}
		if (kf && !(kf[i] > 0.0 && kf[i] <= 1.0)) {
			snprintf(msg, sizeof msg, "cfd: cell %zu: permeability factor %g; expected "
				 "in (0, 1]", i, kf[i]);
			return fail(err, errlen, FR_EINVAL, msg);
		}
	}
	return adopt(c, alpha, d, d0, kf);
}

int
cfd_set_fraction(struct cfd *c, const double *alpha, const double *d, double d0,
		 char *err, size_t errlen)
{
	return cfd_set_fraction_k(c, alpha, d, d0, NULL, err, errlen);
}

/* The fraction filtered to a width independent of the grid: the cell
 * average is already a box filter of variance h^2 / 12 on each axis, so a
 * Gaussian of variance sig_a^2 = smooth^2 - h_a^2 / 12 is added on top
 * (none on an axis whose cells are wider than that), making the total
 * smooth^2 on every grid.  It is explicit diffusion of the solid fraction
 * s = 1 - alpha and of s / d (so that d stays the Sauter mean) with
 * D_a t = sig_a^2 / 2, in equal steps within the explicit limit
 * sum_a D_a dt / h_a^2 <= 1/2.  Each step moves solid between
 * neighbours in flux form, so the solid volume is kept to round-off, and
 * is a convex combination of neighbours, so alpha stays in range.  No flux
 * through a wall or port face; periodic axes wrap.  Works in place (alpha
 * and d hold s and s / d meanwhile); c->dir and c->adir are scratch. */
static void
smooth(struct cfd *c, double *alpha, double *d)
{
	double *s = alpha, *w = d, *ns = c->dir, *nw = c->adir, f[3], sum = 0.0;
	const long st[3] = { 1, c->n[0], (long)c->n[0] * c->n[1] };

	for (int a = 0; a < 3; a++) {
		double var = c->prm.smooth * c->prm.smooth - c->h[a] * c->h[a] / 12.0;
		f[a] = var > 0.0 ? 0.5 * var / (c->h[a] * c->h[a]) : 0.0;
		sum += f[a];
	}
	if (sum == 0.0)
		return;
	int steps = (int)ceil(sum / 0.5);
	for (int a = 0; a < 3; a++)
		f[a] /= steps;
	for (size_t i = 0; i < c->nc; i++) {
		double si = 1.0 - alpha[i];
		w[i] = d[i] > 0.0 ? si / d[i] : 0.0;
		s[i] = si;
	}
	for (int it = 0; it < steps; it++) {
		for (size_t i = 0; i < c->nc; i++) {
			ns[i] = s[i];
			nw[i] = w[i];
		}
		for (int a = 0; a < 3; a++) {
			int wrap = c->prm.periodic[a] && c->n[a] > 1;
			for (size_t i = 0; i < c->nc; i++) {
				int ia = (int)((i / (size_t)st[a]) % (size_t)c->n[a]);
				long j;
				if (ia + 1 < c->n[a])
					j = (long)i + st[a];
				else if (wrap)
					j = (long)i - st[a] * (c->n[a] - 1);
				else
					continue;
				double fs = f[a] * (s[i] - s[j]), fw = f[a] * (w[i] - w[j]);
				ns[i] -= fs; ns[j] += fs;
				nw[i] -= fw; nw[j] += fw;
			}
		}
		for (size_t i = 0; i < c->nc; i++) {
			s[i] = ns[i];
			w[i] = nw[i];
		}
	}
	for (size_t i = 0; i < c->nc; i++) {
		double si = s[i], wi = w[i];
		d[i] = wi > 0.0 ? si / wi : 0.0;
		alpha[i] = fmin(1.0, fmax(CFD_ALPHA_MIN, 1.0 - si));
	}
}

int
cfd_update_porosity(struct cfd *c, const struct cfd_pack *pk, char *err, size_t errlen)
{
	char msg[FR_ERRLEN];
	double s2 = 0.0, s3 = 0.0, d32, hmin = INFINITY;
	int rc;

	for (int a = 0; a < 3; a++) {
		double tol = 1e-12 * (c->prm.hi[a] - c->prm.lo[a]);
		if (fabs(pk->lo[a] - c->prm.lo[a]) > tol || fabs(pk->hi[a] - c->prm.hi[a]) > tol
		    || !pk->periodic[a] != !c->prm.periodic[a]) {
			snprintf(msg, sizeof msg, "cfd: pack axis %d is [%g, %g] m%s; expected the "
				 "grid's [%g, %g] m%s", a, pk->lo[a], pk->hi[a],
				 pk->periodic[a] ? " periodic" : "", c->prm.lo[a], c->prm.hi[a],
				 c->prm.periodic[a] ? " periodic" : "");
			return fail(err, errlen, FR_EINVAL, msg);
		}
		hmin = fmin(hmin, c->h[a]);
	}
	for (size_t i = 0; i < pk->n; i++) {
		s2 += pk->r[i] * pk->r[i];
		s3 += pk->r[i] * pk->r[i] * pk->r[i];
	}
	d32 = s2 > 0.0 ? 2.0 * s3 / s2 : 0.0;
	if (hmin < c->prm.min_cell_d * d32) {
		snprintf(msg, sizeof msg, "cfd: smallest cell side %g m is %.3g grain diameters "
			 "(d32 = %g m); expected >= %g", hmin, hmin / d32, d32, c->prm.min_cell_d);
		return fail(err, errlen, FR_EINVAL, msg);
	}
	/* r and z are the solver's scratch, free between solves */
	rc = cfd_fraction(pk, c->n, c->prm.frac, c->prm.n_points, c->r, c->z, err, errlen);
	if (rc)
		return rc;
	if (c->prm.smooth > 0.0)
		smooth(c, c->r, c->z);
	for (size_t i = 0; i < c->nc; i++)
		if (!(c->z[i] > 0.0))
			c->z[i] = d32 > 0.0 ? d32 : 1.0;
	return adopt(c, c->r, c->z, 0.0, NULL);
}
