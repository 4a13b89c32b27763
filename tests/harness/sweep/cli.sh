#!/bin/sh
# cli.sh HIL HERE OUT: hil sweep and hil report from the command line, without running a scenario:
# dry runs, --shard K/N and --shard auto, and bad input (exit 2, nothing written).
hil=$1 here=$(cd "$2" && pwd) out=$3
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$out"; mkdir -p "$out"
fig3=$here/../../../scenarios/fig3_stiffness_ratio.yaml

"$hil" sweep --help > /dev/null || fail "hil sweep --help"
"$hil" report --help > /dev/null || fail "hil report --help"
"$hil" sweep "$fig3" --dry-run > "$out/dry.txt" || fail "dry run of fig3"
[ "$(tail -n +2 "$out/dry.txt" | cut -d' ' -f1 | tr '\n' ' ')" = "0000-kpv7.2-seed8 0001-kpv14.4-seed8 0002-kpv28.8-seed8 " ] ||
  fail "fig3's runs: $(cat "$out/dry.txt")"

ids() { tail -n +2 | cut -d' ' -f1 | tr '\n' ' '; }
[ "$("$hil" sweep "$fig3" --dry-run --shard 1/2 | ids)" = "0001-kpv14.4-seed8 " ] || fail "--shard 1/2"
[ "$("$hil" sweep "$fig3" --dry-run --shard 5/8 | ids)" = "" ] || fail "--shard 5/8 (more shards than runs) is empty"
[ "$(SLURM_ARRAY_TASK_ID=4 SLURM_ARRAY_TASK_MIN=3 SLURM_ARRAY_TASK_MAX=5 SLURM_ARRAY_TASK_COUNT=3 \
     "$hil" sweep "$fig3" --dry-run --shard auto | ids)" = "0001-kpv14.4-seed8 " ] || fail "--shard auto (Slurm)"
[ "$(CI_NODE_INDEX=3 CI_NODE_TOTAL=3 "$hil" sweep "$fig3" --dry-run --shard auto | ids)" = "0002-kpv28.8-seed8 " ] ||
  fail "--shard auto (GitLab, 1-based)"
[ "$(JOB_COMPLETION_INDEX=0 HIL_SHARD_COUNT=3 "$hil" sweep "$fig3" --dry-run --shard auto | ids)" = "0000-kpv7.2-seed8 " ] ||
  fail "--shard auto (Kubernetes)"

# Bad input: exit 2, a message naming the problem, and no output folder.
expect2() {  # expect2 WHAT PATTERN ARGS...
  what=$1 pattern=$2; shift 2
  "$hil" "$@" > "$out/msg.txt" 2>&1; rc=$?
  [ $rc -eq 2 ] || fail "$what: exit $rc, not 2"
  grep -q -- "$pattern" "$out/msg.txt" || fail "$what: message lacks '$pattern': $(cat "$out/msg.txt")"
  [ ! -e "$out/never" ] || fail "$what: wrote $out/never"
}
expect2 "shard K >= N" "the shard index must be in \[0, 2\]" sweep "$fig3" --shard 3/3 --out "$out/never"
expect2 "shard N = 0" "shard count" sweep "$fig3" --shard 0/0 --out "$out/never"
expect2 "shard text" "expected K/N" sweep "$fig3" --shard x --out "$out/never"
expect2 "shard auto without a batch system" "no shard in the environment" sweep "$fig3" --shard auto --out "$out/never"
expect2 "jobs 0" "jobs" sweep "$fig3" --jobs 0 --out "$out/never"
expect2 "missing file" "cannot open the sweep file" sweep "$out/none.yaml" --out "$out/never"
cat > "$out/bad_value.yaml" <<EOS
sweep:
  base: $here/../../../scenarios/fig8_wall_contact.yaml
  parameters:
    - key: controller.vm.x.stiffness
      values: [7.2, -3]
EOS
expect2 "a value the scenario refuses" "bad_value.yaml:5:21: sweep.parameters\[0\].values\[1\]: controller.vm.x.stiffness = -3 makes run 0001-stiffness-3-seed8 invalid: .*fig8_wall_contact.yaml:[0-9]*:[0-9]*: controller.vm.x.stiffness: must be" \
  sweep "$out/bad_value.yaml" --out "$out/never"
printf 'sweep:\n  base: %s\n  seeds: [1]\n  seed: [2]\n' "$here/../../../scenarios/hover.yaml" > "$out/bad_key.yaml"
expect2 "an unknown key" "bad_key.yaml:4:3: sweep.seed: unknown key" sweep "$out/bad_key.yaml" --out "$out/never"
printf 'name: x\n' > "$out/scenario.yaml"
expect2 "a scenario, not a sweep" "top-level key sweep:" sweep "$out/scenario.yaml" --out "$out/never"

printf 'sweep:\n  base: %s\n  seeds: [1, 2]\n  set:\n    buses: {vehicle: vcan0, instrument: vehicle}\n' \
  "$here/../../../scenarios/hover.yaml" > "$out/shared_bus.yaml"
expect2 "parallel runs on a shared bus" "uses the bus vcan0, which parallel runs would share: use --jobs 1" \
  sweep "$out/shared_bus.yaml" --jobs 2 --out "$out/never"
# A named simbus is private to each run: --jobs 2 passes the bus check (and stops at the busy folder).
mkdir -p "$out/busy0"; touch "$out/busy0/file"
printf 'sweep:\n  base: %s\n  seeds: [1, 2]\n  set:\n    buses: {vehicle: "simbus:v", instrument: vehicle}\n' \
  "$here/../../../scenarios/hover.yaml" > "$out/named_simbus.yaml"
expect2 "parallel runs on named simbus buses" "not a sweep's folder" sweep "$out/named_simbus.yaml" --jobs 2 --out "$out/busy0"

# The output folder: another sweep's, or anything else non-empty, is refused before anything runs.
mkdir -p "$out/other"
printf '{"format": "hil-sweep 1", "sweep": "x", "fingerprint": "0123456789abcdef", "parameters": [], "checks": [], "plot": {"axis": "x", "force": "f"}, "run_ids": []}\n' > "$out/other/sweep.json"
expect2 "another sweep's folder" "holds another sweep" sweep "$fig3" --out "$out/other"
mkdir -p "$out/busy"; touch "$out/busy/file"
expect2 "a non-empty folder" "not a sweep's folder" sweep "$fig3" --out "$out/busy"
[ ! -e "$out/other/0000-kpv7.2-seed8" ] || fail "a refused sweep created a run folder"

expect2 "report: no folder" "no such folder" report "$out/none" --out "$out/never"
expect2 "report: no run" "no run found" report "$out/busy" --out "$out/never"
echo "ok"
