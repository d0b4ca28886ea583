/* driver.c -- the backend registry and the drv_* wrappers of driver.h. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "driver.h"

/* Known backends, by name, in this order.  A new backend is one X(name)
 * here, for the ops table drv_<name>_ops of its file (listed in
 * meson.build), and nothing else: the rig config reads its keys from the
 * table, the daemon passes them on unread. */
#define BACKENDS(X) X(sim) X(modbus) X(replay) X(import)

#define DECLARE(n) extern const struct drv_ops drv_##n##_ops;
#define ENTRY(n) &drv_##n##_ops,
BACKENDS(DECLARE)
static const struct drv_ops *const builtin[] = { BACKENDS(ENTRY) };
#define NBUILTIN (sizeof(builtin) / sizeof(builtin[0]))

/* Those drv_register added (tests, embedders). */
static const struct drv_ops *extra[DRV_MAX_EXTRA];
static size_t nextra;

const struct drv_ops *
drv_backend(size_t i)
{
	if (i < NBUILTIN)
		return builtin[i];
	i -= NBUILTIN;
	return i < nextra ? extra[i] : NULL;
}

const struct drv_ops *
drv_find(const char *name)
{
	const struct drv_ops *o;

	if (name == NULL)
		return NULL;
	for (size_t i = 0; (o = drv_backend(i)) != NULL; i++)
		if (strcmp(o->name, name) == 0)
			return o;
	return NULL;
}

int
drv_register(const struct drv_ops *ops)
{
	if (ops == NULL || ops->name == NULL || ops->name[0] == '\0' || ops->open == NULL ||
	    ops->write == NULL || ops->read_frame == NULL || ops->close == NULL ||
	    (ops->nkeys > 0 && (ops->keys == NULL || ops->conf_size == 0)))
		return FR_EINVAL;
	if (drv_find(ops->name) != NULL)
		return FR_ESTATE;
	if (nextra == DRV_MAX_EXTRA)
		return FR_ERANGE;
	extra[nextra++] = ops;
	return 0;
}

/* "unknown backend 'x' (expected one of: sim, modbus)" */
static void
unknown(const char *name, char *err, size_t errlen)
{
	size_t len;
	int n;

	n = snprintf(err, errlen, "unknown backend '%s' (expected one of: ",
		     name);
	for (size_t i = 0; drv_backend(i) != NULL && n >= 0; i++) {
		len = strlen(err);
		n = snprintf(err + len, errlen - len, "%s%s", i ? ", " : "",
			     drv_backend(i)->name);
	}
	len = strlen(err);
	snprintf(err + len, errlen - len, ")");
}

int
drv_open(struct drv **out, const char *name, const struct drv_config *cfg,
	 char *err, size_t errlen)
{
	const struct drv_ops *ops;
	struct drv_config mine = { 0 };
	struct drv *d = NULL;
	void *defaults = NULL;
	int rc;

	if (out == NULL || name == NULL) {
		snprintf(err, errlen, "drv_open: no backend name given");
		return FR_EINVAL;
	}
	*out = NULL;
	ops = drv_find(name);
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
	/* A backend with keys always sees its settings: its defaults when
	 * the caller gave none. */
	if (ops->conf_size > 0 && (cfg == NULL || cfg->conf == NULL)) {
		if (cfg != NULL)
			mine = *cfg;
		if ((rc = drv_conf_new(&defaults, ops, err, errlen)) < 0) {
			free(d);
			return rc;
		}
		mine.conf = defaults;
		cfg = &mine;
	}
	rc = ops->open(d, cfg);
	drv_conf_free(defaults);       /* conf is borrowed for open only */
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

/* ---- a backend's settings ---- */

int
drv_conf_new(void **out, const struct drv_ops *ops, char *err, size_t errlen)
{
	void *c;

	if (out == NULL || ops == NULL) {
		snprintf(err, errlen, "drv_conf_new: no backend given");
		return FR_EINVAL;
	}
	*out = NULL;
	if (ops->conf_size == 0)
		return 0;
	if ((c = calloc(1, ops->conf_size)) == NULL) {
		snprintf(err, errlen, "backend '%s': out of memory", ops->name);
		return FR_ENOMEM;
	}
	if (ops->conf_defaults != NULL)
		ops->conf_defaults(c);
	*out = c;
	return 0;
}

void
drv_conf_free(void *conf)
{
	free(conf);
}

static const struct conf_key *
find_key(const struct drv_ops *ops, const char *section, const char *key)
{
	for (size_t i = 0; ops != NULL && i < ops->nkeys; i++)
		if (strcmp(ops->keys[i].section, section) == 0 &&
		    strcmp(ops->keys[i].key, key) == 0)
			return &ops->keys[i];
	return NULL;
}

int
drv_conf_set(const struct drv_ops *ops, void *conf, const char *section, const char *key,
	     const char *value, char *err, size_t errlen)
{
	if (ops == NULL || section == NULL || key == NULL || value == NULL) {
		snprintf(err, errlen, "drv_conf_set: invalid argument");
		return FR_EINVAL;
	}
	if (find_key(ops, section, key) == NULL) {
		snprintf(err, errlen, "backend '%s' has no key [%s] %s", ops->name, section, key);
		return FR_ENOTFOUND;
	}
	if (conf == NULL) {
		snprintf(err, errlen, "drv_conf_set: no settings object for backend '%s'", ops->name);
		return FR_EINVAL;
	}
	return conf_set(ops->keys, ops->nkeys, conf, section, key, value, err, errlen);
}

const void *
drv_conf_field(const struct drv_ops *ops, const void *conf, const char *section,
	       const char *key, const struct conf_key **kp)
{
	const struct conf_key *k;

	if (conf == NULL || section == NULL || key == NULL ||
	    (k = find_key(ops, section, key)) == NULL)
		return NULL;
	if (kp != NULL)
		*kp = k;
	return (const char *)conf + k->offset;
}

int
drv_conf_make(void **out, const char *name, char *err, size_t errlen, ...)
{
	const struct drv_ops *ops = drv_find(name);
	const char *sk, *value, *dot;
	char section[64], why[FR_ERRLEN];
	va_list ap;
	int rc;

	if (out == NULL) {
		snprintf(err, errlen, "drv_conf_make: no place for the settings");
		return FR_EINVAL;
	}
	*out = NULL;
	if (ops == NULL) {
		unknown(name != NULL ? name : "(null)", err, errlen);
		return FR_ENOTFOUND;
	}
	if ((rc = drv_conf_new(out, ops, err, errlen)) < 0)
		return rc;
	va_start(ap, errlen);
	while (rc == 0 && (sk = va_arg(ap, const char *)) != NULL) {
		value = va_arg(ap, const char *);
		dot = strchr(sk, '.');
		if (dot == NULL || (size_t)(dot - sk) >= sizeof section || value == NULL) {
			snprintf(err, errlen, "drv_conf_make: '%s' is not section.key = value", sk);
			rc = FR_EINVAL;
			break;
		}
		snprintf(section, sizeof section, "%.*s", (int)(dot - sk), sk);
		if ((rc = drv_conf_set(ops, *out, section, dot + 1, value, why, sizeof why)) < 0)
			snprintf(err, errlen, "backend %s: [%s] %s = '%s': %s", ops->name, section,
				 dot + 1, value, why);
	}
	va_end(ap);
	if (rc < 0) {
		drv_conf_free(*out);
		*out = NULL;
	}
	return rc;
}
