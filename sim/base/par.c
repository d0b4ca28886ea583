/* par.c -- the case map of par.h: run, gather on rank 0, write in order.
 *
 * Each case writes into two memory streams (open_memstream), so its bytes
 * are a record that can be written here or sent to rank 0 unchanged.  Rank
 * 0 walks the indices in order: it runs its own cases (i mod size == 0) as
 * it reaches them and receives the others' from their owners, whose
 * records arrive in the order they were sent (MPI does not let two
 * messages of one sender and tag overtake each other).  The workers send
 * with MPI_Isend and keep each record until the sends complete, so a
 * worker runs ahead of rank 0 instead of waiting in lock step.
 *
 * Built without MPI (HAVE_MPI 0), or run without a launcher, the same walk
 * runs every case on the one process: the serial output is the same code
 * path as rank 0's. */
#include <errno.h>
#include <limits.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "config.h"
#include "err.h"
#include "par.h"
#if HAVE_MPI
#include <mpi.h>
#endif

static struct {
	bool init, mpi, trace;
	int rank, size;
#if HAVE_MPI
	MPI_Comm comm;          /* a duplicate of WORLD: our tags meet no one else's */
#endif
} g = { .rank = 0, .size = 1 };

/* One case's result. */
struct rec {
	int status;
	char *out, *err;
	size_t nout, nerr;
#if HAVE_MPI
	int64_t hdr[4];         /* index, status, nout, nerr: what is sent first */
	MPI_Request req[3];
#endif
};

#if HAVE_MPI
enum { TAG_HDR = 1, TAG_OUT = 2, TAG_ERR = 3, TAG_NEXT = 4 };

/* Started by a launcher, as each of them says it in the environment. */
static bool
launched(void)
{
	static const char *const vars[] = { "OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE" };
	const char *f = getenv("FRACSIM_MPI");

	if (f != NULL && strcmp(f, "0") == 0)
		return false;
	if (f != NULL && strcmp(f, "1") == 0)
		return true;
	for (size_t i = 0; i < sizeof(vars) / sizeof(vars[0]); i++)
		if (getenv(vars[i]) != NULL)
			return true;
	return false;
}
#endif

/* Several processes that no MPI joined: srun -n N without an MPI plugin,
 * or mpirun with a build that has no MPI.  Each would run the whole map
 * and write it all; say so, on each (there is no rank 0 to leave it to). */
static void
alone(void)
{
	const char *n = getenv("SLURM_NTASKS"), *id = getenv("SLURM_PROCID");
	const char *mn = getenv("OMPI_COMM_WORLD_SIZE"), *mid = getenv("OMPI_COMM_WORLD_RANK");

	if (!HAVE_MPI && mn != NULL && atoi(mn) > 1)
		fprintf(stderr, "par: rank %s of %s under mpirun, but this build has no MPI "
			"(-Dmpi): this rank runs every case\n", mid != NULL ? mid : "?", mn);
	else if (n != NULL && atoi(n) > 1)
		fprintf(stderr, "par: task %s of %s started by srun with no MPI launcher "
			"(srun --mpi=pmix, or mpirun in the allocation%s): this task runs "
			"every case\n", id != NULL ? id : "?", n,
			HAVE_MPI ? "" : "; and this build has no MPI: -Dmpi");
}

int
par_init(int *argc, char ***argv)
{
	if (g.init)
		return 0;
	g.init = true;
	g.trace = getenv("FRACSIM_PAR_TRACE") != NULL;
#if HAVE_MPI
	if (!launched()) {
		alone();
		return 0;
	}
	if (MPI_Init(argc, argv) != MPI_SUCCESS)
		return FR_ESTATE;
	g.mpi = true;
	MPI_Comm_dup(MPI_COMM_WORLD, &g.comm);
	MPI_Comm_rank(g.comm, &g.rank);
	MPI_Comm_size(g.comm, &g.size);
	/* only rank 0 speaks on stdout (par.h) */
	if (g.rank != 0 && freopen("/dev/null", "w", stdout) == NULL)
		return FR_EIO;
#else
	(void)argc;
	(void)argv;
	alone();
#endif
	return 0;
}

int
par_rank(void)
{
	return g.rank;
}

int
par_size(void)
{
	return g.size;
}

bool
par_mpi(void)
{
	return g.mpi;
}

static void
rec_free(struct rec *r)
{
	free(r->out);
	free(r->err);
	r->out = r->err = NULL;
}

/* Run case i into r.  A stream that cannot be opened fails the case, not
 * the map: the other cases may still fit in memory. */
static void
run_case(par_case_fn fn, void *ctx, size_t i, struct rec *r)
{
	FILE *o, *e;

	memset(r, 0, sizeof(*r));
	if (g.trace)    /* straight to stderr, outside the record: who ran it */
		fprintf(stderr, "par: case %zu on rank %d of %d\n", i, g.rank, g.size);
	o = open_memstream(&r->out, &r->nout);
	e = open_memstream(&r->err, &r->nerr);
	if (o == NULL || e == NULL) {
		r->status = FR_ENOMEM;
	} else {
		r->status = fn(ctx, i, o, e);
		if (r->status > 0)      /* a case's contract is 0 or negative */
			r->status = FR_EINVAL;
	}
	if (o != NULL && fclose(o) != 0 && r->status == 0)
		r->status = FR_ENOMEM;
	if (e != NULL && fclose(e) != 0 && r->status == 0)
		r->status = FR_ENOMEM;
	if (o == NULL || r->out == NULL)
		r->nout = 0;
	if (e == NULL || r->err == NULL)
		r->nerr = 0;
#if HAVE_MPI
	/* MPI counts are ints: a record that big fails, and says why */
	if (r->nout > INT_MAX || r->nerr > INT_MAX) {
		char msg[160];

		snprintf(msg, sizeof(msg), "par: case %zu wrote %zu + %zu bytes: more than "
			 "one MPI message carries (%d)\n", i, r->nout, r->nerr, INT_MAX);
		rec_free(r);
		r->status = FR_ERANGE;
		r->nout = 0;
		r->err = strdup(msg);
		r->nerr = r->err != NULL ? strlen(r->err) : 0;
	}
#endif
}

/* The hook of par_map_each for the map in hand (par_map is not
 * re-entrant: one map at a time on every rank). */
static par_emit_fn g_emit;
static void *g_emit_ctx;

/* Rank 0: case i's bytes, then the failure line. */
static void
emit(const struct rec *r, size_t i, size_t n, const char *who, FILE *out, FILE *err,
     struct par_result *res)
{
	if (r->nout > 0 && r->status == 0) {   /* a failed case's rows are dropped */
		fwrite(r->out, 1, r->nout, out);
		if (g_emit != NULL)
			g_emit(g_emit_ctx, i, r->out, r->nout);
	}
	if (r->nerr > 0)
		fwrite(r->err, 1, r->nerr, err);
	if (r->status < 0) {
		fflush(out);
		fprintf(err, "%s: case %zu (of 0..%zu) failed: %s\n", who, i, n - 1,
			fr_strerror(r->status));
		if (res->failed++ == 0)
			res->first_failed = i;
	}
}

#if HAVE_MPI
/* Rank 0: the rest of a record whose header h came from `from`.  Every
 * message is checked on receipt: an index outside 0..n-1 or a length that
 * is no int ends the job, it cannot be a record of ours. */
static void
recv_body(int from, const int64_t *h, size_t n, struct rec *r)
{
	memset(r, 0, sizeof(*r));
	if (h[0] < 0 || (uint64_t)h[0] >= n || h[2] < 0 || h[2] > INT_MAX || h[3] < 0
	    || h[3] > INT_MAX) {
		fprintf(stderr, "par: rank %d sent a bad record header (case %lld, %lld + %lld "
			"bytes, of %zu cases)\n", from, (long long)h[0], (long long)h[2],
			(long long)h[3], n);
		MPI_Abort(MPI_COMM_WORLD, 70);
	}
	r->status = (int)h[1];
	r->nout = (size_t)h[2];
	r->nerr = (size_t)h[3];
	if ((r->nout > 0 && (r->out = malloc(r->nout)) == NULL)
	    || (r->nerr > 0 && (r->err = malloc(r->nerr)) == NULL)) {
		/* the sender's bytes must be taken; nowhere to put them */
		fprintf(stderr, "par: out of memory for case %lld's %zu bytes\n",
			(long long)h[0], r->nout + r->nerr);
		MPI_Abort(MPI_COMM_WORLD, 71);
	}
	if (r->nout > 0)
		MPI_Recv(r->out, (int)r->nout, MPI_BYTE, from, TAG_OUT, g.comm, MPI_STATUS_IGNORE);
	if (r->nerr > 0)
		MPI_Recv(r->err, (int)r->nerr, MPI_BYTE, from, TAG_ERR, g.comm, MPI_STATUS_IGNORE);
}

/* Rank 0, static schedule: case i's record from its owner, which sends
 * its cases in index order. */
static void
recv_case(int from, size_t i, size_t n, struct rec *r)
{
	int64_t h[4];

	MPI_Recv(h, 4, MPI_INT64_T, from, TAG_HDR, g.comm, MPI_STATUS_IGNORE);
	if (h[0] != (int64_t)i) {
		fprintf(stderr, "par: rank %d sent case %lld where case %zu was due\n",
			from, (long long)h[0], i);
		MPI_Abort(MPI_COMM_WORLD, 70);
	}
	recv_body(from, h, n, r);
}

static void
send_case(size_t i, struct rec *r)
{
	r->hdr[0] = (int64_t)i;
	r->hdr[1] = r->status;
	r->hdr[2] = (int64_t)r->nout;
	r->hdr[3] = (int64_t)r->nerr;
	r->req[0] = r->req[1] = r->req[2] = MPI_REQUEST_NULL;
	MPI_Isend(r->hdr, 4, MPI_INT64_T, 0, TAG_HDR, g.comm, &r->req[0]);
	if (r->nout > 0)
		MPI_Isend(r->out, (int)r->nout, MPI_BYTE, 0, TAG_OUT, g.comm, &r->req[1]);
	if (r->nerr > 0)
		MPI_Isend(r->err, (int)r->nerr, MPI_BYTE, 0, TAG_ERR, g.comm, &r->req[2]);
}

/* A worker: run its cases, send each as it is done, wait for the sends. */
static void
worker(size_t n, par_case_fn fn, void *ctx)
{
	size_t mine = 0;
	struct rec *rs;

	for (size_t i = (size_t)g.rank; i < n; i += (size_t)g.size)
		mine++;
	rs = calloc(mine > 0 ? mine : 1, sizeof(*rs));
	for (size_t i = (size_t)g.rank, k = 0; i < n; i += (size_t)g.size, k++) {
		struct rec one, *r = rs != NULL ? &rs[k] : &one;

		run_case(fn, ctx, i, r);
		send_case(i, r);
		if (rs == NULL) {       /* no room to keep it: finish this send now */
			MPI_Waitall(3, r->req, MPI_STATUSES_IGNORE);
			rec_free(r);
		}
	}
	if (rs == NULL)
		return;
	for (size_t k = 0; k < mine; k++) {
		MPI_Waitall(3, rs[k].req, MPI_STATUSES_IGNORE);
		rec_free(&rs[k]);
	}
	free(rs);
}

/* The dynamic schedule, a worker: say "ready" (a header with index -1),
 * then run each index rank 0 hands out and send its record, until it
 * hands out -1.  Blocking sends: rank 0 takes them at once. */
static void
dyn_worker(par_case_fn fn, void *ctx)
{
	int64_t next, ready[4] = { -1, 0, 0, 0 };

	MPI_Send(ready, 4, MPI_INT64_T, 0, TAG_HDR, g.comm);
	for (;;) {
		struct rec r;

		MPI_Recv(&next, 1, MPI_INT64_T, 0, TAG_NEXT, g.comm, MPI_STATUS_IGNORE);
		if (next < 0)
			break;
		run_case(fn, ctx, (size_t)next, &r);
		send_case((size_t)next, &r);
		MPI_Waitall(3, r.req, MPI_STATUSES_IGNORE);
		rec_free(&r);
	}
}

/* The dynamic schedule, rank 0: it runs no case itself but hands the next
 * index to whichever worker reports, keeps the records that arrive ahead
 * of their turn, and writes each as soon as all before it are written. */
static int
dyn_master(size_t n, const char *who, FILE *out, FILE *err, struct par_result *res)
{
	struct rec *pend = calloc(n > 0 ? n : 1, sizeof(*pend));
	bool *have = calloc(n > 0 ? n : 1, sizeof(*have));
	size_t next = 0, written = 0;
	int active = g.size - 1;

	if (pend == NULL || have == NULL) {
		fprintf(stderr, "par: out of memory for %zu cases' records\n", n);
		MPI_Abort(MPI_COMM_WORLD, 71);
	}
	while (active > 0) {
		int64_t h[4], give;
		MPI_Status st;

		MPI_Recv(h, 4, MPI_INT64_T, MPI_ANY_SOURCE, TAG_HDR, g.comm, &st);
		if (h[0] != -1) {
			recv_body(st.MPI_SOURCE, h, n, &pend[h[0]]);
			have[h[0]] = true;
		}
		for (; written < n && have[written]; written++) {
			emit(&pend[written], written, n, who, out, err, res);
			rec_free(&pend[written]);
		}
		give = next < n ? (int64_t)next++ : -1;
		if (give < 0)
			active--;
		MPI_Send(&give, 1, MPI_INT64_T, st.MPI_SOURCE, TAG_NEXT, g.comm);
	}
	free(pend);
	free(have);
	return written == n ? 0 : FR_ESTATE;
}

/* FRACSIM_SCHEDULE=dynamic (par.h); static otherwise. */
static bool
dynamic(void)
{
	const char *s = getenv("FRACSIM_SCHEDULE");

	return s != NULL && strcmp(s, "dynamic") == 0;
}
#endif

static int map(size_t n, par_case_fn fn, void *ctx, const char *who, FILE *out, FILE *err,
	       struct par_result *res);

int
par_map(size_t n, par_case_fn fn, void *ctx, const char *who,
	FILE *out, FILE *err, struct par_result *res)
{
	return par_map_each(n, fn, ctx, who, out, err, res, NULL, NULL);
}

int
par_map_each(size_t n, par_case_fn fn, void *ctx, const char *who, FILE *out, FILE *err,
	     struct par_result *res, par_emit_fn each, void *each_ctx)
{
	int rc;

	g_emit = each;
	g_emit_ctx = each_ctx;
	rc = map(n, fn, ctx, who, out, err, res);
	g_emit = NULL;
	g_emit_ctx = NULL;
	return rc;
}

static int
map(size_t n, par_case_fn fn, void *ctx, const char *who,
    FILE *out, FILE *err, struct par_result *res)
{
	memset(res, 0, sizeof(*res));
	res->cases = n;
	res->first_failed = n;
#if HAVE_MPI
	if (g.mpi && g.size > 1 && dynamic()) {
		uint64_t r2[2];
		int rc = 0;

		if (g.rank != 0)
			dyn_worker(fn, ctx);
		else
			rc = dyn_master(n, who, out, err, res);
		fflush(out);
		fflush(err);
		r2[0] = res->failed;
		r2[1] = res->first_failed;
		MPI_Bcast(r2, 2, MPI_UINT64_T, 0, g.comm);
		res->failed = (size_t)r2[0];
		res->first_failed = (size_t)r2[1];
		return rc;
	}
	if (g.mpi && g.size > 1 && g.rank != 0) {
		uint64_t got[2];

		worker(n, fn, ctx);
		MPI_Bcast(got, 2, MPI_UINT64_T, 0, g.comm);
		res->failed = (size_t)got[0];
		res->first_failed = (size_t)got[1];
		return 0;
	}
#endif
	for (size_t i = 0; i < n; i++) {
		struct rec r;
		size_t owner = i % (size_t)g.size;

		if (owner == 0)
			run_case(fn, ctx, i, &r);
#if HAVE_MPI
		else
			recv_case((int)owner, i, n, &r);
#endif
		emit(&r, i, n, who, out, err, res);
		rec_free(&r);
	}
	fflush(out);
	fflush(err);
#if HAVE_MPI
	if (g.mpi && g.size > 1) {
		uint64_t sent[2] = { res->failed, res->first_failed };

		MPI_Bcast(sent, 2, MPI_UINT64_T, 0, g.comm);
	}
#endif
	return 0;
}

int
par_agree(int rc)
{
#if HAVE_MPI
	if (g.mpi && g.size > 1) {
		int all = rc;

		MPI_Allreduce(&rc, &all, 1, MPI_INT, MPI_MAX, g.comm);
		return all;
	}
#endif
	return rc;
}

int
par_finalize(int rc)
{
	rc = par_agree(rc);
#if HAVE_MPI
	if (g.mpi) {
		fflush(stdout);
		MPI_Comm_free(&g.comm);
		MPI_Finalize();
		g.mpi = false;
	}
#endif
	return rc;
}
