/* driver.c -- the backend registry and the drv_* wrappers of driver.h. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "driver.h"

/* Known backends, by name.  A new backend adds its ops table here. */
static const struct drv_ops *const backends[] = {
	&drv_sim_ops,
	&drv_modbus_ops,
	&drv_replay_ops,
	&drv_import_ops,
};
#define NBACKENDS (sizeof(backends) / sizeof(backends[0]))

static const struct drv_ops *
lookup(const char *name)
{
	for (size_t i = 0; i < NBACKENDS; i++)
		if (strcmp(backends[i]->name, name) == 0)
			return backends[i];
	return NULL;
}

/* "unknown backend 'x' (expected one of: sim, modbus)" */
static void
unknown(const char *name, char *err, size_t errlen)
{
	size_t len;
	int n;

	n = snprintf(err, errlen, "unknown backend '%s' (expected one of: ",
		     name);
	for (size_t i = 0; i < NBACKENDS && n >= 0; i++) {
		len = strlen(err);
		n = snprintf(err + len, errlen - len, "%s%s", i ? ", " : "",
			     backends[i]->name);
	}
	len = strlen(err);
	snprintf(err + len, errlen - len, ")");
}

int
drv_open(struct drv **out, const char *name, const struct drv_config *cfg,
	 char *err, size_t errlen)
{
	const struct drv_ops *ops;
	struct drv *d = NULL;
	int rc;

	if (out == NULL || name == NULL) {
		snprintf(err, errlen, "drv_open: no backend name given");
		return FR_EINVAL;
	}
	*out = NULL;
	ops = lookup(name);
	if (ops == NULL) {
		unknown(name, err, errlen);
		return FR_ENOTFOUND;
	}
	if (ops->version != 1) {
		snprintf(err, errlen, "backend '%s' has ops version %d "
			 "(expected 1)", name, ops->version);
		return FR_EDRIVER;
	}
	d = calloc(1, sizeof(*d));
	if (d == NULL) {
		snprintf(err, errlen, "backend '%s': out of memory", name);
		return FR_ENOMEM;
	}
	d->ops = ops;
	rc = ops->open(d, cfg);
	if (rc < 0) {
		snprintf(err, errlen, "%s", d->err[0] ? d->err : fr_strerror(rc));
		free(d);     /* a failed open leaves nothing to close */
		return rc;
	}
	*out = d;
	return 0;
}

void
drv_close(struct drv *d)
{
	if (d == NULL)
		return;
	d->ops->close(d);
	free(d);
}

int
drv_write(struct drv *d, enum chan c, double si)
{
	if (d == NULL)
		return FR_EINVAL;
	d->err[0] = '\0';
	return d->ops->write(d, c, si);
}

int
drv_read_frame(struct drv *d, struct frame *out)
{
	if (d == NULL || out == NULL)
		return FR_EINVAL;
	d->err[0] = '\0';
	return d->ops->read_frame(d, out);
}

int
drv_advance(struct drv *d, double dt)
{
	if (d == NULL)
		return FR_EINVAL;
	d->err[0] = '\0';
	if (!d->virtual_time || d->ops->advance == NULL) {
		snprintf(d->err, sizeof(d->err), "backend '%s' runs in real "
			 "time: it cannot be advanced", d->ops->name);
		return FR_ESTATE;
	}
	return d->ops->advance(d, dt);
}
