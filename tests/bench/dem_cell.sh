#!/usr/bin/env bash
# The timing goals of the grain tier (on demand; not a test): the paper's
# 20/40 pack through the five stages 3..27 MPa, as a representative volume
# tiled over the cell (goal: under a minute) and as the whole cell without
# tiling (about 85,000 grains; goal: under 15 minutes); then the geometric
# pack alone at about 3.4k, 20k and 85k grains.  Prints fracsim's own
# per-stage figures and /usr/bin/time's wall and CPU time.  On a shared
# machine the CPU time is the figure to quote.
#
#   bash tests/bench/dem_cell.sh [FRACSIM] [--threads T] [--rve-only]
#
# Packs are built without the cache (--cache ""), so each figure includes
# making the pack.
set -euo pipefail
cd "$(dirname "$0")/../.."
FS=build/sim/fracsim
T=1
RVE_ONLY=0
while [ $# -gt 0 ]; do
	case "$1" in
	--threads) T=$2; shift 2 ;;
	--rve-only) RVE_ONLY=1; shift ;;
	*) FS=$1; shift ;;
	esac
done
[ -x "$FS" ] || { echo "build first: meson setup build && meson compile -C build" >&2; exit 2; }
command -v /usr/bin/time >/dev/null || apt-get install -y -qq time >/dev/null
export OMP_WAIT_POLICY=PASSIVE

run() {
	echo "== fracsim bench cell $*"
	/usr/bin/time -f "time: %e s wall, %U s user, %S s system, %M kB peak" \
		"$FS" bench cell --threads "$T" --cache "" "$@"
}

run --domain rve
[ "$RVE_ONLY" = 1 ] || run --domain cell
run --domain rve --rve 22 --pack-only
run --domain rve --rve 54 --pack-only
[ "$RVE_ONLY" = 1 ] || run --domain cell --pack-only
