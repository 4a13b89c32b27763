#!/bin/sh
# determinism.sh HIL SCENARIO SCRATCH: the same scenario and seed twice give byte-identical bus.log
# (and truth telemetry); another seed gives a different bus.log and the same verdicts.
hil=$1 file=$2 scratch=$3
rm -rf "$scratch"; mkdir -p "$scratch"
# Every run must pass (exit 0): a run that ended early, or failed its expectations, would compare
# two equally broken logs (identical, and the test would prove nothing).
run() {
  "$hil" run "$file" --out "$scratch/$1" -q $2
  rc=$?
  [ $rc -eq 0 ] || { echo "run $1 exited $rc, want 0 (passed)"; exit 1; }
  grep -q '"end": "completed"' "$scratch/$1/result.json" || { echo "run $1 did not complete"; exit 1; }
}
run a; run b; run c "--seed 12345"
cmp "$scratch/a/bus.log" "$scratch/b/bus.log" || { echo "same seed, different bus.log"; exit 1; }
cmp "$scratch/a/truth.csv" "$scratch/b/truth.csv" || { echo "same seed, different truth"; exit 1; }
if cmp -s "$scratch/a/bus.log" "$scratch/c/bus.log"; then echo "another seed gave the same bus.log"; exit 1; fi
verdicts() { grep -o '"name": "[^"]*",\|"pass": [a-z]*' "$1/result.json" | tr -d '\n'; }
[ "$(verdicts "$scratch/a")" = "$(verdicts "$scratch/c")" ] || { echo "verdicts differ between seeds"; exit 1; }
echo "ok: $(wc -l < "$scratch/a/bus.log") frames byte-identical; seed 12345 differs, same verdicts"
