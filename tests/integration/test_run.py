"""End to end: `fracrig run` on both shipped recipes, then the reports are
checked against physics and against the raw samples in the database."""
import math
import os
import re
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from common import check, db, finish, fracrig, load_json, tmpdir  # noqa: E402

work = tmpdir()
dbp = os.path.join(work, "it.db")
reports = os.path.join(work, "reports")


def run(recipe, *extra):
    p = fracrig("run", recipe, "--db", dbp, "--reports", reports, *extra)
    check(p.returncode == 0, "%s exits 0 (got %d: %s)" % (recipe, p.returncode, p.stderr.strip()))
    m = re.search(r"^report:\s+(\S+\.json)$", p.stdout, re.M)
    check(m is not None, "%s prints where its JSON report went" % recipe)
    check(re.search(r"^database:\s+%s$" % re.escape(dbp), p.stdout, re.M) is not None,
          "%s prints where its database went" % recipe)
    stages = re.findall(r"^stage (\d+)/5 ", p.stdout, re.M)
    check(stages == ["1", "2", "3", "4", "5"], "%s prints one progress line per stage" % recipe)
    return load_json(m.group(1)) if m else None, p.stdout


base, _ = run("etc/recipes/baseline-3-27.ini")

# A recipe may name a single sieve ("100 mesh", slickwater sands).
with open(os.path.join(os.environ.get("FRACRIG_SRCDIR", "."), "etc/recipes/baseline-3-27.ini")) as f:
    text = f.read()
check("mesh = 20/40" in text, "the baseline recipe names its mesh as 20/40")
r100 = os.path.join(work, "mesh100.ini")
with open(r100, "w") as f:
    f.write(text.replace("mesh = 20/40", "mesh = 100 mesh").replace("hold = 1 h", "hold = 10 min"))
p = fracrig("run", r100, "--db", os.path.join(work, "mesh.db"), "--reports", os.path.join(work, "mesh"), "-q")
check(p.returncode == 0, "a 100 mesh recipe runs (%d: %s)" % (p.returncode, p.stderr.strip()))
jp = os.path.join(work, "mesh", "test-1.json")
m100 = load_json(jp) if os.path.exists(jp) else None
check(m100 is not None and m100["test"]["proppant"].startswith("100 mesh"),
      "a 100 mesh recipe runs, its report names the proppant '100 mesh' (%s)" % (m100 and m100["test"]["proppant"]))
fines, _ = run("etc/recipes/fines-10pct-3-27.ini")

# --- the report contract (README "Layout", contracts) ---
stage_keys = ["index", "closure_stress_MPa", "flow_mL_min", "dp_kPa", "viscosity_mPas",
              "width_mm", "conductivity_um2cm", "conductivity_mDft", "permeability_D",
              "window_start_s", "window_end_s", "uncertainty_pct"]
test_keys = ["cell_length_m", "cell_width_m", "fines_mass_fraction", "recipe"]
for name, rep in (("baseline", base), ("fines", fines)):
    check(rep is not None and len(rep["stages"]) == 5, name + ": five stages reported")
    for k in test_keys:
        check(k in rep["test"], "%s: test.%s present" % (name, k))
    for s in rep["stages"]:
        for k in stage_keys:
            check(k in s and s[k] is not None, "%s stage %s: %s present" % (name, s.get("index"), k))
    stresses = [s["closure_stress_MPa"] for s in rep["stages"]]
    for want, got in zip([3, 9, 15, 21, 27], stresses):
        check(abs(got - want) < 0.05 * want, "%s: stage at %g MPa measured %.3f" % (name, want, got))
    kw = [s["conductivity_um2cm"] for s in rep["stages"]]
    check(all(a > b for a, b in zip(kw, kw[1:])), "%s: conductivity falls with stress %s" % (name, kw))
    check(rep["test"]["status"] == "completed", name + ": status completed")
    check(abs(rep["test"]["cell_length_m"] - 0.10) < 1e-12 and abs(rep["test"]["cell_width_m"] - 0.05) < 1e-12,
          name + ": L and W from the recipe")
    check("[stages]" in rep["test"]["recipe"], name + ": recipe stored verbatim")

check(abs(fines["test"]["fines_mass_fraction"] - 0.10) < 1e-12, "fines: fraction 0.10 in the report")
check(base["test"]["fines_mass_fraction"] == 0, "baseline: fraction 0 in the report")

# --- V1: at 27 MPa, 10 % fines keep less than 5 % of the fines-free conductivity ---
kb, kf = base["stages"][4]["conductivity_um2cm"], fines["stages"][4]["conductivity_um2cm"]
check(kf < 0.05 * kb, "27 MPa: fines %.3f < 5%% of baseline %.3f um2.cm" % (kf, kb))
# and the fines-free pack is in the paper's range (Fig. 6: ~150 um2.cm at 15 MPa)
check(50 < base["stages"][2]["conductivity_um2cm"] < 400,
      "15 MPa baseline %.1f um2.cm within 50..400" % base["stages"][2]["conductivity_um2cm"])

# --- kw recomputed from raw_samples over the reported window, within 0.5 % ---
con = db(dbp)
for name, rep in (("baseline", base), ("fines", fines)):
    tid = rep["test"]["id"]
    L, W = rep["test"]["cell_length_m"], rep["test"]["cell_width_m"]
    for s in rep["stages"]:
        q = ("SELECT avg(value) FROM raw_samples WHERE test_id=? AND channel=? "
             "AND t_s BETWEEN ? AND ?")
        args = (s["window_start_s"] - 1e-6, s["window_end_s"] + 1e-6)
        dp = con.execute(q, (tid, "dp") + args).fetchone()[0]
        flow = con.execute(q, (tid, "flow") + args).fetchone()[0]
        temp = con.execute(q, (tid, "temp") + args).fetchone()[0]
        mu = s["viscosity_mPas"] * 1e-3
        kw = mu * flow * L / (W * dp) / 1e-14
        rel = abs(kw - s["conductivity_um2cm"]) / s["conductivity_um2cm"]
        check(rel < 0.005, "%s stage %d: kw from raw_samples %.4f vs report %.4f (%.2g)"
              % (name, s["index"], kw, s["conductivity_um2cm"], rel))
        # the viscosity used is Vogel's at the measured temperature (auto), within 1 %
        vogel = 2.414e-5 * 10 ** (247.8 / (temp - 140.0))
        check(abs(mu - vogel) / vogel < 0.01, "%s stage %d: auto viscosity %.4g vs Vogel %.4g"
              % (name, s["index"], mu, vogel))
        # the window starts after the stage was stable
        st = con.execute("SELECT t_stable_s, t_at_stress_s FROM stage WHERE test_id=? AND idx=?",
                         (tid, s["index"])).fetchone()
        check(st is not None and s["window_start_s"] >= st["t_stable_s"] - 1e-9,
              "%s stage %d: window starts after stability" % (name, s["index"]))

    # --- raw sample count = ticks x channels ---
    nch = con.execute("SELECT count(*) FROM channel").fetchone()[0]
    ticks = con.execute("SELECT n_ticks FROM test WHERE id=?", (tid,)).fetchone()[0]
    nframe = con.execute("SELECT count(*) FROM frame WHERE test_id=?", (tid,)).fetchone()[0]
    nsamp = con.execute("SELECT count(*) FROM sample WHERE test_id=?", (tid,)).fetchone()[0]
    nraw = con.execute("SELECT count(*) FROM raw_samples WHERE test_id=?", (tid,)).fetchone()[0]
    check(nch == 19 and ticks == nframe and nsamp == ticks * nch and nraw == nsamp,
          "%s: samples %d = ticks %d x channels %d (raw_samples %d)" % (name, nsamp, ticks, nch, nraw))

check(con.execute("PRAGMA integrity_check").fetchone()[0] == "ok", "database integrity_check ok")
check(con.execute("PRAGMA journal_mode").fetchone()[0] == "wal", "database in WAL mode")
check(con.execute("PRAGMA user_version").fetchone()[0] >= 1, "schema version set")
con.close()

# --- the same seed gives the same test; another seed a slightly different one ---
again, _ = run("etc/recipes/baseline-3-27.ini", "--seed", "1")
check([s["conductivity_um2cm"] for s in again["stages"]] == [s["conductivity_um2cm"] for s in base["stages"]],
      "seed 1 twice: identical conductivities")
other, _ = run("etc/recipes/baseline-3-27.ini", "--seed", "2")
d = [abs(a["conductivity_um2cm"] - b["conductivity_um2cm"]) / b["conductivity_um2cm"]
     for a, b in zip(other["stages"], base["stages"])]
check(all(x > 0 for x in d) and max(d) < 0.05, "seed 2: differs, within the noise (%s)" % d)

# --- tests and report verbs ---
p = fracrig("tests", "--db", dbp)
check(p.returncode == 0 and len(re.findall(r"completed", p.stdout)) == 4, "tests lists the four completed tests")
p = fracrig("report", "last", "--db", dbp, "--format", "csv")
lines = p.stdout.strip().splitlines()
check(p.returncode == 0 and len(lines) == 6 and "conductivity_um2cm" in lines[0], "report last --format csv: header + 5 rows")
out = os.path.join(work, "r.json")
p = fracrig("report", str(base["test"]["id"]), "--db", dbp, "--format", "json", "-o", out)
check(p.returncode == 0 and load_json(out)["stages"][0]["conductivity_um2cm"] == base["stages"][0]["conductivity_um2cm"],
      "report ID --format json -o FILE reproduces the run's report")

# On the virtual clock the run takes seconds, so the dates are a moment
# apart: the HTML report shows the test's own, simulated duration.
tid = base["test"]["id"]
with db(dbp) as con:
    dur = con.execute("SELECT duration_s FROM test WHERE id = ?", (tid,)).fetchone()[0]
p = fracrig("report", str(tid), "--db", dbp, "--format", "html")
m = re.search(r"<tr><td>Duration</td><td>([\d.]+) h of test time \((\d+) s\), simulated on the virtual clock",
              p.stdout)
check(m is not None and abs(float(m.group(1)) - dur / 3600) < 0.006 and int(m.group(2)) == round(dur),
      "the HTML report shows the simulated duration, %.2f h (%s)" % (dur / 3600, m and m.group(0)))
check(5.8 < dur / 3600 < 7, "the baseline's simulated duration is its 5 h of holds plus ramps (%.2f h)" % (dur / 3600))

# --units field: the plots against stress in psi and mD.ft (US labs), the
# table still in both systems.  The points are read back through the axes'
# own ticks (linear x, log y) and compared with the JSON report's values.


def plot_points(html, title):
    i = html.index('aria-label="%s"' % title)
    svg = html[i:html.index("</svg>", i)]
    xt = [(float(a), float(v)) for a, v in re.findall(r'<text x="([\d.]+)" y="406.0" text-anchor="middle">([\d.]+)</text>', svg)]
    # a y tick is its grid line (at y1 = y2), then its label
    yt = [(float(a), float(v)) for a, v in re.findall(
        r'<line x1="[\d.]+" y1="([\d.]+)" x2="[\d.]+" y2="\1" stroke="#e3e3e3"/><text x="[\d.]+" '
        r'y="[\d.]+" text-anchor="end">([\d.]+)</text>', svg)]
    pts = [(float(a), float(b)) for a, b in re.findall(r'<circle class="pt" cx="([\d.]+)" cy="([\d.]+)"', svg)]
    label = re.findall(r'class="axis-label"[^>]*>([^<]*)<', svg)
    return svg, xt, yt, pts, label


p = fracrig("report", str(tid), "--db", dbp, "--format", "html", "--units", "field")
check(p.returncode == 0, "report --format html --units field exits 0 (%s)" % p.stderr.strip())
svg, xt, yt, pts, label = plot_points(p.stdout, "Conductivity against closure stress")
check(label == ["closure stress (psi)", "conductivity kw (mD\u00b7ft)"],
      "field units: the conductivity plot's axes are psi and mD.ft (%s)" % label)
if len(xt) >= 2 and len(yt) >= 2 and len(pts) == 5:
    (x0, v0), (x1, v1) = xt[0], xt[-1]
    (y0, w0), (y1, w1) = yt[0], yt[-1]
    for (cx, cy), st in zip(pts, base["stages"]):
        psi = v0 + (cx - x0) * (v1 - v0) / (x1 - x0)
        md = 10 ** (math.log10(w0) + (cy - y0) * (math.log10(w1) - math.log10(w0)) / (y1 - y0))
        check(abs(psi - st["closure_stress_psi"]) < 0.01 * st["closure_stress_psi"] + 10,
              "stage %d plotted at %.0f psi (report: %.0f psi)" % (st["index"] + 1, psi, st["closure_stress_psi"]))
        check(abs(md / st["conductivity_mDft"] - 1) < 0.02,
              "stage %d plotted at %.0f mD.ft (report: %.1f mD.ft)" % (st["index"] + 1, md, st["conductivity_mDft"]))
else:
    check(False, "the field-unit conductivity plot has its ticks and 5 points (%d, %d, %d)" % (len(xt), len(yt), len(pts)))
_, _, _, _, wlabel = plot_points(p.stdout, "Pack width against closure stress")
check(wlabel == ["closure stress (psi)", "pack width (in)"], "field units: width in inches (%s)" % wlabel)
table = p.stdout[p.stdout.index('<table class="results">'):]
table = table[:table.index("</table>")]
check("kw (&micro;m&sup2;&middot;cm)" in table and "kw (mD&middot;ft)" in table,
      "field units: the results table keeps the SI kw beside mD.ft")
check(("<td>%.2f</td>" % base["stages"][0]["conductivity_um2cm"]) in table,
      "the table's SI kw of stage 1 is the report's (%.2f um2.cm)" % base["stages"][0]["conductivity_um2cm"])
p = fracrig("report", str(tid), "--db", dbp, "--format", "html")
_, _, _, _, label = plot_points(p.stdout, "Conductivity against closure stress")
check(label == ["closure stress (MPa)", "conductivity kw (\u00b5m\u00b2\u00b7cm)"], "by default the plots are SI (%s)" % label)
p = fracrig("report", str(tid), "--db", dbp, "--format", "html", "--units", "imperial")
check(p.returncode == 2 and "--units 'imperial'" in p.stderr, "an unknown --units is refused, exit 2")
p = fracrig("report", str(tid), "--db", dbp, "--format", "csv", "--units", "field")
check(p.returncode == 2 and "with --format html" in p.stderr, "--units with a machine format is refused")
finish()
