/* fuzz_modbus.c -- the Modbus client's response decoding: libmodbus's
 * reply checks (MBAP header, function code, byte count, exceptions) and
 * drv_modbus.c's blocks, stale check, status word and regmap_decode, on
 * any bytes a device sends back.
 *
 * No network: the target is linked with -Wl,--wrap=modbus_connect, and
 * the wrapper hands each device's libmodbus context one end of a
 * socketpair (modbus_set_socket) whose other end already holds the
 * fuzzer's bytes and is shut for writing.  So every reply the driver
 * waits for is read from the input, in order, and the end of the input is
 * a connection the device closed.  Every device of the map gets the same
 * bytes.  A reconnect later in the same input is refused (the device
 * stays down), which keeps one input one deterministic conversation.
 *
 * Input: byte 0 picks the map (bit 0: etc/registers.ini, six devices, or
 * a one-device map with every encoding) and the stale check (bit 1); the
 * rest is the reply stream.  Per input: drv_open, three frames, two set
 * points written (stress_sp, temp_sp), three frames, drv_close.
 * Properties: no sanitizer report; the status channel of every frame is a
 * whole number of 16 bits, and a frame with a fault bit is not READY. */
#include <errno.h>
#include <math.h>
#include <modbus.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>
#include "driver.h"
#include "err.h"
#include "fuzz.h"
#include "tc.h"

int __wrap_modbus_connect(modbus_t *ctx);

static char maps[2][320];   /* paths */
static const uint8_t *stream;
static size_t nstream;
static int peers[32], npeers, nconnects;

int
LLVMFuzzerInitialize(int *argc, char ***argv)
{
	/* The map of every encoding on one device, stress, flow and dp
	 * checked for staleness. */
	char map1[2048];

	(void)argc;
	(void)argv;
	if (tc_modbus_map(map1, sizeof map1, 1502, 0, "stress flow dp") < 0)
		fuzz_fail("tc_modbus_map: buffer too small");
	snprintf(maps[0], sizeof maps[0], "%s", fuzz_copy("etc/registers.ini", "registers.ini"));
	snprintf(maps[1], sizeof maps[1], "%s", fuzz_file("one-device.ini", map1, strlen(map1)));
	return 0;
}

int
__wrap_modbus_connect(modbus_t *ctx)
{
	int sv[2];
	size_t off = 0;

	/* Only drv_open's connects (a map has at most 16 devices); the
	 * backoff of a minute keeps reconnects out of one input anyway. */
	if (nconnects++ >= 16 || npeers >= (int)(sizeof peers / sizeof peers[0])) {
		errno = ECONNREFUSED;
		return -1;
	}
	if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) < 0)
		fuzz_fail("socketpair: %s", strerror(errno));
	/* What fits in the socket buffer; the rest is cut (-max_len keeps
	 * inputs far below it). */
	while (off < nstream) {
		ssize_t w = send(sv[1], stream + off, nstream - off, MSG_DONTWAIT | MSG_NOSIGNAL);
		if (w <= 0)
			break;
		off += (size_t)w;
	}
	shutdown(sv[1], SHUT_WR);
	peers[npeers++] = sv[1];
	return modbus_set_socket(ctx, sv[0]);
}

static void
check_frame(const struct frame *f)
{
	double st = f->v[CH_STATUS];
	unsigned bits;

	if (!(st >= 0 && st <= 65535 && st == floor(st)))
		fuzz_fail("status channel %g is not a 16-bit word", st);
	bits = (unsigned)st;
	if ((bits & STATUS_FAULT_MASK) && (bits & STATUS_READY))
		fuzz_fail("status 0x%04x: READY with a fault bit", bits);
}

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	struct drv_config cfg = { .response_timeout = 0.5, .backoff_min = 60, .backoff_max = 60 };
	struct drv *d = NULL;
	struct frame f;
	char err[FR_ERRLEN];
	uint8_t mode;

	if (maps[0][0] == '\0')
		LLVMFuzzerInitialize(NULL, NULL);
	if (size < 1)
		return 0;
	mode = data[0];
	stream = data + 1;
	nstream = size - 1;
	npeers = nconnects = 0;
	cfg.registers = maps[mode & 1];
	if (mode & 2) {
		/* Test time runs a million times faster than the wall, so that
		 * five identical reads are "stale" at once. */
		cfg.stale_time = 1e-3;
		cfg.time_scale = 1e6;
	}
	if (drv_open(&d, "modbus", &cfg, err, sizeof err) == 0) {
		for (int i = 0; i < 6; i++) {
			if (i == 3) {
				(void)drv_write(d, CH_STRESS_SP, 3e6);
				(void)drv_write(d, CH_TEMP_SP, 300.0);
			}
			d->err[0] = '\0';
			if (drv_read_frame(d, &f) == 0)
				check_frame(&f);
			fuzz_debug("frame %d: dp %g stress %g status 0x%x note %s", i, f.v[CH_DP],
				   f.v[CH_STRESS], (unsigned)f.v[CH_STATUS], d->err);
		}
		drv_close(d);
	} else {
		fuzz_debug("drv_open: %s", err);
	}
	for (int i = 0; i < npeers; i++)
		close(peers[i]);
	return 0;
}
