#!/usr/bin/env bash
# board-tier.sh [--bus BUS] [--controller-bus BUS] [--parts 1,2,3,4,5] [--scenarios 'fig8_wall_contact ...']
#               HIL CONTROLLER FAKE_CONTROLLER SOURCE_DIR OUT
#
# The board in the loop as CI runs it (docs/board-in-the-loop.md): hil-controller is started first,
# alone, as a standalone service on the vehicle bus (a named simbus by default, or --bus vcan0 /
# can0, e.g. inside the VM tier), and every run is then `hil run ... --controller external`:
#   1. fig8, fig9 and hover back to back against that one process (each its own session; fig8 needs
#      vm.x.stiffness 7.2, fig9 and hover the default 14.4: set and read back each time), with the
#      same verdicts and plant ground truth as the same scenarios with a spawned controller;
#   2. a sweep whose runs change vm.x.stiffness: each run's value applied and verified, and the
#      steady contact forces in the ratio of the closed form;
#   3. the controller killed and restarted mid-run: the run ends "controller restarted" (exit 1), and
#      the restarted process serves the next run; stopped mid-run: "controller stalled" (exit 1);
#   4. refusals before the clock starts (exit 2, hil-plant never started): a controller of another
#      software version, another parameter table, one that refuses a parameter, one that answers
#      nothing, and no controller at all;
#   5. hil params (list, get, set, a refused set, an unknown name, save, erase, restart) and
#      hil judge on a run's bus.log.
# --parts runs only the parts listed and --scenarios only those of part 1 (names of scenarios/, or
# paths of .yaml files; e.g. --parts 1,4 --scenarios tests/board/takeoff.yaml where a bus is slow,
# such as the emulated CAN controllers of the real-CAN VM tier). --bus is what hil run is given
# (e.g. can0,can2: vehicle and instrument bus); --controller-bus is where hil-controller and the fake
# controllers run (default: the vehicle bus), e.g. can1, a second controller on the vehicle bus.
# Prints one line per check and the wall time of each part; exit 0 when every check passed.
set -uo pipefail
bus= cbus= parts=1,2,3,4,5 scenarios="fig8_wall_contact fig9_human_push hover"
while [ $# -gt 0 ]; do
  case $1 in
    --bus) bus=$2; shift 2 ;;
    --controller-bus) cbus=$2; shift 2 ;;
    --parts) parts=$2; shift 2 ;;
    --scenarios) scenarios=$2; shift 2 ;;
    *) break ;;
  esac
done
[ $# -eq 5 ] || {
  echo "usage: $0 [--bus BUS] [--controller-bus BUS] [--parts LIST] [--scenarios LIST] HIL CONTROLLER FAKE_CONTROLLER SOURCE_DIR OUT" >&2
  exit 2
}
want() { case ",$parts," in *",$1,"*) return 0 ;; esac; return 1; }
hil=$1 ctl=$2 fake=$3 src=$4 out=$5
if [ -z "$bus" ]; then
  bus=simbus:board
fi
vbus=${bus%%,*}         # the vehicle bus: where hil params finds the node
[ -n "$cbus" ] || cbus=$vbus
scenario_file() { case $1 in */* | *.yaml) echo "$1" ;; *) echo "$src/scenarios/$1.yaml" ;; esac; }
scenario_name() { basename "$1" .yaml; }
case $bus in simbus:*) export HIL_SIMBUS_SCOPE="board-$$" ;; esac
rm -rf "$out" && mkdir -p "$out"
fail=0
check() { # check NAME CONDITION...: prints ok/FAIL
  local name=$1
  shift
  if "$@"; then echo "ok    $name"; else
    echo "FAIL  $name"
    fail=1
  fi
}
t_part=$SECONDS
part() {
  echo "--- $1 ($((SECONDS - t_part)) s since the previous part)"
  t_part=$SECONDS
}

pids=()
ctl_pid=
fifos=$(mktemp -d)
cleanup() {
  rm -rf "$fifos"
  for p in "${pids[@]}" $ctl_pid; do kill "$p" 2> /dev/null; done
  wait 2> /dev/null
  case $bus in simbus:*) rm -f /dev/shm/hil-simbus.$(id -u).$HIL_SIMBUS_SCOPE.* ;; esac
}
trap cleanup EXIT

# The controller as the board runs it: its own parameter file, started before anything else.
cp "$src/controller/params/pelican.yaml" "$out/controller.yaml"
start_controller() {
  "$ctl" --bus "$cbus" --node-id 10 --params "$out/controller.yaml" --report "$out/controller.json" \
    >> "$out/controller.log" 2>&1 &
  ctl_pid=$!
  local i
  for i in $(seq 100); do
    "$hil" params --bus "$vbus" --node 10 get vehicle.mass > /dev/null 2>&1 && return 0
    sleep 0.1
  done
  echo "FAIL  hil-controller did not come up on $cbus"
  cat "$out/controller.log"
  exit 1
}
start_controller
first_pid=$ctl_pid
echo "hil-controller pid $ctl_pid on $cbus"

json() { # json FILE EXPR: one value of a JSON file (python3 is part of the test packages' deps)
  python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(eval(sys.argv[2]))" "$1" "$2"
}

if want 1; then
part "1. $scenarios back to back against one controller"
sessions=()
for f in $scenarios; do
  s=$(scenario_name "$f")
  "$hil" run "$(scenario_file "$f")" --bus "$bus" --controller external --out "$out/$s" > "$out/$s.txt" 2>&1
  rc=$?
  check "$s against the external controller passes (exit $rc)" test $rc -eq 0
  [ $rc -eq 0 ] || cat "$out/$s.txt"
  sessions+=("$(json "$out/$s/result.json" "d['external_controller']['session']")")
  head -2 "$out/$s.txt" | tail -1
done
# The same scenarios with the controller hil run spawns (on its private simbus): the same plant
# ground truth byte for byte, and the same verdicts.
same_verdicts() {
  python3 - "$1" "$2" << 'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
ea = [(e["name"], e["pass"], e["detail"]) for e in a["expectations"]]
eb = [(e["name"], e["pass"], e["detail"]) for e in b["expectations"]]
if a["pass"] != b["pass"] or ea != eb:
    sys.exit("external: %s %s\nspawned:  %s %s" % (a["pass"], ea, b["pass"], eb))
PY
}
for f in $scenarios; do
  s=$(scenario_name "$f")
  "$hil" run "$(scenario_file "$f")" --out "$out/spawned_$s" -q > /dev/null 2>&1
  check "$s: the spawned controller's run gives the same verdicts" same_verdicts "$out/$s/result.json" "$out/spawned_$s/result.json"
  check "$s: ... and the same plant ground truth (truth.csv byte for byte)" cmp -s "$out/$s/truth.csv" "$out/spawned_$s/truth.csv"
done
check "one process served them all (pid $ctl_pid)" test "$ctl_pid" = "$first_pid" -a -d /proc/$ctl_pid
consecutive=1
for i in "${!sessions[@]}"; do [ "${sessions[$i]}" -eq $((sessions[0] + i)) ] || consecutive=0; done
check "one session each, in a row (${sessions[*]})" test $consecutive -eq 1
if [ "$scenarios" = "fig8_wall_contact fig9_human_push hover" ]; then
  check "fig8 set vm.x.stiffness 14.4 -> 7.2" grep -q '"vm.x.stiffness 14.4 -> 7.2"' "$out/fig8_wall_contact/result.json"
  check "fig9 set it back 7.2 -> 14.4" grep -q '"vm.x.stiffness 7.2 -> 14.4"' "$out/fig9_human_push/result.json"
  check "hover had nothing to set" test "$(json "$out/hover/result.json" "len(d['external_controller']['params_set'])")" -eq 0
fi

fi
if want 2; then
part "2. a sweep whose runs change the controller's parameters"
cat > "$out/kpv_sweep.yaml" << EOF
sweep:
  name: board_kpv
  base: $src/scenarios/fig8_wall_contact.yaml
  parameters:
    - {key: controller.vm.x.stiffness, label: kpv, values: [7.2, 28.8]}
  set:
    buses.vehicle: $vbus
    buses.instrument: simbus
    duration_s: 32
    expect[metric=contact_force_error].window_s: [27, 32]
    expect[metric=contact_losses].window_s: [25, 32]
    expect[metric=force_estimate_error].window_s: [27, 32]
    expect[metric=settling_time]: {metric: wall1_fn_N, stat: std, window_s: [27, 32], max: 0.05}
  expect:
    - {name: steady contact force, metric: contact_force, window_s: [27, 32], min: 0.25}
  checks:
    - {name: steady forces in the ratio of the closed form, metric: steady contact force, scales_as: {kpv: -1}, tol: 0.03}
EOF
"$hil" sweep "$out/kpv_sweep.yaml" --controller external --out "$out/sweep" > "$out/sweep.txt" 2>&1
rc=$?
check "the sweep passes, one run at a time, its check included (exit $rc)" test $rc -eq 0
grep -E "^\[|ok |FAIL" "$out/sweep.txt" | head -8
check "run 0 applied and read back vm.x.stiffness 7.2" grep -q '"vm.x.stiffness [0-9.]* -> 7.2"' "$out/sweep/0000-kpv7.2-seed8/result.json"
check "run 1 applied and read back vm.x.stiffness 28.8" grep -q '"vm.x.stiffness 7.2 -> 28.8"' "$out/sweep/0001-kpv28.8-seed8/result.json"

fi
if want 3; then
part "3. restart and stop of the controller in the middle of a run"
# A longer hover, so that the run is surely under way when the controller goes.
sed 's/^duration_s: .*/duration_s: 120/' "$src/scenarios/hover.yaml" > "$out/hover_long.yaml"
grep -q '^duration_s: 120' "$out/hover_long.yaml" || echo "FAIL  hover.yaml has no duration_s line"
wait_clock() { # waits until the run in $1 has simulated time going (its first session step seen)
  local i
  for i in $(seq 200); do
    [ -n "$(ls "$1"/bus-*.rec 2> /dev/null)" ] && [ "$(cat "$1"/bus-*.rec 2> /dev/null | wc -c)" -gt 2000000 ] && return 0
    sleep 0.05
  done
  return 1
}
"$hil" run "$out/hover_long.yaml" --bus "$bus" --controller external --out "$out/restart" > "$out/restart.txt" 2>&1 &
run_pid=$!
check "the run got going" wait_clock "$out/restart"
kill -KILL $ctl_pid
wait $ctl_pid 2> /dev/null
start_controller # what systemd's Restart= does
wait $run_pid
rc=$?
check "a restart mid-run ends the run (exit $rc = 1)" test $rc -eq 1
check "... named 'controller restarted'" grep -q "controller restarted" "$out/restart.txt"
grep -m1 "controller restarted" "$out/restart.txt"
"$hil" run "$src/scenarios/hover.yaml" --bus "$bus" --controller external --out "$out/after_restart" > "$out/after_restart.txt" 2>&1
check "the restarted controller serves the next run (exit $?)" test $? -eq 0

# The plant's lockstep bound on a reply, 2 s here (hover.yaml has no harness section of its own).
sed 's/^duration_s: .*/duration_s: 120/' "$src/scenarios/hover.yaml" > "$out/hover_stop.yaml"
printf 'harness:\n  stall_timeout_s: 2\n' >> "$out/hover_stop.yaml"
"$hil" run "$out/hover_stop.yaml" --bus "$bus" --controller external --out "$out/stop" > "$out/stop.txt" 2>&1 &
run_pid=$!
check "the run got going" wait_clock "$out/stop"
kill -STOP $ctl_pid
t0=$SECONDS
wait $run_pid
rc=$?
kill -CONT $ctl_pid
check "a controller that stops answering ends the run (exit $rc = 1, after $((SECONDS - t0)) s)" test $rc -eq 1
check "... named 'controller stalled'" grep -q "controller stalled" "$out/stop.txt"

fi
if want 4; then
part "4. refused before the clock starts"
refusal() { # refusal NAME NODE KIND TEXT: a fake controller of KIND (or none) on NODE; hil run exit 2, TEXT
  local name=$1 node=$2 kind=$3 text=$4 fpid=
  if [ "$kind" != none ]; then
    # Its "ready" through a FIFO (the VM has no /dev/fd for a process substitution), in a local
    # folder: OUT may be a host folder shared into the VM, where no FIFO can be made.
    mkfifo "$fifos/fake_$kind.ready" || { check "a FIFO for the fake controller's ready line" false; return; }
    "$fake" "$cbus" "$node" "$kind" > "$fifos/fake_$kind.ready" &
    fpid=$!
    pids+=($fpid)
    read -r -t 10 l < "$fifos/fake_$kind.ready" || check "the fake controller ($kind) says it is ready" false
  fi
  local t0=$SECONDS
  "$hil" run "$src/scenarios/fig8_wall_contact.yaml" --bus "$bus" --controller "external=$node" \
    --out "$out/refuse_$kind" > "$out/refuse_$kind.txt" 2>&1
  local rc=$?
  check "$name: exit $rc = 2 after $((SECONDS - t0)) s" test $rc -eq 2
  check "... named '$text'" grep -q "$text" "$out/refuse_$kind.txt"
  grep -m1 "$text" "$out/refuse_$kind.txt" | cut -c1-200
  check "... and hil-plant never started" test ! -e "$out/refuse_$kind/plant.log"
  [ -n "$fpid" ] && kill $fpid
}
refusal "another software version" 11 version "controller mismatch"
refusal "another parameter table" 12 table "controller mismatch"
refusal "a parameter refused" 13 refuse "controller refused"
refusal "no answer to requests" 15 silent "controller not answering"
refusal "no controller at all" 14 none "controller missing"

fi
if want 5; then
part "5. hil params and hil judge"
"$hil" params --bus "$vbus" --node 10 list > "$out/list.txt" 2>&1
check "hil params list: exit $?, every parameter of the table" \
  test "$(grep -c -E '^[a-z]+\.' "$out/list.txt")" -eq "$("$ctl" --print-params | grep -c -E '^[a-z]+\.')"
tail -1 "$out/list.txt"
"$hil" params --bus "$vbus" --node 10 set vm.x.stiffness 20 > "$out/set.txt" 2>&1
check "set vm.x.stiffness 20 (exit $?)" grep -q "vm.x.stiffness = 20 (was" "$out/set.txt"
"$hil" params --bus "$vbus" --node 10 set vm.x.stiffness -5 > "$out/set_bad.txt" 2>&1
check "a value out of range is refused (exit $? = 1)" grep -q "refused: vm.x.stiffness stays 20" "$out/set_bad.txt"
"$hil" params --bus "$vbus" --node 10 get no.such.param > "$out/get_bad.txt" 2>&1
check "an unknown name (exit $? = 1)" grep -q "has no parameter 'no.such.param'" "$out/get_bad.txt"
"$hil" params --bus "$vbus" --node 10 save > "$out/save.txt" 2>&1
check "save writes the controller's file" grep -q "stiffness: 20" "$out/controller.yaml"
"$hil" params --bus "$vbus" --node 10 restart > "$out/restart_cmd.txt" 2>&1
check "restart: the same process comes back (exit $?)" test -d /proc/$ctl_pid
cat "$out/restart_cmd.txt"
"$hil" params --bus "$vbus" --node 10 get vm.x.stiffness > "$out/get.txt" 2>&1
check "after the restart the saved value is in force" grep -q "vm.x.stiffness = 20 " "$out/get.txt"
"$hil" params --bus "$vbus" --node 10 erase > "$out/erase.txt" 2>&1
check "erase (exit $?)" grep -q "stiffness: 14.4" "$out/controller.yaml"
if [ -f "$out/fig8_wall_contact/bus.log" ]; then  # part 1's fig8
"$hil" judge "$src/scenarios/fig8_wall_contact.yaml" "$out/fig8_wall_contact/bus.log" > "$out/judge.txt" 2>&1
rc=$?
tail -1 "$out/judge.txt"
check "hil judge on fig8's bus.log: exit $rc = 0, the truth-only expectations listed" grep -q "^PASS  2 judged, 2 passed, 0 failed; 3 not judgeable" "$out/judge.txt"
# The same verdicts as hil run's (one judge), and the same again on the log with its frames stamped by
# a wall clock, as candump -l on the vehicle writes them (the messages keep the IMU's time).
python3 - "$out/fig8_wall_contact/bus.log" "$out/fig8_wall.log" << 'PY'
import sys
with open(sys.argv[1]) as i, open(sys.argv[2], "w") as o:
    for line in i:
        t, rest = line.split(") ", 1)
        s, u = t[1:].split(".")
        o.write("(%d.%s) %s" % (int(s) + 1700000000, u, rest))
PY
"$hil" judge "$src/scenarios/fig8_wall_contact.yaml" "$out/fig8_wall_contact/bus.log" --json "$out/judge.json" > /dev/null 2>&1
"$hil" judge "$src/scenarios/fig8_wall_contact.yaml" "$out/fig8_wall.log" --json "$out/judge_wall.json" > /dev/null 2>&1
same_as_run() {
  python3 - "$out/fig8_wall_contact/result.json" "$out/judge.json" "$out/judge_wall.json" << 'PY'
import json, sys
run = {e["name"]: e["detail"] for e in json.load(open(sys.argv[1]))["expectations"]}
for path in sys.argv[2:]:
    for e in json.load(open(path))["expectations"]:
        if e["status"] != "not judgeable" and run[e["name"]] != e["detail"]:
            sys.exit("%s: %s\n  vs hil run: %s" % (path, e["detail"], run[e["name"]]))
PY
}
check "hil judge's verdicts are hil run's, also on wall-clock frame stamps" same_as_run
fi
fi

kill -TERM $ctl_pid
wait $ctl_pid
check "the controller ends cleanly on SIGTERM (exit $?)" test $? -eq 0
ctl_pid=
[ $fail -eq 0 ] && echo "PASS: board tier on $bus" || echo "FAIL: board tier on $bus"
exit $fail
