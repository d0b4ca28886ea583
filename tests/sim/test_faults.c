/* test_faults.c -- the fault schedule of fracsim serve: a good file read
 * into SI, its windows, its counted faults, and the rejections with their
 * file:line. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "err.h"
#include "faults.h"

static struct regmap map;

static int
setup(void **state)
{
	char err[FR_ERRLEN];

	(void)state;
	assert_int_equal(regmap_load(&map, "etc/registers.ini", err, sizeof err), 0);
	return 0;
}

static void
test_good_schedule(void **state)
{
	static const char text[] =
		"# faults\n"
		"[fault a]\nkind = drop\nat = 1.5 h\nduration = 30 s\n"
		"[fault b]\nkind = delay\ndevice = daq\ndelay = 300 ms\nat = 10 min\nduration = 5 s\n"
		"[fault c]\nkind = spike\nchannel = dp\nvalue = 50 kPa\nat = 100 s\nduration = 2 s\n"
		"[fault d]\nkind = jack_leak\nvalue = 0.6 MPa/min\nat = 0 s\nduration = 1 min\n"
		"[fault e]\nkind = exception\ndevice = jack\ncode = 2\nat = 1 s\nduration = 1 s\n"
		"[fault f]\nkind = spike\nchannel = temp\nvalue = 5 K\nat = 1 s\nduration = 1 s\n";
	struct faults fs;
	char err[FR_ERRLEN] = "";

	(void)state;
	assert_int_equal(faults_parse(&fs, "f.ini", text, &map, err, sizeof err), 0);
	assert_int_equal(fs.n, 6);
	assert_int_equal(fs.f[0].kind, FAULT_DROP);
	assert_true(fs.f[0].at == 5400 && fs.f[0].duration == 30);
	assert_true(fs.f[0].device == -1);
	assert_int_equal(fs.f[1].device, regmap_dev_by_name(&map, "daq"));
	assert_true(fabs(fs.f[1].delay - 0.3) < 1e-12);
	assert_int_equal(fs.f[2].chan, CH_DP);
	assert_true(fs.f[2].value == 50e3);
	assert_true(fabs(fs.f[3].value - 0.6e6 / 60) < 1e-9);
	assert_int_equal(fs.f[4].code, 2);
	assert_true(fabs(fs.f[5].value - 5.0) < 1e-9);   /* a difference, not 5 K absolute */
	assert_string_equal(fault_kind_name(fs.f[3].kind), "jack_leak");
	/* [at, at + duration) */
	assert_false(faults_active(&fs, 2, 99.999));
	assert_true(faults_active(&fs, 2, 100));
	assert_true(faults_active(&fs, 2, 101.9));
	assert_false(faults_active(&fs, 2, 102));
	assert_false(faults_active(&fs, 9, 100));
}

/* A counted fault is on from its start until it has seen its reads, and
 * counts only the reads it concerns, whatever the time between them. */
static void
test_counted(void **state)
{
	static const char text[] =
		"[fault exc]\nkind = exception\ndevice = daq\nat = 100 s\nreads = 3\n"
		"[fault frz]\nkind = freeze\nchannel = dp\nat = 0 s\nreads = 2\n"
		"[fault stall]\nkind = pump_stall\nat = 0 s\nreads = 4\n"
		"[fault drop]\nkind = drop\nat = 0 s\nreads = 2\n"
		"[fault leak]\nkind = jack_leak\nvalue = 1 MPa/min\ndevice = jack\nat = 0 s\n"
		"reads = 2\n";
	int daq = regmap_dev_by_name(&map, "daq"), jack = regmap_dev_by_name(&map, "jack");
	const struct regmap_chan *dp = &map.chan[CH_DP];
	struct faults fs;
	char err[FR_ERRLEN] = "";

	(void)state;
	assert_int_equal(faults_parse(&fs, "f.ini", text, &map, err, sizeof err), 0);
	assert_int_equal(fs.n, 5);
	assert_true(fs.f[0].reads == 3 && fs.f[0].duration == 0);
	/* Not before its start, and reads before it do not count. */
	assert_false(faults_active(&fs, 0, 99.9));
	faults_count_read(&fs, &map, 99.9, daq, TABLE_INPUT, 0, 10);
	assert_int_equal(fs.f[0].seen, 0);
	/* Time alone never ends it: a day later it is still on. */
	assert_true(faults_active(&fs, 0, 100));
	assert_true(faults_active(&fs, 0, 86500));
	/* Another device's reads are not its own. */
	faults_count_read(&fs, &map, 200, jack, TABLE_INPUT, 0, 2);
	assert_int_equal(fs.f[0].seen, 0);
	for (int k = 0; k < 3; k++) {
		assert_true(faults_active(&fs, 0, 200 + k));
		faults_count_read(&fs, &map, 200 + k, daq, TABLE_INPUT, 0, 10);
	}
	assert_int_equal(fs.f[0].seen, 3);
	assert_false(faults_active(&fs, 0, 203));
	/* The freeze counted only the two daq reads that covered dp's
	 * registers (the first, at 99.9 s, and the next); the jack read and a
	 * daq read beside dp do not count. */
	assert_int_equal(fs.f[1].seen, 2);
	assert_false(faults_active(&fs, 1, 203));
	fs.f[1].seen = 0;
	faults_count_read(&fs, &map, 300, daq, TABLE_INPUT, dp->addr + 2, 2);
	faults_count_read(&fs, &map, 300, daq, TABLE_HOLDING, dp->addr, 2);
	assert_int_equal(fs.f[1].seen, 0);
	faults_count_read(&fs, &map, 300, daq, TABLE_INPUT, dp->addr + 1, 1);
	assert_int_equal(fs.f[1].seen, 1);
	/* The stall counts every read: 1 + 1 + 3 above, so it ended at 4. */
	assert_int_equal(fs.f[2].seen, 4);
	assert_false(faults_active(&fs, 2, 300));
	/* The leak counts only the jack's reads: one so far. */
	assert_int_equal(fs.f[4].seen, 1);
	assert_true(faults_active(&fs, 4, 300));
	/* The drop counts the connections it refuses, not reads. */
	assert_int_equal(fs.f[3].seen, 0);
	faults_count_refused(&fs, 300);
	assert_true(faults_active(&fs, 3, 300));
	faults_count_refused(&fs, 301);
	assert_false(faults_active(&fs, 3, 301));
	faults_count_refused(&fs, 302);
	assert_int_equal(fs.f[3].seen, 2);
}

/* A fault that starts after N reads starts on its own count, not the
 * clock: the reads before the first write (t < 0) and those it does not
 * concern do not move it; the read that completes the start does not
 * count towards the end. */
static void
test_after(void **state)
{
	static const char text[] =
		"[fault spike]\nkind = spike\nchannel = dp\nvalue = 50 kPa\nafter = 2\nreads = 2\n"
		"[fault drop]\nkind = drop\ndevice = daq\nafter = 1\nreads = 1\n";
	int daq = regmap_dev_by_name(&map, "daq"), jack = regmap_dev_by_name(&map, "jack");
	struct faults fs;
	char err[FR_ERRLEN] = "";

	(void)state;
	assert_int_equal(faults_parse(&fs, "f.ini", text, &map, err, sizeof err), 0);
	assert_true(fs.f[0].after == 2 && fs.f[0].reads == 2);
	faults_count_read(&fs, &map, -1, daq, TABLE_INPUT, 0, 10);      /* before the test */
	faults_count_read(&fs, &map, 1e6, jack, TABLE_INPUT, 0, 2);     /* not dp */
	assert_false(faults_active(&fs, 0, 1e6));
	assert_false(faults_active(&fs, 1, 1e6));
	faults_count_read(&fs, &map, 0, daq, TABLE_INPUT, 0, 10);
	assert_false(faults_active(&fs, 0, 0));
	assert_true(faults_active(&fs, 1, 0));    /* the drop: after its 1 read of daq */
	faults_count_read(&fs, &map, 0, daq, TABLE_INPUT, 0, 10);
	assert_true(faults_active(&fs, 0, 0));
	assert_int_equal(fs.f[0].seen, 0);
	faults_count_read(&fs, &map, 0, daq, TABLE_INPUT, 0, 10);
	faults_count_read(&fs, &map, 0, daq, TABLE_INPUT, 0, 10);
	assert_false(faults_active(&fs, 0, 0));
	/* The drop ends on refused connections, never on reads. */
	assert_true(faults_active(&fs, 1, 0));
	faults_count_refused(&fs, 0);
	assert_false(faults_active(&fs, 1, 0));
}

static void
expect(const char *text, int code, const char *msg)
{
	struct faults fs;
	char err[FR_ERRLEN] = "";

	assert_int_equal(faults_parse(&fs, "f.ini", text, &map, err, sizeof err), code);
	if (strstr(err, msg) == NULL) {
		print_error("got '%s', want '%s'\n", err, msg);
		fail();
	}
}

static void
test_rejections(void **state)
{
	(void)state;
	expect("[fault a]\nkind = meltdown\nat = 1 s\nduration = 1 s\n", FR_EPARSE,
	       "f.ini:2: [fault a] kind = 'meltdown': expected drop, delay, exception");
	expect("[fault a]\nkind = drop\nat = 1 parsec\nduration = 1 s\n", FR_EPARSE,
	       "f.ini:3: [fault a] at = '1 parsec': expected a time >= 0");
	expect("[fault a]\nkind = delay\ndevice = toaster\nat = 1 s\nduration = 1 s\ndelay = 1 s\n",
	       FR_EPARSE, "f.ini:3: [fault a] device = 'toaster': expected a [device] of the register map");
	expect("[fault a]\nkind = freeze\nat = 1 s\nduration = 1 s\n", FR_EMISSING,
	       "f.ini: [fault a]: kind freeze needs a channel");
	expect("[fault a]\nkind = spike\nchannel = dp\nvalue = 5 mL\nat = 1 s\nduration = 1 s\n",
	       FR_EUNIT, "f.ini:4: [fault a] value = '5 mL': ");
	expect("[fault a]\nkind = spike\nchannel = temp\nvalue = 5 C\nat = 1 s\nduration = 1 s\n",
	       FR_EUNIT, "f.ini:4: [fault a] value = '5 C': a temperature difference, write it in K");
	expect("[fault a]\nkind = drop\nat = 1 s\n", FR_EMISSING,
	       "f.ini: [fault a]: needs kind, at (or after) and duration > 0 (or reads)");
	expect("[fault a]\nkind = drop\nat = 1 s\nduration = 1 s\nreads = 2\n", FR_EINVAL,
	       "f.ini: [fault a]: duration or reads, not both");
	expect("[fault a]\nkind = drop\nat = 1 s\nafter = 3\nreads = 2\n", FR_EINVAL,
	       "f.ini: [fault a]: at or after, not both (it starts one way)");
	expect("[fault a]\nkind = drop\nafter = -3\nreads = 2\n", FR_EPARSE,
	       "f.ini:3: [fault a] after = '-3': expected a whole number of reads >= 1");
	expect("[fault a]\nkind = drop\nat = 1 s\nreads = 0\n", FR_EPARSE,
	       "f.ini:4: [fault a] reads = '0': expected a whole number of reads >= 1");
	expect("[fault a]\nkind = drop\nat = 1 s\nreads = 2.5\n", FR_EPARSE,
	       "f.ini:4: [fault a] reads = '2.5': expected a whole number of reads >= 1");
	expect("[fault a]\nkind = exception\ncode = 12\nat = 1 s\nduration = 1 s\n", FR_EPARSE,
	       "f.ini:3: [fault a] code = '12': expected a Modbus exception code 1..11");
	expect("[faults]\nkind = drop\n", FR_EPARSE, "f.ini:2: unknown section [faults]");
	expect("[fault a]\nkind drop\n", FR_EPARSE, "f.ini:2: 'kind drop': no '='");
	expect("[fault a]\nwhen = now\n", FR_EPARSE, "f.ini:2: [fault a] unknown key 'when'");
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_good_schedule),
		cmocka_unit_test(test_counted),
		cmocka_unit_test(test_after),
		cmocka_unit_test(test_rejections),
	};
	return cmocka_run_group_tests(tests, setup, NULL);
}
