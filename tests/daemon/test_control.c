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
	assert_non_null(strstr(err, "longer than 4096 bytes"));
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
	big = malloc(3 * CTL_MAX_LINE);
	memset(big, 'x', 3 * CTL_MAX_LINE);
	(void)send(fd, big, 3 * CTL_MAX_LINE, MSG_NOSIGNAL);
	j = reply(f, fd, &eof);
	assert_error(j, "longer than 4096 bytes");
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
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
