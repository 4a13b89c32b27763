#include "run.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string_view>

#include "bus_accounting.hpp"
#include "external.hpp"
#include "hil/bus/can_link.hpp"
#include "hil/bus/candump.hpp"
#include "hil/bus/cpu_affinity.hpp"
#include "hil/bus/simbus.hpp"
#include "hil/input/input_file.hpp"
#include "hil/plant_app/nodes.hpp"
#include "hil/plant_app/telemetry.hpp"
#include "text_file.hpp"

namespace hil::harness {
namespace {

namespace fs = std::filesystem;

std::atomic<int> g_interrupt{0};

void on_signal(int sig) {
  g_interrupt.store(sig);
}

bool is_private_simbus(const std::string& spec) {
  return spec == "simbus";
}

// True when `args` sets the option `name` (as "NAME VALUE" or "NAME=VALUE").
bool has_option(const std::vector<std::string>& args, const std::string& name) {
  for (const std::string& a : args)
    if (a == name || a.rfind(name + "=", 0) == 0) return true;
  return false;
}

// The busy-wait of both processes in lockstep (RunOptions::spin_us), or -1: leave them their own
// default (real time, or a SocketCAN bus, where the simbus spin does not apply). Spinning is what
// keeps the plant and the controller on two CPUs: when both sleep on the futex at every handoff,
// the scheduler wakes each onto the other's CPU and every cycle pays two wake-ups
// (docs/performance.md, "The defaults and why": about 3x the loop's wall time on 2 cores).
int lockstep_spin_us(const Scenario& sc, const RunOptions& opt) {
  if (sc.mode != RunMode::kLockstep || !is_private_simbus(sc.buses.vehicle)) return -1;
  if (opt.spin_us >= 0) return opt.spin_us;
  return available_cores() >= 2 ? kLockstepSpinUs : 0;
}

// Where hil-plant and hil-controller run (RunOptions::pin): fills out.plant_cpu, controller_cpu
// and placement; a reservation (auto) goes to `held` and lasts as long as the run.
void place_processes(const RunOptions& opt, int spin, RunOutcome& out, bus::CpuReservation& held) {
  const bool user_plant = has_option(opt.plant_args, "--cpu");
  const bool user_ctl = has_option(opt.controller_args, "--cpu");
  if (opt.pin == RunOptions::Pin::kOff) {
    out.placement = "not pinned (--pin off)";
    return;
  }
  if (opt.pin == RunOptions::Pin::kExplicit) {
    if (!user_plant) out.plant_cpu = opt.pin_plant;
    if (!user_ctl) out.controller_cpu = opt.pin_controller;
    out.placement = "pinned as asked (--pin " + std::to_string(opt.pin_plant) + "," +
                    std::to_string(opt.pin_controller) + ")";
    return;
  }
  if (spin <= 0) {
    out.placement = "not pinned: no busy-wait (spin 0, real time or a SocketCAN bus)";
    return;
  }
  if (user_plant || user_ctl) {
    out.placement = "not pinned: --cpu given in --plant-arg/--controller-arg";
    return;
  }
  // From the highest CPU down: CPU 0 usually takes more of the machine's interrupts.
  std::vector<int> cpus = bus::allowed_cpus();
  std::reverse(cpus.begin(), cpus.end());
  held = bus::CpuReservation::take(2, cpus);
  if (held.empty()) {
    out.placement = "not pinned: fewer than 2 of CPUs " + bus::cpu_list_text(bus::allowed_cpus()) +
                    " free (other runs hold them)";
    return;
  }
  out.plant_cpu = held.cpus()[0];
  out.controller_cpu = held.cpus()[1];
  out.placement = "pinned to reserved CPUs (plant " + std::to_string(out.plant_cpu) + ", controller " +
                  std::to_string(out.controller_cpu) + ")";
}

std::string unique_scope() {
  std::random_device rd;
  char buf[64];
  std::snprintf(buf, sizeof buf, "run-%d-%08x", static_cast<int>(getpid()), rd());
  return buf;
}

/// Records the push CSV files the scenario names in the run folder, as pushes-<i>.csv (hil-plant
/// reads them where the scenario names them, through --world-dir). The names are fixed: nothing a
/// scenario says decides where the run writes.
void record_push_files(const Scenario& sc, const std::string& out_dir) {
  const YAML::Node root = load_yaml_text(sc.world_text, sc.file);
  if (!root["pushes"] || !root["pushes"].IsSequence()) return;
  std::size_t i = 0;
  for (const auto& p : root["pushes"]) {
    const std::size_t k = i++;
    if (!p.IsMap() || !p["csv"] || !p["csv"].IsScalar()) continue;
    const fs::path rel = p["csv"].Scalar();
    const fs::path src = rel.is_absolute() ? rel : fs::path(sc.dir) / rel;
    const std::string dst = out_dir + "/pushes-" + std::to_string(k) + ".csv";
    if (!path_is_inside(out_dir, dst))
      throw std::runtime_error(dst + " resolves outside the run folder " + out_dir);
    write_file_atomically(dst, input::read_input_file(src.string(), input::kCsvFileMaxBytes, "push CSV"));
  }
}

std::string tail_of(const std::string& path, std::size_t max_lines) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  std::string l;
  while (std::getline(in, l)) {
    lines.push_back(l);
    if (lines.size() > max_lines) lines.erase(lines.begin());
  }
  std::string out;
  for (const auto& x : lines) out += "    | " + x + "\n";
  return out;
}

std::string fmt_t(int64_t us) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f s", static_cast<double>(us) / 1e6);
  return b;
}

/// Waits up to timeout_ms for a line on fd (the child's ready signal). False on EOF or timeout.
bool wait_ready(int fd, int timeout_ms, const Child& child) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  std::string got;
  while (std::chrono::steady_clock::now() < deadline && g_interrupt.load() == 0) {
    pollfd p{fd, POLLIN, 0};
    const int r = ::poll(&p, 1, 20);
    if (r > 0) {
      char buf[64];
      const ssize_t n = ::read(fd, buf, sizeof buf);
      if (n <= 0) return false;
      got.append(buf, static_cast<std::size_t>(n));
      if (got.find('\n') != std::string::npos) return true;
    }
    if (!child.running()) return false;
  }
  return false;
}

}  // namespace

RunEnd external_end(ExternalEnd e) {
  switch (e) {
    case ExternalEnd::kOk: return RunEnd::kCompleted;
    case ExternalEnd::kMissing: return RunEnd::kControllerMissing;
    case ExternalEnd::kMismatch: return RunEnd::kControllerMismatch;
    case ExternalEnd::kRefused: return RunEnd::kControllerRefused;
    case ExternalEnd::kRestarted: return RunEnd::kControllerRestarted;
    case ExternalEnd::kNotAnswering: return RunEnd::kControllerNotAnswering;
  }
  return RunEnd::kSetupFailed;
}

bool is_run_file_name(const std::string& name) {
  static constexpr std::string_view kFixed[] = {
      kRunFolderMarker, "world.yaml", "params.yaml",     "faults.yaml",   "plant.log",      "controller.log",
      "gcs.log",        "plant.json", "controller.json", "truth.csv",     "truth.csv.rows", "bus.log",
      "result.json",    "junit.xml",  "telemetry.csv",   "positions.png", "forces.png"};
  const std::string_view n = name;
  const std::string_view base =
      n.size() > 4 && n.substr(n.size() - 4) == ".tmp" ? n.substr(0, n.size() - 4) : n;
  for (std::string_view f : kFixed)
    if (base == f) return true;
  auto between = [&](std::string_view pre, std::string_view post) {
    return base.size() > pre.size() + post.size() && base.substr(0, pre.size()) == pre &&
           base.substr(base.size() - post.size()) == post;
  };
  return between("pushes-", ".csv") || between("bus-", ".rec");
}

void prepare_run_folder(const std::string& out_dir) {
  std::error_code ec;
  const fs::path dir(out_dir);
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec))
      throw std::runtime_error("--out " + out_dir + ": exists and is not a folder");
    // An earlier run's folder (the marker) is this run's to rewrite. Any other folder is used only
    // if none of the files a run writes is there already: a run never overwrites a file it did not
    // create (a caller's own files, e.g. hil sweep's sweep_run.json, are left alone).
    if (!fs::exists(dir / kRunFolderMarker, ec))
      for (const auto& e : fs::directory_iterator(dir, ec))
        if (is_run_file_name(e.path().filename().string()))
          throw std::runtime_error("--out " + out_dir + ": holds " + e.path().filename().string() +
                                   " but is not a run folder (no " + std::string(kRunFolderMarker) +
                                   "); a run does not overwrite files it did not create: give a new folder");
  } else {
    fs::create_directories(dir, ec);
    if (ec) throw std::runtime_error("--out " + out_dir + ": cannot create the folder: " + ec.message());
  }
  write_file_atomically((dir / kRunFolderMarker).string(), "a run folder of hil run\n");
}

bool path_is_inside(const std::string& folder, const std::string& path) {
  std::error_code ec1, ec2;
  const fs::path f = fs::weakly_canonical(fs::absolute(folder), ec1);
  const fs::path p = fs::weakly_canonical(fs::absolute(path), ec2);
  if (ec1 || ec2) return false;
  auto fi = f.begin(), pi = p.begin();
  for (; fi != f.end(); ++fi, ++pi) {
    if (fi->empty()) continue;  // a trailing separator
    if (pi == p.end() || *fi != *pi) return false;
  }
  return true;
}

const char* to_string(RunEnd e) {
  switch (e) {
    case RunEnd::kCompleted: return "completed";
    case RunEnd::kControllerStalled: return "controller stalled";
    case RunEnd::kControllerDied: return "controller died";
    case RunEnd::kPlantFailed: return "plant failed";
    case RunEnd::kHung: return "hung";
    case RunEnd::kWallTimeout: return "wall-clock timeout";
    case RunEnd::kInterrupted: return "interrupted";
    case RunEnd::kSetupFailed: return "setup failed";
    case RunEnd::kControllerMissing: return "controller missing";
    case RunEnd::kControllerMismatch: return "controller mismatch";
    case RunEnd::kControllerRefused: return "controller refused";
    case RunEnd::kControllerRestarted: return "controller restarted";
    case RunEnd::kControllerNotAnswering: return "controller not answering";
  }
  return "?";
}

void install_interrupt_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

RunOutcome execute_run(const Scenario& sc, const RunOptions& opt) {
  const auto wall_start = std::chrono::steady_clock::now();
  RunOutcome out;
  out.plant.name = "hil-plant";
  out.controller.name = "hil-controller";
  prepare_run_folder(opt.out_dir);
  const std::string dir = opt.out_dir;

  // Programs.
  const std::string plant_exe = opt.plant_exe.empty() ? find_program("hil-plant", "plant") : opt.plant_exe;
  // An external controller runs already (external.hpp): nothing to start, a link to it instead.
  const bool external = sc.harness.external_controller;
  const std::string ctl_exe = external                     ? std::string("-")
                              : opt.controller_exe.empty() ? find_program("hil-controller", "controller")
                                                           : opt.controller_exe;
  if (plant_exe.empty() || ctl_exe.empty()) {
    out.message = std::string("cannot find ") + (plant_exe.empty() ? "hil-plant" : "hil-controller") +
                  " (next to hil, in the build tree, or on PATH); build it with ./hil build";
    return out;
  }

  // Files the processes read.
  record_push_files(sc, dir);
  write_file_atomically(dir + "/world.yaml", sc.world_text);
  write_file_atomically(dir + "/params.yaml", params_yaml(sc.params));
  if (!sc.faults_text.empty()) write_file_atomically(dir + "/faults.yaml", sc.faults_text);

  // Buses. With an external controller the run keeps the caller's simbus scope (the controller is
  // on a bus of that scope), and a private instrument bus gets a name of its own in it.
  const std::string scope = unique_scope();
  if (!external) setenv("HIL_SIMBUS_SCOPE", scope.c_str(), 1);
  std::vector<std::unique_ptr<bus::SimbusOwner>> owners;
  const std::string vehicle_uri = is_private_simbus(sc.buses.vehicle) ? "simbus:vehicle" : sc.buses.vehicle;
  const std::string instrument_name = external ? "instrument-" + scope : "instrument";
  std::string instrument_uri;
  if (sc.buses.instrument == "vehicle")
    instrument_uri = vehicle_uri;
  else
    instrument_uri =
        is_private_simbus(sc.buses.instrument) ? "simbus:" + instrument_name : sc.buses.instrument;
  try {
    // Every simbus bus of the run lives in the run's own scope: the harness owns them all (a named
    // one of --bus simbus:NAME too), and unlinks them once every process is attached (below). An
    // external controller's vehicle bus is not the run's: the controller made it and keeps it
    // between runs.
    for (const std::string& uri : {vehicle_uri, instrument_uri}) {
      if (uri.rfind("simbus:", 0) != 0 || (external && uri == vehicle_uri)) continue;
      const std::string name = uri.substr(7);
      if (std::none_of(owners.begin(), owners.end(), [&](const auto& o) { return o->name() == name; }))
        owners.push_back(std::make_unique<bus::SimbusOwner>(name));
    }
    // The medium model (buses.bitrate) on the private buses; a real bus has its own bit rate.
    if (sc.buses.bitrate != 0)
      for (const auto& o : owners)
        if ((o->name() == "vehicle" && is_private_simbus(sc.buses.vehicle)) ||
            (o->name() == instrument_name && is_private_simbus(sc.buses.instrument)))
          bus::simbus_set_bitrate(o->name(), sc.buses.bitrate, sc.buses.data_bitrate);
  } catch (const std::exception& e) {
    out.message = std::string("cannot create the simbus buses: ") + e.what();
    return out;
  }
  auto label_of = [&](const std::string& uri) {
    if (uri == "simbus:" + instrument_name) return std::string("instrument");
    const auto c = uri.find(':');
    return c == std::string::npos ? uri : uri.substr(c + 1);
  };
  // Frames carry simulated time only on simbus in lockstep (the plant sets the bus time); otherwise the
  // recorder takes the simulated clock from the IMU samples.
  auto is_simbus = [&](const std::string& uri) {
    return uri.rfind("simbus:", 0) == 0 && sc.mode == RunMode::kLockstep;
  };
  out.buses.push_back({label_of(vehicle_uri), vehicle_uri, dir + "/bus-" + label_of(vehicle_uri) + ".rec",
                       is_simbus(vehicle_uri)});
  if (instrument_uri != vehicle_uri)
    out.buses.push_back({label_of(instrument_uri), instrument_uri,
                         dir + "/bus-" + label_of(instrument_uri) + ".rec", is_simbus(instrument_uri)});

  // A real CAN bus must be usable before anything starts (bus::check_can_link).
  out.controller_uri = opt.controller_bus.empty() ? vehicle_uri : opt.controller_bus;
  if (const auto refused = read_links_at_start(
          out, {{"vehicle", vehicle_uri}, {"instrument", instrument_uri}, {"controller", out.controller_uri}},
          sc.buses.bitrate != 0 ? sc.buses.bitrate : opt.bitrate, bus::netlink_can_link_reader());
      !refused.empty()) {
    out.message = "the CAN bus is not ready:";
    for (const std::string& r : refused) out.message += "\n  " + r;
    return out;
  }

  // The link to an external controller, opened before the recorder starts. In lockstep on simbus
  // the bus time is 0 from here on, so the set-up's frames come first in bus.log (the plant sets it
  // from then on); it is cleared again at the end, for the controller's traffic between runs.
  std::unique_ptr<ControllerLink> link;
  const bool link_sets_time =
      external && sc.mode == RunMode::kLockstep && vehicle_uri.rfind("simbus:", 0) == 0;
  if (external) {
    try {
      LinkOptions lo;
      lo.bus = vehicle_uri;
      lo.server = sc.harness.controller_node;
      link = std::make_unique<ControllerLink>(lo);
    } catch (const std::exception& e) {
      out.message = e.what();
      return out;
    }
    if (link_sets_time) (void)link->transport().set_bus_time_us(0);
    out.external.emplace();
  }

  std::unique_ptr<Recorder> recorder;
  try {
    // Lockstep: the recorder holds the senders of a simbus bus rather than lose frames to a loaded
    // machine that deschedules it (simulated time does not care); real time: never.
    const int64_t poll_us = opt.recorder_poll_us >= 0   ? opt.recorder_poll_us
                            : sc.process_faults.empty() ? kDefaultRecorderPollUs
                                                        : kProcessFaultRecorderPollUs;
    recorder = std::make_unique<Recorder>(out.buses, poll_us, sc.mode == RunMode::kLockstep);
  } catch (const std::exception& e) {
    out.message = std::string("cannot open the buses: ") + e.what();
    return out;
  }
  recorder->start();

  out.truth_csv = dir + "/truth.csv";
  out.plant.log_path = dir + "/plant.log";
  out.plant.report_path = dir + "/plant.json";
  out.controller.log_path = dir + "/controller.log";
  out.controller.report_path = dir + "/controller.json";
  for (const auto& p : {out.plant.log_path, out.controller.log_path, out.plant.report_path,
                        out.controller.report_path, out.truth_csv, out.truth_csv + ".rows"})
    fs::remove(p);

  std::vector<std::pair<std::string, std::string>> env{{"HIL_SIMBUS_SCOPE", scope}};
  if (external) env.clear();  // the children inherit the caller's scope
  char stall[32];
  std::snprintf(stall, sizeof stall, "%.3f", sc.harness.stall_timeout_s);

  bus::CpuReservation cpu_reservation;  // held until the run ends (declared before the children)
  Child plant, controller, gcs;
  auto since_start = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  };
  auto finish = [&](RunEnd end, std::string msg) {
    out.phases.ended_s = since_start();
    if (gcs.running()) (void)gcs.stop(3000);
    out.gcs.exit = gcs.exit_info();
    if (controller.running()) {
      out.controller.stopped_by_harness = true;
      (void)controller.stop(3000);
    }
    if (plant.running()) {
      out.plant.stopped_by_harness = true;
      (void)plant.stop(3000);
    }
    out.plant.exit = plant.exit_info();
    out.controller.exit = controller.exit_info();
    // A plant that died before writing truth.csv's rows left them in truth.csv.rows.
    {
      std::string err;
      const int64_t rows = plant_app::TelemetryWriter::recover(out.truth_csv, err);
      const char* sep = !msg.empty() && (msg.back() == ':' || msg.back() == '\n') ? " " : "; ";
      if (rows >= 0)
        msg += sep + ("truth.csv recovered from hil-plant's rows file (" + std::to_string(rows) + " rows)");
      else if (!err.empty())
        msg += sep + ("truth.csv not recovered: " + err);
    }
    recorder->stop();
    read_links_at_end(out, bus::netlink_can_link_reader());
    out.recorder = recorder->stats();
    out.sim_time_reached_us = recorder->sim_time_us();
    out.phases.stopped_s = since_start();
    std::vector<LaneFile> logs;
    for (const auto& b : out.buses)
      logs.push_back({b.log_path, b.label, b.stamps_are_sim_time ? bus::kSimulatedEpochUs : 0});
    out.bus_log = dir + "/bus.log";
    for (const auto& l : logs) out.frame_labels.push_back(l.label);
    try {
      (void)merge_lanes(logs, out.bus_log, &out.frames);
      for (const auto& l : logs) fs::remove(l.path);
    } catch (const std::exception& e) {
      out.frames.clear();  // judge from whatever bus.log holds
      msg += std::string("; the bus logs could not be merged: ") + e.what();
    }
    out.phases.merged_s = since_start();
    if (link) {
      if (link_sets_time) (void)link->transport().clear_bus_time();
      link.reset();
    }
    out.end = end;
    out.message = std::move(msg);
    out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    return out;
  };

  if (external) {
    const ExternalStep st = prepare_external(sc, *link, *out.external, since_start);
    if (!st.ok()) {
      out.before_clock = true;
      return finish(external_end(st.end), st.message);
    }
  }

  // The plant first; it signals on fd 3 once its endpoints are open.
  int ready[2];
  if (pipe2(ready, O_CLOEXEC) != 0) return finish(RunEnd::kSetupFailed, "pipe failed");
  SpawnSpec ps;
  ps.exe = plant_exe;
  ps.args = {"--bus",    vehicle_uri,           "--instrument-bus", instrument_uri,
             "--world",  dir + "/world.yaml",   "--telemetry",      out.truth_csv,
             "--report", out.plant.report_path, "--ready-fd",       "3"};
  // The scenario's part (seed, stall timeout, mode, ...): the arguments hil check checked.
  const std::vector<std::string> setup = plant_setup_args(sc, opt.external_gcs);
  ps.args.insert(ps.args.end(), setup.begin(), setup.end());
  if (!sc.faults_text.empty()) {
    ps.args.push_back("--faults");
    ps.args.push_back(dir + "/faults.yaml");
  }
  const int spin = lockstep_spin_us(sc, opt);
  if (spin >= 0 && !has_option(opt.plant_args, "--spin-us"))
    ps.args.insert(ps.args.end(), {"--spin-us", std::to_string(spin)});
  place_processes(opt, spin, out, cpu_reservation);
  if (out.plant_cpu >= 0) ps.args.insert(ps.args.end(), {"--cpu", std::to_string(out.plant_cpu)});
  ps.args.insert(ps.args.end(), opt.plant_args.begin(), opt.plant_args.end());
  ps.env = env;
  if (sc.mode == RunMode::kLockstep) ps.nice = opt.child_nice;
  ps.output_path = out.plant.log_path;
  ps.pass_fd = ready[1];
  try {
    plant = Child::spawn(ps);
  } catch (const std::exception& e) {
    ::close(ready[0]);
    ::close(ready[1]);
    return finish(RunEnd::kSetupFailed, e.what());
  }
  ::close(ready[1]);
  const bool plant_ready = wait_ready(ready[0], 20000, plant);
  ::close(ready[0]);
  out.phases.plant_ready_s = since_start();
  if (!plant_ready) {
    (void)plant.wait_for(200);
    const std::string how = plant.exit_info() ? plant.exit_info()->describe() : "no ready signal within 20 s";
    // Its messages name the run folder's copy of the scenario: name the scenario (same lines).
    std::string log = tail_of(out.plant.log_path, 12);
    for (const std::string& copy : {dir + "/world.yaml", dir + "/faults.yaml"})
      for (std::size_t at; (at = log.find(copy)) != std::string::npos;) log.replace(at, copy.size(), sc.file);
    return finish(RunEnd::kSetupFailed, "hil-plant did not start (" + how + "):\n" + log);
  }

  if (opt.external_gcs) {
    // The ground station as its own process, up before the controller (so before simulated time
    // starts); it says "ready" once its endpoint is open.
    out.gcs.name = "hil gcs";
    out.gcs.log_path = dir + "/gcs.log";
    fs::remove(out.gcs.log_path);
    int gready[2];
    if (pipe2(gready, O_CLOEXEC) != 0) return finish(RunEnd::kSetupFailed, "pipe failed");
    SpawnSpec gs;
    gs.exe = opt.hil_exe.empty() ? fs::read_symlink("/proc/self/exe").string() : opt.hil_exe;
    gs.args = {"gcs",
               "--bus",
               vehicle_uri,
               "--script",
               dir + "/world.yaml",
               "--script-dir",
               sc.dir_abs,
               "--clock",
               sc.mode == RunMode::kLockstep ? "bus" : "wall",
               "--ready-fd",
               "3"};
    gs.env = env;
    gs.output_path = out.gcs.log_path;
    gs.pass_fd = gready[1];
    try {
      gcs = Child::spawn(gs);
    } catch (const std::exception& e) {
      ::close(gready[0]);
      ::close(gready[1]);
      return finish(RunEnd::kSetupFailed, e.what());
    }
    ::close(gready[1]);
    const bool gcs_ready = wait_ready(gready[0], 20000, gcs);
    ::close(gready[0]);
    if (!gcs_ready)
      return finish(RunEnd::kSetupFailed, "hil gcs did not start:\n" + tail_of(out.gcs.log_path, 12));
  }

  if (external) {
    const ExternalStep st = start_external(
        *link, *out.external, static_cast<int64_t>(sc.harness.stall_timeout_s * 1e6), since_start);
    if (!st.ok()) {
      out.before_clock = true;
      return finish(external_end(st.end), st.message);
    }
  }
  SpawnSpec cs;
  cs.exe = ctl_exe;
  cs.args = {"--bus",
             out.controller_uri,
             "--node-id",
             std::to_string(plant_app::NodeIds{}.controller),
             "--params",
             dir + "/params.yaml",
             "--ground-station-node",
             std::to_string(plant_app::NodeIds{}.ground_station),
             "--report",
             out.controller.report_path};
  if (spin >= 0 && !has_option(opt.controller_args, "--spin-us"))
    cs.args.insert(cs.args.end(), {"--spin-us", std::to_string(spin)});
  if (out.controller_cpu >= 0) cs.args.insert(cs.args.end(), {"--cpu", std::to_string(out.controller_cpu)});
  cs.args.insert(cs.args.end(), opt.controller_args.begin(), opt.controller_args.end());
  cs.env = env;
  if (sc.mode == RunMode::kLockstep) cs.nice = opt.child_nice;
  cs.output_path = out.controller.log_path;
  try {
    if (!external) controller = Child::spawn(cs);
  } catch (const std::exception& e) {
    return finish(RunEnd::kSetupFailed, e.what());
  }

  // Supervision.
  const double wall_bound_s = sc.harness.wall_timeout_s > 0 ? sc.harness.wall_timeout_s
                                                            : 60.0 + 10.0 * (double)sc.duration_us() / 1e6;
  int64_t last_progress_t = -1;
  std::vector<bool> fault_done(sc.process_faults.size(), false);
  bool stopped_by_fault = false;
  // A scenario that expects the controller to die (a kill fault) lets the plant run on without it,
  // so what the ESCs do afterwards (stop at their timeout) is recorded to the end.
  const bool run_on_without_controller = sc.harness.expect_end == to_string(RunEnd::kControllerDied);
  std::string controller_death;
  auto last_progress_wall = std::chrono::steady_clock::now();
  auto last_print = last_progress_wall;
  // The simbus buses lose their names once every process of the run that uses them is attached:
  // from then on nothing can outlive the processes, whichever of them (hil included) is killed.
  bool buses_unlinked = owners.empty();
  auto unlink_buses_when_attached = [&] {
    for (const auto& o : owners) {
      const std::vector<int> pids = o->attached_pids();
      std::vector<const Child*> users{&plant};
      if (o->uri() == vehicle_uri) users.push_back(&controller);
      if (o->uri() == vehicle_uri && opt.external_gcs) users.push_back(&gcs);
      for (const Child* c : users)
        if (c->running() && std::find(pids.begin(), pids.end(), static_cast<int>(c->pid())) == pids.end())
          return false;
    }
    for (const auto& o : owners) o->unlink();
    return true;
  };
  for (;;) {
    const auto now = std::chrono::steady_clock::now();
    if (!buses_unlinked) buses_unlinked = unlink_buses_when_attached();
    if (g_interrupt.load() != 0) {
      if (opt.progress) std::fprintf(stderr, "\n");
      return finish(RunEnd::kInterrupted, std::string("interrupted by ") + sigabbrev_np(g_interrupt.load()) +
                                              " at t=" + fmt_t(recorder->sim_time_us()));
    }
    if (const auto& e = plant.poll()) {
      (void)controller.poll();
      if (opt.progress) std::fprintf(stderr, "\n");
      if (e->ok() && !controller_death.empty())
        return finish(RunEnd::kControllerDied, controller_death + "; hil-plant ran on without it to t=" +
                                                   fmt_t(recorder->sim_time_us()));
      if (e->ok())
        return finish(RunEnd::kCompleted, "reached the end of the scenario, t=" + fmt_t(sc.duration_us()));
      if (!e->signaled && e->code == 3)
        return finish(RunEnd::kControllerStalled,
                      "controller stalled at t=" + fmt_t(recorder->sim_time_us()) +
                          " (no RawCommand within " + stall + " s; hil-plant exit 3)");
      if (controller.exit_info())
        return finish(RunEnd::kControllerDied, "hil-controller ended first (" +
                                                   controller.exit_info()->describe() +
                                                   ") at t=" + fmt_t(recorder->sim_time_us()));
      return finish(RunEnd::kPlantFailed, "hil-plant failed (" + e->describe() +
                                              ") at t=" + fmt_t(recorder->sim_time_us()) + ":\n" +
                                              tail_of(out.plant.log_path, 12));
    }
    if (const auto& e = controller.poll(); e && controller_death.empty()) {
      // Exit 2 before simulated time moved: hil-controller refused its set-up (a bus it cannot
      // open, a flag of --controller-arg), not a crash of the run.
      if (!e->signaled && e->code == 2 && recorder->sim_time_us() <= 0)
        return finish(RunEnd::kSetupFailed,
                      "hil-controller refused to start (exit 2):\n" + tail_of(out.controller.log_path, 12));
      out.controller_died_us = recorder->sim_time_us();
      if (run_on_without_controller && plant.running()) {
        controller_death =
            "hil-controller died (" + e->describe() + ") at t=" + fmt_t(out.controller_died_us);
        plant.signal(SIGUSR1);  // the plant stops waiting for replies and runs on
      } else {
        if (opt.progress) std::fprintf(stderr, "\n");
        return finish(RunEnd::kControllerDied, "hil-controller died (" + e->describe() +
                                                   ") at t=" + fmt_t(recorder->sim_time_us()) + ":\n" +
                                                   tail_of(out.controller.log_path, 12));
      }
    }
    if (link) {
      const ExternalStep st = watch_external(*link, sc.mode == RunMode::kRealtime);
      if (!st.ok()) {
        if (opt.progress) std::fprintf(stderr, "\n");
        return finish(external_end(st.end), st.message + " at t=" + fmt_t(recorder->sim_time_us()));
      }
    }
    const int64_t t = recorder->sim_time_us();
    for (std::size_t k = 0; k < sc.process_faults.size(); ++k) {
      const ProcessFault& pf = sc.process_faults[k];
      if (t < pf.at_us || fault_done[k]) continue;
      fault_done[k] = true;
      (pf.process == "controller" ? controller : plant).signal(pf.signal);
      out.faults_applied.emplace_back(k, t);
      if (pf.signal == SIGSTOP) stopped_by_fault = true;
    }
    if (t != last_progress_t) {
      last_progress_t = t;
      last_progress_wall = now;
    } else if ((sc.mode == RunMode::kLockstep || stopped_by_fault) &&
               std::chrono::duration<double>(now - last_progress_wall).count() >
                   sc.harness.stall_timeout_s + 2.0) {
      if (opt.progress) std::fprintf(stderr, "\n");
      return finish(RunEnd::kHung, "no simulated-time progress for " +
                                       std::to_string(static_cast<int>(sc.harness.stall_timeout_s + 2.0)) +
                                       " s of wall time at t=" + fmt_t(t) +
                                       " (a process is stopped or hung; neither exited)");
    }
    const double wall = std::chrono::duration<double>(now - wall_start).count();
    if (wall > wall_bound_s) {
      if (opt.progress) std::fprintf(stderr, "\n");
      return finish(RunEnd::kWallTimeout, "the run exceeded its wall-clock bound of " +
                                              std::to_string(static_cast<int>(wall_bound_s)) +
                                              " s at t=" + fmt_t(t));
    }
    if (opt.progress && std::chrono::duration<double>(now - last_print).count() > 0.2) {
      last_print = now;
      const double frac = t > 0 ? static_cast<double>(t) / static_cast<double>(sc.duration_us()) : 0.0;
      std::fprintf(stderr, "\r  %s  t = %7.2f / %.2f s  (%3.0f%%)  %.1fx real time ", sc.name.c_str(),
                   static_cast<double>(std::max<int64_t>(t, 0)) / 1e6,
                   static_cast<double>(sc.duration_us()) / 1e6, 100.0 * std::min(frac, 1.0),
                   wall > 0 ? std::max<int64_t>(t, 0) / 1e6 / wall : 0.0);
    }
    // Closer polling while a process fault is pending: the signal goes out when the recorded bus
    // time has reached its at_s, and lockstep runs tens of times faster than the wall clock.
    const bool fault_pending = std::find(fault_done.begin(), fault_done.end(), false) != fault_done.end();
    // Sleep until the next look, or until a process exits (then at once). Without a pending fault
    // the look only serves the progress line and the wall-clock bounds: every 20 ms is enough, and
    // each look takes a CPU from hil-plant or hil-controller for a moment.
    (void)wait_for_any_exit({&plant, &controller}, fault_pending || !buses_unlinked ? 500 : 20000);
  }
}

std::string parse_pin(const std::string& text, RunOptions& opt) {
  if (text == "auto") {
    opt.pin = RunOptions::Pin::kAuto;
    return "";
  }
  if (text == "off") {
    opt.pin = RunOptions::Pin::kOff;
    return "";
  }
  const auto c = text.find(',');
  int p = -1, q = -1;
  auto num = [](std::string_view v, int& out) {
    const auto r = std::from_chars(v.data(), v.data() + v.size(), out);
    return !v.empty() && r.ec == std::errc() && r.ptr == v.data() + v.size() && out >= 0;
  };
  if (c == std::string::npos || !num(std::string_view(text).substr(0, c), p) ||
      !num(std::string_view(text).substr(c + 1), q))
    return "--pin: '" + text + "' is not auto, off or PLANT_CPU,CONTROLLER_CPU (e.g. 1,0)";
  const long n = sysconf(_SC_NPROCESSORS_CONF);
  if (p >= n || q >= n) return "--pin: " + text + ": this machine has CPUs 0.." + std::to_string(n - 1);
  opt.pin = RunOptions::Pin::kExplicit;
  opt.pin_plant = p;
  opt.pin_controller = q;
  return "";
}

std::string default_out_dir(const std::string& name) {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  char b[64];
  std::strftime(b, sizeof b, "%Y%m%d-%H%M%S", &tm);
  std::string dir = "runs/" + name + "-" + b;
  // Two runs in the same second get distinct folders.
  for (int k = 2; std::filesystem::exists(dir); ++k) dir = "runs/" + name + "-" + b + "-" + std::to_string(k);
  return dir;
}

}  // namespace hil::harness
