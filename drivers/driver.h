/* driver.h -- the channel interface: a backend turns "set channel X to v"
 * and "read all channels" into hardware or simulator calls.
 *
 * The daemon only ever sees struct drv and the drv_* calls below; it never
 * knows which backend is behind a channel.  A backend is a const, versioned
 * ops table registered by name (sim, modbus, replay, import: driver.c's
 * table, one line each; drv_register adds more at run time).  A backend
 * also owns its settings: its key table (below) says what it reads from
 * the rig config, and open gets the parsed object in cfg->conf, so the
 * daemon passes a new backend's settings without knowing them.
 * A backend's private state hangs off drv->priv; generic code reads only the
 * data fields (virtual_time).
 *
 * Contract for backends:
 *   open        reads what it needs from cfg: its own settings in cfg->conf
 *               (never NULL for a backend with keys: drv_open passes its
 *               defaults then), borrowed for the call only, so a backend
 *               copies what it keeps; on failure writes a one-line
 *               reason into d->err and returns < 0 (nothing to close).
 *   write       one set-point channel in SI.  < 0 with d->err naming the
 *               channel and value on failure.
 *   read_frame  every channel, one timestamp (seconds since open on the
 *               backend's clock).  NaN for a value that could not be read.
 *               A backend that lost part of its instruments still returns
 *               0 (NaN there, STATUS_COMMS_FAULT or STATUS_SENSOR_FAULT in
 *               status) and leaves a one-line note of what happened in
 *               d->err; < 0 only when no frame at all can be made.
 *   advance     virtual-clock backends only: move the backend's time on by
 *               dt seconds.  NULL for backends that run in real time.
 *   close       releases everything; called once after a successful open.
 */
#ifndef FR_DRIVER_H
#define FR_DRIVER_H

#include <stddef.h>
#include <stdint.h>
#include "channel.h"
#include "conf.h"
#include "err.h"

struct drv;

/* What every backend shares: the run's seed and clock.  The rest is the
 * backend's own (conf).  Every field may be left 0. */
struct drv_config {
	uint64_t    seed;        /* the run's random seed ([rig] seed, recorded with
				  * every test); a backend that draws none ignores it */
	double      time_scale;  /* test s per wall s: N for [clock] mode = scaled:N,
				  * else 1 (0 reads as 1) */
	const void *conf;        /* the backend's own settings: the object its key
				  * table fills (drv_conf_new, the rig config), or for
				  * a backend opened by code the struct of its header
				  * (drv_replay.h); NULL: the backend's defaults */
};

/* A backend's part of the rig config.  A backend that reads settings from
 * the rig config declares them here: keys[] is a conf table (conf.h: name
 * as section + key, type, range, required, expect as the help) whose
 * offsets point into an object of conf_size bytes, which the backend alone
 * knows the layout of.  Its keys may sit in a section of their own
 * ([modbus]) or in [rig] beside the daemon's (sim's scene); every backend's
 * keys are checked in every rig config, whichever backend it selects, so
 * that a config holding several rigs' sections changes backend by one
 * line; a key marked required is required when the backend is selected.
 * conf_defaults (NULL: all zero) fills the object before the file is
 * read; conf_check (NULL: none) judges what one key cannot, once the whole
 * file is read: keys that depend on each other, and keys required only
 * when `selected` (the file's [rig] backend is this one).  Its message
 * names "<name>:<line>: [section] key = 'value': ..." as conf's do
 * (conf_find_line over text finds the line).
 *
 * A new backend is therefore one file, drivers/drv_<name>.c, with its ops
 * table (keys included), plus its line in driver.c's table: the rig
 * config, fracrig and fracrigd take its settings without a change. */
struct drv_ops {
	int         version;     /* 1 */
	const char *name;
	int  (*open)(struct drv *d, const struct drv_config *cfg);
	int  (*write)(struct drv *d, enum chan c, double si);
	int  (*read_frame)(struct drv *d, struct frame *out);
	int  (*advance)(struct drv *d, double dt);
	void (*close)(struct drv *d);

	/* Its configuration (all optional: a backend without keys leaves them 0). */
	const struct conf_key *keys;
	size_t      nkeys;
	size_t      conf_size;
	void (*conf_defaults)(void *conf);
	int  (*conf_check)(const void *conf, int selected, const char *name,
			   const char *text, char *err, size_t errlen);
	/* 1: its time moves only by advance, so [clock] mode = virtual may
	 * drive it (open sets d->virtual_time to the same). */
	int         virtual_clock;
	/* 1: opened by code with a struct of its own header (replay, import),
	 * never named by a rig config's [rig] backend. */
	int         by_code;
};

struct drv {
	const struct drv_ops *ops;
	void *priv;
	int   virtual_time;      /* 1: time moves only by drv_advance */
	char  err[FR_ERRLEN];
};

/* Open backend `name`.  On success *out is a driver to drv_close; on failure
 * *out is NULL and err holds the reason (unknown backend: the message lists
 * the known ones). */
int  drv_open(struct drv **out, const char *name, const struct drv_config *cfg,
	      char *err, size_t errlen);
void drv_close(struct drv *d);                   /* accepts NULL */

int  drv_write(struct drv *d, enum chan c, double si);   /* d->err on failure */
int  drv_read_frame(struct drv *d, struct frame *out);
int  drv_advance(struct drv *d, double dt);      /* FR_ESTATE if not virtual */

/* ---- the registry ---- */

/* The backend called name, NULL if none is. */
const struct drv_ops *drv_find(const char *name);
/* The i-th backend (0, 1, ...), NULL past the last: for listing them. */
const struct drv_ops *drv_backend(size_t i);
/* Add a backend at run time (a test's, an embedder's), after the built-in
 * ones; call it before any config is loaded.  FR_ESTATE for a name taken,
 * FR_ERANGE when the table is full (DRV_MAX_EXTRA), FR_EINVAL for a table
 * without a name, open, write, read_frame and close.  Not thread-safe. */
#define DRV_MAX_EXTRA 8
int  drv_register(const struct drv_ops *ops);

/* ---- a backend's settings, by its key table ---- */

/* A new object for ops's settings, filled with its defaults (*out NULL and
 * 0 for a backend without keys).  drv_conf_free frees it. */
int  drv_conf_new(void **out, const struct drv_ops *ops, char *err, size_t errlen);
void drv_conf_free(void *conf);                  /* accepts NULL */
/* Set one key from its text, as the rig config would (conf_set: units,
 * ranges); err gets the reason.  FR_ENOTFOUND if ops has no such key. */
int  drv_conf_set(const struct drv_ops *ops, void *conf, const char *section,
		  const char *key, const char *value, char *err, size_t errlen);
/* drv_conf_new for backend `name`, then drv_conf_set for each pair of a
 * NULL-terminated list of "section.key", value texts: settings given by
 * code (tests, tools) as a rig config would give them, e.g.
 *   drv_conf_make(&conf, "modbus", err, n, "modbus.registers", path,
 *                 "modbus.stale_time", "0 s", NULL);
 * err names the key on failure; nothing is left allocated then. */
int  drv_conf_make(void **out, const char *name, char *err, size_t errlen, ...)
	__attribute__((sentinel));
/* Where key's value sits in conf (char[] for CONF_STRING, double for
 * CONF_QTY, ... as conf.h says), with its table entry in *k (may be
 * NULL); NULL if ops has no such key. */
const void *drv_conf_field(const struct drv_ops *ops, const void *conf, const char *section,
			   const char *key, const struct conf_key **k);

/* The built-in backends (driver.c's BACKENDS list), for code that names
 * one directly. */
extern const struct drv_ops drv_sim_ops;
extern const struct drv_ops drv_modbus_ops;
extern const struct drv_ops drv_replay_ops;
extern const struct drv_ops drv_import_ops;

#endif
