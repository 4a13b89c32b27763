// The stages of `hil run` that start no process: validate, judge, report (run_stages.hpp). prepare,
// start, loop, stop and merge are in run.cpp, beside the processes' supervision.
#include "run_stages.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "hil/bus/can_link.hpp"
#include "hil/input/numbers.hpp"
#include "hil/preset/nodes.hpp"
#include "text_file.hpp"

namespace hil::harness {
namespace {

// The command line's overrides of the scenario. Throws RunRefused.
ScenarioOverrides overrides_of(const RunRequest& req) {
  ScenarioOverrides ov;
  if (req.seed) {
    try {
      ov.seed = input::parse_seed(*req.seed, "--seed");
    } catch (const std::invalid_argument& e) {
      throw RunRefused(e.what());
    }
  }
  if (req.realtime && req.lockstep) throw RunRefused("--realtime and --lockstep exclude each other");
  if (req.realtime) ov.mode = RunMode::kRealtime;
  if (req.lockstep) ov.mode = RunMode::kLockstep;
  if (!req.scenario_dir.empty()) ov.base_dir = req.scenario_dir;
  if (!req.controller.empty()) ov.controller = req.controller;
  if (!req.bus_override.empty()) {
    const auto c = req.bus_override.find(',');
    ov.vehicle_bus = req.bus_override.substr(0, c);
    ov.instrument_bus = c == std::string::npos ? std::string("vehicle") : req.bus_override.substr(c + 1);
  }
  return ov;
}

// --controller-bus against the scenario's buses and controller. Throws RunRefused.
void check_controller_bus(const RunRequest& req, const Scenario& sc) {
  if (req.controller_bus.empty()) return;
  if (bus::socketcan_interface(sc.buses.vehicle).empty())
    throw RunRefused("--controller-bus " + req.controller_bus + ": the vehicle bus (" + sc.buses.vehicle +
                     ") is not a SocketCAN interface");
  if (sc.harness.external_controller)
    throw RunRefused("--controller-bus " + req.controller_bus +
                     ": the controller is external (hil run does not start it); it is on the interface "
                     "it was started on");
}

// The RunOptions of a validated request. Throws RunRefused for --pin.
RunOptions options_of(const RunRequest& req, const Scenario& sc) {
  RunOptions opt;
  opt.controller_bus = req.controller_bus;
  opt.bitrate = req.bitrate;
  opt.out_dir = req.out.empty() ? default_out_dir(sc.name) : req.out;
  opt.plant_exe = req.plant_exe;
  opt.controller_exe = req.controller_exe;
  opt.external_gcs = req.gcs_script;
  opt.child_nice = req.child_nice;
  opt.recorder_poll_us = req.recorder_poll_us;
  opt.spin_us = req.spin_us;
  if (const std::string err = parse_pin(req.pin, opt); !err.empty()) throw RunRefused(err);
  opt.plant_args = req.plant_args;
  opt.controller_args = req.controller_args;
  opt.progress = req.progress;
  return opt;
}

// The first line of a message, without the colon that introduces the lines after it.
std::string first_line(const std::string& s) {
  std::string l = s.substr(0, s.find('\n'));
  if (!l.empty() && l.back() == ':') l.pop_back();
  return l;
}

// When gnuplot could not draw a figure, its messages (pages of them, at times) go to
// DIR/gnuplot.log; the summary keeps one line that names the file.
std::string short_plot_note(const std::string& note, std::size_t drawn, std::size_t figures,
                            const std::string& dir) {
  if (note.empty() || drawn >= figures || note.rfind("gnuplot is not installed", 0) == 0) return note;
  const std::string log = dir + "/gnuplot.log";
  try {
    write_file_atomically(log, note.back() == '\n' ? note : note + "\n");
  } catch (const std::exception& e) {
    return first_line(note).substr(0, 160) + " (" + e.what() + ")";
  }
  return std::to_string(figures - std::min(drawn, figures)) + " of " + std::to_string(figures) +
         " plots not drawn; gnuplot's messages are in " + log;
}

// A failed run's reason in one or two lines on stderr: the first failed run check (the run's end
// when it did not complete) and the first failed expectation.
void print_failure_reason(const Report& rep) {
  std::fflush(stdout);  // after the summary, also through a pipe
  for (const RunCheck& c : rep.checks)
    if (!c.pass) {
      spdlog::error("FAIL: {}: {}", c.name, first_line(c.detail));
      break;
    }
  if (rep.run->before_clock) return;
  for (const auto& v : rep.judgement->verdicts)
    if (!v.pass) {
      spdlog::error("first failed expectation: {}: {}", v.expectation->name, first_line(v.detail));
      break;
    }
}

// The real-time figures of a run in real time, one line of the summary.
void print_realtime_line(const RunFacts& facts) {
  auto get = [&](const char* k) {
    std::string why;
    return lookup_counter(facts, k, why).value_or(-1.0);
  };
  std::printf(
      "  real time: command latency median %.0f us, p99 %.0f us, max %.0f us; %.0f deadline misses in "
      "%.0f "
      "steps; %.0f samples unanswered\n",
      get("plant.realtime.command_latency_us.median"), get("plant.realtime.command_latency_us.p99"),
      get("plant.realtime.command_latency_us.max"), get("plant.realtime.deadline_misses"),
      get("plant.physics_steps"), get("plant.samples_unanswered"));
}

}  // namespace

ValidatedRun validate_run(const RunRequest& req) {
  if (req.recorder_poll_us != -1 && req.recorder_poll_us < 50)
    throw RunRefused("--recorder-poll-us: " + std::to_string(static_cast<long long>(req.recorder_poll_us)) +
                     " is not -1 or in [50, 100000]");
  const ScenarioOverrides ov = overrides_of(req);
  ValidatedRun v;
  try {
    v.scenario = load_scenario(req.file, ov);
    // hil-plant's set-up checks once more with the arguments given here (--plant-arg).
    if (!req.plant_args.empty()) check_plant_setup(v.scenario, req.plant_args);
  } catch (const InputError& e) {
    throw RunRefused(e.what());
  }
  check_controller_bus(req, v.scenario);
  v.options = options_of(req, v.scenario);
  v.quiet = req.quiet;
  v.gcs_script = req.gcs_script;
  return v;
}

Report JudgedRun::report(const Scenario& sc, const RunOutcome& run) const {
  Report rep;
  rep.scenario = &sc;
  rep.run = &run;
  rep.bus = &bus;
  rep.judgement = &judgement;
  rep.accounting = &accounting;
  rep.checks = checks;
  rep.events = events;
  return rep;
}

void judge_run(const Scenario& sc, RunOutcome& run, bool gcs_script, JudgedRun& j) {
  std::string record_note;
  try {
    if (std::filesystem::exists(run.truth_csv)) j.truth = read_truth_csv(run.truth_csv);
  } catch (const std::exception& e) {
    record_note = e.what();
  }
  // From the frames in memory, before they are freed.
  j.accounting =
      account_run(run, sc, sc.harness.controller_node_id(), gcs_script ? preset::kGroundStationNode : -1);
  try {
    const uint8_t ctl = sc.harness.controller_node_id();
    j.decoded = run.frames.empty() ? decode_bus_series(run.bus_log, j.bus, ctl)
                                   : decode_bus_series(run.frames, run.frame_labels, j.bus, ctl);
    std::vector<MergedFrame>().swap(run.frames);
  } catch (const std::exception& e) {
    record_note += (record_note.empty() ? "" : "; ") + std::string(e.what());
  }
  add_derived_series(sc, j.decoded);
  SeriesTable all = j.truth;
  for (const auto& [k, v] : j.decoded) all[k] = v;
  j.facts.emplace(load_run_facts(run, j.bus));
  j.judgement = judge(sc, all, &*j.facts);
  j.checks = run_checks(run, j.bus, sc.harness.expect_end, &j.accounting);
  if (!sc.faults.entries.empty()) j.events = run_events(sc, all, *j.facts);
  if (!record_note.empty()) j.checks.push_back({"record readable", false, record_note});
}

std::string write_run_report(const Report& rep, const JudgedRun& j, const std::string& dir) {
  std::string plot_note;
  // gnuplot draws on another core while the reports are written.
  PendingPlots plots = start_plots(rep, j.truth, j.decoded, dir);
  write_telemetry_csv(j.truth, j.decoded, dir + "/telemetry.csv");
  write_result_json(rep, dir + "/result.json");
  write_junit_xml(rep, dir + "/junit.xml");
  const std::size_t drawn = finish_plots(plots, plot_note).size();
  return short_plot_note(plot_note, drawn, plots.png_paths.size(), dir);
}

void print_run_summary(const Report& rep, const JudgedRun& j, const std::string& dir,
                       const std::string& plot_note, bool quiet) {
  if (quiet) {
    std::printf("%s %s\n", rep.pass() ? "PASS" : "FAIL", rep.scenario->name.c_str());
  } else {
    std::fputs(summary_text(rep, dir).c_str(), stdout);
    // Nothing ran: no real-time figures.
    if (rep.scenario->mode == RunMode::kRealtime && !rep.run->before_clock) print_realtime_line(*j.facts);
    if (!plot_note.empty()) std::printf("  plots: %s\n", plot_note.c_str());
  }
  if (!rep.pass()) print_failure_reason(rep);
}

int run_exit_code(const RunOutcome& run, bool pass) {
  if (run.end == RunEnd::kInterrupted) return 130;
  if (run.before_clock) return 2;  // an external controller that was not there or not usable: nothing ran
  return pass ? 0 : 1;
}

}  // namespace hil::harness
