"""Helpers of the daemon's integration tests: a private rig config, a short
recipe, starting fracrigd and talking to its socket in raw JSON lines."""
import atexit
import json
import os
import socket
import subprocess
import time

from common import FRACRIG, SRC

FRACRIGD = os.environ.get("FRACRIGD", os.path.join(os.path.dirname(FRACRIG), "fracrigd"))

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
