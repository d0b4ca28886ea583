/* safety.h -- the rig's limits, enforced on set points, on readings and by
 * the safe state.
 *
 * Limits come from the rig config ([limits]).  Three checks:
 *   safety_check_recipe    before a test: every set point the recipe will
 *                          write is inside the limits (a recipe asking for
 *                          40 MPa on a 35 MPa rig never starts), the
 *                          stirrer speed included (max_stirrer); the
 *                          message names the recipe's file:line and key,
 *                          and the allowed range
 *   safety_check_setpoint  before every write to the driver
 *   safety_check_frame     every tick: measured stress, inlet pressure, dp
 *                          and temperature against their maxima.  A
 *                          violation is FR_ESAFETY; the caller puts the rig
 *                          in its safe state within the same tick.
 * safety_safe_state writes the configured safe state: pump stopped (or
 * held), stress held at its measured value (or ramped down at the recipe's
 * ramp), fines route closed, stirrer stopped.  Every value it writes is
 * clamped into its channel's range (held stress 0 .. max_stress, ramp
 * (0, max_ramp]), so sensor noise (the load cell reads below zero at zero
 * load) can never make the safe state a write the instrument refuses.
 * Messages name the channel, the value, the limit, and where the limit came
 * from ("dp 352.1 kPa exceeds max_dp 340 kPa of etc/fracrig.conf"). */
#ifndef FR_SAFETY_H
#define FR_SAFETY_H

#include <stddef.h>
#include "channel.h"
#include "driver.h"
#include "recipe.h"
#include "rigconf.h"

int safety_check_recipe(const struct rigconf *c, const struct recipe *r,
			char *err, size_t errlen);
int safety_check_setpoint(const struct rigconf *c, enum chan ch, double si,
			  char *err, size_t errlen);
int safety_check_frame(const struct rigconf *c, const struct frame *f,
		       char *err, size_t errlen);
/* ramp: Pa/s to use when the config says ramp_down.  Writes every safe-state
 * channel even if one write fails; returns the first failure. */
int safety_safe_state(const struct rigconf *c, struct drv *d,
		      const struct frame *last, double ramp,
		      char *err, size_t errlen);

/* The watchdog and fault policy, fed every frame (safety_watch, once per
 * tick, after safety_check_frame).
 *   bad data   a frame with a fault bit in status (STATUS_COMMS_FAULT: a
 *              device is lost; STATUS_SENSOR_FAULT: an exception, a stale
 *              or frozen reading; a stall, a leak, an over-range), NaN in
 *              a channel the reduction needs (dp, flow, temp, both
 *              widths), or, while measuring, a dp spike (a jump of more
 *              than 20 % + 200 Pa from the last good dp that does not
 *              persist for 5 ticks).  Returns SAFETY_BAD_DATA: the frame
 *              must not enter a result (the sequencer restarts its
 *              stability or measurement window after it).
 *   watchdog   bad data (comms lost included) for longer than the
 *              watchdog time: FR_ESAFETY with the reason in err; the
 *              caller puts the rig in its safe state and ends the test.
 *   events     the start of each fault, its recovery ("... recovered
 *              after 12 s") and every driver note (reconnects, failed
 *              reads) go to ev as event rows; a note repeated tick after
 *              tick is reported once.
 * The struct is caller-owned, zeroed by safety_watch_init. */
#define SAFETY_BAD_DATA 1

struct safety_watch {
	double   watchdog;       /* s, test time */
	int      bad;            /* the last frame was bad */
	long     bad_ticks;      /* consecutive bad frames */
	double   bad_since;      /* s, test time */
	unsigned bad_bits;       /* fault bits seen in this episode */
	double   last_dp;        /* Pa, last good dp */
	int      have_dp;
	int      spike_run;      /* consecutive frames away from last_dp */
	char     last_note[FR_ERRLEN];
};

typedef void (*safety_event_fn)(void *user, double t, const char *level,
				const char *kind, const char *msg);

void safety_watch_init(struct safety_watch *w, const struct rigconf *c);
/* f: this tick's frame (f->t set); measuring: the sequencer is in its
 * stability or measurement window; note: the driver's d->err after the
 * read ("" if none).  Returns 0, SAFETY_BAD_DATA or FR_ESAFETY. */
int  safety_watch(struct safety_watch *w, const struct frame *f, int measuring,
		  const char *note, safety_event_fn ev, void *user,
		  char *err, size_t errlen);

#endif
