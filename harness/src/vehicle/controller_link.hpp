// A DroneCAN client of a running hil-controller: `hil params` (people at the bench) and `hil run
// --controller external` (discovery, identity, parameters, sessions, and watching it during a run)
// talk to the controller through it.
//
// One bus endpoint with a node ID of its own (default 127; `hil params` uses 126, both in the range
// the standard keeps for tools), receiving only the responses addressed to it and the server's
// NodeStatus. Every call sends one request and waits for the response with the same service,
// server and transfer ID, up to `timeout_us` of wall-clock time, `attempts` times (each attempt a
// new transfer ID); nothing else blocks. Every NodeStatus of the server seen meanwhile (or by
// poll()), and the status in its GetNodeInfo answers, update its liveness: the newest uptime, when it was
// heard, and whether the uptime ever went back (the server restarted).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hil/bus/transport.hpp"
#include "hil/dronecan/node.hpp"

namespace hil::harness {

struct LinkOptions {
  std::string bus;
  uint8_t server = 10;   ///< the controller's node ID
  uint8_t client = 127;  ///< this tool's node ID
  bool fd = false;
  int64_t timeout_us = 500'000;  ///< per attempt
  int attempts = 3;
};

/// What the NodeStatus of the server said, as last seen.
struct ServerLiveness {
  bool seen = false;
  dronecan::NodeStatus last{};
  int64_t last_wall_us = 0;    ///< CLOCK_MONOTONIC when it was heard
  bool went_back = false;      ///< an uptime below an earlier one was seen (a restart)
  uint32_t uptime_before = 0;  ///< the uptime before it went back
  uint32_t uptime_after = 0;   ///< the uptime it went back to
};

class ControllerLink {
 public:
  /// Opens the bus. Throws std::runtime_error (naming the bus) if it cannot be opened.
  explicit ControllerLink(const LinkOptions& options);

  /// Waits up to timeout_us for a NodeStatus of the server.
  bool wait_for_server(int64_t timeout_us);
  [[nodiscard]] std::optional<dronecan::GetNodeInfoResponse> node_info();
  [[nodiscard]] std::optional<dronecan::GetSetResponse> get(std::string_view name);
  [[nodiscard]] std::optional<dronecan::GetSetResponse> get_index(uint16_t index);
  [[nodiscard]] std::optional<dronecan::GetSetResponse> set(std::string_view name,
                                                            const dronecan::ParamValue& v);
  [[nodiscard]] std::optional<dronecan::ExecuteOpcodeResponse> execute(uint8_t opcode);
  [[nodiscard]] std::optional<dronecan::RestartNodeResponse> restart(uint64_t magic_number);
  [[nodiscard]] std::optional<dronecan::SessionResponse> session(uint8_t opcode);

  /// Reads what has arrived, without waiting (liveness during a run).
  void poll();
  /// Waits up to timeout_us for the first hil.sensors.ImuSample on the bus after this call (the
  /// plant's clock has started); its wall-clock time, or nullopt.
  std::optional<int64_t> wait_for_imu_sample(int64_t timeout_us);
  [[nodiscard]] const ServerLiveness& liveness() const { return live_; }
  void clear_went_back() { live_.went_back = false; }
  /// Wall-clock round trip of every answered call [µs], in call order.
  [[nodiscard]] const std::vector<double>& round_trips_us() const { return rtt_us_; }
  [[nodiscard]] bus::Transport& transport() { return *bus_; }
  [[nodiscard]] const LinkOptions& options() const { return o_; }

 private:
  template <class Rs, class Rq>
  std::optional<Rs> call(uint16_t dtid, const Rq& rq);
  /// One frame in: liveness, and the response if it completes the awaited one.
  const dronecan::Receiver::Event* take(const bus::CanFrame& f);
  void note_status(const dronecan::NodeStatus& ns);

  LinkOptions o_;
  dronecan::DataTypeIds ids_{};
  std::unique_ptr<bus::Transport> bus_;
  dronecan::Receiver rx_;
  dronecan::ServiceClient client_;
  ServerLiveness live_;
  std::vector<double> rtt_us_;
};

}  // namespace hil::harness
