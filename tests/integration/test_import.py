"""fracrig import of a recording made by another rig, generated here, with
no help from the virtual rig: its own timeline (holds of 15 min against the
recipe's 8, its own ramp rate, a heating phase), a settling transient after
every ramp, seeded noise, US units, columns in its own order, empty cells,
and extra channels the recipe does not use (pump volume, stirrer).  The
expected conductivities come from Darcy's law, kw = mu Q L / (W dP), on the
plateau values the generator chose.  Then the defects an import fuzz found:
a cut recording, malformed rows, unit errors, and what each leaves in the
database."""
import math
import os
import random
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from common import check, db, finish, fracrig, tmpdir, write  # noqa: E402
from common import rig_config  # noqa: E402

work = tmpdir()
conf = rig_config(work)
dbp = os.path.join(work, "d.db")

PSI = 6894.757293168361          # Pa
MU = 0.9e-3                      # Pa.s, the recipe's fixed viscosity
Q = 150e-6 / 60                  # m3/s, 150 mL/min
L, W = 0.127, 0.0381             # m: 5 in between the ports, 1.5 in wide
STRESS = [4e6, 10e6, 20e6]       # Pa
DP = [2100.0, 2650.0, 3900.0]    # Pa: the plateau dP the other rig measured
HOLD_RIG = 900                   # s, the other rig's hold (the recipe's: 8 min)
RAMP_RIG = 3e6 / 60              # Pa/s, the other rig's jack (the recipe's: 2 MPa/min)
TAU = 40.0                       # s, the settling transient after each ramp
HOLD, MEASURE = 480, 120         # s, the recipe's

RECIPE = """[test]
name = recording from the other rig
operator = it
sample = other-1
[cell]
length = 12.7 cm
width = 3.81 cm
[proppant]
mesh = 20/40
loading = 10 kg/m2
type = sand
[fluid]
name = 2 wt% KCl brine
viscosity = 0.9 mPa.s
salinity = 2 %
[conditions]
temperature = 40 C
back_pressure = 1 atm
flow = 150 mL/min
ramp = 2 MPa/min
[fines]
fraction = 0 %
[stages]
stress = 4 MPa, 10 MPa, 20 MPa
hold = 8 min
[stability]
window = 2 min
threshold = 0.5 %
timeout = 30 min
measure = 2 min
tick = 1 s
"""
rec = write(os.path.join(work, "other.ini"), RECIPE)

# The columns as the other rig's logger writes them: its own order and units.
HEADER = ["time (s)", "stress (psi)", "stress_sp (psi)", "dp (kPa)", "flow (mL/min)",
          "temp (F)", "width_l (in)", "width_r (mm)", "pump_vol (mL)", "stir (rpm)"]


def generate(seed=20261215, end=None, lvdt=True):
    """Rows of the other rig's recording and the tick at which each stage
    reached stress.  end: cut the recording after that many rows; lvdt
    False: a rig without LVDTs, whose logger writes 0 for the widths."""
    rnd = random.Random(seed)
    rows, reached = [], []
    t, vol = 0, 0.0
    # Heating and flow: 180 s at a seating stress of 0.3 MPa.
    kw_seat = MU * Q * L / (W * 1800.0)
    stress, dp_prev = 0.3e6, 1800.0
    segments = [("prep", 180, None)]
    for k, s in enumerate(STRESS):
        segments.append(("ramp", int(math.ceil((s - (STRESS[k - 1] if k else 0.3e6)) / RAMP_RIG)), k))
        segments.append(("hold", HOLD_RIG, k))
    for kind, n, k in segments:
        s0 = stress
        for i in range(n):
            if kind == "prep":
                q = Q * min(1.0, t / 20.0)
                temp = 40.0 - 18.0 * math.exp(-t / 30.0)
                dp = MU * q * L / (W * kw_seat)
                sp = 0.3e6
            elif kind == "ramp":
                q, temp = Q, 40.0
                stress = min(STRESS[k], s0 + RAMP_RIG * (i + 1))
                frac = (stress - s0) / (STRESS[k] - s0)
                dp = dp_prev + frac * (1.25 * DP[k] - dp_prev)
                sp = STRESS[k]
            else:
                q, temp = Q, 40.0
                if i == 0:
                    reached.append(t)
                dp = DP[k] * (1 + 0.25 * math.exp(-i / TAU))
                sp = STRESS[k]
                if i == n - 1:
                    dp_prev = DP[k]
            vol += q
            width = 3.95e-3 - 2e-12 * stress  # 0.04 mm less at 20 MPa
            cells = [
                "%d" % t,
                "%.2f" % ((stress + rnd.gauss(0, 5e3)) / PSI),
                "%.2f" % (sp / PSI),
                "%.5f" % (dp * (1 + rnd.gauss(0, 0.003)) / 1e3),
                "%.4f" % ((q + rnd.gauss(0, 0.02e-6 / 60)) * 6e7),
                "%.3f" % ((temp + rnd.gauss(0, 0.02)) * 9 / 5 + 32),
                "%.6f" % ((width + rnd.gauss(0, 0.5e-6)) / 0.0254),
                "%.4f" % ((width + rnd.gauss(0, 0.5e-6)) * 1e3),
                "%.3f" % (vol * 1e6),
                "0",
            ]
            if not lvdt:
                cells[6] = cells[7] = "0"
            if t % 97 == 5:
                cells[8] = ""            # the logger missed the pump volume
            if t == 60:
                cells[3] = ""            # and one dP, in the heating
            rows.append(",".join(cells))
            t += 1
    if end is not None:
        rows = rows[:end]
    return rows, reached


def write_csv(path, rows, header=HEADER):
    with open(path, "w") as f:
        f.write(",".join(header) + "\r\n")      # a Windows logger
        for r in rows:
            f.write(r + "\r\n")
    return path


def tests():
    con = db(dbp)
    rows = [dict(r) for r in con.execute("SELECT * FROM test ORDER BY id")]
    con.close()
    return rows


# --- the whole recording ---------------------------------------------------------
rows, reached = generate()
csvp = write_csv(os.path.join(work, "other-rig.csv"), rows)
p = fracrig("import", csvp, rec, "--config", conf)
check(p.returncode == 0, "the other rig's recording imports, exit 0 (%d: %s %s)"
      % (p.returncode, p.stdout, p.stderr.strip()))
check("completed" in p.stdout, "the import says the test completed (%s)" % p.stdout.strip())
ts = tests()
check(len(ts) == 1, "one import is one test row (%d)" % len(ts))
tid = ts[0]["id"] if ts else 0
check(ts and ts[0]["status"] == "completed" and ts[0]["backend"] == "import",
      "the test is completed, backend import (%r)" % ((ts and (ts[0]["status"], ts[0]["backend"])),))
check(ts and ts[0]["n_ticks"] == len(rows), "every row is a frame (%s of %d)"
      % (ts and ts[0]["n_ticks"], len(rows)))
con = db(dbp)
res = con.execute("SELECT stage_idx, conductivity_m3, window_start_s, window_end_s, time_at_stress_s, "
                  "n, viscosity_Pas FROM result WHERE test_id = ? ORDER BY stage_idx", (tid,)).fetchall()
events = [tuple(e) for e in con.execute("SELECT kind, level, msg FROM event WHERE test_id = ?", (tid,))]
nulls = con.execute("SELECT count(*) FROM raw_samples WHERE test_id = ? AND channel = 'dp' "
                    "AND value IS NULL", (tid,)).fetchone()[0]
vol_nulls = con.execute("SELECT count(*) FROM raw_samples WHERE test_id = ? AND channel = 'pump_vol' "
                        "AND value IS NULL", (tid,)).fetchone()[0]
vol_last = con.execute("SELECT value FROM raw_samples WHERE test_id = ? AND channel = 'pump_vol' "
                       "AND value IS NOT NULL ORDER BY t_s DESC LIMIT 1", (tid,)).fetchone()
t60 = con.execute("SELECT value FROM raw_samples WHERE test_id = ? AND channel = 'temp' AND t_s = 60",
                  (tid,)).fetchone()
con.close()
check(len(res) == 3, "every stage is reduced (%d of 3)" % len(res))
# Darcy's law on the plateau the generator chose.  Tolerance 0.2 %: the dP
# noise (0.3 % per sample) averages to 0.03 % over a 120-sample window, and
# the transient has decayed to 0.25 e^-9 = 3e-5 by the window.
for r in res:
    k = r["stage_idx"]
    expect = MU * Q * L / (W * DP[k])
    kw = r["conductivity_m3"]
    check(abs(kw - expect) / expect < 2e-3,
          "stage %d: kw %.5g um2.cm, Darcy on the plateau %.5g um2.cm (within 0.2 %%)"
          % (k + 1, kw / 1e-14, expect / 1e-14))
    check(abs(r["viscosity_Pas"] - MU) < 1e-12, "stage %d: the recipe's viscosity is used" % (k + 1))
    # The window follows the recipe's hold, counted from when the
    # recording reached stress, and lies inside the other rig's hold.
    t_at = reached[k]
    # (The sequencer is at stress within 1 % or 50 kPa of the target: that
    # many seconds of the other rig's ramp early, plus one for the noise.)
    early = max(0.01 * STRESS[k], 50e3) / RAMP_RIG + 1
    check(-early <= r["window_end_s"] - (t_at + HOLD) <= 0 and r["n"] == MEASURE + 1,
          "stage %d: window [%g, %g] s ends %d s after stress was reached at %d s (%d samples)"
          % (k + 1, r["window_start_s"], r["window_end_s"], HOLD, t_at, r["n"]))
    check(t_at <= r["window_start_s"] and r["window_end_s"] < t_at + HOLD_RIG,
          "stage %d: the window lies in the other rig's hold" % (k + 1))
unload = [e for e in events if e[0] == "unload"]
check(len(unload) == 1 and "ends after %d frames" % len(rows) in unload[0][2]
      and "unload is not in the recording" in unload[0][2],
      "the missing unload is an event (%s)" % unload)
check(nulls == 1, "the empty dP cell is stored as no reading (%d NULL)" % nulls)
n_vol_empty = sum(1 for t in range(len(rows)) if t % 97 == 5)
check(vol_nulls == n_vol_empty, "every empty pump_vol cell is no reading (%d of %d)" % (vol_nulls, n_vol_empty))
check(vol_last is not None and abs(vol_last[0] - Q * (len(rows) - 20 / 2)) / (Q * len(rows)) < 0.01,
      "the extra channel pump_vol is stored in SI (%s m3)" % (vol_last and vol_last[0]))
check(t60 is not None and abs(t60[0] - (273.15 + 40 - 18 * math.exp(-2))) < 0.2,
      "the cell after the empty one is the temperature, in K (%s): nothing shifted" % (t60 and t60[0]))
check(os.path.exists(os.path.join(work, "reports", "test-%d.json" % tid)),
      "the import writes the test's reports")

# A replay of the imported test re-drives it from its frames and agrees.
p = fracrig("replay", str(tid), "--config", conf)
check(p.returncode == 0 and "3 of 3 results identical" in p.stdout,
      "a replay of the imported test gives its results again (%d: %s %s)"
      % (p.returncode, p.stdout.strip(), p.stderr.strip()))

# A rig without LVDTs: kw stands, k is not known (NULL), and a replay still
# finds every result identical (NaN fields once counted as different).
nol = write_csv(os.path.join(work, "no-lvdt.csv"), generate(lvdt=False)[0])
p = fracrig("import", nol, rec, "--config", conf, "--as", "no LVDTs")
check(p.returncode == 0, "a recording with zero widths imports (%d: %s)" % (p.returncode, p.stderr.strip()))
nid = max(t["id"] for t in tests())
con = db(dbp)
kn = con.execute("SELECT count(*), count(permeability_m2), count(conductivity_m3) FROM result "
                 "WHERE test_id = ?", (nid,)).fetchone()
con.close()
check(tuple(kn) == (3, 0, 3), "no widths: 3 kw, no k (%s)" % (tuple(kn),))
p = fracrig("replay", str(nid), "--config", conf)
check(p.returncode == 0 and "3 of 3 results identical" in p.stdout,
      "its replay: 3 of 3 identical, NaN k included (%d: %s)" % (p.returncode, p.stdout.strip()))
before = len(tests())

# --- a recording cut off inside a stage ---------------------------------------------
cut_at = reached[1] + 200                       # stage 2, before its window ends
rows2, _ = generate(end=cut_at)
cut = write_csv(os.path.join(work, "cut.csv"), rows2)
p = fracrig("import", cut, rec, "--config", conf)
ts = tests()
check(p.returncode == 1, "a recording cut inside stage 2 exits 1 (%d)" % p.returncode)
check("inside stage 2/3" in p.stderr and "ends after %d frames" % cut_at in p.stderr,
      "the message names the stage and where the recording ends (%s)" % p.stderr.strip())
new = ts[before:] if len(ts) > before else []
check(len(new) == 1 and new[0]["status"] == "aborted" and "inside stage 2/3" in (new[0]["reason"] or ""),
      "the cut import is one test, aborted, its reason naming the stage (%s)"
      % [(t["status"], t["reason"]) for t in new])
if new:
    con = db(dbp)
    n_res = con.execute("SELECT count(*) FROM result WHERE test_id = ?", (new[0]["id"],)).fetchone()[0]
    st2 = con.execute("SELECT status FROM stage WHERE test_id = ? AND idx = 1", (new[0]["id"],)).fetchone()
    con.close()
    check(n_res == 1, "the stage before the cut keeps its result (%d)" % n_res)
    check(st2 is not None and st2[0] == "aborted", "stage 2 is recorded aborted")
before = len(tests())

# --- malformed files: refused with file:line:column, no test row ----------------------
bad = os.path.join(work, "bad.csv")


def refused(text, want, what):
    with open(bad, "w") as f:
        f.write(text)
    p = fracrig("import", bad, rec, "--config", conf)
    n = len(tests())
    check(p.returncode == 2 and want in p.stderr,
          "%s: refused, exit 2, '%s' (%d: %s)" % (what, want, p.returncode, p.stderr.strip()))
    check(n == before, "%s: no test row is left (%d, was %d)" % (what, n, before))


head = ",".join(HEADER) + "\n"
good = generate()[0]
refused(head + "\n".join(good[:100]) + "\n" + good[100].replace("0,", "x,", 1) + "\n" + "\n".join(good[101:]) + "\n",
        "bad.csv:102:", "a row with a bad number in the middle of the file")
row = good[3].split(",")
extra = ",".join(row[:3] + [""] + row[3:])     # an empty cell, and one cell too many
refused(head + "\n".join(good[:3]) + "\n" + extra + "\n",
        "bad.csv:5:%d: 11 cells, expected 10" % (len(extra) - len(row[-1]) + 1),
        "an empty cell followed by an extra cell")
refused(head + "\n".join(good[:3]) + "\n" + ",".join(row[:-1]) + "\n",
        "bad.csv:5:%d: 9 cells, expected 10" % (len(",".join(row[:-1])) + 1), "a row one cell short")
refused(head.replace("dp (kPa)", "dp (kPsi)") + good[0] + "\n",
        "bad.csv:1:%d: column 4 'dp (kPsi)': unknown unit 'kPsi'" % (len(",".join(HEADER[:3])) + 2),
        "an unknown unit")
refused(head.replace("dp (kPa)", "dp (mL/min)") + good[0] + "\n",
        "bad.csv:1:%d: column 4 'dp (mL/min)'" % (len(",".join(HEADER[:3])) + 2), "a unit of the wrong kind")
refused(head.replace("stir (rpm)", "dp (Pa)") + good[0] + "\n",
        "column 10 'dp': the same channel as column 4", "a channel given twice")
refused(head + good[0] + "\n" + good[2] + "\n", "bad.csv:3:1: t = 2 s: expected 1 s", "a missing row")
refused(head + good[0] + "\n" + "," + good[1].split(",", 1)[1] + "\n", "bad.csv:3:1: the time is empty",
        "an empty time")
refused(head + good[0] + "\n" + good[1].replace(",0", ",inf") + "\n", "bad.csv:3:", "a cell 'inf'")
p = fracrig("import", csvp, rec, "--config", conf, "--speed", "10")
check(p.returncode == 2 and "replay's options" in p.stderr, "import --speed is refused (replay's option)")
check(len(tests()) == before, "a refused option leaves no test row")
p = fracrig("import", os.path.join(work, "missing.csv"), rec, "--config", conf)
check(p.returncode == 2 and "missing.csv" in p.stderr, "a missing file: exit 2, named")
check(len(tests()) == before, "a missing file leaves no test row")
finish()
