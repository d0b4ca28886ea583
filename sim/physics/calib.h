/* calib.h -- `fracsim calibrate`: the continuum tier's closures fitted to
 * another tier's runs, and the least squares behind it.
 *
 * Two parts.  The calibration (struct calib, below the tools) fits the
 * closures and writes them as a scene; fracsim keeps only the command
 * line, the runs' progress and the tables it prints.  Under it, three
 * tools, none of which knows a scene or a tier:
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

#include <limits.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>
#include "scene.h"
#include "plan.h"
#include "tier.h"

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

/* ---- the calibration ----
 *
 * The closures fitted are scene keys (calib_closures: section, key, the
 * unit they are written in and its size in SI, the scene field).  A
 * SCALE closure is one a scene commonly sets for itself (a finer mesh's
 * permeability, a scene's filtration coefficient): the fit moves it by one
 * factor, so every scene keeps its own ratio to the root scene; the others
 * are one value for every scene.  Each belongs to a law (the paper's
 * embedment power law, k0 exp(alpha s'), the paper's pack modulus, the
 * fines closures, the hertz-plastic embedment law and the hertz pack law):
 * the paper's laws are fitted first, then the hertz laws beside them, each
 * written only where its largest difference from the tier's runs is the
 * smaller; a law whose fitted closures the continuum refuses (for the root
 * scene or any run) keeps the root's values, and every closure's source
 * says where its value came from and why.  The slab erosion is a mechanism
 * more than a number: where the continuum at the root's closures erodes
 * in some run and the tier erodes nothing in any, it is fitted off (before
 * the fines, so they are not asked to absorb eroded fines); otherwise
 * kept.  The fines closures are fitted on the continuum itself, from a
 * start where lambda and the damage are moved by the tier's own
 * -ln(1 - R)/L and loss / sigma_mean over the continuum's (the capture
 * law's drag cliff otherwise traps the fit); with fewer residuals (3 a
 * fines stage) than closures, the drag law's shape is held first, lambda
 * and the damage never.
 *
 * Use: fill `from`, `cont`, `root` and `root_path` (the first scene's root
 * base), `run` with the scenes (nfit fitted, then the hold-out when
 * `hold`) and `names`; calib_start; run every scene on `from` into its
 * `r`; calib_fit; calib_write the scene file; load it back and
 * calib_take its values; then calib_continuum and calib_compare judge the
 * agreement.  calib_fit allocates its work space and frees it (a failed
 * allocation leaves a law's closures kept, as a fit too few stages
 * determine would). */
#define CALIB_MAX_RUNS 16
#define CALIB_NCL 23

struct calib_closure {
	const char *sec, *key, *unit;
	size_t off;             /* in struct scene */
	double si;              /* SI per unit */
	int kind, law;          /* calib.c's CL_* and LAW_* */
};
extern const struct calib_closure calib_closures[CALIB_NCL];

/* One scene and its run on the tier fitted to. */
struct calib_run {
	struct scene s;
	const char *path;
	struct plan_stage r[SCENE_MAX_STAGES];
};

struct calib {
	const struct sim_tier_ops *from, *cont;
	struct scene root;              /* the root base of the first scene */
	char root_path[PATH_MAX];
	struct calib_run *run;          /* nfit fitted runs, then the hold-out */
	int nfit;
	bool hold;
	double val[CALIB_NCL];          /* the closures, as the root scene's values */
	bool fitted[CALIB_NCL];
	char src[CALIB_NCL][384];       /* where each value comes from */
	char names[512];                /* the fitted scenes' names, for the comments */
	double kd;                      /* k0 grows as d50^kd (0: the continuum's law) */
	bool kd_fitted;
	int emb_law, pack_law;          /* the laws written (SCENE_EMB_*, SCENE_PACK_*) */
	char emb_src[384], pack_src[384];       /* why each was chosen */
};

/* Closure i of scene s (SI), and v in closure i's unit ("12.5 MPa"). */
double calib_cl_get(const struct scene *s, size_t i);
void calib_fmt_val(size_t i, double v, char *buf, size_t n);
/* Whether closure i belongs to a law c writes. */
bool calib_cl_used(const struct calib *c, size_t i);
/* The root scene's closure i as it runs ("auto" hardness: the rock's). */
double calib_root_value(const struct calib *c, size_t i);
/* A path's last component, as the sources name scenes. */
const char *calib_base_name(const char *path);

/* The closures and laws from the root scene: where the fits start. */
void calib_start(struct calib *c);
/* Fit every law to the runs' stages (c->run[k].r), in the order above. */
void calib_fit(struct calib *c);
/* The scene file `out` (its name, for the header comment) into fp: the
 * root as base, every closure with its source as a comment.  0 or
 * FR_EIO. */
int calib_write(const struct calib *c, FILE *fp, const char *out);
/* The closures and laws as scene s (the written file, loaded) has them. */
void calib_take(struct calib *c, const struct scene *s);

/* The continuum tier on s0 with the closures val[]; r gets the stages.
 * FR_ERANGE when the scene refuses them, else plan_run's answer. */
int calib_continuum(const struct calib *c, const struct scene *s0, const double *val,
		    struct plan_stage *r);
/* The largest relative difference of c (the continuum's stages) from
 * t's, stage by stage: width, embedment (below 1 um as 1 um), clean
 * permeability, permeability and conductivity where the fluid flows, and
 * where fines arrived (fines: the tier transports them) the retained
 * share, the loss and the front (below 0.05 as 0.05).  Where it is into
 * what ("stage 2 width +1.20 %"), every quantity's largest in percent
 * into by. */
double calib_compare(const struct calib_run *t, const struct plan_stage *c, bool fines,
		     char *what, size_t n, char *by, size_t nby, int *qworst);

/* The quantities calib_compare judges, in its order; *qworst (may be
 * NULL) gets the one with the largest difference, CALIB_Q_NONE when
 * every difference is 0. */
enum { CALIB_Q_NONE = -1, CALIB_Q_WIDTH, CALIB_Q_EMBED, CALIB_Q_KCLEAN, CALIB_Q_K,
       CALIB_Q_COND, CALIB_Q_RET, CALIB_Q_LOSS, CALIB_Q_FRONT };

/* For a run t that misses: which closure the continuum lacks to follow
 * the tier in quantity q (CALIB_Q_*; the permeability of a run without
 * fines is the pack law's, not the damage's), with the evidence the runs give (the
 * tier's own lambda from its retained shares, -ln(1 - R)/L, and its loss
 * per retained kilogram, each as a range over every run with the scenes
 * at either end), into buf. */
void calib_lacks(const struct calib *c, const struct calib_run *t, int q, char *buf,
		 size_t n);

#endif
