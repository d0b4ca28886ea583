/* test_rigconf.c -- rigconf_load on the shipped etc/fracrig.conf, the clock
 * forms, and bad files (code and message).
 *
 * Run from the repository root, or with FRACRIG_SRCDIR naming it. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <cmocka.h>

#include "err.h"
#include "rigconf.h"
#include "tc.h"
#include "tc_assert.h"

/* Relative agreement to 1e-12 (SI values computed from exact decimals). */
#define near(got, want) tc_rel((got), (want), 1e-12)

/* A good minimal configuration; text appended by the test. */
static const char minimal[] =
	"[rig]\nname = t\nbackend = sim\nscene = etc/scenes/paper.ini\n"
	"[limits]\nmax_stress = 35 MPa\nmax_inlet_pressure = 3 MPa\nmax_dp = 340 kPa\n"
	"max_temperature = 150 C\nmax_flow = 400 mL/min\nmax_ramp = 5 MPa/min\n";

static int
load_text(struct rigconf *c, const char *tail, char *err, size_t errlen)
{
	char text[4096], path[512];
	int rc;

	snprintf(text, sizeof text, "%s%s", minimal, tail);
	assert_int_equal(tc_tmpfile(path, sizeof path, "rigconf", text), 0);
	rc = rigconf_load(c, path, err, errlen);
	unlink(path);
	return rc;
}

static void
test_shipped(void **state)
{
	struct rigconf c;
	char path[512], err[FR_ERRLEN] = "";

	(void)state;
	tc_src("etc/fracrig.conf", path, sizeof(path));
	if (rigconf_load(&c, path, err, sizeof(err)) != 0) {
		print_error("%s\n", err);
		fail();
	}
	assert_string_equal(c.path, path);
	assert_string_equal(c.name, "virtual conductivity cell");
	assert_string_equal(c.backend, "sim");
	assert_string_equal(c.scene, "etc/scenes/paper.ini");
	assert_true(c.seed == 1);
	assert_string_equal(c.db_path, "var/fracrig.db");
	assert_string_equal(c.report_dir, "var/reports");
	assert_int_equal(c.clock, CLOCK_VIRTUAL);
	near(c.max_stress, 35e6);
	near(c.max_inlet_pressure, 3e6);
	near(c.max_dp, 340e3);
	near(c.max_temperature, 423.15);
	near(c.max_flow, 400e-6 / 60.0);
	near(c.max_ramp, 5e6 / 60.0);
	near(c.u_dp, 70.0);
	near(c.u_flow, 0.01e-6 / 60.0);
	near(c.u_temp, 0.1);
	near(c.u_lvdt, 1e-6);
	near(c.u_length, 0.1e-3);
	near(c.u_width, 0.1e-3);
	assert_int_equal(c.safe_pump_stop, 1);
	assert_int_equal(c.safe_stress_ramp, 0);
	assert_non_null(c.text);
	assert_non_null(strstr(c.text, "[safe_state]\n"));
	rigconf_clear(&c);
	assert_null(c.text);
	rigconf_clear(NULL);
}

/* Only the required keys: the documented defaults. */
static void
test_defaults(void **state)
{
	struct rigconf c;
	char err[FR_ERRLEN] = "";

	(void)state;
	assert_int_equal(load_text(&c, "", err, sizeof(err)), 0);
	assert_true(c.seed == 1);
	assert_string_equal(c.db_path, "var/fracrig.db");
	assert_string_equal(c.report_dir, "var/reports");
	assert_int_equal(c.clock, CLOCK_VIRTUAL);
	near(c.u_dp, 70.0);
	near(c.u_flow, 0.01e-6 / 60.0);
	near(c.u_temp, 0.1);
	near(c.u_lvdt, 1e-6);
	near(c.u_length, 0.1e-3);
	near(c.u_width, 0.1e-3);
	assert_int_equal(c.safe_pump_stop, 1);
	assert_int_equal(c.safe_stress_ramp, 0);
	near(c.max_stirrer, 20.0);             /* 1200 rpm, the virtual rig's */
	rigconf_clear(&c);

	/* the stirrer's range, when the rig says it */
	assert_int_equal(load_text(&c, "max_stirrer = 600 rpm\n", err, sizeof(err)), 0);
	near(c.max_stirrer, 10.0);
	rigconf_clear(&c);
	assert_int_equal(load_text(&c, "max_stirrer = 0 rpm\n", err, sizeof(err)), FR_ERANGE);
	assert_non_null(strstr(err, "[limits] max_stirrer = '0 rpm': must be > 0"));

	assert_int_equal(load_text(&c, "[safe_state]\npump = hold\nstress = ramp_down\n"
				   "[rig]\nseed = 18446744073709551615\n", err, sizeof(err)), 0);
	assert_int_equal(c.safe_pump_stop, 0);
	assert_int_equal(c.safe_stress_ramp, 1);
	assert_true(c.seed == UINT64_MAX);
	rigconf_clear(&c);
}

static void
test_clock(void **state)
{
	struct rigconf c;
	char err[FR_ERRLEN] = "";

	(void)state;
	assert_int_equal(load_text(&c, "[clock]\nmode = virtual\n", err, sizeof(err)), 0);
	assert_int_equal(c.clock, CLOCK_VIRTUAL);
	rigconf_clear(&c);

	assert_int_equal(load_text(&c, "[clock]\nmode = wall\n", err, sizeof(err)), 0);
	assert_int_equal(c.clock, CLOCK_WALL);
	rigconf_clear(&c);

	assert_int_equal(load_text(&c, "[clock]\nmode = scaled:10\n", err, sizeof(err)), 0);
	assert_int_equal(c.clock, CLOCK_SCALED);
	near(c.clock_scale, 10.0);
	rigconf_clear(&c);

	assert_int_equal(load_text(&c, "[clock]\nmode = scaled:0.5\n", err, sizeof(err)), 0);
	near(c.clock_scale, 0.5);
	rigconf_clear(&c);

	/* minimal is 11 lines: [clock] is 12, mode 13. */
	assert_int_equal(load_text(&c, "[clock]\nmode = scaled:0\n", err, sizeof(err)),
			 FR_ERANGE);
	assert_non_null(strstr(err, ":13: [clock] mode = 'scaled:0': scale 0 must be > 0"));
	assert_null(c.text);

	assert_int_equal(load_text(&c, "[clock]\nmode = scaled:-2\n", err, sizeof(err)),
			 FR_ERANGE);
	assert_non_null(strstr(err, "must be > 0"));

	/* a tiny scale would sleep for ever on every tick */
	assert_int_equal(load_text(&c, "[clock]\nmode = scaled:1e-300\n", err, sizeof(err)),
			 FR_ERANGE);
	assert_non_null(strstr(err, ":13: [clock] mode = 'scaled:1e-300': scale 1e-300 below 0.01"));
	assert_int_equal(load_text(&c, "[clock]\nmode = scaled:0.01\n", err, sizeof(err)), 0);
	rigconf_clear(&c);

	assert_int_equal(load_text(&c, "[clock]\nmode = scaled:x\n", err, sizeof(err)),
			 FR_EPARSE);
	assert_non_null(strstr(err, ":13: [clock] mode = 'scaled:x': 'x' is not a number"));

	assert_int_equal(load_text(&c, "[clock]\nmode = scaled:10x\n", err, sizeof(err)),
			 FR_EPARSE);
	assert_non_null(strstr(err, "'10x' is not a number"));

	assert_int_equal(load_text(&c, "[clock]\nmode = scaled:\n", err, sizeof(err)),
			 FR_EPARSE);
	assert_non_null(strstr(err, "no number after 'scaled:'"));

	assert_int_equal(load_text(&c, "[clock]\nmode = fast\n", err, sizeof(err)), FR_EPARSE);
	assert_non_null(strstr(err, ":13: [clock] mode = 'fast': unknown clock mode"));
	assert_non_null(strstr(err, "virtual, wall or scaled:N"));

	assert_int_equal(load_text(&c, "[clock]\nmode = wall\nmode = virtual\n", err,
				   sizeof(err)), FR_EPARSE);
	assert_non_null(strstr(err, ":14: [clock] mode = 'virtual'"));

	assert_int_equal(load_text(&c, "[clock]\nspeed = 2\n", err, sizeof(err)),
			 FR_ENOTFOUND);
	assert_non_null(strstr(err, ":13: [clock] speed"));
}

static void
expect_bad(const char *rel, int code, ...)
{
	struct rigconf c;
	char path[512], err[FR_ERRLEN] = "";
	va_list ap;
	int rc;

	tc_src(rel, path, sizeof(path));
	rc = rigconf_load(&c, path, err, sizeof(err));
	if (rc != code) {
		print_error("%s: code %d, want %d: %s\n", rel, rc, code, err);
		fail();
	}
	assert_null(c.text);
	va_start(ap, code);
	tc_has_allv(rel, err, ap);
	va_end(ap);
	rigconf_clear(&c);
}

static void
test_bad_files(void **state)
{
	(void)state;
	expect_bad("tests/data/bad/rigconf-bad-backend.ini", FR_EINVAL,
		   "rigconf-bad-backend.ini:5: [rig] backend = 'pump3000'", "sim", NULL);
	expect_bad("tests/data/bad/rigconf-missing-limit.ini", FR_EMISSING,
		   "rigconf-missing-limit.ini: [limits] max_dp: missing", NULL);
	expect_bad("tests/data/bad/rigconf-limit-zero.ini", FR_ERANGE,
		   "rigconf-limit-zero.ini:14: [limits] max_flow = '0 mL/min': must be > 0",
		   NULL);
	expect_bad("tests/data/bad/rigconf-no-scene.ini", FR_EMISSING,
		   "rigconf-no-scene.ini: [rig] scene: missing", "backend = sim", NULL);
	expect_bad("tests/data/bad/rigconf-clock-scaled0.ini", FR_ERANGE,
		   "rigconf-clock-scaled0.ini:8: [clock] mode = 'scaled:0'", NULL);
	expect_bad("tests/data/bad/rigconf-clock-unknown.ini", FR_EPARSE,
		   "rigconf-clock-unknown.ini:8: [clock] mode = 'fast'", NULL);
	expect_bad("tests/data/bad/no-such.conf", FR_ENOTFOUND, "no-such.conf: cannot open", NULL);
}

/* Each limit is required; each accuracy must be a difference, not absolute. */
static void
test_bad_inline(void **state)
{
	struct rigconf c;
	char err[FR_ERRLEN] = "";

	(void)state;
	assert_int_equal(load_text(&c, "[transducers]\ntemp_accuracy = 0.1 C\n", err,
				   sizeof(err)), FR_ERANGE);
	assert_non_null(strstr(err, ":13: [transducers] temp_accuracy = '0.1 C'"));

	assert_int_equal(load_text(&c, "[safe_state]\npump = drain\n", err, sizeof(err)),
			 FR_EINVAL);
	assert_non_null(strstr(err, ":13: [safe_state] pump = 'drain'"));

	assert_int_equal(load_text(&c, "[limits]\nmax_power = 3 kW\n", err, sizeof(err)),
			 FR_ENOTFOUND);
	assert_non_null(strstr(err, ":13: [limits] max_power"));

	assert_int_equal(load_text(&c, "[pump]\nrate = 1\n", err, sizeof(err)),
			 FR_ENOTFOUND);
	assert_non_null(strstr(err, ":13: [pump] rate = '1': unknown section [pump]"));

	assert_int_equal(load_text(&c, "[rig]\nseed = -1\n", err, sizeof(err)), FR_EPARSE);
	assert_non_null(strstr(err, ":13: [rig] seed = '-1'"));
}

/* The Modbus rig: etc/fracrig-modbus.conf and the [modbus] checks. */
static void
test_modbus(void **state)
{
	struct rigconf c;
	char path[512], err[FR_ERRLEN] = "";

	(void)state;
	tc_src("etc/fracrig-modbus.conf", path, sizeof(path));
	if (rigconf_load(&c, path, err, sizeof(err)) != 0) {
		print_error("%s\n", err);
		fail();
	}
	assert_string_equal(c.backend, "modbus");
	assert_string_equal(c.mb_registers, "etc/registers.ini");
	assert_int_equal(c.clock, CLOCK_SCALED);
	near(c.clock_scale, 100);
	near(c.mb_response_timeout, 0.2);
	near(c.mb_byte_timeout, 0.05);
	near(c.backoff_min, 0.05);
	near(c.backoff_max, 2);
	near(c.watchdog, 60);
	near(c.stale_time, 20);
	rigconf_clear(&c);

	assert_int_equal(load_text(&c, "[modbus]\nbackoff_min = 1 s\nbackoff_max = 500 ms\n",
				   err, sizeof(err)), FR_ERANGE);
	assert_non_null(strstr(err, ":14: [modbus] backoff_max = '500 ms': below backoff_min"));
	assert_int_equal(load_text(&c, "[modbus]\nresponse_timeout = 0 s\n", err, sizeof(err)),
			 FR_ERANGE);
	assert_non_null(strstr(err, "[modbus] response_timeout = '0 s'"));
}

/* fracrigd's [daemon] section: defaults, values, bad values. */
static void
test_daemon(void **state)
{
	struct rigconf c;
	char err[FR_ERRLEN] = "";

	(void)state;
	assert_int_equal(load_text(&c, "", err, sizeof(err)), 0);
	assert_string_equal(c.socket_path, "var/fracrigd.sock");
	assert_string_equal(c.lock_path, "var/fracrigd.pid");
	assert_int_equal(c.restart_resume, 1);
	near(c.pause_rampdown, 60);
	rigconf_clear(&c);
	assert_int_equal(load_text(&c, "[daemon]\nsocket = /run/fracrig/s.sock\nlock = /run/fracrig/l\n"
				   "on_restart = interrupt\npause_rampdown = 2 min\n", err, sizeof(err)), 0);
	assert_string_equal(c.socket_path, "/run/fracrig/s.sock");
	assert_string_equal(c.lock_path, "/run/fracrig/l");
	assert_int_equal(c.restart_resume, 0);
	near(c.pause_rampdown, 120);
	rigconf_clear(&c);
	assert_int_equal(load_text(&c, "[daemon]\non_restart = retry\n", err, sizeof(err)), FR_EINVAL);
	assert_non_null(strstr(err, ":13: [daemon] on_restart = 'retry'"));
	assert_non_null(strstr(err, "resume or interrupt"));
	assert_int_equal(load_text(&c, "[daemon]\npause_rampdown = 60\n", err, sizeof(err)), FR_EUNIT);
	assert_non_null(strstr(err, ":13: [daemon] pause_rampdown = '60'"));
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_shipped),
		cmocka_unit_test(test_defaults),
		cmocka_unit_test(test_clock),
		cmocka_unit_test(test_bad_files),
		cmocka_unit_test(test_bad_inline),
		cmocka_unit_test(test_modbus),
		cmocka_unit_test(test_daemon),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
