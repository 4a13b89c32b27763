// hil run SCENARIO: runs one scenario (plant and controller on the scenario's buses), records every
// frame, judges the expectations and writes the run folder. Exit 0 pass, 1 an expectation or a run
// check failed, 2 bad scenario or setup. The stages (validate, prepare, start, loop, stop, merge,
// judge, report) are run_stages.hpp's.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <optional>

#include "hil/cli/conventions.hpp"
#include "hil/input/cli_numbers.hpp"
#include "run.hpp"
#include "run_stages.hpp"
#include "verbs.hpp"

namespace hil::harness {
namespace {

// execute_run (prepare, start, loop, stop, merge), then judge and report. Returns hil run's exit
// code.
int run_pipeline(const ValidatedRun& v) {
  const Scenario& sc = v.scenario;
  const RunOptions& opt = v.options;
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
  JudgedRun j;
  judge_run(sc, run, v.gcs_script, j);
  const Report rep = j.report(sc, run);
  std::string plot_note;
  try {
    plot_note = write_run_report(rep, j, opt.out_dir);
  } catch (const std::exception& e) {
    spdlog::error("cannot write the report: {}", e.what());
    return 2;
  }
  print_run_summary(rep, j, opt.out_dir, plot_note, v.quiet);
  return run_exit_code(run, rep.pass());
}

}  // namespace

// The option table reads best in one piece; the work after parsing is validate_run and run_pipeline.
int verb_run(int argc, char** argv) {
  CLI::App app{"Run one scenario: hil-plant and hil-controller on its buses; record, judge, report",
               "hil run"};
  RunRequest req;
  std::string seed_text;
  app.add_option("SCENARIO", req.file, "scenario file (YAML)")->required();
  app.add_option("--out", req.out, "run folder (default runs/<scenario>-<time>/)");
  app.add_option("--seed", seed_text, "override the scenario's seed (0..18446744073709551615)");
  app.add_option("--bus", req.bus_override,
                 "override the buses: VEHICLE[,INSTRUMENT], e.g. vcan0,vcan1 (simbus = a private simbus)");
  app.add_flag("--realtime", req.realtime, "run in real time (override the scenario's mode)");
  app.add_flag("--lockstep", req.lockstep, "run in lockstep (override the scenario's mode)");
  app.add_flag("-q,--quiet", req.quiet, "print only the verdict line");
  app.add_option("--plant-exe", req.plant_exe, "the hil-plant to run (default: next to hil)");
  app.add_option("--controller-exe", req.controller_exe, "the hil-controller to run (default: next to hil)");
  app.add_option("--controller", req.controller,
                 "spawn (default: hil run starts hil-controller), or external[=NODE_ID]: use the controller "
                 "already running on the vehicle bus (node 10 unless given; docs/board-in-the-loop.md)");
  app.add_flag("--gcs-script", req.gcs_script,
               "play the scenario's ground_station list with `hil gcs --script` as a separate process (bus "
               "clock in lockstep, wall clock in real time) instead of the plant's scripted node");
  app.add_option(
         "--child-nice", req.child_nice,
         "lockstep: run hil-plant and hil-controller N nice levels lower, so the recorder keeps up on "
         "busy cores (hil sweep passes 5)")
      ->check(CLI::Range(0, 19));
  app.add_option("--scenario-dir", req.scenario_dir,
                 "resolve the scenario's relative paths against DIR, not its own folder (hil sweep's runs)");
  app.add_option("--spin-us", req.spin_us,
                 "lockstep on simbus: how long hil-plant and hil-controller busy-wait for each other before "
                 "sleeping [us]; -1 (default) = " +
                     std::to_string(kLockstepSpinUs) +
                     " with 2 or more CPUs, else 0. Results do not depend on it")
      ->check(CLI::Range(-1, 1'000'000));
  app.add_option("--recorder-poll-us", req.recorder_poll_us,
                 "simbus: the recorder looks for new frames this often while the bus is quiet [us]; -1 "
                 "(default) = " +
                     std::to_string(kDefaultRecorderPollUs) + ", or " +
                     std::to_string(kProcessFaultRecorderPollUs) +
                     " when the scenario has process faults (their timing follows the recorder)")
      ->check(CLI::Range(int64_t{-1}, int64_t{100'000}));
  app.add_option("--pin", req.pin,
                 "lockstep with a busy-wait: auto (default) = hil-plant and hil-controller each on a CPU of "
                 "its own, two free CPUs reserved machine-wide (none free: not pinned); off; or "
                 "PLANT_CPU,CONTROLLER_CPU");
  app.add_option("--plant-arg", req.plant_args,
                 "one more argument for hil-plant (repeatable; --plant-arg=--spin-us=50)");
  app.add_option("--controller-arg", req.controller_args,
                 "one more argument for hil-controller (repeatable)");
  app.add_option("--controller-bus", req.controller_bus,
                 "SocketCAN: hil-controller's own interface on the vehicle bus, a second controller wired to "
                 "it (e.g. --bus can0,can2 --controller-bus can1); default: the vehicle bus's interface");
  app.add_option("--bitrate", req.bitrate,
                 "SocketCAN: the bit rate every CAN controller of the run must run at, else the run is "
                 "refused before it starts [bit/s]; 0 = any")
      ->default_val(req.bitrate)
      ->check(CLI::Range(0U, 1'000'000U));
  hil::input::require_decimal_numbers(app);
  cli::add_conventions(app, "hil run");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli::parse_error_exit(app, e);
  }
  if (app.count("--seed") > 0) req.seed = seed_text;
  req.progress = !req.quiet && isatty(STDERR_FILENO) != 0;
  std::optional<ValidatedRun> v;
  try {
    v.emplace(validate_run(req));
  } catch (const RunRefused& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
  return run_pipeline(*v);
}

}  // namespace hil::harness
