/* tc_assert.h -- cmocka assertions the C tests share.  Include after
 * <cmocka.h>.  Header only (static inline): a test includes what it uses
 * and links nothing more. */
#ifndef FR_TC_ASSERT_H
#define FR_TC_ASSERT_H

#include <math.h>
#include <stdarg.h>
#include <string.h>

/* got within tol of want, relatively (|got - want| <= tol |want|). */
static inline void
tc_rel(double got, double want, double tol)
{
	if (!(fabs(got - want) <= tol * fabs(want)))
		fail_msg("got %.17g, want %.17g (rel tol %g)", got, want, tol);
}

/* The same, naming what is compared. */
static inline void
tc_rel_what(const char *what, double got, double want, double tol)
{
	double d = fabs(got - want);

	if (!(d <= tol * fabs(want)))
		fail_msg("%s: got %.17g, want %.17g (rel %.3g > %.3g)", what, got, want,
			 want != 0.0 ? d / fabs(want) : d, tol);
}

/* Every piece (a NULL-terminated list) is in text, which is one line: the
 * pieces of an error message a test expects.  what names the case. */
static inline void
tc_has_allv(const char *what, const char *text, va_list ap)
{
	const char *piece;

	if (strchr(text, '\n') != NULL)
		fail_msg("%s: more than one line: \"%s\"", what, text);
	while ((piece = va_arg(ap, const char *)) != NULL)
		if (strstr(text, piece) == NULL)
			fail_msg("%s: '%s' not in \"%s\"", what, piece, text);
}

static inline void
tc_has_all(const char *what, const char *text, ...)
{
	va_list ap;

	va_start(ap, text);
	tc_has_allv(what, text, ap);
	va_end(ap);
}

#endif
