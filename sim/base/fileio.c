/* fileio.c -- see fileio.h. */
#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "err.h"
#include "fileio.h"

int
fio_open_regular(const char *path, const char *what, int *fdp, struct stat *sbp,
		 char *err, size_t errlen)
{
	struct stat sb;
	int fd;

	*fdp = -1;
	if ((fd = open(path, O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC)) < 0) {
		int e = errno;
		snprintf(err, errlen, "%s: cannot open: %s", path, strerror(e));
		return e == ENOENT ? FR_ENOTFOUND : FR_EIO;
	}
	if (fstat(fd, &sb) < 0 || !S_ISREG(sb.st_mode)) {
		snprintf(err, errlen, "%s: not a regular file (expected %s; a FIFO, device or "
			 "directory is refused)", path, what);
		close(fd);
		return FR_EINVAL;
	}
	if (sbp != NULL)
		*sbp = sb;
	*fdp = fd;
	return 0;
}

FILE *
fio_fopen_regular(const char *path, const char *what, int *rc, char *err, size_t errlen)
{
	FILE *f;
	int fd;

	if ((*rc = fio_open_regular(path, what, &fd, NULL, err, errlen)) < 0)
		return NULL;
	if ((f = fdopen(fd, "r")) == NULL) {
		snprintf(err, errlen, "%s: cannot open: out of memory", path);
		close(fd);
		*rc = FR_ENOMEM;
	}
	return f;
}

int
fio_read_text(const char *path, const char *what, size_t max, char **text, size_t *lenp,
	      char *err, size_t errlen)
{
	char *buf = NULL;
	size_t len = 0, cap = 0;
	int fd, rc;

	*text = NULL;
	if (lenp != NULL)
		*lenp = 0;
	if ((rc = fio_open_regular(path, what, &fd, NULL, err, errlen)) < 0)
		return rc;
	for (;;) {
		ssize_t got;

		if (cap - len < 4096) {
			/* never more than max + 1 bytes, which tells "too large" */
			size_t ncap = cap + 8192 > max + 1 ? max + 1 : cap + 8192;
			char *p = ncap > cap ? realloc(buf, ncap + 1) : buf;
			if (p == NULL) {
				snprintf(err, errlen, "%s: out of memory", path);
				rc = FR_ENOMEM;
				goto out;
			}
			buf = p;
			cap = ncap;
		}
		got = read(fd, buf + len, cap - len);
		if (got < 0 && errno == EINTR)
			continue;
		if (got < 0) {
			snprintf(err, errlen, "%s: cannot read: %s", path, strerror(errno));
			rc = FR_EIO;
			goto out;
		}
		if (got == 0)
			break;
		len += (size_t)got;
		if (len > max) {
			snprintf(err, errlen, "%s: larger than %zu bytes (expected %s)", path, max,
				 what);
			rc = FR_EIO;
			goto out;
		}
	}
	if (buf == NULL && (buf = malloc(1)) == NULL) {
		snprintf(err, errlen, "%s: out of memory", path);
		rc = FR_ENOMEM;
		goto out;
	}
	buf[len] = '\0';
	*text = buf;
	if (lenp != NULL)
		*lenp = len;
	buf = NULL;
out:
	free(buf);
	close(fd);
	return rc;
}

#define SAY(...) do { if (err != NULL && errlen > 0) snprintf(err, errlen, __VA_ARGS__); } while (0)

int
fio_write_atomic(const char *path, int (*body)(FILE *fp, void *ctx), void *ctx, char *err,
		 size_t errlen)
{
	char tmp[4096];
	FILE *fp;
	int rc, bad;

	if (path == NULL || body == NULL) {
		SAY("fio_write_atomic: no %s", path == NULL ? "path" : "writer");
		return FR_EINVAL;
	}
	if ((size_t)snprintf(tmp, sizeof(tmp), "%s.tmp%ld", path, (long)getpid())
	    >= sizeof(tmp)) {
		SAY("%.200s...: path too long", path);
		return FR_EIO;
	}
	if (!(fp = fopen(tmp, "w"))) {
		SAY("%s: %s", tmp, strerror(errno));
		return FR_EIO;
	}
	errno = 0;
	rc = body(fp, ctx);
	bad = ferror(fp);
	if (fclose(fp) != 0)
		bad = 1;
	if (rc < 0 || bad) {
		if (rc >= 0)
			SAY("%s: write failed: %s", tmp, strerror(errno ? errno : EIO));
		unlink(tmp);
		return rc < 0 ? rc : FR_EIO;
	}
	if (rename(tmp, path) != 0) {
		SAY("%s: %s", path, strerror(errno));
		unlink(tmp);
		return FR_EIO;
	}
	return 0;
}
