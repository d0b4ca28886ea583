/* recipe.h -- a test procedure, read from an INI file with units.
 *
 * A recipe says what sample is in the cell and what to do to it: the cell's
 * L and W (used by the reduction, never constants), proppant, fluid and
 * viscosity ("auto" or a value), temperature, back pressure, pump rate, the
 * fines (fraction, stirrer, route), the stress steps with their ramp and
 * hold, and the stability and measurement windows.
 *
 *   [test]       name, operator, sample
 *   [cell]       length, width                              (lengths)
 *   [proppant]   mesh ("20/40"), loading (kg/m2), type
 *   [fluid]      name, viscosity ("auto" | Pa.s), salinity (fraction)
 *   [conditions] temperature, back_pressure, flow, ramp (stress rate);
 *                rate_step_at (a share of the rig's max_dp; absent or 0 %:
 *                off), rate_step_factor (default 50 %), rate_min (default
 *                25 mL/min): the rate step-down.  With it on, when the dp
 *                with the pump running passes rate_step_at x max_dp, the
 *                sequencer lowers the pump rate to rate_step_factor of what
 *                it was, never below rate_min, and the stage waits for a
 *                fresh stability at the lower rate (seq.h).  Darcy's kw does
 *                not depend on the rate, so the stage still measures it,
 *                inside the dp transducer's range.  rate_step_factor or
 *                rate_min without rate_step_at is refused (it would do
 *                nothing); rate_min above a stage's flow is refused.
 *   [fines]      fraction, stirrer (rev/s, rpm), route (bypass|container),
 *                every_stage (yes|no: re-prepare the container each stage)
 *   [stages]     stress = 3 MPa, 9 MPa, ... (comma list) or
 *                stress = 3 MPa to 27 MPa step 6 MPa;  hold (time at stress);
 *                on_failed_stage = continue | stop (default continue): what
 *                the test does when a stage's window cannot be reduced (a
 *                mean dp that is not positive, e.g. a transducer zero offset).
 *                The stage is recorded 'failed' with the reason as an event
 *                either way; continue goes on to the next stage (the raw
 *                frames are kept, so the stage can be re-reduced later), stop
 *                unloads the cell and ends the test 'failed'.
 *   [stage N]    (1-based, optional) hold, flow, fines: per-stage overrides
 *   [stability]  window, threshold (fraction), timeout, measure (window
 *                length), tick (sampling period)
 *
 * Every key is required unless its default is listed in recipe.c; unknown
 * sections and keys are errors.  Values that would break a run are refused
 * at load time, with the allowed range: hold at most 1000 h, stability
 * timeout at most 100 h, windows at most 24 h and RECIPE_WINDOW_TICKS_MAX
 * ticks, ramp at least 0.01 MPa/min.  Limits that belong to the rig (max
 * stress, flow, ramp, stirrer speed...) are safety_check_recipe's, against
 * the rig config, also before the test starts.  Errors read
 *   "etc/recipes/x.ini:12: [conditions] flow = '200 mL/mn': unknown unit
 *    'mL/mn' for a flow rate (expected ...)"
 * The file text is kept verbatim (recipe->text) for the database.
 *
 * Ownership: recipe_load fills a caller-owned struct and allocates text;
 * recipe_clear frees it. */
#ifndef FR_RECIPE_H
#define FR_RECIPE_H

#include <stddef.h>

#define RECIPE_MAX_STAGES 64
/* Frames in one stability or measurement window, at most: the sequencer's
 * buffer is sized from the windows, so this bounds its memory (~16 MB). */
#define RECIPE_WINDOW_TICKS_MAX 100000

struct recipe_stage {
	double stress;     /* Pa */
	double hold;       /* s, minimum time at stress */
	double flow;       /* m3/s */
	double fines;      /* kg/kg prepared for this stage (0: clean) */
};

struct recipe {
	char   path[512];
	char  *text;               /* verbatim file contents */

	char   name[128];
	char   operator_name[64];
	char   sample[128];

	double length;             /* m, port spacing along the flow */
	double width;              /* m, extent across the flow */

	char   mesh[16];
	double d_min, d_max;       /* m */
	double loading;            /* kg/m2 */
	char   proppant_type[64];

	char   fluid[64];
	int    visc_auto;
	double viscosity;          /* Pa.s when !visc_auto */
	double salinity;           /* kg/kg */

	double temperature;        /* K */
	double back_pressure;      /* Pa, absolute */
	double flow;               /* m3/s, default for stages */
	double ramp;               /* Pa/s */
	double rate_step_at;       /* -, share of max_dp; 0: no rate step-down */
	double rate_step_factor;   /* -, new rate / old rate, 0.05..0.95 */
	double rate_min;           /* m3/s, the step-down's floor */

	double fines;              /* kg/kg default for stages */
	double stirrer;            /* rev/s */
	int    route_container;    /* 1: through the fines container when fines > 0 */
	int    fines_every_stage;  /* 1: re-prepare the container at each stage */

	int    stop_on_failed;     /* [stages] on_failed_stage: 1 stop, 0 continue */

	size_t n_stages;
	struct recipe_stage stage[RECIPE_MAX_STAGES];

	double stab_window;        /* s */
	double stab_threshold;     /* -, max |slope| * window / mean of dp */
	double stab_timeout;       /* s, measure anyway (flagged) after this */
	double measure_window;     /* s */
	double tick;               /* s */
};

int  recipe_load(struct recipe *r, const char *path, char *err, size_t errlen);
/* The same from a recipe's text (stored with a test, sent to the daemon);
 * name stands for the path in r->path and in messages. */
int  recipe_load_text(struct recipe *r, const char *name, const char *text, char *err,
		      size_t errlen);
void recipe_clear(struct recipe *r);

/* Longest fines fraction over the stages. */
double recipe_max_fines(const struct recipe *r);

#endif
