/* bench_modbus.c -- latency of one full frame read (every channel of the
 * map, every block) through the modbus driver, over whatever the map
 * points at (bench_modbus.sh: fracsim serve on loopback).
 *
 *   bench_modbus REGISTERS N
 * prints "frames N median_us P50 p99_us P99 max_us MAX frames_per_s F". */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "driver.h"

static double
now(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

static int
cmp(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;

	return x < y ? -1 : x > y;
}

int
main(int argc, char **argv)
{
	struct drv_config cfg = { 0 };
	struct drv *d = NULL;
	void *conf = NULL;
	struct frame f;
	char err[FR_ERRLEN];
	double *lat, t0, t1;
	long n;
	int rc = 1;

	if (argc != 3 || (n = strtol(argv[2], NULL, 10)) < 10) {
		fprintf(stderr, "usage: bench_modbus REGISTERS N (N >= 10)\n");
		return 2;
	}
	if (drv_conf_make(&conf, "modbus", err, sizeof err, "modbus.registers", argv[1],
			  "modbus.response_timeout", "1 s", "modbus.stale_time", "0 s", NULL) < 0) {
		fprintf(stderr, "bench_modbus: %s\n", err);
		return 1;
	}
	cfg.conf = conf;
	if ((lat = malloc((size_t)n * sizeof *lat)) == NULL) {
		drv_conf_free(conf);
		return 1;
	}
	if (drv_open(&d, "modbus", &cfg, err, sizeof err) < 0) {
		drv_conf_free(conf);
		fprintf(stderr, "bench_modbus: %s\n", err);
		goto out;
	}
	drv_conf_free(conf);    /* open copies what it keeps */
	for (int i = 0; i < 50; i++)      /* warm up: connections, caches */
		drv_read_frame(d, &f);
	t0 = now();
	for (long i = 0; i < n; i++) {
		double a = now();
		if (drv_read_frame(d, &f) < 0 || d->err[0] != '\0') {
			fprintf(stderr, "bench_modbus: frame %ld: %s\n", i, d->err);
			goto out;
		}
		lat[i] = now() - a;
	}
	t1 = now();
	qsort(lat, (size_t)n, sizeof *lat, cmp);
	printf("frames %ld median_us %.1f p99_us %.1f max_us %.1f frames_per_s %.0f\n", n,
	       lat[n / 2] * 1e6, lat[(long)(0.99 * (double)(n - 1))] * 1e6, lat[n - 1] * 1e6,
	       (double)n / (t1 - t0));
	rc = 0;
out:
	drv_close(d);
	free(lat);
	return rc;
}
