/* bench_rig_fines -- the cfd-dem tier on the rig's path: the first seconds
 * of a container's fines, for the parcel resolution's convergence.
 *
 *   build/tests/bench/bench_rig_fines SCENE PARCELS [SECONDS [FRACTION [DT]]]
 *
 * The scene (e.g. etc/scenes/cfd-dem.ini) is settled at 3 MPa with brine at
 * 200 mL/min for 1 s, then fed at the inlet the container's concentration
 * of FRACTION (default 0.10, the 10 wt% recipe) for SECONDS (default 6) in
 * steps of DT (default 1 s), as rig.c steps the tier; the rig's parcel mass
 * is [fines] parcels over the container's charge, at most PARCEL_PORE of a
 * cell's pores (tier_cfddem.c parcel_mass), so PARCELS above the bound's
 * count refines it.  Printed per step: time, dP (kPa), k/k_clean, the
 * retained share, the parcels injected and the CPU seconds so far.
 * Never run by `meson test`. */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "err.h"
#include "scene.h"
#include "tier.h"

int
main(int argc, char **argv)
{
	struct scene s;
	struct sim_tier *t = NULL;
	struct cell_load ld;
	struct cell_obs o;
	struct sim_tally tl;
	char err[FR_ERRLEN] = "";
	double secs = argc > 3 ? atof(argv[3]) : 6.0;
	double frac = argc > 4 ? atof(argv[4]) : 0.10;
	double dt = argc > 5 ? atof(argv[5]) : 1.0;
	clock_t c0 = clock();

	if (argc < 3 || !(secs > 0 && frac > 0 && frac < 1 && dt > 0)) {
		fprintf(stderr, "usage: bench_rig_fines SCENE PARCELS [SECONDS [FRACTION [DT]]]\n");
		return 2;
	}
	if (scene_load(&s, argv[1], err, sizeof err) < 0
	    || scene_set(&s, "fines", "parcels", argv[2], err, sizeof err) < 0
	    || scene_resolve_auto(&s, err, sizeof err) < 0
	    || scene_validate(&s, err, sizeof err) < 0
	    || sim_tier_new(&t, &sim_tier_cfd_dem, &s, err, sizeof err) < 0) {
		fprintf(stderr, "bench_rig_fines: %s\n", err);
		return 1;
	}
	if (getenv("REPORT") != NULL)
		sim_tier_cfddem_outputs(stderr, NULL, NULL, 0);
	ld = (struct cell_load){ 3e6, 101325, 200e-6 / 60, 299.15, 0 };
	if (sim_tier_step(t, &ld, 1.0) < 0)
		goto fail;
	sim_tier_observe(t, &o);
	printf("# t_s dp_kPa k/k_clean ret_share parcels cpu_s\n");
	printf("%5.2f %10.4g %10.4g %8.4g %8d %7.1f\n", 0.0, o.dp / 1e3, o.k_eff / o.k_clean,
	       0.0, 0, (double)(clock() - c0) / CLOCKS_PER_SEC);
	ld.c_in = scene_fines_conc(&s, frac);
	for (double tt = dt; tt <= secs + 1e-9; tt += dt) {
		if (sim_tier_step(t, &ld, dt) < 0)
			goto fail;
		sim_tier_observe(t, &o);
		sim_tier_tally(t, &tl);
		printf("%5.2f %10.4g %10.4g %8.4g %8llu %7.1f\n", tt, o.dp / 1e3,
		       o.k_eff / o.k_clean, o.m_in > 0 ? o.m_ret / o.m_in : 0.0,
		       (unsigned long long)tl.injected, (double)(clock() - c0) / CLOCKS_PER_SEC);
		fflush(stdout);
	}
	sim_tier_free(t);
	return 0;
fail:
	fprintf(stderr, "bench_rig_fines: %s\n", sim_tier_why(t));
	sim_tier_free(t);
	return 1;
}
