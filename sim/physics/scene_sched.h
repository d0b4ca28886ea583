/* scene_sched.h -- private to scene.c: the [schedule] and [stage N]
 * sections of a scene file, and scene_set on them.
 *
 * What the file says is kept in a struct sched_raw until the whole file is
 * read (a [stage N] may come before [schedule]); sched_finish then builds
 * the scene's schedule over the one it already holds (the lab's, or a
 * base scene's). */
#ifndef FR_SCENE_SCHED_H
#define FR_SCENE_SCHED_H

#include <stddef.h>
#include "scene.h"

struct sched_raw {
	struct scene_stage all;                 /* [schedule] values */
	unsigned all_mask;                      /* which of them were given */
	struct scene_stage one[SCENE_MAX_STAGES];
	unsigned one_mask[SCENE_MAX_STAGES];
	int one_line_stage;                     /* highest N given in [stage N] */
	double stress[SCENE_MAX_STAGES];
	int n_stress;                           /* -1: no stress list */
};

void sched_raw_init(struct sched_raw *r);

/* conf_load's `other` callback, on the raw record: 1 taken, < 0 with err. */
int  sched_take(struct sched_raw *r, const char *section, const char *key,
		const char *value, char *err, size_t errlen);
int  sched_finish(struct scene *s, const struct sched_raw *r, char *err,
		  size_t errlen);
int  sched_set(struct scene *s, const char *section, const char *key,
	       const char *value, char *err, size_t errlen);

#endif
