"""Modbus interop, with peers no one here wrote, and the daemon under faults.

1. mbpoll reads `fracsim serve`'s registers; decoded here (Python's struct,
   not our codec) they equal the in-process rig's channels within the
   instruments' noise, and a set point written by mbpoll reaches the driver.
2. The driver (through tests/drivers/mbframe) reads a python3-pymodbus TCP
   server holding a known register image: every encoding, both tables.
3. The baseline recipe through `fracrig run` against `fracsim serve` over
   loopback at 1000x: its conductivities match the in-process run.
4. Fault injection: a short recipe runs to the end through a drop, a slow
   device, exceptions, a frozen register, a spike, a dropout, a pump stall
   and a jack leak, with fault and recovery events and no result window
   holding a bad sample; a drop past the watchdog and an overpressure give
   the safe state.
Everything is on 127.0.0.1 with ports the kernel picks; every process is
stopped by the test."""
import json
import os
import re
import shutil
import struct
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from common import SRC, check, db, finish, fracrig, read, tmpdir, write  # noqa: E402

FRACSIM = os.environ.get("FRACSIM", os.path.join(SRC, "build", "sim", "fracsim"))
MBFRAME = os.environ.get("MBFRAME", os.path.join(SRC, "build", "tests", "mbframe"))
SPEED = 1000
# The fault runs go slower so that a sanitizer build of the daemon keeps up
# with the served physics (their schedules are in the served rig's time).
FAULT_SPEED = 500
work = tmpdir()
procs = []

# ---- the map, read independently of sim/modbus/regmap.c ----
TO_SI = {  # engineering unit -> (a, b): SI = a * eng + b
    "MPa": (1e6, 0), "kPa": (1e3, 0), "Pa": (1, 0), "MPa/min": (1e6 / 60, 0),
    "mL/min": (1e-6 / 60, 0), "mL": (1e-6, 0), "C": (1, 273.15), "rpm": (1 / 60, 0),
    "ppm": (1e-6, 0), "mm": (1e-3, 0), "0/1": (1, 0), "bits": (1, 0),
}


def parse_map(text):
    devs, chans, sec = {}, {}, None
    for line in text.splitlines():
        line = line.strip()
        if not line or line[0] in "#;":
            continue
        if line.startswith("["):
            sec = line[1:-1]
            if sec.startswith("device "):
                devs[sec[7:]] = {}
            continue
        k, v = [x.strip() for x in line.split("=", 1)]
        if sec.startswith("device "):
            devs[sec[7:]][k] = v
        else:
            t = v.split()
            opt = dict(o.split("=") for o in t[5:] if "=" in o)
            chans[k] = dict(dev=t[0], table=t[1], addr=int(t[2]), enc=t[3], unit=t[4],
                            scale=float(opt.get("scale", 1)), offset=float(opt.get("offset", 0)))
    return devs, chans


def width(enc):
    return 1 if enc in ("u16", "i16") else 2


ORDER = {"float32_abcd": (0, 1, 2, 3), "float32_dcba": (3, 2, 1, 0),
         "float32_badc": (1, 0, 3, 2), "float32_cdab": (2, 3, 0, 1)}


def encode(c, si):
    """SI -> registers, with Python's struct (big-endian bytes A B C D)."""
    a, b = TO_SI[c["unit"]]
    raw = ((si - b) / a - c["offset"]) / c["scale"]
    if c["enc"] in ORDER:
        abcd = struct.pack(">f", raw)
        o = ORDER[c["enc"]]
        wire = bytes(abcd[o[i]] for i in range(4))  # wire byte i is abcd[o[i]]
        return list(struct.unpack(">HH", wire))
    r = int(round(raw))
    if c["enc"] == "u16":
        return [r & 0xFFFF]
    if c["enc"] == "i16":
        return [struct.unpack(">H", struct.pack(">h", r))[0]]
    return list(struct.unpack(">HH", struct.pack(">i", r)))


def decode(c, regs):
    a, b = TO_SI[c["unit"]]
    if c["enc"] in ORDER:
        wire = struct.pack(">HH", *regs)
        o = ORDER[c["enc"]]
        abcd = bytes(wire[o.index(i)] for i in range(4))
        raw = struct.unpack(">f", abcd)[0]
    elif c["enc"] == "u16":
        raw = regs[0]
    elif c["enc"] == "i16":
        raw = struct.unpack(">h", struct.pack(">H", regs[0]))[0]
    else:
        raw = struct.unpack(">i", struct.pack(">HH", *regs))[0]
    return a * (raw * c["scale"] + c["offset"]) + b


def serve(*args):
    p = subprocess.Popen([FRACSIM, "serve", "--listen", "127.0.0.1:0", *args], cwd=SRC,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    procs.append(p)
    line = p.stdout.readline()
    p.first_line = line
    m = re.search(r"listening on 127\.0\.0\.1:(\d+)", line)
    check(m is not None, "fracsim serve prints where it listens (got %r)" % line)
    return p, int(m.group(1)) if m else 0


def stop(p):
    p.terminate()
    try:
        out, err = p.communicate(timeout=10)
    except subprocess.TimeoutExpired:
        p.kill()
        out, err = p.communicate()
    return p.returncode, out, err


def map_on(port, name):
    return write(os.path.join(work, name), read("etc/registers.ini").replace("127.0.0.1:1502",
                                                                              "127.0.0.1:%d" % port))


def config(regs, name, speed=SPEED, **over):
    text = read("etc/fracrig-modbus.conf")
    text = text.replace("registers = etc/registers.ini", "registers = " + regs)
    text = text.replace("scaled:100", "scaled:%d" % speed)
    # At 1000x a wall-clock backoff of 50 ms is 50 test seconds: shorten it.
    text = text.replace("backoff_min = 0.05 s", "backoff_min = 0.005 s")
    text = text.replace("backoff_max = 2 s", "backoff_max = 0.02 s")
    for k, v in over.items():
        text = re.sub(r"^%s = .*$" % k, "%s = %s" % (k, v), text, flags=re.M)
    # fracrig run on a real (here Modbus) rig takes the rig's lock: keep it
    # out of the source tree.
    text += "\n[daemon]\nlock = %s\n" % os.path.join(work, name + ".lock")
    return write(os.path.join(work, name), text)


def frame(*args):
    p = subprocess.run([MBFRAME, *args], cwd=SRC, capture_output=True, text=True, timeout=30)
    check(p.returncode == 0, "mbframe %s exits 0 (%s)" % (args[0], p.stderr.strip()))
    out = {}
    for line in p.stdout.splitlines():
        k, v = line.split(" ", 1)
        out[k] = v if k == "note" else float(v)
    return out


devs, chans = parse_map(read("etc/registers.ini"))
check(len(chans) == 19 and len(devs) == 6, "etc/registers.ini maps 19 channels on 6 devices")

# ---- 1. mbpoll against fracsim serve ----
if shutil.which("mbpoll") is None:
    check(False, "mbpoll is installed (.ci/install-deps)")
else:
    sim0 = frame("sim", "etc/scenes/paper.ini", "1")
    srv, port = serve("--scene", "etc/scenes/paper.ini", "--speed", "1", "--seed", "1")
    got = {}
    for dname, d in devs.items():
        for table, t in (("holding", "4:hex"), ("input", "3:hex")):
            cs = {k: c for k, c in chans.items() if c["dev"] == dname and c["table"] == table}
            if not cs:
                continue
            lo = min(c["addr"] for c in cs.values())
            hi = max(c["addr"] + width(c["enc"]) for c in cs.values())
            p = subprocess.run(["mbpoll", "-m", "tcp", "-p", str(port), "-a", d["unit"], "-t", t,
                                "-0", "-r", str(lo), "-c", str(hi - lo), "-1", "127.0.0.1"],
                               capture_output=True, text=True, timeout=10)
            regs = {int(a): int(v, 16) for a, v in re.findall(r"^\[(\d+)\]:\s+0x([0-9A-Fa-f]+)",
                                                                p.stdout, re.M)}
            check(p.returncode == 0 and len(regs) == hi - lo,
                  "mbpoll reads %s %s %d..%d (%s)" % (dname, table, lo, hi - 1, p.stderr.strip()))
            for k, c in cs.items():
                if all(c["addr"] + i in regs for i in range(width(c["enc"]))):
                    got[k] = decode(c, [regs[c["addr"] + i] for i in range(width(c["enc"]))])
    # mbpoll's own float decoding, for the orders it knows (ABCD: -B)
    p = subprocess.run(["mbpoll", "-m", "tcp", "-p", str(port), "-a", devs["daq"]["unit"], "-t",
                        "3:float", "-B", "-0", "-r", str(chans["width_l"]["addr"]), "-c", "1", "-1",
                        "127.0.0.1"], capture_output=True, text=True, timeout=10)
    m = re.search(r"^\[\d+\]:\s+(\S+)", p.stdout, re.M)
    check(m is not None and abs(float(m.group(1)) * 1e-3 - sim0["width_l"]) < 3e-6,
          "mbpoll's own ABCD float of width_l is the in-process width (%s)" % (m and m.group(1)))
    # Noise of each instrument (rig.c's datasheet), a few sd.
    tol = {"stress": 30e3, "p_in": 2e3, "p_out": 2e3, "dp": 100, "temp": 0.2, "width_l": 3e-6,
           "width_r": 3e-6, "stir": 0.1, "flow": 1e-9}
    for k in chans:
        want = sim0[k]
        t = tol.get(k, 1e-6 * max(1.0, abs(want)))
        check(k in got and abs(got[k] - want) <= t,
              "mbpoll %s = %r equals the in-process %r (within %g)" % (k, got.get(k), want, t))
    # A set point written by mbpoll (float ABCD, -B) reaches the driver.
    regs_path = map_on(port, "mbpoll-registers.ini")
    p = subprocess.run(["mbpoll", "-m", "tcp", "-p", str(port), "-a", devs["jack"]["unit"], "-t",
                        "4:float", "-B", "-0", "-r", str(chans["stress_sp"]["addr"]), "-1",
                        "127.0.0.1", "5.5"], capture_output=True, text=True, timeout=10)
    check(p.returncode == 0, "mbpoll writes stress_sp (%s)" % p.stderr.strip())
    f = frame("modbus", regs_path)
    check(f.get("stress_sp") == 5.5e6, "the driver reads mbpoll's stress_sp 5.5 MPa (%r)" % f.get("stress_sp"))
    # and one written by the driver reaches mbpoll
    f = frame("modbus", regs_path, "flow_sp=%r" % (150e-6 / 60))
    p = subprocess.run(["mbpoll", "-m", "tcp", "-p", str(port), "-a", devs["pump"]["unit"], "-t",
                        "4:float", "-0", "-r", str(chans["flow_sp"]["addr"]), "-c", "1", "-1",
                        "127.0.0.1"], capture_output=True, text=True, timeout=10)
    m = re.search(r"^\[\d+\]:\s+(\S+)", p.stdout, re.M)   # CDAB: mbpoll's default word order
    check(m is not None and abs(float(m.group(1)) - 150.0) < 1e-4,
          "mbpoll reads the driver's flow_sp 150 mL/min (%s)" % (m and m.group(1)))
    rc, out, err = stop(srv)
    check(rc == 0 and "stopped after" in out, "fracsim serve stops cleanly on SIGTERM (rc %s)" % rc)

# ---- 2. the driver against python3-pymodbus ----
PYMB = None
for exe in (sys.executable, "/usr/bin/python3"):
    if os.path.exists(exe) and subprocess.run([exe, "-c", "import pymodbus.server"],
                                              capture_output=True).returncode == 0:
        PYMB = exe
        break
SERVER = r"""
import json, sys, logging
logging.disable(logging.CRITICAL)
from pymodbus.datastore import ModbusSequentialDataBlock, ModbusSlaveContext, ModbusServerContext
img = json.loads(sys.argv[1])
slaves = {}
for unit, t in img.items():
    hr = [0] * 200
    ir = [0] * 200
    for a, v in t["holding"].items(): hr[int(a)] = v
    for a, v in t["input"].items(): ir[int(a)] = v
    slaves[int(unit)] = ModbusSlaveContext(hr=ModbusSequentialDataBlock(0, hr),
                                           ir=ModbusSequentialDataBlock(0, ir), zero_mode=True)
import asyncio
from pymodbus.server.async_io import ModbusTcpServer


async def main():
    # Port 0: the kernel picks a free one; "ready PORT" once it listens.
    srv = ModbusTcpServer(ModbusServerContext(slaves=slaves, single=False),
                          address=("127.0.0.1", 0))
    run = asyncio.ensure_future(srv.serve_forever())
    await srv.serving
    print("ready %d" % srv.server.sockets[0].getsockname()[1], flush=True)
    await run
asyncio.run(main())
"""
# Every encoding, both tables, process values in holding registers too.
PMAP = """[device one]
address = 127.0.0.1:%(port)d
unit = 1
[device two]
address = 127.0.0.1:%(port)d
unit = 7
[channels]
stress_sp = one holding 0  float32_abcd MPa
ramp_sp   = one holding 2  float32_dcba MPa/min
flow_sp   = one holding 4  float32_badc mL/min
bpr_sp    = one holding 6  float32_cdab MPa
temp_sp   = one holding 8  i16 C scale=0.01
stir_sp   = one holding 9  u16 rpm scale=0.1
fines_sp  = one holding 10 u16 ppm scale=10
route_sp  = one holding 11 u16 0/1
stress    = one input   0  float32_dcba MPa
flow      = one input   2  float32_badc mL/min
pump_vol  = one input   4  i32 mL scale=0.001
p_in      = two holding 10 float32_cdab kPa
p_out     = two holding 12 float32_abcd kPa
dp        = two input   0  float32_cdab Pa
temp      = two input   2  i16 C scale=0.01 offset=-40
width_l   = two input   3  float32_abcd mm
width_r   = two holding 20 float32_dcba mm
stir      = two input   5  u16 rpm scale=0.1
status    = two input   6  u16 bits
"""
KNOWN = {"stress_sp": 27e6, "ramp_sp": 0.7e6 / 60, "flow_sp": 200e-6 / 60, "bpr_sp": 0.69e6,
         "temp_sp": 353.15, "stir_sp": 5.0, "fines_sp": 0.1, "route_sp": 1, "stress": 26.98e6,
         "flow": 199.97e-6 / 60, "pump_vol": 0.012345, "p_in": 791.2e3, "p_out": 689.4e3,
         "dp": 2815.0, "temp": 243.15, "width_l": 3.817e-3, "width_r": 3.812e-3, "stir": 4.95,
         "status": 0x8000}
if PYMB is None:
    check(False, "python3-pymodbus is installed (.ci/install-deps)")
else:
    pdevs, pch = parse_map(PMAP % {"port": 0})
    img = {}
    for k, c in pch.items():
        unit = pdevs[c["dev"]]["unit"]
        t = img.setdefault(unit, {"holding": {}, "input": {}})[c["table"]]
        for i, w in enumerate(encode(c, KNOWN[k])):
            t[str(c["addr"] + i)] = w
    # The codec here must agree with the bit pattern before it judges ours.
    for enc, want in (("float32_abcd", [0x47F1, 0x2000]), ("float32_dcba", [0x0020, 0xF147]),
                      ("float32_badc", [0xF147, 0x0020]), ("float32_cdab", [0x2000, 0x47F1])):
        c = dict(enc=enc, unit="Pa", scale=1.0, offset=0.0)
        check(encode(c, 123456.0) == want, "reference codec: 123456.0 as %s is %s" % (enc, want))
    pm = subprocess.Popen([PYMB, "-c", SERVER, json.dumps(img)], stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, text=True)
    procs.append(pm)
    line = pm.stdout.readline()
    m = re.match(r"ready (\d+)$", line.strip())
    check(m is not None, "the pymodbus server listens (got %r)" % line)
    pport = int(m.group(1)) if m else 0
    text = PMAP % {"port": pport}
    ppath = write(os.path.join(work, "pymodbus-registers.ini"), text)
    f = frame("modbus", ppath)
    for k, want in KNOWN.items():
        c = pch[k]
        t = abs(want) * 1.2e-7 if c["enc"] in ORDER else abs(TO_SI[c["unit"]][0] * c["scale"]) / 2 + 1e-12
        check(k in f and abs(f[k] - want) <= t,
              "pymodbus: %s (%s %s %d) = %r, expected %r" % (k, c["enc"], c["table"], c["addr"],
                                                             f.get(k), want))
    # A write goes out in the map's encoding and comes back the same.
    f = frame("modbus", ppath, "bpr_sp=1500000", "temp_sp=310.15")
    check(f.get("bpr_sp") == 1.5e6 and abs(f.get("temp_sp", 0) - 310.15) < 1e-9,
          "pymodbus: written bpr_sp and temp_sp read back (%r, %r)" % (f.get("bpr_sp"), f.get("temp_sp")))
    stop(pm)

# ---- 3. the baseline over Modbus vs in-process ----
p = fracrig("run", "etc/recipes/baseline-3-27.ini", "--db", os.path.join(work, "sim.db"),
            "--reports", os.path.join(work, "sim-reports"))
check(p.returncode == 0, "in-process baseline exits 0 (%s)" % p.stderr.strip())
# No --scene: by default fracsim serve runs the calibrated scene the rig
# config names, so the two runs agree without being told (issue 9: with the
# bare built-in defaults they were 50 % apart, and nothing said why).
srv, port = serve("--speed", str(SPEED), "--seed", "1")
check("scene etc/scenes/paper.ini (default)" in srv.first_line,
      "fracsim serve says which scene it runs, and that it is the default (%r)" % srv.first_line)
check("scene = etc/scenes/paper.ini" in read("etc/fracrig.conf"),
      "the default is the scene the shipped rig config names")
regs = map_on(port, "registers.ini")
conf = config(regs, "modbus.conf")
mdb = os.path.join(work, "mb.db")
t0 = time.time()
p = fracrig("run", "etc/recipes/baseline-3-27.ini", "--config", conf, "--db", mdb,
            "--reports", os.path.join(work, "mb-reports"), timeout=240)
wall = time.time() - t0
check(p.returncode == 0, "baseline over Modbus exits 0 (%s)" % p.stderr.strip())
rc, out, err = stop(srv)
check(rc == 0, "fracsim serve stops cleanly (rc %s: %s)" % (rc, err.strip()))
print("baseline over Modbus TCP at %dx: %.1f s wall; %s" % (SPEED, wall, out.strip().splitlines()[-1]))


def results(path):
    with db(path) as con:
        return [dict(r) for r in con.execute(
            "SELECT stage_idx, conductivity_m3, uncertainty_pct, dp_sd_Pa, dp_Pa, n "
            "FROM result ORDER BY stage_idx")]


rs, rm = results(os.path.join(work, "sim.db")), results(mdb)
check(len(rs) == 5 and len(rm) == 5, "both runs reduce five stages (%d, %d)" % (len(rs), len(rm)))
for a, b in zip(rs, rm):
    # The window's own scatter: the standard error of dp's mean, both runs.
    sem = (a["dp_sd_Pa"] ** 2 / a["n"] + b["dp_sd_Pa"] ** 2 / b["n"]) ** 0.5 / a["dp_Pa"]
    rel = abs(b["conductivity_m3"] / a["conductivity_m3"] - 1)
    check(rel < max(4 * sem, 0.003),
          "stage %d: kw over Modbus within the noise of in-process (%.4f %% vs bound %.4f %%)"
          % (a["stage_idx"] + 1, 100 * rel, 100 * max(4 * sem, 0.003)))

# ---- 4. faults ----
short = read("etc/recipes/baseline-3-27.ini")
for a, b in (("stress = 3 MPa to 27 MPa step 6 MPa", "stress = 3 MPa to 9 MPa step 6 MPa"),
             ("hold = 1 h", "hold = 20 min"), ("window = 10 min", "window = 5 min"),
             ("measure = 10 min", "measure = 5 min"), ("timeout = 2 h", "timeout = 1 h")):
    check(a in short, "the baseline recipe still says '%s'" % a)
    short = short.replace(a, b)
short = write(os.path.join(work, "short.ini"), short)
# Stage 1 is at stress from about 940 s, measured over [1840, 2140] s at
# the earliest; stage 2 from about 2520 s to at least 3720 s (each window
# restart moves the ends later).  Each fault lands where it shows.  Each
# starts and ends on counts of the reads it concerns (faults.h), not on
# the served rig's clock: a window of served time lasts under 0.2 s of
# wall time, a client that a loaded machine starves through it never
# sees it, and a client that lags the served clock sees it at another
# point of its own test.  The driver reads each block once a tick: the
# daq's inputs in one block, the pump's and the jack's holding and input
# registers in two each, so `after` is the client's test time in seconds
# for the daq's faults and twice it for the pump's and the jack's.  Every
# count keeps the bad data under the 60 s watchdog: a drop refuses 3
# reconnections of each of the 6 devices; the freeze is bad only after
# its 20 s stale_time (45 reads of dp); the spike lasts 3 ticks (under 5
# it is a spike, not a step); the stall and the leak last 30 ticks.
TRANSIENT = """
[fault drop]
kind = drop
device = daq
after = 500
reads = 18
[fault slow daq]
kind = delay
device = daq
delay = 0.3 s
after = 1300
reads = 1
[fault daq exception]
kind = exception
device = daq
code = 4
after = 2000
reads = 30
[fault frozen dp]
kind = freeze
channel = dp
after = 2800
reads = 45
[fault dp spike]
kind = spike
channel = dp
value = 50 kPa
after = 3000
reads = 3
[fault lvdt dropout]
kind = dropout
channel = width_l
after = 3150
reads = 30
[fault pump stall]
kind = pump_stall
device = pump
after = 6600
reads = 60
[fault jack leak]
kind = jack_leak
device = jack
value = 0.5 MPa/min
after = 6900
reads = 60
"""


# The timeouts below only bound a hung run: a loaded machine runs a scaled
# test slower than its scale (clock.h), never faster.
def fault_run(name, faults, speed=FAULT_SPEED, **over):
    fpath = write(os.path.join(work, name + "-faults.ini"), faults)
    srv_, port_ = serve("--scene", "etc/scenes/paper.ini", "--speed", str(speed), "--faults", fpath)
    regs_ = map_on(port_, name + "-registers.ini")
    conf_ = config(regs_, name + ".conf", speed=speed, **over)
    dbp = os.path.join(work, name + ".db")
    p_ = fracrig("run", short, "--config", conf_, "--db", dbp, "--reports",
                 os.path.join(work, name + "-reports"), timeout=300)
    stop(srv_)
    with db(dbp) as con:
        ev = [dict(r) for r in con.execute("SELECT t_s, level, kind, msg FROM event ORDER BY id")]
    return p_, dbp, ev


p, fdb, ev = fault_run("transient", TRANSIENT)
check(p.returncode == 0, "the short recipe completes through transient faults (%s)" % p.stderr.strip())
text = "\n".join("%s %s %s" % (e["level"], e["kind"], e["msg"]) for e in ev)
for what, pat in (("connection drop", r"Connection reset by peer: device down"),
                  ("reconnect", r"reconnected after"),
                  ("response delay beyond the timeout", r"Connection timed out"),
                  ("exception response", r"exception: Slave device or server failure"),
                  ("frozen register", r"dp stale: unchanged for more than stale_time"),
                  ("spike", r"dp spike"), ("sensor dropout", r"no width_l reading"),
                  ("pump stall", r"bad data.*pump stall"), ("jack leak", r"bad data.*jack fault"),
                  ("recovery", r"info recovery recovered after"),
                  ("window restart", r"window restarts after it")):
    check(re.search(pat, text) is not None, "fault run: an event shows the %s" % what)
with db(fdb) as con:
    res = [dict(r) for r in con.execute("SELECT stage_idx, window_start_s, window_end_s, flags FROM result")]
    tick = con.execute("SELECT tick_s FROM test").fetchone()[0]
    check(len(res) == 2, "fault run: both stages reduced (%d)" % len(res))
    for r in res:
        bad = con.execute(
            "SELECT count(*) FROM sample s WHERE s.test_id = 1 AND s.tick * ? BETWEEN ? AND ? AND "
            "((s.chan IN (4, 9, 11, 12, 13) AND s.value IS NULL) OR "
            " (s.chan = 18 AND (CAST(s.value AS INTEGER) & 2047) != 0))",
            (tick, r["window_start_s"], r["window_end_s"])).fetchone()[0]
        check(bad == 0, "stage %d: its window %.0f..%.0f s holds no bad sample (%d)"
              % (r["stage_idx"] + 1, r["window_start_s"], r["window_end_s"], bad))
        check(r["flags"] & 4 == 0, "stage %d: result not flagged RESULT_BAD_DATA (%d)"
              % (r["stage_idx"] + 1, r["flags"]))

# The drop is in the served rig's time; the watchdog counts the client's
# ticks, which a starved client runs slower than the served clock (never
# faster: clock.h).  One hour served (7 s of wall time at 500x) outlasts
# 61 client ticks on any machine that runs the test at all.
p, fdb, ev = fault_run("lost", "[fault long drop]\nkind = drop\nat = 300 s\nduration = 1 h\n")
check(p.returncode != 0 and "watchdog" in p.stderr,
      "a drop past the watchdog ends the test (rc %d: %s)" % (p.returncode, p.stderr.strip()))
kinds = [(e["level"], e["kind"]) for e in ev]
check(("alarm", "watchdog") in kinds, "lost comms: a watchdog alarm event")
check(any(e["kind"] == "safety" for e in ev), "lost comms: a safe-state event")
check(any("comms lost, the set points go out when the instruments reconnect" in e["msg"] for e in ev),
      "lost comms: the safe-state event says the set points wait for the reconnect")
wd = [e for e in ev if e["kind"] == "watchdog"]
# The bad period the watchdog ended opened with the last "bad data:" event
# before it (a timeout earlier in the run, on a loaded machine, opens and
# closes a bad period of its own).  Both are tick times, so the watchdog
# is exactly the first tick past its 60 s: 61 s with the recipe's 1 s tick.
down = [e for e in ev if e["kind"] == "fault" and e["msg"].startswith("bad data:")
        and wd and e["t_s"] <= wd[0]["t_s"]]
check(wd and down and 60 < wd[0]["t_s"] - down[-1]["t_s"] <= 61,
      "the watchdog trips at the first tick past 60 s (the config's) after comms were lost (%s)"
      % ([wd[0]["t_s"] - down[-1]["t_s"]] if wd and down else None))

# Counted, so a starved client reads it: the first reading over max_dp
# ends the test, however long it would last.
p, fdb, ev = fault_run("over", "[fault overpressure]\nkind = spike\nchannel = dp\nvalue = 400 kPa\n"
                       "after = 1500\nreads = 100\n")
check(p.returncode != 0 and "exceeds max_dp" in p.stderr,
      "an overpressure ends the test (rc %d: %s)" % (p.returncode, p.stderr.strip()))
with db(fdb) as con:
    first = con.execute("SELECT min(tick) FROM sample WHERE chan = 9 AND value > 340e3").fetchone()[0]
alarm = [e for e in ev if e["level"] == "alarm" and e["kind"] == "safety"]
safe = [e for e in ev if e["kind"] == "safety" and e["level"] == "info"]
check(first is not None and alarm and alarm[0]["t_s"] == first * 1.0,
      "overpressure: the alarm is in the tick of the first reading over max_dp (%s, %s)"
      % (first, alarm and alarm[0]["t_s"]))
check(safe and safe[0]["t_s"] == alarm[0]["t_s"] and "rig in safe state" in safe[0]["msg"],
      "overpressure: rig in safe state within the same tick")

for pr in procs:
    if pr.poll() is None:
        pr.kill()
        pr.wait()
import common  # noqa: E402
if common._failures:
    print("kept for a look: " + work)
else:
    shutil.rmtree(work, ignore_errors=True)
finish()
