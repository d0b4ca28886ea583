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
	const struct fault *f;

	if (i >= fs->n)
		return 0;
	f = &fs->f[i];
	if (f->after > 0 ? f->before < f->after : !(t >= f->at))
		return 0;
	return f->reads > 0 ? f->seen < f->reads : t < f->at + f->duration;
}

/* Whether a read of device dev, table, registers [addr, addr + n) is one
 * that fault f counts (faults.h). */
static int
concerns(const struct fault *f, const struct regmap *m, int dev, enum regmap_table table,
	 int addr, int n)
{
	const struct regmap_chan *rc;

	switch (f->kind) {
	case FAULT_DROP:
	case FAULT_DELAY:
	case FAULT_EXCEPTION:
	case FAULT_PUMP_STALL:
	case FAULT_JACK_LEAK:
		return f->device < 0 || f->device == dev;
	case FAULT_FREEZE:
	case FAULT_SPIKE:
	case FAULT_DROPOUT:
		rc = &m->chan[f->chan];
		return rc->mapped && rc->dev == dev && rc->table == table &&
		       rc->addr < addr + n && rc->addr + regmap_width(rc->enc) > addr;
	default:
		return 0;
	}
}

void
faults_count_read(struct faults *fs, const struct regmap *m, double t, int dev,
		  enum regmap_table table, int addr, int n)
{
	if (!(t >= 0))
		return;        /* no test yet: nothing counts */
	for (size_t i = 0; i < fs->n; i++) {
		struct fault *f = &fs->f[i];
		if (!concerns(f, m, dev, table, addr, n))
			continue;
		/* One read counts once: towards the start, or the end. */
		if (f->after > 0 && f->before < f->after)
			f->before++;
		else if (f->reads > 0 && f->kind != FAULT_DROP && faults_active(fs, i, t))
			f->seen++;
	}
}

void
faults_count_refused(struct faults *fs, double t)
{
	for (size_t i = 0; i < fs->n; i++)
		if (fs->f[i].reads > 0 && fs->f[i].kind == FAULT_DROP && faults_active(fs, i, t))
			fs->f[i].seen++;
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
	} else if (strcmp(key, "code") == 0 || strcmp(key, "reads") == 0 ||
		   strcmp(key, "after") == 0) {
		int code = key[0] == 'c';
		char *end;
		long c;
		errno = 0;
		c = strtol(val, &end, 10);
		if (end == val || *end != '\0' || errno != 0 || c < 1 || (code && c > 11) ||
		    c > 1000000000L)
			return bad(w, line, f, key, val, code ? "a Modbus exception code 1..11"
				   : "a whole number of reads >= 1", err, errlen);
		if (code)
			f->code = (int)c;
		else if (key[0] == 'r')
			f->reads = c;
		else
			f->after = c;
	} else if (strcmp(key, "value") == 0) {
		/* Parsed against the kind's dimension once the section is read. */
		snprintf(f->value_text, sizeof f->value_text, "%s", val);
		f->value_line = line;
	} else {
		snprintf(err, errlen, "%s:%d: [fault %s] unknown key '%s' (expected kind, at, after, "
			 "duration, reads, device, channel, delay, code, value)", w->path, line, f->name, key);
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

	if (!w->have_kind[i] || !(w->have_at[i] || f->after > 0) ||
	    !(f->duration > 0 || f->reads > 0)) {
		snprintf(err, errlen, "%s: [fault %s]: needs kind, at (or after) and duration > 0 "
			 "(or reads)", w->path, f->name);
		return FR_EMISSING;
	}
	if ((f->duration > 0 && f->reads > 0) || (w->have_at[i] && f->after > 0)) {
		snprintf(err, errlen, "%s: [fault %s]: %s, not both (it %s one way)", w->path,
			 f->name, f->after > 0 && w->have_at[i] ? "at or after" : "duration or reads",
			 f->after > 0 && w->have_at[i] ? "starts" : "ends");
		return FR_EINVAL;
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
