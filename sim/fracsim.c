/* fracsim.c -- the physics on the command line: run a scene's schedule,
 * validate the calibration against the paper (sim/PHYSICS.md §7), sweep keys.
 *
 * Verbs are rows of one table { name, args, help, fn }; adding one is one
 * row.  `fracsim help` prints the table, main() dispatches on it, each
 * verb's usage message is its row, and README.md's usage block holds the
 * same lines (tests/integration/test_usage.py compares them both ways). */
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stddef.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>
#include "scene.h"
#include "plan.h"
#include "tier.h"
#include "calib.h"
#include "analytic.h"
#include "stress.h"
#include "vtable.h"
#include "err.h"
#include "util.h"
#include "par.h"
#include "serve.h"
#include "dem/dem_bench.h"
#include "dem/dem_cell.h"
#include "accuracy.h"
#include "fileio.h"

#define UM2CM 1e-14             /* m3 per um2.cm */
#define DARCY 9.869233e-13      /* m2 */

struct verb {
	const char *name;
	const char *args;       /* after the name; TIER stands for the registry's tiers */
	const char *help;       /* one line */
	int (*fn)(int argc, char **argv);
};

static void verb_usage(FILE *fp, const char *name);

struct run_opts {
	const char *scene;
	const struct sim_tier_ops *tier;        /* NULL: the scene's */
	bool json, explain, csv, profile, progress;
	const char *vtk;                        /* --vtk DIR: a grain tier's snapshots */
	const char *noskip[PM_COUNT];           /* --no-skip RULE, repeatable */
	int n_noskip;
};

/* --fidelity NAME: a registered tier ("auto": the default one). */
static int
parse_tier(const char *v, const struct sim_tier_ops **t)
{
	char err[FR_ERRLEN];

	if (sim_tier_lookup(v, t, err, sizeof(err)) < 0) {
		fprintf(stderr, "fracsim: --fidelity: %s\n", err);
		return FR_EINVAL;
	}
	return 0;
}

/* Load a scene and apply KEY=VALUE overrides ("fines.damage=0.1 m3/kg",
 * "stage 2.flow=100 mL/min"). */
static int
load_scene(struct scene *s, const char *path, char *err, size_t n)
{
	int rc = scene_load(s, path, err, n);

	if (rc < 0)
		fprintf(stderr, "fracsim: %s\n", err);
	return rc;
}

static int
set_key(struct scene *s, const char *kv, char *err, size_t n)
{
	char sec[64], key[64];
	const char *eq = strchr(kv, '='), *dot = eq ? memchr(kv, '.', (size_t)(eq - kv)) : NULL;
	int rc;

	if (dot == NULL || eq == NULL || dot > eq || (size_t)(dot - kv) >= sizeof(sec)
	    || (size_t)(eq - dot - 1) >= sizeof(key)) {
		snprintf(err, n, "'%s': expected SECTION.KEY=VALUE", kv);
		return FR_EPARSE;
	}
	snprintf(sec, sizeof(sec), "%.*s", (int)(dot - kv), kv);
	snprintf(key, sizeof(key), "%.*s", (int)(eq - dot - 1), dot + 1);
	rc = scene_set(s, sec, key, eq + 1, err, n);
	if (rc < 0 || (rc = scene_validate(s, err, n)) < 0)
		return rc;
	return scene_resolve_auto(s, err, n);
}

static void
print_text(const struct scene *s, const struct plan_stage *r, const double *prof)
{
	printf("scene: %s (%d stages)\n", s->path, s->sched.n);
	if (s->auto_note[0] != '\0')
		printf("fidelity: %s\n", s->auto_note);
	printf("stage  stress  flow    visc    kw       k       width   embed/face front dp       loss  sigma_mean sigma_max@x   retained deposit out    eroded\n");
	printf("       MPa     mL/min  mPa.s   um2.cm   D       mm      um        %%L    kPa      %%     kg/m3      kg/m3@mm      mg       mg      mg     mg\n");
	for (int i = 0; i < s->sched.n; i++) {
		const struct cell_obs *o = &r[i].obs;
		const struct scene_stage *st = &s->sched.st[i];

		printf("%-6d %-7.4g %-7.4g %-7.4g %-8.4g %-7.4g %-7.4g %-9.4g %-5.3g %-8.4g %-5.3g %-10.4g %.4g@%-7.3g %-8.4g %-7.3g %-6.3g %.3g\n",
		       i + 1, st->stress / 1e6, st->flow * 6e7, o->viscosity * 1e3,
		       o->conductivity / UM2CM, o->k_eff / DARCY, o->width * 1e3,
		       o->embed * 1e6, 100 * o->front / s->length, o->dp / 1e3,
		       100 * r[i].loss, r[i].sigma_mean, r[i].sigma_max,
		       r[i].x_sigma_max * 1e3, o->m_ret * 1e6, o->m_deposit * 1e6,
		       o->m_out * 1e6, o->m_eroded * 1e6);
	}
	if (prof == NULL)
		return;
	printf("retained fines after stage %d:\nx_mm,sigma_kg_m3\n", s->sched.n);
	for (int i = 0; i < s->cells; i++)
		printf("%.6g,%.6g\n", 1e3 * s->length * (i + 0.5) / s->cells, prof[i]);
}

static void
print_json(const struct scene *s, const struct plan_stage *r,
	   const struct sim_tier_ops *t, const double *prof)
{
	printf("{\"scene\": \"%s\", \"fidelity\": \"%s\", ", s->path, t->name);
	if (s->auto_note[0] != '\0')
		printf("\"auto\": \"%s\", ", s->auto_note);     /* no quotes in it */
	printf("\"stages\": [");
	for (int i = 0; i < s->sched.n; i++) {
		const struct cell_obs *o = &r[i].obs;
		const struct scene_stage *st = &s->sched.st[i];

		printf("%s\n {\"index\": %d, \"stress_MPa\": %.10g, \"flow_mL_min\": %.10g, "
		       "\"viscosity_mPas\": %.10g, \"conductivity_um2cm\": %.10g, "
		       "\"permeability_D\": %.10g, \"k_clean_D\": %.10g, \"width_mm\": %.10g, "
		       "\"embedment_per_face_um\": [%.10g, %.10g], \"front_m\": %.10g, "
		       "\"front_frac\": %.10g, \"dp_kPa\": %.10g, \"loss\": %.10g, "
		       "\"sigma_mean_kg_m3\": %.10g, \"sigma_max_kg_m3\": %.10g, "
		       "\"x_sigma_max_m\": %.10g, \"m_in_kg\": %.10g, \"m_retained_kg\": %.10g, "
		       "\"m_deposit_kg\": %.10g, \"m_out_kg\": %.10g, \"m_eroded_kg\": %.10g, "
		       "\"m_suspended_kg\": %.10g, \"work\": {\"steps\": %.10g, "
		       "\"dem_steps\": %.10g, \"grain_steps\": %.10g, \"slab_contacts\": %.10g, "
		       "\"flow_solves\": %.10g, "
		       "\"parcel_steps\": %.10g, \"parcel_moves\": %.10g, "
		       "\"marched\": %.10g}}",
		       i ? "," : "", i + 1, st->stress / 1e6, st->flow * 6e7,
		       o->viscosity * 1e3, o->conductivity / UM2CM, o->k_eff / DARCY,
		       o->k_clean / DARCY, o->width * 1e3, o->embed * 1e6, o->embed * 1e6,
		       o->front, o->front / s->length, o->dp / 1e3, r[i].loss,
		       r[i].sigma_mean, r[i].sigma_max, r[i].x_sigma_max, o->m_in,
		       o->m_ret, o->m_deposit, o->m_out, o->m_eroded, o->m_susp, r[i].steps,
		       r[i].tally.dem_steps, r[i].tally.grain_steps, r[i].tally.slab_contacts,
		       r[i].tally.flow_solves, r[i].tally.parcel_steps, r[i].tally.parcel_moves,
		       r[i].tally.marched);
	}
	printf("\n], \"profile\": {\"stage\": %d, \"x_m\": [", s->sched.n);
	for (int i = 0; i < s->cells; i++)
		printf("%s%.10g", i ? ", " : "", s->length * (i + 0.5) / s->cells);
	printf("], \"sigma_kg_m3\": [");
	for (int i = 0; i < s->cells; i++)
		printf("%s%.10g", i ? ", " : "", prof[i]);
	printf("]}}\n");
}

/* Common options: --fidelity T, --json, --explain, --csv; the rest is left
 * in argv for the verb (returns the number of positional arguments). */
static int
options(int argc, char **argv, struct run_opts *o, char **pos, int maxpos)
{
	int np = 0;

	memset(o, 0, sizeof(*o));
	o->tier = NULL;         /* the scene's [numerics] fidelity */
	for (int i = 0; i < argc; i++) {
		if (strcmp(argv[i], "--fidelity") == 0 && i + 1 < argc) {
			if (parse_tier(argv[++i], &o->tier) < 0)
				return FR_EINVAL;
		} else if (strcmp(argv[i], "--json") == 0)
			o->json = true;
		else if (strcmp(argv[i], "--explain") == 0)
			o->explain = true;
		else if (strcmp(argv[i], "--csv") == 0)
			o->csv = true;
		else if (strcmp(argv[i], "--profile") == 0)
			o->profile = true;
		else if (strcmp(argv[i], "--progress") == 0)
			o->progress = true;
		else if (strcmp(argv[i], "--vtk") == 0 && i + 1 < argc)
			o->vtk = argv[++i];
		else if (strcmp(argv[i], "--no-skip") == 0 && i + 1 < argc) {
			/* a rule named twice is forced once; more names than rules
			 * cannot all be rules */
			if (o->n_noskip == PM_COUNT) {
				fprintf(stderr, "fracsim: --no-skip %s: more than %d rules named\n",
					argv[i + 1], PM_COUNT);
				return FR_EINVAL;
			}
			o->noskip[o->n_noskip++] = argv[++i];
		} else if (np < maxpos)
			pos[np++] = argv[i];
		else {
			fprintf(stderr, "fracsim: unexpected argument '%s'\n", argv[i]);
			return FR_EINVAL;
		}
	}
	return np;
}

/* tier NULL: the scene's.  A scene asking for a tier that is not built
 * says so whenever the stand-in answers (not when --fidelity chose
 * another). */
static int
run_scene_to(FILE *ef, const struct scene *s, const struct sim_tier_ops *tier,
	     struct plan *p, struct plan_stage *r, double *profile,
	     const char *const *noskip, int n_noskip)
{
	char err[FR_ERRLEN] = "";
	const char *missing;
	const struct sim_tier_ops *asked = sim_tier_for_scene(s, &missing);
	int rc;

	if (tier == NULL)
		tier = asked;
	if (missing != NULL && tier == asked) {
		fprintf(ef, "fracsim: %s: [numerics] fidelity = %s: that tier "
			"is not built yet; the %s tier answers\n", s->path,
			missing, tier->name);
	}
	plan_make(p, s);
	for (int i = 0; i < n_noskip; i++)
		if ((rc = plan_no_skip(p, noskip[i], tier, err, sizeof(err))) < 0) {
			fprintf(ef, "fracsim: --no-skip: %s\n", err);
			return rc;
		}
	rc = plan_run(s, p, tier, r, profile, err, sizeof(err));
	if (rc < 0)
		fprintf(ef, "fracsim: %s\n", err);
	/* the adaptive step says so: the run asked for a step the tier could
	 * not take, and it took shorter ones (the tally's retries are cumulative) */
	for (int i = 0; rc == 0 && i < s->sched.n; i++)
		if (r[i].tally.retries > 0) {
			fprintf(ef, "fracsim: note: %s: the %s tier shortened its step (%.0f "
				"retries, the first in stage %d): %s\n", s->path[0] ? s->path
				: "scene", tier->name, r[s->sched.n - 1].tally.retries, i + 1,
				r[i].tally.retry);
			break;
		}
	return rc;
}

/* The messages on stderr; a sweep's case writes them into its own record. */
static int
run_scene(const struct scene *s, const struct sim_tier_ops *tier,
	  struct plan *p, struct plan_stage *r, double *profile)
{
	return run_scene_to(stderr, s, tier, p, r, profile, NULL, 0);
}

/* --vtk DIR must be a directory we can write into. */
static int
vtk_dir_ok(const char *dir)
{
	struct stat st;

	if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode) || access(dir, W_OK) != 0) {
		fprintf(stderr, "fracsim: --vtk '%s': %s (expected a writable directory)\n",
			dir, errno ? strerror(errno) : "not a directory");
		return FR_EINVAL;
	}
	return 0;
}

static int
cmd_run(int argc, char **argv)
{
	struct run_opts o;
	struct scene s;
	struct plan p;
	struct plan_stage r[SCENE_MAX_STAGES];
	char *pos[1], err[FR_ERRLEN] = "";
	double *prof;
	int np = options(argc, argv, &o, pos, 1);

	if (np != 1) {
		verb_usage(stderr, "run");
		return 2;
	}
	if (load_scene(&s, pos[0], err, sizeof(err)) < 0)
		return 1;
	if (o.tier == NULL)
		o.tier = sim_tier_for_scene(&s, NULL);
	if (o.vtk != NULL && o.tier != sim_tier_find("dem") && o.tier != sim_tier_find("cfd-dem")) {
		fprintf(stderr, "fracsim: --vtk %s: only the dem and cfd-dem tiers have grains "
			"to write (this run's tier: %s)\n", o.vtk, o.tier->name);
		return 2;
	}
	if (o.vtk != NULL && vtk_dir_ok(o.vtk) < 0)
		return 1;
	/* every --no-skip a rule of this run's tier, before anything runs */
	for (int i = 0; i < o.n_noskip; i++) {
		memset(&p, 0, sizeof(p));
		if (plan_no_skip(&p, o.noskip[i], o.tier, err, sizeof(err)) < 0) {
			fprintf(stderr, "fracsim: --no-skip: %s\n", err);
			return 2;
		}
	}
	/* the grain tiers' per-stage reports (stderr under --json) and
	 * snapshots; cfd-dem's progress bar on stderr: from the start with
	 * --progress, or on a terminal once the run has taken a second (so a
	 * quick run or a pipe gets none) */
	sim_tier_dem_outputs(o.json ? stderr : stdout, o.vtk);
	sim_tier_cfddem_outputs(o.json ? stderr : stdout, o.vtk,
				o.progress || isatty(STDERR_FILENO) ? stderr : NULL,
				o.progress ? 0.0 : 1.0);
	prof = calloc((size_t)s.cells, sizeof(double));
	if (prof == NULL || run_scene_to(stderr, &s, o.tier, &p, r, prof, o.noskip,
					 o.n_noskip) < 0) {
		free(prof);
		return 1;
	}
	if (o.explain && s.auto_note[0] != '\0')
		fprintf(o.json ? stderr : stdout, "fidelity %s\n", s.auto_note);
	if (o.explain) {
		FILE *ef = o.json ? stderr : stdout;

		plan_print(&p, o.tier, ef);
		/* the work each stage took, counted, so a skip's saving shows */
		fprintf(ef, "work (stage: planner steps, DEM steps, grain-steps, plastic slab "
			"contact-steps, flow solves, parcel sub-steps, parcel "
			"moves, marched steps):\n");
		for (int i = 0; i < s.sched.n; i++)
			fprintf(ef, "  %d: %.0f %.0f %.4g %.4g %.0f %.0f %.0f %.0f\n", i + 1,
				r[i].steps, r[i].tally.dem_steps, r[i].tally.grain_steps,
				r[i].tally.slab_contacts, r[i].tally.flow_solves,
				r[i].tally.parcel_steps, r[i].tally.parcel_moves,
				r[i].tally.marched);
	}
	if (o.json)
		print_json(&s, r, o.tier, prof);
	else
		print_text(&s, r, o.profile ? prof : NULL);
	free(prof);
	return 0;
}

/* ---- sweep ---- */

#define MAX_VARY 4
#define MAX_VALS 32

struct vary {
	char key[128];          /* "fines.size" */
	char val[MAX_VALS][64];
	int n;
};

static int
parse_vary(const char *arg, struct vary *v)
{
	const char *eq = strchr(arg, '=');
	char buf[2048], *tok, *save = NULL, *p;

	if (eq == NULL || (size_t)(eq - arg) >= sizeof(v->key) || strlen(eq) >= sizeof(buf)) {
		fprintf(stderr, "fracsim: --vary '%s': expected SECTION.KEY=v1,v2,...\n", arg);
		return FR_EPARSE;
	}
	snprintf(v->key, sizeof(v->key), "%.*s", (int)(eq - arg), arg);
	snprintf(buf, sizeof(buf), "%s", eq + 1);
	v->n = 0;
	for (p = buf; (tok = strtok_r(p, ",", &save)) != NULL; p = NULL) {
		while (*tok == ' ')
			tok++;
		if (v->n == MAX_VALS || strlen(tok) >= sizeof(v->val[0])) {
			fprintf(stderr, "fracsim: --vary %s: at most %d values of < 64 "
				"characters\n", v->key, MAX_VALS);
			return FR_ERANGE;
		}
		snprintf(v->val[v->n++], sizeof(v->val[0]), "%s", tok);
	}
	return v->n > 0 ? 0 : FR_EPARSE;
}

static void
csv_row(FILE *fp, const struct scene *s, const struct vary *v, int nv, const int *ix,
	int stage, const struct plan_stage *r)
{
	const struct cell_obs *o = &r->obs;
	const struct scene_stage *st = &s->sched.st[stage];

	for (int k = 0; k < nv; k++)
		fprintf(fp, "\"%s\",", v[k].val[ix[k]]);
	fprintf(fp, "%d,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n",
		stage + 1, st->stress / 1e6, st->flow * 6e7, o->viscosity * 1e3,
		o->conductivity / UM2CM, o->k_eff / DARCY, o->width * 1e3,
		o->embed * 1e6, o->front / s->length, o->dp / 1e3, r->loss,
		o->m_ret * 1e6, o->m_deposit * 1e6, o->m_out * 1e6);
}

#define MAX_CELLS 10000         /* scene_validate's limit on [numerics] cells */

/* A sweep as a map of cases (par.h): case i is one combination, the last
 * --vary varying fastest, so its rows depend on i alone and the output is
 * the same on any number of ranks. */
struct sweep {
	const struct scene *base;
	const struct vary *v;
	int nv, all;
	const struct run_opts *o;
	double *prof;           /* MAX_CELLS, this rank's */
};

/* Case i's value indices: i in mixed radix, the last key the fastest. */
static void
sweep_ix(const struct sweep *w, size_t i, int *ix)
{
	for (int k = w->nv - 1; k >= 0; k--) {
		ix[k] = (int)(i % (size_t)w->v[k].n);
		i /= (size_t)w->v[k].n;
	}
}

/* "stage 2.flow=100 mL/min, fines.damage=0.05 m3/kg": a failed case's name. */
static void
sweep_name(FILE *fp, const struct sweep *w, const int *ix)
{
	for (int k = 0; k < w->nv; k++)
		fprintf(fp, "%s%s=%s", k ? ", " : "", w->v[k].key, w->v[k].val[ix[k]]);
}

/* One combination: set the keys, run, write its rows to out. */
static int
sweep_case(void *ctx, size_t i, FILE *out, FILE *ef)
{
	const struct sweep *w = ctx;
	struct scene s = *w->base;
	struct plan p;
	struct plan_stage r[SCENE_MAX_STAGES];
	char err[FR_ERRLEN] = "";
	int ix[MAX_VARY];

	sweep_ix(w, i, ix);
	for (int k = 0; k < w->nv; k++) {
		char kv[256];

		snprintf(kv, sizeof(kv), "%s=%s", w->v[k].key, w->v[k].val[ix[k]]);
		if (set_key(&s, kv, err, sizeof(err)) < 0) {
			fprintf(ef, "fracsim: sweep ");
			sweep_name(ef, w, ix);
			fprintf(ef, ": %s\n", err);
			return FR_EINVAL;
		}
	}
	if (run_scene_to(ef, &s, w->o->tier, &p, r, w->prof, NULL, 0) < 0) {
		fprintf(ef, "fracsim: sweep ");
		sweep_name(ef, w, ix);
		fprintf(ef, ": the run failed (above)\n");
		return FR_EINVAL;
	}
	if (!w->o->profile) {
		for (int k = w->all ? 0 : s.sched.n - 1; k < s.sched.n; k++)
			csv_row(out, &s, w->v, w->nv, ix, k, &r[k]);
		return 0;
	}
	for (int c = 0; c < s.cells; c++) {
		for (int k = 0; k < w->nv; k++)
			fprintf(out, "\"%s\",", w->v[k].val[ix[k]]);
		fprintf(out, "%.6g,%.6g\n", 1e3 * s.length * (c + 0.5) / s.cells, w->prof[c]);
	}
	return 0;
}

/* Bad input before any output: each KEY=VALUE must be a key the scene has,
 * with a value it parses, on the base scene.  (Whether a combination is a
 * valid scene is the case's to say: two values may only clash together.) */
static int
sweep_check(const struct scene *base, const struct vary *v, int nv)
{
	char err[FR_ERRLEN] = "", sec[64];

	for (int k = 0; k < nv; k++) {
		const char *dot = strchr(v[k].key, '.');

		if (dot == NULL || (size_t)(dot - v[k].key) >= sizeof(sec) || dot[1] == '\0') {
			fprintf(stderr, "fracsim: --vary %s: expected SECTION.KEY=v1,v2,...\n",
				v[k].key);
			return FR_EPARSE;
		}
		snprintf(sec, sizeof(sec), "%.*s", (int)(dot - v[k].key), v[k].key);
		for (int j = 0; j < v[k].n; j++) {
			struct scene s = *base;

			if (strlen(v[k].key) + strlen(v[k].val[j]) + 2 > 256) {
				fprintf(stderr, "fracsim: --vary %s: value too long\n", v[k].key);
				return FR_EINVAL;
			}
			if (scene_set(&s, sec, dot + 1, v[k].val[j], err, sizeof(err)) < 0) {
				fprintf(stderr, "fracsim: --vary %s=%s: %s\n", v[k].key,
					v[k].val[j], err);
				return FR_EINVAL;
			}
		}
	}
	return 0;
}

static int
cmd_sweep(int argc, char **argv)
{
	struct run_opts o;
	struct vary v[MAX_VARY];
	struct scene base;
	struct sweep w;
	struct par_result res;
	char *pos[1], err[FR_ERRLEN] = "", *rest[64];
	int nv = 0, nr = 0, all = 0, np, rc;
	size_t n = 1;

	for (int i = 0; i < argc; i++) {
		if (strcmp(argv[i], "--vary") == 0 && i + 1 < argc) {
			if (nv == MAX_VARY || parse_vary(argv[++i], &v[nv++]) < 0)
				return 2;
		} else if (strcmp(argv[i], "--stages") == 0)
			all = 1;
		else if (nr < 64)
			rest[nr++] = argv[i];
	}
	np = options(nr, rest, &o, pos, 1);
	if (np != 1 || nv == 0) {
		verb_usage(stderr, "sweep");
		return 2;
	}
	if (load_scene(&base, pos[0], err, sizeof(err)) < 0)
		return 1;
	if (sweep_check(&base, v, nv) < 0)
		return 2;
	for (int k = 0; k < nv; k++)
		n *= (size_t)v[k].n;
	w = (struct sweep){ .base = &base, .v = v, .nv = nv, .all = all, .o = &o,
			    .prof = calloc(MAX_CELLS, sizeof(double)) };
	if (w.prof == NULL)
		return 1;
	for (int k = 0; k < nv; k++)
		printf("\"%s\",", v[k].key);
	printf(o.profile ? "x_mm,sigma_kg_m3\n" : "stage,stress_MPa,flow_mL_min,"
	       "viscosity_mPas,conductivity_um2cm,permeability_D,width_mm,embed_um,"
	       "front_frac,dp_kPa,loss,retained_mg,deposit_mg,out_mg\n");
	rc = par_map(n, sweep_case, &w, "fracsim sweep", stdout, stderr, &res);
	free(w.prof);
	if (rc == 0 && res.failed > 0 && par_rank() == 0)
		fprintf(stderr, "fracsim sweep: %zu of %zu combinations failed (the first: "
			"case %zu); the others' rows are written\n", res.failed, n,
			res.first_failed);
	return rc < 0 || res.failed > 0 ? 1 : 0;
}

/* ---- validate (sim/PHYSICS.md §7) ---- */

struct vctx {
	const char *dir;
	const struct sim_tier_ops *tier;
	const char *cur;        /* the target being run ("V5"), for a refused run's row */
	struct vtable t;        /* its rows (vtable.h) */
};

/* Run dir/file with overrides kv[] (NULL-terminated); r gets every stage. */
static int
vrun(struct vctx *v, const char *file, const char *const *kv,
     struct plan_stage *r, int *n)
{
	struct scene s;
	struct plan p;
	char path[1024], err[FR_ERRLEN] = "";

	snprintf(path, sizeof(path), "%s/%s", v->dir, file);
	if (load_scene(&s, path, err, sizeof(err)) < 0)
		return FR_EIO;
	for (int i = 0; kv != NULL && kv[i] != NULL; i++)
		if (set_key(&s, kv[i], err, sizeof(err)) < 0) {
			fprintf(stderr, "fracsim: %s: %s: %s\n", path, kv[i], err);
			return FR_EINVAL;
		}
	if (run_scene(&s, v->tier, &p, r, NULL) < 0)
		return FR_EINVAL;
	if (n != NULL)
		*n = s.sched.n;
	return 0;
}

/* The filtration coefficient (1/m) of a retained profile sig at n equal
 * cells over [0, L]: the lambda of c0 exp(-lambda x) with the profile's
 * mean depth, from x_mean = 1/lambda - L / (e^(lambda L) - 1) (the mean of
 * an exponential cut at L; bisection in lambda L).  The moment fit takes
 * every cell by its mass, so empty cells far down need no logarithm.
 * NAN with nothing retained. */
static double
fit_lambda(const double *sig, int n, double L)
{
	double m = 0, mx = 0, lo = -60, hi = 60;

	for (int i = 0; i < n; i++) {
		m += sig[i];
		mx += sig[i] * (i + 0.5) * L / n;
	}
	if (!(m > 0))
		return NAN;
	mx /= m * L;            /* the mean depth over L, in (0, 1) */
	for (int k = 0; k < 200; k++) {
		double a = 0.5 * (lo + hi);
		/* mean of e^(-a t) on [0, 1]; 1/2 at a = 0; falls with a */
		double f = fabs(a) < 1e-6 ? 0.5 - a / 12 : 1 / a - 1 / expm1(a);
		if (f > mx)
			lo = a;
		else
			hi = a;
	}
	return 0.5 * (lo + hi) / L;
}

static int
sgn(double x)
{
	return (x > 0) - (x < 0);
}

/* Last stage of a scene with overrides, or NULL with a failed row for the
 * target being run: a run the tier refused is shown in the table (its
 * reason went to stderr), so the rows that did run are still printed and
 * the reader sees which target has no answer. */
static const struct plan_stage *
vlast(struct vctx *v, const char *file, const char *const *kv, struct plan_stage *r)
{
	int n = 0;
	char what[64];

	if (vrun(v, file, kv, r, &n) < 0) {
		snprintf(what, sizeof(what), "%s%s%s", file, kv && kv[0] ? " with " : "",
			 kv && kv[0] ? kv[0] : "");
		vt_refused(&v->t, v->cur ? v->cur : "?", what);
		return NULL;
	}
	return &r[n - 1];
}

/* Run dir/file as vrun does, keeping what a refused run got to: r zeroed
 * first, so the stages after the refused one stay zero; *last the refused
 * (or last) stage, *lift 1 when it was refused for p_out + dp above its
 * closure stress (the planner's check, which it makes on that stage's
 * observation).  0, or the run's error. */
static int
vrun_upto(struct vctx *v, const char *file, struct plan_stage *r, int *last, int *lift,
	  double *stress)
{
	static const struct plan_stage zero;
	struct scene s;
	struct plan p;
	char path[1024], err[FR_ERRLEN] = "";
	int rc;

	*last = 0;
	*lift = 0;
	*stress = 0;
	snprintf(path, sizeof(path), "%s/%s", v->dir, file);
	if (load_scene(&s, path, err, sizeof(err)) < 0)
		return FR_EIO;
	memset(r, 0, SCENE_MAX_STAGES * sizeof(*r));
	rc = run_scene(&s, v->tier, &p, r, NULL);
	*last = s.sched.n - 1;
	*lift = 0;
	if (rc < 0) {
		while (*last > 0 && !memcmp(&r[*last], &zero, sizeof(zero)))
			--*last;
		const struct scene_stage *st = &s.sched.st[*last];
		*lift = st->flow > 0 && st->p_out + r[*last].obs.dp > st->stress;
	}
	*stress = s.sched.st[*last].stress;
	return rc < 0 ? FR_EINVAL : 0;
}

static void
v1(struct vctx *v)
{
	static const char *const free_kv[] = { "schedule.fines=0 %", NULL };
	static const char what[] = "10 % fines, 27 MPa: kw / fines-free";
	struct plan_stage a[SCENE_MAX_STAGES], b[SCENE_MAX_STAGES];
	const struct plan_stage *f, *c;
	char m[96];
	int last = 0, lift = 0;
	double sig = 0;

	if (!v->tier->fines) {
		vt_na_row(&v->t, "V1", what, "< 0.05", "-");
		return;
	}
	if (vrun_upto(v, "v1-fines.ini", a, &last, &lift, &sig) < 0 && !lift) {
		vt_refused(&v->t, "V1", "v1-fines.ini");
		return;
	}
	f = &a[last];
	c = vlast(v, "v1-fines.ini", free_kv, b);
	if (c == NULL)
		return;
	if (lift) {
		/* The deposits lifted the pistons at stage last + 1: the run
		 * stops there.  Its kw is an upper bound on the 27 MPa one: the
		 * later stages only add deposits and stress, and both only
		 * lower kw. */
		double ub = f->obs.conductivity / c->obs.conductivity;

		fprintf(stderr, "fracsim: validate: V1: refused at stage %d (%.4g MPa): dp %.4g "
			"MPa above the closure; its kw %.4g um2.cm over the fines-free %.4g at "
			"27 MPa, %.4g, bounds the 27 MPa ratio from above (deposits and stress "
			"only lower kw)\n", last + 1, sig / 1e6, f->obs.dp / 1e6,
			f->obs.conductivity / UM2CM, c->obs.conductivity / UM2CM, ub);
		/* the column is 24 wide: the numbers are on stderr above */
		snprintf(m, sizeof(m), "<= %.3g (lifted, st %d)", ub, last + 1);
		vt_row(&v->t, "V1", what, m, "< 0.05", "-", ub < 0.05, ub, "fines: kw",
		       sgn(f->obs.conductivity - c->obs.conductivity), -1);
		return;
	}
	snprintf(m, sizeof(m), "kw %.3g / %.4g = %.3f", f->obs.conductivity / UM2CM,
		 c->obs.conductivity / UM2CM, f->obs.conductivity / c->obs.conductivity);
	vt_row(&v->t, "V1", what, m, "< 0.05", "-",
	    f->obs.conductivity < 0.05 * c->obs.conductivity,
	    f->obs.conductivity / c->obs.conductivity, "fines: kw",
	    sgn(f->obs.conductivity - c->obs.conductivity), -1);
}

static double
embed35(struct vctx *v, const char *mod, const char *mesh, struct plan_stage *r, int *n)
{
	char a[64], b[64];
	const char *kv[] = { a, b, NULL };

	snprintf(a, sizeof(a), "proppant.modulus=%s", mod);
	snprintf(b, sizeof(b), "proppant.mesh=%s", mesh);
	if (vrun(v, "v2-embedment.ini", kv, r, n) < 0)
		return NAN;
	return r[*n - 1].obs.embed;
}

static void
v2v3(struct vctx *v)
{
	static const char *const mods[] = { "1000 MPa", "2000 MPa", "3000 MPa" };
	static const char *const meshes[] = { "20/40", "30/50", "40/70" };
	struct plan_stage r[3][3][SCENE_MAX_STAGES];
	int n = 0, grow = 0, order = 0, nst = 0, shrink = 0, rev = 0;
	char m[64];
	double e, e1;

	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 3; j++)
			if (isnan(embed35(v, mods[i], meshes[j], r[i][j], &n))) {
				char what[64];

				snprintf(what, sizeof(what), "v2-embedment.ini at %s, %s",
					 mods[i], meshes[j]);
				vt_refused(&v->t, "V2", what);
				return;
			}
	e = r[2][0][n - 1].obs.embed;
	e1 = r[0][0][n - 1].obs.embed;
	snprintf(m, sizeof(m), "%.4f mm", e * 1e3);
	vt_row(&v->t, "V2", "embedment at 35 MPa, E_p 3000 MPa, 20/40", m, "0.040 mm",
	    "0.004 mm", fabs(e - 0.040e-3) <= 0.004e-3, e * 1e3, "E_p 1000->3000",
	    sgn(e - e1), 1);
	snprintf(m, sizeof(m), "%.4f mm", e1 * 1e3);
	vt_row(&v->t, "V2", "embedment at 35 MPa, E_p 1000 MPa, 20/40", m, "0.020 mm",
	    "0.002 mm", fabs(e1 - 0.020e-3) <= 0.002e-3, e1 * 1e3, "stress 5->35 MPa",
	    sgn(e1 - r[0][0][1].obs.embed), 1);
	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 3; j++) {
			int ok = 1, down = 1;

			for (int k = 2; k < n; k++) {
				ok &= r[i][j][k].obs.embed > r[i][j][k - 1].obs.embed;
				down &= r[i][j][k].obs.embed < r[i][j][k - 1].obs.embed;
			}
			grow += ok;
			shrink += down;
		}
	for (int k = 1; k < n; k++)
		for (int i = 0; i < 3; i++, nst++) {
			order += r[i][0][k].obs.embed < r[i][1][k].obs.embed
				&& r[i][1][k].obs.embed < r[i][2][k].obs.embed;
			rev += r[i][0][k].obs.embed > r[i][1][k].obs.embed
				&& r[i][1][k].obs.embed > r[i][2][k].obs.embed;
		}
	snprintf(m, sizeof(m), "%d/9 grow, %d/%d ordered", grow, order, nst);
	/* two trends, each + when it holds everywhere (every series grows;
	 * at every stress finer grains embed deeper), - when it is reversed
	 * everywhere, 0 when mixed; the row's is + when both are */
	{
		int ds = grow == 9 ? 1 : shrink == 9 ? -1 : 0;
		int dd = order == nst ? 1 : rev == nst ? -1 : 0;
		char t[32];

		snprintf(t, sizeof(t), "stress %c, finer %c", "-0+"[ds + 1], "-0+"[dd + 1]);
		vt_row(&v->t, "V3", "grows with stress; 20/40 < 30/50 < 40/70", m, "all", "-",
		    grow == 9 && order == nst, (double)(grow + order) / (9 + nst), t,
		    ds == 1 && dd == 1 ? 1 : ds == -1 || dd == -1 ? -1 : 0, 1);
		v->t.row[v->t.rows - 1].two = true;
	}
}

/* V4 on a tier whose lambda is an output of the capture in the pores, not
 * an input (cfd-dem): the scene's filtration key does nothing there, so
 * the lambda sweep is not run.  Each concentration's retained profile is
 * fitted to exp(-lambda x) (fit_lambda), the rows print kw with the
 * measured lambda, and the third row checks that kw falls as the measured
 * lambda and the concentration rise (1 -> 4 %).  One parcel stream's
 * lambda scatters by 0.4-0.8 /m (the moment fit's own standard error over
 * some 3000 retained parcels is about 0.65 /m), as much as lambda moves
 * from 1 to 4 %, so a single draw at each end made the row's direction a
 * coin toss.  At 1 and 4 % the trend is judged on V4_SEEDS parcel streams
 * ([fines] seed; the first the tier's own): lambda is "up" only when the
 * mean rises by more than twice the difference's standard error, "flat"
 * (no direction: the paper's is not shown) within it. */
#define V4_SEEDS 4

static int
v4_lambda_stats(struct vctx *v, const char *path, const char *conc, const double *prof0,
		double *mean, double *se)
{
	static const char *const seeds[V4_SEEDS] = { NULL, "fines.seed=101", "fines.seed=102",
		"fines.seed=103" };
	struct plan_stage r[SCENE_MAX_STAGES];
	double prof[MAX_CELLS], lam[V4_SEEDS], m = 0, q = 0;
	char a[64], err[FR_ERRLEN] = "";
	struct scene s;
	struct plan p;

	snprintf(a, sizeof(a), "schedule.fines=%s", conc);
	for (int k = 0; k < V4_SEEDS; k++) {
		if (load_scene(&s, path, err, sizeof(err)) < 0 || set_key(&s, a, err, sizeof(err)) < 0)
			return -1;
		if (k == 0) {
			lam[k] = fit_lambda(prof0, s.cells, s.length);
		} else {
			if (set_key(&s, seeds[k], err, sizeof(err)) < 0 || s.cells > MAX_CELLS
			    || run_scene(&s, v->tier, &p, r, prof) < 0)
				return -1;
			lam[k] = fit_lambda(prof, s.cells, s.length);
		}
		m += lam[k];
	}
	m /= V4_SEEDS;
	for (int k = 0; k < V4_SEEDS; k++)
		q += (lam[k] - m) * (lam[k] - m);
	*mean = m;
	*se = sqrt(q / (V4_SEEDS - 1) / V4_SEEDS);
	return 0;
}

static void
v4_grains(struct vctx *v, const char *const *what)
{
	static const char *const fr[] = { "0 %", "1 %", "2 %", "3 %", "4 %" };
	static const char w3[] = "falls with measured lambda and with 1..4 %";
	struct plan_stage r[SCENE_MAX_STAGES];
	double kw[5], lam[5], prof[MAX_CELLS], prof1[MAX_CELLS], prof4[MAX_CELLS];
	double l1, s1, l4, s4, dl, sd;
	int mono = 1, n = 0, ldir;
	char m[128], a[64], t[48], path[1024], err[FR_ERRLEN] = "";
	struct scene s;
	struct plan p;

	snprintf(path, sizeof(path), "%s/v4-filtration.ini", v->dir);
	for (int i = 0; i < 5; i++) {
		snprintf(a, sizeof(a), "schedule.fines=%s", fr[i]);
		if (load_scene(&s, path, err, sizeof(err)) < 0 || set_key(&s, a, err, sizeof(err)) < 0
		    || s.cells > MAX_CELLS || run_scene(&s, v->tier, &p, r, prof) < 0) {
			snprintf(m, sizeof(m), "v4-filtration.ini with %s", a);
			vt_refused(&v->t, "V4", m);
			return;
		}
		n = s.sched.n;
		kw[i] = r[n - 1].obs.conductivity / UM2CM;
		lam[i] = i ? fit_lambda(prof, s.cells, s.length) : NAN;
		if (i == 1)
			memcpy(prof1, prof, (size_t)s.cells * sizeof(double));
		if (i == 4)
			memcpy(prof4, prof, (size_t)s.cells * sizeof(double));
		mono &= i < 2 || kw[i] < kw[i - 1];
	}
	snprintf(m, sizeof(m), "%.4g um2.cm, lambda %.3g/m", kw[1], lam[1]);
	vt_row(&v->t, "V4", what[0], m, "150 um2.cm", "15", fabs(kw[1] - 150) <= 15, kw[1],
	    "fines 0->1 %", sgn(kw[1] - kw[0]), -1);
	snprintf(m, sizeof(m), "%.4g um2.cm, lambda %.3g/m", kw[4], lam[4]);
	vt_row(&v->t, "V4", what[1], m, "80 um2.cm", "8", fabs(kw[4] - 80) <= 8, kw[4],
	    "fines 1->4 %", sgn(kw[4] - kw[1]), -1);
	if (v4_lambda_stats(v, path, fr[1], prof1, &l1, &s1) < 0
	    || v4_lambda_stats(v, path, fr[4], prof4, &l4, &s4) < 0) {
		vt_refused(&v->t, "V4", "v4-filtration.ini with fines.seed=101..103");
		return;
	}
	dl = l4 - l1;
	sd = sqrt(s1 * s1 + s4 * s4);
	ldir = dl > 2 * sd ? 1 : dl < -2 * sd ? -1 : 0;
	snprintf(m, sizeof(m), "lambda %.3g+-%.2g..%.3g+-%.2g/m (%d streams)", l1, s1, l4, s4,
		 V4_SEEDS);
	snprintf(t, sizeof(t), "lambda %s %+.2g (2se %.2g)", ldir > 0 ? "up" : ldir < 0 ? "down" : "flat",
		 dl, 2 * sd);
	/* the trend: kw against the measured lambda over 1..4 %; with lambda
	 * flat within its scatter the paper's direction is not shown (0) */
	vt_row(&v->t, "V4", w3, m, "kw falls", "-", mono && ldir > 0, kw[4], t,
	    ldir * sgn(kw[4] - kw[1]), -1);
}

static void
v4(struct vctx *v)
{
	static const char *const lams[] = { "5 1/m", "10 1/m", "20 1/m", "35 1/m", "50 1/m" };
	static const char *const fr[] = { "0 %", "1 %", "2 %", "3 %", "4 %" };
	static const char *const what[] = { "lambda 35, 15 MPa, 1 % fines: kw",
		"lambda 35, 15 MPa, 4 % fines: kw", "falls with lambda (5..50) and with 1..4 %" };
	struct plan_stage r[SCENE_MAX_STAGES];
	double kw[5], kl[5];
	int mono = 1, lmono = 1;
	char m[64], a[64];
	const char *kv[] = { a, NULL };
	const struct plan_stage *x;

	if (!v->tier->fines) {
		vt_na_row(&v->t, "V4", what[0], "150 um2.cm", "15");
		vt_na_row(&v->t, "V4", what[1], "80 um2.cm", "8");
		vt_na_row(&v->t, "V4", what[2], "monotone", "-");
		return;
	}
	if (strcmp(v->tier->name, "cfd-dem") == 0) {
		v4_grains(v, what);
		return;
	}
	for (int i = 0; i < 5; i++) {
		snprintf(a, sizeof(a), "schedule.fines=%s", fr[i]);
		if ((x = vlast(v, "v4-filtration.ini", kv, r)) == NULL)
			return;
		kw[i] = x->obs.conductivity / UM2CM;
		mono &= i < 2 || kw[i] < kw[i - 1];
	}
	snprintf(m, sizeof(m), "%.4g um2.cm", kw[1]);
	vt_row(&v->t, "V4", what[0], m, "150 um2.cm", "15", fabs(kw[1] - 150) <= 15, kw[1],
	    "fines 0->1 %", sgn(kw[1] - kw[0]), -1);
	snprintf(m, sizeof(m), "%.4g um2.cm", kw[4]);
	vt_row(&v->t, "V4", what[1], m, "80 um2.cm", "8", fabs(kw[4] - 80) <= 8, kw[4],
	    "fines 1->4 %", sgn(kw[4] - kw[1]), -1);
	for (int i = 0; i < 5; i++) {
		snprintf(a, sizeof(a), "fines.filtration=%s", lams[i]);
		if ((x = vlast(v, "v4-filtration.ini", kv, r)) == NULL)
			return;
		kl[i] = x->obs.conductivity / UM2CM;
		lmono &= i == 0 || kl[i] < kl[i - 1];
	}
	snprintf(m, sizeof(m), "%.4g..%.4g um2.cm", kl[0], kl[4]);
	vt_row(&v->t, "V4", what[2], m, "monotone", "-", mono && lmono, kl[4],
	    "lambda 5->50", sgn(kl[4] - kl[0]), -1);
}

static void
v5(struct vctx *v)
{
	static const char *const mus[] = { "1 mPa.s", "10 mPa.s", "20 mPa.s" };
	static const double lo[] = { 0, 0.50, 0.45 }, hi[] = { 0.20, 0.60, 0.60 };
	static const char lw[] = "permeability loss 20 > 10 mPa.s";
	struct plan_stage r[SCENE_MAX_STAGES];
	double loss[3], front[3];
	char m[64], a[64], w[64], t[64];
	const char *kv[] = { a, NULL };

	for (int i = 0; i < 3; i++) {
		const struct plan_stage *x;
		double f;

		snprintf(w, sizeof(w), "%s: front (90 %% retained)", mus[i]);
		if (i == 0)
			snprintf(t, sizeof(t), "< 0.20 L");
		else
			snprintf(t, sizeof(t), "%.2f..%.2f L", lo[i], hi[i]);
		if (!v->tier->fines) {
			vt_na_row(&v->t, "V5", w, t, "-");
			continue;
		}
		snprintf(a, sizeof(a), "stage 2.viscosity=%s", mus[i]);
		if ((x = vlast(v, "v5-viscosity.ini", kv, r)) == NULL)
			return;
		f = front[i] = x->obs.front / 0.10;
		loss[i] = x->loss;
		snprintf(m, sizeof(m), "front %.3f L", f);
		/* 1 -> 10 mPa.s carries the fines deeper; at 20 the paper says
		 * the front holds (what grows is the loss): no sign */
		vt_row(&v->t, "V5", w, m, t, "-", f >= lo[i] && f < hi[i], f,
		    i == 1 ? "1->10 mPa.s" : NULL, i == 1 ? sgn(front[1] - front[0]) : 0,
		    i == 1 ? 1 : 0);
	}
	if (!v->tier->fines) {
		vt_na_row(&v->t, "V5", lw, "larger", "-");
		return;
	}
	snprintf(m, sizeof(m), "%.1f %% vs %.1f %%", 100 * loss[2], 100 * loss[1]);
	vt_row(&v->t, "V5", lw, m, "larger", "-", loss[2] > loss[1], 100 * loss[2],
	    "10->20 mPa.s", sgn(loss[2] - loss[1]), 1);
}

static void
v6(struct vctx *v)
{
	static const char *const q[] = { "100 mL/min", "200 mL/min", "300 mL/min" };
	static const char *const step[] = { NULL, "100->200", "200->300" };
	static const double llo[] = { 0.30, 0.50, 0.80 }, lhi[] = { 0.40, 0.65, 1.0 };
	static const double flo[] = { 0, 0.50, 0.80 }, fhi[] = { 0.25, 0.60, 1.0001 };
	static const char *const lt[] = { "35 %", "55-60 %", "> 80 %" };
	static const char *const ltol[] = { "5 %", "5 %", "-" };
	static const char *const ft[] = { "< 0.25 L", "0.50..0.60 L", "> 0.80 L" };
	struct plan_stage r[SCENE_MAX_STAGES];
	char m[64], a[64], w[80];
	const char *kv[] = { a, NULL };
	double loss[3], front[3];

	for (int i = 0; i < 3; i++) {
		const struct plan_stage *x;
		double f;
		char wf[80];

		snprintf(w, sizeof(w), "%s: permeability loss", q[i]);
		snprintf(wf, sizeof(wf), "%s: front", q[i]);
		if (!v->tier->fines) {
			vt_na_row(&v->t, "V6", w, lt[i], ltol[i]);
			vt_na_row(&v->t, "V6", wf, ft[i], "-");
			continue;
		}
		snprintf(a, sizeof(a), "stage 2.flow=%s", q[i]);
		if ((x = vlast(v, "v6-rate.ini", kv, r)) == NULL)
			return;
		f = front[i] = x->obs.front / 0.10;
		loss[i] = x->loss;
		snprintf(m, sizeof(m), "%.1f %%", 100 * x->loss);
		vt_row(&v->t, "V6", w, m, lt[i], ltol[i], x->loss >= llo[i] && x->loss <= lhi[i],
		    100 * x->loss, step[i], i ? sgn(loss[i] - loss[i - 1]) : 0, i ? 1 : 0);
		snprintf(m, sizeof(m), "%.3f L", f);
		vt_row(&v->t, "V6", wf, m, ft[i], "-", f >= flo[i] && f < fhi[i], f, step[i],
		    i ? sgn(front[i] - front[i - 1]) : 0, i ? 1 : 0);
	}
}

static void
v7(struct vctx *v)
{
	static const double ratio[] = { 0.06, 0.08, 0.09, 0.097, 0.103, 0.11, 0.12, 0.14 };
	static const char what[] = "retention jumps across d_f/d_t = 0.1";
	const int n = (int)(sizeof(ratio) / sizeof(ratio[0]));
	struct plan_stage r[SCENE_MAX_STAGES];
	double ret[8], d_t;
	char m[80], a[64], path[1024], err[FR_ERRLEN];
	const char *kv[] = { a, NULL };
	struct scene sc;

	if (!v->tier->fines) {
		vt_na_row(&v->t, "V7", what, "x1.3 at 0.09->0.11", "<25% off");
		return;
	}
	snprintf(path, sizeof(path), "%s/v7-bridging.ini", v->dir);
	if (load_scene(&sc, path, err, sizeof(err)) < 0) {
		v->t.fails++;
		return;
	}
	d_t = sc.throat_factor * sc.d50;

	for (int i = 0; i < n; i++) {
		const struct plan_stage *x;

		snprintf(a, sizeof(a), "fines.size=%.6g um", ratio[i] * d_t * 1e6);
		if ((x = vlast(v, "v7-bridging.ini", kv, r)) == NULL)
			return;
		ret[i] = x->obs.m_ret / x->obs.m_in;
	}
	/* a jump: across 0.09 -> 0.11 (the onset is 0.005 wide) retention
	 * grows by 30 % or more, while away from it (0.06 -> 0.08 and
	 * 0.12 -> 0.14) it changes by less than 25 % */
	snprintf(m, sizeof(m), "%.2f %.2f | %.2f %.2f | %.2f %.2f", ret[0], ret[1],
		 ret[2], ret[5], ret[6], ret[7]);
	vt_row(&v->t, "V7", what, m, "x1.3 at 0.09->0.11", "<25% off", ret[5] / ret[2] >= 1.3
	    && ret[1] / ret[0] < 1.25 && ret[7] / ret[6] < 1.25, ret[5] / ret[2],
	    "d_f/d_t 0.09->0.11", sgn(ret[5] - ret[2]), 1);
}

static void
validate_all(struct vctx *v)
{
	v->cur = "V1";
	v1(v);
	v->cur = "V2";
	v2v3(v);
	v->cur = "V4";
	v4(v);
	v->cur = "V5";
	v5(v);
	v->cur = "V6";
	v6(v);
	v->cur = "V7";
	v7(v);
}

static int
cmd_validate(int argc, char **argv)
{
	struct vctx *v = calloc(2, sizeof(*v)), *c = v + 1;
	const struct sim_tier_ops *cont = sim_tier_find("continuum");
	bool beside;
	int rc;

	if (v == NULL)
		return 1;
	v->dir = "etc/scenes";
	v->tier = sim_tier_default();
	for (int i = 0; i < argc; i++) {
		if (strcmp(argv[i], "--fidelity") == 0 && i + 1 < argc) {
			if (parse_tier(argv[++i], &v->tier) < 0) {
				free(v);
				return 2;
			}
		} else if (strcmp(argv[i], "--scenes") == 0 && i + 1 < argc)
			v->dir = argv[++i];
		else {
			verb_usage(stderr, "validate");
			free(v);
			return 2;
		}
	}
	/* another tier is shown beside the continuum tier, the calibrated one */
	beside = cont != NULL && v->tier != cont;
	printf("fracsim validate: %s tier, scenes in %s (sim/PHYSICS.md §7)%s\n",
	       v->tier->name, v->dir, beside ? "; beside it the continuum tier" : "");
	validate_all(v);
	if (beside) {
		c->dir = v->dir;
		c->tier = cont;
		validate_all(c);
	}
	vt_print(stdout, v->tier->name, &v->t, beside ? &c->t : NULL);
	rc = v->t.fails ? 1 : 0;
	free(v);
	return rc;
}

/* ---- calibrate: the continuum tier's closures fitted to another tier (calib.h) ---- */

/* The root base of a scene: follow [scene] base to the file that has
 * none (at most 8 levels; scene.c refuses deeper). */
static int
root_of(const char *path, char *out, size_t n, struct scene *root)
{
	char cur[PATH_MAX], err[FR_ERRLEN] = "";

	snprintf(cur, sizeof(cur), "%s", path);
	for (int depth = 0; depth < 8; depth++) {
		const char *slash;

		if (load_scene(root, cur, err, sizeof(err)) < 0)
			return FR_EIO;
		if (root->base[0] == '\0') {
			char wd[PATH_MAX];

			/* absolute, so the written scene finds it from anywhere */
			if (cur[0] == '/')
				wd[0] = '\0';
			else if (getcwd(wd, sizeof(wd)) == NULL)
				return FR_EIO;
			if ((size_t)snprintf(out, n, "%s%s%s", wd, wd[0] ? "/" : "", cur) >= n)
				return FR_ERANGE;
			return 0;
		}
		slash = strrchr(cur, '/');
		if (root->base[0] == '/')
			snprintf(cur, sizeof(cur), "%s", root->base);
		else {
			char b[PATH_MAX];

			snprintf(b, sizeof(b), "%.*s%s", slash ? (int)(slash - cur + 1) : 0, cur,
				 root->base);
			snprintf(cur, sizeof(cur), "%s", b);
		}
	}
	return FR_ERANGE;
}

/* Run every scene on the tier fitted to. */
static int
cal_run_tier(struct calib *c)
{
	int n = c->nfit + (c->hold ? 1 : 0);

	for (int k = 0; k < n; k++) {
		struct plan p;
		char err[FR_ERRLEN] = "";
		double t0 = fr_mono_s();

		plan_make(&p, &c->run[k].s);
		if (plan_run(&c->run[k].s, &p, c->from, c->run[k].r, NULL, err, sizeof(err)) < 0) {
			fprintf(stderr, "fracsim: calibrate: %s on the %s tier: %s\n", c->run[k].path,
				c->from->name, err);
			return FR_EINVAL;
		}
		fprintf(stderr, "fracsim: calibrate: %s on the %s tier: %.1f s\n",
			c->run[k].path, c->from->name, fr_mono_s() - t0);
	}
	return 0;
}

/* The fitted knobs of the root scene (its departures from the defaults
 * among the closures): does the tier fitted to explain them? */
static void
cal_knobs(const struct calib *c, const double *fit)
{
	struct scene d;

	scene_defaults(&d);
	printf("%s's fitted knobs against the %s runs:\n", calib_base_name(c->root_path),
	       c->from->name);
	for (size_t i = 0; i < CALIB_NCL; i++) {
		double r = calib_cl_get(&c->root, i), def = calib_cl_get(&d, i);
		char a[64], b[64];

		/* the root's departures from the defaults, and every knob of a
		 * law not written that the runs fitted all the same */
		if (fabs(r - def) <= 1e-9 * fabs(def) && (calib_cl_used(c, i) || !c->fitted[i]))
			continue;
		calib_fmt_val(i, r, a, sizeof(a));
		calib_fmt_val(i, c->val[i], b, sizeof(b));
		if (!calib_cl_used(c, i)) {
			/* a knob of the law the file does not choose: what the runs
			 * give for it all the same, so it is still judged */
			calib_fmt_val(i, fit[i], b, sizeof(b));
			if (c->fitted[i])
				printf("  %s.%s = %s: the %s runs give %s (%+.1f %%) with its law, "
				       "which is not written (the other law fits them better)\n",
				       calib_closures[i].sec, calib_closures[i].key, a,
				       c->from->name, b, 100 * (fit[i] / r - 1));
			continue;
		}
		if (!c->fitted[i])
			printf("  %s.%s = %s: still fitted (the %s runs do not determine it)\n",
			       calib_closures[i].sec, calib_closures[i].key, a, c->from->name);
		else if (c->val[i] == 0 && strcmp(calib_closures[i].key, "erosion_mass") == 0)
			printf("  %s.%s = %s: still fitted: the %s runs erode nothing where the "
			       "continuum would, so the fit turns erosion off; they neither explain "
			       "nor refute the mechanism\n", calib_closures[i].sec,
			       calib_closures[i].key, a, c->from->name);
		else
			printf("  %s.%s = %s: the %s runs give %s (%+.1f %%): %s\n",
			       calib_closures[i].sec, calib_closures[i].key, a, c->from->name, b,
			       100 * (c->val[i] / r - 1),
			       fabs(c->val[i] / r - 1) <= 0.10 ? "explained (within 10 %)"
			       : "not explained, still fitted");
	}
}

static int
cmd_calibrate(int argc, char **argv)
{
	struct calib c = { 0 };
	const char *out = NULL, *hold = NULL, *paths[CALIB_MAX_RUNS];
	char err[FR_ERRLEN] = "", tmp[PATH_MAX + 16];
	double fit[CALIB_NCL];
	int np = 0, fd = -1, rc = 1, bad = 0;
	FILE *fp = NULL;
	struct scene back;

	for (int i = 0; i < argc; i++) {
		if (strcmp(argv[i], "--from") == 0 && i + 1 < argc) {
			if (sim_tier_lookup(argv[++i], &c.from, err, sizeof(err)) < 0) {
				fprintf(stderr, "fracsim: calibrate --from: %s\n", err);
				return 2;
			}
		} else if (strcmp(argv[i], "--hold-out") == 0 && i + 1 < argc)
			hold = argv[++i];
		else if (strcmp(argv[i], "--out") == 0 && i + 1 < argc)
			out = argv[++i];
		else if (argv[i][0] == '-' || np == CALIB_MAX_RUNS - 1) {
			verb_usage(stderr, "calibrate");
			return 2;
		} else
			paths[np++] = argv[i];
	}
	if (c.from == NULL || out == NULL || np == 0) {
		verb_usage(stderr, "calibrate");
		return 2;
	}
	c.cont = sim_tier_find("continuum");
	if (c.cont == NULL) {
		fprintf(stderr, "fracsim: calibrate: no continuum tier to fit\n");
		return 1;
	}
	/* the output first: a temporary file beside it, renamed over it at the
	 * end, so a failure leaves no partial file and an unwritable path is
	 * known before any run */
	snprintf(tmp, sizeof(tmp), "%s.XXXXXX", out);
	if ((fd = mkstemp(tmp)) < 0 || (fp = fdopen(fd, "w")) == NULL) {
		fprintf(stderr, "fracsim: calibrate --out %s: %s (expected a writable path)\n",
			out, strerror(errno));
		if (fd >= 0) {
			close(fd);
			unlink(tmp);
		}
		return 1;
	}
	c.run = calloc((size_t)np + 1, sizeof(struct calib_run));
	if (c.run == NULL)
		goto out;
	c.nfit = np;
	c.hold = hold != NULL;
	for (int k = 0; k < np + (c.hold ? 1 : 0); k++) {
		c.run[k].path = k < np ? paths[k] : hold;
		if (load_scene(&c.run[k].s, c.run[k].path, err, sizeof(err)) < 0)
			goto out;
		if (k < np) {
			size_t l = strlen(c.names);

			snprintf(c.names + l, sizeof(c.names) - l, "%s%s", k ? ", " : "",
				 calib_base_name(paths[k]));
		}
	}
	if (root_of(paths[0], c.root_path, sizeof(((struct scene *)0)->base), &c.root) < 0) {
		fprintf(stderr, "fracsim: calibrate: %s: its root scene's path is too long for "
			"[scene] base (%zu characters)\n", paths[0], sizeof(((struct scene *)0)->base) - 1);
		goto out;
	}
	calib_start(&c);
	if (cal_run_tier(&c) < 0)
		goto out;
	calib_fit(&c);
	if (calib_write(&c, fp, out) < 0 || fflush(fp) != 0 || fsync(fd) != 0) {
		fprintf(stderr, "fracsim: calibrate --out %s: %s\n", out, strerror(errno));
		goto out;
	}
	/* what was written must load, and the check below runs what it says */
	if (scene_load(&back, tmp, err, sizeof(err)) < 0) {
		fprintf(stderr, "fracsim: calibrate: the written scene does not load: %s\n", err);
		goto out;
	}
	/* the fitted values of the laws not written, for the knobs' verdicts
	 * (the file, loaded back, has the base's values for those) */
	memcpy(fit, c.val, sizeof(fit));
	calib_take(&c, &back);
	printf("fracsim calibrate: the continuum tier's closures fitted to %s runs of %s\n",
	       c.from->name, c.names);
	printf("%-32s %-16s %-16s %s\n", "closure", calib_base_name(c.root_path), "fitted",
	       "source");
	for (size_t i = 0; i < CALIB_NCL; i++) {
		char a[64], b[64], k[64];

		if (!calib_cl_used(&c, i))
			continue;
		calib_fmt_val(i, calib_root_value(&c, i), a, sizeof(a));
		calib_fmt_val(i, c.val[i], b, sizeof(b));
		snprintf(k, sizeof(k), "%s.%s", calib_closures[i].sec, calib_closures[i].key);
		printf("%-32s %-16s %-16s %s\n", k, a, b, c.fitted[i] ? "fitted" : "kept");
	}
	printf("%-32s %-16s %-16s %s\n", "embedment.law",
	       c.root.emb_law == SCENE_EMB_HERTZ ? "hertz-plastic" : "paper",
	       c.emb_law == SCENE_EMB_HERTZ ? "hertz-plastic" : "paper", c.emb_src);
	printf("%-32s %-16s %-16s %s\n", "proppant.pack_law",
	       c.root.pack_law == SCENE_PACK_HERTZ ? "hertz" : "paper",
	       c.pack_law == SCENE_PACK_HERTZ ? "hertz" : "paper", c.pack_src);
	printf("agreement: the continuum tier with these closures against the %s runs "
	       "(largest relative difference)\n", c.from->name);
	for (int k = 0; k < np + (c.hold ? 1 : 0); k++) {
		struct plan_stage r[SCENE_MAX_STAGES];
		double tol = k < np ? 0.05 : 0.10, w;
		char what[96], by[256], lacks[1024];
		int q;

		if (calib_continuum(&c, &c.run[k].s, c.val, r) < 0) {
			fprintf(stderr, "fracsim: calibrate: %s: the continuum tier refuses the "
				"fitted closures\n", c.run[k].path);
			goto out;
		}
		w = calib_compare(&c.run[k], r, c.from->fines, what, sizeof(what), by,
				  sizeof(by), &q);
		printf("  %-9s %-28s %6.2f %%  (%s)  tolerance %.0f %%: %s\n",
		       k < np ? "fitted" : "held out", calib_base_name(c.run[k].path), 100 * w,
		       what, 100 * tol, w <= tol ? "pass" : "MISS");
		printf("            largest by quantity, %%: %s\n", by);
		if (w > tol) {
			calib_lacks(&c, &c.run[k], q, lacks, sizeof(lacks));
			printf("            missed by %.2f %% (of the %.0f %%); the continuum "
			       "lacks %s\n", 100 * (w - tol), 100 * tol, lacks);
		}
		bad += w > tol;
	}
	cal_knobs(&c, fit);
	if (fclose(fp) != 0) {
		fp = NULL;
		fprintf(stderr, "fracsim: calibrate --out %s: %s\n", out, strerror(errno));
		goto out;
	}
	fp = NULL;
	if (rename(tmp, out) != 0) {
		fprintf(stderr, "fracsim: calibrate --out %s: %s\n", out, strerror(errno));
		goto out;
	}
	tmp[0] = '\0';
	printf("wrote %s%s\n", out, bad ? " (it misses the agreement above)" : "");
	rc = bad ? 1 : 0;
out:
	if (fp != NULL)
		fclose(fp);
	if (tmp[0] != '\0')
		unlink(tmp);
	free(c.run);
	return rc;
}

/* "X,Y,Z" in mm into metres. */
static int
parse_box_mm(const char *v, double box[3])
{
	char *end;
	const char *p = v;

	for (int a = 0; a < 3; a++) {
		errno = 0;
		box[a] = strtod(p, &end) * 1e-3;
		if (end == p || errno || !(box[a] > 0.0) || (a < 2 && *end != ',')
		    || (a == 2 && *end != '\0')) {
			fprintf(stderr, "fracsim: bench dem --box '%s': expected X,Y,Z in mm, "
				"three positive numbers\n", v);
			return FR_EINVAL;
		}
		p = end + 1;
	}
	return 0;
}

static int
parse_pos(const char *opt, const char *v, double *out)
{
	char *end;

	errno = 0;
	*out = strtod(v, &end);
	if (end == v || *end || errno || !(*out > 0.0) || !isfinite(*out)) {
		fprintf(stderr, "fracsim: bench dem %s '%s': expected a positive number\n", opt, v);
		return FR_EINVAL;
	}
	return 0;
}

/* fracsim bench cell: the paper's 20/40 pack through 3..27 MPa, as an RVE
 * tiled over the cell or as the whole cell (dem_cell.h), timed. */
static int
cmd_bench_cell(int argc, char **argv)
{
	static const double stress[] = { 3e6, 9e6, 15e6, 21e6, 27e6 };
	struct dem_cell_spec s;
	char err[FR_ERRLEN];
	bool json = false, pack_only = false;
	double v;
	char *end;

	dem_cell_paper(&s);
	for (int i = 1; i < argc; i++) {
		const char *o = argv[i], *a = i + 1 < argc ? argv[i + 1] : NULL;

		if (strcmp(o, "--json") == 0 || strcmp(o, "--pack-only") == 0) {
			json |= o[2] == 'j';
			pack_only |= o[2] == 'p';
			continue;
		}
		if (!a) {
			fprintf(stderr, "fracsim: bench cell %s: expected a value\n", o);
			return 2;
		}
		i++;
		if (strcmp(o, "--domain") == 0 && (strcmp(a, "rve") == 0 || strcmp(a, "cell") == 0))
			s.domain = a[0] == 'r' ? DEM_DOMAIN_RVE : DEM_DOMAIN_CELL;
		else if (strcmp(o, "--cache") == 0)
			s.cache_dir = a;
		else if ((strcmp(o, "--threads") == 0 || strcmp(o, "--seed") == 0
			  || strcmp(o, "--rve") == 0) && (v = strtod(a, &end)) > 0 && !*end
			 && v <= (o[2] == 't' ? 64 : 1e9) && (o[2] == 'r' || v == floor(v))) {
			if (o[2] == 't')
				s.threads = (int)v;
			else if (o[2] == 's')
				s.seed = (uint64_t)v;
			else
				s.rve_diameters = v;
		} else {
			fprintf(stderr, "fracsim: bench cell %s '%s': expected --domain rve|cell, "
				"--threads 1..64, --seed S (whole), --rve D50S (> 0), --cache DIR\n", o, a);
			return 2;
		}
	}
	if (dem_cell_bench(&s, stress, pack_only ? 0 : 5, json, stdout, err, sizeof(err)) < 0) {
		fprintf(stderr, "fracsim: bench cell: %s\n", err);
		return 1;
	}
	return 0;
}

/* ---- embed: the V2/V3 embedment table from grains ---- */

#define EMB_MODS 2
#define EMB_MESHES 3

/* One V2/V3 series: v2-embedment.ini with the modulus, mesh and (if given)
 * hardness set, on tier t; the embedment per face of every stage into e[],
 * the stresses into st[]. */
static int
embed_series(const char *dir, const struct sim_tier_ops *t, const char *mod,
	     const char *mesh, const char *hardness, double *e, double *st, int *n,
	     double *d50)
{
	struct scene s;
	struct plan p;
	struct plan_stage r[SCENE_MAX_STAGES];
	char path[1024], kv[3][64], err[FR_ERRLEN] = "";

	snprintf(path, sizeof(path), "%s/v2-embedment.ini", dir);
	if (load_scene(&s, path, err, sizeof(err)) < 0)
		return FR_EIO;
	snprintf(kv[0], sizeof(kv[0]), "proppant.modulus=%s", mod);
	snprintf(kv[1], sizeof(kv[1]), "proppant.mesh=%s", mesh);
	snprintf(kv[2], sizeof(kv[2]), "rock.hardness=%s", hardness ? hardness : "");
	for (int i = 0; i < (hardness ? 3 : 2); i++)
		if (set_key(&s, kv[i], err, sizeof(err)) < 0) {
			fprintf(stderr, "fracsim: %s: %s: %s\n", path, kv[i], err);
			return FR_EINVAL;
		}
	if (run_scene(&s, t, &p, r, NULL) < 0)
		return FR_EINVAL;
	*n = s.sched.n;
	*d50 = s.d50;
	for (int i = 0; i < s.sched.n; i++) {
		e[i] = r[i].obs.embed;
		st[i] = s.sched.st[i].stress;
	}
	return 0;
}

/* fracsim embed: V2 and V3 on the dem tier, beside the continuum tier's
 * law and the paper's numbers (§3.2: 0.040 mm at 35 MPa for 3000 MPa,
 * 0.020 mm for 1000 MPa; larger grains embed less).  The size trend is
 * what the grains give, measured as the exponent of d50 between 20/40
 * and 40/70, not fitted; only the hardness multiple is (V2, 3000 MPa). */
static int
cmd_embed(int argc, char **argv)
{
	static const char *const mods[EMB_MODS] = { "1000 MPa", "3000 MPa" };
	static const char *const meshes[EMB_MESHES] = { "20/40", "30/50", "40/70" };
	static const double paper35[EMB_MODS] = { 0.020e-3, 0.040e-3 };
	const char *dir = "etc/scenes", *hard = NULL;
	const struct sim_tier_ops *dem = sim_tier_find("dem"), *cont = sim_tier_find("continuum");
	double e[2][EMB_MODS][EMB_MESHES][SCENE_MAX_STAGES], st[SCENE_MAX_STAGES];
	double t0 = fr_mono_s(), c0 = (double)clock() / CLOCKS_PER_SEC;
	double secs[EMB_MODS][EMB_MESHES], d50[EMB_MESHES];
	struct scene s;
	char err[FR_ERRLEN];
	int n = 0, grow = 0, last;

	for (int i = 0; i < argc; i++) {
		if (strcmp(argv[i], "--scenes") == 0 && i + 1 < argc)
			dir = argv[++i];
		else if (strcmp(argv[i], "--hardness") == 0 && i + 1 < argc)
			hard = argv[++i];
		else {
			verb_usage(stderr, "embed");
			return 2;
		}
	}
	if (dem == NULL || cont == NULL) {
		fprintf(stderr, "fracsim: embed needs the dem and continuum tiers\n");
		return 1;
	}
	for (int i = 0; i < EMB_MODS; i++)
		for (int j = 0; j < EMB_MESHES; j++) {
			double t1 = fr_mono_s();

			if (embed_series(dir, dem, mods[i], meshes[j], hard, e[0][i][j], st, &n,
					 &d50[j]) < 0
			    || embed_series(dir, cont, mods[i], meshes[j], NULL, e[1][i][j], st, &n,
					    &d50[j]) < 0)
				return 1;
			secs[i][j] = fr_mono_s() - t1;
		}
	last = n - 1;
	{
		char path[1024];

		snprintf(path, sizeof(path), "%s/v2-embedment.ini", dir);
		if (load_scene(&s, path, err, sizeof(err)) < 0)
			return 1;
		if (hard != NULL) {
			char kv[80];

			snprintf(kv, sizeof(kv), "rock.hardness=%s", hard);
			if (set_key(&s, kv, err, sizeof(err)) < 0) {
				fprintf(stderr, "fracsim: %s\n", err);
				return 1;
			}
		}
	}
	{
		struct dem_cell_spec spec;
		char why[400];

		if (sim_tier_dem_spec(&s, &spec, why, sizeof(why), err, sizeof(err)) < 0) {
			fprintf(stderr, "fracsim: %s\n", err);
			return 1;
		}
		printf("fracsim embed: V2/V3 (%s/v2-embedment.ini) on the dem tier: slab hardness "
		       "%.4g x UCS = %.4g MPa%s, rock modulus %.4g MPa\n  (20/40) %s\n",
		       dir, s.hardness, s.hardness * s.ucs / 1e6,
		       hard ? " (--hardness)" : " (the calibration: fitted to V2's two points, "
		       "20/40 at 35 MPa; the textbook 3 x yield stress would be 3 x UCS)",
		       s.rock_modulus / 1e6, why);
	}
	printf("embedment per face, um (dem: mean dent of the dented grains, both faces)\n");
	printf("%-8s %-6s %-10s", "E_p", "mesh", "tier");
	for (int k = 0; k < n; k++)
		printf(" %6.4g", st[k] / 1e6);
	printf("  MPa\n");
	for (int i = 0; i < EMB_MODS; i++)
		for (int j = 0; j < EMB_MESHES; j++)
			for (int t = 0; t < 2; t++) {
				printf("%-8s %-6s %-10s", mods[i], meshes[j], t ? "continuum" : "dem");
				for (int k = 0; k < n; k++)
					printf(" %6.2f", e[t][i][j][k] * 1e6);
				if (t == 0)
					printf("  (%.1f s)", secs[i][j]);
				printf("\n");
			}
	printf("V2 at %.4g MPa, 20/40 (paper: 0.040 +- 0.004 mm at 3000 MPa, 0.020 +- 0.002 "
	       "at 1000):\n", st[last] / 1e6);
	for (int i = EMB_MODS - 1; i >= 0; i--) {
		double d = e[0][i][0][last], c = e[1][i][0][last];

		printf("  %-8s dem %.4f mm, continuum %.4f mm, paper %.3f mm: dem %+.1f %% "
		       "(%+.4f mm)%s\n", mods[i], d * 1e3, c * 1e3, paper35[i] * 1e3,
		       100 * (d / paper35[i] - 1), (d - paper35[i]) * 1e3,
		       fabs(d - paper35[i]) <= 0.1 * paper35[i] ? ", within the tolerance" : "");
	}
	printf("  ratio 3000/1000: dem %.2f, continuum %.2f, paper 2\n",
	       e[0][1][0][last] / e[0][0][0][last], e[1][1][0][last] / e[1][0][0][last]);
	for (int i = 0; i < EMB_MODS; i++)
		for (int j = 0; j < EMB_MESHES; j++) {
			int ok = 1;

			for (int k = 2; k < n; k++)
				ok &= e[0][i][j][k] >= e[0][i][j][k - 1];
			grow += ok;
		}
	printf("V3: the dem embedment never falls with stress in %d of %d series "
	       "(paper: grows in all)\n", grow, EMB_MODS * EMB_MESHES);
	for (int i = 0; i < EMB_MODS; i++) {
		const double *a = &e[0][i][0][last], *b = &e[0][i][1][last], *c = &e[0][i][2][last];

		printf("  %s at %.4g MPa: dem 20/40 %.2f, 30/50 %.2f, 40/70 %.2f um (%s); "
		       "paper 20/40 < 30/50 < 40/70\n", mods[i], st[last] / 1e6, *a * 1e6,
		       *b * 1e6, *c * 1e6, *a < *b && *b < *c ? "the paper's order"
		       : *a > *b && *b > *c ? "reversed: larger grains embed deeper" : "mixed");
	}
	printf("V3 at %.4g MPa, dem against the continuum law (the paper's trend):\n",
	       st[last] / 1e6);
	for (int i = 0; i < EMB_MODS; i++) {
		printf("  %-8s", mods[i]);
		for (int j = 0; j < EMB_MESHES; j++)
			printf(" %s %+.0f %%%s", meshes[j],
			       100 * (e[0][i][j][last] / e[1][i][j][last] - 1),
			       j + 1 < EMB_MESHES ? "," : "");
		printf("; dem embedment ~ d50^%.2f (the law: d50^%.2f)\n",
		       log(e[0][i][0][last] / e[0][i][EMB_MESHES - 1][last])
		       / log(d50[0] / d50[EMB_MESHES - 1]),
		       log(e[1][i][0][last] / e[1][i][EMB_MESHES - 1][last])
		       / log(d50[0] / d50[EMB_MESHES - 1]));
	}
	printf("  The grains' size trend is Hertz and plasticity's: at a fixed stress a grain\n"
	       "  carries a force ~ d^2, and a plastic dent ~ F / (2 pi H R) ~ d.  Reversing it\n"
	       "  needs a mechanism the tier does not have: more contacts per grain at the face,\n"
	       "  a hardness that grows as the dent shrinks, or a rough slab surface.\n");
	printf("elapsed %.1f s (CPU %.1f s)\n", fr_mono_s() - t0,
	       (double)clock() / CLOCKS_PER_SEC - c0);
	return 0;
}

/* ---- bench accuracy ---- */

/* The rungs as a map of cases (par.h): case i measures rung i (in forked
 * children, accuracy.h) and its record is the bytes of its struct
 * acc_meas; rank 0 gathers them in index order, so the table is the same
 * on any number of ranks (the timings are each rank's own). */
struct acc_map {
	const char *dir;
	const struct acc_case *c;
	int repeats;
};

static int
acc_case_fn(void *ctx, size_t i, FILE *out, FILE *ef)
{
	const struct acc_map *a = ctx;
	struct acc_meas m;

	if (acc_measure(a->dir, &a->c[i], a->repeats, &m) < 0) {
		fprintf(ef, "fracsim bench accuracy: %s %s %s: no child process could "
			"be made\n", a->c[i].scene, a->c[i].tier, a->c[i].set);
		return FR_EIO;
	}
	return fwrite(&m, sizeof(m), 1, out) == 1 ? 0 : FR_ENOMEM;
}

/* The CSV goes to path whole or not at all: written beside it (opened
 * before the bench runs, so a path that cannot be written is said at
 * once), then renamed over it. */
static FILE *
acc_open(const char *path, char *tmp, size_t n)
{
	FILE *f;

	snprintf(tmp, n, "%s.tmp", path);
	if ((f = fopen(tmp, "w")) == NULL)
		fprintf(stderr, "fracsim bench accuracy: --csv %s: %s\n", path, strerror(errno));
	return f;
}

static int
acc_close(FILE *f, const char *tmp, const char *path, const struct acc_row *rows, size_t n)
{
	if (rows == NULL || acc_csv_write(f, rows, n) < 0 || fclose(f) != 0
	    || rename(tmp, path) != 0) {
		if (rows != NULL)
			fprintf(stderr, "fracsim bench accuracy: --csv %s: %s\n", path,
				strerror(errno));
		else
			fclose(f);
		unlink(tmp);
		return FR_EIO;
	}
	return 0;
}

/* --from CSV: the table and the goals of a bench already run, read back
 * (no rung is run; the goals are judged on the file's rows). */
static int
acc_from(struct acc_case *c, const char *path)
{
	struct acc_table t;
	char err[FR_ERRLEN], *text = NULL;
	size_t len;
	bool grains = false;

	free(c);
	if (par_rank() != 0)
		return 0;
	if (fio_read_text(path, "the accuracy CSV", (size_t)16 << 20, &text, &len, err,
			  sizeof(err)) < 0 || acc_table_parse(path, text, len, &t, err,
							      sizeof(err)) < 0) {
		fprintf(stderr, "fracsim bench accuracy: --from: %s\n", err);
		free(text);
		return 1;
	}
	for (size_t i = 0; i < t.n; i++)
		grains = grains || strcmp(t.row[i].tier, "cfd-dem") == 0;
	printf("fracsim bench accuracy --from %s: %zu rows (not run again)\n", path, t.n);
	acc_print(stdout, t.row, t.n);
	acc_goals(stdout, t.row, t.n, grains);
	acc_table_free(&t);
	free(text);
	return 0;
}

/* Whether scene file f ("acc-grid.ini") is in the comma list only
 * ("acc-grid,acc-parcels": names with or without .ini). */
static bool
acc_in_list(const char *only, const char *f)
{
	size_t fl = strcspn(f, ".");

	for (const char *p = only; *p;) {
		size_t n = strcspn(p, ",");
		const char *w = p;
		size_t wl = n;

		while (wl > 0 && *w == ' ')
			w++, wl--;
		while (wl > 0 && w[wl - 1] == ' ')
			wl--;
		if ((wl == fl && strncmp(w, f, fl) == 0) || (wl == strlen(f) && strncmp(w, f, wl) == 0))
			return true;
		p += n;
		if (*p == ',')
			p++;
	}
	return false;
}

/* --only with --csv: the rows of the scenes run replace that file's rows
 * of the same scenes, the others kept, in the ladders' scene order, so the
 * table stays whole (the goals are judged on it).  *out is allocated (the
 * caller frees it); the old file must hold every scene not run, or the
 * table would be partial: FR_ENOTFOUND then. */
static int
acc_merge(const char *path, const struct acc_case *all, size_t nall, const char *only,
	  const struct acc_row *rows, size_t n, struct acc_row **out, size_t *nout)
{
	struct acc_table t = { "", NULL, 0 };
	char err[FR_ERRLEN], *text = NULL;
	size_t len, k = 0;
	struct acc_row *m;
	int rc = 0;

	*out = NULL;
	*nout = 0;
	if (fio_read_text(path, "the accuracy CSV", (size_t)16 << 20, &text, &len, err,
			  sizeof(err)) < 0 || acc_table_parse(path, text, len, &t, err,
							      sizeof(err)) < 0) {
		fprintf(stderr, "fracsim bench accuracy: --only with --csv: %s\n", err);
		free(text);
		return FR_EIO;
	}
	free(text);
	if ((m = calloc(t.n + n + 1, sizeof(*m))) == NULL) {
		acc_table_free(&t);
		return FR_ENOMEM;
	}
	for (size_t i = 0; i < nall && rc == 0; i++) {
		const char *sc = all[i].scene;
		bool have = false;

		if (i > 0 && strcmp(sc, all[i - 1].scene) == 0)
			continue;       /* one pass per scene */
		if (acc_in_list(only, sc)) {
			for (size_t j = 0; j < n; j++)
				if (strcmp(rows[j].scene, sc) == 0)
					m[k++] = rows[j];
			continue;
		}
		for (size_t j = 0; j < t.n; j++)
			if (strcmp(t.row[j].scene, sc) == 0 && k < t.n + n) {
				m[k++] = t.row[j];
				have = true;
			}
		if (!have) {
			fprintf(stderr, "fracsim bench accuracy: --only: %s has no rows of %s, which "
				"was not run; expected a whole table to merge into (run that scene "
				"too, or write another --csv)\n", path, sc);
			rc = FR_ENOTFOUND;
		}
	}
	acc_table_free(&t);
	if (rc < 0) {
		free(m);
		return rc;
	}
	acc_pareto(m, k);
	*out = m;
	*nout = k;
	return 0;
}

/* fracsim bench accuracy: run time against error over every tier's
 * resolution ladders (accuracy.h). */
static int
cmd_bench_accuracy(int argc, char **argv)
{
	const char *dir = "etc/scenes", *csv = NULL, *from = NULL, *only = NULL;
	bool quick = false;
	unsigned long long reps = 3;
	struct acc_case *c = calloc(ACC_MAX_CASES, sizeof(*c)), *all = NULL;
	struct acc_meas *m = NULL;
	struct acc_row *rows = NULL, *merged = NULL;
	size_t nall = 0, nm = 0;
	struct par_result res;
	struct acc_map am;
	char *buf = NULL, tmp[1024];
	size_t n, len = 0;
	FILE *f, *cf = NULL;
	int rc;
	double t0 = fr_mono_s();

	if (c == NULL)
		return 1;
	for (int i = 1; i < argc; i++) {
		const char *o = argv[i], *a = i + 1 < argc ? argv[i + 1] : NULL;

		if (strcmp(o, "--quick") == 0)
			quick = true;
		else if (a != NULL && strcmp(o, "--scenes") == 0)
			dir = argv[++i];
		else if (a != NULL && strcmp(o, "--csv") == 0)
			csv = argv[++i];
		else if (a != NULL && strcmp(o, "--from") == 0)
			from = argv[++i];
		else if (a != NULL && strcmp(o, "--only") == 0)
			only = argv[++i];
		else if (a != NULL && strcmp(o, "--repeats") == 0) {
			char *e;

			errno = 0;
			reps = strtoull(a, &e, 10);
			if (a[0] == '-' || *e != '\0' || errno != 0 || reps < 1 || reps > 64) {
				fprintf(stderr, "fracsim bench accuracy: --repeats '%s': expected a "
					"whole number in 1..64\n", a);
				free(c);
				return 2;
			}
			i++;
		} else {
			fprintf(stderr, "fracsim bench accuracy: %s '%s' (expected --quick, "
				"--repeats N, --scenes DIR, --only SCENES, --csv FILE, --from "
				"CSV)\n", a == NULL
				&& o[0] == '-' ? "option without its value" : "unknown option", o);
			free(c);
			return 2;
		}
	}
	if (from != NULL)
		return acc_from(c, from);
	if (csv != NULL && par_rank() == 0 && (cf = acc_open(csv, tmp, sizeof(tmp))) == NULL) {
		free(c);
		return 1;
	}
	n = acc_ladder(quick, c, ACC_MAX_CASES);
	if (only != NULL) {
		/* --only: the rungs of those scenes (the ladder kept whole for the
		 * merge's scene order) */
		size_t k = 0;

		all = malloc(n * sizeof(*all));
		if (all == NULL) {
			free(c);
			return 1;
		}
		memcpy(all, c, n * sizeof(*all));
		nall = n;
		for (size_t i = 0; i < n; i++)
			if (acc_in_list(only, c[i].scene))
				c[k++] = c[i];
		if (k == 0) {
			fprintf(stderr, "fracsim bench accuracy: --only '%s': no bench scene of "
				"that name (expected a comma list such as acc-grid,acc-parcels)\n",
				only);
			free(all);
			free(c);
			if (cf != NULL) {
				fclose(cf);
				unlink(tmp);
			}
			return 2;
		}
		n = k;
	}
	am = (struct acc_map){ dir, c, (int)reps };
	if ((f = open_memstream(&buf, &len)) == NULL) {
		free(c);
		return 1;
	}
	rc = par_map(n, acc_case_fn, &am, "fracsim bench accuracy", f, stderr, &res);
	if (fclose(f) != 0 && rc == 0)
		rc = FR_ENOMEM;
	if (rc == 0 && res.failed > 0)
		rc = FR_EIO;
	if (rc < 0 || par_rank() != 0)
		goto out;
	m = calloc(n, sizeof(*m));
	rows = calloc(n, sizeof(*rows));
	if (m == NULL || rows == NULL || len != n * sizeof(*m)) {
		rc = FR_ENOMEM;
		goto out;
	}
	memcpy(m, buf, len);
	acc_rows(c, m, n, rows);
	printf("fracsim bench accuracy%s: %zu rungs, each in %llu processes (peak = its max "
	       "RSS) run back to back for %g ms CPU (median of one run's CPU time; a rung "
	       "over %g s runs once)\n",
	       quick ? " --quick" : "", n, reps, 1e3 * ACC_BATCH_CPU_S, ACC_SLOW_S);
	acc_print(stdout, rows, n);
	if (only != NULL && cf != NULL) {
		/* the goals on the whole table the rows were merged into */
		if ((rc = acc_merge(csv, all, nall, only, rows, n, &merged, &nm)) < 0)
			goto out;
		printf("\nthe goals on %s with the rows of %s replaced (%zu rows)\n", csv, only,
		       nm);
		acc_goals(stdout, merged, nm, true);
	} else {
		/* --only without --csv: goal 3 on the ladders that ran, if any */
		bool grains = !quick;

		if (only != NULL) {
			grains = false;
			for (size_t i = 0; i < n; i++)
				grains = grains || strcmp(rows[i].tier, "cfd-dem") == 0;
		}
		acc_goals(stdout, rows, n, grains);
	}
	if (cf != NULL) {
		rc = merged != NULL ? acc_close(cf, tmp, csv, merged, nm)
				    : acc_close(cf, tmp, csv, rows, n);
		cf = NULL;
		if (rc == 0)
			printf("\nwrote %s (%zu rows)\n", csv, merged != NULL ? nm : n);
	}
	printf("elapsed %.1f s wall on %d rank%s\n", fr_mono_s() - t0, par_size(),
	       par_size() == 1 ? "" : "s");
out:
	if (cf != NULL)
		acc_close(cf, tmp, csv, NULL, 0);
	free(buf);
	free(m);
	free(rows);
	free(merged);
	free(all);
	free(c);
	if (rc < 0 && par_rank() == 0)
		fprintf(stderr, "fracsim bench accuracy: the bench did not complete\n");
	return rc < 0 ? 1 : 0;
}

/* fracsim bench dem: the DEM core's speed on a settled pack (dem_bench.h). */
static int
cmd_bench(int argc, char **argv)
{
	struct dem_bench_spec s = { { 0, 0, 0 }, 0, 0, 1, 0.5, 1 };
	struct dem_bench_result r = { 0 };
	char err[FR_ERRLEN];
	bool json = false, have_box = false;
	double v;

	if (argc >= 1 && strcmp(argv[0], "cell") == 0)
		return cmd_bench_cell(argc, argv);
	if (argc >= 1 && strcmp(argv[0], "accuracy") == 0)
		return cmd_bench_accuracy(argc, argv);
	if (argc < 1 || strcmp(argv[0], "dem") != 0) {
		fprintf(stderr, "usage: fracsim bench dem --box X,Y,Z --radius R --steps N "
			"[--threads T] [--fill F] [--seed S] [--json]   (mm)\n"
			"       fracsim bench cell [--domain rve|cell] [--rve D50S] [--threads T] "
			"[--seed S] [--cache DIR] [--pack-only] [--json]\n"
			"       fracsim bench accuracy [--quick] [--repeats N] [--scenes DIR] "
			"[--only SCENES] [--csv FILE] | --from CSV\n");
		return 2;
	}
	for (int i = 1; i < argc; i++) {
		const char *o = argv[i], *a = i + 1 < argc ? argv[i + 1] : NULL;

		if (strcmp(o, "--json") == 0) {
			json = true;
			continue;
		}
		if (!a) {
			fprintf(stderr, "fracsim: bench dem %s: expected a value\n", o);
			return 2;
		}
		i++;
		if (strcmp(o, "--box") == 0) {
			if (parse_box_mm(a, s.box) < 0)
				return 2;
			have_box = true;
		} else if (strcmp(o, "--radius") == 0) {
			if (parse_pos(o, a, &v) < 0)
				return 2;
			s.radius = v * 1e-3;
		} else if (strcmp(o, "--steps") == 0 || strcmp(o, "--threads") == 0
			   || strcmp(o, "--seed") == 0) {
			if (parse_pos(o, a, &v) < 0 || v != floor(v) || v > 1e12
			    || (o[2] == 't' && v > 64)) {
				if (v == v)
					fprintf(stderr, "fracsim: bench dem %s '%s': expected a whole "
						"number%s\n", o, a, o[2] == 't' ? " in 1..64" : "");
				return 2;
			}
			if (o[2] == 's' && o[3] == 't')
				s.steps = (long)v;
			else if (o[2] == 't')
				s.threads = (int)v;
			else
				s.seed = (uint64_t)v;
		} else if (strcmp(o, "--fill") == 0) {
			if (parse_pos(o, a, &v) < 0 || v > 1.0) {
				fprintf(stderr, "fracsim: bench dem --fill '%s': expected a fraction "
					"of the box height in (0, 1]\n", a);
				return 2;
			}
			s.fill = v;
		} else {
			fprintf(stderr, "fracsim: bench dem: unknown option '%s'\n", o);
			return 2;
		}
	}
	if (!have_box || !(s.radius > 0) || s.steps <= 0) {
		fprintf(stderr, "fracsim: bench dem: --box, --radius and --steps are required\n");
		return 2;
	}
	if (dem_bench_run(&s, &r, err, sizeof(err)) < 0) {
		fprintf(stderr, "fracsim: %s\n", err);
		return 1;
	}
	if (json)
		printf("{\"particles\": %zu, \"steps\": %ld, \"seconds\": %.6g, "
		       "\"particle_steps_per_s\": %.6g, \"solid_fraction\": %.4f, "
		       "\"threads\": %d, \"cpu_seconds\": %.6g, \"particle_steps_per_cpu_s\": %.6g, "
		       "\"setup_seconds\": %.4g, \"settle_steps\": %ld, "
		       "\"rebuilds\": %ld, \"contacts\": %zu, \"pairs\": %zu}\n", r.particles, r.steps,
		       r.seconds, r.particle_steps_per_s, r.solid_fraction, r.threads,
		       r.cpu_seconds, r.particle_steps_per_cpu_s,
		       r.setup_seconds, r.settle_steps, r.rebuilds, r.contacts, r.pairs);
	else
		printf("particles %zu\nsteps %ld\nseconds %.6g\nparticle_steps_per_s %.6g\n"
		       "solid_fraction %.4f\nthreads %d\ncpu_seconds %.6g\n"
		       "particle_steps_per_cpu_s %.6g\nsetup_seconds %.4g\nsettle_steps %ld\n"
		       "rebuilds %ld\ncontacts %zu\npairs %zu\n", r.particles, r.steps, r.seconds,
		       r.particle_steps_per_s, r.solid_fraction, r.threads, r.cpu_seconds,
		       r.particle_steps_per_cpu_s, r.setup_seconds,
		       r.settle_steps, r.rebuilds, r.contacts, r.pairs);
	return 0;
}

/* ---- stress ---- */

/* A whole number for --n or --seed (decimal or 0x hex), the rest of the
 * argument empty. */
static int
parse_u64(const char *opt, const char *v, unsigned long long max, unsigned long long *out)
{
	char *end;

	errno = 0;
	*out = strtoull(v, &end, 0);
	if (v[0] == '\0' || v[0] == '-' || *end != '\0' || errno != 0 || *out > max) {
		fprintf(stderr, "fracsim stress: %s '%s': expected a whole number in 0..%llu\n",
			opt, v, max);
		return FR_EINVAL;
	}
	return 0;
}

/* The stress run as a map of cases (par.h), spread over MPI ranks under
 * mpirun: case i's record is the bytes of its struct stress_record (plain
 * data, a function of (S, i) alone; the ranks run the same binary), and on
 * rank 0 they come back in index order into rec[], as stress_range would
 * have filled it.  Elsewhere rec[] is left as it was. */
struct stress_map {
	uint64_t seed;
	const struct sim_tier_ops *tier;
};

static int
stress_case(void *ctx, size_t i, FILE *out, FILE *ef)
{
	const struct stress_map *m = ctx;
	struct stress_record r;

	struct timespec t0, t1;

	(void)ef;
	memset(&r, 0, sizeof(r));
	clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t0);
	stress_range(m->seed, m->tier, (long)i, (long)i + 1, &r);
	clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t1);
	r.cpu_seconds = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
	return fwrite(&r, sizeof(r), 1, out) == 1 ? 0 : FR_ENOMEM;
}

/* --verbose: each case's line as its record lands on rank 0, in index
 * order (par_map_each), so a long tally that is stopped has said what it
 * found so far.  The line on stdout is the one the end of the run would
 * have printed (the same bytes with 1 or N ranks); its CPU time, which
 * depends on the machine, goes to stderr. */
struct stress_show {
	bool json;
};

static void
stress_landed(void *ctx, size_t i, const void *bytes, size_t len)
{
	const struct stress_show *sh = ctx;
	struct stress_record r;

	if (len != sizeof(r))
		return;
	memcpy(&r, bytes, sizeof(r));
	if (sh->json) {
		stress_print_json(stdout, &r);
		printf("\n");
	} else
		stress_print(stdout, &r);
	fflush(stdout);
	fprintf(stderr, "fracsim stress: case %zu (seed 0x%016llx, %s): %s in %.3g CPU-s\n", i,
		(unsigned long long)r.seed, r.tier, stress_outcome_name(r.outcome), r.cpu_seconds);
}

static int
stress_par(uint64_t seed, const struct sim_tier_ops *tier, long n, struct stress_record *rec,
	   const struct stress_show *show)
{
	struct stress_map m = { seed, tier };
	struct par_result res;
	char *buf = NULL;
	size_t len = 0;
	FILE *f = open_memstream(&buf, &len);
	int rc;

	if (f == NULL)
		return FR_ENOMEM;
	rc = par_map_each((size_t)n, stress_case, &m, "fracsim stress", f, stderr, &res,
			  show != NULL ? stress_landed : NULL, (void *)show);
	if (fclose(f) != 0 && rc == 0)
		rc = FR_ENOMEM;
	/* a case fails only when its record found no memory */
	if (rc == 0 && res.failed > 0)
		rc = FR_ENOMEM;
	if (rc == 0 && par_rank() == 0) {
		if (len == (size_t)n * sizeof(*rec))
			memcpy(rec, buf, len);
		else
			rc = FR_ENOMEM;
	}
	free(buf);
	return rc;
}

/* Seeded random scenes at the extremes (stress.h): run N cases, or rerun
 * one by its case seed, and print the tally (exit 1 if any failed).  The
 * cases go through stress_range, the loop a process-spreading layer would
 * split: every case's seed comes from (S, i) and its record stands alone. */
static int
cmd_stress(int argc, char **argv)
{
	unsigned long long n = 100, seed = 1, one = 0;
	const struct sim_tier_ops *tier = sim_tier_default();
	bool json = false, verbose = false, have_case = false;
	struct stress_record *rec;
	struct stress_show show;
	long failed;

	for (int i = 0; i < argc; i++) {
		const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
		int rc = 0;

		if (strcmp(a, "--json") == 0)
			json = true;
		else if (strcmp(a, "--verbose") == 0)
			verbose = true;
		else if (v != NULL && strcmp(a, "--n") == 0)
			rc = parse_u64(a, argv[++i], 1000000, &n);
		else if (v != NULL && strcmp(a, "--seed") == 0)
			rc = parse_u64(a, argv[++i], UINT64_MAX, &seed);
		else if (v != NULL && strcmp(a, "--case") == 0) {
			rc = parse_u64(a, argv[++i], UINT64_MAX, &one);
			have_case = true;
		} else if (v != NULL && strcmp(a, "--tier") == 0) {
			char err[FR_ERRLEN];

			if (sim_tier_lookup(argv[++i], &tier, err, sizeof(err)) < 0) {
				fprintf(stderr, "fracsim stress: --tier: %s\n", err);
				return 2;
			}
		} else {
			verb_usage(stderr, "stress");
			return 2;
		}
		if (rc < 0)
			return 2;
	}
	if (have_case)
		n = 1;
	show.json = json;
	rec = calloc(n > 0 ? (size_t)n : 1, sizeof(*rec));
	if (rec == NULL) {
		fprintf(stderr, "fracsim stress: out of memory for %llu records\n", n);
		return 1;
	}
	if (have_case)
		stress_run((uint64_t)one, tier, &rec[0]);
	else if (stress_par((uint64_t)seed, tier, (long)n, rec, verbose ? &show : NULL) < 0) {
		fprintf(stderr, "fracsim stress: out of memory gathering %llu records\n", n);
		free(rec);
		return 1;
	}
	if (have_case)	/* the map's cases were shown as they landed */
		for (unsigned long long i = 0; i < n; i++) {
			if (json) {
				stress_print_json(stdout, &rec[i]);
				printf("\n");
			} else
				stress_print(stdout, &rec[i]);
		}
	if (!json)
		printf("seed %llu\n", seed);
	failed = stress_tally(stdout, rec, (long)n, json);
	free(rec);
	return failed > 0 ? 1 : 0;
}

static int cmd_help(int argc, char **argv);

static const struct verb verbs[] = {
	{ "run", "SCENE [--fidelity TIER] [--json] [--explain] [--no-skip RULE]... [--profile] [--vtk DIR] [--progress]",
	  "run a scene's schedule: per stage conductivity, width, embedment, fines", cmd_run },
	{ "validate", "[--fidelity TIER] [--scenes DIR]",
	  "check the calibration against the paper's figures", cmd_validate },
	{ "calibrate", "--from TIER SCENE... [--hold-out SCENE] --out FILE",
	  "fit the continuum tier's closures to another tier's runs; write them as a scene",
	  cmd_calibrate },
	{ "sweep", "SCENE --vary KEY=v1,v2,... [--vary ...] [--stages | --profile] [--csv] [--fidelity TIER]",
	  "run every combination of the values, one CSV row each", cmd_sweep },
	{ "serve", "[--listen 127.0.0.1:1502] [--scene SCENE] [--speed N] [--faults FILE] "
	  "[--seed N] [--registers FILE]",
	  "serve the virtual rig as Modbus TCP instruments", serve_main },
	{ "embed", "[--scenes DIR] [--hardness X]",
	  "the V2/V3 embedment table from grains (dem tier) beside the continuum law and the paper",
	  cmd_embed },
	{ "bench", "dem --box X,Y,Z --radius R --steps N [--threads T] [--fill F] [--seed S] [--json]",
	  "time the DEM core on a settled pack (lengths in mm); bench cell [--domain rve|cell]: "
	  "the paper's 20/40 pack through 3-27 MPa; bench accuracy [--quick] [--repeats N] "
	  "[--only SCENES] [--csv FILE]: run time against error over every tier's resolutions", cmd_bench },
	{ "stress", "[--n N] [--seed S] [--tier TIER] [--case SEED] [--verbose] [--json]",
	  "seeded random scenes at the extremes: passed, recovered, refused by reason, failed "
	  "(each with its case seed, for --case)", cmd_stress },
	{ "help", "", "print this text", cmd_help },
};
#define N_VERBS (sizeof(verbs) / sizeof(verbs[0]))

/* "fracsim NAME ARGS", with TIER spelled out from the registry
 * ("analytic|continuum"), so a new tier shows up in every usage line. */
static void
print_line(FILE *fp, const struct verb *v)
{
	const char *a = v->args, *t;

	fprintf(fp, "fracsim %s%s", v->name, a[0] != '\0' ? " " : "");
	while ((t = strstr(a, "TIER")) != NULL) {
		fprintf(fp, "%.*s", (int)(t - a), a);
		for (size_t i = 0; i < sim_tier_count(); i++)
			fprintf(fp, "%s%s", i ? "|" : "", sim_tier_at(i)->name);
		a = t + 4;
	}
	fprintf(fp, "%s\n", a);
}

static void
verb_usage(FILE *fp, const char *name)
{
	for (size_t i = 0; i < N_VERBS; i++)
		if (strcmp(name, verbs[i].name) == 0) {
			fprintf(fp, "usage: ");
			print_line(fp, &verbs[i]);
		}
}

static int
cmd_help(int argc, char **argv)
{
	char names[256];

	(void)argc;
	(void)argv;
	printf("usage: fracsim VERB ...\n");
	for (size_t i = 0; i < N_VERBS; i++) {
		printf("  ");
		print_line(stdout, &verbs[i]);
		printf("      %s\n", verbs[i].help);
	}
	sim_tier_names(names, sizeof(names));
	printf("  TIER: %s (auto: %s); without --fidelity, the scene's "
	       "[numerics] fidelity\n", names, SIM_TIER_DEFAULT);
	return 0;
}

/* The verbs whose cases spread over MPI ranks (par.h); under mpirun the
 * others run on rank 0 alone while the other ranks wait for its status.
 * Of bench's, `bench accuracy` spreads (its rungs are the cases). */
static bool
verb_par(int argc, char **argv)
{
	static const char *const par_verbs[] = { "sweep", "stress" };
	const char *name = argv[1];

	if (strcmp(name, "bench") == 0)
		return argc > 2 && strcmp(argv[2], "accuracy") == 0;
	for (size_t i = 0; i < sizeof(par_verbs) / sizeof(par_verbs[0]); i++)
		if (strcmp(name, par_verbs[i]) == 0)
			return true;
	return false;
}

static int
dispatch(int argc, char **argv)
{
	if (argc < 2) {
		cmd_help(0, NULL);
		return 2;
	}
	for (size_t i = 0; i < N_VERBS; i++) {
		if (strcmp(argv[1], verbs[i].name) != 0)
			continue;
		if (par_size() > 1 && !verb_par(argc, argv)) {
			if (par_rank() != 0)
				return 0;
			fprintf(stderr, "fracsim: %s does not spread over ranks: rank 0 runs "
				"it, the other %d wait\n", argv[1], par_size() - 1);
		}
		/* `fracsim run --help`: the verb's own usage line, not a scene
		 * named "--help" */
		if (argc == 3 && (strcmp(argv[2], "--help") == 0 || strcmp(argv[2], "-h") == 0)) {
			verb_usage(stdout, argv[1]);
			return 0;
		}
		return verbs[i].fn(argc - 2, argv + 2);
	}
	fprintf(stderr, "fracsim: unknown verb '%s' (try fracsim help)\n", argv[1]);
	return 2;
}

/* Under mpirun or srun every rank runs main (par.h); one exit status. */
int
main(int argc, char **argv)
{
	if (par_init(&argc, &argv) < 0) {
		fprintf(stderr, "fracsim: MPI would not start (MPI_Init failed)\n");
		return 1;
	}
	return par_finalize(dispatch(argc, argv));
}
