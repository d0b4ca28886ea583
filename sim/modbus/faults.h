/* faults.h -- a timed fault schedule for `fracsim serve --faults FILE`.
 *
 *   [fault NAME]            one fault; NAME is free text
 *   kind     = drop | delay | exception | freeze | spike | dropout |
 *              pump_stall | jack_leak
 *   at       = 1.5 h        start, in simulated time since the first write
 *                           of a set point (a test's first tick), or
 *   after    = 500          start once that many of the reads it concerns
 *                           (below) have been answered since then: a
 *                           client's tick reads each block of registers
 *                           once, so after counts the client's ticks
 *                           (its test time), however far a loaded
 *                           machine makes it lag the served rig's time
 *   duration = 30 s         how long it lasts (simulated time), or
 *   reads    = 3            how many reads it lasts (give one of the two):
 *                           it ends once it has seen that many of the
 *                           requests it concerns, however slowly or fast
 *                           a client polls.  A window of simulated time
 *                           that a client starved by a loaded machine
 *                           steps over is never seen; a count always is.
 *                           The reads a fault concerns: drop, delay,
 *                           exception, pump_stall, jack_leak: those of its
 *                           device (of every device without one); freeze,
 *                           spike, dropout: those that cover its channel's
 *                           registers.  But a drop's reads counts the
 *                           connections it refuses (a dropped client
 *                           reconnects before it reads again)
 *   device   = daq          delay, exception: the instrument affected
 *                           (default every device); drop, pump_stall,
 *                           jack_leak: whose reads count (after, reads)
 *   channel  = dp           freeze, spike, dropout: the channel affected
 *   delay    = 0.5 s        delay: extra wall-clock time before each reply
 *                           (the gateway is one loop: every client waits)
 *   code     = 4            exception: the Modbus exception code (1..11,
 *                           default 4, server device failure); reads only
 *   value    = 50 kPa       spike: added to the reading (the channel's
 *                           dimension; a temperature in K); jack_leak:
 *                           bleed rate (0.5 MPa/min)
 *
 *   drop        every client connection is closed and new ones are shut at
 *               once, for the duration
 *   freeze      the channel's registers keep the value they had
 *   dropout     the channel reads "no reading" (NaN or the sentinel)
 *   pump_stall, jack_leak  act on the virtual rig (rig_fault_*)
 *
 * Errors are "<file>:<line>: ..." as for the register map, whose device
 * and channel names the schedule must use.  Caller-owned struct; no
 * allocation.  A schedule with counted faults holds their counts: the
 * server that serves it owns it (faults_count_* update it). */
#ifndef FR_FAULTS_H
#define FR_FAULTS_H

#include <stddef.h>
#include "regmap.h"

#define FAULTS_MAX 32

enum fault_kind {
	FAULT_DROP = 0, FAULT_DELAY, FAULT_EXCEPTION, FAULT_FREEZE, FAULT_SPIKE,
	FAULT_DROPOUT, FAULT_PUMP_STALL, FAULT_JACK_LEAK, FAULT__COUNT
};

struct fault {
	char            name[64];
	enum fault_kind kind;
	double          at, duration;  /* s, simulated */
	long            after;         /* > 0: starts after this many counted reads */
	long            reads;         /* > 0: lasts this many counted requests */
	long            before, seen;  /* counted so far, to the start and to the end
					* (the server's state) */
	int             device;        /* index into the map, -1: all */
	int             chan;          /* enum chan, -1: none */
	double          delay;         /* s, wall */
	int             code;
	double          value;         /* SI */
	char            value_text[48];/* as written, until the kind is known */
	int             value_line;
	int             line;
};

struct faults {
	size_t       n;
	struct fault f[FAULTS_MAX];
};

int  faults_load(struct faults *fs, const char *path, const struct regmap *m,
		 char *err, size_t errlen);
int  faults_parse(struct faults *fs, const char *path, const char *text,
		  const struct regmap *m, char *err, size_t errlen);
/* 1 while fault i is active at simulated time t: from its start (at, or
 * after its reads), for its duration or until it has counted its reads. */
int  faults_active(const struct faults *fs, size_t i, double t);
/* A read request of device dev (an index into m), registers addr ..
 * addr + n - 1 of table, was answered at simulated time t (with data or
 * an exception; t < 0, before the first write, counts nothing): every
 * counted fault it concerns counts it, towards its start or its end. */
void faults_count_read(struct faults *fs, const struct regmap *m, double t, int dev,
		       enum regmap_table table, int addr, int n);
/* A connection was refused at simulated time t: active counted drops
 * count it. */
void faults_count_refused(struct faults *fs, double t);
const char *fault_kind_name(enum fault_kind k);

#endif
