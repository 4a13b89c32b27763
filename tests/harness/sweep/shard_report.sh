#!/bin/sh
# shard_report.sh HIL SWEEP OUT: the sweep run whole and in 3 shards (3 folders, as on 3 machines);
# `hil report` over the shards' folders must write the same runs.csv, junit.xml and checks.csv as the
# whole sweep's own summary. Also: a failing run stops none of the others; the shards' dry-run lists
# partition the sweep; a report with a shard missing names the missing runs and fails.
hil=$1 file=$2 out=$3
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$out"; mkdir -p "$out"
"$hil" sweep "$file" --out "$out/full" --jobs 2; rc=$?
[ $rc -eq 1 ] || fail "the whole sweep: expected exit 1 (two runs fail their tight bound), got $rc"
[ "$(ls -d "$out"/full/0*/ | wc -l)" -eq 4 ] || fail "expected 4 run folders"
for d in "$out"/full/0*/; do [ -s "$d/result.json" ] || fail "no result.json in $d"; done
[ "$(grep -c ',true,completed,' "$out/full/summary/runs.csv")" -eq 2 ] || fail "expected 2 passing runs"

"$hil" sweep "$file" --dry-run | tail -n +2 | cut -d' ' -f1 | sort > "$out/all.txt"
for k in 0 1 2; do "$hil" sweep "$file" --dry-run --shard $k/3 | tail -n +2 | cut -d' ' -f1; done | sort > "$out/union.txt"
[ "$(wc -l < "$out/all.txt")" -eq 4 ] || fail "the dry run lists $(wc -l < "$out/all.txt") runs, not 4"
cmp "$out/all.txt" "$out/union.txt" || fail "the shards' runs are not the sweep's runs, each once"

for k in 0 1 2; do
  "$hil" sweep "$file" --out "$out/s$k" --shard $k/3 --jobs 2; rc=$?
  [ $rc -le 1 ] || fail "shard $k/3: exit $rc"
done
grep -q '<skipped message="not judged' "$out/s0/summary/junit.xml" || fail "a shard's summary judged the sweep check"

"$hil" report "$out/s0" "$out/s1" "$out/s2" --out "$out/merged"; rc=$?
[ $rc -eq 1 ] || fail "hil report over the shards: expected exit 1, got $rc"
"$hil" report "$out/full" --out "$out/again"; rc=$?
[ $rc -eq 1 ] || fail "hil report over the whole sweep: expected exit 1, got $rc"
for f in runs.csv junit.xml checks.csv; do
  cmp "$out/full/summary/$f" "$out/merged/$f" || fail "$f of the shards differs from the whole sweep's"
  cmp "$out/full/summary/$f" "$out/again/$f" || fail "$f of hil report differs from the sweep's own"
done
grep -q '^small_hover,position_error is the same in every run,true,true,' "$out/merged/checks.csv" ||
  fail "the merged report did not judge the sweep check"

"$hil" report "$out/s0" "$out/s2" --out "$out/partial" > "$out/partial.txt"; rc=$?
[ $rc -eq 1 ] || fail "a report with shard 1 missing: expected exit 1, got $rc"
grep -q "missing: 0001-maxerr0.01-seed2" "$out/partial/junit.xml" || fail "the missing run is not named"
echo "ok: the merged report of 3 shards equals the whole sweep's ($(wc -l < "$out/merged/runs.csv") lines of runs.csv)"
