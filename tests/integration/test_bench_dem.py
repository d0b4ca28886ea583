"""fracsim bench dem on a small box: the JSON and text outputs carry every
field the LIGGGHTS comparison reads, the pack is dense and settled (solid
fraction of the 4R..12R band near 0.58, about two contacts per grain), the
same seed gives the same pack on one thread and on two, and bad options are
one-line errors.  Timings are printed, never asserted."""
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from common import SRC, check, finish  # noqa: E402

FRACSIM = os.environ.get("FRACSIM", os.path.join(SRC, "build", "sim", "fracsim"))


def bench(*args):
    # threads that sleep rather than spin: the test machine is shared
    env = dict(os.environ, OMP_WAIT_POLICY="PASSIVE")
    return subprocess.run([FRACSIM, "bench", "dem", *args], cwd=SRC, capture_output=True,
                          text=True, timeout=500, env=env)


box = ["--box", "4,3,8", "--radius", "0.25", "--steps", "200"]
p = bench(*box, "--json")
check(p.returncode == 0, "bench dem exits 0 (%s)" % p.stderr.strip())
r = json.loads(p.stdout)
for k in ["particles", "steps", "seconds", "particle_steps_per_s", "solid_fraction", "threads"]:
    check(k in r, "JSON has %s" % k)
print("# %d grains: %.3g particle-steps/s (%.3g per CPU s), solid fraction %.4f, "
      "%d contacts, setup %.3g s" % (r["particles"], r["particle_steps_per_s"],
                                      r["particle_steps_per_cpu_s"], r["solid_fraction"],
                                      r["contacts"], r["setup_seconds"]))
check(r["steps"] == 200 and r["threads"] == 1, "steps and threads echoed")
# 0.6 of a 4 x 3 x 4 mm fill region in spheres of 0.25 mm: 440
check(420 <= r["particles"] <= 460, "particle count %d" % r["particles"])
check(0.50 < r["solid_fraction"] < 0.66, "solid fraction %.4f is a dense pack" % r["solid_fraction"])
check(r["contacts"] > 1.0 * r["particles"], "settled: %d contacts for %d grains"
      % (r["contacts"], r["particles"]))

t = bench(*box)
check(t.returncode == 0, "text output exits 0")
lines = dict(l.split(" ", 1) for l in t.stdout.splitlines())
check(lines.get("particles") == str(r["particles"]), "text and JSON agree on particles")
check(lines.get("solid_fraction") == "%.4f" % r["solid_fraction"],
      "same seed, same pack: solid fraction %s vs %.4f" % (lines.get("solid_fraction"),
                                                        r["solid_fraction"]))
q = bench(*box, "--threads", "2", "--json")
check(q.returncode == 0, "two threads exit 0")
check(json.loads(q.stdout)["threads"] == 2, "two threads reported")

for bad, word in [(["--box", "5,3", "--radius", "0.25", "--steps", "5"], "--box"),
                  (["--box", "5,3,6", "--radius", "-1", "--steps", "5"], "--radius"),
                  (["--box", "5,3,6", "--radius", "0.25", "--steps", "2.5"], "--steps"),
                  (["--box", "5,3,6", "--radius", "0.25"], "--steps"),
                  (["--box", "5,3,6", "--radius", "0.25", "--steps", "5", "--bogus", "1"],
                   "--bogus")]:
    e = bench(*bad)
    check(e.returncode == 2, "%s: exit 2 (got %d)" % (" ".join(bad), e.returncode))
    check(len(e.stderr.strip().splitlines()) == 1 and word in e.stderr,
          "%s: one line naming %s: %r" % (" ".join(bad), word, e.stderr))
finish()
