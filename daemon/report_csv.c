/* report_csv.c -- the CSV report: one header row with the units in the
 * column names, one row per stage with a result (a row of empty numbers
 * is noise in a spreadsheet; the JSON report has every stage).  The
 * "stage" column is 1-based, as engineers count stages.  A missing number
 * is an empty field.
 *
 * RFC 4180 quoting; rows end in LF (every CSV reader accepts it and
 * line-oriented Unix tools prefer it to CRLF). */
#include <stdio.h>
#include "report_fmt.h"
#include "err.h"

static const char csv_header[] =
	"stage,closure_stress_MPa,closure_stress_psi,temperature_C,flow_mL_min,"
	"dp_kPa,dp_sd_kPa,viscosity_mPas,viscosity_source,width_mm,"
	"conductivity_um2cm,conductivity_mDft,permeability_D,uncertainty_pct,"
	"window_start_s,window_end_s,samples,time_at_stress_h,stable,warnings";

/* %.6g: six significant digits, more than any transducer resolves; times
 * take %.10g so a window edge five hours in keeps its tenths of a second. */
static void
csv_row(FILE *out, const struct stage_row *w)
{
	char warn[256] = "";
	size_t len = 0;

	fprintf(out, "%d", w->idx + 1);
	report_csv_num(out, w->stress_MPa, 6);
	report_csv_num(out, w->stress_psi, 6);
	report_csv_num(out, w->temp_C, 6);
	report_csv_num(out, w->flow_mLmin, 6);
	report_csv_num(out, w->dp_kPa, 6);
	report_csv_num(out, w->dp_sd_kPa, 6);
	report_csv_num(out, w->visc_mPas, 6);
	report_csv_text(out, w->visc_source);
	report_csv_num(out, w->width_mm, 6);
	report_csv_num(out, w->kw_um2cm, 6);
	report_csv_num(out, w->kw_mDft, 6);
	report_csv_num(out, w->k_D, 6);
	report_csv_num(out, w->unc_pct, 6);
	report_csv_num(out, w->win_start_s, 10);
	report_csv_num(out, w->win_end_s, 10);
	fprintf(out, ",%lld", (long long)w->samples);
	report_csv_num(out, w->tas_h, 6);
	report_csv_text(out, w->stable ? "yes" : "no");
	for (size_t i = 0; i < w->n_warn && len < sizeof warn; i++) {
		int k = snprintf(warn + len, sizeof warn - len, "%s%s",
				 i > 0 ? "; " : "", w->warn[i]);
		if (k > 0)
			len += (size_t)k;
	}
	report_csv_text(out, warn);
	fputc('\n', out);
}

static int
write_csv(const struct report_data *d, size_t n, FILE *out, char *err, size_t errlen)
{
	struct stage_row w;

	(void)n;
	fprintf(out, "%s\n", csv_header);
	for (size_t i = 0; i < d->n_results; i++) {
		row_fill(&w, report_stage_of(d, d->results[i].stage_idx), &d->results[i]);
		csv_row(out, &w);
	}
	if (ferror(out) || fflush(out) != 0) {
		snprintf(err, errlen, "report: test %lld: writing the CSV report failed",
			 (long long)d->test.id);
		return FR_EIO;
	}
	return 0;
}

const struct report_fmt report_fmt_csv = {
	.version = 1,
	.name = "csv",
	.extension = "csv",
	.content_type = "text/csv; charset=utf-8",
	.write = write_csv,
};
