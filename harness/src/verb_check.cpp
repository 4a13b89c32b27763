// hil check FILE...: validates scenario files without running anything. Exit 0 when every file is
// valid, 2 at the first invalid one (the error names file:line:col and the key path).
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>

#include "hil/cli/conventions.hpp"
#include "hil/input/cli_numbers.hpp"
#include "scenario.hpp"
#include "verbs.hpp"

namespace hil::harness {

int verb_check(int argc, char** argv) {
  CLI::App app{"Validate scenario files without running them", "hil check"};
  std::vector<std::string> files;
  bool quiet = false;
  app.add_option("FILE", files, "scenario files")->required();
  app.add_flag("-q,--quiet", quiet, "print nothing when the files are valid");
  hil::input::require_decimal_numbers(app);
  cli::add_conventions(app, "hil check");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli::parse_error_exit(app, e);
  }
  for (const auto& f : files) {
    try {
      const Scenario sc = load_scenario(f);
      if (!quiet)
        std::printf(
            "%s: ok: %s, %.3f s, %s, seed %llu, %zu walls, %zu pushes, %zu commands, %zu expectations\n",
            f.c_str(), sc.name.c_str(), static_cast<double>(sc.duration_us()) / 1e6,
            sc.mode == RunMode::kLockstep ? "lockstep" : "realtime",
            static_cast<unsigned long long>(sc.world.seed), sc.world.walls.size(), sc.world.pushes.size(),
            sc.world.ground_station.size(), sc.expect.size());
    } catch (const InputError& e) {
      spdlog::error("{}", e.what());
      return 2;
    }
  }
  return 0;
}

}  // namespace hil::harness
