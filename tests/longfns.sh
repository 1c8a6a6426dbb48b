#!/bin/sh
# tests/longfns.sh [-n MIN] DIR...: functions of MIN (100) lines or more in the C files under DIR,
# longest first: LINES FILE:LINE NAME. A function is a definition at column 0 whose body
# opens with '{' and closes with '}' at column 0 (the tree's style); its lines count from
# the first line of its head to the closing brace. Last line: the count and the total.
min=100
[ "$1" = -n ] && { min=$2; shift 2; }
find "$@" -name '*.c' | LC_ALL=C sort | xargs awk -v min="$min" '
	FNR == 1 { head = 0; inbody = 0 }
	!inbody && /^[A-Za-z_][A-Za-z0-9_ \t\*]*[ \t\*]\**[A-Za-z_][A-Za-z0-9_]*\(/ && !/;[ \t]*$/ {
		head = FNR; name = $0; sub(/\(.*/, "", name); sub(/.*[ \t\*]/, "", name); next }
	!inbody && head && /^\{/ { inbody = 1; next }
	!inbody && head && /;[ \t]*$/ && !/,[ \t]*$/ && !/^[ \t]/ { head = 0; next }
	inbody && /^\}/ { n = FNR - head + 1; total++; if (n >= min) { print n, FILENAME ":" head, name; long++ }
		inbody = 0; head = 0 }
	END { print "# " long + 0 " of " total + 0 " functions have " min " lines or more" > "/dev/stderr" }
' | sort -rn
