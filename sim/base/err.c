/* err.c -- names for the codes of err.h, and the error writer. */
#include <stdarg.h>
#include <stdio.h>
#include "err.h"

void
fr_seterr(char *err, size_t errlen, const char *fmt, ...)
{
	va_list ap;

	if (err == NULL || errlen == 0)
		return;
	va_start(ap, fmt);
	vsnprintf(err, errlen, fmt, ap);
	va_end(ap);
}

int
fr_fail(char *err, size_t errlen, int code, const char *fmt, ...)
{
	va_list ap;

	if (err != NULL && errlen > 0) {
		va_start(ap, fmt);
		vsnprintf(err, errlen, fmt, ap);
		va_end(ap);
	}
	return code;
}

const char *
fr_strerror(int code)
{
	switch (code) {
	case FR_OK:        return "success";
	case FR_EINVAL:    return "invalid argument";
	case FR_ENOMEM:    return "out of memory";
	case FR_EIO:       return "input/output error";
	case FR_EPARSE:    return "parse error";
	case FR_EUNIT:     return "bad unit";
	case FR_ERANGE:    return "value out of range";
	case FR_ESTATE:    return "invalid state";
	case FR_EDB:       return "database error";
	case FR_ESAFETY:   return "safety limit violated";
	case FR_EABORT:    return "aborted";
	case FR_ENOTFOUND: return "not found";
	case FR_EDRIVER:   return "driver error";
	case FR_EMISSING:  return "missing key";
	}
	return "unknown error";
}
