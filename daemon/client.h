/* client.h -- fracrig's verbs that talk to fracrigd over its control
 * socket: start RECIPE, status [--json], watch, pause, resume, abort.
 * Each is a row of main.c's verb table whose sock names the socket
 * command (cmd.h); the request's "cmd" is that command's name.
 * The socket is --socket PATH, else the config's [daemon] socket
 * (--config FILE, default etc/fracrig.conf).
 *
 * Exit codes: 0 done; 1 the daemon refused (its one-line reason is
 * printed), or a watched test ended without completing; 2 usage; 3 no
 * daemon to talk to (socket missing, refused, permission denied). */
#ifndef FR_CLIENT_H
#define FR_CLIENT_H

#include <stddef.h>
#include "cmd.h"

/* The handler of every such row: argv[0] is the verb, v->sock is set. */
int client_verb(const struct cli_verb *v, int argc, char **argv);

/* s for a person to read: C0/C1 controls, DEL, bytes that are not UTF-8
 * become \xNN and '\\' becomes "\\\\", so that text from a database or
 * the daemon (a recipe name, an event) cannot drive the terminal.  Writes
 * at most len bytes into out (cut if longer) and returns out. */
const char *cli_safe_text(const char *s, char *out, size_t len);

#endif
