/* scene.c -- the virtual sample: its keys, defaults and consistency checks.
 *
 * The file is described by one table for conf_load.  Two scene fields do not
 * have the width conf writes (cells is an int, conf_load writes long long;
 * fidelity is an enum, conf_load writes int), so loading goes through a
 * small wrapper struct that holds the scene plus those two, and copies back. */
#include <errno.h>
#include <math.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <stdarg.h>
#include "scene.h"
#include "tier.h"
#include "conf.h"
#include "units.h"
#include "err.h"
#include "scene_sched.h"
#include "fileio.h"
#include "dem_cell.h"
#include "analytic.h"
#include "accuracy.h"

#define JACK_MAX 70e6   /* Pa, the jack's maximum stress, for the checks */
#define PHI_FLOOR 0.05  /* porosity the compacted pack must keep */

struct wrap {
	struct scene s;
	long long cells;
	int fidelity;
	struct sched_raw raw;
};

/* [embedment] law and [proppant] pack_law, in the order of SCENE_EMB_* and
 * SCENE_PACK_* (scene.h) */
static const char *const emb_laws[] = { "paper", "hertz-plastic", NULL };
static const char *const pack_laws[] = { "paper", "hertz", NULL };

/* [grains] domain, in the order of SCENE_DOMAIN_* (scene.h) */
static const char *const domains[] = { "auto", "rve", "cell", NULL };
/* [fines] pore_blocking: off 0, on 1, arch 2 (scene.h SCENE_BLOCK_*) */
static const char *const blocking[] = { "off", "on", "arch", NULL };
/* [rock] erosion: off 0, on 1 */
static const char *const onoff[] = { "off", "on", NULL };

/* "auto", then the tiers' names from the registry (tier.h), so a new tier
 * needs no line here. */
#define FID_NAME(id, str) str,
#define FID_PLANNED(str) str,
static const char *const fidelities[] = {
	"auto", SIM_TIERS(FID_NAME) SIM_TIERS_PLANNED(FID_PLANNED) NULL
};
#undef FID_NAME
#undef FID_PLANNED
#define FID_HINT(id, str) ", " str
#define FID_PLANNED_HINT(str) ", " str " (not built yet)"
#define FID_HINTS "auto" SIM_TIERS(FID_HINT) SIM_TIERS_PLANNED(FID_PLANNED_HINT)

#define S(f) (offsetof(struct wrap, s) + offsetof(struct scene, f))
#define NB NAN
#define Q(sec, k, d, f, what) \
	{ sec, k, CONF_QTY, d, S(f), 0, 0, 0, NULL, 0, NB, NB, what }
#define QA(sec, k, d, f, flag, what) \
	{ sec, k, CONF_QTY_AUTO, d, S(f), 0, S(flag), 0, NULL, 0, NB, NB, what }

static const struct conf_key keys[] = {
	{ "scene", "base", CONF_STRING, UNITS_NONE, S(base), sizeof(((struct scene *)0)->base),
	  0, 0, NULL, 0, NB, NB, "a scene file this one starts from, e.g. paper.ini" },
	Q("cell", "length", UNITS_LENGTH, length, "a length such as 10 cm"),
	Q("cell", "width", UNITS_LENGTH, width, "a length such as 5 cm"),
	Q("cell", "pack_width", UNITS_LENGTH, pack_width, "a length such as 0.4 cm"),
	{ "proppant", "mesh", CONF_MESH, UNITS_NONE, S(mesh),
	  sizeof(((struct scene *)0)->mesh), S(d_max), S(d_min), NULL, 0, NB, NB,
	  "a sieve designation such as 20/40" },
	Q("proppant", "modulus", UNITS_PRESSURE, modulus, "a modulus such as 2000 MPa"),
	Q("proppant", "density", UNITS_DENSITY, rho_p, "a density such as 2650 kg/m3"),
	Q("proppant", "loading", UNITS_AREAL_MASS, loading, "an areal loading such as 5 kg/m2"),
	Q("proppant", "porosity", UNITS_NONE, porosity0, "a fraction such as 0.36"),
	Q("proppant", "permeability", UNITS_PERMEABILITY, k0, "a permeability such as 400 D"),
	Q("proppant", "compressibility", UNITS_INV_PRESSURE, alpha, "such as -0.028 1/MPa"),
	Q("proppant", "pack_modulus", UNITS_PRESSURE, pack_modulus, "a modulus such as 400 MPa"),
	Q("proppant", "plastic_fraction", UNITS_NONE, plastic_fraction, "a fraction such as 0.5"),
	Q("rock", "ucs", UNITS_PRESSURE, ucs, "a strength such as 15 MPa"),
	Q("rock", "embedment_ref", UNITS_LENGTH, emb_ref, "a depth such as 0.040 mm"),
	Q("rock", "embedment_stress_ref", UNITS_PRESSURE, emb_stress_ref, "a stress such as 35 MPa"),
	Q("rock", "embedment_modulus_ref", UNITS_PRESSURE, emb_modulus_ref, "a modulus such as 3000 MPa"),
	Q("rock", "embedment_size_ref", UNITS_LENGTH, emb_size_ref, "a grain size such as 601 um"),
	Q("rock", "stress_exponent", UNITS_NONE, emb_n, "a number such as 0.667"),
	Q("rock", "modulus_exponent", UNITS_NONE, emb_b, "a number such as 0.631"),
	Q("rock", "size_exponent", UNITS_NONE, emb_m, "a number such as 0.5"),
	Q("rock", "embedment_time", UNITS_TIME, emb_time, "a time such as 5 min"),
	QA("fluid", "viscosity", UNITS_VISCOSITY, viscosity, visc_auto, "auto or a viscosity such as 1 mPa.s"),
	Q("fluid", "density", UNITS_DENSITY, rho_f, "a density such as 1010 kg/m3"),
	Q("fluid", "salinity", UNITS_FRACTION, salinity, "a mass fraction such as 2 %"),
	Q("fines", "size", UNITS_LENGTH, d_f, "a size such as 10 um"),
	Q("fines", "density", UNITS_DENSITY, rho_s, "a density such as 2650 kg/m3"),
	Q("fines", "filtration", UNITS_INV_LENGTH, lambda, "a coefficient such as 10 1/m"),
	Q("fines", "damage", UNITS_SPEC_VOLUME, beta, "a coefficient such as 0.008 m3/kg"),
	Q("fines", "retention_max", UNITS_DENSITY, sigma_max, "a density such as 150 kg/m3"),
	Q("fines", "adhesion", UNITS_FORCE_PER_LENGTH, adhesion, "such as 1e-4 N/m"),
	Q("fines", "bridging_ratio", UNITS_NONE, bridge_ratio, "a ratio such as 0.1"),
	Q("fines", "bridging_gain", UNITS_NONE, bridge_gain, "a number such as 4"),
	Q("fines", "throat_factor", UNITS_NONE, throat_factor, "a number such as 0.155"),
	QA("fines", "cake_resistance", UNITS_SPEC_RESISTANCE, cake_resistance, cake_auto,
	   "auto or a specific resistance such as 6e9 m/kg"),
	Q("fines", "container_volume", UNITS_VOLUME, container_volume, "a volume such as 100 mL"),
	Q("fines", "settling_height", UNITS_LENGTH, settling_height, "a length such as 10 cm"),
	Q("fines", "detach_drag", UNITS_NONE, detach_drag, "a drag number such as 60"),
	Q("fines", "detach_exponent", UNITS_NONE, detach_exp, "a number such as 4"),
	Q("fines", "strain_share", UNITS_NONE, strain_share, "a fraction such as 0.3"),
	Q("fines", "damage_drag_exponent", UNITS_NONE, dmg_exp, "a number such as 0.3"),
	Q("rock", "erosion_mass", UNITS_AREAL_MASS, er_mass, "an areal mass such as 0.05 kg/m2"),
	Q("rock", "erosion_velocity", UNITS_NONE, er_velocity, "a velocity in m/s such as 0.022"),
	Q("rock", "erosion_time", UNITS_TIME, er_time, "a time such as 1 s"),
	{ "numerics", "fidelity", CONF_CHOICE, UNITS_NONE, offsetof(struct wrap, fidelity),
	  0, 0, 0, fidelities, 0, NB, NB, FID_HINTS },
	{ "numerics", "cells", CONF_INT, UNITS_NONE, offsetof(struct wrap, cells),
	  0, 0, 0, NULL, 0, 4, 10000, "a whole number of cells in 4..10000" },
	Q("numerics", "cfl", UNITS_NONE, cfl, "a Courant number in (0, 2] (stable at 1 or less)"),
	Q("numerics", "tolerance", UNITS_FRACTION, tolerance, "a percentage such as 2 %"),
	{ "numerics", "accuracy_for", CONF_STRING, UNITS_NONE, S(accuracy_for),
	  sizeof(((struct scene *)0)->accuracy_for), 0, 0, NULL, 0, NB, NB,
	  "a comma list of conductivity, front, embedment" },
	{ "grains", "domain", CONF_CHOICE, UNITS_NONE, S(grains_domain), 0, 0, 0, domains, 0,
	  NB, NB, "auto, rve or cell" },
	Q("grains", "rve", UNITS_NONE, grains_rve, "a side in median grain diameters such as 12"),
	Q("grains", "step", UNITS_NONE, grains_step, "a fraction of the Rayleigh step such as 0.25"),
	Q("grains", "grid", UNITS_NONE, grains_grid, "a side in median grain diameters such as 2.5"),
	Q("grains", "seed", UNITS_NONE, grains_seed, "a whole number such as 7 (0: the tier's own)"),
	Q("grains", "smooth", UNITS_NONE, grains_smooth, "a filter width in median grain diameters such as 2 (0: none)"),
	Q("grains", "points", UNITS_NONE, grains_points, "a number of points per grain such as 64 (0: the exact overlap)"),
	Q("fines", "seed", UNITS_NONE, fines_seed, "a whole number such as 7 (0: the tier's own)"),
	Q("fines", "parcels", UNITS_NONE, parcels, "a number of parcels such as 4000"),
	{ "fines", "pore_blocking", CONF_CHOICE, UNITS_NONE, S(pore_blocking), 0, 0, 0, blocking, 0,
	  NB, NB, "off, on or arch" },
	{ "rock", "erosion", CONF_CHOICE, UNITS_NONE, S(erosion), 0, 0, 0, onoff, 0,
	  NB, NB, "off or on" },
	{ "fines", "drag_release", CONF_CHOICE, UNITS_NONE, S(drag_release), 0, 0, 0, onoff, 0,
	  NB, NB, "off or on" },
	Q("rock", "modulus", UNITS_PRESSURE, rock_modulus, "a modulus such as 3000 MPa"),
	Q("rock", "hardness", UNITS_NONE, hardness, "a multiple of ucs such as 20"),
	Q("proppant", "strength", UNITS_PRESSURE, grain_strength, "a contact pressure such as 500 MPa"),
	{ "embedment", "law", CONF_CHOICE, UNITS_NONE, S(emb_law), 0, 0, 0, emb_laws, 0, NB, NB,
	  "paper or hertz-plastic" },
	QA("embedment", "hardness", UNITS_PRESSURE, emb_hardness, emb_h_auto,
	   "auto or a hardness such as 150 MPa"),
	Q("embedment", "face_contacts", UNITS_NONE, emb_contacts,
	  "contacts per d50^2 of face such as 1"),
	Q("embedment", "force_spread", UNITS_NONE, emb_spread, "a fraction in [0, 1) such as 0.5"),
	{ "proppant", "pack_law", CONF_CHOICE, UNITS_NONE, S(pack_law), 0, 0, 0, pack_laws, 0,
	  NB, NB, "paper or hertz" },
	Q("proppant", "compaction", UNITS_NONE, compaction, "a number such as 1.31"),
	Q("proppant", "compaction_exponent", UNITS_NONE, compaction_exp, "a number such as 0.667"),
	Q("proppant", "compaction_offset", UNITS_NONE, compaction_off, "a strain such as -0.01"),
	Q("embedment", "contact_growth", UNITS_NONE, emb_growth, "a number such as 2"),
};

#define NKEYS (sizeof(keys) / sizeof(keys[0]))

/* The lab's schedule (paper §2.3): 3..27 MPa by 6, 1 h, 200 mL/min, 26 C. */
static void
lab_schedule(struct scene_schedule *sc)
{
	sc->n = 5;
	for (int i = 0; i < 5; i++) {
		struct scene_stage *st = &sc->st[i];

		st->stress = (3.0 + 6.0 * i) * 1e6;
		st->hold = 3600;
		st->flow = 200e-6 / 60.0;
		st->fines = 0;
		st->injection = 0;
		st->visc_mode = 0;
		st->viscosity = 1e-3;
		st->temp = 299.15;
		st->p_out = 101325;
	}
}

void
scene_defaults(struct scene *s)
{
	if (s == NULL)
		return;
	memset(s, 0, sizeof(*s));
	s->length = 0.10;
	s->width = 0.05;
	s->pack_width = 0.004;
	snprintf(s->mesh, sizeof(s->mesh), "20/40");
	s->d_min = 425e-6;
	s->d_max = 850e-6;
	s->d50 = sqrt(s->d_min * s->d_max);
	s->modulus = 2000e6;
	s->rho_p = 2650;
	s->loading = 5;
	s->porosity0 = 0.36;
	s->k0 = 400 * 9.869233e-13;     /* Table 1's "400 mD" read as 400 D */
	s->alpha = -0.028e-6;
	s->pack_modulus = 400e6;
	s->plastic_fraction = 0.5;
	s->ucs = 15e6;
	s->emb_ref = 0.040e-3;
	s->emb_stress_ref = 35e6;
	s->emb_modulus_ref = 3000e6;
	s->emb_size_ref = s->d50;
	s->emb_n = 2.0 / 3.0;           /* Hertz-like */
	s->emb_b = log(2.0) / log(3.0); /* 3000 vs 1000 MPa gives exactly 2x (V2) */
	s->emb_m = 0.5;
	s->emb_time = 300;
	/* the hertz-plastic law's (analytic.h): the faces' hardness is the
	 * dem tier's; one contact per d50^2 of face is a close-packed layer
	 * (2/sqrt(3) = 1.15) thinned by the pack's randomness; the spread is
	 * a guess the calibration replaces */
	s->emb_law = SCENE_EMB_PAPER;
	s->emb_h_auto = 1;
	s->emb_hardness = 0;
	s->emb_contacts = 1.0;
	s->emb_spread = 0.5;
	/* the hertz pack law's: a column of equal spheres, eps = (1.5
	 * s'/E*)^(2/3) = 1.31 (s'/E*)^(2/3) (analytic.h) */
	s->pack_law = SCENE_PACK_PAPER;
	s->compaction = 1.31;
	s->compaction_exp = 2.0 / 3.0;
	s->compaction_off = 0;
	s->emb_growth = 0;
	s->visc_auto = 1;
	s->viscosity = 1e-3;
	s->rho_f = 1010;
	s->salinity = 0.02;
	s->d_f = 10e-6;
	s->rho_s = 2650;
	s->lambda = 10;
	s->beta = 182;                  /* Table 1: 182 (g/L)^-1 = 182 m3/kg, face value */
	s->sigma_max = 150;
	s->adhesion = 1e-4;
	s->bridge_ratio = 0.1;
	s->bridge_gain = 4;
	s->throat_factor = 0.155;
	s->cake_auto = 1;
	s->cake_resistance = 0;
	s->container_volume = 100e-6;
	s->settling_height = 0.10;
	s->detach_drag = 1e30;          /* attachment never fails: capture as Table 1 */
	s->detach_exp = 4;
	s->strain_share = 1;
	s->dmg_exp = 0;
	s->er_mass = 0;                 /* consolidated faces: nothing to erode */
	s->er_velocity = 1;
	s->er_time = 1;
	/* the dem tier: the slabs' modulus and hardness from the constants
	 * that `fracsim bench cell` uses too (dem_cell.h: E 200 x the default
	 * UCS, the ratio of weak sandstones; the hardness multiple is the
	 * tier's calibration); the grain strength is explained in tier_dem.c.
	 * The domain: auto (the RVE when the whole cell has more than 20000
	 * grains), the RVE 12 median diameters square (dem_cell.h). */
	s->rock_modulus = DEM_ROCK_E_UCS * s->ucs;
	s->hardness = DEM_HARDNESS_UCS;
	s->grain_strength = 500e6;
	s->grains_domain = SCENE_DOMAIN_AUTO;
	s->grains_rve = 12;
	s->grains_step = 0;             /* the tier's own */
	s->grains_grid = 2.5;
	s->grains_smooth = 0;           /* the cell average alone */
	s->parcels = 4000;
	s->pore_blocking = SCENE_BLOCK_OFF;    /* see tier_cfddem.c */
	s->erosion = 0;                 /* off: see tier_cfddem.c */
	s->drag_release = 0;            /* off: see sim/cfd/fines.h "Drag release" */
	s->fidelity = FID_AUTO;
	s->cells = 50;
	s->cfl = 0.9;
	s->tolerance = 0;
	s->acc_mask = ACC_ALL;
	lab_schedule(&s->sched);
}

double
scene_fines_conc(const struct scene *s, double w)
{
	if (!(w > 0))
		return 0;
	return w / ((1.0 - w) / s->rho_f + w / s->rho_s);
}

/* Line of "key =" inside "[section]" in the file text, 0 if absent. */
static int
find_line(const char *text, const char *section, const char *key)
{
	size_t ls = strlen(section), lk = strlen(key);
	int line = 0, in_sec = 0;

	for (const char *p = text; p != NULL && *p != '\0'; ) {
		const char *q = p, *nl = strchr(p, '\n');

		line++;
		while (*q == ' ' || *q == '\t')
			q++;
		if (*q == '[')
			in_sec = strncmp(q + 1, section, ls) == 0 && q[1 + ls] == ']';
		else if (in_sec && strncmp(q, key, lk) == 0) {
			q += lk;
			while (*q == ' ' || *q == '\t')
				q++;
			if (*q == '=' || *q == ':')
				return line;
		}
		p = nl != NULL ? nl + 1 : NULL;
	}
	return 0;
}

struct vctx {
	const struct scene *s;
	const char *text;       /* file text for line numbers, or NULL */
	char *err;
	size_t errlen;
};

/* Report "<path>:<line>: [sec] key = <value>: <reason>" and return FR_ERANGE.
 * The value is printed in `unit` (a spelling of dim), or bare when dim is
 * UNITS_NONE. */
static int
bad(const struct vctx *v, const char *sec, const char *key, double si,
    enum units_dim dim, const char *unit, const char *fmt, ...)
{
	char val[64], where[600], why[256];
	int line = v->text != NULL ? find_line(v->text, sec, key) : 0;
	va_list ap;

	if (dim == UNITS_NONE || units_format(si, dim, unit, 4, val, sizeof(val)) < 0)
		snprintf(val, sizeof(val), "%.4g", si);
	if (v->s->path[0] != '\0' && line > 0)
		snprintf(where, sizeof(where), "%s:%d: ", v->s->path, line);
	else if (v->s->path[0] != '\0')
		snprintf(where, sizeof(where), "%s: ", v->s->path);
	else
		where[0] = '\0';
	va_start(ap, fmt);
	vsnprintf(why, sizeof(why), fmt, ap);
	va_end(ap);
	if (v->err != NULL && v->errlen > 0)
		snprintf(v->err, v->errlen, "%s[%s] %s = %s: %s", where, sec, key,
			 val, why);
	return FR_ERANGE;
}

/* Equilibrium embedment per face at effective stress sp: the law the
 * scene chose (analytic.h, the one cell.c calls). */
static double
embedment_at(const struct scene *s, double sp)
{
	return law_embedment(s, sp);
}

#define POS(sec, key, f, dim, unit) \
	do { if (!(s->f > 0)) \
		return bad(v, sec, key, s->f, dim, unit, "must be > 0"); } while (0)
#define NONNEG(sec, key, f, dim, unit) \
	do { if (!(s->f >= 0)) \
		return bad(v, sec, key, s->f, dim, unit, "must be >= 0"); } while (0)
#define FIN(sec, key, f) \
	do { if (!isfinite(s->f)) \
		return bad(v, sec, key, s->f, UNITS_NONE, "", "must be finite"); } while (0)

static int
check_cell_proppant(const struct vctx *v)
{
	const struct scene *s = v->s;

	POS("cell", "length", length, UNITS_LENGTH, "cm");
	POS("cell", "width", width, UNITS_LENGTH, "cm");
	POS("cell", "pack_width", pack_width, UNITS_LENGTH, "cm");
	if (!(s->d_min > 0 && s->d_max > s->d_min))
		return bad(v, "proppant", "mesh", s->d_min, UNITS_LENGTH, "um",
			   "sieve openings must satisfy 0 < d_min < d_max");
	POS("proppant", "modulus", modulus, UNITS_PRESSURE, "MPa");
	POS("proppant", "density", rho_p, UNITS_DENSITY, "kg/m3");
	POS("proppant", "loading", loading, UNITS_AREAL_MASS, "kg/m2");
	if (!(s->porosity0 > 0 && s->porosity0 < 1))
		return bad(v, "proppant", "porosity", s->porosity0, UNITS_NONE, "",
			   "must be in (0, 1)");
	POS("proppant", "permeability", k0, UNITS_PERMEABILITY, "D");
	if (!(s->alpha <= 0))
		return bad(v, "proppant", "compressibility", s->alpha,
			   UNITS_INV_PRESSURE, "1/MPa",
			   "must be <= 0 (permeability falls with stress)");
	POS("proppant", "pack_modulus", pack_modulus, UNITS_PRESSURE, "MPa");
	if (!(s->plastic_fraction >= 0 && s->plastic_fraction <= 1))
		return bad(v, "proppant", "plastic_fraction", s->plastic_fraction,
			   UNITS_NONE, "", "must be in [0, 1]");
	return 0;
}

static int
check_rock_fluid(const struct vctx *v)
{
	const struct scene *s = v->s;

	POS("rock", "ucs", ucs, UNITS_PRESSURE, "MPa");
	NONNEG("rock", "embedment_ref", emb_ref, UNITS_LENGTH, "mm");
	POS("rock", "embedment_stress_ref", emb_stress_ref, UNITS_PRESSURE, "MPa");
	POS("rock", "embedment_modulus_ref", emb_modulus_ref, UNITS_PRESSURE, "MPa");
	POS("rock", "embedment_size_ref", emb_size_ref, UNITS_LENGTH, "um");
	if (!(s->emb_n > 0 && isfinite(s->emb_n)))
		return bad(v, "rock", "stress_exponent", s->emb_n, UNITS_NONE, "",
			   "must be > 0 (embedment grows with stress)");
	FIN("rock", "modulus_exponent", emb_b);
	FIN("rock", "size_exponent", emb_m);
	POS("rock", "embedment_time", emb_time, UNITS_TIME, "min");
	POS("rock", "modulus", rock_modulus, UNITS_PRESSURE, "MPa");
	POS("rock", "hardness", hardness, UNITS_NONE, "");
	if (!s->emb_h_auto)
		POS("embedment", "hardness", emb_hardness, UNITS_PRESSURE, "MPa");
	POS("embedment", "face_contacts", emb_contacts, UNITS_NONE, "");
	if (!(s->emb_spread >= 0 && s->emb_spread < 1))
		return bad(v, "embedment", "force_spread", s->emb_spread, UNITS_NONE, "",
			   "must be in [0, 1) (a share of the mean contact force)");
	POS("proppant", "compaction", compaction, UNITS_NONE, "");
	if (!(s->compaction_exp > 0 && s->compaction_exp <= 1.5))
		return bad(v, "proppant", "compaction_exponent", s->compaction_exp, UNITS_NONE, "",
			   "must be in (0, 1.5] (Hertz: 2/3)");
	if (!(fabs(s->compaction_off) < 0.5))
		return bad(v, "proppant", "compaction_offset", s->compaction_off, UNITS_NONE, "",
			   "must be a strain in (-0.5, 0.5)");
	if (!(s->emb_growth >= 0 && s->emb_growth < 1e3))
		return bad(v, "embedment", "contact_growth", s->emb_growth, UNITS_NONE, "",
			   "must be in [0, 1000)");
	POS("proppant", "strength", grain_strength, UNITS_PRESSURE, "MPa");
	if (!s->visc_auto)
		POS("fluid", "viscosity", viscosity, UNITS_VISCOSITY, "mPa.s");
	POS("fluid", "density", rho_f, UNITS_DENSITY, "kg/m3");
	if (!(s->salinity >= 0 && s->salinity < 0.26))
		return bad(v, "fluid", "salinity", s->salinity, UNITS_FRACTION, "%",
			   "must be in [0, 26 %) (KCl solubility)");
	return 0;
}

static int
check_fines(const struct vctx *v)
{
	const struct scene *s = v->s;
	char dmin[64];

	POS("fines", "size", d_f, UNITS_LENGTH, "um");
	if (!(s->d_f < s->d_min)) {
		if (units_format(s->d_min, UNITS_LENGTH, "um", 4, dmin, sizeof(dmin)) < 0)
			snprintf(dmin, sizeof(dmin), "%g m", s->d_min);
		return bad(v, "fines", "size", s->d_f, UNITS_LENGTH, "um",
			   "a proppant smaller than the fines (mesh %s has "
			   "grains down to %s)", s->mesh, dmin);
	}
	POS("fines", "density", rho_s, UNITS_DENSITY, "kg/m3");
	if (!(s->rho_s > s->rho_f))
		return bad(v, "fines", "density", s->rho_s, UNITS_DENSITY, "kg/m3",
			   "must exceed the fluid density (fines that float)");
	NONNEG("fines", "filtration", lambda, UNITS_INV_LENGTH, "1/m");
	NONNEG("fines", "damage", beta, UNITS_SPEC_VOLUME, "m3/kg");
	POS("fines", "retention_max", sigma_max, UNITS_DENSITY, "kg/m3");
	NONNEG("fines", "adhesion", adhesion, UNITS_FORCE_PER_LENGTH, "N/m");
	POS("fines", "bridging_ratio", bridge_ratio, UNITS_NONE, "");
	NONNEG("fines", "bridging_gain", bridge_gain, UNITS_NONE, "");
	POS("fines", "throat_factor", throat_factor, UNITS_NONE, "");
	if (!s->cake_auto)
		NONNEG("fines", "cake_resistance", cake_resistance,
		       UNITS_SPEC_RESISTANCE, "m/kg");
	POS("fines", "container_volume", container_volume, UNITS_VOLUME, "mL");
	POS("fines", "settling_height", settling_height, UNITS_LENGTH, "cm");
	POS("fines", "detach_drag", detach_drag, UNITS_NONE, "");
	POS("fines", "detach_exponent", detach_exp, UNITS_NONE, "");
	if (!(s->strain_share > 0 && s->strain_share <= 1))
		return bad(v, "fines", "strain_share", s->strain_share, UNITS_NONE,
			   "", "must be in (0, 1]");
	if (!(s->dmg_exp >= 0 && s->dmg_exp <= 3))
		return bad(v, "fines", "damage_drag_exponent", s->dmg_exp,
			   UNITS_NONE, "", "must be in [0, 3]");
	NONNEG("rock", "erosion_mass", er_mass, UNITS_AREAL_MASS, "kg/m2");
	POS("rock", "erosion_velocity", er_velocity, UNITS_NONE, "");
	POS("rock", "erosion_time", er_time, UNITS_TIME, "s");
	return 0;
}

/* The schedule: every stage inside what the jack, the pump and the
 * viscosity law can take. */
static int
check_schedule(const struct vctx *v)
{
	const struct scene *s = v->s;
	char key[32];

	if (s->sched.n < 1 || s->sched.n > SCENE_MAX_STAGES)
		return bad(v, "schedule", "stress", s->sched.n, UNITS_NONE, "",
			   "needs 1..%d stages", SCENE_MAX_STAGES);
	for (int i = 0; i < s->sched.n; i++) {
		const struct scene_stage *st = &s->sched.st[i];

		snprintf(key, sizeof(key), "stage %d", i + 1);
		if (!(st->stress >= 0 && st->stress <= JACK_MAX))
			return bad(v, key, "stress", st->stress, UNITS_PRESSURE,
				   "MPa", "must be in [0, 70 MPa] (the jack)");
		if (!(st->hold > 0 && st->hold < 1e9))
			return bad(v, key, "hold", st->hold, UNITS_TIME, "s",
				   "must be > 0");
		if (!(st->flow >= 0 && st->flow <= 1000e-6 / 60.0))
			return bad(v, key, "flow", st->flow, UNITS_FLOW, "mL/min",
				   "must be in [0, 1000 mL/min] (the pump)");
		if (!(st->fines >= 0 && st->fines <= 0.5))
			return bad(v, key, "fines", st->fines, UNITS_FRACTION, "%",
				   "must be in [0, 50 %] (a pumpable slurry)");
		if (!(st->injection >= 0 && st->injection <= st->hold))
			return bad(v, key, "injection", st->injection, UNITS_TIME,
				   "s", "must be in [0, hold]");
		if (st->fines > 0 && !(st->flow > 0 && st->injection > 0))
			return bad(v, key, "fines", st->fines, UNITS_FRACTION, "%",
				   "fines need a flow and an injection time > 0");
		if (st->visc_mode == 2 && !(st->viscosity > 0))
			return bad(v, key, "viscosity", st->viscosity,
				   UNITS_VISCOSITY, "mPa.s", "must be > 0");
		if (!(st->temp > 273.15 && st->temp < 473.15))
			return bad(v, key, "temperature", st->temp,
				   UNITS_TEMPERATURE, "C", "must be in (0, 200) C");
		if (!(st->p_out >= 0 && st->p_out < st->stress + 1e9))
			return bad(v, key, "back_pressure", st->p_out,
				   UNITS_PRESSURE, "kPa", "must be >= 0");
	}
	return 0;
}

/* What the jack can do to the pack at its maximum stress. */
static int
check_at_jack_max(const struct vctx *v)
{
	const struct scene *s = v->s;
	bool hz = s->emb_law == SCENE_EMB_HERTZ, ph = s->pack_law == SCENE_PACK_HERTZ;
	double top = JACK_MAX, d, eps, w, phi;

	/* The hertz pack law follows the grains: soft grains (1000 MPa) crush
	 * the pack toward no porosity well below the jack's 70 MPa, as the dem
	 * tier's do.  Its scene is checked at its own schedule's largest
	 * stress; a larger load at run time is refused by the tier (cell.h). */
	if (ph) {
		top = 0;
		for (int i = 0; i < s->sched.n; i++)
			top = fmax(top, s->sched.st[i].stress);
	}
	d = embedment_at(s, top);
	eps = law_pack_strain(s, top);
	w = s->pack_width * (1 - eps) - 2 * d;
	phi = 1 - (1 - s->porosity0) / (1 - eps);
	/* each refusal names the key of the law the scene chose */
	if (!(d < 0.5 * s->pack_width))
		return bad(v, hz ? "embedment" : "rock", hz ? "hardness" : "embedment_ref",
			   hz ? law_hardness(s) : s->emb_ref, hz ? UNITS_PRESSURE : UNITS_LENGTH,
			   hz ? "MPa" : "mm", "an embedment larger than half the width "
			   "(%.4g mm per face at %.4g MPa, pack width %.4g mm)",
			   d * 1e3, top / 1e6, s->pack_width * 1e3);
	if (!(w > 0))
		return bad(v, "proppant", ph ? "compaction" : "pack_modulus",
			   ph ? s->compaction : s->pack_modulus, ph ? UNITS_NONE : UNITS_PRESSURE,
			   ph ? "" : "MPa", "the pack closes at %.4g MPa (width %.4g mm)", top / 1e6,
			   w * 1e3);
	if (!(phi > PHI_FLOOR))
		return bad(v, "proppant", ph ? "compaction" : "pack_modulus",
			   ph ? s->compaction : s->pack_modulus, ph ? UNITS_NONE : UNITS_PRESSURE,
			   ph ? "" : "MPa", "porosity %.3g at %.4g MPa, below %.2g", phi, top / 1e6,
			   PHI_FLOOR);
	return 0;
}

static int check_auto(const struct vctx *v);

static int
validate(const struct scene *s, const char *text, char *err, size_t errlen)
{
	struct vctx v = { s, text, err, errlen };
	int rc;

	if (s == NULL)
		return FR_EINVAL;
	if ((rc = check_cell_proppant(&v)) < 0 || (rc = check_rock_fluid(&v)) < 0
	    || (rc = check_fines(&v)) < 0 || (rc = check_schedule(&v)) < 0)
		return rc;
	if (s->cells < 4 || s->cells > 10000)
		return bad(&v, "numerics", "cells", s->cells, UNITS_NONE, "",
			   "must be a whole number in 4..10000");
	/* above 1 (the stable limit) the continuum halves its step until it
	 * is stable, and says so; more than twice the limit is a mistake */
	if (!(s->cfl > 0 && s->cfl <= 2))
		return bad(&v, "numerics", "cfl", s->cfl, UNITS_NONE, "",
			   "must be in (0, 2] (the stable limit is 1; above it the "
			   "continuum halves its step)");
	/* the RVE's lower bound is also the neighbour list's (3.5 largest
	 * grains, checked when the tier is made: it depends on the mesh); the
	 * upper one keeps a side the cell holds a few times */
	if (!(s->grains_rve >= 4 && s->grains_rve <= 1000))
		return bad(&v, "grains", "rve", s->grains_rve, UNITS_NONE, "",
			   "expected a side of 4 to 1000 median grain diameters");
	if (!(s->grains_step == 0 || (s->grains_step >= 0.01 && s->grains_step <= 0.5)))
		return bad(&v, "grains", "step", s->grains_step, UNITS_NONE, "",
			   "expected 0 (the tier's own) or a fraction of the Rayleigh "
			   "step in 0.01..0.5");
	/* a cell narrower than a grain only with [grains] smooth, whose
	 * closure reads a filter fixed in grains, not the cell */
	if (!(s->grains_grid >= (s->grains_smooth > 0 ? 0.5 : 1) && s->grains_grid <= 50))
		return bad(&v, "grains", "grid", s->grains_grid, UNITS_NONE, "",
			   s->grains_smooth > 0 ? "expected a cell side of 0.5 to 50 median "
			   "grain diameters (with [grains] smooth)" : "expected a cell side of "
			   "1 to 50 median grain diameters (0.5 with [grains] smooth)");
	if (!(s->grains_smooth == 0 || (s->grains_smooth >= 0.5 && s->grains_smooth <= 20)))
		return bad(&v, "grains", "smooth", s->grains_smooth, UNITS_NONE, "",
			   "expected 0 (none) or a filter width of 0.5 to 20 median grain "
			   "diameters");
	if (!(s->grains_seed >= 0 && s->grains_seed <= 2147483647.0
	      && s->grains_seed == floor(s->grains_seed)))
		return bad(&v, "grains", "seed", s->grains_seed, UNITS_NONE, "",
			   "expected a whole number in 0..2147483647 (0: the tier's own)");
	if (!(s->grains_points >= 0 && s->grains_points <= 65536
	      && s->grains_points == floor(s->grains_points)))
		return bad(&v, "grains", "points", s->grains_points, UNITS_NONE, "",
			   "expected a whole number of points per grain in 0..65536 (0: the "
			   "exact sphere-cell overlap)");
	if (!(s->fines_seed >= 0 && s->fines_seed <= 2147483647.0
	      && s->fines_seed == floor(s->fines_seed)))
		return bad(&v, "fines", "seed", s->fines_seed, UNITS_NONE, "",
			   "expected a whole number in 0..2147483647 (0: the tier's own)");
	if (!(s->parcels >= 10 && s->parcels <= 1e7 && s->parcels == floor(s->parcels)))
		return bad(&v, "fines", "parcels", s->parcels, UNITS_NONE, "",
			   "expected a whole number of parcels in 10..1e7");
	if ((rc = check_auto(&v)) < 0)
		return rc;
	return check_at_jack_max(&v);
}

/* [numerics] accuracy_for's error: "<path>:<line>: [numerics] accuracy_for =
 * '<text>': <why>" (bad() prints numbers). */
static int
bad_text(const struct vctx *v, const char *key, const char *val, const char *why)
{
	int line = v->text != NULL ? find_line(v->text, "numerics", key) : 0;

	if (v->err != NULL && v->errlen > 0) {
		if (v->s->path[0] != '\0' && line > 0)
			snprintf(v->err, v->errlen, "%s:%d: [numerics] %s = '%s': %s",
				 v->s->path, line, key, val, why);
		else
			snprintf(v->err, v->errlen, "%s%s[numerics] %s = '%s': %s",
				 v->s->path, v->s->path[0] ? ": " : "", key, val, why);
	}
	return FR_ERANGE;
}

/* fidelity = auto's keys: a tolerance in (0, 100 %] with fidelity auto (or
 * already chosen by auto: auto_note), accuracy_for only with a tolerance. */
static int
check_auto(const struct vctx *v)
{
	const struct scene *s = v->s;
	char why[300];
	unsigned mask;

	if (s->accuracy_for[0] != '\0') {
		if (acc_q_parse(s->accuracy_for, &mask, why, sizeof(why)) < 0)
			return bad_text(v, "accuracy_for", s->accuracy_for, why);
		if (!(s->tolerance > 0))
			return bad_text(v, "accuracy_for", s->accuracy_for,
					"needs [numerics] tolerance (fidelity = auto chooses "
					"for these quantities)");
	}
	if (s->tolerance == 0)
		return 0;
	if (!(s->tolerance > 0 && s->tolerance <= 1))
		return bad(v, "numerics", "tolerance", s->tolerance, UNITS_FRACTION, "%",
			   "must be in (0, 100 %]");
	if (s->fidelity != FID_AUTO && s->auto_note[0] == '\0')
		return bad(v, "numerics", "tolerance", s->tolerance, UNITS_FRACTION, "%",
			   "a tolerance is for fidelity = auto (this scene asks for %s)",
			   scene_fidelity_name(s->fidelity));
	return 0;
}

/* fidelity = auto with a tolerance: the cheapest rung of the accuracy table
 * that meets it becomes the scene's tier and resolution (accuracy.h), and
 * auto_note says which and why.  Done once, on the scene as loaded (not on
 * a base: the file that loads it may set its own). */
static int
resolve_auto(struct scene *s, const char *text, char *err, size_t errlen)
{
	struct vctx v = { s, text, err, errlen };
	const struct acc_table *t = acc_table_builtin();
	struct acc_choice ch;
	char why[FR_ERRLEN], what[64], line[400];
	unsigned mask = ACC_ALL;
	int rc;

	if (s->fidelity != FID_AUTO || !(s->tolerance > 0) || s->auto_note[0] != '\0')
		return 0;
	if (s->accuracy_for[0] != '\0' && acc_q_parse(s->accuracy_for, &mask, NULL, 0) < 0)
		return FR_EPARSE;       /* check_auto said why already */
	s->acc_mask = mask;
	if (acc_choose(t, 100 * s->tolerance, mask, NULL, &ch, why, sizeof(why)) < 0)
		return bad(&v, "numerics", "tolerance", s->tolerance, UNITS_FRACTION, "%",
			   "%s", why);
	if ((rc = acc_apply(s, &ch, why, sizeof(why))) < 0)
		return bad(&v, "numerics", "tolerance", s->tolerance, UNITS_FRACTION, "%",
			   "the chosen rung does not apply: %s", why);
	acc_q_list(mask, what, sizeof(what));
	acc_choice_text(&ch, mask, t->source, line, sizeof(line));
	snprintf(s->auto_note, sizeof(s->auto_note), "auto (tolerance %.3g %% for %s): %s",
		 100 * s->tolerance, what, line);
	return validate(s, text, err, errlen);
}

int
scene_validate(const struct scene *s, char *err, size_t errlen)
{
	return validate(s, NULL, err, errlen);
}


static int
sched_other(void *obj, const char *section, const char *key, const char *value,
	    char *err, size_t errlen)
{
	return sched_take(&((struct wrap *)obj)->raw, section, key, value, err, errlen);
}

static void
wrap_in(struct wrap *w, const struct scene *s)
{
	sched_raw_init(&w->raw);
	w->s = *s;
	w->cells = s->cells;
	w->fidelity = (int)s->fidelity;
	/* NaN marks "not given", whatever conf does with the auto flag on a number */
	w->s.visc_auto = 0;
	w->s.viscosity = NAN;
	w->s.cake_auto = 0;
	w->s.cake_resistance = NAN;
	w->s.emb_h_auto = 0;
	w->s.emb_hardness = NAN;
}

static void
wrap_out(struct scene *s, const struct wrap *w)
{
	struct scene old = *s;

	*s = w->s;
	s->cells = (int)w->cells;
	s->fidelity = w->fidelity;
	if (!s->visc_auto && isnan(s->viscosity)) {
		s->visc_auto = old.visc_auto;
		s->viscosity = old.viscosity;
	} else if (s->visc_auto)
		s->viscosity = old.viscosity;
	if (!s->cake_auto && isnan(s->cake_resistance)) {
		s->cake_auto = old.cake_auto;
		s->cake_resistance = old.cake_resistance;
	} else if (s->cake_auto)
		s->cake_resistance = old.cake_resistance;
	if (!s->emb_h_auto && isnan(s->emb_hardness)) {
		s->emb_h_auto = old.emb_h_auto;
		s->emb_hardness = old.emb_hardness;
	} else if (s->emb_h_auto)
		s->emb_hardness = old.emb_hardness;
	s->d50 = sqrt(s->d_min * s->d_max);
}

/* The value of "base =" in the file's [scene] section ("" if none): a
 * scene may start from another (the validation scenes start from
 * paper.ini), so the base must be read before the file's own keys.  The
 * lookup is a first pass of the INI reader itself, taking every key and
 * keeping only this one, so that it has the reader's limits (file size,
 * line length, what counts as a line) and never reads a file the real
 * parse would refuse. */
struct base_find {
	char  *out;
	size_t n;
};

static int
base_other(void *obj, const char *section, const char *key, const char *value,
	   char *err, size_t errlen)
{
	struct base_find *b = obj;

	if (strcmp(section, "scene") != 0 || strcmp(key, "base") != 0)
		return 1;
	if (strlen(value) >= b->n) {
		snprintf(err, errlen, "too long: %zu characters (at most %zu)", strlen(value),
			 b->n - 1);
		return FR_ERANGE;
	}
	snprintf(b->out, b->n, "%s", value);
	return 1;
}

/* Where the scene's files come from: the disk (bundle == NULL), or a
 * bundle stored with a test, whose parts are named by the paths they were
 * read from. */
struct src {
	const char *bundle;
};

#define PART_TAG "; fracrig scene file: "

/* The part of bundle named name: its text and length.  0, or FR_ENOTFOUND. */
static int
bundle_part(const char *bundle, const char *name, const char **text, size_t *len)
{
	const char *p = bundle;
	size_t tl = strlen(PART_TAG), nl = strlen(name);

	while (p != NULL && strncmp(p, PART_TAG, tl) == 0) {
		const char *nm = p + tl, *eol = strchr(nm, '\n'), *paren;
		unsigned long long n;
		char *end;

		if (eol == NULL)
			break;
		paren = eol;
		while (paren > nm && paren[-1] != '(')
			paren--;
		if (paren <= nm + 1)
			break;
		n = strtoull(paren, &end, 10);
		if (strncmp(end, " bytes)", 7) != 0 || strlen(eol + 1) < n)
			break;
		if ((size_t)(paren - 2 - nm) == nl && strncmp(nm, name, nl) == 0) {
			*text = eol + 1;
			*len = (size_t)n;
			return 0;
		}
		p = eol + 1 + n;
		if (*p == '\n')
			p++;
	}
	return FR_ENOTFOUND;
}

/* The text of path from src: malloc'd for the disk (in *own), borrowed
 * from the bundle. */
static int
src_text(const struct src *src, const char *path, const char **text, size_t *len,
	 char **own, char *err, size_t errlen)
{
	int rc;

	*own = NULL;
	if (src->bundle == NULL) {
		rc = fio_read_text(path, "a configuration file", (size_t)1 << 20, own, len,
				   err, errlen);
		*text = *own;
		return rc;
	}
	if (bundle_part(src->bundle, path, text, len) == 0)
		return 0;
	if (err != NULL && errlen > 0)
		snprintf(err, errlen, "%s: not in the stored scene (expected a part "
			 "\"" PART_TAG "%s (N bytes)\")", path, path);
	return FR_EIO;
}

static int
find_base(const char *path, const char *text, size_t len, char *out, size_t n, char *err,
	  size_t errlen)
{
	struct base_find b = { out, n };
	char dummy[FR_ERRLEN];

	out[0] = '\0';
	if (err == NULL || errlen == 0) {
		err = dummy;
		errlen = sizeof(dummy);
	}
	return conf_load_text(path, text, len, NULL, 0, &b, base_other, NULL, err, errlen);
}

/* Only a regular file is a scene: a FIFO would block the open, and a
 * device (/dev/zero) never ends.  stat() does neither. */
static int
check_regular(const char *path, char *err, size_t errlen)
{
	struct stat sb;

	if (stat(path, &sb) < 0) {
		if (err != NULL && errlen > 0)
			snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
		return FR_EIO;
	}
	if (!S_ISREG(sb.st_mode)) {
		if (err != NULL && errlen > 0)
			snprintf(err, errlen, "%s: not a regular file (expected a scene file)",
				 path);
		return FR_EIO;
	}
	return 0;
}

static int load_depth(struct scene *s, const struct src *src, const char *path, int depth,
		      char *err, size_t errlen);

/* The path of the base named in path's [scene], relative to path's
 * directory (absolute: as written). */
static void
base_path(const char *path, const char *base, char *bpath, size_t n)
{
	const char *slash = strrchr(path, '/');

	if (base[0] == '/')
		slash = NULL;
	snprintf(bpath, n, "%.*s%s", slash ? (int)(slash - path + 1) : 0, path, base);
}

/* The base named in path's [scene]; an error inside it is reported as
 * this file's key. */
static int
load_base(struct scene *s, const struct src *src, const char *path, const char *base,
	  int depth, char *err, size_t errlen)
{
	char bpath[800], inner[FR_ERRLEN];
	int rc;

	if (depth >= 4) {
		if (err != NULL && errlen > 0)
			snprintf(err, errlen, "%s: [scene] base = %s: bases nested "
				 "deeper than 4 (a loop?)", path, base);
		return FR_ERANGE;
	}
	base_path(path, base, bpath, sizeof bpath);
	rc = load_depth(s, src, bpath, depth + 1, err, errlen);
	if (rc < 0 && err != NULL && errlen > 0) {
		snprintf(inner, sizeof(inner), "%s", err);
		snprintf(err, errlen, "%s: [scene] base = %s: %s", path, base, inner);
	}
	return rc;
}

static int
load_depth(struct scene *s, const struct src *src, const char *path, int depth, char *err,
	   size_t errlen)
{
	struct wrap w;
	char *text = NULL, *own = NULL, base[256];
	const char *in;
	size_t len;
	int rc;

	if (s == NULL || path == NULL)
		return FR_EINVAL;
	scene_defaults(s);
	if (strlen(path) >= sizeof(s->path)) {
		if (err != NULL && errlen > 0)
			snprintf(err, errlen, "%.*s...: scene path longer than %zu bytes",
				 64, path, sizeof(s->path) - 1);
		return FR_EINVAL;
	}
	/* conf_load calls a missing file "not found"; for a scene it is I/O */
	if (src->bundle == NULL && (rc = check_regular(path, err, errlen)) < 0)
		return rc;
	/* Read once: the base lookup and the parse see the same text. */
	if ((rc = src_text(src, path, &in, &len, &own, err, errlen)) < 0)
		return rc == FR_ENOTFOUND ? FR_EIO : rc;
	if ((rc = find_base(path, in, len, base, sizeof(base), err, errlen)) < 0) {
		rc = rc == FR_ENOTFOUND ? FR_EIO : rc;
		goto out;
	}
	if (base[0] != '\0' && (rc = load_base(s, src, path, base, depth, err, errlen)) < 0)
		goto out;
	snprintf(s->path, sizeof(s->path), "%s", path);
	wrap_in(&w, s);
	rc = conf_load_text(path, in, len, keys, NKEYS, &w, sched_other, &text, err, errlen);
	if (rc < 0)
		goto out;
	wrap_out(s, &w);
	rc = sched_finish(s, &w.raw, err, errlen);
	if (rc < 0)
		goto out;
	rc = validate(s, text, err, errlen);
	if (rc == 0 && depth == 0)
		rc = resolve_auto(s, text, err, errlen);
out:
	free(text);
	free(own);
	return rc;
}

int
scene_load(struct scene *s, const char *path, char *err, size_t errlen)
{
	struct src src = { NULL };

	return load_depth(s, &src, path, 0, err, errlen);
}

int
scene_load_text(struct scene *s, const char *path, const char *bundle, char *err,
		size_t errlen)
{
	struct src src = { bundle };

	if (bundle == NULL)
		return FR_EINVAL;
	return load_depth(s, &src, path, 0, err, errlen);
}

/* Append one part to *buf (size *len). */
static int
add_part(char **buf, size_t *len, const char *path, const char *text, size_t n)
{
	size_t hl = strlen(PART_TAG) + strlen(path) + 40;
	char *p = realloc(*buf, *len + hl + n + 2);
	int h;

	if (p == NULL)
		return FR_ENOMEM;
	*buf = p;
	h = snprintf(p + *len, hl, PART_TAG "%s (%zu bytes)\n", path, n);
	*len += (size_t)h;
	memcpy(p + *len, text, n);
	*len += n;
	p[(*len)++] = '\n';
	p[*len] = '\0';
	return 0;
}

int
scene_bundle(const char *path, char **out, char *err, size_t errlen)
{
	struct src disk = { NULL };
	char cur[800], base[256], *buf = NULL, *own = NULL;
	const char *in;
	size_t len = 0, n;
	int rc = 0;

	if (out == NULL || path == NULL)
		return FR_EINVAL;
	*out = NULL;
	snprintf(cur, sizeof cur, "%s", path);
	for (int depth = 0; depth <= 4; depth++) {
		if ((rc = check_regular(cur, err, errlen)) < 0 ||
		    (rc = src_text(&disk, cur, &in, &n, &own, err, errlen)) < 0 ||
		    (rc = find_base(cur, in, n, base, sizeof base, err, errlen)) < 0)
			break;
		if (strchr(cur, '\n') != NULL) {
			if (err != NULL && errlen > 0)
				snprintf(err, errlen, "scene path contains a newline");
			rc = FR_EINVAL;
			break;
		}
		if ((rc = add_part(&buf, &len, cur, in, n)) < 0) {
			if (err != NULL && errlen > 0)
				snprintf(err, errlen, "%s: out of memory", cur);
			break;
		}
		free(own);
		own = NULL;
		if (base[0] == '\0') {
			*out = buf;
			return 0;
		}
		{
			char next[sizeof cur];

			base_path(cur, base, next, sizeof next);
			memcpy(cur, next, sizeof cur);
		}
	}
	if (rc == 0) {
		if (err != NULL && errlen > 0)
			snprintf(err, errlen, "%s: bases nested deeper than 4 (a loop?)", path);
		rc = FR_ERANGE;
	}
	free(own);
	free(buf);
	return rc < 0 ? rc : FR_EINVAL;
}

int
scene_bundle_own(const char *bundle, const char **text, size_t *len)
{
	const char *eol;

	if (bundle == NULL || strncmp(bundle, PART_TAG, strlen(PART_TAG)) != 0 ||
	    (eol = strchr(bundle, '\n')) == NULL)
		return FR_ENOTFOUND;
	{
		const char *nm = bundle + strlen(PART_TAG), *paren = eol;
		char name[800];

		while (paren > nm && paren[-1] != '(')
			paren--;
		if (paren <= nm + 1 || (size_t)(paren - 2 - nm) >= sizeof name)
			return FR_ENOTFOUND;
		memcpy(name, nm, (size_t)(paren - 2 - nm));
		name[paren - 2 - nm] = '\0';
		return bundle_part(bundle, name, text, len);
	}
}

uint64_t
scene_hash64(const char *text)
{
	uint64_t h = 0xcbf29ce484222325ULL;   /* FNV-1a, 64-bit */

	for (const unsigned char *p = (const unsigned char *)text; p != NULL && *p; p++) {
		h ^= *p;
		h *= 0x100000001b3ULL;
	}
	return h;
}

int
scene_set(struct scene *s, const char *section, const char *key,
	  const char *value, char *err, size_t errlen)
{
	struct wrap w;
	int rc;

	if (s == NULL || section == NULL || key == NULL || value == NULL)
		return FR_EINVAL;
	if (strcmp(section, "schedule") == 0 || strncmp(section, "stage ", 6) == 0)
		return sched_set(s, section, key, value, err, errlen);
	wrap_in(&w, s);
	rc = conf_set(keys, NKEYS, &w, section, key, value, err, errlen);
	if (rc < 0)
		return rc;
	wrap_out(s, &w);
	/* a new tolerance undoes auto's last choice: scene_resolve_auto makes
	 * the next (every rung sets all the knobs it chose) */
	if (strcmp(section, "numerics") == 0 && s->auto_note[0] != '\0'
	    && (strcmp(key, "tolerance") == 0 || strcmp(key, "accuracy_for") == 0)) {
		s->fidelity = FID_AUTO;
		s->auto_note[0] = '\0';
	}
	return 0;
}

int
scene_resolve_auto(struct scene *s, char *err, size_t errlen)
{
	if (s == NULL)
		return FR_EINVAL;
	return resolve_auto(s, NULL, err, errlen);
}

const char *
scene_domain_name(int d)
{
	if (d < 0 || (size_t)d >= sizeof(domains) / sizeof(domains[0]) - 1)
		return "?";
	return domains[d];
}

const char *
scene_fidelity_name(int f)
{
	if (f < 0 || (size_t)f >= sizeof(fidelities) / sizeof(fidelities[0]) - 1)
		return "?";
	return fidelities[f];
}
