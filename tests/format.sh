#!/bin/sh
# The tree against .clang-format (clang-format 14, Debian 12's):
#
#   tests/format.sh check [FILE...]   exit 1 if clang-format would change a line (make format-check)
#   tests/format.sh count [FILE...]   how many lines it would change, per file and in all
#   tests/format.sh apply [FILE...]   format the files in place (make format)
#
# FILE... defaults to every tracked C source and header (git ls-files), so a file others
# keep in another style can be named on its own. CLANG_FORMAT names the binary.
set -u
cf=${CLANG_FORMAT:-clang-format}
cd "$(dirname "$0")/.." || exit 2
mode=${1:-}
[ $# -gt 0 ] && shift
command -v "$cf" > /dev/null 2>&1 || { echo "format: $cf not found (apt-get install clang-format)" >&2; exit 2; }
if [ $# -gt 0 ]; then
	files=$*
else
	files=$(git ls-files '*.c' '*.h' 2>/dev/null) || { echo "format: not a git checkout: name the files" >&2; exit 2; }
fi
case $mode in
check)
	# shellcheck disable=SC2086
	"$cf" --dry-run -Werror $files
	;;
count)
	total=0
	nfiles=0
	for f in $files; do
		n=$("$cf" "$f" | diff -U0 "$f" - | grep -c '^-[^-]')
		nfiles=$((nfiles + 1))
		[ "$n" -gt 0 ] && echo "$n $f"
		total=$((total + n))
	done
	echo "format: $total lines of $(cat $files | wc -l) in $nfiles files would change"
	;;
apply)
	# shellcheck disable=SC2086
	"$cf" -i $files
	;;
*)
	echo "usage: $0 check|count|apply [FILE...]" >&2
	exit 2
	;;
esac
