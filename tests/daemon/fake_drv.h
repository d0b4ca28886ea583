/* fake_drv.h -- a scripted driver backend for the daemon's unit tests (a
 * mock of drivers/: the rig is a few lines of arithmetic whose dp is known
 * exactly, so the sequencer and safety can be checked against it). */
#ifndef FAKE_DRV_H
#define FAKE_DRV_H

#include <math.h>
#include <stdio.h>
#include <string.h>
#include "driver.h"

struct fake {
	double sp[CH_COUNT];      /* last written set points */
	int    writes[CH_COUNT];  /* how many writes per channel */
	double t;
	double stress;
	double dp_per_flow;       /* Pa per m3/s at zero stress */
	double dp_drift;          /* Pa/s added to dp: an unstable stage */
	double dp_spike_at;       /* s, dp jumps to 1 MPa from then on (NaN: never) */
	double fail_read_at;      /* s, read_frame fails from then on (NaN: never) */
	double stress_offset;     /* Pa added to the measured stress (a load-cell zero) */
	double dp_offset;         /* Pa added to the measured dp (a transducer zero) */
	double temp_offset;       /* K added to the measured temperature (a cold oven) */
	double jack_max;          /* Pa, the jack cannot load beyond (0: no limit) */
	double pump_rate;         /* m3/s per s the flow moves to its set point
	                           * (0: an instant pump) */
	double flow;              /* m3/s, the flow of a pump with pump_rate > 0 */
	double plug_rate;         /* 1/s: with the fines route open, the pack's
	                           * resistance grows by (1 + plug_rate dt) a step... */
	double plug_max;          /* ...up to this factor (the charge is spent) */
	double plug;              /* the resistance factor now (1: clean) */
	int    strict;            /* refuse set points outside the instrument's range,
	                           * as the virtual rig and a Modbus device do */
};

static struct fake fake_state;

static int
fake_open(struct drv *d, const struct drv_config *cfg)
{
	(void)cfg;
	d->priv = &fake_state;
	d->virtual_time = 1;
	return 0;
}

static int
fake_write(struct drv *d, enum chan c, double v)
{
	struct fake *f = d->priv;

	/* The virtual rig's ranges (sim/physics/rig.c): no negative stress, flow, rate
	 * or speed; a route is 0 or 1. */
	if (f->strict && (!isfinite(v) || v < 0 || (c == CH_ROUTE_SP && v != 0 && v != 1))) {
		snprintf(d->err, sizeof d->err, "fake: channel '%s': %g is out of range",
			 chan_info(c)->name, v);
		return FR_ERANGE;
	}
	f->sp[c] = v;
	f->writes[c]++;
	return 0;
}

static double
fake_flow(const struct fake *f)
{
	return f->pump_rate > 0 ? f->flow : f->sp[CH_FLOW_SP];
}

static double
fake_dp(const struct fake *f)
{
	/* permeability falls with stress: dp grows by 1 % per MPa */
	return f->dp_per_flow * fake_flow(f) * (1 + f->stress / 100e6) * f->plug +
	       f->dp_drift * f->t;
}

static int
fake_read(struct drv *d, struct frame *out)
{
	struct fake *f = d->priv;

	if (!isnan(f->fail_read_at) && f->t >= f->fail_read_at) {
		snprintf(d->err, sizeof d->err, "fake: device 'jack' not answering");
		return FR_EDRIVER;
	}
	for (int i = 0; i < CH_COUNT; i++)
		out->v[i] = f->sp[i];
	out->t = f->t;
	out->v[CH_STRESS] = f->stress + f->stress_offset;
	out->v[CH_FLOW] = fake_flow(f);
	out->v[CH_TEMP] = f->sp[CH_TEMP_SP] + f->temp_offset;
	out->v[CH_DP] = fake_dp(f) + f->dp_offset;
	if (!isnan(f->dp_spike_at) && f->t >= f->dp_spike_at)
		out->v[CH_DP] = 1e6;
	out->v[CH_P_OUT] = f->sp[CH_BPR_SP];
	out->v[CH_P_IN] = out->v[CH_P_OUT] + out->v[CH_DP];
	out->v[CH_WIDTH_L] = out->v[CH_WIDTH_R] = 4e-3;
	out->v[CH_STIR] = f->sp[CH_STIR_SP];
	out->v[CH_PUMP_VOL] = 0;
	out->v[CH_STATUS] = STATUS_READY;
	return 0;
}

static int
fake_advance(struct drv *d, double dt)
{
	struct fake *f = d->priv;
	double rate = f->sp[CH_RAMP_SP] > 0 ? f->sp[CH_RAMP_SP] : 1e5;
	double to = f->sp[CH_STRESS_SP];

	f->t += dt;
	if (fabs(to - f->stress) <= rate * dt)
		f->stress = to;
	else
		f->stress += (to > f->stress ? 1 : -1) * rate * dt;
	if (f->jack_max > 0 && f->stress > f->jack_max)
		f->stress = f->jack_max;
	if (f->sp[CH_ROUTE_SP] == 1 && f->plug_rate > 0)
		f->plug = fmin(f->plug * (1 + f->plug_rate * dt), f->plug_max);
	if (fabs(f->sp[CH_FLOW_SP] - f->flow) <= f->pump_rate * dt)
		f->flow = f->sp[CH_FLOW_SP];
	else
		f->flow += (f->sp[CH_FLOW_SP] > f->flow ? 1 : -1) * f->pump_rate * dt;
	return 0;
}

static void fake_close(struct drv *d) { (void)d; }

static const struct drv_ops fake_ops = {
	.version = 1, .name = "fake", .open = fake_open, .write = fake_write,
	.read_frame = fake_read, .advance = fake_advance, .close = fake_close,
	.virtual_clock = 1,
};

static void
fake_reset(void)
{
	memset(&fake_state, 0, sizeof fake_state);
	fake_state.dp_per_flow = 5e3 / (200e-6 / 60);  /* 5 kPa at 200 mL/min */
	fake_state.dp_spike_at = NAN;
	fake_state.fail_read_at = NAN;
	fake_state.plug = 1;
}

static struct drv fake_drv;

static struct drv *
fake_new(void)
{
	memset(&fake_drv, 0, sizeof fake_drv);
	fake_drv.ops = &fake_ops;
	fake_open(&fake_drv, NULL);
	return &fake_drv;
}

#endif
