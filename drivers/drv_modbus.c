/* drv_modbus.c -- the libmodbus client backend: real instruments, or
 * `fracsim serve`, laid out by the register map (regmap.h).
 *
 *   - one libmodbus context per device of the map (several devices behind
 *     one gateway still get one connection each, as separate instruments
 *     would);
 *   - reads in blocks: the channels of one device and table whose
 *     registers are contiguous go in one request of at most 125 registers;
 *   - response and byte timeouts from the config;
 *   - a device whose connection fails (refused, reset, timeout) is closed
 *     and retried with exponential backoff between backoff_min and
 *     backoff_max; while it is down its channels read NaN, status carries
 *     STATUS_COMMS_FAULT, and set points written to it are kept and
 *     written on reconnect (with every other set point of the device, as
 *     a power-cycled instrument may have lost them);
 *   - an exception response is a driver error naming the device, the
 *     channels and the exception (on a read: NaN and STATUS_SENSOR_FAULT,
 *     the note in d->err; on a write: FR_EDRIVER);
 *   - stale data: a channel marked "stale" in the map whose registers have
 *     not changed for stale_time (test seconds) reads NaN with
 *     STATUS_SENSOR_FAULT; so does any channel of a device whose status
 *     word reports STATUS_SENSOR_FAULT.
 * open fails (with the device and address named) if a device cannot be
 * reached at all: a test should not start on a rig that is not there.
 *
 * Its settings are the [modbus] section of the rig config (mb_keys below;
 * [modbus] watchdog, also there, is the daemon's, for every backend).
 * Times are wall seconds except stale_time, which is test time
 * (drv_config.time_scale test s per wall s). */
#include <errno.h>
#include <math.h>
#include <modbus.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "driver.h"
#include "regmap.h"
#include "util.h"

#define MB_MAX_BLOCK 125
/* A stalled client or server can put a long gap between two reads; a
 * frozen instrument is one that repeats itself, so stale also needs this
 * many identical reads in a row. */
#define STALE_READS  5

struct mb_block {
	int               dev;
	enum regmap_table table;
	int               addr, n;
};

struct mb_dev {
	modbus_t *ctx;
	int       up;
	double    next_try;     /* s, wall */
	double    backoff;      /* s, wall; 0 after a good connection */
	double    down_since;   /* s, wall */
};

struct mb {
	struct regmap   map;
	struct mb_dev   dev[REGMAP_MAX_DEV];
	struct mb_block blk[2 * CH_COUNT];
	size_t          nblk;
	double          t0, scale, stale, bmin, bmax;
	double          sp[CH_COUNT];
	int             have_sp[CH_COUNT];
	uint16_t        raw[CH_COUNT][2];
	int             have_raw[CH_COUNT];
	double          t_change[CH_COUNT];   /* s, test time */
	int             same[CH_COUNT];       /* reads in a row with the same registers */
};

/* Append one note to d->err ("; " between notes). */
static void
note(struct drv *d, const char *fmt, ...)
{
	size_t n = strlen(d->err);
	va_list ap;

	if (n + 3 >= sizeof d->err)
		return;
	if (n > 0) {
		memcpy(d->err + n, "; ", 3);
		n += 2;
	}
	va_start(ap, fmt);
	vsnprintf(d->err + n, sizeof d->err - n, fmt, ap);
	va_end(ap);
}

static const char *
where(const struct regmap_dev *v, char *buf, size_t n)
{
	if (v->serial[0])
		snprintf(buf, n, "%s unit %d", v->serial, v->unit_id);
	else
		snprintf(buf, n, "%s:%d unit %d", v->host, v->port, v->unit_id);
	return buf;
}

static int
is_exception(int e)
{
	return e > MODBUS_ENOBASE && e < MODBUS_ENOBASE + MODBUS_EXCEPTION_MAX;
}

static void
set_timeout(modbus_t *ctx, double s, int byte)
{
	uint32_t sec = (uint32_t)s, usec = (uint32_t)((s - sec) * 1e6);

	if (byte)
		modbus_set_byte_timeout(ctx, sec, usec);
	else
		modbus_set_response_timeout(ctx, sec, usec);
}

static void
dev_down(struct mb *m, int i, double now)
{
	struct mb_dev *v = &m->dev[i];

	modbus_close(v->ctx);
	/* A reading unchanged across an outage says nothing about the
	 * instrument: stale timers start again on reconnect. */
	for (int c = 0; c < CH_COUNT; c++)
		if (m->map.chan[c].dev == i)
			m->have_raw[c] = 0;
	if (v->up)
		v->down_since = now;
	v->up = 0;
	v->backoff = v->backoff > 0 ? fmin(2 * v->backoff, m->bmax) : m->bmin;
	v->next_try = now + v->backoff;
}

static int
write_chan(struct mb *m, enum chan c, double si)
{
	const struct regmap_chan *rc = &m->map.chan[c];
	modbus_t *ctx = m->dev[rc->dev].ctx;
	uint16_t w[2];

	if (regmap_encode(rc, si, w, 0) < 0)
		return FR_ERANGE;
	if (regmap_width(rc->enc) == 1)
		return modbus_write_register(ctx, rc->addr, w[0]) == 1 ? 0 : FR_EDRIVER;
	return modbus_write_registers(ctx, rc->addr, 2, w) == 2 ? 0 : FR_EDRIVER;
}

/* Connect device i; on success write back every set point it was given. */
static int
dev_up(struct drv *d, int i, double now)
{
	struct mb *m = d->priv;
	struct mb_dev *v = &m->dev[i];

	if (modbus_connect(v->ctx) < 0) {
		dev_down(m, i, now);
		return FR_EIO;
	}
	v->up = 1;
	for (int c = 0; c < CH_COUNT; c++) {
		if (m->map.chan[c].dev != i || !m->have_sp[c])
			continue;
		if (write_chan(m, (enum chan)c, m->sp[c]) < 0) {
			dev_down(m, i, now);
			return FR_EIO;
		}
	}
	/* The backoff is kept until a read succeeds: a server that accepts
	 * and drops at once must not be hammered. */
	if (v->down_since > 0)
		note(d, "%s: reconnected after %.3g s down", m->map.dev[i].name, now - v->down_since);
	v->down_since = 0;
	return 0;
}

static int
blk_cmp(const void *a, const void *b)
{
	const struct mb_block *x = a, *y = b;

	if (x->dev != y->dev)
		return x->dev - y->dev;
	if (x->table != y->table)
		return (int)x->table - (int)y->table;
	return x->addr - y->addr;
}

/* One block per channel, sorted, then contiguous neighbours merged. */
static void
make_blocks(struct mb *m)
{
	size_t n = 0, k = 0;

	for (int c = 0; c < CH_COUNT; c++) {
		const struct regmap_chan *rc = &m->map.chan[c];
		m->blk[n++] = (struct mb_block){ rc->dev, rc->table, rc->addr, regmap_width(rc->enc) };
	}
	qsort(m->blk, n, sizeof m->blk[0], blk_cmp);
	for (size_t i = 1; i < n; i++) {
		struct mb_block *b = &m->blk[k];
		const struct mb_block *x = &m->blk[i];
		if (x->dev == b->dev && x->table == b->table && x->addr == b->addr + b->n &&
		    b->n + x->n <= MB_MAX_BLOCK)
			b->n += x->n;
		else
			m->blk[++k] = *x;
	}
	m->nblk = k + 1;
}

struct mb_conf {
	char   registers[512];   /* the register map (regmap.h) */
	double response_timeout; /* s, wall */
	double byte_timeout;     /* s, wall; 0: libmodbus default */
	double stale_time;       /* s, test time; 0: no stale check */
	double backoff_min, backoff_max; /* s, wall, reconnect backoff */
};

#define MBF(f) offsetof(struct mb_conf, f)
#define MBTIME(k, f, lo, hi, exp) \
	{ "modbus", k, CONF_QTY, UNITS_TIME, MBF(f), 0, 0, 0, NULL, 0, lo, hi, exp }

static const struct conf_key mb_keys[] = {
	{ "modbus", "registers", CONF_STRING, UNITS_NONE, MBF(registers),
	  sizeof(((struct mb_conf *)0)->registers), 0, 0, NULL, 0, NAN, NAN,
	  "a register map, e.g. etc/registers.ini" },
	MBTIME("response_timeout", response_timeout, 1e-3, 60.0, "a time, e.g. 0.2 s"),
	MBTIME("byte_timeout", byte_timeout, 0.0, 60.0, "a time, e.g. 0.05 s"),
	MBTIME("stale_time", stale_time, 0.0, NAN, "a test time, e.g. 30 s"),
	MBTIME("backoff_min", backoff_min, 1e-3, 3600.0, "a time, e.g. 0.1 s"),
	MBTIME("backoff_max", backoff_max, 1e-3, 3600.0, "a time, e.g. 5 s"),
};

/* What a rig config that leaves a key out gets. */
static void
mb_conf_defaults(void *conf)
{
	struct mb_conf *c = conf;

	c->response_timeout = 0.5;
	c->byte_timeout = 0.0;
	c->stale_time = 30.0;
	c->backoff_min = 0.1;
	c->backoff_max = 5.0;
}

static int
mb_conf_check(const void *conf, int selected, const char *name, const char *text,
	      char *err, size_t errlen)
{
	const struct mb_conf *c = conf;
	char val[256];

	if (selected && c->registers[0] == '\0') {
		snprintf(err, errlen, "%s: [modbus] registers: missing (expected a register map, "
			 "required when backend = modbus)", name);
		return FR_EMISSING;
	}
	if (c->backoff_max < c->backoff_min) {
		snprintf(err, errlen, "%s:%d: [modbus] backoff_max = '%s': below backoff_min (expected "
			 "backoff_max >= backoff_min)", name,
			 conf_find_line(text, "modbus", "backoff_max", val, sizeof(val)), val);
		return FR_ERANGE;
	}
	return 0;
}

static int
mb_open(struct drv *d, const struct drv_config *cfg)
{
	const struct mb_conf *mc = cfg->conf;
	struct mb *m;
	char buf[200];
	double now;

	if (mc->registers[0] == '\0') {
		snprintf(d->err, sizeof d->err, "modbus: no register map ([modbus] registers in the rig config)");
		return FR_EMISSING;
	}
	if ((m = calloc(1, sizeof *m)) == NULL) {
		snprintf(d->err, sizeof d->err, "modbus: out of memory");
		return FR_ENOMEM;
	}
	d->priv = m;
	if (regmap_load(&m->map, mc->registers, d->err, sizeof d->err) < 0)
		goto fail;
	m->scale = cfg->time_scale > 0 ? cfg->time_scale : 1.0;
	m->stale = mc->stale_time > 0 ? mc->stale_time : 0;
	m->bmin = mc->backoff_min > 0 ? mc->backoff_min : 0.1;
	m->bmax = mc->backoff_max >= m->bmin ? mc->backoff_max : fmax(m->bmin, 5.0);
	make_blocks(m);
	now = fr_mono_s();
	for (size_t i = 0; i < m->map.ndev; i++) {
		const struct regmap_dev *v = &m->map.dev[i];
		modbus_t *ctx = v->serial[0] ? modbus_new_rtu(v->serial, v->baud, v->parity, 8, 1)
					     : modbus_new_tcp(v->host, v->port);
		if (ctx == NULL) {
			snprintf(d->err, sizeof d->err, "modbus: device %s (%s): %s", v->name,
				 where(v, buf, sizeof buf), modbus_strerror(errno));
			goto fail;
		}
		m->dev[i].ctx = ctx;
		modbus_set_slave(ctx, v->unit_id);
		set_timeout(ctx, mc->response_timeout > 0 ? mc->response_timeout : 0.5, 0);
		if (mc->byte_timeout > 0)
			set_timeout(ctx, mc->byte_timeout, 1);
		if (modbus_connect(ctx) < 0) {
			snprintf(d->err, sizeof d->err, "modbus: cannot connect to device %s at %s: %s",
				 v->name, where(v, buf, sizeof buf), modbus_strerror(errno));
			goto fail;
		}
		m->dev[i].up = 1;
	}
	m->t0 = now;
	return 0;
fail:
	for (size_t i = 0; i < REGMAP_MAX_DEV; i++)
		if (m->dev[i].ctx) {
			modbus_close(m->dev[i].ctx);
			modbus_free(m->dev[i].ctx);
		}
	free(m);
	d->priv = NULL;
	return FR_EDRIVER;
}

static int
mb_write(struct drv *d, enum chan c, double si)
{
	struct mb *m = d->priv;
	const struct chan_info *ci = chan_info(c);
	const struct regmap_chan *rc;
	int e, rc_w;

	if (ci == NULL || ci->kind != CHAN_SP) {
		snprintf(d->err, sizeof d->err, "modbus: %s is not a set point", ci ? ci->name : "?");
		return FR_EINVAL;
	}
	rc = &m->map.chan[c];
	{
		uint16_t w[2];
		if (!isfinite(si) || regmap_encode(rc, si, w, 0) < 0) {
			snprintf(d->err, sizeof d->err, "modbus: %s = %g %s cannot be written as %s (%.300s:%d)",
				 ci->name, si, ci->unit, regmap_enc_name(rc->enc), m->map.path, rc->line);
			return FR_ERANGE;
		}
	}
	m->sp[c] = si;
	m->have_sp[c] = 1;
	if (!m->dev[rc->dev].up)
		return 0;      /* written on reconnect */
	if ((rc_w = write_chan(m, c, si)) == 0)
		return 0;
	e = errno;
	if (is_exception(e)) {
		snprintf(d->err, sizeof d->err, "modbus: %s: writing %s = %g %s: exception: %s",
			 m->map.dev[rc->dev].name, ci->name, si, ci->unit, modbus_strerror(e));
		return FR_EDRIVER;
	}
	note(d, "%s: writing %s failed (%s): device down, written on reconnect",
	     m->map.dev[rc->dev].name, ci->name, modbus_strerror(e));
	dev_down(m, rc->dev, fr_mono_s());
	return 0;
}

static void
names_in(const struct mb *m, const struct mb_block *b, char *buf, size_t n)
{
	buf[0] = '\0';
	for (int c = 0; c < CH_COUNT; c++) {
		const struct regmap_chan *rc = &m->map.chan[c];
		size_t len = strlen(buf);
		if (rc->dev == b->dev && rc->table == b->table && rc->addr >= b->addr &&
		    rc->addr < b->addr + b->n)
			snprintf(buf + len, n - len, "%s%s", len ? ", " : "", chan_info((enum chan)c)->name);
	}
}

/* Decode the channels of one block read; returns fault bits. */
static unsigned
decode_block(struct drv *d, const struct mb_block *b, const uint16_t *regs, double t,
	     struct frame *f)
{
	struct mb *m = d->priv;
	unsigned bits = 0;

	for (int c = 0; c < CH_COUNT; c++) {
		const struct regmap_chan *rc = &m->map.chan[c];
		const uint16_t *w = regs + (rc->addr - b->addr);
		int nw = regmap_width(rc->enc);
		if (rc->dev != b->dev || rc->table != b->table || rc->addr < b->addr ||
		    rc->addr >= b->addr + b->n)
			continue;
		f->v[c] = regmap_decode(rc, w);
		if (!rc->stale || m->stale <= 0)
			continue;
		if (!m->have_raw[c] || memcmp(m->raw[c], w, (size_t)nw * sizeof *w) != 0) {
			memcpy(m->raw[c], w, (size_t)nw * sizeof *w);
			m->have_raw[c] = 1;
			m->t_change[c] = t;
			m->same[c] = 0;
		} else if (++m->same[c] >= STALE_READS && t - m->t_change[c] > m->stale) {
			note(d, "%s: %s stale: unchanged for more than stale_time %.3g s",
			     m->map.dev[rc->dev].name, chan_info((enum chan)c)->name,
			     m->stale);
			f->v[c] = NAN;
			bits |= STATUS_SENSOR_FAULT;
		}
	}
	return bits;
}

static unsigned
read_block(struct drv *d, const struct mb_block *b, double now, double t, struct frame *f)
{
	struct mb *m = d->priv;
	struct mb_dev *v = &m->dev[b->dev];
	uint16_t regs[MB_MAX_BLOCK];
	char names[200];
	int rc, e;

	rc = b->table == TABLE_HOLDING ? modbus_read_registers(v->ctx, b->addr, b->n, regs)
				       : modbus_read_input_registers(v->ctx, b->addr, b->n, regs);
	if (rc == b->n) {
		v->backoff = 0;
		return decode_block(d, b, regs, t, f);
	}
	e = errno;
	names_in(m, b, names, sizeof names);
	if (rc >= 0 || is_exception(e)) {
		note(d, "%s: reading %s (%s %d..%d): exception: %s", m->map.dev[b->dev].name, names,
		     regmap_table_name(b->table), b->addr, b->addr + b->n - 1,
		     rc >= 0 ? "short reply" : modbus_strerror(e));
		return STATUS_SENSOR_FAULT;
	}
	note(d, "%s: reading %s failed: %s: device down, retry in %.3g s", m->map.dev[b->dev].name,
	     names, modbus_strerror(e), v->backoff > 0 ? fmin(2 * v->backoff, m->bmax) : m->bmin);
	dev_down(m, b->dev, now);
	return STATUS_COMMS_FAULT;
}

static int
mb_read_frame(struct drv *d, struct frame *f)
{
	struct mb *m = d->priv;
	double now = fr_mono_s(), t = (now - m->t0) * m->scale, st;
	unsigned bits = 0;

	f->t = t;
	for (int c = 0; c < CH_COUNT; c++)
		f->v[c] = NAN;
	for (size_t i = 0; i < m->map.ndev; i++)
		if (!m->dev[i].up && now >= m->dev[i].next_try)
			(void)dev_up(d, (int)i, now);
	for (size_t i = 0; i < m->nblk; i++) {
		if (m->dev[m->blk[i].dev].up)
			bits |= read_block(d, &m->blk[i], now, t, f);
		else
			bits |= STATUS_COMMS_FAULT;
	}
	st = f->v[CH_STATUS];
	if (isfinite(st) && st >= 0 && st <= 65535)
		bits |= (unsigned)st;
	if (bits & STATUS_FAULT_MASK)
		bits &= ~(unsigned)STATUS_READY;
	f->v[CH_STATUS] = (double)bits;
	return 0;
}

static void
mb_close(struct drv *d)
{
	struct mb *m = d->priv;

	if (m == NULL)
		return;
	for (size_t i = 0; i < m->map.ndev; i++) {
		modbus_close(m->dev[i].ctx);
		modbus_free(m->dev[i].ctx);
	}
	free(m);
	d->priv = NULL;
}

const struct drv_ops drv_modbus_ops = {
	.version    = 1,
	.name       = "modbus",
	.open       = mb_open,
	.write      = mb_write,
	.read_frame = mb_read_frame,
	.advance    = NULL,
	.close      = mb_close,
	.keys       = mb_keys,
	.nkeys      = sizeof(mb_keys) / sizeof(mb_keys[0]),
	.conf_size  = sizeof(struct mb_conf),
	.conf_defaults = mb_conf_defaults,
	.conf_check = mb_conf_check,
};
