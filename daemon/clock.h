/* clock.h -- the test's time base.
 *
 *   virtual   time moves only when the sequencer says a tick is over; the
 *             driver (an in-process simulator) is advanced by the tick, so a
 *             five-hour test runs as fast as the CPU allows
 *   wall      real instruments: each tick waits for the next multiple of
 *             the tick period on CLOCK_MONOTONIC (absolute sleeps, so no
 *             drift accumulates)
 *   scaled:N  a simulator served at N times real time: like wall, with
 *             every period divided by N; test time still counts in
 *             simulated seconds
 *
 * On wall and scaled clocks a tick that ends more than one period late
 * (the loop was stalled) moves the clock's origin forward instead of
 * leaving a backlog of ticks to run back to back: test time counts the
 * ticks that ran, each frame is read about one period after the last, and
 * test time never runs faster than the clock's scale.
 *
 * clock_now is test time in seconds, 0 at clock_start.  The struct is
 * caller-owned; nothing is allocated. */
#ifndef FR_CLOCK_H
#define FR_CLOCK_H

#include <time.h>
#include "rigconf.h"
#include "driver.h"

struct fr_clock {
	enum clock_mode mode;
	double scale;            /* test seconds per wall second (1 for wall) */
	double t;                /* test time of the current tick, s */
	struct timespec t0;      /* CLOCK_MONOTONIC at start (wall, scaled) */
	double t_origin;         /* test time at t0 (0, or a restart's) */
};

void   clock_start(struct fr_clock *c, enum clock_mode mode, double scale);
double clock_now(const struct fr_clock *c);

/* End the current tick of length dt (test seconds): advance a virtual-time
 * driver by dt (on any clock), and on wall and scaled clocks sleep until the
 * next tick is due.  Returns 0, or the driver's
 * error (its message in d->err). */
int    clock_tick(struct fr_clock *c, struct drv *d, double dt);

/* For a poll loop (fracrigd), which must not sleep inside a tick:
 * clock_start_at starts the clock with test time t0 now (a test resumed
 * after a restart goes on from its last committed frame); clock_due is the
 * wall time in seconds until a tick of length dt after the current one is
 * due (<= 0: due now; always 0 on the virtual clock); clock_step ends the
 * tick like clock_tick without sleeping. */
void   clock_start_at(struct fr_clock *c, enum clock_mode mode, double scale, double t0);
double clock_due(const struct fr_clock *c, double dt);
int    clock_step(struct fr_clock *c, struct drv *d, double dt);

#endif
