/* vtable.c -- the table `fracsim validate` prints (vtable.h). */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "vtable.h"

void
vt_row(struct vtable *t, const char *id, const char *what, const char *model,
       const char *target, const char *tol, bool pass, double val, const char *trend,
       int dir, int paper)
{
	struct vrow *w;

	if (t->rows == VT_MAX_ROWS)
		return;
	w = &t->row[t->rows++];
	memset(w, 0, sizeof(*w));
	w->id = id;
	snprintf(w->what, sizeof(w->what), "%s", what);
	snprintf(w->model, sizeof(w->model), "%s", model);
	snprintf(w->target, sizeof(w->target), "%s", target);
	snprintf(w->tol, sizeof(w->tol), "%s", tol);
	snprintf(w->trend, sizeof(w->trend), "%s", trend ? trend : "");
	w->val = val;
	w->dir = dir;
	w->paper = paper;
	w->pass = pass && (paper == 0 || dir == paper);
	if (!w->pass)
		t->fails++;
}

void
vt_na_row(struct vtable *t, const char *id, const char *what, const char *target,
	  const char *tol)
{
	int n = t->rows;

	vt_row(t, id, what, "n/a: tier has no fines", target, tol, true, NAN, NULL, 0, 0);
	if (t->rows > n) {
		t->row[t->rows - 1].na = true;
		t->na++;
	}
}

void
vt_refused(struct vtable *t, const char *id, const char *what)
{
	vt_row(t, id, what, "run refused (stderr)", "-", "-", false, NAN, NULL, 0, 0);
}

/* "+ (paper +) ok": the row's trend against the paper's; "-" when the row
 * states none. */
static void
trend_text(const struct vrow *w, char *buf, size_t n)
{
	static const char sign[] = "-0+";

	if (w->na || w->paper == 0) {
		snprintf(buf, n, "-");
		return;
	}
	if (w->two)
		snprintf(buf, n, "%s (paper +, +) %s", w->trend,
			 w->dir == w->paper ? "ok" : "WRONG");
	else
		snprintf(buf, n, "%s %c (paper %c) %s", w->trend, sign[w->dir + 1],
			 sign[w->paper + 1], w->dir == w->paper ? "ok" : "WRONG");
}

static bool
same_case(const struct vrow *a, const struct vrow *b)
{
	return strcmp(a->id, b->id) == 0 && strcmp(a->what, b->what) == 0;
}

/* Whether row x of c answers a case of t's (its id and case among t's). */
static bool
has_case(const struct vtable *t, const struct vrow *x)
{
	for (int i = 0; i < t->rows; i++)
		if (same_case(&t->row[i], x))
			return true;
	return false;
}

/* The continuum's row for w (unused so far), and whether it is w's case. */
static const struct vrow *
partner(const struct vtable *t, const struct vtable *c, const struct vrow *w,
	const bool *used, bool *same)
{
	for (int i = 0; i < c->rows; i++)
		if (!used[i] && same_case(&c->row[i], w)) {
			*same = true;
			return &c->row[i];
		}
	*same = false;
	for (int i = 0; i < c->rows; i++)
		if (!used[i] && strcmp(c->row[i].id, w->id) == 0 && !has_case(t, &c->row[i]))
			return &c->row[i];
	return NULL;
}

#define BESIDE "%-4s %-44s %-24s %-24s %-16s %-22s %-10s %-34s %s\n"

/* The continuum's rows of id not printed yet, after the tier's rows of it
 * (id NULL: every one left). */
static void
leftovers(FILE *f, const struct vtable *c, const char *id, bool *used)
{
	for (int i = 0; i < c->rows; i++) {
		const struct vrow *x = &c->row[i];

		if (used[i] || (id != NULL && strcmp(x->id, id) != 0))
			continue;
		used[i] = true;
		fprintf(f, BESIDE, x->id, x->what, "(not run)", x->model, "-", x->target, x->tol,
			"-", "-");
	}
}

static void
print_beside(FILE *f, const char *tier, const struct vtable *t, const struct vtable *c)
{
	bool used[VT_MAX_ROWS] = { false };

	fprintf(f, BESIDE, "id", "case", tier, "continuum", "difference", "target", "tol",
		"direction", "result");
	for (int i = 0; i < t->rows; i++) {
		const struct vrow *w = &t->row[i], *x;
		char tr[64], d[40];
		bool same;

		trend_text(w, tr, sizeof(tr));
		x = partner(t, c, w, used, &same);
		if (x != NULL)
			used[x - c->row] = true;
		if (w->na || x == NULL || !same || isnan(w->val) || isnan(x->val))
			snprintf(d, sizeof(d), "-");
		else if (x->val != 0)
			snprintf(d, sizeof(d), "%+.4g (%+.1f %%)", w->val - x->val,
				 100 * (w->val / x->val - 1));
		else
			snprintf(d, sizeof(d), "%+.4g", w->val - x->val);
		fprintf(f, BESIDE, w->id, w->what, w->model, x ? x->model : "(not run)", d,
			w->target, w->tol, tr, w->na ? "n/a" : w->pass ? "pass" : "FAIL");
		if (i + 1 == t->rows || strcmp(t->row[i + 1].id, w->id) != 0)
			leftovers(f, c, w->id, used);
	}
	leftovers(f, c, NULL, used);
}

void
vt_print(FILE *f, const char *tier, const struct vtable *t, const struct vtable *cont)
{
	int dirs = 0, dirs_ok = 0;

	if (cont != NULL)
		print_beside(f, tier, t, cont);
	else {
		fprintf(f, "%-4s %-44s %-24s %-22s %-10s %-34s %s\n", "id", "case", "model",
			"target", "tol", "direction", "result");
		for (int i = 0; i < t->rows; i++) {
			const struct vrow *w = &t->row[i];
			char tr[64];

			trend_text(w, tr, sizeof(tr));
			fprintf(f, "%-4s %-44s %-24s %-22s %-10s %-34s %s\n", w->id, w->what,
				w->model, w->target, w->tol, tr, w->pass ? "pass" : "FAIL");
		}
	}
	for (int i = 0; i < t->rows; i++) {
		const struct vrow *w = &t->row[i];

		dirs += !w->na && w->paper != 0;
		dirs_ok += !w->na && w->paper != 0 && w->dir == w->paper;
	}
	if (t->na > 0)
		fprintf(f, "%d rows, %d failed, %d n/a (the %s tier has no fines)\n", t->rows,
			t->fails, t->na, tier);
	else
		fprintf(f, "%d rows, %d failed\n", t->rows, t->fails);
	fprintf(f, "directions: %d of %d as the paper's\n", dirs_ok, dirs);
}
