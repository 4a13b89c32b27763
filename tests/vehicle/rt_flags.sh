#!/usr/bin/env bash
# rt_flags.sh CONTROLLER PARAMS: hil-controller's real-time flags fail or warn clearly.
#  - --rt-priority without CAP_SYS_NICE and with RLIMIT_RTPRIO 0 (setpriv drops the capability,
#    prlimit the limit): exit 2, the message names CAP_SYS_NICE and RLIMIT_RTPRIO;
#  - --cpu beyond the machine's CPUs: exit 2 naming the CPUs;
#  - --lock-memory with RLIMIT_MEMLOCK 0 and without CAP_IPC_LOCK: a warning naming RLIMIT_MEMLOCK,
#    and the controller runs on (stopped by SIGTERM after its start-up, exit 0).
set -uo pipefail
ctl=$1 params=$2
export HIL_SIMBUS_SCOPE="rtflags-$$"
trap 'rm -f /dev/shm/hil-simbus.$(id -u).$HIL_SIMBUS_SCOPE.*' EXIT
fail=0
if ! command -v setpriv >/dev/null || ! command -v prlimit >/dev/null; then
  # Under HIL_CI=1 a test that cannot run is a failure (CI installs util-linux); elsewhere a skip.
  if [ "${HIL_CI:-0}" = 1 ]; then echo "FAIL: needs setpriv and prlimit (util-linux); HIL_CI=1: a skip is a failure"; exit 1; fi
  echo "SKIPPED: needs setpriv and prlimit (util-linux)"; exit 77
fi
out=$(prlimit --rtprio=0 setpriv --inh-caps=-sys_nice --bounding-set=-sys_nice \
  "$ctl" --bus simbus:rt --node-id 10 --params "$params" --rt-priority 50 2>&1)
rc=$?
echo "$out" | tail -1
[ $rc -eq 2 ] || { echo "FAIL: --rt-priority without CAP_SYS_NICE: exit $rc, expected 2"; fail=1; }
echo "$out" | grep -q 'CAP_SYS_NICE' && echo "$out" | grep -q 'RLIMIT_RTPRIO' || { echo "FAIL: message does not name CAP_SYS_NICE/RLIMIT_RTPRIO"; fail=1; }
out=$("$ctl" --bus simbus:rt --node-id 10 --params "$params" --cpu 4096 2>&1)
rc=$?
echo "$out" | tail -1
[ $rc -eq 2 ] && echo "$out" | grep -q 'this machine has CPUs' || { echo "FAIL: --cpu 4096: exit $rc"; fail=1; }
if [ -n "${HIL_SANITIZED:-}" ]; then
  # AddressSanitizer intercepts mlockall and makes it a no-op that succeeds (its shadow memory
  # cannot be locked), so the RLIMIT_MEMLOCK case cannot be observed in a sanitized build.
  echo "--lock-memory case not checked: sanitized build (mlockall is a no-op under ASan)"
else
  # The controller logs "node 10 on ..." once it runs; read its log line by line until then.
  exec {cfd}< <(exec prlimit --memlock=0 setpriv --inh-caps=-ipc_lock --bounding-set=-ipc_lock \
    "$ctl" --bus simbus:rt --node-id 10 --params "$params" --lock-memory 2>&1)
  pid=$!
  log=
  while read -r -t 20 l <&$cfd; do
    log+="$l"$'\n'
    case $l in *"node 10 on"*) break ;; esac
  done
  kill -TERM $pid
  cat <&$cfd > /dev/null
  wait $pid
  rc=$?
  echo "$log" | grep 'memory' | head -1
  echo "$log" | grep -q 'memory NOT locked.*RLIMIT_MEMLOCK' || { echo "FAIL: no memory-lock warning naming RLIMIT_MEMLOCK"; fail=1; }
  echo "$log" | grep -q 'node 10 on' || { echo "FAIL: the controller did not run on after the warning"; fail=1; }
  [ $rc -eq 0 ] || { echo "FAIL: SIGTERM exit $rc, expected 0"; fail=1; }
fi
[ $fail -eq 0 ] && echo "PASS: real-time flags"
exit $fail
