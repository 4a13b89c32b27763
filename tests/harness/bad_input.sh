#!/usr/bin/env bash
# bad_input.sh HIL HIL_PLANT SCRATCH: the binaries against inputs of any size or kind, through their
# command lines. Every refusal is exit 2 with a message naming the file (and line and key where
# there is one); nothing hangs (each command runs under `timeout`), nothing aborts, nothing is
# written outside the run folder.
#  - under a memory cap (prlimit --as, not in a sanitized build: ASan needs the address space), a
#    50 MB scenario and a candump log naming 100000 interfaces get their size-limit errors, never
#    std::bad_alloc;
#  - a FIFO or /dev/zero as a scenario, a push CSV or a log is refused at once;
#  - seeds out of range or not decimal are refused, never wrapped; a malformed --bus too;
#  - hil report refuses a result.json that is a FIFO instead of waiting on it;
#  - a CAN FD log decoded without --fd fails with the reason;
#  - a push CSV beside the run folder under a similar name is not touched by the run; an existing
#    folder that is not a run folder is not taken over;
#  - a push of 10 kN on a 1 g vehicle (inside the documented ranges) ends hil-plant with its
#    non-finite-state exit (4) and the reason, not with an uncaught exception.
set -uo pipefail
hil=$1 plant=$2 scratch=$3
rm -rf "$scratch"; mkdir -p "$scratch"
fail=0
T() { timeout 60 "$@"; }
# expect RC PATTERN CMD...: CMD exits RC and its output contains PATTERN.
expect() {
  local want=$1 pattern=$2; shift 2
  local out rc
  out=$(T "$@" 2>&1); rc=$?
  if [ $rc -ne "$want" ]; then echo "FAIL: $* exited $rc, want $want: $(echo "$out" | tail -3)"; fail=1; return; fi
  case $out in *"$pattern"*) echo "ok: $(echo "$out" | grep -F -- "$pattern" | head -1 | cut -c1-160)" ;;
    *) echo "FAIL: $*: output does not contain '$pattern': $(echo "$out" | tail -3)"; fail=1 ;; esac
  case $out in *bad_alloc*|*terminate*|*Aborted*) echo "FAIL: $*: aborted: $out"; fail=1 ;; esac
}
cap=()
if [ -z "${HIL_SANITIZED:-}" ] && command -v prlimit >/dev/null; then cap=(prlimit --as=$((768 << 20)) --); fi

good="$scratch/good.yaml"
printf 'name: bad_input\nduration_s: 0.5\nseed: 3\n' > "$good"

# Sizes, under a memory cap.
big="$scratch/big.yaml"
{ printf 'name: big\nduration_s: 1\nwalls:\n'; yes '  - {name: w, stiffness_N_per_m: 1000}' | head -c $((50 << 20)); } > "$big"
expect 2 "more than the 1 MiB a scenario file may have" "${cap[@]}" "$hil" check "$big"
expect 2 "more than the 1 MiB a scenario file may have" "${cap[@]}" "$hil" run "$big" --out "$scratch/big-run"
[ ! -e "$scratch/big-run" ] || { echo "FAIL: hil run of a refused scenario created its run folder"; fail=1; }
ifaces="$scratch/ifaces.log"
seq 1 100000 | awk '{printf "(1.%06d) if%d 12345678#01\n", $1 % 1000000, $1}' > "$ifaces"
expect 2 "one more than the 64 interfaces a log may name" "${cap[@]}" "$hil" decode "$ifaces"

# Special files.
mkfifo "$scratch/fifo"
expect 2 "not a regular file (a FIFO)" "$hil" check "$scratch/fifo"
expect 2 "not a regular file (a character device)" "$hil" check /dev/zero
expect 2 "not a regular file" "$hil" decode "$scratch/fifo"
printf 'name: fifo_push\nduration_s: 1\npushes:\n  - {profile: csv, csv: fifo, direction: [1, 0, 0]}\n' > "$scratch/fifo_push.yaml"
expect 2 "pushes[0].csv: $scratch/fifo: not a regular file (a FIFO)" "$hil" check "$scratch/fifo_push.yaml"
expect 2 "not a regular file (a FIFO)" "$hil" run "$scratch/fifo_push.yaml" --out "$scratch/fifo-run"
printf 'name: zero_push\nduration_s: 1\npushes:\n  - {profile: csv, csv: /dev/zero, direction: [1, 0, 0]}\n' > "$scratch/zero_push.yaml"
expect 2 "/dev/zero: not a regular file (a character device)" "$hil" check "$scratch/zero_push.yaml"
expect 2 "not a regular file (a FIFO)" "$plant" --world "$scratch/fifo" --bus simbus:x

# hil report reads result.json and sweep_run.json files found below its folders: a FIFO there
# (beside a sweep_run.json, which makes the folder a run) is refused at once, never waited on.
mkdir -p "$scratch/rep/r1"
printf '{"format": "hil-sweep-run 1", "sweep": "s", "fingerprint": "f", "id": "r1", "index": 0, "seed": 1, "parameters": []}\n' > "$scratch/rep/r1/sweep_run.json"
mkfifo "$scratch/rep/r1/result.json"
expect 2 "result.json: not a regular file (a FIFO)" "$hil" report "$scratch/rep" --out "$scratch/rep-out" --no-plots

# hil report --out: a folder holding a runs.csv of someone else's is not written into.
mkdir -p "$scratch/rep2/r" "$scratch/rep2/mine"; echo mine > "$scratch/rep2/mine/runs.csv"
printf '{"format": "hil-sweep-run 1", "sweep": "s", "fingerprint": "f", "id": "r", "index": 0, "seed": 1, "parameters": []}\n' > "$scratch/rep2/r/sweep_run.json"
expect 2 "holds runs.csv but is not a summary folder" "$hil" report "$scratch/rep2/r" --out "$scratch/rep2/mine" --no-plots
[ "$(ls -A "$scratch/rep2/mine")" = runs.csv ] && [ "$(cat "$scratch/rep2/mine/runs.csv")" = mine ] ||
  { echo "FAIL: hil report wrote into a folder holding a runs.csv of someone else's"; fail=1; }

# A bus name hil run could not open is refused before anything is created, flag or file.
expect 2 "--bus: simbus name 'a/b' is invalid" "$hil" run "$good" --bus simbus:a/b --out "$scratch/bus-run"
expect 2 "--bus: bus URI 'tcp:x': unknown scheme" "$hil" run "$good" --bus tcp:x --out "$scratch/bus-run"
[ ! -e "$scratch/bus-run" ] || { echo "FAIL: a refused --bus created its run folder"; fail=1; }

# A bus that is well named but cannot be opened (absent here, in the VM and in CI): exit 2 at
# set-up, and the run folder it created is gone again.
expect 2 "hil run: setup failed: cannot open the buses" "$hil" run "$good" --bus socketcan:hilnosuch0 --out "$scratch/absent-bus"
[ ! -e "$scratch/absent-bus" ] || { echo "FAIL: a run that could not set up left $(ls -A "$scratch/absent-bus" | tr '\n' ' ')"; fail=1; }

# Numbers.
expect 2 "--seed: '-1' is out of range" "$hil" run "$good" --seed -1 --out "$scratch/s1"
expect 2 "--seed: '18446744073709551616' is out of range" "$hil" run "$good" --seed 18446744073709551616 --out "$scratch/s2"
expect 2 "--seed: expected a seed" "$hil" run "$good" --seed 0x10 --out "$scratch/s3"
expect 2 "--seed: '-1' is out of range" "$plant" --world "$good" --world-skip-key name --seed -1
# Every numeric flag is decimal (strtoll/strtold would take 0x10, 010 as octal, 0x1p1, nan) and bad
# flags of any verb are exit 2.
ctrl=$(dirname "$plant")/../controller/hil-controller
expect 2 "--node-id: expected an integer, got '0x10' (decimal numbers only)" "$ctrl" --node-id 0x10 --print-params
expect 2 "--state-rate: expected a number, got 'nan'" "$ctrl" --state-rate nan --print-params
expect 2 "--stall-timeout: expected a number, got '0x1p1'" "$plant" --world "$good" --world-skip-key name --stall-timeout 0x1p1
expect 2 "--bitrate: expected a non-negative integer, got '0x186A0'" "$hil" bus-load --bitrate 0x186A0
expect 2 "LOG is required" "$hil" decode
for d in s1 s2 s3; do [ ! -e "$scratch/$d" ] || { echo "FAIL: a refused --seed created $d"; fail=1; }; done

# CAN FD logs.
printf '(1.000000) vcan0 0C00010A##0112233445566778899AABBCC\n(1.000100) vcan0 0C00010A##1C0\n' > "$scratch/fd.log"
expect 2 "this is a log of a CAN FD bus; decode it with --fd" "$hil" decode "$scratch/fd.log"
expect 0 "vcan0" "$hil" decode --fd "$scratch/fd.log"

# Writes: only into the run folder, only files the run creates.
mkdir -p "$scratch/w/scen" "$scratch/w/run-other"
printf 't_s,f_N\n0,0\n0.1,1\n0.2,0\n' > "$scratch/w/run-other/push.csv"
cp "$scratch/w/run-other/push.csv" "$scratch/w/push.orig"
printf 'name: beside\nduration_s: 0.5\npushes:\n  - {profile: csv, csv: ../run-other/push.csv, direction: [1, 0, 0]}\n' > "$scratch/w/scen/s.yaml"
T "$hil" run "$scratch/w/scen/s.yaml" --out "$scratch/w/run" -q > "$scratch/w/run.out" 2>&1
rc=$?
[ $rc -le 1 ] || { echo "FAIL: the run beside a similar folder exited $rc: $(cat "$scratch/w/run.out")"; fail=1; }
cmp -s "$scratch/w/push.orig" "$scratch/w/run-other/push.csv" || { echo "FAIL: the run wrote the CSV beside its folder"; fail=1; }
cmp -s "$scratch/w/push.orig" "$scratch/w/run/pushes-0.csv" || { echo "FAIL: the run folder has no copy of the CSV it used"; fail=1; }
[ $fail -ne 0 ] || echo "ok: a CSV beside the run folder (run-other/) was read, recorded as pushes-0.csv, not written"
mkdir -p "$scratch/w/mine"; echo "mine" > "$scratch/w/mine/result.json"
expect 2 "holds result.json but is not a run folder" "$hil" run "$good" --out "$scratch/w/mine"
[ "$(ls "$scratch/w/mine")" = result.json ] && [ "$(cat "$scratch/w/mine/result.json")" = mine ] ||
  { echo "FAIL: the run wrote into a folder holding a result.json of someone else's"; fail=1; }

# Physics inside the documented ranges that diverges: hil-plant's exit 4 with the reason, not an abort.
printf 'name: diverge\nduration_s: 2\nvehicle: {mass_kg: 0.001, inertia_diag_kg_m2: [1e-5, 1e-5, 1.5e-5]}\npushes:\n  - {magnitude_N: 10000, direction: [1, 0, 0], point_B_m: [0.3, 0.1, 0]}\n' > "$scratch/diverge.yaml"
expect 1 "hil-plant failed (exit 4)" "$hil" run "$scratch/diverge.yaml" --out "$scratch/diverge"
grep -q "plant state became non-finite at t=.*: the .*state is not finite" "$scratch/diverge/plant.log" ||
  { echo "FAIL: hil-plant's log does not name the reason: $(cat "$scratch/diverge/plant.log")"; fail=1; }
grep -q '"end": "plant failed"' "$scratch/diverge/result.json" || { echo "FAIL: result.json does not say plant failed"; fail=1; }
grep -q '<error message="plant failed' "$scratch/diverge/junit.xml" || { echo "FAIL: junit.xml has no <error> for the crash"; fail=1; }
[ $fail -eq 0 ] && echo "PASS: bad input"
exit $fail
