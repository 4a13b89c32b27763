// The run's recorder: one more endpoint on every bus, capturing every frame it sees.
//
// Each bus gets a thread that drains its endpoint and appends the frames to its own capture file
// (the lane: binary records, see append_lane_record; no text is formatted while the run goes) with
// one write(2) per drained batch (a batch is whatever arrived since the last drain, at most 64 KiB). On
// simbus it then sleeps `poll_us` and never registers as a sleeping reader, so senders on the critical
// path of a lockstep run pay no wake-up for it; on SocketCAN, where the kernel queues every frame for
// every socket anyway, it blocks in receive so the socket's queue cannot overflow. In a lockstep run
// on simbus it holds the senders (BusOptions::hold_senders: they wait while the ring is nearly full
// of frames it has not read), so a machine that deschedules it for longer than the ring lasts costs
// time, not frames. A frame the recorder could not keep up with is counted
// (transport counter rx_overrun) and reported, never silently lost. merge_lanes() then joins the
// lanes into the run's candump bus.log, ordered by timestamp (the simulated bus time in lockstep),
// with ties in bus order, so a lockstep run gives the same bytes every time.
//
// A lane record: int64 timestamp [µs], uint32 identifier, uint8 flags, uint8 length, two zero bytes
// (native byte order; 16 bytes), then the data padded with zeros to a multiple of 8 bytes. Lanes
// live only until the merge (bus-<label>.rec in the run folder; left there only if hil itself is
// killed before it merges).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "hil/bus/transport.hpp"

namespace hil::harness {

struct RecordedBus {
  std::string label;     ///< interface name written in the log (e.g. "vehicle", "vcan0")
  std::string uri;       ///< bus URI the recorder opens
  std::string log_path;  ///< this bus's own capture (the lane), merged into bus.log at the end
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
  // Wakes the lanes' polling sleeps at stop(), so stopping never waits out a poll.
  std::mutex stop_mutex_;
  std::condition_variable stop_cv_;
  int64_t poll_us_;
};

/// Longest lane record [bytes].
inline constexpr std::size_t kLaneRecordMax = 16 + bus::CanFrame::kMaxFdLen;
/// Appends frame `f` as one lane record at `out` (room for kLaneRecordMax); returns its size.
std::size_t append_lane_record(char* out, const bus::CanFrame& f) noexcept;

/// One lane to merge: its capture file and the interface name its frames get in bus.log.
struct LaneFile {
  std::string path;
  std::string label;
  /// Added to every timestamp written to the log (not to the kept frames): bus::kSimulatedEpochUs
  /// for a lane stamped with simulated time, so that candump tools read the log (bus/candump.hpp).
  int64_t log_offset_us = 0;
};
/// A frame of the merged log and the index of its lane (in merge_lanes' `lanes`).
struct MergedFrame {
  bus::CanFrame frame;
  uint32_t lane = 0;
};
/// Merges lanes into the candump log `out_path` by timestamp, stable (ties keep the order of
/// `lanes`, and each lane's own order). Returns the number of lines. With `keep`, the merged frames
/// are also appended there in the order of the log's lines (so that the run is judged without
/// reading bus.log back). Throws std::runtime_error on I/O errors or a damaged or cut-off record
/// (naming the file and the record's number).
uint64_t merge_lanes(const std::vector<LaneFile>& lanes, const std::string& out_path,
                     std::vector<MergedFrame>* keep = nullptr);

}  // namespace hil::harness
