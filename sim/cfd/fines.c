/* fines.c -- fines as Lagrangian parcels through a frozen pack (fines.h
 * has the model; this file the bookkeeping that makes it exact). */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "fines.h"
#include "fines_search.h"
#include "err.h"

#define PI 3.14159265358979323846
#define SLIDE_SPEEDUP 1.5      /* potential flow's surface speed round a sphere */
#define MAX_CONTACTS 6         /* per sub-step, then it stops at the last one */
#define THROAT_SAMPLES 1024   /* points the pack's mean throat is taken over */
#define KBOLTZ 1.380649e-23    /* J/K */
#define A_ETA  1e-20           /* J: the Hamaker constant of the collision
				* efficiency when none is given */
#define FACE_GRAINS 128        /* grains the pore faces are counted on */
#define FACE_DIRS   512        /* directions sampled on each of them */
#define PHI_JAM     0.64       /* the most solid a cell's pores hold: fines at
				* random close packing (Scott and Kilgour, J.
				* Phys. D 2, 863, 1969; fines.h "The pores' room") */
#define CAKE_G  (32.0 * 0.36 * 0.36 * 0.36 / (180.0 * 0.64 * 0.64))
			       /* a shut throat's conductance over an open one's,
				* times (d_t / d_f)^2: a plug of the fines at
				* porosity 0.36 (Kozeny-Carman, 180) against a
				* Poiseuille tube (d_t^2 / 32) (fines.h) */
#define PORE_SIDE   8          /* lattice points per cell side, the pore estimate */

struct fines {
	struct fines_params p;
	size_t  nc;
	double  h[3], L[3];
	/* the pack, copied: centres interleaved, radii; binned (CSR) */
	size_t  ng;
	double *gc, *gr;
	double  rmin, rmax;
	int     pper[3];
	int     nb[3];
	double  bh[3];
	size_t *bstart, *blist;
	size_t *gcell;     /* the cell of each grain's centre */
	double *gS;        /* per cell, the surface of the grains centred in it, m2 */
	double *coat;      /* per cell, the deposits' thickness on its grains, m */
	double *dep0;      /* per cell, deposits not of this handle's parcels, m3 */
	/* the flow */
	double *U, *alpha;
	double *winl;      /* inlet cells (j + ny k): cumulative share of the inflow */
	/* the parcels */
	size_t  cap;
	struct fines_parcel *pc;
	long   *last;      /* the grain of the last contact, -1 none */
	double *path;      /* LAMBDA: path length left before capture, m */
	double *xc;        /* 3 per slot: where its last collision draw was */
	double *xt;        /* 3 per slot: where it last went through a throat */
	double *tres;      /* parcel-seconds per cell in the step under way */
	double *cres;      /* fines per m3 of fluid per cell, the last step's */
	int     cset;      /* cres holds something */
	size_t *act, nact; /* suspended slots, in slot order of arrival */
	size_t *freel, nfree;
	uint64_t *nret;    /* retained parcels per cell */
	double *dep;
	struct fines_books b;
	double  carry;     /* injected mass not yet a whole parcel, kg */
	uint64_t rng;
	double  tau, gp[3], fadh, mm, vp;
	double  nfines;    /* fines per parcel */
	double  dt2;       /* m2, the pack's 90 % point of the local throat^2 */
	struct fsearch *srch; /* per sub-bin candidates of the contact search
			       * (fines_search.h); NULL: the full gather */
	/* pore blocking (fines.h): the pack's pore faces, the throats shut */
	struct fines_network net;
	double *nthr;      /* per cell, pore faces (throats) */
	double *shut;      /* per cell, throats shut by this handle's parcels */
	double *sthr;      /* per slice across the flow (x index), its throats */
	double *shutw;     /* per slice, the shut throats' effective-medium weights */
	double *shutq;     /* per slice, their flux shares summed */
	double *shutw0, *shutq0;   /* the same carried (amounts, not shares) */
	double *cnts, *cntb;       /* per slice, throats shut by straining, bridging */
	double  gm, emtD, gref2;   /* the clean medium's g_m, its d/dg_m; the
				    * faces' mean d_t^2 (g = (d_t^2 / gref2)^2) */
	int     cake;      /* the capture being decided is on a shut face */
	int     wedge;     /* the capture being made is a wedge in a junction */
	double *pshut;     /* per slot, the throats its capture shut (retain) */
	int     net_ok;    /* net, nthr, sthr, gm... computed for this pack */
	double *pore;      /* per cell, its clean pore volume, m3 (fines.h) */
	int     pore_ok;   /* pore holds this pack's (or the caller's) */
	double *ftbuf;     /* FACE_GRAINS x FACE_DIRS, scratch of pack_faces */
	double *fdt;       /* the faces' local throats, m, ascending (nfdt) */
	size_t  nfdt, nface;   /* faces found open, and all */
};

static long first_hit_set(const struct fines *f, const double x[3], const double s[3], const long *gs, int k, double *th);
static int in_grain(const struct fines *f, const double x[3]);
static int in_set(const long *gs, int k, long g);
static size_t cell_of(const struct fines *f, const double x[3]);
static void fluid_at(const struct fines *f, size_t c, double u[3]);
static void rel(const struct fines *f, size_t g, const double x[3], double d[3]);
static void build_search(struct fines *f);
static double arch_share(const struct fines *f, size_t c);
static void release_slot(struct fines *f, size_t id);
/* splitmix64: small, seedable with any value, good enough for the
 * injection points and the capture draws. */
static double
urand(struct fines *f)
{
	uint64_t z = (f->rng += UINT64_C(0x9e3779b97f4a7c15));
	z = (z ^ (z >> 30)) * UINT64_C(0xbf58476d1ce4e5b9);
	z = (z ^ (z >> 27)) * UINT64_C(0x94d049bb133111eb);
	z ^= z >> 31;
	return ((double)(z >> 11) + 0.5) * 0x1.0p-53;
}

static double dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

double
fines_drag_factor(double re)
{
	return re <= 0.1 ? 1.0 : 1.0 + 0.15 * pow(re, 0.687);
}

size_t fines_ngrains(const struct fines *f) { return f->ng; }

/* The drag on a fine of d at a wall in a flow of speed u: O'Neill's wall
 * factor wf times Stokes's 3 pi mu d u, with Schiller-Naumann's
 * correction at the fine's Re.  The one force every adhesion balance of
 * this module weighs (attachment, arches, drag release). */
static double
wall_drag(double wf, double mu, double rho, double d, double u)
{
	double re = rho * u * d / mu;

	return wf * 3.0 * PI * mu * d * fines_drag_factor(re) * u;
}

int
fines_drag_holds(double d_f, double f_adh, int held, double mu, double rho, double u,
		 double wf)
{
	return (double)held * f_adh > wall_drag(wf > 0 ? wf : 1.7009, mu, rho, d_f, u);
}

void
fines_books(const struct fines *f, struct fines_books *b)
{
	*b = f->b;
}

const struct fines_parcel *
fines_parcels(const struct fines *f, size_t *n)
{
	*n = f->cap;
	return f->pc;
}

static void
free_pack(struct fines *f)
{
	free(f->gc); free(f->gr); free(f->bstart); free(f->blist); free(f->gcell);
	fsearch_free(f->srch);
	f->srch = NULL;
	free(f->ftbuf);
	f->ftbuf = NULL;
	free(f->fdt);
	f->fdt = NULL;
	f->net_ok = 0;
	f->gc = f->gr = NULL;
	f->bstart = f->blist = NULL;
	f->gcell = NULL;
	f->ng = 0;
}

void
fines_free(struct fines *f)
{
	if (!f)
		return;
	free_pack(f);
	free(f->U); free(f->alpha); free(f->winl); free(f->gS); free(f->coat); free(f->dep0); free(f->pc); free(f->last); free(f->path);
	free(f->xc); free(f->xt); free(f->tres); free(f->cres); free(f->pshut);
	free(f->act); free(f->freel); free(f->nret); free(f->dep);
	free(f->nthr); free(f->shut); free(f->sthr); free(f->shutw); free(f->shutq); free(f->shutw0);
	free(f->shutq0); free(f->cnts); free(f->cntb); free(f->pore);
	free(f);
}

static size_t
cell_of(const struct fines *f, const double x[3])
{
	int i[3];
	for (int a = 0; a < 3; a++) {
		double s = floor((x[a] - f->p.lo[a]) / f->h[a]);
		i[a] = s < 0 ? 0 : s >= f->p.n[a] ? f->p.n[a] - 1 : (int)s;
	}
	return (size_t)i[0] + (size_t)f->p.n[0] * ((size_t)i[1] + (size_t)f->p.n[1] * (size_t)i[2]);
}

static void
fluid_at(const struct fines *f, size_t c, double u[3])
{
	for (int a = 0; a < 3; a++)
		u[a] = f->U[3 * c + a] / f->alpha[c];
}

/* The bins of axis a within `span` of coordinate xa, each once. */
static int
axis_bins(const struct fines *f, int a, double xa, int span, int *out)
{
	int nb = f->nb[a], k = 0;
	double s = floor((xa - f->p.lo[a]) / f->bh[a]);
	int b;

	if (2 * span + 1 >= nb) {
		for (int i = 0; i < nb; i++)
			out[k++] = i;
		return k;
	}
	if (f->pper[a]) {
		b = (int)(s - nb * floor(s / nb));
	} else {
		b = s < 0 ? 0 : s >= nb ? nb - 1 : (int)s;
	}
	for (int o = -span; o <= span; o++) {
		int bi = b + o;
		if (f->pper[a])
			bi = (bi + nb) % nb;
		else if (bi < 0 || bi >= nb)
			continue;
		out[k++] = bi;
	}
	return k;
}

/* d = c_g - x, by the nearest image on the pack's periodic axes. */
static inline void
rel(const struct fines *f, size_t g, const double x[3], double d[3])
{
	for (int a = 0; a < 3; a++) {
		d[a] = f->gc[3 * g + a] - x[a];
		/* within 0.49 L the nearest image is this one (nearbyint 0) */
		if (f->pper[a] && !(fabs(d[a]) < 0.49 * f->L[a]))
			d[a] -= f->L[a] * nearbyint(d[a] / f->L[a]);
	}
}

/* Grain g's radius with the deposits of its cell on it (fines.h,
 * "Deposits narrow the throats"). */
static double
rad(const struct fines *f, size_t g)
{
	return f->gr[g] + f->coat[f->gcell[g]];
}

/* The deposits' thickness per cell: retained volume over the surface of
 * the cell's grains. */
static void
update_coat(struct fines *f)
{
	for (size_t c = 0; c < f->nc; c++)
		f->coat[c] = f->gS[c] > 0 ? ((double)f->nret[c] * f->vp + f->dep0[c]) / f->gS[c]
					  : 0.0;
	if (f->srch && !fsearch_covers(f->srch, f->coat, f->nc))
		build_search(f);        /* a coat outgrew the contact lists */
}

/* Visit the grains of the bins within span of x: calls back with the
 * grain index.  Written as a macro-free loop over a small index set. */
#define FOR_GRAINS(f, x, span, g)                                              \
	for (int ib_[3][2 * (span) + 1], nb_[3] = {                       \
		     axis_bins(f, 0, (x)[0], span, ib_[0]),                    \
		     axis_bins(f, 1, (x)[1], span, ib_[1]),                    \
		     axis_bins(f, 2, (x)[2], span, ib_[2]) },                  \
		 o_ = 0; o_ < nb_[0] * nb_[1] * nb_[2]; o_++)                  \
		for (size_t b_ = (size_t)ib_[0][o_ % nb_[0]] +                 \
			(size_t)f->nb[0] * ((size_t)ib_[1][(o_ / nb_[0]) % nb_[1]] + \
			(size_t)f->nb[1] * (size_t)ib_[2][o_ / (nb_[0] * nb_[1])]), \
			k_ = f->bstart[b_], g = 0;                              \
		     k_ < f->bstart[b_ + 1] && ((g = f->blist[k_]), 1); k_++)

static void sub3(const double a[3], const double b[3], double o[3]) { for (int k = 0; k < 3; k++) o[k] = a[k] - b[k]; }

static void
cross(const double a[3], const double b[3], double o[3])
{
	o[0] = a[1] * b[2] - a[2] * b[1];
	o[1] = a[2] * b[0] - a[0] * b[2];
	o[2] = a[0] * b[1] - a[1] * b[0];
}

/* The largest circle between two grains (centres A, B, radii ra, rb) on
 * their centre line: its centre mid-gap. */
static void
midgap(const double A[3], double ra, const double B[3], double rb, double X[3])
{
	double d[3], l;
	sub3(B, A, d);
	l = sqrt(dot(d, d));
	double s = l > 0 ? (ra + 0.5 * (l - ra - rb)) / l : 0.0;
	for (int k = 0; k < 3; k++)
		X[k] = A[k] + s * d[k];
}

/* One grain j of fines_throat's scan round P (not the grain hit): keeps
 * the two nearest surfaces, the earlier one on a tie. */
static inline void
near2(const struct fines *f, size_t grain, size_t j, const double P[3], double *s1, long *nb1,
      double c1[3], double *s2, long *nb2, double c2[3])
{
	double d[3];
	if (j == grain)
		return;
	rel(f, j, P, d);
	double dd = dot(d, d), rj = rad(f, j);
	/* no sqrt for a grain that is surely no nearer than the second:
	 * the margin keeps sd >= s2 there in floating point */
	if (*s2 < INFINITY && *s2 + rj > 0 && dd > (*s2 + rj) * (*s2 + rj) * (1.0 + 1e-9))
		return;
	double sd = sqrt(dd) - rj;
	if (sd < *s1) {
		*s2 = *s1; *nb2 = *nb1; memcpy(c2, c1, 3 * sizeof *c1);
		*s1 = sd; *nb1 = (long)j;
		for (int a = 0; a < 3; a++) c1[a] = P[a] + d[a];
	} else if (sd < *s2) {
		*s2 = sd; *nb2 = (long)j;
		for (int a = 0; a < 3; a++) c2[a] = P[a] + d[a];
	}
}

double
fines_throat(const struct fines *f, size_t grain, const double nin[3])
{
	double n[3], P[3], nn;
	long nb1 = -1, nb2 = -1;
	double s1 = INFINITY, s2 = INFINITY, c1[3] = { 0 }, c2[3] = { 0 };

	if (!f || grain >= f->ng || !nin)
		return -1.0;
	nn = sqrt(dot(nin, nin));
	if (!(nn > 0) || !isfinite(nn))
		return -1.0;
	for (int a = 0; a < 3; a++) {
		n[a] = nin[a] / nn;
		P[a] = f->gc[3 * grain + a] + rad(f, grain) * n[a];
	}
	/* the face the fine is entering: the grain hit and the two grains
	 * whose surfaces are nearest the contact point.  (Not over the
	 * contact search's lists: those reach about a third of a grain
	 * radius, and the second nearest surface is farther in nine
	 * contacts of ten.) */
	FOR_GRAINS(f, P, 1, j)
		near2(f, grain, j, P, &s1, &nb1, c1, &s2, &nb2, c2);
	double bmin = fmin(f->bh[0], fmin(f->bh[1], f->bh[2]));
	if (nb1 < 0)
		return bmin;              /* no neighbour within a bin: open */
	const double *A = f->gc + 3 * grain;
	double ra = rad(f, grain), r1 = rad(f, (size_t)nb1), X[3];
	if (nb2 < 0) {
		midgap(A, ra, c1, r1, X);
	} else {
		double r2 = rad(f, (size_t)nb2), e1[3], e2[3], e3[3], m[3], w[3], num[3];
		sub3(c1, A, e1);
		sub3(c2, A, e2);
		sub3(c2, c1, e3);
		cross(e1, e2, m);
		double mm = dot(m, m);
		/* acute at every corner: the circumcentre lies inside the face */
		int acute = dot(e1, e2) > 0 && -dot(e1, e3) > 0 && dot(e2, e3) > 0 &&
			    mm > 1e-12 * dot(e1, e1) * dot(e2, e2);
		if (acute) {
			for (int a = 0; a < 3; a++)
				w[a] = dot(e1, e1) * e2[a] - dot(e2, e2) * e1[a];
			cross(w, m, num);
			for (int a = 0; a < 3; a++)
				X[a] = A[a] + num[a] / (2.0 * mm);
		} else {
			/* obtuse: the constriction is the gap of the longest edge */
			double l1 = dot(e1, e1), l2 = dot(e2, e2), l3 = dot(e3, e3);
			if (l1 >= l2 && l1 >= l3)
				midgap(A, ra, c1, r1, X);
			else if (l2 >= l3)
				midgap(A, ra, c2, r2, X);
			else
				midgap(c1, r1, c2, r2, X);
		}
	}
	/* the circle's radius: the nearest surface of the three (or two) */
	double rho = INFINITY, d[3];
	sub3(X, A, d);
	rho = fmin(rho, sqrt(dot(d, d)) - ra);
	sub3(X, c1, d);
	rho = fmin(rho, sqrt(dot(d, d)) - r1);
	if (nb2 >= 0) {
		sub3(X, c2, d);
		rho = fmin(rho, sqrt(dot(d, d)) - rad(f, (size_t)nb2));
	}
	if (2.0 * rho > bmin)
		return bmin;
	return rho > 0 ? 2.0 * rho : 0.0;
}

static int
cmp_dbl(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

/* The contact search's per sub-bin lists (fines_search.h), for segments up
 * to SLIDE_SPEEDUP max_move (a sub-step's move, sped up along a grain) and
 * coats up to twice today's thickest, at least a tenth of the smallest
 * grain; fines_step rebuilds them when a coat outgrows that.  Without
 * memory for them the full gather does the same work, slower. */
static void
build_search(struct fines *f)
{
	double mc = 0.0;

	fsearch_free(f->srch);
	f->srch = NULL;
	if (!f->ng)
		return;
	for (size_t c = 0; c < f->nc; c++)
		mc = fmax(mc, f->coat[c]);
	struct fsearch_pack sp = {
		.ng = f->ng, .gc = f->gc, .gr = f->gr, .gcell = f->gcell, .coat = f->coat,
		.bstart = f->bstart, .blist = f->blist, .half_df = 0.5 * f->p.d_f,
	};
	for (int a = 0; a < 3; a++) {
		sp.nb[a] = f->nb[a];
		sp.bh[a] = f->bh[a];
		sp.lo[a] = f->p.lo[a];
		sp.L[a] = f->L[a];
		sp.pper[a] = f->pper[a];
	}
	f->srch = fsearch_new(&sp, SLIDE_SPEEDUP * f->mm * 1.001, fmax(2.0 * mc, 0.1 * f->rmin),
			      NULL, 0);
}

/* The two grains (other than g) whose surfaces are nearest P, -1 if
 * none within the 27 bins: the face of the pore at P (fines.h). */
static void
nearest2(const struct fines *f, size_t g, const double P[3], long *j1, long *j2)
{
	double s1 = INFINITY, s2 = INFINITY;

	*j1 = *j2 = -1;
	FOR_GRAINS(f, P, 1, j) {
		double d[3];
		if (j == g)
			continue;
		rel(f, j, P, d);
		double sd = sqrt(dot(d, d)) - rad(f, j);
		if (sd < s1) {
			s2 = s1; *j2 = *j1;
			s1 = sd; *j1 = (long)j;
		} else if (sd < s2) {
			s2 = sd; *j2 = (long)j;
		}
	}
}

/* The pore faces of the pack (fines.h, "Pore blocking"): on FACE_GRAINS
 * grains, the distinct faces (pairs of nearest neighbours) met over
 * FACE_DIRS directions, all and open (local throat > 0), and the distinct
 * neighbours n_e; then the throats per grain, (n_e - 2) open / all (3 n_e
 * - 6 faces, each of three grains), the pore network's coordination 4 x
 * open / all, and per cell the throats, its grains times that.  A fixed stream of
 * its own: the parcels' is not touched. */
static void
pack_faces(struct fines *f)
{
	struct fines_network nw = { 0 };
	size_t nface = 0;
	double *ft = f->ftbuf;

	uint64_t keep = f->rng;
	long pr[FACE_DIRS][2];
	unsigned char op[FACE_DIRS];
	long nbl[2 * FACE_DIRS];
	size_t ns = f->ng < FACE_GRAINS ? f->ng : FACE_GRAINS;
	double all = 0, open = 0, deg = 0;

	memset(f->nthr, 0, f->nc * sizeof *f->nthr);
	f->rng = UINT64_C(0xface5);
	for (size_t k = 0; k < ns; k++) {
		size_t g = f->ng <= FACE_GRAINS ? k : (size_t)(urand(f) * (double)f->ng);
		int np = 0, nn = 0;
		if (g >= f->ng)
			g = f->ng - 1;
		for (int s = 0; s < FACE_DIRS; s++) {
			double n[3], nl, P[3];
			long j1, j2;
			do {
				for (int a = 0; a < 3; a++)
					n[a] = 2 * urand(f) - 1;
				nl = dot(n, n);
			} while (nl > 1.0 || nl < 1e-6);
			nl = sqrt(nl);
			for (int a = 0; a < 3; a++) {
				n[a] /= nl;
				P[a] = f->gc[3 * g + a] + rad(f, g) * n[a];
			}
			nearest2(f, g, P, &j1, &j2);
			if (j2 < 0)
				continue;
			long a = j1 < j2 ? j1 : j2, b = j1 < j2 ? j2 : j1;
			int i;
			for (i = 0; i < np && (pr[i][0] != a || pr[i][1] != b); i++)
				;
			if (i == np) {
				double t = fines_throat(f, g, n);
				pr[np][0] = a;
				pr[np][1] = b;
				op[np++] = t > 0;
				ft[nface++] = t > 0 ? t : 0.0;
				for (int e = 0; e < 2; e++) {
					long j = e ? b : a;
					int m;
					for (m = 0; m < nn && nbl[m] != j; m++)
						;
					if (m == nn)
						nbl[nn++] = j;
				}
			}
		}
		all += np;
		for (int i = 0; i < np; i++)
			open += op[i];
		deg += nn;
	}
	f->rng = keep;
	if (ns) {
		nw.faces = all / (double)ns;
		nw.open_faces = open / (double)ns;
		nw.degree = deg / (double)ns;
		/* faces from the neighbours, 3 n_e - 6 a grain (the faces
		 * found directly miss the smallest, 15-20 % fewer), a third
		 * of them its own, the open share of them throats */
		nw.throats_per_grain = nw.degree - 2.0;
		nw.z = 4.0;
	}
	/* the open faces' throats, ascending, for the arches' share (fines.h
	 * "Arches that fail") */
	f->nfdt = 0;
	for (size_t i = 0; i < nface; i++)
		if (ft[i] > 0)
			f->fdt[f->nfdt++] = ft[i];
	qsort(f->fdt, f->nfdt, sizeof *f->fdt, cmp_dbl);
	f->nface = nface;
	/* the clean network's effective medium, with g = d_t^4 (Poiseuille)
	 * over the faces found, closed ones as bonds of g 0 */
	f->gref2 = 0.0;
	for (size_t i = 0; i < nface; i++) {
		f->gref2 += ft[i] * ft[i] / (double)nface;
		if (ft[i] > 0 && ft[i] <= f->p.d_f)
			nw.strain_share += 1.0 / (double)nface;
		else if (ft[i] > f->p.d_f && f->p.d_f > f->p.bridge_ratio * ft[i])
			nw.bridge_share += 1.0 / (double)nface;
	}
	for (size_t i = 0; i < nface; i++) {
		double r = f->gref2 > 0 ? ft[i] * ft[i] / f->gref2 : 0.0;
		ft[i] = r * r;
	}
	f->gm = fines_emt_medium(ft, nface, 4.0, &f->emtD);
	nw.g_medium = f->gm;
	nw.throat2 = f->gref2;
	nw.faces_sampled = (double)nface;
	f->net = nw;
	for (size_t i = 0; i < f->ng; i++)
		f->nthr[f->gcell[i]] += nw.throats_per_grain;
	memset(f->sthr, 0, (size_t)f->p.n[0] * sizeof *f->sthr);
	for (size_t c = 0; c < f->nc; c++)
		f->sthr[c % (size_t)f->p.n[0]] += f->nthr[c];
	f->net_ok = 1;
}

/* The pore network of the pack, counted the first time it is needed (a
 * parcel shuts a throat, or a caller asks): a handle whose fines never
 * strain or bridge does not pay for it.  Allocates nothing (ftbuf is
 * set_pack's); a cache, so const callers may fill it. */
static void
need_net(const struct fines *cf)
{
	struct fines *f = (struct fines *)cf;
	if (!f->net_ok)
		pack_faces(f);
}

static int
set_pack(struct fines *f, const struct cfd_pack *pk, char *err, size_t errlen)
{
	size_t ng = pk ? pk->n : 0, nbins;
	double rmin = INFINITY, rmax = 0;

	if (pk && ng) {
		if (!pk->x || !pk->y || !pk->z || !pk->r)
			return fr_fail(err, errlen, FR_EINVAL, "fines: pack of %g grains without its "
				    "arrays", (double)ng);
		for (int a = 0; a < 3; a++) {
			double tol = 1e-9 * f->L[a];
			if (fabs(pk->lo[a] - f->p.lo[a]) > tol || fabs(pk->hi[a] - f->p.hi[a]) > tol)
				return fr_fail(err, errlen, FR_EINVAL, "fines: pack box [%g, %g] m on "
					    "axis %d, the grid's [%g, %g] m; expected the same box",
					    pk->lo[a], pk->hi[a], a, f->p.lo[a], f->p.hi[a]);
		}
		for (size_t i = 0; i < ng; i++) {
			double r = pk->r[i];
			if (!(r > 0) || !isfinite(r) || !isfinite(pk->x[i]) || !isfinite(pk->y[i]) ||
			    !isfinite(pk->z[i]))
				return fr_fail(err, errlen, FR_EINVAL, "fines: grain %g: radius %g m or "
					    "its centre not finite and positive", (double)i, r);
			rmin = fmin(rmin, r);
			rmax = fmax(rmax, r);
		}
	}
	double *gc = NULL, *gr = NULL;
	size_t *bstart = NULL, *blist = NULL;
	int nb[3] = { 1, 1, 1 };
	double mm = f->p.max_move, bh[3];

	if (!(mm > 0)) {
		double hmin = fmin(f->h[0], fmin(f->h[1], f->h[2]));
		mm = ng ? 0.2 * rmin : 0.25 * hmin;
	}
	for (int a = 0; a < 3; a++) {
		if (ng) {
			double side = 2.0 * rmax + f->p.d_f + mm;
			nb[a] = (int)floor(f->L[a] / side);
			if (nb[a] < 1)
				nb[a] = 1;
			if (nb[a] > 1024)
				nb[a] = 1024;
		}
		bh[a] = f->L[a] / nb[a];
	}
	nbins = (size_t)nb[0] * nb[1] * nb[2];
	gc = malloc((ng ? ng : 1) * 3 * sizeof *gc);
	gr = malloc((ng ? ng : 1) * sizeof *gr);
	bstart = calloc(nbins + 1, sizeof *bstart);
	blist = malloc((ng ? ng : 1) * sizeof *blist);
	if (!gc || !gr || !bstart || !blist) {
		free(gc); free(gr); free(bstart); free(blist);
		return fr_fail(err, errlen, FR_ENOMEM, "fines: no memory for %g grains",
			    (double)ng);
	}
	size_t *gcell = malloc((ng ? ng : 1) * sizeof *gcell);
	if (!gcell) {
		free(gc); free(gr); free(bstart); free(blist);
		return fr_fail(err, errlen, FR_ENOMEM, "fines: no memory for %g grains",
			    (double)ng);
	}
	free_pack(f);
	f->gc = gc; f->gr = gr; f->bstart = bstart; f->blist = blist; f->gcell = gcell;
	f->ng = ng;
	f->rmin = ng ? rmin : 0;
	f->rmax = rmax;
	f->mm = mm;
	for (int a = 0; a < 3; a++) {
		f->nb[a] = nb[a];
		f->bh[a] = bh[a];
		f->pper[a] = pk ? pk->periodic[a] != 0 : 0;
	}
	/* centres into the box on the periodic axes, then counting sort by bin
	 * (stable: grains of a bin in index order) */
	size_t *bin = (size_t *)blist;   /* the bin of each grain, for now */
	for (size_t i = 0; i < ng; i++) {
		double x[3] = { pk->x[i], pk->y[i], pk->z[i] };
		for (int a = 0; a < 3; a++)
			if (f->pper[a])
				x[a] -= f->L[a] * floor((x[a] - f->p.lo[a]) / f->L[a]);
		memcpy(gc + 3 * i, x, sizeof x);
		gr[i] = pk->r[i];
	}
	memset(f->gS, 0, f->nc * sizeof *f->gS);
	for (size_t i = 0; i < ng; i++) {
		gcell[i] = cell_of(f, gc + 3 * i);
		f->gS[gcell[i]] += 4.0 * PI * gr[i] * gr[i];
	}
	update_coat(f);
	for (size_t i = 0; i < ng; i++) {
		size_t b = 0, mul = 1;
		for (int a = 0; a < 3; a++) {
			double s = floor((gc[3 * i + a] - f->p.lo[a]) / bh[a]);
			int bi = s < 0 ? 0 : s >= nb[a] ? nb[a] - 1 : (int)s;
			b += mul * (size_t)bi;
			mul *= (size_t)nb[a];
		}
		bin[i] = b;
		bstart[b + 1]++;
	}
	for (size_t b = 0; b < nbins; b++)
		bstart[b + 1] += bstart[b];
	{
		/* place in a second pass with a cursor per bin; reuse gr-sized
		 * scratch is not possible, so walk bins (ng small enough) */
		size_t *cur = malloc((nbins + 1) * sizeof *cur);
		size_t *tmp = malloc((ng ? ng : 1) * sizeof *tmp);
		if (!cur || !tmp) {
			free(cur); free(tmp);
			free_pack(f);
			return fr_fail(err, errlen, FR_ENOMEM, "fines: no memory for %g bins",
				    (double)nbins);
		}
		memcpy(cur, bstart, (nbins + 1) * sizeof *cur);
		memcpy(tmp, bin, (ng ? ng : 1) * sizeof *tmp);
		for (size_t i = 0; i < ng; i++)
			blist[cur[tmp[i]]++] = i;
		free(cur);
		free(tmp);
	}
	build_search(f);
	/* the pack's mean square local throat, over random points of its
	 * grains (a fixed stream of its own: the parcels' is not touched) */
	f->dt2 = 0.0;
	if (ng) {
		uint64_t keep = f->rng;
		double t2[THROAT_SAMPLES];
		f->rng = UINT64_C(0x5eed);
		for (int k = 0; k < THROAT_SAMPLES; k++) {
			size_t g = (size_t)(urand(f) * (double)ng);
			double n[3] = { 2 * urand(f) - 1, 2 * urand(f) - 1, 2 * urand(f) - 1 };
			double t = fines_throat(f, g < ng ? g : ng - 1, n);
			t2[k] = t > 0 ? t * t : 0.0;
		}
		qsort(t2, THROAT_SAMPLES, sizeof t2[0], cmp_dbl);
		f->dt2 = t2[9 * THROAT_SAMPLES / 10];
		f->rng = keep;
	}
	f->net_ok = 0;
	f->pore_ok = 0;
	if (!(f->ftbuf = malloc((size_t)FACE_GRAINS * FACE_DIRS * sizeof *f->ftbuf)) ||
	    !(f->fdt = malloc((size_t)FACE_GRAINS * FACE_DIRS * sizeof *f->fdt))) {
		free_pack(f);
		return fr_fail(err, errlen, FR_ENOMEM, "fines: no memory for the pack's faces");
	}
	return 0;
}

int
fines_set_pack(struct fines *f, const struct cfd_pack *pk, char *err, size_t errlen)
{
	if (!f)
		return fr_fail(err, errlen, FR_EINVAL, "fines: no handle");
	return set_pack(f, pk, err, errlen);
}

struct fines *
fines_new(const struct fines_params *p, const struct cfd_pack *pk, char *err, size_t errlen)
{
	struct fines *f;
	size_t nc = 1;

	if (!p) {
		fr_fail(err, errlen, FR_EINVAL, "fines: no parameters");
		return NULL;
	}
	for (int a = 0; a < 3; a++) {
		if (p->n[a] < 1 || !(p->hi[a] > p->lo[a]) || !isfinite(p->lo[a]) ||
		    !isfinite(p->hi[a])) {
			fr_fail(err, errlen, FR_EINVAL, "fines: axis %d: %d cells over [%g, %g] m; "
			     "expected >= 1 cell and lo < hi", a, p->n[a], p->lo[a], p->hi[a]);
			return NULL;
		}
		nc *= (size_t)p->n[a];
	}
	if (!(p->mu > 0) || !(p->rho > 0) || !isfinite(p->mu) || !isfinite(p->rho)) {
		fr_fail(err, errlen, FR_EINVAL, "fines: mu = %g Pa s, rho = %g kg/m3; expected both > 0",
		     p->mu, p->rho);
		return NULL;
	}
	if (!(p->d_f > 0) || !(p->rho_f > 0) || !isfinite(p->d_f) || !isfinite(p->rho_f)) {
		fr_fail(err, errlen, FR_EINVAL, "fines: d_f = %g m, rho_f = %g kg/m3; expected both > 0",
		     p->d_f, p->rho_f);
		return NULL;
	}
	if (!(p->m_parcel > 0) || !isfinite(p->m_parcel)) {
		fr_fail(err, errlen, FR_EINVAL, "fines: m_parcel = %g kg; expected > 0",
		     p->m_parcel);
		return NULL;
	}
	unsigned cap = p->capture ? p->capture : FINES_CAP_PHYSICAL;
	if ((cap & ~15u) || ((cap & FINES_CAP_LAMBDA) && cap != FINES_CAP_LAMBDA) ||
	    (cap == FINES_CAP_LAMBDA && !(p->lambda > 0 && isfinite(p->lambda)))) {
		fr_fail(err, errlen, FR_EINVAL, "fines: capture bits %g with lambda = %g 1/m; expected "
		     "bits of 1|2|4, or 8 alone with lambda > 0", (double)cap, p->lambda);
		return NULL;
	}
	if (p->bridge_ratio < 0 || p->u_detach < 0 || p->f_adh < 0 || p->hamaker < 0 ||
	    p->z0 < 0 || p->wall_factor < 0 || p->max_move < 0 || p->temp < 0 ||
	    p->collision < 0 || p->collision > 1 || !isfinite(p->collision)) {
		fr_fail(err, errlen, FR_EINVAL, "fines: bridge_ratio = %g, collision = %g; expected "
		     "collision in [0, 1] and no negative ratio, speed, force, length or "
		     "temperature", p->bridge_ratio, p->collision);
		return NULL;
	}
	for (int a = 0; a < 3; a++)
		if (!isfinite(p->g[a])) {
			fr_fail(err, errlen, FR_EINVAL, "fines: gravity component %g m/s2; expected "
			     "finite", p->g[a]);
			return NULL;
		}
	f = calloc(1, sizeof *f);
	if (!f) {
		fr_fail(err, errlen, FR_ENOMEM, "fines: no memory");
		return NULL;
	}
	f->p = *p;
	f->p.capture = cap;
	if (!(f->p.z0 > 0)) f->p.z0 = 0.4e-9;
	if (!(f->p.wall_factor > 0)) f->p.wall_factor = 1.7009;
	if (!(f->p.bridge_ratio > 0)) f->p.bridge_ratio = 0.1;
	if (!(f->p.temp > 0)) f->p.temp = 298.15;
	if (!f->p.capacity) f->p.capacity = 65536;
	f->nc = nc;
	for (int a = 0; a < 3; a++) {
		f->L[a] = p->hi[a] - p->lo[a];
		f->h[a] = f->L[a] / p->n[a];
	}
	f->cap = f->p.capacity;
	f->U = calloc(3 * nc, sizeof *f->U);
	f->alpha = malloc(nc * sizeof *f->alpha);
	f->winl = calloc(nc / (size_t)p->n[0], sizeof *f->winl);
	f->gS = calloc(nc, sizeof *f->gS);
	f->coat = calloc(nc, sizeof *f->coat);
	f->dep0 = calloc(nc, sizeof *f->dep0);
	f->pc = calloc(f->cap, sizeof *f->pc);
	f->last = malloc(f->cap * sizeof *f->last);
	f->path = calloc(f->cap, sizeof *f->path);
	f->xc = calloc(3 * f->cap, sizeof *f->xc);
	f->xt = calloc(3 * f->cap, sizeof *f->xt);
	f->tres = calloc(nc, sizeof *f->tres);
	f->cres = calloc(nc, sizeof *f->cres);
	f->act = malloc(f->cap * sizeof *f->act);
	f->freel = malloc(f->cap * sizeof *f->freel);
	f->nret = calloc(nc, sizeof *f->nret);
	f->dep = calloc(nc, sizeof *f->dep);
	f->nthr = calloc(nc, sizeof *f->nthr);
	f->shut = calloc(nc, sizeof *f->shut);
	f->sthr = calloc((size_t)p->n[0], sizeof *f->sthr);
	f->shutw = calloc((size_t)p->n[0], sizeof *f->shutw);
	f->shutq = calloc((size_t)p->n[0], sizeof *f->shutq);
	f->shutw0 = calloc((size_t)p->n[0], sizeof *f->shutw0);
	f->shutq0 = calloc((size_t)p->n[0], sizeof *f->shutq0);
	f->cnts = calloc((size_t)p->n[0], sizeof *f->cnts);
	f->cntb = calloc((size_t)p->n[0], sizeof *f->cntb);
	f->pore = calloc(nc, sizeof *f->pore);
	f->pshut = calloc(f->cap, sizeof *f->pshut);
	if (!f->pore || !f->pshut ||
	    !f->U || !f->alpha || !f->winl || !f->gS || !f->coat || !f->dep0 || !f->pc || !f->last || !f->path || !f->xc || !f->xt || !f->tres || !f->cres || !f->act || !f->freel ||
	    !f->nret || !f->dep || !f->nthr || !f->shut || !f->sthr || !f->shutw ||
	    !f->shutq || !f->shutw0 || !f->shutq0 || !f->cnts || !f->cntb) {
		fines_free(f);
		fr_fail(err, errlen, FR_ENOMEM, "fines: no memory for %g parcels over %g cells",
		     (double)p->capacity, (double)nc);
		return NULL;
	}
	for (size_t c = 0; c < nc; c++)
		f->alpha[c] = 1.0;
	for (size_t j = 0; j < nc / (size_t)p->n[0]; j++)
		f->winl[j] = (double)(j + 1) / (double)(nc / (size_t)p->n[0]);
	for (size_t i = 0; i < f->cap; i++) {
		f->freel[i] = f->cap - 1 - i;   /* pops slot 0 first */
		f->last[i] = -1;
	}
	f->nfree = f->cap;
	f->rng = p->seed;
	f->tau = p->rho_f * p->d_f * p->d_f / (18.0 * p->mu);
	for (int a = 0; a < 3; a++)
		f->gp[a] = p->g[a] * (1.0 - p->rho / p->rho_f);
	f->fadh = p->f_adh > 0 ? p->f_adh
			       : f->p.hamaker * p->d_f / (12.0 * f->p.z0 * f->p.z0);
	f->vp = p->m_parcel / p->rho_f;
	f->nfines = f->vp / (PI / 6.0 * p->d_f * p->d_f * p->d_f);
	f->b.m_parcel = p->m_parcel;
	if (set_pack(f, pk, err, errlen)) {
		fines_free(f);
		return NULL;
	}
	return f;
}

/* The throats a parcel retained by mech at a throat of d_t shuts (fines.h,
 * "Pore blocking"): a bridge is an arch of k = ceil(d_t / d_f) fines,
 * so its fines / k; a fine strained at a throat it does not fit closes
 * it alone, so its fines; a fine strained on a face already shut (the
 * cake), wedged in a junction (d_t above d_f: it sits in the crevice,
 * out of the flow) or attached shuts none. */
static double
shuts(const struct fines *f, int mech, double d_t)
{
	if (mech == FINES_BRIDGE && d_t > 0)
		return f->nfines / ceil(d_t / f->p.d_f * (1.0 - 1e-12));
	if (mech == FINES_STRAIN && !f->cake && d_t > 0 && d_t <= f->p.d_f)
		return f->nfines;
	return 0.0;
}

/* The share of the flow through shut throats in cell c's slice across
 * the flow, own and carried, at most 1: the chance that a fine taken into
 * a face meets a shut one (fines.h: per slice, as the bridging law's
 * concentration). */
static double
shut_share(const struct fines *f, size_t c)
{
	size_t i = c % (size_t)f->p.n[0];
	if (!f->net_ok || !(f->sthr[i] > 0))
		return 0.0;
	return fmin(1.0, (f->shutq[i] + f->shutq0[i]) / f->sthr[i]);
}

/* The clean pore volume of each cell (fines.h "The pores' room"), the
 * first time a capture needs it, unless the caller set it: the share of
 * a PORE_SIDE^3 lattice of points at the centres of equal sub-cells that
 * is outside every grain (bare radii: the pores before any deposit), times
 * the cell's volume.  Deterministic (no draw from the parcels' stream);
 * allocates nothing; a cache, so const callers may fill it. */
static void
need_pore(const struct fines *cf)
{
	struct fines *f = (struct fines *)cf;
	double vc = f->h[0] * f->h[1] * f->h[2];
	size_t nx = (size_t)f->p.n[0], ny = (size_t)f->p.n[1];

	if (f->pore_ok)
		return;
	for (size_t c = 0; c < f->nc; c++) {
		size_t ic[3] = { c % nx, (c / nx) % ny, c / (nx * ny) };
		int out = 0;
		for (int l = 0; l < PORE_SIDE * PORE_SIDE * PORE_SIDE; l++) {
			int li[3] = { l % PORE_SIDE, (l / PORE_SIDE) % PORE_SIDE,
				      l / (PORE_SIDE * PORE_SIDE) };
			double x[3];
			int in = 0;
			for (int a = 0; a < 3; a++)
				x[a] = f->p.lo[a] + ((double)ic[a] + (li[a] + 0.5) / PORE_SIDE) * f->h[a];
			if (f->ng) {
				FOR_GRAINS(f, x, 1, g) {
					double d[3];
					rel(f, g, x, d);
					if (dot(d, d) < f->gr[g] * f->gr[g]) {
						in = 1;
						break;
					}
				}
			}
			out += !in;
		}
		f->pore[c] = vc * (double)out / (double)(PORE_SIDE * PORE_SIDE * PORE_SIDE);
	}
	f->pore_ok = 1;
}

/* Whether cell c has room for one more parcel's solid: its deposits (this
 * handle's and the carried) and the parcel within PHI_JAM of its pores. */
static int
room(const struct fines *f, size_t c)
{
	need_pore(f);
	double cap = PHI_JAM * f->pore[c];
	return (double)(f->nret[c] + 1) * f->vp + f->dep0[c] <= cap * (1.0 + 1e-12);
}

/* Retain parcel id at x by mech (on grain g, local throat d_t, at time t).
 * A cell whose pores are full (room) takes no more: the fine is strained
 * at the face of the jammed fines, i.e. retained in the nearest cell
 * upstream along its row with room, at that cell's downstream face, by
 * straining, shutting nothing (books.jammed); when no cell upstream has
 * room (the row is jammed to the inlet) it is turned back, out through
 * the inlet (books.turned, in out_inlet), its slot freed: returns 0, 1
 * when retained. */
static int
retain(struct fines *f, size_t id, const double x[3], int mech, long g, double d_t, double t)
{
	struct fines_parcel *q = &f->pc[id];
	size_t c = cell_of(f, x), nx = (size_t)f->p.n[0];
	double y[3];

	memcpy(y, x, sizeof y);
	if (!room(f, c)) {
		size_t i = c % nx, k = i;
		while (k > 0 && !room(f, c - (i - k + 1)))
			k--;
		if (k == 0) {
			/* jammed to the inlet: it cannot have come in; it stays
			 * upstream of the pack, with the fines at its face */
			f->b.turned++;
			f->b.out_inlet++;
			f->b.suspended--;
			f->cake = 0;
			f->wedge = 0;
			release_slot(f, id);
			return 0;
		}
		c -= i - k + 1;
		y[0] = f->p.lo[0] + ((double)k - 1e-6) * f->h[0];   /* the face of cell k */
		mech = FINES_STRAIN;
		g = -1;
		d_t = 0.0;
		f->cake = 1;           /* on the jammed fines: shuts nothing */
		f->wedge = 0;          /* held by the jammed fines, not adhesion */
		f->b.jammed++;
	}
	memcpy(q->x, y, sizeof q->x);
	q->v[0] = q->v[1] = q->v[2] = 0.0;
	q->state = FINES_RETAINED;
	q->mech = mech;
	q->grain = g;
	q->d_t = f->cake ? 0.0 : d_t;   /* a shut face: 0 for the fine (fines.h) */
	q->t = t;
	q->cell = c;
	q->held = mech == FINES_ATTACH ? 1 : f->wedge ? 2 : 0;
	f->pshut[id] = 0.0;
	f->nret[q->cell]++;
	{
		double ns = shuts(f, mech, d_t);
		size_t i = q->cell % (size_t)f->p.n[0];
		if (ns > 0)
			need_net(f);
		/* no more throats shut than the slice has of the kind: fines
		 * strained beyond them pile into throats already shut */
		double *cnt = mech == FINES_STRAIN ? f->cnts : f->cntb;
		double cap = ns > 0 ? f->sthr[i] * (mech == FINES_STRAIN ? f->net.strain_share
								 : arch_share(f, q->cell)) : 0.0;
		ns = fmin(ns, fmax(0.0, cap - cnt[i]));
		if (ns > 0) {
			double r = f->gref2 > 0 ? d_t * d_t / f->gref2 : 0.0;
			cnt[i] += ns;
			f->pshut[id] = ns;
			f->shut[q->cell] += ns;
			f->shutw[i] += ns * fines_emt_weight(r * r, f->gm, f->emtD, 4.0);
			f->shutq[i] += ns * r;
		}
	}
	f->cake = 0;
	f->wedge = 0;
	f->b.suspended--;
	f->b.retained++;
	f->b.by_mech[mech]++;
	return 1;
}

static void
release_slot(struct fines *f, size_t id)
{
	memset(&f->pc[id], 0, sizeof f->pc[id]);
	f->pshut[id] = 0.0;
	f->last[id] = -1;
	f->freel[f->nfree++] = id;
}

int
fines_set_flow(struct fines *f, const double *U, const double *alpha, char *err, size_t errlen)
{
	int n = 0;

	if (!f || !U || !alpha)
		return fr_fail(err, errlen, FR_EINVAL, "fines: set_flow without its arrays");
	for (size_t c = 0; c < f->nc; c++) {
		if (!(alpha[c] > 0 && alpha[c] <= 1) || !isfinite(U[3 * c]) ||
		    !isfinite(U[3 * c + 1]) || !isfinite(U[3 * c + 2]))
			return fr_fail(err, errlen, FR_EINVAL, "fines: cell %g: fluid fraction %g or its "
				    "velocity out of range; expected alpha in (0, 1], U finite",
				    (double)c, alpha[c]);
	}
	memcpy(f->U, U, 3 * f->nc * sizeof *U);
	memcpy(f->alpha, alpha, f->nc * sizeof *alpha);
	{
		/* the inflow through each inlet cell's face (equal faces) */
		size_t nx = (size_t)f->p.n[0], nyz = f->nc / nx;
		double sum = 0.0;
		for (size_t j = 0; j < nyz; j++) {
			sum += fmax(U[3 * (nx * j)], 0.0);
			f->winl[j] = sum;
		}
		for (size_t j = 0; j < nyz; j++)
			f->winl[j] = sum > 0 ? f->winl[j] / sum : (double)(j + 1) / (double)nyz;
	}
	if (!(f->p.u_detach > 0) && !f->p.release)
		return 0;
	for (size_t id = 0; id < f->cap; id++) {
		struct fines_parcel *q = &f->pc[id];
		double u[3];
		if (q->state != FINES_RETAINED || !(q->mech == FINES_ATTACH || q->held > 0))
			continue;
		fluid_at(f, q->cell, u);
		double us = sqrt(dot(u, u));
		int go = f->p.u_detach > 0 && q->mech == FINES_ATTACH && us > f->p.u_detach;
		if (f->p.release && q->held > 0 &&
		    !fines_drag_holds(f->p.d_f, f->fadh, q->held, f->p.mu, f->p.rho, us,
				      f->p.wall_factor))
			go = 1;
		if (!go)
			continue;
		if (f->pshut[id] > 0) {
			/* a wedged fine that shut a throat opens it again */
			size_t i = q->cell % (size_t)f->p.n[0];
			double ns = f->pshut[id], r = f->gref2 > 0 ? q->d_t * q->d_t / f->gref2 : 0.0;
			f->cnts[i] = fmax(0.0, f->cnts[i] - ns);
			f->shut[q->cell] = fmax(0.0, f->shut[q->cell] - ns);
			f->shutw[i] = fmax(0.0, f->shutw[i] - ns * fines_emt_weight(r * r, f->gm,
										f->emtD, 4.0));
			f->shutq[i] = fmax(0.0, f->shutq[i] - ns * r);
			f->pshut[id] = 0.0;
		}
		f->nret[q->cell]--;
		f->b.retained--;
		f->b.by_mech[q->mech]--;
		f->b.suspended++;
		f->b.detached++;
		q->state = FINES_SUSPENDED;
		q->mech = FINES_NONE;
		q->held = 0;
		f->last[id] = q->grain;   /* no second chance on the grain it left */
		memcpy(f->xc + 3 * id, q->x, sizeof q->x);
		memcpy(f->xt + 3 * id, q->x, sizeof q->x);
		memcpy(q->v, u, sizeof u);
		f->act[f->nact++] = id;
		n++;
	}
	if (n)
		update_coat(f);
	return n;
}

/* first_hit skipping the k grains of the contact set gs: the parcel is
 * on them and moves on none of their inward sides (cone_proj), so a
 * numerically grazing re-hit is not a new contact. */
static long
first_hit_set(const struct fines *f, const double x[3], const double s[3], const long *gs,
	      int k, double *th)
{
	double ss = dot(s, s), best = 2.0;
	long hit = -1;

	if (!f->ng || !(ss > 0))
		return -1;
	if (f->srch) {
		/* the same grains in the same order, less those out of reach */
		long g = fsearch_first_hit(f->srch, x, s, gs, k, th);
		if (g != FSEARCH_NA)
			return g;
	}
	FOR_GRAINS(f, x, 1, g) {
		double d[3], R = rad(f, g) + 0.5 * f->p.d_f;
		if (in_set(gs, k, (long)g) >= 0)
			continue;
		rel(f, g, x, d);
		double bq = dot(s, d), cq = dot(d, d) - R * R, t;
		if (bq <= 0)
			continue;                 /* moving away from it */
		if (!fsearch_seg_t(bq, cq, ss, &t))
			continue;
		if (t < best) {
			best = t;
			hit = (long)g;
		}
	}
	*th = best;
	return hit;
}

static double
gap(const struct fines *f, long a, long b)
{
	double d[3];
	rel(f, (size_t)b, f->gc + 3 * a, d);
	return sqrt(dot(d, d)) - rad(f, (size_t)a) - rad(f, (size_t)b);
}

/* P(m, x), the regularised lower incomplete gamma function: for a whole
 * m, the chance that a Poisson count of mean x is m or more; for a real
 * m it interpolates that smoothly.  The series below m + 1, the
 * continued fraction (modified Lentz) above, as in Press et al. */
static double
gammp(double m, double x)
{
	if (!(m > 0) || !(x > 0))
		return m > 0 ? 0.0 : 1.0;
	double lg = m * log(x) - x - lgamma(m);
	if (x < m + 1.0) {
		double ap = m, sum = 1.0 / m, del = sum;
		for (int k = 0; k < 500; k++) {
			ap += 1.0;
			del *= x / ap;
			sum += del;
			if (fabs(del) < fabs(sum) * 1e-15)
				break;
		}
		return fmin(1.0, sum * exp(lg));
	}
	double b = x + 1.0 - m, c = 1.0 / 1e-300, d = 1.0 / b, h = d;
	for (int i = 1; i < 500; i++) {
		double an = -i * (i - m);
		b += 2.0;
		d = an * d + b;
		if (fabs(d) < 1e-300) d = 1e-300;
		c = b + an / c;
		if (fabs(c) < 1e-300) c = 1e-300;
		d = 1.0 / d;
		double del = d * c;
		h *= del;
		if (fabs(del - 1.0) < 1e-15)
			break;
	}
	return fmax(0.0, 1.0 - exp(lg) * h);
}

double
fines_bridge_prob(double d_f, double d_t, double n_f, double ratio)
{
	if (!(d_f > 0) || !(d_t > 0) || !(n_f >= 0))
		return 0.0;
	if (d_f >= d_t)
		return 1.0;
	if (!(d_f > ratio * d_t))
		return 0.0;
	double nbar = n_f * 0.25 * PI * d_t * d_t * d_f;
	return gammp(ceil(d_t / d_f * (1.0 - 1e-12)) - 1.0, nbar);
}

double
fines_collision_eff(double d_f, double d_c, double eps, double U, double mu,
		    double drho_g, double temp, double hamaker)
{
	if (!(U > 0) || !(d_c > 0) || !(d_f > 0) || !(mu > 0))
		return 1.0;
	eps = fmin(fmax(eps, 0.2), 0.95);
	double g = cbrt(1.0 - eps), g5 = pow(g, 5.0), g6 = g5 * g;
	double As = 2.0 * (1.0 - g5) / (2.0 - 3.0 * g + 3.0 * g5 - 2.0 * g6);
	double kT = KBOLTZ * temp, ap = 0.5 * d_f;
	double NR = d_f / d_c;
	double Dinf = kT / (3.0 * PI * mu * d_f);
	double NPe = U * d_c / Dinf;
	double NvdW = hamaker / kT;
	double NA = hamaker / (12.0 * PI * mu * ap * ap * U);
	double NG = 2.0 * ap * ap * fabs(drho_g) / (9.0 * mu * U);
	double eD = 2.4 * cbrt(As) * pow(NR, -0.081) * pow(NPe, -0.715) * pow(NvdW, 0.052);
	double eI = 0.55 * As * pow(NR, 1.675) * pow(NA, 0.125);
	double eG = NG > 0 ? 0.22 * pow(NR, -0.24) * pow(NG, 1.11) * pow(NvdW, 0.053) : 0.0;
	double e = eD + eI + eG;
	return isfinite(e) ? fmin(e, 1.0) : 1.0;
}

/* The local number concentration of suspended fines (1/m3 of fluid) in
 * cell c: the last step's time average (fines.h). */
static double
conc_at(const struct fines *f, size_t c)
{
	return f->cres[c];
}

/* The collision draw at a contact at x on grain g: the fine reached the
 * grain's surface with the chance 1 - exp(-lambda_c s), s its advance
 * along the flow since its last draw, lambda_c = 3 (1 - eps) eta /
 * (2 d_c) the single-collector rate per unit bed length (fines.h). */
static double
advance(const struct fines *f, const double from[3], const double x[3], size_t c)
{
	double d[3], U[3], u2;
	for (int a = 0; a < 3; a++) {
		d[a] = x[a] - from[a];
		if (a && f->p.periodic[a])
			d[a] -= f->L[a] * nearbyint(d[a] / f->L[a]);
		U[a] = f->U[3 * c + a];
	}
	u2 = dot(U, U);
	return u2 > 0 ? dot(d, U) / sqrt(u2) : sqrt(dot(d, d));
}

/* Payatakes, Tien and Turian's unit bed element, the spacing of the
 * constrictions along the flow: (pi / (6 (1 - eps)))^(1/3) d_c. */
static double
ube_length(const struct fines *f, long g, size_t c)
{
	double s = fmax(1.0 - f->alpha[c], 0.05);
	return cbrt(PI / (6.0 * s)) * 2.0 * f->gr[g];
}

static int
collides(struct fines *f, size_t id, long g, const double x[3], size_t c)
{
	double *xc = f->xc + 3 * id, U[3], u2, adv;
	adv = advance(f, xc, x, c);
	for (int a = 0; a < 3; a++) {
		U[a] = f->U[3 * c + a];
		xc[a] = x[a];
	}
	u2 = dot(U, U);
	if (!(adv > 0))
		return 0;
	double dc = 2.0 * f->gr[g], eps = f->alpha[c];
	double eta = f->p.collision > 0 ? f->p.collision
		: fines_collision_eff(f->p.d_f, dc, eps, sqrt(u2), f->p.mu,
				      (f->p.rho_f - f->p.rho) * sqrt(dot(f->p.g, f->p.g)),
				      f->p.temp, f->p.hamaker > 0 ? f->p.hamaker : A_ETA);
	double lam = 1.5 * (1.0 - eps) * eta / dc;
	return urand(f) < -expm1(-lam * adv);
}

/* Whether an arch of fines across a throat of d_t holds where the mean
 * throat's speed is um (fines.h "Arches that fail"): the drag on its k =
 * ceil(d_t / d_f) fines at the throat's speed um d_t^2 / <d_t^2> within
 * the adhesion at its two ends, 2 F_adh.  k d_t^2 f(Re) grows with d_t,
 * so an arch holds in every throat up to some size and in none above. */
static int
holds_at(const struct fines *f, double d_t, double um)
{
	double k = ceil(d_t / f->p.d_f * (1.0 - 1e-12));
	double ut = um * (f->gref2 > 0 ? d_t * d_t / f->gref2 : 1.0);

	return k * wall_drag(f->p.wall_factor, f->p.mu, f->p.rho, f->p.d_f, ut) <= 2.0 * f->fadh;
}

/* The mean throat's speed in cell c of interstitial fluid u: |u|, over
 * the open share 1 - s of its slice's flow (at most 100 times). */
static double
throat_speed(const struct fines *f, const double u[3], size_t c)
{
	return sqrt(dot(u, u)) / fmax(1.0 - shut_share(f, c), 0.01);
}

static int
arch_holds(const struct fines *f, double d_t, const double u[3], size_t c)
{
	need_net(f);
	return holds_at(f, d_t, throat_speed(f, u, c));
}

/* The share of the pack's faces that an arch can shut in cell c now:
 * d_f < d_t < d_f / bridge_ratio, and (params.arch) the arch holds there
 * (a binary search on the ascending faces: holds_at is true up to a
 * size). */
static double
arch_share(const struct fines *f, size_t c)
{
	if (!f->p.arch)
		return f->net.bridge_share;
	if (!f->nface)
		return 0.0;
	double u[3], um, top = f->p.d_f / f->p.bridge_ratio;
	fluid_at(f, c, u);
	um = throat_speed(f, u, c);
	size_t lo = 0, hi = f->nfdt;    /* the first face above d_f, the first that fails */
	while (lo < hi) {
		size_t mid = lo + (hi - lo) / 2;
		if (f->fdt[mid] <= f->p.d_f)
			lo = mid + 1;
		else
			hi = mid;
	}
	size_t a = lo;
	hi = f->nfdt;
	while (lo < hi) {
		size_t mid = lo + (hi - lo) / 2;
		if (f->fdt[mid] < top && holds_at(f, f->fdt[mid], um))
			lo = mid + 1;
		else
			hi = mid;
	}
	return (double)(lo - a) / (double)f->nface;
}

/* Capture decision at a new contact with grain g, outward normal n, the
 * parcel id at x in a fluid u.  Returns the mechanism or FINES_NONE. */
static int
decide(struct fines *f, size_t id, long g, const double n[3], const double x[3],
       const double u[3], double *d_t)
{
	unsigned cap = f->p.capture;
	double df = f->p.d_f;
	size_t c = cell_of(f, x);

	*d_t = 0.0;
	f->cake = 0;
	if (cap & (FINES_CAP_STRAIN | FINES_CAP_BRIDGE)) {
		*d_t = fines_throat(f, (size_t)g, n);
	}
	/* one throat per unit bed element of advance, and of the faces met
	 * the one the flow takes it through: flux per unit area ~ d_t^2
	 * (fines.h) */
	if ((cap & (FINES_CAP_STRAIN | FINES_CAP_BRIDGE)) && f->dt2 > 0 &&
	    advance(f, f->xt + 3 * id, x, c) >= ube_length(f, g, c) &&
	    urand(f) < *d_t * *d_t / f->dt2) {
		memcpy(f->xt + 3 * id, x, 3 * sizeof *x);
		double ps = f->p.cake ? shut_share(f, c) : 0.0;
		if (f->p.arch && ps > 0 && ps < 1) {
			/* a shut throat keeps the flow of the fines that fill it
			 * (fines.h "Arches that fail"): r of an open one's */
			double r = CAKE_G * f->p.d_f * f->p.d_f / f->gref2;
			ps = ps * r / (1.0 - ps + ps * r);
		}
		if ((cap & FINES_CAP_STRAIN) && f->p.cake && ps > 0 && urand(f) < ps) {
			/* the face is shut: d_t 0 for this fine, strained on the
			 * fines that close it (the cake; fines.h) */
			f->cake = 1;
			f->b.caked++;
			return FINES_STRAIN;
		}
		if ((cap & FINES_CAP_STRAIN) && df >= *d_t)
			return FINES_STRAIN;
		if ((cap & FINES_CAP_BRIDGE) && df > f->p.bridge_ratio * *d_t && df < *d_t) {
			double pb = fines_bridge_prob(df, *d_t, conc_at(f, c), f->p.bridge_ratio);
			if (pb > 0 && urand(f) < pb) {
				if (!f->p.arch || arch_holds(f, *d_t, u, c))
					return FINES_BRIDGE;
				f->b.broken++;   /* formed and failed: the fines go on */
			}
		}
	}
	if ((cap & FINES_CAP_ATTACH) && collides(f, id, g, x, c)) {
		double us = sqrt(dot(u, u));
		double fd = wall_drag(f->p.wall_factor, f->p.mu, f->p.rho, df, us);

		if (f->fadh > fd && (!(f->p.u_detach > 0) || us < f->p.u_detach))
			return FINES_ATTACH;
	}
	return FINES_NONE;
}

/* The grain of the contact set (k of them) that is g, or -1. */
static int
in_set(const long *gs, int k, long g)
{
	for (int i = 0; i < k; i++)
		if (gs[i] == g)
			return i;
	return -1;
}

/* d admissible against the k contact normals: no inward part. */
static int
admissible(const double d[3], const double (*nrm)[3], int k)
{
	double dl = sqrt(dot(d, d));
	for (int i = 0; i < k; i++)
		if (dot(d, nrm[i]) < -1e-12 * dl)
			return 0;
	return 1;
}

/* The fluid's motion at a contact (fines.h, "Contact with the pack"): the
 * projection of r onto the cone of directions that enter none of the k
 * (<= 3) grains touched, {d : d . n_i >= 0}.  For a convex cone that is
 * the longest admissible one of r itself, its projections onto each
 * contact plane and onto each crease (the line n_i x n_j): every
 * candidate is an orthogonal projection, |r - p|^2 = |r|^2 - |p|^2.  All
 * zero: walled in. */
static void
cone_proj(double r[3], const double (*nrm)[3], int k)
{
	double best[3] = { 0, 0, 0 }, bl = -1.0, c[3];

	if (admissible(r, nrm, k))
		return;
	for (int i = 0; i < k; i++) {
		double rn = dot(r, nrm[i]);
		for (int a = 0; a < 3; a++)
			c[a] = r[a] - rn * nrm[i][a];
		double cl = dot(c, c);
		if (cl > bl && admissible(c, nrm, k)) {
			bl = cl;
			memcpy(best, c, sizeof c);
		}
	}
	for (int i = 0; i < k; i++)
		for (int j = i + 1; j < k; j++) {
			double t[3], tt;
			cross(nrm[i], nrm[j], t);
			tt = dot(t, t);
			if (!(tt > 1e-18))
				continue;
			double rt = dot(r, t) / tt;
			for (int a = 0; a < 3; a++)
				c[a] = rt * t[a];
			double cl = dot(c, c);
			if (cl > bl && admissible(c, nrm, k)) {
				bl = cl;
				memcpy(best, c, sizeof c);
			}
		}
	memcpy(r, best, sizeof best);
}

/* A parcel walled in at x by the k grains of gs (normals nrm) leaves its
 * pore the way the fluid does, through the most open way out
 * (fines.h): of ESCAPE_DIRS directions (a random rotation of the 26 of a
 * cube's faces, edges and corners) that enter none of the grains
 * touched, the one with the largest clear run D (up to a grain radius)
 * times (1 + e . u / |u|) (none straight back against the flow).  e
 * gets it; returns D (0: no way out). */
static double
escape_dir(struct fines *f, const double x[3], const long *gs, const double (*nrm)[3], int k,
	   const double u[3], double e[3])
{
	double ul = sqrt(dot(u, u)), best = 0.0, bd = 0.0;
	double R[3][3], ax[3] = { 2 * urand(f) - 1, 2 * urand(f) - 1, 2 * urand(f) - 1 };
	double an = sqrt(dot(ax, ax)), ang = 2 * PI * urand(f);
	double lmax = f->rmax;

	/* Rodrigues' rotation about a random axis */
	if (!(an > 1e-6)) {
		ax[0] = 1; ax[1] = 0; ax[2] = 0; an = 1;
	}
	for (int a = 0; a < 3; a++)
		ax[a] /= an;
	double cs = cos(ang), sn = sin(ang);
	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 3; j++) {
			double kk = (i == j) ? cs : 0.0;
			double cr = 0.0;
			if (i != j) {
				int m = 3 - i - j;
				double sg = ((i + 1) % 3 == j) ? -1.0 : 1.0;
				cr = sg * ax[m] * sn;
			}
			R[i][j] = kk + (1 - cs) * ax[i] * ax[j] + cr;
		}
	for (int o = 0; o < 27; o++) {
		int l[3] = { o % 3 - 1, (o / 3) % 3 - 1, o / 9 - 1 };
		if (!l[0] && !l[1] && !l[2])
			continue;
		double d[3], dl = sqrt((double)(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]));
		for (int i = 0; i < 3; i++)
			d[i] = (R[i][0] * l[0] + R[i][1] * l[1] + R[i][2] * l[2]) / dl;
		if (!admissible(d, nrm, k))
			continue;
		double w = ul > 0 ? 1.0 + dot(d, u) / ul : 1.0;
		if (!(w > 0))
			continue;
		double seg[3], th = 1.0;
		for (int a = 0; a < 3; a++)
			seg[a] = lmax * d[a];
		long g = first_hit_set(f, x, seg, gs, k, &th);
		double D = g < 0 ? lmax : th * lmax;
		if (D * w > best) {
			best = D * w;
			bd = D;
			memcpy(e, d, sizeof d);
		}
	}
	return bd;
}

/* Move parcel id by s through the pack; capture, slide, boundaries.
 * tnow: the time at the start of the move, h its length (s).  Returns 1
 * when the parcel ended walled in with no way out (it waits), else 0. */
static int
move(struct fines *f, size_t id, double s[3], const double u[3], double tnow, double h)
{
	struct fines_parcel *q = &f->pc[id];
	double x[3], nrm[3][3];
	long gs[3];
	int ns = 0, blocked = 0, escaped = 0;
	int lam = f->p.capture == FINES_CAP_LAMBDA;
	double len0 = sqrt(dot(s, s)), done = 0.0;

	double s0[3], tl = 1.0;   /* the free displacement; the sub-step's time left */
	memcpy(s0, s, sizeof s0);
	memcpy(x, q->x, sizeof x);
	for (int k = 0; k <= MAX_CONTACTS; k++) {
		double th = 1.0, len = sqrt(dot(s, s));
		long g = k < MAX_CONTACTS ? first_hit_set(f, x, s, gs, ns, &th) : -1;
		if (k == MAX_CONTACTS)
			break;                  /* the rest of the sub-step at the last contact */
		if (g < 0)
			th = 1.0;
		if (lam && f->path[id] <= th * len) {
			double fr = len > 0 ? f->path[id] / len : 0.0, y[3];
			for (int a = 0; a < 3; a++)
				y[a] = x[a] + fr * s[a];
			for (int a = 1; a < 3; a++)
				if (f->p.periodic[a])
					y[a] -= f->L[a] * floor((y[a] - f->p.lo[a]) / f->L[a]);
			double tc = tnow + (len0 > 0 ? h * (done + f->path[id]) / len0 : 0.0);
			f->path[id] = 0.0;
			retain(f, id, y, FINES_LAMBDA, -1, 0.0, tc);
			return 0;
		}
		if (lam)
			f->path[id] -= th * len;
		done += th * len;
		for (int a = 0; a < 3; a++)
			x[a] += th * s[a];
		if (g < 0)
			break;
		/* the contact: the normal from the grain's centre (image) */
		double d[3], n[3], nd;
		rel(f, (size_t)g, x, d);
		nd = sqrt(dot(d, d));
		double R = rad(f, (size_t)g) + 0.5 * f->p.d_f;
		for (int a = 0; a < 3; a++) {
			n[a] = nd > 0 ? -d[a] / nd : (a == 0 ? -1.0 : 0.0);
			x[a] += d[a] + R * (1.0 + 1e-9) * n[a];   /* onto the sphere */
		}
		if (g != f->last[id]) {
			int mech = FINES_NONE;
			double d_t = 0.0;
			f->b.contacts++;
			if ((f->p.capture & FINES_CAP_STRAIN) && ns > 0 &&
			    gap(f, gs[ns - 1], g) < f->p.d_f) {
				/* pressed into the junction of two grains closer than
				 * the fine (wedging); it strains there only if it
				 * reached the surface (the collision draw) */
				if (collides(f, id, g, x, cell_of(f, x))) {
					/* held at its two contacts (fines.h "Drag
					 * release"): with params.release only while
					 * their adhesion beats the drag */
					if (!f->p.release ||
					    fines_drag_holds(f->p.d_f, f->fadh, 2, f->p.mu, f->p.rho,
							     sqrt(dot(u, u)), f->p.wall_factor)) {
						mech = FINES_STRAIN;
						f->wedge = 1;
						f->b.wedged++;
					} else
						f->b.swept++;
				}
			} else
				mech = decide(f, id, g, n, x, u, &d_t);
			if (mech != FINES_NONE) {
				if (mech == FINES_STRAIN && d_t == 0.0)
					d_t = fines_throat(f, (size_t)g, n);
				double tc = tnow + (len0 > 0 ? h * done / len0 : 0.0);
				for (int a = 1; a < 3; a++)
					if (f->p.periodic[a])
						x[a] -= f->L[a] * floor((x[a] - f->p.lo[a]) / f->L[a]);
				if (retain(f, id, x, mech, g, d_t, tc))
					f->last[id] = g;
				return 0;
			}
			f->last[id] = g;
		}
		/* the contact set: the grains touched in this sub-step (at most
		 * 3; a fourth replaces the oldest) */
		if (ns == 3) {
			memmove(gs, gs + 1, 2 * sizeof gs[0]);
			memmove(nrm, nrm + 1, 2 * sizeof nrm[0]);
			ns = 2;
		}
		gs[ns] = g;
		memcpy(nrm[ns], n, sizeof n);
		ns++;
		/* slide with the fluid: the rest of the displacement loses its
		 * parts into the grains touched (the fluid has no normal
		 * velocity at a wall) */
		double rem[3], rl;
		tl *= 1.0 - th;
		for (int a = 0; a < 3; a++)
			rem[a] = tl * s0[a];
		rl = tl * len0;
		cone_proj(rem, (const double (*)[3])nrm, ns);
		for (int a = 0; a < 3; a++)
			rem[a] *= SLIDE_SPEEDUP;
		double pl = sqrt(dot(rem, rem));
		if (!(pl > 1e-6 * rl) && rl > 0 && !escaped) {
			/* walled in: out through the most open way of its pore */
			double e[3] = { 0, 0, 0 }, D = escape_dir(f, x, gs, (const double (*)[3])nrm, ns, u, e);
			f->b.walled++;
			escaped = 1;
			if (D > 0) {
				double l = fmin(rl, D);
				for (int a = 0; a < 3; a++)
					rem[a] = l * e[a];
				pl = l;
			} else
				blocked = 1;
		}
		memcpy(s, rem, sizeof rem);
		double vn[3];
		memcpy(vn, q->v, sizeof vn);
		cone_proj(vn, (const double (*)[3])nrm, ns);
		memcpy(q->v, vn, sizeof vn);
		if (!(pl > 1e-6 * rl) || !(rl > 0))
			break;
	}
	/* the box: out through a port, wrap or reflect across the flow */
	if (x[0] >= f->p.hi[0] || x[0] < f->p.lo[0]) {
		if (x[0] >= f->p.hi[0])
			f->b.out_outlet++;
		else
			f->b.out_inlet++;
		f->b.suspended--;
		release_slot(f, id);
		return 0;
	}
	for (int a = 1; a < 3; a++) {
		if (f->p.periodic[a]) {
			x[a] -= f->L[a] * floor((x[a] - f->p.lo[a]) / f->L[a]);
			if (x[a] >= f->p.hi[a])
				x[a] = f->p.lo[a];
			continue;
		}
		for (int r = 0; r < 4 && (x[a] < f->p.lo[a] || x[a] > f->p.hi[a]); r++) {
			if (x[a] < f->p.lo[a])
				x[a] = 2 * f->p.lo[a] - x[a];
			else
				x[a] = 2 * f->p.hi[a] - x[a];
			q->v[a] = -q->v[a];
		}
		if (x[a] < f->p.lo[a] || x[a] > f->p.hi[a])
			x[a] = 0.5 * (f->p.lo[a] + f->p.hi[a]);
	}
	memcpy(q->x, x, sizeof x);
	return blocked;
}

int
fines_step(struct fines *f, double dt, char *err, size_t errlen)
{
	size_t keep = 0;

	if (!f || !(dt > 0) || !isfinite(dt))
		return fr_fail(err, errlen, FR_EINVAL, "fines: step dt = %g s; expected > 0",
			    f ? dt : 0.0);
	uint64_t m0 = f->b.moves;
	if (!f->nact && f->cset) {
		/* nothing suspended: no fines arrive anywhere */
		memset(f->cres, 0, f->nc * sizeof *f->cres);
		f->cset = 0;
	}
	for (size_t k = 0; k < f->nact; k++) {
		size_t id = f->act[k];
		struct fines_parcel *q = &f->pc[id];
		double t = 0.0;
		while (q->state == FINES_SUSPENDED && dt - t > 1e-12 * dt) {
			double u[3], rv[3], vinf[3], s[3];
			size_t c = cell_of(f, q->x);
			fluid_at(f, c, u);
			for (int a = 0; a < 3; a++)
				rv[a] = q->v[a] - u[a];
			double re = f->p.rho * sqrt(dot(rv, rv)) * f->p.d_f / f->p.mu;
			double tf = f->tau / fines_drag_factor(re);
			for (int a = 0; a < 3; a++)
				vinf[a] = u[a] + tf * f->gp[a];
			double sp = fmax(sqrt(dot(q->v, q->v)), sqrt(dot(vinf, vinf)));
			double h = dt - t;
			if (sp * h > f->mm)
				h = f->mm / sp;
			/* the exact relaxation over h with f frozen: unconditionally
			 * stable, exact in the Stokes range */
			double r = h / tf;   /* beyond 700, e^-r is 0 (and slow in libm) */
			double E = r < 700 ? exp(-r) : 0.0, om = r < 700 ? -tf * expm1(-r) : tf;
			for (int a = 0; a < 3; a++) {
				s[a] = vinf[a] * h + (q->v[a] - vinf[a]) * om;
				q->v[a] = vinf[a] + (q->v[a] - vinf[a]) * E;
			}
			f->b.moves++;
			f->tres[c] += h;
			move(f, id, s, u, f->b.time + t, h);
			t += h;
		}
		if (q->state == FINES_SUSPENDED)
			f->act[keep++] = id;
	}
	f->nact = keep;
	f->b.time += dt;
	update_coat(f);
	if (f->b.moves > m0) {
		/* the concentration the bridging law reads in the next step:
		 * each parcel's fines over the time it spent in each slice of
		 * cells across the flow, over the slice's fluid volume (fines.h:
		 * a kernel that holds many parcels, as the law is convex) */
		double vc = f->h[0] * f->h[1] * f->h[2];
		size_t nx = (size_t)f->p.n[0], nyz = f->nc / nx;
		for (size_t i = 0; i < nx; i++) {
			double tr = 0.0, vf = 0.0;
			for (size_t j = 0; j < nyz; j++) {
				tr += f->tres[i + nx * j];
				vf += vc * f->alpha[i + nx * j];
			}
			double nf = tr / dt * f->nfines / vf;
			for (size_t j = 0; j < nyz; j++) {
				f->cres[i + nx * j] = nf;
				f->tres[i + nx * j] = 0.0;
			}
		}
		f->cset = 1;
	}
	return 0;
}

long
fines_add(struct fines *f, const double x[3], const double v[3], char *err, size_t errlen)
{
	if (!f || !x)
		return fr_fail(err, errlen, FR_EINVAL, "fines: add without a position");
	for (int a = 0; a < 3; a++)
		if (!(x[a] >= f->p.lo[a] && x[a] < f->p.hi[a]) || (v && !isfinite(v[a])))
			return fr_fail(err, errlen, FR_EINVAL, "fines: parcel at %g m on axis %d, "
				    "box [%g, %g) m; expected inside the box, finite velocity",
				    x[a], a, f->p.lo[a], f->p.hi[a]);
	if (!f->nfree)
		return fr_fail(err, errlen, FR_ERANGE, "fines: all %g parcel slots in use; "
			    "expected a larger capacity", (double)f->cap);
	size_t id = f->freel[--f->nfree];
	struct fines_parcel *q = &f->pc[id];
	memset(q, 0, sizeof *q);
	memcpy(q->x, x, sizeof q->x);
	if (v)
		memcpy(q->v, v, sizeof q->v);
	else
		fluid_at(f, cell_of(f, x), q->v);
	q->state = FINES_SUSPENDED;
	q->grain = -1;
	q->cell = cell_of(f, x);
	f->last[id] = -1;
	memcpy(f->xc + 3 * id, x, 3 * sizeof *x);
	memcpy(f->xt + 3 * id, x, 3 * sizeof *x);
	f->path[id] = f->p.capture == FINES_CAP_LAMBDA ? -log(urand(f)) / f->p.lambda : 0.0;
	f->act[f->nact++] = id;
	f->b.injected++;
	f->b.suspended++;
	return (long)id;
}

/* Inside some grain's contact sphere? */
static int
in_grain(const struct fines *f, const double x[3])
{
	if (!f->ng)
		return 0;
	FOR_GRAINS(f, x, 1, g) {
		double d[3], R = rad(f, g) + 0.5 * f->p.d_f;
		rel(f, g, x, d);
		if (dot(d, d) < R * R)
			return 1;
	}
	return 0;
}

long
fines_inject(struct fines *f, double mass, char *err, size_t errlen)
{
	if (!f || !(mass >= 0) || !isfinite(mass))
		return fr_fail(err, errlen, FR_EINVAL, "fines: inject %g kg; expected >= 0",
			    f ? mass : 0.0);
	double tot = mass + f->carry;
	double nd = floor(tot / f->p.m_parcel + 1e-9);
	if (nd > (double)f->nfree)
		return fr_fail(err, errlen, FR_ERANGE, "fines: %g parcels to inject, %g slots free; "
			    "expected a larger capacity or a heavier parcel", nd, (double)f->nfree);
	long n = (long)nd;
	f->carry = fmax(0.0, tot - nd * f->p.m_parcel);
	size_t nyz = f->nc / (size_t)f->p.n[0];
	for (long k = 0; k < n; k++) {
		double x[3], r = urand(f);
		/* the inlet cell by its share of the inflow (bisection) */
		size_t lo = 0, hi = nyz - 1;
		while (lo < hi) {
			size_t mid = (lo + hi) / 2;
			if (f->winl[mid] < r)
				lo = mid + 1;
			else
				hi = mid;
		}
		int cj = (int)(lo % (size_t)f->p.n[1]), ck = (int)(lo / (size_t)f->p.n[1]);
		x[0] = f->p.lo[0] + 1e-9 * f->L[0];
		for (int t = 0; t < 32; t++) {
			x[1] = f->p.lo[1] + f->h[1] * (cj + urand(f));
			x[2] = f->p.lo[2] + f->h[2] * (ck + urand(f));
			if (!in_grain(f, x))
				break;
		}
		for (int a = 1; a < 3; a++)
			if (x[a] >= f->p.hi[a])
				x[a] = nextafter(f->p.hi[a], f->p.lo[a]);
		if (fines_add(f, x, NULL, err, errlen) < 0)
			return FR_ERANGE;   /* cannot happen: the slots were counted */
	}
	return n;
}

/* n parcels resting on a slab face (fines.h): in the wall cell `cell`,
 * x and y uniform over it, the centre d_f / 2 off the face, drawn again
 * (up to 32 times) while in a grain's contact sphere, as fines_inject
 * does at the inlet. */
long
fines_add_wall(struct fines *f, size_t cell, long n, char *err, size_t errlen)
{
	if (!f || cell >= f->nc || n < 0)
		return fr_fail(err, errlen, FR_EINVAL, "fines: %g parcels at the wall in cell %g; "
			    "expected a count >= 0 and a cell of the grid", (double)n, (double)cell);
	size_t nxy = (size_t)f->p.n[0] * (size_t)f->p.n[1];
	int ci = (int)(cell % (size_t)f->p.n[0]), cj = (int)(cell / (size_t)f->p.n[0]
							     % (size_t)f->p.n[1]);
	int ck = (int)(cell / nxy), top = ck == f->p.n[2] - 1;
	if (ck != 0 && !top)
		return fr_fail(err, errlen, FR_EINVAL, "fines: wall parcels in cell %g of layer %d; "
			    "expected a layer next to a face (0 or %d)", (double)cell, ck,
			    f->p.n[2] - 1);
	if ((double)n > (double)f->nfree)
		return fr_fail(err, errlen, FR_ERANGE, "fines: %g parcels from the wall, %g slots "
			    "free; expected a larger capacity or a heavier parcel", (double)n,
			    (double)f->nfree);
	for (long k = 0; k < n; k++) {
		double x[3];
		x[2] = top ? f->p.hi[2] - 0.5 * f->p.d_f * (1 + 1e-9)
			   : f->p.lo[2] + 0.5 * f->p.d_f * (1 + 1e-9);
		if (f->h[2] < f->p.d_f)
			x[2] = f->p.lo[2] + f->h[2] * (ck + 0.5);
		for (int t = 0; t < 32; t++) {
			x[0] = f->p.lo[0] + f->h[0] * (ci + urand(f));
			x[1] = f->p.lo[1] + f->h[1] * (cj + urand(f));
			if (!in_grain(f, x))
				break;
		}
		for (int a = 0; a < 2; a++)
			if (x[a] >= f->p.hi[a])
				x[a] = nextafter(f->p.hi[a], f->p.lo[a]);
		if (fines_add(f, x, NULL, err, errlen) < 0)
			return FR_ERANGE;   /* cannot happen: the slots were counted */
	}
	return n;
}

int
fines_set_carried(struct fines *f, const double *vol, char *err, size_t errlen)
{
	if (!f || !vol)
		return fr_fail(err, errlen, FR_EINVAL, "fines: carried deposits without their array");
	for (size_t c = 0; c < f->nc; c++)
		if (!(vol[c] >= 0) || !isfinite(vol[c]))
			return fr_fail(err, errlen, FR_EINVAL, "fines: carried deposit %g m3 in cell %g; "
				    "expected >= 0", vol[c], (double)c);
	memcpy(f->dep0, vol, f->nc * sizeof *vol);
	update_coat(f);
	return 0;
}

int
fines_set_pores(struct fines *f, const double *vol, char *err, size_t errlen)
{
	if (!f || !vol)
		return fr_fail(err, errlen, FR_EINVAL, "fines: pore volumes without their array");
	double vc = f->h[0] * f->h[1] * f->h[2];
	for (size_t c = 0; c < f->nc; c++)
		if (!(vol[c] >= 0) || !(vol[c] <= vc * (1.0 + 1e-9)))
			return fr_fail(err, errlen, FR_EINVAL, "fines: pore volume %g m3 in cell %g; "
				    "expected in [0, %g] (the cell's volume)", vol[c], (double)c, vc);
	memcpy(f->pore, vol, f->nc * sizeof *vol);
	f->pore_ok = 1;
	return 0;
}

const double *
fines_pores(const struct fines *f)
{
	need_pore(f);
	return f->pore;
}

const double *
fines_conc(const struct fines *f)
{
	return f->cres;
}

const double *
fines_deposit(struct fines *f)
{
	for (size_t c = 0; c < f->nc; c++)
		f->dep[c] = (double)f->nret[c] * f->vp;
	return f->dep;
}

int
fines_profile(const struct fines *f, int nbins, enum fines_mech mech, double *prof,
	      char *err, size_t errlen)
{
	if (!f || nbins < 1 || !prof || (int)mech < 0 || mech >= FINES_NMECH)
		return fr_fail(err, errlen, FR_EINVAL, "fines: profile of %g bins, mechanism %g; "
			    "expected >= 1 bin and a known mechanism", (double)nbins, (double)mech);
	for (int i = 0; i < nbins; i++)
		prof[i] = 0.0;
	for (size_t id = 0; id < f->cap; id++) {
		const struct fines_parcel *q = &f->pc[id];
		if (q->state != FINES_RETAINED || (mech != FINES_NONE && q->mech != (int)mech))
			continue;
		int b = (int)floor((q->x[0] - f->p.lo[0]) / f->L[0] * nbins);
		b = b < 0 ? 0 : b >= nbins ? nbins - 1 : b;
		prof[b] += f->p.m_parcel;
	}
	return 0;
}

double
fines_emt_perm(double p, double z, double floor)
{
	if (!(p > 0))
		return 1.0;
	if (!(z > 2))
		return floor;
	double k = 1.0 - p * z / (z - 2.0);
	return k > floor ? k : floor;
}

void
fines_network(const struct fines *f, struct fines_network *nw)
{
	need_net(f);
	*nw = f->net;
}

const double *fines_throats(const struct fines *f) { need_net(f); return f->nthr; }
const double *fines_shut(const struct fines *f) { return f->shut; }

double
fines_emt_medium(const double *g, size_t n, double z, double *dfdg)
{
	double a = 0.5 * z - 1.0, lo = 0.0, hi = 0.0, gm;

	if (dfdg)
		*dfdg = 0.0;
	if (!g || !n || !(a > 0))
		return 0.0;
	for (size_t i = 0; i < n; i++)
		hi = fmax(hi, g[i]);
	if (!(hi > 0))
		return 0.0;
	/* sum (g_m - g) / (g + a g_m) rises with g_m: bisection */
	for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; it++) {
		double m = 0.5 * (lo + hi), sum = 0.0;
		for (size_t i = 0; i < n; i++)
			sum += (m - g[i]) / (g[i] + a * m);
		if (sum > 0)
			hi = m;
		else
			lo = m;
	}
	gm = 0.5 * (lo + hi);
	if (dfdg && gm > 0) {
		double d = 0.0;
		for (size_t i = 0; i < n; i++)
			d += g[i] * (1.0 + a) / ((g[i] + a * gm) * (g[i] + a * gm));
		*dfdg = d / (double)n;
	}
	return gm;
}

double
fines_emt_weight(double g, double gm, double dfdg, double z)
{
	double a = 0.5 * z - 1.0;

	if (!(a > 0) || !(gm > 0) || !(dfdg > 0) || !(g >= 0))
		return a > 0 ? z / (z - 2.0) : 0.0;
	return (1.0 + a) * g / (a * (g + a * gm)) / (gm * dfdg);
}

int
fines_block(const struct fines *f, double *b, double *s, char *err, size_t errlen)
{
	if (!f || (!b && !s))
		return fr_fail(err, errlen, FR_EINVAL, "fines: block shares without an array");
	need_net(f);
	for (size_t c = 0; c < f->nc; c++) {
		size_t i = c % (size_t)f->p.n[0];
		double nt = f->sthr[i];
		if (b)
			b[c] = nt > 0 ? (f->shutw[i] + f->shutw0[i]) / nt : 0.0;
		if (s)
			s[c] = shut_share(f, c);
	}
	return 0;
}

int
fines_set_carried_block(struct fines *f, const double *b, const double *s, char *err,
			size_t errlen)
{
	if (!f || !b || !s)
		return fr_fail(err, errlen, FR_EINVAL, "fines: carried shut throats without their "
			    "arrays");
	for (size_t c = 0; c < f->nc; c++)
		if (!(b[c] >= 0) || !isfinite(b[c]) || !(s[c] >= 0 && s[c] <= 1))
			return fr_fail(err, errlen, FR_EINVAL, "fines: carried block %g, flow share "
				    "shut %g in cell %g; expected >= 0 and in [0, 1]", b[c], s[c],
				    (double)c);
	need_net(f);
	memset(f->shutw0, 0, (size_t)f->p.n[0] * sizeof *f->shutw0);
	memset(f->shutq0, 0, (size_t)f->p.n[0] * sizeof *f->shutq0);
	for (size_t c = 0; c < f->nc; c++) {
		size_t i = c % (size_t)f->p.n[0];
		f->shutw0[i] += b[c] * f->nthr[c];
		f->shutq0[i] += s[c] * f->nthr[c];
	}
	return 0;
}

double
fines_pending(const struct fines *f)
{
	return f->carry;
}
