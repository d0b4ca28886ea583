"""The install check covers what the tests import: every module imported by
a Python file under tests/ (or a Python script embedded in one, or in a
bench script) is either the standard library, one of the tests' own
helpers, or listed in .ci/install-deps's py_modules with its Debian
package, so `install-deps --check` fails at once for a missing one.  And
the check itself, run here, passes in the interpreter the tests run with."""
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from common import SRC, check, finish  # noqa: E402

deps = open(os.path.join(SRC, ".ci", "install-deps")).read()
listed = {m.split(".")[0] for m in re.findall(r'^\s*"([\w.]+):python3-[\w-]+"', deps, re.M)}
check({"jsonschema", "pymodbus", "serial"} <= listed,
      "install-deps lists jsonschema, pymodbus and serial (%s)" % sorted(listed))

local = set()
imported = {}
for root, _, files in os.walk(os.path.join(SRC, "tests")):
    for f in files:
        if f.endswith(".py"):
            local.add(f[:-3])
for root, _, files in os.walk(os.path.join(SRC, "tests")):
    for f in files:
        if not f.endswith((".py", ".sh")):
            continue
        path = os.path.join(root, f)
        for line in open(path, errors="replace"):
            m = re.match(r"^\s*(?:from\s+([\w.]+)\s+import|import\s+([\w., ]+))", line)
            if not m:
                continue
            names = [m.group(1)] if m.group(1) else [n.strip().split(" ")[0] for n in m.group(2).split(",")]
            for n in names:
                top = n.split(".")[0]
                if top:
                    imported.setdefault(top, os.path.relpath(path, SRC))
third = {m: p for m, p in imported.items()
         if m not in sys.stdlib_module_names and m not in local and m != "__future__"}
check(third != {}, "the scan finds the tests' third-party imports (%s)" % sorted(third))
for m, p in sorted(third.items()):
    check(m in listed, "%s (imported by %s) is in install-deps's py_modules with its package" % (m, p))

# The check, in this interpreter (meson's `python` option: the same rule).
env = dict(os.environ, PYTHON=sys.executable)
p = subprocess.run(["bash", os.path.join(SRC, ".ci", "install-deps"), "--check"], env=env,
                   capture_output=True, text=True, timeout=60)
check(p.returncode == 0 and sys.executable in p.stdout,
      "install-deps --check passes for the tests' Python %s (%d: %s %s)"
      % (sys.executable, p.returncode, p.stdout.strip(), p.stderr.strip()))
# and it names the packages when the modules are missing: the same Python
# without its site packages (-S), where only the standard library imports.
import tempfile  # noqa: E402
wrap = os.path.join(tempfile.mkdtemp(prefix="fracrig-it-"), "python-no-site")
with open(wrap, "w") as f:
    f.write('#!/bin/sh\nexec "%s" -S "$@"\n' % sys.executable)
os.chmod(wrap, 0o755)
p = subprocess.run(["bash", os.path.join(SRC, ".ci", "install-deps"), "--check"],
                   env=dict(os.environ, PYTHON=wrap), capture_output=True, text=True, timeout=60)
check(p.returncode != 0 and "cannot import" in p.stderr and "python3-pymodbus" in p.stderr
      and "python3-jsonschema" in p.stderr and "apt-get install" in p.stderr,
      "install-deps --check fails without the modules, naming the packages to install (%d: %s)"
      % (p.returncode, p.stderr.strip()))
finish()
