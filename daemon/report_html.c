/* report_html.c -- the HTML conductivity report: one self-contained page an
 * engineer can send or print to PDF.
 *
 * Self-contained means no request leaves the page: the CSS is inline, the
 * plots are inline SVG (svg.c), there is no script, font or image link.
 * Several tests share one page: the conductivity and width plots overlay
 * them (the paper's Fig. 3: kw against closure stress at 0/2/5/10 % fines,
 * log y), then each test has its own section (identity, procedure, results,
 * dp and stress against time, events), starting on a new printed page.
 *
 * Embedment and the retained-fines profile are the simulator's internal
 * state, not measurements, and the store has no channel for either.  For
 * a simulated test whose scene loads they are re-computed (report_sim.c:
 * the scene, this test's schedule, the continuum tier) and plotted in a
 * section that says so on every plot; otherwise the report says why they
 * are not plotted instead of inventing them.
 *
 * The page quotes the recipe, rig config and scene as the operator wrote
 * them ("26 C"), from the values the loader read (report_data's *_asis):
 * this file parses no text.
 *
 * Text from the database is HTML-escaped (svg_escape); numbers that are not
 * known (NaN) print as a dash, never as 0.
 *
 * Errors: running out of memory anywhere (a plot, the model's
 * re-computation) or failing to read the frames fails the whole page with
 * the code; a plot is left out only for a reason the page states (no data,
 * no frames, the model cannot be made for this test). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "report.h"
#include "report_fmt.h"
#include "reduce.h"
#include "svg.h"
#include "units.h"
#include "err.h"


static const char css[] =
	"body{font-family:sans-serif;font-size:10.5pt;color:#222;max-width:1000px;"
	"margin:1.5em auto;padding:0 1em}"
	"h1{font-size:17pt;margin:.2em 0}h2{font-size:13pt;border-bottom:1px solid #999;"
	"margin-top:1.4em}h3{font-size:11pt}"
	"table{border-collapse:collapse;margin:.5em 0}"
	"th,td{border:1px solid #bbb;padding:2px 6px;text-align:right}"
	"th{background:#eef2f7;font-weight:600}td.l,th.l{text-align:left}"
	"table.kv td:first-child{text-align:left;font-weight:600;background:#f6f6f6}"
	"table.kv td{text-align:left}"
	".warn{color:#a04000}.alarm{color:#b03030;font-weight:bold}"
	".plot-block{break-inside:avoid;page-break-inside:avoid;margin:.8em 0}"
	".note{font-size:9.5pt;color:#555}pre{font-size:8.5pt;background:#f6f6f6;"
	"padding:.5em;white-space:pre-wrap}"
	"svg.plot{max-width:100%;height:auto}"
	"section.test{break-before:page;page-break-before:always}"
	"section.first{break-before:auto;page-break-before:auto}"
	"@page{size:A4;margin:14mm}"
	"@media print{body{max-width:none;margin:0;padding:0;font-size:9.5pt}"
	"h2{break-after:avoid;page-break-after:avoid}"
	"table{break-inside:auto}tr{break-inside:avoid;page-break-inside:avoid}}";

static void
esc(FILE *out, const char *s)
{
	svg_escape(out, s != NULL ? s : "");
}

/* A number in a table cell, or a dash when not known. */
static void
td_num(FILE *out, double x, int decimals)
{
	if (isfinite(x))
		fprintf(out, "<td>%.*f</td>", decimals, x);
	else
		fputs("<td>&ndash;</td>", out);
}

static void
kv(FILE *out, const char *key, const char *val)
{
	fprintf(out, "<tr><td>%s</td><td>", key);
	if (val != NULL && val[0] != '\0')
		esc(out, val);
	else
		fputs("&ndash;", out);
	fputs("</td></tr>\n", out);
}

/* The value of `key` in `[section]` as written (the first occurrence,
 * trimmed, an inline " ;" comment dropped), cut to len - 1 bytes; "" if
 * absent. */
static void
ini_get(const struct report_asis *a, const char *section, const char *key,
	char *buf, size_t len)
{
	snprintf(buf, len, "%s", report_asis(a, section, key));
}

static void
legend_name(char *buf, size_t len, const struct report_data *d)
{
	snprintf(buf, len, "#%lld %s", (long long)d->test.id,
		 d->test.name != NULL ? d->test.name : "");
}

/* ---- sections ---- */

/* The test's own duration, in test time.  On the virtual clock a test of
 * hours runs in seconds, so its dates are a moment apart; a scaled clock
 * runs N times the wall clock; a replay or an import runs on the time of
 * its recording.  The report says which, so the dates cannot mislead. */
static void
duration(FILE *out, const struct report_data *d)
{
	const struct store_test *t = &d->test;
	char clk[64], buf[256], how[128] = "";
	const char *b = t->backend != NULL ? t->backend : "";

	if (!(t->duration_s >= 0) || !isfinite(t->duration_s)) {
		kv(out, "Duration", "(not known)");
		return;
	}
	ini_get(&d->config_asis, "clock", "mode", clk, sizeof clk);
	if (strcmp(b, "replay") == 0 || strcmp(b, "import") == 0)
		snprintf(how, sizeof how, ", the time of the recording (re-driven in seconds)");
	else if (strcmp(clk, "virtual") == 0)
		snprintf(how, sizeof how, ", simulated on the virtual clock (the run took seconds)");
	else if (strncmp(clk, "scaled:", 7) == 0)
		snprintf(how, sizeof how, ", simulated at %.60s times the wall clock", clk + 7);
	snprintf(buf, sizeof buf, "%.2f h of test time (%.0f s)%s", t->duration_s / 3600.0,
		 t->duration_s, how);
	kv(out, "Duration", buf);
}

static void
identity(FILE *out, const struct report_data *d)
{
	const struct store_test *t = &d->test;
	char rig[128], temp[64], rock[64], loading[64], buf[256];
	int rock_disk = d->scene_from_disk;

	ini_get(&d->config_asis, "rig", "name", rig, sizeof rig);
	ini_get(&d->recipe_asis, "conditions", "temperature", temp, sizeof temp);
	ini_get(&d->recipe_asis, "proppant", "loading", loading, sizeof loading);
	/* the scene's own file, stored or (rock_disk) as it reads now */
	ini_get(&d->scene_asis, "rock", "ucs", rock, sizeof rock);
	fputs("<h3>Identity</h3>\n<table class=\"kv\">\n", out);
	kv(out, "Test", t->name);
	snprintf(buf, sizeof buf, "%lld (uuid %s)", (long long)t->id, t->uuid ? t->uuid : "");
	kv(out, "Id", buf);
	snprintf(buf, sizeof buf, "%s to %s", t->started_at ? t->started_at : "?",
		 t->finished_at ? t->finished_at : "(not finished)");
	kv(out, "Date (UTC)", buf);
	duration(out, d);
	snprintf(buf, sizeof buf, "%s%s%s", t->status ? t->status : "",
		 t->reason ? ": " : "", t->reason ? t->reason : "");
	kv(out, "Status", buf);
	kv(out, "Operator", t->operator_name);
	kv(out, "Software", t->software_version);
	snprintf(buf, sizeof buf, "%s (backend %s%s%s)", rig, t->backend ? t->backend : "?",
		 t->scene_path ? ", scene " : "", t->scene_path ? t->scene_path : "");
	kv(out, "Rig", buf);
	kv(out, "Sample", t->sample);
	snprintf(buf, sizeof buf, "%s%s%s", t->proppant ? t->proppant : "",
		 loading[0] ? ", loading " : "", loading);
	kv(out, "Proppant", buf);
	if (rock[0] != '\0')
		snprintf(buf, sizeof buf, "slabs of UCS %s (from %s%s)", rock, t->scene_path,
			 rock_disk ? " as the file reads now: not stored with this test" : "");
	else
		snprintf(buf, sizeof buf, "not recorded");
	kv(out, "Rock", buf);
	kv(out, "Fluid", t->fluid);
	kv(out, "Temperature", temp);
	fputs("</table>\n", out);
}

static void
procedure(FILE *out, const struct report_data *d)
{
	const char *keys[][3] = {
		{ "conditions", "ramp", "Ramp between stages" },
		{ "stages", "hold", "Hold at each stress (minimum)" },
		{ "conditions", "flow", "Flow rate" },
		{ "conditions", "back_pressure", "Back pressure" },
		{ "fines", "fraction", "Fines in the container" },
		{ "fines", "route", "Fines route" },
		{ "fines", "every_stage", "Fresh fines at each stage" },
		{ "stability", "window", "Stability window" },
		{ "stability", "threshold", "Stability threshold (dp drift)" },
		{ "stability", "timeout", "Stability timeout" },
		{ "stability", "measure", "Measurement window" },
	};
	char v[128];

	fputs("<h3>Procedure</h3>\n<table class=\"kv\">\n", out);
	for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++) {
		ini_get(&d->recipe_asis, keys[i][0], keys[i][1], v, sizeof v);
		if (v[0] != '\0')
			kv(out, keys[i][2], v);
	}
	fputs("</table>\n<table>\n<tr><th>stage</th><th>stress (MPa)</th>"
	      "<th>flow (mL/min)</th><th>fines (%)</th><th>ramp start (h)</th>"
	      "<th>at stress (h)</th><th>stable (h)</th><th>end (h)</th>"
	      "<th class=\"l\">status</th></tr>\n", out);
	for (size_t i = 0; i < d->n_stages; i++) {
		const struct store_stage *g = &d->stages[i];

		fprintf(out, "<tr><td>%d</td>", g->idx + 1);
		td_num(out, report_conv(g->stress_target, UNITS_PRESSURE, "MPa"), 1);
		td_num(out, report_conv(g->flow_target, UNITS_FLOW, "mL/min"), 0);
		td_num(out, g->fines_target * 100.0, 1);
		td_num(out, g->t_start / 3600.0, 2);
		td_num(out, g->t_at_stress / 3600.0, 2);
		td_num(out, g->t_stable / 3600.0, 2);
		td_num(out, g->t_end / 3600.0, 2);
		fputs("<td class=\"l\">", out);
		esc(out, g->status);
		fputs("</td></tr>\n", out);
	}
	fputs("</table>\n", out);
}

static void
results(FILE *out, const struct report_data *d)
{
	struct stage_row w;

	fputs("<h3>Results</h3>\n<table class=\"results\">\n<tr><th>stage</th>"
	      "<th>&sigma;<sub>c</sub> (MPa)</th><th>&sigma;<sub>c</sub> (psi)</th>"
	      "<th>T (&deg;C)</th><th>Q (mL/min)</th><th>&Delta;P (kPa)</th>"
	      "<th>&mu; (mPa&middot;s)</th><th>width (mm)</th><th>kw (mD&middot;ft)</th>"
	      "<th>kw (&micro;m&sup2;&middot;cm)</th><th>k (D)</th><th>u(kw) (%)</th>"
	      "<th>time at stress (h)</th><th class=\"l\">stable</th>"
	      "<th class=\"l\">flow regime</th><th class=\"l\">warnings</th></tr>\n", out);
	for (size_t i = 0; i < d->n_results; i++) {
		row_fill(&w, report_stage_of(d, d->results[i].stage_idx), &d->results[i]);
		fprintf(out, "<tr><td>%d</td>", w.idx + 1);
		td_num(out, w.stress_MPa, 2);
		td_num(out, w.stress_psi, 0);
		td_num(out, w.temp_C, 1);
		td_num(out, w.flow_mLmin, 1);
		td_num(out, w.dp_kPa, 3);
		if (isfinite(w.visc_mPas)) {
			fprintf(out, "<td>%.4f (", w.visc_mPas);
			esc(out, w.visc_source);
			fputs(")</td>", out);
		} else {
			fputs("<td>&ndash;</td>", out);
		}
		td_num(out, w.width_mm, 3);
		td_num(out, w.kw_mDft, 1);
		td_num(out, w.kw_um2cm, 2);
		td_num(out, w.k_D, 1);
		td_num(out, w.unc_pct, 1);
		td_num(out, w.tas_h, 2);
		fprintf(out, "<td class=\"l\">%s</td><td class=\"l\">%s</td><td class=\"l warn\">",
			w.stable ? "yes" : "<span class=\"warn\">no</span>",
			(w.flags & RESULT_NONDARCY) ? "<span class=\"warn\">non-Darcy "
			"(Forchheimer)</span>" : "Darcy");
		for (size_t k = 0; k < w.n_warn; k++) {
			fputs(k > 0 ? "; " : "", out);
			esc(out, w.warn[k]);
		}
		fputs("</td></tr>\n", out);
	}
	fputs("</table>\n", out);
	if (d->n_results == 0)
		fputs("<p class=\"warn\">No stage was reduced.</p>\n", out);
}

static void
events(FILE *out, const struct report_data *d)
{
	fputs("<h3>Events</h3>\n", out);
	if (d->n_events == 0) {
		fputs("<p>None recorded.</p>\n", out);
		return;
	}
	fputs("<table class=\"events\">\n<tr><th>t (h)</th><th class=\"l\">level</th>"
	      "<th class=\"l\">kind</th><th class=\"l\">message</th></tr>\n", out);
	for (size_t i = 0; i < d->n_events; i++) {
		const struct store_event *e = &d->events[i];
		const char *cls = strcmp(e->level, "alarm") == 0 ? "alarm" :
		    strcmp(e->level, "warn") == 0 ? "warn" : "";

		fputs("<tr>", out);
		td_num(out, e->t / 3600.0, 3);
		fprintf(out, "<td class=\"l %s\">", cls);
		esc(out, e->level);
		fputs("</td><td class=\"l\">", out);
		esc(out, e->kind);
		fputs("</td><td class=\"l\">", out);
		esc(out, e->msg);
		fputs("</td></tr>\n", out);
	}
	fputs("</table>\n", out);
}

static void
method(FILE *out, const struct report_data *d)
{
	const struct store_test *t = &d->test;
	const char *vs = d->n_results > 0 ? d->results[0].visc_source : "?";
	char visc[64];

	ini_get(&d->recipe_asis, "fluid", "viscosity", visc, sizeof visc);
	fputs("<h3>Method</h3>\n<p>Each stage is reduced over its measurement window "
	      "by Darcy's law (ISO 13503-5), with the means of the window:</p>\n"
	      "<p style=\"text-align:center\"><i>kw</i> = <i>&mu; Q L</i> / "
	      "(<i>W &Delta;P</i>), &nbsp; <i>k</i> = <i>kw</i> / <i>w<sub>f</sub></i></p>\n", out);
	fprintf(out, "<p>L = %.4g cm (port spacing along the flow), W = %.4g cm "
		"(extent across the flow), from the recipe; w<sub>f</sub> is the mean of "
		"the two LVDTs. Viscosity: ", t->cell_length * 100.0, t->cell_width * 100.0);
	if (strcmp(vs, "auto") == 0)
		fputs("<b>auto</b>, the brine's viscosity (water by Vogel times the brine "
		      "factor) at the window's mean temperature.", out);
	else {
		fputs("<b>from the recipe</b>, ", out);
		esc(out, visc);
		fputs(".", out);
	}
	fprintf(out, " Method %s. The uncertainty u(kw) is the relative standard "
		"uncertainty: the transducer accuracies of the rig configuration (&Delta;P, "
		"Q, T through &mu;(T), L, W) and the window's scatter, in quadrature; the "
		"error bars are &plusmn;1 u(kw). A stage with a mean &Delta;P below "
		"0.01 kPa, measured after the stability timeout, or above a Forchheimer "
		"number of 0.11 is flagged.</p>\n", REDUCE_METHOD);
}

/* ---- plots ---- */

/* p is written and freed.  A plot with no finite data to scale its axes
 * (svg_plot_write's FR_EINVAL) is a note; a write error is the page's. */
static int
plot_or_note(FILE *out, struct svg_plot *p, const char *what)
{
	int rc;

	fputs("<div class=\"plot-block\">\n", out);
	rc = svg_plot_write(p, out);
	if (rc == FR_EINVAL)
		fprintf(out, "<p class=\"note\">No data for the %s plot.</p>\n", what);
	fputs("</div>\n", out);
	svg_plot_free(p);
	return rc == FR_EINVAL ? 0 : rc;
}

/* The plots' units (report.h): one page is written at a time. */
static enum report_units plot_units = REPORT_UNITS_SI;

void
report_set_units(enum report_units u)
{
	plot_units = u == REPORT_UNITS_FIELD ? REPORT_UNITS_FIELD : REPORT_UNITS_SI;
}

int
report_units_parse(const char *s, enum report_units *out)
{
	if (s != NULL && strcmp(s, "si") == 0)
		*out = REPORT_UNITS_SI;
	else if (s != NULL && strcmp(s, "field") == 0)
		*out = REPORT_UNITS_FIELD;
	else
		return FR_EINVAL;
	return 0;
}

/* Conductivity (log) or width against closure stress, one series per test,
 * in SI or field units (plot_units). */
static int
plot_vs_stress(FILE *out, const struct report_data *d, size_t n, int width_plot)
{
	struct svg_plot *p = NULL;
	double x[64], y[64], e[64];
	char name[160];
	int field = plot_units == REPORT_UNITS_FIELD, rc;

	if ((rc = svg_plot_new(&p, 760, 440, width_plot ? "Pack width against closure stress" :
			       "Conductivity against closure stress")) != 0)
		return rc;
	svg_axis(p, SVG_X, field ? "closure stress (psi)" : "closure stress (MPa)", 0, 0, NAN);
	if (width_plot)
		svg_axis(p, SVG_Y, field ? "pack width (in)" : "pack width (mm)", 0, NAN, NAN);
	else if (field)
		svg_axis(p, SVG_Y, "conductivity kw (mD\xc2\xb7" "ft)", 1, NAN, NAN);
	else
		svg_axis(p, SVG_Y, "conductivity kw (\xc2\xb5m\xc2\xb2\xc2\xb7" "cm)", 1, NAN, NAN);
	for (size_t i = 0; i < n; i++) {
		size_t k = 0;

		for (size_t j = 0; j < d[i].n_results && k < 64; j++, k++) {
			struct stage_row w;

			row_fill(&w, NULL, &d[i].results[j]);
			x[k] = field ? w.stress_psi : w.stress_MPa;
			y[k] = width_plot ? (field ? w.width_mm / 25.4 : w.width_mm) :
			       field ? w.kw_mDft : w.kw_um2cm;
			e[k] = width_plot ? NAN : y[k] * w.unc_pct / 100.0;
		}
		legend_name(name, sizeof name, &d[i]);
		if ((rc = svg_series(p, name, SVG_MARKERS, (int)i, SVG_Y, x, y, e, k)) != 0) {
			svg_plot_free(p);
			return rc;
		}
	}
	return plot_or_note(out, p, width_plot ? "width" : "conductivity");
}

/* The time plot of a test of any length, in constant memory: the frames
 * are streamed once from a cursor into the plot's pixel columns (x in
 * [0, last frame], the axis's range or less, so a column is at most one
 * pixel wide), and each column keeps, per series, its lowest and highest
 * value with their times.  Drawn in time order, min and max give every
 * column the vertical extent the full line would cover there, so spikes,
 * steps and noise bands look exactly as with every frame drawn, at 2
 * points a column whatever the test's length (a mean per bucket would
 * flatten a spike into its neighbours). */
struct envelope {
	double t_lo, lo, t_hi, hi;   /* s, and the plotted value; n == 0: empty */
	int n;
};

static void
envelope_add(struct envelope *e, double t, double v)
{
	if (!isfinite(v))
		return;
	if (e->n == 0 || v < e->lo) {
		e->lo = v;
		e->t_lo = t;
	}
	if (e->n == 0 || v > e->hi) {
		e->hi = v;
		e->t_hi = t;
	}
	e->n++;
}

/* The points of columns [0, ncol) in time order into x (h) and y; returns
 * how many. */
static size_t
envelope_points(const struct envelope *e, size_t ncol, double *x, double *y)
{
	size_t m = 0;

	for (size_t k = 0; k < ncol; k++) {
		if (e[k].n == 0)
			continue;
		int hi_first = e[k].t_hi < e[k].t_lo;

		x[m] = (hi_first ? e[k].t_hi : e[k].t_lo) / 3600.0;
		y[m++] = hi_first ? e[k].hi : e[k].lo;
		if (e[k].t_hi != e[k].t_lo) {
			x[m] = (hi_first ? e[k].t_lo : e[k].t_hi) / 3600.0;
			y[m++] = hi_first ? e[k].lo : e[k].hi;
		}
	}
	return m;
}

static int
plot_time(FILE *out, const struct report_data *d, char *err, size_t errlen)
{
	struct svg_plot *p = NULL;
	struct store_cursor *cur = NULL;
	struct envelope *edp = NULL, *esg = NULL;
	double *x = NULL, *y = NULL, t_first = NAN, t_last = NAN, *x2, *y2;
	size_t ncol, mdp, msg;
	int64_t n = 0, k = 0;
	struct frame f;
	char lab[32];
	int rc;

	if ((rc = store_frames_span(d->st, d->test.id, &n, &t_first, &t_last)) != 0) {
		snprintf(err, errlen, "%s", store_errmsg(d->st));
		return rc;
	}
	if (n == 0) {
		fputs("<p class=\"note\">No raw samples stored for this test.</p>\n", out);
		return 0;
	}
	if ((rc = svg_plot_new(&p, 760, 360, "\xce\x94P and closure stress against time")) != 0)
		return rc;
	ncol = (size_t)svg_data_width(p, 1);
	edp = calloc(ncol, sizeof *edp);
	esg = calloc(ncol, sizeof *esg);
	x = malloc(4 * ncol * sizeof *x);
	y = malloc(4 * ncol * sizeof *y);
	if (edp == NULL || esg == NULL || x == NULL || y == NULL) {
		rc = FR_ENOMEM;
		goto out;
	}
	if ((rc = store_frames_open(d->st, d->test.id, -INFINITY, INFINITY,
				    1u << CH_DP | 1u << CH_STRESS, &cur)) != 0)
		goto db_err;
	while ((rc = store_frames_next(cur, &f, NULL)) == 1) {
		double c = t_last > 0 ? floor(f.t / t_last * (double)ncol) : 0;
		size_t col = c < 0 ? 0 : c >= (double)ncol ? ncol - 1 : (size_t)c;

		envelope_add(&edp[col], f.t, f.v[CH_DP] * 1e-3);
		envelope_add(&esg[col], f.t, f.v[CH_STRESS] * 1e-6);
		k++;
	}
	if (rc < 0)
		goto db_err;
	/* dp's points in the first half of x and y, stress's in the second */
	mdp = envelope_points(edp, ncol, x, y);
	x2 = x + 2 * ncol;
	y2 = y + 2 * ncol;
	msg = envelope_points(esg, ncol, x2, y2);
	svg_axis(p, SVG_X, "test time (h)", 0, 0, NAN);
	svg_axis(p, SVG_Y, "\xce\x94P (kPa)", 0, 0, NAN);
	svg_axis(p, SVG_Y2, "closure stress (MPa)", 0, 0, NAN);
	for (size_t i = 0; i < d->n_stages; i++) {
		const struct store_stage *g = &d->stages[i];
		double t1 = isfinite(g->t_end) ? g->t_end : t_last;

		snprintf(lab, sizeof lab, "S%d", g->idx + 1);
		/* shading only, allocates nothing: past the plot's 32 bands a
		 * stage is drawn unshaded (FR_ERANGE) */
		if (isfinite(g->t_start))
			(void)svg_band(p, g->t_start / 3600.0, t1 / 3600.0, lab);
	}
	if ((rc = svg_series(p, "\xce\x94P", SVG_LINE, 0, SVG_Y, x, y, NULL, mdp)) != 0 ||
	    (rc = svg_series(p, "closure stress", SVG_LINE, 1, SVG_Y2, x2, y2, NULL, msg)) != 0)
		goto out;
	fprintf(out, "<p class=\"note\">%lld frames, drawn as the lowest and highest "
		"value in each of the plot's %zu pixel columns (%zu and %zu points), so "
		"every spike and step shows; shaded: the stages (ramp start to end); left "
		"axis and blue: &Delta;P; right axis and red: closure stress.</p>\n",
		(long long)k, ncol, mdp, msg);
	rc = plot_or_note(out, p, "time");
	p = NULL;
	goto out;
db_err:
	snprintf(err, errlen, "%s", store_errmsg(d->st));
out:
	store_frames_close(cur);
	svg_plot_free(p);
	free(edp);
	free(esg);
	free(x);
	free(y);
	return rc;
}

/* ---- the virtual sample's model state (report_sim.c) ---- */

#define MODEL_TAG " (model, re-computed; not measured)"

static int
plot_embedment(FILE *out, const struct report_model *m)
{
	struct svg_plot *p = NULL;
	int rc;

	if ((rc = svg_plot_new(&p, 760, 360, "Embedment per face against closure stress"
			       MODEL_TAG)) != 0)
		return rc;
	svg_axis(p, SVG_X, "closure stress (MPa)", 0, 0, NAN);
	svg_axis(p, SVG_Y, "embedment per face (\xc2\xb5m)", 0, 0, NAN);
	if ((rc = svg_series(p, "embedment per face, continuum tier", SVG_MARKERS, 0, SVG_Y,
			     m->stress_MPa, m->embed_um, NULL, (size_t)m->n)) != 0) {
		svg_plot_free(p);
		return rc;
	}
	return plot_or_note(out, p, "embedment");
}

/* sigma(x) at the end of each stage, one line per stage: as many as a
 * plot holds (svg.c's 16 series), and the page says which are left out. */
static int
plot_profile(FILE *out, const struct report_model *m)
{
	struct svg_plot *p = NULL;
	double *x = malloc((size_t)m->cells * sizeof *x);
	char name[64];
	int rc, drawn = 0;

	if (x == NULL)
		return FR_ENOMEM;
	if ((rc = svg_plot_new(&p, 760, 380, "Retained fines along the pack "
			       "after each stage" MODEL_TAG)) != 0) {
		free(x);
		return rc;
	}
	for (int i = 0; i < m->cells; i++)
		x[i] = 1e3 * m->length * (i + 0.5) / m->cells;
	svg_axis(p, SVG_X, "distance from the inlet port (mm)", 0, 0, 1e3 * m->length);
	svg_axis(p, SVG_Y, "retained fines \xcf\x83 (kg/m\xc2\xb3 of pack)", 0, 0, NAN);
	for (int k = 0; k < m->n; k++, drawn++) {
		snprintf(name, sizeof name, "after stage %d (%.4g MPa)", k + 1, m->stress_MPa[k]);
		rc = svg_series(p, name, SVG_LINE, k, SVG_Y, x,
				m->profile + (size_t)k * (size_t)m->cells, NULL, (size_t)m->cells);
		if (rc == FR_ERANGE)
			break;
		if (rc != 0) {
			svg_plot_free(p);
			free(x);
			return rc;
		}
	}
	free(x);
	if ((rc = plot_or_note(out, p, "retained-fines profile")) != 0)
		return rc;
	if (drawn < m->n)
		fprintf(out, "<p class=\"note\">Profiles after stages %d to %d: not drawn "
			"(a plot holds %d lines).</p>\n", drawn + 1, m->n, drawn);
	return 0;
}

static int
model_state(FILE *out, const struct report_data *d, char *err, size_t errlen)
{
	struct report_model m;
	char why[FR_ERRLEN + 640];
	int rc = report_model_run(d, &m, why, sizeof why);

	if (rc == FR_ENOMEM) {
		snprintf(err, errlen, "report: test %lld: out of memory re-computing the "
			 "model state", (long long)d->test.id);
		return rc;
	}
	if (rc < 0) {
		fputs("<p class=\"note model-none\">Embedment and the retained-fines profile: "
		      "not plotted: ", out);
		esc(out, why);
		fputs(". The database holds the measured channels only, and neither is "
		      "a measured channel (they are the simulator's internal state); the "
		      "width plot shows the pack's compaction and embedment together.</p>\n", out);
		return 0;
	}
	fputs("<div class=\"model-state\">\n<h3>Model state of the virtual sample</h3>\n"
	      "<p class=\"note\"><b>Model state of the virtual sample (re-computed from "
	      "scene ", out);
	esc(out, m.scene);
	fprintf(out, " and this test's schedule, continuum tier; not measured).</b> "
		"The database holds the measured channels only; these are the "
		"simulator's internal state, computed again for the %d stage%s that "
		"ran%s: the recipe's stresses, minimum holds, flows, temperature and "
		"back pressure, without ramps or stability waits.", m.n,
		m.n == 1 ? "" : "s", m.truncated ? " (the first ones only)" : "");
	for (int k = 0; k < m.n; k++)
		if (m.injection_s[k] > 0) {
			fprintf(out, " A charged fines container enters as its fraction "
				"over V/Q (%.3g s at stage %d).", m.injection_s[k], k + 1);
			break;
		}
	/* A database from before the scene was stored with its test. */
	if (d->scene_from_disk)
		fputs(" The scene was read from its file as the file reads now: this "
		      "database holds no copy of the scene the test ran on.", out);
	fputs("</p>\n", out);
	rc = plot_embedment(out, &m);
	if (rc == 0 && m.profile != NULL)
		rc = plot_profile(out, &m);
	else if (rc == 0)
		fputs("<p class=\"note\">Retained-fines profile: no fines: nothing "
		      "retained.</p>\n", out);
	if (rc == 0)
		fputs("</div>\n", out);
	report_model_clear(&m);
	return rc;
}

/* ---- page ---- */

static int
test_section(FILE *out, const struct report_data *d, int first, char *err, size_t errlen)
{
	int rc;

	fprintf(out, "<section class=\"test%s\" id=\"test-%lld\">\n<h2>Test %lld: ",
		first ? " first" : "", (long long)d->test.id, (long long)d->test.id);
	esc(out, d->test.name);
	fputs("</h2>\n", out);
	identity(out, d);
	procedure(out, d);
	results(out, d);
	fputs("<h3>Plots</h3>\n", out);
	if ((rc = plot_vs_stress(out, d, 1, 0)) != 0 ||
	    (rc = plot_vs_stress(out, d, 1, 1)) != 0 ||
	    (rc = plot_time(out, d, err, errlen)) != 0)
		return rc;
	if (d->test.backend != NULL && strcmp(d->test.backend, "sim") == 0 &&
	    (rc = model_state(out, d, err, errlen)) != 0)
		return rc;
	events(out, d);
	method(out, d);
	fputs("<h3>Recipe (verbatim)</h3>\n<pre>", out);
	esc(out, d->test.recipe_text);
	fputs("</pre>\n</section>\n", out);
	return 0;
}

static int
page(const struct report_data *d, size_t n, FILE *out, char *err, size_t errlen)
{
	int rc;

	fputs("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
	      "<meta name=\"generator\" content=\"fracrig\">\n<title>", out);
	if (n == 1) {
		fprintf(out, "Conductivity report, test %lld: ", (long long)d[0].test.id);
		esc(out, d[0].test.name);
	} else {
		fprintf(out, "Conductivity report, %zu tests", n);
	}
	fprintf(out, "</title>\n<style>%s</style>\n</head>\n<body>\n", css);
	fputs("<h1>Fracture conductivity report</h1>\n<p class=\"note\">", out);
	for (size_t i = 0; i < n; i++) {
		fprintf(out, "%sTest %lld: ", i > 0 ? "<br>" : "", (long long)d[i].test.id);
		esc(out, d[i].test.name);
		fputs(" (", out);
		esc(out, d[i].test.status);
		fputs(")", out);
	}
	fputs("</p>\n", out);
	if (n > 1) {
		fputs("<section class=\"overlay\">\n<h2>Overlay</h2>\n", out);
		if ((rc = plot_vs_stress(out, d, n, 0)) != 0 ||
		    (rc = plot_vs_stress(out, d, n, 1)) != 0)
			return rc;
		fputs("</section>\n", out);
	}
	for (size_t i = 0; i < n; i++)
		if ((rc = test_section(out, &d[i], i == 0 && n == 1, err, errlen)) != 0)
			return rc;
	fputs("</body>\n</html>\n", out);
	return 0;
}

static int
write_html(const struct report_data *d, size_t n, FILE *out, char *err, size_t errlen)
{
	int rc;

	if (errlen > 0)
		err[0] = '\0';
	rc = page(d, n, out, err, errlen);
	if (rc == 0 && (ferror(out) || fflush(out) != 0))
		rc = FR_EIO;
	if (rc != 0 && (errlen == 0 || err[0] == '\0'))
		snprintf(err, errlen, "report: test %lld: %s the HTML report failed",
			 (long long)d[0].test.id, rc == FR_ENOMEM ? "out of memory: writing" :
			 "writing");
	return rc;
}

const struct report_fmt report_fmt_html = {
	.version = 1,
	.name = "html",
	.extension = "html",
	.content_type = "text/html; charset=utf-8",
	.needs = REPORT_NEEDS_SETUP,
	.many = true,
	.write = write_html,
};
