/* driver.h -- the channel interface: a backend turns "set channel X to v"
 * and "read all channels" into hardware or simulator calls.
 *
 * The daemon only ever sees struct drv and the drv_* calls below; it never
 * knows which backend is behind a channel.  A backend is a const, versioned
 * ops table registered by name ("sim" now; "modbus" and "replay" follow).
 * A backend's private state hangs off drv->priv; generic code reads only the
 * data fields (virtual_time).
 *
 * Contract for backends:
 *   open        reads what it needs from cfg; on failure writes a one-line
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
#include "err.h"

struct drv;
struct store;

/* What a backend may need; filled by the daemon from the rig config. */
struct drv_config {
	const char *scene_path;  /* sim: the virtual sample (NULL: built-in defaults) */
	uint64_t    seed;        /* sim: noise seed */

	/* modbus ([modbus] of the rig config).  Times are wall seconds except
	 * stale_time, which is test time (time_scale test s per wall s). */
	const char *registers;         /* the register map (regmap.h) */
	double      response_timeout;  /* s, wall; 0: 0.5 s */
	double      byte_timeout;      /* s, wall; 0: libmodbus default */
	double      stale_time;        /* s, test time; 0: no stale check */
	double      backoff_min, backoff_max; /* s, wall, reconnect backoff */
	double      time_scale;        /* 0 or 1: wall clock; N for scaled:N */

	/* replay: the recorded frames of test replay_test in replay_store
	 * (borrowed; must outlive the driver). */
	struct store *replay_store;
	int64_t       replay_test;
	double        replay_t0;       /* s: frames from this test time on */
	int           replay_nocheck;  /* 1: do not check set points (see below) */

	/* import: frames from a caller's reader, one per tick, instead of a
	 * stored test.  import_next returns 1 with *out filled, 0 at the end
	 * of the recording, < 0 with a one-line reason in err. */
	int         (*import_next)(void *ctx, struct frame *out, char *err, size_t errlen);
	void         *import_ctx;
};

struct drv_ops {
	int         version;     /* 1 */
	const char *name;
	int  (*open)(struct drv *d, const struct drv_config *cfg);
	int  (*write)(struct drv *d, enum chan c, double si);
	int  (*read_frame)(struct drv *d, struct frame *out);
	int  (*advance)(struct drv *d, double dt);
	void (*close)(struct drv *d);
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

/* Backends, for the registry in driver.c. */
extern const struct drv_ops drv_sim_ops;
extern const struct drv_ops drv_modbus_ops;
extern const struct drv_ops drv_replay_ops;
extern const struct drv_ops drv_import_ops;

#endif
