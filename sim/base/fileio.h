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

#endif
