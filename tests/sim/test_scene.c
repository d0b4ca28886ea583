#define _GNU_SOURCE   /* memmem */
/* test_scene.c -- the calibration scene loads; defaults; bad scenes are
 * refused with one line naming the file, line, key and value. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <sys/stat.h>
#include <cmocka.h>
#include "scene.h"
#include "err.h"
#include "tc_assert.h"
#include "tc.h"

#define DARCY 9.869233e-13



static void
test_paper_ini(void **state)
{
	struct scene s;
	char path[600], err[FR_ERRLEN] = "";

	(void)state;
	tc_src("etc/scenes/paper.ini", path, sizeof path);
	if (scene_load(&s, path, err, sizeof(err)) != 0)
		fail_msg("%s", err);
	assert_string_equal(s.path, path);
	tc_rel(s.length, 0.10, 1e-15);
	tc_rel(s.width, 0.05, 1e-15);
	tc_rel(s.pack_width, 0.004, 1e-15);
	assert_string_equal(s.mesh, "20/40");
	tc_rel(s.d50, sqrt(425e-6 * 850e-6), 1e-12);
	tc_rel(s.k0, 850 * DARCY, 1e-12);
	tc_rel(s.alpha, -0.028e-6, 1e-12);
	tc_rel(s.emb_size_ref, s.d50, 1e-6);
	tc_rel(s.emb_b, log(2) / log(3), 1e-15);
	tc_rel(s.emb_time, 300, 1e-15);
	assert_int_equal(s.visc_auto, 1);
	tc_rel(s.salinity, 0.02, 1e-15);
	tc_rel(s.lambda, 10, 1e-15);
	tc_rel(s.beta, 0.093, 1e-15);
	tc_rel(s.throat_factor, 0.2, 1e-15);
	tc_rel(s.bridge_gain, 14, 1e-15);
	tc_rel(s.er_velocity, 0.021, 1e-15);
	tc_rel(s.er_mass, 0.135, 1e-15);
	tc_rel(s.adhesion, 2.5e-5, 1e-15);
	assert_int_equal(s.cake_auto, 1);
	tc_rel(s.container_volume, 100e-6, 1e-15);
	assert_int_equal(s.fidelity, FID_AUTO);
	assert_int_equal(s.cells, 50);
	tc_rel(s.cfl, 0.9, 1e-15);
	/* the lab's schedule, written out */
	assert_int_equal(s.sched.n, 5);
	for (int i = 0; i < 5; i++) {
		tc_rel(s.sched.st[i].stress, (3 + 6 * i) * 1e6, 1e-12);
		tc_rel(s.sched.st[i].hold, 3600, 1e-15);
		tc_rel(s.sched.st[i].flow, 200e-6 / 60, 1e-12);
		assert_true(s.sched.st[i].fines == 0);
		tc_rel(s.sched.st[i].temp, 299.15, 1e-12);
	}
}

static void
test_defaults(void **state)
{
	struct scene s;
	char err[FR_ERRLEN] = "";

	(void)state;
	scene_defaults(&s);
	assert_int_equal(scene_validate(&s, err, sizeof(err)), 0);
	assert_string_equal(s.path, "");
	tc_rel(s.k0, 400 * DARCY, 1e-12);   /* sim/PHYSICS.md §1.2 */
	tc_rel(s.beta, 182, 1e-15);          /* Table 1 at face value */
	tc_rel(s.porosity0, 0.36, 1e-15);
	tc_rel(s.loading, 5, 1e-15);
	tc_rel(s.modulus, 2000e6, 1e-15);
	tc_rel(s.emb_ref, 0.040e-3, 1e-15);
	tc_rel(s.emb_n, 2.0 / 3.0, 1e-15);
	tc_rel(s.d_f, 10e-6, 1e-15);
	tc_rel(s.sigma_max, 150, 1e-15);
	tc_rel(s.throat_factor, 0.155, 1e-15);
	assert_int_equal(s.visc_auto, 1);
	assert_int_equal(s.cake_auto, 1);
	assert_int_equal(s.cells, 50);
}

/* scene_set parses as the file does; a number clears "auto". */
static void
test_set(void **state)
{
	struct scene s;
	char err[FR_ERRLEN] = "";

	(void)state;
	scene_defaults(&s);
	assert_int_equal(scene_set(&s, "proppant", "modulus", "3000 MPa", err,
				   sizeof(err)), 0);
	tc_rel(s.modulus, 3000e6, 1e-15);
	assert_int_equal(scene_set(&s, "fluid", "viscosity", "10 cP", err,
				   sizeof(err)), 0);
	assert_int_equal(s.visc_auto, 0);
	tc_rel(s.viscosity, 0.010, 1e-15);
	assert_int_equal(scene_set(&s, "fluid", "viscosity", "auto", err,
				   sizeof(err)), 0);
	assert_int_equal(s.visc_auto, 1);
	assert_int_equal(scene_set(&s, "proppant", "mesh", "40/70", err,
				   sizeof(err)), 0);
	tc_rel(s.d50, sqrt(212e-6 * 425e-6), 1e-12);
	assert_int_equal(scene_set(&s, "numerics", "cells", "200", err,
				   sizeof(err)), 0);
	assert_int_equal(s.cells, 200);
	assert_int_equal(scene_set(&s, "numerics", "fidelity", "continuum", err,
				   sizeof(err)), 0);
	assert_string_equal(scene_fidelity_name(s.fidelity), "continuum");
	assert_int_equal(scene_validate(&s, err, sizeof(err)), 0);
	assert_true(scene_set(&s, "fines", "sise", "10 um", err, sizeof(err)) < 0);
	assert_non_null(strstr(err, "unknown key 'sise'"));
}

/* Write text to a fresh file, load it, check code and message parts. */
static void
bad_scene(const char *text, int code, const char *want1, const char *want2)
{
	struct scene s;
	char path[320], err[FR_ERRLEN] = "";
	int rc;

	assert_int_equal(tc_tmpfile(path, sizeof path, "scene", text), 0);
	rc = scene_load(&s, path, err, sizeof(err));
	unlink(path);
	if (rc != code)
		fail_msg("code %d (want %d): %s", rc, code, err);
	assert_non_null(strstr(err, path));
	if (strstr(err, want1) == NULL || (want2 && strstr(err, want2) == NULL))
		fail_msg("message '%s' lacks '%s' / '%s'", err, want1,
			 want2 ? want2 : "");
	assert_null(strchr(err, '\n'));
}

static void
test_bad_viscosity(void **state)
{
	(void)state;
	bad_scene("[fluid]\n; a typo of sign\nviscosity = -1 mPa.s\n", FR_ERANGE,
		  ":3: [fluid] viscosity = -1 mPa.s: must be > 0", NULL);
}

/* The hertz laws' keys: a bad value names file:line, the key and what was
 * expected; the law names are the two the reader knows. */
static void
test_bad_hertz_keys(void **state)
{
	(void)state;
	bad_scene("[embedment]\nlaw = hertz\n", FR_EINVAL, ":2:", "paper or hertz-plastic");
	bad_scene("[embedment]\nlaw = hertz-plastic\nforce_spread = 1.5\n", FR_ERANGE,
		  ":3: [embedment] force_spread = 1.5: must be in [0, 1)", NULL);
	bad_scene("[embedment]\nhardness = -3 MPa\n", FR_ERANGE,
		  ":2: [embedment] hardness = -3 MPa: must be > 0", NULL);
	bad_scene("[embedment]\nface_contacts = 0\n", FR_ERANGE,
		  ":2: [embedment] face_contacts = 0: must be > 0", NULL);
	bad_scene("[proppant]\npack_law = linear\n", FR_EINVAL, ":2:", "paper or hertz");
	bad_scene("[proppant]\npack_law = hertz\ncompaction_exponent = 2\n", FR_ERANGE,
		  ":3: [proppant] compaction_exponent = 2: must be in (0, 1.5]", NULL);
	/* soft grains on the hertz pack law: checked at the schedule's top */
	bad_scene("[proppant]\npack_law = hertz\ncompaction = 30\n", FR_ERANGE,
		  ":3: [proppant] compaction = 30:", "at 27 MPa");
}

static void
test_bad_porosity(void **state)
{
	(void)state;
	bad_scene("[proppant]\nporosity = 1\n", FR_ERANGE,
		  ":2: [proppant] porosity = 1: must be in (0, 1)", NULL);
	bad_scene("[proppant]\nporosity = 120 %\n", FR_ERANGE,
		  "[proppant] porosity = 1.2: must be in (0, 1)", NULL);
}

static void
test_bad_fines_size(void **state)
{
	(void)state;
	bad_scene("[proppant]\nmesh = 40/70\n[fines]\nsize = 300 um\n", FR_ERANGE,
		  ":4: [fines] size = 300 um: ", "a proppant smaller than the fines");
}

static void
test_bad_embedment(void **state)
{
	(void)state;
	bad_scene("[rock]\nembedment_ref = 2 mm\n", FR_ERANGE,
		  ":2: [rock] embedment_ref = 2 mm: ",
		  "an embedment larger than half the width");
}

static void
test_unknown_key(void **state)
{
	(void)state;
	bad_scene("[fluid]\nviscocity = 1 mPa.s\n", FR_ENOTFOUND,
		  ":2: [fluid] viscocity = '1 mPa.s': ", "unknown key 'viscocity'");
	bad_scene("[fluids]\nviscosity = 1 mPa.s\n", FR_ENOTFOUND,
		  ":2: [fluids] viscosity", "unknown section [fluids]");
}

/* [grains]: the dem tier's domain (auto, rve, cell) and the RVE's side;
 * the defaults, the values taken, and bad values refused with
 * file:line, the key, the value and what was expected. */
static void
test_grains(void **state)
{
	struct scene s;
	char path[320], err[FR_ERRLEN] = "";

	(void)state;
	scene_defaults(&s);
	assert_int_equal(s.grains_domain, SCENE_DOMAIN_AUTO);
	assert_true(s.grains_rve == 12);
	assert_string_equal(scene_domain_name(s.grains_domain), "auto");
	assert_int_equal(tc_tmpfile(path, sizeof path, "scene",
				    "[grains]\ndomain = cell\nrve = 7.5\n"), 0);
	assert_int_equal(scene_load(&s, path, err, sizeof(err)), 0);
	unlink(path);
	assert_int_equal(s.grains_domain, SCENE_DOMAIN_CELL);
	assert_string_equal(scene_domain_name(s.grains_domain), "cell");
	assert_true(s.grains_rve == 7.5);
	assert_int_equal(scene_set(&s, "grains", "domain", "rve", err, sizeof(err)), 0);
	assert_int_equal(s.grains_domain, SCENE_DOMAIN_RVE);
	assert_string_equal(scene_domain_name(7), "?");
	bad_scene("[grains]\ndomain = box\n", FR_EINVAL,
		  ":2: [grains] domain = 'box': expected auto, rve or cell", NULL);
	bad_scene("[grains]\n\nrve = 3\n", FR_ERANGE,
		  ":3: [grains] rve = 3: ", "expected a side of 4 to 1000 median grain diameters");
	bad_scene("[grains]\nrve = 2000\n", FR_ERANGE,
		  ":2: [grains] rve = 2000: ", "expected a side of 4 to 1000");
	bad_scene("[grains]\nrve = 8 mm\n", FR_EUNIT, ":2: [grains] rve = '8 mm': ", NULL);
	/* [grains] smooth: 0 (none, the default) or 0.5..20 d50; a cell below
	 * one grain only with it */
	assert_true(s.grains_smooth == 0);
	bad_scene("[grains]\nsmooth = 0.2\n", FR_ERANGE, ":2: [grains] smooth = 0.2: ",
		  "expected 0 (none) or a filter width of 0.5 to 20 median grain diameters");
	bad_scene("[grains]\ngrid = 0.9\n", FR_ERANGE, ":2: [grains] grid = 0.9: ",
		  "expected a cell side of 1 to 50 median grain diameters (0.5 with [grains] smooth)");
	bad_scene("[grains]\nsmooth = 2\ngrid = 0.4\n", FR_ERANGE, "[grains] grid = 0.4: ",
		  "expected a cell side of 0.5 to 50 median grain diameters (with [grains] smooth)");
	assert_int_equal(tc_tmpfile(path, sizeof path, "scene", "[grains]\nsmooth = 2\ngrid = 0.9\n"),
			 0);
	assert_int_equal(scene_load(&s, path, err, sizeof(err)), 0);
	unlink(path);
	assert_true(s.grains_smooth == 2 && s.grains_grid == 0.9);
	/* the key moved: the old [numerics] dem_box is an unknown key now */
	bad_scene("[numerics]\ndem_box = 8\n", FR_ENOTFOUND, ":2: [numerics] dem_box",
		  "unknown key 'dem_box'");
}

static void
test_unknown_unit(void **state)
{
	(void)state;
	bad_scene("[cell]\nlength = 10 furlongs\n", FR_EUNIT,
		  ":2: [cell] length = '10 furlongs': ", "unknown unit 'furlongs'");
	bad_scene("[cell]\nlength = 10 MPa\n", FR_EUNIT,
		  ":2: [cell] length = '10 MPa': ", "MPa");
}

static void
test_missing_file(void **state)
{
	struct scene s;
	char err[FR_ERRLEN] = "";

	(void)state;
	assert_int_equal(scene_load(&s, "/nonexistent/scene.ini", err,
				    sizeof(err)), FR_EIO);
	assert_non_null(strstr(err, "/nonexistent/scene.ini: cannot open: "));
}

/* Validation without a file names the key and value, without a path. */
static void
test_validate_messages(void **state)
{
	struct scene s;
	char err[FR_ERRLEN] = "";

	(void)state;
	scene_defaults(&s);
	s.cells = 3;
	assert_int_equal(scene_validate(&s, err, sizeof(err)), FR_ERANGE);
	assert_string_equal(err, "[numerics] cells = 3: must be a whole number "
			    "in 4..10000");
	scene_defaults(&s);
	s.alpha = 0.01e-6;
	assert_int_equal(scene_validate(&s, err, sizeof(err)), FR_ERANGE);
	assert_non_null(strstr(err, "[proppant] compressibility = 0.01 1/MPa: "));
	scene_defaults(&s);
	s.rho_s = 900;
	assert_int_equal(scene_validate(&s, err, sizeof(err)), FR_ERANGE);
	assert_non_null(strstr(err, "[fines] density = 900 kg/m3: must exceed"));
	scene_defaults(&s);
	s.pack_modulus = 60e6;  /* the pack would close at 70 MPa */
	assert_int_equal(scene_validate(&s, err, sizeof(err)), FR_ERANGE);
	assert_non_null(strstr(err, "[proppant] pack_modulus = 60 MPa: "));
}

/* Load text from a fresh file (no error expected) into s. */
static void
good_scene(struct scene *s, const char *text)
{
	char path[320], err[FR_ERRLEN] = "";
	int rc;

	assert_int_equal(tc_tmpfile(path, sizeof path, "scene", text), 0);
	rc = scene_load(s, path, err, sizeof(err));
	unlink(path);
	if (rc != 0)
		fail_msg("%s", err);
}

/* [schedule] over every stage, then [stage N] over one, in any order. */
static void
test_schedule(void **state)
{
	struct scene s;

	(void)state;
	good_scene(&s, "[stage 2]\nflow = 300 mL/min\nviscosity = 10 mPa.s\n"
		   "[schedule]\nstress = 5 MPa, 10 MPa, 15 MPa\nhold = 10 min\n"
		   "fines = 4 %\ninjection = 1 s\nviscosity = auto\n");
	assert_int_equal(s.sched.n, 3);
	tc_rel(s.sched.st[2].stress, 15e6, 1e-15);
	tc_rel(s.sched.st[0].hold, 600, 1e-15);
	tc_rel(s.sched.st[1].flow, 300e-6 / 60, 1e-12);
	tc_rel(s.sched.st[2].flow, 200e-6 / 60, 1e-12);
	assert_int_equal(s.sched.st[1].visc_mode, 2);
	tc_rel(s.sched.st[1].viscosity, 0.010, 1e-15);
	assert_int_equal(s.sched.st[0].visc_mode, 1);
	tc_rel(s.sched.st[0].fines, 0.04, 1e-15);
	good_scene(&s, "[schedule]\nstress = 0 MPa to 35 MPa step 5 MPa\n");
	assert_int_equal(s.sched.n, 8);
	tc_rel(s.sched.st[7].stress, 35e6, 1e-12);
	/* scene_set: all stages, one stage, the list */
	assert_int_equal(scene_set(&s, "schedule", "flow", "100 mL/min", NULL, 0), 0);
	tc_rel(s.sched.st[5].flow, 100e-6 / 60, 1e-12);
	assert_int_equal(scene_set(&s, "stage 3", "fines", "2 %", NULL, 0), 0);
	tc_rel(s.sched.st[2].fines, 0.02, 1e-15);
	assert_true(s.sched.st[3].fines == 0);
	assert_int_equal(scene_set(&s, "schedule", "stress", "27 MPa", NULL, 0), 0);
	assert_int_equal(s.sched.n, 1);
	/* concentration of a mass fraction: w / ((1-w)/rho_f + w/rho_s) */
	tc_rel(scene_fines_conc(&s, 0.04), 0.04 / (0.96 / 1010 + 0.04 / 2650), 1e-12);
}

/* A scene may start from another: paper.ini's values, then its own. */
static void
test_base(void **state)
{
	struct scene s, p;
	char path[600], err[FR_ERRLEN] = "";

	(void)state;
	tc_src("etc/scenes/v6-rate.ini", path, sizeof path);
	if (scene_load(&s, path, err, sizeof(err)) != 0)
		fail_msg("%s", err);
	tc_src("etc/scenes/paper.ini", path, sizeof path);
	assert_int_equal(scene_load(&p, path, err, sizeof(err)), 0);
	tc_rel(s.beta, p.beta, 1e-15);               /* from paper.ini */
	assert_string_equal(s.mesh, "50/70");           /* from v5-viscosity.ini */
	assert_int_equal(s.sched.n, 2);
	tc_rel(s.sched.st[1].injection, 1, 1e-15);
	assert_true(s.sched.st[0].flow == 0);
	tc_rel(s.sched.st[1].flow, 200e-6 / 60, 1e-12);
	tc_rel(s.sched.st[1].viscosity, 0.010, 1e-15);
}

static void
test_bad_schedule(void **state)
{
	(void)state;
	bad_scene("[schedule]\nstress = 3 MPa, 9 MPa\n[stage 3]\nflow = 1 mL/min\n",
		  FR_ERANGE, "[stage 3]: the schedule has 2 stages", NULL);
	bad_scene("[schedule]\nflow = -5 mL/min\n", FR_ERANGE,
		  "[stage 1] flow = -5 mL/min: ", "the pump");
	bad_scene("[schedule]\nfines = 4 %\n", FR_ERANGE,
		  "[stage 1] fines = 4 %: ", "injection time > 0");
	bad_scene("[schedule]\nviscosity = -1 mPa.s\n", FR_ERANGE,
		  "[stage 1] viscosity = -1 mPa.s: must be > 0", NULL);
	bad_scene("[schedule]\nhold = 1 min\ninjection = 2 min\n", FR_ERANGE,
		  "[stage 1] injection = 120 s: must be in [0, hold]", NULL);
	bad_scene("[schedule]\nstres = 3 MPa\n", FR_ENOTFOUND,
		  ":2: [schedule] stres = '3 MPa': ", "unknown key 'stres'");
	bad_scene("[schedule]\nstress = 3 MPa to 9 MPa\n", FR_EPARSE,
		  "[schedule] stress = '3 MPa to 9 MPa': ", "needs a step");
	bad_scene("[stage 0]\nflow = 1 mL/min\n", FR_ERANGE,
		  "[stage 0] flow", "1..32");
	bad_scene("[rock]\nerosion_mass = -1 kg/m2\n", FR_ERANGE,
		  ":2: [rock] erosion_mass = -1 kg/m2: must be >= 0", NULL);
	bad_scene("[fines]\nstrain_share = 0\n", FR_ERANGE,
		  ":2: [fines] strain_share = 0: must be in (0, 1]", NULL);
	bad_scene("[fines]\ndetach_drag = -3\n", FR_ERANGE,
		  ":2: [fines] detach_drag = -3: must be > 0", NULL);
	bad_scene("[scene]\nbase = nowhere.ini\n", FR_EIO,
		  "nowhere.ini: cannot open", NULL);
}

/* No input can hang the loader.  The base lookup read the file line by
 * line with no size limit and no check of what the file is: /dev/zero as
 * the scene, or as its base, looped for ever, and a FIFO blocked in open.
 * Both are refused at once now, and the INI reader's limits (file size,
 * line length) hold for the base lookup too.  alarm() is the timeout: a
 * hang kills the test instead of stalling the suite. */
static void
test_no_hang(void **state)
{
	struct scene s;
	char err[FR_ERRLEN] = "", dir[] = "/tmp/test_scene_XXXXXX", fifo[64], big[64];
	FILE *f;

	(void)state;
	alarm(20);
	assert_int_equal(scene_load(&s, "/dev/zero", err, sizeof(err)), FR_EIO);
	assert_non_null(strstr(err, "/dev/zero: not a regular file"));
	bad_scene("[scene]\nbase = /dev/zero\n", FR_EIO,
		  "[scene] base = /dev/zero: /dev/zero: not a regular file", NULL);

	assert_non_null(mkdtemp(dir));
	snprintf(fifo, sizeof fifo, "%s/fifo.ini", dir);
	assert_int_equal(mkfifo(fifo, 0600), 0);
	err[0] = '\0';
	assert_int_equal(scene_load(&s, fifo, err, sizeof(err)), FR_EIO);
	assert_non_null(strstr(err, "fifo.ini: not a regular file"));

	/* more than the INI reader's 1 MiB, with the base at its end */
	snprintf(big, sizeof big, "%s/big.ini", dir);
	f = fopen(big, "w");
	assert_non_null(f);
	fputs("[scene]\n", f);
	for (int i = 0; i < 20000; i++)
		fputs("; a comment line that pads the file past the reader's limit .\n", f);
	fputs("base = /dev/zero\n", f);
	assert_int_equal(fclose(f), 0);
	err[0] = '\0';
	assert_int_equal(scene_load(&s, big, err, sizeof(err)), FR_EIO);
	assert_non_null(strstr(err, "larger than"));
	unlink(big);
	unlink(fifo);
	rmdir(dir);

	/* a base line longer than the reader takes is refused, not split */
	{
		char text[1200];
		int n = snprintf(text, sizeof text, "[scene]\nbase = ");
		memset(text + n, 'x', 700);
		snprintf(text + n + 700, sizeof text - (size_t)n - 700, ".ini\n");
		bad_scene(text, FR_EPARSE, ":2:", NULL);
	}
	alarm(0);
}

/* A stored scene loads exactly as its files did: v6-rate.ini has a base
 * (v5) with a base (paper.ini) and [stage N] sections on both levels. */
static void
test_bundle(void **state)
{
	struct scene a, b;
	char err[FR_ERRLEN] = "", *bundle = NULL, *cut;
	const char *own;
	size_t n;

	(void)state;
	assert_int_equal(scene_load(&a, "etc/scenes/v6-rate.ini", err, sizeof err), 0);
	assert_int_equal(scene_bundle("etc/scenes/v6-rate.ini", &bundle, err, sizeof err), 0);
	assert_non_null(strstr(bundle, "; fracrig scene file: etc/scenes/v6-rate.ini ("));
	assert_non_null(strstr(bundle, "; fracrig scene file: etc/scenes/v5-viscosity.ini ("));
	assert_non_null(strstr(bundle, "; fracrig scene file: etc/scenes/paper.ini ("));
	memset(&b, 0x5a, sizeof b);
	assert_int_equal(scene_load_text(&b, "etc/scenes/v6-rate.ini", bundle, err, sizeof err), 0);
	assert_memory_equal(&a, &b, sizeof a);
	/* the scene's own part is its file, byte for byte */
	assert_int_equal(scene_bundle_own(bundle, &own, &n), 0);
	assert_non_null(memmem(own, n, "base = v5-viscosity.ini", 23));
	assert_null(memmem(own, n, "; fracrig scene", 15));   /* ends before the next part */
	/* a bundle without its base's part: FR_EIO naming the missing file */
	cut = strstr(bundle, "; fracrig scene file: etc/scenes/paper.ini (");
	*cut = '\0';
	assert_int_equal(scene_load_text(&b, "etc/scenes/v6-rate.ini", bundle, err, sizeof err),
			 FR_EIO);
	assert_non_null(strstr(err, "etc/scenes/paper.ini: not in the stored scene"));
	free(bundle);
	/* FNV-1a 64 of "a" (the published test vector) */
	assert_true(scene_hash64("a") == 0xaf63dc4c8601ec8cULL);
	assert_true(scene_hash64("") == 0xcbf29ce484222325ULL);
}

int
main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_paper_ini),
		cmocka_unit_test(test_bundle),
		cmocka_unit_test(test_defaults),
		cmocka_unit_test(test_set),
		cmocka_unit_test(test_bad_viscosity),
		cmocka_unit_test(test_bad_porosity),
		cmocka_unit_test(test_bad_hertz_keys),
		cmocka_unit_test(test_bad_fines_size),
		cmocka_unit_test(test_bad_embedment),
		cmocka_unit_test(test_unknown_key),
		cmocka_unit_test(test_unknown_unit),
		cmocka_unit_test(test_grains),
		cmocka_unit_test(test_missing_file),
		cmocka_unit_test(test_validate_messages),
		cmocka_unit_test(test_schedule),
		cmocka_unit_test(test_base),
		cmocka_unit_test(test_bad_schedule),
		cmocka_unit_test(test_no_hang),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
