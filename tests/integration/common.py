"""Shared helpers of the integration tests: run the real fracrig binary on
real files and read its real SQLite database with Python's own sqlite3 (an
independent reader of the raw_samples contract)."""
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
