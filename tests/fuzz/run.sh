#!/usr/bin/env bash
# run.sh [SECONDS] [TARGET...] -- fuzz each target (default: all) for
# SECONDS (default 60) with libFuzzer, one after another, and print the
# executions, coverage and crashes of each.  FUZZ_RUNS=N stops a target
# after N executions instead, SECONDS then being only the cap.
#
# Sets up build-fuzz itself: clang, -Dfuzz=true, ASan+UBSan, and
# -fsanitize=fuzzer-no-link on every object so that libFuzzer sees the
# coverage of the parsers, not only of the target.  New inputs go to
# build-fuzz/fuzz-corpus/<target> (the committed corpus is read, never
# written); a crash is written as build-fuzz/fuzz-crash/<target>/crash-*,
# and the script exits non-zero.  To keep a crash in the smoke suite, copy
# it into tests/fuzz/corpus/<target>/ once the bug is fixed.
# Minimise the committed corpus after a long run with
#   build-fuzz/tests/fuzz/fuzz_T -merge=1 NEW_DIR tests/fuzz/corpus/T build-fuzz/fuzz-corpus/T
set -euo pipefail
cd "$(dirname "$0")/../.."
secs=${1:-60}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(recipe rigconf scene regmap csv ctl ctl_socket modbus report)

# Debian's clang-14 (the `clang` name comes from another package).
cc=$(command -v clang-14 || command -v clang || true)
[ -n "$cc" ] || { echo "run.sh: no clang (bash .ci/install-deps installs clang-14)" >&2; exit 2; }
if [ ! -f build-fuzz/build.ninja ]; then
	CC=$cc meson setup build-fuzz -Dfuzz=true -Db_sanitize=address,undefined \
		-Db_lundef=false -Dbuildtype=debugoptimized \
		-Dc_args='-fsanitize=fuzzer-no-link -fno-sanitize-recover=undefined' >/dev/null
fi
meson compile -C build-fuzz $(printf 'tests/fuzz/fuzz_%s ' "${targets[@]}") >/dev/null

export FRACRIG_SRCDIR=$PWD
# The targets' scratch files go to memory when it is there, in a directory
# of this run's own: libFuzzer ends a timed run with _Exit, so a target's
# atexit clean-up does not run, and the directory goes here instead.
base=/tmp
[ -d /dev/shm ] && base=/dev/shm
TMPDIR=$(mktemp -d "$base/fracrig-fuzz-run.XXXXXX")
export TMPDIR
trap 'rm -rf "$TMPDIR"' EXIT
# A 16 MB quarantine instead of 256: freed memory is reused sooner, so
# each allocation stops touching fresh pages (a page fault each), which
# cost a third of report's time; a use after free within one input is
# still caught, as an input frees far less than 16 MB.
export ASAN_OPTIONS=abort_on_error=1:detect_leaks=1:quarantine_size_mb=16
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
fail=0
printf '%-8s %12s %8s %8s %10s  %s\n' target execs exec/s cov ft corpus
for t in "${targets[@]}"; do
	mkdir -p build-fuzz/fuzz-corpus/$t build-fuzz/fuzz-crash/$t
	log=build-fuzz/fuzz-$t.log
	# The files stay at 4 KiB, far more than a key, a line or a section
	# needs; ctl and ctl_socket pad to the request line limit themselves.
	opts=(-max_len=4096)
	# SQLite keeps caches across inputs, so libFuzzer's per-input leak
	# check would fire (and cost a scan) on every input of these two; the
	# smoke suite's ASan run still checks them for leaks at exit.
	case $t in csv|report) opts+=(-detect_leaks=0) ;; esac
	[ -n "${FUZZ_RUNS:-}" ] && opts+=(-runs="$FUZZ_RUNS")
	set +e
	build-fuzz/tests/fuzz/fuzz_$t -max_total_time="$secs" "${opts[@]}" -timeout=10 \
		-rss_limit_mb=2048 -print_final_stats=1 -close_fd_mask=1 \
		-artifact_prefix=build-fuzz/fuzz-crash/$t/ \
		build-fuzz/fuzz-corpus/$t tests/fuzz/corpus/$t </dev/null >"$log" 2>&1
	rc=$?
	set -e
	execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
	speed=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
	last=$(grep -E '^#[0-9]+' "$log" | tail -1)
	cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$last")
	ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$last")
	corp=$(sed -n 's/.* corp: \([0-9/a-zA-Z]*\).*/\1/p' <<<"$last")
	status=ok
	if [ $rc -ne 0 ]; then
		status="CRASH (exit $rc): see $log and build-fuzz/fuzz-crash/$t/"
		fail=1
	fi
	printf '%-8s %12s %8s %8s %10s  %s  %s\n' "$t" "${execs:-?}" "${speed:-?}" "${cov:-?}" \
		"${ft:-?}" "${corp:-?}" "$status"
done
exit $fail
