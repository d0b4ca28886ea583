/* fracrigd.c -- the daemon a lab leaves running: one per rig.
 *
 * After OpenBSD ntpd: one poll loop over the control socket, the tick timer
 * and the signal flags; it stays in the foreground (systemd supervises it),
 * logs one line per message to stderr, and -n only checks the config.
 *
 *   fracrigd [-c etc/fracrig.conf] [--db FILE] [--socket PATH]
 *            [--clock wall|virtual|scaled:N] [-n] [-v]
 *
 * A lock file (fcntl write lock, holding the pid) keeps a second daemon, or
 * a `fracrig run`, off the same rig, and a lock on the database keeps
 * any other writer off it (run_lock_rig, run_lock_db); the daemon refuses
 * to start when its socket, lock, database or reports paths name the same
 * file (run_check_paths), so no typo can make it overwrite one with
 * another.  At start-up the newest test the store still calls "running" (a
 * crash, a kill -9, a power cut) is resumed at its stage with a fresh
 * stability wait, or marked interrupted ([daemon] on_restart); any older
 * one still "running" is marked interrupted.
 *
 * fracrigd opens no file a client names: `start` carries the recipe's
 * text, which `fracrig start` reads with the engineer's own rights (a
 * path would let any socket user have the daemon read, and quote back in
 * an error, any file it can read, the upload token included, or block the
 * loop on a FIFO; a recipes directory would need a new config key and
 * still be a path the daemon opens for a client).  SIGTERM:
 * the test in progress goes to the rig's safe state, everything is
 * committed and the test is recorded "interrupted".  SIGHUP re-reads the
 * config when no test runs.
 *
 * With an [upload] url, completed tests' reports are delivered from the
 * same loop (deliver.h): libcurl's sockets and timer are polled with the
 * control socket, so a slow or absent server never holds a tick back. */
#include <errno.h>
#include <fcntl.h>
#include <getopt.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#ifdef HAVE_SYSTEMD
#include <systemd/sd-daemon.h>
#endif
#include "config.h"
#include "control.h"
#include "fracrigd.h"
#include "err.h"
#include "log.h"
#include "run.h"
#include "safety.h"

static volatile sig_atomic_t got_term, got_hup;

static void
on_signal(int sig)
{
	if (sig == SIGHUP)
		got_hup = 1;
	else
		got_term = 1;
}

static void
notify(const char *state)
{
#ifdef HAVE_SYSTEMD
	(void)sd_notify(0, state);
#else
	(void)state;
#endif
}

static void
usage(FILE *fp)
{
	fputs("usage: fracrigd [-c FILE] [--db FILE] [--socket PATH]\n"
	      "                [--clock wall|virtual|scaled:N] [-n] [-v]\n", fp);
}

int
dmn_parse_clock(const char *s, enum clock_mode *m, double *scale)
{
	char *end;

	if (strcmp(s, "wall") == 0) {
		*m = CLOCK_WALL;
		*scale = 1;
		return 0;
	}
	if (strcmp(s, "virtual") == 0) {
		*m = CLOCK_VIRTUAL;
		*scale = 1;
		return 0;
	}
	if (strncmp(s, "scaled:", 7) == 0) {
		errno = 0;
		*scale = strtod(s + 7, &end);
		if (errno == 0 && end != s + 7 && *end == '\0' && *scale > 0 && isfinite(*scale)) {
			*m = CLOCK_SCALED;
			return 0;
		}
	}
	return FR_EINVAL;
}

/* The config with the command line's overrides. */
int
dmn_load_config(struct dmn *g, char *err, size_t errlen)
{
	struct rigconf c;
	int rc;

	if ((rc = rigconf_load(&c, g->conf_path, err, errlen)) < 0)
		return rc;
	if (g->o_db != NULL)
		snprintf(c.db_path, sizeof c.db_path, "%s", g->o_db);
	if (g->o_socket != NULL) {
		if (strlen(g->o_socket) >= sizeof c.socket_path) {
			snprintf(err, errlen, "--socket '%s': longer than %zu bytes", g->o_socket,
				 sizeof c.socket_path - 1);
			rigconf_clear(&c);
			return FR_EINVAL;
		}
		snprintf(c.socket_path, sizeof c.socket_path, "%s", g->o_socket);
		/* A second rig beside the first: its lock goes with its socket. */
		snprintf(c.lock_path, sizeof c.lock_path, "%s.lock", g->o_socket);
	}
	if (g->have_clock) {
		c.clock = g->o_clock;
		c.clock_scale = g->o_scale;
	}
	if (c.clock == CLOCK_VIRTUAL && (c.drv == NULL || !c.drv->virtual_clock)) {
		snprintf(err, errlen, "%s: [clock] mode = virtual needs backend sim (backend is '%s')",
			 c.path, c.backend);
		rigconf_clear(&c);
		return FR_EINVAL;
	}
	rigconf_clear(&g->c);
	g->c = c;
	return 0;
}

static int
open_store(struct dmn *g, char *err, size_t errlen)
{
	if (run_make_dirs(&g->c, err, errlen) != 0)
		return FR_EIO;
	if (run_lock_db(&g->lk, g->c.db_path, err, errlen) < 0)
		return FR_ESTATE;
	if (store_open(&g->st, g->c.db_path, err, errlen) < 0)
		return FR_EDB;
	/* On wall and scaled clocks a crash loses at most a second of test
	 * time; on the virtual clock a minute of it passes in milliseconds. */
	store_set_commit_interval(g->st, g->c.clock == CLOCK_VIRTUAL ? 60.0 : 1.0);
	return 0;
}

/* Tests the store still calls running besides the newest (two crashes in a
 * row, a killed `fracrig run`): nothing can resume them, and a record that
 * says "running" for ever is wrong. */
static void
interrupt_older(struct dmn *g, int64_t newest)
{
	struct store_test *v = NULL;
	size_t n = 0;

	if (store_test_list(g->st, &v, &n) < 0) {
		log_warnx("%s", store_errmsg(g->st));
		return;
	}
	for (size_t k = 0; k < n; k++) {
		if (v[k].id == newest || v[k].status == NULL || strcmp(v[k].status, "running") != 0)
			continue;
		(void)store_event(g->st, v[k].id, NAN, "warn", "restart",
				  "fracrigd started; a newer test was running after this one");
		if (store_test_finish(g->st, v[k].id, "interrupted",
				      "found running at fracrigd start-up behind a newer test") < 0)
			log_warnx("%s", store_errmsg(g->st));
		else
			log_warnx("test %lld was left running by an earlier crash: marked interrupted",
				  (long long)v[k].id);
	}
	store_test_list_free(v, n);
}

/* A test the store still calls running: resume or mark it interrupted.
 * Nobody else writes this database (run_lock_db), so it is a dead
 * process's. */
static void
recover(struct dmn *g)
{
	char err[FR_ERRLEN];
	int64_t id;
	int rc;

	if (store_test_running(g->st, &id) < 0)
		return;
	interrupt_older(g, id);
	if (!g->c.restart_resume) {
		(void)store_event(g->st, id, NAN, "warn", "restart",
				  "fracrigd restarted; [daemon] on_restart = interrupt");
		if (store_test_finish(g->st, id, "interrupted",
				      "fracrigd restarted while the test ran (on_restart = interrupt)") < 0)
			log_warnx("%s", store_errmsg(g->st));
		log_warnx("test %lld was running when fracrigd stopped: marked interrupted", (long long)id);
		return;
	}
	if ((rc = run_ctx_resume(&g->x, &g->c, g->st, id, err, sizeof err)) != 0) {
		log_warnx("test %lld cannot be resumed: %s", (long long)id, err);
		(void)store_test_finish(g->st, id, "interrupted", err);
		run_ctx_clear(&g->x);
		return;
	}
	/* A known state before anything else: whatever the rig was doing when
	 * the daemon died, it is now held safe until PREPARE takes over. */
	if (safety_safe_state(&g->c, g->x.d, NULL, g->x.r.ramp, err, sizeof err) < 0)
		log_warnx("test %lld: safe state on restart: %s", (long long)id, err);
	(void)store_event(g->st, id, clock_now(&g->x.clk), "warn", "restart",
			  RUN_RESTART_FMT, g->x.resumed_at + 1, (long long)seq_ticks(g->x.q));
	dmn_attach(g);
	log_info("test %lld was running: resuming at stage %zu/%zu, test time %.0f s",
		 (long long)id, g->x.resumed_at + 1, g->x.r.n_stages, clock_now(&g->x.clk));
}

static void
reload(struct dmn *g)
{
	char err[FR_ERRLEN], old_db[sizeof g->c.db_path];

	got_hup = 0;
	if (g->running) {
		log_warnx("SIGHUP: not reloading %s: test %lld is running (reload after it ends)",
			  g->conf_path, (long long)g->x.test_id);
		return;
	}
	notify("RELOADING=1");
	snprintf(old_db, sizeof old_db, "%s", g->c.db_path);
	if (dmn_load_config(g, err, sizeof err) < 0) {
		log_warnx("SIGHUP: %s (keeping the old config)", err);
	} else {
		log_info("SIGHUP: reloaded %s", g->conf_path);
		deliver_free(g->dl);    /* a transfer in flight stays pending */
		g->dl = NULL;
		if (run_check_paths(&g->c, 1, err, sizeof err) < 0) {
			/* The lock and socket stay as they are; a new database
			 * that collides with them is not opened. */
			log_msg(LOG_ERR, "SIGHUP: %s", err);
			got_term = 1;
		} else if (strcmp(old_db, g->c.db_path) != 0) {
			store_close(g->st);
			g->st = NULL;
			run_unlock_db(&g->lk);
			if (open_store(g, err, sizeof err) < 0) {
				log_msg(LOG_ERR, "%s", err);
				got_term = 1;
			}
		}
		if (g->st != NULL && deliver_new(&g->dl, &g->c, g->st, err, sizeof err) < 0)
			log_warnx("SIGHUP: %s: reports are not delivered until the [upload] "
				  "section is fixed", err);
	}
	notify("READY=1");
}

/* Ticks that are due, a bounded number per pass so the socket stays live. */
static void
run_ticks(struct dmn *g)
{
	int budget = g->c.clock == CLOCK_VIRTUAL ? 500 : 50;

	while (g->running && budget-- > 0 && clock_due(&g->x.clk, 0) <= 0)
		dmn_tick(g);
}

static int
poll_timeout(const struct dmn *g)
{
	double due;

	if (!g->running)
		return 1000;    /* signals also end the poll early */
	due = clock_due(&g->x.clk, 0);
	return due <= 0 ? 0 : (int)ceil(fmin(due, 1.0) * 1000);
}

static int
serve(struct dmn *g)
{
	struct pollfd pfd[CTL_MAX_CLIENTS + 1 + DELIVER_MAX_FDS];

	while (!got_term) {
		size_t n, m;
		int rc;

		if (got_hup)
			reload(g);
		n = ctl_pollfds(g->ctl, pfd, CTL_MAX_CLIENTS + 1);
		/* the sender's sockets after the control socket's (deliver.h) */
		m = deliver_pollfds(g->dl, pfd + n, DELIVER_MAX_FDS);
		rc = poll(pfd, n + m, deliver_timeout(g->dl, poll_timeout(g)));
		if (rc < 0 && errno != EINTR) {
			log_warn("poll");
			return FR_EIO;
		}
		if (rc > 0)
			ctl_process(g->ctl, pfd, n);
		deliver_process(g->dl, pfd + n, rc > 0 ? m : 0);
		if (g->running)
			run_ticks(g);
	}
	return 0;
}

static int
parse_args(struct dmn *g, int argc, char **argv)
{
	static const struct option longopts[] = {
		{ "config", required_argument, NULL, 'c' },
		{ "db",     required_argument, NULL, 'd' },
		{ "socket", required_argument, NULL, 's' },
		{ "clock",  required_argument, NULL, 'k' },
		{ "verbose", no_argument,      NULL, 'v' },
		{ "help",   no_argument,       NULL, 'h' },
		{ NULL, 0, NULL, 0 }
	};
	int ch;

	g->conf_path = "etc/fracrig.conf";
	opterr = 0;
	while ((ch = getopt_long(argc, argv, "c:d:s:k:nvh", longopts, NULL)) != -1) {
		switch (ch) {
		case 'c': g->conf_path = optarg; break;
		case 'd': g->o_db = optarg; break;
		case 's': g->o_socket = optarg; break;
		case 'n': g->check_only = 1; break;
		case 'v': g->verbose = 1; break;
		case 'h': usage(stdout); exit(0);
		case 'k':
			if (dmn_parse_clock(optarg, &g->o_clock, &g->o_scale) < 0) {
				log_msg(LOG_ERR, "--clock '%s': expected wall, virtual or scaled:N with N > 0",
					optarg);
				return -1;
			}
			g->have_clock = 1;
			break;
		default:
			log_msg(LOG_ERR, "unknown or incomplete option '%s'", argv[optind - 1]);
			usage(stderr);
			return -1;
		}
	}
	if (optind != argc) {
		log_msg(LOG_ERR, "unexpected argument '%s'", argv[optind]);
		usage(stderr);
		return -1;
	}
	return 0;
}

int
main(int argc, char **argv)
{
	struct dmn g;
	struct sigaction sa;
	char err[FR_ERRLEN];
	int code = 1;

	memset(&g, 0, sizeof g);
	g.lk = (struct run_lock)RUN_LOCK_INIT;
	log_init("fracrigd", LOG_INFO);
	if (parse_args(&g, argc, argv) < 0)
		return 2;
	if (g.verbose)
		log_init("fracrigd", LOG_DEBUG);
	if (dmn_load_config(&g, err, sizeof err) < 0) {
		log_msg(LOG_ERR, "%s", err);
		return 2;
	}
	if (run_check_paths(&g.c, 1, err, sizeof err) < 0) {
		log_msg(LOG_ERR, "%s", err);
		rigconf_clear(&g.c);
		return 2;
	}
	if (g.check_only) {
		printf("configuration OK\n");
		rigconf_clear(&g.c);
		return 0;
	}
	memset(&sa, 0, sizeof sa);
	sa.sa_handler = on_signal;
	sigemptyset(&sa.sa_mask);
	sigaction(SIGTERM, &sa, NULL);
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGHUP, &sa, NULL);
	sa.sa_handler = SIG_IGN;
	sigaction(SIGPIPE, &sa, NULL);

	if (run_make_dirs(&g.c, err, sizeof err) != 0 || run_lock_rig(&g.lk, g.c.lock_path, err, sizeof err) < 0 ||
	    open_store(&g, err, sizeof err) < 0 ||
	    deliver_new(&g.dl, &g.c, g.st, err, sizeof err) < 0 ||
	    ctl_open(&g.ctl, g.c.socket_path, dmn_handle, &g, err, sizeof err) < 0) {
		log_msg(LOG_ERR, "%s", err);
		goto out;
	}
	recover(&g);
	log_info("ready: rig '%s', database %s, socket %s, clock %s", g.c.name, g.c.db_path,
		 g.c.socket_path, g.c.clock == CLOCK_WALL ? "wall" :
		 g.c.clock == CLOCK_VIRTUAL ? "virtual" : "scaled");
	notify("READY=1");
	code = serve(&g) < 0 ? 1 : 0;
	notify("STOPPING=1");
	if (g.running)
		dmn_stop_test(&g, "interrupted", "fracrigd stopped (SIGTERM): rig left in its safe state");
	log_info("stopped");
out:
	deliver_free(g.dl);
	run_ctx_clear(&g.x);
	ctl_close(g.ctl);
	store_close(g.st);
	run_unlock(&g.lk);      /* after store_close: see run_lock_db */
	rigconf_clear(&g.c);
	return code;
}
