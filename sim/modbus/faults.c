/* faults.c -- the fault schedule of fracsim serve. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "err.h"
#include "faults.h"
#include "units.h"

static const char *const kind_names[FAULT__COUNT] = {
	"drop", "delay", "exception", "freeze", "spike", "dropout",
	"pump_stall", "jack_leak",
};

const char *
fault_kind_name(enum fault_kind k)
{
	return (unsigned)k < FAULT__COUNT ? kind_names[k] : "?";
}

int
faults_active(const struct faults *fs, size_t i, double t)
{
	return i < fs->n && t >= fs->f[i].at && t < fs->f[i].at + fs->f[i].duration;
}

struct fload {
	struct faults       *fs;
	const struct regmap *m;
	const char          *path;
	int                  have_kind[FAULTS_MAX];
	int                  have_at[FAULTS_MAX];
};

static int
bad(struct fload *w, int line, const struct fault *f, const char *key, const char *val,
    const char *expect, char *err, size_t errlen)
{
	snprintf(err, errlen, "%s:%d: [fault %s] %s = '%s': expected %s", w->path, line,
		 f->name, key, val, expect);
	return FR_EPARSE;
}

static int
fault_key(struct fload *w, struct fault *f, int line, const char *key, const char *val,
	  char *err, size_t errlen)
{
	size_t i = (size_t)(f - w->fs->f);
	char uerr[256];
	int k;

	if (strcmp(key, "kind") == 0) {
		for (k = 0; k < FAULT__COUNT && strcmp(val, kind_names[k]) != 0; k++)
			;
		if (k == FAULT__COUNT)
			return bad(w, line, f, key, val, "drop, delay, exception, freeze, spike, "
				   "dropout, pump_stall or jack_leak", err, errlen);
		f->kind = (enum fault_kind)k;
		w->have_kind[i] = 1;
	} else if (strcmp(key, "at") == 0 || strcmp(key, "duration") == 0 ||
		   strcmp(key, "delay") == 0) {
		double *dst = key[0] == 'a' ? &f->at : key[1] == 'u' ? &f->duration : &f->delay;
		if (units_parse(val, UNITS_TIME, dst, uerr, sizeof uerr) < 0 || *dst < 0)
			return bad(w, line, f, key, val, "a time >= 0, e.g. 30 s", err, errlen);
		if (key[0] == 'a')
			w->have_at[i] = 1;
	} else if (strcmp(key, "device") == 0) {
		if ((f->device = regmap_dev_by_name(w->m, val)) < 0)
			return bad(w, line, f, key, val, "a [device] of the register map", err, errlen);
	} else if (strcmp(key, "channel") == 0) {
		if ((f->chan = chan_by_name(val)) < 0)
			return bad(w, line, f, key, val, "a channel name, e.g. dp", err, errlen);
	} else if (strcmp(key, "code") == 0) {
		char *end;
		long c;
		errno = 0;
		c = strtol(val, &end, 10);
		if (end == val || *end != '\0' || c < 1 || c > 11)
			return bad(w, line, f, key, val, "a Modbus exception code 1..11", err, errlen);
		f->code = (int)c;
	} else if (strcmp(key, "value") == 0) {
		/* Parsed against the kind's dimension once the section is read. */
		snprintf(f->value_text, sizeof f->value_text, "%s", val);
		f->value_line = line;
	} else {
		snprintf(err, errlen, "%s:%d: [fault %s] unknown key '%s' (expected kind, at, duration, "
			 "device, channel, delay, code, value)", w->path, line, f->name, key);
		return FR_EPARSE;
	}
	return 0;
}

static int
fault_line(void *user, int line, const char *section, const char *key, const char *val,
	   char *err, size_t errlen)
{
	struct fload *w = user;
	struct faults *fs = w->fs;
	struct fault *f;

	if (strncmp(section, "fault ", 6) != 0) {
		snprintf(err, errlen, "%s:%d: unknown section [%s] (expected [fault NAME])",
			 w->path, line, section);
		return FR_EPARSE;
	}
	f = fs->n > 0 ? &fs->f[fs->n - 1] : NULL;
	if (f == NULL || strcmp(f->name, section + 6) != 0) {
		if (fs->n == FAULTS_MAX || strlen(section + 6) >= 32) {
			snprintf(err, errlen, "%s:%d: [%s]: at most %d faults, names under 32 bytes",
				 w->path, line, section, FAULTS_MAX);
			return FR_ERANGE;
		}
		f = &fs->f[fs->n++];
		memset(f, 0, sizeof *f);
		snprintf(f->name, 32, "%s", section + 6);
		f->device = -1;
		f->chan = -1;
		f->code = 4;
		f->line = line;
	}
	return fault_key(w, f, line, key, val, err, errlen);
}

/* Kind-specific requirements, and the value in the kind's dimension. */
static int
check_fault(struct fload *w, size_t i, char *err, size_t errlen)
{
	struct fault *f = &w->fs->f[i];
	const char *vtext = f->value_text;
	int vline = f->value_line;
	char uerr[256];

	if (!w->have_kind[i] || !w->have_at[i] || !(f->duration > 0)) {
		snprintf(err, errlen, "%s: [fault %s]: needs kind, at and duration > 0", w->path, f->name);
		return FR_EMISSING;
	}
	if ((f->kind == FAULT_FREEZE || f->kind == FAULT_SPIKE || f->kind == FAULT_DROPOUT) &&
	    f->chan < 0) {
		snprintf(err, errlen, "%s: [fault %s]: kind %s needs a channel", w->path, f->name,
			 kind_names[f->kind]);
		return FR_EMISSING;
	}
	if (f->kind == FAULT_SPIKE || f->kind == FAULT_JACK_LEAK) {
		enum units_dim dim = f->kind == FAULT_SPIKE ? chan_info((enum chan)f->chan)->dim
							    : UNITS_STRESS_RATE;
		if (vline == 0) {
			snprintf(err, errlen, "%s: [fault %s]: kind %s needs a value", w->path, f->name,
				 kind_names[f->kind]);
			return FR_EMISSING;
		}
		if (units_parse(vtext, dim, &f->value, uerr, sizeof uerr) < 0) {
			snprintf(err, errlen, "%s:%d: [fault %s] value = '%s': %s", w->path, vline,
				 f->name, vtext, uerr);
			return FR_EUNIT;
		}
		/* A spike is a difference: in K, which the absolute-temperature
		 * parser reads unchanged (C and F would be offset). */
		if (dim == UNITS_TEMPERATURE) {
			size_t n = strlen(vtext);
			if (n == 0 || vtext[n - 1] != 'K') {
				snprintf(err, errlen, "%s:%d: [fault %s] value = '%s': a temperature "
					 "difference, write it in K (e.g. 5 K)", w->path, vline, f->name, vtext);
				return FR_EUNIT;
			}
		}
	}
	if (f->kind == FAULT_DELAY && !(f->delay > 0)) {
		snprintf(err, errlen, "%s: [fault %s]: kind delay needs delay > 0", w->path, f->name);
		return FR_EMISSING;
	}
	return 0;
}

int
faults_parse(struct faults *fs, const char *path, const char *text, const struct regmap *m,
	     char *err, size_t errlen)
{
	struct fload *w;
	int rc;

	memset(fs, 0, sizeof *fs);
	if ((w = calloc(1, sizeof *w)) == NULL) {
		snprintf(err, errlen, "%s: out of memory", path);
		return FR_ENOMEM;
	}
	w->fs = fs;
	w->m = m;
	w->path = path;
	rc = regmap_ini_scan(path, text, fault_line, w, err, errlen);
	for (size_t i = 0; rc == 0 && i < fs->n; i++)
		rc = check_fault(w, i, err, errlen);
	free(w);
	return rc;
}

int
faults_load(struct faults *fs, const char *path, const struct regmap *m, char *err, size_t errlen)
{
	char *text;
	int rc;

	if ((rc = regmap_read_file(path, &text, err, errlen)) < 0)
		return rc;
	rc = faults_parse(fs, path, text, m, err, errlen);
	free(text);
	return rc;
}
