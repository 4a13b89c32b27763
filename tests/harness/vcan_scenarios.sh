#!/bin/sh
# vcan_scenarios.sh HIL SCENARIO...: runs each scenario with `hil run --bus vcan0,vcan1` (SocketCAN)
# and fails if any does not pass. Meant to run where vcan exists: inside the VM tier
# (tests/vm/socketcan-tier.sh --command) or on a host with vcan. Run folders go to /tmp.
hil=$1
shift
rc=0
for f in "$@"; do
  n=$(basename "$f" .yaml)
  "$hil" run "$f" --bus vcan0,vcan1 --out "/tmp/vcan-$n" || rc=1
done
exit $rc
