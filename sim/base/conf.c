/* conf.c -- table-driven INI files with units (libinih underneath).
 *
 * The file is read whole, then fed to ini_parse_stream() through our own
 * line reader.  That reader is what makes the messages exact with the inih
 * Debian ships (r55: handler without line numbers, INI_STOP_ON_FIRST_ERROR
 * 0, INI_ALLOW_MULTILINE 1, INI_ALLOW_INLINE_COMMENTS 1, INI_MAX_LINE 200):
 *   - it counts lines, so the handler knows the line it is called for;
 *   - it stops the parse (returns NULL) after the first error, since inih
 *     itself would carry on;
 *   - it rejects a line too long for inih's buffer, which inih would
 *     silently split into two lines (and count twice);
 *   - it lets the handler see the raw line, to tell an indented
 *     continuation line (which inih hands over as a second value of the
 *     previous key) from a duplicate key.
 * An error inih finds itself (no '=' or ':', no ']') is known only by the
 * line number ini_parse_stream() returns: if that line comes before the
 * handler's first error, it is the one reported.
 *
 * What inih accepts and we keep: "key: value" as well as "key = value";
 * ';' and '#' comments at the start of a line; ';' comments after a blank
 * inside a line ("flow = 200 mL/min ; pump A").  '#' after a value is part
 * of the value (and then fails as a unit).
 *
 * Codes: FR_ENOTFOUND for a missing file, unknown section or key;
 * FR_EPARSE for a line inih rejects, a too-long line, a duplicate key, a
 * continuation line, a malformed number; FR_EUNIT from units_parse;
 * FR_ERANGE out of [min, max] or too long a string; FR_EINVAL for a word
 * not among a key's choices; FR_EMISSING for a required key not given.
 *
 * A key whose min and max are both 0 is taken as unbounded: that is what a
 * table entry that leaves them out gets, and [0, 0] is never meant. */
#include <ctype.h>
#include <errno.h>
#include <fcntl.h>
#include <ini.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>
#include "conf.h"
#include "fileio.h"
#include "err.h"
#include "util.h"

#define FILE_MAX  ((size_t)1 << 20)   /* bytes; a config is a few kB */
#define VALUE_MAX 1024          /* bytes of one value (conf_set) */

struct seen {
	char *section;
	char *key;
	int   line;
};

struct ctx {
	const char            *path;
	const struct conf_key *keys;
	size_t                 nkeys;
	void                  *obj;
	conf_other_fn          other;
	conf_scan_fn           scan;    /* conf_scan_text: every key goes here */
	void                  *scan_user;
	const char            *text;    /* the whole file */
	size_t                 len, pos;
	int                    line;    /* number of the line last read */
	const char            *cur;     /* that line, without its '\n' */
	size_t                 curlen;
	struct seen           *seen;    /* keys taken so far, in order */
	size_t                 nseen, cap;
	int                    rc;      /* first error, or 0 */
	int                    err_line;
	char                  *err;
	size_t                 errlen;
};

/* The unit a bound is printed in, per dimension. */
static const char *const show_unit[UNITS__COUNT] = {
	[UNITS_NONE] = "", [UNITS_PRESSURE] = "MPa", [UNITS_FLOW] = "mL/min",
	[UNITS_VISCOSITY] = "mPa.s", [UNITS_TEMPERATURE] = "C",
	[UNITS_TIME] = "s", [UNITS_LENGTH] = "mm",
	[UNITS_AREAL_MASS] = "kg/m2", [UNITS_FRACTION] = "%",
	[UNITS_STRESS_RATE] = "MPa/min", [UNITS_DENSITY] = "kg/m3",
	[UNITS_INV_LENGTH] = "1/m", [UNITS_SPEC_VOLUME] = "L/g",
	[UNITS_PERMEABILITY] = "D", [UNITS_ROTATION] = "rpm",
	[UNITS_VOLUME] = "mL", [UNITS_FORCE_PER_LENGTH] = "mN/m",
	[UNITS_MASS] = "g", [UNITS_INV_PRESSURE] = "1/MPa",
	[UNITS_CONDUCTIVITY] = "mD.ft", [UNITS_SPEC_RESISTANCE] = "m/kg",
};

/* Append to the string in buf (size n), truncating. */
__attribute__((format(printf, 3, 4)))
static void
append(char *buf, size_t n, const char *fmt, ...)
{
	size_t o = strlen(buf);
	va_list ap;

	if (o + 1 >= n)
		return;
	va_start(ap, fmt);
	vsnprintf(buf + o, n - o, fmt, ap);
	va_end(ap);
}

static const char *
article(const char *noun)
{
	return strchr("aeiou", noun[0]) != NULL ? "an" : "a";
}

static const struct conf_key *
find_key(const struct conf_key *keys, size_t nkeys, const char *section,
	 const char *key)
{
	for (size_t i = 0; i < nkeys; i++)
		if (strcmp(keys[i].section, section) == 0 &&
		    strcmp(keys[i].key, key) == 0)
			return &keys[i];
	return NULL;
}

static int
section_known(const struct conf_key *keys, size_t nkeys, const char *section)
{
	for (size_t i = 0; i < nkeys; i++)
		if (strcmp(keys[i].section, section) == 0)
			return 1;
	return 0;
}

/* Append "[a], [b]" for the table's sections, each once. */
static void
list_sections(const struct conf_key *keys, size_t nkeys, char *buf, size_t n)
{
	const char *sep = "";

	for (size_t i = 0; i < nkeys; i++) {
		if (section_known(keys, i, keys[i].section))
			continue;
		append(buf, n, "%s[%s]", sep, keys[i].section);
		sep = ", ";
	}
}

/* Reason for a key the table does not have. */
static int
unknown_key(const struct conf_key *keys, size_t nkeys, const char *section,
	    const char *key, char *reason, size_t n)
{
	const char *sep = "";

	if (!section_known(keys, nkeys, section)) {
		if (section[0] == '\0')
			fr_seterr(reason, n, "key '%s' is before any [section] "
			    "(expected a section first: ", key);
		else
			fr_seterr(reason, n, "unknown section [%s] (expected one "
			    "of: ", section);
		list_sections(keys, nkeys, reason, n);
		append(reason, n, ")");
		return FR_ENOTFOUND;
	}
	fr_seterr(reason, n, "unknown key '%s' in [%s] (expected one of: ", key,
	    section);
	for (size_t i = 0; i < nkeys; i++) {
		if (strcmp(keys[i].section, section) != 0)
			continue;
		append(reason, n, "%s%s", sep, keys[i].key);
		sep = ", ";
	}
	append(reason, n, ")");
	return FR_ENOTFOUND;
}

/* Reason for a key the `other` callback did not take without saying why:
 * the section may be misspelt, so list the table's own. */
static void
other_unknown(const struct conf_key *keys, size_t nkeys, const char *section,
	      const char *key, char *reason, size_t n)
{
	fr_seterr(reason, n, "unknown key '%s' in [%s] (sections: ", key, section);
	list_sections(keys, nkeys, reason, n);
	append(reason, n, ", ...)");
}

/* What a good value of k looks like, for "missing" messages. */
static void
describe(const struct conf_key *k, char *buf, size_t n)
{
	const char *dim = units_dim_name(k->dim);

	if (k->expect != NULL) {
		fr_seterr(buf, n, "%s", k->expect);
		return;
	}
	switch (k->type) {
	case CONF_QTY:
	case CONF_QTY_AUTO:
		fr_seterr(buf, n, "%s %s with its unit%s", article(dim), dim,
		    k->type == CONF_QTY_AUTO ? ", or auto" : "");
		break;
	case CONF_STRING:
		fr_seterr(buf, n, "a text of at most %zu characters",
		    k->size ? k->size - 1 : 0);
		break;
	case CONF_INT:
		fr_seterr(buf, n, "a whole number");
		break;
	case CONF_UINT64:
		fr_seterr(buf, n, "a whole number >= 0");
		break;
	case CONF_BOOL:
		fr_seterr(buf, n, "yes or no");
		break;
	case CONF_CHOICE:
		fr_seterr(buf, n, "one of: ");
		for (size_t i = 0; k->choices && k->choices[i]; i++)
			append(buf, n, "%s%s", i ? ", " : "", k->choices[i]);
		break;
	case CONF_MESH:
		fr_seterr(buf, n, "a sieve designation such as 20/40");
		break;
	default:
		fr_seterr(buf, n, "a value");
		break;
	}
}

/* A bound or value of k in a readable unit. */
static void
show(const struct conf_key *k, double x, char *buf, size_t n)
{
	int qty = (k->type == CONF_QTY || k->type == CONF_QTY_AUTO) &&
	    (int)k->dim >= 0 && k->dim < UNITS__COUNT;

	if (!qty || units_format(x, k->dim, show_unit[k->dim], 6, buf, n) < 0)
		fr_seterr(buf, n, "%.15g", x);
}

static int
check_range(const struct conf_key *k, double x, char *reason, size_t n)
{
	char b[64], v[64];
	int low;

	if (k->min == 0.0 && k->max == 0.0)
		return 0;
	low = !isnan(k->min) && x < k->min;
	if (!low && !(!isnan(k->max) && x > k->max))
		return 0;
	show(k, low ? k->min : k->max, b, sizeof b);
	show(k, x, v, sizeof v);
	fr_seterr(reason, n, "%s the %s %s (got %s)", low ? "below" : "above",
	    low ? "minimum" : "maximum", b, v);
	return FR_ERANGE;
}

static int
set_qty(const struct conf_key *k, char *base, const char *v, char *reason,
	size_t n)
{
	double x;
	int rc;

	if (k->type == CONF_QTY_AUTO && strcasecmp(v, "auto") == 0) {
		*(int *)(base + k->aux_offset) = 1;
		return 0;
	}
	rc = units_parse(v, k->dim, &x, reason, n);
	if (rc == 0)
		rc = check_range(k, x, reason, n);
	if (rc < 0) {
		if (k->type == CONF_QTY_AUTO)
			append(reason, n, " (or auto)");
		return rc;
	}
	*(double *)(base + k->offset) = x;
	if (k->type == CONF_QTY_AUTO)
		*(int *)(base + k->aux_offset) = 0;
	return 0;
}

static int
set_string(const struct conf_key *k, char *base, const char *v, char *reason,
	   size_t n)
{
	size_t len = strlen(v);

	if (len >= k->size) {
		fr_seterr(reason, n, "too long: %zu characters (at most %zu)",
		    len, k->size ? k->size - 1 : 0);
		return FR_ERANGE;
	}
	memcpy(base + k->offset, v, len + 1);
	return 0;
}

static int
set_integer(const struct conf_key *k, char *base, const char *v,
	    char *reason, size_t n)
{
	char *end;
	int u64 = k->type == CONF_UINT64;
	long long s = 0;
	unsigned long long u = 0;
	int rc;

	/* strtoull would take "-1" as 2^64 - 1. */
	if (v[0] == '\0' || (u64 && v[0] == '-')) {
		end = (char *)v;
	} else {
		errno = 0;
		if (u64)
			u = strtoull(v, &end, 10);
		else
			s = strtoll(v, &end, 10);
	}
	if (end == v || *end != '\0') {
		fr_seterr(reason, n, "expected a whole number%s, e.g. 42",
		    u64 ? " >= 0" : "");
		return FR_EPARSE;
	}
	if (errno == ERANGE) {
		fr_seterr(reason, n, "out of range of %s 64-bit integer",
		    u64 ? "an unsigned" : "a signed");
		return FR_ERANGE;
	}
	rc = check_range(k, u64 ? (double)u : (double)s, reason, n);
	if (rc < 0)
		return rc;
	if (u64)
		*(uint64_t *)(base + k->offset) = u;
	else
		*(long long *)(base + k->offset) = s;
	return 0;
}

static int
set_bool(const struct conf_key *k, char *base, const char *v, char *reason,
	 size_t n)
{
	static const char *const yes[] = { "yes", "true", "on", "1" };
	static const char *const no[] = { "no", "false", "off", "0" };

	for (size_t i = 0; i < sizeof yes / sizeof yes[0]; i++) {
		if (strcasecmp(v, yes[i]) == 0 || strcasecmp(v, no[i]) == 0) {
			*(int *)(base + k->offset) = strcasecmp(v, yes[i]) == 0;
			return 0;
		}
	}
	fr_seterr(reason, n, "expected yes or no (or true/false, on/off, 1/0)");
	return FR_EINVAL;
}

static int
set_choice(const struct conf_key *k, char *base, const char *v, char *reason,
	   size_t n)
{
	for (int i = 0; k->choices != NULL && k->choices[i] != NULL; i++) {
		if (strcmp(v, k->choices[i]) == 0) {
			*(int *)(base + k->offset) = i;
			return 0;
		}
	}
	fr_seterr(reason, n, "expected ");
	describe(k, reason + strlen(reason), n - strlen(reason));
	return FR_EINVAL;
}

static int
set_mesh(const struct conf_key *k, char *base, const char *v, char *reason,
	 size_t n)
{
	double dmin, dmax;
	int rc;

	rc = units_parse_mesh(v, &dmin, &dmax, reason, n);
	if (rc == 0)
		rc = set_string(k, base, v, reason, n);
	if (rc < 0)
		return rc;
	*(double *)(base + k->offset2) = dmin;
	*(double *)(base + k->aux_offset) = dmax;
	return 0;
}

/* Convert value (blanks around it ignored) as k says and store it. */
static int
apply(const struct conf_key *k, void *obj, const char *value, char *reason,
      size_t n)
{
	char v[VALUE_MAX];
	const char *s = value, *e;

	while (fr_is_space(*s))
		s++;
	e = s + strlen(s);
	while (e > s && fr_is_space(e[-1]))
		e--;
	if ((size_t)(e - s) >= sizeof v) {
		fr_seterr(reason, n, "value too long (at most %zu characters)",
		    sizeof v - 1);
		return FR_ERANGE;
	}
	memcpy(v, s, (size_t)(e - s));
	v[e - s] = '\0';
	switch (k->type) {
	case CONF_QTY:
	case CONF_QTY_AUTO:
		return set_qty(k, obj, v, reason, n);
	case CONF_STRING:
		return set_string(k, obj, v, reason, n);
	case CONF_INT:
	case CONF_UINT64:
		return set_integer(k, obj, v, reason, n);
	case CONF_BOOL:
		return set_bool(k, obj, v, reason, n);
	case CONF_CHOICE:
		return set_choice(k, obj, v, reason, n);
	case CONF_MESH:
		return set_mesh(k, obj, v, reason, n);
	}
	fr_seterr(reason, n, "key table: unknown type %d", (int)k->type);
	return FR_EINVAL;
}

static const struct seen *
find_seen(const struct ctx *c, const char *section, const char *key)
{
	for (size_t i = 0; i < c->nseen; i++)
		if (strcmp(c->seen[i].section, section) == 0 &&
		    strcmp(c->seen[i].key, key) == 0)
			return &c->seen[i];
	return NULL;
}

static int
add_seen(struct ctx *c, const char *section, const char *key, char *reason,
	 size_t n)
{
	struct seen s = { strdup(section), strdup(key), c->line };

	if (c->nseen == c->cap) {
		size_t cap = c->cap ? 2 * c->cap : 16;
		struct seen *p = realloc(c->seen, cap * sizeof *p);
		if (p == NULL)
			goto nomem;
		c->seen = p;
		c->cap = cap;
	}
	if (s.section == NULL || s.key == NULL)
		goto nomem;
	c->seen[c->nseen++] = s;
	return 0;
nomem:
	free(s.section);
	free(s.key);
	fr_seterr(reason, n, "out of memory");
	return FR_ENOMEM;
}

/* inih passes an indented line after a key as another value of that key
 * (INI_ALLOW_MULTILINE): refuse it, naming the line it would continue.
 * True (reason set) when it does. */
static bool
continues(const struct ctx *c, const struct seen *prev, const char *section,
	  const char *key, char *reason, size_t n)
{
	if (c->curlen > 0 && (c->cur[0] == ' ' || c->cur[0] == '\t') &&
	    prev != NULL && strcmp(prev->section, section) == 0 &&
	    strcmp(prev->key, key) == 0) {
		fr_seterr(reason, n, "indented line continues the value of '%s' "
		    "from line %d; multi-line values are not allowed (remove "
		    "the leading blanks)", key, prev->line);
		return true;
	}
	return false;
}

/* Take one key=value inih found on line c->line. */
static int
take(struct ctx *c, const char *section, const char *key, const char *value,
     char *reason, size_t n)
{
	const struct seen *prev = c->nseen ? &c->seen[c->nseen - 1] : NULL;
	const struct seen *dup = find_seen(c, section, key);
	const struct conf_key *k;
	int rc;

	if (continues(c, prev, section, key, reason, n))
		return FR_EPARSE;
	if (dup != NULL) {
		fr_seterr(reason, n, "duplicate key (first given on line %d)",
		    dup->line);
		return FR_EPARSE;
	}
	k = find_key(c->keys, c->nkeys, section, key);
	if (k != NULL) {
		rc = apply(k, c->obj, value, reason, n);
	} else if (c->other != NULL && section[0] != '\0' &&
	    !section_known(c->keys, c->nkeys, section)) {
		rc = c->other(c->obj, section, key, value, reason, n);
		if (rc == 0 && reason[0] == '\0')
			other_unknown(c->keys, c->nkeys, section, key, reason,
			    n);
		if (rc == 0)
			rc = FR_ENOTFOUND;
		else if (rc < 0 && reason[0] == '\0')
			fr_seterr(reason, n, "%s", fr_strerror(rc));
	} else {
		rc = unknown_key(c->keys, c->nkeys, section, key, reason, n);
	}
	if (rc < 0)
		return rc;
	return add_seen(c, section, key, reason, n);
}

/* conf_scan_text: the reader's own checks, then the caller's function,
 * whose message (it names the line itself) is kept as it is.  Returns 1
 * when err is already complete. */
static int
scan_take(struct ctx *c, const char *section, const char *key, const char *value,
	  char *reason, size_t n, int *rcp)
{
	const struct seen *prev = c->nseen ? &c->seen[c->nseen - 1] : NULL;
	int rc;

	if (continues(c, prev, section, key, reason, n)) {
		*rcp = FR_EPARSE;
		return 0;
	}
	rc = c->scan(c->scan_user, c->line, section, key, value, c->err, c->errlen);
	if (rc < 0) {
		if (c->err != NULL && c->errlen > 0 && c->err[0] == '\0')
			fr_seterr(c->err, c->errlen, "%s:%d: [%s] %s = '%s': %s", c->path,
			    c->line, section, key, value, fr_strerror(rc));
		*rcp = rc;
		return 1;
	}
	/* Only the last key is needed (for continuation lines): keep one. */
	if (prev != NULL) {
		free(c->seen[0].section);
		free(c->seen[0].key);
		c->nseen = 0;
	}
	*rcp = add_seen(c, section, key, reason, n);
	return 0;
}

static int
handler(void *user, const char *section, const char *key, const char *value)
{
	struct ctx *c = user;
	char reason[FR_ERRLEN] = "";
	int rc;

	if (c->rc < 0)
		return 0;
	if (c->scan != NULL) {
		if (scan_take(c, section, key, value, reason, sizeof reason, &rc) == 1) {
			c->rc = rc;
			c->err_line = c->line;
			return 0;
		}
	} else {
		rc = take(c, section, key, value, reason, sizeof reason);
	}
	if (rc >= 0)
		return 1;
	c->rc = rc;
	c->err_line = c->line;
	fr_seterr(c->err, c->errlen, "%s:%d: [%s] %s = '%s': %s", c->path,
	    c->line, section, key, value, reason);
	return 0;
}

/* fgets() over the text, counting lines; NULL ends the parse. */
static char *
reader(char *str, int num, void *stream)
{
	struct ctx *c = stream;
	const char *s, *nl;
	size_t len;

	if (c->rc < 0 || c->pos >= c->len)
		return NULL;
	s = c->text + c->pos;
	nl = memchr(s, '\n', c->len - c->pos);
	len = nl != NULL ? (size_t)(nl - s) + 1 : c->len - c->pos;
	c->line++;
	c->cur = s;
	c->curlen = nl != NULL ? len - 1 : len;
	if (memchr(s, '\0', c->curlen) != NULL) {
		c->rc = FR_EPARSE;
		fr_seterr(c->err, c->errlen, "%s:%d: line contains a NUL byte "
		    "(expected a text file)", c->path, c->line);
	} else if (num < 2 || c->curlen > (size_t)num - 2) {
		c->rc = FR_EPARSE;
		fr_seterr(c->err, c->errlen, "%s:%d: line is %zu characters long "
		    "(at most %d: the INI reader cannot take longer lines)",
		    c->path, c->line, c->curlen, num - 2);
	}
	if (c->rc < 0) {
		c->err_line = c->line;
		return NULL;
	}
	memcpy(str, s, len);
	str[len] = '\0';
	c->pos += len;
	return str;
}

/* A line inih rejected itself: say what it wanted. */
static void
syntax_error(const struct ctx *c, int line)
{
	const char *s = c->text, *end = c->text + c->len, *e;

	for (int i = 1; i < line && s < end; i++) {
		const char *nl = memchr(s, '\n', (size_t)(end - s));
		s = nl != NULL ? nl + 1 : end;
	}
	while (s < end && fr_is_space(*s) && *s != '\n')
		s++;
	e = memchr(s, '\n', (size_t)(end - s));
	if (e == NULL)
		e = end;
	while (e > s && fr_is_space(e[-1]))
		e--;
	/* conf_scan_text keeps the wording its callers (the register map,
	 * the fault schedule) have always used. */
	fr_seterr(c->err, c->errlen, "%s:%d: '%.*s': %s", c->path, line,
	    (int)(e - s > 80 ? 80 : e - s), s, s < e && *s == '[' ?
	    (c->scan != NULL ? "malformed section header (expected [name])" :
	    "expected ']' to close the section name") :
	    (c->scan != NULL ? "no '=' (expected key = value)" :
	    "expected 'key = value' or '[section]'"));
}

static int
read_whole(const char *path, char **out, size_t *lenp, char *err,
	   size_t errlen)
{
	return fio_read_text(path, "a configuration file", FILE_MAX, out, lenp, err, errlen);
}

/* After the parse: every required key must have been given. */
static int
check_required(const struct ctx *c)
{
	char what[FR_ERRLEN];

	for (size_t i = 0; i < c->nkeys; i++) {
		const struct conf_key *k = &c->keys[i];
		if (!k->required || find_seen(c, k->section, k->key) != NULL)
			continue;
		describe(k, what, sizeof what);
		fr_seterr(c->err, c->errlen, "%s: [%s] %s: missing (expected %s)",
		    c->path, k->section, k->key, what);
		return FR_EMISSING;
	}
	return 0;
}

/* The parse proper, over text that c->text/c->len already point at. */
static int
parse_text(struct ctx *c)
{
	int line = ini_parse_stream(reader, c, handler, c);

	if (line == -2) {
		fr_seterr(c->err, c->errlen, "%s: out of memory", c->path);
		return FR_ENOMEM;
	}
	if (line > 0 && (c->rc == 0 || line < c->err_line)) {
		syntax_error(c, line);
		return FR_EPARSE;
	}
	return c->rc < 0 ? c->rc : check_required(c);
}

static void
ctx_free(struct ctx *c)
{
	for (size_t i = 0; i < c->nseen; i++) {
		free(c->seen[i].section);
		free(c->seen[i].key);
	}
	free(c->seen);
}

int
conf_load_text(const char *name, const char *text, size_t len,
	       const struct conf_key *keys, size_t nkeys, void *obj,
	       conf_other_fn other, char **text_out, char *err, size_t errlen)
{
	struct ctx c = { .path = name, .keys = keys, .nkeys = nkeys,
	    .obj = obj, .other = other, .err = err, .errlen = errlen,
	    .text = text, .len = len };
	char *copy = NULL;
	int rc;

	if (text_out != NULL)
		*text_out = NULL;
	if (name == NULL || (text == NULL && len > 0) || obj == NULL ||
	    (keys == NULL && nkeys > 0)) {
		fr_seterr(err, errlen, "conf_load_text: invalid argument");
		return FR_EINVAL;
	}
	/* The same bound a file has, so a text and the file it came from
	 * are accepted or refused alike. */
	if (len > FILE_MAX) {
		fr_seterr(err, errlen, "%s: %zu bytes (at most %zu for a "
		    "configuration)", name, len, FILE_MAX);
		return FR_ERANGE;
	}
	if (text_out != NULL) {
		if ((copy = malloc(len + 1)) == NULL) {
			fr_seterr(err, errlen, "%s: out of memory", name);
			return FR_ENOMEM;
		}
		if (len > 0)
			memcpy(copy, text, len);
		copy[len] = '\0';
	}
	if (text == NULL)
		c.text = "";
	rc = parse_text(&c);
	ctx_free(&c);
	if (rc == 0 && text_out != NULL) {
		*text_out = copy;
		copy = NULL;
	}
	free(copy);
	return rc;
}

int
conf_scan_text(const char *name, const char *text, size_t len, conf_scan_fn fn,
	       void *user, char *err, size_t errlen)
{
	struct ctx c = { .path = name, .scan = fn, .scan_user = user,
	    .obj = user, .err = err, .errlen = errlen, .text = text, .len = len };
	int rc;

	if (err != NULL && errlen > 0)
		err[0] = '\0';
	if (name == NULL || fn == NULL || (text == NULL && len > 0)) {
		fr_seterr(err, errlen, "conf_scan_text: invalid argument");
		return FR_EINVAL;
	}
	if (len > FILE_MAX) {
		fr_seterr(err, errlen, "%s: %zu bytes (at most %zu for a "
		    "configuration)", name, len, FILE_MAX);
		return FR_ERANGE;
	}
	if (text == NULL)
		c.text = "";
	rc = parse_text(&c);
	ctx_free(&c);
	return rc;
}

int
conf_load(const char *path, const struct conf_key *keys, size_t nkeys,
	  void *obj, conf_other_fn other, char **text_out,
	  char *err, size_t errlen)
{
	char *text = NULL;
	size_t len = 0;
	int rc;

	if (text_out != NULL)
		*text_out = NULL;
	if (path == NULL || obj == NULL || (keys == NULL && nkeys > 0)) {
		fr_seterr(err, errlen, "conf_load: invalid argument");
		return FR_EINVAL;
	}
	rc = read_whole(path, &text, &len, err, errlen);
	if (rc < 0)
		return rc;
	/* A file is its text: the one parse of conf_load_text, which need
	 * not copy what is already the caller's buffer. */
	rc = conf_load_text(path, text, len, keys, nkeys, obj, other, NULL, err, errlen);
	if (rc == 0 && text_out != NULL) {
		*text_out = text;
		text = NULL;
	}
	free(text);
	return rc;
}

int
conf_set(const struct conf_key *keys, size_t nkeys, void *obj,
	 const char *section, const char *key, const char *value,
	 char *err, size_t errlen)
{
	const struct conf_key *k;
	char reason[FR_ERRLEN] = "";
	int rc;

	if (obj == NULL || section == NULL || key == NULL || value == NULL ||
	    (keys == NULL && nkeys > 0)) {
		fr_seterr(err, errlen, "conf_set: invalid argument");
		return FR_EINVAL;
	}
	k = find_key(keys, nkeys, section, key);
	if (k == NULL)
		rc = unknown_key(keys, nkeys, section, key, reason,
		    sizeof reason);
	else
		rc = apply(k, obj, value, reason, sizeof reason);
	if (rc < 0)
		fr_seterr(err, errlen, "%s", reason);
	return rc;
}

/* It reads lines the way inih does: '=' or ':' separates, ';' and '#'
 * start comment lines, " ;" starts an inline comment.  Only the first 511
 * bytes of a line are looked at: conf_load rejects lines far shorter. */
int
conf_find_line(const char *text, const char *section, const char *key,
    char *val, size_t vlen)
{
	char line[512], cur[128] = "";
	const char *p = text;
	int no = 0;

	if (val != NULL && vlen > 0)
		val[0] = '\0';
	while (p != NULL && *p != '\0') {
		const char *eol = strchr(p, '\n');
		size_t n = eol != NULL ? (size_t)(eol - p) : strlen(p);
		char *s, *sep;

		no++;
		snprintf(line, sizeof(line), "%.*s", (int)(n < sizeof(line) ? n : sizeof(line) - 1), p);
		p = eol != NULL ? eol + 1 : NULL;
		s = fr_trim(line);
		if (*s == '[') {
			char *close = strchr(s, ']');

			if (close != NULL)
				*close = '\0';
			snprintf(cur, sizeof(cur), "%s", fr_trim(s + 1));
			if (key == NULL && strcmp(cur, section) == 0)
				return no;
			continue;
		}
		if (key == NULL || *s == ';' || *s == '#' || strcmp(cur, section) != 0)
			continue;
		sep = strpbrk(s, "=:");
		if (sep == NULL)
			continue;
		*sep = '\0';
		if (strcmp(fr_trim(s), key) != 0)
			continue;
		for (char *c = sep + 1; *c != '\0'; c++)
			if (*c == ';' && isspace((unsigned char)c[-1])) {
				*c = '\0';
				break;
			}
		if (val != NULL && vlen > 0)
			snprintf(val, vlen, "%s", fr_trim(sep + 1));
		return no;
	}
	return 0;
}
