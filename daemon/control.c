/* control.c -- the control socket: accept, frame lines, validate, reply. */
#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>
#include "control.h"
#include "cmd.h"
#include "err.h"
#include "util.h"

struct client {
	int    fd;                      /* -1: free slot */
	int    watch;
	size_t nin;
	/* A whole line of CTL_MAX_LINE bytes with its CR LF, and a NUL. */
	char   in[CTL_MAX_LINE + 3];
	char  *out;                     /* queued reply bytes */
	size_t nout, cap;
	int    closing;                 /* close once out is sent */
	double t_active;                /* accepted, or last whole request */
	double t_line;                  /* first byte of the unfinished line */
	unsigned pass;                  /* ctl_process pass that accepted it */
};

struct ctl {
	int           fd;
	char          path[sizeof(((struct sockaddr_un *)0)->sun_path)];
	dev_t         dev;              /* the socket file we bound */
	ino_t         ino;
	ctl_handler   fn;
	void         *user;
	double      (*now)(void);
	unsigned      pass;
	struct client c[CTL_MAX_CLIENTS];
};

void
ctl_set_clock(struct ctl *s, double (*now)(void))
{
	s->now = now != NULL ? now : fr_mono_s;
}

json_t *
ctl_error(const char *fmt, ...)
{
	char msg[FR_ERRLEN];
	va_list ap;

	va_start(ap, fmt);
	vsnprintf(msg, sizeof msg, fmt, ap);
	va_end(ap);
	return json_pack("{s:b, s:s}", "ok", 0, "error", msg);
}

int
ctl_parse_request(const char *line, size_t n, json_t **req, char *err, size_t errlen)
{
	json_error_t je;
	json_t *j, *cmd;

	*req = NULL;
	if (n > CTL_MAX_LINE) {
		snprintf(err, errlen, "request line longer than %d bytes", CTL_MAX_LINE);
		return FR_ERANGE;
	}
	j = json_loadb(line, n, JSON_REJECT_DUPLICATES | JSON_DECODE_ANY, &je);
	if (j == NULL) {
		snprintf(err, errlen, "bad JSON at column %d: %s", je.column, je.text);
		return FR_EPARSE;
	}
	if (!json_is_object(j)) {
		snprintf(err, errlen, "a request is a JSON object, e.g. {\"cmd\":\"status\"}");
		json_decref(j);
		return FR_EPARSE;
	}
	cmd = json_object_get(j, "cmd");
	if (!json_is_string(cmd)) {
		snprintf(err, errlen, "a request needs a string \"cmd\", e.g. {\"cmd\":\"status\"}");
		json_decref(j);
		return FR_EPARSE;
	}
	*req = j;
	return 0;
}

static int
nonblock(int fd)
{
	int fl = fcntl(fd, F_GETFL);

	if (fl < 0 || fcntl(fd, F_SETFL, fl | O_NONBLOCK) < 0 ||
	    fcntl(fd, F_SETFD, FD_CLOEXEC) < 0)
		return -1;
	return 0;
}

/* What is at path may go only if it is a socket nobody listens on: a dead
 * daemon's.  A regular file (a database, a config a typo pointed at) or a
 * live server's socket is refused and left alone.  0 when the path is free
 * now. */
static int
clear_stale(const char *path, const struct sockaddr_un *sa, char *err, size_t errlen)
{
	struct stat sb;
	int fd, rc;

	if (lstat(path, &sb) < 0) {
		if (errno == ENOENT)
			return 0;
		snprintf(err, errlen, "control socket '%s': %s", path, strerror(errno));
		return FR_EIO;
	}
	if (!S_ISSOCK(sb.st_mode)) {
		snprintf(err, errlen, "control socket '%s': the path exists and is not a socket "
			 "(refusing to remove it; check [daemon] socket or --socket)", path);
		return FR_EINVAL;
	}
	if ((fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0)) < 0) {
		snprintf(err, errlen, "control socket '%s': %s", path, strerror(errno));
		return FR_EIO;
	}
	rc = connect(fd, (const struct sockaddr *)sa, sizeof *sa);
	close(fd);
	if (rc == 0 || errno == EAGAIN || errno == EINPROGRESS) {
		snprintf(err, errlen, "control socket '%s': another server is listening on it "
			 "(a second fracrigd with another lock file?)", path);
		return FR_ESTATE;
	}
	if (unlink(path) < 0 && errno != ENOENT) {
		snprintf(err, errlen, "control socket '%s': cannot remove the stale socket: %s",
			 path, strerror(errno));
		return FR_EIO;
	}
	return 0;
}

int
ctl_open(struct ctl **out, const char *path, ctl_handler fn, void *user,
	 char *err, size_t errlen)
{
	struct sockaddr_un sa;
	struct ctl *s;
	int rc = FR_EIO;

	*out = NULL;
	if ((s = calloc(1, sizeof *s)) == NULL) {
		snprintf(err, errlen, "out of memory for the control socket");
		return FR_ENOMEM;
	}
	s->fd = -1;
	for (int i = 0; i < CTL_MAX_CLIENTS; i++)
		s->c[i].fd = -1;
	s->fn = fn;
	s->user = user;
	s->now = fr_mono_s;
	memset(&sa, 0, sizeof sa);
	sa.sun_family = AF_UNIX;
	if (strlen(path) >= sizeof sa.sun_path) {
		snprintf(err, errlen, "control socket '%s': path longer than %zu bytes", path,
			 sizeof sa.sun_path - 1);
		rc = FR_EINVAL;
		goto fail;
	}
	memcpy(sa.sun_path, path, strlen(path) + 1);
	memcpy(s->path, path, strlen(path) + 1);
	if ((s->fd = socket(AF_UNIX, SOCK_STREAM, 0)) < 0 || nonblock(s->fd) < 0)
		goto syserr;
	if ((rc = clear_stale(path, &sa, err, errlen)) < 0)
		goto fail;
	rc = FR_EIO;
	{
		/* Created 0660 from the start: no window in which anyone may
		 * connect. */
		mode_t old = umask(0117);
		int b = bind(s->fd, (struct sockaddr *)&sa, sizeof sa);
		umask(old);
		if (b < 0)
			goto syserr;
	}
	{
		struct stat sb;
		if (stat(path, &sb) < 0)
			goto syserr;
		s->dev = sb.st_dev;
		s->ino = sb.st_ino;
	}
	if (chmod(path, 0660) < 0 || listen(s->fd, 64) < 0)
		goto syserr;
	*out = s;
	return 0;
syserr:
	snprintf(err, errlen, "control socket '%s': %s", path, strerror(errno));
fail:
	if (s->fd >= 0)
		close(s->fd);
	free(s);
	return rc;
}

static void
drop(struct client *c)
{
	if (c->fd >= 0)
		close(c->fd);
	free(c->out);
	memset(c, 0, sizeof *c);
	c->fd = -1;
}

void
ctl_close(struct ctl *s)
{
	if (s == NULL)
		return;
	for (int i = 0; i < CTL_MAX_CLIENTS; i++)
		drop(&s->c[i]);
	if (s->fd >= 0) {
		struct stat sb;
		close(s->fd);
		/* Only the socket we bound: if something else now sits at the
		 * path, it is not ours to remove. */
		if (lstat(s->path, &sb) == 0 && S_ISSOCK(sb.st_mode) && sb.st_dev == s->dev &&
		    sb.st_ino == s->ino)
			unlink(s->path);
	}
	free(s);
}

/* Say why (best effort: the client may not read) and hang up. */
static void
kick(struct client *c, const char *why)
{
	json_t *j = ctl_error("%s", why);
	char *txt = j != NULL ? json_dumps(j, JSON_COMPACT | JSON_ENSURE_ASCII) : NULL;

	if (txt != NULL) {
		size_t n = strlen(txt);
		txt[n] = '\n';   /* json_dumps's NUL becomes the line end */
		(void)send(c->fd, txt, n + 1, MSG_NOSIGNAL | MSG_DONTWAIT);
	}
	free(txt);
	json_decref(j);
	drop(c);
}

/* The timeouts: a silent client and a half-sent line do not hold a slot. */
static void
expire(struct ctl *s)
{
	double now = s->now();
	char why[128];

	for (int i = 0; i < CTL_MAX_CLIENTS; i++) {
		struct client *c = &s->c[i];
		if (c->fd < 0)
			continue;
		if (c->nin > 0 && now - c->t_line > CTL_REQUEST_TIMEOUT) {
			snprintf(why, sizeof why, "request line not finished within %.0f s",
				 CTL_REQUEST_TIMEOUT);
			kick(c, why);
		} else if (!c->watch && now - c->t_active > CTL_IDLE_TIMEOUT) {
			snprintf(why, sizeof why, "no request for %.0f s: closing", CTL_IDLE_TIMEOUT);
			kick(c, why);
		}
	}
}

size_t
ctl_pollfds(struct ctl *s, struct pollfd *pfd, size_t n)
{
	size_t k = 0;

	expire(s);
	if (n == 0)
		return 0;
	pfd[k].fd = s->fd;
	pfd[k].events = POLLIN;
	pfd[k++].revents = 0;
	for (int i = 0; i < CTL_MAX_CLIENTS && k < n; i++) {
		const struct client *c = &s->c[i];
		if (c->fd < 0)
			continue;
		pfd[k].fd = c->fd;
		pfd[k].events = (c->closing ? 0 : POLLIN) | (c->nout > 0 ? POLLOUT : 0);
		pfd[k++].revents = 0;
	}
	return k;
}

/* Queue bytes for a client; a client that lets CTL_MAX_OUT pile up is
 * dropped. */
static int
queue(struct client *c, const char *p, size_t n)
{
	if (c->nout + n > CTL_MAX_OUT) {
		drop(c);
		return -1;
	}
	if (c->nout + n > c->cap) {
		size_t cap = c->cap ? c->cap : 4096;
		char *q;
		while (cap < c->nout + n)
			cap *= 2;
		if ((q = realloc(c->out, cap)) == NULL) {
			drop(c);
			return -1;
		}
		c->out = q;
		c->cap = cap;
	}
	memcpy(c->out + c->nout, p, n);
	c->nout += n;
	return 0;
}

static void
send_json(struct client *c, const json_t *j)
{
	char *txt;

	if (j == NULL || c->fd < 0)
		return;
	if ((txt = json_dumps(j, JSON_COMPACT | JSON_ENSURE_ASCII)) == NULL)
		return;
	if (queue(c, txt, strlen(txt)) == 0)
		(void)queue(c, "\n", 1);
	free(txt);
}

static void
flush_out(struct client *c)
{
	while (c->nout > 0) {
		ssize_t w = send(c->fd, c->out, c->nout, MSG_NOSIGNAL);
		if (w < 0) {
			if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)
				return;
			drop(c);
			return;
		}
		memmove(c->out, c->out + w, c->nout - (size_t)w);
		c->nout -= (size_t)w;
	}
	if (c->closing)
		drop(c);
}

static void
request(struct ctl *s, int i, const char *line, size_t n)
{
	struct client *c = &s->c[i];
	char err[FR_ERRLEN];
	json_t *req = NULL, *rep;

	while (n > 0 && line[n - 1] == '\r')
		n--;
	if (n == 0)
		return;
	if (ctl_parse_request(line, n, &req, err, sizeof err) < 0) {
		rep = ctl_error("%s", err);
	} else {
		const char *cmd = json_string_value(json_object_get(req, "cmd"));
		rep = s->fn(s->user, s, i, cmd, req);
		if (rep == NULL) {
			char names[256];

			rep = ctl_error("unknown command '%.64s' (expected %s)", cmd,
					ctl_cmd_list(names, sizeof names));
		}
	}
	send_json(c, rep);
	json_decref(rep);
	json_decref(req);
}

static void
readable(struct ctl *s, int i)
{
	struct client *c = &s->c[i];
	ssize_t r;

	r = recv(c->fd, c->in + c->nin, sizeof c->in - 1 - c->nin, 0);
	if (r == 0 || (r < 0 && errno != EAGAIN && errno != EINTR)) {
		drop(c);
		return;
	}
	if (r < 0)
		return;
	if (c->nin == 0)
		c->t_line = s->now();
	c->nin += (size_t)r;
	for (;;) {
		char *nl = memchr(c->in, '\n', c->nin);
		size_t len;
		if (nl == NULL)
			break;
		len = (size_t)(nl - c->in);
		request(s, i, c->in, len);
		if (c->fd < 0)
			return;
		c->t_active = s->now();
		c->t_line = c->t_active;        /* for what follows the line */
		memmove(c->in, nl + 1, c->nin - len - 1);
		c->nin -= len + 1;
	}
	if (c->nin >= sizeof c->in - 1) {
		json_t *rep = ctl_error("request line longer than %d bytes", CTL_MAX_LINE);
		send_json(c, rep);
		json_decref(rep);
		c->nin = 0;
		c->closing = 1;
	}
}

/* Accept one pending connection; 0 when there was none. */
static int
accept_one(struct ctl *s)
{
	int fd = accept(s->fd, NULL, NULL);

	if (fd < 0)
		return 0;
	if (nonblock(fd) < 0) {
		close(fd);
		return 1;
	}
	for (int i = 0; i < CTL_MAX_CLIENTS; i++) {
		if (s->c[i].fd < 0) {
			memset(&s->c[i], 0, sizeof s->c[i]);
			s->c[i].fd = fd;
			s->c[i].t_active = s->now();
			s->c[i].pass = s->pass;
			return 1;
		}
	}
	{
		/* Every slot taken: the client idle the longest gives its slot
		 * up, so that an operator's abort always gets through.  Not one
		 * accepted in this pass: it has not had its chance to speak. */
		struct client *v = NULL;
		for (int i = 0; i < CTL_MAX_CLIENTS; i++) {
			struct client *c = &s->c[i];
			if (c->pass == s->pass)
				continue;
			if (v == NULL || (v->watch && !c->watch) ||
			    (v->watch == c->watch && c->t_active < v->t_active))
				v = c;
		}
		if (v != NULL) {
			kick(v, "evicted: every slot was taken and this client was idle the longest");
			v->fd = fd;
			v->t_active = s->now();
			v->pass = s->pass;
			return 1;
		}
	}
	{
		static const char busy[] = "{\"ok\":false,\"error\":\"too many clients\"}\n";
		(void)send(fd, busy, sizeof busy - 1, MSG_NOSIGNAL);
	}
	close(fd);
	return 1;
}

void
ctl_process(struct ctl *s, const struct pollfd *pfd, size_t n)
{
	s->pass++;
	for (size_t k = 0; k < n; k++) {
		if (pfd[k].revents == 0)
			continue;
		if (pfd[k].fd == s->fd) {
			/* All that are pending, within reason: a burst of
			 * connections must not overflow the backlog. */
			for (int i = 0; i < 2 * CTL_MAX_CLIENTS && accept_one(s); i++)
				;
			continue;
		}
		for (int i = 0; i < CTL_MAX_CLIENTS; i++) {
			struct client *c = &s->c[i];
			/* One accepted in this pass may have reused the number
			 * of a descriptor closed in it: pfd is not about it. */
			if (c->fd != pfd[k].fd || c->pass == s->pass)
				continue;
			if (pfd[k].revents & POLLIN)
				readable(s, i);
			if (c->fd >= 0 && (pfd[k].revents & (POLLERR | POLLHUP | POLLNVAL)) &&
			    !(pfd[k].revents & POLLIN))
				drop(c);
			break;
		}
	}
	for (int i = 0; i < CTL_MAX_CLIENTS; i++)
		if (s->c[i].fd >= 0 && (s->c[i].nout > 0 || s->c[i].closing))
			flush_out(&s->c[i]);
}

void
ctl_watch(struct ctl *s, int client)
{
	if (client >= 0 && client < CTL_MAX_CLIENTS)
		s->c[client].watch = 1;
}

int
ctl_clients(const struct ctl *s)
{
	int n = 0;

	for (int i = 0; i < CTL_MAX_CLIENTS; i++)
		n += s->c[i].fd >= 0;
	return n;
}

int
ctl_watchers(const struct ctl *s)
{
	int n = 0;

	for (int i = 0; i < CTL_MAX_CLIENTS; i++)
		n += s->c[i].fd >= 0 && s->c[i].watch;
	return n;
}

void
ctl_broadcast(struct ctl *s, const json_t *msg)
{
	for (int i = 0; i < CTL_MAX_CLIENTS; i++) {
		if (s->c[i].fd >= 0 && s->c[i].watch) {
			send_json(&s->c[i], msg);
			if (s->c[i].fd >= 0)
				flush_out(&s->c[i]);
		}
	}
}
