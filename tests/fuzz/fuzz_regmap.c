/* fuzz_regmap.c -- the register map reader (regmap.c's INI scanner and
 * map checks) on any text, through regmap_load as the driver calls it;
 * for a map it accepts, every channel's codec (regmap_encode, then
 * regmap_decode) on a few values, with and without clamping.  Properties:
 * no sanitizer report; a refusal has a one-line message; a value that
 * encodes without clamping decodes to a number (or NaN for NaN). */
#include <math.h>
#include "err.h"
#include "regmap.h"
#include "fuzz.h"
#include "fuzz_ini_check.h"

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static struct regmap m;
	static const double v[] = { 0, 1, -1, 1e5, -3.5e7, 1e-9, 1e300, NAN, INFINITY };
	char err[FR_ERRLEN] = "";
	int rc = regmap_load(&m, fuzz_file("registers.ini", data, size), err, sizeof err);

	fuzz_check_err("regmap_load", rc, err);
	fuzz_debug("regmap_load: %d %s", rc, err);
	if (rc < 0)
		return 0;
	for (int c = 0; c < CH_COUNT; c++) {
		const struct regmap_chan *rc_ = &m.chan[c];
		for (size_t i = 0; i < sizeof v / sizeof v[0]; i++) {
			uint16_t w[2] = { 0, 0 };
			if (regmap_encode(rc_, v[i], w, 0) == 0) {
				double back = regmap_decode(rc_, w);
				if (isnan(v[i]) != isnan(back) && isfinite(rc_->a) && rc_->a != 0)
					fuzz_fail("%s: %g encodes as %s and decodes to %g",
						  chan_info((enum chan)c)->name, v[i],
						  regmap_enc_name(rc_->enc), back);
			}
			(void)regmap_encode(rc_, v[i], w, 1);
			(void)regmap_decode(rc_, w);
		}
	}
	return 0;
}
