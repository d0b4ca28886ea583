/* deliver.h -- the daemon's outbox sender, inside the daemon's poll loop.
 *
 * fracrigd must never hold a tick back for the network, so reports are not
 * sent with upload_post (which blocks for up to the request timeout): one
 * transfer at a time runs on the libcurl multi interface, whose sockets and
 * timer join the daemon's own poll().  The loop does, each pass:
 *
 *     n  = ctl_pollfds(...);
 *     n += deliver_pollfds(d, pfd + n, DELIVER_MAX_FDS);
 *     poll(pfd, n, deliver_timeout(d, loop_timeout_ms));
 *     ... ctl_process(...);
 *     deliver_process(d, pfd + n_ctl, n - n_ctl);
 *
 * deliver_process does only non-blocking work: libcurl's socket actions,
 * one small indexed query of the outbox at most about once a second when
 * nothing is in flight (new rows come from the test's finishing
 * transaction), and one row update when a transfer ends.
 *
 * State lives in the outbox rows (attempts, next attempt as Unix time, last
 * error; upload_record), so backoff and the server's Retry-After hold
 * across a restart or a kill -9: a new daemon sends nothing before the row
 * is due.  A transfer cut off by a crash leaves its row pending and is sent
 * again with the same Idempotency-Key, so a server honouring the key keeps
 * one copy.
 *
 * Every function accepts d == NULL (no [upload] url): no fds, the caller's
 * timeout unchanged, nothing to do.
 *
 * Ownership: deliver_new allocates (it takes a reference to st, which must
 * outlive d), deliver_free frees and abandons a transfer in flight (its row
 * stays pending). */
#ifndef FR_DELIVER_H
#define FR_DELIVER_H

#include <poll.h>
#include <stddef.h>
#include <jansson.h>
#include "rigconf.h"
#include "store.h"

#define DELIVER_MAX_FDS 8       /* libcurl needs 1-2 per transfer (+ resolver) */

struct deliver;

/* *out = NULL and 0 when c has no [upload] url.  Else checks the upload
 * settings (upload_new: URL, token file) and returns 0 or FR_EINVAL / FR_EIO
 * / FR_ENOMEM with a one-line err. */
int    deliver_new(struct deliver **out, const struct rigconf *c, struct store *st,
		   char *err, size_t errlen);
void   deliver_free(struct deliver *d);

/* The fds libcurl waits on, at most max; returns how many were written. */
size_t deliver_pollfds(const struct deliver *d, struct pollfd *pfd, size_t max);
/* The poll timeout (ms) that honours both the caller's (-1 = none) and
 * libcurl's timer and the next row due. */
int    deliver_timeout(const struct deliver *d, int caller_ms);
/* After poll: pfd/n are what deliver_pollfds wrote (with revents). */
void   deliver_process(struct deliver *d, const struct pollfd *pfd, size_t n);
/* Look at the outbox on the next pass (a test just completed). */
void   deliver_kick(struct deliver *d);

/* {"url", "pending", "delivered", "failed", "in_flight", "next_attempt_in_s"
 * (null if none pending), "last_error"} for `fracrig status`; NULL if d is
 * NULL or the store cannot be read. */
json_t *deliver_status(struct deliver *d);

#endif
