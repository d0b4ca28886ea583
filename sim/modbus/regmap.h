/* regmap.h -- the Modbus register map (etc/registers.ini) and the word codec.
 *
 * The map is the contract between the daemon's Modbus driver and the
 * instruments (real ones, or `fracsim serve`); both read it through here,
 * which is why it lives in sim/, the lowest layer.  The file:
 *
 *   [device jack]                  one section per instrument
 *   address = 127.0.0.1:1502       host:port (TCP), or a serial device path
 *   unit    = 1                    Modbus unit id, 0..247
 *   baud    = 19200                serial only (default 19200, parity N)
 *
 *   [channels]
 *   # channel = device table   address encoding      unit    [scale=k] [offset=b] [stale]
 *   stress_sp = jack   holding 0       float32_abcd  MPa
 *   temp      = oven   input   0       i16           C       scale=0.01
 *
 * Every channel of channel.h is mapped exactly once.  Set-point channels
 * live in the holding table (they are written, then read back); process
 * values in either table.  "stale" marks a reading that is always noisy, so
 * that an unchanged value means a frozen instrument.  Encodings:
 *   float32_abcd, float32_dcba, float32_badc, float32_cdab
 *            IEEE 754 single in two registers; A is the most significant
 *            byte (0x47F12000 = 123456.0f: ABCD is 0x47F1 0x2000, CDAB
 *            0x2000 0x47F1, BADC 0xF147 0x0020, DCBA 0x0020 0xF147)
 *   u16, i16 one register; i32 two, high word first
 * For every encoding, engineering value = raw * scale + offset, in `unit`
 * (a unit units.h accepts for the channel's dimension).  No reading: a
 * float NaN, or the sentinel 0xFFFF (u16), 0x8000 (i16), 0x80000000 (i32).
 * A map that overlaps, leaves a channel unmapped or names a bad encoding
 * is rejected with "<file>:<line>: ...".
 *
 * Pure data: the caller owns struct regmap (no allocation); the codec
 * functions are pure.  Also here: regmap_ini_scan, the map's and the fault
 * schedule's (faults.h) way into conf.c's INI reader (conf_scan_text),
 * because their sections and keys are named by the file. */
#ifndef FR_REGMAP_H
#define FR_REGMAP_H

#include <stddef.h>
#include <stdint.h>
#include "channel.h"

#define REGMAP_MAX_DEV 16

enum regmap_enc {
	ENC_F32_ABCD = 0, ENC_F32_DCBA, ENC_F32_BADC, ENC_F32_CDAB,
	ENC_U16, ENC_I16, ENC_I32, ENC__COUNT
};
enum regmap_table { TABLE_HOLDING = 0, TABLE_INPUT };

struct regmap_dev {
	char name[32];
	char host[128];      /* TCP host, "" for serial */
	int  port;
	char serial[128];    /* serial device path, "" for TCP */
	int  baud;
	char parity;         /* 'N', 'E', 'O' */
	int  unit_id;
	int  line;
};

struct regmap_chan {
	int               mapped;
	int               dev;       /* index into regmap.dev */
	enum regmap_table table;
	uint16_t          addr;
	enum regmap_enc   enc;
	char              unit[24];
	double            scale, offset;
	double            a, b;      /* engineering = a * SI + b */
	int               stale;
	int               line;
};

struct regmap {
	char               path[512];
	size_t             ndev;
	struct regmap_dev  dev[REGMAP_MAX_DEV];
	struct regmap_chan chan[CH_COUNT];   /* indexed by enum chan */
};

int regmap_load(struct regmap *m, const char *path, char *err, size_t errlen);
/* The same from text already read (path only names it in messages). */
int regmap_parse(struct regmap *m, const char *path, const char *text,
		 char *err, size_t errlen);

const char *regmap_enc_name(enum regmap_enc e);
const char *regmap_table_name(enum regmap_table t);
int         regmap_width(enum regmap_enc e);   /* registers: 1 or 2 */
int         regmap_dev_by_name(const struct regmap *m, const char *name);

/* float32 in one of the four orders (e is one of ENC_F32_*). */
void  regmap_put_f32(uint16_t w[2], float v, enum regmap_enc e);
float regmap_get_f32(const uint16_t w[2], enum regmap_enc e);

/* SI value <-> registers of one channel.  encode: NaN gives the no-reading
 * pattern; a value the encoding cannot hold is FR_ERANGE (clamp = 0) or
 * is clamped to the nearest representable (clamp = 1, for instruments).
 * decode: NaN for the no-reading pattern. */
int    regmap_encode(const struct regmap_chan *c, double si, uint16_t *w, int clamp);
double regmap_decode(const struct regmap_chan *c, const uint16_t *w);

/* Calls fn for every "key = value" line of text, with its 1-based line
 * number and the current [section] ("" before the first): conf_scan_text
 * (conf.h), so the syntax is conf_load's.  Lines starting with '#' or ';'
 * and blank lines are skipped; " ;" starts a comment after a value.  A
 * malformed line stops the scan with FR_EPARSE and "<path>:<line>: ..." in
 * err; fn returning < 0 (with err filled) stops it with that code. */
typedef int (*regmap_ini_fn)(void *user, int line, const char *section,
			     const char *key, const char *value,
			     char *err, size_t errlen);
int regmap_ini_scan(const char *path, const char *text, regmap_ini_fn fn,
		    void *user, char *err, size_t errlen);
/* Read a whole file (malloc'd, NUL-terminated) for the parsers above. */
int regmap_read_file(const char *path, char **text, char *err, size_t errlen);

#endif
