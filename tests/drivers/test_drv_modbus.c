/* test_drv_modbus.c -- the modbus backend against a real libmodbus server
 * on loopback, in a thread of this test: values through every encoding,
 * block reads, writes, exception mapping, timeouts, reconnect with
 * backoff, set points kept across an outage, stale detection. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <errno.h>
#include <math.h>
#include <modbus.h>
#include <netinet/in.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/select.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>
#include "driver.h"
#include "regmap.h"
#include "tc.h"

/* The response timeout of the cases that are not about timeouts: long
 * enough that a loaded machine never turns a slow reply into a fault. */
#define RTO_SURE 5.0

#define near(a, b, eps) assert_true(fabs((double)(a) - (double)(b)) <= (eps))

/* Two devices behind one server (the server ignores the unit id: device
 * b's registers sit at 100 and up): tc_modbus_map's map of every encoding,
 * with stress checked for staleness.  Blocks: a holding 0..11, a input
 * 0..9, b input 100..107, b holding 120 (the gap at 10..99 keeps blocks
 * honest). */
#define NBLOCKS 4

struct srv {
	pthread_t         th;
	pthread_mutex_t   mu;
	modbus_t         *ctx;
	modbus_mapping_t *mb;
	int               lfd, port, stop;
	pthread_cond_t    cv;
	int               exception;   /* reply to reads with this code */
	int               hold;        /* keep every reply until cleared */
	int               held;        /* requests the server is holding now */
	int               refuse;      /* close every connection */
	long              epoch;       /* server loop passes (set() waits on it) */
	long              reads, writes;
	struct regmap     map;
	char              dir[256], path[320];
};

static void *
srv_main(void *arg)
{
	struct srv *s = arg;
	fd_set all, rd;
	int fdmax = s->lfd;

	FD_ZERO(&all);
	FD_SET(s->lfd, &all);
	for (;;) {
		struct timeval tv = { 0, 5000 };
		int stop, refuse;

		pthread_mutex_lock(&s->mu);
		stop = s->stop;
		refuse = s->refuse;
		pthread_mutex_unlock(&s->mu);
		if (stop)
			break;
		if (refuse)
			for (int fd = 0; fd <= fdmax; fd++)
				if (fd != s->lfd && FD_ISSET(fd, &all)) {
					close(fd);
					FD_CLR(fd, &all);
				}
		/* Every setting read above is now in force: tell set(). */
		pthread_mutex_lock(&s->mu);
		s->epoch++;
		pthread_cond_broadcast(&s->cv);
		pthread_mutex_unlock(&s->mu);
		rd = all;
		if (select(fdmax + 1, &rd, NULL, NULL, &tv) <= 0)
			continue;
		for (int fd = 0; fd <= fdmax; fd++) {
			uint8_t q[MODBUS_TCP_MAX_ADU_LENGTH];
			int n, hdr, fc, ex;

			if (!FD_ISSET(fd, &rd))
				continue;
			if (fd == s->lfd) {
				int c = accept(s->lfd, NULL, NULL);
				if (c >= 0 && (refuse || c >= FD_SETSIZE)) {
					close(c);
				} else if (c >= 0) {
					FD_SET(c, &all);
					if (c > fdmax)
						fdmax = c;
				}
				continue;
			}
			modbus_set_socket(s->ctx, fd);
			if ((n = modbus_receive(s->ctx, q)) <= 0) {
				if (n < 0) {
					close(fd);
					FD_CLR(fd, &all);
				}
				continue;
			}
			hdr = modbus_get_header_length(s->ctx);
			fc = q[hdr];
			pthread_mutex_lock(&s->mu);
			if (fc == MODBUS_FC_READ_HOLDING_REGISTERS || fc == MODBUS_FC_READ_INPUT_REGISTERS)
				s->reads++;
			else
				s->writes++;
			/* A device that does not answer: the reply waits for
			 * the test, not for a time, so only the client's
			 * response timeout can end the client's wait. */
			s->held++;
			pthread_cond_broadcast(&s->cv);
			while (s->hold && !s->stop)
				pthread_cond_wait(&s->cv, &s->mu);
			s->held--;
			ex = s->exception;
			if (ex && (fc == MODBUS_FC_READ_HOLDING_REGISTERS || fc == MODBUS_FC_READ_INPUT_REGISTERS ||
				   ex == MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE))
				modbus_reply_exception(s->ctx, q, (unsigned)ex);
			else
				modbus_reply(s->ctx, q, n, s->mb);
			pthread_mutex_unlock(&s->mu);
		}
	}
	for (int fd = 0; fd <= fdmax; fd++)
		if (FD_ISSET(fd, &all))
			close(fd);
	return NULL;
}

static uint16_t *
regs(struct srv *s, enum chan c)
{
	const struct regmap_chan *rc = &s->map.chan[c];

	return (rc->table == TABLE_HOLDING ? s->mb->tab_registers : s->mb->tab_input_registers) + rc->addr;
}

/* The known image: SI values of every channel, encoded by the map. */
static const double image[CH_COUNT] = {
	[CH_STRESS_SP] = 27e6, [CH_RAMP_SP] = 0.7e6 / 60, [CH_FLOW_SP] = 200e-6 / 60,
	[CH_BPR_SP] = 0.5e6, [CH_TEMP_SP] = 299.15, [CH_STIR_SP] = 5.0,
	[CH_FINES_SP] = 0.1, [CH_ROUTE_SP] = 1, [CH_STRESS] = 26.95e6,
	[CH_FLOW] = 199.9e-6 / 60, [CH_PUMP_VOL] = 1.234e-3, [CH_P_OUT] = 101.3e3,
	[CH_P_IN] = 103.25e3, [CH_DP] = 1959.0, [CH_TEMP] = 299.14, [CH_WIDTH_L] = 3.961e-3,
	[CH_WIDTH_R] = 3.959e-3, [CH_STIR] = 4.98, [CH_STATUS] = STATUS_READY,
};

static int
setup(void **state)
{
	struct srv *s = calloc(1, sizeof *s);
	struct sockaddr_in sin;
	socklen_t len = sizeof sin;
	char text[4096], err[FR_ERRLEN];

	assert_non_null(s);
	pthread_mutex_init(&s->mu, NULL);
	pthread_cond_init(&s->cv, NULL);
	s->ctx = modbus_new_tcp("127.0.0.1", 0);
	assert_non_null(s->ctx);
	s->lfd = modbus_tcp_listen(s->ctx, 8);
	assert_true(s->lfd >= 0);
	assert_int_equal(getsockname(s->lfd, (struct sockaddr *)&sin, &len), 0);
	s->port = ntohs(sin.sin_port);
	s->mb = modbus_mapping_new(0, 0, 130, 110);
	assert_non_null(s->mb);
	assert_int_equal(tc_modbus_map(text, sizeof text, s->port, s->port, "stress"), 0);
	assert_int_equal(tc_tmpdir(s->dir, sizeof s->dir, "drv-modbus"), 0);
	snprintf(s->path, sizeof s->path, "%s/map.ini", s->dir);
	assert_int_equal(tc_write(s->path, text), 0);
	assert_int_equal(regmap_parse(&s->map, s->path, text, err, sizeof err), 0);
	for (int c = 0; c < CH_COUNT; c++)
		assert_int_equal(regmap_encode(&s->map.chan[c], image[c], regs(s, (enum chan)c), 0), 0);
	assert_int_equal(pthread_create(&s->th, NULL, srv_main, s), 0);
	*state = s;
	return 0;
}

static int
teardown(void **state)
{
	struct srv *s = *state;

	pthread_mutex_lock(&s->mu);
	s->stop = 1;
	pthread_cond_broadcast(&s->cv);
	pthread_mutex_unlock(&s->mu);
	pthread_join(s->th, NULL);
	close(s->lfd);
	modbus_mapping_free(s->mb);
	modbus_free(s->ctx);
	assert_int_equal(tc_rmtree(s->dir), 0);
	pthread_mutex_destroy(&s->mu);
	pthread_cond_destroy(&s->cv);
	free(s);
	return 0;
}

static struct drv *
open_drv(struct srv *s, double rto, double stale, double scale)
{
	struct drv_config cfg = {
		.registers = s->path, .response_timeout = rto, .byte_timeout = 0.05,
		.stale_time = stale, .backoff_min = 0.01, .backoff_max = 0.04, .time_scale = scale,
	};
	struct drv *d = NULL;
	char err[FR_ERRLEN] = "";

	assert_int_equal(drv_open(&d, "modbus", &cfg, err, sizeof err), 0);
	assert_non_null(d);
	return d;
}

/* Change a server setting and return once the server loop has started a
 * pass with it (two epochs later), so the next request meets it; a fixed
 * pause would not be enough on a loaded machine. */
static void
set(struct srv *s, int *field, int v)
{
	long e;

	pthread_mutex_lock(&s->mu);
	*field = v;
	pthread_cond_broadcast(&s->cv);
	e = s->epoch;
	while (s->epoch < e + 2 && s->held == 0)
		pthread_cond_wait(&s->cv, &s->mu);
	pthread_mutex_unlock(&s->mu);
}

static void
pause_ms(int ms)
{
	struct timespec ts = { ms / 1000, (ms % 1000) * 1000000L };

	nanosleep(&ts, NULL);
}

static void
test_frame_every_encoding(void **state)
{
	struct srv *s = *state;
	struct drv *d = open_drv(s, RTO_SURE, 0, 1);
	struct frame f;
	long before;

	pthread_mutex_lock(&s->mu);
	before = s->reads;
	pthread_mutex_unlock(&s->mu);
	assert_int_equal(drv_read_frame(d, &f), 0);
	assert_string_equal(d->err, "");
	/* float32 carries 7 digits; the integers their scale */
	for (int c = 0; c < CH_COUNT; c++)
		near(f.v[c], image[c], fabs(image[c]) * 2e-7 + (c == CH_TEMP || c == CH_TEMP_SP ? 0.005 : 0) +
		     (c == CH_STIR || c == CH_STIR_SP ? 0.1 / 60 / 2 : 0) + (c == CH_PUMP_VOL ? 1e-9 : 0));
	/* one request per block of contiguous registers */
	pthread_mutex_lock(&s->mu);
	assert_int_equal(s->reads - before, NBLOCKS);
	pthread_mutex_unlock(&s->mu);
	drv_close(d);
}

static void
test_write_set_point(void **state)
{
	struct srv *s = *state;
	struct drv *d = open_drv(s, RTO_SURE, 0, 1);
	uint16_t w[2];

	assert_int_equal(drv_write(d, CH_FLOW_SP, 150e-6 / 60), 0);
	pthread_mutex_lock(&s->mu);
	memcpy(w, regs(s, CH_FLOW_SP), sizeof w);
	pthread_mutex_unlock(&s->mu);
	near(regmap_get_f32(w, ENC_F32_BADC), 150.0, 1e-4);
	assert_int_equal(drv_write(d, CH_TEMP_SP, 353.15), 0);     /* 80 C */
	pthread_mutex_lock(&s->mu);
	assert_int_equal(regs(s, CH_TEMP_SP)[0], 8000);
	pthread_mutex_unlock(&s->mu);
	/* a value the encoding cannot hold: refused before the wire */
	assert_int_equal(drv_write(d, CH_STIR_SP, 1e6), FR_ERANGE);
	assert_non_null(strstr(d->err, "stir_sp"));
	assert_non_null(strstr(d->err, "cannot be written as u16"));
	assert_int_equal(drv_write(d, CH_DP, 1.0), FR_EINVAL);
	assert_non_null(strstr(d->err, "dp is not a set point"));
	drv_close(d);
}

static void
test_exceptions(void **state)
{
	struct srv *s = *state;
	struct drv *d = open_drv(s, RTO_SURE, 0, 1);
	struct frame f;

	set(s, &s->exception, MODBUS_EXCEPTION_SLAVE_OR_SERVER_FAILURE);
	assert_int_equal(drv_read_frame(d, &f), 0);
	assert_true(isnan(f.v[CH_DP]));
	assert_true(isnan(f.v[CH_STRESS]));
	assert_true(((unsigned)f.v[CH_STATUS] & STATUS_SENSOR_FAULT) != 0);
	assert_true(((unsigned)f.v[CH_STATUS] & STATUS_READY) == 0);
	assert_non_null(strstr(d->err, "b: reading dp, temp, width_l, width_r, stir (input 100..107): "
				       "exception: Slave device or server failure"));
	set(s, &s->exception, MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE);
	assert_int_equal(drv_write(d, CH_STRESS_SP, 10e6), FR_EDRIVER);
	assert_non_null(strstr(d->err, "a: writing stress_sp = 1e+07 Pa: exception: Illegal data value"));
	set(s, &s->exception, 0);
	assert_int_equal(drv_read_frame(d, &f), 0);
	near(f.v[CH_DP], 1959.0, 1e-3);
	drv_close(d);
}

static double
now_s(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* Read frames until done(f) or a generous wall-clock deadline: a wait on
 * a condition, bounded so that a broken driver fails instead of hanging.
 * The short pause between reads lets the wall-clock backoff run out. */
static int
read_until(struct drv *d, struct frame *f, int (*done)(const struct drv *, const struct frame *))
{
	double end = now_s() + 30.0;

	while (now_s() < end) {
		pause_ms(2);
		assert_int_equal(drv_read_frame(d, f), 0);
		if (done(d, f))
			return 1;
	}
	return 0;
}

static int
has_readings(const struct drv *d, const struct frame *f)
{
	(void)d;
	return isfinite(f->v[CH_DP] + f->v[CH_STRESS]);
}

static int
reconnected_a(const struct drv *d, const struct frame *f)
{
	(void)f;
	return strstr(d->err, "a: reconnected after") != NULL;
}

static void
test_timeout_then_reconnect(void **state)
{
	struct srv *s = *state;
	struct drv *d = open_drv(s, 0.1, 0, 1);
	struct frame f;
	int held;

	/* The server keeps its replies until the test lets them go, so the
	 * read can only come back because the response timeout ended it. */
	set(s, &s->hold, 1);
	assert_int_equal(drv_read_frame(d, &f), 0);
	pthread_mutex_lock(&s->mu);
	held = s->held;
	pthread_mutex_unlock(&s->mu);
	assert_int_equal(held, 1);      /* still holding the first request */
	assert_true(((unsigned)f.v[CH_STATUS] & STATUS_COMMS_FAULT) != 0);
	assert_true(isnan(f.v[CH_DP]) && isnan(f.v[CH_STRESS]));
	assert_non_null(strstr(d->err, "failed: Connection timed out: device down, retry in 0.01 s"));
	set(s, &s->hold, 0);
	assert_true(read_until(d, &f, has_readings));
	near(f.v[CH_DP], 1959.0, 1e-3);
	near(f.v[CH_STRESS], 26.95e6, 10.0);
	drv_close(d);
}

static void
test_outage_keeps_set_points(void **state)
{
	struct srv *s = *state;
	struct drv *d = open_drv(s, 0.1, 0, 1);
	struct frame f;
	uint16_t w[2];

	/* set() returns once the server has closed every connection */
	set(s, &s->refuse, 1);
	assert_int_equal(drv_read_frame(d, &f), 0);
	assert_true(((unsigned)f.v[CH_STATUS] & STATUS_COMMS_FAULT) != 0);
	assert_true(isnan(f.v[CH_DP]));
	/* written while the jack is away: kept, sent on reconnect */
	assert_int_equal(drv_write(d, CH_STRESS_SP, 9e6), 0);
	/* while the server refuses, every frame (retries included) is a
	 * comms fault */
	for (int i = 0; i < 10; i++) {
		pause_ms(10);
		assert_int_equal(drv_read_frame(d, &f), 0);
		assert_true(((unsigned)f.v[CH_STATUS] & STATUS_COMMS_FAULT) != 0);
	}
	set(s, &s->refuse, 0);
	assert_true(read_until(d, &f, reconnected_a));
	pthread_mutex_lock(&s->mu);
	memcpy(w, regs(s, CH_STRESS_SP), sizeof w);
	pthread_mutex_unlock(&s->mu);
	near(regmap_get_f32(w, ENC_F32_ABCD), 9.0, 1e-6);
	drv_close(d);
}

static void
test_stale_reading(void **state)
{
	struct srv *s = *state;
	/* 1000 test seconds per wall second: a 20 s stale_time is 20 ms;
	 * stale also takes 5 identical reads in a row */
	struct drv *d = open_drv(s, RTO_SURE, 20.0, 1000.0);
	struct frame f;

	assert_int_equal(drv_read_frame(d, &f), 0);
	near(f.v[CH_STRESS], 26.95e6, 10.0);
	/* long enough, but not yet repeated enough: still a reading */
	pause_ms(40);
	assert_int_equal(drv_read_frame(d, &f), 0);
	near(f.v[CH_STRESS], 26.95e6, 10.0);
	for (int i = 0; i < 4; i++)
		assert_int_equal(drv_read_frame(d, &f), 0);
	assert_true(isnan(f.v[CH_STRESS]));
	assert_true(((unsigned)f.v[CH_STATUS] & STATUS_SENSOR_FAULT) != 0);
	assert_non_null(strstr(d->err, "a: stress stale: unchanged for more than stale_time 20 s"));
	/* dp is not marked stale in the map: an unchanged dp is a reading */
	near(f.v[CH_DP], 1959.0, 1e-3);
	/* it moves again: a reading again */
	pthread_mutex_lock(&s->mu);
	regmap_encode(&s->map.chan[CH_STRESS], 26.96e6, regs(s, CH_STRESS), 0);
	pthread_mutex_unlock(&s->mu);
	assert_int_equal(drv_read_frame(d, &f), 0);
	near(f.v[CH_STRESS], 26.96e6, 10.0);
	drv_close(d);
}

static void
test_open_without_server(void **state)
{
	struct srv *s = *state;
	char text[4096], path[340], err[FR_ERRLEN] = "", want[96];
	struct drv_config cfg = { 0 };
	struct drv *d = (struct drv *)1;
	int port;

	/* A port nothing listens on: bound (so no one else can take it
	 * while the test runs) but never listening, so a connect is
	 * refused. */
	struct sockaddr_in sin = { .sin_family = AF_INET, .sin_port = 0,
				   .sin_addr.s_addr = htonl(INADDR_LOOPBACK) };
	socklen_t len = sizeof sin;
	int fd = socket(AF_INET, SOCK_STREAM, 0);

	assert_true(fd >= 0);
	assert_int_equal(bind(fd, (struct sockaddr *)&sin, sizeof sin), 0);
	assert_int_equal(getsockname(fd, (struct sockaddr *)&sin, &len), 0);
	port = ntohs(sin.sin_port);
	assert_int_equal(tc_modbus_map(text, sizeof text, port, port, "stress"), 0);
	snprintf(path, sizeof path, "%s.none", s->path);
	assert_int_equal(tc_write(path, text), 0);
	cfg.registers = path;
	assert_int_equal(drv_open(&d, "modbus", &cfg, err, sizeof err), FR_EDRIVER);
	assert_null(d);
	snprintf(want, sizeof want, "modbus: cannot connect to device a at 127.0.0.1:%d unit 1: ", port);
	assert_non_null(strstr(err, want));
	cfg.registers = NULL;
	assert_int_equal(drv_open(&d, "modbus", &cfg, err, sizeof err), FR_EMISSING);
	assert_non_null(strstr(err, "no register map"));
	close(fd);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_frame_every_encoding, setup, teardown),
		cmocka_unit_test_setup_teardown(test_write_set_point, setup, teardown),
		cmocka_unit_test_setup_teardown(test_exceptions, setup, teardown),
		cmocka_unit_test_setup_teardown(test_timeout_then_reconnect, setup, teardown),
		cmocka_unit_test_setup_teardown(test_outage_keeps_set_points, setup, teardown),
		cmocka_unit_test_setup_teardown(test_stale_reading, setup, teardown),
		cmocka_unit_test_setup_teardown(test_open_without_server, setup, teardown),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
