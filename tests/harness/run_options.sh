#!/bin/sh
# run_options.sh HIL SCENARIO SCRATCH: the lockstep busy-wait hil run gives both processes (default
# 100 us with 2+ CPUs, else 0; --spin-us N), extra --plant-arg/--controller-arg reach them and win
# over the harness's own, and none of it changes the run: the bus logs are byte-identical.
hil=$1 file=$2 scratch=$3
rm -rf "$scratch"; mkdir -p "$scratch"
fail() { echo "FAIL: $*"; exit 1; }
spin_of() { grep -o '"spin_us": *[0-9-]*' "$1" | head -n 1 | sed 's/.*: *//'; }
run() {  # run NAME ARGS...
  name=$1; shift
  "$hil" run "$file" --out "$scratch/$name" -q "$@" > "$scratch/$name.out" 2>&1 ||
    { cat "$scratch/$name.out"; fail "hil run $* exited $?"; }
}
cpus=$(nproc)
want=0; [ "$cpus" -ge 2 ] && want=100
run default
run nospin --spin-us 0
run args --spin-us 50 --plant-arg=--spin-us=9 --controller-arg=--spin-us=7
for n in default nospin args; do
  echo "$n: plant spin $(spin_of "$scratch/$n/plant.json"), controller spin $(spin_of "$scratch/$n/controller.json")"
done
[ "$(spin_of "$scratch/default/plant.json")" = "$want" ] || fail "default: plant spin is not $want ($cpus CPUs)"
[ "$(spin_of "$scratch/default/controller.json")" = "$want" ] || fail "default: controller spin is not $want"
[ "$(spin_of "$scratch/nospin/plant.json")" = 0 ] || fail "--spin-us 0 did not reach hil-plant"
[ "$(spin_of "$scratch/nospin/controller.json")" = 0 ] || fail "--spin-us 0 did not reach hil-controller"
[ "$(spin_of "$scratch/args/plant.json")" = 9 ] || fail "--plant-arg=--spin-us=9 did not reach hil-plant (or lost)"
[ "$(spin_of "$scratch/args/controller.json")" = 7 ] || fail "--controller-arg=--spin-us=7 did not reach hil-controller"
cmp -s "$scratch/default/bus.log" "$scratch/nospin/bus.log" || fail "bus.log differs with --spin-us 0"
cmp -s "$scratch/default/bus.log" "$scratch/args/bus.log" || fail "bus.log differs with other spins"
"$hil" run "$file" --out "$scratch/bad" -q --spin-us -5 > "$scratch/bad.out" 2>&1; rc=$?
[ $rc -eq 2 ] || fail "--spin-us -5 exited $rc, want 2"
grep -q -- "--spin-us" "$scratch/bad.out" || fail "the error does not name --spin-us: $(cat "$scratch/bad.out")"
"$hil" run "$file" --out "$scratch/bad2" -q --recorder-poll-us 10 > "$scratch/bad2.out" 2>&1; rc=$?
[ $rc -eq 2 ] || fail "--recorder-poll-us 10 exited $rc, want 2"
grep -q -- "--recorder-poll-us" "$scratch/bad2.out" || fail "the error does not name --recorder-poll-us"
[ ! -e "$scratch/bad2" ] || fail "a refused run left its folder behind"
echo "ok: spins as asked, bus logs identical"
