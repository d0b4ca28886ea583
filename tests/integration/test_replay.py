"""Replay: re-reduce and re-drive a simulated test and get its results to
the last digit; a replay that would act differently stops at once; a CSV
recorded elsewhere is imported and reduced through the same path."""
import math
import os
import shutil
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from common import check, db, finish, fracrig, tmpdir  # noqa: E402
from common import recipe, rig_config  # noqa: E402

work = tmpdir()
conf = rig_config(work)
rec = recipe(work, hold="5 min")
dbp = os.path.join(work, "d.db")
RESULT_COLS = ("stage_idx, method, window_start_s, window_end_s, n, stress_Pa, temp_K, flow_m3s, "
               "dp_Pa, dp_sd_Pa, viscosity_Pas, width_m, conductivity_m3, permeability_m2, "
               "uncertainty_pct, k_uncertainty_pct, drift, time_at_stress_s, flags")


def results(test_id, newest=True):
    con = db(dbp)
    q = "SELECT %s FROM result WHERE test_id = ? ORDER BY stage_idx, id" % RESULT_COLS
    rows = [tuple(r) for r in con.execute(q, (test_id,))]
    con.close()
    return rows


def raw_digest(test_id):
    con = db(dbp)
    r = con.execute("SELECT count(*), total(value), total(value * tick) FROM sample "
                    "WHERE test_id = ?", (test_id,)).fetchone()
    con.close()
    return tuple(r)


p = fracrig("run", rec, "--config", conf, "-q")
check(p.returncode == 0, "the simulated test completes (%d: %s)" % (p.returncode, p.stderr.strip()))
orig = results(1)
check(len(orig) == 3, "three stages reduced")
raw0 = raw_digest(1)

# --- re-reduce ---------------------------------------------------------------
p = fracrig("replay", "1", "--config", conf, "--reduce-only")
check(p.returncode == 0 and "3 identical to the last digit" in p.stdout,
      "replay --reduce-only: all 3 stages identical (%d: %s %s)" % (p.returncode, p.stdout, p.stderr))
again = results(1)
check(len(again) == 6, "re-reduction added 3 result rows, kept the old ones (%d)" % len(again))
check(again[0::2] == orig and again[1::2] == orig,
      "the new results equal the stored ones in every column, to the last digit")
check(all(r[1] == "darcy-1" for r in again), "the new results are tagged with the method version")
check(raw_digest(1) == raw0, "the raw samples are untouched by a re-reduction")

# --- re-drive through the replay backend -------------------------------------
p = fracrig("replay", "1", "--config", conf, "--as", "regression of test 1")
check(p.returncode == 0 and "3 of 3 results identical" in p.stdout,
      "replay (re-drive): 3 of 3 results identical (%d: %s %s)" % (p.returncode, p.stdout, p.stderr))
con = db(dbp)
t2 = con.execute("SELECT name, status, backend, n_ticks FROM test WHERE id = 2").fetchone()
t1 = con.execute("SELECT n_ticks FROM test WHERE id = 1").fetchone()
check(t2 is not None and t2["name"] == "regression of test 1" and t2["status"] == "completed"
      and t2["backend"] == "replay", "the replay is test 2, named by --as, backend replay")
check(t2 is not None and t2["n_ticks"] == t1["n_ticks"], "the replay ran the same number of ticks")
diff = con.execute("SELECT count(*) FROM sample a JOIN sample b ON b.test_id = 2 AND b.tick = a.tick "
                   "AND b.chan = a.chan WHERE a.test_id = 1 AND a.value IS NOT b.value").fetchone()[0]
check(diff == 0, "the replay recorded every sample exactly as the original (%d differ)" % diff)
con.close()
check(results(2) == orig, "the replayed test's results equal the original's to the last digit")
p = fracrig("replay", "1", "--config", conf, "--speed", "200000")
check(p.returncode == 0 and "3 of 3 results identical" in p.stdout, "replay --speed N paces it and still matches")
p = fracrig("replay", "99", "--config", conf)
check(p.returncode == 2 and "99" in p.stderr, "replay of a missing test: exit 2 (bad input), naming it (%d)"
      % p.returncode)
p = fracrig("replay", "99", "--config", conf, "--reduce-only")
check(p.returncode == 2 and "99" in p.stderr, "replay --reduce-only of a missing test: exit 2 (%d)" % p.returncode)
p = fracrig("replay", "1", "--config", conf, "--speed", "fast")
check(p.returncode == 2 and "--speed 'fast'" in p.stderr, "a bad --speed is refused")

# --- a sequencer that would now act differently stops the replay -------------
bad = os.path.join(work, "tampered.db")
shutil.copy(dbp, bad)
con = db(bad)
con.execute("UPDATE test SET recipe_text = replace(recipe_text, 'stress = 3 MPa, 9 MPa', "
            "'stress = 3 MPa, 10 MPa') WHERE id = 1")
con.commit()
con.close()
p = fracrig("replay", "1", "--config", conf, "--db", bad)
check(p.returncode == 1 and "stress_sp = 10000000" in p.stderr and "the recording has 9000000" in p.stderr,
      "a divergent replay stops at the first set point that differs (%d: %s)" % (p.returncode, p.stderr.strip()))

# --- CSV import of a test recorded elsewhere ----------------------------------
cols = [("stress_sp", "MPa", 1e-6, 0), ("stress", "MPa", 1e-6, 0), ("ramp_sp", "MPa/min", 60e-6, 0),
        ("flow_sp", "mL/min", 6e7, 0), ("flow", "mL/min", 6e7, 0), ("bpr_sp", "kPa", 1e-3, 0),
        ("p_in", "kPa", 1e-3, 0), ("p_out", "kPa", 1e-3, 0), ("dp", "kPa", 1e-3, 0),
        ("temp_sp", "C", 1, -273.15), ("temp", "C", 1, -273.15), ("width_l", "mm", 1e3, 0),
        ("width_r", "mm", 1e3, 0), ("route_sp", "", 1, 0), ("status", "", 1, 0)]
con = db(dbp)
rows = {}
for tick, t, ch, v in con.execute("SELECT f.tick, f.t_s, c.name, s.value FROM frame f JOIN sample s "
                                  "USING (test_id, tick) JOIN channel c ON c.id = s.chan "
                                  "WHERE f.test_id = 1 ORDER BY f.tick"):
    rows.setdefault(tick, {"t": t})[ch] = v
con.close()
csvp = os.path.join(work, "other-rig.csv")
with open(csvp, "w") as f:
    f.write(",".join(["t (s)"] + ["%s (%s)" % (c, u) if u else c for c, u, _, _ in cols]) + "\n")
    for tick in sorted(rows):
        r = rows[tick]
        cells = [repr(r["t"])] + ["" if r.get(c) is None else repr(r[c] * k + off) for c, _, k, off in cols]
        f.write(",".join(cells) + "\n")
p = fracrig("import", csvp, rec, "--config", conf)
check(p.returncode == 0 and "imported from" in p.stdout,
      "fracrig import reads the CSV (%d: %s %s)" % (p.returncode, p.stdout, p.stderr))
con = db(dbp)
imp = con.execute("SELECT id, backend, n_ticks FROM test WHERE backend = 'import'").fetchone()
red = con.execute("SELECT max(id) FROM test").fetchone()[0]
con.close()
check(imp is not None and imp["n_ticks"] == t1["n_ticks"], "the import stored every row as a frame")
new = results(red)
check(len(new) == 3, "the imported test was reduced by the live sequencer: 3 stages (%d)" % len(new))
for a, b in zip(new, orig):
    kw_a, kw_b = a[12], b[12]
    check(abs(kw_a - kw_b) / kw_b < 1e-9 and a[2] == b[2],
          "stage %d: the CSV's kw %.12g equals the original %.12g (unit round-off only)" % (a[0] + 1, kw_a, kw_b))
badcsv = os.path.join(work, "bad.csv")
with open(badcsv, "w") as f:
    f.write("t (s),pressure (kPa)\n0,1\n")
p = fracrig("import", badcsv, rec, "--config", conf)
check(p.returncode == 2 and "column 2 'pressure': not a channel" in p.stderr,
      "a CSV column that is no channel is refused, naming it (%s)" % p.stderr.strip())
with open(badcsv, "w") as f:
    f.write("t (s),dp\n0,1\n")
p = fracrig("import", badcsv, rec, "--config", conf)
check(p.returncode == 2 and "'dp': no unit" in p.stderr, "a CSV column without a unit is refused")
with open(badcsv, "w") as f:
    f.write("t (s),dp (kPa)\n0,1\n5,1\n")
p = fracrig("import", badcsv, rec, "--config", conf)
check(p.returncode == 2 and "bad.csv:3:1: t = 5 s: expected 1 s" in p.stderr,
      "a CSV not sampled at the recipe's tick is refused, naming the line")
finish()
