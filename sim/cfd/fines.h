/* fines.h -- fines as Lagrangian parcels through a frozen grain pack.
 *
 * What a parcel is.  Many fines of one diameter d_f and density rho_f,
 * m_parcel kg of them, moving as one point: the fine at the parcel's
 * centre.  The parcel count is the resolution: every book is an integer
 * count of parcels, so mass = count * m_parcel exactly, and the answer
 * converges as m_parcel falls.
 *
 * Inputs, plain data.  The grid of the fluid (n[3], lo..hi, periodic[3],
 * cell c = i + nx (j + ny k), the same as cfd.h); the frozen pack as a
 * struct cfd_pack (copied: the caller's arrays may go after fines_new /
 * fines_set_pack); per cell the superficial velocity U (m/s, interleaved
 * U[3 c + a]) and the fluid fraction alpha, handed in by fines_set_flow
 * (the caller computes them from its solved pressure).  A parcel sees the
 * interstitial velocity u = U / alpha of the cell it is in, constant over
 * the cell.  Before the first fines_set_flow the fluid is at rest, alpha 1.
 *
 * Forces.  Drag m (u - v) f(Re) / tau with tau = rho_f d_f^2 / (18 mu),
 * Re = rho |u - v| d_f / mu and f = 1 (Stokes) for Re <= 0.1, the
 * Schiller-Naumann f = 1 + 0.15 Re^0.687 above (fines_drag_factor); gravity
 * and buoyancy together as m g (1 - rho / rho_f).  The pressure-gradient
 * and added-mass forces are left out: for a fine of d_f in a pack of
 * permeability k the first is d_f^2 / (18 k) of the drag (a few per cent at
 * 10 um and 100 D), the second vanishes in steady flow.  Adhesion acts only
 * at a contact (below).  The drag is integrated exactly over each sub-step
 * with f frozen at its start: v relaxes as v_inf + (v0 - v_inf) e^(-t/tau_f)
 * toward v_inf = u + tau_f g', tau_f = tau / f, and x is the exact integral
 * of that, so any step is stable and a step of 100 tau lands on the
 * terminal velocity; the terminal speed with the Reynolds-dependent f is
 * the fixed point of the successive steps (a contraction: d ln f / d ln Re
 * < 0.69).  Sub-steps bound the displacement to max_move, the geometric
 * resolution (not the relaxation time).
 *
 * Contact with the pack.  The grains (radius r_g) are binned once per pack
 * in cubic bins of side at least 2 r_max + d_f + max_move, so the 27 bins
 * around a sub-step's start hold every grain its segment can touch; the
 * segment is tested against those grains' contact spheres (radius r_g +
 * d_f / 2, periodic images where the pack is periodic).  The first hit is a
 * contact.  A parcel that is not captured slides: the rest of its
 * displacement is turned into the tangent plane at the contact, keeping
 * its length (a random tangent when it hit head on), and its inward
 * velocity is dropped; up to 4 contacts per sub-step, then it waits at the
 * last one.  A parcel sliding round one grain gets one capture chance from
 * it, not one per sub-step (it remembers the last grain).
 *
 * Local throat.  At a contact at point P of grain g (outward normal n) the
 * throat d_t is the constriction of the pore face the fine is entering:
 * the face of g and the two grains whose surfaces are nearest P (from the
 * 27 bins around P).  When that triangle of centres is acute, d_t is the
 * diameter of the circle at its circumcentre clear of the three surfaces
 * (exact for equal grains, a little small for unequal ones); when it is
 * obtuse, or only one neighbour is near, the constriction is the gap of
 * its longest edge, d_t = that gap; capped at one bin side (open pore).
 * It is a property of the pack at that point, not a global factor: in the
 * dense random test pack it runs from 0.08 (10 %) through 0.18 (median) to
 * 0.35 (90 %) grain diameters.  fines_throat returns it for any grain and
 * direction.
 *
 * Capture (enum fines_mech), decided at each new contact, in this order:
 *   STRAIN  d_f >= d_t (the fine does not fit the local throat), or the
 *           parcel is pinned in the wedge of two grains whose surfaces are
 *           closer than d_f (its slide goes from one to the other and back
 *           within one sub-step: straining at grain junctions, which
 *           retains fines far below the throat size), or it is trapped: its
 *           sub-steps ended blocked (all 4 contacts used) 8 times in a row.
 *           With straining off, a trapped parcel instead passes through the
 *           grains for one sub-step, so that no parcel waits for ever;
 *   BRIDGE  d_f / d_t > bridge_ratio (0.1), with probability p_bridge;
 *   ATTACH  adhesion beats the drag at the contact, F_adh > wall_factor
 *           3 pi mu d_f f(Re) |u|, and |u| < u_detach (a fine released by
 *           the flow does not stick again at the next grain while the flow
 *           stays above the critical velocity).  F_adh is f_adh if given,
 *           else the Hamaker sphere-plate force A d_f / (12 z0^2);
 *   LAMBDA  the constant-lambda limit, instead of the three above when
 *           capture = FINES_CAP_LAMBDA: each parcel draws an exponential
 *           free path of mean 1 / lambda at injection and is captured
 *           exactly where its path length uses it up (Herzig's
 *           c = c0 exp(-lambda x) along a straight path), whatever the
 *           step.
 * Detachment: fines_set_flow releases every ATTACHed parcel whose cell's
 * |u| exceeds u_detach (> 0; 0 never); strained and bridged fines stay.
 * A retained parcel keeps where it stopped (x, its cell, the grain, the
 * local throat, the time) and why (mech).
 *
 * Boundaries.  x is the flow axis: a parcel past hi[0] is out through the
 * outlet, one back past lo[0] out through the inlet.  Across the flow an
 * axis flagged periodic wraps, otherwise its faces are walls that reflect
 * the parcel.
 *
 * Two-way coupling.  fines_deposit gives per cell the solid volume of the
 * retained fines (m3: retained count * m_parcel / rho_f), so the caller can
 * lower that cell's fluid fraction (cfd_set_fraction) and re-solve.
 *
 * Work.  fines_step moves only the suspended parcels (an index list): with
 * none suspended it does nothing.  books.moves counts parcel sub-steps.
 *
 * Memory and determinism.  fines_new allocates everything: the parcel
 * slots (capacity, suspended + retained at once; a parcel out of the box
 * frees its slot), the bins, the flow copy.  fines_set_pack re-bins and
 * allocates (outside the hot loop); fines_set_flow, fines_inject,
 * fines_add and fines_step allocate nothing.  One seeded random stream
 * (splitmix64) per handle, used in parcel order: the same seed and calls
 * give the same parcels, bit for bit.  No global state.  Errors: 0 (or a
 * count) or a negative fr_err code, with a one-line message in err (may be
 * NULL). */
#ifndef FR_FINES_H
#define FR_FINES_H

#include <stddef.h>
#include <stdint.h>
#include "cfd.h"

enum fines_state {
	FINES_FREE      = 0,   /* an unused slot */
	FINES_SUSPENDED = 1,
	FINES_RETAINED  = 2,
};

enum fines_mech {
	FINES_NONE   = 0,
	FINES_STRAIN = 1,
	FINES_BRIDGE = 2,
	FINES_ATTACH = 3,
	FINES_LAMBDA = 4,
	FINES_NMECH  = 5,
};

/* Which capture laws run (a bit set); 0 means FINES_CAP_PHYSICAL. */
enum fines_capture {
	FINES_CAP_STRAIN   = 1,
	FINES_CAP_BRIDGE   = 2,
	FINES_CAP_ATTACH   = 4,
	FINES_CAP_PHYSICAL = 7,
	FINES_CAP_LAMBDA   = 8,   /* alone: the constant-lambda limit */
};

struct fines_params {
	int      n[3];            /* cells, as the fluid grid; each >= 1 */
	double   lo[3], hi[3];    /* box, m; x is the flow axis */
	int      periodic[3];     /* y, z: periodic or walls (x never wraps) */
	double   mu, rho;         /* fluid, Pa s and kg/m3, > 0 */
	double   g[3];            /* gravity, m/s2 (e.g. {0, 0, -9.81}) */
	double   d_f, rho_f;      /* fines diameter (m) and density, > 0 */
	double   f_adh;           /* adhesion force at contact, N; 0: Hamaker */
	double   hamaker, z0;     /* J and m; z0 0: 0.4 nm */
	double   wall_factor;     /* drag at a contact over free drag; 0: 1.7009
				   * (Goldman, Cox and Brenner 1967) */
	double   u_detach;        /* critical interstitial speed, m/s; 0: none */
	double   bridge_ratio;    /* d_f / d_t above which fines bridge; 0: 0.1 */
	double   p_bridge;        /* bridging probability per contact; 0: 1 */
	unsigned capture;         /* enum fines_capture bits; 0: PHYSICAL */
	double   lambda;          /* 1/m, with FINES_CAP_LAMBDA, > 0 */
	double   m_parcel;        /* kg per parcel, > 0: the resolution */
	size_t   capacity;        /* parcel slots; 0: 65536 */
	double   max_move;        /* longest sub-step, m; 0: a fifth of the
				   * smallest grain radius, or a quarter of the
				   * smallest cell side without a pack */
	uint64_t seed;
};

/* One slot.  x and v are the parcel's centre and velocity; for a retained
 * parcel x is where it stopped, grain the grain it stopped on (-1: none,
 * e.g. LAMBDA), d_t the local throat there (m, 0 if not computed), t the
 * time of capture (s since fines_new). */
struct fines_parcel {
	double x[3], v[3];
	int    state;     /* enum fines_state */
	int    mech;      /* enum fines_mech, FINES_NONE unless retained */
	long   grain;
	size_t cell;
	double d_t;
	double t;
};

/* Counts of parcels; mass is count * m_parcel.  injected = suspended +
 * retained + out_outlet + out_inlet at every moment, and retained =
 * sum of by_mech. */
struct fines_books {
	uint64_t injected, suspended, retained, out_outlet, out_inlet;
	uint64_t by_mech[FINES_NMECH];
	uint64_t detached;        /* releases so far (each also back in suspended) */
	uint64_t moves;           /* parcel sub-steps done so far */
	uint64_t contacts;        /* new grain contacts so far */
	double   m_parcel;
	double   time;            /* s simulated */
};

struct fines;

/* The drag correction f(Re): 1 for Re <= 0.1, 1 + 0.15 Re^0.687 above. */
double fines_drag_factor(double re);

/* The handle, with the pack binned (pk NULL or pk->n 0: no grains).  The
 * pack's box must be the grid's. */
struct fines *fines_new(const struct fines_params *p, const struct cfd_pack *pk,
			char *err, size_t errlen);
void          fines_free(struct fines *f);

/* A new frozen pack (re-binned; allocates).  Parcels keep their state;
 * a retained parcel's grain index still names a grain of the old pack. */
int fines_set_pack(struct fines *f, const struct cfd_pack *pk, char *err, size_t errlen);

/* The flow: U superficial, interleaved 3 per cell (m/s), alpha per cell in
 * (0, 1]; copied.  Releases the attached parcels whose cell's interstitial
 * speed now exceeds u_detach; returns how many (>= 0) or an error. */
int fines_set_flow(struct fines *f, const double *U, const double *alpha,
		   char *err, size_t errlen);

/* Inject `mass` kg at the inlet face (x just inside lo[0], y and z uniform
 * over the face, moved off any grain they land on), at the local fluid
 * velocity.  Whole parcels: the remainder below m_parcel is carried to the
 * next call, so a rate injected in many calls is exact on the whole.
 * Returns the parcels injected, or FR_ERANGE (nothing injected) when the
 * slots would not hold them. */
long fines_inject(struct fines *f, double mass, char *err, size_t errlen);

/* One parcel at x (inside the box) with velocity v (NULL: the fluid's);
 * returns its slot index, or an error. */
long fines_add(struct fines *f, const double x[3], const double v[3],
	       char *err, size_t errlen);

/* Move the suspended parcels over dt (s, > 0). */
int fines_step(struct fines *f, double dt, char *err, size_t errlen);

void fines_books(const struct fines *f, struct fines_books *b);

/* The slots, length *n (the capacity); FINES_FREE ones are unused. */
const struct fines_parcel *fines_parcels(const struct fines *f, size_t *n);

/* Retained solid volume per cell, m3, length the cell count. */
const double *fines_deposit(struct fines *f);

/* The retained mass (kg) in nbins equal slices along x over lo..hi,
 * into prof (length nbins); by one mechanism, or FINES_NONE for all. */
int fines_profile(const struct fines *f, int nbins, enum fines_mech mech,
		  double *prof, char *err, size_t errlen);

/* The local throat d_t (m) at the point of grain `grain` along the
 * outward direction n (normalised here); < 0 on a bad grain or n. */
double fines_throat(const struct fines *f, size_t grain, const double n[3]);

size_t fines_ngrains(const struct fines *f);

#endif
