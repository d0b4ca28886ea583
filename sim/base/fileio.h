/* fileio.h -- opening and reading the files a person names.
 *
 * Every file that fracrig reads because someone named it (configurations,
 * recipes, scenes, register maps, recordings, the upload token) is opened
 * here, so one rule holds everywhere: opening never waits (O_NONBLOCK, so a
 * FIFO without a writer cannot freeze a program or the daemon's loop), and
 * anything but a regular file -- a FIFO, a device such as /dev/zero whose
 * contents never end, a directory -- is refused before a byte is read.
 *
 * Errors are one line in err, naming the path and what was expected; no
 * error quotes the file's contents.  `what` completes "expected ...", e.g.
 * "a recipe file".  Return values are 0 or a negative FR_E* code:
 * FR_ENOTFOUND (no such file), FR_EINVAL (not a regular file), FR_EIO
 * (cannot open or read, or larger than max), FR_ENOMEM.
 *
 * Writing (fio_write_atomic): a file that fracrig writes whole (a snapshot,
 * a cache entry) is written to a temporary file beside it and renamed over
 * it once complete, so a reader never sees half of one and a failed write
 * leaves the old file, or none, in place.
 *
 * Ownership: the caller closes the fd or FILE, and frees *text. */
#ifndef FR_FILEIO_H
#define FR_FILEIO_H

#include <stddef.h>
#include <stdio.h>
#include <sys/stat.h>

/* Open path read-only; *fd is an open descriptor of a regular file, and
 * *sb (if not NULL) its stat. */
int fio_open_regular(const char *path, const char *what, int *fd, struct stat *sb,
		     char *err, size_t errlen);

/* The same, as a stdio stream ("r"); NULL after filling err and *rc. */
FILE *fio_fopen_regular(const char *path, const char *what, int *rc, char *err,
			size_t errlen);

/* The whole file as a NUL-terminated string of *len bytes, at most max
 * bytes (a larger file is refused, however it grows while read). */
int fio_read_text(const char *path, const char *what, size_t max, char **text,
		  size_t *len, char *err, size_t errlen);

/* Write path whole or not at all: body(fp, ctx) writes the contents to
 * path.tmpPID (beside path, so the rename stays on one file system); once
 * body returns 0 and the stream is written and closed without error, the
 * temporary file is renamed over path; otherwise it is removed and path is
 * untouched.  body returns 0 or a negative FR_E* code, filling err itself
 * if it has more to say.  0, body's code, or FR_EIO with "path: reason" in
 * err (err may be NULL). */
int fio_write_atomic(const char *path, int (*body)(FILE *fp, void *ctx), void *ctx,
		     char *err, size_t errlen);

#endif
