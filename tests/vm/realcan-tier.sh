#!/usr/bin/env bash
# The real-CAN tier: the whole stack over real CAN controller drivers, in a qemu VM with emulated
# Kvaser PCI cards (one SJA1000 each; run-in-vm.sh --realcan): can0 and can1 on one emulated bus
# (the vehicle bus), can2 and can3 on another (the instrument bus), classic CAN at 1 Mbit/s,
# restart-ms 100, the drivers' default txqueuelen (10).
#
#   tests/vm/realcan-tier.sh [--scenarios-only] [--board CONTROLLER FAKE_CONTROLLER] HIL TEST_BUS_SOCKETCAN [SCENARIO...]
#
# One boot with 1 vCPU (--smp 1: the setting that loses no frame; see docs/can-bus.md) runs:
#   1. the SocketCAN transport suite (test_bus_socketcan) on the two buses of two controllers each
#      (HIL_SOCKETCAN_BUSES=can0+can1,can2+can3); no case may be skipped;
#   2. hil preflight on can0 (no node is there: it must fail on the nodes, show the driver's state
#      and bit rate, and refuse a configured bit rate the controller does not run at);
#   3. each SCENARIO (default: fig8 and fig9) with hil-plant on can0 (vehicle) and can2 (instrument),
#      hil-controller on can1, the recorder on its own sockets on can0 and can2; every expectation
#      must pass, and result.json's accounting must show every frame sent by each process in bus.log,
#      none lost at a receiver, no lockstep resend;
#   4. with --board: the board in the loop on the real drivers (tests/board/board-tier.sh --parts 1,4):
#      hil-controller started first, alone, as a standalone service on can1, then
#      tests/board/takeoff.yaml against it with hil-plant on can0/can2 (the same verdicts and plant
#      ground truth as with a spawned controller), and the refusals before the clock starts (another
#      software version, another parameter table, a refused parameter, no answer, no controller).
# A second, short boot runs the transmit-queue case alone (HIL_EXPECT_TX_QUEUE_FULL=1) with the
# interrupt handlers in threads (kernel parameter threadirqs: SCHED_FIFO 50) and the test at SCHED_FIFO
# 60 (chrt): the driver cannot complete a frame while the sender runs, so the queue of 10 frames fills
# on every run (the emulated bus has no bit timing: without this it drains as fast as it is filled),
# and the wait that saves the frames is exercised.
#
# HIL_REALCAN_SMP sets the vCPUs of the first boot (default 1; 2 loses frames: docs/can-bus.md).
# --scenarios-only runs 3. alone, in one boot. HIL_REALCAN_COMPARE=1 also runs each scenario on
# vcan0/vcan1 in the same VM, for the real-time factor of real drivers against vcan (printed, not
# judged).
#
# Exit status: 0 all passed; 1 a check failed; 77 the VM could not start (ctest skip), except with
# HIL_CI=1 (CI), where that is a failure too.
set -uo pipefail
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
ONLY=0
if [ "${1:-}" = --scenarios-only ]; then
  ONLY=1
  shift
fi
BOARD=()
if [ "${1:-}" = --board ]; then
  BOARD=(--env "HIL_BOARD_CONTROLLER=${2:?--board needs CONTROLLER FAKE_CONTROLLER}"
         --env "HIL_BOARD_FAKE=${3:?--board needs CONTROLLER FAKE_CONTROLLER}")
  shift 3
fi
[ $# -ge 2 ] || { echo "usage: realcan-tier.sh [--scenarios-only] [--board CONTROLLER FAKE_CONTROLLER] HIL TEST_BUS_SOCKETCAN [SCENARIO...]" >&2; exit 2; }
HIL=$1
SUITE=$2
shift 2
SCENARIOS=("$@")
[ ${#SCENARIOS[@]} -gt 0 ] || SCENARIOS=("$ROOT/scenarios/fig8_wall_contact.yaml" "$ROOT/scenarios/fig9_human_push.yaml")

out=$(mktemp)
trap 'rm -f "$out"' EXIT
# vm SMP TIMEOUT [KERNEL_ARG] -- ARGS...: one boot; sets r; exits 77/1 when the VM is unavailable.
vm() {
  local smp=$1 timeout=$2 karg=()
  shift 2
  [ "$1" != -- ] && { karg=(--kernel-arg "$1"); shift; }
  shift
  "$HERE/run-in-vm.sh" --realcan --smp "$smp" --timeout "$timeout" "${karg[@]}" --env HIL_REQUIRE_VCAN=1 \
    --env HIL_REALCAN_SCENARIOS_ONLY=$ONLY ${HIL_REALCAN_COMPARE:+--env HIL_REALCAN_COMPARE=$HIL_REALCAN_COMPARE} "${BOARD[@]}" \
    -- "$@" >"$out" 2>&1
  r=$?
  cat "$out"
  if [ $r -eq 125 ]; then
    local reason
    reason=$(grep 'VM unavailable:' "$out" | tail -1)
    if [ "${HIL_CI:-}" = 1 ]; then
      echo "realcan-tier: FAILED: the real-CAN tier could not run in CI: $reason" >&2
      exit 1
    fi
    echo "realcan-tier: SKIPPED: $reason" >&2
    exit 77
  fi
}

t0=$(date +%s.%N)
vm "${HIL_REALCAN_SMP:-1}" 1500 -- "$HERE/realcan-in-vm.sh" "$HIL" "$SUITE" "${SCENARIOS[@]}"
rc=$r
t1=$(date +%s.%N)
[ $ONLY = 1 ] && { [ $rc -eq 0 ] && echo "realcan-tier: PASSED" >&2; exit $rc; }
vm 1 300 threadirqs -- chrt -f 60 env HIL_EXPECT_TX_QUEUE_FULL=1 HIL_SOCKETCAN_BUSES=can0+can1,can2+can3 "$SUITE" \
  --gtest_filter='*FullTransmitQueueIsWaitedOutNotLost*'
if [ $r -ne 0 ] || ! grep -q '^\[  PASSED  \] 1 test' "$out"; then
  echo "realcan-tier: FAILED: the transmit-queue case (threadirqs, SCHED_FIFO 60)" >&2
  rc=1
fi
t2=$(date +%s.%N)
awk -v a="$t0" -v b="$t1" -v c="$t2" \
  'BEGIN { printf "realcan-tier: first boot %.1f s, transmit-queue boot %.1f s, total %.1f s\n", b - a, c - b, c - a }' >&2
[ $rc -eq 0 ] && echo "realcan-tier: PASSED" >&2
exit $rc
