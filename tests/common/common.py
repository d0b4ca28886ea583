"""Shared helpers of the Python tests: run the real fracrig binary on real
files and read its real SQLite database with Python's own sqlite3 (an
independent reader of the raw_samples contract); and, for the daemon's
tests, a private rig config, a short recipe, starting fracrigd and
talking to its socket in raw JSON lines.

A test puts this folder on its path:
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
    from common import check, finish, ..."""
import atexit
import json
import os
import socket
import sqlite3
import subprocess
import sys
import tempfile
import time

SRC = os.environ.get("FRACRIG_SRCDIR", os.getcwd())
FRACRIG = os.environ.get("FRACRIG", os.path.join(SRC, "build", "daemon", "fracrig"))
FRACRIGD = os.environ.get("FRACRIGD", os.path.join(os.path.dirname(FRACRIG), "fracrigd"))

# The slow tests' case counts (tests/common/tc_cases.h): FRACRIG_TEST_QUICK=1
# in a sanitizer build, where a test runs fewer cases of each kind.
QUICK = os.environ.get("FRACRIG_TEST_QUICK") == "1"


def cases(full, quick):
    """full cases, or quick ones in the quick setting."""
    return quick if QUICK else full


_failures = []
_passed = 0


def check(cond, what):
    """Record one assertion; the test exits non-zero if any failed."""
    global _passed
    if cond:
        _passed += 1
    else:
        _failures.append(what)
        print("FAIL: " + what, file=sys.stderr)


def finish():
    print("%d passed, %d failed" % (_passed, len(_failures)))
    sys.exit(1 if _failures else 0)


def fracrig(*args, timeout=300, **kw):
    return subprocess.run([FRACRIG, *args], cwd=SRC, capture_output=True,
                          text=True, timeout=timeout, **kw)


def tmpdir():
    return tempfile.mkdtemp(prefix="fracrig-it-")


def db(path):
    con = sqlite3.connect(path)
    con.row_factory = sqlite3.Row
    return con


def load_json(path):
    with open(path) as f:
        return json.load(f)


def read(path):
    with open(os.path.join(SRC, path)) as f:
        return f.read()


def write(path, text):
    with open(path, "w") as f:
        f.write(text)
    return path


def wait_for(cond, timeout=120.0, poll=0.02):
    """Call cond() until it returns something true, and return that (or its
    last value once timeout wall seconds have passed).  The deadline only
    keeps a broken test from hanging; nothing is asserted about how long
    the wait took, so a loaded machine makes a test slower, never red."""
    end = time.monotonic() + timeout
    while True:
        v = cond()
        if v or time.monotonic() >= end:
            return v
        time.sleep(poll)


def reserved_port():
    """A loopback TCP socket on a port the kernel picked, bound but not
    listening: a connect to it is refused, and no other process can take
    the port while the socket is open (closing a probe socket and hoping
    the port stays free is a race on a busy machine).  A server started
    later can be handed the socket itself (pass_fds) to come up on it."""
    s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    s.bind(("127.0.0.1", 0))
    return s


# ---- the daemon's tests ----

# Short holds, so a whole test is ~1 h of test time: seconds on a scaled clock.
SHORT_RECIPE = """[test]
name = daemon integration test
operator = it
sample = it-1
[cell]
length = 10 cm
width = 5 cm
[proppant]
mesh = 20/40
loading = 5 kg/m2
type = ceramic
[fluid]
name = 2 wt% KCl brine
viscosity = auto
salinity = 2 %
[conditions]
temperature = 26 C
back_pressure = 1 atm
flow = 200 mL/min
ramp = 3 MPa/min
[fines]
fraction = 0 %
[stages]
stress = 3 MPa, 9 MPa, 15 MPa
hold = {hold}
[stability]
window = 1 min
threshold = 1 %
timeout = 30 min
measure = 1 min
tick = 1 s
"""


def rig_config(work, clock="virtual", rampdown="20 s"):
    """etc/fracrig.conf with every path inside work."""
    with open(os.path.join(SRC, "etc", "fracrig.conf")) as f:
        text = f.read()
    repl = {
        "path = var/fracrig.db": "path = %s/d.db" % work,
        "reports = var/reports": "reports = %s/reports" % work,
        "scene = etc/scenes/paper.ini": "scene = %s/etc/scenes/paper.ini" % SRC,
        "socket = var/fracrigd.sock": "socket = %s/s.sock" % work,
        "lock = var/fracrigd.pid": "lock = %s/d.lock" % work,
        "mode = virtual": "mode = %s" % clock,
        "pause_rampdown = 60 s": "pause_rampdown = %s" % rampdown,
    }
    for a, b in repl.items():
        assert a in text, a
        text = text.replace(a, b)
    path = os.path.join(work, "rig.conf")
    with open(path, "w") as f:
        f.write(text)
    return path


def recipe(work, hold="3 min"):
    path = os.path.join(work, "short.ini")
    with open(path, "w") as f:
        f.write(SHORT_RECIPE.format(hold=hold))
    return path


def start_request(path):
    """The start request `fracrig start PATH` sends: fracrigd opens no file a
    client names, so the recipe travels as text."""
    with open(path) as f:
        return {"cmd": "start", "recipe": os.path.abspath(path), "text": f.read()}


_started = []


@atexit.register
def _reap():
    """A failed test must not leave a daemon behind."""
    for p in _started:
        if p.poll() is None:
            p.kill()
            p.wait()


class Daemon:
    def __init__(self, work, conf, *extra):
        self.work = work
        self.sock = os.path.join(work, "s.sock")
        self.log = open(os.path.join(work, "fracrigd.log"), "a")
        self.p = subprocess.Popen([FRACRIGD, "-c", conf, *extra], cwd=work,
                                  stdout=self.log, stderr=subprocess.STDOUT)
        _started.append(self.p)

    def wait_ready(self, timeout=60):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if self.p.poll() is not None:
                return False
            try:
                r = self.request({"cmd": "status"}, timeout=2)
                if r and r.get("ok"):
                    return True
            except (OSError, ValueError):   # not listening yet, or cut off
                pass
            time.sleep(0.05)
        return False

    def connect(self, timeout=10):
        s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        s.settimeout(timeout)
        s.connect(self.sock)
        return s

    def request(self, obj, timeout=10):
        return self.raw((json.dumps(obj) + "\n").encode(), timeout)

    def raw(self, data, timeout=10):
        """Send bytes, return the first reply line parsed (None on EOF)."""
        s = self.connect(timeout)
        try:
            s.sendall(data)
            return read_line(s)
        finally:
            s.close()

    def kill9(self):
        self.p.kill()
        self.p.wait(timeout=10)

    def term(self, timeout=20):
        self.p.terminate()
        try:
            return self.p.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.p.kill()
            self.p.wait()
            return None

    def stop(self):
        if self.p.poll() is None:
            self.term()
        self.log.close()


def read_line(s):
    """The next reply line on socket s, parsed (None on EOF).  Reads byte
    by byte, so nothing after the line is consumed and no file object keeps
    the socket open after s.close()."""
    buf = b""
    while not buf.endswith(b"\n"):
        c = s.recv(1)
        if not c:
            break
        buf += c
    return json.loads(buf) if buf.strip() else None
