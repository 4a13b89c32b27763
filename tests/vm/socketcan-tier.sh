#!/usr/bin/env bash
# The SocketCAN test tier: runs the SocketCAN test binaries given as arguments where vcan0/vcan1
# exist: on the host when it has them (or `modprobe vcan` works, as root), otherwise inside a qemu VM
# (run-in-vm.sh). Every case must really run: HIL_REQUIRE_VCAN=1 turns a missing vcan into a failure.
#
#   tests/vm/socketcan-tier.sh TEST_BINARY...
#   tests/vm/socketcan-tier.sh --command -- COMMAND [ARGS...]   (any command; it passes when it exits 0)
#
# HIL_VM_SMP sets the VM's CPU count (default 2). vcan on several CPUs may deliver frames sent at
# nearly the same time by two processes in different orders to different sockets; a test that checks
# the interleaving of two senders as a third socket sees it needs HIL_VM_SMP=1.
#
# Exit status: 0 all passed; 1 a case failed; 77 (ctest SKIP_RETURN_CODE) the VM could not start —
# except with HIL_CI=1 (CI), where that is a failure too.
set -uo pipefail
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
[ $# -ge 1 ] || { echo "usage: socketcan-tier.sh TEST_BINARY... | --command -- COMMAND [ARGS...]" >&2; exit 2; }
COMMAND_MODE=0
if [ "$1" = --command ]; then
  COMMAND_MODE=1
  shift
  [ "${1:-}" = -- ] && shift
  [ $# -ge 1 ] || { echo "socketcan-tier: --command needs a command" >&2; exit 2; }
fi

host_has_vcan() {
  ip link show vcan0 >/dev/null 2>&1 && ip link show vcan1 >/dev/null 2>&1 && return 0
  [ "$(id -u)" -eq 0 ] && command -v modprobe >/dev/null || return 1
  modprobe vcan 2>/dev/null || return 1
  local i
  for i in vcan0 vcan1; do
    ip link show "$i" >/dev/null 2>&1 || ip link add dev "$i" type vcan || return 1
    ip link set "$i" mtu 72 && ip link set up "$i" || return 1
  done
  echo "socketcan-tier: created vcan0/vcan1 on this host (modprobe vcan)" >&2
}

# check_output FILE: the gtest output must show passed cases and no skipped one.
check_output() {
  [ "$COMMAND_MODE" = 1 ] && return 0
  if grep -q '^\[  SKIPPED \]' "$1"; then
    echo "socketcan-tier: FAILED: cases were skipped where vcan exists" >&2
    return 1
  fi
  grep -q '^\[  PASSED  \] [1-9]' "$1" || { echo "socketcan-tier: FAILED: no case passed" >&2; return 1; }
}

out=$(mktemp)
trap 'rm -f "$out"' EXIT
rc=0
if host_has_vcan; then
  echo "socketcan-tier: vcan0/vcan1 on the host: running the SocketCAN cases directly" >&2
  if [ "$COMMAND_MODE" = 1 ]; then
    HIL_REQUIRE_VCAN=1 "$@"
    exit $?
  fi
  for bin in "$@"; do
    HIL_REQUIRE_VCAN=1 "$bin" >"$out" 2>&1
    r=$?
    cat "$out"
    [ $r -eq 0 ] && check_output "$out" || rc=1
  done
  exit $rc
fi

echo "socketcan-tier: no vcan on this host (kernel $(uname -r)): running the SocketCAN cases in a qemu VM" >&2
# vm_run TIMEOUT_S ARGS...: one VM boot running ARGS; sets r, prints the output; exits 77/1 if the
# VM is unavailable.
vm_run() {
  local timeout=$1
  shift
  "$HERE/run-in-vm.sh" --timeout "$timeout" --smp "${HIL_VM_SMP:-2}" --env HIL_REQUIRE_VCAN=1 -- "$@" >"$out" 2>&1
  r=$?
  cat "$out"
  if [ $r -eq 125 ]; then
    reason=$(grep 'VM unavailable:' "$out" | tail -1)
    if [ "${HIL_CI:-}" = 1 ]; then
      echo "socketcan-tier: FAILED: the SocketCAN tier could not run in CI: $reason" >&2
      exit 1
    fi
    echo "socketcan-tier: SKIPPED: $reason" >&2
    exit 77
  fi
}
if [ "$COMMAND_MODE" = 1 ]; then
  vm_run 900 "$@"
  exit $r
fi
for bin in "$@"; do
  vm_run 600 "$bin"
  [ $r -eq 0 ] && check_output "$out" || rc=1
done
exit $rc
