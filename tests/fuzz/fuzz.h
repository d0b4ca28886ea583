/* fuzz.h -- what the fuzz targets of tests/fuzz share.
 *
 * Every target defines LLVMFuzzerTestOneInput (and may define
 * LLVMFuzzerInitialize).  It is linked two ways: with clang's libFuzzer
 * (-Dfuzz=true, tests/fuzz/run.sh) to search for crashes, and with
 * replay_main.c in every build, where `meson test --suite fuzz-smoke` runs
 * each file of tests/fuzz/corpus/<target>/ through it once.
 *
 * A target aborts (fuzz_fail) when a property it checks is broken, so
 * libFuzzer records the input as a crash, as it does for a sanitizer
 * report.
 *
 * The parsers that read a path are fed through one file in a private
 * temporary directory (fuzz_file), rewritten for every input: a regular
 * file, as the loaders expect, and no change to their interfaces. */
#ifndef FR_FUZZ_H
#define FR_FUZZ_H

#include <stddef.h>
#include <stdint.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerInitialize(int *argc, char ***argv);

/* The source tree ($FRACRIG_SRCDIR, else "."), for etc/ files. */
const char *fuzz_srcdir(void);
/* "<srcdir>/<rel>" in a static buffer (one at a time). */
const char *fuzz_src(const char *rel);
/* The private directory (created once, removed at exit). */
const char *fuzz_dir(void);
/* Write data to <fuzz_dir>/<name>, replacing it; returns its path (kept
 * in a small table by name, so it stays valid).  Aborts if the file
 * cannot be written. */
const char *fuzz_file(const char *name, const void *data, size_t size);
/* Copy a file of the source tree into fuzz_dir under name. */
const char *fuzz_copy(const char *rel, const char *name);
/* The same without its comment and blank lines: a shorter text to store
 * for every input where the comments are not what is fuzzed. */
const char *fuzz_copy_bare(const char *rel, const char *name);

/* A line on stderr when FUZZ_DEBUG is set (what an input did: for
 * checking that seeds reach the paths they are meant for). */
void fuzz_debug(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

/* Abort with a message: a broken property is a finding. */
void fuzz_fail(const char *fmt, ...) __attribute__((format(printf, 1, 2), noreturn));

/* Structured input: bytes taken from the front of the fuzzer's data. */
struct fuzz_in {
	const uint8_t *p;
	size_t         n;
};
uint8_t  fuzz_u8(struct fuzz_in *in);
uint32_t fuzz_u32(struct fuzz_in *in);
/* Any 64 bits as a double: NaN, inf, subnormals, -0 included. */
double   fuzz_double(struct fuzz_in *in);
/* A NUL-terminated heap string of up to max bytes (length from one byte;
 * may hold any byte but NUL).  NULL when the first byte is 0xff.  Caller
 * frees. */
char    *fuzz_str(struct fuzz_in *in, size_t max);

#endif
