/* replay_cli.c -- CSV import of a recorded test, and the `fracrig replay`
 * and `fracrig import` verbs. */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "config.h"
#include "drv_replay.h"
#include "err.h"
#include "fileio.h"
#include "log.h"
#include "recipe.h"
#include "replay.h"
#include "run.h"
#include "safety.h"
#include "seq.h"
#include "units.h"
#include "util.h"

#define CSV_LINE  8192
#define CSV_CELLS (CH_COUNT + 2)   /* a row may have one cell too many */

/* One header cell "name (unit)" or "name [unit]": the channel (or -2 for
 * the time column) and the affine map to SI, si = a + b x (temperatures in
 * C or F are affine; everything else has a = 0). */
struct col {
	int    ch;
	double a, b;
	char   name[48];
};

/* The CSV being read: its header, and one row of look-ahead, so that the
 * import loop knows the recording has ended before it asks for a frame. */
struct csv_src {
	FILE         *fp;
	const char   *path;
	struct col    cols[CH_COUNT + 1];
	size_t        ncol;
	long          lineno;
	int64_t       rows;           /* data rows read */
	double        tick;           /* s, the recipe's */
	struct frame  cur;
	int           have, eof;
};

/* A CSV cell's text: trimmed, then one pair of enclosing quotes dropped. */
static char *
cell_text(char *s)
{
	size_t n;

	s = fr_trim(s);
	n = strlen(s);
	if (n >= 2 && s[0] == '"' && s[n - 1] == '"') {
		s[n - 1] = '\0';
		s++;
	}
	return s;
}

/* Split a line into its cells, in place, at every comma outside double
 * quotes.  An empty cell is a cell ("1,,3" has three), which strtok would
 * have merged away, shifting every later value into the wrong channel.
 * pos[i] is the 1-based character column where cell i begins.  Returns the
 * number of cells; only the first max are stored. */
static size_t
split_cells(char *line, char **cell, size_t *pos, size_t max)
{
	size_t n = 0;
	int quoted = 0;
	char *p = line, *start = line;

	for (;; p++) {
		if (*p == '"')
			quoted = !quoted;
		if ((*p == ',' && !quoted) || *p == '\0' || *p == '\n' || *p == '\r') {
			int end = *p != ',';
			*p = '\0';
			if (n < max) {
				cell[n] = start;
				pos[n] = (size_t)(start - line) + 1;
			}
			n++;
			if (end)
				return n;
			start = p + 1;
		}
	}
}

static int
parse_col(char *cell, size_t i, size_t pos, const char *path, struct col *c,
	  char *err, size_t errlen)
{
	char *name = cell_text(cell), *open = strpbrk(name, "(["), unit[64] = "", q[96], why[FR_ERRLEN];
	enum units_dim dim;
	double zero, one;

	if (open != NULL) {
		char *close = strpbrk(open, ")]");
		if (close == NULL || (size_t)(close - open - 1) >= sizeof unit) {
			snprintf(err, errlen, "%s:1:%zu: column %zu '%s': expected 'name (unit)'", path,
				 pos, i + 1, name);
			return FR_EPARSE;
		}
		memcpy(unit, open + 1, (size_t)(close - open - 1));
		unit[close - open - 1] = '\0';
		*open = '\0';
		name = cell_text(name);
	}
	snprintf(c->name, sizeof c->name, "%s", name);
	if (i == 0) {
		if (strcmp(name, "t") != 0 && strcmp(name, "time") != 0) {
			snprintf(err, errlen, "%s:1:%zu: column 1 '%s': expected the time, 't (s)'",
				 path, pos, name);
			return FR_EPARSE;
		}
		c->ch = -2;
		dim = UNITS_TIME;
	} else {
		int ch = chan_by_name(name);
		if (ch < 0) {
			snprintf(err, errlen, "%s:1:%zu: column %zu '%s': not a channel (expected stress, dp, "
				 "flow, temp, width_l, ... as in the channel table)", path, pos, i + 1, name);
			return FR_ENOTFOUND;
		}
		c->ch = ch;
		dim = chan_info((enum chan)ch)->dim;
	}
	if (dim == UNITS_NONE) {
		c->a = 0;
		c->b = 1;
		return 0;
	}
	if (unit[0] == '\0') {
		snprintf(err, errlen, "%s:1:%zu: column %zu '%s': no unit (expected e.g. '%s (%s)')", path,
			 pos, i + 1, name, name, units_dim_name(dim));
		return FR_EUNIT;
	}
	snprintf(q, sizeof q, "0 %s", unit);
	if (units_parse(q, dim, &zero, why, sizeof why) < 0)
		goto bad_unit;
	snprintf(q, sizeof q, "1 %s", unit);
	if (units_parse(q, dim, &one, why, sizeof why) < 0)
		goto bad_unit;
	c->a = zero;
	c->b = one - zero;
	return 0;
bad_unit:
	snprintf(err, errlen, "%s:1:%zu: column %zu '%s (%s)': %s", path, pos, i + 1, name, unit, why);
	return FR_EUNIT;
}

static int
parse_header(char *line, const char *path, struct col *cols, size_t *ncol,
	     char *err, size_t errlen)
{
	char *cell[CSV_CELLS];
	size_t pos[CSV_CELLS], n = split_cells(line, cell, pos, CSV_CELLS);
	int rc;

	*ncol = 0;
	if (n > CH_COUNT + 1) {
		snprintf(err, errlen, "%s:1:%zu: %zu columns: more than the time and the %d channels",
			 path, n > CSV_CELLS ? pos[CSV_CELLS - 1] : pos[n - 1], n, (int)CH_COUNT);
		return FR_EPARSE;
	}
	for (size_t i = 0; i < n; i++) {
		if ((rc = parse_col(cell[i], i, pos[i], path, &cols[i], err, errlen)) < 0)
			return rc;
		for (size_t j = 0; j < i; j++)
			if (cols[j].ch == cols[i].ch) {
				snprintf(err, errlen, "%s:1:%zu: column %zu '%s': the same channel as "
					 "column %zu", path, pos[i], i + 1, cols[i].name, j + 1);
				return FR_EPARSE;
			}
	}
	*ncol = n;
	return 0;
}

static int
parse_row(char *line, long lineno, const char *path, const struct col *cols, size_t ncol,
	  struct frame *f, char *err, size_t errlen)
{
	char *cell[CSV_CELLS];
	size_t pos[CSV_CELLS], len = strcspn(line, "\r\n"), n;

	n = split_cells(line, cell, pos, CSV_CELLS);
	if (n != ncol) {
		/* Where it goes wrong: the first cell too many, or the end of
		 * the line for one too few. */
		size_t at = n > ncol ? pos[ncol] : len + 1;
		snprintf(err, errlen, "%s:%ld:%zu: %zu cells, expected %zu (one per header column; "
			 "an empty cell is no reading)", path, lineno, at, n, ncol);
		return FR_EPARSE;
	}
	for (int k = 0; k < CH_COUNT; k++)
		f->v[k] = NAN;
	f->t = NAN;
	for (size_t i = 0; i < n; i++) {
		char *s = cell_text(cell[i]), *end;
		double x;
		if (*s == '\0') {
			if (cols[i].ch == -2) {
				snprintf(err, errlen, "%s:%ld:%zu: the time is empty (expected a number)",
					 path, lineno, pos[i]);
				return FR_EPARSE;
			}
			continue;       /* an empty cell: no reading */
		}
		errno = 0;
		x = strtod(s, &end);
		if (errno != 0 || *end != '\0' || !isfinite(x)) {
			snprintf(err, errlen, "%s:%ld:%zu: column %zu '%s' = '%.40s': expected a number "
				 "(an empty cell is no reading)", path, lineno, pos[i], i + 1, cols[i].name, s);
			return FR_EPARSE;
		}
		/* A finite cell can still overflow in SI units (1e308 kPa):
		 * an infinity is no reading, never a value for the reduction. */
		x = cols[i].a + cols[i].b * x;
		if (!isfinite(x)) {
			snprintf(err, errlen, "%s:%ld:%zu: column %zu '%s' = '%.40s': out of range "
				 "(not a finite number in SI units)", path, lineno, pos[i], i + 1,
				 cols[i].name, s);
			return FR_EPARSE;
		}
		if (cols[i].ch == -2)
			f->t = x;
		else
			f->v[cols[i].ch] = x;
	}
	return 0;
}

static int
csv_open(struct csv_src *s, const char *path, double tick, char *err, size_t errlen)
{
	char line[CSV_LINE];
	int rc;

	memset(s, 0, sizeof *s);
	s->path = path;
	s->tick = tick;

	/* a FIFO or /dev/zero would never end: refused before a read */
	if ((s->fp = fio_fopen_regular(path, "a CSV recording", &rc, err, errlen)) == NULL)
		return rc == FR_ENOTFOUND ? FR_EIO : rc;
	s->lineno = 1;
	if (fgets(line, sizeof line, s->fp) == NULL) {
		snprintf(err, errlen, "%s: empty (expected a header 't (s),dp (kPa),...')", path);
		return FR_EPARSE;
	}
	return parse_header(line, path, s->cols, &s->ncol, err, errlen);
}

static void
csv_close(struct csv_src *s)
{
	if (s->fp != NULL)
		fclose(s->fp);
	s->fp = NULL;
}

/* Read the next data row into s->cur unless one is waiting (s->have) or the
 * file has ended (s->eof).  Every row must be on the recipe's tick grid. */
static int
csv_fill(struct csv_src *s, char *err, size_t errlen)
{
	char line[CSV_LINE];
	int rc;

	while (!s->have && !s->eof) {
		if (fgets(line, sizeof line, s->fp) == NULL) {
			if (ferror(s->fp)) {
				snprintf(err, errlen, "%s:%ld: %s", s->path, s->lineno + 1, strerror(errno));
				return FR_EIO;
			}
			s->eof = 1;
			break;
		}
		s->lineno++;
		if (strchr(line, '\n') == NULL && !feof(s->fp)) {
			snprintf(err, errlen, "%s:%ld:%d: line longer than %d characters", s->path,
				 s->lineno, CSV_LINE - 1, CSV_LINE - 1);
			return FR_EPARSE;
		}
		if (cell_text(line)[0] == '\0')
			continue;
		if ((rc = parse_row(line, s->lineno, s->path, s->cols, s->ncol, &s->cur, err, errlen)) < 0)
			return rc;
		if (fabs(s->cur.t - (double)s->rows * s->tick) > 1e-6 * fmax(1, s->cur.t)) {
			snprintf(err, errlen, "%s:%ld:1: t = %.9g s: expected %.9g s (one row per "
				 "recipe tick of %g s, from 0)", s->path, s->lineno, s->cur.t,
				 (double)s->rows * s->tick, s->tick);
			return FR_ERANGE;
		}
		s->rows++;
		s->have = 1;
	}
	return 0;
}

/* The import backend's reader (driver.h import_next). */
static int
csv_next(void *ctx, struct frame *out, char *err, size_t errlen)
{
	struct csv_src *s = ctx;
	int rc;

	if ((rc = csv_fill(s, err, errlen)) < 0)
		return rc;
	if (!s->have)
		return 0;
	*out = s->cur;
	s->have = 0;
	return 1;
}

struct progress {
	FILE *fp;
};

static void
on_stage(void *user, const struct store_stage *st, const struct store_result *r, size_t n)
{
	const struct progress *p = user;
	double mpa, kw_um, kw_md, dp_kpa;

	if (p->fp == NULL)
		return;
	units_to(st->stress_target, UNITS_PRESSURE, "MPa", &mpa);
	if (r == NULL) {
		fprintf(p->fp, "stage %d/%zu  %5.1f MPa  %s: no result\n", st->idx + 1, n, mpa, st->status);
		return;
	}
	units_to(r->conductivity, UNITS_CONDUCTIVITY, "um2.cm", &kw_um);
	units_to(r->conductivity, UNITS_CONDUCTIVITY, "mD.ft", &kw_md);
	units_to(r->dp, UNITS_PRESSURE, "kPa", &dp_kpa);
	fprintf(p->fp, "stage %d/%zu  %5.1f MPa  dp %8.3f kPa  kw %8.2f um2.cm (%8.1f mD.ft)  +-%.1f%%  "
		"%s at %.2f h\n", st->idx + 1, n, mpa, dp_kpa, kw_um, kw_md, r->uncertainty_pct,
		st->status, r->window_end / 3600.0);
	fflush(p->fp);
}

int
replay_import_csv(struct store *st, const struct rigconf *cur, const char *csv_path,
		  const char *recipe_path, const char *name, FILE *progress,
		  struct run_outcome *out, char *err, size_t errlen)
{
	struct recipe r = { 0 };
	struct rigconf c = *cur;        /* shallow: cur owns the text */
	struct csv_src src = { 0 };
	struct run_ctx x = { 0 };
	struct drv *d = NULL;
	struct drv_import_conf ic = { .next = csv_next, .ctx = &src };
	struct drv_config dc = { .conf = &ic };
	struct progress prog = { progress };
	int64_t rows;
	int rc, code = RUN_BADINPUT;

	memset(out, 0, sizeof *out);
	/* Everything is input until the whole file has been read once: bad
	 * input never leaves a test row. */
	if ((rc = recipe_load(&r, recipe_path, err, errlen)) < 0)
		goto out;
	c.clock = CLOCK_VIRTUAL;        /* as fast as the rows can be read */
	c.clock_scale = 1;
	if ((rc = safety_check_recipe(&c, &r, err, errlen)) < 0)
		goto out;
	if ((rc = csv_open(&src, csv_path, r.tick, err, errlen)) < 0)
		goto out;
	do
		src.have = 0;
	while ((rc = csv_fill(&src, err, errlen)) == 0 && !src.eof);
	if (rc < 0)
		goto out;
	if ((rows = src.rows) == 0) {
		snprintf(err, errlen, "%s: no data rows", csv_path);
		goto out;
	}
	csv_close(&src);
	if ((rc = csv_open(&src, csv_path, r.tick, err, errlen)) < 0)
		goto out;
	if (drv_open(&d, "import", &dc, err, errlen) < 0)
		goto out;

	/* One test: the sequencer stores every row it reads as a frame (its
	 * commit interval is the virtual clock's, run_commit_interval). */
	code = run_ctx_start(&x, &c, st, &r, d, name, err, errlen);
	d = NULL;               /* x owns it, even on failure */
	out->test_id = x.test_id;
	if (code != 0)
		goto out;
	(void)store_event(st, x.test_id, 0, "info", "import", "imported from %.200s (%lld rows, "
			  "%zu columns)", csv_path, (long long)rows, src.ncol);
	seq_on_stage(x.q, on_stage, &prog);
	while (!run_ctx_ended(&x)) {
		if ((rc = csv_fill(&src, err, errlen)) < 0) {
			seq_abort(x.q, clock_now(&x.clk), err);
			break;
		}
		if (src.eof) {
			replay_end_of_recording(&x, src.rows);
			break;
		}
		(void)run_ctx_step(&x, 1);
	}
	if (seq_state(x.q) == SEQ_DONE && csv_fill(&src, err, errlen) == 0 && src.have)
		(void)store_event(st, x.test_id, clock_now(&x.clk), "info", "import",
				  "the test was complete at row %lld of %lld; the rows after it are not imported",
				  (long long)seq_ticks(x.q), (long long)rows);
	code = run_ctx_finish(&x, NULL, NULL, out, err, errlen);
out:
	csv_close(&src);
	run_ctx_clear(&x);
	drv_close(d);
	recipe_clear(&r);
	return code;
}

struct ropts {
	const char *db, *config, *as;
	int reduce_only;
	double speed;
};

static int
open_db(const struct ropts *o, struct rigconf *c, struct store **st)
{
	char err[FR_ERRLEN];

	if (rigconf_load(c, o->config != NULL ? o->config : "etc/fracrig.conf", err, sizeof err) < 0) {
		log_msg(LOG_ERR, "%s", err);
		return RUN_BADINPUT;
	}
	if (o->db != NULL)
		snprintf(c->db_path, sizeof c->db_path, "%s", o->db);
	if (store_open(st, c->db_path, err, sizeof err) < 0) {
		log_msg(LOG_ERR, "%s", err);
		return RUN_IOERR;
	}
	return 0;
}

static int
parse_ropts(int argc, char **argv, struct ropts *o)
{
	static const struct option longopts[] = {
		{ "db",          required_argument, NULL, 'd' },
		{ "config",      required_argument, NULL, 'c' },
		{ "as",          required_argument, NULL, 'a' },
		{ "speed",       required_argument, NULL, 's' },
		{ "reduce-only", no_argument,       NULL, 'r' },
		{ NULL, 0, NULL, 0 }
	};
	char *end;
	int ch;

	opterr = 0;
	optind = 1;
	while ((ch = getopt_long(argc, argv, "d:c:a:s:r", longopts, NULL)) != -1) {
		switch (ch) {
		case 'd': o->db = optarg; break;
		case 'c': o->config = optarg; break;
		case 'a': o->as = optarg; break;
		case 'r': o->reduce_only = 1; break;
		case 's':
			errno = 0;
			o->speed = strtod(optarg, &end);
			if (errno != 0 || *end != '\0' || !(o->speed > 0) || !isfinite(o->speed)) {
				log_msg(LOG_ERR, "--speed '%s': expected a number > 0 (test s per wall s)", optarg);
				return -1;
			}
			break;
		default:
			log_msg(LOG_ERR, "unknown or incomplete option '%s'", argv[optind - 1]);
			return -1;
		}
	}
	return optind;
}

/* Exit codes as run's: no such test, or a stored recipe or config that no
 * longer loads, is bad input (2); the database is 3. */
static int
replay_exit(int rc)
{
	return rc == FR_ENOTFOUND || rc == FR_EPARSE || rc == FR_EUNIT || rc == FR_ERANGE ||
	       rc == FR_EMISSING || rc == FR_EINVAL ? RUN_BADINPUT : RUN_IOERR;
}

static int
drive_and_print(struct store *st, const struct rigconf *c, int64_t id, const struct ropts *o)
{
	char err[FR_ERRLEN];
	size_t n = 0, same = 0;
	int64_t nid;
	int rc;

	rc = replay_drive(st, c, id, o->as, o->speed, &nid, &n, &same, err, sizeof err);
	if (rc < 0) {
		log_msg(LOG_ERR, "replay of test %lld: %s", (long long)id, err);
		return rc == FR_EABORT ? RUN_INCOMPLETE : replay_exit(rc);
	}
	printf("test %lld: replay of test %lld, %zu stages; %zu of %zu results identical to the last digit\n",
	       (long long)nid, (long long)id, n, same, n);
	return same == n ? RUN_OK : RUN_INCOMPLETE;
}

int
replay_main(int argc, char **argv)
{
	struct ropts o = { 0 };
	struct rigconf c = { 0 };
	struct store *st = NULL;
	char err[FR_ERRLEN], *end;
	int64_t id = 0;
	size_t n, same;
	int i, code;

	if ((i = parse_ropts(argc, argv, &o)) < 0 || argc - i != 1) {
		if (i >= 0)
			log_msg(LOG_ERR, "replay: expected one TEST id, or 'last'");
		return RUN_BADINPUT;
	}
	if ((code = open_db(&o, &c, &st)) != 0)
		goto out;
	errno = 0;
	if (strcmp(argv[i], "last") == 0 ? store_test_last(st, &id) < 0 :
	    ((id = strtoll(argv[i], &end, 10)), errno != 0 || *end != '\0' || id <= 0)) {
		log_msg(LOG_ERR, "replay: TEST '%s': expected a test id (see 'fracrig tests') or 'last'", argv[i]);
		code = RUN_BADINPUT;
		goto out;
	}
	if (!o.reduce_only) {
		code = drive_and_print(st, &c, id, &o);
		goto out;
	}
	if ((code = replay_reduce(st, id, &n, &same, err, sizeof err)) < 0) {
		log_msg(LOG_ERR, "replay of test %lld: %s", (long long)id, err);
		code = replay_exit(code);
		goto out;
	}
	printf("test %lld: re-reduced %zu stages from the raw samples; %zu identical to the last digit\n",
	       (long long)id, n, same);
	code = same == n ? RUN_OK : RUN_INCOMPLETE;
out:
	store_close(st);
	rigconf_clear(&c);
	return code;
}

int
replay_import_main(int argc, char **argv)
{
	struct ropts o = { 0 };
	struct rigconf c = { 0 };
	struct store *st = NULL;
	struct run_outcome out;
	char err[FR_ERRLEN];
	int i, code;

	if ((i = parse_ropts(argc, argv, &o)) < 0 || argc - i != 2) {
		if (i >= 0)
			log_msg(LOG_ERR, "import: expected a CSV file and a RECIPE file");
		return RUN_BADINPUT;
	}
	if (o.reduce_only || o.speed > 0) {
		log_msg(LOG_ERR, "import: --reduce-only and --speed are replay's options "
			"(an import runs as fast as the rows are read)");
		return RUN_BADINPUT;
	}
	if ((code = open_db(&o, &c, &st)) != 0)
		goto out;
	code = replay_import_csv(st, &c, argv[i], argv[i + 1], o.as, stdout, &out, err, sizeof err);
	if (code == RUN_BADINPUT) {
		log_msg(LOG_ERR, "import: %s", err);
		goto out;
	}
	if (code != RUN_OK) {
		log_msg(LOG_ERR, "import of %s: %s", argv[i], err);
		goto out;
	}
	printf("test %lld completed: imported from %s, %lld frames\n", (long long)out.test_id,
	       argv[i], (long long)out.ticks);
	printf("report:   %s\nreport:   %s\nreport:   %s\n", out.json_path, out.csv_path, out.html_path);
out:
	store_close(st);
	rigconf_clear(&c);
	return code;
}
