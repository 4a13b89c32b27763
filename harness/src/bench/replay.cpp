#include "bench/replay.hpp"

#include <time.h>

#include <charconv>
#include <chrono>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <variant>

#include "hil/bus/candump.hpp"
#include "hil/dronecan/node.hpp"
#include "hil/json/json.hpp"
#include "hil/plant/plant.hpp"
#include "hil/plant/world_file.hpp"
#include "scenario.hpp"

namespace hil::harness::bench {
namespace {

namespace dc = hil::dronecan;

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

/// The last data row of truth.csv split at commas; empty if the file is missing.
std::vector<std::string> last_csv_row(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  std::vector<std::string> cells;
  std::size_t a = 0;
  while (!last.empty()) {
    const std::size_t c = last.find(',', a);
    cells.push_back(last.substr(a, c == std::string::npos ? std::string::npos : c - a));
    if (c == std::string::npos) break;
    a = c + 1;
  }
  return cells;
}

std::optional<double> number(const std::string& s) {
  double v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

}  // namespace

ReplayInput load_replay(const std::string& run_dir, const std::string& vehicle_label,
                        const std::string& scenario_dir) {
  ReplayInput in;
  const std::string world_path = run_dir + "/world.yaml";
  const std::string report_path = run_dir + "/plant.json";
  // world.yaml is the scenario's text: the plant's part, read as hil-plant reads it.
  in.world = plant::parse_world(read_text(world_path), world_path,
                                scenario_dir.empty() ? run_dir : scenario_dir, scenario_harness_keys());
  const json::Json rep = json::parse(read_text(report_path), report_path);  // throws JsonError
  if (!rep.is_object() || !rep.contains("seed") || !rep.contains("command_latency_us") ||
      !rep.contains("command_latency_steps"))
    throw std::runtime_error(report_path + ": no seed/command_latency_us/command_latency_steps");
  bool fd = false;
  uint8_t controller = 10;
  try {
    in.world.seed = rep.at("seed").get<uint64_t>();
    in.latency_us = rep.at("command_latency_us").get<int64_t>();
    in.latency_steps = rep.at("command_latency_steps").get<int64_t>();
    fd = rep.contains("fd") && rep.at("fd").get<bool>();
    if (rep.contains("controller_node")) controller = rep.at("controller_node").get<uint8_t>();
  } catch (const json::Json::exception& e) {
    throw std::runtime_error(report_path + ": " + e.what());
  }
  in.truth_csv = run_dir + "/truth.csv";

  dc::Receiver::Config rc;
  rc.local_node_id = 0;
  rc.transport = fd ? dc::Transport::kFd : dc::Transport::kClassic;
  dc::Receiver rx(rc);
  bus::CandumpReader reader(run_dir + "/bus.log", bus::CandumpReader::Mode::kStrict);
  bus::CandumpRecord r;
  int64_t outstanding = -1;  // the last ImuSample not answered yet (as hil-plant counts); -1 = none
  const uint8_t imu_node = 30;
  while (reader.next(r)) {
    if (r.iface() != vehicle_label) continue;
    const dc::Receiver::Event& ev = rx.on_frame(r.frame, r.frame.timestamp_us);
    if (!ev.has_message()) continue;
    const uint8_t src = ev.transfer.can_id.source_node_id;
    if (std::holds_alternative<dc::ImuSample>(ev.message) && src == imu_node) {
      outstanding = r.frame.timestamp_us;
    } else if (const auto* c = std::get_if<dc::RawCommand>(&ev.message); c != nullptr && src == controller) {
      if (outstanding < 0) continue;  // unsolicited: hil-plant ignores it in lockstep
      RecordedCommand rcmd;
      rcmd.sample_t_us = outstanding;
      rcmd.count = std::min<int>(c->count, 4);
      for (int i = 0; i < rcmd.count; ++i)
        rcmd.cmd[static_cast<std::size_t>(i)] = c->cmd[static_cast<std::size_t>(i)];
      in.commands.push_back(rcmd);
      outstanding = -1;
    }
  }
  return in;
}

ReplayResult replay_physics(const ReplayInput& in) {
  ReplayResult res;
  plant::Plant p(in.world);
  const int64_t h = p.dt_us();
  const int64_t end = in.world.duration_us;
  std::size_t next = 0;
  const std::size_t n = in.commands.size();
  const auto w0 = std::chrono::steady_clock::now();
  const double c0 = thread_cpu_s();
  while (p.time_us() < end) {
    const int64_t t = p.time_us();
    // hil-plant takes the reply to the sample of t_k at the boundary t_k + h (t_k with 0 steps).
    while (next < n && (in.latency_steps == 0 ? in.commands[next].sample_t_us <= t
                                              : in.commands[next].sample_t_us + h <= t)) {
      const RecordedCommand& c = in.commands[next++];
      for (int i = 0; i < c.count; ++i)
        (void)p.set_esc_command(i, c.cmd[static_cast<std::size_t>(i)], c.sample_t_us + in.latency_us);
    }
    if (p.step() != plant::StepStatus::kOk) break;
    ++res.steps;
  }
  res.cpu_s = thread_cpu_s() - c0;
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  res.sim_s = static_cast<double>(p.time_us()) * 1e-6;

  const std::vector<std::string> row =
      in.truth_csv.empty() ? std::vector<std::string>{} : last_csv_row(in.truth_csv);
  if (row.size() >= 8) {
    const auto t = number(row[0]);
    if (t && std::llround(*t * 1e6) == p.time_us()) {
      res.checked = true;
      const plant::GroundTruth& g = p.truth();
      const double mine[7] = {g.p_WB_W_m.x(), g.p_WB_W_m.y(), g.p_WB_W_m.z(), g.q_WB.w(),
                              g.q_WB.x(),     g.q_WB.y(),     g.q_WB.z()};
      static const char* const names[7] = {"p_x_m", "p_y_m", "p_z_m", "q_w", "q_x", "q_y", "q_z"};
      res.matches = true;
      for (int i = 0; i < 7; ++i) {
        const auto v = number(row[static_cast<std::size_t>(i + 1)]);
        if (!v || *v != mine[i]) {
          res.matches = false;
          res.mismatch = std::string(names[i]) + ": run " + row[static_cast<std::size_t>(i + 1)] +
                         ", replay " + std::to_string(mine[i]);
          break;
        }
      }
    } else {
      res.mismatch = "truth.csv ends at another time";
    }
  } else {
    res.mismatch = "no truth.csv";
  }
  return res;
}

}  // namespace hil::harness::bench
