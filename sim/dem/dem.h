/* dem.h -- the discrete-element core: spheres, Hertz-Mindlin contacts,
 * plane walls, periodic boundaries, velocity-Verlet.  SI units throughout.
 *
 * Contact law.  The same as LIGGGHTS `pair_style gran model hertz tangential
 * history` (tangential damping on, limitForce off), so the two codes can be
 * compared number for number.  For a contact of overlap dn between grains
 * (or a grain and a wall) with effective radius R* = ri rj / (ri + rj)
 * (wall: ri), effective mass m* = mi mj / (mi + mj) (wall: mi),
 *     Y* = 1 / ((1 - nui^2)/Ei + (1 - nuj^2)/Ej)
 *     G* = 1 / (2 (2 - nui)(1 + nui)/Ei + 2 (2 - nuj)(1 + nuj)/Ej)
 *     beta = ln e / sqrt(ln^2 e + pi^2)
 *     Sn = 2 Y* sqrt(R* dn),  St = 8 G* sqrt(R* dn)
 *     kn = 4/3 Y* sqrt(R* dn), kt = St
 *     gn = -2 sqrt(5/6) beta sqrt(Sn m*), gt = -2 sqrt(5/6) beta sqrt(St m*)
 *     Fn = kn dn - gn vn          (vn < 0 approaching; may pull at the end)
 * The tangential spring s (history) grows by the tangential slip velocity
 * times dt and is projected onto the current tangent plane; Ft = -kt s, and
 * if |Ft| > mu |Fn| it is scaled to mu |Fn| and s is reset to -Ft/kt (then
 * no tangential damping), else Ft -= gt vt.  Torques act at the lever arms
 * ri - dn/2.
 *
 * Integration.  Velocity-Verlet: half kick, drift, forces with the
 * half-step velocities (as LAMMPS/LIGGGHTS), half kick.  The step is a
 * stated fraction (0, 1] of the Rayleigh step of the smallest grain,
 * pi r sqrt(rho/G) / (0.1631 nu + 0.8766), G = E / (2 (1 + nu)).
 *
 * Neighbours.  A half list (each pair once) from cell bins, with a skin;
 * rebuilt only when some grain has moved more than half the skin since the
 * last build.  At each rebuild the grains are re-sorted along a Morton
 * curve; tangential histories (grain-grain by grain identity, grain-wall
 * per grain and wall) are carried across rebuilds and re-sorts.
 *
 * Threads.  OpenMP over blocks of rows of the list, cut at each rebuild
 * at equal shares of their cost (grains, listed pairs, touching pairs).
 * Each thread writes the forces of the grains of its own block directly,
 * and those of its partners in later blocks (few, under the Morton order)
 * into a buffer of its own, which the owning thread adds in, in thread
 * order, after one barrier.  So a given thread count (and the same
 * sequence of calls) gives the same bits on every run.  No atomics.
 * Between energy checks the
 * end kick of a step and the start kick of the next are fused into one pass,
 * done inside the force pass's parallel region (one region a step).  The
 * contact law runs on batches of touching pairs as a vector loop (built for
 * AVX2 and for the baseline, picked at load time; no FMA contraction, so
 * both give the same bits).
 *
 * Memory.  All buffers are sized by dem_prepare (with margin); the step
 * loop does not allocate unless a neighbour list outgrows its buffer, which
 * then grows geometrically (counted in dem.n_alloc, so tests can check).
 *
 * Energy.  dem_energy() gives kinetic (translational and rotational),
 * elastic (normal Hertz 0.4 kn dn^2 and tangential 0.5 kt |s|^2) and the
 * work done on the grains by gravity and moving walls since dem_prepare,
 * a wall's by the trapezoid over each move (dem.c); the elastic part is
 * computed at the energy checks and at the end of each dem_run, so it is
 * current whenever a caller can read it.
 * dem_run refuses with FR_ERANGE and "unstable: ..." when the balance
 * kinetic + elastic - work grows by more than a tenth of its scale, or any
 * state is not finite: energy without a source means the step is too long.
 *
 * Ownership.  dem_new returns a handle owned by the caller, freed by
 * dem_free (NULL accepted).  Arrays in struct dem are readable by callers
 * (length n, in the current sorted order; id[] gives the original index).
 * Write to them only between dem_add and dem_prepare, or through the
 * functions below. */
#ifndef FR_DEM_H
#define FR_DEM_H

#include <stddef.h>
#include <stdint.h>

#define DEM_MAX_WALLS 8

struct dem_material {
	double E;       /* Young's modulus, Pa */
	double nu;      /* Poisson's ratio */
	double rho;     /* density, kg/m3 */
};

struct dem_params {
	struct dem_material grain;
	double e;            /* coefficient of restitution, (0, 1] */
	double mu;           /* Coulomb friction coefficient, >= 0 */
	double dt_fraction;  /* of the Rayleigh step, (0, 1]; ignored if dt > 0 */
	double dt;           /* s; 0: from dt_fraction.  Any positive value is
			      * taken as is (probing stability is a test's job) */
	double skin;         /* m; 0: 0.3 of the largest radius */
	double g[3];         /* gravity, m/s2 */
	int    threads;      /* OpenMP threads; 0: 1 */
	double drag;         /* 1/s: a viscous drag -drag m v on every grain (and
			      * its spin), for settling only; 0 in physics runs */
};

/* The box: lo..hi on each axis; a periodic axis wraps, the others are
 * bounded by the walls the caller adds (grains may leave an unbounded,
 * non-periodic axis; bins then clamp). */
struct dem_box {
	double lo[3], hi[3];
	int    periodic[3];
};

/* A plane wall: grains live on the side n.x > off (n unit, pointing into
 * the domain).  It moves along n at vel (m/s); its material sets Y*, G*.
 *
 * With hardness H > 0 the wall is elastic-perfectly-plastic (a soft rock
 * slab), after Thornton & Ning (Powder Technol. 99, 1998) and Stronge
 * (Impact Mechanics, 2000, ch. 4).  Each grain keeps a plastic embedment dp
 * into the wall (its plastic approach; kept on unloading and when the grain
 * lifts off; this is the embedment reported).  With dn = r - gap:
 *   loading: Hertz, F = 4/3 Y* sqrt(R) dn^1.5, until the mean pressure
 *     4 Y* / (3 pi) sqrt(dn / R) reaches H, at dn = de_y = R (3 pi H / (4 Y*))^2;
 *     beyond it the approach past de_y is embedment, dp = dn - de_y, on a
 *     contact of radius a_p^2 = R (de_y + 2 dp) (Hertz plus the truncated-
 *     sphere dent) at the pressure H: F = H pi a_p^2.
 *   unloading (and reloading up to dp + de_y): the dent springs back as a
 *     Hertz contact of a larger radius Rp whose initial stiffness is the
 *     flat punch's (Sneddon), dF/ddn = 2 Y* a_p:
 *       u0 = 3 F_p / (4 Y* a_p) = sqrt(de_y (de_y + 2 dp)),  Rp = a_p^2 / u0,
 *       F = F_p (u / u0)^1.5,  u = dn - dr,  dr = dp + de_y - u0,
 *     a = a_p sqrt(u / u0), stiffness 2 Y* a <= 2 Y* a_p (bounded: the step
 *     that is stable for the loading branch is stable here too), elastic
 *     energy 0.4 F u.  dr is the depth of the residual dent at lift-off
 *     (dr < dp: the elastic recovery grows with the contact radius).  At
 *     dp = 0 this is Hertz (u0 = de_y, Rp = R, dr = 0): the law is
 *     continuous at the yield point, and F, a, dF/ddn are continuous where
 *     unloading starts.  The energy lost in a cycle is the loop between the
 *     loading curve and F_p (u / u0)^1.5 (dem_slab_force).
 * Damping and the tangential spring use the contact radius a (Sn = 2 Y* a,
 * kt = 8 G* a, as the Hertz law does with a = sqrt(R dn)). */
struct dem_wall {
	double n[3];
	double off;                  /* m */
	double vel;                  /* m/s along n */
	double hardness;             /* Pa; 0: elastic (set after dem_add_wall) */
	/* the servo platen (dem_servo): a target stress on an area; each step
	 * vel = vmax * clamp((target - stress) / (0.1 target), -1, 1) */
	double servo_stress;         /* Pa; 0: the wall moves at vel, by hand */
	double servo_area;           /* m2 */
	double servo_vmax;           /* m/s */
	struct dem_material mat;
	double force[3];             /* N, on the wall from the grains (last step) */
	double work;                 /* J done by the wall on the grains */
};

struct dem_energy {
	double kin, rot;             /* J */
	double el_n, el_t;           /* J, elastic in contacts (normal, tangential) */
	double work;                 /* J done on the grains by gravity and walls */
	double balance;              /* kin + rot + el_n + el_t - work */
};

struct dem_pairs;                    /* the neighbour list (dem_nlist.c) */

struct dem {
	size_t   n, cap;
	double  *x, *y, *z, *vx, *vy, *vz, *fx, *fy, *fz;   /* m, m/s, N */
	double  *wx, *wy, *wz, *tx, *ty, *tz;              /* rad/s, N m */
	double  *r, *m, *inv_m, *inv_i;                    /* m, kg, 1/kg, 1/(kg m2) */
	double  *x0, *y0, *z0;                             /* at the last rebuild */
	double  *wsh;                                      /* wall histories, 3 per wall per grain */
	double  *wemb;                                     /* m, plastic embedment per grain per wall */
	uint32_t *id;                                      /* original index */
	struct dem_params p;
	struct dem_box    box;
	struct dem_wall   wall[DEM_MAX_WALLS];
	int      nwall;
	double   dt;                 /* s */
	double   skin, rmax;         /* m */
	long     step;               /* steps since dem_prepare */
	long     n_rebuild, n_alloc; /* counters */
	double   grav_work;          /* J */
	double   el[2];              /* J, elastic energy (normal, tangential) now */
	double   e_ref, e_scale, work_ref;  /* the instability check's reference */
	double   grow;               /* m, radius growth since the last rebuild */
	double   rmin_dt;            /* m, the radius the step was set from */
	struct dem_pairs *pl;        /* internal */
	int      threads;
	double  *tbuf;               /* per-thread force arrays (threads > 1) */
	int      prepared;
};

/* A new, empty set of grains of capacity cap.  Validates p and box (one
 * line into err naming the bad value).  NULL on error. */
struct dem *dem_new(const struct dem_params *p, const struct dem_box *box,
		    size_t cap, char *err, size_t errlen);
void dem_free(struct dem *d);

/* Add one grain at x with velocity v and radius r (m); mass from rho.
 * FR_ERANGE if full, FR_EINVAL for r <= 0 or a non-finite value; FR_ESTATE
 * after dem_prepare. */
int dem_add(struct dem *d, const double x[3], const double v[3], double r);

/* Add a wall; returns its index (>= 0) or FR_ERANGE / FR_EINVAL. */
int dem_add_wall(struct dem *d, const double n[3], double off,
		 const struct dem_material *mat);

/* Fix the time step and skin, size every buffer, build the first list and
 * forces.  Call once, after the grains are added. */
int dem_prepare(struct dem *d, char *err, size_t errlen);

/* Advance `steps` steps.  FR_ERANGE with "unstable: ..." in err when the
 * energy grows without a source (the state is then not to be trusted). */
int dem_run(struct dem *d, long steps, char *err, size_t errlen);

/* Change radii (growth during pack generation): r[i] *= factor, masses
 * follow.  Marks the list for a rebuild. */
void dem_scale_radii(struct dem *d, double factor);

/* Zero every velocity (translational and angular). */
void dem_freeze(struct dem *d);

/* Reset the energy reference to the current state, after an intentional
 * change between runs: radius growth, a wall moved by hand, a new gravity
 * or drag (the work of gravity is counted with its value at each step). */
void dem_rebase_energy(struct dem *d);

void dem_energy(const struct dem *d, struct dem_energy *e);
void dem_momentum(const struct dem *d, double p[3]);

/* Number of grain-grain contacts (overlapping pairs) now. */
size_t dem_contacts(const struct dem *d);

/* The plastic embedment into wall w of the grains that have one (dp > 0):
 * count, mean, 10th and 90th percentiles (m).  0 or FR_ENOMEM. */
struct dem_embed {
	size_t count;
	double mean, p10, p90, max;
};
int dem_wall_embedment(const struct dem *d, int w, struct dem_embed *out);

/* The normal stress the grains put on wall w: -force . n / area (Pa);
 * area: the servo's, else 1 m2. */
double dem_wall_stress(const struct dem *d, int w);

/* Drive wall w to the stress `target` (Pa) on `area`, at most vmax (m/s),
 * and run until settled: the stress error, averaged over 200 steps, below
 * 1 %, and the kinetic energy below 1e-3 of the elastic energy in the
 * contacts.  The state carries over between calls (stages), so unloading
 * keeps every embedment.  *steps gets the steps taken.  FR_ERANGE with a
 * message if not settled in max_steps, or "unstable: ...". */
int dem_servo(struct dem *d, int w, double target, double area, double vmax,
	      long max_steps, long *steps, char *err, size_t errlen);

/* The slab law above for a grain of radius r on a wall with combined
 * modulus ystar (Pa) and hardness H > 0 (Pa), at the approach dn (m), with
 * the embedment *dp (updated by plastic flow).  Returns the normal elastic
 * force F (N, 0 out of contact) and sets *a (the contact radius, m) and *u
 * (the approach past the residual dent, m; elastic energy 0.4 F u). */
double dem_slab_force(double r, double ystar, double H, double dn, double *dp,
		      double *a, double *u);

/* An upper bound (rad/s) on the highest frequency of the contact network
 * now, spin and translation (Gershgorin's bound on the tangent stiffness
 * of every touching contact, grain-grain and grain-wall; dem_force.c has
 * the terms).  The Rayleigh step knows only the materials; this knows the
 * loads, whose contacts stiffen as the square root of their overlap.
 * Velocity-Verlet is stable for omega dt below 2 undamped, less with the
 * contacts' damping.  -1 before dem_prepare or when out of memory. */
double dem_omega_bound(const struct dem *d);

/* The Rayleigh step of a grain of radius r of material m, s. */
double dem_rayleigh_dt(const struct dem_material *m, double r);

/* A copy of a prepared DEM's state (grains, walls, tangential histories,
 * energy references, the step), to go back to: dem_restore puts it back
 * into the same DEM (the same grains; FR_EINVAL otherwise) and marks the
 * neighbour list for a rebuild, which carries the histories over.  A run
 * from a restored state is the saved run up to round-off order (the list
 * is rebuilt at once).  dem_save returns NULL when out of memory or not
 * prepared; dem_state_free accepts NULL. */
struct dem_state;
struct dem_state *dem_save(const struct dem *d);
int dem_restore(struct dem *d, const struct dem_state *s);
void dem_state_free(struct dem_state *s);

#endif
