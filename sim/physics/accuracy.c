/* accuracy.c -- the ladders of `fracsim bench accuracy`, one rung measured
 * in a child process, and the errors and Pareto marks of the rows
 * (accuracy.h). */
#define _DEFAULT_SOURCE         /* wait4: the child's own peak memory */
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/time.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#include "accuracy.h"
#include "dem_cache.h"
#include "plan.h"
#include "tier.h"
#include "err.h"
#include "util.h"

#define UM2CM 1e-14             /* m3 per um2.cm */

/* ---- the ladders ----
 *
 * Scenes (etc/scenes/acc-*.ini; each file says why it makes resolution
 * matter), their reference, and the ladders run on them.  The continuum
 * family (analytic and continuum share the laws of analytic.h, so either
 * answers for the other's model) runs on the first three; the grain family
 * (dem and cfd-dem share the grain problem of sim_tier_dem_spec) on the
 * last.  Settings are whole (accuracy.h): the continuum's are cells and
 * cfl, the grain tiers' the RVE. */
struct lad {
	const char *tier, *knob, *fmt;  /* fmt: the settings, %g the knob's value */
	double v[10];
	int n, nquick;                  /* the first nquick are the --quick ladder */
	int nseed;                      /* > 0: each value on this many realisations,
					 * seeds SEED0 + 1.. of seedkey */
	const char *seedkey;            /* "grains.seed" (packs) or "fines.seed" (the
					 * parcels' stream); NULL with nseed 0 */
};

#define SEED0 100

struct accscene {
	const char *file;
	int kind;                       /* ACC_REF_EXACT or _CONVERGED */
	const char *ref_tier, *ref_set, *ref_set_quick;
	bool quick;                     /* in --quick */
	const struct lad *lad;
	int nlad;
};

#define CELLS "numerics.cells=%g;numerics.cfl=0.9"
#define CFL "numerics.cells=50;numerics.cfl=%g"
#define RVE "grains.rve=%g"

static const struct lad cont_lads[] = {
	{ "continuum", "cells", CELLS, { 10, 20, 40, 80, 160, 320, 640, 1280 }, 8, 5, 0, NULL },
	{ "continuum", "cfl", CFL, { 1, 0.5, 0.25, 0.1 }, 4, 2, 0, NULL },
	{ "analytic", "cells", CELLS, { 10, 20, 40, 80, 160, 640 }, 6, 3, 0, NULL },
};

/* An RVE's kw and dents scatter by several percent from one random pack
 * to the next of the same size (that scatter, not the size, set the old
 * single-pack ladder's errors: 6.6, 3.2, 4.7, 1.0 %), so each size runs on
 * eight packs, the same eight seeds at every size: the error at a size is
 * their RMS, the error one run of that size should expect. */
static const struct lad grain_lads[] = {
	{ "dem", "rve", RVE, { 6, 9, 12 }, 3, 0, 8, "grains.seed" },
	{ "cfd-dem", "rve", RVE, { 6, 9, 12 }, 3, 0, 8, "grains.seed" },
};

/* the fluid grid over one pack (the RVE of 12 d50, settled the same way
 * every rung: only the grid differs), its fraction filtered by a Gaussian
 * of 2 d50 whatever the cell (acc-grid.ini says why): a model fixed by
 * the pack, which the grid only samples.  Each rung has more cells than
 * the last on every axis, across the gap included (2, 3, 4, 5 at both
 * stresses); the reference (0.9 d50, 6 across the gap) is the finest grid
 * on which the planner keeps the Darcy limit (k / h^2 below 1e-3: finer,
 * it adds the Brinkman term, another model) */
#define GRID_SET "grains.rve=12;grains.smooth=2;grains.grid=%g"
static const struct lad grid_lads[] = {
	{ "cfd-dem", "grid", GRID_SET, { 2.8, 1.9, 1.4, 1.1 }, 4, 0, 0, NULL },
};

/* the DEM step (the packs differ: settling is chaotic) */
static const struct lad step_lads[] = {
	{ "dem", "step", "grains.rve=8;grains.step=%g", { 0.3, 0.25, 0.2, 0.15, 0.1 }, 5, 0, 0, NULL },
};

/* the mass per parcel on one pack (acc-parcels.ini has the figures).  A
 * parcel count draws its own parcel stream, and the front (the 90 % point
 * of the retained parcels, on the flat tail of their profile) scatters
 * from one draw to the next by 1.3 to 3.3 % of L at 250 to 1000 parcels:
 * that scatter, not the count, set the old ladders (one stream: 2.78,
 * 2.14, 2.30, 0.19, 0.27 %; four: 1.62, 4.21, 1.27, 1.70, 0.56 %, an RMS
 * of four draws being uncertain by about 1/sqrt(8), 35 %, while rungs a
 * factor 2 apart differ by 1/sqrt(2) if the error is the draw's).  So each
 * count runs on PARCEL_SEEDS streams (the same seeds at every count) and
 * its error is their RMS, the error one run of that count should expect,
 * and the counts are a factor 4 apart: with 16 streams the RMS is good to
 * about 18 %, and a statistical error halves from rung to rung, so luck
 * alone reverses a step about 1 time in 300, not 1 in 4.  The reference
 * is one run of 64000 parcels (as many as four runs of 16000: its own
 * draw's error is about 0.3 % of L). */
#define PARCEL_SEEDS 16
static const struct lad parcel_lads[] = {
	{ "cfd-dem", "parcels", "grains.rve=8;fines.parcels=%g", { 250, 1000, 4000 },
	  3, 0, PARCEL_SEEDS, "fines.seed" },
};

/* the point-in-cell count of the fluid fraction on one pack and grid
 * (acc-points.ini says why): against the exact overlap, its limit */
static const struct lad points_lads[] = {
	{ "cfd-dem", "points", "grains.rve=12;grains.points=%g", { 8, 32, 128, 512, 2048 },
	  5, 0, 0, NULL },
};

#define NL(a) (int)(sizeof(a) / sizeof(a[0]))

static const struct accscene scenes[] = {
	{ "acc-herzig.ini", ACC_REF_EXACT, "analytic", "numerics.cells=2560;numerics.cfl=0.9",
	  "numerics.cells=2560;numerics.cfl=0.9", true, cont_lads, NL(cont_lads) },
	{ "acc-unsat.ini", ACC_REF_EXACT, "analytic", "numerics.cells=2560;numerics.cfl=0.9",
	  "numerics.cells=2560;numerics.cfl=0.9", true, cont_lads, NL(cont_lads) },
	{ "acc-transient.ini", ACC_REF_CONVERGED, "continuum",
	  "numerics.cells=2560;numerics.cfl=0.9", "numerics.cells=640;numerics.cfl=0.9", true,
	  cont_lads, NL(cont_lads) },
	{ "acc-grains.ini", ACC_REF_CONVERGED, "cfd-dem", "grains.rve=16", NULL, false,
	  grain_lads, NL(grain_lads) },
	{ "acc-grid.ini", ACC_REF_PARTIAL, "cfd-dem", "grains.rve=12;grains.smooth=2;grains.grid=0.9",
	  NULL, false, grid_lads, NL(grid_lads) },
	{ "acc-step.ini", ACC_REF_PARTIAL, "dem", "grains.rve=8;grains.step=0.05", NULL,
	  false, step_lads, NL(step_lads) },
	{ "acc-points.ini", ACC_REF_PARTIAL, "cfd-dem", "grains.rve=12;grains.points=0", NULL,
	  false, points_lads, NL(points_lads) },
	{ "acc-parcels.ini", ACC_REF_PARTIAL, "cfd-dem", "grains.rve=8;fines.parcels=64000",
	  NULL, false, parcel_lads, NL(parcel_lads) },
};

static void
put_case(struct acc_case *c, const char *scene, const char *tier, const char *knob,
	 double v, const char *set, bool ref, int kind)
{
	memset(c, 0, sizeof(*c));
	snprintf(c->scene, sizeof(c->scene), "%s", scene);
	snprintf(c->tier, sizeof(c->tier), "%s", tier);
	snprintf(c->knob, sizeof(c->knob), "%s", knob);
	snprintf(c->set, sizeof(c->set), "%s", set);
	c->value = v;
	c->ref = ref;
	c->ref_kind = kind;
}

size_t
acc_ladder(bool quick, struct acc_case *out, size_t max)
{
	size_t n = 0;
	char set[128];

	for (size_t s = 0; s < sizeof(scenes) / sizeof(scenes[0]); s++) {
		const struct accscene *sc = &scenes[s];

		if (quick && !sc->quick)
			continue;
		if (n < max)
			put_case(&out[n++], sc->file, sc->ref_tier, "reference", NAN,
				 quick ? sc->ref_set_quick : sc->ref_set, true, sc->kind);
		for (int l = 0; l < sc->nlad; l++) {
			const struct lad *ld = &sc->lad[l];

			for (int i = 0; i < (quick ? ld->nquick : ld->n) && n < max; i++)
				for (int k = 0; k < (ld->nseed > 0 ? ld->nseed : 1) && n < max; k++) {
					size_t len;

					snprintf(set, sizeof(set), ld->fmt, ld->v[i]);
					len = strlen(set);
					if (ld->nseed > 0)
						snprintf(set + len, sizeof(set) - len, ";%s=%d",
							 ld->seedkey, SEED0 + 1 + k);
					put_case(&out[n++], sc->file, ld->tier, ld->knob, ld->v[i],
						 set, false, sc->kind);
				}
		}
	}
	return n;
}

/* ---- one rung ---- */

static double
cpu_now(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* One process's record: the rung's outputs (of its first run) and the
 * time of each of its runs. */
struct batch {
	struct acc_meas m;
	int nt, cold;           /* runs timed; runs that made a pack, not timed */
	double cpu[ACC_BATCH_MAX], wall[ACC_BATCH_MAX];
};

/* The files in the pack cache's directory (-1: no cache, or unreadable). */
static long
cache_files(void)
{
	char dir[1024];
	DIR *d;
	struct dirent *e;
	long n = 0;

	if (dem_cache_dir(NULL, dir, sizeof(dir)) < 0 || dir[0] == '\0')
		return -1;
	if ((d = opendir(dir)) == NULL)
		return errno == ENOENT ? 0 : -1;        /* made on the first store */
	while ((e = readdir(d)) != NULL)
		n += e->d_name[0] != '.';
	closedir(d);
	return n;
}

static bool
same_outputs(const struct acc_meas *a, const struct acc_meas *b)
{
	size_t n = (size_t)a->stages * sizeof(double);

	return a->stages == b->stages && memcmp(a->k, b->k, n) == 0
	       && memcmp(a->front, b->front, n) == 0 && memcmp(a->embed, b->embed, n) == 0;
}

/* The runs themselves, in the child: load and set once, then run back to
 * back (the scene is not changed by a run: plan_run works on its copy)
 * until the runs have used ACC_BATCH_CPU_S, observing the first and
 * checking that each later one gives the same outputs. */
static void
run_batch(const char *dir, const struct acc_case *c, bool warm, struct batch *b)
{
	struct scene s;
	struct plan p;
	struct plan_stage r[SCENE_MAX_STAGES];
	struct acc_choice ch;
	const struct sim_tier_ops *t;
	char path[600], err[FR_ERRLEN] = "";
	struct acc_meas *m = &b->m;
	double spent = 0;

	memset(b, 0, sizeof(*b));
	snprintf(path, sizeof(path), "%s/%s", dir, c->scene);
	memset(&ch, 0, sizeof(ch));
	snprintf(ch.tier, sizeof(ch.tier), "%s", c->tier);
	snprintf(ch.set, sizeof(ch.set), "%s", c->set);
	if (scene_load(&s, path, err, sizeof(err)) < 0 || acc_apply(&s, &ch, err, sizeof(err)) < 0
	    || scene_validate(&s, err, sizeof(err)) < 0
	    || sim_tier_lookup(c->tier, &t, err, sizeof(err)) < 0) {
		snprintf(m->why, sizeof(m->why), "%s", err);
		return;
	}
	plan_make(&p, &s);
	while (b->nt < ACC_BATCH_MAX) {
		struct acc_meas o;
		long files = warm ? cache_files() : -1;
		double c0 = cpu_now(), w0 = fr_mono_s();

		if (plan_run(&s, &p, t, r, NULL, err, sizeof(err)) < 0) {
			snprintf(m->why, sizeof(m->why), "%s", err);
			m->ok = 0;
			return;
		}
		b->cpu[b->nt] = cpu_now() - c0;
		b->wall[b->nt] = fr_mono_s() - w0;
		/* a grain rung's first run may make its pack and close it, once
		 * per pack and machine (the pack cache, dem_cache.h): a run that
		 * stored a pack is not timed, and runs again, so the time is a
		 * run's as a rerun, a sweep or the rig sees it */
		if (warm) {
			warm = false;
			if (files >= 0 && cache_files() > files) {
				b->cold++;
				continue;
			}
		}
		spent += b->cpu[b->nt];
		memset(&o, 0, sizeof(o));
		o.stages = s.sched.n;
		for (int i = 0; i < s.sched.n; i++) {
			o.k[i] = r[i].obs.conductivity / UM2CM;
			o.front[i] = r[i].obs.front / s.length;
			o.embed[i] = r[i].obs.embed * 1e6;
		}
		if (b->nt == 0) {
			m->ok = 1;
			m->stages = o.stages;
			m->length = s.length;
			memcpy(m->k, o.k, sizeof(o.k));
			memcpy(m->front, o.front, sizeof(o.front));
			memcpy(m->embed, o.embed, sizeof(o.embed));
		} else if (!same_outputs(m, &o)) {
			snprintf(m->why, sizeof(m->why), "not repeatable: run %d of the same "
				 "settings in one process gave other outputs than the first",
				 b->nt + 1);
			m->ok = 0;
			return;
		}
		b->nt++;
		if (spent >= ACC_BATCH_CPU_S || b->cpu[0] > ACC_SLOW_S)
			break;
	}
}

static int
cmp_d(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;

	return (x > y) - (x < y);
}

double
acc_quantile(const double *v, size_t n, double q)
{
	double x, f;
	size_t i;

	if (n == 0)
		return NAN;
	x = q * (double)(n - 1);
	i = (size_t)floor(x);
	if (i >= n - 1)
		return v[n - 1];
	f = x - (double)i;
	return v[i] + f * (v[i + 1] - v[i]);
}

/* Read exactly n bytes (the child's record). */
static int
read_all(int fd, void *buf, size_t n)
{
	char *p = buf;

	while (n > 0) {
		ssize_t k = read(fd, p, n);

		if (k < 0 && errno == EINTR)
			continue;
		if (k <= 0)
			return FR_EIO;
		p += k;
		n -= (size_t)k;
	}
	return 0;
}

/* Write exactly n bytes (the child's record is larger than one write may
 * take at once). */
static int
write_all(int fd, const void *buf, size_t n)
{
	const char *p = buf;

	while (n > 0) {
		ssize_t k = write(fd, p, n);

		if (k < 0 && errno == EINTR)
			continue;
		if (k <= 0)
			return FR_EIO;
		p += k;
		n -= (size_t)k;
	}
	return 0;
}

int
acc_measure(const char *dir, const struct acc_case *c, int procs, struct acc_meas *m)
{
	int np = procs < 1 ? 1 : procs > 64 ? 64 : procs;
	size_t cap = (size_t)np * ACC_BATCH_MAX, nt = 0;
	double *cpu = malloc(cap * sizeof(double)), *wall = malloc(cap * sizeof(double));
	struct batch *one = malloc(sizeof(*one));
	int k, rc = 0;

	memset(m, 0, sizeof(*m));
	if (cpu == NULL || wall == NULL || one == NULL) {
		rc = FR_ENOMEM;
		goto out;
	}
	for (k = 0; k < np; k++) {
		struct rusage ru;
		int fd[2], st = 0;
		pid_t pid;

		if (pipe(fd) < 0) {
			rc = FR_EIO;
			goto out;
		}
		fflush(NULL);   /* the child must not write the parent's buffers again */
		pid = fork();
		if (pid < 0) {
			close(fd[0]);
			close(fd[1]);
			rc = FR_EIO;
			goto out;
		}
		if (pid == 0) {
			close(fd[0]);
			run_batch(dir, c, k == 0 && (strcmp(c->tier, "dem") == 0
						      || strcmp(c->tier, "cfd-dem") == 0), one);
			_exit(write_all(fd[1], one, sizeof(*one)) == 0 ? 0 : 1);
		}
		close(fd[1]);
		if (read_all(fd[0], one, sizeof(*one)) < 0) {
			memset(one, 0, sizeof(*one));
			snprintf(one->m.why, sizeof(one->m.why), "the run's process ended "
				 "without a result");
		}
		close(fd[0]);
		while (wait4(pid, &st, 0, &ru) < 0 && errno == EINTR)
			;
		if (WIFSIGNALED(st)) {
			snprintf(one->m.why, sizeof(one->m.why), "the run's process died of "
				 "signal %d", WTERMSIG(st));
			one->m.ok = 0;
		}
		if (one->m.ok && k > 0 && !same_outputs(m, &one->m)) {
			snprintf(one->m.why, sizeof(one->m.why), "not repeatable: process %d "
				 "gave other outputs than the first", k + 1);
			one->m.ok = 0;
		}
		if (!one->m.ok || one->nt < 1) {
			*m = one->m;
			m->ok = 0;
			m->repeats = (int)nt + one->nt;
			m->procs = k + 1;
			goto out;
		}
		if (k == 0)
			*m = one->m;
		for (int i = 0; i < one->nt && nt < cap; i++, nt++) {
			cpu[nt] = one->cpu[i];
			wall[nt] = one->wall[i];
		}
		if (ru.ru_maxrss > m->rss_kb)
			m->rss_kb = ru.ru_maxrss;
		/* a slow rung runs once: its median would cost minutes */
		if (k == 0 && one->cpu[0] > ACC_SLOW_S) {
			k++;
			break;
		}
	}
	qsort(cpu, nt, sizeof(double), cmp_d);
	qsort(wall, nt, sizeof(double), cmp_d);
	m->cpu_s = acc_quantile(cpu, nt, 0.5);
	m->cpu_q1 = acc_quantile(cpu, nt, 0.25);
	m->cpu_q3 = acc_quantile(cpu, nt, 0.75);
	m->wall_s = acc_quantile(wall, nt, 0.5);
	m->repeats = (int)nt;
	m->procs = k;
out:
	free(cpu);
	free(wall);
	free(one);
	return rc;
}

/* ---- rows ---- */

/* The worst relative error over the stages (percent); NaN when the
 * reference has none of the quantity anywhere and neither has the run. */
static double
stage_err(const double *x, const double *ref, int n, double floor_abs, bool rel)
{
	double e = 0;
	bool any = false;

	for (int i = 0; i < n; i++) {
		double d = fabs(x[i] - ref[i]);

		if (!(fabs(ref[i]) > floor_abs) && !(fabs(x[i]) > floor_abs))
			continue;
		any = true;
		if (rel)
			d /= fmax(fabs(ref[i]), floor_abs);
		e = fmax(e, 100 * d);
	}
	return any ? e : NAN;
}

/* x as the CSV prints it (6 digits), so that the marks made here are the
 * ones a reader of the CSV finds (two errors that differ in the 9th digit
 * are a tie there). */
static double
as_printed(double x)
{
	char b[32];

	if (!isfinite(x))
		return x;
	snprintf(b, sizeof(b), "%.6g", x);
	return strtod(b, NULL);
}

void
acc_rows(const struct acc_case *c, const struct acc_meas *m, size_t n, struct acc_row *rows)
{
	for (size_t i = 0; i < n; i++) {
		struct acc_row *r = &rows[i];
		const struct acc_meas *ref = NULL;
		size_t j;

		memset(r, 0, sizeof(*r));
		snprintf(r->scene, sizeof(r->scene), "%s", c[i].scene);
		snprintf(r->tier, sizeof(r->tier), "%s", c[i].tier);
		snprintf(r->knob, sizeof(r->knob), "%s", c[i].knob);
		snprintf(r->set, sizeof(r->set), "%s", c[i].set);
		r->value = c[i].value;
		r->ref_kind = c[i].ref ? ACC_REF_SELF : c[i].ref_kind;
		for (j = 0; j < n; j++)
			if (c[j].ref && strcmp(c[j].scene, c[i].scene) == 0)
				break;
		if (j < n) {
			snprintf(r->ref, sizeof(r->ref), "%s %s", c[j].tier, c[j].set);
			ref = &m[j];
		} else
			snprintf(r->ref, sizeof(r->ref), "none");
		r->ok = m[i].ok;
		if (m[i].ok)
			snprintf(r->status, sizeof(r->status), "ok");
		else {
			snprintf(r->status, sizeof(r->status), "refused: %s", m[i].why);
			for (char *p = r->status; *p; p++)
				if (*p == ',' || *p == '\n' || *p == '\r')
					*p = ';';
		}
		r->repeats = m[i].repeats;
		r->cpu_s = m[i].cpu_s;
		r->cpu_q1_s = m[i].cpu_q1;
		r->cpu_q3_s = m[i].cpu_q3;
		r->wall_s = m[i].wall_s;
		r->rss_kb = m[i].rss_kb;
		r->ms_stage = m[i].stages > 0 ? 1e3 * m[i].cpu_s / m[i].stages : NAN;
		for (int q = 0; q < ACC_NQ; q++)
			r->err[q] = NAN;
		r->k = r->front = r->embed = NAN;
		if (!m[i].ok)
			continue;
		r->k = m[i].k[m[i].stages - 1];
		r->front = m[i].front[m[i].stages - 1];
		r->embed = m[i].embed[m[i].stages - 1];
		if (ref == NULL || !ref->ok || ref->stages != m[i].stages)
			continue;
		r->err[ACC_K] = stage_err(m[i].k, ref->k, m[i].stages, 1e-30, true);
		/* the front in fractions of L: its error in percent of L */
		r->err[ACC_FRONT] = stage_err(m[i].front, ref->front, m[i].stages, 1e-9, false);
		/* below 1 nm there is no embedment to speak of (no stress) */
		r->err[ACC_EMBED] = stage_err(m[i].embed, ref->embed, m[i].stages, 1e-3, true);
		for (int q = 0; q < ACC_NQ; q++)
			r->err[q] = as_printed(r->err[q]);
		r->cpu_s = as_printed(r->cpu_s);
		r->cpu_q1_s = as_printed(r->cpu_q1_s);
		r->cpu_q3_s = as_printed(r->cpu_q3_s);
	}
	acc_pareto(rows, n);
}

void
acc_pareto(struct acc_row *rows, size_t n)
{
	for (size_t i = 0; i < n; i++)
		for (int q = 0; q < ACC_NQ; q++) {
			const struct acc_row *a = &rows[i];
			bool on = a->ok && a->ref_kind != ACC_REF_SELF && isfinite(a->err[q]);

			for (size_t j = 0; on && j < n; j++) {
				const struct acc_row *b = &rows[j];

				if (j == i || !b->ok || b->ref_kind == ACC_REF_SELF
				    || !isfinite(b->err[q]) || strcmp(a->scene, b->scene) != 0)
					continue;
				if (b->cpu_s <= a->cpu_s && b->err[q] <= a->err[q]
				    && (b->cpu_s < a->cpu_s || b->err[q] < a->err[q]))
					on = false;
			}
			rows[i].pareto[q] = on;
		}
}
