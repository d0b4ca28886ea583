/* stress.c -- seeded random scenes at the extremes, run and classified
 * (stress.h). */
#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "stress.h"
#include "plan.h"
#include "rng.h"
#include "err.h"

#define PAST_LIN 0.1            /* linear ranges: past the end by this share of the span */
#define ML_MIN (1e-6 / 60.0)    /* m3/s per mL/min */
#define FLUSHES 20.0            /* pore volumes the transport may take to fall idle */
#define MAX_REASONS 64

uint64_t
stress_case_seed(uint64_t seed, uint64_t i)
{
	/* splitmix64 of the run seed, then of the index on top: a pure
	 * function of (seed, i), so any process can compute any case */
	uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (i + 1);

	z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
	z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
	return z ^ (z >> 31);
}

/* One draw over [lo, hi]: an end exactly, past an end, or inside (log or
 * linear).  Always two uniforms, so the stream does not depend on which. */
static double
pick(struct rng *g, double lo, double hi, bool lg)
{
	double u = rng_uniform(g), v = rng_uniform(g);

	if (u < STRESS_P_EDGE)
		return lo;
	if (u < 2 * STRESS_P_EDGE)
		return hi;
	if (u < 2 * STRESS_P_EDGE + STRESS_P_PAST)
		return lg ? lo / STRESS_PAST : lo - PAST_LIN * (hi - lo);
	if (u < 2 * STRESS_P_EDGE + 2 * STRESS_P_PAST)
		return lg ? hi * STRESS_PAST : hi + PAST_LIN * (hi - lo);
	return lg ? lo * pow(hi / lo, v) : lo + (hi - lo) * v;
}

static double
log_uniform(struct rng *g, double lo, double hi)
{
	return lo * pow(hi / lo, rng_uniform(g));
}

/* Cell updates the continuum's explicit transport would make for the
 * schedule: per stage, the sub-step cfl phi dx / u over the injection and
 * the pore volumes it takes the pack to fall idle. */
static double
work(const struct scene *s)
{
	double phi = s->porosity0, dx = s->length / s->cells, tot = 0;
	double cfl = fmin(fmax(s->cfl, 1e-3), 1.0);

	for (int i = 0; i < s->sched.n; i++) {
		const struct scene_stage *st = &s->sched.st[i];
		double u = st->flow / (s->width * s->pack_width), h, t;

		if (!(st->fines > 0) || !(u > 0))
			continue;
		h = cfl * phi * dx / u;
		t = fmin(st->hold, st->injection + FLUSHES * s->length * phi / u);
		tot += s->cells * t / h;
	}
	return tot;
}

/* The tiers whose cases are made cheap beyond STRESS_WORK (a grain tier's
 * cost is its pack and its parcels, not the transport's cell updates):
 * the RVE's side drawn in [rve_lo, rve_hi] median diameters, every hold
 * cut to hold_max and every injection to inj_max.  The other draws are
 * the same as on any tier, so one case seed is one scene everywhere. */
static const struct stress_fit {
	const char *tier;
	double rve_lo, rve_hi, hold_max, inj_max;
} fits[] = {
	{ "cfd-dem", STRESS_CFDDEM_RVE_LO, STRESS_CFDDEM_RVE_HI, STRESS_CFDDEM_HOLD,
	  STRESS_CFDDEM_INJ },
};

void
stress_fit(uint64_t case_seed, const struct sim_tier_ops *tier, struct scene *s,
	   struct stress_draws *d)
{
	const struct stress_fit *f = NULL;
	struct rng g;

	for (size_t i = 0; tier != NULL && i < sizeof(fits) / sizeof(fits[0]); i++)
		if (strcmp(fits[i].tier, tier->name) == 0)
			f = &fits[i];
	if (f == NULL)
		return;
	/* a stream of its own, so the shared draws do not move */
	rng_seed(&g, case_seed ^ 0x5EEDF17ULL);
	s->grains_domain = SCENE_DOMAIN_RVE;
	s->grains_rve = f->rve_lo + (f->rve_hi - f->rve_lo) * rng_uniform(&g);
	for (int i = 0; i < s->sched.n; i++) {
		struct scene_stage *st = &s->sched.st[i];

		st->hold = fmin(st->hold, f->hold_max);
		st->injection = fmin(st->injection, fmin(st->hold, f->inj_max));
		if (d != NULL && i < 3) {
			d->hold[i] = st->hold;
			d->injection[i] = st->injection;
		}
	}
	if (d != NULL)
		d->rve = s->grains_rve;
}

void
stress_draw(uint64_t case_seed, struct scene *s, struct stress_draws *d)
{
	struct rng g;
	struct stress_draws dd;
	struct scene_stage st0;
	double d50_0, w;

	rng_seed(&g, case_seed);
	scene_defaults(s);
	st0 = s->sched.st[0];
	d50_0 = s->d50;
	snprintf(s->mesh, sizeof(s->mesh), "stress");
	memset(&dd, 0, sizeof(dd));
	dd.viscosity = pick(&g, 0.3e-3, 200e-3, true);
	dd.d50 = pick(&g, 100e-6, 2000e-6, true);
	dd.fines = pick(&g, 0.0, 0.20, false);
	dd.d_f = pick(&g, 1e-6, 100e-6, true);
	dd.ratio = pick(&g, 0.01, 1.0, true);
	dd.cfl = pick(&g, 0.05, 1.5, true);
	dd.cells = (int)lround(pick(&g, 5, 1000, true));
	dd.stages = 1 + (int)(3 * rng_uniform(&g));
	s->visc_auto = 0;
	s->viscosity = dd.viscosity;
	s->d_min = dd.d50 / sqrt(2.0);
	s->d_max = dd.d50 * sqrt(2.0);
	s->d50 = dd.d50;
	/* Kozeny-Carman: a pack's permeability goes as its grain size squared */
	s->k0 *= (dd.d50 / d50_0) * (dd.d50 / d50_0);
	s->d_f = dd.d_f;
	s->throat_factor = dd.d_f / (dd.ratio * dd.d50);
	s->cfl = dd.cfl;
	s->cells = dd.cells;
	s->sched.n = dd.stages;
	for (int i = 0; i < dd.stages; i++) {
		struct scene_stage *st = &s->sched.st[i];

		*st = st0;
		st->visc_mode = 0;
		st->stress = dd.stress[i] = pick(&g, 0.0, 80e6, false);
		st->flow = dd.flow[i] = pick(&g, 0.1 * ML_MIN, 2000 * ML_MIN, true);
		st->hold = log_uniform(&g, 10, 3600);
		st->fines = dd.fines;
		st->injection = log_uniform(&g, 1, st->hold);
		if (!(dd.fines > 0))
			st->fines = st->injection = 0;
	}
	/* keep the case cheap: shorten the holds and injections, never
	 * below 1 s, until the transport's work is within STRESS_WORK */
	for (int k = 0; k < 8 && (w = work(s)) > STRESS_WORK; k++)
		for (int i = 0; i < dd.stages; i++) {
			struct scene_stage *st = &s->sched.st[i];

			st->hold = fmax(1.0, st->hold * STRESS_WORK / w);
			st->injection = st->fines > 0 ? fmin(st->hold, fmax(1.0,
					st->injection * STRESS_WORK / w)) : 0;
		}
	for (int i = 0; i < dd.stages; i++) {
		dd.hold[i] = s->sched.st[i].hold;
		dd.injection[i] = s->sched.st[i].injection;
	}
	if (d != NULL)
		*d = dd;
}

/* key = prefix, then msg[0..len) with every run of digits as "N" */
static void
key_of(char *key, size_t n, const char *prefix, const char *msg, size_t len)
{
	size_t k = (size_t)snprintf(key, n, "%s", prefix);

	for (size_t i = 0; i < len && k + 1 < n; i++) {
		if (isdigit((unsigned char)msg[i])) {
			while (i + 1 < len && isdigit((unsigned char)msg[i + 1]))
				i++;
			key[k++] = 'N';
		} else
			key[k++] = msg[i];
	}
	/* '-': a negative value's sign ("rose from -3.4e-06 J") */
	while (k > 0 && (key[k - 1] == ' ' || key[k - 1] == ':' || key[k - 1] == ','
			 || key[k - 1] == '-'))
		k--;
	key[k < n ? k : n - 1] = '\0';
}

bool
stress_reason(const char *msg, char *key, size_t n)
{
	static const char *const tags[] = { "unstable: ", "out of range: " };
	const char *b, *e;

	if (msg == NULL || key == NULL || n == 0)
		return false;
	/* an explicit reason first: the quantity is what follows the tag, up
	 * to its value (an '=' or the first number) */
	for (size_t t = 0; t < 2; t++)
		if ((b = strstr(msg, tags[t])) != NULL) {
			const char *q = b + strlen(tags[t]);

			e = q + strcspn(q, "=0123456789(");
			key_of(key, n, tags[t], q, (size_t)(e - q));
			return true;
		}
	/* scene_validate's "[section] key = value: why" (its range check) */
	if ((b = strchr(msg, '[')) != NULL && (e = strstr(b, " = ")) != NULL
	    && memchr(b, ']', (size_t)(e - b)) != NULL) {
		key_of(key, n, "out of range: ", b, (size_t)(e - b));
		return true;
	}
	key[0] = '\0';
	return false;
}

const char *
stress_outcome_name(enum stress_outcome o)
{
	switch (o) {
	case STRESS_PASSED:    return "passed";
	case STRESS_RECOVERED: return "recovered";
	case STRESS_REFUSED:   return "refused";
	case STRESS_FAILED:    return "failed";
	}
	return "?";
}

static int
fail(struct stress_record *r, const char *fmt, int stage, const char *what, double v)
{
	r->outcome = STRESS_FAILED;
	snprintf(r->detail, sizeof(r->detail), fmt, stage, what, v);
	return -1;
}

/* The checks of a run that ended: finite, signs, mass balance.  0, or -1
 * with r failed. */
static int
check(struct stress_record *r, const struct scene *s, const struct sim_tier_ops *tier,
      const struct plan_stage *out, const double *prof)
{
	enum { NOBS = sizeof(struct cell_obs) / sizeof(double) };
	_Static_assert(sizeof(struct cell_obs) % sizeof(double) == 0,
		       "struct cell_obs holds doubles only");

	for (int i = 0; i < s->sched.n; i++) {
		const struct cell_obs *o = &out[i].obs;
		const struct plan_stage *p = &out[i];
		double v[NOBS], in, bal, sum, neg;

		memcpy(v, o, sizeof(v));
		for (int k = 0; k < NOBS; k++)
			if (!isfinite(v[k]))
				return fail(r, "stage %d: %s %g not finite", i + 1,
					    "observable", (double)k);
		if (!isfinite(p->loss) || !isfinite(p->sigma_max) || !isfinite(p->sigma_mean))
			return fail(r, "stage %d: %s %g not finite", i + 1, "summary", 0);
		if (!(o->width > 0))
			return fail(r, "stage %d: %s %g m, expected > 0", i + 1, "width",
				    o->width);
		if (!(o->porosity > 0 && o->porosity < 1))
			return fail(r, "stage %d: %s %g, expected in (0, 1)", i + 1,
				    "porosity", o->porosity);
		if (o->dp < 0 || o->conductivity < 0 || o->k_eff < 0 || o->embed < 0)
			return fail(r, "stage %d: %s %g, expected >= 0", i + 1,
				    "dp, conductivity, k or embedment", fmin(fmin(o->dp,
				    o->conductivity), fmin(o->k_eff, o->embed)));
		sum = o->m_deposit + o->m_susp + o->m_ret + o->m_out;
		in = o->m_in + o->m_eroded;
		/* a mass may be below 0 by round-off of what came in, no more */
		neg = -STRESS_MASS_TOL * fmax(in, sum);
		if (o->m_in < neg || o->m_deposit < neg || o->m_susp < neg || o->m_ret < neg
		    || o->m_out < neg || o->m_eroded < neg)
			return fail(r, "stage %d: %s %g kg, expected >= 0", i + 1,
				    "a fines mass", fmin(fmin(o->m_susp, o->m_ret),
				    fmin(o->m_out, o->m_deposit)));
		/* the tier's own fields, and its books in parcels (exact) */
		if (p->tally.nonfinite > 0)
			return fail(r, "stage %d: %s: %g values not finite", i + 1,
				    "the tier's fields", p->tally.nonfinite);
		r->fields += p->tally.fields;
		if (p->tally.parcels) {
			const struct sim_tally *a = &p->tally;
			uint64_t books = a->suspended + a->retained + a->out_outlet
					 + a->out_inlet;

			r->parcels = fmax(r->parcels, (double)a->injected);
			if (books != a->injected)
				return fail(r, "stage %d: %s: %g parcels injected less the "
					    "suspended, retained and out, expected 0", i + 1,
					    "fines books", (double)a->injected - (double)books);
		}
		if (!tier->fines)
			continue;
		bal = in > 0 ? fabs(in - sum) / in : fabs(sum);
		r->imbalance = fmax(r->imbalance, bal);
		if (!(bal <= STRESS_MASS_TOL))
			return fail(r, "stage %d: %s %.3g of what came in, expected "
				    "<= 1e-12", i + 1, "fines mass imbalance", bal);
	}
	for (int i = 0; i < s->cells; i++)
		if (!isfinite(prof[i]) || prof[i] < 0)
			return fail(r, "cell %d: %s %g kg/m3, expected finite, >= 0",
				    i + 1, "retained fines", prof[i]);
	return 0;
}

int
stress_run(uint64_t case_seed, const struct sim_tier_ops *tier, struct stress_record *r)
{
	struct scene s;
	struct plan p;
	struct plan_stage out[SCENE_MAX_STAGES];
	char err[FR_ERRLEN] = "";
	double *prof;
	int rc;

	if (r == NULL || tier == NULL)
		return FR_EINVAL;
	memset(r, 0, sizeof(*r));
	r->index = -1;
	r->seed = case_seed;
	snprintf(r->tier, sizeof(r->tier), "%s", tier->name);
	stress_draw(case_seed, &s, &r->d);
	stress_fit(case_seed, tier, &s, &r->d);
	rc = scene_validate(&s, err, sizeof(err));
	prof = rc < 0 ? NULL : calloc((size_t)s.cells, sizeof(double));
	if (rc == 0 && prof == NULL) {
		rc = FR_ENOMEM;
		snprintf(err, sizeof(err), "out of memory for %d cells", s.cells);
	}
	if (rc == 0) {
		/* the stages a refused run did not reach stay zero */
		memset(out, 0, sizeof(out));
		plan_make(&p, &s);
		rc = plan_run(&s, &p, tier, out, prof, err, sizeof(err));
		for (int i = 0; i < s.sched.n; i++) {
			r->steps += out[i].steps;
			/* the tally's books are cumulative: the last stage run holds them */
			if (out[i].tally.retries > r->retries) {
				r->retries = out[i].tally.retries;
				snprintf(r->retry, sizeof(r->retry), "%s", out[i].tally.retry);
			}
		}
		r->recovered = r->retries > 0;
	}
	if (rc < 0) {
		snprintf(r->detail, sizeof(r->detail), "%s", err[0] ? err : fr_strerror(rc));
		r->outcome = stress_reason(err, r->reason, sizeof(r->reason))
			? STRESS_REFUSED : STRESS_FAILED;
	} else {
		r->outcome = STRESS_PASSED;
		if (check(r, &s, tier, out, prof) == 0 && r->recovered)
			r->outcome = STRESS_RECOVERED;
	}
	free(prof);
	return 0;
}

static void
json_str(FILE *f, const char *t)
{
	fputc('"', f);
	for (; *t; t++) {
		unsigned char c = (unsigned char)*t;

		if (c == '"' || c == '\\')
			fprintf(f, "\\%c", c);
		else if (c < 0x20)
			fprintf(f, "\\u%04x", c);
		else
			fputc(c, f);
	}
	fputc('"', f);
}

void
stress_print(FILE *f, const struct stress_record *r)
{
	fprintf(f, "case %ld seed 0x%016llx %s: %s", r->index, (unsigned long long)r->seed,
		r->tier, stress_outcome_name(r->outcome));
	if (r->outcome == STRESS_REFUSED)
		fprintf(f, ": %s", r->reason);
	if (r->detail[0])
		fprintf(f, " | %s", r->detail);
	if (r->retries > 0)
		fprintf(f, " | %.0f retries, the first: %s", r->retries, r->retry);
	fprintf(f, " | mu %.3g mPa.s, d50 %.4g um, fines %.3g %% of %.3g um, d_f/d_t %.3g, "
		"cfl %.3g, %d cells, %d stages:", r->d.viscosity * 1e3, r->d.d50 * 1e6,
		r->d.fines * 100, r->d.d_f * 1e6, r->d.ratio, r->d.cfl, r->d.cells,
		r->d.stages);
	if (r->d.rve > 0)
		fprintf(f, " rve %.3g d50,", r->d.rve);
	for (int i = 0; i < r->d.stages && i < 3; i++)
		fprintf(f, " %.4g MPa %.4g mL/min %.4g s (inj %.3g s)", r->d.stress[i] / 1e6,
			r->d.flow[i] / ML_MIN, r->d.hold[i], r->d.injection[i]);
	fprintf(f, "\n");
}

void
stress_print_json(FILE *f, const struct stress_record *r)
{
	fprintf(f, "{\"index\": %ld, \"seed\": \"0x%016llx\", \"tier\": ", r->index,
		(unsigned long long)r->seed);
	json_str(f, r->tier);
	fprintf(f, ", \"outcome\": \"%s\", \"reason\": ", stress_outcome_name(r->outcome));
	json_str(f, r->reason);
	fprintf(f, ", \"detail\": ");
	json_str(f, r->detail);
	fprintf(f, ", \"steps\": %.0f, \"retries\": %.0f}", r->steps, r->retries);
}

long
stress_tally(FILE *f, const struct stress_record *r, long n, bool json)
{
	long cnt[4] = { 0 }, rc_n[MAX_REASONS] = { 0 }, other = 0;
	const char *rs[MAX_REASONS];
	int nr = 0;
	double big = 0, pmax = 0, fields = 0;
	long ibig = -1, nparc = 0;

	for (long i = 0; i < n; i++) {
		cnt[r[i].outcome]++;
		if (r[i].outcome != STRESS_FAILED && r[i].parcels > 0) {
			nparc++;
			pmax = fmax(pmax, r[i].parcels);
		}
		fields += r[i].fields;
		if (r[i].outcome != STRESS_FAILED && r[i].imbalance > big) {
			big = r[i].imbalance;
			ibig = i;
		}
		if (r[i].outcome != STRESS_REFUSED)
			continue;
		int k = 0;

		while (k < nr && strcmp(rs[k], r[i].reason) != 0)
			k++;
		if (k == nr && nr < MAX_REASONS)
			rs[nr++] = r[i].reason;
		if (k < nr)
			rc_n[k]++;
		else
			other++;
	}
	if (json) {
		fprintf(f, "{\"tier\": ");
		json_str(f, n > 0 ? r[0].tier : "");
		fprintf(f, ", \"runs\": %ld, \"passed\": %ld, \"recovered\": %ld, "
			"\"refused\": %ld, \"reasons\": [", n, cnt[STRESS_PASSED],
			cnt[STRESS_RECOVERED], cnt[STRESS_REFUSED]);
		for (int k = 0; k < nr; k++) {
			fprintf(f, "%s{\"reason\": ", k ? ", " : "");
			json_str(f, rs[k]);
			fprintf(f, ", \"count\": %ld}", rc_n[k]);
		}
		fprintf(f, "], \"imbalance_max\": %.6g, \"parcel_runs\": %ld, "
			"\"parcels_max\": %.0f, \"fields_checked\": %.0f, \"failed\": %ld, "
			"\"failures\": [", big, nparc, pmax, fields, cnt[STRESS_FAILED]);
		for (long i = 0, j = 0; i < n; i++)
			if (r[i].outcome == STRESS_FAILED) {
				fprintf(f, "%s", j++ ? ", " : "");
				stress_print_json(f, &r[i]);
			}
		fprintf(f, "]}\n");
		return cnt[STRESS_FAILED];
	}
	fprintf(f, "tier %s\nruns %ld\npassed %ld\nrecovered %ld\nrefused %ld\n",
		n > 0 ? r[0].tier : "-", n, cnt[STRESS_PASSED], cnt[STRESS_RECOVERED],
		cnt[STRESS_REFUSED]);
	for (int k = 0; k < nr; k++)
		fprintf(f, "  %6ld  %s\n", rc_n[k], rs[k]);
	if (other)
		fprintf(f, "  %6ld  (more reasons than %d)\n", other, MAX_REASONS);
	fprintf(f, "largest fines-mass imbalance %.3g of the mass in", big);
	if (ibig >= 0)
		fprintf(f, " (case %ld seed 0x%016llx)", r[ibig].index,
			(unsigned long long)r[ibig].seed);
	if (nparc > 0)
		fprintf(f, "\nparcel books exact (injected = suspended + retained + out) in "
			"%ld runs, up to %.0f parcels", nparc, pmax);
	if (fields > 0)
		fprintf(f, "\nfield values checked finite %.0f", fields);
	fprintf(f, "\nfailed %ld\n", cnt[STRESS_FAILED]);
	for (long i = 0; i < n; i++)
		if (r[i].outcome == STRESS_FAILED) {
			fprintf(f, "  ");
			stress_print(f, &r[i]);
		}
	return cnt[STRESS_FAILED];
}

void
stress_range(uint64_t seed, const struct sim_tier_ops *tier, long lo, long hi,
	     struct stress_record *rec)
{
	for (long i = lo; i < hi; i++) {
		stress_run(stress_case_seed(seed, (uint64_t)i), tier, &rec[i - lo]);
		rec[i - lo].index = i;
	}
}
