"""fracsim calibrate and fracsim validate --fidelity T on real scene files.

calibrate --from analytic (the self-check: the continuum fitted to the
analytic tier, which solves the same model in closed form, must reproduce
it) on two scenes with one held back: exit 0, the fitted scenes agree
within 5 % and the held-out one within 10 %, the mechanics closures come
back as the scene's own (the two tiers share those laws exactly), every
value carries its source, and the file it writes is a scene fracsim runs.
calibrate --from cfd-dem on two tiny V5 runs (a 5-grain RVE) with V6's
slow run held back: every closure written with its source, the fines
closures fitted from the two runs, erosion off (the tier erodes nothing),
an agreement line per run whose verdict is its number against 5 or 10 %,
each miss saying by how much and which closure the continuum lacks, and
the file a scene fracsim runs.  Bad input is one line and leaves no file,
a scene the cfd-dem tier refuses included.  validate --fidelity analytic
prints both tiers with their differences; --fidelity dem (a small box, so
it takes seconds) answers the mechanics rows and says n/a for the fines
rows."""
import os
import re
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from common import SRC, check, finish, tmpdir, write  # noqa: E402

FRACSIM = os.environ.get("FRACSIM", os.path.join(SRC, "build", "sim", "fracsim"))


def fracsim(*args):
    return subprocess.run([FRACSIM, *args], cwd=SRC, capture_output=True, text=True, timeout=600)


def agreement(stdout):
    """{(kind, scene): (percent, verdict)} from the agreement lines."""
    out = {}
    for m in re.finditer(r"^  (fitted|held out)\s+(\S+)\s+([0-9.]+) %.*tolerance (\d+) %: (\w+)$",
                         stdout, re.M):
        out[(m.group(1), m.group(2))] = (float(m.group(3)), int(m.group(4)), m.group(5))
    return out


def keys(path):
    """The file's KEY = VALUE lines, each with the comment lines just above."""
    out, comment = {}, []
    with open(path) as f:
        for ln in f:
            ln = ln.rstrip("\n")
            if ln.startswith(";"):
                comment.append(ln[1:].strip())
            elif "=" in ln:
                k, v = [x.strip() for x in ln.split("=", 1)]
                out[k] = (v, " ".join(comment))
                comment = []
            else:
                comment = []
    return out


work = tmpdir()

# --- calibrate --from analytic: two scenes fitted, one held back ---
out = os.path.join(work, "cal.ini")
p = fracsim("calibrate", "--from", "analytic", "etc/scenes/v1-fines.ini", "etc/scenes/v6-rate.ini",
            "--hold-out", "etc/scenes/v5-viscosity.ini", "--out", out)
check(p.returncode == 0, "calibrate --from analytic exits 0 (%d: %s)" % (p.returncode, p.stderr))
ag = agreement(p.stdout)
check(set(ag) == {("fitted", "v1-fines.ini"), ("fitted", "v6-rate.ini"),
                  ("held out", "v5-viscosity.ini")}, "an agreement line per scene: %s" % ag)
for (kind, name), (pct, tol, verdict) in ag.items():
    want = 5 if kind == "fitted" else 10
    check(tol == want and pct <= want and verdict == "pass",
          "%s %s agrees within %d %% (%.2f %%, %s)" % (kind, name, want, pct, verdict))
check(os.path.exists(out) and not [f for f in os.listdir(work) if f.startswith("cal.ini.")],
      "the file is written, no temporary left beside it")
k = keys(out) if os.path.exists(out) else {}
for key in ["embedment_ref", "stress_exponent", "modulus_exponent", "size_exponent", "permeability",
            "compressibility", "pack_modulus", "filtration", "bridging_gain", "strain_share",
            "detach_drag", "detach_exponent", "damage", "damage_drag_exponent"]:
    check(key in k and ("fitted to analytic runs of" in k[key][1] or "fitted with" in k[key][1]
                        or "kept from paper.ini" in k[key][1]),
          "%s is written with its source (%s)" % (key, k.get(key)))


def num(key):
    return float(k[key][0].split()[0]) if key in k else float("nan")


# the two tiers share the mechanics: the fit gives paper.ini's own values back
check(abs(num("permeability") / 850 - 1) < 1e-6, "k0 back to 850 D (%s)" % (k.get("permeability"),))
check(abs(num("compressibility") / -0.028 - 1) < 1e-6, "alpha back to -0.028 1/MPa")
check(abs(num("pack_modulus") / 400 - 1) < 1e-6, "pack modulus back to 400 MPa")
check(abs(num("embedment_ref") / 40 - 1) < 1e-4, "d_ref back to 40 um (%s)" % (k.get("embedment_ref"),))
check(abs(num("stress_exponent") - 2.0 / 3.0) < 1e-4, "n back to 2/3 (%s)" % (k.get("stress_exponent"),))
check(abs(num("size_exponent") - 0.5) < 1e-4, "m back to 0.5 (two meshes in the runs)")
check("one modulus in every run" in k.get("modulus_exponent", ("", ""))[1],
      "b is kept, and says why (one modulus)")
check(abs(num("damage") / 0.093 - 1) < 0.05, "beta within 5 %% of paper.ini's (%s)" % (k.get("damage"),))
check(re.search(r"^\[scene\]\nbase = /", open(out).read() if os.path.exists(out) else "", re.M)
      is not None, "the file starts from an absolute base")
# the written file is a scene: fracsim runs it on the continuum tier
p2 = fracsim("run", out, "--fidelity", "continuum")
check(p2.returncode == 0 and re.search(r"^5\s", p2.stdout, re.M) is not None,
      "fracsim run on the written scene (%s)" % p2.stderr.strip())
check("paper.ini's fitted knobs" in p.stdout, "the knobs of paper.ini are reported")

# the continuum fitted to itself changes nothing: 0 % everywhere
out2 = os.path.join(work, "self.ini")
p = fracsim("calibrate", "--from", "continuum", "etc/scenes/v6-rate.ini", "--out", out2)
ag = agreement(p.stdout)
check(p.returncode == 0 and ag.get(("fitted", "v6-rate.ini"), (1,))[0] < 1e-6,
      "continuum from continuum agrees exactly: %s" % ag)

# --- the hertz laws: calibrate recovers known constants from the continuum ---
# Synthetic runs of the continuum with the hertz-plastic embedment and the
# hertz pack at constants unlike the defaults, on 1000 and 3000 MPa grains
# (0..35 MPa, no flow, holds of 24 embedment times so the dents settle):
# starting from paper.ini's paper laws, calibrate must choose both hertz
# laws and give every constant back within 1 %.
truth = {"hardness": 120.0, "face_contacts": 1.2, "force_spread": 0.3, "contact_growth": 2.0,
         "compaction": 1.45, "compaction_exponent": 0.6, "compaction_offset": -0.01}
syn = []
for e in (1000, 3000):
    path = os.path.join(work, "syn-%d.ini" % e)
    write(path, "[scene]\nbase = %s\n\n[embedment]\nlaw = hertz-plastic\nhardness = 120 MPa\n"
          "face_contacts = 1.2\nforce_spread = 0.3\ncontact_growth = 2\n\n[proppant]\n"
          "modulus = %d MPa\npack_law = hertz\ncompaction = 1.45\ncompaction_exponent = 0.6\n"
          "compaction_offset = -0.01\n\n[schedule]\nstress = 0 MPa to 35 MPa step 5 MPa\n"
          "hold = 2 h\nflow = 0 mL/min\n" % (os.path.join(SRC, "etc", "scenes", "paper.ini"), e))
    syn.append(path)
out3 = os.path.join(work, "hertz.ini")
p = fracsim("calibrate", "--from", "continuum", *syn, "--out", out3)
check(p.returncode == 0, "calibrate --from continuum on the hertz scenes exits 0 (%d: %s)"
      % (p.returncode, p.stderr.strip()))
k = keys(out3) if os.path.exists(out3) else {}
check(k.get("law", ("",))[0] == "hertz-plastic" and k.get("pack_law", ("",))[0] == "hertz",
      "both hertz laws chosen (%s, %s)" % (k.get("law"), k.get("pack_law")))
for key, want in truth.items():
    got = num(key)
    check(abs(got - want) <= 0.01 * abs(want), "%s recovered within 1 %%: %g (true %g)"
          % (key, got, want))
check(abs(num("permeability") / 850 - 1) < 0.01, "k0 recovered (%s)" % (k.get("permeability"),))
check("embedment_ref" not in k and "pack_modulus" not in k,
      "the paper laws' keys are not written beside the hertz laws")
ag = agreement(p.stdout)
check(all(v[0] < 1.0 for v in ag.values()) and len(ag) == 2,
      "the fitted continuum reproduces the synthetic runs within 1 %%: %s" % ag)

# --- calibrate --from cfd-dem: two tiny V5 runs fitted, V6's slow one held back ---
# A 5-grain RVE, 100 parcels and 6 s of brine after the fines (a second each): this checks the machinery
# (the file, its sources, the agreement and its verdict), not the figures;
# the pack cache goes to a private directory.
cenv = dict(os.environ, XDG_CACHE_HOME=os.path.join(work, "cache"))
V5 = os.path.join(SRC, "etc", "scenes", "v5-viscosity.ini")


def tiny(name, visc, flow):
    return write(os.path.join(work, name),
                 "[scene]\nbase = %s\n[numerics]\nfidelity = cfd-dem\n[grains]\nrve = 5\n"
                 "[fines]\nparcels = 100\n[schedule]\nviscosity = %s\n[stage 2]\nhold = 6 s\n"
                 "flow = %s\n" % (V5, visc, flow))


cfd = [tiny("cd-10.ini", "10 mPa.s", "200 mL/min"), tiny("cd-20.ini", "20 mPa.s", "200 mL/min")]
cfd_hold = tiny("cd-q100.ini", "10 mPa.s", "100 mL/min")
out4 = os.path.join(work, "cfddem.ini")
p = subprocess.run([FRACSIM, "calibrate", "--from", "cfd-dem", *cfd, "--hold-out", cfd_hold,
                    "--out", out4], cwd=SRC, capture_output=True, text=True, timeout=600, env=cenv)
ag = agreement(p.stdout)
check(set(ag) == {("fitted", "cd-10.ini"), ("fitted", "cd-20.ini"), ("held out", "cd-q100.ini")},
      "cfd-dem: an agreement line per scene (%d: %s %s)" % (p.returncode, ag, p.stderr[-300:]))
for (kind, name), (pct, tol, verdict) in ag.items():
    want = 5 if kind == "fitted" else 10
    check(tol == want and verdict == ("pass" if pct <= want else "MISS"),
          "cfd-dem: %s %s judged against %d %%: %.2f %% is %s" % (kind, name, want, pct, verdict))
# the fines fit starts where both tiers retain and lose alike: from
# paper.ini's closures it stepped across the capture law's drag cliff and
# left the loss 370 % off the tier's (the retained share 36 %)
byq = re.findall(r"^  fitted .*\n {12}largest by quantity, %: (.*)$", p.stdout, re.M)
byq = [dict((m.rsplit(" ", 1)[0], float(m.rsplit(" ", 1)[1])) for m in b.split(", ")) for b in byq]
check(len(byq) == 2 and all(b.get("loss", 1e9) < 10 and b.get("retained share", 1e9) < 10 for b in byq),
      "cfd-dem: the fitted runs' loss and retained share within 10 %% (%s)" % byq)
missed = [v for v in ag.values() if v[2] == "MISS"]
check(p.returncode == (1 if missed else 0), "cfd-dem: the exit status is the verdict (%d, %d missed)"
      % (p.returncode, len(missed)))
# every miss says by how much and which closure the continuum lacks
lacks = re.findall(r"^ {12}missed by ([0-9.]+) % \(of the (\d+) %\); the continuum lacks (\S.*)$",
                   p.stdout, re.M)
check(len(lacks) == len(missed) and all(
    abs(float(b) - (v[0] - v[1])) < 0.011 for (b, _, _), v in zip(lacks, missed)),
      "cfd-dem: a 'missed by' line under each miss, its size the excess (%s)" % lacks)
check(all(re.match(r"the (pack law|embedment law|permeability-stress law|damage|capture law)", w)
          for _, _, w in lacks), "cfd-dem: each names the closure the continuum lacks")
check(os.path.exists(out4) and not [f for f in os.listdir(work) if f.startswith("cfddem.ini.")],
      "cfd-dem: the file is written (even when it misses), no temporary left")
k = keys(out4) if os.path.exists(out4) else {}
sources = ("fitted to cfd-dem runs of", "fitted with", "kept from paper.ini", "from the cfd-dem runs",
           "The embedment law:", "The pack law:")
check(len(k) > 10 and all(any(x in k[key][1] for x in sources) for key in k if key != "base"),
      "cfd-dem: every closure has its source line: %s"
      % [(key, v[1][:60]) for key, v in k.items() if not any(x in v[1] for x in sources)])
for key in ("filtration", "damage"):
    check(key in k and re.search(r"(fitted to|from) the cfd-dem runs of cd-10.ini, cd-20.ini|"
                                 r"^fitted to cfd-dem runs of cd-10.ini, cd-20.ini", k[key][1]),
          "cfd-dem: %s comes from the two runs' fines (%s)" % (key, k.get(key)))
check("too few for every fines closure" in k.get("detach_exponent", ("", ""))[1],
      "cfd-dem: two fines stages hold the drag law's steepness, and say why (%s)"
      % (k.get("detach_exponent"),))
# at 15 MPa neither tier erodes the slabs: the runs do not determine it
check("neither tier erodes in these runs" in k.get("erosion_mass", ("", ""))[1]
      and num("erosion_mass") == 0.135, "cfd-dem: erosion kept, and says why (%s)"
      % (k.get("erosion_mass"),))
p2 = fracsim("run", out4, "--fidelity", "continuum")
check(p2.returncode == 0 and re.search(r"^5\s", p2.stdout, re.M) is not None,
      "cfd-dem: the written scene loads and runs (%s)" % p2.stderr.strip()[-200:])

# a scene the cfd-dem tier refuses (the brine would lift the slabs): one
# line naming it, non-zero, no file
lift = write(os.path.join(work, "cd-lift.ini"),
             "[scene]\nbase = %s\n[numerics]\nfidelity = cfd-dem\n[grains]\nrve = 5\n"
             "[fluid]\nviscosity = 200 mPa.s\n[schedule]\nstress = 0.3 MPa\nhold = 10 s\n"
             "flow = 400 mL/min\n" % os.path.join(SRC, "etc", "scenes", "paper.ini"))
bad = os.path.join(work, "bad-cfd.ini")
p = subprocess.run([FRACSIM, "calibrate", "--from", "cfd-dem", lift, cfd[0], "--out", bad], cwd=SRC,
                   capture_output=True, text=True, timeout=600, env=cenv)
err = p.stderr.strip().splitlines()
check(p.returncode != 0 and len(err) == 1 and lift in err[0] and "cfd-dem" in err[0]
      and "above the closure" in err[0],
      "cfd-dem refuses a scene: non-zero, one line naming it and why (%d: %r)" % (p.returncode, err))
check(not [f for f in os.listdir(work) if f.startswith("bad-cfd.ini")], "cfd-dem refusal: no file left")

# --- bad input: one line, non-zero, no file ---
for args, what in [(["--from", "nosuch", "etc/scenes/v1-fines.ini"], "unknown tier"),
                   (["--from", "analytic", "etc/scenes/no-such.ini"], "missing scene"),
                   (["--from", "analytic", "etc/scenes/v1-fines.ini", "--hold-out",
                     "etc/scenes/no-such.ini"], "missing hold-out scene")]:
    bad = os.path.join(work, "bad.ini")
    p = fracsim("calibrate", *args, "--out", bad)
    check(p.returncode != 0 and len(p.stderr.strip().splitlines()) == 1,
          "%s: non-zero and one line (%d: %r)" % (what, p.returncode, p.stderr))
    check(not [f for f in os.listdir(work) if f.startswith("bad.ini")], "%s: no file left" % what)
p = fracsim("calibrate", "--from", "analytic", "etc/scenes/v1-fines.ini", "--out",
            os.path.join(work, "no-dir", "x.ini"))
check(p.returncode != 0 and len(p.stderr.strip().splitlines()) == 1 and "--out" in p.stderr,
      "unwritable --out: one line naming --out (%r)" % p.stderr)
p = fracsim("calibrate", "--from", "analytic", "etc/scenes/v1-fines.ini")
check(p.returncode == 2 and p.stderr.startswith("usage: fracsim calibrate"), "no --out: usage")

# --- validate --fidelity analytic: both tiers, the differences, directions ---
p = fracsim("validate", "--fidelity", "analytic")
rows = [ln for ln in p.stdout.splitlines() if re.match(r"^V[1-7] ", ln)]
check(p.returncode == 0 and len(rows) == 18, "validate --fidelity analytic: 18 rows, exit 0")
check("beside it the continuum tier" in p.stdout and all(re.search(r"[+-][0-9.e+-]+ \([+-][0-9.]+ %\)", r)
                                                         for r in rows),
      "every analytic row has its difference from the continuum")
check(re.search(r"^directions: (\d+) of \1 as the paper's$", p.stdout, re.M) is not None,
      "every direction as the paper's (analytic)")

# --- validate --fidelity dem: n/a for the fines rows ---
scenes = os.path.join(work, "scenes")
shutil.copytree(os.path.join(SRC, "etc", "scenes"), scenes)
# the smallest box the dem tier takes (3.5 of the largest grains) and three
# stresses instead of eight: this test checks the table, not the numbers
with open(os.path.join(scenes, "v2-embedment.ini")) as f:
    text = f.read().replace("stress = 0 MPa to 35 MPa step 5 MPa", "stress = 5 MPa, 20 MPa, 35 MPa")
write(os.path.join(scenes, "v2-embedment.ini"), text + "\n[grains]\nrve = 5\n")
p = fracsim("validate", "--fidelity", "dem", "--scenes", scenes)
rows = [ln for ln in p.stdout.splitlines() if re.match(r"^V[1-7] ", ln)]
na = [r for r in rows if "n/a: tier has no fines" in r]
check(len(rows) == 18 and len(na) == 15, "dem: 18 rows, 15 of them n/a (%d, %d)" % (len(rows), len(na)))
check(all(r.split()[0] in ("V1", "V4", "V5", "V6", "V7") and r.rstrip().endswith("n/a") for r in na),
      "the n/a rows are the fines rows, and neither pass nor fail")
mech = [r for r in rows if r.split()[0] in ("V2", "V3")]
check(len(mech) == 3 and all(re.search(r"\d", r.split("  ")[0]) for r in mech)
      and all(re.search(r"(pass|FAIL)$", r) for r in mech), "dem answers V2 and V3 with numbers")
m = re.search(r"^18 rows, (\d+) failed, 15 n/a \(the dem tier has no fines\)$", p.stdout, re.M)
check(m is not None, "dem summary names the n/a rows:\n" + p.stdout[-400:])
if m:
    check(p.returncode == (1 if int(m.group(1)) else 0), "dem exit status follows the failures")

finish()
