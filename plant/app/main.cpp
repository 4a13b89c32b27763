// hil-plant: the emulated world on the other side of the bus. Everything but argument parsing and
// signal handling is in the hil_plant_node library (plant/app/include/hil/plant_app/).
#include <signal.h>

#include <csignal>
#include <cstdio>

#include "hil/plant_app/app.hpp"
#include "hil/plant_app/options.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;

extern "C" void on_signal(int signo) {
  g_stop = signo;
}

void install_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: a blocking receive returns at once with kInterrupted
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);  // a closed --ready-fd reader must not kill the plant
}

}  // namespace

int main(int argc, char** argv) {
  using namespace hil::plant_app;
  install_handlers();
  try {
    const std::optional<Options> options = parse_options(argc, argv);
    if (!options) return kExitOk;  // --help
    const RunConfig config = make_run_config(*options);
    return run_plant(*options, config, &g_stop);
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "hil-plant: %s\n", e.what());
    return kExitUsage;
  }
}
