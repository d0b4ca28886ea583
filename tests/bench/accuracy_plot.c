/* accuracy_plot.c -- the log-log plot of error against run time for the
 * accuracy benchmark: reads the CSV `fracsim bench accuracy --csv` writes
 * (accuracy.h's columns) and draws it with the project's own SVG plots
 * (daemon/svg.c, compiled in here: the simulator never links the daemon,
 * so the plot is this separate program's).
 *     accuracy_plot [CSV [SVG]]
 * defaults tests/bench/results/accuracy.csv and .../accuracy.svg.
 * One marker series per tier and quantity (x: the rung's CPU seconds, y:
 * its error in percent against its scene's reference); the reference rows
 * (error 0 by definition) and errors below 1e-4 % (round-off: the analytic
 * tier's conductivity) are left out, and the title says how many.  Exit 1
 * with one line on stderr for a file that cannot be read, parsed or
 * written. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "accuracy.h"
#include "err.h"
#include "fileio.h"
#include "svg.h"

#define FLOOR 1e-4      /* percent: below it an error is round-off */

int
main(int argc, char **argv)
{
	const char *in = argc > 1 ? argv[1] : "tests/bench/results/accuracy.csv";
	const char *out = argc > 2 ? argv[2] : "tests/bench/results/accuracy.svg";
	static const char *const tiers[] = { "analytic", "continuum", "dem", "cfd-dem" };
	struct acc_table t;
	struct svg_plot *p = NULL;
	char err[FR_ERRLEN], *text = NULL, title[200], tmp[1100];
	size_t len, left = 0, drawn = 0;
	double *x = NULL, *y = NULL;
	FILE *f;
	int rc = 1;

	if (fio_read_text(in, "the accuracy CSV", (size_t)16 << 20, &text, &len, err,
			  sizeof(err)) < 0
	    || acc_table_parse(in, text, len, &t, err, sizeof(err)) < 0) {
		fprintf(stderr, "accuracy_plot: %s\n", err);
		free(text);
		return 1;
	}
	x = calloc(t.n + 1, sizeof(*x));
	y = calloc(t.n + 1, sizeof(*y));
	for (size_t i = 0; i < t.n; i++)
		for (int q = 0; q < ACC_NQ; q++)
			if (t.row[i].ok && t.row[i].ref_kind != ACC_REF_SELF
			    && isfinite(t.row[i].err[q]) && t.row[i].err[q] < FLOOR)
				left++;
	snprintf(title, sizeof(title), "fracsim bench accuracy: error against run time "
		 "(%zu points below %g %% left out)", left, FLOOR);
	if (x == NULL || y == NULL || svg_plot_new(&p, 760, 480, title) < 0)
		goto out;
	svg_axis(p, SVG_X, "CPU time per run (s)", 1, NAN, NAN);
	svg_axis(p, SVG_Y, "error against the reference (%)", 1, NAN, NAN);
	for (size_t k = 0; k < sizeof(tiers) / sizeof(tiers[0]); k++)
		for (int q = 0; q < ACC_NQ; q++) {
			size_t n = 0;
			char name[64];

			for (size_t i = 0; i < t.n; i++) {
				const struct acc_row *r = &t.row[i];

				if (strcmp(r->tier, tiers[k]) != 0 || !r->ok
				    || r->ref_kind == ACC_REF_SELF || !isfinite(r->err[q])
				    || r->err[q] < FLOOR || !(r->cpu_s > 0))
					continue;
				/* in order of time, so the faint link reads as a trend */
				size_t j = n++;
				while (j > 0 && x[j - 1] > r->cpu_s) {
					x[j] = x[j - 1];
					y[j] = y[j - 1];
					j--;
				}
				x[j] = r->cpu_s;
				y[j] = r->err[q];
			}
			if (n == 0)
				continue;
			snprintf(name, sizeof(name), "%s: %s", tiers[k], acc_q_name(q));
			if (svg_series(p, name, SVG_MARKERS, (int)(k * ACC_NQ) + q, SVG_Y, x, y,
				       NULL, n) < 0)
				goto out;
			drawn += n;
		}
	snprintf(tmp, sizeof(tmp), "%s.tmp", out);
	if ((f = fopen(tmp, "w")) == NULL) {
		perror(tmp);
		goto out;
	}
	if (svg_plot_write(p, f) < 0 || fputc('\n', f) == EOF || fclose(f) != 0
	    || rename(tmp, out) != 0) {
		fprintf(stderr, "accuracy_plot: %s: could not write the plot\n", out);
		remove(tmp);
		goto out;
	}
	printf("wrote %s: %zu points from %zu rows of %s\n", out, drawn, t.n, in);
	rc = 0;
out:
	svg_plot_free(p);
	acc_table_free(&t);
	free(text);
	free(x);
	free(y);
	return rc;
}
