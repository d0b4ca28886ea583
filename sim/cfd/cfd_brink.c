/* cfd_brink.c -- the Darcy-Brinkman solve: face velocities on a staggered
 * (MAC) grid and cell pressures, by conjugate gradients on the pressure
 * Schur complement.
 *
 * Unknowns.  The normal superficial velocity u_f on every face (the x
 * faces include the two port planes; a wall face carries u = 0 and is not
 * an unknown) and the cell pressure p (gauge, p - p_out).
 *
 * Momentum on face f, integrated over its control volume V_f:
 *     V_f (R_f u_f + mu_e (L u)_f) = area (p_minus - p_plus)
 * with R_f the mean of the two cells' resistivities (their harmonic mean
 * permeability, as in the Darcy faces) and V_f = vcell, or at a port the
 * half cell with that cell's R and the port pressure; L = -lap, the
 * 7-point Laplacian of that velocity component: no-slip at a wall parallel
 * to the face (ghost value -u half a cell behind the wall, second order),
 * u = 0 on a wall face normal to it (a wall correction on the diagonal,
 * below, makes open slots exact), periodic where the axis is, and zero
 * gradient across the port planes (fully developed flow; the port face
 * and the first interior face are not linked along x, which keeps K
 * symmetric with the port's half-cell volume).  Continuity:
 * the outward area-weighted sum of each cell's faces is 0.
 *
 * Written K u = B^T p + g, B u = 0 (g the inlet's pressure), K is
 * symmetric positive definite and block diagonal per component, so
 * S = B K^-1 B^T is too and S p = -B K^-1 g is solved by conjugate
 * gradients.  Each product with S is three inner solves with K (Jacobi-
 * preconditioned CG to 1e-3 of the outer tolerance, floored at 1e-15).
 * With mu_e = 0 S is exactly the Darcy pressure matrix; so the outer
 * solve is preconditioned by the Darcy operator's multigrid V-cycle (or
 * SGS), assembled with each cell's permeability capped at h^2 / 12, the
 * slot stand-in for the Brinkman resistance of an open cell.  The velocity
 * is carried along the iteration (u = K^-1 (B^T p + g)), and the outer
 * residual is minus its divergence, so each cell's imbalance is the
 * solver's residual as in the Darcy mode. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "cfd_impl.h"

static size_t
fid(const struct cfd_faces *F, int i, int j, int k)
{
	return (size_t)i + (size_t)F->m[0] * ((size_t)j + (size_t)F->m[1] * (size_t)k);
}

/* periodic for the fluid along axis a (x never is) */
static int
per(const struct cfd *c, int a)
{
	return a > 0 && c->prm.periodic[a] && c->n[a] > 1;
}

void
cfd_brink_free(struct cfd *c)
{
	for (int a = 0; a < 3; a++) {
		struct cfd_faces *F = &c->fc[a];
		double *bufs[] = { F->cl, F->ldiag, F->lw, F->vd, F->kd, F->kr, F->u, F->ug, F->y,
				   F->w, F->r, F->z, F->d, F->q };
		for (size_t i = 0; i < sizeof bufs / sizeof bufs[0]; i++)
			free(bufs[i]);
		free(F->nb);
		free(F->fixed);
		memset(F, 0, sizeof *F);
	}
	free(c->rb);
	c->rb = NULL;
}

/* One Laplacian link of face f to the face at index idx (axis b moved). */
static void
link(struct cfd_faces *F, size_t f, int s, long nbf, double coef)
{
	F->nb[f * NSLOT + s] = (int)nbf;
	F->cl[f * NSLOT + s] = coef;
}

int
cfd_brink_alloc(struct cfd *c)
{
	int ok = (c->rb = calloc(c->nc, sizeof(double))) != NULL;

	for (int a = 0; a < 3 && ok; a++) {
		struct cfd_faces *F = &c->fc[a];
		for (int b = 0; b < 3; b++)
			F->m[b] = c->n[b] + (b == a);
		F->nf = (size_t)F->m[0] * (size_t)F->m[1] * (size_t)F->m[2];
		double **bufs[] = { &F->ldiag, &F->lw, &F->vd, &F->kd, &F->kr, &F->u, &F->ug, &F->y,
				    &F->w, &F->r, &F->z, &F->d, &F->q };
		for (size_t i = 0; i < sizeof bufs / sizeof bufs[0]; i++)
			ok &= (*bufs[i] = calloc(F->nf, sizeof(double))) != NULL;
		ok &= (F->cl = calloc(F->nf * NSLOT, sizeof(double))) != NULL;
		ok &= (F->nb = calloc(F->nf * NSLOT, sizeof(int))) != NULL;
		ok &= (F->fixed = calloc(F->nf, 1)) != NULL;
	}
	if (!ok)
		return -1;
	for (int a = 0; a < 3; a++) {
		struct cfd_faces *F = &c->fc[a];
		for (int k = 0; k < F->m[2]; k++)
		for (int j = 0; j < F->m[1]; j++)
		for (int i = 0; i < F->m[0]; i++) {
			int idx[3] = { i, j, k };
			size_t f = fid(F, i, j, k);
			int ia = idx[a];
			F->vd[f] = c->vcell;
			if (a == 0 && (ia == 0 || ia == c->n[0]))
				F->vd[f] = 0.5 * c->vcell;
			/* walls normal to the axis; a periodic axis uses faces
			 * 0..n-1 only; one periodic cell has no flow across */
			F->fixed[f] = a > 0 && (per(c, a) ? ia == c->n[a]
					: ia == 0 || ia == c->n[a]);
			for (int s = 0; s < NSLOT; s++)
				link(F, f, s, -1, 0.0);
			if (F->fixed[f])
				continue;
			for (int b = 0; b < 3; b++) {
				double coef = 1.0 / (c->h[b] * c->h[b]);
				for (int dir = 0; dir < 2; dir++) {
					int s = 2 * b + dir, t[3] = { i, j, k };
					t[b] += dir ? 1 : -1;
					int top = b == a ? c->n[b] : c->n[b] - 1;
					if (t[b] < 0 || t[b] > top) {
						if (b == a && !per(c, a))
							continue;     /* port plane: zero gradient */
						if (b == a || (c->prm.periodic[b] && b > 0)) {
							if (c->n[b] == 1)
								continue;   /* itself */
							t[b] = (t[b] + c->n[b]) % c->n[b];
						} else if (b == 0) {
							continue;     /* tangential at a port */
						} else {
							F->ldiag[f] += 2.0 * coef;   /* no-slip wall */
							continue;
						}
					}
					size_t g = fid(F, t[0], t[1], t[2]);
					/* a port face's control volume is the half cell:
					 * linking it to a whole one would break symmetry,
					 * so the port plane is a zero-gradient boundary
					 * for the first interior face too */
					if (a == 0 && b == 0 && (ia == 0 || ia == c->n[0]
					    || t[0] == 0 || t[0] == c->n[0]))
						continue;
					F->ldiag[f] += coef;
					if (F->fixed[g])
						continue;     /* u = 0 on a wall face */
					link(F, f, s, (long)g, coef);
				}
			}
		}
	}
	return 0;
}

/* The cells on the minus and plus side of face f (-1 outside). */
static void
face_cells(const struct cfd *c, int a, const int idx[3], long *cm, long *cp)
{
	int t[3] = { idx[0], idx[1], idx[2] };
	long sa = a == 0 ? 1 : a == 1 ? c->n[0] : (long)c->n[0] * c->n[1];
	long base = (long)t[0] + (long)c->n[0] * ((long)t[1] + (long)c->n[1] * t[2]);
	int ia = idx[a];

	*cp = ia < c->n[a] ? base : -1;
	if (ia > 0)
		*cm = base - sa;
	else if (per(c, a))
		*cm = base + sa * (c->n[a] - 1);
	else
		*cm = -1;
}

/* A face's kind for the wall correction: 1 open (every cell beside it
 * is fluid: R h^2 / mu below 1e-3, so the drag is nothing against one
 * cell's shear), 2 tight (some cell beside it has k / h^2 below 0.1: its
 * wall layer sqrt(k) is under a third of a cell, so to the open side it
 * is nearly a wall, and a link to its centre velocity alone would put
 * that wall a whole cell away), 0 neither. */
static int
face_kind(const struct cfd *c, int a, const int idx[3])
{
	long cm, cp;
	int open = 1, tight = 0;
	const double h2 = c->hmin * c->hmin;

	face_cells(c, a, idx, &cm, &cp);
	for (int s = 0; s < 2; s++) {
		long ci = s ? cp : cm;
		if (ci < 0)
			continue;
		double r = c->rb[ci] * h2 / c->prm.mu;
		open &= r < 1e-3;
		tight |= 1.0 / r < 0.1;
	}
	return tight ? 2 : open;
}

/* The wall correction.  With the no-slip ghost alone, a run of N open
 * cells between two walls carries (1 + 2 / N^2) times the plane
 * Poiseuille flow (the discrete solution is u_j = G h^2 / mu (-j^2 / 2 +
 * (N - 1) j / 2 + N / (2 c)) with wall coefficient c = 2).  The wall
 * coefficient c = 6 N / (3 N - 2) makes the run's flow exactly w^3 / 12
 * for every N (6 for one cell, 3 for two, 2 as N grows), so each end face
 * of a run of open faces across axis b that ends at a wall gets the
 * extra 4 / (3 N - 2) / h_b^2 on its diagonal; an end at a tight face
 * (a packed region seen from the open side) is a wall too, and gets 1 +
 * 4 / (3 N - 2) on top of its link (the wall is at the face, half a cell
 * away, not at the packed cell's centre).  Only diagonal terms: K stays
 * symmetric.  Ends at a port or at a porous face that is neither are
 * left alone; a run that closes on itself across a periodic axis has no
 * end.  The correction tends to 0 as the run is resolved, so the scheme
 * stays second order, and is exact for open slots and for gaps between
 * a wall and a tight pack. */
static void
wall_correction(struct cfd *c)
{
	for (int a = 0; a < 3; a++) {
		struct cfd_faces *F = &c->fc[a];
		for (size_t f = 0; f < F->nf; f++)
			F->lw[f] = 0.0;
		for (int b = 1; b < 3; b++) {
			if (b == a)
				continue;
			int ax[2], na = 0, e[3];
			for (int q = 0; q < 3; q++)
				if (q != b)
					ax[na++] = q;     /* the line's fixed indices */
			for (e[ax[0]] = 0; e[ax[0]] < F->m[ax[0]]; e[ax[0]]++)
			for (e[ax[1]] = 0; e[ax[1]] < F->m[ax[1]]; e[ax[1]]++) {
				int nb = c->n[b], j = 0;
				e[b] = 0;
				if (F->fixed[fid(F, e[0], e[1], e[2])])
					continue;
				while (j < nb) {
					e[b] = j;
					if (face_kind(c, a, e) != 1) {
						j++;
						continue;
					}
					int j1 = j;
					while (j1 < nb) {
						e[b] = j1;
						if (face_kind(c, a, e) != 1)
							break;
						j1++;
					}
					int len = j1 - j;
					if (len == nb && c->prm.periodic[b]) {
						j = j1;
						continue;
					}
					double dl = 4.0 / (3.0 * len - 2.0), coef = 1.0 / (c->h[b] * c->h[b]);
					for (int end = 0; end < 2; end++) {
						int at = end ? j1 - 1 : j, out = end ? j1 : j - 1;
						double add = 0.0;
						if (out < 0 || out >= nb) {
							if (!c->prm.periodic[b])
								add = dl;        /* a wall */
							else {
								e[b] = (out + nb) % nb;
								if (face_kind(c, a, e) == 2)
									add = 1.0 + dl;
							}
						} else {
							e[b] = out;
							if (face_kind(c, a, e) == 2)
								add = 1.0 + dl;  /* a tight pack */
						}
						e[b] = at;
						F->lw[fid(F, e[0], e[1], e[2])] += add * coef;
					}
					j = j1;
				}
			}
		}
	}
}

/* Drag part of K from the cells' resistivities c->rb. */
static void
setup_drag(struct cfd *c)
{
	const double mue = c->mu_e;

	wall_correction(c);
	for (int a = 0; a < 3; a++) {
		struct cfd_faces *F = &c->fc[a];
		for (int k = 0; k < F->m[2]; k++)
		for (int j = 0; j < F->m[1]; j++)
		for (int i = 0; i < F->m[0]; i++) {
			int idx[3] = { i, j, k };
			size_t f = fid(F, i, j, k);
			long cm, cp;
			if (F->fixed[f]) {
				F->kr[f] = F->kd[f] = 1.0;
				continue;
			}
			face_cells(c, a, idx, &cm, &cp);
			double rf = cm >= 0 && cp >= 0 ? 0.5 * (c->rb[cm] + c->rb[cp])
				  : c->rb[cm >= 0 ? cm : cp];
			F->kr[f] = F->vd[f] * rf;
			F->kd[f] = F->kr[f] + mue * F->vd[f] * (F->ldiag[f] + F->lw[f]);
		}
	}
}

static void
kmul(const struct cfd *c, const struct cfd_faces *F, const double *v, double *out)
{
	for (size_t f = 0; f < F->nf; f++) {
		if (F->fixed[f]) {
			out[f] = 0.0;
			continue;
		}
		double o = F->kd[f] * v[f], s = c->mu_e * F->vd[f];
		for (int q = 0; q < NSLOT; q++) {
			int g = F->nb[f * NSLOT + q];
			if (g >= 0)
				o -= s * F->cl[f * NSLOT + q] * v[g];
		}
		out[f] = o;
	}
}

static double
fdot(const struct cfd_faces *F, const double *x, const double *y)
{
	double s = 0.0;

	for (size_t f = 0; f < F->nf; f++)
		s += x[f] * y[f];
	return s;
}

/* w = K^-1 y on axis a (Jacobi CG from 0); -1 past the iteration cap. */
static int
ksolve(const struct cfd *c, struct cfd_faces *F, const double *y, double *w, double tol)
{
	const size_t n = F->nf;
	double yn = sqrt(fdot(F, y, y)), rz, rn;
	int it, maxit = (int)(10 * n + 100);

	for (size_t f = 0; f < n; f++) {
		w[f] = 0.0;
		F->r[f] = F->fixed[f] ? 0.0 : y[f];
		F->z[f] = F->r[f] / F->kd[f];
		F->d[f] = F->z[f];
	}
	if (yn == 0.0)
		return 0;
	rz = fdot(F, F->r, F->z);
	rn = yn;
	for (it = 0; rn > tol * yn; it++) {
		if (it >= maxit)
			return -1;
		kmul(c, F, F->d, F->q);
		double al = rz / fdot(F, F->d, F->q);
		for (size_t f = 0; f < n; f++) {
			w[f] += al * F->d[f];
			F->r[f] -= al * F->q[f];
			F->z[f] = F->r[f] / F->kd[f];
		}
		rn = sqrt(fdot(F, F->r, F->r));
		double rz1 = fdot(F, F->r, F->z);
		for (size_t f = 0; f < n; f++)
			F->d[f] = F->z[f] + rz1 / rz * F->d[f];
		rz = rz1;
	}
	return it;
}

/* y = B^T x on every axis (area (x_minus - x_plus); ports count 0). */
static void
bt(struct cfd *c, const double *x)
{
	for (int a = 0; a < 3; a++) {
		struct cfd_faces *F = &c->fc[a];
		for (int k = 0; k < F->m[2]; k++)
		for (int j = 0; j < F->m[1]; j++)
		for (int i = 0; i < F->m[0]; i++) {
			int idx[3] = { i, j, k };
			size_t f = fid(F, i, j, k);
			long cm, cp;
			if (F->fixed[f]) {
				F->y[f] = 0.0;
				continue;
			}
			face_cells(c, a, idx, &cm, &cp);
			F->y[f] = c->area[a] * ((cm >= 0 ? x[cm] : 0.0) - (cp >= 0 ? x[cp] : 0.0));
		}
	}
}

/* The outward fluxes of cell i from the face velocities v[a]. */
void
cfd_brink_cell_flux(const struct cfd *c, size_t i, double f[NSLOT])
{
	int idx[3] = { (int)(i % (size_t)c->n[0]), (int)((i / (size_t)c->n[0]) % (size_t)c->n[1]),
		       (int)(i / ((size_t)c->n[0] * (size_t)c->n[1])) };

	for (int a = 0; a < 3; a++) {
		const struct cfd_faces *F = &c->fc[a];
		int t[3] = { idx[0], idx[1], idx[2] };
		size_t fm = fid(F, t[0], t[1], t[2]);
		t[a] += 1;
		if (per(c, a) && t[a] == c->n[a])
			t[a] = 0;
		size_t fp = fid(F, t[0], t[1], t[2]);
		f[2 * a] = -c->area[a] * F->u[fm];
		f[2 * a + 1] = c->area[a] * F->u[fp];
	}
}

/* out = B v (net outflow per cell) for the face field held in w[a]. */
static void
bmul(const struct cfd *c, double *const w[3], double *out)
{
	for (size_t i = 0; i < c->nc; i++) {
		int idx[3] = { (int)(i % (size_t)c->n[0]), (int)((i / (size_t)c->n[0]) % (size_t)c->n[1]),
			       (int)(i / ((size_t)c->n[0] * (size_t)c->n[1])) };
		double s = 0.0;
		for (int a = 0; a < 3; a++) {
			const struct cfd_faces *F = &c->fc[a];
			int t[3] = { idx[0], idx[1], idx[2] };
			size_t fm = fid(F, t[0], t[1], t[2]);
			t[a] += 1;
			if (per(c, a) && t[a] == c->n[a])
				t[a] = 0;
			size_t fp = fid(F, t[0], t[1], t[2]);
			s += c->area[a] * (w[a][fp] - w[a][fm]);
		}
		out[i] = s;
	}
}

static double
cdot(const double *a, const double *b, size_t n)
{
	double s = 0.0;

	for (size_t i = 0; i < n; i++)
		s += a[i] * b[i];
	return s;
}

/* The preconditioner's resistivities.  An open cell (k above h^2 / 12) is
 * given the permeability of a slot as wide as the run of open cells
 * through it along its narrowest axis, (run h)^2 / 12, so that the Darcy
 * operator approximates the Brinkman one in open regions too; any
 * positive choice keeps the solve exact, this one only makes it quick.
 * c->dir is scratch here. */
void
cfd_brink_precond_res(struct cfd *c)
{
	const double kcap = c->kcap, mu = c->prm.mu;
	double *run = c->dir;
	const long st[3] = { 1, c->n[0], (long)c->n[0] * c->n[1] };

	for (size_t i = 0; i < c->nc; i++)
		run[i] = INFINITY;
	for (int a = 0; a < 3; a++) {
		int b = (a + 1) % 3, d = (a + 2) % 3;
		for (int jd = 0; jd < c->n[d]; jd++)
		for (int jb = 0; jb < c->n[b]; jb++) {
			long base = st[b] * jb + st[d] * jd;
			int i0 = 0;
			while (i0 < c->n[a]) {
				long ci = base + st[a] * i0;
				if (mu / c->rb[ci] <= kcap) {
					i0++;
					continue;
				}
				int i1 = i0;
				while (i1 < c->n[a] && mu / c->rb[base + st[a] * i1] > kcap)
					i1++;
				double len = (i1 - i0) * c->h[a];
				if (i0 == 0 && i1 == c->n[a] && per(c, a))
					len = INFINITY;   /* open all round */
				for (int q = i0; q < i1; q++)
					run[base + st[a] * q] = fmin(run[base + st[a] * q], len);
				i0 = i1;
			}
		}
	}
	for (size_t i = 0; i < c->nc; i++) {
		double r = c->rb[i];
		if (mu / r > kcap)
			r = isfinite(run[i]) ? fmax(r, 12.0 * mu / (run[i] * run[i])) : r;
		c->res[i] = fmax(r, mu / c->kmax);
	}
}

int
cfd_brink_solve(struct cfd *c, double *resid)
{
	const size_t n = c->nc;
	const double itol = fmax(1e-15, 1e-3 * c->prm.cg_tol);
	const double dp = c->prm.p_in - c->prm.p_out;
	double *w[3] = { c->fc[0].w, c->fc[1].w, c->fc[2].w };
	double *ug[3] = { c->fc[0].ug, c->fc[1].ug, c->fc[2].ug };
	double bn, rz, rn;
	int it;

	*resid = 1.0;
	setup_drag(c);
	/* K^-1 g: the inlet's push alone */
	for (int a = 0; a < 3; a++) {
		struct cfd_faces *F = &c->fc[a];
		for (size_t f = 0; f < F->nf; f++)
			F->y[f] = 0.0;
		if (a == 0)
			for (int k = 0; k < F->m[2]; k++)
				for (int j = 0; j < F->m[1]; j++)
					F->y[fid(F, 0, j, k)] = c->area[0] * dp;
		if (ksolve(c, F, F->y, F->ug, itol) < 0)
			return -1;
	}
	bmul(c, ug, c->b);
	for (size_t i = 0; i < n; i++)
		c->b[i] = -c->b[i];
	bn = sqrt(cdot(c->b, c->b, n));
	/* u = K^-1 (B^T p + g) from the initial p; r = -B u */
	bt(c, c->p);
	for (int a = 0; a < 3; a++) {
		struct cfd_faces *F = &c->fc[a];
		if (ksolve(c, F, F->y, F->w, itol) < 0)
			return -1;
		for (size_t f = 0; f < F->nf; f++)
			F->u[f] = F->ug[f] + F->w[f];
	}
	{
		double *u[3] = { c->fc[0].u, c->fc[1].u, c->fc[2].u };
		bmul(c, u, c->r);
	}
	for (size_t i = 0; i < n; i++)
		c->r[i] = -c->r[i];
	if (c->prm.precond == CFD_PRECOND_MG)
		cfd_mg_setup(c);
	cfd_apply_precond(c, c->r, c->z);
	memcpy(c->dir, c->z, n * sizeof(double));
	rz = cdot(c->r, c->z, n);
	rn = sqrt(cdot(c->r, c->r, n));
	for (it = 0; rn > c->prm.cg_tol * bn; it++) {
		if (it >= c->prm.cg_maxit) {
			*resid = rn / bn;
			return -1;
		}
		bt(c, c->dir);
		for (int a = 0; a < 3; a++)
			if (ksolve(c, &c->fc[a], c->fc[a].y, c->fc[a].w, itol) < 0)
				return -1;
		bmul(c, w, c->adir);
		double al = rz / cdot(c->dir, c->adir, n);
		for (size_t i = 0; i < n; i++) {
			c->p[i] += al * c->dir[i];
			c->r[i] -= al * c->adir[i];
		}
		for (int a = 0; a < 3; a++) {
			struct cfd_faces *F = &c->fc[a];
			for (size_t f = 0; f < F->nf; f++)
				F->u[f] += al * F->w[f];
		}
		rn = sqrt(cdot(c->r, c->r, n));
		cfd_apply_precond(c, c->r, c->z);
		double rz1 = cdot(c->r, c->z, n);
		for (size_t i = 0; i < n; i++)
			c->dir[i] = c->z[i] + rz1 / rz * c->dir[i];
		rz = rz1;
	}
	*resid = rn / bn;
	return it;
}
