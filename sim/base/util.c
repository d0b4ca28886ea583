/* util.c -- the small helpers of util.h. */
#include <string.h>
#include <time.h>
#include "util.h"

static double
seconds(clockid_t id)
{
	struct timespec ts;

	clock_gettime(id, &ts);
	return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

double
fr_mono_s(void)
{
	return seconds(CLOCK_MONOTONIC);
}

double
fr_wall_s(void)
{
	return seconds(CLOCK_REALTIME);
}

bool
fr_is_space(char c)
{
	return c == ' ' || c == '\t' || c == '\r' || c == '\n' ||
	    c == '\f' || c == '\v';
}

char *
fr_trim(char *s)
{
	char *e;

	while (fr_is_space(*s))
		s++;
	e = s + strlen(s);
	while (e > s && fr_is_space(e[-1]))
		*--e = '\0';
	return s;
}
