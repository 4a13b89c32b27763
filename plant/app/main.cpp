// hil-plant: the emulated world on the other side of the bus. Everything but argument parsing and
// signal handling is in the hil_plant_node library (plant/app/include/hil/plant_app/).
#include <signal.h>
#include <spdlog/spdlog.h>

#include <csignal>
#include <exception>
#include <new>

#include "hil/cli/log.hpp"
#include "hil/plant_app/app.hpp"
#include "hil/plant_app/options.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
volatile std::sig_atomic_t g_controller_gone = 0;

extern "C" void on_signal(int signo) {
  g_stop = signo;
}

// SIGUSR1 from the harness: the controller died and the run goes on without it (fault scenarios).
extern "C" void on_controller_gone(int) {
  g_controller_gone = 1;
}

void install_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: a blocking receive returns at once with kInterrupted
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  struct sigaction gone {};
  gone.sa_handler = on_controller_gone;
  sigemptyset(&gone.sa_mask);
  gone.sa_flags = 0;  // a blocking receive returns at once and the wait re-checks the flag
  sigaction(SIGUSR1, &gone, nullptr);
  signal(SIGPIPE, SIG_IGN);  // a closed --ready-fd reader must not kill the plant
}

}  // namespace

int main(int argc, char** argv) {
  using namespace hil::plant_app;
  install_handlers();
  hil::cli::setup_logging("hil-plant");  // the format of all three binaries (hil/cli/log.hpp)
  try {
    const std::optional<Options> options = parse_options(argc, argv);
    if (!options) return kExitOk;  // --help, --version
    const RunConfig config = make_run_config(*options);
    return run_plant(*options, config, &g_stop, &g_controller_gone);
  } catch (const ConfigError& e) {
    spdlog::error("{}", e.what());
    return kExitUsage;
  } catch (const std::bad_alloc&) {
    // Every input has a size limit (docs/bad-input.md); this is a backstop, never an abort.
    spdlog::error("out of memory");
    return kExitRuntimeError;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return kExitRuntimeError;
  }
}
