"""Bad input gets a one-line message naming the file, line, key or value,
a non-zero exit, and never a test marked completed."""
import os
import signal
import sqlite3
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
FRACSIM = os.environ.get("FRACSIM", os.path.join(os.environ.get("FRACRIG_SRCDIR", os.getcwd()),
                                                 "build", "sim", "fracsim"))
from common import FRACRIG, SRC, check, db, finish, fracrig, read, tmpdir, wait_for, write  # noqa: E402

work = tmpdir()
dbp = os.path.join(work, "bad.db")
reports = os.path.join(work, "reports")
base = read("etc/recipes/baseline-3-27.ini")
conf = read("etc/fracrig.conf")


def variant(name, old, new, text=base):
    check(old in text, "fixture: '%s' found in the shipped file" % old)
    return write(os.path.join(work, name), text.replace(old, new, 1))


def line_of(path, needle):
    with open(path) as f:
        for i, line in enumerate(f, 1):
            if needle in line:
                return i
    return -1


def expect(args, code, *needles, what):
    p = fracrig(*args)
    err = p.stderr.strip()
    check(p.returncode == code, "%s: exit %d (got %d: %s)" % (what, code, p.returncode, err))
    for n in needles:
        check(n in err, "%s: message names '%s' (got: %s)" % (what, n, err))
    check("Sanitizer" not in p.stderr and "Segmentation" not in p.stderr, what + ": no crash")
    return p


def run_args(recipe, *extra):
    return ["run", recipe, "--db", dbp, "--reports", reports, *extra]


# A malformed line: file and line number in the message.
bad = variant("malformed.ini", "flow = 200 mL/min", "flow 200 mL/min")
expect(run_args(bad), 2, "malformed.ini:%d" % line_of(bad, "flow 200 mL/min"), what="malformed line")

# An unknown unit: file, line, key and the unit.
bad = variant("unit.ini", "flow = 200 mL/min", "flow = 200 mL/mn")
expect(run_args(bad), 2, "unit.ini:%d" % line_of(bad, "mL/mn"), "flow", "mL/mn", what="unknown unit")

# A set point outside the rig's limits (max_stress 35 MPa in etc/fracrig.conf).
bad = variant("overstress.ini", "3 MPa to 27 MPa step 6 MPa", "3 MPa to 39 MPa step 6 MPa")
expect(run_args(bad), 2, "overstress.ini", "stress", "39 MPa", "max_stress", what="out-of-range set point")

# A missing recipe file, and a missing config file.
expect(run_args(os.path.join(work, "nope.ini")), 2, "nope.ini", what="missing recipe")
expect(run_args("etc/recipes/baseline-3-27.ini", "--config", os.path.join(work, "nope.conf")), 2,
       "nope.conf", what="missing config")

# A bad scene for the simulator.
scene = variant("scene.ini", "[fluid]", "[fluid]\nviscosity = -1 mPa.s\n; (duplicate below if any)",
                read("etc/scenes/paper.ini")) if "[fluid]" in read("etc/scenes/paper.ini") else None
if scene:
    p = fracrig(*run_args("etc/recipes/baseline-3-27.ini", "--sim", scene))
    check(p.returncode == 2 and "scene.ini" in p.stderr, "bad scene: exit 2 naming the file (%s)" % p.stderr.strip())

# An unwritable database: its parent is a regular file.
expect(["run", "etc/recipes/baseline-3-27.ini", "--db", "/etc/hostname/x.db", "--reports", reports],
       3, "/etc/hostname", what="unwritable database")
# A file that is not a database.
junk = write(os.path.join(work, "junk.db"), "this is not sqlite\n" * 100)
expect(["run", "etc/recipes/baseline-3-27.ini", "--db", junk, "--reports", reports], 3, "junk.db",
       what="not a database")

# Usage errors.
expect(["run"], 2, "RECIPE", what="run without recipe")
expect(["run", "etc/recipes/baseline-3-27.ini", "--seed", "x"], 2, "--seed", what="bad seed")
expect(["frobnicate"], 2, "frobnicate", what="unknown command")
expect(["report", "99", "--db", dbp, "--format", "json"], 2, "99", what="report of a missing test")
expect(["report", "last", "--db", dbp, "--format", "xml"], 2, "xml", what="bad report format")

# Values that would break a run are refused before a test row exists, with
# file:line and the allowed range, and without hanging: a hold or timeout of
# a million hours (seq_new allocated until out of memory; at 1e30 h the size
# cast overflowed), a ramp that never loads, a stirrer the rig cannot run.
def refused(name, old, new, *needles, what):
    bad = variant(name, old, new)
    line = line_of(bad, new.split("\n")[-1])
    p = fracrig(*run_args(bad), timeout=60)
    err = p.stderr.strip()
    check(p.returncode == 2, "%s: exit 2 (got %d: %s)" % (what, p.returncode, err))
    check("%s:%d:" % (name, line) in err, "%s: names %s:%d (got: %s)" % (what, name, line, err))
    for n in needles:
        check(n in err, "%s: message names '%s' (got: %s)" % (what, n, err))
    check(err.count("\n") == 0, what + ": one line")


refused("hold-huge.ini", "hold = 1 h", "hold = 1e6 h", "[stages] hold", "to 1000 h", what="huge hold")
refused("hold-overflow.ini", "hold = 1 h", "hold = 1e30 h", "[stages] hold", "to 1000 h",
        what="hold past size_t")
refused("timeout-huge.ini", "timeout = 2 h", "timeout = 1e6 h", "[stability] timeout", "to 100 h",
        what="huge timeout")
refused("ramp-tiny.ini", "ramp = 0.7 MPa/min", "ramp = 1e-9 MPa/min", "[conditions] ramp",
        "0.01 MPa/min", "max_ramp", what="tiny ramp")
refused("ramp-fast.ini", "ramp = 0.7 MPa/min", "ramp = 50 MPa/min", "[conditions] ramp",
        "max_ramp 5 MPa/min", "up to 5 MPa/min", what="ramp above the rig's")
refused("stirrer-huge.ini", "fraction = 0 %", "fraction = 0 %\nstirrer = 1e6 rpm", "[fines] stirrer",
        "max_stirrer 1200 rpm", "up to 1200 rpm", what="stirrer above the rig's")

# No input can hang a program: a scene that is a device, a FIFO, or names
# one as its base is refused at once (the base lookup read /dev/zero for
# ever and ignored SIGTERM; a FIFO blocked in open).  The timeout is the test.
fifo = os.path.join(work, "scene.fifo")
os.mkfifo(fifo)
zbase = write(os.path.join(work, "zero-base.ini"), "[scene]\nbase = /dev/zero\n")
for scene_arg, needle, what in (("/dev/zero", "/dev/zero: not a regular file", "--sim /dev/zero"),
                                (fifo, "scene.fifo: not a regular file", "--sim FIFO"),
                                (zbase, "base = /dev/zero: /dev/zero: not a regular file",
                                 "base = /dev/zero")):
    t0 = time.monotonic()
    try:
        p = fracrig(*run_args("etc/recipes/baseline-3-27.ini", "--sim", scene_arg), timeout=30)
    except subprocess.TimeoutExpired:
        check(False, "%s: refused within 30 s (it hung)" % what)
        continue
    check(p.returncode == 2 and needle in p.stderr,
          "%s: exit 2 naming the file (%d: %s)" % (what, p.returncode, p.stderr.strip()))
    check(time.monotonic() - t0 < 10, "%s: refused at once" % what)
for scene_arg, what in (("/dev/zero", "fracsim run /dev/zero"), (zbase, "fracsim run base = /dev/zero")):
    try:
        p = subprocess.run([FRACSIM, "run", scene_arg], cwd=SRC, capture_output=True, text=True,
                           timeout=30)
        check(p.returncode != 0 and "not a regular file" in p.stderr,
              "%s: refused (%d: %s)" % (what, p.returncode, p.stderr.strip()))
    except subprocess.TimeoutExpired:
        check(False, "%s: refused within 30 s (it hung)" % what)

# None of that left a test behind (the database may not even exist).
if os.path.exists(dbp):
    con = db(dbp)
    n = con.execute("SELECT count(*) FROM test").fetchone()[0]
    check(n == 0, "bad input left no test row (found %d)" % n)
    con.close()

# A safety violation during the test: the rig goes to its safe state, the
# test is recorded as aborted with the reason, never completed.
tight = variant("tight.conf", "max_dp = 340 kPa", "max_dp = 1 kPa", conf)
p = expect(run_args("etc/recipes/baseline-3-27.ini", "--config", tight), 1, "max_dp", "aborted",
           what="safety violation")
con = db(dbp)
rows = con.execute("SELECT id, status, reason FROM test").fetchall()
check(len(rows) == 1 and rows[0]["status"] == "aborted" and "max_dp" in (rows[0]["reason"] or ""),
      "safety violation: test aborted with its reason (%s)" % [tuple(r) for r in rows])
ev = con.execute("SELECT kind, msg FROM event WHERE test_id=? AND kind='safety'", (rows[0]["id"],)).fetchall()
check(len(ev) >= 1, "safety violation: a safety event was recorded")
last = con.execute("SELECT value FROM raw_samples WHERE test_id=? AND channel='flow_sp' ORDER BY t_s DESC LIMIT 1",
                   (rows[0]["id"],)).fetchone()
check(last is None or last[0] is None or last[0] >= 0, "safety violation: frames recorded")
con.close()

# An interrupted test (SIGINT) on a scaled clock: aborted, safe, recorded.
slow = variant("slow.conf", "mode = virtual", "mode = scaled:2000", conf)
proc = subprocess.Popen([FRACRIG, *run_args("etc/recipes/baseline-3-27.ini", "--config", slow)],
                        cwd=SRC, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def running_with_frames():
    """The run has started its test (a frame is committed): SIGINT now
    interrupts a running test, however slowly the machine got there."""
    if proc.poll() is not None:
        return True
    try:
        with db(dbp) as c:
            return c.execute("SELECT count(*) FROM frame f JOIN test t ON t.id = f.test_id "
                             "WHERE t.status = 'running'").fetchone()[0] > 0
    except sqlite3.Error:        # not created yet, or busy
        return False


wait_for(running_with_frames)
proc.send_signal(signal.SIGINT)
out, err = proc.communicate(timeout=60)
check(proc.returncode == 1 and "interrupted" in err, "SIGINT: exit 1, says interrupted (%d: %s)" % (proc.returncode, err.strip()))
con = db(dbp)
st = con.execute("SELECT status FROM test ORDER BY id DESC LIMIT 1").fetchone()[0]
check(st == "aborted", "SIGINT: test recorded aborted (%s)" % st)
n = con.execute("SELECT count(*) FROM test WHERE status='completed'").fetchone()[0]
check(n == 0, "no bad input or abort left a test marked completed")
con.close()
finish()
