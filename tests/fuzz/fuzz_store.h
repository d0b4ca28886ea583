/* fuzz_store.h -- a scratch database for the targets that need one: a
 * file in the private directory (store.c wants WAL, which an in-memory
 * database cannot give), removed and created again every `reuse` inputs:
 * a fresh one per input costs more than what is fuzzed, and one for the
 * whole run would grow without bound.  Inline: two targets include it. */
#ifndef FR_FUZZ_STORE_H
#define FR_FUZZ_STORE_H

#include <stdio.h>
#include <unistd.h>
#include <sqlite3.h>
#include "err.h"
#include "store.h"
#include "fuzz.h"

static inline struct store *
fuzz_store(unsigned reuse)
{
	static struct store *st;
	static unsigned uses;
	static char path[400];
	char err[FR_ERRLEN], side[420];

	if (st != NULL && ++uses < reuse)
		return st;
	if (path[0] == '\0') {
		/* SQLite's pages from one static buffer instead of a malloc
		 * each: under ASan every page allocation was a 4 KiB fill and
		 * fresh pages, a third of the time per input.  Before the
		 * first connection (later, SQLite refuses it: no harm). */
		static char pages[2048][4096 + 256];
		int hdr = 0;
		if (sqlite3_config(SQLITE_CONFIG_PCACHE_HDRSZ, &hdr) == SQLITE_OK &&
		    hdr >= 0 && hdr <= 256)
			(void)sqlite3_config(SQLITE_CONFIG_PAGECACHE, pages, 4096 + hdr, 2048);
	}
	store_close(st);
	st = NULL;
	uses = 0;
	snprintf(path, sizeof path, "%s/fuzz.db", fuzz_dir());
	unlink(path);
	snprintf(side, sizeof side, "%s-wal", path);
	unlink(side);
	snprintf(side, sizeof side, "%s-shm", path);
	unlink(side);
	if (store_open(&st, path, err, sizeof err) < 0)
		fuzz_fail("store_open: %s", err);
	return st;
}

#endif
