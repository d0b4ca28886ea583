/* fuzz_ini_check.h -- the property every INI loader's error must have:
 * a failure says why, on one line (the standard for bad input).  Inline:
 * the four INI targets include it. */
#ifndef FR_FUZZ_INI_CHECK_H
#define FR_FUZZ_INI_CHECK_H

#include <string.h>
#include "fuzz.h"

static inline void
fuzz_check_err(const char *what, int rc, const char *err)
{
	if (rc >= 0)
		return;
	if (err[0] == '\0')
		fuzz_fail("%s: failed (%d) with an empty message", what, rc);
	if (strchr(err, '\n') != NULL)
		fuzz_fail("%s: message on more than one line: %s", what, err);
}

#endif
