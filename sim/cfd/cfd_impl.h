/* cfd_impl.h -- the handle's layout, shared by the files of sim/cfd only.
 * Each cell has NSLOT neighbour slots (-x, +x, -y, +y, -z, +z); nb < 0
 * is a wall or a port, tn the face transmissibility (m3 / (Pa s)). */
#ifndef FR_CFD_IMPL_H
#define FR_CFD_IMPL_H

#include <stddef.h>
#include "cfd.h"

#define NSLOT 6
#define CFD_MAXLEV 16

/* A coarser multigrid level; agg maps each cell of the finer level to
 * its aggregate here. */
struct cfd_level {
	int     n[3];
	size_t  nc;
	int    *agg, *nb;
	double *diag, *tn, *r, *z;
};

/* The faces normal to one axis, for the Darcy-Brinkman solve
 * (cfd_brink.c): m faces along each axis (n, plus one on its own), NSLOT
 * Laplacian links per face (nb < 0: none) with their 1 / h^2. */
struct cfd_faces {
	int            m[3];
	size_t         nf;
	int           *nb;
	double        *cl, *ldiag, *lw, *vd, *kd, *kr;   /* lw: wall correction */
	unsigned char *fixed;       /* a wall face: u = 0, not an unknown */
	int           *cm, *cp;     /* the cells on the minus and plus side
				     * of each face (-1: outside) */
	double        *u, *ug, *y, *w, *r, *z, *d, *q;
};

struct cfd {
	struct cfd_params prm;
	int     n[3];
	size_t  nc, nyz;
	double  h[3], area[3], vcell, kmax;
	double *alpha, *dcell, *res, *kd, *ksolved, *speed;
	double *p, *b, *r, *z, *dir, *adir, *diag, *tn, *tin, *tout;
	int    *nb;
	int     solved;
	struct cfd_level lev[CFD_MAXLEV];
	int     nlev;
	double  p_out_last, dp_last;   /* ports of the last solution */
	double  hmin, kcap;            /* smallest side; the slot cap h^2 / 12 */
	double  mu_e;                  /* Brinkman viscosity, Pa s */
	double *rb;                    /* uncapped R per cell (Brinkman) */
	double *kf;                    /* per cell, the permeability factor of
				        * cfd_set_fraction_k (1: none) */
	struct cfd_faces fc[3];
};

/* One preconditioned conjugate-gradient solve of A x = b, the loop that
 * the Darcy pressure, the Brinkman pressure Schur complement and its inner
 * velocity solves share; the operator and the preconditioner are the
 * caller's.  On entry x holds the initial guess and r = b - A x; z, d, q
 * are scratch of n values.  mul: out = A v, < 0 to stop the solve (an
 * inner solve that failed); prec: z = M^-1 r with M symmetric positive
 * definite; jacobi (may be NULL): instead of prec, z = r / jacobi, done
 * in the pass that moves r; step (may be NULL): called with each step
 * length after x and r moved, for what the caller carries along (the
 * Brinkman velocities). */
struct cfd_cg {
	size_t  n;
	double *x, *r, *z, *d, *q;
	int   (*mul)(void *ctx, const double *v, double *out);
	void  (*prec)(void *ctx, const double *r, double *z);
	const double *jacobi;
	void  (*step)(void *ctx, double alpha);
	void   *ctx;
	double  tol;     /* stop when |r| <= tol |b| */
	int     maxit;
};

/* cfd_solve.c: runs cg to |r| <= tol bn (bn = |b|); returns the
 * iterations, or -1 when maxit passed (*resid = |r| / bn then) or mul
 * failed (*resid untouched).  On success *resid = |r| / bn. */
int    cfd_cg_solve(const struct cfd_cg *cg, double bn, double *resid);
double cfd_dot(const double *a, const double *b, size_t n);

/* Resistivity of cell i at superficial speed u, floored at mu / kmax. */
double cfd_cell_res(const struct cfd *c, size_t i, double u);

/* cfd_solve.c: the Darcy operator's preconditioner z = M^-1 r (ctx: the
 * struct cfd), in the shape of struct cfd_cg's prec. */
void cfd_apply_precond(void *ctx, const double *r, double *z);

/* cfd_brink.c: faces allocated once, freed; the solve from the gauge p in
 * c->p with c->rb set and the capped Darcy operator assembled (returns
 * outer iterations, -1 if an iteration cap passed); a cell's outward
 * fluxes from the face velocities. */
int  cfd_brink_alloc(struct cfd *c);
void cfd_brink_free(struct cfd *c);
int  cfd_brink_solve(struct cfd *c, double *resid);
void cfd_brink_precond_res(struct cfd *c);
void cfd_brink_cell_flux(const struct cfd *c, size_t i, double f[NSLOT]);

/* cfd_mg.c: the multigrid preconditioner's levels (allocated once), its
 * coarse operators (after each assembly) and one V-cycle z = M^-1 r. */
int  cfd_mg_alloc(struct cfd *c);
void cfd_mg_free(struct cfd *c);
void cfd_mg_setup(struct cfd *c);
void cfd_mg_apply(const struct cfd *c, const double *r, double *z);

#endif
