/* tier_grains.h -- what the two grain tiers (dem, cfd-dem) share: the
 * check of a load the rig hands to step, the stress a pack is settled at,
 * the rule that says when a load has moved far enough to settle it again,
 * and the pack's figures both tiers report (Sauter diameter, the stage
 * report, Kozeny-Carman).
 *
 * The settling stress.  A grain tier settles its pack at the effective
 * stress s' = stress - p_out (never below 0), but the servo platen needs
 * a positive target: below TG_STRESS_FLOOR (0.2 MPa) it settles at the
 * floor, a stress whose contact pressures are far below any slab's
 * hardness (it dents nothing).
 *
 * Re-settling.  A pack settled at s0 stands for any s' within
 * max(TG_RESETTLE_REL s0, TG_RESETTLE_ABS) of it: 2 % or 0.1 MPa, below
 * the rig's own stress control band, so that the 1 Hz steps of a hold,
 * whose stress wobbles by the jack's noise, do not each re-settle the
 * pack.  A pack never settled (s0 < 0) always settles.
 *
 * No state, no allocation. */
#ifndef FR_TIER_GRAINS_H
#define FR_TIER_GRAINS_H

#include <stdbool.h>
#include "cell.h"
#include "dem.h"
#include "dem_report.h"

#define TG_STRESS_FLOOR 0.2e6   /* Pa */
#define TG_RESETTLE_REL 0.02
#define TG_RESETTLE_ABS 0.1e6   /* Pa */
#define TG_PROFILE_BINS 16      /* slices of the stage reports' porosity profile */

struct sim_tally;

/* 0 for a load a step can take (dt > 0, finite stress, p_out and flow,
 * flow >= 0, temperature > 0), else FR_EINVAL. */
int tg_load_check(const struct cell_load *ld, double dt);

/* The effective stress s' of a load, Pa (>= 0). */
double tg_effective(double stress, double p_out);

/* The stress the platen settles at for s': at least TG_STRESS_FLOOR. */
double tg_target(double sp);

/* Whether s' has left the band of the pack settled at s0 (s0 < 0: never
 * settled, always true). */
bool tg_moved(double s0, double sp);

/* The start of both grain tiers' rig step: the load checked (FR_EINVAL
 * for a bad one, nothing changed), then kept in *keep, the viscosity cache
 * *mu cleared (a new temperature), and s' of the load in *sp.  Returns 1
 * when s' has left the band of the pack settled at s0 (the step settles
 * again), 0 when the pack stands. */
int tg_step_begin(const struct cell_load *ld, double dt, double s0, struct cell_load *keep,
		  double *mu, double *sp);

/* The grain tiers' tally before their own counts: the settlings' work, and
 * the adaptive step's replays of the DEM cell c (none while c is NULL). */
struct dem_cell;
void tg_tally_begin(struct sim_tally *t, const struct sim_tally *work, const struct dem_cell *c);

/* The grains' Sauter mean diameter, 2 sum r^3 / sum r^2 (m; 0 for none). */
double tg_sauter(const struct dem *d);

/* Kozeny-Carman, phi^3 d^2 / (180 (1 - phi)^2) (m2; 0 outside 0 < phi < 1). */
double tg_kozeny_carman(double phi, double d);

/* The stage report (dem_report.h) of both tiers: the pack between the
 * slabs in TG_PROFILE_BINS slices, the crush flag at `strength` Pa. */
int tg_report(const struct dem *d, double strength, struct dem_report *r);

/* A settling's work into w: its DEM steps, those times the grains, and
 * those times the grains touching the slabs when the slabs are plastic
 * (hardness > 0; the report r of the settled pack). */
void tg_count_settling(struct sim_tally *w, long steps, const struct dem *d, double hardness,
		       const struct dem_report *r);

#endif
