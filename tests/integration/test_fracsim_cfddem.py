"""fracsim run --fidelity cfd-dem on a small scene (the paper's cell with a
5-grain RVE, three stages, the last with fines): exit 0, every stage in the
table and in the tier's stage report, the JSON names the tier and closes
the fines books, --vtk writes the fluid grid, the grains and the parcels,
--progress draws the bar on standard error.  The pack cache goes to a
private directory (XDG_CACHE_HOME)."""
import json
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from common import SRC, check, finish, tmpdir, write  # noqa: E402

FRACSIM = os.environ.get("FRACSIM", os.path.join(SRC, "build", "sim", "fracsim"))
work = tmpdir()
env = dict(os.environ, XDG_CACHE_HOME=os.path.join(work, "cache"))


def fracsim(*args):
    return subprocess.run([FRACSIM, *args], cwd=SRC, capture_output=True, text=True,
                          timeout=300, env=env)


scene = write(os.path.join(work, "small.ini"),
              "[scene]\nbase = %s\n[numerics]\nfidelity = cfd-dem\n[grains]\nrve = 5\n"
              "[schedule]\nstress = 3 MPa, 9 MPa, 9 MPa\nhold = 10 s\n"
              "[stage 3]\nfines = 2 %%\ninjection = 0.2 s\nhold = 3 s\n"
              % os.path.join(SRC, "etc", "scenes", "paper.ini"))

# the text table: every stage, kw falling with stress, the stage reports
p = fracsim("run", scene)
rows = [ln.split() for ln in p.stdout.splitlines() if re.match(r"^[123] ", ln)]
check(p.returncode == 0 and len(rows) == 3,
      "fracsim run (the scene's cfd-dem) prints every stage, exit 0 (rc %d, %d rows: %s)"
      % (p.returncode, len(rows), p.stderr.strip()[-300:]))
check(p.stderr == "", "no progress bar without a terminal or --progress (%r)" % p.stderr[:200])
reports = re.findall(r"^cfd-dem stage (\d+):", p.stdout, re.M)
check(reports == ["1", "2", "3"], "a stage report per stage (%s)" % reports)
for what in ("embedment bottom:", "embedment top   :", "fluid: ", "regime: ",
             "Kozeny-Carman on the measured pack", "pack moved: ", "fines (cell, mg): ",
             "retained along the flow (16 slices"):
    check(what in p.stdout, "the stage report has '%s'" % what)
if len(rows) == 3:
    kw = [float(r[4]) for r in rows]
    # the fines never raise kw; since the capture depends on the flow and
    # the concentration (fines.h) this dose spreads along the cell and
    # lowers the permeability field by less than flow.resolve's tolerance,
    # so kw may stay as it was (the retained profile is checked below)
    check(kw[1] < kw[0] and kw[2] <= kw[1],
          "kw falls with stress, and the fines do not raise it (%s um2.cm)" % kw)

# JSON: the tier's name, the fines books close, the retained profile
p = fracsim("run", scene, "--json")
try:
    j = json.loads(p.stdout)
except ValueError:
    j = {}
check(p.returncode == 0 and j.get("fidelity") == "cfd-dem" and len(j.get("stages", [])) == 3,
      "--json: the cfd-dem tier, 3 stages (rc %d)" % p.returncode)
check("cfd-dem stage 3:" in p.stderr, "--json: the stage reports go to stderr")
if j.get("stages"):
    s = j["stages"][2]
    books = s["m_deposit_kg"] + s["m_suspended_kg"] + s["m_retained_kg"] + s["m_out_kg"]
    # fracsim prints each mass to 10 significant digits, so four printed
    # terms can differ from the printed total by up to 4 x 5e-10 of it; the
    # books themselves close to 1e-12 in test_tier_cfddem
    check(s["m_in_kg"] > 0 and abs(books - s["m_in_kg"]) <= 2e-9 * s["m_in_kg"],
          "stage 3: fines injected %g kg = books %g kg" % (s["m_in_kg"], books))
    prof = j["profile"]["sigma_kg_m3"]
    check(len(prof) == 50 and sum(prof) > 0, "the retained profile along the flow (50 cells)")

# --vtk: the fluid grid, the grains, the parcels; --progress: the bar
vtk = os.path.join(work, "vtk")
os.mkdir(vtk)
p = fracsim("run", scene, "--vtk", vtk, "--progress")
check(p.returncode == 0, "--vtk --progress: exit 0 (%s)" % p.stderr.strip()[-300:])
names = sorted(os.listdir(vtk))
want = sorted(["fluid-stage0%d.vtk" % k for k in (1, 2, 3)]
              + ["grains-stage0%d.vtk" % k for k in (1, 2, 3)] + ["parcels-stage03.vtk"])
check(names == want, "--vtk writes the grid and grains of every stage, the parcels of the "
      "fines stage, no temporaries (%s)" % names)
text = open(os.path.join(vtk, "fluid-stage03.vtk")).read() if names == want else ""
for field in ("DATASET STRUCTURED_POINTS", "SCALARS fluid_fraction double 1",
              "SCALARS pressure_Pa double 1", "SCALARS permeability_m2 double 1",
              "VECTORS velocity_m_s double"):
    check(field in text, "the fluid snapshot has %s" % field)
text = open(os.path.join(vtk, "parcels-stage03.vtk")).read() if names == want else ""
check("DATASET POLYDATA" in text and "SCALARS mechanism int 1" in text,
      "the parcel snapshot is VTK points with the capture mechanism")
# --progress draws from the start: the last state is the whole run done
# (text mode reads the bar's carriage returns as newlines)
bar = p.stderr.splitlines()
check(len(bar) > 3 and "cfd-dem [" + "#" * 30 + "] 100% stage 3/3" in p.stderr
      and all(b.strip() == "" or b.startswith("cfd-dem [") for b in bar),
      "--progress: the bar on stderr, to 100 %% at stage 3/3 (%r)" % p.stderr[-200:])
# A dp above the closure: the fluid would lift the slabs, so the tier
# refuses it with the reason before it re-settles the pack under that push
# (tier_cfddem.c fluid_check).  At 0.3 MPa of closure, 200 mPa.s at 400
# mL/min make a dp of about 1.8 MPa.  Before, the pack was re-settled with
# the push ("pack moved: fluid force") and its stage report printed, and
# only the planner's end-of-stage check refused the run.
lift = write(os.path.join(work, "lift.ini"),
             "[scene]\nbase = %s\n[numerics]\nfidelity = cfd-dem\n[grains]\nrve = 5\n"
             "[fluid]\nviscosity = 200 mPa.s\n[schedule]\nstress = 0.3 MPa\nhold = 10 s\n"
             "flow = 400 mL/min\n" % os.path.join(SRC, "etc", "scenes", "paper.ini"))
p = fracsim("run", lift)
m = re.search(r"out of range: dp ([0-9.e+]+) kPa above the closure 0\.3 MPa at stage 1 "
              r"\(with the back pressure 0\.1013 MPa", p.stderr)
check(p.returncode == 1 and m is not None and 1000 < float(m.group(1)) < 3000
      and "refused before the pack is re-settled" in p.stderr,
      "dp above the closure: exit 1, 'out of range: dp ... kPa above the closure 0.3 MPa at "
      "stage 1' (rc %d: %s)" % (p.returncode, p.stderr.strip()[-400:]))
check(not re.search(r"^1 ", p.stdout, re.M) and "cfd-dem stage 1:" not in p.stdout
      and "pack moved: fluid force" not in p.stdout,
      "dp above the closure: no table row, no stage report, no re-settle (%r)" % p.stdout[-300:])
p = fracsim("run", lift, "--json")
check(p.returncode == 1 and "{" not in p.stdout,
      "dp above the closure, --json: exit 1 and no partial JSON (%r)" % p.stdout[-200:])
finish()
