/* cfd_mg.c -- an aggregation multigrid V-cycle as the preconditioner of
 * the pressure solve.
 *
 * Each coarser level joins 2 x 2 x 2 cells (fewer on an axis of one cell)
 * into one; its operator is the Galerkin product P^T A P with piecewise-
 * constant P, which for this finite-volume stencil is again a 7-point
 * operator: the transmissibilities across an aggregate's faces add up, and
 * the ports' terms add into its diagonal.  The cycle is one forward
 * Gauss-Seidel sweep before the coarse correction and one backward sweep
 * after it, with 40 symmetric sweeps on the coarsest level, so the
 * preconditioner is symmetric positive definite as conjugate gradients
 * needs.  Iterations then grow slowly with the grid instead of with its
 * side. */
#include <stdlib.h>
#include "cfd_impl.h"

static void
sweep(size_t nc, const double *diag, const int *nb, const double *tn,
      const double *r, double *z, int backward)
{
	for (size_t k = 0; k < nc; k++) {
		size_t i = backward ? nc - 1 - k : k;
		double s = r[i];
		for (int q = 0; q < NSLOT; q++) {
			int j = nb[i * NSLOT + q];
			if (j >= 0)
				s += tn[i * NSLOT + q] * z[j];
		}
		z[i] = s / diag[i];
	}
}

int
cfd_mg_alloc(struct cfd *c)
{
	int n[3] = { c->n[0], c->n[1], c->n[2] };
	size_t fine = c->nc;

	c->nlev = 0;
	while (fine > 64 && c->nlev < CFD_MAXLEV) {
		struct cfd_level *L = &c->lev[c->nlev];
		int m[3];
		for (int a = 0; a < 3; a++)
			m[a] = (n[a] + 1) / 2;
		L->n[0] = m[0]; L->n[1] = m[1]; L->n[2] = m[2];
		L->nc = (size_t)m[0] * (size_t)m[1] * (size_t)m[2];
		L->agg = malloc(fine * sizeof(int));
		L->diag = calloc(L->nc, sizeof(double));
		L->r = calloc(L->nc, sizeof(double));
		L->z = calloc(L->nc, sizeof(double));
		L->tn = calloc(L->nc * NSLOT, sizeof(double));
		L->nb = calloc(L->nc * NSLOT, sizeof(int));
		c->nlev++;
		if (!L->agg || !L->diag || !L->r || !L->z || !L->tn || !L->nb)
			return -1;
		for (size_t i = 0; i < fine; i++) {
			size_t ix = i % (size_t)n[0], iy = (i / (size_t)n[0]) % (size_t)n[1];
			size_t iz = i / ((size_t)n[0] * (size_t)n[1]);
			L->agg[i] = (int)(ix / 2 + (size_t)m[0] * (iy / 2 + (size_t)m[1] * (iz / 2)));
		}
		if (L->nc == fine)
			break;
		n[0] = m[0]; n[1] = m[1]; n[2] = m[2];
		fine = L->nc;
	}
	return 0;
}

void
cfd_mg_free(struct cfd *c)
{
	for (int l = 0; l < c->nlev; l++) {
		struct cfd_level *L = &c->lev[l];
		free(L->agg); free(L->diag); free(L->r); free(L->z); free(L->tn); free(L->nb);
	}
	c->nlev = 0;
}

/* The coarse operators from the assembled fine one. */
void
cfd_mg_setup(struct cfd *c)
{
	size_t fine = c->nc;
	const double *fd = c->diag, *ft = c->tn;
	const int *fn = c->nb;

	for (int l = 0; l < c->nlev; l++) {
		struct cfd_level *L = &c->lev[l];
		for (size_t i = 0; i < L->nc; i++) {
			L->diag[i] = 0.0;
			for (int q = 0; q < NSLOT; q++) {
				L->tn[i * NSLOT + q] = 0.0;
				L->nb[i * NSLOT + q] = -1;
			}
		}
		for (size_t i = 0; i < fine; i++) {
			int a = L->agg[i];
			L->diag[a] += fd[i];
			for (int q = 0; q < NSLOT; q++) {
				int j = fn[i * NSLOT + q];
				if (j < 0)
					continue;
				int b = L->agg[j];
				if (b == a) {
					L->diag[a] -= ft[i * NSLOT + q];
				} else {
					L->nb[(size_t)a * NSLOT + q] = b;
					L->tn[(size_t)a * NSLOT + q] += ft[i * NSLOT + q];
				}
			}
		}
		fine = L->nc;
		fd = L->diag; ft = L->tn; fn = L->nb;
	}
}

static void
vcycle(const struct cfd *c, int l, size_t nc, const double *diag, const int *nb,
       const double *tn, const double *r, double *z)
{
	if (l == c->nlev) {
		for (size_t i = 0; i < nc; i++)
			z[i] = 0.0;
		for (int s = 0; s < 40; s++) {
			sweep(nc, diag, nb, tn, r, z, 0);
			sweep(nc, diag, nb, tn, r, z, 1);
		}
		return;
	}
	const struct cfd_level *L = &c->lev[l];
	for (size_t i = 0; i < nc; i++)
		z[i] = 0.0;
	sweep(nc, diag, nb, tn, r, z, 0);
	for (size_t i = 0; i < L->nc; i++)
		L->r[i] = 0.0;
	for (size_t i = 0; i < nc; i++) {
		double s = r[i] - diag[i] * z[i];
		for (int q = 0; q < NSLOT; q++) {
			int j = nb[i * NSLOT + q];
			if (j >= 0)
				s += tn[i * NSLOT + q] * z[j];
		}
		L->r[L->agg[i]] += s;
	}
	vcycle(c, l + 1, L->nc, L->diag, L->nb, L->tn, L->r, L->z);
	for (size_t i = 0; i < nc; i++)
		z[i] += L->z[L->agg[i]];
	sweep(nc, diag, nb, tn, r, z, 1);
}

void
cfd_mg_apply(const struct cfd *c, const double *r, double *z)
{
	vcycle(c, 0, c->nc, c->diag, c->nb, c->tn, r, z);
}
