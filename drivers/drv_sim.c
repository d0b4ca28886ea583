/* drv_sim.c -- the in-process backend: the virtual rig (sim/physics/rig.h) on the
 * virtual clock.  Its frames are the rig's, timestamped by rig_time.
 *
 * Its one setting is the virtual sample, [rig] scene of the rig config (in
 * [rig], not a section of its own, as rig configs have always written it):
 * required when the config selects this backend.  An empty scene (a caller
 * that gave no settings) is the built-in defaults.  The noise seed is the
 * run's (drv_config.seed). */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>
#include "driver.h"
#include "rig.h"
#include "scene.h"
#include "tier.h"

struct sim_conf {
	char scene[512];        /* "": the built-in defaults */
};

static const struct conf_key sim_keys[] = {
	{ "rig", "scene", CONF_STRING, UNITS_NONE, offsetof(struct sim_conf, scene),
	  sizeof(((struct sim_conf *)0)->scene), 0, 0, NULL, 0, NAN, NAN,
	  "a scene file, e.g. etc/scenes/paper.ini" },
};

static int
sim_conf_check(const void *conf, int selected, const char *name, const char *text,
	       char *err, size_t errlen)
{
	const struct sim_conf *s = conf;

	(void)text;
	if (selected && s->scene[0] == '\0') {
		snprintf(err, errlen, "%s: [rig] scene: missing (expected a scene file, "
			 "required when backend = sim)", name);
		return FR_EMISSING;
	}
	return 0;
}

static int
sim_open(struct drv *d, const struct drv_config *cfg)
{
	const struct sim_conf *s = cfg->conf;
	struct scene sc;
	struct rig *r = NULL;
	const char *path = s->scene[0] != '\0' ? s->scene : NULL;
	uint64_t seed = cfg->seed;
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
	if (rc < 0) {
		/* the tier's own reason ("out of range: dp ... above the
		 * closure ..."), which names the quantity, before the bare code */
		const char *why = sim_tier_why(rig_tier(d->priv));

		snprintf(d->err, sizeof(d->err), "sim: advancing %g s at "
			 "t = %g s failed: %s", dt, rig_time(d->priv),
			 why[0] != '\0' ? why : fr_strerror(rc));
	}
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
	.keys       = sim_keys,
	.nkeys      = sizeof(sim_keys) / sizeof(sim_keys[0]),
	.conf_size  = sizeof(struct sim_conf),
	.conf_check = sim_conf_check,
	.virtual_clock = 1,
};
