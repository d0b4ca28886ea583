/* clock.c -- virtual, wall and scaled test time. */
#include <errno.h>
#include <math.h>
#include "clock.h"

void
clock_start(struct fr_clock *c, enum clock_mode mode, double scale)
{
	c->mode = mode;
	c->scale = (mode == CLOCK_SCALED && scale > 0) ? scale : 1.0;
	c->t = 0;
	c->t_origin = 0;
	clock_gettime(CLOCK_MONOTONIC, &c->t0);
}

void
clock_start_at(struct fr_clock *c, enum clock_mode mode, double scale, double t0)
{
	clock_start(c, mode, scale);
	c->t = t0;
	c->t_origin = t0;
}

double
clock_due(const struct fr_clock *c, double dt)
{
	struct timespec now;
	double el;

	if (c->mode == CLOCK_VIRTUAL)
		return 0;
	clock_gettime(CLOCK_MONOTONIC, &now);
	el = (double)(now.tv_sec - c->t0.tv_sec) + (now.tv_nsec - c->t0.tv_nsec) * 1e-9;
	return (c->t + dt - c->t_origin) / c->scale - el;
}

/* A tick that ended more than one tick period late means the loop was
 * stalled (a loaded host, a stopped process).  Running the missed ticks
 * back to back would read one instant of the instruments several times,
 * label the readings a tick apart and count the stall as test time: on a
 * scaled clock a 20 s outage seen during such a burst lasted 61 ticks and
 * tripped the 60 s watchdog.  So the origin moves forward by the lateness
 * beyond one period: test time counts the ticks the loop really ran, and
 * never runs faster than its scale.  (Up to one period late is jitter,
 * made up by the next tick as before.) */
static void
rebase_if_late(struct fr_clock *c, double dt)
{
	double late, shift, whole;

	if (c->mode == CLOCK_VIRTUAL || !(dt > 0))
		return;
	late = -clock_due(c, 0);
	if (!(late > dt / c->scale))
		return;
	shift = late - dt / c->scale;
	whole = floor(shift);
	c->t0.tv_sec += (time_t)whole;
	c->t0.tv_nsec += (long)((shift - whole) * 1e9);
	if (c->t0.tv_nsec >= 1000000000L) {
		c->t0.tv_sec++;
		c->t0.tv_nsec -= 1000000000L;
	}
}

int
clock_step(struct fr_clock *c, struct drv *d, double dt)
{
	int rc = 0;

	if (d != NULL && d->virtual_time)
		rc = drv_advance(d, dt);
	if (rc == 0) {
		c->t += dt;
		rebase_if_late(c, dt);
	}
	return rc;
}

double
clock_now(const struct fr_clock *c)
{
	return c->t;
}

static void
sleep_until(const struct timespec *t0, double wall_s)
{
	struct timespec due = *t0;
	double whole = floor(wall_s);

	due.tv_sec += (time_t)whole;
	due.tv_nsec += (long)((wall_s - whole) * 1e9);
	if (due.tv_nsec >= 1000000000L) {
		due.tv_sec++;
		due.tv_nsec -= 1000000000L;
	}
	/* EINTR: a signal arrived; the caller's loop looks at its flags and
	 * calls again if it wants to keep going. */
	while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &due, NULL) == EINTR)
		return;
}

int
clock_tick(struct fr_clock *c, struct drv *d, double dt)
{
	int rc = 0;

	/* An in-process simulator is advanced by the tick on every clock; on
	 * wall and scaled clocks the tick also waits for its due time. */
	if (d != NULL && d->virtual_time)
		rc = drv_advance(d, dt);
	if (rc == 0 && c->mode != CLOCK_VIRTUAL)
		sleep_until(&c->t0, (c->t + dt - c->t_origin) / c->scale);
	if (rc == 0) {
		c->t += dt;
		rebase_if_late(c, dt);
	}
	return rc;
}
