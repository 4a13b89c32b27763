#!/bin/sh
# parallel_isolation.sh HIL SWEEP OUT: the sweep (N copies of one scenario and seed) run with --jobs N
# passes, its runs overlapped in time, and every copy logged byte-identical bus traffic and truth.
hil=$1 file=$2 out=$3
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$out"
"$hil" sweep "$file" --out "$out" --jobs 3 || fail "the sweep did not pass (exit $?)"
set -- "$out"/0*/
[ $# -eq 3 ] || fail "expected 3 run folders, found $#"
# Overlap: every run wrote its world.yaml (at its start) before any run wrote its result.json (at its end).
last_start=$(stat -c %.6Y "$out"/0*/world.yaml | sort -n | tail -1)
first_end=$(stat -c %.6Y "$out"/0*/result.json | sort -n | head -1)
awk -v s="$last_start" -v e="$first_end" 'BEGIN { exit !(s < e) }' || fail "the runs did not overlap in time"
for d in "$@"; do
  cmp "$1/bus.log" "$d/bus.log" || fail "bus.log of $d differs from $1"
  cmp "$1/truth.csv" "$d/truth.csv" || fail "truth.csv of $d differs from $1"
done
echo "ok: 3 parallel copies, $(wc -l < "$1/bus.log") frames each, byte-identical"
