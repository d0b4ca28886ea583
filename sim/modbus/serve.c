/* serve.c -- `fracsim serve`: the virtual rig behind a Modbus TCP gateway.
 *
 * The loop is libmodbus's multi-client server (tests/bandwidth-server-many-up
 * in its tree): one listening socket and the client sockets in one fd_set,
 * select(), accept or modbus_receive + modbus_reply.  It waits in pselect()
 * with SIGTERM and SIGINT blocked everywhere else, so a signal can only
 * arrive there and ends the loop without any global flag. */
#include <errno.h>
#include <math.h>
#include <modbus.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/select.h>
#include <sys/socket.h>
#include <netinet/in.h>
#include <arpa/inet.h>
#include <time.h>
#include <unistd.h>
#include "err.h"
#include "faults.h"
#include "regmap.h"
#include "rig.h"
#include "scene.h"
#include "serve.h"

struct server {
	struct regmap     map;
	struct faults     faults;
	struct rig       *rig;
	double            speed;
	modbus_t         *ctx;
	int               lfd;
	fd_set            fds;
	int               fdmax;
	modbus_mapping_t *mb[REGMAP_MAX_DEV];
	int               by_unit[248];
	double            wall_last;
	double            t_origin;    /* s, rig time of the first write: faults count from it */
	uint16_t          frozen[CH_COUNT][2];
	int               is_frozen[CH_COUNT];
	long              requests;
};

struct serve_opts {
	char     host[128];
	int      port;
	const char *scene, *faults, *registers;
	int      scene_given;
	double   speed;
	uint64_t seed;
};

static double
wall(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

static void
on_signal(int sig)
{
	(void)sig;      /* only to interrupt pselect() */
}

static int
usage(const char *why)
{
	fprintf(stderr, "fracsim serve: %s (usage: fracsim serve [--listen HOST:PORT] [--scene SCENE] "
		"[--speed N] [--faults FILE] [--seed N] [--registers FILE])\n", why);
	return 2;
}

static int
parse_opts(int argc, char **argv, struct serve_opts *o)
{
	char why[600];

	snprintf(o->host, sizeof o->host, "127.0.0.1");
	o->port = 1502;
	o->scene = SCENE_DEFAULT_PATH;
	o->scene_given = 0;
	o->faults = NULL;
	o->registers = "etc/registers.ini";
	o->speed = 1.0;
	o->seed = 1;
	for (int i = 0; i < argc; i++) {
		const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
		char *end;

		if (v == NULL || strncmp(a, "--", 2) != 0) {
			snprintf(why, sizeof why, "'%s': unknown argument or missing value", a);
			return usage(why);
		}
		i++;
		errno = 0;
		if (strcmp(a, "--listen") == 0) {
			const char *colon = strrchr(v, ':');
			long p;
			if (colon == NULL || colon == v || (size_t)(colon - v) >= sizeof o->host ||
			    (p = strtol(colon + 1, &end, 10), *end != '\0' || end == colon + 1) ||
			    p < 0 || p > 65535) {
				snprintf(why, sizeof why, "--listen '%s': expected HOST:PORT, port 0..65535", v);
				return usage(why);
			}
			memcpy(o->host, v, (size_t)(colon - v));
			o->host[colon - v] = '\0';
			o->port = (int)p;
		} else if (strcmp(a, "--speed") == 0) {
			o->speed = strtod(v, &end);
			if (end == v || *end != '\0' || errno == ERANGE || !(o->speed > 0) ||
			    !isfinite(o->speed)) {
				snprintf(why, sizeof why, "--speed '%s': expected a number > 0", v);
				return usage(why);
			}
		} else if (strcmp(a, "--seed") == 0) {
			unsigned long long s = strtoull(v, &end, 10);
			if (end == v || *end != '\0' || errno == ERANGE || v[0] == '-') {
				snprintf(why, sizeof why, "--seed '%s': expected a whole number >= 0", v);
				return usage(why);
			}
			o->seed = s;
		} else if (strcmp(a, "--scene") == 0) {
			o->scene = v;
			o->scene_given = 1;
		} else if (strcmp(a, "--faults") == 0) {
			o->faults = v;
		} else if (strcmp(a, "--registers") == 0) {
			o->registers = v;
		} else {
			snprintf(why, sizeof why, "'%s': unknown option", a);
			return usage(why);
		}
	}
	return 0;
}

/* The register tables of each device, sized to its highest address. */
static int
make_mappings(struct server *s, char *err, size_t errlen)
{
	for (size_t i = 0; i < 248; i++)
		s->by_unit[i] = -1;
	for (size_t d = 0; d < s->map.ndev; d++) {
		int nh = 0, ni = 0, u = s->map.dev[d].unit_id;
		for (int c = 0; c < CH_COUNT; c++) {
			const struct regmap_chan *rc = &s->map.chan[c];
			int top = rc->addr + regmap_width(rc->enc);
			if (rc->dev != (int)d)
				continue;
			if (rc->table == TABLE_HOLDING && top > nh)
				nh = top;
			if (rc->table == TABLE_INPUT && top > ni)
				ni = top;
		}
		if (s->by_unit[u] >= 0) {
			snprintf(err, errlen, "%s:%d: [device %s] unit %d is also device %s's: one gateway "
				 "cannot serve both", s->map.path, s->map.dev[d].line, s->map.dev[d].name, u,
				 s->map.dev[s->by_unit[u]].name);
			return FR_EINVAL;
		}
		s->by_unit[u] = (int)d;
		if ((s->mb[d] = modbus_mapping_new(0, 0, nh, ni)) == NULL) {
			snprintf(err, errlen, "out of memory for device %s's registers", s->map.dev[d].name);
			return FR_ENOMEM;
		}
	}
	return 0;
}

static uint16_t *
regs_of(struct server *s, const struct regmap_chan *rc)
{
	modbus_mapping_t *m = s->mb[rc->dev];

	return (rc->table == TABLE_HOLDING ? m->tab_registers : m->tab_input_registers) + rc->addr;
}

/* The fault schedule's clock: simulated seconds since the first write of
 * a set point (a test starts by writing its set points), -1 before. */
static double
fault_time(const struct server *s)
{
	return s->t_origin >= 0 ? rig_time(s->rig) - s->t_origin : -1.0;
}

/* Physics to now, and the rig-side faults switched on or off. */
static void
step(struct server *s)
{
	double now = wall(), dt = (now - s->wall_last) * s->speed, t;
	int stall = 0;
	double leak = 0;

	s->wall_last = now;
	if (dt > 0)
		(void)rig_advance(s->rig, dt);
	t = fault_time(s);
	for (size_t i = 0; i < s->faults.n; i++) {
		const struct fault *f = &s->faults.f[i];
		if (!faults_active(&s->faults, i, t))
			continue;
		if (f->kind == FAULT_PUMP_STALL)
			stall = 1;
		if (f->kind == FAULT_JACK_LEAK)
			leak = f->value;
	}
	rig_fault_pump_stall(s->rig, stall);
	rig_fault_jack_leak(s->rig, leak);
}

/* Every register of every device from one reading of the rig, with the
 * sensor faults laid over it. */
static void
refresh(struct server *s)
{
	struct frame f;
	double t = fault_time(s);
	int freeze[CH_COUNT] = { 0 };

	rig_read(s->rig, &f);
	for (size_t i = 0; i < s->faults.n; i++) {
		const struct fault *ft = &s->faults.f[i];
		if (!faults_active(&s->faults, i, t) || ft->chan < 0)
			continue;
		if (ft->kind == FAULT_DROPOUT)
			f.v[ft->chan] = NAN;
		else if (ft->kind == FAULT_SPIKE)
			f.v[ft->chan] += ft->value;
		else if (ft->kind == FAULT_FREEZE)
			freeze[ft->chan] = 1;
	}
	for (int c = 0; c < CH_COUNT; c++) {
		const struct regmap_chan *rc = &s->map.chan[c];
		uint16_t *w = regs_of(s, rc);
		if (freeze[c] && s->is_frozen[c]) {
			memcpy(w, s->frozen[c], (size_t)regmap_width(rc->enc) * sizeof *w);
			continue;
		}
		(void)regmap_encode(rc, f.v[c], w, 1);
		s->is_frozen[c] = freeze[c];
		if (freeze[c])
			memcpy(s->frozen[c], w, (size_t)regmap_width(rc->enc) * sizeof *w);
	}
}

/* A write request: apply the set points it touches to the rig first, so
 * that a refused value is an exception and nothing is stored. */
static int
apply_write(struct server *s, int dev, const uint8_t *q, int hdr, int len)
{
	modbus_mapping_t *m = s->mb[dev];
	uint16_t img[MODBUS_MAX_WRITE_REGISTERS + 4];
	int fc = q[hdr], addr = q[hdr + 1] << 8 | q[hdr + 2], n;
	char err[256];

	if (fc == MODBUS_FC_WRITE_SINGLE_REGISTER) {
		n = 1;
	} else {
		n = q[hdr + 3] << 8 | q[hdr + 4];
		if (n < 1 || n > MODBUS_MAX_WRITE_REGISTERS || len < hdr + 6 + 2 * n)
			return MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
	}
	if (addr + n > m->nb_registers)
		return MODBUS_EXCEPTION_ILLEGAL_DATA_ADDRESS;
	for (int c = 0; c < CH_COUNT; c++) {
		const struct regmap_chan *rc = &s->map.chan[c];
		int w = regmap_width(rc->enc);
		uint16_t v[2];
		double si;

		if (rc->dev != dev || rc->table != TABLE_HOLDING || rc->addr + w <= addr ||
		    rc->addr >= addr + n)
			continue;
		if (chan_info((enum chan)c)->kind != CHAN_SP)
			return MODBUS_EXCEPTION_ILLEGAL_DATA_ADDRESS;
		memcpy(img, m->tab_registers + rc->addr, (size_t)w * sizeof *img);
		for (int k = 0; k < w; k++) {
			int a = rc->addr + k;
			if (a < addr || a >= addr + n)
				continue;
			img[k] = fc == MODBUS_FC_WRITE_SINGLE_REGISTER
				 ? (uint16_t)(q[hdr + 3] << 8 | q[hdr + 4])
				 : (uint16_t)(q[hdr + 6 + 2 * (a - addr)] << 8 | q[hdr + 7 + 2 * (a - addr)]);
		}
		memcpy(v, img, (size_t)w * sizeof *v);
		si = regmap_decode(rc, v);
		if (rig_set(s->rig, (enum chan)c, si, err, sizeof err) < 0)
			return MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
	}
	return 0;
}

static void
sleep_wall(double sec)
{
	struct timespec ts = { (time_t)sec, (long)((sec - floor(sec)) * 1e9) };

	while (nanosleep(&ts, &ts) < 0 && errno == EINTR)
		;
}

static void
handle(struct server *s, const uint8_t *q, int len)
{
	int hdr = modbus_get_header_length(s->ctx);
	int unit = q[hdr - 1], fc = q[hdr], dev, ex = 0;
	double t = fault_time(s);

	s->requests++;
	dev = unit < 248 ? s->by_unit[unit] : -1;
	if (dev < 0) {
		modbus_reply_exception(s->ctx, q, MODBUS_EXCEPTION_GATEWAY_TARGET);
		return;
	}
	for (size_t i = 0; i < s->faults.n; i++) {
		const struct fault *f = &s->faults.f[i];
		if (!faults_active(&s->faults, i, t) || (f->device >= 0 && f->device != dev))
			continue;
		if (f->kind == FAULT_DELAY)
			sleep_wall(f->delay);
		if (f->kind == FAULT_EXCEPTION && (fc == MODBUS_FC_READ_HOLDING_REGISTERS ||
						   fc == MODBUS_FC_READ_INPUT_REGISTERS))
			ex = f->code;
	}
	refresh(s);
	if (ex == 0 && fc == MODBUS_FC_WRITE_AND_READ_REGISTERS)
		ex = MODBUS_EXCEPTION_ILLEGAL_FUNCTION;
	if (ex == 0 && (fc == MODBUS_FC_WRITE_SINGLE_REGISTER || fc == MODBUS_FC_WRITE_MULTIPLE_REGISTERS))
		ex = apply_write(s, dev, q, hdr, len);
	if (fc == MODBUS_FC_READ_HOLDING_REGISTERS || fc == MODBUS_FC_READ_INPUT_REGISTERS)
		faults_count_read(&s->faults, &s->map, t, dev, fc == MODBUS_FC_READ_HOLDING_REGISTERS
				  ? TABLE_HOLDING : TABLE_INPUT, q[hdr + 1] << 8 | q[hdr + 2],
				  q[hdr + 3] << 8 | q[hdr + 4]);
	if (ex != 0) {
		modbus_reply_exception(s->ctx, q, (unsigned)ex);
		return;
	}
	modbus_reply(s->ctx, q, len, s->mb[dev]);
	if (s->t_origin < 0 && (fc == MODBUS_FC_WRITE_SINGLE_REGISTER ||
				fc == MODBUS_FC_WRITE_MULTIPLE_REGISTERS))
		s->t_origin = rig_time(s->rig);
}

static int
dropping(const struct server *s)
{
	for (size_t i = 0; i < s->faults.n; i++)
		if (s->faults.f[i].kind == FAULT_DROP && faults_active(&s->faults, i, fault_time(s)))
			return 1;
	return 0;
}

static void
drop_client(struct server *s, int fd)
{
	close(fd);
	FD_CLR(fd, &s->fds);
}

static void
serve_fd(struct server *s, int fd)
{
	uint8_t q[MODBUS_TCP_MAX_ADU_LENGTH];
	int rc;

	if (fd == s->lfd) {
		int c = accept(s->lfd, NULL, NULL);
		if (c < 0)
			return;
		if (dropping(s) || c >= FD_SETSIZE) {
			faults_count_refused(&s->faults, fault_time(s));
			close(c);
			return;
		}
		FD_SET(c, &s->fds);
		if (c > s->fdmax)
			s->fdmax = c;
		return;
	}
	modbus_set_socket(s->ctx, fd);
	rc = modbus_receive(s->ctx, q);
	if (rc > 0)
		handle(s, q, rc);
	else if (rc < 0)
		drop_client(s, fd);
}

static int
loop(struct server *s, const sigset_t *waitmask)
{
	for (;;) {
		fd_set rd = s->fds;
		struct timespec tmo = { 0, 20 * 1000000L };
		int n = pselect(s->fdmax + 1, &rd, NULL, NULL, &tmo, waitmask);

		if (n < 0 && errno == EINTR)
			return 0;
		if (n < 0) {
			fprintf(stderr, "fracsim serve: select: %s\n", strerror(errno));
			return 1;
		}
		step(s);
		if (dropping(s))
			for (int fd = 0; fd <= s->fdmax; fd++)
				if (fd != s->lfd && FD_ISSET(fd, &s->fds))
					drop_client(s, fd);
		for (int fd = 0; n > 0 && fd <= s->fdmax; fd++)
			if (FD_ISSET(fd, &rd) && (fd == s->lfd || FD_ISSET(fd, &s->fds)))
				serve_fd(s, fd);
	}
}

static int
setup(struct server *s, const struct serve_opts *o, char *err, size_t errlen)
{
	struct scene sc;
	int rc;

	s->speed = o->speed;
	if ((rc = regmap_load(&s->map, o->registers, err, errlen)) < 0)
		return rc;
	if (o->faults && (rc = faults_load(&s->faults, o->faults, &s->map, err, errlen)) < 0)
		return rc;
	/* Never the bare built-in defaults: without --scene, the calibrated
	 * scene the rig config names (SCENE_DEFAULT_PATH), or an error saying
	 * it is the default that is missing. */
	if ((rc = scene_load(&sc, o->scene, err, errlen)) < 0) {
		if (!o->scene_given) {
			size_t n = strlen(err);
			snprintf(err + n, errlen - n, " (the default scene; run from the top of the "
				 "tree, or give --scene FILE)");
		}
		return rc;
	}
	if ( (rc = rig_new(&s->rig, &sc, o->seed, err, errlen)) < 0)
		return rc;
	if ((rc = make_mappings(s, err, errlen)) < 0)
		return rc;
	if ((s->ctx = modbus_new_tcp(o->host, o->port)) == NULL ||
	    (s->lfd = modbus_tcp_listen(s->ctx, 16)) < 0) {
		snprintf(err, errlen, "cannot listen on %s:%d: %s", o->host, o->port,
			 modbus_strerror(errno));
		return FR_EIO;
	}
	return 0;
}

int
serve_main(int argc, char **argv)
{
	struct server *s = calloc(1, sizeof *s);
	struct serve_opts o;
	struct sigaction sa;
	struct sockaddr_in sin;
	socklen_t slen = sizeof sin;
	sigset_t block, old;
	char err[FR_ERRLEN];
	int rc = 2;

	if (s == NULL)
		return 1;
	s->lfd = -1;
	s->t_origin = -1;
	if (parse_opts(argc, argv, &o) != 0)
		goto out;
	memset(&sa, 0, sizeof sa);
	sa.sa_handler = on_signal;
	sigemptyset(&sa.sa_mask);
	sigaction(SIGTERM, &sa, NULL);
	sigaction(SIGINT, &sa, NULL);
	signal(SIGPIPE, SIG_IGN);
	sigemptyset(&block);
	sigaddset(&block, SIGTERM);
	sigaddset(&block, SIGINT);
	sigprocmask(SIG_BLOCK, &block, &old);
	if (setup(s, &o, err, sizeof err) < 0) {
		fprintf(stderr, "fracsim serve: %s\n", err);
		goto out;
	}
	FD_ZERO(&s->fds);
	FD_SET(s->lfd, &s->fds);
	s->fdmax = s->lfd;
	if (getsockname(s->lfd, (struct sockaddr *)&sin, &slen) == 0)
		o.port = ntohs(sin.sin_port);
	/* One line, with the scene in use: a served rig that answers with
	 * another sample than the in-process one must say so at once. */
	printf("fracsim serve: listening on %s:%d (%zu devices, speed %gx, scene %s%s, seed %llu)\n",
	       o.host, o.port, s->map.ndev, o.speed, o.scene, o.scene_given ? "" : " (default)",
	       (unsigned long long)o.seed);
	fflush(stdout);
	s->wall_last = wall();
	rc = loop(s, &old);
	printf("fracsim serve: stopped after %ld requests, %.1f s simulated\n", s->requests,
	       rig_time(s->rig));
out:
	for (int fd = 0; s->lfd >= 0 && fd <= s->fdmax; fd++)
		if (FD_ISSET(fd, &s->fds))
			close(fd);
	if (s->ctx)
		modbus_free(s->ctx);
	for (size_t d = 0; d < REGMAP_MAX_DEV; d++)
		modbus_mapping_free(s->mb[d]);
	rig_free(s->rig);
	free(s);
	return rc;
}
