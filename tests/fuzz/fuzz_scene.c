/* fuzz_scene.c -- the INI reader (conf.c) with the scene's table and its
 * schedule sections: scene_load on any text, in a directory that holds
 * copies of the shipped scenes (etc/scenes), so that `base = paper.ini` (as the shipped
 * scenes say) resolves and the base chain is fuzzed too.  Properties: no
 * sanitizer report; a refusal has a one-line message. */
#include <stdio.h>
#include "err.h"
#include "scene.h"
#include "fuzz.h"
#include "fuzz_ini_check.h"

static const char *const bases[] = {
	"paper.ini", "v1-fines.ini", "v2-embedment.ini", "v4-filtration.ini",
	"v5-viscosity.ini", "v6-rate.ini", "v7-bridging.ini",
};
static int ready;

int
LLVMFuzzerInitialize(int *argc, char ***argv)
{
	char rel[64];

	(void)argc;
	(void)argv;
	for (size_t i = 0; i < sizeof bases / sizeof bases[0]; i++) {
		snprintf(rel, sizeof rel, "etc/scenes/%s", bases[i]);
		fuzz_copy(rel, bases[i]);
	}
	ready = 1;
	return 0;
}

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static struct scene s;       /* large: not on the stack */
	char err[FR_ERRLEN] = "";
	int rc;

	if (!ready)
		LLVMFuzzerInitialize(NULL, NULL);
	scene_defaults(&s);
	rc = scene_load(&s, fuzz_file("fuzz.ini", data, size), err, sizeof err);
	fuzz_check_err("scene_load", rc, err);
	fuzz_debug("scene_load: %d %s", rc, err);
	return 0;
}
