"""fracsim bench cell on a tiny RVE (5 d50 square): the JSON carries the
domain, its reason and the pack's figures; a second run with the same cache
directory loads the pack from it (a hit) and reports the same grains; bad
options are one-line errors with exit 2.  Timings are printed, never
asserted."""
import json
import os
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from common import SRC, check, finish  # noqa: E402

FRACSIM = os.environ.get("FRACSIM", os.path.join(SRC, "build", "sim", "fracsim"))


def bench(*args):
    # the default cache too is the test's own: a refusal that regressed
    # must not leave packs in the user's ~/.cache
    env = dict(os.environ, OMP_WAIT_POLICY="PASSIVE", XDG_CACHE_HOME=cache)
    return subprocess.run([FRACSIM, "bench", "cell", *args], cwd=SRC, capture_output=True,
                          text=True, timeout=300, env=env)


cache = tempfile.mkdtemp(prefix="fracrig-bench-cell-")
try:
    runs = []
    for k in range(2):
        p = bench("--domain", "rve", "--rve", "5", "--pack-only", "--cache", cache, "--json")
        check(p.returncode == 0, "bench cell exits 0 (%s)" % p.stderr.strip())
        runs.append(json.loads(p.stdout) if p.returncode == 0 else {})
    a, b = runs
    print("# %s grains, pack %.3g s (CPU %.3g s), %s sweeps" % (
        a.get("grains"), a.get("pack_seconds", 0), a.get("pack_cpu_seconds", 0),
        a.get("pack_sweeps")))
    check(a.get("domain") == "rve" and "homogeneous" in a.get("why", ""),
          "the domain and why it was taken: %r" % a.get("why"))
    # 0.64 of (5 x 0.6375 mm)^2 x 4 mm in grains of pi/6 E[d^3] = 0.151 mm3: 172
    check(150 <= a.get("grains", 0) <= 195, "grain count %s" % a.get("grains"))
    check(a.get("pack_cache_hit") is False and b.get("pack_cache_hit") is True,
          "first run builds, second loads from the cache")
    check(a.get("grains") == b.get("grains") and a.get("pack_sweeps") == b.get("pack_sweeps"),
          "the cached pack is the same pack")
    check(len([f for f in os.listdir(cache) if f.startswith("pack-")]) == 1,
          "one pack file in the cache")
finally:
    shutil.rmtree(cache, ignore_errors=True)

for bad, word in [(["--domain", "tiles"], "--domain"),
                  (["--rve", "-3"], "--rve"),
                  (["--rve", "4", "--pack-only"], "rve_size"),
                  (["--threads", "1.5"], "--threads"),
                  (["--bogus", "1"], "--bogus"),
                  (["--threads"], "--threads")]:
    e = bench(*bad)
    check(e.returncode in (1, 2), "%s: non-zero exit (got %d)" % (" ".join(bad), e.returncode))
    check(len(e.stderr.strip().splitlines()) == 1 and word in e.stderr,
          "%s: one line naming %s: %r" % (" ".join(bad), word, e.stderr))
finish()
