"""Report delivery to a real HTTP(S) server on loopback (tests/http_server.py):
delivery; server down, then up; 503 with Retry-After; a slow response past
the timeout; a 400 that is final; a restart with pending items; no
duplicates; a token file with the wrong mode; HTTPS with a private CA,
refused without ca_file and accepted with it; `fracrig export --to`; and
fracrigd delivering on its own through an outage, a Retry-After and two
kill -9, exactly once."""
import json
import os
import re
import signal
import socket
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from common import SRC, check, db, finish, fracrig, read, reserved_port, tmpdir, wait_for, write  # noqa: E402
from common import Daemon, recipe, rig_config, start_request  # noqa: E402

SERVER = os.path.join(SRC, "tests", "http_server.py")
TOKEN = "s3cr3t-t0ken-4-lims"
work = tmpdir()
servers = []


def start_server(name, plan="", sock=None, tls=None):
    """Start tests/http_server.py (on the reserved socket sock, if given) and
    wait until it has written its port file, which it does once it listens.
    The lifetime only reaps a server a crashed test left behind."""
    pf, log = os.path.join(work, name + ".port"), os.path.join(work, name + ".log")
    args = [sys.executable, SERVER, "--port-file", pf, "--log", log, "--plan", plan,
            "--lifetime", "600"]
    if sock is not None:
        args += ["--fd", str(sock.fileno())]
    if tls:
        args += ["--cert", tls[0], "--key", tls[1]]
    p = subprocess.Popen(args, pass_fds=(sock.fileno(),) if sock is not None else ())
    servers.append(p)
    wait_for(lambda: os.path.exists(pf) or p.poll() is not None)
    with open(pf) as f:
        return int(f.read()), log, p


def requests(log):
    if not os.path.exists(log):
        return []
    with open(log) as f:
        return [json.loads(line) for line in f]


# Generous: a loopback server answers in milliseconds, but a loaded machine
# must not turn a slow answer into a timeout (the slow case sets its own).
def config(name, url, timeout="10 s", ca=None, token_mode=0o600):
    tok = write(os.path.join(work, name + ".token"), TOKEN + "\n")
    os.chmod(tok, token_mode)
    text = read("etc/fracrig.conf")
    text += "\n[upload]\nurl = %s\ntoken_file = %s\ntimeout = %s\n" % (url, tok, timeout)
    if ca:
        text += "ca_file = %s\n" % ca
    return write(os.path.join(work, name + ".conf"), text)


def run(name, conf):
    dbp = os.path.join(work, name + ".db")
    p = fracrig("run", "etc/recipes/baseline-3-27.ini", "--config", conf, "--db", dbp,
                "--reports", os.path.join(work, name + "-reports"), "-q")
    check(p.returncode == 0, "%s: run exits 0 (%d: %s)" % (name, p.returncode, p.stderr.strip()))
    check(TOKEN not in p.stdout + p.stderr, name + ": the token is never printed")
    return dbp, p


def outbox(conf, dbp, *extra):
    p = fracrig("outbox", "--config", conf, "--db", dbp, *extra, timeout=60)
    check(TOKEN not in p.stdout + p.stderr, "outbox: the token is never printed")
    return p


def rows(dbp):
    with db(dbp) as con:
        return [dict(r) for r in con.execute("SELECT * FROM outbox ORDER BY id")]


def uuid_of(dbp, test_id=1):
    with db(dbp) as con:
        return con.execute("SELECT uuid FROM test WHERE id = ?", (test_id,)).fetchone()[0]


# --- delivery: the run enqueues the report and sends it at once ---
port, log, _ = start_server("ok")
conf = config("ok", "http://127.0.0.1:%d/reports" % port)
dbp, p = run("ok", conf)
check("upload:   delivered" in p.stdout, "delivery: run says delivered (%s)" % p.stdout.strip())
r = requests(log)
check(len(r) == 1, "delivery: one request (%d)" % len(r))
if r:
    key = uuid_of(dbp) + "-v1"
    check(r[0]["key"] == key, "delivery: Idempotency-Key %s == %s" % (r[0]["key"], key))
    check(r[0]["auth"] == "Bearer " + TOKEN, "delivery: bearer token sent")
    check(r[0]["json_ok"] and r[0]["content_type"] == "application/json", "delivery: JSON body")
    check(r[0]["path"] == "/reports", "delivery: POSTed to the configured path")
o = rows(dbp)
check(len(o) == 1 and o[0]["status"] == "delivered" and o[0]["attempts"] == 1,
      "delivery: outbox row delivered after 1 attempt (%s)" % o)
with db(dbp) as con:
    payload = json.loads(con.execute("SELECT payload FROM outbox").fetchone()[0])
    status = con.execute("SELECT status FROM test WHERE id = 1").fetchone()[0]
check(payload["test"]["status"] == "completed" and status == "completed",
      "delivery: the enqueued report says completed (it was built in the finishing transaction)")
check(len(payload["stages"]) == 5, "delivery: the payload is the whole JSON report")
p = outbox(conf, dbp, "--send")
check(p.returncode == 0 and len(requests(log)) == 1, "no duplicates: a second --send sends nothing")
check(re.search(r"^\s+1\s+1\s+delivered\s+1\s", p.stdout, re.M) is not None,
      "outbox lists the delivered row (%s)" % p.stdout)

# --- server down, then up; a restart (a new process) delivers what is pending ---
held = reserved_port()            # refused until the server takes it over
port = held.getsockname()[1]
conf = config("down", "http://127.0.0.1:%d/r" % port)
dbp, p = run("down", conf)
dbp2, p2 = run("down", conf)       # a second test into the same database
check("pending" in p.stdout, "down: run says pending")
o = rows(dbp)
# (the second run also retries the first row if its backoff has passed)
check(len(o) == 2 and all(x["status"] == "pending" and x["attempts"] >= 1 for x in o),
      "down: two pending rows, each tried (%s)" % [(x["status"], x["attempts"]) for x in o])
check(all("onnect" in (x["last_error"] or "") for x in o), "down: last error names the connection (%s)"
      % [x["last_error"] for x in o])
p = outbox(conf, dbp)
check(p.returncode == 0 and p.stdout.count("pending") == 2, "down: `fracrig outbox` lists 2 pending")
_, log, _ = start_server("down", sock=held)
held.close()
p = outbox(conf, dbp, "--send", "--wait", "10")
check(p.returncode == 0, "up: --send --wait delivers everything (%d: %s)" % (p.returncode, p.stderr))
r = requests(log)
keys = sorted(x["key"] for x in r)
want = sorted([uuid_of(dbp, 1) + "-v1", uuid_of(dbp, 2) + "-v1"])
check(keys == want, "restart: both tests delivered once each, distinct keys (%s)" % keys)
check(all(x["status"] == "delivered" for x in rows(dbp)), "restart: outbox all delivered")

# --- 503 with Retry-After: 3 s: not retried before then ---
# The answer comes 1 s after the request (a slow server, or a loaded
# machine): Retry-After counts from the answer, so the next attempt is at
# least 3 s after the server answered (its clock is the client's: both are
# this machine's real-time clock).  Only lower bounds: nothing here is
# faster on a loaded machine.
port, log, _ = start_server("busy", plan="503:ra=3:after=1")
conf = config("busy", "http://127.0.0.1:%d/r" % port)
dbp, p = run("busy", conf)
o = rows(dbp)
r = requests(log)
check(o[0]["status"] == "pending" and o[0]["http_status"] == 503, "503: pending with HTTP 503")
check(len(r) == 1 and o[0]["next_attempt_s"] >= r[0]["t_answer"] + 3.0,
      "503: next attempt Retry-After 3 s after the answer (%.2f s after it)"
      % (o[0]["next_attempt_s"] - r[0]["t_answer"] if r else float("nan")))
p = outbox(conf, dbp, "--send", "--wait", "10")
r = requests(log)
check(p.returncode == 0 and len(r) == 2, "503: delivered on the second request (%d)" % len(r))
if len(r) == 2:
    gap = r[1]["t"] - r[0]["t_answer"]
    check(gap >= 3.0, "503: second request %.2f s after the first answer (>= Retry-After 3 s)" % gap)
    check(r[0]["key"] == r[1]["key"], "503: the retry carries the same Idempotency-Key")

# --- a slow response past the timeout: retried with the same key; stored once ---
# 30 s is far past the 2 s timeout; the retry's answer is immediate (and
# should a loaded machine make a retry time out too, the next one still
# carries the same key: the count of stored reports is what must hold).
port, log, _ = start_server("slow", plan="slow:30")
conf = config("slow", "http://127.0.0.1:%d/r" % port, timeout="2 s")
dbp, p = run("slow", conf)
o = rows(dbp)
check(o[0]["status"] == "pending" and "timed out" in (o[0]["last_error"] or ""),
      "slow: timed out, pending (%s)" % o[0]["last_error"])
p = outbox(conf, dbp, "--send", "--wait", "10")
r = requests(log)
check(p.returncode == 0 and rows(dbp)[0]["status"] == "delivered", "slow: delivered on retry")
check(len(r) >= 2 and sum(x["stored"] for x in r) == 1 and r[0]["stored"]
      and all(x["dup"] for x in r[1:]) and len(set(x["key"] for x in r)) == 1,
      "slow: retried with the same key, one stored report (no duplicate) %s"
      % [(x["stored"], x["dup"]) for x in r])

# --- a 400 is final: failed, an alarm event, never retried ---
port, log, _ = start_server("bad", plan="400,400")
conf = config("bad", "http://127.0.0.1:%d/r" % port)
dbp, p = run("bad", conf)
o = rows(dbp)
check(o[0]["status"] == "failed" and o[0]["http_status"] == 400, "400: row failed (%s)" % o[0]["status"])
with db(dbp) as con:
    ev = con.execute("SELECT level, msg FROM event WHERE kind = 'upload'").fetchall()
check(len(ev) == 1 and ev[0][0] == "alarm" and "HTTP 400" in ev[0][1],
      "400: one alarm event of kind upload (%s)" % [tuple(e) for e in ev])
p = outbox(conf, dbp, "--send", "--wait", "2")
check(len(requests(log)) == 1, "400: not retried (%d requests)" % len(requests(log)))
check(p.returncode == 0 and "failed" in p.stdout,
      "400: outbox --send exits 0 (nothing pending) and lists the row failed (%d)" % p.returncode)

# --- token file readable by others: refused, token not shown ---
conf = config("mode", "http://127.0.0.1:%d/r" % port, token_mode=0o644)
p = outbox(conf, dbp, "--send")
check(p.returncode == 2 and "mode 0644: expected 0600" in p.stderr,
      "token mode 0644 refused (%d: %s)" % (p.returncode, p.stderr.strip()))

# --- HTTPS with a private CA ---
ca_key, ca = os.path.join(work, "ca.key"), os.path.join(work, "ca.pem")
sk, csr, sc = (os.path.join(work, n) for n in ("srv.key", "srv.csr", "srv.pem"))
ext = write(os.path.join(work, "san.ext"), "subjectAltName=IP:127.0.0.1,DNS:localhost\n")
ossl = [
    ["req", "-x509", "-newkey", "rsa:2048", "-nodes", "-keyout", ca_key, "-out", ca,
     "-days", "2", "-subj", "/CN=fracrig test CA"],
    ["req", "-newkey", "rsa:2048", "-nodes", "-keyout", sk, "-out", csr, "-subj", "/CN=127.0.0.1"],
    ["x509", "-req", "-in", csr, "-CA", ca, "-CAkey", ca_key, "-CAcreateserial", "-out", sc,
     "-days", "2", "-extfile", ext],
]
ok = all(subprocess.run(["openssl", *a], capture_output=True).returncode == 0 for a in ossl)
check(ok, "openssl made a CA and a server certificate")
port, log, _ = start_server("tls", tls=(sc, sk))
url = "https://127.0.0.1:%d/r" % port
conf = config("tls-noca", url)
dbp, p = run("tls", conf)
o = rows(dbp)
check(o[0]["status"] == "pending" and "certificate" in (o[0]["last_error"] or "").lower(),
      "https without ca_file: refused, certificate error (%s)" % o[0]["last_error"])
check(len([x for x in requests(log) if x["stored"]]) == 0, "https without ca_file: nothing delivered")
conf = config("tls-ca", url, ca=ca)
p = outbox(conf, dbp, "--send", "--wait", "5")
r = requests(log)
check(p.returncode == 0 and len(r) == 1 and r[0]["stored"], "https with ca_file: delivered (%s)" % p.stderr)

# --- export by hand ---
port, log, _ = start_server("export")
p = fracrig("export", "last", "--to", "http://127.0.0.1:%d/x" % port, "--config", conf, "--db", dbp)
r = requests(log)
check(p.returncode == 0 and len(r) == 1 and r[0]["key"] == uuid_of(dbp) + "-v1",
      "export --to: delivered with the test's key (%d: %s)" % (p.returncode, p.stderr.strip()))

# --- the token goes only to the [upload] url's origin (issue 10) ---
port_a, log_a, _ = start_server("origin-a")
port_b, log_b, _ = start_server("origin-b")
oconf = config("origin", "http://127.0.0.1:%d/r" % port_a)
p = fracrig("export", "last", "--to", "http://127.0.0.1:%d/other" % port_b, "--config", oconf,
            "--db", dbp)
r = requests(log_b)
check(p.returncode == 0 and len(r) == 1 and r[0]["auth"] is None,
      "export --to another origin: delivered without the token (auth %s)" % (r[0]["auth"] if r else "-"))
check("not sending the [upload] token" in p.stderr, "export --to another origin says the token "
      "was withheld (%s)" % p.stderr.strip())
p = fracrig("export", "last", "--to", "http://127.0.0.1:%d/same-origin" % port_a, "--config",
            oconf, "--db", dbp)
r = requests(log_a)
check(p.returncode == 0 and len(r) == 1 and r[0]["auth"] == "Bearer " + TOKEN,
      "export --to the [upload] origin: the token is sent")
cconf = config("clear", "http://lims.example.invalid/r")
p = outbox(cconf, dbp, "--send")
check(p.returncode == 2 and "clear text" in p.stderr and "https://" in p.stderr,
      "a token with a plain-http non-loopback url is refused (%d: %s)" % (p.returncode, p.stderr.strip()))
p = fracrig("export", "last", "--to", "http://lims.example.invalid/r", "--config", oconf,
            "--db", dbp, "--wait", "0")
check("not sending the [upload] token" in p.stderr,
      "export --to a plain-http host: the token is withheld (%s)" % p.stderr.strip())

# --- credentials in URLs never reach a message; a final failure is final ---
SECRETS = ("pw-s3cret", "KEY123", "TOK456", "FRAG789")
dead_sock = reserved_port()      # bound, not listening: refused
dead = dead_sock.getsockname()[1]
rconf = config("redact", "http://alice:pw-s3cret@127.0.0.1:%d/r?api_key=KEY123&token=TOK456#FRAG789"
               % dead)
rdb, p = run("redact", rconf)
seen = p.stdout + p.stderr
p = outbox(rconf, rdb)
seen += p.stdout + p.stderr
p = fracrig("export", "last", "--to", "http://bob:pw-s3cret@127.0.0.1:%d/x?api_key=KEY123" % dead,
            "--config", rconf, "--db", rdb, "--wait", "0")
seen += p.stdout + p.stderr
check(p.returncode != 0 and "not delivered" in p.stderr and "will retry" not in p.stderr,
      "export: a final failure says 'not delivered', never '(will retry)' (%s)" % p.stderr.strip())
check("***@127.0.0.1" in p.stderr and "api_key=***" in p.stderr,
      "export: the URL is shown redacted (%s)" % p.stderr.strip())
p = fracrig("export", "last", "--to", "ftp://carol:pw-s3cret@127.0.0.1/x?token=TOK456",
            "--config", rconf, "--db", rdb, "--wait", "0")
seen += p.stdout + p.stderr
check(p.returncode == 2, "export --to ftp:// refused (%d)" % p.returncode)
with db(rdb) as con:
    seen += json.dumps([dict(x) for x in con.execute("SELECT last_error FROM outbox")])
    seen += json.dumps([x[0] for x in con.execute("SELECT msg FROM event")])
leaked = [x for x in SECRETS if x in seen]
check(not leaked, "no URL credential in any message or stored error (leaked: %s)" % leaked)
check("***@127.0.0.1" in seen, "the redacted URL is still shown")

# --- fracrigd delivers by itself: outage, Retry-After across a kill -9, a
# kill -9 while the server holds the request, exactly one stored copy ---
def wait_daemon(cond, what, timeout=30):
    """Polls cond() until true or the deadline; returns its last value."""
    end = time.time() + timeout
    v = cond()
    while not v and time.time() < end:
        time.sleep(0.05)
        v = cond()
    check(bool(v), "daemon: " + what)
    return v


dwork = os.path.join(work, "daemon")
os.makedirs(dwork)
dsock = reserved_port()          # refused until the server takes it over
port = dsock.getsockname()[1]
dconf = rig_config(dwork, clock="virtual")
tok = write(os.path.join(dwork, "token"), TOKEN + "\n")
os.chmod(tok, 0o600)
with open(dconf, "a") as f:
    f.write("\n[upload]\nurl = http://127.0.0.1:%d/r\ntoken_file = %s\ntimeout = 2 s\n" % (port, tok))
ddb = os.path.join(dwork, "d.db")
d = Daemon(dwork, dconf)
check(d.wait_ready(), "daemon: fracrigd starts with [upload]")
r = d.request(start_request(recipe(dwork)))
check(r.get("ok"), "daemon: start accepted (%s)" % r)


def drow():
    if not os.path.exists(ddb):
        return None
    with db(ddb) as con:
        x = con.execute("SELECT * FROM outbox ORDER BY id").fetchall()
    return dict(x[0]) if x else None


# the server is down: the daemon tries and backs off (1 s, then 2 s) by itself
o = wait_daemon(lambda: (drow() or {}).get("attempts", 0) >= 2 and drow(),
             "with the server down, the completed test's report is tried twice with no command")
if o:
    check(o["status"] == "pending" and "onnect" in (o["last_error"] or ""),
          "daemon: outage: pending, the error names the connection (%s)" % o["last_error"])
    check("will retry" not in (o["last_error"] or ""), "daemon: the error does not say '(will retry)'")
p = fracrig("--socket", d.sock, "status", timeout=30)
check(p.returncode == 0 and re.search(r"delivery to http://127\.0\.0\.1:\d+/r: 1 pending", p.stdout)
      and "last error:" in p.stdout and "onnect" in p.stdout,
      "daemon: `fracrig status` shows 1 pending delivery and the last error (%s)" % p.stdout)
check(TOKEN not in p.stdout + p.stderr, "daemon: status never shows the token")
st = d.request({"cmd": "status"})
check(st.get("delivery", {}).get("pending") == 1, "daemon: status --json has delivery.pending = 1")
d.kill9()

# the server comes back, first busy (503, Retry-After: 3 s), then slow
_, dlog, _ = start_server("daemon", plan="503:ra=3,slow:4", sock=dsock)
d = Daemon(dwork, dconf)
check(d.wait_ready(), "daemon: restarted after kill -9")
wait_daemon(lambda: (drow() or {}).get("http_status") == 503,
         "the restarted daemon sends the pending report and records the 503")
t503 = requests(dlog)[0]["t"] if requests(dlog) else time.time()
d.kill9()                       # Retry-After is in the row: a new daemon honours it
d = Daemon(dwork, dconf)
check(d.wait_ready(), "daemon: restarted after the second kill -9")
# the server stores the report and holds its answer 4 s: kill -9 meanwhile
r = wait_daemon(lambda: len(requests(dlog)) >= 2 and requests(dlog),
             "the report is sent again after Retry-After")
if r and len(r) >= 2:
    check(r[1]["t"] - t503 >= 2.9, "daemon: Retry-After 3 s honoured across a kill -9 "
          "(%.2f s after the 503)" % (r[1]["t"] - t503))
    check(r[1]["stored"], "daemon: the server stored the report (and holds its answer)")
# the loop is not blocked while the server holds the request (a blocking
# sender would keep this status waiting up to the 2 s timeout)
t0 = time.time()
st = d.request({"cmd": "status"})
dt = time.time() - t0
check(st.get("delivery", {}).get("in_flight") is True and dt < 0.5,
      "daemon: status answers in %.3f s while a delivery is in flight" % dt)
d.kill9()
check(drow()["status"] == "pending", "daemon: killed before the answer: the row is still pending")
d = Daemon(dwork, dconf)
check(d.wait_ready(), "daemon: restarted after the third kill -9")
o = wait_daemon(lambda: (drow() or {}).get("status") == "delivered" and drow(),
             "delivered after the restart, with no command")
r = requests(dlog)
keys = set(x["key"] for x in r)
check(len(keys) == 1 and sum(x["stored"] for x in r) == 1,
      "daemon: exactly one stored copy for one Idempotency-Key (%s)" %
      [(x["status"], x["stored"], x["dup"]) for x in r])
check(all(x["key"] == uuid_of(ddb) + "-v1" and x["auth"] == "Bearer " + TOKEN for x in r),
      "daemon: every request carries the test's key and the token")
check(r[-1]["dup"] and r[-1]["status"] == 200, "daemon: the last request was the server's duplicate")
p = fracrig("--socket", d.sock, "status", timeout=30)
check("0 pending, 1 delivered" in p.stdout and "last error" not in p.stdout,
      "daemon: status after delivery: 0 pending, 1 delivered, no error (%s)" % p.stdout)
d.p.send_signal(signal.SIGHUP)          # re-reading the config rebuilds the sender
wait_daemon(lambda: "SIGHUP: reloaded" in open(os.path.join(dwork, "fracrigd.log")).read(),
         "SIGHUP reloads the config")
st = d.request({"cmd": "status"})
check(st.get("delivery", {}).get("delivered") == 1, "daemon: after SIGHUP the sender is back (%s)"
      % st.get("delivery"))
n_before = len(requests(dlog))
check(d.term() == 0, "daemon: SIGTERM stops it cleanly")
d.stop()
check(len(requests(dlog)) == n_before, "daemon: nothing sent after the delivery")
log_text = open(os.path.join(dwork, "fracrigd.log")).read()
check(TOKEN not in log_text, "daemon: the token never reaches the daemon's log")
check("Sanitizer" not in log_text and "runtime error" not in log_text,
      "daemon: no sanitizer report in its log")

# --- a server that never answers holds no tick back ---
# A listening socket nobody accepts on: the kernel completes the handshake,
# the request goes out, and no answer ever comes, until the 30 s timeout.
# The test asks no wall-clock figure of the daemon: it requires 90 ticks to
# pass while one and the same transfer is still in flight, which a sender
# that blocked the loop could never show (its status would freeze too).
hole = socket.socket()
hole.bind(("127.0.0.1", 0))
hole.listen(8)
hwork = os.path.join(work, "hole")
os.makedirs(hwork)
hurl = "\n[upload]\nurl = http://127.0.0.1:%d/r\ntimeout = 30 s\n" % hole.getsockname()[1]
vconf = os.path.join(hwork, "virtual.conf")
os.replace(rig_config(hwork, clock="virtual"), vconf)
sconf = rig_config(hwork, clock="scaled:60")
for c in (vconf, sconf):
    with open(c, "a") as f:
        f.write(hurl)
hdb = os.path.join(hwork, "d.db")
p = fracrig("run", recipe(hwork), "--config", vconf, "-q", timeout=120)
check(p.returncode == 0 and "pending" in p.stdout, "hole: a test with its report pending (%s)"
      % p.stdout.strip())
d = Daemon(hwork, sconf)
check(d.wait_ready(), "hole: fracrigd starts")
r = d.request(start_request(recipe(hwork)))
check(r.get("ok"), "hole: a second test starts on the daemon (%s)" % r)
st = wait_daemon(lambda: (lambda x: x.get("delivery", {}).get("in_flight") and x)(
    d.request({"cmd": "status"})), "hole: the pending report is being sent", timeout=10)
if st:
    k0 = st.get("tick", 0)
    st2 = wait_daemon(lambda: (lambda x: x.get("tick", 0) >= k0 + 90 and x)(
        d.request({"cmd": "status"})), "hole: ticks go on while the server does not answer",
        timeout=25)
    if st2:
        check(st2.get("delivery", {}).get("in_flight") is True,
              "hole: 90 ticks passed while the same transfer was still in flight")
d.request({"cmd": "abort"})
d.stop()
hole.close()

for s in servers:
    s.terminate()
    s.wait(timeout=10)
finish()
