#!/bin/sh
# bus_load_config.sh HIL SCENARIO SCRATCH: `hil bus-load` of a configuration (bus_schedule.hpp).
#  - no configuration, and a scenario of default rates: the default schedule, 464.88 kbit/s, exit 0;
#  - --world with imu.rate_hz 1000: 500 more ImuSample and RawCommand per second, 320 kbit/s more
#    (3 + 1 frames of 160 worst-case bits each), over the 50% budget: exit 1;
#  - --params with nodes.imu 33: ImuSample and the IMU's NodeStatus from node 33;
#  - a scenario with a faster mocap and a controller override: both show;
#  - a bad world, parameter or scenario file: exit 2, "hil bus-load: FILE:LINE:COL: key"; --world
#    with a scenario: exit 2.
hil=$1 scenario=$2 scratch=$3
fails=0
bad() { echo "FAIL: $*"; fails=$((fails + 1)); }
rm -rf "$scratch" && mkdir -p "$scratch" || exit 2
# run RC CMD...: CMD exits RC; its stdout is in $scratch/out, its stderr in $scratch/err.
run() {
  want=$1
  shift
  "$@" > "$scratch/out" 2> "$scratch/err"
  rc=$?
  [ $rc -eq "$want" ] || bad "$* exited $rc (want $want): $(head -c 300 "$scratch/err")"
}
total() { awk '$1 == "total" { print $2 }' "$scratch/out"; }
# row TYPE NODE: "rate frames" of the table row of TYPE from NODE.
row() { awk -v t="$1" -v n="$2" '$1 == t && $2 == n { print $3, $5 }' "$scratch/out"; }

run 0 "$hil" bus-load
[ "$(total)" = 464.88 ] || bad "default total $(total) kbit/s, want 464.88"
grep -q '^configuration: defaults$' "$scratch/out" || bad "no 'configuration: defaults' line"
run 0 "$hil" bus-load "$scenario"
[ "$(total)" = 464.88 ] || bad "$scenario: total $(total) kbit/s, want 464.88 (default rates)"

printf 'imu:\n  rate_hz: 1000\n' > "$scratch/fast.yaml"
run 1 "$hil" bus-load --world "$scratch/fast.yaml"
[ "$(total)" = 784.88 ] || bad "imu 1 kHz: total $(total) kbit/s, want 464.88 + 320 = 784.88"
[ "$(row hil.sensors.ImuSample 30)" = "1000.0 3" ] || bad "imu 1 kHz: ImuSample row '$(row hil.sensors.ImuSample 30)'"
[ "$(row uavcan.equipment.esc.RawCommand 10)" = "1000.0 1" ] || bad "imu 1 kHz: RawCommand row '$(row uavcan.equipment.esc.RawCommand 10)'"
grep -q "OVER" "$scratch/out" || bad "imu 1 kHz: no OVER"

printf 'nodes:\n  imu: 33\n' > "$scratch/params.yaml"
run 0 "$hil" bus-load --params "$scratch/params.yaml"
[ "$(row hil.sensors.ImuSample 33)" = "500.0 3" ] || bad "nodes.imu 33: ImuSample row '$(row hil.sensors.ImuSample 33)'"
[ "$(row uavcan.protocol.NodeStatus 33)" = "1.0 1" ] || bad "nodes.imu 33: no NodeStatus from 33"
[ -z "$(row hil.sensors.ImuSample 30)" ] || bad "nodes.imu 33: ImuSample from 30 still there"
[ "$(total)" = 464.88 ] || bad "nodes.imu 33: total $(total), want 464.88"

# A scenario: its world's rates (here mocap at 200 Hz); with --params, that file's node IDs.
sed 's/^duration_s: .*/&\nmocap:\n  rate_hz: 200/' "$scenario" > "$scratch/mocap200.yaml"
run 1 "$hil" bus-load "$scratch/mocap200.yaml"  # 52.8%: over the budget
[ "$(row hil.sensors.MocapPose 31)" = "200.0 4" ] || bad "mocap 200 Hz scenario: MocapPose row '$(row hil.sensors.MocapPose 31)'"
# 100 more MocapPose per second: 3 frames of 8 and one of 7 data bytes (160 + 160 + 160 + 150 bits).
[ "$(total)" = 527.88 ] || bad "mocap 200 Hz scenario: total $(total), want 464.88 + 63 = 527.88"
run 1 "$hil" bus-load --params "$scratch/params.yaml" "$scratch/mocap200.yaml"
[ "$(row hil.sensors.ImuSample 33)" = "500.0 3" ] || bad "--params with a scenario: ImuSample row '$(row hil.sensors.ImuSample 33)'"

# Bad files: the file, line and key, exit 2, nothing on stdout.
printf 'imu:\n  rate_hz: -5\n' > "$scratch/bad_world.yaml"
run 2 "$hil" bus-load --world "$scratch/bad_world.yaml"
grep -q "^hil bus-load: .*bad_world.yaml:2:[0-9]*: imu.rate_hz: " "$scratch/err" || bad "bad world: $(cat "$scratch/err")"
[ ! -s "$scratch/out" ] || bad "bad world: something on stdout"
printf 'nodes:\n  imu: 300\n' > "$scratch/bad_params.yaml"
run 2 "$hil" bus-load --params "$scratch/bad_params.yaml"
grep -q "^hil bus-load: .*bad_params.yaml:2:[0-9]*: key 'nodes.imu'" "$scratch/err" || bad "bad params: $(cat "$scratch/err")"
printf 'imu:\n  rate_hzz: 500\n' > "$scratch/typo.yaml"
run 2 "$hil" bus-load --world "$scratch/typo.yaml"
grep -q "typo.yaml:2:[0-9]*: imu.rate_hzz" "$scratch/err" || bad "unknown world key: $(cat "$scratch/err")"
sed 's/^duration_s: .*/&\nimu:\n  rate_hz: abc/' "$scenario" > "$scratch/bad_scenario.yaml"
run 2 "$hil" bus-load "$scratch/bad_scenario.yaml"
grep -q "^hil bus-load: .*bad_scenario.yaml:[0-9]*:[0-9]*: imu.rate_hz" "$scratch/err" || bad "bad scenario: $(cat "$scratch/err")"
run 2 "$hil" bus-load --world "$scratch/fast.yaml" "$scenario"
run 2 "$hil" bus-load --world "$scratch/none.yaml"
grep -q "none.yaml" "$scratch/err" || bad "missing world: $(cat "$scratch/err")"

rm -rf "$scratch"
[ $fails -eq 0 ] && echo "bus-load configurations: ok"
[ $fails -eq 0 ]
