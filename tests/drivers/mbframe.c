/* mbframe.c -- a test tool for the interop tests: open a backend through
 * driver.h, write the set points given, read one frame and print it as
 * "channel value" lines (SI, %.17g; "nan" for no reading), then the
 * driver's note, if any, as "note TEXT".
 *
 *   mbframe modbus REGISTERS [chan=SI ...]
 *   mbframe sim SCENE SEED
 * Exit 0, or 1 with the driver's message on stderr. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "driver.h"

static int
set_points(struct drv *d, int argc, char **argv)
{
	for (int i = 0; i < argc; i++) {
		char name[32], *eq = strchr(argv[i], '='), *end;
		double v;
		int c;

		if (eq == NULL || (size_t)(eq - argv[i]) >= sizeof name) {
			fprintf(stderr, "mbframe: '%s': expected chan=SI\n", argv[i]);
			return 1;
		}
		memcpy(name, argv[i], (size_t)(eq - argv[i]));
		name[eq - argv[i]] = '\0';
		errno = 0;
		v = strtod(eq + 1, &end);
		if ((c = chan_by_name(name)) < 0 || end == eq + 1 || *end != '\0' || errno == ERANGE) {
			fprintf(stderr, "mbframe: '%s': unknown channel or bad number\n", argv[i]);
			return 1;
		}
		if (drv_write(d, (enum chan)c, v) < 0) {
			fprintf(stderr, "mbframe: %s\n", d->err);
			return 1;
		}
	}
	return 0;
}

int
main(int argc, char **argv)
{
	struct drv_config cfg = { 0 };
	struct drv *d = NULL;
	void *conf = NULL;
	struct frame f;
	char err[FR_ERRLEN];
	int rc = 1;

	if (argc < 3 || (strcmp(argv[1], "sim") == 0 && argc != 4)) {
		fprintf(stderr, "usage: mbframe modbus REGISTERS [chan=SI ...] | mbframe sim SCENE SEED\n");
		return 2;
	}
	if (strcmp(argv[1], "sim") == 0) {
		rc = drv_conf_make(&conf, "sim", err, sizeof err, "rig.scene", argv[2], NULL);
		cfg.seed = strtoull(argv[3], NULL, 10);
	} else {
		rc = drv_conf_make(&conf, "modbus", err, sizeof err, "modbus.registers", argv[2],
				   "modbus.response_timeout", "1 s", "modbus.stale_time", "0 s", NULL);
	}
	cfg.conf = conf;
	if (rc < 0 || drv_open(&d, argv[1], &cfg, err, sizeof err) < 0) {
		fprintf(stderr, "mbframe: %s\n", err);
		drv_conf_free(conf);
		return 1;
	}
	drv_conf_free(conf);
	rc = 1;
	if (strcmp(argv[1], "modbus") == 0 && set_points(d, argc - 3, argv + 3) != 0)
		goto out;
	if (drv_read_frame(d, &f) < 0) {
		fprintf(stderr, "mbframe: %s\n", d->err);
		goto out;
	}
	for (int c = 0; c < CH_COUNT; c++)
		printf("%s %.17g\n", chan_info((enum chan)c)->name, f.v[c]);
	if (d->err[0])
		printf("note %s\n", d->err);
	rc = 0;
out:
	drv_close(d);
	return rc;
}
