// In-process driver of ControllerNode for unit tests, the no-allocation test and the benchmark
// (and the default schedule's frames, which the round-trip benchmark also sends on a bus): encodes the
// vehicle's messages with the DroneCAN publishers, feeds the frames to the node, and decodes what the node
// returns with a monitor receiver. No bus, no process, no clock.
#pragma once

#include <array>
#include <map>
#include <stdexcept>
#include <variant>
#include <vector>

#include "hil/control/params.hpp"
#include "hil/controller_node/node.hpp"
#include "hil/dronecan/node.hpp"

namespace hil::controller_test {

namespace dc = hil::dronecan;
namespace cn = hil::controller_node;
using bus::CanFrame;

/// Encodes the vehicle's messages into frames, one transfer-ID counter per (source, type).
class Encoder {
 public:
  explicit Encoder(dc::Transport t = dc::Transport::kClassic) : transport_(t) {}
  template <class T>
  std::vector<CanFrame> frames(const T& m, uint8_t source) {
    auto key = std::make_pair(source, dc::dtid_of<T>(dc::DataTypeIds{}));
    auto it = tids_.find(key);
    if (it == tids_.end()) it = tids_.emplace(key, dc::TransferIdCounter{}).first;
    std::array<uint8_t, T::kMaxBytesFd> payload{};
    const std::size_t n = dc::encode(m, payload, transport_);
    dc::TransferHeader h;
    h.can_id.priority = dc::kPriorityHigh;
    h.can_id.data_type_id = key.second;
    h.can_id.source_node_id = source;
    h.transfer_id = it->second.next();
    std::array<CanFrame, 8> out;
    const dc::EncodeResult r = dc::encode_transfer(h, T::kSignature, {payload.data(), n}, transport_, out);
    if (!r.ok()) throw std::runtime_error("encode failed");
    return {out.begin(), out.begin() + static_cast<std::ptrdiff_t>(r.frames)};
  }

 private:
  dc::Transport transport_;
  std::map<std::pair<uint8_t, uint16_t>, dc::TransferIdCounter> tids_;
};

/// Hover sensor data and the default schedule of the vehicle bus (docs/dronecan.md, "Bus load"): what
/// the plant and the ground station send in one 2 ms IMU period, as frames. Like a real sensor's, consecutive
/// readings differ (by a dither far below any effect: 1e-5 rad/s, 1e-6 m), or the controller would
/// take them for a stuck sensor.
struct Schedule {
  static dc::ImuSample hover_imu(int64_t t) {
    dc::ImuSample s;
    s.timestamp_us = t;
    s.angular_velocity_B = {(t / 2000) % 2 == 0 ? 1e-5f : -1e-5f, 0.0f, 0.0f};
    s.specific_force_B = {0.0f, 0.0f, -9.80665f};
    return s;
  }
  static dc::MocapPose pose(int64_t t) {
    dc::MocapPose m;
    m.timestamp_us = t;
    m.p_WB_W = {(t / 10000) % 2 == 0 ? 1e-6f : -1e-6f, 0.0f, -1.0f};
    return m;
  }
  static dc::EscStatus esc(uint8_t i) {
    dc::EscStatus e;
    e.esc_index = i;
    e.voltage = 12.0f;
    e.current = 2.0f;
    e.temperature = 300.0f;
    e.rpm = 6000;  // spinning (above half of any speed the controller commands: no lost rotor)
    return e;
  }
  static dc::InteractionCommand command(uint8_t seq, dc::InteractionCommand::Action a,
                                        dc::InteractionMode m) {
    dc::InteractionCommand c;
    c.sequence = seq;
    c.action = a;
    c.mode = m;
    c.p_ref_W = {0.0f, 0.0f, -1.0f};
    return c;
  }
  struct Period {
    std::vector<CanFrame>
        before;                 ///< what falls due before the sample (mocap, ESC Status, NodeStatus, command)
    std::vector<CanFrame> imu;  ///< the IMU sample, sent last
  };
  /// The frames of the period at t: mocap 100 Hz, ESC Status 20 Hz per ESC, NodeStatus of the
  /// required nodes 1 Hz, and (when `command` is set) the ground station's command at 10 Hz.
  static Period period(Encoder& enc, int64_t t, const dc::InteractionCommand* command = nullptr) {
    Period p;
    auto add = [&](const std::vector<CanFrame>& f) { p.before.insert(p.before.end(), f.begin(), f.end()); };
    if (t % 10'000 == 0) add(enc.frames(pose(t), 31));
    if (t % 50'000 == 0)
      for (uint8_t i = 0; i < 4; ++i) add(enc.frames(esc(i), static_cast<uint8_t>(20 + i)));
    if (t % 1'000'000 == 0)
      for (uint8_t n : {40, 30, 31, 20, 21, 22, 23}) add(enc.frames(dc::NodeStatus{}, n));
    if (command != nullptr && t % 100'000 == 0) add(enc.frames(*command, 40));
    p.imu = enc.frames(hover_imu(t), 30);
    return p;
  }
};

class NodeHarness {
 public:
  explicit NodeHarness(cn::NodeOptions opt = {},
                       const control::ControllerConfig& cfg = control::make_config({}))
      : node(opt, cfg),
        enc_(opt.transport),
        monitor_({.local_node_id = 0, .transport = opt.transport, .ids = {}}) {}

  cn::ControllerNode node;

  /// Frames of one transfer from `source` (each source/type has its own transfer-ID counter).
  template <class T>
  std::vector<CanFrame> frames(const T& m, uint8_t source) {
    return enc_.frames(m, source);
  }
  /// Feeds a message; returns the decoded transfers the node sent in reply, in order.
  template <class T>
  std::vector<dc::Message> feed(const T& m, uint8_t source) {
    return feed_frames(frames(m, source));
  }
  std::vector<dc::Message> feed_frames(const std::vector<CanFrame>& fs) {
    std::vector<dc::Message> out;
    for (const CanFrame& f : fs) decode(node.on_frame(f), out);
    return out;
  }
  void decode(std::span<const CanFrame> fs, std::vector<dc::Message>& out) {
    for (const CanFrame& f : fs) {
      ++frames_out;
      const dc::Receiver::Event& ev = monitor_.on_frame(f, 0);
      if (dc::is_rejection(ev.rx)) throw std::runtime_error("node output rejected");
      if (ev.has_message()) out.push_back(ev.message);
    }
  }
  std::vector<dc::Message> decode(std::span<const CanFrame> fs) {
    std::vector<dc::Message> out;
    decode(fs, out);
    return out;
  }

  static dc::ImuSample hover_imu(int64_t t) { return Schedule::hover_imu(t); }
  static dc::MocapPose pose(int64_t t) { return Schedule::pose(t); }
  static dc::EscStatus esc(uint8_t i) { return Schedule::esc(i); }
  static dc::InteractionCommand command(uint8_t seq, dc::InteractionCommand::Action a,
                                        dc::InteractionMode m) {
    return Schedule::command(seq, a, m);
  }

  /// The default schedule at sensor time t (2 ms grid): mocap 100 Hz, ESC Status 20 Hz, NodeStatus
  /// of the required nodes 1 Hz, then the IMU sample. Returns the reply to the sample.
  std::vector<dc::Message> step(int64_t t) {
    const Schedule::Period p = Schedule::period(enc_, t);
    feed_frames(p.before);
    return feed_frames(p.imu);
  }

  uint64_t frames_out = 0;

 private:
  Encoder enc_;
  dc::Receiver monitor_;
};

}  // namespace hil::controller_test
