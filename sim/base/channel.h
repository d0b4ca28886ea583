/* channel.h -- the channel contract shared by the daemon, the drivers, the
 * virtual rig and the Modbus map (README "Layout", the channel contract).
 *
 * A channel is one named quantity of one instrument, always in SI.  Set-point
 * channels (kind CHAN_SP) are written by the sequencer and read back as the
 * instrument reports them; process values (CHAN_PV) are only read.  A frame
 * is one timestamped reading of every channel.  A value the instrument could
 * not deliver (dropout) is NaN in the frame; the status channel carries the
 * per-device fault/ready bits below (as a double holding an exact integer).
 *
 * The numeric order of enum chan is part of the database contract (the
 * `channel` table is seeded from it): append, never reorder. */
#ifndef FR_CHANNEL_H
#define FR_CHANNEL_H

#include <stdint.h>
#include "units.h"

enum chan {
	CH_STRESS_SP = 0, /* Pa      closure stress set point (jack) */
	CH_STRESS,        /* Pa      closure stress measured */
	CH_RAMP_SP,       /* Pa/s    jack ramp rate */
	CH_FLOW_SP,       /* m^3/s   pump rate set point */
	CH_FLOW,          /* m^3/s   pump rate delivered */
	CH_PUMP_VOL,      /* m^3     volume delivered since start */
	CH_BPR_SP,        /* Pa      back-pressure regulator set point */
	CH_P_IN,          /* Pa      inlet pressure (absolute) */
	CH_P_OUT,         /* Pa      outlet pressure (absolute) */
	CH_DP,            /* Pa      differential pressure across the ports */
	CH_TEMP_SP,       /* K       cell temperature set point */
	CH_TEMP,          /* K       cell temperature */
	CH_WIDTH_L,       /* m       left LVDT pack width */
	CH_WIDTH_R,       /* m       right LVDT pack width */
	CH_STIR_SP,       /* rev/s   stirrer set point */
	CH_STIR,          /* rev/s   stirrer speed */
	CH_FINES_SP,      /* kg/kg   fines mass fraction prepared in the container */
	CH_ROUTE_SP,      /* 0/1     0 clean-brine bypass, 1 through the container */
	CH_STATUS,        /* bits    STATUS_* below */
	CH_COUNT
};

enum chan_kind { CHAN_SP, CHAN_PV };

struct chan_info {
	const char    *name;  /* "stress_sp" ... exactly as in the README channel table */
	const char    *unit;  /* SI unit as stored: "Pa", "m3/s", "K", "bits" */
	enum chan_kind kind;
	enum units_dim dim;   /* for parsing/formatting; UNITS_NONE for route/status */
	const char    *doc;   /* one line, for reports and --help */
};

/* Status bits (CH_STATUS).  A set bit is a fault, except *_READY. */
enum {
	STATUS_JACK_FAULT     = 1u << 0,  /* leak or stuck */
	STATUS_PUMP_STALL     = 1u << 1,  /* pump stalled on its pressure limit */
	STATUS_BPR_FAULT      = 1u << 2,
	STATUS_OVEN_FAULT     = 1u << 3,
	STATUS_DP_OVERRANGE   = 1u << 4,  /* dp reading clamped at full scale */
	STATUS_PIN_OVERRANGE  = 1u << 5,
	STATUS_POUT_OVERRANGE = 1u << 6,
	STATUS_LVDT_FAULT     = 1u << 7,
	STATUS_STIR_FAULT     = 1u << 8,
	STATUS_SENSOR_FAULT   = 1u << 9,  /* a dropout, spike or frozen value was flagged */
	STATUS_COMMS_FAULT    = 1u << 10, /* set by a driver that lost a device */
	STATUS_READY          = 1u << 15, /* all devices report ready */
};
#define STATUS_FAULT_MASK 0x07ffu

struct frame {
	double t;            /* s, on the test's clock (0 at test start) */
	double v[CH_COUNT];  /* SI; NaN = no reading */
};

const struct chan_info *chan_info(enum chan c);   /* NULL if out of range */
int chan_by_name(const char *name);               /* enum value, or FR_ENOTFOUND */

#endif
