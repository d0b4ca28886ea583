/* regmap.c -- the register map loader and the Modbus word codec.
 *
 * The loader scans lines itself rather than through inih: Debian's inih
 * gives the handler no line number, and every error here must name one. */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "err.h"
#include "conf.h"
#include "regmap.h"
#include "fileio.h"
#include "units.h"

static const char *const enc_names[ENC__COUNT] = {
	"float32_abcd", "float32_dcba", "float32_badc", "float32_cdab",
	"u16", "i16", "i32",
};

const char *
regmap_enc_name(enum regmap_enc e)
{
	return (unsigned)e < ENC__COUNT ? enc_names[e] : "?";
}

const char *
regmap_table_name(enum regmap_table t)
{
	return t == TABLE_HOLDING ? "holding" : "input";
}

int
regmap_width(enum regmap_enc e)
{
	return e == ENC_U16 || e == ENC_I16 ? 1 : 2;
}

int
regmap_dev_by_name(const struct regmap *m, const char *name)
{
	for (size_t i = 0; i < m->ndev; i++)
		if (strcmp(m->dev[i].name, name) == 0)
			return (int)i;
	return FR_ENOTFOUND;
}

/* ---- codec: shifts on the bit pattern, no memory-order assumptions ---- */

static uint32_t
f32_bits(float v)
{
	uint32_t u;

	memcpy(&u, &v, sizeof u);
	return u;
}

static float
bits_f32(uint32_t u)
{
	float v;

	memcpy(&v, &u, sizeof v);
	return v;
}

void
regmap_put_f32(uint16_t w[2], float v, enum regmap_enc e)
{
	uint32_t u = f32_bits(v);
	unsigned a = (u >> 24) & 0xff, b = (u >> 16) & 0xff;
	unsigned c = (u >> 8) & 0xff, d = u & 0xff;

	switch (e) {
	case ENC_F32_DCBA: w[0] = (uint16_t)(d << 8 | c); w[1] = (uint16_t)(b << 8 | a); break;
	case ENC_F32_BADC: w[0] = (uint16_t)(b << 8 | a); w[1] = (uint16_t)(d << 8 | c); break;
	case ENC_F32_CDAB: w[0] = (uint16_t)(c << 8 | d); w[1] = (uint16_t)(a << 8 | b); break;
	default:           w[0] = (uint16_t)(a << 8 | b); w[1] = (uint16_t)(c << 8 | d); break;
	}
}

float
regmap_get_f32(const uint16_t w[2], enum regmap_enc e)
{
	uint32_t hi0 = (uint32_t)(w[0] >> 8) & 0xff, lo0 = w[0] & 0xffu;
	uint32_t hi1 = (uint32_t)(w[1] >> 8) & 0xff, lo1 = w[1] & 0xffu;
	uint32_t a, b, c, d;

	switch (e) {
	case ENC_F32_DCBA: d = hi0; c = lo0; b = hi1; a = lo1; break;
	case ENC_F32_BADC: b = hi0; a = lo0; d = hi1; c = lo1; break;
	case ENC_F32_CDAB: c = hi0; d = lo0; a = hi1; b = lo1; break;
	default:           a = hi0; b = lo0; c = hi1; d = lo1; break;
	}
	return bits_f32(a << 24 | b << 16 | c << 8 | d);
}

int
regmap_encode(const struct regmap_chan *c, double si, uint16_t *w, int clamp)
{
	double eng, raw, lo, hi, sentinel;

	if (c->enc <= ENC_F32_CDAB) {
		eng = isnan(si) ? NAN : (c->a * si + c->b - c->offset) / c->scale;
		if (!isnan(eng) && fabs(eng) > 3.4e38) {
			if (!clamp)
				return FR_ERANGE;
			eng = eng > 0 ? 3.4e38 : -3.4e38;
		}
		regmap_put_f32(w, (float)eng, c->enc);
		return 0;
	}
	switch (c->enc) {
	case ENC_U16: lo = 0; hi = 65534; sentinel = 65535; break;
	case ENC_I16: lo = -32767; hi = 32767; sentinel = -32768; break;
	default:      lo = -2147483647.0; hi = 2147483647.0; sentinel = -2147483648.0; break;
	}
	if (isnan(si)) {
		raw = sentinel;
	} else {
		raw = nearbyint((c->a * si + c->b - c->offset) / c->scale);
		if (!(raw >= lo && raw <= hi)) {
			if (!clamp)
				return FR_ERANGE;
			raw = raw < lo ? lo : hi;
		}
	}
	if (c->enc == ENC_I32) {
		uint32_t u = (uint32_t)(int32_t)(long long)raw;
		w[0] = (uint16_t)(u >> 16);
		w[1] = (uint16_t)(u & 0xffff);
	} else {
		w[0] = (uint16_t)((long)raw & 0xffff);
	}
	return 0;
}

double
regmap_decode(const struct regmap_chan *c, const uint16_t *w)
{
	double raw;

	switch (c->enc) {
	case ENC_U16:
		if (w[0] == 0xffff)
			return NAN;
		raw = w[0];
		break;
	case ENC_I16:
		if (w[0] == 0x8000)
			return NAN;
		raw = (int16_t)w[0];
		break;
	case ENC_I32: {
		uint32_t u = (uint32_t)w[0] << 16 | w[1];
		if (u == 0x80000000u)
			return NAN;
		raw = (double)(int32_t)u;
		break;
	}
	default:
		raw = regmap_get_f32(w, c->enc);
		if (isnan(raw))
			return NAN;
		break;
	}
	return (raw * c->scale + c->offset - c->b) / c->a;
}

/* ---- INI scanning ---- */

/* The project's one INI reader (conf.c) does the reading; the map's
 * sections and keys are the file's own, so they are judged by fn. */
int
regmap_ini_scan(const char *path, const char *text, regmap_ini_fn fn, void *user,
		char *err, size_t errlen)
{
	return conf_scan_text(path, text, text != NULL ? strlen(text) : 0, fn, user, err,
			      errlen);
}

/* The INI reader's limits (conf.c): a configuration is a regular file of
 * at most 1 MiB.  Opened without blocking, so that a FIFO is refused
 * instead of waiting for a writer, and a device (/dev/zero, whose size
 * reads as 0 and whose contents never end) is refused before any read. */
#define FILE_MAX ((size_t)1 << 20)

int
regmap_read_file(const char *path, char **text, char *err, size_t errlen)
{
	int rc = fio_read_text(path, "a configuration file", FILE_MAX, text, NULL, err, errlen);

	return rc == FR_ENOTFOUND || rc == FR_EINVAL ? FR_EIO : rc;
}

/* ---- the map ---- */

struct mload {
	struct regmap *m;
	const char    *path;
	int            cur_dev;    /* device section being read, -1 none */
};

static int
parse_long(const char *s, long lo, long hi, long *out)
{
	char *end;
	long v;

	errno = 0;
	v = strtol(s, &end, 10);
	if (end == s || *end != '\0' || errno == ERANGE || v < lo || v > hi)
		return FR_EPARSE;
	*out = v;
	return 0;
}

static int
dev_key(struct mload *w, int line, const char *key, const char *val, char *err, size_t errlen)
{
	struct regmap_dev *d = &w->m->dev[w->cur_dev];
	long v;

	if (strcmp(key, "address") == 0) {
		const char *colon = strrchr(val, ':');
		if (val[0] == '/') {
			snprintf(d->serial, sizeof d->serial, "%s", val);
			return 0;
		}
		if (colon == NULL || colon == val || (size_t)(colon - val) >= sizeof d->host ||
		    parse_long(colon + 1, 1, 65535, &v) < 0)
			goto bad;
		memcpy(d->host, val, (size_t)(colon - val));
		d->host[colon - val] = '\0';
		d->port = (int)v;
		return 0;
	}
	if (strcmp(key, "unit") == 0 && parse_long(val, 0, 247, &v) == 0) {
		d->unit_id = (int)v;
		return 0;
	}
	if (strcmp(key, "baud") == 0 && parse_long(val, 300, 1000000, &v) == 0) {
		d->baud = (int)v;
		return 0;
	}
	if (strcmp(key, "parity") == 0 && (val[0] == 'N' || val[0] == 'E' || val[0] == 'O') &&
	    val[1] == '\0') {
		d->parity = val[0];
		return 0;
	}
	if (strcmp(key, "address") != 0 && strcmp(key, "unit") != 0 && strcmp(key, "baud") != 0 &&
	    strcmp(key, "parity") != 0) {
		snprintf(err, errlen, "%s:%d: [device %s] unknown key '%s' (expected address, unit, baud, parity)",
			 w->path, line, d->name, key);
		return FR_EPARSE;
	}
bad:
	snprintf(err, errlen, "%s:%d: [device %s] %s = '%s': expected %s", w->path, line, d->name,
		 key, val,
		 strcmp(key, "address") == 0 ? "host:port or a serial device path (/dev/...)" :
		 strcmp(key, "unit") == 0 ? "a unit id 0..247" :
		 strcmp(key, "baud") == 0 ? "a baud rate 300..1000000" : "N, E or O");
	return FR_EPARSE;
}

/* Engineering = a * SI + b for the channel's dimension and unit. */
static int
unit_line(struct regmap_chan *c, enum units_dim dim)
{
	double y0, y1;

	if (dim == UNITS_NONE) {
		c->a = 1;
		c->b = 0;
		return strcmp(c->unit, "-") == 0 || strcmp(c->unit, "bits") == 0 ||
		       strcmp(c->unit, "0/1") == 0 ? 0 : FR_EUNIT;
	}
	if (units_to(0.0, dim, c->unit, &y0) < 0 || units_to(1.0, dim, c->unit, &y1) < 0)
		return FR_EUNIT;
	c->a = y1 - y0;
	c->b = y0;
	return c->a != 0 ? 0 : FR_EUNIT;
}

static int
opt_token(struct regmap_chan *c, const char *tok)
{
	char *end;
	double *dst = NULL;
	const char *num = NULL;

	if (strcmp(tok, "stale") == 0) {
		c->stale = 1;
		return 0;
	}
	if (strncmp(tok, "scale=", 6) == 0) {
		dst = &c->scale;
		num = tok + 6;
	} else if (strncmp(tok, "offset=", 7) == 0) {
		dst = &c->offset;
		num = tok + 7;
	} else {
		return FR_EPARSE;
	}
	errno = 0;
	*dst = strtod(num, &end);
	if (end == num || *end != '\0' || errno == ERANGE || !isfinite(*dst))
		return FR_EPARSE;
	return dst == &c->scale && *dst == 0 ? FR_EPARSE : 0;
}

static int chan_fields(struct mload *w, int line, const char *key, int ch, char **tok, int ntok,
		       struct regmap_chan *c, char *err, size_t errlen);

static int
chan_line(struct mload *w, int line, const char *key, const char *val, char *err, size_t errlen)
{
	char buf[512], *tok[12], *save = NULL;
	int ch = chan_by_name(key), ntok = 0;
	struct regmap_chan *c;

	if (ch < 0) {
		snprintf(err, errlen, "%s:%d: [channels] unknown channel '%s' (expected a channel of channel.h, e.g. dp)",
			 w->path, line, key);
		return FR_ENOTFOUND;
	}
	c = &w->m->chan[ch];
	if (c->mapped) {
		snprintf(err, errlen, "%s:%d: [channels] %s mapped twice (first at line %d)",
			 w->path, line, key, c->line);
		return FR_EPARSE;
	}
	snprintf(buf, sizeof buf, "%s", val);
	for (char *t = strtok_r(buf, " \t", &save); t != NULL && ntok < 12; t = strtok_r(NULL, " \t", &save)) {
		if (t[0] == '#' || t[0] == ';')
			break;
		tok[ntok++] = t;
	}
	if (ntok < 5) {
		snprintf(err, errlen, "%s:%d: [channels] %s = '%s': expected 'device table address encoding unit [scale=k] [offset=b] [stale]'",
			 w->path, line, key, val);
		return FR_EPARSE;
	}
	return chan_fields(w, line, key, ch, tok, ntok, c, err, errlen);
}

/* "device table address encoding unit [options]" into c. */
static int
chan_fields(struct mload *w, int line, const char *key, int ch, char **tok, int ntok,
	    struct regmap_chan *c, char *err, size_t errlen)
{
	long addr;
	int e;

	memset(c, 0, sizeof *c);
	c->line = line;
	c->scale = 1.0;
	if ((c->dev = regmap_dev_by_name(w->m, tok[0])) < 0) {
		snprintf(err, errlen, "%s:%d: [channels] %s: unknown device '%s' (expected a [device NAME] section above)",
			 w->path, line, key, tok[0]);
		return FR_ENOTFOUND;
	}
	if (strcmp(tok[1], "holding") == 0)
		c->table = TABLE_HOLDING;
	else if (strcmp(tok[1], "input") == 0)
		c->table = TABLE_INPUT;
	else {
		snprintf(err, errlen, "%s:%d: [channels] %s: table '%s' (expected holding or input)",
			 w->path, line, key, tok[1]);
		return FR_EPARSE;
	}
	if (chan_info((enum chan)ch)->kind == CHAN_SP && c->table != TABLE_HOLDING) {
		snprintf(err, errlen, "%s:%d: [channels] %s is a set point: table must be holding (got %s)",
			 w->path, line, key, tok[1]);
		return FR_EPARSE;
	}
	if (parse_long(tok[2], 0, 65535, &addr) < 0) {
		snprintf(err, errlen, "%s:%d: [channels] %s: address '%s' (expected 0..65535)",
			 w->path, line, key, tok[2]);
		return FR_EPARSE;
	}
	c->addr = (uint16_t)addr;
	for (e = 0; e < ENC__COUNT && strcmp(tok[3], enc_names[e]) != 0; e++)
		;
	if (e == ENC__COUNT) {
		snprintf(err, errlen, "%s:%d: [channels] %s: bad encoding '%s' (expected float32_abcd, float32_dcba, float32_badc, float32_cdab, u16, i16 or i32)",
			 w->path, line, key, tok[3]);
		return FR_EPARSE;
	}
	c->enc = (enum regmap_enc)e;
	if (addr + regmap_width(c->enc) > 65536) {
		snprintf(err, errlen, "%s:%d: [channels] %s: %s at %ld runs past register 65535",
			 w->path, line, key, tok[3], addr);
		return FR_ERANGE;
	}
	snprintf(c->unit, sizeof c->unit, "%s", tok[4]);
	if (unit_line(c, chan_info((enum chan)ch)->dim) < 0) {
		snprintf(err, errlen, "%s:%d: [channels] %s: unit '%s' is not a unit of %s",
			 w->path, line, key, tok[4],
			 chan_info((enum chan)ch)->dim == UNITS_NONE ? "a plain number (expected -, bits or 0/1)" :
			 units_dim_name(chan_info((enum chan)ch)->dim));
		return FR_EUNIT;
	}
	for (int i = 5; i < ntok; i++)
		if (opt_token(c, tok[i]) < 0) {
			snprintf(err, errlen, "%s:%d: [channels] %s: option '%s' (expected scale=K with K != 0, offset=B or stale)",
				 w->path, line, key, tok[i]);
			return FR_EPARSE;
		}
	c->mapped = 1;
	return 0;
}

static int
map_line(void *user, int line, const char *section, const char *key, const char *val,
	 char *err, size_t errlen)
{
	struct mload *w = user;

	if (strncmp(section, "device ", 7) == 0) {
		const char *name = section + 7;
		struct regmap *m = w->m;
		if (w->cur_dev < 0 || strcmp(m->dev[w->cur_dev].name, name) != 0) {
			if (regmap_dev_by_name(m, name) >= 0) {
				snprintf(err, errlen, "%s:%d: [device %s] given twice", w->path, line, name);
				return FR_EPARSE;
			}
			if (m->ndev == REGMAP_MAX_DEV || strlen(name) >= sizeof m->dev[0].name || !*name) {
				snprintf(err, errlen, "%s:%d: [device %s]: too many devices or a bad name (at most %d, names under 32 bytes)",
					 w->path, line, name, REGMAP_MAX_DEV);
				return FR_ERANGE;
			}
			w->cur_dev = (int)m->ndev++;
			snprintf(m->dev[w->cur_dev].name, sizeof m->dev[0].name, "%s", name);
			m->dev[w->cur_dev].line = line;
			m->dev[w->cur_dev].unit_id = -1;
			m->dev[w->cur_dev].baud = 19200;
			m->dev[w->cur_dev].parity = 'N';
		}
		return dev_key(w, line, key, val, err, errlen);
	}
	if (strcmp(section, "channels") == 0)
		return chan_line(w, line, key, val, err, errlen);
	snprintf(err, errlen, "%s:%d: unknown section [%s] (expected [device NAME] or [channels])",
		 w->path, line, section);
	return FR_EPARSE;
}

/* Devices complete, every channel mapped, no two ranges sharing a register. */
static int
check_map(const struct regmap *m, const char *path, char *err, size_t errlen)
{
	for (size_t i = 0; i < m->ndev; i++) {
		const struct regmap_dev *d = &m->dev[i];
		if ((d->host[0] == '\0' && d->serial[0] == '\0') || d->unit_id < 0) {
			snprintf(err, errlen, "%s:%d: [device %s]: missing %s", path, d->line, d->name,
				 d->unit_id < 0 ? "unit (expected a unit id 0..247)" :
				 "address (expected host:port or /dev/...)");
			return FR_EMISSING;
		}
	}
	for (int i = 0; i < CH_COUNT; i++) {
		const struct regmap_chan *a = &m->chan[i];
		if (!a->mapped) {
			snprintf(err, errlen, "%s: [channels] %s: unmapped (every channel of channel.h needs a register)",
				 path, chan_info((enum chan)i)->name);
			return FR_EMISSING;
		}
		for (int j = 0; j < i; j++) {
			const struct regmap_chan *b = &m->chan[j];
			int a0 = a->addr, a1 = a0 + regmap_width(a->enc);
			int b0 = b->addr, b1 = b0 + regmap_width(b->enc);
			if (a->dev != b->dev || a->table != b->table || a1 <= b0 || b1 <= a0)
				continue;
			snprintf(err, errlen, "%s:%d: [channels] %s (%s %d..%d) overlaps %s of line %d (%d..%d) on device %s",
				 path, a->line, chan_info((enum chan)i)->name, regmap_table_name(a->table),
				 a0, a1 - 1, chan_info((enum chan)j)->name, b->line, b0, b1 - 1,
				 m->dev[a->dev].name);
			return FR_ERANGE;
		}
	}
	return 0;
}

int
regmap_parse(struct regmap *m, const char *path, const char *text, char *err, size_t errlen)
{
	struct mload w = { m, path, -1 };
	int rc;

	memset(m, 0, sizeof *m);
	snprintf(m->path, sizeof m->path, "%s", path);
	if ((rc = regmap_ini_scan(path, text, map_line, &w, err, errlen)) < 0)
		return rc;
	return check_map(m, path, err, errlen);
}

int
regmap_load(struct regmap *m, const char *path, char *err, size_t errlen)
{
	char *text;
	int rc;

	if ((rc = regmap_read_file(path, &text, err, errlen)) < 0)
		return rc;
	rc = regmap_parse(m, path, text, err, errlen);
	free(text);
	return rc;
}
