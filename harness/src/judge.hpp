// hil judge SCENARIO BUS.LOG: a candump log recorded on the real vehicle (or any run's bus.log)
// judged with the scenario's expectations, by the same code hil run judges with (evaluate.hpp):
// the log is decoded into the bus signals (the controller's State, the F/T sensors, the ESC
// commands), and every expectation that needs nothing else (evaluate.hpp needs_beyond_bus) is
// judged; the others (the plant's ground truth, the processes' reports, the fault record) are listed
// as not judgeable, and count neither as passed nor as failed.
//
// Time: the scenario's t = 0 is `t0_us` of the messages' own clock (the timestamps inside the
// ImuSample, State and Wrench messages: the IMU's time base, which the controller runs on); by
// default the timestamp of the first ImuSample in the log. Series stamped by the frames' receive
// time (the ESC commands) are moved onto that clock by the first ImuSample's frame time.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "evaluate.hpp"
#include "scenario.hpp"

namespace hil::harness {

struct LogVerdict {
  std::string name;
  enum class Status { kPass, kFail, kNotJudgeable } status = Status::kNotJudgeable;
  std::string detail;  ///< the verdict's detail, or what the expectation needs that a log lacks
};

struct LogJudgement {
  std::vector<LogVerdict> verdicts;  ///< in the scenario's order
  BusLogSummary bus;
  std::optional<int64_t> t0_us;  ///< the message time that became t = 0 (none: no ImuSample)
  int64_t frame_offset_us = 0;   ///< frame time minus message time of the first ImuSample
  [[nodiscard]] std::size_t count(LogVerdict::Status s) const;
  /// Every judgeable expectation passed (and there was at least one).
  [[nodiscard]] bool pass() const;
};

/// Throws std::runtime_error if the log cannot be read.
LogJudgement judge_bus_log(const Scenario& sc, const std::string& log_path, std::optional<int64_t> t0_us);

}  // namespace hil::harness
