#!/usr/bin/env bash
# stack.sh CASE HIL PLANT CONTROLLER BUS_FLOOD WORLD PARAMS OUT: hil-plant (real time) and
# hil-controller on a private simbus, then `hil preflight` (or `hil gcs`) against them.
#   complete      every node there               => preflight exit 0, "preflight OK"
#   esc_missing   plant --disable-node 21        => exit 1 naming "esc1 (21): missing"
#   unhealthy     plant --node-health 30=warning => exit 1 naming "imu (30): unhealthy: health WARNING"
#   busy          a node floods 12000 frames/s   => exit 1 naming the bus load over the budget
#   gcs_commands  plant without its ground station, `hil gcs ... arm then hover 0 0 -0.6`
#                 => the station's view shows the controller armed in hold, then preflight (with the
#                    station alive) exit 0
set -uo pipefail
case_=$1 hil=$2 plant=$3 ctl=$4 flood=$5 world=$6 params=$7 out=$8
rm -rf "$out" && mkdir -p "$out"
export HIL_SIMBUS_SCOPE="stack-$case_-$$"
bus=simbus:veh
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2> /dev/null; done
  wait 2> /dev/null
  rm -f /dev/shm/hil-simbus.$(id -u).$HIL_SIMBUS_SCOPE.*
}
trap cleanup EXIT

plant_args=()
case $case_ in
  esc_missing) plant_args=(--disable-node 21) ;;
  unhealthy) plant_args=(--node-health 30=warning) ;;
  gcs_commands) plant_args=(--disable-node 40) ;;
esac
# The plant says "ready" on fd 3 once its endpoints are open; the controller's NodeStatus starts its time.
exec {pfd}< <(exec "$plant" --bus "$bus" --world "$world" --realtime --duration 60 --ready-fd 3 "${plant_args[@]}" \
  3>&1 >> "$out/plant.log" 2>&1)
pids+=($!)
read -r -t 20 l <&$pfd
[ "$l" = ready ] || { echo "FAIL: hil-plant did not start"; cat "$out/plant.log"; exit 1; }
"$ctl" --bus "$bus" --node-id 10 --params "$params" > "$out/controller.log" 2>&1 &
pids+=($!)

expect_rc=1
expect_text=
case $case_ in
  complete) expect_rc=0 expect_text="preflight OK" ;;
  esc_missing) expect_text="esc1 (21): missing" ;;
  unhealthy) expect_text="imu (30): unhealthy: health WARNING" ;;
  busy)
    exec {ffd}< <(exec "$flood" "$bus" 12000 30)
    pids+=($!)
    read -r -t 20 l <&$ffd
    [ "$l" = ready ] || { echo "FAIL: bus_flood did not start"; exit 1; }
    expect_text="bus: load"
    ;;
  gcs_commands)
    "$hil" gcs --bus "$bus" arm then hover 0 0 -0.6 > "$out/gcs.txt" 2> "$out/gcs.log" &
    pids+=($!)
    expect_rc=0 expect_text="preflight OK"
    ;;
esac
# Listen 4 s: NodeStatus comes at 1 Hz, and the controller reports OPERATIONAL from its first
# NodeStatus after its estimate is valid (its second one).
# The load budget is the real 50% only where it is the subject (busy): the default schedule is 46.5%,
# and a real-time plant on a loaded CI machine that fell behind catches up (it keeps its schedule),
# which can put a little more than the schedule's rate into the window.
budget=60
[ "$case_" = busy ] && budget=50
"$hil" preflight --bus "$bus" --timeout 4 --budget $budget > "$out/preflight.txt" 2>&1
rc=$?
cat "$out/preflight.txt"
fail=0
[ $rc -eq $expect_rc ] || { echo "FAIL: preflight exit $rc, expected $expect_rc"; fail=1; }
grep -qF "$expect_text" "$out/preflight.txt" || { echo "FAIL: '$expect_text' not in the report"; fail=1; }
# Beside the measured load, the schedule of the configuration (the defaults here: `hil bus-load`).
grep -qF 'schedule of the configuration (`hil bus-load`): 46.5% of 1000 kbit/s' "$out/preflight.txt" ||
  { echo "FAIL: no schedule of the configuration in the report"; fail=1; }
if [ "$case_" = gcs_commands ]; then
  # The station's plain-line view (stdout is not a terminal): the controller armed, holding.
  grep -q 'state hold armed' "$out/gcs.txt" || { echo "FAIL: the controller did not report armed in hold"; tail -5 "$out/gcs.txt"; cat "$out/gcs.log"; fail=1; }
  grep 'state hold armed' "$out/gcs.txt" | tail -1
fi
[ $fail -eq 0 ] && echo "PASS: $case_"
exit $fail
