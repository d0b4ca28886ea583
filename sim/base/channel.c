/* channel.c -- the table behind channel.h. */
#include <string.h>
#include "channel.h"
#include "err.h"

static const struct chan_info table[CH_COUNT] = {
	[CH_STRESS_SP] = { "stress_sp", "Pa",    CHAN_SP, UNITS_PRESSURE,    "closure stress set point" },
	[CH_STRESS]    = { "stress",    "Pa",    CHAN_PV, UNITS_PRESSURE,    "closure stress measured" },
	[CH_RAMP_SP]   = { "ramp_sp",   "Pa/s",  CHAN_SP, UNITS_STRESS_RATE, "jack ramp rate" },
	[CH_FLOW_SP]   = { "flow_sp",   "m3/s",  CHAN_SP, UNITS_FLOW,        "pump rate set point" },
	[CH_FLOW]      = { "flow",      "m3/s",  CHAN_PV, UNITS_FLOW,        "pump rate delivered" },
	[CH_PUMP_VOL]  = { "pump_vol",  "m3",    CHAN_PV, UNITS_VOLUME,      "volume delivered since start" },
	[CH_BPR_SP]    = { "bpr_sp",    "Pa",    CHAN_SP, UNITS_PRESSURE,    "back-pressure regulator set point" },
	[CH_P_IN]      = { "p_in",      "Pa",    CHAN_PV, UNITS_PRESSURE,    "inlet pressure" },
	[CH_P_OUT]     = { "p_out",     "Pa",    CHAN_PV, UNITS_PRESSURE,    "outlet pressure" },
	[CH_DP]        = { "dp",        "Pa",    CHAN_PV, UNITS_PRESSURE,    "differential pressure across the ports" },
	[CH_TEMP_SP]   = { "temp_sp",   "K",     CHAN_SP, UNITS_TEMPERATURE, "cell temperature set point" },
	[CH_TEMP]      = { "temp",      "K",     CHAN_PV, UNITS_TEMPERATURE, "cell temperature" },
	[CH_WIDTH_L]   = { "width_l",   "m",     CHAN_PV, UNITS_LENGTH,      "left LVDT pack width" },
	[CH_WIDTH_R]   = { "width_r",   "m",     CHAN_PV, UNITS_LENGTH,      "right LVDT pack width" },
	[CH_STIR_SP]   = { "stir_sp",   "rev/s", CHAN_SP, UNITS_ROTATION,    "stirrer set point" },
	[CH_STIR]      = { "stir",      "rev/s", CHAN_PV, UNITS_ROTATION,    "stirrer speed" },
	[CH_FINES_SP]  = { "fines_sp",  "kg/kg", CHAN_SP, UNITS_FRACTION,    "fines mass fraction prepared in the container" },
	[CH_ROUTE_SP]  = { "route_sp",  "0/1",   CHAN_SP, UNITS_NONE,        "0 clean bypass, 1 through the fines container" },
	[CH_STATUS]    = { "status",    "bits",  CHAN_PV, UNITS_NONE,        "per-device fault/ready bits" },
};

const struct chan_info *
chan_info(enum chan c)
{
	if ((int)c < 0 || c >= CH_COUNT)
		return NULL;
	return &table[c];
}

int
chan_by_name(const char *name)
{
	if (name == NULL)
		return FR_ENOTFOUND;
	for (int i = 0; i < CH_COUNT; i++)
		if (strcmp(table[i].name, name) == 0)
			return i;
	return FR_ENOTFOUND;
}
