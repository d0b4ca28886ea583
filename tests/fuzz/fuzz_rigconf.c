/* fuzz_rigconf.c -- the INI reader (conf.c) with the rig config's table:
 * rigconf_load on any text.  Properties: no sanitizer report; a refusal
 * has a one-line message. */
#include "err.h"
#include "rigconf.h"
#include "fuzz.h"
#include "fuzz_ini_check.h"

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	struct rigconf c;
	char err[FR_ERRLEN] = "";
	int rc = rigconf_load(&c, fuzz_file("fracrig.conf", data, size), err, sizeof err);

	fuzz_check_err("rigconf_load", rc, err);
	fuzz_debug("rigconf_load: %d %s", rc, err);
	if (rc == 0)
		rigconf_clear(&c);
	return 0;
}
