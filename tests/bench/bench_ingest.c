/* bench_ingest.c -- sample ingest rate of schema/store (batched, WAL), and
 * the same rows as an SQL script for the sqlite3 CLI to insert in one
 * transaction (the peer), so tests/bench/run.sh can compare them.
 *
 *   bench_ingest DB FRAMES COMMIT_INTERVAL_S [SCRIPT.sql]
 * prints "store_frame, commit every C s: N frames, M samples in S s = X
 * samples/s" for frames 1 s of test time apart, committed every
 * COMMIT_INTERVAL_S of test time (1 on wall clocks, 60 in `fracrig run` on
 * the virtual clock), then "bytes per sample: B (file F bytes)" after a
 * checkpoint.  Every value is a full-precision double, the worst case for
 * the file's size (a set point that is a whole number takes fewer bytes).
 * Samples rather than rows: schema 4 stores a frame as one row of all its
 * channels, schema 1..3 stored one row per channel and one per frame. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <time.h>
#include "channel.h"
#include "err.h"
#include "store.h"

static double
now(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

static void
fill(struct frame *f, long k)
{
	f->t = (double)k;
	for (int c = 0; c < CH_COUNT; c++)
		f->v[c] = 1000.0 * c + sin(0.001 * (double)k + c);
}

int
main(int argc, char **argv)
{
	struct store *st;
	struct store_test t = { 0 };
	struct frame f;
	char err[FR_ERRLEN];
	long n;
	double t0, dt, every;

	if (argc < 4 || (n = strtol(argv[2], NULL, 10)) <= 0 ||
	    (every = strtod(argv[3], NULL)) <= 0) {
		fprintf(stderr, "usage: bench_ingest DB FRAMES COMMIT_INTERVAL_S [SCRIPT.sql]\n");
		return 2;
	}
	if (store_open(&st, argv[1], err, sizeof err) < 0) {
		fprintf(stderr, "bench_ingest: %s\n", err);
		return 1;
	}
	store_set_commit_interval(st, every);
	t.name = "ingest benchmark";
	t.recipe_text = "";
	t.config_text = "";
	if (store_test_begin(st, &t) < 0) {
		fprintf(stderr, "bench_ingest: %s\n", store_errmsg(st));
		return 1;
	}
	t0 = now();
	for (long k = 0; k < n; k++) {
		fill(&f, k);
		if (store_frame(st, t.id, k, (int)(k / 3600), 2, &f) < 0) {
			fprintf(stderr, "bench_ingest: %s\n", store_errmsg(st));
			return 1;
		}
	}
	store_flush(st);
	dt = now() - t0;
	printf("store_frame, commit every %g s: %ld frames, %ld samples in %.3f s = %.0f samples/s\n",
	       every, n, n * CH_COUNT, dt, (double)(n * CH_COUNT) / dt);
	store_close(st);	/* the last connection: checkpoints the WAL into the file */
	free(t.uuid);
	{
		struct stat sb;

		if (stat(argv[1], &sb) == 0)
			printf("bytes per sample: %.2f (file %lld bytes)\n",
			       (double)sb.st_size / (double)(n * CH_COUNT), (long long)sb.st_size);
	}

	if (argc > 4) {
		/* The same rows for the sqlite3 CLI, test row 1 assumed present. */
		FILE *fp = fopen(argv[4], "w");
		if (fp == NULL) {
			perror(argv[4]);
			return 1;
		}
		fputs("BEGIN;\n", fp);
		for (long k = 0; k < n; k++) {
			fill(&f, k);
			fprintf(fp, "INSERT INTO frame VALUES(1,%ld,%.17g,%ld,2", k, f.t, k / 3600);
			for (int c = 0; c < CH_COUNT; c++)
				fprintf(fp, ",%.17g", f.v[c]);
			fputs(");\n", fp);
		}
		fputs("COMMIT;\n", fp);
		fclose(fp);
	}
	return 0;
}
