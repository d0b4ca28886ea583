/* test_drv_conf.c -- each backend's own key table (drv_ops.keys): the sim
 * and modbus sections parse good values into the backend's object and
 * refuse bad ones with conf's reasons; the cross-key checks (conf_check);
 * drv_conf_make; the registry (drv_find, drv_backend, drv_register).
 *
 * The backends' objects are opaque here, as they are to the daemon: values
 * are read back through drv_conf_field, by the backend's table. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "driver.h"
#include "err.h"

static double
qty(const char *backend, const void *conf, const char *section, const char *key)
{
	const struct conf_key *k = NULL;
	const void *v = drv_conf_field(drv_find(backend), conf, section, key, &k);
	double x;

	assert_non_null(v);
	assert_int_equal(k->type, CONF_QTY);
	memcpy(&x, v, sizeof x);
	return x;
}

static const char *
str(const char *backend, const void *conf, const char *section, const char *key)
{
	const struct conf_key *k = NULL;
	const char *v = drv_conf_field(drv_find(backend), conf, section, key, &k);

	assert_non_null(v);
	assert_int_equal(k->type, CONF_STRING);
	return v;
}

static void
near(double got, double want)
{
	if (!(fabs(got - want) <= 1e-12 * fabs(want) + 1e-300)) {
		print_error("got %.17g, want %.17g\n", got, want);
		fail();
	}
}

/* Every rig-config backend says what each key looks like. */
static void
test_tables_are_documented(void **state)
{
	const struct drv_ops *o;
	size_t withkeys = 0;

	(void)state;
	for (size_t i = 0; (o = drv_backend(i)) != NULL; i++) {
		if (o->by_code) {
			assert_int_equal(o->nkeys, 0);     /* nothing a config could say */
			continue;
		}
		for (size_t k = 0; k < o->nkeys; k++) {
			assert_non_null(o->keys[k].section);
			assert_non_null(o->keys[k].key);
			assert_non_null(o->keys[k].expect);
			assert_true(o->keys[k].offset < o->conf_size);
		}
		withkeys += o->nkeys > 0;
	}
	assert_int_equal(withkeys, 2);                     /* sim and modbus */
}

static void
test_sim_section(void **state)
{
	const struct drv_ops *sim = drv_find("sim");
	char err[FR_ERRLEN] = "", big[600];
	void *c = NULL;

	(void)state;
	assert_non_null(sim);
	assert_int_equal(sim->virtual_clock, 1);
	assert_int_equal(drv_conf_new(&c, sim, err, sizeof err), 0);
	assert_string_equal(str("sim", c, "rig", "scene"), "");      /* the defaults */
	assert_int_equal(drv_conf_set(sim, c, "rig", "scene", "  etc/scenes/paper.ini ", err,
				      sizeof err), 0);
	assert_string_equal(str("sim", c, "rig", "scene"), "etc/scenes/paper.ini");

	/* too long for the backend's buffer: refused, not cut */
	memset(big, 'a', sizeof big - 1);
	big[sizeof big - 1] = '\0';
	assert_int_equal(drv_conf_set(sim, c, "rig", "scene", big, err, sizeof err), FR_ERANGE);
	assert_string_equal(str("sim", c, "rig", "scene"), "etc/scenes/paper.ini");

	/* a key it does not have, even in its section */
	assert_int_equal(drv_conf_set(sim, c, "rig", "seed", "1", err, sizeof err), FR_ENOTFOUND);
	assert_string_equal(err, "backend 'sim' has no key [rig] seed");
	assert_null(drv_conf_field(sim, c, "rig", "name", NULL));

	/* the scene is required only when the config selects sim */
	assert_int_equal(sim->conf_check(c, 1, "r.conf", "", err, sizeof err), 0);
	drv_conf_free(c);
	assert_int_equal(drv_conf_new(&c, sim, err, sizeof err), 0);
	assert_int_equal(sim->conf_check(c, 0, "r.conf", "", err, sizeof err), 0);
	assert_int_equal(sim->conf_check(c, 1, "r.conf", "", err, sizeof err), FR_EMISSING);
	assert_string_equal(err, "r.conf: [rig] scene: missing (expected a scene file, "
			    "required when backend = sim)");
	drv_conf_free(c);
	drv_conf_free(NULL);
}

static void
test_modbus_section(void **state)
{
	const struct drv_ops *mb = drv_find("modbus");
	char err[FR_ERRLEN] = "";
	void *c = NULL;
	static const char text[] = "[rig]\nname = x\n[modbus]\nbackoff_min = 1 s\n"
				   "backoff_max = 500 ms\n";

	(void)state;
	assert_non_null(mb);
	assert_int_equal(mb->virtual_clock, 0);
	assert_int_equal(drv_conf_new(&c, mb, err, sizeof err), 0);
	/* the defaults a config that leaves the keys out gets */
	assert_string_equal(str("modbus", c, "modbus", "registers"), "");
	near(qty("modbus", c, "modbus", "response_timeout"), 0.5);
	near(qty("modbus", c, "modbus", "byte_timeout"), 0.0);
	near(qty("modbus", c, "modbus", "stale_time"), 30.0);
	near(qty("modbus", c, "modbus", "backoff_min"), 0.1);
	near(qty("modbus", c, "modbus", "backoff_max"), 5.0);

	/* good values, in any unit of time */
	assert_int_equal(drv_conf_set(mb, c, "modbus", "response_timeout", "200 ms", err,
				      sizeof err), 0);
	near(qty("modbus", c, "modbus", "response_timeout"), 0.2);
	assert_int_equal(drv_conf_set(mb, c, "modbus", "stale_time", "2 min", err, sizeof err), 0);
	near(qty("modbus", c, "modbus", "stale_time"), 120.0);
	assert_int_equal(drv_conf_set(mb, c, "modbus", "registers", "etc/registers.ini", err,
				      sizeof err), 0);

	/* bad values: range, unit, form; the value stays as it was */
	assert_int_equal(drv_conf_set(mb, c, "modbus", "response_timeout", "0 s", err, sizeof err),
			 FR_ERANGE);
	if (strstr(err, "0 s") == NULL)
		print_error("%s\n", err);
	assert_non_null(strstr(err, "0 s"));
	assert_int_equal(drv_conf_set(mb, c, "modbus", "response_timeout", "2 min", err,
				      sizeof err), FR_ERANGE);
	assert_int_equal(drv_conf_set(mb, c, "modbus", "backoff_min", "5 kPa", err, sizeof err),
			 FR_EUNIT);
	assert_int_equal(drv_conf_set(mb, c, "modbus", "stale_time", "30", err, sizeof err),
			 FR_EUNIT);
	assert_int_equal(drv_conf_set(mb, c, "modbus", "stale_time", "-1 s", err, sizeof err),
			 FR_ERANGE);
	near(qty("modbus", c, "modbus", "response_timeout"), 0.2);
	near(qty("modbus", c, "modbus", "stale_time"), 120.0);
	/* watchdog sits in [modbus] but is the daemon's, not the backend's */
	assert_int_equal(drv_conf_set(mb, c, "modbus", "watchdog", "10 s", err, sizeof err),
			 FR_ENOTFOUND);
	assert_string_equal(err, "backend 'modbus' has no key [modbus] watchdog");

	/* the checks one key cannot make */
	assert_int_equal(mb->conf_check(c, 1, "r.conf", text, err, sizeof err), 0);
	assert_int_equal(drv_conf_set(mb, c, "modbus", "backoff_min", "1 s", err, sizeof err), 0);
	assert_int_equal(drv_conf_set(mb, c, "modbus", "backoff_max", "500 ms", err, sizeof err), 0);
	assert_int_equal(mb->conf_check(c, 0, "r.conf", text, err, sizeof err), FR_ERANGE);
	assert_string_equal(err, "r.conf:5: [modbus] backoff_max = '500 ms': below backoff_min "
			    "(expected backoff_max >= backoff_min)");
	drv_conf_free(c);
	assert_int_equal(drv_conf_new(&c, mb, err, sizeof err), 0);
	assert_int_equal(mb->conf_check(c, 0, "r.conf", "", err, sizeof err), 0);
	assert_int_equal(mb->conf_check(c, 1, "r.conf", "", err, sizeof err), FR_EMISSING);
	assert_non_null(strstr(err, "r.conf: [modbus] registers: missing"));
	drv_conf_free(c);
}

static void
test_make(void **state)
{
	char err[FR_ERRLEN] = "";
	void *c = (void *)1;

	(void)state;
	assert_int_equal(drv_conf_make(&c, "modbus", err, sizeof err, "modbus.registers", "m.ini",
				       "modbus.byte_timeout", "50 ms", NULL), 0);
	assert_string_equal(str("modbus", c, "modbus", "registers"), "m.ini");
	near(qty("modbus", c, "modbus", "byte_timeout"), 0.05);
	near(qty("modbus", c, "modbus", "backoff_max"), 5.0);      /* untouched: default */
	drv_conf_free(c);

	/* the failing key is named, and nothing is left */
	c = (void *)1;
	assert_int_equal(drv_conf_make(&c, "modbus", err, sizeof err, "modbus.registers", "m.ini",
				       "modbus.byte_timeout", "fast", NULL), FR_EPARSE);
	assert_null(c);
	assert_non_null(strstr(err, "backend modbus: [modbus] byte_timeout = 'fast': "));
	assert_int_equal(drv_conf_make(&c, "modbus", err, sizeof err, "registers", "m.ini", NULL),
			 FR_EINVAL);
	assert_null(c);
	assert_int_equal(drv_conf_make(&c, "pump3000", err, sizeof err, NULL), FR_ENOTFOUND);
	assert_non_null(strstr(err, "unknown backend 'pump3000'"));
	/* a backend without keys has no object */
	c = (void *)1;
	assert_int_equal(drv_conf_make(&c, "replay", err, sizeof err, NULL), 0);
	assert_null(c);
	assert_int_equal(drv_conf_make(&c, "replay", err, sizeof err, "replay.test", "1", NULL),
			 FR_ENOTFOUND);
	assert_null(c);
}

/* A backend with keys opened without settings gets its defaults. */
static void
test_open_with_defaults(void **state)
{
	struct drv *d = NULL;
	struct drv_config cfg = { .seed = 3 };
	char err[FR_ERRLEN] = "";

	(void)state;
	assert_int_equal(drv_open(&d, "sim", NULL, err, sizeof err), 0);   /* built-in scene */
	drv_close(d);
	assert_int_equal(drv_open(&d, "sim", &cfg, err, sizeof err), 0);
	drv_close(d);
	assert_int_equal(drv_open(&d, "modbus", &cfg, err, sizeof err), FR_EMISSING);
	assert_null(d);
	assert_non_null(strstr(err, "no register map"));
}

static int
nop_open(struct drv *d, const struct drv_config *cfg)
{
	(void)d;
	(void)cfg;
	return 0;
}

static int
nop_write(struct drv *d, enum chan c, double si)
{
	(void)d;
	(void)c;
	(void)si;
	return 0;
}

static int
nop_read(struct drv *d, struct frame *f)
{
	(void)d;
	(void)f;
	return 0;
}

static void
nop_close(struct drv *d)
{
	(void)d;
}

static void
test_register(void **state)
{
	static struct drv_ops extra[DRV_MAX_EXTRA + 1];
	static char names[DRV_MAX_EXTRA + 1][16];
	const struct drv_ops incomplete = { .version = 1, .name = "half", .open = nop_open };
	const struct drv_ops taken = { .version = 1, .name = "sim", .open = nop_open,
				       .write = nop_write, .read_frame = nop_read,
				       .close = nop_close };
	size_t n0 = 0;

	(void)state;
	while (drv_backend(n0) != NULL)
		n0++;
	assert_int_equal(n0, 4);                          /* sim, modbus, replay, import */
	assert_null(drv_find("x0"));
	assert_null(drv_find(NULL));
	assert_int_equal(drv_register(NULL), FR_EINVAL);
	assert_int_equal(drv_register(&incomplete), FR_EINVAL);
	assert_int_equal(drv_register(&taken), FR_ESTATE);
	for (size_t i = 0; i <= DRV_MAX_EXTRA; i++) {
		snprintf(names[i], sizeof names[i], "x%zu", i);
		extra[i] = taken;
		extra[i].name = names[i];
		assert_int_equal(drv_register(&extra[i]), i < DRV_MAX_EXTRA ? 0 : FR_ERANGE);
	}
	assert_ptr_equal(drv_find("x0"), &extra[0]);
	assert_ptr_equal(drv_backend(n0 + DRV_MAX_EXTRA - 1), &extra[DRV_MAX_EXTRA - 1]);
	assert_null(drv_backend(n0 + DRV_MAX_EXTRA));
	assert_ptr_equal(drv_find("sim"), &drv_sim_ops);   /* the built-ins first */
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_tables_are_documented),
		cmocka_unit_test(test_sim_section),
		cmocka_unit_test(test_modbus_section),
		cmocka_unit_test(test_make),
		cmocka_unit_test(test_open_with_defaults),
		cmocka_unit_test(test_register),      /* last: it fills the registry */
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
