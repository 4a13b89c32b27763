#!/bin/sh
# run_options.sh HIL SCENARIO SCRATCH: the lockstep busy-wait hil run gives both processes (default
# 100 us with 2+ CPUs, else 0; --spin-us N), extra --plant-arg/--controller-arg reach them and win
# over the harness's own, where the two processes run (--pin: auto reserves two CPUs and pins one
# process to each, as each process's own report confirms; off; explicit CPUs), and none of it changes
# the run: the bus logs are byte-identical.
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
run pinned00 --pin 0,0
run unpinned --pin off
for n in default nospin args; do
  echo "$n: plant spin $(spin_of "$scratch/$n/plant.json"), controller spin $(spin_of "$scratch/$n/controller.json")"
done
[ "$(spin_of "$scratch/default/plant.json")" = "$want" ] || fail "default: plant spin is not $want ($cpus CPUs)"
[ "$(spin_of "$scratch/default/controller.json")" = "$want" ] || fail "default: controller spin is not $want"
[ "$(spin_of "$scratch/nospin/plant.json")" = 0 ] || fail "--spin-us 0 did not reach hil-plant"
[ "$(spin_of "$scratch/nospin/controller.json")" = 0 ] || fail "--spin-us 0 did not reach hil-controller"
[ "$(spin_of "$scratch/args/plant.json")" = 9 ] || fail "--plant-arg=--spin-us=9 did not reach hil-plant (or lost)"
[ "$(spin_of "$scratch/args/controller.json")" = 7 ] || fail "--controller-arg=--spin-us=7 did not reach hil-controller"
# Placement: what result.json says against what each process reports it was allowed to run on.
cpus_of() { grep -o '"cpus": *"[^"]*"' "$1" | head -n 1 | sed 's/.*: *"//; s/"$//'; }
placed() { grep -o "\"$2\": *[0-9a-z]*" "$1/result.json" | head -n 1 | sed 's/.*: *//'; }
all=$(cpus_of "$scratch/unpinned/plant.json")
echo "placement: default $(grep -o '"how": *"[^"]*"' "$scratch/default/result.json"); all CPUs $all"
[ "$(cpus_of "$scratch/unpinned/controller.json")" = "$all" ] || fail "--pin off: the controller was pinned"
[ "$(placed "$scratch/unpinned" plant_cpu)" = null ] || fail "--pin off: result.json names a CPU"
[ "$(cpus_of "$scratch/pinned00/plant.json")" = 0 ] || fail "--pin 0,0: hil-plant not on CPU 0 alone"
[ "$(cpus_of "$scratch/pinned00/controller.json")" = 0 ] || fail "--pin 0,0: hil-controller not on CPU 0 alone"
p=$(placed "$scratch/default" plant_cpu) c=$(placed "$scratch/default" controller_cpu)
if [ "$p" = null ]; then
  # Not pinned: only with one CPU, or while other runs (a parallel ctest) hold the free CPUs.
  [ "$cpus" -lt 2 ] || grep -q '"how": *"not pinned: fewer than 2 of CPUs' "$scratch/default/result.json" ||
    fail "default: not pinned on $cpus CPUs without the reason: $(grep '"how"' "$scratch/default/result.json")"
  [ "$(cpus_of "$scratch/default/plant.json")" = "$all" ] || fail "default: not pinned, yet hil-plant was"
else
  [ "$p" != "$c" ] || fail "default: plant and controller pinned to the same CPU $p"
  [ "$(cpus_of "$scratch/default/plant.json")" = "$p" ] ||
    fail "default: hil-plant ran on $(cpus_of "$scratch/default/plant.json"), result.json says $p"
  [ "$(cpus_of "$scratch/default/controller.json")" = "$c" ] ||
    fail "default: hil-controller ran on $(cpus_of "$scratch/default/controller.json"), result.json says $c"
fi
[ "$(placed "$scratch/nospin" plant_cpu)" = null ] || fail "--spin-us 0: pinned without a busy-wait"
cmp -s "$scratch/default/bus.log" "$scratch/pinned00/bus.log" || fail "bus.log differs with --pin 0,0"
cmp -s "$scratch/default/bus.log" "$scratch/unpinned/bus.log" || fail "bus.log differs with --pin off"
cmp -s "$scratch/default/bus.log" "$scratch/nospin/bus.log" || fail "bus.log differs with --spin-us 0"
cmp -s "$scratch/default/bus.log" "$scratch/args/bus.log" || fail "bus.log differs with other spins"
"$hil" run "$file" --out "$scratch/bad" -q --spin-us -5 > "$scratch/bad.out" 2>&1; rc=$?
[ $rc -eq 2 ] || fail "--spin-us -5 exited $rc, want 2"
grep -q -- "--spin-us" "$scratch/bad.out" || fail "the error does not name --spin-us: $(cat "$scratch/bad.out")"
"$hil" run "$file" --out "$scratch/bad2" -q --recorder-poll-us 10 > "$scratch/bad2.out" 2>&1; rc=$?
[ $rc -eq 2 ] || fail "--recorder-poll-us 10 exited $rc, want 2"
grep -q -- "--recorder-poll-us" "$scratch/bad2.out" || fail "the error does not name --recorder-poll-us"
[ ! -e "$scratch/bad2" ] || fail "a refused run left its folder behind"
"$hil" run "$file" --out "$scratch/bad3" -q --pin 1,x > "$scratch/bad3.out" 2>&1; rc=$?
[ $rc -eq 2 ] || fail "--pin 1,x exited $rc, want 2"
grep -q -- "--pin" "$scratch/bad3.out" || fail "the error does not name --pin: $(cat "$scratch/bad3.out")"
[ ! -e "$scratch/bad3" ] || fail "a refused --pin left its folder behind"
echo "ok: spins and placement as asked, bus logs identical"
