#include "bench/stack_bench.hpp"

#include <sched.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <sstream>

#include "hil/bus/simbus.hpp"
#include "hil/json/json.hpp"
#include "process.hpp"

namespace hil::harness::bench {

std::pair<double, double> steal_and_total() {
  std::ifstream in("/proc/stat");
  std::string cpu;
  in >> cpu;
  double v[8] = {};
  for (double& x : v) in >> x;
  double total = 0;
  for (double x : v) total += x;
  return {v[7], total};
}
namespace {

namespace fs = std::filesystem;

// Runs the calling thread on `cpu` alone while it lives (cpu < 0: leaves it as it is), then gives
// it back its CPUs. The physics-only replays run on the CPU hil-plant ran on: on a VM the two vCPUs
// need not be equally fast at a given moment (the host places them).
class OnCpu {
 public:
  explicit OnCpu(int cpu) {
    if (cpu < 0 || sched_getaffinity(0, sizeof saved_, &saved_) != 0) return;
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(cpu, &one);
    pinned_ = sched_setaffinity(0, sizeof one, &one) == 0;
  }
  ~OnCpu() {
    if (pinned_) (void)sched_setaffinity(0, sizeof saved_, &saved_);
  }
  OnCpu(const OnCpu&) = delete;
  OnCpu& operator=(const OnCpu&) = delete;
  [[nodiscard]] bool pinned() const { return pinned_; }

 private:
  cpu_set_t saved_{};
  bool pinned_ = false;
};

std::string self_exe() {
  char buf[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string("hil");
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool same_file(const std::string& a, const std::string& b) {
  std::ifstream x(a, std::ios::binary), y(b, std::ios::binary);
  if (!x || !y) return false;
  std::istreambuf_iterator<char> i(x), j(y), end;
  for (; i != end && j != end; ++i, ++j)
    if (*i != *j) return false;
  return i == end && j == end;
}

using json::Json;

// A JSON file of a run; null when it is missing or not JSON (a run that failed).
Json load_json(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return nullptr;
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  try {
    return json::parse(text, path);
  } catch (const json::JsonError&) {
    return nullptr;
  }
}

// The value at a path of keys; null when absent.
const Json& at(const Json& root, std::initializer_list<const char*> keys) {
  static const Json none;
  const Json* n = &root;
  for (const char* k : keys) {
    if (!n->is_object()) return none;
    const auto it = n->find(k);
    if (it == n->end()) return none;
    n = &*it;
  }
  return *n;
}

// A number at a path of keys, or 0 when absent (older binaries write fewer figures).
double num(const Json& root, std::initializer_list<const char*> keys) {
  const Json& n = at(root, keys);
  return n.is_number() ? n.get<double>() : 0.0;
}

std::string text_at(const Json& root, std::initializer_list<const char*> keys) {
  const Json& n = at(root, keys);
  return n.is_string() ? n.get<std::string>() : std::string();
}

struct Spawned {
  std::optional<ExitInfo> exit;
  double wall_s = 0;
};

Spawned run_hil(const std::string& exe, const std::vector<std::string>& args, const std::string& log,
                int64_t timeout_ms) {
  SpawnSpec s;
  s.exe = exe;
  s.args = args;
  s.output_path = log;
  Spawned r;
  const auto t0 = std::chrono::steady_clock::now();
  Child c = Child::spawn(s);
  r.exit = c.wait_for(timeout_ms);
  if (!r.exit) r.exit = c.stop(2000);
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

std::vector<std::string> run_args(const Variant& v, const StackBenchOptions& o, const std::string& scenario,
                                  const std::string& dir) {
  std::vector<std::string> a{"run", scenario, "--out", dir, "-q"};
  if (!o.bus.empty()) a.insert(a.end(), {"--bus", o.bus});
  if (!v.plant_exe.empty()) a.insert(a.end(), {"--plant-exe", v.plant_exe});
  if (!v.controller_exe.empty()) a.insert(a.end(), {"--controller-exe", v.controller_exe});
  for (const auto& x : v.plant_args) a.push_back("--plant-arg=" + x);
  for (const auto& x : v.controller_args) a.push_back("--controller-arg=" + x);
  a.insert(a.end(), v.run_args.begin(), v.run_args.end());
  return a;
}

std::string vehicle_label(const StackBenchOptions& o) {
  if (o.bus.empty()) return "vehicle";
  std::string v = o.bus.substr(0, o.bus.find(','));
  if (v == "simbus") return "vehicle";
  const auto c = v.find(':');
  return c == std::string::npos ? v : v.substr(c + 1);
}

// The split of the run's wall time and the processes' counters, from result.json (res), plant.json
// (pl) and controller.json (ct).
void read_timings(RunFigures& f, const Json& res, const Json& pl, const Json& ct) {
  f.sim_s = num(pl, {"sim_time_s"});
  f.execute = num(res, {"outcome", "wall_time_s"});
  f.plant_ready = num(res, {"outcome", "phases_s", "plant_ready"});
  const double ended = num(res, {"outcome", "phases_s", "ended"});
  const double stopped = num(res, {"outcome", "phases_s", "stopped"});
  f.stop = stopped > 0 ? stopped - ended : 0;
  f.merge = stopped > 0 ? num(res, {"outcome", "phases_s", "logs_merged"}) - stopped : 0;
  f.judge = f.total - f.execute;
  f.controller_start = num(pl, {"timing", "start_wait_s"});
  f.truth = num(pl, {"timing", "telemetry_finish_s"});
  f.loop = num(pl, {"timing", "wall_s"}) - f.controller_start - f.truth;
  f.physics = num(pl, {"timing", "physics_s"});
  f.nodes = num(pl, {"timing", "nodes_s"});
  f.telemetry = num(pl, {"timing", "telemetry_s"});
  f.wait = num(pl, {"timing", "wait_s"});
  f.lockstep_waits = static_cast<uint64_t>(num(pl, {"timing", "lockstep_waits"}));
  f.controller_busy = num(ct, {"timing", "busy_s"});
  f.controller_cycle_us = num(ct, {"timing", "cycle_us", "mean"});
  f.cycles = static_cast<uint64_t>(num(ct, {"cycles"}));
  auto count = [](const Json& n, std::initializer_list<const char*> k) {
    return static_cast<uint64_t>(num(n, k));
  };
  f.plant_waits = count(pl, {"buses", "vehicle", "transport", "rx_waits"});
  f.plant_spin_hits = count(pl, {"buses", "vehicle", "transport", "rx_spin_hits"});
  f.plant_sleeps = count(pl, {"buses", "vehicle", "transport", "rx_sleeps"});
  f.plant_wakeups = count(pl, {"buses", "vehicle", "transport", "tx_wakeups"});
  f.ctl_waits = count(ct, {"transport", "rx_waits"});
  f.ctl_spin_hits = count(ct, {"transport", "rx_spin_hits"});
  f.ctl_sleeps = count(ct, {"transport", "rx_sleeps"});
  f.ctl_wakeups = count(ct, {"transport", "tx_wakeups"});
}

// The processes' CPU time and peak memory, the recorder's CPU time, the plant's CPU (result.json).
void read_processes(RunFigures& f, const Json& res) {
  if (const Json& procs = at(res, {"processes"}); procs.is_array()) {
    for (const Json& p : procs) {
      const bool is_plant = text_at(p, {"name"}) == "hil-plant";
      const double cpu = num(p, {"cpu_user_s"}) + num(p, {"cpu_sys_s"});
      const auto rss = static_cast<long>(num(p, {"peak_rss_kB"}));
      (is_plant ? f.plant_cpu : f.controller_cpu) = cpu;
      (is_plant ? f.plant_rss_kB : f.controller_rss_kB) = rss;
    }
  }
  if (const Json& rec = at(res, {"bus", "recorder"}); rec.is_array())
    for (const Json& r : rec) f.recorder_cpu += num(r, {"cpu_s"});  // one thread per bus
  if (const Json& pc = at(res, {"outcome", "placement", "plant_cpu"}); pc.is_number_integer())
    f.plant_cpu_index = pc.get<int>();
}

RunFigures one_run(const Variant& v, const StackBenchOptions& o, const std::string& scenario, int index) {
  RunFigures f;
  f.scenario = fs::path(scenario).stem().string();
  f.variant = v.name;
  f.index = index;
  f.dir = o.out_dir + "/" + f.scenario + "/" + v.name + "-" + std::to_string(index);
  fs::remove_all(f.dir);
  fs::create_directories(f.dir);
  const std::string exe = v.hil_exe.empty() ? self_exe() : v.hil_exe;
  Spawned s;
  const auto cpu0 = steal_and_total();
  try {
    s = run_hil(exe, run_args(v, o, scenario, f.dir), f.dir + "/hil.log", 600'000);
  } catch (const std::exception& e) {
    f.problem = e.what();
    return f;
  }
  const auto cpu1 = steal_and_total();
  f.steal = cpu1.second > cpu0.second ? (cpu1.first - cpu0.first) / (cpu1.second - cpu0.second) : 0.0;
  f.total = s.wall_s;
  if (s.exit) {
    f.hil_cpu = s.exit->user_s + s.exit->sys_s;
    f.hil_rss_kB = s.exit->max_rss_kb;
  }
  if (!s.exit || s.exit->signaled || s.exit->code > 1) {
    f.problem = "hil run " + (s.exit ? s.exit->describe() : std::string("did not end")) + " (see " + f.dir +
                "/hil.log)";
    return f;
  }
  f.pass = s.exit->code == 0;
  const Json res = load_json(f.dir + "/result.json");
  const Json pl = load_json(f.dir + "/plant.json");
  const Json ct = load_json(f.dir + "/controller.json");
  if (!res.is_object() || !pl.is_object()) {
    f.problem = "no result.json or plant.json in " + f.dir;
    return f;
  }
  f.ok = text_at(res, {"outcome", "end"}) == "completed";
  if (!f.ok) {
    f.problem = text_at(res, {"outcome", "message"});
    if (f.problem.empty()) f.problem = "run did not complete";
  }
  read_timings(f, res, pl, ct);
  read_processes(f, res);
  if (f.ok) {
    try {
      const OnCpu on(f.plant_cpu_index);
      f.replay_cpu = on.pinned() ? f.plant_cpu_index : -1;
      f.replay =
          replay_physics(load_replay(f.dir, vehicle_label(o), fs::path(scenario).parent_path().string()));
    } catch (const std::exception& e) {
      f.replay.mismatch = e.what();
    }
  }
  return f;
}

RealtimeFigures realtime_run(const StackBenchOptions& o, const std::string& scenario) {
  RealtimeFigures r;
  const std::string stem = fs::path(scenario).stem().string();
  r.dir = o.out_dir + "/realtime";
  fs::remove_all(r.dir);
  fs::create_directories(r.dir);
  // A copy of the scenario with the duration of the real-time run (its other keys unchanged).
  const std::string text = read_text(scenario);
  const std::regex dur("^duration_s:.*$", std::regex::multiline);
  if (!std::regex_search(text, dur)) {
    r.problem = scenario + " has no top-level duration_s line to override";
    return r;
  }
  char d[64];
  std::snprintf(d, sizeof d, "duration_s: %g", o.realtime_s);
  const std::string copy = o.out_dir + "/" + stem + "_realtime.yaml";
  std::ofstream(copy) << std::regex_replace(text, dur, d);

  const std::string rtt_name = "rtt";
  std::string rtt_uri = "simbus:" + rtt_name;
  std::unique_ptr<bus::SimbusOwner> owner;
  if (!o.bus.empty() && vehicle_label(o) != "vehicle") {
    rtt_uri = o.bus.substr(0, o.bus.find(','));
  } else {
    setenv("HIL_SIMBUS_SCOPE", ("bench-" + std::to_string(getpid())).c_str(), 1);
    owner = std::make_unique<bus::SimbusOwner>(rtt_name);
  }
  r.round_trip_before = bus_round_trip(rtt_uri, o.round_trips, 0);
  Variant v = o.variants.front();
  std::vector<std::string> args = run_args(v, o, copy, r.dir + "/run");
  args.push_back("--realtime");
  Spawned s;
  try {
    s = run_hil(v.hil_exe.empty() ? self_exe() : v.hil_exe, args, r.dir + "/hil.log",
                static_cast<int64_t>(o.realtime_s * 1000) + 120'000);
  } catch (const std::exception& e) {
    r.problem = e.what();
    return r;
  }
  r.round_trip_after = bus_round_trip(rtt_uri, o.round_trips, 0);
  const Json pl = load_json(r.dir + "/run/plant.json");
  if (!at(pl, {"realtime"}).is_object()) {
    const std::string log = read_text(r.dir + "/hil.log");
    r.problem =
        "no real-time report in " + r.dir + "/run/plant.json; hil run said: " + log.substr(0, log.find('\n'));
    return r;
  }
  r.ok = true;
  r.sim_s = num(pl, {"sim_time_s"});
  r.commands = static_cast<uint64_t>(num(pl, {"realtime", "command_latency_us", "count"}));
  r.lat_median_us = num(pl, {"realtime", "command_latency_us", "median"});
  r.lat_p99_us = num(pl, {"realtime", "command_latency_us", "p99"});
  r.lat_max_us = num(pl, {"realtime", "command_latency_us", "max"});
  r.lat_mean_us = num(pl, {"realtime", "command_latency_us", "mean"});
  r.deadline_misses = static_cast<uint64_t>(num(pl, {"realtime", "deadline_misses"}));
  r.steps = static_cast<uint64_t>(num(pl, {"physics_steps"}));
  r.unanswered = static_cast<uint64_t>(num(pl, {"samples_unanswered"}));
  return r;
}

}  // namespace

StackBenchResult run_stack_bench(const StackBenchOptions& o) {
  StackBenchResult res;
  fs::create_directories(o.out_dir);
  for (const std::string& sc : o.scenarios) {
    std::string first_log;
    std::optional<ReplayInput> first_replay;  // the first completed run's trajectory
    int last_plant_cpu = -1;                  // where the last run's hil-plant ran (when pinned)
    for (int k = 0; k < o.runs; ++k) {
      // Variants alternate run by run (A B A B ...), so that a change of the machine's load hits both.
      for (const Variant& v : o.variants) {
        ReplayResult before;
        if (first_replay) {
          const OnCpu on(last_plant_cpu);  // runs are placed alike while the machine is free
          before = replay_physics(*first_replay);
        }
        RunFigures f = one_run(v, o, sc, k);
        f.replay_before = before;
        if (f.plant_cpu_index >= 0) last_plant_cpu = f.plant_cpu_index;
        if (f.ok) {
          if (first_log.empty())
            first_log = f.dir + "/bus.log";
          else
            f.same_bus_log = same_file(first_log, f.dir + "/bus.log");
          if (!first_replay && f.replay.matches) {
            try {
              first_replay = load_replay(f.dir, vehicle_label(o), fs::path(sc).parent_path().string());
            } catch (const std::exception&) {
              // replayed a moment ago, so it loads; if not, runs go on with the replay after only
            }
          }
        }
        if (o.progress)
          std::fprintf(stderr, "  %-20s %-10s run %d: %s loop %.1fx, physics only %.1fx, hil run %.2f s%s\n",
                       f.scenario.c_str(), f.variant.c_str(), k + 1,
                       f.ok ? (f.pass ? "pass" : "FAIL") : "ERROR", f.loop_rtf(), f.physics_only_rtf(),
                       f.total, f.ok ? "" : (" (" + f.problem + ")").c_str());
        res.runs.push_back(std::move(f));
      }
    }
  }
  if (o.realtime_s > 0 && !o.scenarios.empty()) {
    if (o.progress)
      std::fprintf(stderr, "  real time: %.0f s of %s\n", o.realtime_s,
                   fs::path(o.scenarios.front()).stem().string().c_str());
    res.realtime = realtime_run(o, o.scenarios.front());
  }
  return res;
}

}  // namespace hil::harness::bench
