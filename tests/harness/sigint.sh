#!/bin/sh
# sigint.sh HIL SCENARIO SCRATCH: SIGINT to a running `hil run` stops both children, writes the
# partial result and logs, and exits non-zero (130).
#
# The run is in real time (--realtime), so it is still going when the signal comes; the script
# waits for the run's own progress (frames spanning 2 s in the recorder's capture of the vehicle bus:
# in real time they carry the wall clock; polled every 50 ms for at most 60 s), never for a fixed
# time. The capture is binary (harness/src/recorder.hpp): a classic frame is a 24-byte record whose
# first 8 bytes are its timestamp in µs, and this scenario's bus is classic.
hil=$1 file=$2 scratch=$3
rm -rf "$scratch"; mkdir -p "$(dirname "$scratch")"
"$hil" run "$file" --realtime --out "$scratch" > "$scratch.out" 2>&1 &
pid=$!
log="$scratch/bus-vehicle.rec"
stamp() { od -An -t d8 -j "$1" -N 8 "$log" | tr -d ' '; }  # stamp OFFSET: a record's timestamp
n=0
while :; do
  if ! kill -0 "$pid" 2>/dev/null; then echo "hil run ended before it was interrupted:"; cat "$scratch.out"; exit 1; fi
  size=$(stat -c %s "$log" 2>/dev/null || echo 0)
  if [ "$size" -ge 48 ]; then
    first=$(stamp 0) last=$(stamp $(( (size / 24 - 1) * 24 )))
    [ $((last - first)) -ge 2000000 ] && break
  fi
  n=$((n + 1))
  [ $n -le 1200 ] || { echo "the recorded frames did not span 2 s within 60 s"; kill -TERM "$pid"; wait "$pid"; exit 1; }
  sleep 0.05
done
kill -INT "$pid"
wait "$pid"; rc=$?
cat "$scratch.out"
[ $rc -ne 0 ] || { echo "hil run exited 0 after SIGINT"; exit 1; }
[ $rc -eq 130 ] || { echo "hil run exited $rc after SIGINT, want 130"; exit 1; }
# Both children are gone: no process runs with this run's files in its arguments.
if pgrep -f -- "$scratch/" > /dev/null; then echo "a child of the run is still running:"; pgrep -af -- "$scratch/"; exit 1; fi
[ -f "$scratch/result.json" ] || { echo "no result.json"; exit 1; }
grep -q '"end": "interrupted"' "$scratch/result.json" || { echo "result.json does not say interrupted"; exit 1; }
grep -q '"pass": false' "$scratch/result.json" || { echo "an interrupted run must not pass"; exit 1; }
for f in junit.xml telemetry.csv truth.csv plant.json controller.json bus.log; do
  [ -s "$scratch/$f" ] || { echo "missing or empty: $f"; exit 1; }
done
grep -q '"exit_reason": "signal"' "$scratch/plant.json" || { echo "hil-plant's report does not say it was stopped by a signal"; exit 1; }
"$hil" decode "$scratch/bus.log" > "$scratch/decoded.txt" 2>&1 || { echo "hil decode failed on bus.log"; exit 1; }
span=$(awk -F'[()]' 'NR == 1 { t0 = $2 } { t = $2 } END { printf "%.2f", t - t0 }' "$scratch/bus.log")
echo "ok: exit $rc, children stopped, partial result and logs written, bus.log readable ($span s of frames)"
