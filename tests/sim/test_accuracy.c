/* test_accuracy.c -- the accuracy table (accuracy.h) and fidelity = auto:
 * a small table read back; the choice follows it (the cheapest rung under
 * the tolerance, reference rows and refused rows not evidence, a missing
 * quantity never meets it, leave-one-out); a tolerance no rung meets names
 * the best; the Pareto marks; the errors of acc_rows against the
 * reference; and the scene keys, whose bad values are file:line:key
 * errors. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <cmocka.h>
#include "accuracy.h"
#include "scene.h"
#include "err.h"
#include "tc.h"

#define HDR "scene,tier,knob,value,settings,reference_kind,reference,repeats,cpu_s," \
	"cpu_ms_per_stage,wall_s,peak_rss_kb,conductivity_um2cm,front_frac,embedment_um," \
	"err_conductivity_pct,err_front_pct,err_embedment_pct,pareto_conductivity," \
	"pareto_front,pareto_embedment,cpu_q1_s,cpu_q3_s,status\n"

/* Two scenes; the continuum at 10/40/160 cells, the analytic tier at 20
 * (fast, but 3 % off on scene b), a dem rung without a front, a refused
 * rung that would be cheapest, a rung measured on one of its tier's
 * scenes only, and the references (0 error, cheapest of all): the last
 * three are never chosen. */
static const char table[] = HDR
	"a,analytic,reference,nan,numerics.cells=2560,self,x,1,1e-6,1e-6,1e-6,1,1,1,1,0,0,0,0,0,0,0,0,ok\n"
	"a,continuum,cells,10,numerics.cells=10,exact,x,1,1e-4,0.1,1e-4,1,1,1,1,0.4,6.5,0,1,1,1,0,0,ok\n"
	"a,continuum,cells,40,numerics.cells=40,exact,x,1,4e-4,0.4,4e-4,1,1,1,1,0.1,1.8,0,1,1,0,0,0,ok\n"
	"a,continuum,cells,160,numerics.cells=160,exact,x,1,3e-3,3,3e-3,1,1,1,1,0.02,0.5,0,1,1,0,0,0,ok\n"
	"a,analytic,cells,20,numerics.cells=20,exact,x,1,5e-5,0.05,5e-5,1,1,1,1,0,0.04,0,1,1,1,0,0,ok\n"
	"a,continuum,cfl,1,numerics.cfl=1,exact,x,1,1e-5,0.01,1e-5,1,1,1,1,,,,0,0,0,0,0,refused: no\n"
	"b,continuum,cells,10,numerics.cells=10,converged,x,1,1e-4,0.1,1e-4,1,1,1,1,0.5,8.0,0,1,1,1,0,0,ok\n"
	"b,continuum,cells,40,numerics.cells=40,converged,x,1,4e-4,0.5,4e-4,1,1,1,1,0.12,1.9,0,1,1,0,0,0,ok\n"
	"b,continuum,cells,160,numerics.cells=160,converged,x,1,3e-3,4,3e-3,1,1,1,1,0.03,0.6,0,1,1,0,0,0,ok\n"
	"b,analytic,cells,20,numerics.cells=20,converged,x,1,5e-5,0.05,5e-5,1,1,1,1,3,0.1,0,1,1,1,0,0,ok\n"
	"c,dem,rve,8,grains.rve=8,converged,x,1,1,500,1,1,1,,4,1.0,,0.5,1,0,1,0,0,ok\n"
	/* the cheapest and closest of all, but on one of its tier's two scenes */
	"b,continuum,cfl,0.5,numerics.cfl=0.5,converged,x,1,1e-6,1e-3,1e-6,1,1,1,1,0,0,0,1,1,1,0,0,ok\n";

static void
load(struct acc_table *t)
{
	char err[FR_ERRLEN] = "";

	if (acc_table_parse("small.csv", table, strlen(table), t, err, sizeof(err)) != 0)
		fail_msg("%s", err);
	assert_int_equal(t->n, 12);
}

static void
test_choice_follows_table(void **state)
{
	struct acc_table t;
	struct acc_choice ch;
	char err[FR_ERRLEN] = "";

	(void)state;
	load(&t);
	/* 2 %: the analytic rung is 3 % off on b (conductivity), so the cheapest
	 * that meets it everywhere is the continuum at 40 cells (1.9 % front) */
	assert_int_equal(acc_choose(&t, 2.0, ACC_ALL, NULL, &ch, err, sizeof(err)), 0);
	assert_string_equal(ch.tier, "continuum");
	assert_string_equal(ch.set, "numerics.cells=40");
	assert_true(fabs(ch.est[ACC_FRONT] - 1.9) < 1e-12);
	assert_true(fabs(ch.est[ACC_K] - 0.12) < 1e-12);
	assert_true(fabs(ch.ms_stage - 0.5) < 1e-12);       /* the worst of the scenes */
	assert_int_equal(ch.scenes, 2);
	/* 1 %: 160 cells */
	assert_int_equal(acc_choose(&t, 1.0, ACC_ALL, NULL, &ch, err, sizeof(err)), 0);
	assert_string_equal(ch.set, "numerics.cells=160");
	/* for the front alone at 2 %, the analytic rung (0.1 % on b) is cheapest */
	assert_int_equal(acc_choose(&t, 2.0, 1u << ACC_FRONT, NULL, &ch, err, sizeof(err)), 0);
	assert_string_equal(ch.tier, "analytic");
	/* leaving b out, the analytic rung meets 2 % on everything */
	assert_int_equal(acc_choose(&t, 2.0, ACC_ALL, "b", &ch, err, sizeof(err)), 0);
	assert_string_equal(ch.tier, "analytic");
	assert_string_equal(ch.set, "numerics.cells=20");
	/* embedment alone at 2 %: the dem rung has no front but meets it; the
	 * analytic rung is still cheaper */
	assert_int_equal(acc_choose(&t, 2.0, 1u << ACC_EMBED, NULL, &ch, err, sizeof(err)), 0);
	assert_string_equal(ch.tier, "analytic");
	/* the dem rung, with no front, cannot meet a front tolerance even at
	 * 100 %; leaving a out, the one-scene rung counts (b is then all of
	 * the continuum's scenes) and is the cheapest */
	assert_int_equal(acc_choose(&t, 100.0, ACC_ALL, "a", &ch, err, sizeof(err)), 0);
	assert_string_equal(ch.tier, "continuum");
	assert_string_equal(ch.set, "numerics.cfl=0.5");
	acc_table_free(&t);
}

static void
test_no_rung_meets(void **state)
{
	struct acc_table t, e;
	struct acc_choice ch;
	char err[FR_ERRLEN] = "";

	(void)state;
	load(&t);
	assert_int_equal(acc_choose(&t, 0.01, ACC_ALL, NULL, &ch, err, sizeof(err)), FR_ERANGE);
	/* one line naming the table, the tolerance and the best rung */
	assert_null(strchr(err, '\n'));
	assert_non_null(strstr(err, "small.csv"));
	assert_non_null(strstr(err, "0.01 %"));
	assert_non_null(strstr(err, "the best: continuum numerics.cells=160 at 0.6 %"));
	assert_int_equal(acc_table_parse("empty.csv", HDR, strlen(HDR), &e, err, sizeof(err)), 0);
	assert_int_equal(acc_choose(&e, 2.0, ACC_ALL, NULL, &ch, err, sizeof(err)), FR_ENOTFOUND);
	assert_non_null(strstr(err, "empty"));
	acc_table_free(&e);
	acc_table_free(&t);
}

static void
test_parse_errors(void **state)
{
	struct acc_table t;
	char err[FR_ERRLEN] = "", bad[2048];

	(void)state;
	snprintf(bad, sizeof(bad), "%s%s", HDR,
		 "a,continuum,cells,ten,numerics.cells=10,exact,x,1,1,1,1,1,1,1,1,1,1,1,0,0,0,0,0,ok\n");
	assert_int_equal(acc_table_parse("t.csv", bad, strlen(bad), &t, err, sizeof(err)),
			 FR_EPARSE);
	assert_non_null(strstr(err, "t.csv:2: column value = 'ten'"));
	snprintf(bad, sizeof(bad), "%s%s", HDR, "a,continuum\n");
	assert_int_equal(acc_table_parse("t.csv", bad, strlen(bad), &t, err, sizeof(err)),
			 FR_EPARSE);
	assert_non_null(strstr(err, "t.csv:2: 2 columns"));
	snprintf(bad, sizeof(bad), "scene,tire%s", strchr(HDR, ',') + 5);
	assert_int_equal(acc_table_parse("t.csv", bad, strlen(bad), &t, err, sizeof(err)),
			 FR_EPARSE);
	assert_non_null(strstr(err, "t.csv:1: column 2 is 'tire'"));
}

static void
test_quantities(void **state)
{
	unsigned m;
	char err[FR_ERRLEN] = "", buf[64];

	(void)state;
	assert_int_equal(acc_q_parse("conductivity, Front", &m, err, sizeof(err)), 0);
	assert_int_equal(m, (1u << ACC_K) | (1u << ACC_FRONT));
	acc_q_list(m, buf, sizeof(buf));
	assert_string_equal(buf, "conductivity, front");
	assert_int_equal(acc_q_parse("conductivity, speed", &m, err, sizeof(err)), FR_EPARSE);
	assert_non_null(strstr(err, "'speed' is not a quantity"));
	assert_int_equal(acc_q_parse(" ", &m, err, sizeof(err)), FR_EPARSE);
}

/* acc_rows: the errors are the worst over the stages, against the scene's
 * reference case; the front in percent of L; the Pareto marks. */
static void
test_rows_and_pareto(void **state)
{
	struct acc_case c[4];
	struct acc_meas m[4];
	struct acc_row r[4];

	(void)state;
	memset(c, 0, sizeof(c));
	memset(m, 0, sizeof(m));
	for (int i = 0; i < 4; i++) {
		snprintf(c[i].scene, sizeof(c[i].scene), "s");
		snprintf(c[i].tier, sizeof(c[i].tier), "continuum");
		c[i].ref_kind = ACC_REF_EXACT;
		m[i].ok = 1;
		m[i].stages = 2;
		m[i].length = 0.1;
		for (int k = 0; k < 2; k++) {
			m[i].k[k] = 100;
			m[i].front[k] = 0.5;
			m[i].embed[k] = 10;
		}
	}
	c[0].ref = true;
	m[0].cpu_s = 1;
	/* 1: slow and close; 2: fast and far; 3: slower and farther than 1 */
	m[1].cpu_s = 0.01, m[1].k[1] = 101, m[1].front[0] = 0.51;
	m[2].cpu_s = 0.001, m[2].k[0] = 95, m[2].front[1] = 0.55;
	m[3].cpu_s = 0.02, m[3].k[1] = 102, m[3].front[1] = 0.6;
	acc_rows(c, m, 4, r);
	assert_int_equal(r[0].ref_kind, ACC_REF_SELF);
	assert_true(fabs(r[1].err[ACC_K] - 1.0) < 1e-9);
	assert_true(fabs(r[2].err[ACC_K] - 5.0) < 1e-9);
	assert_true(fabs(r[1].err[ACC_FRONT] - 1.0) < 1e-9);  /* 0.01 of L */
	assert_true(fabs(r[2].err[ACC_FRONT] - 5.0) < 1e-9);
	assert_true(r[1].err[ACC_EMBED] == 0);
	assert_true(r[1].pareto[ACC_K] && r[2].pareto[ACC_K] && !r[3].pareto[ACC_K]);
	assert_false(r[0].pareto[ACC_K]);
	/* equal embedment error: the faster one beats the slower ones */
	assert_true(r[2].pareto[ACC_EMBED] && !r[1].pareto[ACC_EMBED]);
	/* the CSV reads back with the same marks */
	{
		char *buf = NULL;
		size_t len = 0;
		FILE *f = open_memstream(&buf, &len);
		struct acc_table t;
		char err[FR_ERRLEN] = "";

		assert_non_null(f);
		assert_int_equal(acc_csv_write(f, r, 4), 0);
		fclose(f);
		if (acc_table_parse("mem", buf, len, &t, err, sizeof(err)) != 0)
			fail_msg("%s", err);
		assert_int_equal(t.n, 4);
		for (size_t i = 0; i < 4; i++)
			for (int q = 0; q < ACC_NQ; q++)
				assert_int_equal(t.row[i].pareto[q], r[i].pareto[q]);
		assert_true(fabs(t.row[2].err[ACC_FRONT] - 5.0) < 1e-6);
		acc_table_free(&t);
		free(buf);
	}
}

/* A scene file's bad auto keys: one line, file:line, the key, the value. */
static void
expect_bad(const char *numerics, const char *key, const char *want)
{
	char path[600], text[1200], err[FR_ERRLEN] = "", base[600], at[64];
	struct scene s;

	tc_src("etc/scenes/paper.ini", base, sizeof(base));
	snprintf(text, sizeof(text), "[scene]\nbase = %s\n\n[numerics]\n%s\n", base, numerics);
	assert_int_equal(tc_tmpfile(path, sizeof(path), "acc", text), 0);
	assert_true(scene_load(&s, path, err, sizeof(err)) < 0);
	unlink(path);
	snprintf(at, sizeof(at), ":5: [numerics] %s = ", key);
	if (strstr(err, path) == NULL || strstr(err, at) == NULL || strstr(err, want) == NULL
	    || strchr(err, '\n') != NULL)
		fail_msg("expected '%s' ... '%s' ... '%s' in: %s", path, at, want, err);
}

static void
test_scene_keys(void **state)
{
	(void)state;
	expect_bad("tolerance = 200 %", "tolerance", "(0, 100 %]");
	expect_bad("tolerance = -1 %", "tolerance", "(0, 100 %]");
	expect_bad("tolerance = 2 MPa", "tolerance", "");
	expect_bad("tolerance = 2 %\nfidelity = continuum", "tolerance",
		   "is for fidelity = auto (this scene asks for continuum)");
	expect_bad("accuracy_for = speed\ntolerance = 2 %", "accuracy_for",
		   "'speed' is not a quantity");
	expect_bad("accuracy_for = front", "accuracy_for", "needs [numerics] tolerance");
}

/* [grains] seed: a whole number, 0 the tier's own */
static void
test_seed_key(void **state)
{
	char path[600], text[1200], err[FR_ERRLEN] = "", base[600];
	struct scene s;

	(void)state;
	tc_src("etc/scenes/paper.ini", base, sizeof(base));
	snprintf(text, sizeof(text), "[scene]\nbase = %s\n\n[grains]\nseed = 2.5\n", base);
	assert_int_equal(tc_tmpfile(path, sizeof(path), "acc", text), 0);
	assert_true(scene_load(&s, path, err, sizeof(err)) < 0);
	unlink(path);
	if (strstr(err, ":5: [grains] seed = 2.5") == NULL || strstr(err, "whole number") == NULL
	    || strchr(err, '\n') != NULL)
		fail_msg("%s", err);
	snprintf(text, sizeof(text), "[scene]\nbase = %s\n\n[grains]\nseed = 7\n", base);
	assert_int_equal(tc_tmpfile(path, sizeof(path), "acc", text), 0);
	if (scene_load(&s, path, err, sizeof(err)) != 0)
		fail_msg("%s", err);
	unlink(path);
	assert_true(s.grains_seed == 7);
	/* the bench's two other ladder keys: [fines] seed (the parcels'
	 * stream) and [grains] points (the point-in-cell count), each a whole
	 * number, refused otherwise in one line naming the key */
	static const struct { const char *sec, *key, *bad, *want; } k[] = {
		{ "fines", "seed", "-1", "whole number" },
		{ "grains", "points", "2.5", "points per grain" },
		{ "grains", "points", "-3", "points per grain" },
	};
	for (size_t i = 0; i < sizeof(k) / sizeof(k[0]); i++) {
		char at[96];

		snprintf(text, sizeof(text), "[scene]\nbase = %s\n\n[%s]\n%s = %s\n", base, k[i].sec,
			 k[i].key, k[i].bad);
		assert_int_equal(tc_tmpfile(path, sizeof(path), "acc", text), 0);
		assert_true(scene_load(&s, path, err, sizeof(err)) < 0);
		unlink(path);
		snprintf(at, sizeof(at), ":5: [%s] %s = %s", k[i].sec, k[i].key, k[i].bad);
		if (strstr(err, at) == NULL || strstr(err, k[i].want) == NULL
		    || strchr(err, '\n') != NULL)
			fail_msg("%s", err);
	}
	snprintf(text, sizeof(text), "[scene]\nbase = %s\n\n[fines]\nseed = 9\n\n[grains]\n"
		 "points = 64\n", base);
	assert_int_equal(tc_tmpfile(path, sizeof(path), "acc", text), 0);
	if (scene_load(&s, path, err, sizeof(err)) != 0)
		fail_msg("%s", err);
	unlink(path);
	assert_true(s.fines_seed == 9 && s.grains_points == 64);
	/* the defaults: the tier's own stream, the exact overlap */
	tc_src("etc/scenes/paper.ini", path, sizeof(path));
	if (scene_load(&s, path, err, sizeof(err)) != 0)
		fail_msg("%s", err);
	assert_true(s.fines_seed == 0 && s.grains_points == 0);
}

/* With the table compiled in: a reachable tolerance chooses a rung whose
 * estimate is below it, says so in auto_note and sets the scene's tier and
 * cells; an unreachable one is one line naming the best rung. */
static void
test_scene_auto_builtin(void **state)
{
	const struct acc_table *t = acc_table_builtin();
	char path[600], text[1200], err[FR_ERRLEN] = "", base[600];
	struct scene s;
	struct acc_choice ch;

	(void)state;
	assert_non_null(strstr(t->source, "accuracy.csv"));
	tc_src("etc/scenes/paper.ini", base, sizeof(base));
	snprintf(text, sizeof(text), "[scene]\nbase = %s\n\n[numerics]\nfidelity = auto\n"
		 "tolerance = 0.000001 %%\n", base);
	assert_int_equal(tc_tmpfile(path, sizeof(path), "acc", text), 0);
	assert_true(scene_load(&s, path, err, sizeof(err)) < 0);
	unlink(path);
	assert_non_null(strstr(err, ":6: [numerics] tolerance = "));
	assert_true(strstr(err, "the best: ") != NULL || strstr(err, "is empty") != NULL);
	if (acc_choose(t, 2.0, ACC_ALL, NULL, &ch, err, sizeof(err)) < 0) {
		print_message("# the compiled table has no rung under 2 %%: %s\n", err);
		return;
	}
	snprintf(text, sizeof(text), "[scene]\nbase = %s\n\n[numerics]\nfidelity = auto\n"
		 "tolerance = 2 %%\n", base);
	assert_int_equal(tc_tmpfile(path, sizeof(path), "acc", text), 0);
	if (scene_load(&s, path, err, sizeof(err)) != 0)
		fail_msg("%s", err);
	unlink(path);
	assert_string_equal(scene_fidelity_name(s.fidelity), ch.tier);
	assert_non_null(strstr(s.auto_note, ch.set));
	assert_non_null(strstr(s.auto_note, "tolerance 2 % for conductivity, front, embedment"));
	assert_non_null(strstr(s.auto_note, "from tests/bench/results/accuracy.csv"));
	if (strstr(ch.set, "numerics.cells=") != NULL)
		assert_int_equal(s.cells, atoi(strstr(ch.set, "numerics.cells=") + 15));
	for (int q = 0; q < ACC_NQ; q++)
		assert_true(ch.est[q] < 2.0);
	/* validated again after the choice, as any caller would */
	assert_int_equal(scene_validate(&s, err, sizeof(err)), 0);
	/* a sweep's new tolerance: the choice is made again */
	assert_int_equal(scene_set(&s, "numerics", "tolerance", "50 %", err, sizeof(err)), 0);
	assert_int_equal(scene_fidelity_name(s.fidelity)[0] != '\0', 1);
	assert_int_equal(s.auto_note[0], '\0');
	if (scene_resolve_auto(&s, err, sizeof(err)) != 0)
		fail_msg("%s", err);
	assert_non_null(strstr(s.auto_note, "tolerance 50 %"));
	assert_int_equal(acc_choose(t, 50.0, ACC_ALL, NULL, &ch, err, sizeof(err)), 0);
	assert_string_equal(scene_fidelity_name(s.fidelity), ch.tier);
}

/* Auto over the grain tiers: the packs of one RVE size (rows that differ
 * in grains.seed only) are one candidate, judged by its worst pack; a
 * partial row (one knob's share of the error) is never a candidate,
 * however cheap and close. */
static const char grain_table[] = HDR
	"g,cfd-dem,reference,nan,grains.rve=16,self,x,1,9,9e3,9,1,1,,1,0,,0,0,0,0,9,9,ok\n"
	"g,cfd-dem,rve,6,grains.rve=6;grains.seed=101,converged,x,1,1,1e3,1,1,1,,1,5,,4,0,0,0,1,1,ok\n"
	"g,cfd-dem,rve,6,grains.rve=6;grains.seed=102,converged,x,1,1.2,1.2e3,1,1,1,,1,1,,1,0,0,0,1,1,ok\n"
	"g,cfd-dem,rve,12,grains.rve=12;grains.seed=101,converged,x,1,3,3e3,1,1,1,,1,1.5,,1,0,0,0,3,3,ok\n"
	"g,cfd-dem,rve,12,grains.rve=12;grains.seed=102,converged,x,1,3.2,3.2e3,1,1,1,,1,0.5,,0.2,0,0,0,3,3,ok\n"
	"g,dem,rve,6,grains.rve=6;grains.seed=101,converged,x,1,0.3,300,1,1,1,,1,3,,6,0,0,0,1,1,ok\n"
	"g,dem,rve,6,grains.rve=6;grains.seed=102,converged,x,1,0.3,300,1,1,1,,1,2,,1,0,0,0,1,1,ok\n"
	"p,cfd-dem,reference,nan,grains.rve=8;fines.parcels=16000,self,x,1,5,5e3,1,1,1,1,1,0,0,0,0,0,0,1,1,ok\n"
	"p,cfd-dem,parcels,250,grains.rve=8;fines.parcels=250,partial,x,1,0.5,500,1,1,1,1,1,0.001,0.001,0,0,0,0,1,1,ok\n"
	"s,dem,step,0.2,grains.rve=8;grains.step=0.2,partial,x,1,0.1,100,1,1,1,,1,0.1,,0.1,0,0,0,1,1,ok\n";

static void
test_choice_over_grains(void **state)
{
	struct acc_table t;
	struct acc_choice ch;
	char err[FR_ERRLEN] = "";
	unsigned ke = (1u << ACC_K) | (1u << ACC_EMBED);

	(void)state;
	if (acc_table_parse("grains.csv", grain_table, strlen(grain_table), &t, err,
			    sizeof(err)) != 0)
		fail_msg("%s", err);
	assert_int_equal(t.row[8].ref_kind, ACC_REF_PARTIAL);
	/* 2 %: the RVE of 6 misses on its first pack (5 %), dem's on its
	 * embedment (6 %); the RVE of 12 meets it on both packs */
	assert_int_equal(acc_choose(&t, 2.0, ke, NULL, &ch, err, sizeof(err)), 0);
	assert_string_equal(ch.tier, "cfd-dem");
	assert_string_equal(ch.set, "grains.rve=12");
	assert_true(fabs(ch.est[ACC_K] - 1.5) < 1e-12 && fabs(ch.est[ACC_EMBED] - 1.0) < 1e-12);
	assert_true(fabs(ch.ms_stage - 3.2e3) < 1e-9);      /* the dearer pack */
	assert_int_equal(ch.scenes, 1);
	/* 10 %: the dem RVE of 6, the cheapest evidence */
	assert_int_equal(acc_choose(&t, 10.0, ke, NULL, &ch, err, sizeof(err)), 0);
	assert_string_equal(ch.tier, "dem");
	assert_string_equal(ch.set, "grains.rve=6");
	/* a front is measured only on the partial parcel rows: no candidate */
	assert_int_equal(acc_choose(&t, 50.0, ACC_ALL, NULL, &ch, err, sizeof(err)), FR_ERANGE);
	/* 0.1 %: nothing; the best named is a whole rung, not the partial one */
	assert_int_equal(acc_choose(&t, 0.1, ke, NULL, &ch, err, sizeof(err)), FR_ERANGE);
	assert_non_null(strstr(err, "the best: cfd-dem grains.rve=12 at 1.5 %"));
	acc_table_free(&t);
}

/* The observed order: a clean power law gives its exponent and R2 1; a
 * ladder that is not one gives R2 well below 1; points without an error
 * are left out. */
static void
test_order_fit(void **state)
{
	double h[5] = { 1.0 / 6, 1.0 / 9, 1.0 / 12, 1.0 / 16, 0 }, e[5], p, r2;

	(void)state;
	for (int i = 0; i < 4; i++)
		e[i] = 3.0 * pow(h[i], 1.5);
	e[4] = 7;       /* h = 0: not a point */
	assert_int_equal(acc_order_fit(h, e, 5, &p, &r2), 4);
	assert_true(fabs(p - 1.5) < 1e-12);
	assert_true(fabs(r2 - 1.0) < 1e-12);
	/* a zigzag about a slope of 1: the slope survives, the fit says so */
	for (int i = 0; i < 4; i++)
		e[i] = h[i] * (i % 2 ? 0.5 : 2.0);
	assert_int_equal(acc_order_fit(h, e, 4, &p, &r2), 4);
	assert_true(r2 < 0.9);
	/* flat: order 0, explained exactly */
	for (int i = 0; i < 4; i++)
		e[i] = 2;
	acc_order_fit(h, e, 4, &p, &r2);
	assert_true(fabs(p) < 1e-12 && r2 == 1.0);
	/* one point: no order */
	assert_int_equal(acc_order_fit(h, e, 1, &p, &r2), 1);
	assert_true(isnan(p) && isnan(r2));
}

static void
test_quantile(void **state)
{
	const double v[5] = { 1, 2, 3, 4, 100 };

	(void)state;
	assert_true(acc_quantile(v, 5, 0.5) == 3);
	assert_true(acc_quantile(v, 5, 0.25) == 2);
	assert_true(acc_quantile(v, 5, 0.75) == 4);
	assert_true(acc_quantile(v, 4, 0.5) == 2.5);
	assert_true(acc_quantile(v, 1, 0.75) == 1);
	assert_true(isnan(acc_quantile(v, 0, 0.5)));
}

/* The ladders: every cfd-dem and dem RVE size runs on the same eight
 * seeds, none of them the reference's pack (the tier's own seed), so only
 * the size changes from one size to the next; the reference of each scene
 * comes first. */
static void
test_ladder_seeds(void **state)
{
	static struct acc_case c[ACC_MAX_CASES];
	size_t n = acc_ladder(false, c, ACC_MAX_CASES), nq;
	int per[2][3] = { { 0 } };

	(void)state;
	assert_true(n < ACC_MAX_CASES);         /* nothing cut off */
	for (size_t i = 0; i < n; i++) {
		const struct acc_case *r = &c[i];
		int t = strcmp(r->tier, "dem") == 0 ? 0 : strcmp(r->tier, "cfd-dem") == 0 ? 1 : -1;
		int v = r->value == 6 ? 0 : r->value == 9 ? 1 : r->value == 12 ? 2 : -1;

		if (i == 0 || strcmp(r->scene, c[i - 1].scene) != 0)
			assert_true(r->ref);
		if (strcmp(r->scene, "acc-grains.ini") != 0 || r->ref)
			continue;
		assert_string_equal(r->knob, "rve");
		assert_true(t >= 0 && v >= 0);
		/* the k-th pack of a size is seed 101 + k at every size */
		char want[64];

		snprintf(want, sizeof(want), "grains.rve=%g;grains.seed=%d", r->value,
			 101 + per[t][v]);
		assert_string_equal(r->set, want);
		per[t][v]++;
	}
	for (int t = 0; t < 2; t++)
		for (int v = 0; v < 3; v++)
			assert_int_equal(per[t][v], 8);
	/* the parcel counts (a factor 4 apart) each on the same sixteen parcel
	 * streams (fines.seed 101..116, the pack held), against one run of
	 * 64000; the point counts on the one pack, against the exact overlap
	 * (points 0); the grid, filtered at 2 d50, each rung finer than the
	 * last, against 0.9 d50 */
	int parcels = 0, points = 0, grids = 0;
	double last_grid = INFINITY;

	for (size_t i = 0; i < n; i++) {
		const struct acc_case *r = &c[i];
		char want[96];

		if (strcmp(r->scene, "acc-parcels.ini") == 0 && r->ref)
			assert_string_equal(r->set, "grains.rve=8;fines.parcels=64000");
		else if (strcmp(r->scene, "acc-parcels.ini") == 0) {
			snprintf(want, sizeof(want), "grains.rve=8;fines.parcels=%g;fines.seed=%d",
				 r->value, 101 + parcels % 16);
			assert_string_equal(r->set, want);
			assert_true(parcels % 16 != 0 || parcels == 0 || r->value == 4 * c[i - 1].value);
			parcels++;
		} else if (strcmp(r->scene, "acc-grid.ini") == 0) {
			if (r->ref) {
				assert_string_equal(r->set, "grains.rve=12;grains.smooth=2;grains.grid=0.9");
				continue;
			}
			snprintf(want, sizeof(want), "grains.rve=12;grains.smooth=2;grains.grid=%g",
				 r->value);
			assert_string_equal(r->set, want);
			assert_true(r->value < last_grid && r->value > 0.9);
			last_grid = r->value;
			grids++;
		} else if (strcmp(r->scene, "acc-points.ini") == 0) {
			if (r->ref) {
				assert_string_equal(r->set, "grains.rve=12;grains.points=0");
				assert_int_equal(r->ref_kind, ACC_REF_PARTIAL);
				continue;
			}
			snprintf(want, sizeof(want), "grains.rve=12;grains.points=%g", r->value);
			assert_string_equal(r->set, want);
			assert_string_equal(r->tier, "cfd-dem");
			points++;
		}
	}
	assert_int_equal(parcels, 3 * 16);
	assert_int_equal(points, 5);
	assert_int_equal(grids, 4);
	nq = acc_ladder(true, c, ACC_MAX_CASES);
	for (size_t i = 0; i < nq; i++)
		assert_null(strstr(c[i].set, "grains."));
}

/* A real rung measured: several runs in each process, the quartiles
 * bracket the median, and the outputs are the run's (the time itself is
 * not asserted). */
static void
test_measure_runs(void **state)
{
	struct acc_case c;
	struct acc_meas m;
	char dir[600];

	(void)state;
	tc_src("etc/scenes", dir, sizeof(dir));
	memset(&c, 0, sizeof(c));
	snprintf(c.scene, sizeof(c.scene), "acc-herzig.ini");
	snprintf(c.tier, sizeof(c.tier), "continuum");
	snprintf(c.set, sizeof(c.set), "numerics.cells=10;numerics.cfl=0.9");
	assert_int_equal(acc_measure(dir, &c, 2, &m), 0);
	if (!m.ok)
		fail_msg("%s", m.why);
	assert_int_equal(m.procs, 2);
	assert_true(m.repeats >= 2 && m.repeats <= 2 * ACC_BATCH_MAX);
	assert_true(m.cpu_q1 <= m.cpu_s && m.cpu_s <= m.cpu_q3 && m.cpu_q1 > 0);
	assert_true(m.stages >= 1 && m.k[m.stages - 1] > 0);
	/* a scene that does not load: refused with the reason, no time */
	snprintf(c.scene, sizeof(c.scene), "no-such-scene.ini");
	assert_int_equal(acc_measure(dir, &c, 2, &m), 0);
	assert_false(m.ok);
	assert_non_null(strstr(m.why, "no-such-scene.ini"));
}

/* The goals judged on given rows: auto's choice (leave one out) within
 * 2 % and under a tenth of the reference passes goal 2, and one over a
 * tenth misses it; an RVE ladder of two packs per size whose single packs
 * zigzag but whose RMS falls passes goal 3. */
static void
row(struct acc_row *r, const char *scene, const char *tier, const char *knob, double v,
    const char *set, int kind, double cpu, double ek, double ef, double ee)
{
	memset(r, 0, sizeof(*r));
	snprintf(r->scene, sizeof(r->scene), "%s", scene);
	snprintf(r->tier, sizeof(r->tier), "%s", tier);
	snprintf(r->knob, sizeof(r->knob), "%s", knob);
	snprintf(r->set, sizeof(r->set), "%s", set);
	snprintf(r->ref, sizeof(r->ref), "ref");
	snprintf(r->status, sizeof(r->status), "ok");
	r->value = v;
	r->ref_kind = kind;
	r->ok = 1;
	r->repeats = 9;
	r->cpu_s = r->cpu_q1_s = r->cpu_q3_s = cpu;
	r->ms_stage = 1e3 * cpu;
	r->err[ACC_K] = ek;
	r->err[ACC_FRONT] = ef;
	r->err[ACC_EMBED] = ee;
}

static unsigned
goals_of(struct acc_row *r, size_t n, bool grains, char **text)
{
	size_t len = 0;
	FILE *f = open_memstream(text, &len);
	unsigned g;

	assert_non_null(f);
	g = acc_goals(f, r, n, grains);
	fclose(f);
	return g;
}

static void
test_goals_on_rows(void **state)
{
	struct acc_row r[20];
	size_t n = 0;
	char *text = NULL;
	unsigned g;

	(void)state;
	for (int s = 0; s < 2; s++) {
		const char *sc = s ? "b" : "a";

		row(&r[n++], sc, "analytic", "reference", NAN, "c=2560", ACC_REF_SELF, 1e-3, 0, 0, 0);
		row(&r[n++], sc, "continuum", "cells", 10, "c=10", ACC_REF_EXACT, 2e-5, 0.4, 6, 0);
		row(&r[n++], sc, "continuum", "cells", 80, "c=80", ACC_REF_EXACT, 9e-5, 0.1, 0.9, 0);
	}
	/* goal 2 chooses c=80 (c=10 misses 2 % on the front): 0.09 of the cost */
	g = goals_of(r, n, false, &text);
	assert_true(g & 1u);
	assert_true(g & 2u);
	assert_false(g & 4u);   /* no grain rows: not run */
	assert_non_null(strstr(text, "chose continuum c=80"));
	free(text);
	/* on b the reference is now only 8 times dearer: a miss */
	r[3].cpu_s = r[3].cpu_q1_s = r[3].cpu_q3_s = 7.2e-4;
	g = goals_of(r, n, false, &text);
	assert_false(g & 2u);
	assert_non_null(strstr(text, "goal 2: MISS"));
	free(text);
	/* an RVE ladder: 6, 9, 12 d50 on two packs each; the single packs
	 * zigzag (4, 1 | 3, 2 | 1.5, 1), the RMS falls (2.92, 2.55, 1.27) */
	n = 6;
	row(&r[n++], "g", "cfd-dem", "reference", NAN, "rve=16", ACC_REF_SELF, 10, 0, NAN, 0);
	row(&r[n++], "g", "cfd-dem", "rve", 6, "rve=6;s=1", ACC_REF_CONVERGED, 1, 4, NAN, 4);
	row(&r[n++], "g", "cfd-dem", "rve", 6, "rve=6;s=2", ACC_REF_CONVERGED, 1, 1, NAN, 1);
	row(&r[n++], "g", "cfd-dem", "rve", 9, "rve=9;s=1", ACC_REF_CONVERGED, 2, 3, NAN, 3);
	row(&r[n++], "g", "cfd-dem", "rve", 9, "rve=9;s=2", ACC_REF_CONVERGED, 2, 2, NAN, 2);
	row(&r[n++], "g", "cfd-dem", "rve", 12, "rve=12;s=1", ACC_REF_CONVERGED, 3, 1.5, NAN, 1.5);
	row(&r[n++], "g", "cfd-dem", "rve", 12, "rve=12;s=2", ACC_REF_CONVERGED, 3, 1, NAN, 1);
	g = goals_of(r, n, true, &text);
	assert_true(g & 4u);
	assert_non_null(strstr(text, "6: 2.92 % (1..4, 2 packs)"));
	assert_non_null(strstr(text, "observed order"));
	assert_non_null(strstr(text, "goal 3: PASS (monotone: g rve; not monotone: none)"));
	free(text);
	/* a second cfd-dem ladder that rises (a points ladder, embedment not
	 * judged there): goal 3 misses and names which ladder */
	size_t n1 = n;

	row(&r[n++], "p.ini", "cfd-dem", "reference", NAN, "pt=0", ACC_REF_SELF, 3, 0, NAN, 0);
	row(&r[n++], "p.ini", "cfd-dem", "points", 8, "pt=8", ACC_REF_PARTIAL, 3, 1, NAN, 0);
	row(&r[n++], "p.ini", "cfd-dem", "points", 64, "pt=64", ACC_REF_PARTIAL, 3, 2, NAN, 0);
	g = goals_of(r, n, true, &text);
	assert_false(g & 4u);
	if (strstr(text, "goal 3: MISS (monotone: g rve; not monotone: p points)") == NULL)
		fail_msg("%s", text);
	free(text);
	/* falling: both monotone, the points ladder's order printed */
	r[n - 1].err[ACC_K] = 0.125;
	g = goals_of(r, n, true, &text);
	assert_true(g & 4u);
	assert_non_null(strstr(text, "observed order 1.00 (R2 1.00 over 2 of 2 rungs)"));
	free(text);
	n = n1;
	/* the size-12 packs far off: the RMS rises, not monotone */
	r[n - 1].err[ACC_K] = 5;
	g = goals_of(r, n, true, &text);
	assert_false(g & 4u);
	assert_non_null(strstr(text, "not monotone"));
	free(text);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_choice_follows_table),
		cmocka_unit_test(test_no_rung_meets),
		cmocka_unit_test(test_parse_errors),
		cmocka_unit_test(test_quantities),
		cmocka_unit_test(test_rows_and_pareto),
		cmocka_unit_test(test_scene_keys),
		cmocka_unit_test(test_seed_key),
		cmocka_unit_test(test_scene_auto_builtin),
		cmocka_unit_test(test_choice_over_grains),
		cmocka_unit_test(test_order_fit),
		cmocka_unit_test(test_quantile),
		cmocka_unit_test(test_ladder_seeds),
		cmocka_unit_test(test_measure_runs),
		cmocka_unit_test(test_goals_on_rows),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
