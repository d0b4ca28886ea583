/* svg.c -- small SVG x-y plots: scales, nice ticks, markers, lines, bands.
 *
 * Coordinates are written with one decimal (a tenth of a pixel is below
 * anything a screen or a 600 dpi printer shows) to keep a 1000-point line
 * short.  Styling is by presentation attributes, not by the page's CSS, so a
 * plot copied out of the report still looks the same. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "svg.h"
#include "err.h"

#define MAX_SERIES 16
#define MAX_BANDS  32
#define ML 74.0     /* px: left margin (tick labels and the y label) */
#define MR 20.0
#define MR2 74.0    /* with a right-hand axis */
#define MT 34.0
#define MB 50.0
#define LEG_ROW 16.0 /* px per legend row, below the plot */

static const char *const palette[] = {
	"#1f4e9c", "#c0392b", "#2e8b57", "#d68910", "#7d3c98", "#148f9e",
	"#5d6d7e", "#a04000",
};
#define N_COLORS (sizeof palette / sizeof palette[0])

struct series {
	char *name;
	enum svg_style style;
	int color;
	enum svg_axis_id ya;
	double *x, *y, *err;
	size_t n;
};

struct band {
	double x0, x1;
	char label[32];
};

struct axis {
	char label[96];
	int logscale;
	double lo, hi;          /* as given; NaN: from the data */
};

struct svg_plot {
	double w, h;
	char title[128];
	struct axis ax[SVG_NAXES];
	struct series s[MAX_SERIES];
	size_t ns;
	struct band b[MAX_BANDS];
	size_t nb;
};

/* A resolved axis: range, ticks and the pixel span it maps to. */
struct scale {
	double lo, hi, p0, p1;
	int logscale;
	double t[SVG_MAX_TICKS];
	size_t nt;
};

double
svg_nice_num(double x, int round)
{
	double e, f, nf;

	if (!isfinite(x) || x <= 0)
		return NAN;
	e = floor(log10(x));
	f = x / pow(10.0, e);
	if (round)
		nf = f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10;
	else
		nf = f <= 1 ? 1 : f <= 2 ? 2 : f <= 5 ? 5 : 10;
	return nf * pow(10.0, e);
}

static int
lin_ticks(double *lo, double *hi, int want, double t[SVG_MAX_TICKS], size_t *n)
{
	double d, g0, g1;
	size_t k;

	if (*hi == *lo) {
		double pad = *lo != 0 ? fabs(*lo) * 0.1 : 1.0;
		*lo -= pad;
		*hi += pad;
	}
	/* One rounding, of the step (Heckbert rounds the range first, which
	 * turns 3..27 MPa into steps of 10). */
	d = svg_nice_num((*hi - *lo) / (want > 2 ? want - 1 : 1), 1);
	g0 = floor(*lo / d) * d;
	g1 = ceil(*hi / d) * d;
	k = (size_t)llround((g1 - g0) / d) + 1;
	if (k > SVG_MAX_TICKS)
		return FR_EINVAL;
	for (size_t i = 0; i < k; i++) {
		t[i] = g0 + (double)i * d;
		if (fabs(t[i]) < d * 1e-9)
			t[i] = 0;      /* -0 and 1e-17 print as 0 */
	}
	*n = k;
	*lo = g0;
	*hi = g1;
	return 0;
}

static int
log_ticks(double *lo, double *hi, double t[SVG_MAX_TICKS], size_t *n)
{
	static const double m125[] = { 1, 2, 5 };
	int d0 = (int)floor(log10(*lo) + 1e-9), d1 = (int)ceil(log10(*hi) - 1e-9);
	int step;
	size_t k = 0;

	if (d1 <= d0)
		d1 = d0 + 1;
	if (d1 - d0 < 3) {
		for (int d = d0; d <= d1; d++)
			for (size_t i = 0; i < 3 && !(d == d1 && i > 0); i++)
				t[k++] = m125[i] * pow(10.0, d);
	} else {
		step = (d1 - d0) / (SVG_MAX_TICKS - 1) + 1;
		for (int d = d0; d <= d1; d += step)
			t[k++] = pow(10.0, d);
	}
	*n = k;
	*lo = pow(10.0, d0);
	*hi = pow(10.0, d1);
	return 0;
}

int
svg_ticks(double *lo, double *hi, int logscale, int want,
	  double t[SVG_MAX_TICKS], size_t *n)
{
	if (lo == NULL || hi == NULL || t == NULL || n == NULL ||
	    !isfinite(*lo) || !isfinite(*hi) || *hi < *lo)
		return FR_EINVAL;
	*n = 0;
	if (logscale)
		return *lo > 0 ? log_ticks(lo, hi, t, n) : FR_EINVAL;
	return lin_ticks(lo, hi, want, t, n);
}

void
svg_fmt_tick(char *buf, size_t len, double v)
{
	/* Fixed point with the fewest decimals that reads back as v (to 1e-9),
	 * for the range an axis label is read in; %g outside it. */
	if (v == 0 || (fabs(v) >= 1e-4 && fabs(v) < 1e7)) {
		for (int p = 0; p <= 8; p++) {
			snprintf(buf, len, "%.*f", p, v);
			if (fabs(strtod(buf, NULL) - v) <= 1e-9 * fabs(v))
				return;
		}
	}
	snprintf(buf, len, "%.6g", v);
}

void
svg_escape(FILE *out, const char *s)
{
	for (; s != NULL && *s != '\0'; s++) {
		switch (*s) {
		case '&':  fputs("&amp;", out); break;
		case '<':  fputs("&lt;", out); break;
		case '>':  fputs("&gt;", out); break;
		case '"':  fputs("&quot;", out); break;
		case '\'': fputs("&#39;", out); break;
		default:   fputc(*s, out);
		}
	}
}

int
svg_plot_new(struct svg_plot **out, double width_px, double height_px,
	     const char *title)
{
	struct svg_plot *p;

	if (out == NULL || !(width_px > ML + MR2 + 10) || !(height_px > MT + MB + 10))
		return FR_EINVAL;
	if ((p = calloc(1, sizeof *p)) == NULL)
		return FR_ENOMEM;
	p->w = width_px;
	p->h = height_px;
	snprintf(p->title, sizeof p->title, "%s", title != NULL ? title : "");
	for (int a = 0; a < SVG_NAXES; a++)
		p->ax[a].lo = p->ax[a].hi = NAN;
	*out = p;
	return 0;
}

double
svg_data_width(const struct svg_plot *p, int right_axis)
{
	return p != NULL ? p->w - ML - (right_axis ? MR2 : MR) : NAN;
}

void
svg_plot_free(struct svg_plot *p)
{
	if (p == NULL)
		return;
	for (size_t i = 0; i < p->ns; i++) {
		free(p->s[i].name);
		free(p->s[i].x);
		free(p->s[i].y);
		free(p->s[i].err);
	}
	free(p);
}

int
svg_axis(struct svg_plot *p, enum svg_axis_id a, const char *label,
	 int logscale, double lo, double hi)
{
	if (p == NULL || (unsigned)a >= SVG_NAXES)
		return FR_EINVAL;
	snprintf(p->ax[a].label, sizeof p->ax[a].label, "%s", label != NULL ? label : "");
	p->ax[a].logscale = logscale;
	p->ax[a].lo = lo;
	p->ax[a].hi = hi;
	return 0;
}

static double *
dup_arr(const double *v, size_t n)
{
	double *d = malloc(n > 0 ? n * sizeof *d : 1);

	if (d != NULL && n > 0)
		memcpy(d, v, n * sizeof *d);
	return d;
}

int
svg_series(struct svg_plot *p, const char *name, enum svg_style style,
	   int color, enum svg_axis_id ya, const double *x, const double *y,
	   const double *err, size_t n)
{
	struct series *s;

	if (p == NULL || (ya != SVG_Y && ya != SVG_Y2) || (n > 0 && (x == NULL || y == NULL)))
		return FR_EINVAL;
	if (p->ns >= MAX_SERIES)
		return FR_ERANGE;
	s = &p->s[p->ns];
	memset(s, 0, sizeof *s);
	s->name = strdup(name != NULL ? name : "");
	s->x = dup_arr(x, n);
	s->y = dup_arr(y, n);
	s->err = err != NULL ? dup_arr(err, n) : NULL;
	if (s->name == NULL || s->x == NULL || s->y == NULL || (err != NULL && s->err == NULL)) {
		free(s->name);
		free(s->x);
		free(s->y);
		free(s->err);
		return FR_ENOMEM;
	}
	s->style = style;
	s->color = color < 0 ? 0 : color;
	s->ya = ya;
	s->n = n;
	p->ns++;
	return 0;
}

int
svg_band(struct svg_plot *p, double x0, double x1, const char *label)
{
	if (p == NULL || !isfinite(x0) || !isfinite(x1) || x1 < x0)
		return FR_EINVAL;
	if (p->nb >= MAX_BANDS)
		return FR_ERANGE;
	p->b[p->nb].x0 = x0;
	p->b[p->nb].x1 = x1;
	snprintf(p->b[p->nb].label, sizeof p->b[p->nb].label, "%s", label != NULL ? label : "");
	p->nb++;
	return 0;
}

/* ---- layout ---- */

static int
usable(double v, int logscale)
{
	return isfinite(v) && (!logscale || v > 0);
}

static void
widen(double *lo, double *hi, double v, int logscale)
{
	if (!usable(v, logscale))
		return;
	if (!(v >= *lo))
		*lo = v;
	if (!(v <= *hi))
		*hi = v;
}

/* The data range of axis a over every series (error bars included). */
static void
data_range(const struct svg_plot *p, enum svg_axis_id a, double *lo, double *hi)
{
	int lg = p->ax[a].logscale;

	*lo = *hi = NAN;
	for (size_t i = 0; i < p->ns; i++) {
		const struct series *s = &p->s[i];

		if (a != SVG_X && s->ya != a)
			continue;
		for (size_t k = 0; k < s->n; k++) {
			double e = s->err != NULL && isfinite(s->err[k]) ? s->err[k] : 0;

			if (a == SVG_X) {
				widen(lo, hi, s->x[k], lg);
			} else if (usable(s->y[k], lg) && usable(s->x[k], p->ax[SVG_X].logscale)) {
				widen(lo, hi, s->y[k] + e, lg);
				widen(lo, hi, lg && s->y[k] - e <= 0 ? s->y[k] : s->y[k] - e, lg);
			}
		}
	}
	for (size_t i = 0; a == SVG_X && i < p->nb; i++) {
		widen(lo, hi, p->b[i].x0, lg);
		widen(lo, hi, p->b[i].x1, lg);
	}
}

static int
resolve(const struct svg_plot *p, enum svg_axis_id a, double p0, double p1,
	struct scale *sc)
{
	double lo, hi;

	data_range(p, a, &lo, &hi);
	if (isfinite(p->ax[a].lo))
		lo = p->ax[a].lo;
	if (isfinite(p->ax[a].hi))
		hi = p->ax[a].hi;
	sc->logscale = p->ax[a].logscale;
	sc->p0 = p0;
	sc->p1 = p1;
	if (svg_ticks(&lo, &hi, sc->logscale, 6, sc->t, &sc->nt) != 0)
		return FR_EINVAL;
	sc->lo = lo;
	sc->hi = hi;
	return 0;
}

static double
map(const struct scale *sc, double v)
{
	double f = sc->logscale ? (log10(v) - log10(sc->lo)) / (log10(sc->hi) - log10(sc->lo))
	    : (v - sc->lo) / (sc->hi - sc->lo);

	return sc->p0 + f * (sc->p1 - sc->p0);
}

static int
uses_y2(const struct svg_plot *p)
{
	for (size_t i = 0; i < p->ns; i++)
		if (p->s[i].ya == SVG_Y2)
			return 1;
	return 0;
}

/* ---- drawing ---- */

static void
draw_axis(const struct svg_plot *p, enum svg_axis_id a, const struct scale *sc,
	  const struct scale *xs, const struct scale *ys, FILE *out)
{
	char lab[32];

	for (size_t i = 0; i < sc->nt; i++) {
		double v = map(sc, sc->t[i]);

		svg_fmt_tick(lab, sizeof lab, sc->t[i]);
		if (a == SVG_X) {
			fprintf(out, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" "
				"stroke=\"#e3e3e3\"/>", v, ys->p0, v, ys->p1);
			fprintf(out, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">%s</text>\n",
				v, ys->p0 + 16, lab);
		} else if (a == SVG_Y) {
			fprintf(out, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" "
				"stroke=\"#e3e3e3\"/>", xs->p0, v, xs->p1, v);
			fprintf(out, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"end\">%s</text>\n",
				xs->p0 - 6, v + 4, lab);
		} else {
			fprintf(out, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"start\">%s</text>\n",
				xs->p1 + 6, v + 4, lab);
		}
	}
	fputs("<text class=\"axis-label\" ", out);
	if (a == SVG_X)
		fprintf(out, "x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">",
			(xs->p0 + xs->p1) / 2, ys->p0 + 38);
	else
		fprintf(out, "text-anchor=\"middle\" transform=\"translate(%.1f %.1f) rotate(-90)\">",
			a == SVG_Y ? 16.0 : p->w - 12, (ys->p0 + ys->p1) / 2);
	svg_escape(out, p->ax[a].label);
	fputs("</text>\n", out);
}

static void
draw_series(const struct series *s, const struct scale *xs, const struct scale *ys, FILE *out)
{
	const char *c = palette[(size_t)s->color % N_COLORS];
	size_t n = 0;

	for (size_t k = 0; k < s->n; k++)
		n += usable(s->x[k], xs->logscale) && usable(s->y[k], ys->logscale);
	fputs("<g class=\"series\" data-name=\"", out);
	svg_escape(out, s->name);
	fprintf(out, "\" data-n=\"%zu\">\n", n);
	if (s->style == SVG_LINE)
		fprintf(out, "<polyline class=\"line\" fill=\"none\" stroke=\"%s\" "
			"stroke-width=\"1.5\" points=\"", c);
	else if (n > 1) {
		/* a faint line through the markers, to follow a series by eye */
		fprintf(out, "<polyline class=\"link\" fill=\"none\" stroke=\"%s\" "
			"stroke-width=\"1\" opacity=\"0.45\" points=\"", c);
		for (size_t k = 0; k < s->n; k++)
			if (usable(s->x[k], xs->logscale) && usable(s->y[k], ys->logscale))
				fprintf(out, "%.1f,%.1f ", map(xs, s->x[k]), map(ys, s->y[k]));
		fputs("\"/>\n", out);
	}
	for (size_t k = 0; k < s->n; k++) {
		double x, y;

		if (!usable(s->x[k], xs->logscale) || !usable(s->y[k], ys->logscale))
			continue;
		x = map(xs, s->x[k]);
		y = map(ys, s->y[k]);
		if (s->style == SVG_LINE) {
			fprintf(out, "%.1f,%.1f ", x, y);
			continue;
		}
		if (s->err != NULL && isfinite(s->err[k]) && s->err[k] > 0) {
			double lo = s->y[k] - s->err[k], hi = s->y[k] + s->err[k];
			double y0 = map(ys, usable(lo, ys->logscale) ? lo : s->y[k]);
			double y1 = map(ys, hi);

			fprintf(out, "<path class=\"err\" stroke=\"%s\" d=\"M%.1f %.1fV%.1f"
				"M%.1f %.1fh8M%.1f %.1fh8\"/>", c, x, y0, y1, x - 4, y0, x - 4, y1);
		}
		/* odd colors hollow, so that equal points of two series both show */
		fprintf(out, "<circle class=\"pt\" cx=\"%.1f\" cy=\"%.1f\" r=\"%s\" "
			"stroke=\"%s\" stroke-width=\"1.5\" fill=\"%s\"/>\n", x, y,
			s->color % 2 ? "4.5" : "3.5", c, s->color % 2 ? "none" : c);
	}
	if (s->style == SVG_LINE)
		fputs("\"/>\n", out);
	fputs("</g>\n", out);
}

/* Below the plot, one row per series: names are test names, too long to
 * sit inside the axes without hiding points. */
static void
draw_legend(const struct svg_plot *p, const struct scale *xs, FILE *out)
{
	double y = p->h + 2;

	if (p->ns < 2)
		return;
	fputs("<g class=\"legend\">", out);
	for (size_t i = 0; i < p->ns; i++, y += LEG_ROW) {
		const char *c = palette[(size_t)p->s[i].color % N_COLORS];

		if (p->s[i].style == SVG_LINE)
			fprintf(out, "<rect x=\"%.1f\" y=\"%.1f\" width=\"14\" height=\"3\" "
				"fill=\"%s\"/>", xs->p0, y - 4, c);
		else
			fprintf(out, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"3.5\" %s=\"%s\" "
				"fill=\"%s\"/>", xs->p0 + 7, y - 4, "stroke", c,
				p->s[i].color % 2 ? "white" : c);
		fprintf(out, "<text x=\"%.1f\" y=\"%.1f\">", xs->p0 + 20, y);
		svg_escape(out, p->s[i].name);
		fputs("</text>\n", out);
	}
	fputs("</g>\n", out);
}

static void
draw_bands(const struct svg_plot *p, const struct scale *xs, const struct scale *ys, FILE *out)
{
	for (size_t i = 0; i < p->nb; i++) {
		double x0 = map(xs, p->b[i].x0), x1 = map(xs, p->b[i].x1);

		fprintf(out, "<rect class=\"band\" x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" "
			"height=\"%.1f\" fill=\"%s\" opacity=\"0.5\"/>", x0, ys->p1,
			x1 - x0, ys->p0 - ys->p1, i % 2 ? "#f2f2f2" : "#e4ecf7");
		fprintf(out, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\" "
			"font-size=\"10\">", (x0 + x1) / 2, ys->p1 + 11);
		svg_escape(out, p->b[i].label);
		fputs("</text>\n", out);
	}
}

int
svg_plot_write(const struct svg_plot *p, FILE *out)
{
	struct scale xs, ys, y2;
	double h;
	int two;

	if (p == NULL || out == NULL)
		return FR_EINVAL;
	two = uses_y2(p);
	if (resolve(p, SVG_X, ML, p->w - (two ? MR2 : MR), &xs) != 0 ||
	    resolve(p, SVG_Y, p->h - MB, MT, &ys) != 0 ||
	    (two && resolve(p, SVG_Y2, p->h - MB, MT, &y2) != 0))
		return FR_EINVAL;
	h = p->h + (p->ns >= 2 ? LEG_ROW * (double)p->ns + 4 : 0);
	fprintf(out, "<svg class=\"plot\" xmlns=\"http://www.w3.org/2000/svg\" "
		"viewBox=\"0 0 %.0f %.0f\" width=\"%.0f\" height=\"%.0f\" "
		"font-family=\"sans-serif\" font-size=\"12\" role=\"img\" aria-label=\"",
		p->w, h, p->w, h);
	svg_escape(out, p->title);
	fputs("\">\n", out);
	fprintf(out, "<text x=\"%.1f\" y=\"18\" text-anchor=\"middle\" font-weight=\"bold\">",
		p->w / 2);
	svg_escape(out, p->title);
	fputs("</text>\n", out);
	draw_bands(p, &xs, &ys, out);
	draw_axis(p, SVG_X, &xs, &xs, &ys, out);
	draw_axis(p, SVG_Y, &ys, &xs, &ys, out);
	if (two)
		draw_axis(p, SVG_Y2, &y2, &xs, &y2, out);
	fprintf(out, "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" "
		"fill=\"none\" stroke=\"#444\"/>\n", xs.p0, ys.p1, xs.p1 - xs.p0, ys.p0 - ys.p1);
	for (size_t i = 0; i < p->ns; i++)
		draw_series(&p->s[i], &xs, p->s[i].ya == SVG_Y2 ? &y2 : &ys, out);
	draw_legend(p, &xs, out);
	fputs("</svg>\n", out);
	return ferror(out) ? FR_EIO : 0;
}
