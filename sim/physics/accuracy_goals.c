/* accuracy_goals.c -- the accuracy bench's table as printed, the observed
 * order of a ladder, and the three goals the bench must show, each judged
 * on the rows (accuracy.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "accuracy.h"
#include "err.h"

static const char *
pct(double v, char *buf, size_t n)
{
	if (isfinite(v))
		snprintf(buf, n, "%.3g", v);
	else
		snprintf(buf, n, "-");
	return buf;
}

double
acc_row_worst(const struct acc_row *r)
{
	double w = 0;

	for (int q = 0; q < ACC_NQ; q++)
		if (isfinite(r->err[q]))
			w = fmax(w, r->err[q]);
	return w;
}

void
acc_print(FILE *out, const struct acc_row *rows, size_t n)
{
	char b[3][32];
	const char *last = "";

	for (size_t i = 0; i < n; i++) {
		const struct acc_row *r = &rows[i];

		if (strcmp(r->scene, last) != 0) {
			fprintf(out, "\n%s: errors against the %s, %s\n", r->scene,
				r->ref_kind == ACC_REF_SELF ? "reference answer"
				: r->ref_kind == ACC_REF_EXACT ? "exact answer"
				: r->ref_kind == ACC_REF_PARTIAL ? "reference that differs in "
				"the ladder's knob only (that knob's share of the error)"
				: "converged reference answer", r->ref);
			fprintf(out, "  %-9s %-9s %-28s %5s %10s %10s %9s %11s %11s %11s\n",
				"tier", "knob", "settings", "runs", "CPU ms", "q3/q1", "peak MB",
				"err kw %", "err front %", "err embed %");
			last = r->scene;
		}
		if (!r->ok) {
			fprintf(out, "  %-9s %-9s %-28s  %s\n", r->tier, r->knob, r->set, r->status);
			continue;
		}
		fprintf(out, "  %-9s %-9s %-28s %5d %10.4g %10.3g %9.1f %10s%s %10s%s %10s%s%s\n",
			r->tier, r->knob, r->set, r->repeats, 1e3 * r->cpu_s,
			r->cpu_q1_s > 0 ? r->cpu_q3_s / r->cpu_q1_s : NAN, r->rss_kb / 1024.0,
			pct(r->err[0], b[0], 32), r->pareto[0] ? "*" : " ",
			pct(r->err[1], b[1], 32), r->pareto[1] ? "*" : " ",
			pct(r->err[2], b[2], 32), r->pareto[2] ? "*" : " ",
			r->ref_kind == ACC_REF_SELF ? "  (the reference)" : "");
	}
	fprintf(out, "\nCPU ms: the median of one run over every run timed (runs); q3/q1: the "
		"ratio of its quartiles (the timing's spread)\n* on the Pareto front of its "
		"scene for that quantity (no other rung is both faster and closer)\n");
}

int
acc_order_fit(const double *h, const double *e, int n, double *order, double *r2)
{
	double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
	int np = 0;

	*order = NAN;
	*r2 = NAN;
	for (int i = 0; i < n; i++) {
		if (!(h[i] > 0) || !(e[i] > 0) || !isfinite(h[i]) || !isfinite(e[i]))
			continue;
		double x = log(h[i]), y = log(e[i]);

		sx += x, sy += y, sxx += x * x, sxy += x * y, syy += y * y, np++;
	}
	if (np < 2)
		return np;
	double vx = np * sxx - sx * sx, vy = np * syy - sy * sy, cxy = np * sxy - sx * sy;

	if (!(vx > 0))
		return np;
	*order = cxy / vx;
	/* the share of the log error's variance the line explains; a flat
	 * ladder (no variance) is explained exactly by a slope of 0 */
	*r2 = vy > 0 ? cxy * cxy / (vx * vy) : 1.0;
	return np;
}

/* ---- the goals ---- */

static void
goal1(FILE *out, const struct acc_row *rows, size_t n, const char **sc, size_t ns, bool *pass)
{
	bool g = ns > 0;

	fprintf(out, "\ngoal 1: the continuum tier within 1 %% of the reference (every quantity) "
		"in under 10 ms CPU per stage\n");
	for (size_t k = 0; k < ns; k++) {
		const struct acc_row *best = NULL;

		for (size_t i = 0; i < n; i++) {
			const struct acc_row *r = &rows[i];

			if (strcmp(r->scene, sc[k]) != 0 || strcmp(r->tier, "continuum") != 0
			    || !r->ok || r->ref_kind == ACC_REF_SELF || !(acc_row_worst(r) < 1.0))
				continue;
			if (best == NULL || r->ms_stage < best->ms_stage)
				best = r;
		}
		if (best == NULL) {
			fprintf(out, "  %-18s no continuum rung within 1 %%: MISS\n", sc[k]);
			g = false;
			continue;
		}
		fprintf(out, "  %-18s %s: worst error %.3g %% in %.3g ms per stage: %s\n", sc[k],
			best->set, acc_row_worst(best), best->ms_stage,
			best->ms_stage < 10 ? "PASS" : "MISS");
		g = g && best->ms_stage < 10;
	}
	fprintf(out, "  goal 1: %s\n", g ? "PASS" : "MISS");
	*pass = g;
}

static void
goal2(FILE *out, const struct acc_row *rows, size_t n, const char **sc, size_t ns, bool *pass)
{
	struct acc_table t = { "this run", (struct acc_row *)rows, n };
	bool g = ns > 0;

	fprintf(out, "\ngoal 2: auto at 2 %% tolerance within 2 %% of the reference at no more "
		"than 1/10 of the reference run's cost (median CPU time of one run); the "
		"choice made from the other scenes' rows (leave one out), judged on this one\n");
	for (size_t k = 0; k < ns; k++) {
		struct acc_choice ch;
		char err[FR_ERRLEN];
		const struct acc_row *got = NULL, *ref = NULL;
		double ratio, lo, hi;
		bool ok;

		if (acc_choose(&t, 2.0, ACC_ALL, sc[k], &ch, err, sizeof(err)) < 0) {
			fprintf(out, "  %-18s %s: MISS\n", sc[k], err);
			g = false;
			continue;
		}
		for (size_t i = 0; i < n; i++) {
			const struct acc_row *r = &rows[i];

			if (strcmp(r->scene, sc[k]) != 0 || !r->ok)
				continue;
			if (r->ref_kind == ACC_REF_SELF)
				ref = r;
			else if (strcmp(r->tier, ch.tier) == 0 && strcmp(r->set, ch.set) == 0)
				got = r;
		}
		if (got == NULL || ref == NULL) {
			fprintf(out, "  %-18s chose %s %s, which did not run here: MISS\n", sc[k],
				ch.tier, ch.set);
			g = false;
			continue;
		}
		ratio = got->cpu_s / ref->cpu_s;
		/* the ratio's range from the quartiles: the fast end of one over
		 * the slow end of the other, and the other way round */
		lo = ref->cpu_q3_s > 0 ? got->cpu_q1_s / ref->cpu_q3_s : NAN;
		hi = ref->cpu_q1_s > 0 ? got->cpu_q3_s / ref->cpu_q1_s : NAN;
		ok = acc_row_worst(got) <= 2.0 && ratio <= 0.1;
		fprintf(out, "  %-18s chose %s %s (estimate %.3g %%): error %.3g %%, cost %.3g ms "
			"= %.3g of the reference %s %s (%.3g ms; %d and %d runs; from the "
			"quartiles %.3g..%.3g): %s\n", sc[k], ch.tier, ch.set,
			fmax(fmax(ch.est[0], ch.est[1]), ch.est[2]), acc_row_worst(got),
			1e3 * got->cpu_s, ratio, ref->tier, ref->set, 1e3 * ref->cpu_s,
			got->repeats, ref->repeats, lo, hi, ok ? "PASS" : "MISS");
		g = g && ok;
	}
	fprintf(out, "  goal 2: %s\n", g ? "PASS" : "MISS");
	*pass = g;
}

/* h, the resolution's length, of a rung: the knob itself for a grid or a
 * step, its inverse for a count (an RVE's side, parcels) */
static double
rung_h(const struct acc_row *r)
{
	bool inv = strcmp(r->knob, "grid") != 0 && strcmp(r->knob, "step") != 0;

	return inv ? 1.0 / r->value : r->value;
}

/* One cfd-dem ladder (the rows of scene and knob, coarse to fine in the
 * ladder's order; the rows of one value are its packs, one per seed):
 * per value the RMS error over the packs, their least and largest; the
 * RMS monotone and the fit.  *judged: whether the ladder counts for the
 * goal (some quantity measured); returns whether it is monotone where
 * judged. */
static bool
ladder3(FILE *out, const struct acc_row *rows, size_t n, const struct acc_row *first,
	bool *judged)
{
	double val[16], h[16], e[16], lo[16], hi[16];
	int cnt[16], m = 0;
	bool all = true, bad = false;

	/* the values, in the ladder's order */
	for (size_t j = 0; j < n; j++) {
		const struct acc_row *r = &rows[j];
		int k;

		if (strcmp(r->tier, "cfd-dem") != 0 || r->ref_kind == ACC_REF_SELF
		    || strcmp(r->scene, first->scene) != 0 || strcmp(r->knob, first->knob) != 0)
			continue;
		for (k = 0; k < m && val[k] != r->value; k++)
			;
		if (k == m && m < 16)
			val[m++] = r->value;
	}
	fprintf(out, "  %s, %s ladder against %s:\n", first->scene, first->knob, first->ref);
	for (int q = 0; q < ACC_NQ; q++) {
		bool mono = true, have = true;
		int packs = 0;

		for (int k = 0; k < m; k++) {
			double s2 = 0;

			cnt[k] = 0;
			lo[k] = INFINITY;
			hi[k] = 0;
			for (size_t j = 0; j < n; j++) {
				const struct acc_row *r = &rows[j];

				if (strcmp(r->tier, "cfd-dem") != 0 || r->ref_kind == ACC_REF_SELF
				    || strcmp(r->scene, first->scene) != 0
				    || strcmp(r->knob, first->knob) != 0 || r->value != val[k])
					continue;
				h[k] = rung_h(r);
				if (!r->ok || !isfinite(r->err[q])) {
					have = false;
					bad = bad || !r->ok;
					continue;
				}
				s2 += r->err[q] * r->err[q];
				lo[k] = fmin(lo[k], r->err[q]);
				hi[k] = fmax(hi[k], r->err[q]);
				cnt[k]++;
			}
			e[k] = cnt[k] > 0 ? sqrt(s2 / cnt[k]) : NAN;
			packs = packs > cnt[k] ? packs : cnt[k];
		}
		if (!have || m < 2) {
			fprintf(out, "    %-12s not measured on every rung%s\n", acc_q_name(q),
				bad ? " (refused: see the table)" : "");
			continue;
		}
		/* the embedment does not depend on a grid or a parcel (the pack is
		 * the same): not judged there */
		bool count = q != ACC_EMBED || strcmp(first->knob, "rve") == 0;

		fprintf(out, "    %-12s", acc_q_name(q));
		for (int k = 0; k < m; k++) {
			if (cnt[k] > 1)
				fprintf(out, " %g: %.3g %% (%.3g..%.3g, %d %s)", val[k], e[k], lo[k],
					hi[k], cnt[k], strcmp(first->knob, "rve") == 0 ? "packs"
					: "streams");
			else
				fprintf(out, " %g: %.3g %%", val[k], e[k]);
			/* non-increasing (two rungs may make the same grid: cells are
			 * whole), and falling overall */
			if (k > 0 && !(e[k] <= e[k - 1]))
				mono = false;
		}
		/* every rung exactly the reference's (the embedment of one pack):
		 * nothing to converge, and nothing against it */
		bool zero = true;

		for (int k = 0; k < m; k++)
			zero = zero && e[k] == 0;
		if (!(e[m - 1] < e[0]) && !zero)
			mono = false;
		double p, r2;
		/* the fit skips a rung of error 0 (no logarithm): say how many it used */
		int used = acc_order_fit(h, e, m, &p, &r2);

		if (used >= 2 && isfinite(p))
			fprintf(out, "; observed order %.2f (R2 %.2f over %d of %d rungs)", p, r2, used,
				m);
		fprintf(out, ": %s%s%s\n", zero ? "0 on every rung" : mono ? "monotone"
			: "not monotone", packs > 1 ? ", RMS over the seeds" : "",
			count ? "" : " (not judged)");
		if (count) {
			*judged = true;
			all = all && mono;
		}
	}
	return all;
}

static void
goal3(FILE *out, const struct acc_row *rows, size_t n, bool grains, bool *pass)
{
	bool any = false, all = true;
	char yes[256] = "", no[256] = "";

	fprintf(out, "\ngoal 3: the cfd-dem tier converging monotonically as resolution rises "
		"(each error no larger than the last, the finest below the coarsest), "
		"with its observed order\n");
	if (!grains) {
		fprintf(out, "  not run (--quick runs the continuum family only)\n");
		*pass = false;
		return;
	}
	for (size_t i = 0; i < n; i++) {
		bool seen = false;

		if (strcmp(rows[i].tier, "cfd-dem") != 0 || rows[i].ref_kind == ACC_REF_SELF)
			continue;
		for (size_t j = 0; j < i && !seen; j++)
			seen = strcmp(rows[j].tier, "cfd-dem") == 0 && rows[j].ref_kind != ACC_REF_SELF
			       && strcmp(rows[j].scene, rows[i].scene) == 0
			       && strcmp(rows[j].knob, rows[i].knob) == 0;
		if (!seen) {
			bool judged = false, mono = ladder3(out, rows, n, &rows[i], &judged);
			char *to = mono ? yes : no;
			size_t len = strlen(to);

			if (!judged)
				continue;
			any = true;
			all = all && mono;
			/* "acc-grid grid": the scene without its .ini, the knob */
			snprintf(to + len, sizeof(yes) - len, "%s%.*s %s", len ? ", " : "",
				 (int)strcspn(rows[i].scene, "."), rows[i].scene, rows[i].knob);
		}
	}
	fprintf(out, "  (a rung of several seeds has the RMS of their errors, the error one "
		"run of it should expect: another pack of the same size for an RVE, another "
		"draw of the parcel stream for a parcel count; the embedment does not depend "
		"on a grid, a parcel or the fraction's points: the pack is the same, so it is "
		"not judged there)\n");
	fprintf(out, "  goal 3: %s (monotone: %s; not monotone: %s)\n", any && all ? "PASS" : "MISS",
		yes[0] ? yes : "none", no[0] ? no : "none");
	*pass = any && all;
}

unsigned
acc_goals(FILE *out, const struct acc_row *rows, size_t n, bool grains)
{
	const char *sc[8];
	size_t ns = 0;
	bool g[3];

	for (size_t i = 0; i < n; i++) {
		size_t k;

		if (strcmp(rows[i].tier, "continuum") != 0)
			continue;
		for (k = 0; k < ns && strcmp(sc[k], rows[i].scene) != 0; k++)
			;
		if (k == ns && ns < 8)
			sc[ns++] = rows[i].scene;
	}
	goal1(out, rows, n, sc, ns, &g[0]);
	goal2(out, rows, n, sc, ns, &g[1]);
	goal3(out, rows, n, grains, &g[2]);
	return (g[0] ? 1u : 0) | (g[1] ? 2u : 0) | (g[2] ? 4u : 0);
}
