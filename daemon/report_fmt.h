/* report_fmt.h -- the report formats as plug-ins: one ops table per format,
 * one file per format, and the report data every format writes from.
 * Private to the report module (report*.c and its tests); callers use
 * report.h.
 *
 * The shared part (report.c) loads a test's report data from the store
 * once, parses what a format asked for, hands the data to the format's
 * write function, and owns the atomic file write and the registry.  A
 * format only writes: it never opens a file or parses text itself, and it
 * reads the database only to stream a test's frames (below).
 *
 * Writing: write(d, n, out, err, errlen) puts tests d[0..n) on out (n is 1
 * unless the format sets `many`) and returns 0, or a negative FR_E* code
 * with a one-line err.  It must stream: a test's frames are read through a
 * cursor (store_frames_open on d->st), never loaded whole, so memory does
 * not grow with the test's length.  Every allocation failure is an error
 * (FR_ENOMEM), never a part of the report left out: on an error
 * report_write_file removes its temporary file and the target is
 * untouched.  A format checks ferror(out) before it returns 0.
 *
 * Adding a format:
 *   1. write daemon/report_NAME.c defining
 *          const struct report_fmt report_fmt_NAME = { 1, "name", ... };
 *      and list it in daemon/meson.build (the build cannot glob);
 *   2. add X(NAME) at the end of REPORT_FORMATS below: the registry line.
 * Nothing else names it: `fracrig report --format name` finds it by name
 * (report_format_parse), the "expected ..." messages list it, and its
 * position in the registry is its enum report_format value.  A constant in
 * report.h is needed only by C code that writes the format by itself (run.c
 * writes csv, json and html after every test); those four constants are
 * the first four registry positions, in this order. */
#ifndef FR_REPORT_FMT_H
#define FR_REPORT_FMT_H

#include <stdbool.h>
#include <stdio.h>
#include "store.h"
#include "scene.h"
#include "units.h"

struct recipe;
struct rigconf;

#define REPORT_MAX_WARN 5

/* The values of an INI text as written ("26 C", "scaled:60"), read once
 * by the loader with the project's one INI reader (conf_scan_text): for a
 * format that quotes what the operator typed rather than the SI number the
 * parser made of it.  Empty when the text is absent or does not read. */
struct report_asis {
	char  *pool;        /* n triples "section\0key\0value\0", in file order */
	size_t len, cap;    /* bytes used and allocated */
	size_t n;
};
/* The value of `key` in `[section]` (its first occurrence), "" if absent. */
const char *report_asis(const struct report_asis *a, const char *section, const char *key);

/* What a format asks the loader for besides the stored rows (ops.needs). */
enum {
	/* The test's recipe, rig config and (a simulated test) scene,
	 * parsed, and the values of their texts as written. */
	REPORT_NEEDS_SETUP = 1u << 0,
};

/* One stored test as a format sees it.  The rows are loaded whole (a few
 * per stage); the frames are not (stream them from st). */
struct report_data {
	struct store *st;             /* the store it came from, for frames */
	struct store_test test;
	struct store_stage *stages;
	struct store_result *results;
	struct store_event *events;
	size_t n_stages, n_results, n_events;

	/* REPORT_NEEDS_SETUP only; otherwise NULL and empty.  A text that
	 * does not parse is not an error of the report: its pointer is NULL
	 * and *_why says why in one line ("the stored recipe does not load
	 * (...)").  recipe and config come from the texts stored with the
	 * test; scene only for a simulated test with a scene file: from the
	 * stored copy, or (a database from before the copy was kept, then
	 * scene_from_disk is set) the file as it reads now. */
	const struct recipe *recipe;
	const struct rigconf *config;
	const struct scene *scene;
	const char *recipe_why, *config_why, *scene_why;
	int scene_from_disk;
	struct report_asis recipe_asis, config_asis;
	struct report_asis scene_asis;    /* the scene file's own text (not its base's) */
	void *parsed;                     /* the loader's; holds what the pointers point at */
};

/* A format.  Registered below; const and versioned like the drivers'. */
struct report_fmt {
	int version;                  /* 1 */
	const char *name;             /* --format NAME: "csv" */
	const char *extension;        /* of a file holding it: "csv" */
	const char *content_type;     /* MIME type with its charset */
	unsigned needs;               /* REPORT_NEEDS_* */
	bool many;                    /* takes 1..REPORT_MAX_TESTS tests (an overlay) */
	int (*write)(const struct report_data *d, size_t n, FILE *out,
		     char *err, size_t errlen);
};

/* The registry, in enum report_format order for the first four. */
#define REPORT_FORMATS(X) \
	X(csv) \
	X(json) \
	X(html) \
	X(samples)

#define REPORT_FMT_DECLARE(name) extern const struct report_fmt report_fmt_##name;
REPORT_FORMATS(REPORT_FMT_DECLARE)
#undef REPORT_FMT_DECLARE

/* The registered format at position i (an enum report_format), or NULL. */
const struct report_fmt *report_fmt_at(size_t i);

/* ---- shared by the formats (report.c) ---- */

/* One stage in report units (NaN: not measured), so that every format
 * shows the same number for the same quantity. */
struct stage_row {
	int idx;                      /* 0-based */
	const char *status;           /* stage status, NULL if no stage row */
	bool has_result;
	double stress_MPa, stress_psi, temp_C, flow_mLmin, dp_kPa, dp_sd_kPa;
	double visc_mPas, width_mm, wl_mm, wr_mm;
	double kw_um2cm, kw_mDft, k_D, unc_pct, k_unc_pct;
	double win_start_s, win_end_s, tas_h;
	const char *visc_source;
	int64_t samples;
	bool stable;
	unsigned flags;
	const char *warn[REPORT_MAX_WARN];
	size_t n_warn;
};

void row_fill(struct stage_row *w, const struct store_stage *s,
	      const struct store_result *r);
const struct store_result *report_result_of(const struct report_data *d, int idx);
const struct store_stage *report_stage_of(const struct report_data *d, int idx);
/* si in `unit` (a fixed unit name of the caller), NaN if not finite. */
double report_conv(double si, enum units_dim dim, const char *unit);
/* CSV fields (RFC 4180), each preceded by a comma: a quoted-if-needed
 * text (nothing for NULL), a number with sig significant digits (nothing
 * when not finite). */
void report_csv_text(FILE *out, const char *s);
void report_csv_num(FILE *out, double x, int sig);

/* Test id of the database as a report loads it: the rows, and what needs
 * asks for.  0, or a negative code with err (FR_ENOTFOUND: no such test;
 * FR_ENOMEM: out of memory, whatever was being parsed).  d is cleared on
 * failure; release a loaded one with report_data_clear (idempotent). */
int  report_data_load(struct store *st, int64_t id, unsigned needs,
		      struct report_data *d, char *err, size_t errlen);
void report_data_clear(struct report_data *d);

/* ---- report_sim.c: the virtual sample's model state ---- */

/* The model state of a simulated test, re-computed from its scene and
 * recipe (d->scene and d->recipe: REPORT_NEEDS_SETUP) on the continuum
 * tier (not measured: the store has no channel for either).  One entry per
 * stage that ran; profile is n x cells kg/m3 (row k: after stage k+1, at
 * the cell centres), NULL when nothing was retained. */
struct report_model {
	int n;                                  /* stages re-computed */
	int truncated;                          /* the recipe had more than SCENE_MAX_STAGES */
	int fines_in;                           /* a stage injected fines */
	int retained;                           /* some were retained */
	int cells;
	double length;                          /* m, the scene's L */
	double stress_MPa[SCENE_MAX_STAGES];
	double embed_um[SCENE_MAX_STAGES];      /* per face */
	double injection_s[SCENE_MAX_STAGES];   /* fines injected over [0, this) */
	double *profile;
	char scene[512];
};

/* 0 with m filled (release with report_model_clear), or a negative code
 * with `why` saying in one line why there is no model state (not a sim
 * test, "scene file X not readable (...)", the recipe does not load, ...);
 * m needs no clearing then.  FR_ENOMEM is out of memory, which a report
 * must treat as its own failure, not as a reason to leave the plots out. */
int  report_model_run(const struct report_data *d, struct report_model *m,
		      char *why, size_t len);
void report_model_clear(struct report_model *m);

#endif
