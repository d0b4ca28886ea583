"""The repository is self-contained: no tracked file cites a design document
that lives outside it, and every section that a file cites from
sim/PHYSICS.md exists there.

The design notes the project started from lived next to the repository,
not in it; a reader of a clone could not follow a reference to them.  What
a reader needs of them is now sim/PHYSICS.md (the physics) and the README's
"Layout" (the design map).  This test keeps it that way.

Standard library only (and tests/common).  The forbidden names are assembled from pieces so
that this file does not cite them itself."""
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from common import SRC, check, finish  # noqa: E402

PHYSICS = "sim/PHYSICS.md"

_MD = r"\.md"
# (pattern, what it is) -- a hit in any tracked file is a failure.
FORBIDDEN = [
    (re.compile("DESIGN" + _MD), "the outside design map (use the README's Layout)"),
    (re.compile("STYLE" + _MD), "the outside style guide"),
    (re.compile(r"(?<!sim/)PHYSICS" + _MD), "a physics file other than " + PHYSICS),
    (re.compile("shared" + "/"), "the outside shared folder"),
    (re.compile("reference" + "/paper"), "the paper by path (cite it by title)"),
]

# "sim/PHYSICS.md §4", "sim/PHYSICS.md §4, §7", "sim/PHYSICS.md §1.6", with
# comment leaders (" * ", "; ", "# ") allowed where a line wraps.
CITE = re.compile(r"sim/PHYSICS" + _MD + r"[\s*;#/,(]*((?:§\d+(?:\.\d+)?(?:\s*(?:,|and)\s*)?)+)")
SECTION = re.compile(r"§(\d+)(?:\.(\d+))?")

SKIP_DIRS = {".git", "subprojects", "__pycache__"}

def tracked_files():
    """git ls-files when the tree is a checkout; otherwise a walk of the
    source tree that skips build directories (any folder holding
    meson-private, or named build*)."""
    try:
        p = subprocess.run(["git", "ls-files", "-z"], cwd=SRC, capture_output=True,
                           timeout=60)
        if p.returncode == 0 and p.stdout:
            return [f for f in p.stdout.decode().split("\0") if f]
    except (OSError, subprocess.SubprocessError):
        pass
    out = []
    for root, dirs, files in os.walk(SRC):
        dirs[:] = [d for d in dirs if d not in SKIP_DIRS and not d.startswith("build")
                   and not os.path.isdir(os.path.join(root, d, "meson-private"))]
        for f in files:
            out.append(os.path.relpath(os.path.join(root, f), SRC))
    return sorted(out)


def read_text(rel):
    try:
        with open(os.path.join(SRC, rel), "rb") as fh:
            return fh.read().decode("utf-8")
    except (OSError, UnicodeDecodeError):
        return None              # gone from the work tree, or binary


def sections(physics_text):
    """{N: set of item numbers M} for the '## N. ' headings and the 'M. '
    numbered items under each."""
    out, cur = {}, None
    for line in physics_text.splitlines():
        m = re.match(r"^## (\d+)\. ", line)
        if m:
            cur = int(m.group(1))
            out[cur] = set()
            continue
        m = re.match(r"^(\d+)\. ", line)
        if m and cur is not None:
            out[cur].add(int(m.group(1)))
    return out


def forbidden_hits(text):
    hits = []
    for n, line in enumerate(text.splitlines(), 1):
        for pat, what in FORBIDDEN:
            m = pat.search(line)
            if m:
                hits.append((n, m.group(0), what))
    return hits


def bad_citations(text, secs):
    bad = []
    for m in CITE.finditer(text):
        line = text.count("\n", 0, m.start()) + 1
        for s in SECTION.finditer(m.group(1)):
            n, item = int(s.group(1)), s.group(2)
            if n not in secs:
                bad.append((line, s.group(0), "no heading '## %d.'" % n))
            elif item is not None and int(item) not in secs[n]:
                bad.append((line, s.group(0), "no item %s. under '## %d.'" % (item, n)))
    return bad


physics = read_text(PHYSICS)
check(physics is not None, PHYSICS + " exists and is UTF-8 text")
physics = physics or ""
secs = sections(physics)

# The physics file keeps the numbering every reference relies on.
check(sorted(secs) == list(range(1, 9)),
      "%s has the sections 1..8 (got %s)" % (PHYSICS, sorted(secs)))
check(secs.get(1) == set(range(1, 8)),
      "%s section 1 has the readings 1..7 (got %s)" % (PHYSICS, sorted(secs.get(1, ()))))
check("Hydraulic Fracture Conductivity Loss Mechanisms for Unconsolidated Sands" in
      " ".join(physics.split()), PHYSICS + " names the paper by its title")
for v in range(1, 8):
    check(re.search(r"^\| V%d \|" % v, physics, re.M) is not None,
          "%s tabulates target V%d" % (PHYSICS, v))

# The scanners see what they must (so a pass below means something).
check(forbidden_hits("see " + "DESIGN" + ".md") != [], "a design-map citation is caught")
check(forbidden_hits("(" + "PHYSICS" + ".md §3)") != [], "a bare physics citation is caught")
check(forbidden_hits("(" + PHYSICS + " §3)") == [], "the in-tree physics file is allowed")
check(forbidden_hits("../" + "shared" + "/x") != [], "the shared folder is caught")
check(bad_citations("(" + PHYSICS + " §9)", secs) != [], "a missing section is caught")
check(bad_citations("(" + PHYSICS + " §1.9)", secs) != [], "a missing item is caught")
check(bad_citations("(" + PHYSICS + "\n * §4, §7)", secs) == [],
      "a wrapped list of existing sections passes")
check(bad_citations("(" + PHYSICS + " §4, §9)", secs) != [],
      "every section of a list is checked")

files = tracked_files()
check(len(files) > 50, "found the tree's files (%d)" % len(files))
check(PHYSICS in files, PHYSICS + " is tracked")
ncite = 0
for rel in files:
    text = read_text(rel)
    if text is None:
        continue
    for line, hit, what in forbidden_hits(text):
        check(False, "%s:%d: cites '%s': %s" % (rel, line, hit, what))
    for line, hit, what in bad_citations(text, secs):
        check(False, "%s:%d: cites %s %s: %s" % (rel, line, PHYSICS, hit, what))
    ncite += len(CITE.findall(text))
check(ncite > 20, "the tree cites %s sections (%d citations seen)" % (PHYSICS, ncite))

finish()
