// The run's recorder: one more endpoint on every bus, writing every frame it sees to a candump log.
//
// Each bus gets a thread that drains its endpoint and appends the lines to its own log with one
// write(2) per drained batch (a batch is whatever arrived since the last drain, at most 64 KiB). On
// simbus it then sleeps `poll_us` and never registers as a sleeping reader, so senders on the critical
// path of a lockstep run pay no wake-up for it; on SocketCAN, where the kernel queues every frame for
// every socket anyway, it blocks in receive so the socket's queue cannot overflow. In a lockstep run
// on simbus it holds the senders (BusOptions::hold_senders: they wait while the ring is nearly full
// of frames it has not read), so a machine that deschedules it for longer than the ring lasts costs
// time, not frames. A frame the recorder could not keep up with is counted
// (transport counter rx_overrun) and reported, never silently lost. merge_logs() then joins the
// per-bus logs into the run's bus.log, ordered by timestamp (the simulated bus time in lockstep),
// with ties in bus order, so a lockstep run gives the same bytes every time.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "hil/bus/transport.hpp"

namespace hil::harness {

struct RecordedBus {
  std::string label;     ///< interface name written in the log (e.g. "vehicle", "vcan0")
  std::string uri;       ///< bus URI the recorder opens
  std::string log_path;  ///< this bus's own candump log
  /// The simulated clock comes from the frames' timestamps (simbus with the plant's bus time) or,
  /// when false (SocketCAN stamps with the kernel's wall clock), from the IMU samples' timestamps.
  bool stamps_are_sim_time = true;
};

struct RecorderStats {
  uint64_t frames = 0;
  uint64_t error_frames = 0;
  uint64_t overrun = 0;  ///< frames lost because the recorder fell behind
  uint64_t write_errors = 0;
  int64_t last_timestamp_us = -1;
  double cpu_s = 0.0;  ///< CPU time of this bus's recorder thread (known once it has stopped)
};

class Recorder {
 public:
  /// Opens an endpoint on every bus (before any process starts, so nothing is missed). Throws
  /// std::runtime_error when a bus cannot be opened or a log cannot be created.
  /// hold_senders: the recorder loses no frame on a simbus bus (BusOptions::hold_senders; a
  /// sender waits while the ring is nearly full of frames it has not read). For lockstep runs.
  Recorder(std::vector<RecordedBus> buses, int64_t poll_us = 500, bool hold_senders = false);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  void start();
  /// Drains what is left on every bus, stops the threads and closes the logs.
  void stop();
  [[nodiscard]] std::vector<RecorderStats> stats() const;
  /// Simulated time of the newest frame seen on any bus, -1 before the first: the frame timestamps
  /// of sim-time buses, the newest hil.sensors.ImuSample timestamp on the others.
  [[nodiscard]] int64_t sim_time_us() const;

 private:
  struct Lane;
  void run(Lane& lane);
  static void note_clock(Lane& lane, const bus::CanFrame& f, bus::Status s);
  std::vector<std::unique_ptr<Lane>> lanes_;
  std::atomic<bool> stop_{false};
  int64_t poll_us_;
};

/// Merges candump logs into `out_path` by timestamp, stable (ties keep the order of `inputs`, and
/// each input's own order). Returns the number of lines. Throws std::runtime_error on I/O errors or
/// a malformed line (naming file:line).
uint64_t merge_logs(const std::vector<std::string>& inputs, const std::string& out_path);

}  // namespace hil::harness
