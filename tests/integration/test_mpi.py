"""fracsim sweep and fracsim stress under mpirun: the cases spread over the
ranks (each rank runs i mod size, as FRACSIM_PAR_TRACE shows) and rank 0
writes the serial output byte for byte, with 2 and 3 ranks; a combination that fails
is reported with its case index in the serial words, the others' rows are
written, and the exit status is the serial one.  The case map's unit test
(test_par) passes under mpirun too, and the dynamic schedule
(FRACSIM_SCHEDULE=dynamic) writes the same bytes.  A plain fracsim does not
start MPI.

Skips (77) when the build has no MPI (-Dmpi) or no mpirun is on PATH;
.ci/install-deps installs openmpi-bin so that CI runs it.  Every mpirun is
bounded by a timeout; --oversubscribe lets 3 ranks share 2 cores, and
--allow-run-as-root is what OpenMPI wants from root (CI's containers)."""
import os
import re
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from common import SRC, check, finish  # noqa: E402

FRACSIM = os.environ.get("FRACSIM", os.path.join(SRC, "build", "sim", "fracsim"))
TEST_PAR = os.environ.get("TEST_PAR", "")
MPIRUN = shutil.which("mpirun")
if os.environ.get("FRACRIG_MPI") != "1" or MPIRUN is None:
    print("skip: %s" % ("no mpirun on PATH" if os.environ.get("FRACRIG_MPI") == "1"
                        else "fracsim built without MPI (-Dmpi)"))
    sys.exit(77)

ENV = dict(os.environ)
# Under the sanitizer build LeakSanitizer finds OpenMPI's own allocations
# left at exit (in its dlclose'd plugins, so no frame can be suppressed by
# name): leak detection is off for the mpirun runs only; the serial runs and
# the unit test keep it, over the same record code.  A container's ptrace
# rules refuse the shared-memory single copy: take the plain copy.
ENV["ASAN_OPTIONS"] = ENV.get("ASAN_OPTIONS", "") + ":detect_leaks=0"
ENV["OMPI_MCA_btl_vader_single_copy_mechanism"] = "none"
for k in [k for k in ENV if k.startswith(("OMPI_COMM_WORLD", "PMIX_", "PMI_"))]:
    del ENV[k]                      # we are not a rank ourselves


def mpirun(np, *cmd, env=None):
    args = [MPIRUN, "-np", str(np), "--oversubscribe"]
    if os.geteuid() == 0:
        args.append("--allow-run-as-root")
    return subprocess.run(args + list(cmd), cwd=SRC, capture_output=True, text=True,
                          timeout=120, env=env or ENV)


def serial(*cmd, env=None):
    return subprocess.run(list(cmd), cwd=SRC, capture_output=True, text=True, timeout=120,
                          env=env or ENV)


def ours(stderr):
    """fracsim's own lines, without mpirun's notices about exit codes."""
    return [l for l in stderr.splitlines() if l.startswith("fracsim")]


SWEEP = ["sweep", "etc/scenes/v6-rate.ini",
         "--vary", "stage 2.flow=100 mL/min,200 mL/min,300 mL/min",
         "--vary", "fines.damage=0.05 m3/kg,0.07 m3/kg,0.093 m3/kg", "--stages"]

# --- the same bytes with 1, 2 and 3 ranks ---
ref = serial(FRACSIM, *SWEEP)
check(ref.returncode == 0 and len(ref.stdout.splitlines()) == 1 + 9 * 2,
      "serial sweep: 9 combinations x 2 stages (rc %d, %d lines: %s)"
      % (ref.returncode, len(ref.stdout.splitlines()), ref.stderr.strip()))
# 2 ranks, and 3 (more than the cores, and 9 cases do not divide evenly),
# traced: case i runs on rank i mod size, once
env = dict(ENV, FRACSIM_PAR_TRACE="1")
for np in (2, 3):
    p = mpirun(np, FRACSIM, *SWEEP, env=env)
    check(p.returncode == 0, "mpirun -np %d sweep exits 0 (got %d: %s)" % (np, p.returncode,
                                                                          p.stderr.strip()))
    check(p.stdout == ref.stdout, "mpirun -np %d sweep: the serial output byte for byte\n"
          "serial:\n%s\nmpirun:\n%s" % (np, ref.stdout, p.stdout))
    ran = sorted((int(i), int(r), int(n)) for i, r, n in
                 re.findall(r"^par: case (\d+) on rank (\d+) of (\d+)$", p.stderr, re.M))
    check(ran == [(i, i % np, np) for i in range(9)],
          "mpirun -np %d: case i ran on rank i mod %d, once each (got %s)" % (np, np, ran))

# a plain fracsim starts no MPI: one process, rank 0 of 1
p = serial(FRACSIM, *SWEEP, env=env)
check(p.returncode == 0 and p.stdout == ref.stdout
      and re.findall(r"rank (\d+) of (\d+)", p.stderr) == [("0", "1")] * 9,
      "plain fracsim: every case on rank 0 of 1 (%s)" % p.stderr.strip()[:300])

# srun -n 2 with no MPI plugin (Slurm's variables, no launcher's): each task
# would run every case, and says so
p = serial(FRACSIM, *SWEEP, env=dict(ENV, SLURM_NTASKS="2", SLURM_PROCID="1"))
check(p.returncode == 0 and p.stdout == ref.stdout
      and "par: task 1 of 2 started by srun with no MPI launcher" in p.stderr,
      "srun's tasks without MPI: warned, each writes the whole sweep (%s)" % p.stderr.strip())

# --- a failing combination: reported with its index, the others written ---
BAD = ["sweep", "etc/scenes/v6-rate.ini",
       "--vary", "stage 2.flow=100 mL/min,-5 mL/min,300 mL/min",
       "--vary", "fines.damage=0.05 m3/kg,0.093 m3/kg"]
sref = serial(FRACSIM, *BAD)
check(sref.returncode == 1 and len(sref.stdout.splitlines()) == 1 + 4,
      "serial: the 4 good combinations are written, exit 1 (rc %d, %d lines)"
      % (sref.returncode, len(sref.stdout.splitlines())))
check(re.search(r"^fracsim sweep: case 3 \(of 0\.\.5\) failed", sref.stderr, re.M) is not None
      and "flow=-5 mL/min, fines.damage=0.093 m3/kg" in sref.stderr
      and "2 of 6 combinations failed (the first: case 2)" in sref.stderr,
      "serial: each failed case named by index and values:\n" + sref.stderr)
p = mpirun(2, FRACSIM, *BAD)
check(p.returncode == 1, "mpirun -np 2: a failed case makes the job exit 1 (got %d)"
      % p.returncode)
check(p.stdout == sref.stdout, "mpirun -np 2, a case failing on each rank: the serial "
      "stdout byte for byte\n%s" % p.stdout)
check(ours(p.stderr) == sref.stderr.splitlines(), "mpirun -np 2: fracsim's messages are "
      "the serial ones, once, in order:\n%s" % p.stderr)

# the dynamic schedule (rank 0 hands out, ranks 1 and 2 run): the same
# bytes, the same messages, every case on a worker once
p = mpirun(3, FRACSIM, *BAD, env=dict(env, FRACSIM_SCHEDULE="dynamic"))
ran = sorted(int(i) for i, r in re.findall(r"^par: case (\d+) on rank ([12]) of 3$",
                                            p.stderr, re.M))
check(p.returncode == 1 and p.stdout == sref.stdout and ours(p.stderr) == sref.stderr.splitlines()
      and ran == list(range(6)),
      "FRACSIM_SCHEDULE=dynamic -np 3: the serial stdout and messages, cases 0..5 on "
      "ranks 1-2 once each (rc %d, ran %s)\n%s" % (p.returncode, ran, p.stderr))

# --- fracsim stress: the same records, tally and exit on 2 ranks ---
STRESS = ["stress", "--n", "40", "--seed", "7", "--verbose"]
sref = serial(FRACSIM, *STRESS)
check(sref.returncode in (0, 1) and re.search(r"^runs 40$", sref.stdout, re.M) is not None
      and len(re.findall(r"^case \d+ seed ", sref.stdout, re.M)) == 40,
      "serial stress: 40 case lines and the tally (rc %d: %s)" % (sref.returncode,
                                                                sref.stderr.strip()))
p = mpirun(2, FRACSIM, *STRESS, env=env)
check(p.returncode == sref.returncode and p.stdout == sref.stdout,
      "mpirun -np 2 stress: the serial output byte for byte, the same exit (rc %d)\n%s"
      % (p.returncode, p.stdout))
check(len(re.findall(r"^par: case \d+ on rank 1 of 2$", p.stderr, re.M)) == 20,
      "mpirun -np 2 stress: rank 1 ran 20 of the 40 cases")
# --verbose shows each case as it lands on rank 0, in index order: its CPU
# time on stderr (the machine's, so never on stdout)
for name, got in (("serial", sref.stderr), ("mpirun -np 2", p.stderr)):
    idx = [int(i) for i in re.findall(r"^fracsim stress: case (\d+) \(seed 0x[0-9a-f]{16}, "
                                      r"\w[\w-]*\): \w+ in [0-9.e+-]+ CPU-s$", got, re.M)]
    check(idx == list(range(40)), "%s stress --verbose: a CPU-s line per case on stderr, in "
          "index order (%s)" % (name, idx))

# --- bad input is refused before any output, on every rank ---
p = mpirun(2, FRACSIM, "sweep", "etc/scenes/v6-rate.ini", "--vary", "fines.damage=lots")
check(p.returncode == 2 and p.stdout == "" and "fines.damage=lots" in p.stderr,
      "a bad --vary value: exit 2, no rows (rc %d: %s)" % (p.returncode, p.stderr.strip()))

# --- a verb without cases runs once, on rank 0 ---
p = mpirun(2, FRACSIM, "help")
check(p.returncode == 0 and p.stdout.count("usage: fracsim VERB") == 1
      and "help does not spread over ranks: rank 0 runs it, the other 1 wait" in p.stderr,
      "mpirun -np 2 fracsim help: printed once (rc %d: %s)" % (p.returncode, p.stderr.strip()))

# --- the map's unit test, on 2 and 3 ranks ---
# (3 ranks: a case fails on rank 1, and 1 case leaves two ranks idle)
if TEST_PAR:
    for sched in ("static", "dynamic"):
        p = mpirun(3, TEST_PAR, env=dict(ENV, FRACSIM_SCHEDULE=sched))
        check(p.returncode == 0, "mpirun -np 3 test_par passes, %s schedule (rc %d)\n%s%s"
              % (sched, p.returncode, p.stdout, p.stderr))
finish()
