/* calib.h -- the fitting behind `fracsim calibrate`: least squares for the
 * continuum tier's closures, fitted to another tier's runs.
 *
 * Three tools, none of which knows a scene or a tier:
 *   calib_lsq       linear least squares, min |A x - y|, by Householder QR
 *                   (no normal equations: their condition is the square of
 *                   A's, and the power-law columns are logs of nearby
 *                   numbers);
 *   calib_powerlaw  y = c prod_j u_j^e_j, fitted on logs: the prefactor c
 *                   and every exponent whose factor varies over the data.
 *                   A factor that does not vary (one modulus in all the
 *                   runs) cannot be told from the prefactor: its exponent is
 *                   held at the prior the caller gives, flagged not fitted,
 *                   and its share moved into the prefactor's data.  The
 *                   exponential law k = k0 exp(alpha s) is the same fit with
 *                   u = exp(s) (calib_powerlaw_ex takes the logs directly);
 *   calib_lm        Levenberg-Marquardt on residuals r(p) (forward
 *                   differences), for the closures no log makes linear (the
 *                   capture law's logistic in the drag).  A parameter whose
 *                   Jacobian column is negligible (the runs do not see it)
 *                   is held at its start and flagged not fitted.
 *
 * Sizes: at most CALIB_MAX_P unknowns; A and the Jacobian are row-major
 * n x p.  Every function returns 0, FR_EINVAL (n < unknowns, p out of
 * range, a non-finite or non-positive datum where a log is taken), or
 * FR_ERANGE (a singular system: the data do not determine the unknowns).
 * calib_lsq and calib_powerlaw_ex allocate nothing (R is built row by row
 * in a fixed array); calib_powerlaw (the logs) and calib_lm (residuals and
 * Jacobian) allocate their work space and free it before returning
 * (FR_ENOMEM). */
#ifndef FR_CALIB_H
#define FR_CALIB_H

#include <stdbool.h>
#include <stddef.h>

#define CALIB_MAX_P 12

/* x (p values) minimising |A x - y|_2; *rms (may be NULL) the root mean
 * square residual.  A and y are not changed. */
int calib_lsq(const double *A, const double *y, size_t n, size_t p,
	      double *x, double *rms);

/* y_i = c prod_j u_ij^e_j for i < n, with k factors (u row-major n x k).
 * prior[j] is e_j when factor j does not vary (max/min below 1 + 1e-9);
 * fitted[j] (may be NULL) says which were fitted.  *c gets the prefactor,
 * e[] the exponents, *rms_rel (may be NULL) the rms of ln(model/y), i.e.
 * the relative residual.  Every y and u must be finite and > 0. */
int calib_powerlaw(const double *y, const double *u, size_t n, size_t k,
		   const double *prior, double *c, double *e, bool *fitted,
		   double *rms_rel);

/* The same with the logs given: ln y_i = ln c + sum_j e_j x_ij, x row-major
 * n x k (a factor "varies" when its range exceeds 1e-9 in x).  lny finite. */
int calib_powerlaw_ex(const double *lny, const double *x, size_t n, size_t k,
		      const double *prior, double *lnc, double *e, bool *fitted,
		      double *rms_rel);

/* Residuals: r[0..nr) at parameters p[0..np).  Returns 0, or < 0 to stop
 * the fit with that error (a forward model that failed). */
typedef int (*calib_resid_fn)(void *ctx, const double *p, double *r);

struct calib_lm_result {
	int iterations;
	double cost;            /* sum of r^2 at the answer */
	double cost0;           /* at the start */
	bool fitted[CALIB_MAX_P];
	/* variance inflation of each fitted parameter (NAN when held): 1 when
	 * the residuals determine it apart from the others, >> 1 (INFINITY)
	 * when they determine only a combination of it with others */
	double vif[CALIB_MAX_P];
};

/* Minimise sum r^2 over p (in place: the start in, the answer out).  h[j]
 * is the forward-difference step of p[j] (> 0).  Stops when a step changes
 * the cost by less than tol relative (or 1e-30 absolute), or after
 * max_iter iterations (the answer so far is kept: not an error); a start
 * that is exact (cost below 1e-30) is kept, with its Jacobian's verdicts.
 * res may be NULL. */
int calib_lm(calib_resid_fn f, void *ctx, size_t np, size_t nr, double *p,
	     const double *h, int max_iter, double tol,
	     struct calib_lm_result *res);

#endif
