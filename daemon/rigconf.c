/* rigconf.c -- the rig configuration (etc/fracrig.conf): the table behind rigconf.h.
 *
 * conf_load reads the file; here are the key table, the [clock] mode (which
 * is not one word of a list: "scaled:N"), and the checks conf_load's
 * inclusive ranges cannot say: limits strictly > 0, and a scene when the
 * backend is the simulator. */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "config.h"
#include "conf.h"
#include "err.h"
#include "rigconf.h"
#include "units.h"

/* One load in progress: the configuration plus what the file said that
 * struct rigconf keeps in another form.  The configuration is the first
 * member, so the table's offsets and the `other` callback share one object. */
struct rcload {
	struct rigconf c;
	int backend;        /* index into backends[] */
	int have_clock;
};

/* The driver backends this build knows.  modbus and replay join the list
 * when their drivers do. */
static const char *const backends[] = { "sim", "modbus", NULL };
static const char *const pump_choices[] = { "hold", "stop", NULL };        /* index = safe_pump_stop */
static const char *const stress_choices[] = { "hold", "ramp_down", NULL }; /* index = safe_stress_ramp */
static const char *const restart_choices[] = { "interrupt", "resume", NULL }; /* index = restart_resume */

#define NOB NAN
#define CF(field) offsetof(struct rcload, c.field)
#define FSIZE(field) sizeof(((struct rigconf *)0)->field)

#define QTY(sec, k, dim, field, req, lo, hi, exp) \
	{ sec, k, CONF_QTY, dim, CF(field), 0, 0, 0, NULL, req, lo, hi, exp }
#define STR(sec, k, field, req, exp) \
	{ sec, k, CONF_STRING, UNITS_NONE, CF(field), FSIZE(field), 0, 0, NULL, req, NOB, NOB, exp }
#define CHOICE(sec, k, off, list, exp) \
	{ sec, k, CONF_CHOICE, UNITS_NONE, off, 0, 0, 0, list, 0, NOB, NOB, exp }

static const struct conf_key rig_keys[] = {
	STR("rig", "name", name, 1, "a name for this rig"),
	{ "rig", "backend", CONF_CHOICE, UNITS_NONE, offsetof(struct rcload, backend), 0, 0, 0,
	  backends, 1, NOB, NOB, "a driver backend: sim or modbus" },
	STR("rig", "scene", scene, 0, "a scene file, e.g. etc/scenes/paper.ini"),
	{ "rig", "seed", CONF_UINT64, UNITS_NONE, CF(seed), 0, 0, 0, NULL, 0, NOB, NOB,
	  "a whole number >= 0" },

	STR("database", "path", db_path, 0, "a database file, e.g. var/fracrig.db"),
	STR("database", "reports", report_dir, 0, "a directory, e.g. var/reports"),

	QTY("limits", "max_stress", UNITS_PRESSURE, max_stress, 1, NOB, NOB,
	    "a closure stress, e.g. 35 MPa"),
	QTY("limits", "max_inlet_pressure", UNITS_PRESSURE, max_inlet_pressure, 1, NOB, NOB,
	    "an absolute pressure, e.g. 3 MPa"),
	QTY("limits", "max_dp", UNITS_PRESSURE, max_dp, 1, NOB, NOB,
	    "a differential pressure, e.g. 340 kPa"),
	QTY("limits", "max_temperature", UNITS_TEMPERATURE, max_temperature, 1, NOB, NOB,
	    "a temperature, e.g. 150 C"),
	QTY("limits", "max_flow", UNITS_FLOW, max_flow, 1, NOB, NOB,
	    "a pump rate, e.g. 400 mL/min"),
	QTY("limits", "max_ramp", UNITS_STRESS_RATE, max_ramp, 1, NOB, NOB,
	    "a stress rate, e.g. 5 MPa/min"),
	/* Optional, unlike the others: a rig config written before it existed
	 * gets the virtual rig's stirrer range (20 rev/s). */
	QTY("limits", "max_stirrer", UNITS_ROTATION, max_stirrer, 0, NOB, NOB,
	    "a stirrer speed, e.g. 1200 rpm"),

	QTY("transducers", "dp_accuracy", UNITS_PRESSURE, u_dp, 0, 0.0, NOB,
	    "a pressure, e.g. 70 Pa"),
	QTY("transducers", "flow_accuracy", UNITS_FLOW, u_flow, 0, 0.0, NOB,
	    "a pump rate, e.g. 0.01 mL/min"),
	/* A difference, read by an absolute-temperature parser: checked after
	 * the load (check_rigconf), since "0.1 C" reads as 273.25 K. */
	QTY("transducers", "temp_accuracy", UNITS_TEMPERATURE, u_temp, 0, NOB, NOB,
	    "a temperature difference in K, e.g. 0.1 K"),
	QTY("transducers", "lvdt_accuracy", UNITS_LENGTH, u_lvdt, 0, 0.0, NOB,
	    "a length, e.g. 1 um"),
	QTY("transducers", "length_accuracy", UNITS_LENGTH, u_length, 0, 0.0, NOB,
	    "a length, e.g. 0.1 mm"),
	QTY("transducers", "width_accuracy", UNITS_LENGTH, u_width, 0, 0.0, NOB,
	    "a length, e.g. 0.1 mm"),

	CHOICE("safe_state", "pump", CF(safe_pump_stop), pump_choices, "stop or hold"),
	CHOICE("safe_state", "stress", CF(safe_stress_ramp), stress_choices,
	       "hold or ramp_down"),

	STR("daemon", "socket", socket_path, 0, "a socket path, e.g. /run/fracrig/fracrigd.sock"),
	STR("daemon", "lock", lock_path, 0, "a lock file path, e.g. var/fracrigd.pid"),
	CHOICE("daemon", "on_restart", CF(restart_resume), restart_choices, "resume or interrupt"),
	QTY("daemon", "pause_rampdown", UNITS_TIME, pause_rampdown, 0, 0.0, NOB,
	    "a time, e.g. 60 s"),

	STR("upload", "url", upload_url, 0, "an http:// or https:// URL of the lab's server"),
	STR("upload", "token_file", upload_token_file, 0, "a file holding the bearer token, mode 0600"),
	STR("upload", "ca_file", upload_ca_file, 0, "a PEM file of the CA that signed the server's certificate"),
	QTY("upload", "timeout", UNITS_TIME, upload_timeout, 0, 0.1, 600.0,
	    "a time from 0.1 s to 10 min, e.g. 10 s"),

	STR("modbus", "registers", mb_registers, 0, "a register map, e.g. etc/registers.ini"),
	QTY("modbus", "response_timeout", UNITS_TIME, mb_response_timeout, 0, 1e-3, 60.0,
	    "a time, e.g. 0.2 s"),
	QTY("modbus", "byte_timeout", UNITS_TIME, mb_byte_timeout, 0, 0.0, 60.0,
	    "a time, e.g. 0.05 s"),
	QTY("modbus", "watchdog", UNITS_TIME, watchdog, 0, 0.0, NOB, "a test time, e.g. 10 s"),
	QTY("modbus", "stale_time", UNITS_TIME, stale_time, 0, 0.0, NOB, "a test time, e.g. 30 s"),
	QTY("modbus", "backoff_min", UNITS_TIME, backoff_min, 0, 1e-3, 3600.0, "a time, e.g. 0.1 s"),
	QTY("modbus", "backoff_max", UNITS_TIME, backoff_max, 0, 1e-3, 3600.0, "a time, e.g. 5 s"),
};

#define NKEYS(t) (sizeof(t) / sizeof((t)[0]))

static const char clock_expect[] = "virtual, wall or scaled:N with N > 0";
#define SCALE_MIN 0.01     /* scaled:N, the slowest */

/* [clock] mode = virtual | wall | scaled:N */
static int
parse_clock(struct rcload *w, const char *value, char *err, size_t errlen)
{
	const char *num;
	char *end;
	double n;

	if (w->have_clock) {
		snprintf(err, errlen, "key given twice");
		return FR_EPARSE;
	}
	if (strcmp(value, "virtual") == 0) {
		w->c.clock = CLOCK_VIRTUAL;
	} else if (strcmp(value, "wall") == 0) {
		w->c.clock = CLOCK_WALL;
	} else if (strncmp(value, "scaled:", 7) == 0) {
		num = value + 7;
		if (*num == '\0' || isspace((unsigned char)*num)) {
			snprintf(err, errlen, "no number after 'scaled:' (expected %s)", clock_expect);
			return FR_EPARSE;
		}
		errno = 0;
		n = strtod(num, &end);
		if (end == num || *end != '\0' || errno == ERANGE || !isfinite(n)) {
			snprintf(err, errlen, "'%s' is not a number (expected %s)", num,
				 clock_expect);
			return FR_EPARSE;
		}
		if (!(n > 0)) {
			snprintf(err, errlen, "scale %s must be > 0 (expected %s)", num,
				 clock_expect);
			return FR_ERANGE;
		}
		/* A tick sleeps tick / N wall seconds: below 0.01 a 60 s tick
		 * would wait more than an hour and a tiny N for ever. */
		if (n < SCALE_MIN) {
			snprintf(err, errlen, "scale %s below %g (allowed: scaled:N with N >= %g, "
				 "N simulated seconds per wall second)", num, SCALE_MIN, SCALE_MIN);
			return FR_ERANGE;
		}
		w->c.clock = CLOCK_SCALED;
		w->c.clock_scale = n;
	} else {
		snprintf(err, errlen, "unknown clock mode (expected %s)", clock_expect);
		return FR_EPARSE;
	}
	w->have_clock = 1;
	return 1;
}

static int
rig_other(void *obj, const char *section, const char *key, const char *value,
	  char *err, size_t errlen)
{
	if (strcmp(section, "clock") != 0)
		snprintf(err, errlen, "unknown section [%s] (expected one of: [rig], "
			 "[database], [clock], [limits], [transducers], [safe_state], [daemon], "
			 "[upload], [modbus])",
			 section);
	else if (strcmp(key, "mode") == 0)
		return parse_clock(obj, value, err, errlen);
	else
		snprintf(err, errlen, "unknown key '%s' in [clock] (expected one of: mode)",
			 key);
	return 0;
}

static int
check_rigconf(struct rcload *w, char *err, size_t errlen)
{
	struct rigconf *c = &w->c;
	char val[256];

	/* Every limit must be a real bound: 0 would trip at once. */
	for (size_t i = 0; i < NKEYS(rig_keys); i++) {
		const struct conf_key *k = &rig_keys[i];
		double v;

		if (strcmp(k->section, "limits") != 0)
			continue;
		memcpy(&v, (const char *)w + k->offset, sizeof(v));
		if (v > 0)
			continue;
		snprintf(err, errlen, "%s:%d: [limits] %s = '%s': must be > 0 (expected %s)",
			 c->path, conf_find_line(c->text, "limits", k->key, val, sizeof(val)),
			 k->key, val, k->expect);
		return FR_ERANGE;
	}
	if (!(c->u_temp <= 10.0)) {
		snprintf(err, errlen, "%s:%d: [transducers] temp_accuracy = '%s': a "
			 "temperature difference, write it in K, at most 10 K (C and F "
			 "read as absolute temperatures: got %g K)", c->path,
			 conf_find_line(c->text, "transducers", "temp_accuracy", val, sizeof(val)),
			 val, c->u_temp);
		return FR_ERANGE;
	}
	snprintf(c->backend, sizeof(c->backend), "%s", backends[w->backend]);
	if (strcmp(c->backend, "modbus") == 0 && c->mb_registers[0] == '\0') {
		snprintf(err, errlen, "%s: [modbus] registers: missing (expected a register map, "
			 "required when backend = modbus)", c->path);
		return FR_EMISSING;
	}
	if (c->backoff_max < c->backoff_min) {
		snprintf(err, errlen, "%s:%d: [modbus] backoff_max = '%s': below backoff_min (expected "
			 "backoff_max >= backoff_min)", c->path,
			 conf_find_line(c->text, "modbus", "backoff_max", val, sizeof(val)), val);
		return FR_ERANGE;
	}
	if (strcmp(c->backend, "sim") == 0 && c->scene[0] == '\0') {
		snprintf(err, errlen, "%s: [rig] scene: missing (expected a scene file, "
			 "required when backend = sim)", c->path);
		return FR_EMISSING;
	}
#if !HAVE_CURL
	/* Refused, not ignored: the lab expects its reports to arrive. */
	if (c->upload_url[0] != '\0') {
		snprintf(err, errlen, "%s:%d: [upload] url: this build has no upload support "
			 "(configured with -Dcurl=disabled; expected no [upload] url, or a build "
			 "with libcurl)", c->path,
			 conf_find_line(c->text, "upload", "url", val, sizeof(val)));
		return FR_EINVAL;
	}
#endif
	return 0;
}

static void
set_defaults(struct rigconf *c)
{
	c->seed = 1;
	snprintf(c->db_path, sizeof(c->db_path), "var/fracrig.db");
	snprintf(c->report_dir, sizeof(c->report_dir), "var/reports");
	c->clock = CLOCK_VIRTUAL;
	c->clock_scale = 1.0;
	c->max_stirrer = 20.0;      /* rev/s, the virtual rig's stirrer */
	c->u_dp = 70.0;
	c->u_flow = 0.01e-6 / 60.0;
	c->u_temp = 0.1;
	c->u_lvdt = 1e-6;
	c->u_length = 0.1e-3;
	c->u_width = 0.1e-3;
	c->safe_pump_stop = 1;
	c->safe_stress_ramp = 0;
	c->mb_response_timeout = 0.5;
	c->mb_byte_timeout = 0.0;
	c->watchdog = 10.0;
	c->stale_time = 30.0;
	c->backoff_min = 0.1;
	c->backoff_max = 5.0;
	snprintf(c->socket_path, sizeof(c->socket_path), "var/fracrigd.sock");
	snprintf(c->lock_path, sizeof(c->lock_path), "var/fracrigd.pid");
	c->restart_resume = 1;
	c->pause_rampdown = 60.0;
	c->upload_timeout = 10.0;
}

/* text == NULL: read the file at path; else parse text, named path. */
static int
load(struct rigconf *c, const char *path, const char *text, size_t len, char *err,
     size_t errlen)
{
	struct rcload *w;
	int rc;

	if (c == NULL || path == NULL) {
		snprintf(err, errlen, "rigconf_load: NULL %s", c == NULL ? "config" : "path");
		return FR_EINVAL;
	}
	memset(c, 0, sizeof(*c));
	if ((w = calloc(1, sizeof(*w))) == NULL) {
		snprintf(err, errlen, "%s: out of memory", path);
		return FR_ENOMEM;
	}
	if ((size_t)snprintf(w->c.path, sizeof(w->c.path), "%s", path) >= sizeof(w->c.path)) {
		snprintf(err, errlen, "%.64s...: path longer than %zu bytes", path,
			 sizeof(w->c.path) - 1);
		rc = FR_EINVAL;
		goto out;
	}
	set_defaults(&w->c);
	if (text != NULL)
		rc = conf_load_text(path, text, len, rig_keys, NKEYS(rig_keys), w, rig_other,
				    &w->c.text, err, errlen);
	else
		rc = conf_load(path, rig_keys, NKEYS(rig_keys), w, rig_other, &w->c.text,
			       err, errlen);
	if (rc < 0 || (rc = check_rigconf(w, err, errlen)) < 0)
		goto out;
	*c = w->c;
	w->c.text = NULL;
out:
	free(w->c.text);
	free(w);
	return rc < 0 ? rc : 0;
}

int
rigconf_load(struct rigconf *c, const char *path, char *err, size_t errlen)
{
	return load(c, path, NULL, 0, err, errlen);
}

int
rigconf_load_text(struct rigconf *c, const char *name, const char *text, char *err,
		  size_t errlen)
{
	return load(c, name, text != NULL ? text : "", text != NULL ? strlen(text) : 0,
		    err, errlen);
}

void
rigconf_clear(struct rigconf *c)
{
	if (c == NULL)
		return;
	free(c->text);
	memset(c, 0, sizeof(*c));
}
