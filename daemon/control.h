/* control.h -- fracrigd's control socket: a UNIX stream socket speaking
 * line-delimited JSON (one request object per line, one reply object per
 * line; README.md "The daemon" documents the commands).
 *
 * The socket file is created with mode 0660, so only its owner and its
 * group may connect (the kernel checks the file's permissions on connect);
 * there is no TCP port.  Requests are validated here before the handler
 * sees them: a line longer than CTL_MAX_LINE bytes, bad JSON, a request that
 * is not an object or has no string "cmd" gets an error reply
 * {"ok":false,"error":"..."}; an oversized line also closes the
 * connection, since the rest of it cannot be framed.  Nothing a client
 * sends can crash the daemon.
 *
 * The server is non-blocking and owns no loop: ctl_pollfds lists its
 * descriptors for the caller's poll(), ctl_process handles what poll
 * reported.  A client asking to watch (ctl_watch) receives ctl_broadcast
 * messages; a watcher that does not read (more than CTL_MAX_OUT bytes
 * queued) is dropped rather than let it hold the daemon's memory.
 *
 * No client can lock the others out: a client that has sent no complete
 * request for CTL_IDLE_TIMEOUT seconds (watchers excepted: they only
 * listen) is dropped, and so is one whose request line is not finished
 * CTL_REQUEST_TIMEOUT seconds after its first byte.  When every slot is
 * taken, a new connection evicts the client idle the longest (non-watchers
 * before watchers; never one accepted in the same pass), so `abort` and
 * `status` always get through.  The timeouts are checked by ctl_pollfds,
 * which the caller's loop runs at least once a second.
 *
 * Ownership: ctl_open allocates, ctl_close frees and unlinks the socket
 * (accepts NULL).  ctl_open removes an old file at the path only if it is
 * a socket nobody listens on (a dead daemon's); anything else there is
 * refused, never removed.  ctl_close unlinks the path only if it is still
 * the socket this server bound.  The handler returns a new jansson reference or NULL for
 * "unknown command"; the server sends and frees it. */
#ifndef FR_CONTROL_H
#define FR_CONTROL_H

#include <poll.h>
#include <stddef.h>
#include <jansson.h>

/* bytes per request line, the newline (and a CR before it) not counted.
 * A start request carries the recipe's text (fracrigd opens no file a
 * client names), so the limit holds any recipe with room to spare. */
#define CTL_MAX_LINE    65536
#define CTL_MAX_CLIENTS 32
#define CTL_IDLE_TIMEOUT    60.0   /* s without a complete request */
#define CTL_REQUEST_TIMEOUT 10.0   /* s from a line's first byte to its newline */
#define CTL_MAX_OUT     (1 << 20)  /* bytes queued for one client */

struct ctl;

typedef json_t *(*ctl_handler)(void *user, struct ctl *s, int client,
			       const char *cmd, json_t *req);

int  ctl_open(struct ctl **out, const char *path, ctl_handler fn, void *user,
	      char *err, size_t errlen);
void ctl_close(struct ctl *s);

/* Drop the clients past their timeouts, then fill up to n pollfds;
 * returns how many. */
size_t ctl_pollfds(struct ctl *s, struct pollfd *pfd, size_t n);
/* Handle the events poll reported in pfd[0..n) (as filled by ctl_pollfds). */
void ctl_process(struct ctl *s, const struct pollfd *pfd, size_t n);

/* Mark a client as a watcher of broadcasts. */
void ctl_watch(struct ctl *s, int client);
/* Send msg (not consumed) as one line to every watcher. */
void ctl_broadcast(struct ctl *s, const json_t *msg);
/* How many clients watch; how many are connected. */
int  ctl_watchers(const struct ctl *s);
int  ctl_clients(const struct ctl *s);
/* The server's clock for the timeouts (monotonic seconds by default; a
 * test sets its own so that it never has to sleep). */
void ctl_set_clock(struct ctl *s, double (*now)(void));

/* Parse one request line (no newline) of n bytes: 0 and *req (a new
 * object with a string "cmd"), or FR_EPARSE/FR_ERANGE with err. */
int  ctl_parse_request(const char *line, size_t n, json_t **req,
		       char *err, size_t errlen);
/* {"ok":false,"error":msg}, a new reference. */
json_t *ctl_error(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

#endif
