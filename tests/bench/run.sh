#!/usr/bin/env bash
# Benchmarks of fracrig (on demand; not a test).  Prints figures, medians of
# repeated runs, and ratios against the peer measured in the same run.
#
#   bash tests/bench/run.sh [BUILD_DIR]     (default: build)
#
# 1. The baseline recipe (five 1-hour holds at 1 Hz on the virtual clock):
#    wall time (median of 5) and peak memory (/usr/bin/time -v).
# 2. Sample ingest: samples/s through schema/store (batched transactions,
#    WAL) beside the same rows inserted by the sqlite3 CLI in one
#    transaction, and the file's bytes per sample when every value is a
#    full-precision double (the worst case).
# 3. A long-term test (tests/bench/recipes/long-250h.ini: five 50-hour holds,
#    250 h at 1 Hz, ~905000 frames): peak RSS of the run (which writes the
#    JSON, CSV and HTML reports) and of each report and export on its own,
#    and the database's bytes per sample (file size / samples stored); then
#    peak RSS and wall time of `fracrig replay` of it (the replay backend
#    reads the recording in chunks, so its memory does not grow with the
#    test; the replay adds a second test of the same size to the database).
#    LONG=0 skips it (it takes ~1 min and ~400 MB of temporary files).
# 4. Instruction count of one baseline run (valgrind --tool=callgrind):
#    repeatable on a noisy machine.
set -euo pipefail
cd "$(dirname "$0")/../.."
B=${1:-build}
FR=$B/daemon/fracrig
[ -x "$FR" ] || { echo "build first: meson setup $B && meson compile -C $B" >&2; exit 2; }
command -v /usr/bin/time >/dev/null || apt-get install -y -qq time >/dev/null
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

echo "== baseline recipe, virtual clock ($FR)"
walls=()
for i in 1 2 3 4 5; do
	/usr/bin/time -v -o "$tmp/time.$i" "$FR" run etc/recipes/baseline-3-27.ini -q \
		--db "$tmp/b$i.db" --reports "$tmp/rep" >"$tmp/out.$i"
	walls+=("$(awk -F': ' '/Elapsed \(wall clock\)/ { n = split($2, a, ":"); s = a[n]; if (n > 1) s += 60 * a[n-1]; print s }' "$tmp/time.$i")")
	rss[$i]=$(awk -F': ' '/Maximum resident set size/ { print $2 }' "$tmp/time.$i")
done
med=$(printf '%s\n' "${walls[@]}" | sort -g | sed -n 3p)
rssmed=$(printf '%s\n' "${rss[@]}" | sort -g | sed -n 3p)
ticks=$(sqlite3 "$tmp/b1.db" "SELECT n_ticks FROM test WHERE id = 1")
rows=$(sqlite3 "$tmp/b1.db" "SELECT count(*) FROM raw_samples")
echo "runs (s): ${walls[*]}"
echo "median wall time: ${med} s for ${ticks} ticks (${rows} samples) = $(awk -v t="$ticks" -v s="$med" 'BEGIN { printf "%.0f", t / s }') ticks/s"
echo "database: $(awk -v b="$(stat -c %s "$tmp/b1.db")" -v n="$rows" 'BEGIN { printf "%.2f", b / n }') bytes per sample"
echo "median peak RSS: ${rssmed} kB"
echo "model time / wall time: $(awk -v t="$ticks" -v s="$med" 'BEGIN { printf "%.0f", t / s }')x real time"

echo
echo "== sample ingest: schema/store vs the sqlite3 CLI (same rows)"
N=${INGEST_FRAMES:-21000}
"$B/tests/bench/bench_ingest" "$tmp/ingest1.db" "$N" 1 | tee "$tmp/ingest1.txt"
"$B/tests/bench/bench_ingest" "$tmp/ingest.db" "$N" 60 "$tmp/rows.sql" | tee "$tmp/ingest.txt"
ours1=$(awk '/samples\/s/ { print $(NF-1) }' "$tmp/ingest1.txt")
ours=$(awk '/samples\/s/ { print $(NF-1) }' "$tmp/ingest.txt")
# the peer gets the same schema and the same test row, then the same rows
sqlite3 "$tmp/ingest.db" ".schema" > "$tmp/schema.sql"
sqlite3 "$tmp/peer.db" < "$tmp/schema.sql"
sqlite3 "$tmp/peer.db" "PRAGMA journal_mode=WAL;" >/dev/null
sqlite3 "$tmp/ingest.db" ".dump test channel" | grep -E '^INSERT' > "$tmp/seed.sql"
sqlite3 "$tmp/peer.db" < "$tmp/seed.sql"
t0=$(date +%s.%N)
sqlite3 "$tmp/peer.db" < "$tmp/rows.sql"
t1=$(date +%s.%N)
peer=$(awk -v a="$t0" -v b="$t1" -v n="$N" 'BEGIN { printf "%.0f", n * 19 / (b - a) }')
echo "sqlite3 CLI, one transaction: $((N * 19)) samples in $(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f", b - a }') s = ${peer} samples/s"
echo "ratio store/CLI: $(awk -v a="$ours" -v b="$peer" 'BEGIN { printf "%.2f", a / b }') (commit every 60 s), $(awk -v a="$ours1" -v b="$peer" 'BEGIN { printf "%.2f", a / b }') (every 1 s)"

if [ "${LONG:-1}" != 0 ]; then
	echo
	echo "== a 250-hour test at 1 Hz (tests/bench/recipes/long-250h.ini)"
	peak() { awk -F': ' '/Maximum resident set size/ { printf "%.1f MB", $2 / 1024 }' "$1"; }
	wall() { awk -F': ' '/Elapsed \(wall clock\)/ { print $2 }' "$1"; }
	/usr/bin/time -v -o "$tmp/long.time" "$FR" run tests/bench/recipes/long-250h.ini -q \
		--db "$tmp/long.db" --reports "$tmp/longrep" >/dev/null
	lticks=$(sqlite3 "$tmp/long.db" "SELECT n_ticks FROM test WHERE id = 1")
	lsamples=$(sqlite3 "$tmp/long.db" "SELECT count(*) FROM raw_samples WHERE test_id = 1")
	lbytes=$(stat -c %s "$tmp/long.db")
	echo "run (with its JSON, CSV and HTML reports): $lticks frames, peak RSS $(peak "$tmp/long.time"), wall $(wall "$tmp/long.time")"
	echo "database: $lbytes bytes / $lsamples samples = $(awk -v b="$lbytes" -v n="$lsamples" 'BEGIN { printf "%.2f", b / n }') bytes per sample"
	for f in json csv html samples-csv; do
		/usr/bin/time -v -o "$tmp/long-$f.time" "$FR" report 1 --db "$tmp/long.db" \
			--format "$f" -o "$tmp/long.$f"
		echo "report --format $f: peak RSS $(peak "$tmp/long-$f.time"), wall $(wall "$tmp/long-$f.time"), $(stat -c %s "$tmp/long.$f") bytes"
	done
	# the replay's reports go to the config's directory: a copy of the
	# default config that names a temporary one
	sed "s|^reports = .*|reports = $tmp/longrep|" etc/fracrig.conf > "$tmp/long.conf"
	/usr/bin/time -v -o "$tmp/long-replay.time" "$FR" replay 1 --db "$tmp/long.db" \
		--config "$tmp/long.conf" > "$tmp/long-replay.out"
	echo "replay (re-drive, with its reports): peak RSS $(peak "$tmp/long-replay.time"), wall $(wall "$tmp/long-replay.time"): $(cat "$tmp/long-replay.out")"
	rm -rf "$tmp"/long*
fi

if command -v valgrind >/dev/null; then
	echo
	echo "== instructions of one baseline run (callgrind)"
	valgrind --tool=callgrind --callgrind-out-file="$tmp/cg.out" "$FR" run \
		etc/recipes/baseline-3-27.ini -q --db "$tmp/cg.db" --reports "$tmp/rep" 2>"$tmp/cg.log" >/dev/null
	grep -E 'Collected' "$tmp/cg.log" | sed 's/^==[0-9]*== //'
	callgrind_annotate "$tmp/cg.out" 2>/dev/null | sed -n '/Ir.*file:function/,+12p' | head -14
fi
