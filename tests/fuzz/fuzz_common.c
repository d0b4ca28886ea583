/* fuzz_common.c -- the helpers of fuzz.h. */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "fuzz.h"

static char dir[256];
static struct {
	char name[64];
	char path[320];
} files[16];
static size_t nfiles;

const char *
fuzz_srcdir(void)
{
	const char *s = getenv("FRACRIG_SRCDIR");

	return s != NULL && s[0] != '\0' ? s : ".";
}

const char *
fuzz_src(const char *rel)
{
	static char buf[1024];

	snprintf(buf, sizeof buf, "%s/%s", fuzz_srcdir(), rel);
	return buf;
}

/* Everything in the directory (the scratch database and its WAL too). */
static void
cleanup(void)
{
	DIR *d;
	struct dirent *e;
	char path[600];

	if (dir[0] == '\0' || (d = opendir(dir)) == NULL)
		return;
	while ((e = readdir(d)) != NULL) {
		if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
			continue;
		snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
		unlink(path);
	}
	closedir(d);
	rmdir(dir);
}

const char *
fuzz_dir(void)
{
	if (dir[0] == '\0') {
		const char *t = getenv("TMPDIR");
		snprintf(dir, sizeof dir, "%s/fracrig-fuzz-XXXXXX", t != NULL && t[0] ? t : "/tmp");
		if (mkdtemp(dir) == NULL)
			fuzz_fail("mkdtemp %s: %s", dir, strerror(errno));
		atexit(cleanup);
	}
	return dir;
}

void
fuzz_debug(const char *fmt, ...)
{
	static int on = -1;
	va_list ap;

	if (on < 0)
		on = getenv("FUZZ_DEBUG") != NULL;
	if (!on)
		return;
	va_start(ap, fmt);
	vfprintf(stderr, fmt, ap);
	va_end(ap);
	fputc('\n', stderr);
}

void
fuzz_fail(const char *fmt, ...)
{
	va_list ap;

	fputs("fuzz: property broken: ", stderr);
	va_start(ap, fmt);
	vfprintf(stderr, fmt, ap);
	va_end(ap);
	fputc('\n', stderr);
	abort();
}

static const char *
path_of(const char *name)
{
	for (size_t i = 0; i < nfiles; i++)
		if (strcmp(files[i].name, name) == 0)
			return files[i].path;
	if (nfiles == sizeof files / sizeof files[0])
		fuzz_fail("fuzz_file: more than %zu names", nfiles);
	snprintf(files[nfiles].name, sizeof files[nfiles].name, "%s", name);
	snprintf(files[nfiles].path, sizeof files[nfiles].path, "%s/%s", fuzz_dir(), name);
	return files[nfiles++].path;
}

const char *
fuzz_file(const char *name, const void *data, size_t size)
{
	const char *path = path_of(name);
	const char *p = data;
	int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);

	if (fd < 0)
		fuzz_fail("open %s: %s", path, strerror(errno));
	while (size > 0) {
		ssize_t w = write(fd, p, size);
		if (w < 0 && errno == EINTR)
			continue;
		if (w <= 0)
			fuzz_fail("write %s: %s", path, strerror(errno));
		p += w;
		size -= (size_t)w;
	}
	close(fd);
	return path;
}

const char *
fuzz_copy(const char *rel, const char *name)
{
	FILE *f = fopen(fuzz_src(rel), "rb");
	char buf[1 << 16];
	size_t n;

	if (f == NULL)
		fuzz_fail("%s: %s (run from the source tree or set FRACRIG_SRCDIR)",
			  fuzz_src(rel), strerror(errno));
	n = fread(buf, 1, sizeof buf, f);
	fclose(f);
	return fuzz_file(name, buf, n);
}

const char *
fuzz_copy_bare(const char *rel, const char *name)
{
	FILE *f = fopen(fuzz_src(rel), "rb");
	static char buf[1 << 16];
	char line[1024];
	size_t n = 0;

	if (f == NULL)
		fuzz_fail("%s: %s (run from the source tree or set FRACRIG_SRCDIR)",
			  fuzz_src(rel), strerror(errno));
	while (fgets(line, sizeof line, f) != NULL) {
		size_t k = strlen(line);
		if (line[0] == '#' || line[0] == ';' || line[0] == '\n' || n + k >= sizeof buf)
			continue;
		memcpy(buf + n, line, k);
		n += k;
	}
	fclose(f);
	return fuzz_file(name, buf, n);
}

uint8_t
fuzz_u8(struct fuzz_in *in)
{
	uint8_t v = 0;

	if (in->n > 0) {
		v = in->p[0];
		in->p++;
		in->n--;
	}
	return v;
}

uint32_t
fuzz_u32(struct fuzz_in *in)
{
	uint32_t v = 0;

	for (int i = 0; i < 4; i++)
		v = v << 8 | fuzz_u8(in);
	return v;
}

double
fuzz_double(struct fuzz_in *in)
{
	uint64_t u = 0;
	double d;

	for (int i = 0; i < 8; i++)
		u = u << 8 | fuzz_u8(in);
	memcpy(&d, &u, sizeof d);
	return d;
}

char *
fuzz_str(struct fuzz_in *in, size_t max)
{
	uint8_t b = fuzz_u8(in);
	size_t len = b, k = 0;
	char *s;

	if (b == 0xff)
		return NULL;
	if (b == 0xfe)
		len = (size_t)fuzz_u8(in) << 8 | fuzz_u8(in);
	if (len > max)
		len = max;
	if (len > in->n)
		len = in->n;
	if ((s = malloc(len + 1)) == NULL)
		fuzz_fail("out of memory");
	for (size_t i = 0; i < len; i++)
		if (in->p[i] != '\0')
			s[k++] = (char)in->p[i];
	s[k] = '\0';
	in->p += len;
	in->n -= len;
	return s;
}
