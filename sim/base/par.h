/* par.h -- a map over N indexed cases, spread over MPI ranks when the
 * program was started by mpirun or srun, and run in turn when it was not.
 *
 * A case is a function of its index alone (and of a context that every
 * rank built the same way from the same command line): it writes its whole
 * result to `out` and its messages to `err`, both private to the case, and
 * returns 0 or a negative error code.  par_map runs the cases on the ranks,
 * gathers every case's bytes on rank 0, and writes them there in index
 * order.  Two schedules:
 *   static   (the default) case i on rank i mod size, rank 0 included:
 *            neighbouring cases, which often cost alike, land on different
 *            ranks; no messages but the records.  Best when the cases cost
 *            about the same, and on few ranks.
 *   dynamic  (FRACSIM_SCHEDULE=dynamic) rank 0 runs no case: it hands the
 *            next index to whichever rank reports a result, and holds the
 *            records that come early until their turn.  Best for cases of
 *            very different cost on many ranks (one rank of N dispatches).
 * The schedule changes who runs what, never the bytes written.  So what rank 0 writes is the same,
 * byte for byte, with 1, 2 or N ranks, and the same as without MPI at all,
 * provided a case's bytes depend on its index only (seeds come from the
 * index, never from the rank or the clock).
 *
 * A case that fails does not stop the others: its `out` bytes are dropped
 * (the output holds whole results only), its `err` bytes are written
 * (on rank 0, in index order, to the map's err stream) followed by one
 * line "WHO: case I (of 0..N-1) failed: <reason>", and it is counted in
 * the result that every rank receives, so every rank returns the same exit
 * status.  A case that crashes the process (a signal) takes the MPI job
 * down with it; mpirun says which rank.
 *
 * Rules:
 *   - par_init first thing in main (before any output), par_finalize last;
 *     between them every rank runs the same code on the same arguments.
 *   - Only rank 0 writes to stdout: par_init points the other ranks'
 *     stdout at /dev/null, so a stray printf on a worker is dropped, not
 *     interleaved.  Their stderr stays (a crash report must be seen).
 *   - Every rank calls par_map with the same n, in the same order.
 *   - par_finalize(rc) returns the largest rc over the ranks, the one
 *     exit status of the job.
 *
 * MPI is used only when the build has it (meson -Dmpi, HAVE_MPI) and a
 * launcher started the process: OMPI_COMM_WORLD_SIZE (mpirun), PMIX_RANK
 * (srun --mpi=pmix) or PMI_SIZE (srun with PMI-2) is in the environment.
 * A plain `fracsim` never calls MPI_Init, so it needs no MPI run time and
 * pays no start-up.  (Started by srun -n N>1 with none of those, or by
 * mpirun with a build without MPI, each process runs every case:
 * par_init says so on stderr.)  FRACSIM_MPI=0 refuses MPI under a launcher (each rank
 * then runs the whole map, as N separate serial runs); FRACSIM_MPI=1 asks
 * for it without one (an OpenMPI singleton, size 1).  FRACSIM_PAR_TRACE
 * set: each case says on stderr which rank runs it (the tests' witness
 * that the cases did spread; not part of any record).
 *
 * Nothing here allocates beyond the cases' buffers; the functions return
 * 0 or a negative fr_err code. */
#ifndef FR_PAR_H
#define FR_PAR_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

/* One case: write the result to out, messages to err; 0 or negative. */
typedef int (*par_case_fn)(void *ctx, size_t index, FILE *out, FILE *err);

struct par_result {
	size_t cases;           /* n */
	size_t failed;          /* cases that returned < 0 */
	size_t first_failed;    /* its index; == cases when none failed */
};

/* Start MPI if a launcher started us (see above); argc/argv as main's.
 * Idempotent. */
int  par_init(int *argc, char ***argv);
int  par_rank(void);            /* 0 without MPI */
int  par_size(void);            /* 1 without MPI */
bool par_mpi(void);             /* MPI_Init was called */

/* Run cases 0..n-1 (see above).  On rank 0 their bytes go to out and
 * err in index order; elsewhere out/err are not touched.  *res is the same
 * on every rank.  Returns 0 when every case ran (failed or not), negative
 * when the map itself could not run (out of memory on rank 0). */
int  par_map(size_t n, par_case_fn fn, void *ctx, const char *who,
	     FILE *out, FILE *err, struct par_result *res);

/* par_map, and on rank 0 each(each_ctx, i, bytes, len) right after case
 * i's bytes are written to out (in index order, as they are written; not
 * for a failed case): a caller can show each result as it lands instead
 * of when the map ends.  each may be NULL (par_map). */
typedef void (*par_emit_fn)(void *ctx, size_t index, const void *bytes, size_t len);
int  par_map_each(size_t n, par_case_fn fn, void *ctx, const char *who, FILE *out,
		  FILE *err, struct par_result *res, par_emit_fn each, void *each_ctx);

/* The largest rc over the ranks (rc itself without MPI). */
int  par_agree(int rc);

/* par_agree(rc), then MPI_Finalize; returns the agreed rc. */
int  par_finalize(int rc);

#endif
