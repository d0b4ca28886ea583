/* test_allocfail.c -- allocation-failure injection, after SQLite's malloc
 * tests: every scenario (the parsers of a recipe, a rig config, a scene and
 * a register map; the store: open, write frames, read them back; the
 * report writers csv, json, html) runs once for every N = 1, 2, ...
 * with the Nth allocation failing, until a run in which fewer than N
 * allocations were made passes.  Each failing run must return cleanly: an
 * error code with a message (or success, where the code has a fallback, and
 * then a report identical to the one written with nothing failing), no
 * partial report file left (neither the target nor the atomic write's
 * temporary), no crash, and under ASan no leak (LSan is asked after every
 * run, so a leak is named by its scenario and N).
 *
 * What is counted: every malloc, calloc, realloc, strdup and strndup of the
 * project's code (the link wraps them: -Wl,--wrap=malloc etc.,
 * tests/allocfail/meson.build), and every allocation of SQLite
 * (SQLITE_CONFIG_MALLOC) and of jansson (json_set_alloc_funcs), which are
 * shared libraries the wrapping does not reach.  libinih parses with a
 * line buffer on the stack.  Not counted: allocations inside libc itself
 * (fopen's FILE, for one), which are a file that fails to open.
 *
 * The report scenarios need a test in a database: the setup runs one short
 * simulated test with run_test, injection off, as `fracrig run` does.
 *
 * FRACRIG_ALLOCFAIL_ONLY=name runs one scenario; FRACRIG_ALLOCFAIL_VERBOSE=1
 * prints every N's outcome.
 *
 * In the quick setting (tests/common/tc_cases.h: the sanitizer build) every
 * N up to QUICK_ALL runs, and past it one N in about 8, with steps of 5 to
 * 11 so that no period of a scenario's allocations (a frame's, a row's)
 * hides a residue from it: the store's 15 000 runs of a growing database
 * cost minutes under ASan, nearly all of them past the first few hundred,
 * where the same call sites fail frame after frame.  The plain build runs
 * every N.
 *
 * FRACRIG_ALLOCFAIL_PART=k/n (or the argument k/n) runs the k-th (0-based) of n interleaved
 * shares of each scenario's runs (run i when i mod n = k; each share ends
 * on its own run past the last allocation), so that meson runs the shares
 * side by side: together they are the whole test, and the store's
 * minutes no longer hold one core alone at the end of the suite. */
#include <dirent.h>
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <sqlite3.h>
#include <jansson.h>
#include "err.h"
#include "recipe.h"
#include "regmap.h"
#include "report.h"
#include "rigconf.h"
#include "run.h"
#include "scene.h"
#include "store.h"
#include "tc_cases.h"

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/lsan_interface.h>
#define HAVE_LSAN 1
static int leaked(void) { return __lsan_do_recoverable_leak_check() != 0; }
#else
#define HAVE_LSAN 0
static int leaked(void) { return 0; }
#endif

#define LEAK_EVERY 64
#define QUICK_ALL  512

/* ---- the counter ---- */

static long fail_at;          /* the allocation that fails (1-based); 0: none */
static long n_alloc;          /* allocations since the counter was reset */
static int  injected;         /* the failure happened in this run */

static int
should_fail(void)
{
	n_alloc++;
	if (fail_at > 0 && n_alloc == fail_at) {
		injected = 1;
		return 1;
	}
	return 0;
}

void *__real_malloc(size_t n);
void *__real_calloc(size_t k, size_t n);
void *__real_realloc(void *p, size_t n);
char *__real_strdup(const char *s);
char *__real_strndup(const char *s, size_t n);
void *__wrap_malloc(size_t n);
void *__wrap_calloc(size_t k, size_t n);
void *__wrap_realloc(void *p, size_t n);
char *__wrap_strdup(const char *s);
char *__wrap_strndup(const char *s, size_t n);

void *__wrap_malloc(size_t n) { return should_fail() ? NULL : __real_malloc(n); }
void *__wrap_calloc(size_t k, size_t n) { return should_fail() ? NULL : __real_calloc(k, n); }
void *__wrap_realloc(void *p, size_t n) { return should_fail() ? NULL : __real_realloc(p, n); }
char *__wrap_strdup(const char *s) { return should_fail() ? NULL : __real_strdup(s); }
char *__wrap_strndup(const char *s, size_t n) { return should_fail() ? NULL : __real_strndup(s, n); }

/* jansson frees with free(), so its blocks are plain malloc's. */
static void *
json_malloc(size_t n)
{
	return __wrap_malloc(n);
}

/* SQLite asks the size of a block: it is kept in front of it (16 bytes, so
 * the block stays aligned as malloc's). */
#define HDR 16

static void *
sq_malloc(int n)
{
	char *p;

	if (should_fail() || (p = __real_malloc((size_t)n + HDR)) == NULL)
		return NULL;
	memcpy(p, &n, sizeof n);
	return p + HDR;
}

static void
sq_free(void *p)
{
	if (p != NULL)
		free((char *)p - HDR);
}

static int
sq_size(void *p)
{
	int n = 0;

	if (p != NULL)
		memcpy(&n, (char *)p - HDR, sizeof n);
	return n;
}

static void *
sq_realloc(void *p, int n)
{
	char *q;

	if (p == NULL)
		return sq_malloc(n);
	if (should_fail() || (q = __real_realloc((char *)p - HDR, (size_t)n + HDR)) == NULL)
		return NULL;
	memcpy(q, &n, sizeof n);
	return q + HDR;
}

static int sq_roundup(int n) { return (n + 7) & ~7; }
static int sq_init(void *ctx) { (void)ctx; return SQLITE_OK; }
static void sq_shutdown(void *ctx) { (void)ctx; }

static const sqlite3_mem_methods sq_methods = {
	sq_malloc, sq_free, sq_realloc, sq_size, sq_roundup, sq_init, sq_shutdown, NULL
};

/* ---- the scenarios: 0 or a negative FR_E* with err set ---- */

static char dir[256], report_db[300];
static int64_t report_id;

static int
sc_recipe(char *err, size_t errlen)
{
	struct recipe r;
	int rc = recipe_load(&r, "etc/recipes/fines-10pct-3-27.ini", err, errlen);

	if (rc == 0)
		recipe_clear(&r);
	return rc;
}

static int
sc_rigconf(char *err, size_t errlen)
{
	struct rigconf c;
	int rc = rigconf_load(&c, "etc/fracrig-modbus.conf", err, errlen);

	if (rc == 0)
		rigconf_clear(&c);
	return rc;
}

static int
sc_scene(char *err, size_t errlen)
{
	struct scene s;

	return scene_load(&s, "etc/scenes/paper.ini", err, errlen);
}

static int
sc_regmap(char *err, size_t errlen)
{
	static struct regmap m;

	return regmap_load(&m, "etc/registers.ini", err, errlen);
}

static int
sc_store(char *err, size_t errlen)
{
	char path[320];
	struct store *st = NULL;
	struct store_test t = { 0 };
	struct frame f, *got = NULL;
	size_t n = 0;
	int rc;

	snprintf(path, sizeof path, "%s/store.db", dir);
	unlink(path);
	if ((rc = store_open(&st, path, err, errlen)) != 0)
		goto out;
	t.name = "allocfail";
	t.operator_name = "op";
	t.sample = "s1";
	t.recipe_path = "r.ini";
	t.recipe_text = "[test]\n";
	t.config_path = "c.conf";
	t.config_text = "[rig]\n";
	t.backend = "sim";
	t.scene_path = "etc/scenes/paper.ini";
	t.software_version = "0";
	t.proppant = "20/40";
	t.fluid = "brine";
	t.seed = 1;
	t.tick_s = 1.0;
	t.cell_length = 0.1;
	t.cell_width = 0.05;
	if ((rc = store_test_begin(st, &t)) != 0)
		goto db_err;
	for (int k = 0; k < 3; k++) {
		f.t = k;
		for (int c = 0; c < CH_COUNT; c++)
			f.v[c] = 1000.0 * k + c;
		if ((rc = store_frame(st, t.id, k, 0, 0, &f)) != 0)
			goto db_err;
	}
	if ((rc = store_test_finish(st, t.id, "completed", NULL)) != 0 ||
	    (rc = store_frames_get(st, t.id, 0, 10, &got, &n)) != 0)
		goto db_err;
	/* what was written is what is read, even on the path past a failure */
	if (n != 3 || got[2].v[1] != 2001.0) {
		snprintf(err, errlen, "store: read back %zu frames, expected 3", n);
		rc = FR_EDB;
	}
	goto out;
db_err:
	snprintf(err, errlen, "%s", store_errmsg(st));
out:
	free(got);
	free(t.uuid);
	store_close(st);
	unlink(path);
	return rc;
}

/* Whole files, compared: a report that "succeeds" past a failed
 * allocation must be the report, not a part of it. */
static int
same_file(const char *a, const char *b)
{
	FILE *fa = fopen(a, "rb"), *fb = fopen(b, "rb");
	int ca, cb, same = fa != NULL && fb != NULL;

	while (same && ((ca = getc(fa)) != EOF) | ((cb = getc(fb)) != EOF))
		same = ca == cb;
	if (fa != NULL)
		fclose(fa);
	if (fb != NULL)
		fclose(fb);
	return same;
}

/* Through report_write_file, as `fracrig report -o` and run's reports
 * write: the atomic write must leave nothing behind when the report
 * fails, neither the target nor its temporary. */
static int
report_to(enum report_format fmt, const char *path, char *err, size_t errlen)
{
	struct store *st = NULL;
	int rc;

	if (unlink(path) != 0 && errno != ENOENT) {
		snprintf(err, errlen, "%s: %s", path, strerror(errno));
		return FR_EIO;
	}
	if ((rc = store_open_ro(&st, report_db, err, errlen)) == 0)
		rc = report_write_file(st, &report_id, 1, fmt, path, err, errlen);
	store_close(st);
	return rc;
}

/* A file of dir whose name starts with prefix (into name), or 0. */
static int
left_behind(const char *prefix, char *name, size_t len)
{
	DIR *dp = opendir(dir);
	struct dirent *e;
	int found = 0;

	while (dp != NULL && !found && (e = readdir(dp)) != NULL)
		if (strncmp(e->d_name, prefix, strlen(prefix)) == 0) {
			snprintf(name, len, "%s", e->d_name);
			found = 1;
		}
	if (dp != NULL)
		closedir(dp);
	return found;
}

static int
sc_report(enum report_format fmt, char *err, size_t errlen)
{
	char ref[320], got[320], prefix[64], left[256];
	int rc;

	snprintf(ref, sizeof ref, "%s/ref.%s", dir, report_format_name(fmt));
	snprintf(got, sizeof got, "%s/got.%s", dir, report_format_name(fmt));
	if (access(ref, F_OK) != 0)
		return report_to(fmt, ref, err, errlen);    /* setup: no injection */
	rc = report_to(fmt, got, err, errlen);
	if (rc == 0 && !same_file(ref, got)) {
		snprintf(err, errlen, "report %s: succeeded, and differs from the report "
			 "written with no allocation failing", report_format_name(fmt));
		return FR_EINVAL;
	}
	snprintf(prefix, sizeof prefix, "got.%s.tmp", report_format_name(fmt));
	if (rc != 0 && (access(got, F_OK) == 0 || left_behind(prefix, left, sizeof left))) {
		snprintf(err, errlen, "report %s: failed, and left a partial file behind "
			 "(%s)", report_format_name(fmt), access(got, F_OK) == 0 ? got : left);
		return FR_EINVAL;
	}
	return rc;
}

static int sc_csv(char *e, size_t l) { return sc_report(REPORT_CSV, e, l); }
static int sc_json(char *e, size_t l) { return sc_report(REPORT_JSON, e, l); }
static int sc_html(char *e, size_t l) { return sc_report(REPORT_HTML, e, l); }

/* Every report, the HTML page's plots and model included, is whole or an
 * error: no scenario may "succeed" with a part left out.  (samples-csv is
 * not run: its allocations are SQLite's cursor, which the csv and json
 * runs already fail, and its ~2600 runs of a whole frame dump cost most
 * of a minute.) */
static const struct {
	const char *name;
	int (*fn)(char *err, size_t errlen);
} scenarios[] = {
	{ "recipe",  sc_recipe },
	{ "rigconf", sc_rigconf },
	{ "scene",   sc_scene },
	{ "regmap",  sc_regmap },
	{ "store",   sc_store },
	{ "csv",     sc_csv },
	{ "json",    sc_json },
	{ "html",    sc_html },
};

/* The short test the report scenarios read (injection off). */
static int
setup(void)
{
	static const char recipe[] =
		"[test]\nname = allocfail\noperator = it\nsample = af-1\n"
		"[cell]\nlength = 10 cm\nwidth = 5 cm\n"
		"[proppant]\nmesh = 20/40\nloading = 5 kg/m2\ntype = ceramic\n"
		"[fluid]\nname = 2 wt% KCl brine\nviscosity = auto\nsalinity = 2 %\n"
		"[conditions]\ntemperature = 26 C\nback_pressure = 1 atm\nflow = 200 mL/min\n"
		"ramp = 3 MPa/min\n[fines]\nfraction = 5 %\n"
		"[stages]\nstress = 3 MPa, 9 MPa\nhold = 3 min\n"
		"[stability]\nwindow = 1 min\nthreshold = 1 %\ntimeout = 30 min\n"
		"measure = 1 min\ntick = 1 s\n";
	char rpath[300], rdir[300], err[FR_ERRLEN];
	struct run_opts o = { 0 };
	struct run_outcome res;
	FILE *fp;
	int rc;

	/* In memory where there is a tmpfs: the store scenario creates and
	 * fsyncs a database some 10 000 times, minutes on a disk. */
	const char *tmp = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : getenv("TMPDIR");
	snprintf(dir, sizeof dir, "%s/allocfail.XXXXXX", tmp != NULL && *tmp ? tmp : "/tmp");
	if (mkdtemp(dir) == NULL) {
		perror("mkdtemp");
		return -1;
	}
	snprintf(rpath, sizeof rpath, "%s/r.ini", dir);
	snprintf(rdir, sizeof rdir, "%s/reports", dir);
	snprintf(report_db, sizeof report_db, "%s/report.db", dir);
	if ((fp = fopen(rpath, "w")) == NULL || fputs(recipe, fp) < 0 || fclose(fp) != 0) {
		perror(rpath);
		return -1;
	}
	o.recipe_path = rpath;
	o.db_path = report_db;
	o.report_dir = rdir;
	o.quiet = 1;
	if ((rc = run_test(&o, &res, err, sizeof err)) != RUN_OK) {
		fprintf(stderr, "setup: run_test: %d: %s\n", rc, err);
		return -1;
	}
	report_id = res.test_id;
	/* the reference reports, injection off */
	for (int f = REPORT_CSV; f <= REPORT_HTML; f++)
		if (sc_report((enum report_format)f, err, sizeof err) != 0) {
			fprintf(stderr, "setup: report: %s\n", err);
			return -1;
		}
	return 0;
}

static void
cleanup(void)
{
	char cmd[400];

	snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
	if (system(cmd) != 0)
		fprintf(stderr, "cleanup: %s failed\n", cmd);
}

int
main(int argc, char **argv)
{
	const char *only = getenv("FRACRIG_ALLOCFAIL_ONLY");
	int verbose = getenv("FRACRIG_ALLOCFAIL_VERBOSE") != NULL;
	int quick = tc_quick();
	const char *part_s = argc > 1 ? argv[1] : getenv("FRACRIG_ALLOCFAIL_PART");
	long part = 0, parts = 1;
	int failures = 0;

	setvbuf(stdout, NULL, _IOLBF, 0);     /* a timeout still shows how far it got */
	if (part_s != NULL && (sscanf(part_s, "%ld/%ld", &part, &parts) != 2 || parts < 1
			       || part < 0 || part >= parts)) {
		fprintf(stderr, "allocfail share %s: expected k/n with 0 <= k < n\n", part_s);
		return 2;
	}
	if (sqlite3_config(SQLITE_CONFIG_MALLOC, &sq_methods) != SQLITE_OK) {
		fprintf(stderr, "sqlite3_config(SQLITE_CONFIG_MALLOC) refused\n");
		return 1;
	}
	json_set_alloc_funcs(json_malloc, free);
	if (setup() < 0)
		return 1;
	for (size_t i = 0; i < sizeof scenarios / sizeof scenarios[0]; i++) {
		long n, runs, errors = 0, ok_anyway = 0;

		if (only != NULL && strcmp(only, scenarios[i].name) != 0)
			continue;
		for (n = 1, runs = 1;; runs++, n += quick && n >= QUICK_ALL ? 5 + runs % 7 : 1) {
			char err[FR_ERRLEN] = "";
			int rc;

			if ((runs - 1) % parts != part)
				continue;      /* another share's run */
			fail_at = n;
			n_alloc = 0;
			injected = 0;
			rc = scenarios[i].fn(err, sizeof err);
			fail_at = 0;
			if (verbose)
				printf("%s N=%ld: rc %d%s: %s\n", scenarios[i].name, n, rc,
				       injected ? "" : " (no failure)", err);
			/* A heap scan per run costs minutes over 10 000 runs: every
			 * LEAK_EVERY runs and at the end, which names a range of N (a
			 * leaked block stays leaked).  FRACRIG_ALLOCFAIL_ONLY and a
			 * LEAK_EVERY of 1 pin it down. */
			if ((runs % LEAK_EVERY == 0 || !injected) && leaked()) {
				printf("FAIL: %s: a leak after one of the %d runs up to allocation "
				       "%ld failed (last rc %d: %s)\n", scenarios[i].name,
				       LEAK_EVERY, n, rc, err);
				cleanup();
				return 1;
			}
			if (!injected) {
				if (rc != 0) {
					printf("FAIL: %s: fails with no allocation failing: %d: %s\n",
					       scenarios[i].name, rc, err);
					failures++;
				}
				break;
			}
			if (rc == 0) {
				ok_anyway++;
			} else {
				errors++;
				/* a report that is not the reference, or a part left on disk */
				if (strstr(err, "differs from the report") != NULL ||
				    strstr(err, "left a partial file") != NULL) {
					printf("FAIL: %s: allocation %ld failed: %s\n",
					       scenarios[i].name, n, err);
					failures++;
				} else if (err[0] == '\0') {
					printf("FAIL: %s: allocation %ld failed: error %d without a "
					       "message\n", scenarios[i].name, n, rc);
					failures++;
				}
			}
		}
		printf("%-8s %5ld allocations, %5ld failed: %ld runs ended in an error, "
		       "%ld recovered%s\n", scenarios[i].name, n_alloc, errors + ok_anyway, errors,
		       ok_anyway, HAVE_LSAN ? ", no leak (LSan)" : "");
	}
	cleanup();
	printf("%s\n", failures ? "FAILED" : "ok");
	return failures ? 1 : 0;
}
