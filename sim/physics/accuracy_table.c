/* accuracy_table.c -- the accuracy table (accuracy.h): its CSV read back,
 * and the choice `[numerics] fidelity = auto` makes from it. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include "accuracy.h"
#include "err.h"

/* The CSV as compiled in (accuracy_csv.c, made at build time from
 * tests/bench/results/accuracy.csv by embed_text). */
extern const char acc_table_csv[];
extern const unsigned long acc_table_csv_len;
extern const char acc_table_csv_name[];

static const char *const qname[ACC_NQ] = { "conductivity", "front", "embedment" };

const char *
acc_q_name(int q)
{
	return q >= 0 && q < ACC_NQ ? qname[q] : "?";
}

int
acc_q_parse(const char *list, unsigned *mask, char *err, size_t errlen)
{
	const char *p = list;

	*mask = 0;
	while (p != NULL && *p != '\0') {
		const char *e = strchr(p, ',');
		size_t n;
		int q;

		while (*p == ' ' || *p == '\t')
			p++;
		n = e != NULL ? (size_t)(e - p) : strlen(p);
		while (n > 0 && (p[n - 1] == ' ' || p[n - 1] == '\t'))
			n--;
		for (q = 0; q < ACC_NQ; q++)
			if (strlen(qname[q]) == n && strncasecmp(p, qname[q], n) == 0)
				break;
		if (q == ACC_NQ) {
			if (err != NULL && errlen > 0)
				snprintf(err, errlen, "'%.*s' is not a quantity (expected a comma "
					 "list of conductivity, front, embedment)", (int)n, p);
			return FR_EPARSE;
		}
		*mask |= 1u << q;
		p = e != NULL ? e + 1 : NULL;
	}
	if (*mask == 0) {
		if (err != NULL && errlen > 0)
			snprintf(err, errlen, "no quantity (expected a comma list of "
				 "conductivity, front, embedment)");
		return FR_EPARSE;
	}
	return 0;
}

void
acc_q_list(unsigned mask, char *buf, size_t n)
{
	size_t len;

	if (n == 0)
		return;
	buf[0] = '\0';
	for (int q = 0; q < ACC_NQ; q++)
		if (mask & (1u << q)) {
			len = strlen(buf);
			snprintf(buf + len, n - len, "%s%s", len ? ", " : "", qname[q]);
		}
}

/* ---- the CSV read back ---- */

#define NCOL 23
static const char *const cols[NCOL] = {
	"scene", "tier", "knob", "value", "settings", "reference_kind", "reference",
	"repeats", "cpu_s", "cpu_ms_per_stage", "wall_s", "peak_rss_kb",
	"conductivity_um2cm", "front_frac", "embedment_um",
	"err_conductivity_pct", "err_front_pct", "err_embedment_pct",
	"pareto_conductivity", "pareto_front", "pareto_embedment",
	"cpu_q1_s", "cpu_q3_s",
};
/* status is the last column, after these (it may be long; no commas) */

static const char *const refkind[] = { "exact", "converged", "self", "partial" };

int
acc_csv_write(FILE *f, const struct acc_row *rows, size_t n)
{
	for (int c = 0; c < NCOL; c++)
		fprintf(f, "%s,", cols[c]);
	fprintf(f, "status\n");
	for (size_t i = 0; i < n; i++) {
		const struct acc_row *r = &rows[i];

		fprintf(f, "%s,%s,%s,%.6g,%s,%s,%s,%d,%.6g,%.6g,%.6g,%ld,%.8g,%.8g,%.8g",
			r->scene, r->tier, r->knob, r->value, r->set, refkind[r->ref_kind],
			r->ref, r->repeats, r->cpu_s, r->ms_stage, r->wall_s, r->rss_kb,
			r->k, r->front, r->embed);
		for (int q = 0; q < ACC_NQ; q++) {
			if (isfinite(r->err[q]))
				fprintf(f, ",%.6g", r->err[q]);
			else
				fprintf(f, ",");
		}
		for (int q = 0; q < ACC_NQ; q++)
			fprintf(f, ",%d", r->pareto[q] ? 1 : 0);
		fprintf(f, ",%.6g,%.6g,%s\n", r->cpu_q1_s, r->cpu_q3_s, r->status);
	}
	return ferror(f) ? FR_EIO : 0;
}

/* One field into buf (cut at a comma or the line's end). */
static const char *
field(const char *p, const char *end, char *buf, size_t n)
{
	size_t k = 0;

	while (p < end && *p != ',' && *p != '\n' && *p != '\r') {
		if (k + 1 < n)
			buf[k++] = *p;
		p++;
	}
	buf[k] = '\0';
	return p;
}

static int
num(const char *s, double *v, bool empty_nan)
{
	char *e;

	if (s[0] == '\0' && empty_nan) {
		*v = NAN;
		return 0;
	}
	*v = strtod(s, &e);
	return s[0] != '\0' && *e == '\0' ? 0 : FR_EPARSE;
}

/* src into dst[n], cut to fit */
static void
cpy(char *dst, size_t n, const char *src)
{
	size_t k = strlen(src);

	if (k >= n)
		k = n - 1;
	memcpy(dst, src, k);
	dst[k] = '\0';
}

static int
parse_row(const char *name, int line, char f[NCOL + 1][200], struct acc_row *r,
	  char *err, size_t errlen)
{
	double v;
	int c = -1;

	memset(r, 0, sizeof(*r));
	cpy(r->scene, sizeof(r->scene), f[0]);
	cpy(r->tier, sizeof(r->tier), f[1]);
	cpy(r->knob, sizeof(r->knob), f[2]);
	cpy(r->set, sizeof(r->set), f[4]);
	cpy(r->ref, sizeof(r->ref), f[6]);
	cpy(r->status, sizeof(r->status), f[NCOL]);
	r->ok = strcmp(f[NCOL], "ok") == 0;
	r->ref_kind = -1;
	for (int k = 0; k < 4; k++)
		if (strcmp(f[5], refkind[k]) == 0)
			r->ref_kind = k;
	if (r->ref_kind < 0) {
		c = 5;
		goto bad;
	}
	if (num(f[c = 3], &r->value, false) < 0 || num(f[c = 7], &v, false) < 0)
		goto bad;
	r->repeats = (int)v;
	if (num(f[c = 8], &r->cpu_s, false) < 0 || num(f[c = 9], &r->ms_stage, false) < 0
	    || num(f[c = 10], &r->wall_s, false) < 0 || num(f[c = 11], &v, false) < 0)
		goto bad;
	r->rss_kb = (long)v;
	if (num(f[c = 12], &r->k, true) < 0 || num(f[c = 13], &r->front, true) < 0
	    || num(f[c = 14], &r->embed, true) < 0)
		goto bad;
	for (int q = 0; q < ACC_NQ; q++)
		if (num(f[c = 15 + q], &r->err[q], true) < 0)
			goto bad;
	for (int q = 0; q < ACC_NQ; q++) {
		if (num(f[c = 18 + q], &v, false) < 0 || (v != 0 && v != 1))
			goto bad;
		r->pareto[q] = v == 1;
	}
	if (num(f[c = 21], &r->cpu_q1_s, false) < 0 || num(f[c = 22], &r->cpu_q3_s, false) < 0)
		goto bad;
	return 0;
bad:
	if (err != NULL && errlen > 0)
		snprintf(err, errlen, "%s:%d: column %s = '%s': expected %s", name, line,
			 cols[c], f[c], c == 5 ? "exact, converged, partial or self"
			 : c >= 18 && c <= 20 ? "0 or 1" : "a number");
	return FR_EPARSE;
}

int
acc_table_parse(const char *name, const char *text, size_t len, struct acc_table *t,
		char *err, size_t errlen)
{
	const char *p = text, *end = text + len;
	char f[NCOL + 1][200];
	size_t cap = 0;
	int line = 0;

	memset(t, 0, sizeof(*t));
	snprintf(t->source, sizeof(t->source), "%s", name);
	while (p < end) {
		const char *eol = memchr(p, '\n', (size_t)(end - p));
		const char *le = eol != NULL ? eol : end, *q = p;
		int nf = 0;

		line++;
		if (le == p || (le == p + 1 && *p == '\r')) {
			p = le + 1;
			continue;
		}
		while (nf <= NCOL) {
			q = field(q, le, f[nf++], sizeof(f[0]));
			if (q >= le || *q != ',')
				break;
			q++;
		}
		if (nf != NCOL + 1 || (q < le && *q != '\r')) {
			if (err != NULL && errlen > 0)
				snprintf(err, errlen, "%s:%d: %d columns (expected %d: %s, ..., "
					 "status)", name, line, nf, NCOL + 1, cols[0]);
			acc_table_free(t);
			return FR_EPARSE;
		}
		if (line == 1) {
			for (int c = 0; c < NCOL; c++)
				if (strcmp(f[c], cols[c]) != 0) {
					if (err != NULL && errlen > 0)
						snprintf(err, errlen, "%s:1: column %d is '%s' "
							 "(expected %s)", name, c + 1, f[c], cols[c]);
					acc_table_free(t);
					return FR_EPARSE;
				}
			p = le + 1;
			continue;
		}
		if (t->n == cap) {
			size_t nc = cap ? 2 * cap : 64;
			struct acc_row *nr = realloc(t->row, nc * sizeof(*nr));

			if (nr == NULL) {
				acc_table_free(t);
				return FR_ENOMEM;
			}
			t->row = nr;
			cap = nc;
		}
		if (parse_row(name, line, f, &t->row[t->n], err, errlen) < 0) {
			acc_table_free(t);
			return FR_EPARSE;
		}
		t->n++;
		p = le + 1;
	}
	if (line == 0) {
		if (err != NULL && errlen > 0)
			snprintf(err, errlen, "%s: empty (expected the header line)", name);
		return FR_EPARSE;
	}
	return 0;
}

void
acc_table_free(struct acc_table *t)
{
	if (t == NULL)
		return;
	free(t->row);
	t->row = NULL;
	t->n = 0;
}

const struct acc_table *
acc_table_builtin(void)
{
	static struct acc_table t;
	static int done;
	char err[FR_ERRLEN];

	/* parsed on first use; a table that does not parse is a build that
	 * compiled a broken CSV: it is treated as empty, and auto says so */
	if (!done) {
		done = 1;
		if (acc_table_parse(acc_table_csv_name, acc_table_csv,
				    (size_t)acc_table_csv_len, &t, err, sizeof(err)) < 0) {
			memset(&t, 0, sizeof(t));
			snprintf(t.source, sizeof(t.source), "%s (unreadable: %.200s)",
				 acc_table_csv_name, err);
		}
	}
	return &t;
}

/* ---- the choice ---- */

struct cand {
	const struct acc_row *first;
	char set[128];          /* first's settings without grains.seed */
	double est[ACC_NQ], ms;
	int scenes;
	bool bad[ACC_NQ];       /* a row without the quantity, or refused */
};

/* The worst of the asked estimates (for ranking the ones that miss). */
static double
worst(const struct cand *c, unsigned mask)
{
	double w = 0;

	for (int q = 0; q < ACC_NQ; q++)
		if (mask & (1u << q))
			w = c->bad[q] ? INFINITY : fmax(w, c->est[q]);
	return w;
}

/* A row's settings without its grains.seed or fines.seed (the pack's or
 * the parcels' realisation, not a resolution), into out. */
static void
unseeded(const char *set, char *out, size_t n)
{
	char buf[128], *tok, *save = NULL, *p;
	size_t len = 0;

	snprintf(buf, sizeof(buf), "%s", set);
	out[0] = '\0';
	for (p = buf; (tok = strtok_r(p, ";", &save)) != NULL; p = NULL) {
		if (strncmp(tok, "grains.seed=", 12) == 0 || strncmp(tok, "fines.seed=", 11) == 0)
			continue;
		snprintf(out + len, n - len, "%s%s", len ? ";" : "", tok);
		len = strlen(out);
	}
}

/* Whether a row is evidence of a rung's whole error. */
static bool
evidence(const struct acc_row *r, const char *skip_scene)
{
	return r->ref_kind != ACC_REF_SELF && r->ref_kind != ACC_REF_PARTIAL
	       && (skip_scene == NULL || strcmp(r->scene, skip_scene) != 0);
}

int
acc_choose(const struct acc_table *t, double tol_pct, unsigned mask, const char *skip_scene,
	   struct acc_choice *ch, char *err, size_t errlen)
{
	struct cand *c = calloc(t->n > 0 ? t->n : 1, sizeof(*c));
	size_t nc = 0, best = (size_t)-1, near = (size_t)-1;
	char what[64];

	if (c == NULL)
		return FR_ENOMEM;
	memset(ch, 0, sizeof(*ch));
	for (size_t i = 0; i < t->n; i++) {
		const struct acc_row *r = &t->row[i];
		char set[128];
		size_t k;

		if (!evidence(r, skip_scene))
			continue;
		unseeded(r->set, set, sizeof(set));
		for (k = 0; k < nc; k++)
			if (strcmp(c[k].first->tier, r->tier) == 0 && strcmp(c[k].set, set) == 0)
				break;
		if (k == nc) {
			c[nc].first = r;
			snprintf(c[nc++].set, sizeof(c[0].set), "%s", set);
		}
		/* the scenes it ran on (its packs of one scene count once) */
		{
			size_t j;

			for (j = 0; j < i; j++) {
				const struct acc_row *o = &t->row[j];
				char os[128];

				if (!evidence(o, skip_scene) || strcmp(o->tier, r->tier) != 0
				    || strcmp(o->scene, r->scene) != 0)
					continue;
				unseeded(o->set, os, sizeof(os));
				if (strcmp(os, set) == 0)
					break;
			}
			if (j == i)
				c[k].scenes++;
		}
		c[k].ms = fmax(c[k].ms, r->ms_stage);
		for (int q = 0; q < ACC_NQ; q++) {
			if (!r->ok || !isfinite(r->err[q]))
				c[k].bad[q] = true;
			else
				c[k].est[q] = fmax(c[k].est[q], r->err[q]);
		}
	}
	/* a rung answers only for the knob its ladder steps unless it ran on
	 * every scene its tier was benchmarked on: a rung of one scene's
	 * ladder (the grain tiers' parcels, say) is not evidence for the
	 * tier's other knobs, so it is no candidate */
	for (size_t k = 0; k < nc; k++) {
		const char *seen[64];
		int ns = 0;

		for (size_t i = 0; i < t->n; i++) {
			const struct acc_row *r = &t->row[i];
			int j;

			if (!evidence(r, skip_scene) || strcmp(r->tier, c[k].first->tier) != 0)
				continue;
			for (j = 0; j < ns && strcmp(seen[j], r->scene) != 0; j++)
				;
			if (j == ns && ns < 64)
				seen[ns++] = r->scene;
		}
		if (c[k].scenes < ns)
			for (int q = 0; q < ACC_NQ; q++)
				c[k].bad[q] = true;
	}
	for (size_t k = 0; k < nc; k++) {
		double w = worst(&c[k], mask);

		if (near == (size_t)-1 || w < worst(&c[near], mask))
			near = k;
		if (!(w < tol_pct))
			continue;
		if (best == (size_t)-1 || c[k].ms < c[best].ms
		    || (c[k].ms == c[best].ms && w < worst(&c[best], mask)))
			best = k;
	}
	acc_q_list(mask, what, sizeof(what));
	if (best == (size_t)-1) {
		int rc = nc == 0 ? FR_ENOTFOUND : FR_ERANGE;

		if (err != NULL && errlen > 0 && nc == 0)
			snprintf(err, errlen, "the accuracy table %s is empty (no measured rung: "
				 "run fracsim bench accuracy and rebuild)", t->source);
		else if (err != NULL && errlen > 0)
			snprintf(err, errlen, "no rung of the accuracy table %s has an error "
				 "estimate below %.4g %% for %s; the best: %s %s at %.3g %%",
				 t->source, tol_pct, what, c[near].first->tier, c[near].set,
				 worst(&c[near], mask));
		free(c);
		return rc;
	}
	snprintf(ch->tier, sizeof(ch->tier), "%s", c[best].first->tier);
	snprintf(ch->set, sizeof(ch->set), "%s", c[best].set);
	for (int q = 0; q < ACC_NQ; q++)
		ch->est[q] = c[best].bad[q] ? NAN : c[best].est[q];
	ch->ms_stage = c[best].ms;
	ch->scenes = c[best].scenes;
	free(c);
	return 0;
}

int
acc_apply(struct scene *s, const struct acc_choice *ch, char *err, size_t errlen)
{
	char buf[sizeof(ch->set)], *tok, *save = NULL, *p;
	int f, rc;

	snprintf(buf, sizeof(buf), "%s", ch->set);
	for (p = buf; (tok = strtok_r(p, ";", &save)) != NULL; p = NULL) {
		char *dot = strchr(tok, '.'), *eq = strchr(tok, '=');

		if (dot == NULL || eq == NULL || dot > eq) {
			if (err != NULL && errlen > 0)
				snprintf(err, errlen, "accuracy table setting '%s': expected "
					 "SECTION.KEY=VALUE", tok);
			return FR_EPARSE;
		}
		*dot = '\0';
		*eq = '\0';
		if ((rc = scene_set(s, tok, dot + 1, eq + 1, err, errlen)) < 0)
			return rc;
	}
	for (f = 0; strcmp(scene_fidelity_name(f), "?") != 0; f++)
		if (strcmp(scene_fidelity_name(f), ch->tier) == 0) {
			s->fidelity = f;
			return 0;
		}
	if (err != NULL && errlen > 0)
		snprintf(err, errlen, "accuracy table tier '%s': not a tier of this build",
			 ch->tier);
	return FR_ENOTFOUND;
}

void
acc_choice_text(const struct acc_choice *ch, unsigned mask, const char *source, char *buf,
		size_t n)
{
	size_t len;

	snprintf(buf, n, "%s %s: estimate", ch->tier, ch->set);
	for (int q = 0; q < ACC_NQ; q++)
		if (mask & (1u << q)) {
			len = strlen(buf);
			snprintf(buf + len, n - len, " %s %.3g %%,", qname[q], ch->est[q]);
		}
	len = strlen(buf);
	if (len > 0 && buf[len - 1] == ',')
		buf[--len] = '\0';
	snprintf(buf + len, n - len, " (the worst of %d bench scene%s), %.3g ms CPU per "
		 "stage; from %s", ch->scenes, ch->scenes == 1 ? "" : "s", ch->ms_stage,
		 source);
}
