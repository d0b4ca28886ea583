"""A simulated test is reproducible from its database alone: the scene it
ran on (its file and its base) is stored with it, so editing the scene
files after the run changes neither its reports (JSON, CSV, HTML, byte for
byte apart from the time they were made) nor its replay.  A database from
before the scene was stored still reports, and says the scene was read
from disk."""
import hashlib
import os
import re
import shutil
import sqlite3
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from common import check, finish, fracrig, tmpdir  # noqa: E402
from common import SRC, recipe, rig_config  # noqa: E402

work = tmpdir()
scenes = os.path.join(work, "scenes")
os.mkdir(scenes)
shutil.copy(os.path.join(SRC, "etc", "scenes", "paper.ini"), scenes)
own = os.path.join(scenes, "sample.ini")
with open(own, "w") as f:
    f.write("[scene]\nbase = paper.ini\n\n[rock]\nucs = 15 MPa\n")
conf = rig_config(work)
with open(conf) as f:
    text = f.read()
with open(conf, "w") as f:
    f.write(text.replace("scene = %s/etc/scenes/paper.ini" % SRC, "scene = %s" % own))
rec = recipe(work, hold="5 min")
dbp = os.path.join(work, "d.db")

p = fracrig("run", rec, "--config", conf, "-q")
check(p.returncode == 0, "the simulated test completes (%d: %s)" % (p.returncode, p.stderr.strip()))

con = sqlite3.connect(dbp)
stored, digest = con.execute("SELECT scene_text, scene_hash FROM test WHERE id = 1").fetchone()
con.close()
base_text = open(os.path.join(scenes, "paper.ini")).read()
own_text = open(own).read()
check(stored is not None and own_text in stored and base_text in stored,
      "the test row holds the scene's text and its base's, verbatim")
check(stored is not None and stored.index(own_text) < stored.index(base_text),
      "the scene's own part comes first")


def fnv1a64(s):
    h = 0xcbf29ce484222325
    for b in s.encode():
        h = ((h ^ b) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    return "%016x" % h


check(digest == fnv1a64(stored or ""), "scene_hash is the 64-bit FNV-1a of the stored text (%s)" % digest)
# Reports read a copy taken now: a replay records events in the database.
rdb = os.path.join(work, "report.db")
shutil.copy(dbp, rdb)

STAMP = re.compile(r"\d{4}-\d\d-\d\d[T ]\d\d:\d\d:\d\d(\.\d+)?Z?")


def reports(tag):
    """JSON, CSV and HTML of test 1, with the time they were made blanked."""
    out = {}
    for fmt in ("json", "csv", "html"):
        path = os.path.join(work, "%s.%s" % (tag, fmt))
        p = fracrig("report", "1", "--db", rdb, "--format", fmt, "-o", path)
        check(p.returncode == 0, "report --format %s (%s): exit 0 (%s)" % (fmt, tag, p.stderr.strip()))
        with open(path) as f:
            out[fmt] = STAMP.sub("<time>", f.read()) if os.path.exists(path) else ""
    return out


before = reports("before")
check("re-computed from scene" in before["html"], "the HTML report has the model's re-computation")
p = fracrig("replay", "1", "--config", conf, "--reduce-only")
replay_before = p.stdout
check(p.returncode == 0 and "3 identical to the last digit" in p.stdout, "replay --reduce-only before the edit")

# Edit both files: the sample's rock and the base's proppant and rock.
with open(own, "w") as f:
    f.write("[scene]\nbase = paper.ini\n\n[rock]\nucs = 60 MPa\n")
with open(os.path.join(scenes, "paper.ini"), "w") as f:
    f.write(base_text.replace("modulus = 2000 MPa", "modulus = 900 MPa")
            .replace("permeability = 850 D", "permeability = 300 D"))

after = reports("after")
for fmt in ("json", "csv", "html"):
    check(after[fmt] == before[fmt], "%s report identical after the scene files were edited" % fmt)
check("UCS 15 MPa" in after["html"], "the HTML's rock UCS is the stored one (15 MPa), not the edited 60 MPa")
p = fracrig("replay", "1", "--config", conf, "--reduce-only")
check(p.returncode == 0 and p.stdout == replay_before, "replay --reduce-only identical after the edit")
p = fracrig("replay", "1", "--config", conf)
check(p.returncode == 0 and "3 of 3 results identical" in p.stdout,
      "replay (re-drive) after the edit: 3 of 3 results identical (%s %s)" % (p.stdout, p.stderr))

# A database from before migration 006: no stored scene.
con = sqlite3.connect(rdb)
con.execute("UPDATE test SET scene_text = NULL, scene_hash = NULL WHERE id = 1")
con.commit()
con.close()
old = reports("old")
check("as the file reads now" in old["html"] and "holds no copy of the scene" in old["html"],
      "without a stored scene the HTML report says the scene was read from disk")
check("UCS 60 MPa" in old["html"], "... and shows what the file says now")
check(old["html"] != before["html"], "... which differs from the stored scene's report (the edit mattered)")
check(old["csv"] != "" and old["json"] != "", "an old database still gives JSON and CSV reports")
finish()
