"""fracrigd end to end: -n, the lock, the socket's mode and group, the
protocol with malformed input, start/status/pause/resume/watch through the
fracrig client, SIGTERM, and the kill -9 test (crash-safe restart)."""
import json
import os
import pwd
import random
import signal
import sqlite3
import socket
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from common import FRACRIG, check, db, finish, fracrig, tmpdir, wait_for  # noqa: E402
from common import FRACRIGD, Daemon, read_line, recipe, rig_config  # noqa: E402

CHANNELS = 19


def client(d, *args, **kw):
    return fracrig("--socket", d.sock, *args, timeout=60, **kw)


def wait_status(d, ok, timeout=120):
    """The first status reply for which ok(reply) holds (or the last one
    when the bounding deadline passed)."""
    last = {}

    def probe():
        last["r"] = d.request({"cmd": "status"})
        return ok(last["r"])
    wait_for(probe, timeout)
    return last["r"]


def wait_state(d, states, timeout=120):
    return wait_status(d, lambda r: r.get("state") in states, timeout)


def wait_ticks(d, tick):
    """Status once the test has run to tick `tick`: a wait in test time, so
    a slow machine makes it longer in wall time, never shorter in ticks."""
    return wait_status(d, lambda r: r.get("tick", 0) >= tick)


def wait_idle(d, timeout=120):
    return wait_state(d, ("idle",), timeout)


def integrity(dbp):
    con = db(dbp)
    ok = con.execute("PRAGMA integrity_check").fetchone()[0]
    con.close()
    return ok == "ok"


def continuity(dbp, test_id, tick_s=1.0):
    """(frames, samples, every tick 0..n-1 present, times one tick apart)"""
    con = db(dbp)
    ticks = [r[0] for r in con.execute(
        "SELECT tick FROM frame WHERE test_id = ? ORDER BY tick", (test_id,))]
    ts = [r[0] for r in con.execute(
        "SELECT t_s FROM frame WHERE test_id = ? ORDER BY tick", (test_id,))]
    ns = con.execute("SELECT count(*) FROM sample WHERE test_id = ?", (test_id,)).fetchone()[0]
    con.close()
    contiguous = ticks == list(range(len(ticks)))
    spaced = all(abs(b - a - tick_s) < 1e-9 for a, b in zip(ts, ts[1:]))
    return len(ticks), ns, contiguous, spaced


# --- -n, bad config, the lock, the socket -----------------------------------
work = tmpdir()
os.chmod(work, 0o755)           # only the socket's own mode keeps anyone out
conf = rig_config(work, clock="scaled:300")
rec = recipe(work)
p = subprocess.run([FRACRIGD, "-c", conf, "-n"], capture_output=True, text=True, timeout=30)
check(p.returncode == 0 and p.stdout.strip() == "configuration OK",
      "fracrigd -n prints 'configuration OK' (got %d: %r %r)" % (p.returncode, p.stdout, p.stderr))
bad = os.path.join(work, "bad.conf")
with open(conf) as f, open(bad, "w") as g:
    g.write(f.read().replace("on_restart = resume", "on_restart = maybe"))
p = subprocess.run([FRACRIGD, "-c", bad, "-n"], capture_output=True, text=True, timeout=30)
check(p.returncode == 2 and "on_restart" in p.stderr and "resume or interrupt" in p.stderr,
      "fracrigd -n names a bad [daemon] key and exits 2 (got %d: %s)" % (p.returncode, p.stderr.strip()))

d = Daemon(work, conf)
check(d.wait_ready(), "fracrigd starts and answers status")
mode = os.stat(d.sock).st_mode & 0o777
check(mode == 0o660, "the control socket has mode 0660 (got %o)" % mode)
second = subprocess.run([FRACRIGD, "-c", conf], capture_output=True, text=True, timeout=30)
check(second.returncode != 0 and "another fracrigd" in second.stderr,
      "a second fracrigd on the same rig refuses to start (got %d: %s)"
      % (second.returncode, second.stderr.strip()))
check(d.p.poll() is None, "the first daemon is still running after the second was refused")
with open(os.path.join(work, "d.lock")) as f:
    check(f.read().strip() == str(d.p.pid), "the lock file holds the daemon's pid")
fds = set(os.readlink("/proc/%d/fd/%s" % (d.p.pid, fd)) for fd in os.listdir("/proc/%d/fd" % d.p.pid))
listening = []
for table in ("/proc/net/tcp", "/proc/net/tcp6"):
    if os.path.exists(table):
        for line in open(table).read().splitlines()[1:]:
            f = line.split()
            if f[3] == "0A" and "socket:[%s]" % f[9] in fds:
                listening.append(f[1])
check(listening == [], "fracrigd listens on no TCP port (%r)" % listening)

# --- the protocol, malformed input -------------------------------------------
def err_of(r):
    return r.get("error", "") if isinstance(r, dict) and r.get("ok") is False else None


r = d.raw(b"this is not json\n")
check(err_of(r) is not None and "bad JSON" in err_of(r), "bad JSON gets an error reply: %r" % r)
r = d.request({"cmd": "teleport"})
check(err_of(r) is not None and "unknown command 'teleport'" in err_of(r),
      "an unknown command gets an error reply: %r" % r)
r = d.raw(b"[1, 2, 3]\n")
check(err_of(r) is not None and "JSON object" in err_of(r), "a non-object gets an error reply")
r = d.raw(b'{"command": "status"}\n')
check(err_of(r) is not None and '"cmd"' in err_of(r), "a request without cmd gets an error reply")
r = d.request({"cmd": "start"})
check(err_of(r) is not None and "recipe" in err_of(r), "start without a recipe gets an error reply")
r = d.request({"cmd": "start", "recipe": "/nonexistent/recipe.ini"})
check(err_of(r) is not None and '"text"' in err_of(r) and "reads no file" in err_of(r),
      "start with a path and no text is refused: the daemon reads no file a client names: %r" % r)
r = d.request({"cmd": "start", "recipe": "/x/bad.ini", "text": "[test]\nname = x\nnot a key line\n"})
check(err_of(r) is not None and "/x/bad.ini:3:" in err_of(r) and "fracrig-stored" not in err_of(r),
      "a bad recipe text is named by the client's name and line, not a temporary file: %r" % r)
r = d.request({"cmd": "pause"})
check(err_of(r) is not None and "no test is running" in err_of(r), "pause with no test is refused")
s = d.connect()
try:
    s.sendall(b"x" * 70000)     # fits the socket buffer: all sent before the reply
except BrokenPipeError:
    pass
r = read_line(s)
check(err_of(r) is not None and "longer than 65536" in err_of(r), "an oversized line gets an error reply")
s.settimeout(5)
try:
    rest = s.recv(100)
except ConnectionResetError:    # unread input at close: the kernel resets
    rest = b""
except OSError:
    rest = b"?"
check(rest == b"", "the daemon closes a connection that sent an oversized line")
s.close()
s = d.connect()
s.sendall(b'{"cmd":"status"}\n{"cmd":"status"}\n\xff\xfe\x00garbage\n')
replies = [read_line(s) for _ in range(3)]
check(replies[0]["ok"] and replies[1]["ok"] and err_of(replies[2]) is not None,
      "pipelined requests get one reply each, in order, binary garbage an error")
s.close()
for _ in range(20):              # clients that connect and vanish
    s = d.connect()
    s.sendall(b'{"cmd":"sta')
    s.close()
check(d.request({"cmd": "status"}).get("state") == "idle" and d.p.poll() is None,
      "the daemon survives all of it and still answers")

# --- a client not in the socket's group is refused ----------------------------
if os.geteuid() == 0 and subprocess.run(["sh", "-c", "command -v useradd"],
                                        capture_output=True).returncode == 0:
    tag = "fr%d" % (os.getpid() % 100000)
    ok_user, bad_user = tag + "ok", tag + "no"
    try:
        for u in (ok_user, bad_user):
            subprocess.run(["useradd", "--system", "--no-create-home", "--user-group",
                            "--shell", "/usr/sbin/nologin", u], check=True, capture_output=True)
        # The socket's group is the rig's group (systemd's Group=): give it
        # to ok_user's group, as an installation would.
        os.chown(d.sock, 0, pwd.getpwnam(ok_user).pw_gid)
        good = subprocess.run([FRACRIG, "--socket", d.sock, "status", "--json"], user=ok_user,
                              group=ok_user, extra_groups=[], capture_output=True, text=True,
                              timeout=30, cwd="/")
        check(good.returncode == 0 and json.loads(good.stdout or "{}").get("state") == "idle",
              "a client in the socket's group is served (got %d: %s)" % (good.returncode, good.stderr))
        refused = subprocess.run([FRACRIG, "--socket", d.sock, "status"], user=bad_user,
                                 group=bad_user, extra_groups=[], capture_output=True, text=True,
                                 timeout=30, cwd="/")
        check(refused.returncode == 3 and "Permission denied" in refused.stderr,
              "a client not in the socket's group is refused (got %d: %s)"
              % (refused.returncode, refused.stderr.strip()))
    finally:
        for u in (ok_user, bad_user):
            subprocess.run(["userdel", u], capture_output=True)
            subprocess.run(["groupdel", u], capture_output=True)
else:
    print("SKIP: the socket-group test needs root and useradd (creates two throw-away users)")

# --- start, status, pause, resume, watch through the client -----------------
# a recipe the daemon refuses is bad input: exit 2, as `fracrig run` exits
p = client(d, "start", recipe(tmpdir(), hold="1e6 h"))
check(p.returncode == 2 and "longer than 1000 h" in p.stderr,
      "fracrig start of a recipe with a 1e6 h hold: exit 2 with the range (%d: %r)"
      % (p.returncode, p.stderr))
p = client(d, "start", rec)
check(p.returncode == 0 and p.stdout.startswith("test 1 started"), "fracrig start: %r %r" % (p.stdout, p.stderr))
p = client(d, "start", rec)
check(p.returncode == 1 and "is running" in p.stderr, "a second start while a test runs is refused")
d.p.send_signal(signal.SIGHUP)
st = wait_state(d, ("stabilize", "measure"))
p = client(d, "status", "--json")
js = json.loads(p.stdout) if p.returncode == 0 else {}
check(js.get("test", {}).get("id") == 1 and js.get("state") in ("stabilize", "measure", "ramp")
      and js.get("stage") in (1, 2, 3), "status --json gives the state, the test id and the stage: %r" % js)
check(js.get("commit_interval_s", 99) <= 1.0, "the scaled clock commits at least every second of test time")
p = client(d, "pause")
check(p.returncode == 0 and "paused" in p.stdout, "fracrig pause: %r %r" % (p.stdout, p.stderr))
# 150 s of test time after the pause: the 20 s ramp-down is long over.
r = wait_ticks(d, d.request({"cmd": "status"}).get("tick", 0) + 150)
check(r.get("state") == "paused" and r.get("paused") is True, "status says paused")
paused_stage = r.get("stage", 1)
check(abs(r["frame"]["flow_mL_min"]) < 0.5
      and abs(r["frame"]["stress_MPa"] - r["frame"]["stress_target_MPa"]) < 0.1,
      "paused: the pump is stopped and the stress held (%r)" % r.get("frame"))
p = client(d, "resume")
check(p.returncode == 0 and "resuming" in p.stdout, "fracrig resume: %r %r" % (p.stdout, p.stderr))
w = subprocess.Popen([FRACRIG, "--socket", d.sock, "watch"], stdout=subprocess.PIPE,
                     stderr=subprocess.PIPE, text=True)
try:
    out, _ = w.communicate(timeout=120)
except subprocess.TimeoutExpired:
    w.kill()
    out, _ = w.communicate()
check(w.returncode == 0 and "test 1 completed" in out, "fracrig watch follows the test to the end")
check("[" in out and "MPa" in out and "kw" in out and "ETA" in out,
      "watch shows a progress bar with stress, conductivity and ETA")
dbp = os.path.join(work, "d.db")
con = db(dbp)
kinds = [r[0] for r in con.execute("SELECT kind FROM event WHERE test_id = 1")]
check(kinds.count("pause") >= 1 and kinds.count("resume") == 1, "pause and resume are events")
res = con.execute("SELECT count(*) FROM result WHERE test_id = 1").fetchone()[0]
check(res == 3, "the paused test still reduced all 3 stages (got %d)" % res)
t_res = con.execute("SELECT min(t_s) FROM event WHERE test_id = 1 AND kind = 'resume'").fetchone()[0]
w0 = con.execute("SELECT window_start_s FROM result WHERE test_id = 1 AND stage_idx = ?",
                 (paused_stage - 1,)).fetchone()[0]
check(w0 > t_res, "the paused stage was measured after the resume, not across the pause")
# The operator's pause and resume are part of the recording: a replay redoes
# them at their ticks and must give the same results (on a copy, so the test
# ids below stay as they are).
copy = os.path.join(work, "paused-copy.db")
dst = sqlite3.connect(copy)
con.backup(dst)
dst.close()
con.close()
p = fracrig("replay", "1", "--db", copy, "--config", conf)
check(p.returncode == 0 and "3 of 3 results identical" in p.stdout,
      "replay of the paused test: results identical (%d: %s %s)" % (p.returncode, p.stdout, p.stderr))
r = d.request({"cmd": "tests"})
check(r.get("ok") and r["tests"][0]["status"] == "completed", "the tests command lists the test")
d.p.send_signal(signal.SIGHUP)


def daemon_log():
    with open(os.path.join(work, "fracrigd.log")) as f:
        return f.read()


wait_for(lambda: "SIGHUP: reloaded" in daemon_log())
log = daemon_log()
check("SIGHUP: not reloading %s: test 1 is running" % conf in log,
      "SIGHUP during a test: no reload, and the log says why")
check("SIGHUP: reloaded %s" % conf in log, "SIGHUP when idle reloads the config")
check(d.request({"cmd": "status"}).get("state") == "idle", "the daemon answers after the reload")
r = d.request({"cmd": "report", "test": 1, "format": "json"})
check(r.get("ok") and len(r["report"]["stages"]) == 3, "the report command returns the JSON report")

# --- SIGTERM: safe state, everything committed, the test recorded ----------
client(d, "start", rec)
wait_state(d, ("ramp", "stabilize", "measure"))
ticks_before = d.request({"cmd": "status"}).get("tick", 0)
rc = d.term()
check(rc == 0, "SIGTERM: fracrigd exits 0 (got %r)" % rc)
con = db(dbp)
row = con.execute("SELECT status, reason, n_ticks FROM test WHERE id = 2").fetchone()
check(row is not None and row["status"] == "interrupted" and "SIGTERM" in (row["reason"] or ""),
      "SIGTERM: the running test is recorded interrupted, with the reason")
frames, samples, contiguous, _ = continuity(dbp, 2)
check(frames >= ticks_before and frames == row["n_ticks"] and samples == frames * CHANNELS and contiguous,
      "SIGTERM: every frame was committed (%d frames, status said %d)" % (frames, ticks_before))
safe = con.execute("SELECT count(*) FROM event WHERE test_id = 2 AND kind = 'safety' "
                   "AND msg = 'rig in safe state'").fetchone()[0]
check(safe == 1, "SIGTERM: the rig was put in its safe state")
con.close()
check(integrity(dbp), "SIGTERM: PRAGMA integrity_check is ok")
check(not os.path.exists(d.sock) and not os.path.exists(os.path.join(work, "d.lock")),
      "SIGTERM: the socket and the lock file are removed")
d.stop()

# --- sd_notify readiness, and on_restart = interrupt --------------------------
work = tmpdir()
conf = rig_config(work, clock="scaled:300")
with open(conf) as f:
    text = f.read()
with open(conf, "w") as f:
    f.write(text.replace("on_restart = resume", "on_restart = interrupt"))
rec = recipe(work)
linked = "libsystemd" in subprocess.run(["ldd", FRACRIGD], capture_output=True, text=True).stdout
ns = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
ns.bind(os.path.join(work, "notify"))
ns.settimeout(10)
os.environ["NOTIFY_SOCKET"] = os.path.join(work, "notify")
d = Daemon(work, conf)
if linked:
    try:
        msg = ns.recv(4096).decode()
    except OSError:
        msg = ""
    check("READY=1" in msg, "fracrigd tells systemd it is ready (sd_notify: %r)" % msg)
else:
    print("SKIP: fracrigd is built without libsystemd: no sd_notify to check")
check(d.wait_ready(), "interrupt config: fracrigd starts")
client(d, "start", rec)
wait_state(d, ("ramp", "stabilize", "measure"))
d.kill9()
d = Daemon(work, conf)
del os.environ["NOTIFY_SOCKET"]
check(d.wait_ready(), "interrupt config: fracrigd restarts after kill -9")
r = d.request({"cmd": "status"})
con = db(os.path.join(work, "d.db"))
row = con.execute("SELECT status, reason FROM test WHERE id = 1").fetchone()
con.close()
check(r.get("state") == "idle" and row["status"] == "interrupted" and "on_restart = interrupt" in row["reason"],
      "on_restart = interrupt: the killed test is marked interrupted, not resumed (%s, %s)"
      % (r.get("state"), tuple(row)))
d.term()
if linked:
    # Read on past the second daemon's READY=1 (sent whenever it got
    # there) to the message SIGTERM caused; the socket's timeout bounds it.
    msgs = []
    try:
        while not any("STOPPING=1" in m for m in msgs):
            msgs.append(ns.recv(4096).decode())
    except OSError:
        pass
    check(any("STOPPING=1" in m for m in msgs),
          "on SIGTERM fracrigd tells systemd it is stopping (%r)" % msgs)
ns.close()
d.stop()

# --- kill -9 at seeded random moments, restart each time --------------------
work = tmpdir()
conf = rig_config(work, clock="scaled:300")
rec = recipe(work, hold="4 min")
dbp = os.path.join(work, "d.db")
rng = random.Random(20261213)
kills, lost_total, integrity_failures, gaps = 0, 0, 0, 0
d = Daemon(work, conf)
check(d.wait_ready(), "kill test: fracrigd starts")
client(d, "start", rec)
for i in range(12):
    time.sleep(rng.uniform(0.3, 2.5))
    st = d.request({"cmd": "status"})
    if st.get("state") == "idle":
        break
    seen = st.get("tick", 0)
    interval = st.get("commit_interval_s", 99)
    d.kill9()
    con = db(dbp)
    ended = con.execute("SELECT status FROM test WHERE id = 1").fetchone()[0] == "completed"
    con.close()
    if ended:
        # The test ended between the status request and the kill: there
        # is nothing to resume, and this kill is not one of the crash tests.
        d = Daemon(work, conf)
        check(d.wait_ready(), "fracrigd restarts after the test's end")
        break
    kills += 1
    if not integrity(dbp):
        integrity_failures += 1
    frames, samples, contiguous, spaced = continuity(dbp, 1)
    gaps += (not contiguous) + (not spaced) + (samples != frames * CHANNELS)
    # What the daemon had reported is committed, but for one commit
    # interval (and the tick in flight).
    lost = max(0, seen - frames - (int(interval / 1.0) + 1))
    lost_total += lost
    check(interval <= 1.0, "kill %d: commit interval %.3g s <= 1 s of test time" % (kills, interval))
    d = Daemon(work, conf)
    check(d.wait_ready(), "kill %d: fracrigd restarts" % kills)
    r = d.request({"cmd": "status"})
    check(r.get("state") != "idle" and r.get("test", {}).get("id") == 1,
          "kill %d: the restarted daemon resumes test 1 (%s)" % (kills, r.get("state")))
    check(r.get("tick", 0) >= frames, "kill %d: ticks go on from the last commit" % kills)
wait_idle(d, timeout=180)
check(kills >= 10, "the daemon was killed at least 10 times (%d)" % kills)
con = db(dbp)
row = con.execute("SELECT status, n_ticks FROM test WHERE id = 1").fetchone()
check(row["status"] == "completed", "after %d kills the test completes (status %s)" % (kills, row["status"]))
stages = con.execute("SELECT idx, status FROM stage WHERE test_id = 1 ORDER BY idx").fetchall()
results = con.execute("SELECT DISTINCT stage_idx FROM result WHERE test_id = 1 ORDER BY stage_idx").fetchall()
check([r[0] for r in results] == [0, 1, 2] and all(s["status"] == "measured" for s in stages),
      "every stage was reduced after the kills")
restarts = con.execute("SELECT count(*) FROM event WHERE test_id = 1 AND kind = 'restart' "
                       "AND msg LIKE 'fracrigd restarted%'").fetchone()[0]
check(restarts == kills, "one restart event per kill (%d, %d kills)" % (restarts, kills))
con.close()
frames, samples, contiguous, spaced = continuity(dbp, 1)
check(contiguous and spaced and samples == frames * CHANNELS and frames == row["n_ticks"],
      "the whole test is one continuous series of %d frames" % frames)
check(integrity(dbp), "kill test: PRAGMA integrity_check is ok at the end")
check(lost_total == 0, "no sample lost beyond the commit interval (%d)" % lost_total)
check(integrity_failures == 0 and gaps == 0, "no integrity failure and no gap after any kill")
# The recording, restarts and all, is a regression test of the daemon: the
# replay redoes each restart at its tick and must get every sample and
# result again, to the last digit.
p = fracrig("replay", "1", "--db", dbp, "--config", conf)
check(p.returncode == 0 and "3 of 3 results identical" in p.stdout,
      "replay of the killed test: results identical (%d: %s %s)" % (p.returncode, p.stdout, p.stderr))
con = db(dbp)
diff = con.execute("SELECT count(*) FROM sample a JOIN sample b ON b.test_id = 2 AND b.tick = a.tick "
                   "AND b.chan = a.chan WHERE a.test_id = 1 AND a.value IS NOT b.value").fetchone()[0]
n2 = con.execute("SELECT n_ticks FROM test WHERE id = 2").fetchone()[0]
con.close()
check(diff == 0 and n2 == frames, "replay of the killed test: every sample identical (%d differ)" % diff)
print("crash test: %d kills, %d samples lost beyond the commit interval, %d integrity failures, "
      "%d continuity gaps, %d frames" % (kills, lost_total, integrity_failures, gaps, frames))
d.stop()
finish()
