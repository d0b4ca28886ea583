/* client.c -- the control-socket client behind `fracrig start|status|...`. */
#include <errno.h>
#include <fcntl.h>
#include <getopt.h>
#include <jansson.h>
#include <limits.h>
#include <math.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>
#include "client.h"
#include "fileio.h"
#include "cmd.h"
#include "control.h"
#include "err.h"
#include "log.h"
#include "rigconf.h"

#define REPLY_TIMEOUT_MS 30000

struct conn {
	int    fd;
	size_t n;
	char   buf[CTL_MAX_OUT];
};

static int
connect_to(struct conn *k, const char *path)
{
	struct sockaddr_un sa;

	memset(&sa, 0, sizeof sa);
	sa.sun_family = AF_UNIX;
	if (strlen(path) >= sizeof sa.sun_path) {
		log_msg(LOG_ERR, "socket '%s': path too long", path);
		return -1;
	}
	memcpy(sa.sun_path, path, strlen(path) + 1);
	if ((k->fd = socket(AF_UNIX, SOCK_STREAM, 0)) < 0 ||
	    connect(k->fd, (struct sockaddr *)&sa, sizeof sa) < 0) {
		log_msg(LOG_ERR, "cannot reach fracrigd at '%s': %s%s", path, strerror(errno),
			errno == EACCES ? " (are you in the socket's group?)" :
			errno == ENOENT || errno == ECONNREFUSED ? " (is fracrigd running?)" : "");
		if (k->fd >= 0)
			close(k->fd);
		return -1;
	}
	k->n = 0;
	return 0;
}

static int
send_req(struct conn *k, json_t *req)
{
	char *txt = json_dumps(req, JSON_COMPACT);
	size_t len, off = 0;
	int rc = 0;

	json_decref(req);
	if (txt == NULL)
		return -1;
	len = strlen(txt);
	txt[len++] = '\n';      /* json_dumps's NUL becomes the newline */
	while (off < len) {
		ssize_t w = send(k->fd, txt + off, len - off, MSG_NOSIGNAL);
		if (w < 0) {
			if (errno == EINTR)
				continue;
			log_msg(LOG_ERR, "sending to fracrigd: %s", strerror(errno));
			rc = -1;
			break;
		}
		off += (size_t)w;
	}
	free(txt);
	return rc;
}

/* One line from the daemon, parsed; NULL on EOF, timeout or bad JSON. */
static json_t *
recv_line(struct conn *k, int timeout_ms)
{
	for (;;) {
		char *nl = memchr(k->buf, '\n', k->n);
		struct pollfd p = { .fd = k->fd, .events = POLLIN };
		ssize_t r;

		if (nl != NULL) {
			size_t len = (size_t)(nl - k->buf);
			json_t *j = json_loadb(k->buf, len, 0, NULL);
			memmove(k->buf, nl + 1, k->n - len - 1);
			k->n -= len + 1;
			return j;
		}
		if (k->n == sizeof k->buf)
			return NULL;
		if (poll(&p, 1, timeout_ms) <= 0)
			return NULL;
		r = recv(k->fd, k->buf + k->n, sizeof k->buf - k->n, 0);
		if (r <= 0)
			return NULL;
		k->n += (size_t)r;
	}
}

/* s with what a terminal would act on escaped: C0 and C1 controls, DEL,
 * bytes that are not UTF-8 (\xNN), and the backslash itself, so that a
 * recipe name cannot move the cursor, retitle the window or hide a line.
 * Always, not only on a terminal: the output of `fracrig tests` is read by
 * people even when it passes through a pipe or a log.  out holds up to
 * 4 times strlen(s) + 1 bytes; longer input is cut. */
const char *
cli_safe_text(const char *s, char *out, size_t len)
{
	const unsigned char *p = (const unsigned char *)(s != NULL ? s : "");
	size_t k = 0;

	while (*p != '\0' && k + 5 < len) {
		size_t n = 0;

		if (*p >= 0xc2 && *p <= 0xdf)
			n = 2;
		else if (*p >= 0xe0 && *p <= 0xef)
			n = 3;
		else if (*p >= 0xf0 && *p <= 0xf4)
			n = 4;
		if (n > 1) {
			size_t j = 1;

			while (j < n && (p[j] & 0xc0) == 0x80)
				j++;
			/* a whole sequence, and not a C1 control (U+0080..U+009F) */
			if (j == n && !(p[0] == 0xc2 && p[1] <= 0x9f)) {
				if (k + n + 1 >= len)
					break;
				memcpy(out + k, p, n);
				k += n;
				p += n;
				continue;
			}
		}
		if (*p < 0x20 || *p >= 0x7f)
			k += (size_t)snprintf(out + k, len - k, "\\x%02x", *p);
		else if (*p == '\\')
			k += (size_t)snprintf(out + k, len - k, "\\\\");
		else
			out[k++] = (char)*p;
		p++;
	}
	out[k] = '\0';
	return out;
}

static const char *
sget(json_t *j, const char *key)
{
	const char *s = json_string_value(json_object_get(j, key));
	return s != NULL ? s : "";
}

static double
nget(json_t *j, const char *key)
{
	json_t *v = json_object_get(j, key);
	return json_is_number(v) ? json_number_value(v) : NAN;
}

/* The outbox sender's line(s): what waits, and why the last try failed. */
static void
print_delivery(json_t *r)
{
	json_t *dv = json_object_get(r, "delivery");
	double next;

	if (!json_is_object(dv))
		return;
	next = nget(dv, "next_attempt_in_s");
	printf("delivery to %s: %lld pending, %lld delivered, %lld failed",
	       sget(dv, "url"), (long long)json_integer_value(json_object_get(dv, "pending")),
	       (long long)json_integer_value(json_object_get(dv, "delivered")),
	       (long long)json_integer_value(json_object_get(dv, "failed")));
	if (json_is_true(json_object_get(dv, "in_flight")))
		printf("; sending now");
	else if (isfinite(next))
		printf("; next attempt in %.0f s", next);
	printf("\n");
	if (sget(dv, "last_error")[0] != '\0') {
		char e[1024];

		/* the server's words: anything may be in them */
		printf("  last error: %s\n", cli_safe_text(sget(dv, "last_error"), e, sizeof e));
	}
}

static void
print_status(json_t *r)
{
	json_t *f = json_object_get(r, "frame");

	if (strcmp(sget(r, "state"), "idle") == 0) {
		printf("idle: no test running (rig %s, database %s)\n", sget(r, "rig"), sget(r, "database"));
		print_delivery(r);
		return;
	}
	char name[1024];

	printf("test %lld (%s): stage %lld/%lld, %s, test time %.2f h\n",
	       (long long)json_integer_value(json_object_get(json_object_get(r, "test"), "id")),
	       cli_safe_text(sget(json_object_get(r, "test"), "name"), name, sizeof name),
	       (long long)json_integer_value(json_object_get(r, "stage")),
	       (long long)json_integer_value(json_object_get(r, "n_stages")),
	       sget(r, "state"), nget(r, "t_s") / 3600);
	if (f != NULL)
		printf("  stress %.2f MPa  dp %.3f kPa  flow %.2f mL/min  T %.2f C  kw %.2f um2.cm\n",
		       nget(f, "stress_MPa"), nget(f, "dp_kPa"), nget(f, "flow_mL_min"),
		       nget(f, "temperature_C"), nget(f, "kw_um2cm"));
	print_delivery(r);
}

/* One progress line per frame: a bar for the stage, its stress, dp,
 * conductivity so far and the time left. */
static void
print_frame(json_t *f, int tty)
{
	double el = nget(f, "stage_elapsed_s"), eta = nget(f, "eta_s");
	double frac = isfinite(el) && isfinite(eta) && el + eta > 0 ? el / (el + eta) : 0;
	char bar[21];
	int fill = (int)lround(fmin(fmax(frac, 0), 1) * 20);

	for (int i = 0; i < 20; i++)
		bar[i] = i < fill ? '#' : '-';
	bar[20] = '\0';
	printf("%sstage %lld/%lld [%s] %-9s %6.2f/%5.1f MPa  dp %8.3f kPa  kw %8.2f um2.cm  ETA %s%.0f min%s",
	       tty ? "\r" : "",
	       (long long)json_integer_value(json_object_get(f, "stage")),
	       (long long)json_integer_value(json_object_get(f, "n_stages")), bar, sget(f, "state"),
	       nget(f, "stress_MPa"), nget(f, "stress_target_MPa"), nget(f, "dp_kPa"),
	       nget(f, "kw_um2cm"), isfinite(eta) ? "" : ">", isfinite(eta) ? eta / 60 : 0.0,
	       tty ? "  " : "\n");
	fflush(stdout);
}

static int
watch(struct conn *k)
{
	int tty = isatty(STDOUT_FILENO);
	json_t *m;

	while ((m = recv_line(k, -1)) != NULL) {
		const char *type = sget(m, "type");
		if (strcmp(type, "frame") == 0) {
			print_frame(m, tty);
		} else if (strcmp(type, "event") == 0) {
			char msg[1024];

			printf("%sevent  %8.0f s  %-5s %-9s %s\n", tty ? "\r\033[K" : "",
			       nget(m, "t_s"), sget(m, "level"), sget(m, "kind"),
			       cli_safe_text(sget(m, "msg"), msg, sizeof msg));
		} else if (strcmp(type, "end") == 0) {
			int ok = strcmp(sget(m, "status"), "completed") == 0;
			printf("%stest %lld %s%s%s\n", tty ? "\r\033[K" : "",
			       (long long)json_integer_value(json_object_get(m, "test")),
			       sget(m, "status"), ok ? "" : ": ", ok ? "" : sget(m, "reason"));
			json_decref(m);
			return ok ? 0 : 1;
		}
		fflush(stdout);
		json_decref(m);
	}
	fprintf(stderr, "fracrig: watch: fracrigd closed the connection\n");
	return 3;
}

/* What a successful reply means to the person who typed the verb. */
static int
print_reply(struct conn *k, enum ctl_cmd_id id, json_t *rep, int as_json)
{
	char name[1024];

	if (as_json) {
		char *txt = json_dumps(rep, JSON_COMPACT);
		printf("%s\n", txt != NULL ? txt : "{}");
		free(txt);
		return 0;
	}
	switch (id) {
	case CTL_STATUS:
		print_status(rep);
		break;
	case CTL_START:
		printf("test %lld started: %s (%lld stages)\n",
		       (long long)json_integer_value(json_object_get(rep, "test")),
		       cli_safe_text(sget(rep, "name"), name, sizeof name),
		       (long long)json_integer_value(json_object_get(rep, "n_stages")));
		break;
	case CTL_WATCH:
		if (json_is_true(json_object_get(rep, "running")))
			return watch(k);
		printf("no test is running\n");
		break;
	default:
		printf("test %lld: %s\n", (long long)json_integer_value(json_object_get(rep, "test")),
		       id == CTL_ABORT ? "aborted" : sget(rep, "state"));
		break;
	}
	return 0;
}

static int
socket_path(const char *sock, const char *config, char *buf, size_t n)
{
	struct rigconf c;
	char err[FR_ERRLEN];

	if (sock != NULL) {
		snprintf(buf, n, "%s", sock);
		return 0;
	}
	if (rigconf_load(&c, config != NULL ? config : "etc/fracrig.conf", err, sizeof err) < 0) {
		log_msg(LOG_ERR, "%s", err);
		return -1;
	}
	snprintf(buf, n, "%s", c.socket_path);
	rigconf_clear(&c);
	return 0;
}

/* The recipe's text, read here with the engineer's own permissions: the
 * daemon opens no file a client names (it could be made to read, and quote
 * back, any file it can read, or to wait on a FIFO).  A FIFO or device is
 * refused before a byte is read.  A new string, or NULL after saying why. */
static json_t *
read_recipe(const char *arg)
{
	char err[FR_ERRLEN], *buf = NULL;
	size_t len = 0;
	json_t *j = NULL;

	/* CTL_MAX_LINE: a start request carries the text and is at most that */
	if (fio_read_text(arg, "a recipe file", CTL_MAX_LINE, &buf, &len, err, sizeof err) < 0) {
		log_msg(LOG_ERR, "start: recipe %s", err);
		return NULL;
	}
	if (memchr(buf, '\0', len) != NULL || (j = json_stringn(buf, len)) == NULL)
		log_msg(LOG_ERR, "start: recipe '%s': not UTF-8 text (expected an INI file)", arg);
	free(buf);
	return j;
}

static json_t *
make_request(enum ctl_cmd_id id, const char *arg)
{
	char abs[PATH_MAX];

	if (id == CTL_START) {
		/* The path is only the record's name for the recipe: absolute,
		 * so that it says where the text came from. */
		char cwd[PATH_MAX], *txt;
		json_t *text, *req;
		size_t n;
		if (arg[0] == '/')
			snprintf(abs, sizeof abs, "%s", arg);
		else if (getcwd(cwd, sizeof cwd) == NULL ||
			 (size_t)snprintf(abs, sizeof abs, "%s/%s", cwd, arg) >= sizeof abs) {
			log_msg(LOG_ERR, "start: recipe '%s': path too long", arg);
			return NULL;
		}
		if ((text = read_recipe(arg)) == NULL)
			return NULL;
		req = json_pack("{s:s, s:s%, s:o}", "cmd", ctl_cmds[id].name, "recipe", abs, strlen(abs),
				"text", text);
		txt = req != NULL ? json_dumps(req, JSON_COMPACT) : NULL;
		n = txt != NULL ? strlen(txt) : 0;
		free(txt);
		if (req == NULL || n == 0) {
			log_msg(LOG_ERR, "start: recipe '%s': cannot encode the request", arg);
			json_decref(req);
			return NULL;
		}
		if (n > CTL_MAX_LINE) {
			log_msg(LOG_ERR, "start: recipe '%s': the request would be %zu bytes, more than "
				"the socket's %d (shorten the recipe's comments)", arg, n, CTL_MAX_LINE);
			json_decref(req);
			return NULL;
		}
		return req;
	}
	return json_pack("{s:s}", "cmd", ctl_cmds[id].name);
}

int
client_verb(const struct cli_verb *v, int argc, char **argv)
{
	static const struct option longopts[] = {
		{ "socket", required_argument, NULL, 's' },
		{ "config", required_argument, NULL, 'c' },
		{ "json",   no_argument,       NULL, 'j' },
		{ NULL, 0, NULL, 0 }
	};
	/* the socket command's row names the request, and the verb */
	const enum ctl_cmd_id id = (enum ctl_cmd_id)(v->sock - ctl_cmds);
	const char *verb = v->sock->name;
	const char *sock = NULL, *config = NULL;
	struct conn *k;
	char path[PATH_MAX];
	json_t *req, *rep;
	int ch, as_json = 0, code = 1, nargs;

	opterr = 0;
	optind = 1;
	while ((ch = getopt_long(argc, argv, "s:c:j", longopts, NULL)) != -1) {
		switch (ch) {
		case 's': sock = optarg; break;
		case 'c': config = optarg; break;
		case 'j': as_json = 1; break;
		default:
			log_msg(LOG_ERR, "%s: unknown or incomplete option '%s'", verb, argv[optind - 1]);
			return 2;
		}
	}
	nargs = id == CTL_START ? 1 : 0;
	if (argc - optind != nargs) {
		log_msg(LOG_ERR, "%s: expected %s", verb, nargs ? "one RECIPE file" : "no argument");
		return 2;
	}
	if (socket_path(sock, config, path, sizeof path) < 0)
		return 2;
	if ((req = make_request(id, nargs ? argv[optind] : NULL)) == NULL)
		return 2;
	if ((k = malloc(sizeof *k)) == NULL || connect_to(k, path) < 0) {
		json_decref(req);
		free(k);
		return 3;
	}
	if (send_req(k, req) < 0 || (rep = recv_line(k, REPLY_TIMEOUT_MS)) == NULL) {
		log_msg(LOG_ERR, "%s: no reply from fracrigd at '%s'", verb, path);
		code = 3;
		goto out;
	}
	if (!json_is_true(json_object_get(rep, "ok"))) {
		char msg[1024];

		log_msg(LOG_ERR, "%s", cli_safe_text(sget(rep, "error"), msg, sizeof msg));
		/* bad input (a recipe refused): 2, as `fracrig run` exits */
		if (json_is_true(json_object_get(rep, "input")))
			code = 2;
		json_decref(rep);
		goto out;
	}
	code = print_reply(k, id, rep, as_json);
	json_decref(rep);
out:
	close(k->fd);
	free(k);
	return code;
}
