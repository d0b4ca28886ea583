/* test_stress.c -- numerical stress tests (sim/physics/stress.h): seeded
 * random scenes at and past the extremes run on the analytic, continuum
 * and dem tiers; every run passes its checks or is refused with a reason,
 * none fails.  Every failure found is kept as a case seed in
 * tests/stress/regressions.txt and rerun here.  Also: the refusals added
 * for the stress tests, the reason parser, and the case loop's seam (any
 * split of 0..N-1 gives the serial records). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>
#include "stress.h"
#include "plan.h"
#include "scene.h"
#include "tier.h"
#include "err.h"
#include "cell.h"
#include "analytic.h"
#include "tc_assert.h"
#include "dem_cell.h"

#define ML_MIN (1e-6 / 60.0)

/* The suite's case counts, in one place: FRACRIG_STRESS_CASES (set by
 * tests/stress/meson.build) as "tier=N,tier=N"; a tier it does not name
 * runs `dflt`. */
static long
cases(const char *tier, long dflt)
{
	const char *e = getenv("FRACRIG_STRESS_CASES"), *p;
	size_t k = strlen(tier);

	for (p = e; p != NULL && *p; p = strchr(p, ',') ? strchr(p, ',') + 1 : NULL)
		if (strncmp(p, tier, k) == 0 && p[k] == '=')
			return strtol(p + k + 1, NULL, 10);
	return dflt;
}

/* n cases of a run seeded `seed` on tier; the tally to stdout; fails the
 * test if any failed.  *passed and *refused, if not NULL, get the counts;
 * *keep, if not NULL, the records (the caller frees them). */
static void
many_keep(const char *tier, uint64_t seed, long n, long *passed, long *refused,
	  struct stress_record **keep)
{
	const struct sim_tier_ops *t = sim_tier_find(tier);
	struct stress_record *r = calloc((size_t)n, sizeof(*r));
	long failed, np = 0, nr = 0;

	assert_non_null(t);
	assert_non_null(r);
	stress_range(seed, t, 0, n, r);
	printf("seed %llu\n", (unsigned long long)seed);
	failed = stress_tally(stdout, r, n, false);
	for (long i = 0; i < n; i++) {
		np += r[i].outcome == STRESS_PASSED || r[i].outcome == STRESS_RECOVERED;
		nr += r[i].outcome == STRESS_REFUSED;
		assert_true(r[i].outcome != STRESS_REFUSED || r[i].reason[0] != '\0');
	}
	if (keep != NULL)
		*keep = r;
	else
		free(r);
	if (failed > 0)
		fail_msg("%s: %ld of %ld stress cases failed (their seeds above)", tier,
			 failed, n);
	if (passed != NULL)
		*passed = np;
	if (refused != NULL)
		*refused = nr;
}

static void
many(const char *tier, uint64_t seed, long n, long *passed, long *refused)
{
	many_keep(tier, seed, n, passed, refused, NULL);
}

/* A few hundred on each fast tier; the generator's ranges make about a
 * sixth of them physically meaningful, so both outcomes are exercised (at
 * least one in 12 each).  A quarter of them in the quick setting
 * (the counts come from tests/stress/meson.build): the same seeded run's first cases. */
static void
analytic_many(void **state)
{
	long np, nr, n = cases("analytic", 600);

	(void)state;
	many("analytic", 14, n, &np, &nr);
	assert_true(np >= n / 12 && nr >= n / 12);
}

/* The continuum, and the adaptive step's count: a case is recovered
 * exactly when it passed after a retry, and none retries at a cfl of 1
 * or less (its sub-steps are stable by construction).  Past 1 a case
 * need not retry: the sub-step may be cut below the cfl's by capture or
 * erosion, or no fines move. */
static void
continuum_many(void **state)
{
	long n = cases("continuum", 300), np, nr, rec = 0, retried = 0;
	struct stress_record *r = NULL;

	(void)state;
	many_keep("continuum", 15, n, &np, &nr, &r);
	assert_true(np >= n / 12 && nr >= n / 12);
	for (long i = 0; i < n; i++) {
		rec += r[i].outcome == STRESS_RECOVERED;
		retried += r[i].retries > 0 && r[i].outcome != STRESS_REFUSED;
		if (r[i].d.cfl <= 1 && r[i].retries != 0)
			fail_msg("case %ld retried at cfl %g", i, r[i].d.cfl);
		if (r[i].outcome == STRESS_RECOVERED && !(r[i].retries > 0))
			fail_msg("case %ld recovered with no retry", i);
	}
	printf("continuum: %ld recovered, %ld ran with a retry\n", rec, retried);
	assert_int_equal(rec, retried);
	assert_true(n < 100 || rec >= 1);
	free(r);
}

/* The adaptive step on one scene: the paper's fines stage at cfl 1.5,
 * half again the stable step, is recovered (one retry: the step halved
 * to 0.75 is stable, and the run keeps it) and gives the run asked at
 * 0.75 to 1e-12 relative in conductivity, front, dp and every fines mass
 * (the same sub-steps from the first call that moved fines); at cfl 2
 * (the most a scene may ask) also one retry; past 2 the scene is
 * refused naming the cfl. */
static void
continuum_recovers_a_long_step(void **state)
{
	const struct sim_tier_ops *t = sim_tier_find("continuum");
	struct plan_stage a[SCENE_MAX_STAGES], b[SCENE_MAX_STAGES];
	struct scene s;
	struct plan p;
	char err[FR_ERRLEN];
	int n;

	(void)state;
	scene_defaults(&s);
	n = s.sched.n = 2;
	s.sched.st[0].fines = 1e-4;     /* 0.01 % fines for the first minute */
	s.sched.st[0].injection = 60;
	s.cfl = 1.5;
	plan_make(&p, &s);
	if (plan_run(&s, &p, t, a, NULL, err, sizeof(err)) != 0)
		fail_msg("cfl 1.5: %s", err);
	assert_true(a[n - 1].tally.retries == 1);
	if (strstr(a[n - 1].tally.retry, "Courant number 1.5") == NULL
	    || strstr(a[n - 1].tally.retry, "retried at half the step") == NULL)
		fail_msg("the retry says '%s'", a[n - 1].tally.retry);
	s.cfl = 0.75;
	plan_make(&p, &s);
	assert_int_equal(plan_run(&s, &p, t, b, NULL, err, sizeof(err)), 0);
	assert_true(b[n - 1].tally.retries == 0);
	for (int i = 0; i < n; i++) {
		const struct cell_obs *x = &a[i].obs, *y = &b[i].obs;

		tc_rel(x->conductivity, y->conductivity, 1e-12);
		tc_rel(x->dp, y->dp, 1e-12);
		tc_rel(x->m_in, y->m_in, 1e-12);
		tc_rel(x->m_ret, y->m_ret, 1e-12);
		tc_rel(x->m_out, y->m_out, 1e-12);
		tc_rel(x->m_deposit, y->m_deposit, 1e-12);
		assert_true(fabs(x->m_susp - y->m_susp) <= 1e-12 * x->m_in);
		assert_true(fabs(x->front - y->front) <= 1e-12 * s.length);
	}
	assert_true(b[n - 1].obs.m_ret > 0);
	s.cfl = 2;
	plan_make(&p, &s);
	assert_int_equal(plan_run(&s, &p, t, a, NULL, err, sizeof(err)), 0);
	assert_true(a[n - 1].tally.retries == 1);
	s.cfl = 2.01;
	assert_true(scene_validate(&s, err, sizeof(err)) < 0);
	if (strstr(err, "[numerics] cfl = 2.01") == NULL || strstr(err, "(0, 2]") == NULL)
		fail_msg("'%s'", err);
}

/* The dem tier: a small RVE costs seconds per case at the small grain
 * sizes (d50 < 500 um packs hold thousands of grains across w0), so the
 * suite runs the first cases of a seeded run that get past validation
 * with d50 >= 500 um (3, or 1 in the quick setting); `fracsim stress
 * --tier dem` runs them all. */
static void
dem_few(void **state)
{
	const struct sim_tier_ops *t = sim_tier_find("dem");
	struct stress_record r;
	struct scene s;
	char err[FR_ERRLEN];
	int ran = 0, want = (int)cases("dem", 3);

	(void)state;
	assert_non_null(t);
	for (uint64_t i = 0; i < 200 && ran < want; i++) {
		uint64_t seed = stress_case_seed(16, i);
		struct stress_draws d;

		stress_draw(seed, &s, &d);
		if (d.d50 < 500e-6 || scene_validate(&s, err, sizeof(err)) < 0)
			continue;
		stress_run(seed, t, &r);
		r.index = (long)i;
		stress_print(stdout, &r);
		if (r.outcome == STRESS_FAILED)
			fail_msg("dem stress case %llu (seed 0x%016llx) failed: %s",
				 (unsigned long long)i, (unsigned long long)seed, r.detail);
		ran++;
	}
	assert_int_equal(ran, want);
}

/* The cfd-dem tier on the generator's scenes made cheap (stress_fit: an
 * RVE of 5-8 d50, holds of 20 s at most, injections of 2 s): the first
 * cases of a seeded run that get past validation with grains of 700 um
 * or more (a few hundred grains); `fracsim stress --tier cfd-dem` runs
 * them all.  Each passes with its parcel books exact and its fields
 * finite, or is refused with a reason. */
static void
cfddem_few(void **state)
{
	const struct sim_tier_ops *t = sim_tier_find("cfd-dem");
	struct stress_record r;
	struct scene s;
	char err[FR_ERRLEN];
	int ran = 0, want = (int)cases("cfd-dem", 2), books = 0;

	(void)state;
	assert_non_null(t);
	for (uint64_t i = 0; i < 400 && ran < want; i++) {
		uint64_t seed = stress_case_seed(17, i);
		struct stress_draws d;

		stress_draw(seed, &s, &d);
		stress_fit(seed, t, &s, &d);
		if (d.d50 < 700e-6 || scene_validate(&s, err, sizeof(err)) < 0)
			continue;
		stress_run(seed, t, &r);
		r.index = (long)i;
		stress_print(stdout, &r);
		if (r.outcome == STRESS_FAILED)
			fail_msg("cfd-dem stress case %llu (seed 0x%016llx) failed: %s",
				 (unsigned long long)i, (unsigned long long)seed, r.detail);
		assert_true(r.d.rve >= STRESS_CFDDEM_RVE_LO && r.d.rve <= STRESS_CFDDEM_RVE_HI);
		if (r.outcome != STRESS_REFUSED) {
			/* the grid and the parcels were looked at */
			assert_true(r.fields > 0);
			books += r.parcels > 0;
		}
		ran++;
	}
	assert_int_equal(ran, want);
	printf("cfd-dem: %d of %d with parcels, their books exact\n", books, ran);
}

/* The dem settle's adaptive step (dem_cell.h): a platen asked to run at
 * an inertial number of 1.6e-3, past the quasi-static 1e-3, is stopped
 * within the first window of its first stage (the frictionless close at
 * 0.2 MPa, inside dem_cell_new), the stage replayed from its start at
 * half the speed (0.8e-3), and the run passes; its widths and dents are
 * those of a run asked at 0.8e-3 from the start within 0.5 % and 10 %
 * (the replay rebuilds the neighbour list at once, so the two differ by
 * the chaotic growth of round-off; on the paper's RVE 5e-4 and 9e-4
 * agree to 0.1 % and 1.5 %, dem_cell.h).  The count: one retry, and the
 * slower platen kept for the stages after it (no retry there). */
static void
dem_replays_a_fast_platen(void **state)
{
	struct dem_cell_spec sp;
	struct dem_stage_result a[2], b[2];
	static const double st[2] = { 5e6, 9e6 };
	char err[FR_ERRLEN];
	struct dem_cell *c;

	(void)state;
	dem_cell_paper(&sp);
	sp.width = 2.4e-3;
	sp.rve_diameters = 5;
	sp.cache_dir = "";
	sp.close_stress = 0.2e6;
	sp.inertial_max = 1.6e-3;
	c = dem_cell_new(&sp, err, sizeof(err));
	if (c == NULL)
		fail_msg("%s", err);
	for (int i = 0; i < 2; i++)
		if (dem_cell_stage(c, st[i], &a[i], err, sizeof(err)) != 0)
			fail_msg("stage %d: %s", i + 1, err);
	printf("retried: %s\n", c->retry);
	assert_int_equal(a[0].retries, 0);
	assert_int_equal(a[1].retries, 0);
	assert_true(c->retries == 1 && c->speed_scale == 0.5);
	assert_non_null(strstr(c->retry, "inertial number"));
	assert_non_null(strstr(c->retry, "half the platen speed"));
	assert_true(a[0].inertial <= 1e-3 && a[1].inertial <= 1e-3);
	dem_cell_free(c);
	sp.inertial_max = 0.8e-3;
	c = dem_cell_new(&sp, err, sizeof(err));
	if (c == NULL)
		fail_msg("%s", err);
	for (int i = 0; i < 2; i++) {
		if (dem_cell_stage(c, st[i], &b[i], err, sizeof(err)) != 0)
			fail_msg("stage %d: %s", i + 1, err);
		assert_int_equal(b[i].retries, 0);
		printf("stage %d: width %.6g / %.6g mm, dents %.4g %.4g / %.4g %.4g um\n", i + 1,
		       a[i].width * 1e3, b[i].width * 1e3, a[i].emb[0].mean * 1e6,
		       a[i].emb[1].mean * 1e6, b[i].emb[0].mean * 1e6, b[i].emb[1].mean * 1e6);
		tc_rel(a[i].width, b[i].width, 5e-3);
		for (int f = 0; f < 2; f++)
			assert_true(fabs(a[i].emb[f].mean - b[i].emb[f].mean)
				    <= 0.1 * fmax(b[i].emb[f].mean, 1e-9));
	}
	assert_true(c->retries == 0);
	dem_cell_free(c);
}

/* Every seed that once failed: `tier 0xSEED [slow] [physics] # what it
 * found`.  A slow one (seconds of dem) runs only with
 * FRACRIG_STRESS_SLOW=1.  A physics one must pass or be refused for a
 * state of the rig ("out of range: ..."), not as "unstable: ...": its bug
 * made a physical limit look like a numerical blow-up. */
static void
regressions(void **state)
{
	FILE *f = fopen("tests/stress/regressions.txt", "r");
	char line[2048], tier[32], flag[2][16];
	unsigned long long seed;
	int n = 0, skipped = 0;
	const char *slow = getenv("FRACRIG_STRESS_SLOW");

	(void)state;
	assert_non_null(f);
	while (fgets(line, sizeof(line), f) != NULL) {
		struct stress_record r;
		const struct sim_tier_ops *t;
		int k;

		if (line[0] == '#' || line[0] == '\n')
			continue;
		int is_slow = 0, physics = 0;

		flag[0][0] = flag[1][0] = '\0';
		k = sscanf(line, "%31s %llx %15s %15s", tier, &seed, flag[0], flag[1]);
		if (k < 2)
			fail_msg("regressions.txt: '%s': expected TIER 0xSEED [slow] [physics] # why",
				 line);
		for (int q = 0; q < 2; q++) {
			is_slow |= strcmp(flag[q], "slow") == 0;
			physics |= strcmp(flag[q], "physics") == 0;
		}
		if (is_slow && !(slow != NULL && strcmp(slow, "1") == 0)) {
			skipped++;
			continue;
		}
		t = sim_tier_find(tier);
		if (t == NULL)
			fail_msg("regressions.txt: no tier '%s'", tier);
		stress_run((uint64_t)seed, t, &r);
		stress_print(stdout, &r);
		if (r.outcome == STRESS_FAILED)
			fail_msg("regression %s 0x%016llx failed again: %s", tier, seed, r.detail);
		if (physics && r.outcome == STRESS_REFUSED && strncmp(r.reason, "out of range: ", 14) != 0)
			fail_msg("regression %s 0x%016llx refused as '%s', expected passed or a state "
				 "of the rig (out of range: ...): %s", tier, seed, r.reason, r.detail);
		n++;
	}
	fclose(f);
	printf("%d regression cases rerun, %d slow ones skipped\n", n, skipped);
	assert_true(n >= 1);
}

/* Case i's seed is a function of (S, i) alone, and the records of any
 * split of 0..N-1 are those of the serial loop: a later layer may hand
 * the cases to several processes and gather them in index order. */
static void
case_loop_splits(void **state)
{
	const struct sim_tier_ops *t = sim_tier_find("analytic");
	struct stress_record a[40], b[40];

	(void)state;
	assert_true(stress_case_seed(3, 7) == stress_case_seed(3, 7));
	assert_true(stress_case_seed(3, 7) != stress_case_seed(3, 8));
	assert_true(stress_case_seed(3, 7) != stress_case_seed(4, 7));
	stress_range(3, t, 0, 40, a);
	stress_range(3, t, 0, 13, b);
	stress_range(3, t, 13, 29, b + 13);
	stress_range(3, t, 29, 40, b + 29);
	for (int i = 0; i < 40; i++) {
		assert_int_equal(a[i].index, i);
		assert_memory_equal(&a[i], &b[i], sizeof(a[i]));
	}
}

static void
reasons(void **state)
{
	char k[128];

	(void)state;
	assert_true(stress_reason("[stage 2] flow = 1500 mL/min: must be in [0, 1000 "
				  "mL/min] (the pump)", k, sizeof(k)));
	assert_string_equal(k, "out of range: [stage N] flow");
	assert_true(stress_reason("x.ini:3: [numerics] cfl = 1.2: must be in (0, 1]", k,
				  sizeof(k)));
	assert_string_equal(k, "out of range: [numerics] cfl");
	assert_true(stress_reason("scene: stage 1: the model refused the load (value out "
				  "of range): unstable: the energy balance rose from 2.1e-06 "
				  "J to 8.2e-06 J", k, sizeof(k)));
	assert_string_equal(k, "unstable: the energy balance rose from");
	/* a negative value's sign is not part of the key */
	assert_true(stress_reason("unstable: the energy balance rose from -3.41e-06 J to "
				  "-3.2e-06 J", k, sizeof(k)));
	assert_string_equal(k, "unstable: the energy balance rose from");
	assert_true(stress_reason("out of range: dp = 45.2 MPa at stage 2: ...", k,
				  sizeof(k)));
	assert_string_equal(k, "out of range: dp");
	/* a refusal that names nothing is a failure, not a reason */
	assert_false(stress_reason("scene: stage 1: the model refused the load "
				   "(invalid argument)", k, sizeof(k)));
	assert_false(stress_reason("", k, sizeof(k)));
}

/* The viscous scene: 200 mPa.s at 1000 mL/min through the paper's pack,
 * about 4.6 MPa across it at 5 MPa. */
static void
viscous(struct scene *s, double stress)
{
	scene_defaults(s);
	s->visc_auto = 0;
	s->viscosity = 0.2;
	s->sched.n = 1;
	s->sched.st[0].stress = stress;
	s->sched.st[0].flow = 1000 * ML_MIN;
	s->sched.st[0].hold = 60;
	s->sched.st[0].fines = 0;
	s->sched.st[0].injection = 0;
	s->sched.st[0].visc_mode = 0;
	assert_int_equal(scene_validate(s, NULL, 0), 0);
}

/* New refusal: the inlet pore pressure (back pressure + dp) above the
 * closure stress is refused on every tier, naming dp, its value and the
 * limit; the same flow under a closure above it runs. */
static void
refuses_dp_above_closure(void **state)
{
	static const char *const tiers[] = { "analytic", "continuum" };
	struct scene s;
	struct plan p;
	struct plan_stage out[SCENE_MAX_STAGES];
	double prof[64];
	char err[FR_ERRLEN];

	(void)state;
	for (size_t i = 0; i < 2; i++) {
		const struct sim_tier_ops *t = sim_tier_find(tiers[i]);

		viscous(&s, 3e6);
		plan_make(&p, &s);
		err[0] = '\0';
		assert_int_equal(plan_run(&s, &p, t, out, prof, err, sizeof(err)), FR_ERANGE);
		if (strstr(err, "out of range: dp = ") == NULL || strstr(err, "stage 1") == NULL
		    || strstr(err, "closure stress 3 MPa") == NULL)
			fail_msg("%s: %s", tiers[i], err);
		viscous(&s, 20e6);
		plan_make(&p, &s);
		if (plan_run(&s, &p, t, out, prof, err, sizeof(err)) != 0)
			fail_msg("%s at 20 MPa: %s", tiers[i], err);
		assert_true(out[0].obs.dp > 3e6 && out[0].obs.dp + s.sched.st[0].p_out < 20e6);
	}
}

/* New refusal: a load past the jack's that crushes the pack to zero
 * width (scene_validate checks the scene at the jack's 70 MPa; a tier
 * driven directly, as the rig does, may be handed more) is refused on
 * both fast tiers, naming the width, and the state is left as it was:
 * before, the continuum went on with a negative width (u < 0, dp < 0). */
static void
refuses_crushed_pack(void **state)
{
	static const char *const tiers[] = { "analytic", "continuum" };
	struct scene s;

	(void)state;
	scene_defaults(&s);
	for (size_t i = 0; i < 2; i++) {
		struct sim_tier *t = NULL;
		struct cell_load ok = { 20e6, 101325, 200 * ML_MIN, 299, 0 };
		struct cell_load crush = { 5e9, 101325, 200 * ML_MIN, 299, 0 };
		struct cell_obs a, b;
		char err[FR_ERRLEN];

		assert_int_equal(sim_tier_new(&t, sim_tier_find(tiers[i]), &s, err,
					      sizeof(err)), 0);
		assert_int_equal(sim_tier_step(t, &ok, 60), 0);
		sim_tier_observe(t, &a);
		assert_string_equal(sim_tier_why(t), "");
		assert_int_equal(sim_tier_step(t, &crush, 60), FR_ERANGE);
		if (strstr(sim_tier_why(t), "out of range: width = ") == NULL
		    || strstr(sim_tier_why(t), "crushed to zero width") == NULL)
			fail_msg("%s: '%s'", tiers[i], sim_tier_why(t));
		sim_tier_observe(t, &b);
		assert_true(b.width > 0 && isfinite(b.dp) && b.dp > 0);
		assert_memory_equal(&a, &b, sizeof(a));
		sim_tier_free(t);
	}
}

/* New reason: a step the continuum's explicit transport would need more
 * than 1e9 sub-steps for was refused as a bare "invalid argument"; it now
 * names dt, the sub-steps and the limit (the code stays FR_EINVAL). */
static void
names_too_long_a_step(void **state)
{
	struct scene s;
	struct cell *c = NULL;
	struct cell_load ld = { 15e6, 101325, 200 * ML_MIN, 299.15, 1.0 };
	char k[128];

	(void)state;
	scene_defaults(&s);
	assert_int_equal(cell_new(&c, &s, NULL, 0), 0);
	assert_int_equal(cell_step(c, &ld, 1e9), FR_EINVAL);
	if (strstr(cell_why(c), "out of range: dt = 1e+09 s") == NULL
	    || strstr(cell_why(c), "sub-steps") == NULL)
		fail_msg("'%s'", cell_why(c));
	assert_true(stress_reason(cell_why(c), k, sizeof(k)));
	assert_string_equal(k, "out of range: dt");
	ld.c_in = 0;
	assert_int_equal(cell_step(c, &ld, 1.0), 0);
	assert_string_equal(cell_why(c), "");
	cell_free(c);
}

/* A fake tier whose step fails with a reason: plan_run's message carries
 * the tier's why (the dem tier's "unstable: ..." was lost before, and a
 * refusal that names nothing counts as failed). */
static int f_create(void **m, const struct scene *s, char *e, size_t n)
{
	(void)s; (void)e; (void)n;
	*m = NULL;
	return 0;
}
static int f_step(void *m, const struct cell_load *l, double dt)
{
	(void)m; (void)l; (void)dt;
	return FR_ERANGE;
}
static void f_observe(const void *m, struct cell_obs *o)
{
	(void)m;
	memset(o, 0, sizeof(*o));
}
static void f_free(void *m)
{
	(void)m;
}
static const char *f_why(const void *m)
{
	(void)m;
	return "unstable: the energy balance rose from 1 J to 2 J";
}

static void
tier_why_reaches_the_message(void **state)
{
	const struct sim_tier_ops fake = { .version = 1, .name = "fake", .summary = "",
		.create = f_create, .step = f_step, .observe = f_observe, .free = f_free,
		.why = f_why };
	struct scene s;
	struct plan p;
	struct plan_stage out[SCENE_MAX_STAGES];
	double prof[64];
	char err[FR_ERRLEN], k[128];

	(void)state;
	scene_defaults(&s);
	plan_make(&p, &s);
	assert_int_equal(plan_run(&s, &p, &fake, out, prof, err, sizeof(err)), FR_ERANGE);
	if (strstr(err, "unstable: the energy balance rose from 1 J") == NULL)
		fail_msg("the tier's reason is not in '%s'", err);
	assert_true(stress_reason(err, k, sizeof(k)));
	assert_string_equal(k, "unstable: the energy balance rose from");
}

/* A stage whose back pressure alone is above its closure (a draw of 0 MPa
 * with the rig's 1 atm) lifts the pistons at any dp: plan_run refuses it
 * as "out of range: dp" before it makes the tier.  Before, the tier was
 * made and the stage run first: on the dem tier, dem 0x540d6c3702d41b8c
 * (1.5 mm grains, 0 MPa) settled its pack for 32 CPU-s to be refused. */
static int creates;
static int c_create(void **m, const struct scene *s, char *e, size_t n)
{
	creates++;
	return f_create(m, s, e, n);
}

static void
lift_refused_before_the_tier(void **state)
{
	const struct sim_tier_ops fake = { .version = 1, .name = "fake", .summary = "",
		.create = c_create, .step = f_step, .observe = f_observe, .free = f_free,
		.why = f_why };
	struct scene s;
	struct plan p;
	struct plan_stage out[SCENE_MAX_STAGES];
	double prof[64];
	char err[FR_ERRLEN], k[128];

	(void)state;
	scene_defaults(&s);
	s.sched.n = 2;
	s.sched.st[1] = s.sched.st[0];
	s.sched.st[1].stress = 0;       /* the jack's floor, back pressure 1 atm */
	assert_int_equal(scene_validate(&s, err, sizeof(err)), 0);
	plan_make(&p, &s);
	creates = 0;
	assert_int_equal(plan_run(&s, &p, &fake, out, prof, err, sizeof(err)), FR_ERANGE);
	if (strstr(err, "out of range: dp = 0 MPa or more at stage 2") == NULL
	    || strstr(err, "back pressure 0.1013 MPa alone is above the closure stress 0 MPa")
	    == NULL)
		fail_msg("'%s'", err);
	assert_int_equal(creates, 0);
	assert_true(stress_reason(err, k, sizeof(k)));
	assert_string_equal(k, "out of range: dp");
	/* no flow, no lift: the stage is made and run (the fake then fails) */
	s.sched.st[1].flow = 0;
	plan_make(&p, &s);
	assert_int_equal(plan_run(&s, &p, &fake, out, prof, err, sizeof(err)), FR_ERANGE);
	assert_int_equal(creates, 1);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(reasons),
		cmocka_unit_test(case_loop_splits),
		cmocka_unit_test(refuses_dp_above_closure),
		cmocka_unit_test(tier_why_reaches_the_message),
		cmocka_unit_test(lift_refused_before_the_tier),
		cmocka_unit_test(refuses_crushed_pack),
		cmocka_unit_test(names_too_long_a_step),
		cmocka_unit_test(regressions),
		cmocka_unit_test(analytic_many),
		cmocka_unit_test(continuum_recovers_a_long_step),
		cmocka_unit_test(continuum_many),
		cmocka_unit_test(dem_few),
		cmocka_unit_test(dem_replays_a_fast_platen),
		cmocka_unit_test(cfddem_few),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
