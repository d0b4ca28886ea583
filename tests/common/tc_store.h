/* tc_store.h -- a real SQLite store in a private temporary directory, for
 * the C tests of the store and of what reads or writes it.  Include after
 * <cmocka.h>; link the store.  Header only (static inline).
 *
 *   struct tc_db db;
 *   tc_db_open(&db, "report");          mkdtemp + store_open, asserted
 *   id = tc_db_test(db.st, "name");     a test begun with minimal texts
 *   tc_db_close(&db);                   store_close + the directory removed */
#ifndef FR_TC_STORE_H
#define FR_TC_STORE_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include "err.h"
#include "store.h"
#include "tc.h"

struct tc_db {
	char          dir[256];
	char          path[320];   /* <dir>/t.db */
	struct store *st;
};

static inline void
tc_db_open(struct tc_db *db, const char *tag)
{
	char err[FR_ERRLEN] = "";

	if (tc_tmpdir(db->dir, sizeof db->dir, tag) < 0)
		fail_msg("mkdtemp for %s failed", tag);
	snprintf(db->path, sizeof db->path, "%s/t.db", db->dir);
	db->st = NULL;
	if (store_open(&db->st, db->path, err, sizeof err) < 0)
		fail_msg("store_open %s: %s", db->path, err);
}

static inline void
tc_db_close(struct tc_db *db)
{
	store_close(db->st);
	db->st = NULL;
	if (db->dir[0] != '\0' && tc_rmtree(db->dir) < 0)
		fail_msg("removing %s failed", db->dir);
	db->dir[0] = '\0';
}

/* Begin a test named name (recipe "[test]", config "[rig]"); its id. */
static inline int64_t
tc_db_test(struct store *st, const char *name)
{
	struct store_test t = { 0 };

	t.name = (char *)name;
	t.recipe_text = "[test]\n";
	t.config_text = "[rig]\n";
	assert_int_equal(store_test_begin(st, &t), 0);
	free(t.uuid);
	return t.id;
}

#endif
