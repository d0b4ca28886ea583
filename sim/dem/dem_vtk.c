/* dem_vtk.c -- legacy VTK snapshots of the grains and walls (dem_vtk.h). */
#include <math.h>
#include <stdio.h>
#include "dem_vtk.h"
#include "dem_report.h"
#include "err.h"
#include "fileio.h"

static int
drawn(const struct dem *d)
{
	int m = 0;

	for (int w = 0; w < d->nwall; w++)
		m += dem_wall_axis(&d->wall[w]) >= 0;
	return m;
}

/* The four corners of an axis-normal wall, counter-clockwise seen along n. */
static void
corners(const struct dem *d, const struct dem_wall *W, double c[4][3])
{
	const int a = dem_wall_axis(W), b1 = (a + 1) % 3, b2 = (a + 2) % 3;
	const double at = W->off * W->n[a];
	static const int u[4] = { 0, 1, 1, 0 }, v[4] = { 0, 0, 1, 1 };

	for (int k = 0; k < 4; k++) {
		c[k][a] = at;
		c[k][b1] = u[k] ? d->box.hi[b1] : d->box.lo[b1];
		c[k][b2] = v[k] ? d->box.hi[b2] : d->box.lo[b2];
	}
}

static double
deepest(const struct dem *d, size_t i)
{
	double e = 0.0;

	for (int w = 0; d->wemb != NULL && w < d->nwall; w++)
		e = fmax(e, d->wemb[i * (size_t)d->nwall + (size_t)w]);
	return e;
}

static void
write_body(FILE *fp, const struct dem *d, const char *title)
{
	const size_t n = d->n;
	const int m = drawn(d);
	const size_t np = n + 4 * (size_t)m;
	double c[4][3];
	size_t base;

	fprintf(fp, "# vtk DataFile Version 3.0\n");
	/* the title is one line of at most 255 characters */
	fprintf(fp, "%.200s\nASCII\nDATASET POLYDATA\n", title != NULL ? title : "fracsim dem");
	fprintf(fp, "POINTS %zu double\n", np);
	for (size_t i = 0; i < n; i++)
		fprintf(fp, "%.17g %.17g %.17g\n", d->x[i], d->y[i], d->z[i]);
	for (int w = 0; w < d->nwall; w++) {
		if (dem_wall_axis(&d->wall[w]) < 0)
			continue;
		corners(d, &d->wall[w], c);
		for (int k = 0; k < 4; k++)
			fprintf(fp, "%.17g %.17g %.17g\n", c[k][0], c[k][1], c[k][2]);
	}
	fprintf(fp, "VERTICES %zu %zu\n", n, 2 * n);
	for (size_t i = 0; i < n; i++)
		fprintf(fp, "1 %zu\n", i);
	fprintf(fp, "POLYGONS %d %d\n", m, 5 * m);
	base = n;
	for (int k = 0; k < m; k++, base += 4)
		fprintf(fp, "4 %zu %zu %zu %zu\n", base, base + 1, base + 2, base + 3);
	fprintf(fp, "POINT_DATA %zu\nSCALARS radius double 1\nLOOKUP_TABLE default\n", np);
	for (size_t i = 0; i < n; i++)
		fprintf(fp, "%.17g\n", d->r[i]);
	for (size_t k = 0; k < 4 * (size_t)m; k++)
		fprintf(fp, "0\n");
	fprintf(fp, "SCALARS id int 1\nLOOKUP_TABLE default\n");
	for (size_t i = 0; i < n; i++)
		fprintf(fp, "%u\n", (unsigned)d->id[i]);
	for (size_t k = 0; k < 4 * (size_t)m; k++)
		fprintf(fp, "-1\n");
	fprintf(fp, "SCALARS embedment double 1\nLOOKUP_TABLE default\n");
	for (size_t i = 0; i < n; i++)
		fprintf(fp, "%.17g\n", deepest(d, i));
	for (size_t k = 0; k < 4 * (size_t)m; k++)
		fprintf(fp, "0\n");
	fprintf(fp, "VECTORS velocity double\n");
	for (size_t i = 0; i < n; i++)
		fprintf(fp, "%.17g %.17g %.17g\n", d->vx[i], d->vy[i], d->vz[i]);
	for (int w = 0; w < d->nwall; w++) {
		const struct dem_wall *W = &d->wall[w];

		if (dem_wall_axis(W) < 0)
			continue;
		for (int k = 0; k < 4; k++)
			fprintf(fp, "%.17g %.17g %.17g\n", W->vel * W->n[0], W->vel * W->n[1],
				W->vel * W->n[2]);
	}
	fprintf(fp, "CELL_DATA %zu\nSCALARS kind int 1\nLOOKUP_TABLE default\n", n + (size_t)m);
	for (size_t i = 0; i < n; i++)
		fprintf(fp, "0\n");
	for (int k = 0; k < m; k++)
		fprintf(fp, "1\n");
}

struct body {
	const struct dem *d;
	const char *title;
};

static int
body(FILE *fp, void *ctx)
{
	const struct body *b = ctx;

	write_body(fp, b->d, b->title);
	return 0;
}

int
dem_vtk_write(const struct dem *d, const char *path, const char *title,
	      char *err, size_t errlen)
{
	struct body b = { d, title };

	if (d == NULL || path == NULL)
		return FR_EINVAL;
	return fio_write_atomic(path, body, &b, err, errlen);
}
