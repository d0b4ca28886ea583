/* util.h -- the small helpers every layer needs, written once here rather
 * than as a static copy in each file that wants one.
 *
 *   fr_mono_s   seconds on CLOCK_MONOTONIC, for intervals, timeouts and
 *               pacing: it never steps when the wall clock is set.  Its
 *               origin is arbitrary; only differences mean anything.
 *   fr_wall_s   seconds since the Unix epoch on CLOCK_REALTIME, for times
 *               that are stored or compared with stored ones (the upload
 *               outbox's next attempt).
 *   fr_trim     strip white space (fr_is_space) from both ends of s, in
 *               place; returns the first character kept.
 *   fr_is_space white space as isspace() has it in the C locale (space,
 *               \t \n \v \f \r), whatever the process's locale.
 *
 * None allocates or fails.  (The error writer fr_seterr is in err.h.) */
#ifndef FR_UTIL_H
#define FR_UTIL_H

#include <stdbool.h>

double fr_mono_s(void);
double fr_wall_s(void);
char  *fr_trim(char *s);
bool   fr_is_space(char c);

#endif
