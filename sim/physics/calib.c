/* calib.c -- the calibration and its least squares (calib.h).
 *
 * The linear fits build R of A's QR one row at a time by Givens rotations,
 * so a fit of any number of runs needs only a (p+1)^2 work array and no
 * allocation; the sum of squared residuals falls out of the rotations. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "calib.h"
#include "analytic.h"
#include "err.h"

#define W (CALIB_MAX_P + 1)

struct qr {
	size_t p;
	double R[CALIB_MAX_P][W];       /* R | Q^T y, upper triangular */
	double ssr;                     /* residual sum of squares */
};

static void
qr_init(struct qr *q, size_t p)
{
	memset(q, 0, sizeof(*q));
	q->p = p;
}

/* Rotate the row v[0..p] (the design row, then y) into R. */
static void
qr_add(struct qr *q, double *v)
{
	size_t p = q->p;

	for (size_t j = 0; j < p; j++) {
		double r = q->R[j][j], rho, c, s;

		if (v[j] == 0.0)
			continue;
		rho = hypot(r, v[j]);
		c = r / rho;
		s = v[j] / rho;
		for (size_t k = j; k <= p; k++) {
			double t = q->R[j][k];

			q->R[j][k] = c * t + s * v[k];
			v[k] = -s * t + c * v[k];
		}
	}
	q->ssr += v[p] * v[p];
}

/* Back-substitution; FR_ERANGE when a pivot is negligible against the
 * largest (the columns are dependent). */
static int
qr_solve(const struct qr *q, double *x)
{
	size_t p = q->p;
	double big = 0.0;

	for (size_t j = 0; j < p; j++)
		big = fmax(big, fabs(q->R[j][j]));
	for (size_t j = p; j-- > 0;) {
		double s = q->R[j][p];

		if (!(fabs(q->R[j][j]) > 1e-12 * big))
			return FR_ERANGE;
		for (size_t k = j + 1; k < p; k++)
			s -= q->R[j][k] * x[k];
		x[j] = s / q->R[j][j];
	}
	return 0;
}

int
calib_lsq(const double *A, const double *y, size_t n, size_t p, double *x,
	  double *rms)
{
	struct qr q;
	double v[W];
	int rc;

	if (p == 0 || p > CALIB_MAX_P || n < p || A == NULL || y == NULL || x == NULL)
		return FR_EINVAL;
	qr_init(&q, p);
	for (size_t i = 0; i < n; i++) {
		for (size_t j = 0; j < p; j++)
			v[j] = A[i * p + j];
		v[p] = y[i];
		for (size_t j = 0; j <= p; j++)
			if (!isfinite(v[j]))
				return FR_EINVAL;
		qr_add(&q, v);
	}
	if ((rc = qr_solve(&q, x)) < 0)
		return rc;
	if (rms != NULL)
		*rms = sqrt(q.ssr / (double)n);
	return 0;
}

int
calib_powerlaw_ex(const double *lny, const double *x, size_t n, size_t k,
		  const double *prior, double *lnc, double *e, bool *fitted,
		  double *rms_rel)
{
	bool fit[CALIB_MAX_P];
	size_t col[CALIB_MAX_P], nf = 0;
	double sol[W], v[W];
	struct qr q;
	int rc;

	if (k + 1 > CALIB_MAX_P || n == 0 || lny == NULL || (k > 0 && (x == NULL || prior == NULL
							  || e == NULL)) || lnc == NULL)
		return FR_EINVAL;
	for (size_t j = 0; j < k; j++) {
		double lo = INFINITY, hi = -INFINITY;

		for (size_t i = 0; i < n; i++) {
			if (!isfinite(x[i * k + j]))
				return FR_EINVAL;
			lo = fmin(lo, x[i * k + j]);
			hi = fmax(hi, x[i * k + j]);
		}
		/* 1e-9 in the log is a relative spread of 1e-9 in the factor */
		fit[j] = hi - lo > 1e-9;
		if (fit[j])
			col[nf++] = j;
	}
	if (n < nf + 1)
		return FR_EINVAL;
	qr_init(&q, nf + 1);
	for (size_t i = 0; i < n; i++) {
		double yy = lny[i];

		if (!isfinite(yy))
			return FR_EINVAL;
		for (size_t j = 0; j < k; j++)
			if (!fit[j])
				yy -= prior[j] * x[i * k + j];
		v[0] = 1.0;
		for (size_t c = 0; c < nf; c++)
			v[c + 1] = x[i * k + col[c]];
		v[nf + 1] = yy;
		qr_add(&q, v);
	}
	if ((rc = qr_solve(&q, sol)) < 0)
		return rc;
	*lnc = sol[0];
	for (size_t j = 0; j < k; j++)
		e[j] = prior[j];
	for (size_t c = 0; c < nf; c++)
		e[col[c]] = sol[c + 1];
	if (fitted != NULL)
		memcpy(fitted, fit, k * sizeof(bool));
	if (rms_rel != NULL)
		*rms_rel = sqrt(q.ssr / (double)n);
	return 0;
}

int
calib_powerlaw(const double *y, const double *u, size_t n, size_t k,
	       const double *prior, double *c, double *e, bool *fitted,
	       double *rms_rel)
{
	double *ly, *lx, lnc = 0.0;
	int rc = 0;

	if (y == NULL || c == NULL || n == 0 || (k > 0 && u == NULL) || k + 1 > CALIB_MAX_P)
		return FR_EINVAL;
	for (size_t i = 0; i < n; i++) {
		if (!(y[i] > 0.0) || !isfinite(y[i]))
			return FR_EINVAL;
		for (size_t j = 0; j < k; j++)
			if (!(u[i * k + j] > 0.0) || !isfinite(u[i * k + j]))
				return FR_EINVAL;
	}
	ly = malloc(n * sizeof(double));
	lx = malloc((n * k + 1) * sizeof(double));
	if (ly == NULL || lx == NULL) {
		rc = FR_ENOMEM;
		goto out;
	}
	for (size_t i = 0; i < n; i++) {
		ly[i] = log(y[i]);
		for (size_t j = 0; j < k; j++)
			lx[i * k + j] = log(u[i * k + j]);
	}
	rc = calib_powerlaw_ex(ly, lx, n, k, prior, &lnc, e, fitted, rms_rel);
	if (rc == 0)
		*c = exp(lnc);
out:
	free(ly);
	free(lx);
	return rc;
}

/* ---- Levenberg-Marquardt ---- */

/* Solve the SPD system M x = b (m x m, row-major, overwritten) by Cholesky;
 * FR_ERANGE when M is not positive definite. */
static int
chol_solve(double *M, double *b, size_t m)
{
	for (size_t j = 0; j < m; j++) {
		double d = M[j * m + j];

		for (size_t k = 0; k < j; k++)
			d -= M[j * m + k] * M[j * m + k];
		if (!(d > 0.0))
			return FR_ERANGE;
		d = sqrt(d);
		M[j * m + j] = d;
		for (size_t i = j + 1; i < m; i++) {
			double s = M[i * m + j];

			for (size_t k = 0; k < j; k++)
				s -= M[i * m + k] * M[j * m + k];
			M[i * m + j] = s / d;
		}
	}
	for (size_t i = 0; i < m; i++) {
		for (size_t k = 0; k < i; k++)
			b[i] -= M[i * m + k] * b[k];
		b[i] /= M[i * m + i];
	}
	for (size_t i = m; i-- > 0;) {
		for (size_t k = i + 1; k < m; k++)
			b[i] -= M[k * m + i] * b[k];
		b[i] /= M[i * m + i];
	}
	return 0;
}

static double
sumsq(const double *r, size_t n)
{
	double s = 0.0;

	for (size_t i = 0; i < n; i++)
		s += r[i] * r[i];
	return s;
}

int
calib_lm(calib_resid_fn f, void *ctx, size_t np, size_t nr, double *p,
	 const double *h, int max_iter, double tol, struct calib_lm_result *res)
{
	double *r = NULL, *rt = NULL, *J = NULL;
	double pt[CALIB_MAX_P], H[CALIB_MAX_P * CALIB_MAX_P], M[CALIB_MAX_P * CALIB_MAX_P];
	double g[CALIB_MAX_P], d[CALIB_MAX_P], cost, mu = 1e-3;
	bool free_p[CALIB_MAX_P] = { false }, have_h = false;
	size_t idx[CALIB_MAX_P], m = 0;
	struct calib_lm_result out = { 0 };
	int rc = 0, it;

	if (f == NULL || p == NULL || h == NULL || np == 0 || np > CALIB_MAX_P || nr < np
	    || max_iter < 0)
		return FR_EINVAL;
	for (size_t j = 0; j < np; j++)
		if (!(h[j] > 0.0) || !isfinite(p[j]))
			return FR_EINVAL;
	r = malloc(nr * sizeof(double));
	rt = malloc(nr * sizeof(double));
	J = malloc(nr * np * sizeof(double));
	if (r == NULL || rt == NULL || J == NULL) {
		rc = FR_ENOMEM;
		goto out;
	}
	if ((rc = f(ctx, p, r)) < 0)
		goto out;
	cost = out.cost0 = sumsq(r, nr);
	for (it = 0; it < max_iter; it++) {
		double big = 0.0, prev = cost;
		bool moved = false;

		for (size_t j = 0; j < np; j++) {
			double cn = 0.0;

			memcpy(pt, p, np * sizeof(double));
			pt[j] += h[j];
			if ((rc = f(ctx, pt, rt)) < 0)
				goto out;
			for (size_t i = 0; i < nr; i++) {
				J[i * np + j] = (rt[i] - r[i]) / h[j];
				cn += J[i * np + j] * J[i * np + j];
			}
			g[j] = sqrt(cn);
			big = fmax(big, g[j]);
		}
		if (it == 0) {
			/* which parameters the runs see at all, decided once at the
			 * start so the set does not flicker between iterations */
			for (size_t j = 0; j < np; j++) {
				free_p[j] = big > 0.0 && g[j] > 1e-7 * big;
				if (free_p[j])
					idx[m++] = j;
			}
			if (m == 0)
				break;
		}
		for (size_t a = 0; a < m; a++) {
			double s = 0.0;

			for (size_t i = 0; i < nr; i++)
				s += J[i * np + idx[a]] * r[i];
			g[a] = s;
			for (size_t b = 0; b <= a; b++) {
				double t = 0.0;

				for (size_t i = 0; i < nr; i++)
					t += J[i * np + idx[a]] * J[i * np + idx[b]];
				H[a * m + b] = H[b * m + a] = t;
			}
		}
		have_h = true;
		if (cost <= 1e-30)
			break;  /* exact already: the Jacobian was still wanted */
		for (int tries = 0; tries < 30 && !moved; tries++) {
			double ct;

			memcpy(M, H, m * m * sizeof(double));
			for (size_t a = 0; a < m; a++) {
				M[a * m + a] += mu * fmax(H[a * m + a], 1e-300);
				d[a] = -g[a];
			}
			if (chol_solve(M, d, m) < 0) {
				mu *= 10.0;
				continue;
			}
			memcpy(pt, p, np * sizeof(double));
			for (size_t a = 0; a < m; a++)
				pt[idx[a]] += d[a];
			rc = f(ctx, pt, rt);
			if (rc < 0)
				goto out;
			ct = sumsq(rt, nr);
			if (ct < cost) {
				memcpy(p, pt, np * sizeof(double));
				memcpy(r, rt, nr * sizeof(double));
				cost = ct;
				mu = fmax(mu / 3.0, 1e-12);
				moved = true;
			} else
				mu *= 4.0;
		}
		if (!moved || prev - cost <= tol * prev)
			break;
	}
	out.iterations = it;
	out.cost = cost;
	for (size_t j = 0; j < np; j++) {
		out.fitted[j] = m > 0 && free_p[j];
		out.vif[j] = NAN;
	}
	/* the variance inflation of each fitted parameter, H_jj (H^-1)_jj from
	 * the last Gauss-Newton matrix: 1 when the runs see it apart from the
	 * others, large when only a combination with others is determined */
	for (size_t a = 0; have_h && a < m; a++) {
		memcpy(M, H, m * m * sizeof(double));
		/* a ridge of 1e-10 keeps an exactly dependent pair from hiding
		 * the others' verdicts: the pair's inflation is then ~1e10 */
		for (size_t k = 0; k < m; k++)
			M[k * m + k] *= 1.0 + 1e-10;
		memset(d, 0, sizeof(d));
		d[a] = 1.0;
		out.vif[idx[a]] = chol_solve(M, d, m) < 0 ? INFINITY : H[a * m + a] * d[a];
	}
	if (res != NULL)
		*res = out;
out:
	free(r);
	free(rt);
	free(J);
	return rc;
}

/* ---- the calibration: the continuum tier's closures fitted to another tier ---- */

#define DARCY 9.869233e-13      /* m2, the unit permeability is written in */

/* The closures `calibrate` fits, as scene keys.  SCALE closures are ones a
 * scene commonly sets for itself (v5's permeability for its finer mesh,
 * v4's and v7's lambda): the fit moves them by one factor, so each scene
 * keeps its own ratio to the root scene; the others are one value for
 * every scene. */
enum { CL_ABS, CL_SCALE };
enum { LAW_EMB, LAW_KSTRESS, LAW_PACK, LAW_FINES, LAW_EMB_H, LAW_PACK_H, LAW_EROSION };
const struct calib_closure calib_closures[] = {
	{ "rock", "embedment_ref", "um", offsetof(struct scene, emb_ref), 1e-6, CL_ABS, LAW_EMB },
	{ "rock", "stress_exponent", "", offsetof(struct scene, emb_n), 1, CL_ABS, LAW_EMB },
	{ "rock", "modulus_exponent", "", offsetof(struct scene, emb_b), 1, CL_ABS, LAW_EMB },
	{ "rock", "size_exponent", "", offsetof(struct scene, emb_m), 1, CL_ABS, LAW_EMB },
	{ "proppant", "permeability", "D", offsetof(struct scene, k0), DARCY, CL_SCALE, LAW_KSTRESS },
	{ "proppant", "compressibility", "1/MPa", offsetof(struct scene, alpha), 1e-6, CL_ABS,
	  LAW_KSTRESS },
	{ "proppant", "pack_modulus", "MPa", offsetof(struct scene, pack_modulus), 1e6, CL_ABS,
	  LAW_PACK },
	{ "fines", "filtration", "1/m", offsetof(struct scene, lambda), 1, CL_SCALE, LAW_FINES },
	{ "fines", "bridging_gain", "", offsetof(struct scene, bridge_gain), 1, CL_ABS, LAW_FINES },
	{ "fines", "strain_share", "", offsetof(struct scene, strain_share), 1, CL_ABS, LAW_FINES },
	{ "fines", "detach_drag", "", offsetof(struct scene, detach_drag), 1, CL_ABS, LAW_FINES },
	{ "fines", "detach_exponent", "", offsetof(struct scene, detach_exp), 1, CL_ABS, LAW_FINES },
	{ "fines", "damage", "m3/kg", offsetof(struct scene, beta), 1, CL_SCALE, LAW_FINES },
	{ "fines", "damage_drag_exponent", "", offsetof(struct scene, dmg_exp), 1, CL_ABS,
	  LAW_FINES },
	/* the hertz-plastic embedment law and the hertz pack law (analytic.h):
	 * fitted beside the paper's, and written when they fit better */
	{ "embedment", "hardness", "MPa", offsetof(struct scene, emb_hardness), 1e6, CL_ABS,
	  LAW_EMB_H },
	{ "embedment", "face_contacts", "", offsetof(struct scene, emb_contacts), 1, CL_ABS,
	  LAW_EMB_H },
	{ "embedment", "force_spread", "", offsetof(struct scene, emb_spread), 1, CL_ABS,
	  LAW_EMB_H },
	{ "embedment", "contact_growth", "", offsetof(struct scene, emb_growth), 1, CL_ABS,
	  LAW_EMB_H },
	{ "proppant", "compaction", "", offsetof(struct scene, compaction), 1, CL_ABS,
	  LAW_PACK_H },
	{ "proppant", "compaction_exponent", "", offsetof(struct scene, compaction_exp), 1,
	  CL_ABS, LAW_PACK_H },
	{ "proppant", "compaction_offset", "", offsetof(struct scene, compaction_off), 1,
	  CL_ABS, LAW_PACK_H },
	/* the slab faces' loose fines, scoured above a critical velocity */
	{ "rock", "erosion_mass", "kg/m2", offsetof(struct scene, er_mass), 1, CL_ABS, LAW_EROSION },
	{ "rock", "erosion_velocity", "", offsetof(struct scene, er_velocity), 1, CL_ABS,
	  LAW_EROSION },
};
_Static_assert(sizeof(calib_closures) / sizeof(calib_closures[0]) == CALIB_NCL,
	       "CALIB_NCL counts the closures");
enum { CI_EMB_REF, CI_EMB_N, CI_EMB_B, CI_EMB_M, CI_K0, CI_ALPHA, CI_PACK, CI_LAMBDA,
       CI_GAIN, CI_STRAIN, CI_NC, CI_NEXP, CI_BETA, CI_Q, CI_EMB_H, CI_EMB_C, CI_EMB_W,
       CI_EMB_G, CI_PK_C, CI_PK_N, CI_PK_0, CI_ER_M, CI_ER_V };

static double *
cl_field(struct scene *s, size_t i)
{
	return (double *)(void *)((char *)s + calib_closures[i].off);
}

double
calib_cl_get(const struct scene *s, size_t i)
{
	return *(const double *)(const void *)((const char *)s + calib_closures[i].off);
}

void
calib_fmt_val(size_t i, double v, char *buf, size_t n)
{
	const struct calib_closure *cl = &calib_closures[i];

	snprintf(buf, n, "%.9g%s%s", v / cl->si, cl->unit[0] ? " " : "", cl->unit);
}

/* Whether closure i belongs to a law the file writes. */
bool
calib_cl_used(const struct calib *c, size_t i)
{
	switch (calib_closures[i].law) {
	case LAW_EMB: return c->emb_law == SCENE_EMB_PAPER;
	case LAW_EMB_H: return c->emb_law == SCENE_EMB_HERTZ;
	case LAW_PACK: return c->pack_law == SCENE_PACK_PAPER;
	case LAW_PACK_H: return c->pack_law == SCENE_PACK_HERTZ;
	case LAW_KSTRESS: return i != CI_ALPHA || c->pack_law == SCENE_PACK_PAPER;
	default: return true;
	}
}

/* Where closure i's value comes from (the comment above it in the file). */
__attribute__((format(printf, 3, 4)))
static void
setsrc(struct calib *c, size_t i, const char *fmt, ...)
{
	va_list ap;

	va_start(ap, fmt);
	vsnprintf(c->src[i], sizeof(c->src[0]), fmt, ap);
	va_end(ap);
}

/* Put the closures val[] into scene s (a copy of a run's scene).  A
 * scene of another mesh that inherits the root's k0 (it never set its
 * own) gets it scaled by (d50 / d50_root)^kd, the grain-size law the
 * fitted tier showed; the file says so, the continuum has no such law. */
static void
cl_apply(struct scene *s, const struct calib *c, const double *val)
{
	const struct scene *root = &c->root;
	bool own_k0 = s->k0 != root->k0;

	for (size_t i = 0; i < CALIB_NCL; i++) {
		double r = calib_cl_get(root, i);

		if (calib_closures[i].kind == CL_SCALE && r != 0)
			*cl_field(s, i) = val[i] * (calib_cl_get(s, i) / r);
		else
			*cl_field(s, i) = val[i];
	}
	if (!own_k0 && c->kd != 0)
		s->k0 *= pow(s->d50 / root->d50, c->kd);
	s->emb_law = c->emb_law;
	s->pack_law = c->pack_law;
	if (c->emb_law == SCENE_EMB_HERTZ)
		s->emb_h_auto = 0;      /* the fitted hardness, not the rock's */
}

/* The continuum tier on scene s with the closures val[]; r gets the stages. */
int
calib_continuum(const struct calib *c, const struct scene *s0, const double *val,
	      struct plan_stage *r)
{
	struct scene s = *s0;
	struct plan p;
	char err[FR_ERRLEN] = "";

	cl_apply(&s, c, val);
	if (scene_validate(&s, err, sizeof(err)) < 0)
		return FR_ERANGE;
	plan_make(&p, &s);
	return plan_run(&s, &p, c->cont, r, NULL, err, sizeof(err));
}

/* The relative differences the agreement is judged on, stage by stage:
 * width, embedment (below 1 um as 1 um), permeability and conductivity,
 * and where fines arrived the retained share, the loss and the front
 * (below 0.05 as 0.05).  Returns the largest, with where in *what. */
static double
rel(double c, double t, double floor)
{
	return (c - t) / fmax(fabs(t), floor);
}

#define NQ 8

double
calib_compare(const struct calib_run *t, const struct plan_stage *c, bool fines, char *what,
	    size_t n, char *by, size_t nby, int *qworst)
{
	static const char *const q[NQ] = { "width", "embedment", "clean permeability",
		"permeability", "conductivity", "retained share", "loss", "front" };
	double worst = 0.0, qmax[NQ] = { 0 };
	bool seen[NQ] = { false };
	size_t l = 0;

	snprintf(what, n, "-");
	if (qworst != NULL)
		*qworst = CALIB_Q_NONE;
	for (int i = 0; i < t->s.sched.n; i++) {
		const struct cell_obs *a = &t->r[i].obs, *b = &c[i].obs;
		bool flow = a->conductivity > 0, fs = fines && a->m_in > 0;
		double d[NQ] = {
			rel(b->width, a->width, 1e-9), rel(b->embed, a->embed, 1e-6),
			rel(b->k_clean, a->k_clean, 1e-30),
			/* at no flow a tier may report no dp, so no k_eff: only the
			 * clean permeability is compared then */
			flow ? rel(b->k_eff, a->k_eff, 1e-30) : 0,
			flow ? rel(b->conductivity, a->conductivity, 1e-30) : 0,
			fs ? rel(b->m_ret / b->m_in, a->m_ret / a->m_in, 0.05) : 0,
			fs ? rel(c[i].loss, t->r[i].loss, 0.05) : 0,
			fs ? rel(b->front / t->s.length, a->front / t->s.length, 0.05) : 0 };

		for (int k = 0; k < NQ; k++) {
			seen[k] |= k < 3 || (k < 5 ? flow : fs);
			qmax[k] = fmax(qmax[k], fabs(d[k]));
			if (fabs(d[k]) > worst) {
				worst = fabs(d[k]);
				if (qworst != NULL)
					*qworst = k;
				snprintf(what, n, "stage %d %s %+.2f %%", i + 1, q[k], 100 * d[k]);
			}
		}
	}
	by[0] = '\0';
	for (int k = 0; k < NQ && l < nby; k++)
		if (seen[k]) {
			snprintf(by + l, nby - l, "%s%s %.3g", l ? ", " : "", q[k], 100 * qmax[k]);
			l += strlen(by + l);
		}
	return worst;
}

/* The tier's own fines numbers, stage by stage, read as the continuum's
 * closures would need them: the clean-bed lambda that retains its share
 * R over the length, -ln(1 - R) / L (Herzig's exponential profile), and
 * the damage per retained kilogram to first order, loss / sigma_mean.
 * Their range over the fitted runs (with the scenes at either end) says
 * whether one closure can follow them all. */
struct spread {
	double lo, hi;
	int klo, khi;
};

static void
spread_add(struct spread *sp, double v, int k)
{
	if (!isfinite(v))
		return;
	if (sp->klo < 0 || v < sp->lo)
		sp->lo = v, sp->klo = k;
	if (sp->khi < 0 || v > sp->hi)
		sp->hi = v, sp->khi = k;
}

static void
tier_fines(const struct calib *c, struct spread *lam, struct spread *dmg)
{
	*lam = (struct spread){ 0, 0, -1, -1 };
	*dmg = *lam;
	for (int k = 0; k < c->nfit + (c->hold ? 1 : 0); k++)
		for (int i = 0; i < c->run[k].s.sched.n; i++) {
			const struct plan_stage *r = &c->run[k].r[i];
			double R = r->obs.m_in > 0 ? r->obs.m_ret / r->obs.m_in : NAN;

			if (!(r->obs.m_in > 0))
				continue;
			if (R > 0 && R < 1)
				spread_add(lam, -log1p(-R) / c->run[k].s.length, k);
			if (r->sigma_mean > 0)
				spread_add(dmg, r->loss / r->sigma_mean, k);
		}
}

/* Holds of this many embedment times settle the continuum's dent (e^-10). */
#define SETTLE_TIMES 10.0

void
calib_lacks(const struct calib *c, const struct calib_run *t, int q, char *buf, size_t n)
{
	struct spread lam, dmg;
	char rng[320] = "";
	bool fines = false;

	for (int i = 0; i < t->s.sched.n; i++)
		fines |= t->r[i].obs.m_in > 0;
	/* without fines the permeability is the clean pack's, whatever its
	 * dp says: the law of the pack, not the damage */
	if (!fines && (q == CALIB_Q_K || q == CALIB_Q_COND))
		q = CALIB_Q_KCLEAN;
	tier_fines(c, &lam, &dmg);
	switch (q) {
	case CALIB_Q_WIDTH:
		snprintf(buf, n, "the pack law (%s): the tier's pack compacts otherwise than "
			 "either pack law the continuum has", c->pack_law == SCENE_PACK_HERTZ
			 ? "hertz" : "paper");
		return;
	case CALIB_Q_EMBED: {
		char lag[256] = "";
		double top = 0;

		/* a grain tier's dents are settled at once; the continuum's relax
		 * over embedment_time, so a short hold at a new stress leaves its
		 * dent behind whatever the law */
		for (int i = 0; i < t->s.sched.n && !lag[0]; i++) {
			const struct scene_stage *st = &t->s.sched.st[i];

			if (st->stress > top && st->hold < SETTLE_TIMES * t->s.emb_time)
				snprintf(lag, sizeof(lag), "; and stage %d is held %.3g s at a new "
					 "stress, under %g embedment times (%.3g s): the continuum's "
					 "dent has not settled there, hold longer", i + 1, st->hold,
					 SETTLE_TIMES, SETTLE_TIMES * t->s.emb_time);
			top = fmax(top, st->stress);
		}
		snprintf(buf, n, "the embedment law: %s%s", c->emb_src[0] ? c->emb_src
			 : "neither the power law nor hertz-plastic follows the tier's dents", lag);
		return;
	}
	case CALIB_Q_KCLEAN:
		snprintf(buf, n, "the permeability-stress law (%s)%s", c->pack_src[0]
			 ? c->pack_src : "k0 exp(alpha s')", c->kd_fitted ? " and k0's grain-size "
			 "law, which the continuum does not have (the file says how to set it)" : "");
		return;
	case CALIB_Q_K: case CALIB_Q_COND: case CALIB_Q_LOSS:
		if (dmg.klo >= 0)
			snprintf(rng, sizeof(rng), ": the tier's loss per retained kg (loss / "
				 "sigma_mean) is %.3g m3/kg in %s to %.3g in %s, against one damage "
				 "times (N_d/N_ref)^%.3g with no grain-size or deposit-shape law",
				 dmg.lo, calib_base_name(c->run[dmg.klo].path), dmg.hi,
				 calib_base_name(c->run[dmg.khi].path), c->val[CI_Q]);
		snprintf(buf, n, "the damage%s", rng);
		return;
	case CALIB_Q_RET: case CALIB_Q_FRONT: {
		char shape[256] = "";

		/* one lambda gives Herzig's exponential, whose inlet peak over the
		 * mean is lambda L / R; a tier whose head is sharper (or flatter)
		 * captures at more than one rate along the path.  The peak is one
		 * cell's, so a coarse parcel count raises it: a factor of two or
		 * more is the shape, not the noise */
		for (int i = 0; i < t->s.sched.n && !shape[0]; i++) {
			const struct plan_stage *r = &t->r[i];
			double R = r->obs.m_in > 0 ? r->obs.m_ret / r->obs.m_in : 0, lL;

			if (!(R > 0 && R < 1 && r->sigma_mean > 0))
				continue;
			lL = -log1p(-R);
			snprintf(shape, sizeof(shape), "; in stage %d the tier's peak retained over "
				 "its mean is %.3g, where one exponential with its retained share "
				 "%.3g gives %.3g: its profile is not one lambda's", i + 1,
				 r->sigma_max / r->sigma_mean, R, lL / R);
		}
		if (lam.klo >= 0)
			snprintf(rng, sizeof(rng), ": the tier's clean-bed lambda from its "
				 "retained share, -ln(1 - R)/L, is %.3g 1/m in %s to %.3g in %s, "
				 "against Table 1's lambda times the bridging step and the drag law",
				 lam.lo, calib_base_name(c->run[lam.klo].path), lam.hi,
				 calib_base_name(c->run[lam.khi].path));
		snprintf(buf, n, "the capture law%s%s", rng, shape);
		return;
	}
	default:
		snprintf(buf, n, "nothing: the runs agree");
	}
}

const char *
calib_base_name(const char *p)
{
	const char *s = strrchr(p, '/');

	return s ? s + 1 : p;
}

/* The embedment law on logs: every stage that embeds, its largest
 * effective stress, modulus and grain size over the law's references. */
static void
fit_embedment(struct calib *c)
{
	size_t n = 0, cap = (size_t)c->nfit * SCENE_MAX_STAGES;
	double *y = calloc(cap, sizeof(double)), *u = calloc(cap * 3, sizeof(double));
	double prior[3] = { c->root.emb_n, c->root.emb_b, c->root.emb_m }, dref, e[3], rms;
	bool fit[3];
	int rc;

	for (int k = 0; y != NULL && u != NULL && k < c->nfit; k++) {
		const struct scene *s = &c->run[k].s;

		for (int i = 0; i < s->sched.n; i++) {
			const struct cell_obs *o = &c->run[k].r[i].obs;

			if (!(o->embed > 1e-9) || !(o->max_stress > 0))
				continue;
			y[n] = o->embed;
			u[n * 3] = o->max_stress / s->emb_stress_ref;
			u[n * 3 + 1] = s->modulus / s->emb_modulus_ref;
			u[n * 3 + 2] = s->emb_size_ref / s->d50;
			n++;
		}
	}
	rc = n >= 2 ? calib_powerlaw(y, u, n, 3, prior, &dref, e, fit, &rms) : FR_EINVAL;
	free(y);
	free(u);
	if (rc < 0) {
		for (int j = 0; j < 4; j++)
			setsrc(c, CI_EMB_REF + j, "kept from %s: the %s "
				 "runs give %zu stages with embedment, too few for the law",
				 calib_base_name(c->root_path), c->from->name, n);
		return;
	}
	c->val[CI_EMB_REF] = dref;
	c->fitted[CI_EMB_REF] = true;
	setsrc(c, CI_EMB_REF, "fitted to %s runs of %s: %zu stages, "
		 "least squares on logs, residual %.2g %% rms", c->from->name, c->names, n,
		 100 * rms);
	for (int j = 0; j < 3; j++) {
		static const char *const what[3] = { "stress", "modulus", "grain size" };

		c->val[CI_EMB_N + j] = e[j];
		c->fitted[CI_EMB_N + j] = fit[j];
		if (fit[j])
			setsrc(c, CI_EMB_N + j, "fitted with "
				 "embedment_ref (same %zu stages, residual %.2g %%)", n, 100 * rms);
		else
			setsrc(c, CI_EMB_N + j, "kept from %s: one %s "
				 "in every run, the exponent is not determined", calib_base_name(c->root_path),
				 what[j]);
	}
}

/* k = k0 exp(alpha s') on logs, every stage, each scene's k over its own
 * k0 (the fit is then one factor on every scene's k0). */
static void
fit_kstress(struct calib *c)
{
	size_t n = 0, cap = (size_t)c->nfit * SCENE_MAX_STAGES;
	double *ly = calloc(cap, sizeof(double)), *x = calloc(cap * 2, sizeof(double));
	double lnf, e[2], rms, prior[2] = { c->root.alpha, 0.0 };
	bool fit[2] = { false, false };
	int rc;

	for (int k = 0; ly != NULL && x != NULL && k < c->nfit; k++) {
		const struct scene *s = &c->run[k].s;

		for (int i = 0; i < s->sched.n; i++) {
			const struct cell_obs *o = &c->run[k].r[i].obs;

			if (!(o->k_clean > 0))
				continue;
			ly[n] = log(o->k_clean / s->k0);
			x[n * 2] = fmax(o->eff_stress, 0.0);
			/* a scene that inherits the root's k0 for another mesh
			 * shows the grain-size law; one that sets its own k0 has
			 * it in its k0 already */
			x[n * 2 + 1] = s->k0 == c->root.k0 ? log(s->d50 / c->root.d50) : 0.0;
			n++;
		}
	}
	rc = n >= 1 ? calib_powerlaw_ex(ly, x, n, 2, prior, &lnf, e, fit, &rms) : FR_EINVAL;
	free(ly);
	free(x);
	if (rc < 0) {
		setsrc(c, CI_K0, "kept from %s: no permeability in "
			 "the runs", calib_base_name(c->root_path));
		setsrc(c, CI_ALPHA, "%s", c->src[CI_K0]);
		return;
	}
	c->val[CI_K0] = c->root.k0 * exp(lnf);
	c->fitted[CI_K0] = true;
	setsrc(c, CI_K0, "fitted to %s runs of %s: clean "
		 "permeability of %zu stages, least squares on logs, residual %.2g %% rms "
		 "(a scene with its own k0 moves by the same factor, %.4g)", c->from->name,
		 c->names, n, 100 * rms, exp(lnf));
	c->val[CI_ALPHA] = e[0];
	c->fitted[CI_ALPHA] = fit[0];
	c->kd = e[1];
	c->kd_fitted = fit[1];
	if (fit[0])
		setsrc(c, CI_ALPHA, "fitted with the permeability "
			 "(same %zu stages, residual %.2g %%)", n, 100 * rms);
	else
		setsrc(c, CI_ALPHA, "kept from %s: one stress in "
			 "every run", calib_base_name(c->root_path));
}

/* The pack strain eps = ((1 - f_p) s' + f_p s'_max) / E_pack, a line
 * through the origin. */
static void
fit_pack(struct calib *c)
{
	size_t n = 0, cap = (size_t)c->nfit * SCENE_MAX_STAGES;
	double *A = calloc(cap, sizeof(double)), *y = calloc(cap, sizeof(double)), inv = 0, rms;
	double ss = 0;
	int rc;

	for (int k = 0; A != NULL && y != NULL && k < c->nfit; k++) {
		const struct scene *s = &c->run[k].s;

		for (int i = 0; i < s->sched.n; i++) {
			const struct cell_obs *o = &c->run[k].r[i].obs;
			double x = (1 - s->plastic_fraction) * fmax(o->eff_stress, 0)
				   + s->plastic_fraction * fmax(o->max_stress, 0);

			if (!(x > 0))
				continue;
			A[n] = x;
			y[n] = o->strain;
			ss += o->strain * o->strain;
			n++;
		}
	}
	rc = n >= 1 ? calib_lsq(A, y, n, 1, &inv, &rms) : FR_EINVAL;
	free(A);
	free(y);
	if (rc < 0 || !(inv > 0)) {
		setsrc(c, CI_PACK, "kept from %s: the runs give no "
			 "compaction under load", calib_base_name(c->root_path));
		return;
	}
	c->val[CI_PACK] = 1.0 / inv;
	c->fitted[CI_PACK] = true;
	setsrc(c, CI_PACK, "fitted to %s runs of %s: pack strain "
		 "of %zu loaded stages, least squares through 0, residual %.2g %% of the rms "
		 "strain", c->from->name, c->names, n, 100 * rms / sqrt(ss / (double)n));
}

/* The slab erosion.  It is a mechanism, not a number the runs' shares
 * fix: when the continuum with the root's closures erodes the slab faces
 * in some run and the tier erodes nothing in any (a tier without the
 * mechanism, or one whose faces hold), the fit is erosion off, so the
 * fines fit after it is not asked to absorb the continuum's eroded
 * fines.  Otherwise the runs do not determine it and the root's values
 * stay. */
static void
fit_erosion(struct calib *c)
{
	struct plan_stage *r = NULL;
	double tier = 0, cont = 0;
	const char *root = calib_base_name(c->root_path);

	/* a tier without fines says nothing of eroded fines: no runs needed */
	if (c->from->fines)
		r = calloc(SCENE_MAX_STAGES, sizeof(struct plan_stage));
	for (int k = 0; r != NULL && k < c->nfit; k++) {
		for (int i = 0; i < c->run[k].s.sched.n; i++)
			tier += c->run[k].r[i].obs.m_eroded;
		if (calib_continuum(c, &c->run[k].s, c->val, r) < 0)
			continue;
		for (int i = 0; i < c->run[k].s.sched.n; i++)
			cont += r[i].obs.m_eroded;
	}
	free(r);
	if (!c->from->fines) {
		setsrc(c, CI_ER_M, "kept from %s: the %s tier transports no fines", root,
		       c->from->name);
		setsrc(c, CI_ER_V, "%s", c->src[CI_ER_M]);
	} else if (tier > 0 || !(cont > 0)) {
		setsrc(c, CI_ER_M, "kept from %s: %s (the %s runs erode %.3g mg, the continuum "
		       "with %s's closures %.3g mg)", root, tier > 0 ? "the tier erodes; its "
		       "erosion law is not fitted here" : "neither tier erodes in these runs",
		       c->from->name, tier * 1e6, root, cont * 1e6);
		setsrc(c, CI_ER_V, "%s", c->src[CI_ER_M]);
	} else {
		c->val[CI_ER_M] = 0;
		c->fitted[CI_ER_M] = true;
		setsrc(c, CI_ER_M, "from the %s runs of %s: they erode nothing from the slab "
		       "faces in any stage, where the continuum with %s's closures erodes "
		       "%.3g mg: erosion off", c->from->name, c->names, root, cont * 1e6);
		setsrc(c, CI_ER_V, "kept from %s: not determined, no erosion in the %s runs "
		       "(it matters only to a scene that sets erosion_mass again)", root,
		       c->from->name);
	}
}

/* ---- the fines closures: Levenberg-Marquardt on the continuum tier ---- */

enum { TR_LOG, TR_LOGIT, TR_RAW };

struct fctx {
	struct calib *c;
	size_t np, idx[CALIB_MAX_P];
	int tr[CALIB_MAX_P];
	size_t nr;
	struct plan_stage *r;   /* work: one run's stages */
};

static double
untransform(int tr, double p)
{
	return tr == TR_LOG ? exp(p) : tr == TR_LOGIT ? 1.0 / (1.0 + exp(-p)) : p;
}

/* Residuals: each fines stage's retained share, loss and front, the
 * continuum's against the tier's (relative, floored at 0.05). */
static int
fines_resid(void *ctx, const double *p, double *res)
{
	struct fctx *f = ctx;
	struct calib *c = f->c;
	double val[CALIB_NCL];
	size_t k = 0;

	memcpy(val, c->val, sizeof(val));
	for (size_t j = 0; j < f->np; j++)
		val[f->idx[j]] = untransform(f->tr[j], p[j]);
	for (int q = 0; q < c->nfit; q++) {
		const struct calib_run *t = &c->run[q];
		int rc = calib_continuum(c, &t->s, val, f->r);

		for (int i = 0; i < t->s.sched.n; i++) {
			const struct cell_obs *a = &t->r[i].obs, *b = &f->r[i].obs;

			if (!(a->m_in > 0))
				continue;
			if (rc < 0) {
				/* closures the scene refuses: a wall, not an error */
				res[k++] = 1e3;
				res[k++] = 1e3;
				res[k++] = 1e3;
				continue;
			}
			res[k++] = rel(b->m_ret / b->m_in, a->m_ret / a->m_in, 0.05);
			res[k++] = rel(f->r[i].loss, t->r[i].loss, 0.05);
			res[k++] = rel(b->front / t->s.length, a->front / t->s.length, 0.05);
		}
	}
	return 0;
}

/* Above this variance inflation a closure is not determined by the runs
 * apart from the others: it is held at the root's value and the rest
 * refitted (a VIF of 100 is a standard error ten times the one it would
 * have alone). */
#define VIF_MAX 100.0

static double
transform(int tr, double v)
{
	if (tr == TR_LOGIT) {
		v = fmin(fmax(v, 1e-6), 1 - 1e-6);
		return log(v / (1 - v));
	}
	return tr == TR_RAW ? v : log(fmax(v, 1e-6));
}

/* The tier's own lambda and damage of a fines stage, as the continuum's
 * closures read them: -ln(1 - R)/L (Herzig's exponential profile over
 * the length) and loss / sigma_mean (first order in the deposit); 0 where
 * the stage gives none. */
static void
stage_fines(const struct plan_stage *r, double length, double *lam, double *dmg)
{
	double R = r->obs.m_in > 0 ? r->obs.m_ret / r->obs.m_in : 0;

	*lam = R > 0 && R < 1 ? -log1p(-R) / length : 0;
	*dmg = r->obs.m_in > 0 && r->sigma_mean > 0 && r->loss > 0 ? r->loss / r->sigma_mean : 0;
}

/* Where the fines fit starts: the root's closures with lambda and the
 * damage moved, a few times over, by the geometric mean ratio of the
 * tier's own lambda and damage (stage_fines) to the continuum's at the
 * closures so far.  The continuum's capture falls off a cliff in the drag
 * number (the attachment law's steep exponent), and a fit started from
 * the root's closures far from the tier can step across it into a basin
 * where the damage trades against the retained share; starting where
 * both tiers retain and lose alike avoids that. */
static void
fines_start(struct calib *c, struct plan_stage *r, double *start)
{
	double val[CALIB_NCL];

	for (size_t i = 0; i < CALIB_NCL; i++)
		start[i] = val[i] = calib_cl_get(&c->root, i);
	memcpy(val, c->val, sizeof(val));
	for (int it = 0; it < 4; it++) {
		double sl = 0, sd = 0;
		int nl = 0, nd = 0;

		for (int k = 0; k < c->nfit; k++) {
			if (calib_continuum(c, &c->run[k].s, val, r) < 0)
				return;
			for (int i = 0; i < c->run[k].s.sched.n; i++) {
				double lt, dt, lc, dc;

				stage_fines(&c->run[k].r[i], c->run[k].s.length, &lt, &dt);
				stage_fines(&r[i], c->run[k].s.length, &lc, &dc);
				if (lt > 0 && lc > 0)
					sl += log(lt / lc), nl++;
				if (dt > 0 && dc > 0)
					sd += log(dt / dc), nd++;
			}
		}
		if (nl > 0)
			val[CI_LAMBDA] *= exp(sl / nl);
		if (nd > 0)
			val[CI_BETA] *= exp(sd / nd);
	}
	start[CI_LAMBDA] = val[CI_LAMBDA];
	start[CI_BETA] = val[CI_BETA];
}

/* The order fit_fines holds the fines closures in when the runs have
 * fewer residuals than closures: the drag law's shape, then its scale,
 * then the bridging; lambda and the damage are never held for this. */
static const size_t fines_hold_first[] = { CI_NEXP, CI_Q, CI_STRAIN, CI_NC, CI_GAIN };

static void
fit_fines(struct calib *c)
{
	struct fctx f = { .c = c };
	double p[CALIB_MAX_P], h[CALIB_MAX_P];
	struct calib_lm_result res;
	bool detach = c->root.detach_drag < 1e20, held[CALIB_NCL] = { false };
	double start[CALIB_NCL];
	size_t want = 0;
	int rc = 0;

	for (size_t i = CI_LAMBDA; i <= CI_Q; i++) {
		if (!c->from->fines) {
			setsrc(c, i, "kept from %s: the %s tier transports no fines",
			       calib_base_name(c->root_path), c->from->name);
			held[i] = true;
			continue;
		}
		/* the attachment law is off (capture as Table 1) unless the root
		 * scene turns it on: its three knobs are then not in the model */
		if (!detach && (i == CI_STRAIN || i == CI_NC || i == CI_NEXP)) {
			setsrc(c, i, "kept from %s: the drag-dependent capture is off there",
			       calib_base_name(c->root_path));
			held[i] = true;
			continue;
		}
		want++;
	}
	for (int q = 0; q < c->nfit; q++)
		for (int i = 0; i < c->run[q].s.sched.n; i++)
			f.nr += 3 * (c->run[q].r[i].obs.m_in > 0);
	if (want == 0)
		return;
	if (f.nr < 3) {
		for (size_t i = CI_LAMBDA; i <= CI_Q; i++)
			if (!held[i])
				setsrc(c, i, "kept from %s: no fines arrive in the %s runs",
				       calib_base_name(c->root_path), c->from->name);
		return;
	}
	/* fewer residuals than closures: rather than keep them all, hold the
	 * ones a few runs see least (the shape of the drag law first, the
	 * clean-bed lambda and the damage last), so two fines runs still give
	 * lambda and the damage */
	for (size_t d = 0; d < sizeof(fines_hold_first) / sizeof(fines_hold_first[0])
	     && want > f.nr; d++) {
		size_t i = fines_hold_first[d];

		if (held[i])
			continue;
		held[i] = true;
		want--;
		setsrc(c, i, "kept from %s: the %s runs give %zu fines stages (%zu residuals), "
		       "too few for every fines closure; this one is held first",
		       calib_base_name(c->root_path), c->from->name, f.nr / 3, f.nr);
	}
	f.r = calloc(SCENE_MAX_STAGES, sizeof(struct plan_stage));
	if (f.r == NULL)
		return;
	fines_start(c, f.r, start);
	for (;;) {
		size_t worst = 0;
		double wv = 0;

		f.np = 0;
		for (size_t i = CI_LAMBDA; i <= CI_Q; i++) {
			if (held[i])
				continue;
			c->val[i] = start[i];
			f.idx[f.np] = i;
			f.tr[f.np] = i == CI_STRAIN ? TR_LOGIT : i == CI_Q ? TR_RAW : TR_LOG;
			p[f.np] = transform(f.tr[f.np], c->val[i]);
			h[f.np] = 1e-4;
			f.np++;
		}
		if (f.np == 0 || f.nr < f.np)
			break;
		rc = calib_lm(fines_resid, &f, f.np, f.nr, p, h, 60, 1e-10, &res);
		if (rc < 0)
			break;
		for (size_t j = 0; j < f.np; j++)
			if (res.fitted[j] && !(res.vif[j] <= wv)) {
				wv = res.vif[j];
				worst = j;
			}
		if (!(wv > VIF_MAX))
			break;
		held[f.idx[worst]] = true;
		if (start[f.idx[worst]] != calib_cl_get(&c->root, f.idx[worst]))
			setsrc(c, f.idx[worst], "from the %s runs of %s: %s's value times the "
			       "ratio of the tier's own %s to the continuum's (geometric mean over "
			       "the fines stages); the fit then holds it there, as the runs determine "
			       "it only together with the other fines closures (variance inflation "
			       "%.3g)", c->from->name, c->names, calib_base_name(c->root_path),
			       f.idx[worst] == CI_LAMBDA ? "-ln(1 - R)/L" : "loss / sigma_mean", wv);
		else
			setsrc(c, f.idx[worst], "kept from %s: the %s runs of %s determine it "
			       "only together with the other fines closures (variance inflation %.3g)",
			       calib_base_name(c->root_path), c->from->name, c->names, wv);
	}
	free(f.r);
	for (size_t j = 0; j < f.np; j++) {
		size_t i = f.idx[j];

		if (rc < 0 || f.nr < f.np) {
			c->val[i] = calib_cl_get(&c->root, i);
			if (rc < 0)
				setsrc(c, i, "kept from %s: the fit failed (%s)",
				       calib_base_name(c->root_path), fr_strerror(rc));
			else
				setsrc(c, i, "kept from %s: %zu fines stages, too few for the "
				       "closures", calib_base_name(c->root_path), f.nr / 3);
			continue;
		}
		c->val[i] = untransform(f.tr[j], p[j]);
		c->fitted[i] = res.fitted[j];
		if (res.fitted[j])
			setsrc(c, i, "fitted to %s runs of %s: retained share, loss and front "
			       "of %zu fines stages, Levenberg-Marquardt on the continuum tier, "
			       "residual %.2g %% rms, variance inflation %.3g", c->from->name,
			       c->names, f.nr / 3, 100 * sqrt(res.cost / (double)f.nr), res.vif[j]);
		else
			setsrc(c, i, "kept from %s: the runs do not see it",
			       calib_base_name(c->root_path));
	}
}

/* ---- the hertz laws (analytic.h), fitted beside the paper's ---- */

/* The largest relative difference in a residual vector. */
static double
maxabs(const double *r, size_t n)
{
	double m = 0.0;

	for (size_t i = 0; i < n; i++)
		m = fmax(m, fabs(r[i]));
	return m;
}

/* A closed-form fit of one law: parameters idx[] of val[] (or kd) under
 * transforms tr[], residuals per fitted stage, each weighted. */
#define HZ_KD ((size_t)-1)
struct hctx {
	struct calib *c;
	bool emb;               /* the embedment law (else the pack's) */
	int law;                /* SCENE_EMB_* or SCENE_PACK_*: the law evaluated */
	size_t np, idx[CALIB_MAX_P];
	int tr[CALIB_MAX_P];
	size_t nr;
	double *wt;             /* nr weights (the minimax reweighting) */
	double val[CALIB_NCL], kd;    /* the closures being tried */
};

/* The pack and embedment the continuum's laws give for stage i of run k
 * at closures val[] (kd: the grain-size law of k0), at the tier's own
 * stresses: the residuals of width and clean permeability (the pack; the
 * width with the tier's embedment, so the pack law is judged alone), or of
 * the embedment (floored at 1 um, as the agreement is). */
static size_t
hz_eval(struct hctx *h, double *r)
{
	struct calib *c = h->c;
	struct calib t = *c;
	size_t n = 0;

	memcpy(t.val, h->val, sizeof(t.val));
	t.kd = h->kd;
	if (h->emb)
		t.emb_law = h->law;
	else
		t.pack_law = h->law;
	for (int k = 0; k < c->nfit; k++) {
		struct scene s = c->run[k].s;

		double sm = 0;

		cl_apply(&s, &t, t.val);
		for (int i = 0; i < s.sched.n; i++) {
			const struct cell_obs *o = &c->run[k].r[i].obs;
			/* the stress the continuum will see (its s' = stress - p_out
			 * - dp/2; the tier's may differ: the dem tier settles at 0.2
			 * MPa at least) */
			double sp = fmax(s.sched.st[i].stress - s.sched.st[i].p_out
					 - 0.5 * o->dp, 0);

			sm = fmax(sm, sp);

			if (h->emb) {
				if (!(sm > 0))
					continue;
				r[n++] = rel(law_embedment(&s, sm), o->embed, 1e-6);
			} else {
				double eps = law_pack_strain(&s, (1 - s.plastic_fraction) * sp
							     + s.plastic_fraction * sm);
				double w = s.pack_width * (1 - eps) - 2 * o->embed;

				if (!(o->k_clean > 0))
					continue;
				r[n++] = rel(w, o->width, 1e-9);
				r[n++] = rel(law_k_clean(&s, sp, eps), o->k_clean, 1e-30);
			}
		}
	}
	return n;
}

static void
hz_set(struct hctx *h, const double *p)
{
	memcpy(h->val, h->c->val, sizeof(h->val));
	h->kd = h->c->kd;
	for (size_t j = 0; j < h->np; j++) {
		double v = untransform(h->tr[j], p[j]);

		if (h->idx[j] == HZ_KD)
			h->kd = v;
		else if (h->idx[j] == CI_K0)
			h->val[CI_K0] = h->c->root.k0 * v;
		else
			h->val[h->idx[j]] = v;
	}
}

static int
hz_resid(void *ctx, const double *p, double *r)
{
	struct hctx *h = ctx;

	hz_set(h, p);
	hz_eval(h, r);
	for (size_t i = 0; i < h->nr; i++)
		r[i] *= h->wt[i];
	return 0;
}

/* Least squares reweighted toward the smallest largest difference (the
 * agreement is judged on the largest; Lawson's weights w_i |r_i|), the
 * best of the rounds kept.  p in: the start; out: the answer.  Returns the
 * largest difference, or -1 when the fit failed. */
static double
hz_fit(struct hctx *h, double *p, struct calib_lm_result *res)
{
	double r[CALIB_MAX_RUNS * SCENE_MAX_STAGES * 2], best = INFINITY, pb[CALIB_MAX_P], hs[CALIB_MAX_P];
	struct calib_lm_result rb = { 0 };
	double wt[CALIB_MAX_RUNS * SCENE_MAX_STAGES * 2];

	h->wt = wt;
	hz_set(h, p);
	h->nr = hz_eval(h, r);
	if (h->nr < h->np + 1)
		return -1;
	for (size_t i = 0; i < h->nr; i++)
		wt[i] = 1.0;
	for (size_t j = 0; j < h->np; j++)
		hs[j] = 1e-5;
	memcpy(pb, p, h->np * sizeof(double));
	for (int round = 0; round < 40; round++) {
		struct calib_lm_result rr;
		double m, sw = 0;

		if (calib_lm(hz_resid, h, h->np, h->nr, p, hs, 100, 1e-12, &rr) < 0)
			break;
		hz_set(h, p);
		hz_eval(h, r);
		m = maxabs(r, h->nr);
		if (m < best) {
			best = m;
			rb = rr;
			memcpy(pb, p, h->np * sizeof(double));
		}
		for (size_t i = 0; i < h->nr; i++) {
			wt[i] *= sqrt(fmax(fabs(r[i]), 1e-4));
			sw += wt[i] * wt[i];
		}
		for (size_t i = 0; i < h->nr; i++)
			wt[i] /= sqrt(sw / (double)h->nr);
	}
	memcpy(p, pb, h->np * sizeof(double));
	hz_set(h, p);
	if (res != NULL)
		*res = rb;
	return isfinite(best) ? best : -1;
}

/* The largest difference of a law at the closures c->val (as they are). */
static double
hz_worst(struct calib *c, bool emb, int law)
{
	double r[CALIB_MAX_RUNS * SCENE_MAX_STAGES * 2];
	struct hctx h = { .c = c, .emb = emb, .law = law };
	size_t n;

	memcpy(h.val, c->val, sizeof(h.val));
	h.kd = c->kd;
	n = hz_eval(&h, r);
	return n > 0 ? maxabs(r, n) : INFINITY;
}

/* Whether the closures h->val (the law h tries) make scenes the continuum
 * accepts, the root's and every run's; err gets the refusal. */
static bool
hz_admit(const struct hctx *h, char *err, size_t n)
{
	struct calib t = *h->c;

	memcpy(t.val, h->val, sizeof(t.val));
	t.kd = h->kd;
	if (h->emb)
		t.emb_law = h->law;
	else
		t.pack_law = h->law;
	for (int k = -1; k < t.nfit + (t.hold ? 1 : 0); k++) {
		struct scene s = k < 0 ? t.root : t.run[k].s;

		cl_apply(&s, &t, t.val);
		if (scene_validate(&s, err, n) < 0)
			return false;
	}
	return true;
}

/* What the two hertz laws' choices differ in, for the sources: the law's
 * name, what it is judged on, the paper law it stands beside, its
 * closures (first..last) and where the law's own source goes. */
struct hz_law {
	const char *name;       /* "hertz", "hertz-plastic" */
	const char *judged;     /* "embedment": what the largest difference is of */
	const char *paper;      /* the paper law, as the source names it */
	const char *kind;       /* "pack": "the paper pack law fits better" */
	const char *few;        /* too few stages: the closures' sources say so of
				 * this law ("hertz pack"); NULL: they say nothing */
	size_t first, last;     /* its closures, CI_* */
	char *src;              /* the law's source (c->pack_src, c->emb_src) */
	size_t srclen;
};

/* Fit the hertz law h from p, admit its best, compare it with the paper
 * law's largest difference wp and write why into l->src.  Returns the
 * hertz law's largest difference when it is the one to write (its
 * closures in h->val), or -1 when the paper law stays. */
static double
hz_choose(struct calib *c, struct hctx *h, double *p, double wp, const struct hz_law *l,
	  struct calib_lm_result *res)
{
	char err[FR_ERRLEN] = "";
	double wh = hz_fit(h, p, res);

	if (!(wh >= 0)) {
		for (size_t i = l->first; l->few != NULL && i <= l->last; i++)
			setsrc(c, i, "kept from %s: too few stages for the %s law",
			       calib_base_name(c->root_path), l->few);
		snprintf(l->src, l->srclen, "paper: too few stages for the %s law", l->name);
		return -1;
	}
	if (wh < wp && !hz_admit(h, err, sizeof(err))) {
		snprintf(l->src, l->srclen, "paper: the %s law's best (%.3g %%) is refused by "
			 "the continuum tier (%s)", l->name, 100 * wh, err);
		return -1;
	}
	if (!(wh < wp)) {
		snprintf(l->src, l->srclen, "paper: the %s runs' %s within %.3g %% (the %s "
			 "law's best: %.3g %%)", c->from->name, l->judged, 100 * wp, l->name,
			 100 * wh);
		for (size_t i = l->first; i <= l->last; i++)
			setsrc(c, i, "not written: the paper %s law fits better", l->kind);
		return -1;
	}
	snprintf(l->src, l->srclen, "%s: the %s runs' %s within %.3g %% (the paper law's "
		 "%s: %.3g %%)", l->name, c->from->name, l->judged, 100 * wh, l->paper,
		 100 * wp);
	return wh;
}

/* The hertz pack law: k0, its grain-size law when the meshes differ, c_h,
 * n and eps_0; then the law of the two with the smaller largest
 * difference (width and clean permeability) is the one written. */
static void
fit_pack_hertz(struct calib *c)
{
	struct hctx h = { .c = c, .emb = false, .law = SCENE_PACK_HERTZ };
	const struct hz_law l = { "hertz", "width and clean permeability",
		"k0 exp(alpha s'), pack_modulus", "pack", "hertz pack", CI_PK_C, CI_PK_0,
		c->pack_src, sizeof(c->pack_src) };
	double p[CALIB_MAX_P], wp = hz_worst(c, false, SCENE_PACK_PAPER), wh;
	struct calib_lm_result res;
	bool mesh = false;

	c->pack_law = SCENE_PACK_PAPER;
	for (int k = 0; k < c->nfit; k++)
		mesh |= c->run[k].s.k0 == c->root.k0
			&& fabs(c->run[k].s.d50 / c->root.d50 - 1) > 1e-9;
	h.idx[0] = CI_K0, h.tr[0] = TR_LOG, p[0] = 0.0;
	h.idx[1] = CI_PK_C, h.tr[1] = TR_LOG, p[1] = log(c->val[CI_PK_C]);
	h.idx[2] = CI_PK_N, h.tr[2] = TR_LOG, p[2] = log(c->val[CI_PK_N]);
	h.idx[3] = CI_PK_0, h.tr[3] = TR_RAW, p[3] = c->val[CI_PK_0];
	h.np = 4;
	if (mesh) {
		h.idx[4] = HZ_KD, h.tr[4] = TR_RAW, p[4] = c->kd_fitted ? c->kd : 2.0;
		h.np = 5;
	}
	if (!((wh = hz_choose(c, &h, p, wp, &l, &res)) >= 0))
		return;
	c->pack_law = SCENE_PACK_HERTZ;
	memcpy(c->val, h.val, sizeof(c->val));
	c->kd = h.kd;
	c->kd_fitted = mesh;
	c->fitted[CI_K0] = true;
	setsrc(c, CI_K0, "fitted to %s runs of %s with the hertz pack law: width and clean "
	       "permeability of %zu stages, least squares reweighted to the largest "
	       "difference, %.3g %%", c->from->name, c->names, h.nr / 2, 100 * wh);
	for (size_t i = CI_PK_C; i <= CI_PK_0; i++) {
		c->fitted[i] = true;
		setsrc(c, i, "fitted with the permeability (same %zu stages)", h.nr / 2);
	}
}

/* The hertz-plastic embedment law: H, the face's contacts, their spread
 * and growth, at the pack law chosen; written when its largest difference
 * is below the paper law's. */
static void
fit_emb_hertz(struct calib *c)
{
	struct hctx h = { .c = c, .emb = true, .law = SCENE_EMB_HERTZ };
	const struct hz_law l = { "hertz-plastic", "embedment", "power law", "embedment",
		NULL, CI_EMB_H, CI_EMB_G, c->emb_src, sizeof(c->emb_src) };
	double p[CALIB_MAX_P], wp, wh;
	struct calib_lm_result res;

	c->emb_law = SCENE_EMB_PAPER;
	wp = hz_worst(c, true, SCENE_EMB_PAPER);
	h.idx[0] = CI_EMB_H, h.tr[0] = TR_LOG, p[0] = log(c->val[CI_EMB_H]);
	h.idx[1] = CI_EMB_C, h.tr[1] = TR_LOG, p[1] = log(c->val[CI_EMB_C]);
	h.idx[2] = CI_EMB_W, h.tr[2] = TR_LOGIT, p[2] = transform(TR_LOGIT, c->val[CI_EMB_W]);
	h.idx[3] = CI_EMB_G, h.tr[3] = TR_LOG, p[3] = log(fmax(c->val[CI_EMB_G], 1.0));
	h.np = 4;
	if (!((wh = hz_choose(c, &h, p, wp, &l, &res)) >= 0))
		return;
	c->emb_law = SCENE_EMB_HERTZ;
	memcpy(c->val, h.val, sizeof(c->val));
	for (size_t j = 0; j < h.np; j++) {
		size_t i = h.idx[j];

		c->fitted[i] = res.fitted[j];
		setsrc(c, i, "fitted to %s runs of %s: embedment of %zu stages, least squares "
		       "reweighted to the largest difference, %.3g %%%s", c->from->name, c->names,
		       h.nr, 100 * wh, res.fitted[j] ? "" : " (the runs do not see it: kept)");
	}
}

/* A law's fitted closures must make scenes the continuum accepts (the
 * root and every run's): if not, they are kept from the root, and the
 * source says what the tier gave and why it was refused. */
static void
cal_admit(struct calib *c, int law)
{
	char err[FR_ERRLEN] = "", got[256] = "";
	int bad = 0;

	for (int k = -1; k < c->nfit + (c->hold ? 1 : 0) && !bad; k++) {
		struct scene s = k < 0 ? c->root : c->run[k].s;

		cl_apply(&s, c, c->val);
		bad = scene_validate(&s, err, sizeof(err)) < 0;
	}
	if (!bad)
		return;
	for (size_t i = 0; i < CALIB_NCL; i++) {
		char v[64];
		size_t l = strlen(got);

		if (calib_closures[i].law != law || !c->fitted[i])
			continue;
		calib_fmt_val(i, c->val[i], v, sizeof(v));
		snprintf(got + l, sizeof(got) - l, "%s%s %s", l ? ", " : "", calib_closures[i].key, v);
	}
	for (size_t i = 0; i < CALIB_NCL; i++) {
		if (calib_closures[i].law != law)
			continue;
		c->val[i] = calib_cl_get(&c->root, i);
		if (c->fitted[i])
			setsrc(c, i, "kept from %s: the %s runs give %s, which the continuum "
			       "tier refuses (%s)", calib_base_name(c->root_path), c->from->name, got, err);
		c->fitted[i] = false;
	}
}

/* An INI comment wrapped at 78 columns (the INI reader takes lines of
 * at most 198 characters; a source names every scene fitted). */
static void
put_comment(FILE *fp, const char *text)
{
	const char *p = text;

	while (*p != '\0') {
		size_t n = strlen(p), cut = n;

		if (n > 76) {
			cut = 76;
			while (cut > 20 && p[cut] != ' ')
				cut--;
			if (p[cut] != ' ')
				cut = 76;   /* one long word: split it */
		}
		fprintf(fp, "; %.*s\n", (int)cut, p);
		p += cut;
		while (*p == ' ')
			p++;
	}
}

/* The scene file: the root as base, every closure with its source. */
int
calib_write(const struct calib *c, FILE *fp, const char *out)
{
	const char *sec = "";

	char t[1024];

	snprintf(t, sizeof(t), "%s -- the continuum tier's closures fitted to %s runs "
		 "(fracsim calibrate --from %s) of %s%s%s.  Every other key is the base's; "
		 "each value below says where it comes from.", calib_base_name(out), c->from->name,
		 c->from->name, c->names, c->hold ? "; held out: " : "",
		 c->hold ? calib_base_name(c->run[c->nfit].path) : "");
	put_comment(fp, t);
	fprintf(fp, "\n[scene]\nbase = %s\n", c->root_path);
	for (size_t i = 0; i < CALIB_NCL; i++) {
		char v[64];

		if (!calib_cl_used(c, i))
			continue;       /* a law the file does not choose */
		if (strcmp(sec, calib_closures[i].sec) != 0) {
			sec = calib_closures[i].sec;
			fprintf(fp, "\n[%s]\n", sec);
		}
		calib_fmt_val(i, c->val[i], v, sizeof(v));
		put_comment(fp, c->src[i]);
		fprintf(fp, "%s = %s\n", calib_closures[i].key, v);
		if (i == CI_K0 && c->kd_fitted) {
			snprintf(t, sizeof(t), "The %s runs of other meshes give k0 growing as "
				 "d50^%.4g (Kozeny-Carman: 2).  The continuum tier has no such law: "
				 "a scene of another mesh based on this one must set its own "
				 "permeability, this value times (d50 / %.4g um)^%.4g.",
				 c->from->name, c->kd, c->root.d50 * 1e6, c->kd);
			put_comment(fp, t);
		}
	}
	/* the laws the values above belong to (each section may appear twice
	 * in the file: the reader takes them as one) */
	fprintf(fp, "\n[embedment]\n");
	snprintf(t, sizeof(t), "The embedment law: %s.", c->emb_src[0] ? c->emb_src : "kept");
	put_comment(fp, t);
	fprintf(fp, "law = %s\n\n[proppant]\n", c->emb_law == SCENE_EMB_HERTZ ? "hertz-plastic"
		: "paper");
	snprintf(t, sizeof(t), "The pack law: %s.", c->pack_src[0] ? c->pack_src : "kept");
	put_comment(fp, t);
	fprintf(fp, "pack_law = %s\n", c->pack_law == SCENE_PACK_HERTZ ? "hertz" : "paper");
	return ferror(fp) ? FR_EIO : 0;
}

/* ---- calibrate: the fitting's driver ---- */

/* The closures from the root scene, "auto" hardness as the rock's, and
 * the laws as the root chooses them: where every fit starts. */
void
calib_start(struct calib *c)
{
	for (size_t i = 0; i < CALIB_NCL; i++)
		c->val[i] = calib_cl_get(&c->root, i);
	c->val[CI_EMB_H] = law_hardness(&c->root);      /* "auto": the rock's */
	c->emb_law = c->root.emb_law;
	c->pack_law = c->root.pack_law;
}

double
calib_root_value(const struct calib *c, size_t i)
{
	return i == CI_EMB_H ? law_hardness(&c->root) : calib_cl_get(&c->root, i);
}

void
calib_fit(struct calib *c)
{
	fit_embedment(c);
	cal_admit(c, LAW_EMB);
	fit_kstress(c);
	cal_admit(c, LAW_KSTRESS);
	fit_pack(c);
	cal_admit(c, LAW_PACK);
	/* the hertz laws beside the paper's: the pack first (its strain sets
	 * the face's contacts), each written only where it fits better */
	fit_pack_hertz(c);
	fit_emb_hertz(c);
	fit_erosion(c);
	fit_fines(c);
	cal_admit(c, LAW_FINES);
}

void
calib_take(struct calib *c, const struct scene *s)
{
	for (size_t i = 0; i < CALIB_NCL; i++)
		c->val[i] = calib_cl_get(s, i);
	c->emb_law = s->emb_law;
	c->pack_law = s->pack_law;
}
