/* err.h -- the one error space of fracrig.
 *
 * Every function that can fail returns 0 or one of these negative codes.  A
 * message that reaches a person is written by the failing function into a
 * caller-supplied buffer (char *err, size_t errlen) and names the file, line,
 * key or channel, the value and what was expected.  Codes are never reused. */
#ifndef FR_ERR_H
#define FR_ERR_H

#include <stddef.h>

enum fr_err {
	FR_OK        = 0,
	FR_EINVAL    = -1,   /* an argument or value is outside its domain */
	FR_ENOMEM    = -2,   /* allocation failed */
	FR_EIO       = -3,   /* a file or device could not be read or written */
	FR_EPARSE    = -4,   /* malformed text (INI line, number, list) */
	FR_EUNIT     = -5,   /* unknown unit, or a unit of the wrong dimension */
	FR_ERANGE    = -6,   /* value outside the allowed range or limit */
	FR_ESTATE    = -7,   /* operation not valid in the current state */
	FR_EDB       = -8,   /* SQLite error */
	FR_ESAFETY   = -9,   /* a safety limit was violated */
	FR_EABORT    = -10,  /* the test was aborted */
	FR_ENOTFOUND = -11,  /* no such test, channel, backend, file */
	FR_EDRIVER   = -12,  /* the driver backend failed */
	FR_EMISSING  = -13,  /* a required key or section is missing */
};

/* Size of an error buffer that always holds a whole message. */
#define FR_ERRLEN 512

const char *fr_strerror(int code);

/* Write a message into err, printf style, truncated to errlen; nothing
 * when err is NULL or errlen is 0 (the caller does not want the text). */
__attribute__((format(printf, 3, 4)))
void fr_seterr(char *err, size_t errlen, const char *fmt, ...);

/* The same, then return code: `return fr_fail(err, n, FR_EINVAL, "…", …);`. */
__attribute__((format(printf, 4, 5)))
int fr_fail(char *err, size_t errlen, int code, const char *fmt, ...);

#endif
