/* test_scene_sched.c -- the [schedule] and [stage N] reader of a scene
 * (scene_sched.c) on its own: stress lists and ranges in SI, [stage N]
 * over [schedule] in either order, a schedule built over the one a scene
 * already holds, scene_set on it, the refusals; and the shipped scenes'
 * schedules against the numbers their files state. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "err.h"
#include "scene.h"
#include "scene_sched.h"
#include "tc_assert.h"
#include "tc_scene.h"

#define MPA    1e6
#define ML_MIN (1e-6 / 60)
#define PSI    6894.757293168361   /* Pa, 1 lbf/in2 */

/* Feed (section, key, value) triples to a fresh raw record; the code of
 * the first one refused, or 0 after sched_finish over s. */
static int
take_all(struct scene *s, const char *const *kv, char *err, size_t errlen)
{
	struct sched_raw r;
	int rc;

	sched_raw_init(&r);
	for (int i = 0; kv[i] != NULL; i += 3)
		if ((rc = sched_take(&r, kv[i], kv[i + 1], kv[i + 2], err, errlen)) != 1)
			return rc;
	return sched_finish(s, &r, err, errlen);
}

static void
test_stress_lists(void **state)
{
	static const char *const up[] = { "schedule", "stress", "3 MPa to 27 MPa step 6 MPa", NULL };
	static const char *const down[] = { "schedule", "stress", "35 MPa to 5 MPa step 10 MPa", NULL };
	static const char *const list[] = { "schedule", "stress", "1000 psi, 2 MPa,500 kPa", NULL };
	struct scene s;
	char err[FR_ERRLEN] = "";

	(void)state;
	scene_defaults(&s);
	assert_int_equal(take_all(&s, up, err, sizeof err), 0);
	assert_int_equal(s.sched.n, 5);
	for (int i = 0; i < 5; i++)
		tc_rel(s.sched.st[i].stress, (3 + 6 * i) * MPA, 1e-12);
	assert_int_equal(take_all(&s, down, err, sizeof err), 0);
	assert_int_equal(s.sched.n, 4);
	for (int i = 0; i < 4; i++)
		tc_rel(s.sched.st[i].stress, (35 - 10 * i) * MPA, 1e-12);
	assert_int_equal(take_all(&s, list, err, sizeof err), 0);
	assert_int_equal(s.sched.n, 3);
	tc_rel(s.sched.st[0].stress, 1000 * PSI, 1e-12);
	tc_rel(s.sched.st[1].stress, 2 * MPA, 1e-15);
	tc_rel(s.sched.st[2].stress, 500e3, 1e-15);
}

/* [stage 2] first, then [schedule]: the stage's own values win over the
 * schedule's whatever the order; the other stages take the schedule's; a
 * stress list builds every stage from the scene's first one. */
static void
test_stage_over_schedule(void **state)
{
	static const char *const kv[] = {
		"stage 2", "hold", "90 s",
		"stage 2", "viscosity", "10 mPa.s",
		"schedule", "stress", "5 MPa, 10 MPa, 15 MPa",
		"schedule", "hold", "1.5 h",
		"schedule", "viscosity", "auto",
		"schedule", "injection", "2 min",
		"stage 3", "flow", "50 mL/min",
		NULL,
	};
	struct scene s;
	char err[FR_ERRLEN] = "";
	double flow0;

	(void)state;
	scene_defaults(&s);
	flow0 = s.sched.st[0].flow;
	assert_int_equal(take_all(&s, kv, err, sizeof err), 0);
	assert_int_equal(s.sched.n, 3);
	tc_rel(s.sched.st[0].hold, 5400, 1e-15);
	tc_rel(s.sched.st[1].hold, 90, 1e-15);
	tc_rel(s.sched.st[2].hold, 5400, 1e-15);
	for (int i = 0; i < 3; i++)
		tc_rel(s.sched.st[i].injection, 120, 1e-15);
	assert_int_equal(s.sched.st[0].visc_mode, 1);
	assert_int_equal(s.sched.st[1].visc_mode, 2);
	tc_rel(s.sched.st[1].viscosity, 0.010, 1e-15);
	tc_rel(s.sched.st[0].flow, flow0, 1e-15);
	tc_rel(s.sched.st[2].flow, 50 * ML_MIN, 1e-12);
}

/* Without a stress list the file edits the schedule the scene holds (a
 * base scene's): stage by stage, each keeping what the file leaves. */
static void
test_over_held_schedule(void **state)
{
	static const char *const kv[] = { "schedule", "fines", "4 %", "stage 5", "hold", "10 min", NULL };
	struct scene s;
	char err[FR_ERRLEN] = "";

	(void)state;
	tc_scene(&s, "etc/scenes/paper.ini", NULL, 1);
	assert_int_equal(take_all(&s, kv, err, sizeof err), 0);
	assert_int_equal(s.sched.n, 5);
	for (int i = 0; i < 5; i++) {
		tc_rel(s.sched.st[i].stress, (3 + 6 * i) * MPA, 1e-12);
		tc_rel(s.sched.st[i].fines, 0.04, 1e-15);
		tc_rel(s.sched.st[i].hold, i == 4 ? 600 : 3600, 1e-15);
	}
}

/* scene_set: every stage, one stage, a longer stress list (the new
 * stages copy the last), and the refusals. */
static void
test_set(void **state)
{
	struct scene s;
	char err[FR_ERRLEN] = "";

	(void)state;
	tc_scene(&s, "etc/scenes/paper.ini", NULL, 1);
	assert_int_equal(sched_set(&s, "stage 5", "flow", "100 mL/min", err, sizeof err), 0);
	assert_int_equal(sched_set(&s, "schedule", "stress", "3 MPa to 33 MPa step 6 MPa", err,
				   sizeof err), 0);
	assert_int_equal(s.sched.n, 6);
	tc_rel(s.sched.st[5].stress, 33 * MPA, 1e-12);
	tc_rel(s.sched.st[5].flow, 100 * ML_MIN, 1e-12);   /* a copy of stage 5 */
	tc_rel(s.sched.st[3].flow, 200 * ML_MIN, 1e-12);
	assert_int_equal(sched_set(&s, "schedule", "hold", "20 min", err, sizeof err), 0);
	for (int i = 0; i < 6; i++)
		tc_rel(s.sched.st[i].hold, 1200, 1e-15);
	assert_int_equal(sched_set(&s, "stage 7", "hold", "1 h", err, sizeof err), FR_ENOTFOUND);
	tc_has_all("stage 7", err, "[stage 7] hold: no such schedule key or stage", NULL);
	assert_int_equal(sched_set(&s, "schedule", "speed", "1", err, sizeof err), FR_ENOTFOUND);
	assert_int_equal(sched_set(&s, "schedule", "hold", "1 parsec", err, sizeof err), FR_EUNIT);
	tc_rel(s.sched.st[0].hold, 1200, 1e-15);
}

static void
expect_take(const char *section, const char *key, const char *value, int code, const char *msg)
{
	struct sched_raw r;
	char err[FR_ERRLEN] = "";
	int rc;

	sched_raw_init(&r);
	rc = sched_take(&r, section, key, value, err, sizeof err);
	if (rc != code)
		fail_msg("[%s] %s = %s: code %d, want %d (%s)", section, key, value, rc, code, err);
	tc_has_all(value, err, msg, NULL);
}

static void
test_refusals(void **state)
{
	static const char *const beyond[] = {
		"schedule", "stress", "3 MPa, 9 MPa", "stage 3", "hold", "1 h", NULL,
	};
	struct scene s;
	char err[FR_ERRLEN] = "";

	(void)state;
	expect_take("schedule", "stress", "3 MPa to 27 MPa", FR_EPARSE, "a range needs a step");
	expect_take("schedule", "stress", "0 MPa to 35 MPa step 1 MPa", FR_ERANGE,
		    "the step must be > 0 and give at most 32 stages");
	expect_take("schedule", "stress", "0 MPa to 35 MPa step 0 MPa", FR_ERANGE,
		    "the step must be > 0");
	expect_take("schedule", "stress", "3 mL", FR_EUNIT, "");
	expect_take("stage 0", "hold", "1 h", FR_ERANGE, "a stage number must be 1..32");
	expect_take("stage 33", "hold", "1 h", FR_ERANGE, "a stage number must be 1..32");
	expect_take("stages", "hold", "1 h", FR_ENOTFOUND, "unknown section [stages]");
	expect_take("schedule", "duration", "1 h", FR_ENOTFOUND, "unknown key 'duration'");
	expect_take("stage 2", "hold", "soon", FR_EPARSE, "");
	/* A [stage N] past the schedule's stages is refused at the end. */
	scene_defaults(&s);
	snprintf(s.path, sizeof s.path, "x.ini");
	assert_int_equal(take_all(&s, beyond, err, sizeof err), FR_ERANGE);
	tc_has_all("beyond", err, "x.ini: [stage 3]: the schedule has 2 stages", NULL);
}

/* The shipped scenes: each stage what the file says, in SI. */
static void
test_shipped(void **state)
{
	struct scene s;

	(void)state;
	/* v5-viscosity.ini: stress = 15 MPa, 15 MPa; hold = 1 h; viscosity =
	 * 10 mPa.s; [stage 1] flow = 0; [stage 2] hold = 2 min, flow = 200 mL/min. */
	tc_scene(&s, "etc/scenes/v5-viscosity.ini", NULL, 1);
	assert_int_equal(s.sched.n, 2);
	tc_rel(s.sched.st[0].stress, 15 * MPA, 1e-15);
	tc_rel(s.sched.st[1].stress, 15 * MPA, 1e-15);
	tc_rel(s.sched.st[0].hold, 3600, 1e-15);
	tc_rel(s.sched.st[1].hold, 120, 1e-15);
	assert_true(s.sched.st[0].flow == 0);
	tc_rel(s.sched.st[1].flow, 200 * ML_MIN, 1e-12);
	assert_int_equal(s.sched.st[1].visc_mode, 2);
	tc_rel(s.sched.st[1].viscosity, 0.010, 1e-15);
	/* v1-fines.ini: paper.ini's five stages, with fines = 10 % over an
	 * injection of 30 s in each. */
	tc_scene(&s, "etc/scenes/v1-fines.ini", NULL, 1);
	assert_int_equal(s.sched.n, 5);
	for (int i = 0; i < 5; i++) {
		tc_rel(s.sched.st[i].stress, (3 + 6 * i) * MPA, 1e-12);
		tc_rel(s.sched.st[i].hold, 3600, 1e-15);
		tc_rel(s.sched.st[i].fines, 0.10, 1e-15);
		tc_rel(s.sched.st[i].injection, 30, 1e-15);
		tc_rel(s.sched.st[i].temp, 299.15, 1e-12);
	}
	/* v4-filtration.ini: one stage at 15 MPa, 1 h, 1 % over 2.15 s. */
	tc_scene(&s, "etc/scenes/v4-filtration.ini", NULL, 1);
	assert_int_equal(s.sched.n, 1);
	tc_rel(s.sched.st[0].hold, 3600, 1e-15);
	tc_rel(s.sched.st[0].fines, 0.01, 1e-15);
	tc_rel(s.sched.st[0].injection, 2.15, 1e-15);
	/* v2-embedment.ini: 0 to 35 MPa by 5 (8 stages), 30 min each, no flow. */
	tc_scene(&s, "etc/scenes/v2-embedment.ini", NULL, 1);
	assert_int_equal(s.sched.n, 8);
	for (int i = 0; i < 8; i++) {
		tc_rel(s.sched.st[i].stress + MPA, (5 * i + 1) * MPA, 1e-12);
		tc_rel(s.sched.st[i].hold, 1800, 1e-15);
		assert_true(s.sched.st[i].flow == 0);
	}
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_stress_lists),
		cmocka_unit_test(test_stage_over_schedule),
		cmocka_unit_test(test_over_held_schedule),
		cmocka_unit_test(test_set),
		cmocka_unit_test(test_refusals),
		cmocka_unit_test(test_shipped),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
