#!/usr/bin/env bash
# simbus_leftovers.sh HIL SCENARIO SCRATCH: no simbus segment outlives the processes that use it.
#  - `hil run --gcs-script` (four processes: hil, hil-plant, hil-controller, hil gcs), SIGKILL of each
#    one in turn once the run is under way: when every process of the run has ended, no segment of
#    the run's scope (hil-simbus.<uid>.run-<hil pid>-*) is left in /dev/shm;
#  - `hil run --bus simbus:A,simbus:B` (named buses), ended normally: none left;
#  - `hil gcs` alone on a simbus bus, ended normally: none left; killed with SIGKILL: its segment is
#    reclaimed by the next process that creates a bus (its only user is dead).
# The run is in real time so that it is still going when the signal comes; the script waits for
# the run's own progress (its three children up, frames recorded), never for a fixed time.
set -uo pipefail
hil=$1 file=$2 scratch=$3
uid=$(id -u)
rm -rf "$scratch"; mkdir -p "$scratch"
fail=0
leftovers() { ls /dev/shm/ 2>/dev/null | grep -F "hil-simbus.$uid.$1" || true; }
# wait_until TRIES CMD...: CMD every 50 ms until it succeeds (false after TRIES).
wait_until() { local n=$1; shift; while ! "$@"; do n=$((n - 1)); [ $n -gt 0 ] || return 1; sleep 0.05; done; }
children_up() {
  pgrep -P "$1" -x hil-plant >/dev/null && pgrep -P "$1" -x hil-controller >/dev/null &&
    [ "$(stat -c %s "$2/bus-vehicle.rec" 2>/dev/null || echo 0)" -gt 4096 ]
}
none_running() { ! pgrep -f -- "$1/" >/dev/null; }

for victim in hil hil-plant hil-controller gcs; do
  out="$scratch/$victim"
  "$hil" run "$file" --realtime --gcs-script --out "$out" > "$out.log" 2>&1 &
  pid=$!
  if ! wait_until 600 children_up "$pid" "$out"; then
    echo "FAIL ($victim): the run did not get under way:"; cat "$out.log"; kill -TERM "$pid"; wait "$pid"; fail=1; continue
  fi
  case $victim in
    hil) target=$pid ;;
    gcs) target=$(pgrep -P "$pid" -f -- "gcs --bus" | head -1) ;;
    *) target=$(pgrep -P "$pid" -x "$victim" | head -1) ;;
  esac
  [ -n "$target" ] || { echo "FAIL ($victim): no such process in the run"; kill -TERM "$pid"; wait "$pid"; fail=1; continue; }
  kill -KILL "$target"
  if [ "$victim" = hil ]; then
    wait "$pid" 2>/dev/null
    wait_until 400 none_running "$out" || { echo "FAIL (hil): its children outlived it"; fail=1; }
  else
    wait "$pid"; echo "  SIGKILL of $victim: hil run exited $?"
  fi
  left=$(leftovers "run-$pid-")
  if [ -n "$left" ]; then echo "FAIL: SIGKILL of $victim left $left"; fail=1; else echo "ok: SIGKILL of $victim left no segment"; fi
done

# Named buses, a normal end.
out="$scratch/named"
"$hil" run "$file" --bus simbus:A,simbus:B --out "$out" -q > "$out.log" 2>&1 &
pid=$!
wait "$pid"; rc=$?
[ $rc -eq 0 ] || { echo "FAIL: hil run --bus simbus:A,simbus:B exited $rc"; cat "$out.log"; fail=1; }
left=$(leftovers "run-$pid-")
if [ -n "$left" ]; then echo "FAIL: --bus simbus:A,simbus:B left $left"; fail=1; else echo "ok: --bus simbus:A,simbus:B left no segment"; fi

# hil gcs alone: a normal end, then a SIGKILL.
export HIL_SIMBUS_SCOPE="leftovers-$$"
"$hil" gcs --bus simbus:gs --duration 0.2 hold > "$scratch/gcs.log" 2>&1
rc=$?
[ $rc -eq 0 ] || { echo "FAIL: hil gcs exited $rc"; cat "$scratch/gcs.log"; fail=1; }
left=$(leftovers "$HIL_SIMBUS_SCOPE.")
if [ -n "$left" ]; then echo "FAIL: hil gcs left $left"; fail=1; else echo "ok: hil gcs left no segment"; fi
"$hil" gcs --bus simbus:gs hold > "$scratch/gcs-killed.log" 2>&1 &
gpid=$!
wait_until 400 test -e "/dev/shm/hil-simbus.$uid.$HIL_SIMBUS_SCOPE.gs" || { echo "FAIL: hil gcs did not open its bus"; fail=1; }
kill -KILL "$gpid"; wait "$gpid" 2>/dev/null
[ -n "$(leftovers "$HIL_SIMBUS_SCOPE.gs")" ] || { echo "FAIL: the segment of a SIGKILLed hil gcs vanished by itself?"; fail=1; }
HIL_SIMBUS_SCOPE="leftovers-next-$$" "$hil" gcs --bus simbus:other --duration 0.1 hold > "$scratch/gcs-next.log" 2>&1
left="$(leftovers "$HIL_SIMBUS_SCOPE.")$(leftovers "leftovers-next-$$.")"
if [ -n "$left" ]; then echo "FAIL: the segment of a SIGKILLed hil gcs was not reclaimed: $left"; fail=1; else echo "ok: the segment of a SIGKILLed hil gcs was reclaimed by the next bus"; fi
unset HIL_SIMBUS_SCOPE
[ $fail -eq 0 ] && echo "PASS: no simbus segment outlived its processes"
exit $fail
