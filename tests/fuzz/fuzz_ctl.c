/* fuzz_ctl.c -- the control socket's request parser, ctl_parse_request,
 * with no socket (the end-to-end path is fuzz_ctl_socket.c, which costs a
 * connection per input and so runs a hundred times slower):
 *   1. on every line of the input (split at '\n'), and on the whole input
 *      as one line;
 *   2. on the whole input padded with trailing blanks to exactly
 *      CTL_MAX_LINE bytes, which must be judged as the input is (JSON
 *      ignores blanks, and a line of the limit fits it);
 *   3. on that padded line one byte longer, which must be refused as too
 *      long whatever it holds.
 * Properties: no sanitizer report; the parser returns 0 with an object
 * whose "cmd" is a string, or < 0 with a message and no object. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <jansson.h>
#include "control.h"
#include "err.h"
#include "fuzz.h"

/* 0 accepted, else the parser's code; fuzz_fail on a broken contract. */
static int
parse_one(const char *line, size_t n)
{
	char err[FR_ERRLEN] = "";
	json_t *req = (json_t *)1;
	int rc = ctl_parse_request(line, n, &req, err, sizeof err);

	if (rc == 0) {
		if (!json_is_object(req) || !json_is_string(json_object_get(req, "cmd")))
			fuzz_fail("ctl_parse_request accepted a request without a string cmd");
		json_decref(req);
	} else if (rc > 0 || req != NULL || err[0] == '\0') {
		fuzz_fail("ctl_parse_request failed (%d) with %s", rc,
			  req != NULL ? "an object" : "no message");
	}
	return rc;
}

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static char pad[CTL_MAX_LINE + 1];
	const char *p = (const char *)data, *end = p + size;
	int whole;

	while (p < end) {
		const char *nl = memchr(p, '\n', (size_t)(end - p));
		size_t n = nl != NULL ? (size_t)(nl - p) : (size_t)(end - p);
		parse_one(p, n);
		p += n + 1;
	}
	whole = parse_one((const char *)data, size);
	if (size < CTL_MAX_LINE) {
		memcpy(pad, data, size);
		memset(pad + size, ' ', sizeof pad - size);
		/* A NUL or a lone value stays refused, a request stays one. */
		if ((parse_one(pad, CTL_MAX_LINE) == 0) != (whole == 0))
			fuzz_fail("a request padded to exactly %d bytes is judged otherwise "
				  "(%s unpadded)", CTL_MAX_LINE, whole == 0 ? "accepted" : "refused");
		if (parse_one(pad, CTL_MAX_LINE + 1) != FR_ERANGE)
			fuzz_fail("a line of %d bytes is not refused as too long", CTL_MAX_LINE + 1);
	}
	return 0;
}
