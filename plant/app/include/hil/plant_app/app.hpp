// hil-plant from parsed options to exit code: opens the buses, builds the loop, creates the
// telemetry file, reports ready, runs, writes the report. main() only parses and installs the
// signal handlers.
#pragma once

#include <csignal>

#include "hil/plant_app/options.hpp"

namespace hil::plant_app {

/// Runs hil-plant; returns its exit code (options.hpp). Errors go to stderr as one line
/// "hil-plant: ...". `stop` holds the number of a signal that asks the run to end (0 = none);
/// `controller_gone` (may be null) becomes non-zero when the harness says the controller died
/// (SIGUSR1): lockstep then stops waiting for replies (PlantLoop::set_controller_gone_flag).
int run_plant(const Options& options, const RunConfig& config, const volatile std::sig_atomic_t* stop,
              const volatile std::sig_atomic_t* controller_gone = nullptr);

}  // namespace hil::plant_app
