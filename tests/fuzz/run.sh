#!/bin/sh
# Fuzz each target for a bounded time (make fuzz-run; .ci/run):
#   tests/fuzz/run.sh FUZZ_BUILD SECONDS TARGET...
# Each target runs FUZZ_BUILD/fuzz/fuzz-TARGET (make fuzz) on a working corpus,
# FUZZ_BUILD/corpus/TARGET (kept between runs, new inputs go there), seeded from
# tests/fuzz/corpus/TARGET, with its dictionary. Prints one line per target (executions,
# corpus, findings). A finding (crash, leak, timeout, out of memory) is left in
# FUZZ_BUILD/findings/TARGET/ (an earlier run's move to FUZZ_BUILD/findings-earlier/); the
# script prints its path and how to replay it, and exits 1. FUZZ_ARGS adds libFuzzer
# options (e.g. FUZZ_ARGS=-jobs=2).
set -u
cd "$(dirname "$0")/../.."
[ $# -ge 3 ] || { echo "usage: $0 FUZZ_BUILD SECONDS TARGET..." >&2; exit 2; }
B=$1
S=$2
shift 2
found=0
printf '%-9s %5s %12s %9s %7s  %s\n' target s executions exec/s corpus findings
for t in "$@"; do
	case $t in
	lut_crc) dict=lut ;;
	detect) dict=pnm ;;
	*) dict=$t ;;
	esac
	bin=$B/fuzz/fuzz-$t
	work=$B/corpus/$t
	out=$B/findings/$t
	log=$B/logs/$t.log
	[ -x "$bin" ] || { echo "$0: $bin missing: run make fuzz" >&2; exit 2; }
	mkdir -p "$work" "$out" "$B/logs"
	if [ -n "$(ls "$out")" ]; then # an earlier run's findings: kept, but not counted again
		mkdir -p "$B/findings-earlier/$t"
		mv "$out"/* "$B/findings-earlier/$t/"
	fi
	"$bin" -max_total_time="$S" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
		-dict="tests/fuzz/dict/$dict.dict" -artifact_prefix="$out/" ${FUZZ_ARGS:-} \
		"$work" "tests/fuzz/corpus/$t" >"$log" 2>&1
	rc=$?
	execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
	rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -n 1)
	n=$(ls "$work" | wc -l)
	bad=$(ls "$out" | wc -l)
	printf '%-9s %5s %12s %9s %7s  %s\n' "$t" "$S" "${execs:-?}" "${rate:-?}" "$n" "$bad"
	if [ "$rc" -ne 0 ] || [ "$bad" -ne 0 ]; then
		found=1
		echo "  $t: libFuzzer exit status $rc; log $log" >&2
		grep -E '^(==[0-9]+==ERROR|SUMMARY|fuzz [a-z_]+:)|runtime error' "$log" | head -n 5 | sed 's/^/    /' >&2
		for f in "$out"/*; do
			[ -e "$f" ] || continue
			echo "  reproducer: $f" >&2
			echo "    replay: $bin $f   (keep it: cp $f tests/fuzz/corpus/$t/)" >&2
		done
	fi
done
exit $found
