// fake_controller BUS NODE_ID KIND: a DroneCAN node that claims to be hil-controller but is wrong in
// one way, for the board tier's refusal cases (hil run --controller external must name each one and
// start nothing):
//   version   GetNodeInfo says org.hil.controller 0.99 (another software version)
//   table     the right version, but hil.control.Session gives another parameter table fingerprint
//   refuse    everything right, but every GetSet set is answered with the value left as it was
//   silent    NodeStatus only: no request is answered
// It publishes NodeStatus at 1 Hz (wall clock), prints "ready" once its endpoint is open, and runs
// until SIGINT/SIGTERM.
#include <signal.h>
#include <time.h>

#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>
#include <variant>

#include "hil/bus/transport.hpp"
#include "hil/control/params.hpp"
#include "hil/controller_node/services.hpp"
#include "hil/dronecan/build_info.hpp"
#include "hil/dronecan/node.hpp"

namespace dc = hil::dronecan;
namespace {

volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_stop(int) {
  g_stop = 1;
}

int64_t monotonic_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000 + ts.tv_nsec / 1000;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: fake_controller BUS NODE_ID version|table|refuse|silent\n");
    return 2;
  }
  const std::string kind = argv[3];
  const int node = std::atoi(argv[2]);
  if (node < 1 || node > 127 ||
      (kind != "version" && kind != "table" && kind != "refuse" && kind != "silent")) {
    std::fprintf(stderr, "fake_controller: bad arguments\n");
    return 2;
  }
  const auto id = static_cast<uint8_t>(node);
  std::signal(SIGINT, on_stop);
  std::signal(SIGTERM, on_stop);
  std::unique_ptr<hil::bus::Transport> bus = hil::bus::open_bus(argv[1], {});
  dc::Receiver rx({.local_node_id = id});
  dc::NodeStatusPublisher status(id, dc::Transport::kClassic, monotonic_us());
  status.status.mode = dc::NodeStatus::kModeOperational;
  hil::controller_node::ParamServer params(hil::control::ParamValues{}, "", id);
  std::printf("ready\n");
  std::fflush(stdout);
  std::array<hil::bus::CanFrame, dc::kServiceMaxFrames<dc::GetSetResponse>> out{};
  auto send = [&](const dc::EncodeResult& r) {
    std::size_t sent = 0;
    if (r.ok()) (void)bus->send_burst(std::span<const hil::bus::CanFrame>(out.data(), r.frames), sent);
  };
  hil::bus::CanFrame f;
  while (g_stop == 0) {
    if (const std::size_t n = status.poll(monotonic_us(), out); n > 0) {
      std::size_t sent = 0;
      (void)bus->send_burst(std::span<const hil::bus::CanFrame>(out.data(), n), sent);
    }
    if (bus->receive(f, 50'000) != hil::bus::Status::kOk) continue;
    const dc::Receiver::Event& ev = rx.on_frame(f, monotonic_us());
    if (!ev.has_message() || ev.transfer.can_id.kind != dc::TransferKind::kRequest || kind == "silent")
      continue;
    const dc::RxTransfer& rq = ev.transfer;
    if (std::holds_alternative<dc::GetNodeInfoRequest>(ev.message)) {
      dc::GetNodeInfoResponse info;
      info.status = status.status;
      info.set_name("org.hil.controller");
      info.software_version = dc::software_version_of(dc::this_build());
      if (kind == "version") info.software_version.minor = 99;
      send(dc::respond_to(rq, id, info, dc::Transport::kClassic, out));
    } else if (const auto* gs = std::get_if<dc::GetSetRequest>(&ev.message)) {
      const auto pid = params.lookup(*gs);
      // Answers as hil-controller would, except that "refuse" never changes a value.
      send(dc::respond_to(rq, id, pid ? params.describe(*pid) : dc::GetSetResponse{}, dc::Transport::kClassic,
                          out));
    } else if (std::holds_alternative<dc::SessionRequest>(ev.message)) {
      dc::SessionResponse r;
      r.params_fingerprint = hil::control::params_fingerprint() ^ (kind == "table" ? 1U : 0U);
      r.session = 1;
      send(dc::respond_to(rq, id, r, dc::Transport::kClassic, out));
    }
  }
  return 0;
}
