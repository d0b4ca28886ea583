"""fracsim run --fidelity cfd-dem on a fines load that clogs the pack (a
5-grain RVE of the paper's cell at 3 MPa, 10 % fines for 30 s, then an
hour of brine): once the inlet's pore pressure passes the closure stress
the tier stops the stage's fines and says so, and the planner refuses the
stage as lifted (exit 1, the closure named).  Before, the tier stepped the
parcels held in the clogged inlet through the whole hour on a pack the
fluid had already lifted (minutes of CPU), to reach the same refusal.  The
pack cache goes to a private directory (XDG_CACHE_HOME).

Then `fracsim validate --fidelity cfd-dem` on a folder holding only a small
v1-fines.ini: its V1 row is the lifted run's bound (its kw over the
fines-free 27 MPa kw, below the target's 0.05), not "run refused", and
stderr says at which stage and why; the missing scenes are refused rows.

Last, [fines] pore_blocking: V5's scene at 1 mPa.s on a 5-grain RVE, off
(the default: the shut throats counted and reported, "not applied to the
flow"), on (their effective-medium factor on the cells' permeability
and the cake) and arch (the same with arches that fail under the drag):
the same fines, a larger loss with on and with arch (at 1 mPa.s the
arches hold); a value other than off, on or arch is refused naming the
key."""
import os
import re
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from common import SRC, check, finish, tmpdir, write  # noqa: E402

FRACSIM = os.environ.get("FRACSIM", os.path.join(SRC, "build", "sim", "fracsim"))
work = tmpdir()
env = dict(os.environ, XDG_CACHE_HOME=os.path.join(work, "cache"))

# (Since no cell holds more than 0.64 of its pores as fines, a full cell
# is a cake of them; the load lifts the slabs after 9.8 s of fines, dp
# 3.09 MPa, with Kozeny-Carman on the grains and fines' surface, which
# closes in on the cake's permeability continuously; 6.7 s and 3.51 MPa
# with the grains' surface alone and a full cell stepped to the cake's;
# over-filled to 114 % of its pores, 11.1 s.)
scene = write(os.path.join(work, "clog.ini"),
              "[scene]\nbase = %s\n[numerics]\nfidelity = cfd-dem\n[grains]\nrve = 5\n"
              "[fines]\nparcels = 1000\n"
              "[schedule]\nstress = 3 MPa\nhold = 1 h\nfines = 10 %%\ninjection = 30 s\n"
              % os.path.join(SRC, "etc", "scenes", "paper.ini"))

t0 = time.monotonic()
try:
    p = subprocess.run([FRACSIM, "run", scene], cwd=SRC, capture_output=True, text=True,
                       timeout=240, env=env)
except subprocess.TimeoutExpired:
    p = None
wall = time.monotonic() - t0
check(p is not None, "the clogging scene ends (%.0f s wall)" % wall)
if p is not None:
    m = re.search(r"cfd-dem stage 1: lifted after ([0-9.e+-]+) s of fines", p.stdout)
    check(m is not None and 0 < float(m.group(1)) < 30,
          "the stage report says when the fines stopped, within the injection (%s)"
          % (m.group(1) if m else p.stdout[-300:]))
    check(p.returncode == 1 and "above the closure stress 3 MPa" in p.stderr,
          "refused as lifted, the closure named (rc %d: %s)" % (p.returncode, p.stderr[-300:]))
    dp = re.search(r"dp = ([0-9.]+) MPa at stage 1", p.stderr)
    check(dp is not None and float(dp.group(1)) + 0.1013 > 3.0,
          "the refused dp is above the closure less the back pressure (%s)"
          % (dp.group(1) if dp else "-"))

vdir = os.path.join(work, "scenes")
os.mkdir(vdir)
write(os.path.join(vdir, "v1-fines.ini"),
      "[scene]\nbase = %s\n[grains]\nrve = 5\n[fines]\nparcels = 1000\n"
      % os.path.join(SRC, "etc", "scenes", "v1-fines.ini"))
try:
    p = subprocess.run([FRACSIM, "validate", "--fidelity", "cfd-dem", "--scenes", vdir],
                       cwd=SRC, capture_output=True, text=True, timeout=240, env=env)
except subprocess.TimeoutExpired:
    p = None
check(p is not None, "validate on the small V1 ends")
if p is not None:
    v1 = [ln for ln in p.stdout.splitlines() if ln.startswith("V1 ")]
    m = re.search(r"<= ([0-9.e+-]+) \(lifted, st 1\)", v1[0] if v1 else "")
    check(len(v1) == 1 and m is not None and 0 < float(m.group(1)) < 0.05
          and v1[0].rstrip().endswith("pass"),
          "V1's row is the lifted run's bound, below 0.05, passing (%s)" % v1)
    why = re.search(r"V1: refused at stage 1 \(3 MPa\): dp ([0-9.]+) MPa above the closure; "
                    r"its kw ([0-9.e+-]+) um2.cm over the fines-free ([0-9.e+-]+) at 27 MPa, "
                    r"([0-9.e+-]+), bounds", p.stderr)
    check(why is not None and m is not None
          and abs(float(why.group(2)) / float(why.group(3)) / float(why.group(4)) - 1) < 1e-3
          and abs(float(why.group(4)) / float(m.group(1)) - 1) < 5e-3,
          "stderr names the stage, the dp and the two kw of the bound (%s)"
          % (why.group(0) if why else p.stderr[-400:]))
    check("V2   v2-embedment.ini" in p.stdout and "run refused" in p.stdout,
          "the scenes not in the folder are refused rows")
# [fines] pore_blocking, off against on, on V5 at 1 mPa.s (a 5-grain RVE)
def v5_loss(onoff):
    sc = write(os.path.join(work, "pb-%s.ini" % onoff),
               "[scene]\nbase = %s\n[grains]\nrve = 5\n[fines]\nparcels = 1000\n"
               "pore_blocking = %s\n[schedule]\nviscosity = 1 mPa.s\n"
               % (os.path.join(SRC, "etc", "scenes", "v5-viscosity.ini"), onoff))
    try:
        r = subprocess.run([FRACSIM, "run", sc, "--fidelity", "cfd-dem"], cwd=SRC,
                           capture_output=True, text=True, timeout=240, env=env)
    except subprocess.TimeoutExpired:
        return None, None, ""
    losses = re.findall(r"clean kw [0-9.e+-]+ um2\.cm, loss ([0-9.e+-]+) %", r.stdout)
    return r, (float(losses[-1]) if losses else None), r.stdout


r0, off, out0 = v5_loss("off")
r1, on, out1 = v5_loss("on")
r2, arch, out2 = v5_loss("arch")
check(r0 is not None and r0.returncode == 0 and off is not None
      and "not applied to the flow ([fines] pore_blocking = off)" in out0,
      "pore_blocking = off: the run ends, the shut throats reported as not applied (%s)"
      % out0[-300:])
check(r1 is not None and on is not None and "pore blocking:" in out1
      and "not applied to the flow" not in out1,
      "pore_blocking = on: the shut throats reach the flow (%s)" % out1[-300:])
check(off is not None and on is not None and on > off + 1.0,
      "pore_blocking = on loses more permeability than off: %s %% against %s %%" % (on, off))
# arches that fail under the drag: at 1 mPa.s the drag on an arch is a
# tenth of the V5 point's, within its ends' adhesion in most throats, so
# the arches hold and the loss is well above off's (measured 93 % against 11 %)
check(r2 is not None and arch is not None and "([fines] pore_blocking = arch)" in out2
      and re.search(r"\d+ arches failed under the drag", out2) is not None
      and arch > off + 1.0,
      "pore_blocking = arch: applied, its failed arches reported, at 1 mPa.s a loss above "
      "off's: %s %% against %s %% (%s)" % (arch, off, out2[-300:]))
bad = write(os.path.join(work, "pb-bad.ini"),
            "[scene]\nbase = %s\n[fines]\npore_blocking = maybe\n"
            % os.path.join(SRC, "etc", "scenes", "v5-viscosity.ini"))
p = subprocess.run([FRACSIM, "run", bad, "--fidelity", "cfd-dem"], cwd=SRC,
                   capture_output=True, text=True, timeout=60, env=env)
check(p.returncode != 0 and "pore_blocking" in p.stderr and "maybe" in p.stderr
      and "off, on or arch" in p.stderr and p.stdout == "",
      "pore_blocking = maybe is refused naming the key, the value and off, on or arch (%r)"
      % p.stderr.strip())
finish()
