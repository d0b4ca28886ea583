"""fracrig run on the cfd-dem tier, stopped by a safety limit: the paper's
cell with a 5-grain RVE, a two-stage recipe (3 and 9 MPa, 2 min holds).

1. Clean brine with max_dp at 7.5 kPa: stage 1 measures (dp 6.4 kPa), and
   the ramp to 9 MPa crosses the limit.  The run exits 1 with a message
   naming the stage, the channel, the value and the limit; the database
   keeps every tick up to the abort (one frame a tick, the last one over
   the limit), stage 1 measured and stage 2 aborted; the reports are
   written for the stage done (JSON, CSV, HTML), and say 'aborted'.
The 10 % fines recipe stops the same way in stage 1 (its inlet clogs some
15 s after the fines arrive), but 13 s of fines on the rig cost about 9
CPU-s even on this RVE: that case is measured by hand (the README's cfd-dem
rig runs), not here.
2. The clean recipe through brine of 200 mPa.s at 40 mL/min, on a pack held
   at 0.2 MPa then ramped to 0.3 MPa: the pump starts only at the first
   closure (the sequencer's order), stage 1 measures a dp of about 184 kPa,
   and when the ramp re-settles the pack the fluid's push (p_out + dp above
   the closure) would lift the slabs, and the tier refuses it; the driver's
   message carries the tier's reason (the dp, the closure, what was
   expected), not the bare "value out of range" it gave before.  (Before
   the pump waited for the closure, the same recipe at 3 MPa reached this
   refusal in the first ramp, with the pump running on an unloaded pack.)
3. The rate step-down on the same clean recipe (rate_step_at = 50 %) with
   max_dp at 10 kPa: stage 1's dp of 6.3 kPa at 200 mL/min passes 5 kPa,
   the pump steps to 100 mL/min, and the test (stage 1 alone) completes,
   measured at 100 mL/min (stored and in the reports).  The stepped kw is
   not the 200 mL/min one to the noise: this tier solves the Forchheimer
   (Ergun inertial) term, pore Re about 16 at 200 mL/min, so the apparent
   kw at 200 mL/min is some 8 % lower than at 100 mL/min.  Asserted: the
   lower rate reads a kw 0-15 % higher, the direction of inertia.
4. A fines stage with the step-down: one stage at 3 MPa, a 10 mL charge
   of 10 % fines (1 g) in 250 parcels.  The deposits take the pack's dp at
   200 mL/min from 6.3 to some 43 kPa within 15 s of the pump's start
   (mixture Kozeny-Carman).  With max_dp at 40 kPa, the same stage without
   the step-down stops at max_dp (40.4 kPa, 11 s after the pump's start);
   with rate_step_at = 50 % the pump steps down as dp heads past 20 kPa
   (measured: 200 -> 100 mL/min at 14.6 kPa, dp/Q x1.5 a tick, and to 50
   mL/min at 18.3 kPa the next tick, the flow still coming down and dp
   still rising), no frame reaches max_dp, the test completes, and the
   stage is measured at the stepped rate (stage row, result, JSON), its kw
   (10.8 um2.cm) well under the clean pack's.
The pack cache goes to a private directory (XDG_CACHE_HOME)."""
import json
import os
import re
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from common import SRC, check, db, finish, fracrig, read, tmpdir, write  # noqa: E402

work = tmpdir()
env = dict(os.environ, XDG_CACHE_HOME=os.path.join(work, "cache"))
scene = write(os.path.join(work, "small.ini"), "[scene]\nbase = %s\n[grains]\nrve = 5\n"
              % os.path.join(SRC, "etc", "scenes", "cfd-dem.ini"))
recipe = read("etc/recipes/fines-10pct-3-27.ini")
for old, new in (("stress = 3 MPa to 27 MPa step 6 MPa", "stress = 3 MPa, 9 MPa"),
                 ("hold = 1 h", "hold = 2 min"), ("ramp = 0.7 MPa/min", "ramp = 5 MPa/min"),
                 ("window = 10 min", "window = 1 min"), ("timeout = 2 h", "timeout = 20 min"),
                 ("measure = 10 min", "measure = 1 min")):
    check(old in recipe, "fixture: '%s' in the shipped fines recipe" % old)
    recipe = recipe.replace(old, new, 1)
# The shipped fines recipe steps its rate down at 80 % of max_dp; cases 1
# and 2 are about what stops a test, so they run without it, and case 3
# sets its own.
recipe, n = re.subn(r"(?m)^rate_(?:step_at|step_factor|min) = .*\n", "", recipe)
check(n == 3, "fixture: the shipped fines recipe's three step-down keys (%d)" % n)
conf = read("etc/fracrig.conf")
check("max_dp = 340 kPa" in conf, "fixture: max_dp in the shipped configuration")


def run(name, text, max_dp):
    r = write(os.path.join(work, name + ".ini"), text)
    c = write(os.path.join(work, name + ".conf"),
              conf.replace("max_dp = 340 kPa", "max_dp = %s kPa" % max_dp, 1))
    dbp = os.path.join(work, name + ".db")
    p = fracrig("run", r, "--sim", scene, "--config", c, "--db", dbp,
                "--reports", os.path.join(work, name), env=env)
    return p, dbp


def stopped(p, dbp, what, stage, max_dp, done):
    err = p.stderr.strip()
    check(p.returncode == 1, "%s: exit 1 (got %d: %s)" % (what, p.returncode, err[-300:]))
    check("Sanitizer" not in p.stderr, what + ": no sanitizer report")
    m = re.search(r"stage (\d)/2 \((\w+) at [\d.]+ MPa\): measured dp ([\d.]+) kPa exceeds "
                  r"max_dp %s kPa" % re.escape(max_dp), err)
    check(m is not None and int(m.group(1)) == stage,
          "%s: the message names stage %d, the channel, the value and the limit (%s)"
          % (what, stage, err))
    with db(dbp) as con:
        t = con.execute("SELECT id, status, reason FROM test").fetchone()
        n, last = con.execute("SELECT count(*), max(tick) FROM frame WHERE test_id = ?",
                              (t["id"],)).fetchone()
        dp = con.execute("SELECT dp FROM frame WHERE test_id = ? AND tick = ?",
                         (t["id"], last)).fetchone()[0]
        st = [r["status"] for r in con.execute("SELECT status FROM stage WHERE test_id = ? "
                                               "ORDER BY idx", (t["id"],))]
        res = con.execute("SELECT count(*) FROM result WHERE test_id = ?", (t["id"],)).fetchone()[0]
    check(t["status"] == "aborted" and "stage %d/2" % stage in (t["reason"] or "")
          and "max_dp" in t["reason"], "%s: recorded aborted with the reason (%s)" % (what, tuple(t)))
    check(n == last + 1 and n > 700, "%s: every tick up to the abort is stored (%d frames, "
          "last tick %d)" % (what, n, last))
    check(dp > float(max_dp) * 1e3, "%s: the last frame's dp %.4g Pa is over the limit" % (what, dp))
    check(st == ["measured"] * done + ["aborted"] and res == done,
          "%s: %d stage(s) measured, then the aborted one (%s, %d results)" % (what, done, st, res))
    paths = re.findall(r"^report:\s+(\S+)$", p.stdout, re.M)
    check(len(paths) == 3 and all(os.path.getsize(f) > 100 for f in paths),
          "%s: the three reports are written and named (%s)" % (what, p.stdout.strip()))
    js = [f for f in paths if f.endswith(".json")]
    rep = json.load(open(js[0])) if js else {}
    check(rep.get("test", {}).get("status") == "aborted" and len(rep.get("stages", [])) == done + 1,
          "%s: the JSON report says aborted, with %d stage(s) (%s)"
          % (what, done + 1, [s.get("status") for s in rep.get("stages", [])]))
    return rep


clean = recipe.replace("fraction = 10 %", "fraction = 0 %", 1)
p, dbp = run("clean", clean, "7.5")
rep = stopped(p, dbp, "clean, max_dp 7.5 kPa", 2, "7.5", 1)
kw200 = 0
if rep.get("stages"):
    kw200 = kw = rep["stages"][0].get("conductivity_um2cm") or 0
    check(50 < kw < 150, "stage 1's kw %.4g um2.cm is reported (the clean pack's order)" % kw)
# 3. the rate step-down keeps the dp inside the transducer's range
stepped = clean.replace("ramp = 5 MPa/min", "ramp = 5 MPa/min\nrate_step_at = 50 %", 1) \
    .replace("stress = 3 MPa, 9 MPa", "stress = 3 MPa", 1)
check("rate_step_at" in stepped and "stress = 3 MPa\n" in stepped,
      "fixture: the step-down key and one stage in the recipe")
p, dbs = run("step", stepped, "10")
check(p.returncode == 0 and "test 1 completed" in p.stdout,
      "rate step-down: the test completes (%d: %s)" % (p.returncode, p.stderr.strip()[-300:]))
with db(dbs) as con:
    ev = [r["msg"] for r in con.execute("SELECT msg FROM event WHERE kind = 'rate'")]
    st = [(r["status"], r["flow_target_m3s"]) for r in
          con.execute("SELECT status, flow_target_m3s FROM stage ORDER BY idx")]
    rs = [r["flow_m3s"] for r in con.execute("SELECT flow_m3s FROM result ORDER BY stage_idx")]
check(len(ev) == 1 and re.search(r"^stage 1: dp [\d.]+ kPa above 5 kPa \(50 % of max_dp 10 kPa\): "
                                 r"pump rate 200 mL/min -> 100 mL/min", ev[0]) is not None,
      "rate step-down: one step, 200 -> 100 mL/min, in the events (%s)" % ev)
check([x[0] for x in st] == ["measured"]
      and all(abs(x[1] * 6e7 - 100) < 1e-6 for x in st)
      and len(rs) == 1 and all(abs(q * 6e7 - 100) < 1.0 for q in rs),
      "rate step-down: the stage measured at 100 mL/min, stage row and result (%s, %s)"
      % (st, rs))
paths = re.findall(r"^report:\s+(\S+)$", p.stdout, re.M)
js = [json.load(open(f)) for f in paths if f.endswith(".json")]
flows = [g.get("flow_mL_min") for g in (js[0].get("stages", []) if js else [])]
check(len(flows) == 1 and all(abs(q - 100) < 1.0 for q in flows),
      "rate step-down: the JSON report gives each stage's rate (%s)" % flows)
csv = [f for f in paths if f.endswith(".csv")]
check(csv and "flow_mL_min" in open(csv[0]).read(), "rate step-down: the CSV has the rate column")
kw100 = (js[0]["stages"][0].get("conductivity_um2cm") or 0) if flows else 0
check(kw200 > 0 and 1.0 <= kw100 / kw200 <= 1.15,
      "rate step-down: stage 1's kw at 100 mL/min %.4g against %.4g at 200 mL/min: higher "
      "by the inertial share, by 0-15 %%" % (kw100, kw200))
# 4. a fines stage that would pass max_dp, held inside it by the step-down
fscene = write(os.path.join(work, "fines.ini"), "[scene]\nbase = %s\n[fines]\n"
               "container_volume = 10 mL\nparcels = 250\n" % scene)
one = recipe.replace("stress = 3 MPa, 9 MPa", "stress = 3 MPa", 1)
check("stress = 3 MPa\n" in one and "fraction = 10 %" in one, "fixture: one fines stage")


def run_fines(name, text):
    r = write(os.path.join(work, name + ".ini"), text)
    c = write(os.path.join(work, name + ".conf"),
              conf.replace("max_dp = 340 kPa", "max_dp = 40 kPa", 1))
    dbp = os.path.join(work, name + ".db")
    return fracrig("run", r, "--sim", fscene, "--config", c, "--db", dbp,
                   "--reports", os.path.join(work, name), env=env), dbp


p, dbn = run_fines("fines-nostep", one)
check(p.returncode == 1 and re.search(r"stage 1/1 \(stabilize at 3 MPa\): measured dp [\d.]+ kPa "
                                      r"exceeds max_dp 40 kPa", p.stderr) is not None,
      "fines, no step-down: the deposits take dp over max_dp 40 kPa (%d: %s)"
      % (p.returncode, p.stderr.strip()[-300:]))
p, dbf = run_fines("fines-step", one.replace("ramp = 5 MPa/min", "ramp = 5 MPa/min\n"
                                             "rate_step_at = 50 %", 1))
check(p.returncode == 0 and "test 1 completed" in p.stdout,
      "fines with the step-down: the test completes (%d: %s)" % (p.returncode, p.stderr.strip()[-300:]))
with db(dbf) as con:
    ev = [(r["t_s"], r["msg"]) for r in con.execute("SELECT t_s, msg FROM event WHERE kind = 'rate' "
                                                    "ORDER BY id")]
    at = con.execute("SELECT t_at_stress_s, status, flow_target_m3s FROM stage").fetchone()
    top = con.execute("SELECT max(dp) FROM frame").fetchone()[0]
    rs = [r["flow_m3s"] for r in con.execute("SELECT flow_m3s FROM result")]
steps = [re.search(r"^stage 1: dp ([\d.]+) kPa (?:above|\(dp/Q x[\d.]+ a tick\) heading 2 ticks "
                   r"ahead above) 20 kPa \(50 % of max_dp 40 kPa\): pump rate ([\d.]+) mL/min -> "
                   r"([\d.]+) mL/min", m) for _, m in ev]
check(ev and all(steps) and float(steps[0].group(2)) == 200 and at is not None
      and all(t >= at["t_at_stress_s"] for t, _ in ev),
      "fines with the step-down: the rate steps from 200 mL/min once the fines arrive (%s)" % ev)
q = float(steps[-1].group(3)) if ev and all(steps) else 0
check(top is not None and top < 40e3, "fines with the step-down: no frame reaches max_dp (max %s Pa)"
      % top)
check(at is not None and at["status"] == "measured" and 0 < q < 200
      and abs(at["flow_target_m3s"] * 6e7 - q) < 1e-6 and len(rs) == 1 and abs(rs[0] * 6e7 - q) < 1,
      "fines with the step-down: measured at the stepped rate %g mL/min (stage %s, result %s)"
      % (q, tuple(at) if at else None, rs))
paths = re.findall(r"^report:\s+(\S+)$", p.stdout, re.M)
js = [json.load(open(f)) for f in paths if f.endswith(".json")]
g = js[0]["stages"][0] if js and js[0].get("stages") else {}
check(len(paths) == 3 and js[0]["test"]["status"] == "completed"
      and abs(g.get("flow_mL_min", 0) - q) < 1 and 0 < g.get("conductivity_um2cm", 0) < 0.5 * kw200,
      "fines with the step-down: the three reports, the JSON's rate %s mL/min and kw %s um2.cm "
      "(clean %.4g)" % (g.get("flow_mL_min"), g.get("conductivity_um2cm"), kw200))
# 2. the tier's refusal reaches the engineer with its reason
thick = write(os.path.join(work, "thick.ini"), "[scene]\nbase = %s\n[fluid]\nviscosity = 200 mPa.s\n"
              % scene)
lift = clean
for old, new in (("stress = 3 MPa, 9 MPa", "stress = 0.2 MPa, 0.3 MPa"),
                 ("flow = 200 mL/min", "flow = 40 mL/min")):
    check(old in lift, "fixture: '%s' in the clean recipe" % old)
    lift = lift.replace(old, new, 1)
r = write(os.path.join(work, "lift.ini"), lift)
dbl = os.path.join(work, "lift.db")
p = fracrig("run", r, "--sim", thick, "--db", dbl, "--reports", os.path.join(work, "lift"), env=env)
err = p.stderr.strip()
m = re.search(r"driver: sim: advancing 1 s at t = [\d.]+ s failed: out of range: dp ([\d.]+) kPa "
              r"above the closure ([\d.]+) MPa", err)
check(p.returncode == 1 and m is not None and float(m.group(1)) > 100
      and "value out of range" not in err and "expected p_out + dp <= the closure" in err,
      "a lifting push on the rig: exit 1 and the tier's reason in the message (%s)" % err[-400:])
# the tier begins no stage of its own on the rig: its message must not name
# a "stage 0" beside the sequencer's "stage 1/N"
check("at stage 0" not in err and re.search(r"stage \d+/\d+", err) is not None,
      "a lifting push on the rig: the stage named once, the sequencer's (%s)" % err[-400:])
with db(dbl) as con:
    t = con.execute("SELECT status FROM test").fetchone()
check(t is not None and t["status"] != "completed",
      "a lifting push on the rig: the test is not recorded as completed (%s)"
      % (tuple(t) if t else None))
finish()
