#include "hil/plant_app/app.hpp"

#include <sched.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <system_error>
#include <thread>

#include "hil/bus/cpu_affinity.hpp"
#include "hil/bus/transport.hpp"
#include "hil/plant_app/loop.hpp"
#include "hil/plant_app/report.hpp"
#include "hil/plant_app/telemetry.hpp"

namespace hil::plant_app {
namespace {

// Lockstep: how long a send may wait for room in a real controller's full transmit queue [µs].
constexpr int32_t kLockstepTxWaitUs = 100'000;

void say(const std::string& s) {
  spdlog::error("{}", s);
}

// Output files are checked before the run starts: a run whose report cannot be written is a setup
// error, found before anything is created. The report is written next to itself and renamed, so
// its folder must be writable; the telemetry may also be an existing writable file (/dev/null).
void check_output(const std::optional<std::string>& path, const char* flag, bool need_folder) {
  if (!path) return;
  if (path->empty()) throw ConfigError(std::string(flag) + ": empty path");
  std::error_code ec;
  if (std::filesystem::is_directory(*path, ec))
    throw ConfigError(std::string(flag) + ": " + *path + " is a folder");
  if (!need_folder && ::access(path->c_str(), W_OK) == 0) return;
  std::filesystem::path dir = std::filesystem::path(*path).parent_path();
  if (dir.empty()) dir = ".";
  if (::access(dir.c_str(), W_OK | X_OK) != 0)
    throw ConfigError(std::string(flag) + ": " + *path + ": folder not writable: " + std::strerror(errno));
}

const char* signal_name(int s) {
  switch (s) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    default: return "signal";
  }
}

}  // namespace

int run_plant(const Options& o, const RunConfig& c, const volatile std::sig_atomic_t* stop,
              const volatile std::sig_atomic_t* controller_gone) {
  std::unique_ptr<bus::Transport> vehicle, instrument;
  bool shared = false;
  // The CPUs this process may use before --cpu pins it: the rings are mapped on them (below).
  cpu_set_t all_cpus{};
  const bool have_all_cpus = sched_getaffinity(0, sizeof all_cpus, &all_cpus) == 0;
  std::jthread prefault;  // maps the rings (Transport::prefault) while the plant sets up
  std::optional<PlantLoop> loop;
  try {
    check_output(o.report_path, "--report", true);
    if (o.cpu)
      if (const std::string err = bus::pin_to_cpu(*o.cpu, "--cpu " + std::to_string(*o.cpu)); !err.empty())
        throw std::runtime_error(err);
    check_output(o.telemetry_path, "--telemetry", false);
    bus::BusOptions vo;
    vo.fd = c.fd;
    // Lockstep waits for the controller anyway: a full transmit queue of a real controller is waited
    // out (bounded) rather than lose a frame of the boundary; real time keeps the cycle's budget.
    const int32_t tx_wait_us = c.realtime ? bus::kDefaultTxWaitUs : kLockstepTxWaitUs;
    vo.tx_wait_us = tx_wait_us;
    vo.spin_us = c.spin_us;
    vo.spin_policy = c.spin_adaptive ? bus::SpinPolicy::kAdaptive : bus::SpinPolicy::kFixed;
    vehicle = bus::open_bus(o.bus, vo);
    if (o.instrument_bus) {
      bus::BusOptions io;
      io.fd = c.fd;
      io.tx_wait_us = tx_wait_us;
      instrument = bus::open_bus(*o.instrument_bus, io);
      if (instrument->uri() == vehicle->uri()) {
        instrument.reset();  // one bus for both: one endpoint
        shared = true;
      }
    }
    // The rings' pages mapped on a helper thread, on a CPU other than the pinned one where there
    // is one (hil-controller is not started before this process is ready): hidden behind the set-up
    // below and hil-controller's start, and no page faults on the bus in the loop.
    try {
      prefault = std::jthread([&, v = vehicle.get(), i = instrument.get()] {
        if (have_all_cpus) (void)sched_setaffinity(0, sizeof all_cpus, &all_cpus);
        for (bus::Transport* t : {v, i})
          if (t != nullptr) (void)t->prefault();
      });
    } catch (const std::system_error&) {
      // no thread: the pages fault in during the loop, as without prefault
    }
    loop.emplace(c, *vehicle, shared ? vehicle.get() : instrument.get(), nullptr, stop);
    loop->set_controller_gone_flag(controller_gone);
  } catch (const std::exception& e) {
    say(e.what());
    return kExitUsage;
  }

  std::unique_ptr<TelemetryWriter> telemetry;
  if (o.telemetry_path) {
    try {
      telemetry = std::make_unique<TelemetryWriter>(*o.telemetry_path, loop->plant().world());
    } catch (const std::exception& e) {
      say(e.what());
      return kExitUsage;
    }
    loop->set_telemetry(telemetry.get());
  }

  // Lockstep: bus time 0 from now on, so even the controller's first NodeStatus is stamped with
  // simulated time. Real time: frames carry the wall clock.
  for (bus::Transport* t : {vehicle.get(), instrument.get()}) {
    if (t == nullptr) continue;
    (void)(c.realtime ? t->clear_bus_time() : t->set_bus_time_us(0));
  }
  if (o.ready_fd >= 0) {
    static const char kReady[] = "ready\n";
    ssize_t n;
    do n = ::write(o.ready_fd, kReady, sizeof kReady - 1);
    while (n < 0 && errno == EINTR);
    ::close(o.ready_fd);
  }

  if (prefault.joinable()) prefault.join();
  LinkSnapshots links;
  bus::CanLinkInfo li;
  if (vehicle->link(li)) links.vehicle_start = li;
  if (instrument && instrument->link(li)) links.instrument_start = li;
  RunResult r = loop->run();
  if (links.vehicle_start && vehicle->link(li)) links.vehicle_end = li;
  if (links.instrument_start && instrument->link(li)) links.instrument_end = li;
  if (r.reason == ExitReason::kSignal)
    r.message = std::string("stopped by ") + signal_name(r.signal) +
                " at t=" + std::to_string(static_cast<double>(loop->plant().time_us()) * 1e-6) + " s";
  int code = exit_code_of(r);
  if (o.report_path) {
    try {
      write_file_atomically(*o.report_path, report_json(o, c, *loop, r, code, links));
    } catch (const std::exception& e) {
      say(e.what());
      if (code == kExitOk) code = kExitRuntimeError;
    }
  }
  if (!r.message.empty()) {
    if (code == kExitOk)
      spdlog::info("{}", r.message);
    else
      say(r.message);
  }
  return code;
}

}  // namespace hil::plant_app
