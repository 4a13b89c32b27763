#!/usr/bin/env bash
# measure.sh [--bus BUS] [--runs N] [--scenario FILE] HIL CONTROLLER SOURCE_DIR OUT
#
# The board-in-the-loop figures of docs/board-in-the-loop.md, in one invocation: the scenario (fig8
# by default) in lockstep, alternately with a controller hil run spawns and against an external one
# (started here, standalone, like the board's), on the same kind of bus (a named simbus by default,
# or e.g. --bus vcan0; neither pinned nor busy-waiting, since hil run spins and pins only its private
# simbus), N times each. Prints the medians of:
#   - the lockstep real-time factor of hil-plant's loop (plant.json timing.real_time_factor), and
#     external / spawned;
#   - the wall time from the start of hil run to the first simulated step: spawned = the plant ready
#     + its wait for the controller's first NodeStatus; external = discovery, identity, session
#     start, parameter push and read-back, the plant ready, the announcing Session request, the first
#     ImuSample (result.json external_controller.phases_s);
#   - the GetSet round trip of the set-up (each run's median, p90 and max).
set -uo pipefail
bus=simbus:measure runs=5 scenario=
while [ $# -gt 0 ]; do
  case $1 in
    --bus) bus=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    --scenario) scenario=$2; shift 2 ;;
    *) break ;;
  esac
done
[ $# -eq 4 ] || { echo "usage: $0 [--bus BUS] [--runs N] [--scenario FILE] HIL CONTROLLER SOURCE_DIR OUT" >&2; exit 2; }
hil=$1 ctl=$2 src=$3 out=$4
[ -n "$scenario" ] || scenario=$src/scenarios/fig8_wall_contact.yaml
case $bus in simbus:*) export HIL_SIMBUS_SCOPE="measure-$$" ;; esac
rm -rf "$out" && mkdir -p "$out"
cp "$src/controller/params/pelican.yaml" "$out/controller.yaml"
"$ctl" --bus "$bus" --node-id 10 --params "$out/controller.yaml" > "$out/controller.log" 2>&1 &
ctl_pid=$!
trap 'kill $ctl_pid 2> /dev/null; wait 2> /dev/null; case $bus in simbus:*) rm -f /dev/shm/hil-simbus.$(id -u).$HIL_SIMBUS_SCOPE.* ;; esac' EXIT
for i in $(seq 100); do "$hil" params --bus "$bus" --node 10 get vehicle.mass > /dev/null 2>&1 && break; sleep 0.1; done

for k in $(seq "$runs"); do
  "$hil" run "$scenario" --bus "$bus" --out "$out/spawned-$k" -q > /dev/null 2>&1 || echo "spawned run $k failed"
  "$hil" run "$scenario" --bus "$bus" --controller external --out "$out/external-$k" -q > /dev/null 2>&1 ||
    echo "external run $k failed"
done
python3 - "$out" "$runs" "$bus" << 'EOF'
import json, statistics, sys
out, runs, bus = sys.argv[1], int(sys.argv[2]), sys.argv[3]
def load(kind, k, name):
    return json.load(open(f"{out}/{kind}-{k}/{name}"))
rtf = {"spawned": [], "external": []}
first = {"spawned": [], "external": []}
phases = {k: [] for k in ("found", "identified", "session_started", "params_pushed", "announced", "first_step")}
rtt_med, rtt_p90, rtt_max, nget = [], [], [], []
for k in range(1, runs + 1):
    for kind in ("spawned", "external"):
        r, p = load(kind, k, "result.json"), load(kind, k, "plant.json")
        rtf[kind].append(p["timing"]["real_time_factor"])
        if kind == "spawned":
            first[kind].append(r["outcome"]["phases_s"]["plant_ready"] + p["timing"]["start_wait_s"])
        else:
            e = r["external_controller"]
            first[kind].append(e["phases_s"]["first_step"])
            for n in phases: phases[n].append(e["phases_s"][n])
            g = e["getset_round_trip_us"]
            rtt_med.append(g["median"]); rtt_p90.append(g["p90"]); rtt_max.append(g["max"]); nget.append(g["count"])
m = statistics.median
print(f"bus {bus}, {runs} runs of each, alternating")
print(f"lockstep real-time factor (hil-plant's loop): spawned {m(rtf['spawned']):.2f}, external {m(rtf['external']):.2f}, "
      f"external/spawned {m([e / s for e, s in zip(rtf['external'], rtf['spawned'])]):.2f}")
print(f"  per run: spawned {' '.join(f'{x:.2f}' for x in rtf['spawned'])}; external {' '.join(f'{x:.2f}' for x in rtf['external'])}")
print(f"hil run start -> first simulated step: spawned {1000 * m(first['spawned']):.0f} ms, external {1000 * m(first['external']):.0f} ms")
print("  external set-up (ms since start, medians): " + ", ".join(f"{n} {1000 * m(v):.1f}" for n, v in phases.items()))
print(f"GetSet round trip during the set-up: median {m(rtt_med):.0f} us, p90 {m(rtt_p90):.0f} us, max {m(rtt_max):.0f} us "
      f"({m(nget):.0f} GetSet per run)")
EOF
