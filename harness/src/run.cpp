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
#include <optional>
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
#include "run_stages.hpp"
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

double RunSession::since_start() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
}

namespace {

// The buses a run records: the vehicle bus, and the instrument bus when it is another one. Frames
// carry simulated time only on simbus in lockstep (the plant sets the bus time); otherwise the
// recorder takes the simulated clock from the IMU samples.
std::vector<RecordedBus> recorded_buses(const Scenario& sc, const RunPlan& plan) {
  auto label_of = [&](const std::string& uri) {
    if (uri == "simbus:" + plan.instrument_name) return std::string("instrument");
    const auto c = uri.find(':');
    return c == std::string::npos ? uri : uri.substr(c + 1);
  };
  auto is_simbus = [&](const std::string& uri) {
    return uri.rfind("simbus:", 0) == 0 && sc.mode == RunMode::kLockstep;
  };
  auto recorded = [&](const std::string& uri) {
    return RecordedBus{label_of(uri), uri, plan.dir + "/bus-" + label_of(uri) + ".rec", is_simbus(uri)};
  };
  std::vector<RecordedBus> buses{recorded(plan.vehicle_uri)};
  if (plan.instrument_uri != plan.vehicle_uri) buses.push_back(recorded(plan.instrument_uri));
  return buses;
}

}  // namespace

bool prepare_run(const Scenario& sc, const RunOptions& opt, RunPlan& plan, RunOutcome& out) {
  out.plant.name = "hil-plant";
  out.controller.name = "hil-controller";
  prepare_run_folder(opt.out_dir);
  plan.dir = opt.out_dir;

  // Programs. An external controller runs already (external.hpp): nothing to start, a link to it
  // instead.
  plan.plant_exe = opt.plant_exe.empty() ? find_program("hil-plant", "plant") : opt.plant_exe;
  plan.external = sc.harness.external_controller;
  plan.controller_exe = plan.external                ? std::string("-")
                        : opt.controller_exe.empty() ? find_program("hil-controller", "controller")
                                                     : opt.controller_exe;
  if (plan.plant_exe.empty() || plan.controller_exe.empty()) {
    out.message = std::string("cannot find ") + (plan.plant_exe.empty() ? "hil-plant" : "hil-controller") +
                  " (next to hil, in the build tree, or on PATH); build it with ./hil build";
    return false;
  }

  // Files the processes read.
  record_push_files(sc, plan.dir);
  write_file_atomically(plan.dir + "/world.yaml", sc.world_text);
  write_file_atomically(plan.dir + "/params.yaml", params_yaml(sc.params));
  if (!sc.faults_text.empty()) write_file_atomically(plan.dir + "/faults.yaml", sc.faults_text);

  // Buses. With an external controller the run keeps the caller's simbus scope (the controller is
  // on a bus of that scope), and a private instrument bus gets a name of its own in it.
  plan.scope = unique_scope();
  plan.vehicle_uri = is_private_simbus(sc.buses.vehicle) ? "simbus:vehicle" : sc.buses.vehicle;
  plan.instrument_name = plan.external ? "instrument-" + plan.scope : "instrument";
  if (sc.buses.instrument == "vehicle")
    plan.instrument_uri = plan.vehicle_uri;
  else
    plan.instrument_uri =
        is_private_simbus(sc.buses.instrument) ? "simbus:" + plan.instrument_name : sc.buses.instrument;
  out.buses = recorded_buses(sc, plan);
  out.controller_uri = opt.controller_bus.empty() ? plan.vehicle_uri : opt.controller_bus;
  return true;
}

namespace {

// Every simbus bus of the run lives in the run's own scope: the harness owns them all (a named one
// of --bus simbus:NAME too), and unlinks them once every process is attached (supervise_run). An
// external controller's vehicle bus is not the run's: the controller made it and keeps it between
// runs. Returns "" or why the buses could not be made.
std::string create_simbus_buses(const Scenario& sc, const RunPlan& plan, RunSession& s) {
  try {
    for (const std::string& uri : {plan.vehicle_uri, plan.instrument_uri}) {
      if (uri.rfind("simbus:", 0) != 0 || (plan.external && uri == plan.vehicle_uri)) continue;
      const std::string name = uri.substr(7);
      if (std::none_of(s.owners.begin(), s.owners.end(), [&](const auto& o) { return o->name() == name; }))
        s.owners.push_back(std::make_unique<bus::SimbusOwner>(name));
    }
    // The medium model (buses.bitrate) on the private buses; a real bus has its own bit rate.
    if (sc.buses.bitrate != 0)
      for (const auto& o : s.owners)
        if ((o->name() == "vehicle" && is_private_simbus(sc.buses.vehicle)) ||
            (o->name() == plan.instrument_name && is_private_simbus(sc.buses.instrument)))
          bus::simbus_set_bitrate(o->name(), sc.buses.bitrate, sc.buses.data_bitrate);
  } catch (const std::exception& e) {
    return std::string("cannot create the simbus buses: ") + e.what();
  }
  return "";
}

// A real CAN bus must be usable before anything starts (bus::check_can_link). Returns "" or why not.
std::string check_can_links(const Scenario& sc, const RunOptions& opt, const RunPlan& plan, RunOutcome& out) {
  const auto refused = read_links_at_start(out,
                                           {{"vehicle", plan.vehicle_uri},
                                            {"instrument", plan.instrument_uri},
                                            {"controller", out.controller_uri}},
                                           sc.buses.bitrate != 0 ? sc.buses.bitrate : opt.bitrate,
                                           bus::netlink_can_link_reader());
  if (refused.empty()) return "";
  std::string message = "the CAN bus is not ready:";
  for (const std::string& r : refused) message += "\n  " + r;
  return message;
}

// The link to an external controller, opened before the recorder starts. In lockstep on simbus the
// bus time is 0 from here on, so the set-up's frames come first in bus.log (the plant sets it from
// then on); it is cleared again at the end, for the controller's traffic between runs.
std::string open_external_link(const Scenario& sc, const RunPlan& plan, RunSession& s, RunOutcome& out) {
  s.link_sets_time = sc.mode == RunMode::kLockstep && plan.vehicle_uri.rfind("simbus:", 0) == 0;
  try {
    LinkOptions lo;
    lo.bus = plan.vehicle_uri;
    lo.server = sc.harness.controller_node;
    s.link = std::make_unique<ControllerLink>(lo);
  } catch (const std::exception& e) {
    return e.what();
  }
  if (s.link_sets_time) (void)s.link->transport().set_bus_time_us(0);
  out.external.emplace();
  return "";
}

// Lockstep: the recorder holds the senders of a simbus bus rather than lose frames to a loaded
// machine that deschedules it (simulated time does not care); real time: never.
std::string open_recorder(const Scenario& sc, const RunOptions& opt, RunSession& s, const RunOutcome& out) {
  try {
    const int64_t poll_us = opt.recorder_poll_us >= 0   ? opt.recorder_poll_us
                            : sc.process_faults.empty() ? kDefaultRecorderPollUs
                                                        : kProcessFaultRecorderPollUs;
    s.recorder = std::make_unique<Recorder>(out.buses, poll_us, sc.mode == RunMode::kLockstep);
  } catch (const std::exception& e) {
    return std::string("cannot open the buses: ") + e.what();
  }
  return "";
}

// The buses, an external controller's link and the recorder (started): what must be there before
// any process starts. Returns "" or why the run cannot start.
std::string open_buses(const Scenario& sc, const RunOptions& opt, const RunPlan& plan, RunSession& s,
                       RunOutcome& out) {
  if (!plan.external) setenv("HIL_SIMBUS_SCOPE", plan.scope.c_str(), 1);
  if (std::string why = create_simbus_buses(sc, plan, s); !why.empty()) return why;
  if (std::string why = check_can_links(sc, opt, plan, out); !why.empty()) return why;
  if (plan.external)
    if (std::string why = open_external_link(sc, plan, s, out); !why.empty()) return why;
  if (std::string why = open_recorder(sc, opt, s, out); !why.empty()) return why;
  s.recorder->start();
  return "";
}

// The processes' files in the run folder: named in `out`, an earlier run's removed.
void name_process_files(const RunPlan& plan, RunOutcome& out) {
  out.truth_csv = plan.dir + "/truth.csv";
  out.plant.log_path = plan.dir + "/plant.log";
  out.plant.report_path = plan.dir + "/plant.json";
  out.controller.log_path = plan.dir + "/controller.log";
  out.controller.report_path = plan.dir + "/controller.json";
  for (const auto& p : {out.plant.log_path, out.controller.log_path, out.plant.report_path,
                        out.controller.report_path, out.truth_csv, out.truth_csv + ".rows"})
    fs::remove(p);
}

// hil-plant's command line and environment.
SpawnSpec plant_spawn_spec(const Scenario& sc, const RunOptions& opt, const RunPlan& plan, RunSession& s,
                           RunOutcome& out) {
  SpawnSpec ps;
  ps.exe = plan.plant_exe;
  ps.args = {"--bus",    plan.vehicle_uri,         "--instrument-bus", plan.instrument_uri,
             "--world",  plan.dir + "/world.yaml", "--telemetry",      out.truth_csv,
             "--report", out.plant.report_path,    "--ready-fd",       "3"};
  // The scenario's part (seed, stall timeout, mode, ...): the arguments hil check checked.
  const std::vector<std::string> setup = plant_setup_args(sc, opt.external_gcs);
  ps.args.insert(ps.args.end(), setup.begin(), setup.end());
  if (!sc.faults_text.empty()) {
    ps.args.push_back("--faults");
    ps.args.push_back(plan.dir + "/faults.yaml");
  }
  s.spin_us = lockstep_spin_us(sc, opt);
  if (s.spin_us >= 0 && !has_option(opt.plant_args, "--spin-us"))
    ps.args.insert(ps.args.end(), {"--spin-us", std::to_string(s.spin_us)});
  place_processes(opt, s.spin_us, out, s.cpu_reservation);
  if (out.plant_cpu >= 0) ps.args.insert(ps.args.end(), {"--cpu", std::to_string(out.plant_cpu)});
  ps.args.insert(ps.args.end(), opt.plant_args.begin(), opt.plant_args.end());
  ps.env = s.env;
  if (sc.mode == RunMode::kLockstep) ps.nice = opt.child_nice;
  ps.output_path = out.plant.log_path;
  return ps;
}

// Spawns `spec` with a pipe on fd 3 for its ready signal and waits for it (20 s). Returns "" once
// it is ready, else why it could not be started (the spawn's error); `ready` tells the two apart.
std::string spawn_and_wait_ready(SpawnSpec spec, Child& child, bool& ready) {
  ready = false;
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) return "pipe failed";
  spec.pass_fd = fds[1];
  try {
    child = Child::spawn(spec);
  } catch (const std::exception& e) {
    ::close(fds[0]);
    ::close(fds[1]);
    return e.what();
  }
  ::close(fds[1]);
  ready = wait_ready(fds[0], 20000, child);
  ::close(fds[0]);
  return "";
}

// The plant first; it signals on fd 3 once its endpoints are open.
std::optional<RunStop> start_plant(const Scenario& sc, const RunOptions& opt, const RunPlan& plan,
                                   RunSession& s, RunOutcome& out) {
  bool ready = false;
  if (std::string err = spawn_and_wait_ready(plant_spawn_spec(sc, opt, plan, s, out), s.plant, ready);
      !err.empty())
    return RunStop{RunEnd::kSetupFailed, err};
  out.phases.plant_ready_s = s.since_start();
  if (ready) return std::nullopt;
  (void)s.plant.wait_for(200);
  const std::string how =
      s.plant.exit_info() ? s.plant.exit_info()->describe() : "no ready signal within 20 s";
  // Its messages name the run folder's copy of the scenario: name the scenario (same lines).
  std::string log = tail_of(out.plant.log_path, 12);
  for (const std::string& copy : {plan.dir + "/world.yaml", plan.dir + "/faults.yaml"})
    for (std::size_t at; (at = log.find(copy)) != std::string::npos;) log.replace(at, copy.size(), sc.file);
  return RunStop{RunEnd::kSetupFailed, "hil-plant did not start (" + how + "):\n" + log};
}

// The ground station as its own process, up before the controller (so before simulated time
// starts); it says "ready" once its endpoint is open.
std::optional<RunStop> start_gcs(const Scenario& sc, const RunOptions& opt, const RunPlan& plan,
                                 RunSession& s, RunOutcome& out) {
  out.gcs.name = "hil gcs";
  out.gcs.log_path = plan.dir + "/gcs.log";
  fs::remove(out.gcs.log_path);
  SpawnSpec gs;
  gs.exe = opt.hil_exe.empty() ? fs::read_symlink("/proc/self/exe").string() : opt.hil_exe;
  gs.args = {"gcs",
             "--bus",
             plan.vehicle_uri,
             "--script",
             plan.dir + "/world.yaml",
             "--script-dir",
             sc.dir_abs,
             "--clock",
             sc.mode == RunMode::kLockstep ? "bus" : "wall",
             "--ready-fd",
             "3"};
  gs.env = s.env;
  gs.output_path = out.gcs.log_path;
  bool ready = false;
  if (std::string err = spawn_and_wait_ready(gs, s.gcs, ready); !err.empty())
    return RunStop{RunEnd::kSetupFailed, err};
  if (!ready)
    return RunStop{RunEnd::kSetupFailed, "hil gcs did not start:\n" + tail_of(out.gcs.log_path, 12)};
  return std::nullopt;
}

// hil-controller, last (none with an external controller).
std::optional<RunStop> start_controller(const Scenario& sc, const RunOptions& opt, const RunPlan& plan,
                                        RunSession& s, RunOutcome& out) {
  SpawnSpec cs;
  cs.exe = plan.controller_exe;
  cs.args = {"--bus",
             out.controller_uri,
             "--node-id",
             std::to_string(plant_app::NodeIds{}.controller),
             "--params",
             plan.dir + "/params.yaml",
             "--ground-station-node",
             std::to_string(plant_app::NodeIds{}.ground_station),
             "--report",
             out.controller.report_path};
  if (s.spin_us >= 0 && !has_option(opt.controller_args, "--spin-us"))
    cs.args.insert(cs.args.end(), {"--spin-us", std::to_string(s.spin_us)});
  if (out.controller_cpu >= 0) cs.args.insert(cs.args.end(), {"--cpu", std::to_string(out.controller_cpu)});
  cs.args.insert(cs.args.end(), opt.controller_args.begin(), opt.controller_args.end());
  cs.env = s.env;
  if (sc.mode == RunMode::kLockstep) cs.nice = opt.child_nice;
  cs.output_path = out.controller.log_path;
  try {
    if (!plan.external) s.controller = Child::spawn(cs);
  } catch (const std::exception& e) {
    return RunStop{RunEnd::kSetupFailed, e.what()};
  }
  return std::nullopt;
}

// An external controller's step that failed before the plant's clock started.
StartResult external_failed(const ExternalStep& st, RunOutcome& out) {
  out.before_clock = true;
  return {StartResult::State::kEnded, {external_end(st.end), st.message}};
}

}  // namespace

StartResult start_run(const Scenario& sc, const RunOptions& opt, const RunPlan& plan, RunSession& s,
                      RunOutcome& out) {
  if (std::string why = open_buses(sc, opt, plan, s, out); !why.empty())
    return {StartResult::State::kNotStarted, {RunEnd::kSetupFailed, why}};
  name_process_files(plan, out);
  if (!plan.external) s.env = {{"HIL_SIMBUS_SCOPE", plan.scope}};  // else the caller's scope
  auto ended = [](RunStop stop) { return StartResult{StartResult::State::kEnded, std::move(stop)}; };
  auto since_start = [&s] { return s.since_start(); };
  if (plan.external)
    if (const ExternalStep st = prepare_external(sc, *s.link, *out.external, since_start); !st.ok())
      return external_failed(st, out);
  if (auto stop = start_plant(sc, opt, plan, s, out)) return ended(std::move(*stop));
  if (opt.external_gcs)
    if (auto stop = start_gcs(sc, opt, plan, s, out)) return ended(std::move(*stop));
  if (plan.external)
    if (const ExternalStep st = start_external(
            *s.link, *out.external, static_cast<int64_t>(sc.harness.stall_timeout_s * 1e6), since_start);
        !st.ok())
      return external_failed(st, out);
  if (auto stop = start_controller(sc, opt, plan, s, out)) return ended(std::move(*stop));
  return {StartResult::State::kRunning, {}};
}

namespace {

// What supervise_run keeps between its looks.
struct Supervision {
  double wall_bound_s = 0;
  std::string stall;  ///< the stall timeout as the plant's message gives it
  int64_t last_progress_t = -1;
  std::vector<bool> fault_done;
  bool stopped_by_fault = false;
  /// A scenario that expects the controller to die (a kill fault) lets the plant run on without
  /// it, so what the ESCs do afterwards (stop at their timeout) is recorded to the end.
  bool run_on_without_controller = false;
  std::string controller_death;
  std::chrono::steady_clock::time_point last_progress_wall, last_print;
  bool buses_unlinked = false;
};

Supervision start_supervision(const Scenario& sc, const RunSession& s) {
  Supervision sv;
  sv.wall_bound_s = sc.harness.wall_timeout_s > 0 ? sc.harness.wall_timeout_s
                                                  : 60.0 + 10.0 * (double)sc.duration_us() / 1e6;
  char stall[32];
  std::snprintf(stall, sizeof stall, "%.3f", sc.harness.stall_timeout_s);
  sv.stall = stall;
  sv.fault_done.assign(sc.process_faults.size(), false);
  sv.run_on_without_controller = sc.harness.expect_end == to_string(RunEnd::kControllerDied);
  sv.last_progress_wall = std::chrono::steady_clock::now();
  sv.last_print = sv.last_progress_wall;
  sv.buses_unlinked = s.owners.empty();
  return sv;
}

// The simbus buses lose their names once every process of the run that uses them is attached: from
// then on nothing can outlive the processes, whichever of them (hil included) is killed.
bool unlink_buses_when_attached(const RunSession& s, const RunPlan& plan, const RunOptions& opt) {
  for (const auto& o : s.owners) {
    const std::vector<int> pids = o->attached_pids();
    std::vector<const Child*> users{&s.plant};
    if (o->uri() == plan.vehicle_uri) users.push_back(&s.controller);
    if (o->uri() == plan.vehicle_uri && opt.external_gcs) users.push_back(&s.gcs);
    for (const Child* c : users)
      if (c->running() && std::find(pids.begin(), pids.end(), static_cast<int>(c->pid())) == pids.end())
        return false;
  }
  for (const auto& o : s.owners) o->unlink();
  return true;
}

// The plant exited: how the run ended.
RunStop on_plant_exit(const ExitInfo& e, const Scenario& sc, RunSession& s, const RunOutcome& out,
                      const Supervision& sv) {
  const int64_t t = s.recorder->sim_time_us();
  if (e.ok() && !sv.controller_death.empty())
    return {RunEnd::kControllerDied, sv.controller_death + "; hil-plant ran on without it to t=" + fmt_t(t)};
  if (e.ok()) return {RunEnd::kCompleted, "reached the end of the scenario, t=" + fmt_t(sc.duration_us())};
  if (!e.signaled && e.code == 3)
    return {RunEnd::kControllerStalled, "controller stalled at t=" + fmt_t(t) + " (no RawCommand within " +
                                            sv.stall + " s; hil-plant exit 3)"};
  if (s.controller.exit_info())
    return {RunEnd::kControllerDied,
            "hil-controller ended first (" + s.controller.exit_info()->describe() + ") at t=" + fmt_t(t)};
  return {RunEnd::kPlantFailed, "hil-plant failed (" + e.describe() + ") at t=" + fmt_t(t) + ":\n" +
                                    tail_of(out.plant.log_path, 12)};
}

// The controller exited first: the run ends, or (a scenario that expects its death) the plant runs
// on without it.
std::optional<RunStop> on_controller_exit(const ExitInfo& e, const RunOptions& opt, RunSession& s,
                                          RunOutcome& out, Supervision& sv) {
  // Exit 2 before simulated time moved: hil-controller refused its set-up (a bus it cannot open, a
  // flag of --controller-arg), not a crash of the run.
  if (!e.signaled && e.code == 2 && s.recorder->sim_time_us() <= 0)
    return RunStop{RunEnd::kSetupFailed,
                   "hil-controller refused to start (exit 2):\n" + tail_of(out.controller.log_path, 12)};
  out.controller_died_us = s.recorder->sim_time_us();
  if (sv.run_on_without_controller && s.plant.running()) {
    sv.controller_death = "hil-controller died (" + e.describe() + ") at t=" + fmt_t(out.controller_died_us);
    s.plant.signal(SIGUSR1);  // the plant stops waiting for replies and runs on
    return std::nullopt;
  }
  if (opt.progress) std::fprintf(stderr, "\n");
  return RunStop{RunEnd::kControllerDied, "hil-controller died (" + e.describe() +
                                              ") at t=" + fmt_t(s.recorder->sim_time_us()) + ":\n" +
                                              tail_of(out.controller.log_path, 12)};
}

// The scenario's process faults whose time has come (simulated time t).
void apply_process_faults(const Scenario& sc, RunSession& s, RunOutcome& out, Supervision& sv, int64_t t) {
  for (std::size_t k = 0; k < sc.process_faults.size(); ++k) {
    const ProcessFault& pf = sc.process_faults[k];
    if (t < pf.at_us || sv.fault_done[k]) continue;
    sv.fault_done[k] = true;
    (pf.process == "controller" ? s.controller : s.plant).signal(pf.signal);
    out.faults_applied.emplace_back(k, t);
    if (pf.signal == SIGSTOP) sv.stopped_by_fault = true;
  }
}

// A hang (no progress of simulated time) or the wall-clock bound.
std::optional<RunStop> check_bounds(const Scenario& sc, Supervision& sv,
                                    std::chrono::steady_clock::time_point now, int64_t t, double wall) {
  if (t != sv.last_progress_t) {
    sv.last_progress_t = t;
    sv.last_progress_wall = now;
  } else if ((sc.mode == RunMode::kLockstep || sv.stopped_by_fault) &&
             std::chrono::duration<double>(now - sv.last_progress_wall).count() >
                 sc.harness.stall_timeout_s + 2.0) {
    return RunStop{RunEnd::kHung, "no simulated-time progress for " +
                                      std::to_string(static_cast<int>(sc.harness.stall_timeout_s + 2.0)) +
                                      " s of wall time at t=" + fmt_t(t) +
                                      " (a process is stopped or hung; neither exited)"};
  }
  if (wall > sv.wall_bound_s)
    return RunStop{RunEnd::kWallTimeout, "the run exceeded its wall-clock bound of " +
                                             std::to_string(static_cast<int>(sv.wall_bound_s)) +
                                             " s at t=" + fmt_t(t)};
  return std::nullopt;
}

void draw_progress(const Scenario& sc, Supervision& sv, std::chrono::steady_clock::time_point now, int64_t t,
                   double wall) {
  if (std::chrono::duration<double>(now - sv.last_print).count() <= 0.2) return;
  sv.last_print = now;
  const double frac = t > 0 ? static_cast<double>(t) / static_cast<double>(sc.duration_us()) : 0.0;
  std::fprintf(stderr, "\r  %s  t = %7.2f / %.2f s  (%3.0f%%)  %.1fx real time ", sc.name.c_str(),
               static_cast<double>(std::max<int64_t>(t, 0)) / 1e6,
               static_cast<double>(sc.duration_us()) / 1e6, 100.0 * std::min(frac, 1.0),
               wall > 0 ? std::max<int64_t>(t, 0) / 1e6 / wall : 0.0);
}

// One look at the run: nullopt while it goes on. The progress line is ended before a stop (but
// for a controller that refused its set-up).
std::optional<RunStop> look_once(const Scenario& sc, const RunOptions& opt, RunSession& s, RunOutcome& out,
                                 Supervision& sv, std::chrono::steady_clock::time_point now) {
  auto end_line = [&](RunStop stop) {
    if (opt.progress) std::fprintf(stderr, "\n");
    return std::optional<RunStop>(std::move(stop));
  };
  if (g_interrupt.load() != 0)
    return end_line({RunEnd::kInterrupted, std::string("interrupted by ") + sigabbrev_np(g_interrupt.load()) +
                                               " at t=" + fmt_t(s.recorder->sim_time_us())});
  if (const auto& e = s.plant.poll()) {
    (void)s.controller.poll();
    return end_line(on_plant_exit(*e, sc, s, out, sv));
  }
  if (const auto& e = s.controller.poll(); e && sv.controller_death.empty())
    if (auto stop = on_controller_exit(*e, opt, s, out, sv)) return stop;
  if (s.link)
    if (const ExternalStep st = watch_external(*s.link, sc.mode == RunMode::kRealtime); !st.ok())
      return end_line({external_end(st.end), st.message + " at t=" + fmt_t(s.recorder->sim_time_us())});
  const int64_t t = s.recorder->sim_time_us();
  apply_process_faults(sc, s, out, sv, t);
  const double wall = std::chrono::duration<double>(now - s.wall_start).count();
  if (auto stop = check_bounds(sc, sv, now, t, wall)) return end_line(std::move(*stop));
  if (opt.progress) draw_progress(sc, sv, now, t, wall);
  return std::nullopt;
}

}  // namespace

RunStop supervise_run(const Scenario& sc, const RunOptions& opt, const RunPlan& plan, RunSession& s,
                      RunOutcome& out) {
  Supervision sv = start_supervision(sc, s);
  for (;;) {
    const auto now = std::chrono::steady_clock::now();
    if (!sv.buses_unlinked) sv.buses_unlinked = unlink_buses_when_attached(s, plan, opt);
    if (auto stop = look_once(sc, opt, s, out, sv, now)) return std::move(*stop);
    // Closer polling while a process fault is pending: the signal goes out when the recorded bus
    // time has reached its at_s, and lockstep runs tens of times faster than the wall clock.
    const bool fault_pending =
        std::find(sv.fault_done.begin(), sv.fault_done.end(), false) != sv.fault_done.end();
    // Sleep until the next look, or until a process exits (then at once). Without a pending fault
    // the look only serves the progress line and the wall-clock bounds: every 20 ms is enough, and
    // each look takes a CPU from hil-plant or hil-controller for a moment.
    (void)wait_for_any_exit({&s.plant, &s.controller}, fault_pending || !sv.buses_unlinked ? 500 : 20000);
  }
}

void stop_run(RunSession& s, RunOutcome& out, std::string& message) {
  out.phases.ended_s = s.since_start();
  if (s.gcs.running()) (void)s.gcs.stop(3000);
  out.gcs.exit = s.gcs.exit_info();
  if (s.controller.running()) {
    out.controller.stopped_by_harness = true;
    (void)s.controller.stop(3000);
  }
  if (s.plant.running()) {
    out.plant.stopped_by_harness = true;
    (void)s.plant.stop(3000);
  }
  out.plant.exit = s.plant.exit_info();
  out.controller.exit = s.controller.exit_info();
  // A plant that died before writing truth.csv's rows left them in truth.csv.rows.
  std::string err;
  const int64_t rows = plant_app::TelemetryWriter::recover(out.truth_csv, err);
  const char* sep = !message.empty() && (message.back() == ':' || message.back() == '\n') ? " " : "; ";
  if (rows >= 0)
    message += sep + ("truth.csv recovered from hil-plant's rows file (" + std::to_string(rows) + " rows)");
  else if (!err.empty())
    message += sep + ("truth.csv not recovered: " + err);
  s.recorder->stop();
  read_links_at_end(out, bus::netlink_can_link_reader());
  out.recorder = s.recorder->stats();
  out.sim_time_reached_us = s.recorder->sim_time_us();
  out.phases.stopped_s = s.since_start();
}

void merge_run(const std::string& dir, RunOutcome& out, std::string& message) {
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
    message += std::string("; the bus logs could not be merged: ") + e.what();
  }
}

RunOutcome execute_run(const Scenario& sc, const RunOptions& opt) {
  RunSession s(std::chrono::steady_clock::now());
  RunOutcome out;
  RunPlan plan;
  if (!prepare_run(sc, opt, plan, out)) return out;
  StartResult started = start_run(sc, opt, plan, s, out);
  if (started.state == StartResult::State::kNotStarted) {
    out.message = std::move(started.stop.message);
    return out;
  }
  RunStop why = started.state == StartResult::State::kRunning ? supervise_run(sc, opt, plan, s, out)
                                                              : std::move(started.stop);
  stop_run(s, out, why.message);
  merge_run(plan.dir, out, why.message);
  out.phases.merged_s = s.since_start();
  if (s.link) {
    if (s.link_sets_time) (void)s.link->transport().clear_bus_time();
    s.link.reset();
  }
  out.end = why.end;
  out.message = std::move(why.message);
  out.wall_s = s.since_start();
  return out;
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
