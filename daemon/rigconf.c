/* rigconf.c -- the rig configuration (etc/fracrig.conf): the table behind rigconf.h.
 *
 * conf_load reads the file; here are the daemon's key tables, the [clock]
 * mode (which is not one word of a list: "scaled:N"), and the checks
 * conf_load's inclusive ranges cannot say (limits strictly > 0).
 *
 * The backends' settings are not here: each driver backend declares its
 * keys in its ops table (driver.h), and this file parses them with that
 * table into an object of the backend's, which it hands to drv_open
 * unread.  rig_keys holds the sections only the daemon has; the sections
 * a backend has a key in ([rig], where sim's scene is, and [modbus], where
 * the daemon's watchdog is) are not in it, so conf_load passes their keys
 * to rig_other, which gives each to the daemon's shared_keys or to every
 * backend that declares it.  Every registered backend's keys are checked,
 * whichever [rig] backend is; the selected one's object is kept. */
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
#include "driver.h"
#include "rigconf.h"
#include "units.h"

#define RC_MAX_BACKENDS 32

/* One load in progress: the configuration plus what the file said that
 * struct rigconf keeps in another form.  The configuration is the first
 * member, so the table's offsets and the `other` callback share one object. */
struct rcload {
	struct rigconf c;
	int have_clock;
	unsigned given;                      /* bit i: shared_keys[i] was given */
	size_t nb;                           /* backends with keys */
	const struct drv_ops *bops[RC_MAX_BACKENDS];
	void *bconf[RC_MAX_BACKENDS];        /* each one's settings */
};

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

/* The daemon's keys in the sections backends share (rig_other). */
static const struct conf_key shared_keys[] = {
	{ "rig", "name", CONF_STRING, UNITS_NONE, offsetof(struct rcload, c.name),
	  sizeof(((struct rigconf *)0)->name), 0, 0, NULL, 1, NAN, NAN, "a name for this rig" },
	/* Checked against the registry in rig_other. */
	{ "rig", "backend", CONF_STRING, UNITS_NONE, offsetof(struct rcload, c.backend),
	  sizeof(((struct rigconf *)0)->backend), 0, 0, NULL, 1, NAN, NAN,
	  "a driver backend" },
	{ "rig", "seed", CONF_UINT64, UNITS_NONE, offsetof(struct rcload, c.seed), 0, 0, 0, NULL,
	  0, NAN, NAN, "a whole number >= 0" },
	/* The daemon's (safety.c), for every backend; in [modbus] since the
	 * Modbus rig was the first to lose its instruments. */
	{ "modbus", "watchdog", CONF_QTY, UNITS_TIME, offsetof(struct rcload, c.watchdog), 0, 0, 0,
	  NULL, 0, 0.0, NAN, "a test time, e.g. 10 s" },
};

/* The sections only the daemon has. */
static const struct conf_key rig_keys[] = {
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

static const struct conf_key *
find_key(const struct conf_key *keys, size_t n, const char *section, const char *key)
{
	for (size_t i = 0; i < n; i++)
		if (strcmp(keys[i].section, section) == 0 && strcmp(keys[i].key, key) == 0)
			return &keys[i];
	return NULL;
}

static int
has_section(const struct conf_key *keys, size_t n, const char *section)
{
	for (size_t i = 0; i < n; i++)
		if (strcmp(keys[i].section, section) == 0)
			return 1;
	return 0;
}

/* Append to buf (always NUL-terminated, cut at n). */
__attribute__((format(printf, 3, 4)))
static void
add(char *buf, size_t n, const char *fmt, ...)
{
	size_t len = strlen(buf);
	va_list ap;

	if (len + 1 >= n)
		return;
	va_start(ap, fmt);
	vsnprintf(buf + len, n - len, fmt, ap);
	va_end(ap);
}

/* The backends a rig config may name: "sim or modbus". */
static void
list_backends(char *buf, size_t n)
{
	const struct drv_ops *o;
	size_t k = 0, total = 0;

	for (size_t i = 0; (o = drv_backend(i)) != NULL; i++)
		total += !o->by_code;
	for (size_t i = 0; (o = drv_backend(i)) != NULL; i++) {
		if (o->by_code)
			continue;
		add(buf, n, "%s%s", k == 0 ? "" : k + 1 == total ? " or " : ", ", o->name);
		k++;
	}
}

/* [rig] backend: one of the registry's, named by a rig config. */
static int
check_backend(const char *name, char *err, size_t errlen)
{
	const struct drv_ops *o = drv_find(name);

	if (o != NULL && !o->by_code)
		return 0;
	snprintf(err, errlen, "%s (expected a driver backend: ",
		 o != NULL ? "opened by its own command, not by a rig config" : "unknown backend");
	list_backends(err, errlen);
	add(err, errlen, ")");
	return FR_EINVAL;
}

/* "unknown key 'x' in [modbus], a section of backend modbus (expected one
 * of: registers, ..., watchdog)": the keys every owner of the section has. */
static void
unknown_key(const struct rcload *w, const char *section, const char *key, char *err,
	    size_t errlen)
{
	const char *sep = "";
	int daemon = has_section(shared_keys, NKEYS(shared_keys), section);

	snprintf(err, errlen, "unknown key '%s' in [%s], a section of %s", key, section,
		 daemon ? "the daemon and of backend " : "backend ");
	for (size_t b = 0; b < w->nb; b++)
		if (has_section(w->bops[b]->keys, w->bops[b]->nkeys, section)) {
			add(err, errlen, "%s%s", sep, w->bops[b]->name);
			sep = ", ";
		}
	add(err, errlen, " (expected one of: ");
	sep = "";
	for (size_t i = 0; i < NKEYS(shared_keys); i++)
		if (strcmp(shared_keys[i].section, section) == 0) {
			add(err, errlen, "%s%s", sep, shared_keys[i].key);
			sep = ", ";
		}
	for (size_t b = 0; b < w->nb; b++)
		for (size_t i = 0; i < w->bops[b]->nkeys; i++)
			if (strcmp(w->bops[b]->keys[i].section, section) == 0) {
				add(err, errlen, "%s%s", sep, w->bops[b]->keys[i].key);
				sep = ", ";
			}
	add(err, errlen, ")");
}

/* Each section once: the daemon's, [clock], then the backends' new ones. */
static void
unknown_section(const struct rcload *w, const char *section, char *err, size_t errlen)
{
	snprintf(err, errlen, "unknown section [%s] (expected one of: [rig]", section);
	for (size_t i = 0; i < NKEYS(rig_keys); i++)
		if (!has_section(rig_keys, i, rig_keys[i].section))
			add(err, errlen, ", [%s]", rig_keys[i].section);
	add(err, errlen, ", [clock]");
	for (size_t i = 0; i < NKEYS(shared_keys); i++)
		if (!has_section(shared_keys, i, shared_keys[i].section) &&
		    strcmp(shared_keys[i].section, "rig") != 0)
			add(err, errlen, ", [%s]", shared_keys[i].section);
	for (size_t b = 0; b < w->nb; b++) {
		const struct drv_ops *o = w->bops[b];

		for (size_t i = 0; i < o->nkeys; i++) {
			const char *sec = o->keys[i].section;
			int seen = has_section(rig_keys, NKEYS(rig_keys), sec) ||
				   has_section(shared_keys, NKEYS(shared_keys), sec) ||
				   has_section(o->keys, i, sec) || strcmp(sec, "clock") == 0;

			for (size_t a = 0; a < b && !seen; a++)
				seen = has_section(w->bops[a]->keys, w->bops[a]->nkeys, sec);
			if (!seen)
				add(err, errlen, ", [%s]", sec);
		}
	}
	add(err, errlen, ")");
}

/* Every key of a section rig_keys does not hold: [clock], the daemon's
 * keys of the shared sections, and the backends' keys. */
static int
rig_other(void *obj, const char *section, const char *key, const char *value,
	  char *err, size_t errlen)
{
	struct rcload *w = obj;
	const struct conf_key *k;
	int taken = 0, rc;

	if (strcmp(section, "clock") == 0) {
		if (strcmp(key, "mode") == 0)
			return parse_clock(obj, value, err, errlen);
		snprintf(err, errlen, "unknown key '%s' in [clock] (expected one of: mode)", key);
		return 0;
	}
	if ((k = find_key(shared_keys, NKEYS(shared_keys), section, key)) != NULL) {
		if ((rc = conf_set(shared_keys, NKEYS(shared_keys), w, section, key, value, err,
				   errlen)) < 0)
			return rc;
		if (k->offset == offsetof(struct rcload, c.backend) &&
		    (rc = check_backend(w->c.backend, err, errlen)) < 0)
			return rc;
		w->given |= 1u << (k - shared_keys);
		taken = 1;
	}
	/* A key two backends declare (one register map for two Modbus
	 * flavours) goes to both. */
	for (size_t b = 0; b < w->nb; b++) {
		const struct drv_ops *o = w->bops[b];

		if (find_key(o->keys, o->nkeys, section, key) == NULL)
			continue;
		if ((rc = drv_conf_set(o, w->bconf[b], section, key, value, err, errlen)) < 0)
			return rc;
		taken = 1;
	}
	if (taken)
		return 1;
	if (has_section(shared_keys, NKEYS(shared_keys), section))
		unknown_key(w, section, key, err, errlen);
	else {
		for (size_t b = 0; b < w->nb; b++)
			if (has_section(w->bops[b]->keys, w->bops[b]->nkeys, section)) {
				unknown_key(w, section, key, err, errlen);
				return 0;
			}
		unknown_section(w, section, err, errlen);
	}
	return 0;
}

static int
check_rigconf(struct rcload *w, char *err, size_t errlen)
{
	struct rigconf *c = &w->c;
	char val[256];

	/* The daemon's required keys of the shared sections, as conf_load
	 * says a missing key. */
	for (size_t i = 0; i < NKEYS(shared_keys); i++) {
		const struct conf_key *k = &shared_keys[i];

		if (!k->required || (w->given & (1u << i)))
			continue;
		snprintf(err, errlen, "%s: [%s] %s: missing (expected %s%s", c->path,
			 k->section, k->key, k->expect,
			 k->offset == offsetof(struct rcload, c.backend) ? ": " : ")");
		if (k->offset == offsetof(struct rcload, c.backend)) {
			list_backends(err, errlen);
			add(err, errlen, ")");
		}
		return FR_EMISSING;
	}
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
	c->drv = drv_find(c->backend);
	/* Each backend judges its own settings; what it requires only when
	 * it is the one selected (its table's required keys, its check's),
	 * it requires then. */
	for (size_t b = 0; b < w->nb; b++) {
		const struct drv_ops *o = w->bops[b];
		int rc;

		for (size_t i = 0; o == c->drv && i < o->nkeys; i++) {
			const struct conf_key *k = &o->keys[i];

			if (!k->required || conf_find_line(c->text, k->section, k->key, NULL, 0) > 0)
				continue;
			snprintf(err, errlen, "%s: [%s] %s: missing (expected %s, required when "
				 "backend = %s)", c->path, k->section, k->key,
				 k->expect != NULL ? k->expect : "a value", o->name);
			return FR_EMISSING;
		}
		if (o->conf_check != NULL &&
		    (rc = o->conf_check(w->bconf[b], o == c->drv, c->path, c->text, err,
					errlen)) < 0)
			return rc;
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
	c->watchdog = 10.0;
	snprintf(c->socket_path, sizeof(c->socket_path), "var/fracrigd.sock");
	snprintf(c->lock_path, sizeof(c->lock_path), "var/fracrigd.pid");
	c->restart_resume = 1;
	c->pause_rampdown = 60.0;
	c->upload_timeout = 10.0;
}

/* Every registered backend with keys gets an object of its defaults. */
static int
backends_new(struct rcload *w, char *err, size_t errlen)
{
	const struct drv_ops *o;
	int rc;

	for (size_t i = 0; (o = drv_backend(i)) != NULL; i++) {
		if (o->nkeys == 0)
			continue;
		if (w->nb == RC_MAX_BACKENDS) {
			snprintf(err, errlen, "%s: more than %d backends with settings", w->c.path,
				 RC_MAX_BACKENDS);
			return FR_ERANGE;
		}
		if ((rc = drv_conf_new(&w->bconf[w->nb], o, err, errlen)) < 0)
			return rc;
		w->bops[w->nb++] = o;
	}
	return 0;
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
	if ((rc = backends_new(w, err, errlen)) < 0)
		goto out;
	if (text != NULL)
		rc = conf_load_text(path, text, len, rig_keys, NKEYS(rig_keys), w, rig_other,
				    &w->c.text, err, errlen);
	else
		rc = conf_load(path, rig_keys, NKEYS(rig_keys), w, rig_other, &w->c.text,
			       err, errlen);
	if (rc < 0 || (rc = check_rigconf(w, err, errlen)) < 0)
		goto out;
	/* The selected backend's settings go with the config. */
	for (size_t b = 0; b < w->nb; b++)
		if (w->bops[b] == w->c.drv) {
			w->c.drv_conf = w->bconf[b];
			w->bconf[b] = NULL;
		}
	*c = w->c;
	w->c.text = NULL;
out:
	for (size_t b = 0; b < w->nb; b++)
		drv_conf_free(w->bconf[b]);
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

const void *
rigconf_backend_field(const struct rigconf *c, const char *section, const char *key,
		      const struct conf_key **k)
{
	if (c == NULL || c->drv == NULL)
		return NULL;
	return drv_conf_field(c->drv, c->drv_conf, section, key, k);
}

int
rigconf_backend_set(struct rigconf *c, const char *section, const char *key,
		    const char *value, char *err, size_t errlen)
{
	if (c == NULL || c->drv == NULL || c->drv_conf == NULL ||
	    drv_conf_field(c->drv, c->drv_conf, section, key, NULL) == NULL) {
		snprintf(err, errlen, "backend '%s' has no key [%s] %s",
			 c != NULL ? c->backend : "?", section, key);
		return FR_ENOTFOUND;
	}
	return drv_conf_set(c->drv, c->drv_conf, section, key, value, err, errlen);
}

void
rigconf_clear(struct rigconf *c)
{
	if (c == NULL)
		return;
	free(c->text);
	drv_conf_free(c->drv_conf);
	memset(c, 0, sizeof(*c));
}
