/* vtable.h -- the table `fracsim validate` prints: one row per case of the
 * paper's targets, kept so that a tier's rows can be printed beside the
 * continuum tier's.
 *
 * A row is a case ("10 % fines, 27 MPa: kw / fines-free"), what the tier
 * gave (model, as printed, and val, the number the difference is taken
 * of), the target and tolerance, and the trend: dir the sign the tier
 * gives, paper the sign the paper states (0: none).  A row passes when on
 * target and, if the paper states a trend, with its sign.  A run the tier
 * refused is one failing row of its own (its case names the scene run,
 * its model "run refused (stderr)") in place of the target's rows; the
 * targets after it still print theirs.
 *
 * Beside the continuum (vt_print with cont): each line shows each tier's
 * own outcome.  A tier's row is paired with the continuum's row of the
 * same id and case; failing that (a refused run stands where the other
 * tier has the target's cases, or a tier words a case its own way), with
 * the first continuum row of the same id that answers no case of the
 * tier's, and the difference is then not taken ("-"): the two rows are not
 * one case.  The continuum's rows left over are printed after the tier's
 * rows of their id, the tier's column "(not run)".  A line's direction
 * and result are the tier's ("-" on a continuum-only line).
 *
 * No allocation; rows past VT_MAX_ROWS are dropped. */
#ifndef FR_VTABLE_H
#define FR_VTABLE_H

#include <stdbool.h>
#include <stdio.h>

#define VT_MAX_ROWS 32

struct vrow {
	const char *id;         /* "V1" (a string that outlives the table) */
	char what[64], model[64], target[32], tol[16], trend[32];
	double val;
	int dir, paper;
	bool pass, na;
	bool two;               /* trend holds two signs already (V3) */
};

struct vtable {
	int fails, rows, na;
	struct vrow row[VT_MAX_ROWS];
};

/* Record a row (trend may be NULL: none). */
void vt_row(struct vtable *t, const char *id, const char *what, const char *model,
	    const char *target, const char *tol, bool pass, double val, const char *trend,
	    int dir, int paper);
/* A row the tier cannot answer: a fines row on a tier without fines
 * (neither passes nor fails). */
void vt_na_row(struct vtable *t, const char *id, const char *what, const char *target,
	       const char *tol);
/* A run the tier refused, standing for the target id's rows: `what`
 * names the scene run. */
void vt_refused(struct vtable *t, const char *id, const char *what);

/* The table of tier's rows t into f, beside the continuum's cont (NULL:
 * alone), then the summary: the rows, the failed, the n/a, and the
 * directions as the paper's. */
void vt_print(FILE *f, const char *tier, const struct vtable *t, const struct vtable *cont);

#endif
