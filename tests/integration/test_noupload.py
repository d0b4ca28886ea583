"""A build without libcurl (-Dcurl=disabled; registered only there, where
integration/upload is not): a rig config with an [upload] url is refused by
`fracrig run` and by `fracrigd -n` with a one-line message naming the file,
the line and the missing support (the URL's credentials not shown), and
nothing is written; without [upload] a test runs as usual, `fracrig outbox`
lists, and `export` and `outbox --send` say the build has no upload support
(exit 2)."""
import os
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from common import check, finish, fracrig  # noqa: E402
from common import FRACRIGD, recipe, rig_config  # noqa: E402
from common import tmpdir  # noqa: E402

NOSUPPORT = "this build has no upload support (configured with -Dcurl=disabled"
work = tmpdir()
rec = recipe(work)
plain = rig_config(work)
with open(plain) as f:
    text = f.read()
check("[upload]" not in text, "etc/fracrig.conf has no [upload] section")
up = os.path.join(work, "up.conf")
with open(up, "w") as f:
    f.write(text + "\n[upload]\nurl = http://lims:s3cret@127.0.0.1:9/reports?key=k3y\n")
url_line = (text + "\n[upload]\n").count("\n") + 1

dbp = os.path.join(work, "d.db")
p = fracrig("run", rec, "--config", up, "--db", dbp, "-q")
msg = "%s:%d: [upload] url: %s" % (up, url_line, NOSUPPORT)
check(p.returncode == 2, "run with [upload] url: exit 2 (got %d)" % p.returncode)
check(msg in p.stderr and len(p.stderr.strip().splitlines()) == 1,
      "run with [upload] url: one line naming file:line (%r)" % p.stderr)
check("s3cret" not in p.stderr + p.stdout and "k3y" not in p.stderr + p.stdout,
      "the URL's credentials are not shown")
check(not os.path.exists(dbp), "refused before anything is written (no %s)" % dbp)

p = subprocess.run([FRACRIGD, "-c", up, "-n"], capture_output=True, text=True, timeout=30)
check(p.returncode == 2 and msg in p.stderr and "configuration OK" not in p.stdout,
      "fracrigd -n with [upload] url: refused, exit 2 (got %d: %r)" % (p.returncode, p.stderr))
p = subprocess.run([FRACRIGD, "-c", plain, "-n"], capture_output=True, text=True, timeout=30)
check(p.returncode == 0 and "configuration OK" in p.stdout,
      "fracrigd -n without [upload]: configuration OK (got %d: %r)" % (p.returncode, p.stderr))

p = fracrig("run", rec, "--config", plain, "--db", dbp, "--reports", os.path.join(work, "r"), "-q")
check(p.returncode == 0, "run without [upload]: exit 0 (%s)" % p.stderr.strip())
for args, verb in ((["export", "1", "--to", "http://127.0.0.1:9/"], "export"),
                   (["outbox", "--send"], "outbox --send")):
    p = fracrig(*args, "--config", plain, "--db", dbp)
    check(p.returncode == 2, "%s: exit 2 (got %d)" % (verb, p.returncode))
    check(p.stderr.startswith("fracrig: %s: %s" % (verb, NOSUPPORT)) or
          ("%s: %s" % (verb, NOSUPPORT)) in p.stderr.splitlines()[0],
          "%s: says the build has no upload support (%r)" % (verb, p.stderr[:200]))
p = fracrig("outbox", "--config", plain, "--db", dbp)
check(p.returncode == 0 and "idempotency key" in p.stdout,
      "outbox (listing) works without upload support (got %d: %r)" % (p.returncode, p.stderr))
finish()
