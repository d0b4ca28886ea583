/* tc_cases.h -- the case counts of the slow tests.  A sanitizer build runs
 * every test 3-5x slower, and what it adds (leaks, bad accesses, undefined
 * behaviour) shows in a few cases of each kind as well as in hundreds; so
 * there the slow tests run fewer cases of each kind, keeping at least one
 * of every kind and every regression seed.  The plain build runs the full
 * counts and is the one whose counts the assertions are written for.
 *
 * The setting reaches the tests as FRACRIG_TEST_QUICK=1 (tests/meson.build,
 * from the option test_cases: auto is quick under -Db_sanitize), so a plain
 * run of the binary is the full one.  Header only: allocfail links no tc. */
#ifndef FR_TC_CASES_H
#define FR_TC_CASES_H

#include <stdlib.h>
#include <string.h>

/* 1 when the build asked for the quick counts. */
static inline int
tc_quick(void)
{
	const char *q = getenv("FRACRIG_TEST_QUICK");

	return q != NULL && strcmp(q, "1") == 0;
}

/* full cases in the full setting, quick ones in the quick setting. */
static inline long
tc_cases(long full, long quick)
{
	return tc_quick() ? quick : full;
}

#endif
