/* fuzz_ctl_socket.c -- the control socket end to end: the input sent
 * byte for byte to a real server (ctl_open on a socket in a private
 * directory) by a real client, the server driven by ctl_pollfds and
 * ctl_process as fracrigd's loop does, its handler a stub ("watch" watches
 * and gets a broadcast; "status" answers; the rest are unknown commands);
 * then the client shuts its side and reads every reply until the server
 * closes.  A connection per input makes this the slow half of the control
 * socket's fuzzing; the parser alone is fuzz_ctl.c.
 *
 * Input: byte 0 is the mode, the rest is what the client sends.  Mode 'P'
 * pads the first line with leading blanks to exactly CTL_MAX_LINE bytes
 * (it must fit: it is answered as the unpadded line would be); mode 'L'
 * pads it to CTL_MAX_LINE + 2 bytes, past what the server can frame,
 * which it must refuse with an error and a close.  Any other mode sends
 * the rest as it is (the common, fast case: 64 KiB through a socket is
 * what makes a padded input slow).
 *
 * Properties: no sanitizer report; every reply line from the server is a
 * JSON object with a boolean "ok" (or a broadcast event); an overlong line
 * gets {"ok":false,...} first; the server never stalls (nothing to do for
 * a second with input unsent or the connection open is a failure). */
#include <errno.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>
#include <jansson.h>
#include "control.h"
#include "err.h"
#include "fuzz.h"

static struct ctl *srv;
static char sock_path[300];

static json_t *
handler(void *user, struct ctl *s, int client, const char *cmd, json_t *req)
{
	(void)user;
	(void)req;
	if (strcmp(cmd, "watch") == 0) {
		json_t *ev = json_pack("{s:s, s:s}", "event", "state", "cmd", cmd);
		ctl_watch(s, client);
		ctl_broadcast(s, ev);
		json_decref(ev);
		return json_pack("{s:b}", "ok", 1);
	}
	if (strcmp(cmd, "status") == 0)
		return json_pack("{s:b, s:s}", "ok", 1, "state", "idle");
	return NULL;
}

static void
close_srv(void)
{
	ctl_close(srv);
	srv = NULL;
}

int
LLVMFuzzerInitialize(int *argc, char ***argv)
{
	char err[FR_ERRLEN];

	(void)argc;
	(void)argv;
	snprintf(sock_path, sizeof sock_path, "%s/ctl.sock", fuzz_dir());
	if (ctl_open(&srv, sock_path, handler, NULL, err, sizeof err) < 0)
		fuzz_fail("ctl_open: %s", err);
	atexit(close_srv);
	return 0;
}

/* One reply line: a JSON object with a boolean "ok", or a broadcast. */
static int n_replies, first_ok;

static void
check_reply(const char *line, size_t n)
{
	json_error_t je;
	json_t *j = json_loadb(line, n, 0, &je);

	fuzz_debug("reply: %.*s", (int)(n > 200 ? 200 : n), line);
	if (j == NULL || !json_is_object(j) ||
	    (!json_is_boolean(json_object_get(j, "ok")) && json_object_get(j, "event") == NULL))
		fuzz_fail("reply '%.*s' is not an object with a boolean ok", (int)(n > 200 ? 200 : n),
			  line);
	if (n_replies++ == 0)
		first_ok = json_is_true(json_object_get(j, "ok"));
	json_decref(j);
}

static void
converse(const uint8_t *data, size_t size)
{
	struct sockaddr_un sa = { .sun_family = AF_UNIX };
	static char in[1 << 21];
	size_t sent = 0, nin = 0;
	int fd, shut = 0, open_ = 1;

	memcpy(sa.sun_path, sock_path, strlen(sock_path) + 1);
	fd = socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
	if (fd < 0 || connect(fd, (struct sockaddr *)&sa, sizeof sa) < 0)
		fuzz_fail("connect %s: %s", sock_path, strerror(errno));
	while (open_) {
		struct pollfd pfd[CTL_MAX_CLIENTS + 2];
		size_t n = ctl_pollfds(srv, pfd, CTL_MAX_CLIENTS + 1);
		pfd[n].fd = fd;
		pfd[n].events = POLLIN | (sent < size ? POLLOUT : 0);
		pfd[n].revents = 0;
		int r = poll(pfd, n + 1, 1000);
		if (r < 0 && errno == EINTR)
			continue;
		if (r <= 0)
			fuzz_fail("control socket stalled (%zu of %zu bytes sent)", sent, size);
		ctl_process(srv, pfd, n);
		if (sent < size && (pfd[n].revents & POLLOUT)) {
			ssize_t w = send(fd, data + sent, size - sent, MSG_NOSIGNAL);
			if (w > 0)
				sent += (size_t)w;
			else if (w < 0 && errno != EAGAIN)
				sent = size;       /* the server closed: an oversized line */
		}
		if (sent == size && !shut) {
			shutdown(fd, SHUT_WR);
			shut = 1;
		}
		if (pfd[n].revents & (POLLIN | POLLHUP | POLLERR)) {
			ssize_t got = recv(fd, in + nin, sizeof in - nin, 0);
			if (got == 0 || (got < 0 && errno != EAGAIN)) {
				open_ = 0;
			} else if (got > 0) {
				nin += (size_t)got;
				char *p = in, *nl;
				while ((nl = memchr(p, '\n', nin - (size_t)(p - in))) != NULL) {
					check_reply(p, (size_t)(nl - p));
					p = nl + 1;
				}
				nin -= (size_t)(p - in);
				memmove(in, p, nin);
				if (nin == sizeof in)
					fuzz_fail("a reply line longer than %zu bytes", sizeof in);
			}
		}
	}
	if (nin > 0)
		fuzz_fail("the server closed in the middle of a reply line");
	close(fd);
	/* Let the server see the close before the next input connects. */
	for (int i = 0; i < 4; i++) {
		struct pollfd pfd[CTL_MAX_CLIENTS + 1];
		size_t n = ctl_pollfds(srv, pfd, CTL_MAX_CLIENTS + 1);
		if (n <= 1 || poll(pfd, n, 0) <= 0)
			break;
		ctl_process(srv, pfd, n);
	}
}

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static char msg[CTL_MAX_LINE + 2 + 65536];
	const uint8_t *body = data + 1;
	size_t nbody, first, pad = 0;
	uint8_t mode;

	if (srv == NULL)
		LLVMFuzzerInitialize(NULL, NULL);
	if (size < 1 || size - 1 > 65536)
		return 0;
	mode = data[0];
	nbody = size - 1;
	first = nbody;
	if (memchr(body, '\n', nbody) != NULL)
		first = (size_t)((const uint8_t *)memchr(body, '\n', nbody) - body);
	if (mode == 'P' && first < CTL_MAX_LINE)
		pad = CTL_MAX_LINE - first;
	else if (mode == 'L')
		pad = CTL_MAX_LINE + 2 - first;
	memset(msg, ' ', pad);
	memcpy(msg + pad, body, nbody);
	n_replies = 0;
	first_ok = 0;
	converse((const uint8_t *)msg, pad + nbody);
	if (mode == 'L' && (n_replies == 0 || first_ok))
		fuzz_fail("a line of %zu bytes was not refused", first + pad);
	return 0;
}
