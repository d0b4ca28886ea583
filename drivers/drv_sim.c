/* drv_sim.c -- the in-process backend: the virtual rig (sim/physics/rig.h) on the
 * virtual clock.  Its frames are the rig's, timestamped by rig_time. */
#include <math.h>
#include <stdio.h>
#include "driver.h"
#include "rig.h"
#include "scene.h"

static int
sim_open(struct drv *d, const struct drv_config *cfg)
{
	struct scene sc;
	struct rig *r = NULL;
	const char *path = cfg != NULL ? cfg->scene_path : NULL;
	uint64_t seed = cfg != NULL ? cfg->seed : 0;
	int rc;

	if (path != NULL) {
		rc = scene_load(&sc, path, d->err, sizeof(d->err));
	} else {
		scene_defaults(&sc);
		rc = scene_validate(&sc, d->err, sizeof(d->err));
	}
	if (rc < 0)
		return rc;
	rc = rig_new(&r, &sc, seed, d->err, sizeof(d->err));
	if (rc < 0)
		return rc;
	d->priv = r;
	d->virtual_time = 1;
	return 0;
}

static int
sim_write(struct drv *d, enum chan c, double si)
{
	return rig_set(d->priv, c, si, d->err, sizeof(d->err));
}

static int
sim_read_frame(struct drv *d, struct frame *out)
{
	rig_read(d->priv, out);
	return 0;
}

static int
sim_advance(struct drv *d, double dt)
{
	int rc;

	if (!(dt > 0.0) || !isfinite(dt)) {
		snprintf(d->err, sizeof(d->err), "sim: cannot advance by %g s "
			 "(expected a finite time > 0)", dt);
		return FR_EINVAL;
	}
	rc = rig_advance(d->priv, dt);
	if (rc < 0)
		snprintf(d->err, sizeof(d->err), "sim: advancing %g s at "
			 "t = %g s failed: %s", dt, rig_time(d->priv),
			 fr_strerror(rc));
	return rc;
}

static void
sim_close(struct drv *d)
{
	rig_free(d->priv);
	d->priv = NULL;
}

const struct drv_ops drv_sim_ops = {
	.version    = 1,
	.name       = "sim",
	.open       = sim_open,
	.write      = sim_write,
	.read_frame = sim_read_frame,
	.advance    = sim_advance,
	.close      = sim_close,
};
