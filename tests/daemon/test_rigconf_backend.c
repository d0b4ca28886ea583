/* test_rigconf_backend.c -- a backend the daemon has never heard of.
 *
 * "tiny" is defined here, in the test, and added with drv_register (the
 * registry's public call; the built-in backends are the one line each in
 * drivers/driver.c).  With no change to the daemon, a rig config that
 * says backend = tiny gets tiny's [tiny] section parsed with tiny's own
 * key table (good values, bad values with file:line, unknown keys naming
 * the backend, its required key, its cross-key check), and the daemon's
 * own run_open_driver opens it with those settings: the frame it reads
 * carries them. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
/* run.h before cmocka.h: cmocka defines a macro run_test. */
#include "driver.h"
#include "err.h"
#include "rigconf.h"
#include "run.h"
#include <cmocka.h>

/* ---- the backend: a steady dp, set by the config ---- */

struct tiny_conf {
	double offset;          /* Pa, the dp it reads */
	char   label[32];
	int    mode;            /* index into tiny_modes */
};

static const char *const tiny_modes[] = { "steady", "ramp", NULL };

static const struct conf_key tiny_keys[] = {
	{ "tiny", "offset", CONF_QTY, UNITS_PRESSURE, offsetof(struct tiny_conf, offset), 0, 0, 0,
	  NULL, 0, 0.0, 1e6, "a differential pressure up to 1 MPa, e.g. 2 kPa" },
	{ "tiny", "label", CONF_STRING, UNITS_NONE, offsetof(struct tiny_conf, label),
	  sizeof(((struct tiny_conf *)0)->label), 0, 0, NULL, 1, NAN, NAN, "a bench label" },
	{ "tiny", "mode", CONF_CHOICE, UNITS_NONE, offsetof(struct tiny_conf, mode), 0, 0, 0,
	  tiny_modes, 0, NAN, NAN, "steady or ramp" },
};

struct tiny {
	double dp, t;
	char   label[32];
};

static void
tiny_defaults(void *conf)
{
	((struct tiny_conf *)conf)->offset = 1000.0;
}

static int
tiny_check(const void *conf, int selected, const char *name, const char *text, char *err,
	   size_t errlen)
{
	const struct tiny_conf *c = conf;
	char val[64];

	(void)selected;
	if (c->mode == 1 && !(c->offset > 0)) {
		snprintf(err, errlen, "%s:%d: [tiny] offset = '%s': a ramp needs an offset > 0 "
			 "(expected mode = steady, or an offset)", name,
			 conf_find_line(text, "tiny", "offset", val, sizeof val), val);
		return FR_ERANGE;
	}
	return 0;
}

static int
tiny_open(struct drv *d, const struct drv_config *cfg)
{
	const struct tiny_conf *c = cfg->conf;
	struct tiny *p = calloc(1, sizeof *p);

	if (p == NULL)
		return FR_ENOMEM;
	p->dp = c->offset;
	snprintf(p->label, sizeof p->label, "%s", c->label);
	d->priv = p;
	d->virtual_time = 1;
	return 0;
}

static int
tiny_write(struct drv *d, enum chan c, double si)
{
	(void)d;
	(void)c;
	(void)si;
	return 0;
}

static int
tiny_read(struct drv *d, struct frame *f)
{
	struct tiny *p = d->priv;

	for (int c = 0; c < CH_COUNT; c++)
		f->v[c] = NAN;
	f->t = p->t;
	f->v[CH_DP] = p->dp;
	return 0;
}

static int
tiny_advance(struct drv *d, double dt)
{
	((struct tiny *)d->priv)->t += dt;
	return 0;
}

static void
tiny_close(struct drv *d)
{
	free(d->priv);
	d->priv = NULL;
}

static const struct drv_ops tiny_ops = {
	.version = 1, .name = "tiny", .open = tiny_open, .write = tiny_write,
	.read_frame = tiny_read, .advance = tiny_advance, .close = tiny_close,
	.keys = tiny_keys, .nkeys = sizeof tiny_keys / sizeof tiny_keys[0],
	.conf_size = sizeof(struct tiny_conf), .conf_defaults = tiny_defaults,
	.conf_check = tiny_check, .virtual_clock = 1,
};

/* ---- the rig config ---- */

/* 11 lines; the test's text starts on line 12. */
static const char head[] =
	"[rig]\nname = bench\nbackend = %s\nscene = etc/scenes/paper.ini\n"
	"[limits]\nmax_stress = 35 MPa\nmax_inlet_pressure = 3 MPa\nmax_dp = 340 kPa\n"
	"max_temperature = 150 C\nmax_flow = 400 mL/min\nmax_ramp = 5 MPa/min\n";

static int
load(struct rigconf *c, const char *backend, const char *tail, char *err, size_t errlen)
{
	char text[2048];

	snprintf(text, sizeof text, head, backend);
	snprintf(text + strlen(text), sizeof text - strlen(text), "%s", tail);
	return rigconf_load_text(c, "bench.conf", text, err, errlen);
}

static int
setup(void **state)
{
	(void)state;
	return drv_register(&tiny_ops) == 0 ? 0 : -1;
}

static void
test_selected(void **state)
{
	struct rigconf c;
	struct drv *d = NULL;
	struct frame f;
	const struct conf_key *k = NULL;
	const void *v;
	char err[FR_ERRLEN] = "";
	double x;

	(void)state;
	if (load(&c, "tiny", "[tiny]\noffset = 2.5 kPa\nlabel = bench A\nmode = ramp\n", err,
		 sizeof err) != 0) {
		print_error("%s\n", err);
		fail();
	}
	assert_string_equal(c.backend, "tiny");
	assert_ptr_equal(c.drv, &tiny_ops);
	v = rigconf_backend_field(&c, "tiny", "offset", &k);
	assert_non_null(v);
	memcpy(&x, v, sizeof x);
	assert_true(fabs(x - 2500.0) < 1e-9);
	assert_string_equal(rigconf_backend_field(&c, "tiny", "label", NULL), "bench A");
	assert_int_equal(*(const int *)rigconf_backend_field(&c, "tiny", "mode", NULL), 1);
	/* sim's scene was in the file, but sim is not the backend */
	assert_null(rigconf_backend_field(&c, "rig", "scene", NULL));

	/* the daemon's own opener passes the settings it never read */
	assert_int_equal(run_open_driver(&c, &d, err, sizeof err), 0);
	assert_ptr_equal(d->ops, &tiny_ops);
	assert_string_equal(((struct tiny *)d->priv)->label, "bench A");
	assert_int_equal(drv_read_frame(d, &f), 0);
	assert_true(f.v[CH_DP] == 2500.0);
	assert_int_equal(drv_advance(d, 1.0), 0);  /* [clock] mode = virtual: it may */
	drv_close(d);

	/* an override as the command line makes one */
	assert_int_equal(rigconf_backend_set(&c, "tiny", "offset", "3 kPa", err, sizeof err), 0);
	assert_int_equal(run_open_driver(&c, &d, err, sizeof err), 0);
	assert_int_equal(drv_read_frame(d, &f), 0);
	assert_true(f.v[CH_DP] == 3000.0);
	drv_close(d);
	assert_int_equal(rigconf_backend_set(&c, "rig", "scene", "x.ini", err, sizeof err),
			 FR_ENOTFOUND);
	rigconf_clear(&c);
	assert_null(c.drv_conf);
}

/* Its defaults, when the section gives only the required key. */
static void
test_defaults(void **state)
{
	struct rigconf c;
	char err[FR_ERRLEN] = "";
	double x;

	(void)state;
	assert_int_equal(load(&c, "tiny", "[tiny]\nlabel = b\n", err, sizeof err), 0);
	memcpy(&x, rigconf_backend_field(&c, "tiny", "offset", NULL), sizeof x);
	assert_true(x == 1000.0);
	assert_int_equal(*(const int *)rigconf_backend_field(&c, "tiny", "mode", NULL), 0);
	rigconf_clear(&c);
}

static void
expect(const char *backend, const char *tail, int code, const char *piece)
{
	struct rigconf c;
	char err[FR_ERRLEN] = "";
	int rc = load(&c, backend, tail, err, sizeof err);

	if (rc != code || strstr(err, piece) == NULL) {
		print_error("code %d (want %d): \"%s\" (want \"%s\")\n", rc, code, err, piece);
		fail();
	}
	assert_null(c.text);
	assert_null(c.drv_conf);
	assert_null(strchr(err, '\n'));
}

static void
test_bad(void **state)
{
	(void)state;
	/* a value out of its range, of the wrong unit, not one of its words */
	expect("tiny", "[tiny]\nlabel = b\noffset = 2 MPa\n", FR_ERANGE,
	       "bench.conf:14: [tiny] offset = '2 MPa': above the maximum 1 MPa");
	expect("tiny", "[tiny]\nlabel = b\noffset = 2 s\n", FR_EUNIT,
	       "bench.conf:14: [tiny] offset = '2 s': ");
	expect("tiny", "[tiny]\nmode = zigzag\nlabel = b\n", FR_EINVAL,
	       "bench.conf:13: [tiny] mode = 'zigzag': expected steady or ramp");
	expect("tiny", "[tiny]\nlabel = b\nlabel = c\n", FR_EPARSE,
	       "bench.conf:14: [tiny] label = 'c': duplicate key (first given on line 13)");
	/* a key tiny does not have: the message names the backend */
	expect("tiny", "[tiny]\nlabel = b\ngain = 2\n", FR_ENOTFOUND,
	       "bench.conf:14: [tiny] gain = '2': unknown key 'gain' in [tiny], a section of "
	       "backend tiny (expected one of: offset, label, mode)");
	/* its required key, when it is the backend */
	expect("tiny", "[tiny]\noffset = 1 kPa\n", FR_EMISSING,
	       "bench.conf: [tiny] label: missing (expected a bench label, required when "
	       "backend = tiny)");
	/* its own cross-key check */
	expect("tiny", "[tiny]\nlabel = b\noffset = 0 kPa\nmode = ramp\n", FR_ERANGE,
	       "bench.conf:14: [tiny] offset = '0 kPa': a ramp needs an offset > 0");
	/* the registry's backends are the ones a config may name */
	expect("tiny2", "", FR_EINVAL,
	       "bench.conf:3: [rig] backend = 'tiny2': unknown backend (expected a driver "
	       "backend: sim, modbus or tiny)");
	expect("replay", "", FR_EINVAL,
	       "[rig] backend = 'replay': opened by its own command, not by a rig config");
	expect("tiny", "[tiny]\nlabel = b\n[tinny]\nlabel = b\n", FR_ENOTFOUND,
	       "bench.conf:15: [tinny] label = 'b': unknown section [tinny] (expected one of: "
	       "[rig], [database], [limits], [transducers], [safe_state], [daemon], [upload], "
	       "[clock], [modbus], [tiny])");
}

/* Another backend selected: tiny's section is still checked (so a config
 * can hold both rigs), its required key is not required, and its object
 * is not kept. */
static void
test_not_selected(void **state)
{
	struct rigconf c;
	char err[FR_ERRLEN] = "";

	(void)state;
	assert_int_equal(load(&c, "sim", "[tiny]\noffset = 1 kPa\n", err, sizeof err), 0);
	assert_ptr_equal(c.drv, &drv_sim_ops);
	assert_null(rigconf_backend_field(&c, "tiny", "offset", NULL));
	assert_string_equal(rigconf_backend_field(&c, "rig", "scene", NULL),
			    "etc/scenes/paper.ini");
	rigconf_clear(&c);
	expect("sim", "[tiny]\noffset = 5 MPa\n", FR_ERANGE, "bench.conf:13: [tiny] offset = '5 MPa'");
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_selected),
		cmocka_unit_test(test_defaults),
		cmocka_unit_test(test_bad),
		cmocka_unit_test(test_not_selected),
	};

	return cmocka_run_group_tests(tests, setup, NULL);
}
