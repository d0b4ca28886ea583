/* calib.c -- least squares for the calibration (calib.h).
 *
 * The linear fits build R of A's QR one row at a time by Givens rotations,
 * so a fit of any number of runs needs only a (p+1)^2 work array and no
 * allocation; the sum of squared residuals falls out of the rotations. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "calib.h"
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
