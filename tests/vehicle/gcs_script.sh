#!/usr/bin/env bash
# gcs_script.sh HIL SCENARIO OUT: the scenario run twice in lockstep, once with the plant's scripted
# ground station and once with `hil gcs --script` as its own process (bus clock; `hil run
# --gcs-script`): both must pass, with the same verdict for every expectation and run check. The
# values differ a little (the external station's commands reach the controller one IMU period and
# some scheduling later); the table of both is printed.
set -uo pipefail
hil=$1 scenario=$2 out=$3
rm -rf "$out"
"$hil" run "$scenario" --out "$out/scripted" -q
a=$?
"$hil" run "$scenario" --gcs-script --out "$out/gcs" -q
b=$?
python3 - "$out/scripted/result.json" "$out/gcs/result.json" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
def verdicts(d):
    v = {("expect", e["name"]): e["pass"] for e in d["expectations"]}
    v.update({("check", c["name"]): c["pass"] for c in d["checks"]})
    return v
va, vb = verdicts(a), verdicts(b)
vals = {e["name"]: e.get("value") for e in b["expectations"]}
bad = 0
for k in sorted(set(va) | set(vb)):
    same = va.get(k) == vb.get(k)
    bad += not same
    val_a = next((e.get("value") for e in a["expectations"] if e["name"] == k[1]), "")
    print(f"{'same' if same else 'DIFFERENT':9} {k[0]:6} {k[1][:60]:60} scripted={va.get(k)} {val_a} gcs={vb.get(k)} {vals.get(k[1], '')}")
print("pass:", a["pass"], b["pass"])
sys.exit(1 if bad or not a["pass"] or not b["pass"] else 0)
PY
rc=$?
grep -q 'new commands' "$out/gcs/gcs.log" && tail -1 "$out/gcs/gcs.log"
[ $a -eq 0 ] && [ $b -eq 0 ] && [ $rc -eq 0 ] && { echo "PASS: same verdicts with hil gcs --script"; exit 0; }
echo "FAIL: scripted exit $a, gcs exit $b, verdicts compared: $rc"
exit 1
