/* tc_packcache.h -- a private pack cache for the tests of the grain tiers,
 * as cmocka group fixtures: the tiers keep their closed packs under
 * $XDG_CACHE_HOME (dem_cell.h), so a test that settles packs points it at
 * a fresh temporary directory for the group and removes it after, leaving
 * the user's cache alone and starting every run cold.  One directory per
 * process.  Include after <cmocka.h>; link tc.  Header only. */
#ifndef FR_TC_PACKCACHE_H
#define FR_TC_PACKCACHE_H

#include <stdlib.h>
#include "tc.h"

static char tc_packcache_dir[512];

/* The group's setup: a fresh "fracrig-packs.XXXXXX" as $XDG_CACHE_HOME. */
static inline int
tc_packcache_setup(void **state)
{
	(void)state;
	if (tc_tmpdir(tc_packcache_dir, sizeof tc_packcache_dir, "packs") != 0)
		return -1;
	return setenv("XDG_CACHE_HOME", tc_packcache_dir, 1);
}

/* The group's teardown: the directory and every pack in it removed. */
static inline int
tc_packcache_teardown(void **state)
{
	(void)state;
	return tc_rmtree(tc_packcache_dir);
}

#endif
