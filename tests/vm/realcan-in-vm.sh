#!/bin/sh
# realcan-in-vm.sh HIL TEST_BUS_SOCKETCAN SCENARIO...: the checks of the real-CAN tier, run inside the
# VM of realcan-tier.sh (can0+can1 and can2+can3: two emulated buses of two SJA1000 controllers).
# Run folders go to $HIL_VM_OUT (kept on the host) or /tmp.
hil=$1
suite=$2
shift 2
out=${HIL_VM_OUT:-/tmp}
rc=0
fail() {
  echo "realcan: FAILED: $*"
  rc=1
}
now() { date +%s.%N; }
secs() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.1f", b - a }'; }

echo "realcan: links at the start"
for i in can0 can1 can2 can3; do ip -details link show "$i" | sed -n '1p;3,4p'; done

if [ "${HIL_REALCAN_SCENARIOS_ONLY:-0}" != 1 ]; then
# 1. The transport suite on real controllers.
t=$(now)
HIL_SOCKETCAN_BUSES=can0+can1,can2+can3 "$suite" >"$out/suite.txt" 2>&1
s=$?
cat "$out/suite.txt"
[ $s -eq 0 ] || fail "test_bus_socketcan on can0+can1,can2+can3 (exit $s)"
grep -q '^\[  SKIPPED \]' "$out/suite.txt" && fail "cases were skipped on the real controllers"
grep -q '^\[  PASSED  \] [1-9]' "$out/suite.txt" || fail "no case of the transport suite passed"
echo "realcan: transport suite took $(secs "$t" "$(now)") s"

# 2. hil preflight reads the driver: state, bit rate; a wrong configured bit rate is refused.
"$hil" preflight --bus can0 --timeout 1 >"$out/preflight.txt" 2>&1
s=$?
cat "$out/preflight.txt"
[ $s -eq 1 ] || fail "preflight on an empty can0 exited $s, not 1 (no node is there)"
grep -q '^link: can0 (can): ERROR-ACTIVE (berr tx 0 rx 0), bitrate 1000000 sample-point 0.750, restart-ms 100, mtu 16 (classic CAN), txqueuelen 10$' \
  "$out/preflight.txt" || fail "preflight did not show can0's state and bit rate"
grep -q '^  link:' "$out/preflight.txt" && fail "preflight refused a healthy can0 at its own bit rate"
"$hil" preflight --bus can0 --timeout 1 --bitrate 500000 >"$out/preflight-500k.txt" 2>&1
cat "$out/preflight-500k.txt"
grep -q '^  link: can0 runs at 1000000 bit/s, the configuration says 500000 bit/s' "$out/preflight-500k.txt" ||
  fail "preflight did not refuse a bit rate the controller does not run at"

# 2b. hil run refuses a link that is down, or at another bit rate than --bitrate, before anything
# starts, and a process asked for CAN FD refuses the classic-only controller, naming it and its MTU.
ip link set can3 down
"$hil" run "$1" --bus can0,can2 --controller-bus can3 --out "$out/refused-down" >"$out/refused-down.txt" 2>&1
s=$?
cat "$out/refused-down.txt"
ip link set can3 up
[ $s -eq 2 ] || fail "hil run on a controller that is down exited $s, not 2"
grep -q 'the CAN bus is not ready:' "$out/refused-down.txt" && grep -q 'controller bus: can3 is down; as root: ip link set can3 type can bitrate 1000000 restart-ms 100 && ip link set can3 up' "$out/refused-down.txt" ||
  fail "hil run did not name the link that is down"
"$hil" run "$1" --bus can0,can2 --controller-bus can1 --bitrate 500000 --out "$out/refused-500k" >"$out/refused-500k.txt" 2>&1
s=$?
cat "$out/refused-500k.txt"
[ $s -eq 2 ] || fail "hil run --bitrate 500000 on controllers at 1 Mbit/s exited $s, not 2"
grep -q '^  vehicle bus: can0 runs at 1000000 bit/s, the configuration says 500000 bit/s' "$out/refused-500k.txt" &&
  grep -q '^  controller bus: can1 runs at 1000000 bit/s' "$out/refused-500k.txt" ||
  fail "hil run did not refuse controllers at another bit rate than --bitrate"
[ -e "$out/refused-500k/bus.log" ] && fail "hil run refused the bus but left a bus.log"
"$hil" run "$1" --bus can0,can2 --controller-bus can1 --plant-arg=--fd --out "$out/refused-fd" >"$out/refused-fd.txt" 2>&1
s=$?
cat "$out/refused-fd.txt"
[ $s -eq 2 ] || fail "hil-plant --fd on a classic-only can0: hil run exited $s, not 2"
grep -q "CAN FD was asked for, but interface 'can0' carries classic CAN only (mtu 16)" "$out/refused-fd.txt" ||
  fail "the FD refusal does not name the interface and its MTU"
fi

# 3. The scenarios over the real drivers.
# The emulated machine runs lockstep at a fraction of real time: each run gets a wall-clock bound of
# HIL_REALCAN_WALL_S (default 1200 s) instead of the scenario's default (60 s + 10 x its duration),
# through a copy of the scenario with a harness.wall_timeout_s (its relative paths resolved against the
# original's folder).
for f in "$@"; do
  n=$(basename "$f" .yaml)
  sf=$f
  if ! grep -q '^harness:' "$f"; then
    sf=$out/$n.yaml
    { cat "$f"; printf '\nharness:\n  wall_timeout_s: %s\n' "${HIL_REALCAN_WALL_S:-1200}"; } >"$sf"
  fi
  t=$(now)
  "$hil" run "$sf" --scenario-dir "$(dirname "$f")" --bus can0,can2 --controller-bus can1 --out "$out/realcan-$n"
  s=$?
  w=$(secs "$t" "$(now)")
  [ $s -eq 0 ] || fail "$n on can0/can1 (vehicle) and can2 (instrument) exited $s"
  python3 - "$out/realcan-$n/result.json" "$w" <<'PY' || fail "$n: the accounting of result.json"
import json, sys
r = json.load(open(sys.argv[1]))
a = r["accounting"]
ok = True
def need(cond, what):
    global ok
    if not cond:
        print("realcan: " + what)
        ok = False
need(a["computed"], "no accounting")
for b in a["buses"]:
    need(b["sent_by_plant"] is not None and b["sent_by_plant"] == b["recorded_from_plant"],
         "%s: hil-plant sent %s frames, bus.log has %s" % (b["bus"], b["sent_by_plant"], b["recorded_from_plant"]))
    if b["bus"] == "can0":
        need(b["sent_by_controller"] is not None and b["sent_by_controller"] == b["recorded_from_controller"],
             "can0: hil-controller sent %s frames, bus.log has %s" % (b["sent_by_controller"], b["recorded_from_controller"]))
    need(all(v == 0 for v in b["lost"].values()), "%s: frames lost at a receiver: %s" % (b["bus"], b["lost"]))
need(a["frames_missing"] == 0 and a["frames_lost_at_receivers"] == 0, "frames missing or lost")
# A resend answered twice was only late (the emulated machine on a loaded host), not a lost frame.
lost_resends = a["lockstep"]["imu_resends"] - a["lockstep"]["imu_resends_late"]
need(lost_resends == 0, "lockstep resent %d samples whose sample or answer was lost" % lost_resends)
links = {l["interface"]: l.get("link", {}) for l in r["bus"]["links"]}
for i in ("can0", "can1", "can2"):
    l = links.get(i, {})
    need(l.get("kind") == "can" and l.get("state") == "ERROR-ACTIVE" and l.get("end_state") == "ERROR-ACTIVE"
         and l.get("bitrate") == 1000000 and l.get("mtu") == 16 and l.get("txqueuelen") == 10,
         "%s: not a healthy classic controller at 1 Mbit/s with txqueuelen 10: %s" % (i, l))
for c in r["checks"]:
    need(c["pass"], "check failed: %s: %s" % (c["name"], c["detail"]))
q = a["tx_queue_full"]
v = a["buses"][0]["load"]
print("realcan: %s: %.2f s simulated in %s s wall (rtf %.3f); frames: can0 plant %d controller %d, can2 plant %d; "
      "missing %d, lost %d; TX queue full: plant %d waits (%.3f per sim s, %d us), controller %d waits (%.3f per sim s, "
      "%d us); lockstep resends %d (%d only late); vehicle load %.1f%% of %d bit/s measured (model %.1f%%)" % (
      r["scenario"], r["duration_s"], sys.argv[2], r["duration_s"] / float(sys.argv[2]),
      a["buses"][0]["recorded_from_plant"], a["buses"][0]["recorded_from_controller"],
      a["buses"][1]["recorded_from_plant"] if len(a["buses"]) > 1 else 0,
      a["frames_missing"], a["frames_lost_at_receivers"],
      q["plant_waits"], q["plant_waits_per_sim_s"], q["plant_wait_us"],
      q["controller_waits"], q["controller_waits_per_sim_s"], q["controller_wait_us"],
      a["lockstep"]["imu_resends"], a["lockstep"]["imu_resends_late"],
      100 * v["utilisation"], v["bitrate"], 100 * v["model_utilisation"]))
sys.exit(0 if ok else 1)
PY
  if [ "${HIL_REALCAN_COMPARE:-}" = 1 ]; then
    t=$(now)
    "$hil" run "$sf" --scenario-dir "$(dirname "$f")" --bus vcan0,vcan1 --out "$out/vcan-$n" -q
    echo "realcan: $n on vcan0/vcan1 in the same VM: exit $?, $(secs "$t" "$(now)") s wall"
  fi
done
# 4. The board in the loop on the real drivers: hil-controller on can1 first, alone, then a short
# scenario against it and the refusals (tests/board/board-tier.sh parts 1 and 4).
if [ -n "${HIL_BOARD_CONTROLLER:-}" ] && [ "${HIL_REALCAN_SCENARIOS_ONLY:-0}" != 1 ]; then
  root=$(cd "$(dirname "$0")/../.." && pwd)
  t=$(now)
  "$root/tests/board/board-tier.sh" --bus can0,can2 --controller-bus can1 --parts 1,4 \
    --scenarios "$root/tests/board/takeoff.yaml" "$hil" "$HIL_BOARD_CONTROLLER" "$HIL_BOARD_FAKE" "$root" "$out/board" ||
    fail "the board tier on the real drivers (hil-controller on can1)"
  echo "realcan: board tier took $(secs "$t" "$(now)") s"
fi

echo "realcan: links at the end"
for i in can0 can1 can2 can3; do ip -details -statistics link show "$i" | sed -n '3p;8,11p'; done
exit $rc
