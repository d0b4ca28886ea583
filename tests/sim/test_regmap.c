/* test_regmap.c -- the Modbus word codec against known bit patterns, and
 * the register map loader's acceptance and rejections. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <sys/stat.h>
#include <unistd.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "err.h"
#include "regmap.h"

#define assert_near(a, b, eps) assert_true(fabs((double)(a) - (double)(b)) <= (eps))

/* 123456.0f is 0x47F12000: A=47 B=F1 C=20 D=00. */
static const struct {
	enum regmap_enc e;
	uint16_t        w[2];
} known[] = {
	{ ENC_F32_ABCD, { 0x47F1, 0x2000 } },
	{ ENC_F32_DCBA, { 0x0020, 0xF147 } },
	{ ENC_F32_BADC, { 0xF147, 0x0020 } },
	{ ENC_F32_CDAB, { 0x2000, 0x47F1 } },
};

static void
test_f32_known_patterns(void **state)
{
	(void)state;
	for (size_t i = 0; i < sizeof known / sizeof known[0]; i++) {
		uint16_t w[2] = { 0, 0 };
		regmap_put_f32(w, 123456.0f, known[i].e);
		assert_int_equal(w[0], known[i].w[0]);
		assert_int_equal(w[1], known[i].w[1]);
		assert_true(regmap_get_f32(known[i].w, known[i].e) == 123456.0f);
	}
}

static void
test_f32_round_trip(void **state)
{
	const float v[] = { 0.0f, -0.0f, 1.5f, -2.75e-7f, 3.4e38f, 1e-45f, 26.85f };

	(void)state;
	for (int e = ENC_F32_ABCD; e <= ENC_F32_CDAB; e++)
		for (size_t i = 0; i < sizeof v / sizeof v[0]; i++) {
			uint16_t w[2];
			float back;
			regmap_put_f32(w, v[i], (enum regmap_enc)e);
			back = regmap_get_f32(w, (enum regmap_enc)e);
			assert_memory_equal(&back, &v[i], sizeof back);   /* bit exact, sign of 0 too */
		}
}

static struct regmap_chan
chan(enum regmap_enc e, double a, double b, double scale, double offset)
{
	struct regmap_chan c;

	memset(&c, 0, sizeof c);
	c.enc = e;
	c.a = a;
	c.b = b;
	c.scale = scale;
	c.offset = offset;
	return c;
}

static void
test_integers_scale_offset(void **state)
{
	/* temp in C with 0.01 C steps: SI 299.15 K is raw 2600. */
	struct regmap_chan t = chan(ENC_I16, 1.0, -273.15, 0.01, 0.0);
	/* pump volume in mL at 0.001 mL: 72 L is raw 72 000 000. */
	struct regmap_chan v = chan(ENC_I32, 1e6, 0.0, 0.001, 0.0);
	/* a u16 with an offset: raw 100 -> 100 * 0.5 + 10 = 60 */
	struct regmap_chan u = chan(ENC_U16, 1.0, 0.0, 0.5, 10.0);
	uint16_t w[2];

	(void)state;
	assert_int_equal(regmap_encode(&t, 299.15, w, 0), 0);
	assert_int_equal(w[0], 2600);
	assert_near(regmap_decode(&t, w), 299.15, 1e-9);
	assert_int_equal(regmap_encode(&t, 263.15, w, 0), 0);     /* -10 C */
	assert_int_equal(w[0], (uint16_t)-1000);
	assert_near(regmap_decode(&t, w), 263.15, 1e-9);

	assert_int_equal(regmap_encode(&v, 0.072, w, 0), 0);
	assert_int_equal(w[0], 72000000u >> 16);
	assert_int_equal(w[1], 72000000u & 0xffff);
	assert_near(regmap_decode(&v, w), 0.072, 1e-12);

	assert_int_equal(regmap_encode(&u, 60.0, w, 0), 0);
	assert_int_equal(w[0], 100);
	assert_near(regmap_decode(&u, w), 60.0, 1e-12);
	/* Out of range: refused, or clamped for an instrument. */
	assert_int_equal(regmap_encode(&u, 1e6, w, 0), FR_ERANGE);
	assert_int_equal(regmap_encode(&u, 1e6, w, 1), 0);
	assert_int_equal(w[0], 65534);
	assert_int_equal(regmap_encode(&u, -5.0, w, 1), 0);
	assert_int_equal(w[0], 0);
}

static void
test_no_reading_patterns(void **state)
{
	struct regmap_chan u = chan(ENC_U16, 1, 0, 1, 0), i = chan(ENC_I16, 1, 0, 1, 0);
	struct regmap_chan l = chan(ENC_I32, 1, 0, 1, 0), f = chan(ENC_F32_CDAB, 1, 0, 1, 0);
	uint16_t w[2];

	(void)state;
	assert_int_equal(regmap_encode(&u, NAN, w, 0), 0);
	assert_int_equal(w[0], 0xFFFF);
	assert_true(isnan(regmap_decode(&u, w)));
	assert_int_equal(regmap_encode(&i, NAN, w, 0), 0);
	assert_int_equal(w[0], 0x8000);
	assert_true(isnan(regmap_decode(&i, w)));
	assert_int_equal(regmap_encode(&l, NAN, w, 0), 0);
	assert_int_equal(w[0], 0x8000);
	assert_int_equal(w[1], 0x0000);
	assert_true(isnan(regmap_decode(&l, w)));
	assert_int_equal(regmap_encode(&f, NAN, w, 0), 0);
	assert_true(isnan(regmap_decode(&f, w)));
	/* A float32 of +-inf (a transmitter's overrange) is no reading too:
	 * it decoded to inf, which the reduction took for a number. */
	for (int e = ENC_F32_ABCD; e <= ENC_F32_CDAB; e++) {
		f.enc = (enum regmap_enc)e;
		regmap_put_f32(w, INFINITY, f.enc);
		assert_true(isnan(regmap_decode(&f, w)));
		regmap_put_f32(w, -INFINITY, f.enc);
		assert_true(isnan(regmap_decode(&f, w)));
		regmap_put_f32(w, 3.0e38f, f.enc);      /* large but finite: a number */
		assert_near(regmap_decode(&f, w), 3.0e38, 1e32);
	}
	/* A scale that takes a finite float past the double range. */
	f = chan(ENC_F32_ABCD, 1, 0, 1e300, 0);
	regmap_put_f32(w, 1e30f, f.enc);
	assert_true(isnan(regmap_decode(&f, w)));
}

static void
test_load_etc_registers(void **state)
{
	struct regmap m;
	char err[FR_ERRLEN] = "";
	uint16_t w[2];

	(void)state;
	assert_int_equal(regmap_load(&m, "etc/registers.ini", err, sizeof err), 0);
	assert_int_equal(m.ndev, 6);
	for (int c = 0; c < CH_COUNT; c++)
		assert_true(m.chan[c].mapped);
	/* stress in MPa: 27 MPa SI goes out as the float 27.0 */
	assert_int_equal(m.chan[CH_STRESS].enc, ENC_F32_ABCD);
	assert_int_equal(regmap_encode(&m.chan[CH_STRESS], 27e6, w, 0), 0);
	assert_true(regmap_get_f32(w, ENC_F32_ABCD) == 27.0f);
	/* flow in mL/min */
	assert_int_equal(regmap_encode(&m.chan[CH_FLOW_SP], 200e-6 / 60, w, 0), 0);
	assert_near(regmap_get_f32(w, m.chan[CH_FLOW_SP].enc), 200.0f, 1e-4);
	assert_near(regmap_decode(&m.chan[CH_FLOW_SP], w), 200e-6 / 60, 1e-12);
}

/* A map built from the good one with one line replaced. */
static const char base[] =
	"[device a]\naddress = 127.0.0.1:1502\nunit = 1\n"
	"[channels]\n"
	"stress_sp = a holding 0 float32_abcd MPa\n"
	"stress = a input 0 float32_abcd MPa\n"
	"ramp_sp = a holding 2 float32_abcd MPa/min\n"
	"flow_sp = a holding 4 float32_abcd mL/min\n"
	"flow = a input 2 float32_abcd mL/min\n"
	"pump_vol = a input 4 i32 mL scale=0.001\n"
	"bpr_sp = a holding 6 float32_abcd MPa\n"
	"p_in = a input 6 float32_abcd kPa\n"
	"p_out = a input 8 float32_abcd kPa\n"
	"dp = a input 10 float32_abcd Pa\n"
	"temp_sp = a holding 8 i16 C scale=0.01\n"
	"temp = a input 12 i16 C scale=0.01\n"
	"width_l = a input 13 float32_abcd mm\n"
	"width_r = a input 15 float32_abcd mm\n"
	"stir_sp = a holding 9 u16 rpm\n"
	"stir = a input 17 u16 rpm\n"
	"fines_sp = a holding 10 u16 ppm scale=10\n"
	"route_sp = a holding 11 u16 0/1\n"
	"status = a input 18 u16 bits\n";

static int
parse_with(const char *from, const char *to, char *err, size_t errlen)
{
	char text[4096];
	const char *p = strstr(base, from);
	struct regmap m;

	assert_non_null(p);
	snprintf(text, sizeof text, "%.*s%s%s", (int)(p - base), base, to, p + strlen(from));
	return regmap_parse(&m, "t.ini", text, err, errlen);
}

static void
test_rejections(void **state)
{
	char err[FR_ERRLEN];
	struct regmap m;

	(void)state;
	assert_int_equal(regmap_parse(&m, "t.ini", base, err, sizeof err), 0);

	assert_int_equal(parse_with("dp = a input 10 float32_abcd", "dp = a input 10 float64_abcd",
				    err, sizeof err), FR_EPARSE);
	assert_non_null(strstr(err, "t.ini:14:"));
	assert_non_null(strstr(err, "bad encoding 'float64_abcd'"));

	/* dp at 9 overlaps p_out (8..9) */
	assert_int_equal(parse_with("dp = a input 10", "dp = a input 9", err, sizeof err), FR_ERANGE);
	assert_non_null(strstr(err, "t.ini:14:"));
	assert_non_null(strstr(err, "dp (input 9..10) overlaps p_out of line 13"));

	assert_int_equal(parse_with("status = a input 18 u16 bits\n", "", err, sizeof err), FR_EMISSING);
	assert_non_null(strstr(err, "status: unmapped"));

	assert_int_equal(parse_with("stress_sp = a holding", "stress_sp = a input", err, sizeof err),
			 FR_EPARSE);
	assert_non_null(strstr(err, "t.ini:5:"));
	assert_non_null(strstr(err, "set point: table must be holding"));

	assert_int_equal(parse_with("dp = a input 10 float32_abcd Pa", "dp = a input 10 float32_abcd mL",
				    err, sizeof err), FR_EUNIT);
	assert_non_null(strstr(err, "unit 'mL' is not a unit of"));

	assert_int_equal(parse_with("unit = 1", "unit = 300", err, sizeof err), FR_EPARSE);
	assert_non_null(strstr(err, "t.ini:3: [device a] unit = '300'"));

	assert_int_equal(parse_with("flow = a input 2", "flow = b input 2", err, sizeof err),
			 FR_ENOTFOUND);
	assert_non_null(strstr(err, "unknown device 'b'"));

	assert_int_equal(parse_with("route_sp = a holding 11 u16 0/1", "route_sp = a holding 11 u16 0/1 scale=0",
				    err, sizeof err), FR_EPARSE);
	assert_non_null(strstr(err, "option 'scale=0'"));

	assert_int_equal(parse_with("stir = a input 17 u16 rpm\n",
				    "stir = a input 17 u16 rpm\nstir = a input 30 u16 rpm\n",
				    err, sizeof err), FR_EPARSE);
	assert_non_null(strstr(err, "t.ini:21: [channels] stir mapped twice (first at line 20)"));
}

/* The register map and fault files get the INI reader's limits: a FIFO is
 * refused without blocking (before, fopen waited for a writer), a device
 * without reading it, and a file over 1 MiB without loading it.  alarm()
 * is the timeout. */
static void
test_read_file_limits(void **state)
{
	struct regmap m;
	char err[FR_ERRLEN] = "", dir[] = "/tmp/test_regmap_XXXXXX", p[64];
	char *text = NULL;
	FILE *f;

	(void)state;
	alarm(20);
	assert_non_null(mkdtemp(dir));
	snprintf(p, sizeof p, "%s/map.fifo", dir);
	assert_int_equal(mkfifo(p, 0600), 0);
	assert_int_equal(regmap_load(&m, p, err, sizeof err), FR_EIO);
	assert_non_null(strstr(err, "map.fifo: not a regular file"));
	unlink(p);
	assert_int_equal(regmap_read_file("/dev/zero", &text, err, sizeof err), FR_EIO);
	assert_null(text);
	assert_non_null(strstr(err, "/dev/zero: not a regular file"));
	snprintf(p, sizeof p, "%s/big.ini", dir);
	f = fopen(p, "w");
	assert_non_null(f);
	assert_int_equal(ftruncate(fileno(f), (2 << 20)), 0);
	assert_int_equal(fclose(f), 0);
	assert_int_equal(regmap_read_file(p, &text, err, sizeof err), FR_EIO);
	assert_non_null(strstr(err, "larger than 1048576 bytes"));
	unlink(p);
	rmdir(dir);
	assert_int_equal(regmap_read_file("etc/registers.ini", &text, err, sizeof err), 0);
	assert_non_null(strstr(text, "[channels]"));
	free(text);
	alarm(0);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_f32_known_patterns),
		cmocka_unit_test(test_f32_round_trip),
		cmocka_unit_test(test_integers_scale_offset),
		cmocka_unit_test(test_no_reading_patterns),
		cmocka_unit_test(test_load_etc_registers),
		cmocka_unit_test(test_rejections),
		cmocka_unit_test(test_read_file_limits),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
