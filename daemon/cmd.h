/* cmd.h -- the tables behind fracrig's verbs and fracrigd's socket commands.
 *
 * A fracrig verb is one row { name, args, help, fn } of main.c's table.
 * That table is the only place a verb is spelled: `fracrig --help` prints
 * it (cli_usage), main() dispatches on it (cli_find), and README.md's usage
 * blocks must hold its lines word for word (tests/integration/test_usage.py
 * compares them both ways).
 *
 * The control socket's commands are one table too, ctl_cmds[], shared by
 * both ends: a fracrig verb that talks to fracrigd names its row (sock) and
 * sends that row's name as "cmd"; fracrigd finds the row by name
 * (ctl_cmd_find) and switches on its index, with no default case, so a
 * command without a handler does not compile (-Wswitch, --werror).  The
 * socket's "unknown command" reply and `fracrig --help` list the commands
 * from the same rows.
 *
 * Adding a verb: one row in main.c and its line in README.md.  Adding a
 * socket command: one row here (and its enum value), its case in
 * fracrigd_cmd.c's dmn_handle, its row in README.md's socket table.
 *
 * The tables are constant data; nothing here allocates. */
#ifndef FR_CMD_H
#define FR_CMD_H

#include <stddef.h>
#include <stdio.h>

enum ctl_cmd_id {
	CTL_START, CTL_STATUS, CTL_WATCH, CTL_PAUSE, CTL_RESUME, CTL_ABORT,
	CTL_TESTS, CTL_REPORT,
	CTL_NCMD
};

struct ctl_cmd {
	const char *name;       /* the request's "cmd" */
	const char *fields;     /* the request's other members, as README shows them */
	const char *help;       /* one line */
};

extern const struct ctl_cmd ctl_cmds[CTL_NCMD];

/* The index (an enum ctl_cmd_id) of the command called name, or
 * FR_ENOTFOUND. */
int    ctl_cmd_find(const char *name);
/* "start, status, ..." into buf (cut to n bytes); returns buf. */
char  *ctl_cmd_list(char *buf, size_t n);

struct cli_verb {
	const char *name;               /* NULL: the socket command's name */
	const char *alias[2];           /* other spellings (not printed), or NULL */
	const struct ctl_cmd *sock;     /* the socket command it sends, or NULL */
	const char *args;               /* what follows the name on its usage line */
	const char *help;               /* one line */
	/* argv[0] is the verb; returns the exit code */
	int (*fn)(const struct cli_verb *v, int argc, char **argv);
};

const char *cli_verb_name(const struct cli_verb *v);
/* The row whose name or alias is name, or NULL. */
const struct cli_verb *cli_find(const struct cli_verb *tab, size_t n, const char *name);
/* "usage:", one line "  PROG NAME ARGS" per row with its help under it,
 * then the socket's commands. */
void   cli_usage(FILE *fp, const char *prog, const struct cli_verb *tab, size_t n);

#endif
