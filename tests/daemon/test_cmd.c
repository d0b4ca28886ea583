/* test_cmd.c -- the socket command table and the verb table helpers
 * (cmd.h): every command is found by its own name at its own index, the
 * list names them all and is cut safely, a verb is found by its name, its
 * aliases or its socket command's name, and the usage text prints each row. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>
#include "cmd.h"
#include "err.h"

static void
test_commands_found_by_name(void **state)
{
	(void)state;
	for (int i = 0; i < CTL_NCMD; i++) {
		assert_non_null(ctl_cmds[i].name);
		assert_true(ctl_cmds[i].name[0] != '\0');
		assert_non_null(ctl_cmds[i].fields);
		assert_non_null(ctl_cmds[i].help);
		assert_int_equal(ctl_cmd_find(ctl_cmds[i].name), i);  /* unique, too */
	}
	assert_int_equal(ctl_cmd_find("start"), CTL_START);
	assert_int_equal(ctl_cmd_find("report"), CTL_REPORT);
	assert_int_equal(ctl_cmd_find("teleport"), FR_ENOTFOUND);
	assert_int_equal(ctl_cmd_find("Start"), FR_ENOTFOUND);
	assert_int_equal(ctl_cmd_find(""), FR_ENOTFOUND);
	assert_int_equal(ctl_cmd_find(NULL), FR_ENOTFOUND);
}

static void
test_list(void **state)
{
	char buf[256], small[12];

	(void)state;
	assert_string_equal(ctl_cmd_list(buf, sizeof buf),
			    "start, status, watch, pause, resume, abort, tests, report");
	/* cut, terminated, nothing written past the buffer */
	memset(small, 'x', sizeof small);
	ctl_cmd_list(small, 8);
	assert_string_equal(small, "start, ");
	assert_int_equal(small[8], 'x');
}

static int
fn_a(const struct cli_verb *v, int argc, char **argv)
{
	(void)argc;
	(void)argv;
	return v->sock != NULL ? 7 : 5;
}

static const struct cli_verb tab[] = {
	{ "run", { 0 }, NULL, "RECIPE [-q]", "run a test", fn_a },
	{ NULL, { 0 }, &ctl_cmds[CTL_PAUSE], "[--socket PATH]", "pause it", fn_a },
	{ "--help", { "-h", "help" }, NULL, "", "this text", fn_a },
};
#define N (sizeof tab / sizeof tab[0])

static void
test_find(void **state)
{
	(void)state;
	assert_ptr_equal(cli_find(tab, N, "run"), &tab[0]);
	assert_ptr_equal(cli_find(tab, N, "pause"), &tab[1]);      /* the socket's name */
	assert_string_equal(cli_verb_name(&tab[1]), "pause");
	assert_ptr_equal(cli_find(tab, N, "--help"), &tab[2]);
	assert_ptr_equal(cli_find(tab, N, "-h"), &tab[2]);
	assert_ptr_equal(cli_find(tab, N, "help"), &tab[2]);
	assert_null(cli_find(tab, N, "resume"));                   /* a command, not a row */
	assert_null(cli_find(tab, N, "ru"));
	assert_null(cli_find(tab, N, ""));
	assert_int_equal(cli_find(tab, N, "pause")->fn(&tab[1], 0, NULL), 7);
}

static void
test_usage_prints_every_row(void **state)
{
	char *buf = NULL;
	size_t len = 0;
	FILE *fp = open_memstream(&buf, &len);

	(void)state;
	assert_non_null(fp);
	cli_usage(fp, "fracrig", tab, N);
	fclose(fp);
	assert_non_null(strstr(buf, "\n  fracrig run RECIPE [-q]\n      run a test\n"));
	assert_non_null(strstr(buf, "\n  fracrig pause [--socket PATH]\n      pause it\n"));
	assert_non_null(strstr(buf, "\n  fracrig --help\n      this text\n"));   /* no trailing space */
	assert_null(strstr(buf, "fracrig -h"));                                  /* aliases unprinted */
	for (int i = 0; i < CTL_NCMD; i++) {
		char req[256];

		snprintf(req, sizeof req, "  {\"cmd\":\"%s\"%s}\n", ctl_cmds[i].name, ctl_cmds[i].fields);
		assert_non_null(strstr(buf, req));
	}
	free(buf);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_commands_found_by_name),
		cmocka_unit_test(test_list),
		cmocka_unit_test(test_find),
		cmocka_unit_test(test_usage_prints_every_row),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
