/* fracsim.c -- the physics on the command line: run a scene's schedule,
 * validate the calibration against the paper (sim/PHYSICS.md §7), sweep keys.
 *
 * Verbs are rows of one table { name, args, help, fn }; adding one is one
 * row.  `fracsim help` prints the table, main() dispatches on it, each
 * verb's usage message is its row, and README.md's usage block holds the
 * same lines (tests/integration/test_usage.py compares them both ways). */
#include <errno.h>
#include <math.h>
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
#include "err.h"
#include "util.h"
#include "serve.h"
#include "dem/dem_bench.h"
#include "dem/dem_cell.h"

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
	bool json, explain, csv, profile;
	const char *vtk;                        /* --vtk DIR: the dem tier's snapshots */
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
	if (rc < 0)
		return rc;
	return scene_validate(s, err, n);
}

static void
print_text(const struct scene *s, const struct plan_stage *r, const double *prof)
{
	printf("scene: %s (%d stages)\n", s->path, s->sched.n);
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
	printf("{\"scene\": \"%s\", \"fidelity\": \"%s\", \"stages\": [", s->path,
	       t->name);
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
		       "\"m_suspended_kg\": %.10g}",
		       i ? "," : "", i + 1, st->stress / 1e6, st->flow * 6e7,
		       o->viscosity * 1e3, o->conductivity / UM2CM, o->k_eff / DARCY,
		       o->k_clean / DARCY, o->width * 1e3, o->embed * 1e6, o->embed * 1e6,
		       o->front, o->front / s->length, o->dp / 1e3, r[i].loss,
		       r[i].sigma_mean, r[i].sigma_max, r[i].x_sigma_max, o->m_in,
		       o->m_ret, o->m_deposit, o->m_out, o->m_eroded, o->m_susp);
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
		else if (strcmp(argv[i], "--vtk") == 0 && i + 1 < argc)
			o->vtk = argv[++i];
		else if (np < maxpos)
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
run_scene(const struct scene *s, const struct sim_tier_ops *tier,
	  struct plan *p, struct plan_stage *r, double *profile)
{
	char err[FR_ERRLEN] = "";
	const char *missing;
	const struct sim_tier_ops *asked = sim_tier_for_scene(s, &missing);
	int rc;

	if (tier == NULL)
		tier = asked;
	if (missing != NULL && tier == asked) {
		fprintf(stderr, "fracsim: %s: [numerics] fidelity = %s: that tier "
			"is not built yet; the %s tier answers\n", s->path,
			missing, tier->name);
	}
	plan_make(p, s);
	rc = plan_run(s, p, tier, r, profile, err, sizeof(err));
	if (rc < 0)
		fprintf(stderr, "fracsim: %s\n", err);
	return rc;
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
	if (o.vtk != NULL && o.tier != sim_tier_find("dem")) {
		fprintf(stderr, "fracsim: --vtk %s: only the dem tier has grains to write "
			"(this run's tier: %s)\n", o.vtk, o.tier->name);
		return 2;
	}
	if (o.vtk != NULL && vtk_dir_ok(o.vtk) < 0)
		return 1;
	/* the dem tier's per-stage report (stderr under --json) and snapshots */
	sim_tier_dem_outputs(o.json ? stderr : stdout, o.vtk);
	prof = calloc((size_t)s.cells, sizeof(double));
	if (prof == NULL || run_scene(&s, o.tier, &p, r, prof) < 0) {
		free(prof);
		return 1;
	}
	if (o.explain)
		plan_print(&p, o.tier, o.json ? stderr : stdout);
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
csv_row(const struct scene *s, const struct vary *v, int nv, const int *ix,
	int stage, const struct plan_stage *r)
{
	const struct cell_obs *o = &r->obs;
	const struct scene_stage *st = &s->sched.st[stage];

	for (int k = 0; k < nv; k++)
		printf("\"%s\",", v[k].val[ix[k]]);
	printf("%d,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n",
	       stage + 1, st->stress / 1e6, st->flow * 6e7, o->viscosity * 1e3,
	       o->conductivity / UM2CM, o->k_eff / DARCY, o->width * 1e3,
	       o->embed * 1e6, o->front / s->length, o->dp / 1e3, r->loss,
	       o->m_ret * 1e6, o->m_deposit * 1e6, o->m_out * 1e6);
}

#define MAX_CELLS 10000         /* scene_validate's limit on [numerics] cells */

/* One combination: set the keys, run, print its rows. */
static int
sweep_one(const struct scene *base, const struct vary *v, int nv, const int *ix,
	  const struct run_opts *o, int all, double *prof)
{
	struct scene s = *base;
	struct plan p;
	struct plan_stage r[SCENE_MAX_STAGES];
	char err[FR_ERRLEN] = "";

	for (int k = 0; k < nv; k++) {
		char kv[256];

		if (snprintf(kv, sizeof(kv), "%s=%s", v[k].key, v[k].val[ix[k]]) >= (int)sizeof(kv)) {
			fprintf(stderr, "fracsim: --vary %s: value too long\n", v[k].key);
			return FR_EINVAL;
		}
		if (set_key(&s, kv, err, sizeof(err)) < 0) {
			fprintf(stderr, "fracsim: --vary %s: %s\n", kv, err);
			return FR_EINVAL;
		}
	}
	if (run_scene(&s, o->tier, &p, r, prof) < 0)
		return FR_EINVAL;
	if (!o->profile) {
		for (int i = all ? 0 : s.sched.n - 1; i < s.sched.n; i++)
			csv_row(&s, v, nv, ix, i, &r[i]);
		return 0;
	}
	for (int i = 0; i < s.cells; i++) {
		for (int k = 0; k < nv; k++)
			printf("\"%s\",", v[k].val[ix[k]]);
		printf("%.6g,%.6g\n", 1e3 * s.length * (i + 0.5) / s.cells, prof[i]);
	}
	return 0;
}

static int
cmd_sweep(int argc, char **argv)
{
	struct run_opts o;
	struct vary v[MAX_VARY];
	struct scene base;
	char *pos[1], err[FR_ERRLEN] = "", *rest[64];
	int nv = 0, nr = 0, ix[MAX_VARY] = { 0 }, all = 0, np, k, rc = 0;
	double *prof;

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
	prof = calloc(MAX_CELLS, sizeof(double));
	if (prof == NULL)
		return 1;
	for (k = 0; k < nv; k++)
		printf("\"%s\",", v[k].key);
	printf(o.profile ? "x_mm,sigma_kg_m3\n" : "stage,stress_MPa,flow_mL_min,"
	       "viscosity_mPas,conductivity_um2cm,permeability_D,width_mm,embed_um,"
	       "front_frac,dp_kPa,loss,retained_mg,deposit_mg,out_mg\n");
	do {
		if (sweep_one(&base, v, nv, ix, &o, all, prof) < 0) {
			rc = 1;
			break;
		}
		for (k = nv - 1; k >= 0; k--) {
			if (++ix[k] < v[k].n)
				break;
			ix[k] = 0;
		}
	} while (k >= 0);
	free(prof);
	return rc;
}

/* ---- validate (sim/PHYSICS.md §7) ---- */

struct vctx {
	const char *dir;
	const struct sim_tier_ops *tier;
	int fails, rows;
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

static void
row(struct vctx *v, const char *id, const char *what, const char *model,
    const char *target, const char *tol, bool pass)
{
	printf("%-4s %-44s %-24s %-22s %-10s %s\n", id, what, model, target, tol,
	       pass ? "pass" : "FAIL");
	v->rows++;
	if (!pass)
		v->fails++;
}

/* Last stage of a scene with overrides, or NULL with the failure counted. */
static const struct plan_stage *
vlast(struct vctx *v, const char *file, const char *const *kv, struct plan_stage *r)
{
	int n = 0;

	if (vrun(v, file, kv, r, &n) < 0) {
		v->fails++;
		return NULL;
	}
	return &r[n - 1];
}

static void
v1(struct vctx *v)
{
	static const char *const free_kv[] = { "schedule.fines=0 %", NULL };
	struct plan_stage a[SCENE_MAX_STAGES], b[SCENE_MAX_STAGES];
	const struct plan_stage *f = vlast(v, "v1-fines.ini", NULL, a);
	const struct plan_stage *c = vlast(v, "v1-fines.ini", free_kv, b);
	char m[64];

	if (f == NULL || c == NULL)
		return;
	snprintf(m, sizeof(m), "kw %.3g / %.4g = %.3f", f->obs.conductivity / UM2CM,
		 c->obs.conductivity / UM2CM, f->obs.conductivity / c->obs.conductivity);
	row(v, "V1", "10 % fines, 27 MPa: kw / fines-free", m, "< 0.05", "-",
	    f->obs.conductivity < 0.05 * c->obs.conductivity);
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
	int n = 0, grow = 0, order = 0, nst = 0;
	char m[64];
	double e;

	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 3; j++)
			if (isnan(embed35(v, mods[i], meshes[j], r[i][j], &n))) {
				v->fails++;
				return;
			}
	e = r[2][0][n - 1].obs.embed;
	snprintf(m, sizeof(m), "%.4f mm", e * 1e3);
	row(v, "V2", "embedment at 35 MPa, E_p 3000 MPa, 20/40", m, "0.040 mm",
	    "0.004 mm", fabs(e - 0.040e-3) <= 0.004e-3);
	e = r[0][0][n - 1].obs.embed;
	snprintf(m, sizeof(m), "%.4f mm", e * 1e3);
	row(v, "V2", "embedment at 35 MPa, E_p 1000 MPa, 20/40", m, "0.020 mm",
	    "0.002 mm", fabs(e - 0.020e-3) <= 0.002e-3);
	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 3; j++) {
			int ok = 1;

			for (int k = 2; k < n; k++)
				ok &= r[i][j][k].obs.embed > r[i][j][k - 1].obs.embed;
			grow += ok;
		}
	for (int k = 1; k < n; k++)
		for (int i = 0; i < 3; i++, nst++)
			order += r[i][0][k].obs.embed < r[i][1][k].obs.embed
				&& r[i][1][k].obs.embed < r[i][2][k].obs.embed;
	snprintf(m, sizeof(m), "%d/9 grow, %d/%d ordered", grow, order, nst);
	row(v, "V3", "grows with stress; 20/40 < 30/50 < 40/70", m, "all", "-",
	    grow == 9 && order == nst);
}

static void
v4(struct vctx *v)
{
	static const char *const lams[] = { "5 1/m", "10 1/m", "20 1/m", "35 1/m", "50 1/m" };
	static const char *const fr[] = { "1 %", "2 %", "3 %", "4 %" };
	struct plan_stage r[SCENE_MAX_STAGES];
	double kw[5];
	int mono = 1;
	char m[64], a[64];
	const char *kv[] = { a, NULL };
	const struct plan_stage *x;

	for (int i = 0; i < 4; i++) {
		snprintf(a, sizeof(a), "schedule.fines=%s", fr[i]);
		if ((x = vlast(v, "v4-filtration.ini", kv, r)) == NULL)
			return;
		kw[i] = x->obs.conductivity / UM2CM;
		mono &= i == 0 || kw[i] < kw[i - 1];
	}
	snprintf(m, sizeof(m), "%.4g um2.cm", kw[0]);
	row(v, "V4", "lambda 35, 15 MPa, 1 % fines: kw", m, "150 um2.cm", "15",
	    fabs(kw[0] - 150) <= 15);
	snprintf(m, sizeof(m), "%.4g um2.cm", kw[3]);
	row(v, "V4", "lambda 35, 15 MPa, 4 % fines: kw", m, "80 um2.cm", "8",
	    fabs(kw[3] - 80) <= 8);
	for (int i = 0; i < 5; i++) {
		snprintf(a, sizeof(a), "fines.filtration=%s", lams[i]);
		if ((x = vlast(v, "v4-filtration.ini", kv, r)) == NULL)
			return;
		kw[i] = x->obs.conductivity / UM2CM;
		mono &= i == 0 || kw[i] < kw[i - 1];
	}
	snprintf(m, sizeof(m), "%.4g..%.4g um2.cm", kw[0], kw[4]);
	row(v, "V4", "falls with lambda (5..50) and with 1..4 %", m, "monotone", "-",
	    mono);
}

static void
v5(struct vctx *v)
{
	static const char *const mus[] = { "1 mPa.s", "10 mPa.s", "20 mPa.s" };
	static const double lo[] = { 0, 0.50, 0.45 }, hi[] = { 0.20, 0.60, 0.60 };
	struct plan_stage r[SCENE_MAX_STAGES];
	double loss[3];
	char m[64], a[64], w[64], t[64];
	const char *kv[] = { a, NULL };

	for (int i = 0; i < 3; i++) {
		const struct plan_stage *x;
		double f;

		snprintf(a, sizeof(a), "stage 2.viscosity=%s", mus[i]);
		if ((x = vlast(v, "v5-viscosity.ini", kv, r)) == NULL)
			return;
		f = x->obs.front / 0.10;
		loss[i] = x->loss;
		snprintf(m, sizeof(m), "front %.3f L", f);
		snprintf(w, sizeof(w), "%s: front (90 %% retained)", mus[i]);
		if (i == 0)
			snprintf(t, sizeof(t), "< 0.20 L");
		else
			snprintf(t, sizeof(t), "%.2f..%.2f L", lo[i], hi[i]);
		row(v, "V5", w, m, t, "-", f >= lo[i] && f < hi[i]);
	}
	snprintf(m, sizeof(m), "%.1f %% vs %.1f %%", 100 * loss[2], 100 * loss[1]);
	row(v, "V5", "permeability loss 20 > 10 mPa.s", m, "larger", "-", loss[2] > loss[1]);
}

static void
v6(struct vctx *v)
{
	static const char *const q[] = { "100 mL/min", "200 mL/min", "300 mL/min" };
	static const double llo[] = { 0.30, 0.50, 0.80 }, lhi[] = { 0.40, 0.65, 1.0 };
	static const double flo[] = { 0, 0.50, 0.80 }, fhi[] = { 0.25, 0.60, 1.0001 };
	static const char *const lt[] = { "35 %", "55-60 %", "> 80 %" };
	static const char *const ltol[] = { "5 %", "5 %", "-" };
	static const char *const ft[] = { "< 0.25 L", "0.50..0.60 L", "> 0.80 L" };
	struct plan_stage r[SCENE_MAX_STAGES];
	char m[64], a[64], w[80];
	const char *kv[] = { a, NULL };

	for (int i = 0; i < 3; i++) {
		const struct plan_stage *x;
		double f;

		snprintf(a, sizeof(a), "stage 2.flow=%s", q[i]);
		if ((x = vlast(v, "v6-rate.ini", kv, r)) == NULL)
			return;
		f = x->obs.front / 0.10;
		snprintf(w, sizeof(w), "%s: permeability loss", q[i]);
		snprintf(m, sizeof(m), "%.1f %%", 100 * x->loss);
		row(v, "V6", w, m, lt[i], ltol[i], x->loss >= llo[i] && x->loss <= lhi[i]);
		snprintf(w, sizeof(w), "%s: front", q[i]);
		snprintf(m, sizeof(m), "%.3f L", f);
		row(v, "V6", w, m, ft[i], "-", f >= flo[i] && f < fhi[i]);
	}
}

static void
v7(struct vctx *v)
{
	static const double ratio[] = { 0.06, 0.08, 0.09, 0.097, 0.103, 0.11, 0.12, 0.14 };
	const int n = (int)(sizeof(ratio) / sizeof(ratio[0]));
	struct plan_stage r[SCENE_MAX_STAGES];
	double ret[8], d_t;
	char m[80], a[64], path[1024], err[FR_ERRLEN];
	const char *kv[] = { a, NULL };
	struct scene sc;

	snprintf(path, sizeof(path), "%s/v7-bridging.ini", v->dir);
	if (load_scene(&sc, path, err, sizeof(err)) < 0) {
		v->fails++;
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
	row(v, "V7", "retention jumps across d_f/d_t = 0.1", m,
	    "x1.3 at 0.09->0.11", "<25% off", ret[5] / ret[2] >= 1.3
	    && ret[1] / ret[0] < 1.25 && ret[7] / ret[6] < 1.25);
}

static int
cmd_validate(int argc, char **argv)
{
	struct vctx v = { "etc/scenes", sim_tier_default(), 0, 0 };

	for (int i = 0; i < argc; i++) {
		if (strcmp(argv[i], "--fidelity") == 0 && i + 1 < argc) {
			if (parse_tier(argv[++i], &v.tier) < 0)
				return 2;
		} else if (strcmp(argv[i], "--scenes") == 0 && i + 1 < argc)
			v.dir = argv[++i];
		else {
			verb_usage(stderr, "validate");
			return 2;
		}
	}
	printf("fracsim validate: %s tier, scenes in %s (sim/PHYSICS.md §7)\n",
	       v.tier->name, v.dir);
	printf("%-4s %-44s %-24s %-22s %-10s %s\n", "id", "case", "model", "target",
	       "tol", "result");
	v1(&v);
	v2v3(&v);
	v4(&v);
	v5(&v);
	v6(&v);
	v7(&v);
	printf("%d rows, %d failed\n", v.rows, v.fails);
	return v.fails ? 1 : 0;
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
	if (argc < 1 || strcmp(argv[0], "dem") != 0) {
		fprintf(stderr, "usage: fracsim bench dem --box X,Y,Z --radius R --steps N "
			"[--threads T] [--fill F] [--seed S] [--json]   (mm)\n"
			"       fracsim bench cell [--domain rve|cell] [--rve D50S] [--threads T] "
			"[--seed S] [--cache DIR] [--pack-only] [--json]\n");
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

static int cmd_help(int argc, char **argv);

static const struct verb verbs[] = {
	{ "run", "SCENE [--fidelity TIER] [--json] [--explain] [--profile] [--vtk DIR]",
	  "run a scene's schedule: per stage conductivity, width, embedment, fines", cmd_run },
	{ "validate", "[--fidelity TIER] [--scenes DIR]",
	  "check the calibration against the paper's figures", cmd_validate },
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
	  "the paper's 20/40 pack through 3-27 MPa", cmd_bench },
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

int
main(int argc, char **argv)
{
	if (argc < 2) {
		cmd_help(0, NULL);
		return 2;
	}
	for (size_t i = 0; i < N_VERBS; i++)
		if (strcmp(argv[1], verbs[i].name) == 0)
			return verbs[i].fn(argc - 2, argv + 2);
	fprintf(stderr, "fracsim: unknown verb '%s' (try fracsim help)\n", argv[1]);
	return 2;
}
