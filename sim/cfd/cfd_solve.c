/* cfd_solve.c -- assembly of the pressure system, the conjugate-gradient
 * loop that every solve of sim/cfd runs (cfd_cg_solve, with the caller's
 * operator and preconditioner: here the Darcy matrix with SGS or the
 * multigrid V-cycle), the Picard loop of the Forchheimer terms, and the
 * port fluxes reduced to a conductivity. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "cfd.h"
#include "cfd_impl.h"
#include "err.h"

/* Face transmissibility between cells of resistivity ra, rb across a face
 * of this area at centre spacing h: harmonic mean of the permeabilities. */
static double
face_t(double area, double h, double ra, double rb)
{
	return 2.0 * area / (h * (ra + rb));
}

static void
slot(struct cfd *c, size_t i, int s, long nb, int axis)
{
	c->nb[i * NSLOT + s] = (int)nb;
	c->tn[i * NSLOT + s] = nb < 0 ? 0.0
		: face_t(c->area[axis], c->h[axis], c->res[i], c->res[(size_t)nb]);
}

/* Rows of A p = b: A has diag on the diagonal and -tn in the slots; the
 * ports put their half-cell transmissibility on diag and into b. */
static void
assemble(struct cfd *c)
{
	const int nx = c->n[0], ny = c->n[1], nz = c->n[2];
	const long sy = nx, sz = (long)nx * ny;
	const int py = c->prm.periodic[1] && ny > 1, pz = c->prm.periodic[2] && nz > 1;

	for (int k = 0; k < nz; k++)
	for (int j = 0; j < ny; j++)
	for (int i = 0; i < nx; i++) {
		size_t id = (size_t)i + (size_t)sy * ((size_t)j + (size_t)ny * (size_t)k);
		long  ci = (long)id;
		size_t yz = (size_t)j + (size_t)ny * (size_t)k;
		double d = 0.0;

		slot(c, id, 0, i > 0 ? ci - 1 : -1, 0);
		slot(c, id, 1, i < nx - 1 ? ci + 1 : -1, 0);
		slot(c, id, 2, j > 0 ? ci - sy : py ? ci + (ny - 1) * sy : -1, 1);
		slot(c, id, 3, j < ny - 1 ? ci + sy : py ? ci - (ny - 1) * sy : -1, 1);
		slot(c, id, 4, k > 0 ? ci - sz : pz ? ci + (nz - 1) * sz : -1, 2);
		slot(c, id, 5, k < nz - 1 ? ci + sz : pz ? ci - (nz - 1) * sz : -1, 2);
		for (int s = 0; s < NSLOT; s++)
			d += c->tn[id * NSLOT + s];
		c->b[id] = 0.0;
		if (i == 0) {
			c->tin[yz] = 2.0 * c->area[0] / (c->h[0] * c->res[id]);
			d += c->tin[yz];
			c->b[id] += c->tin[yz] * (c->prm.p_in - c->prm.p_out);
		}
		if (i == nx - 1) {
			c->tout[yz] = 2.0 * c->area[0] / (c->h[0] * c->res[id]);
			d += c->tout[yz];
			/* the unknown is p - p_out, so the outlet adds nothing to b */
		}
		c->diag[id] = d;
	}
}

static void
matvec(const struct cfd *c, const double *v, double *out)
{
	for (size_t i = 0; i < c->nc; i++) {
		double s = c->diag[i] * v[i];
		for (int k = 0; k < NSLOT; k++) {
			int nb = c->nb[i * NSLOT + k];
			if (nb >= 0)
				s -= c->tn[i * NSLOT + k] * v[nb];
		}
		out[i] = s;
	}
}

/* z = M^-1 r with M = (D + L) D^-1 (D + L^T), L the part of A below the
 * diagonal in cell order: one forward and one backward Gauss-Seidel sweep.
 * M is symmetric positive definite, as conjugate gradients needs. */
static void
precond(const struct cfd *c, const double *r, double *z)
{
	for (size_t i = 0; i < c->nc; i++) {
		double s = r[i];
		for (int k = 0; k < NSLOT; k++) {
			int nb = c->nb[i * NSLOT + k];
			if (nb >= 0 && (size_t)nb < i)
				s += c->tn[i * NSLOT + k] * z[nb];
		}
		z[i] = s / c->diag[i];
	}
	for (size_t i = c->nc; i-- > 0;) {
		double s = 0.0;
		for (int k = 0; k < NSLOT; k++) {
			int nb = c->nb[i * NSLOT + k];
			if (nb >= 0 && (size_t)nb > i)
				s += c->tn[i * NSLOT + k] * z[nb];
		}
		z[i] += s / c->diag[i];
	}
}

void
cfd_apply_precond(void *ctx, const double *r, double *z)
{
	const struct cfd *c = ctx;

	if (c->prm.precond == CFD_PRECOND_MG)
		cfd_mg_apply(c, r, z);
	else
		precond(c, r, z);
}

double
cfd_dot(const double *a, const double *b, size_t n)
{
	double s = 0.0;

	for (size_t i = 0; i < n; i++)
		s += a[i] * b[i];
	return s;
}

int
cfd_cg_solve(const struct cfd_cg *cg, double bn, double *resid)
{
	const size_t n = cg->n;
	double *x = cg->x, *r = cg->r, *z = cg->z, *d = cg->d, *q = cg->q, rz, rn;
	const double *jd = cg->jacobi;
	int it;

	if (jd)
		for (size_t i = 0; i < n; i++)
			z[i] = r[i] / jd[i];
	else
		cg->prec(cg->ctx, r, z);
	for (size_t i = 0; i < n; i++)
		d[i] = z[i];
	rz = cfd_dot(r, z, n);
	rn = sqrt(cfd_dot(r, r, n));
	for (it = 0; rn > cg->tol * bn; it++) {
		if (it >= cg->maxit) {
			*resid = rn / bn;
			return -1;
		}
		if (cg->mul(cg->ctx, d, q) < 0)
			return -1;
		double a = rz / cfd_dot(d, q, n);
		if (jd) {      /* z in the same pass: the inner solves' hot loop */
			for (size_t i = 0; i < n; i++) {
				x[i] += a * d[i];
				r[i] -= a * q[i];
				z[i] = r[i] / jd[i];
			}
		} else {
			for (size_t i = 0; i < n; i++) {
				x[i] += a * d[i];
				r[i] -= a * q[i];
			}
		}
		if (cg->step)
			cg->step(cg->ctx, a);
		rn = sqrt(cfd_dot(r, r, n));
		if (!jd)
			cg->prec(cg->ctx, r, z);
		double rz1 = cfd_dot(r, z, n);
		for (size_t i = 0; i < n; i++)
			d[i] = z[i] + rz1 / rz * d[i];
		rz = rz1;
	}
	*resid = rn / bn;
	return it;
}

static int
darcy_mul(void *ctx, const double *v, double *out)
{
	matvec(ctx, v, out);
	return 0;
}

/* The Darcy pressure solve from the current p; returns iterations, or -1
 * if cg_maxit passed first.  *resid is |b - A p| / |b| at the end. */
static int
pcg(struct cfd *c, double *resid)
{
	const size_t n = c->nc;
	const struct cfd_cg cg = {
		.n = n, .x = c->p, .r = c->r, .z = c->z, .d = c->dir, .q = c->adir,
		.mul = darcy_mul, .prec = cfd_apply_precond, .ctx = c,
		.tol = c->prm.cg_tol, .maxit = c->prm.cg_maxit,
	};

	matvec(c, c->p, c->adir);
	for (size_t i = 0; i < n; i++)
		c->r[i] = c->b[i] - c->adir[i];
	if (c->prm.precond == CFD_PRECOND_MG)
		cfd_mg_setup(c);
	return cfd_cg_solve(&cg, sqrt(cfd_dot(c->b, c->b, n)), resid);
}

/* The six outward face fluxes of cell i (m3/s, slots -x, +x, -y, +y, -z,
 * +z) for the pressures p (any offset) with pin / pout the port
 * pressures on the same offset.  A wall's flux is 0; the inlet face of the
 * first column and the outlet face of the last are the ports.  In the
 * Brinkman mode the faces carry their own velocities and p is unused.  The same
 * face gives the same number (opposite sign) from either side, so the
 * fluxes are conservative by construction. */
static void
cell_flux(const struct cfd *c, const double *p, size_t i, double pin, double pout,
	  double f[NSLOT])
{
	const size_t nx = (size_t)c->n[0], ix = i % nx, yz = i / nx;

	if (c->prm.brinkman) {
		cfd_brink_cell_flux(c, i, f);
		return;
	}
	for (int s = 0; s < NSLOT; s++) {
		int nb = c->nb[i * NSLOT + s];
		f[s] = nb >= 0 ? c->tn[i * NSLOT + s] * (p[i] - p[nb]) : 0.0;
	}
	if (ix == 0)
		f[0] = c->tin[yz] * (p[i] - pin);
	if (ix == nx - 1)
		f[1] = c->tout[yz] * (p[i] - pout);
}

/* Cell-centred superficial velocity from the outward fluxes: on each axis
 * the mean of the flux in through the - face and out through the + face,
 * over the face area. */
static void
flux_velocity(const struct cfd *c, const double f[NSLOT], double u[3])
{
	for (int a = 0; a < 3; a++)
		u[a] = 0.5 * (f[2 * a + 1] - f[2 * a]) / c->area[a];
}

/* Superficial speed of each cell, during the solve (gauge pressures). */
static void
speeds(struct cfd *c)
{
	const double pin = c->prm.p_in - c->prm.p_out;

	for (size_t i = 0; i < c->nc; i++) {
		double f[NSLOT], u[3];
		cell_flux(c, c->p, i, pin, 0.0, f);
		flux_velocity(c, f, u);
		c->speed[i] = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
	}
}

/* The Picard loop's next speeds.  The loop lags the inertial drag: cell i
 * is solved with the resistivity R(s) of its last speed s, so its new
 * speed is about G / R(s), and near the answer an error e in s comes back
 * as -m e, m = (R(s) - R(0)) / R(s) the cell's inertial share of the
 * drag.  Plain Picard (taking the new speed as it is) therefore closes in
 * on the answer by m per pass, alternating: fast at the lab's flows (m
 * below 0.1 at pore Re 4), but above pore Re of a few hundred m passes
 * 0.9 and 200 passes no longer reach 1e-10 (Ergun's Burke-Plummer limit,
 * m -> 1).  Where m > 1/2 the step is relaxed by 1 / (1 + m), which
 * cancels that first-order error (the scalar problem's Newton step); at m
 * <= 1/2 the plain step is kept, so those flows are solved as before, bit
 * for bit. */
static void
picard_speeds(struct cfd *c)
{
	const double pin = c->prm.p_in - c->prm.p_out;

	for (size_t i = 0; i < c->nc; i++) {
		double f[NSLOT], u[3], s, r, m;

		cell_flux(c, c->p, i, pin, 0.0, f);
		flux_velocity(c, f, u);
		s = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
		r = cfd_cell_res(c, i, s);
		m = r > 0.0 ? (r - cfd_cell_res(c, i, 0.0)) / r : 0.0;
		c->speed[i] = m > 0.5 ? c->speed[i] + (s - c->speed[i]) / (1.0 + m) : s;
	}
}

int
cfd_flux(const struct cfd *c, double *f)
{
	if (!c->solved)
		return FR_EINVAL;
	for (size_t i = 0; i < c->nc; i++)
		cell_flux(c, c->p, i, c->p_out_last + c->dp_last, c->p_out_last, f + i * NSLOT);
	return 0;
}

int
cfd_velocity(const struct cfd *c, double *u)
{
	if (!c->solved)
		return FR_EINVAL;
	for (size_t i = 0; i < c->nc; i++) {
		double f[NSLOT];
		cell_flux(c, c->p, i, c->p_out_last + c->dp_last, c->p_out_last, f);
		flux_velocity(c, f, u + 3 * i);
	}
	return 0;
}

static void
port_flux(const struct cfd *c, double *qin, double *qout)
{
	const size_t nx = (size_t)c->n[0];

	*qin = *qout = 0.0;
	for (size_t yz = 0; yz < c->nyz; yz++) {
		double fi[NSLOT], fo[NSLOT];
		cell_flux(c, c->p, yz * nx, c->prm.p_in - c->prm.p_out, 0.0, fi);
		cell_flux(c, c->p, yz * nx + nx - 1, c->prm.p_in - c->prm.p_out, 0.0, fo);
		*qin -= fi[0];
		*qout += fo[1];
	}
}

static void
initial_guess(struct cfd *c)
{
	const size_t nx = (size_t)c->n[0];

	/* the unknown is the gauge p - p_out, which keeps the residual on the
	 * scale of the pressure drop rather than of the absolute pressure */
	const double dp = c->prm.p_in - c->prm.p_out;

	for (size_t i = 0; i < c->nc; i++) {
		double f = ((double)(i % nx) + 0.5) / (double)nx;
		if (c->solved)   /* warm start: the last solution, scaled to dP */
			c->p[i] = (c->p[i] - c->p_out_last) * (dp / c->dp_last);
		else
			c->p[i] = (1.0 - f) * dp;
	}
}

int
cfd_solve(struct cfd *c, struct cfd_result *out, char *err, size_t errlen)
{
	const int maxpic = c->prm.forchheimer ? 200 : 1;
	double qprev = 0.0, resid = 0.0, qin = 0.0, qout = 0.0, amean = 0.0, q;
	int iters = 0, pic;

	memset(out, 0, sizeof *out);
	initial_guess(c);
	if (!c->prm.forchheimer)
		for (size_t i = 0; i < c->nc; i++)
			c->speed[i] = 0.0;
	for (pic = 1; pic <= maxpic; pic++) {
		for (size_t i = 0; i < c->nc; i++)
			c->res[i] = cfd_cell_res(c, i, c->speed[i]);
		if (c->prm.brinkman) {   /* a Darcy operator preconditions */
			memcpy(c->rb, c->res, c->nc * sizeof(double));
			cfd_brink_precond_res(c);
		}
		assemble(c);
		int it = c->prm.brinkman ? cfd_brink_solve(c, &resid) : pcg(c, &resid);
		if (it < 0) {
			if (err)
				snprintf(err, errlen, "cfd: conjugate gradients stopped at %d "
					 "iterations with relative residual %.3g; expected < %g",
					 c->prm.cg_maxit, resid, c->prm.cg_tol);
			c->solved = 0;   /* p is not a solution: start afresh next time */
			return FR_ERANGE;
		}
		iters += it;
		port_flux(c, &qin, &qout);
		q = 0.5 * (qin + qout);
		if (!c->prm.forchheimer)
			break;
		picard_speeds(c);
		if (pic > 1 && fabs(q - qprev) <= 1e-10 * fabs(q))
			break;
		qprev = q;
	}
	if (pic > maxpic) {
		if (err)
			snprintf(err, errlen, "cfd: Forchheimer iteration did not settle in %d "
				 "passes (Q %g -> %g m3/s)", maxpic, qprev, q);
		c->solved = 0;
		return FR_ERANGE;
	}
	/* per-cell net outflow is the linear residual */
	q = 0.5 * (qin + qout);
	if (!c->prm.forchheimer)
		speeds(c);
	for (size_t i = 0; i < c->nc; i++) {
		double f[NSLOT], net = 0.0;
		cell_flux(c, c->p, i, c->prm.p_in - c->prm.p_out, 0.0, f);
		for (int s = 0; s < NSLOT; s++)
			net += f[s];
		double dv = fabs(net) / fabs(q);
		double re = c->prm.rho * c->dcell[i] * c->speed[i] / c->prm.mu;
		double kc = c->prm.mu / (c->prm.brinkman ? c->rb[i] : c->res[i]);
		if (dv > out->div_max)
			out->div_max = dv;
		if (re > out->re_max)
			out->re_max = re;
		if (kc >= c->kcap * (1.0 - 1e-12))
			out->n_capped++;
		else if (kc / (c->hmin * c->hmin) > out->brinkman_max)
			out->brinkman_max = kc / (c->hmin * c->hmin);
		amean += c->alpha[i];
		c->ksolved[i] = c->kd[i];
	}
	for (size_t i = 0; i < c->nc; i++)
		c->p[i] += c->prm.p_out;
	c->solved = 1;
	c->p_out_last = c->prm.p_out;
	c->dp_last = c->prm.p_in - c->prm.p_out;
	out->q = q;
	out->q_in = qin;
	out->q_out = qout;
	out->dp = c->prm.p_in - c->prm.p_out;
	{
		double len = c->prm.hi[0] - c->prm.lo[0], wid = c->prm.hi[1] - c->prm.lo[1];
		out->kw = c->prm.mu * q * len / (wid * out->dp);
		out->k = out->kw / (c->prm.hi[2] - c->prm.lo[2]);
	}
	out->alpha_mean = amean / (double)c->nc;
	out->cg_resid = resid;
	out->cg_iters = iters;
	out->picard_iters = pic > maxpic ? maxpic : pic;
	out->drag = cfd_drag_name(c->prm.drag);
	return 0;
}

int
cfd_set_ports(struct cfd *c, double p_in, double p_out, char *err, size_t errlen)
{
	if (!isfinite(p_in) || !isfinite(p_out) || p_in == p_out) {
		if (err)
			snprintf(err, errlen, "cfd: p_in = %g Pa, p_out = %g Pa; expected finite "
				 "and different", p_in, p_out);
		return FR_EINVAL;
	}
	c->prm.p_in = p_in;
	c->prm.p_out = p_out;
	return 0;
}

int
cfd_solve_flow(struct cfd *c, double q, struct cfd_result *out, char *err, size_t errlen)
{
	double dp0, q0, dp1, q1;
	int rc;

	if (!(q > 0.0) || !isfinite(q)) {
		if (err)
			snprintf(err, errlen, "cfd: flow rate %g m3/s; expected > 0", q);
		return FR_EINVAL;
	}
	rc = cfd_solve(c, out, err, errlen);
	if (rc)
		return rc;
	dp0 = out->dp;
	q0 = out->q;
	/* Q is linear in dP without inertia: the first step is exact there */
	dp1 = dp0 * q / q0;
	for (int it = 0; it < 50; it++) {
		rc = cfd_set_ports(c, c->prm.p_out + dp1, c->prm.p_out, err, errlen);
		if (rc)
			return rc;
		rc = cfd_solve(c, out, err, errlen);
		if (rc)
			return rc;
		q1 = out->q;
		if (fabs(q1 / q - 1.0) < 1e-9)
			return 0;
		double next = dp1 + (q - q1) * (dp1 - dp0) / (q1 - q0);
		dp0 = dp1;
		q0 = q1;
		dp1 = next;
	}
	if (err)
		snprintf(err, errlen, "cfd: no inlet pressure found for Q = %g m3/s in 50 "
			 "secant steps (last %g m3/s at dP %g Pa)", q, q1, dp1);
	return FR_ERANGE;
}
