#!/bin/sh
# check_outcome.sh HIL FILE SCRATCH: runs a scenario whose first line says "# expect-end: END" and
# checks that `hil run` fails (exit 1) with that outcome in result.json, names the time, and leaves a
# bus log that `hil decode` reads completely, with frames up to the fault, and truth.csv's rows.
hil=$1 file=$2 scratch=$3
want=$(head -n 1 "$file" | sed -n 's/^# expect-end: //p')
rm -rf "$scratch"; mkdir -p "$(dirname "$scratch")"
"$hil" run "$file" --out "$scratch" > "$scratch.out" 2>&1; rc=$?
cat "$scratch.out"
[ $rc -eq 1 ] || { echo "hil run exited $rc, want 1"; exit 1; }
grep -q "\"end\": \"$want\"" "$scratch/result.json" || { echo "result.json does not say end = $want"; grep '"end"\|"message"' "$scratch/result.json"; exit 1; }
grep -q '"message": ".* at t=' "$scratch/result.json" || { echo "the outcome message does not name the time"; exit 1; }
"$hil" decode "$scratch/bus.log" > "$scratch/decoded.txt" 2>&1 || { echo "hil decode failed on bus.log"; tail -3 "$scratch/decoded.txt"; exit 1; }
# The log's seconds count from the simulated epoch (10^9 s) in lockstep on simbus.
last=$(tail -n 1 "$scratch/bus.log" | sed 's/^(\([0-9]*\)\..*/\1/')
[ "$last" -ge 1000000000 ] 2>/dev/null && last=$((last - 1000000000))
[ "$last" -ge 2 ] 2>/dev/null || { echo "bus.log ends before the fault at 2 s (last frame at ${last}s)"; exit 1; }
# truth.csv holds the plant's rows, also when the plant itself died (recovered from its rows file):
# at least up to 1 s of the 2 s before the fault.
rows=$(($(wc -l < "$scratch/truth.csv") - 1))
[ "$rows" -ge 250 ] || { echo "truth.csv has $rows rows, want >= 250 (1 s at 4 ms)"; exit 1; }
[ ! -e "$scratch/truth.csv.rows" ] || { echo "truth.csv.rows left behind"; exit 1; }
echo "ok: ended '$want', bus.log complete to t = ${last} s, truth.csv $rows rows"
