"""fracsim bench accuracy --quick: the CSV parses with every column; the
Pareto marks are the ones the errors and times give (recomputed here, per
scene and quantity); the errors fall as the continuum grid refines; the
three goals are printed, each with PASS or MISS; the plot program draws the
CSV; a scene with fidelity = auto and a tolerance runs and names its choice.
Bad options are one-line errors with exit 2.  --only SCENES with --csv
replaces those scenes' rows of the file and keeps the others.  The keys the
cfd-dem ladders step reach the tier: [grains] points (the point-in-cell
count) converges to the exact overlap, [grains] smooth (the filtered
fraction) lets cells below 2 d32, and [fines] seed draws another parcel
stream, the same one for the same seed.  Timings are printed, never asserted."""
import csv
import io
import math
import os
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from common import SRC, check, finish  # noqa: E402

FRACSIM = os.environ.get("FRACSIM", os.path.join(SRC, "build", "sim", "fracsim"))
PLOT = os.path.join(os.path.dirname(FRACSIM), "..", "tests", "bench", "accuracy_plot")
COLS = ["scene", "tier", "knob", "value", "settings", "reference_kind", "reference",
        "repeats", "cpu_s", "cpu_ms_per_stage", "wall_s", "peak_rss_kb",
        "conductivity_um2cm", "front_frac", "embedment_um",
        "err_conductivity_pct", "err_front_pct", "err_embedment_pct",
        "pareto_conductivity", "pareto_front", "pareto_embedment", "cpu_q1_s", "cpu_q3_s",
        "status"]
Q = ["conductivity", "front", "embedment"]


def fracsim(*args, timeout=300):
    return subprocess.run([FRACSIM, *args], cwd=SRC, capture_output=True, text=True,
                          timeout=timeout)


def num(s):
    return float(s) if s != "" else math.nan


work = tempfile.mkdtemp(prefix="fracrig-bench-acc-")
out = os.path.join(work, "acc.csv")
p = fracsim("bench", "accuracy", "--quick", "--repeats", "1", "--csv", out)
check(p.returncode == 0, "bench accuracy --quick exits 0 (%s)" % p.stderr.strip()[-300:])
print("# " + (p.stdout.strip().splitlines() or [""])[-1])
rows = []
if os.path.exists(out):
    with open(out, newline="") as f:
        r = csv.reader(f)
        head = next(r)
        check(head == COLS, "the CSV's columns: %r" % head)
        rows = [dict(zip(head, x)) for x in r]
check(len(rows) >= 20, "%d rows" % len(rows))
check(not os.path.exists(out + ".tmp"), "no temporary file left")
for x in rows:
    check(x["status"] == "ok", "%s %s %s: %s" % (x["scene"], x["tier"], x["settings"],
                                                 x["status"]))
    check(float(x["cpu_s"]) > 0 and int(x["peak_rss_kb"]) > 0,
          "%s %s: a time and a peak memory" % (x["scene"], x["settings"]))
    # the median of one run's time lies between its quartiles
    check(float(x["cpu_q1_s"]) <= float(x["cpu_s"]) <= float(x["cpu_q3_s"]),
          "%s %s: q1 <= median <= q3" % (x["scene"], x["settings"]))

# each scene has one reference row (error 0, named in every other row)
scenes = sorted({x["scene"] for x in rows})
check(scenes == ["acc-herzig.ini", "acc-transient.ini", "acc-unsat.ini"],
      "the quick scenes: %r" % scenes)
for s in scenes:
    refs = [x for x in rows if x["scene"] == s and x["reference_kind"] == "self"]
    check(len(refs) == 1, "%s: one reference row" % s)
    if refs:
        name = refs[0]["tier"] + " " + refs[0]["settings"]
        check(all(x["reference"] == name for x in rows if x["scene"] == s),
              "%s: every row names the reference %s" % (s, name))

# the Pareto marks, recomputed: on the front iff no other measured rung of
# the scene is at least as fast and as close, and better in one
for q in Q:
    for x in rows:
        e, t = num(x["err_%s_pct" % q]), float(x["cpu_s"])
        cand = x["reference_kind"] != "self" and not math.isnan(e)
        beaten = any(y is not x and y["scene"] == x["scene"] and y["reference_kind"] != "self"
                     and not math.isnan(num(y["err_%s_pct" % q]))
                     and float(y["cpu_s"]) <= t and num(y["err_%s_pct" % q]) <= e
                     and (float(y["cpu_s"]) < t or num(y["err_%s_pct" % q]) < e)
                     for y in rows)
        want = "1" if cand and not beaten else "0"
        check(x["pareto_%s" % q] == want, "%s %s %s: pareto_%s %s, expected %s" % (
            x["scene"], x["tier"], x["settings"], q, x["pareto_%s" % q], want))

# errors fall as the continuum grid refines: the front (first order,
# upwind) at every step, the conductivity from the coarsest to the finest
for s in scenes:
    lad = sorted((float(x["value"]), x) for x in rows if x["scene"] == s
                 and x["tier"] == "continuum" and x["knob"] == "cells")
    check(len(lad) >= 4, "%s: a continuum cells ladder" % s)
    ef = [num(x["err_front_pct"]) for _, x in lad]
    ek = [num(x["err_conductivity_pct"]) for _, x in lad]
    check(all(b < a for a, b in zip(ef, ef[1:])), "%s: front error falls: %r" % (s, ef))
    check(ek[-1] < 0.5 * ek[0], "%s: conductivity error falls: %r" % (s, ek))
    # halving the cells halves the front's error, near enough (order ~1)
    if len(ef) >= 2 and ef[-1] > 0:
        order = math.log(ef[-2] / ef[-1]) / math.log(2)
        check(0.7 < order < 1.5, "%s: the front's observed order %.2f" % (s, order))
for g in (1, 2, 3):
    line = [ln for ln in p.stdout.splitlines() if ln.startswith("  goal %d: " % g)
            or ln.startswith("goal %d:" % g)]
    check(len(line) >= 1, "goal %d is printed" % g)
check("goal 1: PASS" in p.stdout or "goal 1: MISS" in p.stdout, "goal 1 says PASS or MISS")
check("goal 2: PASS" in p.stdout or "goal 2: MISS" in p.stdout, "goal 2 says PASS or MISS")

# the plot, from this CSV, with the project's SVG code
if os.path.exists(PLOT) and os.path.exists(out):
    svg = os.path.join(work, "acc.svg")
    pl = subprocess.run([PLOT, out, svg], capture_output=True, text=True, timeout=60)
    check(pl.returncode == 0, "accuracy_plot exits 0 (%s)" % pl.stderr.strip())
    text = open(svg).read() if os.path.exists(svg) else ""
    check(text.startswith("<svg") and 'class="plot"' in text, "an SVG plot")
    check('data-name="continuum: front"' in text, "a continuum front series")
    bad = subprocess.run([PLOT, os.path.join(work, "none.csv"), svg], capture_output=True,
                         text=True, timeout=60)
    check(bad.returncode == 1 and len(bad.stderr.strip().splitlines()) == 1,
          "a missing CSV: one line, exit 1 (%r)" % bad.stderr)

# a scene asking for auto at a tolerance: run names the choice
scene = os.path.join(work, "auto.ini")
with open(scene, "w") as f:
    f.write("[scene]\nbase = %s\n\n[numerics]\nfidelity = auto\ntolerance = 2 %%\n"
            % os.path.join(SRC, "etc", "scenes", "acc-herzig.ini"))
r = fracsim("run", scene, "--explain")
if r.returncode == 0:
    check("fidelity auto (tolerance 2 % for conductivity, front, embedment)" in r.stdout,
          "--explain names auto's choice: %r" % r.stdout[:300])
    check("from tests/bench/results/accuracy.csv" in r.stdout, "and the table it came from")
else:
    # a table with no rung under 2 % (an empty one before the first bench):
    # one line naming the key
    check(len(r.stderr.strip().splitlines()) == 1 and "[numerics] tolerance" in r.stderr,
          "auto's refusal is one line naming the key: %r" % r.stderr)

for bad, word in [(["--repeats", "0"], "--repeats"), (["--repeats", "x"], "--repeats"),
                  (["--bogus"], "--bogus"), (["--csv"], "--csv")]:
    e = fracsim("bench", "accuracy", *bad)
    check(e.returncode == 2, "%s: exit 2 (got %d)" % (" ".join(bad), e.returncode))
    check(len(e.stderr.strip().splitlines()) == 1 and word in e.stderr,
          "%s: one line naming %s: %r" % (" ".join(bad), word, e.stderr))
e = fracsim("bench", "accuracy", "--quick", "--repeats", "1", "--csv",
            os.path.join(work, "no", "such", "dir.csv"))
check(e.returncode == 1 and "--csv" in e.stderr, "an unwritable --csv: exit 1 naming it")

# --only SCENES with --csv: those scenes' rungs run, and their rows replace
# the same scenes' rows of the file, every other row kept as it was
if os.path.exists(out):
    keep = os.path.join(work, "merge.csv")
    shutil.copy(out, keep)
    with open(out) as f:
        before = f.read().splitlines()
    o = fracsim("bench", "accuracy", "--quick", "--repeats", "1", "--only", "acc-unsat",
                "--csv", keep)
    check(o.returncode == 0, "--only acc-unsat exits 0 (%s)" % o.stderr.strip()[-300:])
    with open(keep) as f:
        after = f.read().splitlines()
    check(len(after) == len(before), "--only: as many rows as before (%d, %d)"
          % (len(after), len(before)))
    check([x for x in after if not x.startswith("acc-unsat.ini,")]
          == [x for x in before if not x.startswith("acc-unsat.ini,")],
          "--only: the other scenes' rows are the file's, line for line")
    check(any(x.startswith("acc-unsat.ini,") for x in after), "--only: the scene's rows")
    check("acc-herzig.ini" not in o.stdout.split("the goals on")[0],
          "--only: the other scenes are not run")
    e = fracsim("bench", "accuracy", "--only", "acc-nosuch", "--csv", os.path.join(work, "n.csv"))
    check(e.returncode == 2 and len(e.stderr.strip().splitlines()) == 1
          and "acc-nosuch" in e.stderr, "--only with no such scene: one line, exit 2: %r"
          % e.stderr)
    check(not os.path.exists(os.path.join(work, "n.csv.tmp")), "and no temporary file left")

# under mpirun -np 2 the rungs spread over the ranks, and every column but
# the timings (and the Pareto marks, which follow them) is the serial run's
MPIRUN = shutil.which("mpirun")
if os.environ.get("FRACRIG_MPI") == "1" and MPIRUN is not None and rows:
    env = dict(os.environ, FRACSIM_PAR_TRACE="1",
               OMPI_MCA_btl_vader_single_copy_mechanism="none")
    # OpenMPI's plugins leave allocations LeakSanitizer cannot suppress by name
    env["ASAN_OPTIONS"] = env.get("ASAN_OPTIONS", "") + ":detect_leaks=0"
    for k in [k for k in env if k.startswith(("OMPI_COMM_WORLD", "PMIX_", "PMI_"))]:
        del env[k]
    mout = os.path.join(work, "mpi.csv")
    args = [MPIRUN, "-np", "2", "--oversubscribe"]
    if os.geteuid() == 0:
        args.append("--allow-run-as-root")
    mp = subprocess.run(args + [FRACSIM, "bench", "accuracy", "--quick", "--repeats", "1",
                                "--csv", mout], cwd=SRC, capture_output=True, text=True,
                        timeout=300, env=env)
    check(mp.returncode == 0, "mpirun -np 2 bench accuracy exits 0 (%s)" % mp.stderr[-300:])
    check("on rank 1 of 2" in mp.stderr, "rank 1 ran rungs")
    timing = {"repeats", "cpu_s", "cpu_ms_per_stage", "wall_s", "peak_rss_kb",
              "cpu_q1_s", "cpu_q3_s", "pareto_conductivity", "pareto_front",
              "pareto_embedment"}
    if os.path.exists(mout):
        with open(mout, newline="") as f:
            mrows = list(csv.DictReader(f))
        same = len(mrows) == len(rows) and all(
            {k: v for k, v in a.items() if k not in timing}
            == {k: v for k, v in b.items() if k not in timing} for a, b in zip(mrows, rows))
        check(same, "mpirun -np 2: the serial rows, every column but the timings")
else:
    print("# mpirun not run (no MPI in this build, or no mpirun on PATH)")
# the cfd-dem ladders' keys on a small RVE (5 d50, one stage; about a
# second of CPU in all, the pack made once in a private cache)
cenv = dict(os.environ, XDG_CACHE_HOME=os.path.join(work, "cache"))


def sweep(base, extra, vary):
    path = os.path.join(work, "small.ini")
    with open(path, "w") as f:
        f.write("[scene]\nbase = %s\n\n[grains]\nrve = 5\n%s" % (
            os.path.join(SRC, "etc", "scenes", base), extra))
    r = subprocess.run([FRACSIM, "sweep", path, "--vary", vary, "--csv", "--stages",
                        "--fidelity", "cfd-dem"], cwd=SRC, capture_output=True, text=True,
                       timeout=300, env=cenv)
    check(r.returncode == 0, "sweep %s exits 0 (%s)" % (vary, r.stderr.strip()[-300:]))
    return list(csv.DictReader(io.StringIO(r.stdout)))


pt = sweep("acc-grains.ini", "\n[schedule]\nstress = 10 MPa\n", "grains.points=0,8,512")
if len(pt) == 3:
    k0, k8, k512 = (float(x["conductivity_um2cm"]) for x in pt)
    e8, e512 = abs(k8 / k0 - 1), abs(k512 / k0 - 1)
    print("# points: kw %.6g (overlap), %.6g (8 points), %.6g (512)" % (k0, k8, k512))
    # 8 points per grain miscount the cut grains (about 2 % on kw); 512
    # are 64 times as many, well within a fifth of that and of 0.2 %
    check(e8 > 1e-3, "8 points per grain are not the exact overlap: %.3g" % e8)
    check(e512 < 0.2 * e8 and e512 < 2e-3, "512 points converge on the overlap: %.3g "
          "against %.3g at 8" % (e512, e8))
    check(pt[0]["width_mm"] == pt[1]["width_mm"] == pt[2]["width_mm"],
          "the pack is the same (the points are the fluid's only)")
# [grains] smooth: the fraction filtered at 2 d50 lets the cell go below
# the 2 d32 floor (1.2 d50 asked: floored at 2 d32 without the filter); the
# pack is the same, kw moves by the averaging only (a few percent)
sm = sweep("acc-grains.ini", "grid = 1.2\n\n[schedule]\nstress = 10 MPa\n",
           "grains.smooth=0,2")
if len(sm) == 2:
    k0, k2 = (float(x["conductivity_um2cm"]) for x in sm)
    print("# smooth: kw %.6g (cell average, 2 d32 cells), %.6g (filtered, 1.2 d50)" % (k0, k2))
    check(sm[0]["width_mm"] == sm[1]["width_mm"], "smooth: the same pack")
    check(k0 != k2 and abs(k2 / k0 - 1) < 0.1, "smooth: kw %.6g against %.6g" % (k2, k0))
fs = sweep("acc-parcels.ini", "\n[fines]\nparcels = 200\n\n[schedule]\nhold = 10 s\n",
           "fines.seed=1,2,1")
if len(fs) == 3:
    cols = ("front_frac", "retained_mg", "out_mg")
    a, b, c = ([x[k] for k in cols] for x in fs)
    check(a == c, "the same parcel seed draws the same stream: %r %r" % (a, c))
    check(a != b, "another seed, another draw: %r %r" % (a, b))
    check(abs(float(a[1]) + float(a[2]) - float(b[1]) - float(b[2]))
          < 1e-6 * (float(a[1]) + float(a[2])) + 0.01,
          "the same mass injected whatever the seed (retained + out): %r %r" % (a, b))
subprocess.run(["rm", "-rf", work])
finish()
