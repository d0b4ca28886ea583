"""The machine formats: JSON reports validate against schema/report.schema.json
(python3-jsonschema), a broken report does not; the stage CSV and the raw
samples CSV carry units in their headers and read back with Python's csv
module (the way pandas and Excel read them)."""
import csv
import io
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from common import SRC, check, db, finish, fracrig, load_json, tmpdir  # noqa: E402

try:
    import jsonschema
except ImportError:
    print("SKIP: python3-jsonschema is not installed (apt-get install python3-jsonschema)")
    sys.exit(77)

work = tmpdir()
dbp = os.path.join(work, "s.db")
with open(os.path.join(SRC, "schema", "report.schema.json")) as f:
    schema = json.load(f)
jsonschema.Draft202012Validator.check_schema(schema)
val = jsonschema.Draft202012Validator(schema)

reps = []
for recipe in ("etc/recipes/baseline-3-27.ini", "etc/recipes/fines-10pct-3-27.ini"):
    p = fracrig("run", recipe, "--db", dbp, "--reports", work, "-q")
    check(p.returncode == 0, "%s runs (%s)" % (recipe, p.stderr.strip()))
for i in (1, 2):
    rep = load_json(os.path.join(work, "test-%d.json" % i))
    reps.append(rep)
    errs = [e.message for e in val.iter_errors(rep)]
    check(not errs, "test %d: report validates (%s)" % (i, errs[:3]))
    check(rep["report_version"] == schema["version"], "test %d: report_version == schema version" % i)

bad = json.loads(json.dumps(reps[0]))
bad["report_version"] = 2
check(not val.is_valid(bad), "a report_version 2 does not validate")
bad = json.loads(json.dumps(reps[0]))
del bad["stages"][0]["conductivity_um2cm"]
check(not val.is_valid(bad), "a stage without its conductivity does not validate")
bad = json.loads(json.dumps(reps[0]))
bad["stages"][0]["dp_kPa"] = "1.9"
check(not val.is_valid(bad), "a number written as a string does not validate")

# --- stage CSV: units in the headers, one row per reduced stage ---
p = fracrig("report", "1", "--db", dbp, "--format", "csv")
rows = list(csv.DictReader(io.StringIO(p.stdout)))
check(len(rows) == 5, "csv: five stage rows")
for col in ("closure_stress_MPa", "dp_kPa", "conductivity_mDft", "permeability_D", "uncertainty_pct"):
    check(col in rows[0], "csv: column %s" % col)
check(abs(float(rows[2]["conductivity_um2cm"]) - reps[0]["stages"][2]["conductivity_um2cm"]) < 1e-3 *
      reps[0]["stages"][2]["conductivity_um2cm"], "csv and json agree on stage 3's kw")

# --- raw samples CSV: one row per frame, SI units in the headers ---
p = fracrig("report", "1", "--db", dbp, "--format", "samples-csv")
check(p.returncode == 0, "samples-csv exits 0 (%s)" % p.stderr.strip())
r = csv.reader(io.StringIO(p.stdout))
head = next(r)
data = list(r)
with db(dbp) as con:
    n = con.execute("SELECT n_ticks FROM test WHERE id = 1").fetchone()[0]
    dp100 = con.execute("SELECT value FROM raw_samples WHERE test_id = 1 AND channel = 'dp' "
                        "ORDER BY t_s LIMIT 1 OFFSET 100").fetchone()[0]
check(head[:2] == ["t_s", "stage"], "samples-csv: starts with t_s, stage (%s)" % head[:2])
for col in ("dp_Pa", "flow_m3_per_s", "temp_K", "width_l_m", "stress_Pa", "status_bits"):
    check(col in head, "samples-csv: column %s" % col)
check(not any("/" in h for h in head), "samples-csv: no '/' in a header (%s)" % head)
check(len(data) == n, "samples-csv: one row per frame (%d == %d)" % (len(data), n))
check(all(len(x) == len(head) for x in data), "samples-csv: every row has every column")
check(abs(float(data[100][head.index("dp_Pa")]) - dp100) <= 1e-6 * abs(dp100) + 1e-9,
      "samples-csv: row 100's dp equals raw_samples (%s vs %s)" % (data[100][head.index("dp_Pa")], dp100))
stages = sorted({x[1] for x in data if x[1]})
check(stages == ["1", "2", "3", "4", "5"], "samples-csv: stages 1-5 (1-based) %s" % stages)
p = fracrig("report", "1", "2", "--db", dbp, "--format", "samples-csv")
check(p.returncode == 2 and "only html overlays several" in p.stderr,
      "samples-csv refuses two tests (%d: %s)" % (p.returncode, p.stderr.strip()))
finish()
