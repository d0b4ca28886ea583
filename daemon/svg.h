/* svg.h -- small SVG x-y plots for the HTML report: linear and log axes with
 * "nice number" ticks (Heckbert, Graphics Gems I, 1990), units on the axes,
 * marker series with error bars, line series, shaded x bands and an
 * optional right-hand y axis.
 *
 * Why not cairo or PLplot: both draw through a backend into a file or
 * surface, not into an HTML page; their SVG is a page of paths with no
 * element per data point, so a test cannot count points, and both pull in
 * a font stack for text a browser already renders.  What is needed here is
 * ~400 lines: scales, ticks and escaping.
 *
 * Output: one <svg> element with viewBox and class="plot"; each series is
 *   <g class="series" data-name="..." data-n="N">, and each marker point a
 *   <circle class="pt"> (joined by a faint <polyline class="link">); each
 *   line series one <polyline class="line"> with N points.  Text is XML-escaped.  Non-finite values are skipped (a log axis
 *   skips values <= 0 too), never drawn at 0.
 *
 * Ownership: svg_plot_new allocates, svg_plot_free frees (accepts NULL).
 * Series data is copied. */
#ifndef FR_SVG_H
#define FR_SVG_H

#include <stddef.h>
#include <stdio.h>

#define SVG_MAX_TICKS 24

enum svg_axis_id { SVG_X = 0, SVG_Y, SVG_Y2, SVG_NAXES };
enum svg_style { SVG_MARKERS, SVG_LINE };

/* Ticks of [lo, hi]: linear (step (hi-lo)/(want-1) rounded to a "nice" 1, 2
 * or 5 x 10^k, range widened to whole steps) or log (one tick per decade, or at
 * 1, 2, 5 x 10^k when fewer than three decades).  Fills t[0..*n), returns 0,
 * or FR_EINVAL for a non-finite or empty range, a log range with lo <= 0, or
 * more than SVG_MAX_TICKS ticks.  *lo and *hi are widened to the outer ticks
 * (linear) or to whole decades (log). */
int    svg_ticks(double *lo, double *hi, int logscale, int want,
		 double t[SVG_MAX_TICKS], size_t *n);
double svg_nice_num(double x, int round);   /* 1, 2, 5 or 10 x 10^k */
/* A tick label: fixed point with the fewest decimals that show v exactly
 * ("1000", "0.15", "3.65"); %g below 1e-4 or from 1e7 up. */
void   svg_fmt_tick(char *buf, size_t len, double v);

struct svg_plot;

int  svg_plot_new(struct svg_plot **out, double width_px, double height_px,
		  const char *title);
void svg_plot_free(struct svg_plot *p);
/* The width in px (viewBox units) of the data area, with or without a
 * right-hand axis: the number of pixel columns a line series can use, for a
 * caller that reduces a long series to what can be seen. */
double svg_data_width(const struct svg_plot *p, int right_axis);
/* Axis label (with its unit, e.g. "closure stress (MPa)") and scale; a NaN
 * lo or hi is taken from the data.  SVG_Y2 appears only if a series uses it. */
int  svg_axis(struct svg_plot *p, enum svg_axis_id a, const char *label,
	      int logscale, double lo, double hi);
/* A series on y axis `ya` (SVG_Y or SVG_Y2).  err (may be NULL) is a
 * symmetric error bar half-length in y units; color is an index into a fixed
 * palette (the same index, the same color in every plot). */
int  svg_series(struct svg_plot *p, const char *name, enum svg_style style,
		int color, enum svg_axis_id ya, const double *x, const double *y,
		const double *err, size_t n);
/* A shaded band over x in [x0, x1] with a short label at its top. */
int  svg_band(struct svg_plot *p, double x0, double x1, const char *label);
/* Writes the <svg> element.  Returns 0, FR_EINVAL if no axis range can be
 * made (no finite data and no explicit range), FR_EIO on a write error. */
int  svg_plot_write(const struct svg_plot *p, FILE *out);

/* XML-escape s (& < > " ') to out. */
void svg_escape(FILE *out, const char *s);

#endif
