/* main.c -- the fracrig command line. */
#include <errno.h>
#include <getopt.h>
#include <inttypes.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include "client.h"
#include "cmd.h"
#include "config.h"
#include "err.h"
#include "log.h"
#include "replay.h"
#include "report.h"
#include "rigconf.h"
#include "run.h"
#include "store.h"
#include "units.h"
#include "upload.h"
#include "util.h"

static volatile sig_atomic_t stop_flag;

static void
on_signal(int sig)
{
	(void)sig;
	stop_flag = 1;
}

static void usage(FILE *fp);

static int
bad(const char *msg)
{
	log_msg(LOG_ERR, "%s", msg);
	usage(stderr);
	return RUN_BADINPUT;
}

struct cli {
	const char *config, *db, *scene, *reports, *format, *output, *to, *units;
	int have_seed, quiet, send, have_wait;
	double wait_s;
	uint64_t seed;
};

static void send_after_run(const struct cli *o, const char *db);

static int
parse_seed(const char *s, uint64_t *out)
{
	char *end;

	errno = 0;
	if (s[0] == '-' || s[0] == '\0')
		return -1;
	*out = strtoull(s, &end, 10);
	return (errno != 0 || *end != '\0') ? -1 : 0;
}

static int
parse_seconds(const char *s, double *out)
{
	char *end;

	errno = 0;
	*out = strtod(s, &end);
	return (errno != 0 || end == s || *end != '\0' || !(*out >= 0 && *out <= 86400)) ? -1 : 0;
}

/* Options shared by every verb; returns optind or -1 after a message. */
static int
parse_opts(int argc, char **argv, struct cli *o)
{
	static const struct option longopts[] = {
		{ "config",  required_argument, NULL, 'c' },
		{ "db",      required_argument, NULL, 'd' },
		{ "sim",     required_argument, NULL, 's' },
		{ "seed",    required_argument, NULL, 'S' },
		{ "reports", required_argument, NULL, 'r' },
		{ "format",  required_argument, NULL, 'f' },
		{ "output",  required_argument, NULL, 'o' },
		{ "quiet",   no_argument,       NULL, 'q' },
		{ "to",      required_argument, NULL, 'T' },
		{ "send",    no_argument,       NULL, 'X' },
		{ "wait",    required_argument, NULL, 'W' },
		{ "units",   required_argument, NULL, 'U' },
		{ NULL, 0, NULL, 0 }
	};
	int ch;

	opterr = 0;
	optind = 1;
	while ((ch = getopt_long(argc, argv, "c:d:s:S:r:f:o:qT:XW:U:", longopts, NULL)) != -1) {
		switch (ch) {
		case 'c': o->config = optarg; break;
		case 'd': o->db = optarg; break;
		case 's': o->scene = optarg; break;
		case 'r': o->reports = optarg; break;
		case 'f': o->format = optarg; break;
		case 'o': o->output = optarg; break;
		case 'q': o->quiet = 1; break;
		case 'T': o->to = optarg; break;
		case 'X': o->send = 1; break;
		case 'U': o->units = optarg; break;
		case 'W':
			if (parse_seconds(optarg, &o->wait_s) < 0) {
				log_msg(LOG_ERR, "--wait '%s': expected seconds, a number from 0 to 86400", optarg);
				return -1;
			}
			o->have_wait = 1;
			break;
		case 'S':
			if (parse_seed(optarg, &o->seed) < 0) {
				log_msg(LOG_ERR, "--seed '%s': expected a whole number >= 0", optarg);
				return -1;
			}
			o->have_seed = 1;
			break;
		default:
			if (optopt != 0)
				log_msg(LOG_ERR, "option -%c: missing or unknown", optopt);
			else
				log_msg(LOG_ERR, "unknown option '%s'", argv[optind - 1]);
			return -1;
		}
	}
	return optind;
}

/* The verbs that only read open the database read-only, so a
 * write-protected file works; an older schema is upgraded by a normal open
 * first (which fails with its own message where the file cannot be
 * written). */
static int
open_reader(const char *path, struct store **st)
{
	char err[FR_ERRLEN];
	int rc;

	/* A reader creates nothing: no file is a database with no tests. */
	if (access(path, F_OK) != 0 && errno == ENOENT)
		return FR_ENOTFOUND;
	rc = store_open_ro(st, path, err, sizeof err);
	if (rc == FR_ESTATE)
		rc = store_open(st, path, err, sizeof err);
	if (rc < 0) {
		log_msg(LOG_ERR, "%s", err);
		return -1;
	}
	return 0;
}

/* The database a read-only verb uses: --db, else the config's. */
static int
db_path(const struct cli *o, char *buf, size_t n)
{
	struct rigconf c = { 0 };
	char err[FR_ERRLEN];

	if (o->db != NULL) {
		snprintf(buf, n, "%s", o->db);
		return 0;
	}
	if (rigconf_load(&c, o->config ? o->config : "etc/fracrig.conf", err, sizeof err) < 0) {
		log_msg(LOG_ERR, "%s", err);
		return -1;
	}
	snprintf(buf, n, "%s", c.db_path);
	rigconf_clear(&c);
	return 0;
}

static int
cmd_run(const struct cli_verb *self, int argc, char **argv)
{
	struct cli o = { 0 };
	struct run_opts ro = { 0 };
	struct run_outcome out;
	struct sigaction sa;
	char err[FR_ERRLEN] = "";
	int i, code;

	(void)self;
	if ((i = parse_opts(argc, argv, &o)) < 0)
		return RUN_BADINPUT;
	if (argc - i != 1)
		return bad("run: expected exactly one RECIPE file");
	ro.recipe_path = argv[i];
	ro.config_path = o.config;
	ro.db_path = o.db;
	ro.scene_path = o.scene;
	ro.report_dir = o.reports;
	ro.have_seed = o.have_seed;
	ro.seed = o.seed;
	ro.quiet = o.quiet;
	ro.stop = &stop_flag;

	memset(&sa, 0, sizeof sa);
	sa.sa_handler = on_signal;
	sigemptyset(&sa.sa_mask);
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGTERM, &sa, NULL);

	code = run_test(&ro, &out, err, sizeof err);
	if (code != RUN_OK) {
		/* Say what the database says: completed (reports failed),
		 * finished otherwise, or not finished at all. */
		log_msg(LOG_ERR, "%s", err);
		if (out.test_id > 0 && out.completed)
			fprintf(stderr, "fracrig: test %lld is recorded as completed in %s; only its "
				"report files are missing\n", (long long)out.test_id, out.db_path);
		else if (out.test_id > 0 && out.recorded)
			fprintf(stderr, "fracrig: test %lld is recorded as not completed in %s\n",
				(long long)out.test_id, out.db_path);
		else if (out.test_id > 0)
			fprintf(stderr, "fracrig: test %lld could not be recorded as finished in %s\n",
				(long long)out.test_id, out.db_path);
		if (out.reports && !out.completed) {
			printf("report:   %s\n", out.json_path);
			printf("report:   %s\n", out.csv_path);
			printf("report:   %s\n", out.html_path);
		}
		if (out.completed)
			send_after_run(&o, out.db_path);
		return code;
	}
	if (!o.quiet)
		printf("test %lld completed: %lld ticks in %.2f s\n",
		       (long long)out.test_id, (long long)out.ticks, out.wall_s);
	printf("database: %s\n", out.db_path);
	printf("report:   %s\n", out.json_path);
	printf("report:   %s\n", out.csv_path);
	printf("report:   %s\n", out.html_path);
	send_after_run(&o, out.db_path);
	return RUN_OK;
}

static int
cmd_tests(const struct cli_verb *self, int argc, char **argv)
{
	struct cli o = { 0 };
	struct store *st = NULL;
	struct store_test *v = NULL;
	size_t n = 0;
	char path[512], name[1024], status[64], started[128];
	int i;

	(void)self;
	if ((i = parse_opts(argc, argv, &o)) < 0)
		return RUN_BADINPUT;
	if (argc != i)
		return bad("tests: unexpected argument");
	if (db_path(&o, path, sizeof path) < 0)
		return RUN_BADINPUT;
	if ((i = open_reader(path, &st)) == FR_ENOTFOUND) {
		fprintf(stderr, "fracrig: database '%s' does not exist yet: no tests\n", path);
		return RUN_OK;
	}
	if (i < 0)
		return RUN_IOERR;
	if (store_test_list(st, &v, &n) < 0) {
		log_msg(LOG_ERR, "%s", store_errmsg(st));
		store_close(st);
		return RUN_IOERR;
	}
	printf("%4s  %-10s  %-20s  %8s  %-9s  %s\n", "id", "status", "started (UTC)", "hours", "ticks", "name");
	for (size_t k = 0; k < n; k++)
		printf("%4lld  %-10s  %-20s  %8.2f  %-9lld  %s\n", (long long)v[k].id,
		       cli_safe_text(v[k].status, status, sizeof status),
		       cli_safe_text(v[k].started_at, started, sizeof started),
		       v[k].duration_s / 3600.0, (long long)v[k].n_ticks,
		       cli_safe_text(v[k].name, name, sizeof name));
	store_test_list_free(v, n);
	store_close(st);
	return RUN_OK;
}

/* A TEST argument: an id, or "last". */
static int
parse_test_id(struct store *st, const char *arg, int64_t *id)
{
	char *end;

	if (strcmp(arg, "last") == 0) {
		if (store_test_last(st, id) < 0) {
			log_msg(LOG_ERR, "report: no tests in database '%s'", store_path(st));
			return -1;
		}
		return 0;
	}
	errno = 0;
	*id = strtoll(arg, &end, 10);
	if (errno != 0 || *end != '\0' || *id <= 0) {
		log_msg(LOG_ERR, "TEST '%s': expected a test id (see 'fracrig tests') or 'last'", arg);
		return -1;
	}
	return 0;
}

static int
cmd_report(const struct cli_verb *self, int argc, char **argv)
{
	struct cli o = { 0 };
	struct store *st = NULL;
	enum report_format fmt;
	char path[512], err[FR_ERRLEN];
	int64_t ids[REPORT_MAX_TESTS];
	size_t n = 0;
	int i, rc, code = RUN_OK;

	(void)self;
	if ((i = parse_opts(argc, argv, &o)) < 0)
		return RUN_BADINPUT;
	if (argc - i < 1 || argc - i > REPORT_MAX_TESTS)
		return bad("report: expected one to eight TEST ids (or 'last')");
	if (o.format == NULL)
		return bad("report: --format csv|json|html|samples-csv is required");
	if (report_format_parse(o.format, &fmt) < 0) {
		char names[256];
		log_msg(LOG_ERR, "report: --format '%s': expected %s", o.format,
			report_format_list(names, sizeof names));
		return RUN_BADINPUT;
	}
	if (o.units != NULL) {
		enum report_units u;
		if (report_units_parse(o.units, &u) < 0 || fmt != REPORT_HTML) {
			log_msg(LOG_ERR, "report: --units '%s': expected si or field, with --format html "
				"(the plots' units; the table shows both)", o.units);
			return RUN_BADINPUT;
		}
		report_set_units(u);
	}
	if (db_path(&o, path, sizeof path) < 0)
		return RUN_BADINPUT;
	if ((rc = open_reader(path, &st)) == FR_ENOTFOUND) {
		log_msg(LOG_ERR, "report: TEST '%s': no such test: database '%s' does not exist",
			argv[i], path);
		return RUN_BADINPUT;
	}
	if (rc < 0)
		return RUN_IOERR;
	for (; i < argc; i++)
		if (parse_test_id(st, argv[i], &ids[n++]) < 0) {
			code = RUN_BADINPUT;
			goto out;
		}
	if (o.output != NULL)
		rc = report_write_file(st, ids, n, fmt, o.output, err, sizeof err);
	else
		rc = report_write_many(st, ids, n, fmt, stdout, err, sizeof err);
	if (rc < 0) {
		log_msg(LOG_ERR, "%s", err);
		code = rc == FR_ENOTFOUND || rc == FR_EINVAL ? RUN_BADINPUT : RUN_IOERR;
	}
out:
	store_close(st);
	return code;
}

/* ---- delivery to the lab's server (upload.h) ---- */

static void
nap(double s)
{
	struct timespec ts = { (time_t)s, (long)((s - (double)(time_t)s) * 1e9) };

	if (s > 0)
		nanosleep(&ts, NULL);
}

/* The rig config (for [upload] and the database), and the store. */
static int
open_for_upload(const struct cli *o, struct rigconf *c, struct store **st)
{
	char err[FR_ERRLEN];

	if (rigconf_load(c, o->config ? o->config : "etc/fracrig.conf", err, sizeof err) < 0) {
		log_msg(LOG_ERR, "%s", err);
		return RUN_BADINPUT;
	}
	if (store_open(st, o->db != NULL ? o->db : c->db_path, err, sizeof err) < 0) {
		log_msg(LOG_ERR, "%s", err);
		return RUN_IOERR;
	}
	return 0;
}

/* An uploader for url.  The bearer token goes only to the [upload] url's
 * own origin over https (or http on loopback): `export --to` another
 * host sends the report without it, and says so. */
static int
new_uploader(const struct rigconf *c, const char *url, struct uploader **u)
{
	struct upload_conf uc = { url, c->upload_token_file, c->upload_ca_file, c->upload_timeout };
	char err[FR_ERRLEN], shown[1024], conf_shown[1024];

	if (c->upload_token_file[0] != '\0' && !upload_token_allowed(url, c->upload_url) &&
	    strcmp(url, c->upload_url) != 0) {
		upload_redact_url(url, shown, sizeof shown);
		upload_redact_url(c->upload_url, conf_shown, sizeof conf_shown);
		log_msg(LOG_WARNING, "export: not sending the [upload] token to '%s': it goes only "
			"to the origin of '%s' over https", shown,
			conf_shown[0] != '\0' ? conf_shown : "(no [upload] url)");
		uc.token_file = NULL;
	}
	if (upload_new(u, &uc, err, sizeof err) < 0) {
		log_msg(LOG_ERR, "%s", err);
		return RUN_BADINPUT;
	}
	return 0;
}

/* Send what is due; with wait > 0, keep going (sleeping until the next
 * row is due) until nothing is pending or wait seconds have passed. */
static int
send_outbox(struct uploader *u, struct store *st, double wait)
{
	double end = fr_wall_s() + wait;
	struct upload_stats s;
	char err[FR_ERRLEN];

	for (;;) {
		struct store_outbox *v = NULL;
		size_t n = 0;
		double next = INFINITY;

		if (upload_send_due(u, st, fr_wall_s(), (size_t)-1, &s, err, sizeof err) < 0 ||
		    store_outbox_list(st, STORE_OUTBOX_PENDING, 0, &v, &n) < 0) {
			log_msg(LOG_ERR, "%s", s.tried ? err : store_errmsg(st));
			return RUN_IOERR;
		}
		for (size_t i = 0; i < n; i++)
			if (v[i].next_attempt < next)
				next = v[i].next_attempt;
		store_outbox_free(v, n);
		if (n == 0 || fr_wall_s() >= end || next > end)
			return n == 0 ? RUN_OK : RUN_INCOMPLETE;
		nap(next - fr_wall_s());
	}
}

static int
cmd_outbox(const struct cli_verb *self, int argc, char **argv)
{
	struct cli o = { 0 };
	struct rigconf c = { 0 };
	struct store *st = NULL;
	struct uploader *u = NULL;
	struct store_outbox *v = NULL;
	size_t n = 0;
	int i, code;

	(void)self;
	if ((i = parse_opts(argc, argv, &o)) < 0)
		return RUN_BADINPUT;
	if (argc != i)
		return bad("outbox: unexpected argument");
	if (o.send && !upload_supported())
		return bad("outbox --send: " UPLOAD_UNSUPPORTED);
	if ((code = open_for_upload(&o, &c, &st)) != 0)
		goto out;
	if (o.send) {
		if (c.upload_url[0] == '\0') {
			log_msg(LOG_ERR, "outbox --send: %s has no [upload] url", c.path);
			code = RUN_BADINPUT;
			goto out;
		}
		if ((code = new_uploader(&c, c.upload_url, &u)) != 0 ||
		    (code = send_outbox(u, st, o.wait_s)) == RUN_IOERR)
			goto out;
	}
	if (store_outbox_list(st, STORE_OUTBOX_ALL, 0, &v, &n) < 0) {
		log_msg(LOG_ERR, "%s", store_errmsg(st));
		code = RUN_IOERR;
		goto out;
	}
	printf("%4s  %4s  %-9s  %4s  %8s  %4s  %-42s  %s\n", "id", "test", "status",
	       "try", "next (s)", "http", "idempotency key", "last error");
	for (size_t k = 0; k < n; k++) {
		double dt = v[k].next_attempt - fr_wall_s();
		printf("%4lld  %4lld  %-9s  %4d  %8.0f  %4d  %-42s  %s\n", (long long)v[k].id,
		       (long long)v[k].test_id, v[k].status, v[k].attempts,
		       strcmp(v[k].status, "pending") == 0 && dt > 0 ? dt : 0.0,
		       v[k].http_status, v[k].key, v[k].last_error);
	}
out:
	store_outbox_free(v, n);
	upload_free(u);
	store_close(st);
	rigconf_clear(&c);
	return code;
}

/* POST one report by hand, retrying (backoff, Retry-After) for up to
 * budget seconds (--wait, default 60); the key is the newest outbox key of
 * the test, so a server that already has the automatic delivery keeps one
 * copy. */
static int
export_one(struct uploader *u, struct store *st, int64_t id, double budget)
{
	struct store_outbox *v = NULL;
	struct upload_attempt a;
	struct store_test t = { 0 };
	char key[80] = "", err[FR_ERRLEN], *json = NULL;
	size_t n = 0;
	double waited = 0;
	int code = RUN_IOERR, tries = 0;

	if (report_json_string(st, id, &json, err, sizeof err) < 0 ||
	    store_test_get(st, id, &t) < 0 ||
	    store_outbox_list(st, STORE_OUTBOX_ALL, 0, &v, &n) < 0) {
		log_msg(LOG_ERR, "%s", json == NULL ? err : store_errmsg(st));
		goto out;
	}
	snprintf(key, sizeof key, "%s-v1", t.uuid);
	for (size_t k = 0; k < n; k++)
		if (v[k].test_id == id)
			snprintf(key, sizeof key, "%s", v[k].key);
	for (int attempt = 1;; attempt++) {
		double d;

		if (upload_post(u, key, json, &a) < 0)
			goto out;
		tries = attempt;
		if (a.verdict != UPLOAD_RETRY || (d = upload_backoff(attempt, a.retry_after)) +
		    waited > budget)
			break;
		log_msg(LOG_WARNING, "export: %s; retrying in %.0f s", a.error, d);
		nap(d);
		waited += d;
	}
	if (a.verdict == UPLOAD_DELIVERED) {
		printf("test %lld delivered to %s (HTTP %ld, Idempotency-Key %s)\n",
		       (long long)id, upload_url_shown(u), a.http_status, key);
		code = RUN_OK;
	} else {
		/* final: nothing retries an export by hand afterwards */
		log_msg(LOG_ERR, "export: test %lld not delivered: %s (%s after %d attempt%s)",
			(long long)id, a.error, a.verdict == UPLOAD_RETRY ? "gave up" : "refused",
			tries, tries == 1 ? "" : "s");
		code = RUN_INCOMPLETE;
	}
out:
	store_outbox_free(v, n);
	store_test_clear(&t);
	free(json);
	return code;
}

static int
cmd_export(const struct cli_verb *self, int argc, char **argv)
{
	struct cli o = { 0 };
	struct rigconf c = { 0 };
	struct store *st = NULL;
	struct uploader *u = NULL;
	int64_t id;
	int i, code;

	(void)self;
	if ((i = parse_opts(argc, argv, &o)) < 0)
		return RUN_BADINPUT;
	if (argc - i != 1 || o.to == NULL)
		return bad("export: expected one TEST id (or 'last') and --to URL");
	if (!upload_supported())
		return bad("export: " UPLOAD_UNSUPPORTED);
	if ((code = open_for_upload(&o, &c, &st)) != 0)
		goto out;
	if (parse_test_id(st, argv[i], &id) < 0) {
		code = RUN_BADINPUT;
		goto out;
	}
	if ((code = new_uploader(&c, o.to, &u)) == 0)
		code = export_one(u, st, id, o.have_wait ? o.wait_s : 60.0);
out:
	upload_free(u);
	store_close(st);
	rigconf_clear(&c);
	return code;
}

/* After `fracrig run`: one round of sending when [upload] is configured;
 * what is not delivered stays in the outbox for `fracrig outbox --send`. */
static void
send_after_run(const struct cli *o, const char *db)
{
	struct cli oo = *o;
	struct rigconf c = { 0 };
	struct store *st = NULL;
	struct uploader *u = NULL;

	oo.db = db;
	if (open_for_upload(&oo, &c, &st) == 0 && c.upload_url[0] != '\0' &&
	    new_uploader(&c, c.upload_url, &u) == 0) {
		int code = send_outbox(u, st, 0);
		printf("upload:   %s (%s)\n", code == RUN_OK ? "delivered" :
		       "pending; see 'fracrig outbox'", upload_url_shown(u));
	}
	upload_free(u);
	store_close(st);
	rigconf_clear(&c);
}

static int
cmd_replay(const struct cli_verb *self, int argc, char **argv)
{
	(void)self;
	return replay_main(argc, argv);
}

static int
cmd_import(const struct cli_verb *self, int argc, char **argv)
{
	(void)self;
	return replay_import_main(argc, argv);
}

static int
cmd_help(const struct cli_verb *self, int argc, char **argv)
{
	(void)self;
	(void)argc;
	(void)argv;
	usage(stdout);
	return 0;
}

static int
cmd_version(const struct cli_verb *self, int argc, char **argv)
{
	(void)self;
	(void)argc;
	(void)argv;
	printf("fracrig %s\n", FRACRIG_VERSION);
	return 0;
}

#define SOCK_OPTS "[--socket PATH] [--config FILE]"

/* Every verb, once: what --help prints, what main() dispatches on, and
 * the lines README.md's usage blocks hold (cmd.h). */
static const struct cli_verb verbs[] = {
	{ "run", { 0 }, NULL,
	  "RECIPE [--config FILE] [--db FILE] [--sim SCENE] [--seed N] [--reports DIR] [-q]",
	  "run a whole test in this process, without the daemon", cmd_run },
	{ "tests", { 0 }, NULL, "[--db FILE] [--config FILE]",
	  "list the tests in the database", cmd_tests },
	{ "report", { 0 }, NULL, "TEST|last [TEST...] [--db FILE] [--config FILE] "
	  "--format csv|json|html|samples-csv [-o FILE] [--units si|field]",
	  "write a test's report (html: several tests overlaid)", cmd_report },
	{ "outbox", { 0 }, NULL, "[--send [--wait SECONDS]] [--db FILE] [--config FILE]",
	  "list the reports waiting for the lab's server; --send sends what is due", cmd_outbox },
	{ "export", { 0 }, NULL, "TEST|last --to URL [--wait SECONDS] [--db FILE] [--config FILE]",
	  "POST one test's JSON report to URL by hand", cmd_export },
	{ "replay", { 0 }, NULL,
	  "TEST|last [--db FILE] [--config FILE] [--reduce-only] [--speed N] [--as NEW_NAME]",
	  "run a recorded test again and compare its results", cmd_replay },
	{ "import", { 0 }, NULL, "CSV RECIPE [--db FILE] [--config FILE] [--as NAME]",
	  "bring in a test recorded elsewhere, reduced as if it ran here", cmd_import },
	{ NULL, { 0 }, &ctl_cmds[CTL_START], "RECIPE " SOCK_OPTS,
	  "start a test on fracrigd", client_verb },
	{ NULL, { 0 }, &ctl_cmds[CTL_STATUS], "[--json] " SOCK_OPTS,
	  "what fracrigd runs (--json: its answer as is)", client_verb },
	{ NULL, { 0 }, &ctl_cmds[CTL_WATCH], SOCK_OPTS,
	  "follow the running test until it ends", client_verb },
	{ NULL, { 0 }, &ctl_cmds[CTL_PAUSE], SOCK_OPTS,
	  "pause the running test", client_verb },
	{ NULL, { 0 }, &ctl_cmds[CTL_RESUME], SOCK_OPTS,
	  "resume the paused test", client_verb },
	{ NULL, { 0 }, &ctl_cmds[CTL_ABORT], SOCK_OPTS,
	  "abort the running test", client_verb },
	{ "--version", { 0 }, NULL, "", "print the version", cmd_version },
	{ "--help", { "-h", "help" }, NULL, "", "print this text", cmd_help },
};
#define N_VERBS (sizeof verbs / sizeof verbs[0])

static void
usage(FILE *fp)
{
	cli_usage(fp, "fracrig", verbs, N_VERBS);
}

int
main(int argc, char **argv)
{
	const struct cli_verb *v;

	log_init("fracrig", LOG_INFO);
	if (argc < 2) {
		usage(stderr);
		return RUN_BADINPUT;
	}
	if (strcmp(argv[1], "--socket") == 0 && argc >= 4) {
		/* fracrig --socket PATH VERB ...: move the verb first. */
		char *sock = argv[2];
		argv[1] = argv[3];
		argv[2] = (char *)"--socket";
		argv[3] = sock;
	}
	if ((v = cli_find(verbs, N_VERBS, argv[1])) != NULL) {
		/* `fracrig run --help`: what a new user types first; the verb's
		 * own line of the table, not "unknown option '--help'" */
		if (argc == 3 && (strcmp(argv[2], "--help") == 0 || strcmp(argv[2], "-h") == 0)
		    && v->fn != cmd_help) {
			printf("usage: fracrig %s%s%s\n      %s\n", cli_verb_name(v),
			       v->args[0] != '\0' ? " " : "", v->args, v->help);
			return 0;
		}
		return v->fn(v, argc - 1, argv + 1);
	}
	log_msg(LOG_ERR, "unknown command '%s'", argv[1]);
	usage(stderr);
	return RUN_BADINPUT;
}
