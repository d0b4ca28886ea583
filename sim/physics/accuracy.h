/* accuracy.h -- run time against error: the resolution ladders of
 * `fracsim bench accuracy`, the error of each rung against the scene's
 * reference answer, the Pareto front, the CSV they are written to, and the
 * table `[numerics] fidelity = auto` chooses a tier and resolution from.
 *
 * A rung (struct acc_case) is one run: a bench scene (etc/scenes/acc-*.ini),
 * a tier, and the settings that make its resolution ("numerics.cells=80;
 * numerics.cfl=0.9"), each a scene key set as the file would set it.  The
 * settings are whole: every knob the rung's tier reads is in them, so the
 * same string applied to another scene gives the same resolution (what auto
 * relies on).  A ladder is one knob stepped over a tier, the others held.
 *
 * The error of a rung is taken against its scene's reference, one run per
 * scene named in the output:
 *   exact      the closed form of the same model where it holds: the analytic
 *              tier at 2560 cells on the scenes whose injection sees a constant
 *              width and drag (its per-cell closed form is then exact, and the
 *              2560-cell midpoint sums are converged to 6 digits);
 *   converged  otherwise the finest run of the most resolved tier on that
 *              scene (the continuum at 2560 cells through the stage transients;
 *              the cfd-dem tier on its largest RVE for the grain scene);
 *   partial    one knob's ladder on a grain scene whose reference holds the
 *              other knobs where the tier is not converged (enum acc_ref).
 * Quantities, each the worst over the schedule's stages, in percent:
 *   conductivity  |kw - kw_ref| / kw_ref
 *   front         |x90 - x90_ref| / L  (the front in percent of the cell:
 *                 a front near the inlet has no useful relative error)
 *   embedment     |d - d_ref| / d_ref  (per face)
 * NaN when the quantity does not exist on that scene (no fines: no front).
 *
 * Ownership: every struct here is caller-owned plain data; acc_table_parse
 * allocates the rows it returns (acc_table_free releases them). */
#ifndef FR_ACCURACY_H
#define FR_ACCURACY_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>
#include "scene.h"

enum acc_q { ACC_K = 0, ACC_FRONT, ACC_EMBED, ACC_NQ };
#define ACC_ALL ((1u << ACC_NQ) - 1)

/* "conductivity", "front", "embedment" */
const char *acc_q_name(int q);

/* The quantities of a comma list ("conductivity, front"), as a mask of
 * 1 << enum acc_q.  0, or FR_EPARSE naming the word and what is expected. */
int acc_q_parse(const char *list, unsigned *mask, char *err, size_t errlen);
/* "conductivity, front, embedment" for a mask, into buf. */
void acc_q_list(unsigned mask, char *buf, size_t n);

/* ---- the ladders ---- */

/* PARTIAL: the scene's reference differs from its rungs in the ladder's
 * knob only, the tier's other knobs held where it is not converged (the
 * grid on an RVE of 12, the parcels on an RVE of 8): the error is that
 * knob's share, not the rung's whole error, so auto does not take it as
 * an estimate (acc_choose). */
enum acc_ref { ACC_REF_EXACT = 0, ACC_REF_CONVERGED, ACC_REF_SELF, ACC_REF_PARTIAL };

struct acc_case {
	char scene[48];         /* file name in the scenes directory */
	char tier[16];
	char knob[24];          /* the knob the ladder steps ("cells"), or "reference" */
	double value;
	char set[128];          /* whole settings, ';'-separated SECTION.KEY=VALUE */
	bool ref;               /* the scene's reference run */
	int ref_kind;           /* ACC_REF_EXACT or _CONVERGED: what the scene's reference is */
};

#define ACC_MAX_CASES 256

/* The bench's rungs, the reference of each scene first: --quick the
 * continuum-family ladders of a few seconds in all, else every tier.
 * Returns the number written (<= max). */
size_t acc_ladder(bool quick, struct acc_case *out, size_t max);

/* ---- one rung measured ---- */

struct acc_meas {
	int ok;                 /* 1: ran; 0: refused (why) */
	char why[200];
	int repeats, stages;    /* repeats: the runs timed, over every process */
	int procs;              /* the processes they ran in */
	double cpu_s;           /* median over the runs of one run's CPU time */
	double cpu_q1, cpu_q3;  /* its quartiles (the spread of the timing) */
	double wall_s;          /* median wall time */
	long rss_kb;            /* largest peak resident size of a repeat's process */
	double k[SCENE_MAX_STAGES], front[SCENE_MAX_STAGES], embed[SCENE_MAX_STAGES];
	double length;          /* m, the scene's L (for the front's error) */
};

/* A process runs its rung back to back until the runs have used
 * ACC_BATCH_CPU_S of CPU (at most ACC_BATCH_MAX runs): a continuum rung
 * takes 50 us, far below one time slice of another process, so one run
 * timed alone measures the machine, not the rung. */
#define ACC_BATCH_CPU_S 0.025
#define ACC_BATCH_MAX 512
/* A first run over this is the rung's only run (its median would cost
 * minutes; a run of seconds is not at the mercy of one time slice). */
#define ACC_SLOW_S 2.0

/* Load dir/c->scene, apply c->set, and run it on c->tier in `procs` forked
 * children (at least 1; each its own peak memory: getrusage of the child),
 * each running it back to back for ACC_BATCH_CPU_S of CPU time, each run
 * timed by its own CPU time (CLOCK_PROCESS_CPUTIME_ID) and wall time; the
 * median and quartiles are over every run of every child.  A rung whose
 * first run passes ACC_SLOW_S runs once.  Every run of a rung must give the
 * same outputs to the bit, else it is refused as not repeatable.  A grain
 * tier's first run that stored a pack in the pack cache (it made and
 * closed its pack: a one-off per pack and machine, not the run's cost) is
 * not timed, and the rung runs again.  Returns
 * 0 with m->ok = 0 and m->why when the scene or the run is refused;
 * negative only when no child could be made. */
int acc_measure(const char *dir, const struct acc_case *c, int procs,
		struct acc_meas *m);

/* The q-quantile (0..1) of n sorted values, linear between order
 * statistics (the median at 0.5, the quartiles at 0.25 and 0.75). */
double acc_quantile(const double *sorted, size_t n, double q);

/* ---- rows: errors, Pareto, CSV ---- */

struct acc_row {
	char scene[48], tier[16], knob[24], set[128];
	double value;
	int ref_kind;           /* ACC_REF_*: SELF for the reference row */
	char ref[160];          /* the reference run: "analytic numerics.cells=2560" */
	int ok;
	char status[200];       /* "ok" or why it was refused (no commas) */
	int repeats;            /* the runs timed */
	double cpu_s, ms_stage, wall_s;
	double cpu_q1_s, cpu_q3_s;      /* the quartiles of one run's CPU time */
	long rss_kb;
	double k, front, embed; /* last stage: um2.cm, fraction of L, um */
	double err[ACC_NQ];     /* percent; NaN: not measured */
	bool pareto[ACC_NQ];
};

/* Rows from the measured cases (m[i] of c[i]): the errors against each
 * scene's reference case, then the Pareto marks.  rows has room for n. */
void acc_rows(const struct acc_case *c, const struct acc_meas *m, size_t n,
	      struct acc_row *rows);

/* Mark, per scene and quantity, the rows no other row of the scene beats on
 * both CPU time and error (equal on one and better on the other counts as
 * beating).  Rows without the quantity, refused rows and the reference row
 * are never on the front. */
void acc_pareto(struct acc_row *rows, size_t n);

/* The CSV: a header line, then one line per row (the columns of
 * acc_table_parse).  Returns 0 or FR_EIO. */
int acc_csv_write(FILE *f, const struct acc_row *rows, size_t n);

/* ---- the table auto chooses from ---- */

struct acc_table {
	char source[256];       /* the file it came from */
	struct acc_row *row;
	size_t n;
};

/* Parse acc_csv_write's text (len bytes; name for messages).  0, or
 * FR_EPARSE "name:line: ..." / FR_ENOMEM. */
int  acc_table_parse(const char *name, const char *text, size_t len,
		     struct acc_table *t, char *err, size_t errlen);
void acc_table_free(struct acc_table *t);

/* The table compiled into the program from tests/bench/results/accuracy.csv
 * at build time (parsed once; never NULL, possibly empty). */
const struct acc_table *acc_table_builtin(void);

struct acc_choice {
	char tier[16], set[128];
	double est[ACC_NQ];     /* percent: the worst over the table's scenes */
	double ms_stage;        /* the worst CPU ms per stage over them */
	int scenes;             /* how many of the table's scenes it ran on */
};

/* The cheapest (tier, settings) whose every row's error is below tol_pct
 * for each quantity of mask.  Rows whose settings differ only in
 * grains.seed (the packs of one RVE size) are one candidate, its estimate
 * the worst of its packs and its cost the dearest.  Reference rows (their
 * error is 0 by definition), refused rows and partial rows (one knob's
 * share of the error, ACC_REF_PARTIAL) are not evidence; a rung without a
 * quantity asked for cannot meet it, nor can a rung that did not run on
 * every scene its tier has evidence on.  skip_scene (or NULL): leave that
 * scene's rows out (the bench's leave-one-out check).  0; FR_ERANGE when
 * no rung meets it, with "no rung ... the best: TIER SETTINGS at X %" in
 * err (FR_ENOTFOUND and "the table ... is empty" when it holds no rung). */
int acc_choose(const struct acc_table *t, double tol_pct, unsigned mask,
	       const char *skip_scene, struct acc_choice *ch, char *err, size_t errlen);

/* Apply a choice's settings and tier to a scene (scene_set for each
 * setting, fidelity to the tier's index).  0, or the scene's error. */
int acc_apply(struct scene *s, const struct acc_choice *ch, char *err, size_t errlen);

/* One line: "continuum numerics.cells=80;numerics.cfl=0.9: estimate
 * conductivity 0.05 %, front 1.1 % (worst of 3 scenes), 0.41 ms per stage;
 * from FILE". */
void acc_choice_text(const struct acc_choice *ch, unsigned mask, const char *source,
		     char *buf, size_t n);

/* ---- the table printed, and the goals (accuracy_goals.c) ---- */

/* The worst of a row's measured errors (percent; 0 when none is). */
double acc_row_worst(const struct acc_row *r);

/* The rows as the bench prints them, a table per scene, to out. */
void acc_print(FILE *out, const struct acc_row *rows, size_t n);

/* The observed order of a ladder: the least-squares slope p of log e
 * against log h over the points with h > 0 and e > 0 (e = C h^p), and r2,
 * the share of log e's variance the line explains (1: a clean power law).
 * Returns the points used; *order and *r2 are NaN below 2 points (or
 * with one h). */
int acc_order_fit(const double *h, const double *e, int n, double *order, double *r2);

/* The three goals the bench must show, judged on the rows and printed to
 * out, each with its figures and PASS or MISS:
 *   1  the continuum within 1 % of the reference in under 10 ms per stage;
 *   2  auto at 2 % (chosen from the other scenes' rows: leave one out)
 *      within 2 % of the reference at no more than 1/10 of its median
 *      CPU time;
 *   3  (grains: the grain tiers were run) each cfd-dem ladder's error
 *      non-increasing coarse to fine and the finest below the coarsest,
 *      the rows of one value (the packs of several seeds) taken as their
 *      RMS, with the observed order and its fit.
 * Returns a mask of the goals that pass (bit g-1 for goal g). */
unsigned acc_goals(FILE *out, const struct acc_row *rows, size_t n, bool grains);

#endif
