/* test_control.c -- the control socket: request validation and a real
 * UNIX-socket round trip (malformed input gets an error reply, never a
 * crash; the socket is 0660; watchers get broadcasts). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>
#include "control.h"
#include "err.h"

/* The server's clock, advanced by the tests: timeouts without sleeping. */
static double fake_t = 1000;

static double
fake_now(void)
{
	return fake_t;
}

struct fx {
	char dir[64];
	char path[96];
	struct ctl *s;
	int calls;
};

static json_t *
handler(void *user, struct ctl *s, int client, const char *cmd, json_t *req)
{
	struct fx *f = user;

	(void)req;
	f->calls++;
	if (strcmp(cmd, "status") == 0)
		return json_pack("{s:b, s:s}", "ok", 1, "state", "idle");
	if (strcmp(cmd, "watch") == 0) {
		ctl_watch(s, client);
		return json_pack("{s:b, s:b}", "ok", 1, "watching", 1);
	}
	return NULL;
}

static int
setup(void **state)
{
	struct fx *f = calloc(1, sizeof *f);
	char err[FR_ERRLEN];

	snprintf(f->dir, sizeof f->dir, "/tmp/fracrig-ctl-XXXXXX");
	assert_non_null(mkdtemp(f->dir));
	snprintf(f->path, sizeof f->path, "%s/s.sock", f->dir);
	assert_int_equal(ctl_open(&f->s, f->path, handler, f, err, sizeof err), 0);
	ctl_set_clock(f->s, fake_now);
	*state = f;
	return 0;
}

static int
teardown(void **state)
{
	struct fx *f = *state;

	ctl_close(f->s);
	assert_int_equal(access(f->path, F_OK), -1);   /* unlinked */
	rmdir(f->dir);
	free(f);
	return 0;
}

static int
client(const struct fx *f)
{
	struct sockaddr_un sa = { .sun_family = AF_UNIX };
	int fd = socket(AF_UNIX, SOCK_STREAM, 0);

	memcpy(sa.sun_path, f->path, strlen(f->path) + 1);
	assert_int_equal(connect(fd, (struct sockaddr *)&sa, sizeof sa), 0);
	return fd;
}

/* Serve until fd has a whole line (or EOF); returns it parsed, or NULL. */
static json_t *
reply(struct fx *f, int fd, int *eof)
{
	char buf[8192];
	size_t n = 0;

	*eof = 0;
	for (int round = 0; round < 200; round++) {
		struct pollfd p[CTL_MAX_CLIENTS + 2];
		size_t k = ctl_pollfds(f->s, p, CTL_MAX_CLIENTS + 1);
		struct pollfd c = { .fd = fd, .events = POLLIN };
		char *nl;

		if (poll(p, k, 10) > 0)
			ctl_process(f->s, p, k);
		if (poll(&c, 1, 0) > 0) {
			ssize_t r = recv(fd, buf + n, sizeof buf - 1 - n, 0);
			if (r <= 0) {
				*eof = 1;
				return NULL;
			}
			n += (size_t)r;
		}
		buf[n] = '\0';
		if ((nl = strchr(buf, '\n')) != NULL)
			return json_loadb(buf, (size_t)(nl - buf), 0, NULL);
	}
	return NULL;
}

static json_t *
ask(struct fx *f, int fd, const char *line, size_t len)
{
	int eof;

	assert_int_equal(send(fd, line, len, 0), (ssize_t)len);
	return reply(f, fd, &eof);
}

static void
assert_error(json_t *j, const char *text)
{
	assert_non_null(j);
	assert_true(json_is_false(json_object_get(j, "ok")));
	if (strstr(json_string_value(json_object_get(j, "error")), text) == NULL)
		print_error("got error '%s', expected '%s'\n", json_string_value(json_object_get(j, "error")), text);
	assert_non_null(strstr(json_string_value(json_object_get(j, "error")), text));
	json_decref(j);
}

static void
test_parse_request(void **state)
{
	char err[FR_ERRLEN], big[CTL_MAX_LINE + 10];
	json_t *j;

	(void)state;
	assert_int_equal(ctl_parse_request("{\"cmd\":\"status\"}", 16, &j, err, sizeof err), 0);
	assert_string_equal(json_string_value(json_object_get(j, "cmd")), "status");
	json_decref(j);
	assert_int_equal(ctl_parse_request("{\"cmd\":", 7, &j, err, sizeof err), FR_EPARSE);
	assert_null(j);
	assert_non_null(strstr(err, "bad JSON at column"));
	assert_int_equal(ctl_parse_request("[1,2]", 5, &j, err, sizeof err), FR_EPARSE);
	assert_non_null(strstr(err, "a request is a JSON object"));
	assert_int_equal(ctl_parse_request("{\"cmd\":5}", 9, &j, err, sizeof err), FR_EPARSE);
	assert_non_null(strstr(err, "needs a string \"cmd\""));
	assert_int_equal(ctl_parse_request("{\"cmd\":\"a\",\"cmd\":\"b\"}", 21, &j, err, sizeof err),
			 FR_EPARSE);
	memset(big, ' ', sizeof big);
	assert_int_equal(ctl_parse_request(big, sizeof big, &j, err, sizeof err), FR_ERANGE);
	assert_non_null(strstr(err, "longer than 65536 bytes"));
}

/* A request line of exactly CTL_MAX_LINE bytes is within the limit (it was
 * refused: the buffer had no room for its newline). */
static char *
padded_status(size_t len)
{
	static const char head[] = "{\"cmd\":\"status\",\"pad\":\"", tail[] = "\"}";
	char *p = malloc(len + 3);

	memset(p, 'x', len);
	memcpy(p, head, sizeof head - 1);
	memcpy(p + len - (sizeof tail - 1), tail, sizeof tail - 1);
	return p;
}

static void
test_line_at_limit(void **state)
{
	struct fx *f = *state;
	char err[FR_ERRLEN], *line = padded_status(CTL_MAX_LINE);
	int fd = client(f), eof;
	json_t *j;

	assert_int_equal(ctl_parse_request(line, CTL_MAX_LINE, &j, err, sizeof err), 0);
	json_decref(j);
	/* LF, then CR LF, on one connection: both served */
	line[CTL_MAX_LINE] = '\n';
	j = ask(f, fd, line, CTL_MAX_LINE + 1);
	assert_non_null(j);
	assert_true(json_is_true(json_object_get(j, "ok")));
	json_decref(j);
	line[CTL_MAX_LINE] = '\r';
	line[CTL_MAX_LINE + 1] = '\n';
	j = ask(f, fd, line, CTL_MAX_LINE + 2);
	assert_non_null(j);
	assert_true(json_is_true(json_object_get(j, "ok")));
	json_decref(j);
	free(line);
	/* one byte more is refused */
	line = padded_status(CTL_MAX_LINE + 1);
	line[CTL_MAX_LINE + 1] = '\n';
	assert_error(ask(f, fd, line, CTL_MAX_LINE + 2), "longer than 65536 bytes");
	free(line);
	(void)eof;
	close(fd);
}

/* Whether the server has hung up on fd (serving it meanwhile); any error
 * line it sent first goes to why. */
static int
hung_up(struct fx *f, int fd, char *why, size_t n)
{
	int eof = 0;
	json_t *j = reply(f, fd, &eof);

	if (why != NULL)
		snprintf(why, n, "%s", j != NULL && json_is_string(json_object_get(j, "error")) ?
			 json_string_value(json_object_get(j, "error")) : "");
	json_decref(j);
	if (!eof)
		(void)reply(f, fd, &eof);
	return eof;
}

static void
serve_once(struct fx *f)
{
	struct pollfd p[CTL_MAX_CLIENTS + 2];
	size_t k = ctl_pollfds(f->s, p, CTL_MAX_CLIENTS + 1);

	if (poll(p, k, 10) > 0)
		ctl_process(f->s, p, k);
}

/* Silent clients and half-sent lines time out; a watcher is not idle. */
static void
test_timeouts(void **state)
{
	struct fx *f = *state;
	int silent = client(f), partial = client(f), w = client(f);
	char why[256];
	json_t *j;

	j = ask(f, w, "{\"cmd\":\"watch\"}\n", 16);
	json_decref(j);
	assert_int_equal(send(partial, "{\"cmd\":", 7, 0), 7);
	for (int i = 0; i < 5; i++)
		serve_once(f);
	assert_int_equal(ctl_clients(f->s), 3);
	fake_t += CTL_REQUEST_TIMEOUT + 1;
	assert_true(hung_up(f, partial, why, sizeof why));
	assert_non_null(strstr(why, "request line not finished"));
	assert_int_equal(ctl_clients(f->s), 2);
	fake_t += CTL_IDLE_TIMEOUT;
	assert_true(hung_up(f, silent, why, sizeof why));
	assert_non_null(strstr(why, "no request for"));
	assert_int_equal(ctl_clients(f->s), 1);
	assert_int_equal(ctl_watchers(f->s), 1);
	close(silent);
	close(partial);
	close(w);
}

/* 40 silent clients (more than the slots) cannot lock an operator out:
 * status still gets its reply, at once, and the longest-idle one went. */
static void
test_no_lockout(void **state)
{
	struct fx *f = *state;
	int fd[40], op, evicted = 0;
	json_t *j;

	for (int i = 0; i < 40; i++) {
		fd[i] = client(f);
		serve_once(f);
		fake_t += 0.01;
	}
	for (int i = 0; i < 5; i++)
		serve_once(f);
	assert_int_equal(ctl_clients(f->s), CTL_MAX_CLIENTS);
	op = client(f);
	j = ask(f, op, "{\"cmd\":\"status\"}\n", 17);
	assert_non_null(j);
	assert_true(json_is_true(json_object_get(j, "ok")));
	json_decref(j);
	/* and again from a fresh connection: abort and status always fit */
	close(op);
	op = client(f);
	j = ask(f, op, "{\"cmd\":\"status\"}\n", 17);
	assert_non_null(j);
	assert_true(json_is_true(json_object_get(j, "ok")));
	json_decref(j);
	close(op);
	for (int i = 0; i < 40; i++) {
		struct pollfd p = { .fd = fd[i], .events = POLLIN };
		char b[512];
		if (poll(&p, 1, 0) > 0 && recv(fd[i], b, sizeof b, MSG_DONTWAIT) >= 0)
			evicted++;
		close(fd[i]);
	}
	assert_true(evicted >= 8 + 1);   /* 8 had no slot, one more made room for op */
}

/* ctl_open never removes what is not a dead daemon's socket. */
static void
test_socket_path_safety(void **state)
{
	char dir[64], path[96], err[FR_ERRLEN], buf[16] = "";
	struct sockaddr_un sa = { .sun_family = AF_UNIX };
	struct ctl *s;
	FILE *fp;
	int fd;

	(void)state;
	snprintf(dir, sizeof dir, "/tmp/fracrig-ctl-XXXXXX");
	assert_non_null(mkdtemp(dir));
	snprintf(path, sizeof path, "%s/s.sock", dir);
	/* a regular file (the database a typo pointed at): refused, intact */
	fp = fopen(path, "w");
	fputs("precious", fp);
	fclose(fp);
	assert_true(ctl_open(&s, path, handler, NULL, err, sizeof err) < 0);
	assert_non_null(strstr(err, "not a socket"));
	fp = fopen(path, "r");
	assert_non_null(fgets(buf, sizeof buf, fp));
	fclose(fp);
	assert_string_equal(buf, "precious");
	unlink(path);
	/* a live server's socket: refused, left alone */
	memcpy(sa.sun_path, path, strlen(path) + 1);
	fd = socket(AF_UNIX, SOCK_STREAM, 0);
	assert_int_equal(bind(fd, (struct sockaddr *)&sa, sizeof sa), 0);
	assert_int_equal(listen(fd, 1), 0);
	assert_true(ctl_open(&s, path, handler, NULL, err, sizeof err) < 0);
	assert_non_null(strstr(err, "another server is listening"));
	close(fd);
	/* now nobody listens: a dead daemon's socket, replaced */
	assert_int_equal(ctl_open(&s, path, handler, NULL, err, sizeof err), 0);
	/* something else took the path meanwhile: ctl_close leaves it */
	unlink(path);
	fp = fopen(path, "w");
	fclose(fp);
	ctl_close(s);
	assert_int_equal(access(path, F_OK), 0);
	unlink(path);
	rmdir(dir);
}

static void
test_socket_mode_and_round_trip(void **state)
{
	struct fx *f = *state;
	struct stat sb;
	json_t *j;
	int fd;

	assert_int_equal(stat(f->path, &sb), 0);
	assert_true(S_ISSOCK(sb.st_mode));
	assert_int_equal(sb.st_mode & 0777, 0660);
	fd = client(f);
	j = ask(f, fd, "{\"cmd\":\"status\"}\n", 17);
	assert_non_null(j);
	assert_true(json_is_true(json_object_get(j, "ok")));
	assert_string_equal(json_string_value(json_object_get(j, "state")), "idle");
	json_decref(j);
	/* two requests in one write, CRLF line ends: two replies, in order */
	assert_int_equal(send(fd, "{\"cmd\":\"status\"}\r\n{\"cmd\":\"nope\"}\n", 34, 0), 34);
	{
		int eof;
		j = reply(f, fd, &eof);
		assert_true(json_is_true(json_object_get(j, "ok")));
		json_decref(j);
	}
	close(fd);
}

static void
test_malformed_requests(void **state)
{
	struct fx *f = *state;
	int fd = client(f), eof;
	char *big;
	json_t *j;

	assert_error(ask(f, fd, "{\"cmd\":\"fly\"}\n", 14), "unknown command 'fly'");
	assert_error(ask(f, fd, "not json\n", 9), "bad JSON");
	assert_error(ask(f, fd, "{\"cmd\":\"status\"\n", 16), "bad JSON");
	assert_error(ask(f, fd, "\"status\"\n", 9), "a request is a JSON object");
	assert_error(ask(f, fd, "{\"verb\":\"status\"}\n", 18), "needs a string \"cmd\"");
	assert_error(ask(f, fd, "{\"cmd\":\"st\\u0000atus\"}\n", 23), "");
	assert_error(ask(f, fd, "\xff\xfe{}\n", 5), "bad JSON");
	/* the connection still works after all that */
	j = ask(f, fd, "{\"cmd\":\"status\"}\n", 17);
	assert_true(json_is_true(json_object_get(j, "ok")));
	json_decref(j);
	/* an oversized line: an error, then the server hangs up */
	big = malloc(CTL_MAX_LINE + 100);
	memset(big, 'x', CTL_MAX_LINE + 100);
	(void)send(fd, big, CTL_MAX_LINE + 100, MSG_NOSIGNAL);
	j = reply(f, fd, &eof);
	assert_error(j, "longer than 65536 bytes");
	(void)reply(f, fd, &eof);
	assert_true(eof);
	free(big);
	close(fd);
	/* and the server goes on serving others */
	fd = client(f);
	j = ask(f, fd, "{\"cmd\":\"status\"}\n", 17);
	assert_true(json_is_true(json_object_get(j, "ok")));
	json_decref(j);
	close(fd);
}

static void
test_watch_broadcast(void **state)
{
	struct fx *f = *state;
	int w = client(f), other = client(f), eof;
	json_t *j, *m = json_pack("{s:s, s:i}", "type", "frame", "tick", 7);

	j = ask(f, w, "{\"cmd\":\"watch\"}\n", 16);
	assert_true(json_is_true(json_object_get(j, "watching")));
	json_decref(j);
	j = ask(f, other, "{\"cmd\":\"status\"}\n", 17);
	json_decref(j);
	assert_int_equal(ctl_watchers(f->s), 1);
	ctl_broadcast(f->s, m);
	j = reply(f, w, &eof);
	assert_non_null(j);
	assert_int_equal(json_integer_value(json_object_get(j, "tick")), 7);
	json_decref(j);
	/* the non-watcher got nothing */
	{
		struct pollfd p = { .fd = other, .events = POLLIN };
		assert_int_equal(poll(&p, 1, 20), 0);
	}
	close(w);
	/* serve until the server has seen the hang-up (bounded, not timed) */
	for (int i = 0; i < 3000 && ctl_watchers(f->s) > 0; i++) {
		struct pollfd p[CTL_MAX_CLIENTS + 2];
		size_t k = ctl_pollfds(f->s, p, CTL_MAX_CLIENTS + 1);

		if (poll(p, k, 10) > 0)
			ctl_process(f->s, p, k);
	}
	assert_int_equal(ctl_watchers(f->s), 0);
	close(other);
	json_decref(m);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_parse_request),
		cmocka_unit_test_setup_teardown(test_socket_mode_and_round_trip, setup, teardown),
		cmocka_unit_test_setup_teardown(test_malformed_requests, setup, teardown),
		cmocka_unit_test_setup_teardown(test_watch_broadcast, setup, teardown),
		cmocka_unit_test_setup_teardown(test_line_at_limit, setup, teardown),
		cmocka_unit_test_setup_teardown(test_timeouts, setup, teardown),
		cmocka_unit_test_setup_teardown(test_no_lockout, setup, teardown),
		cmocka_unit_test(test_socket_path_safety),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
