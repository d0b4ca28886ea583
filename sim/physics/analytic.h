/* analytic.h -- the model's laws, and the `analytic` tier: the closed-form
 * steady state of the same model that cell.h integrates in time
 * (sim/PHYSICS.md §4).
 *
 * The laws (struct law and law_*) are the single statement of the
 * constitutive model; cell.c (continuum) and analytic.c (analytic) both call
 * them, so the two tiers can differ only in how they solve, never in what.
 *
 *   drag number     N_d = 3 pi mu v d_f / (F_grav + F_adh), v = u / phi
 *   entry           carry = N_d^2 / (1 + N_d^2); the rest stays in the inlet deposit
 *   capture         lambda_eff = lambda B(d_f/d_t) g(N_d),
 *                   g = (s + (1-s) h(N_d)) / (s + (1-s) h(N_ref)),
 *                   h = 1 / (1 + (N_d / N_c)^p)   (attachment fails above N_c;
 *                   s, the straining share, does not depend on the drag)
 *   bridging        B = 1 + gain / (1 + exp(-(d_f/d_t - 0.1) / 0.005))
 *   damage          beta_eff = beta (N_d / N_ref)^q, frozen into each
 *                   kilogram when it is captured
 *   embedment       [embedment] law = paper (the default):
 *                     d_eq = d_ref (s'/s_ref)^n (E/E_ref)^b (D_ref/D)^m
 *                   law = hertz-plastic: the face is elastic-perfectly-
 *                   plastic of hardness H (the dem tier's slab law,
 *                   dem.h).  A grain of radius R = D/2 pressed on it by F
 *                   is a Hertz contact, E* = 1 / ((1-nu^2)/E + (1-nu^2)/E_r),
 *                   until the mean contact pressure 4 E* / (3 pi) sqrt(dn/R)
 *                   reaches H, at the approach d_y = R (3 pi H / (4 E*))^2
 *                   and the force F_y = pi H R d_y; beyond it the contact
 *                   sits at H on a dent of depth p, F = pi H R (d_y + 2 p):
 *                     p(F) = max(0, F / (pi H R) - d_y) / 2.
 *                   With c contacts per D^2 of face, the mean contact
 *                   force is F = s' D^2 / c, so a contact of the mean
 *                   force yields at the onset stress
 *                     s_y = pi H c (3 pi H / (4 E*))^2 / 4
 *                   and dents by k_s (s' - s_y), k_s = D / (c pi H).
 *                   The contact forces spread uniformly over (1 -+ w) of
 *                   their mean; the dent is the mean over the dented
 *                   contacts (what the dem tier reports):
 *                     s' (1+w) <= s_y:  0 (no contact yields)
 *                     s' (1-w) >= s_y:  k_s (s' - s_y) (every one has)
 *                     between:          k_s (s' (1+w) - s_y) / 2
 *                   continuous at both ends; w = 0 is the single contact.
 *                   A compacted pack touches the face at more points:
 *                   c = c0 (1 + g eps_pack(s')), g = contact_growth.
 *                   No dent below s_y / (1+w): the paper's law, which
 *                   starts as s'^(2/3) at zero, has no onset.
 *   pack strain     [proppant] pack_law = paper (the default):
 *                     eps = s_e / E_pack, k = k0 exp(alpha s')
 *                   pack_law = hertz: the grains' Hertz contacts,
 *                     eps = eps_0 + c_h (s_e / E_g*)^n, E_g* = E / (2 (1-nu^2))
 *                   (Hertz: n = 2/3, and c_h = 1.5^(2/3) = 1.31 for a
 *                   column of equal spheres; eps_0 the pack's set at no
 *                   load, 0 by default), and the clean permeability by Kozeny-Carman
 *                   of the porosity the strain leaves,
 *                     k = k0 (phi/phi0)^3 ((1-phi0)/(1-phi))^2,
 *                     phi = 1 - (1 - phi0) / (1 - eps),
 *                   so d ln k / ds' (the paper's alpha) follows from the
 *                   grain modulus: at small strain
 *                     alpha = -(3 (1-phi0)/phi0 + 2) (2/3) c_h E_g*^(-2/3) s'^(-1/3);
 *                   s_e = (1 - f_p) s' + f_p max s' under either law.
 *   slab erosion    released = 2 L W m_er F(u), F = 1 - (u_c/u)^2 above u_c,
 *                   the largest F seen (eroded fines do not return)
 *
 * The analytic tier, per stage of the schedule, takes the mechanics at the
 * end of the hold (embedment relaxed exactly: d = d_eq - (d_eq - d0)
 * exp(-hold/tau)) and the fines after they have all passed: integrating the
 * transport over the whole stage (c = 0 before and after), the flux
 * integral F(x) = A u int c dt obeys
 *     dF/dx = A q_er - A (sigma_m - S0(x)) (1 - exp(-lambda_eff F / (A sigma_m)))
 * with the Langmuir blocking of the continuum, and the retained fines are
 * S = sigma_m - (sigma_m - S0) exp(-lambda_eff F / (A sigma_m)).  Within a
 * finite volume (S0 and q_er constant) that ODE has a closed form (a
 * logistic equation in exp(-kappa F)), evaluated in analytic.c without
 * overflow.  Exact when lambda_eff, u and the width are constant over the
 * stage's injection: the analytic tier takes them at the settled width.
 *
 * Ownership: analytic_new copies the scene; analytic_free accepts NULL. */
#ifndef FR_ANALYTIC_H
#define FR_ANALYTIC_H

#include <stddef.h>
#include "scene.h"
#include "cell.h"

struct law {
	double f_grav;    /* N, submerged weight of one grain */
	double f_adh;     /* N, adhesion of one grain */
	double bridge;    /* -, B */
	double n_ref;     /* -, N_d at 1 mPa.s, 200 mL/min, w0, phi0 */
	double g_ref;     /* -, s + (1-s) h(N_ref) */
	double r_cake;    /* m/kg, specific resistance of the inlet deposit */
};

void   law_init(struct law *l, const struct scene *s);
double law_drag(const struct law *l, const struct scene *s, double mu, double v);
double law_carry(double nd);
double law_lambda(const struct law *l, const struct scene *s, double nd);
double law_beta(const struct law *l, const struct scene *s, double nd);
/* d_eq at the largest effective stress sp (Pa), by the scene's law. */
double law_embedment(const struct scene *s, double sp);
/* The hertz-plastic law's pieces: H (Pa: [embedment] hardness, or auto
 * the dem tier's [rock] hardness x ucs), E* of a grain on the face, the
 * onset s_y of a contact of the mean force (Pa) and k_s (m/Pa). */
double law_hardness(const struct scene *s);
double law_face_modulus(const struct scene *s);
double law_embedment_onset(const struct scene *s);
double law_embedment_slope(const struct scene *s);
/* The same with the face's contacts at pack strain eps ([embedment]
 * contact_growth; the two above are at eps = 0). */
double law_embedment_onset_at(const struct scene *s, double eps);
double law_embedment_slope_at(const struct scene *s, double eps);
/* Pack strain at s_e = (1 - f_p) s' + f_p max s' (Pa), by [proppant]
 * pack_law; the clean permeability at s' with that strain. */
double law_pack_strain(const struct scene *s, double s_e);
double law_k_clean(const struct scene *s, double sp, double eps);
/* kg released from both faces at superficial velocity u (all of the cell). */
double law_erosion(const struct scene *s, double u);

struct analytic;

int  analytic_new(struct analytic **out, const struct scene *s, char *err,
		  size_t errlen);
void analytic_free(struct analytic *a);
/* The steady state at the end of one stage; FR_EINVAL for a bad stage. */
int  analytic_stage(struct analytic *a, const struct scene_stage *st);
/* The same for a stage of dt seconds at a load held constant, the fines
 * arriving at load->c_in throughout (the virtual rig's step).  Steps
 * compose: the embedment relaxation, the erosion release and the Langmuir
 * blocking of successive steps multiply to those of their sum, so n steps
 * of a constant load give one stage of n dt, up to the width and drag
 * being taken at the end of each step rather than of the whole.
 * FR_EINVAL for dt <= 0 or a non-finite or negative load. */
int  analytic_step(struct analytic *a, const struct cell_load *ld, double dt);
/* Why the last stage or step was refused: FR_ERANGE with "out of range:
 * width = ..." for a load that crushes the pack to zero width (the state
 * as it was).  "" when nothing was refused. */
const char *analytic_why(const struct analytic *a);
void analytic_observe(const struct analytic *a, struct cell_obs *o);
size_t analytic_profile(const struct analytic *a, double *x, double *sigma,
			size_t n);

#endif
