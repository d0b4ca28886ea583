"""fracrig run on the cfd-dem tier agrees with fracsim run on the same scene
(issue 13, item 5): the paper's cell with a 5-grain RVE, clean brine at 3 and
9 MPa.  fracsim settles the pack at each stage's stress and reduces kw from
the solved flow's port dP exactly; the virtual rig drives the same tier
through the sequencer (heating, the jack's ramps re-settling the pack, the
pump, 1 Hz instruments with their noise, bias and quantisation) and reduces
kw from the window means of its transducer readings.

The noise figure is the rig's own: each stage's `uncertainty_pct`, the
standard uncertainty the reduction propagates from the configured
transducer accuracies (etc/fracrig.conf [transducers]: dP 70 Pa, which is
1.1 % of a 6.3 kPa reading and dominates; flow 0.01 mL/min; the temperature
0.1 K through the viscosity's slope; L and W 0.1 mm) and the window's
scatter.  The stages must agree within twice it (a coverage factor of 2,
about 95 %).  Measured when written: -0.5 % against +-1.5 % at 3 MPa, -0.4 %
against +-1.3 % at 9 MPa (most of it the viscosity of the rig's measured
25.8 C against the scene's 26 C).  The stress step moves kw by some 30 %,
ten times the allowance (asserted: over five), so a rig that reported the
wrong stage's pack, or a fixed kw, fails.  Fines stages are not compared: the rig's charge washes
out of a stirred container over minutes while fracsim's schedule injects a
fixed dose, so the two are not the same experiment.
The pack cache goes to a private directory (XDG_CACHE_HOME)."""
import json
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from common import SRC, check, finish, fracrig, read, tmpdir, write  # noqa: E402

FRACSIM = os.environ.get("FRACSIM", os.path.join(SRC, "build", "sim", "fracsim"))
work = tmpdir()
env = dict(os.environ, XDG_CACHE_HOME=os.path.join(work, "cache"))
# One scene for both programs: fracrig reads the recipe's stages and
# ignores [schedule]; fracsim runs [schedule], set here to the recipe's.
scene = write(os.path.join(work, "small.ini"),
              "[scene]\nbase = %s\n[grains]\nrve = 5\n[schedule]\nstress = 3 MPa, 9 MPa\n"
              "hold = 2 min\nflow = 200 mL/min\nfines = 0 %%\ntemperature = 26 C\n"
              % os.path.join(SRC, "etc", "scenes", "cfd-dem.ini"))
recipe = read("etc/recipes/baseline-3-27.ini")
for old, new in (("stress = 3 MPa to 27 MPa step 6 MPa", "stress = 3 MPa, 9 MPa"),
                 ("hold = 1 h", "hold = 2 min"), ("ramp = 0.7 MPa/min", "ramp = 5 MPa/min"),
                 ("window = 10 min", "window = 1 min"), ("timeout = 2 h", "timeout = 20 min"),
                 ("measure = 10 min", "measure = 1 min")):
    check(old in recipe, "fixture: '%s' in the shipped baseline recipe" % old)
    recipe = recipe.replace(old, new, 1)
for key in ("flow = 200 mL/min", "temperature = 26 C", "fraction = 0 %"):
    check(key in recipe, "fixture: the recipe has '%s', as the scene's schedule" % key)
r = write(os.path.join(work, "recipe.ini"), recipe)

p = subprocess.run([FRACSIM, "run", scene, "--json"], cwd=SRC, capture_output=True, text=True,
                   timeout=300, env=env)
try:
    sim = json.loads(p.stdout)["stages"]
except (ValueError, KeyError):
    sim = []
check(p.returncode == 0 and len(sim) == 2,
      "fracsim run: exit 0, two stages (rc %d: %s)" % (p.returncode, p.stderr.strip()[-300:]))

p = fracrig("run", r, "--sim", scene, "--db", os.path.join(work, "rig.db"),
            "--reports", os.path.join(work, "reports"), env=env)
check(p.returncode == 0 and "test 1 completed" in p.stdout,
      "fracrig run: the test completes (rc %d: %s)" % (p.returncode, p.stderr.strip()[-300:]))
js = [f for f in re.findall(r"^report:\s+(\S+)$", p.stdout, re.M) if f.endswith(".json")]
rig = json.load(open(js[0]))["stages"] if js else []
check(len(rig) == 2 and all(g.get("status") == "measured" for g in rig),
      "fracrig run: two stages measured (%s)" % [g.get("status") for g in rig])

if len(sim) == 2 and len(rig) == 2:
    for i, (a, b) in enumerate(zip(rig, sim)):
        kr, ks, u = a["conductivity_um2cm"], b["conductivity_um2cm"], a["uncertainty_pct"]
        d = 100.0 * (kr / ks - 1.0)
        check(0.3 < u < 5.0, "stage %d: the rig states its uncertainty (%.3g %%)" % (i + 1, u))
        check(abs(d) <= 2.0 * u,
              "stage %d (%g MPa): the rig's kw %.5g um2.cm against fracsim's %.5g: %+.2f %%, "
              "within twice the rig's +-%.2f %%" % (i + 1, b["stress_MPa"], kr, ks, d, u))
    fall = 1.0 - sim[1]["conductivity_um2cm"] / sim[0]["conductivity_um2cm"]
    check(fall > 5.0 * 2.0 * rig[0]["uncertainty_pct"] / 100.0,
          "the stress step moves kw by %.0f %%, far beyond the allowance (the comparison "
          "can tell the stages apart)" % (100 * fall))
finish()
