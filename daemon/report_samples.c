/* report_samples.c -- "samples-csv": every frame of a test, one row per
 * tick: t_s, stage (1-based; empty outside a stage), then every channel in
 * enum chan order as NAME_UNIT in SI as stored (dp_Pa, flow_m3_per_s,
 * temp_K ...).  An empty field: no reading.
 *
 * Row by row from a store cursor: a test of any length in constant
 * memory. */
#include <math.h>
#include <stdio.h>
#include "report_fmt.h"
#include "channel.h"
#include "err.h"

/* "m3/s" -> "m3_per_s", "0/1" -> "0_1": a header cell without '/', which
 * some spreadsheet imports read as a date or a division. */
static void
csv_unit(FILE *out, const char *u)
{
	for (size_t i = 0; u[i] != '\0'; i++) {
		if (u[i] == '/')
			fputs(i > 0 && u[i - 1] >= '0' && u[i - 1] <= '9' &&
			      u[i + 1] >= '0' && u[i + 1] <= '9' ? "_" : "_per_", out);
		else
			fputc(u[i], out);
	}
}

/* The stage whose [t_start, t_end) holds t, 0-based, or -1. */
static int
stage_at(const struct report_data *d, double t)
{
	for (size_t i = 0; i < d->n_stages; i++) {
		const struct store_stage *g = &d->stages[i];
		if (t >= g->t_start && (!isfinite(g->t_end) || t < g->t_end))
			return g->idx;
	}
	return -1;
}

static int
write_samples(const struct report_data *d, size_t n, FILE *out, char *err, size_t errlen)
{
	struct store_cursor *cur = NULL;
	struct frame f;
	int rc;

	(void)n;
	if ((rc = store_frames_open(d->st, d->test.id, -INFINITY, INFINITY,
				    STORE_ALL_CHANS, &cur)) != 0) {
		snprintf(err, errlen, "%s", store_errmsg(d->st));
		return rc;
	}
	fputs("t_s,stage", out);
	for (int c = 0; c < CH_COUNT; c++) {
		const struct chan_info *ci = chan_info((enum chan)c);
		fprintf(out, ",%s_", ci->name);
		csv_unit(out, ci->unit);
	}
	fputc('\n', out);
	while ((rc = store_frames_next(cur, &f, NULL)) == 1) {
		int g = stage_at(d, f.t);

		fprintf(out, "%.10g,", f.t);
		if (g >= 0)
			fprintf(out, "%d", g + 1);
		for (int c = 0; c < CH_COUNT; c++)
			report_csv_num(out, f.v[c], c == CH_STATUS ? 10 : 8);
		fputc('\n', out);
	}
	store_frames_close(cur);
	if (rc < 0) {
		snprintf(err, errlen, "%s", store_errmsg(d->st));
		return rc;
	}
	if (ferror(out) || fflush(out) != 0) {
		snprintf(err, errlen, "report: test %lld: writing the samples CSV failed",
			 (long long)d->test.id);
		return FR_EIO;
	}
	return 0;
}

const struct report_fmt report_fmt_samples = {
	.version = 1,
	.name = "samples-csv",
	.extension = "csv",
	.content_type = "text/csv; charset=utf-8",
	.write = write_samples,
};
