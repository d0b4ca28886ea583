"""The command line against a hostile file system and hostile data:
`tests` and `report` on a database nobody may write; `tests` with control
bytes in a test's name; a report file that cannot be written (the CLI and
the database then agree: completed, files missing); a database that runs
out of room (the test is recorded aborted, not left running)."""
import json
import os
import resource
import shutil
import signal
import sqlite3
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from common import FRACRIG, SRC, check, db, finish, fracrig, tmpdir  # noqa: E402

RECIPE = "etc/recipes/baseline-3-27.ini"
work = tmpdir()


def run(name, *extra, **kw):
    dbp = os.path.join(work, name + ".db")
    p = fracrig("run", RECIPE, "--db", dbp, "--reports", os.path.join(work, name + "-rep"), "-q",
                *extra, **kw)
    return dbp, p


def test_row(dbp):
    with db(dbp) as con:
        return dict(con.execute("SELECT * FROM test ORDER BY id DESC LIMIT 1").fetchone())


dbp, p = run("base")
check(p.returncode == 0, "a baseline run (%d: %s)" % (p.returncode, p.stderr.strip()))

# --- a read-only database: tests and report still work --------------------
ro = os.path.join(work, "ro")
os.makedirs(ro)
shutil.copy(dbp, os.path.join(ro, "r.db"))
rdb = os.path.join(ro, "r.db")
os.chmod(rdb, 0o444)
os.chmod(ro, 0o555)
os.chmod(work, 0o755)
as_other = {}
if os.geteuid() == 0:
    # root writes through any mode: read as nobody, who cannot write the
    # file or create its -shm beside it
    def drop():
        os.setgid(65534)
        os.setuid(65534)
    as_other = {"preexec_fn": drop}


def fr_ro(*args):
    return subprocess.run([FRACRIG, *args], cwd=SRC, capture_output=True, text=True,
                          timeout=120, **as_other)


before = open(rdb, "rb").read()
p = fr_ro("tests", "--db", rdb)
check(p.returncode == 0 and "completed" in p.stdout,
      "tests on a read-only database lists the test (%d: %s)" % (p.returncode, p.stderr.strip()))
p = fr_ro("report", "1", "--db", rdb, "--format", "json")
ok = p.returncode == 0
try:
    ok = ok and json.loads(p.stdout)["test"]["status"] == "completed"
except (ValueError, KeyError):
    ok = False
check(ok, "report on a read-only database prints the JSON report (%d: %s)"
      % (p.returncode, p.stderr.strip()))
p = fr_ro("report", "1", "--db", rdb, "--format", "csv")
check(p.returncode == 0 and p.stdout.count("\n") > 3, "report --format csv on a read-only database")
check(open(rdb, "rb").read() == before, "the read-only database is unchanged byte for byte")
check(sorted(os.listdir(ro)) == ["r.db"], "nothing was created beside it (%s)" % os.listdir(ro))
os.chmod(ro, 0o755)

# --- control bytes in a name are escaped --------------------------------
edb = os.path.join(work, "esc.db")
shutil.copy(dbp, edb)
evil = "evil\x1b]0;pwned\x07\x1b[2J\rfake\nline\x9b31m\\ok \u00b5m"
with sqlite3.connect(edb) as con:
    con.execute("UPDATE test SET name = ? WHERE id = 1", (evil,))
p = fracrig("tests", "--db", edb)
out = p.stdout
check(p.returncode == 0, "tests with a hostile name exits 0")
check(not any(c in out for c in "\x1b\x07\r\x9b"), "no control byte reaches the output (%r)" % out)
check(out.count("\n") == 2, "one header line and one line per test (%r)" % out)
check("evil\\x1b]0;pwned\\x07\\x1b[2J\\x0dfake\\x0aline\\xc2\\x9b31m\\\\ok \u00b5m" in out,
      "the name is shown escaped, printable UTF-8 kept (%r)" % out)

# --- a report file that cannot be written ---------------------------------
rep = os.path.join(work, "full-rep")
os.makedirs(os.path.join(rep, "test-1.json"))      # rename onto a directory fails
fdb = os.path.join(work, "full.db")
p = fracrig("run", RECIPE, "--db", fdb, "--reports", rep, "-q")
t = test_row(fdb)
check(p.returncode != 0, "run exits non-zero when its reports cannot be written (%d)" % p.returncode)
check(t["status"] == "completed", "the database says completed (%s)" % t["status"])
check("recorded as completed" in p.stderr and "not completed" not in p.stderr and
      "reports were not written" in p.stderr,
      "the CLI says completed, reports not written (%s)" % p.stderr.strip())
with db(fdb) as con:
    ev = con.execute("SELECT level, msg FROM event WHERE kind = 'report'").fetchall()
check(len(ev) == 1 and ev[0][0] == "alarm" and "test-1.json" in ev[0][1],
      "an alarm event records the missing reports (%s)" % [tuple(e) for e in ev])
p = fracrig("report", "1", "--db", fdb, "--format", "json", "-o", os.path.join(work, "again.json"))
check(p.returncode == 0 and os.path.getsize(os.path.join(work, "again.json")) > 1000,
      "the report can be written again by hand")

# --- a database that runs out of room -------------------------------------
LIMIT = 600 * 1024


def limit():
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (LIMIT, LIMIT))


ldb, p = run("limit", preexec_fn=limit)
t = test_row(ldb)
check(p.returncode != 0, "run exits non-zero when the database fills up (%d)" % p.returncode)
check(t["status"] == "aborted", "the test is recorded aborted, not left running (%s)" % t["status"])
check("database" in (t["reason"] or ""), "its reason names the database (%s)" % t["reason"])
check("recorded as aborted" in p.stderr and "could not be written" in p.stderr,
      "the CLI says what happened (%s)" % p.stderr.strip())
with db(ldb) as con:
    check(con.execute("PRAGMA integrity_check").fetchone()[0] == "ok", "the database is intact")
finish()
