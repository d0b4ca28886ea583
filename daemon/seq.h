/* seq.h -- the sequencer: one test, tick by tick.
 *
 *   PREPARE    temperature, back pressure and ramp rate written, the pump
 *              stopped and the fines route closed; waits until the
 *              temperature is within 0.5 K of its set point (timeout: the
 *              recipe's stability timeout, then the test aborts)
 *   RAMP       a stage begins: stress set point, the stage's flow (once the
 *              pump runs), fines route closed: the ramp runs on clean brine;
 *              waits until the measured stress is within 1 % (or 50 kPa) of
 *              the target; if the jack has not got there within twice the
 *              recipe ramp's time plus the stability timeout, the test
 *              aborts.  At stress (t_at_stress): the pump starts if it was
 *              stopped (the first stage, or the first after a restart: the
 *              closure goes on before the brine, as in the lab's procedure,
 *              so no pack is pushed by a flow with no closure holding it),
 *              and the fines (container charged, stirrer on, route through
 *              the container) when the stage has fines, so the fines meet
 *              the stage's closure, never a jack still ramping
 *   STABILIZE  (after the flow is within 2 % if the pump has just started;
 *              the stability timeout bounds that wait, then the test aborts)
 *              dp drift over the last stability window (reduce_drift) below
 *              the recipe's threshold, or the stability timeout (flagged)
 *   MEASURE    the window [max(t_stable, t_at_stress + hold - measure),
 *              + measure]: the stage has held at least `hold` at stress and
 *              the window follows stability; at its end the stage is reduced
 *              (reduce_window) and its result stored; a window that
 *              cannot be reduced makes the stage 'failed' (an event says
 *              why) and the recipe's on_failed_stage decides: the next
 *              stage, or UNLOAD and a failed test (seq_failed)
 *   UNLOAD     after the last stage: fines route closed, stirrer and pump
 *              stopped, stress ramped to zero; done below 0.5 MPa
 *   DONE / ABORTED
 *   PAUSED     (seq_pause, from RAMP, STABILIZE or MEASURE) the stress set
 *              point is held; the pump rate ramps down linearly to zero
 *              over the configured ramp-down, then the stirrer stops and
 *              the route closes
 *   RESUMING   (seq_resume) the stage's flow is written again if the pump
 *              had started, and the fines route re-opened if the stage had
 *              reached its stress; once the flow is within 2 % (at once
 *              with the pump not yet started) the stage goes back to
 *              RAMP (if it was paused there) or to a fresh STABILIZE: a
 *              measurement never spans a pause.  Timeout: the stability
 *              timeout, then the test aborts
 * Rate step-down (recipe rate_step_at > 0; off by default): in RAMP,
 * STABILIZE or MEASURE, with the pump running, a frame whose dp is above
 * rate_step_at x max_dp, or would be 2 ticks ahead at the present growth
 * of dp/Q (a pack plugging as its fines arrive), lowers the rate to
 * rate_step_factor of itself, never below rate_min, with a "rate" event.
 * A flow still coming up after a pump start counts; one still falling
 * after a step waits for the new rate's dp unless dp rises past its value
 * at that step;
 * at stress the stage restarts its stability wait once the new flow is
 * established (a window never spans two rates).  The stage row's
 * flow_target is the rate measured at, and later stages keep the lowered
 * rate.  At rate_min it warns once and does nothing more; a dp that
 * passes max_dp within one tick still stops the test (the frame check
 * comes first).
 * Restart after a crash (seq_restart_at, before the first tick): the test
 * goes through PREPARE again (pump stopped), then starts stage k afresh
 * (ramp, pump and fines at stress, a fresh stability wait, measure);
 * stages before k keep their stored results.
 * k == n_stages goes straight to UNLOAD.
 * Every state change, stage and warning is an event row.  A safety
 * violation, a driver error or seq_abort puts the rig in its safe state
 * (safety.h) in the same tick and ends the test ABORTED.
 *
 * The caller owns the loop and the clock: seq_tick(t) reads one frame from
 * the driver, stamps it with test time t, stores it, checks it, and writes
 * whatever the state calls for; the caller then ends the tick (clock_tick).
 * This keeps the sequencer usable from `fracrig run` and from a daemon's
 * poll loop alike.
 *
 * Ownership: seq_new borrows the recipe, config, driver and store (they must
 * outlive the sequencer) and allocates the stage's frame buffer once, sized
 * from the stability and measurement windows (never from the hold, so a
 * long hold costs no memory); FR_ERANGE for windows of more than
 * RECIPE_WINDOW_TICKS_MAX ticks.  seq_free releases it (accepts NULL). */
#ifndef FR_SEQ_H
#define FR_SEQ_H

#include <stddef.h>
#include <stdint.h>
#include "driver.h"
#include "recipe.h"
#include "rigconf.h"
#include "store.h"

enum seq_state {
	SEQ_PREPARE = 0, SEQ_RAMP, SEQ_STABILIZE, SEQ_MEASURE, SEQ_UNLOAD,
	SEQ_DONE, SEQ_ABORTED,
	/* Appended: the numbers are stored in frame.state. */
	SEQ_PAUSED, SEQ_RESUMING
};

struct seq;

/* Called when a stage has been reduced (r) or has ended without a result
 * (r == NULL). */
typedef void (*seq_stage_fn)(void *user, const struct store_stage *st,
			     const struct store_result *r, size_t n_stages);

int  seq_new(struct seq **out, const struct recipe *r, const struct rigconf *c,
	     struct drv *d, struct store *st, int64_t test_id,
	     char *err, size_t errlen);
void seq_free(struct seq *s);
void seq_on_stage(struct seq *s, seq_stage_fn fn, void *user);

/* One tick at test time t.  Returns 0 while the test goes on or has just
 * finished (see seq_state), or < 0 when it was aborted this tick
 * (seq_reason says why). */
int  seq_tick(struct seq *s, double t);

/* Abort from outside (signal, operator): safe state, event, ABORTED. */
void seq_abort(struct seq *s, double t, const char *why);

/* Pause at test time t, ramping the pump down over rampdown seconds (0:
 * at once).  FR_ESTATE (err says why) unless the state is RAMP, STABILIZE
 * or MEASURE.  The pause is an event; a driver error is returned and the
 * test aborted as in seq_tick. */
int  seq_pause(struct seq *s, double t, double rampdown, char *err, size_t errlen);
/* Resume a paused test: FR_ESTATE unless PAUSED.  An event. */
int  seq_resume(struct seq *s, double t, char *err, size_t errlen);
/* Before the first tick: continue a test that was interrupted (a crash, a
 * kill) at stage k, with tick numbers from next_tick on.  FR_ESTATE after
 * the first tick or for k > n_stages. */
int  seq_restart_at(struct seq *s, size_t k, int64_t next_tick, char *err, size_t errlen);

/* A recording (an import, a replay of one) that ends in UNLOAD, after the
 * last stage was measured: every stage has its result, only the unload was
 * not recorded.  Writes `why` as an event and ends the test DONE.
 * FR_ESTATE (nothing done) unless the state is UNLOAD. */
int  seq_end_unrecorded(struct seq *s, double t, const char *why);

/* The reduction parameters of a stage of recipe r on rig c: the ones
 * seq uses, so that a re-reduction (replay.h) computes the same numbers. */
struct reduce_params;
void seq_reduce_params(const struct recipe *r, const struct rigconf *c,
		       struct reduce_params *p);

/* Called for every event row the sequencer writes (the daemon's watchers). */
typedef void (*seq_event_fn)(void *user, double t, const char *level,
			     const char *kind, const char *msg);
void seq_on_event(struct seq *s, seq_event_fn fn, void *user);

enum seq_state seq_state(const struct seq *s);
const char    *seq_state_name(enum seq_state st);
const char    *seq_reason(const struct seq *s);   /* "" unless aborted or failed */
/* Where the test is, as an abort names it: "stage 2/5 (ramp at 9 MPa)", or
 * the state's name outside a stage ("prepare").  snprintf's contract: the
 * length it wanted, buf always terminated when n > 0. */
size_t         seq_where(const struct seq *s, char *buf, size_t n);
int64_t        seq_ticks(const struct seq *s);     /* frames stored */
size_t         seq_stage_index(const struct seq *s);
/* The last frame read (NULL before the first tick). */
const struct frame *seq_last_frame(const struct seq *s);
/* The current stage as stored (its times and status). */
const struct store_stage *seq_stage(const struct seq *s);
/* Result of the last reduced stage (NULL if none yet). */
const struct store_result *seq_last_result(const struct seq *s);
/* 1 when a stage could not be reduced and the recipe's on_failed_stage is
 * stop: the sequencer unloads and reaches DONE, but the test did not
 * complete (seq_reason names the stage and why). */
int            seq_failed(const struct seq *s);

#endif
