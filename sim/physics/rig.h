/* rig.h -- the virtual rig: the instruments of sim/PHYSICS.md §8 around a
 * model of the cell at any physics tier (tier.h; rig_new: the one the
 * scene's [numerics] fidelity names, the default for auto or a tier not
 * built).
 *
 *   jack      follows stress_sp under ramp_sp (capped by a jack maximum rate)
 *             with a first-order lag and a force limit
 *   pump      flow_sp with 0.01 mL/min accuracy, a small lag, pulsation
 *             noise, delivered-volume integral, stalls above its pressure limit
 *   BPR       holds p_out at bpr_sp, never below 1 atm
 *   stirrer + fines container
 *             a write of fines_sp (re)prepares the container at that mass
 *             fraction; while route_sp = 1 the pump pushes brine through it
 *             and the well-stirred suspension washes out (c' = -Q c / V);
 *             when the stirrer stops the fines settle (Stokes) and delivery
 *             falls off
 *   oven      first-order lag of minutes toward temp_sp
 *   transducers
 *             dp, p_in, p_out: range, accuracy (%FS), resolution, seeded
 *             Gaussian noise, clamped at full scale with an over-range bit;
 *             two LVDTs resolving 1 um, each with its own small offset
 *
 * Time is the rig's own (rig_time), advanced only by rig_advance: the
 * in-process backend runs it on the virtual clock, `fracsim serve` on a
 * scaled wall clock.  All noise comes from one generator seeded by
 * rig_new's seed, so the same seed and the same calls give the same frames.
 *
 * The rig drives its tier by step (one per sub-step of at most 1 s, the
 * instruments' loads held over it) and observe, never by begin: it has no
 * stages, only set points.  So on the analytic tier each sub-step is a
 * closed-form stage of that length.
 *
 * Ownership: rig_new copies the scene and allocates; rig_free releases
 * (accepts NULL). */
#ifndef FR_RIG_H
#define FR_RIG_H

#include <stddef.h>
#include <stdint.h>
#include "channel.h"
#include "scene.h"
#include "cell.h"
#include "tier.h"

struct rig;

int  rig_new(struct rig **out, const struct scene *s, uint64_t seed,
	     char *err, size_t errlen);
/* The same on `tier` (a registered tier, or any complete ops table: the
 * rig's unit test hands in a fake).  The tier's own errors come back. */
int  rig_new_tier(struct rig **out, const struct scene *s,
		  const struct sim_tier_ops *tier, uint64_t seed, char *err,
		  size_t errlen);
void rig_free(struct rig *r);

/* Write a set point (a CHAN_SP channel), in SI.  FR_EINVAL for a PV channel
 * or a non-finite value; FR_ERANGE for a value the instrument cannot take
 * (negative flow, route not 0/1, ...), with the message naming the channel. */
int  rig_set(struct rig *r, enum chan c, double si, char *err, size_t errlen);

/* Advance the instruments and the cell by dt seconds (> 0). */
int  rig_advance(struct rig *r, double dt);

/* Read every channel as the instruments report it now (noise drawn here). */
void rig_read(struct rig *r, struct frame *f);

double rig_time(const struct rig *r);

/* Fault hooks, for fault injection (fracsim serve --faults).  A forced
 * pump stall (on != 0, until cleared) and a jack leak bleeding the piston
 * stress at rate Pa/s (0 clears).  While active they raise
 * STATUS_PUMP_STALL and STATUS_JACK_FAULT. */
void rig_fault_pump_stall(struct rig *r, int on);
void rig_fault_jack_leak(struct rig *r, double rate);
/* The tier's observables after the last sub-step (no instrument noise). */
void rig_observe(const struct rig *r, struct cell_obs *o);
/* The tier the rig drives (its ops: sim_tier_ops_of). */
struct sim_tier *rig_tier(const struct rig *r);

#endif
