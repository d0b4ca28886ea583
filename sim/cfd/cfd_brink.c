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
 * solver's residual as in the Darcy mode.  The outer and the inner solves
 * run the one conjugate-gradient loop of sim/cfd (cfd_cg_solve), each with
 * its operator and preconditioner as callbacks; each face's cells are
 * found once, at allocation (cm, cp). */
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
		free(F->cm);
		free(F->cp);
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

/* The cells on the minus and plus side of face f (-1 outside). */
static void
face_cells(const struct cfd *c, int a, const int idx[3], int *cm, int *cp)
{
	int t[3] = { idx[0], idx[1], idx[2] };
	long sa = a == 0 ? 1 : a == 1 ? c->n[0] : (long)c->n[0] * c->n[1];
	long base = (long)t[0] + (long)c->n[0] * ((long)t[1] + (long)c->n[1] * t[2]);
	int ia = idx[a];

	*cp = ia < c->n[a] ? (int)base : -1;
	if (ia > 0)
		*cm = (int)(base - sa);
	else if (per(c, a))
		*cm = (int)(base + sa * (c->n[a] - 1));
	else
		*cm = -1;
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
		ok &= (F->cm = calloc(F->nf, sizeof(int))) != NULL;
		ok &= (F->cp = calloc(F->nf, sizeof(int))) != NULL;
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
			face_cells(c, a, idx, &F->cm[f], &F->cp[f]);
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
					/* faces along their own axis run 0..n, or 0..n-1
					 * where it is periodic (face n is face 0) */
					int top = b == a && !per(c, a) ? c->n[b] : c->n[b] - 1;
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

/* A face's kind for the wall correction: 1 open (every cell beside it
 * is fluid: R h^2 / mu below 1e-3, so the drag is nothing against one
 * cell's shear), 2 tight (some cell beside it has k / h^2 below 0.1: its
 * wall layer sqrt(k) is under a third of a cell, so to the open side it
 * is nearly a wall, and a link to its centre velocity alone would put
 * that wall a whole cell away), 0 neither. */
static int
face_kind(const struct cfd *c, const struct cfd_faces *F, const int idx[3])
{
	const size_t f = fid(F, idx[0], idx[1], idx[2]);
	int open = 1, tight = 0;
	const double h2 = c->hmin * c->hmin;

	for (int s = 0; s < 2; s++) {
		int ci = s ? F->cp[f] : F->cm[f];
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
				const int nb = c->n[b], pb = c->prm.periodic[b];
				int start = 0, j = 0;
				e[b] = 0;
				if (F->fixed[fid(F, e[0], e[1], e[2])])
					continue;
				/* on a periodic axis start at a face that is not
				 * open, so that no run straddles the wrap */
				if (pb) {
					for (start = 0; start < nb; start++) {
						e[b] = start;
						if (face_kind(c, F, e) != 1)
							break;
					}
					if (start == nb)
						continue;     /* open all round: no ends */
				}
#define AT(q) (pb ? ((q) + start) % nb : (q))
				while (j < nb) {
					e[b] = AT(j);
					if (face_kind(c, F, e) != 1) {
						j++;
						continue;
					}
					int j1 = j;
					while (j1 < nb) {
						e[b] = AT(j1);
						if (face_kind(c, F, e) != 1)
							break;
						j1++;
					}
					double dl = 4.0 / (3.0 * (j1 - j) - 2.0);
					double coef = 1.0 / (c->h[b] * c->h[b]);
					for (int end = 0; end < 2; end++) {
						int at = end ? j1 - 1 : j, out = end ? j1 : j - 1;
						double add = 0.0;
						if (!pb && (out < 0 || out >= nb)) {
							add = dl;   /* a wall */
						} else {
							e[b] = AT((out + nb) % nb);
							if (face_kind(c, F, e) == 2)
								add = 1.0 + dl;  /* a tight pack */
						}
						e[b] = AT(at);
						F->lw[fid(F, e[0], e[1], e[2])] += add * coef;
					}
					j = j1;
				}
#undef AT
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
		for (size_t f = 0; f < F->nf; f++) {
			int cm = F->cm[f], cp = F->cp[f];
			if (F->fixed[f]) {
				F->kr[f] = F->kd[f] = 1.0;
				continue;
			}
			double rf = cm >= 0 && cp >= 0 ? 0.5 * (c->rb[cm] + c->rb[cp])
				  : c->rb[cm >= 0 ? cm : cp];
			F->kr[f] = F->vd[f] * rf;
			F->kd[f] = F->kr[f] + mue * F->vd[f] * (F->ldiag[f] + F->lw[f]);
		}
	}
}

/* One axis's velocity block of K, for its inner solves. */
struct kblock {
	const struct cfd       *c;
	const struct cfd_faces *F;
};

static int
kmul(void *ctx, const double *v, double *out)
{
	const struct kblock *kb = ctx;
	const struct cfd_faces *F = kb->F;

	for (size_t f = 0; f < F->nf; f++) {
		if (F->fixed[f]) {
			out[f] = 0.0;
			continue;
		}
		double o = F->kd[f] * v[f], s = kb->c->mu_e * F->vd[f];
		for (int q = 0; q < NSLOT; q++) {
			int g = F->nb[f * NSLOT + q];
			if (g >= 0)
				o -= s * F->cl[f * NSLOT + q] * v[g];
		}
		out[f] = o;
	}
	return 0;
}

/* w = K^-1 y on axis a (CG from 0, Jacobi: K's diagonal kd, 1 on a wall
 * face, where r is 0); -1 past the iteration cap. */
static int
ksolve(const struct cfd *c, struct cfd_faces *F, const double *y, double *w, double tol)
{
	struct kblock kb = { c, F };
	const struct cfd_cg cg = {
		.n = F->nf, .x = w, .r = F->r, .z = F->z, .d = F->d, .q = F->q,
		.mul = kmul, .jacobi = F->kd, .ctx = &kb,
		.tol = tol, .maxit = (int)(10 * F->nf + 100),
	};
	const double yn = sqrt(cfd_dot(y, y, F->nf));
	double resid;

	for (size_t f = 0; f < F->nf; f++) {
		w[f] = 0.0;
		F->r[f] = F->fixed[f] ? 0.0 : y[f];
	}
	return yn == 0.0 ? 0 : cfd_cg_solve(&cg, yn, &resid);
}

/* y = B^T x on every axis (area (x_minus - x_plus); ports count 0). */
static void
bt(struct cfd *c, const double *x)
{
	for (int a = 0; a < 3; a++) {
		struct cfd_faces *F = &c->fc[a];
		for (size_t f = 0; f < F->nf; f++) {
			int cm = F->cm[f], cp = F->cp[f];
			F->y[f] = F->fixed[f] ? 0.0
				: c->area[a] * ((cm >= 0 ? x[cm] : 0.0) - (cp >= 0 ? x[cp] : 0.0));
		}
	}
}

/* The faces of cell i on the minus and plus side along each axis. */
static void
cell_faces(const struct cfd *c, size_t i, size_t fm[3], size_t fp[3])
{
	const int idx[3] = { (int)(i % (size_t)c->n[0]),
			     (int)((i / (size_t)c->n[0]) % (size_t)c->n[1]),
			     (int)(i / ((size_t)c->n[0] * (size_t)c->n[1])) };

	for (int a = 0; a < 3; a++) {
		const struct cfd_faces *F = &c->fc[a];
		int t[3] = { idx[0], idx[1], idx[2] };
		fm[a] = fid(F, t[0], t[1], t[2]);
		t[a] += 1;
		if (per(c, a) && t[a] == c->n[a])
			t[a] = 0;
		fp[a] = fid(F, t[0], t[1], t[2]);
	}
}

/* The outward fluxes of cell i from the face velocities v[a]. */
void
cfd_brink_cell_flux(const struct cfd *c, size_t i, double f[NSLOT])
{
	size_t fm[3], fp[3];

	cell_faces(c, i, fm, fp);
	for (int a = 0; a < 3; a++) {
		f[2 * a] = -c->area[a] * c->fc[a].u[fm[a]];
		f[2 * a + 1] = c->area[a] * c->fc[a].u[fp[a]];
	}
}

/* out = B v (net outflow per cell) for the face field held in w[a]. */
static void
bmul(const struct cfd *c, double *const w[3], double *out)
{
	for (size_t i = 0; i < c->nc; i++) {
		double s = 0.0;
		size_t fm[3], fp[3];
		cell_faces(c, i, fm, fp);
		for (int a = 0; a < 3; a++)
			s += c->area[a] * (w[a][fp[a]] - w[a][fm[a]]);
		out[i] = s;
	}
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

/* The outer operator S d = B K^-1 B^T d: the inner solves leave K^-1 B^T d
 * in each axis's w, which step() then adds to the velocity. */
static int
smul(void *ctx, const double *v, double *out)
{
	struct cfd *c = ctx;
	double *w[3] = { c->fc[0].w, c->fc[1].w, c->fc[2].w };
	const double itol = fmax(1e-15, 1e-3 * c->prm.cg_tol);

	bt(c, v);
	for (int a = 0; a < 3; a++)
		if (ksolve(c, &c->fc[a], c->fc[a].y, c->fc[a].w, itol) < 0)
			return -1;
	bmul(c, w, out);
	return 0;
}

static void
sstep(void *ctx, double al)
{
	struct cfd *c = ctx;

	for (int a = 0; a < 3; a++) {
		struct cfd_faces *F = &c->fc[a];
		for (size_t f = 0; f < F->nf; f++)
			F->u[f] += al * F->w[f];
	}
}

int
cfd_brink_solve(struct cfd *c, double *resid)
{
	const size_t n = c->nc;
	const double itol = fmax(1e-15, 1e-3 * c->prm.cg_tol);
	const double dp = c->prm.p_in - c->prm.p_out;
	double *ug[3] = { c->fc[0].ug, c->fc[1].ug, c->fc[2].ug };
	double *u[3] = { c->fc[0].u, c->fc[1].u, c->fc[2].u };
	const struct cfd_cg cg = {
		.n = n, .x = c->p, .r = c->r, .z = c->z, .d = c->dir, .q = c->adir,
		.mul = smul, .prec = cfd_apply_precond, .step = sstep, .ctx = c,
		.tol = c->prm.cg_tol, .maxit = c->prm.cg_maxit,
	};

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
	/* u = K^-1 (B^T p + g) from the initial p; r = -B u */
	bt(c, c->p);
	for (int a = 0; a < 3; a++) {
		struct cfd_faces *F = &c->fc[a];
		if (ksolve(c, F, F->y, F->w, itol) < 0)
			return -1;
		for (size_t f = 0; f < F->nf; f++)
			F->u[f] = F->ug[f] + F->w[f];
	}
	bmul(c, u, c->r);
	for (size_t i = 0; i < n; i++)
		c->r[i] = -c->r[i];
	if (c->prm.precond == CFD_PRECOND_MG)
		cfd_mg_setup(c);
	return cfd_cg_solve(&cg, sqrt(cfd_dot(c->b, c->b, n)), resid);
}
