"""fracrigd and fracrig run against a hostile or careless user (issue 10
items 1, 2, 5 and 8): config paths that point at the database, a FIFO or a
secret as a recipe, 40 silent clients, and two writers on one rig or one
database.  Each must get a clear refusal and nothing may be lost."""
import hashlib
import os
import select
import signal
import socket
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from common import FRACRIG, SRC, check, db, finish, fracrig, tmpdir  # noqa: E402
from common import FRACRIGD, Daemon, read_line, recipe, rig_config  # noqa: E402


def sha(path):
    try:
        with open(path, "rb") as f:
            return hashlib.sha256(f.read()).hexdigest()
    except OSError as e:
        return "unreadable: %s" % e


def client(d, *args, timeout=60):
    return fracrig("--socket", d.sock, *args, timeout=timeout)


def daemon_once(conf, *extra, timeout=10):
    """fracrigd expected to refuse to start: its exit code and stderr."""
    p = subprocess.Popen([FRACRIGD, "-c", conf, *extra], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    try:
        _, err = p.communicate(timeout=timeout)
        return p.returncode, err.strip()
    except subprocess.TimeoutExpired:      # it started: that is the failure
        p.terminate()
        _, err = p.communicate(timeout=30)
        return 0, "started and ran for %g s: %s" % (timeout, err.strip())


def edit(conf, old, new, name):
    with open(conf) as f:
        text = f.read()
    assert old in text, old
    path = os.path.join(os.path.dirname(conf), name)
    with open(path, "w") as f:
        f.write(text.replace(old, new))
    return path


def wait_for(cond, timeout=30):
    end = time.time() + timeout
    while time.time() < end:
        v = cond()
        if v:
            return v
        time.sleep(0.02)
    return cond()


def statuses(dbp):
    con = db(dbp)
    rows = {r["id"]: r["status"] for r in con.execute("SELECT id, status FROM test")}
    con.close()
    return rows


def running_with_frames(dbp):
    """The id of a running test with committed frames, else None."""
    try:
        con = db(dbp)
        r = con.execute("SELECT t.id FROM test t WHERE t.status = 'running' AND EXISTS "
                        "(SELECT 1 FROM frame f WHERE f.test_id = t.id) "
                        "ORDER BY t.id DESC").fetchone()
        con.close()
        return r[0] if r else None
    except Exception:       # the database is being created
        return None


# --- 1. Never destroy a file by mistake ---------------------------------------
work = tmpdir()
conf = rig_config(work, clock="scaled:300")
rec = recipe(work)
dbp = os.path.join(work, "d.db")
d = Daemon(work, conf)
check(d.wait_ready(), "fracrigd starts (and creates the database)")
p = client(d, "start", rec)
check(p.returncode == 0, "a test starts: %r" % p.stderr)
client(d, "abort")
d.stop()
before = sha(dbp)

rc, err = daemon_once(conf, "--socket", dbp)
check(rc != 0 and "name the same file" in err and "[daemon] socket" in err,
      "--socket pointing at the database: refused, with the reason (%d: %s)" % (rc, err))
check(os.path.exists(dbp) and sha(dbp) == before, "--socket pointing at the database: the database is intact")

link = os.path.join(work, "link.sock")
os.symlink(dbp, link)
rc, err = daemon_once(conf, "--socket", link)
check(rc != 0 and "name the same file" in err, "--socket: a symlink to the database is refused (%d: %s)" % (rc, err))
check(sha(dbp) == before and os.path.islink(link), "the symlink and the database are left alone")

bad = edit(conf, "lock = %s/d.lock" % work, "lock = %s" % dbp, "lock-db.conf")
rc, err = daemon_once(bad)
check(rc != 0 and "[daemon] lock" in err and "[database] path" in err,
      "[daemon] lock = the database: refused, with the reason (%d: %s)" % (rc, err))
check(sha(dbp) == before, "[daemon] lock = the database: the database is intact")
rc, err = daemon_once(bad, "-n")
check(rc == 2 and "name the same file" in err, "fracrigd -n finds the collision too (%d)" % rc)

bad = edit(conf, "lock = %s/d.lock" % work, "lock = %s/lock-conf.conf" % work, "lock-conf.conf")
before_conf = sha(bad)
rc, err = daemon_once(bad)
check(rc != 0 and "the config" in err, "[daemon] lock = the config file itself: refused (%d: %s)" % (rc, err))
check(sha(bad) == before_conf, "the config file is intact")

bad = edit(conf, "reports = %s/reports" % work, "reports = %s" % dbp, "reports-db.conf")
rc, err = daemon_once(bad)
check(rc != 0 and "[database] reports" in err, "[database] reports = the database: refused (%d: %s)" % (rc, err))

notes = os.path.join(work, "notes.txt")
with open(notes, "w") as f:
    f.write("a week of lab notes\n")
rc, err = daemon_once(conf, "--socket", notes)
check(rc != 0 and "not a socket" in err and "notes.txt" in err,
      "--socket at a regular file: refused, not removed (%d: %s)" % (rc, err))
check(open(notes).read() == "a week of lab notes\n", "the regular file at the socket path is intact")
check(not os.path.exists(notes + ".lock"), "a refused start removes the lock it created")

bad = edit(conf, "lock = %s/d.lock" % work, "lock = %s" % notes, "lock-notes.conf")
rc, err = daemon_once(bad)
check(rc != 0 and "not a lock" in err, "[daemon] lock at a file that is no lock: refused (%d: %s)" % (rc, err))
check(open(notes).read() == "a week of lab notes\n", "the file at the lock path is neither truncated nor removed")

p = fracrig("run", rec, "--config", conf, "--db", os.path.join(work, "d.lock"), "-q")
check(p.returncode == 2 and "name the same file" in p.stderr,
      "fracrig run --db at the rig's lock file: exit 2, refused (%d: %s)" % (p.returncode, p.stderr.strip()))

# --- 2. The socket leaks no file contents; FIFOs never block -------------------
d = Daemon(work, conf)
check(d.wait_ready(), "fracrigd restarts on the same database")
token = os.path.join(work, "token")
with open(token, "w") as f:
    f.write("s3cr3t-token\n")
os.chmod(token, 0o600)
r = d.request({"cmd": "start", "recipe": token})
check(r is not None and r.get("ok") is False and "s3cr3t" not in str(r),
      "start naming the token file: refused, no content in the reply (%r)" % r)
fifo = os.path.join(work, "recipe.fifo")
os.mkfifo(fifo)
t0 = time.time()
r = d.request({"cmd": "start", "recipe": fifo}, timeout=5)
check(r is not None and r.get("ok") is False, "start naming a FIFO: refused (%r)" % r)
r = d.request({"cmd": "status"}, timeout=5)
check(r.get("state") == "idle" and time.time() - t0 < 5, "the daemon answers at once after a FIFO start")
try:
    p = client(d, "start", fifo, timeout=10)
    check(p.returncode == 2 and "not a regular file" in p.stderr,
          "fracrig start FIFO: exit 2, 'not a regular file' (%d: %s)" % (p.returncode, p.stderr.strip()))
except subprocess.TimeoutExpired:
    check(False, "fracrig start FIFO: blocked")
p = client(d, "start", "/dev/zero", timeout=10)
check(p.returncode == 2 and "not a regular file" in p.stderr, "fracrig start /dev/zero: refused (%s)" % p.stderr.strip())

# --- 8. The control socket cannot be locked out --------------------------------
p = client(d, "start", recipe(work, hold="2 h"))
check(p.returncode == 0, "a long test starts")
silent = []
for _ in range(40):
    s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    s.connect(d.sock)
    silent.append(s)
t0 = time.time()
p = client(d, "status", "--json")
check(p.returncode == 0 and '"state"' in p.stdout,
      "40 silent clients: fracrig status still answered (%d: %s)" % (p.returncode, p.stderr.strip()))
p = client(d, "abort")
dt = time.time() - t0
check(p.returncode == 0 and "too many clients" not in p.stderr,
      "40 silent clients: fracrig abort still gets through (%d: %s)" % (p.returncode, p.stderr.strip()))
print("status and abort past 40 silent clients: %.2f s" % dt)
evicted = 0
readable, _, _ = select.select(silent, [], [], 1.0)   # the evicted: a line, then EOF
for s in readable:
    s.settimeout(2)
    try:
        line = read_line(s)
        evicted += line is not None and ("evicted" in line.get("error", "") or
                                         "too many clients" in line.get("error", ""))
    except (OSError, ValueError):
        pass
for s in silent:
    s.close()
check(evicted >= 8, "the silent clients beyond the slots were evicted or turned away, with a reason (%d)"
      % evicted)
check(statuses(dbp)[max(statuses(dbp))] == "aborted", "the aborted test is recorded aborted")

# --- 5. One writer per rig and database ----------------------------------------
n_tests = len(statuses(dbp))
p = fracrig("run", rec, "--config", conf, "--db", dbp, "--reports", os.path.join(work, "r2"), "-q")
check(p.returncode == 3 and "being written by another" in p.stderr,
      "fracrig run on the daemon's database: exit 3, refused (%d: %s)" % (p.returncode, p.stderr.strip()))
check(len(statuses(dbp)) == n_tests, "fracrig run on the daemon's database: no test row")
mb = edit(conf, "\nbackend = sim\n", "\nbackend = modbus\n", "modbus.conf")
with open(mb, "a") as f:
    f.write("\n[modbus]\nregisters = etc/registers.ini\n")
p = fracrig("run", rec, "--config", mb, "--db", os.path.join(work, "other.db"), "-q")
check(p.returncode == 3 and "holds the lock" in p.stderr and str(d.p.pid) in p.stderr,
      "fracrig run on the daemon's (real) rig: exit 3, the holder's pid named (%d: %s)"
      % (p.returncode, p.stderr.strip()))
d.stop()

# A live fracrig run: a daemon started on its database must not touch it.
work = tmpdir()
conf = rig_config(work, clock="scaled:300")
dbp = os.path.join(work, "d.db")
long_rec = recipe(work, hold="2 h")
run = subprocess.Popen([FRACRIG, "run", long_rec, "--config", conf, "-q"], cwd=SRC,
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
tid = wait_for(lambda: running_with_frames(dbp))
check(tid is not None, "fracrig run drives a test")
con = db(dbp)
ev_before = con.execute("SELECT count(*) FROM event WHERE test_id = ?", (tid,)).fetchone()[0]
con.close()
rc, err = daemon_once(conf)
check(rc != 0 and "being written by another" in err,
      "fracrigd on the database a live fracrig run drives: refused (%d: %s)" % (rc, err))
con = db(dbp)
restarts = con.execute("SELECT count(*) FROM event WHERE test_id = ? AND kind IN ('restart', 'safety')",
                       (tid,)).fetchone()[0]
con.close()
check(restarts == 0, "the refused daemon wrote no restart or safe-state event into the live test")
check(run.poll() is None and statuses(dbp)[tid] == "running", "the fracrig run goes on undisturbed")
run.send_signal(signal.SIGINT)
out, errs = run.communicate(timeout=60)
check(run.returncode == 1 and statuses(dbp)[tid] == "aborted",
      "the fracrig run then ends as its own: aborted on SIGINT (%d: %s)" % (run.returncode, errs.strip()))
con = db(dbp)
ev_after = con.execute("SELECT count(*) FROM event WHERE test_id = ?", (tid,)).fetchone()[0]
con.close()
check(ev_after >= ev_before, "the live test's events are its own")

# Two tests left running (two kill -9 in a row): at start-up both are dealt
# with, the newest resumed and the older one marked interrupted.
ids = []
for _ in range(2):
    run = subprocess.Popen([FRACRIG, "run", long_rec, "--config", conf, "-q"], cwd=SRC,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    known = set(statuses(dbp))
    tid = wait_for(lambda: (lambda t: t if t is not None and t not in known else None)(running_with_frames(dbp)))
    run.kill()
    run.wait()
    ids.append(tid)
check(None not in ids and all(statuses(dbp)[i] == "running" for i in ids),
      "two kill -9 leave two tests 'running' (%r)" % ids)
d = Daemon(work, conf)
check(d.wait_ready(), "fracrigd starts on a database with two stale running tests")
st = statuses(dbp)
check(st.get(ids[0]) == "interrupted", "the older stale test is marked interrupted (%r)" % st.get(ids[0]))
r = d.request({"cmd": "status"})
check(r.get("test", {}) and r["test"].get("id") == ids[1], "the newest stale test is resumed (%r)" % r.get("test"))
con = db(dbp)
reason = con.execute("SELECT reason FROM test WHERE id = ?", (ids[0],)).fetchone()[0]
con.close()
check("start-up" in (reason or ""), "the interrupted one says why (%r)" % reason)
client(d, "abort")
d.stop()
finish()
