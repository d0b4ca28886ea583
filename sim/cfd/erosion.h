/* erosion.h -- loose fines scoured off the slab faces by the flow: the
 * source term of the cfd-dem tier's fines.
 *
 * The picture.  The slabs are unconsolidated rock; their faces carry a
 * skin of loose fines (held by van der Waals forces only, not by the
 * cement) in the pores between the proppant's contacts.  A fine of
 * diameter d = 2a resting on the face in the wall's shear flow of rate
 * G (wall shear stress tau = mu G) leaves by rolling about the
 * downstream edge of its contact when the hydrodynamic moment there
 * beats the adhesion's (the torque balance of Sharma et al., J. Colloid
 * Interface Sci. 149, 121, 1992; Bergendahl and Grasso, Chem. Eng. Sci.
 * 55, 1523, 2000; Freitas and Sharma, J. Colloid Interface Sci. 233, 73,
 * 2001: rolling is the mode that fails first, sliding and lift need far
 * more).
 *
 *   drag    a sphere touching a plane wall in linear shear: F = 1.7009
 *           6 pi mu a u*, u* = G a the undisturbed speed at its centre
 *           (O'Neill, Chem. Eng. Sci. 23, 1293, 1968), and the torque on
 *           it about its centre T = 0.944 4 pi mu a^3 G (Goldman, Cox and
 *           Brenner, Chem. Eng. Sci. 22, 653, 1967).  About the contact
 *           point the moment is F a + T = C_M pi a^3 tau with C_M =
 *           6 x 1.7009 + 4 x 0.944 = 13.98 (EROSION_CM): it depends on the
 *           wall's shear stress, not on mu and G apart.
 *   adhesion the Hamaker sphere-plate force F_A = A d / (12 z0^2), the
 *           same A (1e-20 J) and z0 (0.4 nm) as the parcels' attachment
 *           (fines.h), acting at the contact's radius, which is DMT's at
 *           zero external load (Derjaguin, Muller and Toporov, J. Colloid
 *           Interface Sci. 53, 314, 1975): a_c^3 = F_A a / K, K = (4/3)
 *           E*, 1 / E* = (1 - nu1^2) / E1 + (1 - nu2^2) / E2.  DMT, not
 *           JKR: Tabor's parameter (a W^2 / (E*^2 z0^3))^(1/3) is 0.3 for
 *           a 10 um fine on a 3 GPa face (W = A / (12 pi z0^2)), near the
 *           DMT end (below 0.1; JKR from about 5: Maugis, J. Colloid
 *           Interface Sci. 150, 243, 1992).
 *   balance  detached when C_M pi a^3 tau >= F_A a_c, so the critical
 *           wall shear stress is
 *               tau_c(d) = F_A a_c / (C_M pi a^3)        (erosion_tau_crit)
 *           and, F_A ~ a and a_c ~ a^(2/3), tau_c ~ d^(-4/3): the large
 *           fines leave first.
 *
 * A distribution of adhesion.  The skin's fines are not one size: by
 * mass they are log-normal about the median d_m with geometric standard
 * deviation sigma_g (the usual form of a ground or sedimentary fines
 * size distribution; Herdan, Small Particle Statistics, 1960).  At wall
 * shear tau the fines larger than d_c(tau) = d_m (tau_c(d_m) / tau)^(3/4)
 * are released: the share
 *     F(tau) = 1/2 erfc( ln(d_c / d_m) / (sqrt(2) ln sigma_g) )
 * (erosion_share), which grows with the shear; sigma_g = 1 is one size, a
 * step at tau_c(d_m).  A released fine leaves at once (its detachment
 * takes a few rotations of a micron-sized sphere at G of hundreds per
 * second: milliseconds, against a 50 ms fines step), so a wall cell's
 * skin releases F of its fines the first time its shear reaches tau, and
 * nothing more while the shear stays at or below the largest it has seen
 * (the fines left hold at every shear up to it).
 *
 * The wall shear from the solved flow.  The pores at the face are the
 * pack's, so the mean shear on their walls follows from the fluid's
 * momentum balance over a wall cell: the pressure force on the fluid in
 * a volume is taken by the viscous shear on the solid surfaces in it,
 * alpha |grad p| = tau S, S = 6 (1 - alpha) / d the grains' surface per
 * volume, so
 *     tau = R_h |grad p|,  R_h = alpha d / (6 (1 - alpha))
 * (erosion_wall_shear), Kozeny's hydraulic radius (Carman, Trans. Inst.
 * Chem. Eng. 15, 150, 1937), the pore-scale length; with the
 * Kozeny-Carman k it is tau = 30 mu u_i (1 - alpha) / (alpha d), u_i the
 * interstitial speed: the shear of Poiseuille flow, 8 u_i / D_h, in the
 * pore's hydraulic diameter D_h = 4 R_h, within a few per cent.  |grad
 * p| is the wall cell's from the solved pressure (the tier hands it in).
 * It is the mean over the pore walls; the slab face is taken to see the
 * same shear as the grains' surfaces do.
 *
 * Books.  Per wall cell (the layer of cells next to each slab: k = 0 and
 * k = nz - 1 of the grid, cfd.h's indexing) the face area, its skin
 * inventory (inventory kg/m2 times the area) and the share released so
 * far; the released mass not yet a whole parcel waits, less than one
 * parcel over all the cells.  erosion_release turns the shear into whole
 * parcels of m_parcel (a parcel goes out in the cell where the running
 * sum of the released mass crosses it), so the books are parcels: eroded mass =
 * parcels x m_parcel exactly, and released + still on the face + waiting
 * = the inventory (erosion_books).
 *
 * Memory: erosion_new allocates everything; erosion_release allocates
 * nothing.  No global state.  Errors: a handle or 0 / a count, or a
 * negative fr_err code with a one-line message in err (may be NULL). */
#ifndef FR_EROSION_H
#define FR_EROSION_H

#include <stddef.h>
#include <stdint.h>

/* The moment about the contact point over pi a^3 tau (O'Neill's drag at
 * arm a plus Goldman, Cox and Brenner's torque). */
#define EROSION_CM (6.0 * 1.7009 + 4.0 * 0.944)

struct erosion_params {
	int    n[3];          /* the fluid grid's cells; each >= 1 */
	double lo[3], hi[3];  /* its box, m; the slabs at z = lo[2] and hi[2] */
	double d_m;           /* m, the skin's median fines diameter, > 0 */
	double sigma_g;       /* the sizes' geometric standard deviation, >= 1 */
	double hamaker, z0;   /* J, m; 0: 1e-20 J and 0.4 nm (fines.h) */
	double e_fine, nu_fine;  /* the fine's Young's modulus (Pa) and Poisson ratio */
	double e_wall, nu_wall;  /* the slab's */
	double inventory;     /* kg/m2 of loose fines per face, >= 0 */
};

struct erosion_books {
	double inventory;     /* kg on both faces at the start */
	double released;      /* kg released so far, whole parcels and waiting */
	double eroded;        /* kg of whole parcels handed out */
	double waiting;       /* kg released, not yet a whole parcel */
	uint64_t parcels;     /* parcels handed out */
	double tau_max;       /* Pa, the largest wall shear seen */
	double tau_mean;      /* Pa, the mean over the wall cells, last release */
	double tau_first;     /* Pa, that mean at the first release with some shear */
	double share_max;     /* the largest released share of a wall cell */
};

struct erosion;

/* The Hamaker sphere-plate force of a fine of d (m), N. */
double erosion_adhesion(double d, double hamaker, double z0);

/* DMT's contact radius (m) of a sphere of d under its adhesion f_adh (N),
 * K = (4/3) E* of the two materials. */
double erosion_contact_radius(double d, double f_adh, double e1, double nu1, double e2,
			      double nu2);

/* The critical wall shear stress (Pa) for a fine of d (m) on the face. */
double erosion_tau_crit(const struct erosion_params *p, double d);

/* The skin's mass share released at wall shear tau (Pa), in [0, 1]. */
double erosion_share(const struct erosion_params *p, double tau);

/* The mean wall shear stress (Pa) in a cell of fluid fraction alpha in
 * (0, 1), grain (Sauter) diameter d (m) and pressure gradient grad_p
 * (Pa/m): R_h |grad_p|; 0 for alpha >= 1 (no walls) or bad input. */
double erosion_wall_shear(double alpha, double d, double grad_p);

struct erosion *erosion_new(const struct erosion_params *p, char *err, size_t errlen);
void erosion_free(struct erosion *e);

/* The wall cells: 2 n[0] n[1], bottom layer first (k = 0, cell c = i + nx
 * j), then the top (k = nz - 1); erosion_wall_cell gives the grid cell
 * of wall index w and whether it is at the top. */
size_t erosion_nwall(const struct erosion *e);
size_t erosion_wall_cell(const struct erosion *e, size_t w, int *top);

/* Release by the wall shear tau (Pa, per wall index, length
 * erosion_nwall): each cell's newly exceeded share of its skin goes to
 * the waiting mass, whose whole parcels of m_parcel (kg, > 0) go out in
 * parcels[w] (length erosion_nwall) as the running sum crosses them.  Returns the parcels in all (>= 0)
 * or an error (nothing changed). */
long erosion_release(struct erosion *e, const double *tau, double m_parcel, long *parcels,
		     char *err, size_t errlen);

void erosion_books(const struct erosion *e, struct erosion_books *b);

#endif
