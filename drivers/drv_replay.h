/* drv_replay.h -- the settings of the two backends opened by code, not by
 * a rig config: replay (a stored test's frames) and import (a reader's).
 * The caller puts one of these in drv_config.conf; it must outlive the
 * driver.  They hold pointers into the caller's objects, which a rig config
 * cannot name, so these backends have no keys (drv_ops.by_code). */
#ifndef FR_DRV_REPLAY_H
#define FR_DRV_REPLAY_H

#include <stddef.h>
#include <stdint.h>
#include "driver.h"

struct store;

/* replay: the recorded frames of test `test` in `store` (borrowed). */
struct drv_replay_conf {
	struct store *store;
	int64_t       test;
	double        t0;            /* s: frames from this test time on */
	int           nocheck;       /* 1: do not check set points (drv_replay.c) */
};

/* import: frames from the caller's reader, one per tick.  next returns 1
 * with *out filled, 0 at the end of the recording, < 0 with a one-line
 * reason in err. */
struct drv_import_conf {
	int  (*next)(void *ctx, struct frame *out, char *err, size_t errlen);
	void  *ctx;
};

#endif
