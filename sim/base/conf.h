/* conf.h -- table-driven INI files with units (libinih underneath).
 *
 * scene.c, daemon/recipe.c and daemon/rigconf.c each describe their file as
 * a table of struct conf_key and call conf_load.  conf_load:
 *   - reads the file whole (kept verbatim in *text_out when asked),
 *   - parses it with inih, one key at a time, into the caller's struct at
 *     key->offset, converting quantities with units_parse,
 *   - rejects an unknown section or key, a key given twice, a value of the
 *     wrong form or unit, a value outside [min, max], and a required key
 *     that is missing,
 *   - stops at the first error and reports it as one line:
 *       "<path>:<line>: [<section>] <key> = '<value>': <reason>"
 *     ("<path>: [<section>] <key>: missing (expected <what>)" for a missing
 *     key; "<path>: cannot open: <strerror>" for a missing file; "<path>: not a
 *     regular file ..." for a FIFO, device or directory, which is refused
 *     without waiting on it: opened O_NONBLOCK, checked before any read).
 * Keys not in the file keep whatever the caller put in the struct before
 * the call (so defaults are set by the caller, then overwritten).
 *
 * Sections a table cannot list (e.g. "[stage 3]", numbered) go to the
 * `other` callback, which returns 1 if it took the key, 0 if the key is
 * unknown, or < 0 with err filled for a bad value.  Range checks are on SI
 * values; NaN bounds mean "no bound".
 *
 * Ownership: *text_out (if text_out != NULL) is malloc'd; the caller frees
 * it.  Nothing is allocated on failure.  conf_load_text (below) takes
 * the text instead of a path; every INI reader in the project is one of the
 * two. */
#ifndef FR_CONF_H
#define FR_CONF_H

#include <stddef.h>
#include "units.h"

enum conf_type {
	CONF_QTY,          /* double, dim; "<number> <unit>" */
	CONF_QTY_AUTO,     /* double, dim, or the word "auto": then *(int *)(base+aux_offset) = 1 */
	CONF_STRING,       /* char[size] at offset; too long is an error */
	CONF_INT,          /* long long at offset; decimal, whole */
	CONF_UINT64,       /* uint64_t at offset */
	CONF_BOOL,         /* int: yes/no, true/false, on/off, 1/0 */
	CONF_CHOICE,       /* int: index of the value in choices[] (NULL-terminated) */
	CONF_MESH,         /* char[size] at offset, plus d_min at offset2, d_max at aux_offset */
};

struct conf_key {
	const char   *section;
	const char   *key;
	enum conf_type type;
	enum units_dim dim;          /* CONF_QTY, CONF_QTY_AUTO */
	size_t        offset;        /* into the caller's struct */
	size_t        size;          /* CONF_STRING, CONF_MESH: buffer size */
	size_t        aux_offset;    /* CONF_QTY_AUTO: int flag; CONF_MESH: double d_max */
	size_t        offset2;       /* CONF_MESH: double d_min */
	const char *const *choices;  /* CONF_CHOICE */
	int           required;
	double        min, max;      /* SI; NaN = unbounded */
	const char   *expect;        /* what a good value looks like, for messages */
};

typedef int (*conf_other_fn)(void *obj, const char *section, const char *key,
			     const char *value, char *err, size_t errlen);

int conf_load(const char *path, const struct conf_key *keys, size_t nkeys,
	      void *obj, conf_other_fn other, char **text_out,
	      char *err, size_t errlen);

/* conf_load on text already in memory (a recipe or scene stored in the
 * database, a config sent over the control socket): the same tables, checks
 * and messages, with `name` where the path would be ("<name>:<line>: ...").
 * text need not end in NUL (len bytes are read); a NUL byte inside it is an
 * error as in a file.  *text_out (when asked) is a malloc'd, NUL-terminated
 * copy of the text.  conf_load is fio_read_text + this. */
int conf_load_text(const char *name, const char *text, size_t len,
		   const struct conf_key *keys, size_t nkeys, void *obj,
		   conf_other_fn other, char **text_out, char *err,
		   size_t errlen);

/* The same reader for a file no key table can describe (the register map,
 * the fault schedule: sections and keys named by the file itself, a value
 * of several words): fn gets every key with its 1-based line and section
 * ("" before the first) and judges it.  The reader's own checks stay
 * (syntax, NUL bytes, line length, continuation lines), with conf_load's
 * messages; a key given twice is fn's to judge.  fn returning < 0 stops
 * the parse with that code; fn fills err with the whole message (naming
 * "<name>:<line>:" itself). */
typedef int (*conf_scan_fn)(void *user, int line, const char *section,
			    const char *key, const char *value, char *err,
			    size_t errlen);
int conf_scan_text(const char *name, const char *text, size_t len,
		   conf_scan_fn fn, void *user, char *err, size_t errlen);

/* Parse one value the way conf_load would (for scene_set and sweeps).
 * err gets only the reason (no file:line). */
int conf_set(const struct conf_key *keys, size_t nkeys, void *obj,
	     const char *section, const char *key, const char *value,
	     char *err, size_t errlen);

/* The 1-based line of "key = ..." in [section] of text (or of the [section]
 * header when key is NULL), 0 if absent; the value as written goes to val
 * (may be NULL; "" when absent).  Reads lines as conf_load does.  For the
 * checks a caller makes after conf_load (keys that depend on each other),
 * so that their messages name the line as conf_load's do. */
int conf_find_line(const char *text, const char *section, const char *key,
		   char *val, size_t vlen);

#endif
