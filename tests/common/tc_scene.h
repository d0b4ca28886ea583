/* tc_scene.h -- a scene of the source tree, loaded for a C test, with
 * overrides.  Include after <cmocka.h>; link sim.  Header only. */
#ifndef FR_TC_SCENE_H
#define FR_TC_SCENE_H

#include "err.h"
#include "scene.h"
#include "tc.h"

/* Load rel (e.g. "etc/scenes/paper.ini") from the source tree, then set
 * each triple of kv (section, key, value; NULL-terminated, or NULL) as the
 * file would; with validate, scene_validate must pass.  Fails the test
 * with the loader's message otherwise. */
static inline void
tc_scene(struct scene *s, const char *rel, const char *const *kv, int validate)
{
	char path[600], err[FR_ERRLEN] = "";

	if (scene_load(s, tc_src(rel, path, sizeof path), err, sizeof err) != 0)
		fail_msg("%s", err);
	for (int i = 0; kv != NULL && kv[i] != NULL; i += 3)
		if (scene_set(s, kv[i], kv[i + 1], kv[i + 2], err, sizeof err) != 0)
			fail_msg("%s", err);
	if (validate && scene_validate(s, err, sizeof err) != 0)
		fail_msg("%s", err);
}

#endif
