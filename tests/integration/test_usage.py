"""The usage lines in README.md are the verb tables, both ways.

fracrig's verbs (daemon/main.c), fracsim's (sim/fracsim.c) and fracrigd's
socket commands (daemon/cmd.c) each live in one table; `fracrig --help` and
`fracsim help` print the tables and dispatch walks them.  Here every line
those print must stand, word for word, in a usage block of the README (a
fenced block whose every line starts `fracrig `, `fracrigd ` or
`fracsim `), every usage line of the README must be a row, every socket
command must be a request of the README's socket table and every request
there a command, and every fracrig verb must reach its handler (not
"unknown command")."""
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from common import FRACRIG, SRC, check, finish, fracrig, read  # noqa: E402

FRACSIM = os.environ.get("FRACSIM", os.path.join(SRC, "build", "sim", "fracsim"))
readme = read("README.md")


def usage_blocks(text):
    """The README's usage lines, per program."""
    out = {"fracrig": [], "fracsim": []}
    for block in re.findall(r"^```[a-z]*\n(.*?)^```", text, re.S | re.M):
        lines = [ln for ln in block.splitlines() if ln.strip()]
        if lines and all(re.match(r"(fracrig|fracrigd|fracsim) ", ln) for ln in lines):
            for ln in lines:
                prog = ln.split()[0]
                if prog in out:
                    out[prog].append(ln.strip())
    return out


def table_lines(stdout, prog):
    """The usage lines a help text prints ("  PROG VERB ARGS"), in order."""
    return [ln.strip() for ln in stdout.splitlines() if ln.startswith("  %s " % prog)]


def verb(line):
    return line.split()[1]


doc = usage_blocks(readme)

p = fracrig("--help")
check(p.returncode == 0, "fracrig --help: exit 0 (got %d)" % p.returncode)
rig = table_lines(p.stdout, "fracrig")
check(len(rig) >= 15, "fracrig --help prints the verb table (%d lines)" % len(rig))
s = subprocess.run([FRACSIM, "help"], cwd=SRC, capture_output=True, text=True, timeout=60)
check(s.returncode == 0, "fracsim help: exit 0 (got %d)" % s.returncode)
sim = table_lines(s.stdout, "fracsim")
check(len(sim) >= 5, "fracsim help prints the verb table (%d lines)" % len(sim))

for prog, rows in (("fracrig", rig), ("fracsim", sim)):
    check(len(set(map(verb, rows))) == len(rows), "%s: each verb is one row" % prog)
    for ln in rows:
        check(ln in doc[prog], "README documents `%s` as its table says it" % ln)
    for ln in doc[prog]:
        check(ln in rows, "README's `%s` is a row of %s's table" % (ln, prog))
    check(len(doc[prog]) == len(set(doc[prog])), "README lists each %s verb once" % prog)

# The usage message of a verb given bad arguments is its own row.
s = subprocess.run([FRACSIM, "run"], cwd=SRC, capture_output=True, text=True, timeout=60)
row = [ln for ln in sim if verb(ln) == "run"]
check(s.returncode == 2 and row and s.stderr.strip() == "usage: " + row[0],
      "fracsim run without a scene prints its row (%r)" % s.stderr)

# The socket's commands: `fracrig --help` prints them from the shared table;
# the README's socket table has the same requests, no more, no fewer.
sock = re.findall(r'^  (\{"cmd":"([a-z]+)".*\})$', p.stdout, re.M)
check(len(sock) >= 8, "fracrig --help lists fracrigd's socket commands (%d)" % len(sock))
section = readme.split("### The control socket", 1)[-1].split("\n### ", 1)[0]
documented = set(re.findall(r'`\{"cmd":"([a-z]+)"', section))
for req, name in sock:
    check("`%s`" % req in section, "README's socket table has the request %s" % req)
check(documented == {name for _, name in sock},
      "README's socket table and the command table agree: %s vs %s"
      % (sorted(documented), sorted(name for _, name in sock)))
# The client verbs that talk to fracrigd are socket commands by name.
for ln in rig:
    if "--socket PATH" in ln:
        check(verb(ln) in {name for _, name in sock},
              "fracrig %s sends a command of the socket's table" % verb(ln))

# Dispatch walks the same table: every verb reaches its handler, whose
# option parser refuses an option no verb has (exit 2, not "unknown
# command"); --help and --version take no options and exit 0.
for ln in rig:
    v = verb(ln)
    r = fracrig(v, "--no-such-option", timeout=60)
    check("unknown command" not in r.stderr and r.returncode in (0, 2),
          "fracrig %s is dispatched (exit %d: %s)" % (v, r.returncode, r.stderr.strip()[:120]))
# `VERB --help` (and -h) prints that verb's own row and exits 0: before, fracrig
# said "unknown option '--help'" and fracsim tried to open a scene "--help".
for prog, rows in (("fracrig", rig), ("fracsim", sim)):
    for ln in rows:
        v = verb(ln)
        if v in ("--help", "--version", "help"):
            continue
        for opt in ("--help", "-h"):
            if prog == "fracrig":
                r = fracrig(v, opt, timeout=60)
            else:
                r = subprocess.run([FRACSIM, v, opt], cwd=SRC, capture_output=True,
                                   text=True, timeout=60)
            first = r.stdout.splitlines()[0] if r.stdout else ""
            check(r.returncode == 0 and first == "usage: " + ln,
                  "%s %s %s: exit 0 and its row (exit %d: %r %r)"
                  % (prog, v, opt, r.returncode, first, r.stderr.strip()[:120]))
r = fracrig("frobnicate")
check(r.returncode == 2 and "unknown command 'frobnicate'" in r.stderr
      and table_lines(r.stderr, "fracrig") == rig,
      "an unknown verb: exit 2 and the same table on stderr")
# The --socket PATH VERB form goes through the same table.
r = fracrig("--socket", "/nonexistent/fracrigd.sock", "status", timeout=60)
check(r.returncode == 3 and "/nonexistent/fracrigd.sock" in r.stderr,
      "fracrig --socket PATH status: the status verb, no daemon there (exit %d)" % r.returncode)
print("fracrig: %d verbs, fracsim: %d verbs, socket: %d commands" % (len(rig), len(sim), len(sock)))
finish()
