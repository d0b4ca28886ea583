/* serve.h -- `fracsim serve`: the virtual rig as Modbus TCP instruments.
 *
 *   fracsim serve [--listen 127.0.0.1:1502] [--scene SCENE] [--speed N]
 *                 [--faults FILE] [--seed N] [--registers etc/registers.ini]
 *
 * One TCP server (a gateway) holds one register mapping per device of the
 * map and answers by unit id; an unknown unit id gets exception 0x0B
 * (gateway target failed to respond).  Several clients are served at once
 * from one select() loop, libmodbus's own multi-client pattern.  The rig's
 * physics runs at N times the wall clock (default 1); the registers are
 * refreshed from the rig before every reply, and a write to a set point's
 * holding registers is decoded and applied to the rig before the reply
 * (a value the instrument refuses gets exception 0x03, illegal data
 * value).  --listen binds loopback unless told otherwise; port 0 picks a
 * free port.  Without --scene it runs SCENE_DEFAULT_PATH (scene.h), the
 * calibrated scene the rig config names, never the bare built-in
 * defaults.  On start it prints one line to stdout,
 *   "fracsim serve: listening on HOST:PORT (D devices, speed Nx, scene S[ (default)], seed N)",
 * and runs until SIGTERM or SIGINT, then exits 0.  Bad arguments or files:
 * one line on stderr naming them, exit 2. */
/* argv holds the arguments after the verb (argv[0] is the first option),
 * as fracsim's verb table passes them. */
#ifndef FR_SERVE_H
#define FR_SERVE_H

int serve_main(int argc, char **argv);

#endif
