/* replay.h -- recorded tests, again: `fracrig replay` and `fracrig import`.
 *
 *   re-reduce (replay_reduce): every stage's measurement window is read back
 *     from the raw samples and reduced with the current method
 *     (REDUCE_METHOD); each result is added as a new result row tagged with
 *     that method; raw data is never touched.  n_same counts the stages
 *     whose new kw, k, dp and uncertainty equal the stored ones bit for bit.
 *   re-drive (replay_drive): a new test (named `as`, default "replay of
 *     test N") runs the live sequencer, safety and reduction on the recorded
 *     frames through the replay backend (drv_replay.c), with the recipe and
 *     rig config stored with the original; speed > 0 paces it at speed test
 *     seconds per wall second (else as fast as possible).  Then its results
 *     are compared with the original's (n_same as above).
 *   import (replay_import_csv): a CSV of a test recorded elsewhere -- a
 *     header "t (s),dp (kPa),flow (mL/min),..." naming channels with their
 *     units, then one row per tick at the recipe's tick -- is read twice.
 *     The first pass checks every cell (refused with file:line:column
 *     before anything is written, so bad input leaves no test row); the
 *     second streams the rows through the import backend (drv_replay.c) to
 *     the live sequencer, safety and reduction, which store them as the
 *     frames of ONE new test of backend "import", with its results.  The
 *     recording may have its own timeline (longer holds, its own ramps):
 *     the sequencer follows the measured stress, and the recorded set
 *     points are not checked.  A recording that ends in the unload (after
 *     the last stage was measured) is a complete test, the missing unload
 *     an event; one that ends before is aborted, naming the stage.
 *     Returns a RUN_* code (run.h): 0 completed, 1 aborted (the test row
 *     stays, with its reason), 2 bad input (no test row), 3 storage.
 *
 * The end of any recording is handled by replay_end_of_recording: in the
 * unload, the test completes (seq_end_unrecorded); before it, it aborts
 * naming the stage and the state.
 *
 * Other functions return 0 or a negative code with err.  The *_main
 * functions are the command-line verbs (exit codes as run.h's). */
#ifndef FR_REPLAY_H
#define FR_REPLAY_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include "rigconf.h"
#include "run.h"
#include "store.h"

int replay_reduce(struct store *st, int64_t id, size_t *n_stages, size_t *n_same,
		  char *err, size_t errlen);
int replay_drive(struct store *st, const struct rigconf *cur, int64_t id, const char *as,
		 double speed, int64_t *new_id, size_t *n_stages, size_t *n_same,
		 char *err, size_t errlen);
/* progress: a line per stage goes there (NULL: none); out: the test, its
 * tick count and report paths (run.h). */
int replay_import_csv(struct store *st, const struct rigconf *cur, const char *csv_path,
		      const char *recipe_path, const char *name, FILE *progress,
		      struct run_outcome *out, char *err, size_t errlen);

/* x's recording has no frame for the next tick (n_frames read). */
void replay_end_of_recording(struct run_ctx *x, int64_t n_frames);

int replay_main(int argc, char **argv);
int replay_import_main(int argc, char **argv);

#endif
