// hil run SCENARIO: runs one scenario (plant and controller on the scenario's buses), records every
// frame, judges the expectations and writes the run folder. Exit 0 pass, 1 an expectation or a run
// check failed, 2 bad scenario or setup.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <ctime>
#include <filesystem>

#include "bus_accounting.hpp"
#include "evaluate.hpp"
#include "fault_metrics.hpp"
#include "hil/bus/can_link.hpp"
#include "hil/cli/conventions.hpp"
#include "hil/input/cli_numbers.hpp"
#include "hil/input/numbers.hpp"
#include "report.hpp"
#include "run.hpp"
#include "scenario.hpp"
#include "text_file.hpp"
#include "verbs.hpp"

namespace hil::harness {
namespace {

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

}  // namespace

int verb_run(int argc, char** argv) {
  CLI::App app{"Run one scenario: hil-plant and hil-controller on its buses; record, judge, report",
               "hil run"};
  std::string file, out, bus_override, plant_exe, ctl_exe, seed_text;
  bool realtime = false, lockstep = false, quiet = false, gcs_script = false;
  app.add_option("SCENARIO", file, "scenario file (YAML)")->required();
  app.add_option("--out", out, "run folder (default runs/<scenario>-<time>/)");
  app.add_option("--seed", seed_text, "override the scenario's seed (0..18446744073709551615)");
  app.add_option("--bus", bus_override,
                 "override the buses: VEHICLE[,INSTRUMENT], e.g. vcan0,vcan1 (simbus = a private simbus)");
  app.add_flag("--realtime", realtime, "run in real time (override the scenario's mode)");
  app.add_flag("--lockstep", lockstep, "run in lockstep (override the scenario's mode)");
  app.add_flag("-q,--quiet", quiet, "print only the verdict line");
  app.add_option("--plant-exe", plant_exe, "the hil-plant to run (default: next to hil)");
  app.add_option("--controller-exe", ctl_exe, "the hil-controller to run (default: next to hil)");
  std::string controller;
  app.add_option("--controller", controller,
                 "spawn (default: hil run starts hil-controller), or external[=NODE_ID]: use the controller "
                 "already running on the vehicle bus (node 10 unless given; docs/board-in-the-loop.md)");
  app.add_flag("--gcs-script", gcs_script,
               "play the scenario's ground_station list with `hil gcs --script` as a separate process (bus "
               "clock in lockstep, wall clock in real time) instead of the plant's scripted node");
  std::string scenario_dir;
  int child_nice = 0;
  app.add_option(
         "--child-nice", child_nice,
         "lockstep: run hil-plant and hil-controller N nice levels lower, so the recorder keeps up on "
         "busy cores (hil sweep passes 5)")
      ->check(CLI::Range(0, 19));
  app.add_option("--scenario-dir", scenario_dir,
                 "resolve the scenario's relative paths against DIR, not its own folder (hil sweep's runs)");
  int spin_us = -1;
  app.add_option("--spin-us", spin_us,
                 "lockstep on simbus: how long hil-plant and hil-controller busy-wait for each other before "
                 "sleeping [us]; -1 (default) = " +
                     std::to_string(kLockstepSpinUs) +
                     " with 2 or more CPUs, else 0. Results do not depend on it")
      ->check(CLI::Range(-1, 1'000'000));
  int64_t recorder_poll_us = -1;
  app.add_option("--recorder-poll-us", recorder_poll_us,
                 "simbus: the recorder looks for new frames this often while the bus is quiet [us]; -1 "
                 "(default) = " +
                     std::to_string(kDefaultRecorderPollUs) + ", or " +
                     std::to_string(kProcessFaultRecorderPollUs) +
                     " when the scenario has process faults (their timing follows the recorder)")
      ->check(CLI::Range(int64_t{-1}, int64_t{100'000}));
  std::string pin = "auto";
  app.add_option("--pin", pin,
                 "lockstep with a busy-wait: auto (default) = hil-plant and hil-controller each on a CPU of "
                 "its own, two free CPUs reserved machine-wide (none free: not pinned); off; or "
                 "PLANT_CPU,CONTROLLER_CPU");
  std::vector<std::string> plant_args, ctl_args;
  app.add_option("--plant-arg", plant_args,
                 "one more argument for hil-plant (repeatable; --plant-arg=--spin-us=50)");
  app.add_option("--controller-arg", ctl_args, "one more argument for hil-controller (repeatable)");
  std::string controller_bus;
  app.add_option("--controller-bus", controller_bus,
                 "SocketCAN: hil-controller's own interface on the vehicle bus, a second controller wired to "
                 "it (e.g. --bus can0,can2 --controller-bus can1); default: the vehicle bus's interface");
  uint32_t bitrate = RunOptions{}.bitrate;
  app.add_option("--bitrate", bitrate,
                 "SocketCAN: the bit rate every CAN controller of the run must run at, else the run is "
                 "refused before it starts [bit/s]; 0 = any")
      ->default_val(bitrate)
      ->check(CLI::Range(0U, 1'000'000U));
  hil::input::require_decimal_numbers(app);
  cli::add_conventions(app, "hil run");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli::parse_error_exit(app, e);
  }
  if (recorder_poll_us != -1 && recorder_poll_us < 50) {
    spdlog::error("--recorder-poll-us: {} is not -1 or in [50, 100000]",
                  static_cast<long long>(recorder_poll_us));
    return 2;
  }
  ScenarioOverrides ov;
  if (app.count("--seed") > 0) {
    try {
      ov.seed = input::parse_seed(seed_text, "--seed");
    } catch (const std::invalid_argument& e) {
      spdlog::error("{}", e.what());
      return 2;
    }
  }
  if (realtime && lockstep) {
    spdlog::error("--realtime and --lockstep exclude each other");
    return 2;
  }
  if (realtime) ov.mode = RunMode::kRealtime;
  if (lockstep) ov.mode = RunMode::kLockstep;
  if (!scenario_dir.empty()) ov.base_dir = scenario_dir;
  if (!controller.empty()) ov.controller = controller;
  if (!bus_override.empty()) {
    const auto c = bus_override.find(',');
    ov.vehicle_bus = bus_override.substr(0, c);
    ov.instrument_bus = c == std::string::npos ? std::string("vehicle") : bus_override.substr(c + 1);
  }
  Scenario sc;
  try {
    sc = load_scenario(file, ov);
    // hil-plant's set-up checks once more with the arguments given here (--plant-arg).
    if (!plant_args.empty()) check_plant_setup(sc, plant_args);
  } catch (const InputError& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
  if (!controller_bus.empty() && bus::socketcan_interface(sc.buses.vehicle).empty()) {
    spdlog::error("--controller-bus {}: the vehicle bus ({}) is not a SocketCAN interface",
                  controller_bus.c_str(), sc.buses.vehicle.c_str());
    return 2;
  }
  if (!controller_bus.empty() && sc.harness.external_controller) {
    spdlog::error(
        "--controller-bus {}: the controller is external (hil run does not start it); it is on the interface "
        "it was started on",
        controller_bus.c_str());
    return 2;
  }
  RunOptions opt;
  opt.controller_bus = controller_bus;
  opt.bitrate = bitrate;
  opt.out_dir = out.empty() ? default_out_dir(sc.name) : out;
  opt.plant_exe = plant_exe;
  opt.controller_exe = ctl_exe;
  opt.external_gcs = gcs_script;
  opt.child_nice = child_nice;
  opt.recorder_poll_us = recorder_poll_us;
  opt.spin_us = spin_us;
  if (const std::string err = parse_pin(pin, opt); !err.empty()) {
    spdlog::error("{}", err.c_str());
    return 2;
  }
  opt.plant_args = plant_args;
  opt.controller_args = ctl_args;
  opt.progress = !quiet && isatty(STDERR_FILENO) != 0;
  install_interrupt_handlers();
  // A run that cannot set up leaves nothing behind: a folder it created goes again (its processes'
  // messages are on stderr); an earlier run's folder is left as the failed set-up found it.
  std::error_code out_ec;
  const bool out_existed = std::filesystem::exists(opt.out_dir, out_ec);
  RunOutcome run;
  try {
    run = execute_run(sc, opt);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    if (!out_existed) std::filesystem::remove_all(opt.out_dir, out_ec);
    return 2;
  }
  for (const std::string& w : run.link_warnings) spdlog::warn("{}", w.c_str());
  if (run.end == RunEnd::kSetupFailed) {
    spdlog::error("setup failed: {}", run.message.c_str());
    if (!out_existed) std::filesystem::remove_all(opt.out_dir, out_ec);
    return 2;
  }

  // Judge from the record.
  BusLogSummary bus;
  SeriesTable series, decoded;
  std::string record_note;
  try {
    if (std::filesystem::exists(run.truth_csv)) series = read_truth_csv(run.truth_csv);
  } catch (const std::exception& e) {
    record_note = e.what();
  }
  const RunAccounting accounting = account_run(run, sc, 10, gcs_script ? 40 : -1);
  try {
    decoded = run.frames.empty() ? decode_bus_series(run.bus_log, bus)
                                 : decode_bus_series(run.frames, run.frame_labels, bus);
    std::vector<MergedFrame>().swap(run.frames);
  } catch (const std::exception& e) {
    record_note += (record_note.empty() ? "" : "; ") + std::string(e.what());
  }
  add_derived_series(sc, decoded);
  SeriesTable all = series;
  for (const auto& [k, v] : decoded) all[k] = v;
  const RunFacts facts = load_run_facts(run, bus);
  const Judgement j = judge(sc, all, &facts);
  Report rep;
  rep.scenario = &sc;
  rep.run = &run;
  rep.bus = &bus;
  rep.judgement = &j;
  rep.accounting = &accounting;
  rep.checks = run_checks(run, bus, sc.harness.expect_end, &accounting);
  if (!sc.faults.entries.empty()) rep.events = run_events(sc, all, facts);
  if (!record_note.empty()) rep.checks.push_back({"record readable", false, record_note});
  const std::string telemetry = opt.out_dir + "/telemetry.csv";
  std::string plot_note;
  try {
    // gnuplot draws on another core while the reports are written.
    PendingPlots plots = start_plots(rep, series, decoded, opt.out_dir);
    write_telemetry_csv(series, decoded, telemetry);
    write_result_json(rep, opt.out_dir + "/result.json");
    write_junit_xml(rep, opt.out_dir + "/junit.xml");
    const std::size_t drawn = finish_plots(plots, plot_note).size();
    plot_note = short_plot_note(plot_note, drawn, plots.png_paths.size(), opt.out_dir);
  } catch (const std::exception& e) {
    spdlog::error("cannot write the report: {}", e.what());
    return 2;
  }
  if (quiet) {
    std::printf("%s %s\n", rep.pass() ? "PASS" : "FAIL", sc.name.c_str());
  } else {
    std::fputs(summary_text(rep, opt.out_dir).c_str(), stdout);
    if (sc.mode == RunMode::kRealtime && !run.before_clock) {  // nothing ran: no real-time figures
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
    if (!plot_note.empty()) std::printf("  plots: %s\n", plot_note.c_str());
  }
  if (!rep.pass()) print_failure_reason(rep);
  if (run.end == RunEnd::kInterrupted) return 130;
  if (run.before_clock) return 2;  // an external controller that was not there or not usable: nothing ran
  return rep.pass() ? 0 : 1;
}

}  // namespace hil::harness
