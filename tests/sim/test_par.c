/* test_par.c -- the case map of par.h: every case's bytes in index order,
 * a failing case reported with its index while the others finish, the
 * same result on every rank, and each case run on rank i mod size.
 *
 * It runs as a plain unit test (one process, no MPI), and
 * tests/integration/test_mpi.py runs the same binary under mpirun -np 2
 * and -np 3, where the assertions on the bytes are rank 0's and the ones on
 * the result and on who ran what are every rank's; and with
 * FRACSIM_SCHEDULE=dynamic, where rank 0 runs no case. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>
#include "err.h"
#include "par.h"

#define BIG 300000              /* bytes: past any eager-send limit */

struct ctx {
	size_t fail;            /* the index that fails; (size_t)-1: none */
	size_t ran;             /* cases this rank ran */
	size_t wrong_rank;      /* cases run on a rank other than i mod size */
};

/* Case i: one line, case 5 a big block too; case `fail` writes a line
 * and a message, then fails. */
static int
one(void *vctx, size_t i, FILE *out, FILE *err)
{
	struct ctx *c = vctx;

	c->ran++;
	if (i % (size_t)par_size() != (size_t)par_rank())
		c->wrong_rank++;
	fprintf(out, "case %zu\n", i);
	if (i == 5)
		for (size_t k = 0; k < BIG; k++)
			fputc('a' + (int)((i + k) % 26), out);
	if (i == c->fail) {
		fprintf(err, "boom at %zu\n", i);
		return FR_ERANGE;
	}
	return 0;
}

/* What rank 0 must have written for n cases, one failing. */
static char *
expected(size_t n, size_t fail, size_t *len)
{
	char *buf;
	FILE *f = open_memstream(&buf, len);

	assert_non_null(f);
	for (size_t i = 0; i < n; i++) {
		if (i == fail)
			continue;
		fprintf(f, "case %zu\n", i);
		if (i == 5)
			for (size_t k = 0; k < BIG; k++)
				fputc('a' + (int)((i + k) % 26), f);
	}
	fclose(f);
	return buf;
}

/* Under FRACSIM_SCHEDULE=dynamic on 2+ ranks, whoever asks runs a case. */
static bool
dynamic(void)
{
	const char *s = getenv("FRACSIM_SCHEDULE");

	return par_size() > 1 && s != NULL && strcmp(s, "dynamic") == 0;
}

static size_t
mine(size_t n)
{
	size_t m = 0;

	for (size_t i = 0; i < n; i++)
		m += i % (size_t)par_size() == (size_t)par_rank();
	return m;
}

static void
run_map(size_t n, size_t fail)
{
	struct ctx c = { .fail = fail };
	struct par_result res;
	char *ob = NULL, *eb = NULL, *want;
	size_t on = 0, en = 0, wn;
	FILE *o = open_memstream(&ob, &on), *e = open_memstream(&eb, &en);

	assert_non_null(o);
	assert_non_null(e);
	assert_int_equal(par_map(n, one, &c, "test_par", o, e, &res), 0);
	fclose(o);
	fclose(e);
	/* every rank: the same result, and its own share of the cases */
	assert_int_equal(res.cases, n);
	assert_int_equal(res.failed, fail < n ? 1 : 0);
	assert_int_equal(res.first_failed, fail < n ? fail : n);
	if (!dynamic()) {
		assert_int_equal(c.ran, mine(n));
		assert_int_equal(c.wrong_rank, 0);
	} else if (par_rank() == 0) {
		assert_int_equal(c.ran, 0);     /* it only hands out and writes */
	}
	if (par_rank() != 0) {
		assert_int_equal(on, 0);        /* workers write nothing */
		assert_int_equal(en, 0);
	} else {
		want = expected(n, fail, &wn);
		assert_int_equal(on, wn);
		assert_memory_equal(ob, want, wn);
		free(want);
		if (fail < n) {
			char line[128];

			snprintf(line, sizeof(line), "boom at %zu\ntest_par: case %zu (of 0..%zu) "
				 "failed: %s\n", fail, fail, n - 1, fr_strerror(FR_ERANGE));
			assert_string_equal(eb, line);
		} else {
			assert_int_equal(en, 0);
		}
	}
	free(ob);
	free(eb);
}

/* All succeed: every case's bytes, in order, the big one whole. */
static void
test_all_pass(void **state)
{
	(void)state;
	run_map(9, (size_t)-1);
}

/* Case 1 fails (on rank 1 under mpirun): reported with its index, its
 * line dropped, the eight others written. */
static void
test_one_fails(void **state)
{
	(void)state;
	run_map(9, 1);
}

/* The last case fails, and the big case 5 before it still arrives. */
static void
test_last_fails(void **state)
{
	(void)state;
	run_map(8, 7);
}

/* Fewer cases than ranks, and none at all. */
static void
test_few(void **state)
{
	(void)state;
	run_map(1, (size_t)-1);
	run_map(0, (size_t)-1);
}

/* Every rank agrees on the largest status. */
static void
test_agree(void **state)
{
	(void)state;
	assert_int_equal(par_agree(par_rank() == par_size() - 1 ? 3 : 0), 3);
	assert_int_equal(par_agree(0), 0);
}

int
main(int argc, char **argv)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_all_pass),
		cmocka_unit_test(test_one_fails),
		cmocka_unit_test(test_last_fails),
		cmocka_unit_test(test_few),
		cmocka_unit_test(test_agree),
	};
	int rc;

	if (par_init(&argc, &argv) < 0)
		return 1;
	rc = cmocka_run_group_tests(tests, NULL, NULL);
	return par_finalize(rc);
}
