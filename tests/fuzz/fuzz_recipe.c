/* fuzz_recipe.c -- the INI reader (conf.c) with the recipe's table:
 * recipe_load on any text, then, for a recipe it accepts, the checks a
 * test makes before it starts (safety_check_recipe against
 * etc/fracrig.conf's limits).  Properties: no sanitizer report; a refusal
 * has a one-line message. */
#include <stdlib.h>
#include "err.h"
#include "recipe.h"
#include "rigconf.h"
#include "safety.h"
#include "fuzz.h"
#include "fuzz_ini_check.h"

static struct rigconf rig;
static int have_rig;

int
LLVMFuzzerInitialize(int *argc, char ***argv)
{
	char err[FR_ERRLEN];

	(void)argc;
	(void)argv;
	have_rig = rigconf_load(&rig, fuzz_src("etc/fracrig.conf"), err, sizeof err) == 0;
	if (!have_rig)
		fuzz_fail("etc/fracrig.conf: %s", err);
	return 0;
}

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	struct recipe r;
	char err[FR_ERRLEN] = "";
	const char *path = fuzz_file("recipe.ini", data, size);
	int rc;

	if (!have_rig)
		LLVMFuzzerInitialize(NULL, NULL);
	rc = recipe_load(&r, path, err, sizeof err);
	fuzz_check_err("recipe_load", rc, err);
	fuzz_debug("recipe_load: %d %s", rc, err);
	if (rc < 0)
		return 0;
	(void)recipe_max_fines(&r);
	err[0] = '\0';
	rc = safety_check_recipe(&rig, &r, err, sizeof err);
	fuzz_check_err("safety_check_recipe", rc, err);
	fuzz_debug("safety_check_recipe: %d %s", rc, err);
	recipe_clear(&r);
	return 0;
}
