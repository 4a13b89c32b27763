#include "judge.hpp"

#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include "fault_metrics.hpp"
#include "hil/bus/candump.hpp"
#include "hil/dronecan/node.hpp"

namespace hil::harness {
namespace {

namespace dc = hil::dronecan;

struct FirstImu {
  int64_t message_us = 0;
  int64_t frame_us = 0;
};

// The first ImuSample of the log (per interface, the first that completes).
std::optional<FirstImu> first_imu_sample(const std::string& path) {
  bus::CandumpReader reader(path, bus::CandumpReader::Mode::kLenient);
  bus::CandumpRecord rec;
  std::vector<std::pair<std::string, std::unique_ptr<dc::Receiver>>> rx;
  while (reader.next(rec)) {
    auto it = std::find_if(rx.begin(), rx.end(), [&](const auto& p) { return p.first == rec.iface(); });
    if (it == rx.end()) {
      dc::Receiver::Config cfg;
      cfg.transport = rec.frame.fd() ? dc::Transport::kFd : dc::Transport::kClassic;
      rx.emplace_back(std::string(rec.iface()), std::make_unique<dc::Receiver>(cfg));
      it = rx.end() - 1;
    }
    const auto& ev = it->second->on_frame(rec.frame, rec.frame.timestamp_us);
    if (const auto* imu = std::get_if<dc::ImuSample>(&ev.message))
      return FirstImu{imu->timestamp_us, rec.frame.timestamp_us};
  }
  return std::nullopt;
}

void shift(Series& s, int64_t by_us) {
  for (int64_t& t : s.t_us) t -= by_us;
}

}  // namespace

std::size_t LogJudgement::count(LogVerdict::Status s) const {
  return static_cast<std::size_t>(
      std::count_if(verdicts.begin(), verdicts.end(), [s](const LogVerdict& v) { return v.status == s; }));
}

bool LogJudgement::pass() const {
  return count(LogVerdict::Status::kFail) == 0 && count(LogVerdict::Status::kPass) > 0;
}

LogJudgement judge_bus_log(const Scenario& sc, const std::string& log_path, std::optional<int64_t> t0_us) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(log_path, ec))
    throw std::runtime_error(log_path + ": not a readable file");
  LogJudgement out;
  SeriesTable decoded = decode_bus_series(log_path, out.bus, sc.harness.controller_node_id());
  const std::optional<FirstImu> imu = first_imu_sample(log_path);
  if (imu) out.frame_offset_us = imu->frame_us - imu->message_us;
  out.t0_us = t0_us ? t0_us : (imu ? std::optional<int64_t>(imu->message_us) : std::nullopt);
  const int64_t t0 = out.t0_us.value_or(0);
  for (auto& [name, s] : decoded) shift(s, name.ends_with("_bus") ? t0 + out.frame_offset_us : t0);
  add_derived_series(sc, decoded);

  // The judgeable expectations, judged by hil run's judge; the others listed.
  Scenario judged = sc;
  judged.expect.clear();
  std::vector<std::optional<std::string>> needs;
  for (const Expectation& e : sc.expect) {
    needs.push_back(needs_beyond_bus(e));
    if (!needs.back()) judged.expect.push_back(e);
  }
  RunFacts facts;
  facts.bus = &out.bus;
  const Judgement j = judge(judged, decoded, &facts);
  std::size_t k = 0;
  for (std::size_t i = 0; i < sc.expect.size(); ++i) {
    LogVerdict v;
    v.name = sc.expect[i].name;
    if (needs[i]) {
      v.status = LogVerdict::Status::kNotJudgeable;
      v.detail = "not judgeable from a bus log: needs " + *needs[i];
    } else {
      const Verdict& jv = j.verdicts.at(k++);
      v.status = jv.pass ? LogVerdict::Status::kPass : LogVerdict::Status::kFail;
      v.detail = jv.detail;
    }
    out.verdicts.push_back(std::move(v));
  }
  return out;
}

}  // namespace hil::harness
