/* cmd.c -- the control socket's commands, and the helpers that print and
 * find fracrig's verbs (cmd.h). */
#include <string.h>
#include "cmd.h"
#include "err.h"

/* The requests as README.md's socket table writes them ("cmd" first). */
const struct ctl_cmd ctl_cmds[CTL_NCMD] = {
	[CTL_START]  = { "start", ",\"recipe\":\"/abs/path.ini\",\"text\":\"...\"",
			 "start a test from the recipe's text (\"recipe\" names it)" },
	[CTL_STATUS] = { "status", "", "what runs, its stage and last frame; the deliveries" },
	[CTL_WATCH]  = { "watch", "", "then a stream of frames, events and the end of the test" },
	[CTL_PAUSE]  = { "pause", "", "hold the stress, ramp the pump down" },
	[CTL_RESUME] = { "resume", "", "flow back, a fresh stability wait" },
	[CTL_ABORT]  = { "abort", "", "safe state, the test recorded aborted" },
	[CTL_TESTS]  = { "tests", "", "the tests in the database" },
	[CTL_REPORT] = { "report", ",\"test\":1,\"format\":\"json\"",
			 "one test's report (\"test\":\"last\" or none: the newest)" },
};

int
ctl_cmd_find(const char *name)
{
	for (int i = 0; i < CTL_NCMD; i++)
		if (name != NULL && strcmp(name, ctl_cmds[i].name) == 0)
			return i;
	return FR_ENOTFOUND;
}

char *
ctl_cmd_list(char *buf, size_t n)
{
	size_t k = 0;

	if (n == 0)
		return buf;
	buf[0] = '\0';
	for (int i = 0; i < CTL_NCMD && k < n; i++) {
		int w = snprintf(buf + k, n - k, "%s%s", i ? ", " : "", ctl_cmds[i].name);
		if (w < 0)
			break;
		k += (size_t)w;
	}
	return buf;
}

const char *
cli_verb_name(const struct cli_verb *v)
{
	return v->name != NULL ? v->name : v->sock->name;
}

const struct cli_verb *
cli_find(const struct cli_verb *tab, size_t n, const char *name)
{
	for (size_t i = 0; i < n; i++) {
		if (strcmp(name, cli_verb_name(&tab[i])) == 0)
			return &tab[i];
		for (size_t a = 0; a < 2; a++)
			if (tab[i].alias[a] != NULL && strcmp(name, tab[i].alias[a]) == 0)
				return &tab[i];
	}
	return NULL;
}

void
cli_usage(FILE *fp, const char *prog, const struct cli_verb *tab, size_t n)
{
	fprintf(fp, "usage: %s VERB ...\n", prog);
	for (size_t i = 0; i < n; i++)
		fprintf(fp, "  %s %s%s%s\n      %s\n", prog, cli_verb_name(&tab[i]),
			tab[i].args[0] != '\0' ? " " : "", tab[i].args, tab[i].help);
	fprintf(fp, "  [--socket PATH] may also come before a verb that talks to fracrigd.\n"
		"fracrigd's control socket takes one JSON request a line:\n");
	for (int i = 0; i < CTL_NCMD; i++)
		fprintf(fp, "  {\"cmd\":\"%s\"%s}\n      %s\n", ctl_cmds[i].name, ctl_cmds[i].fields,
			ctl_cmds[i].help);
}
