/* dem_cache.h -- geometric packs cached on disk by everything that defines
 * them, so a sweep or a rerun does not rebuild the same pack.
 *
 * The key.  A canonical text of the spec of dem_packing_make (region, solid
 * fraction, sizes and PSD points, periodic axes, tolerance, sweeps, seed;
 * every number in C's exact hexadecimal %a form), of DEM_PACK_CODE_VERSION
 * (bumped whenever the generator's output changes) and of the compiler and
 * byte order (floating-point contraction may differ between compilers).
 * The thread count is not in it: the generator gives the same bits for
 * any.  The file is <dir>/pack-<128-bit hash of the key>.bin; the key text
 * is stored inside it too and compared on load, so a hash collision reads
 * as a miss, never as the wrong pack.
 *
 * The file: "FRPACK01", the key (length and text), n, phi, max_overlap,
 * sweeps, then x[n], y[n], z[n], r[n] as the host's doubles, and an FNV-1a
 * checksum of all the bytes before it.  Written to a temporary file in the
 * same directory, flushed and renamed over the final name, so a reader
 * sees the whole file or none.  Read back bit for bit.
 *
 * The directory: the caller's, else $XDG_CACHE_HOME/fracrig/packs, else
 * $HOME/.cache/fracrig/packs (with neither set, dem_cache_packing makes
 * the pack without a cache); created (with parents) on the first store.
 *
 * The closed packs (dem_cache_closed_*).  Beside each generated pack the
 * cache keeps the state dem_cell makes from it before its first stage
 * (relaxed, then closed at its closing stress: dem_cell.h), which costs
 * tens of thousands of DEM steps, so that a rerun or each scene of a
 * sweep or a validation starts from it at once.  That state is at rest
 * and, closed frictionless between elastic slabs, has no tangential
 * history and no dent, so the grains' positions and radii (in the order
 * dem_cell hands them over) and the two slabs' offsets are all of it.
 * Its key is dem_cell's (dem_cell.h: the pack's key, every parameter of
 * the relax and the closing, and DEM_SRC_HASH, a hash of the DEM's
 * sources made at build time, so any change to the code that moves the
 * grains makes a new key).  The file is <dir>/closed-<hash>.bin, laid out
 * as a pack's (above) with "FRCLOS01" and, after n, the two offsets, the
 * closing's steps and the generated pack's sweeps and largest overlap;
 * written and checked the same way.  Unlike a generated pack, a damaged
 * or unreadable closed file is not refused: dem_cell rebuilds the state
 * and writes it over the damaged file (it is cheap to remake and the
 * rebuilt state is the same bits). */
#ifndef FR_DEM_CACHE_H
#define FR_DEM_CACHE_H

#include <stddef.h>
#include "dem_pack.h"

#define DEM_PACK_CODE_VERSION "dem_packing 2"

/* The default directory into out.  0, or FR_ENOTFOUND when neither
 * XDG_CACHE_HOME nor HOME is set, FR_ERANGE when it does not fit. */
int dem_cache_default_dir(char *out, size_t outlen);

/* The canonical key text of s into key.  0 or FR_ERANGE. */
int dem_cache_key(const struct dem_packing_spec *s, char *key, size_t keylen);

/* The file of the pack of key in dir. */
int dem_cache_path(const char *dir, const char *key, char *out, size_t outlen);

/* Load the pack of key from dir into p (zeroed first).  0 on a hit;
 * FR_ENOTFOUND on a miss (no file, or another key's); FR_EPARSE with
 * "...: corrupt (...); delete it to rebuild" when the file is damaged;
 * FR_EIO / FR_ENOMEM. */
int dem_cache_load(const char *dir, const char *key, struct dem_packing *p,
		   char *err, size_t errlen);

/* Store p as the pack of key in dir, atomically.  0, FR_EIO or FR_ENOMEM. */
int dem_cache_store(const char *dir, const char *key, const struct dem_packing *p,
		    char *err, size_t errlen);

/* The pack of s: from dir (NULL: the default; "": no cache) if it is
 * there, else made with dem_packing_make and stored.  *hit tells which.
 * A corrupt file is refused (FR_EPARSE), not silently rebuilt. */
int dem_cache_packing(const char *dir, const struct dem_packing_spec *s,
		      struct dem_packing *p, int *hit, char *err, size_t errlen);

/* The directory dir stands for into out: dir itself, the default for
 * NULL, "" for "" (no cache) or when there is no default.  0 or FR_ERANGE. */
int dem_cache_dir(const char *dir, char *out, size_t outlen);

/* A closed pack: the grains (pk.x..r in dem_cell's order; pk.sweeps and
 * pk.max_overlap those of the generated pack it came from; pk.phi 0), the
 * offsets of wall 0 and wall 1, and the steps the closing took. */
struct dem_closed {
	struct dem_packing pk;
	double off[2];
	long close_steps;
};

/* The file of the closed pack of key in dir. */
int dem_cache_closed_path(const char *dir, const char *key, char *out, size_t outlen);

/* Load the closed pack of key (c zeroed first; free c->pk after a hit).
 * The codes of dem_cache_load. */
int dem_cache_closed_load(const char *dir, const char *key, struct dem_closed *c,
			  char *err, size_t errlen);

/* Store it, atomically.  0, FR_EIO or FR_ENOMEM. */
int dem_cache_closed_store(const char *dir, const char *key, const struct dem_closed *c,
			   char *err, size_t errlen);

#endif
