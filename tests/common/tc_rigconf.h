/* tc_rigconf.h -- the rig limits the daemon's unit tests share: the values
 * of etc/fracrig.conf's [limits] in SI, set straight into a struct rigconf
 * (no file read), so a unit test of one module starts from the rig the
 * project ships.  Header only; include after rigconf.h. */
#ifndef FR_TC_RIGCONF_H
#define FR_TC_RIGCONF_H

#include <stdio.h>
#include <string.h>

static inline void
tc_rigconf_limits(struct rigconf *c, const char *path)
{
	memset(c, 0, sizeof *c);
	snprintf(c->path, sizeof c->path, "%s", path);
	c->max_stress = 35e6;           /* Pa */
	c->max_inlet_pressure = 3e6;    /* Pa */
	c->max_dp = 340e3;              /* Pa */
	c->max_temperature = 423.15;    /* K */
	c->max_flow = 400e-6 / 60;      /* m3/s */
	c->max_ramp = 5e6 / 60;         /* Pa/s */
	c->max_stirrer = 20;            /* rev/s */
	c->safe_pump_stop = 1;
}

#endif
