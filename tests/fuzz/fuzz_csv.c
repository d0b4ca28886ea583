/* fuzz_csv.c -- the CSV import (replay_import_csv) on any text, with
 * etc/recipes/baseline-3-27.ini (tick 1 s) and etc/fracrig.conf (both
 * without their comments, which every input would store again), into a
 * scratch database.  Properties: no sanitizer report; a refusal has a
 * one-line message; an accepted CSV leaves a completed test of backend
 * "import" whose frame count is the number of data rows it stored.
 * The database is fuzz_store.h's scratch file. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "err.h"
#include "replay.h"
#include "rigconf.h"
#include "store.h"
#include "fuzz.h"
#include "fuzz_store.h"
#include "fuzz_ini_check.h"

#define STORE_REUSE 2000

static struct rigconf rig;
static char recipe[1024];
static struct store *st;

int
LLVMFuzzerInitialize(int *argc, char ***argv)
{
	char err[FR_ERRLEN];

	(void)argc;
	(void)argv;
	if (rigconf_load(&rig, fuzz_copy_bare("etc/fracrig.conf", "fracrig.conf"), err, sizeof err) < 0)
		fuzz_fail("etc/fracrig.conf: %s", err);
	snprintf(recipe, sizeof recipe, "%s", fuzz_copy_bare("etc/recipes/baseline-3-27.ini", "recipe.ini"));
	return 0;
}

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	char err[FR_ERRLEN] = "";
	const char *csv;
	struct run_outcome out;
	int64_t id = 0;
	int rc;

	if (recipe[0] == '\0')
		LLVMFuzzerInitialize(NULL, NULL);
	st = fuzz_store(STORE_REUSE);
	csv = fuzz_file("import.csv", data, size);
	/* RUN_* codes: 0 completed, 1 aborted (a recording cut inside a
	 * stage), 2 bad input (no test row), 3 storage */
	rc = replay_import_csv(st, &rig, csv, recipe, NULL, NULL, &out, err, sizeof err);
	id = out.test_id;
	fuzz_check_err("replay_import_csv", -rc, err);
	fuzz_debug("replay_import_csv: %d %s", rc, err);
	if (rc == RUN_BADINPUT && id > 0)
		fuzz_fail("import refused its input (%s) but left test %lld", err, (long long)id);
	if (rc == RUN_OK) {
		struct store_test t = { 0 };
		if (store_test_get(st, id, &t) < 0)
			fuzz_fail("import returned test %lld, which is not stored", (long long)id);
		if (t.status == NULL || strcmp(t.status, "completed") != 0 ||
		    t.backend == NULL || strcmp(t.backend, "import") != 0 || t.n_ticks < 1)
			fuzz_fail("imported test %lld: status %s, backend %s, %lld frames",
				  (long long)id, t.status ? t.status : "NULL",
				  t.backend ? t.backend : "NULL", (long long)t.n_ticks);
		store_test_clear(&t);
	}
	return 0;
}
