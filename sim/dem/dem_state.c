/* dem_state.c -- a copy of a DEM's state to go back to (dem.h
 * dem_save / dem_restore): the adaptive step of dem_cell.c replays a
 * stage from its start with a shorter step or a slower platen. */
#include <stdlib.h>
#include <string.h>
#include "dem_impl.h"
#include "err.h"

#define NARR 22

struct dem_state {
	size_t n, nw, npair;
	double *a;                   /* NARR x n, then wsh (3 nw n), wemb (nw n) */
	uint32_t *id;
	size_t *row;                 /* the list as it was: n + 1 */
	uint32_t *j;
	double *s;                   /* 3 npair */
	struct dem_wall wall[DEM_MAX_WALLS];
	double dt, grav_work, el[2], e_ref, e_scale, work_ref, grow;
	long step;
};

static void
arrays(struct dem *d, double **v)
{
	double *a[NARR] = { d->x, d->y, d->z, d->vx, d->vy, d->vz, d->fx, d->fy, d->fz,
			    d->wx, d->wy, d->wz, d->tx, d->ty, d->tz, d->r, d->m, d->inv_m,
			    d->inv_i, d->x0, d->y0, d->z0 };

	memcpy(v, a, sizeof(a));
}

void
dem_state_free(struct dem_state *s)
{
	if (s == NULL)
		return;
	free(s->a);
	free(s->id);
	free(s->row);
	free(s->j);
	free(s->s);
	free(s);
}

struct dem_state *
dem_save(const struct dem *dc)
{
	struct dem *d = (struct dem *)dc;       /* read only: arrays() lists them */
	struct dem_state *s;
	const struct dem_pairs *pl = d->pl;
	double *v[NARR];
	size_t n = d->n, nw = (size_t)d->nwall, np = pl != NULL ? pl->npair : 0;

	if (!d->prepared || pl == NULL || !(s = calloc(1, sizeof(*s))))
		return NULL;
	s->n = n;
	s->nw = nw;
	s->npair = np;
	s->a = malloc((NARR + 4 * nw) * (n ? n : 1) * sizeof(double));
	s->id = malloc((n ? n : 1) * sizeof(uint32_t));
	s->row = malloc((n + 1) * sizeof(size_t));
	s->j = malloc((np ? np : 1) * sizeof(uint32_t));
	s->s = malloc(3 * (np ? np : 1) * sizeof(double));
	if (!s->a || !s->id || !s->row || !s->j || !s->s) {
		dem_state_free(s);
		return NULL;
	}
	arrays(d, v);
	for (int k = 0; k < NARR; k++)
		memcpy(s->a + (size_t)k * n, v[k], n * sizeof(double));
	if (nw > 0) {
		memcpy(s->a + NARR * n, d->wsh, 3 * nw * n * sizeof(double));
		memcpy(s->a + (NARR + 3 * nw) * n, d->wemb, nw * n * sizeof(double));
	}
	memcpy(s->id, d->id, n * sizeof(uint32_t));
	memcpy(s->row, pl->row, (n + 1) * sizeof(size_t));
	memcpy(s->j, pl->j, np * sizeof(uint32_t));
	memcpy(s->s, pl->sx, np * sizeof(double));
	memcpy(s->s + np, pl->sy, np * sizeof(double));
	memcpy(s->s + 2 * np, pl->sz, np * sizeof(double));
	memcpy(s->wall, d->wall, sizeof(s->wall));
	s->dt = d->dt;
	s->grav_work = d->grav_work;
	memcpy(s->el, d->el, sizeof(s->el));
	s->e_ref = d->e_ref;
	s->e_scale = d->e_scale;
	s->work_ref = d->work_ref;
	s->grow = d->grow;
	s->step = d->step;
	return s;
}

int
dem_restore(struct dem *d, const struct dem_state *s)
{
	struct dem_pairs *pl = d->pl;
	double *v[NARR];
	size_t n = s->n, nw = s->nw, np = s->npair;

	if (pl == NULL || n != d->n || nw != (size_t)d->nwall)
		return FR_EINVAL;
	if (pl->cap < np) {
		/* the list shrank since: grow it back (as dem_nlist.c does) */
		uint32_t *j = realloc(pl->j, np * sizeof(uint32_t));
		double *a, *b, *c;

		if (j == NULL)
			return FR_ENOMEM;
		pl->j = j;
		if (!(a = realloc(pl->sx, np * sizeof(double))))
			return FR_ENOMEM;
		pl->sx = a;
		if (!(b = realloc(pl->sy, np * sizeof(double))))
			return FR_ENOMEM;
		pl->sy = b;
		if (!(c = realloc(pl->sz, np * sizeof(double))))
			return FR_ENOMEM;
		pl->sz = c;
		pl->cap = np;
	}
	arrays(d, v);
	for (int k = 0; k < NARR; k++)
		memcpy(v[k], s->a + (size_t)k * n, n * sizeof(double));
	if (nw > 0) {
		memcpy(d->wsh, s->a + NARR * n, 3 * nw * n * sizeof(double));
		memcpy(d->wemb, s->a + (NARR + 3 * nw) * n, nw * n * sizeof(double));
	}
	memcpy(d->id, s->id, n * sizeof(uint32_t));
	/* the list as saved, in the saved order, is what the next build
	 * carries the tangential histories from (by grain identity) */
	memcpy(pl->row, s->row, (n + 1) * sizeof(size_t));
	memcpy(pl->j, s->j, np * sizeof(uint32_t));
	memcpy(pl->sx, s->s, np * sizeof(double));
	memcpy(pl->sy, s->s + np, np * sizeof(double));
	memcpy(pl->sz, s->s + 2 * np, np * sizeof(double));
	pl->npair = np;
	pl->dirty = 1;
	memcpy(d->wall, s->wall, sizeof(d->wall));
	d->dt = s->dt;
	d->grav_work = s->grav_work;
	memcpy(d->el, s->el, sizeof(d->el));
	d->e_ref = s->e_ref;
	d->e_scale = s->e_scale;
	d->work_ref = s->work_ref;
	d->grow = s->grow;
	d->step = s->step;
	return 0;
}
