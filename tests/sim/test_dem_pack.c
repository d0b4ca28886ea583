/* test_dem_pack.c -- the geometric pack, its cache, the representative
 * volume and the cell's stage runner, against stated targets:
 *   - the pack's solid fraction is the target within one grain's volume;
 *   - after the generator no overlap exceeds its tolerance (2 % of the
 *     smaller radius), and after the DEM relax none exceeds 2 %;
 *   - the same spec gives the same bits, whatever the thread count;
 *   - a periodic axis has no wall effect: the solid-fraction profile along
 *     the flow is flat within 0.06 (its edges included), while along the
 *     thickness the layer at a slab is clearly looser;
 *   - the cache: the second build is a hit with identical positions, a
 *     damaged or truncated file is refused with "corrupt", no temporary
 *     file is left behind;
 *   - the closed pack (relaxed and closed at 0.2 MPa before the first
 *     stage) is cached too: the second run loads it and its stage gives
 *     the same bits as the first run's, and as a run without a cache; a
 *     changed key, a truncated or a damaged file rebuild it (same bits);
 *   - the stage runner: the width falls with stress, the platen meets each
 *     stress within 1 %, the inertial number stays below 1e-3, and unloading
 *     keeps the plastic embedment;
 *   - a push along the flow beyond what the slabs' friction holds is
 *     refused at once as out of range (twice the hold), while a tenth of
 *     the hold settles to the stress within 1 %. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <dirent.h>
#include <unistd.h>
#include <cmocka.h>
#include "dem.h"
#include "dem_pack.h"
#include "dem_cache.h"
#include "dem_cell.h"
#include "err.h"

#define PI 3.14159265358979323846

/* 20/40 sand in a 6 x 6 mm RVE, 4 mm thick, periodic along x and y */
static struct dem_packing_spec
rve_spec(double phi, uint64_t seed, int threads)
{
	struct dem_packing_spec s;

	memset(&s, 0, sizeof(s));
	s.hi[0] = s.hi[1] = 6e-3;
	s.hi[2] = 4e-3;
	s.phi = phi;
	s.sizes.d_min = 425e-6;
	s.sizes.d_max = 850e-6;
	s.seed = seed;
	s.periodic[0] = s.periodic[1] = 1;
	s.tol = 0.02;
	s.threads = threads;
	return s;
}

/* The largest overlap of any pair over the smaller radius (all pairs). */
static double
max_overlap(size_t n, const double *x, const double *y, const double *z, const double *r,
	    const double L[3], const int per[3])
{
	double worst = 0.0;

	for (size_t i = 0; i < n; i++)
		for (size_t j = i + 1; j < n; j++) {
			double d[3] = { x[i] - x[j], y[i] - y[j], z[i] - z[j] }, s = 0.0;

			for (int a = 0; a < 3; a++) {
				if (per[a])
					d[a] -= L[a] * nearbyint(d[a] / L[a]);
				s += d[a] * d[a];
			}
			s = r[i] + r[j] - sqrt(s);
			if (s / fmin(r[i], r[j]) > worst)
				worst = s / fmin(r[i], r[j]);
		}
	return worst;
}

static void
test_solid_fraction_and_overlaps(void **state)
{
	struct dem_packing_spec s = rve_spec(0.58, 3, 1);
	struct dem_packing p;
	char err[FR_ERRLEN];
	double V = 6e-3 * 6e-3 * 4e-3, L[3] = { 6e-3, 6e-3, 4e-3 }, vol = 0.0, ov;
	const int per[3] = { 1, 1, 0 };

	(void)state;
	assert_int_equal(dem_packing_make(&s, &p, err, sizeof(err)), 0);
	for (size_t i = 0; i < p.n; i++) {
		vol += 4.0 / 3.0 * PI * p.r[i] * p.r[i] * p.r[i];
		/* every centre inside, at least r from the slabs */
		assert_true(p.x[i] >= 0.0 && p.x[i] < L[0] && p.y[i] >= 0.0 && p.y[i] < L[1]);
		assert_true(p.z[i] >= p.r[i] * (1 - 1e-12) && p.z[i] <= L[2] - p.r[i] * (1 - 1e-12));
		assert_true(p.r[i] >= 0.5 * 425e-6 && p.r[i] <= 0.5 * 850e-6);
	}
	ov = max_overlap(p.n, p.x, p.y, p.z, p.r, L, per);
	printf("# %zu grains, phi %.4f (target 0.58), %ld sweeps, largest overlap %.4f r "
	       "(reported %.4f)\n", p.n, vol / V, p.sweeps, ov, p.max_overlap);
	/* the target within one largest grain's volume */
	assert_true(vol / V >= 0.58 && vol / V < 0.58 + PI / 6 * pow(850e-6, 3) / V);
	assert_true(fabs(p.phi - vol / V) < 1e-12);
	assert_true(ov < 0.02);
	assert_true(fabs(ov - p.max_overlap) < 1e-9);
	/* the sizes are uniform over the sieve range: the mean radius within
	 * 4 standard errors of the middle */
	{
		double m = 0.0;

		for (size_t i = 0; i < p.n; i++)
			m += p.r[i];
		m /= (double)p.n;
		assert_true(fabs(m - 318.75e-6) < 4 * 122.7e-6 / sqrt((double)p.n));
	}
	dem_packing_free(&p);
}

static void
test_same_seed_same_bits(void **state)
{
	struct dem_packing_spec s1 = rve_spec(0.55, 11, 1), s2 = rve_spec(0.55, 11, 2);
	struct dem_packing a, b, c;
	char err[FR_ERRLEN];

	(void)state;
	assert_int_equal(dem_packing_make(&s1, &a, err, sizeof(err)), 0);
	assert_int_equal(dem_packing_make(&s2, &b, err, sizeof(err)), 0);
	assert_int_equal(a.n, b.n);
	assert_memory_equal(a.x, b.x, a.n * sizeof(double));
	assert_memory_equal(a.y, b.y, a.n * sizeof(double));
	assert_memory_equal(a.z, b.z, a.n * sizeof(double));
	assert_memory_equal(a.r, b.r, a.n * sizeof(double));
	s1.seed = 12;
	assert_int_equal(dem_packing_make(&s1, &c, err, sizeof(err)), 0);
	assert_true(c.n != a.n || memcmp(c.x, a.x, a.n * sizeof(double)) != 0);
	dem_packing_free(&a);
	dem_packing_free(&b);
	dem_packing_free(&c);
}

/* The volume of a sphere (centre c, radius r) between the planes a and b. */
static double
slab_volume(double c, double r, double a, double b)
{
	double t1 = fmax(a - c, -r), t2 = fmin(b - c, r);

	if (t2 <= t1)
		return 0.0;
	return PI * ((r * r * t2 - t2 * t2 * t2 / 3) - (r * r * t1 - t1 * t1 * t1 / 3));
}

/* The solid fraction in nb bins along axis, exact (sphere slices; images on a
 * periodic axis). */
static void
profile(const struct dem_packing *p, const double L[3], int axis, int per, int nb, double *phi)
{
	const double *c = axis == 0 ? p->x : axis == 1 ? p->y : p->z;
	double w = L[axis] / nb, area = L[0] * L[1] * L[2] / L[axis];

	for (int k = 0; k < nb; k++) {
		double v = 0.0;

		for (size_t i = 0; i < p->n; i++)
			for (int im = per ? -1 : 0; im <= (per ? 1 : 0); im++)
				v += slab_volume(c[i] + im * L[axis], p->r[i], k * w, (k + 1) * w);
		phi[k] = v / (area * w);
	}
}

static void
test_periodic_no_wall_effect(void **state)
{
	struct dem_packing_spec s = rve_spec(0.58, 5, 1);
	struct dem_packing p;
	char err[FR_ERRLEN];
	double L[3] = { 12e-3, 12e-3, 4e-3 }, px[12], pz[16], mean = 0.0, dev = 0.0;

	(void)state;
	s.hi[0] = s.hi[1] = 12e-3;    /* bins of 1 mm, some 300 grains each */
	assert_int_equal(dem_packing_make(&s, &p, err, sizeof(err)), 0);
	profile(&p, L, 0, 1, 12, px);
	profile(&p, L, 2, 0, 16, pz);
	for (int k = 0; k < 12; k++)
		mean += px[k] / 12;
	for (int k = 0; k < 12; k++)
		dev = fmax(dev, fabs(px[k] - mean));
	printf("# along the flow: mean %.4f, largest deviation %.4f (edges %.4f %.4f); "
	       "across: at the slabs %.4f %.4f, middle %.4f\n", mean, dev, px[0], px[11],
	       pz[0], pz[15], pz[8]);
	assert_true(fabs(mean - 0.58) < 0.005);
	assert_true(dev < 0.06);
	/* the layer within 0.25 mm of a slab is clearly looser: the test can
	 * see a wall effect where there is one */
	assert_true(pz[0] < mean - 0.15 && pz[15] < mean - 0.15);
	dem_packing_free(&p);
}

static int
count_files(const char *dir, const char *prefix)
{
	DIR *d = opendir(dir);
	struct dirent *e;
	int n = 0;

	assert_non_null(d);
	while ((e = readdir(d)))
		n += strncmp(e->d_name, prefix, strlen(prefix)) == 0;
	closedir(d);
	return n;
}

static void
test_cache_hit_and_corrupt(void **state)
{
	char tmpl[] = "/tmp/test_dem_pack.XXXXXX", dir[256], key[8192], path[4400];
	char err[FR_ERRLEN];
	struct dem_packing_spec s = rve_spec(0.55, 21, 1);
	struct dem_packing a, b, c;
	int hit = -1;
	FILE *f;
	long len;

	(void)state;
	assert_non_null(mkdtemp(tmpl));
	/* a directory that does not exist yet: created with its parents */
	snprintf(dir, sizeof(dir), "%s/sub/packs", tmpl);
	assert_int_equal(dem_cache_packing(dir, &s, &a, &hit, err, sizeof(err)), 0);
	assert_int_equal(hit, 0);
	assert_int_equal(dem_cache_packing(dir, &s, &b, &hit, err, sizeof(err)), 0);
	assert_int_equal(hit, 1);
	assert_int_equal(a.n, b.n);
	assert_memory_equal(a.x, b.x, a.n * sizeof(double));
	assert_memory_equal(a.y, b.y, a.n * sizeof(double));
	assert_memory_equal(a.z, b.z, a.n * sizeof(double));
	assert_memory_equal(a.r, b.r, a.n * sizeof(double));
	assert_true(a.sweeps == b.sweeps && a.max_overlap == b.max_overlap && a.phi == b.phi);
	assert_int_equal(count_files(dir, "pack-"), 1);
	assert_int_equal(count_files(dir, ".pack-"), 0);   /* no temporary left */
	dem_packing_free(&b);
	/* another seed is another pack (a miss, then two files) */
	s.seed = 22;
	assert_int_equal(dem_cache_packing(dir, &s, &c, &hit, err, sizeof(err)), 0);
	assert_int_equal(hit, 0);
	assert_int_equal(count_files(dir, "pack-"), 2);
	dem_packing_free(&c);
	s.seed = 21;
	/* damage one byte in the middle of the positions */
	assert_int_equal(dem_cache_key(&s, key, sizeof(key)), 0);
	assert_int_equal(dem_cache_path(dir, key, path, sizeof(path)), 0);
	assert_non_null(f = fopen(path, "r+b"));
	fseek(f, 0, SEEK_END);
	len = ftell(f);
	fseek(f, len / 2, SEEK_SET);
	int ch = fgetc(f);
	fseek(f, len / 2, SEEK_SET);
	fputc(ch ^ 0x10, f);
	fclose(f);
	assert_int_equal(dem_cache_packing(dir, &s, &b, &hit, err, sizeof(err)), FR_EPARSE);
	printf("# %s\n", err);
	assert_non_null(strstr(err, "corrupt"));
	assert_non_null(strstr(err, path));
	/* truncated */
	assert_int_equal(truncate(path, len - 100), 0);
	assert_int_equal(dem_cache_load(dir, key, &b, err, sizeof(err)), FR_EPARSE);
	assert_non_null(strstr(err, "corrupt"));
	/* deleted: rebuilt, and the same bits as the first build */
	assert_int_equal(unlink(path), 0);
	assert_int_equal(dem_cache_packing(dir, &s, &b, &hit, err, sizeof(err)), 0);
	assert_int_equal(hit, 0);
	assert_memory_equal(a.x, b.x, a.n * sizeof(double));
	dem_packing_free(&a);
	dem_packing_free(&b);
	/* "" is no cache at all */
	assert_int_equal(dem_cache_packing("", &s, &a, &hit, err, sizeof(err)), 0);
	assert_int_equal(hit, 0);
	dem_packing_free(&a);
	{
		char cmd[600];

		snprintf(cmd, sizeof(cmd), "rm -rf '%s'", tmpl);
		assert_int_equal(system(cmd), 0);
	}
}

static void
test_domain_choice(void **state)
{
	struct dem_cell_spec s;
	struct dem_domain d;
	char err[FR_ERRLEN];

	(void)state;
	dem_cell_paper(&s);
	assert_int_equal(dem_cell_domain("rve", 12, &s, &d, err, sizeof(err)), 0);
	printf("# rve: %s\n", d.why);
	assert_int_equal(d.kind, DEM_DOMAIN_RVE);
	assert_true(fabs(d.size[0] - 12 * 637.5e-6) < 1e-12 && d.size[1] == d.size[0]);
	assert_true(fabs(d.tiles - 0.1 * 0.05 / (d.size[0] * d.size[0])) < 1e-9);
	assert_non_null(strstr(d.why, "homogeneous"));
	/* the whole cell of 20/40 at porosity 0.36: pi/6 E[d^3] per grain */
	assert_int_equal(dem_cell_domain("cell", 12, &s, &d, err, sizeof(err)), 0);
	printf("# cell: %s\n", d.why);
	assert_int_equal(d.kind, DEM_DOMAIN_CELL);
	assert_true(d.tiles == 1.0);
	assert_true(fabs(d.grains - 0.64 * 2e-5 / (PI / 6 * (pow(850e-6, 4) - pow(425e-6, 4))
					       / (4 * 425e-6))) < 1.0);
	assert_int_equal(dem_cell_domain(NULL, 0, &s, &d, err, sizeof(err)), 0);
	assert_int_equal(d.kind, DEM_DOMAIN_RVE);
	assert_non_null(strstr(d.why, "auto"));
	/* an RVE larger than the cell: the cell, and why */
	assert_int_equal(dem_cell_domain("rve", 100, &s, &d, err, sizeof(err)), 0);
	assert_int_equal(d.kind, DEM_DOMAIN_CELL);
	assert_non_null(strstr(d.why, "would not fit"));
	assert_int_equal(dem_cell_domain("tiles", 12, &s, &d, err, sizeof(err)), FR_EINVAL);
	assert_non_null(strstr(err, "'tiles'"));
	assert_int_equal(dem_cell_domain("rve", 2, &s, &d, err, sizeof(err)), FR_EINVAL);
	assert_non_null(strstr(err, "rve_size = 2"));
	/* the DEM list needs 3.5 largest diameters on a periodic axis */
	assert_int_equal(dem_cell_domain("rve", 4.6, &s, &d, err, sizeof(err)), FR_EINVAL);
	printf("# %s\n", err);
	assert_non_null(strstr(err, "at least 4.7"));
	assert_int_equal(dem_cell_domain("rve", 4.7, &s, &d, err, sizeof(err)), 0);
}

/* A small RVE (5 d50 square, 2.4 mm) through 3, 9, 15 and back to 9 MPa. */
static void
test_stage_runner(void **state)
{
	static const double st[] = { 3e6, 9e6, 15e6, 9e6 };
	struct dem_cell_spec s;
	struct dem_stage_result r[4];
	char err[FR_ERRLEN];
	struct dem_cell *c;
	double ov, L[3];
	const int per[3] = { 1, 1, 0 };

	(void)state;
	dem_cell_paper(&s);
	s.width = 2.4e-3;
	s.rve_diameters = 5;
	/* 0.15 of the Rayleigh step: at 0.25 the stiff unloading branch of the
	 * plastic slab (dem.h) made dents grow by 10 % on unloading, a
	 * numerical artefact gone at 0.2 and below (dem_cell.h) */
	s.dt_fraction = 0.15;
	/* slabs soft enough (3 x UCS) that the 98 grains dent at 3 MPa already;
	 * the calibrated hardness (DEM_HARDNESS_UCS) dents them from about 5 */
	s.hardness = 3.0 * 15e6;
	s.cache_dir = "";
	c = dem_cell_new(&s, err, sizeof(err));
	if (!c)
		fail_msg("%s", err);
	/* after the relax no overlap above 2 % of the smaller radius */
	L[0] = L[1] = c->dom.size[0];
	L[2] = 1.0;
	ov = max_overlap(c->d->n, c->d->x, c->d->y, c->d->z, c->d->r, L, per);
	printf("# %zu grains; after the relax the largest overlap is %.4f r\n", c->d->n, ov);
	assert_true(ov < 0.02);
	for (int k = 0; k < 4; k++) {
		int rc = dem_cell_stage(c, st[k], &r[k], err, sizeof(err));

		if (rc != 0)
			fail_msg("stage %d: %s", k, err);
		printf("# %.0f MPa: width %.4f mm, embedment bottom %.2f um (%zu), top %.2f um "
		       "(%zu), %ld steps, I %.2g; stress top %.4g (window %.4g) bottom %.4g MPa\n",
		       st[k] / 1e6, r[k].width * 1e3,
		       r[k].emb[0].mean * 1e6, r[k].emb[0].count, r[k].emb[1].mean * 1e6,
		       r[k].emb[1].count, r[k].steps, r[k].inertial, r[k].stress_top / 1e6,
		       r[k].stress_mean / 1e6, r[k].stress_bottom / 1e6);
		assert_true(fabs(r[k].stress_mean / st[k] - 1) < 0.01);
		assert_true(fabs(r[k].stress_top / st[k] - 1) < 0.05);
		assert_true(fabs(r[k].stress_bottom / st[k] - 1) < 0.05);
		assert_true(r[k].inertial > 0 && r[k].inertial < 1e-3);
		assert_true(r[k].emb[0].count > 0 && r[k].emb[1].count > 0);
	}
	/* the width falls with the stress */
	assert_true(r[1].width < r[0].width && r[2].width < r[1].width);
	/* unloading: some elastic recovery, the plastic part kept */
	assert_true(r[3].width > r[2].width && r[3].width < r[0].width);
	for (int f = 0; f < 2; f++) {
		double s2 = r[2].emb[f].mean * (double)r[2].emb[f].count;
		double s3 = r[3].emb[f].mean * (double)r[3].emb[f].count;

		assert_true(r[1].emb[f].mean > r[0].emb[f].mean && r[2].emb[f].mean > r[1].emb[f].mean);
		assert_true(s3 >= s2 && s3 < 1.01 * s2);
	}
	dem_cell_free(c);
	/* density scaling is refused below 1 */
	s.density_scale = 0.5;
	assert_null(dem_cell_new(&s, err, sizeof(err)));
	assert_non_null(strstr(err, "density scale"));
}

/* Truncate by 100 bytes (flip 0) or flip one bit in the middle of (flip
 * 1) every closed pack in dir. */
static void
damage_closed(const char *dir, int flip)
{
	DIR *dp = opendir(dir);
	struct dirent *de;
	char path[4400];
	FILE *f;
	long len;

	assert_non_null(dp);
	while ((de = readdir(dp)))
		if (strncmp(de->d_name, "closed-", 7) == 0) {
			snprintf(path, sizeof(path), "%s/%s", dir, de->d_name);
			assert_non_null(f = fopen(path, "r+b"));
			fseek(f, 0, SEEK_END);
			len = ftell(f);
			if (flip) {
				fseek(f, len / 2, SEEK_SET);
				int ch = fgetc(f);

				fseek(f, len / 2, SEEK_SET);
				fputc(ch ^ 0x10, f);
			}
			fclose(f);
			if (!flip)
				assert_int_equal(truncate(path, len - 100), 0);
		}
	closedir(dp);
}

/* One run of the small RVE (5 d50, 2.4 mm, about 100 grains) closed at
 * 0.2 MPa, then a stage at 6 MPa; *closed_hit tells where its closed pack
 * came from. */
static void
closed_run(const char *dir, double e, struct dem_stage_result *r, int *closed_hit,
	   long *close_steps)
{
	struct dem_cell_spec s;
	char err[FR_ERRLEN];
	struct dem_cell *c;

	dem_cell_paper(&s);
	s.width = 2.4e-3;
	s.rve_diameters = 5;
	s.close_stress = 0.2e6;
	s.e = e;
	s.cache_dir = dir;
	if (!(c = dem_cell_new(&s, err, sizeof(err))))
		fail_msg("%s", err);
	assert_string_equal(c->cache_note, "");
	*closed_hit = c->closed_hit;
	*close_steps = c->close_steps;
	if (dem_cell_stage(c, 6e6, r, err, sizeof(err)) != 0)
		fail_msg("%s", err);
	r->seconds = r->cpu_seconds = 0.0;   /* the only fields that may differ */
	dem_cell_free(c);
}

static void
test_closed_pack_cache(void **state)
{
	char tmpl[] = "/tmp/test_dem_closed.XXXXXX";
	struct dem_stage_result a, b;
	int hit;
	long steps, steps1;

	(void)state;
	assert_non_null(mkdtemp(tmpl));
	closed_run(tmpl, 0.5, &a, &hit, &steps1);
	assert_int_equal(hit, 0);
	assert_true(steps1 > 0);
	assert_int_equal(count_files(tmpl, "closed-"), 1);
	assert_int_equal(count_files(tmpl, ".pack-"), 0);
	printf("# closed in %ld steps; 6 MPa: width %.5f mm, %ld steps\n", steps1,
	       a.width * 1e3, a.steps);
	/* the second run loads the closed pack: the same stage, bit for bit */
	closed_run(tmpl, 0.5, &b, &hit, &steps);
	assert_int_equal(hit, 1);
	assert_int_equal(steps, steps1);
	assert_memory_equal(&a, &b, sizeof(a));
	/* and so does a run that makes it without any cache */
	closed_run("", 0.5, &b, &hit, &steps);
	assert_int_equal(hit, 0);
	assert_memory_equal(&a, &b, sizeof(a));
	/* a changed key (the restitution moves the grains while closing) is
	 * another closed pack: rebuilt, a second file */
	closed_run(tmpl, 0.6, &b, &hit, &steps);
	assert_int_equal(hit, 0);
	assert_int_equal(count_files(tmpl, "closed-"), 2);
	/* truncated files (both) are rebuilt, not refused, and written over;
	 * the stage is the same bits as the first run's */
	damage_closed(tmpl, 0);
	closed_run(tmpl, 0.5, &b, &hit, &steps);
	assert_int_equal(hit, 0);
	assert_memory_equal(&a, &b, sizeof(a));
	closed_run(tmpl, 0.5, &b, &hit, &steps);
	assert_int_equal(hit, 1);      /* the rebuilt file is whole again */
	assert_memory_equal(&a, &b, sizeof(a));
	/* a damaged byte: rebuilt too */
	damage_closed(tmpl, 1);
	closed_run(tmpl, 0.5, &b, &hit, &steps);
	assert_int_equal(hit, 0);
	assert_memory_equal(&a, &b, sizeof(a));
	{
		char cmd[600];

		snprintf(cmd, sizeof(cmd), "rm -rf '%s'", tmpl);
		assert_int_equal(system(cmd), 0);
	}
}

/* The step (dem_cell.h, "The step").  A small RVE of the V5 scene's 50/70
 * grains (212-300 um, 5 d50 square, 2 mm) at 0.25 of the Rayleigh step,
 * pressed to 14.9 MPa: the grains' tangential springs stiffen with the
 * load until their spin modes pass the step's stability limit, and
 * before the step was bounded by the contacts' frequency the pack never
 * came to rest (the spin energy stayed at about 1 % of the elastic; the
 * platen did not settle in 400000 steps).  Now the stage shortens its
 * step, settles, and agrees with a run at 0.15 of the Rayleigh step. */
static void
v5_rve(double dt_fraction, struct dem_stage_result *r, double *dt_rayleigh)
{
	struct dem_cell_spec s;
	char err[FR_ERRLEN];
	struct dem_cell *c;

	dem_cell_paper(&s);
	s.sizes.d_min = 212e-6;
	s.sizes.d_max = 300e-6;
	s.width = 2e-3;
	s.rve_diameters = 5;
	s.close_stress = 0.2e6;
	s.seed = 20260415;
	s.cache_dir = "";
	if (!(c = dem_cell_new(&s, err, sizeof(err))))
		fail_msg("%s", err);
	/* the same closed pack (at dem_cell's 0.25) for both steps, so that
	 * the stages differ by their step alone */
	c->dt_rayleigh *= dt_fraction / 0.25;
	c->s.max_steps = 20000;        /* the stage's: six times what it takes */
	*dt_rayleigh = c->dt_rayleigh;
	if (dem_cell_stage(c, 14.9e6, r, err, sizeof(err)) != 0)
		fail_msg("at %.2f of the Rayleigh step: %s", dt_fraction, err);
	printf("# %zu grains at %.2f of the Rayleigh step: 14.9 MPa settled in %ld steps, "
	       "step %.3g s (%.3f of the longest), width %.5f mm\n", c->d->n, dt_fraction,
	       r->steps, r->dt, r->dt / c->dt_rayleigh, r->width * 1e3);
	dem_cell_free(c);
}

static void
test_step_bounded_by_contacts(void **state)
{
	struct dem_stage_result a, b;
	double ra, rb;

	(void)state;
	v5_rve(0.25, &a, &ra);
	assert_true(a.dt < 0.95 * ra);               /* the bound acted */
	v5_rve(0.15, &b, &rb);
	assert_true(b.dt == rb);                     /* and leaves a short step alone */
	assert_true(fabs(a.width / b.width - 1) < 5e-4);
}

/* A push along the flow (the fluid's, as cfd-dem sets it: a body force
 * along the periodic x) that the slabs' friction cannot hold is refused
 * at the stage's start, with both forces, instead of running until the
 * sliding pack's kinetic energy reads as "unstable" (the stress suite's
 * cfd-dem cases 0xbeeb8da1658eec67 and 0xe099ec6cd7363ca5 before the
 * fines stopped clogging); a push well within the hold settles. */
static void
test_push_beyond_friction(void **state)
{
	const double stress = 3e6;
	struct dem_cell_spec s;
	struct dem_stage_result r;
	char err[FR_ERRLEN];
	struct dem_cell *c;
	double mass = 0.0, hold;
	int rc;

	(void)state;
	dem_cell_paper(&s);
	s.width = 2.4e-3;
	s.rve_diameters = 5;
	s.cache_dir = "";
	if (!(c = dem_cell_new(&s, err, sizeof(err))))
		fail_msg("%s", err);
	/* the pack at rest first, as cfd-dem pushes a settled pack */
	if (dem_cell_stage(c, stress, &r, err, sizeof(err)) != 0)
		fail_msg("%s", err);
	for (size_t i = 0; i < c->d->n; i++)
		mass += c->d->m[i];
	/* both slabs carry the stress: mu (N_bottom + N_top), no gravity */
	hold = s.mu * 2.0 * stress * c->area;
	c->d->p.g[0] = 2.0 * hold / mass;
	rc = dem_cell_stage(c, stress, &r, err, sizeof(err));
	printf("# %zu grains, %.4g g, hold %.4g N: %s\n", c->d->n, mass * 1e3, hold, err);
	assert_int_equal(rc, FR_ERANGE);
	assert_non_null(strstr(err, "out of range: grains: a push of "));
	assert_non_null(strstr(err, "(2 times over)"));
	assert_int_equal(r.steps, 0);
	assert_int_equal(r.retries, 0);
	/* a tenth of the hold: the pack comes to rest at the stress */
	c->d->p.g[0] = 0.1 * hold / mass;
	rc = dem_cell_stage(c, stress, &r, err, sizeof(err));
	if (rc != 0)
		fail_msg("a tenth of the hold: %s", err);
	printf("# a tenth of the hold: settled in %ld steps, stress %.4g MPa\n", r.steps,
	       r.stress_mean / 1e6);
	assert_true(fabs(r.stress_mean / stress - 1) < 0.01);
	dem_cell_free(c);
}

/* A platen that hunts step by step: fine grains many across the gap at a
 * low target, where one move of the platen's top speed changes its force
 * by more than the servo's band, so its law flips the direction every
 * step and the stress alternates about the target while the platen stands
 * still.  The stage's samples, an even number of steps apart, saw one
 * phase only (a steady stress far from the target) and the stage ran out
 * of steps (dem stress case 0xb15f38f3bf901dcc).  It must settle within
 * its budget, at the target. */
static void
test_platen_hunting(void **state)
{
	const double stress = 0.02e6;
	struct dem_cell_spec s;
	struct dem_stage_result r;
	char err[FR_ERRLEN];
	struct dem_cell *c;
	int rc;

	(void)state;
	dem_cell_paper(&s);
	s.sizes.d_min = 100e-6;
	s.sizes.d_max = 120e-6;
	s.width = 1.3e-3;
	s.rve_diameters = 4;
	s.dt_fraction = 0.5;
	s.inertial_max = 9.5e-4;
	s.max_steps = 80000;
	s.cache_dir = "";
	if (!(c = dem_cell_new(&s, err, sizeof(err))))
		fail_msg("%s", err);
	rc = dem_cell_stage(c, stress, &r, err, sizeof(err));
	printf("# %zu grains, %.0f across: %ld steps, stress %.4g MPa (%s)\n", c->d->n,
	       s.width / 110e-6, r.steps, r.stress_mean / 1e6, rc == 0 ? "settled" : err);
	if (rc != 0)
		fail_msg("%s", err);
	assert_true(fabs(r.stress_mean / stress - 1) < 0.01);
	dem_cell_free(c);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_solid_fraction_and_overlaps),
		cmocka_unit_test(test_same_seed_same_bits),
		cmocka_unit_test(test_periodic_no_wall_effect),
		cmocka_unit_test(test_cache_hit_and_corrupt),
		cmocka_unit_test(test_domain_choice),
		cmocka_unit_test(test_stage_runner),
		cmocka_unit_test(test_closed_pack_cache),
		cmocka_unit_test(test_step_bounded_by_contacts),
		cmocka_unit_test(test_push_beyond_friction),
		cmocka_unit_test(test_platen_hunting),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
