#!/bin/sh
# lockstep_loss.sh HIL SCENARIO SCRATCH: a lockstep run that loses one ImuSample and one RawCommand
# (tests/harness/loss/lockstep_loss.yaml) recovers: it completes, every expectation passes, the
# vehicle flies byte for byte as the same scenario without the losses, and the run fails only its
# "record complete" check, which names the resends; result.json counts them (hil-plant's
# imu_resends, hil-controller's imu_resends_answered).
hil=$1 file=$2 scratch=$3
rm -rf "$scratch"; mkdir -p "$scratch"
"$hil" run "$file" --out "$scratch/loss" > "$scratch/loss.out" 2>&1; rc=$?
cat "$scratch/loss.out"
[ $rc -eq 1 ] || { echo "hil run exited $rc, want 1 (record incomplete)"; exit 1; }
# The same scenario without its faults: the reference flight.
sed '/^faults:/,$d' "$file" > "$scratch/clean.yaml"
"$hil" run "$scratch/clean.yaml" --scenario-dir "$(dirname "$file")" --out "$scratch/clean" -q || { echo "the lossless run failed"; exit 1; }
python3 - "$scratch/loss/result.json" <<'PY' || exit 1
import json, sys
r = json.load(open(sys.argv[1]))
checks = {c["name"]: c for c in r["checks"]}
bad = []
if not checks["run completed"]["pass"]: bad.append("the run did not complete: " + checks["run completed"]["detail"])
rc = checks["record complete"]
if rc["pass"]: bad.append("record complete passed despite two lost frames")
if "lockstep: 2 IMU samples resent" not in rc["detail"] or "1 answered again by hil-controller" not in rc["detail"]:
    bad.append("record complete does not name the resends: " + rc["detail"])
for e in r["expectations"]:
    if not e["pass"]: bad.append("expectation failed: %s: %s" % (e["name"], e["detail"]))
a = r["accounting"]
if a["lockstep"] != {"imu_resends": 2, "imu_resends_answered": 1, "imu_resends_late": 0}: bad.append("lockstep counters %s" % a["lockstep"])
if a["frames_missing"] != 0: bad.append("%d frames missing from bus.log" % a["frames_missing"])
p = r["reports"]["hil-plant"]
if p["imu_resends"] != 2 or p["reply_timeout_us"] != 250000: bad.append("plant: resends %s, reply timeout %s" % (p["imu_resends"], p["reply_timeout_us"]))
if p["raw_commands"]["unsolicited"] != 0: bad.append("plant: unsolicited RawCommands %d" % p["raw_commands"]["unsolicited"])
if r["reports"]["hil-controller"]["node"]["imu_resends_answered"] != 1: bad.append("controller: imu_resends_answered")
for b in bad: print("lockstep_loss: " + b)
sys.exit(1 if bad else 0)
PY
cmp "$scratch/loss/truth.csv" "$scratch/clean/truth.csv" || { echo "the losses changed the flight (truth.csv differs)"; exit 1; }
echo "ok: 2 frames lost, 2 resends, the same flight as without the losses, record complete failed"
