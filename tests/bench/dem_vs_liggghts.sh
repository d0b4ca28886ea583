#!/usr/bin/env bash
# Our DEM core side by side with LIGGGHTS, in one run (on demand; not a test).
#
#   bash tests/bench/dem_vs_liggghts.sh [FRACSIM] [--small-only|--large-only] [--repeats K]
#        [--steps-small N] [--steps-large N] [--keep DIR]
#
#   FRACSIM        our binary (default build/sim/fracsim)
#   --small-only   only the 20 x 4 x 12 mm box (a minute or two on idle cores)
#   --large-only   only the 40 x 16 x 24 mm box (each of our runs builds and
#                  settles its 67,000 grains: minutes)
#   --repeats K    timed repeats per code and core count (default 1); the
#                  figures are the medians (each of ours builds its pack)
#   --steps-*      timed steps (default 2000 small, 300 large)
#   --keep DIR     keep the logs, the settled packs and the dumps there
#
# The problem: a dense pack settled between six walls, z up, 1 g.  Spheres
# R 0.25 mm, rho 2650 kg/m3, E 1 GPa, nu 0.25, e 0.5, mu 0.5 (grains and
# walls), Hertz-Mindlin with tangential history, dt 4e-7 s; boxes 20 x 4 x 12
# and 40 x 16 x 24 mm.  Ours (`fracsim bench dem`) builds and settles its
# pack and times the steps on it; its first run writes the settled pack
# (positions, radii, velocities and spins) as a LIGGGHTS data file
# (DEM_BENCH_DATA, see sim/dem/dem_bench.h).  LIGGGHTS reads that very pack
# (tests/bench/liggghts/time.in: read_data), runs 100 steps to build its
# contact histories, then times the same number of steps on it with the
# same walls, gravity and materials, on 1 rank and on 2 (mpirun -np 2); ours
# on --threads 1 and 2.  So both codes time the same settled pack, and the
# large box needs no LIGGGHTS deposition (which did not settle 70,000 grains
# in reasonable time).  Both use the same neighbour skin, 0.3 R.
#
# Printed per size and core count: particle-steps per second of wall clock
# and per CPU-second x cores (what the steps would do on idle cores; the
# figure to compare on a loaded machine), the ratio ours/LIGGGHTS, the
# speed-up from the second core, and the solid fraction of each settled
# pack in the band 4R..12R above the bottom wall, which must agree within
# 3% (exit 1 if not; LIGGGHTS's is measured on its pack after its timed
# steps, so it checks that the pack stayed as settled in the other code).
# Timings are never asserted.
#
# Peers: liggghts and mpirun (Debian: apt-get install -y
# --no-install-recommends liggghts openmpi-bin); python3 (standard library).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
deck=$here/liggghts
FRACSIM=
SMALL_ONLY=0
LARGE_ONLY=0
K=1
STEPS_SMALL=2000
STEPS_LARGE=300
KEEP=
while [ $# -gt 0 ]; do
	case $1 in
	--small-only) SMALL_ONLY=1 ;;
	--large-only) LARGE_ONLY=1 ;;
	--repeats) K=${2:?--repeats needs a count}; shift ;;
	--steps-small) STEPS_SMALL=${2:?--steps-small needs a count}; shift ;;
	--steps-large) STEPS_LARGE=${2:?--steps-large needs a count}; shift ;;
	--keep) KEEP=${2:?--keep needs a folder}; shift ;;
	-h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
	-*) echo "dem_vs_liggghts.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
	*) [ -z "$FRACSIM" ] || { echo "dem_vs_liggghts.sh: one FRACSIM only, got $FRACSIM and $1" >&2; exit 2; }
	   FRACSIM=$1 ;;
	esac
	shift
done
[ "$SMALL_ONLY$LARGE_ONLY" != 11 ] || { echo "dem_vs_liggghts.sh: --small-only and --large-only exclude each other" >&2; exit 2; }
for v in "$K" "$STEPS_SMALL" "$STEPS_LARGE"; do
	case $v in ''|*[!0-9]*|0) echo "dem_vs_liggghts.sh: count '$v': expected a positive integer" >&2; exit 2 ;; esac
done
FRACSIM=${FRACSIM:-$here/../../build/sim/fracsim}
[ -x "$FRACSIM" ] || { echo "dem_vs_liggghts.sh: $FRACSIM: not an executable (build first: meson compile -C build)" >&2; exit 2; }
missing=
command -v liggghts >/dev/null || missing="$missing liggghts"
command -v mpirun >/dev/null || missing="$missing openmpi-bin"
command -v python3 >/dev/null || missing="$missing python3"
if [ -n "$missing" ]; then
	echo "dem_vs_liggghts.sh: missing peers; install them with" >&2
	echo "  apt-get install -y --no-install-recommends$missing" >&2
	exit 2
fi

# LIGGGHTS as a singleton needs this under Open MPI; as root mpirun needs
# --allow-run-as-root.  Yield when idle: the machine may have fewer free
# cores than ranks, and a spinning rank would steal its peer's core.
export OMPI_MCA_ess_singleton_isolated=1
export OMPI_MCA_mpi_yield_when_idle=1
# Likewise our OpenMP threads: spinning at barriers while the peer thread is
# descheduled cost minutes of CPU per run here; passive waiting sleeps.
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}
MPIRUN=(mpirun -np)
MPIFLAGS=(--bind-to none)
[ "$(id -u)" = 0 ] && MPIFLAGS+=(--allow-run-as-root)

if [ -n "$KEEP" ]; then
	mkdir -p "$KEEP"; tmp=$(cd "$KEEP" && pwd)
else
	tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fi

R_MM=0.25
R=0.00025
SKIN=0.000075         # 0.3 R, as ours
load() { cut -d' ' -f1-3 /proc/loadavg; }

# run_case NAME X Y Z (mm) STEPS -> appends to $tmp/summary.json
run_case() {
	local name=$1 xm=$2 ym=$3 zm=$4 steps=$5
	local X Y Z n out
	X=$(python3 -c "print($xm/1000)"); Y=$(python3 -c "print($ym/1000)"); Z=$(python3 -c "print($zm/1000)")
	echo "== $name box $xm x $ym x $zm mm, $steps timed steps, $K repeats (load $(load))"

	# ours, on 1 and 2 threads; the first run leaves its settled pack
	for t in 1 2; do
		for k in $(seq "$K"); do
			local data=
			[ "$t$k" = 11 ] && data=$tmp/$name.data
			DEM_BENCH_DATA=$data "$FRACSIM" bench dem --box "$xm,$ym,$zm" --radius "$R_MM" \
				--steps "$steps" --threads "$t" --json >"$tmp/$name.ours.t$t.$k.json"
			echo "   ours   threads $t run $k: $(cat "$tmp/$name.ours.t$t.$k.json")"
		done
	done
	n=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["particles"])' "$tmp/$name.ours.t1.1.json")
	[ -s "$tmp/$name.data" ] || { echo "dem_vs_liggghts.sh: no settled pack from our run ($tmp/$name.data)" >&2; exit 1; }

	# LIGGGHTS times the same n grains, read from our settled pack
	for np in 1 2; do
		out=$tmp/$name.lig.np$np
		rm -f "$out.stamps"
		if ! "${MPIRUN[@]}" "$np" "${MPIFLAGS[@]}" liggghts -in "$deck/time.in" -log none \
			-var dir "$deck" -var X "$X" -var Y "$Y" -var Z "$Z" -var R "$R" -var skin "$SKIN" \
			-var mu 0.5 -var steps "$steps" -var K "$K" -var np "$np" \
			-var stamps "$out.stamps" -var data "$tmp/$name.data" -var dumpdir "$tmp/$name" \
			>"$out.log" 2>&1; then
			echo "dem_vs_liggghts.sh: LIGGGHTS timing on $np ranks failed; its log: $out.log" >&2
			tail -5 "$out.log" >&2
			exit 1
		fi
		echo "   liggghts np $np: $(grep "Loop time of .* for $steps steps" "$out.log" | sed 's/,.*//' | tr '\n' ';')"
	done
	python3 - "$tmp" "$name" "$X" "$Y" "$R" "$steps" "$K" "$deck/solid_fraction.awk" <<'PY' >>"$tmp/summary.json"
import json, re, statistics, subprocess, sys
tmp, name, X, Y, R, steps, K, awk = sys.argv[1:]
steps, K = int(steps), int(K)
med = statistics.median
res = {"case": name}
for t in (1, 2):
    runs = [json.load(open(f"{tmp}/{name}.ours.t{t}.{k}.json")) for k in range(1, K + 1)]
    res[f"ours{t}"] = {
        "particles": runs[0]["particles"],
        "wall": med(r["particle_steps_per_s"] for r in runs),
        "cpu": med(r["particle_steps_per_cpu_s"] for r in runs),
        "sf": runs[0]["solid_fraction"],
    }
for np in (1, 2):
    base = f"{tmp}/{name}.lig.np{np}"
    log = open(base + ".log").read()
    loops = re.findall(r"Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms", log)
    loops = [l for l in loops if int(l[2]) == steps]
    if len(loops) != K:
        sys.exit(f"dem_vs_liggghts.sh: {base}.log: {len(loops)} timed runs of {steps} steps, expected {K}")
    n = int(loops[0][3])
    stamps = [l.split() for l in open(base + ".stamps")]
    cpu = []
    for a, b in zip(stamps[0::2], stamps[1::2]):
        if a[0] != "start" or b[0] != "end":
            sys.exit(f"dem_vs_liggghts.sh: {base}.stamps: expected start/end pairs")
        cpu.append((int(b[1]) - int(a[1])) / int(a[2]))
    sf = subprocess.run(["awk", "-v", f"X={X}", "-v", f"Y={Y}", "-v", f"R={R}", "-f", awk,
                         f"{tmp}/{name}.np{np}.dump"], capture_output=True, text=True,
                        check=True).stdout.split()
    res[f"lig{np}"] = {
        "particles": n,
        "wall": med(n * steps / float(l[0]) for l in loops),
        # CPU clock ticks are 10 ms: a run shorter than a second is coarse
        "cpu": med(n * steps * np / c for c in cpu if c > 0) if any(c > 0 for c in cpu) else float("nan"),
        "sf": float(sf[0]),
    }
print(json.dumps(res))
PY
}

: >"$tmp/summary.json"
[ "$LARGE_ONLY" = 1 ] || run_case small 20 4 12 "$STEPS_SMALL"
[ "$SMALL_ONLY" = 1 ] || run_case large 40 16 24 "$STEPS_LARGE"

python3 - "$tmp/summary.json" "$(load)" <<'PY'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
M = 1e6
ok = True
print(f"\n== summary (M particle-steps/s, medians; load at the end {sys.argv[2]} on {__import__('os').cpu_count()} cores)")
print("   wall: of the wall clock; cpu: per CPU-second x cores, the figure to compare on a loaded machine")
for r in rows:
    n = r["ours1"]["particles"]
    print(f"-- {r['case']}: {n} grains (LIGGGHTS {r['lig1']['particles']})")
    for c in (1, 2):
        o, l = r[f"ours{c}"], r[f"lig{c}"]
        print(f"   {c} core{'s' if c > 1 else ' '}  ours wall {o['wall']/M:7.2f} cpu {o['cpu']/M:7.2f}"
              f"   LIGGGHTS wall {l['wall']/M:7.2f} cpu {l['cpu']/M:7.2f}"
              f"   ratio wall {o['wall']/l['wall']:5.2f}x cpu {o['cpu']/l['cpu']:5.2f}x")
    for code, k in (("ours", "ours"), ("LIGGGHTS", "lig")):
        a, b = r[k + "1"], r[k + "2"]
        print(f"   second core, {code:8s}: wall {b['wall']/a['wall']:5.2f}x cpu {b['cpu']/a['cpu']:5.2f}x")
    g1 = r["ours1"]["cpu"] / r["lig1"]["cpu"]
    g2 = r["ours2"]["cpu"] / r["ours1"]["cpu"]
    print(f"   goal >= 2x LIGGGHTS per core: {g1:.2f}x (cpu) -> {'met' if g1 >= 2 else 'NOT met'};"
          f" goal >= 1.7x from the second core: {g2:.2f}x (cpu) -> {'met' if g2 >= 1.7 else 'NOT met'}")
    so = r["ours1"]["sf"]
    for c in (1, 2):
        sl = r[f"lig{c}"]["sf"]
        d = (sl - so) / so
        good = abs(d) <= 0.03
        ok &= good
        print(f"   solid fraction 4R..12R: ours {so:.4f}, LIGGGHTS (after np {c}) {sl:.4f}:"
              f" {100*d:+.1f}% -> {'agree within 3%' if good else 'DISAGREE (> 3%)'}")
sys.exit(0 if ok else 1)
PY
