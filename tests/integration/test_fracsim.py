"""fracsim on real scene files: validate passes every row of sim/PHYSICS.md §7 on
paper.ini (continuum tier), run prints and --json gives the per-stage physics,
--explain gives the plan, sweep writes one CSV row per combination, and bad
scenes are one-line errors naming the key."""
import csv
import io
import json
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from common import QUICK, SRC, check, finish, tmpdir, write  # noqa: E402

FRACSIM = os.environ.get("FRACSIM", os.path.join(SRC, "build", "sim", "fracsim"))


# the dem tier's pack cache: private to this run, not the user's
ENV = dict(os.environ, XDG_CACHE_HOME=tmpdir())


def fracsim(*args):
    return subprocess.run([FRACSIM, *args], cwd=SRC, capture_output=True, text=True, timeout=300,
                          env=ENV)


# --- validate: every row passes on the continuum tier, and says so ---
p = fracsim("validate")
rows = [l for l in p.stdout.splitlines() if re.match(r"^V[1-7] ", l)]
check(p.returncode == 0, "validate exits 0 (got %d: %s)" % (p.returncode, p.stderr.strip()))
check(len(rows) == 18, "validate prints 18 rows (got %d)" % len(rows))
for want in ["V1", "V2", "V3", "V4", "V5", "V6", "V7"]:
    check(any(r.startswith(want + " ") for r in rows), "validate has a %s row" % want)
check(all(r.rstrip().endswith("pass") for r in rows), "every row passes:\n" + p.stdout)
check(re.search(r"^18 rows, 0 failed$", p.stdout, re.M) is not None, "validate summary")

# a calibration that breaks a row makes validate fail (non-zero exit)
work = tmpdir()
for f in os.listdir(os.path.join(SRC, "etc", "scenes")):
    with open(os.path.join(SRC, "etc", "scenes", f)) as src:
        text = src.read()
    if f == "paper.ini":
        text = text.replace("damage = 0.093 m3/kg", "damage = 0.02 m3/kg")
    write(os.path.join(work, f), text)
p = fracsim("validate", "--scenes", work)
check(p.returncode != 0 and "FAIL" in p.stdout, "validate exits non-zero when a row fails")

# a run that cannot be made (here v5's base scene is missing) is a row of the
# table, "run refused", and the other targets' rows are still printed
work = tmpdir()
for f in os.listdir(os.path.join(SRC, "etc", "scenes")):
    with open(os.path.join(SRC, "etc", "scenes", f)) as src:
        text = src.read()
    if f == "v5-viscosity.ini":
        text = "[scene]\nbase = no-such-scene.ini\n"
    write(os.path.join(work, f), text)
p = fracsim("validate", "--scenes", work)
refused = [ln for ln in p.stdout.splitlines() if ln.startswith("V5 ") and "run refused" in ln]
check(p.returncode == 1 and len(refused) == 1 and "v5-viscosity.ini" in p.stderr,
      "validate: a run refused is one FAIL row naming its scene, the reason on stderr "
      "(rc %d, %r)" % (p.returncode, refused))
check(any(ln.startswith("V6 ") for ln in p.stdout.splitlines())
      and any(ln.startswith("V7 ") for ln in p.stdout.splitlines()),
      "validate: the targets after a refused run still print their rows")

# --- run: text, json, explain ---
p = fracsim("run", "etc/scenes/v1-fines.ini", "--explain")
check(p.returncode == 0, "run v1-fines exits 0: " + p.stderr.strip())
for name in ["fines.transport", "fines.erosion", "mech.embedment", "mech.history",
             "fluid.heat", "flow.k-eps", "run.march"]:
    check(re.search(r"^\s+%s\s+(run|skip)\s+[a-z+]+\s+\S" % re.escape(name), p.stdout, re.M) is not None,
          "--explain names %s with a reason" % name)
check("isothermal" in p.stdout and "laminar" in p.stdout, "--explain says why heat and k-eps are skipped")
p = fracsim("run", "etc/scenes/paper.ini", "--explain")
check(re.search(r"fines.transport\s+skip\s+\S+\s+no fines: no transport", p.stdout) is not None,
      "paper.ini (no fines): no transport")
check(re.search(r"^\s+mech.history .*\[tol 0.01; analytic, continuum, dem, cfd-dem\]$", p.stdout,
                re.M) is not None and "flow.resolve" not in p.stdout,
      "--explain: each row's tolerance and tiers, only the rows of the tier run")

# --no-skip RULE (repeatable): a rule of the tier forced on; an unknown rule,
# or another tier's, is one line naming it and the rules, exit 2
p = fracsim("run", "etc/scenes/paper.ini", "--no-skip", "fluid.heat", "--no-skip",
            "run.march", "--explain")
check(p.returncode == 0 and re.search(r"^\s+fluid.heat\s+run .*forced on \(--no-skip\)", p.stdout,
                                      re.M) is not None, "--no-skip fluid.heat runs the module")
p = fracsim("run", "etc/scenes/paper.ini", "--no-skip", "flow.bogus")
check(p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1
      and "no rule 'flow.bogus' (rules: fines.transport," in p.stderr and "grains.rve" in p.stderr
      and p.stdout == "", "--no-skip of an unknown rule: one line, exit 2 (%s)" % p.stderr.strip())
p = fracsim("run", "etc/scenes/paper.ini", "--no-skip", "flow.resolve")
check(p.returncode == 2 and "not the continuum tier's" in p.stderr,
      "--no-skip of another tier's rule: exit 2 (%s)" % p.stderr.strip())

# A clean pack has lost nothing: the loss is printed 0, not the round-off
# of k_eff / k_clean (it was -2.22e-14 at 27 MPa).
for tier in ["continuum", "analytic"]:
    p = fracsim("run", "etc/scenes/paper.ini", "--fidelity", tier)
    rows = [ln.split() for ln in p.stdout.splitlines() if re.match(r"^\d+\s", ln)]
    check(len(rows) == 5 and all(r[10] == "0" for r in rows),
          "%s: paper.ini (no fines): the loss column is 0 at every stage (%s)"
          % (tier, [r[10] for r in rows if len(r) > 10]))
    p = fracsim("run", "etc/scenes/paper.ini", "--json", "--fidelity", tier)
    st = json.loads(p.stdout)["stages"] if p.returncode == 0 else []
    check(len(st) == 5 and all(x["loss"] == 0 for x in st), "%s: --json loss 0 for a clean pack" % tier)
p = fracsim("run", "etc/scenes/v1-fines.ini")
rows = [ln.split() for ln in p.stdout.splitlines() if re.match(r"^\d+\s", ln)]
check(len(rows) == 5 and all(float(r[10]) > 50 for r in rows), "v1-fines: the loss is still there with fines")

for tier in ["continuum", "analytic"]:
    p = fracsim("run", "etc/scenes/v1-fines.ini", "--json", "--fidelity", tier)
    check(p.returncode == 0, "run --json --fidelity %s exits 0" % tier)
    try:
        j = json.loads(p.stdout)
    except ValueError:
        j = {"stages": []}
    st = j["stages"]
    check(len(st) == 5 and j.get("fidelity") == tier, "%s: five stages in the JSON" % tier)
    for k in ["conductivity_um2cm", "permeability_D", "width_mm", "embedment_per_face_um",
              "front_frac", "dp_kPa", "sigma_mean_kg_m3", "m_retained_kg"]:
        check(all(k in s for s in st), "%s: every stage has %s" % (tier, k))
    if len(st) == 5:
        kw = [s["conductivity_um2cm"] for s in st]
        check(all(a > b for a, b in zip(kw, kw[1:])), "%s: kw falls stage by stage %s" % (tier, kw))
        # fines mass books balance in the output too
        s = st[-1]
        bal = s["m_in_kg"] + s["m_eroded_kg"] - (s["m_retained_kg"] + s["m_deposit_kg"]
                                                 + s["m_out_kg"] + s["m_suspended_kg"])
        check(abs(bal) <= 1e-9 * s["m_in_kg"], "%s: fines balance in the JSON (%g)" % (tier, bal))
        if tier == "continuum":
            cont = kw
        else:
            check(all(abs(a - b) <= 0.05 * b for a, b in zip(kw, cont)),
                  "analytic within 5 %% of continuum on v1 (%s vs %s)" % (kw, cont))

# --- tiers come from the registry: an unknown one names those registered ---
for tier in ["lbm", "bogus"]:
    p = fracsim("run", "etc/scenes/v1-fines.ini", "--fidelity", tier)
    want = "no tier '%s' (registered: analytic, continuum, dem, cfd-dem; auto: continuum)" % tier
    check(p.returncode == 2 and want in p.stderr and p.stdout == "",
          "--fidelity %s: refused, naming the registered tiers (rc %d: %s)"
          % (tier, p.returncode, p.stderr.strip()))
p = fracsim("help")
check("TIER: analytic, continuum, dem, cfd-dem (auto: continuum)" in p.stdout, "help lists the tiers")
# a scene asking for cfd-dem (built now; on paper.ini: v1-fines's 10 % clogs the
# inlet on that tier, dp above the closure): the cfd-dem tier answers, unless --fidelity
# chose another; nothing says a tier is missing.  In the quick setting (the
# ASan build, common.QUICK) on an RVE of 5 grains, not 12: a quarter of the
# CPU for the same answer, which is all this asks of it
cfd = write(os.path.join(work, "cfd.ini"),
            "[scene]\nbase = %s\n[numerics]\nfidelity = cfd-dem\n%s"
            % (os.path.join(SRC, "etc", "scenes", "paper.ini"), "[grains]\nrve = 5\n" if QUICK else ""))
for args, tier, warned in [((), "cfd-dem", False), (("--fidelity", "auto"), "continuum", False),
                           (("--fidelity", "analytic"), "analytic", False)]:
    p = fracsim("run", cfd, "--json", *args)
    try:
        got = json.loads(p.stdout).get("fidelity")
    except ValueError:
        got = None
    said = "not built yet" in p.stderr
    check(p.returncode == 0 and got == tier and said == warned,
          "cfd-dem scene %s: the %s tier answers%s (rc %d, %s: %s)"
          % (" ".join(args) or "(no --fidelity)", tier, ", with a warning" if warned else "",
             p.returncode, got, p.stderr.strip()))

# --- sweep: one row per combination, parseable CSV ---
p = fracsim("sweep", "etc/scenes/v6-rate.ini", "--vary", "stage 2.flow=100 mL/min,200 mL/min,300 mL/min",
            "--vary", "fines.damage=0.05 m3/kg,0.093 m3/kg", "--csv")
rows = list(csv.DictReader(io.StringIO(p.stdout)))
check(p.returncode == 0 and len(rows) == 6, "sweep 3 x 2 writes 6 rows (got %d)" % len(rows))
if len(rows) == 6:
    loss = [float(r["loss"]) for r in rows]
    check(loss[0] < loss[2] < loss[4] and loss[1] < loss[3] < loss[5], "loss grows with the rate")
    check(all(loss[2 * i] < loss[2 * i + 1] for i in range(3)), "loss grows with damage")

# --- bad scenes: one line naming the key ---
bad = {
    "[fluid]\nviscosity = -1 mPa.s\n": "[fluid] viscosity = -1 mPa.s: must be > 0",
    "[proppant]\nporosity = 1\n": "[proppant] porosity = 1: must be in (0, 1)",
    "[proppant]\nmesh = 40/70\n[fines]\nsize = 300 um\n": "a proppant smaller than the fines",
    "[rock]\nembedment_ref = 2 mm\n": "an embedment larger than half the width",
    "[schedule]\nfines = 4 %\n": "[stage 1] fines = 4 %",
    "[schedule]\nstress = 3 MPa, 9 MPa\n[stage 4]\nhold = 1 h\n": "[stage 4]: the schedule has 2 stages",
    "[rock]\nerosion_velocity = -1\n": "[rock] erosion_velocity = -1: must be > 0",
}
for text, want in bad.items():
    path = write(os.path.join(work, "bad.ini"), text)
    p = fracsim("run", path)
    err = p.stderr.strip()
    check(p.returncode == 1 and want in err and "\n" not in err and path in err,
          "bad scene -> one line with '%s' (got rc %d: %s)" % (want, p.returncode, err))
    check(p.stdout == "", "bad scene prints no results")
p = fracsim("run")
check(p.returncode == 2 and "usage" in p.stderr, "run without a scene: usage, exit 2")

# A single-sieve designation (slickwater sands): "100 mesh" is 70/140, finer
# than 20/40, so the grains embed deeper into the slabs ((D_ref/D)^m).
sc100 = write(os.path.join(work, "mesh100.ini"), "[scene]\nbase = %s\n[proppant]\nmesh = 100 mesh\n"
              % os.path.join(SRC, "etc", "scenes", "paper.ini"))
outs = {}
for name, path in (("20/40", "etc/scenes/paper.ini"), ("100 mesh", sc100)):
    p = fracsim("run", path, "--json", "--fidelity", "analytic")
    check(p.returncode == 0, "run with mesh %s exits 0 (%s)" % (name, p.stderr.strip()))
    outs[name] = json.loads(p.stdout)["stages"] if p.returncode == 0 else []
if all(len(v) == 5 for v in outs.values()):
    e20, e100 = outs["20/40"][-1]["embedment_per_face_um"][0], outs["100 mesh"][-1]["embedment_per_face_um"][0]
    check(e100 > e20, "100 mesh (70/140) embeds deeper than 20/40 at 27 MPa (%.3g > %.3g um)" % (e100, e20))
p = fracsim("run", write(os.path.join(work, "mesh4.ini"), "[scene]\nbase = %s\n[proppant]\nmesh = 4 mesh\n"
                         % os.path.join(SRC, "etc", "scenes", "paper.ini")))
check(p.returncode == 1 and "mesh = '4 mesh'" in p.stderr and "two steps either side" in p.stderr,
      "a single sieve with no neighbours in the table is refused, naming it (%s)" % p.stderr.strip())

# fracsim serve without --scene runs the calibrated default; where that file
# is not found (started outside the tree) it says so rather than falling back
# on the uncalibrated built-in scene.  (It fails before it listens.)
p = subprocess.run([FRACSIM, "serve", "--listen", "127.0.0.1:0", "--registers",
                    os.path.join(SRC, "etc", "registers.ini")], cwd=work,
                   capture_output=True, text=True, timeout=30)
check(p.returncode == 2 and "etc/scenes/paper.ini" in p.stderr and "the default scene" in p.stderr,
      "serve without --scene away from the tree: the default scene is missing, exit 2 (%d: %s)"
      % (p.returncode, p.stderr.strip()))
# --- the dem tier: per-stage grain report and VTK snapshots ParaView opens ---
dem = write(os.path.join(work, "dem.ini"), "[scene]\nbase = %s\n[grains]\nrve = 5\n"
            "[schedule]\nstress = 5 MPa, 20 MPa\nhold = 10 min\n"
            % os.path.join(SRC, "etc", "scenes", "paper.ini"))
vtk = os.path.join(work, "vtk")
os.mkdir(vtk)
p = fracsim("run", dem, "--fidelity", "dem", "--vtk", vtk, "--explain")
check(p.returncode == 0, "run --fidelity dem --vtk exits 0 (%s)" % p.stderr.strip())
# --explain names the domain the tier took, from the scene's [grains]
check(re.search(r"^  grains: domain rve: a representative volume \(auto: [^)]*\): 5 d50 = "
                r"3\.19 mm square, .* tiled 492\.1 times over the cell", p.stdout, re.M)
      is not None, "run --explain prints the dem domain line (%s)" % p.stdout[:2000])
check(re.search(r"^dem domain rve: ", p.stdout, re.M) is not None
      and p.stdout.count("density scale 1") >= 3
      and len(re.findall(r"largest inertial number [0-9.e-]+ \(limit 1e-3\)", p.stdout)) == 2,
      "dem report: the domain, the density scaling and the inertial number per stage")
for k in (1, 2):
    check(re.search(r"^dem stage %d: s' [0-9.]+ MPa, \d+ grains" % k, p.stdout, re.M) is not None,
          "dem stage %d report" % k)
for what in ("embedment bottom", "contact forces", "coordination", "crush flag", "porosity profile"):
    check(p.stdout.count(what) == 2, "dem report: %s per stage" % what)
for k in (1, 2):
    path = os.path.join(vtk, "stage%02d.vtk" % k)
    text = open(path).read() if os.path.exists(path) else ""
    m = re.search(r"^POINTS (\d+) double$", text, re.M)
    check(text.startswith("# vtk DataFile Version 3.0\n") and "DATASET POLYDATA" in text and m,
          "stage %d snapshot is legacy VTK polydata" % k)
    for field in ("SCALARS radius double 1", "SCALARS id int 1", "SCALARS embedment double 1",
                  "VECTORS velocity double", "POLYGONS 2 10"):
        check(field in text, "stage %d snapshot has %s" % (k, field))
check(sorted(os.listdir(vtk)) == ["stage01.vtk", "stage02.vtk"], "only the snapshots, no temporaries")
p = fracsim("run", dem, "--fidelity", "dem", "--vtk", os.path.join(work, "nowhere"))
check(p.returncode == 1 and "--vtk" in p.stderr and "nowhere" in p.stderr and p.stdout == "",
      "--vtk to a missing directory: one-line error, nothing run (%s)" % p.stderr.strip())
p = fracsim("run", dem, "--fidelity", "continuum", "--vtk", vtk)
check(p.returncode == 2 and "only the dem and cfd-dem tiers" in p.stderr and p.stdout == "",
      "--vtk on a tier without grains is refused (%s)" % p.stderr.strip())
p = fracsim("frobnicate")
check(p.returncode == 2 and "unknown verb" in p.stderr, "unknown verb: exit 2")
finish()
