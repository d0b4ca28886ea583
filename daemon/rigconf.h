/* rigconf.h -- the rig configuration (etc/fracrig.conf): which backend, the
 * safety limits, the transducer accuracies, where the data goes.
 *
 *   [rig]         name, backend (one of the registry's: drv_find),
 *                 seed (integer, the run's), and a backend's keys if it
 *                 puts them there (sim's scene)
 *   [database]    path, reports (directory for run's reports)
 *   [clock]       mode (virtual|wall|scaled:N, N >= 0.01)
 *   [limits]      max_stress, max_inlet_pressure, max_dp, max_temperature,
 *                 max_flow, max_ramp; max_stirrer (optional, default
 *                 20 rev/s = 1200 rpm, the virtual rig's stirrer range)
 *   [transducers] dp_accuracy (Pa), flow_accuracy (m3/s), temp_accuracy (K),
 *                 lvdt_accuracy (m), length_accuracy (m), width_accuracy (m)
 *   [safe_state]  pump (stop|hold), stress (hold|ramp_down)
 *   [daemon]      socket (control socket path, default var/fracrigd.sock),
 *                 lock (pid/lock file, default var/fracrigd.pid),
 *                 on_restart (resume|interrupt: a test found running at
 *                 start-up), pause_rampdown (time, default 60 s)
 *   [upload]      url (http:// or https://; none: no uploads), token_file
 *                 (mode 0600, else refused when sending), ca_file (PEM, a
 *                 private CA), timeout (per request, default 10 s)
 *   [modbus]      watchdog (test time, default 10 s: bad data longer than
 *                 this puts any rig in its safe state), and the modbus
 *                 backend's keys
 *   backends'     each driver backend declares its own keys in its ops
 *                 table (driver.h: drv_ops.keys; e.g. sim's [rig] scene,
 *                 modbus's [modbus] registers ...), in [rig], [modbus] or
 *                 a section of its own.  They are parsed with the
 *                 backend's table into an object only the backend reads
 *                 (drv_conf), kept here for drv_open; every registered
 *                 backend's keys are checked, the selected one's kept.
 *                 Nothing here names a backend's key: a new backend's
 *                 settings need no change to this file.
 *
 * Paths are used as written (relative to the working directory).  Errors
 * name file:line, section, key, value and what was expected; unknown keys
 * are errors.  The text is kept verbatim for the database.
 *
 * Ownership: rigconf_load fills a caller-owned struct and allocates text
 * and drv_conf; rigconf_clear frees them.  A struct copy shares them: clear
 * one copy only. */
#ifndef FR_RIGCONF_H
#define FR_RIGCONF_H

#include <stddef.h>
#include <stdint.h>
#include "driver.h"

enum clock_mode { CLOCK_VIRTUAL = 0, CLOCK_WALL, CLOCK_SCALED };

struct rigconf {
	char   path[512];
	char  *text;

	char   name[128];
	char   backend[32];
	uint64_t seed;             /* the run's random seed, recorded with the test */
	const struct drv_ops *drv; /* the backend [rig] backend names */
	void  *drv_conf;           /* its settings (NULL: it has no keys), for
				    * drv_config.conf */

	char   db_path[512];
	char   report_dir[512];

	enum clock_mode clock;
	double clock_scale;        /* N for scaled:N */

	double max_stress;         /* Pa */
	double max_inlet_pressure; /* Pa, absolute */
	double max_dp;             /* Pa */
	double max_temperature;    /* K */
	double max_flow;           /* m3/s */
	double max_ramp;           /* Pa/s */
	double max_stirrer;        /* rev/s */

	double u_dp;               /* Pa, standard uncertainty of dp */
	double u_flow;             /* m3/s */
	double u_temp;             /* K */
	double u_lvdt;             /* m */
	double u_length;           /* m */
	double u_width;            /* m */

	int    safe_pump_stop;     /* 1: stop the pump; 0: hold the rate */
	int    safe_stress_ramp;   /* 1: ramp the stress down; 0: hold it */

	double watchdog;           /* s, test time, [modbus] watchdog: comms or data
				    * lost longer -> safe state */

	char   socket_path[108];   /* [daemon] socket (sun_path's size) */
	char   lock_path[512];     /* [daemon] lock */
	int    restart_resume;     /* [daemon] on_restart: 1 resume, 0 interrupt */
	double pause_rampdown;     /* s, [daemon] pause_rampdown */

	char   upload_url[512];        /* [upload] url; "" = no uploads */
	char   upload_token_file[512]; /* "" = no Authorization header */
	char   upload_ca_file[512];    /* "" = the system's CAs */
	double upload_timeout;         /* s, per request */
};

int  rigconf_load(struct rigconf *c, const char *path, char *err, size_t errlen);
/* The same from a config's text (stored with a test); name stands for the
 * path in c->path and in messages. */
int  rigconf_load_text(struct rigconf *c, const char *name, const char *text, char *err,
		       size_t errlen);
void rigconf_clear(struct rigconf *c);

/* The selected backend's setting [section] key: where its value sits in
 * drv_conf (drv_conf_field; *k its table entry, may be NULL), NULL when
 * that backend has no such key. */
const void *rigconf_backend_field(const struct rigconf *c, const char *section,
				  const char *key, const struct conf_key **k);
/* Set it from text as the file would (a command-line override such as
 * --scene); FR_ENOTFOUND when the backend has no such key. */
int rigconf_backend_set(struct rigconf *c, const char *section, const char *key,
			const char *value, char *err, size_t errlen);

#endif
