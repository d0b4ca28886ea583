/* cfd.h -- the volume-averaged fluid on a grid of cells over a frozen pack.
 *
 * What it solves.  The steady, low-Reynolds limit of the volume-averaged
 * (locally averaged) fluid equations: continuity div(U) = 0 of the
 * superficial velocity U = alpha u_f, and momentum reduced to a drag law
 * -grad p = R(alpha, d, |U|) U, where R (Pa s / m2) is the closure's
 * resistivity: the momentum exchange with the grains M_fs = -beta u_f
 * written per unit fluid volume, R = beta / alpha^2.  In the Darcy limit
 * R = mu / k, so each cell has a permeability k = mu / R(alpha, d, 0).
 * With `forchheimer` set, R depends on the cell's |U| and the solve is a
 * Picard iteration (the Ergun quadratic term, or the Wen-Yu / Di Felice
 * Reynolds dependence).  p is the piezometric pressure (gravity folded in);
 * for a horizontal cell the port pressure difference is the same either way.
 *
 * Brinkman.  With `brinkman` set the momentum keeps the viscous term,
 * -grad p = R U - mu_e lap U (Darcy-Brinkman; mu_e = mu_eff, 0: mu, which
 * is Brinkman's own choice), solved on a staggered grid of face velocities
 * with no-slip walls (cfd_brink.c says how).  That is what an open region
 * needs: with its wall correction a slot of any number of cells across
 * (one included) gets the plane Poiseuille conductivity w^3 / 12 exactly,
 * and so does a gap between a wall and a tight pack (k / h^2 < 0.1; the
 * slip at the pack's surface, a relative 3 sqrt(k) / gap, is not
 * resolved: 2.5% for a 1 mm gap over 0.25 mm grains); a rectangular duct
 * converges at second order (0.9% at 8 cells across), and a boundary
 * layer resolved by a few cells per sqrt(k mu_e / mu) follows the
 * analytic solution at second order.  Where k / h^2 is small (a packed
 * cell: 7e-5 for 0.25 mm grains in cells of 1 mm) the term changes Q by
 * about k / h^2 and the result is Darcy's to well under 1e-3; the true
 * wall layer there, a relative 2 sqrt(k) / W of the flow (0.4% across a
 * 4 mm pack of 0.25 mm grains), is thinner than a cell and is NOT
 * resolved, in either mode.  Without `brinkman`
 * (the Darcy mode) the term is dropped and a cell's permeability is
 * capped at h^2 / 12, the slot as wide as the cell's smallest side: exact
 * for one open cell between walls, too low by N^2 for an open run of N
 * cells; the planner (cfd_plan) asks for the Brinkman mode where some
 * cell's k / h^2 exceeds CFD_BRINKMAN_WEIGHT.
 *
 * Grid.  nx * ny * nz equal cells over the box lo..hi (m).  The flow axis
 * is x: the inlet port is the face x = lo[0] at pressure p_in, the outlet
 * the face x = hi[0] at p_out.  Across the flow, an axis flagged periodic
 * is periodic for the fluid too; otherwise its two faces are walls (no
 * flux).  y is the extent W across the flow in the fracture plane and z
 * the pack width between the slabs, so that the conductivity
 * kw = mu Q L / (W dP) (m3) uses L = hi[0] - lo[0], W = hi[1] - lo[1]
 * and the permeability is k = kw / (hi[2] - lo[2]).  Cell index
 * c = i + nx (j + ny k).
 *
 * Discretisation.  Cell-centred finite volumes; the flux through a face is
 * F = T (p_a - p_b) with T = area / (h (R_a + R_b) / 2): the harmonic mean
 * of the two cell permeabilities, exact for layers in series; a port face
 * uses the half cell.  Every face flux is added to one cell and taken from
 * the other, so fluid mass is conserved to round-off over the domain and
 * to the linear solver's residual in each cell.  The pressure system is
 * symmetric positive definite and is solved by conjugate gradients,
 * preconditioned by an aggregation multigrid V-cycle (default) or by one
 * symmetric Gauss-Seidel sweep, to a relative residual |b - A p| / |b|
 * below cg_tol (default 1e-10).
 *
 * Fluid fraction.  Two methods, both conservative (the solid volume of
 * each sphere inside the box is handed out to cells exactly or in equal
 * shares): CFD_FRAC_POINTS is the point count of the paper's eq. 5 with
 * n_points sample points per sphere, a deterministic quasi-random
 * (Roberts R3) set mapped uniformly into the ball, each point carrying
 * V / n_points to the cell it falls in; CFD_FRAC_OVERLAP is the divided
 * (smoothed) volume: the exact sphere-cell intersection, by the exact
 * disc-rectangle area integrated across x with Gauss-Legendre between the
 * breakpoints of that area (relative error below 1e-9).  Periodic axes
 * wrap; the parts of spheres outside a non-periodic face are dropped.
 * With `smooth` set, cfd_update_porosity then filters the field to that
 * total width (standard deviation, m) whatever the grid: the cell average
 * is itself a box filter of variance h^2 / 12, and a conservative
 * diffusion adds a Gaussian of the rest (cfd.c).  The plain cell average
 * makes the averaging width the cell, so refining the grid changes what
 * is averaged: through a random pack the pressure drop converges from 6 to
 * 3 grain diameters (observed order about 1.3) and drifts again at 2
 * (0.6%), where cells see the pack's own heterogeneity; filtered to 2
 * grain diameters it is the same within 0.1% on cells of 6, 4, 3 and 2
 * (tests/sim/test_cfd_pack.c).  alpha is clamped to [CFD_ALPHA_MIN, 1].
 * The grain size of a cell is the Sauter mean of the solid in it (volume
 * over volume / d; the filter keeps it so); a cell without solid takes the
 * pack's Sauter mean.
 *
 * Re-solve.  cfd_update_porosity / cfd_set_fraction recompute the cell
 * resistivities and return 1 when some cell's Darcy permeability differs
 * from the one of the last solve by more than resolve_tol (relative), 0
 * when the last solution still stands.  cfd_solve always solves.  In the
 * Brinkman mode the permeability compared is uncapped (a fluid-only cell
 * has a huge finite one, mu over a floor on R), so open cells never ask
 * for a re-solve by themselves.
 *
 * Regime.  Each solve reports the largest pore Reynolds number rho d |U|
 * / mu (a planner skips the Forchheimer terms and turbulence only where it
 * is far below 1; at 200 mL/min of 1 mPa s brine through 0.25 mm grains
 * in the paper's channel it is about 4) and the largest k / h^2 among the
 * cells below the slot permeability h^2 / 12, the weight of the Brinkman
 * term on the cell scale (about 5e-5 in a packed cell of 2.5 grains), and
 * how many cells are above it (open: capped in the Darcy mode, carried by
 * the Brinkman term in the other).
 *
 * Regime planner.  cfd_plan decides, from the grain size, the bulk and the
 * most open cell's fluid fraction, the flow, the fluid and the cell size,
 * which equations the flow needs, and says why in one line (--explain):
 *   - the pore Reynolds number Re = rho d U / mu with U = Q / (w height),
 *     the superficial speed (about 4 at 200 mL/min of 1 mPa s brine
 *     through 0.25 mm grains in a 4 mm x 5 cm section).  Ergun's inertial
 *     share of the drag is x / (1 + x), x = 1.75 Re / (150 (1 - alpha)):
 *     7.5% there.  Below CFD_RE_DARCY (0.1: share under 0.2%) the steady
 *     Darcy(-Brinkman) limit is solved directly; up to CFD_RE_UNSTEADY
 *     (150, where Dybbs & Edwards (1984) see pore flow turn unsteady,
 *     turbulent from about 300) the steady Darcy-Forchheimer problem is
 *     solved (forchheimer = 1, a Picard loop); above it the same problem
 *     is solved for the cells' mean flow (CFD_REGIME_TURBULENT): Ergun's
 *     inertial term is Burke-Plummer's law of turbulent flow through a
 *     bed, so the mean drag holds there; the pores' turbulence itself
 *     (k-epsilon) is not built, and the reason says so.  (It was refused
 *     before, though the rig's pump reaches pore Re over 1000.)
 *   - the channel Re of the paper's eqs. 7-8 (U = Q / (w H) over the length
 *     w H / (2 (w + H))), about 30 in the lab cell, is reported but does
 *     not decide: inside a pack the pores, not the channel, set the
 *     scale, and the paper's "weak turbulence" at 200 mL/min is pore Re 4,
 *     steady inertial flow.
 *   - the Brinkman weight k / h^2 of the most open cell (k the closure's
 *     Darcy limit): above CFD_BRINKMAN_WEIGHT (1e-3) the Brinkman term is
 *     solved (brinkman = 1), below it it changes Q by about k / h^2 and is
 *     dropped (the Darcy mode; its h^2 / 12 cap then never binds).
 *
 * Memory.  cfd_new allocates every buffer, the multigrid levels and the
 * Brinkman mode's face arrays included;
 * nothing after it allocates (set_fraction, update_porosity, solve and
 * solve_flow work in those buffers).
 * The handle is owned by the caller and freed by cfd_free (NULL accepted).
 * The arrays behind cfd_alpha / cfd_pressure / cfd_perm belong to the
 * handle, length cfd_ncells.  No global state.  Errors: 0 or a negative
 * fr_err code, with a one-line message in err (may be NULL). */
#ifndef FR_CFD_H
#define FR_CFD_H

#include <stddef.h>

#define CFD_ALPHA_MIN 0.02

/* A frozen pack as flat arrays, caller-owned: n spheres, centres and
 * radii in m, the box and which of its axes are periodic. */
struct cfd_pack {
	size_t        n;
	const double *x, *y, *z, *r;
	double        lo[3], hi[3];
	int           periodic[3];
};

enum cfd_frac {
	CFD_FRAC_POINTS  = 0,   /* eq. 5, n_points per sphere */
	CFD_FRAC_OVERLAP = 1,   /* exact sphere-cell overlap ("divided") */
};

/* Drag closures, with R the resistivity of -grad p = R U (see above).
 * alpha_s = 1 - alpha, Re = rho d |U| / mu.
 * CFD_DRAG_ERGUN_WENYU (Gidaspow 1994): alpha < 0.8 Ergun,
 *     R = 150 mu alpha_s^2 / (alpha^3 d^2) + 1.75 rho alpha_s |U| / (alpha^3 d);
 *     alpha >= 0.8 Wen & Yu, beta = 0.75 Cd rho alpha alpha_s |u_f|
 *     alpha^-2.65 / d with Cd = 24 / Re (1 + 0.15 Re^0.687) (Re < 1000,
 *     else 0.44), which is R = 18 mu alpha_s alpha^-4.65 (1 + 0.15
 *     Re^0.687) / d^2.
 * CFD_DRAG_CARMAN: the same with the Carman-Kozeny constant 180 and
 *     Macdonald et al.'s (1979) 1.8, whose Darcy limit is Kozeny-Carman,
 *     k = alpha^3 d^2 / (180 alpha_s^2).
 * CFD_DRAG_DIFELICE (Di Felice 1994): R = 0.75 alpha_s alpha^(-1-chi)
 *     mu (0.63 sqrt(Re) + 4.8)^2 / d^2, chi = 3.7 - 0.65 exp(-(1.5 -
 *     log10 Re)^2 / 2).
 *
 * Which closure for the pack.  CFD_DRAG_CARMAN.  The fines-free pack's
 * permeability is the quantity the tier is judged on (k0 from the pack
 * itself), and Kozeny-Carman's 180 is the low-Re constant for random
 * packs of near-spherical grains; Ergun's 150 came from fits over crushed,
 * angular materials and higher Re, and puts k 20% above Kozeny-Carman
 * (+17.5% measured through the generated pack, where the Carman closure
 * is -2.1%: test_cfd_pack.c).  Macdonald et al.'s 1.8 for the inertial
 * term is within 3% of Ergun's 1.75, and at the paper's pore Re of about
 * 4 inertia is 8% of the drag, so the choice of the viscous constant is
 * what matters there.  Ergun-Wen-Yu stays the enum's default (0) for
 * the callers that have it; Di Felice (+43% on k here) is for dilute
 * suspensions, not packs. */
enum cfd_drag {
	CFD_DRAG_ERGUN_WENYU = 0,
	CFD_DRAG_CARMAN      = 1,
	CFD_DRAG_DIFELICE    = 2,
};

enum cfd_precond {
	CFD_PRECOND_MG  = 0,   /* aggregation multigrid V-cycle (cfd_mg.c) */
	CFD_PRECOND_SGS = 1,   /* one symmetric Gauss-Seidel sweep */
};

struct cfd_params {
	int           n[3];         /* cells along x, y, z; each >= 1 */
	double        lo[3], hi[3]; /* box, m */
	int           periodic[3];  /* x periodicity only affects the fraction */
	enum cfd_frac frac;
	int           n_points;     /* samples per sphere (POINTS); 0: 64 */
	enum cfd_drag drag;
	double        mu;           /* Pa s, > 0 */
	double        rho;          /* kg/m3, > 0 */
	double        p_in, p_out;  /* Pa at the inlet and outlet ports */
	int           forchheimer;  /* 1: R depends on |U| (Picard) */
	int           brinkman;     /* 1: solve Darcy-Brinkman (no cap) */
	double        mu_eff;       /* Brinkman viscosity, Pa s; 0: mu */
	double        cg_tol;       /* relative residual; 0: 1e-10 */
	enum cfd_precond precond;   /* of the conjugate gradients */
	int           cg_maxit;     /* 0: 10 * cells + 100 */
	double        resolve_tol;  /* relative change of k; 0: 0.01 */
	double        smooth;       /* m: the fraction's total filter width
				     * (std dev) in cfd_update_porosity;
				     * 0: the cell average alone */
	double        min_cell_d;   /* smallest cell side in grain diameters,
				     * checked by cfd_update_porosity; 0: 2 */
};

struct cfd_result {
	double      q;          /* m3/s through the ports (mean of in and out) */
	double      q_in, q_out;
	double      dp;         /* p_in - p_out, Pa */
	double      kw;         /* mu Q L / (W dP), m3 */
	double      k;          /* kw / width, m2 */
	double      alpha_mean; /* volume mean of the fluid fraction */
	double      div_max;    /* max over cells of |net outflow| / q */
	double      cg_resid;   /* relative residual reached (last solve) */
	int         cg_iters;   /* total over Picard iterations */
	int         picard_iters;
	double      re_max;     /* largest pore Reynolds number rho d |U| / mu */
	double      brinkman_max; /* largest k / h^2 of a cell below h^2 / 12:
				 * the weight of the Brinkman term against
				 * the drag on the cell scale */
	size_t      n_capped;   /* cells whose k reaches h^2 / 12 (capped
				 * there in the Darcy mode) */
	const char *drag;       /* the closure's name */
};

struct cfd;

#define CFD_RE_DARCY        0.1    /* pore Re below which inertia is dropped */
#define CFD_RE_UNSTEADY     150.0  /* pore Re above which the pores' flow is unsteady */
#define CFD_BRINKMAN_WEIGHT 1e-3   /* k / h^2 above which Brinkman is solved */

enum cfd_regime {
	CFD_REGIME_DARCY_BRINKMAN = 0,  /* steady, no inertia */
	CFD_REGIME_FORCHHEIMER    = 1,  /* steady, with the inertial drag */
	CFD_REGIME_TURBULENT      = 2,  /* unsteady pores: the mean flow with
					 * Ergun's drag (k-epsilon not built) */
};

struct cfd_plan_in {
	double        d;          /* grain (Sauter) diameter, m */
	double        alpha;      /* bulk fluid fraction, (0, 1) */
	double        alpha_max;  /* most open cell's; 0: alpha */
	double        q;          /* flow rate, m3/s */
	double        w, height;  /* pack width between the slabs and its
				   * extent across the flow, m */
	double        mu, rho;    /* Pa s, kg/m3 */
	double        h;          /* smallest cell side, m */
	enum cfd_drag drag;       /* for k of the most open cell */
};

struct cfd_plan {
	enum cfd_regime regime;
	int    forchheimer, brinkman;   /* what to set in cfd_params */
	double re_pore, re_channel;     /* rho d U / mu; the paper's eq. 7 */
	double inertia;                 /* Ergun's inertial share of the drag */
	double weight;                  /* k / h^2 of the most open cell */
	char   reason[320];             /* one line, for --explain */
};

/* Fill out (reason included) and return 0 for every flow; FR_EINVAL on
 * bad input (nothing meaningful in out).  Pure function. */
int cfd_plan(const struct cfd_plan_in *in, struct cfd_plan *out, char *err, size_t errlen);

/* The closure's name as printed, e.g. "ergun-wen-yu (Gidaspow 1994)". */
const char *cfd_drag_name(enum cfd_drag drag);

/* R (Pa s / m2) for fluid fraction alpha (0, 1], grain size d (m) and
 * superficial speed u (m/s); 0 at alpha = 1.  Pure function. */
double cfd_drag_resistivity(enum cfd_drag drag, double alpha, double d,
			    double mu, double rho, double u);

/* A pack fouled by deposited fines, for the Carman closure: Kozeny-Carman
 * on the specific surface of the solid mixture (Carman, Trans. Inst. Chem.
 * Eng. 15, 150, 1937; Flow of Gases through Porous Media, 1956),
 *     k = alpha_f^3 / (5 S_v^2),   S_v = 6 (1 - alpha) / d + 6 phi / d_f,
 * S_v the solid surface per bed volume: the grains' (clean fraction alpha,
 * Sauter diameter d) and the deposited fines' (volume share phi = dep /
 * vc, diameter d_f), at the fouled fraction alpha_f = alpha - phi (not
 * below CFD_ALPHA_MIN).  With 5 as Carman's constant it is the closure's
 * own alpha^3 d^2 / (180 (1 - alpha)^2) for the grains alone.  The law is
 * handed to the closure as the solid's Sauter diameter, the mixture's
 * d_mix = 6 (1 - alpha_f) / S_v (the usual way to put Kozeny-Carman on a
 * bimodal or fines-laden pack), so the Carman closure at (alpha_f, d_mix)
 * is the law above in its viscous term and Ergun's inertial term on the
 * same S_v (for alpha_f below 0.8, where the closure is Carman-Ergun).
 * For each of n cells: alpha_f from alpha and dep (m3 of fines solid per
 * cell of volume vc), d_mix from d (NULL: d0 everywhere); a cell without
 * deposit (dep <= 0) keeps alpha and d bit for bit.  Pure function;
 * alpha_f and d_mix may not alias the inputs. */
void cfd_fouled(size_t n, const double *alpha, const double *d, double d0,
		const double *dep, double vc, double d_f, double *alpha_f, double *d_mix);

/* The k factor of a cell whose throats are all shut, on the Carman closure
 * at (alpha, d) (the fouled fraction and the mixture's Sauter diameter,
 * cfd_fouled): the flow goes on through a cake of spheres d_f at porosity
 * phi_cake, by the same Kozeny-Carman, (d_f / d)^2 phi_cake^3 / (1 -
 * phi_cake)^2 over alpha^3 / (1 - alpha)^2; within [k_min, 1] (1: the
 * mixture is already tighter than the cake; k_min at alpha >= 1).  Pure
 * function. */
double cfd_cake_factor(double alpha, double d, double d_f, double phi_cake, double k_min);

/* The k factor of a cell with shut throats (pore blocking), on the
 * mixture's closure at (alpha, d) (cfd_fouled of all the cell's fines),
 * with (alpha_c, d_c) cfd_fouled of the coating fines alone (the deposit
 * less the plugs) and b the shut throats' effective-medium block in [0,
 * 1]:
 *     kf = min(1, max(k_cake, k_coat (1 - b)) / k_mix),
 * k_cake the cake's (cfd_cake_factor) times k_mix, k_coat and k_mix
 * Kozeny-Carman at (alpha_c, d_c) and (alpha, d), not below k_min.  Each
 * fine is counted once: a plug is in 1 - b, not in the surface.  A cell
 * without plugs (alpha_c == alpha, d_c == d) takes 1 - b exactly (above
 * the cake's); b = 1 gives the cake's factor; a full cell, whose mixture is
 * tighter than the cake, 1 (its mixture's k).  Pure function. */
double cfd_blocked_factor(double alpha, double d, double alpha_c, double d_c, double b,
			  double d_f, double phi_cake, double k_min);

/* The fraction of a pack on an n[0] x n[1] x n[2] grid over the pack's
 * box, into alpha (length n0 n1 n2) and, if dcell is not NULL, each cell's
 * Sauter grain size (m).  n_points only for CFD_FRAC_POINTS (>= 1).
 * Allocates nothing; usable without a handle (any cell size). */
int cfd_fraction(const struct cfd_pack *pk, const int n[3], enum cfd_frac m,
		 int n_points, double *alpha, double *dcell,
		 char *err, size_t errlen);

/* The same fraction filtered by a Gaussian of standard deviation width
 * (m) and sampled at the cell centres: the pack's solid indicator
 * convolved with the Gaussian (each sphere's share in closed form), a
 * field fixed by the pack and the width alone, which a finer grid only
 * samples more finely (the averaging volume no longer shrinks with the
 * cell, so a closure fitted on volumes of several grains stays in its
 * range on cells narrower than a grain).  Periodic axes wrap; at a wall
 * the filter reflects (mirror images), so no solid leaves through it.
 * dcell as cfd_fraction's.  Allocates nothing. */
int cfd_fraction_gauss(const struct cfd_pack *pk, const int n[3], double width,
		       double *alpha, double *dcell, char *err, size_t errlen);

/* Volume of the intersection of a sphere (centre c, radius r) with the box
 * [b0, b1] (m3).  Pure function. */
double cfd_sphere_box(const double c[3], double r, const double b0[3],
		      const double b1[3]);

struct cfd *cfd_new(const struct cfd_params *p, char *err, size_t errlen);
void        cfd_free(struct cfd *c);

size_t cfd_ncells(const struct cfd *c);

/* New fluid fraction from a pack whose box must be the grid's; refuses
 * cells narrower than min_cell_d grain (Sauter) diameters.  Returns 1 if a
 * re-solve is due, 0 if not, < 0 on error (then nothing changed). */
int cfd_update_porosity(struct cfd *c, const struct cfd_pack *pk,
			char *err, size_t errlen);

/* The same from a given field: alpha per cell in (0, 1], d per cell (m;
 * NULL: d0 everywhere).  For tests and for deposits computed elsewhere. */
int cfd_set_fraction(struct cfd *c, const double *alpha, const double *d,
		     double d0, char *err, size_t errlen);

/* The same with a permeability factor per cell, kf in (0, 1] (NULL: 1):
 * the cell's resistivity is the closure's over kf, so its Darcy k is the
 * closure's times kf (before the slot cap or the Brinkman floor).  It is
 * how a change of the pore network that the fraction does not see
 * reaches the flow: throats shut by fines (fines.h, "Pore blocking") cut
 * k far more than their volume does.  The re-solve rule is the same
 * (1 when some cell's k moved past resolve_tol); cfd_set_fraction and
 * cfd_update_porosity put every factor back to 1. */
int cfd_set_fraction_k(struct cfd *c, const double *alpha, const double *d,
		       double d0, const double *kf, char *err, size_t errlen);

/* Solve for the pressure with the current fraction and port pressures;
 * fills out.  On error the last solution is kept in p but not trusted as
 * a warm start. */
int cfd_solve(struct cfd *c, struct cfd_result *out, char *err, size_t errlen);

/* New port pressures (Pa, different), for the next solve. */
int cfd_set_ports(struct cfd *c, double p_in, double p_out, char *err, size_t errlen);

/* Solve for a given flow rate q (m3/s, > 0) with p_out kept: the inlet
 * pressure is found by secant steps on dP (one step in the Darcy limit,
 * where Q is linear in dP) to |Q / q - 1| < 1e-9.  Leaves p_in there. */
int cfd_solve_flow(struct cfd *c, double q, struct cfd_result *out,
		   char *err, size_t errlen);

/* The fluid's velocity, from the face fluxes of the last successful solve
 * (port pressures of that solve, whatever cfd_set_ports / set_fraction
 * did since).  Both return FR_EINVAL, writing nothing, before the first
 * solve or after a failed one.
 *
 * cfd_flux: f (length 6 cfd_ncells) gets each cell's outward flux (m3/s)
 * through its faces in the order -x, +x, -y, +y, -z, +z; 0 at a wall, the
 * port flux on the inlet (-x of the first column) and outlet (+x of the
 * last) faces.  A face shared by two cells carries the same number with
 * opposite signs, and each cell's six add up to its imbalance, the linear
 * solver's residual (cfd_result.div_max).
 *
 * cfd_velocity: u (length 3 cfd_ncells, u[3c + a]) gets each cell's
 * superficial velocity U = alpha u_f (m/s) along x, y, z: on each axis the
 * mean of the flux in through the cell's - face and out through its +
 * face, over that face's area.  It is flux-consistent: summed over a
 * column of cells along x, U_x times the cell's area and length is the
 * integral of the face fluxes, and in a uniform channel U_x = Q / A in
 * every cell.  Interstitial velocity is U / alpha. */
int cfd_flux(const struct cfd *c, double *f);
int cfd_velocity(const struct cfd *c, double *u);

const double *cfd_alpha(const struct cfd *c);     /* fluid fraction */
const double *cfd_pressure(const struct cfd *c);  /* Pa, last solve */
/* Darcy k per cell, m2: mu / R at U = 0, capped at h^2 / 12 in the Darcy
 * mode; uncapped in the Brinkman mode (a fluid-only cell: mu over the
 * floor on R, a million times the box's widest span squared). */
const double *cfd_perm(const struct cfd *c);

#endif
