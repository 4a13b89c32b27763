// The bare bus round trip between two processes, for comparison with the stack's figures in the
// same session: this process sends a frame, a forked peer process receives it and sends it back,
// this process receives the echo. The same endpoint options on both sides (spin bound included), so
// it is the floor under the plant's sample-to-command latency in real time (one handoff each way).
#pragma once

#include <cstdint>
#include <string>

namespace hil::harness::bench {

struct RoundTripStats {
  uint64_t count = 0;
  double p50_us = 0, p99_us = 0, max_us = 0, mean_us = 0;
  std::string error;  ///< non-empty when the measurement failed
};

/// `uri`: a bus both processes can open (a simbus in the caller's HIL_SIMBUS_SCOPE, or vcan0).
/// Must be called while this process has no other threads (it forks).
RoundTripStats bus_round_trip(const std::string& uri, uint64_t count, int spin_us);

}  // namespace hil::harness::bench
