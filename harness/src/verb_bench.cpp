// hil bench: the stack's speed, measured the way a user runs it. Lockstep real-time factor of each
// scenario with the split of its wall time, the physics-only figure of the same trajectory, real-time latency
// against the bare bus round trip, the bus budget and peak memory. See bench/stack_bench.hpp for the method.
// Writes bench.json (every run's figures) in --out; prints the tables docs/performance.md quotes.
#include <spdlog/spdlog.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "bench/stack_bench.hpp"
#include "bus_schedule.hpp"
#include "hil/cli/conventions.hpp"
#include "hil/dronecan/bus_load.hpp"
#include "hil/input/cli_numbers.hpp"
#include "hil/json/json.hpp"
#include "scenario.hpp"
#include "verbs.hpp"

namespace hil::harness {
namespace {

using bench::RunFigures;
using json::Json;

/// The bus budget of one scenario's schedule (`hil bus-load SCENARIO`).
struct ScenarioBudget {
  std::string name;
  double classic = 0;  ///< utilisation on classic CAN at 1 Mbit/s
  double fd = 0;       ///< on CAN FD at 1 Mbit/s nominal, 4 Mbit/s data
};

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown";
}

std::string loadavg() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// Parses "NAME;key=value;..." (keys: hil-exe, plant-exe, controller-exe, plant-arg, controller-arg,
/// run-arg).
bench::Variant parse_variant(const std::string& spec) {
  bench::Variant v;
  std::size_t a = 0;
  bool first = true;
  while (a <= spec.size()) {
    const std::size_t b = std::min(spec.find(';', a), spec.size());
    const std::string part = spec.substr(a, b - a);
    a = b + 1;
    if (first) {
      first = false;
      if (part.empty()) throw CLI::ValidationError("--variant", "needs a name: NAME;key=value;...");
      v.name = part;
      continue;
    }
    if (part.empty()) continue;
    const auto eq = part.find('=');
    const std::string k = part.substr(0, eq), val = eq == std::string::npos ? "" : part.substr(eq + 1);
    if (k == "hil-exe")
      v.hil_exe = val;
    else if (k == "plant-exe")
      v.plant_exe = val;
    else if (k == "controller-exe")
      v.controller_exe = val;
    else if (k == "plant-arg")
      v.plant_args.push_back(val);
    else if (k == "controller-arg")
      v.controller_args.push_back(val);
    else if (k == "run-arg")
      v.run_args.push_back(val);
    else
      throw CLI::ValidationError(
          "--variant",
          "unknown key '" + k + "' (hil-exe, plant-exe, controller-exe, plant-arg, controller-arg, run-arg)");
  }
  return v;
}

// Medians over the completed runs of one scenario and variant.
// A run during which the host took more than this share of the CPU time from this VM (steal) is
// not "quiet": its ratio says more about the host than about the stack.
constexpr double kQuietSteal = 0.01;

struct Summary {
  std::string scenario, variant;
  int runs = 0, passed = 0, identical = 0, replay_matches = 0;
  std::map<std::string, double> m;  // figure name -> median
  int quiet_runs = 0;               // runs with steal < kQuietSteal
  double quiet_ratio = 0;           // their median ratio (0: none)
};

Summary summarise(const std::vector<const RunFigures*>& rs) {
  Summary s;
  s.scenario = rs.front()->scenario;
  s.variant = rs.front()->variant;
  std::map<std::string, std::vector<double>> v;
  std::vector<double> quiet;
  for (const RunFigures* r : rs) {
    ++s.runs;
    if (!r->ok) continue;
    s.passed += r->pass;
    s.identical += r->same_bus_log;
    s.replay_matches += r->replay.matches;
    const double per = r->sim_s > 0 ? 1e3 / r->sim_s : 0;  // seconds -> ms per simulated second
    v["sim_s"].push_back(r->sim_s);
    v["loop_rtf"].push_back(r->loop_rtf());
    v["total_rtf"].push_back(r->total_rtf());
    const double phys = r->physics_only_rtf();  // mean of the replays before and after the run
    v["physics_only_rtf"].push_back(phys);
    v["physics_only_cpu_rtf"].push_back(r->physics_only_rtf(true));
    v["ratio"].push_back(phys > 0 ? r->loop_rtf() / phys : 0);
    v["steal_pct"].push_back(100 * r->steal);
    if (r->steal < kQuietSteal && phys > 0) quiet.push_back(r->loop_rtf() / phys);
    v["total_ratio"].push_back(phys > 0 ? r->total_rtf() / phys : 0);
    v["physics_only_ms"].push_back(r->physics_only_s() * per);
    v["physics_ms"].push_back(r->physics * per);
    v["nodes_ms"].push_back(r->nodes * per);
    v["telemetry_ms"].push_back(r->telemetry * per);
    v["wait_ms"].push_back(r->wait * per);
    v["loop_other_ms"].push_back((r->loop - r->physics - r->nodes - r->telemetry - r->wait) * per);
    v["loop_ms"].push_back(r->loop * per);
    v["setup_ms"].push_back(r->plant_ready * per);
    v["controller_start_ms"].push_back(r->controller_start * per);
    v["truth_ms"].push_back(r->truth * per);
    v["stop_ms"].push_back(r->stop * per);
    v["merge_ms"].push_back(r->merge * per);
    v["judge_ms"].push_back(r->judge * per);
    v["harness_other_ms"].push_back(
        (r->execute - r->plant_ready - r->controller_start - r->loop - r->truth - r->stop - r->merge) * per);
    v["total_ms"].push_back(r->total * per);
    v["controller_busy_ms"].push_back(r->controller_busy * per);
    v["controller_cpu_ms"].push_back(r->controller_cpu * per);
    v["plant_cpu_ms"].push_back(r->plant_cpu * per);
    v["recorder_cpu_ms"].push_back(r->recorder_cpu * per);
    v["hil_cpu_ms"].push_back(r->hil_cpu * per);
    v["controller_cycle_us"].push_back(r->controller_cycle_us);
    v["lockstep_waits_per_s"].push_back(static_cast<double>(r->lockstep_waits) / std::max(r->sim_s, 1e-9));
    const double cyc = std::max<double>(1.0, static_cast<double>(r->cycles));
    v["plant_waits_per_cycle"].push_back(static_cast<double>(r->plant_waits) / cyc);
    v["plant_spin_hits_per_cycle"].push_back(static_cast<double>(r->plant_spin_hits) / cyc);
    v["plant_sleeps_per_cycle"].push_back(static_cast<double>(r->plant_sleeps) / cyc);
    v["plant_wakeups_per_cycle"].push_back(static_cast<double>(r->plant_wakeups) / cyc);
    v["ctl_waits_per_cycle"].push_back(static_cast<double>(r->ctl_waits) / cyc);
    v["ctl_spin_hits_per_cycle"].push_back(static_cast<double>(r->ctl_spin_hits) / cyc);
    v["ctl_sleeps_per_cycle"].push_back(static_cast<double>(r->ctl_sleeps) / cyc);
    v["ctl_wakeups_per_cycle"].push_back(static_cast<double>(r->ctl_wakeups) / cyc);
    v["plant_rss_MiB"].push_back(static_cast<double>(r->plant_rss_kB) / 1024);
    v["controller_rss_MiB"].push_back(static_cast<double>(r->controller_rss_kB) / 1024);
    v["hil_rss_MiB"].push_back(static_cast<double>(r->hil_rss_kB) / 1024);
  }
  for (auto& [k, xs] : v) s.m[k] = median(xs);
  s.quiet_runs = static_cast<int>(quiet.size());
  s.quiet_ratio = median(quiet);
  return s;
}

void print_tables(const std::vector<Summary>& sums) {
  std::printf("\nlockstep real-time factor (simulated s per wall s; medians over runs)\n");
  std::printf("%-20s %-10s %5s %7s %9s %9s %6s %9s %7s %10s %8s %6s %13s\n", "scenario", "variant", "runs",
              "loop", "physics", "(by CPU)", "ratio", "hil run", "ratio", "identical", "replay", "steal",
              "quiet: ratio");
  for (const Summary& s : sums) {
    char quiet[32] = "none";
    if (s.quiet_runs > 0) std::snprintf(quiet, sizeof quiet, "%.3f (%d)", s.quiet_ratio, s.quiet_runs);
    std::printf(
        "%-20s %-10s %2d/%-2d %6.1fx %8.1fx %8.1fx %6.3f %8.1fx %7.3f %6d/%-3d %5d/%-2d %5.1f%% %13s\n",
        s.scenario.c_str(), s.variant.c_str(), s.passed, s.runs, s.m.at("loop_rtf"),
        s.m.at("physics_only_rtf"), s.m.at("physics_only_cpu_rtf"), s.m.at("ratio"), s.m.at("total_rtf"),
        s.m.at("total_ratio"), s.identical, s.runs, s.replay_matches, s.runs, s.m.at("steal_pct"), quiet);
  }
  std::printf(
      "  loop: hil-plant's lockstep loop with hil-controller, bus and recorder running; physics: the same\n"
      "  trajectory replayed into a Plant in-process (no bus) on hil-plant's CPU, the mean of a replay\n"
      "  just before and one right after the run (after only for the first run); hil run: the whole\n"
      "  command, start to exit;\n"
      "  identical: bus.log byte-identical to the first run; replay: replayed final state == the run's;\n"
      "  steal: CPU time the host took from this VM during a run (median); quiet: the median ratio of\n"
      "  the runs with steal under 1%% (how many).\n");
  std::printf("\nsplit of the wall time, ms per simulated second (medians)\n");
  std::printf("%-20s %-10s | %7s %6s %6s %6s %6s = %6s | %6s %6s %6s %6s %6s %6s %6s = %7s\n", "scenario",
              "variant", "physics", "nodes", "telem", "wait", "other", "loop", "setup", "ctlup", "truth",
              "stop", "merge", "judge", "misc", "hil run");
  for (const Summary& s : sums)
    std::printf(
        "%-20s %-10s | %7.2f %6.2f %6.2f %6.2f %6.2f = %6.2f | %6.2f %6.2f %6.2f %6.2f %6.2f %6.2f %6.2f = "
        "%7.2f\n",
        s.scenario.c_str(), s.variant.c_str(), s.m.at("physics_ms"), s.m.at("nodes_ms"),
        s.m.at("telemetry_ms"), s.m.at("wait_ms"), s.m.at("loop_other_ms"), s.m.at("loop_ms"),
        s.m.at("setup_ms"), s.m.at("controller_start_ms"), s.m.at("truth_ms"), s.m.at("stop_ms"),
        s.m.at("merge_ms"), s.m.at("judge_ms"), s.m.at("harness_other_ms"), s.m.at("total_ms"));
  std::printf(
      "  loop = physics (Plant::step) + nodes (encode, send, wake the controller) + telem (truth rows\n"
      "  stored) + wait (for the controller's RawCommand) + other; setup = buses, recorder, hil-plant up;\n"
      "  ctlup = hil-controller start-up; truth = hil-plant writing truth.csv's text after its loop;\n"
      "  judge = decode, judge, reports, plots.\n");
  std::printf("\nconcurrent with the loop: CPU ms per simulated second; peak RSS (medians)\n");
  std::printf("%-20s %-10s | %8s %8s %9s %8s %9s %9s | %9s %9s %9s\n", "scenario", "variant", "ctl busy",
              "ctl cpu", "cycle/us", "plant", "recorder", "hil (all)", "plant MiB", "ctl MiB", "hil MiB");
  for (const Summary& s : sums)
    std::printf("%-20s %-10s | %8.2f %8.2f %9.2f %8.2f %9.2f %9.2f | %9.1f %9.1f %9.1f\n", s.scenario.c_str(),
                s.variant.c_str(), s.m.at("controller_busy_ms"), s.m.at("controller_cpu_ms"),
                s.m.at("controller_cycle_us"), s.m.at("plant_cpu_ms"), s.m.at("recorder_cpu_ms"),
                s.m.at("hil_cpu_ms"), s.m.at("plant_rss_MiB"), s.m.at("controller_rss_MiB"),
                s.m.at("hil_rss_MiB"));
  std::printf(
      "  ctl busy: hil-controller's sampled compute time (decode, control, encode, send); ctl cpu: its\n"
      "  whole CPU time (with waiting and spinning); recorder: the recorder threads; hil (all): the hil\n"
      "  run process (recorder, supervision, judging, plots).\n");
  std::printf(
      "\nhandoffs per control cycle (medians): waits, of them ended while spinning, futex sleeps; "
      "futex wake-ups made\n");
  std::printf("%-20s %-10s | %-30s | %-30s\n", "scenario", "variant", "hil-plant wait spin sleep wake",
              "hil-controller wait spin sleep wake");
  for (const Summary& s : sums)
    std::printf("%-20s %-10s | %7.3f %7.3f %7.3f %6.3f | %7.3f %7.3f %7.3f %6.3f\n", s.scenario.c_str(),
                s.variant.c_str(), s.m.at("plant_waits_per_cycle"), s.m.at("plant_spin_hits_per_cycle"),
                s.m.at("plant_sleeps_per_cycle"), s.m.at("plant_wakeups_per_cycle"),
                s.m.at("ctl_waits_per_cycle"), s.m.at("ctl_spin_hits_per_cycle"),
                s.m.at("ctl_sleeps_per_cycle"), s.m.at("ctl_wakeups_per_cycle"));
}

Json json_summary(const Summary& s) {
  Json j = Json::object();
  j["scenario"] = s.scenario;
  j["variant"] = s.variant;
  j["runs"] = s.runs;
  j["passed"] = s.passed;
  j["bus_log_identical"] = s.identical;
  j["replay_matches"] = s.replay_matches;
  Json& m = j["medians"] = Json::object();
  for (const auto& [k, v] : s.m) m[k] = v;
  return j;
}

Json json_run(const RunFigures& r) {
  Json j = Json::object();
  j["scenario"] = r.scenario;
  j["variant"] = r.variant;
  j["index"] = r.index;
  j["dir"] = r.dir;
  j["ok"] = r.ok;
  j["pass"] = r.pass;
  j["problem"] = r.problem;
  j["steal"] = r.steal;
  j["sim_s"] = r.sim_s;
  j["loop_rtf"] = r.loop_rtf();
  j["total_rtf"] = r.total_rtf();
  j["total_s"] = r.total;
  j["execute_s"] = r.execute;
  j["setup_s"] = r.plant_ready;
  j["controller_start_s"] = r.controller_start;
  j["loop_s"] = r.loop;
  j["truth_s"] = r.truth;
  j["stop_s"] = r.stop;
  j["merge_s"] = r.merge;
  j["judge_s"] = r.judge;
  j["physics_s"] = r.physics;
  j["nodes_s"] = r.nodes;
  j["telemetry_s"] = r.telemetry;
  j["wait_s"] = r.wait;
  j["lockstep_waits"] = r.lockstep_waits;
  j["cycles"] = r.cycles;
  j["controller_busy_s"] = r.controller_busy;
  j["controller_cycle_us"] = r.controller_cycle_us;
  j["controller_cpu_s"] = r.controller_cpu;
  j["plant_cpu_s"] = r.plant_cpu;
  j["recorder_cpu_s"] = r.recorder_cpu;
  j["hil_cpu_s"] = r.hil_cpu;
  j["plant_rss_kB"] = static_cast<int64_t>(r.plant_rss_kB);
  j["controller_rss_kB"] = static_cast<int64_t>(r.controller_rss_kB);
  j["hil_rss_kB"] = static_cast<int64_t>(r.hil_rss_kB);
  j["same_bus_log"] = r.same_bus_log;
  Json& po = j["physics_only"] = Json::object();
  po["wall_s"] = r.physics_only_s();
  po["cpu_s"] = r.physics_only_s(true);
  po["rtf"] = r.physics_only_rtf();
  po["cpu"] = static_cast<int64_t>(r.replay_cpu);
  Json& after = po["after"] = Json::object();
  after["wall_s"] = r.replay.wall_s;
  after["cpu_s"] = r.replay.cpu_s;
  after["steps"] = r.replay.steps;
  after["rtf"] = r.replay.rtf();
  after["matches_run"] = r.replay.matches;
  after["mismatch"] = r.replay.mismatch;
  Json& before = po["before"] = Json::object();
  before["wall_s"] = r.replay_before.wall_s;
  before["cpu_s"] = r.replay_before.cpu_s;
  before["steps"] = r.replay_before.steps;
  before["rtf"] = r.replay_before.rtf();
  return j;
}

Json json_round_trip(const bench::RoundTripStats& rtt) {
  Json j = Json::object();
  j["count"] = rtt.count;
  j["p50_us"] = rtt.p50_us;
  j["p99_us"] = rtt.p99_us;
  j["max_us"] = rtt.max_us;
  j["mean_us"] = rtt.mean_us;
  j["error"] = rtt.error;
  return j;
}

// The defaults of the scenarios and variants; false after saying why the options cannot be run.
bool complete_options(bench::StackBenchOptions& o) {
  if (o.variants.empty()) o.variants.emplace_back();
  std::set<std::string> names;
  for (const auto& v : o.variants)
    if (!names.insert(v.name).second) {
      spdlog::error("variant name '{}' used twice", v.name.c_str());
      return false;
    }
  if (o.scenarios.empty())
    o.scenarios = {"scenarios/fig8_wall_contact.yaml", "scenarios/fig9_human_push.yaml"};
  for (const auto& s : o.scenarios)
    if (access(s.c_str(), R_OK) != 0) {
      spdlog::error("cannot read scenario {}", s.c_str());
      return false;
    }
  return true;
}

// The bus budget of each scenario's own configuration (its world's rates, its controller parameters);
// false, with the loader's error logged, if a scenario does not load.
bool scenario_budgets(const bench::StackBenchOptions& o, std::vector<ScenarioBudget>& budgets) {
  using namespace hil::dronecan;
  try {
    for (const auto& f : o.scenarios) {
      const VehicleRates rates = vehicle_rates(load_scenario(f));
      budgets.push_back({std::filesystem::path(f).stem().string(),
                         compute_load(vehicle_schedule(rates, Transport::kClassic), Transport::kClassic,
                                      BusTiming{1'000'000, 0})
                             .utilisation,
                         compute_load(vehicle_schedule(rates, Transport::kFd), Transport::kFd,
                                      BusTiming{1'000'000, 4'000'000})
                             .utilisation});
    }
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return false;
  }
  return true;
}

// One summary per scenario and variant that has runs, in the options' order.
std::vector<Summary> summaries_of(const bench::StackBenchOptions& o, const bench::StackBenchResult& res) {
  std::vector<Summary> sums;
  for (const auto& sc : o.scenarios)
    for (const auto& v : o.variants) {
      std::vector<const RunFigures*> rs;
      for (const auto& r : res.runs)
        if (r.variant == v.name && r.scenario == std::filesystem::path(sc).stem().string()) rs.push_back(&r);
      if (!rs.empty()) sums.push_back(summarise(rs));
    }
  return sums;
}

// The real-time run's figures; false when it failed.
bool print_realtime(const bench::StackBenchOptions& o, const bench::RealtimeFigures& rt) {
  std::printf("\nreal time, %.0f s of %s at default rates\n", o.realtime_s,
              std::filesystem::path(o.scenarios.front()).stem().string().c_str());
  if (!rt.ok) {
    std::printf("  failed: %s\n", rt.problem.c_str());
    return false;
  }
  std::printf(
      "  sample-to-command latency: median %.0f us, p99 %.0f us, max %.0f us (mean %.1f, %llu "
      "commands)\n",
      rt.lat_median_us, rt.lat_p99_us, rt.lat_max_us, rt.lat_mean_us,
      static_cast<unsigned long long>(rt.commands));
  std::printf("  deadline misses %llu of %llu steps; samples unanswered before the next %llu\n",
              static_cast<unsigned long long>(rt.deadline_misses), static_cast<unsigned long long>(rt.steps),
              static_cast<unsigned long long>(rt.unanswered));
  for (const auto* rtt : {&rt.round_trip_before, &rt.round_trip_after})
    std::printf("  bare bus round trip (%s): p50 %.1f us, p99 %.1f us, max %.0f us over %llu%s\n",
                rtt == &rt.round_trip_before ? "before" : "after", rtt->p50_us, rtt->p99_us, rtt->max_us,
                static_cast<unsigned long long>(rtt->count),
                rtt->error.empty() ? "" : (" (" + rtt->error + ")").c_str());
  return true;
}

}  // namespace

// The option table and bench.json's writer (its keys in order) read best in one piece; the checks,
// the summaries and the printed real-time figures are complete_options, summaries_of and
// print_realtime.
int verb_bench(int argc, char** argv) {
  CLI::App app{
      "The whole stack's speed: lockstep real-time factor with its split, physics-only figure of the\n"
      "same trajectory, real-time latency against the bare bus round trip, bus budget, peak RSS.",
      "hil bench"};
  bench::StackBenchOptions o;
  std::vector<std::string> variants;
  bool quiet = false;
  app.add_option("SCENARIO", o.scenarios,
                 "scenario files (default: scenarios/fig8_wall_contact.yaml and fig9)");
  app.add_option("--runs", o.runs, "lockstep runs per scenario and variant (medians are quoted)")
      ->check(CLI::Range(1, 1000));
  app.add_option("--out", o.out_dir, "folder for the runs and bench.json");
  app.add_option("--bus", o.bus, "buses for `hil run --bus` (e.g. vcan0,vcan1); default a private simbus");
  app.add_option("--realtime-s", o.realtime_s, "length of the real-time run of the first scenario (0 = none)")
      ->check(CLI::Range(0.0, 3600.0));
  app.add_option("--round-trips", o.round_trips, "bare bus round trips measured around the real-time run")
      ->check(CLI::Range(uint64_t{100}, uint64_t{10'000'000}));
  app.add_option(
      "--variant", variants,
      "NAME;key=value;... (keys hil-exe, plant-exe, controller-exe, plant-arg, controller-arg, run-arg; "
      "repeatable: variants alternate run by run)");
  app.add_flag("-q,--quiet", quiet, "no progress lines");
  hil::input::require_decimal_numbers(app);
  cli::add_conventions(app, "hil bench");
  try {
    app.parse(argc, argv);
    for (const auto& s : variants) o.variants.push_back(parse_variant(s));
  } catch (const CLI::ParseError& e) {
    return cli::parse_error_exit(app, e);
  }
  if (!complete_options(o)) return 2;
  std::vector<ScenarioBudget> budgets;
  if (!scenario_budgets(o, budgets)) return 2;
  o.progress = !quiet;

  utsname u{};
  uname(&u);
  const long ncpu = sysconf(_SC_NPROCESSORS_ONLN);
  const std::string load0 = loadavg();
  std::printf("machine: %ld CPUs, %s, %s %s; load average at start %s\n", ncpu, cpu_model().c_str(),
              u.sysname, u.release, load0.c_str());
  const auto cpu0 = bench::steal_and_total();
  const bench::StackBenchResult res = bench::run_stack_bench(o);
  const auto cpu1 = bench::steal_and_total();
  const double steal =
      cpu1.second > cpu0.second ? (cpu1.first - cpu0.first) / (cpu1.second - cpu0.second) : 0.0;
  const std::string load1 = loadavg();

  const std::vector<Summary> sums = summaries_of(o, res);
  print_tables(sums);
  bool all_ok = true;
  for (const auto& r : res.runs) all_ok = all_ok && r.ok && r.same_bus_log && r.replay.matches;

  if (res.realtime && !print_realtime(o, *res.realtime)) all_ok = false;

  using namespace hil::dronecan;
  std::printf(
      "\nbus budget of each scenario's schedule (worst-case stuffing; `hil bus-load SCENARIO`; budget "
      "%.0f%%):\n",
      100 * kVehicleBusBudget);
  for (const ScenarioBudget& b : budgets)
    std::printf("  %s: classic 1 Mbit/s %.1f%%, CAN FD 1/4 Mbit/s %.1f%%\n", b.name.c_str(), 100 * b.classic,
                100 * b.fd);
  std::printf("load average at the end %s; host steal during the bench %.1f%% of CPU time%s\n", load1.c_str(),
              100 * steal, steal > 0.02 ? " (the host took CPU time from this VM: figures vary more)" : "");

  Json j = Json::object();
  Json& machine = j["machine"] = Json::object();
  machine["cpus"] = static_cast<int64_t>(ncpu);
  machine["cpu_model"] = cpu_model();
  machine["steal_fraction"] = steal;
  machine["kernel"] = std::string(u.sysname) + " " + u.release;
  machine["load_start"] = load0;
  machine["load_end"] = load1;
  Json& summaries = j["summaries"] = Json::array();
  for (const auto& s : sums) summaries.push_back(json_summary(s));
  Json& runs = j["runs"] = Json::array();
  for (const auto& r : res.runs) runs.push_back(json_run(r));
  if (res.realtime) {
    const auto& rt = *res.realtime;
    Json& o_rt = j["realtime"] = Json::object();
    o_rt["ok"] = rt.ok;
    o_rt["problem"] = rt.problem;
    o_rt["sim_s"] = rt.sim_s;
    o_rt["commands"] = rt.commands;
    o_rt["latency_median_us"] = rt.lat_median_us;
    o_rt["latency_p99_us"] = rt.lat_p99_us;
    o_rt["latency_max_us"] = rt.lat_max_us;
    o_rt["latency_mean_us"] = rt.lat_mean_us;
    o_rt["deadline_misses"] = rt.deadline_misses;
    o_rt["steps"] = rt.steps;
    o_rt["samples_unanswered"] = rt.unanswered;
    o_rt["round_trip_before"] = json_round_trip(rt.round_trip_before);
    o_rt["round_trip_after"] = json_round_trip(rt.round_trip_after);
  }
  Json scenarios = Json::array();
  for (const ScenarioBudget& b : budgets)
    scenarios.push_back(Json::object(
        {{"scenario", b.name}, {"classic_1M_utilisation", b.classic}, {"fd_1M_4M_utilisation", b.fd}}));
  j["bus_budget"] = Json::object({{"budget", kVehicleBusBudget}, {"scenarios", std::move(scenarios)}});
  const std::string json_path = o.out_dir + "/bench.json";
  json::integral_numbers(j);  // whole doubles as integers ("%g")
  std::ofstream(json_path) << json::text(j);
  std::printf("figures of every run: %s\n", json_path.c_str());
  if (!all_ok)
    std::printf("NOTE: some runs failed, differed from the first run, or did not replay exactly\n");
  return all_ok ? 0 : 1;
}

}  // namespace hil::harness
