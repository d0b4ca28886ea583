/* drv_replay.c -- the replay backend: the recorded frames of a stored test,
 * fed one per tick to the live sequencer, safety and reduction, so that a
 * recorded test becomes a regression test of the daemon.
 *
 * Time is virtual: drv_advance moves to the next recorded frame.  The set
 * points the sequencer writes are checked against the recording: what was
 * written during a tick must be what the next recorded frame reads back
 * (the sim and Modbus backends report a set point as written).  The first
 * difference fails the read, naming the tick, the channel and both values,
 * so a sequencer that would now act differently stops the replay at once.
 * A recorded set point of NaN (an imported CSV without it) is not checked,
 * nor is any set point of an imported test (replay_nocheck): another rig's
 * controller wrote its own set points on its own timeline (its holds, its
 * ramps), so they are data of that rig, not what this sequencer must do.
 *
 * The import backend is the same idea for a recording that is not stored
 * yet: frames come one per tick from the caller's reader (import_next, the
 * CSV reader of `fracrig import`), so a file of any length is streamed, and
 * the sequencer stores each one as it reads it.  Its set points are not
 * checked, for the reason above.
 *
 * Both are opened by code with a struct of drv_replay.h in cfg->conf. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "driver.h"
#include "drv_replay.h"
#include "store.h"

/* Frames are read from the store a chunk at a time, by tick: a 250-hour
 * test at 1 Hz is ~900000 frames (~145 MB as one array), a chunk is
 * REPLAY_CHUNK of them (~650 kB), whatever the test's length.  A chunk,
 * not a cursor: the replay writes its new test through the same store
 * between two reads, and a cursor must not span writes (store.h). */
#define REPLAY_CHUNK 4096

struct replay {
	struct store *st;
	struct frame *f;                /* the current chunk */
	size_t        n;                /* frames in it */
	size_t        pos;              /* the frame read_frame returns, in the chunk */
	size_t        base;             /* frames before the chunk (from t0) */
	int64_t       next_tick;        /* the first tick of the next chunk */
	int           last;             /* the chunk is the recording's last */
	double        t0;
	int64_t       test;
	int           nocheck;
	double        pending[CH_COUNT];/* written since the last read */
	int           written[CH_COUNT];
};

/* The chunk after the current one (the first at open). */
static int
next_chunk(struct drv *d, struct replay *p)
{
	size_t n = 0;
	int rc;

	p->base += p->n;
	p->n = p->pos = 0;
	rc = store_frames_chunk(p->st, p->test, p->next_tick, p->t0, p->f, REPLAY_CHUNK, &n,
				&p->next_tick);
	if (rc < 0) {
		snprintf(d->err, sizeof d->err, "replay: test %lld: %s", (long long)p->test,
			 store_errmsg(p->st));
		return rc;
	}
	p->n = n;
	p->last = n < REPLAY_CHUNK;
	return 0;
}

static int
replay_open(struct drv *d, const struct drv_config *cfg)
{
	const struct drv_replay_conf *rp = cfg != NULL ? cfg->conf : NULL;
	struct replay *p;
	int rc;

	if (rp == NULL || rp->store == NULL) {
		snprintf(d->err, sizeof d->err, "replay: no recorded test to replay "
			 "(the replay backend is opened by 'fracrig replay', not from a rig config)");
		return FR_EINVAL;
	}
	if ((p = calloc(1, sizeof *p)) == NULL ||
	    (p->f = malloc(REPLAY_CHUNK * sizeof *p->f)) == NULL) {
		free(p);
		snprintf(d->err, sizeof d->err, "replay: out of memory");
		return FR_ENOMEM;
	}
	p->st = rp->store;
	p->test = rp->test;
	p->nocheck = rp->nocheck;
	/* replay_t0: a restart in the recording reopens the backend there,
	 * as the daemon opened a fresh rig. */
	p->t0 = rp->t0;
	if ((rc = next_chunk(d, p)) < 0 || p->n == 0) {
		if (rc == 0)
			snprintf(d->err, sizeof d->err, "replay: test %lld: no recorded frames",
				 (long long)p->test);
		free(p->f);
		free(p);
		return rc < 0 ? rc : FR_ENOTFOUND;
	}
	d->priv = p;
	d->virtual_time = 1;
	return 0;
}

static int
replay_write(struct drv *d, enum chan c, double si)
{
	struct replay *p = d->priv;

	if ((unsigned)c >= CH_COUNT || chan_info(c)->kind != CHAN_SP) {
		snprintf(d->err, sizeof d->err, "replay: channel %d is not a set point", (int)c);
		return FR_EINVAL;
	}
	p->pending[c] = si;
	p->written[c] = 1;
	return 0;
}

static int
replay_read(struct drv *d, struct frame *out)
{
	struct replay *p = d->priv;
	const struct frame *f;
	int rc;

	if (p->pos >= p->n && !p->last && (rc = next_chunk(d, p)) < 0)
		return rc;
	if (p->pos >= p->n) {
		snprintf(d->err, sizeof d->err, "replay: the recording of test %lld ends after "
			 "%zu frames, but the sequencer wants more", (long long)p->test,
			 p->base + p->n);
		return FR_EDRIVER;
	}
	f = &p->f[p->pos];
	for (int c = 0; c < CH_COUNT; c++) {
		if (!p->written[c])
			continue;
		p->written[c] = 0;
		if (!p->nocheck && !isnan(f->v[c]) && f->v[c] != p->pending[c]) {
			snprintf(d->err, sizeof d->err, "replay: frame %zu of test %lld: the "
				 "sequencer wrote %s = %.17g, the recording has %.17g", p->base + p->pos,
				 (long long)p->test, chan_info((enum chan)c)->name, p->pending[c],
				 f->v[c]);
			return FR_EDRIVER;
		}
	}
	*out = *f;
	return 0;
}

static int
replay_advance(struct drv *d, double dt)
{
	struct replay *p = d->priv;

	(void)dt;
	p->pos++;
	return 0;
}

/* Virtual time, moved by the frames themselves. */
static int
replay_advance_none(struct drv *d, double dt)
{
	(void)d;
	(void)dt;
	return 0;
}

static void
replay_close(struct drv *d)
{
	struct replay *p = d->priv;

	if (p != NULL)
		free(p->f);
	free(p);
	d->priv = NULL;
}

const struct drv_ops drv_replay_ops = {
	.version    = 1,
	.name       = "replay",
	.open       = replay_open,
	.write      = replay_write,
	.read_frame = replay_read,
	.advance    = replay_advance,
	.close      = replay_close,
	.virtual_clock = 1,
	.by_code    = 1,
};

/* The import backend: frames from the caller's next(). */
struct import {
	int   (*next)(void *ctx, struct frame *out, char *err, size_t errlen);
	void   *ctx;
	int64_t n;              /* frames read */
};

static int
import_open(struct drv *d, const struct drv_config *cfg)
{
	const struct drv_import_conf *ic = cfg != NULL ? cfg->conf : NULL;
	struct import *p;

	if (ic == NULL || ic->next == NULL) {
		snprintf(d->err, sizeof d->err, "import: no recording to read "
			 "(the import backend is opened by 'fracrig import', not from a rig config)");
		return FR_EINVAL;
	}
	if ((p = calloc(1, sizeof *p)) == NULL) {
		snprintf(d->err, sizeof d->err, "import: out of memory");
		return FR_ENOMEM;
	}
	p->next = ic->next;
	p->ctx = ic->ctx;
	d->priv = p;
	d->virtual_time = 1;
	return 0;
}

static int
import_write(struct drv *d, enum chan c, double si)
{
	(void)si;
	if ((unsigned)c >= CH_COUNT || chan_info(c)->kind != CHAN_SP) {
		snprintf(d->err, sizeof d->err, "import: channel %d is not a set point", (int)c);
		return FR_EINVAL;
	}
	return 0;
}

static int
import_read(struct drv *d, struct frame *out)
{
	struct import *p = d->priv;
	int rc = p->next(p->ctx, out, d->err, sizeof d->err);

	if (rc == 0)
		snprintf(d->err, sizeof d->err, "import: the recording ends after %lld frames",
			 (long long)p->n);
	if (rc <= 0)
		return FR_EDRIVER;
	p->n++;
	return 0;
}

static void
import_close(struct drv *d)
{
	free(d->priv);
	d->priv = NULL;
}

const struct drv_ops drv_import_ops = {
	.version    = 1,
	.name       = "import",
	.open       = import_open,
	.write      = import_write,
	.read_frame = import_read,
	.advance    = replay_advance_none,
	.close      = import_close,
	.virtual_clock = 1,
	.by_code    = 1,
};
