/* fracrigd.h -- what fracrigd.c (the process: options, lock, signals, the
 * poll loop) and fracrigd_cmd.c (the control commands, the test's ticks,
 * the watchers' stream) share.  Private to the daemon. */
#ifndef FR_FRACRIGD_H
#define FR_FRACRIGD_H

#include <jansson.h>
#include "control.h"
#include "rigconf.h"
#include "run.h"
#include "store.h"

struct dmn {
	/* command line */
	const char     *conf_path, *o_db, *o_socket;
	int             have_clock, check_only, verbose;
	enum clock_mode o_clock;
	double          o_scale;

	struct rigconf  c;
	struct store   *st;
	struct ctl     *ctl;
	struct run_lock lk;             /* the rig's and the database's */

	struct run_ctx  x;              /* the test, when running */
	int             running;
	double          t_sent;         /* wall s, last frame sent to watchers */
};

int     dmn_parse_clock(const char *s, enum clock_mode *m, double *scale);
int     dmn_load_config(struct dmn *g, char *err, size_t errlen);

/* fracrigd_cmd.c */
json_t *dmn_handle(void *user, struct ctl *s, int client, const char *cmd, json_t *req);
void    dmn_attach(struct dmn *g);         /* g->x holds a test: run it */
void    dmn_tick(struct dmn *g);
void    dmn_stop_test(struct dmn *g, const char *status, const char *reason);

#endif
