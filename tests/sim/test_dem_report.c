/* test_dem_report.c -- the per-stage report of a pack (dem_report.h) on
 * cases with known answers: a simple-cubic lattice between two walls
 * (porosity profile, coordination, equal contact forces, the crush flag),
 * one grain pressed into a plastic wall (its dent), and the VTK snapshot
 * read back by a small reader. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <cmocka.h>
#include "dem.h"
#include "dem_pack.h"
#include "dem_report.h"
#include "dem_vtk.h"
#include "err.h"

#define PI 3.14159265358979323846
#define R0 2.5e-4
static const struct dem_material SAND = { 1e9, 0.25, 2650.0 };

static struct dem_params
params(void)
{
	struct dem_params p;

	memset(&p, 0, sizeof(p));
	p.grain = SAND;
	p.e = 0.5;
	p.mu = 0.5;
	p.dt_fraction = 0.2;
	return p;
}

static double
ystar(void)
{
	return SAND.E / (2.0 * (1.0 - SAND.nu * SAND.nu));
}

/* The slice volumes against the formula's special cases and a midpoint
 * sum of the disc areas. */
static void
test_sphere_slice(void **state)
{
	const double r = 1.3, c = 0.4;
	double sum = 0.0, a = -0.2, b = 1.1;
	const int n = 200000;

	(void)state;
	assert_true(fabs(dem_sphere_slice(r, c, -10, 10) / (4.0 / 3.0 * PI * r * r * r) - 1) < 1e-14);
	assert_true(fabs(dem_sphere_slice(r, c, c, 10) / (2.0 / 3.0 * PI * r * r * r) - 1) < 1e-14);
	assert_true(dem_sphere_slice(r, c, c + r, c + 2 * r) == 0.0);
	for (int k = 0; k < n; k++) {
		double z = a + (b - a) * (k + 0.5) / n, t = z - c;

		sum += PI * (r * r - t * t) * (b - a) / n;
	}
	assert_true(fabs(dem_sphere_slice(r, c, a, b) / sum - 1) < 1e-9);
}

/* A simple-cubic lattice, 4 x 4 grains periodic across x and y, 4 layers
 * between two walls along z.  Spacing s = 2 r - 2 delta: every neighbour
 * overlaps by 2 delta, every wall grain its wall by delta. */
#define NL 4
#define DELTA (1e-4 * R0)

static struct dem *
lattice(int *lo, int *hi, double hardness)
{
	const double s = 2 * R0 - 2 * DELTA, L = NL * s;
	struct dem_params p = params();
	struct dem_box b = { { 0, 0, 0 }, { L, L, L }, { 1, 1, 0 } };
	const double up[3] = { 0, 0, 1 }, down[3] = { 0, 0, -1 }, v[3] = { 0, 0, 0 };
	char err[FR_ERRLEN];
	struct dem *d = dem_new(&p, &b, NL * NL * NL, err, sizeof(err));

	assert_non_null(d);
	for (int i = 0; i < NL; i++)
		for (int j = 0; j < NL; j++)
			for (int k = 0; k < NL; k++) {
				double x[3] = { (i + 0.5) * s, (j + 0.5) * s, (k + 0.5) * s };

				assert_int_equal(dem_add(d, x, v, R0), 0);
			}
	*lo = dem_add_wall(d, up, 0.0, &SAND);
	*hi = dem_add_wall(d, down, -L, &SAND);
	d->wall[*lo].hardness = d->wall[*hi].hardness = hardness;
	assert_int_equal(dem_prepare(d, err, sizeof(err)), 0);
	return d;
}

static void
test_lattice(void **state)
{
	const double s = 2 * R0 - 2 * DELTA;
	struct dem_report_spec sp = { 0, 1, 8 * NL, 0.0 };
	struct dem_report o;
	int lo, hi;
	struct dem *d = lattice(&lo, &hi, 0.0);
	const double fgg = 4.0 / 3.0 * ystar() * sqrt(R0 / 2) * pow(2 * DELTA, 1.5);
	const double pgg = 4.0 * ystar() / (3.0 * PI) * sqrt(2 * DELTA / (R0 / 2));
	const double pgw = 4.0 * ystar() / (3.0 * PI) * sqrt(DELTA / R0);

	(void)state;
	sp.wall_lo = lo;
	sp.wall_hi = hi;
	assert_int_equal(dem_report(d, &sp, &o), 0);
	assert_int_equal(o.axis, 2);
	assert_true(fabs(o.width - NL * s) < 1e-15);
	/* the mean: 1 - pi/6 up to the overlaps (relative 1e-4) */
	printf("# lattice: porosity %.6f (1 - pi/6 = %.6f), z %.4f / %.4f / %.4f, "
	       "%zu rattlers\n", o.porosity_mean, 1 - PI / 6, o.z_grains, o.z_all,
	       o.z_mech, o.n_rattlers);
	assert_true(fabs(o.porosity_mean - (1 - PI / 6)) < 1e-3);
	/* 8 slices a layer: each the disc areas' mean over it, about its
	 * layer's centre; a centre count would put the whole grain in one */
	for (int k = 0; k < o.bins; k++) {
		double t0 = fmod(k * s / 8, s) - 0.5 * s, t1 = t0 + s / 8;
		double want = 1 - PI * (R0 * R0 * (t1 - t0) - (t1 * t1 * t1 - t0 * t0 * t0) / 3)
			      / (s * s * (t1 - t0));

		if (fabs(o.porosity[k] - want) > 2e-3)
			fail_msg("slice %d: porosity %.6f, expected %.6f", k, o.porosity[k], want);
	}
	/* 2 lateral contacts per grain and 3 per column of 4: 176 contacts, z 5.5;
	 * with the 32 wall contacts every grain has 6; no rattlers */
	assert_int_equal(o.c_grains, 2 * NL * NL * NL + NL * NL * (NL - 1));
	assert_int_equal(o.c_walls, 2 * NL * NL);
	assert_true(fabs(o.z_grains - 5.5) < 1e-12);
	assert_true(fabs(o.z_all - 6.0) < 1e-12);
	assert_true(fabs(o.z_mech - 5.5) < 1e-12);
	assert_int_equal(o.n_rattlers, 0);
	assert_int_equal(o.touching[0], NL * NL);
	assert_int_equal(o.touching[1], NL * NL);
	assert_int_equal(o.emb[0].count, 0);
	/* every contact carries the same Hertz force */
	assert_int_equal(o.force.count, o.c_grains);
	assert_true(fabs(o.force.mean / fgg - 1) < 1e-6);
	assert_true(fabs(o.force.max / fgg - 1) < 1e-6 && fabs(o.force.p10 / fgg - 1) < 1e-6);
	assert_true(fabs(o.force.n_p90 - 1) < 1e-9 && fabs(o.force.n_max - 1) < 1e-9);
	/* the crush flag: grain-grain contacts press twice the wall ones */
	assert_true(fabs(o.p_max / pgg - 1) < 1e-6);
	sp.grain_strength = 1.01 * pgg;
	assert_int_equal(dem_report(d, &sp, &o), 0);
	assert_int_equal(o.n_crush, 0);
	sp.grain_strength = 0.99 * pgg;
	assert_int_equal(dem_report(d, &sp, &o), 0);
	assert_int_equal(o.n_crush, o.c_grains);
	sp.grain_strength = 0.99 * pgw;
	assert_int_equal(dem_report(d, &sp, &o), 0);
	assert_int_equal(o.n_crush, o.c_grains + o.c_walls);
	/* bad specs */
	sp.bins = 0;
	assert_int_equal(dem_report(d, &sp, &o), FR_EINVAL);
	sp.bins = 4;
	sp.wall_hi = lo;
	assert_int_equal(dem_report(d, &sp, &o), FR_EINVAL);
	dem_free(d);
}

/* One grain pushed dn0 into a slab of hardness H: past the yield approach
 * dy = R (3 pi H / (4 Y*))^2 the rest is the dent, dn0 - dy, and the mean
 * contact pressure is H. */
static void
test_plastic_dent(void **state)
{
	const double H = 30e6, cp = 4.0 * ystar() / (3.0 * PI);
	const double dy = R0 * (H / cp) * (H / cp), dn0 = 5 * dy;
	struct dem_params p = params();
	struct dem_box b = { { -4 * R0, -4 * R0, -4 * R0 }, { 4 * R0, 4 * R0, 8 * R0 }, { 0, 0, 0 } };
	const double up[3] = { 0, 0, 1 }, down[3] = { 0, 0, -1 }, v[3] = { 0, 0, 0 };
	double x[3] = { 0, 0, R0 - dn0 };
	struct dem_report_spec sp = { 0, 1, 4, 0.9 * H };
	struct dem_report o;
	char err[FR_ERRLEN];
	struct dem *d = dem_new(&p, &b, 1, err, sizeof(err));
	int lo, hi;

	(void)state;
	assert_non_null(d);
	assert_int_equal(dem_add(d, x, v, R0), 0);
	lo = dem_add_wall(d, up, 0.0, &SAND);
	hi = dem_add_wall(d, down, -8 * R0, &SAND);
	d->wall[lo].hardness = d->wall[hi].hardness = H;
	sp.wall_lo = lo;
	sp.wall_hi = hi;
	assert_int_equal(dem_report(d, &sp, &o), FR_ESTATE);    /* not prepared */
	assert_int_equal(dem_prepare(d, err, sizeof(err)), 0);
	assert_int_equal(dem_report(d, &sp, &o), 0);
	printf("# dent %.6g m (expected %.6g), pressure %.4g Pa (H %.4g)\n",
	       o.emb[0].mean, dn0 - dy, o.p_max, H);
	assert_int_equal(o.emb[0].count, 1);
	assert_true(fabs(o.emb[0].mean / (dn0 - dy) - 1) < 1e-12);
	assert_true(o.emb[0].p10 == o.emb[0].mean && o.emb[0].p90 == o.emb[0].mean);
	assert_int_equal(o.emb[1].count, 0);
	assert_int_equal(o.touching[0], 1);
	assert_true(fabs(o.p_max / H - 1) < 1e-9);
	assert_int_equal(o.n_crush, 1);
	assert_int_equal(o.n_rattlers, 1);
	assert_true(fabs(o.width - 8 * R0) < 1e-15);
	sp.grain_strength = 1.1 * H;
	assert_int_equal(dem_report(d, &sp, &o), 0);
	assert_int_equal(o.n_crush, 0);
	dem_free(d);
}

/* ---- the VTK snapshot, read back ---- */

struct vtk {
	size_t npoints, nverts, npolys, npd, ncd;
	double *pts;
	double *radius, *emb, *vel;
	long *id, *kind;
	int ascii, polydata;
	char version[64];
};

static char *
next_word(FILE *fp, char *buf, size_t n)
{
	return fscanf(fp, "%255s", buf) == 1 && n > 0 ? buf : NULL;
}

/* A reader of the subset of legacy VTK that dem_vtk writes; it checks the
 * section headers in order and the counts they announce. */
static int
vtk_read(const char *path, struct vtk *v)
{
	FILE *fp = fopen(path, "r");
	char line[512], w[256], name[256], type[256];
	size_t a, b;

	memset(v, 0, sizeof(*v));
	if (fp == NULL)
		return -1;
	if (!fgets(line, sizeof(line), fp) || sscanf(line, "# vtk DataFile Version %63s", v->version) != 1)
		goto bad;
	if (!fgets(line, sizeof(line), fp))             /* title */
		goto bad;
	if (!fgets(line, sizeof(line), fp))
		goto bad;
	v->ascii = strcmp(line, "ASCII\n") == 0;
	if (!fgets(line, sizeof(line), fp))
		goto bad;
	v->polydata = strcmp(line, "DATASET POLYDATA\n") == 0;
	if (fscanf(fp, " POINTS %zu %255s", &v->npoints, type) != 2 || strcmp(type, "double"))
		goto bad;
	v->pts = calloc(3 * v->npoints + 1, sizeof(double));
	for (size_t i = 0; i < 3 * v->npoints; i++)
		if (fscanf(fp, "%lf", &v->pts[i]) != 1)
			goto bad;
	if (fscanf(fp, " VERTICES %zu %zu", &v->nverts, &b) != 2 || b != 2 * v->nverts)
		goto bad;
	for (size_t i = 0; i < v->nverts; i++)
		if (fscanf(fp, "%zu %zu", &a, &b) != 2 || a != 1 || b != i)
			goto bad;
	if (fscanf(fp, " POLYGONS %zu %zu", &v->npolys, &b) != 2 || b != 5 * v->npolys)
		goto bad;
	for (size_t i = 0; i < 5 * v->npolys; i++)
		if (fscanf(fp, "%zu", &a) != 1 || (i % 5 == 0 && a != 4) || (i % 5 && a >= v->npoints))
			goto bad;
	if (fscanf(fp, " POINT_DATA %zu", &v->npd) != 1 || v->npd != v->npoints)
		goto bad;
	v->radius = calloc(v->npd + 1, sizeof(double));
	v->emb = calloc(v->npd + 1, sizeof(double));
	v->vel = calloc(3 * v->npd + 1, sizeof(double));
	v->id = calloc(v->npd + 1, sizeof(long));
	while (next_word(fp, w, sizeof(w)) && strcmp(w, "CELL_DATA") != 0) {
		if (strcmp(w, "SCALARS") == 0) {
			if (fscanf(fp, "%255s %255s 1 LOOKUP_TABLE default", name, type) != 2)
				goto bad;
			for (size_t i = 0; i < v->npd; i++) {
				double x;

				if (fscanf(fp, "%lf", &x) != 1)
					goto bad;
				if (strcmp(name, "radius") == 0)
					v->radius[i] = x;
				else if (strcmp(name, "embedment") == 0)
					v->emb[i] = x;
				else if (strcmp(name, "id") == 0 && strcmp(type, "int") == 0)
					v->id[i] = (long)x;
				else
					goto bad;
			}
		} else if (strcmp(w, "VECTORS") == 0) {
			if (fscanf(fp, "%255s %255s", name, type) != 2 || strcmp(name, "velocity"))
				goto bad;
			for (size_t i = 0; i < 3 * v->npd; i++)
				if (fscanf(fp, "%lf", &v->vel[i]) != 1)
					goto bad;
		} else
			goto bad;
	}
	if (fscanf(fp, "%zu SCALARS kind int 1 LOOKUP_TABLE default", &v->ncd) != 1)
		goto bad;
	v->kind = calloc(v->ncd + 1, sizeof(long));
	for (size_t i = 0; i < v->ncd; i++)
		if (fscanf(fp, "%ld", &v->kind[i]) != 1)
			goto bad;
	if (fscanf(fp, "%255s", w) == 1)       /* nothing after the last section */
		goto bad;
	fclose(fp);
	return 0;
bad:
	fclose(fp);
	return -1;
}

static void
vtk_free(struct vtk *v)
{
	free(v->pts);
	free(v->radius);
	free(v->emb);
	free(v->vel);
	free(v->id);
	free(v->kind);
}

static void
test_vtk(void **state)
{
	char path[256], err[FR_ERRLEN], tmpl[] = "/tmp/test_dem_vtk.XXXXXX";
	const double s = 2 * R0 - 2 * DELTA;
	struct vtk v;
	int lo, hi;
	struct dem *d = lattice(&lo, &hi, 30e6);
	size_t n = d->n, found = 0;

	(void)state;
	assert_non_null(mkdtemp(tmpl));
	snprintf(path, sizeof(path), "%s/stage1.vtk", tmpl);
	d->vx[3] = 0.25;
	d->wall[hi].vel = -0.01;
	d->wemb[5 * (size_t)d->nwall + (size_t)lo] = 3e-6;
	assert_int_equal(dem_vtk_write(d, path, "lattice", err, sizeof(err)), 0);
	assert_int_equal(vtk_read(path, &v), 0);
	assert_string_equal(v.version, "3.0");
	assert_true(v.ascii && v.polydata);
	assert_int_equal(v.npoints, n + 8);
	assert_int_equal(v.nverts, n);
	assert_int_equal(v.npolys, 2);
	assert_int_equal(v.ncd, n + 2);
	for (size_t i = 0; i < n; i++) {
		assert_true(v.pts[3 * i] == d->x[i] && v.pts[3 * i + 2] == d->z[i]);
		assert_true(v.radius[i] == d->r[i]);
		assert_int_equal(v.id[i], d->id[i]);
		assert_true(v.vel[3 * i] == d->vx[i]);
		assert_int_equal(v.kind[i], 0);
		found += v.emb[i] == 3e-6 && i == 5;
	}
	assert_int_equal(found, 1);
	/* the top wall's quad at z = L, moving down */
	for (size_t k = n + 4; k < n + 8; k++) {
		assert_true(fabs(v.pts[3 * k + 2] - NL * s) < 1e-15);
		assert_true(v.vel[3 * k + 2] == 0.01);
		assert_int_equal(v.id[k], -1);
	}
	assert_int_equal(v.kind[n + 1], 1);
	vtk_free(&v);
	/* an unwritable place: an error naming it, and no file */
	snprintf(path, sizeof(path), "%s/no/such/dir.vtk", tmpl);
	assert_int_equal(dem_vtk_write(d, path, "x", err, sizeof(err)), FR_EIO);
	assert_non_null(strstr(err, "no/such"));
	snprintf(path, sizeof(path), "%s/stage1.vtk", tmpl);
	unlink(path);
	rmdir(tmpl);
	dem_free(d);
}

/* A random pack pressed by the servo platen: the contact forces have the
 * wide spread of a granular pack (p90 well above the mean, the largest
 * several times it), the coordination of a dense frictional pack, and
 * the porosity is highest in the slice against each wall (the wall
 * orders the first layer). */
static void
test_pack(void **state)
{
	const double L = 10 * R0, T = 10 * R0;
	struct dem_params p = params();
	struct dem_box b = { { 0, 0, 0 }, { L, L, T }, { 1, 1, 0 } };
	struct dem_pack_spec ps = { { 0, 0, 0 }, { L, L, T }, 0.6,
				    { 1.6 * R0, 2.4 * R0, NULL, NULL, 0 }, 11, 3000, 0.0 };
	const double up[3] = { 0, 0, 1 }, down[3] = { 0, 0, -1 };
	struct dem_report_spec sp = { 0, 1, 20, 0.0 };
	struct dem_report o;
	char err[FR_ERRLEN];
	struct dem *d = dem_new(&p, &b, 1000, err, sizeof(err));
	long steps;
	int lo, hi, rc;

	(void)state;
	assert_non_null(d);
	lo = dem_add_wall(d, up, 0.0, &SAND);
	hi = dem_add_wall(d, down, -T, &SAND);
	assert_true(dem_pack_place(d, &ps, err, sizeof(err)) > 100);
	assert_int_equal(dem_prepare(d, err, sizeof(err)), 0);
	assert_int_equal(dem_pack_grow(d, &ps, err, sizeof(err)), 0);
	rc = dem_servo(d, hi, 1e6, L * L, 0.05, 400000, &steps, err, sizeof(err));
	if (rc != 0)
		fail_msg("servo: %s", err);
	sp.wall_lo = lo;
	sp.wall_hi = hi;
	assert_int_equal(dem_report(d, &sp, &o), 0);
	printf("# pack: %zu grains, width %.4g mm, porosity %.4f (walls %.3f %.3f), "
	       "z %.3f, z_mech %.3f, %zu rattlers; forces %zu: mean %.3g N, "
	       "p10 %.2f p50 %.2f p90 %.2f max %.2f of the mean\n", o.n_grains,
	       o.width * 1e3, o.porosity_mean, o.porosity[0], o.porosity[o.bins - 1],
	       o.z_grains, o.z_mech, o.n_rattlers, o.force.count, o.force.mean,
	       o.force.n_p10, o.force.n_p50, o.force.n_p90, o.force.n_max);
	assert_true(o.porosity_mean > 0.3 && o.porosity_mean < 0.5);
	assert_true(o.porosity[0] > o.porosity_mean && o.porosity[o.bins - 1] > o.porosity_mean);
	assert_true(o.z_mech > 4.0 && o.z_mech < 7.0);
	assert_true(o.force.n_p50 < 1.0 && o.force.n_p90 > 1.5 && o.force.n_max > 3.0);
	dem_free(d);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_sphere_slice),
		cmocka_unit_test(test_lattice),
		cmocka_unit_test(test_plastic_dent),
		cmocka_unit_test(test_vtk),
		cmocka_unit_test(test_pack),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
