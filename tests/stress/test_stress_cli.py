"""`fracsim stress` on the command line: the tally's lines, the same seed
giving the same output, a listed case rerun alone by its seed giving the
same record, --json parsing as JSON with counts that add up, and bad
arguments refused with exit 2 and a message naming the option; and the
adaptive step as `fracsim run` reports it."""
import json
import os
import re
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from common import SRC, check, finish  # noqa: E402

FRACSIM = os.environ.get("FRACSIM", os.path.join(SRC, "build", "sim", "fracsim"))


def run(*args):
    return subprocess.run([FRACSIM, "stress"] + list(args), cwd=SRC, capture_output=True,
                          text=True, timeout=120)


a = run("--n", "80", "--seed", "9", "--tier", "analytic", "--verbose")
check(a.returncode == 0, "stress --n 80: exit 0 (got %d: %s)" % (a.returncode, a.stderr))
lines = a.stdout.splitlines()
for key in ("tier analytic", "runs 80", "failed 0"):
    check(key in lines, "the tally has the line '%s'" % key)
counts = {k: int(v) for k, v in re.findall(r"^(passed|recovered|refused|failed) (\d+)$",
                                          a.stdout, re.M)}
check(sum(counts.values()) == 80, "passed + recovered + refused + failed = runs (%r)" % counts)
reasons = re.findall(r"^ +(\d+)  (out of range|unstable): ", a.stdout, re.M)
check(sum(int(n) for n, _ in reasons) == counts.get("refused", -1),
      "the refusals by reason add up to the refused")
cases = [ln for ln in lines if ln.startswith("case ")]
check(len(cases) == 80, "--verbose lists every case (%d)" % len(cases))
check(all(ln.startswith("case %d " % i) for i, ln in enumerate(cases)),
      "the cases come in index order")

b = run("--n", "80", "--seed", "9", "--tier", "analytic", "--verbose")
check(b.stdout == a.stdout, "the same seed gives the same output, byte for byte")

# case 5 rerun alone by its seed: the same record, index -1
m = re.match(r"case 5 seed (0x[0-9a-f]{16}) (.*)$", cases[5])
check(m is not None, "a case line names its seed: %s" % cases[5])
if m:
    one = run("--case", m.group(1), "--tier", "analytic")
    first = one.stdout.splitlines()[0] if one.stdout else ""
    check(first == "case -1 seed %s %s" % (m.group(1), m.group(2)),
          "--case SEED reruns that case: '%s' vs '%s'" % (first, cases[5]))

j = run("--n", "40", "--seed", "9", "--tier", "continuum", "--json")
check(j.returncode == 0, "--json: exit 0 (%s)" % j.stderr)
try:
    doc = json.loads(j.stdout)
    check(doc["runs"] == 40 and doc["tier"] == "continuum", "--json: runs and tier")
    check(doc["passed"] + doc["recovered"] + doc["refused"] + doc["failed"] == 40,
          "--json: the outcomes add up")
    check(sum(r["count"] for r in doc["reasons"]) == doc["refused"],
          "--json: the reasons add up")
    check(doc["imbalance_max"] <= 1e-12, "--json: fines mass conserved to 1e-12")
except (ValueError, KeyError) as e:
    check(False, "--json parses with its keys: %s (%s)" % (e, j.stdout[:200]))

# the adaptive step on the command line: V4's charge of fines asked at cfl
# 1.5 runs (one retry at half the step), says so on stderr, and prints what
# the same scene asked at 0.75 prints
with tempfile.TemporaryDirectory() as tmp:
    outs = {}
    for cfl in ("1.5", "0.75"):
        path = os.path.join(tmp, "v4-cfl.ini")
        with open(path, "w") as f:
            f.write("[scene]\nbase = %s\n\n[numerics]\ncfl = %s\n"
                    % (os.path.join(SRC, "etc", "scenes", "v4-filtration.ini"), cfl))
        p = subprocess.run([FRACSIM, "run", path], cwd=SRC, capture_output=True, text=True,
                           timeout=60)
        check(p.returncode == 0, "run at cfl %s: exit 0 (%s)" % (cfl, p.stderr.strip()))
        outs[cfl] = (p.stdout, p.stderr)
    check("shortened its step (1 retries" in outs["1.5"][1]
          and "retried at half the step" in outs["1.5"][1],
          "cfl 1.5: the note says the step was halved: %s" % outs["1.5"][1].strip())
    check("shortened" not in outs["0.75"][1], "cfl 0.75: no note")
    check(outs["1.5"][0] == outs["0.75"][0] and "retained" in outs["1.5"][0],
          "cfl 1.5 recovered prints the run at 0.75, byte for byte")

for args, what in ((["--n", "-3"], "--n"), (["--n", "x"], "--n"), (["--seed", "1e3"], "--seed"),
                   (["--tier", "nope"], "--tier"), (["--bogus"], "usage")):
    p = run(*args)
    check(p.returncode == 2, "stress %s: exit 2 (got %d)" % (" ".join(args), p.returncode))
    check(what in p.stderr, "stress %s: the message names %s: %s" % (" ".join(args), what,
                                                                    p.stderr.strip()))
# --verbose streams: each case's line is on stdout as soon as the case is
# done, not when the run ends.  Seed 2 on the dem tier: case 0 is refused at
# once (out of range: the jack), case 1 settles 0.43 mm grains at two
# stresses, seconds of CPU at least.  (Seed 1's case 1, a stage at 0 MPa,
# is refused at once since the back pressure's lift is checked before the
# tier is made.)  So
# what has come when case 0's line is complete is that line alone; then the
# run is stopped.  (Before, the whole output came at the exit in one write:
# case 1's line and the tally with it.)
with tempfile.TemporaryDirectory() as cache:
    q = subprocess.Popen([FRACSIM, "stress", "--tier", "dem", "--n", "2", "--seed", "2",
                          "--verbose"], cwd=SRC, stdout=subprocess.PIPE,
                         stderr=subprocess.DEVNULL, bufsize=0,
                         env=dict(os.environ, XDG_CACHE_HOME=cache))
    got = b""
    while b"\n" not in got:
        chunk = os.read(q.stdout.fileno(), 65536)
        if not chunk:
            break
        got += chunk
    q.kill()
    q.wait()
    q.stdout.close()
got = got.decode(errors="replace")
check(got.startswith("case 0 seed 0x975835de1c9756ce dem: refused: ") and got.count("\n") == 1
      and "case 1 " not in got and "runs 2" not in got,
      "stress --verbose: case 0's line comes alone, while case 1 still runs (%r)" % got[-300:])
finish()
