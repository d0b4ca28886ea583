/* replay_main.c -- the fuzz targets without libFuzzer: every file named on
 * the command line (a directory: every file in it, in name order) goes
 * once through LLVMFuzzerTestOneInput.  This is `meson test --suite
 * fuzz-smoke`: the committed corpora, with each crash the fuzzer ever
 * found, replayed by the normal and the sanitizer builds.  An empty
 * corpus is a failure: a smoke test that runs nothing proves nothing. */
#include <dirent.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include "fuzz.h"

__attribute__((weak)) int
LLVMFuzzerInitialize(int *argc, char ***argv)
{
	(void)argc;
	(void)argv;
	return 0;
}

static int
run_file(const char *path)
{
	FILE *f = fopen(path, "rb");
	uint8_t *buf = NULL;
	size_t n = 0, cap = 0;

	if (f == NULL) {
		fprintf(stderr, "replay: %s: %s\n", path, strerror(errno));
		return -1;
	}
	for (;;) {
		if (n == cap) {
			uint8_t *p = realloc(buf, cap = cap ? 2 * cap : 4096);
			if (p == NULL) {
				fprintf(stderr, "replay: out of memory\n");
				exit(1);
			}
			buf = p;
		}
		size_t got = fread(buf + n, 1, cap - n, f);
		if (got == 0)
			break;
		n += got;
	}
	fclose(f);
	/* The exact size: ASan sees a read past the input as libFuzzer would. */
	uint8_t *exact = malloc(n ? n : 1);
	if (exact == NULL)
		exit(1);
	memcpy(exact, buf, n);
	free(buf);
	LLVMFuzzerTestOneInput(exact, n);
	free(exact);
	return 0;
}

static int
cmp(const void *a, const void *b)
{
	return strcmp(*(char *const *)a, *(char *const *)b);
}

int
main(int argc, char **argv)
{
	size_t count = 0;

	LLVMFuzzerInitialize(&argc, &argv);
	for (int i = 1; i < argc; i++) {
		struct stat sb;
		if (stat(argv[i], &sb) != 0) {
			fprintf(stderr, "replay: %s: %s\n", argv[i], strerror(errno));
			return 1;
		}
		if (!S_ISDIR(sb.st_mode)) {
			if (run_file(argv[i]) < 0)
				return 1;
			count++;
			continue;
		}
		DIR *d = opendir(argv[i]);
		struct dirent *e;
		char **names = NULL;
		size_t n = 0;
		if (d == NULL) {
			fprintf(stderr, "replay: %s: %s\n", argv[i], strerror(errno));
			return 1;
		}
		while ((e = readdir(d)) != NULL) {
			if (e->d_name[0] == '.')
				continue;
			char **p = realloc(names, (n + 1) * sizeof *names);
			if (p == NULL || (p[n] = strdup(e->d_name)) == NULL)
				return 1;
			names = p;
			n++;
		}
		closedir(d);
		if (n > 0)
			qsort(names, n, sizeof *names, cmp);
		for (size_t k = 0; k < n; k++) {
			char path[4096];
			snprintf(path, sizeof path, "%s/%s", argv[i], names[k]);
			if (run_file(path) < 0)
				return 1;
			count++;
			free(names[k]);
		}
		free(names);
	}
	if (count == 0) {
		fprintf(stderr, "replay: no input (expected corpus directories or files)\n");
		return 1;
	}
	printf("replayed %zu inputs, no crash\n", count);
	return 0;
}
