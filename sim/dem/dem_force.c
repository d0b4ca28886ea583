/* dem_force.c -- the contact forces: Hertz-Mindlin with tangential history
 * between grains (from the half list) and against plane walls.
 *
 * The formulas are LIGGGHTS's (dem.h).  Each thread adds into its own
 * force arrays (thread 0 into the grains' own), and the others are summed
 * into them in thread order afterwards, so the result depends on the thread
 * count but never on timing. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif
#include "dem_impl.h"

#define SQRT_5_6 0.91287092917527685576

double
dem_ystar(const struct dem_material *a, const struct dem_material *b)
{
	return 1.0 / ((1.0 - a->nu * a->nu) / a->E + (1.0 - b->nu * b->nu) / b->E);
}

double
dem_gstar(const struct dem_material *a, const struct dem_material *b)
{
	return 1.0 / (2.0 * (2.0 - a->nu) * (1.0 + a->nu) / a->E
		      + 2.0 * (2.0 - b->nu) * (1.0 + b->nu) / b->E);
}

double
dem_beta(double e)
{
	double le = log(e);

	return le / sqrt(le * le + M_PI * M_PI);
}

/* Constants of one material pair. */
struct law {
	double y43;     /* 4/3 Y* */
	double y2;      /* 2 Y* */
	double g8;      /* 8 G* */
	double cd;      /* -2 sqrt(5/6) beta: gn = cd sqrt(Sn m*) */
	double gtr;     /* gt / gn = sqrt(St / Sn) = sqrt(4 G* / Y*) */
	double mu;
};

static void
law_init(struct law *l, const struct dem_material *a,
	 const struct dem_material *b, double e, double mu)
{
	double ys = dem_ystar(a, b), gs = dem_gstar(a, b);

	l->y43 = 4.0 / 3.0 * ys;
	l->y2 = 2.0 * ys;
	l->g8 = 8.0 * gs;
	l->cd = -2.0 * SQRT_5_6 * dem_beta(e);
	l->gtr = sqrt(4.0 * gs / ys);
	l->mu = mu;
}

double
dem_slab_force(double r, double ystar, double H, double dn, double *dp,
	       double *a, double *u)
{
	/* the elastic limit: mean Hertz pressure 4 Y* / (3 pi) sqrt(de / r) = H */
	const double hc = 3.0 * M_PI * H / (4.0 * ystar), dy = r * hc * hc;
	double p, a2, u0, x;

	*a = *u = 0.0;
	if (!(dn > 0.0))
		return 0.0;
	if (dn - *dp > dy)
		*dp = dn - dy;          /* plastic flow: the dent deepens */
	p = *dp;
	if (p == 0.0) {                 /* never yielded: Hertz */
		*a = sqrt(r * dn);
		*u = dn;
		return 4.0 / 3.0 * ystar * *a * dn;
	}
	/* the Hertz unloading of the dent, whose radius of curvature Rp makes
	 * its initial stiffness the flat punch's 2 Y* a_p: u0 = 3 F / (4 Y* a_p) */
	a2 = r * (dy + 2.0 * p);
	u0 = sqrt(dy * (dy + 2.0 * p));
	*u = dn - (p + dy - u0);        /* the approach past the residual dent */
	if (!(*u > 0.0)) {
		*u = 0.0;
		return 0.0;
	}
	x = *u / u0;
	if (x > 1.0)
		x = 1.0;                /* rounding at the plastic point */
	*a = sqrt(a2 * x);
	return M_PI * H * a2 * x * sqrt(x);
}

/* The per-thread destination of forces and torques. */
struct fdst {
	double *fx, *fy, *fz, *tx, *ty, *tz;
};

/* Tangential part, shared by pairs and walls: updates the spring s from
 * the slip velocity vt, returns Ft and the spring energy. */
static inline double
tangential(double *s, const double en[3], const double vt[3], double kt,
	   double gt, double fn_abs, double mu, double dt, int update,
	   double ft[3])
{
	double s0 = s[0], s1 = s[1], s2 = s[2], rs, ss, fmax;

	if (update) {
		s0 += vt[0] * dt;
		s1 += vt[1] * dt;
		s2 += vt[2] * dt;
		rs = s0 * en[0] + s1 * en[1] + s2 * en[2];
		s0 -= rs * en[0];
		s1 -= rs * en[1];
		s2 -= rs * en[2];
	}
	ft[0] = -kt * s0;
	ft[1] = -kt * s1;
	ft[2] = -kt * s2;
	ss = s0 * s0 + s1 * s1 + s2 * s2;
	fmax = mu * fn_abs;
	if (kt * kt * ss > fmax * fmax) {
		if (ss > 0.0) {
			double ratio = fmax / (kt * sqrt(ss));

			ft[0] *= ratio;
			ft[1] *= ratio;
			ft[2] *= ratio;
			s0 = -ft[0] / kt;
			s1 = -ft[1] / kt;
			s2 = -ft[2] / kt;
			ss = s0 * s0 + s1 * s1 + s2 * s2;
		} else
			ft[0] = ft[1] = ft[2] = 0.0;
	} else {
		ft[0] -= gt * vt[0];
		ft[1] -= gt * vt[1];
		ft[2] -= gt * vt[2];
	}
	s[0] = s0;
	s[1] = s1;
	s[2] = s2;
	return 0.5 * kt * ss;
}

/* The grain-grain contacts go in three passes over batches of BATCH:
 * 1. walk the list rows, take the separation, keep the touching pairs
 *    (and clear the history of the others): cheap, branchy, scalar;
 * 2. the contact law on the batch: no branch and no sum, so it vectorises
 *    (gathers of the grains' state by index);
 * 3. add the forces into the grains' arrays and write the histories back,
 *    in the list's order (so the sums are the same for the same list).
 * The vector pass is built for AVX2 and for the baseline and picked at
 * load time; no contraction to FMA (ISO C), so both give the same bits. */
#define BATCH 64

struct cbatch {
	uint32_t i[BATCH], j[BATCH];
	size_t   k[BATCH];
	double   dx[BATCH], dy[BATCH], dz[BATCH], r2[BATCH];
	double   sx[BATCH], sy[BATCH], sz[BATCH];
	double   Fx[BATCH], Fy[BATCH], Fz[BATCH];
	double   tix[BATCH], tiy[BATCH], tiz[BATCH], tjx[BATCH], tjy[BATCH], tjz[BATCH];
	double   en[BATCH], et[BATCH];
};

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__)
#define DEM_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define DEM_CLONES
#endif

DEM_CLONES static void
contact_law(const struct dem *d, struct cbatch *restrict b, int nb, const struct law *L)
{
	const double *restrict vx = d->vx, *restrict vy = d->vy, *restrict vz = d->vz;
	const double *restrict wx = d->wx, *restrict wy = d->wy, *restrict wz = d->wz;
	const double *restrict r = d->r, *restrict m = d->m;
	const double dt = d->dt, y43 = L->y43, y2 = L->y2, g8 = L->g8, cd = L->cd;
	const double gtr = L->gtr, mu = L->mu;

#pragma omp simd
	for (int c = 0; c < nb; c++) {
		const uint32_t i = b->i[c], j = b->j[c];
		const double dx = b->dx[c], dy = b->dy[c], dz = b->dz[c];
		const double rr = sqrt(b->r2[c]);
		const double ri = r[i], rj = r[j], mi = m[i], mj = m[j];
		const double rs = ri + rj, ms = mi + mj;
		/* one division for 1/r, R* and m* */
		const double q = 1.0 / (rr * rs * ms), rinv = rs * ms * q;
		const double e0 = dx * rinv, e1 = dy * rinv, e2 = dz * rinv, dn = rs - rr;
		const double vrx = vx[i] - vx[j], vry = vy[i] - vy[j], vrz = vz[i] - vz[j];
		const double vn = vrx * e0 + vry * e1 + vrz * e2;
		const double cri = ri - 0.5 * dn, crj = rj - 0.5 * dn;
		const double wr1 = (cri * wx[i] + crj * wx[j]) * rinv;
		const double wr2 = (cri * wy[i] + crj * wy[j]) * rinv;
		const double wr3 = (cri * wz[i] + crj * wz[j]) * rinv;
		const double vt0 = vrx - vn * e0 - (dz * wr2 - dy * wr3);
		const double vt1 = vry - vn * e1 - (dx * wr3 - dz * wr1);
		const double vt2 = vrz - vn * e2 - (dy * wr1 - dx * wr2);
		const double reff = ri * rj * rr * ms * q, meff = mi * mj * rr * rs * q;
		const double sq = sqrt(reff * dn);
		const double kn = y43 * sq, kt = g8 * sq;
		const double gn = cd * sqrt(y2 * sq * meff), gt = gn * gtr;
		const double fn = kn * dn - gn * vn;
		/* the spring grows by the slip and is turned into the tangent plane */
		double s0 = b->sx[c] + vt0 * dt, s1 = b->sy[c] + vt1 * dt, s2 = b->sz[c] + vt2 * dt;
		const double ps = s0 * e0 + s1 * e1 + s2 * e2;

		s0 -= ps * e0;
		s1 -= ps * e1;
		s2 -= ps * e2;
		/* Coulomb: past mu |Fn| the force is scaled to it, the spring with
		 * it, and there is no tangential damping */
		const double ss = s0 * s0 + s1 * s1 + s2 * s2, fmax = mu * fabs(fn);
		/* both branches computed, then selected: no jump in the loop
		 * (the unused ratio may be inf where ss is 0; it is not taken) */
		const int slip = kt * kt * ss > fmax * fmax;
		const double rslip = fmax / (kt * sqrt(ss));
		const double ratio = slip ? rslip : 1.0;
		const double f0 = -kt * s0, f1 = -kt * s1, f2 = -kt * s2;
		const double a0 = f0 * ratio, a1 = f1 * ratio, a2 = f2 * ratio;
		const double d0 = f0 - gt * vt0, d1 = f1 - gt * vt1, d2 = f2 - gt * vt2;
		const double ft0 = slip ? a0 : d0, ft1 = slip ? a1 : d1, ft2 = slip ? a2 : d2;

		s0 *= ratio;
		s1 *= ratio;
		s2 *= ratio;
		b->sx[c] = s0;
		b->sy[c] = s1;
		b->sz[c] = s2;
		b->en[c] = 0.4 * kn * dn * dn;
		b->et[c] = 0.5 * kt * (s0 * s0 + s1 * s1 + s2 * s2);

		const double c1 = e1 * ft2 - e2 * ft1;
		const double c2 = e2 * ft0 - e0 * ft2;
		const double c3 = e0 * ft1 - e1 * ft0;

		b->Fx[c] = fn * e0 + ft0;
		b->Fy[c] = fn * e1 + ft1;
		b->Fz[c] = fn * e2 + ft2;
		b->tix[c] = cri * c1;
		b->tiy[c] = cri * c2;
		b->tiz[c] = cri * c3;
		b->tjx[c] = crj * c1;
		b->tjy[c] = crj * c2;
		b->tjz[c] = crj * c3;
	}
}

/* Adds the batch's forces: to grain i (always of the caller's block) in
 * o, to its partner j in o if j < jhi (the caller's block), else in x (the
 * caller's cross-block buffer).  The select is by index, without a jump;
 * `cross` 0 (one thread, or the last block: no partner beyond it) leaves
 * it out, as the constant of an inlined copy. */
static inline void
flush_impl(struct dem *d, struct cbatch *b, int nb, const struct law *L,
	   const struct fdst *o, const struct fdst *x, size_t jhi, double *e, int cross)
{
	struct dem_pairs *pl = d->pl;
	double *restrict fx = o->fx, *restrict fy = o->fy, *restrict fz = o->fz;
	double *restrict tx = o->tx, *restrict ty = o->ty, *restrict tz = o->tz;
	double *const FX[2] = { o->fx, x->fx }, *const FY[2] = { o->fy, x->fy };
	double *const FZ[2] = { o->fz, x->fz }, *const TX[2] = { o->tx, x->tx };
	double *const TY[2] = { o->ty, x->ty }, *const TZ[2] = { o->tz, x->tz };

	contact_law(d, b, nb, L);
	for (int c = 0; c < nb; c++) {
		const size_t i = b->i[c], j = b->j[c], k = b->k[c];
		const int q = cross && j >= jhi;

		fx[i] += b->Fx[c];
		fy[i] += b->Fy[c];
		fz[i] += b->Fz[c];
		tx[i] -= b->tix[c];
		ty[i] -= b->tiy[c];
		tz[i] -= b->tiz[c];
		FX[q][j] -= b->Fx[c];
		FY[q][j] -= b->Fy[c];
		FZ[q][j] -= b->Fz[c];
		TX[q][j] -= b->tjx[c];
		TY[q][j] -= b->tjy[c];
		TZ[q][j] -= b->tjz[c];
		pl->sx[k] = b->sx[c];
		pl->sy[k] = b->sy[c];
		pl->sz[k] = b->sz[c];
	}
	if (e)
		for (int c = 0; c < nb; c++) {
			e[0] += b->en[c];
			e[1] += b->et[c];
		}
}

static void
flush(struct dem *d, struct cbatch *b, int nb, const struct law *L,
      const struct fdst *o, const struct fdst *x, size_t jhi, double *e)
{
	if (x->fx != o->fx)
		flush_impl(d, b, nb, L, o, x, jhi, e, 1);
	else
		flush_impl(d, b, nb, L, o, x, jhi, e, 0);
}

/* The pairs of rows lo..hi-1 into o (partners from hi on into xo); adds
 * elastic energies to e[2] unless e is NULL. */
static void
pairs_range(struct dem *d, size_t lo, size_t hi, const struct law *L,
	    const struct fdst *o, const struct fdst *xo, double *e)
{
	struct dem_pairs *pl = d->pl;
	const double *restrict x = d->x, *restrict y = d->y, *restrict z = d->z;
	const double *restrict r = d->r;
	double *restrict sx = pl->sx, *restrict sy = pl->sy, *restrict sz = pl->sz;
	const uint32_t *restrict pj = pl->j;
	const size_t *restrict row = pl->row;
	const int px = d->box.periodic[0], py = d->box.periodic[1], pz = d->box.periodic[2];
	const int per = px || py || pz;
	const double Lx = d->box.hi[0] - d->box.lo[0], Ly = d->box.hi[1] - d->box.lo[1];
	const double Lz = d->box.hi[2] - d->box.lo[2];
	struct cbatch b;
	int nb = 0;

	for (size_t i = lo; i < hi; i++) {
		const double xi = x[i], yi = y[i], zi = z[i], ri = r[i];

		for (size_t k = row[i]; k < row[i + 1]; k++) {
			const uint32_t j = pj[k];
			double dx = xi - x[j], dy = yi - y[j], dz = zi - z[j];
			const double rs = ri + r[j];

			if (per) {
				if (px) dx = dem_min_image(dx, Lx);
				if (py) dy = dem_min_image(dy, Ly);
				if (pz) dz = dem_min_image(dz, Lz);
			}
			const double r2 = dx * dx + dy * dy + dz * dz;

			/* appended without a jump: the slot is written whether or
			 * not the pair touches, and kept only if it does (a jump
			 * here is mispredicted about every third pair).  The
			 * history is cleared: flush() writes the touching ones back */
			b.i[nb] = (uint32_t)i;
			b.j[nb] = j;
			b.k[nb] = k;
			b.dx[nb] = dx;
			b.dy[nb] = dy;
			b.dz[nb] = dz;
			b.r2[nb] = r2;
			b.sx[nb] = sx[k];
			b.sy[nb] = sy[k];
			b.sz[nb] = sz[k];
			sx[k] = sy[k] = sz[k] = 0.0;
			nb += r2 < rs * rs;
			if (nb == BATCH) {
				flush(d, &b, nb, L, o, xo, hi, e);
				nb = 0;
			}
		}
	}
	if (nb > 0)
		flush(d, &b, nb, L, o, xo, hi, e);
}

/* The first of the sorted candidates cand[0..nc-1] that is >= v. */
static size_t
lower_bound(const uint32_t *cand, size_t nc, size_t v)
{
	size_t a = 0, b = nc;

	while (a < b) {
		size_t m = a + (b - a) / 2;

		if (cand[m] < v)
			a = m + 1;
		else
			b = m;
	}
	return a;
}

/* Wall contacts of the grains glo..ghi-1 (the caller's rows; each wall's
 * candidates are in ascending order); adds the force on each wall to wf. */
static void
walls_range(struct dem *d, size_t glo, size_t ghi, const struct law *WL,
	    const struct fdst *o, double e[2], double (*wf)[3])
{
	const double dt = d->dt;

	for (int w = 0; w < d->nwall; w++) {
		const struct dem_wall *W = &d->wall[w];
		const double *n = W->n, vw = W->vel;
		const struct law *L = &WL[w];
		const uint32_t *cand = d->pl->wc[w];
		const size_t nc = d->pl->nwc[w];
		const size_t lo = lower_bound(cand, nc, glo), hi = lower_bound(cand, nc, ghi);
		double wfx = 0, wfy = 0, wfz = 0;

		for (size_t c = lo; c < hi; c++) {
			const size_t i = cand[c];
			const double ri = d->r[i];
			const double s = n[0] * d->x[i] + n[1] * d->y[i] + n[2] * d->z[i] - W->off;
			double *h = &d->wsh[(i * (size_t)d->nwall + (size_t)w) * 3];

			if (s >= ri) {
				h[0] = h[1] = h[2] = 0.0;
				continue;
			}
			const double dn = ri - s, cr = ri - 0.5 * dn;
			const double vrx = d->vx[i] - vw * n[0], vry = d->vy[i] - vw * n[1];
			const double vrz = d->vz[i] - vw * n[2];
			const double vn = vrx * n[0] + vry * n[1] + vrz * n[2];
			const double wxi = d->wx[i], wyi = d->wy[i], wzi = d->wz[i];
			double vt[3], ft[3];

			/* slip at the contact point: vt + cr (n x w) */
			vt[0] = vrx - vn * n[0] + cr * (n[1] * wzi - n[2] * wyi);
			vt[1] = vry - vn * n[1] + cr * (n[2] * wxi - n[0] * wzi);
			vt[2] = vrz - vn * n[2] + cr * (n[0] * wyi - n[1] * wxi);

			double sq, fel, uel;

			if (W->hardness > 0.0) {
				/* elastic-perfectly-plastic slab (dem.h) */
				double *dp = &d->wemb[i * (size_t)d->nwall + (size_t)w];
				double a, u;

				fel = dem_slab_force(ri, 0.5 * L->y2, W->hardness, dn, dp, &a, &u);
				if (!(fel > 0.0)) {
					h[0] = h[1] = h[2] = 0.0;
					continue;
				}
				sq = a;
				uel = 0.4 * fel * u;
			} else {
				sq = sqrt(ri * dn);
				fel = L->y43 * sq * dn;
				uel = 0.4 * fel * dn;
			}
			const double meff = d->m[i], kt = L->g8 * sq;
			const double gn = L->cd * sqrt(L->y2 * sq * meff), gt = gn * L->gtr;
			const double fn = fel - gn * vn;

			e[0] += uel;
			e[1] += tangential(h, n, vt, kt, gt, fabs(fn), L->mu, dt, 1, ft);

			const double Fx = fn * n[0] + ft[0], Fy = fn * n[1] + ft[1];
			const double Fz = fn * n[2] + ft[2];

			o->fx[i] += Fx;
			o->fy[i] += Fy;
			o->fz[i] += Fz;
			o->tx[i] -= cr * (n[1] * ft[2] - n[2] * ft[1]);
			o->ty[i] -= cr * (n[2] * ft[0] - n[0] * ft[2]);
			o->tz[i] -= cr * (n[0] * ft[1] - n[1] * ft[0]);
			wfx -= Fx;
			wfy -= Fy;
			wfz -= Fz;
		}
		wf[w][0] += wfx;
		wf[w][1] += wfy;
		wf[w][2] += wfz;
	}
}

#define MAX_THREADS DEM_MAX_THREADS

void
dem_forces(struct dem *d, double e_el[2])
{
	dem_forces_kick(d, e_el, 0);
}

double
dem_forces_kick(struct dem *d, double e_el[2], int kick)
{
	const size_t n = d->n;
	const int nt = d->threads;
	const struct dem_pairs *pl = d->pl;
	struct law L, WL[DEM_MAX_WALLS];
	double eacc[MAX_THREADS][2];
	double wfacc[MAX_THREADS][DEM_MAX_WALLS][3];
	double mx[MAX_THREADS] = { 0 }, m2 = 0.0;

	law_init(&L, &d->p.grain, &d->p.grain, d->p.e, d->p.mu);
	for (int w = 0; w < d->nwall; w++)
		law_init(&WL[w], &d->p.grain, &d->wall[w].mat, d->p.e, d->p.mu);
	memset(eacc, 0, sizeof(eacc));
	memset(wfacc, 0, sizeof(wfacc));

#pragma omp parallel num_threads(nt) if (nt > 1)
	{
		int t = 0, T = 1;
		size_t lo, hi;

#ifdef _OPENMP
		t = omp_get_thread_num();
		T = omp_get_num_threads();
#endif
		/* the list's row blocks (dem_impl.h: cut by cost at each rebuild,
		 * a function of the state; should the runtime give fewer threads
		 * than they were cut for, thread 0 does it all).  Thread t owns the
		 * grains of its block: it clears them, writes their forces
		 * (its rows' i, and the partners j within the block) and kicks
		 * them.  Its partners beyond the block go to its buffer, whose
		 * entries are zero outside a pass; after the barrier each owner
		 * adds the buffers of the earlier threads in thread order and
		 * clears them.  No barrier before the pass: nobody reads another
		 * block's forces until then */
		const int part = T == pl->hthreads;

		if (part)
			lo = pl->blk[t], hi = pl->blk[t + 1];
		else
			lo = 0, hi = t == 0 ? n : 0;
		const struct fdst o = { d->fx, d->fy, d->fz, d->tx, d->ty, d->tz };
		struct fdst x = o;

		if (part && t < T - 1) {
			double *b = d->tbuf + (size_t)t * 6 * d->cap;

			x = (struct fdst){ b, b + d->cap, b + 2 * d->cap, b + 3 * d->cap,
					   b + 4 * d->cap, b + 5 * d->cap };
		}
		memset(o.fx + lo, 0, (hi - lo) * sizeof(double));
		memset(o.fy + lo, 0, (hi - lo) * sizeof(double));
		memset(o.fz + lo, 0, (hi - lo) * sizeof(double));
		memset(o.tx + lo, 0, (hi - lo) * sizeof(double));
		memset(o.ty + lo, 0, (hi - lo) * sizeof(double));
		memset(o.tz + lo, 0, (hi - lo) * sizeof(double));
		pairs_range(d, lo, hi, &L, &o, &x, e_el ? eacc[t] : NULL);
		walls_range(d, lo, hi, WL, &o, eacc[t], wfacc[t]);
		if (T > 1 && part) {
#pragma omp barrier
			for (int u = 0; u < t; u++) {
				const uint32_t *h = pl->halo + pl->hrow[u];
				const size_t nh = pl->hrow[u + 1] - pl->hrow[u];
				const size_t a0 = lower_bound(h, nh, lo), a1 = lower_bound(h, nh, hi);
				double *b = d->tbuf + (size_t)u * 6 * d->cap;

				for (size_t c = a0; c < a1; c++) {
					const size_t i = h[c];

					d->fx[i] += b[i];
					d->fy[i] += b[d->cap + i];
					d->fz[i] += b[2 * d->cap + i];
					d->tx[i] += b[3 * d->cap + i];
					d->ty[i] += b[4 * d->cap + i];
					d->tz[i] += b[5 * d->cap + i];
					b[i] = b[d->cap + i] = b[2 * d->cap + i] = 0.0;
					b[3 * d->cap + i] = b[4 * d->cap + i] = b[5 * d->cap + i] = 0.0;
				}
			}
		}
		if (kick)
			mx[t] = dem_kick_range(d, DEM_KICK_FUSED, lo, hi);
	}
	if (e_el)
		e_el[0] = e_el[1] = 0.0;
	for (int w = 0; w < d->nwall; w++)
		d->wall[w].force[0] = d->wall[w].force[1] = d->wall[w].force[2] = 0.0;
	for (int t = 0; t < nt; t++) {
		if (e_el) {
			e_el[0] += eacc[t][0];
			e_el[1] += eacc[t][1];
		}
		for (int w = 0; w < d->nwall; w++)
			for (int c = 0; c < 3; c++)
				d->wall[w].force[c] += wfacc[t][w][c];
	}
	for (int t = 0; t < nt; t++)
		m2 = mx[t] > m2 ? mx[t] : m2;
	return m2;
}

/* dem_omega_bound (dem.h).  Gershgorin's bound on the stiffness matrix of
 * the contacts now, in mass-normalised form: for each grain the row of its
 * spin (moment of inertia I, lever arm c = r - dn/2 at each contact) and
 * of its translation (mass m).  A contact of tangential stiffness kt and
 * normal stiffness kn between i and j adds to i's spin row
 *     kt (ci^2 / Ii + ci cj / sqrt(Ii Ij) + ci / sqrt(Ii mi) + ci / sqrt(Ii mj))
 * and to its translation row
 *     max(kn, kt) (1 / mi + 1 / sqrt(mi mj)) + kt (ci / sqrt(mi Ii) + cj / sqrt(mi Ij)),
 * a wall contact the terms of i alone.  The stiffnesses are the tangents
 * of the law (Sn = 2 Y* a, St = 8 G* a, a the contact radius). */
double
dem_omega_bound(const struct dem *d)
{
	const struct dem_pairs *pl = d->pl;
	struct law gg;
	double *rot, *tra, best = 0.0;

	if (!d->prepared || !(rot = calloc(2 * d->n, sizeof(double))))
		return -1.0;
	tra = rot + d->n;
	law_init(&gg, &d->p.grain, &d->p.grain, d->p.e, d->p.mu);
	for (size_t i = 0; i < d->n; i++)
		for (size_t k = pl->row[i]; k < pl->row[i + 1]; k++) {
			const size_t j = pl->j[k];
			double dd[3] = { d->x[i] - d->x[j], d->y[i] - d->y[j], d->z[i] - d->z[j] };
			double s2 = 0.0, rs = d->r[i] + d->r[j];

			for (int a = 0; a < 3; a++) {
				dd[a] = dem_sep(d, a, dd[a]);
				s2 += dd[a] * dd[a];
			}
			if (!(s2 < rs * rs))
				continue;
			const double dn = rs - sqrt(s2), R = d->r[i] * d->r[j] / rs;
			const double a = sqrt(R * dn), kt = gg.g8 * a, kn = fmax(gg.y2 * a, kt);
			const double ci = d->r[i] - 0.5 * dn, cj = d->r[j] - 0.5 * dn;
			const double Ii = 1.0 / d->inv_i[i], Ij = 1.0 / d->inv_i[j];
			const double mi = d->m[i], mj = d->m[j];
			const double cross = kt * (ci * cj / sqrt(Ii * Ij));

			rot[i] += kt * (ci * ci / Ii + ci / sqrt(Ii * mi) + ci / sqrt(Ii * mj)) + cross;
			rot[j] += kt * (cj * cj / Ij + cj / sqrt(Ij * mj) + cj / sqrt(Ij * mi)) + cross;
			tra[i] += kn * (1.0 / mi + 1.0 / sqrt(mi * mj))
				  + kt * (ci / sqrt(mi * Ii) + cj / sqrt(mi * Ij));
			tra[j] += kn * (1.0 / mj + 1.0 / sqrt(mi * mj))
				  + kt * (cj / sqrt(mj * Ij) + ci / sqrt(mj * Ii));
		}
	for (int w = 0; w < d->nwall; w++) {
		const struct dem_wall *W = &d->wall[w];
		struct law wl;

		law_init(&wl, &d->p.grain, &W->mat, d->p.e, d->p.mu);
		for (size_t i = 0; i < d->n; i++) {
			const double ri = d->r[i];
			const double s = W->n[0] * d->x[i] + W->n[1] * d->y[i] + W->n[2] * d->z[i] - W->off;

			if (s >= ri)
				continue;
			const double dn = ri - s, ci = ri - 0.5 * dn;
			double a = sqrt(ri * dn);

			if (W->hardness > 0.0) {
				double dp = d->wemb[i * (size_t)d->nwall + (size_t)w], u;

				if (!(dem_slab_force(ri, 0.5 * wl.y2, W->hardness, dn, &dp, &a, &u) > 0.0))
					continue;
			}
			const double kt = wl.g8 * a, kn = fmax(wl.y2 * a, kt);
			const double Ii = 1.0 / d->inv_i[i], mi = d->m[i];

			rot[i] += kt * (ci * ci / Ii + ci / sqrt(Ii * mi));
			tra[i] += kn / mi + kt * ci / sqrt(mi * Ii);
		}
	}
	for (size_t i = 0; i < d->n; i++)
		best = fmax(best, fmax(rot[i], tra[i]));
	free(rot);
	return sqrt(best);
}
