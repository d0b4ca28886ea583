/* scene.h -- a virtual sample: the cell, the proppant pack, the rock, the
 * fluid, the fines and the numerics the simulator needs (sim/PHYSICS.md §2, §4).
 *
 * A scene is read from an INI file (etc/scenes/paper.ini is the calibration
 * scene).  Every key has a default (the paper's cell, sim/PHYSICS.md §2), and
 * every value carries a unit, parsed by units.h.  After loading, the scene is
 * checked for physical consistency (scene_validate): porosity in (0,1),
 * positive viscosity, fines smaller than the proppant, embedment below half
 * the width, ...  Every error names file:line, the key, the value and what
 * was expected.
 *
 * Sections and keys (unit dimension in brackets; defaults in scene.c):
 *   [scene]     base (another scene file, relative to this one's directory:
 *               its values first, then this file's over them)
 *   [cell]      length [m] (flow direction, port spacing), width [m] (extent
 *               across the flow, W of eq. 1), pack_width [m] (w0)
 *   [proppant]  mesh (sieve "20/40"), modulus [Pa], density [kg/m3],
 *               loading [kg/m2], porosity [-], permeability [m2],
 *               compressibility [1/Pa] (alpha of k0 exp(alpha s')),
 *               pack_modulus [Pa], plastic_fraction [-]
 *   [rock]      ucs [Pa], embedment_ref [m] (at embedment_stress_ref and
 *               embedment_modulus_ref, for embedment_size_ref),
 *               embedment_stress_ref [Pa], embedment_modulus_ref [Pa],
 *               embedment_size_ref [m], stress_exponent, modulus_exponent,
 *               size_exponent, embedment_time [s]
 *   [embedment] law = paper (default: the power law of [rock] above) or
 *               hertz-plastic (analytic.h: no dent until a contact's mean
 *               pressure reaches the hardness; the grains' and the rock's
 *               moduli, the grain size and these set the onset):
 *               hardness [Pa] or auto ([rock] hardness x [rock] ucs, the
 *               dem tier's), face_contacts [-] (grain contacts per d50^2
 *               of face, default 1), force_spread [-] (the contact forces'
 *               half-width over their mean, uniform, in [0, 1); default
 *               0.5), contact_growth [-] (the face's contacts grow with
 *               the pack's strain as c (1 + growth eps); default 0)
 *   [proppant]  (also) pack_law = paper (default: strain s'/pack_modulus,
 *               k0 exp(alpha s')) or hertz (strain eps_0 + c_h (s'/E*)^n
 *               of the grains' Hertz contacts, k by Kozeny-Carman from the
 *               porosity: alpha then follows from the grain modulus),
 *               compaction [-] (c_h, default 1.31), compaction_exponent
 *               [-] (n, default 2/3), compaction_offset [-] (eps_0,
 *               default 0)
 *   [fluid]     viscosity [Pa.s] or "auto" (Vogel x brine factor at the cell
 *               temperature), density [kg/m3], salinity [kg/kg]
 *   [fines]     size [m] (median), density [kg/m3], filtration [1/m]
 *               (lambda at the reference drag), damage [m3/kg] (beta),
 *               retention_max [kg/m3 of pack], adhesion [N/m],
 *               bridging_ratio [-] (0.1), bridging_gain [-],
 *               throat_factor [-] (throat = factor x d50), cake_resistance
 *               [m/kg] or "auto" (Carman-Kozeny), container_volume [m3],
 *               settling_height [m]
 *               detach_drag [-] (drag number above which attachment
 *               fails), detach_exponent [-], strain_share [-] (share of the
 *               reference capture that is straining, drag-independent),
 *               damage_drag_exponent [-] (beta grows as (N_d/N_ref)^q: fines
 *               driven harder pack the throats tighter)
 *   [rock]      (also) erosion_mass [kg/m2] (loose fines per slab face),
 *               erosion_velocity [m/s, a bare number: units.h has no velocity
 *               dimension] (critical superficial velocity at the
 *               faces), erosion_time [s]
 *   [numerics]  fidelity (auto or a tier name of tier.h), cells (integer),
 *               cfl [-], tolerance [-] (with fidelity = auto: the error
 *               allowed, e.g. "2 %"; auto then picks the cheapest tier and
 *               resolution of the accuracy table, accuracy.h, whose error
 *               estimate is below it, and sets fidelity, cells and the
 *               other knobs of that rung when the scene is loaded),
 *               accuracy_for (the quantities the tolerance is for: a comma
 *               list of conductivity, front, embedment; default all three)
 *   [grains]    (the dem tier) domain = auto, rve or cell (a periodic
 *               representative volume tiled over the cell, or the whole
 *               cell with side walls; auto: the RVE when the whole cell
 *               would hold more than 20000 grains), rve [-] (the RVE's
 *               side along the flow and the height, in median grain
 *               diameters, 4..1000; default 12), step [-] (the DEM step as a
 *               fraction of the Rayleigh step, 0.01..0.5; 0, the default: the
 *               tier's own, 0.25 for dem and 0.1 for cfd-dem), grid [-] (the
 *               cfd-dem fluid cell's side in median diameters, at least
 *               two Sauter diameters whatever is asked; 1..50, default 2.5),
 *               seed [-] (the random pack's seed, both grain tiers: another
 *               seed, another realisation of the same pack; a whole number
 *               0..2^31-1, 0 the default: the tier's own), points [-] (the
 *               cfd-dem fluid fraction by that many sample points per grain,
 *               each carrying its share of the grain's volume to the cell it
 *               falls in; 0..65536, 0 the default: the exact sphere-cell
 *               overlap, the count's limit)
 *   [fines]     (also, the cfd-dem tier) parcels [-] (Lagrangian parcels for
 *               the schedule's largest stage injection, 10..1e7, default
 *               4000: the mass per parcel), seed [-] (the parcels' random
 *               stream: another seed, another draw; 0..2^31-1, 0 the
 *               default: the tier's own)
 *   [rock]      (also, the cfd-dem tier) erosion = off | on (the slab
 *               faces' loose fines released where the solved wall shear
 *               beats their adhesion, sim/cfd/erosion.h; off by default)
 *   [rock]      (also, the dem tier) modulus [Pa] (the slabs' Young's
 *               modulus, default 200 x the default ucs = 3 GPa: an
 *               assumption, dem_cell.h), hardness [-] (the slabs'
 *               indentation hardness as a multiple of ucs: the dem tier's
 *               one calibration knob, default DEM_HARDNESS_UCS of
 *               dem_cell.h)
 *   [proppant]  (also, the dem tier) strength [Pa] (the mean contact
 *               pressure above which a contact is flagged as crushing)
 *   [schedule]  what the scene is put through (fracsim run): stress (a comma
 *               list or "A to B step S"), hold [s], flow [m3/s], fines
 *               [kg/kg] (mass fraction of the injected suspension),
 *               injection [s] (fines injected from the start of each stage),
 *               viscosity [Pa.s] or auto (overrides [fluid] viscosity),
 *               temperature [K], back_pressure [Pa]
 *   [stage N]   the same keys (stress a single value) for stage N only
 *               (1-based); N beyond the stress list is an error
 * Without [schedule] the schedule is the lab's: 3..27 MPa by 6, 1 h holds,
 * 200 mL/min, no fines, 26 C, 1 atm.
 *
 * Ownership: scene_load fills a caller-owned struct; it allocates nothing
 * (scene_bundle allocates the text it returns). */
#ifndef FR_SCENE_H
#define FR_SCENE_H

#include <stddef.h>
#include <stdint.h>

/* A scene's [numerics] fidelity: an index into the names scene.c accepts,
 * "auto" (FID_AUTO), then every registered tier and every planned one, in
 * tier.h's order; scene_fidelity_name gives the name, and the tier is
 * looked up by it. */
#define FID_AUTO 0

#define SCENE_MAX_STAGES 32

/* [embedment] law and [proppant] pack_law: indices into the names
 * scene.c accepts.  PAPER is the default: a scene that names neither key
 * runs the laws it always ran. */
enum { SCENE_EMB_PAPER = 0, SCENE_EMB_HERTZ = 1 };
enum { SCENE_PACK_PAPER = 0, SCENE_PACK_HERTZ = 1 };

/* [grains] domain: indices into the names scene.c accepts. */
enum { SCENE_DOMAIN_AUTO = 0, SCENE_DOMAIN_RVE = 1, SCENE_DOMAIN_CELL = 2 };
/* [fines] pore_blocking, in the order of scene.c's choices */
enum { SCENE_BLOCK_OFF = 0, SCENE_BLOCK_ON = 1, SCENE_BLOCK_ARCH = 2 };

/* One stage of the schedule, SI.  visc_mode: 0 the scene's [fluid] law,
 * 1 auto (temperature), 2 the fixed viscosity below. */
struct scene_stage {
	double stress;           /* Pa, closure stress */
	double hold;             /* s, stage duration */
	double flow;             /* m3/s */
	double fines;            /* kg/kg, mass fraction of the injected suspension */
	double injection;        /* s, fines injected over [0, injection) of the stage */
	int    visc_mode;
	double viscosity;        /* Pa.s when visc_mode == 2 */
	double temp;             /* K */
	double p_out;            /* Pa, absolute */
};

struct scene_schedule {
	int n;
	struct scene_stage st[SCENE_MAX_STAGES];
};

struct scene {
	char path[512];          /* file it came from, "" for defaults */
	char base[128];          /* [scene] base: the scene this one starts from */

	/* cell */
	double length;           /* m, L */
	double width;            /* m, W, across the flow */
	double pack_width;       /* m, w0 */

	/* proppant */
	char   mesh[16];         /* "20/40" */
	double d_min, d_max;     /* m, sieve openings */
	double d50;              /* m, median grain size (geometric mean of the openings) */
	double modulus;          /* Pa, E_p */
	double rho_p;            /* kg/m3 */
	double loading;          /* kg/m2 */
	double porosity0;        /* -, initial pack porosity */
	double k0;               /* m2, initial pack permeability */
	double alpha;            /* 1/Pa, k = k0 exp(alpha s') (negative) */
	double pack_modulus;     /* Pa, apparent modulus of the pack */
	double plastic_fraction; /* -, share of pack strain that does not recover */
	/* [proppant] pack_law = paper (strain s'/pack_modulus, k = k0 exp(alpha
	 * s')) or hertz (strain from the grains' Hertz contacts, k from the
	 * porosity by Kozeny-Carman: alpha follows from the grain modulus) */
	int    pack_law;         /* SCENE_PACK_* */
	double compaction;       /* -, c_h of eps = eps_0 + c_h (s'/E*)^n (hertz) */
	double compaction_exp;   /* -, n (Hertz: 2/3) */
	double compaction_off;   /* -, eps_0: the strain at no load (< 0: looser) */

	/* rock and embedment law d_e = d_ref (s'/s_ref)^n (E/E_ref)^b (D_ref/D)^m */
	double ucs;              /* Pa */
	double emb_ref;          /* m */
	double emb_stress_ref;   /* Pa */
	double emb_modulus_ref;  /* Pa */
	double emb_size_ref;     /* m */
	double emb_n, emb_b, emb_m;
	double emb_time;         /* s, relaxation time of embedment toward equilibrium */
	/* [embedment] law = paper (the power law above) or hertz-plastic
	 * (analytic.h: the grain's Hertz contact on an elastic-plastic face,
	 * no dent below the onset) and that law's constants */
	int    emb_law;          /* SCENE_EMB_* */
	int    emb_h_auto;       /* 1: emb_hardness is [rock] hardness x ucs */
	double emb_hardness;     /* Pa, the faces' indentation hardness H */
	double emb_contacts;     /* -, grain contacts per d50^2 of face */
	double emb_spread;       /* -, half-width of the contact forces over their mean */
	double emb_growth;       /* -, contacts grow as c (1 + growth eps_pack) */

	/* the dem tier (tier_dem.c) */
	double rock_modulus;     /* Pa, the slabs' Young's modulus */
	double hardness;         /* -, the slabs' hardness over ucs */
	double grain_strength;   /* Pa, crush flag threshold */
	int    grains_domain;    /* SCENE_DOMAIN_* */
	double grains_rve;       /* -, the RVE's side in median grain diameters */
	double grains_step;      /* -, the DEM step over the Rayleigh step (0: the tier's) */
	double grains_grid;      /* -, the cfd-dem fluid cell's side in median diameters */
	double grains_smooth;    /* -, cfd-dem: the fluid fraction filtered to this
				  * width (standard deviation) in median diameters
				  * whatever the cell, which then may be narrower
				  * than 2 Sauter diameters; 0, the default: the
				  * cell average alone */
	double grains_seed;      /* -, the pack's random seed (0: the tier's own); another
				  * seed is another realisation of the same pack */
	double parcels;          /* -, cfd-dem parcels for the largest stage injection */
	double grains_points;    /* -, cfd-dem fluid fraction by this many points per
				  * grain (the point-in-cell count); 0, the default:
				  * the exact sphere-cell overlap, its limit */
	double fines_seed;       /* -, the cfd-dem parcels' random seed (0: the tier's
				  * own); another seed, another draw of the same stream */
	int    pore_blocking;    /* cfd-dem: SCENE_BLOCK_ON, the throats fines shut
				  * reach the flow and the cake ([fines]
				  * pore_blocking = on); SCENE_BLOCK_ARCH, the
				  * same with arches that fail under the drag
				  * (= arch, fines.h); SCENE_BLOCK_OFF (= off),
				  * counted and reported only */
	int    erosion;          /* cfd-dem: 1, the slab faces' loose fines released by
				  * the wall shear (erosion.h, [rock] erosion = on);
				  * 0 (off, the default): no slab source */
	int    drag_release;     /* cfd-dem: 1, fines held by adhesion (attached, or
				  * wedged in a junction) stay only while it beats
				  * the drag and are released when the flow at them
				  * passes that ([fines] drag_release = on;
				  * sim/cfd/fines.h "Drag release"); 0 (off, the
				  * default): wedged fines always hold */

	/* fluid */
	int    visc_auto;        /* 1: viscosity from temperature (fluid.h) */
	double viscosity;        /* Pa.s, when !visc_auto */
	double rho_f;            /* kg/m3 */
	double salinity;         /* kg/kg */

	/* fines */
	double d_f;              /* m, median fines size */
	double rho_s;            /* kg/m3 */
	double lambda;           /* 1/m, clean-bed filtration coefficient at reference drag */
	double beta;             /* m3/kg, damage: k = k_clean / (1 + beta sigma) */
	double sigma_max;        /* kg/m3 of pack, retention limit */
	double adhesion;         /* N/m, adhesion force per fines diameter */
	double bridge_ratio;     /* -, d_f/d_t where bridging starts (0.1) */
	double bridge_gain;      /* -, capture multiplier once bridging */
	double throat_factor;    /* -, d_t = throat_factor * d50 */
	int    cake_auto;
	double cake_resistance;  /* m/kg */
	double container_volume; /* m3 */
	double settling_height;  /* m, container depth the fines settle through */
	double detach_drag;      /* -, N_d above which attachment fails */
	double detach_exp;       /* -, steepness of that failure */
	double strain_share;     /* -, drag-independent share of the reference capture */
	double dmg_exp;          /* -, beta_eff = beta (N_d / N_ref)^dmg_exp */

	/* erosion of the slab faces (rock) */
	double er_mass;          /* kg/m2 of loose fines per face */
	double er_velocity;      /* m/s, critical superficial velocity */
	double er_time;          /* s, release time once above it */

	struct scene_schedule sched;

	/* numerics */
	int    fidelity;         /* FID_AUTO or a tier name's index (above) */
	int    cells;            /* finite volumes along the length */
	double cfl;              /* Courant number of the explicit transport */
	double tolerance;        /* -, auto's error bound (0: none; auto is the default tier) */
	char   accuracy_for[64]; /* [numerics] accuracy_for as written ("": all three) */
	unsigned acc_mask;       /* its quantities, 1 << enum acc_q (accuracy.h) */
	char   auto_note[512];   /* what auto chose and its estimate, one line ("": no choice) */
};

/* Fill s with the defaults of sim/PHYSICS.md §2 (the paper's cell, 20/40). */
void scene_defaults(struct scene *s);

/* The calibrated scene, relative to the top of the tree: the one the
 * shipped rig config names ([rig] scene) and the one `fracsim serve` runs
 * without --scene, so that the in-process rig and the served one answer the
 * same recipe with the same sample.  (scene_defaults is the bare paper
 * cell, not calibrated: conductivities 50 % off the calibration.) */
#define SCENE_DEFAULT_PATH "etc/scenes/paper.ini"

/* Defaults, then the file's keys over them, then scene_validate.  Unknown
 * sections or keys are errors (a typo must not fall back to a default).
 * Returns 0, FR_EIO (file missing/unreadable: message names the path and
 * strerror), FR_EPARSE/FR_EUNIT/FR_ERANGE/FR_EMISSING with "file:line: key
 * 'k' = 'v': ..." in err. */
int scene_load(struct scene *s, const char *path, char *err, size_t errlen);

/* A scene as it was on disk, for storing with a test so that its report
 * and replay never depend on the file again.  The bundle is the scene
 * file's text and the text of every base it names, each as one part:
 *     "; fracrig scene file: <path> (<N> bytes)\n" <N bytes of text> "\n"
 * the scene's own part first, then its base, its base's base.  The
 * header is an INI comment, so a scene without a base is stored as one
 * part that conf_load_text reads on its own; with bases, each part is
 * such a text (a merged, rewritten scene was not chosen: the stored text
 * is what was read, byte for byte, and loading it runs the very code
 * that loaded the file, [stage N] over a base's schedule included).
 * scene_bundle: *out malloc'd, the caller frees it; 0 or < 0 with err.
 * scene_load_text: scene_load with every file taken from the bundle (the
 * part named path, its base by the same relative-path rule); a part that
 * is missing is FR_EIO.  Messages name the paths as scene_load's do.
 * scene_bundle_own: the scene's own part (text, len borrowed from the
 * bundle), FR_ENOTFOUND if bundle is not one.
 * scene_hash64: 64-bit FNV-1a of a text.  Not a cryptographic hash: it
 * tells two stored scenes apart and detects an edit, it does not resist a
 * forger; it needs no library and is 12 lines any reader can check. */
int scene_bundle(const char *path, char **out, char *err, size_t errlen);
int scene_load_text(struct scene *s, const char *path, const char *bundle, char *err,
		    size_t errlen);
int scene_bundle_own(const char *bundle, const char **text, size_t *len);
uint64_t scene_hash64(const char *text);

/* Set one key as scene_load would ("proppant.modulus", "3000 MPa"), for
 * sweeps and tests.  Does not validate; call scene_validate after. */
int scene_set(struct scene *s, const char *section, const char *key,
	      const char *value, char *err, size_t errlen);

/* fidelity = auto with a tolerance, after scene_set changed the scene: the
 * choice scene_load makes (accuracy.h), made now (0 when the scene does
 * not ask for one, or has it already).  Errors as scene_load's, without a
 * line. */
int scene_resolve_auto(struct scene *s, char *err, size_t errlen);

/* Concentration (kg/m3 of suspension) of a fines mass fraction w. */
double scene_fines_conc(const struct scene *s, double w);

/* Physical consistency; the message names the key and value. */
int scene_validate(const struct scene *s, char *err, size_t errlen);

/* The [grains] domain as the file spells it ("auto", "rve", "cell"; "?"
 * out of range). */
const char *scene_domain_name(int d);

/* The [numerics] fidelity as the file spells it ("auto", or a name of
 * tier.h's SIM_TIERS or SIM_TIERS_PLANNED); "?" for an index out of range.
 * tier.h looks the tier up by that name. */
const char *scene_fidelity_name(int f);

#endif
