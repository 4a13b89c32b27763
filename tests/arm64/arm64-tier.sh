#!/usr/bin/env bash
# The arm64 tier: the aarch64 hil-controller under qemu-user against the native hil-plant on simbus.
#
#   arm64-tier.sh scenario ARM64_TREE WRAPPER_DIR HIL BUS_PEER SCENARIO   the scenario passes with the
#                                                                         arm64 controller
#   arm64-tier.sh compare  ARM64_TREE WRAPPER_DIR HIL BUS_PEER SCENARIO   native and arm64 bus logs
#   arm64-tier.sh simbus   ARM64_TREE WRAPPER_DIR HIL BUS_PEER            ring, futex and robust lock
#                                                                         between native and qemu-user
#
# Exit 0 pass, 1 fail, 77 skipped (ctest SKIP_RETURN_CODE) with the reason on stdout; under HIL_CI=1 a
# skip is a failure. The cross tree is built by `./hil build --target arm64` (and `./hil test`), which
# writes the reason it could not into ARM64_TREE/SKIPPED.
set -uo pipefail

what=$1 tree=$2 wrappers=$3 hil=$4 bus_peer=$5
shift 5
ctl_bin="$tree/controller/hil-controller"
peer_bin="$tree/tests/arm64/bus_peer"
ctl_wrap="$wrappers/hil-controller-arm64"
peer_wrap="$wrappers/bus_peer-arm64"

skip() {
  echo "SKIPPED: $*"
  if [ "${HIL_CI:-0}" = 1 ]; then
    echo "HIL_CI=1: a skipped arm64 tier is a failure"
    exit 1
  fi
  exit 77
}

[ -x "$ctl_bin" ] || skip "no aarch64 hil-controller in $tree ($(cat "$tree/SKIPPED" 2>/dev/null || echo 'run ./hil build --target arm64'))"
command -v qemu-aarch64-static >/dev/null || skip "qemu-aarch64-static not found (Debian package qemu-user-static)"
if ! ver=$("$ctl_wrap" --version 2>&1); then
  skip "qemu-user cannot run the aarch64 binary: $ver"
fi

case "$what" in
  scenario)
    scenario=$1
    out="$wrappers/runs/$(basename "$scenario" .yaml)"
    rm -rf "$out"
    "$hil" run "$scenario" --controller-exe "$ctl_wrap" --out "$out" -q
    rc=$?
    [ $rc -eq 0 ] || { echo "FAIL: $scenario with the arm64 controller (exit $rc); see $out"; cat "$out/controller.log" 2>/dev/null | tail -20; exit 1; }
    grep -q '"program": *"hil-controller"' "$out/controller.json" 2>/dev/null ||
      grep -q 'hil-controller' "$out/controller.json" || { echo "FAIL: no controller report in $out"; exit 1; }
    echo "PASS: $scenario with the aarch64 hil-controller under qemu-user ($ver)"
    ;;
  compare)
    # The same scenario and seed with the native and the arm64 controller: the bus logs are compared
    # byte for byte. -ffp-contract=off on both sides; libm (sin, cos, atan2, sqrt, exp) comes from each
    # architecture's glibc. docs/vehicle.md ("Byte identity") says what this found.
    scenario=$1
    base="$wrappers/runs/compare"
    rm -rf "$base"
    "$hil" run "$scenario" --out "$base/native" -q || { echo "FAIL: native run failed"; exit 1; }
    "$hil" run "$scenario" --controller-exe "$ctl_wrap" --out "$base/arm64" -q || { echo "FAIL: arm64 run failed"; exit 1; }
    if cmp -s "$base/native/bus.log" "$base/arm64/bus.log"; then
      echo "PASS: bus logs byte-identical ($(wc -l < "$base/native/bus.log") lines): native x86-64 and aarch64 controllers"
      exit 0
    fi
    "$hil" decode "$base/native/bus.log" > "$base/native.txt" 2>&1
    "$hil" decode "$base/arm64/bus.log" > "$base/arm64.txt" 2>&1
    echo "FAIL: the bus logs differ; first differing decoded lines:"
    diff "$base/native.txt" "$base/arm64.txt" | head -20
    exit 1
    ;;
  simbus)
    [ -x "$peer_bin" ] || skip "no aarch64 bus_peer in $tree (./hil build --target arm64)"
    export HIL_SIMBUS_SCOPE="arm64tier-$$"
    trap 'rm -f /dev/shm/hil-simbus.$(id -u).$HIL_SIMBUS_SCOPE.*' EXIT
    fail=0
    # 1. Frames both ways through the ring, and the futex wake-ups: an aarch64 echo peer under qemu
    #    answers every frame of a native sender; a native receiver (asleep on the futex between
    #    frames) must see all 1000 originals and all 1000 echoes. Each peer says "ready" once its
    #    endpoint is open; nothing sleeps to wait for it.
    exec {efd}< <(exec "$peer_wrap" simbus:ring echo 2>&1)
    echo_pid=$!
    read -r -t 30 l <&$efd; [ "$l" = ready ] || { echo "FAIL: the aarch64 echo peer did not start: $l"; exit 1; }
    exec {rfd}< <(exec timeout 60 "$bus_peer" simbus:ring recv 2000 < /dev/null 2>&1)
    read -r -t 30 l <&$rfd; [ "$l" = ready ] || { echo "FAIL: the native receiver did not start: $l"; exit 1; }
    if ! { echo go | timeout 20 "$bus_peer" simbus:ring send 0x100 1000 > /dev/null; }; then
      echo "FAIL: native sender"
      fail=1
    fi
    cat <&$rfd > "$wrappers/ring-recv.txt"
    originals=$(grep -c '^100#' "$wrappers/ring-recv.txt" || true)
    echoes=$(grep -c '^101#' "$wrappers/ring-recv.txt" || true)
    kill $echo_pid 2> /dev/null
    echo "ring+futex: the native receiver got $originals frames of the native sender and $echoes echoes of the aarch64 peer"
    if [ "$originals" -ne 1000 ] || [ "$echoes" -ne 1000 ]; then
      echo "FAIL: expected 1000 and 1000"; head -3 "$wrappers/ring-recv.txt"
      fail=1
    fi
    # 2. The robust mutex: an aarch64 peer dies (SIGKILL) while it holds the append lock; a native
    #    sender then tries to append. Natively the kernel marks the lock owner-dead (robust futex
    #    list) and the next locker recovers it. qemu-user does not emulate set_robust_list (it returns
    #    ENOSYS: the guest's list lives in guest memory the host kernel cannot walk), so the lock stays
    #    held by a dead thread and the native sender blocks: this test records that, bounded by a timeout.
    (echo go | "$peer_wrap" simbus:robust crash-lock > /dev/null 2>&1) 2> /dev/null || true
    if echo go | timeout 5 "$bus_peer" simbus:robust send 0x200 1 > /dev/null 2>&1; then
      echo "robust lock: recovered after the aarch64 peer died holding it (qemu emulates robust futex lists now: update docs/vehicle.md)"
      robust=recovered
    else
      robust=blocked
      echo "robust lock: NOT recovered after an aarch64 peer under qemu-user died holding it (known: qemu-user has no robust futex lists); the native sender blocked until the 5 s timeout"
    fi
    # The same with a native peer: must be recovered (the simbus contract).
    (echo go | "$bus_peer" simbus:robust2 crash-lock > /dev/null 2>&1) 2> /dev/null || true
    if ! echo go | timeout 5 "$bus_peer" simbus:robust2 send 0x200 1 > /dev/null 2>&1; then
      echo "FAIL: a native peer's dead lock was not recovered"
      fail=1
    fi
    [ $fail -eq 0 ] && echo "PASS: simbus between native and qemu-user processes (robust lock across qemu: $robust)"
    exit $fail
    ;;
  *)
    echo "usage: arm64-tier.sh scenario|compare|simbus ..."
    exit 2
    ;;
esac
