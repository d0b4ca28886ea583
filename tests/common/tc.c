/* tc.c -- the plain helpers of the C tests (tc.h). */
#define _XOPEN_SOURCE 700
#include <errno.h>
#include <ftw.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "tc.h"

const char tc_recipe_short[] =
	"[test]\nname = short\noperator = it\nsample = s-1\n"
	"[cell]\nlength = 10 cm\nwidth = 5 cm\n"
	"[proppant]\nmesh = 20/40\nloading = 5 kg/m2\ntype = ceramic\n"
	"[fluid]\nname = 2 wt% KCl brine\nviscosity = auto\nsalinity = 2 %\n"
	"[conditions]\ntemperature = 26 C\nback_pressure = 1 atm\nflow = 200 mL/min\n"
	"ramp = 3 MPa/min\n[fines]\nfraction = 0 %\n"
	"[stages]\nstress = 3 MPa, 9 MPa\nhold = 3 min\n"
	"[stability]\nwindow = 1 min\nthreshold = 1 %\ntimeout = 30 min\n"
	"measure = 1 min\ntick = 1 s\n";

const char *
tc_src(const char *rel, char *buf, size_t n)
{
	const char *dir = getenv("FRACRIG_SRCDIR");

	if (dir == NULL || *dir == '\0')
		snprintf(buf, n, "%s", rel);
	else
		snprintf(buf, n, "%s/%s", dir, rel);
	return buf;
}

int
tc_tmpdir(char *buf, size_t n, const char *tag)
{
	const char *tmp = getenv("TMPDIR");
	int len = snprintf(buf, n, "%s/fracrig-%s.XXXXXX", tmp != NULL && *tmp ? tmp : "/tmp", tag);

	if (len < 0 || (size_t)len >= n) {
		errno = ENAMETOOLONG;
		return -1;
	}
	return mkdtemp(buf) != NULL ? 0 : -1;
}

static int
rm_one(const char *path, const struct stat *st, int type, struct FTW *ftw)
{
	(void)st;
	(void)ftw;
	return type == FTW_DP ? rmdir(path) : unlink(path);
}

int
tc_rmtree(const char *dir)
{
	/* Depth first, not following links: what a test made, nothing else. */
	return nftw(dir, rm_one, 16, FTW_DEPTH | FTW_PHYS);
}

int
tc_write(const char *path, const char *text)
{
	FILE *f = fopen(path, "wb");
	size_t len = strlen(text);
	int ok;

	if (f == NULL)
		return -1;
	ok = fwrite(text, 1, len, f) == len;
	return fclose(f) == 0 && ok ? 0 : -1;
}

int
tc_tmpfile(char *buf, size_t n, const char *tag, const char *text)
{
	const char *tmp = getenv("TMPDIR");
	int len = snprintf(buf, n, "%s/fracrig-%s-XXXXXX", tmp != NULL && *tmp ? tmp : "/tmp", tag);
	size_t size = strlen(text);
	int fd, ok;

	if (len < 0 || (size_t)len >= n) {
		errno = ENAMETOOLONG;
		return -1;
	}
	if ((fd = mkstemp(buf)) < 0)
		return -1;
	ok = write(fd, text, size) == (ssize_t)size;
	if (close(fd) < 0 || !ok) {
		unlink(buf);
		return -1;
	}
	return 0;
}

int
tc_modbus_map(char *buf, size_t n, int port_a, int port_b, const char *stale)
{
	static const struct { const char *name, *dev, *rest; } ch[] = {
		{ "stress_sp", "a", "holding 0 float32_abcd MPa" },
		{ "ramp_sp",   "a", "holding 2 float32_dcba MPa/min" },
		{ "flow_sp",   "a", "holding 4 float32_badc mL/min" },
		{ "bpr_sp",    "a", "holding 6 float32_cdab MPa" },
		{ "temp_sp",   "a", "holding 8 i16 C scale=0.01" },
		{ "stir_sp",   "a", "holding 9 u16 rpm scale=0.1" },
		{ "fines_sp",  "a", "holding 10 u16 ppm scale=10" },
		{ "route_sp",  "a", "holding 11 u16 0/1" },
		{ "stress",    "a", "input 0 float32_abcd MPa" },
		{ "flow",      "a", "input 2 float32_cdab mL/min" },
		{ "pump_vol",  "a", "input 4 i32 mL scale=0.001" },
		{ "p_out",     "a", "input 6 float32_badc kPa" },
		{ "p_in",      "a", "input 8 float32_dcba kPa" },
		{ "dp",        "b", "input 100 float32_abcd Pa" },
		{ "temp",      "b", "input 102 i16 C scale=0.01" },
		{ "width_l",   "b", "input 103 float32_cdab mm" },
		{ "width_r",   "b", "input 105 float32_dcba mm" },
		{ "stir",      "b", "input 107 u16 rpm scale=0.1" },
		{ "status",    "b", "holding 120 u16 bits" },
	};
	size_t off = 0;
	int len;

#define PUT(...) do { \
		len = snprintf(buf + off, n - off, __VA_ARGS__); \
		if (len < 0 || (size_t)len >= n - off) \
			return -1; \
		off += (size_t)len; \
	} while (0)
	PUT("[device a]\naddress = 127.0.0.1:%d\nunit = 1\n", port_a);
	if (port_b != 0)
		PUT("[device b]\naddress = 127.0.0.1:%d\nunit = 2\n", port_b);
	PUT("[channels]\n");
	for (size_t i = 0; i < sizeof ch / sizeof ch[0]; i++) {
		size_t k = strlen(ch[i].name);
		const char *p = stale;
		int is_stale = 0;

		/* A whole word of the list, so "stress" is not "stress_sp". */
		while (p != NULL && (p = strstr(p, ch[i].name)) != NULL) {
			if ((p == stale || p[-1] == ' ') && (p[k] == '\0' || p[k] == ' '))
				is_stale = 1;
			p += k;
		}
		PUT("%-9s = %s %s%s\n", ch[i].name, port_b != 0 ? ch[i].dev : "a", ch[i].rest,
		    is_stale ? " stale" : "");
	}
#undef PUT
	return 0;
}
