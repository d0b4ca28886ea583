/* tc.h -- what the C tests share: paths in the source tree, private
 * temporary directories, small files, and the Modbus register map of
 * every encoding.  Plain C with no test framework, so the fuzz targets
 * link it too; the cmocka assertions are in tc_assert.h, the store and
 * scene fixtures in tc_store.h and tc_scene.h.
 *
 * Functions return 0 or -1 (errno set), and write into caller buffers;
 * nothing is allocated that the caller must free. */
#ifndef FR_TC_H
#define FR_TC_H

#include <stddef.h>

/* "<$FRACRIG_SRCDIR>/<rel>", or rel itself when the variable is unset
 * (meson runs every test from the source tree).  Returns buf. */
const char *tc_src(const char *rel, char *buf, size_t n);

/* A fresh private directory "<$TMPDIR or /tmp>/fracrig-<tag>.XXXXXX". */
int tc_tmpdir(char *buf, size_t n, const char *tag);

/* Remove dir and everything under it (a test's directory holds SQLite's
 * -wal and -shm files beside the database, and whatever a case wrote). */
int tc_rmtree(const char *dir);

/* Write text to path, replacing it. */
int tc_write(const char *path, const char *text);

/* Write text to a fresh file "<$TMPDIR or /tmp>/fracrig-<tag>-XXXXXX"
 * (its path to buf), for a loader that reads a path; the caller unlinks
 * it. */
int tc_tmpfile(char *buf, size_t n, const char *tag, const char *text);

/* A short recipe for tests that run a whole test: two stages (3 and
 * 9 MPa) of 3 min, 1 min windows, 1 s ticks, no fines -- some 10 min of
 * test time, well under a second on the virtual clock. */
extern const char tc_recipe_short[];

/* The register map of every encoding: each channel once, every encoding
 * at least once, a gap between blocks.  The set points (holding 0..11)
 * and stress .. p_in (input 0..9) sit on device a at 127.0.0.1:port_a,
 * unit 1; dp .. stir (input 100..107) and status (holding 120) on device
 * b at port_b, unit 2, or on a as well when port_b is 0.  The channels
 * named in stale (space separated, NULL: none) are marked stale.
 * Returns 0, or -1 if buf is too small. */
int tc_modbus_map(char *buf, size_t n, int port_a, int port_b, const char *stale);

#endif
